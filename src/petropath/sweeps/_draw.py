"""Random free cells of a huge map without arrays over every free cell.

A sweep draws its random queries when its spec is loaded: the free cell of rank ``i`` in flat
(row-major) order, and the ``k``-th free cell of a 4-connected component in that order. Listing
the free cells, their labels and a sort of them took 8 GB and 25 s for one 16000 x 16000 plant
map; here a draw finds its row from per-row counts and scans that row, and only the component
labels (int32 per cell) stay whole. The cells drawn are the same as the listing's.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["FreeCells"]


@njit(cache=True, nogil=True)
def _row_counts(a, value):
    """Per row, how many entries of ``a`` equal ``value``."""
    h, w = a.shape
    out = np.zeros(h, np.int64)
    for y in range(h):
        n = 0
        for x in range(w):
            if a[y, x] == value:
                n += 1
        out[y] = n
    return out


@njit(cache=True, nogil=True)
def _kth_in_row(a, y, value, k):
    """The column of the ``k``-th (0-based) entry of row ``y`` of ``a`` equal to ``value``."""
    for x in range(a.shape[1]):
        if a[y, x] == value:
            if k == 0:
                return x
            k -= 1
    return -1


def _locate(cum: np.ndarray, rank: int) -> tuple[int, int]:
    """The row holding item ``rank`` (0-based) of a row-major count ``cum`` (cumulative), and
    its rank within the row."""
    y = int(np.searchsorted(cum, rank, side="right"))
    return y, rank - (int(cum[y - 1]) if y else 0)


class FreeCells:
    """The free cells of ``blocked`` (row-major), drawable by rank, and, with ``connected``,
    by rank within a cell's 4-connected component."""

    def __init__(self, blocked: np.ndarray, connected: bool) -> None:
        from scipy import ndimage

        self.blocked = np.ascontiguousarray(blocked, dtype=np.bool_)
        self.cum = np.cumsum(_row_counts(self.blocked, False))
        self.count = int(self.cum[-1]) if self.cum.size else 0
        self.labels = ndimage.label(~self.blocked)[0] if connected else None
        self.sizes = np.bincount(self.labels.ravel()) if connected else None
        self._label_cum: dict[int, np.ndarray] = {}

    def at(self, rank: int) -> tuple[int, int]:
        """The free cell ``(x, y)`` of this rank, 0 <= rank < :attr:`count`."""
        y, k = _locate(self.cum, rank)
        return int(_kth_in_row(self.blocked, y, False, k)), y

    def component_size(self, cell: tuple[int, int]) -> int:
        return int(self.sizes[self.labels[cell[1], cell[0]]])

    def in_component(self, cell: tuple[int, int], rank: int) -> tuple[int, int]:
        """The free cell of this rank (row-major) in ``cell``'s component."""
        label = int(self.labels[cell[1], cell[0]])
        cum = self._label_cum.get(label)
        if cum is None:  # one scan per component drawn from (mostly one: the map's largest)
            cum = self._label_cum[label] = np.cumsum(_row_counts(self.labels, label))
        y, k = _locate(cum, rank)
        return int(_kth_in_row(self.labels, y, label, k)), y
