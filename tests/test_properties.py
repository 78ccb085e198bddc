"""Property tests on small random maps, against oracles written here in plain Python."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import petropath as pp
from helpers import PROPS, SQRT2, bfs_distance, check_grid_path, dijkstra_8, polyline_length, random_query
from petropath.geometry import path_is_free, segment_cells
from petropath.planners.result import Status


def test_oracles_on_known_map():
    blocked = np.array([[0, 0, 1, 0, 0]] * 4 + [[0] * 5], bool)
    assert bfs_distance(blocked, (0, 0), (4, 0)) == 12
    assert dijkstra_8(blocked, (0, 0), (4, 0)) == pytest.approx(8 + 2 * SQRT2)
    assert bfs_distance(np.array([[0, 1], [1, 0]], bool), (0, 0), (1, 1)) is None
    assert math.isinf(dijkstra_8(np.array([[0, 1], [1, 0]], bool), (0, 0), (1, 1)))


# ---------------------------------------------------------------- properties
@PROPS
@given(random_query(min_side=5, max_side=25))
def test_plain_search_paths_valid_and_optimal(q):
    grid, start, goal = q
    before = grid.blocked.copy()
    reference = dijkstra_8(grid.blocked, start, goal)
    reachable = bfs_distance(grid.blocked, start, goal) is not None
    assert reachable == math.isfinite(reference)
    for planner, options in (
        ("dijkstra", {}),
        ("astar", {"heuristic": "octile"}),
        ("astar", {"heuristic": "euclidean"}),
        ("astar", {"heuristic": "chebyshev"}),
        ("astar", {"heuristic": "zero"}),
    ):
        r = pp.plan(grid, start, goal, planner, **options)
        if not reachable:
            assert r.status is Status.NO_PATH, (planner, options, r.status)
            assert r.reason and len(r.path) == 0
            continue
        assert r.status is Status.SUCCESS, (planner, options, r.reason)
        assert r.cost == pytest.approx(reference, abs=1e-9), (planner, options)
        check_grid_path(grid.blocked, r.path, start, goal)
        assert polyline_length(r.path) == pytest.approx(r.cost, abs=1e-9)
        assert r.length == pytest.approx(r.cost, abs=1e-9)
    np.testing.assert_array_equal(grid.blocked, before)


@PROPS
@given(random_query(min_side=5, max_side=25))
def test_four_connected_astar_matches_bfs(q):
    grid, start, goal = q
    bfs = bfs_distance(grid.blocked, start, goal)
    r = pp.plan(grid, start, goal, "astar", connectivity=4, heuristic="manhattan")
    if bfs is None:
        assert r.status is Status.NO_PATH
        return
    assert r.success
    assert r.length == pytest.approx(bfs, abs=1e-9)
    assert r.cost == pytest.approx(bfs, abs=1e-9)
    assert len(r.path) == bfs + 1
    check_grid_path(grid.blocked, r.path, start, goal, connectivity=4)


@PROPS
@given(random_query(min_side=5, max_side=25), st.sampled_from([1.5, 2.0, 3.0]))
def test_weighted_astar_bounded(q, w):
    grid, start, goal = q
    best = dijkstra_8(grid.blocked, start, goal)
    r = pp.plan(grid, start, goal, "astar", heuristic="octile", heuristic_weight=w)
    if math.isinf(best):
        assert r.status is Status.NO_PATH
        return
    assert r.success
    assert best - 1e-9 <= r.cost <= w * best + 1e-9
    check_grid_path(grid.blocked, r.path, start, goal)


@PROPS
@given(random_query(min_side=5, max_side=25))
def test_theta_star_any_angle(q):
    grid, start, goal = q
    best = dijkstra_8(grid.blocked, start, goal)
    r = pp.plan(grid, start, goal, "theta_star")
    if math.isinf(best):
        assert r.status is Status.NO_PATH
        return
    assert r.success
    assert tuple(r.path[0]) == start and tuple(r.path[-1]) == goal
    assert path_is_free(grid.blocked, r.path)
    # independently: every cell each segment touches is free
    for a, b in zip(r.path[:-1], r.path[1:], strict=True):
        for x, y in segment_cells(a, b):
            assert 0 <= x < grid.width and 0 <= y < grid.height and not grid.blocked[y, x]
    assert r.length <= best + 1e-9
    assert r.length >= math.hypot(goal[0] - start[0], goal[1] - start[1]) - 1e-9
    assert polyline_length(r.path) == pytest.approx(r.length, abs=1e-9)


@settings(deadline=None, max_examples=40, suppress_health_check=[HealthCheck.too_slow])
@given(random_query(min_side=2, max_side=8))
def test_tiny_maps_reachability(q):
    # tiny maps make narrow passages and corner situations common
    grid, start, goal = q
    reachable = bfs_distance(grid.blocked, start, goal) is not None
    for planner in ("astar", "dijkstra", "theta_star"):
        r = pp.plan(grid, start, goal, planner)
        assert r.success == reachable, planner
        if reachable:
            assert path_is_free(grid.blocked, r.path)


THETA_TRAP = """
#.....##
..#.....
......#.
#...#.#.
....#...
"""


def test_theta_star_never_longer_than_the_grid_optimum_on_many_small_maps():
    """Lazy Theta* alone ends above the 8-connected optimum on ~0.04 % of these queries (the
    pinned map is one); the planner's bounded grid check must catch every one."""
    rows = [r for r in THETA_TRAP.strip().splitlines()]
    trap = pp.GridMap(np.array([[c == "#" for c in r] for r in rows], bool))
    r = pp.plan(trap, (7, 1), (0, 1), "theta_star")
    assert r.cost <= dijkstra_8(trap.blocked, (7, 1), (0, 1)) + 1e-9 and r.extra.get("grid_fallback")
    rng = np.random.default_rng(0)  # seeded: the same 4000 maps every run
    for _ in range(4000):
        blocked = rng.random((5, 8)) < 0.3
        free = np.argwhere(~blocked)
        if len(free) < 2:
            continue
        (sy, sx), (gy, gx) = free[rng.integers(len(free), size=2)]
        s, g = (int(sx), int(sy)), (int(gx), int(gy))
        best = dijkstra_8(blocked, s, g)
        r = pp.plan(pp.GridMap(blocked), s, g, "theta_star")
        assert r.success == (not math.isinf(best))
        if r.success:
            assert r.length <= best + 1e-9 and r.cost <= best + 1e-9, (s, g)
            assert path_is_free(blocked, r.path)
