"""Speed zones: where a straight segment or a circular arc crosses cell boundaries.

With a cost layer (:attr:`petropath.GridMap.cost`, multipliers >= 1) the robot drives at most
``max_speed_mps / cost`` inside each cell, so every piece of the path is cut where it passes from
one cell into the next. Coordinates are cell units, ``(x, y)``, cell ``(i, j)`` covering
``[i - 0.5, i + 0.5] x [j - 0.5, j + 0.5]``. Each function returns the cut parameters in
``[0, 1]`` (sorted, first 0, last 1) and the cell that holds each part (the cell under its
midpoint).
"""

from __future__ import annotations

import math

import numpy as np

from petropath._metrics_kernels import clean_cuts, line_cuts_kernel

__all__ = ["line_cuts", "arc_cuts"]


def _finish(t: np.ndarray, points_at) -> tuple[np.ndarray, np.ndarray]:
    t = clean_cuts(np.ascontiguousarray(t, dtype=np.float64))
    mid = points_at(0.5 * (t[:-1] + t[1:]))
    return t, np.rint(mid).astype(np.int64)


def line_cuts(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cuts of the segment ``a -> b`` at the lines ``x = i + 0.5`` and ``y = j + 0.5``."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return line_cuts_kernel(float(a[0]), float(a[1]), float(b[0]), float(b[1]))


def arc_cuts(centre: np.ndarray, radius: float, phi0: float, sweep: float) -> tuple[np.ndarray, np.ndarray]:
    """Cuts of the arc ``centre + radius (cos phi, sin phi)``, ``phi = phi0 + u sweep`` for u in [0, 1]."""
    c = np.asarray(centre, float)
    ts = []
    for k, trig in ((0, np.arccos), (1, np.arcsin)):
        lo, hi = c[k] - radius, c[k] + radius
        lines = np.arange(math.ceil(lo - 0.5), math.floor(hi - 0.5) + 1) + 0.5
        base = trig(np.clip((lines - c[k]) / radius, -1.0, 1.0))
        # every angle on the circle with that coordinate: x = cos -> +-acos; y = sin -> asin, pi - asin
        angles = np.concatenate([base, -base] if k == 0 else [base, math.pi - base])
        u = ((angles - phi0) * math.copysign(1.0, sweep)) % (2.0 * math.pi) / abs(sweep)
        ts.append(u)
    t = np.concatenate(ts)

    def at(u: np.ndarray) -> np.ndarray:
        phi = phi0 + u * sweep
        return c + radius * np.column_stack([np.cos(phi), np.sin(phi)])

    return _finish(t, at)
