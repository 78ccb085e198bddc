"""The command line, through click's CliRunner."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from click.testing import CliRunner

import petropath as pp
from helpers import DATA_DIR
from petropath.cli import cli
from petropath.geometry import path_is_free
from petropath.trajectory import DEFAULT_PLANNER


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


def run_ok(runner, args):
    res = runner.invoke(cli, [str(a) for a in args])
    assert res.exit_code == 0, f"exit {res.exit_code}: {res.output}\n{res.exception!r}"
    return res


def test_plan_plant_writes_json_and_png(runner, tmp_path):
    out = tmp_path / "out"
    res = run_ok(runner, ["plan", "--plant", 0, "--out", out])
    assert "status" in res.output and "success" in res.output
    data = json.loads((out / "result.json").read_text())
    for key in (
        "status",
        "reason",
        "path",
        "path_m",
        "metrics",
        "length_m",
        "length_cells",
        "cost",
        "start",
        "goal",
        "planner",
        "params",
        "map",
        "expanded",
    ):
        assert key in data, key
    assert data["status"] == "success" and data["planner"] == "astar"
    assert data["start"] == [2, 2] and data["goal"] == [98, 98]
    path = np.array(data["path"])
    assert path[0].tolist() == [2, 2] and path[-1].tolist() == [98, 98]
    grid = pp.plant_map(0)
    assert path_is_free(grid.blocked, path)
    ref = pp.plan(grid, (2, 2), (98, 98), "astar")
    assert data["length_cells"] == pytest.approx(ref.length)
    assert data["length_m"] == pytest.approx(ref.length * 0.1)
    assert data["metrics"]["length_m"] == pytest.approx(data["length_m"])
    assert set(data["metrics"]) >= {"turns", "max_turn_deg", "min_clearance_m"}
    assert data["map"]["plant_seed"] == 0 and data["map"]["width"] == 100
    assert data["params"]["heuristic"] == "octile"
    np.testing.assert_allclose(data["path_m"], grid.cells_to_world(path))
    png = (out / "plan.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 1000


def test_plan_options_are_passed(runner, tmp_path):
    out = tmp_path / "o"
    run_ok(runner, ["plan", "--plant", 1, "--planner", "dijkstra", "--connectivity", 4, "--out", out, "--no-figure"])
    data = json.loads((out / "result.json").read_text())
    assert data["planner"] == "dijkstra" and data["params"]["connectivity"] == 4
    d = np.diff(np.array(data["path"]), axis=0)
    assert (np.abs(d).sum(axis=1) == 1).all()
    assert not (out / "plan.png").exists()


def test_plan_movingai_map_with_start_goal(runner, tmp_path, movingai_scen):
    s = movingai_scen("arena.map")[-1]
    out = tmp_path / "arena"
    run_ok(
        runner,
        [
            "plan",
            "--map",
            DATA_DIR / "arena.map",
            "--start",
            *s.start,
            "--goal",
            *s.goal,
            "--planner",
            "dijkstra",
            "--out",
            out,
            "--no-figure",
        ],
    )
    data = json.loads((out / "result.json").read_text())
    assert abs(data["cost"] - s.optimal_length) < 1e-3


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--start", 500, 500], "start (500, 500) is off the map"),
        (["--start", 2, 2, "--goal", -1, 3], "goal (-1, 3) is off the map"),
        (["--planner", "nope"], "unknown planner 'nope'"),
        (["--connectivity", 6], "connectivity"),
        (["--heuristic", "foo"], "foo"),
    ],
)
def test_plan_bad_input_one_line_error(runner, tmp_path, args, needle):
    res = runner.invoke(cli, ["plan", "--plant", "0", *map(str, args), "--out", str(tmp_path / "x")])
    assert res.exit_code != 0
    assert "Traceback" not in res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1, res.output
    assert lines[0].startswith("Error:") and needle in lines[0], lines[0]
    assert not (tmp_path / "x" / "result.json").exists()


def test_plan_blocked_start(runner, tmp_path):
    grid = pp.plant_map(0)
    y, x = np.argwhere(grid.blocked)[0]
    res = runner.invoke(cli, ["plan", "--plant", "0", "--start", str(x), str(y)])
    assert res.exit_code != 0
    assert res.output.strip().startswith("Error:") and "inside an obstacle" in res.output
    assert "\n" not in res.output.strip()


def test_plan_needs_one_map_source(runner, tmp_path):
    res = runner.invoke(cli, ["plan"])
    assert res.exit_code != 0 and "exactly one of --map" in res.output
    res = runner.invoke(cli, ["plan", "--plant", "0", "--map", str(DATA_DIR / "arena.map")])
    assert res.exit_code != 0 and "exactly one of --map" in res.output


def test_plan_bad_map_file(runner, tmp_path):
    bad = tmp_path / "bad.map"
    bad.write_text("type octile\nheight 3\nwidth 3\nmap\n...\n")
    res = runner.invoke(cli, ["plan", "--map", str(bad)])
    assert res.exit_code != 0
    assert res.output.startswith("Error:") and "truncated" in res.output and "Traceback" not in res.output


def test_plan_no_path_exit_code(runner, tmp_path):
    b = np.zeros((10, 10), bool)
    b[7:, 7] = True
    b[7, 7:] = True
    p = tmp_path / "walled.npy"
    np.save(p, b)
    out = tmp_path / "o"
    res = runner.invoke(cli, ["plan", "--map", str(p), "--start", "0", "0", "--goal", "9", "9", "--out", str(out)])
    assert res.exit_code == 2
    data = json.loads((out / "result.json").read_text())
    assert data["status"] == "no_path" and data["path"] == []
    assert data["length_m"] is None  # inf is written as null (valid JSON)
    assert data["metrics"]["min_clearance_m"] is None  # and so is NaN
    text = (out / "result.json").read_text()
    assert "NaN" not in text and "Infinity" not in text


@pytest.mark.parametrize("suffix", [".map", ".yaml", ".npy", ".png"])
def test_map_generate_then_plan(runner, tmp_path, suffix):
    dst = tmp_path / f"plant{suffix}"
    res = run_ok(runner, ["map", "generate", "--seed", 3, "--out", dst])
    assert dst.exists() and "100x100" in res.output
    loaded = pp.load_map(dst)
    np.testing.assert_array_equal(loaded.blocked, pp.plant_map(3).blocked)
    if suffix == ".yaml":
        assert loaded.resolution_m == pytest.approx(0.1)
        assert (tmp_path / "plant.pgm").exists()
    out = tmp_path / "o"
    run_ok(runner, ["plan", "--map", dst, "--out", out, "--no-figure"])
    data = json.loads((out / "result.json").read_text())
    assert data["status"] == "success"
    assert data["start"] == [2, 2] and data["goal"] == [98, 98]
    res_m = 0.1 if suffix == ".yaml" else 1.0
    assert data["length_m"] == pytest.approx(data["length_cells"] * res_m)


def test_map_generate_options(runner, tmp_path):
    dst = tmp_path / "big.npy"
    run_ok(runner, ["map", "generate", "--seed", 2, "--size-m", 20, "--equipment", 3, "--hazards", 0, "--out", dst])
    g = pp.load_map(dst)
    assert g.shape == (200, 200)
    np.testing.assert_array_equal(
        g.blocked, pp.plant_map(2, width_m=20, height_m=20, n_equipment=3, n_hazards=0).blocked
    )


def test_map_generate_bad_args(runner, tmp_path):
    res = runner.invoke(cli, ["map", "generate", "--seed", "-1", "--out", str(tmp_path / "a.map")])
    assert res.exit_code != 0 and res.output.startswith("Error:") and "seed" in res.output
    res = runner.invoke(cli, ["map", "generate", "--out", str(tmp_path / "a.txt")])
    assert res.exit_code != 0 and "cannot write" in res.output and "Traceback" not in res.output


def test_map_convert_with_inflation(runner, tmp_path):
    src = DATA_DIR / "arena.map"
    dst = tmp_path / "arena.yaml"
    res = run_ok(runner, ["map", "convert", src, dst, "--resolution-m", 0.5, "--inflate-m", 1.0])
    assert "49x49" in res.output
    got = pp.load_map(dst)
    original = pp.load_map(src, resolution_m=0.5)
    expected = original.inflate(1.0)
    np.testing.assert_array_equal(got.blocked, expected.blocked)
    assert got.resolution_m == pytest.approx(0.5)
    assert got.blocked.sum() > original.blocked.sum()
    # plain conversion keeps the obstacles
    run_ok(runner, ["map", "convert", src, tmp_path / "arena.npy"])
    np.testing.assert_array_equal(pp.load_map(tmp_path / "arena.npy").blocked, original.blocked)


def test_map_info(runner):
    res = run_ok(runner, ["map", "info", DATA_DIR / "Berlin_0_256.map"])
    assert "256x256" in res.output


def test_planners_lists_names(runner):
    res = run_ok(runner, ["planners"])
    names = [ln.split(":")[0] for ln in res.output.splitlines() if ln and not ln.startswith(" ")]
    assert "astar" in names and "dijkstra" in names and "theta_star" in names
    assert "--heuristic" in res.output and "--connectivity" in res.output


def test_version(runner):
    res = run_ok(runner, ["--version"])
    assert pp.__version__ in res.output


def test_plan_start_equals_goal(runner, tmp_path):
    out = tmp_path / "o"
    run_ok(runner, ["plan", "--plant", 0, "--start", 5, 5, "--goal", 5, 5, "--out", out, "--no-figure"])
    data = json.loads((out / "result.json").read_text())
    assert data["status"] == "success"
    assert data["length_cells"] == 0 and data["path"] == [[5, 5]]
    assert data["metrics"]["turns"] == 0


def test_route_command_visits_every_stop(runner, tmp_path):
    out = tmp_path / "route"
    stops = [(2, 2), (90, 10), (10, 90), (98, 98)]
    args = ["route", "--plant", 2, "--optimize-order", "--max-turn-deg", 45, "--out", out]
    for x, y in stops:
        args += ["--stop", x, y]
    res = run_ok(runner, args)
    assert "success" in res.output
    data = json.loads((out / "route.json").read_text())
    assert data["status"] == "success" and sorted(data["order"]) == [0, 1, 2, 3] and data["order"][0] == 0
    g = pp.plant_map(2)
    path = np.array(data["path"])
    assert path_is_free(g.blocked, path)
    visited = {tuple(p) for p in path.tolist()}
    assert all(tuple(s) in visited for s in stops)
    # every parameter the legs used, the automatic heuristic resolved
    assert data["params"]["max_turn_deg"] == 45 and data["params"]["heuristic"] == "grid_distance"
    assert [leg["status"] for leg in data["legs"]] == ["success"] * 3
    assert (out / "route.png").stat().st_size > 5000


def test_route_command_bad_stop_is_one_line_error(runner):
    res = runner.invoke(cli, ["route", "--plant", "2", "--stop", "2", "2", "--stop", "500", "5"])
    assert res.exit_code != 0
    assert res.output.startswith("Error:") and "stop 1" in res.output and "Traceback" not in res.output


def test_experiments_command_quick_subset(runner, tmp_path):
    out = tmp_path / "exp"
    docs = tmp_path / "docs"
    res = run_ok(
        runner,
        # "--only" twice: once ran (and counted) every trial twice
        ["experiments", "--quick", "--only", "corner", "--only", "corner", "--no-simulation", "--jobs", 1]
        + ["--out", out, "--docs", docs],
    )
    assert "corner constraint gives shorter paths" in res.output
    meta = json.loads((out / "run.json").read_text())
    assert meta["config"]["experiments"] == ["corner"] and meta["config"]["simulate"] is False
    text = (docs / "experiments.md").read_text()
    assert "petropath experiments --quick --only corner" in text and "## Verdicts" in text
    assert (docs / "figures" / "fig6_corner_paths.png").exists()


def test_plan_trajectory_writes_csv_png_and_metrics(runner, tmp_path):
    out = tmp_path / "traj"
    res = run_ok(
        runner,
        ["plan", "--plant", 2, "--size-m", 8, "--trajectory", "--robot", "max_speed_mps=0.8", "--out", out],
    )
    assert "corners rounded" in res.output and "smoothed" in res.output
    data = json.loads((out / "result.json").read_text())
    traj = data["trajectory"]
    assert data["planner"] == DEFAULT_PLANNER and traj["status"] == "success"
    assert traj["robot"]["max_speed_mps"] == 0.8 and traj["min_clearance_m"] >= 0.15
    rows = (out / "trajectory.csv").read_text().splitlines()
    assert rows[0] == "t_s,x_m,y_m,heading_rad,speed_mps,curvature_1pm"
    table = np.array([[float(v) for v in r.split(",")] for r in rows[1:]])
    assert len(table) == traj["samples"]
    assert table[-1, 0] == pytest.approx(traj["travel_time_s"], abs=1e-5)
    assert table[0, 4] == 0.0 and table[-1, 4] == 0.0 and table[:, 4].max() <= 0.8 + 1e-6
    # the same trajectory from the library
    grid = pp.plant_map(2, width_m=8, height_m=8)
    want = pp.plan_trajectory(grid, *pp.plant_query(grid), robot=pp.Robot(max_speed_mps=0.8))
    assert traj["travel_time_s"] == pytest.approx(want.travel_time_s, rel=1e-9)
    for name in ("plan.png", "trajectory.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--robot", "wheels=3"], "FIELD=VALUE"),
        (["--robot", "radius_m=big"], "must be a number"),
        (["--robot", "radius_m=-1"], "radius_m"),
        (["--robot", "radius_m=none"], "radius_m must be a number"),
    ],
)
def test_plan_trajectory_bad_robot_one_line_error(runner, args, needle):
    res = runner.invoke(cli, ["plan", "--plant", "0", "--size-m", "5", "--trajectory", *args])
    assert res.exit_code == 1 and needle in res.output and "Traceback" not in res.output


def test_plan_trajectory_too_wide_a_robot_is_a_status(runner):
    res = runner.invoke(cli, ["plan", "--plant", "0", "--size-m", "5", "--trajectory", "--robot", "radius_m=3"])
    assert res.exit_code == 2 and "no_path" in res.output and "within" in res.output


def test_a_generator_warning_is_one_line_on_stderr(tmp_path):
    dst = tmp_path / "crowded.yaml"  # keeps everything: no LossyFormatWarning line besides
    code = "from petropath.cli import main; main()"
    args = ["map", "generate", "--seed", "1", "--equipment", "1500", "--out", str(dst)]
    res = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0 and dst.exists()
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("warning: plant map 1: placed"), res.stderr


def test_a_cost_map_written_as_npy_reads_back(runner, tmp_path):
    dst = tmp_path / "zones.npy"
    run_ok(runner, ["map", "generate", "--seed", 0, "--size-m", 5, "--caution-zones", 2, "--out", dst])
    info = run_ok(runner, ["map", "info", dst]).output
    assert "cost multipliers" in info and "100.0% blocked" not in info
    run_ok(runner, ["plan", "--map", dst, "--no-figure"])
    run_ok(runner, ["map", "convert", dst, tmp_path / "zones.yaml"])
    assert pp.load_map(tmp_path / "zones.yaml").has_cost


def test_usage_errors_are_one_line_with_exit_code_1(runner):
    # exit code 2 means "a valid query without a path"; click's own usage errors used it too
    bad = (["plan", "--start", "1.5", "2"], ["plan", "--plant", "x"], ["map", "generate", "--caution-zones", "-1"])
    for args in bad:
        res = runner.invoke(cli, args)
        assert res.exit_code == 1 and res.output.startswith("Error:") and res.output.count("\n") == 1, res.output
    res = runner.invoke(cli, ["map"])  # a group without its command still shows its help
    assert "Commands:" in res.output


def test_a_trajectory_refused_before_planning_still_writes_its_record(runner, tmp_path):
    out = tmp_path / "o"
    res = runner.invoke(
        cli, ["plan", "--plant", 1, "--size-m", 5, "--trajectory", "--robot", "radius_m=2", "--out", out, "--no-figure"]
    )
    assert res.exit_code == 2 and "within" in res.output
    record = json.loads((out / "result.json").read_text())
    assert record["trajectory"]["status"] == "no_path" and record["trajectory"]["robot"]["radius_m"] == 2


def test_the_robot_option_times_a_plain_plan_and_a_lone_heading_is_refused(runner):
    base = run_ok(runner, ["plan", "--plant", 1, "--size-m", 5, "--no-figure"]).output
    slow = run_ok(runner, ["plan", "--plant", 1, "--size-m", 5, "--no-figure", "--robot", "max_speed_mps=0.1"]).output

    def travel(text):
        return float(next(line for line in text.splitlines() if line.startswith("travel time")).split()[2])

    assert travel(slow) > 2 * travel(base)
    res = runner.invoke(cli, ["plan", "--plant", 1, "--size-m", 5, "--no-figure", "--start-heading", "1.0"])
    assert res.exit_code == 1 and "--start-heading needs --trajectory" in res.output
