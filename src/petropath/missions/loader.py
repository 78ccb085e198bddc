"""Mission files: YAML (or JSON) checked field by field against the shipped JSON Schema.

:func:`load` raises only :class:`~petropath.errors.PlanningError` subclasses, whatever the file
holds (``InvalidMission`` naming the field, e.g. ``samples[2].assays[0]``; map errors from the
map loaders). The allowed keys come from ``mission.schema.json`` in this package, so the schema
users validate against and the loader cannot drift apart.
"""

from __future__ import annotations

import json
import math
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from petropath._files import check_path
from petropath._yaml import describe_error, safe_load
from petropath.errors import InvalidMission, InvalidParameter, PlanningError
from petropath.maps.grid import GridMap
from petropath.missions.lilim import read_capped
from petropath.missions.model import Fleet, Mission, Sample, Station
from petropath.missions.problem import MAX_TIME_S
from petropath.robot import Robot

__all__ = ["load", "from_dict", "schema", "MAX_MISSION_BYTES", "MAX_MAP_CELLS"]

MAX_MISSION_BYTES = 1_000_000
MAX_MAP_CELLS = 4_000_000


@cache
def schema() -> dict[str, Any]:
    """The mission JSON Schema shipped with petropath (a fresh parse is cached; do not mutate)."""
    return json.loads(resources.files("petropath.missions").joinpath("mission.schema.json").read_text())


def _obj(value: Any, where: str, spec: dict[str, Any]) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise InvalidMission(f"{where or 'mission'} must be a mapping, got {type(value).__name__}")
    allowed = spec.get("properties", {})
    for key in value:
        if not isinstance(key, str) or (spec.get("additionalProperties") is False and key not in allowed):
            raise InvalidMission(f"{where + '.' if where else ''}{key}: unknown field (allowed: {', '.join(allowed)})")
    for key in spec.get("required", []):
        if key not in value:
            raise InvalidMission(f"{where + '.' if where else ''}{key}: required field missing")
    return value


def _num(value: Any, where: str, *, lo: float = 0.0, integer: bool = False, hi: float = math.inf) -> Any:
    ok = isinstance(value, int) if integer else isinstance(value, int | float)
    if isinstance(value, bool) or not ok or not math.isfinite(value) or not lo <= value <= hi:
        kind = "an integer" if integer else "a finite number"
        raise InvalidMission(f"{where} must be {kind} in [{lo:g}, {hi:g}], got {value!r}")
    return value


def _str(value: Any, where: str, max_len: int = 100) -> str:
    if not isinstance(value, str) or not 1 <= len(value) <= max_len:
        raise InvalidMission(f"{where} must be a string of 1 to {max_len} characters, got {value!r}")
    return value


def _list(value: Any, where: str, max_items: int) -> list:
    if not isinstance(value, list) or not 1 <= len(value) <= max_items:
        raise InvalidMission(f"{where} must be a list of 1 to {max_items} items")
    return value


def _cell(value: Any, where: str, grid: GridMap) -> tuple[int, int]:
    if not (
        isinstance(value, list | tuple)
        and len(value) == 2
        and all(isinstance(v, int) and not isinstance(v, bool) for v in value)
    ):
        raise InvalidMission(f"{where} must be a cell [x, y] of two integers, got {value!r}")
    x, y = int(value[0]), int(value[1])
    if not grid.in_bounds((x, y)):
        raise InvalidMission(f"{where} {[x, y]} is off the {grid.width} x {grid.height} map")
    if not grid.is_free((x, y)):
        raise InvalidMission(f"{where} {[x, y]} is blocked on the map inflated for the robot")
    return x, y


def _grid(spec: Any, base: Path) -> tuple[GridMap, str]:
    from petropath.maps.formats import load_map
    from petropath.maps.plant import plant_map

    props = schema()["properties"]["map"]
    m = _obj(spec, "map", props)
    if ("file" in m) == ("plant" in m):
        raise InvalidMission("map: give exactly one of file, plant")
    if "file" in m:
        name = _str(m["file"], "map.file", 1000)
        path = (base / name).resolve()
        kw = {} if "resolution_m" not in m else {"resolution_m": _num(m["resolution_m"], "map.resolution_m", lo=1e-6)}
        grid = load_map(path, **kw)
        source = str(name)
    else:
        p = _obj(m["plant"], "map.plant", props["properties"]["plant"])
        seed = _num(p.get("seed", 0), "map.plant.seed", integer=True, hi=2**32 - 1)
        size = _num(p.get("size_m", 10.0), "map.plant.size_m", lo=1.0, hi=200.0)
        res = _num(p.get("resolution_m", 0.1), "map.plant.resolution_m", lo=0.01, hi=10.0)
        if (size / res) ** 2 > MAX_MAP_CELLS:
            raise InvalidMission(f"map.plant: {size:g} m at {res:g} m cells exceeds {MAX_MAP_CELLS} cells")
        grid = plant_map(int(seed), width_m=float(size), height_m=float(size), resolution_m=float(res))
        source = f"plant seed {seed}, {size:g} m, {res:g} m cells"
    if grid.width * grid.height > MAX_MAP_CELLS:
        raise InvalidMission(f"map: {grid.width} x {grid.height} cells exceeds {MAX_MAP_CELLS}")
    return grid, source


def from_dict(data: Any, *, base: Path | str = ".", name: str = "mission") -> Mission:
    """Build a :class:`Mission` from parsed YAML/JSON ``data`` (paths relative to ``base``)."""
    try:
        return _from_dict(data, Path(base), name)
    except PlanningError:
        raise
    except (TypeError, ValueError, OverflowError, RecursionError, MemoryError, OSError) as e:  # never a traceback
        raise InvalidMission(f"mission: unusable value ({type(e).__name__}: {e})") from None


def _from_dict(data: Any, base: Path, name: str) -> Mission:
    top = schema()
    d = _obj(data, "", top)
    props = top["properties"]
    shift = _num(d["shift_s"], "shift_s", lo=1e-9, hi=MAX_TIME_S)
    seed = None if "seed" not in d else _num(d["seed"], "seed", integer=True, hi=2**63 - 1)
    mname = _str(d.get("name", name), "name", 200)

    r = _obj(d["robots"], "robots", props["robots"])
    robot_spec = r.get("robot", {})
    if not isinstance(robot_spec, dict):
        raise InvalidMission("robots.robot must be a mapping of petropath.Robot fields")
    fields = Robot.__dataclass_fields__
    for key, value in robot_spec.items():
        if key not in fields:
            raise InvalidMission(f"robots.robot.{key}: unknown field (allowed: {', '.join(sorted(fields))})")
        if not (value is None and fields[key].default is None):  # null: an optional limit left off
            _num(value, f"robots.robot.{key}")
    try:
        robot = Robot(**robot_spec)
    except InvalidParameter as e:  # its own range checks name the field; say where it is
        raise InvalidMission(f"robots.robot.{e.field}: {e}" if e.field else f"robots.robot: {e}") from None
    if robot.min_turn_radius_m > 0:
        # the travel matrix times every leg on its own, turning on the spot at the stops; a robot
        # that cannot pivot would be timed infinite there and the mission "proven" infeasible
        raise InvalidMission(
            "robots.robot.min_turn_radius_m: sample missions need a robot that can pivot (0); one that "
            "cannot is planned a route at a time (petropath.plan_trajectory, petropath simulate)"
        )

    grid, source = _grid(d["map"], base)
    planning = grid.inflate(robot.inflation_m)
    fleet = Fleet(
        count=_num(r["count"], "robots.count", lo=1, hi=100, integer=True),
        start=_cell(r["start"], "robots.start", planning),
        end=_cell(r.get("end", r["start"]), "robots.end", planning),
        capacity=float(_num(r["capacity"], "robots.capacity", hi=MAX_TIME_S)),  # what the models can hold
        robot=robot,
    )
    stations = []
    sp = props["stations"]
    for k, s in enumerate(_list(d["stations"], "stations", sp["maxItems"])):
        w = f"stations[{k}]"
        s = _obj(s, w, sp["items"])
        stations.append(
            Station(
                _str(s["name"], f"{w}.name"),
                _cell(s["cell"], f"{w}.cell", planning),
                float(_num(s.get("service_s", 0.0), f"{w}.service_s", hi=MAX_TIME_S)),
            )
        )
    samples = []
    sp = props["samples"]
    for k, s in enumerate(_list(d["samples"], "samples", sp["maxItems"])):
        w = f"samples[{k}]"
        s = _obj(s, w, sp["items"])
        chain = _list(s["assays"], f"{w}.assays", sp["items"]["properties"]["assays"]["maxItems"])
        assays = tuple(_str(a, f"{w}.assays[{j}]") for j, a in enumerate(chain))
        opt = {key: float(_num(s[key], f"{w}.{key}", hi=MAX_TIME_S)) for key in ("deadline_s", "max_age_s") if key in s}
        samples.append(
            Sample(
                _str(s["name"], f"{w}.name"),
                _cell(s["pickup"], f"{w}.pickup", planning),
                assays,
                ready_s=float(_num(s.get("ready_s", 0.0), f"{w}.ready_s", hi=MAX_TIME_S)),
                load=float(_num(s.get("load", 1.0), f"{w}.load", hi=MAX_TIME_S)),
                **opt,
            )
        )
    return Mission(mname, grid, fleet, tuple(stations), tuple(samples), float(shift), seed, source)


def load(path: str | Path) -> Mission:
    """Read a mission file (YAML or JSON, at most ``MAX_MISSION_BYTES``).

    Raises
    ------
    InvalidMission
        The file cannot be read or parsed, or a field is missing, unknown or invalid (named).
    MapFormatError, InvalidParameter
        The map file is unusable, or a ``robots.robot`` value is out of its range.

    ``path`` that is not a file name (a str or a Path) is an InvalidMission too.
    """
    path = check_path(path, "path", InvalidMission)
    text = read_capped(path, MAX_MISSION_BYTES, "mission file")
    try:
        data = safe_load(text)
    except (yaml.YAMLError, RecursionError, ValueError) as e:
        raise InvalidMission(f"{path}: not valid YAML ({describe_error(e)[:200]})") from None
    if data is None:  # was "mission must be a mapping, got NoneType"
        raise InvalidMission(f"{path}: the mission file is empty (no YAML in it but comments or blank lines)")
    return from_dict(data, base=path.parent, name=path.stem)
