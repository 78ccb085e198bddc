"""Per-request CPU breakdown of ``POST /api/plan`` work, load-independent (``time.thread_time``).

Run on demand (not part of the test suite)::

    .venv/bin/python benchmarks/request_phases.py [--queries 200] [--seed 0]

For seeded astar queries on the five 500 x 500 plant maps of ``benchmarks/serve_load.py`` it
times, per request and in this thread's CPU time (so other load on the machine does not count),
the phases of ``petropath.service.ops.plan_record`` + JSON encoding: the search
(``petropath.plan``), each path metric (``dense_cells``, ``min_clearance_m``, ``turn_angles_deg``,
``path_travel_time_s``), the whole ``to_record`` and ``json.dumps``. The search runs compiled and
releases the GIL; the rest is the Python share that holds it. It prints a Markdown table of
mean ms per request and the derived GIL-held fraction and Amdahl speed-up bound on 2 cores.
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
from serve_load import MAPS, queries  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--queries", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    grids = {mid: pp.plant_map(s, width_m=50, height_m=50) for s, mid in MAPS}
    bodies = [json.loads(b) for b in queries(args.queries, args.seed)]
    for g in grids.values():  # per-map caches (clearance field) and compiled code warm
        pp.plan(g, (0, 0), (0, 0)) if g.free[0, 0] else None
        _ = g.clearance_cells
    warm = bodies[0]
    r = pp.plan(grids[warm["map"]], tuple(warm["start"]), tuple(warm["goal"]), "astar")
    json.dumps(r.to_record(), allow_nan=False)
    phases = {k: 0.0 for k in ("search", "dense_cells", "min_clearance_m", "turn_angles_deg",
                               "path_travel_time_s", "to_record (all metrics)", "json.dumps")}
    vertices = 0
    for b in bodies:
        g = grids[b["map"]]
        t = time.thread_time()
        r = pp.plan(g, tuple(b["start"]), tuple(b["goal"]), "astar")
        phases["search"] += time.thread_time() - t
        p = r.path
        vertices += len(p)
        for name, fn in (
            ("dense_cells", lambda: metrics.dense_cells(p)),
            ("min_clearance_m", lambda: metrics.min_clearance_m(g, p)),
            ("turn_angles_deg", lambda: metrics.turn_angles_deg(p)),
            ("path_travel_time_s", lambda: motion.path_travel_time_s(g, p)),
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
    print(f"{n} astar queries on 500 x 500 plant maps (seed {args.seed}); mean path {vertices / n:.0f} vertices")
    print("\n| phase | CPU ms / request (thread_time) |\n|---|---:|")
    for k, v in phases.items():
        print(f"| {k} | {1e3 * v / n:.3f} |")
    search = phases["search"] / n
    held = (phases["to_record (all metrics)"] + phases["json.dumps"]) / n
    frac = held / (search + held)
    print(
        f"\nper request: search {1e3 * search:.2f} ms (GIL released), to_record + JSON {1e3 * held:.2f} ms "
        f"(GIL held outside compiled kernels): GIL-held fraction <= {frac:.2f}; "
        f"one process on 2 cores can reach at most {min(2.0, 1 / frac):.2f}x (Amdahl: the GIL-held part is serial)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
