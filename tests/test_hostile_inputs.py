"""Inputs the QA passes of sessions 19-21 found mishandled (each was a traceback, a silently
wrong answer, a hang or a wrong "proof"), kept as regressions. The service's share is in
``test_service_api.py``."""

from __future__ import annotations

import dataclasses
import os
import time

import numpy as np
import pytest
import yaml
from click.testing import CliRunner
from PIL import Image

import petropath as pp
from helpers import DATA_DIR
from petropath import missions
from petropath.cli import cli
from petropath.errors import InvalidMission, InvalidParameter, InvalidQuery, MapFormatError
from petropath.local import check_start_clearance, simulate
from petropath.planners.result import Status

DATA_LILIM = DATA_DIR.parent / "lilim" / "instances" / "lc101.txt"

CAR_MISSION = {
    "map": {"plant": {"seed": 1, "size_m": 10}},
    "shift_s": 600,
    "robots": {"count": 1, "start": [5, 5], "capacity": 2, "robot": {"min_turn_radius_m": 0.5}},
    "stations": [{"name": "A", "cell": [40, 40], "service_s": 10}],
    "samples": [{"name": "s1", "pickup": [10, 90], "load": 1, "assays": ["A"]}],
}


def test_a_mission_for_a_robot_that_cannot_pivot_is_refused_not_proven_infeasible():
    with pytest.raises(InvalidMission, match="min_turn_radius_m"):
        missions.from_dict(CAR_MISSION)


def test_mission_times_too_large_for_the_solver_are_refused(tmp_path):
    with pytest.raises(InvalidMission, match="shift_s"):
        missions.from_dict({**CAR_MISSION, "robots": {**CAR_MISSION["robots"], "robot": {}}, "shift_s": 1e16})
    lilim = tmp_path / "huge.txt"
    lilim.write_text("1 10 1\n0 0 0 0 0 1e30 0 0 0\n1 1 1 1 0 100 0 0 2\n2 2 2 -1 0 100 0 1 0\n")
    with pytest.raises(InvalidMission, match="at most"):
        missions.read_lilim(lilim)


def test_yaml_numbers_with_an_exponent_are_numbers(tmp_path):
    Image.fromarray(np.full((4, 6), 254, np.uint8)).save(tmp_path / "g.png")
    (tmp_path / "m.yaml").write_text("image: g.png\nresolution: 5e-2\norigin: [-1e1, 0, 0]\noccupied_thresh: 65e-2\n"
                                     "free_thresh: 0.196\nnegate: 0\n")  # fmt: skip
    grid = pp.load_map(tmp_path / "m.yaml")
    assert grid.resolution_m == 0.05 and grid.origin_m == (-10.0, 0.0)
    d = {**CAR_MISSION, "robots": {**CAR_MISSION["robots"], "robot": {}}}
    (tmp_path / "mission.yaml").write_text(
        "name: m\nmap: {plant: {seed: 1, size_m: 10}}\nshift_s: 6e2\nrobots: {count: 1, start: [5, 5], capacity: 2}\n"
        "stations: [{name: A, cell: [40, 40], service_s: 1e1}]\nsamples: [{name: s1, pickup: [10, 90], assays: [A]}]\n"
    )
    m = missions.load(tmp_path / "mission.yaml")
    assert m.shift_s == 600.0 and d["shift_s"] == 600


def test_float_images_are_refused_not_read_as_all_blocked(tmp_path):
    a = np.ones((8, 8), np.float32)
    a[2:4, 2:4] = 0.0
    Image.fromarray(a, mode="F").save(tmp_path / "f.tif")
    for cost in (False, True):
        with pytest.raises(MapFormatError, match="float"):
            pp.load_map(tmp_path / "f.tif", cost=cost)


def test_paths_must_be_n_by_2_cells_on_the_map():
    g = pp.GridMap(np.zeros((10, 10), bool), resolution_m=0.1)
    robot = pp.Robot(radius_m=0.05, safety_m=0)
    for bad, words in (
        ([[0, 0, 0], [0, 9, 0]], "shape"),
        ([0, 0, 1], "shape"),
        ("abc", "got .abc."),
        ([[-50, -50], [0, 9]], "off the"),
        ([[1e300, 0], [0, 0]], "off the"),
        ([[np.nan, 0], [0, 0]], "finite"),
    ):
        with pytest.raises(InvalidParameter, match=words):
            pp.trajectory(g, bad, robot)
    with pytest.raises(InvalidParameter, match="shape"):
        pp.path_metrics(g, [[0, 0, 0], [3, 3, 0]])
    assert pp.path_metrics(g, [[0, 0], [3, 3]])["length_cells"] == pytest.approx(np.hypot(3, 3))


def test_the_plans_travel_time_is_for_the_trajectorys_robot():
    grid = pp.plant_map(1)
    slow = pp.Robot(max_speed_mps=0.1)
    traj = pp.plan_trajectory(grid, *pp.plant_query(grid), robot=slow)
    assert traj.plan.metrics["travel_time_s"] >= traj.plan.length_m / 0.1  # it was the default robot's 48 s


def test_start_equal_to_goal_with_a_heading_is_a_zero_length_success():
    g = pp.GridMap(np.zeros((3, 4), bool), resolution_m=0.1)
    robot = pp.Robot(radius_m=0.01, safety_m=0, min_turn_radius_m=1)
    t = pp.plan_trajectory(g, (0, 0), (0, 0), robot=robot, start_heading_rad=1.0)
    assert t.success and t.length_m == 0 and t.heading_rad[0] == pytest.approx(1.0)


def test_route_best_order_through_a_stop_the_start_cannot_reach_directly(tmp_path):
    rows = ["..@.@@", ".@@...", ".@..@.", "..@@.@", ".....@", "....@.", ".@....", "@...@.", "...@.@", ".@....",
            "@.....", "....@.", "@@..@.", "@..@.."]  # fmt: skip
    (tmp_path / "r.map").write_text(f"type octile\nheight {len(rows)}\nwidth {len(rows[0])}\nmap\n" + "\n".join(rows))
    grid = pp.load_map(tmp_path / "r.map")
    stops = [(0, 8), (5, 10), (2, 4)]
    assert not pp.plan_route(grid, stops, "astar", max_turn_deg=45).success  # (0, 8) -> (5, 10) directly: none
    r = pp.plan_route(grid, stops, "astar", optimize_order=True, max_turn_deg=45)
    assert r.success and r.order == (0, 2, 1) and r.length == pytest.approx(13.828, abs=1e-3), r.reason


def test_boundary_types_raise_petropath_errors():
    with pytest.raises(MapFormatError):
        pp.load_map(None)
    with pytest.raises(MapFormatError):
        pp.load_map(3)
    g = pp.GridMap(np.zeros((5, 5), bool))
    with pytest.raises(InvalidQuery):
        pp.plan_route(g, None)
    with pytest.raises(InvalidParameter):
        g.inflate("1")
    with pytest.raises(pp.InvalidMap, match="NaN"):
        pp.GridMap(np.full((3, 3), np.nan))
    with pytest.raises(pp.InvalidMap):
        pp.GridMap(np.zeros((3, 3), complex))


def test_a_robot_slower_than_the_stall_rule_still_arrives():
    g = pp.GridMap(np.zeros((20, 30), bool), resolution_m=0.1)
    r = simulate(g, (3, 10), (13, 10), robot=pp.Robot(max_speed_mps=0.02), params=pp.local.SimParams(time_limit_s=None))
    assert r.status is Status.REACHED, r.reason  # it stalled at its top speed (0.1 m in 2 s) before


def test_simulate_without_a_global_path_is_no_path_with_a_record(tmp_path):
    rows = [".....@......"] * 5
    (tmp_path / "wall.map").write_text("type octile\nheight 5\nwidth 12\nmap\n" + "\n".join(rows))
    for temporary in ("0", "2"):
        out = tmp_path / f"o{temporary}"
        res = CliRunner().invoke(cli, ["simulate", "--map", str(tmp_path / "wall.map"), "--resolution-m", "0.5",
                                       "--start", "1", "2", "--goal", "10", "2", "--temporary", temporary,
                                       "--out", str(out)])  # fmt: skip
        assert res.exit_code == 2 and "no_path" in res.output and (out / "result.json").exists(), res.output


def test_the_screen_does_not_refuse_a_mission_served_through_another_stop():
    """On a cost layer a leg follows the cheapest path, not the fastest, so the travel matrix
    need not obey the triangle inequality: the depot -> A leg (14.1 s) was slower than depot ->
    B -> A (8.8 s), and the screen "proved" A's 10 s deadline infeasible. (A numerics QA pass.)"""
    from petropath.missions.model import Fleet, Mission, Sample, Station

    cost = np.ones((20, 20))
    cost[6:14, 3:11] = 4.0
    grid = pp.GridMap(np.zeros((20, 20), bool), 0.1, cost=cost)
    fleet = Fleet(1, (1, 9), (1, 9), 2.0, pp.Robot(max_speed_mps=0.3))
    samples = (Sample("A", (18, 18), ("X",), deadline_s=10.0), Sample("B", (12, 18), ("X",)))
    s = missions.solve(Mission("screen", grid, fleet, (Station("X", (18, 18), 0.0),), samples, 100.0), solver="exact")
    assert s.success and s.check() == [], s.reason
    assert s.problem.travel[0, 1] > s.problem.travel[0, 2] + s.problem.travel[2, 1]  # not metric


def test_a_robot_that_brakes_weakly_does_not_outrun_what_dwa_checked():
    """DWA admitted any command whose roll-out was free, even when the robot could not stop
    within it: one braking at 0.07 m/s^2 drove at 0.6 m/s into a wall it knew (a numerics QA
    pass, 1 of 882 random rooms). Now it drives no faster than it can stop within the roll-out."""
    from petropath.local import SimParams, place_temporary_obstacles

    rng = np.random.default_rng(5634)
    h, w = int(rng.integers(25, 50)), int(rng.integers(25, 50))
    b = np.zeros((h, w), bool)
    b[0, :] = b[-1, :] = b[:, 0] = b[:, -1] = True
    for _ in range(rng.integers(0, 5)):
        x, y = rng.integers(1, w), rng.integers(1, h)
        bw, bh = rng.integers(1, 7, 2)
        b[y : y + bh, x : x + bw] = True
    grid = pp.GridMap(b, float(rng.choice([0.05, 0.1])))
    robot = pp.Robot(radius_m=0.0373, safety_m=0.02, max_speed_mps=0.614, max_reverse_speed_mps=0.132,
                     max_accel_mps2=4.197, max_decel_mps2=0.0671, max_lateral_accel_mps2=0.276,
                     max_yaw_rate_rps=2.453, max_yaw_accel_rps2=1.251)  # fmt: skip
    sc = place_temporary_obstacles(grid, (32, 21), (10, 4), 1, seed=5635, robot=robot, size_diameters=(1.0, 2.0),
                                   keep_out_m=0.3)  # fmt: skip
    r = simulate(grid, (32, 21), (10, 4), true_map=sc.true_map, robot=robot, params=SimParams(time_limit_s=40.0))
    assert not r.collided and r.status is Status.REACHED, r.reason
    dwa = pp.local.DWAParams()
    assert max(r.v) <= 2 * robot.max_decel_mps2 * (dwa.horizon_s - dwa.dt_s) + 1e-9


def test_a_car_braking_on_its_arc_keeps_its_yaw_acceleration():
    """Braking to rest along the arc made the yaw rate fall 9x faster than max_yaw_accel_rps2
    (46 of 1,381 random car runs); it brakes no harder than the yaw limit allows now."""
    from petropath.local import DWAParams, SimParams

    b = np.zeros((30, 30), bool)
    b[0, :] = b[-1, :] = b[:, 0] = b[:, -1] = True
    b[10:20, 14:16] = True
    robot = pp.Robot(min_turn_radius_m=0.3, max_yaw_accel_rps2=0.5, max_decel_mps2=3.0)
    r = simulate(pp.GridMap(b, 0.1), (5, 15), (25, 15), robot=robot, dwa=DWAParams(min_speed_mps=0.0),
                 params=SimParams(time_limit_s=60.0, start_theta_rad=3.0))  # fmt: skip
    assert r.status is Status.REACHED, r.reason
    assert np.abs(np.diff(r.omega) / np.diff(r.t)).max() <= robot.max_yaw_accel_rps2 * (1 + 1e-6)


@pytest.mark.parametrize(
    "value",
    [10**600, 10**5000, "x" * 10_000, [[[[1]]]] * 1000],
    ids=["600 digits", "5000 digits", "long text", "nested"],
)
def test_messages_about_huge_values_stay_short(value):
    from petropath._validate import check_number

    with pytest.raises(pp.errors.InvalidParameter, match="max_speed_mps") as exc:
        check_number("max_speed_mps", value, lo=0, hi=10)
    assert len(str(exc.value)) <= 240
    with pytest.raises(pp.errors.InvalidRobot) as exc:
        pp.Robot(max_speed_mps=value)
    assert len(str(exc.value)) <= 240


def test_heading_searches_keep_their_limits_in_the_heuristics_reverse_search():
    grid = pp.plant_map(3, width_m=60, height_m=60)
    s, g = pp.plant_query(grid)
    r = pp.plan(grid, s, g, "astar", max_expansions=1, max_turn_deg=45)
    assert r.status is pp.Status.EXPANSION_LIMIT and "reverse search" in r.reason
    assert r.extra["heuristic_expanded"] <= 1
    r = pp.plan(grid, s, g, "astar", time_limit_s=1e-4, max_turn_deg=45)
    assert r.status is pp.Status.TIMEOUT and r.extra["heuristic_expanded"] < 360_000
    assert pp.plan(grid, s, g, "astar", max_turn_deg=45).success  # unlimited, as before


def test_option_types_and_sizes_are_checked_at_the_boundary():
    from petropath.planners.params import AStarParams

    g = pp.GridMap(np.zeros((6, 7), bool))
    bad = [
        dict(max_expansions=2**63 - 512),  # was a raw OverflowError at the kernel call
        dict(heuristic=["octile"]),  # was TypeError: unhashable type
        dict(step_cells=np.True_),  # numpy booleans were taken for 1
        dict(max_expansions=np.True_),
    ]
    for kw in bad:
        with pytest.raises(pp.errors.InvalidParameter, match=next(iter(kw))):
            pp.plan(g, (0, 0), (6, 5), **kw)
    with pytest.raises(pp.errors.InvalidRobot, match="radius_m"):
        pp.Robot(radius_m=np.True_)
    assert pp.plan(g, (0, 0), (6, 5), max_expansions=np.int64(2**62)).success
    # dijkstra with A*'s parameters ignored their heuristic but recorded it as used
    with pytest.raises(pp.errors.InvalidParameter, match="takes GridSearchParams"):
        pp.plan(g, (0, 0), (6, 5), "dijkstra", params=AStarParams(heuristic="direction_guided"))


LILIM_HEAD = "0 50 50 0 0 1000 0 0 0\n"


def _lilim(tmp_path, header, tasks, name="x.txt"):
    p = tmp_path / name
    p.write_text(header + "\n" + LILIM_HEAD + "".join(t + "\n" for t in tasks))
    return p


@pytest.mark.parametrize(
    ("header", "tasks", "needle"),
    [
        ("1000000000 10 1", ["1 1 0 1 0 500 5 0 2", "2 2 0 -1 0 500 5 1 0"], "vehicles must be"),  # 24 GB
        ("1 1e20 1", ["1 1 0 1 0 500 5 0 2", "2 2 0 -1 0 500 5 1 0"], "capacity"),  # OverflowError
        ("1 10 1", ["1 1 0 -1 0 500 5 0 2", "2 2 0 1 0 500 5 1 0"], "negative demand"),  # 'proven optimal'
        ("1 10 1", ["1 1 0 1 0 500 -50 0 2", "2 2 0 -1 0 500 5 1 0"], "service time"),  # left before it came
        ("1 10 1", ["1 1 0 1 0 500 5 0 2.7", "2 2 0 -1 0 500 5 1.2 0"], "references must be task ids"),  # truncated
    ],
)
def test_lilim_values_out_of_range_are_refused_naming_the_line(tmp_path, header, tasks, needle):
    with pytest.raises(InvalidMission, match=needle) as exc:
        missions.read_lilim(_lilim(tmp_path, header, tasks))
    assert "line" in str(exc.value)


def test_lilim_task_count_is_bounded(tmp_path):
    tasks = []
    for k in range(700):  # 1,400 tasks: the screen alone took 21 s at 2,000
        tasks += [f"{2 * k + 1} 1 1 1 0 1000 1 0 {2 * k + 2}", f"{2 * k + 2} 2 2 -1 0 1000 1 {2 * k + 1} 0"]
    t0 = time.perf_counter()
    with pytest.raises(InvalidMission, match="at most 1201"):
        missions.read_lilim(_lilim(tmp_path, "25 200 1", tasks))
    assert time.perf_counter() - t0 < 5


def test_mission_files_that_are_not_regular_files_are_refused(tmp_path):
    with pytest.raises(InvalidMission, match="not a regular file"):
        missions.load("/dev/zero")  # grew to 10 GB
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    res = CliRunner().invoke(cli, ["mission", str(fifo), "--out", str(tmp_path / "o"), "--no-figure"])
    assert res.exit_code == 1 and "not a regular file" in res.output  # it hung


def test_problem_values_the_solvers_cannot_hold_are_refused():
    p = missions.read_lilim(DATA_LILIM)
    for change, needle in [
        (dict(capacity=1e21), "capacity and loads"),
        (dict(service=np.full(p.n_nodes, -1.0)), "service"),
        (dict(demand=-p.demand), "loads must never"),
    ]:
        with pytest.raises(InvalidParameter, match=needle):
            dataclasses.replace(p, **change)


def test_a_yaml_mission_with_comments_is_not_read_as_li_lim(tmp_path):
    text = "# night shift\n# all times in seconds from the shift start\n" + yaml.safe_dump(CAR_MISSION)
    path = tmp_path / "night.mission"
    path.write_text(text.replace("min_turn_radius_m: 0.5", "min_turn_radius_m: 0.0"))
    res = CliRunner().invoke(cli, ["mission", str(path), "--out", str(tmp_path / "o"), "--no-figure"])
    assert res.exit_code == 0 and "success" in res.output, res.output


def test_a_key_given_twice_is_an_error_naming_it(tmp_path):
    path = tmp_path / "dup.yaml"
    path.write_text(yaml.safe_dump(CAR_MISSION) + "shift_s: 5\n")
    with pytest.raises(InvalidMission, match="found the key 'shift_s' twice at line"):
        missions.load(path)
    from petropath._yaml import safe_load

    assert safe_load("base: &b {x: 1}\nm:\n  <<: *b\n  x: 2\n")["m"] == {"x": 2}  # merge keys may override


def test_a_route_orders_its_stops_within_its_budget():
    from petropath.routes import plan_route

    g = pp.plant_map(3, width_m=10, height_m=10, resolution_m=0.2)
    ys, xs = np.nonzero(~g.inflate(pp.Robot().inflation_m).blocked)
    cells = list(zip(xs.tolist(), ys.tolist(), strict=True))
    stops = [cells[i] for i in np.random.default_rng(0).choice(len(cells), 20, replace=False)]
    plan_route(g, stops, "astar", optimize_order=True, time_budget_s=0.3)  # compiled
    t0 = time.perf_counter()
    r = plan_route(g, stops, "astar", optimize_order=True, time_budget_s=0.3)
    assert time.perf_counter() - t0 < 1.2  # the order's search took its own 2 s
    assert r.success or "budget" in r.reason


# ---------------------------------------------------------------------------- session 21
@pytest.mark.parametrize("res", [1e-9, 1e-300, 0.0009, 1001.0, float("nan"), float("inf"), True])
def test_a_cell_size_outside_a_millimetre_to_a_kilometre_is_refused(res, tmp_path):
    # 1e-9 m cells made one simulation period search 3.5e8 cells each way around every point
    with pytest.raises(pp.InvalidMap, match="resolution_m"):
        pp.GridMap(np.zeros((5, 7), bool), resolution_m=res)
    if isinstance(res, float) and res == res and abs(res) != float("inf"):
        Image.fromarray(np.full((4, 4), 255, np.uint8)).save(tmp_path / "m.png")
        (tmp_path / "m.yaml").write_text(f"image: m.png\nresolution: {res!r}\norigin: [0, 0, 0]\n")
        with pytest.raises(MapFormatError, match="m.yaml: resolution_m"):
            pp.load_map(tmp_path / "m.yaml")


def test_an_origin_a_billion_metres_away_is_refused():
    with pytest.raises(pp.InvalidMap, match="origin_m"):
        pp.GridMap(np.zeros((3, 3), bool), origin_m=(1e300, 0.0))
    assert pp.GridMap(np.zeros((3, 3), bool), origin_m=(-1e9, 1e9)).origin_m == (-1e9, 1e9)


def test_exact_clearance_searches_no_farther_than_the_map():
    from petropath.local.clearance import ClearanceField

    b = np.zeros((5, 7), bool)
    b[2, 3] = True
    field = ClearanceField(pp.GridMap(b, resolution_m=1e-3))
    pts = np.array([[0.0005, 0.0005], [0.0035, 0.0025], [0.0065, 0.0045]])
    t0 = time.perf_counter()
    got = field.exact(pts, cap_m=100.0)  # 1e5 cells each way unless capped by the map
    assert time.perf_counter() - t0 < 1.0
    # brute force: the nearest blocked centre, the map's surroundings counting as blocked
    ys, xs = np.mgrid[-1:6, -1:8]
    blocked = np.ones(xs.shape, bool)
    blocked[1:6, 1:8] = b
    cx, cy = (xs[blocked] + 0.5) * 1e-3, (5 - ys[blocked] - 0.5) * 1e-3
    want = [np.hypot(cx - x, cy - y).min() for x, y in pts]
    np.testing.assert_allclose(got, want, atol=1e-12)


def test_a_simulation_stops_at_its_wall_clock_limit():
    from petropath.local import SimParams

    g = pp.plant_map(2)
    r = simulate(g, *pp.plant_query(g), params=SimParams(wall_limit_s=0.05))
    assert r.status is Status.TIMEOUT and "wall-clock limit 0.05 s" in r.reason
    assert r.wall_time_s < 5.0
    with pytest.raises(InvalidParameter, match="wall_limit_s"):
        SimParams(wall_limit_s=0)


def test_routes_with_reversing_keep_their_time_limit():
    # a 100 m turning radius on a 20 m map: every expansion samples arcs of 26 m; the searches
    # ran about a minute (the expansion budget only) whatever the limit
    g = pp.plant_map(3, width_m=20, height_m=20)
    robot = pp.Robot(min_turn_radius_m=100.0)
    # compiled outside the clock (the first call compiles the search, then finds its time spent)
    pp.plan_trajectory(g, (10, 10), (190, 190), robot=robot, planner="astar", reversing_time_limit_s=0.01)
    t0 = time.perf_counter()
    tr = pp.plan_trajectory(g, (10, 10), (190, 190), robot=robot, planner="astar", reversing_time_limit_s=0.5)
    took = time.perf_counter() - t0
    assert not tr.success and "time limit" in tr.reason and took < 5.0, (took, tr.reason)
    with pytest.raises(InvalidParameter, match="reversing_time_limit_s"):
        pp.plan_trajectory(g, (10, 10), (190, 190), robot=robot, reversing_time_limit_s=-1)


def test_jps_on_a_long_thin_map_runs_plain_a_star_rather_than_allocate_its_square():
    # the jump bit lines make every row and column as long as the longer side: a 1 x 4,000,000
    # map asked for 14.6 TiB (a 500 in the service), 100 x 40,000 for 2 GB
    from petropath.planners.grid_planners import JUMP_BITS_BYTES_PER_CELL, jump_bits_bytes

    g = pp.GridMap(np.zeros((1, 200_000), bool))
    assert jump_bits_bytes(g.height, g.width) > 1000 * JUMP_BITS_BYTES_PER_CELL * g.height * g.width
    r = pp.plan(g, (0, 0), (199_999, 0), "jps")
    assert r.success and r.extra["jump_points"] is False and r.length == 199_999
    square = pp.GridMap(np.zeros((64, 64), bool))
    assert jump_bits_bytes(64, 64) <= JUMP_BITS_BYTES_PER_CELL * 64 * 64
    assert "jump_points" not in pp.plan(square, (0, 0), (63, 40), "jps").extra  # it jumps


@pytest.mark.parametrize(
    "shape, blocked, res, robot, start, goal",
    [
        ((32, 3), [(8, 2), (10, 2), (11, 1), (16, 2), (18, 2), (27, 1), (31, 2)], 0.25, {}, (1, 4), (1, 29)),
        ((3, 10), [(1, 5), (1, 7), (1, 8), (2, 0), (2, 3)], 0.5, {"radius_m": 0.36, "safety_m": 0.1}, (7, 0), (1, 1)),
    ],
)
def test_a_passage_the_default_planner_grazes_is_driven_on_a_grid_path(shape, blocked, res, robot, start, goal):
    # the any_angle path on the inflated map came 0.005-0.03 m too close; the stricter map of the
    # second attempt closed the passage (or the start), and that attempt's reason was returned:
    # "no any-angle path connects start and goal", "within 0.713553 m of an obstacle"
    from test_trajectory import check_trajectory

    b = np.zeros(shape, bool)
    for y, x in blocked:
        b[y, x] = True
    grid, robot = pp.GridMap(b, resolution_m=res), pp.Robot(**robot)
    tr = pp.plan_trajectory(grid, start, goal, robot=robot)
    assert tr.success and tr.plan.planner == "astar" and "planned with astar: the any_angle path passes" in tr.reason
    check_trajectory(grid, tr, robot.radius_m)
    chosen = pp.plan_trajectory(grid, start, goal, robot=robot, planner="any_angle")  # no other planner
    assert not chosen.success and chosen.reason.startswith("the path passes") and chosen.plan.planner == "any_angle"


def test_work_knobs_are_bounded_where_they_are_accepted():
    # each value below ran for a minute or more (or allocated gigabytes) and was accepted
    from petropath.local.dwa import DWAParams
    from petropath.local.simulate import SimParams

    with pytest.raises(InvalidParameter, match="dt_s"):
        DWAParams(dt_s=1e-300)  # raised from numpy inside a step
    with pytest.raises(InvalidParameter, match="roll-out points"):
        DWAParams(dt_s=0.005, horizon_s=10.0, v_samples=101, w_samples=201)  # 14 GB a period at 1e-3 s
    with pytest.raises(InvalidParameter, match="plan_extra_clearance_m"):
        SimParams(plan_extra_clearance_m=1e300)  # passed, then failed naming radius_m
    with pytest.raises(pp.InvalidRobot, match="min_turn_radius_m"):
        pp.Robot(min_turn_radius_m=1e-300)  # a ZeroDivisionError in the timing
    assert pp.Robot(min_turn_radius_m=1e-3).min_turn_radius_m == 1e-3
    for name, value in (("window_cells", 16), ("exact_cells", 1_000_000)):  # 15.7 s, 80 s
        with pytest.raises(InvalidParameter, match=name):
            pp.plan(pp.plant_map(1), (2, 2), (98, 98), "any_angle", **{name: value})


def test_adaptive_steps_count_their_clearance_map_in_the_time_limit():
    g = pp.GridMap(np.random.default_rng(0).random((3000, 3000)) < 0.01)  # its distance transform: ~1 s
    r = pp.plan(g, (1, 1), (2990, 2990), "astar", step_cells="adaptive", time_limit_s=0.01)
    assert r.status is pp.Status.TIMEOUT and "per-map tables" in r.reason


def test_rrt_smoothing_keeps_the_time_limit():
    g = pp.plant_map(0, width_m=40, height_m=40)
    kw = dict(time_limit_s=0.3, smooth=True, smooth_iterations=1_000_000, seed=1)
    pp.plan(g, *pp.plant_query(g), "rrt", **kw)  # compiled outside the clock
    t0 = time.perf_counter()
    r = pp.plan(g, *pp.plant_query(g), "rrt", **kw)
    assert time.perf_counter() - t0 < 1.5 and r.time_s < 1.0


def test_a_robot_slower_than_the_progress_rule_still_arrives():
    g = pp.plant_map(1)
    from petropath.local import SimParams

    r = simulate(g, (2, 2), (20, 20), robot=pp.Robot(max_speed_mps=0.01), params=SimParams(time_limit_s=None))
    assert r.status is Status.REACHED, r.reason  # "no progress for 6 s" before: 0.1 m in 6 s is 0.017 m/s


def test_path_clearance_needs_no_distance_transform_of_the_map():
    # the metrics took 7 s and 2 GB on a 64 M-cell map for one path; the ring search gives the
    # same doubles as the map's distance transform
    from petropath._metrics_kernels import min_clearance_cells, touched_cells

    rng = np.random.default_rng(21)
    for _ in range(300):
        h, w = (int(v) for v in rng.integers(1, 40, 2))
        grid = pp.GridMap(rng.random((h, w)) < rng.choice([0.0, 0.02, 0.2, 0.6]))
        pts = np.column_stack([rng.integers(-2, w + 2, 4), rng.integers(-2, h + 2, 4)]).astype(float)
        pts += (rng.random(pts.shape) - 0.5) * (rng.random() < 0.3)
        cells = touched_cells(pts)
        want = min(grid.clearance_cells[min(max(y, 0), h - 1), min(max(x, 0), w - 1)] for x, y in cells)
        assert min_clearance_cells(pts, grid.blocked) == want
    big = pp.GridMap(np.zeros((6000, 6000), bool))  # its transform: 36 M float64 and scipy's indices
    t0 = time.perf_counter()
    assert pp.metrics.min_clearance_m(big, np.array([[0, 0], [5999, 5999]])) == 1.0
    assert "clearance_cells" not in big.__dict__  # never computed
    assert time.perf_counter() - t0 < 2.0


def test_a_large_map_is_drawn_in_blocks_of_cells():
    from petropath.plotting import MAX_IMAGE_SIDE, plot_map

    b = np.zeros((5000, 3000), bool)
    b[:, 1234] = True  # a wall one cell thick stays visible
    ax = plot_map(pp.GridMap(b))
    img = ax.get_images()[0].get_array()
    assert max(img.shape[:2]) <= MAX_IMAGE_SIDE and img.dtype == np.uint8
    assert (img[:, :, 0] == 0).any(axis=0).sum() == 1


def test_cli_arguments_a_qa_pass_found(tmp_path):
    # a plant map narrower than the robot's edge band: an IndexError; 0.1 mm cells ran for minutes
    # before the resolution was checked; NaN passes click's ranges; FIFOs block writes and reads
    runner = CliRunner()
    for args in (["--resolution-m", "0.001", "--size-m", "0.1"], ["--resolution-m", "0.0001", "--size-m", "1"]):
        r = runner.invoke(cli, ["plan", "--plant", "0", *args])
        assert r.exit_code == 1 and r.output.startswith("Error: ") and len(r.output.strip().splitlines()) == 1, r.output
    for v in ("nan", "inf"):
        r = runner.invoke(cli, ["serve", "--max-body-mib", v, "--port", "0"])
        assert r.exit_code == 1 and "--max-body-mib" in r.output and "Traceback" not in r.output
    out = tmp_path / "out"
    out.mkdir()
    os.mkfifo(out / "result.json")
    r = runner.invoke(cli, ["plan", "--plant", "0", "--out", str(out)])
    assert r.exit_code == 1 and "not a regular file" in r.output
    os.mkfifo(tmp_path / "m.map")
    r = runner.invoke(cli, ["map", "generate", "--out", str(tmp_path / "m.map")])
    assert r.exit_code == 1 and "not a regular file" in r.output
    os.mkfifo(tmp_path / "spec.yaml")
    r = runner.invoke(cli, ["sweep", str(tmp_path / "spec.yaml"), "--out", str(tmp_path / "sw")])
    assert r.exit_code == 1 and "not a regular file" in r.output


def test_cli_arguments_a_qa_pass_found_second_part(tmp_path):
    runner = CliRunner()
    one_line = lambda r: r.exit_code == 1 and len(r.output.strip().splitlines()) == 1  # noqa: E731
    r = runner.invoke(cli, ["plan", "--plant", "0", "--out", ""])  # wrote nothing, silently
    assert one_line(r) and "--out: an empty value" in r.output
    r = runner.invoke(cli, ["plan", "--plant", "0", "--planner="])  # ran astar
    assert one_line(r) and "--planner: an empty value" in r.output
    twice = ["--robot", "radius_m=0.1", "--robot", "radius_m=0.2"]
    r = runner.invoke(cli, ["plan", "--plant", "0", "--trajectory", *twice])
    assert one_line(r) and "given twice" in r.output
    r = runner.invoke(cli, ["plan", "--map", str(DATA_DIR / "arena.map"), "--size-m", "50"])  # ignored before
    assert one_line(r) and "--size-m applies to --plant maps only" in r.output
    stops = ["--stop", "2", "2", "--stop", "50", "50"]
    r = runner.invoke(cli, ["route", "--plant", "0", *stops, "--out", str(tmp_path / "r")])
    assert r.exit_code == 0 and f"wrote {tmp_path / 'r' / 'route.json'}" in r.output
    # a simulation that runs out of time is not an arrival (it exited 0)
    short = ["--temporary", "0", "--time-limit-s", "0.5"]
    r = runner.invoke(cli, ["simulate", "--plant", "1", *short, "--out", str(tmp_path / "s")])
    assert r.exit_code == 4 and "timeout" in r.output


def test_a_simulation_refuses_a_start_where_the_robot_overlaps_an_obstacle():
    # it ran and ended "collided at t = 0.1 s" (the map's edge is an obstacle to the robot)
    g = pp.plant_map(0)
    with pytest.raises(pp.InvalidStart, match="overlaps an obstacle"):
        simulate(g, (0, 0), (98, 98))
    with pytest.raises(pp.InvalidStart, match="overlaps an obstacle") as e:
        check_start_clearance(g, (0, 0))
    assert e.value.field == "start"
    assert check_start_clearance(g, (10, 10)) > pp.Robot().radius_m


def test_the_cli_names_a_bad_simulation_start_before_placing_obstacles(tmp_path):
    # it printed "warning: placed 0 of 3 temporary obstacles" first: the placement ran on a start
    # the simulation then refused
    r = CliRunner().invoke(cli, ["simulate", "--plant", "2", "--start", "0", "0", "--out", str(tmp_path)])
    assert r.exit_code == 1 and "warning" not in r.output and "overlaps an obstacle" in r.output


def test_a_route_without_a_drivable_leg_draws_no_legend_warning(tmp_path):
    (tmp_path / "wall.map").write_text("type octile\nheight 3\nwidth 5\nmap\n..@..\n..@..\n..@..\n")
    stops = ["--stop", "0", "0", "--stop", "4", "2"]
    args = ["route", "--map", str(tmp_path / "wall.map"), *stops, "--out", str(tmp_path)]
    r = CliRunner().invoke(cli, args)
    assert r.exit_code == 2 and "warning" not in r.output.lower() and (tmp_path / "route.png").exists()


# --------------------------------------------------------------- wrong kinds at the public boundary


def test_route_flags_must_be_bools() -> None:
    g = pp.GridMap(np.zeros((10, 10), bool))
    stops = [(0, 0), (9, 9), (0, 9)]
    for name in ("optimize_order", "return_to_start"):
        for bad in ("no", 1, None):
            with pytest.raises(InvalidParameter, match=name) as e:
                pp.plan_route(g, stops, **{name: bad})
            assert e.value.field == name
    assert pp.plan_route(g, stops, optimize_order=np.bool_(False)).success


@pytest.mark.parametrize("cell", [{1: "a", 2: "b"}, b"\x01\x02", {1, 2}, "12", bytearray(b"\x01\x02")])
def test_a_cell_is_a_sequence_of_two_integers(cell: object) -> None:
    g = pp.GridMap(np.zeros((10, 10), bool))
    with pytest.raises(pp.InvalidStart, match="start must be a pair of integers"):
        pp.plan(g, cell, (9, 9))
    with pytest.raises(pp.InvalidGoal, match="goal must be a pair of integers"):
        pp.plan(g, (0, 0), cell)
    assert pp.plan(g, np.array([1, 2]), [9, 9]).start == (1, 2)


@pytest.mark.parametrize("stops", [{(0, 0): "a", (9, 9): "b"}, {(0, 0), (9, 9)}, "ab", b"ab", 7])
def test_route_stops_are_a_sequence(stops: object) -> None:
    g = pp.GridMap(np.zeros((10, 10), bool))
    with pytest.raises(InvalidQuery, match="stops must be an ordered collection"):
        pp.plan_route(g, stops)


def test_ordered_iterables_are_cells_and_stops() -> None:
    # the boundary checks refused what had worked: a pandas row as a cell, a generator of stops,
    # a generator as an origin (QA regression pass, session 25)
    class Row:  # iterable but not a Sequence, as a pandas Series
        def __init__(self, *values):
            self.values = values

        def __iter__(self):
            return iter(self.values)

    g = pp.GridMap(np.zeros((20, 20), bool))
    assert pp.plan(g, Row(np.int64(0), np.int64(0)), Row(9, 9)).status is pp.Status.SUCCESS
    assert g.world_to_cell(Row(0.5, 0.5)) == (0, 19)
    assert pp.plan(g, iter([0, 0]), (19, 19)).start == (0, 0)
    assert pp.plan_route(g, (s for s in [(0, 0), (5, 5)])).stops == ((0, 0), (5, 5))
    assert pp.GridMap(np.zeros((3, 3)), origin_m=(v for v in (1.0, 2.0))).origin_m == (1.0, 2.0)
    with pytest.raises(pp.InvalidStart):
        pp.plan(g, iter(range(10**9)), (1, 1))  # an endless-looking iterator is not a pair


def test_public_entry_points_refuse_a_missing_map() -> None:
    from petropath import anyangle

    g = pp.GridMap(np.zeros((10, 10), bool))
    calls = {
        "plant_query": lambda: pp.plant_query(None),
        "plan_route": lambda: pp.plan_route(None, [(0, 0), (1, 1)]),
        "corner_graph": lambda: anyangle.corner_graph(None),
        "solve_any_angle": lambda: anyangle.solve_any_angle(None, (0, 0), (1, 1), anyangle.AnyAngleParams()),
        "travel_matrix": lambda: missions.travel_matrix(None, [(0, 0)], pp.Robot()),
        "save_map": lambda: pp.save_map(None, "x.map"),
    }
    for name, call in calls.items():
        with pytest.raises(pp.InvalidMap, match="grid must be a GridMap") as e:
            call()
        assert e.value.field == "grid", name
    with pytest.raises(InvalidParameter, match="params must be an AnyAngleParams"):
        anyangle.solve_any_angle(g, (0, 0), (1, 1), None)
    with pytest.raises(InvalidParameter, match="max_cells"):
        anyangle.corner_graph(g, max_cells="many")


@pytest.mark.parametrize("path", [None, b"x.map", 3])
def test_save_map_path_must_be_a_file_name(path: object) -> None:
    g = pp.GridMap(np.zeros((3, 3), bool))
    with pytest.raises(InvalidParameter, match="path must be a file name") as e:
        pp.save_map(g, path)
    assert e.value.field == "path"


def test_mission_entry_points_refuse_wrong_kinds() -> None:
    from petropath.missions.model import Fleet, Mission, Sample, Station

    with pytest.raises(InvalidMission, match="path must be a file name"):
        missions.load(None)
    with pytest.raises(InvalidMission, match="mission must be a Mission"):
        missions.mission_problem(None)
    with pytest.raises(InvalidParameter, match="text must be a str"):
        missions.is_lilim(None)
    with pytest.raises(InvalidMission, match="problem must be a Problem"):
        missions.solve_exact(None)
    with pytest.raises(InvalidMission, match="problem must be a Problem"):
        missions.solve_ortools(None)
    g = pp.GridMap(np.zeros((10, 10), bool))
    with pytest.raises(pp.InvalidRobot, match="robot must be a Robot"):
        missions.travel_matrix(g, [(0, 0)], None)
    with pytest.raises(InvalidQuery, match="cells must be an ordered collection"):
        missions.travel_matrix(g, None, pp.Robot())
    with pytest.raises(InvalidQuery, match=r"cells\[1\]"):
        missions.travel_matrix(g, [(0, 0), (1.5, 2)], pp.Robot())

    fleet = Fleet(1, (0, 0), (0, 0), 2.0)
    station = Station("X", (5, 5))
    sample = Sample("A", (9, 9), ("X",))
    Mission("m", g, fleet, (station,), (sample,), 100.0)  # the valid one
    with pytest.raises(InvalidMission, match="stations must be a tuple of Station"):
        Mission("m", g, fleet, 3, (sample,), 100.0)
    with pytest.raises(InvalidMission, match="samples must be a tuple of Sample"):
        Mission("m", g, fleet, (station,), [sample, 1], 100.0)
    with pytest.raises(InvalidMission, match="grid must be a GridMap"):
        Mission("m", None, fleet, (station,), (sample,), 100.0)
    with pytest.raises(InvalidMission, match="shift_s must be a finite number"):
        Mission("m", g, fleet, (station,), (sample,), 10**400)
    with pytest.raises(InvalidMission, match="service_s"):
        Station("X", (5, 5), 10**400)
    with pytest.raises(InvalidMission, match="sample name must be a str"):
        Sample(True, True, True)
    with pytest.raises(InvalidMission, match="pickup"):
        Sample("A", np.array([]), np.array([]))
    with pytest.raises(InvalidMission, match="assays must be a tuple of str"):
        Sample("A", (1, 1), np.array([]))
    with pytest.raises(InvalidMission, match="station X: cell"):
        Station("X", {5: 5, 6: 6})
    with pytest.raises(InvalidMission, match="robots.start"):
        Fleet(1, None, (0, 0), 2.0)


def test_local_helpers_name_the_bad_argument() -> None:
    from petropath import local
    from petropath.local.dwa import DWAParams
    from petropath.local.scenario import TemporaryObstacle

    robot, params = pp.Robot(), DWAParams()
    g = pp.GridMap(np.zeros((10, 10), bool))
    cases = [
        ("angle", lambda: local.wrap_angle("x")),
        ("x", lambda: local.unicycle_arc(None, 0, 0, 1, 0, 1)),
        ("x", lambda: local.unicycle_arc("x", 0, 0, 1, 0, 1)),
        ("t", lambda: local.unicycle_arc(0, 0, 0, 1, 0, 10**400)),
        ("pose", lambda: local.pursuit_command(None, (1, 1), 0.5, robot)),
        ("carrot_m", lambda: local.pursuit_command((0, 0, 0), "x", 0.5, robot)),
        ("robot", lambda: local.pursuit_command((0, 0, 0), (1, 1), 0.5, None)),
        ("pose", lambda: local.dwa_step(None, (0, 0), None, (1, 1), np.zeros((0, 2)), robot, params)),
        ("pose", lambda: local.dwa_step("x", (0, 0), None, (1, 1), np.zeros((0, 2)), robot, params)),
        ("field", lambda: local.dwa_step((0, 0, 0), (0, 0), None, (1, 1), np.zeros((0, 2)), robot, params)),
        ("v", lambda: local.dynamic_window(None, 0.0, robot, params)),
        ("params", lambda: local.dynamic_window(0.0, 0.0, robot, None)),
        ("robot", lambda: local.planning_inflations(None, None)),
        ("extra_clearance_m", lambda: local.planning_inflations(robot, None)),
        ("obstacle", lambda: local.obstacle_mask(g, "x")),
        ("shape", lambda: TemporaryObstacle("hex", (1, 1), 1.0)),
        ("center", lambda: TemporaryObstacle("disc", None, 1.0)),
        ("path_m", lambda: local.place_moving_obstacles(g, 10**400)),
        ("waypoints_m", lambda: local.MovingObstacle(10**400, 1.0, 0.3)),
        ("t_s", lambda: local.mover_positions((), "x")),
    ]
    cases += [("movers", lambda m=m: local.mover_positions(m, 0.0)) for m in ("x", {}, True, (1.0, 2.0))]
    for field, call in cases:
        with pytest.raises(InvalidParameter) as e:
            call()
        assert e.value.field == field and field in str(e.value), (field, str(e.value))
    for call in (lambda: local.place_temporary_obstacles(0, 0, 0, 0), lambda: local.obstacle_mask(None, "x")):
        with pytest.raises(pp.InvalidMap, match="grid must be a GridMap"):
            call()
    mover = local.MovingObstacle([(0, 0), (1, 0)], 1.0, 0.3)
    assert local.mover_positions([mover], np.arange(3.0)).shape == (1, 3, 2)
    assert float(local.wrap_angle(4.0)) == pytest.approx(4.0 - 2 * np.pi)


def test_temporary_obstacles_too_small_to_draw_are_skipped() -> None:
    # a size that rounds to 0 m raised "size_m must be a number in (0, 1e6]" mid-placement (QA)
    from petropath.local import place_temporary_obstacles

    g = pp.GridMap(np.zeros((40, 40), bool))
    sc = place_temporary_obstacles(g, (2, 2), (37, 37), 3, seed=0, size_diameters=(0.0001, 0.0002))
    assert sc.obstacles == () or all(o.size_m > 0 for o in sc.obstacles)
