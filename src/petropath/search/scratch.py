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
from petropath.search.spec import SearchSpec

__all__ = ["scratch"]


@contextmanager
def scratch(grid: GridMap, spec: SearchSpec) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """``(mark, hc)`` for one :func:`~petropath.search._kernel.grid_search` on ``spec`` (built
    for ``grid``), from the map's pool; back to the pool after a clean return. A query that
    raised may have left marks, so its pair is dropped (list pop and append are atomic: threads
    need no lock)."""
    pool = grid.derived(f"search.scratch/{spec.n_headings}", lambda g: [])
    try:
        pair = pool.pop()
    except IndexError:
        pair = k.new_scratch(spec)
    yield pair
    pool.append(pair)
