"""Travel-time models: the paper's corner formulas (eqs. 9-18), its corner rule as an option, and the
physical robot driving a polyline (stop and pivot at every corner)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import petropath as pp
from helpers import rest_to_rest
from petropath.errors import InvalidParameter
from petropath.maps.plant import plant_query
from petropath.metrics import path_length
from petropath.motion import (
    SQRT2,
    PaperCornerModel,
    paper_braking_time,
    paper_crossover_braking_distance,
    paper_robot,
    paper_scenario_paths,
    paper_t_before,
    paper_t_later,
    paper_time_saving,
    path_travel_time_s,
    travel_time_s,
)


# ----------------------------------------------------------------------------- the paper's formulas
def test_paper_formulas_by_regime():
    v0 = 2.0
    assert paper_braking_time(1.5, v0) == pytest.approx(1.5)  # eq. 11: 2x / v0
    assert paper_t_before(5.0, v0) == pytest.approx(20.0 / v0)  # eq. 13
    assert paper_t_later(5.0, v0) == pytest.approx((10.0 + 2 * SQRT2 - 2) / v0)  # eq. 14
    assert paper_t_before(3.0, v0) == pytest.approx(12.0 / v0)  # eq. 15
    assert paper_t_later(3.0, v0) == pytest.approx((4.0 + 2 * SQRT2) / v0)  # eq. 16
    assert paper_t_before(1.0, v0) == pytest.approx(6.0 / v0)  # eq. 17
    assert paper_t_later(1.0, v0) == pytest.approx((2.0 + 2 * SQRT2) / v0)  # eq. 18


def test_paper_formulas_are_continuous_at_x_3():
    """Eq. 15 = eq. 13 = eq. 17 at x = 3 (12/v0 = 4x/v0 = (3x+3)/v0); eq. 14 = eq. 16 there."""
    v0 = 1.7
    for f in (paper_t_before, paper_t_later):
        assert f(3.0 - 1e-9, v0) == pytest.approx(f(3.0, v0), abs=1e-7)
        assert f(3.0 + 1e-9, v0) == pytest.approx(f(3.0, v0), abs=1e-7)
    assert paper_t_before(3.0, v0) == pytest.approx(4 * 3.0 / v0)


def test_crossover_sweep():
    """The 135-degree path is faster exactly when x > sqrt(2) - 1 (for any v0)."""
    xc = paper_crossover_braking_distance()
    assert xc == pytest.approx(math.sqrt(2) - 1)
    for v0 in (0.3, 1.0, 4.0):
        for x in np.linspace(1e-3, 10.0, 2001):
            saving = paper_time_saving(float(x), v0)
            if x > xc + 1e-9:
                assert saving > 0, (x, v0)
            elif x < xc - 1e-9:
                assert saving < 0, (x, v0)
        assert paper_time_saving(xc, v0) == pytest.approx(0.0, abs=1e-12)
        assert paper_time_saving(xc * (1 + 1e-6), v0) > 0
        assert paper_time_saving(xc * (1 - 1e-6), v0) < 0


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), "3"])
def test_paper_formulas_reject_bad_input(bad):
    with pytest.raises(InvalidParameter, match=r"\(0, inf\]"):
        paper_t_before(bad, 1.0)
    with pytest.raises(InvalidParameter):
        paper_t_later(1.0, bad)


# ----------------------------------------------------------------------------- general model
def robot(vmax=0.5, a=0.5, d=1.0, **kw):
    return pp.Robot(max_speed_mps=vmax, max_accel_mps2=a, max_decel_mps2=d, **kw)


def test_corner_model_defaults_and_validation():
    c = PaperCornerModel()
    assert c.cap_for_turn(30, 1.0) == 1.0  # None means no slow-down at 45 degrees
    assert c.cap_for_turn(90, 1.0) == 0.0 and c.cap_for_turn(120, 1.0) == 0.0
    assert c.cap_for_turn(0, 0.7) == 0.7
    with pytest.raises(InvalidParameter, match=r"cap_45_mps must be a number in \[0, 100"):
        PaperCornerModel(cap_45_mps=-1.0)
    with pytest.raises(InvalidParameter, match=r"cap_90_mps must be a number in \[0, 0.5\]"):
        PaperCornerModel(cap_45_mps=0.5, cap_90_mps=0.6)
    with pytest.raises(InvalidParameter, match=r"cap_over_90_mps must be a number in \[0, 0.2\]"):
        PaperCornerModel(cap_90_mps=0.2, cap_over_90_mps=0.3)
    with pytest.raises(InvalidParameter, match="resolution_m"):
        travel_time_s([[0, 0], [1, 0]], pp.Robot(), 0.0)
    with pytest.raises(InvalidParameter, match="Robot"):
        travel_time_s([[0, 0], [1, 0]], {"max_speed_mps": 1.0})
    with pytest.raises(InvalidParameter, match="PaperCornerModel"):
        travel_time_s([[0, 0], [1, 0]], pp.Robot(), corners="paper")


@pytest.mark.parametrize(
    ("L", "vmax", "a", "d"),
    [(10.0, 1.0, 0.5, 0.5), (10.0, 1.0, 0.5, 2.0), (0.3, 1.0, 0.5, 0.5), (2.0, 3.0, 1.0, 0.25), (1.0, 1.0, 1.0, 1.0)],
)
def test_straight_line_is_the_closed_form(L, vmax, a, d):
    k = robot(vmax, a, d)
    # in metres, split into collinear vertices (which must not slow the robot), and in cells
    assert travel_time_s([[0, 0], [L, 0]], k) == pytest.approx(rest_to_rest(L, vmax, a, d), rel=1e-12)
    pts = np.column_stack([np.linspace(0, L, 7), np.zeros(7)])
    assert travel_time_s(pts, k) == pytest.approx(rest_to_rest(L, vmax, a, d), rel=1e-12)
    cells = np.array([[0, 0], [int(round(L * 10)), int(round(L * 10))]])
    diag = math.hypot(*cells[1]) / 10
    assert travel_time_s(cells, k, 0.1) == pytest.approx(rest_to_rest(diag, vmax, a, d), rel=1e-12)


def test_right_angle_is_stop_pivot_stop():
    """A polyline corner has zero radius: the robot brakes to rest, pivots, and starts again."""
    k = robot(1.2, 0.4, 0.8)
    path = [[0, 0], [30, 0], [30, 7]]
    t = travel_time_s(path, k, 0.1)
    two_trips = rest_to_rest(3.0, 1.2, 0.4, 0.8) + rest_to_rest(0.7, 1.2, 0.4, 0.8)
    assert t == pytest.approx(two_trips + k.pivot_time_s(math.pi / 2), rel=1e-12)
    # the paper's rule (stop, no time to turn) is the two trips; a cap at 90 degrees is faster
    assert travel_time_s(path, k, 0.1, corners=PaperCornerModel()) == pytest.approx(two_trips, rel=1e-12)
    t_cap = travel_time_s(path, k, 0.1, corners=PaperCornerModel(cap_90_mps=0.5))
    assert rest_to_rest(3.7, 1.2, 0.4, 0.8) < t_cap < two_trips
    # a robot that cannot pivot cannot drive a polyline corner
    assert travel_time_s(path, robot(1.2, 0.4, 0.8, min_turn_radius_m=0.3), 0.1) == math.inf


def dense_oracle(lengths, caps, vertex_caps, a, d, ds=1e-4):
    """Independent check: forward-backward on a fine grid of arc length, time = sum ds / mean v."""
    s_edges = np.concatenate([[0.0], np.cumsum(lengths)])
    n = int(math.ceil(s_edges[-1] / ds))
    s = np.linspace(0.0, s_edges[-1], n + 1)
    piece = np.clip(np.searchsorted(s_edges, s, side="right") - 1, 0, len(lengths) - 1)
    lim = np.asarray(caps, float)[piece]
    for k, sv in enumerate(s_edges):  # vertex caps apply at the vertex point
        lim[np.argmin(np.abs(s - sv))] = min(lim[np.argmin(np.abs(s - sv))], vertex_caps[k])
    h = s[1] - s[0]
    v = lim.copy()
    v[0] = v[-1] = 0.0
    for i in range(1, len(v)):
        v[i] = min(v[i], math.sqrt(v[i - 1] ** 2 + 2 * a * h))
    for i in range(len(v) - 2, -1, -1):
        v[i] = min(v[i], math.sqrt(v[i + 1] ** 2 + 2 * d * h))
    return float(np.sum(2 * h / (v[1:] + v[:-1])))


@settings(max_examples=25, deadline=None)
@given(
    zones=st.lists(st.tuples(st.integers(1, 8), st.sampled_from([1.0, 1.5, 2.0, 4.0])), min_size=1, max_size=5),
    a=st.floats(0.2, 2.0),
    d=st.floats(0.2, 2.0),
)
def test_speed_zones_match_a_dense_oracle(zones, a, d):
    """A straight run across cost zones: the exact profile equals a fine-grid forward-backward pass."""
    row = np.concatenate([[1.0]] + [np.full(n, c) for n, c in zones])
    cost = np.ones((3, len(row)))
    cost[1] = row
    k = robot(1.0, a, d)
    L = len(row) - 1
    t = travel_time_s([[0, 1], [L, 1]], k, 0.5, cost=cost)
    # pieces: half a cell at each end, one cell each in between, cut at x = i + 0.5
    lengths = [0.25] + [0.5] * (L - 1) + [0.25]
    caps = [1.0 / c for c in row]
    vcaps = [0.0] + [math.inf] * (len(lengths) - 1) + [0.0]
    assert t == pytest.approx(dense_oracle(lengths, caps, vcaps, a, d), rel=2e-3)
    # uniform zones are a slower robot
    slow = travel_time_s([[0, 1], [L, 1]], k, 0.5, cost=np.full((3, len(row)), 2.0))
    assert slow == pytest.approx(travel_time_s([[0, 1], [L, 1]], robot(0.5, a, d), 0.5), rel=1e-12)


def test_profile_is_consistent():
    k = robot(1.0, 0.5, 1.0)
    corners = PaperCornerModel(cap_45_mps=0.6, cap_90_mps=0.3)
    path = np.array([[0, 0], [20, 0], [30, 10], [30, 25], [10, 25]])
    for model in (corners, None):
        t, prof = travel_time_s(path, k, 0.1, corners=model, return_profile=True)
        assert prof.total_time_s == pytest.approx(t)
        assert prof.s_m[-1] == pytest.approx(path_length(path) * 0.1)
        assert prof.v_mps[0] == 0 and prof.v_mps[-1] == 0
        assert (np.diff(prof.s_m) >= -1e-12).all() and (np.diff(prof.t_s) >= -1e-12).all()
        assert (prof.v_mps <= k.max_speed_mps + 1e-12).all()
        assert (prof.vertex_speed_mps <= prof.vertex_cap_mps + 1e-12).all()
        # between breakpoints the acceleration is constant and within the limits:
        # v1^2 - v0^2 = 2 a ds and v1 - v0 = a dt give ds = (v0 + v1) dt / 2
        ds, dt = np.diff(prof.s_m), np.diff(prof.t_s)
        v0, v1 = prof.v_mps[:-1], prof.v_mps[1:]
        assert np.allclose(ds, (v0 + v1) * dt / 2, atol=1e-12)
        acc = np.divide(v1 - v0, dt, out=np.zeros_like(dt), where=dt > 0)
        assert (acc <= k.max_accel_mps2 + 1e-9).all() and (acc >= -k.max_decel_mps2 - 1e-9).all()
    _, prof = travel_time_s(path, k, 0.1, corners=corners, return_profile=True)
    assert prof.vertex_cap_mps.tolist() == [0.0, 0.6, 0.6, 0.3, 0.0]
    _, prof = travel_time_s(path, k, 0.1, return_profile=True)
    assert prof.vertex_cap_mps.tolist() == [0.0] * 5  # physical: a stop at every corner
    pivots = [k.pivot_time_s(math.radians(x)) for x in (45, 45, 90)]
    assert prof.total_time_s == pytest.approx(
        sum(rest_to_rest(L * 0.1, 1.0, 0.5, 1.0) for L in (20, 10 * SQRT2, 15, 20)) + sum(pivots)
    )


def test_degenerate_paths():
    assert travel_time_s(np.zeros((0, 2))) == math.inf
    assert travel_time_s([[3, 4]]) == 0.0
    assert travel_time_s([[0, 0], [0, 0], [4, 0], [4, 0]]) == pytest.approx(travel_time_s([[0, 0], [4, 0]]))


@settings(max_examples=60, deadline=None)
@given(
    pts=st.lists(st.tuples(st.integers(-6, 6), st.integers(-6, 6)), min_size=2, max_size=8),
    caps=st.lists(st.floats(0, 1.5), min_size=3, max_size=3),
    which=st.integers(0, 2),
    bump=st.floats(0.0, 1.0),
)
def test_raising_a_cap_never_slows_the_robot(pts, caps, which, bump):
    """Travel time is monotone in the corner caps, never below the straight-line bound, and the
    physical robot (stop and pivot) is never faster than the paper's rule."""
    c45, c90, c_over = sorted(caps, reverse=True)
    k = robot(1.5, 0.5, 0.5)
    base = PaperCornerModel(cap_45_mps=c45, cap_90_mps=c90, cap_over_90_mps=c_over)
    raised = [c45, c90, c_over]
    raised[which] = min(raised[which] + bump, 1.5)
    raised = [max(raised[0], raised[1], raised[2]), max(raised[1], raised[2]), raised[2]]
    more = PaperCornerModel(cap_45_mps=raised[0], cap_90_mps=raised[1], cap_over_90_mps=raised[2])
    t0 = travel_time_s(pts, k, corners=base)
    t1 = travel_time_s(pts, k, corners=more)
    assert t1 <= t0 + 1e-9
    total = path_length(np.array(pts, float))
    assert t1 >= rest_to_rest(total, 1.5, 0.5, 0.5) - 1e-9
    assert travel_time_s(pts, k) >= travel_time_s(pts, k, corners=PaperCornerModel(0, 0, 0)) - 1e-9


def test_sharper_turns_cost_more_time():
    """Same segment lengths, growing turn angle: travel time does not decrease, in both models."""
    k = pp.Robot()
    corners = PaperCornerModel(cap_45_mps=0.4, cap_90_mps=0.2, cap_over_90_mps=0.1)
    for model in (corners, None):
        times = []
        for deg in (0, 30, 45, 60, 90, 135, 180):
            th = math.radians(deg)
            times.append(travel_time_s([[0, 0], [5, 0], [5 + 5 * math.cos(th), 5 * math.sin(th)]], k, corners=model))
        assert all(b >= a - 1e-12 for a, b in zip(times[:-1], times[1:], strict=True))
        assert times[-1] > times[0]


# ----------------------------------------------------------------------------- paper <-> general
@pytest.mark.parametrize("x", [0.1, math.sqrt(2) - 1, 0.7, 1.0, 2.5, 3.0, 3.5, 8.0])
@pytest.mark.parametrize("v0", [0.5, 2.0])
@pytest.mark.parametrize("resolution_m", [1.0, 0.1])
def test_general_model_reproduces_the_paper(x, v0, resolution_m):
    """Fig. 3 as rest-to-rest trips: the general model's window times are eqs. 13-18 exactly.

    Mapping: max speed v0, accel = decel = v0^2 / (2x) (eqs. 9, 12), and the paper's corner rule: no
    cap at 45 degrees, stop at 90 degrees, no time to turn; the trips share (4x + 2 lead) / v0 outside the window.
    """
    lead = 1.5
    before, later, _ = paper_scenario_paths(x, lead)
    kin, rule = paper_robot(x, v0, resolution_m), PaperCornerModel()
    shared = (4 * x + 2 * lead) / v0
    t_before = travel_time_s(before, kin, resolution_m, corners=rule)
    t_later = travel_time_s(later, kin, resolution_m, corners=rule)
    assert t_before - shared == pytest.approx(paper_t_before(x, v0), abs=1e-9)
    assert t_later - shared == pytest.approx(paper_t_later(x, v0), abs=1e-9)


def test_planned_paths_on_the_fig3_map_follow_the_crossover():
    """On a map with the Fig. 3 geometry, the 45-degree planner's path is faster iff x > sqrt2 - 1."""
    rows = ["########", "#.......", "#####...", "#####...", "#####...", "#####.##", "#####.##", "#####.##"]
    grid = pp.GridMap(np.array([[c == "#" for c in r] for r in rows], bool))
    s, g = (1, 1), (5, 7)
    plain = pp.plan(grid, s, g, "dijkstra")
    turn45 = pp.plan(grid, s, g, "astar", max_turn_deg=45)
    assert plain.success and turn45.success and turn45.length > plain.length
    for x in (0.2, 0.4, 0.45, 1.0, 2.0):
        kin, rule = paper_robot(x, 1.0), PaperCornerModel()
        faster = travel_time_s(turn45.path, kin, corners=rule) < travel_time_s(plain.path, kin, corners=rule)
        # the lead-in is too short for v0 here, so only the sign far from the boundary is checked
        if abs(x - paper_crossover_braking_distance()) > 0.1:
            assert faster == (x > paper_crossover_braking_distance())


def test_path_travel_time_uses_the_map_resolution():
    grid = pp.plant_map(2)
    s, g = plant_query(grid)
    r = pp.plan(grid, s, g, "astar")
    t = path_travel_time_s(grid, r.path)
    assert t == pytest.approx(travel_time_s(r.path_m, pp.Robot(), 1.0), rel=1e-9)
    assert t >= r.length_m / pp.Robot().max_speed_mps
    assert path_travel_time_s(grid, np.zeros((0, 2))) == math.inf
    # on the map inflated for the robot, the smoothed route is faster than stopping at every corner
    inflated = grid.inflate(pp.Robot().inflation_m)
    r = pp.plan(inflated, s, g, "theta_star")
    smooth = path_travel_time_s(grid, r.path, smoothed=True)
    assert smooth < path_travel_time_s(grid, r.path)


def test_travel_time_refuses_bad_paths_and_cost_layers_by_name():
    # QA finds: an all-NaN cost gave a time faster than the top speed allows, costs of 0 or -1
    # a bare ZeroDivisionError, a (4, 3) path was read as 6 points, a cost layer smaller than
    # the path was accepted, vertices of 1e308 gave inf
    r = pp.Robot()
    p = np.array([[0, 0], [3, 4.0]])
    for cost in (np.full((10, 10), np.nan), np.zeros((10, 10)), -np.ones((10, 10)), np.full((10, 10), 2e6),
                 np.ones(10), np.ones((10, 10), bool), np.full((10, 10), "2")):  # fmt: skip
        with pytest.raises(InvalidParameter, match="cost") as err:
            travel_time_s(p, r, 1.0, cost=cost)
        assert err.value.field == "cost"
    paths = [(p, np.ones((2, 2))), (np.arange(12.0).reshape(4, 3), None), ([["a", "b"], ["c", "d"]], None),
             (np.array([[0, 0], [1e308, 1e308]]), None), (np.array([[True, False], [True, True]]), None)]  # fmt: skip
    for path, cost in paths:
        with pytest.raises(InvalidParameter, match="path") as err:
            travel_time_s(path, r, 1.0, cost=cost)
        assert err.value.field == "path"
    # the rule is GridMap's: a layer a map accepts is accepted, and gives the map's time
    grid = pp.GridMap(np.zeros((10, 10), bool), cost=np.full((10, 10), 2.0))
    assert travel_time_s(p, r, 1.0, cost=grid.cost) == pytest.approx(pp.motion.path_travel_time_s(grid, p, r))
    assert travel_time_s(p, r, 1.0, cost=grid.cost) > travel_time_s(p, r, 1.0)
