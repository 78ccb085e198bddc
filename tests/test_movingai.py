"""Moving AI benchmark oracle: planners against the published optimal lengths.

For every test map, a deterministic sample of scenario lines: the first, an even spread, and the
last three (the longest bucket). A* (octile) and Dijkstra must match ``optimal_length``; Theta*
(any-angle) must be no longer and collision-free.
"""

from __future__ import annotations

import numpy as np
import pytest

import petropath as pp
from helpers import MOVINGAI_IDS as IDS
from helpers import MOVINGAI_MAPS, optimal_tol
from helpers import MOVINGAI_QUERIES as QUERIES
from petropath.geometry import path_is_free


def test_sample_includes_longest_bucket(movingai_scen):
    for name in MOVINGAI_MAPS:
        scen = movingai_scen(name)
        picked = [scen[i] for n, i in QUERIES if n == name]
        assert max(s.bucket for s in picked) == max(s.bucket for s in scen)
        assert len(picked) >= 10


@pytest.mark.parametrize("planner", ["astar", "dijkstra"])
@pytest.mark.parametrize(("name", "index"), QUERIES, ids=IDS)
def test_optimal_length(name, index, planner, movingai_map, movingai_scen, assert_grid_path, length_of):
    grid = movingai_map(name)
    s = movingai_scen(name)[index]
    kwargs = {"heuristic": "octile"} if planner == "astar" else {}
    r = pp.plan(grid, s.start, s.goal, planner, **kwargs)
    assert r.success, r.reason
    tol = optimal_tol(s.optimal_length)
    assert abs(r.cost - s.optimal_length) <= tol, (r.cost, s.optimal_length)
    assert abs(r.length - s.optimal_length) <= tol, (r.length, s.optimal_length)
    assert_grid_path(grid.blocked, r.path, s.start, s.goal)
    assert length_of(r.path) == pytest.approx(r.cost, rel=1e-9)


@pytest.mark.parametrize(("name", "index"), QUERIES, ids=IDS)
def test_theta_star_no_longer(name, index, movingai_map, movingai_scen, length_of):
    grid = movingai_map(name)
    s = movingai_scen(name)[index]
    r = pp.plan(grid, s.start, s.goal, "theta_star")
    assert r.success, r.reason
    assert r.length <= s.optimal_length + optimal_tol(s.optimal_length)
    # any path is at least the straight-line distance
    assert r.length >= np.hypot(s.goal[0] - s.start[0], s.goal[1] - s.start[1]) - 1e-9
    assert tuple(r.path[0]) == s.start and tuple(r.path[-1]) == s.goal
    assert path_is_free(grid.blocked, r.path)
    assert length_of(r.path) == pytest.approx(r.length, rel=1e-9)
