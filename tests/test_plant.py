"""The plant generator: maps the robot can drive (1,000 seeds), box-local inflation equal to the
whole-map EDT, the compiled reachability against scipy's labelling, and caution zones."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage

import petropath as pp
from petropath.errors import PlacementWarning
from petropath.local import place_temporary_obstacles
from petropath.maps import plant
from petropath.maps._connectivity import reachable


def _label_connected(blocked: np.ndarray, a, b) -> bool:
    """Independent oracle: scipy's 4-connected labelling of the free cells."""
    labels, _ = ndimage.label(~blocked)
    la, lb = labels[a[1], a[0]], labels[b[1], b[0]]
    return bool(la != 0 and la == lb)


def _snap(blocked: np.ndarray, cell) -> tuple[tuple[int, int], float]:
    """The nearest free cell (EDT indices, as the simulator snaps a blocked start or goal)."""
    x, y = cell
    if not blocked[y, x]:
        return cell, 0.0
    dist, idx = ndimage.distance_transform_edt(blocked, return_indices=True)
    return (int(idx[1][y, x]), int(idx[0][y, x])), float(dist[y, x])


def _drivable(grid: pp.GridMap, robot: pp.Robot) -> tuple[bool, float]:
    """Is the corner query connected on the map as the robot sees it; how far were the ends moved."""
    seen = grid.inflate(robot.inflation_m, border_is_obstacle=True).blocked
    start, goal = pp.plant_query(grid)
    (s, ds), (g, dg) = _snap(seen, start), _snap(seen, goal)
    return _label_connected(seen, s, g), max(ds, dg)


def test_thousand_seeds_drivable_for_the_default_robot():
    robot = pp.Robot()
    failures, worst_snap = [], 0.0
    for seed in range(1000):
        ok, snap = _drivable(pp.plant_map(seed), robot)
        worst_snap = max(worst_snap, snap)
        if not ok:
            failures.append(seed)
    assert failures == []
    # the simulator snaps a start up to 5 cells and a goal up to 3 cells to a free cell
    assert worst_snap <= math.sqrt(2) + 1e-9


# seeds whose maps on main failed placement (the maps differ now)
@pytest.mark.parametrize("seed", [0, 10, 13, 18, 28, 91, 256, 293])
def test_temporary_obstacles_can_always_be_placed(seed):
    grid = pp.plant_map(seed)
    start, goal = pp.plant_query(grid)
    scenario = place_temporary_obstacles(grid, start, goal, 3, seed=seed)
    assert scenario.known_map is grid and len(scenario.reference_path) > 1


@pytest.mark.parametrize(("radius", "size_m"), [(0.3, 10.0), (0.5, 20.0), (1.0, 50.0)])
def test_drivable_for_a_given_robot(radius, size_m):
    robot = pp.Robot(radius_m=radius, safety_m=0.1)
    for seed in range(15):
        grid = pp.plant_map(seed, width_m=size_m, height_m=size_m, robot=robot)
        assert _drivable(grid, robot)[0], seed


def test_robot_too_large_or_not_a_robot():
    with pytest.raises(pp.InvalidParameter, match="too large"):
        pp.plant_map(0, width_m=1.0, height_m=1.0, resolution_m=0.1, robot=pp.Robot(radius_m=0.5))
    with pytest.raises(pp.InvalidParameter, match="petropath.Robot"):
        pp.plant_map(0, robot="big")


def test_same_seed_same_map_and_the_look():
    a, b = pp.plant_map(5), pp.plant_map(5)
    assert a == b and a.name == "plant-5" and not a.has_cost
    fractions = [pp.plant_map(s).blocked.mean() for s in range(40)]
    assert 0.15 < float(np.mean(fractions)) < 0.35  # equipment, racks and hazards cover about a quarter
    big = pp.plant_map(3, width_m=50.0, height_m=50.0)
    s, g = pp.plant_query(big)
    assert (s, g) == ((10, 10), (490, 490))
    # start and goal corners are kept free: nothing within about 4 % of the side
    yy, xx = np.mgrid[0:500, 0:500]
    for x, y in (s, g):
        assert not big.blocked[(xx - x) ** 2 + (yy - y) ** 2 <= 18**2].any()


# ------------------------------------------------------------------ box-local pieces vs whole-map
@settings(max_examples=60, deadline=None)
@given(
    x0=st.floats(0, 30),
    y0=st.floats(0, 20),
    rw=st.floats(0.5, 15),
    rh=st.floats(0.5, 15),
    grow=st.floats(0, 6),
)
def test_rect_box_equals_whole_map_inflation(x0, y0, rw, rh, grow):
    h, w = 30, 40
    yy, xx = np.mgrid[0:h, 0:w]
    raw = (xx >= x0) & (xx < x0 + rw) & (yy >= y0) & (yy < y0 + rh)
    if not raw.any():
        return
    expected = pp.GridMap(raw).inflate(grow).blocked
    box = plant._rect_box(x0, y0, rw, rh, grow, h, w)
    got = np.zeros((h, w), bool)
    got[box.rows, box.cols] = box.mask
    np.testing.assert_array_equal(got, expected)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10_000), radius=st.sampled_from([0.0, 1.0, 1.5, 2.0, 2.9, 4.5, 9.0]))
def test_dilate_equals_gridmap_inflate(seed, radius):
    h, w = 25, 31
    rng = np.random.default_rng(seed)
    y0, x0 = int(rng.integers(0, h - 3)), int(rng.integers(0, w - 3))
    mask = rng.random((int(rng.integers(1, h - y0)), int(rng.integers(1, w - x0)))) < 0.3
    mask[0, 0] = True
    full = np.zeros((h, w), bool)
    full[y0 : y0 + mask.shape[0], x0 : x0 + mask.shape[1]] = mask
    out = plant._dilate(plant._Box(y0, x0, mask), radius, h, w)
    got = np.zeros((h, w), bool)
    got[out.rows, out.cols] = out.mask
    np.testing.assert_array_equal(got, pp.GridMap(full).inflate(radius).blocked)


def test_edge_band_equals_border_inflation():
    for radius in (0.5, 1.0, 2.0, 2.65, 3.0):
        empty = pp.GridMap(np.zeros((12, 17), bool))
        expected = empty.inflate(radius, border_is_obstacle=True).blocked
        np.testing.assert_array_equal(plant._edge_band(12, 17, radius), expected)


@settings(max_examples=80, deadline=None)
@given(seed=st.integers(0, 10_000), density=st.floats(0.2, 0.6), shape=st.sampled_from([(1, 9), (9, 1), (20, 33)]))
def test_reachable_agrees_with_labelling(seed, density, shape):
    rng = np.random.default_rng(seed)
    blocked = rng.random(shape) < density
    a = (int(rng.integers(0, shape[1])), int(rng.integers(0, shape[0])))
    b = (int(rng.integers(0, shape[1])), int(rng.integers(0, shape[0])))
    assert reachable(blocked, a, b) == _label_connected(blocked, a, b)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), density=st.floats(0.0, 0.5))
def test_coarse_to_fine_connectivity_is_exact(seed, density):
    """_Reach says connected exactly when the map itself is, through blocks and grown boxes."""
    rng = np.random.default_rng(seed)
    h, w = 300, 260
    check = np.zeros((h, w), bool)
    start, goal = (3, 3), (w - 4, h - 4)
    reach = plant._Reach(check, start, goal)
    for _ in range(6):
        y0, x0 = int(rng.integers(0, h - 10)), int(rng.integers(0, w - 10))
        box = plant._Box(y0, x0, rng.random((int(rng.integers(5, 120)), int(rng.integers(5, 120)))) < 0.5 + density)
        box = plant._Box(y0, x0, box.mask[: h - y0, : w - x0])
        box.mask[[0, -1], :] = True
        check[box.rows, box.cols] |= box.mask
        check[start[1], start[0]] = check[goal[1], goal[0]] = False
        reach.refresh(box.rows, box.cols)
        assert reach.connected() == _label_connected(check, start, goal)


# ------------------------------------------------------------------ caution zones
def test_caution_zones_off_by_default_and_leave_obstacles_alone():
    plain = pp.plant_map(4)
    zoned = pp.plant_map(4, caution_zones=5)
    assert plain.cost is None and zoned.has_cost
    np.testing.assert_array_equal(plain.blocked, zoned.blocked)
    free = zoned.cost[~zoned.blocked]
    levels = set(np.unique(free).tolist())
    assert levels <= {1.0} | {2.0 + 0.25 * k for k in range(9)} and len(levels) > 1
    assert np.all(zoned.cost[zoned.blocked] == 1.0)
    assert 0.02 < float((free > 1).mean()) < 0.9
    assert pp.plant_map(4, caution_zones=5) == zoned  # seeded
    assert not np.array_equal(pp.plant_map(4, caution_zones=6).cost, zoned.cost)
    with pytest.raises(pp.InvalidParameter, match="caution_zones"):
        pp.plant_map(0, caution_zones=-1)


def test_caution_zone_map_round_trips_through_files(tmp_path):
    grid = pp.plant_map(2, caution_zones=4)
    pp.save_map(grid, tmp_path / "z.npy")
    assert pp.load_map(tmp_path / "z.npy", resolution_m=grid.resolution_m, cost=True) == grid
    pp.save_map(grid, tmp_path / "z.yaml")
    back = pp.load_map(tmp_path / "z.yaml")
    np.testing.assert_array_equal(back.blocked, grid.blocked)
    np.testing.assert_allclose(back.cost, grid.cost, atol=3.0 / 504 + 1e-12)


def test_a_map_that_cannot_place_every_shape_says_so():
    with pytest.warns(PlacementWarning, match=r"placed \d+ of the 1504 shapes"):
        crowded = pp.plant_map(1, n_equipment=1500)
    assert crowded.blocked.any()
    with pytest.warns(PlacementWarning, match="placed 0 of the 16 shapes"):
        bare = pp.plant_map(1, max_tries=0)
    assert not bare.blocked.any()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for seed in range(20):  # the defaults place everything (300 seeds at 10 m, 60 at 50 m checked)
            pp.plant_map(seed)


@pytest.mark.parametrize(("size_m", "resolution_m"), [(0.5, 0.05), (0.6, 0.05), (1.0, 0.05), (1.0, 0.02), (2.0, 0.05)])
def test_corner_query_free_and_connected_on_small_or_fine_maps(size_m, resolution_m):
    # the robot stands several cells in from the corners there, and shapes buried the corners
    # themselves (10 x 10 at 5 cm: 50 of 225 small maps had a blocked or cut-off plant_query)
    for seed in range(25):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", PlacementWarning)  # tiny maps cannot place every shape
            grid = pp.plant_map(seed, width_m=size_m, height_m=size_m, resolution_m=resolution_m)
        start, goal = pp.plant_query(grid)
        assert _label_connected(grid.blocked, start, goal), (seed, start, goal)
