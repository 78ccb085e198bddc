"""Scratch arrays of the search kernel, kept on the map between queries.

:func:`petropath.search._kernel.grid_search` marks the states it touches in two arrays of the
padded map's size and clears exactly those marks before it returns. A pool per map (and per
state model: one state per cell, or eight headings) hands each concurrent query its own pair
and takes it back afterwards, so a query costs what it explores, not what the map holds (a
query across two cells of a 8192 x 8192 map spent 0.1-0.25 s copying the map and clearing a
mask before).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np

from petropath.maps.grid import GridMap
from petropath.search import _kernel as k

__all__ = ["scratch", "MAX_POOLED"]

#: scratch pairs a map keeps per state model (1 or 8 headings) between queries
MAX_POOLED = 4


@contextmanager
def scratch(grid: GridMap, n_headings: int = 1) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """``(mark, hc)`` for one :func:`~petropath.search._kernel.grid_search` with ``n_headings``
    states per cell on ``grid`` (or, ``mark`` alone, one reverse search of the ``grid_distance``
    heuristic), from the map's pool; back to the pool after a clean return, left as it was
    taken (the searches clear what they marked). A query that raised may have left marks, so its
    pair is dropped (list pop and append are atomic: threads need no lock).

    The pool keeps up to :data:`MAX_POOLED` pairs for the map's lifetime (about one byte a cell,
    three with headings, each); more queries at once on one map take fresh pairs beyond that and
    drop them after (a burst of 8 threads on a 4000 x 4000 map kept 275 MB before the cap)."""
    pool = grid.derived(f"search.scratch/{n_headings}", lambda g: [])
    try:
        pair = pool.pop()
    except IndexError:
        pair = k.new_scratch(grid.padded_blocked, n_headings)
    yield pair
    if len(pool) < MAX_POOLED:
        pool.append(pair)
