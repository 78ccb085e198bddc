"""The per-map preprocessing of the any-angle planner: a visibility graph over corner cells.

Built once per map and kept on it (:meth:`petropath.GridMap.derived`), so every later query on
the same map only links its start and goal and searches the graph.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from petropath.anyangle import _kernels as k
from petropath.maps.grid import GridMap

__all__ = ["CornerGraph", "corner_graph"]


@dataclass(frozen=True, eq=False)
class CornerGraph:
    """Visibility graph over the cells where shortest cell-centre paths bend around obstacles.

    Attributes
    ----------
    kind : str
        ``"ring"`` (the three free cells around each convex obstacle corner), ``"diagonal"``
        (only the cell diagonally opposite each corner's blocked cell, for maps with too many
        ring cells) or ``"none"`` (too many corners even so: the planner falls back to Lazy
        Theta* plus refinement).
    cells : ndarray (n, 2) int64
        Corner cells ``(x, y)``.
    mask : ndarray (n,) int64
        Role bits of each cell (see ``_kernels.corner_cells``), used to keep only taut edges.
    indptr, indices, weights : ndarray
        CSR adjacency: free, taut segments between corner cells, weights their lengths in cells.
    n_corners : int
        Convex corner cells found before any limit was applied.
    build_s : float
        Wall-clock seconds spent building this graph.
    """

    kind: str
    cells: np.ndarray
    mask: np.ndarray
    indptr: np.ndarray
    indices: np.ndarray
    weights: np.ndarray
    n_corners: int
    build_s: float

    @property
    def n_edges(self) -> int:
        """Undirected edges."""
        return int(self.indices.shape[0] // 2)


def _diagonal_only(cells: np.ndarray, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    keep = (mask & 256) != 0
    return cells[keep], mask[keep]


def _build(grid: GridMap, max_cells: int, max_edges: int) -> CornerGraph:
    t0 = time.perf_counter()
    blocked = grid.blocked
    cells, mask = k.corner_cells(blocked)
    n_all = int(cells.shape[0])
    kind = "ring"
    if cells.shape[0] > max_cells:
        cells, mask = _diagonal_only(cells, mask)
        kind = "diagonal"
    ok = cells.shape[0] <= max_cells
    if ok:
        ok, indptr, indices, weights = k.build_graph(blocked, cells, mask, max_edges)
    if not ok:
        kind = "none"
        cells = np.zeros((0, 2), np.int64)
        mask = np.zeros(0, np.int64)
        indptr, indices, weights = np.zeros(1, np.int64), np.zeros(0, np.int64), np.zeros(0)
    return CornerGraph(kind, cells, mask, indptr, indices, weights, n_all, time.perf_counter() - t0)


def corner_graph(grid: GridMap, max_cells: int = 2500, max_edges: int = 2_000_000) -> CornerGraph:
    """The corner visibility graph of ``grid``, built on first use and cached on the map.

    Building tests every pair of corner cells, so its cost grows with the square of their
    number: above ``max_cells`` ring cells only the diagonal ones are kept, and above
    ``max_cells`` of those (or ``max_edges`` directed edges) no graph is built (``kind`` is
    ``"none"``).
    """
    return grid.derived(f"anyangle.corner_graph/{max_cells}/{max_edges}", lambda g: _build(g, max_cells, max_edges))
