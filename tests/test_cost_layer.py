"""The cost layer in every grid search, against a weighted product-graph Dijkstra written here.

A unit move u -> v costs its length (1 or sqrt 2) times (cost[u] + cost[v]) / 2; a k-cell move
the sum over its unit moves; a heading change costs turn_penalty per 45 degrees. The oracle
searches (cell, heading) states in plain Python, so it covers plain, 4-connected, corner-
constrained, penalised and stepped searches with one definition.
"""

from __future__ import annotations

import heapq
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import petropath as pp

SQRT2 = math.sqrt(2.0)
PROPS = settings(deadline=None, max_examples=150, suppress_health_check=[HealthCheck.too_slow])
# image directions (y down) in the kernel's order: index i is the world heading -45 i degrees
DIRS = [(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1)]


def heading_index(deg: int | None) -> int | None:
    return None if deg is None else round(-deg / 45) % 8


def turn_steps(a: int, b: int) -> int:
    t = abs(a - b) % 8
    return min(t, 8 - t)


def walk(blocked, cost, x, y, d, step, goal):
    """The cells of one move of up to ``step`` cells along d (the lattice rule): stop before a
    blocked cell or cut corner, at the goal, or (for steps > 1) on the goal's row, column or
    diagonal unless moving along it. Returns (end, cost) or None."""
    h, w = blocked.shape
    dx, dy = DIRS[d]
    j, c = 0, 0.0
    while j < step:
        nx, ny = x + dx, y + dy
        if not (0 <= nx < w and 0 <= ny < h) or blocked[ny, nx]:
            break
        if dx and dy and (blocked[y, nx] or blocked[ny, x]):
            break
        c += (SQRT2 if dx and dy else 1.0) * (cost[y, x] + cost[ny, nx]) / 2
        x, y, j = nx, ny, j + 1
        if (x, y) == goal:
            break
        if step > 1:
            ex, ey = goal[0] - x, goal[1] - y
            if (ex == 0 or ey == 0 or abs(ex) == abs(ey)) and ex * dy != ey * dx:
                break
    return ((x, y), c) if j else None


def oracle(
    blocked, cost, start, goal, *, connectivity=8, max_turn_deg=None, turn_penalty=0.0, step=1, start_heading_deg=None
):
    """Cheapest cost over (cell, heading) states; inf when the goal cannot be reached."""
    max_turn = 4 if max_turn_deg is None else max_turn_deg // 45
    first = heading_index(start_heading_deg)
    dirs = range(0, 8, 1 if connectivity == 8 else 2)
    best = {(start, first): 0.0}
    heap = [(0.0, start, -1 if first is None else first)]
    done = set()
    while heap:
        g, cell, hd = heapq.heappop(heap)
        hd = None if hd < 0 else hd
        if (cell, hd) in done:
            continue
        done.add((cell, hd))
        if cell == goal:
            return g
        for d in dirs:
            turn = 0 if hd is None else turn_steps(d, hd)
            if turn > max_turn:
                continue
            move = walk(blocked, cost, cell[0], cell[1], d, step, goal)
            if move is None:
                continue
            end, c = move
            ng = g + c + turn_penalty * turn
            if ng < best.get((end, d), math.inf) - 1e-12:
                best[(end, d)] = ng
                heapq.heappush(heap, (ng, end, d))
    return math.inf


def path_cost(grid: pp.GridMap, path: np.ndarray, turn_penalty: float, start_heading_deg=None) -> float:
    """Recompute a returned path's cost from its vertices."""
    cost = grid.cost if grid.has_cost else np.ones(grid.shape)
    total, prev = 0.0, heading_index(start_heading_deg)
    for (x0, y0), (x1, y1) in zip(path[:-1].tolist(), path[1:].tolist(), strict=True):
        n = max(abs(x1 - x0), abs(y1 - y0))
        ux, uy = (x1 - x0) // n, (y1 - y0) // n
        assert (x1 - x0, y1 - y0) == (ux * n, uy * n), "not along one of the 8 directions"
        d = DIRS.index((ux, uy))
        if prev is not None:
            total += turn_penalty * turn_steps(d, prev)
        prev = d
        x, y = x0, y0
        for _ in range(n):
            total += (SQRT2 if ux and uy else 1.0) * (cost[y, x] + cost[y + uy, x + ux]) / 2
            x, y = x + ux, y + uy
    return total


@st.composite
def cost_query(draw, max_side: int = 10):
    """A small random map (a quarter blocked), costs drawn from a few values (so ties abound)."""
    h = draw(st.integers(1, max_side))
    w = draw(st.integers(2, max_side))
    blocked = np.array(draw(st.lists(st.sampled_from([0, 0, 0, 1]), min_size=h * w, max_size=h * w)), bool)
    blocked = blocked.reshape(h, w)
    cost = np.array(draw(st.lists(st.sampled_from([1.0, 1.0, 2.0, 3.0]), min_size=h * w, max_size=h * w)))
    cost = cost.reshape(h, w)
    free = [(x, y) for y in range(h) for x in range(w)]
    s = draw(st.sampled_from(free))
    g = draw(st.sampled_from(free))
    blocked[s[1], s[0]] = blocked[g[1], g[0]] = False
    cost[blocked] = 1.0
    return pp.GridMap(blocked, cost=cost), s, g


def check(grid, s, g, planner, **kw):
    r = pp.plan(grid, s, g, planner, **kw)
    cost = grid.cost if grid.has_cost else np.ones(grid.shape)
    keys = ("connectivity", "max_turn_deg", "turn_penalty", "start_heading_deg")
    want = oracle(grid.blocked, cost, s, g, step=kw.get("step_cells", 1), **{k: kw[k] for k in keys if k in kw})
    if math.isinf(want):
        assert r.status is pp.Status.NO_PATH
        return r
    assert r.success and r.cost == pytest.approx(want, abs=1e-9)
    assert tuple(r.path[0]) == s and tuple(r.path[-1]) == g
    assert path_cost(grid, r.path, kw.get("turn_penalty", 0.0), kw.get("start_heading_deg")) == pytest.approx(r.cost)
    return r


@PROPS
@given(q=cost_query(), connectivity=st.sampled_from([4, 8]), planner=st.sampled_from(["astar", "dijkstra"]))
def test_plain_search_on_costs_is_exact(q, connectivity, planner):
    grid, s, g = q
    check(grid, s, g, planner, connectivity=connectivity)
    if planner == "astar":
        check(grid, s, g, planner, connectivity=connectivity, heuristic="grid_distance")


@PROPS
@given(
    q=cost_query(max_side=8),
    connectivity=st.sampled_from([4, 8]),
    max_turn_deg=st.sampled_from([None, 45, 90, 135]),
    turn_penalty=st.sampled_from([0.0, 0.5, 2.0]),
    start_heading_deg=st.sampled_from([None, 0, 90, 225]),
    heuristic=st.sampled_from([None, "octile", "zero"]),
)
def test_corner_constrained_search_on_costs_is_exact(
    q, connectivity, max_turn_deg, turn_penalty, start_heading_deg, heuristic
):
    grid, s, g = q
    if connectivity == 4:
        max_turn_deg = None if max_turn_deg is None else max(max_turn_deg, 90)
        start_heading_deg = None if start_heading_deg is None else start_heading_deg // 90 * 90
    kw = {"connectivity": connectivity, "max_turn_deg": max_turn_deg, "turn_penalty": turn_penalty}
    check(grid, s, g, "astar", heuristic=heuristic, start_heading_deg=start_heading_deg, **kw)


@PROPS
@given(
    q=cost_query(max_side=9),
    step=st.sampled_from([2, 3]),
    max_turn_deg=st.sampled_from([None, 45]),
    heuristic=st.sampled_from([None, "octile", "grid_distance"]),
)
def test_stepped_search_on_costs_is_exact(q, step, max_turn_deg, heuristic):
    grid, s, g = q
    check(grid, s, g, "astar", step_cells=step, max_turn_deg=max_turn_deg, heuristic=heuristic)


@PROPS
@given(q=cost_query(), weight=st.sampled_from([1.5, 3.0]))
def test_weighted_astar_on_costs_keeps_its_bound(q, weight):
    grid, s, g = q
    r = pp.plan(grid, s, g, "astar", heuristic_weight=weight)
    want = oracle(grid.blocked, grid.cost if grid.has_cost else np.ones(grid.shape), s, g)
    if math.isinf(want):
        assert r.status is pp.Status.NO_PATH
    else:
        assert want - 1e-9 <= r.cost <= weight * want + 1e-9
        assert path_cost(grid, r.path, 0.0) == pytest.approx(r.cost)


def test_cost_zone_is_avoided_when_a_detour_is_cheaper():
    cost = np.ones((3, 9))
    cost[1, 2:7] = 5.0  # a slow zone across the direct row
    grid = pp.GridMap(np.zeros((3, 9), bool), cost=cost)
    r = pp.plan(grid, (0, 1), (8, 1), "astar")
    assert all(cost[y, x] == 1.0 for x, y in r.path)  # around the zone, not through it
    assert r.cost == pytest.approx(oracle(grid.blocked, cost, (0, 1), (8, 1)))
    assert r.cost == pytest.approx(6 + 2 * SQRT2)  # one row over, in and out diagonally


@pytest.mark.parametrize("planner", ["jps", "theta_star"])
def test_models_that_assume_uniform_cost_refuse_a_cost_layer(planner):
    cost = np.ones((4, 4))
    cost[1, 1] = 2.0
    grid = pp.GridMap(np.zeros((4, 4), bool), cost=cost)
    with pytest.raises(pp.InvalidParameter, match="cannot be combined with a map with a cost layer"):
        pp.plan(grid, (0, 0), (3, 3), planner)
    assert pp.plan(grid.with_cost(np.ones((4, 4))), (0, 0), (3, 3), planner).success  # uniform: fine


def test_plant_map_cost_search_matches_the_distance_field():
    from petropath.search import distance_field

    grid = pp.plant_map(seed=2)
    rng = np.random.default_rng(11)  # seeded speed zones
    cost = np.where(rng.random(grid.shape) < 0.3, rng.choice([1.5, 2.0, 4.0], grid.shape), 1.0)
    grid = grid.with_cost(np.where(grid.blocked, 1.0, cost))
    s, g = pp.plant_query(grid)
    field = distance_field(grid, s)
    for kw in ({}, {"heuristic": "grid_distance"}, {"planner": "dijkstra"}):
        r = pp.plan(grid, s, g, kw.pop("planner", "astar"), **kw)
        assert r.cost == pytest.approx(field[g[1], g[0]], rel=1e-12)
    corner = pp.plan(grid, s, g, "astar", max_turn_deg=45)
    assert corner.cost >= field[g[1], g[0]] - 1e-9
