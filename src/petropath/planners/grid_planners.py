"""Grid planners on the one compiled search loop: A*, Dijkstra and Theta*.

The paper's variants (corner constraint, interval step, direction guidance) are options of
these planners (see :class:`~petropath.planners.params.GridSearchParams`), and its two presets,
``improved_astar`` and ``paper_astar``, are registered in :mod:`petropath.planners.presets`.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import time
from dataclasses import dataclass

import numpy as np
from numba import njit

from petropath._validate import refuse_unknown_fields
from petropath.errors import InvalidGoal, InvalidStart
from petropath.maps.grid import Cell, GridMap
from petropath.planners.params import AStarParams, GridSearchParams, _f
from petropath.planners.registry import register
from petropath.planners.result import PlanResult, Status
from petropath.search import _kernel as k
from petropath.search._common import ST_EXPANSION_LIMIT, ST_SUCCESS, ST_TIMEOUT, STATUS
from petropath.search.enclosure import FLOOD_CELLS, goal_enclosed
from petropath.search.field import clear_table, padded_index, reverse_table
from petropath.search.heuristics import H_TABLE
from petropath.search.jump_bits import convex_corners
from petropath.search.scratch import scratch
from petropath.search.spec import SearchSpec, check_options, make_spec, readonly

__all__ = ["run_grid_search", "spec_for", "ThetaStarParams", "JPSParams"]


@njit(cache=True)
def _path_outputs(path, ox, oy, res, height):
    """World coordinates (m, y up; :meth:`GridMap.cells_to_world`) and Euclidean length (cells)
    of a kernel path, in one compiled pass (these tiny arrays cost more in numpy call overhead
    than in arithmetic)."""
    n = path.shape[0]
    out = np.empty((n, 2))
    length = 0.0 if n > 0 else np.inf
    for i in range(n):
        out[i, 0] = ox + (path[i, 0] + 0.5) * res
        out[i, 1] = oy + (height - path[i, 1] - 0.5) * res
        if i > 0:
            dx = float(path[i, 0] - path[i - 1, 0])
            dy = float(path[i, 1] - path[i - 1, 1])
            length += np.sqrt(dx * dx + dy * dy)
    return out, length


@functools.cache
def _compiled() -> bool:
    """Load (or compile) the kernel once per process, so no result's time_s includes it."""
    tiny = GridMap(np.zeros((3, 3), bool))
    # with a time limit: the kernel's clock (an objmode call) cost 40-70 ms on its first call,
    # which the first time-limited query of a process paid before its own clock started
    spec = make_spec(tiny, time_limit_s=3600.0)
    k.grid_search(spec, 0, 0, 2, 2, *k.new_scratch(spec.blocked, spec.n_headings))
    convex_corners(tiny.padded_blocked)
    goal_enclosed(k.new_scratch(tiny.padded_blocked)[0], 5, 6, 18, 16)
    return True


@functools.cache
def _compiled_table() -> bool:
    """Load the reverse search of ``grid_distance`` once, only in processes that use it."""
    tiny = GridMap(np.zeros((3, 3), bool))
    _, mark, _, _, _, touched = reverse_table(tiny, (0, 0), (2, 2), mark=k.new_scratch(tiny.padded_blocked)[0])
    clear_table(mark, touched)
    return True


#: maps of at least this many cells first try to prove an enclosed goal unreachable
#: (:func:`petropath.search.enclosure.goal_enclosed`; on smaller maps a failing search is cheap)
ENCLOSURE_MIN_CELLS = 1_000_000

#: option sets remembered per map by :func:`spec_for`
_SPEC_MEMO_SIZE = 32


def spec_for(
    grid: GridMap,
    params: GridSearchParams,
    *,
    heuristic: str = "zero",
    heuristic_weight: float = 1.0,
    any_angle: bool = False,
    jump_points: bool = False,
) -> SearchSpec:
    """The :class:`~petropath.search.spec.SearchSpec` of a planner's parameters on ``grid``.

    Kept per map for the last few option sets: building and validating a spec is a quarter of
    the time of a trivial query (measured 8 of 37 us on Moving AI ``arena``), and a map and its
    frozen parameters always give the same spec.
    """
    memo = grid.derived("spec_memo", lambda _: {})
    key = (params, heuristic, heuristic_weight, any_angle, jump_points)
    try:
        spec = memo.get(key)
    except TypeError:  # unhashable parameters: build every time
        return _build_spec(grid, params, heuristic, heuristic_weight, any_angle, jump_points)
    if spec is None:
        if len(memo) >= _SPEC_MEMO_SIZE:
            memo.clear()  # many option sets (e.g. varying time limits): no unbounded growth
        spec = memo[key] = _build_spec(grid, params, heuristic, heuristic_weight, any_angle, jump_points)
    return spec


def _build_spec(grid, params, heuristic, heuristic_weight, any_angle, jump_points) -> SearchSpec:
    return make_spec(
        grid,
        connectivity=params.connectivity,
        max_turn_deg=params.max_turn_deg,
        turn_penalty=params.turn_penalty,
        start_heading_deg=params.start_heading_deg,
        step_cells=params.step_cells,
        max_step_cells=params.max_step_cells,
        heuristic=heuristic,
        heuristic_weight=heuristic_weight,
        any_angle=any_angle,
        jump_points=jump_points,
        max_expansions=params.max_expansions,
        time_limit_s=params.time_limit_s,
    )


#: convex obstacle corners per free cell from which jump point search does not pay: jumps end at a
#: forced neighbour every few cells, so it expands about as many nodes as A* and its scans cost
#: more (benchmarks/peers.py: JPS 1.02-1.19x A* on random512-10-0, 0.32 corners per free cell, and
#: on the seeded 20-40 % dense maps, higher still; 0.001-0.05 on every Moving AI room, maze and
#: city map and every plant map, where JPS takes 0.01-0.7x A*'s time)
JUMP_CORNER_DENSITY = 0.15
#: most bytes of jump bit lines per map cell (a square map needs 0.25; sides 15 to 1 about 2)
JUMP_BITS_BYTES_PER_CELL = 2


def jumping_pays(grid: GridMap) -> bool:
    """True when ``grid`` has fewer than :data:`JUMP_CORNER_DENSITY` convex obstacle corners (grid
    vertices with exactly one blocked cell of four; the map's edge counts as blocked) per free
    cell, and its jump bit lines take at most :data:`JUMP_BITS_BYTES_PER_CELL` (or 1 MiB): then ``jps``
    jumps; else it runs plain A*, which finds the same optimal cost (faster on cluttered maps;
    ``result.extra["jump_points"]`` is False). Computed once per map and kept on it."""
    cells = grid.height * grid.width
    # a small map's lines are mostly padding words: a floor of 1 MiB keeps it jumping
    return jump_bits_bytes(grid.height, grid.width) <= max(JUMP_BITS_BYTES_PER_CELL * cells, 2**20) and (
        grid.derived("jumping_pays", _count_corners)
    )


def jump_bits_bytes(height: int, width: int) -> int:
    """Size of :func:`petropath.search.jump_bits.build_jump_bits`'s lines for a map of this shape:
    every padded row and column is as long as the longer side, so it grows with the square of
    that side (a 1 x 4,000,000 map: 2e12 bytes)."""
    hp, wp = height + 2, width + 2
    return (hp + wp) * ((max(hp, wp) + 63) // 64 + 1) * 8


def _count_corners(grid: GridMap) -> bool:
    corners, free = convex_corners(grid.padded_blocked)
    return bool(corners < JUMP_CORNER_DENSITY * max(free, 1))


def run_grid_search(
    grid: GridMap,
    start: Cell,
    goal: Cell,
    params: GridSearchParams,
    *,
    planner: str,
    heuristic: str = "zero",
    heuristic_weight: float = 1.0,
    any_angle: bool = False,
    jump_points: bool = False,
) -> PlanResult:
    """Validate the query, run the kernel, and wrap its answer in a :class:`PlanResult`."""
    start = grid.check_cell(start, "start", error=InvalidStart)
    goal = grid.check_cell(goal, "goal", error=InvalidGoal)
    extra: dict[str, object] = {}
    _compiled()
    # the clock includes the spec: its per-map tables (the clearance map of adaptive steps, jump
    # bit lines, whether jumping pays; cached on the map) are part of the first query's work, and
    # of its time limit (adaptive steps on a 64 M-cell map spent 10 s there under
    # time_limit_s=0.5); not compilation
    t_spec = time.perf_counter()
    if jump_points and not grid.has_cost and not jumping_pays(grid):  # a cost layer is refused below
        jump_points = False  # same optimal cost, found faster by plain A* on this map
        extra["jump_points"] = False
    spec = spec_for(
        grid,
        params,
        heuristic=heuristic,
        heuristic_weight=heuristic_weight,
        any_angle=any_angle,
        jump_points=jump_points,
    )
    spec_s = time.perf_counter() - t_spec
    if spec.heuristic_id == H_TABLE:
        _compiled_table()
    t0 = time.perf_counter() - spec_s
    if spec.time_limit_s > 0 and spec.heuristic_id != H_TABLE:
        left = spec.time_limit_s - (time.perf_counter() - t0)
        if left <= 0:
            r = _no_search(grid, start, goal, params, planner, Status.TIMEOUT, time.perf_counter() - t0, extra)
            return dataclasses.replace(r, reason=f"{r.reason}, in building the search's per-map tables")
        spec = spec._replace(time_limit_s=left)
    if grid.width * grid.height >= ENCLOSURE_MIN_CELLS and start != goal:
        # a large map: prove an enclosed goal unreachable from a small flood, not by a search of
        # everything the start reaches (search/enclosure.py)
        with scratch(grid) as (fmark, _):
            s, g = padded_index(grid, start), padded_index(grid, goal)
            region = goal_enclosed(fmark, grid.width + 2, s, g, FLOOD_CELLS)
        if region > 0:
            r = _no_search(grid, start, goal, params, planner, Status.NO_PATH, time.perf_counter() - t0, extra)
            why = f"the goal's region of free cells ({region} cells) does not hold the start: no path"
            return dataclasses.replace(r, reason=why)
    with contextlib.ExitStack() as held:
        if spec.heuristic_id == H_TABLE:
            # the reverse search is bounded by the query's own limits (it ran unbounded: 0.4-1.1 s
            # on a 4000 x 4000 map under time_limit_s=0.05, 1.9 M cells under max_expansions=1);
            # its table lives in a scratch array from the map's pool, cleared after the forward
            # search (a fresh copy of the map per query was 21 ms of a 24 ms query on 6000 x 6000)
            hmark, _ = held.enter_context(scratch(grid))
            table, valid, settled, reached, limited, touched = reverse_table(
                grid, goal, start, params.connectivity,
                max_settled=params.max_expansions or 0, time_limit_s=params.time_limit_s or 0.0, mark=hmark,
            )  # fmt: skip
            held.callback(clear_table, hmark, touched)
            extra["heuristic_expanded"] = settled
            if limited:
                extra["heuristic_limited"] = True
                status = Status.TIMEOUT if limited == 1 else Status.EXPANSION_LIMIT
                r = _no_search(grid, start, goal, params, planner, status, time.perf_counter() - t0, extra)
                return dataclasses.replace(r, reason=f"{r.reason}, in the grid_distance heuristic's reverse search")
            if not reached:  # the reverse search proved the goal unreachable
                return _no_search(grid, start, goal, params, planner, Status.NO_PATH, time.perf_counter() - t0, extra)
            limit = spec.time_limit_s
            if limit > 0:
                left = limit - (time.perf_counter() - t0)
                if left <= 0:
                    elapsed = time.perf_counter() - t0
                    return _no_search(grid, start, goal, params, planner, Status.TIMEOUT, elapsed, extra)
                spec = spec._replace(time_limit_s=left)
            spec = spec._replace(h_table=readonly(table), h_valid=readonly(valid))
        with scratch(grid, spec.n_headings) as (mark, hc):
            status, path, cost, expanded, explored = k.grid_search(spec, *start, *goal, mark, hc)
    explored = k.explored_mask(grid.shape, explored)
    if any_angle and status == ST_SUCCESS:
        # Lazy Theta* can (rarely) close a cell through a worse fallback parent and end above
        # the 8-connected optimum; an A* bounded by its cost finds a cheaper grid path exactly
        # when one exists, and expands only the states with f below that cost.
        # it shares the query's limits (it ran unbounded after them); cut short, the path stands
        # unchecked and says so
        left_s = params.time_limit_s - (time.perf_counter() - t0) if params.time_limit_s else None
        left_n = params.max_expansions - int(expanded) if params.max_expansions else None
        if (left_s is not None and left_s <= 0) or (left_n is not None and left_n <= 0):
            c_status, c_expanded = ST_TIMEOUT if left_s is not None and left_s <= 0 else ST_EXPANSION_LIMIT, 0
        else:
            check = make_spec(
                grid, heuristic="octile", cost_bound=float(cost) - 1e-9, max_expansions=left_n, time_limit_s=left_s
            )
            with scratch(grid, check.n_headings) as (mark, hc):
                c_status, c_path, c_cost, c_expanded, _ = k.grid_search(check, *start, *goal, mark, hc)
        extra["grid_check_expanded"] = int(c_expanded)
        expanded = int(expanded) + int(c_expanded)
        if c_status in (ST_TIMEOUT, ST_EXPANSION_LIMIT):
            extra["grid_check_cut_short"] = True
        elif c_status == ST_SUCCESS and c_cost < cost:
            path, cost = _vertices(c_path), c_cost
            extra["grid_fallback"] = True
    elapsed = time.perf_counter() - t0
    result = _result(
        grid, start, goal, params, planner, STATUS[int(status)], path, cost, expanded, explored, elapsed, extra
    )
    if extra.get("grid_check_cut_short"):
        why = "the check against the 8-connected optimum was cut short by the limit"
        result = dataclasses.replace(result, reason=f"{result.reason} ({why})")
    return result


def _vertices(path: np.ndarray) -> np.ndarray:
    """The turning points of a unit-step path (start, every change of direction, goal)."""
    if len(path) <= 2:
        return path
    d = np.diff(path, axis=0)
    turn = np.any(d[1:] != d[:-1], axis=1)
    return np.concatenate([path[:1], path[1:-1][turn], path[-1:]])


def _result(grid, start, goal, params, planner, status, path, cost, expanded, explored, elapsed, extra) -> PlanResult:
    """Wrap a search outcome (``path`` empty unless success) in a :class:`PlanResult`."""
    path_m, length = _path_outputs(path, *grid.origin_m, grid.resolution_m, grid.height)
    return PlanResult(
        status=status,
        reason=_reason(status, params, int(expanded), params.heading_aware),
        path=path,
        path_m=path_m,
        length=length,
        length_m=length * grid.resolution_m,
        cost=float(cost),
        expanded=int(expanded),
        explored=explored,
        time_s=elapsed,
        planner=planner,
        params=params,
        start=start,
        goal=goal,
        extra=extra,
        grid=grid,
    )


def _no_search(grid, start, goal, params, planner, status, elapsed, extra) -> PlanResult:
    """The result of a query decided before the main search (no path proven, or out of time)."""
    empty = np.zeros((0, 2), np.int64)
    return _result(
        grid, start, goal, params, planner, status, empty, np.inf, 0, np.zeros(grid.shape, bool), elapsed, extra
    )


def _reason(status: Status, params: GridSearchParams, expanded: int, heading_aware: bool) -> str:
    if status is Status.SUCCESS:
        return "reached the goal"
    if status is Status.TIMEOUT:
        return f"time limit of {params.time_limit_s} s reached after {expanded} expansions"
    if status is Status.EXPANSION_LIMIT:
        return f"expansion limit of {params.max_expansions} reached"
    what = ["no path"]
    if heading_aware and params.max_turn_deg is not None:
        what.append(f"that turns at most {params.max_turn_deg} degrees per vertex")
    if params.step_cells != 1:
        what.append(f"on the step-{params.step_cells} lattice")
    return " ".join(what) + f" connects start and goal ({expanded} states searched)"


def _astar_solver(name: str, *, any_angle: bool = False, jump_points: bool = False):
    """The solve function of an A*-family planner registered as ``name``."""

    def solve(grid: GridMap, start: Cell, goal: Cell, params: AStarParams) -> PlanResult:
        return run_grid_search(
            grid,
            start,
            goal,
            params,
            planner=name,
            heuristic=params.heuristic_name,
            heuristic_weight=params.heuristic_weight,
            any_angle=any_angle,
            jump_points=jump_points,
        )

    solve.__name__ = f"solve_{name}"
    solve.__doc__ = f"Plan with {name} (see its parameters dataclass)."
    return solve


register("astar", AStarParams, "A* on the grid (8- or 4-connected), with the paper's options")(_astar_solver("astar"))


@register("dijkstra", GridSearchParams, "Dijkstra (A* with a zero heuristic): the exact baseline")
def solve_dijkstra(grid: GridMap, start: Cell, goal: Cell, params: GridSearchParams) -> PlanResult:
    return run_grid_search(grid, start, goal, params, planner="dijkstra")


def _check_model(params: AStarParams, **model: bool) -> None:
    """Refuse, on construction, the options a successor model cannot take (the rules of
    :func:`~petropath.search.spec.check_options`; the map's cost layer is checked per query)."""
    check_options(
        connectivity=params.connectivity,
        max_turn_deg=params.max_turn_deg,
        turn_penalty=params.turn_penalty,
        start_heading_deg=params.start_heading_deg,
        step_cells=params.step_cells,
        heuristic=params.heuristic_name,
        **model,
    )


@refuse_unknown_fields()
@dataclass(frozen=True)
class ThetaStarParams(AStarParams):
    """Theta* (the lazy variant): successors take their grandparent as parent when in line of sight.

    The line of sight is assumed when a state is reached and checked once when it is expanded
    (Nash, Koenig and Tovey 2010), with the best closed grid neighbour as the fallback parent.

    Any-angle paths, never longer than the 8-connected optimum: Lazy Theta* alone can end above
    it (on about 0.1 % of small random queries, when a cell is closed through a worse fallback
    parent), so its cost bounds one octile A* afterwards, which expands only the states with f
    below that cost and replaces the path when it finds a cheaper grid path
    (``extra["grid_fallback"]``). Heading, step and connectivity options do not apply, nor a
    cost layer. The default heuristic is euclidean: octile can overestimate an any-angle distance.
    """

    heuristic: str | None = _f("euclidean", "distance to the goal (euclidean is the admissible one here)")

    def __post_init__(self) -> None:
        super().__post_init__()
        _check_model(self, any_angle=True)


@refuse_unknown_fields()
@dataclass(frozen=True)
class JPSParams(AStarParams):
    """Jump point search: exact 8-connected A* (same optimal cost) with pruned, jumping successors.

    The no-corner-cutting variant of Harabor and Grastien (2011): a diagonal needs both orthogonal
    cells free, as everywhere in petropath. Path vertices are the jump points (straight or
    diagonal runs between them). Heading, step and connectivity options do not apply, nor a cost
    layer (jumping assumes every cell costs the same).
    """

    def __post_init__(self) -> None:
        super().__post_init__()
        _check_model(self, jump_points=True)


register("theta_star", ThetaStarParams, "Theta*: any-angle A* with line-of-sight parents")(
    _astar_solver("theta_star", any_angle=True)
)
register("jps", JPSParams, "Jump point search: exact 8-connected A* with far fewer expansions")(
    _astar_solver("jps", jump_points=True)
)
