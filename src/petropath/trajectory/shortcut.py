"""Shortcuts: pull a polyline taut where a straight segment keeps its distance from the obstacles.

Grid planners return staircases and detours (A*'s 45-degree zig-zags, the odd one-cell step of
Lazy Theta* in a narrow gap, a sampling planner's jitter); every extra corner costs the robot a
slow bend or a stop. From each kept vertex the next kept one is the farthest later vertex that a
straight segment reaches with at least ``clearance`` (cells) from every blocked cell centre, the
exact distance of :func:`petropath.trajectory.clearance.segment_clearance`. The result starts and
ends where the path does, its vertices are a subset of the path's, and every segment keeps the
clearance; it is never longer than the path (each shortcut replaces a sub-path by its chord).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from petropath.trajectory.clearance import segment_clearance

__all__ = ["shortcut"]


@njit(cache=True, nogil=True)
def _shortcut(blocked, pts, clearance):
    n = pts.shape[0]
    keep = np.zeros(n, np.bool_)
    keep[0] = True
    keep[n - 1] = True
    i = 0
    reach = clearance + 1e-6
    while i < n - 1:
        nxt = i + 1
        for j in range(n - 1, i + 1, -1):
            d = segment_clearance(blocked, pts[i, 0], pts[i, 1], pts[j, 0], pts[j, 1], reach)
            if d >= clearance:
                nxt = j
                break
        keep[nxt] = True
        i = nxt
    return keep


def shortcut(blocked: np.ndarray, points: np.ndarray, clearance_cells: float) -> np.ndarray:
    """The vertices of ``points`` (``(N, 2)`` cells) that remain after greedy shortcutting."""
    pts = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 2)
    if len(pts) <= 2:
        return pts.copy()
    return pts[_shortcut(np.asarray(blocked), pts, float(clearance_cells))]
