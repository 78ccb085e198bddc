"""``petropath serve --workers 2``: uvicorn's process workers each run the app and answer plans."""

from __future__ import annotations

import json
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path


def _children(pid: int) -> list[int]:
    text = Path(f"/proc/{pid}/task/{pid}/children").read_text()
    return [int(c) for c in text.split()]


def test_serve_with_two_worker_processes_answers_health_and_plan():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    cmd = [sys.executable, "-m", "petropath.cli", "serve", "--port", str(port), "--workers", "2", "--threads", "1"]
    server = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 120  # two processes import numpy, numba and the app
        while True:
            try:
                health = json.loads(urllib.request.urlopen(f"{base}/api/health", timeout=5).read())
                break
            except (OSError, urllib.error.HTTPError):
                assert server.poll() is None and time.monotonic() < deadline, (
                    "petropath serve --workers 2 did not start"
                )
                time.sleep(0.3)
        assert health["status"] == "ok" and health["threads"] == 1
        # the supervisor runs two worker processes (uvicorn's multiprocess mode, one app each)
        workers = [c for c in _children(server.pid) if "spawn_main" in Path(f"/proc/{c}/cmdline").read_text()]
        assert len(workers) == 2, workers
        body = json.dumps({"map": "plant:3", "start": [0, 0], "goal": [27, 50], "planner": "astar"}).encode()
        for _ in range(4):  # new connections: the kernel spreads them over the workers' shared socket
            req = urllib.request.Request(f"{base}/api/plan", body, {"Content-Type": "application/json"})
            answer = json.loads(urllib.request.urlopen(req, timeout=60).read())
            assert answer["status"] == "success"
            assert answer["path"][0] == [0, 0] and answer["path"][-1] == [27, 50]
    finally:
        server.terminate()
        server.wait(20)
