"""Direction guidance (paper eq. 19) and weighted A*.

``direction_guided`` = sqrt(|dx|^3 + |dy|^3) grows like d^1.5, so away from the goal it
outweighs the cost so far and A* turns greedy: far fewer expansions, but the heuristic is not
admissible and the path can be longer than optimal. These tests pin both sides of that trade,
and the bound of the admissible alternative, weighted A* (cost <= w x optimal).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import petropath as pp
from helpers import grid_from, random_query
from petropath.geometry import path_is_free
from petropath.maps.plant import plant_query
from petropath.planners.result import Status

DETOUR = """
......
......
....#.
..#...
"""


def direction_guided(dx: float, dy: float) -> float:
    return math.sqrt(abs(dx) ** 3 + abs(dy) ** 3)


def test_direction_guided_is_not_admissible():
    """A 4 x 6 map where eq. 19 returns a longer path than the optimum.

    From S = (5, 2) to G = (0, 3) the optimum (4 + 2 sqrt2 = 6.83 cells) goes up and over the
    obstacle at (4, 2). Eq. 19 overestimates the remaining distance (11.2 at S against a true
    6.83) and rewards dropping to the goal's row first, so the search commits to the row below,
    meets the obstacle at (2, 3), climbs back, and returns 6 + sqrt2 = 7.41 cells.
    """
    grid = grid_from(DETOUR)
    s, g = (5, 2), (0, 3)
    opt = pp.plan(grid, s, g, "dijkstra")
    oct_ = pp.plan(grid, s, g, "astar", heuristic="octile")
    dg = pp.plan(grid, s, g, "astar", heuristic="direction_guided")
    assert opt.cost == pytest.approx(4 + 2 * math.sqrt(2))
    assert oct_.cost == pytest.approx(opt.cost)
    assert dg.success and path_is_free(grid.blocked, dg.path)
    assert dg.cost == pytest.approx(6 + math.sqrt(2))
    assert dg.cost > opt.cost + 0.5
    assert direction_guided(s[0] - g[0], s[1] - g[1]) > opt.cost  # the overestimate


@pytest.mark.parametrize("seed", [3, 7])
def test_direction_guided_is_longer_on_plant_maps(seed):
    """The same trade on the paper's kind of map: 100 x 100 plant floors."""
    grid = pp.plant_map(seed)
    s, g = plant_query(grid)
    opt = pp.plan(grid, s, g, "astar")
    dg = pp.plan(grid, s, g, "astar", heuristic="direction_guided")
    assert dg.success and path_is_free(grid.blocked, dg.path)
    assert dg.length > opt.length * 1.05


def test_direction_guided_expands_fewer_states_on_plant_maps():
    """Fewer expansions than octile A* on every seeded plant map (expansion counts, no timing)."""
    ratios = []
    for size_m in (10.0, 20.0):
        for seed in range(8):
            grid = pp.plant_map(seed, width_m=size_m, height_m=size_m)
            s, g = plant_query(grid)
            oct_ = pp.plan(grid, s, g, "astar", heuristic="octile")
            dg = pp.plan(grid, s, g, "astar", heuristic="direction_guided")
            assert oct_.success and dg.success
            assert dg.expanded <= oct_.expanded, (size_m, seed)
            ratios.append(dg.expanded / oct_.expanded)
    assert float(np.median(ratios)) < 0.2


def test_direction_guided_on_open_floor_expands_only_the_path():
    """Without obstacles the search goes straight for the goal (the paper's Fig. 4 remark)."""
    grid = pp.GridMap(np.zeros((60, 60), bool))
    r = pp.plan(grid, (2, 5), (57, 40), "astar", heuristic="direction_guided")
    assert r.success and r.expanded == len(r.path) - 1
    assert r.cost == pytest.approx(35 * math.sqrt(2) + 20)


def test_direction_guided_with_corner_constraint_and_steps():
    grid = pp.plant_map(1)
    s, g = plant_query(grid)
    for kw in ({"max_turn_deg": 45}, {"step_cells": 2}, {"max_turn_deg": 45, "step_cells": 3}):
        dg = pp.plan(grid, s, g, "astar", heuristic="direction_guided", **kw)
        oc = pp.plan(grid, s, g, "astar", heuristic="octile", **kw)
        assert dg.success and oc.success and path_is_free(grid.blocked, dg.path)
        assert dg.expanded < oc.expanded
        assert dg.cost >= oc.cost - 1e-9  # octile stays exact on the same lattice


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(q=random_query(), w=st.floats(1.2, 3.0), max_turn_deg=st.sampled_from([None, None, 45, 90]))
def test_weighted_astar_is_within_w_of_optimal(q, w, max_turn_deg):
    grid, s, g = q
    opt = pp.plan(grid, s, g, "dijkstra", max_turn_deg=max_turn_deg)
    r = pp.plan(grid, s, g, "astar", heuristic="octile", heuristic_weight=w, max_turn_deg=max_turn_deg)
    assert r.status is opt.status
    if opt.status is Status.SUCCESS:
        assert opt.cost - 1e-9 <= r.cost <= w * opt.cost + 1e-9
        assert path_is_free(grid.blocked, r.path)


def test_weighted_astar_trades_length_for_expansions_on_a_plant_map():
    grid = pp.plant_map(3)
    s, g = plant_query(grid)
    base = pp.plan(grid, s, g, "astar")
    prev = base.expanded
    for w in (1.5, 2.0, 3.0):
        r = pp.plan(grid, s, g, "astar", heuristic_weight=w)
        assert base.cost - 1e-9 <= r.cost <= w * base.cost
        assert r.expanded <= prev
        prev = r.expanded
    assert prev < base.expanded / 2
