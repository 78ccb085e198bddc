"""The one compiled tree-growth loop of ``rrt``, ``rrt_connect`` and ``rrt_star``: :func:`grow`.

The three variants share sampling, steering and the extend step over a :class:`~.tree.Tree`, and
differ only in what happens to a new point (see :mod:`petropath.planners.sampling`). Every edge is
accepted only when :func:`petropath.geometry.segment_free_kernel` says it touches free cells only.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from petropath.geometry import segment_free_kernel
from petropath.planners.sampling.tree import add_node, dist, enlarge, near, nearest, new_tree, reparent, trace
from petropath.search._common import ST_CAPACITY, ST_ITERATION_LIMIT, ST_SUCCESS, ST_TIMEOUT, now

__all__ = ["grow", "ALG_RRT", "ALG_CONNECT", "ALG_STAR"]

# variants of the loop
ALG_RRT = 0
ALG_CONNECT = 1
ALG_STAR = 2

DUP = 1e-12  # points closer than this (cells) count as the same point


@njit(cache=True, nogil=True, inline="always")
def _steer(fx, fy, sx, sy, step):
    """The point at most ``step`` from ``(fx, fy)`` towards ``(sx, sy)`` (the sample itself if closer)."""
    d = dist(fx, fy, sx, sy)
    if d <= step:
        return sx, sy
    s = step / d
    return fx + (sx - fx) * s, fy + (sy - fy) * s


@njit(cache=True, nogil=True)
def _extend(blocked, tree, t, qx, qy, step):
    """Nearest node of tree ``t`` and the steered point towards ``(qx, qy)``.

    Returns ``(near, x, y)``; ``near`` is -1 when the edge collides or adds nothing new.
    """
    i = nearest(tree, t, qx, qy)
    fx = tree.x[t, i]
    fy = tree.y[t, i]
    nx, ny = _steer(fx, fy, qx, qy, step)
    if dist(fx, fy, nx, ny) < DUP or not segment_free_kernel(blocked, fx, fy, nx, ny):
        return -1, nx, ny
    return i, nx, ny


@njit(cache=True, nogil=True)
def _star_insert(blocked, tree, i_near, nx, ny, rad, nbr, stack):
    """RRT* insertion of ``(nx, ny)`` into tree 0: cheapest free parent, then rewire neighbours."""
    x, y, cost = tree.x, tree.y, tree.cost
    k = near(tree, 0, nx, ny, rad, nbr)
    parent = i_near
    best = cost[0, i_near] + dist(x[0, i_near], y[0, i_near], nx, ny)
    for j in range(k):
        i = nbr[j]
        if i == i_near:
            continue
        c = cost[0, i] + dist(x[0, i], y[0, i], nx, ny)
        if c < best and segment_free_kernel(blocked, x[0, i], y[0, i], nx, ny):
            best = c
            parent = i
    new = add_node(tree, 0, nx, ny, parent, best)
    for j in range(k):
        i = nbr[j]
        if i == parent:
            continue
        c = best + dist(x[0, i], y[0, i], nx, ny)
        if c < cost[0, i] - 1e-12 and segment_free_kernel(blocked, nx, ny, x[0, i], y[0, i]):
            reparent(tree, 0, i, new, c, stack)
    return new


@njit(cache=True, nogil=True)
def _with_goal(path, gx, gy):
    """``path`` ending exactly at the goal (appended unless its last point is the goal)."""
    if path[-1, 0] == gx and path[-1, 1] == gy:
        return path
    out = np.empty((path.shape[0] + 1, 2), np.float64)
    out[:-1] = path
    out[-1, 0] = gx
    out[-1, 1] = gy
    return out


@njit(cache=True, nogil=True)
def grow(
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
    bucket_side,  # side of a nearest-neighbour bucket, cells
):
    """The one tree-growth loop. Returns ``(status, iterations, first_iter, path, tree)``."""
    h, w = blocked.shape
    ntree = 2 if alg == ALG_CONNECT else 1
    tree = new_tree(ntree, min(cap, 1024), w, h, bucket_side)  # arrays double on demand up to cap
    nbuf = tree.x.shape[1] if alg == ALG_STAR else 0
    nbr = np.empty(nbuf, np.int32)
    stack = np.empty(nbuf, np.int32)
    goals = np.empty(nbuf, np.int32)
    n_goals = 0

    np.random.seed(seed)
    add_node(tree, 0, sx, sy, -1, 0.0)
    if alg == ALG_CONNECT:
        add_node(tree, 1, gx, gy, -1, 0.0)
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
                qx, qy = tree.x[b, 0], tree.y[b, 0]
            else:
                qx, qy = gx, gy
        else:
            qx = -0.5 + w * np.random.random()
            qy = -0.5 + h * np.random.random()
        if tree.count[a] >= tree.x.shape[1] or (alg == ALG_CONNECT and tree.count[b] >= tree.x.shape[1]):
            if tree.x.shape[1] >= cap:
                status = ST_CAPACITY
                break
            tree = enlarge(tree, cap)
            if alg == ALG_STAR:
                nbr = np.empty(tree.x.shape[1], np.int32)
                stack = np.empty(tree.x.shape[1], np.int32)
                more = np.empty(tree.x.shape[1], np.int32)
                more[:n_goals] = goals[:n_goals]
                goals = more
        i_near, nx, ny = _extend(blocked, tree, a, qx, qy, step)
        if i_near < 0:
            if alg == ALG_CONNECT:
                a = b
            continue

        if alg == ALG_CONNECT:
            ia = add_node(
                tree, a, nx, ny, i_near, tree.cost[a, i_near] + dist(tree.x[a, i_near], tree.y[a, i_near], nx, ny)
            )
            # connect tree b greedily towards the new node
            j = nearest(tree, b, nx, ny)
            reached = dist(tree.x[b, j], tree.y[b, j], nx, ny) < DUP
            while not reached:
                if tree.count[b] >= tree.x.shape[1]:
                    if tree.x.shape[1] >= cap:
                        break
                    tree = enlarge(tree, cap)
                fx, fy = tree.x[b, j], tree.y[b, j]
                px, py = _steer(fx, fy, nx, ny, step)
                if not segment_free_kernel(blocked, fx, fy, px, py):
                    break
                j = add_node(tree, b, px, py, j, tree.cost[b, j] + dist(fx, fy, px, py))
                reached = px == nx and py == ny
            if reached:
                i0, i1 = (ia, j) if a == 0 else (j, ia)
                head = trace(tree, 0, i0)
                tail = trace(tree, 1, i1)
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
                card = tree.count[0] + 1.0
                rad = min(step, gamma * math.sqrt(math.log(card) / card))
            new = _star_insert(blocked, tree, i_near, nx, ny, rad, nbr, stack)
        else:
            new = add_node(
                tree, 0, nx, ny, i_near, tree.cost[0, i_near] + dist(tree.x[0, i_near], tree.y[0, i_near], nx, ny)
            )

        dg = dist(nx, ny, gx, gy)
        if dg <= goal_tol and segment_free_kernel(blocked, nx, ny, gx, gy):
            if alg == ALG_RRT:
                path = _with_goal(trace(tree, 0, new), gx, gy)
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
            c = tree.cost[0, i] + dist(tree.x[0, i], tree.y[0, i], gx, gy)
            if c < bc:
                bc = c
                best = i
        path = _with_goal(trace(tree, 0, best), gx, gy)
        status = ST_SUCCESS
    return status, it, first_iter, path, tree
