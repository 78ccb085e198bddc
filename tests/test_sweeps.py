"""Sweeps: the record store, resuming, spec validation (and fuzzing), the example spec, the CLI."""

from __future__ import annotations

import collections
import contextlib
import hashlib
import json
import math
import os
import sys
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
import yaml
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

import petropath as pp
from helpers import dijkstra_from, optimal_tol, polyline_length
from petropath.cli import cli
from petropath.errors import PlanningError, RecordStoreError, SweepSpecError
from petropath.maps.limits import ENV_MAX_CELLS
from petropath.sweeps import LocalExecutor, RecordStore, run_tasks, trial_id
from petropath.sweeps.spec import load_sweep_spec, parse_sweep_spec

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "sweep.yaml"
DATA = Path(__file__).parent / "data" / "movingai"


def _square(i: int) -> dict:
    return {"value": i * i}


def _lines(path: Path) -> list[dict]:
    return [json.loads(x) for x in path.read_text().splitlines()]


# ---------------------------------------------------------------- the record store
def test_trial_id_is_stable_and_order_free():
    a = trial_id({"planner": "astar", "options": {"x": 1, "y": 2.0}, "start": [1, 2]})
    b = trial_id({"start": [1, 2], "options": {"y": 2.0, "x": 1}, "planner": "astar"})
    assert a == b and len(a) == 16
    assert trial_id({"planner": "astar", "options": {"x": 2}}) != trial_id({"planner": "astar", "options": {"x": 1}})


def test_store_dedupes_and_survives_a_torn_last_line(tmp_path):
    path = tmp_path / "r.jsonl"
    with RecordStore(path) as s:
        assert s.add({"trial_id": "a", "v": 1}) and s.add({"trial_id": "b", "v": float("nan")})
        assert not s.add({"trial_id": "a", "v": 99})  # a second copy is never written
    with open(path, "a") as f:
        f.write('{"trial_id": "c", "v"')  # killed mid-write
    s = RecordStore(path, resume=True)
    assert s.torn_bytes > 0 and sorted(s.records) == ["a", "b"] and s.records["b"]["v"] is None
    assert s.add({"trial_id": "c", "v": 3})
    s.close()
    assert [r["trial_id"] for r in _lines(path)] == ["a", "b", "c"]
    assert _lines(path)[0]["v"] == 1


def test_store_refuses_a_corrupt_middle_line_and_starts_afresh_without_resume(tmp_path):
    path = tmp_path / "r.jsonl"
    path.write_text('{"trial_id": "a"}\nnot json\n{"trial_id": "b"}\n')
    with pytest.raises(RecordStoreError, match="line 2"):
        RecordStore(path, resume=True)
    path.write_text('{"no_id": 1}\n')
    with pytest.raises(RecordStoreError, match="trial_id"):
        RecordStore(path, resume=True)
    RecordStore(path).close()  # without resume the store starts empty
    assert path.read_text() == ""


class _Interrupt(Exception):
    pass


@pytest.mark.parametrize("jobs", [1, 2])
def test_resume_runs_every_trial_exactly_once(tmp_path, jobs):
    tasks = [(f"t{i:02d}", i) for i in range(20)] + [("t03", 3)]  # a repeated id runs once
    path = tmp_path / "records.jsonl"
    k = 7

    def stop_after_k(record):
        if len(store) >= k:
            raise _Interrupt

    with LocalExecutor(jobs) as ex:
        store = RecordStore(path)
        with pytest.raises(_Interrupt):
            run_tasks(tasks, _square, executor=ex, store=store, on_record=stop_after_k)
        store.close()
        assert len(_lines(path)) == k
        with open(path, "a") as f:
            f.write('{"trial_id": "t19", "val')  # and the interruption tore a line
        with RecordStore(path, resume=True) as store:
            ran = run_tasks(tasks, _square, executor=ex, store=store)
    assert ran == 20 - k
    lines = _lines(path)
    counts = collections.Counter(r["trial_id"] for r in lines)
    assert sorted(counts) == [f"t{i:02d}" for i in range(20)] and set(counts.values()) == {1}
    assert all(r["value"] == int(r["trial_id"][1:]) ** 2 for r in lines)


def test_experiments_resume_in_a_folder_without_rerunning(tmp_path):
    from petropath.experiments.runner import run_trials
    from petropath.experiments.spec import RunConfig, paper_trials

    cfg = RunConfig(paper_seeds=(1,), extra_seeds=(), large_seeds=(), repeats=1, experiments=("corner",))
    trials = paper_trials(cfg)
    path = tmp_path / "records.jsonl"
    with RecordStore(path) as store:
        full = run_trials(trials, store=store)
    kept = path.read_text().splitlines()[:2]
    path.write_text("\n".join(kept) + "\n")
    with RecordStore(path, resume=True) as store:
        again = run_trials(trials, store=store)
    strip = [{k: v for k, v in r.items() if k not in ("time_s", "time_runs_s", "efficiency_m_per_s")} for r in full]
    assert strip == [
        {k: v for k, v in r.items() if k not in ("time_s", "time_runs_s", "efficiency_m_per_s")} for r in again
    ]
    assert len(_lines(path)) == len(trials)
    # kept records were not recomputed: their timings are the stored ones
    assert [json.loads(x)["time_s"] for x in kept] == [r["time_s"] for r in again[:2]]
    other = paper_trials(
        RunConfig(paper_seeds=(2,), extra_seeds=(), large_seeds=(), repeats=1, experiments=("corner",))
    )
    with RecordStore(path, resume=True) as store, pytest.raises(RecordStoreError, match="same options"):
        run_trials(other, store=store)


# ---------------------------------------------------------------- spec validation
def _spec(**over):
    base = {"planners": [{"planner": "astar"}], "maps": [{"plant": {"seeds": [0]}}]}
    base.update(over)
    return base


@pytest.mark.parametrize(
    ("spec", "field"),
    [
        ([1, 2], "spec"),
        (_spec(bogus=1), "spec: unknown key 'bogus'"),
        ({"maps": [{"plant": {"seeds": [0]}}]}, "missing key 'planners'"),
        (_spec(planners=[{"planner": "nope"}]), r"planners\[0\].planner: unknown planner"),
        (_spec(planners=[{"planner": "astar", "options": {"heuristic_weight": -1}}]), r"planners\[0\].options"),
        (_spec(planners=[{"planner": "astar", "options": {"colour": 1}}]), r"planners\[0\].options: unknown key"),
        (_spec(planners=[{"planner": "astar", "grid": {"step_cells": 2}}]), r"planners\[0\].grid.step_cells"),
        (_spec(planners=[{"planner": "astar", "grid": {"step_cells": [1, 99]}}]), r"planners\[0\].grid"),
        (_spec(planners=[{"planner": "astar", "options": {"heuristic": [1]}}]), r"options.heuristic"),
        (_spec(maps=[{"plant": {"seeds": [0, "x"]}}]), r"maps\[0\].plant.seeds\[1\]"),
        (_spec(maps=[{"plant": {"seeds": {"start": 5, "stop": 2}}}]), r"maps\[0\].plant.seeds"),
        (_spec(maps=[{"plant": {"seeds": [0], "size_m": 1e9}}]), r"maps\[0\].plant.size_m"),
        (_spec(maps=[{"plant": {"seeds": [0], "size_m": 1e5}}]), r"maps\[0\].plant: .*exceeds the limit"),
        (_spec(maps=[{"plant": {"seeds": [0], "size_m": 0.2}}]), r"maps\[0\].plant"),
        (_spec(maps=[{"plant": {"seeds": [0]}, "movingai": "a.map"}]), r"maps\[0\]: expected a mapping with exactly"),
        (_spec(maps=[{"movingai": "x.png"}]), r"maps\[0\].movingai"),
        (_spec(maps=[{"movingai": str(DATA / "arena.map")}]), r"maps\[0\].queries"),
        (_spec(queries=["sideways"]), r"queries\[0\]"),
        (_spec(queries=[{"random": 0}]), r"queries\[0\].random"),
        (_spec(queries=[{"random": {"count": 3, "connected": "yes"}}]), r"queries\[0\].random.connected"),
        (_spec(queries=[{"scen": {"limit": 2}}]), r"queries\[0\].scen.file"),
        (_spec(queries=[{"scen": {"file": str(DATA / "arena.map.scen")}}]), r"queries\[0\].scen: arena.map.scen line"),
        (_spec(seed=-1), "seed"),
        (_spec(repeats=0), "repeats"),
        (
            _spec(planners=[{"planner": "astar", "grid": {"step_cells": [1, 2] * 10, "connectivity": [8] * 20}}]),
            None,
        ),  # valid: 400 variants
    ],
)
def test_bad_specs_name_the_field(spec, field):
    if field is None:
        assert len(parse_sweep_spec(spec).variants) == 400
        return
    with pytest.raises(SweepSpecError, match=field):
        parse_sweep_spec(spec)


def test_trial_budget_is_checked_before_expanding():
    spec = _spec(
        planners=[{"planner": "astar", "grid": {"step_cells": [1, 2], "connectivity": [4, 8]}}],
        queries=[{"random": 100_000}],
    )
    with pytest.raises(SweepSpecError, match="exceed 1000 trials"):
        parse_sweep_spec(spec, max_trials=1000)
    huge = _spec(
        planners=[
            {
                "planner": "astar",
                "grid": {k: [1, 2, 3, 4] for k in ("step_cells", "max_step_cells", "heuristic_weight")},
            }
        ]
    )
    with pytest.raises(SweepSpecError, match="more than 50 variants"):
        parse_sweep_spec(huge, max_trials=50)


def test_random_queries_are_seeded_free_and_connected():
    spec = parse_sweep_spec(_spec(seed=11, maps=[{"plant": {"seeds": [4]}}], queries=[{"random": 30}]))
    again = parse_sweep_spec(_spec(seed=11, maps=[{"plant": {"seeds": [4]}}], queries=[{"random": 30}]))
    other = parse_sweep_spec(_spec(seed=12, maps=[{"plant": {"seeds": [4]}}], queries=[{"random": 30}]))
    qs = spec.maps[0].queries
    assert qs == again.maps[0].queries and qs != other.maps[0].queries
    grid = pp.plant_map(4)
    for q in qs:
        assert grid.is_free(q.start) and grid.is_free(q.goal) and q.seed == 11
        assert pp.plan(grid, q.start, q.goal, "dijkstra").success  # connected: always solvable


# ---------------------------------------------------------------- fuzzing: only PlanningError, whatever the structure
_scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(2**70), 2**70),
    st.floats(allow_nan=True),
    st.text(max_size=12),
    st.sampled_from(["astar", "rrt", "jps", "corner", "plant", "seeds", "random", "scen", "grid", "options"]),
)
_keys = st.sampled_from(
    [
        "planners",
        "maps",
        "queries",
        "planner",
        "options",
        "grid",
        "plant",
        "seeds",
        "size_m",
        "resolution_m",
        "movingai",
        "file",
        "random",
        "count",
        "connected",
        "scen",
        "limit",
        "first",
        "start",
        "stop",
        "seed",
        "repeats",
        "name",
        "label",
        "corner",
        "step_cells",
    ]
)
_values = st.recursive(
    _scalars,
    lambda c: st.lists(c, max_size=4) | st.dictionaries(_keys | st.text(max_size=4), c, max_size=5),
    max_leaves=25,
)


@settings(max_examples=200, deadline=None)
@given(_values)
def test_any_structure_raises_only_planning_errors(data):
    # mutated spec *files* are fuzzed with the other loaders (petropath.fuzzing, target sweep_spec)
    old = os.environ.get(ENV_MAX_CELLS)
    os.environ[ENV_MAX_CELLS] = "1000000"  # a plant of up to 1000 x 1000 cells may be asked for
    try:
        with contextlib.suppress(PlanningError):
            parse_sweep_spec(data, base_dir=DATA, max_trials=5000)
    finally:
        if old is None:
            del os.environ[ENV_MAX_CELLS]
        else:
            os.environ[ENV_MAX_CELLS] = old


# ---------------------------------------------------------------- the example spec, end to end
def test_example_spec_runs_and_its_exact_paths_match_dijkstra(tmp_path):
    spec = load_sweep_spec(EXAMPLE)
    res = CliRunner().invoke(cli, ["sweep", str(EXAMPLE), "--out", str(tmp_path), "--jobs", "1", "--no-progress"])
    assert res.exit_code == 0, res.output
    assert f"{spec.n_trials} trials" in res.output
    table = pq.read_table(tmp_path / "records.parquet").to_pylist()
    with open(tmp_path / "records.csv") as f:
        assert sum(1 for _ in f) == spec.n_trials + 1
    jsonl = {r["trial_id"]: r for r in _lines(tmp_path / "records.jsonl")}
    assert len(table) == len(jsonl) == spec.n_trials and {r["trial_id"] for r in table} == set(jsonl)
    meta = json.loads((tmp_path / "run.json").read_text())
    assert meta["seed"] == 7 and meta["executor"]["kind"] == "serial"
    grids = {}
    oracle: dict = {}
    checked = 0
    for row in table:
        r = jsonl[row["trial_id"]]
        key = (r["map_kind"], r["map_seed"], r["map_file"])
        if key not in grids:
            grids[key] = pp.plant_map(r["map_seed"]) if r["map_kind"] == "plant" else pp.load_map(r["map_file"])
        grid = grids[key]
        start, goal = (r["start_x"], r["start_y"]), (r["goal_x"], r["goal_y"])
        if r["planner"] == "rrt_connect":
            assert r["planner_seed"] == 7 and row["opt_seed"] == 7  # the sweep's seed, recorded
        if r["status"] != "success":
            continue
        path = np.array(r["path"])
        assert tuple(path[0]) == start and tuple(path[-1]) == goal
        assert math.isclose(r["length_cells"], polyline_length(path), rel_tol=1e-9)
        if (r["planner"], r["options"].get("max_turn_deg")) in (("astar", None), ("jps", None)):
            o = (key, start)
            if o not in oracle:
                oracle[o] = dijkstra_from(grid.blocked, start)
            assert math.isclose(r["length_cells"], oracle[o][goal], rel_tol=1e-9)
            if r["scen_optimal_length"] is not None:
                assert abs(r["length_cells"] - r["scen_optimal_length"]) <= optimal_tol(r["scen_optimal_length"])
            checked += 1
    assert checked >= 40
    # a second run into the same folder must be asked for explicitly
    res = CliRunner().invoke(cli, ["sweep", str(EXAMPLE), "--out", str(tmp_path), "--jobs", "1"])
    assert res.exit_code != 0 and "--resume" in res.output


def test_sweep_cli_resume_after_an_interruption(tmp_path):
    spec_path = tmp_path / "s.yaml"
    spec_path.write_text(
        yaml.safe_dump(
            {
                "seed": 1,
                "planners": [{"planner": "astar"}, {"planner": "theta_star"}],
                "maps": [{"plant": {"seeds": [0, 1]}, "queries": ["corner", {"random": 3}]}],
            }
        )
    )
    out = tmp_path / "out"
    args = ["sweep", str(spec_path), "--out", str(out), "--jobs", "1", "--no-progress"]
    assert CliRunner().invoke(cli, args).exit_code == 0
    full = {r["trial_id"]: r for r in _lines(out / "records.jsonl")}
    lines = (out / "records.jsonl").read_text().splitlines()
    (out / "records.jsonl").write_text("\n".join(lines[:5]) + "\n" + lines[5][:20])  # killed while writing line 6
    res = CliRunner().invoke(cli, [*args, "--resume"])
    assert res.exit_code == 0, res.output
    assert "11 run now, 5 resumed" in res.output
    again = _lines(out / "records.jsonl")
    counts = collections.Counter(r["trial_id"] for r in again)
    assert set(counts) == set(full) and set(counts.values()) == {1}
    for r in again:
        assert {k: v for k, v in r.items() if k != "time_s"} == {
            k: v for k, v in full[r["trial_id"]].items() if k != "time_s"
        }
    # a missing folder to resume, a bad spec and a bad scheduler are one-line errors
    res = CliRunner().invoke(cli, ["sweep", str(spec_path), "--out", str(tmp_path / "none"), "--resume"])
    assert res.exit_code != 0 and "holds no records" in res.output
    spec_path.write_text("planners: [{planner: nope}]\nmaps: []\n")
    res = CliRunner().invoke(cli, ["sweep", str(spec_path), "--out", str(tmp_path / "x")])
    assert res.exit_code == 1 and res.output.count("\n") == 1 and "planners[0].planner" in res.output


def test_bad_scheduler_is_a_one_line_error(tmp_path):
    out = tmp_path / "run"
    res = CliRunner().invoke(cli, ["experiments", "--quick", "--out", str(out), "--scheduler", "nonsense://x"])
    assert res.exit_code == 1 and "Dask scheduler" in res.output and res.output.count("\n") == 1
    assert not out.exists()  # no empty --out folder left behind
    res = CliRunner().invoke(cli, ["experiments", "--out", str(tmp_path / "a"), "--resume", str(tmp_path / "b")])
    assert res.exit_code == 1 and "--resume" in res.output
    res = CliRunner().invoke(cli, ["experiments", "--resume", str(tmp_path / "nothing-here")])
    assert res.exit_code == 1 and "holds no records.jsonl" in res.output


def test_sweep_without_pyarrow_says_what_to_install(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "pyarrow", None)  # as if the optional extra were missing
    res = CliRunner().invoke(cli, ["sweep", str(EXAMPLE), "--out", str(tmp_path), "--jobs", "1"])
    assert res.exit_code == 1 and "pip install 'petropath[dask]'" in res.output
    assert not (tmp_path / "records.jsonl").exists()  # refused before any trial ran


def test_dask_scheduler_without_distributed_says_what_to_install(monkeypatch):
    from petropath.sweeps import open_executor

    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(PlanningError, match=r"pip install 'petropath\[dask\]'"):
        open_executor("local")


# ---------------------------------------------------------------------------- found by a QA pass (session 19)
def _sweep(tmp_path, spec: dict, name: str = "s", *extra: str):
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(spec))
    out = tmp_path / f"out-{name}"
    return CliRunner().invoke(cli, ["sweep", str(path), "--out", str(out), "--jobs", "1", "--no-progress", *extra]), out


def test_a_spec_of_yaml_aliases_is_refused_at_once(tmp_path):
    """A 517-byte spec of seven alias levels took 16 s and 1.2 GB to print its error."""
    import time

    lines = ["seed:", "  - &x0 [a, a, a, a, a, a, a, a, a, a]"]
    lines += [f"  - &x{i} [" + ", ".join([f"*x{i - 1}"] * 10) + "]" for i in range(1, 8)]
    path = tmp_path / "bomb.yaml"
    path.write_text("\n".join(lines) + "\nplanners: [{planner: astar}]\nmaps: [{plant: {seeds: [0]}}]\n")
    t0 = time.perf_counter()
    with pytest.raises(SweepSpecError) as err:
        load_sweep_spec(path)
    assert time.perf_counter() - t0 < 5 and len(str(err.value)) < 400


def test_every_trial_of_the_spec_gets_its_own_record(tmp_path):
    """Trials that shared planner, options, map and cells shared one id, and all but one were
    dropped: two labels of one variant, a second random entry (which drew the same pairs),
    random pairs that repeat on a tiny map."""
    spec = {"seed": 1, "planners": [{"planner": "astar", "label": "A"}, {"planner": "astar", "label": "B"}],
            "maps": [{"plant": {"seeds": [0], "size_m": 5}, "queries": [{"random": 3}, {"random": 3}]}]}  # fmt: skip
    res, out = _sweep(tmp_path, spec)
    assert res.exit_code == 0, res.output
    recs = _lines(out / "records.jsonl")
    assert len(recs) == 12 and {r["variant"] for r in recs} == {"A", "B"}
    assert sorted({r["query_index"] for r in recs}) == list(range(6))
    pairs = {(r["start_x"], r["start_y"], r["goal_x"], r["goal_y"]) for r in recs if r["query_index"] < 3}
    later = {(r["start_x"], r["start_y"], r["goal_x"], r["goal_y"]) for r in recs if r["query_index"] >= 3}
    assert pairs != later  # the second entry draws new pairs
    (tmp_path / "tiny.map").write_text("type octile\nheight 3\nwidth 3\nmap\n...\n.@.\n...\n")
    tiny = {"movingai": str(tmp_path / "tiny.map"), "queries": [{"random": 30}]}
    res, out = _sweep(tmp_path, {"seed": 1, "planners": [{"planner": "astar"}], "maps": [tiny]}, "t")
    assert res.exit_code == 0 and len(_lines(out / "records.jsonl")) == 30, res.output
    one = {"plant": {"seeds": [0], "size_m": 5}, "queries": ["corner"]}
    res, _ = _sweep(tmp_path, {"planners": [{"planner": "astar"}, {"planner": "astar"}], "maps": [one]}, "d")
    assert res.exit_code == 1 and "one trial twice" in res.output


def test_the_sweep_seed_fits_every_planner_it_seeds_and_no_trial_is_unseeded(tmp_path):
    base = {"maps": [{"plant": {"seeds": [0], "size_m": 3}, "queries": ["corner"]}]}
    with pytest.raises(SweepSpecError, match=r"^seed: .*rrt"):
        parse_sweep_spec({**base, "seed": 2**32, "planners": [{"planner": "astar"}, {"planner": "rrt"}]})
    parse_sweep_spec({**base, "seed": 2**32, "planners": [{"planner": "astar"}]})  # astar takes no seed
    with pytest.raises(SweepSpecError, match="reproducible"):
        parse_sweep_spec({**base, "planners": [{"planner": "rrt", "options": {"seed": None}}]})


def test_a_record_that_is_not_whole_is_refused_on_resume(tmp_path):
    spec = {"seed": 2, "planners": [{"planner": "astar"}],
            "maps": [{"plant": {"seeds": [0], "size_m": 5}, "queries": ["corner", {"random": 2}]}]}  # fmt: skip
    res, out = _sweep(tmp_path, spec)
    assert res.exit_code == 0
    lines = (out / "records.jsonl").read_text().splitlines()
    lines[1] = json.dumps({"trial_id": json.loads(lines[1])["trial_id"]})
    (out / "records.jsonl").write_text("\n".join(lines) + "\n")
    res, _ = _sweep(tmp_path, spec, "s", "--resume")
    assert res.exit_code == 1 and "line 2 is not a whole record" in res.output and "Traceback" not in res.output


def test_one_writer_per_record_file(tmp_path):
    """Two runs on one folder wrote every record twice; the second process is refused now."""
    import subprocess

    path = tmp_path / "records.jsonl"
    code = f"from petropath.sweeps import RecordStore; RecordStore({str(path)!r}, resume=True)"
    second = [sys.executable, "-c", code]
    with RecordStore(path) as first:
        first.add({"trial_id": "a", "status": "success"})
        res = subprocess.run(second, capture_output=True, text=True, timeout=60)
        assert res.returncode != 0 and "another run is writing these records" in res.stderr
        assert _lines(path) == [{"trial_id": "a", "status": "success"}]  # the second never truncated it
    assert subprocess.run(second, capture_output=True, timeout=60).returncode == 0  # free once closed


def test_experiments_refuse_to_overwrite_records_and_bound_seeds(tmp_path):
    (tmp_path / "records.jsonl").write_text('{"trial_id": "x"}\n')
    res = CliRunner().invoke(cli, ["experiments", "--quick", "--out", str(tmp_path)])
    assert res.exit_code == 1 and "pass --resume" in res.output
    assert (tmp_path / "records.jsonl").read_text() == '{"trial_id": "x"}\n'
    res = CliRunner().invoke(cli, ["experiments", "--seeds", "3000000", "--out", str(tmp_path / "e")])
    assert res.exit_code == 1 and "--seeds" in res.output


def test_cli_boundaries_of_maps_and_views(tmp_path):
    runner = CliRunner()
    gen = ["map", "generate", "--seed", "1", "--size-m", "3", "--out", str(tmp_path / "a.map")]
    for args, words in (
        ([*gen, "--safety-m", "inf"], "safety_distance_m"),
        ([*gen, "--equipment", "100000000"], "n_equipment"),
        (["plan", "--plant", "0", "--size-m", "3", "--resolution-m", "0"], "resolution_m"),
        (["view", "--plant", "0", "--size-m", "3", "--save", str(tmp_path / "v.xyz")], "cannot save"),
    ):  # fmt: skip
        res = runner.invoke(cli, args)
        assert res.exit_code == 1 and res.output.startswith("Error:") and words in res.output, (args, res.output)


def _die(payload):
    os._exit(3)  # a worker killed mid-trial (the OOM killer, a signal)


def test_a_dead_worker_is_a_sweep_error_not_a_traceback():
    from petropath.errors import SweepError
    from petropath.sweeps.executors import LocalExecutor

    with LocalExecutor(2) as ex, pytest.raises(SweepError, match="a worker process died.*--resume"):
        list(ex.run(_die, [("a", 1), ("b", 2)]))


@pytest.mark.parametrize("connected", [True, False])
def test_huge_maps_draw_the_same_random_queries_without_whole_map_lists(connected):
    # above spec._LEAN_DRAW_CELLS the pairs are drawn row by row (one 16000 x 16000 map's lists of
    # free cells, labels and sorts took 8 GB at load time); on small maps both ways agree exactly
    from petropath.sweeps import spec as sweep_spec

    rng = np.random.default_rng(7)
    ref = sweep_spec.MapRef("plant", "test")
    for trial in range(60):
        h, w = (int(v) for v in rng.integers(1, 40, 2))
        blocked = rng.random((h, w)) < rng.choice([0.0, 0.2, 0.45, 0.6])
        if blocked.all():
            continue
        grid = pp.GridMap(blocked)
        args = (grid, None, 0, 3, 15, connected, "maps[0]", ref)
        fast = sweep_spec._random_queries(*args[:1], np.random.default_rng(trial), *args[2:])
        lean = sweep_spec._random_queries_lean(*args[:1], np.random.default_rng(trial), *args[2:])
        assert [(q.index, q.start, q.goal) for q in fast] == [(q.index, q.start, q.goal) for q in lean]


# ---------------------------------------------------------------------------- found by a QA pass (session 20)
def test_resume_refuses_a_renamed_spec_and_run_json_holds_the_spec(tmp_path):
    """A spec that differed only in its name resumed into one table of both names."""
    spec = {"name": "first", "seed": 2, "planners": [{"planner": "astar"}],
            "maps": [{"plant": {"seeds": [0], "size_m": 5}, "queries": ["corner", {"random": 2}]}]}  # fmt: skip
    res, out = _sweep(tmp_path, spec)
    assert res.exit_code == 0, res.output
    meta = json.loads((out / "run.json").read_text())
    text = (tmp_path / "s.yaml").read_text()
    assert meta["spec"] == str((tmp_path / "s.yaml").resolve()) and Path(meta["spec"]).is_absolute()
    assert meta["spec_text"] == text and meta["spec_sha256"] == hashlib.sha256(text.encode()).hexdigest()
    lines = (out / "records.jsonl").read_text().splitlines()
    (out / "records.jsonl").write_text("\n".join(lines[:1]) + "\n")
    res, _ = _sweep(tmp_path, {**spec, "name": "renamed"}, "s", "--resume")
    assert res.exit_code == 1 and res.output.count("\n") == 1, res.output
    assert "'first'" in res.output and "'renamed'" in res.output
    assert (out / "records.jsonl").read_text().splitlines() == lines[:1]  # nothing ran


def test_spec_size_is_bounded_before_any_map_is_built_or_query_drawn(tmp_path, monkeypatch):
    """10,000 plant maps each within the cell limit loaded for hours; queries built of YAML
    aliases drew 2 M random pairs (or all of them before the trial bound refused the spec)."""
    from petropath.sweeps import spec as sweep_spec

    def never(*args, **kwargs):
        raise AssertionError("built a map or drew a query before the bounds were checked")

    monkeypatch.setattr(sweep_spec, "_load", never)
    monkeypatch.setattr(sweep_spec, "_random_queries", never)
    many = _spec(maps=[{"plant": {"seeds": {"start": 0, "stop": 10_000}, "size_m": 1600}}])
    with pytest.raises(SweepSpecError, match=r"^maps\[0\].plant: the sweep's maps would hold more than 1073741824 "):
        parse_sweep_spec(many)
    # a map file's cells come from its header: two 49 x 49 arena maps are 4802 cells
    two = _spec(maps=[{"movingai": str(DATA / "arena.map"), "queries": ["corner"]}] * 2)
    with pytest.raises(SweepSpecError, match=r"^maps\[1\].movingai: .* more than 4000 cells"):
        parse_sweep_spec(two, max_total_cells=4000)
    aliases = _spec(maps=[{"plant": {"seeds": [0], "size_m": 10}, "queries": [{"random": 100_000}] * 20}])
    with pytest.raises(SweepSpecError, match=r"^maps\[0\].queries: the sweep would have more than 200000 queries"):
        parse_sweep_spec(aliases)
    with pytest.raises(SweepSpecError, match=r"^maps\[0\].queries: the sweep would exceed 1000 trials"):
        parse_sweep_spec(aliases, max_trials=1000, max_queries=10**7)
    monkeypatch.undo()
    assert load_sweep_spec(EXAMPLE).n_trials > 0  # the shipped example is well within the bounds


def _descendants(pid: int) -> set[int]:
    out: set[int] = set()
    for stat in Path("/proc").glob("[0-9]*/stat"):
        with contextlib.suppress(OSError, ValueError, IndexError):
            fields = stat.read_text().rsplit(")", 1)[1].split()
            if int(fields[1]) == pid:
                out.add(int(stat.parent.name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux's")
def test_pool_workers_die_with_a_killed_sweep(tmp_path):
    """SIGKILL of a sweep left its process pool's workers running, orphaned."""
    import signal
    import subprocess
    import time

    spec = {"seed": 1, "repeats": 20, "planners": [{"planner": "dijkstra"}],
            "maps": [{"plant": {"seeds": [0, 1], "size_m": 20}, "queries": [{"random": 200}]}]}  # fmt: skip
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(spec))
    cmd = [sys.executable, "-c", "from petropath.cli import main; main()", "sweep", str(path), "--out",
           str(tmp_path / "out"), "--jobs", "2", "--no-progress"]  # fmt: skip
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while len(children := _descendants(proc.pid)) < 2 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.1)
        assert len(children) >= 2, "the sweep never started its pool"
        time.sleep(0.5)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(10)
        deadline = time.monotonic() + 5
        while any(_alive(c) for c in children) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not any(_alive(c) for c in children), "pool workers outlived their killed parent"
    finally:
        for c in _descendants(proc.pid) | (children if "children" in dir() else set()):
            with contextlib.suppress(OSError):
                os.kill(c, signal.SIGKILL)
        proc.kill()


def test_a_trial_without_a_path_records_no_turns(tmp_path):
    """Failed trials recorded turns 0, max_turn_deg 0.0, total_turn_deg 0.0 beside a null length;
    all-null columns were typed Parquet null."""
    spec = {"planners": [{"planner": "astar", "options": {"max_expansions": 1}}],
            "maps": [{"plant": {"seeds": [0], "size_m": 5}, "queries": ["corner"]}]}  # fmt: skip
    res, out = _sweep(tmp_path, spec)
    assert res.exit_code == 0, res.output
    (rec,) = _lines(out / "records.jsonl")
    assert rec["status"] != "success" and rec["path"] == []
    assert rec["length_m"] is None and rec["cost"] is None
    assert rec["turns"] is None and rec["max_turn_deg"] is None and rec["total_turn_deg"] is None
    table = pq.read_table(out / "records.parquet")
    row = table.to_pylist()[0]
    assert row["turns"] is None and row["max_turn_deg"] is None
    # columns null in every row have their own type, not Parquet's null
    types = {f.name: str(f.type) for f in table.schema}
    assert types["turns"] == "int64" and types["length_m"] == types["scen_optimal_length"] == "double"
    assert types["map_file"] == "string"


def test_int_and_float_values_are_one_trial():
    """heuristic_weight: [1, 1.0] ran the same trial twice under two labels."""
    from petropath.sweeps.trials import sweep_tasks

    grid = _spec(planners=[{"planner": "astar", "label": "A", "grid": {"heuristic_weight": [1, 1.0]}}])
    with pytest.raises(SweepSpecError, match=r"one trial twice: A \(heuristic_weight=1.0\)"):
        sweep_tasks(parse_sweep_spec(grid))
    two = _spec(planners=[{"planner": "astar", "options": {"heuristic_weight": w}} for w in (2, 2.0)])
    with pytest.raises(SweepSpecError, match="one trial twice"):
        sweep_tasks(parse_sweep_spec(two))
    ok = _spec(planners=[{"planner": "astar", "grid": {"heuristic_weight": [1, 1.5]}}])
    assert len(sweep_tasks(parse_sweep_spec(ok))) == 2


def test_a_scen_file_of_another_map_is_refused(tmp_path):
    """Only a scen line's width and height were compared with the map's."""
    import shutil

    shutil.copy(DATA / "arena.map", tmp_path / "other.map")
    shutil.copy(DATA / "arena.map.scen", tmp_path / "other.map.scen")  # its lines name arena.map
    spec = _spec(maps=[{"movingai": str(tmp_path / "other.map"), "queries": [{"scen": {"limit": 2}}]}])
    with pytest.raises(SweepSpecError) as err:
        parse_sweep_spec(spec)
    msg = str(err.value)
    assert msg.startswith("maps[0].queries[0].scen: other.map.scen line 2 ") and "'arena.map'" in msg
    assert "'other.map'" in msg and "\n" not in msg
    shutil.copy(DATA / "arena.map", tmp_path / "arena.map")  # the scen's own map, in another folder
    spec = _spec(maps=[{"movingai": str(tmp_path / "arena.map"), "queries": [{"scen": {
        "file": str(DATA / "arena.map.scen"), "limit": 2}}]}])  # fmt: skip
    assert len(parse_sweep_spec(spec).maps[0].queries) == 2


def test_file_errors_and_long_numbers_name_the_spec_field(tmp_path):
    missing = _spec(maps=[{"plant": {"seeds": [0]}}, {"movingai": str(tmp_path / "nope.map"), "queries": ["corner"]}])
    with pytest.raises(PlanningError, match=r"^maps\[1\].movingai: .*nope.map: no such file$"):
        parse_sweep_spec(missing)
    scen_dir = _spec(maps=[{"movingai": str(DATA / "arena.map"), "queries": [{"scen": {"file": str(tmp_path)}}]}])
    with pytest.raises(PlanningError, match=r"^maps\[0\].queries\[0\].scen.file: .*: not a regular file$"):
        parse_sweep_spec(scen_dir)
    path = tmp_path / "long.yaml"
    path.write_text("seed: " + "1" * 5000 + "\nplanners: [{planner: astar}]\nmaps: [{plant: {seeds: [0]}}]\n")
    res = CliRunner().invoke(cli, ["sweep", str(path), "--out", str(tmp_path / "o")])
    assert res.exit_code == 1 and res.output.count("\n") == 1, res.output
    assert "a number in the spec is too long" in res.output and "set_int_max_str_digits" not in res.output


def test_a_duplicated_record_line_is_dropped_on_resume(tmp_path):
    """A record line copied by hand survived every resume (the tables were right, the JSONL not)."""
    path = tmp_path / "r.jsonl"
    path.write_text('{"trial_id": "a", "v": 1}\n{"trial_id": "b", "v": 2}\n{"trial_id": "a", "v": 3}\n')
    with RecordStore(path, resume=True) as store:
        assert store.duplicates == 1 and store.records["a"]["v"] == 1
        store.add({"trial_id": "c", "v": 4})
    assert _lines(path) == [{"trial_id": "a", "v": 1}, {"trial_id": "b", "v": 2}, {"trial_id": "c", "v": 4}]
