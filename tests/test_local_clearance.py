"""The one clearance module of local planning (ClearanceField) against brute force and its predecessor."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import petropath as pp
from petropath.local import ClearanceField


def brute_clearance(grid: pp.GridMap, xy: np.ndarray) -> np.ndarray:
    """Distance (m) from world points inside the map to the nearest blocked cell centre, the
    ring of cells around the map counted as blocked: every centre tried, no search radius."""
    blocked = np.pad(grid.blocked, 1, constant_values=True)
    rc = np.argwhere(blocked) - 1  # rows, cols in the unpadded frame
    centres = grid.cells_to_world(rc[:, ::-1])
    d = np.hypot(xy[:, None, 0] - centres[None, :, 0], xy[:, None, 1] - centres[None, :, 1])
    return d.min(axis=1)


def previous_clearance_at(grid: pp.GridMap, points_m: np.ndarray) -> np.ndarray:
    """``petropath.local.dwa.clearance_at`` as it was before the clearance module (numpy, verbatim)."""
    clear = grid.clearance_m
    p = np.asarray(points_m, dtype=float)
    r = grid.resolution_m
    h, w = grid.height, grid.width
    col = (p[..., 0] - grid.origin_m[0]) / r - 0.5
    row = h - (p[..., 1] - grid.origin_m[1]) / r - 0.5
    inside = (col >= 0) & (col <= w - 1) & (row >= 0) & (row <= h - 1)
    col = np.clip(col, 0, w - 1)
    row = np.clip(row, 0, h - 1)
    c0 = np.minimum(np.floor(col).astype(np.intp), max(w - 2, 0))
    r0 = np.minimum(np.floor(row).astype(np.intp), max(h - 2, 0))
    c1 = np.minimum(c0 + 1, w - 1)
    r1 = np.minimum(r0 + 1, h - 1)
    fc = col - c0
    fr = row - r0
    top = clear[r0, c0] * (1 - fc) + clear[r0, c1] * fc
    bottom = clear[r1, c0] * (1 - fc) + clear[r1, c1] * fc
    out = top * (1 - fr) + bottom * fr
    return np.where(inside, out, 0.0)


@st.composite
def small_maps(draw):
    h = draw(st.integers(1, 12))
    w = draw(st.integers(1, 12))
    density = draw(st.sampled_from([0.0, 0.1, 0.3, 0.6]))
    seed = draw(st.integers(0, 2**31 - 1))
    res = draw(st.sampled_from([0.05, 0.1, 0.25, 1.0]))
    origin = (draw(st.floats(-5, 5)), draw(st.floats(-5, 5)))
    blocked = np.random.default_rng(seed).random((h, w)) < density
    return pp.GridMap(blocked, resolution_m=res, origin_m=origin), seed


@settings(max_examples=60, deadline=None)
@given(small_maps(), st.floats(0.2, 6.0))
def test_exact_matches_brute_force_below_the_cap(case, cap_cells):
    grid, seed = case
    rng = np.random.default_rng(seed + 1)
    lo = np.array(grid.origin_m)
    size = np.array([grid.width, grid.height]) * grid.resolution_m
    pts = lo + rng.random((300, 2)) * size  # anywhere on the map, cell edges and corners included
    pts = np.vstack([pts, grid.cells_to_world(np.argwhere(np.ones(grid.shape))[:, ::-1])])  # and every centre
    cap = cap_cells * grid.resolution_m
    field = ClearanceField(grid)
    got = field.exact(pts, cap)
    want = brute_clearance(grid, pts)
    below = want < cap
    assert np.allclose(got[below], want[below], rtol=0, atol=1e-9)
    assert np.all(got[~below] >= cap - 1e-9)
    # the same points as a (..., 2) array of another shape
    assert np.array_equal(field.exact(pts.reshape(-1, 1, 2), cap), got.reshape(-1, 1))


@settings(max_examples=60, deadline=None)
@given(small_maps())
def test_bilinear_equals_the_previous_implementation(case):
    grid, seed = case
    rng = np.random.default_rng(seed + 2)
    lo = np.array(grid.origin_m) - grid.resolution_m
    size = (np.array([grid.width, grid.height]) + 2) * grid.resolution_m
    pts = lo + rng.random((400, 2)) * size  # on the map and a cell beyond its edges
    got = ClearanceField(grid).bilinear(pts)
    assert np.allclose(got, previous_clearance_at(grid, pts), rtol=0, atol=1e-12)


def test_uphill_points_away_from_the_obstacle_and_is_none_when_flat():
    blocked = np.zeros((21, 21), bool)
    blocked[10, 10] = True
    grid = pp.GridMap(blocked, resolution_m=0.1)
    field = ClearanceField(grid)
    c = np.array(grid.cell_to_world((10, 10)))
    for ang in np.linspace(0, 2 * np.pi, 12, endpoint=False):
        away = np.array([np.cos(ang), np.sin(ang)])
        p = c + 0.33 * away
        up = field.uphill(p)
        assert up is not None and abs(np.hypot(*up) - 1.0) < 1e-12
        assert up @ away > 0.9
    empty = pp.GridMap(np.zeros((5, 5), bool), resolution_m=0.1)  # only the border ring: symmetric centre
    assert ClearanceField(empty).uphill(empty.cell_to_world((2, 2))) is None


def test_clearance_field_rejects_bad_input():
    with pytest.raises(pp.InvalidMap, match="GridMap"):
        ClearanceField(np.zeros((3, 3), bool))
    field = ClearanceField(pp.plant_map(0))
    with pytest.raises(pp.InvalidParameter, match="cap_m"):
        field.exact(np.zeros((1, 2)), 0.0)
    with pytest.raises(pp.InvalidParameter, match=r"shape \(\.\.\., 2\)"):
        field.bilinear(np.zeros((4, 3)))
