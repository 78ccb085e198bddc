"""Exact results of the grid planners on tiny hand-made maps."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

import petropath as pp
from helpers import grid_from
from petropath.geometry import path_is_free
from petropath.metrics import dense_cells
from petropath.planners.result import Status
from petropath.search.scratch import MAX_POOLED

SQRT2 = math.sqrt(2.0)
PLAIN = ["astar", "dijkstra"]


@pytest.mark.parametrize("planner", PLAIN)
def test_straight_line(planner, assert_grid_path):
    g = pp.GridMap(np.zeros((1, 5), bool))
    r = pp.plan(g, (0, 0), (4, 0), planner)
    assert r.status is Status.SUCCESS and r.success and bool(r)
    assert r.path.tolist() == [[0, 0], [1, 0], [2, 0], [3, 0], [4, 0]]
    assert r.cost == pytest.approx(4.0, abs=1e-12)
    assert r.length == pytest.approx(4.0, abs=1e-12)
    assert r.start == (0, 0) and r.goal == (4, 0)
    assert r.planner == planner
    assert_grid_path(g.blocked, r.path, (0, 0), (4, 0))


@pytest.mark.parametrize("planner", PLAIN)
def test_diagonal(planner):
    g = pp.GridMap(np.zeros((5, 5), bool))
    r = pp.plan(g, (0, 0), (4, 4), planner)
    assert r.path.tolist() == [[i, i] for i in range(5)]
    assert r.cost == pytest.approx(4 * SQRT2, abs=1e-12)
    assert r.length == pytest.approx(4 * SQRT2, abs=1e-12)


@pytest.mark.parametrize("planner", PLAIN)
def test_knight_move_cost(planner):
    g = pp.GridMap(np.zeros((4, 4), bool))
    r = pp.plan(g, (0, 0), (2, 1), planner)
    assert r.cost == pytest.approx(1 + SQRT2, abs=1e-12)
    assert len(r.path) == 3


WALL = """
..#..
..#..
..#..
..#..
.....
"""


@pytest.mark.parametrize("planner", [*PLAIN, "theta_star"])
def test_wall_forces_detour(planner, assert_grid_path):
    g = grid_from(WALL)
    r = pp.plan(g, (0, 0), (4, 0), planner)
    assert r.success
    if planner == "theta_star":
        # any-angle: (0,0) -> (1,4)?  the corner of the wall forces passing through cell (2,4)
        assert r.length <= 8 + 2 * SQRT2 + 1e-9
        assert r.length > 4 + 1e-9  # far longer than the blocked straight line
        assert path_is_free(g.blocked, r.path)
        assert any(tuple(v) == (2, 4) for v in dense_cells(r.path))
    else:
        # must enter and leave (2,4) straight (its diagonals cut the wall's corner at (2,3))
        assert r.cost == pytest.approx(8 + 2 * SQRT2, abs=1e-9)
        assert r.length == pytest.approx(8 + 2 * SQRT2, abs=1e-9)
        assert_grid_path(g.blocked, r.path, (0, 0), (4, 0))
        cells = [tuple(v) for v in r.path]
        i = cells.index((2, 4))
        assert cells[i - 1] == (1, 4) and cells[i + 1] == (3, 4)


@pytest.mark.parametrize("planner", [*PLAIN, "theta_star"])
def test_no_diagonal_between_two_blocked_corners(planner):
    g = grid_from(
        """
        .#
        #.
        """
    )
    r = pp.plan(g, (0, 0), (1, 1), planner)
    assert r.status is Status.NO_PATH
    assert not r
    assert len(r.path) == 0
    assert math.isinf(r.cost) and math.isinf(r.length)


@pytest.mark.parametrize("planner", PLAIN)
def test_no_diagonal_past_one_blocked_corner(planner):
    g = grid_from(
        """
        .#
        ..
        """
    )
    r = pp.plan(g, (0, 0), (1, 1), planner)
    assert r.success
    assert r.path.tolist() == [[0, 0], [0, 1], [1, 1]]
    assert r.cost == pytest.approx(2.0, abs=1e-12)


def test_theta_star_no_corner_cut():
    g = grid_from(
        """
        .#..
        ....
        """
    )
    r = pp.plan(g, (0, 0), (2, 0), "theta_star")
    assert r.success
    assert path_is_free(g.blocked, r.path)
    # the direct line (0,0)-(2,0) runs through the blocked cell (1,0)
    assert r.length > 2 + 1e-9


@pytest.mark.parametrize("planner", PLAIN)
def test_four_vs_eight_connected(planner, assert_grid_path):
    g = pp.GridMap(np.zeros((5, 5), bool))
    r8 = pp.plan(g, (0, 0), (4, 4), planner, connectivity=8)
    r4 = pp.plan(g, (0, 0), (4, 4), planner, connectivity=4)
    assert r8.cost == pytest.approx(4 * SQRT2, abs=1e-12)
    assert r4.cost == pytest.approx(8.0, abs=1e-12)
    assert r4.length == pytest.approx(8.0, abs=1e-12)
    assert len(r4.path) == 9
    assert_grid_path(g.blocked, r4.path, (0, 0), (4, 4), connectivity=4)


def test_four_connected_detour():
    g = grid_from(WALL)
    r = pp.plan(g, (0, 0), (4, 0), "astar", connectivity=4)
    assert r.cost == pytest.approx(12.0, abs=1e-12)
    assert r.params.heuristic_name == "manhattan"
    assert pp.plan(g, (0, 0), (4, 0), "dijkstra", connectivity=4).cost == pytest.approx(12.0)


@pytest.mark.parametrize("planner", [*PLAIN, "theta_star"])
def test_walled_off_goal(planner):
    g = grid_from(
        """
        .....
        .....
        .....
        ...##
        ...#.
        """
    )
    r = pp.plan(g, (0, 0), (4, 4), planner)
    assert r.status is Status.NO_PATH
    assert r.status.value == "no_path" and str(r.status) == "no_path"
    assert "no path" in r.reason
    assert r.path.shape == (0, 2) and r.path_m.shape == (0, 2)
    assert math.isinf(r.length) and math.isinf(r.length_m) and math.isinf(r.cost)
    # every reachable cell (all free cells except the goal) was expanded before giving up
    assert r.expanded == int((~g.blocked).sum()) - 1


@pytest.mark.parametrize("planner", [*PLAIN, "theta_star"])
def test_start_equals_goal(planner):
    g = grid_from(WALL)
    r = pp.plan(g, (3, 2), (3, 2), planner)
    assert r.success
    assert r.path.tolist() == [[3, 2]]
    assert r.cost == 0.0 and r.length == 0.0 and r.length_m == 0.0


def test_result_fields_consistent():
    g = pp.GridMap(np.zeros((6, 8), bool), resolution_m=0.25, origin_m=(1.0, -2.0))
    r = pp.plan(g, (0, 5), (7, 0), "astar")
    assert r.length_m == pytest.approx(r.length * 0.25)
    np.testing.assert_allclose(r.path_m, g.cells_to_world(r.path))
    # first vertex: cell (0, 5) is the bottom-left cell, its centre at origin + half a cell
    np.testing.assert_allclose(r.path_m[0], (1.125, -1.875))
    assert r.explored.shape == g.shape and r.explored.dtype == bool
    assert r.explored[5, 0]  # the start was expanded
    assert r.time_s >= 0
    assert r.params.heuristic_name == "octile"


def test_astar_expands_fewer_than_dijkstra(open_grid):
    a = pp.plan(open_grid, (0, 0), (29, 29), "astar")
    d = pp.plan(open_grid, (0, 0), (29, 29), "dijkstra")
    assert a.cost == pytest.approx(d.cost)
    assert a.expanded < d.expanded
    assert a.explored.sum() < d.explored.sum()


@pytest.mark.parametrize("heuristic", ["octile", "euclidean", "chebyshev", "zero"])
def test_admissible_heuristics_agree(heuristic):
    g = grid_from(WALL)
    r = pp.plan(g, (0, 0), (4, 0), "astar", heuristic=heuristic)
    assert r.cost == pytest.approx(8 + 2 * SQRT2, abs=1e-9)


def test_deterministic():
    g = grid_from(WALL)
    a = pp.plan(g, (0, 0), (4, 1), "astar")
    b = pp.plan(g, (0, 0), (4, 1), "astar")
    assert np.array_equal(a.path, b.path) and a.expanded == b.expanded


def test_max_expansions_boundary():
    # a straight corridor needs exactly 4 expansions (start and 3 inner cells) before the goal pops
    g = pp.GridMap(np.zeros((1, 5), bool))
    assert pp.plan(g, (0, 0), (4, 0), max_expansions=4).status is Status.SUCCESS
    r = pp.plan(g, (0, 0), (4, 0), max_expansions=3)
    assert r.status is Status.EXPANSION_LIMIT
    assert "expansion limit of 3" in r.reason
    assert len(r.path) == 0


def test_reported_expansions_never_exceed_limit(plant0):
    s, t = pp.plant_query(plant0)
    r = pp.plan(plant0, s, t, "astar", max_expansions=10)
    assert r.status is Status.EXPANSION_LIMIT
    # result.expanded documents the number of states expanded; the search stopped at the limit
    assert r.expanded <= 10, f"expansion limit 10 but result.expanded == {r.expanded}"


def test_params_object_and_overrides():
    from petropath.planners.params import AStarParams

    g = grid_from(WALL)
    p = AStarParams(connectivity=4)
    r = pp.plan(g, (0, 0), (4, 0), "astar", params=p)
    assert r.cost == pytest.approx(12.0)
    r2 = pp.plan(g, (0, 0), (4, 0), "astar", params=p, connectivity=8)
    assert r2.cost == pytest.approx(8 + 2 * SQRT2)
    assert r2.params.connectivity == 8 and p.connectivity == 4


MANHATTAN_TRAP = """
....
.##.
....
.#..
"""


def test_override_connectivity_keeps_default_heuristic_admissible():
    # The heuristic was left at its default (None: octile for 8-connected, manhattan for 4).
    # Overriding connectivity on a ready params object must not keep the 4-connected default,
    # which overestimates 8-connected distances and loses optimality on this map.
    from petropath.planners.params import AStarParams

    g = grid_from(MANHATTAN_TRAP)
    best = pp.plan(g, (0, 0), (3, 3), "dijkstra").cost
    assert best == pytest.approx(4 + SQRT2)
    assert pp.plan(g, (0, 0), (3, 3), "astar").cost == pytest.approx(best)
    r = pp.plan(g, (0, 0), (3, 3), "astar", params=AStarParams(connectivity=4), connectivity=8)
    assert r.params.connectivity == 8
    assert r.cost == pytest.approx(best), f"heuristic {r.params.heuristic!r} gave cost {r.cost}, optimum {best}"


def test_theta_stars_grid_check_shares_the_expansion_limit():
    # the check against the 8-connected optimum ran unbounded after the search had used the
    # budget (99,774 + 17,251 expansions under max_expansions=99,774)
    rng = np.random.default_rng(1)
    blocked = rng.random((300, 300)) < 0.15
    blocked[:3, :3] = blocked[-3:, -3:] = False
    grid = pp.GridMap(blocked)
    full = pp.plan(grid, (0, 0), (299, 299), "theta_star")
    check = full.extra["grid_check_expanded"]
    assert full.success and check > 100 and "cut short" not in full.reason
    main = full.expanded - check  # `expanded` counts both searches
    cut = pp.plan(grid, (0, 0), (299, 299), "theta_star", max_expansions=main + 100)
    assert cut.success and cut.expanded <= main + 100 and cut.extra["grid_check_cut_short"]
    assert "cut short by the limit" in cut.reason and np.array_equal(cut.path, full.path)


def test_the_first_time_limited_query_of_a_process_keeps_its_limit():
    # the kernel's clock cost 40-70 ms on its first call, outside the query's own clock
    import subprocess
    import sys

    code = (
        "import numpy as np, petropath as pp\n"
        "g = pp.GridMap(np.zeros((4, 4), bool)); pp.plan(g, (0, 0), (3, 3))\n"
        "print(pp.plan(g, (0, 0), (3, 3), time_limit_s=0.005).time_s)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert float(out.stdout) < 0.025, out.stdout


# ---------------------------------------------------------------- scratch arrays reused across queries
SCRATCH_VARIANTS = [
    dict(planner="astar"),
    dict(planner="jps"),
    dict(planner="theta_star"),
    dict(planner="improved_astar"),
    dict(planner="astar", step_cells=3),
    dict(planner="astar", max_turn_deg=90, turn_penalty=0.5),
    dict(planner="astar", start_heading_deg=90),
    dict(planner="astar", max_expansions=7),  # cut short: the heap still holds marked states
    dict(planner="astar", max_turn_deg=45, max_expansions=7),
]


@pytest.mark.parametrize("seed", range(4))
def test_the_kernels_scratch_arrays_are_left_clean_and_reuse_changes_no_answer(seed):
    # the kernel clears what it marked instead of copying the map per query (0.1-0.25 s on a
    # 8192 x 8192 map): every answer must equal a fresh map's, and the pool must be as new
    rng = np.random.default_rng(seed)
    blocked = rng.random((30, 40)) < 0.25
    grid = pp.GridMap(blocked)
    free = np.argwhere(~blocked)[:, ::-1]
    for _ in range(12):
        a, b = (tuple(map(int, free[i])) for i in rng.choice(len(free), 2, replace=False))
        for v in SCRATCH_VARIANTS:
            again = pp.plan(grid, a, b, **v)
            fresh = pp.plan(pp.GridMap(blocked), a, b, **v)
            assert again.status == fresh.status and again.expanded == fresh.expanded
            assert np.array_equal(again.path, fresh.path) and np.array_equal(again.explored, fresh.explored)
    padded = grid.padded_blocked.ravel()
    for heads in (1, 8):
        pool = grid.derived(f"search.scratch/{heads}", lambda g: [])
        assert pool, heads  # both kinds of search ran on this map
        for mark, hc in pool:
            assert np.array_equal(mark, padded) and not hc.any()


def test_a_short_query_on_a_huge_map_costs_what_it_explores():
    # measured by work, not time: the explored mask is numpy's lazy zeros (no page written but
    # the explored cells'), and the kernel's arrays come from the pool after the first query
    grid = pp.GridMap(np.zeros((4096, 4096), bool))
    pp.plan(grid, (5, 5), (6, 6))
    ((mark, hc),) = grid.derived("search.scratch/1", lambda g: [])
    r = pp.plan(grid, (5, 5), (7, 6))
    assert r.explored.sum() == r.expanded + 1 and grid.derived("search.scratch/1", lambda g: [])[0][0] is mark


def test_one_compiled_kernel_serves_every_kind_of_spec():
    # a writable array among the spec's compiled the whole kernel again, inside the first query's
    # clock (168 s for a first jps query on a cold cache): every spec array is read-only now
    code = """
import numpy as np, petropath as pp
from petropath.search import _kernel as k
g = pp.GridMap(np.zeros((40, 40), bool))
pp.plan(g, (1, 1), (38, 30))
pp.plan(g, (1, 1), (38, 30), planner="jps")
pp.plan(g.with_cost(np.full(g.shape, 2.0)), (1, 1), (38, 30))
pp.plan(g, (1, 1), (38, 30), step_cells="adaptive")
pp.plan(g, (1, 1), (38, 30), heuristic="grid_distance")
pp.plan(g, (1, 1), (38, 30), planner="theta_star")
pp.plan(g, (1, 1), (38, 30), max_turn_deg=90)
print(len(k.grid_search.signatures))
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600, check=True)
    assert out.stdout.strip() == "1", out.stdout + out.stderr


def test_concurrent_queries_on_one_map_each_get_their_own_scratch():
    # the service plans on a thread pool (the kernel releases the GIL): queries sharing a map's
    # scratch pool must answer as one after another
    from concurrent.futures import ThreadPoolExecutor

    rng = np.random.default_rng(5)
    grid = pp.GridMap(rng.random((120, 120)) < 0.25)
    free = np.argwhere(~grid.blocked)[:, ::-1]
    queries = [tuple(tuple(map(int, free[i])) for i in rng.choice(len(free), 2, replace=False)) for _ in range(80)]
    kinds = [{}, {"planner": "theta_star"}, {"turn_penalty": 0.5}, {"max_expansions": 50}]

    def run(i):
        r = pp.plan(grid, *queries[i], **kinds[i % 4])
        return r.status, r.path.tolist(), r.expanded

    alone = [run(i) for i in range(len(queries))]
    with ThreadPoolExecutor(8) as pool:
        assert list(pool.map(run, range(len(queries)))) == alone
    for heads in (1, 8):  # at most MAX_POOLED kept, each clean
        kept = grid.derived(f"search.scratch/{heads}", lambda g: [])
        assert 1 <= len(kept) <= MAX_POOLED
        assert all(np.array_equal(m, grid.padded_blocked.ravel()) and not hc.any() for m, hc in kept)


def test_an_enclosed_goal_on_a_large_map_is_proven_unreachable_at_once():
    # a search of everything the start reaches took 96 s for a heading-model query on a
    # 6000 x 6000 map (QA): a bounded flood from the goal proves it instead
    blocked = np.zeros((1000, 1000), bool)
    blocked[10:15, 10:15] = True
    blocked[11:14, 11:14] = False  # a 3 x 3 pocket walled in
    grid = pp.GridMap(blocked)
    for opts in ({}, {"planner": "dijkstra"}, {"max_turn_deg": 90}, {"planner": "theta_star"}, {"planner": "jps"}):
        r = pp.plan(grid, (900, 900), (12, 12), **opts)
        assert r.status is Status.NO_PATH and r.expanded == 0 and "9 cells" in r.reason, opts
        assert pp.plan(grid, (12, 11), (12, 12), **opts).status is Status.SUCCESS  # inside the pocket
    assert pp.plan(grid, (900, 900), (20, 20)).status is Status.SUCCESS
    for mark, _ in grid.derived("search.scratch/1", lambda g: []):
        assert np.array_equal(mark, grid.padded_blocked.ravel())


@pytest.mark.parametrize("seed", range(3))
def test_the_enclosure_proof_never_changes_a_status(seed, monkeypatch):
    # on every map (the threshold lowered to 0): the same status as the search alone
    import petropath.planners.grid_planners as gp

    rng = np.random.default_rng(seed)
    maps = [pp.GridMap(rng.random((25, 30)) < d) for d in (0.2, 0.35, 0.45)]
    queries = []
    for g in maps:
        free = np.argwhere(~g.blocked)[:, ::-1]
        queries += [(g, *(tuple(map(int, free[i])) for i in rng.choice(len(free), 2))) for _ in range(25)]
    kinds = [{}, {"max_turn_deg": 90}, {"planner": "theta_star"}, {"step_cells": 2}]
    alone = [pp.plan(g, a, b, **kw).status for g, a, b in queries for kw in kinds]
    monkeypatch.setattr(gp, "ENCLOSURE_MIN_CELLS", 0)
    proved = [pp.plan(pp.GridMap(g.blocked), a, b, **kw).status for g, a, b in queries for kw in kinds]
    assert proved == alone and Status.NO_PATH in alone
