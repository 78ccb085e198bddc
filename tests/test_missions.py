"""Mission files, the travel matrix, screening, solve() and the CLI."""

from __future__ import annotations

import contextlib
import copy
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import petropath as pp
from petropath import missions
from petropath.cli import cli
from petropath.errors import InvalidMission, PlanningError
from petropath.geometry import path_is_free
from petropath.missions.build import mission_cells
from petropath.motion import travel_time_s
from petropath.planners.result import Status

ROOT = Path(__file__).resolve().parent.parent
LILIM = Path(__file__).parent / "data" / "lilim"
MAP = {"plant": {"seed": 1, "size_m": 5, "resolution_m": 0.1}}  # 50 x 50 cells: fast fields


def _free_cells(n: int = 12) -> list[list[int]]:
    from scipy import ndimage

    g = pp.plant_map(1, width_m=5, height_m=5, resolution_m=0.1).inflate(pp.Robot().inflation_m)
    labels, _ = ndimage.label(g.free)  # 4-connected: every cell of a component reachable
    largest = np.argmax(np.bincount(labels.ravel())[1:]) + 1
    ys, xs = np.nonzero(labels == largest)
    idx = np.linspace(0, len(xs) - 1, n).astype(int)
    return [[int(xs[i]), int(ys[i])] for i in idx]


CELLS = _free_cells()


def base_mission() -> dict:
    return copy.deepcopy(_BASE)


_BASE = {
    "name": "tiny",
    "map": copy.deepcopy(MAP),
    "shift_s": 2000,
    "robots": {"count": 2, "start": CELLS[0], "capacity": 2, "robot": {"max_speed_mps": 0.5}},
    "stations": [{"name": "a", "cell": CELLS[1], "service_s": 20}, {"name": "b", "cell": CELLS[2], "service_s": 30}],
    "samples": [
        {"name": "s1", "pickup": CELLS[3], "ready_s": 0, "deadline_s": 900, "load": 1, "assays": ["a", "b"]},
        {"name": "s2", "pickup": CELLS[4], "ready_s": 50, "max_age_s": 800, "load": 1, "assays": ["b"]},
    ],
}


# ----------------------------------------------------------------------------- loading
def test_example_loads() -> None:
    m = missions.load(ROOT / "examples" / "plant_mission.yaml")
    assert (m.fleet.count, len(m.samples), len(m.stations)) == (2, 8, 4)
    assert m.grid.size_m == (50.0, 50.0)
    assert all(s.due_s < math.inf for s in m.samples)


def test_from_dict_and_problem() -> None:
    m = missions.from_dict(base_mission())
    assert m.samples[1].due_s == 850
    p = missions.mission_problem(m)
    assert len(p.requests) == 2 and [len(c) for c in p.requests] == [3, 2]
    assert p.node_labels[0] == "s1@pickup" and p.node_labels[2] == "s1@b"
    assert p.due[0] == 900 and p.service[1] == 20 and p.demand.tolist() == [1, 0, -1, 1, -1]


@pytest.mark.parametrize(
    ("path", "value", "field"),
    [
        (("shift_s",), -1, "shift_s"),
        (("shift_s",), "long", "shift_s"),
        (("robots", "count"), 0, "robots.count"),
        (("robots", "count"), 2.5, "robots.count"),
        (("robots", "start"), [1], "robots.start"),
        (("robots", "start"), [10**6, 1], "robots.start"),
        (("robots", "capacity"), float("nan"), "robots.capacity"),
        (("robots", "robot"), {"wheels": 3}, "robots.robot.wheels"),
        (("robots", "robot"), {"max_speed_mps": -1}, "max_speed_mps"),
        (("robots", "robot"), {"radius_m": None}, "robots.robot.radius_m"),
        (("stations",), [], "stations"),
        (("stations",), "ab", "stations"),
        (("samples",), [{"name": "x"}], "samples[0].pickup"),
        (("samples", 0, "assays"), ["c"], "sample s1"),
        (("samples", 0, "assays"), [], "samples[0].assays"),
        (("samples", 0, "assays"), ["a", "a"], "sample s1"),
        (("samples", 0, "load"), True, "samples[0].load"),
        (("samples", 0, "colour"), "red", "samples[0].colour"),
        (("map",), {"plant": {"seed": 1}, "file": "x.map"}, "map"),
        (("map",), {"plant": {"size_m": 5000}}, "map.plant.size_m"),
        (("map",), {"file": "does-not-exist.map"}, ""),
        (("extra",), 1, "extra"),
    ],
)
def test_malformed_missions_name_the_field(path: tuple, value: object, field: str) -> None:
    d = base_mission()
    target = d
    for key in path[:-1]:
        target = target[key]
    target[path[-1]] = value
    with pytest.raises(PlanningError) as err:
        missions.from_dict(d)
    assert field in str(err.value)


def test_a_robot_copied_from_a_record_loads() -> None:
    """Records write the optional friction circle as null; a mission may say so too."""
    for total in (None, 0.6):
        d = base_mission()
        d["robots"]["robot"] = {**pp.Robot().as_dict(), "max_total_accel_mps2": total}
        assert missions.from_dict(d).fleet.robot.max_total_accel_mps2 == total


def test_duplicate_names_and_blocked_cells() -> None:
    d = base_mission()
    d["samples"][1]["name"] = "s1"
    with pytest.raises(InvalidMission, match="unique"):
        missions.from_dict(d)
    grid = pp.plant_map(1, width_m=5, height_m=5, resolution_m=0.1)
    ys, xs = np.nonzero(grid.blocked)
    d = base_mission()
    d["stations"][0]["cell"] = [int(xs[0]), int(ys[0])]
    with pytest.raises(InvalidMission, match=r"stations\[0\].cell .* blocked"):
        missions.from_dict(d)


def test_schema_lists_what_the_loader_accepts() -> None:
    s = missions.schema()
    assert set(s["required"]) == {"map", "robots", "stations", "samples", "shift_s"}
    for key in s["properties"]:  # every documented top-level key is accepted
        d = base_mission()
        d.setdefault(key, {"name": "x", "seed": 3}.get(key, d.get(key)))
        missions.from_dict(d)


def test_load_rejects_bad_files(tmp_path: Path) -> None:
    for i, text in enumerate(["[unclosed", "just a string", "a: *undefined", "\x00\x01", "- 1\n- 2\n"]):
        f = tmp_path / f"bad{i}.yaml"
        f.write_text(text)
        with pytest.raises(InvalidMission):
            missions.load(f)
    big = tmp_path / "big.yaml"
    big.write_text("#" * (missions.loader.MAX_MISSION_BYTES + 1))
    with pytest.raises(InvalidMission, match="larger"):
        missions.load(big)
    with pytest.raises(InvalidMission, match="cannot read"):
        missions.load(tmp_path / "missing.yaml")


_garbage = st.one_of(
    st.none(), st.booleans(), st.integers(-10, 10**6), st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8), st.lists(st.integers(-5, 60), max_size=3), st.dictionaries(st.text(max_size=3), st.integers()),
)


def _paths(d: object, prefix: tuple = ()) -> list[tuple]:
    out = [prefix] if prefix else []
    if isinstance(d, dict):
        for k, v in d.items():
            if k != "map":  # map sizes are checked by explicit cases (a huge valid plant is slow, not wrong)
                out += _paths(v, (*prefix, k))
    elif isinstance(d, list):
        for i, v in enumerate(d):
            out += _paths(v, (*prefix, i))
    return out


PATHS = _paths(base_mission())


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(PATHS), _garbage)
def test_fuzz_fields_raise_only_planning_errors(path: tuple, value: object) -> None:
    d = base_mission()
    target = d
    for key in path[:-1]:
        target = target[key]
    target[path[-1]] = value
    with contextlib.suppress(PlanningError):  # any other exception fails the test
        missions.from_dict(d)


@settings(max_examples=60, deadline=None)
@given(st.binary(max_size=300))
def test_fuzz_bytes_raise_only_planning_errors(tmp_path_factory: pytest.TempPathFactory, data: bytes) -> None:
    f = tmp_path_factory.mktemp("fuzz") / "m.yaml"
    f.write_bytes(data)
    with pytest.raises(PlanningError):
        missions.load(f)


# ----------------------------------------------------------------------------- travel matrix
def test_travel_matrix_one_search_per_stop(monkeypatch: pytest.MonkeyPatch) -> None:
    m = missions.from_dict(base_mission())
    planning = m.grid.inflate(m.fleet.robot.inflation_m)
    cells = mission_cells(m)
    calls = []
    real = missions.matrix.distance_field
    monkeypatch.setattr(missions.matrix, "distance_field", lambda *a, **k: calls.append(1) or real(*a, **k))
    tm = missions.travel_matrix(m.grid, cells, m.fleet.robot)
    assert len(calls) == len(cells)
    for a in range(len(cells)):
        for b in range(len(cells)):
            if a == b:
                continue
            leg = tm.path(a, b)
            assert tuple(leg[0]) == cells[a] and tuple(leg[-1]) == cells[b]
            assert path_is_free(planning.blocked, leg)
            # the taut leg is never longer than the optimal grid path (independent A*)
            opt = pp.plan(planning, cells[a], cells[b], "astar")
            assert tm.distance_m[a, b] <= opt.length_m + 1e-9
            # no slower than stopping to pivot at every corner, never faster than full speed throughout
            assert tm.travel_s[a, b] <= travel_time_s(leg, m.fleet.robot, planning.resolution_m) + 1e-9
            assert tm.travel_s[a, b] >= tm.distance_m[a, b] / m.fleet.robot.max_speed_mps - 1e-9


# ----------------------------------------------------------------------------- solving
def test_solve_small_mission_is_exact_and_checks() -> None:
    s = missions.solve(missions.from_dict(base_mission()), time_limit_s=1)
    assert s.success and s.solver == "exact" and s.optimal and s.check() == []
    o = missions.solve(missions.from_dict(base_mission()), time_limit_s=0.5, solver="ortools")
    assert o.success and o.check() == [] and o.objective >= s.objective - 1e-6
    rec = s.to_record()
    assert rec["solver"] == "exact" and rec["optimal"] and len(rec["vehicle_routes"]) == 2
    used = [r for r in rec["vehicle_routes"] if r["stops"]]
    assert all(len(r["legs"]) == len(r["stops"]) + 1 for r in used)
    json.dumps(rec)


def test_screen_names_the_sample() -> None:
    d = base_mission()
    d["samples"][1]["load"] = 3
    s = missions.solve(missions.from_dict(d))
    assert s.status is Status.INFEASIBLE and "s2" in s.reason and "capacity" in s.reason and s.solver == "screen"
    d = base_mission()
    d["samples"][0]["deadline_s"] = 1
    s = missions.solve(missions.from_dict(d))
    assert s.status is Status.INFEASIBLE and "s1" in s.reason and "deadline" in s.reason
    assert s.check() == [] and s.to_record()["status"] == "infeasible"


def test_jointly_infeasible_is_proven_by_the_exact_solver() -> None:
    # each sample's deadline is 0.5 s after the earliest it can be served alone: one robot cannot
    # serve both (the screen passes each alone), two robots can
    import dataclasses

    from petropath.missions.screen import screen

    def tight(count: int) -> missions.Problem:
        d = base_mission()
        d["robots"]["count"] = count
        p = missions.mission_problem(missions.from_dict(d))
        due = p.due.copy()
        for chain in p.requests:
            t, here = 0.0, p.start
            for i in chain:
                t = max(t + p.travel[here, p.loc[i]], p.ready[i]) + p.service[i]
                here = p.loc[i]
            due[list(chain)] = t - p.service[chain[-1]] + 0.5
        return dataclasses.replace(p, due=due)

    one, two = tight(1), tight(2)
    assert screen(one) is None
    s = missions.solve(one)
    assert s.status is Status.INFEASIBLE and s.solver == "exact" and s.optimal and "proven" in s.reason
    s2 = missions.solve(two)
    assert s2.success and s2.vehicles == 2 and s2.check() == []


@st.composite
def _missions(draw) -> dict:
    n_st = draw(st.integers(1, 3))
    n_sa = draw(st.integers(1, 3))
    cells = draw(st.lists(st.sampled_from(CELLS), min_size=1 + n_st + n_sa, max_size=1 + n_st + n_sa))
    names = [f"st{i}" for i in range(n_st)]
    d = {
        "map": copy.deepcopy(MAP),
        "shift_s": draw(st.sampled_from([300, 1000, 3000])),
        "robots": {"count": draw(st.integers(1, 2)), "start": cells[0], "capacity": draw(st.sampled_from([1, 2, 3]))},
        "stations": [{"name": n, "cell": cells[1 + i], "service_s": draw(st.integers(0, 60))}
                     for i, n in enumerate(names)],
        "samples": [],
    }
    d["_solver"] = draw(st.sampled_from(["auto", "ortools"]))
    for k in range(n_sa):
        chain = draw(st.lists(st.sampled_from(names), min_size=1, max_size=min(2, n_st), unique=True))
        sample = {"name": f"s{k}", "pickup": cells[1 + n_st + k], "ready_s": draw(st.integers(0, 200)),
                  "load": draw(st.sampled_from([1, 2])), "assays": chain}
        if draw(st.booleans()):
            sample["deadline_s"] = draw(st.integers(100, 2000))
        d["samples"].append(sample)
    return d


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_missions())
def test_hypothesis_missions_check(d: dict) -> None:
    solver = d.pop("_solver")
    s = missions.solve(missions.from_dict(d), time_limit_s=0.2, solver=solver)
    assert s.status in (Status.SUCCESS, Status.INFEASIBLE, Status.TIMEOUT)
    assert s.check() == []
    if s.success:
        rec = s.to_record()
        assert rec["lateness_s"] == 0 and rec["makespan_s"] <= d["shift_s"] + 1e-6
        assert rec["distance_unit"] == "m"
    else:
        assert s.reason


# ----------------------------------------------------------------------------- CLI
def test_cli_mission(tmp_path: Path) -> None:
    f = tmp_path / "m.yaml"
    f.write_text(yaml.safe_dump(base_mission()))
    r = CliRunner().invoke(cli, ["mission", str(f), "--out", str(tmp_path / "out"), "--time-limit-s", "1"])
    assert r.exit_code == 0, r.output
    assert "exact (proven optimal)" in r.output and "total" in r.output
    rec = json.loads((tmp_path / "out" / "schedule.json").read_text())
    assert rec["status"] == "success" and rec["check"] == [] and rec["input"]["format"] == "mission"
    assert (tmp_path / "out" / "schedule.png").stat().st_size > 0 and (tmp_path / "out" / "gantt.png").exists()


def test_cli_lilim(tmp_path: Path) -> None:
    from test_missions_solvers import lilim_check

    path = LILIM / "instances" / "lc101.txt"
    r = CliRunner().invoke(cli, ["mission", str(path), "--out", str(tmp_path), "--time-limit-s", "1", "--no-figure"])
    assert r.exit_code == 0, r.output
    rec = json.loads((tmp_path / "schedule.json").read_text())
    assert rec["input"]["format"] == "li_lim"
    assert all(isinstance(t, int) and 1 <= t <= 106 for route in rec["routes"] for t in route)
    vehicles, dist = lilim_check(path, rec["routes"])
    assert (vehicles, dist) == (rec["vehicles"], pytest.approx(rec["distance"]))


def test_cli_bad_mission_is_one_line(tmp_path: Path) -> None:
    f = tmp_path / "m.yaml"
    d = base_mission()
    d["robots"]["count"] = -1
    f.write_text(yaml.safe_dump(d))
    r = CliRunner().invoke(cli, ["mission", str(f), "--out", str(tmp_path / "o")])
    assert r.exit_code == 1 and "robots.count" in r.output and "Traceback" not in r.output


def test_cli_infeasible_mission_exits_2_with_the_reason(tmp_path: Path) -> None:
    f = tmp_path / "m.yaml"
    d = base_mission()
    d["samples"][0]["load"] = 5
    f.write_text(yaml.safe_dump(d))
    r = CliRunner().invoke(cli, ["mission", str(f), "--out", str(tmp_path / "o")])
    assert r.exit_code == 2 and "infeasible" in r.output and "s1" in r.output
    # a QA find: the screened-out mission printed "solver screen (proven optimal)"
    assert "solver      screen (proven infeasible)" in r.output and "optimal" not in r.output, r.output
    assert json.loads((tmp_path / "o" / "schedule.json").read_text())["status"] == "infeasible"


def test_lilim_header_only_is_lilim_without_tasks(tmp_path: Path) -> None:
    f = tmp_path / "empty.txt"
    f.write_text("25 200 1\n")
    assert missions.is_lilim(f.read_text())  # not handed to the YAML loader ("mission must be a mapping")
    with pytest.raises(InvalidMission, match=r"empty\.txt: the Li & Lim file has only its header line: no depot"):
        missions.read_lilim(f)
    assert not missions.is_lilim("# three words here\nname: x\n")


_LL_OK = "2 200 1\n0 40 50 0 0 1236 0 0 0\n1 41 50 10 0 1000 1 0 2\n2 42 50 -10 0 1000 1 1 0\n"


@pytest.mark.parametrize("suffix", [".txt", ".inst"])
@pytest.mark.parametrize(
    ("text", "message"),
    [
        (_LL_OK.replace("0 40 50", "0 nan 50"), r"line 2: numbers must be finite"),
        (_LL_OK.replace("2 200 1", "2 200"), r"line 1: expected 3 numbers, got 2"),
        (_LL_OK.replace("1 41 50", "1 4_1 50"), r"line 3: not a number: '4_1'"),
        (_LL_OK.replace("1 0 2\n", "1 0 " + "1" * 300 + "\n"), r"line 3: .*task ids in \[0, 2\], got 1\.11111e\+299$"),
        ("\ufeff" + _LL_OK.replace("1 41 50", "1 4x1 50"), r"line 3: not a number: '4x1'"),
    ],
)
def test_cli_damaged_lilim_gets_the_readers_message(tmp_path: Path, suffix: str, text: str, message: str) -> None:
    # a QA find: nan in the depot line, a 2-number header or a BOM failed the Li & Lim sniff, and
    # the file was read as YAML: "mission must be a mapping, got str"
    f = tmp_path / f"ll{suffix}"
    f.write_text(text, encoding="utf-8")
    r = CliRunner().invoke(cli, ["mission", str(f), "--out", str(tmp_path / "o"), "--no-figure"])
    lines = r.output.strip().splitlines()
    assert r.exit_code == 1 and len(lines) == 1, r.output
    assert lines[0].startswith(f"Error: {f}: "), lines[0]  # the path in line-format errors too
    assert re.search(message, lines[0]) and "mapping" not in lines[0] and len(lines[0]) < 200, lines[0]


@pytest.mark.parametrize(
    ("name", "text", "message"),
    [
        ("e.txt", "", "an empty Li & Lim file"),
        ("e.inst", "\ufeff\n  \n", "the file is empty"),
        ("e.yaml", "# nothing yet\n", "the mission file is empty"),
    ],
)
def test_cli_empty_files_say_they_are_empty(tmp_path: Path, name: str, text: str, message: str) -> None:
    f = tmp_path / name
    f.write_text(text, encoding="utf-8")
    r = CliRunner().invoke(cli, ["mission", str(f), "--out", str(tmp_path / "o"), "--no-figure"])
    lines = r.output.strip().splitlines()
    assert r.exit_code == 1 and len(lines) == 1 and lines[0].startswith(f"Error: {f}: {message}"), r.output


@pytest.mark.parametrize("suffix", [".txt", ".inst"])
def test_cli_lilim_with_a_byte_order_mark(tmp_path: Path, suffix: str) -> None:
    f = tmp_path / f"ll{suffix}"
    f.write_text("\ufeff" + _LL_OK, encoding="utf-8")
    assert missions.is_lilim(f.read_text(encoding="utf-8"))
    r = CliRunner().invoke(cli, ["mission", str(f), "--out", str(tmp_path / "o"), "--no-figure"])
    assert r.exit_code == 0, r.output
    rec = json.loads((tmp_path / "o" / "schedule.json").read_text())
    assert rec["input"]["format"] == "li_lim" and rec["routes"] == [[1, 2]]
    assert missions.read_lilim("x.txt", text="\ufeff" + _LL_OK).n_nodes == 2


def test_a_leg_within_one_cell_lists_the_cell(tmp_path: Path) -> None:
    # a QA find: the robot's start and the pickup in one cell: that leg was [] in schedule.json,
    # while every other leg lists its end cells
    d = {"map": {"plant": {"seed": 3, "size_m": 15, "resolution_m": 0.1}}, "shift_s": 3600,
         "robots": {"count": 1, "start": [7, 7], "capacity": 2},
         "stations": [{"name": "a", "cell": [0, 140]}],
         "samples": [{"name": "s1", "pickup": [7, 7], "assays": ["a"]}]}  # fmt: skip
    s = missions.solve(missions.from_dict(d), time_limit_s=1)
    assert s.success
    legs = s.to_record()["vehicle_routes"][0]["legs"]
    assert legs[0] == [[7, 7]]
    cells = [[7, 7], [7, 7], [0, 140], [7, 7]]  # start, pickup, station, end
    assert [(leg[0], leg[-1]) for leg in legs] == list(zip(cells, cells[1:], strict=False))
