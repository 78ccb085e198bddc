"""The any_angle planner against a brute-force optimum written here.

The oracle is a visibility graph over *every* free cell centre with Dijkstra. Its segment test
is independent of :mod:`petropath.geometry`: an exact separating-axis test in integer
arithmetic (half-cell units) between the segment and each blocked cell's closed square.
"""

from __future__ import annotations

import heapq
import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings

import petropath as pp
from helpers import optimal_tol, polyline_length, random_query
from petropath.anyangle import AnyAngleParams, corner_graph
from petropath.geometry import path_is_free

#: ANYANGLE_EXAMPLES=3000 for a long run (``--hypothesis-show-statistics`` counts the exact answers)
PROPS = settings(
    deadline=None,
    max_examples=int(os.environ.get("ANYANGLE_EXAMPLES", "200")),
    suppress_health_check=[HealthCheck.too_slow],
)


# ---------------------------------------------------------------- the brute-force oracle
def visibility_rows(blocked: np.ndarray, cells: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """``vis[k, j]``: the segment between cell centres ``rows[k]`` and ``j`` touches no blocked
    closed square.

    Separating axes of a segment and an axis-aligned square: x, y and the segment's normal.
    Coordinates are doubled so every quantity is an integer (centres even, square sides odd).
    """
    obs = np.argwhere(blocked)[:, ::-1] * 2  # (m, 2) doubled (x, y) of blocked centres
    if len(obs) == 0:
        return np.ones((len(rows), len(cells)), bool)
    a = cells[rows][:, None, None, :] * 2  # (r, 1, 1, 2)
    b = cells[None, :, None, :] * 2  # (1, n, 1, 2)
    c = obs[None, None, :, :]  # (1, 1, m, 2)
    lo = np.minimum(a, b)
    hi = np.maximum(a, b)
    box = ((lo <= c + 1) & (hi >= c - 1)).all(axis=-1)  # closed bounding boxes overlap
    d = b - a
    side = []
    for ox in (-1, 1):
        for oy in (-1, 1):
            kx = c[..., 0] + ox - a[..., 0]
            ky = c[..., 1] + oy - a[..., 1]
            side.append(d[..., 0] * ky - d[..., 1] * kx)
    side = np.stack(side)
    line = (side.min(axis=0) <= 0) & (side.max(axis=0) >= 0)  # the line meets the square
    return ~(box & line).any(axis=-1)


def oracle_length(blocked: np.ndarray, start, goal) -> float:
    """Shortest polyline through free cell centres with free segments (inf if none): Dijkstra
    over the visibility graph of every free cell, a node's row of it computed when it is popped."""
    blocked = np.asarray(blocked, bool)
    cells = np.argwhere(~blocked)[:, ::-1]
    index = {(int(x), int(y)): i for i, (x, y) in enumerate(cells)}
    s, t = index[tuple(start)], index[tuple(goal)]
    best = [math.inf] * len(cells)
    best[s] = 0.0
    heap = [(0.0, s)]
    done = set()
    while heap:
        d, u = heapq.heappop(heap)
        if u in done:
            continue
        if u == t:
            return d
        done.add(u)
        vis = visibility_rows(blocked, cells, np.array([u]))[0]
        dist = np.hypot(*(cells - cells[u]).T)
        for v in np.flatnonzero(vis):
            nd = d + float(dist[v])
            if nd < best[v]:
                best[v] = nd
                heapq.heappush(heap, (nd, int(v)))
    return math.inf


def test_oracle_on_hand_made_cases():
    # one blocked cell between start and goal: bend on the cell above it (not a diagonal corner cell)
    b = np.zeros((3, 11), bool)
    b[1, 5] = True
    assert oracle_length(b, (0, 1), (10, 1)) == pytest.approx(2 * math.hypot(5, 1))
    # a diagonal move between two blocked cells touches both squares at their shared corner
    b = np.array([[0, 1], [1, 0]], bool)
    assert oracle_length(b, (0, 0), (1, 1)) == math.inf
    assert oracle_length(np.zeros((4, 4), bool), (0, 0), (3, 2)) == pytest.approx(math.hypot(3, 2))


# ---------------------------------------------------------------- the planner's answers
def check_answer(grid: pp.GridMap, start, goal, r: pp.PlanResult) -> None:
    """Every answer: endpoints, free integer vertices, free segments, lengths consistent."""
    assert r.success, r.reason
    p = r.path
    assert p.dtype.kind == "i" and p.ndim == 2 and p.shape[1] == 2
    assert tuple(p[0]) == tuple(start) and tuple(p[-1]) == tuple(goal)
    assert not grid.blocked[p[:, 1], p[:, 0]].any()
    assert path_is_free(grid.blocked, p)
    assert r.length == pytest.approx(polyline_length(p), abs=1e-9)
    assert r.cost == pytest.approx(r.length)
    assert r.length_m == pytest.approx(r.length * grid.resolution_m)
    assert r.path_m.shape == p.shape
    assert r.explored.shape == grid.shape and r.explored[start[1], start[0]]
    assert r.time_s >= 0 and "preprocess_s" in r.extra


@PROPS
@given(random_query(min_side=2, max_side=9, min_height=1, max_density=0.45))
def test_exact_against_the_brute_force_optimum(q):
    grid, s, g = q
    best = oracle_length(grid.blocked, s, g)
    r = pp.plan(grid, s, g, "any_angle")
    assert r.extra["optimal"]  # these maps are small enough for the exact stage every time
    if math.isinf(best):
        assert r.status is pp.Status.NO_PATH and len(r.path) == 0
        event("no path")
        return
    check_answer(grid, s, g, r)
    assert r.length == pytest.approx(best, abs=1e-9)
    event("one segment" if len(r.path) <= 2 else "bends")
    assert r.length <= pp.plan(grid, s, g, "astar").length + 1e-9
    assert r.length <= pp.plan(grid, s, g, "theta_star").length + 1e-9


def seeded_queries(seed: int, n: int, sides: tuple[int, int], density: float):
    """``n`` reachable seeded queries ``(blocked, start, goal, optimum)`` on random maps."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        h, w = rng.integers(*sides, size=2)
        blocked = rng.random((h, w)) < rng.uniform(0, density)
        free = np.argwhere(~blocked)
        if len(free) < 2:
            continue
        i, j = rng.choice(len(free), 2, replace=False)
        s, g = (int(free[i][1]), int(free[i][0])), (int(free[j][1]), int(free[j][0]))
        best = oracle_length(blocked, s, g)
        if not math.isinf(best):
            out.append((blocked, s, g, best))
    return out


@pytest.mark.parametrize(("seed", "n", "sides", "density"), [(2024, 400, (2, 13), 0.5), (1, 100, (16, 25), 0.4)])
def test_exact_on_seeded_random_maps(seed, n, sides, density):
    """Every query equals the brute-force optimum, and the exact stage repaired every query the
    fast stages alone (``exact_cells=0``) miss, which they do on the larger maps. Maps up to
    24 x 24 = 576 cells: above the default ``exact_cells`` (512), so the limit is raised."""
    missed = 0
    for blocked, s, g, best in seeded_queries(seed, n, sides, density):
        grid = pp.GridMap(blocked)
        r = pp.plan(grid, s, g, "any_angle", exact_cells=2048)
        check_answer(grid, s, g, r)
        assert r.extra["optimal"]
        assert r.length == pytest.approx(best, abs=1e-9), (s, g)
        fast = pp.plan(grid, s, g, "any_angle", exact_cells=0)
        assert not fast.extra["optimal"] or len(fast.path) <= 2
        assert fast.length >= best - 1e-9
        if fast.length > best + 1e-9:
            missed += 1
            assert r.extra["exact_improved"], (s, g)
    if sides[0] >= 16:
        assert missed > 0  # the exact stage is not idle on these maps


def test_large_regions_are_not_claimed_optimal():
    """Above ``exact_cells`` the answer is the fast stages' and says it is not proven."""
    grid = pp.plant_map(3)
    s, g = pp.plant_query(grid)
    r = pp.plan(grid, s, g, "any_angle")
    assert r.success and len(r.path) > 2
    assert r.extra["optimal"] is False and r.extra["exact_region_cells"] is None
    b = np.zeros((6, 12), bool)
    b[1:5, 6] = True
    r = pp.plan(pp.GridMap(b), (0, 3), (11, 3), "any_angle", exact_cells=10)
    assert r.extra["optimal"] is False
    r = pp.plan(pp.GridMap(b), (0, 3), (11, 3), "any_angle")
    assert r.extra["optimal"] is True and r.extra["exact_region_cells"] > 10


def test_exact_stage_finds_a_path_the_fast_stages_missed():
    """With no path from the fast stages the bound is infinite: the exact stage searches every
    free cell, so "no path" is proven on small maps (here: a wall with one diagonal gap that
    the closed-supercover rule forbids)."""
    b = np.zeros((4, 4), bool)
    b[:2, 2] = True
    b[2:, 1] = True
    r = pp.plan(pp.GridMap(b), (0, 0), (3, 3), "any_angle")
    assert r.status is pp.Status.NO_PATH and r.extra["optimal"] and r.extra["exact_region_cells"] == 12


def test_bends_next_to_no_corner_cell():
    """A grazing bend: the best vertex lies far from the obstacle (the lattice pitfall)."""
    b = np.zeros((5, 101), bool)
    b[2, 50] = True
    grid = pp.GridMap(b)
    r = pp.plan(grid, (0, 0), (100, 3), "any_angle")
    check_answer(grid, (0, 0), (100, 3), r)
    assert r.length == pytest.approx(oracle_length(b, (0, 0), (100, 3)), abs=1e-9)


def test_straight_and_trivial_queries(open_grid):
    r = pp.plan(open_grid, (1, 2), (25, 17), "any_angle")
    assert r.path.tolist() == [[1, 2], [25, 17]] and r.length == pytest.approx(math.hypot(24, 15))
    r = pp.plan(open_grid, (4, 4), (4, 4), "any_angle")
    assert r.success and r.path.tolist() == [[4, 4]] and r.length == 0


def test_no_path_is_a_status():
    b = np.zeros((5, 5), bool)
    b[:, 2] = True
    r = pp.plan(pp.GridMap(b), (0, 0), (4, 4), "any_angle")
    assert r.status is pp.Status.NO_PATH and math.isinf(r.length) and r.reason


# ---------------------------------------------------------------- bad input
def test_bad_input_raises():
    b = np.zeros((6, 6), bool)
    b[2, 2] = True
    grid = pp.GridMap(b)
    with pytest.raises(pp.InvalidStart, match="inside an obstacle"):
        pp.plan(grid, (2, 2), (5, 5), "any_angle")
    with pytest.raises(pp.InvalidGoal, match="off the map"):
        pp.plan(grid, (0, 0), (6, 0), "any_angle")
    with pytest.raises(pp.InvalidParameter, match="cost layer"):
        pp.plan(grid.with_cost(np.full((6, 6), 2.0)), (0, 0), (5, 5), "any_angle")
    with pytest.raises(pp.InvalidParameter, match="refine_rounds"):
        AnyAngleParams(refine_rounds=-1)
    with pytest.raises(pp.InvalidParameter, match="no parameter"):
        pp.plan(grid, (0, 0), (5, 5), "any_angle", heuristic="octile")


# ---------------------------------------------------------------- preprocessing, cached on the map
def test_graph_is_built_once_per_map():
    grid = pp.plant_map(3)
    s, g = pp.plant_query(grid)
    first = pp.plan(grid, s, g, "any_angle")
    graph = corner_graph(grid)
    second = pp.plan(grid, s, g, "any_angle")
    assert corner_graph(grid) is graph and graph.kind == "ring" and graph.n_edges > 0
    assert second.extra["graph_build_s"] == first.extra["graph_build_s"] == graph.build_s
    assert second.extra["preprocess_s"] < graph.build_s + 1e-3
    assert second.path.tolist() == first.path.tolist()
    # an equal but distinct map has its own cache
    assert corner_graph(pp.plant_map(3)) is not graph


def test_dense_maps_fall_back_without_a_graph():
    """Above the cell limits: diagonal corner cells only, then Lazy Theta* plus refinement."""
    rng = np.random.default_rng(7)
    b = rng.random((40, 40)) < 0.15
    b[0, 0] = b[39, 39] = False
    grid = pp.GridMap(b)
    full = pp.plan(grid, (0, 0), (39, 39), "any_angle")
    theta = pp.plan(grid, (0, 0), (39, 39), "theta_star")
    n_ring = full.extra["graph_cells"]
    diagonal = pp.plan(grid, (0, 0), (39, 39), "any_angle", max_graph_cells=n_ring - 1)
    none = pp.plan(grid, (0, 0), (39, 39), "any_angle", max_graph_cells=3, max_diagonal_cells=3)
    assert (full.extra["graph"], diagonal.extra["graph"], none.extra["graph"]) == ("ring", "diagonal", "none")
    assert 0 < diagonal.extra["graph_cells"] < n_ring and none.extra["graph_cells"] == 0
    for r in (full, diagonal, none):
        check_answer(grid, (0, 0), (39, 39), r)
        assert r.length <= theta.length + 1e-9


@pytest.mark.parametrize("name", ["arena.map", "maze512-32-9.map", "Berlin_0_256.map"])
def test_movingai_scenarios_no_longer_than_grid_optimum(name, movingai_map, movingai_scen):
    grid = movingai_map(name)
    scen = movingai_scen(name)
    for s in scen[:: max(1, len(scen) // 8)][:8]:
        r = pp.plan(grid, s.start, s.goal, "any_angle")
        check_answer(grid, s.start, s.goal, r)
        assert r.length <= s.optimal_length + optimal_tol(s.optimal_length)
        assert r.length >= math.dist(s.start, s.goal) - 1e-9


def test_never_longer_than_lazy_theta_star_on_small_maps():
    """On maps of at most ``theta_check_cells`` cells an answer the exact stage did not prove is
    compared with Lazy Theta*'s, refined: never longer than it there, by construction. The first
    four are the queries where it was longer before (benchmarks/invariants.py, seeds 16 and 19,
    and the suite's run): the graph's route took the other side of an obstacle."""
    for seed, s, g in (
        (16031, (56, 88), (88, 5)),
        (16072, (3, 83), (84, 37)),
        (1000, (38, 68), (96, 83)),
        (19009, (18, 1), (1, 67)),
    ):
        grid = pp.plant_map(seed)
        r = pp.plan(grid, s, g, "any_angle")
        assert r.length <= pp.plan(grid, s, g, "theta_star").length + 1e-9, (seed, s, g)
        assert r.extra["theta_check_improved"]
        check_answer(grid, s, g, r)
    rng = np.random.default_rng(19)
    for seed in range(5):
        grid = pp.plant_map(seed)
        free = np.argwhere(~grid.blocked)[:, ::-1]
        for _ in range(20):
            a, b = free[rng.choice(len(free), 2, replace=False)]
            s, g = (int(a[0]), int(a[1])), (int(b[0]), int(b[1]))
            r = pp.plan(grid, s, g, "any_angle")
            assert r.length <= pp.plan(grid, s, g, "theta_star").length + 1e-9, (seed, s, g)
    off = pp.plan(pp.plant_map(1000), (38, 68), (96, 83), "any_angle", theta_check_cells=0)
    assert "theta_check_improved" not in off.extra


def test_region_size_counts_the_free_cells_of_the_ellipse():
    """Against numpy over every cell, with bounds on a cell's own sum (the rim) and below |s t|."""
    from petropath.anyangle._exact import region_size

    rng = np.random.default_rng(20)
    for _ in range(3000):
        h, w = (int(v) for v in rng.integers(1, 40, 2))
        blocked = rng.random((h, w)) < rng.uniform(0, 0.5)
        sx, tx = (int(v) for v in rng.integers(0, w, 2))
        sy, ty = (int(v) for v in rng.integers(0, h, 2))
        ys, xs = np.mgrid[0:h, 0:w]
        # sqrt(dx^2 + dy^2) as the kernels compute it: np.hypot rounds differently on the rim
        sums = np.sqrt((xs - sx) ** 2.0 + (ys - sy) ** 2.0) + np.sqrt((tx - xs) ** 2.0 + (ty - ys) ** 2.0)
        rim = float(sums[rng.integers(0, h), rng.integers(0, w)])
        d = math.hypot(tx - sx, ty - sy)
        for bound in (rim, rim + 1e-9, rim - 1e-9, rim + 1e-3, d * 1.01 + 0.5, d - 0.5, 1e-9, math.inf):
            want = int(((sums < bound - 1e-9) & ~blocked).sum()) if bound < math.inf else int((~blocked).sum())
            stop = int(rng.integers(1, 2 * h * w + 2))
            assert region_size(blocked, sx, sy, tx, ty, bound, stop) == min(want, stop)
