"""Simulating a robot that cannot pivot (``min_turn_radius_m > 0``): it tracks a route with
reversing leg by leg, never turns tighter than its radius, and backs up instead of pivoting."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import petropath as pp
from helpers import random_boxes, simulate_in_room
from petropath.cli import cli
from petropath.local import DWAParams, SimParams, place_temporary_obstacles, simulate
from petropath.local.clearance import ClearanceField
from petropath.local.dwa import dwa_step, pursuit_command
from petropath.local.kinematics import unicycle_arc
from petropath.local.reference import Legs, plan_route
from petropath.planners.result import Status
from test_hybrid import hairpin
from test_local_sim import exact_clearance


def run_violations(r, robot: pp.Robot, true_map: pp.GridMap, dwa: DWAParams, heading: float | None = None) -> list[str]:
    """The promises a simulated run breaks, checked from its record alone (empty: none), for any
    robot: speed limits both ways (a robot that pivots never reverses), speeding up within
    ``max_accel_mps2`` and braking within ``max_decel_mps2`` (on the speed's magnitude), a change
    of direction only through rest, lateral acceleration, the whole acceleration (a friction
    circle, when the robot has one), yaw rate, the turning radius of a robot
    that cannot pivot (``|omega| <= |v| / r``: no turning at rest), the start heading, and the
    exact clearance to the true obstacle centres at 20 points per period (used by
    ``benchmarks/simulate_invariants.py`` too)."""
    tol, bad = 1e-9, []
    v, w = r.v[1:], r.omega[1:]
    back = min(robot.max_speed_mps, robot.max_reverse_speed_mps) if robot.min_turn_radius_m > 0 else 0.0
    if np.any(v > robot.max_speed_mps + tol) or np.any(-v > back + tol):
        bad.append("speed")
    signs = np.sign(np.where(np.abs(r.v) < 1e-9, 0.0, r.v))  # below 1e-9 m/s is rest (0.1 - 0.1 in floats)
    if np.any(signs[1:] * signs[:-1] < 0):
        bad.append("direction changed without stopping")
    ds = np.diff(np.abs(r.v))
    if np.any(ds > robot.max_accel_mps2 * dwa.dt_s + tol) or np.any(-ds > robot.max_decel_mps2 * dwa.dt_s + tol):
        bad.append("acceleration")
    if np.any(np.abs(v * w) > robot.max_lateral_accel_mps2 + tol):
        bad.append("lateral acceleration")
    if robot.max_total_accel_mps2 is not None:  # the friction circle over each period's change
        lateral = np.abs(r.v * r.omega)
        whole = np.hypot(ds / dwa.dt_s, np.maximum(lateral[1:], lateral[:-1]))
        if np.any(whole > robot.max_total_accel_mps2 + 1e-6):
            bad.append("total acceleration")
    if np.any(np.abs(w) > robot.max_yaw_rate_rps + tol):
        bad.append("yaw rate")
    if robot.min_turn_radius_m > 0 and np.any(np.abs(w) > np.abs(v) / robot.min_turn_radius_m + tol):
        bad.append("turning radius")
    if heading is not None and abs(r.theta[0] - heading) > 1e-12:
        bad.append("start heading")
    fine = np.linspace(0.0, dwa.dt_s, 21)
    fx, fy, _ = unicycle_arc(r.x[:-1, None], r.y[:-1, None], r.theta[:-1, None], v[:, None], w[:, None], fine)
    pts = np.vstack([r.xy, np.column_stack([fx.ravel(), fy.ravel()])])
    if r.collided or exact_clearance(true_map, pts).min() < robot.radius_m:
        bad.append("clearance")
    return bad


def check_car_run(r, robot: pp.Robot, true_map: pp.GridMap, dwa: DWAParams) -> None:
    """Assert :func:`run_violations` finds nothing."""
    bad = run_violations(r, robot, true_map, dwa)
    assert not bad, (bad, r.reason)


@pytest.mark.parametrize("seed", [0, 2, 8])
def test_car_like_robot_with_temporary_obstacles_keeps_its_radius(seed):
    robot = pp.Robot(min_turn_radius_m=0.5)
    grid = pp.plant_map(seed, width_m=10, height_m=10)
    s, g = pp.plant_query(grid)
    sc = place_temporary_obstacles(grid, s, g, 3, seed=seed, robot=robot)
    dwa = DWAParams()
    r = simulate(grid, s, g, true_map=sc.true_map, robot=robot, dwa=dwa)
    assert r.reached, r.reason
    assert r.reference == "trajectory" and r.smoothed_plans == r.replans + 1
    check_car_run(r, robot, sc.true_map, dwa)


@pytest.mark.parametrize("radius, heading", [(0.9, math.pi / 2), (0.6, math.pi)])
def test_facing_a_wall_it_backs_up_along_the_route(radius, heading):
    """In a 0.9 m corridor, facing the wall or away from the way out, the route has cusps and the
    robot drives them: backwards at its reverse speed, stopping at each change of direction."""
    grid = hairpin()
    robot = pp.Robot(min_turn_radius_m=radius)
    dwa = DWAParams()
    r = simulate(grid, (12, 8), (5, 23), robot=robot, dwa=dwa, params=SimParams(start_theta_rad=heading))
    assert r.reached, r.reason
    assert abs(r.theta[0] - heading) < 1e-12
    assert r.reverse_time_s > 0 and r.cusps >= 1
    assert r.time_ratio < 2.0, r  # it drives the route it planned, not a detour (measured 1.47 at most)
    check_car_run(r, robot, grid, dwa)
    rec = json.loads(json.dumps(r.to_record()))
    assert rec["cusps"] == r.cusps and rec["reverse_time_s"] == pytest.approx(r.reverse_time_s)


def test_a_pivoting_robot_never_reverses_and_a_car_never_pivots():
    """The same query: the differential drive turns on the spot to face its route; the car with
    the same start heading cannot, so it reverses or bends, and never turns at rest."""
    grid = hairpin()
    params = SimParams(start_theta_rad=math.pi)
    pivot = simulate(grid, (12, 8), (5, 23), robot=pp.Robot(), params=params)
    car = simulate(grid, (12, 8), (5, 23), robot=pp.Robot(min_turn_radius_m=0.6), params=params)
    assert pivot.reached and car.reached
    assert pivot.v.min() >= 0 and pivot.reverse_time_s == 0 and pivot.cusps == 0
    at_rest = np.abs(pivot.v[1:]) < 1e-12
    assert np.any(at_rest & (np.abs(pivot.omega[1:]) > 0.1)), "the pivoting robot should turn on the spot"
    assert np.all(np.abs(car.omega[1:][np.abs(car.v[1:]) < 1e-12]) < 1e-12)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    x=st.floats(0.3, 3.7),
    y=st.floats(0.3, 3.7),
    theta=st.floats(-math.pi, math.pi),
    v=st.floats(0.0, 0.5),
    curv=st.floats(-1.0, 1.0),
    radius=st.floats(0.3, 2.0),
    tx=st.floats(0.0, 4.0),
    ty=st.floats(0.0, 4.0),
)
def test_dwa_and_pursuit_never_command_a_turn_tighter_than_the_radius(x, y, theta, v, curv, radius, tx, ty):
    blocked = np.zeros((40, 40), bool)
    blocked[15:25, 15:25] = True
    grid = pp.GridMap(blocked, resolution_m=0.1)
    robot = pp.Robot(min_turn_radius_m=radius)
    omega = v * curv / radius  # a state the robot can be in
    pv, pw = pursuit_command((x, y, theta), (tx, ty), 0.4, robot)
    assert pv >= 0 and abs(pw) <= pv / radius + 1e-9
    path = np.column_stack([np.linspace(x, tx, 20), np.linspace(y, ty, 20)])
    for pursuit in (None, (pv, pw)):
        c = dwa_step(
            (x, y, theta), (v, omega), ClearanceField(grid), (tx, ty), path, robot, DWAParams(), pursuit=pursuit
        )
        assert abs(c.omega) <= abs(c.v) / radius + 1e-9, c


def test_bad_combinations_raise():
    grid = hairpin()
    car = pp.Robot(min_turn_radius_m=0.5)
    with pytest.raises(pp.InvalidParameter, match="track its trajectory"):
        simulate(grid, (12, 8), (5, 23), robot=car, params=SimParams(track_trajectory=False))
    with pytest.raises(pp.InvalidParameter, match="min_speed_mps = 0"):
        simulate(grid, (12, 8), (5, 23), robot=car, dwa=DWAParams(min_speed_mps=0.1))


def test_no_route_for_the_car_is_no_path_with_a_reason():
    grid = hairpin()
    r = simulate(grid, (12, 8), (5, 23), robot=pp.Robot(min_turn_radius_m=0.6, radius_m=0.44))
    assert r.status is Status.NO_PATH and "no route on the known map" in r.reason


def test_cli_simulate_takes_a_robot_and_a_start_heading(tmp_path):
    out = tmp_path / "sim"
    args = ["simulate", "--plant", "2", "--temporary", "1", "--seed", "2", "--out", str(out)]
    res = CliRunner().invoke(cli, [*args, "--robot", "min_turn_radius_m=0.6", "--start-heading", "3.14"])
    assert res.exit_code == 0, res.output
    assert "reversing" in res.output and "changes of direction" in res.output
    rec = json.loads((out / "result.json").read_text())
    assert rec["robot"]["min_turn_radius_m"] == 0.6 and rec["sim"]["start_theta_rad"] == 3.14
    assert rec["status"] == "reached" and rec["min_clearance_m"] >= 0.15
    bad = CliRunner().invoke(cli, [*args, "--robot", "min_turn_radius_m=-1"])
    assert bad.exit_code == 1 and bad.output.count("\n") == 1 and "min_turn_radius_m" in bad.output


@settings(max_examples=30, deadline=None)
@given(st.lists(st.tuples(st.floats(-3, 50), st.floats(-3, 50)), min_size=1, max_size=8), st.floats(0.05, 2.0))
def test_world_to_cells_inverts_cells_to_world(cells, res):
    grid = pp.GridMap(np.zeros((47, 31), bool), resolution_m=res, origin_m=(1.5, -2.0))
    c = np.array(cells)
    assert np.allclose(grid.world_to_cells(grid.cells_to_world(c)), c, atol=1e-9)


@st.composite
def car_worlds(draw):
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    side = draw(st.integers(25, 45))
    blocked = random_boxes(rng, side, side, draw(st.integers(0, 6)))
    robot = pp.Robot(
        radius_m=draw(st.floats(0.08, 0.2)),
        safety_m=draw(st.floats(0.0, 0.05)),
        max_speed_mps=draw(st.floats(0.2, 0.8)),
        max_reverse_speed_mps=draw(st.floats(0.1, 0.5)),
        max_accel_mps2=draw(st.floats(0.3, 1.5)),
        max_decel_mps2=draw(st.floats(0.5, 2.0)),
        max_lateral_accel_mps2=draw(st.floats(0.2, 1.5)),
        max_yaw_rate_rps=draw(st.floats(0.8, 2.5)),
        max_yaw_accel_rps2=draw(st.floats(1.5, 6.0)),
        min_turn_radius_m=draw(st.floats(0.2, 1.2)),
        max_total_accel_mps2=draw(st.none() | st.floats(0.3, 2.0)),
    )
    heading = draw(st.none() | st.floats(-math.pi, math.pi))
    return pp.GridMap(blocked, resolution_m=0.1), robot, seed, draw(st.integers(0, 2)), heading


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(car_worlds())
def test_car_runs_on_random_maps_keep_every_promise(world):
    """Random rooms, random robots that cannot pivot, random start headings and temporary
    obstacles: whatever the status, no run turns tighter than its radius, breaks a limit or
    comes closer than its radius to a true obstacle (outside the suite: 1,440 seeded runs, 0
    violations)."""
    grid, robot, seed, n_temp, heading = world
    run = simulate_in_room(grid, robot, np.random.default_rng(seed), n_temp, seed, time_limit_s=25.0, heading=heading)
    if run is None:
        return
    r, sc, dwa = run
    assert r.status is not Status.COLLIDED, r.reason
    check_car_run(r, robot, sc.true_map, dwa)
    if heading is not None:
        assert abs(r.theta[0] - heading) < 1e-12


def test_legs_split_a_route_at_its_cusps():
    """plan_route's route facing the hairpin's wall, cut into legs: directions alternate, every
    leg runs from rest to rest, the legs cover the route in order, and a leg counts as driven
    only once the projection is near its end."""
    grid = hairpin()
    robot = pp.Robot(min_turn_radius_m=0.9)
    traj, why = plan_route(
        grid, (12, 8), (5, 23), robot, heading_rad=math.pi / 2, extra_clearance_m=0.1, margin_m=0.015, planner="astar"
    )
    assert traj is not None and "Hybrid A*" in why, why
    assert traj.min_clearance_m >= robot.radius_m + 0.015 - 1e-9  # the local planner's margin kept
    legs = Legs(grid, traj, robot)
    dirs = [d for _, d in legs.legs]
    assert len(dirs) == traj.stops + 1 and all(a == -b for a, b in zip(dirs[:-1], dirs[1:], strict=True))
    joined = np.concatenate([legs.legs[0][0].dense] + [ref.dense[1:] for ref, _ in legs.legs[1:]])
    assert np.allclose(joined[0], traj.xy_m[0]) and np.allclose(joined[-1], traj.xy_m[-1])
    assert sum(ref.length for ref, _ in legs.legs) == pytest.approx(traj.length_m, rel=1e-3)
    assert legs.remaining(traj.xy_m[0]) == pytest.approx(traj.length_m, rel=1e-3)
    first = legs.reference
    assert not legs.at_cusp(0.1) and legs.direction == dirs[0]
    first.project(first.dense[-1], first.length + 1.0)  # the robot at the leg's end
    assert legs.at_cusp(0.1)
    legs.advance()
    assert legs.index == 1 and legs.direction == dirs[1] and not legs.at_cusp(0.1)
    while not legs.last:
        legs.advance()
    legs.reference.project(legs.reference.dense[-1], legs.reference.length + 1.0)
    assert not legs.at_cusp(0.1)  # the last leg ends at the goal, not at a cusp
