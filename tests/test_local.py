"""Local planning: DWA on the one Robot, temporary obstacles, the simulation loop and its CLI."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import cKDTree

import petropath as pp
from petropath.cli import cli
from petropath.local import (
    ClearanceField,
    DWAParams,
    SimParams,
    Simulation,
    dwa_step,
    dynamic_window,
    place_temporary_obstacles,
    pursuit_command,
    simulate,
    unicycle_arc,
)
from petropath.planners.result import Status

SEEDS = (0, 2, 5, 11)
# plant seeds 10 and 13 connect start and goal only through passages whose cell centres are 0.2 m
# from the nearest obstacle centre: the default robot's 0.2 m planning inflation closes them, a
# robot with a 1.5 cm safety band (inflation 0.165 m) gets through
SLIM = pp.Robot(safety_m=0.015)


def exact_clearance(grid: pp.GridMap, xy: np.ndarray) -> np.ndarray:
    """Exact distance (m) from world points to the nearest blocked cell centre, border ring included."""
    blocked = np.pad(grid.blocked, 1, constant_values=True)
    rc = np.argwhere(blocked) - 1  # rows, cols in the unpadded frame
    centres = grid.cells_to_world(rc[:, ::-1])
    d, _ = cKDTree(centres).query(xy)
    return d


@pytest.fixture(scope="module")
def runs():
    out = {}
    for seed in SEEDS:
        grid = pp.plant_map(seed)
        start, goal = pp.plant_query(grid)
        scenario = place_temporary_obstacles(grid, start, goal, 3, seed=seed)
        out[seed] = (scenario, simulate(scenario.known_map, start, goal, true_map=scenario.true_map))
    return out


@pytest.mark.parametrize("seed", SEEDS)
def test_reaches_goal_around_temporary_obstacles(runs, seed):
    scenario, r = runs[seed]
    assert len(scenario.obstacles) == 3
    ref = scenario.reference_path
    on_path = scenario.mask[ref[:, 1], ref[:, 0]]
    assert on_path.any(), "temporary obstacles must lie on the global path"
    # each obstacle covers a cell of the reference path
    for ob in scenario.obstacles:
        m = ob.mask(scenario.known_map)
        assert m[ref[:, 1], ref[:, 0]].any()
    assert r.status is Status.REACHED, r.reason
    assert not r.collided
    assert r.replans >= 1  # the first global plan ran into what it never saw
    goal_m = np.array(scenario.known_map.cell_to_world(scenario.goal))
    assert np.hypot(r.x[-1] - goal_m[0], r.y[-1] - goal_m[1]) <= r.params.goal_tolerance_m + 1e-9
    assert r.sensed.any() and not (r.sensed & scenario.known_map.blocked).any()


@pytest.mark.parametrize("seed", SEEDS)
def test_clearance_never_below_radius(runs, seed):
    scenario, r = runs[seed]
    d = exact_clearance(scenario.true_map, r.xy)
    assert d.min() >= r.robot_radius_m, f"exact clearance {d.min():.4f} m < radius"
    assert r.min_clearance_m >= r.robot_radius_m
    # the recorded minimum is the exact clearance along the driven arcs (sub-sampled), so at most
    # the clearance at the recorded poses
    assert r.min_clearance_m <= d.min() + 1e-12
    assert r.min_clearance_m >= r.robot_radius_m + 0.004


@pytest.mark.parametrize("seed", SEEDS)
def test_dynamic_limits_every_step(runs, seed):
    _, r = runs[seed]
    rob, dt = r.robot, r.dwa.dt_s
    tol = 1e-9
    assert np.allclose(np.diff(r.t), dt)
    dv = np.diff(r.v)
    assert np.all(dv <= rob.max_accel_mps2 * dt + tol)  # speeding up at max_accel_mps2
    assert np.all(-dv <= rob.max_decel_mps2 * dt + tol)  # braking at max_decel_mps2
    assert dv.max() > 0.5 * rob.max_accel_mps2 * dt and -dv.min() > rob.max_accel_mps2 * dt  # both limits used
    assert np.all(np.abs(np.diff(r.omega)) <= rob.max_yaw_accel_rps2 * dt + tol)
    assert np.all(r.v <= rob.max_speed_mps + tol) and np.all(r.v >= r.dwa.min_speed_mps - tol)
    assert np.all(np.abs(r.v * r.omega) <= rob.max_lateral_accel_mps2 + tol)  # v^2 k = v omega
    assert np.all(np.abs(r.omega) <= rob.max_yaw_rate_rps + tol)
    # the poses follow the unicycle arcs of the recorded commands
    x, y, th = unicycle_arc(r.x[:-1], r.y[:-1], r.theta[:-1], r.v[1:], r.omega[1:], dt)
    assert np.allclose(x, r.x[1:]) and np.allclose(y, r.y[1:])
    assert r.v.max() > 0.8 * rob.max_speed_mps  # it does drive, not only creep


def _walled_goal(grid: pp.GridMap, goal, inner_m=0.5, outer_m=0.8) -> np.ndarray:
    ys, xs = np.mgrid[0 : grid.height, 0 : grid.width]
    d = np.hypot(xs - goal[0], ys - goal[1]) * grid.resolution_m
    return (d >= inner_m) & (d <= outer_m)


def test_goal_walled_off_by_temporary_obstacles_is_stuck():
    grid = pp.plant_map(0)
    start, goal = pp.plant_query(grid)
    true = grid.add_obstacles(_walled_goal(grid, goal))
    r = simulate(grid, start, goal, true_map=true)
    assert r.status is Status.STUCK, r.reason
    assert not r.collided
    assert "no global path" in r.reason
    assert exact_clearance(true, r.xy).min() >= r.robot_radius_m
    assert r.replans >= 1 and r.sensed.any()


def test_goal_walled_off_in_known_map_is_no_path_without_driving():
    grid = pp.plant_map(0)
    start, goal = pp.plant_query(grid)
    walled = grid.add_obstacles(_walled_goal(grid, goal))
    r = simulate(walled, start, goal)
    assert r.status is Status.NO_PATH
    assert "no_path" in r.reason
    assert len(r.t) == 1 and r.global_paths == []


def test_dwa_params_validate():
    with pytest.raises(pp.InvalidParameter, match=r"min_speed_mps must be a number in \[0, 0.5\]"):
        DWAParams(min_speed_mps=0.6).check_robot(pp.Robot())
    with pytest.raises(pp.InvalidParameter, match="min_speed_mps"):
        simulate(pp.plant_map(0), *pp.plant_query(pp.plant_map(0)), dwa=DWAParams(min_speed_mps=0.6))
    with pytest.raises(pp.InvalidParameter, match="finite"):
        DWAParams(min_speed_mps=float("inf"))
    with pytest.raises(pp.InvalidParameter, match="petropath.Robot"):
        DWAParams().check_robot(object())
    with pytest.raises(pp.InvalidParameter, match="horizon_s"):
        DWAParams(dt_s=0.2, horizon_s=0.1)
    with pytest.raises(pp.InvalidParameter, match="v_samples must be an integer"):
        DWAParams(v_samples=2.5)
    with pytest.raises(pp.InvalidParameter, match="heading_gain"):
        DWAParams(heading_gain=-1)
    with pytest.raises(pp.InvalidParameter, match="min_lookahead_m"):
        DWAParams(lookahead_m=0.5, min_lookahead_m=0.6)
    assert DWAParams().n_steps == 20


@pytest.mark.parametrize("limit", [float("inf"), 1e5])
def test_an_explicit_simulation_time_limit_is_bounded(limit):
    # inf (or a slow robot with a huge limit) stepped for hours with no bound: at most a day
    with pytest.raises(pp.InvalidParameter, match=r"time_limit_s must be a number in \(0, 86400"):
        SimParams(time_limit_s=limit)
    assert SimParams(time_limit_s=86_400).time_limit_s == 86_400
    out = CliRunner().invoke(cli, ["simulate", "--plant", "0", "--time-limit-s", str(limit), "--out", "x"])
    assert out.exit_code == 1 and "time_limit_s" in out.output and len(out.output.strip().splitlines()) == 1


def test_the_time_limit_is_bounded_in_control_periods():
    # a day at dt_s = 0.005 was 17 million periods: the bound is 864,000 periods (a day at 0.1 s)
    g = pp.plant_map(0)
    with pytest.raises(pp.InvalidParameter, match="864,000 control periods") as e:
        Simulation(g, (10, 10), (90, 90), dwa=DWAParams(dt_s=0.005), params=SimParams(time_limit_s=86_400))
    assert e.value.field == "time_limit_s"
    sim = Simulation(g, (10, 10), (90, 90), dwa=DWAParams(dt_s=0.005), params=SimParams(time_limit_s=4320))
    assert sim.time_limit_s == 4320
    auto = Simulation(g, (10, 10), (90, 90), dwa=DWAParams(dt_s=0.005), params=SimParams(time_limit_s=None))
    assert auto.time_limit_s <= 864_000 * 0.005


def test_unicycle_arc_matches_fine_euler_integration():
    v, w, T = 0.4, 0.9, 2.0
    n = 20000
    dt = T / n
    x = y = th = 0.0
    for _ in range(n):
        x += v * np.cos(th) * dt
        y += v * np.sin(th) * dt
        th += w * dt
    ax, ay, ath = unicycle_arc(0.0, 0.0, 0.0, v, w, T)
    assert abs(ax - x) < 1e-4 and abs(ay - y) < 1e-4 and abs(ath - th) < 1e-9
    sx, sy, _ = unicycle_arc(1.0, 2.0, np.pi / 2, 0.5, 0.0, 2.0)  # straight up
    assert (float(sx), float(sy)) == pytest.approx((1.0, 3.0))


def test_bilinear_clearance_matches_centres_and_is_zero_off_map():
    grid = pp.plant_map(3)
    field = ClearanceField(grid)
    rng = np.random.default_rng(0)
    cells = rng.integers(0, 100, size=(200, 2))
    got = field.bilinear(grid.cells_to_world(cells))
    assert np.allclose(got, grid.clearance_m[cells[:, 1], cells[:, 0]])
    assert np.all(field.bilinear(np.array([[-0.1, 5.0], [5.0, 10.2], [10.01, 1.0]])) == 0.0)
    # between centres it interpolates
    mid = field.bilinear(np.array([[5.0, 5.0]]))[0]
    four = grid.clearance_m[49:51, 49:51]
    assert four.min() - 1e-12 <= mid <= four.max() + 1e-12


def test_dwa_never_drives_into_a_wall_and_brakes_without_options():
    blocked = np.zeros((40, 40), bool)
    blocked[:, 25:] = True  # a wall east of the robot; its first cell centres are at x = 2.55 m
    field = ClearanceField(pp.GridMap(blocked, resolution_m=0.1))
    robot, params = pp.Robot(), DWAParams()
    path = np.column_stack([np.linspace(0.5, 3.9, 69), np.full(69, 2.0)])  # a path through the wall
    x, y, th, v, w = 1.0, 2.0, 0.0, 0.5, 0.0
    for _ in range(80):  # drive at the wall at full speed, the target beyond it
        c = dwa_step((x, y, th), (v, w), field, (3.5, 2.0), path, robot, params)
        assert -robot.max_decel_mps2 * params.dt_s - 1e-12 <= c.v - v <= robot.max_accel_mps2 * params.dt_s + 1e-12
        v, w = c.v, c.omega
        nx, ny, nth = unicycle_arc(x, y, th, v, w, params.dt_s)
        x, y, th = float(nx), float(ny), float(nth)
        assert 2.55 - x >= robot.radius_m  # never within a radius of the wall's cell centres
    assert v == pytest.approx(0.0, abs=1e-9)  # it came to a stop in front of the wall
    assert 2.55 - x <= robot.radius_m + params.safety_margin_m + 0.06  # ... close to its margin
    # at full speed just short of the margin nothing is admissible: brake as hard as allowed
    c2 = dwa_step((2.3, 2.0, 0.0), (0.5, 0.0), field, (3.5, 2.0), path, robot, params)
    assert c2.admissible == 0
    assert c2.v == pytest.approx(0.5 - robot.max_decel_mps2 * params.dt_s)


def test_dwa_keeps_the_friction_circle_and_still_turns_while_speeding_up():
    """With ``max_total_accel_mps2`` every command changes the speed by no more than what the
    circle leaves beside the centripetal part (now or at the command), a turning pursuit
    command that speeds up is moved inside the circle rather than refused (refused, a
    narrow-passage robot on plant map 2 stopped and got stuck), and braking at full speed on
    a line is within the circle too."""
    field = ClearanceField(pp.GridMap(np.zeros((60, 60), bool), resolution_m=0.1))
    robot = pp.Robot(max_speed_mps=0.8, max_accel_mps2=1.0, max_decel_mps2=1.5, max_total_accel_mps2=0.8)
    params = DWAParams()
    path = np.column_stack([np.linspace(1.0, 5.0, 81), np.full(81, 3.0)])
    rng = np.random.default_rng(3)
    for _ in range(60):
        v0, w0 = float(rng.uniform(0, 0.8)), float(rng.uniform(-1.0, 1.0))
        if abs(v0 * w0) > robot.bend_lateral_accel_mps2:
            continue
        c = dwa_step((2.0, 3.0, 0.0), (v0, w0), field, (4.0, 3.5), path, robot, params, pursuit=(0.8, 0.4), track=True)
        whole = np.hypot((c.v - v0) / params.dt_s, max(abs(v0 * w0), abs(c.v * c.omega)))
        assert whole <= robot.max_total_accel_mps2 + 1e-9
    c = dwa_step((2.0, 3.0, 0.0), (0.05, 0.0), field, (4.0, 3.5), path, robot, params, pursuit=(0.8, 0.4), track=True)
    assert c.v > 0.05 and c.omega > 0  # it speeds up and turns, both within the circle
    assert dynamic_window(0.8, 0.0, robot, params)[:2] == (pytest.approx(0.8 - 0.08), 0.8)  # braking at 0.8, not 1.5
    grid = pp.plant_map(2, width_m=10, height_m=10)
    run = simulate(grid, *pp.plant_query(grid), robot=robot)
    assert run.reached, run.reason


def test_temporary_obstacles_respect_keep_out_and_leave_a_way():
    grid = pp.plant_map(4)
    start, goal = pp.plant_query(grid)
    a = place_temporary_obstacles(grid, start, goal, 4, seed=7, keep_out_m=1.2)
    b = place_temporary_obstacles(grid, start, goal, 4, seed=7, keep_out_m=1.2)
    assert a.obstacles == b.obstacles and len(a.obstacles) == 4
    ys, xs = np.nonzero(a.mask)
    for c in (start, goal):
        assert (np.hypot(xs - c[0], ys - c[1]) * grid.resolution_m).min() > 1.2
    for ob in a.obstacles:
        assert 2 * 0.3 - 1e-9 <= ob.size_m <= 4 * 0.3 + 1e-9
    r = pp.plan(a.true_map.inflate(0.165, border_is_obstacle=True), start, (97, 97))
    assert r.success
    assert np.array_equal(a.true_map.blocked, grid.blocked | a.mask)
    with pytest.raises(pp.InvalidParameter, match="shapes"):
        place_temporary_obstacles(grid, start, goal, 1, shapes=("hexagon",))


@settings(max_examples=150, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    shape=st.tuples(st.integers(1, 30), st.integers(1, 30)),
    radius_cells=st.floats(0, 6),
)
def test_local_inflation_of_an_added_obstacle_is_the_whole_maps(seed, shape, radius_cells):
    # the placer inflates only each new obstacle's box: its union with the map's inflation must be
    # the inflation of the map with the obstacle added (GridMap.inflate, border included)
    from petropath.local.scenario import _inflated_near

    rng = np.random.default_rng(seed)
    blocked = rng.random(shape) < 0.2
    added = rng.random(shape) < rng.uniform(0.01, 0.2)
    if not added.any():
        added[rng.integers(shape[0]), rng.integers(shape[1])] = True
    grid = pp.GridMap(blocked, 0.1)
    radius_m = radius_cells * 0.1
    got = grid.inflate(radius_m, border_is_obstacle=True).blocked.copy()
    box, near = _inflated_near(added, radius_m / 0.1)
    got[box] |= near
    want = grid.with_blocked(blocked | added).inflate(radius_m, border_is_obstacle=True).blocked
    assert np.array_equal(got, want)


def test_local_does_not_import_matplotlib():
    code = "import sys, petropath.local; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_cli_simulate_writes_result_and_figure(tmp_path):
    out = tmp_path / "sim"
    res = CliRunner().invoke(cli, ["simulate", "--plant", "2", "--temporary", "2", "--seed", "2", "--out", str(out)])
    assert res.exit_code == 0, res.output
    data = json.loads((out / "result.json").read_text())
    for key in (
        "status",
        "collided",
        "min_clearance_m",
        "robot_radius_m",
        "replans",
        "trajectory",
        "temporary",
        "seeds",
    ):
        assert key in data
    assert data["status"] == "reached" and data["collided"] is False
    assert data["min_clearance_m"] >= data["robot_radius_m"]
    traj = data["trajectory"]
    assert set(traj) == {"t", "x", "y", "theta", "v", "omega", "n_admissible", "mode"}
    assert len(traj["t"]) == len(traj["x"]) == len(traj["mode"]) > 10
    assert data["planned_time_s"] > 0 and data["driven_time_s"] == data["sim_time_s"] >= data["planned_time_s"]
    assert data["time_ratio"] == pytest.approx(data["sim_time_s"] / data["planned_time_s"])
    assert "planned" in res.output and "driven / planned" in res.output
    assert len(data["temporary"]["obstacles"]) == 2
    assert (out / "simulation.png").stat().st_size > 1000
    bad = CliRunner().invoke(cli, ["simulate", "--plant", "0", "--start", "0", "0", "--out", str(out)])
    assert bad.exit_code != 0 and "start" in bad.output and "Traceback" not in bad.output


# ---------------------------------------------------------------- robustness sweep
SWEEP_SEEDS = tuple(range(12))
SWEEP_MIN_REACHED = 12  # measured: 12/12 (and 120/120 over seeds 0-29 x {1, 3} x {astar, improved_astar})


@pytest.fixture(scope="module")
def sweep():
    out = {}
    for seed in SWEEP_SEEDS:
        grid = pp.plant_map(seed)
        start, goal = pp.plant_query(grid)
        sc = place_temporary_obstacles(grid, start, goal, 1, seed=seed, planner="improved_astar", robot=SLIM)
        r = simulate(sc.known_map, start, goal, true_map=sc.true_map, planner="improved_astar", robot=SLIM)
        out[seed] = (sc, r)
    return out


def test_sweep_never_collides_and_keeps_clearance(sweep):
    for seed, (sc, r) in sweep.items():
        assert r.status is not Status.COLLIDED and not r.collided, (seed, r.reason)
        # checked independently of the simulator: exact distance to the true blocked centres
        # (border ring included) at every recorded pose and at 20 points along every driven arc
        d = exact_clearance(sc.true_map, r.xy)
        assert d.min() >= r.robot_radius_m, (seed, d.min())
        fine = np.linspace(0.0, r.dwa.dt_s, 21)[1:]
        fx, fy, _ = unicycle_arc(
            r.x[:-1, None], r.y[:-1, None], r.theta[:-1, None], r.v[1:, None], r.omega[1:, None], fine
        )
        d_arc = exact_clearance(sc.true_map, np.column_stack([fx.ravel(), fy.ravel()]))
        assert d_arc.min() >= r.robot_radius_m, (seed, d_arc.min())


def test_sweep_reach_rate(sweep):
    reached = [seed for seed, (_, r) in sweep.items() if r.reached]
    assert len(reached) >= SWEEP_MIN_REACHED, {s: sweep[s][1].reason for s in SWEEP_SEEDS if s not in reached}


@pytest.mark.parametrize("seed", (10, 13))
def test_narrow_passages_without_temporary_obstacles(seed):
    # the fixed map connects only through ~0.2 m clearance passages (radius 0.15 m): the
    # narrow-passage mode tracks the path there
    grid = pp.plant_map(seed)
    start, goal = pp.plant_query(grid)
    r = simulate(grid, start, goal, robot=SLIM)
    assert r.status is Status.REACHED, r.reason
    assert r.tracking_steps > 0 and (r.mode == "narrow").any()
    assert exact_clearance(grid, r.xy).min() >= r.robot_radius_m


def test_exact_clearance_matches_kdtree():
    grid = pp.plant_map(1)
    pts = np.random.default_rng(1).uniform(0.0, 10.0, size=(20000, 2))  # on the map
    d = exact_clearance(grid, pts)
    field = ClearanceField(grid)
    e = field.exact(pts, 0.35)
    near = d < 0.35
    assert np.allclose(e[near], d[near], atol=1e-12)
    assert np.all(e[~near] >= 0.35 - 1e-12)
    # the bilinear clearance can overestimate the exact one by more than a centimetre
    assert (field.bilinear(pts) - d).max() > 0.01


def test_pursuit_command_points_at_the_carrot():
    robot = pp.Robot()
    v, w = pursuit_command((0.0, 0.0, 0.0), (0.25, 0.0), 0.3, robot)
    assert v == pytest.approx(0.3) and w == pytest.approx(0.0)
    v, w = pursuit_command((0.0, 0.0, 0.0), (0.2, 0.1), 0.3, robot)
    assert v > 0 and w > 0  # turns left towards it
    x, y, _ = unicycle_arc(0.0, 0.0, 0.0, v, w, np.linspace(0, 5, 5001))
    assert np.hypot(x - 0.2, y - 0.1).min() < 1e-3  # the arc passes through the carrot
    v, w = pursuit_command((0.0, 0.0, 0.0), (-0.2, 0.0), 0.3, robot)
    assert v == 0.0 and abs(w) == pytest.approx(robot.max_yaw_rate_rps)  # behind: turn on the spot


def test_goal_walled_off_in_narrow_map_is_never_collided():
    grid = pp.plant_map(10)
    start, goal = pp.plant_query(grid)
    true = grid.add_obstacles(_walled_goal(grid, goal))
    r = simulate(grid, start, goal, true_map=true, robot=SLIM)
    assert r.status in (Status.STUCK, Status.TIMEOUT) and not r.collided, r.reason
    assert exact_clearance(true, r.xy).min() >= r.robot_radius_m


def test_simulation_options_are_checked_by_type_and_counts_are_bounded():
    grid = pp.plant_map(0)
    s, g = pp.plant_query(grid)
    for name, bad in (("params", {}), ("params", {"goal_tolerance_m": 0.5}), ("dwa", 0), ("dwa", {"dt_s": 0.5})):
        with pytest.raises(pp.InvalidParameter, match=f"{name} must be a petropath.local"):
            simulate(grid, s, g, **{name: bad})
    with pytest.raises(pp.InvalidParameter, match="goal_tolerance_m"):
        SimParams(goal_tolerance_m=float("inf"))  # it "reached" the goal at t = 0
    with pytest.raises(pp.InvalidParameter, match=r"n must be .*10000"):
        place_temporary_obstacles(grid, s, g, 10**18)  # a MemoryError of 6.94 EiB
    out = CliRunner().invoke(cli, ["simulate", "--plant", "0", "--temporary", str(10**18), "--out", "x"])
    assert out.exit_code == 1 and "--temporary" in out.output and len(out.output.strip().splitlines()) == 1
