"""The compiled search of :mod:`petropath.trajectory.hybrid`: Hybrid A* over ``(x, y, heading)``.

States are continuous poses; two states close each other when they round to the same cell and
the same heading bin (Dolgov et al., "Practical search techniques in path planning for
autonomous driving", 2008). Successors come from a table of motion primitives, forward and in
reverse, each a short curve that starts and ends straight (curvature 0), so that consecutive
primitives join with continuous curvature. A state is kept only if every sample of the
primitive that reached it is at least ``need`` cells from every blocked centre; the samples are
at most ``2 * margin`` apart along the curve and ``need`` already includes ``margin``, so the
whole curve keeps ``need - margin`` (distance to a point is 1-Lipschitz along a curve).

The goal is a point with a free heading, which a lattice of primitives does not hit: from each
state near the goal (and at the start, and every ``conn_every``-th elsewhere) it tries a *connector*, a
bend of any sweep ``psi`` (clothoid ramp, arc, ramp, like the primitives) followed by a straight
line that ends exactly at the goal, forward or in reverse.

Coordinates are cells ``(x, y)``, ``blocked[y, x]``, y down; headings in radians in that frame.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from petropath.search._common import now
from petropath.search._heap import heap_grow, heap_pop, heap_push

_GL_X, _GL_W = np.polynomial.legendre.leggauss(24)
#: sweeps scanned for a connector's root (each then bisected)
_SCAN = 48
#: the largest connector sweep, rad
_MAX_PSI = 0.9 * math.pi
_SQRT2 = math.sqrt(2.0)
#: a connector's straight line is walked only where the heuristic's distance from its start is
#: within this of the octile distance (cells)
_LOS_SLACK = 3.0


@njit(cache=True, nogil=True)
def clear_point(blocked, edt, x, y, need):
    """Whether ``(x, y)`` lies on the map and at least ``need`` cells from every blocked centre.

    ``edt[r, c]`` is the distance from cell centre ``(c, r)`` to the nearest blocked centre: the
    point's own distance is at least that minus how far it is from the centre, which settles
    most points; the rest are checked against every blocked centre within ``need``."""
    h, w = blocked.shape
    if x < 0.0 or y < 0.0 or x > w - 1 or y > h - 1:
        return False
    cx = int(x + 0.5)
    cy = int(y + 0.5)
    dx = x - cx
    dy = y - cy
    if edt[cy, cx] - math.sqrt(dx * dx + dy * dy) >= need:
        return True
    n2 = need * need
    for row in range(max(int(math.floor(y - need)), 0), min(int(math.ceil(y + need)), h - 1) + 1):
        for col in range(max(int(math.floor(x - need)), 0), min(int(math.ceil(x + need)), w - 1) + 1):
            if blocked[row, col] and (col - x) ** 2 + (row - y) ** 2 < n2:
                return False
    return True


@njit(cache=True, nogil=True)
def clear_slack(blocked, edt, x, y, need):
    """How far (cells) every point around ``(x, y)`` is known to keep ``need``: a number ``>= 0``
    when ``(x, y)`` itself keeps it (every point within that distance does too, and lies on the
    map), ``-1`` when it does not.

    The clearance is 1-Lipschitz, so with ``edt``'s bound ``c`` (see :func:`clear_point`) every
    point within ``c - need`` keeps ``need``; the map's edge bounds it as well. Where ``c`` falls
    short, the exact test decides (slack 0). Lets a walk along a curve skip the samples it
    proves clear (sphere tracing)."""
    h, w = blocked.shape
    if x < 0.0 or y < 0.0 or x > w - 1 or y > h - 1:
        return -1.0
    cx = int(x + 0.5)
    cy = int(y + 0.5)
    dx = x - cx
    dy = y - cy
    slack = min(edt[cy, cx] - math.sqrt(dx * dx + dy * dy) - need, x, y, w - 1 - x, h - 1 - y)
    if slack >= 0.0:
        return slack
    return 0.0 if clear_point(blocked, edt, x, y, need) else -1.0


@njit(cache=True, nogil=True)
def _fifo_grow(keys, cells, head, n):
    """Ring buffers (one per row) of twice the capacity holding the same ``n[q]`` entries from
    ``head[q]`` on, now from index 0: ``(keys, cells)``; ``head`` is reset to 0."""
    cap = keys.shape[1]
    k2 = np.empty((keys.shape[0], 2 * cap))
    c2 = np.empty((keys.shape[0], 2 * cap), np.int32)
    for q in range(keys.shape[0]):
        for i in range(n[q]):
            j = (head[q] + i) & (cap - 1)
            k2[q, i] = keys[q, j]
            c2[q, i] = cells[q, j]
        head[q] = 0
    return k2, c2


@njit(cache=True, nogil=True)
def distance_table(safe, gx, gy):
    """8-connected shortest distances (cells) to ``(gx, gy)`` over the cells where ``safe``
    (``inf`` elsewhere and where unreachable): the heuristic of the search.

    Dijkstra with one FIFO queue per step length instead of a heap: cells are settled in
    increasing distance, so the distances pushed with a step of 1 (or of sqrt 2) come in
    increasing order and each queue stays sorted; the smaller of the two heads is the next
    cell. Every operation is O(1) (the heap's are O(log n)): best of 40 calls on a 147k-cell
    plant map, 9.7-11.0 ms with the heap, 4.0-5.6 ms now."""
    h, w = safe.shape
    if not safe[gy, gx]:
        return np.full((h, w), np.inf)
    # a frame of unsafe cells round the map, so no neighbour needs a bounds check
    wp = w + 2
    ok = np.zeros((h + 2) * wp, np.bool_)
    for y in range(h):
        for x in range(w):
            ok[(y + 1) * wp + x + 1] = safe[y, x]
    flat = np.full((h + 2) * wp, np.inf)
    steps = (1.0, _SQRT2)
    offsets = np.array([[-wp, -1, 1, wp], [-wp - 1, -wp + 1, wp - 1, wp + 1]])
    cap = 1024
    keys = np.empty((2, cap))
    cells = np.empty((2, cap), np.int32)
    head = np.zeros(2, np.int64)
    n = np.zeros(2, np.int64)
    g = (gy + 1) * wp + gx + 1
    flat[g] = 0.0
    keys[0, 0], cells[0, 0], n[0] = 0.0, g, 1
    while n[0] > 0 or n[1] > 0:
        if max(n[0], n[1]) + 4 > cap:
            keys, cells = _fifo_grow(keys, cells, head, n)
            cap *= 2
        q = 0 if n[1] == 0 or (n[0] > 0 and keys[0, head[0]] <= keys[1, head[1]]) else 1
        d, v = keys[q, head[q]], cells[q, head[q]]
        head[q] = (head[q] + 1) & (cap - 1)
        n[q] -= 1
        if d > flat[v]:
            continue  # settled before by a shorter way
        for q in range(2):
            nd = d + steps[q]
            for i in range(4):
                u = v + offsets[q, i]
                if ok[u] and nd < flat[u]:
                    flat[u] = nd
                    j = (head[q] + n[q]) & (cap - 1)
                    keys[q, j], cells[q, j] = nd, u
                    n[q] += 1
    dist = np.empty((h, w))
    for y in range(h):
        for x in range(w):
            dist[y, x] = flat[(y + 1) * wp + x + 1]
    return dist


@njit(cache=True, nogil=True)
def _ramp_end(radius, ramp):
    """End of a ramp of length ``ramp`` from curvature 0 to ``1 / radius``, in its start's frame
    (heading +x, turning towards +y); :func:`petropath.trajectory.rounding._ramp_end`'s rule."""
    if ramp <= 0.0:
        return 0.0, 0.0
    c = ramp / (2.0 * radius)
    x = 0.0
    y = 0.0
    for q in range(_GL_X.shape[0]):
        t = 0.5 * (_GL_X[q] + 1.0)
        a = c * t * t
        x += _GL_W[q] * math.cos(a)
        y += _GL_W[q] * math.sin(a)
    return 0.5 * ramp * x, 0.5 * ramp * y


@njit(cache=True, nogil=True)
def bend_ramp(radius, ramp_full, psi):
    """The ramp length of a bend of sweep ``psi``: ``ramp_full``, but at most ``radius |psi|``
    (two ramps then take the whole turn). However short, it is kept: without it the yaw rate
    would jump by ``v / radius`` (a car with a yaw acceleration of 1000 rad/s^2 and a yaw rate
    of 0.003 rad/s had ramps under 1e-6 cells, dropped, and drove from its arcs onto lines
    with a step in the yaw rate)."""
    return min(ramp_full, radius * abs(psi))


@njit(cache=True, nogil=True)
def _bend_end_at(radius, ramp_full, rxf, ryf, psi):
    """:func:`bend_end`, given the end ``(rxf, ryf)`` of a full ramp (every bend of a sweep of
    at least ``ramp_full / radius`` has two)."""
    ramp = bend_ramp(radius, ramp_full, psi)
    if ramp == ramp_full:
        rx, ry = rxf, ryf
    else:
        rx, ry = _ramp_end(radius, ramp)
    s = 1.0 if psi >= 0.0 else -1.0
    th_e = s * ramp / (2.0 * radius)
    # the arc's centre is a radius to the inside of the entry ramp's end; the end of the arc lies
    # at the angle of that end from the centre plus the arc's sweep
    cx = rx - s * radius * math.sin(th_e)
    cy = s * ry + s * radius * math.cos(th_e)
    phi = th_e - s * 0.5 * math.pi + (psi - 2.0 * th_e)
    fx = cx + radius * math.cos(phi)
    fy = cy + radius * math.sin(phi)
    # the exit ramp, driven backwards from the end, is an entry ramp turning the other way
    qy = -s * ry
    c, sn = math.cos(psi), math.sin(psi)
    return fx + c * rx - sn * qy, fy + sn * rx + c * qy, ramp + radius * abs(psi)


@njit(cache=True, nogil=True)
def bend_end(radius, ramp_full, psi):
    """End ``(x, y)`` of a bend of signed sweep ``psi`` (ramp, arc of ``radius``, ramp) from the
    origin heading +x, and its length, cells."""
    rxf, ryf = _ramp_end(radius, ramp_full)
    return _bend_end_at(radius, ramp_full, rxf, ryf, psi)


@njit(cache=True, nogil=True, inline="always")
def _miss(bx, by, x, y, cphi, sphi, cpsi, spsi, gx, gy):
    """How the connector whose bend ends at ``(bx, by)`` (in the frame of the pose ``(x, y)``
    heading ``phi``) and turns by ``psi`` misses the goal: the cross product of the heading
    after the bend with the way to the goal (0: the straight line hits it), and their dot
    product (> 0: the goal lies ahead)."""
    ex = x + cphi * bx - sphi * by
    ey = y + sphi * bx + cphi * by
    hx = cphi * cpsi - sphi * spsi
    hy = sphi * cpsi + cphi * spsi
    dx, dy = gx - ex, gy - ey
    return hx * dy - hy * dx, hx * dx + hy * dy


@njit(cache=True, nogil=True)
def _bend_clear(blocked, edt, need, step, radius, ramp_full, x, y, phi, psi):
    """Whether the bend of sweep ``psi`` from pose ``(x, y, phi)`` keeps ``need`` at samples at
    most ``step`` apart (the heading integrated by the midpoint rule over each step)."""
    ramp = bend_ramp(radius, ramp_full, psi)
    k = (1.0 if psi >= 0.0 else -1.0) / radius
    arc = radius * abs(psi) - ramp
    total = ramp + arc + ramp
    n = max(1, int(math.ceil(total / step)))
    h = total / n
    px, py = x, y
    proven = 0.0  # arc length up to which every point is known to keep need
    for i in range(n):
        sm = (i + 0.5) * h
        if sm < ramp:
            hm = phi + 0.5 * k * sm * sm / ramp
        elif sm < ramp + arc:
            hm = phi + k * (0.5 * ramp + (sm - ramp))
        else:
            r = total - sm
            hm = phi + psi - 0.5 * k * r * r / ramp if ramp > 0.0 else phi + psi
        px += h * math.cos(hm)
        py += h * math.sin(hm)
        s_i = (i + 1) * h
        if s_i <= proven:  # within the last proven point's slack (arc length >= distance)
            continue
        slack = clear_slack(blocked, edt, px, py, need)
        if slack < 0.0:
            return False
        proven = s_i + slack
    return True


@njit(cache=True, nogil=True)
def _line_clear(blocked, edt, need, step, ax, ay, bx, by):
    """Whether the segment keeps ``need`` at samples at most ``step`` apart (both ends included)."""
    length = math.sqrt((bx - ax) ** 2 + (by - ay) ** 2)
    m = max(1, int(math.ceil(length / step)))
    h = length / m
    i = 0
    while i <= m:
        t = i / m
        slack = clear_slack(blocked, edt, ax + t * (bx - ax), ay + t * (by - ay), need)
        if slack < 0.0:
            return False
        # every sample within the slack keeps need too: jump past them (sphere tracing)
        i += 1 + (int(slack / h) if h > 0.0 else m)
    return True


@njit(cache=True, nogil=True)
def _connector_clear(blocked, edt, htab, need, step, radius, ramp_full, rxf, ryf, x, y, phi, psi, gx, gy):
    """Whether the connector (bend of sweep ``psi`` then the straight to the goal) keeps
    ``need`` at samples at most ``step`` apart; its length, cells.

    Before walking the straight line: where the heuristic's 8-connected distance from its start
    exceeds the octile distance by more than ``_LOS_SLACK`` cells, an obstacle lies between (a
    clear line's cells would be an 8-connected path about that long), and the line is not walked.
    """
    bx, by, blen = _bend_end_at(radius, ramp_full, rxf, ryf, psi)
    c, sn = math.cos(phi), math.sin(phi)
    ex = x + c * bx - sn * by
    ey = y + sn * bx + c * by
    h, w = htab.shape
    ix, iy = int(ex + 0.5), int(ey + 0.5)
    if 0 <= ix < w and 0 <= iy < h:
        dx, dy = abs(gx - ix), abs(gy - iy)
        if htab[iy, ix] > max(dx, dy) + (_SQRT2 - 1.0) * min(dx, dy) + _LOS_SLACK:
            return False, 0.0
    if not _bend_clear(blocked, edt, need, step, radius, ramp_full, x, y, phi, psi):
        return False, 0.0
    if not _line_clear(blocked, edt, need, step, ex, ey, gx, gy):
        return False, 0.0
    return True, blen + math.sqrt((gx - ex) ** 2 + (gy - ey) ** 2)


@njit(cache=True, nogil=True)
def bend_time(radius, ramp_full, psi, v_curve, yaw_half, res):
    """Seconds to drive the bend of sweep ``psi`` at the speed it allows: the arc's
    (``v_curve``, m/s) or, on a sharper ramp, ``sqrt(yaw_half ramp / k)`` (see
    :mod:`petropath.trajectory.timing`); the primitives' cost model."""
    ramp = bend_ramp(radius, ramp_full, psi)
    v = v_curve
    if ramp > 0.0:
        v = min(v, math.sqrt(yaw_half * ramp * radius * res * res))
    return (ramp + radius * abs(psi)) * res / v


@njit(cache=True, nogil=True)
def _wrap(a):
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True, nogil=True)
def _csc_miss(radius, ramp_full, rxf, ryf, ax, ay, pha, bx, by, phb, psi1):
    """The bend-line-bend from pose A to pose B with first sweep ``psi1``: ``(cross, dot, psi2,
    line start x, y, line end x, y)``; the straight hits the second bend's start when cross is
    0 and runs forwards when dot > 0."""
    psi2 = _wrap(phb - pha - psi1)
    e1x, e1y, _ = _bend_end_at(radius, ramp_full, rxf, ryf, psi1)
    c, s = math.cos(pha), math.sin(pha)
    ex = ax + c * e1x - s * e1y
    ey = ay + s * e1x + c * e1y
    h = pha + psi1
    ch, sh = math.cos(h), math.sin(h)
    e2x, e2y, _ = _bend_end_at(radius, ramp_full, rxf, ryf, psi2)
    sx = bx - (ch * e2x - sh * e2y)
    sy = by - (sh * e2x + ch * e2y)
    dx, dy = sx - ex, sy - ey
    return ch * dy - sh * dx, ch * dx + sh * dy, psi2, ex, ey, sx, sy


@njit(cache=True, nogil=True, inline="always")
def _csc_scan(radius, ramp_full, rxf, ryf, ax, ay, ca, sa, pha, bx, by, phb, psi1, e1x, e1y, c1, s1):
    """:func:`_csc_miss`'s ``(cross, dot, psi2)`` at a sweep of :func:`scan_table`, whose first
    bend's end ``(e1x, e1y)`` and cosine and sine are the table's, and with the cosine and sine of
    ``pha`` given: the scan's trigonometry is the second bend's only."""
    psi2 = _wrap(phb - pha - psi1)
    ex = ax + ca * e1x - sa * e1y
    ey = ay + sa * e1x + ca * e1y
    ch = ca * c1 - sa * s1  # cos and sin of pha + psi1
    sh = sa * c1 + ca * s1
    e2x, e2y, _ = _bend_end_at(radius, ramp_full, rxf, ryf, psi2)
    dx = bx - (ch * e2x - sh * e2y) - ex
    dy = by - (sh * e2x + ch * e2y) - ey
    return ch * dy - sh * dx, ch * dx + sh * dy, psi2


@njit(cache=True, nogil=True)
def _root(two_bends, radius, ramp_full, rxf, ryf, ax, ay, pha, bx, by, phb, a, b, fa, fb):
    """The sweep in ``[a, b]`` where the miss's cross product (``fa``, ``fb`` at the ends, of
    opposite signs) vanishes, by the Illinois method (regula falsi that halves a stale end): of
    the connector from pose A to the point B, or with ``two_bends`` of the bend-line-bend from
    pose A to pose B."""
    side = 0
    r = a
    cpha, spha = math.cos(pha), math.sin(pha)
    for _ in range(100):
        r = (a * fb - b * fa) / (fb - fa) if fb != fa else 0.5 * (a + b)
        if not (a <= r <= b):
            r = 0.5 * (a + b)
        if two_bends:
            fr = _csc_miss(radius, ramp_full, rxf, ryf, ax, ay, pha, bx, by, phb, r)[0]
        else:
            ex, ey, _len = _bend_end_at(radius, ramp_full, rxf, ryf, r)
            fr = _miss(ex, ey, ax, ay, cpha, spha, math.cos(r), math.sin(r), bx, by)[0]
        if abs(fr) <= 1e-12 or b - a <= 1e-15:
            break
        if (fr > 0.0) == (fb > 0.0):
            b, fb = r, fr
            if side == -1:
                fa *= 0.5
            side = -1
        else:
            a, fa = r, fr
            if side == 1:
                fb *= 0.5
            side = 1
    return r


@njit(cache=True, nogil=True)
def csc(blocked, edt, need, step, radius, ramp_full, rxf, ryf, table, ax, ay, pha, bx, by, phb, v_line, v_curve,
        yaw_half, res):  # fmt: skip
    """The quickest clear bend-line-bend from pose A to pose B (travel headings ``pha``,
    ``phb``): two bends of the primitives' shape and the straight between them, both sweeps
    within ``_MAX_PSI``. Returns ``(psi1, psi2, seconds)`` (``nan, nan, inf`` when none is
    clear); roots bracketed on :func:`scan_table`'s sweeps and closed by the Illinois method."""
    t_psi, t_bx, t_by, t_c, t_s = table
    best = (np.nan, np.nan, np.inf)
    ca, sa = math.cos(pha), math.sin(pha)
    pc, pd, p2 = _csc_scan(radius, ramp_full, rxf, ryf, ax, ay, ca, sa, pha, bx, by, phb, t_psi[0], t_bx[0], t_by[0],
                           t_c[0], t_s[0])  # fmt: skip
    for i in range(1, t_psi.shape[0]):
        c, d, q2 = _csc_scan(radius, ramp_full, rxf, ryf, ax, ay, ca, sa, pha, bx, by, phb, t_psi[i], t_bx[i], t_by[i],
                             t_c[i], t_s[i])  # fmt: skip
        valid = abs(p2) <= _MAX_PSI and abs(q2) <= _MAX_PSI and abs(_wrap(q2 - p2)) < 0.5 * math.pi
        if valid and (pc <= 0.0) != (c <= 0.0) and (pd > 0.0 or d > 0.0):
            r = _root(True, radius, ramp_full, rxf, ryf, ax, ay, pha, bx, by, phb, t_psi[i - 1], t_psi[i], pc, c)
            _fr, dr, r2, ex, ey, sx, sy = _csc_miss(radius, ramp_full, rxf, ryf, ax, ay, pha, bx, by, phb, r)
            if dr > 0.0 and abs(r2) <= _MAX_PSI:
                secs = (
                    bend_time(radius, ramp_full, r, v_curve, yaw_half, res)
                    + math.sqrt((sx - ex) ** 2 + (sy - ey) ** 2) * res / v_line
                    + bend_time(radius, ramp_full, r2, v_curve, yaw_half, res)
                )
                if (
                    secs < best[2]
                    and _bend_clear(blocked, edt, need, step, radius, ramp_full, ax, ay, pha, r)
                    and _line_clear(blocked, edt, need, step, ex, ey, sx, sy)
                    and _bend_clear(blocked, edt, need, step, radius, ramp_full, sx, sy, pha + r, r2)
                ):
                    best = (r, r2, secs)
        pc, pd, p2 = c, d, q2
    return best


@njit(cache=True, nogil=True)
def scan_table(radius, ramp_full):
    """The sweeps a connector scans and their bends' ends, cosines and sines (state-independent,
    so computed once per search): ``(psi, bx, by, cos psi, sin psi)``."""
    psi = np.empty(_SCAN + 1)
    bx = np.empty(_SCAN + 1)
    by = np.empty(_SCAN + 1)
    for i in range(_SCAN + 1):
        psi[i] = -_MAX_PSI + 2.0 * _MAX_PSI * i / _SCAN
        bx[i], by[i], _ = bend_end(radius, ramp_full, psi[i])
    return psi, bx, by, np.cos(psi), np.sin(psi)


@njit(cache=True, nogil=True)
def connector(blocked, edt, htab, need, step, radius, ramp_full, rxf, ryf, table, x, y, phi, gx, gy):
    """The shortest clear connector from pose ``(x, y, phi)`` (``phi`` the direction of
    travel) to the goal: ``(psi, length)``, or ``(nan, inf)`` when none is clear.

    The sweeps of :func:`scan_table` bracket the roots of the miss; each bracket where the goal
    lies ahead is closed by the Illinois method (regula falsi that halves a stale end)."""
    t_psi, t_bx, t_by, t_c, t_s = table
    cphi, sphi = math.cos(phi), math.sin(phi)
    best_psi = np.nan
    best_len = np.inf
    prev_c, prev_d = _miss(t_bx[0], t_by[0], x, y, cphi, sphi, t_c[0], t_s[0], gx, gy)
    for i in range(1, _SCAN + 1):
        c, d = _miss(t_bx[i], t_by[i], x, y, cphi, sphi, t_c[i], t_s[i], gx, gy)
        if (prev_c <= 0.0) != (c <= 0.0) and (prev_d > 0.0 or d > 0.0):
            root = _root(False, radius, ramp_full, rxf, ryf, x, y, phi, gx, gy, 0.0, t_psi[i - 1], t_psi[i], prev_c, c)
            bx, by, _len = _bend_end_at(radius, ramp_full, rxf, ryf, root)
            _fr, dr = _miss(bx, by, x, y, cphi, sphi, math.cos(root), math.sin(root), gx, gy)
            if dr > 0.0:
                ok, n_len = _connector_clear(
                    blocked, edt, htab, need, step, radius, ramp_full, rxf, ryf, x, y, phi, root, gx, gy
                )
                if ok and n_len < best_len:
                    best_psi, best_len = root, n_len
        prev_c, prev_d = c, d
    return best_psi, best_len


@njit(cache=True, nogil=True)
def hybrid_search(
    blocked, edt, htab, need, step, samples, n_samples, ends, costs, turns, nb, reverse_cost, cusp_s,
    s_per_cell, cell_s, radius, ramp_full, th0, free_start, sx, sy, gx, gy, conn_radius, conn_every, max_expansions,
    time_limit_s,
):  # fmt: skip
    """Hybrid A* from ``(sx, sy)`` to the goal point ``(gx, gy)`` (any heading there).

    Heading bin ``b`` is the heading ``th0 + b 2 pi / nb``; the start has heading ``th0`` (bin 0),
    or any bin when ``free_start``.

    Primitive ``m`` (of ``M``) driven with travel heading bin ``b`` visits the offsets
    ``samples[b, m, :n_samples[m]]`` and ends at ``ends[b, m]``, turning by ``turns[m]`` bins,
    at a cost of ``costs[0, m]`` seconds forwards, ``costs[1, m]`` backwards (times the
    preference ``reverse_cost``), plus ``cusp_s`` where
    the direction changes). ``htab`` is :func:`distance_table` of the goal; the heuristic is its
    value times ``s_per_cell``. A connector of ``L`` cells costs ``L cell_s[0]`` seconds
    forwards, ``L cell_s[1] reverse_cost`` backwards (plus ``cusp_s`` where it changes the
    direction); the quickest
    candidate found before the open states' ``f`` reaches its time is kept (with a weight above 1
    this stops early, so the route is not optimal).

    Returns ``(status, prims, dirs, first_bin, psi, direction, expanded)``: status 0 found, 1 no
    route, 2 expansion budget spent without a candidate, 3 ``time_limit_s`` (seconds, 0: none;
    checked every 256 expansions: an expansion's work grows with the turning radius) spent
    without one; the primitives and their directions (+1
    forward, -1 reverse) from the start, the start's heading bin, and the connector's sweep and
    direction.
    """
    h, w = blocked.shape
    n_prim = costs.shape[1]
    reach = 0.0  # the farthest any primitive's sample gets from its start, cells
    for b in range(samples.shape[0]):
        for m in range(n_prim):
            for i in range(n_samples[m]):
                reach = max(reach, math.sqrt(samples[b, m, i, 0] ** 2 + samples[b, m, i, 1] ** 2))
    dth = 2.0 * math.pi / nb
    half = nb // 2
    # the best node of each (cell, heading bin), in 32 x 32-cell tiles made when first reached: a
    # table for every state of the map was h w nb int32 (1.1 GB on a 4 M-cell map at 72 bins),
    # however little of it the search saw
    tw = (w + _TILE - 1) // _TILE
    tile_of = np.full(tw * ((h + _TILE - 1) // _TILE), -1, np.int32)
    tiles_cap = min(tile_of.shape[0], 64)
    pool = np.full(tiles_cap * _TILE * _TILE * nb, -1, np.int32)
    n_tiles = 0
    cap = 4096
    nx = np.empty(cap)
    ny = np.empty(cap)
    nbin = np.empty(cap, np.int32)
    ndir = np.empty(cap, np.int8)
    ng = np.empty(cap)
    npar = np.empty(cap, np.int32)
    nprim = np.empty(cap, np.int16)
    nclosed = np.zeros(cap, np.bool_)
    hcap = 4096
    hk = np.empty(2 * hcap)
    hs = np.empty(hcap, np.int32)
    hn = 0
    nn = 0
    icx, icy = int(sx), int(sy)
    h0 = htab[icy, icx] * s_per_cell
    empty = (np.zeros(0, np.int64), np.zeros(0, np.int64), -1, np.nan, 0, 0)
    rxf, ryf = _ramp_end(radius, ramp_full)
    table = scan_table(radius, ramp_full)
    if not np.isfinite(h0):
        return 1, empty[0], empty[1], -1, np.nan, 0, 0
    tile_of[(icy // _TILE) * tw + icx // _TILE] = 0
    n_tiles = 1
    for b in range(nb if free_start else 1):
        nx[nn], ny[nn], nbin[nn], ndir[nn], ng[nn], npar[nn], nprim[nn] = sx, sy, b, 0, 0.0, -1, -1
        pool[_state_slot(tile_of, tw, nb, icx, icy, b)] = nn
        heap_push(hk, hs, hn, h0, 0.0, nn)
        hn += 1
        nn += 1
    expanded = 0
    t0 = now() if time_limit_s > 0 else 0.0
    found = -1
    f_psi = np.nan
    f_dir = 0
    # a connector ends a candidate route; the search goes on until no open state can lead to a
    # quicker one (its f, a lower bound when the heuristic's weight is 1, reaches the candidate's time)
    f_total = np.inf
    while hn > 0:
        if hn + 2 * n_prim > hcap:
            hk, hs, hcap = heap_grow(hk, hs, hn)
        if n_tiles + 2 * n_prim > tiles_cap and tiles_cap < tile_of.shape[0]:  # at most a tile a successor
            tiles_cap = min(tile_of.shape[0], 2 * tiles_cap + 2 * n_prim)
            pool2 = np.full(tiles_cap * _TILE * _TILE * nb, -1, np.int32)
            pool2[: pool.shape[0]] = pool
            pool = pool2
        if nn + 2 * n_prim > cap:
            cap *= 2
            nx = _grow_f(nx, nn, cap)
            ny = _grow_f(ny, nn, cap)
            ng = _grow_f(ng, nn, cap)
            nbin = _grow_i32(nbin, nn, cap)
            npar = _grow_i32(npar, nn, cap)
            ndir2 = np.empty(cap, np.int8)
            ndir2[:nn] = ndir[:nn]
            ndir = ndir2
            nprim2 = np.empty(cap, np.int16)
            nprim2[:nn] = nprim[:nn]
            nprim = nprim2
            nc2 = np.zeros(cap, np.bool_)
            nc2[:nn] = nclosed[:nn]
            nclosed = nc2
        if hk[0] >= f_total:
            break
        u = heap_pop(hk, hs, hn)
        hn -= 1
        if nclosed[u]:
            continue
        nclosed[u] = True
        expanded += 1
        if expanded > max_expansions:
            if found >= 0:
                break
            return 2, empty[0], empty[1], -1, np.nan, 0, expanded
        if time_limit_s > 0 and (expanded & 255) == 0 and now() - t0 > time_limit_s:
            if found >= 0:
                break
            return 3, empty[0], empty[1], -1, np.nan, 0, expanded
        ux, uy, ub, ud, ug = nx[u], ny[u], nbin[u], ndir[u], ng[u]
        dgoal = math.sqrt((gx - ux) ** 2 + (gy - uy) ** 2)
        if dgoal <= conn_radius or expanded % conn_every == 0 or npar[u] < 0:
            for d in (1, -1):
                phi = th0 + (ub if d == 1 else ub + half) * dth
                psi, c_len = connector(
                    blocked, edt, htab, need, step, radius, ramp_full, rxf, ryf, table, ux, uy, phi, gx, gy
                )
                if c_len < np.inf:
                    line_s = cell_s[1] * reverse_cost if d == -1 else cell_s[0]
                    total = ug + c_len * line_s + (cusp_s if ud == -d else 0.0)
                    if total < f_total:
                        found, f_psi, f_dir, f_total = u, psi, d, total
        # every primitive stays within reach of its start: where the start's slack covers that,
        # no sample needs a test
        slack0 = clear_slack(blocked, edt, ux, uy, need)
        for d in (1, -1):
            tb = ub if d == 1 else (ub + half) % nb  # the bin of the direction of travel
            for m in range(n_prim):
                ok = True
                for i in range(0 if slack0 >= reach else n_samples[m]):
                    if not clear_point(blocked, edt, ux + samples[tb, m, i, 0], uy + samples[tb, m, i, 1], need):
                        ok = False
                        break
                if not ok:
                    continue
                x2 = ux + ends[tb, m, 0]
                y2 = uy + ends[tb, m, 1]
                b2 = (ub + turns[m]) % nb
                ix, iy = int(x2 + 0.5), int(y2 + 0.5)
                hv = htab[iy, ix] * s_per_cell
                if not np.isfinite(hv):
                    continue
                g2 = ug + (costs[1, m] * reverse_cost if d == -1 else costs[0, m]) + (cusp_s if ud == -d else 0.0)
                key = _state_slot(tile_of, tw, nb, ix, iy, b2)
                old = pool[key] if key >= 0 else -1
                if old >= 0 and (nclosed[old] or ng[old] <= g2):
                    continue
                nx[nn], ny[nn], nbin[nn], ndir[nn], ng[nn], npar[nn], nprim[nn] = x2, y2, b2, d, g2, u, m
                if key < 0:
                    tile_of[(iy // _TILE) * tw + ix // _TILE] = n_tiles
                    n_tiles += 1
                    key = _state_slot(tile_of, tw, nb, ix, iy, b2)
                pool[key] = nn
                heap_push(hk, hs, hn, g2 + hv, g2, nn)
                hn += 1
                nn += 1
    if found < 0:
        return 1, empty[0], empty[1], -1, np.nan, 0, expanded
    k = 0
    v = found
    while npar[v] >= 0:
        k += 1
        v = npar[v]
    prims = np.empty(k, np.int64)
    dirs = np.empty(k, np.int64)
    v = found
    for i in range(k - 1, -1, -1):
        prims[i] = nprim[v]
        dirs[i] = ndir[v]
        v = npar[v]
    return 0, prims, dirs, int(nbin[v]), f_psi, f_dir, expanded


#: side of the tiles of :func:`hybrid_search`'s state table, cells
_TILE = 32


@njit(cache=True, nogil=True, inline="always")
def _state_slot(tile_of, tw, nb, x, y, b):
    """Index in the tile pool of the state (cell (x, y), heading bin b), or -1 when its tile
    has not been made."""
    t = tile_of[(y // _TILE) * tw + x // _TILE]
    if t < 0:
        return -1
    return ((t * _TILE + y % _TILE) * _TILE + x % _TILE) * nb + b


@njit(cache=True, nogil=True)
def _grow_f(a, n, cap):
    b = np.empty(cap)
    b[:n] = a[:n]
    return b


@njit(cache=True, nogil=True)
def _grow_i32(a, n, cap):
    b = np.empty(cap, np.int32)
    b[:n] = a[:n]
    return b
