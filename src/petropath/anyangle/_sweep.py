"""Compiled exact visibility sweep: every cell centre in free sight of one cell centre.

"In free sight" is the closed-supercover rule of :func:`petropath.geometry.segment_free_kernel`:
the segment between the two centres touches only free cells, cells off the map counting as
blocked. The sweep is recursive shadowcasting done exactly. Around the source ``u`` the plane is
cut into eight octants; in each, with local coordinates ``(X, Y)``, ``0 <= Y <= X``, a column
``X`` is visited after the columns before it, keeping the set of slopes ``m = Y / X`` that no
blocked cell has cut yet.

A blocked cell ``(X, Y)`` (``X >= 1``) is a closed unit square; the segment from ``u`` to a
centre ``(X', Y')`` with ``X' > X`` touches it exactly when its slope lies in the closed
interval ``[min, max]`` of the slopes of the square's four corners (the segment spans the
square's columns whole). So a column only removes closed slope intervals from the free set, and
a centre in column ``X'`` is in sight exactly when its slope is still free, except on the exact
diagonal ``m = 1``, which also touches the cell ``(0, 1)`` beside ``u`` and the cell
``(X', X' - 1)`` beside the end, and, beyond them, the cells ``(X, X + 1)`` just across the
octant's edge. Slopes are compared as integer fractions, so corner touches are exact.

Each octant owns one of its two edges, so every cell is reported once. The work is the number
of cells the free slopes reach, not the map's size.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from petropath.geometry import norm

# octant transforms: (dx, dy) = (a X + b Y, c X + d Y); even octants own their m = 0 edge,
# odd octants their m = 1 edge, so the eight cover the plane once. Octants 0-3 cover the
# directions [0, 180) degrees: "forward" (dy > 0, or dy == 0 and dx > 0).
_OCT = np.array(
    [
        (1, 0, 0, 1),
        (0, 1, 1, 0),
        (0, -1, 1, 0),
        (-1, 0, 0, 1),
        (-1, 0, 0, -1),
        (0, -1, -1, 0),
        (0, 1, -1, 0),
        (1, 0, 0, -1),
    ],
    np.int64,
)
#: sweep every octant, or only the forward ones (directions [0, 180) degrees)
ALL = np.ones(8, np.int64)
FORWARD = np.array([1, 1, 1, 1, 0, 0, 0, 0], np.int64)


@njit(cache=True, nogil=True, inline="always")
def _blk(blocked, x, y):
    h, w = blocked.shape
    return x < 0 or y < 0 or x >= w or y >= h or blocked[y, x]


@njit(cache=True, nogil=True, inline="always")
def _out(blocked, x, y, ux, uy, fx, fy, fb):
    """Blocked, or (with a finite ``fb``) outside the region ``|p u| + |p f| < fb``."""
    if _blk(blocked, x, y):
        return True
    return fb < np.inf and norm(float(x - ux), float(y - uy)) + norm(float(x - fx), float(y - fy)) >= fb


@njit(cache=True, nogil=True, inline="always")
def _lt(an, ad, bn, bd):
    """a < b for fractions with positive denominators."""
    return an * bd < bn * ad


@njit(cache=True, nogil=True)
def _grow(a):
    b = np.empty((2 * a.shape[0], a.shape[1]), a.dtype)
    b[: a.shape[0]] = a
    return b


@njit(cache=True, nogil=True)
def _octant(blocked, ux, uy, a, b, c, d, odd, fx, fy, fb, ids, out, n_out, iv, jv):
    """Sweep one octant; append ``ids`` of the cells in sight (where ``ids >= 0``) to ``out``.

    ``iv`` and ``jv`` are scratch arrays (k, 6) of free slope intervals (numerator and
    denominator of the low end, its closed flag, the same for the high end), grown when needed
    and returned with the new count of ``out``.
    """
    h, w = blocked.shape
    count_only = out.shape[0] == 0
    k = 1
    iv[0, 0] = 0
    iv[0, 1] = 1
    iv[0, 2] = 1
    iv[0, 3] = 1
    iv[0, 4] = 1
    # the diagonal ray grazes the corner shared with the cell (0, 1)
    iv[0, 5] = 0 if _out(blocked, ux + b, uy + d, ux, uy, fx, fy, fb) else 1
    X = 0
    while k > 0:
        X += 1
        # the column lies wholly off the map: nothing further is in sight
        cx = ux + a * X
        cy = uy + c * X
        if (a != 0 and (cx < 0 or cx >= w)) or (c != 0 and (cy < 0 or cy >= h)):
            break
        nk = 0
        for i in range(k):
            ln, ld, lc, hn, hd, hc = iv[i, 0], iv[i, 1], iv[i, 2], iv[i, 3], iv[i, 4], iv[i, 5]
            # cells whose squares can meet the slopes [lo, hi] of this column
            y0 = max(0, (ln * (2 * X - 1) - ld) // (2 * ld))
            y1 = min(X + 1, -((-(hn * (2 * X + 1) + hd)) // (2 * hd)))
            cn, cd, cc = ln, ld, lc
            alive = True
            for Y in range(y0, y1 + 1):
                x = ux + a * X + b * Y
                y = uy + c * X + d * Y
                blk = _out(blocked, x, y, ux, uy, fx, fy, fb)
                if not blk and Y <= X and (Y != 0 or not odd) and (Y != X or odd) and ids[y, x] >= 0:
                    # the centre's slope Y / X against the interval (columns before this one)
                    above = _lt(ln, ld, Y, X) or (lc == 1 and ln * X == Y * ld)
                    below = _lt(Y, X, hn, hd) or (hc == 1 and hn * X == Y * hd)
                    if above and below and (Y != X or not _out(blocked, x - b, y - d, ux, uy, fx, fy, fb)):
                        if not count_only:
                            out[n_out] = ids[y, x]
                        n_out += 1
                if not blk or not alive:
                    continue
                # the closed slopes of the blocked square
                if Y == 0:
                    bn, bd = -1, 2 * X - 1
                else:
                    bn, bd = 2 * Y - 1, 2 * X + 1
                tn, td = 2 * Y + 1, 2 * X - 1
                if _lt(tn, td, cn, cd) or (cc == 0 and tn * cd == cn * td):
                    continue  # wholly below what is left of the interval
                if _lt(hn, hd, bn, bd) or (hc == 0 and hn * bd == bn * hd):
                    continue  # wholly above it
                if _lt(cn, cd, bn, bd):
                    if nk == jv.shape[0]:
                        jv = _grow(jv)
                    jv[nk, 0], jv[nk, 1], jv[nk, 2] = cn, cd, cc
                    jv[nk, 3], jv[nk, 4], jv[nk, 5] = bn, bd, 0
                    nk += 1
                cn, cd, cc = tn, td, 0
                if not _lt(cn, cd, hn, hd):
                    alive = False
            if alive:
                if nk == jv.shape[0]:
                    jv = _grow(jv)
                jv[nk, 0], jv[nk, 1], jv[nk, 2] = cn, cd, cc
                jv[nk, 3], jv[nk, 4], jv[nk, 5] = hn, hd, hc
                nk += 1
        iv, jv = jv, iv  # the next column's intervals; the old array becomes scratch
        if jv.shape[0] < iv.shape[0]:
            jv = np.empty_like(iv)
        k = nk
    return n_out, iv, jv


@njit(cache=True, nogil=True)
def _axis_ray(blocked, ux, uy, a, c, ids, out, n_out):
    """The cells in sight straight along the axis direction ``(a, c)``: the segment touches only
    the cells of its own row or column, so they are in sight up to the first blocked one."""
    x = ux + a
    y = uy + c
    while not _blk(blocked, x, y):
        v = ids[y, x]
        if v >= 0:
            if out.shape[0]:
                out[n_out] = v
            n_out += 1
        x += a
        y += c
    return n_out


@njit(cache=True, nogil=True)
def sweep(blocked, ids, ux, uy, octants, out):
    """Ids of every cell in free sight of ``(ux, uy)`` (itself excluded) within ``octants``.

    ``ids`` (h, w) int names the cells of interest (``-1``: not reported). ``octants`` (8,)
    int64 says per octant (table ``_OCT``) what to sweep: 0 nothing, 1 all of it, 2 (even
    octants only) just its axis edge. Octants 0-3 cover the directions ``[0, 180)`` degrees
    (``dy > 0``, or ``dy == 0`` and ``dx > 0``), so that sweeping those from every cell finds
    each pair once. ``out`` must hold every id that can be reported; an empty ``out`` only
    counts them. Returns how many were written (or counted).
    """
    return sweep_within(blocked, ids, ux, uy, octants, 0, 0, np.inf, out)


@njit(cache=True, nogil=True)
def sweep_within(blocked, ids, ux, uy, octants, fx, fy, bound, out):
    """:func:`sweep`, with every cell outside the ellipse ``|p u| + |p f| < bound`` treated as
    blocked, so the work stays inside it. Pass ``bound`` at least ``sqrt 2`` above the ellipse
    of interest: a segment between two points of a convex region touches only squares that
    meet it, whose centres lie within ``sqrt 2 / 2`` of it, so the cells in sight inside the
    smaller ellipse are exactly those of the unclipped sweep."""
    iv = np.empty((64, 6), np.int64)
    jv = np.empty((64, 6), np.int64)
    n_out = 0
    for o in range(8):
        a, b, c, d = _OCT[o, 0], _OCT[o, 1], _OCT[o, 2], _OCT[o, 3]
        if octants[o] == 1:
            n_out, iv, jv = _octant(blocked, ux, uy, a, b, c, d, o & 1, fx, fy, bound, ids, out, n_out, iv, jv)
        elif octants[o] == 2 and not o & 1:
            n_out = _axis_ray(blocked, ux, uy, a, c, ids, out, n_out)
    return n_out


@njit(cache=True, nogil=True)
def mean_sight(blocked, cells, samples):
    """Mean number of cells in forward sight of ``samples`` cells of ``cells`` (n, 2), evenly
    spread over the list: an estimate of what a sweep from each costs."""
    n = cells.shape[0]
    if n == 0:
        return 0.0
    m = min(n, samples)
    ones = np.zeros(blocked.shape, np.int8)
    empty = np.empty(0, np.int64)
    total = 0
    for i in range(m):
        j = (i * (n - 1)) // max(1, m - 1)
        total += sweep(blocked, ones, cells[j, 0], cells[j, 1], FORWARD, empty)
    return total / m
