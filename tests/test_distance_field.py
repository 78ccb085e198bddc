"""petropath.search.distance_field against a weighted Dijkstra written here in plain Python."""

from __future__ import annotations

import heapq
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import petropath as pp
from petropath.search import distance_field, field_path

SQRT2 = math.sqrt(2.0)
PROPS = settings(deadline=None, max_examples=120, suppress_health_check=[HealthCheck.too_slow])


def weighted_dijkstra(blocked: np.ndarray, cost: np.ndarray, src, connectivity: int) -> dict:
    """Cheapest cost from ``src`` to every reachable cell; a move costs length x mean of its two cells' costs."""
    h, w = blocked.shape
    moves = [(1, 0), (-1, 0), (0, 1), (0, -1)]
    if connectivity == 8:
        moves += [(1, 1), (1, -1), (-1, 1), (-1, -1)]
    dist = {tuple(src): 0.0}
    heap = [(0.0, tuple(src))]
    done = set()
    while heap:
        d, (x, y) = heapq.heappop(heap)
        if (x, y) in done:
            continue
        done.add((x, y))
        for dx, dy in moves:
            nx, ny = x + dx, y + dy
            if not (0 <= nx < w and 0 <= ny < h) or blocked[ny, nx]:
                continue
            if dx and dy and (blocked[y, nx] or blocked[ny, x]):
                continue
            nd = d + (SQRT2 if dx and dy else 1.0) * (cost[y, x] + cost[ny, nx]) / 2
            if nd < dist.get((nx, ny), math.inf):
                dist[(nx, ny)] = nd
                heapq.heappush(heap, (nd, (nx, ny)))
    return dist


@st.composite
def cost_map(draw, max_side: int = 12):
    """A random map with about a third blocked, a random cost layer (1..5) and a free source."""
    h = draw(st.integers(1, max_side))
    w = draw(st.integers(2, max_side))
    blocked = np.array(draw(st.lists(st.sampled_from([False, False, True]), min_size=h * w, max_size=h * w)))
    blocked = blocked.reshape(h, w)
    costs = draw(st.lists(st.sampled_from([1.0, 1.0, 1.5, 2.0, 5.0]), min_size=h * w, max_size=h * w))
    cost = np.array(costs).reshape(h, w)
    cost[blocked] = 1.0
    free = [(x, y) for y in range(h) for x in range(w)]
    src = draw(st.sampled_from(free))
    blocked[src[1], src[0]] = False
    return pp.GridMap(blocked, cost=cost), src


def path_cost(grid: pp.GridMap, path: np.ndarray) -> float:
    cost = grid.cost if grid.has_cost else np.ones(grid.shape)
    total = 0.0
    for (x0, y0), (x1, y1) in zip(path[:-1], path[1:], strict=True):
        dx, dy = x1 - x0, y1 - y0
        assert max(abs(dx), abs(dy)) == 1 and not grid.blocked[y1, x1]
        if dx and dy:
            assert not grid.blocked[y0, x1] and not grid.blocked[y1, x0], "cuts a corner"
        total += (SQRT2 if dx and dy else 1.0) * (cost[y0, x0] + cost[y1, x1]) / 2
    return total


@PROPS
@given(q=cost_map(), connectivity=st.sampled_from([4, 8]))
def test_field_equals_weighted_dijkstra(q, connectivity):
    grid, src = q
    cost = grid.cost if grid.has_cost else np.ones(grid.shape)
    exact = weighted_dijkstra(grid.blocked, cost, src, connectivity)
    dist, parents = distance_field(grid, src, connectivity=connectivity, return_parents=True)
    assert dist.shape == grid.shape and dist.dtype == np.float64
    for y in range(grid.height):
        for x in range(grid.width):
            want = exact.get((x, y), math.inf)
            assert dist[y, x] == pytest.approx(want, abs=1e-9), (x, y)
            path = field_path(parents, (x, y))
            if math.isinf(want):
                assert len(path) == 0 and parents[y, x] == -2
            else:
                assert tuple(path[0]) == src and tuple(path[-1]) == (x, y)
                if connectivity == 4 and len(path) > 1:
                    assert (np.abs(np.diff(path, axis=0)).sum(axis=1) == 1).all()
                assert path_cost(grid, path) == pytest.approx(want, abs=1e-9)


@PROPS
@given(q=cost_map(), data=st.data())
def test_targets_stop_early_and_stay_exact(q, data):
    grid, src = q
    free = [(x, y) for y in range(grid.height) for x in range(grid.width) if not grid.blocked[y, x]]
    targets = data.draw(st.lists(st.sampled_from(free), min_size=1, max_size=4))
    cost = grid.cost if grid.has_cost else np.ones(grid.shape)
    exact = weighted_dijkstra(grid.blocked, cost, src, 8)
    dist = distance_field(grid, src, targets=targets)
    for x, y in targets:
        assert dist[y, x] == pytest.approx(exact.get((x, y), math.inf), abs=1e-9)
    for y in range(grid.height):
        for x in range(grid.width):
            if not np.isnan(dist[y, x]):  # settled cells are exact; nan = not computed
                assert dist[y, x] == pytest.approx(exact.get((x, y), math.inf), abs=1e-9)


def test_field_is_symmetric_and_matches_the_planner():
    grid = pp.plant_map(seed=1)
    rng = np.random.default_rng(7)  # seeded cost layer: caution zones of 1..3
    cost = np.where(rng.random(grid.shape) < 0.2, rng.uniform(1, 3, grid.shape), 1.0)
    grid = grid.with_cost(np.where(grid.blocked, 1.0, cost))
    a, b = (2, 2), (98, 98)
    da = distance_field(grid, a)
    db = distance_field(grid, b)
    assert da[b[1], b[0]] == pytest.approx(db[a[1], a[0]], rel=1e-12)
    assert da[b[1], b[0]] == pytest.approx(weighted_dijkstra(grid.blocked, grid.cost, a, 8)[b], rel=1e-12)
    assert np.isinf(da[grid.blocked]).all()
    plain = grid.with_cost(None)
    assert distance_field(plain, a)[b[1], b[0]] == pytest.approx(pp.plan(plain, a, b, "dijkstra").cost, rel=1e-12)


def test_field_refuses_bad_input():
    grid = pp.GridMap(np.array([[0, 1], [0, 0]], bool))
    with pytest.raises(pp.InvalidQuery, match="source"):
        distance_field(grid, (1, 0))
    with pytest.raises(pp.InvalidQuery, match="target"):
        distance_field(grid, (0, 0), targets=[(5, 5)])
    with pytest.raises(pp.InvalidParameter, match="connectivity"):
        distance_field(grid, (0, 0), connectivity=6)


@pytest.mark.parametrize("target", [(1.7, 2.9), (True, 1), (float("nan"), 0), ("a", 0), (0, 9), (1, 2, 3)])
def test_field_path_refuses_a_bad_target(target):
    # it read (1.7, 2.9) as (1, 2) and (True, 1) as (1, 1), and nan raised a bare ValueError
    _, parents = distance_field(pp.GridMap(np.zeros((4, 4), bool)), (0, 0), return_parents=True)
    with pytest.raises(pp.InvalidQuery, match="target"):
        field_path(parents, target)
