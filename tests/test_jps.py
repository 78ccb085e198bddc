"""Jump point search: exact 8-connected optimum (Moving AI oracle, independent Dijkstra)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings

import petropath as pp
from helpers import MOVINGAI_IDS as IDS
from helpers import MOVINGAI_QUERIES as QUERIES
from helpers import PROPS, dijkstra_8, optimal_tol, polyline_length, random_query
from petropath.geometry import path_is_free


def check_jump_path(blocked: np.ndarray, path: np.ndarray, start, goal) -> None:
    """Vertices run along the 8 directions, every segment is free (no corner cut), ends right."""
    p = np.asarray(path)
    assert tuple(p[0]) == tuple(start) and tuple(p[-1]) == tuple(goal)
    d = np.diff(p, axis=0)
    assert np.all((d[:, 0] == 0) | (d[:, 1] == 0) | (np.abs(d[:, 0]) == np.abs(d[:, 1])))
    assert np.all(np.abs(d).max(axis=1) >= 1)
    assert path_is_free(blocked, p)


@pytest.mark.parametrize(("name", "index"), QUERIES, ids=IDS)
def test_jps_matches_movingai_optimum(name, index, movingai_map, movingai_scen):
    grid = movingai_map(name)
    s = movingai_scen(name)[index]
    r = pp.plan(grid, s.start, s.goal, "jps")
    assert r.success, r.reason
    assert abs(r.cost - s.optimal_length) <= optimal_tol(s.optimal_length), (r.cost, s.optimal_length)
    assert polyline_length(r.path) == pytest.approx(r.cost, rel=1e-9)
    check_jump_path(grid.blocked, r.path, s.start, s.goal)


@PROPS
@given(random_query(min_side=5, max_side=25))
def test_jps_equals_dijkstra_on_random_maps(q):
    grid, start, goal = q
    best = dijkstra_8(grid.blocked, start, goal)
    r = pp.plan(grid, start, goal, "jps")
    if not math.isfinite(best):
        assert r.status is pp.Status.NO_PATH and len(r.path) == 0
        return
    assert r.success, r.reason
    assert r.cost == pytest.approx(best, abs=1e-9)
    check_jump_path(grid.blocked, r.path, start, goal)


def test_jps_rejects_options_it_cannot_honour():
    g = pp.GridMap(np.zeros((4, 4), bool))
    for bad in ({"max_turn_deg": 45}, {"step_cells": 2}, {"connectivity": 4}, {"turn_penalty": 1.0}):
        name = next(iter(bad))  # the message names both options
        with pytest.raises(pp.InvalidParameter, match=rf"jps \(jump points\) cannot be combined with {name}"):
            pp.plan(g, (0, 0), (3, 3), "jps", **bad)


def test_jps_honours_limits():
    g = pp.plant_map(3, width_m=50, height_m=50)
    s, t = pp.plant_query(g)
    r = pp.plan(g, s, t, "jps", max_expansions=3)
    assert r.status is pp.Status.EXPANSION_LIMIT and r.expanded == 3


# ---------------------------------------------------------------- the block scan
def _cell_scan(pb: np.ndarray, cell: int, dx: int, dy: int, goal: int) -> tuple[int, int]:
    """The straight jump cell by cell (the rule the bit scan must reproduce): the first cell
    that is blocked (-1), the goal, or has a free side cell whose twin beside the previous cell
    is blocked (no corner cutting). ``pb`` is the padded map, cells are flat padded indices."""
    wp = pb.shape[1]
    m = pb.ravel()
    o = dy * wp + dx
    side = wp if dx != 0 else 1
    x, steps = cell, 0
    while True:
        n = x + o
        if m[n]:
            return -1, 0
        steps += 1
        if n == goal:
            return n, steps
        if (not m[n - side] and m[x - side]) or (not m[n + side] and m[x + side]):
            return n, steps
        x = n


@PROPS
@given(random_query(min_side=1, max_side=150, min_height=1))
def test_block_scan_matches_the_cell_by_cell_scan(query):
    # maps up to 150 cells wide and tall, so scans cross uint64 word boundaries both ways
    from petropath.search.jump_bits import jump_bits, jump_straight_bits

    grid, start, goal = query
    pb = grid.padded_blocked
    hp, wp = pb.shape
    jb = jump_bits(grid)
    gxp, gyp = goal[0] + 1, goal[1] + 1
    g = gyp * wp + gxp
    sx, sy = start[0] + 1, start[1] + 1
    # every free cell of the start's row and column, so the goal lies ahead, behind or off line
    cells = [sy * wp + x for x in range(1, wp - 1)] + [y * wp + sx for y in range(1, hp - 1)]
    for c in cells:
        if pb.ravel()[c]:
            continue
        for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            got = tuple(int(v) for v in jump_straight_bits(jb, wp, c % wp, c // wp, dx, dy, gxp, gyp))
            assert got == _cell_scan(pb, c, dx, dy, g), (c, dx, dy, g)


@settings(PROPS, max_examples=40)
@given(random_query(min_side=60, max_side=140, min_height=2))
def test_jps_matches_dijkstra_on_maps_wider_than_a_word(query):
    grid, start, goal = query
    r = pp.plan(grid, start, goal, "jps")
    ref = dijkstra_8(grid.blocked, start, goal)
    if math.isinf(ref):
        assert not r.success
    else:
        assert r.success and abs(r.cost - ref) <= 1e-9 * max(1.0, ref), (r.cost, ref)
        check_jump_path(grid.blocked, r.path, start, goal)


def test_jps_runs_plain_astar_where_jumping_does_not_pay():
    """On a dense random map (many convex corners) jps answers with plain A*: the same optimal cost."""
    from petropath.planners.grid_planners import jumping_pays

    rng = np.random.default_rng(3)
    dense = pp.GridMap(rng.random((60, 60)) < 0.3)
    free = np.argwhere(~dense.blocked)
    s, g = (int(free[0][1]), int(free[0][0])), (int(free[-1][1]), int(free[-1][0]))
    assert not jumping_pays(dense)
    r = pp.plan(dense, s, g, "jps")
    assert r.extra["jump_points"] is False
    assert r.cost == pytest.approx(dijkstra_8(dense.blocked, s, g))
    open_map = pp.GridMap(np.zeros((60, 60), bool))
    assert jumping_pays(open_map)
    r = pp.plan(open_map, (0, 0), (59, 40), "jps")
    assert "jump_points" not in r.extra and len(r.path) <= 3


def test_jps_refuses_a_cost_layer_on_a_cluttered_map_too():
    # on maps where jumping does not pay it fell back to plain A* before the cost check ran, and
    # answered (as "jps") where an open map of the same costs was refused
    cost = np.ones((5, 5))
    cost[2, :] = 3.0
    blocked = np.zeros((5, 5), bool)
    blocked[1, 1] = blocked[1, 3] = blocked[3, 1] = blocked[3, 3] = True
    for b in (np.zeros((5, 5), bool), blocked):
        with pytest.raises(pp.InvalidParameter, match="cost layer"):
            pp.plan(pp.GridMap(b, cost=cost), (0, 0), (4, 4), "jps")


def test_convex_corner_count_matches_numpys_shifted_sums():
    # one compiled pass replaced four shifted numpy sums (9 s and four map-sized arrays on a
    # 16000 x 16000 map), counted inside the first jps query's clock now
    from petropath.search.jump_bits import convex_corners

    rng = np.random.default_rng(0)
    for _ in range(60):
        h, w = (int(v) for v in rng.integers(1, 40, 2))
        g = pp.GridMap(rng.random((h, w)) < rng.random())
        b = np.pad(g.blocked, 1, constant_values=True).astype(np.int8)
        four = b[:-1, :-1] + b[1:, :-1] + b[:-1, 1:] + b[1:, 1:]
        assert convex_corners(g.padded_blocked) == (np.count_nonzero(four == 1), np.count_nonzero(~g.blocked))
