"""GridMap (immutability, coordinates, inflation, clearance) and the plant generator."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import petropath as pp


def random_grid(seed: int, shape=(12, 17), density=0.15, **kwargs) -> pp.GridMap:
    rng = np.random.default_rng(seed)
    return pp.GridMap(rng.random(shape) < density, **kwargs)


# ---------------------------------------------------------------- construction and immutability
def test_blocked_is_read_only_copy():
    arr = np.zeros((4, 6), bool)
    arr[1, 2] = True
    g = pp.GridMap(arr)
    assert g.blocked.dtype == bool and not g.blocked.flags.writeable
    with pytest.raises(ValueError):
        g.blocked[0, 0] = True
    arr[0, 0] = True  # the caller's array is not shared
    assert not g.blocked[0, 0]
    assert g.blocked[1, 2]
    assert (g.width, g.height, g.shape) == (6, 4, (4, 6))


def test_numeric_array_is_nonzero_blocked():
    g = pp.GridMap(np.array([[0, 2], [-1, 0]]))
    assert g.blocked.tolist() == [[False, True], [True, False]]
    assert g.free.tolist() == [[True, False], [False, True]]


@pytest.mark.parametrize("bad", [np.zeros(5, bool), np.zeros((0, 3), bool), np.zeros((2, 2, 2), bool)])
def test_bad_shapes(bad):
    with pytest.raises(pp.InvalidMap):
        pp.GridMap(bad)


def test_string_array_rejected():
    with pytest.raises(pp.InvalidMap, match="dtype"):
        pp.GridMap(np.array([["a", "b"]]))


def test_derived_arrays_read_only():
    g = random_grid(0)
    for arr in (g.clearance_cells, g.padded_blocked):
        with pytest.raises(ValueError):
            arr[0, 0] = 1


@pytest.mark.parametrize("planner", ["astar", "dijkstra", "theta_star"])
def test_planners_never_modify_the_map(planner):
    g = random_grid(3, shape=(20, 20), density=0.2)
    free = np.argwhere(~g.blocked)
    start, goal = tuple(free[0][::-1]), tuple(free[-1][::-1])
    before_blocked = g.blocked.copy()
    before_padded = g.padded_blocked.copy()
    before_clear = g.clearance_cells.copy()
    for _ in range(2):
        pp.plan(g, start, goal, planner)
        pp.plan(g, start, goal, planner, max_expansions=5)
    np.testing.assert_array_equal(g.blocked, before_blocked)
    np.testing.assert_array_equal(g.padded_blocked, before_padded)
    np.testing.assert_array_equal(g.clearance_cells, before_clear)


def test_equality_and_with_blocked():
    g = random_grid(1, resolution_m=0.5, origin_m=(1.0, 2.0))
    assert g == pp.GridMap(g.blocked, 0.5, (1.0, 2.0))
    assert g != pp.GridMap(g.blocked, 0.25, (1.0, 2.0))
    assert g != pp.GridMap(g.blocked, 0.5, (0.0, 2.0))
    assert g != pp.GridMap(~g.blocked, 0.5, (1.0, 2.0))
    h = g.with_blocked(np.zeros(g.shape, bool))
    assert h.resolution_m == 0.5 and h.origin_m == (1.0, 2.0) and not h.blocked.any()
    mask = np.zeros(g.shape, bool)
    mask[0, :] = True
    added = g.add_obstacles(mask)
    np.testing.assert_array_equal(added.blocked, g.blocked | mask)
    with pytest.raises(pp.InvalidMap):
        g.add_obstacles(np.zeros((2, 2), bool))


# ---------------------------------------------------------------- coordinates
def test_cell_world_conventions():
    g = pp.GridMap(np.zeros((3, 4), bool), resolution_m=0.5, origin_m=(10.0, -1.0))
    # bottom row (y = H - 1) sits just above the origin; the top row is highest (y up)
    assert g.cell_to_world((0, 2)) == pytest.approx((10.25, -0.75))
    assert g.cell_to_world((0, 0)) == pytest.approx((10.25, 0.25))
    assert g.cell_to_world((3, 0)) == pytest.approx((11.75, 0.25))
    assert g.size_m == (2.0, 1.5)
    # decreasing row index means increasing world y
    ys = [g.cell_to_world((1, y))[1] for y in range(3)]
    assert ys[0] > ys[1] > ys[2]


def test_cell_world_round_trip():
    g = pp.GridMap(np.zeros((7, 9), bool), resolution_m=0.1, origin_m=(-3.2, 4.7))
    cells = [(x, y) for x in range(9) for y in range(7)]
    for c in cells:
        assert g.world_to_cell(g.cell_to_world(c)) == c
        # any point inside the cell's square maps back to the cell
        wx, wy = g.cell_to_world(c)
        for ex, ey in ((-0.049, -0.049), (0.049, 0.049), (0.049, -0.049)):
            assert g.world_to_cell((wx + ex, wy + ey)) == c
    arr = g.cells_to_world(np.array(cells))
    np.testing.assert_allclose(arr, [g.cell_to_world(c) for c in cells])
    assert not g.in_bounds(g.world_to_cell((-3.3, 4.8)))
    assert not g.in_bounds(g.world_to_cell((-3.1, 4.6)))  # below the origin: off the bottom


# ---------------------------------------------------------------- inflation and clearance
def brute_clearance(blocked: np.ndarray) -> np.ndarray:
    """Distance from each cell centre to the nearest blocked centre, the outside ring blocked."""
    h, w = blocked.shape
    obstacles = [
        (x, y) for y in range(-1, h + 1) for x in range(-1, w + 1) if not (0 <= x < w and 0 <= y < h) or blocked[y, x]
    ]
    out = np.zeros((h, w))
    for y in range(h):
        for x in range(w):
            out[y, x] = min(math.hypot(x - ox, y - oy) for ox, oy in obstacles)
    return out


def brute_inflate(blocked: np.ndarray, radius_cells: float) -> np.ndarray:
    h, w = blocked.shape
    obstacles = np.argwhere(blocked)
    out = np.zeros_like(blocked)
    for y in range(h):
        for x in range(w):
            out[y, x] = any(math.hypot(x - ox, y - oy) <= radius_cells + 1e-12 for oy, ox in obstacles)
    return out


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_clearance_matches_brute_force(seed):
    g = random_grid(seed, shape=(9, 13), density=0.12, resolution_m=0.2)
    expected = brute_clearance(g.blocked)
    np.testing.assert_allclose(g.clearance_cells, expected, atol=1e-9)
    np.testing.assert_allclose(g.clearance_m, expected * 0.2, atol=1e-9)
    assert (g.clearance_cells[g.blocked] == 0).all()


def test_clearance_empty_map_is_border_distance():
    g = pp.GridMap(np.zeros((5, 7), bool))
    assert g.clearance_cells[2, 3] == pytest.approx(3.0)
    assert g.clearance_cells[0, 0] == pytest.approx(1.0)


@pytest.mark.parametrize("radius_m", [0.5, 1.0, math.sqrt(2), 2.0, 2.3, 3.0])
def test_inflate_matches_brute_force(radius_m):
    g = random_grid(7, shape=(11, 14), density=0.08, resolution_m=0.5)
    inflated = g.inflate(radius_m)
    expected = brute_inflate(g.blocked, radius_m / 0.5)
    np.testing.assert_array_equal(inflated.blocked, expected)
    assert inflated.resolution_m == g.resolution_m and inflated.origin_m == g.origin_m
    assert not np.array_equal(g.blocked, inflated.blocked) or radius_m < 0.5


def test_inflate_exact_radius_is_inclusive():
    b = np.zeros((7, 7), bool)
    b[3, 3] = True
    g = pp.GridMap(b, resolution_m=0.1)
    one = g.inflate(0.1).blocked  # 4-neighbours at distance exactly 1 cell
    assert one.sum() == 5 and one[3, 4] and one[2, 3] and not one[2, 2]
    diag = g.inflate(0.1 * math.sqrt(2)).blocked
    assert diag.sum() == 9


def test_inflate_border():
    g = pp.GridMap(np.zeros((6, 6), bool))
    assert g.inflate(1.0) is g or not g.inflate(1.0).blocked.any()
    edge = g.inflate(1.0, border_is_obstacle=True).blocked
    expected = np.ones((6, 6), bool)
    expected[1:-1, 1:-1] = False
    np.testing.assert_array_equal(edge, expected)


def test_inflate_zero_and_bad_radius():
    g = random_grid(4)
    assert g.inflate(0.0) == g
    for bad in (-0.1, float("nan"), float("inf"), "x"):
        with pytest.raises(pp.InvalidParameter):
            g.inflate(bad)


# ---------------------------------------------------------------- plant generator
def test_plant_same_seed_same_map():
    a, b = pp.plant_map(5), pp.plant_map(5)
    assert a == b
    assert a.name == "plant-5"


def test_plant_different_seeds_differ():
    maps = [pp.plant_map(s) for s in range(4)]
    for i in range(4):
        for j in range(i + 1, 4):
            assert not np.array_equal(maps[i].blocked, maps[j].blocked)


def test_plant_defaults():
    g = pp.plant_map(0)
    assert g.shape == (100, 100)
    assert g.resolution_m == pytest.approx(0.1)
    assert g.size_m == pytest.approx((10.0, 10.0))
    assert pp.plant_query(g) == ((2, 2), (98, 98))
    frac = g.blocked.mean()
    assert 0.05 < frac < 0.8, frac


@pytest.mark.parametrize("seed", range(12))
def test_plant_query_free_and_connected(seed):
    g = pp.plant_map(seed)
    s, t = pp.plant_query(g)
    assert g.is_free(s) and g.is_free(t)
    r = pp.plan(g, s, t, "astar")
    assert r.success, r.reason


def test_plant_large_variant():
    g = pp.plant_map(1, width_m=50, height_m=50)
    assert g.shape == (500, 500)
    assert g.resolution_m == pytest.approx(0.1)
    s, t = pp.plant_query(g)
    assert (s, t) == ((10, 10), (490, 490))
    assert g.blocked.any()
    assert pp.plan(g, s, t, "astar").success


def test_plant_custom_counts():
    empty = pp.plant_map(0, n_equipment=0, n_hazards=0, safety_distance_m=0)
    assert not empty.blocked.any()
    busy = pp.plant_map(0, n_equipment=20, n_hazards=6)
    assert busy.blocked.mean() > pp.plant_map(0, n_equipment=2, n_hazards=0).blocked.mean()


@pytest.mark.parametrize(
    "kwargs",
    [
        {"seed": -1},
        {"seed": 1.5},
        {"seed": "a"},
        {"width_m": 0},
        {"width_m": -10},
        {"height_m": 0},
        {"resolution_m": 0},
        {"resolution_m": -0.1},
        {"width_m": 0.5},  # fewer than 10 cells
        {"n_equipment": -1},
        {"n_hazards": 2.5},
        {"safety_distance_m": -0.1},
    ],
)
def test_plant_invalid_args(kwargs):
    with pytest.raises(pp.InvalidParameter):
        pp.plant_map(**kwargs)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10**6), radius_cells=st.floats(0.0, 5.0), density=st.floats(0.0, 0.4))
def test_inflate_blocks_exactly_the_cells_within_the_radius(seed, radius_cells, density):
    """Both inflation methods (a disc dilation for small radii, the EDT above) against brute force."""
    rng = np.random.default_rng(seed)
    blocked = rng.random((13, 17)) < density
    grid = pp.GridMap(blocked, resolution_m=0.1)
    got = grid.inflate(radius_cells * 0.1).blocked
    rows, cols = np.nonzero(blocked)
    yy, xx = np.mgrid[0:13, 0:17]
    want = blocked.copy()
    for r, c in zip(rows, cols, strict=True):
        want |= (xx - c) ** 2 + (yy - r) ** 2 <= (radius_cells + 1e-9) ** 2
    np.testing.assert_array_equal(got, want)


# ---------------------------------------------------------------- bad input to the map and its helpers


@pytest.mark.parametrize(
    "call,field",
    [
        (lambda: pp.GridMap([[0, 0], [1]]), "blocked"),
        (lambda: pp.GridMap(np.zeros((2, 2), bool), origin_m=(10**400, 0)), "origin_m"),
        (lambda: pp.GridMap(np.zeros((2, 2), bool), origin_m=(True, 0)), "origin_m"),
        (lambda: pp.GridMap(np.zeros((2, 2), bool)).with_cost([[1, 1], [1]]), "cost"),
        (lambda: pp.GridMap(np.zeros((2, 2), bool)).with_cost(10**400), "cost"),
        (lambda: pp.GridMap(np.zeros((2, 2), bool)).add_obstacles([[0, 0], [1]]), "cells_mask"),
    ],
)
def test_map_construction_raises_invalid_map(call, field) -> None:
    with pytest.raises(pp.InvalidMap, match=field) as e:
        call()
    assert e.value.field == field


@pytest.mark.parametrize("cell", [(1.5, 2.0), (True, 0), None, "x", {}, {1: 2, 3: 4}, (1, 2, 3), b"\x01\x02"])
def test_cell_helpers_refuse_what_is_not_a_cell(cell) -> None:
    g = pp.GridMap(np.zeros((4, 5), bool))
    for method in (g.in_bounds, g.is_free, g.cell_to_world):
        with pytest.raises(pp.InvalidQuery, match="must be a pair of integers"):
            method(cell)
    assert g.in_bounds((4, 3)) and not g.in_bounds((5, 0)) and not g.in_bounds((-1, 0))
    assert g.is_free(np.array([1, 1])) and not g.is_free((9, 9))
    assert g.cell_to_world((0.0, 3)) == (0.5, 0.5)


@pytest.mark.parametrize("point", [(float("nan"), 0.0), {}, None, "xy", (True, 0.0), (10**400, 0.0), {1.0, 2.0}])
def test_world_to_cell_refuses_what_is_not_a_point(point) -> None:
    g = pp.GridMap(np.zeros((4, 5), bool))
    with pytest.raises(pp.InvalidParameter, match="point_m") as e:
        g.world_to_cell(point)
    assert e.value.field == "point_m"
    assert g.world_to_cell(np.array([0.5, 0.5])) == (0, 3)


@pytest.mark.parametrize(
    "value", [None, {}, "ab", [[1.0, 2.0], [1.0]], [[np.nan, 0.0]], [True, False], [1.0, 2.0, 3.0]]
)
def test_vectorised_conversions_refuse_bad_arrays(value) -> None:
    g = pp.GridMap(np.zeros((4, 5), bool))
    with pytest.raises(pp.InvalidQuery, match="cells"):
        g.cells_to_world(value)
    with pytest.raises(pp.InvalidParameter, match="points_m"):
        g.world_to_cells(value)
    # what they took before still works: one pair, an (N, 2) array, an empty list
    assert g.cells_to_world([0, 3]).tolist() == [[0.5, 0.5]]
    assert g.world_to_cells(np.array([[0.5, 0.5]])).tolist() == [[0.0, 3.0]]
    assert g.cells_to_world([]).shape == (0, 2)


def test_inflate_border_flag_must_be_a_bool() -> None:
    g = pp.GridMap(np.eye(10, dtype=bool))
    with pytest.raises(pp.InvalidParameter, match="border_is_obstacle") as e:
        g.inflate(1.0, border_is_obstacle="no")
    assert e.value.field == "border_is_obstacle"
    assert g.inflate(1.0, border_is_obstacle=np.bool_(False)) is g.inflate(1.0)
