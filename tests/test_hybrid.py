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
from petropath.trajectory.curve import Line
from petropath.trajectory.hybrid import HybridParams, hybrid_curve
from petropath.trajectory.hybrid_smooth import bend_parts, tangent_line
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


def test_a_refusal_searches_for_a_route_with_reversing_once(monkeypatch):
    # plan_trajectory tries a second, wider inflation when the first path cannot be driven; the
    # route with reversing depends only on the ends, so its search is not run again
    from petropath.trajectory import hybrid

    calls = []

    def no_route(*args, **kwargs):
        calls.append(args[1:3])
        return None, "no route (counted)"

    monkeypatch.setattr(hybrid, "reversing_route", no_route)
    robot = pp.Robot(min_turn_radius_m=3.0)
    assert robot.radius_m + math.sqrt(0.5) * 0.1 > robot.inflation_m  # both inflations are tried
    tr = plan_trajectory(hairpin(), (5, 8), (5, 23), robot=robot)
    assert not tr.success and "no route (counted)" in tr.reason
    assert len(calls) == 1 and np.allclose(calls[0], [(5, 8), (5, 23)])


def test_straight_ahead_on_an_empty_map_is_the_straight_line():
    grid = pp.GridMap(np.zeros((20, 40), bool), resolution_m=0.1)
    robot = pp.Robot(min_turn_radius_m=0.5)
    ahead = plan_trajectory(grid, (5, 10), (35, 10), robot=robot, start_heading_rad=0.0)
    assert ahead.success and ahead.length_m == pytest.approx(3.0, abs=1e-9) and ahead.stops == 0
    assert (ahead.speed_mps >= 0).all()
    behind = plan_trajectory(grid, (35, 10), (5, 10), robot=robot, start_heading_rad=0.0)
    check_trajectory(grid, behind, robot.radius_m)
    # the goal straight behind, reversing as fast as driving and no preference: straight back
    quick = pp.Robot(min_turn_radius_m=0.5, max_reverse_speed_mps=0.5)
    params = HybridParams(reverse_cost=1.0)
    curve, why = hybrid_curve(grid.blocked, (35, 10), (5, 10), quick, 0.1, 2.0, params, 0.0)
    assert curve is not None and curve.length == pytest.approx(30.0, abs=1e-9) and all(curve.reverse), why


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
    parts = bend_parts(radius, ramp, psi)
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


def test_a_car_with_a_tiny_yaw_rate_keeps_its_ramps_and_stops_at_its_cusps():
    """A yaw rate of 0.003 rad/s and a yaw acceleration of 1000 rad/s^2 make ramps under 1e-6
    cells: they were dropped (the yaw rate stepped from arcs onto lines), and a ramp too short
    for two samples lost the rest sample of the cusp before it (the speed changed sign between
    two samples)."""
    grid = pp.plant_map(3, width_m=10, height_m=10)
    robot = pp.Robot(
        max_lateral_accel_mps2=1e-4, max_yaw_rate_rps=0.003, max_yaw_accel_rps2=1000.0, min_turn_radius_m=0.3
    )
    assert hk.bend_ramp(1.0, 1e-9, 0.5) == 1e-9 and hk.bend_ramp(1.0, 0.5, 1e-9) == 1e-9
    tr = plan_trajectory(grid, *pp.plant_query(grid), robot=robot, start_heading_rad=1.0)
    assert tr.success and (tr.speed_mps < 0).any(), tr.reason  # it reverses: cusps
    check_trajectory(grid, tr, robot.radius_m)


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


def test_bend_line_bend_joins_two_poses_exactly():
    """``csc`` from pose A to pose B on an empty map: the assembled bend, line and bend start at A
    with A's heading and end at B with B's, and straight ahead it is the straight line."""
    from petropath.trajectory.hybrid_smooth import Geometry, Route, assemble

    blocked = np.zeros((60, 60), bool)
    edt = np.full(blocked.shape, np.inf)
    radius, ramp = 6.0, 2.0
    geo = Geometry(blocked, edt, 1.0, 0.2, radius, ramp, 0.5, 0.3, 0.25, 1.5, 0.1)
    table = hk.scan_table(radius, ramp)
    rxf, ryf = geo.ramp_end
    args = (blocked, edt, 1.0, 0.2, radius, ramp, rxf, ryf, table)
    p1, p2, secs = hk.csc(*args, 5.0, 30.0, 0.0, 45.0, 30.0, 0.0, 0.5, 0.3, 1.5, 0.1)
    assert abs(p1) < 1e-9 and abs(p2) < 1e-9 and secs == pytest.approx(40 * 0.1 / 0.5)
    rng = np.random.default_rng(7)
    done = 0
    for _ in range(40):
        a = (float(rng.uniform(10, 20)), float(rng.uniform(10, 50)), float(rng.uniform(-1, 1)))
        b = (float(rng.uniform(38, 50)), float(rng.uniform(10, 50)), float(rng.uniform(-1, 1)))
        p1, p2, secs = hk.csc(*args, *a, *b, 0.5, 0.3, 1.5, 0.1)
        if not np.isfinite(secs):
            continue
        route = Route(np.array([a, b]), np.array([1]), np.array([0]), np.array([1e9]), 0.0, 1)
        parts, _ = assemble(geo, route, [("csc", 0, 1, p1, p2)], (0.0, 0.0), [[]])
        start, end = parts[0].point_at(np.array([0.0]))[0], parts[-1].point_at(np.array([1.0]))[0]
        assert np.allclose(start, a[:2], atol=1e-9) and np.allclose(end, b[:2], atol=1e-6)
        assert abs(wrap(float(parts[0].heading_at(np.array([0.0]))[0]) - a[2])) < 1e-9
        assert abs(wrap(float(parts[-1].heading_at(np.array([1.0]))[0]) - b[2])) < 1e-6
        for q, r in zip(parts[:-1], parts[1:], strict=True):  # tangent and joined
            assert np.allclose(q.point_at(np.array([1.0]))[0], r.point_at(np.array([0.0]))[0], atol=1e-6)
        done += 1
    assert done >= 20


def test_smoothing_is_never_slower_and_straightens_the_corridor():
    from petropath.trajectory.timing import time_curve

    grid = hairpin()
    robot = pp.Robot(min_turn_radius_m=0.6)
    times = {}
    for smooth in (False, True):
        curve, why = hybrid_curve(grid.blocked, (12, 8), (5, 23), robot, 0.1, 2.0, HybridParams(smooth=smooth), 0.0)
        assert curve is not None, why
        times[smooth] = time_curve(curve, robot, 0.1).total_time_s
    assert times[True] < times[False]
    rng = np.random.default_rng(3)
    for _ in range(15):
        blocked = rng.random((30, 30)) < 0.04
        free = np.argwhere(~blocked)
        i, j = rng.choice(len(free), 2, replace=False)
        out = []
        for smooth in (False, True):
            curve, _ = hybrid_curve(
                blocked, free[i][::-1], free[j][::-1], robot, 0.1, 1.5, HybridParams(smooth=smooth), 1.0
            )
            out.append(time_curve(curve, robot, 0.1).total_time_s if curve is not None and curve.parts else None)
        if out[0] is not None:
            assert out[1] is not None and out[1] <= out[0] + 1e-9


ROOM = """
...........
...........
...........
....#######
....#######
....#######
....#######
.##.#######
.##........
.##........
.#####.....
.#####.....
.#####.....
.#####.....
.##........
......####.
...########
...########
...########
...########
"""


def test_a_finer_lattice_finds_the_turn_the_default_one_misses():
    """Query 337 of ``benchmarks/trajectory_invariants.py --seed 17``: a robot with a 0.5 m
    turning radius in a 1.1 m wide room, facing east, to a goal 0.2 m to its north. The default
    lattice runs out of states; ``reversing_route`` goes on to a finer one, which finds the turn."""
    from petropath.trajectory.hybrid import LADDER, reversing_route

    blocked = np.array([[c == "#" for c in row] for row in ROOM.split()])
    grid = pp.GridMap(blocked, resolution_m=0.1)
    robot = pp.Robot(
        radius_m=0.22234649861989167, safety_m=0.08120897739333462, max_speed_mps=0.1192558865748044,
        max_reverse_speed_mps=0.14747012657522512, max_accel_mps2=1.7674246543207373,
        max_decel_mps2=1.2573259127665617, max_lateral_accel_mps2=1.0360004519167114,
        max_yaw_rate_rps=1.234319830999703, max_yaw_accel_rps2=6.808218106271881,
        min_turn_radius_m=0.5045880898937571,
    )  # fmt: skip
    need = robot.radius_m / 0.1
    curve, why = hybrid_curve(blocked, (1, 2), (1, 0), robot, 0.1, need, LADDER[0], 0.12774545036245755)
    assert curve is None and "found no route" in why
    curve, why = reversing_route(blocked, (1, 2), (1, 0), robot, 0.1, (need,), 0.12774545036245755)
    assert curve is not None and "48 heading bins" in why, why
    tr = plan_trajectory(grid, (1, 2), (1, 0), robot=robot, start_heading_rad=-0.12774545036245755)
    assert tr.success and tr.stops >= 1, tr.reason
    check_trajectory(grid, tr, robot.radius_m)


def _dijkstra_oracle(safe: np.ndarray, gx: int, gy: int) -> np.ndarray:
    """8-connected distances to (gx, gy) over the safe cells, by scipy's Dijkstra on a sparse graph."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    h, w = safe.shape
    idx = np.arange(h * w).reshape(h, w)
    rows, cols, lengths = [], [], []
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            if dx == 0 and dy == 0:
                continue
            ys, xs = np.mgrid[max(0, -dy) : h - max(0, dy), max(0, -dx) : w - max(0, dx)]
            m = safe[ys, xs] & safe[ys + dy, xs + dx]
            rows.append(idx[ys, xs][m])
            cols.append(idx[ys + dy, xs + dx][m])
            lengths.append(np.full(int(m.sum()), math.sqrt(2.0) if dx and dy else 1.0))
    graph = coo_matrix((np.concatenate(lengths), (np.concatenate(rows), np.concatenate(cols))), shape=(h * w,) * 2)
    out = dijkstra(graph.tocsr(), indices=gy * w + gx).reshape(h, w)
    out[~safe] = np.inf
    return out if safe[gy, gx] else np.full((h, w), np.inf)


@settings(max_examples=150, deadline=None)
@given(
    st.integers(1, 40), st.integers(1, 40), st.floats(0.0, 0.6), st.integers(0, 2**32 - 1),
    st.integers(0, 39), st.integers(0, 39),
)  # fmt: skip
def test_the_heuristic_table_is_the_8_connected_distance(h, w, density, seed, gx, gy):
    safe = np.random.default_rng(seed).random((h, w)) >= density
    gx, gy = gx % w, gy % h
    got = hk.distance_table(safe, gx, gy)
    want = _dijkstra_oracle(safe, gx, gy)
    assert np.array_equal(np.isinf(got), np.isinf(want))
    np.testing.assert_allclose(got[np.isfinite(got)], want[np.isfinite(want)], rtol=0, atol=1e-9)


def test_a_straight_a_rounding_error_long_takes_its_bends_tangent():
    # a QA find: a 1.3e-8 m straight between two bends, its far end placed by the root finder
    # to about 1e-9 cells, was driven at the direction between its ends: 0.08 rad off the
    # bends' tangent for 7 us
    from petropath.trajectory.hybrid_smooth import Geometry, Route, assemble

    blocked = np.zeros((60, 60), bool)
    radius, ramp = 6.0, 2.0
    geo = Geometry(blocked, np.full(blocked.shape, np.inf), 1.0, 0.2, radius, ramp, 0.5, 0.3, 0.25, 1.5, 0.1)
    a, psi1, psi2 = (10.0, 30.0, 0.2), 0.4, -0.3
    first = bend_parts(radius, ramp, psi1)
    c, s = math.cos(a[2]), math.sin(a[2])
    e = first[-1].point_at(np.array([1.0]))[0]
    e1 = np.array([a[0] + c * e[0] - s * e[1], a[1] + s * e[0] + c * e[1]])
    h = a[2] + psi1
    s2 = e1 + 1.3e-8 * np.array([math.cos(h + 0.08), math.sin(h + 0.08)])  # off the tangent by 1e-9 cells
    bx, by, _ = hk.bend_end(radius, ramp, psi2)
    b = (s2[0] + math.cos(h) * bx - math.sin(h) * by, s2[1] + math.sin(h) * bx + math.cos(h) * by, h + psi2)
    route = Route(np.array([a, b]), np.array([1]), np.array([0]), np.array([1e9]), 0.0, 1)
    parts, _ = assemble(geo, route, [("csc", 0, 1, psi1, psi2)], (0.0, 0.0), [[]])
    (line,) = [q for q in parts if isinstance(q, Line)]
    assert line.length == pytest.approx(1.3e-8)
    assert float(line.heading_at(np.array([0.5]))[0]) == pytest.approx(h, abs=1e-12)
    for q, r in zip(parts[:-1], parts[1:], strict=True):  # the heading is continuous
        assert abs(wrap(float(q.heading_at(np.array([1.0]))[0]) - float(r.heading_at(np.array([0.0]))[0]))) < 1e-6
    # a line of ordinary length keeps the direction between its ends
    long = tangent_line((0.0, 0.0), (1.0, 1e-9), 0.5, 1e-5)
    assert long.heading is None and float(long.heading_at(np.array([0.0]))[0]) == pytest.approx(1e-9)
