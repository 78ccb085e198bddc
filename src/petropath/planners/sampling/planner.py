"""Sampling planners on the occupancy grid: RRT, RRT-Connect and RRT*.

All three grow trees of real-valued points in *cell units* (``(x, y)``, a cell's centre at integer
coordinates, as in :mod:`petropath.geometry`) and accept an edge only when
:func:`petropath.geometry.segment_free_kernel` says that every cell whose closed square it
touches is free: an exact cell traversal, never points sampled along the edge. Because such a
segment can only pass between two cells that share a side, a 4-connected component of free cells
is exactly what a tree can reach; a query whose start and goal lie in different components is
answered ``no_path`` before any sampling (a proof, not a guess).

One compiled loop (:func:`~.grow.grow`) serves the three variants; they share the node arrays
(``x, y, parent, cost`` per tree), the bucket-grid nearest-neighbour index, steering and the
extend step, and differ only in what happens to a new point:

* ``rrt`` adds it under its nearest node and stops when a node is within ``goal_tolerance_m`` of
  the goal with a free segment to it (LaValle 1998);
* ``rrt_connect`` grows a tree from each end, extending one towards a sample and then the other
  greedily towards the new node, swapping roles every iteration (Kuffner & LaValle 2000);
* ``rrt_star`` picks the cheapest collision-free parent among the nodes within the rewiring
  radius, rewires those neighbours through the new node when that shortens them (propagating the
  new costs to their subtrees), and keeps sampling until its iteration or time limit, returning
  the shortest goal connection found (Karaman & Frazzoli 2011).

Paths can be shortened afterwards by ``smooth``: greedy shortcuts between vertices, then
``smooth_iterations`` random (seeded) shortcuts between points on the path, every one checked
with the same segment test, so smoothing never lengthens a path nor makes it collide.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import secrets
import time

import numpy as np
from scipy import ndimage

from petropath.errors import InvalidGoal, InvalidParameter, InvalidStart
from petropath.geometry import path_is_free
from petropath.maps.grid import Cell, GridMap
from petropath.metrics import path_length
from petropath.planners.registry import register
from petropath.planners.result import PlanResult, Status
from petropath.planners.sampling.grow import ALG_CONNECT, ALG_RRT, ALG_STAR, grow
from petropath.planners.sampling.params import RRTParams, RRTStarParams, SamplingParams
from petropath.planners.sampling.smoothing import shortcut
from petropath.planners.sampling.tree import Tree
from petropath.search._common import ST_CAPACITY, ST_SUCCESS, ST_TIMEOUT

__all__ = ["run_sampling", "same_component", "solve_rrt", "solve_rrt_connect", "solve_rrt_star"]

_CONNECT_CAPACITY = 4  # rrt_connect trees hold up to this many nodes per iteration (connect steps)


@functools.cache
def _compiled() -> bool:
    """Load (or compile) the kernels once per process, so no result's time_s includes it."""
    blocked = np.zeros((4, 4), np.bool_)
    blocked.setflags(write=False)  # GridMap.blocked is read-only: a distinct numba type
    for alg in (ALG_RRT, ALG_CONNECT, ALG_STAR):
        grow(blocked, alg, 0.0, 0.0, 3.0, 3.0, 1.0, 0.5, 1.0, 50, 0.0, 0, 0.0, 5.0, 260, 1.0)
    shortcut(blocked, np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 3.0]]), 2, 0, 0.0)
    return True


def same_component(grid: GridMap, a: Cell, b: Cell) -> bool:
    """True if free cells ``a`` and ``b`` (``(x, y)``) are 4-connected through free cells.

    Under the supercover rule a segment crosses only between side-sharing cells, so this is
    exactly the region any tree grown from ``a`` can ever reach.
    """
    # labelled once per map and kept on it (labelling per query cost O(map) every time)
    labels = grid.derived("sampling.components", lambda g: ndimage.label(~g.blocked)[0])
    return bool(labels[a[1], a[0]] == labels[b[1], b[0]])


def _bucket_side(grid: GridMap, step: float, free_area: float, max_iterations: int) -> float:
    """Bucket side (cells) for the nearest-neighbour grid: about 4 nodes per bucket when full.

    At most one step (so a radius query rarely spans more than 3 x 3 buckets) and large enough
    that the map holds at most about a million buckets.
    """
    dense = 2.0 * math.sqrt(max(free_area, 1.0) / (max_iterations + 1))
    floor = max(grid.width, grid.height) / 1000.0
    return float(max(min(step, dense), floor, 0.05))


def _explored(grid: GridMap, tree: Tree) -> np.ndarray:
    mask = np.zeros(grid.shape, bool)
    for t in range(len(tree.count)):
        n = int(tree.count[t])
        cx = np.clip(np.rint(tree.x[t, :n]).astype(np.int64), 0, grid.width - 1)
        cy = np.clip(np.rint(tree.y[t, :n]).astype(np.int64), 0, grid.height - 1)
        mask[cy, cx] = True
    return mask


def run_sampling(grid: GridMap, start: Cell, goal: Cell, params: SamplingParams, *, planner: str) -> PlanResult:
    """Validate the query, grow the trees with the compiled loop, and wrap the answer.

    Parameters
    ----------
    grid : GridMap
        The map; never modified.
    start, goal : (int, int)
        Query cells ``(x, y)``; the path starts and ends exactly at their centres.
    params : SamplingParams
        :class:`SamplingParams` for ``rrt_connect``, :class:`RRTParams` for ``rrt``,
        :class:`RRTStarParams` for ``rrt_star``.
    planner : str
        ``"rrt"``, ``"rrt_connect"`` or ``"rrt_star"``.

    Returns
    -------
    PlanResult
        Path in cells (float), lengths in cells and metres, ``expanded`` = nodes in the trees,
        ``explored`` = cells holding a node, ``time_s`` including the connectivity check and
        smoothing; ``extra`` holds ``seed``, ``iterations``, ``first_solution_iteration`` and
        ``unsmoothed_length`` (cells).
    """
    start = grid.check_cell(start, "start", error=InvalidStart)
    goal = grid.check_cell(goal, "goal", error=InvalidGoal)
    if grid.has_cost:  # the trees and the shortcuts minimise length: a cost would be reported wrong
        raise InvalidParameter(f"{planner} minimises length and ignores costs; this map has a cost layer")
    alg = {"rrt": ALG_RRT, "rrt_connect": ALG_CONNECT, "rrt_star": ALG_STAR}[planner]
    step = params.step_cells(grid)
    tol = params.tolerance_cells(grid, step) if isinstance(params, RRTParams) else 0.0
    if params.seed is None:  # fresh entropy, recorded with the result's params so a run can be replayed
        params = dataclasses.replace(params, seed=secrets.randbits(32))
    seed = params.seed
    free_area = float(np.count_nonzero(~grid.blocked))
    rewire, gamma = 0.0, 0.0
    if isinstance(params, RRTStarParams):
        if params.rewire_radius_m is not None:
            rewire = params.rewire_radius_m / grid.resolution_m
        gamma = params.rewire_factor * 2.0 * math.sqrt(1.5 * free_area / math.pi)
    cap = params.max_iterations + 2
    if alg == ALG_CONNECT:
        cap = _CONNECT_CAPACITY * params.max_iterations + 16
    bucket = _bucket_side(grid, step, free_area, params.max_iterations)
    _compiled()

    extra: dict[str, object] = {"seed": seed, "iterations": 0, "first_solution_iteration": None}
    t0 = time.perf_counter()
    empty = np.zeros((0, 2))
    if start == goal:
        st, path, reason = Status.SUCCESS, np.array([start], np.float64), "start is the goal"
        n_nodes, explored = 1, np.zeros(grid.shape, bool)
        explored[start[1], start[0]] = True
    elif not same_component(grid, start, goal):
        st, path = Status.NO_PATH, empty
        reason = (
            "start and goal lie in different 4-connected components of free cells, which no "
            "collision-free segment can join (checked before sampling)"
        )
        n_nodes, explored = 0, np.zeros(grid.shape, bool)
    else:
        code, its, first, path, tree = grow(
            grid.blocked, alg, float(start[0]), float(start[1]), float(goal[0]), float(goal[1]),
            float(step), float(params.goal_bias), float(tol), int(params.max_iterations),
            float(params.time_limit_s or 0.0), int(seed), float(rewire), float(gamma), int(cap), bucket,
        )  # fmt: skip
        extra["iterations"] = int(its)
        extra["first_solution_iteration"] = None if first < 0 else int(first)
        n_nodes = int(tree.count.sum())
        explored = _explored(grid, tree)
        st, reason = _status_reason(int(code), params, int(its), n_nodes, planner)
    if st is Status.SUCCESS and len(path) > 1:
        extra["unsmoothed_length"] = path_length(path)
        if params.smooth:
            # the smoothing shares the planner's time limit (1e6 iterations ran 3.5-4.3x over it)
            left = params.time_limit_s - (time.perf_counter() - t0) if params.time_limit_s else 0.0
            if params.time_limit_s and left <= 0:
                left = 1e-9  # spent: the greedy pass only, no random shortcut
            path = shortcut(grid.blocked, np.ascontiguousarray(path), params.smooth_iterations, seed, left)
    elapsed = time.perf_counter() - t0
    if st is Status.SUCCESS and params.smooth and len(path) > 1 and not path_is_free(grid.blocked, path):
        raise AssertionError("smoothing produced a colliding path")  # pragma: no cover - kernel invariant
    length = path_length(path) if st is Status.SUCCESS else float("inf")
    return PlanResult(
        status=st,
        reason=reason,
        path=path if st is Status.SUCCESS else empty,
        path_m=grid.cells_to_world(path) if st is Status.SUCCESS else empty,
        length=length,
        length_m=length * grid.resolution_m,
        cost=length,
        expanded=n_nodes,
        explored=explored,
        time_s=elapsed,
        planner=planner,
        params=params,
        start=start,
        goal=goal,
        grid=grid,
        extra=extra,
    )


def _status_reason(code: int, params: SamplingParams, its: int, n_nodes: int, planner: str) -> tuple[Status, str]:
    if code == ST_SUCCESS:
        if planner == "rrt_star":
            return Status.SUCCESS, f"shortest goal connection after {its} samples ({n_nodes} nodes)"
        return Status.SUCCESS, f"reached the goal after {its} samples ({n_nodes} nodes)"
    if code == ST_TIMEOUT:
        return Status.TIMEOUT, f"time limit of {params.time_limit_s} s reached after {its} samples without a path"
    if code == ST_CAPACITY:
        return (
            Status.ITERATION_LIMIT,
            f"tree capacity of {_CONNECT_CAPACITY} nodes per allowed iteration reached after {its} samples",
        )
    return Status.ITERATION_LIMIT, f"iteration limit of {params.max_iterations} samples reached without a path"


@register("rrt", RRTParams, "RRT: one tree grown from the start with goal bias (exact edge checks)")
def solve_rrt(grid: GridMap, start: Cell, goal: Cell, params: RRTParams) -> PlanResult:
    """Plan with RRT; see :func:`run_sampling`."""
    return run_sampling(grid, start, goal, params, planner="rrt")


@register("rrt_connect", SamplingParams, "RRT-Connect: two trees, from start and goal, grown towards each other")
def solve_rrt_connect(grid: GridMap, start: Cell, goal: Cell, params: SamplingParams) -> PlanResult:
    """Plan with RRT-Connect; see :func:`run_sampling`."""
    return run_sampling(grid, start, goal, params, planner="rrt_connect")


@register("rrt_star", RRTStarParams, "RRT*: asymptotically optimal RRT with rewiring (anytime, runs all iterations)")
def solve_rrt_star(grid: GridMap, start: Cell, goal: Cell, params: RRTStarParams) -> PlanResult:
    """Plan with RRT*; see :func:`run_sampling`."""
    return run_sampling(grid, start, goal, params, planner="rrt_star")
