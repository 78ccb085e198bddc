"""Grid planners on the one compiled search loop: A*, Dijkstra and Theta*.

The paper's variants (corner constraint, interval step, direction guidance) are options of
these planners (see :class:`~petropath.planners.params.GridSearchParams`), and its two presets,
``improved_astar`` and ``paper_astar``, are registered in :mod:`petropath.planners.presets`.
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass

import numpy as np
from numba import njit

from petropath.errors import InvalidGoal, InvalidMap, InvalidParameter, InvalidStart
from petropath.maps.grid import Cell, GridMap
from petropath.planners.params import AStarParams, GridSearchParams, _f
from petropath.planners.registry import register
from petropath.planners.result import PlanResult, Status
from petropath.search import _kernel as k
from petropath.search._common import STATUS
from petropath.search.heuristics import heuristic_id

__all__ = ["run_grid_search", "adaptive_steps", "ThetaStarParams", "JPSParams"]


def adaptive_steps(grid: GridMap, max_step_cells: int) -> np.ndarray:
    """Per-cell step (int32, padded layout) from the clearance map: the paper's future work.

    A straight move of s cells from a cell whose clearance is c cells stays inside the free disc
    when s < c, so the step is ``clip(ceil(c) - 1, 1, max_step_cells)``: long strides in open
    floor, single cells beside equipment. (Every move is still checked cell by cell.)
    """
    c = grid.clearance_cells
    steps = np.clip(np.ceil(c) - 1, 1, max_step_cells).astype(np.int32)
    return np.pad(steps, 1, constant_values=1).ravel()


def _heading_index(deg: int | None) -> int:
    """Kernel direction index for a world heading (counter-clockwise, y up); -1 for None."""
    if deg is None:
        return -1
    return int(round(-deg / 45.0)) % 8


#: the kernel stores states as int32 (parents, heap, stack)
_MAX_STATES = 2**31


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
    k.grid_search(
        tiny.padded_blocked, np.ones(1, np.int32), 1, 1, 4, 0.0, 0, 1.0, 0, 0, 2, 2, -1, False, False, 0, 1.0,
        np.empty(1), np.empty(1),
    )  # fmt: skip
    return True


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
    if params.step_cells == "adaptive":
        steps = adaptive_steps(grid, params.max_step_cells)
    else:
        steps = np.array([params.step_cells], dtype=np.int32)
    heading_aware = params.heading_aware
    n_states = (grid.height + 2) * (grid.width + 2) * (8 if heading_aware else 1)
    if n_states >= _MAX_STATES:
        raise InvalidMap(
            f"a {grid.width} x {grid.height} map has {n_states} search states"
            f"{' with headings' if heading_aware else ''}; the kernel indexes at most {_MAX_STATES - 1}"
        )
    max_turn = params.max_turn_deg if params.max_turn_deg is not None else 180
    dir_stride = 1 if params.connectivity == 8 else 2
    hid = heuristic_id(heuristic)
    time_limit = float(params.time_limit_s or 0.0)
    extra: dict[str, object] = {}
    _compiled()
    t0 = time.perf_counter()
    h_table = np.empty(1)
    if hid == k.H_TABLE:
        h_table = _grid_distance_to(grid, start, goal, dir_stride, extra)
        if h_table is None:  # the reverse search proved the goal unreachable
            return _no_search(grid, start, goal, params, planner, Status.NO_PATH, time.perf_counter() - t0, extra)
        if time_limit and time.perf_counter() - t0 >= time_limit:
            return _no_search(grid, start, goal, params, planner, Status.TIMEOUT, time.perf_counter() - t0, extra)
        if time_limit:
            time_limit -= time.perf_counter() - t0
    status, path, cost, expanded, explored = k.grid_search(
        grid.padded_blocked,
        steps,
        dir_stride,
        8 if heading_aware else 1,
        max_turn // 45,
        float(params.turn_penalty),
        hid,
        float(heuristic_weight),
        start[0],
        start[1],
        goal[0],
        goal[1],
        _heading_index(params.start_heading_deg),
        bool(any_angle),
        bool(jump_points),
        params.max_expansions or 0,
        time_limit,
        h_table,
        np.empty(1),
    )
    elapsed = time.perf_counter() - t0
    return _result(
        grid, start, goal, params, planner, STATUS[int(status)], path, cost, expanded, explored, elapsed, extra
    )


def _grid_distance_to(grid: GridMap, start: Cell, goal: Cell, dir_stride: int, extra: dict) -> np.ndarray | None:
    """The plain-grid distance to ``goal`` of every cell a reverse search closes; -1 elsewhere.

    One plain A* from the goal to the start (moves are symmetric, so distances *from* the goal
    are distances *to* it). The forward kernel bounds the other cells by max(octile to the
    goal, C - octile to the start), C the start's distance (``_kernel._table_bound``): admissible
    and consistent. Costs one plain search; None when it proves the start cannot reach the goal.
    """
    table = np.full(grid.padded_blocked.size, -1.0)  # -1: not closed, the kernel bounds it
    status, _, _, expanded, _ = k.grid_search(
        grid.padded_blocked, np.ones(1, np.int32), dir_stride, 1, 4, 0.0,
        k.H_OCTILE, 1.0,
        goal[0], goal[1], start[0], start[1], -1, False, False, 0, 0.0, np.empty(1), table,
    )  # fmt: skip
    extra["heuristic_expanded"] = int(expanded)
    return table if status == k.ST_SUCCESS else None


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


def _require_plain_moves(params: GridSearchParams, planner: str) -> None:
    """Reject the heading, step and connectivity options for planners defined on plain 8-moves."""
    if params.heading_aware or params.step_cells != 1 or params.connectivity != 8:
        raise InvalidParameter(
            f"{planner} takes no heading, step or connectivity options "
            "(max_turn_deg, turn_penalty, start_heading_deg, step_cells, connectivity)"
        )


@dataclass(frozen=True)
class ThetaStarParams(AStarParams):
    """Theta* (the lazy variant): successors take their grandparent as parent when in line of sight.

    The line of sight is assumed when a state is reached and checked once when it is expanded
    (Nash, Koenig and Tovey 2010), with the best closed grid neighbour as the fallback parent.

    Any-angle paths, no longer than the 8-connected optimum on every test map and query (a
    grid move is always one of the candidates). Heading and step options do not apply. The
    default heuristic is euclidean: octile can overestimate an any-angle distance.
    """

    heuristic: str | None = _f("euclidean", "distance to the goal (euclidean is the admissible one here)")

    def __post_init__(self) -> None:
        super().__post_init__()
        _require_plain_moves(self, "theta_star")
        if self.heuristic == "grid_distance":
            raise InvalidParameter(
                "theta_star cannot use grid_distance: any-angle paths are shorter than grid paths, "
                "so it would overestimate; use euclidean"
            )


@dataclass(frozen=True)
class JPSParams(AStarParams):
    """Jump point search: exact 8-connected A* (same optimal cost) with pruned, jumping successors.

    The no-corner-cutting variant of Harabor and Grastien (2011): a diagonal needs both orthogonal
    cells free, as everywhere in petropath. Path vertices are the jump points (straight or
    diagonal runs between them). Heading and step options do not apply.
    """

    def __post_init__(self) -> None:
        super().__post_init__()
        _require_plain_moves(self, "jps")


register("theta_star", ThetaStarParams, "Theta*: any-angle A* with line-of-sight parents")(
    _astar_solver("theta_star", any_angle=True)
)
register("jps", JPSParams, "Jump point search: exact 8-connected A* with far fewer expansions")(
    _astar_solver("jps", jump_points=True)
)
