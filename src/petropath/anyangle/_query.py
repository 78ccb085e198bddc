"""One any-angle query in one compiled call: the graph stage, the local refinement and the exact
stage (:mod:`petropath.anyangle.planner` only validates and wraps).

Calling the stages one by one from Python cost more than the stages themselves on small maps:
each call into numba checks the type of every argument, and a query made about ten such calls
(graph query, refinement rounds, lengths, region count, exact search), about 14 us of a 23 us
query on the 49 x 49 Moving AI arena.

``stats`` (int64, see :data:`STATS`) carries what the planner reports in ``extra``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from petropath.anyangle._exact import exact_stage, region_size
from petropath.anyangle._kernels import _length, graph_query, mark_cells, refine_path
from petropath.geometry import segment_free_kernel

#: the fields of ``stats``: graph nodes expanded, whether the graph was searched and whether its
#: first guess held the path, whether the answer is proven optimal, the exact stage's region
#: (-1: too large, -2: not run), whether it swept, its expansions, its tests, whether it found a
#: shorter path
STATS = (
    "expanded", "graph_searched", "first_guess", "optimal",
    "exact_region", "exact_swept", "exact_expanded", "exact_tests", "exact_improved",
)  # fmt: skip


@njit(cache=True, nogil=True)
def direct(blocked, sx, sy, tx, ty):
    """The path of one free segment from start to goal (one point when they are the same
    cell), or an empty one when that segment is blocked."""
    if sx == tx and sy == ty:
        path = np.empty((1, 2), np.int64)
        path[0, 0], path[0, 1] = sx, sy
        return path
    if not segment_free_kernel(blocked, float(sx), float(sy), float(tx), float(ty)):
        return np.zeros((0, 2), np.int64)
    path = np.empty((2, 2), np.int64)
    path[0, 0], path[0, 1], path[1, 0], path[1, 1] = sx, sy, tx, ty
    return path


@njit(cache=True, nogil=True)
def finish(blocked, path, sx, sy, tx, ty, rounds, thin, window, max_tests, max_cands, exact_cells, swept_min, sight):
    """Refine ``path`` (empty: none found) and, unless it is one segment, prove it optimal or
    replace it by the optimum where the exact stage's region is small enough.

    When the region of the path as it is is small enough already, the exact stage alone returns
    the optimum, and the refinement is skipped: it would only have shrunk a region that is cheap
    to search (on the 49 x 49 Moving AI arena, 8 us a query instead of 16).
    Returns ``(path, length, stats)``."""
    stats = np.zeros(len(STATS), np.int64)
    stats[4] = -2
    n = -1  # the region of the path as it is, when counted
    if exact_cells > 0 and path.shape[0] > 2:
        n = region_size(blocked, sx, sy, tx, ty, _length(path), exact_cells + 1)
    if not 0 <= n <= exact_cells:
        path = refine_path(blocked, path, rounds, thin, window, max_tests, max_cands)
        n = -1  # refined: a smaller region, counted again
    optimal = path.shape[0] == 2 or (sx == tx and sy == ty)
    if not optimal and exact_cells > 0:
        path, optimal, ex = exact_stage(blocked, sx, sy, tx, ty, path, exact_cells, swept_min, sight, n)
        stats[4:9] = ex
    stats[3] = optimal
    return path, (_length(path) if path.shape[0] else np.inf), stats


@njit(cache=True, nogil=True)
def solve(
    blocked, cells, mask, indptr, indices, weights, ids, lm, swept, ws, explored,
    sx, sy, tx, ty, guess, rounds, thin, window, max_tests, max_cands, exact_cells, swept_min, sight,
):  # fmt: skip
    """The whole query on a corner graph: start and goal in free sight of each other, or the
    graph's shortest path (first among the paths shorter than ``guess``, then among all; the
    expanded corner cells marked in ``explored``), then :func:`finish`."""
    path = direct(blocked, sx, sy, tx, ty)
    if path.shape[0]:
        return finish(blocked, path, sx, sy, tx, ty, 0, thin, window, max_tests, max_cands, 0, swept_min, sight)
    expanded = 0
    first = False
    path = np.zeros((0, 2), np.int64)
    for bound in (guess, np.inf):
        path, _, n, closed = graph_query(
            blocked, cells, mask, indptr, indices, weights, ids, lm, swept, ws, sx, sy, tx, ty, bound
        )
        expanded += n
        mark_cells(explored, cells, closed)
        if path.shape[0]:
            first = bound < np.inf
            break
    path, length, stats = finish(
        blocked, path, sx, sy, tx, ty, rounds, thin, window, max_tests, max_cands, exact_cells, swept_min, sight
    )
    stats[0] = expanded
    stats[1] = True
    stats[2] = first
    return path, length, stats
