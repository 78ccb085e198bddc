"""Distance fields: exact shortest move costs from one cell to every cell of a grid map.

The same moves as the grid planners (8-connected without cutting a blocked corner, or
4-connected) and the same cost model: a unit move from cell u to cell v costs its length in
cells (1 straight, sqrt 2 diagonal) times ``(cost[u] + cost[v]) / 2``, ``cost`` being the map's
multipliers (:attr:`petropath.GridMap.cost`, all ones without a cost layer). Moves are
symmetric, so the field *from* a cell is also the field *to* it.

Used by the ``grid_distance`` heuristic (a reverse search from the goal that stops at the start,
:func:`reverse_table`) and by anything that needs many costs from one place at once (a mission's
travel-time matrix: one field per stop gives a whole row).
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from numba import njit

from petropath.errors import InvalidParameter, InvalidQuery
from petropath.maps.grid import Cell, GridMap, cell_in
from petropath.search._common import now
from petropath.search._heap import heap_grow, heap_pop, heap_push

__all__ = ["distance_field", "field_path", "reverse_table", "clear_table", "padded_index"]

SQRT2 = 1.4142135623730951
# directions ordered by angle (as the grid kernel): even = axis, odd = diagonal
_DX = np.array([1, 1, 0, -1, -1, -1, 0, 1], dtype=np.int64)
_DY = np.array([0, 1, 1, 1, 0, -1, -1, -1], dtype=np.int64)
_NO_STOPS = np.empty(0, dtype=np.int64)


@njit(cache=True, nogil=True, error_model="numpy")
def _settle(blocked, cost, src, dir_stride, target, stops, max_settled, t_limit, mark):  # pragma: no cover
    """Dijkstra from padded cell ``src`` (or A* towards ``target`` with the octile heuristic).

    ``blocked`` uint8 (H+2, W+2) with a blocked ring; ``cost`` float64 of the same shape, or
    shape (1, 1) for a uniform map. Stops when the heap is empty, when ``target`` (>= 0) is
    settled, when every cell of ``stops`` (padded indices, unique, free) is settled, or at a
    limit: ``max_settled`` cells settled or ``t_limit`` seconds spent (0: none).

    ``mark`` (uint8 per padded cell, equal to ``blocked`` raveled: :func:`petropath.search.
    _kernel.new_scratch`) is written in place; :func:`clear_table` with ``touched`` restores it.

    Returns ``(g, par, mark, settled, stopped, limited, touched)`` per padded cell: ``mark & 2``
    says the cell was settled (closed), and then ``g`` is its exact cost and ``par`` its
    predecessor (-1 for ``src``); other entries are garbage (nothing is initialised per cell
    but ``mark``). ``touched`` lists the cells whose ``g`` was set (int32; the stops are marked
    too).
    ``settled`` counts the settled cells; ``stopped`` is True when a stop rule ended the search
    before the heap ran empty (else every unsettled cell is unreachable); ``limited`` is 1 when
    the time limit ended it, 2 when ``max_settled`` did (0 otherwise).
    """
    hp, wp = blocked.shape
    n = hp * wp
    uniform = cost.shape[0] == 1
    costf = cost.ravel()
    # per cell: bit 1 blocked, bit 2 settled, bit 4 g set, bit 8 a stop not yet settled
    g = np.empty(n)
    par = np.empty(n, dtype=np.int64)
    n_left = 0
    for i in range(stops.shape[0]):
        if (mark[stops[i]] & 9) == 0:
            mark[stops[i]] |= 8
            n_left += 1
    watch = stops.shape[0] > 0
    off = np.empty(8, dtype=np.int64)
    for d in range(8):
        off[d] = _DY[d] * wp + _DX[d]
    ty = target // wp
    tx = target - ty * wp
    cap = 1024
    hk = np.empty(2 * cap)
    hs = np.empty(cap, dtype=np.int32)
    tcap = 1024
    touched = np.empty(tcap, dtype=np.int32)
    touched[0] = src
    n_touched = 1
    g[src] = 0.0
    par[src] = -1
    mark[src] |= 4
    h0 = 0.0
    if target >= 0:
        sy = src // wp
        a = abs(src - sy * wp - tx)
        b = abs(sy - ty)
        h0 = max(a, b) + (SQRT2 - 1.0) * min(a, b)
    heap_push(hk, hs, 0, h0, 0.0, src)
    n_heap = 1
    settled = 0
    done = False
    limited = 0
    t_start = now() if t_limit > 0 else 0.0
    while not done and n_heap > 0:
        if n_heap + 8 > cap:
            hk, hs, cap = heap_grow(hk, hs, n_heap)
        if n_touched + 8 > tcap:
            tcap *= 2
            t2 = np.empty(tcap, dtype=np.int32)
            t2[:n_touched] = touched[:n_touched]
            touched = t2
        while n_heap > 0 and n_heap + 8 <= cap and n_touched + 8 <= tcap:
            s = heap_pop(hk, hs, n_heap)
            n_heap -= 1
            if mark[s] & 2:
                continue
            if max_settled > 0 and settled >= max_settled:
                limited = 2
            elif t_limit > 0 and (settled & 1023) == 1023 and now() - t_start > t_limit:
                limited = 1
            if limited:
                done = True
                break
            mark[s] |= 2
            gs = g[s]
            settled += 1
            if s == target:
                done = True
                break
            if mark[s] & 8:
                n_left -= 1
                if n_left == 0 and watch:
                    done = True
                    break
            cs = 0.0 if uniform else costf[s]
            for d in range(0, 8, dir_stride):
                c = s + off[d]
                if mark[c] & 3:
                    continue
                diagonal = d & 1
                if diagonal and ((mark[s + _DX[d]] | mark[s + _DY[d] * wp]) & 1):
                    continue
                step = SQRT2 if diagonal else 1.0
                ng = gs + (step if uniform else step * 0.5 * (cs + costf[c]))
                if (mark[c] & 4) == 0 or ng < g[c]:
                    if (mark[c] & 4) == 0:
                        touched[n_touched] = c
                        n_touched += 1
                    g[c] = ng
                    par[c] = s
                    mark[c] |= 4
                    f = ng
                    if target >= 0:
                        cy = c // wp
                        a = abs(c - cy * wp - tx)
                        b = abs(cy - ty)
                        f = ng + (max(a, b) + (SQRT2 - 1.0) * min(a, b))
                    heap_push(hk, hs, n_heap, f, ng, c)
                    n_heap += 1
    return g, par, mark, settled, done, limited, touched[:n_touched].copy()


@njit(cache=True, nogil=True)
def clear_table(mark, touched):  # pragma: no cover - compiled
    """Restore the scratch ``mark`` that :func:`reverse_table` wrote: every bit but blocked off
    on the cells it touched (``touched``, its last value). A search with stops marks them too;
    only :func:`distance_field` has stops, and it writes into a fresh copy."""
    for i in range(touched.shape[0]):
        mark[touched[i]] &= 1


@njit(cache=True, nogil=True)
def _unpad(g, par, mark, h, w, unsettled):  # pragma: no cover - compiled
    """(H, W) costs (``unsettled`` where not settled) and parents (unpadded flat index
    y * W + x; -1 at the source, -2 where not settled)."""
    wp = w + 2
    dist = np.empty((h, w))
    parent = np.empty((h, w), dtype=np.int64)
    for y in range(h):
        for x in range(w):
            i = (y + 1) * wp + x + 1
            if mark[i] & 2:
                dist[y, x] = g[i]
                p = par[i]
                if p < 0:
                    parent[y, x] = -1
                else:
                    py = p // wp
                    parent[y, x] = (py - 1) * w + (p - py * wp - 1)
            else:
                dist[y, x] = np.inf if mark[i] & 1 else unsettled
                parent[y, x] = -2
    return dist, parent


@njit(cache=True, nogil=True)
def _chain(parent, tx, ty):  # pragma: no cover - compiled
    h, w = parent.shape
    if parent[ty, tx] == -2:
        return np.empty((0, 2), dtype=np.int64)
    n = 1
    i = ty * w + tx
    while parent[i // w, i % w] >= 0:
        i = parent[i // w, i % w]
        n += 1
    out = np.empty((n, 2), dtype=np.int64)
    i = ty * w + tx
    for k in range(n - 1, -1, -1):
        out[k, 0] = i % w
        out[k, 1] = i // w
        i = parent[i // w, i % w]
    return out


def padded_index(grid: GridMap, cell: Cell) -> int:
    """The index of cell ``(x, y)`` in the padded, flattened layout of the compiled kernels."""
    return (cell[1] + 1) * (grid.width + 2) + cell[0] + 1


def _cost_array(grid: GridMap) -> np.ndarray:
    return grid.padded_cost if grid.has_cost else np.ones((1, 1))


def _check_connectivity(connectivity: int) -> int:
    if isinstance(connectivity, bool) or connectivity not in (4, 8):
        raise InvalidParameter(f"connectivity must be 4 or 8, got {connectivity!r}")
    return 1 if connectivity == 8 else 2


def distance_field(
    grid: GridMap,
    source: Cell,
    *,
    connectivity: int = 8,
    targets: Iterable[Cell] | None = None,
    return_parents: bool = False,
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Exact shortest move costs from ``source`` to every cell (one compiled Dijkstra).

    Parameters
    ----------
    grid : GridMap
        The map; its cost layer (if any) weights every move.
    source : (int, int)
        ``(x, y)`` cell the costs are measured from; must be free.
    connectivity : {8, 4}
        8: axis and diagonal moves, a diagonal never cutting a blocked corner (as every grid
        planner); 4: axis moves only.
    targets : iterable of (x, y), optional
        Free cells; stop as soon as every one of them is settled (their costs are then exact).
        Cells the search did not settle before that are ``nan`` (not computed), not ``inf``.
        Without ``targets`` every reachable cell is settled.
    return_parents : bool
        Also return the shortest-path tree, for :func:`field_path`.

    Returns
    -------
    dist : ndarray of float64, shape (H, W), indexed ``[y, x]``
        Cost of the cheapest path from ``source``, in cells x cost multiplier (the length in
        cells on a map without a cost layer; times ``grid.resolution_m`` for metres-equivalent):
        0 at ``source``, ``inf`` for blocked and unreachable cells, ``nan`` for cells not
        settled before the last of ``targets``.
    parents : ndarray of int64, shape (H, W), only with ``return_parents``
        Predecessor of each cell on its cheapest path from ``source`` as a flat index
        ``y * W + x``; -1 at ``source``, -2 where ``dist`` is not finite.

    Raises
    ------
    InvalidQuery
        ``source`` or a target outside the map or blocked.
    InvalidParameter
        ``connectivity`` not 4 or 8.
    """
    stride = _check_connectivity(connectivity)
    source = grid.check_cell(source, "source", error=InvalidQuery)
    if targets is None:
        stops = np.empty(0, dtype=np.int64)
    else:
        cells = [grid.check_cell(t, "target", error=InvalidQuery) for t in targets]
        stops = np.unique(np.array([padded_index(grid, c) for c in cells], dtype=np.int64))
    fresh = grid.padded_blocked.ravel().copy()  # a whole field is map-sized anyway: a fresh mark
    g, par, mark, _, stopped, _, _ = _settle(
        grid.padded_blocked, _cost_array(grid), padded_index(grid, source), stride, -1, stops, 0, 0.0, fresh
    )
    # an unsettled cell is unreachable unless a stop rule ended the search first
    dist, parent = _unpad(g, par, mark, grid.height, grid.width, np.nan if stopped else np.inf)
    return (dist, parent) if return_parents else dist


def field_path(parents: np.ndarray, target: Cell) -> np.ndarray:
    """The cheapest path from a field's source to ``target``, from :func:`distance_field`'s parents.

    Returns an (N, 2) int64 array of ``(x, y)`` cells, source first and ``target`` last, each
    step a legal unit move; empty when ``target`` was not reached (or not settled).
    """
    parents = np.asarray(parents)
    tx, ty = cell_in(target, parents.shape, "target", InvalidQuery)  # (1.7, 2.9) was read as (1, 2)
    return _chain(parents, tx, ty)


def reverse_table(
    grid: GridMap,
    goal: Cell,
    start: Cell,
    connectivity: int = 8,
    *,
    max_settled: int = 0,
    time_limit_s: float = 0.0,
    mark: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, int, bool, int, np.ndarray]:
    """The heuristic table of ``grid_distance``: exact costs *to* ``goal`` of the cells that a
    reverse octile A* from ``goal`` closes before it reaches ``start`` (moves are symmetric).

    Returns ``(table, valid, settled, reached, limited)`` in the kernel's padded layout:
    ``table`` float64 per padded cell, meaningful where ``valid & 2`` (uint8 per padded cell);
    ``settled`` the number of closed cells; ``reached`` False when ``start`` cannot reach
    ``goal`` (then no forward search is needed; meaningful only when ``limited`` is 0);
    ``limited`` 1 when ``time_limit_s`` ended the search first, 2 when ``max_settled`` did (0:
    no limit). The kernel bounds the other cells (``_kernel._table_bound``), which keeps the
    heuristic admissible and consistent.

    ``mark``: the scratch array to write ``valid`` into (:func:`petropath.search.scratch.
    scratch`'s, equal to the padded map raveled; default a fresh copy of the map). Give it back
    clean with :func:`clear_table` ``(mark, touched)`` once the forward search is done:
    ``touched`` (the last value returned) lists the cells written, so nothing is filled or
    cleared per cell of the map and a short query stays cheap on a large one.
    """
    stride = _check_connectivity(connectivity)
    s = padded_index(grid, start)
    if mark is None:
        mark = grid.padded_blocked.ravel().copy()
    g, _, mark, settled, _, limited, touched = _settle(
        grid.padded_blocked, _cost_array(grid), padded_index(grid, goal), stride, s, _NO_STOPS,
        max_settled, time_limit_s, mark,
    )  # fmt: skip
    return g, mark, int(settled), bool(mark[s] & 2), int(limited), touched
