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

from petropath._validate import check_number, check_type, refuse_unknown_fields, show
from petropath.errors import InvalidMission, InvalidParameter
from petropath.maps.grid import Cell, GridMap, cell_pair
from petropath.robot import Robot, as_robot

__all__ = ["Station", "Sample", "Fleet", "Mission"]


def _finite(where: str, value: float, lo: float = 0.0) -> float:
    try:
        number = check_number(where, value, lo=lo)  # 10**400 raised OverflowError here
        if not math.isfinite(number):
            raise InvalidParameter(where)
    except InvalidParameter:
        raise InvalidMission(f"{where} must be a finite number >= {lo:g}, got {show(value, 60)}") from None
    return float(number)


def _name(where: str, value: object) -> str:
    if not isinstance(value, str):
        raise InvalidMission(f"{where} must be a str, got {show(value, 60)}")
    return value


def _items(where: str, value: object, kind: type) -> tuple:
    """``value`` as a tuple of ``kind`` (a tuple or a list of them), else InvalidMission."""
    if not isinstance(value, (tuple, list)) or not all(isinstance(v, kind) for v in value):
        raise InvalidMission(f"{where} must be a tuple of {kind.__name__}, got {show(value, 60)}")
    return tuple(value)


@refuse_unknown_fields(InvalidMission)
@dataclass(frozen=True)
class Station:
    """A testing station: ``name``, ``cell`` and the time a visit takes, ``service_s`` (s, >= 0)."""

    name: str
    cell: Cell
    service_s: float = 0.0

    def __post_init__(self) -> None:
        _name("station name", self.name)
        object.__setattr__(self, "cell", cell_pair(self.cell, f"station {self.name}: cell", InvalidMission))
        object.__setattr__(self, "service_s", _finite(f"station {self.name}: service_s", self.service_s))


@refuse_unknown_fields(InvalidMission)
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
        w = f"sample {_name('sample name', self.name)}"
        object.__setattr__(self, "pickup", cell_pair(self.pickup, f"{w}: pickup", InvalidMission))
        object.__setattr__(self, "assays", _items(f"{w}: assays", self.assays, str))  # True, an array: TypeError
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


@refuse_unknown_fields(InvalidMission)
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
        for name in ("start", "end"):
            object.__setattr__(self, name, cell_pair(getattr(self, name), f"robots.{name}", InvalidMission))
        object.__setattr__(self, "capacity", _finite("robots.capacity", self.capacity))
        as_robot(self.robot, "robots.robot", error=InvalidMission, allow_none=False)


@refuse_unknown_fields(InvalidMission)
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
        _name("name", self.name)
        check_type("grid", self.grid, GridMap, InvalidMission)
        check_type("fleet", self.fleet, Fleet, InvalidMission)
        object.__setattr__(self, "stations", _items("stations", self.stations, Station))  # 3: TypeError
        object.__setattr__(self, "samples", _items("samples", self.samples, Sample))
        if self.seed is not None:
            try:
                object.__setattr__(self, "seed", check_number("seed", self.seed, lo=0, hi=2**63 - 1, integer=True))
            except InvalidParameter as e:
                raise InvalidMission(str(e), field="seed") from None
        _name("map_source", self.map_source)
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
