"""Moving obstacles (people, carts): their kinematics, the seeded placer, DWA's prediction and the
passive-safety truth of the simulation, the runs without movers unchanged, the CLI and the service."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.spatial import cKDTree

import petropath as pp
from helpers import finished_job
from petropath.cli import cli
from petropath.errors import InvalidParameter
from petropath.local import (
    MOVER_KINDS,
    DWAParams,
    MoverPrediction,
    MovingObstacle,
    SimParams,
    Simulation,
    dwa_step,
    place_moving_obstacles,
    place_temporary_obstacles,
    simulate,
    unicycle_arc,
)
from petropath.local.clearance import ClearanceField
from petropath.planners.result import Status
from petropath.service import ServiceConfig, create_app

AT_REST_MPS = 0.01  # the simulation's "moving" threshold (simulate.MOVING_MPS), restated


def walk(waypoints, speed, start_s, patrol, t):
    """Hand computation of a 2-waypoint mover: a triangle wave (patrol) or a ramp to the end."""
    a, b = (np.asarray(w, float) for w in waypoints)
    length = np.hypot(*(b - a))
    walked = speed * np.maximum(np.asarray(t, float) - start_s, 0.0)
    s = np.minimum(walked, length) if not patrol else length - np.abs(np.mod(walked, 2 * length) - length)
    return a + (b - a) * (s / length)[..., None]


def robot_at(r, per_period: int):
    """Robot centres and the speed in force at ``per_period`` instants of every period (its end
    included), from the record alone: times (N-1, k), x, y, v."""
    dt = r.dwa.dt_s
    u = dt * np.arange(0, per_period + 1) / per_period
    xs, ys, _ = unicycle_arc(r.x[:-1, None], r.y[:-1, None], r.theta[:-1, None], r.v[1:, None], r.omega[1:, None],
                             u[None, :])  # fmt: skip
    return r.t[:-1, None] + u[None, :], xs, ys, np.broadcast_to(r.v[1:, None], xs.shape)


def gaps(r, per_period: int = 20):
    """Distance between the robot's disc and each mover's disc (m), at dense instants: (M, N-1, k),
    with the robot's speed at each instant."""
    t, xs, ys, v = robot_at(r, per_period)
    out = []
    for m in r.movers:
        assert len(m.waypoints_m) == 2  # the placer's and these tests' routes
        c = walk(m.waypoints_m, m.speed_mps, m.start_s, m.patrol, t)
        out.append(np.hypot(c[..., 0] - xs, c[..., 1] - ys) - m.radius_m - r.robot.radius_m)
    return np.array(out).reshape(len(r.movers), *t.shape), v


# ------------------------------------------------------------------ the model
def test_position_and_velocity_against_a_hand_computation():
    # an L: 3 m east, then 4 m north, 2 m/s, leaving at t = 1 s
    m = MovingObstacle([[0, 0], [3, 0], [3, 4]], speed_mps=2.0, radius_m=0.25, start_s=1.0, patrol=True)
    assert m.length_m == 7.0
    cases = {  # t: (position, velocity); at a waypoint the velocity is the next segment's
        0.5: ((0, 0), (0, 0)),
        1.0: ((0, 0), (2, 0)),
        2.0: ((2, 0), (2, 0)),
        2.5: ((3, 0), (0, 2)),
        4.0: ((3, 3), (0, 2)),
        4.5: ((3, 4), (0, -2)),  # the end: it turns back
        5.0: ((3, 3), (0, -2)),
        6.25: ((3, 0.5), (0, -2)),
        6.75: ((2.5, 0), (-2, 0)),
        8.5: ((1, 0), (2, 0)),  # walked 15 m = one round (14 m) + 1 m
    }
    t = np.array(list(cases))
    pos, vel = m.position_at(t), m.velocity_at(t)
    assert pos.shape == vel.shape == (len(t), 2)
    np.testing.assert_allclose(pos, [p for p, _ in cases.values()], atol=1e-12)
    np.testing.assert_allclose(vel, [v for _, v in cases.values()], atol=1e-12)
    assert m.position_at(np.zeros((3, 4))).shape == (3, 4, 2)  # any shape of times
    once = MovingObstacle(m.waypoints_m, speed_mps=2.0, radius_m=0.25, start_s=1.0, patrol=False)
    np.testing.assert_allclose(once.position_at([4.5, 10.0]), [[3, 4], [3, 4]])
    np.testing.assert_allclose(once.velocity_at([4.4, 4.5, 10.0]), [[0, 2], [0, 0], [0, 0]], atol=1e-12)
    # a 2-point route against the triangle wave of the tests
    two = MovingObstacle([[1, 1], [4, 5]], speed_mps=1.3, radius_m=0.4, kind="cart", start_s=0.7)
    tt = np.linspace(0, 30, 1001)
    np.testing.assert_allclose(two.position_at(tt), walk(two.waypoints_m, 1.3, 0.7, True, tt), atol=1e-12)
    d = two.as_dict()
    assert d == {"kind": "cart", "waypoints_m": [[1.0, 1.0], [4.0, 5.0]], "speed_mps": 1.3, "radius_m": 0.4,
                 "start_s": 0.7, "patrol": True}  # fmt: skip
    assert json.loads(json.dumps(d)) == d


@pytest.mark.parametrize(
    "field, kwargs",
    [
        ("waypoints_m", {"waypoints_m": [[0, 0]]}),
        ("waypoints_m", {"waypoints_m": [[0, 0], [1, 1], [1, 1]]}),
        ("waypoints_m", {"waypoints_m": [[0, 0], [np.nan, 1]]}),
        ("waypoints_m", {"waypoints_m": "nope"}),
        ("waypoints_m", {"waypoints_m": [[-1e308, 0], [1e308, 0]]}),  # its leg overflowed to inf
        ("speed_mps", {"speed_mps": 0.0}),
        ("speed_mps", {"speed_mps": float("inf")}),
        ("radius_m", {"radius_m": -0.1}),
        ("start_s", {"start_s": float("nan")}),
        ("start_s", {"start_s": -2e6}),
        ("kind", {"kind": ""}),
        ("patrol", {"patrol": "yes"}),
    ],
)
def test_bad_parameters_raise_naming_the_field(field, kwargs):
    good = {"waypoints_m": [[0, 0], [1, 0]], "speed_mps": 1.0, "radius_m": 0.25}
    with pytest.raises(InvalidParameter) as exc:
        MovingObstacle(**{**good, **kwargs})
    assert exc.value.field == field and field in str(exc.value)


def test_bad_placer_and_simulation_inputs_raise_naming_the_field():
    grid = pp.plant_map(1)
    path = np.array([[0.5, 0.5], [9.0, 9.0]])
    for kwargs, field in (({"people": -1}, "people"), ({"carts": 1.5}, "carts"), ({"reach_m": (2, 1)}, "reach_m"),
                          ({"seed": -3}, "seed"), ({"max_angle_deg": 90}, "max_angle_deg"),
                          ({"reach_m": (1, 2, 3)}, "reach_m"),
                          # bounded work: 1000 + 1000 movers at 200 tries each took 24 s
                          ({"people": 1000, "carts": 1000}, "max_tries"),
                          ({"people": 20, "max_tries": 20_000}, "max_tries"),
                          ({"path_m": path + 100}, "path_m"),  # off the map: movers were placed 100 m away
                          ({"path_m": np.zeros((2, 3))}, "path_m"), ({"path_m": None}, "path_m"),
                          ({"path_m": [["a", "b"], ["c", "d"]]}, "path_m"),
                          ({"path_m": 10**400}, "path_m")):  # fmt: skip
        args = {"grid": grid, "path_m": path, **kwargs}
        with pytest.raises(InvalidParameter) as exc:
            place_moving_obstacles(args.pop("grid"), args.pop("path_m"), **args)
        assert exc.value.field == field, kwargs
    with pytest.raises(pp.InvalidMap, match="grid must be a GridMap") as exc:  # as every map argument (check_grid)
        place_moving_obstacles(None, path)
    assert exc.value.field == "grid"
    with pytest.raises(InvalidParameter) as exc:
        DWAParams(mover_margin_m=-0.01)
    assert exc.value.field == "mover_margin_m"
    with pytest.raises(InvalidParameter) as exc:
        simulate(grid, *pp.plant_query(grid), movers=[object()])
    assert exc.value.field == "movers" and "movers[0]" in str(exc.value)
    one = MovingObstacle([[0.5, 0.5], [2.0, 0.5]], 1.0, 0.25)
    for bad in (one, 5):  # a bare mover or a number: a TypeError deep inside before
        with pytest.raises(InvalidParameter, match="list of petropath.local.MovingObstacle") as exc:
            simulate(grid, *pp.plant_query(grid), movers=bad)
        assert exc.value.field == "movers"


# ------------------------------------------------------------------ the placer
@pytest.fixture(scope="module")
def plant_path():
    grid = pp.plant_map(4)
    start, goal = pp.plant_query(grid)
    sc = place_temporary_obstacles(grid, start, goal, 0, seed=4)
    return grid, grid.cells_to_world(sc.reference_path)


def test_placer_is_seeded_and_keeps_every_mover_in_free_space(plant_path):
    grid, path = plant_path
    a = place_moving_obstacles(grid, path, people=3, carts=2, seed=11)
    b = place_moving_obstacles(grid, path, people=3, carts=2, seed=11)
    c = place_moving_obstacles(grid, path, people=3, carts=2, seed=12)
    assert a.as_dict() == b.as_dict() != c.as_dict()
    assert a.seed == 11 and a.as_dict()["requested"] == {"person": 3, "cart": 2}
    # independently: the blocked centres (and the ring off the map) against the swept discs,
    # the route sampled every millimetre
    rc = np.argwhere(np.pad(grid.blocked, 1, constant_values=True)) - 1
    tree = cKDTree(grid.cells_to_world(rc[:, ::-1]))
    path_tree = cKDTree(np.vstack([np.linspace(p, q, 200) for p, q in zip(path[:-1], path[1:], strict=True)]))
    start_m, goal_m = path[0], path[-1]
    robot = pp.Robot()
    movers = a.movers + c.movers
    assert len(movers) >= 6
    for m in movers:
        kind = MOVER_KINDS[m.kind]
        assert m.radius_m == kind.radius_m and kind.speed_mps[0] <= m.speed_mps <= kind.speed_mps[1]
        p, q = m.waypoints_m
        n = int(np.ceil(np.hypot(*(q - p)) / 1e-3)) + 1
        pts = np.linspace(p, q, n)
        assert tree.query(pts)[0].min() >= m.radius_m - 1e-9
        # its ends (where it turns round, and waits before it starts) are away from the path
        assert path_tree.query(m.waypoints_m)[0].min() >= 1.25 - 0.01
        # it does not overlap the robot at its start, and does not stand or walk on the goal
        for end in (start_m, goal_m):
            assert np.hypot(*(pts - end).T).min() >= m.radius_m + robot.radius_m
        assert -2 * (m.length_m / m.speed_mps) <= m.start_s <= 0 and m.patrol  # walking at t = 0
    # and it crosses the path: the route's two ends lie on either side of it
    assert all(cKDTree(np.linspace(*m.waypoints_m, 2000)).query(path)[0].min() < 0.05 for m in movers)
    assert place_moving_obstacles(grid, path[:1], people=2).movers == ()  # no path: no movers


def test_prediction_is_constant_velocity_and_vectorised():
    movers = (
        MovingObstacle([[0, 0], [10, 0]], speed_mps=1.0, radius_m=0.25),
        MovingObstacle([[5, 5], [5, -5]], speed_mps=0.5, radius_m=0.4, kind="cart"),
        MovingObstacle([[50, 50], [60, 50]], speed_mps=1.0, radius_m=0.25),  # out of range
    )
    seen = MoverPrediction.seen(movers, 2.0, np.array([3.0, 1.0]), 5.0)
    assert list(seen.index) == [0, 1] and seen.max_speed_mps == pytest.approx(1.0)
    pts = np.array([[[3.0, 0.0], [4.0, 0.0]], [[5.0, 3.0], [5.0, 2.0]]])  # (2, 2, 2)
    tau = np.array([1.0, 2.0])
    got = seen.clearance_m(pts, tau)
    # by hand: mover 0 at (2 + tau, 0), mover 1 at (5, 4 - 0.5 tau)
    want = np.minimum(
        np.hypot(pts[..., 0] - (2 + tau), pts[..., 1]) - 0.25,
        np.hypot(pts[..., 0] - 5, pts[..., 1] - (4 - 0.5 * tau)) - 0.4,
    )
    np.testing.assert_allclose(got, want)
    assert np.isinf(MoverPrediction.seen(movers[2:], 0.0, np.zeros(2), 5.0).clearance_m(pts, tau)).all()


def test_dwa_without_movers_or_with_none_in_sight_decides_the_same():
    grid = pp.plant_map(3)
    field = ClearanceField(grid)
    robot, params = pp.Robot(), DWAParams()
    path = np.column_stack([np.linspace(1.0, 3.0, 40), np.full(40, 8.0)])
    args = ((1.0, 8.0, 0.1), (0.3, 0.1), field, (1.8, 8.0), path, robot, params)
    plain = dwa_step(*args)
    empty = MoverPrediction.seen((), 0.0, np.zeros(2), 1.5)
    same = dwa_step(*args, movers=empty)
    assert (plain.v, plain.omega, plain.admissible, plain.score) == (same.v, same.omega, same.admissible, same.score)
    # a person walking straight at the robot (0.3 m/s): 0.4 m between the discs, only the slowest
    # commands can still brake to rest before it arrives; 0.3 m, none (the robot brakes at 1 m/s^2)
    near, nearer = (MovingObstacle([[x, 8.0], [0.0, 8.0]], speed_mps=1.2, radius_m=0.25) for x in (1.8, 1.7))
    ahead = dwa_step(*args, movers=MoverPrediction.seen((near,), 0.0, np.array([1.0, 8.0]), 1.5))
    assert 0 < ahead.admissible < plain.admissible and ahead.v == pytest.approx(0.2) and plain.v > 0.3
    brake = dwa_step(*args, movers=MoverPrediction.seen((nearer,), 0.0, np.array([1.0, 8.0]), 1.5))
    assert brake.admissible == 0 and brake.v == pytest.approx(0.2)


# ------------------------------------------------------------------ the simulation
ROOM = pp.GridMap(np.zeros((50, 90), bool), resolution_m=0.1)  # 9 m x 5 m, open
ROOM_ENDS = ((10, 25), (80, 25))  # along y = 2.45 m, west to east


def test_without_movers_the_runs_are_bit_identical():
    for seed in (0, 5):
        grid = pp.plant_map(seed)
        start, goal = pp.plant_query(grid)
        sc = place_temporary_obstacles(grid, start, goal, 1, seed=seed)
        runs = [
            simulate(grid, start, goal, true_map=sc.true_map),
            simulate(grid, start, goal, true_map=sc.true_map, movers=[]),
            # one that is never within sensor range changes nothing either
            simulate(grid, start, goal, true_map=sc.true_map,
                     movers=[MovingObstacle([[60, 60], [70, 60]], speed_mps=1.0, radius_m=0.25)]),
        ]  # fmt: skip
        ref = runs[0]
        for r in runs[1:]:
            for name in ("t", "x", "y", "theta", "v", "omega", "n_admissible", "mode"):
                assert np.array_equal(getattr(r, name), getattr(ref, name)), (seed, name)
            assert (r.status, r.reason, r.min_clearance_m, r.replans) == (ref.status, ref.reason,
                                                                         ref.min_clearance_m, ref.replans)  # fmt: skip
            assert r.contacts_at_rest == 0 and r.mover_wait_s == 0
            assert r.min_mover_clearance_m == (np.inf if not r.movers else pytest.approx(77.67, abs=1.0))
        assert ref.reached


def _ray_blocked_by_sampling(grid, a_m, b_m, n=4000):
    """Independent line of sight: sample the ray densely, each point's cell by its square."""
    t = np.linspace(0.0, 1.0, n)[:, None]
    pts = np.asarray(a_m) + (np.asarray(b_m) - np.asarray(a_m)) * t
    r = grid.resolution_m
    cx = np.floor((pts[:, 0] - grid.origin_m[0]) / r).astype(int)
    cy = grid.height - 1 - np.floor((pts[:, 1] - grid.origin_m[1]) / r).astype(int)
    inside = (cx >= 0) & (cx < grid.width) & (cy >= 0) & (cy < grid.height)
    return bool((~inside).any() or grid.blocked[cy[inside], cx[inside]].any())


def test_movers_behind_a_wall_are_not_seen():
    blocked = np.zeros((40, 60), bool)
    blocked[5:35, 30] = True  # a wall, open above and below
    grid = pp.GridMap(blocked, resolution_m=0.1)
    eye = np.array(grid.cell_to_world((20, 20)))
    behind = MovingObstacle([grid.cell_to_world((40, 20)), grid.cell_to_world((41, 20))], 1.0, 0.25)
    beside = MovingObstacle([grid.cell_to_world((20, 30)), grid.cell_to_world((21, 30))], 1.0, 0.25)
    around = MovingObstacle([grid.cell_to_world((31, 38)), grid.cell_to_world((32, 38))], 1.0, 0.25)
    seen = MoverPrediction.seen((behind, beside, around), 0.0, eye, 10.0)
    assert list(seen.index) == [0, 1, 2]
    assert list(seen.in_sight(grid, eye).index) == [1, 2]  # the third is seen past the wall's end
    sim = Simulation(grid, (20, 20), (50, 20), movers=[behind, beside])
    assert list(sim.sense_movers().index) == [1]
    blind = Simulation(grid, (20, 20), (50, 20), movers=[behind, beside], params=SimParams(mover_line_of_sight=False))
    assert list(blind.sense_movers().index) == [0, 1]
    with pytest.raises(InvalidParameter, match="mover_line_of_sight"):
        SimParams(mover_line_of_sight="yes")


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000))
def test_line_of_sight_agrees_with_dense_sampling(seed):
    rng = np.random.default_rng(seed)
    grid = pp.GridMap(rng.random((30, 30)) < 0.15, resolution_m=0.1)
    free = np.argwhere(~grid.blocked)[:, ::-1]
    a, b = (grid.cell_to_world(tuple(free[k])) for k in rng.choice(len(free), 2, replace=False))
    eye = np.array(a)
    mover = MovingObstacle([b, (b[0] + 0.01, b[1])], 1.0, 0.2)
    seen = MoverPrediction.seen((mover,), 0.0, eye, 100.0)
    d = np.array(b) - eye
    side = np.array([-d[1], d[0]]) * (0.2 / np.hypot(*d))
    rays = [np.array(b) + f * side for f in (0.0, 1.0, -1.0)]
    # sampling misses rays that only graze a blocked square: when it says blocked, so must we
    blocked_all = all(_ray_blocked_by_sampling(grid, eye, q) for q in rays)
    if blocked_all:
        assert len(seen.in_sight(grid, eye)) == 0
    if not _ray_blocked_by_sampling(grid, eye, rays[0]) and len(seen.in_sight(grid, eye)) == 0:
        # our rule says the centre ray is blocked where sampling saw it free: it must graze a corner
        cells = np.array([[x, y] for y in range(30) for x in range(30) if grid.blocked[y, x]], float)
        e = (eye - grid.origin_m) / 0.1 - 0.5
        e[1] = 30 - 1 - e[1]
        q = (np.array(b) - grid.origin_m) / 0.1 - 0.5
        q[1] = 30 - 1 - q[1]
        t = np.linspace(0, 1, 20001)[:, None]
        pts = e + (q - e) * t
        near = np.max(np.abs(pts[:, None, :] - cells[None]), axis=2).min()
        assert near <= 0.5 + 1e-3


def test_a_person_walking_head_on_stops_the_robot_and_touches_it_only_at_rest():
    y = ROOM.cell_to_world(ROOM_ENDS[0])[1]
    person = MovingObstacle([[8.5, y], [0.3, y]], speed_mps=1.2, radius_m=0.25, patrol=False)
    r = simulate(ROOM, *ROOM_ENDS, movers=[person])
    assert r.status is Status.REACHED, r.reason
    g, v = gaps(r)
    touching = g[0] < 0
    assert touching.any()  # it walked into (and through) the robot
    assert np.all(np.abs(v[touching]) <= AT_REST_MPS)  # ... which stood still then
    assert r.contacts_at_rest == 1 and r.mover_wait_s > 0
    moving = np.abs(v) > AT_REST_MPS
    assert g[0][moving].min() >= 0 and r.min_mover_clearance_m == pytest.approx(g[0][moving].min(), abs=0.01)
    rec = json.loads(json.dumps(r.to_record(), allow_nan=False))
    assert rec["contacts_at_rest"] == 1 and len(rec["movers"]) == 1
    track = rec["movers"][0].pop("track_m")  # its centre at every recorded instant, for playback
    assert rec["movers"] == [person.as_dict()] and len(track) == len(rec["trajectory"]["t"])
    assert np.allclose(track, person.position_at(np.array(rec["trajectory"]["t"])), rtol=0, atol=5e-4)  # to the mm


def test_a_cart_crossing_makes_the_robot_wait_then_it_reaches_the_goal():
    cart = MovingObstacle([[4.5, 0.45], [4.5, 4.55]], speed_mps=0.6, radius_m=0.4, kind="cart", start_s=3.5,
                          patrol=False)  # fmt: skip
    r = simulate(ROOM, *ROOM_ENDS, movers=[cart])
    free = simulate(ROOM, *ROOM_ENDS)
    assert r.reached and free.reached and r.sim_time_s > free.sim_time_s + 0.5
    assert r.contacts_at_rest == 0
    g, v = gaps(r)
    assert g.min() >= 0  # no contact at all
    # it let the cart go by: when it entered the cart's lane the cart had passed its line (since
    # movers are seen farther out, session 24, it slows down early instead of standing still)
    k = int(np.argmax(r.x >= 4.5 - 0.4 - 0.15))
    assert r.x[k] >= 4.5 - 0.4 - 0.15 and cart.position_at(r.t[k])[1] > r.y[k]  # it passed behind the cart
    assert np.abs(r.v[1:]).max() <= r.robot.max_speed_mps and np.min(np.abs(r.v[20:k])) < 0.6 * r.robot.max_speed_mps


def test_a_mover_walking_into_the_robot_while_it_moves_is_the_robots_fault():
    # a robot that does not see the movers: the truth still ends the run collided
    y = ROOM.cell_to_world(ROOM_ENDS[0])[1]
    person = MovingObstacle([[8.5, y], [0.3, y]], speed_mps=1.2, radius_m=0.25, patrol=False)

    class Blind(Simulation):
        def sense_movers(self):
            self.prediction = None
            return None

    r = Blind(ROOM, *ROOM_ENDS, movers=[person]).run()
    assert r.status is Status.COLLIDED and r.collided
    assert "mover 0 (person" in r.reason and "t = " in r.reason
    g, v = gaps(r)
    assert (g[0] < 0).any() and np.abs(r.v[-1]) > AT_REST_MPS


@st.composite
def crowds(draw):
    return (
        draw(st.integers(0, 10_000)),  # plant seed
        draw(st.integers(0, 2)),  # people
        draw(st.integers(0, 2)),  # carts
        draw(st.integers(0, 2**20)),  # movers' seed
        draw(st.integers(0, 1)),  # temporary obstacles
    )


def turns(m, t0, t1):
    """Times in [t0, t1] at which a 2-waypoint patrol changes its velocity unforeseen (sets off,
    turns round at an end), by hand."""
    leg = np.hypot(*np.diff(m.waypoints_m, axis=0)[0]) / m.speed_mps
    j = np.arange(np.floor((t0 - m.start_s) / leg) - 1, np.ceil((t1 - m.start_s) / leg) + 2)
    times = m.start_s + j * leg
    return times[(times >= t0) & (times <= t1)]


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(crowds())
def test_the_robot_is_never_at_fault_where_its_prediction_held(crowd):
    """Passive safety holds against what the robot predicts: no contact while it moves, checked
    from the record at 20 instants a period, except within the robot's reaction and braking time
    (a period to see, one to act, its stop from top speed) after the mover turned round at an
    end of its route, which a constant-velocity prediction cannot foresee (docs/local.md), and
    only if the robot admitted no moving command after it saw the turn."""
    seed, people, carts, mover_seed, temporary = crowd
    grid = pp.plant_map(seed, width_m=6.0, height_m=6.0)
    start, goal = pp.plant_query(grid)
    sc = place_temporary_obstacles(grid, start, goal, temporary, seed=seed)
    # shorter routes, ends closer to the path than the defaults: more encounters on a small map
    placed = place_moving_obstacles(sc.true_map, grid.cells_to_world(sc.reference_path), people=people, carts=carts,
                                    seed=mover_seed, reach_m=(1.0, 2.0), end_clear_m=1.0)  # fmt: skip
    r = simulate(grid, start, goal, true_map=sc.true_map, movers=placed.movers,
                 params=SimParams(time_limit_s=30.0))  # fmt: skip
    if not r.movers:
        return
    t, *_ = robot_at(r, 20)
    g, v = gaps(r, per_period=20)
    faults = (np.abs(v) > AT_REST_MPS)[None] & (g < 0)
    react_s = 2 * r.dwa.dt_s + r.robot.max_speed_mps / r.robot.max_decel_mps2

    def in_view(k, q):  # mover k within range and, with line of sight, not hidden at record instant q
        p = np.array([r.x[q], r.y[q]])
        seen = MoverPrediction.seen(r.movers, r.t[q], p, r.params.mover_range_m)
        if r.params.mover_line_of_sight:
            seen = seen.in_sight(sc.true_map, p)
        return k in seen.index

    for k, i, j in zip(*np.nonzero(faults), strict=True):
        m, t_f = r.movers[k], t[i, j]
        hidden = [q for q in np.flatnonzero(r.t <= t_f) if not in_view(k, q)]
        t_hidden = float(r.t[hidden[-1]]) if hidden else -np.inf
        turned = turns(m, t_f - 30.0, t_f)
        t_turn = float(turned.max()) if len(turned) else -np.inf
        # unforeseen: it turned round, or came out from behind an obstacle, within the reaction time
        assert max(t_turn, t_hidden) >= t_f - react_s, (r.reason, k, t_f)
        # and exactly: from the period after that on, the robot saw the mover and predicted it
        # right, so a moving command DWA admitted then (its braking plan clear of the mover)
        # would make the contact its fault (a QA check, session 23: none of ~400 runs had one)
        t_event = max(t_turn, t_hidden)
        for q in np.flatnonzero((r.t[:-1] > t_event + 1e-9) & (r.t[:-1] < t_f)):
            moving_admitted = r.n_admissible[q + 1] > 0 and abs(r.v[q + 1]) > AT_REST_MPS
            assert not (moving_admitted and in_view(k, q)), (r.reason, k, t_f, r.t[q])
    if r.status is Status.COLLIDED:  # and only such a contact ends a run collided
        assert faults.any() and "mover" in r.reason, r.reason
    # every mover that walked into the robot (deeper than what 20 instants a period see beyond
    # the simulation's own instants) is counted
    assert r.contacts_at_rest + r.collided >= int((g < -2e-3).any(axis=(1, 2)).sum())


# ------------------------------------------------------------------ the CLI and the service
def test_cli_simulate_places_people_and_carts(tmp_path):
    out = tmp_path / "sim"
    args = ["simulate", "--plant", "2", "--temporary", "0", "--people", "2", "--carts", "1", "--movers-seed", "5"]
    res = CliRunner().invoke(cli, [*args, "--out", str(out)])
    assert res.exit_code in (0, 4), res.output
    data = json.loads((out / "result.json").read_text())
    assert data["seeds"]["movers"] == 5 and data["mover_placement"]["seed"] == 5
    assert data["mover_placement"]["requested"] == {"person": 2, "cart": 1}
    assert len(data["movers"]) == data["mover_placement"]["n_placed"] >= 1
    assert data["status"] != "collided" and "among movers" in res.output
    assert (out / "simulation.png").stat().st_size > 1000


@pytest.mark.parametrize(
    "option, value",
    [("--people", "-1"), ("--carts", "51"), ("--movers-seed", "-2"), ("--people", "two"), ("--movers-seed", "9" * 23)],
)
def test_cli_simulate_refuses_bad_mover_options_in_one_line(tmp_path, option, value):
    res = CliRunner().invoke(cli, ["simulate", "--plant", "2", option, value, "--out", str(tmp_path / "s")])
    assert res.exit_code == 1 and option in res.output and "Traceback" not in res.output
    assert len(res.output.strip().splitlines()) == 1


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    app = create_app(ServiceConfig(maps_dir=tmp_path_factory.mktemp("store")))
    with TestClient(app, raise_server_exceptions=False) as c:
        yield c


@pytest.mark.parametrize(
    "field, value", [("people", -1), ("carts", 21), ("people", "2"), ("movers_seed", 1.5), ("movers_seed", -1)]
)
def test_service_refuses_bad_mover_counts_with_a_422_naming_the_field(client, field, value):
    r = client.post("/api/simulate", json={"map": "plant:1", "start": [2, 2], "goal": [98, 98], field: value})
    assert r.status_code == 422 and r.json()["field"] == field, r.text


def test_service_simulation_job_with_movers(client):
    body = {"map": "plant:2", "start": [2, 2], "goal": [98, 98], "temporary": 0, "people": 1, "carts": 1}
    r = client.post("/api/simulate", json=body)
    assert r.status_code == 202
    job = finished_job(client, r.json()["id"])
    assert job["state"] == "done", job
    sim, placement = job["result"]["simulation"], job["result"]["mover_placement"]
    assert placement["seed"] == 0 and len(sim["movers"]) == placement["n_placed"] >= 1
    assert sim["status"] != "collided" and sim["contacts_at_rest"] >= 0


def test_a_person_standing_on_the_goal_is_named_in_the_stuck_reason():
    """A run held up by movers said only "no progress for 6 s after 3 replans"."""
    grid = pp.GridMap(np.zeros((50, 90), bool), resolution_m=0.1)
    gx, gy = grid.cells_to_world([(80, 25)])[0]
    person = MovingObstacle([[gx, gy + 2], [gx, gy]], 1.0, 0.25, patrol=False)
    r = simulate(grid, (5, 25), (80, 25), movers=[person], params=SimParams(time_limit_s=60))
    assert r.status is Status.STUCK and r.mover_wait_s > 0
    assert f"it stood {r.mover_wait_s:.1f} s for people and carts" in r.reason


def test_the_placers_near_centres_are_those_of_a_brute_force_box():
    """The placer takes only the blocked centres near each draw (it went over all of them: 21 s
    on a 200 m plant map, now under a second, the same movers)."""
    from petropath.local.movers import _CentresByX

    rng = np.random.default_rng(3)
    pts = rng.uniform(-5, 5, size=(2000, 2))
    pts[:50, 0] = 1.25  # ties in x
    index = _CentresByX(pts)
    for _ in range(200):
        c, h = rng.uniform(-6, 6, size=2), float(rng.uniform(0, 3))
        want = pts[(np.abs(pts[:, 0] - c[0]) <= h) & (np.abs(pts[:, 1] - c[1]) <= h)]
        got = index.near(c, h)
        assert sorted(map(tuple, got)) == sorted(map(tuple, want))


@pytest.mark.parametrize("decel", [0.1, 0.4])
def test_a_gently_braking_robot_is_at_rest_when_a_person_walks_straight_into_it(decel):
    # a QA find: the default sensing range covered the robot's own stopping distance only, so a
    # person walking straight at a robot braking at 0.1-0.6 m/s^2 was seen too late to stop for
    grid = pp.GridMap(np.zeros((30, 200), bool), resolution_m=0.1)
    y = grid.cell_to_world((10, 15))[1]
    person = MovingObstacle(waypoints_m=[(40.0, y), (-20.0, y)], speed_mps=1.4, radius_m=0.25, patrol=False)
    r = simulate(grid, (10, 15), (190, 15), robot=pp.Robot(max_decel_mps2=decel), movers=[person])
    assert r.status is Status.REACHED and not r.collided and r.contacts_at_rest >= 1, r.reason
