"""The quick experiment run (what CI runs): every table has its rows, every path is free,
and every reported number is recomputed from the path, not copied from the planner."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

import petropath as pp
from petropath.experiments import EXPERIMENTS, RunConfig, run_experiments
from petropath.experiments.spec import MapSpec
from petropath.geometry import path_is_free
from petropath.maps.plant import plant_query
from petropath.metrics import path_length, turn_angles_deg
from petropath.motion import travel_time_s


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("experiments")
    return run_experiments(out, RunConfig.quick(), jobs=1)


def test_every_trial_has_a_record_and_every_table_its_rows(quick_run):
    cfg = RunConfig.quick()
    records = quick_run["records"]
    n_maps = len(cfg.paper_seeds) + len(cfg.extra_seeds) + len(cfg.large_seeds)
    assert len(records) == sum(len(v) for _, _, v in EXPERIMENTS.values()) * n_maps
    md = quick_run["tables_md"]
    for exp, (title, _, variants) in EXPERIMENTS.items():
        section = md.split(f"## {title}", 1)[1].split("\n## ", 1)[0]
        for seed in cfg.paper_seeds:
            assert f"| plant-{seed} |" in section, (exp, seed)
        for v in variants:
            assert v.label in section, (exp, v.key)
    verdicts = md.split("## Verdicts", 1)[1]
    assert verdicts.count("\n| ") >= 12
    assert all(word in verdicts for word in ("confirmed", "refuted"))
    # one timed run per trial: the table says its time verdicts can differ between runs
    assert "median of 1 timed run(s) per trial" in verdicts


def test_paths_are_collision_free_and_numbers_recomputed(quick_run):
    for r in quick_run["records"]:
        grid = MapSpec(r["map_seed"], r["map_size_m"]).build()
        start, goal = plant_query(grid)
        assert r["status"] == "success", r
        path = np.asarray(r["path"], dtype=float)
        assert tuple(path[0]) == pytest.approx(start) and tuple(path[-1]) == pytest.approx(goal)
        assert path_is_free(grid.blocked, path), (r["experiment"], r["variant"], r["map"])
        # recomputed here, independently of the record's own bookkeeping
        length_m = path_length(path) * grid.resolution_m
        assert r["length_m"] == pytest.approx(length_m, rel=1e-12)
        assert r["turns"] == len(turn_angles_deg(path))
        assert r["travel_time_s"] == pytest.approx(travel_time_s(path, resolution_m=grid.resolution_m), rel=1e-12)
        # the smoothed route is never slower than stopping at every corner, nor faster than
        # driving the straight line from start to goal at full speed
        assert r["trajectory_travel_time_s"] <= r["travel_time_s"] + 1e-9
        crow_m = math.dist(start, goal) * grid.resolution_m
        assert r["trajectory_travel_time_s"] > crow_m / pp.Robot().max_speed_mps
        assert r["efficiency_m_per_s"] == pytest.approx(length_m / r["time_s"])
        if r["options"].get("max_turn_deg") == 45 or r["planner"] == "improved_astar":
            assert max(turn_angles_deg(path), default=0.0) <= 45 + 1e-6
        if r["planner"] in ("astar", "dijkstra") and not r["options"].get("turn_penalty"):
            assert r["cost_reported"] == pytest.approx(path_length(path), rel=1e-9)


def test_files_written(quick_run):
    out = quick_run["out"]
    meta = json.loads((out / "run.json").read_text())
    assert meta["config"]["paper_seeds"] == list(RunConfig.quick().paper_seeds)
    assert meta["versions"]["numba"] and meta["machine"]["cpus"] >= 1
    with open(out / "records.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(quick_run["records"])
    assert {"experiment", "variant", "map_seed", "time_s", "length_m"} <= set(rows[0])
    lines = (out / "records.jsonl").read_text().splitlines()
    assert len(lines) == len(rows) and "path" in json.loads(lines[0])
    for fig in meta["figures"]:
        assert (out / fig).stat().st_size > 5000
    assert (out / "tables.md").read_text() == quick_run["tables_md"]


def test_parallel_run_gives_the_same_paths(quick_run, tmp_path):
    cfg = RunConfig(
        paper_seeds=(1,), extra_seeds=(), large_seeds=(), repeats=1, experiments=("corner",), simulate=False
    )
    par = run_experiments(tmp_path, cfg, jobs=2)["records"]
    serial = {(r["experiment"], r["variant"], r["map"]): r for r in quick_run["records"]}
    for r in par:
        twin = serial[(r["experiment"], r["variant"], r["map"])]
        assert r["path"] == twin["path"] and math.isclose(r["length_m"], twin["length_m"])


def test_local_planning_run_of_fig12(quick_run):
    sim = quick_run["meta"]["simulation"]
    assert sim["temporary_obstacles"] == 1 == len(sim["obstacles"])
    # the record replays: its seed places the same obstacle on the same map
    from petropath.local import place_temporary_obstacles

    grid = pp.plant_map(sim["seed"])
    again = place_temporary_obstacles(grid, *pp.plant_query(grid), 1, seed=sim["seed"], planner=sim["global_planner"])
    assert [o.as_dict() for o in again.obstacles] == sim["obstacles"]
    assert sim["collided"] is False and sim["min_clearance_m"] >= sim["robot_radius_m"]
    assert sim["status"] == "reached" and sim["replans"] >= 1
    assert "## Local planning (Fig. 12)" in quick_run["tables_md"]
    assert any(f.endswith("fig12_local_planning.png") for f in quick_run["meta"]["figures"])


def test_a_failed_trial_has_no_turns_and_no_times():
    # a path that does not exist said 0 turns, and its trajectory time was None where every other
    # missing float is NaN (null in the stored records)
    from petropath.experiments.runner import run_trials
    from petropath.experiments.spec import Trial, Variant

    trial = Trial(0, "corner", Variant("x", "x", "astar", (("max_expansions", 5),)), MapSpec(1, 10.0), 1, seed=1)
    (rec,) = run_trials([trial])
    assert rec["status"] == "expansion_limit" and rec["turns"] is None
    for k in ("length_m", "travel_time_s", "trajectory_travel_time_s", "max_turn_deg", "total_turn_deg"):
        assert math.isnan(rec[k]), k
