"""Per-request CPU breakdown of ``POST /api/plan`` work, load-independent (``time.thread_time``).

Run on demand (not part of the test suite)::

    .venv/bin/python benchmarks/request_phases.py [--queries 200] [--seed 0]

For seeded astar queries on the five 500 x 500 plant maps of ``benchmarks/serve_load.py`` it
times, per request and in this thread's CPU time (so other load on the machine does not count),
the phases of ``petropath.service.ops.plan_record`` + JSON encoding: the search
(``petropath.plan``), each path metric (``dense_cells``, ``min_clearance_m``, ``turn_angles_deg``,
``path_travel_time_s``), the whole ``to_record`` and ``json.dumps``. The search runs compiled and
releases the GIL; the rest is the Python share that holds it. It prints a Markdown table of
mean ms per request, the GIL-held fraction ``f`` and the throughput bound of one server process
on 2 cores, ``min(2, 1 / f)`` (with ``--server-cpu-ms`` also for the server's measured CPU per request).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

import petropath as pp  # noqa: E402
from petropath import metrics, motion  # noqa: E402
from petropath.planners import grid_planners  # noqa: E402
from serve_load import MAPS, queries  # noqa: E402

KERNEL_S = [0.0]  # thread CPU inside the compiled search (GIL released), summed by the wrapper


def _timed(kernel):
    def run(*args):
        t = time.thread_time()
        try:
            return kernel(*args)
        finally:
            KERNEL_S[0] += time.thread_time() - t

    return run


class _Kernel:
    """The kernel module with its ``grid_search`` timed."""

    def __init__(self, module) -> None:
        self._m = module
        self.grid_search = _timed(module.grid_search)

    def __getattr__(self, name):
        return getattr(self._m, name)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--queries", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--server-cpu-ms", type=float, default=None, help="server CPU ms/request from serve_load")
    args = ap.parse_args()
    grids = {mid: pp.plant_map(s, width_m=50, height_m=50) for s, mid in MAPS}
    bodies = [json.loads(b) for b in queries(args.queries, args.seed)]
    for g in grids.values():  # per-map caches (clearance field) and compiled code warm
        pp.plan(g, (0, 0), (0, 0)) if g.free[0, 0] else None
        _ = g.clearance_cells
    warm = bodies[0]
    r = pp.plan(grids[warm["map"]], tuple(warm["start"]), tuple(warm["goal"]), "astar")
    json.dumps(r.to_record(), allow_nan=False)
    grid_planners.k = _Kernel(grid_planners.k)
    phases = {
        k: 0.0
        for k in (
            "search",
            "dense_cells",
            "min_clearance_m",
            "turn_angles_deg",
            "path_travel_time_s",
            "to_record (all metrics)",
            "json.dumps",
        )
    }
    vertices = 0
    for b in bodies:
        g = grids[b["map"]]
        t = time.thread_time()
        r = pp.plan(g, tuple(b["start"]), tuple(b["goal"]), "astar")
        phases["search"] += time.thread_time() - t
        p = r.path
        vertices += len(p)
        for name, fn in (
            ("dense_cells", lambda p=p: metrics.dense_cells(p)),
            ("min_clearance_m", lambda g=g, p=p: metrics.min_clearance_m(g, p)),
            ("turn_angles_deg", lambda p=p: metrics.turn_angles_deg(p)),
            ("path_travel_time_s", lambda g=g, p=p: motion.path_travel_time_s(g, p)),
        ):
            t = time.thread_time()
            fn()
            phases[name] += time.thread_time() - t
        t = time.thread_time()
        rec = r.to_record()
        phases["to_record (all metrics)"] += time.thread_time() - t
        t = time.thread_time()
        json.dumps(rec, allow_nan=False)
        phases["json.dumps"] += time.thread_time() - t
    n = len(bodies)
    phases = {
        "search: compiled kernel (GIL released)": KERNEL_S[0],
        "search: Python around it": phases["search"] - KERNEL_S[0],
        **phases,
    }
    print(f"{n} astar queries on 500 x 500 plant maps (seed {args.seed}); mean path {vertices / n:.0f} vertices")
    print("\n| phase | CPU ms / request (thread_time) |\n|---|---:|")
    for k, v in phases.items():
        print(f"| {k} | {1e3 * v / n:.3f} |")
    total = (phases["search"] + phases["to_record (all metrics)"] + phases["json.dumps"]) / n
    free = KERNEL_S[0] / n  # the metric kernels are GIL-free too, but counted as held: an upper bound on f
    print(
        f"\nGIL-free search kernel {1e3 * free:.2f} ms of {1e3 * total:.2f} ms CPU per request "
        "(search + to_record + JSON)"
    )
    rows = [("library work only (this process)", total)]
    if args.server_cpu_ms:
        rows.append(("server, measured by serve_load (HTTP, validation included)", args.server_cpu_ms / 1e3))
    print(
        "\n| per request | CPU ms | GIL-held fraction f | throughput bound on 2 cores, one process |"
        "\n|---|---:|---:|---:|"
    )
    for label, cpu in rows:
        f = 1.0 - free / cpu
        # many requests in flight: X <= 2 / cpu (cores) and X <= 1 / (f cpu) (the GIL is one lock), so
        # X / X_1 <= min(2, 1 / f); (Amdahl's 1 / (f + (1 - f) / 2) is one request's latency, not throughput)
        print(f"| {label} | {1e3 * cpu:.2f} | {f:.2f} | {min(2.0, 1.0 / f):.2f}x |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
