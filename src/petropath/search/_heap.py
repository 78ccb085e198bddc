"""The binary heap of the compiled searches: keys (f, g) interleaved, int32 states beside them.

Order: smaller f first; on equal f, larger g (deeper) first. ``hk[2i]`` is f and ``hk[2i + 1]``
g of entry i (one cache line for both), ``hs[i]`` its state. The caller owns the arrays and the
size, and grows them (outside its hot loop) before a push could overflow.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True, inline="always")
def heap_push(hk, hs, n, f, g, s):
    """Push (f, g, s) on a heap of size ``n``; the new size is n + 1."""
    i = n
    while i > 0:
        p = (i - 1) >> 1
        pf = hk[2 * p]
        pg = hk[2 * p + 1]
        if f < pf or (f == pf and g > pg):
            hk[2 * i] = pf
            hk[2 * i + 1] = pg
            hs[i] = hs[p]
            i = p
        else:
            break
    hk[2 * i] = f
    hk[2 * i + 1] = g
    hs[i] = s


@njit(cache=True, nogil=True, inline="always")
def heap_pop(hk, hs, n):
    """Remove the top of a heap of size ``n`` (> 0); return its state. The new size is n - 1."""
    top = hs[0]
    n -= 1
    f = hk[2 * n]
    g = hk[2 * n + 1]
    s = hs[n]
    i = 0
    while True:
        c = 2 * i + 1
        if c >= n:
            break
        b = c
        bf = hk[2 * c]
        bg = hk[2 * c + 1]
        if c + 1 < n:
            cf = hk[2 * c + 2]
            cg = hk[2 * c + 3]
            # branch-free choice of the better child: these comparisons are unpredictable
            r = (cf < bf) | ((cf == bf) & (cg > bg))
            b += r
            bf = cf if r else bf
            bg = cg if r else bg
        if bf < f or (bf == f and bg > g):
            hk[2 * i] = bf
            hk[2 * i + 1] = bg
            hs[i] = hs[b]
            i = b
        else:
            break
    if n > 0:
        hk[2 * i] = f
        hk[2 * i + 1] = g
        hs[i] = s
    return top


@njit(cache=True, nogil=True)
def heap_grow(hk, hs, n):
    """A heap of twice the capacity holding the same ``n`` entries: ``(hk, hs, capacity)``."""
    cap = 2 * hs.shape[0]
    hk2 = np.empty(2 * cap)
    hs2 = np.empty(cap, dtype=np.int32)
    hk2[: 2 * n] = hk[: 2 * n]
    hs2[:n] = hs[:n]
    return hk2, hs2, cap
