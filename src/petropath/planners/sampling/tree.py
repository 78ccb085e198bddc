"""The search trees of the sampling planners and their nearest-neighbour index (compiled).

A :class:`Tree` holds one or two trees (``rrt_connect`` grows one from each end) as parallel
node arrays indexed ``[tree, node]``: position, parent, cost from the root, and the links of two
intrusive lists: the bucket list of a uniform grid of ``side``-cell buckets (the nearest-neighbour
index) and each node's child list (so RRT* can push a rewired cost down a subtree). Arrays double
on demand; ``count[t]`` is the number of nodes of tree ``t``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

__all__ = ["Tree", "new_tree", "add_node", "enlarge", "nearest", "near", "trace", "dist"]


class Tree(NamedTuple):
    """Node arrays of ``ntree`` trees (see the module docstring); cell units."""

    x: np.ndarray  # float64 (ntree, cap)
    y: np.ndarray  # float64 (ntree, cap)
    parent: np.ndarray  # int32 (ntree, cap); -1 at the root
    cost: np.ndarray  # float64 (ntree, cap): path length from the root, cells
    next_in_bucket: np.ndarray  # int32 (ntree, cap)
    first_child: np.ndarray  # int32 (ntree, cap); -1: a leaf
    next_sibling: np.ndarray  # int32 (ntree, cap)
    bucket_head: np.ndarray  # int32 (ntree, bw * bh); -1: empty bucket
    count: np.ndarray  # int64 (ntree,)
    side: float  # bucket side, cells
    bw: int  # buckets per row
    bh: int  # bucket rows


@njit(cache=True, nogil=True, inline="always")
def dist(ax, ay, bx, by):
    return math.sqrt((ax - bx) * (ax - bx) + (ay - by) * (ay - by))


@njit(cache=True, nogil=True)
def _node_arrays(ntree, n):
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
def new_tree(ntree, cap, width, height, side):
    """Empty trees with room for ``cap`` nodes each over a ``width`` x ``height`` cell map."""
    bw = int(math.ceil(width / side)) + 1
    bh = int(math.ceil(height / side)) + 1
    x, y, parent, cost, nxt, fc, ns = _node_arrays(ntree, cap)
    head = np.full((ntree, bw * bh), -1, np.int32)
    return Tree(x, y, parent, cost, nxt, fc, ns, head, np.zeros(ntree, np.int64), side, bw, bh)


@njit(cache=True, nogil=True)
def enlarge(tree, cap):
    """The trees with their node arrays doubled (at most ``cap`` nodes), contents kept."""
    old = tree.x.shape[1]
    x, y, parent, cost, nxt, fc, ns = _node_arrays(tree.x.shape[0], min(2 * old, cap))
    x[:, :old] = tree.x
    y[:, :old] = tree.y
    parent[:, :old] = tree.parent
    cost[:, :old] = tree.cost
    nxt[:, :old] = tree.next_in_bucket
    fc[:, :old] = tree.first_child
    ns[:, :old] = tree.next_sibling
    return Tree(x, y, parent, cost, nxt, fc, ns, tree.bucket_head, tree.count, tree.side, tree.bw, tree.bh)


@njit(cache=True, nogil=True, inline="always")
def _bucket_xy(tree, x, y):
    bx = int((x + 0.5) / tree.side)
    by = int((y + 0.5) / tree.side)
    return min(max(bx, 0), tree.bw - 1), min(max(by, 0), tree.bh - 1)


@njit(cache=True, nogil=True)
def add_node(tree, t, x, y, parent, cost):
    """Append a node to tree ``t`` (into its bucket and its parent's child list); its index."""
    i = tree.count[t]
    tree.x[t, i] = x
    tree.y[t, i] = y
    tree.parent[t, i] = parent
    tree.cost[t, i] = cost
    tree.first_child[t, i] = -1
    tree.next_sibling[t, i] = -1
    if parent >= 0:
        tree.next_sibling[t, i] = tree.first_child[t, parent]
        tree.first_child[t, parent] = i
    bx, by = _bucket_xy(tree, x, y)
    b = by * tree.bw + bx
    tree.next_in_bucket[t, i] = tree.bucket_head[t, b]
    tree.bucket_head[t, b] = i
    tree.count[t] = i + 1
    return i


@njit(cache=True, nogil=True)
def nearest(tree, t, qx, qy):
    """Index of the node of tree ``t`` nearest to ``(qx, qy)``: ring search of the bucket grid.

    After ring ``r`` every unvisited node is at least ``r * side`` away, so the search stops once
    the best distance is within that; if the rings would visit more buckets than there are
    nodes, a linear scan is cheaper and replaces them.
    """
    n = tree.count[t]
    best = -1
    bd = np.inf
    if n > 32:
        cx, cy = _bucket_xy(tree, qx, qy)
        scanned = 0
        for r in range(max(tree.bw, tree.bh) + 1):
            for by in range(cy - r, cy + r + 1):
                if by < 0 or by >= tree.bh:
                    continue
                edge_row = by == cy - r or by == cy + r
                bx = cx - r
                while bx <= cx + r:
                    if 0 <= bx < tree.bw:
                        i = tree.bucket_head[t, by * tree.bw + bx]
                        while i >= 0:
                            d = dist(tree.x[t, i], tree.y[t, i], qx, qy)
                            if d < bd:
                                bd = d
                                best = i
                            i = tree.next_in_bucket[t, i]
                    scanned += 1
                    bx += 1 if (edge_row or r == 0) else 2 * r
            if best >= 0 and bd <= r * tree.side:
                return best
            if scanned > n:
                break
    for i in range(n):
        d = dist(tree.x[t, i], tree.y[t, i], qx, qy)
        if d < bd:
            bd = d
            best = i
    return best


@njit(cache=True, nogil=True)
def near(tree, t, qx, qy, rad, out):
    """Write the indices of the nodes of tree ``t`` within ``rad`` of ``(qx, qy)``; return how many."""
    cx, cy = _bucket_xy(tree, qx, qy)
    R = int(math.ceil(rad / tree.side))
    k = 0
    for by in range(max(cy - R, 0), min(cy + R, tree.bh - 1) + 1):
        for bx in range(max(cx - R, 0), min(cx + R, tree.bw - 1) + 1):
            i = tree.bucket_head[t, by * tree.bw + bx]
            while i >= 0:
                if dist(tree.x[t, i], tree.y[t, i], qx, qy) <= rad and k < out.shape[0]:
                    out[k] = i
                    k += 1
                i = tree.next_in_bucket[t, i]
    return k


@njit(cache=True, nogil=True)
def reparent(tree, t, c, p, cost, stack):
    """Make ``p`` the parent of node ``c`` at ``cost`` and push the new costs down its subtree."""
    old = tree.parent[t, c]
    fc, ns = tree.first_child, tree.next_sibling
    if fc[t, old] == c:  # unlink c from its old parent's child list
        fc[t, old] = ns[t, c]
    else:
        k = fc[t, old]
        while ns[t, k] != c:
            k = ns[t, k]
        ns[t, k] = ns[t, c]
    tree.parent[t, c] = p
    ns[t, c] = fc[t, p]
    fc[t, p] = c
    tree.cost[t, c] = cost
    top = 0
    stack[top] = c
    top += 1
    while top > 0:
        top -= 1
        q = stack[top]
        ch = fc[t, q]
        while ch >= 0:
            tree.cost[t, ch] = tree.cost[t, q] + dist(tree.x[t, ch], tree.y[t, ch], tree.x[t, q], tree.y[t, q])
            stack[top] = ch
            top += 1
            ch = ns[t, ch]


@njit(cache=True, nogil=True)
def trace(tree, t, i):
    """The path from the root of tree ``t`` to node ``i``, ``(M, 2)``."""
    m = 0
    j = i
    while j >= 0:
        m += 1
        j = tree.parent[t, j]
    out = np.empty((m, 2), np.float64)
    j = i
    for k in range(m - 1, -1, -1):
        out[k, 0] = tree.x[t, j]
        out[k, 1] = tree.y[t, j]
        j = tree.parent[t, j]
    return out
