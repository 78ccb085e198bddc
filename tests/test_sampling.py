"""Sampling planners: rrt, rrt_connect, rrt_star (petropath.planners.sampling)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage

import petropath as pp
from helpers import random_query
from petropath.errors import InvalidGoal, InvalidParameter, InvalidStart
from petropath.geometry import path_is_free
from petropath.metrics import path_length
from petropath.planners.sampling import RRTParams, RRTStarParams, SamplingParams, same_component, shortcut_path
from petropath.planners.sampling.grow import ALG_CONNECT, ALG_RRT, ALG_STAR, grow
from petropath.planners.sampling.tree import add_node, near, nearest, new_tree
from petropath.search._common import ST_SUCCESS

PLANNERS = ("rrt", "rrt_connect", "rrt_star")


def _check_result(grid: pp.GridMap, r: pp.PlanResult, start, goal) -> None:
    """Everything a successful sampling result must satisfy."""
    assert r.status is pp.Status.SUCCESS, r.reason
    assert r.path.dtype == np.float64 and r.path.ndim == 2 and r.path.shape[1] == 2
    assert tuple(r.path[0]) == tuple(map(float, start))
    assert tuple(r.path[-1]) == tuple(map(float, goal))
    assert path_is_free(grid.blocked, r.path)
    assert r.length == pytest.approx(path_length(r.path))
    assert r.cost == r.length
    assert r.length_m == pytest.approx(r.length * grid.resolution_m)
    np.testing.assert_allclose(r.path_m, grid.cells_to_world(r.path))
    assert r.length >= math.dist(start, goal) - 1e-9
    assert r.explored.shape == grid.shape and r.explored.dtype == bool
    assert r.explored[start[1], start[0]]
    assert not (r.explored & grid.blocked).any()  # every node lies on free cells
    assert r.expanded >= 1
    assert r.time_s >= 0


def _open(h: int = 60, w: int = 60) -> pp.GridMap:
    return pp.GridMap(np.zeros((h, w), bool))


# --------------------------------------------------------------------------- registry and params
def test_registered_with_their_params():
    planners = pp.available_planners()
    assert planners["rrt"].params_type is RRTParams
    assert planners["rrt_connect"].params_type is SamplingParams
    assert planners["rrt_star"].params_type is RRTStarParams


@pytest.mark.parametrize(
    "kw, fragment",
    [
        ({"step_m": 0}, "step_m must be a number in (0"),
        ({"step_m": -1.0}, "step_m"),
        ({"step_m": "far"}, "step_m"),
        ({"goal_bias": 1.5}, "goal_bias must be a number in [0, 1]"),
        ({"goal_bias": -0.01}, "goal_bias"),
        ({"max_iterations": 0}, "max_iterations must be an integer in [1, 1000000]"),
        ({"max_iterations": 2.5}, "max_iterations"),
        ({"max_iterations": 10**7}, "max_iterations"),
        ({"time_limit_s": 0}, "time_limit_s must be a number in (0"),
        ({"seed": -1}, "seed must be an integer in [0, 4294967295]"),
        ({"seed": 2**32}, "seed"),
        ({"seed": 1.5}, "seed"),
        ({"smooth": "yes"}, "smooth must be True or False"),
        ({"smooth_iterations": -1}, "smooth_iterations must be an integer in [0"),
        ({"goal_tolerance_m": -0.1}, "goal_tolerance_m must be a number in [0"),
        ({"rewire_radius_m": 0.0}, "rewire_radius_m must be a number in (0"),
        ({"rewire_factor": 0}, "rewire_factor must be a number in (0, 100]"),
        ({"rewire_factor": float("nan")}, "rewire_factor"),
    ],
)
def test_bad_params_raise_with_range(kw, fragment):
    with pytest.raises(InvalidParameter) as err:
        RRTStarParams(**kw)
    assert fragment in str(err.value)


def test_params_belong_to_their_planner():
    g = _open(10, 10)
    with pytest.raises(InvalidParameter, match="goal_tolerance_m"):
        pp.plan(g, (0, 0), (9, 9), planner="rrt_connect", goal_tolerance_m=0.5)
    with pytest.raises(InvalidParameter, match="rewire_radius_m"):
        pp.plan(g, (0, 0), (9, 9), planner="rrt", rewire_radius_m=0.5)


def test_step_too_small_for_the_map_is_rejected():
    g = pp.GridMap(np.zeros((10, 10), bool), resolution_m=1.0)
    with pytest.raises(InvalidParameter, match="at least 0.05 cells"):
        pp.plan(g, (0, 0), (9, 9), planner="rrt", step_m=0.01)


def test_params_are_frozen_and_converted():
    p = RRTStarParams(step_m=1, max_iterations=10.0, seed=3.0)
    assert isinstance(p.step_m, float) and p.max_iterations == 10 and isinstance(p.max_iterations, int)
    with pytest.raises(AttributeError):
        p.step_m = 2.0  # type: ignore[misc]
    g = pp.GridMap(np.zeros((4, 4), bool), resolution_m=0.1)
    assert p.step_cells(g) == pytest.approx(10.0)
    assert SamplingParams().step_cells(g) == 5.0
    assert RRTParams(step_m=0.3).tolerance_cells(g, 3.0) == 3.0
    assert RRTParams(goal_tolerance_m=0.2).tolerance_cells(g, 3.0) == pytest.approx(2.0)


# --------------------------------------------------------------------------- query validation
@pytest.mark.parametrize("planner", PLANNERS)
def test_blocked_or_off_map_endpoints_raise(planner):
    b = np.zeros((8, 8), bool)
    b[3, 3] = True
    g = pp.GridMap(b)
    with pytest.raises(InvalidStart):
        pp.plan(g, (3, 3), (7, 7), planner=planner)
    with pytest.raises(InvalidGoal):
        pp.plan(g, (0, 0), (3, 3), planner=planner)
    with pytest.raises(InvalidStart):
        pp.plan(g, (-1, 0), (7, 7), planner=planner)
    with pytest.raises(InvalidGoal):
        pp.plan(g, (0, 0), (8, 2), planner=planner)


@pytest.mark.parametrize("planner", PLANNERS)
def test_start_is_goal(planner):
    g = _open(5, 5)
    r = pp.plan(g, (2, 1), (2, 1), planner=planner)
    assert r.success and r.path.tolist() == [[2.0, 1.0]] and r.length == 0.0


# --------------------------------------------------------------------------- collision-free paths
@pytest.mark.parametrize("planner", PLANNERS)
@pytest.mark.parametrize("map_seed", [0, 1, 2, 3])
def test_plant_maps_collision_free_over_seeds(planner, map_seed):
    grid = pp.plant_map(map_seed)
    start, goal = pp.plant_query(grid)
    iters = 3000 if planner == "rrt_star" else 20000
    for seed in range(4):
        for smooth in (False, True):
            r = pp.plan(grid, start, goal, planner=planner, seed=seed, max_iterations=iters, smooth=smooth)
            _check_result(grid, r, start, goal)


def test_custom_steps_and_tolerances_stay_collision_free():
    grid = pp.plant_map(5)
    start, goal = pp.plant_query(grid)
    for step_m, tol in [(0.15, 0.0), (1.5, 0.05), (3.0, None)]:
        for planner in PLANNERS:
            kw = {} if planner == "rrt_connect" else {"goal_tolerance_m": tol}
            r = pp.plan(grid, start, goal, planner=planner, step_m=step_m, max_iterations=20000, **kw)
            _check_result(grid, r, start, goal)
            edges = np.hypot(*np.diff(r.path, axis=0).T)
            limit = step_m / grid.resolution_m
            # tree edges are at most one step; rrt's last edge may jump the goal tolerance
            assert (edges[:-1] <= limit + 1e-9).all()


@st.composite
def sampling_query(draw):
    grid, start, goal = draw(random_query(min_side=6, max_side=36, max_density=0.4))
    return grid, start, goal, draw(st.sampled_from(PLANNERS)), draw(st.integers(0, 1000))


@settings(deadline=None, max_examples=80)
@given(sampling_query())
def test_random_maps(q):
    grid, start, goal, planner, seed = q
    r = pp.plan(grid, start, goal, planner=planner, seed=seed, max_iterations=3000, step_m=2.0, smooth=seed % 2 == 0)
    labels, _ = ndimage.label(~grid.blocked)
    connected = labels[start[1], start[0]] == labels[goal[1], goal[0]]
    if not connected:
        assert r.status is pp.Status.NO_PATH and r.expanded == 0
    elif r.success:
        _check_result(grid, r, start, goal)
    else:
        assert r.status is pp.Status.ITERATION_LIMIT and len(r.path) == 0 and r.length == math.inf


# --------------------------------------------------------------------------- reproducibility
@pytest.mark.parametrize("planner", PLANNERS)
def test_fixed_seed_reproducible_and_seeds_differ(planner):
    grid = pp.plant_map(1)
    start, goal = pp.plant_query(grid)
    kw = {"max_iterations": 2000, "smooth": True, "smooth_iterations": 50}
    a = pp.plan(grid, start, goal, planner=planner, seed=7, **kw)
    b = pp.plan(grid, start, goal, planner=planner, seed=7, **kw)
    assert a.success and np.array_equal(a.path, b.path) and a.expanded == b.expanded
    assert np.array_equal(a.explored, b.explored)
    raw = [pp.plan(grid, start, goal, planner=planner, seed=s, max_iterations=2000) for s in range(4)]
    assert len({r.path.tobytes() for r in raw}) > 1
    fresh = pp.plan(grid, start, goal, planner=planner, seed=None, max_iterations=2000)
    assert fresh.success and 0 <= fresh.extra["seed"] < 2**32


# --------------------------------------------------------------------------- RRT* optimality
def test_rrt_star_improves_with_iterations_towards_straight_line():
    grid = _open(60, 60)
    start, goal = (2, 2), (57, 57)
    straight = math.dist(start, goal)
    medians = []
    for iters in (200, 1000, 5000):
        lengths = [
            pp.plan(grid, start, goal, planner="rrt_star", max_iterations=iters, seed=s).length for s in range(7)
        ]
        medians.append(float(np.median(lengths)))
    assert medians[0] >= medians[1] >= medians[2]
    assert medians[0] > medians[2] + 1.0  # a real improvement, not noise
    assert medians[2] <= 1.01 * straight


def test_rrt_star_never_longer_than_rrt_with_same_samples():
    # Same seed, same samples, same node positions: rewiring can only shorten the goal branch.
    for map_seed in (0, 2):
        grid = pp.plant_map(map_seed)
        start, goal = pp.plant_query(grid)
        for seed in range(5):
            rrt = pp.plan(grid, start, goal, planner="rrt", seed=seed, max_iterations=4000)
            star = pp.plan(grid, start, goal, planner="rrt_star", seed=seed, max_iterations=4000)
            assert rrt.success and star.success
            assert star.length <= rrt.length + 1e-9
            assert star.extra["first_solution_iteration"] == rrt.extra["iterations"]


def test_rrt_star_fixed_radius_and_shrinking_radius_both_work():
    grid = pp.plant_map(3)
    start, goal = pp.plant_query(grid)
    for kw in ({"rewire_radius_m": 1.0}, {"rewire_factor": 3.0}, {"rewire_factor": 0.5}):
        r = pp.plan(grid, start, goal, planner="rrt_star", max_iterations=3000, seed=1, **kw)
        _check_result(grid, r, start, goal)


# --------------------------------------------------------------------------- no path / limits
@pytest.mark.parametrize("planner", PLANNERS)
def test_no_path_is_reported_before_sampling(planner):
    b = np.zeros((40, 40), bool)
    b[:, 20] = True
    r = pp.plan(pp.GridMap(b), (2, 2), (37, 37), planner=planner, max_iterations=10**6)
    assert r.status is pp.Status.NO_PATH
    assert "4-connected components" in r.reason
    assert r.expanded == 0 and len(r.path) == 0 and r.length == math.inf and not r


@pytest.mark.parametrize("planner", PLANNERS)
def test_diagonal_pinch_is_no_path(planner):
    # The two free regions touch only at a grid vertex: the supercover rule forbids passing it.
    b = np.zeros((10, 10), bool)
    b[:5, 5:] = True
    b[5:, :5] = True
    g = pp.GridMap(b)
    assert not same_component(g, (1, 1), (8, 8))
    assert pp.plan(g, (1, 1), (8, 8), planner=planner).status is pp.Status.NO_PATH


def _narrow_passage() -> pp.GridMap:
    b = np.zeros((60, 60), bool)
    b[:, 30] = True
    b[45, 30] = False  # a one-cell door
    return pp.GridMap(b)


@pytest.mark.parametrize("planner", PLANNERS)
def test_iteration_limit_status(planner):
    r = pp.plan(_narrow_passage(), (2, 2), (57, 2), planner=planner, max_iterations=5, seed=0)
    assert r.status is pp.Status.ITERATION_LIMIT
    assert "iteration limit of 5" in r.reason and len(r.path) == 0
    assert r.extra["iterations"] == 5


@pytest.mark.parametrize("planner", PLANNERS)
def test_timeout_status(planner):
    r = pp.plan(_narrow_passage(), (2, 2), (57, 2), planner=planner, max_iterations=10**6, time_limit_s=1e-9)
    assert r.status is pp.Status.TIMEOUT and "time limit" in r.reason


@pytest.mark.parametrize("planner", PLANNERS)
def test_narrow_door_is_found_with_enough_samples(planner):
    g = _narrow_passage()
    r = pp.plan(g, (2, 2), (57, 2), planner=planner, max_iterations=200_000, seed=0, step_m=3.0)
    _check_result(g, r, (2, 2), (57, 2))
    assert (np.abs(r.path[:, 0] - 30) < 30).all()


# --------------------------------------------------------------------------- smoothing
@pytest.mark.parametrize("planner", PLANNERS)
def test_smoothing_never_lengthens(planner):
    for map_seed in (0, 4):
        grid = pp.plant_map(map_seed)
        start, goal = pp.plant_query(grid)
        for seed in range(5):
            raw = pp.plan(grid, start, goal, planner=planner, seed=seed, max_iterations=2000)
            sm = pp.plan(grid, start, goal, planner=planner, seed=seed, max_iterations=2000, smooth=True)
            _check_result(grid, sm, start, goal)
            assert sm.length <= raw.length + 1e-9
            assert sm.extra["unsmoothed_length"] == pytest.approx(raw.length)
            assert len(sm.path) <= len(raw.path) + 2 * sm.params.smooth_iterations


@settings(deadline=None, max_examples=40)
@given(st.integers(0, 50), st.integers(0, 300), st.integers(0, 2**32 - 1))
def test_shortcut_path_on_grid_paths(map_seed, iterations, seed):
    grid = pp.plant_map(map_seed % 6)
    start, goal = pp.plant_query(grid)
    path = pp.plan(grid, start, goal, planner="astar").path.astype(float)
    out = shortcut_path(grid, path, iterations=iterations, seed=seed)
    assert path_is_free(grid.blocked, out)
    assert path_length(out) <= path_length(path) + 1e-9
    assert tuple(out[0]) == tuple(path[0]) and tuple(out[-1]) == tuple(path[-1])


def test_shortcut_keeps_a_path_hugging_an_obstacle_free():
    b = np.zeros((9, 9), bool)
    b[2:7, 4] = True
    g = pp.GridMap(b)
    path = np.array([[1.0, 4.0], [3.0, 1.0], [5.0, 1.0], [7.0, 4.0]])
    assert path_is_free(b, path)
    out = shortcut_path(g, path, iterations=500, seed=3)
    assert path_is_free(b, out) and path_length(out) <= path_length(path)
    assert not path_is_free(b, np.array([[1.0, 4.0], [7.0, 4.0]]))  # the wall forbids the chord


# --------------------------------------------------------------------------- compiled helpers
def test_bucket_nearest_and_radius_match_brute_force():
    rng = np.random.default_rng(0)
    h, w, cap, bs = 50, 70, 3000, 1.3
    tree = new_tree(1, cap, w, h, bs)
    pts = np.column_stack([rng.uniform(-0.5, w - 0.5, cap), rng.uniform(-0.5, h - 0.5, cap)])
    pts[:300] = pts[:300] * 0.1  # a dense clump in one corner
    out = np.empty(cap, np.int32)
    for i, (x, y) in enumerate(pts):
        add_node(tree, 0, x, y, i - 1, 0.0)
        if i % 97 == 0 or i in (1, 5, 33, 34, 40):
            for qx, qy in rng.uniform(-0.5, [w - 0.5, h - 0.5], (5, 2)):
                d = np.hypot(pts[: i + 1, 0] - qx, pts[: i + 1, 1] - qy)
                j = nearest(tree, 0, qx, qy)
                assert d[j] == d.min()
                rad = rng.uniform(0.1, 6.0)
                k = near(tree, 0, qx, qy, rad, out)
                assert set(out[:k].tolist()) == set(np.flatnonzero(d <= rad).tolist())


@pytest.mark.parametrize("alg", [ALG_RRT, ALG_CONNECT, ALG_STAR])
def test_tree_costs_and_edges_are_consistent(alg):
    # After all the rewiring, each node's cost is its parent's plus the edge, and every edge is free.
    grid = pp.plant_map(0)
    start, goal = pp.plant_query(grid)
    blocked = grid.blocked
    gamma = 1.1 * 2 * math.sqrt(1.5 * (~blocked).sum() / math.pi)
    status, its, first, path, tree = grow(
        blocked, alg, *map(float, start), *map(float, goal),
        5.0, 0.05, 5.0, 3000, 0.0, 11, 0.0, gamma, 4 * 3000 + 16, 1.0,
    )  # fmt: skip
    assert status == ST_SUCCESS and path_is_free(blocked, path)
    X, Y, P, C, N = tree.x, tree.y, tree.parent, tree.cost, tree.count
    for t in range(len(N)):
        n = int(N[t])
        assert P[t, 0] == -1 and C[t, 0] == 0.0
        par = P[t, 1:n]
        assert ((par >= 0) & (par < np.arange(1, n)) | (alg == ALG_STAR)).all()
        edge = np.hypot(X[t, 1:n] - X[t, par], Y[t, 1:n] - Y[t, par])
        np.testing.assert_allclose(C[t, 1:n], C[t, par] + edge, rtol=1e-9, atol=1e-9)
        for i in range(1, n, 7):
            assert path_is_free(blocked, [[X[t, i], Y[t, i]], [X[t, P[t, i]], Y[t, P[t, i]]]])
    if alg == ALG_STAR:
        assert its == 3000
        # the returned path is the cheapest goal connection: no node within reach beats it
        length = path_length(path)
        n = int(N[0])
        d_goal = np.hypot(X[0, :n] - goal[0], Y[0, :n] - goal[1])
        reach = np.flatnonzero(d_goal <= 5.0)
        best = min(
            C[0, i] + d_goal[i] for i in reach if path_is_free(blocked, [[X[0, i], Y[0, i]], list(map(float, goal))])
        )
        assert length == pytest.approx(best)


def test_rrt_connect_tree_capacity_ends_the_search():
    # max_iterations=3 caps each tree at 4 * 3 + 16 = 28 nodes; one greedy connect needs ~140.
    g = pp.GridMap(np.zeros((100, 100), bool), resolution_m=1.0)
    r = pp.plan(g, (0, 0), (99, 99), planner="rrt_connect", step_m=1.0, max_iterations=3, goal_bias=0.0)
    assert r.status is pp.Status.ITERATION_LIMIT and "capacity" in r.reason
    assert r.expanded <= 2 * 28


@pytest.mark.parametrize("planner", ["rrt", "rrt_connect", "rrt_star"])
def test_sampling_planners_refuse_a_cost_layer(planner):
    # they minimise length: on a map whose middle costs 5x they reported cost = length (26 for rrt,
    # where no path costs less than 59)
    cost = np.ones((20, 20))
    cost[:, 5:15] = 5.0
    grid = pp.GridMap(np.zeros((20, 20), bool), cost=cost)
    with pytest.raises(pp.InvalidParameter, match=f"{planner} minimises length.*cost layer"):
        pp.plan(grid, (0, 10), (19, 10), planner=planner)


def test_fresh_entropy_records_the_seed_it_drew():
    grid = pp.plant_map(2)
    first = pp.plan(grid, *pp.plant_query(grid), planner="rrt", seed=None)
    seed = first.to_record()["params"]["seed"]
    assert isinstance(seed, int) and first.extra["seed"] == seed
    again = pp.plan(grid, *pp.plant_query(grid), planner="rrt", seed=seed)
    assert np.array_equal(again.path, first.path)
