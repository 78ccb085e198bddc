"""Compiled parts of the any-angle planner: corner cells, their visibility graph, the query
search and the local refinement of a path.

Coordinates are cells ``(x, y)``, ``blocked[y, x]``; cells off the map count as blocked. The one
segment rule is :func:`petropath.geometry.segment_free_kernel` (closed supercover).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from petropath.anyangle._sweep import _OCT, ALL, sweep
from petropath.geometry import beside_end_blocked, norm, pull_taut, segment_free_kernel
from petropath.search._heap import heap_grow as _heap_grow
from petropath.search._heap import heap_pop as _heap_pop
from petropath.search._heap import heap_push as _heap_push

_INF = np.inf


@njit(cache=True, nogil=True, inline="always")
def _is_blocked(blocked, x, y):
    h, w = blocked.shape
    return x < 0 or y < 0 or x >= w or y >= h or blocked[y, x]


@njit(cache=True, nogil=True)
def corner_cells(blocked):
    """Free cells around the convex corners of the obstacles, with a mask of their roles.

    A grid vertex (a corner of four cells) with exactly one blocked cell among its four is a
    convex corner of the obstacles; a cell-centre path bends around it at one of the three free
    cells that share it: the one diagonally opposite the blocked cell, or one of the two beside
    it (a bend under an obstacle's edge can round two corners at once). Returns ``cells`` (n, 2)
    int64 ``(x, y)`` and ``mask`` (n,) int64: bit ``q`` (``q = (sx > 0) + 2 (sy > 0)``) when the
    cell shares a convex corner whose blocked cell lies in direction ``(sx, sy)`` from the
    corner; bit ``4 + k`` when the cell is beside that blocked cell, on its side ``k`` (0: +x,
    1: -x, 2: +y, 3: -y); bit 8 when it is the diagonal cell. See :func:`_taut`.
    """
    h, w = blocked.shape
    m = np.zeros((h, w), np.int64)
    for vy in range(h + 1):
        for vx in range(w + 1):
            cnt = 0
            bx = 0
            by = 0
            for dy in range(-1, 1):
                for dx in range(-1, 1):
                    if _is_blocked(blocked, vx + dx, vy + dy):
                        cnt += 1
                        bx = vx + dx
                        by = vy + dy
            if cnt != 1:
                continue
            ox = vx - 1 if bx == vx else vx
            oy = vy - 1 if by == vy else vy
            sx = 1 if bx > ox else -1
            sy = 1 if by > oy else -1
            q = 1 << ((sx > 0) + 2 * (sy > 0))
            m[oy, ox] |= q | 256
            # the cell beside the blocked one along x has it on its +-y side, and vice versa
            m[oy, bx] |= q | (1 << (6 if by > oy else 7))
            m[by, ox] |= q | (1 << (4 if bx > ox else 5))
    n = 0
    for y in range(h):
        for x in range(w):
            if m[y, x]:
                n += 1
    cells = np.empty((n, 2), np.int64)
    mask = np.empty(n, np.int64)
    n = 0
    for y in range(h):
        for x in range(w):
            if m[y, x]:
                cells[n, 0] = x
                cells[n, 1] = y
                mask[n] = m[y, x]
                n += 1
    return cells, mask


@njit(cache=True, nogil=True, inline="always")
def _taut(mask, dx, dy):
    """Can a shortest path bend at a corner cell along direction ``(dx, dy)``?

    Around a convex corner whose blocked cell lies in quadrant ``(sx, sy)``, a taut path keeps
    both of the obstacle's edges at that corner on one side: ``dx dy sx sy <= 0``. Beside
    an obstacle's edge, a path bends around it only when both its segments head towards that
    side (or along it).
    """
    p = dx * dy
    for q in range(4):
        if mask & (1 << q):
            sx = 1 if q & 1 else -1
            sy = 1 if q & 2 else -1
            if p * sx * sy <= 0:
                return True
    if (mask & 16 and dx >= 0) or (mask & 32 and dx <= 0):
        return True
    return bool((mask & 64 and dy >= 0) or (mask & 128 and dy <= 0))


@njit(cache=True, nogil=True)
def corner_ids(shape, cells):
    """The id map (h, w) int32 of ``cells``: ``ids[y, x]`` is the cell's index, -1 elsewhere."""
    ids = np.full(shape, -1, np.int32)
    for i in range(cells.shape[0]):
        ids[cells[i, 1], cells[i, 0]] = i
    return ids


@njit(cache=True, nogil=True, inline="always")
def _collinear_via(ids, mask, xi, yi, dx, dy):
    """Is there a corner cell strictly inside the segment ``(xi, yi) -> + (dx, dy)`` that a
    path may pass straight through (taut both ways)? Then the edge is redundant: the two
    shorter edges through that cell have the same total length."""
    a = abs(dx)
    b = abs(dy)
    while b:  # gcd: the lattice points on the segment
        a, b = b, a % b
    for k in range(1, a):
        v = ids[yi + (dy // a) * k, xi + (dx // a) * k]
        if v >= 0 and _taut(mask[v], dx, dy) and _taut(mask[v], -dx, -dy):
            return True
    return False


@njit(cache=True, nogil=True, inline="always")
def _wanted(mask, ids, i, j, xi, yi, dx, dy):
    """Is the segment from corner cell ``i`` at ``(xi, yi)`` to ``j`` at ``+ (dx, dy)`` an edge
    if it is free: taut at both ends, and not straight through a third corner cell?"""
    return _taut(mask[i], dx, dy) and _taut(mask[j], -dx, -dy) and not _collinear_via(ids, mask, xi, yi, dx, dy)


@njit(cache=True, nogil=True, inline="always")
def _append(ea, eb, m, i, j):
    """Append edge ``i - j`` as number ``m`` (arrays doubled when full)."""
    if m == ea.shape[0]:
        ea2 = np.empty(2 * m, np.int64)
        eb2 = np.empty(2 * m, np.int64)
        ea2[:m] = ea[:m]
        eb2[:m] = eb[:m]
        ea = ea2
        eb = eb2
    ea[m] = i
    eb[m] = j
    return ea, eb


@njit(cache=True, nogil=True)
def build_graph(blocked, cells, mask, max_edges):
    """Visibility graph over corner cells: CSR ``(indptr, indices, weights)``.

    An edge joins two corner cells when the segment between them is free and taut at both
    ends, and does not pass straight through a third corner cell (:func:`_collinear_via`: on
    maps of streets and walls most corner cells line up, and those long edges only repeat the
    short ones). Returns ``ok = False`` (and empty arrays) when there would be more than
    ``max_edges`` directed edges, so dense maps stop early instead of filling memory.
    """
    n = cells.shape[0]
    ids = corner_ids(blocked.shape, cells)
    ea = np.empty(1024, np.int64)
    eb = np.empty(1024, np.int64)
    m = 0
    for i in range(n):
        xi = cells[i, 0]
        yi = cells[i, 1]
        for j in range(i + 1, n):
            dx = cells[j, 0] - xi
            dy = cells[j, 1] - yi
            if not _wanted(mask, ids, i, j, xi, yi, dx, dy):
                continue
            if beside_end_blocked(blocked, cells[j, 0], cells[j, 1], xi, yi) or beside_end_blocked(
                blocked, xi, yi, cells[j, 0], cells[j, 1]
            ):
                continue  # most corner pairs face an obstacle: rejected without a walk
            if not segment_free_kernel(blocked, float(xi), float(yi), float(cells[j, 0]), float(cells[j, 1])):
                continue
            ea, eb = _append(ea, eb, m, i, j)
            m += 1
            if 2 * m > max_edges:
                return False, np.zeros(1, np.int64), np.zeros(0, np.int64), np.zeros(0)
    return (True,) + _csr(cells, ea, eb, m)


@njit(cache=True, nogil=True)
def build_graph_swept(blocked, cells, mask, max_edges):
    """The graph of :func:`build_graph`, found by an exact visibility sweep from each corner cell
    (:func:`petropath.anyangle._sweep.sweep`) instead of testing every pair: its work grows with
    what each cell sees, not with the square of the number of cells, so maps with a hundred
    thousand corner cells are built in a fraction of a second."""
    n = cells.shape[0]
    ids = corner_ids(blocked.shape, cells)
    seen = np.empty(n, np.int64)
    octants = np.zeros(8, np.int64)
    ea = np.empty(1024, np.int64)
    eb = np.empty(1024, np.int64)
    m = 0
    for i in range(n):
        xi = cells[i, 0]
        yi = cells[i, 1]
        for o in range(4):  # forward only; an octant no taut path leaves by is not swept
            a, b, cc, d = _OCT[o, 0], _OCT[o, 1], _OCT[o, 2], _OCT[o, 3]
            if _taut(mask[i], 2 * a + b, 2 * cc + d):
                octants[o] = 1
            else:
                octants[o] = 2 if o % 2 == 0 and _taut(mask[i], a, cc) else 0
        c = sweep(blocked, ids, xi, yi, octants, seen)
        for q in range(c):
            j = seen[q]
            if not _wanted(mask, ids, i, j, xi, yi, cells[j, 0] - xi, cells[j, 1] - yi):
                continue
            ea, eb = _append(ea, eb, m, i, j)
            m += 1
            if 2 * m > max_edges:
                return False, np.zeros(1, np.int64), np.zeros(0, np.int64), np.zeros(0)
    return (True,) + _csr(cells, ea, eb, m)


@njit(cache=True, nogil=True)
def _csr(cells, ea, eb, m):
    """CSR ``(indptr, indices, weights)`` of the ``m`` undirected edges ``ea[k] - eb[k]``."""
    n = cells.shape[0]
    indptr = np.zeros(n + 1, np.int64)
    for k in range(m):
        indptr[ea[k] + 1] += 1
        indptr[eb[k] + 1] += 1
    for i in range(n):
        indptr[i + 1] += indptr[i]
    fill = indptr[:-1].copy()
    indices = np.empty(2 * m, np.int64)
    weights = np.empty(2 * m)
    for k in range(m):
        a = ea[k]
        b = eb[k]
        d = norm(float(cells[a, 0] - cells[b, 0]), float(cells[a, 1] - cells[b, 1]))
        indices[fill[a]] = b
        weights[fill[a]] = d
        fill[a] += 1
        indices[fill[b]] = a
        weights[fill[b]] = d
        fill[b] += 1
    return indptr, indices, weights


@njit(cache=True, nogil=True)
def _dijkstra(indptr, indices, weights, src, out, col):
    """Graph distances from node ``src`` into column ``col`` of ``out`` (n, k) (inf: unreached)."""
    n = indptr.shape[0] - 1
    for v in range(n):
        out[v, col] = _INF
    done = np.zeros(n, np.bool_)
    cap = max(16, n)
    hk = np.empty(2 * cap)
    hs = np.empty(cap, np.int32)
    out[src, col] = 0.0
    _heap_push(hk, hs, 0, 0.0, 0.0, src)
    hn = 1
    while hn > 0:
        u = _heap_pop(hk, hs, hn)
        hn -= 1
        if done[u]:
            continue
        done[u] = True
        du = out[u, col]
        while hn + indptr[u + 1] - indptr[u] > cap:
            hk, hs, cap = _heap_grow(hk, hs, hn)
        for e in range(indptr[u], indptr[u + 1]):
            v = indices[e]
            nd = du + weights[e]
            if not done[v] and nd < out[v, col]:
                out[v, col] = nd
                _heap_push(hk, hs, hn, nd, nd, v)
                hn += 1


@njit(cache=True, nogil=True)
def _largest_component_node(indptr, indices):
    """A node of the graph's largest connected component."""
    n = indptr.shape[0] - 1
    label = np.full(n, -1, np.int64)
    stack = np.empty(n, np.int64)
    best = 0
    best_size = 0
    for root in range(n):
        if label[root] >= 0:
            continue
        label[root] = root
        stack[0] = root
        top = 1
        size = 0
        while top:
            top -= 1
            u = stack[top]
            size += 1
            for e in range(indptr[u], indptr[u + 1]):
                v = indices[e]
                if label[v] < 0:
                    label[v] = root
                    stack[top] = v
                    top += 1
        if size > best_size:
            best, best_size = root, size
    return best


@njit(cache=True, nogil=True)
def landmarks(indptr, indices, weights, k):
    """Graph distances (n, k) from ``k`` landmarks, for the ALT heuristic of :func:`graph_query`
    (Goldberg and Harrelson 2005): by the triangle inequality ``d(l, t) - d(l, v) <= d(v, t)``.

    Landmarks are picked farthest first in the graph's largest component (each the node
    farthest from those picked), starting from the node farthest from one of its nodes:
    landmarks on the rim of the map bound the detours that the straight-line distance does not
    see. Smaller components (courtyards, enclosed rooms) get none: their nodes are at infinite
    distance, which the heuristic reads as "no bound" or "not connected" (see :func:`_h`).
    """
    n = indptr.shape[0] - 1
    out = np.empty((n, k))
    if n == 0 or k == 0:
        return out
    probe = np.empty((n, 1))
    src = _largest_component_node(indptr, indices)
    _dijkstra(indptr, indices, weights, src, probe, 0)
    for v in range(n):
        if probe[v, 0] < _INF and probe[v, 0] > probe[src, 0]:
            src = v
    near = np.full(n, _INF)  # distance to the nearest landmark picked so far
    for c in range(k):
        _dijkstra(indptr, indices, weights, src, out, c)
        best = -1.0
        for v in range(n):
            near[v] = min(near[v], out[v, c])
            if near[v] < _INF and near[v] > best:
                best = near[v]
                src = v
    return out


@njit(cache=True, nogil=True, inline="always")
def _h(lm, dlt, cells, v, tx, ty):
    """Admissible, consistent estimate of the distance from corner cell ``v`` to the goal: the
    straight line, or the landmark bound ``d(l, t) - d(l, v)`` when larger.

    ``dlt[l]`` is the landmark's distance to the goal through the goal's links: exact for
    swept links, a lower bound for lazy ones (every taut corner cell, untested); either bounds
    from below. Only this side holds: the links can join parts of the graph that its own edges
    do not, so ``d(l, v)`` may exceed ``d(l, t) + d(t, v)``. A landmark that ``v`` cannot
    reach gives no bound; one with no goal link in its component (``dlt = inf``) proves that
    ``v``, which reaches it, cannot reach the goal.
    """
    h = norm(float(tx - cells[v, 0]), float(ty - cells[v, 1]))
    for c in range(dlt.shape[0]):
        d = lm[v, c]
        if d < _INF and dlt[c] - d > h:
            h = dlt[c] - d
    return h


@njit(cache=True, nogil=True, inline="always")
def _free(blocked, ax, ay, bx, by):
    return segment_free_kernel(blocked, float(ax), float(ay), float(bx), float(by))


@njit(cache=True, nogil=True)
def _trace(par, xs, ys, last):
    """The ``(k, 2)`` path of node coordinates from the root to ``last`` along ``par`` links."""
    k = 0
    v = last
    while v != -1:
        k += 1
        v = par[v]
    out = np.empty((k, 2), np.int64)
    v = last
    for i in range(k - 1, -1, -1):
        out[i, 0] = xs[v]
        out[i, 1] = ys[v]
        v = par[v]
    return out


@njit(cache=True, nogil=True)
def _grow_entries(cap, ne, hn, e_node, e_par, e_lazy, e_g, hk, hs):
    """The heap entries and the heap, copied into arrays of capacity ``cap``."""
    a = np.empty(cap, np.int64)
    b = np.empty(cap, np.int64)
    c = np.empty(cap, np.bool_)
    d = np.empty(cap)
    k2 = np.empty(2 * cap)
    s2 = np.empty(cap, np.int64)
    a[:ne], b[:ne], c[:ne], d[:ne] = e_node[:ne], e_par[:ne], e_lazy[:ne], e_g[:ne]
    k2[: 2 * hn], s2[:hn] = hk[: 2 * hn], hs[:hn]
    return a, b, c, d, k2, s2


def new_workspace(n, k):
    """Scratch arrays for :func:`graph_query` on a graph of ``n`` corner cells and ``k``
    landmarks, reused from query to query (stamps tell this query's entries from older ones, so
    nothing of size ``n`` is cleared per query): stamp, distance, parent, goal-link stamp, link
    buffer, query count, heuristic stamp, heuristic, the landmarks' distances to the goal."""
    return (
        np.zeros(n + 2, np.int64),
        np.empty(n + 2),
        np.empty(n + 2, np.int64),
        np.zeros(n, np.int64),
        np.empty(n, np.int64),
        np.zeros(1, np.int64),
        np.zeros(n, np.int64),
        np.empty(n),
        np.empty(k),
    )


@njit(cache=True, nogil=True)
def links(blocked, cells, mask, ids, px, py, swept, buf, box):
    """Corner cells a path may leave ``(px, py)`` for (or arrive from) along a taut direction,
    inside the cells ``box = (x0, y0, x1, y1)`` (inclusive, see :func:`_box`).

    With ``swept`` these are exactly the corner cells in free sight within the box (an exact
    visibility sweep over the id map ``ids``, so the links need no test); otherwise every taut
    corner cell in the box, to be tested lazily. Writes the ids to ``buf`` (n,) and returns
    their count.
    """
    n = cells.shape[0]
    x0, y0, x1, y1 = box
    if swept:
        # cells outside the box count as blocked: a view, so the sweep's bounds do the clipping
        c = sweep(blocked[y0 : y1 + 1, x0 : x1 + 1], ids[y0 : y1 + 1, x0 : x1 + 1], px - x0, py - y0, ALL, buf)
    else:
        c = 0
        for v in range(n):
            if x0 <= cells[v, 0] <= x1 and y0 <= cells[v, 1] <= y1:
                buf[c] = v
                c += 1
    m = 0
    for q in range(c):
        v = buf[q]
        if _taut(mask[v], px - cells[v, 0], py - cells[v, 1]):
            buf[m] = v
            m += 1
    return m


@njit(cache=True, nogil=True, inline="always")
def _box(shape, sx, sy, tx, ty, bound):
    """The cells ``(x0, y0, x1, y1)`` (inclusive, on the map) of the bounding box of the ellipse
    ``|p s| + |p t| < bound``, grown by one cell: a segment between two points of the ellipse
    touches only cells whose centres lie within sqrt(2) / 2 of it. The whole map when
    ``bound`` is infinite."""
    h, w = shape
    if bound == _INF:
        return 0, 0, w - 1, h - 1
    cx = 0.5 * (sx + tx)
    cy = 0.5 * (sy + ty)
    a = 0.5 * bound
    c = 0.5 * norm(float(tx - sx), float(ty - sy))
    b2 = max(a * a - c * c, 0.0)
    ux = (tx - sx) / (2 * c) if c > 0 else 1.0
    uy = (ty - sy) / (2 * c) if c > 0 else 0.0
    # half extents of a rotated ellipse with semi-axes a (along u) and b
    ex = np.sqrt(a * a * ux * ux + b2 * uy * uy) + 1.0
    ey = np.sqrt(a * a * uy * uy + b2 * ux * ux) + 1.0
    return (
        max(0, int(np.floor(cx - ex))),
        max(0, int(np.floor(cy - ey))),
        min(w - 1, int(np.ceil(cx + ex))),
        min(h - 1, int(np.ceil(cy + ey))),
    )


@njit(cache=True, nogil=True)
def graph_query(blocked, cells, mask, indptr, indices, weights, ids, lm, swept, ws, sx, sy, tx, ty, bound):
    """A* over the corner graph plus start and goal, with the larger of the straight-line and
    the landmark (ALT) bound as its heuristic (:func:`_h`; ``lm`` from :func:`landmarks`):
    both consistent, so is their maximum, and the answer is the graph's shortest path either way.

    Start and goal join the corner cells of :func:`links`. Unswept links are not tested up
    front: a heap entry carries its parent, and a link's segment is tested when its entry is
    popped (lazy edges), so only the few links that could be on the shortest path are tested.
    Swept links are in sight already, so the best distance pushed to the goal bounds every
    later push. Only paths shorter than ``bound`` are sought (``inf``: any): the links come from
    the bounding box of the ellipse ``|p s| + |p t| < bound`` and no push reaches ``bound``, so
    the answer is the graph's shortest path if that is shorter, and none otherwise. ``ws`` is a
    :func:`new_workspace` of this graph. Returns the path (k, 2) int64 (empty if there is none),
    its length, the number of expanded nodes and their ids.
    """
    mark, dist, par, tmark, buf, qid, hmark, hval, dlt = ws
    n = cells.shape[0]
    s = n
    t = n + 1
    qid[0] += 1
    q = qid[0]
    opened = 2 * q  # mark[v] == opened: dist[v] is the best distance pushed this query
    shut = 2 * q + 1  # mark[v] == shut: v is expanded, dist[v] final
    lazy = not swept
    for c in range(dlt.shape[0]):
        dlt[c] = _INF
    box = _box(blocked.shape, sx, sy, tx, ty, bound)
    for i in range(links(blocked, cells, mask, ids, tx, ty, swept, buf, box)):
        v = buf[i]
        tmark[v] = q
        d = norm(float(tx - cells[v, 0]), float(ty - cells[v, 1]))
        for c in range(dlt.shape[0]):
            dlt[c] = min(dlt[c], lm[v, c] + d)
    cap = 1024
    e_node = np.empty(cap, np.int64)
    e_par = np.empty(cap, np.int64)
    e_lazy = np.empty(cap, np.bool_)
    e_g = np.empty(cap)
    hk = np.empty(2 * cap)
    hs = np.empty(cap, np.int64)
    hn = 0
    ne = 0
    expanded = 0
    done = np.empty(64, np.int64)
    ub = bound  # lazy goal pushes are unverified, so only swept ones lower it
    for i in range(links(blocked, cells, mask, ids, sx, sy, swept, buf, box)):
        v = buf[i]
        d = norm(float(cells[v, 0] - sx), float(cells[v, 1] - sy))
        hmark[v] = q
        hval[v] = _h(lm, dlt, cells, v, tx, ty)
        f = d + hval[v]
        if f >= ub:
            continue
        if ne == cap:
            cap *= 2
            e_node, e_par, e_lazy, e_g, hk, hs = _grow_entries(cap, ne, hn, e_node, e_par, e_lazy, e_g, hk, hs)
        e_node[ne], e_par[ne], e_lazy[ne], e_g[ne] = v, s, lazy, d
        _heap_push(hk, hs, hn, f, d, ne)
        hn += 1
        ne += 1
        if not lazy:
            mark[v] = opened
            dist[v] = d
    mark[s] = shut
    dist[s] = 0.0
    mark[t] = 0
    while hn > 0:
        e = _heap_pop(hk, hs, hn)
        hn -= 1
        v = e_node[e]
        if mark[v] == shut:
            continue
        u = e_par[e]
        if e_lazy[e]:
            ux = sx if u == s else cells[u, 0]
            uy = sy if u == s else cells[u, 1]
            vx = tx if v == t else cells[v, 0]
            vy = ty if v == t else cells[v, 1]
            if not _free(blocked, ux, uy, vx, vy):
                continue
        mark[v] = shut
        dist[v] = e_g[e]
        par[v] = u
        if v == t:
            break
        if expanded == done.shape[0]:
            d2 = np.empty(2 * expanded, np.int64)
            d2[:expanded] = done
            done = d2
        done[expanded] = v
        expanded += 1
        gv = dist[v]
        if ne + (indptr[v + 1] - indptr[v]) + 1 > cap:
            while ne + (indptr[v + 1] - indptr[v]) + 1 > cap:
                cap *= 2
            e_node, e_par, e_lazy, e_g, hk, hs = _grow_entries(cap, ne, hn, e_node, e_par, e_lazy, e_g, hk, hs)
        if tmark[v] == q:
            nd = gv + norm(float(tx - cells[v, 0]), float(ty - cells[v, 1]))
            if nd < ub:
                if not lazy:
                    ub = nd
                e_node[ne], e_par[ne], e_lazy[ne], e_g[ne] = t, v, lazy, nd
                _heap_push(hk, hs, hn, nd, nd, ne)
                hn += 1
                ne += 1
        for k in range(indptr[v], indptr[v + 1]):
            r = indices[k]
            mr = mark[r]
            if mr == shut:
                continue
            nd = gv + weights[k]
            if mr != opened or nd < dist[r]:
                if hmark[r] != q:
                    hmark[r] = q
                    hval[r] = _h(lm, dlt, cells, r, tx, ty)
                f = nd + hval[r]
                if f >= ub:
                    continue
                mark[r] = opened
                dist[r] = nd
                e_node[ne], e_par[ne], e_lazy[ne], e_g[ne] = r, v, False, nd
                _heap_push(hk, hs, hn, f, nd, ne)
                hn += 1
                ne += 1
    if mark[t] != shut:
        return np.zeros((0, 2), np.int64), _INF, expanded, done[:expanded]
    k = 1
    v = t
    while v != s:
        k += 1
        v = par[v]
    out = np.empty((k, 2), np.int64)
    v = t
    for i in range(k - 1, -1, -1):
        out[i, 0] = sx if v == s else (tx if v == t else cells[v, 0])
        out[i, 1] = sy if v == s else (ty if v == t else cells[v, 1])
        v = par[v]
    return out, dist[t], expanded, done[:expanded]


@njit(cache=True, nogil=True)
def mark_cells(explored, cells, ids):
    """Set ``explored[y, x]`` for the cells ``cells[ids]`` (numpy's fancy indexing cost 14 us a
    query for this)."""
    for i in ids:
        explored[cells[i, 1], cells[i, 0]] = True


@njit(cache=True, nogil=True, inline="always")
def _row_span(ax, ay, cx, cy, bound, y, w):
    """Columns ``[xa, xb]`` of row ``y`` inside the ellipse ``|p a| + |p c| < bound``
    (``xa > xb`` when the row misses it), clipped to ``[0, w - 1]``."""
    fx = 0.5 * (cx - ax)
    fy = 0.5 * (cy - ay)
    f2 = fx * fx + fy * fy
    A = 0.5 * bound
    A2 = A * A
    B2 = A2 - f2
    if B2 <= 0.0:
        return 0, -1
    f = np.sqrt(f2)
    if f > 0:
        e1x = fx / f
        e1y = fy / f
    else:
        e1x = 1.0
        e1y = 0.0
    # (s1 / A)^2 + (s2 / B)^2 <= 1 with s1 = q . e1, s2 = q . e2, e2 = (-e1y, e1x), q = p - m
    alpha = e1x * e1x / A2 + e1y * e1y / B2
    uy = y - 0.5 * (ay + cy)
    beta = 2.0 * uy * e1x * e1y * (1.0 / A2 - 1.0 / B2)
    gamma = uy * uy * (e1y * e1y / A2 + e1x * e1x / B2) - 1.0
    disc = beta * beta - 4.0 * alpha * gamma
    if disc < 0.0:
        return 0, -1
    r = np.sqrt(disc)
    mx = 0.5 * (ax + cx)
    # one cell of slack on each side: the exact test below decides, the span only bounds the scan
    xa = max(0, int(np.floor(mx + (-beta - r) / (2.0 * alpha))))
    xb = min(w - 1, int(np.ceil(mx + (-beta + r) / (2.0 * alpha))))
    return xa, xb


#: at most this many candidates are ordered by insertion sort; more by np.argsort
_SMALL_SORT = 32


@njit(cache=True, nogil=True, inline="always")
def _sort_small(keys, n, order):
    """``order[:n]`` = the indices of ``keys[:n]`` by increasing key (insertion sort, stable): the
    refinement sorts a few candidates per ellipse and the repair per node, and ``np.argsort``
    allocated an array each time (the repair took 1.45-1.7x as long on the graph paths of four
    Moving AI maps, the same lengths)."""
    for i in range(n):
        key = keys[i]
        j = i
        while j > 0 and keys[order[j - 1]] > key:
            order[j] = order[j - 1]
            j -= 1
        order[j] = i


@njit(cache=True, nogil=True)
def _best_via(
    blocked, ax, ay, cx, cy, bound, thin, wx0, wy0, wx1, wy1, max_tests, max_cands, cand_d, cand_x, cand_y, small
):
    """The free cell ``v`` minimising ``|av| + |vc|`` below ``bound`` with both segments free.

    The cells with ``|av| + |vc| < bound`` fill an ellipse with foci ``a`` and ``c``; it is
    scanned row by row (an interval per row), the candidates sorted by length and tested in that
    order, so the first free one is the best. At most ``max_tests`` segment pairs are tested,
    among at most ``max_cands`` candidates (the buffers ``cand_*`` grow up to that; ``small``
    holds the order of a few).
    A thin ellipse (semi-minor axis <= ``thin``: a grazing bend, whose best cell may lie far
    from any obstacle) is scanned whole; a fat one only inside the window ``[wx0, wx1] x
    [wy0, wy1]`` (a bend around an obstacle improves near the obstacle).
    Returns ``(x, y, length)``, or ``(-1, -1, inf)`` when no cell does better than ``bound``,
    and the buffers.
    """
    h, w = blocked.shape
    f = 0.5 * norm(float(cx - ax), float(cy - ay))
    A = 0.5 * bound
    if f + 1e-12 >= A:
        return -1, -1, _INF, cand_d, cand_x, cand_y
    my = 0.5 * (ay + cy)
    y0 = max(0, int(np.ceil(my - A)))
    y1 = min(h - 1, int(np.floor(my + A)))
    lx = 0
    hx = w - 1
    if np.sqrt(A * A - f * f) > thin:
        y0 = max(y0, wy0)
        y1 = min(y1, wy1)
        lx = max(0, wx0)
        hx = min(w - 1, wx1)
    n = 0
    for y in range(y0, y1 + 1):
        xa, xb = _row_span(ax, ay, cx, cy, bound, y, w)
        xa = max(xa, lx)
        xb = min(xb, hx)
        for x in range(xa, xb + 1):
            if blocked[y, x] or (x == ax and y == ay) or (x == cx and y == cy):
                continue
            d = norm(float(x - ax), float(y - ay)) + norm(float(cx - x), float(cy - y))
            if d < bound - 1e-12:
                if n == cand_d.shape[0]:
                    if n >= max_cands:
                        break
                    cap = min(max_cands, 2 * n)
                    d2, x2, y2 = np.empty(cap), np.empty(cap, np.int64), np.empty(cap, np.int64)
                    d2[:n], x2[:n], y2[:n] = cand_d, cand_x, cand_y
                    cand_d, cand_x, cand_y = d2, x2, y2
                cand_d[n] = d
                cand_x[n] = x
                cand_y[n] = y
                n += 1
    if n <= small.shape[0]:
        _sort_small(cand_d, n, small)
        order = small[:n]
    else:
        order = np.argsort(cand_d[:n])
    for k in order[:max_tests]:
        x = cand_x[k]
        y = cand_y[k]
        if _free(blocked, ax, ay, x, y) and _free(blocked, x, y, cx, cy):
            return x, y, cand_d[k], cand_d, cand_x, cand_y
    return -1, -1, _INF, cand_d, cand_x, cand_y


@njit(cache=True, nogil=True)
def _length(path):
    L = 0.0
    for i in range(path.shape[0] - 1):
        L += norm(float(path[i + 1, 0] - path[i, 0]), float(path[i + 1, 1] - path[i, 1]))
    return L


@njit(cache=True, nogil=True)
def refine(blocked, path, max_rounds, thin, radius, max_tests, max_cands):
    """Shorten a free lattice path locally until no move helps (or ``max_rounds``).

    Moves: string pulling; moving one vertex to the best cell of its ellipse; merging two
    consecutive vertices into one. Every move keeps every segment free and strictly shortens
    the path, so the result is never longer than the input. Returns the path and whether it
    settled (a last round found no move), so that another call would return it unchanged.
    """
    # small buffers that grow on demand: a full-size allocation per call cost more than the
    # moves themselves on short paths (15 us for three points)
    cap = min(max_cands, 1024)
    cand_d = np.empty(cap)
    cand_x = np.empty(cap, np.int64)
    cand_y = np.empty(cap, np.int64)
    small = np.empty(_SMALL_SORT, np.int64)
    p = pull_taut(blocked, path)
    for _ in range(max_rounds):
        improved = False
        # merge two consecutive vertices into one
        i = 1
        while i + 1 < p.shape[0] - 1:
            a = i - 1
            c = i + 2
            cur = (
                norm(float(p[i, 0] - p[a, 0]), float(p[i, 1] - p[a, 1]))
                + norm(float(p[i + 1, 0] - p[i, 0]), float(p[i + 1, 1] - p[i, 1]))
                + norm(float(p[c, 0] - p[i + 1, 0]), float(p[c, 1] - p[i + 1, 1]))
            )
            if max(abs(p[i + 1, 0] - p[i, 0]), abs(p[i + 1, 1] - p[i, 1])) > 2 * radius:
                # far apart: only a thin (grazing) ellipse is worth scanning, no window
                wx0 = wx1 = wy0 = wy1 = -10
            else:
                wx0 = min(p[i, 0], p[i + 1, 0]) - radius
                wy0 = min(p[i, 1], p[i + 1, 1]) - radius
                wx1 = max(p[i, 0], p[i + 1, 0]) + radius
                wy1 = max(p[i, 1], p[i + 1, 1]) + radius
            x, y, d, cand_d, cand_x, cand_y = _best_via(
                blocked, p[a, 0], p[a, 1], p[c, 0], p[c, 1], cur, thin, wx0, wy0, wx1, wy1,
                max_tests, max_cands, cand_d, cand_x, cand_y, small,
            )  # fmt: skip
            if x >= 0:
                q = np.empty((p.shape[0] - 1, 2), np.int64)
                q[:i] = p[:i]
                q[i, 0] = x
                q[i, 1] = y
                q[i + 1 :] = p[i + 2 :]
                p = q
                improved = True
            else:
                i += 1
        # move one vertex
        for i in range(1, p.shape[0] - 1):
            a = i - 1
            c = i + 1
            cur = norm(float(p[i, 0] - p[a, 0]), float(p[i, 1] - p[a, 1])) + norm(
                float(p[c, 0] - p[i, 0]), float(p[c, 1] - p[i, 1])
            )
            x, y, d, cand_d, cand_x, cand_y = _best_via(
                blocked, p[a, 0], p[a, 1], p[c, 0], p[c, 1], cur, thin,
                p[i, 0] - radius, p[i, 1] - radius, p[i, 0] + radius, p[i, 1] + radius,
                max_tests, max_cands, cand_d, cand_x, cand_y, small,
            )  # fmt: skip
            if x >= 0:
                p[i, 0] = x
                p[i, 1] = y
                improved = True
        q = pull_taut(blocked, p)
        if q.shape[0] < p.shape[0]:
            improved = True
        p = q
        if not improved:
            return p, True
    return p, False


@njit(cache=True, nogil=True)
def refine_path(blocked, path, rounds, thin, window, max_tests, max_cands):
    """Local refinement: :func:`refine`'s moves, then the joint :func:`window_search` repair,
    while they shorten the path (at most ``rounds`` rounds; 0: the path as it is). Never longer
    than the input; every segment stays free."""
    if path.shape[0] <= 2 or rounds == 0:
        return path
    length = _length(path)
    for _ in range(rounds):
        path, settled = refine(blocked, path, rounds, thin, window, max_tests, max_cands)
        refined = _length(path)
        if window > 0 and path.shape[0] > 2:
            path, _ = window_search(blocked, path, window)
        new = _length(path)
        if new >= length - 1e-12:
            break
        if settled and new >= refined - 1e-12:
            break  # the repair kept refine's settled path: another round would return it as it is
        length = new
    return path


@njit(cache=True, nogil=True)
def window_search(blocked, path, radius):
    """Shortest path through the cells near the vertices of ``path``: a joint local repair.

    Layer ``i`` (1..m) holds the free cells within Chebyshev distance ``radius`` of the path's
    interior vertex ``i``; layer 0 is the start, layer m + 1 the goal. A node's predecessor is
    a node of the previous two layers (dynamic programming in layer order: candidates sorted by
    distance and their segments tested in that order, so the first free one is the best) or,
    after that, a node of its own layer (a small Dijkstra inside the window). The current path
    is one of the candidates, so the result is never longer; the repair moves several bends at
    once, splits a bend into two and merges two into one. Returns ``(path, tests)``.
    """
    m = path.shape[0] - 2
    h, w = blocked.shape
    side = 2 * radius + 1
    cap_nodes = 2 + m * side * side
    nx = np.empty(cap_nodes, np.int64)
    ny = np.empty(cap_nodes, np.int64)
    start_of = np.empty(m + 3, np.int64)  # first node of each layer
    nx[0] = path[0, 0]
    ny[0] = path[0, 1]
    start_of[0] = 0
    n = 1
    for i in range(1, m + 1):
        start_of[i] = n
        for y in range(path[i, 1] - radius, path[i, 1] + radius + 1):
            for x in range(path[i, 0] - radius, path[i, 0] + radius + 1):
                if 0 <= x < w and 0 <= y < h and not blocked[y, x]:
                    nx[n] = x
                    ny[n] = y
                    n += 1
    start_of[m + 1] = n
    nx[n] = path[m + 1, 0]
    ny[n] = path[m + 1, 1]
    n += 1
    start_of[m + 2] = n
    g = np.full(n, _INF)
    par = np.full(n, -1, np.int64)
    g[0] = 0.0
    cd = np.empty(2 * side * side + 2)
    cu = np.empty(2 * side * side + 2, np.int64)
    order = np.empty(2 * side * side + 2, np.int64)
    done = np.zeros(n, np.bool_)
    tests = 0
    for layer in range(1, m + 2):
        lo = start_of[max(0, layer - 2)]
        hi = start_of[layer]
        for v in range(start_of[layer], start_of[layer + 1]):
            k = 0
            for u in range(lo, hi):
                if g[u] < _INF:
                    cd[k] = g[u] + norm(float(nx[v] - nx[u]), float(ny[v] - ny[u]))
                    cu[k] = u
                    k += 1
            if k <= _SMALL_SORT:
                _sort_small(cd, k, order)
            else:  # a wide window (window_cells 3 or 4): insertion sort would be quadratic
                order[:k] = np.argsort(cd[:k])
            for j in range(k):
                u = cu[order[j]]
                q = order[j]
                tests += 1
                if _free(blocked, nx[u], ny[u], nx[v], ny[v]):
                    g[v] = cd[q]
                    par[v] = u
                    break
        # inside the layer: Dijkstra over its few cells (short segments, tested when they help)
        a = start_of[layer]
        b = start_of[layer + 1]
        for _ in range(b - a):
            best = _INF
            u = -1
            for v in range(a, b):
                if not done[v] and g[v] < best:
                    best = g[v]
                    u = v
            if u < 0:
                break
            done[u] = True
            for v in range(a, b):
                if done[v]:
                    continue
                nd = g[u] + norm(float(nx[v] - nx[u]), float(ny[v] - ny[u]))
                if nd < g[v] - 1e-12:
                    tests += 1
                    if _free(blocked, nx[u], ny[u], nx[v], ny[v]):
                        g[v] = nd
                        par[v] = u
    tnode = n - 1
    if g[tnode] >= _length(path) - 1e-9:
        return path.copy(), tests
    return _trace(par, nx, ny, tnode), tests
