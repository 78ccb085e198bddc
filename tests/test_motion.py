"""Travel-time models: the paper's corner formulas (eqs. 9-18) and the general kinematic model."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import petropath as pp
from petropath.errors import InvalidParameter
from petropath.maps.plant import plant_query
from petropath.metrics import path_length
from petropath.motion import (
    SQRT2,
    RobotKinematics,
    paper_braking_time,
    paper_crossover_braking_distance,
    paper_kinematics,
    paper_scenario_paths,
    paper_t_before,
    paper_t_later,
    paper_time_saving,
    path_travel_time_s,
    travel_time_s,
)


def rest_to_rest(L: float, vmax: float, a: float, d: float) -> float:
    """Closed form: fastest rest-to-rest time over a straight line of length L."""
    s_acc, s_dec = vmax**2 / (2 * a), vmax**2 / (2 * d)
    if s_acc + s_dec <= L:
        return vmax / a + vmax / d + (L - s_acc - s_dec) / vmax
    vp = math.sqrt(2 * a * d * L / (a + d))
    return vp / a + vp / d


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
def test_kinematics_defaults_and_validation():
    k = RobotKinematics()
    assert k.speed_cap_45_mps == k.max_speed_mps  # None means no slow-down at 45 degrees
    assert k.speed_cap_90_mps == 0.0 and k.speed_cap_over_90_mps == 0.0
    assert k.cap_for_turn(0) == k.max_speed_mps
    with pytest.raises(InvalidParameter, match=r"max_speed_mps must be a number in \(0, 100\]"):
        RobotKinematics(max_speed_mps=0)
    with pytest.raises(InvalidParameter, match=r"accel_mps2 must be a number in \(0, 100\]"):
        RobotKinematics(accel_mps2=-1)
    with pytest.raises(InvalidParameter, match=r"decel_mps2"):
        RobotKinematics(decel_mps2=float("inf"))
    with pytest.raises(InvalidParameter, match=r"speed_cap_45_mps must be a number in \[0, 1.0\]"):
        RobotKinematics(max_speed_mps=1.0, speed_cap_45_mps=2.0)
    with pytest.raises(InvalidParameter, match=r"speed_cap_90_mps must be a number in \[0, 0.5\]"):
        RobotKinematics(speed_cap_45_mps=0.5, speed_cap_90_mps=0.6)
    with pytest.raises(InvalidParameter, match=r"speed_cap_over_90_mps must be a number in \[0, 0.2\]"):
        RobotKinematics(speed_cap_90_mps=0.2, speed_cap_over_90_mps=0.3)
    with pytest.raises(InvalidParameter, match="resolution_m"):
        travel_time_s([[0, 0], [1, 0]], k, 0.0)
    with pytest.raises(InvalidParameter, match="RobotKinematics"):
        travel_time_s([[0, 0], [1, 0]], {"max_speed_mps": 1.0})


@pytest.mark.parametrize(
    ("L", "vmax", "a", "d"),
    [(10.0, 1.0, 0.5, 0.5), (10.0, 1.0, 0.5, 2.0), (0.3, 1.0, 0.5, 0.5), (2.0, 3.0, 1.0, 0.25), (1.0, 1.0, 1.0, 1.0)],
)
def test_straight_line_is_the_closed_form(L, vmax, a, d):
    k = RobotKinematics(max_speed_mps=vmax, accel_mps2=a, decel_mps2=d)
    # in metres, split into collinear vertices (which must not slow the robot), and in cells
    assert travel_time_s([[0, 0], [L, 0]], k) == pytest.approx(rest_to_rest(L, vmax, a, d), rel=1e-12)
    pts = np.column_stack([np.linspace(0, L, 7), np.zeros(7)])
    assert travel_time_s(pts, k) == pytest.approx(rest_to_rest(L, vmax, a, d), rel=1e-12)
    cells = np.array([[0, 0], [int(round(L * 10)), int(round(L * 10))]])
    diag = math.hypot(*cells[1]) / 10
    assert travel_time_s(cells, k, 0.1) == pytest.approx(rest_to_rest(diag, vmax, a, d), rel=1e-12)


def test_right_angle_with_stop_is_two_rest_to_rest_segments():
    k = RobotKinematics(max_speed_mps=1.2, accel_mps2=0.4, decel_mps2=0.8)
    path = [[0, 0], [30, 0], [30, 7]]
    t = travel_time_s(path, k, 0.1)
    assert t == pytest.approx(rest_to_rest(3.0, 1.2, 0.4, 0.8) + rest_to_rest(0.7, 1.2, 0.4, 0.8), rel=1e-12)
    # with a cap at 90 degrees the corner is faster, but not faster than no corner at all
    t_cap = travel_time_s(
        path, RobotKinematics(max_speed_mps=1.2, accel_mps2=0.4, decel_mps2=0.8, speed_cap_90_mps=0.5), 0.1
    )
    assert rest_to_rest(3.7, 1.2, 0.4, 0.8) < t_cap < t


def test_profile_is_consistent():
    k = RobotKinematics(max_speed_mps=1.0, accel_mps2=0.5, decel_mps2=1.0, speed_cap_45_mps=0.6, speed_cap_90_mps=0.3)
    path = np.array([[0, 0], [20, 0], [30, 10], [30, 25], [10, 25]])
    t, prof = travel_time_s(path, k, 0.1, return_profile=True)
    assert prof.total_time_s == pytest.approx(t)
    assert prof.s_m[-1] == pytest.approx(path_length(path) * 0.1)
    assert prof.v_mps[0] == 0 and prof.v_mps[-1] == 0
    assert (np.diff(prof.s_m) >= -1e-12).all() and (np.diff(prof.t_s) >= -1e-12).all()
    assert (prof.v_mps <= k.max_speed_mps + 1e-12).all()
    assert (prof.vertex_speed_mps <= prof.vertex_cap_mps + 1e-12).all()
    assert prof.vertex_cap_mps.tolist() == [0.0, 0.6, 0.6, 0.3, 0.0]
    # between breakpoints the acceleration is constant and within the limits:
    # v1^2 - v0^2 = 2 a ds and v1 - v0 = a dt give ds = (v0 + v1) dt / 2
    ds, dt = np.diff(prof.s_m), np.diff(prof.t_s)
    v0, v1 = prof.v_mps[:-1], prof.v_mps[1:]
    assert np.allclose(ds, (v0 + v1) * dt / 2, atol=1e-12)
    acc = np.divide(v1 - v0, dt, out=np.zeros_like(dt), where=dt > 0)
    assert (acc <= k.accel_mps2 + 1e-9).all() and (acc >= -k.decel_mps2 - 1e-9).all()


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
    """Travel time is monotone in the corner caps (and never below the straight-line bound)."""
    c45, c90, c_over = sorted(caps, reverse=True)
    base = RobotKinematics(max_speed_mps=1.5, speed_cap_45_mps=c45, speed_cap_90_mps=c90, speed_cap_over_90_mps=c_over)
    raised = [c45, c90, c_over]
    raised[which] = min(raised[which] + bump, 1.5)
    raised = [max(raised[0], raised[1], raised[2]), max(raised[1], raised[2]), raised[2]]
    more = RobotKinematics(
        max_speed_mps=1.5, speed_cap_45_mps=raised[0], speed_cap_90_mps=raised[1], speed_cap_over_90_mps=raised[2]
    )
    t0 = travel_time_s(pts, base)
    t1 = travel_time_s(pts, more)
    assert t1 <= t0 + 1e-9
    total = path_length(np.array(pts, float))
    assert t1 >= rest_to_rest(total, 1.5, base.accel_mps2, base.decel_mps2) - 1e-9


def test_sharper_turns_cost_more_time():
    """Same segment lengths, growing turn angle: travel time does not decrease."""
    k = RobotKinematics(speed_cap_45_mps=0.8, speed_cap_90_mps=0.4, speed_cap_over_90_mps=0.1)
    times = []
    for deg in (0, 30, 45, 60, 90, 135, 180):
        th = math.radians(deg)
        times.append(travel_time_s([[0, 0], [5, 0], [5 + 5 * math.cos(th), 5 * math.sin(th)]], k))
    assert all(b >= a - 1e-12 for a, b in zip(times[:-1], times[1:], strict=True))
    assert times[-1] > times[0]


# ----------------------------------------------------------------------------- paper <-> general
@pytest.mark.parametrize("x", [0.1, math.sqrt(2) - 1, 0.7, 1.0, 2.5, 3.0, 3.5, 8.0])
@pytest.mark.parametrize("v0", [0.5, 2.0])
@pytest.mark.parametrize("resolution_m", [1.0, 0.1])
def test_general_model_reproduces_the_paper(x, v0, resolution_m):
    """Fig. 3 as rest-to-rest trips: the general model's window times are eqs. 13-18 exactly.

    Mapping: max speed v0, accel = decel = v0^2 / (2x) (eqs. 9, 12), no cap at 45 degrees, stop at
    90 degrees; the trips share (4x + 2 lead) / v0 outside the window.
    """
    lead = 1.5
    before, later, _ = paper_scenario_paths(x, lead)
    kin = paper_kinematics(x, v0, resolution_m)
    shared = (4 * x + 2 * lead) / v0
    assert travel_time_s(before, kin, resolution_m) - shared == pytest.approx(paper_t_before(x, v0), abs=1e-9)
    assert travel_time_s(later, kin, resolution_m) - shared == pytest.approx(paper_t_later(x, v0), abs=1e-9)


def test_planned_paths_on_the_fig3_map_follow_the_crossover():
    """On a map with the Fig. 3 geometry, the 45-degree planner's path is faster iff x > sqrt2 - 1."""
    rows = ["########", "#.......", "#####...", "#####...", "#####...", "#####.##", "#####.##", "#####.##"]
    grid = pp.GridMap(np.array([[c == "#" for c in r] for r in rows], bool))
    s, g = (1, 1), (5, 7)
    plain = pp.plan(grid, s, g, "dijkstra")
    turn45 = pp.plan(grid, s, g, "astar", max_turn_deg=45)
    assert plain.success and turn45.success and turn45.length > plain.length
    for x in (0.2, 0.4, 0.45, 1.0, 2.0):
        kin = paper_kinematics(x, 1.0)
        faster = travel_time_s(turn45.path, kin) < travel_time_s(plain.path, kin)
        # the lead-in is too short for v0 here, so only the sign far from the boundary is checked
        if abs(x - paper_crossover_braking_distance()) > 0.1:
            assert faster == (x > paper_crossover_braking_distance())


def test_path_travel_time_uses_the_map_resolution():
    grid = pp.plant_map(2)
    s, g = plant_query(grid)
    r = pp.plan(grid, s, g, "astar")
    t = path_travel_time_s(grid, r.path)
    assert t == pytest.approx(travel_time_s(r.path_m, RobotKinematics(), 1.0), rel=1e-9)
    assert t >= r.length_m / RobotKinematics().max_speed_mps
    assert path_travel_time_s(grid, np.zeros((0, 2))) == math.inf
