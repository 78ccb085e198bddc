"""The Simulation class: its recovery state machine, the planning rule, the tracked trajectory,
the record, and collision freedom on random maps with random robots."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.spatial import cKDTree

import petropath as pp
from helpers import random_boxes, simulate_in_room
from petropath.errors import InvalidParameter
from petropath.local import (
    ClearanceField,
    DWAChoice,
    DWAParams,
    Mode,
    Recovery,
    SimParams,
    Simulation,
    place_temporary_obstacles,
    plan_global,
    simulate,
    unicycle_arc,
)
from petropath.local.reference import desired_speed
from petropath.planners.result import Status


def exact_clearance(grid: pp.GridMap, xy: np.ndarray) -> np.ndarray:
    """Exact distance (m) from world points to the nearest blocked cell centre, border ring included."""
    blocked = np.pad(grid.blocked, 1, constant_values=True)
    centres = grid.cells_to_world((np.argwhere(blocked) - 1)[:, ::-1])
    return cKDTree(centres).query(xy)[0]


# ------------------------------------------------------------------ the recovery state machine
def test_recovery_alternates_tracking_and_escaping_while_stalled():
    blocked = np.zeros((30, 30), bool)
    blocked[10:20, 16:] = True  # a block east of the robot
    field = ClearanceField(pp.GridMap(blocked, resolution_m=0.1))
    p = np.array([1.35, 1.5])  # 0.3 m west of the block's first column of centres
    params = SimParams(stall_s=2.0, stall_track_s=4.0)
    rec = Recovery(p.copy())
    modes = []
    for k in range(121):  # 12 s standing still
        t = round(0.1 * k, 9)
        rec.update(p, t, params, field)
        modes.append(rec.mode(t))
    # nothing for 2 s, then the first stall tracks, 2 s later the second escapes, then tracking again
    first = modes.index(Mode.TRACKING)
    assert all(m is None for m in modes[:first]) and 2.0 < 0.1 * first <= 2.2
    second = modes.index(Mode.ESCAPING)
    assert 2.0 < 0.1 * (second - first) <= 2.2
    assert Mode.TRACKING in modes[second:]
    assert rec.stalls >= 4
    # the escape point lies up the clearance gradient: away from the block
    rec2 = Recovery(p.copy(), stalls=1)
    rec2.update(p, 2.5, params, field)
    assert rec2.mode(2.5) is Mode.ESCAPING and rec2.escape_to_m[0] < p[0]
    assert field.bilinear(rec2.escape_to_m) > field.bilinear(p)
    # a robot that keeps moving never stalls
    rec3 = Recovery(p.copy())
    for k in range(100):
        q = p + np.array([0.0, 0.02 * k])
        rec3.update(q, 0.1 * k, params, field)
        assert rec3.mode(0.1 * k) is None
    assert rec3.stalls == 0


class _Frozen(Simulation):
    """A simulation whose local planner never moves the robot: a forced stall."""

    def _command(self, mode):
        return DWAChoice(0.0, 0.0, 0, 1, float("nan"), np.zeros((1, 2)))


def test_forced_stall_in_the_loop_tracks_then_escapes_then_ends_stuck():
    grid = pp.plant_map(0)
    start, goal = pp.plant_query(grid)
    params = SimParams(stall_s=1.0, stall_track_s=3.0, progress_window_s=4.0, max_no_progress_replans=2)
    sim = _Frozen(grid, start, goal, params=params)
    seen = []
    while (status := sim.step()) is None:
        seen.append(sim.mode)
    r = sim.result()
    assert status is Status.STUCK and "no progress" in r.reason
    assert r.replans == 2 and all("no progress" in why for _, why in r.replan_log)
    # the recorded modes are the state machine's: driving, then tracking, then escaping
    modes = list(r.mode[1:])
    assert modes == [m.value for m in seen]
    k_track, k_escape = modes.index("tracking"), modes.index("escaping")
    assert set(modes[:k_track]) <= {"driving", "narrow"} and k_track < k_escape
    assert r.stalls >= 2 and r.tracking_steps >= len(modes) - k_track - 1
    assert np.all(r.v == 0) and r.driven_length_m == 0.0


# ------------------------------------------------------------------ the planning rule, one for all
def test_one_planning_inflation_for_simulation_and_scenarios():
    grid = pp.plant_map(2)
    start, goal = pp.plant_query(grid)
    robot = pp.Robot()
    sc = place_temporary_obstacles(grid, start, goal, 2, seed=2, robot=robot)
    r = simulate(sc.known_map, start, goal, true_map=sc.true_map, robot=robot, params=SimParams(time_limit_s=0.5))
    assert np.array_equal(sc.reference_path, r.global_paths[0])  # the same first plan
    plan, why = plan_global(grid, start, goal, robot, extra_clearance_m=0.1, planner="astar")
    assert plan.inflation_m == pytest.approx(robot.inflation_m + 0.1) and "0.30 m" in why
    core = plan.cells[: plan.n_core]
    assert grid.clearance_m[core[:, 1], core[:, 0]].min() > robot.inflation_m + 0.1 - 1e-9
    # a corridor whose middle row is 0.2 m from the walls' centres: closed at the default
    # inflation_m, open for a robot with a 1.5 cm safety band, which falls back from 0.265 m to 0.165 m
    blocked = np.zeros((21, 60), bool)
    blocked[:, 20:40] = True
    blocked[9:12, 20:40] = False  # three free rows
    narrow = pp.GridMap(blocked, resolution_m=0.1)
    ends = ((5, 10), (54, 10))
    closed, why3 = plan_global(narrow, *ends, robot, extra_clearance_m=0.1, planner="astar")
    assert closed is None and "inflation 0.30 m" in why3 and "inflation 0.20 m" in why3
    slim, _ = plan_global(narrow, *ends, pp.Robot(safety_m=0.015), extra_clearance_m=0.1, planner="astar")
    assert slim is not None and slim.inflation_m == pytest.approx(0.165)


# ------------------------------------------------------------------ tracking the smoothed trajectory
@pytest.fixture(scope="module")
def clear_run():
    # an L-shaped corridor, 0.9 m wide, and a robot gentle in bends (0.2 m/s^2 sideways): its
    # trajectory slows to about 0.32 m/s in the corner
    blocked = np.ones((40, 40), bool)
    blocked[29:38, 2:38] = False
    blocked[2:38, 29:38] = False
    grid = pp.GridMap(blocked, resolution_m=0.1)
    robot = pp.Robot(max_lateral_accel_mps2=0.2)
    ends = ((5, 33), (33, 5))
    poly = simulate(grid, *ends, robot=robot, params=SimParams(track_trajectory=False))
    return grid, simulate(grid, *ends, robot=robot), poly


def test_tracks_the_trajectory_and_reports_planned_against_driven_time(clear_run):
    grid, r, poly = clear_run
    assert r.reached and r.reference == "trajectory" and r.smoothed_plans == len(r.global_paths) == 1
    start, goal = r.start, r.goal
    traj = pp.trajectory(grid, r.global_paths[0], r.robot)
    assert r.planned_time_s == pytest.approx(traj.travel_time_s)
    assert r.planned_length_m == pytest.approx(traj.length_m, rel=1e-6)
    # nothing unexpected on the way: it drives the plan in about the planned time
    assert 0.95 <= r.time_ratio <= 1.1, (r.sim_time_s, r.planned_time_s)
    assert r.driven_length_m == pytest.approx(traj.length_m, rel=0.05)
    # the speed profile caps the command wherever the trajectory slows for the bend (the cap is
    # read at the projection one period ahead, never below 5 cm/s: here at the sample nearest to
    # where the command took the robot, which may still differ by one period's acceleration)
    d = cKDTree(traj.xy_m).query(r.xy[1:])[1]
    cap = desired_speed(traj.speed_mps, traj.curvature_1pm, r.robot)[d]
    slow = cap < 0.9 * r.robot.max_speed_mps
    assert slow.sum() >= 5 and np.all(r.v[1:][slow] <= np.maximum(cap[slow], 0.05) + 0.05 + 0.02)
    assert np.abs(r.v * r.omega).max() <= r.robot.max_lateral_accel_mps2 + 1e-9
    # the polyline run: its planned time is the polyline's physical travel time (stops at corners)
    assert poly.reference == "polyline" and poly.smoothed_plans == 0
    assert poly.planned_time_s == pytest.approx(pp.motion.path_travel_time_s(grid, poly.global_paths[0], r.robot))
    assert poly.planned_time_s >= r.planned_time_s
    assert start == poly.start and goal == poly.goal
    assert poly.reached and abs(poly.sim_time_s - poly.planned_time_s) > 0.05 * poly.planned_time_s


def test_desired_speed_drops_only_the_start_from_rest():
    grid = pp.plant_map(2)
    robot = pp.Robot()
    plan, _ = plan_global(grid, *pp.plant_query(grid), robot, extra_clearance_m=0.1, planner="astar")
    traj = pp.trajectory(grid, plan.cells, robot)
    v = desired_speed(traj.speed_mps, traj.curvature_1pm, robot)
    assert np.all(v >= traj.speed_mps - 1e-12) and np.all(v <= robot.max_speed_mps + 1e-12)
    k = int(np.flatnonzero(np.diff(traj.speed_mps) < -1e-9)[0])
    assert np.array_equal(v[k:], traj.speed_mps[k:]) and v[0] > 0.0 and v[-1] == 0.0


# ------------------------------------------------------------------ the record
def test_to_record_is_plain_json(clear_run):
    _, r, _ = clear_run
    rec = r.to_record()
    text = json.dumps(rec, allow_nan=False)  # no NaN or inf anywhere
    back = json.loads(text)
    assert back["status"] == "reached" and back["reference"] == "trajectory"
    assert back["trajectory"]["x"] == pytest.approx(r.x.tolist())
    assert set(back["trajectory"]["mode"]) <= {m.value for m in Mode}
    assert back["robot"] == r.robot.as_dict() and back["dwa"]["safety_margin_m"] == r.dwa.safety_margin_m
    grid = pp.plant_map(0)
    start, goal = pp.plant_query(grid)
    ys, xs = np.mgrid[0 : grid.height, 0 : grid.width]
    ring = np.abs(np.hypot(xs - goal[0], ys - goal[1]) - 6.0) <= 1.0  # a wall around the goal
    stuck = simulate(grid.add_obstacles(ring), start, goal)
    assert stuck.status is Status.NO_PATH and stuck.reference == "none"
    rec2 = json.loads(json.dumps(stuck.to_record(), allow_nan=False))
    assert rec2["time_ratio"] is None and rec2["driven_time_s"] is None


# ------------------------------------------------------------------ collision freedom (hypothesis)
@st.composite
def worlds(draw):
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    blocked = random_boxes(rng, 40, 40, draw(st.integers(0, 6)))
    robot = pp.Robot(
        radius_m=draw(st.floats(0.08, 0.2)),
        safety_m=draw(st.floats(0.0, 0.05)),
        max_speed_mps=draw(st.floats(0.2, 0.8)),
        max_accel_mps2=draw(st.floats(0.3, 1.5)),
        max_decel_mps2=draw(st.floats(0.5, 2.0)),
        max_lateral_accel_mps2=draw(st.floats(0.2, 1.5)),
        max_yaw_rate_rps=draw(st.floats(0.8, 2.5)),
        max_yaw_accel_rps2=draw(st.floats(1.5, 6.0)),
        max_total_accel_mps2=draw(st.none() | st.floats(0.3, 2.0)),
    )
    return pp.GridMap(blocked, resolution_m=0.1), robot, seed, draw(st.integers(0, 3))


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(worlds())
def test_never_collides_on_random_maps_with_random_robots(world):
    grid, robot, seed, n_temp = world
    rng = np.random.default_rng(seed)
    run = simulate_in_room(grid, robot, rng, n_temp, seed, time_limit_s=25.0, farthest=True)
    if run is None:
        return
    r, sc, dwa = run
    assert not r.collided and r.status is not Status.COLLIDED, r.reason
    # checked independently: exact distance to the true blocked centres at 20 points per period
    fine = np.linspace(0.0, dwa.dt_s, 21)
    fx, fy, _ = unicycle_arc(r.x[:-1, None], r.y[:-1, None], r.theta[:-1, None], r.v[1:, None], r.omega[1:, None], fine)
    pts = np.vstack([r.xy, np.column_stack([fx.ravel(), fy.ravel()])])
    assert exact_clearance(sc.true_map, pts).min() >= robot.radius_m
    # and within the robot's limits at every step
    dv, tol = np.diff(r.v), 1e-9
    assert np.all(dv <= robot.max_accel_mps2 * dwa.dt_s + tol) and np.all(-dv <= robot.max_decel_mps2 * dwa.dt_s + tol)
    assert np.all(np.abs(r.omega) <= robot.max_yaw_rate_rps + tol) and np.all(r.v <= robot.max_speed_mps + tol)
    assert np.all(np.abs(r.v * r.omega) <= robot.max_lateral_accel_mps2 + tol)
    if robot.max_total_accel_mps2 is not None:  # the friction circle, over each period's change
        lateral = np.abs(r.v * r.omega)
        whole = np.hypot(dv / dwa.dt_s, np.maximum(lateral[1:], lateral[:-1]))
        assert np.all(whole <= robot.max_total_accel_mps2 + 1e-6), whole.max()


def test_rollout_points_lie_close_enough_for_the_margin_to_cover_the_motion():
    from petropath.local.dwa import chord_limit_m, rollout_substeps

    robot = pp.Robot()
    assert DWAParams().substeps(robot) == 1  # the default robot and period: one point a period
    # the chord bound: the midpoint of a chord of that length between two points at r + d keeps r
    r, d = 0.15, 0.005
    half = chord_limit_m(r, d) / 2
    assert np.hypot(half, np.sqrt((r + d) ** 2 - half**2)) == pytest.approx(r + d)
    assert np.sqrt((r + d) ** 2 - half**2) == pytest.approx(r)
    fast = pp.Robot(radius_m=0.05, safety_m=0.0, max_speed_mps=2.0, max_accel_mps2=5, max_decel_mps2=5,
                    max_lateral_accel_mps2=5, max_yaw_rate_rps=4, max_yaw_accel_rps2=20)  # fmt: skip
    m = rollout_substeps(2.0, 1.0, 0.05, 0.005)
    assert m == DWAParams(dt_s=1.0, horizon_s=2.0).substeps(fast) and 2.0 / m <= chord_limit_m(0.05, 0.003)


@pytest.mark.parametrize(
    "robot, dwa, params",
    [
        # a QA find: a 0.5 s period let the default robot pass through a cell centre between two
        # roll-out points 0.25 m apart (collided at 5.5 s)
        (pp.Robot(), DWAParams(dt_s=0.5), SimParams()),
        # and a 2 m/s robot at 1 s periods went 0.036 m into its radius unreported (status stuck)
        (
            pp.Robot(radius_m=0.05, safety_m=0.0, max_speed_mps=2.0, max_accel_mps2=5, max_decel_mps2=5,
                     max_lateral_accel_mps2=5, max_yaw_rate_rps=4, max_yaw_accel_rps2=20),
            DWAParams(dt_s=1.0, horizon_s=2.0),
            SimParams(time_limit_s=None, sensor_range_m=8.0),
        ),
    ],
)  # fmt: skip
def test_long_periods_and_fast_robots_keep_their_radius(robot, dwa, params):
    grid = pp.plant_map(3 if dwa.dt_s == 0.5 else 0)
    scene = place_temporary_obstacles(grid, (2, 2), (98, 98), 3, seed=3 if dwa.dt_s == 0.5 else 0, robot=robot)
    r = simulate(grid, (2, 2), (98, 98), true_map=scene.true_map, robot=robot, dwa=dwa, params=params)
    _assert_never_collided(r, scene.true_map, robot, dwa.dt_s)


def _assert_never_collided(r, true_map: pp.GridMap, robot: pp.Robot, dt_s: float) -> None:
    """The run did not collide, and independently: the exact arcs it drove, 40 instants a period,
    keep the radius from every blocked centre of the true map."""
    assert r.status is not Status.COLLIDED and r.min_clearance_m >= robot.radius_m
    u = np.linspace(0.0, 1.0, 41)[1:]
    xs, ys, _ = unicycle_arc(r.x[:-1, None], r.y[:-1, None], r.theta[:-1, None], r.v[1:, None], r.omega[1:, None],
                             dt_s * u[None, :])  # fmt: skip
    centres = true_map.cells_to_world(np.argwhere(true_map.blocked)[:, ::-1])
    d, _ = cKDTree(centres).query(np.column_stack([xs.ravel(), ys.ravel()]))
    assert d.min() >= robot.radius_m - 1e-9


def test_braking_holds_the_arc_when_the_yaw_rate_cannot_fall_as_fast():
    # a QA find: braking at 0.1 m/s^2 with a yaw acceleration of 0.2 rad/s^2, the speed fell
    # faster than the yaw rate could, the arc tightened and the robot curled into a wall
    robot = pp.Robot(radius_m=0.2, safety_m=0.0, max_decel_mps2=0.1, max_yaw_accel_rps2=0.2, max_yaw_rate_rps=4.0,
                     max_lateral_accel_mps2=2.0)  # fmt: skip
    grid = pp.plant_map(11)
    scene = place_temporary_obstacles(grid, (2, 2), (98, 98), 3, seed=11, robot=robot)
    # the range it was found with (the default grows with the stopping distance, 2.0 m here)
    params = SimParams(start_theta_rad=2.8, time_limit_s=None, sensor_range_m=1.5)
    r = simulate(grid, (2, 2), (98, 98), true_map=scene.true_map, robot=robot, params=params)
    _assert_never_collided(r, scene.true_map, robot, DWAParams().dt_s)


def test_a_fast_robot_senses_as_far_as_it_needs_to_stop():
    # a QA find: a 2 m/s robot braking at 0.5 m/s^2 (4.2 m to stop) sensed 1.5 m ahead and drove
    # into an obstacle it saw too late; the CLI and the service could not change the range
    robot = pp.Robot(safety_m=0.0, max_speed_mps=2.0, max_decel_mps2=0.5)
    grid = pp.plant_map(23)
    scene = place_temporary_obstacles(grid, (2, 2), (98, 98), 5, seed=123, robot=robot)
    sim = Simulation(grid, (2, 2), (98, 98), true_map=scene.true_map, robot=robot)
    assert sim.sensor_range_m >= 0.2 + 4.0 + robot.radius_m
    assert Simulation(grid, (2, 2), (98, 98), true_map=scene.true_map).sensor_range_m == 1.5
    r = sim.run()
    assert r.status is not Status.COLLIDED and r.min_clearance_m >= robot.radius_m
    assert r.to_record()["sim"]["sensor_range_m"] == sim.sensor_range_m  # the range used is recorded
    with pytest.raises(InvalidParameter, match="start_theta_rad"):
        SimParams(start_theta_rad=float("inf"))


def test_a_start_on_its_radius_is_refused():
    # a QA find: a start exactly on its radius (a 0.3 m robot at (2, 2), 0.3 m from the cells
    # beyond the map's edge) was accepted and drove 0.06 mm into it in 5 of 12 headings
    from petropath.errors import InvalidStart

    robot = pp.Robot(radius_m=0.3, safety_m=0.0)
    with pytest.raises(InvalidStart, match="keeps less than 0.005 m"):
        Simulation(pp.plant_map(2), (2, 2), (98, 98), robot=robot, params=SimParams(start_theta_rad=1.409))
    Simulation(pp.plant_map(2), (3, 3), (98, 98), robot=robot)  # a cell further in is fine


def test_refusals_name_the_robots_own_cells():
    # a QA find: a robot that cannot pivot plans on the map walled by one ring of cells, and its
    # refusals named that map's cells, "the goal (99, 99)" for the goal (98, 98)
    from petropath.local.reference import _known_cells

    r = simulate(pp.plant_map(1), (2, 2), (98, 98), robot=pp.Robot(min_turn_radius_m=100.0))
    assert r.status is Status.NO_PATH
    assert "(98, 98)" in r.reason and "(99, 99)" not in r.reason
    assert _known_cells("at the corner (26, 54), and (1, 1)") == "at the corner (25, 53), and (0, 0)"


def test_a_robot_that_brakes_gently_is_not_taken_for_stalled_and_is_told_why_it_is_slow():
    """A friction circle of 0.01 m/s^2: setting off it covers 0.02 m in the 2 s stall window, under
    the 0.1 m threshold, so it went from recovery to recovery (156 stalls) until the time limit.
    The thresholds are now a quarter of what it drives from rest in the window, and the timeout
    says that its braking caps its speed (DWA admits only what it can brake from within its
    horizon)."""
    robot = pp.Robot(max_total_accel_mps2=0.01)
    assert pp.Robot().reach_from_rest_m(0.5) == pytest.approx(0.0625) and pp.Robot().reach_from_rest_m(2.0) == 0.75
    assert robot.reach_from_rest_m(2.0) == pytest.approx(0.02)
    grid = pp.plant_map(2)
    r = simulate(grid, *pp.plant_query(grid), robot=robot, params=SimParams(time_limit_s=None))
    assert r.status is Status.TIMEOUT and r.stalls <= 2, (r.reason, r.stalls)
    assert "its braking (0.01 m/s^2) lets it drive at most 0.038 m/s within DWA's 2 s horizon" in r.reason


def test_a_very_slow_robot_arrives_instead_of_ending_stuck():
    # progress was measured to the nearest point of the dense curve (5 cm apart), which grew for
    # half a step after each point: a robot slower than 4.5 mm/s "made no progress" at top speed
    grid = pp.GridMap(np.zeros((10, 40), bool), resolution_m=0.1)
    r = simulate(grid, (3, 5), (7, 5), robot=pp.Robot(max_speed_mps=0.001), params=SimParams(time_limit_s=None))
    assert r.status is Status.REACHED, r.reason
