"""Shortcut smoothing of a collision-free polyline, checked by the exact segment test.

Greedy shortcuts between vertices, then random (seeded) shortcuts between points on the path;
every new segment is checked with :func:`petropath.geometry.segment_free_kernel`, so smoothing
never lengthens a path nor makes it collide.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from petropath.geometry import path_is_free, pull_taut, segment_free_kernel
from petropath.maps.grid import GridMap
from petropath.metrics import path_length
from petropath.planners.params import check_number
from petropath.planners.sampling.grow import DUP
from petropath.planners.sampling.tree import dist
from petropath.search._common import now

__all__ = ["shortcut", "shortcut_path"]


@njit(cache=True, nogil=True)
def _point_at(path, cum, s):
    """Segment index and point at arc length ``s`` along ``path`` (``cum``: cumulative lengths)."""
    k = np.searchsorted(cum, s, side="right") - 1
    k = min(max(k, 0), path.shape[0] - 2)
    seg = cum[k + 1] - cum[k]
    u = 0.0 if seg <= 0 else (s - cum[k]) / seg
    u = min(max(u, 0.0), 1.0)
    return k, path[k, 0] + u * (path[k + 1, 0] - path[k, 0]), path[k, 1] + u * (path[k + 1, 1] - path[k, 1])


@njit(cache=True, nogil=True)
def shortcut(blocked, path, iterations, seed, time_limit_s=0.0):
    """Greedy vertex shortcuts, then ``iterations`` random point-to-point shortcuts (seeded),
    stopping early after ``time_limit_s`` seconds (0: none; checked every 256 attempts)."""
    n = path.shape[0]
    if n <= 2:
        return path.copy()
    t0 = now() if time_limit_s > 0 else 0.0
    p = pull_taut(blocked, path)
    np.random.seed(seed)
    for it in range(iterations):
        if p.shape[0] <= 2:
            break
        if time_limit_s > 0 and (it & 255) == 255 and now() - t0 > time_limit_s:
            break
        seglen = np.sqrt(((p[1:] - p[:-1]) ** 2).sum(axis=1))
        cum = np.zeros(p.shape[0])
        cum[1:] = np.cumsum(seglen)
        s0 = np.random.random() * cum[-1]
        s1 = np.random.random() * cum[-1]
        if s0 > s1:
            s0, s1 = s1, s0
        ka, ax, ay = _point_at(p, cum, s0)
        kb, bx, by = _point_at(p, cum, s1)
        if kb <= ka:
            continue
        # the new chord plus the two pieces of the old segments it joins must all be free
        if not (
            segment_free_kernel(blocked, ax, ay, bx, by)
            and segment_free_kernel(blocked, p[ka, 0], p[ka, 1], ax, ay)
            and segment_free_kernel(blocked, bx, by, p[kb + 1, 0], p[kb + 1, 1])
        ):
            continue
        old = cum[kb + 1] - cum[ka]
        new_len = dist(p[ka, 0], p[ka, 1], ax, ay) + dist(ax, ay, bx, by) + dist(bx, by, p[kb + 1, 0], p[kb + 1, 1])
        if new_len >= old - 1e-12:
            continue
        q = np.empty((p.shape[0] + 2, 2), np.float64)
        q[: ka + 1] = p[: ka + 1]
        m = ka + 1
        if dist(ax, ay, p[ka, 0], p[ka, 1]) > DUP:
            q[m, 0] = ax
            q[m, 1] = ay
            m += 1
        if dist(bx, by, p[kb + 1, 0], p[kb + 1, 1]) > DUP:
            q[m, 0] = bx
            q[m, 1] = by
            m += 1
        rest = p.shape[0] - (kb + 1)
        q[m : m + rest] = p[kb + 1 :]
        p = q[: m + rest].copy()
    return p


def shortcut_path(grid: GridMap, path: np.ndarray, iterations: int = 200, seed: int = 0) -> np.ndarray:
    """Shorten a collision-free polyline with shortcuts checked by the supercover segment test.

    Parameters
    ----------
    grid : GridMap
        The map the path lives on.
    path : ndarray, shape (N, 2)
        Vertices ``(x, y)`` in cells; the first and last are kept exactly.
    iterations : int
        Random shortcut attempts after the greedy vertex pass (>= 0).
    seed : int
        Seed of the random shortcuts (0..2**32-1).

    Returns
    -------
    ndarray, shape (M, 2)
        A path, never longer (in cells) than ``path``, touching only free cells if ``path`` did.
    """
    iterations = check_number("iterations", iterations, lo=0, hi=1_000_000, integer=True)
    seed = check_number("seed", seed, lo=0, hi=2**32 - 1, integer=True)
    p = np.ascontiguousarray(path, dtype=np.float64).reshape(-1, 2)
    out = shortcut(grid.blocked, p, iterations, seed, 0.0)
    # belt and braces: a result that somehow fails the check or is longer is never returned
    if not path_is_free(grid.blocked, out) or path_length(out) > path_length(p):
        return p.copy()
    return out
