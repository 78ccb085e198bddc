"""``petropath serve`` as a user runs it: uvicorn's process workers each run the app and answer
plans, and the per-client job limit holds against a forged ``X-Forwarded-For``."""

from __future__ import annotations

import contextlib
import json
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from collections.abc import Iterator
from pathlib import Path


def _children(pid: int) -> list[int]:
    text = Path(f"/proc/{pid}/task/{pid}/children").read_text()
    return [int(c) for c in text.split()]


@contextlib.contextmanager
def _serving(*options: str) -> Iterator[tuple[str, subprocess.Popen]]:
    """``petropath serve OPTIONS`` on a free port, once it answers /api/health: (base URL, process)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    cmd = [sys.executable, "-m", "petropath.cli", "serve", "--port", str(port), *options]
    server = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 120  # processes import numpy, numba and the app
        while True:
            try:
                urllib.request.urlopen(f"{base}/api/health", timeout=5).read()
                break
            except (OSError, urllib.error.HTTPError):
                assert server.poll() is None and time.monotonic() < deadline, f"petropath serve {options} did not start"
                time.sleep(0.3)
        yield base, server
    finally:
        server.terminate()
        server.wait(20)


def _post(url: str, body: dict, headers: dict | None = None) -> tuple[int, dict]:
    headers = {"Content-Type": "application/json", **(headers or {})}
    req = urllib.request.Request(url, json.dumps(body).encode(), headers)
    try:
        with urllib.request.urlopen(req, timeout=60) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read())


def test_serve_with_two_worker_processes_answers_health_and_plan():
    with _serving("--workers", "2", "--threads", "1") as (base, server):
        health = json.loads(urllib.request.urlopen(f"{base}/api/health", timeout=5).read())
        assert health["status"] == "ok" and health["threads"] == 1
        # the supervisor runs two worker processes (uvicorn's multiprocess mode, one app each)
        workers = [c for c in _children(server.pid) if "spawn_main" in Path(f"/proc/{c}/cmdline").read_text()]
        assert len(workers) == 2, workers
        body = {"map": "plant:3", "start": [0, 0], "goal": [27, 50], "planner": "astar"}
        for _ in range(4):  # new connections: the kernel spreads them over the workers' shared socket
            status, answer = _post(f"{base}/api/plan", body)
            assert status == 200 and answer["status"] == "success"
            assert answer["path"][0] == [0, 0] and answer["path"][-1] == [27, 50]


def test_a_forged_forwarded_for_does_not_pass_the_per_client_job_limit():
    # uvicorn took X-Forwarded-For from a loopback peer as the client's address: 10 jobs from one
    # client, each "from" another address, were all queued past the limit of 4
    with _serving("--threads", "1") as (base, _):
        body = {"map": "plant:3:20", "start": [10, 10], "goal": [180, 180], "temporary": 3}
        codes = [
            _post(f"{base}/api/simulate", {**body, "seed": i}, {"X-Forwarded-For": f"10.0.0.{i}"})[0] for i in range(5)
        ]
        assert codes == [202, 202, 202, 202, 429], codes
