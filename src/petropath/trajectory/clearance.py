"""Exact distance from straight segments and circular arcs to the blocked cells of a map.

The convention is the package's (:meth:`petropath.GridMap.inflate`,
:meth:`petropath.local.clearance.ClearanceField.exact`): a blocked cell is its centre, so the clearance of
a curve is the smallest Euclidean distance from any point *of the curve* (not of sampled cells) to
a blocked cell's centre, and a robot disc of radius ``r`` following the curve never overlaps a
blocked centre when that distance is ``>= r``. Unlike the local planner, the map's edge is not an
obstacle here (global planners keep paths inside the map, and a rounded corner stays inside the
triangle of its corner, hence inside the map).

Coordinates are cell units ``(x, y)``, a cell's centre at integer coordinates; ``blocked`` is
``[row, col]``. Each kernel only looks at cells within ``reach`` cells of the curve and returns
``min(exact distance, reach)``, in cells; any ``reach`` (up to ``inf``) is safe: the cells looked
at are clipped to the map before they become indices.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["segment_clearance", "arc_clearance", "ramp_clearance", "points_clearance", "polyline_clearance"]

_GL4_X = np.polynomial.legendre.leggauss(4)[0]
_GL4_W = np.polynomial.legendre.leggauss(4)[1]


@njit(cache=True, nogil=True, inline="always")
def _point_segment(px, py, ax, ay, bx, by):
    dx, dy = bx - ax, by - ay
    L2 = dx * dx + dy * dy
    t = 0.0
    if L2 > 0.0:
        t = ((px - ax) * dx + (py - ay) * dy) / L2
        t = min(max(t, 0.0), 1.0)
    ex, ey = ax + t * dx - px, ay + t * dy - py
    return math.sqrt(ex * ex + ey * ey)


@njit(cache=True, nogil=True, inline="always")
def _index_range(lo, hi, n):
    """The indices ``0 .. n - 1`` within ``[lo, hi]`` as ``(first, last)`` (``first > last``: none).

    The bounds are clipped to the map while still floats: ``int(math.ceil(x + reach))`` of a
    reach above 2**63 cells overflowed to a negative index, the loop over cells was empty and a
    clearance of 1e20 m was reported for a path 1.3 m from an obstacle."""
    first = int(math.floor(min(max(lo, 0.0), float(n))))
    last = int(math.ceil(max(min(hi, n - 1.0), -1.0)))
    return first, last


@njit(cache=True, nogil=True)
def segment_clearance(blocked, ax, ay, bx, by, reach):
    """``min(distance, reach)`` from the segment ``a-b`` to the nearest blocked centre, cells.

    Column by column: a blocked centre within ``reach`` of the segment has a segment point within
    ``reach`` of it in x and in y, so only those rows of each column are visited.
    """
    h, w = blocked.shape
    best = reach
    x0, y0, x1, y1 = ax, ay, bx, by
    if x0 > x1:
        x0, y0, x1, y1 = x1, y1, x0, y0
    c_lo, c_hi = _index_range(x0 - reach, x1 + reach, w)
    for col in range(c_lo, c_hi + 1):
        xa = max(x0, col - reach)
        xb = min(x1, col + reach)
        if xa > xb:
            continue
        if x1 - x0 > 0.0:
            ya = y0 + (y1 - y0) * (xa - x0) / (x1 - x0)
            yb = y0 + (y1 - y0) * (xb - x0) / (x1 - x0)
        else:
            ya, yb = y0, y1
        if ya > yb:
            ya, yb = yb, ya
        r_lo, r_hi = _index_range(ya - reach, yb + reach, h)
        for row in range(r_lo, r_hi + 1):
            if blocked[row, col]:
                dist = _point_segment(float(col), float(row), ax, ay, bx, by)
                if dist < best:
                    best = dist
    return best


@njit(cache=True, nogil=True)
def arc_clearance(blocked, cx, cy, radius, phi0, sweep, reach):
    """``min(distance, reach)`` from an arc to the nearest blocked centre, cells.

    The arc is ``c + radius (cos phi, sin phi)`` for ``phi`` from ``phi0`` through ``phi0 + sweep``
    (``|sweep| < pi``). A point whose direction from the centre lies inside the swept angle is
    ``| |q - c| - radius |`` from the arc, any other point is nearest to one of the arc's ends.
    Only cells in the arc's bounding box grown by ``reach`` are visited.
    """
    h, w = blocked.shape
    ax, ay = cx + radius * math.cos(phi0), cy + radius * math.sin(phi0)
    bx, by = cx + radius * math.cos(phi0 + sweep), cy + radius * math.sin(phi0 + sweep)
    xmin, xmax = min(ax, bx), max(ax, bx)
    ymin, ymax = min(ay, by), max(ay, by)
    # the extreme points of the circle that lie on the arc widen the box
    for k in range(4):
        phi = k * 0.5 * math.pi
        u = ((phi - phi0) * (1.0 if sweep >= 0 else -1.0)) % (2.0 * math.pi)
        if u <= abs(sweep):
            px, py = cx + radius * math.cos(phi), cy + radius * math.sin(phi)
            xmin, xmax = min(xmin, px), max(xmax, px)
            ymin, ymax = min(ymin, py), max(ymax, py)
    best = reach
    sgn = 1.0 if sweep >= 0 else -1.0
    r_lo, r_hi = _index_range(ymin - reach, ymax + reach, h)
    c_lo, c_hi = _index_range(xmin - reach, xmax + reach, w)
    for row in range(r_lo, r_hi + 1):
        for col in range(c_lo, c_hi + 1):
            if not blocked[row, col]:
                continue
            qx, qy = col - cx, row - cy
            rq = math.sqrt(qx * qx + qy * qy)
            u = ((math.atan2(qy, qx) - phi0) * sgn) % (2.0 * math.pi)
            if u <= abs(sweep):
                dist = abs(rq - radius)
            else:
                da = math.sqrt((col - ax) ** 2 + (row - ay) ** 2)
                db = math.sqrt((col - bx) ** 2 + (row - by) ** 2)
                dist = min(da, db)
            if dist < best:
                best = dist
    return best


@njit(cache=True, nogil=True)
def points_clearance(blocked, pts, reach):
    """``min(distance, reach)`` from the points ``pts`` ``(K, 2)`` to the nearest blocked centre, cells.

    For a curve sampled at most ``delta`` apart along its length, the curve's clearance is at
    least this minus ``delta / 2`` (distance to a point is 1-Lipschitz along the curve).
    """
    h, w = blocked.shape
    best = reach
    for i in range(pts.shape[0]):
        px, py = pts[i, 0], pts[i, 1]
        r_lo, r_hi = _index_range(py - best, py + best, h)
        c_lo, c_hi = _index_range(px - best, px + best, w)
        for row in range(r_lo, r_hi + 1):
            for col in range(c_lo, c_hi + 1):
                if blocked[row, col]:
                    d = math.sqrt((col - px) ** 2 + (row - py) ** 2)
                    if d < best:
                        best = d
    return best


@njit(cache=True, nogil=True)
def ramp_clearance(blocked, x0, y0, heading0, k0, k1, length, step, reach):
    """A lower bound of ``min(distance, reach)`` from a clothoid ramp to the nearest blocked
    centre, cells: the ramp (heading ``heading0 + k0 s + (k1 - k0) s^2 / (2 L)``) is walked in
    ``n`` equal steps of at most ``step`` cells (4-point Gauss-Legendre per step), the distance
    taken at every step's end, and half a step subtracted (every point of the ramp is within half
    a step of one of them)."""
    n = max(1, int(math.ceil(length / step)))
    h = length / n
    half = 0.5 * h
    pts = np.empty((n + 1, 2))
    x, y = x0, y0
    pts[0, 0], pts[0, 1] = x, y
    dk = (k1 - k0) / length
    for i in range(n):
        s0 = i * h
        for q in range(4):
            t = s0 + half * (_GL4_X[q] + 1.0)
            th = heading0 + k0 * t + 0.5 * dk * t * t
            x += half * _GL4_W[q] * math.cos(th)
            y += half * _GL4_W[q] * math.sin(th)
        pts[i + 1, 0], pts[i + 1, 1] = x, y
    return points_clearance(blocked, pts, reach + half) - half


@njit(cache=True, nogil=True)
def _polyline_clearance(blocked, pts, reach):
    best = reach
    for i in range(pts.shape[0] - 1):
        d = segment_clearance(blocked, pts[i, 0], pts[i, 1], pts[i + 1, 0], pts[i + 1, 1], best)
        if d < best:
            best = d
    if pts.shape[0] == 1:
        best = segment_clearance(blocked, pts[0, 0], pts[0, 1], pts[0, 0], pts[0, 1], reach)
    return best


def polyline_clearance(blocked: np.ndarray, points: np.ndarray, reach: float) -> float:
    """``min(distance, reach)`` from a polyline ``(N, 2)`` (cells) to the nearest blocked centre, cells."""
    pts = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 2)
    if len(pts) == 0:
        return float(reach)
    return float(_polyline_clearance(np.asarray(blocked), pts, float(reach)))
