"""The compiled path-metric cores against the NumPy/Python code they replaced (kept here as oracles).

``petropath._metrics_kernels`` must reproduce those implementations bit for bit: every map's
records (clearance, travel time) stay identical. Hypothesis draws polylines (grid paths, real
coordinates, points through grid vertices, off-map points) and maps with cost layers.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import petropath as pp
from helpers import PROPS, random_query
from petropath.geometry import segment_cells
from petropath.metrics import dense_cells, min_clearance_m, simplify_collinear, turn_angles_deg
from petropath.motion import PaperCornerModel, travel_time_s
from petropath.trajectory.profile import speed_plan
from petropath.trajectory.zones import arc_cuts, line_cuts


# ---------------------------------------------------------------- oracles: the replaced code
def oracle_dense_cells(path):
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    if len(p) == 0:
        return np.zeros((0, 2), np.int64)
    if len(p) == 1:
        return np.rint(p).astype(np.int64)
    return np.unique(np.concatenate([segment_cells(p[i], p[i + 1]) for i in range(len(p) - 1)]), axis=0)


def oracle_min_clearance_m(grid, path):
    cells = oracle_dense_cells(path)
    if len(cells) == 0:
        return float("nan")
    x = np.clip(cells[:, 0], 0, grid.width - 1)
    y = np.clip(cells[:, 1], 0, grid.height - 1)
    return float((grid.clearance_cells * grid.resolution_m)[y, x].min())


def oracle_finish(t, points_at):
    t = np.unique(np.concatenate([[0.0, 1.0], t[(t > 0.0) & (t < 1.0)]]))
    keep = np.concatenate([[True], np.diff(t) > 1e-12])
    t = t[keep]
    t[-1] = 1.0
    mid = points_at(0.5 * (t[:-1] + t[1:]))
    return t, np.rint(mid).astype(np.int64)


def oracle_line_cuts(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    ts = []
    for k in range(2):
        lo, hi = sorted((a[k], b[k]))
        if hi - lo > 0:
            lines = np.arange(math.ceil(lo - 0.5), math.floor(hi - 0.5) + 1) + 0.5
            ts.append((lines - a[k]) / (b[k] - a[k]))
    t = np.concatenate(ts) if ts else np.zeros(0)
    return oracle_finish(t, lambda u: a + u[:, None] * (b - a))


def oracle_travel_time(path, robot, res, corners, cost):
    """The old ``travel_time_s`` up to the speed plan (input checks and the profile unchanged)."""
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    keep = np.ones(len(p), bool)
    keep[1:] = np.hypot(*np.diff(p, axis=0).T) > 1e-12
    p = p[keep]
    n = len(p)
    if n == 1:
        return 0.0, None
    vmax = robot.max_speed_mps
    d = np.diff(p, axis=0)
    ang = np.arctan2(d[:, 1], d[:, 0])
    turns = np.degrees(np.abs((np.diff(ang) + np.pi) % (2 * np.pi) - np.pi)) if n >= 3 else np.zeros(0)
    vcap = np.full(n, vmax)
    vcap[0] = vcap[-1] = 0.0
    pause = np.zeros(n)
    for i, t in enumerate(turns, start=1):
        if corners is not None:
            vcap[i] = corners.cap_for_turn(t, vmax)
        elif t > 1e-6:
            if robot.min_turn_radius_m > 0:
                return math.inf, None
            vcap[i] = 0.0
            pause[i] = robot.pivot_time_s(math.radians(t))
    lengths, caps, jcaps, pauses, vertex_at = [], [], [0.0], [0.0], [0]
    if cost is not None:
        h, w = cost.shape
    for i in range(n - 1):
        seg = math.hypot(*(p[i + 1] - p[i])) * res
        if cost is None:
            cuts, piece_caps = np.array([0.0, 1.0]), np.array([vmax])
        else:
            cuts, cells = oracle_line_cuts(p[i], p[i + 1])
            piece_caps = vmax / cost[np.clip(cells[:, 1], 0, h - 1), np.clip(cells[:, 0], 0, w - 1)]
        for k in range(len(piece_caps)):
            lengths.append((cuts[k + 1] - cuts[k]) * seg)
            caps.append(piece_caps[k])
            jcaps.append(math.inf)
            pauses.append(0.0)
        jcaps[-1] = vcap[i + 1]
        pauses[-1] = pause[i + 1]
        vertex_at.append(len(lengths))
    plan = speed_plan(
        np.array(lengths), np.array(caps), np.array(jcaps), np.array(pauses), robot.max_accel_mps2, robot.max_decel_mps2
    )
    return plan.total_time_s, (plan, np.array(vertex_at), vcap)


def oracle_simplify_collinear(path, tol=1e-9):
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    if len(p) <= 1:
        return p.copy()
    step = np.diff(p, axis=0)
    keep = np.ones(len(p), bool)
    keep[1:] = np.any(np.abs(step) > tol, axis=1)
    idx = np.flatnonzero(keep)
    idx[-1] = len(p) - 1  # repeats of a vertex collapse onto the last of them
    q = p[idx]
    if len(q) <= 2:
        return q
    u, v = q[1:-1] - q[:-2], q[2:] - q[1:-1]
    cross = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    scale = np.maximum(1.0, np.hypot(u[:, 0], u[:, 1]) * np.hypot(v[:, 0], v[:, 1]))
    turn = (np.abs(cross) > tol * scale) | (np.sum(u * v, axis=1) < 0)
    return q[np.concatenate([[True], turn, [True]])]


# ---------------------------------------------------------------- strategies
coord = st.one_of(
    st.integers(-3, 20).map(float),  # grid vertices' cells
    st.integers(-7, 41).map(lambda k: k / 2.0),  # through grid vertices and cell edges
    st.floats(-3.0, 20.0, allow_nan=False, allow_infinity=False),
)
polyline = st.lists(st.tuples(coord, coord), min_size=1, max_size=12).map(lambda v: np.array(v, float))
MOVES = [(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1)]
grid_path = st.lists(st.sampled_from(MOVES), max_size=30).map(lambda s: np.cumsum([(5, 5), *s], axis=0).astype(float))
paths = st.one_of(polyline, grid_path)


@st.composite
def costed_map(draw):
    grid, _, _ = draw(random_query(max_side=16))
    seed = draw(st.integers(0, 2**32 - 1))
    cost = 1.0 + 4.0 * np.random.default_rng(seed).random(grid.blocked.shape)
    return grid.with_cost(cost) if draw(st.booleans()) else grid


robots = st.sampled_from(
    [pp.Robot(), pp.Robot(max_accel_mps2=0.3, max_yaw_rate_rps=0.5), pp.Robot(min_turn_radius_m=0.5)]
)


# ---------------------------------------------------------------- properties
@PROPS
@given(path=paths)
def test_dense_cells_equals_the_numpy_supercover(path):
    got = dense_cells(path)
    want = oracle_dense_cells(path)
    assert got.dtype == want.dtype and got.shape == want.shape
    assert np.array_equal(got, want)


@PROPS
@given(path=paths, tol=st.sampled_from([1e-9, 1e-3, 0.1]))
def test_simplify_collinear_and_turn_angles_are_bit_identical(path, tol):
    assert np.array_equal(simplify_collinear(path, tol), oracle_simplify_collinear(path, tol))
    q = oracle_simplify_collinear(path)
    want = np.zeros(0)
    if len(q) >= 3:
        d = np.diff(q, axis=0)
        ang = np.arctan2(d[:, 1], d[:, 0])
        deg = np.degrees(np.abs((np.diff(ang) + np.pi) % (2 * np.pi) - np.pi))
        want = deg[deg > 1e-6]
    assert np.array_equal(turn_angles_deg(path), want)


@PROPS
@given(grid=costed_map(), path=paths)
def test_min_clearance_is_bit_identical(grid, path):
    got, want = min_clearance_m(grid, path), oracle_min_clearance_m(grid, path)
    assert got == want or (math.isnan(got) and math.isnan(want))


@PROPS
@given(a=st.tuples(coord, coord), b=st.tuples(coord, coord))
def test_line_cuts_kernel_equals_numpy(a, b):
    (t, cells), (t0, cells0) = line_cuts(np.array(a), np.array(b)), oracle_line_cuts(a, b)
    assert np.array_equal(t, t0) and np.array_equal(cells, cells0)


@PROPS
@given(
    c=st.tuples(coord, coord),
    r=st.floats(0.1, 8.0),
    phi0=st.floats(-math.pi, math.pi),
    sweep=st.floats(-2 * math.pi, 2 * math.pi).filter(lambda s: abs(s) > 1e-3),
)
def test_arc_cuts_cleaning_equals_numpy(c, r, phi0, sweep):
    t, cells = arc_cuts(np.array(c), r, phi0, sweep)

    def at(u):
        phi = phi0 + u * sweep
        return np.array(c) + r * np.column_stack([np.cos(phi), np.sin(phi)])

    # the raw cut parameters, computed as arc_cuts does, then the old cleaning
    raw = []
    for k, trig in ((0, np.arccos), (1, np.arcsin)):
        lines = np.arange(math.ceil(c[k] - r - 0.5), math.floor(c[k] + r - 0.5) + 1) + 0.5
        base = trig(np.clip((lines - c[k]) / r, -1.0, 1.0))
        angles = np.concatenate([base, -base] if k == 0 else [base, math.pi - base])
        raw.append(((angles - phi0) * math.copysign(1.0, sweep)) % (2.0 * math.pi) / abs(sweep))
    t0, cells0 = oracle_finish(np.concatenate(raw), at)
    assert np.array_equal(t, t0) and np.array_equal(cells, cells0)


@PROPS
@given(
    grid=costed_map(),
    path=paths,
    robot=robots,
    res=st.sampled_from([1.0, 0.1, 0.05]),
    paper=st.booleans(),
)
def test_travel_time_and_profile_are_bit_identical(grid, path, robot, res, paper):
    corners = PaperCornerModel() if paper else None
    cost = grid.cost
    h, w = grid.shape
    if cost is not None and not (
        np.all((path[:, 0] >= -0.5) & (path[:, 0] <= w - 0.5) & (path[:, 1] >= -0.5) & (path[:, 1] <= h - 0.5))
    ):  # a path off its cost layer is refused (it was priced by clipping to the edge)
        with pytest.raises(pp.InvalidParameter, match="off the"):
            travel_time_s(path, robot, res, corners=corners, cost=cost)
        return
    got = travel_time_s(path, robot, res, corners=corners, cost=cost, return_profile=True)
    want, parts = oracle_travel_time(path, robot, res, corners, cost)
    assert got[0] == want
    if parts is not None:
        plan, vertex_at, vcap = parts
        assert np.array_equal(got[1].vertex_speed_mps, plan.junction_speed_mps[vertex_at])
        assert np.array_equal(got[1].vertex_cap_mps, vcap)


def test_a_plant_route_keeps_its_metrics():
    """A real 500 x 500 plant answer: the record's clearance and travel time unchanged."""
    grid = pp.plant_map(1, width_m=50, height_m=50)
    free = np.argwhere(grid.free)
    r = pp.plan(grid, tuple(free[0][::-1]), tuple(free[-1][::-1]), "astar")
    assert r.success
    assert np.array_equal(dense_cells(r.path), oracle_dense_cells(r.path))
    assert min_clearance_m(grid, r.path) == oracle_min_clearance_m(grid, r.path)
    assert travel_time_s(r.path, None, grid.resolution_m) == oracle_travel_time(r.path, pp.Robot(), 0.1, None, None)[0]
