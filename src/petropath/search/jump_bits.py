"""Block-based jump scans (Harabor and Grastien, "Improving Jump Point Search", ICAPS 2014).

A straight jump in :mod:`petropath.search._kernel` stops at the first cell along its line that
is blocked, the goal, or has a *forced* neighbour (a free cell beside it whose twin beside the
previous cell is blocked; petropath never cuts corners). With the map kept as bit lines, 64
cells of a line and of its two neighbour lines are tested with a handful of word operations:
``stops = B | (A' & ~A) | (C' & ~C)``, where ``B`` is the line's blocked word, ``A``/``C`` the
neighbour lines' words and ``A'``/``C'`` those shifted by one cell against the scan (the cell
*before* each position). The first set bit (count trailing zeros, or the highest set bit when
scanning backwards) is where the jump stops; the goal is checked by comparing positions.

:func:`jump_bits` builds the one array the scans read: per padded row a line of ``uint64``
words (bit ``i`` of word ``k`` is cell ``64 k + i``; 1 = blocked), then per padded column the
same for the transposed map, so vertical scans are row scans too. Lines are padded with blocked
bits and one spare word, so a scan never leaves its line (the ring of blocked cells stops it).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from petropath.maps.grid import GridMap

__all__ = ["jump_bits", "build_jump_bits", "scan_forward", "scan_backward", "jump_straight_bits", "convex_corners"]

_DEBRUIJN = np.uint64(0x03F79D71B4CB0A89)


def _debruijn_table() -> np.ndarray:
    t = np.zeros(64, dtype=np.int64)
    for i in range(64):
        t[((1 << i) * 0x03F79D71B4CB0A89 % 2**64) >> 58] = i
    return t


# read-only constant, frozen into the compiled code
_DB_TABLE = _debruijn_table()
_ONE = np.uint64(1)
_ALL = np.uint64(0xFFFFFFFFFFFFFFFF)


def build_jump_bits(grid: GridMap) -> np.ndarray:
    """uint64 ``(H + 2 + W + 2, n_words)``: padded rows, then padded columns, as bit lines."""
    pb = grid.padded_blocked.astype(bool)
    hp, wp = pb.shape
    n_words = (max(hp, wp) + 63) // 64 + 1
    n_bits = 64 * n_words
    lines = np.ones((hp + wp, n_bits), dtype=bool)
    lines[:hp, :wp] = pb
    lines[hp:, :hp] = pb.T
    # little-endian bit order: bit i of a byte is cell i of its 8
    packed = np.packbits(lines, axis=1, bitorder="little")
    out = np.ascontiguousarray(packed).view("<u8").astype(np.uint64)
    out.setflags(write=False)
    return out


def jump_bits(grid: GridMap) -> np.ndarray:
    """:func:`build_jump_bits` of ``grid``, built once per map and kept on it."""
    return grid.derived("jump_bits", build_jump_bits)


@njit(cache=True, nogil=True, inline="always")
def _ctz(v):
    """Index of the lowest set bit of a nonzero uint64 (de Bruijn multiplication)."""
    return _DB_TABLE[((v & (~v + _ONE)) * _DEBRUIJN) >> np.uint64(58)]


@njit(cache=True, nogil=True, inline="always")
def _msb(v):
    """Index of the highest set bit of a nonzero uint64."""
    v |= v >> np.uint64(1)
    v |= v >> np.uint64(2)
    v |= v >> np.uint64(4)
    v |= v >> np.uint64(8)
    v |= v >> np.uint64(16)
    v |= v >> np.uint64(32)
    return _ctz(v ^ (v >> np.uint64(1)))


@njit(cache=True, nogil=True, inline="always")
def scan_forward(jb, r, p):
    """First position q >= p on line r that is blocked or has a forced neighbour (previous cell
    q - 1): returns (q, 1 if blocked else 0). Lines r - 1 and r + 1 are the neighbour lines."""
    w = p >> 6
    mask = _ALL << np.uint64(p & 63)
    while True:
        b = jb[r, w]
        a = jb[r - 1, w]
        c = jb[r + 1, w]
        ap = a << _ONE
        cp = c << _ONE
        if w > 0:
            ap |= jb[r - 1, w - 1] >> np.uint64(63)
            cp |= jb[r + 1, w - 1] >> np.uint64(63)
        stops = (b | (ap & ~a) | (cp & ~c)) & mask
        if stops:
            i = _ctz(stops)
            return w * 64 + i, int((b >> np.uint64(i)) & _ONE)
        w += 1
        mask = _ALL


@njit(cache=True, nogil=True, inline="always")
def scan_backward(jb, r, p):
    """Last position q <= p on line r that is blocked or has a forced neighbour (previous cell
    q + 1): returns (q, 1 if blocked else 0)."""
    w = p >> 6
    b_ = p & 63
    mask = _ALL if b_ == 63 else (_ONE << np.uint64(b_ + 1)) - _ONE
    while True:
        b = jb[r, w]
        a = jb[r - 1, w]
        c = jb[r + 1, w]
        # the spare last word makes w + 1 always valid
        ap = (a >> _ONE) | (jb[r - 1, w + 1] << np.uint64(63))
        cp = (c >> _ONE) | (jb[r + 1, w + 1] << np.uint64(63))
        stops = (b | (ap & ~a) | (cp & ~c)) & mask
        if stops:
            i = _msb(stops)
            return w * 64 + i, int((b >> np.uint64(i)) & _ONE)
        w -= 1
        mask = _ALL


@njit(cache=True, nogil=True, inline="always")
def jump_straight_bits(jb, wp, x, y, dx, dy, gx, gy):
    """Straight jump from padded cell (x, y) along (dx, dy), an axis direction, towards the goal
    (gx, gy): (jump point as a flat padded index, steps) or (-1, 0), exactly as the cell-by-cell
    scan it replaces (blocked before goal before forced at one cell; the goal is free, so
    'blocked and goal' cannot coincide). Coordinates, not flat indices, so a diagonal jump that
    calls this at every step pays no divisions."""
    if dy == 0:
        r = y
        pos = x
        on_line = gy == y
        gp = gx
        fwd = dx > 0
    else:
        r = jb.shape[0] - wp + x
        pos = y
        on_line = gx == x
        gp = gy
        fwd = dy > 0
    if fwd:
        q, blk = scan_forward(jb, r, pos + 1)
        if on_line and pos < gp <= q:
            return gy * wp + gx, gp - pos
    else:
        q, blk = scan_backward(jb, r, pos - 1)
        if on_line and q <= gp < pos:
            return gy * wp + gx, pos - gp
    if blk:
        return -1, 0
    n = y * wp + q if dy == 0 else q * wp + x
    return n, abs(q - pos)


@njit(cache=True, nogil=True)
def convex_corners(padded_blocked):
    """Grid vertices with exactly one blocked cell of the four around them (convex obstacle
    corners), on the padded map (its ring counts as blocked), and the free cells: one pass
    with no temporaries (numpy's four shifted sums took 9 s and four map-sized arrays on a
    16000 x 16000 map)."""
    hp, wp = padded_blocked.shape
    corners = 0
    free = 0
    for y in range(hp - 1):
        for x in range(wp - 1):
            b = padded_blocked
            n = b[y, x] + b[y + 1, x] + b[y, x + 1] + b[y + 1, x + 1]
            corners += n == 1
            free += padded_blocked[y, x] == 0
    return corners, free
