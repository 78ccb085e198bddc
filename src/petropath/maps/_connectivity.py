"""Compiled reachability on a grid: is cell b reachable from cell a through free cells?

4-connected moves, the same reachability as 8-connected moves that never cut a blocked corner
(the planners' rule). A breadth-first flood from ``a`` that stops as soon as it reaches ``b``:
it touches only the cells it must, where ``scipy.ndimage.label`` labels the whole map.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["reachable"]


@njit(cache=True, nogil=True)
def _flood(blocked: np.ndarray, ax: int, ay: int, bx: int, by: int) -> bool:  # pragma: no cover - compiled
    h, w = blocked.shape
    if blocked[ay, ax] or blocked[by, bx]:
        return False
    if ax == bx and ay == by:
        return True
    seen = np.zeros((h, w), np.uint8)
    queue = np.empty(h * w, np.int32)
    head, tail = 0, 1
    queue[0] = ay * w + ax
    seen[ay, ax] = 1
    target = by * w + bx
    while head < tail:
        k = queue[head]
        head += 1
        y, x = k // w, k % w
        for d in range(4):
            nx, ny = x, y
            if d == 0:
                nx = x + 1
            elif d == 1:
                nx = x - 1
            elif d == 2:
                ny = y + 1
            else:
                ny = y - 1
            if 0 <= nx < w and 0 <= ny < h and not seen[ny, nx] and not blocked[ny, nx]:
                n = ny * w + nx
                if n == target:
                    return True
                seen[ny, nx] = 1
                queue[tail] = n
                tail += 1
    return False


def reachable(blocked: np.ndarray, a: tuple[int, int], b: tuple[int, int]) -> bool:
    """True when cell ``b`` = (x, y) can be reached from ``a`` through cells where ``blocked`` is False."""
    arr = np.ascontiguousarray(blocked, dtype=np.bool_)
    return bool(_flood(arr, int(a[0]), int(a[1]), int(b[0]), int(b[1])))
