"""Routes with reversing for robots that cannot pivot (Hybrid A*, ``trajectory.hybrid``): every
promise of a trajectory checked from the samples (``check_trajectory``: exact clearance against
brute force, limits, rest at cusps, heading against the motion), the smallest turning radius at
every sample, the start heading kept, and the connector's geometry against the corner bends'."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import petropath as pp
from petropath.errors import InvalidParameter
from petropath.trajectory import _hybrid_kernel as hk
from petropath.trajectory import plan_trajectory
from petropath.trajectory.hybrid import HybridParams, _bend_parts, hybrid_curve
from test_trajectory import check_trajectory


def hairpin() -> pp.GridMap:
    """Two corridors 0.9 m wide joined at their east end, 0.1 m cells."""
    b = np.ones((32, 64), bool)
    b[4:13, 2:58] = False
    b[19:28, 2:58] = False
    b[4:28, 49:58] = False
    return pp.GridMap(b, resolution_m=0.1)


def wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


@pytest.mark.parametrize("radius, heading, cusps", [(0.6, 0.0, 0), (0.6, math.pi, None), (0.9, math.pi / 2, 1)])
def test_hairpin_routes_keep_every_promise(radius, heading, cusps):
    grid = hairpin()
    robot = pp.Robot(min_turn_radius_m=radius)
    tr = plan_trajectory(grid, (12, 8), (5, 23), robot=robot, start_heading_rad=heading)
    assert tr.success, tr.reason
    check_trajectory(grid, tr, robot.radius_m)
    assert abs(wrap(tr.heading_rad[0] - heading)) < 1e-9
    assert np.allclose(tr.xy_m[0], grid.cells_to_world([(12, 8)])[0]) and np.allclose(
        tr.xy_m[-1], grid.cells_to_world([(5, 23)])[0]
    )
    if cusps is not None:  # facing the wall at the start, the robot must back up at least once
        assert (tr.stops >= cusps) if cusps else tr.stops == 0
    if heading == math.pi:  # facing away from the way out: it leaves backwards or turns on the spot
        assert tr.speed_mps.min() < 0 or tr.stops > 0


def test_a_corner_too_tight_for_the_radius_gets_a_route_instead_of_a_refusal():
    grid = hairpin()
    robot = pp.Robot(min_turn_radius_m=0.9)
    tr = plan_trajectory(grid, (5, 8), (5, 23), robot=robot)
    assert tr.success and "Hybrid A*" in tr.reason, tr.reason
    check_trajectory(grid, tr, robot.radius_m)
    # the corner rounding alone refuses this path, naming the corner
    poly = pp.plan(grid.inflate(robot.inflation_m), (5, 8), (5, 23), "any_angle").path
    refused = pp.trajectory(grid, poly, robot)
    assert not refused.success and "cannot turn in place" in refused.reason


def test_straight_ahead_on_an_empty_map_is_the_straight_line():
    grid = pp.GridMap(np.zeros((20, 40), bool), resolution_m=0.1)
    robot = pp.Robot(min_turn_radius_m=0.5)
    ahead = plan_trajectory(grid, (5, 10), (35, 10), robot=robot, start_heading_rad=0.0)
    assert ahead.success and ahead.length_m == pytest.approx(3.0, abs=1e-9) and ahead.stops == 0
    assert (ahead.speed_mps >= 0).all()
    behind = plan_trajectory(grid, (35, 10), (5, 10), robot=robot, start_heading_rad=0.0)
    check_trajectory(grid, behind, robot.radius_m)
    # the goal straight behind: reversing straight there costs 1.5x, turning round costs more
    assert behind.length_m == pytest.approx(3.0, abs=1e-9) and (behind.speed_mps <= 0).all()


@settings(max_examples=60, deadline=None)
@given(
    radius=st.floats(1.0, 20.0),
    ramp=st.floats(0.0, 10.0),
    psi=st.floats(-0.9 * math.pi, 0.9 * math.pi).filter(lambda p: abs(p) > 1e-6),
)
def test_the_connectors_bend_ends_where_the_corner_bend_does(radius, ramp, psi):
    """The search's closed form of a bend's end (``bend_end``) against the parts that
    ``trajectory.rounding`` builds for the same bend."""
    x, y, length = hk.bend_end(radius, ramp, psi)
    parts = _bend_parts(radius, ramp, psi)
    end = parts[-1].point_at(np.array([1.0]))[0]
    assert np.allclose(end, (x, y), atol=1e-9)
    assert length == pytest.approx(sum(p.length for p in parts), abs=1e-9)
    assert wrap(float(parts[-1].heading_at(np.array([1.0]))[0]) - psi) == pytest.approx(0.0, abs=1e-9)


robots = st.builds(
    pp.Robot,
    radius_m=st.floats(0.05, 0.25),
    safety_m=st.floats(0.0, 0.1),
    max_speed_mps=st.floats(0.2, 2.0),
    max_accel_mps2=st.floats(0.2, 2.0),
    max_decel_mps2=st.floats(0.2, 2.0),
    max_lateral_accel_mps2=st.floats(0.1, 2.0),
    max_yaw_rate_rps=st.floats(0.3, 3.0),
    max_yaw_accel_rps2=st.floats(0.5, 10.0),
    min_turn_radius_m=st.floats(0.1, 1.0),
)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
@given(seed=st.integers(0, 10**6), robot=robots, heading=st.one_of(st.none(), st.floats(-math.pi, math.pi)))
def test_random_rooms_give_a_drivable_route_or_a_reason(seed, robot, heading):
    rng = np.random.default_rng(seed)
    h, w = int(rng.integers(16, 40)), int(rng.integers(16, 40))
    blocked = np.zeros((h, w), bool)
    for _ in range(int(rng.integers(1, 6))):  # a few boxes
        y0, x0 = int(rng.integers(0, h - 3)), int(rng.integers(0, w - 3))
        blocked[y0 : y0 + int(rng.integers(1, 8)), x0 : x0 + int(rng.integers(1, 8))] = True
    grid = pp.GridMap(blocked, resolution_m=0.1)
    free = np.argwhere(~grid.inflate(robot.inflation_m).blocked)
    assume(len(free) >= 2)
    i, j = rng.choice(len(free), 2, replace=False)
    start, goal = (int(free[i][1]), int(free[i][0])), (int(free[j][1]), int(free[j][0]))
    tr = plan_trajectory(grid, start, goal, robot=robot, start_heading_rad=heading)
    if not tr.success:
        assert tr.reason and math.isinf(tr.travel_time_s)
        return
    check_trajectory(grid, tr, robot.radius_m)
    if heading is not None:
        assert abs(wrap(tr.heading_rad[0] - heading)) < 1e-9
    assert np.allclose(tr.xy_m[-1], grid.cells_to_world([goal])[0], atol=1e-9)


def test_bad_input_is_refused_at_the_boundary():
    grid = hairpin()
    with pytest.raises(InvalidParameter, match="start_heading_rad"):
        plan_trajectory(grid, (12, 8), (5, 23), robot=pp.Robot(), start_heading_rad=0.0)
    with pytest.raises(InvalidParameter, match="start_heading_rad"):
        plan_trajectory(grid, (12, 8), (5, 23), robot=pp.Robot(min_turn_radius_m=0.5), start_heading_rad=float("nan"))
    with pytest.raises(InvalidParameter, match="headings"):
        HybridParams(headings=33)
    with pytest.raises(InvalidParameter, match="min_turn_radius_m"):
        hybrid_curve(grid.blocked, (12, 8), (5, 23), pp.Robot(), 0.1, 1.5)


def test_a_goal_out_of_reach_is_a_status_with_a_reason():
    b = np.ones((20, 40), bool)
    b[5:15, 2:15] = False
    b[5:15, 25:38] = False  # two rooms, no door
    grid = pp.GridMap(b, resolution_m=0.1)
    curve, why = hybrid_curve(grid.blocked, (8, 10), (30, 10), pp.Robot(min_turn_radius_m=0.3), 0.1, 1.5)
    assert curve is None and "no route" in why
    budget = HybridParams(max_expansions=3)
    curve, why = hybrid_curve(hairpin().blocked, (12, 8), (5, 23), pp.Robot(min_turn_radius_m=0.9), 0.1, 1.5, budget)
    assert curve is None and "3 expansions" in why
