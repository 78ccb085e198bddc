"""What a mission is: a fleet of robots, testing stations, and samples with their assay chains.

Times are seconds from the start of the shift; cells are ``(x, y)`` on the mission's map. A
sample is ready for pickup at ``ready_s`` (when it was drawn); it must be picked up, carried to
every station of its ``assays`` chain in order (the robot waits there for the station's
``service_s`` while the aliquot is handed over), and stays on board until its last station. Its
last assay must start by its deadline: ``deadline_s``, or ``ready_s + max_age_s`` (the age of a
sample counts from when it was drawn), whichever is earlier.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from petropath.errors import InvalidMission
from petropath.maps.grid import Cell, GridMap
from petropath.robot import Robot

__all__ = ["Station", "Sample", "Fleet", "Mission"]


def _finite(where: str, value: float, lo: float = 0.0) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value) or value < lo:
        raise InvalidMission(f"{where} must be a finite number >= {lo:g}, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class Station:
    """A testing station: ``name``, ``cell`` and the time a visit takes, ``service_s`` (s, >= 0)."""

    name: str
    cell: Cell
    service_s: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "service_s", _finite(f"station {self.name}: service_s", self.service_s))


@dataclass(frozen=True)
class Sample:
    """A sample to carry: pickup ``cell``, its ordered ``assays`` (station names), times in s, ``load``."""

    name: str
    pickup: Cell
    assays: tuple[str, ...]
    ready_s: float = 0.0
    deadline_s: float | None = None
    max_age_s: float | None = None
    load: float = 1.0

    def __post_init__(self) -> None:
        w = f"sample {self.name}"
        object.__setattr__(self, "ready_s", _finite(f"{w}: ready_s", self.ready_s))
        object.__setattr__(self, "load", _finite(f"{w}: load", self.load))
        for name in ("deadline_s", "max_age_s"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, _finite(f"{w}: {name}", getattr(self, name)))
        if not self.assays:
            raise InvalidMission(f"{w}: assays must name at least one station")
        if len(set(self.assays)) != len(self.assays):
            raise InvalidMission(f"{w}: assays must not visit a station twice")

    @property
    def due_s(self) -> float:
        """Latest start of the last assay, seconds (``inf`` without a deadline or age limit)."""
        due = math.inf if self.deadline_s is None else self.deadline_s
        if self.max_age_s is not None:
            due = min(due, self.ready_s + self.max_age_s)
        return due


@dataclass(frozen=True)
class Fleet:
    """``count`` identical robots starting at ``start`` and ending at ``end``, each carrying ``capacity``."""

    count: int
    start: Cell
    end: Cell
    capacity: float
    robot: Robot = field(default_factory=Robot)

    def __post_init__(self) -> None:
        if isinstance(self.count, bool) or not isinstance(self.count, int) or not 1 <= self.count <= 100:
            raise InvalidMission(f"robots.count must be an integer in [1, 100], got {self.count!r}")
        object.__setattr__(self, "capacity", _finite("robots.capacity", self.capacity))
        if not isinstance(self.robot, Robot):
            raise InvalidMission("robots.robot must be a petropath.Robot")


@dataclass(frozen=True, eq=False)
class Mission:
    """A whole mission: map, fleet, stations, samples and the shift length ``shift_s`` (s)."""

    name: str
    grid: GridMap
    fleet: Fleet
    stations: tuple[Station, ...]
    samples: tuple[Sample, ...]
    shift_s: float
    seed: int | None = None
    map_source: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "shift_s", _finite("shift_s", self.shift_s))
        names = [s.name for s in self.stations]
        if len(set(names)) != len(names):
            raise InvalidMission("stations: names must be unique")
        snames = [s.name for s in self.samples]
        if len(set(snames)) != len(snames):
            raise InvalidMission("samples: names must be unique")
        if not self.samples:
            raise InvalidMission("samples: a mission needs at least one sample")
        for s in self.samples:
            for a in s.assays:
                if a not in names:
                    raise InvalidMission(f"sample {s.name}: assay station {a!r} is not in stations")

    def station(self, name: str) -> Station:
        return next(s for s in self.stations if s.name == name)
