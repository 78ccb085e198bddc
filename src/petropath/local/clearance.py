"""Clearance of world points on a grid map: the one place local planning measures obstacle distance.

Blocked cells are modelled by their centres (the convention of :meth:`GridMap.inflate` and
:attr:`GridMap.clearance_m`, hence of the global planners' inflated maps) and the map's outside
counts as blocked (a ring of blocked cells around the map, and anything beyond it). The robot disc
of radius ``r`` centred at ``p`` is free when the distance from ``p`` to the nearest blocked centre
is >= ``r``.

:class:`ClearanceField` answers three questions about one map, for the dynamic window planner
and the simulation alike:

* :meth:`~ClearanceField.bilinear` - bilinear interpolation of the per-cell clearance: smooth and
  cheap, for scores and gradients; between cell centres it is off by up to ~0.01 m next to an
  obstacle (the distance to one point is convex, so it overestimates there), so it never decides
  a collision;
* :meth:`~ClearanceField.exact` - the exact distance to the nearest blocked centre below a cap:
  the collision measure;
* :meth:`~ClearanceField.uphill` - the direction in which the bilinear clearance grows fastest
  (central differences half a cell apart): where to turn to get away from obstacles.

The bilinear interpolation is written once (:func:`_bilinear`, compiled) and the exact query uses
it to skip points that are provably far from every obstacle.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from petropath.errors import InvalidMap, InvalidParameter
from petropath.maps.grid import GridMap

__all__ = ["ClearanceField"]


@njit(cache=True, nogil=True)
def _bilinear(clear, col, row):  # pragma: no cover - compiled
    """Bilinear clearance at fractional cell coordinates (0 outside the square of the edge cells' centres)."""
    h = clear.shape[0]
    w = clear.shape[1]
    if not (col >= 0 and col <= w - 1 and row >= 0 and row <= h - 1):
        return 0.0
    c0 = min(int(np.floor(col)), max(w - 2, 0))
    r0 = min(int(np.floor(row)), max(h - 2, 0))
    c1 = min(c0 + 1, w - 1)
    r1 = min(r0 + 1, h - 1)
    fc = col - c0
    fr = row - r0
    top = clear[r0, c0] * (1 - fc) + clear[r0, c1] * fc
    bottom = clear[r1, c0] * (1 - fc) + clear[r1, c1] * fc
    return top * (1 - fr) + bottom * fr


@njit(cache=True, nogil=True)
def _bilinear_kernel(clear, x0, y0, res, xs, ys, out):  # pragma: no cover - compiled
    h = clear.shape[0]
    for i in range(xs.size):
        out[i] = _bilinear(clear, (xs[i] - x0) / res - 0.5, h - (ys[i] - y0) / res - 0.5)


@njit(cache=True, nogil=True)
def _exact_kernel(padded, clear, x0, y0, res, xs, ys, reach, cap, skip, out):  # pragma: no cover - compiled
    h = clear.shape[0]
    w = clear.shape[1]
    for i in range(xs.size):
        col = (xs[i] - x0) / res - 0.5
        row = h - (ys[i] - y0) / res - 0.5
        bil = _bilinear(clear, col, row)
        if bil >= skip:  # provably farther than cap from every blocked centre: no need to be exact
            out[i] = bil
            continue
        cc0 = int(np.floor(col + 0.5))
        rr0 = int(np.floor(row + 0.5))
        best = (reach + 0.5) * (reach + 0.5)
        for rr in range(rr0 - reach, rr0 + reach + 1):
            dr = row - rr
            for cc in range(cc0 - reach, cc0 + reach + 1):
                # beyond the ring of the padded map: off the map counts as blocked
                is_blocked = True if rr < -1 or rr > h or cc < -1 or cc > w else padded[rr + 1, cc + 1] != 0
                if is_blocked:
                    dc = col - cc
                    d2 = dc * dc + dr * dr
                    if d2 < best:
                        best = d2
        e = np.sqrt(best) * res
        out[i] = e if e < cap else max(bil, cap)


class ClearanceField:
    """Clearance queries on one map (metres, world frame, y up).

    Parameters
    ----------
    grid : GridMap
        The map; its cached :attr:`~GridMap.clearance_m` and :attr:`~GridMap.padded_blocked` are
        used, so building a field is cheap once the map's distance transform exists.

    Attributes
    ----------
    grid : GridMap
        The map.
    clearance_m : ndarray, shape (H, W)
        Distance from each cell centre to the nearest blocked cell centre, metres (read-only).

    Raises
    ------
    InvalidMap
        When ``grid`` is not a :class:`GridMap`.

    Examples
    --------
    >>> import numpy as np
    >>> from petropath import GridMap
    >>> blocked = np.zeros((5, 5), bool); blocked[2, 2] = True
    >>> field = ClearanceField(GridMap(blocked, resolution_m=0.1))
    >>> round(float(field.exact(np.array([0.25, 0.35]))), 6)  # 0.1 m above the blocked centre
    0.1
    """

    def __init__(self, grid: GridMap) -> None:
        if not isinstance(grid, GridMap):
            raise InvalidMap(f"a clearance field needs a GridMap, got {type(grid).__name__}")
        self.grid = grid
        clear = np.ascontiguousarray(grid.clearance_m, dtype=np.float64)
        clear.setflags(write=False)
        self.clearance_m = clear
        self._x0 = float(grid.origin_m[0])
        self._y0 = float(grid.origin_m[1])
        self._res = float(grid.resolution_m)

    def _flat(self, points_m: np.ndarray) -> tuple[tuple[int, ...], np.ndarray, np.ndarray]:
        p = np.asarray(points_m, dtype=np.float64)
        if p.ndim == 0 or p.shape[-1] != 2:
            raise InvalidParameter(f"points must have shape (..., 2), got {p.shape}")
        flat = p.reshape(-1, 2).T  # (2, n): each row a contiguous copy away
        return p.shape[:-1], np.ascontiguousarray(flat[0]), np.ascontiguousarray(flat[1])

    def bilinear(self, points_m: np.ndarray) -> np.ndarray:
        """Bilinear interpolation of :attr:`clearance_m` at world points.

        Parameters
        ----------
        points_m : ndarray, shape (..., 2)
            World points ``(x, y)``, metres.

        Returns
        -------
        ndarray, shape (...)
            Clearance, metres; 0 for points outside the square spanned by the centres of the
            map's edge cells (so a point off the map always counts as a collision).
        """
        shape, xs, ys = self._flat(points_m)
        out = np.empty(xs.size)
        _bilinear_kernel(self.clearance_m, self._x0, self._y0, self._res, xs, ys, out)
        return out.reshape(shape)

    def exact(self, points_m: np.ndarray, cap_m: float = 0.35) -> np.ndarray:
        """Exact distance from world points to the nearest blocked cell centre, below a cap.

        Parameters
        ----------
        points_m : ndarray, shape (..., 2)
            World points, metres.
        cap_m : float
            Distances below this are exact (a search of ``ceil(cap / resolution)`` cells around
            the point); at or above it the :meth:`bilinear` value (at least ``cap_m``) is
            returned. The search is skipped where the bilinear value proves the distance >= cap
            (bilinear interpolation of the distance to a point overestimates it by at most
            ``sqrt(2) * resolution`` near the point and ``0.1 * resolution`` beyond two cells).

        Returns
        -------
        ndarray, shape (...)
            Distance in metres, exact where it is below ``cap_m``.
        """
        cap = float(cap_m)
        if not (math.isfinite(cap) and cap > 0):
            raise InvalidParameter(f"cap_m must be a finite number in (0, inf), got {cap_m!r}")
        shape, xs, ys = self._flat(points_m)
        # off the map counts as blocked, so no point is farther than the map's larger side from a
        # blocked centre: the search never needs more (on a map of 1e-9 m cells, ceil(cap / res)
        # was 3.5e8 cells each way, a search per point that never ended)
        h, w = self.clearance_m.shape
        reach = max(1, min(int(np.ceil(cap / self._res)), max(h, w) + 2))
        skip = max(cap + 0.1 * self._res, 3.42 * self._res)
        out = np.empty(xs.size)
        _exact_kernel(
            self.grid.padded_blocked, self.clearance_m, self._x0, self._y0, self._res, xs, ys, reach, cap, skip, out
        )
        return out.reshape(shape)

    def uphill(self, point_m: np.ndarray | tuple[float, float]) -> np.ndarray | None:
        """Unit vector along which the bilinear clearance at ``point_m`` grows fastest, or None
        where it is flat (central differences half a cell either side)."""
        x, y = (float(a) for a in point_m)
        h = 0.5 * self._res
        probe = np.array([[x + h, y], [x - h, y], [x, y + h], [x, y - h]])
        east, west, north, south = self.bilinear(probe)
        g = np.array([east - west, north - south])
        n = float(np.hypot(*g))
        return g / n if n > 1e-12 else None
