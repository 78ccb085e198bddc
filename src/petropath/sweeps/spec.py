"""Sweep specs: planners x parameter grids x maps x queries, from YAML, validated at the boundary.

A spec (see ``examples/sweep.yaml``)::

    name: corner-vs-plain        # optional label, recorded with every trial
    seed: 0                      # seeds the random queries and every sampling planner
    repeats: 1                   # timed runs per trial; the median time is recorded
    planners:
      - planner: astar           # a registered planner name
        options: {heuristic: octile}            # fixed options (scalars)
        grid: {max_turn_deg: [null, 45]}         # swept options: the cartesian product
      - planner: rrt
        options: {max_iterations: 2000}
    maps:
      - plant: {seeds: [0, 1, 2], size_m: 10}   # seeds: a list or {start: 0, stop: 10}
      - movingai: ../tests/data/movingai/arena.map
        queries: [{scen: {limit: 20}}]          # this map's own queries (default: the top-level ones)
      - file: floor.yaml                         # any map load_map reads (.map, ROS .yaml, image, .npy)
        resolution_m: 0.05
        inflate_m: 0.2
    queries:                     # default queries of every map
      - corner                   # the plant corner-to-corner query (plant_query)
      - random: 5                # 5 seeded random free pairs (same 4-connected component)
      - random: {count: 5, connected: false}
      - scen: {file: arena.map.scen, limit: 10}  # Moving AI scenario lines (file: the map's .scen)

Relative paths are relative to the spec's folder. :func:`load_sweep_spec` reads, validates and
resolves everything (planner names and options, map files, queries) before any trial runs, and
raises only :class:`~petropath.errors.SweepSpecError` (a :class:`~petropath.errors.PlanningError`)
naming the field, e.g. ``maps[1].plant.seeds[2]: expected an integer >= 0, got 'x'``; map files
that do not load raise their own ``MapFormatError``, also a ``PlanningError``.

Maps are built again on each worker from their recipe (plant seed and size, or file path), and
a map loaded from a file carries a fingerprint of its cells that the worker checks, so a file
that differs on a worker fails loudly instead of giving wrong records.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import itertools
import math
import os
import sys
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from petropath._validate import show
from petropath.errors import MapFormatError, PlanningError, SweepError, SweepSpecError
from petropath.maps.formats import load_map, map_cells, read_movingai_scen
from petropath.maps.grid import GridMap
from petropath.maps.limits import RESOLUTION_RANGE_M, check_cells
from petropath.maps.plant import PAPER_RESOLUTION_M, PAPER_SIZE_M, plant_map, plant_query
from petropath.planners.registry import get_planner, make_params

__all__ = [
    "MapRef",
    "Query",
    "Variant",
    "SweepMap",
    "SweepSpec",
    "load_sweep_spec",
    "parse_sweep_spec",
    "MAX_SPEC_BYTES",
    "MAX_TRIALS",
    "MAX_MAPS",
    "MAX_VARIANTS",
    "MAX_TOTAL_CELLS",
    "MAX_QUERIES",
]

#: a spec file larger than this is refused before parsing
MAX_SPEC_BYTES = 1_000_000
#: default bound on the trials one spec expands to (checked before any list is built)
MAX_TRIALS = 2_000_000
#: default bound on the maps one spec builds (checked before any map is built)
MAX_MAPS = 10_000
#: bound on the planner variants (points of all parameter grids) of one spec
MAX_VARIANTS = 100_000
#: default bound on the cells of all maps one spec builds, counted from each map's recipe (plant
#: size / resolution, a file's header) before any is built: 4 maps of the per-map limit (2**28
#: cells, 16384 x 16384), about a minute of loading; 10,000 plants of 1600 m took hours
MAX_TOTAL_CELLS = 2**30
#: default bound on the queries (start-goal pairs) of all maps of one spec, counted before any
#: random pair is drawn: 2 M random pairs took 123 s and 1.9 GB to draw; 200,000 take about 12 s
MAX_QUERIES = 200_000
_MAX_LIST = 100_000  # seeds, values of one grid key, random queries of one entry
_MAX_SEED = 2**63 - 1

Scalar = None | bool | int | float | str


# ---------------------------------------------------------------- small validators
def _where(field: str, msg: str) -> SweepSpecError:
    return SweepSpecError(f"{field}: {msg}")


def _show(value: Any, limit: int = 60) -> str:
    """A bounded repr for messages (a 5000-digit integer, a value built of YAML aliases); a
    string already meant as a message is shown as it is when ``limit`` allows more."""
    if isinstance(value, str) and limit > 60:
        return value if len(value) <= limit else value[: limit - 3] + "..."
    return show(value, limit)


def _mapping(value: Any, field: str, allowed: tuple[str, ...], required: tuple[str, ...] = ()) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise _where(field, f"expected a mapping with keys {', '.join(allowed)}, got {_show(value)}")
    for k in value:
        if not isinstance(k, str) or k not in allowed:
            raise _where(field, f"unknown key {_show(k)}; allowed: {', '.join(allowed)}")
    for k in required:
        if k not in value:
            raise _where(field, f"missing key {k!r}")
    return value


def _int(value: Any, field: str, lo: int = 0, hi: int = _MAX_SEED) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        raise _where(field, f"expected an integer in [{lo}, {hi}], got {_show(value)}")
    return int(value)


def _number(value: Any, field: str, lo: float, hi: float, *, open_lo: bool = False) -> float:
    # an int is compared as an int: math.isfinite would overflow on a 400-digit YAML integer
    ok = isinstance(value, int) or (isinstance(value, float) and math.isfinite(value))
    ok = ok and not isinstance(value, bool)
    if ok:
        ok = (value > lo if open_lo else value >= lo) and value <= hi
    if not ok:
        bound = "(" if open_lo else "["
        raise _where(field, f"expected a number in {bound}{lo}, {hi}], got {_show(value)}")
    return float(value)


def _string(value: Any, field: str) -> str:
    if not isinstance(value, str) or not value.strip() or len(value) > 4096:
        raise _where(field, f"expected a non-empty string, got {_show(value)}")
    return value


def _bool(value: Any, field: str) -> bool:
    if not isinstance(value, bool):
        raise _where(field, f"expected true or false, got {_show(value)}")
    return value


def _list(value: Any, field: str, *, max_len: int = _MAX_LIST, min_len: int = 1) -> list[Any]:
    if not isinstance(value, list) or not min_len <= len(value) <= max_len:
        raise _where(field, f"expected a list of {min_len} to {max_len} items, got {_show(value)}")
    return value


def _scalar(value: Any, field: str) -> Scalar:
    if value is None or isinstance(value, (bool, int, str)):
        return value
    if isinstance(value, float) and math.isfinite(value):
        return value
    raise _where(field, f"expected a number, string, true/false or null, got {_show(value)}")


def same_value(value: Any) -> Any:
    """``value`` with numbers normalised, to tell duplicates: 1 and 1.0 are one value (a float
    that is an integer becomes that int), true and 1 are not; in lists and mappings too."""
    if isinstance(value, float) and value.is_integer():
        return int(value)
    if isinstance(value, dict):
        return {k: same_value(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [same_value(v) for v in value]
    return value


def _file_error(field: str, exc: PlanningError) -> MapFormatError:
    """A map or scen file's own error (it names the file), prefixed with the spec field."""
    return MapFormatError(f"{field}: {exc}")


def _path(value: Any, field: str, base: Path) -> Path:
    p = Path(_string(value, field)).expanduser()
    return p if p.is_absolute() else base / p


# ---------------------------------------------------------------- the resolved spec
@dataclass(frozen=True)
class MapRef:
    """How to build a map anywhere: a plant recipe, or a file with the fingerprint of its cells."""

    kind: str  # "plant" or "file"
    label: str
    seed: int | None = None
    size_m: float | None = None
    resolution_m: float | None = None
    path: str | None = None
    inflate_m: float = 0.0
    fingerprint: str | None = None

    def identity(self) -> dict[str, Any]:
        """What decides the map's cells (a file by its fingerprint, not where it lies)."""
        if self.kind == "plant":
            return {"plant": self.seed, "size_m": self.size_m, "resolution_m": self.resolution_m}
        return {"file": self.fingerprint, "resolution_m": self.resolution_m, "inflate_m": self.inflate_m}

    def build(self) -> GridMap:
        """The map (cached per process); a file whose cells changed raises :class:`SweepError`."""
        return _build(self)


def fingerprint(grid: GridMap) -> str:
    """sha256 of a map's cells and resolution (16 hex digits)."""
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(grid.blocked, dtype=np.uint8).tobytes())
    h.update(repr((grid.shape, float(grid.resolution_m))).encode())
    return h.hexdigest()[:16]


def _load(ref: MapRef) -> GridMap:
    if ref.kind == "plant":
        return plant_map(ref.seed, width_m=ref.size_m, height_m=ref.size_m, resolution_m=ref.resolution_m)
    grid = load_map(ref.path, resolution_m=ref.resolution_m)
    return grid.inflate(ref.inflate_m) if ref.inflate_m else grid


@functools.lru_cache(maxsize=16)
def _build(ref: MapRef) -> GridMap:
    grid = _load(ref)
    if ref.fingerprint is not None and fingerprint(grid) != ref.fingerprint:
        raise SweepError(f"{ref.path}: the map differs from the one the sweep was planned on (fingerprint)")
    return grid


@dataclass(frozen=True)
class Query:
    """One start-goal pair: ``kind`` corner, random or scen, its ``index`` within its entry."""

    kind: str
    index: int
    start: tuple[int, int]
    goal: tuple[int, int]
    seed: int | None = None
    optimal_length: float | None = None


@dataclass(frozen=True)
class Variant:
    """A planner with one point of its parameter grid (``options`` sorted by name)."""

    planner: str
    label: str
    options: tuple[tuple[str, Scalar], ...]
    entry_label: str = ""  # the label before the swept values: grid points 1 and 1.0 are one variant

    def options_dict(self) -> dict[str, Scalar]:
        return dict(self.options)


@dataclass(frozen=True)
class SweepMap:
    """A map of the sweep and the queries run on it."""

    ref: MapRef
    queries: tuple[Query, ...]
    width: int
    height: int


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep: every variant runs every query of every map, ``repeats`` timed runs each."""

    name: str
    seed: int
    repeats: int
    variants: tuple[Variant, ...]
    maps: tuple[SweepMap, ...]
    source: str = ""  # the spec file's absolute path ("" if parsed from data)
    text: str = ""  # the spec file's text: with the same files it reproduces the run

    @property
    def n_trials(self) -> int:
        return len(self.variants) * sum(len(m.queries) for m in self.maps)


# ---------------------------------------------------------------- planners
def _variants(entry: Any, field: str, max_variants: int, seed: int) -> list[Variant]:
    entry = _mapping(entry, field, ("planner", "label", "options", "grid"), ("planner",))
    name = _string(entry["planner"], f"{field}.planner")
    try:
        spec = get_planner(name)
    except PlanningError as exc:
        raise _where(f"{field}.planner", str(exc)) from None
    names = {f.name for f in dataclasses.fields(spec.params_type)}
    label = _string(entry["label"], f"{field}.label") if "label" in entry else name
    fixed: dict[str, Scalar] = {}
    for k, v in _mapping(entry.get("options", {}), f"{field}.options", tuple(sorted(names))).items():
        fixed[k] = _scalar(v, f"{field}.options.{k}")
    grid = _mapping(entry.get("grid", {}), f"{field}.grid", tuple(sorted(names)))
    axes: list[tuple[str, list[Scalar]]] = []
    count = 1
    for k, values in grid.items():
        if k in fixed:
            raise _where(f"{field}.grid.{k}", "is also a fixed option; give it in one place")
        vals = [_scalar(v, f"{field}.grid.{k}[{i}]") for i, v in enumerate(_list(values, f"{field}.grid.{k}"))]
        axes.append((k, vals))
        count *= len(vals)
        if count > max_variants:
            raise _where(f"{field}.grid", f"expands to more than {max_variants} variants")
    if "seed" in names:
        seeds = [fixed["seed"]] if "seed" in fixed else next((vals for k, vals in axes if k == "seed"), None)
        if seeds is None:  # the sweep's seed goes to this planner (sweeps.trials._seeded): it must take it
            try:
                make_params(spec, seed=seed)
            except (PlanningError, TypeError, ValueError, OverflowError) as exc:
                raise _where("seed", f"{_show(str(exc), 200)} (it seeds {field}, {name})") from None
        elif None in seeds:  # an unseeded sampling planner gives another answer every run
            raise _where(f"{field}.options.seed", "must be an integer: a sweep's trials are reproducible "
                         "(leave it out to use the sweep's seed)")  # fmt: skip
    out = []
    for combo in itertools.product(*(vals for _, vals in axes)):
        opts = {**fixed, **{k: v for (k, _), v in zip(axes, combo, strict=True)}}
        try:
            make_params(spec, **opts)  # validates every option of this point of the grid
        except (PlanningError, TypeError, ValueError, OverflowError) as exc:
            where = f"{field}.options" if not axes else f"{field}.grid"
            raise _where(
                where, f"{', '.join(f'{k}={_show(v)}' for k, v in opts.items())}: {_show(str(exc), 200)}"
            ) from None
        swept = ", ".join(f"{k}={v}" for (k, _), v in zip(axes, combo, strict=True))
        out.append(Variant(name, f"{label} ({swept})" if swept else label, tuple(sorted(opts.items())), label))
    return out


# ---------------------------------------------------------------- maps
def _seeds(value: Any, field: str) -> list[int]:
    if isinstance(value, dict):
        r = _mapping(value, field, ("start", "stop"), ("stop",))
        start = _int(r.get("start", 0), f"{field}.start")
        stop = _int(r["stop"], f"{field}.stop")
        if not 0 < stop - start <= _MAX_LIST:
            raise _where(field, f"expected 1 to {_MAX_LIST} seeds (start < stop), got start {start}, stop {stop}")
        return list(range(start, stop))
    return [_int(s, f"{field}[{i}]") for i, s in enumerate(_list(value, field))]


def _map_refs(entry: Any, field: str, base: Path) -> tuple[list[MapRef], str]:
    """The maps of one entry and the field of their recipe (``maps[1].plant``, ``maps[2].file``)."""
    if not isinstance(entry, dict) or sum(k in entry for k in ("plant", "movingai", "file")) != 1:
        raise _where(field, f"expected a mapping with exactly one of plant, movingai, file; got {_show(entry)}")
    if "plant" in entry:
        _mapping(entry, field, ("plant", "queries"))
        p = _mapping(entry["plant"], f"{field}.plant", ("seeds", "size_m", "resolution_m"), ("seeds",))
        size = _number(p.get("size_m", PAPER_SIZE_M), f"{field}.plant.size_m", 0.0, 1e6, open_lo=True)
        res = _number(p.get("resolution_m", PAPER_RESOLUTION_M), f"{field}.plant.resolution_m", 0.0, 1e6, open_lo=True)
        seeds = _seeds(p["seeds"], f"{field}.plant.seeds")
        refs = [MapRef("plant", f"plant-{s} ({size:g} m)", seed=s, size_m=size, resolution_m=res) for s in seeds]
        return refs, f"{field}.plant"
    kind = "movingai" if "movingai" in entry else "file"
    _mapping(entry, field, (kind, "resolution_m", "inflate_m", "queries"))
    path = _path(entry[kind], f"{field}.{kind}", base)
    if kind == "movingai" and path.suffix.lower() != ".map":
        raise _where(f"{field}.movingai", f"expected a Moving AI .map file, got {str(path)!r}")
    res = None
    if "resolution_m" in entry:
        res = _number(entry["resolution_m"], f"{field}.resolution_m", 0.0, 1e6, open_lo=True)
    inflate = _number(entry.get("inflate_m", 0.0), f"{field}.inflate_m", 0.0, 1e6)
    return [MapRef("file", path.name, resolution_m=res, path=str(path.resolve()), inflate_m=inflate)], f"{field}.{kind}"


# ---------------------------------------------------------------- queries
def _free_cell(grid: GridMap, cell: tuple[int, int]) -> bool:
    return grid.in_bounds(cell) and grid.is_free(cell)


@dataclass(frozen=True)
class _QueryItem:
    """One validated entry of a queries list: ``kind`` corner, random or scen."""

    kind: str
    field: str
    count: int = 1  # pairs of a corner or random entry (a scen entry's lines are known once read)
    connected: bool = True
    scen: Any = None  # the scen entry's value, read per map

    @property
    def fixed(self) -> int:
        """The queries this entry gives on every map, known before any map is built (0 for scen)."""
        return 0 if self.kind == "scen" else self.count


def _query_items(items: list[Any], field: str) -> tuple[_QueryItem, ...]:
    """Validate a queries list without any map: what each entry asks for."""
    out = []
    for i, item in enumerate(items):
        f = f"{field}[{i}]"
        if item == "corner" or (isinstance(item, dict) and "corner" in item):
            if isinstance(item, dict):
                _mapping(item, f, ("corner",))
                if item["corner"] is not True:
                    raise _where(f"{f}.corner", f"expected true, got {_show(item['corner'])}")
            out.append(_QueryItem("corner", f))
        elif isinstance(item, dict) and "random" in item:
            _mapping(item, f, ("random",))
            r = item["random"]
            if isinstance(r, dict):
                r = _mapping(r, f"{f}.random", ("count", "connected"), ("count",))
                count = _int(r["count"], f"{f}.random.count", 1, _MAX_LIST)
                connected = _bool(r.get("connected", True), f"{f}.random.connected")
            else:
                count, connected = _int(r, f"{f}.random", 1, _MAX_LIST), True
            out.append(_QueryItem("random", f"{f}.random", count, connected))
        elif isinstance(item, dict) and "scen" in item:
            _mapping(item, f, ("scen",))
            out.append(_QueryItem("scen", f"{f}.scen", 0, scen=item["scen"]))
        else:
            raise _where(f, f"expected corner, {{random: N}} or {{scen: ...}}, got {_show(item)}")
    return tuple(out)


def _queries(
    items: tuple[_QueryItem, ...], grid: GridMap, ref: MapRef, seed: int, base: Path, budget: int, limit: str
) -> list[Query]:
    """The queries of one map; ``budget`` bounds them (``limit`` says which bound, for messages)."""
    out: list[Query] = []
    rng = None  # one stream of random pairs per map: a second {random: N} entry draws new pairs
    corners = drawn = 0
    for item in items:
        if item.kind == "corner":
            s, g = plant_query(grid)
            for what, c in (("start", s), ("goal", g)):
                if not _free_cell(grid, c):
                    raise _where(item.field, f"the corner query's {what} {c} is blocked on {ref.label}")
            out.append(Query("corner", corners, s, g))
            corners += 1
        elif item.kind == "random":
            if item.count > budget - len(out):
                raise _where(item.field, f"the sweep would exceed {limit}")
            if rng is None:
                rng = _random_stream(seed, ref)
            out += _random_queries(grid, rng, seed, drawn, item.count, item.connected, item.field, ref)
            drawn += item.count
        else:
            out += _scen_queries(item.scen, item.field, grid, ref, base, budget - len(out), limit)
        if len(out) > budget:
            raise _where(item.field, f"the sweep would exceed {limit}")
    return out


def _random_stream(seed: int, ref: MapRef) -> np.random.Generator:
    """One stream per (sweep seed, map): adding a map never changes another map's queries."""
    return np.random.default_rng([seed, zlib.crc32(repr(sorted(ref.identity().items())).encode())])


def _random_queries(
    grid: GridMap, rng: np.random.Generator, seed: int, index0: int, count: int, connected: bool, field: str,
    ref: MapRef,
) -> list[Query]:
    """``count`` random pairs from ``rng``, numbered from ``index0``."""
    from scipy import ndimage

    if grid.width * grid.height > _LEAN_DRAW_CELLS:
        return _random_queries_lean(grid, rng, seed, index0, count, connected, field, ref)
    free = np.flatnonzero(~grid.blocked.ravel())
    if free.size == 0:
        raise _where(field, f"{ref.label} has no free cell")
    if connected:
        # 8-connected moves that never cut a corner reach exactly the 4-connected component
        labels = ndimage.label(~grid.blocked)[0].ravel()[free]
        order = np.argsort(labels, kind="stable")
        first = np.searchsorted(labels[order], labels, side="left")
        size = np.searchsorted(labels[order], labels, side="right") - first
    w = grid.width
    out = []
    for i in range(index0, index0 + count):
        ia = int(rng.integers(free.size))
        ib = int(order[first[ia] + rng.integers(size[ia])]) if connected else int(rng.integers(free.size))
        a, b = int(free[ia]), int(free[ib])
        out.append(Query("random", i, (a % w, a // w), (b % w, b // w), seed=seed))
    return out


#: maps above this many cells draw their random queries row by row (sweeps._draw): the same cells,
#: without the arrays over every free cell (8 GB for a 16000 x 16000 map)
_LEAN_DRAW_CELLS = 2**22


def _random_queries_lean(
    grid: GridMap, rng: np.random.Generator, seed: int, index0: int, count: int, connected: bool, field: str,
    ref: MapRef,
) -> list[Query]:
    """:func:`_random_queries` for huge maps: the same draws from ``rng``, the same pairs."""
    from petropath.sweeps._draw import FreeCells

    cells = FreeCells(grid.blocked, connected)
    if cells.count == 0:
        raise _where(field, f"{ref.label} has no free cell")
    out = []
    for i in range(index0, index0 + count):
        a = cells.at(int(rng.integers(cells.count)))
        if connected:
            b = cells.in_component(a, int(rng.integers(cells.component_size(a))))
        else:
            b = cells.at(int(rng.integers(cells.count)))
        out.append(Query("random", i, a, b, seed=seed))
    return out


def _scen_queries(
    value: Any, field: str, grid: GridMap, ref: MapRef, base: Path, budget: int, bound: str
) -> list[Query]:
    if value is True:
        value = {}
    cfg = _mapping(value, field, ("file", "limit", "first"))
    if "file" in cfg:
        path = _path(cfg["file"], f"{field}.file", base)
    elif ref.path is not None:
        path = Path(ref.path + ".scen")
    else:
        raise _where(f"{field}.file", "a plant map has no .scen file; give one")
    limit = _int(cfg.get("limit", _MAX_LIST), f"{field}.limit", 1, _MAX_LIST)
    first = _int(cfg.get("first", 0), f"{field}.first", 0, 10**9)
    try:
        scen = read_movingai_scen(path)[first : first + limit]
    except MapFormatError as exc:
        raise _file_error(f"{field}.file", exc) from None
    if not scen:
        raise _where(field, f"{path.name} has no scenario lines from line {first}")
    if len(scen) > budget:
        raise _where(f"{field}.limit", f"the sweep would exceed {bound}")
    map_name = Path(ref.path).name if ref.path is not None else None
    out = []
    for i, s in enumerate(scen):
        if map_name is not None and s.map_name and s.map_name != map_name:  # a scen of another map
            raise _where(
                field, f"{path.name} line {first + i + 2} is for the map {_show(s.map_name)}, not {_show(map_name)}"
            )
        if (s.width, s.height) != (grid.width, grid.height):
            raise _where(
                field,
                f"{path.name} line {first + i + 2} is for a {s.width}x{s.height} map, "
                f"{ref.label} is {grid.width}x{grid.height}",
            )
        for what, c in (("start", s.start), ("goal", s.goal)):
            if not _free_cell(grid, c):
                raise _where(field, f"{path.name} line {first + i + 2}: {what} {c} is off the map or blocked")
        out.append(Query("scen", first + i, s.start, s.goal, optimal_length=s.optimal_length))
    return out


# ---------------------------------------------------------------- the loader
def _recipe_cells(ref: MapRef, field: str) -> int:
    """The cells ``ref`` will have, from its recipe alone (plant size / resolution, a file's header)."""
    if ref.kind == "plant":
        lo, hi = RESOLUTION_RANGE_M
        if not lo <= ref.resolution_m <= hi:
            raise _where(f"{field}.resolution_m", f"expected a number in [{lo:g}, {hi:g}], got {ref.resolution_m!r}")
        n = int(round(ref.size_m / ref.resolution_m))
        try:
            return check_cells(n, n, "plant map")
        except PlanningError as exc:
            raise _where(field, str(exc)) from None
    try:
        return map_cells(ref.path)
    except MapFormatError as exc:
        raise _file_error(field, exc) from None


def parse_sweep_spec(
    data: Any,
    *,
    base_dir: str | os.PathLike = ".",
    max_trials: int = MAX_TRIALS,
    max_maps: int = MAX_MAPS,
    max_total_cells: int = MAX_TOTAL_CELLS,
    max_queries: int = MAX_QUERIES,
) -> SweepSpec:
    """Validate a parsed spec (a mapping, as from YAML) and resolve it: maps loaded, queries drawn.

    ``max_trials``, ``max_maps``, ``max_total_cells`` (of all maps) and ``max_queries`` (of all
    maps) bound the work the spec may ask for; all are checked before any map is built or any
    random query drawn (a scen entry's lines count once its file is read).

    Raises
    ------
    SweepSpecError
        Naming the first bad field; map files that do not load raise ``MapFormatError``.
    """
    base = Path(base_dir)
    top = _mapping(data, "spec", ("name", "seed", "repeats", "planners", "maps", "queries"), ("planners", "maps"))
    name = _string(top["name"], "name") if "name" in top else "sweep"
    seed = _int(top.get("seed", 0), "seed")
    repeats = _int(top.get("repeats", 1), "repeats", 1, 100)
    variants: list[Variant] = []
    for i, entry in enumerate(_list(top["planners"], "planners", max_len=1000)):
        cap = min(max_trials, MAX_VARIANTS) - len(variants)
        variants += _variants(entry, f"planners[{i}]", max(cap, 0), seed)
        if len(variants) > min(max_trials, MAX_VARIANTS):
            raise _where("planners", f"more than {min(max_trials, MAX_VARIANTS)} variants")
    default_queries = _list(top["queries"], "queries", max_len=1000) if "queries" in top else None
    # first every map's recipe and queries (cheap), so the size of the sweep is known before building
    default_items = _query_items(default_queries, "queries") if default_queries is not None else None
    entries = []
    n_maps = cells = n_queries = 0
    for i, entry in enumerate(_list(top["maps"], "maps", max_len=10_000)):
        f = f"maps[{i}]"
        refs, where = _map_refs(entry, f, base)
        n_maps += len(refs)
        if n_maps > max_maps:
            raise _where("maps", f"the sweep would build more than {max_maps} maps")
        if "queries" in entry:
            items = _query_items(_list(entry["queries"], f"{f}.queries", max_len=1000), f"{f}.queries")
            qfield = f"{f}.queries"
        elif default_items is not None:
            items, qfield = default_items, "queries"
        elif refs[0].kind == "plant":
            items, qfield = (_QueryItem("corner", f"{f}.queries[0]"),), f"{f}.queries"
        else:
            raise _where(f"{f}.queries", "a map file needs queries (here or at the top level)")
        for ref in refs:  # from the recipes: 10,000 maps each within the cell limit loaded for hours
            cells += _recipe_cells(ref, where)
            if cells > max_total_cells:
                raise _where(where, f"the sweep's maps would hold more than {max_total_cells} cells in all")
        n_queries += len(refs) * sum(item.fixed for item in items)  # before any pair is drawn
        if n_queries > max_queries:
            raise _where(qfield, f"the sweep would have more than {max_queries} queries")
        if n_queries * len(variants) > max_trials:
            raise _where(qfield, f"the sweep would exceed {max_trials} trials")
        entries.append((where, refs, items, qfield))
    maps: list[SweepMap] = []
    # queries the whole sweep may still hold (scen lines are counted as their files are read)
    budget, bound = max_trials // len(variants), f"{max_trials} trials"
    if max_queries < budget:
        budget, bound = max_queries, f"{max_queries} queries"
    for where, refs, items, qfield in entries:
        for ref in refs:
            try:
                grid = _load(ref)
            except PlanningError as exc:
                raise (_file_error(where, exc) if ref.kind == "file" else _where(where, str(exc))) from None
            if ref.kind == "file":
                ref = dataclasses.replace(ref, fingerprint=fingerprint(grid), label=grid.name or ref.label)
            qs = _queries(items, grid, ref, seed, base, budget, bound)
            budget -= len(qs)
            if budget < 0:
                raise _where(qfield, f"the sweep would exceed {bound}")
            maps.append(SweepMap(ref, tuple(qs), grid.width, grid.height))
    return SweepSpec(name, seed, repeats, tuple(variants), tuple(maps))


def load_sweep_spec(path: str | os.PathLike, **limits: int) -> SweepSpec:
    """Read a YAML sweep spec and validate it (see :func:`parse_sweep_spec`; ``limits``: its
    ``max_trials``, ``max_maps``, ``max_total_cells``, ``max_queries``).

    Raises only :class:`~petropath.errors.PlanningError` subclasses, whatever the file holds.
    """

    from petropath._yaml import describe_error, safe_load

    p = Path(path)
    if p.exists() and not p.is_file():  # a FIFO blocked the open for ever
        raise SweepSpecError(f"{p}: not a regular file")
    try:
        with open(p, "rb") as f:
            raw = f.read(MAX_SPEC_BYTES + 1)
    except OSError as exc:
        raise SweepSpecError(f"{p}: cannot read the sweep spec ({exc.strerror or exc})") from None
    if len(raw) > MAX_SPEC_BYTES:
        raise SweepSpecError(f"{p}: a sweep spec is at most {MAX_SPEC_BYTES} bytes")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise SweepSpecError(f"{p}: not UTF-8 text") from None
    try:
        data = safe_load(text)
    except ValueError as exc:
        if "int_max_str_digits" not in str(exc):
            raise SweepSpecError(f"{p}: not valid YAML ({describe_error(exc)[:200]})") from None
        # Python's own advice (sys.set_int_max_str_digits) is no help to a spec's author
        raise SweepSpecError(
            f"{p}: a number in the spec is too long (more than {sys.get_int_max_str_digits()} digits)"
        ) from None
    except Exception as exc:  # the YAML parser's boundary: anything it raises means "not a spec"
        raise SweepSpecError(f"{p}: not valid YAML ({describe_error(exc)[:200]})") from None
    try:
        spec = parse_sweep_spec(data, base_dir=p.parent, **limits)
    except RecursionError:
        raise SweepSpecError(f"{p}: nested too deeply") from None
    return dataclasses.replace(spec, source=str(p.resolve()), text=text)
