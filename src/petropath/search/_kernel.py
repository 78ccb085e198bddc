"""The one compiled best-first loop behind every grid planner.

It takes one :class:`~petropath.search.spec.SearchSpec` (built and validated by
:func:`~petropath.search.spec.make_spec`) and a query. A search *state* is an integer
``cell * n_headings + heading``: ``cell`` indexes the map padded with one ring of blocked cells
(so neighbour look-ups need no bounds checks); ``n_headings`` is 1, or 8 for the heading model,
where ``heading`` is the direction of the move that entered the cell.

What varies between planners is only the *successor model* (``spec.model``): one inline
function per model, all with the same signature ``(spec, mark, g, off, cell, cx, cy, heading,
par, gs, d, goal, gxp, gyp) -> (state, x, y, g, parent_is_grandparent)`` (state -1: no
successor in direction ``d``):

* plain: one cell per move, one state per cell, 8 or 4 directions;
* heading: states (cell, heading), only directions within the turn limit, a penalty per 45
  degrees of heading change, moves of one or more cells;
* stepped: one state per cell, moves of ``k`` cells (uniform or per cell, the "interval step");
  a long move is checked cell by cell and is cut short by an obstacle, by the goal, or where it
  crosses the goal's row, column or diagonal (so a straight run onto the goal always exists);
* jump: jump point search (JPS, Harabor and Grastien 2011, no corner cutting): successors are
  the next *jump points* along the pruned directions. Exact for the same 8-connected graph;
* any_angle: Lazy Theta* parents (Nash, Koenig and Tovey 2010): a successor takes its
  grandparent as parent, the straight segment between them assumed free and checked once, when
  the successor is expanded, falling back to its best closed grid neighbour.

Move costs: a unit move from u to v costs its length (1 or sqrt 2) times ``(cost[u] + cost[v]) / 2``
(``spec.cost``, multipliers >= 1; the factor is skipped on uniform maps); a k-cell move costs the
sum over its unit moves; turn penalties are added. Diagonal moves never cut a blocked corner.

Ties in f are broken towards larger g (deeper states), then by the heap's order, so results are
deterministic; with a consistent heuristic at weight 1, successors that keep the current f bypass
the heap through a stack (the most recent, deepest first). Search state lives in arrays made per
call, each touched only where the search goes (no per-call work proportional to the states of
the whole map beyond zeroed bytes); nothing is kept between calls.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from petropath.geometry import segment_free_kernel
from petropath.search._common import ST_EXPANSION_LIMIT, ST_NO_PATH, ST_SUCCESS, ST_TIMEOUT, now
from petropath.search._heap import heap_grow, heap_pop, heap_push
from petropath.search.heuristics import (
    H_CHEBYSHEV,
    H_DIRECTION_GUIDED,
    H_EUCLIDEAN,
    H_MANHATTAN,
    H_OCTILE,
    H_TABLE,
    H_ZERO,
)
from petropath.search.jump_bits import jump_straight_bits
from petropath.search.spec import MV_ANY_ANGLE, MV_HEADING, MV_JUMP, MV_PLAIN, MV_STEPPED

# Directions ordered by angle, 45 degrees apart, so a heading change is a circular index
# difference. y grows downwards (rows), as in images.
DIR_DX = np.array([1, 1, 0, -1, -1, -1, 0, 1], dtype=np.int64)
DIR_DY = np.array([0, 1, 1, 1, 0, -1, -1, -1], dtype=np.int64)
SQRT2 = 1.4142135623730951


@njit(cache=True, nogil=True, inline="always")
def _heuristic(hid, x, y, gx, gy):
    dx = abs(gx - x)
    dy = abs(gy - y)
    if hid == H_OCTILE:
        return max(dx, dy) + (SQRT2 - 1.0) * min(dx, dy)
    if hid == H_EUCLIDEAN:
        return np.sqrt(dx * dx + dy * dy)
    if hid == H_MANHATTAN:
        return float(dx + dy)
    if hid == H_CHEBYSHEV:
        return float(max(dx, dy))
    if hid == H_DIRECTION_GUIDED:
        return np.sqrt(float(dx) ** 3 + float(dy) ** 3)
    return 0.0


@njit(cache=True, nogil=True, inline="always")
def _table_bound(x, y, gx, gy, sx, sy, c_start):
    """Lower bound on the cost to the goal of a cell the reverse octile A* did not close.

    A reverse A* from the goal to the start with the (consistent) octile heuristic, ending with
    cost C = d(start), has closed every cell with d + octile-to-start < C; so an unclosed cell
    has d >= C - octile-to-start, and always d >= octile-to-goal (every move costs at least its
    length). Together with the exact d of the closed cells this is admissible and consistent
    (tested against an independent Dijkstra).
    """
    a = abs(x - gx)
    b = abs(y - gy)
    to_goal = max(a, b) + (SQRT2 - 1.0) * min(a, b)
    a = abs(x - sx)
    b = abs(y - sy)
    to_start = max(a, b) + (SQRT2 - 1.0) * min(a, b)
    return max(to_goal, c_start - to_start)


# ---------------------------------------------------------------- jump points
@njit(cache=True, nogil=True, inline="always")
def _jump(mark, jb, wp, cell, cx, cy, d, goal, gxp, gyp):
    """Jump from ``cell`` (padded (cx, cy)) in direction ``d``: (jump point, steps) or (-1, 0).

    Straight jumps scan 64 cells per step on the bit lines ``jb`` (:mod:`~petropath.search.jump_bits`:
    a cell is a jump point when it is the goal or has a *forced* neighbour, a free cell beside it
    whose twin beside the previous cell is blocked, since corners may not be cut). A diagonal
    step needs both orthogonal cells free; a cell reached diagonally is a jump point when it is
    the goal or when a straight scan from it along either component finds one.
    """
    dx = DIR_DX[d]
    dy = DIR_DY[d]
    if dx == 0 or dy == 0:
        return jump_straight_bits(jb, wp, cx, cy, dx, dy, gxp, gyp)
    x = cell
    px = cx
    py = cy
    steps = 0
    while True:
        if (mark[x + dx] & 1) or (mark[x + dy * wp] & 1):
            return -1, 0
        n = x + dy * wp + dx
        if mark[n] & 1:
            return -1, 0
        steps += 1
        px += dx
        py += dy
        if n == goal:
            return n, steps
        if (
            jump_straight_bits(jb, wp, px, py, dx, 0, gxp, gyp)[0] >= 0
            or jump_straight_bits(jb, wp, px, py, 0, dy, gxp, gyp)[0] >= 0
        ):
            return n, steps
        x = n


@njit(cache=True, nogil=True, inline="always")
def _jps_directions(cell, par, wp):
    """Bit mask of the directions to jump in from ``cell`` reached from ``par`` (-1: all 8).

    Arriving straight along d: d itself, the two perpendiculars and the two forward diagonals
    (the perpendiculars matter only beside an obstacle; the jump finds nothing otherwise).
    Arriving diagonally along d: d and its two axis components.
    """
    if par < 0:
        return 0xFF
    py = par // wp
    px = par - py * wp
    cy = cell // wp
    cx = cell - cy * wp
    ddx = (cx > px) - (cx < px)
    ddy = (cy > py) - (cy < py)
    d = 0
    for k in range(8):
        if DIR_DX[k] == ddx and DIR_DY[k] == ddy:
            d = k
    mask = (1 << d) | (1 << ((d + 1) & 7)) | (1 << ((d + 7) & 7))
    if d % 2 == 0:
        mask |= (1 << ((d + 2) & 7)) | (1 << ((d + 6) & 7))
    return mask


# ---------------------------------------------------------------- successor models
# One signature for all: (mark, jb, hc, g, cost, steps, off, wp, dir_stride, max_turn, tp, s, cell,
# cx, cy, heading, par, gs, goal, gxp, gyp, out_i, out_g) -> n. Each writes the successors of
# the expanded state s (cell, padded (cx, cy), entering heading or -1 when free, parent par,
# cost gs) into out_i[k] = (state, x, y, parent) and out_g[k] = cost, k < n <= 8, skipping
# blocked and closed states. `mark` per padded cell: bit 1 blocked, bit 2 closed (one state per
# cell); `hc` per cell, for the heading model: bit h closed with heading h. `cost` is the
# multiplier per padded cell or shape (1,) for a uniform map; `steps` the step, (1,) or per
# cell. One call per expansion, not per direction: the arrays it takes cost a reference-count
# update per call, measured at 2x the time of a plain search when paid per direction.


@njit(cache=True, nogil=True, inline="always")
def _unit_cost(cost, a, b, diagonal):
    """Cost of the unit move a -> b (padded cells): length x mean multiplier."""
    step = SQRT2 if diagonal else 1.0
    if cost.shape[0] == 1:
        return step
    return step * 0.5 * (cost[a] + cost[b])


@njit(cache=True, nogil=True, inline="always")
def _walk(mark, cost, steps, off, wp, cell, cx, cy, d, goal, gxp, gyp):
    """Walk up to the cell's step along d, every cell (and both corners of a diagonal) checked.

    Returns (end cell, cells walked, cost of the walk); 0 cells when the first is blocked.
    """
    step = steps[0] if steps.shape[0] == 1 else steps[cell]
    diagonal = d & 1
    o = off[d]
    j = 0
    c = cell
    w = 0.0
    while j < step:
        nc = c + o
        if mark[nc] & 1:
            break
        if diagonal and ((mark[c + DIR_DX[d]] | mark[c + DIR_DY[d] * wp]) & 1):
            break
        w += _unit_cost(cost, c, nc, diagonal)
        c = nc
        j += 1
        if c == goal:
            break
        if step > 1:
            ddx = gxp - (cx + j * DIR_DX[d])
            ddy = gyp - (cy + j * DIR_DY[d])
            # on the goal's row, column or a diagonal: stop unless already moving along it
            if (ddx == 0 or ddy == 0 or abs(ddx) == abs(ddy)) and ddx * DIR_DY[d] != ddy * DIR_DX[d]:
                break
    return c, j, w


@njit(cache=True, nogil=True, inline="always")
def _emit(out_i, out_g, n, state, x, y, parent, cost):
    out_i[n, 0] = state
    out_i[n, 1] = x
    out_i[n, 2] = y
    out_i[n, 3] = parent
    out_g[n] = cost
    return n + 1


@njit(cache=True, nogil=True, inline="always")
def _expand_plain(
    mark, jb, hc, g, cost, steps, off, wp, dir_stride, max_turn, tp, s, cell, cx, cy, heading, par, gs, goal, gxp, gyp,
    out_i, out_g,
):  # fmt: skip
    """One cell in each of the 8 (or 4) directions; one state per cell."""
    n = 0
    for d in range(0, 8, dir_stride):
        c = cell + off[d]
        if mark[c] & 3:  # one byte says blocked or closed
            continue
        diagonal = d & 1
        if diagonal and ((mark[cell + DIR_DX[d]] | mark[cell + DIR_DY[d] * wp]) & 1):
            continue
        n = _emit(out_i, out_g, n, c, cx + DIR_DX[d], cy + DIR_DY[d], s, gs + _unit_cost(cost, cell, c, diagonal))
    return n


@njit(cache=True, nogil=True, inline="always")
def _expand_stepped(
    mark, jb, hc, g, cost, steps, off, wp, dir_stride, max_turn, tp, s, cell, cx, cy, heading, par, gs, goal, gxp, gyp,
    out_i, out_g,
):  # fmt: skip
    """A move of up to ``step`` cells in each direction; one state per cell."""
    n = 0
    for d in range(0, 8, dir_stride):
        c, j, w = _walk(mark, cost, steps, off, wp, cell, cx, cy, d, goal, gxp, gyp)
        if j == 0 or mark[c] & 2:
            continue
        n = _emit(out_i, out_g, n, c, cx + j * DIR_DX[d], cy + j * DIR_DY[d], s, gs + w)
    return n


@njit(cache=True, nogil=True, inline="always")
def _expand_heading(
    mark, jb, hc, g, cost, steps, off, wp, dir_stride, max_turn, tp, s, cell, cx, cy, heading, par, gs, goal, gxp, gyp,
    out_i, out_g,
):  # fmt: skip
    """Moves of up to ``step`` cells into states (end cell, direction), only directions within
    ``max_turn`` (45-degree units) of ``heading`` (all when -1), plus ``tp`` per 45 degrees."""
    if heading < 0:
        n_dirs = 8
        d0 = 0
    else:
        # a cone around the heading
        n_dirs = min(8, 2 * max_turn + 1)
        d0 = heading - min(max_turn, 4)
    n = 0
    for k in range(n_dirs):
        d = (d0 + k) & 7
        if d & 1 and dir_stride == 2:
            continue
        c, j, w = _walk(mark, cost, steps, off, wp, cell, cx, cy, d, goal, gxp, gyp)
        if j == 0 or (hc[c] >> d) & 1:
            continue
        turn = 0
        if heading >= 0:
            turn = abs(d - heading)
            if turn > 4:
                turn = 8 - turn
        n = _emit(out_i, out_g, n, (c << 3) + d, cx + j * DIR_DX[d], cy + j * DIR_DY[d], s, gs + w + tp * turn)
    return n


@njit(cache=True, nogil=True, inline="always")
def _expand_jump(
    mark, jb, hc, g, cost, steps, off, wp, dir_stride, max_turn, tp, s, cell, cx, cy, heading, par, gs, goal, gxp, gyp,
    out_i, out_g,
):  # fmt: skip
    """The next jump point along each direction the arrival from ``par`` leaves (JPS pruning)."""
    dmask = _jps_directions(cell, par, wp)
    n = 0
    for d in range(8):
        if not (dmask >> d) & 1:
            continue
        c, j = _jump(mark, jb, wp, cell, cx, cy, d, goal, gxp, gyp)
        if c < 0 or mark[c] & 2:
            continue
        n = _emit(out_i, out_g, n, c, cx + j * DIR_DX[d], cy + j * DIR_DY[d], s, gs + j * (SQRT2 if d & 1 else 1.0))
    return n


@njit(cache=True, nogil=True, inline="always")
def _expand(
    model, mark, jb, hc, g, cost, steps, off, wp, dir_stride, max_turn, tp, s, cell, cx, cy, heading, par, gs, goal,
    gxp, gyp, out_i, out_g,
):  # fmt: skip
    """Dispatch on the move model (a loop invariant: the branch predictor takes it for free).
    Plain and any-angle moves never come here: the loop relaxes them itself."""
    if model == MV_PLAIN:
        return _expand_plain(
            mark, jb, hc, g, cost, steps, off, wp, dir_stride, max_turn, tp, s, cell, cx, cy, heading, par, gs, goal,
            gxp, gyp, out_i, out_g,
        )  # fmt: skip
    if model == MV_HEADING:
        return _expand_heading(
            mark, jb, hc, g, cost, steps, off, wp, dir_stride, max_turn, tp, s, cell, cx, cy, heading, par, gs, goal,
            gxp, gyp, out_i, out_g,
        )  # fmt: skip
    if model == MV_STEPPED:
        return _expand_stepped(
            mark, jb, hc, g, cost, steps, off, wp, dir_stride, max_turn, tp, s, cell, cx, cy, heading, par, gs, goal,
            gxp, gyp, out_i, out_g,
        )  # fmt: skip
    return _expand_jump(
        mark, jb, hc, g, cost, steps, off, wp, dir_stride, max_turn, tp, s, cell, cx, cy, heading, par, gs, goal,
        gxp, gyp, out_i, out_g,
    )  # fmt: skip


@njit(cache=True, nogil=True, inline="always")
def _f_value(octile, table, hid, w_h, h_table, h_valid, c, x, y, gxp, gyp, sx, sy, h_start, ng):
    """f = g + w h of a successor in padded cell ``c`` at padded (x, y)."""
    if octile:
        ddx = abs(gxp - x)
        ddy = abs(gyp - y)
        return ng + (max(ddx, ddy) + (SQRT2 - 1.0) * min(ddx, ddy))
    if table:
        # not closed by the reverse search: see _table_bound
        hv = h_table[c] if h_valid[c] & 2 else _table_bound(x, y, gxp, gyp, sx + 1, sy + 1, h_start)
        return ng + w_h * hv
    return ng + w_h * _heuristic(hid, x, y, gxp, gyp)


@njit(cache=True, nogil=True, inline="always")
def _lazy_parent_check(blocked, mark, g, parent, off, s, cx, cy):
    """Lazy Theta*: check the assumed line of sight from s's parent; if it is blocked, take the
    best closed grid neighbour as parent instead."""
    wp = blocked.shape[1]
    p = parent[s]
    py = p // wp
    if segment_free_kernel(blocked, float(p - py * wp), float(py), float(cx), float(cy)):
        return
    best = np.inf
    bp = -1
    for e in range(8):
        nb = s - off[e]
        if (mark[nb] & 3) != 2:  # closed and not blocked
            continue
        if e & 1 and ((mark[nb + DIR_DX[e]] | mark[nb + DIR_DY[e] * wp]) & 1):
            continue
        cand = g[nb] + (SQRT2 if e & 1 else 1.0)
        if cand < best:
            best = cand
            bp = nb
    g[s] = best
    parent[s] = bp


# ---------------------------------------------------------------- the loop
@njit(cache=True, nogil=True, inline="always")
def _unmark(mark, hc, nh, cell):
    if nh == 1:
        mark[cell] &= 1  # keep the blocked bit
    else:
        hc[cell] = 0


@njit(cache=True, nogil=True)
def _clear(mark, hc, nh, hshift, closed, n_closed, hs, n_heap, stk, n_stk, s, s0):
    """Restore the scratch arrays after a search: every state it marked is closed (its cell in
    ``closed``), still in the heap or the stack, or the last one popped (``s``; ``s0`` when none
    was). One state per cell: the closed and g-set bits of ``mark``; with headings, ``hc``."""
    for i in range(n_closed):
        _unmark(mark, hc, nh, closed[i])
    for i in range(n_heap):
        _unmark(mark, hc, nh, hs[i] >> hshift)
    for i in range(n_stk):
        _unmark(mark, hc, nh, stk[i] >> hshift)
    _unmark(mark, hc, nh, s >> hshift)
    _unmark(mark, hc, nh, s0 >> hshift)


def new_scratch(padded_blocked: np.ndarray, n_headings: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Fresh scratch arrays for :func:`grid_search` (see there) on a map (``GridMap.padded_blocked``
    or a spec's ``blocked``) with ``n_headings`` states per cell: ``mark`` is also the scratch of
    the ``grid_distance`` heuristic's reverse search (:func:`petropath.search.field.reverse_table`)."""
    mark = padded_blocked.ravel().astype(np.uint8)
    hc = np.zeros(mark.shape[0] if n_headings == 8 else 1, dtype=np.uint16)
    return mark, hc


def explored_mask(shape: tuple[int, int], cells: np.ndarray) -> np.ndarray:
    """The (H, W) bool mask of the padded cells ``cells`` (:func:`grid_search`'s ``explored``):
    numpy's zeros are the operating system's zero pages until written, so only the pages of
    explored cells cost anything on a huge map."""
    h, w = shape
    out = np.zeros(shape, dtype=bool)
    c = cells.astype(np.int64)
    y = c // (w + 2)
    out[y - 1, c - y * (w + 2) - 1] = True
    return out


@njit(cache=True, nogil=True)
def grid_search(spec, sx, sy, gx, gy, mark, hc):
    """Best-first search from (sx, sy) to (gx, gy) (unpadded cells) as ``spec`` describes it.

    ``mark`` (uint8, one per padded cell) and ``hc`` (uint16, one per padded cell with 8
    headings, else any) are the caller's scratch arrays, :func:`new_scratch`: ``mark`` equal to
    ``spec.blocked`` raveled, ``hc`` all zero. The search leaves them so again (it clears what it
    touched), so the next query reuses them: nothing the size of the map is allocated or
    cleared per query (a query across 2 cells of a 8192 x 8192 map spent 0.1-0.25 s copying the
    map and clearing its explored mask).

    Returns ``(status, path_xy, cost, expanded, explored)``: ``status`` a code of
    :mod:`petropath.search._common`, ``path_xy`` an (N, 2) int64 array of unpadded (x, y)
    vertices from start to goal (empty unless success), ``cost`` the g-value of the goal state,
    ``expanded`` the number of states expanded, ``explored`` the padded cells of the expanded
    states in expansion order (int32; the goal last when reached; a cell repeats when several
    of its headings were expanded): :func:`explored_mask` makes the (H, W) mask.
    """
    # the hot loop takes the spec's fields as plain arguments: reading array fields of a record
    # inside it would cost a reference-count update each time
    return _search(
        spec.blocked, spec.jump_bits, spec.cost, spec.steps, spec.h_table, spec.h_valid, spec.model, spec.dir_stride,
        spec.n_headings, spec.max_turn_steps, spec.turn_penalty, spec.heuristic_id, spec.heuristic_weight,
        spec.start_heading, spec.max_expansions, spec.time_limit_s, spec.cost_bound, sx, sy, gx, gy, mark, hc,
    )  # fmt: skip


@njit(cache=True, nogil=True, error_model="numpy")
def _search(
    blocked, jb, cost, steps, h_table, h_valid, model, dir_stride, nh, max_turn_steps, turn_penalty,
    hid, w_h, sh, max_exp, t_limit, bound, sx, sy, gx, gy, mark, hc,
):  # fmt: skip
    """The loop of :func:`grid_search`, on the spec's fields."""
    hp, wp = blocked.shape
    n_cells = hp * wp
    n_states = n_cells * nh
    hshift = 3 if nh == 8 else 0
    # mark: per padded cell, bit 1 blocked, bit 2 closed, bit 4 g and parent set (one state
    # per cell). With headings, hc holds per cell one bit per heading: closed (low byte) and
    # g set (high byte). g and parent are never initialised: the bits say which entries are
    # valid. Every state whose bits get set is closed (in `closed`), in the heap or the stack
    # at the end, or the last one popped: clearing those restores both arrays.
    g = np.empty(n_states)
    # int32 halves the memory traffic of the hottest writes (make_spec refuses maps beyond it)
    parent = np.empty(n_states, dtype=np.int32)
    off = np.empty(8, dtype=np.int64)
    for d in range(8):
        off[d] = DIR_DY[d] * wp + DIR_DX[d]
    ccap = 1024
    closed = np.empty(ccap, dtype=np.int32)
    n_closed = 0
    out_i = np.empty((8, 4), dtype=np.int64)
    out_g = np.empty(8)
    cap = 1024
    hk = np.empty(2 * cap)
    hs = np.empty(cap, dtype=np.int32)
    n_heap = 0
    octile = hid == H_OCTILE and w_h == 1.0
    table = hid == H_TABLE
    any_angle = model == MV_ANY_ANGLE
    # A successor whose f equals the f just popped is the best open state there is (f never
    # drops below it with a consistent heuristic), so it skips the heap: a LIFO stack takes it
    # and is always emptied first. Best-first order is kept exactly, and in open floor most
    # moves keep f (octile is exact there), so most heap operations vanish. Only for consistent
    # heuristics at weight 1 (every move costs at least the octile distance it spans: cost
    # multipliers are >= 1, turn penalties >= 0) and not for Theta*, whose parents depend on order.
    consistent = hid in (H_ZERO, H_OCTILE, H_EUCLIDEAN, H_CHEBYSHEV, H_TABLE) or (
        hid == H_MANHATTAN and dir_stride == 2
    )
    use_stack = w_h == 1.0 and consistent and not any_angle
    scap = 1024
    stk = np.empty(scap, dtype=np.int32)
    n_stk = 0
    f_cur = -np.inf

    start = (sy + 1) * wp + (sx + 1)
    goal = (gy + 1) * wp + (gx + 1)
    gxp = gx + 1
    gyp = gy + 1
    s0 = start * nh + (sh if (nh > 1 and sh >= 0) else 0)
    g[s0] = 0.0
    parent[s0] = -1
    if nh == 1:
        mark[s0] |= 4
    else:
        hc[start] |= np.uint16(1 << (8 + (s0 & 7)))
    h_start = h_table[start] if table else _heuristic(hid, sx + 1, sy + 1, gxp, gyp)
    if w_h * h_start < bound:  # else nothing beats the bound: no path
        heap_push(hk, hs, n_heap, w_h * h_start, 0.0, s0)
        n_heap += 1

    t_start = now() if t_limit > 0 else 0.0
    expanded = 0
    status = ST_NO_PATH
    found = -1
    s = s0
    # The heap and stack only grow between expansions, in this outer loop, so the hot inner loop
    # never rebinds its arrays (rebinding there costs refcounting and blocks optimisation).
    grow = True
    while grow:
        grow = False
        if n_heap + 8 > cap:
            hk, hs, cap = heap_grow(hk, hs, n_heap)
        if n_stk + 8 > scap:
            scap *= 2
            stk2 = np.empty(scap, dtype=np.int32)
            stk2[:n_stk] = stk[:n_stk]
            stk = stk2
        if n_closed + 1 > ccap:
            ccap *= 2
            closed2 = np.empty(ccap, dtype=np.int32)
            closed2[:n_closed] = closed[:n_closed]
            closed = closed2
        while n_heap > 0 or n_stk > 0:
            if n_heap + 8 > cap or n_stk + 8 > scap or n_closed + 1 > ccap:
                grow = True
                break
            if n_stk > 0:
                n_stk -= 1
                s = stk[n_stk]
            else:
                f_cur = hk[0]
                s = heap_pop(hk, hs, n_heap)
                n_heap -= 1
            cell = s >> hshift
            heading = s - (cell << hshift)
            if nh == 1:
                if mark[s] & 2:
                    continue
            elif (hc[cell] >> heading) & 1:
                continue
            cy = cell // wp
            cx = cell - cy * wp
            if any_angle and parent[s] >= 0:
                _lazy_parent_check(blocked, mark, g, parent, off, s, cx, cy)
            if cell == goal:
                closed[n_closed] = cell
                n_closed += 1
                found = s
                status = ST_SUCCESS
                break
            if max_exp > 0 and expanded >= max_exp:
                status = ST_EXPANSION_LIMIT
                break
            if t_limit > 0 and (expanded & 1023) == 1023 and now() - t_start > t_limit:
                status = ST_TIMEOUT
                break
            if nh == 1:
                mark[s] |= 2
            else:
                hc[cell] |= np.uint16(1 << heading)
            closed[n_closed] = cell
            n_closed += 1
            expanded += 1
            gs = g[s]
            free_heading = nh == 1 or (s == s0 and sh < 0)
            if model == MV_PLAIN or any_angle:
                # plain moves, the hottest case, relax their successors straight away: the buffers
                # of the other models cost plain A* 1.3-1.7x its time (measured A/B). Lazy Theta*
                # moves are the same plus the shortcut through the grandparent (par >= 0 only
                # for it), its line of sight checked when the successor is expanded.
                par = parent[s] if any_angle else -1
                if par >= 0:
                    ppy = par // wp
                    ppx = par - ppy * wp
                    gpar = g[par]
                for d in range(0, 8, dir_stride):
                    ns = cell + off[d]
                    if mark[ns] & 3:  # one byte says blocked or closed
                        continue
                    diagonal = d & 1
                    if diagonal and ((mark[cell + DIR_DX[d]] | mark[cell + DIR_DY[d] * wp]) & 1):
                        continue
                    ng = gs + _unit_cost(cost, cell, ns, diagonal)
                    via = s
                    if par >= 0:
                        ddx = float(cx + DIR_DX[d] - ppx)
                        ddy = float(cy + DIR_DY[d] - ppy)
                        cand = gpar + np.sqrt(ddx * ddx + ddy * ddy)
                        if cand < ng:
                            ng = cand
                            via = par
                    if (mark[ns] & 4) and ng >= g[ns]:
                        continue
                    f = _f_value(octile, table, hid, w_h, h_table, h_valid, ns, cx + DIR_DX[d], cy + DIR_DY[d],
                                 gxp, gyp, sx, sy, h_start, ng)  # fmt: skip
                    if f >= bound:
                        continue
                    g[ns] = ng
                    parent[ns] = via
                    mark[ns] |= 4
                    if use_stack and f <= f_cur:
                        stk[n_stk] = ns
                        n_stk += 1
                    else:
                        heap_push(hk, hs, n_heap, f, ng, ns)
                        n_heap += 1
                continue
            par = parent[s] if model == MV_JUMP else -1  # the jump model prunes by the parent
            n_out = _expand(
                model, mark, jb, hc, g, cost, steps, off, wp, dir_stride, max_turn_steps, turn_penalty, s, cell, cx, cy,
                -1 if free_heading else heading, par, gs, goal, gxp, gyp, out_i, out_g,
            )  # fmt: skip
            for k in range(n_out):
                ns = out_i[k, 0]
                x = out_i[k, 1]
                y = out_i[k, 2]
                ng = out_g[k]
                seen = (mark[ns] & 4) if nh == 1 else ((hc[ns >> 3] >> (8 + (ns & 7))) & 1)
                if seen and ng >= g[ns]:
                    continue
                c = ns >> hshift
                f = _f_value(octile, table, hid, w_h, h_table, h_valid, c, x, y, gxp, gyp, sx, sy, h_start, ng)
                if f >= bound:
                    continue  # cannot beat the cost bound the caller already has
                g[ns] = ng
                parent[ns] = out_i[k, 3]
                if nh == 1:
                    mark[ns] |= 4
                else:
                    hc[ns >> 3] |= np.uint16(1 << (8 + (ns & 7)))
                if use_stack and f <= f_cur:
                    stk[n_stk] = ns
                    n_stk += 1
                else:
                    heap_push(hk, hs, n_heap, f, ng, ns)
                    n_heap += 1

    _clear(mark, hc, nh, hshift, closed, n_closed, hs, n_heap, stk, n_stk, s, s0)
    explored = closed[:n_closed].copy()
    if status != ST_SUCCESS:
        return status, np.empty((0, 2), dtype=np.int64), np.inf, expanded, explored
    n = 0
    st = found
    while st >= 0:
        n += 1
        st = parent[st]
    path = np.empty((n, 2), dtype=np.int64)
    st = found
    i = n - 1
    while st >= 0:
        c = st >> hshift
        y = c // wp
        path[i, 0] = c - y * wp - 1
        path[i, 1] = y - 1
        i -= 1
        st = parent[st]
    return status, path, g[found], expanded, explored
