"""The ``any_angle`` planner: short any-angle paths through cell centres, fast.

A path is a polyline whose vertices are free cell centres and whose every segment touches only
free cells (the closed-supercover rule of :mod:`petropath.geometry`). The planner

1. links start and goal to a per-map visibility graph over the cells around convex obstacle
   corners (:mod:`petropath.anyangle.graph`, built once and cached on the map, its edges found
   by exact visibility sweeps, :mod:`petropath.anyangle._sweep`, or pair tests, whichever is
   cheaper) and searches it with A* (Euclidean heuristic); a map with too many corner cells
   gets Lazy Theta* instead;
2. refines the result locally: string pulling, moving a vertex to the best free cell of its
   ellipse, merging two vertices into one; every move keeps the path free and shortens it;
3. proves the result optimal, or replaces it by the optimum, with an exact A* over *every* free
   cell centre (:mod:`petropath.anyangle._exact`) when at most ``exact_cells`` free cells could
   lie on a shorter path (the ellipse ``|s v| + |v t| <`` the length found).

On maps of at most ``theta_check_cells`` cells an answer step 3 did not prove is also compared
with Lazy Theta*'s path refined the same way, and the shorter kept, so it is never longer than
Lazy Theta*'s there.

Corner cells do not always suffice on a lattice: a shortest cell-centre path may bend at a cell
that grazes the shadow line of a far corner, next to no obstacle. Steps 1-2 find most such bends
but not all, so without step 3 the result is *near*-optimal. ``extra["optimal"]`` says whether
this answer is proven optimal (step 3 ran, or the path is one free segment).
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from petropath._validate import check_number, refuse_unknown_fields
from petropath.anyangle import _kernels as k
from petropath.anyangle import _query as q
from petropath.anyangle._sweep import mean_sight
from petropath.anyangle.graph import corner_graph
from petropath.errors import InvalidGoal, InvalidParameter, InvalidStart
from petropath.maps.grid import Cell, GridMap, check_grid
from petropath.planners.registry import register
from petropath.planners.result import PlanResult, Status

__all__ = ["AnyAngleParams", "solve_any_angle"]


def _f(default: Any, help: str) -> Any:
    return field(default=default, metadata={"help": help})


@refuse_unknown_fields()
@dataclass(frozen=True)
class AnyAngleParams:
    """Options of the ``any_angle`` planner (sizes in cells)."""

    max_graph_cells: int = _f(
        10_000, "most ring cells in the cached visibility graph; above, only the diagonal corner cells are kept"
    )
    max_diagonal_cells: int = _f(
        20_000, "most diagonal corner cells in the graph; above, no graph: Lazy Theta* plus refinement"
    )
    refine_rounds: int = _f(4, "most rounds of local refinement (0: the graph path as it is)")
    thin_cells: float = _f(
        1.0, "refinement scans an ellipse of better bends whole when it is at most this thick, cells"
    )
    window_cells: int = _f(
        1, "refinement otherwise looks this many cells around a bend, and so does the joint repair (0: no repair)"
    )
    theta_check_cells: int = _f(
        16_384,
        "on maps of at most this many cells, an answer not proven optimal is compared with Lazy Theta*'s, refined "
        "the same way, and the shorter kept: never longer than Lazy Theta* there (0: never)",
    )
    exact_cells: int = _f(
        512,
        "prove the path optimal (or replace it by the optimum) by an exact search over every free cell when at "
        "most this many free cells could lie on a shorter path; its work grows with their square (0: never)",
    )

    def __post_init__(self) -> None:
        for name, lo, hi, integer in (
            ("max_graph_cells", 0, 1_000_000, True),
            ("max_diagonal_cells", 0, 1_000_000, True),
            ("refine_rounds", 0, 1000, True),
            ("thin_cells", 0, 100, False),
            # the work of both grows fast: window_cells 4, 8, 16 took 0.16, 1.7, 15.7 s on a 400 x 400
            # random map (default 1: 0.02 s); exact_cells 1e6 proved a 135,641-cell region in 80 s
            ("window_cells", 0, 4, True),
            ("exact_cells", 0, 16_384, True),
            ("theta_check_cells", 0, 1_000_000_000, True),
        ):
            object.__setattr__(self, name, check_number(name, getattr(self, name), lo=lo, hi=hi, integer=integer))

    def as_dict(self) -> dict[str, Any]:
        return {f.name: getattr(self, f.name) for f in fields(self)}


#: refinement buffers: candidates per ellipse, and segment pairs tested per ellipse
_MAX_CANDIDATES = 1 << 16
_MAX_TESTS = 256
#: the exact stage sweeps (rather than scans) regions of at least this many cells
_SWEPT_EXACT = 200
#: the graph query first looks for a path shorter than _GUESS |s t| + _GUESS_CELLS
_GUESS = 1.15
_GUESS_CELLS = 2.0


@functools.cache
def _compiled() -> bool:
    """Load (or compile) the kernels once per process, so no result's time_s includes it."""
    b = np.zeros((4, 4), bool)
    b[1, 1] = True
    b = GridMap(b).blocked  # read-only, like every map's: numba compiles that type apart
    cells, mask = k.corner_cells(b)
    _, ip, ind, w = k.build_graph(b, cells, mask, 1000)
    k.build_graph_swept(b, cells, mask, 1000)
    ids = k.corner_ids(b.shape, cells)
    mean_sight(b, cells, 2)
    lm = k.landmarks(ip, ind, w, 2)
    explored = np.zeros(b.shape, bool)
    for swept in (True, False):
        ws = k.new_workspace(len(cells), 2)
        q.solve(b, cells, mask, ip, ind, w, ids, lm, swept, ws, explored, 0, 2, 2, 0, 9.0, 1, 1.5, 1, 8, 64, 64, 2, 0.0)
        q.solve(b, cells, mask, ip, ind, w, ids, lm, swept, ws, explored, 0, 0, 3, 3, 9.0, 1, 1.5, 1, 8, 64, 64, 2, 9.0)
    q.finish(b, q.direct(b, 0, 0, 3, 3), 0, 0, 3, 3, 1, 1.5, 1, 8, 64, 64, 2, 0.0)
    return True


def _fallback_path(grid: GridMap, start: Cell, goal: Cell) -> tuple[np.ndarray, int, np.ndarray]:
    """Lazy Theta* on the grid, for maps with too many corners for a graph."""
    from petropath.planners.grid_planners import ThetaStarParams, run_grid_search

    r = run_grid_search(
        grid, start, goal, ThetaStarParams(), planner="theta_star", heuristic="euclidean", any_angle=True
    )
    return r.path, r.expanded, r.explored


def _report(stats: np.ndarray, extra: dict[str, Any]) -> None:
    """``extra`` from the query's ``stats`` (:data:`petropath.anyangle._query.STATS`): the graph
    stage's first guess, and the exact stage's figures when it was tried."""
    got = dict(zip(q.STATS, stats.tolist(), strict=True))
    if got["graph_searched"]:
        extra["graph_first_guess"] = bool(got["first_guess"])
    if got["exact_region"] != -2:
        extra["exact_region_cells"] = got["exact_region"] if got["exact_region"] >= 0 else None
    if got["exact_region"] >= 0:
        extra["exact_swept"] = bool(got["exact_swept"])
        extra["exact_expanded"], extra["exact_tests"] = got["exact_expanded"], got["exact_tests"]
        extra["exact_improved"] = bool(got["exact_improved"])
    extra["optimal"] = bool(got["optimal"])


@register("any_angle", AnyAngleParams, "Any-angle paths through cell centres: corner visibility graph + refinement")
def solve_any_angle(grid: GridMap, start: Cell, goal: Cell, params: AnyAngleParams) -> PlanResult:
    """Plan a short any-angle path (see the module docstring).

    Raises
    ------
    InvalidMap
        ``grid`` is not a GridMap.
    InvalidStart, InvalidGoal
        Start or goal off the map or blocked.
    InvalidParameter
        ``params`` is not an :class:`AnyAngleParams`, or the map has a cost layer: any-angle
        paths minimise length only.
    """
    check_grid(grid)
    if not isinstance(params, AnyAngleParams):
        raise InvalidParameter(f"params must be an AnyAngleParams, got {type(params).__name__}", field="params")
    start = grid.check_cell(start, "start", error=InvalidStart)
    goal = grid.check_cell(goal, "goal", error=InvalidGoal)
    if grid.has_cost:
        raise InvalidParameter("any_angle minimises length and ignores costs; this map has a cost layer")
    _compiled()
    blocked = grid.blocked
    t_pre = time.perf_counter()
    graph = corner_graph(grid, params.max_graph_cells, params.max_diagonal_cells)
    pre_s = time.perf_counter() - t_pre
    extra: dict[str, Any] = {
        "preprocess_s": pre_s,
        "graph_build_s": graph.build_s,
        "graph": graph.kind,
        "graph_swept": graph.swept,
        "graph_cells": int(graph.cells.shape[0]),
        "graph_edges": graph.n_edges,
    }
    explored = np.zeros(grid.shape, bool)
    (sx, sy), (tx, ty) = start, goal
    finish = (
        params.refine_rounds, params.thin_cells, params.window_cells, _MAX_TESTS, _MAX_CANDIDATES,
        params.exact_cells, _SWEPT_EXACT, graph.sight_cells,
    )  # fmt: skip
    t0 = time.perf_counter()
    if graph.kind != "none":
        guess = _GUESS * math.hypot(tx - sx, ty - sy) + _GUESS_CELLS
        with graph.workspace() as ws:
            path, length, stats = q.solve(
                blocked, graph.cells, graph.mask, graph.indptr, graph.indices, graph.weights, graph.ids,
                graph.landmarks, graph.swept_links, ws, explored, sx, sy, tx, ty, guess, *finish,
            )  # fmt: skip
        expanded = int(stats[0])
    else:
        path, expanded = q.direct(blocked, sx, sy, tx, ty), 0
        if not path.shape[0]:
            path, expanded, explored = _fallback_path(grid, start, goal)
        path, length, stats = q.finish(blocked, path, sx, sy, tx, ty, *finish)
    _report(stats, extra)
    if graph.kind != "none" and not extra["optimal"] and grid.width * grid.height <= params.theta_check_cells:
        # the graph's answer can (rarely) take the wrong side of an obstacle, which the local
        # refinement cannot switch: on small maps Lazy Theta* is cheap enough to rule it out
        t_path, t_expanded, t_explored = _fallback_path(grid, start, goal)
        t_path, t_length, _ = q.finish(blocked, t_path, sx, sy, tx, ty, *finish[:5], 0, *finish[6:])
        extra["theta_check_improved"] = bool(t_length < length - 1e-9)
        if extra["theta_check_improved"]:
            path, length = t_path, t_length
        expanded += t_expanded
        explored |= t_explored
    elapsed = time.perf_counter() - t0
    explored[start[1], start[0]] = True
    found = path.shape[0] > 0
    return PlanResult(
        status=Status.SUCCESS if found else Status.NO_PATH,
        reason="reached the goal" if found else "no any-angle path connects start and goal",
        path=path,
        path_m=grid.cells_to_world(path) if found else np.zeros((0, 2)),
        length=float(length),
        length_m=float(length) * grid.resolution_m,
        cost=float(length),
        expanded=int(expanded),
        explored=explored,
        time_s=elapsed,
        planner="any_angle",
        params=params,
        start=start,
        goal=goal,
        extra=extra,
        grid=grid,
    )
