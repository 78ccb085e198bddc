"""Interval step (paper section "Path search step optimization", Table 1).

With ``step_cells=k`` a move spans up to k cells along one of the 8 directions; every cell of
it (and both corners of a diagonal) is checked, and it is cut short by an obstacle or where it
meets the goal's row, column or diagonal. The search is then over a coarser lattice: it may
report ``no_path`` where a one-cell search finds a path, and says so in the reason.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import petropath as pp
from helpers import random_query
from petropath.geometry import path_is_free
from petropath.maps.plant import plant_query
from petropath.metrics import turn_angles_deg
from petropath.planners.result import Status
from petropath.search.spec import adaptive_steps

STEPS: list[int | str] = [1, 2, 3, 4, 5, 6, 7, 8, "adaptive"]


def check_interval_path(grid: pp.GridMap, path: np.ndarray, start, goal, step, max_step_cells: int = 4) -> None:
    """Endpoints, 8-direction moves of at most k cells, free cells, no corner cut, supercover free."""
    blocked = grid.blocked
    h, w = blocked.shape
    p = np.asarray(path)
    assert tuple(p[0]) == tuple(start), f"starts at {tuple(p[0])}"
    assert tuple(p[-1]) == tuple(goal), f"ends at {tuple(p[-1])}"
    per_cell = adaptive_steps(grid, max_step_cells).reshape(h + 2, w + 2) if step == "adaptive" else None

    def free(x: int, y: int) -> bool:
        return 0 <= x < w and 0 <= y < h and not blocked[y, x]

    for (x, y), (dx, dy) in zip(p[:-1], np.diff(p, axis=0), strict=True):
        n = max(abs(dx), abs(dy))
        assert n >= 1, "repeated vertex"
        assert dx == 0 or dy == 0 or abs(dx) == abs(dy), f"move {(dx, dy)} is not along one of the 8 directions"
        k = int(per_cell[y + 1, x + 1]) if per_cell is not None else int(step)
        assert n <= k, f"move of {n} cells from {(x, y)} exceeds the step {k}"
        ux, uy = int(np.sign(dx)), int(np.sign(dy))
        cx, cy = int(x), int(y)
        for _ in range(n):
            assert free(cx + ux, cy + uy), f"move from {(x, y)} enters a blocked cell"
            if ux and uy:
                assert free(cx + ux, cy) and free(cx, cy + uy), f"move from {(x, y)} cuts a blocked corner"
            cx, cy = cx + ux, cy + uy
    assert path_is_free(blocked, p), "a segment's supercover touches a blocked cell"


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    q=random_query(max_side=14, min_height=1),
    step=st.sampled_from(STEPS),
    max_turn_deg=st.sampled_from([None, 45]),
    heuristic=st.sampled_from(["octile", "direction_guided"]),
)
def test_random_maps_paths_are_valid(q, step, max_turn_deg, heuristic):
    grid, s, g = q
    r = pp.plan(grid, s, g, "astar", step_cells=step, max_turn_deg=max_turn_deg, heuristic=heuristic)
    one = pp.plan(grid, s, g, "dijkstra")
    if r.success:
        check_interval_path(grid, r.path, s, g, step)
        assert r.length >= one.length - 1e-9  # never shorter than the one-cell optimum
        if max_turn_deg is not None:
            assert (turn_angles_deg(r.path) <= 45 + 1e-6).all()
    else:
        assert r.status is Status.NO_PATH
        if not one.success:
            return  # disconnected: no lattice can help
        if max_turn_deg is None and step == 1:
            pytest.fail("one-cell search failed where Dijkstra succeeded")
        if step != 1:
            assert f"on the step-{step} lattice" in r.reason


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("step", STEPS)
def test_plant_maps_paths_are_valid(seed, step):
    grid = pp.plant_map(seed)
    s, g = plant_query(grid)
    for kw in ({}, {"max_turn_deg": 45}, {"heuristic": "direction_guided"}):
        r = pp.plan(grid, s, g, "astar", step_cells=step, **kw)
        assert r.success, (kw, r.reason)
        check_interval_path(grid, r.path, s, g, step)
        if kw.get("max_turn_deg"):
            assert (turn_angles_deg(r.path) <= 45 + 1e-6).all()


def test_adaptive_respects_max_step_cells():
    grid = pp.plant_map(4, width_m=20, height_m=20)
    s, g = plant_query(grid)
    for m in (1, 2, 6):
        r = pp.plan(grid, s, g, "astar", step_cells="adaptive", max_step_cells=m)
        assert r.success
        check_interval_path(grid, r.path, s, g, "adaptive", max_step_cells=m)
        assert np.abs(np.diff(r.path, axis=0)).max() <= m


@pytest.mark.parametrize(
    ("k", "expected"),
    [
        (1, [31, 32, 33, 34, 35, 36, 37, 38, 39]),  # the original sequential step
        (2, [31, 33, 35, 37, 39]),  # the paper's "spaced one step apart"
        (3, [31, 34, 37, 39]),  # "separated by two steps"
        (4, [31, 35, 39]),  # "three steps apart"
    ],
)
@pytest.mark.parametrize("rows", [1, 5])
def test_paper_table1(k, expected, rows):
    """Table 1: start X31, goal X39 on a free row (alone, or the middle row of open floor)."""
    grid = pp.GridMap(np.zeros((rows, 9), bool))
    y = rows // 2
    r = pp.plan(grid, (0, y), (8, y), "astar", step_cells=k)
    assert r.success
    assert [31 + int(x) for x in r.path[:, 0]] == expected
    assert (r.path[:, 1] == y).all()
    assert r.length == pytest.approx(8.0)


def test_interval_step_expands_fewer_states_on_open_floor():
    grid = pp.GridMap(np.zeros((1, 9), bool))
    counts = [pp.plan(grid, (0, 0), (8, 0), "astar", step_cells=k).expanded for k in (1, 2, 3, 4)]
    assert counts == sorted(counts, reverse=True) and counts[0] > counts[-1]


LATTICE_MISS = """
.##
...
..#
#.#
...
"""


def test_coarse_lattice_may_miss_a_path_and_says_so():
    rows = [r.strip() for r in LATTICE_MISS.strip().splitlines()]
    grid = pp.GridMap(np.array([[c == "#" for c in r] for r in rows], bool))
    s, g = (0, 4), (0, 1)
    one = pp.plan(grid, s, g, "astar", step_cells=1)
    assert one.success and one.cost == pytest.approx(3 + np.sqrt(2))
    two = pp.plan(grid, s, g, "astar", step_cells=2)
    assert two.status is Status.NO_PATH
    assert "on the step-2 lattice" in two.reason
    assert pp.plan(grid, s, g, "astar", step_cells="adaptive").success  # adaptive steps 1 near walls


def test_step_validation():
    grid = pp.GridMap(np.zeros((3, 3), bool))
    for bad in (0, 9, 2.5, "big"):
        with pytest.raises(pp.InvalidParameter, match="step_cells"):
            pp.plan(grid, (0, 0), (2, 2), "astar", step_cells=bad)
