"""The per-map preprocessing of the any-angle planner: a visibility graph over corner cells.

Built once per map and kept on it (:meth:`petropath.GridMap.derived`), so every later query on
the same map only links its start and goal and searches the graph.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

from petropath._validate import check_number
from petropath.anyangle import _kernels as k
from petropath.anyangle._sweep import mean_sight
from petropath.maps.grid import GridMap, check_grid

__all__ = ["CornerGraph", "corner_graph"]


@dataclass(frozen=True, eq=False)
class CornerGraph:
    """Visibility graph over the cells where shortest cell-centre paths bend around obstacles.

    Attributes
    ----------
    kind : str
        ``"ring"`` (the three free cells around each convex obstacle corner), ``"diagonal"``
        (only the cell diagonally opposite each corner's blocked cell: a third of the cells and
        a quarter of the edges, so faster queries, for maps with too many ring cells) or
        ``"none"`` (too many even so: the planner falls back to Lazy Theta* plus refinement).
    swept : bool
        Whether the edges were found by visibility sweeps (:mod:`petropath.anyangle._sweep`)
        rather than by testing every pair, whichever the cost model of :func:`corner_graph`
        expects to be faster; the graph is the same either way.
    ids : ndarray (h, w) int32
        The corner id of each cell (-1: none) when queries link start and goal by a sweep;
        empty when every taut corner cell is linked lazily instead (see :func:`corner_graph`).
    cells : ndarray (n, 2) int64
        Corner cells ``(x, y)``.
    mask : ndarray (n,) int64
        Role bits of each cell (see ``_kernels.corner_cells``), used to keep only taut edges.
    indptr, indices, weights : ndarray
        CSR adjacency: free, taut segments between corner cells, weights their lengths in cells.
    landmarks : ndarray (n, k) float64
        Graph distances from ``k`` landmark cells (``_kernels.landmarks``), for the ALT
        heuristic of the queries.
    n_corners : int
        Ring cells found before any limit was applied.
    sight_cells : float
        Mean number of cells in forward sight of a corner cell (a sample), which the cost model
        uses.
    build_s : float
        Wall-clock seconds spent building this graph.
    """

    kind: str
    swept: bool
    ids: np.ndarray
    cells: np.ndarray
    mask: np.ndarray
    indptr: np.ndarray
    indices: np.ndarray
    weights: np.ndarray
    landmarks: np.ndarray
    n_corners: int
    sight_cells: float
    build_s: float
    _pool: list = field(default_factory=list, repr=False)

    @contextmanager
    def workspace(self) -> Iterator[tuple]:
        """Scratch arrays for one query (``_kernels.new_workspace``), kept for the next: each
        concurrent query takes its own, so nothing of the graph's size is allocated per query."""
        try:
            ws = self._pool.pop()
        except IndexError:
            ws = k.new_workspace(*self.landmarks.shape)
        try:
            yield ws
        finally:
            self._pool.append(ws)

    @property
    def swept_links(self) -> bool:
        """Whether queries link start and goal by a visibility sweep (see ``ids``)."""
        return self.ids.size > 0

    @property
    def n_edges(self) -> int:
        """Undirected edges."""
        return int(self.indices.shape[0] // 2)


# The cost model, in nanoseconds on the reference machine (only the ratios matter), fitted to
# builds on the plant and Moving AI maps (including 4096 x 4096 plant maps): testing one pair of
# corner cells, a fixed part plus a part per cell of the sight radius (a free pair's walk grows
# with how open the map is); sweeping, per cell in sight and per sweep; pushing one lazy link.
_PAIR_NS = 100.0
_PAIR_RADIUS_NS = 0.85
_SIGHT_NS = 12.0
_SWEEP_NS = 15_000.0
_LINK_NS = 40.0
#: corner cells sampled to estimate how much each sees
_SAMPLES = 32
#: landmarks of the ALT heuristic: on 50 Berlin_0_256 queries, the median expansions went from
#: 360 (straight-line bound alone) to 159 with 8, 140 with 12 and 114 with 16, for about the
#: same time per query (each expansion computes more bounds)
_LANDMARKS = 8
#: the ring graph only when the cost model expects its build within this; otherwise the
#: diagonal graph (seconds, reference machine): a 4096 x 4096 plant map's ring graph took 33 s
_RING_BUILD_S = 5.0
#: no graph at all when even the diagonal graph's build is expected to take longer than this
_MAX_BUILD_S = 30.0


def _sweep_ns(sight: float) -> float:
    """Expected nanoseconds of one sweep from a cell seeing ``sight`` cells forward."""
    return _SIGHT_NS * sight + _SWEEP_NS


def _costs(n: int, sight: float) -> tuple[float, float]:
    """Expected build seconds of ``n`` corner cells seeing ``sight`` cells forward each:
    ``(by pairs, by sweeps)``."""
    radius = np.sqrt(2.0 * sight / np.pi)
    pairs = (_PAIR_NS + _PAIR_RADIUS_NS * radius) * n * n / 2
    return 1e-9 * pairs, 1e-9 * n * _sweep_ns(sight)


def _build(grid: GridMap, max_cells: int, max_diagonal_cells: int, max_edges: int) -> CornerGraph:
    t0 = time.perf_counter()
    blocked = grid.blocked
    cells, mask = k.corner_cells(blocked)
    n_all = int(cells.shape[0])
    sight = float(mean_sight(blocked, cells, _SAMPLES)) if n_all else 0.0
    kind = "ring"
    if n_all > max_cells or min(_costs(n_all, sight)) > _RING_BUILD_S:
        keep = (mask & 256) != 0
        cells, mask = cells[keep], mask[keep]
        kind = "diagonal"
    n = int(cells.shape[0])
    by_pairs, by_sweeps = _costs(n, sight)
    swept = by_sweeps < by_pairs
    ok = n <= (max_cells if kind == "ring" else max_diagonal_cells) and min(by_pairs, by_sweeps) <= _MAX_BUILD_S
    if ok:
        build = k.build_graph_swept if swept else k.build_graph
        ok, indptr, indices, weights = build(blocked, cells, mask, max_edges)
    ids = np.zeros((0, 0), np.int32)
    if not ok:
        cells = np.zeros((0, 2), np.int64)
        mask = np.zeros(0, np.int64)
        indptr, indices, weights = np.zeros(1, np.int64), np.zeros(0, np.int64), np.zeros(0)
    elif 2 * _sweep_ns(sight) < _LINK_NS * n:
        # two sweeps (start and goal) cost less than a lazy link to every corner cell
        ids = k.corner_ids(blocked.shape, cells)
    lm = k.landmarks(indptr, indices, weights, min(_LANDMARKS, cells.shape[0]))
    return CornerGraph(
        kind if ok else "none", swept and ok, ids, cells, mask, indptr, indices, weights, lm, n_all, sight,
        time.perf_counter() - t0,
    )  # fmt: skip


def corner_graph(
    grid: GridMap, max_cells: int = 10_000, max_diagonal_cells: int = 20_000, max_edges: int = 8_000_000
) -> CornerGraph:
    """The corner visibility graph of ``grid``, built on first use and cached on the map.

    Above ``max_cells`` ring cells (or when the cost model below expects their graph to take
    more than ``_RING_BUILD_S`` to build) only the diagonal ones are kept: a third of the cells and a
    quarter of the edges, so much faster queries, but without the bends beside an obstacle's
    edge a path can come out longer than Lazy Theta*'s (Berlin_0_256 forced to its diagonal
    graph: 2.5x faster queries, 3 of 50 paths longer than Theta*'s before the exact stage, none
    with its 5,626-cell ring graph); above ``max_diagonal_cells`` of
    those (or ``max_edges`` directed edges, or when the build is expected to take more than
    ``_MAX_BUILD_S``) no graph is built (``kind`` is ``"none"``).

    The build either tests every pair of corner cells (its cost grows with the square of their
    number) or sweeps the exact visibility from each (its cost grows with what each cell sees),
    whichever a cost model fitted on the benchmark maps expects to be faster: open plant maps
    with a thousand corner cells are tested pairwise; rooms, cities and mazes are swept.
    Queries link start and goal the same way: by two sweeps when they cost less than a lazy
    link to every corner cell.

    Raises InvalidMap when ``grid`` is not a GridMap and InvalidParameter when a limit is not a
    non-negative integer.
    """
    check_grid(grid)
    max_cells = check_number("max_cells", max_cells, lo=0, integer=True)
    max_diagonal_cells = check_number("max_diagonal_cells", max_diagonal_cells, lo=0, integer=True)
    max_edges = check_number("max_edges", max_edges, lo=0, integer=True)
    key = f"anyangle.corner_graph/{max_cells}/{max_diagonal_cells}/{max_edges}"
    return grid.derived(key, lambda g: _build(g, max_cells, max_diagonal_cells, max_edges))
