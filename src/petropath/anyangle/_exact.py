"""The exact stage of the any-angle planner: a bounded A* over *every* free cell centre.

Given a free path of length ``U`` (the fast stage's answer), :func:`exact_search` either finds a
strictly shorter free lattice path or proves there is none. It is A* on the visibility graph of
all free cell centres (the definition of the problem, the same graph the tests' brute-force oracle
searches), made affordable by three bounds:

- only cells ``v`` with ``|s v| + |v t| < U`` can lie on a shorter path: that ellipse is the
  *region*, and the search refuses to start when it holds more than ``max_cells`` free cells;
- expanding ``u`` visits only the cells of the smaller ellipse ``g(u) + |u v| + |v t| < U``
  (row by row, an interval per row);
- a segment is tested only when it would lower the cell's distance, so a cell that sees the
  parent of ``u`` (and so already got a distance at least as good from it) costs no test.

The Euclidean heuristic is consistent, so a popped cell's distance is final and the first time
the goal is popped its distance is the optimum. With ``U = inf`` the region is every free cell
(used when the fast stage found no path).

Coordinates are cells ``(x, y)``, ``blocked[y, x]``; the segment rule is
:func:`petropath.geometry.segment_free_kernel` (closed supercover).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from petropath.anyangle._kernels import _box, _length, _row_span, _trace
from petropath.anyangle._sweep import ALL, sweep_within
from petropath.geometry import beside_end_blocked, norm, segment_free_kernel
from petropath.search._heap import heap_pop, heap_push

#: lengths within this of the bound are not "strictly shorter"
_TOL = 1e-9
#: the margin of a clipped sweep over the ellipse of interest (see ``sweep_within``)
_CLIP = np.sqrt(2.0) + 1e-6


@njit(cache=True, nogil=True)
def region_size(blocked, sx, sy, tx, ty, bound, stop):
    """Free cells ``v`` with ``|s v| + |v t| < bound`` (every free cell when ``bound`` is inf),
    counted up to ``stop`` (the count returned is then ``stop``).

    Only the rows of the ellipse's bounding box are scanned, and the distance test runs only on
    the cells near its rim: the cells of a row strictly inside the ellipse of ``bound - 1e-3``
    are in the region whatever rounding does (a 512 x 512 map's rows and two square roots a
    cell made this count cost as much as a link sweep on Berlin_0_256's shorter queries)."""
    h, w = blocked.shape
    n = 0
    if bound == np.inf:
        for y in range(h):
            for x in range(w):
                if not blocked[y, x]:
                    n += 1
                    if n >= stop:
                        return stop
        return n
    _x0, y0, _x1, y1 = _box(blocked.shape, sx, sy, tx, ty, bound)
    inner = bound - 1e-3 > norm(float(tx - sx), float(ty - sy))
    for y in range(y0, y1 + 1):
        xa, xb = _row_span(sx, sy, tx, ty, bound, y, w)
        ia, ib = 0, -1
        if inner:
            ia, ib = _row_span(sx, sy, tx, ty, bound - 1e-3, y, w)
            ia += 1  # the spans have a cell of slack on each side
            ib -= 1
        for x in range(xa, xb + 1):
            if blocked[y, x]:
                continue
            if ia <= x <= ib or (
                norm(float(x - sx), float(y - sy)) + norm(float(tx - x), float(ty - y)) < bound - _TOL
            ):
                n += 1
                if n >= stop:
                    return stop
    return n


@njit(cache=True, nogil=True, inline="always")
def _relax(g, par, hk, hs, hn, cap, u, gu, ux, uy, x, y, w, tx, ty):
    """Lower cell ``(x, y)``'s distance to ``g(u) + |u (x, y)|`` through ``u`` and push it;
    returns the heap, its size and its capacity (grown when full)."""
    v = y * w + x
    nd = gu + norm(float(x - ux), float(y - uy))
    hv = norm(float(tx - x), float(ty - y))
    g[v] = nd
    par[v] = u
    if hn == cap:
        cap *= 2
        hk2 = np.empty(2 * cap)
        hk2[: 2 * hn] = hk[: 2 * hn]
        hs2 = np.empty(cap, np.int64)
        hs2[:hn] = hs[:hn]
        hk = hk2
        hs = hs2
    heap_push(hk, hs, hn, nd + hv, nd, v)
    return hk, hs, hn + 1, cap


@njit(cache=True, nogil=True, inline="always")
def _improves(g, closed, blocked, gu, ux, uy, x, y, w, tx, ty, bound, finite):
    """Could a free segment ``u -> (x, y)`` lower that cell's distance and still beat ``bound``?"""
    v = y * w + x
    if closed[v] or blocked[y, x]:
        return False
    nd = gu + norm(float(x - ux), float(y - uy))
    if nd >= g[v] - _TOL:
        return False
    return not (finite and nd + norm(float(tx - x), float(ty - y)) >= bound - _TOL)


@njit(cache=True, nogil=True)
def exact_search(blocked, sx, sy, tx, ty, bound, swept):
    """A* over all free cell centres for a path strictly shorter than ``bound``, on the view of
    the map inside the bounding box of the ellipse ``|s v| + |v t| < bound`` (grown by a cell,
    :func:`petropath.anyangle._kernels._box`): every cell a segment between two cells of the
    ellipse can touch lies in it, so the answer is the same as on the whole map, and the search's
    arrays grow with the box, not the map (a short query on a 512 x 512 map allocated 4.5 MB).
    See :func:`_search`, whose answer it returns in map coordinates.
    """
    x0, y0, x1, y1 = _box(blocked.shape, sx, sy, tx, ty, bound)
    path, length, expanded, tests = _search(
        blocked[y0 : y1 + 1, x0 : x1 + 1], sx - x0, sy - y0, tx - x0, ty - y0, bound, swept
    )
    path[:, 0] += x0
    path[:, 1] += y0
    return path, length, expanded, tests


@njit(cache=True, nogil=True)
def _search(blocked, sx, sy, tx, ty, bound, swept):
    """A* over all free cell centres for a path strictly shorter than ``bound``.

    Expanding ``u`` looks only at the ellipse ``g(u) + |u v| + |v t| < bound``. The cells in
    sight there are found one of two ways, with the same result: scanning the ellipse row by row
    and testing a segment only when it would lower a cell's distance, or (``swept``) one exact
    visibility sweep clipped to the ellipse (:func:`petropath.anyangle._sweep.sweep_within`),
    which needs no segment test and pays off where cells see little of the ellipse.
    Returns ``(path, length, expanded, tests)``: the shortest path (k, 2) int64 when one is
    shorter than ``bound`` (else an empty array and inf), the cells expanded and the segments
    tested (or sweeps run). Call :func:`region_size` first: the work grows with the square of
    the region.
    """
    h, w = blocked.shape
    n_cells = h * w
    g = np.full(n_cells, np.inf)
    par = np.full(n_cells, -1, np.int64)
    closed = np.zeros(n_cells, np.bool_)
    all_ids = np.arange(n_cells if swept else 0).reshape((h, w) if swept else (0, 0))
    seen = np.empty(n_cells if swept else 0, np.int64)
    cap = 1024
    hk = np.empty(2 * cap)
    hs = np.empty(cap, np.int64)
    hn = 0
    s = sy * w + sx
    t = ty * w + tx
    g[s] = 0.0
    heap_push(hk, hs, hn, norm(float(tx - sx), float(ty - sy)), 0.0, s)
    hn += 1
    expanded = 0
    tests = 0
    finite = bound < np.inf
    while hn > 0:
        u = heap_pop(hk, hs, hn)
        hn -= 1
        if closed[u]:
            continue
        closed[u] = True
        expanded += 1
        if u == t:
            break
        ux = u % w
        uy = u // w
        gu = g[u]
        rest = bound - gu  # |u v| + |v t| must stay below this
        if swept:
            tests += 1
            c = sweep_within(blocked, all_ids, ux, uy, ALL, tx, ty, rest + _CLIP if finite else np.inf, seen)
            for q in range(c):
                x = seen[q] % w
                y = seen[q] // w
                if _improves(g, closed, blocked, gu, ux, uy, x, y, w, tx, ty, bound, finite):
                    hk, hs, hn, cap = _relax(g, par, hk, hs, hn, cap, u, gu, ux, uy, x, y, w, tx, ty)
            continue
        y0 = 0
        y1 = h - 1
        if finite:
            my = 0.5 * (uy + ty)
            y0 = max(0, int(np.floor(my - 0.5 * rest)))
            y1 = min(h - 1, int(np.ceil(my + 0.5 * rest)))
        for y in range(y0, y1 + 1):
            if finite:
                xa, xb = _row_span(ux, uy, tx, ty, rest, y, w)
            else:
                xa, xb = 0, w - 1
            for x in range(xa, xb + 1):
                if not _improves(g, closed, blocked, gu, ux, uy, x, y, w, tx, ty, bound, finite):
                    continue
                if beside_end_blocked(blocked, x, y, ux, uy):
                    continue
                tests += 1
                if not segment_free_kernel(blocked, float(ux), float(uy), float(x), float(y)):
                    continue
                hk, hs, hn, cap = _relax(g, par, hk, hs, hn, cap, u, gu, ux, uy, x, y, w, tx, ty)
    if not closed[t]:
        return np.zeros((0, 2), np.int64), np.inf, expanded, tests
    ids = np.arange(n_cells)
    return _trace(par, ids % w, ids // w, t), g[t], expanded, tests


@njit(cache=True, nogil=True)
def exact_stage(blocked, sx, sy, tx, ty, path, max_cells, swept_min, sight, n=-1):
    """Prove ``path`` (empty: none found) optimal or replace it by the optimum, when at most
    ``max_cells`` free cells could lie on a shorter path (:func:`region_size`).

    The cells in sight come from clipped sweeps when the region holds at least ``swept_min``
    cells and more than a corner cell sees (``sight``, the corner graph's sample), from row
    scans and segment tests otherwise: the same answer, whichever is faster (sweeps were 2-3x
    faster on rooms and random maps, slower on small regions and open maps).

    ``n``: the region's size when the caller has counted it already (-1: count it here).
    Returns ``(path, proven, stats)``, stats = (region cells or -1 when refused, swept,
    expanded, tests, improved).
    """
    stats = np.zeros(5, np.int64)
    bound = _length(path) if path.shape[0] else np.inf
    if n < 0:
        n = region_size(blocked, sx, sy, tx, ty, bound, max_cells + 1)
    if n > max_cells:
        stats[0] = -1
        return path, False, stats
    swept = n >= swept_min and sight < n
    better, _, expanded, tests = exact_search(blocked, sx, sy, tx, ty, bound, swept)
    stats[0], stats[1], stats[2], stats[3] = n, swept, expanded, tests
    if better.shape[0]:
        stats[4] = 1
        return better, True, stats
    return path, True, stats
