"""Sampling planners on the occupancy grid: RRT, RRT-Connect and RRT*.

All three grow trees of real-valued points in *cell units* (``(x, y)``, a cell's centre at integer
coordinates, as in :mod:`petropath.geometry`) and accept an edge only when
:func:`petropath.geometry.segment_free_kernel` says that every cell whose closed square it
touches is free: an exact cell traversal, never points sampled along the edge. Because such a
segment can only pass between two cells that share a side, a 4-connected component of free cells
is exactly what a tree can reach; a query whose start and goal lie in different components is
answered ``no_path`` before any sampling (a proof, not a guess).

One compiled loop (:func:`_grow`) serves the three variants; they share the node arrays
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

import functools
import math
import secrets
import time
from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy import ndimage

from petropath.errors import InvalidGoal, InvalidParameter, InvalidStart
from petropath.geometry import path_is_free, segment_free_kernel
from petropath.maps.grid import Cell, GridMap
from petropath.metrics import path_length
from petropath.planners.params import _f, check_number
from petropath.planners.registry import register
from petropath.planners.result import PlanResult, Status
from petropath.search._common import (
    ST_CAPACITY,
    ST_ITERATION_LIMIT,
    ST_SUCCESS,
    ST_TIMEOUT,
    STATUS,
    now,
)

__all__ = [
    "SamplingParams",
    "RRTParams",
    "RRTStarParams",
    "run_sampling",
    "shortcut_path",
    "same_component",
    "solve_rrt",
    "solve_rrt_connect",
    "solve_rrt_star",
]

# variants of the compiled loop
ALG_RRT = 0
ALG_CONNECT = 1
ALG_STAR = 2


_DUP = 1e-12  # points closer than this (cells) count as the same point
_MAX_ITERATIONS = 1_000_000
_CONNECT_CAPACITY = 4  # rrt_connect trees hold up to this many nodes per iteration (connect steps)


# ============================================================================ parameters
@dataclass(frozen=True)
class SamplingParams:
    """Parameters shared by the sampling planners (the whole set for ``rrt_connect``).

    Distances are in metres and converted with the map's ``resolution_m``; the trees themselves
    work in cells.
    """

    step_m: float | None = _f(
        None,
        "longest tree edge, metres (> 0); None: 5 cells (0.5 m on the paper's 1-dm floor)",
    )
    goal_bias: float = _f(
        0.05,
        "probability in [0, 1] that a sample is the goal (rrt_connect: the other tree's root)",
    )
    max_iterations: int = _f(
        10_000,
        f"samples drawn before giving up (status iteration_limit), 1..{_MAX_ITERATIONS}",
    )
    time_limit_s: float | None = _f(None, "stop after this many seconds of sampling (> 0; status timeout); None: none")
    seed: int | None = _f(0, "random seed, 0..2**32-1 (same seed, same map: same path); None: fresh entropy")
    smooth: bool = _f(False, "shorten the path with collision-checked shortcuts (never longer, never colliding)")
    smooth_iterations: int = _f(200, "random shortcut attempts after the greedy pass when smooth is on, 0..1000000")

    def __post_init__(self) -> None:
        if self.step_m is not None:
            self._set("step_m", check_number("step_m", self.step_m, lo=0, lo_open=True, hi=1e9))
        self._set("goal_bias", check_number("goal_bias", self.goal_bias, lo=0, hi=1))
        self._set(
            "max_iterations",
            check_number("max_iterations", self.max_iterations, lo=1, hi=_MAX_ITERATIONS, integer=True),
        )
        self._set(
            "time_limit_s",
            check_number("time_limit_s", self.time_limit_s, lo=0, lo_open=True, hi=1e9, allow_none=True),
        )
        self._set("seed", check_number("seed", self.seed, lo=0, hi=2**32 - 1, integer=True, allow_none=True))
        if not isinstance(self.smooth, (bool, np.bool_)):
            raise InvalidParameter(f"smooth must be True or False, got {self.smooth!r}")
        self._set("smooth", bool(self.smooth))
        self._set(
            "smooth_iterations",
            check_number("smooth_iterations", self.smooth_iterations, lo=0, hi=1_000_000, integer=True),
        )

    def _set(self, name: str, value: object) -> None:
        object.__setattr__(self, name, value)

    def step_cells(self, grid: GridMap) -> float:
        """The edge length on ``grid``, in cells (at least 0.05 cells, else InvalidParameter)."""
        if self.step_m is None:
            return 5.0
        step = self.step_m / grid.resolution_m
        if step < 0.05:
            raise InvalidParameter(
                f"step_m {self.step_m} m is {step:.3g} cells on this {grid.resolution_m} m/cell map; "
                f"it must be at least 0.05 cells ({0.05 * grid.resolution_m:g} m)"
            )
        return step


@dataclass(frozen=True)
class RRTParams(SamplingParams):
    """RRT: :class:`SamplingParams` plus when the goal counts as reached."""

    goal_tolerance_m: float | None = _f(
        None,
        "a node this close to the goal (metres, >= 0) with a free segment to it completes the path, "
        "which then ends exactly at the goal; None: one step",
    )

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.goal_tolerance_m is not None:
            self._set("goal_tolerance_m", check_number("goal_tolerance_m", self.goal_tolerance_m, lo=0, hi=1e9))

    def tolerance_cells(self, grid: GridMap, step_cells: float) -> float:
        """The goal tolerance on ``grid``, in cells."""
        return step_cells if self.goal_tolerance_m is None else self.goal_tolerance_m / grid.resolution_m


@dataclass(frozen=True)
class RRTStarParams(RRTParams):
    """RRT*: :class:`RRTParams` plus the rewiring radius.

    With ``rewire_radius_m=None`` the radius shrinks as the tree grows, as in OMPL's RRTstar:
    ``r(n) = min(step, rewire_factor * gamma * sqrt(log(n) / n))`` in cells, with ``n`` the tree
    size plus one and ``gamma = 2 * sqrt(1.5 * A_free / pi)`` (``A_free`` the free area in cells),
    the bound above which RRT* is asymptotically optimal in 2-D (Karaman & Frazzoli 2011, Thm. 38).
    A fixed ``rewire_radius_m`` replaces it (and is not capped at the step).
    """

    rewire_radius_m: float | None = _f(
        None, "fixed rewiring radius, metres (> 0); None: the shrinking gamma-based radius"
    )
    rewire_factor: float = _f(1.1, "multiplier of gamma in the shrinking radius, in (0, 100]; >= 1 keeps optimality")

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.rewire_radius_m is not None:
            self._set(
                "rewire_radius_m", check_number("rewire_radius_m", self.rewire_radius_m, lo=0, lo_open=True, hi=1e9)
            )
        self._set("rewire_factor", check_number("rewire_factor", self.rewire_factor, lo=0, lo_open=True, hi=100))


# ============================================================================ compiled core
@njit(cache=True, nogil=True, inline="always")
def _dist(ax, ay, bx, by):
    return math.sqrt((ax - bx) * (ax - bx) + (ay - by) * (ay - by))


@njit(cache=True, nogil=True, inline="always")
def _bucket_xy(x, y, bs, bw, bh):
    bx = int((x + 0.5) / bs)
    by = int((y + 0.5) / bs)
    return min(max(bx, 0), bw - 1), min(max(by, 0), bh - 1)


@njit(cache=True, nogil=True)
def _add_node(tree, t, x, y, parent, cost, bs, bw, bh):
    """Append a node to tree ``t`` (index in the bucket grid and its parent's child list)."""
    X, Y, P, C, NXT, HEAD, FC, NS, N = tree
    i = N[t]
    X[t, i] = x
    Y[t, i] = y
    P[t, i] = parent
    C[t, i] = cost
    FC[t, i] = -1
    NS[t, i] = -1
    if parent >= 0:
        NS[t, i] = FC[t, parent]
        FC[t, parent] = i
    bx, by = _bucket_xy(x, y, bs, bw, bh)
    b = by * bw + bx
    NXT[t, i] = HEAD[t, b]
    HEAD[t, b] = i
    N[t] = i + 1
    return i


@njit(cache=True, nogil=True)
def _node_arrays(ntree, n):
    """Empty per-node arrays of ``ntree`` trees with room for ``n`` nodes: X, Y, P, C, NXT, FC, NS."""
    return (
        np.empty((ntree, n), np.float64),
        np.empty((ntree, n), np.float64),
        np.empty((ntree, n), np.int32),
        np.empty((ntree, n), np.float64),
        np.empty((ntree, n), np.int32),
        np.empty((ntree, n), np.int32),
        np.empty((ntree, n), np.int32),
    )


@njit(cache=True, nogil=True)
def _enlarge(tree, cap):
    """The tree with its node arrays doubled (at most ``cap`` nodes), contents kept."""
    X, Y, P, C, NXT, HEAD, FC, NS, N = tree
    old = X.shape[1]
    X2, Y2, P2, C2, NXT2, FC2, NS2 = _node_arrays(X.shape[0], min(2 * old, cap))
    X2[:, :old] = X
    Y2[:, :old] = Y
    C2[:, :old] = C
    P2[:, :old] = P
    NXT2[:, :old] = NXT
    FC2[:, :old] = FC
    NS2[:, :old] = NS
    return (X2, Y2, P2, C2, NXT2, HEAD, FC2, NS2, N)


@njit(cache=True, nogil=True)
def _nearest(tree, t, qx, qy, bs, bw, bh):
    """Index of the node of tree ``t`` nearest to ``(qx, qy)``: ring search of the bucket grid.

    After ring ``r`` every unvisited node is at least ``r * bs`` away, so the search stops once
    the best distance is within that; if the rings would visit more buckets than there are
    nodes, a linear scan is cheaper and replaces them.
    """
    X, Y, P, C, NXT, HEAD, FC, NS, N = tree
    n = N[t]
    best = -1
    bd = np.inf
    if n > 32:
        cx, cy = _bucket_xy(qx, qy, bs, bw, bh)
        scanned = 0
        for r in range(max(bw, bh) + 1):
            for by in range(cy - r, cy + r + 1):
                if by < 0 or by >= bh:
                    continue
                edge_row = by == cy - r or by == cy + r
                bx = cx - r
                while bx <= cx + r:
                    if 0 <= bx < bw:
                        i = HEAD[t, by * bw + bx]
                        while i >= 0:
                            d = _dist(X[t, i], Y[t, i], qx, qy)
                            if d < bd:
                                bd = d
                                best = i
                            i = NXT[t, i]
                    scanned += 1
                    bx += 1 if (edge_row or r == 0) else 2 * r
            if best >= 0 and bd <= r * bs:
                return best
            if scanned > n:
                break
    for i in range(n):
        d = _dist(X[t, i], Y[t, i], qx, qy)
        if d < bd:
            bd = d
            best = i
    return best


@njit(cache=True, nogil=True)
def _near(tree, t, qx, qy, rad, bs, bw, bh, out):
    """Write the indices of the nodes of tree ``t`` within ``rad`` of ``(qx, qy)``; return how many."""
    X, Y, P, C, NXT, HEAD, FC, NS, N = tree
    cx, cy = _bucket_xy(qx, qy, bs, bw, bh)
    R = int(math.ceil(rad / bs))
    k = 0
    for by in range(max(cy - R, 0), min(cy + R, bh - 1) + 1):
        for bx in range(max(cx - R, 0), min(cx + R, bw - 1) + 1):
            i = HEAD[t, by * bw + bx]
            while i >= 0:
                if _dist(X[t, i], Y[t, i], qx, qy) <= rad and k < out.shape[0]:
                    out[k] = i
                    k += 1
                i = NXT[t, i]
    return k


@njit(cache=True, nogil=True, inline="always")
def _steer(fx, fy, sx, sy, step):
    """The point at most ``step`` from ``(fx, fy)`` towards ``(sx, sy)`` (the sample itself if closer)."""
    d = _dist(fx, fy, sx, sy)
    if d <= step:
        return sx, sy
    s = step / d
    return fx + (sx - fx) * s, fy + (sy - fy) * s


@njit(cache=True, nogil=True)
def _extend(blocked, tree, t, qx, qy, step, bs, bw, bh):
    """Nearest node of tree ``t`` and the steered point towards ``(qx, qy)``.

    Returns ``(near, x, y)``; ``near`` is -1 when the edge collides or adds nothing new.
    """
    X = tree[0]
    near = _nearest(tree, t, qx, qy, bs, bw, bh)
    fx = X[t, near]
    fy = tree[1][t, near]
    nx, ny = _steer(fx, fy, qx, qy, step)
    if _dist(fx, fy, nx, ny) < _DUP or not segment_free_kernel(blocked, fx, fy, nx, ny):
        return -1, nx, ny
    return near, nx, ny


@njit(cache=True, nogil=True)
def _unlink_child(FC, NS, t, p, c):
    if FC[t, p] == c:
        FC[t, p] = NS[t, c]
        return
    k = FC[t, p]
    while NS[t, k] != c:
        k = NS[t, k]
    NS[t, k] = NS[t, c]


@njit(cache=True, nogil=True)
def _propagate_cost(tree, t, root, stack):
    """Recompute the cost of every descendant of ``root`` from its parent's (after a rewire)."""
    X, Y, P, C, NXT, HEAD, FC, NS, N = tree
    top = 0
    stack[top] = root
    top += 1
    while top > 0:
        top -= 1
        p = stack[top]
        c = FC[t, p]
        while c >= 0:
            C[t, c] = C[t, p] + _dist(X[t, c], Y[t, c], X[t, p], Y[t, p])
            stack[top] = c
            top += 1
            c = NS[t, c]


@njit(cache=True, nogil=True)
def _star_insert(blocked, tree, near, nx, ny, rad, bs, bw, bh, nbr, stack):
    """RRT* insertion of ``(nx, ny)`` into tree 0: cheapest free parent, then rewire neighbours."""
    X, Y, P, C, NXT, HEAD, FC, NS, N = tree
    k = _near(tree, 0, nx, ny, rad, bs, bw, bh, nbr)
    parent = near
    best = C[0, near] + _dist(X[0, near], Y[0, near], nx, ny)
    for j in range(k):
        i = nbr[j]
        if i == near:
            continue
        c = C[0, i] + _dist(X[0, i], Y[0, i], nx, ny)
        if c < best and segment_free_kernel(blocked, X[0, i], Y[0, i], nx, ny):
            best = c
            parent = i
    new = _add_node(tree, 0, nx, ny, parent, best, bs, bw, bh)
    for j in range(k):
        i = nbr[j]
        if i == parent:
            continue
        c = best + _dist(X[0, i], Y[0, i], nx, ny)
        if c < C[0, i] - 1e-12 and segment_free_kernel(blocked, nx, ny, X[0, i], Y[0, i]):
            _unlink_child(FC, NS, 0, P[0, i], i)
            P[0, i] = new
            NS[0, i] = FC[0, new]
            FC[0, new] = i
            C[0, i] = c
            _propagate_cost(tree, 0, i, stack)
    return new


@njit(cache=True, nogil=True)
def _trace(tree, t, i):
    """The path from the root of tree ``t`` to node ``i``, ``(M, 2)``."""
    X, Y, P = tree[0], tree[1], tree[2]
    m = 0
    j = i
    while j >= 0:
        m += 1
        j = P[t, j]
    out = np.empty((m, 2), np.float64)
    j = i
    for k in range(m - 1, -1, -1):
        out[k, 0] = X[t, j]
        out[k, 1] = Y[t, j]
        j = P[t, j]
    return out


@njit(cache=True, nogil=True)
def _grow(
    blocked,  # bool [row, col]; off-map counts as blocked
    alg,  # ALG_RRT, ALG_CONNECT or ALG_STAR
    sx,
    sy,
    gx,
    gy,  # start and goal, cells
    step,  # longest edge, cells
    goal_bias,  # probability of sampling the goal (connect: the other root)
    goal_tol,  # cells (rrt, rrt_star)
    max_iter,
    time_limit,  # seconds; <= 0: none
    seed,
    rewire_radius,  # cells; <= 0: shrinking radius with gamma
    gamma,  # rewire_factor * 2 sqrt(1.5 A_free / pi), cells
    cap,  # nodes per tree
    bs,  # side of a nearest-neighbour bucket, cells
):
    """The one tree-growth loop. Returns ``(status, iterations, first_iter, path, X, Y, P, C, N)``."""
    h, w = blocked.shape
    ntree = 2 if alg == ALG_CONNECT else 1
    bw = int(math.ceil(w / bs)) + 1
    bh = int(math.ceil(h / bs)) + 1
    start_cap = min(cap, 1024)  # arrays double on demand up to cap
    X, Y, P, C, NXT, FC, NS = _node_arrays(ntree, start_cap)
    HEAD = np.full((ntree, bw * bh), -1, np.int32)
    N = np.zeros(ntree, np.int64)
    tree = (X, Y, P, C, NXT, HEAD, FC, NS, N)
    nbuf = start_cap if alg == ALG_STAR else 0
    nbr = np.empty(nbuf, np.int32)
    stack = np.empty(nbuf, np.int32)
    goals = np.empty(nbuf, np.int32)
    n_goals = 0

    np.random.seed(seed)
    _add_node(tree, 0, sx, sy, -1, 0.0, bs, bw, bh)
    if alg == ALG_CONNECT:
        _add_node(tree, 1, gx, gy, -1, 0.0, bs, bw, bh)
    t0 = now()
    status = ST_ITERATION_LIMIT
    first_iter = -1
    path = np.empty((0, 2), np.float64)
    a = 0  # the tree extended towards the sample (connect swaps it every iteration)
    it = 0
    while it < max_iter:
        if time_limit > 0 and (it & 63) == 0 and now() - t0 > time_limit:
            status = ST_TIMEOUT
            break
        it += 1
        b = 1 - a if alg == ALG_CONNECT else 0
        if np.random.random() < goal_bias:
            if alg == ALG_CONNECT:
                qx, qy = X[b, 0], Y[b, 0]
            else:
                qx, qy = gx, gy
        else:
            qx = -0.5 + w * np.random.random()
            qy = -0.5 + h * np.random.random()
        if N[a] >= X.shape[1] or (alg == ALG_CONNECT and N[b] >= X.shape[1]):
            if X.shape[1] >= cap:
                status = ST_CAPACITY
                break
            tree = _enlarge(tree, cap)
            X, Y, P, C, NXT, HEAD, FC, NS, N = tree
            if alg == ALG_STAR:
                nbr = np.empty(X.shape[1], np.int32)
                stack = np.empty(X.shape[1], np.int32)
                more = np.empty(X.shape[1], np.int32)
                more[:n_goals] = goals[:n_goals]
                goals = more
        near, nx, ny = _extend(blocked, tree, a, qx, qy, step, bs, bw, bh)
        if near < 0:
            if alg == ALG_CONNECT:
                a = b
            continue

        if alg == ALG_CONNECT:
            ia = _add_node(tree, a, nx, ny, near, C[a, near] + _dist(X[a, near], Y[a, near], nx, ny), bs, bw, bh)
            # connect tree b greedily towards the new node
            j = _nearest(tree, b, nx, ny, bs, bw, bh)
            reached = _dist(X[b, j], Y[b, j], nx, ny) < _DUP
            while not reached:
                if N[b] >= X.shape[1]:
                    if X.shape[1] >= cap:
                        break
                    tree = _enlarge(tree, cap)
                    X, Y, P, C, NXT, HEAD, FC, NS, N = tree
                fx, fy = X[b, j], Y[b, j]
                px, py = _steer(fx, fy, nx, ny, step)
                if not segment_free_kernel(blocked, fx, fy, px, py):
                    break
                j = _add_node(tree, b, px, py, j, C[b, j] + _dist(fx, fy, px, py), bs, bw, bh)
                reached = px == nx and py == ny
            if reached:
                i0, i1 = (ia, j) if a == 0 else (j, ia)
                head = _trace(tree, 0, i0)
                tail = _trace(tree, 1, i1)
                path = np.empty((head.shape[0] + tail.shape[0] - 1, 2), np.float64)
                path[: head.shape[0]] = head
                for k in range(1, tail.shape[0]):
                    path[head.shape[0] + k - 1] = tail[tail.shape[0] - 1 - k]
                status = ST_SUCCESS
                first_iter = it
                break
            a = b
            continue

        if alg == ALG_STAR:
            if rewire_radius > 0:
                rad = rewire_radius
            else:
                card = N[0] + 1.0
                rad = min(step, gamma * math.sqrt(math.log(card) / card))
            new = _star_insert(blocked, tree, near, nx, ny, rad, bs, bw, bh, nbr, stack)
        else:
            new = _add_node(tree, 0, nx, ny, near, C[0, near] + _dist(X[0, near], Y[0, near], nx, ny), bs, bw, bh)

        dg = _dist(nx, ny, gx, gy)
        if dg <= goal_tol and segment_free_kernel(blocked, nx, ny, gx, gy):
            if alg == ALG_RRT:
                path = _trace(tree, 0, new)
                if dg > 0.0:
                    tail = np.empty((path.shape[0] + 1, 2), np.float64)
                    tail[:-1] = path
                    tail[-1, 0] = gx
                    tail[-1, 1] = gy
                    path = tail
                status = ST_SUCCESS
                first_iter = it
                break
            goals[n_goals] = new
            n_goals += 1
            if first_iter < 0:
                first_iter = it

    if alg == ALG_STAR and n_goals > 0:
        best = -1
        bc = np.inf
        for k in range(n_goals):
            i = goals[k]
            c = C[0, i] + _dist(X[0, i], Y[0, i], gx, gy)
            if c < bc:
                bc = c
                best = i
        path = _trace(tree, 0, best)
        if X[0, best] != gx or Y[0, best] != gy:
            tail = np.empty((path.shape[0] + 1, 2), np.float64)
            tail[:-1] = path
            tail[-1, 0] = gx
            tail[-1, 1] = gy
            path = tail
        status = ST_SUCCESS
    return status, it, first_iter, path, X, Y, P, C, N


@njit(cache=True, nogil=True)
def _point_at(path, cum, s):
    """Segment index and point at arc length ``s`` along ``path`` (``cum``: cumulative lengths)."""
    k = np.searchsorted(cum, s, side="right") - 1
    k = min(max(k, 0), path.shape[0] - 2)
    seg = cum[k + 1] - cum[k]
    u = 0.0 if seg <= 0 else (s - cum[k]) / seg
    u = min(max(u, 0.0), 1.0)
    return k, path[k, 0] + u * (path[k + 1, 0] - path[k, 0]), path[k, 1] + u * (path[k + 1, 1] - path[k, 1])


@njit(cache=True, nogil=True)
def _shortcut(blocked, path, iterations, seed):
    """Greedy vertex shortcuts, then ``iterations`` random point-to-point shortcuts (seeded)."""
    n = path.shape[0]
    if n <= 2:
        return path.copy()
    keep = np.empty((n, 2), np.float64)
    keep[0] = path[0]
    m = 1
    i = 0
    while i < n - 1:
        j = n - 1
        while j > i + 1 and not segment_free_kernel(blocked, path[i, 0], path[i, 1], path[j, 0], path[j, 1]):
            j -= 1
        keep[m] = path[j]
        m += 1
        i = j
    p = keep[:m].copy()
    np.random.seed(seed)
    for _ in range(iterations):
        if p.shape[0] <= 2:
            break
        seglen = np.sqrt(((p[1:] - p[:-1]) ** 2).sum(axis=1))
        cum = np.zeros(p.shape[0])
        cum[1:] = np.cumsum(seglen)
        s0 = np.random.random() * cum[-1]
        s1 = np.random.random() * cum[-1]
        if s0 > s1:
            s0, s1 = s1, s0
        ka, ax, ay = _point_at(p, cum, s0)
        kb, bx, by = _point_at(p, cum, s1)
        if kb <= ka:
            continue
        # the new chord plus the two pieces of the old segments it joins must all be free
        if not (
            segment_free_kernel(blocked, ax, ay, bx, by)
            and segment_free_kernel(blocked, p[ka, 0], p[ka, 1], ax, ay)
            and segment_free_kernel(blocked, bx, by, p[kb + 1, 0], p[kb + 1, 1])
        ):
            continue
        old = cum[kb + 1] - cum[ka]
        new_len = _dist(p[ka, 0], p[ka, 1], ax, ay) + _dist(ax, ay, bx, by) + _dist(bx, by, p[kb + 1, 0], p[kb + 1, 1])
        if new_len >= old - 1e-12:
            continue
        q = np.empty((p.shape[0] + 2, 2), np.float64)
        q[: ka + 1] = p[: ka + 1]
        m = ka + 1
        if _dist(ax, ay, p[ka, 0], p[ka, 1]) > _DUP:
            q[m, 0] = ax
            q[m, 1] = ay
            m += 1
        if _dist(bx, by, p[kb + 1, 0], p[kb + 1, 1]) > _DUP:
            q[m, 0] = bx
            q[m, 1] = by
            m += 1
        rest = p.shape[0] - (kb + 1)
        q[m : m + rest] = p[kb + 1 :]
        p = q[: m + rest].copy()
    return p


# ============================================================================ Python side
@functools.cache
def _compiled() -> bool:
    """Load (or compile) the kernels once per process, so no result's time_s includes it."""
    blocked = np.zeros((4, 4), np.bool_)
    blocked.setflags(write=False)  # GridMap.blocked is read-only: a distinct numba type
    for alg in (ALG_RRT, ALG_CONNECT, ALG_STAR):
        _grow(blocked, alg, 0.0, 0.0, 3.0, 3.0, 1.0, 0.5, 1.0, 50, 0.0, 0, 0.0, 5.0, 260, 1.0)
    _shortcut(blocked, np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 3.0]]), 2, 0)
    return True


def same_component(grid: GridMap, a: Cell, b: Cell) -> bool:
    """True if free cells ``a`` and ``b`` (``(x, y)``) are 4-connected through free cells.

    Under the supercover rule a segment crosses only between side-sharing cells, so this is
    exactly the region any tree grown from ``a`` can ever reach.
    """
    labels, _ = ndimage.label(~grid.blocked)
    return bool(labels[a[1], a[0]] == labels[b[1], b[0]])


def shortcut_path(grid: GridMap, path: np.ndarray, iterations: int = 200, seed: int = 0) -> np.ndarray:
    """Shorten a collision-free polyline with shortcuts checked by the supercover segment test.

    Parameters
    ----------
    grid : GridMap
        The map the path lives on.
    path : ndarray, shape (N, 2)
        Vertices ``(x, y)`` in cells; the first and last are kept exactly.
    iterations : int
        Random shortcut attempts after the greedy vertex pass (>= 0).
    seed : int
        Seed of the random shortcuts (0..2**32-1).

    Returns
    -------
    ndarray, shape (M, 2)
        A path, never longer (in cells) than ``path``, touching only free cells if ``path`` did.
    """
    iterations = check_number("iterations", iterations, lo=0, hi=1_000_000, integer=True)
    seed = check_number("seed", seed, lo=0, hi=2**32 - 1, integer=True)
    p = np.ascontiguousarray(path, dtype=np.float64).reshape(-1, 2)
    _compiled()
    out = _shortcut(grid.blocked, p, iterations, seed)
    # belt and braces: a result that somehow fails the check or is longer is never returned
    if not path_is_free(grid.blocked, out) or path_length(out) > path_length(p):
        return p.copy()
    return out


def _bucket_side(grid: GridMap, step: float, free_area: float, max_iterations: int) -> float:
    """Bucket side (cells) for the nearest-neighbour grid: about 4 nodes per bucket when full.

    At most one step (so a radius query rarely spans more than 3 x 3 buckets) and large enough
    that the map holds at most about a million buckets.
    """
    dense = 2.0 * math.sqrt(max(free_area, 1.0) / (max_iterations + 1))
    floor = max(grid.width, grid.height) / 1000.0
    return float(max(min(step, dense), floor, 0.05))


def _explored(grid: GridMap, X: np.ndarray, Y: np.ndarray, N: np.ndarray) -> np.ndarray:
    mask = np.zeros(grid.shape, bool)
    for t in range(len(N)):
        n = int(N[t])
        cx = np.clip(np.rint(X[t, :n]).astype(np.int64), 0, grid.width - 1)
        cy = np.clip(np.rint(Y[t, :n]).astype(np.int64), 0, grid.height - 1)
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
    alg = {"rrt": ALG_RRT, "rrt_connect": ALG_CONNECT, "rrt_star": ALG_STAR}[planner]
    step = params.step_cells(grid)
    tol = params.tolerance_cells(grid, step) if isinstance(params, RRTParams) else 0.0
    seed = params.seed if params.seed is not None else secrets.randbits(32)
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
        code, its, first, path, X, Y, _, _, N = _grow(
            grid.blocked, alg, float(start[0]), float(start[1]), float(goal[0]), float(goal[1]),
            float(step), float(params.goal_bias), float(tol), int(params.max_iterations),
            float(params.time_limit_s or 0.0), int(seed), float(rewire), float(gamma), int(cap), bucket,
        )  # fmt: skip
        extra["iterations"] = int(its)
        extra["first_solution_iteration"] = None if first < 0 else int(first)
        n_nodes = int(N.sum())
        explored = _explored(grid, X, Y, N)
        st, reason = _status_reason(int(code), params, int(its), n_nodes, planner)
    if st is Status.SUCCESS and len(path) > 1:
        extra["unsmoothed_length"] = path_length(path)
        if params.smooth:
            path = _shortcut(grid.blocked, np.ascontiguousarray(path), params.smooth_iterations, seed)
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
    status = STATUS[code]
    if code == ST_SUCCESS:
        if planner == "rrt_star":
            return status, f"shortest goal connection after {its} samples ({n_nodes} nodes)"
        return status, f"reached the goal after {its} samples ({n_nodes} nodes)"
    if code == ST_TIMEOUT:
        return status, f"time limit of {params.time_limit_s} s reached after {its} samples without a path"
    if code == ST_CAPACITY:
        return status, f"tree capacity of {_CONNECT_CAPACITY} nodes per allowed iteration reached after {its} samples"
    return status, f"iteration limit of {params.max_iterations} samples reached without a path"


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
