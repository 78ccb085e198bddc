"""Load test of ``petropath serve``: N concurrent clients sending plan requests to a real server.

Run on demand (not part of the test suite)::

    .venv/bin/python benchmarks/serve_load.py                       # 1, 2, 4, 8, 16 clients, 20 s each
    .venv/bin/python benchmarks/serve_load.py --seconds 10 --requests 2000 --threads 2

It starts ``python -m petropath.cli serve`` on a free loopback port (one uvicorn process, its
planning thread pool of ``--threads``), warms it up (every map generated and cached, the compiled
search loaded), then for each client count runs that many client threads for ``--seconds``, each
with its own keep-alive HTTP connection (``http.client``), sending ``POST /api/plan`` with
``astar`` queries drawn (seeded) between free cells of five 500 x 500 plant maps
(``plant:SEED:50``, seeds 1-5). A request counts as an error unless the answer is HTTP 200
with ``"status": "success"`` or ``"no_path"``. It prints a Markdown table: requests, throughput,
its ratio to the 1-client throughput, p50/p95/p99 latency, errors, the server's CPU time per
request and the cores it kept busy (from /proc: robust to other load on the machine), and the
clients' own CPU per request; then sends ``--requests``
more (8 clients) and prints the server's resident memory (VmRSS from /proc) before and after.

Client and server share the machine: the clients' own CPU (small: they read the answers as
bytes and look for the status) counts against the server's.
"""

from __future__ import annotations

import argparse
import http.client
import json
import os
import random
import socket
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np

import petropath as pp

MAPS = [(seed, f"plant:{seed}:50") for seed in range(1, 6)]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def queries(n: int, seed: int) -> list[bytes]:
    """``n`` request bodies between random free cells (seeded), far enough apart to search."""
    rng = random.Random(seed)
    grids = {mid: pp.plant_map(s, width_m=50, height_m=50) for s, mid in MAPS}
    frees = {mid: np.argwhere(g.free) for mid, g in grids.items()}
    out = []
    while len(out) < n:
        mid = rng.choice(list(grids))
        a, b = (frees[mid][rng.randrange(len(frees[mid]))] for _ in range(2))
        if abs(int(a[0]) - int(b[0])) + abs(int(a[1]) - int(b[1])) < 200:
            continue
        body = {"map": mid, "start": [int(a[1]), int(a[0])], "goal": [int(b[1]), int(b[0])], "planner": "astar"}
        out.append(json.dumps(body).encode())
    return out


def _rss_kb(pid: int) -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    return 0


def server_pids(pid: int) -> list[int]:
    """The server and its worker processes (``--workers``)."""
    pids = [pid]
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:  # the parent pid
            pids.append(int(stat.parent.name))
    return pids


def rss_mb(pid: int) -> float:
    """Resident memory of the server and its worker processes, MB."""
    return sum(_rss_kb(p) for p in server_pids(pid)) / 1024


def cpu_s(pid: int) -> float:
    """User + system CPU seconds of the server and its worker processes so far."""
    total = 0
    for p in server_pids(pid):
        try:
            fields = Path(f"/proc/{p}/stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        total += int(fields[11]) + int(fields[12])  # utime, stime (fields 14 and 15 of stat)
    return total / os.sysconf("SC_CLK_TCK")


class Client(threading.Thread):
    def __init__(self, port: int, bodies: list[bytes], stop_at: float | None, count: int | None) -> None:
        super().__init__(daemon=True)
        self.port, self.bodies, self.stop_at, self.count = port, bodies, stop_at, count
        self.latencies: list[float] = []
        self.errors = 0

    def run(self) -> None:
        conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=120)
        headers = {"Content-Type": "application/json"}
        i = 0
        while (self.stop_at is None or time.perf_counter() < self.stop_at) and (self.count is None or i < self.count):
            body = self.bodies[i % len(self.bodies)]
            i += 1
            t0 = time.perf_counter()
            try:
                conn.request("POST", "/api/plan", body, headers)
                resp = conn.getresponse()
                data = resp.read()
                ok = resp.status == 200 and (b'"status": "success"' in data[:40] or b'"status": "no_path"' in data[:40])
            except (OSError, http.client.HTTPException):
                ok = False
                conn.close()
                conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=120)
            self.latencies.append(time.perf_counter() - t0)
            self.errors += not ok
        conn.close()


def run_clients(port: int, bodies: list[bytes], n: int, seconds: float | None, total: int | None):
    stop_at = time.perf_counter() + seconds if seconds else None
    per = None if total is None else -(-total // n)
    clients = [Client(port, bodies[k::n] or bodies, stop_at, per) for k in range(n)]
    t0 = time.perf_counter()
    for c in clients:
        c.start()
    for c in clients:
        c.join()
    wall = time.perf_counter() - t0
    lat = sorted(x for c in clients for x in c.latencies)
    return lat, sum(c.errors for c in clients), wall


def pct(values: list[float], q: float) -> float:
    return values[min(len(values) - 1, int(q * len(values)))] * 1e3 if values else float("nan")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--clients", type=int, nargs="+", default=[1, 2, 4, 8, 16])
    ap.add_argument("--seconds", type=float, default=20.0, help="duration of each client count")
    ap.add_argument("--requests", type=int, default=10_000, help="requests of the memory run (0: skip)")
    ap.add_argument("--threads", type=int, default=None, help="server planning threads (default: cores)")
    ap.add_argument("--workers", type=int, default=1, help="server processes (petropath serve --workers)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()

    port = free_port()
    cmd = [sys.executable, "-m", "petropath.cli", "serve", "--port", str(port), "--workers", str(args.workers)]
    if args.threads:
        cmd += ["--threads", str(args.threads)]
    server = subprocess.Popen(cmd, stdout=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                with socket.create_connection(("127.0.0.1", port), timeout=1):
                    break
            except OSError:
                if time.monotonic() > deadline or server.poll() is not None:
                    raise SystemExit("the server did not start") from None
                time.sleep(0.2)
        bodies = queries(2000, args.seed)
        run_clients(port, bodies, 4 * args.workers, None, 80 * args.workers)  # warm-up: maps cached, kernel loaded
        print(f"machine: {os.cpu_count()} cores (shared); server pid {server.pid}; {len(bodies)} distinct queries")
        print(f"server: {args.workers} uvicorn process(es), planning threads {args.threads or 'default (cores)'}\n")
        print(
            "| clients | requests | throughput req/s | vs 1 client | p50 ms | p95 ms | p99 ms | errors "
            "| server CPU ms/request | server CPU use (cores) | client CPU ms/request |"
        )
        print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
        base = None
        for n in args.clients:
            cpu0, own0 = cpu_s(server.pid), time.process_time()
            lat, errors, wall = run_clients(port, bodies, n, args.seconds, None)
            cpu, own = cpu_s(server.pid) - cpu0, time.process_time() - own0
            tput = len(lat) / wall
            base = base or tput
            print(
                f"| {n} | {len(lat)} | {tput:.1f} | {tput / base:.2f} | {pct(lat, 0.5):.1f} | {pct(lat, 0.95):.1f} "
                f"| {pct(lat, 0.99):.1f} | {errors} | {1e3 * cpu / max(1, len(lat)):.1f} | {cpu / wall:.2f} "
                f"| {1e3 * own / max(1, len(lat)):.1f} |",
                flush=True,
            )
        if args.requests:
            before = rss_mb(server.pid)
            lat, errors, wall = run_clients(port, bodies, 8, None, args.requests)
            after = rss_mb(server.pid)
            print(
                f"\nmemory: server RSS {before:.1f} MB before, {after:.1f} MB after {len(lat)} more requests "
                f"(8 clients, {wall:.0f} s, {errors} errors): growth {after - before:+.1f} MB; "
                f"median latency {statistics.median(lat) * 1e3:.1f} ms"
            )
    finally:
        server.terminate()
        server.wait(10)
    return 0


if __name__ == "__main__":
    sys.exit(main())
