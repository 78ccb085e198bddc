"""Compiled cores of the per-path metrics (:mod:`petropath.metrics`, :mod:`petropath.motion`).

They run on every planning answer (the service computes a record's metrics for each request), so
they are compiled and release the GIL: concurrent requests then share the cores instead of
queueing for the interpreter. Each kernel reproduces, operation for operation, the NumPy/Python
code it replaced (tests/test_metrics_kernels.py checks bit-for-bit equality against those
implementations kept there as oracles). Two things stay outside on purpose because numba's libm
calls round differently from CPython/NumPy in the last bit: heading angles (``np.arctan2``) and
segment lengths (``math.hypot``); the callers compute them and pass them in.

Coordinates are cell units ``(x, y)``; cell ``(i, j)`` covers ``[i - 0.5, i + 0.5] x [j - 0.5, j + 0.5]``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from petropath.geometry import _walk_segment

__all__ = [
    "touched_cells",
    "unique_cells",
    "min_clearance_cells",
    "clearance_at",
    "clean_cuts",
    "line_cuts_kernel",
    "polyline_pieces",
    "turning_vertices",
]

#: cut parameters closer than this are one cut (a segment through a grid vertex crosses two lines there)
_CUT_GAP = 1e-12


@njit(cache=True, nogil=True)
def touched_cells(pts):
    """Every cell each segment of the polyline ``pts`` (N >= 2) touches, segment by segment,
    with repeats: ``(K, 2)`` int64 of ``(x, y)`` (the supercover of :func:`petropath.geometry.segment_cells`)."""
    n = pts.shape[0]
    size = 0
    for i in range(n - 1):
        size += int(3 * (abs(pts[i + 1, 0] - pts[i, 0]) + abs(pts[i + 1, 1] - pts[i, 1]))) + 8
    out = np.empty((size, 2), np.int64)
    pos = 0
    for i in range(n - 1):
        room = int(3 * (abs(pts[i + 1, 0] - pts[i, 0]) + abs(pts[i + 1, 1] - pts[i, 1]))) + 8
        k = _walk_segment(pts[i, 0], pts[i, 1], pts[i + 1, 0], pts[i + 1, 1], out[pos : pos + room]) - 1
        pos += min(k, room)
    return out[:pos]


@njit(cache=True, nogil=True)
def unique_cells(cells):
    """The distinct rows of ``cells`` ((K, 2) int64, K >= 1), sorted by x then y (as ``np.unique(axis=0)``)."""
    x0, y0 = cells[:, 0].min(), cells[:, 1].min()
    span = cells[:, 1].max() - y0 + 1
    keys = np.unique((cells[:, 0] - x0) * span + (cells[:, 1] - y0))
    out = np.empty((keys.shape[0], 2), np.int64)
    for i in range(keys.shape[0]):
        out[i, 0] = keys[i] // span + x0
        out[i, 1] = keys[i] % span + y0
    return out


@njit(cache=True, nogil=True)
def clearance_at(blocked, x, y, below):
    """Distance, cells, from cell (x, y)'s centre to the nearest blocked centre, cells off the map
    counting as blocked (``GridMap.clearance_cells[y, x]`` exactly, the same double), or ``inf``
    when it is at least ``below``: rings of growing Chebyshev radius r, whose cells are all at
    least r away, until r reaches the best distance found (or ``below``)."""
    h, w = blocked.shape
    best2 = below * below
    found = False
    r = 0
    while r * r < best2:
        # the ring's two rows, then its two columns without their corners
        for cy in range(y - r, y + r + 1, max(2 * r, 1)):  # y - r and y + r (y alone at r = 0)
            for cx in range(x - r, x + r + 1):
                if cx < 0 or cy < 0 or cx >= w or cy >= h or blocked[cy, cx]:
                    d2 = float((cx - x) * (cx - x) + (cy - y) * (cy - y))
                    if d2 < best2:
                        best2, found = d2, True
        for cx in range(x - r, x + r + 1, max(2 * r, 1)):
            for cy in range(y - r + 1, y + r):
                if cx < 0 or cy < 0 or cx >= w or cy >= h or blocked[cy, cx]:
                    d2 = float((cx - x) * (cx - x) + (cy - y) * (cy - y))
                    if d2 < best2:
                        best2, found = d2, True
        r += 1
    return np.sqrt(best2) if found else np.inf


@njit(cache=True, nogil=True)
def min_clearance_cells(pts, blocked):
    """Smallest :func:`clearance_at` over the cells the polyline touches (indices clipped to the
    map), without a distance transform of the whole map (on a 64 M-cell map that took 7 s and
    2 GB for one path's metrics). The clearance is 1-Lipschitz, so a cell within ``c - best`` of
    the last cell measured (clearance at least ``c``) cannot beat ``best`` and is skipped: the
    searches stay small near obstacles and few in open floor."""
    h, w = blocked.shape
    cells = touched_cells(pts)
    best = np.inf
    ax = ay = -1
    c_a = 0.0
    for i in range(cells.shape[0]):
        x = min(max(cells[i, 0], 0), w - 1)
        y = min(max(cells[i, 1], 0), h - 1)
        if ax >= 0 and c_a - np.sqrt(float((x - ax) * (x - ax) + (y - ay) * (y - ay))) >= best:
            continue
        # searched up to twice the best: a cell that far out proves the next ~best cells need no
        # search (the cheapest certificate per skipped cell: (2 best)^2 / best)
        c = clearance_at(blocked, x, y, 2.0 * best)
        ax, ay, c_a = x, y, min(c, 2.0 * best)
        if c < best:
            best = c
    return best


@njit(cache=True, nogil=True)
def clean_cuts(t):
    """Cut parameters of a piece, sorted in [0, 1]: 0, 1 and the ``t`` strictly inside, without
    repeats or cuts within ``_CUT_GAP`` of the previous one, the last one exactly 1."""
    inner = 0
    for v in t:
        if 0.0 < v < 1.0:
            inner += 1
    s = np.empty(inner + 2)
    s[0], s[1] = 0.0, 1.0
    k = 2
    for v in t:
        if 0.0 < v < 1.0:
            s[k] = v
            k += 1
    s = np.sort(s)
    out = np.empty(s.shape[0])
    m = 0
    for i in range(s.shape[0]):
        if i == 0 or s[i] - s[i - 1] > _CUT_GAP:
            out[m] = s[i]
            m += 1
    out[m - 1] = 1.0
    return out[:m]


@njit(cache=True, nogil=True)
def line_cuts_kernel(ax, ay, bx, by):
    """Cuts of the segment a -> b at the lines ``x = i + 0.5``, ``y = j + 0.5`` and the cell under
    each part's midpoint (see :func:`petropath.trajectory.zones.line_cuts`)."""
    count = 0
    for lo, hi in ((min(ax, bx), max(ax, bx)), (min(ay, by), max(ay, by))):
        if hi - lo > 0:
            count += max(0, math.floor(hi - 0.5) - math.ceil(lo - 0.5) + 1)
    t = np.empty(count)
    k = 0
    for a, b in ((ax, bx), (ay, by)):
        lo, hi = min(a, b), max(a, b)
        if hi - lo > 0:
            for line in range(math.ceil(lo - 0.5), math.floor(hi - 0.5) + 1):
                t[k] = (line + 0.5 - a) / (b - a)
                k += 1
    cuts = clean_cuts(t)
    cells = np.empty((cuts.shape[0] - 1, 2), np.int64)
    for i in range(cuts.shape[0] - 1):
        u = 0.5 * (cuts[i] + cuts[i + 1])
        cells[i, 0] = np.int64(np.rint(ax + u * (bx - ax)))
        cells[i, 1] = np.int64(np.rint(ay + u * (by - ay)))
    return cuts, cells


@njit(cache=True, nogil=True)
def polyline_pieces(pts, seg_len_m, vertex_cap, vertex_pause, vmax, cost):
    """The constant-cap pieces of a polyline for :func:`petropath.trajectory.profile.speed_plan`.

    ``pts`` (N, 2) cells without repeated vertices, ``seg_len_m`` (N - 1) segment lengths in
    metres, ``vertex_cap`` / ``vertex_pause`` (N) the cap (m/s) and pause (s) at each vertex,
    ``vmax`` the top speed (m/s), ``cost`` the (H, W) cost layer or a (0, 0) array for none: each
    segment is cut at cell boundaries and capped at ``vmax / cost`` in each part.
    Returns ``(lengths_m, caps_mps, junction_caps_mps, pauses_s, vertex_piece)``; vertex ``i``
    is junction ``vertex_piece[i]``.
    """
    n = pts.shape[0]
    h, w = cost.shape
    zones = h > 0
    cap = 2 * (n - 1)
    lengths, caps = np.empty(cap), np.empty(cap)
    jcaps, pauses = np.empty(cap + 1), np.empty(cap + 1)
    jcaps[0], pauses[0] = 0.0, 0.0
    vertex_at = np.zeros(n, np.int64)
    m = 0
    for i in range(n - 1):
        seg = seg_len_m[i]
        if zones:
            cuts, cells = line_cuts_kernel(pts[i, 0], pts[i, 1], pts[i + 1, 0], pts[i + 1, 1])
        else:
            cuts, cells = np.array([0.0, 1.0]), np.zeros((1, 2), np.int64)
        parts = cuts.shape[0] - 1
        if m + parts > lengths.shape[0]:  # grow the buffers
            cap = 2 * (m + parts)
            lengths, caps = _grow(lengths, cap), _grow(caps, cap)
            jcaps, pauses = _grow(jcaps, cap + 1), _grow(pauses, cap + 1)
        for k in range(parts):
            lengths[m] = (cuts[k + 1] - cuts[k]) * seg
            if zones:
                x = min(max(cells[k, 0], 0), w - 1)
                y = min(max(cells[k, 1], 0), h - 1)
                caps[m] = vmax / cost[y, x]
            else:
                caps[m] = vmax
            m += 1
            jcaps[m] = np.inf
            pauses[m] = 0.0
        jcaps[m] = vertex_cap[i + 1]
        pauses[m] = vertex_pause[i + 1]
        vertex_at[i + 1] = m
    return lengths[:m].copy(), caps[:m].copy(), jcaps[: m + 1].copy(), pauses[: m + 1].copy(), vertex_at


@njit(cache=True, nogil=True)
def _grow(a, size):
    out = np.empty(size)
    out[: a.shape[0]] = a
    return out


@njit(cache=True, nogil=True)
def turning_vertices(q, tol):
    """Which vertices of ``q`` (N >= 3, no repeated vertices) to keep: the two ends and every
    vertex where the heading changes (cross product above ``tol`` relative to the two edge
    lengths) or reverses."""
    n = q.shape[0]
    keep = np.ones(n, np.bool_)
    for i in range(1, n - 1):
        u0, u1 = q[i, 0] - q[i - 1, 0], q[i, 1] - q[i - 1, 1]
        v0, v1 = q[i + 1, 0] - q[i, 0], q[i + 1, 1] - q[i, 1]
        cross = u0 * v1 - u1 * v0
        scale = max(1.0, math.hypot(u0, u1) * math.hypot(v0, v1))
        keep[i] = abs(cross) > tol * scale or u0 * v0 + u1 * v1 < 0
    return keep
