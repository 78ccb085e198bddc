"""Compiled segment tests shared by every planner that draws lines.

The rule everywhere in petropath: a straight segment between two points is collision-free when
every cell whose *closed* square it touches is free (a supercover). A segment through a grid
vertex therefore needs all four cells around that vertex free, which is exactly the Moving AI
rule for diagonal moves (no corner cutting). Coordinates are in cells, ``(x, y)`` with a cell's
centre at integer coordinates, so cell ``(i, j)`` covers ``[i - 0.5, i + 0.5] x [j - 0.5, j + 0.5]``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["segment_is_free", "segment_cells", "path_is_free", "pull_taut"]

_EPS = 1e-9


@njit(cache=True, nogil=True, inline="always")
def norm(dx, dy):
    """``sqrt(dx^2 + dy^2)``: for cell offsets the sum is exact, so the root is correctly
    rounded, and it compiles to one instruction where numba's ``np.hypot`` calls libm (the
    any-angle kernels ran 5-7 % faster with it, measured side by side in one process)."""
    return np.sqrt(dx * dx + dy * dy)


@njit(cache=True, nogil=True, inline="always")
def _column_rows(x0, y0, x1, y1, col):
    """Closed row range ``(r0, r1)`` that the segment (x0 <= x1) touches inside column ``col``.

    With the axes swapped (``_column_rows(y0, x0, y1, x1, row)``, y0 <= y1) it is the closed
    column range inside row ``row``. The slope is one division per segment, not two per column;
    for cell-centre endpoints the rounding (a few ulps) is far below ``_EPS``, and a value that
    does not touch a half-integer misses it by at least ``1 / (2 |dx|)``, far above it."""
    xa = max(x0, col - 0.5)
    xb = min(x1, col + 0.5)
    dx = x1 - x0
    m = (y1 - y0) / dx if dx > 0.0 else 0.0
    if dx <= 0.0 or np.isinf(m):
        # no x extent, or so little that the slope overflows (dx = 2e-309: inf * 0 was NaN, and
        # the cells came out as garbage): the whole segment lies within the column
        ya, yb = y0, y1
    else:
        ya = y0 + m * (xa - x0)
        yb = y0 + m * (xb - x0)
    if ya > yb:
        ya, yb = yb, ya
    return int(np.ceil(ya - 0.5 - _EPS)), int(np.floor(yb + 0.5 + _EPS))


@njit(cache=True, nogil=True, inline="always")
def _columns(x0, x1):
    """The columns ``range(c0, c1)`` whose closed squares a segment from x0 to x1 (x0 <= x1) meets."""
    return int(np.ceil(x0 - 0.5 - _EPS)), int(np.floor(x1 + 0.5 + _EPS)) + 1


@njit(cache=True, nogil=True)
def _walk_segment(x0, y0, x1, y1, out):
    """Record the supercover of a segment column by column: up to K ``(x, y)`` cells into
    ``out`` (K, 2); returns how many there were + 1."""
    if x0 > x1:
        x0, y0, x1, y1 = x1, y1, x0, y0
    n = 0
    c0, c1 = _columns(x0, x1)
    for col in range(c0, c1):
        r0, r1 = _column_rows(x0, y0, x1, y1, col)
        for row in range(r0, r1 + 1):
            if n < out.shape[0]:
                out[n, 0] = col
                out[n, 1] = row
            n += 1
    return n + 1


@njit(cache=True, nogil=True)
def segment_free_kernel(blocked, x0, y0, x1, y1):
    """Compiled: True if the segment touches only free cells (for use inside other kernels).

    Off-map cells count as blocked. It tests the supercover :func:`_walk_segment` records, but
    along the segment's shorter axis: a shallow segment row by row, each row's cells one
    contiguous run of memory, a steep one column by column (the same cells; 20-50 % faster than
    column by column always, on random segments of the Moving AI maps), and it stops at the
    first blocked cell and records nothing (an unused output buffer, even an empty one, cost an
    allocation per test: 20-25 % of a short test's time)."""
    if abs(x1 - x0) > abs(y1 - y0):  # shallow: row by row
        if y0 > y1:
            x0, y0, x1, y1 = x1, y1, x0, y0
        return _lines_free(blocked, y0, x0, y1, x1, True)
    if x0 > x1:
        x0, y0, x1, y1 = x1, y1, x0, y0
    return _lines_free(blocked, x0, y0, x1, y1, False)


@njit(cache=True, nogil=True, inline="always")
def _lines_free(blocked, a0, b0, a1, b1, rows):
    """:func:`segment_free_kernel` line by line along axis ``a`` (a0 <= a1): rows when ``rows``
    (a = y, b = x), else columns (a = x, b = y)."""
    h, w = blocked.shape
    n_a, n_b = (h, w) if rows else (w, h)
    l0, l1 = _columns(a0, a1)
    if l0 < 0 or l1 > n_a:
        return False
    for line in range(l0, l1):
        k0, k1 = _column_rows(a0, b0, a1, b1, line)
        if k0 < 0 or k1 >= n_b:
            return False
        for k in range(k0, k1 + 1):
            if blocked[line, k] if rows else blocked[k, line]:
                return False
    return True


@njit(cache=True, nogil=True, inline="always")
def beside_end_blocked(blocked, tx, ty, ox, oy):
    """A cheap early rejection: True when a cell beside the end ``t`` that every segment from
    ``o`` to ``t`` touches is blocked (the neighbour along the dominant axis, or all three towards
    ``o`` on an exact diagonal), so the segment is not free. False says nothing."""
    dx = ox - tx
    dy = oy - ty
    sx = 1 if dx > 0 else (-1 if dx < 0 else 0)
    sy = 1 if dy > 0 else (-1 if dy < 0 else 0)
    h, w = blocked.shape
    ax = abs(dx)
    ay = abs(dy)
    if ax >= ay:
        x = tx + sx
        if 0 <= x < w and blocked[ty, x]:
            return True
    if ay >= ax:
        y = ty + sy
        if 0 <= y < h and blocked[y, tx]:
            return True
    if ax == ay:
        x = tx + sx
        y = ty + sy
        if 0 <= x < w and 0 <= y < h and blocked[y, x]:
            return True
    return False


@njit(cache=True, nogil=True)
def _path_free(blocked, pts):
    for i in range(pts.shape[0] - 1):
        if not segment_free_kernel(blocked, pts[i, 0], pts[i, 1], pts[i + 1, 0], pts[i + 1, 1]):
            return False
    return True


@njit(cache=True, nogil=True)
def pull_taut(blocked, path):
    """Compiled string pulling: from each kept vertex, jump to the farthest later vertex in free
    sight (greedy), so the kept polyline is free whenever ``path`` was and never longer. Keeps the
    first and last vertex and the dtype of ``path`` ((N, 2) of (x, y), cell units)."""
    k = path.shape[0]
    out = np.empty_like(path)
    if k == 0:
        return out
    out[0] = path[0]
    m = 1
    i = 0
    while i < k - 1:
        j = k - 1
        while j > i + 1 and not segment_free_kernel(
            blocked, float(path[i, 0]), float(path[i, 1]), float(path[j, 0]), float(path[j, 1])
        ):
            j -= 1
        out[m] = path[j]
        m += 1
        i = j
    return out[:m].copy()


def segment_is_free(blocked: np.ndarray, a: tuple[float, float], b: tuple[float, float]) -> bool:
    """True if the straight segment ``a``-``b`` (cell units, (x, y)) touches no blocked cell."""
    return bool(segment_free_kernel(np.asarray(blocked), float(a[0]), float(a[1]), float(b[0]), float(b[1])))


def segment_cells(a: tuple[float, float], b: tuple[float, float]) -> np.ndarray:
    """The ``(K, 2)`` array of ``(x, y)`` cells whose closed squares the segment touches."""
    x0, y0, x1, y1 = float(a[0]), float(a[1]), float(b[0]), float(b[1])
    out = np.empty((int(3 * (abs(x1 - x0) + abs(y1 - y0))) + 8, 2), np.int64)
    n = _walk_segment(x0, y0, x1, y1, out) - 1
    return out[:n].copy()


def path_is_free(blocked: np.ndarray, points: np.ndarray) -> bool:
    """True if every segment of a polyline (``(N, 2)`` of (x, y), cell units) touches only free cells."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    grid = np.asarray(blocked)
    if pts.shape[0] == 1:
        return bool(segment_free_kernel(grid, pts[0, 0], pts[0, 1], pts[0, 0], pts[0, 1]))
    return bool(_path_free(grid, pts))
