"""Trajectories: exact clearance kernels against brute force, the time-optimal profile against closed
forms, and hypothesis properties on random maps and random robots (clearance on the exact curve,
every limit at every sample, rest at both ends, dense samples, monotone time)."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import petropath as pp
from helpers import rest_to_rest
from petropath.errors import InvalidGoal, InvalidParameter, InvalidStart
from petropath.motion import travel_time_s
from petropath.planners.result import Status
from petropath.trajectory import DEFAULT_PLANNER, Trajectory, path_clearance_m, plan_trajectory, trajectory
from petropath.trajectory import api as trajectory_api
from petropath.trajectory.clearance import arc_clearance, points_clearance, segment_clearance
from petropath.trajectory.zones import arc_cuts, line_cuts

TOL = 1e-9


def brute_distance(blocked: np.ndarray, pts: np.ndarray) -> float:
    """Smallest distance from any of ``pts`` (cells) to any blocked centre, by brute force."""
    rows, cols = np.nonzero(blocked)
    if len(rows) == 0:
        return math.inf
    centres = np.column_stack([cols, rows]).astype(float)
    best = math.inf
    for chunk in np.array_split(pts, max(1, len(pts) // 2000)):
        d = np.hypot(chunk[:, None, 0] - centres[None, :, 0], chunk[:, None, 1] - centres[None, :, 1])
        best = min(best, float(d.min()))
    return best


# ----------------------------------------------------------------------------- exact kernels
@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10**6), reach=st.floats(0.5, 6.0))
def test_clearance_kernels_match_brute_force(seed, reach):
    rng = np.random.default_rng(seed)
    blocked = rng.random((12, 14)) < 0.15
    a, b = rng.uniform(0, 13, 2), rng.uniform(0, 11, 2)
    dense = a + np.linspace(0, 1, 20001)[:, None] * (b - a)
    spacing = np.hypot(*(b - a)) / 20000
    got = segment_clearance(blocked, a[0], a[1], b[0], b[1], reach)
    want = min(brute_distance(blocked, dense), reach)
    assert want - spacing - TOL <= got <= want + TOL
    c, r = rng.uniform(2, 10, 2), rng.uniform(0.2, 4.0)
    phi0, sweep = rng.uniform(-math.pi, math.pi), rng.uniform(-3.0, 3.0)
    u = np.linspace(0, 1, 20001)
    arc = c + r * np.column_stack([np.cos(phi0 + u * sweep), np.sin(phi0 + u * sweep)])
    got = arc_clearance(blocked, c[0], c[1], r, phi0, sweep, reach)
    want = min(brute_distance(blocked, arc), reach)
    assert want - r * abs(sweep) / 20000 - TOL <= got <= want + TOL


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10**6))
def test_zone_cuts_follow_the_cells(seed):
    """Every dense point of a segment or arc lies in the cell its piece was given."""
    rng = np.random.default_rng(seed)
    a, b = rng.uniform(0, 9, 2), rng.uniform(0, 9, 2)
    c, r = rng.uniform(3, 6, 2), rng.uniform(0.3, 3.0)
    phi0, sweep = rng.uniform(-math.pi, math.pi), rng.uniform(-3.0, 3.0)
    cases = [
        (line_cuts(a, b), lambda u: a + u[:, None] * (b - a)),
        (
            arc_cuts(c, r, phi0, sweep),
            lambda u: c + r * np.column_stack([np.cos(phi0 + u * sweep), np.sin(phi0 + u * sweep)]),
        ),
    ]
    for (t, cells), at in cases:
        assert t[0] == 0.0 and t[-1] == 1.0 and (np.diff(t) > 0).all() and len(cells) == len(t) - 1
        u = np.linspace(0, 1, 5001)
        piece = np.clip(np.searchsorted(t, u, side="right") - 1, 0, len(cells) - 1)
        pts = at(u)
        away = np.min(np.abs((pts + 0.5) - np.rint(pts + 0.5)), axis=1) > 1e-6  # not on a cell boundary
        assert (np.rint(pts[away]).astype(int) == cells[piece[away]]).all()


# ----------------------------------------------------------------------------- exact small cases
def test_straight_line_is_the_trapezoid():
    grid = pp.GridMap(np.zeros((3, 40), bool), resolution_m=0.1)
    robot = pp.Robot(max_speed_mps=0.5, max_accel_mps2=0.5, max_decel_mps2=1.0)
    tr = trajectory(grid, [[1, 1], [38, 1]], robot)
    assert tr.success and tr.stops == 0 and tr.min_clearance_m == math.inf
    assert tr.length_m == pytest.approx(3.7)
    assert tr.travel_time_s == pytest.approx(rest_to_rest(3.7, 0.5, 0.5, 1.0), rel=1e-12)
    assert tr.t_s[-1] == pytest.approx(tr.travel_time_s)
    short = trajectory(grid, [[1, 1], [3, 1]], robot)  # a triangle: never reaches full speed
    assert short.travel_time_s == pytest.approx(rest_to_rest(0.2, 0.5, 0.5, 1.0), rel=1e-12)
    assert short.speed_mps.max() < 0.5
    plan = plan_trajectory(grid, (1, 1), (38, 1), robot=robot)
    assert plan.success and plan.travel_time_s == pytest.approx(tr.travel_time_s, rel=1e-12)
    assert plan.plan is not None and plan.plan.success


def test_friction_circle_bounds_the_whole_acceleration():
    """``max_total_accel_mps2``: on a line the robot speeds up and brakes within it (the closed
    form with both limits lowered), on a bend within what the circle leaves at the bend's cap;
    a circle wider than every combination changes nothing; a bad value names the field."""
    grid = pp.GridMap(np.zeros((3, 40), bool), resolution_m=0.1)
    robot = pp.Robot(max_speed_mps=0.5, max_accel_mps2=0.5, max_decel_mps2=1.0, max_total_accel_mps2=0.7)
    assert robot.tangential_accel_mps2() == (0.5, 0.7)
    acc, dec = robot.tangential_accel_mps2(np.array([0.0, 0.6]))
    assert acc.tolist() == [0.5, pytest.approx(math.sqrt(0.49 - 0.36))] and dec[0] == 0.7
    assert robot.bend_lateral_accel_mps2 == 0.5 and pp.Robot(max_total_accel_mps2=0.4).bend_lateral_accel_mps2 == 0.398
    line = trajectory(grid, [[1, 1], [38, 1]], robot)
    assert line.travel_time_s == pytest.approx(rest_to_rest(3.7, 0.5, 0.5, 0.7), rel=1e-12)
    assert travel_time_s([[1, 1], [38, 1]], robot, 0.1) == pytest.approx(line.travel_time_s, rel=1e-12)
    assert robot.braking_distance_m(0.5) == pytest.approx(0.25 / 1.4)
    # rounded bends: a circle that leaves every limit on a line and every steady bend as it was
    # (0.664 >= 0.66 / 0.995) still slows the robot, where it speeds up and brakes on the bends
    room = pp.GridMap(np.zeros((80, 80), bool), resolution_m=0.1)
    path = [[11, 30], [7, 33], [38, 52], [45, 36]]
    free = pp.Robot(
        max_speed_mps=1.6, max_accel_mps2=0.66, max_decel_mps2=0.33, max_lateral_accel_mps2=0.66,
        max_yaw_rate_rps=0.95, max_yaw_accel_rps2=21.0,
    )  # fmt: skip
    tight = dataclasses.replace(free, max_total_accel_mps2=0.664)
    wide = dataclasses.replace(free, max_total_accel_mps2=math.hypot(0.66, 0.66) + 1e-9)
    a, b, c = (trajectory(room, path, r, shortcuts=False) for r in (free, tight, wide))
    assert a.success and b.success and a.stops == b.stops == 0
    check_trajectory(room, b, tight.radius_m)
    assert a.travel_time_s * 1.01 < b.travel_time_s < a.travel_time_s * 1.05
    assert np.array_equal(c.t_s, a.t_s) and np.array_equal(c.speed_mps, a.speed_mps)
    # the faster trajectory judged against the robot with the circle breaks it: the check can fail
    with pytest.raises(AssertionError, match="total"):
        check_trajectory(room, dataclasses.replace(a, robot=tight), tight.radius_m)
    for bad in (0.0, -1.0, math.nan, math.inf, 101.0, "1"):
        with pytest.raises(pp.InvalidRobot, match="max_total_accel_mps2"):
            pp.Robot(max_total_accel_mps2=bad)
    assert pp.Robot.from_dict(tight.as_dict()) == tight and pp.Robot().as_dict()["max_total_accel_mps2"] is None


def test_right_angle_where_no_arc_fits_is_stop_and_pivot():
    """The corner (10, 5) with a last leg of 0.25 cells: no arc tangent to both legs has room
    (every radius the rounding tries is at least 0.7^14 of the 50-cell full-speed radius, 0.34
    cells), so the robot stops and pivots: two rest-to-rest runs plus the pivot, exactly."""
    grid = pp.GridMap(np.zeros((20, 20), bool), resolution_m=1.0)
    robot = pp.Robot(radius_m=1.0, max_speed_mps=5.0, max_lateral_accel_mps2=0.5, max_accel_mps2=1.0)
    path = [[1, 5], [10, 5], [10, 5.25]]
    tr = trajectory(grid, path, robot, shortcuts=False)
    assert tr.success and tr.stops == 1, tr.reason
    want = rest_to_rest(9.0, 5.0, 1.0, 1.0) + robot.pivot_time_s(math.pi / 2) + rest_to_rest(0.25, 5.0, 1.0, 1.0)
    assert tr.travel_time_s == pytest.approx(want, rel=1e-12)
    assert tr.travel_time_s == pytest.approx(travel_time_s(path, robot), rel=1e-12)
    # a U-turn is always a pivot, by pi
    back = trajectory(grid, [[1, 5], [10, 5], [3, 5]], robot, shortcuts=False)
    assert back.stops == 1
    assert back.travel_time_s == pytest.approx(
        rest_to_rest(9.0, 5.0, 1.0, 1.0) + robot.pivot_time_s(math.pi) + rest_to_rest(7.0, 5.0, 1.0, 1.0), rel=1e-12
    )
    # the pivot: two samples at the corner, at rest, the pivot time apart, heading turned by 90 degrees
    at = np.flatnonzero(np.all(np.isclose(tr.xy_m, grid.cells_to_world([[10, 5]])[0]), axis=1))
    assert len(at) == 2 and (tr.speed_mps[at] == 0).all()
    assert np.diff(tr.t_s[at])[0] == pytest.approx(robot.pivot_time_s(math.pi / 2))
    turn = (tr.heading_rad[at[1]] - tr.heading_rad[at[0]] + math.pi) % (2 * math.pi) - math.pi
    assert abs(turn) == pytest.approx(math.pi / 2)
    # with room the same corner is rounded, and the robot that cannot pivot needs the room
    rounded = trajectory(grid, [[1, 5], [10, 5], [10, 15]], robot)
    assert rounded.success and rounded.stops == 0
    assert rounded.travel_time_s < travel_time_s([[1, 5], [10, 5], [10, 15]], robot)
    car = pp.Robot(radius_m=1.0, max_speed_mps=5.0, max_lateral_accel_mps2=0.5, min_turn_radius_m=2.0)
    assert trajectory(grid, [[1, 5], [10, 5], [10, 15]], car).success
    stuck = trajectory(grid, path, car, shortcuts=False)
    # pulled taut, that path is one straight segment
    assert trajectory(grid, path, robot).stops == 0
    assert stuck.status is Status.NO_PATH and "cannot turn in place" in stuck.reason


def test_a_path_too_close_is_refused_with_the_reason():
    blocked = np.zeros((10, 10), bool)
    blocked[5, 5] = True
    grid = pp.GridMap(blocked, resolution_m=0.1)
    tr = trajectory(grid, [[0, 4], [9, 4]], pp.Robot(radius_m=0.15))
    assert tr.status is Status.NO_PATH and "0.100 m" in tr.reason and math.isinf(tr.travel_time_s)
    assert tr.min_clearance_m == pytest.approx(0.1) and len(tr.t_s) == 0
    assert path_clearance_m(grid, [[0, 4], [9, 4]]) == pytest.approx(0.1)
    assert trajectory(grid, [[0, 4], [9, 4]], pp.Robot(radius_m=0.15), clearance_m=0.1).success


def test_bad_input_raises_and_no_path_is_a_status():
    grid = pp.GridMap(np.zeros((10, 10), bool), resolution_m=0.1)
    with pytest.raises(InvalidParameter, match="Robot"):
        trajectory(grid, [[0, 0], [5, 5]], robot="fast")
    with pytest.raises(InvalidParameter, match="clearance_m"):
        trajectory(grid, [[0, 0], [5, 5]], clearance_m=-1)
    with pytest.raises(InvalidParameter, match="finite"):
        trajectory(grid, [[0, 0], [math.nan, 5]])
    with pytest.raises(InvalidStart):
        plan_trajectory(grid, (10, 0), (5, 5))
    wall = np.zeros((10, 10), bool)
    wall[:, 5] = True
    walled = pp.GridMap(wall, resolution_m=0.1)
    with pytest.raises(InvalidGoal):
        plan_trajectory(walled, (0, 0), (5, 5))
    blocked_off = plan_trajectory(walled, (0, 0), (9, 9))
    assert blocked_off.status is Status.NO_PATH and not blocked_off
    near = plan_trajectory(walled, (4, 0), (0, 9))
    assert near.status is Status.NO_PATH and "within 0.2 m" in near.reason
    assert trajectory(grid, np.zeros((0, 2))).status is Status.NO_PATH
    one = trajectory(grid, [[3, 3]])
    assert one.success and one.travel_time_s == 0.0 and len(one.t_s) == 1


def test_record_is_json_ready():
    grid = pp.plant_map(1, width_m=6, height_m=6)
    s, g = pp.plant_query(grid)
    tr = plan_trajectory(grid, s, g)
    rec = tr.to_record()
    text = json.dumps(rec, allow_nan=False)
    back = json.loads(text)
    assert back["status"] == "success" and len(back["t_s"]) == len(tr.t_s) == len(back["xy_m"])
    assert back["plan"]["planner"] == DEFAULT_PLANNER and back["robot"]["radius_m"] == tr.robot.radius_m
    failed = Trajectory.failed(Status.NO_PATH, "no", pp.Robot())
    assert json.loads(json.dumps(failed.to_record(), allow_nan=False))["travel_time_s"] is None


def test_cost_layer_slows_the_robot_in_its_zones():
    grid = pp.GridMap(np.zeros((5, 40), bool), resolution_m=0.1)
    cost = np.ones((5, 40))
    cost[:, 15:25] = 4.0
    zoned = grid.with_cost(cost)
    robot = pp.Robot()
    plain = trajectory(grid, [[1, 2], [38, 2]], robot)
    slow = trajectory(zoned, [[1, 2], [38, 2]], robot)
    assert slow.travel_time_s > plain.travel_time_s
    x = np.rint((slow.xy_m[:, 0] - 0.05) / 0.1)
    inside = (x > 15) & (x < 24)
    assert (slow.speed_mps[inside] <= robot.max_speed_mps / 4 + TOL).all()
    assert slow.travel_time_s == pytest.approx(travel_time_s([[1, 2], [38, 2]], robot, 0.1, cost=cost), rel=1e-12)


# ----------------------------------------------------------------------------- properties
def check_trajectory(grid: pp.GridMap, tr: Trajectory, clearance_m: float) -> None:
    """Every promise of a successful trajectory, checked from its samples and the map alone.

    Speeds are negative in reverse (a route with reversing from the Hybrid A* search): the
    limits hold for the speed's magnitude, the robot passes through rest wherever the direction
    changes, and it travels against its heading there."""
    rob, res = tr.robot, grid.resolution_m
    t, sv, k, xy = tr.t_s, tr.speed_mps, tr.curvature_1pm, tr.xy_m
    v = np.abs(sv)
    assert (sv[:-1] * sv[1:] >= 0).all()  # a change of direction only through rest
    if rob.min_turn_radius_m > 0:
        assert (np.abs(k) <= 1.0 / rob.min_turn_radius_m * (1 + 1e-9)).all()
    assert len(t) >= 1 and v[0] == 0.0 and v[-1] == 0.0
    if len(t) == 1:  # start == goal
        assert tr.travel_time_s == 0.0 and tr.min_clearance_m >= clearance_m - TOL
        return
    # strictly: no sample twice (a pivot's two samples are its pause apart)
    assert (np.diff(t) > 0).all(), f"time stands still or goes back at sample {int(np.argmin(np.diff(t)))}"
    assert t[0] == 0.0 and t[-1] == pytest.approx(tr.travel_time_s, rel=1e-9, abs=1e-9)
    chord = np.hypot(*np.diff(xy, axis=0).T)
    assert (chord <= 0.5 * res * (1 + 1e-6)).all()
    assert (v <= rob.max_speed_mps * (1 + 1e-9)).all()
    assert (-sv <= rob.max_reverse_speed_mps * (1 + 1e-9)).all()
    assert (v * v * np.abs(k) <= rob.max_lateral_accel_mps2 * (1 + 1e-9) + TOL).all()
    assert (v * np.abs(k) <= rob.max_yaw_rate_rps * (1 + 1e-9) + TOL).all()
    dt = np.diff(t)
    moving = dt > 1e-12
    acc = (v[1:] - v[:-1])[moving] / dt[moving]
    assert (acc <= rob.max_accel_mps2 * (1 + 1e-6) + 1e-9).all() and (
        acc >= -rob.max_decel_mps2 * (1 + 1e-6) - 1e-9
    ).all()
    # constant acceleration between samples: the distance driven is (v0 + v1) dt / 2 >= the chord
    assert (chord <= (v[1:] + v[:-1]) * dt / 2 * (1 + 1e-6) + 1e-9).all()
    if rob.max_total_accel_mps2 is not None:  # the friction circle, at both ends of every interval
        lat = v * v * np.abs(k)
        whole = np.hypot(acc, np.maximum(lat[:-1], lat[1:])[moving])
        assert (whole <= rob.max_total_accel_mps2 * (1 + 1e-6) + 1e-9).all(), f"total {whole.max()}"
    assert (chord[~moving] <= 1e-9).all()  # time stands still only where the robot pivots
    # heading and curvature agree with the motion: between two samples the curvature is constant
    # (line, arc) or linear in arc length (clothoid ramp), so the heading turns by the mean of
    # the two curvatures times the arc length, and the chord points halfway between the two
    # headings, up to (k1 - k0) arc / 12 on a ramp
    arc = (v[1:] + v[:-1]) * dt / 2
    go = chord > 1e-9
    turn = (np.diff(tr.heading_rad) + np.pi) % (2 * np.pi) - np.pi
    assert np.allclose(turn[go], ((k[:-1] + k[1:]) / 2 * arc)[go], atol=1e-6, rtol=1e-6)
    chord_dir = np.arctan2(np.diff(xy[:, 1]), np.diff(xy[:, 0]))
    backwards = np.where((sv[:-1] < 0) | (sv[1:] < 0), np.pi, 0.0)
    off = (chord_dir - tr.heading_rad[:-1] - backwards - turn / 2 + np.pi) % (2 * np.pi) - np.pi
    # (a chord of a nanometre points only as well as its ends' rounding allows: 1e-13 m / chord)
    slack = np.abs(np.diff(k)) * arc / 12 * 1.01 + 1e-6 + 1e-13 / np.maximum(chord, 1e-300)
    assert (np.abs(off[go]) <= slack[go]).all()
    # the yaw rate v k never jumps and changes no faster than max_yaw_accel_rps2 (a pivot, at
    # rest, turns within the same limit through pivot_time_s)
    yaw_acc = np.diff(v * k)[moving] / dt[moving]
    assert (np.abs(yaw_acc) <= rob.max_yaw_accel_rps2 * (1 + 1e-6) + 1e-9).all()
    assert (np.abs(np.diff(v * k))[~moving] <= 1e-9).all()
    if grid.has_cost:
        cells = grid_cells(grid, xy)
        cap = rob.max_speed_mps / grid.cost[cells[:, 1], cells[:, 0]]
        on_edge = np.min(np.abs(((cells_f(grid, xy) + 0.5) % 1.0) - 0.5), axis=1) > 0.5 - 1e-7
        assert (v[~on_edge] <= cap[~on_edge] * (1 + 1e-9) + TOL).all()
    # clearance: the curve between two samples is an arc or a line of the recorded curvature, so
    # it is within the sagitta chord^2 |k| / 8 of the chord; the brute-force distance from dense
    # points of the chords, less that, must still be at least the clearance
    assert tr.min_clearance_m >= clearance_m - TOL
    sub = np.linspace(0, 1, 6)[:-1]
    dense = (xy[:-1, None, :] + sub[None, :, None] * (xy[1:] - xy[:-1])[:, None, :]).reshape(-1, 2)
    dense = np.vstack([dense, xy[-1:]])
    sag = float((chord**2 * np.maximum(np.abs(k[:-1]), np.abs(k[1:])) / 8).max(initial=0.0))
    brute = brute_distance(grid.blocked, cells_f(grid, dense)) * res
    assert brute >= clearance_m - sag - 1e-7
    assert brute >= tr.min_clearance_m - sag - 1e-7  # the exact minimum is not above a sampled one


def cells_f(grid: pp.GridMap, xy_m: np.ndarray) -> np.ndarray:
    r = grid.resolution_m
    return np.column_stack(
        [(xy_m[:, 0] - grid.origin_m[0]) / r - 0.5, grid.height - 0.5 - (xy_m[:, 1] - grid.origin_m[1]) / r]
    )


def grid_cells(grid: pp.GridMap, xy_m: np.ndarray) -> np.ndarray:
    c = np.rint(cells_f(grid, xy_m)).astype(int)
    return np.column_stack([np.clip(c[:, 0], 0, grid.width - 1), np.clip(c[:, 1], 0, grid.height - 1)])


robots = st.builds(
    pp.Robot,
    radius_m=st.floats(0.03, 0.4),
    safety_m=st.floats(0.0, 0.15),
    max_speed_mps=st.floats(0.1, 3.0),
    max_accel_mps2=st.floats(0.1, 3.0),
    max_decel_mps2=st.floats(0.1, 3.0),
    max_lateral_accel_mps2=st.floats(0.05, 3.0),
    max_yaw_rate_rps=st.floats(0.2, 4.0),
    max_yaw_accel_rps2=st.floats(0.5, 10.0),
    min_turn_radius_m=st.one_of(st.just(0.0), st.floats(0.05, 1.0)),
    max_total_accel_mps2=st.one_of(st.none(), st.floats(0.05, 3.0)),
)


@st.composite
def scenes(draw):
    seed = draw(st.integers(0, 10**6))
    rng = np.random.default_rng(seed)
    h, w = draw(st.integers(8, 26)), draw(st.integers(8, 26))
    blocked = rng.random((h, w)) < draw(st.floats(0.0, 0.3))
    cost = None
    if draw(st.booleans()):
        cost = rng.choice([1.0, 1.0, 2.0, 5.0], size=(h, w))
    grid = pp.GridMap(blocked, resolution_m=draw(st.sampled_from([0.05, 0.1, 0.2])), cost=cost)
    robot = draw(robots)
    free = np.argwhere(~grid.inflate(robot.inflation_m).blocked)
    assume(len(free) >= 2)
    i, j = draw(st.integers(0, len(free) - 1)), draw(st.integers(0, len(free) - 1))
    start, goal = (int(free[i][1]), int(free[i][0])), (int(free[j][1]), int(free[j][0]))
    return grid, robot, start, goal


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
@given(scene=scenes(), planner=st.sampled_from([None, "theta_star", "astar", "improved_astar"]))
def test_planned_trajectories_keep_every_promise(scene, planner):
    grid, robot, start, goal = scene
    # length-only planners refuse a cost layer (the plan runs on the inflated map, whose free
    # cells may all cost the same: then it has no cost layer)
    if planner == "theta_star" and grid.inflate(robot.inflation_m).has_cost:
        with pytest.raises(pp.InvalidParameter, match="cost layer"):
            plan_trajectory(grid, start, goal, robot=robot, planner=planner)
        return
    tr = plan_trajectory(grid, start, goal, robot=robot, planner=planner)
    if not tr.success:
        assert tr.reason and math.isinf(tr.travel_time_s)
        return
    check_trajectory(grid, tr, robot.radius_m)
    assert tuple(np.round(tr.xy_m[0], 9)) == tuple(np.round(grid.cells_to_world([start])[0], 9))
    assert tuple(np.round(tr.xy_m[-1], 9)) == tuple(np.round(grid.cells_to_world([goal])[0], 9))
    # never slower than stopping at every corner (rounding cuts length and stops), unless speed
    # zones along the rounded curve differ from the polyline's; never faster than the bound
    assert (
        tr.travel_time_s
        >= rest_to_rest(tr.length_m, robot.max_speed_mps, robot.max_accel_mps2, robot.max_decel_mps2) - 1e-9
    )
    if not grid.has_cost and robot.min_turn_radius_m == 0:
        poly = travel_time_s(tr.plan.path, robot, grid.resolution_m)
        assert tr.travel_time_s <= poly + 1e-9


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10**6), robot=robots, n=st.integers(2, 8))
def test_any_path_gives_a_safe_trajectory_or_a_reason(seed, robot, n):
    """Random polylines (not from a planner): either refused with a reason, or every promise holds."""
    rng = np.random.default_rng(seed)
    blocked = rng.random((20, 20)) < 0.05
    grid = pp.GridMap(blocked, resolution_m=0.1)
    path = rng.integers(0, 20, size=(n, 2))
    tr = trajectory(grid, path, robot)
    if tr.success and len(tr.t_s) >= 2:
        check_trajectory(grid, tr, robot.radius_m)
    elif not tr.success:
        assert tr.reason


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10**6), clearance=st.floats(0.0, 2.5))
def test_shortcuts_keep_the_clearance_and_never_lengthen(seed, clearance):
    from petropath.metrics import path_length
    from petropath.trajectory.shortcut import shortcut

    rng = np.random.default_rng(seed)
    blocked = rng.random((16, 16)) < 0.12
    path = rng.uniform(0, 15, size=(int(rng.integers(2, 9)), 2))
    out = shortcut(blocked, path, clearance)
    assert (out[0] == path[0]).all() and (out[-1] == path[-1]).all()
    assert path_length(out) <= path_length(path) + 1e-9
    rows = {tuple(p) for p in path}
    assert all(tuple(p) in rows for p in out)  # a subset of the vertices, in order
    order = [next(i for i, p in enumerate(path) if tuple(p) == tuple(q)) for q in out]
    assert order == sorted(order)
    for a, b in zip(out[:-1], out[1:], strict=True):
        was_a_leg = any((path[i] == a).all() and (path[i + 1] == b).all() for i in range(len(path) - 1))
        if not was_a_leg:  # a new segment: keeps the clearance, checked by brute force
            dense = a + np.linspace(0, 1, 4001)[:, None] * (b - a)
            assert brute_distance(blocked, dense) >= clearance - 1e-9


def test_a_shortcut_through_a_slow_zone_is_not_taken_when_slower():
    """The planner goes around a zone at a tenth of the speed; the chord across it is shorter but
    slower, so the trajectory keeps the detour (both are timed)."""
    cost = np.ones((30, 30))
    cost[8:22, 5:25] = 10.0
    grid = pp.GridMap(np.zeros((30, 30), bool), resolution_m=0.1, cost=cost)
    detour = [[2, 15], [2, 3], [27, 3], [27, 15]]
    with_cuts = trajectory(grid, detour, pp.Robot())
    without = trajectory(grid, detour, pp.Robot(), shortcuts=False)
    assert with_cuts.success and without.success
    assert with_cuts.travel_time_s == pytest.approx(without.travel_time_s)
    straight = trajectory(grid, [[2, 15], [27, 15]], pp.Robot())
    assert straight.travel_time_s > without.travel_time_s


# ----------------------------------------------------------------------------- clothoid ramps
@pytest.mark.parametrize(("k0", "k1", "length"), [(0.0, 0.5, 2.0), (0.0, -1.3, 0.7), (0.8, 0.0, 1.5)])
def test_clothoid_points_match_the_fresnel_integrals(k0, k1, length):
    """Positions by quadrature against scipy's Fresnel integrals (an independent evaluation)."""
    from scipy.special import fresnel

    from petropath.trajectory.curve import Clothoid

    c = Clothoid((1.0, -2.0), 0.3, k0, k1, length)
    u = np.linspace(0.0, 1.0, 7)
    got = c.point_at(u)
    # a ramp from k0 to k1 is part of the standard clothoid k(s') = sigma s' (s' = s + s0)
    sigma = (k1 - k0) / length
    s0 = k0 / sigma
    scale = math.sqrt(math.pi / abs(sigma))

    def std(sp):  # standard clothoid through the origin, heading 0 at s' = 0
        S, C = fresnel(sp / scale)
        return np.column_stack([scale * C, math.copysign(1.0, sigma) * scale * S])

    base = std(np.array([s0]))[0]
    rel = std(s0 + u * length) - base
    phi = 0.3 - math.copysign(1.0, sigma) * 0.5 * abs(sigma) * s0 * s0  # heading at s' = 0
    rot = np.array([[math.cos(phi), -math.sin(phi)], [math.sin(phi), math.cos(phi)]])
    want = np.array([1.0, -2.0]) + rel @ rot.T
    assert np.allclose(got, want, atol=1e-10)
    assert c.heading_at(np.array([1.0]))[0] == pytest.approx(0.3 + (k0 + k1) / 2 * length)
    assert c.curvature_at(np.array([0.0, 1.0])).tolist() == pytest.approx([k0, k1])


def test_bends_have_continuous_curvature_and_bounded_yaw_acceleration():
    """A right angle in the open: ramp, arc, ramp; a slight bend: two ramps and no arc."""
    from petropath.trajectory.curve import Arc, Clothoid
    from petropath.trajectory.rounding import round_corners

    grid = pp.GridMap(np.zeros((60, 60), bool), resolution_m=0.1)
    robot = pp.Robot()
    corner = np.array([[5, 5], [50, 5], [50, 50]], float)
    tr = trajectory(grid, corner, robot, shortcuts=False)
    check_trajectory(grid, tr, robot.radius_m)
    assert tr.stops == 0
    curve, _ = round_corners(grid.blocked, corner, robot, 0.1, robot.radius_m / 0.1)
    assert [type(p).__name__ for p in curve.parts] == ["Line", "Clothoid", "Arc", "Clothoid", "Line"]
    ramp, arc, out = curve.parts[1], curve.parts[2], curve.parts[3]
    assert isinstance(ramp, Clothoid) and isinstance(arc, Arc) and isinstance(out, Clothoid)
    assert (ramp.k0, out.k1) == (0.0, 0.0) and ramp.k1 == pytest.approx(arc.curvature) == out.k0
    # the parts join: each ends where the next starts, heading included
    for a, b in zip(curve.parts[:-1], curve.parts[1:], strict=True):
        assert np.allclose(a.point_at(np.array([1.0])), b.point_at(np.array([0.0])), atol=1e-9)
        da = a.heading_at(np.array([1.0]))[0] - b.heading_at(np.array([0.0]))[0]
        assert abs((da + np.pi) % (2 * np.pi) - np.pi) < 1e-9
    # the ramp is the shortest that keeps v^2 sigma within half the yaw acceleration limit
    v = robot.curve_speed_mps(1 / (arc.radius * 0.1))
    assert v * v * ramp.sharpness / 0.01 == pytest.approx(0.5 * robot.max_yaw_accel_rps2, rel=1e-9)
    # a robot slow to change its yaw rate: longer ramps, slower bends, every limit still kept;
    # on a slight bend with short legs the two ramps take the whole turn (no arc between them)
    gentle = pp.Robot(max_yaw_accel_rps2=0.2)
    tr_gentle = trajectory(grid, corner, gentle, shortcuts=False)
    check_trajectory(grid, tr_gentle, gentle.radius_m)
    gentle_curve, _ = round_corners(grid.blocked, corner, gentle, 0.1, gentle.radius_m / 0.1)
    assert gentle_curve.parts[1].sharpness < ramp.sharpness
    slight = np.array([[5, 5], [12, 6], [19, 5]], float)
    check_trajectory(grid, trajectory(grid, slight, gentle, shortcuts=False), gentle.radius_m)
    curve, _ = round_corners(grid.blocked, slight, gentle, 0.1, gentle.radius_m / 0.1)
    assert [type(p).__name__ for p in curve.parts] == ["Line", "Clothoid", "Clothoid", "Line"]


@given(
    turn=st.floats(0.05, 3.0),
    sign=st.sampled_from([-1.0, 1.0]),
    radius=st.floats(0.5, 40.0),
    share=st.floats(0.0, 1.0),
    heading=st.floats(-3.2, 3.2),
)
@settings(max_examples=200, deadline=None)
def test_a_bend_leaves_and_rejoins_its_legs_tangentially(turn, sign, radius, share, heading):
    """Ramp, arc (or none: ramps taking the whole turn), ramp: the bend starts and ends on the legs
    at the tangent distance, with the legs' headings, and every part joins the next smoothly."""
    from petropath.trajectory.rounding import _bend, _tangent

    ramp = share * radius * turn  # share 1: the two ramps take the whole turn, no arc
    assume(share == 0.0 or ramp > 1e-6)  # the rounding leaves out shorter ramps
    th = sign * turn
    u_in = np.array([math.cos(heading), math.sin(heading)])
    u_out = np.array([math.cos(heading + th), math.sin(heading + th)])
    v = np.array([3.0, -2.0])
    t = _tangent(radius, ramp, th)
    parts = _bend(v, u_in, th, radius, ramp, t)
    assert np.allclose(parts[0].point_at(np.array([0.0]))[0], v - t * u_in, atol=1e-9)
    assert np.allclose(parts[-1].point_at(np.array([1.0]))[0], v + t * u_out, atol=1e-8 * max(1.0, radius))
    end = parts[-1].heading_at(np.array([1.0]))[0]
    assert abs((end - heading - th + np.pi) % (2 * np.pi) - np.pi) < 1e-9
    assert parts[-1].curvature_at(np.array([1.0]))[0] == 0.0 or len(parts) == 1
    for a, b in zip(parts[:-1], parts[1:], strict=True):
        assert np.allclose(a.point_at(np.array([1.0])), b.point_at(np.array([0.0])), atol=1e-9 * max(1.0, radius))
        assert a.curvature_at(np.array([1.0]))[0] == pytest.approx(b.curvature_at(np.array([0.0]))[0])
    assert len(parts) == 3 if 0.0 < share < 0.999 else len(parts) in ((2,) if share == 1.0 else (1, 2, 3))


def test_ramp_clearance_is_a_lower_bound():
    """The sampled ramp clearance never exceeds a brute-force distance from dense ramp points."""
    from petropath.trajectory.curve import Clothoid
    from petropath.trajectory.rounding import parts_clearance

    rng = np.random.default_rng(3)
    blocked = rng.random((30, 30)) < 0.05
    for _ in range(30):
        c = Clothoid(tuple(rng.uniform(5, 25, 2)), rng.uniform(-3, 3), 0.0, rng.uniform(-1, 1), rng.uniform(0.5, 4))
        got = parts_clearance(blocked, [c], 40.0)
        dense = c.point_at(np.linspace(0, 1, 4001))
        assert got <= brute_distance(blocked, dense) + 1e-12
        assert got >= brute_distance(blocked, dense) - 0.011  # within the sampling margin
    # far from everything, many ramps in a row report the reach: the margin does not pile up
    far = Clothoid((15.0, 15.0), 0.0, 0.0, 0.5, 2.0)
    assert parts_clearance(np.pad(np.zeros((30, 30), bool), 1, constant_values=True), [far] * 6, 3.0) == 3.0


def test_bad_options_raise_even_when_the_start_is_too_close():
    b = np.zeros((20, 20), bool)
    b[5, 6] = True
    grid = pp.GridMap(b, resolution_m=0.1)
    tr = plan_trajectory(grid, (5, 5), (15, 15))  # (5, 5) is within the robot's reach of (6, 5)
    assert tr.status is pp.Status.NO_PATH and "within" in tr.reason
    with pytest.raises(pp.InvalidParameter, match="no parameter"):
        plan_trajectory(grid, (5, 5), (15, 15), planner="astar", bogus=1)


def test_never_slower_than_stopping_at_every_corner():
    """A robot very slow to change its yaw rate drives short zigzag legs faster by stopping and
    pivoting than by ramps and arcs: the trajectory then pivots, never slower than the polyline."""
    grid = pp.GridMap(np.zeros((20, 40), bool), resolution_m=0.1)
    slow_yaw = pp.Robot(
        max_yaw_accel_rps2=0.5,
        max_speed_mps=1.0,
        max_accel_mps2=1.0,
        max_decel_mps2=1.0,
        max_lateral_accel_mps2=1.0,
        max_yaw_rate_rps=1.0,
        radius_m=0.125,
        safety_m=0.0,
    )
    path = np.array([[2, 10], [6, 6], [10, 10], [14, 6], [18, 10]], float)
    tr = trajectory(grid, path, slow_yaw, shortcuts=False)
    check_trajectory(grid, tr, slow_yaw.radius_m)
    assert tr.travel_time_s <= travel_time_s(path, slow_yaw, 0.1) + 1e-9
    assert tr.stops == 3 and "faster than the bends" in tr.reason
    gentle_free = trajectory(grid, path, pp.Robot(max_yaw_accel_rps2=30.0), shortcuts=False)
    assert gentle_free.stops == 0  # a robot quick to yaw takes the bends


def test_no_sample_twice_where_a_breakpoint_meets_a_grid_point():
    """Query 13380 of ``benchmarks/trajectory_invariants.py --seed 17``: a speed breakpoint 1e-15
    m from a regular sample gave a second sample at the same point, 4e-16 s earlier."""
    grid = pp.plant_map(43, width_m=10, height_m=10, resolution_m=0.2)
    robot = pp.Robot(
        radius_m=0.22187855660803818, safety_m=0.050038299669619084, max_speed_mps=1.83235909526291,
        max_reverse_speed_mps=0.7901916890335036, max_accel_mps2=0.4284885509840617,
        max_decel_mps2=1.288739190201423, max_lateral_accel_mps2=1.0960433846295283,
        max_yaw_rate_rps=1.271379298464079, max_yaw_accel_rps2=6.228651545039931,
    )  # fmt: skip
    tr = plan_trajectory(grid, (28, 2), (2, 11), robot=robot)
    assert tr.success and (np.diff(tr.t_s) > 0).all()
    check_trajectory(grid, tr, robot.radius_m)


@pytest.mark.parametrize(
    "path", [[[3, 3], [3, 3]], [[1, 1], [5, 5], [1, 1]], [[1, 1], [1, 1], [5, 5]], [[1, 1], [5, 5], [5, 5], [9, 1]]]
)
def test_repeated_and_returning_vertices_give_no_nan(path):
    """Repeated vertices, and a path back to its start (which the shortcut pulls to one point),
    used to divide by a zero leg (a RuntimeWarning and NaN directions); now warnings are errors."""
    import warnings

    grid = pp.GridMap(np.zeros((20, 20), bool), resolution_m=0.1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for shortcuts in (True, False):
            tr = trajectory(grid, np.array(path), pp.Robot(), shortcuts=shortcuts)
            assert tr.success and math.isfinite(tr.travel_time_s)
            if len(tr.t_s) >= 2:
                check_trajectory(grid, tr, pp.Robot().radius_m)
            assert np.allclose(tr.xy_m[-1], grid.cells_to_world([path[-1]])[0])


def test_a_tiny_ramp_is_kept_so_the_yaw_rate_never_jumps():
    # a QA find: a yaw acceleration of 1000 rad/s^2 with a tiny yaw rate made the ramps shorter
    # than 1e-6 cells, which were dropped: the yaw rate stepped by 2 x max_yaw_rate_rps at once
    robot = pp.Robot(radius_m=0.05, safety_m=0.0, max_speed_mps=0.05, max_accel_mps2=0.5, max_decel_mps2=1.0,
                     max_lateral_accel_mps2=1e-4, max_yaw_rate_rps=0.01, max_yaw_accel_rps2=1000.0)  # fmt: skip
    grid = pp.GridMap(np.zeros((20, 20), bool), resolution_m=0.1)
    tr = pp.trajectory(grid, np.array([[2, 2], [8, 2], [10, 4], [16, 4]], float), robot, shortcuts=False)
    assert tr.status == "success"
    check_trajectory(grid, tr, robot.radius_m)


def test_min_clearance_is_the_distance_not_the_search_radius():
    # a QA find: a ramp's lower bound min(d, reach + h) - h rounded to just below the search
    # radius when nothing was within it, and the radius (radius_m + 2 cells) was reported
    b = np.zeros((23, 20), bool)
    b[16:20, 15:19] = True
    grid = pp.GridMap(b, resolution_m=0.2)
    robot = pp.Robot(
        radius_m=0.39854669756077915, safety_m=0.0, max_speed_mps=0.1371453546307591,
        max_reverse_speed_mps=0.09891035751707362, max_accel_mps2=0.15095134480565137,
        max_decel_mps2=0.7267839622778447, max_lateral_accel_mps2=0.35167799403768324,
        max_yaw_rate_rps=3.6440288107355934, max_yaw_accel_rps2=6.368137937276126,
        min_turn_radius_m=0.262309420635943,
    )  # fmt: skip
    tr = pp.plan_trajectory(grid, (10, 4), (4, 4), robot=robot, start_heading_rad=0.5654215581927411)
    assert tr.status == "success"
    centres = grid.cells_to_world(np.argwhere(b)[:, ::-1])
    nearest = np.min(np.hypot(*(tr.xy_m[:, None, :] - centres[None, :, :]).transpose(2, 0, 1)))
    # the samples are at most half a cell apart: the curve's minimum is within a quarter cell of theirs
    assert nearest - 0.25 * grid.resolution_m <= tr.min_clearance_m <= nearest + 1e-9


def _interval_arcs_match_speeds(tr) -> None:
    """Constant acceleration between samples: (v0 + v1) / 2 dt is the (straight) distance between them."""
    v = np.abs(tr.speed_mps)
    by_speed = 0.5 * (v[:-1] + v[1:]) * np.diff(tr.t_s)
    chord = np.hypot(*np.diff(tr.xy_m, axis=0).T)
    np.testing.assert_allclose(by_speed, chord, rtol=1e-9, atol=1e-12)


def test_an_acceleration_breakpoint_near_a_long_lines_start_is_sampled():
    # a QA find: samples 1e-9 * max(L, 1) apart were merged, so on a 30 m line the end of the
    # acceleration, 2e-8 m in, was lost and the speeds integrated to 29.51 m
    grid = pp.GridMap(np.zeros((5, 40), bool), resolution_m=1.0)
    robot = pp.Robot(max_speed_mps=0.002, max_accel_mps2=100.0, max_decel_mps2=100.0)
    tr = pp.trajectory(grid, np.array([[1.0, 2.0], [31.0, 2.0]]), robot)
    assert tr.t_s[1] == pytest.approx(0.002 / 100.0, rel=1e-9)
    _interval_arcs_match_speeds(tr)
    assert np.all(np.diff(tr.t_s) > 0)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    speed=st.floats(1e-3, 50.0), accel=st.floats(1e-3, 100.0), decel=st.floats(1e-3, 100.0),
    length=st.floats(0.01, 60.0), res=st.sampled_from([0.01, 0.1, 1.0]),
)  # fmt: skip
def test_every_sample_interval_is_constant_acceleration(speed, accel, decel, length, res):
    cells = length / res
    grid = pp.GridMap(np.zeros((5, int(cells) + 4), bool), resolution_m=res)
    robot = pp.Robot(radius_m=0.5 * res, safety_m=0.0, max_speed_mps=speed, max_accel_mps2=accel, max_decel_mps2=decel)
    tr = pp.trajectory(grid, np.array([[1.0, 2.0], [1.0 + cells, 2.0]]), robot)
    assert tr.status == "success"
    assert np.all(np.diff(tr.t_s) > 0)
    _interval_arcs_match_speeds(tr)


def test_a_huge_clearance_is_refused_and_the_kernels_never_overflow():
    # a QA find: clearance_m=1e20 overflowed the kernels' int(ceil(x + reach)) cell index, no
    # cell was looked at, and the trajectory succeeded with a made-up clearance of 1e20 m
    grid = pp.plant_map(1, width_m=5, height_m=5)
    s, _ = pp.plant_query(grid)
    path = np.array([[s[0], s[1]], [s[0] + 1, s[1]]], float)
    for bad in (1e20, 1e300, trajectory_api.MAX_CLEARANCE_M * 1.01, True, np.bool_(True), "1"):
        with pytest.raises(InvalidParameter, match="clearance_m") as err:
            trajectory(grid, path, clearance_m=bad)
        assert err.value.field == "clearance_m"
    assert trajectory(grid, path, clearance_m=trajectory_api.MAX_CLEARANCE_M).status == "no_path"
    true = path_clearance_m(grid, path) / grid.resolution_m
    for reach in (1e17, 1e20, 1e300, math.inf):
        assert segment_clearance(grid.blocked, *path[0], *path[1], reach) == pytest.approx(true)
        assert arc_clearance(grid.blocked, path[0][0], path[0][1], 1.0, 0.0, 1.0, reach) < 1e6
        assert points_clearance(grid.blocked, path, reach) < 1e6


def test_non_boolean_flags_and_boolean_paths_are_refused():
    grid = pp.plant_map(1, width_m=5, height_m=5)
    s, e = pp.plant_query(grid)
    with pytest.raises(InvalidParameter, match="shortcuts") as err:
        plan_trajectory(grid, s, e, shortcuts="no")
    assert err.value.field == "shortcuts"
    with pytest.raises(InvalidParameter, match="shortcuts"):
        trajectory(grid, np.array([s, e], float), shortcuts=0)
    for path in (np.array([[True, False], [True, True]]), [["1", "2"], ["3", "4"]], [[1, True], [2, 2]]):
        with pytest.raises(InvalidParameter, match="path") as err:
            trajectory(grid, path)
        assert err.value.field == "path"
