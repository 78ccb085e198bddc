"""The planning service through FastAPI's test client: every endpoint, every error, the token."""

from __future__ import annotations

import base64
import io
import json
import shutil
import time
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from fastapi.testclient import TestClient
from PIL import Image

import petropath as pp
from helpers import finished_job
from petropath.cli import cli
from petropath.errors import InvalidStart
from petropath.records import unpack_mask
from petropath.routes import plan_route
from petropath.service import ServiceConfig, create_app
from petropath.service import ops as service_ops

DATA = Path(__file__).parent / "data" / "movingai"
TOKEN = "s3cret-token-for-tests"
VOLATILE = ("time_s", "solve_time_s")  # wall-clock numbers differ between two runs of the same query


def strip_times(record):
    if isinstance(record, dict):
        return {k: strip_times(v) for k, v in record.items() if k not in VOLATILE}
    if isinstance(record, list):
        return [strip_times(v) for v in record]
    return record


@pytest.fixture(scope="module")
def store_dir(tmp_path_factory):
    root = tmp_path_factory.mktemp("svc")
    store = root / "store"
    store.mkdir()
    shutil.copy(DATA / "arena.map", store / "arena.map")
    (root / "secret.map").write_text((DATA / "arena.map").read_text())  # outside the store
    return store


@pytest.fixture(scope="module")
def client(store_dir):
    app = create_app(ServiceConfig(maps_dir=store_dir, max_body_bytes=200_000, map_cache_size=4))
    with TestClient(app, raise_server_exceptions=False) as c:
        yield c


def blocked_cell(grid):
    ys, xs = np.nonzero(grid.blocked)
    return [int(xs[0]), int(ys[0])]


def post_plan(client, **body):
    body = {"map": "plant:1", "start": [2, 2], "goal": [98, 98], **body}
    return client.post("/api/plan", json=body)


# ---------------------------------------------------------------------------- endpoints
def test_health(client):
    r = client.get("/api/health")
    assert r.status_code == 200 and r.json()["status"] == "ok" and r.json()["version"] == pp.__version__


def test_planners_are_generated_from_the_dataclasses(client):
    import dataclasses

    listed = {p["name"]: p for p in client.get("/api/planners").json()["planners"]}
    assert set(listed) == set(pp.available_planners())
    for name, spec in pp.available_planners().items():
        fields = dataclasses.fields(spec.params_type)
        assert [p["name"] for p in listed[name]["params"]] == [f.name for f in fields]
        for p, f in zip(listed[name]["params"], fields, strict=True):
            assert p["default"] == f.default and p["help"] == f.metadata.get("help", "")
    astar = {p["name"]: p for p in listed["astar"]["params"]}
    assert astar["connectivity"]["choices"] == [4, 8] and astar["connectivity"]["types"] == ["int"]
    assert astar["max_turn_deg"]["nullable"] and astar["step_cells"]["types"] == ["int", "str"]
    assert astar["heuristic_weight"]["types"] == ["float"]


def test_plan_equals_the_library_result(client):
    grid = pp.plant_map(3, width_m=50, height_m=50)
    r = client.post("/api/plan", json={"map": "plant:3:50", "start": [10, 10], "goal": [490, 490], "planner": "astar"})
    assert r.status_code == 200
    want = pp.plan(grid, (10, 10), (490, 490), "astar", time_limit_s=10.0).to_record()
    assert strip_times(r.json()) == strip_times(want)
    assert r.json()["status"] == "success" and r.json()["length_m"] == pytest.approx(want["length_m"], abs=0)


def test_plan_params_and_explored(client):
    r = post_plan(client, params={"max_turn_deg": 45, "heuristic": "euclidean"}, explored=True)
    rec = r.json()
    assert r.status_code == 200 and rec["params"]["max_turn_deg"] == 45 and rec["params"]["heuristic"] == "euclidean"
    want = pp.plan(pp.plant_map(1), (2, 2), (98, 98), max_turn_deg=45, heuristic="euclidean")
    np.testing.assert_array_equal(unpack_mask(rec["explored"]), want.explored)
    assert rec["expanded"] == want.expanded


def test_no_path_is_a_status_not_an_error(client, tmp_path):
    walled = np.zeros((20, 20), bool)
    walled[:, 10] = True
    npy = io.BytesIO()
    np.save(npy, walled)
    up = client.post("/api/maps", json={"name": "walled", "format": "npy", "data_base64": b64(npy.getvalue())})
    assert up.status_code == 201
    r = client.post("/api/plan", json={"map": "walled", "start": [0, 0], "goal": [19, 19]})
    assert r.status_code == 200 and r.json()["status"] == "no_path" and r.json()["length_m"] is None


def test_maps_listing_metadata_bits_and_png(client):
    ids = client.get("/api/maps").json()["maps"]
    assert {"id": "arena", "source": "store"} in ids
    grid = pp.load_map(DATA / "arena.map")
    meta = client.get("/api/maps/arena").json()
    assert (meta["width"], meta["height"], meta["resolution_m"]) == (grid.width, grid.height, grid.resolution_m)
    layers = client.get("/api/maps/arena/grid").json()
    np.testing.assert_array_equal(unpack_mask(layers["blocked"]), grid.blocked)
    png = client.get("/api/maps/plant:2/grid.png")
    assert png.headers["content-type"] == "image/png"
    img = np.asarray(Image.open(io.BytesIO(png.content)))
    np.testing.assert_array_equal(img == 0, pp.plant_map(2).blocked)
    infl = unpack_mask(client.get("/api/maps/plant:2/grid").json()["inflation"])
    g = pp.plant_map(2)
    np.testing.assert_array_equal(infl, g.inflate(pp.Robot().inflation_m).blocked & ~g.blocked)


def test_map_cache_is_least_recently_used(client):
    store = client.app.state.store
    for seed in (11, 12, 13, 14, 15):
        assert client.get(f"/api/maps/plant:{seed}").status_code == 200
    assert list(store._cache) == ["plant:12:10", "plant:13:10", "plant:14:10", "plant:15:10"]  # one spelling each
    assert store.get("plant:12") is store.get("plant:12")


def b64(data: bytes) -> str:
    return base64.b64encode(data).decode()


def test_upload_movingai_map_then_plan_on_it(client):
    text = (DATA / "arena.map").read_bytes()
    r = client.post("/api/maps", json={"name": "my-arena", "format": "map", "data_base64": b64(text)})
    assert r.status_code == 201 and r.json()["id"] == "my-arena"
    plan = client.post("/api/plan", json={"map": "my-arena", "start": [1, 11], "goal": [1, 12]})
    want = pp.plan(pp.load_map(DATA / "arena.map"), (1, 11), (1, 12), time_limit_s=10.0)
    assert plan.status_code == 200 and plan.json()["length_m"] == want.length_m
    assert {"id": "my-arena", "source": "upload"} in client.get("/api/maps").json()["maps"]


def test_upload_png_and_bad_bytes(client):
    buf = io.BytesIO()
    Image.fromarray(np.full((8, 8), 255, np.uint8)).save(buf, format="PNG")
    ok = client.post("/api/maps", json={"name": "white", "format": "png", "data_base64": b64(buf.getvalue())})
    assert ok.status_code == 201 and ok.json()["blocked_fraction"] == 0.0
    for fmt, junk in (("map", b"type octile\nheight x\n"), ("npy", b"\x93NUMPY junk"), ("png", b"\x89PNG no")):
        r = client.post("/api/maps", json={"name": "junk", "format": fmt, "data_base64": b64(junk)})
        assert r.status_code == 422, (fmt, r.text)
        assert "Traceback" not in r.text and "/tmp" not in r.text
    r = client.post("/api/maps", json={"name": "junk", "format": "map", "data_base64": "not base64!"})
    assert r.status_code == 422 and r.json()["field"] == "data_base64"


def test_upload_names_are_names(client):
    for name in ("../evil", "a/b", "", "plant:3"):
        r = client.post("/api/maps", json={"name": name, "format": "map", "data_base64": b64(b"x")})
        assert r.status_code == 422 and r.json()["field"] == "name", name


def test_trajectory(client):
    r = client.post("/api/trajectory", json={"map": "plant:1", "start": [2, 2], "goal": [98, 98], "explored": True})
    assert r.status_code == 200
    body = r.json()
    traj, plan = body["trajectory"], body["plan"]
    assert traj["status"] == "success" and len(traj["t_s"]) == len(traj["xy_m"]) == len(traj["speed_mps"]) > 2
    assert all(b >= a for a, b in zip(traj["t_s"], traj["t_s"][1:], strict=False))
    assert traj["speed_mps"][0] == 0 and traj["speed_mps"][-1] == 0  # rest to rest
    assert plan["status"] == "success" and traj["travel_time_s"] > 0
    want = pp.plan_trajectory(pp.plant_map(1), (2, 2), (98, 98)).to_record()  # the default planner: any_angle
    assert traj["travel_time_s"] == pytest.approx(want["travel_time_s"]) and traj["xy_m"] == want["xy_m"]
    explored = plan.pop("explored")
    assert strip_times(plan) == strip_times(want["plan"])
    inflated = pp.plant_map(1).inflate(pp.Robot().inflation_m)  # the trajectory's plan is on this map
    np.testing.assert_array_equal(unpack_mask(explored), pp.plan(inflated, (2, 2), (98, 98), "any_angle").explored)
    assert plan["planner"] == "any_angle"
    # any planner by name, with the service's time limit where it has one (any_angle has none)
    for name in ("astar", "any_angle", "theta_star"):
        r = client.post("/api/plan", json={"map": "plant:1", "start": [2, 2], "goal": [98, 98], "planner": name})
        assert r.status_code == 200 and r.json()["status"] == "success", (name, r.text)


def test_mission_orders_stops_and_schedules_them(client):
    stops = [[2, 2], [90, 10], [10, 90], [98, 98]]
    r = client.post("/api/mission", json={"map": "plant:2", "stops": stops, "service_time_s": 20})
    assert r.status_code == 200
    body = r.json()
    # one time budget for the whole route: each leg's search gets what is left of it
    cells = [tuple(s) for s in stops]
    want = plan_route(pp.plant_map(2), cells, optimize_order=True, time_budget_s=10.0, time_limit_s=10.0)
    got, exp = strip_times(body["route"]), strip_times(want.to_record())
    for leg in got["legs"] + exp["legs"] + [got, exp]:
        assert 0 < leg["params"].pop("time_limit_s") <= 10.0
    assert got == exp
    drives = [row for row in body["schedule"] if row["kind"] == "drive"]
    assert [d["leg"] for d in drives] == [0, 1, 2]
    ends = [row["end_s"] for row in body["schedule"]]
    assert body["makespan_s"] == pytest.approx(ends[-1])
    legs = sum(leg.metrics["travel_time_s"] for leg in want.legs)
    assert body["makespan_s"] == pytest.approx(legs + 3 * 20)


def test_mission_stop_limit(client):
    stops = [[2 + i, 2] for i in range(13)]
    r = client.post("/api/mission", json={"map": "plant:2", "stops": stops})
    assert r.status_code == 422 and r.json()["field"] == "stops" and "12" in r.json()["detail"]


TINY_MISSION = {
    "name": "tiny",
    "shift_s": 3600,
    "robots": {"count": 1, "start": [10, 10], "capacity": 2},
    "stations": [{"name": "density", "cell": [90, 90], "service_s": 30}],
    "samples": [
        {"name": "s1", "pickup": [90, 10], "assays": ["density"]},
        {"name": "s2", "pickup": [10, 90], "assays": ["density"]},
    ],
}


def test_sample_mission_is_the_missions_layer_schedule(client):
    from petropath import missions

    r = client.post("/api/mission", json={"map": "plant:1", "mission": TINY_MISSION, "time_limit_s": 5})
    assert r.status_code == 200, r.text
    body = r.json()
    want = missions.solve(missions.from_dict({**TINY_MISSION, "map": {"plant": {"seed": 1}}}), time_limit_s=5)
    assert body["source"] == "petropath.missions.solve"
    assert strip_times(body["schedule"]) == strip_times({**want.to_record(), "solve_time_s": None})
    assert body["schedule"]["status"] == "success" and body["schedule"]["vehicles"] == 1


def test_sample_mission_errors(client):
    bad = {**TINY_MISSION, "map": {"file": "/etc/passwd"}}
    r = client.post("/api/mission", json={"map": "plant:1", "mission": bad})
    assert r.status_code == 422 and r.json()["field"] == "mission" and "mission.map" in r.json()["detail"]
    r = client.post("/api/mission", json={"map": "plant:1", "mission": {**TINY_MISSION, "stations": []}})
    assert r.status_code == 422 and r.json()["field"] == "mission"
    r = client.post("/api/mission", json={"map": "plant:1"})  # neither stops nor mission
    assert r.status_code == 422 and "exactly one of stops" in r.json()["detail"]
    r = client.post("/api/mission", json={"map": "../../etc/passwd", "mission": TINY_MISSION})
    assert r.status_code == 404
    r = client.post("/api/mission", json={"map": "plant:1", "mission": TINY_MISSION, "time_limit_s": 1e4})
    assert r.status_code == 422 and "time_limit_s" in r.json()["detail"]


def test_simulate_is_a_job_with_progress_then_result(client):
    r = client.post("/api/simulate", json={"map": "plant:1", "start": [2, 2], "goal": [98, 98], "temporary": 2})
    assert r.status_code == 202
    job_id = r.json()["id"]
    running = []  # progress seen while running
    for _ in range(600):
        job = client.get(f"/api/jobs/{job_id}").json()
        if job["state"] in ("done", "failed"):
            break
        if job["state"] == "running":
            running.append(job["progress"])
        time.sleep(0.1)
    assert job["state"] == "done", job
    assert job["progress"] == 1.0 and running == sorted(running) and all(0 <= p <= 1 for p in running)
    if len(running) >= 5:  # a run long enough to watch reports how far it got
        assert any(0 < p < 1 for p in running), running
    sim = job["result"]["simulation"]
    assert sim["status"] == "reached" and len(sim["trajectory"]["t"]) == len(sim["trajectory"]["x"]) > 10
    assert job["result"]["temporary"]["n_placed"] == 2
    assert unpack_mask(job["result"]["temporary_mask"]).any()
    assert client.get("/api/jobs/nope").status_code == 404


def test_simulate_a_robot_that_cannot_pivot(client):
    body = {"map": "plant:2", "start": [2, 2], "goal": [98, 98], "temporary": 1, "seed": 2}
    bad = client.post("/api/simulate", json={**body, "robot": {"min_turn_radius_m": -1}})
    assert bad.status_code == 422 and bad.json()["field"] == "robot"
    # above the service's simulated-time limit: refused by name (it was cut to it silently)
    bad = client.post("/api/simulate", json={**body, "time_limit_s": 1e9})
    assert bad.status_code == 422 and bad.json()["field"] == "time_limit_s" and "at most" in bad.json()["detail"]
    r = client.post("/api/simulate", json={**body, "robot": {"min_turn_radius_m": 0.6}, "start_heading_rad": 3.14})
    assert r.status_code == 202
    job = finished_job(client, r.json()["id"])
    assert job["state"] == "done", job
    sim = job["result"]["simulation"]
    assert sim["status"] == "reached" and sim["robot"]["min_turn_radius_m"] == 0.6
    assert sim["trajectory"]["theta"][0] == 3.14 and sim["reverse_time_s"] >= 0
    v, w = np.array(sim["trajectory"]["v"][1:]), np.array(sim["trajectory"]["omega"][1:])
    assert np.all(np.abs(w) <= np.abs(v) / 0.6 + 1e-9)


# ---------------------------------------------------------------------------- errors
def test_start_in_a_wall_is_422_with_the_library_message(client):
    grid = pp.plant_map(1)
    wall = blocked_cell(grid)
    r = post_plan(client, start=wall)
    with pytest.raises(InvalidStart) as exc:
        pp.plan(grid, tuple(wall), (98, 98))
    assert r.status_code == 422 and r.json() == {"detail": str(exc.value), "field": "start"}
    r = client.post("/api/simulate", json={"map": "plant:1", "start": wall, "goal": [98, 98]})
    assert r.status_code == 422 and r.json()["field"] == "start"


def test_bad_fields_are_422_naming_the_field(client):
    cases = {
        "start": {"start": [1]},
        "goal": {"goal": "here"},
        "planner": {"planner": ""},
        "explored": {"explored": "maybe"},
        "bogus": {"bogus": 1},
    }
    for field, change in cases.items():
        r = post_plan(client, **change)
        assert r.status_code == 422, field
        assert r.json()["field"].split(".")[0] == field, (field, r.json())
    r = client.post("/api/plan", json={"start": [1, 1], "goal": [2, 2]})
    assert r.status_code == 422 and r.json()["field"] == "map"


def test_malformed_json_is_422(client):
    r = client.post("/api/plan", content=b'{"map": "plant:1", ', headers={"content-type": "application/json"})
    assert r.status_code == 422 and "json" in r.json()["detail"].lower()


def test_library_rules_are_422_with_their_messages(client):
    r = post_plan(client, planner="nope")
    assert r.status_code == 422 and r.json()["field"] == "planner" and "astar" in r.json()["detail"]
    r = post_plan(client, params={"max_turn_deg": 7})
    assert r.status_code == 422 and r.json()["field"] == "params" and "max_turn_deg" in r.json()["detail"]
    r = post_plan(client, params={"no_such": 1})
    assert r.status_code == 422 and "no_such" in r.json()["detail"]
    r = post_plan(client, params={"time_limit_s": 1e6})
    assert r.status_code == 422 and "time_limit_s" in r.json()["detail"]
    r = post_plan(client, goal=[5000, 5])
    assert r.status_code == 422 and r.json()["field"] == "goal"


def test_unknown_maps_are_404_and_never_leave_the_store(client, store_dir, monkeypatch):
    opened = []
    import petropath.service.store as store_mod

    monkeypatch.setattr(store_mod, "load_map", lambda path, **kw: opened.append(path))
    assert (store_dir.parent / "secret.map").exists()
    for bad in ("../secret", "../../etc/passwd", "/etc/passwd", "secret", "store/../secret", "plant:x", "plant:1:-5"):
        r = post_plan(client, map=bad)
        assert r.status_code == 404 and r.json()["field"] == "map", bad
        assert client.get(f"/api/maps/{bad}").status_code == 404
    assert opened == []
    r = post_plan(client, map="plant:1:9999")  # over the cell limit
    assert r.status_code == 422 and "cells" in r.json()["detail"]
    for bad in ("plant:1:-5", "plant:1:nan", "plant:1:1000000", "plant:1:1e-9"):  # said only "unknown map"
        r = post_plan(client, map=bad)
        assert r.status_code == 404 and "a plant id is plant:SEED[:SIZE_M]" in r.json()["detail"], bad


def test_console_files_stay_in_the_static_folder(client):
    assert client.get("/static/main.js").status_code == 200
    for bad in ("/static/%2e%2e/app.py", "/static/..%2fapp.py", "/static/%2e%2e/%2e%2e/records.py"):
        r = client.get(bad)
        assert r.status_code == 404 and "import" not in r.text, bad


def test_body_over_the_limit_is_413(client):
    big = {"name": "big", "format": "map", "data_base64": "A" * 300_000}
    assert client.post("/api/maps", json=big).status_code == 413

    def chunks():  # no Content-Length: counted as it arrives
        yield b'{"name": "big", "format": "map", "data_base64": "'
        for _ in range(30):
            yield b"A" * 10_000
        yield b'"}'

    r = client.post("/api/maps", content=chunks(), headers={"content-type": "application/json"})
    assert r.status_code == 413


def test_internal_errors_carry_no_traceback(client, monkeypatch):
    def boom(*args):
        raise RuntimeError("secret detail in /srv/app.py line 3")

    monkeypatch.setattr(service_ops, "plan_record", boom)
    r = post_plan(client)
    assert r.status_code == 500 and r.json() == {"detail": "internal error"}
    assert "Traceback" not in r.text and "secret" not in r.text


# ---------------------------------------------------------------------------- token and serve
def test_token_guards_every_api_route():
    app = create_app(ServiceConfig(token=TOKEN))
    with TestClient(app) as c:
        for method, url in (("get", "/api/health"), ("get", "/api/planners"), ("get", "/api/maps/plant:1")):
            assert getattr(c, method)(url).status_code == 401
            assert getattr(c, method)(url, headers={"Authorization": "Bearer wrong"}).status_code == 401
            ok = getattr(c, method)(url, headers={"Authorization": f"Bearer {TOKEN}"})
            assert ok.status_code == 200
        assert c.post("/api/plan", json={}).status_code == 401  # refused before the body is looked at
        assert c.get("/").status_code == 200 and "<canvas" in c.get("/").text  # the console itself is public


def test_serve_refuses_a_public_address_without_token():
    res = CliRunner().invoke(cli, ["serve", "--host", "0.0.0.0"])
    assert res.exit_code == 1 and res.output.strip().startswith("Error: refusing to bind 0.0.0.0 without --token")
    assert len(res.output.strip().splitlines()) == 1


def test_openapi_lists_the_endpoints(client):
    paths = client.get("/openapi.json").json()["paths"]
    for p in ("/api/plan", "/api/trajectory", "/api/mission", "/api/simulate", "/api/maps", "/api/jobs/{job_id}"):
        assert p in paths
    json.dumps(paths)


def test_petropath_serve_runs_uvicorn_with_the_token(tmp_path):
    import socket
    import subprocess
    import sys
    import urllib.error
    import urllib.request

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    cmd = [sys.executable, "-m", "petropath.cli", "serve", "--port", str(port), "--token", TOKEN, "--threads", "1"]
    server = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    url = f"http://127.0.0.1:{port}/api/health"
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                urllib.request.urlopen(url, timeout=2)
            except urllib.error.HTTPError as exc:
                assert exc.code == 401  # up, and refusing a request without the token
                break
            except OSError:
                assert server.poll() is None and time.monotonic() < deadline, "petropath serve did not start"
                time.sleep(0.2)
        req = urllib.request.Request(url, headers={"Authorization": f"Bearer {TOKEN}"})
        assert json.loads(urllib.request.urlopen(req, timeout=10).read())["status"] == "ok"
    finally:
        server.terminate()
        server.wait(10)


def test_trajectory_for_a_robot_that_cannot_pivot(client):
    body = {"map": "plant:3:20", "start": [4, 4], "goal": [196, 196], "planner": "any_angle",
            "robot": {"min_turn_radius_m": 0.6}, "start_heading_rad": 3.0}  # fmt: skip
    r = client.post("/api/trajectory", json=body)
    assert r.status_code == 200, r.text
    traj = r.json()["trajectory"]
    assert traj["status"] == "success" and "Hybrid A*" in traj["reason"]
    assert traj["robot"]["min_turn_radius_m"] == 0.6 and abs(traj["heading_rad"][0] - 3.0) < 1e-9
    want = pp.plan_trajectory(
        pp.plant_map(3, width_m=20, height_m=20), (4, 4), (196, 196), robot=pp.Robot(min_turn_radius_m=0.6),
        planner="any_angle", start_heading_rad=3.0,
    ).to_record()  # fmt: skip
    assert traj["travel_time_s"] == pytest.approx(want["travel_time_s"]) and traj["xy_m"] == want["xy_m"]
    # bad robots and headings: 422 naming the field, never a traceback
    for robot, heading, field, words in (
        ({"radius": 0.2}, None, "robot", "unknown robot field 'radius'"),
        ({"max_speed_mps": -1.0}, None, "robot", "max_speed_mps"),
        ({"radius_m": None}, None, "robot", "radius_m"),  # null only for an optional limit
        ({}, 1.0, "start_heading_rad", "cannot pivot"),
    ):
        r = client.post("/api/trajectory", json={**body, "robot": robot, "start_heading_rad": heading})
        assert r.status_code == 422 and r.json()["field"] == field and words in r.json()["detail"], r.text
    r = client.post("/api/trajectory", json={**body, "robot": {f"f{i}": 1.0 for i in range(17)}})
    assert r.status_code == 422 and r.json()["field"] == "robot"
    # a limit of 1e-320 made the bend radius overflow and corner rounding loop for ever (the
    # service's planning threads froze); 1e-300 divided by zero (a 500)
    for field in ("max_lateral_accel_mps2", "max_total_accel_mps2", "max_yaw_rate_rps", "max_accel_mps2"):
        r = client.post("/api/trajectory", json={**body, "robot": {field: 1e-320}})
        assert r.status_code == 422 and r.json()["field"] == "robot" and field in r.json()["detail"], r.text
    # a robot copied from a record: its optional friction circle is null there
    r = client.post("/api/trajectory", json={**body, "robot": traj["robot"]})
    assert r.status_code == 200 and r.json()["trajectory"]["robot"]["max_total_accel_mps2"] is None, r.text
    r = client.post("/api/trajectory", json={**body, "robot": {**traj["robot"], "max_total_accel_mps2": 0.6}})
    assert r.status_code == 200 and r.json()["trajectory"]["robot"]["max_total_accel_mps2"] == 0.6, r.text


# ---------------------------------------------------------------------------- hostile input (session 19)
# Found by probing the running service with input the suite did not have: each answered a 500, a
# bare 400, took minutes whatever limit it asked for, or quietly took a wrong type for a number.
def test_numbers_too_large_for_a_float_are_422(client):
    huge = 10**400
    r = post_plan(client, params={"max_expansions": huge})
    assert r.status_code == 422 and r.json()["field"] == "params" and "max_expansions" in r.json()["detail"]
    assert len(r.json()["detail"]) < 300  # the 400 digits are not echoed back
    r = client.post("/api/mission", json={"map": "plant:1", "stops": [[2, 2], [huge, 3]]})
    assert r.status_code == 422


def test_image_headers_promising_huge_images_are_422(client):
    for data in (b"P5\n20000 20000\n255\n\0", b"P5\n1000000 1000000\n255\n\0"):
        body = {"name": "bomb", "format": "pgm", "data_base64": base64.b64encode(data).decode()}
        r = client.post("/api/maps", json=body)
        assert r.status_code == 422 and r.json()["field"] == "data_base64", r.text
    r = client.post("/api/maps", json={"name": "junk", "format": "png", "data_base64": "AAAA"})
    assert r.status_code == 422 and "0x" not in r.json()["detail"], r.text  # no object address


def test_work_of_a_planner_without_time_limit_is_capped(client):
    r = post_plan(client, planner="any_angle", params={"exact_cells": 1_000_000})
    assert r.status_code == 422 and r.json()["field"] == "params" and "exact_cells" in r.json()["detail"]
    assert post_plan(client, planner="any_angle", params={"exact_cells": 2048}).status_code == 200


def test_a_route_mission_shares_one_time_budget(client):
    stops = [[2, 2], [90, 10], [10, 90], [98, 98], [7, 80], [37, 5], [68, 50], [40, 30]]
    t0 = time.perf_counter()
    r = client.post("/api/mission", json={
        "map": "plant:1", "stops": stops, "planner": "rrt_star",
        "params": {"max_iterations": 1_000_000, "time_limit_s": 0.5},
    })  # fmt: skip
    took = time.perf_counter() - t0
    assert r.status_code == 200, r.text
    assert took < 5.0  # 56 ordered pairs at 0.5 s each took 67 s for 12 stops before
    assert r.json()["route"]["status"] in ("success", "timeout")


def test_route_budget_in_the_library():
    grid = pp.plant_map(1)
    stops = [(2, 2), (90, 10), (10, 90), (98, 98)]
    r = plan_route(grid, stops, "theta_star", optimize_order=True, time_budget_s=1e-9)
    assert r.status is pp.Status.TIMEOUT and "time budget" in r.reason and not r.success
    ok = plan_route(grid, stops, "theta_star", optimize_order=True, time_budget_s=60.0)
    assert ok.success
    with pytest.raises(pp.InvalidParameter):
        plan_route(grid, stops, time_budget_s=-1)


def test_a_sample_mission_bounds_its_travel_matrix(client):
    from petropath import missions

    m = missions.from_dict({**TINY_MISSION, "map": {"plant": {"seed": 1}}})
    s = missions.solve(m, time_limit_s=5, build_time_limit_s=1e-9)
    assert s.status is pp.Status.TIMEOUT and s.solver == "travel matrix" and "legs" in s.reason
    assert s.to_record()["status"] == "timeout"
    assert missions.solve(m, time_limit_s=5, build_time_limit_s=60).success


def test_jobs_beyond_the_queue_limit_are_429():
    app = create_app(ServiceConfig(max_pending_jobs=2, max_pending_jobs_per_client=2))
    body = {"map": "plant:3:20", "start": [10, 10], "goal": [190, 190], "temporary": 3}
    with TestClient(app, raise_server_exceptions=False) as c:
        codes = [c.post("/api/simulate", json={**body, "seed": i}).status_code for i in range(3)]
        assert codes == [202, 202, 429]
        r = c.post("/api/simulate", json=body)
        assert r.status_code == 429 and "retry" in r.json()["detail"] and r.headers["retry-after"]


def test_one_client_cannot_fill_the_job_queue():
    app = create_app(ServiceConfig(max_pending_jobs=4, max_pending_jobs_per_client=2, job_threads=1))
    body = {"map": "plant:3:20", "start": [10, 10], "goal": [190, 190], "temporary": 3}
    with TestClient(app, raise_server_exceptions=False, client=("10.0.0.1", 1)) as a:
        codes = [a.post("/api/simulate", json={**body, "seed": i}).status_code for i in range(3)]
        assert codes == [202, 202, 429]
        r = a.post("/api/simulate", json=body)
        assert "your jobs" in r.json()["detail"] and r.headers["retry-after"]
        b = TestClient(app, raise_server_exceptions=False, client=("10.0.0.2", 1))
        assert b.post("/api/simulate", json=body).status_code == 202  # another client still gets in
    with pytest.raises(pp.InvalidParameter, match="max_pending_jobs_per_client"):
        ServiceConfig(max_pending_jobs=2, max_pending_jobs_per_client=3)


def test_simulate_refuses_an_unknown_planner_before_making_a_job(client):
    r = client.post("/api/simulate", json={"map": "plant:1", "start": [2, 2], "goal": [98, 98], "planner": "nope"})
    assert r.status_code == 422 and r.json()["field"] == "planner"


def test_default_query_is_on_free_cells(client):
    for blocked in (np.zeros((1, 1), bool), np.zeros((1, 300), bool), np.ones((4, 4), bool)):
        buf = io.BytesIO()
        np.save(buf, blocked)
        body = {"name": f"odd{blocked.shape[0]}x{blocked.shape[1]}{int(blocked.all())}", "format": "npy",
                "data_base64": base64.b64encode(buf.getvalue()).decode()}  # fmt: skip
        meta = client.post("/api/maps", json=body).json()
        for key in ("default_start", "default_goal"):
            cell = meta[key]
            if blocked.all():
                assert cell is None
            else:
                assert 0 <= cell[0] < blocked.shape[1] and 0 <= cell[1] < blocked.shape[0]
    for seed in range(10):
        meta = client.get(f"/api/maps/plant:{seed}:1").json()
        grid = pp.plant_map(seed, width_m=1, height_m=1)
        for key in ("default_start", "default_goal"):
            x, y = meta[key]
            assert not grid.blocked[y, x]


def test_errors_name_the_field_they_are_about(client):
    r = client.get("/api/maps/plant:1:1000")
    assert r.status_code == 422 and r.json()["field"] == "map"
    # a planner parameter that shares a name with a request field elsewhere is still params
    r = post_plan(client, params={"time_limit_s": -1})
    assert r.status_code == 422 and r.json()["field"] == "params"


def test_bodies_that_do_not_parse_are_422_like_every_bad_body(client):
    for raw in (b'{"map": "\xff"}', b"[" * 60_000 + b"]" * 60_000):
        r = client.post("/api/plan", content=raw, headers={"content-type": "application/json"})
        assert r.status_code == 422 and r.json()["field"] == "body" and r.json()["errors"], r.text


def test_wrong_types_are_not_taken_for_numbers(client):
    for body in (
        {"start": [True, True]},
        {"start": ["2", "2"]},
        {"start": [2.0, 2.0]},
        {"explored": "yes"},
    ):
        r = post_plan(client, **body)
        assert r.status_code == 422, (body, r.text)
    r = client.post("/api/trajectory", json={"map": "plant:1", "start": [2, 2], "goal": [98, 98],
                                             "robot": {"radius_m": True}})  # fmt: skip
    assert r.status_code == 422 and r.json()["field"].startswith("robot")
    r = client.post("/api/simulate", json={"map": "plant:1", "start": [2, 2], "goal": [98, 98], "temporary": "3"})
    assert r.status_code == 422 and r.json()["field"] == "temporary"
    assert post_plan(client, params={"max_expansions": 10**6}).status_code == 200  # an int is still a number


def test_get_endpoints_answer_head(client):
    for path in ("/api/health", "/", "/api/maps", "/api/maps/plant:1"):
        r = client.head(path)
        assert r.status_code == 200, path


# ---------------------------------------------------------------------------- a QA pass's findings (session 21)
def test_malformed_json_is_the_body_not_a_field(client):
    r = client.post(
        "/api/plan", content=b'{"map":"plant:3:50","start":[10,10],', headers={"content-type": "application/json"}
    )
    body = r.json()
    assert r.status_code == 422 and body["field"] == "body" and "at character" in body["detail"]


def test_mission_errors_name_the_mission_field(client):
    r = client.post("/api/mission", json={"map": "plant:1", "mission": TINY_MISSION, "time_limit_s": 61.0})
    assert r.status_code == 422 and r.json()["field"] == "time_limit_s"
    big = {**TINY_MISSION, "robots": {**TINY_MISSION["robots"], "capacity": 1e15}}
    r = client.post("/api/mission", json={"map": "plant:1", "mission": big})
    assert r.status_code == 422 and r.json()["field"] == "mission" and "robots.capacity" in r.json()["detail"]
    slow = {**TINY_MISSION, "robots": {**TINY_MISSION["robots"], "robot": {"max_speed_mps": 0}}}
    r = client.post("/api/mission", json={"map": "plant:1", "mission": slow})
    assert r.status_code == 422 and r.json()["field"] == "mission" and "robots.robot" in r.json()["detail"]
    assert "max_speed_mps" in r.json()["detail"]


@pytest.mark.parametrize(
    "extra, kind",
    [
        ({"mission": TINY_MISSION, "planner": "nope"}, "planner"),
        ({"mission": TINY_MISSION, "params": {"bogus": 1}}, "params"),
        ({"mission": TINY_MISSION, "service_time_s": 5.0}, "service_time_s"),
        ({"stops": [[10, 10], [90, 90]], "time_limit_s": 0.001}, "time_limit_s"),
        ({"stops": [[10, 10], [90, 90]], "seed": 3}, "seed"),
    ],
)
def test_mission_fields_of_the_other_kind_are_refused(client, extra, kind):
    r = client.post("/api/mission", json={"map": "plant:1", **extra})
    assert r.status_code == 422 and kind in r.json()["detail"] and "not a field of" in r.json()["detail"]
    assert r.json()["field"] == kind and "Value error" not in r.json()["detail"]  # it said "body"


def test_plant_ids_take_ascii_digits_and_share_one_cache_entry(store_dir):
    app = create_app(ServiceConfig(maps_dir=store_dir, map_cache_size=2))
    with TestClient(app, raise_server_exceptions=False) as c:
        for spelling in ("plant:\u0663:50", "plant:\uff13:50"):  # Arabic-Indic and full-width 3
            assert c.get(f"/api/maps/{spelling}").status_code == 404
        for spelling in ("plant:3:20", "plant:03:20", "plant:3:20.0", "plant:003:20.00"):
            assert c.get(f"/api/maps/{spelling}").status_code == 200
        assert [k for k in app.state.store._cache if k.startswith("plant:3:")] == ["plant:3:20"]


def test_the_bearer_scheme_is_case_insensitive_and_the_token_is_not():
    app = create_app(ServiceConfig(token=TOKEN))
    with TestClient(app) as c:
        for scheme in ("Bearer", "bearer", "BEARER"):
            assert c.get("/api/health", headers={"Authorization": f"{scheme} {TOKEN}"}).status_code == 200
        assert c.get("/api/health", headers={"Authorization": f"Bearer {TOKEN.upper()}"}).status_code == 401
        assert c.get("/api/health", headers={"Authorization": f"Basic {TOKEN}"}).status_code == 401
        assert c.get("/api/health", headers={"Authorization": TOKEN}).status_code == 401


def test_step_cells_names_adaptive_and_lists_its_choices(client):
    query = {"map": "plant:1", "start": [2, 2], "goal": [98, 98]}
    r = client.post("/api/plan", json={**query, "params": {"step_cells": "auto"}})
    assert r.status_code == 422 and "'adaptive'" in r.json()["detail"]
    catalogue = client.get("/api/planners").json()["planners"]
    astar = {p["name"]: p for p in next(x for x in catalogue if x["name"] == "astar")["params"]}
    assert astar["step_cells"]["choices"] == [1, 2, 3, 4, 5, 6, 7, 8, "adaptive"]


def test_a_whole_float_connectivity_is_recorded_as_an_integer(client):
    query = {"map": "plant:1", "start": [2, 2], "goal": [98, 98]}
    r = client.post("/api/plan", json={**query, "params": {"connectivity": 8.0}})
    assert r.status_code == 200 and r.json()["params"]["connectivity"] == 8
    assert isinstance(r.json()["params"]["connectivity"], int)


def test_an_upload_with_cells_below_a_millimetre_is_refused(client):
    text = b"type octile\nheight 5\nwidth 7\nmap\n.......\n.......\n...@...\n.......\n.......\n"
    for res in (1e-9, 1e-300):
        upload = {"name": "tiny9", "format": "map", "resolution_m": res, "data_base64": b64(text)}
        r = client.post("/api/maps", json=upload)
        assert r.status_code == 422 and r.json()["field"] == "resolution_m", r.text


def test_a_job_that_fails_inside_is_logged_and_answers_internal_error(caplog):
    from petropath.service.jobs import JobStore

    def broken(progress):
        raise RuntimeError("a bug")

    jobs = JobStore(threads=1, max_jobs=4, max_pending=4)
    with caplog.at_level("ERROR", logger="petropath.service"):
        job = jobs.submit("test", broken)
        for _ in range(200):
            if jobs.get(job.id).state == "failed":
                break
            time.sleep(0.01)
    assert jobs.get(job.id).error == "internal error"
    assert any("failed" in r.message and r.exc_info for r in caplog.records)


def test_a_body_that_stops_arriving_gets_408():
    import asyncio

    from petropath.service.guard import Guard

    async def app(scope, receive, send):  # reads the whole body, as FastAPI does
        while (await receive()).get("more_body"):
            pass
        await send({"type": "http.response.start", "status": 200, "headers": []})
        await send({"type": "http.response.body", "body": b"{}"})

    sent = []

    async def send(message):
        sent.append(message)

    chunks = [{"type": "http.request", "body": b'{"map": ', "more_body": True}]

    async def receive():  # 8 bytes, then nothing: a client that promised more
        if chunks:
            return chunks.pop()
        await asyncio.sleep(3600)

    scope = {"type": "http", "path": "/api/plan", "headers": [(b"content-length", b"500")]}
    t0 = time.perf_counter()
    asyncio.run(Guard(app, token=None, max_body_bytes=1000, body_timeout_s=0.2)(scope, receive, send))
    assert time.perf_counter() - t0 < 2.0
    assert sent[0]["status"] == 408 and b"not received within 0.2 s" in sent[1]["body"]
