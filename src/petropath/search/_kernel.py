"""The one compiled best-first loop behind every grid planner.

A search *state* is an integer ``cell * n_headings + heading``. ``cell`` indexes the map padded
with one ring of blocked cells (so neighbour look-ups need no bounds checks); ``n_headings`` is
1 for plain grid search and 8 for heading-aware search, where ``heading`` is the direction of the
move that entered the cell. What varies between planners is only the *successor model*, chosen
by arguments of this one function (never by a copy of it):

* connectivity: every direction (8) or only the axis directions (4);
* heading constraint: the largest heading change per node and a penalty per 45 degrees;
* step: how many cells one move may span (uniform ``k`` or per cell, the "interval step");
  a long move is checked cell by cell and is cut short by an obstacle, by the goal, or where it
  crosses the goal's row, column or diagonal (so a straight run onto the goal always exists);
* parent rule: plain, or any-angle (Lazy Theta*, Nash, Koenig and Tovey 2010: a successor
  takes its grandparent as parent, the straight segment between them assumed free and checked
  once, when the successor is expanded, falling back to its best closed grid neighbour);
* jump points (JPS, Harabor and Grastien 2011, in its no-corner-cutting form): successors are
  the next *jump points* along the pruned directions instead of the 8 neighbours. Exact for
  the same 8-connected graph (same optimal cost), with far fewer heap operations.

Ties in f are broken towards larger g (deeper states), then by the heap's order, so results are
deterministic; on plain moves with a consistent heuristic, successors that keep the current f
bypass the heap through a stack (the most recent, deepest first). Search state lives in arrays
made per call; nothing is kept between calls.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from petropath.geometry import segment_free_kernel
from petropath.search._common import ST_EXPANSION_LIMIT, ST_NO_PATH, ST_SUCCESS, ST_TIMEOUT
from petropath.search._common import now as _now

# Directions ordered by angle, 45 degrees apart, so a heading change is a circular index
# difference. y grows downwards (rows), as in images.
DIR_DX = np.array([1, 1, 0, -1, -1, -1, 0, 1], dtype=np.int64)
DIR_DY = np.array([0, 1, 1, 1, 0, -1, -1, -1], dtype=np.int64)
SQRT2 = 1.4142135623730951

# heuristic ids (see petropath.search.heuristics for names and documentation)
H_ZERO, H_MANHATTAN, H_CHEBYSHEV, H_EUCLIDEAN, H_OCTILE, H_DIRECTION_GUIDED, H_TABLE = 0, 1, 2, 3, 4, 5, 6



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
    """Lower bound on the distance to the goal of a cell a reverse octile A* did not close.

    A reverse A* from the goal to the start with the (consistent) octile heuristic, ending with
    cost C = d(start), has closed every cell with d + octile-to-start < C; so an unclosed cell
    has d >= C - octile-to-start, and always d >= octile-to-goal. Together with the exact d of
    the closed cells this is admissible and consistent (tested against an independent Dijkstra).
    """
    a = abs(x - gx)
    b = abs(y - gy)
    to_goal = max(a, b) + (SQRT2 - 1.0) * min(a, b)
    a = abs(x - sx)
    b = abs(y - sy)
    to_start = max(a, b) + (SQRT2 - 1.0) * min(a, b)
    return max(to_goal, c_start - to_start)


@njit(cache=True, nogil=True, inline="always")
def _heap_push(hk, hs, n, f, g, s):
    """Push (f, g, s) on a binary heap of size ``n``.

    ``hk`` interleaves the keys (``hk[2i]`` = f, ``hk[2i + 1]`` = g, one cache line for both) and
    ``hs`` holds the states. Order: smaller f first; on equal f, larger g (deeper) first.
    """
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
def _heap_pop(hk, hs, n):
    """Remove the top of a heap of size ``n`` (> 0); return its state. New size is n - 1."""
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


@njit(cache=True, nogil=True, inline="always")
def _jump_straight(mark, wp, cell, dx, dy, goal):
    """Scan from ``cell`` along an axis direction; return (jump point, steps) or (-1, 0).

    A cell is a jump point when it is the goal or has a *forced* neighbour: a free cell beside
    it whose twin beside the previous cell is blocked (so no diagonal from the previous cell
    could reach it: corners may not be cut). ``mark & 1`` is "blocked"; the ring is blocked.
    """
    o = dy * wp + dx
    side = wp if dx != 0 else 1
    x = cell
    steps = 0
    while True:
        n = x + o
        if mark[n] & 1:
            return -1, 0
        steps += 1
        if n == goal:
            return n, steps
        if ((mark[n - side] & 1) == 0 and (mark[x - side] & 1)) or ((mark[n + side] & 1) == 0 and (mark[x + side] & 1)):
            return n, steps
        x = n


@njit(cache=True, nogil=True, inline="always")
def _jump(mark, wp, cell, d, goal):
    """Jump from ``cell`` in direction ``d``: (jump point, steps) or (-1, 0).

    A diagonal step needs both orthogonal cells free; a cell reached diagonally is a jump point
    when it is the goal or when a straight scan from it along either component finds one.
    """
    dx = DIR_DX[d]
    dy = DIR_DY[d]
    if dx == 0 or dy == 0:
        return _jump_straight(mark, wp, cell, dx, dy, goal)
    x = cell
    steps = 0
    while True:
        if (mark[x + dx] & 1) or (mark[x + dy * wp] & 1):
            return -1, 0
        n = x + dy * wp + dx
        if mark[n] & 1:
            return -1, 0
        steps += 1
        if n == goal:
            return n, steps
        if _jump_straight(mark, wp, n, dx, 0, goal)[0] >= 0 or _jump_straight(mark, wp, n, 0, dy, goal)[0] >= 0:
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


@njit(cache=True, nogil=True, error_model="numpy")
def grid_search(
    blocked,  # uint8 (H+2, W+2): the map padded with one blocked ring
    step_of_cell,  # int32 (1,) uniform step, or ((H+2)*(W+2),) per padded cell
    dir_stride,  # 1: 8 directions, 2: 4 axis directions
    n_headings,  # 1 or 8
    max_turn_steps,  # largest heading change per node in 45-degree units (0..4)
    turn_penalty,  # added cost per 45 degrees of heading change
    heuristic_id,
    heuristic_weight,
    sx,
    sy,
    gx,
    gy,  # start and goal, unpadded (x, y)
    start_heading,  # -1: any first heading
    any_angle,  # Theta*-style parent rule (n_headings must be 1)
    jump_points,  # JPS successors (n_headings 1, 8 directions, step 1, not any_angle)
    max_expansions,  # <= 0: unlimited
    time_limit_s,  # <= 0: unlimited
    h_table,  # float64 per padded cell, the heuristic when heuristic_id == H_TABLE; else (1,)
    g_out,  # float64 per padded cell: receives g of each state as it is closed (n_headings 1); else (1,)
):
    """Best-first search; see the module docstring.

    Returns ``(status, path_xy, cost, expanded, explored)``: ``path_xy`` is an (N, 2) int64
    array of unpadded (x, y) vertices from start to goal (empty unless success), ``cost`` the
    g-value of the goal state, ``expanded`` the number of states expanded, ``explored`` a
    bool (H, W) mask of cells with at least one expanded state (and the goal when reached).
    """
    hp, wp = blocked.shape
    n_cells = hp * wp
    n_states = n_cells * n_headings
    hshift = 3 if n_headings == 8 else 0
    # mark: per padded cell, bit 1 = blocked. cl: per state, bit 2 = closed, bit 4 = g and
    # parent are set. With one heading per cell (state == cell) cl is mark itself, so one byte
    # load rejects a blocked or closed neighbour. g and parent are never initialised: bit 4 says
    # which entries are valid, so a call costs nothing per unreached state (8 x the cells with
    # headings) beyond one zeroed byte.
    mark = blocked.ravel().astype(np.uint8)
    cl = mark if n_headings == 1 else np.zeros(n_states, dtype=np.uint8)
    g = np.empty(n_states)
    # int32 halves the memory traffic of the hottest writes; states beyond 2**31 are refused
    # by the caller (a 16k x 16k map with headings)
    parent = np.empty(n_states, dtype=np.int32)
    off = np.empty(8, dtype=np.int64)
    for d in range(8):
        off[d] = DIR_DY[d] * wp + DIR_DX[d]
    explored = np.zeros((hp - 2, wp - 2), dtype=np.bool_)
    cap = 1024
    hk = np.empty(2 * cap)
    hs = np.empty(cap, dtype=np.int32)
    n_heap = 0
    uniform_step = step_of_cell.shape[0] == 1
    # Loop-invariant switches of the one loop below: plain octile A* takes the short branches.
    octile = heuristic_id == H_OCTILE and heuristic_weight == 1.0
    fast = n_headings == 1 and uniform_step and step_of_cell[0] == 1 and not any_angle
    jps = jump_points and fast and dir_stride == 1
    # A successor whose f equals the f just popped is the best open state there is (f never
    # drops below it with a consistent heuristic), so it skips the heap: a LIFO stack takes it
    # and is always emptied first. Best-first order is kept exactly, and in open floor most
    # moves keep f (octile is exact there), so most heap operations vanish. Only for consistent
    # heuristics at weight 1 (every move model here costs at least the octile distance it
    # spans, turn penalties are >= 0) and not for Theta*, whose parent rule depends on order.
    consistent = heuristic_id in (H_ZERO, H_OCTILE, H_EUCLIDEAN, H_CHEBYSHEV, H_TABLE) or (
        heuristic_id == H_MANHATTAN and dir_stride == 2
    )
    use_stack = heuristic_weight == 1.0 and consistent and not any_angle
    stk = np.empty(n_states + 8 if use_stack else 1, dtype=np.int32)
    n_stk = 0
    f_cur = -np.inf

    start = (sy + 1) * wp + (sx + 1)
    goal = (gy + 1) * wp + (gx + 1)
    gxp = gx + 1
    gyp = gy + 1
    h0 = start_heading if start_heading >= 0 else 0
    s0 = start * n_headings + (h0 if n_headings > 1 else 0)
    g[s0] = 0.0
    parent[s0] = -1
    cl[s0] |= 4
    table = heuristic_id == H_TABLE
    record_g = g_out.shape[0] == n_cells and n_headings == 1
    h_start = h_table[start] if table else _heuristic(heuristic_id, sx + 1, sy + 1, gxp, gyp)
    _heap_push(hk, hs, n_heap, heuristic_weight * h_start, 0.0, s0)
    n_heap += 1

    t_start = _now() if time_limit_s > 0 else 0.0
    expanded = 0
    status = ST_NO_PATH
    found = -1
    # The heap only grows between expansions, in this outer loop, so the hot inner loop never
    # rebinds its arrays (rebinding there costs refcounting and blocks optimisation).
    grow = True
    while grow:
        grow = False
        if n_heap + 8 > cap:
            cap *= 2
            hk2 = np.empty(2 * cap)
            hs2 = np.empty(cap, dtype=np.int32)
            hk2[: 2 * n_heap] = hk[: 2 * n_heap]
            hs2[:n_heap] = hs[:n_heap]
            hk = hk2
            hs = hs2
        while n_heap > 0 or n_stk > 0:
            if n_heap + 8 > cap:
                grow = True
                break
            if n_stk > 0:
                n_stk -= 1
                s = stk[n_stk]
            else:
                f_cur = hk[0]
                s = _heap_pop(hk, hs, n_heap)
                n_heap -= 1
            if cl[s] & 2:
                continue
            cell = s >> hshift
            cy = cell // wp
            cx = cell - cy * wp
            if any_angle and parent[s] >= 0:
                # Lazy Theta*: the line of sight to the parent was assumed when s was reached;
                # check it now, once, and fall back to the best closed grid neighbour
                p = parent[s]
                py = p // wp
                if not segment_free_kernel(blocked, float(p - py * wp), float(py), float(cx), float(cy)):
                    best = np.inf
                    bp = -1
                    for e in range(8):
                        nb = cell - off[e]
                        if (cl[nb] & 3) != 2:  # closed and not blocked
                            continue
                        if e & 1 and ((mark[nb + DIR_DX[e]] | mark[nb + DIR_DY[e] * wp]) & 1):
                            continue
                        cand = g[nb] + (SQRT2 if e & 1 else 1.0)
                        if cand < best:
                            best = cand
                            bp = nb
                    g[s] = best
                    parent[s] = bp
            if cell == goal:
                cl[s] |= 2
                explored[cy - 1, cx - 1] = True
                if record_g:
                    g_out[s] = g[s]
                found = s
                status = ST_SUCCESS
                break
            if max_expansions > 0 and expanded >= max_expansions:
                status = ST_EXPANSION_LIMIT
                break
            if time_limit_s > 0 and (expanded & 1023) == 1023 and _now() - t_start > time_limit_s:
                status = ST_TIMEOUT
                break
            cl[s] |= 2
            explored[cy - 1, cx - 1] = True
            expanded += 1
            gs = g[s]
            if record_g:
                g_out[s] = gs
            heading = s - (cell << hshift)
            free_heading = n_headings == 1 or (s == s0 and start_heading < 0)
            step = step_of_cell[0] if uniform_step else step_of_cell[cell]
            par = parent[s] if any_angle else -1
            dmask = _jps_directions(cell, parent[s], wp) if jps else 0xFF
            # with a heading, only the directions within the turn limit: a cone around it
            n_dirs = 8 if free_heading else min(8, 2 * max_turn_steps + 1)
            d0 = 0 if free_heading else heading - min(max_turn_steps, 4)
            for k in range(n_dirs):
                d = (d0 + k) & 7
                diagonal = d & 1
                if diagonal and dir_stride == 2:
                    continue
                if not (dmask >> d) & 1:
                    continue
                turn = 0
                if jps:
                    c, j = _jump(mark, wp, cell, d, goal)
                    if c < 0 or mark[c] & 2:
                        continue
                    ns = c
                elif fast:
                    # one cell per move, one heading per cell: a single byte says blocked or closed
                    c = cell + off[d]
                    if mark[c] & 3:
                        continue
                    if diagonal and ((mark[cell + DIR_DX[d]] | mark[cell + DIR_DY[d] * wp]) & 1):
                        continue
                    j = 1
                    ns = c
                else:
                    if not free_heading:
                        turn = abs(d - heading)
                        if turn > 4:
                            turn = 8 - turn
                    o = off[d]
                    # walk up to `step` cells, every cell (and both corners of a diagonal) checked
                    j = 0
                    c = cell
                    while j < step:
                        nc = c + o
                        if mark[nc] & 1:
                            break
                        if diagonal and ((mark[c + DIR_DX[d]] | mark[c + DIR_DY[d] * wp]) & 1):
                            break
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
                    if j == 0:
                        continue
                    ns = (c << hshift) + (d if n_headings > 1 else 0)
                    if cl[ns] & 2:
                        continue
                ng = gs + j * (SQRT2 if diagonal else 1.0) + turn_penalty * turn
                npar = s
                if par >= 0:
                    # assume the line of sight from the parent (checked when ns is expanded)
                    py = par // wp
                    px = par - py * wp
                    nx = cx + j * DIR_DX[d]
                    ny = cy + j * DIR_DY[d]
                    cand = g[par] + np.sqrt(float((nx - px) ** 2 + (ny - py) ** 2))
                    if cand < ng:
                        ng = cand
                        npar = par
                if (cl[ns] & 4) == 0 or ng < g[ns]:
                    g[ns] = ng
                    parent[ns] = npar
                    cl[ns] |= 4
                    x = cx + j * DIR_DX[d]
                    y = cy + j * DIR_DY[d]
                    if octile:
                        ddx = abs(gxp - x)
                        ddy = abs(gyp - y)
                        f = ng + (max(ddx, ddy) + (SQRT2 - 1.0) * min(ddx, ddy))
                    elif table:
                        hv = h_table[c]
                        if hv < 0.0:
                            # not closed by the reverse search: see _table_bound
                            hv = _table_bound(x, y, gxp, gyp, sx + 1, sy + 1, h_start)
                        f = ng + heuristic_weight * hv
                    else:
                        f = ng + heuristic_weight * _heuristic(heuristic_id, x, y, gxp, gyp)
                    if f == np.inf:
                        continue  # the goal is unreachable from here (table heuristic)
                    if use_stack and f <= f_cur and n_stk < stk.shape[0]:
                        stk[n_stk] = ns
                        n_stk += 1
                    else:
                        _heap_push(hk, hs, n_heap, f, ng, ns)
                        n_heap += 1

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
        c = st // n_headings
        y = c // wp
        path[i, 0] = c - y * wp - 1
        path[i, 1] = y - 1
        i -= 1
        st = parent[st]
    return status, path, g[found], expanded, explored
