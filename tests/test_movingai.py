"""Moving AI benchmark oracle: planners against the published optimal lengths.

For every test map, a deterministic sample of scenario lines: the first, an even spread, and the
last three (the longest bucket). A* (octile) and Dijkstra must match ``optimal_length``; Theta*
(any-angle) must be no longer and collision-free.
"""

from __future__ import annotations

import numpy as np
import pytest

import petropath as pp
from conftest import DATA_DIR, MOVINGAI_MAPS, optimal_tol
from petropath.geometry import path_is_free

N_SPREAD = 9


def _n_lines(name: str) -> int:
    text = (DATA_DIR / f"{name}.scen").read_text()
    return sum(1 for line in text.splitlines()[1:] if line.strip())


def _sample(n: int) -> list[int]:
    idx = set(np.linspace(0, n - 1, N_SPREAD).round().astype(int).tolist())
    idx |= {0, n - 3, n - 2, n - 1}
    return sorted(i for i in idx if 0 <= i < n)


QUERIES = [(name, i) for name in MOVINGAI_MAPS for i in _sample(_n_lines(name))]
IDS = [f"{name.removesuffix('.map')}#{i}" for name, i in QUERIES]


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
