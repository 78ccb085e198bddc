"""Big maps: plant generation and corner-to-corner search on 4096 x 4096, each in a fresh process.

    python benchmarks/big_maps.py                     # 4096 x 4096, seed 0, 3 runs each
    python benchmarks/big_maps.py --cells 2048 --seeds 0 1 2 --repeat 1

Every measurement runs in its own Python process (``subprocess``), so numba's cached kernels are
loaded from disk as a user's first call would load them (after a warm-up call on a 100 x 100
map, whose time is not counted), and peak resident memory (``resource.getrusage(RUSAGE_SELF)
.ru_maxrss``) is that process's alone: importing petropath, generating the map and, for the
searches, planning across it. Targets (issue 12): generation < 3 s, A* < 1.5 s, JPS < 0.2 s,
peak resident memory < 1 GiB. ``any_angle``'s time includes its one-off map preprocessing (its
corner graph); the note gives that and the same query again on the cached graph. Prints a
Markdown table (median time over runs, max memory).
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import subprocess
import sys
import time

MEASURES = ("import", "generate", "generate+zones", "astar", "jps", "any_angle")
SEARCHES = ("astar", "jps", "any_angle")
TARGETS = {"generate": 3.0, "astar": 1.5, "jps": 0.2}


def child(measure: str, cells: int, seed: int) -> dict:
    """One measurement in this (fresh) process."""
    import resource

    t0 = time.perf_counter()
    import petropath as pp
    from petropath.maps.plant import PAPER_RESOLUTION_M

    out: dict = {"import_s": time.perf_counter() - t0}
    side_m = cells * PAPER_RESOLUTION_M
    if measure != "import":
        small = pp.plant_map(seed)  # warm-up: loads the cached compiled kernels
        if measure in SEARCHES:
            pp.plan(small, *pp.plant_query(small), planner=measure)
        zones = 6 if measure == "generate+zones" else 0
        t0 = time.perf_counter()
        grid = pp.plant_map(seed, width_m=side_m, height_m=side_m, caution_zones=zones)
        out["generate_s"] = time.perf_counter() - t0
        out["shape"] = list(grid.shape)
        out["blocked"] = float(grid.blocked.mean())
        if measure in SEARCHES:
            start, goal = pp.plant_query(grid)
            t0 = time.perf_counter()
            r = pp.plan(grid, start, goal, planner=measure)
            out["plan_s"] = time.perf_counter() - t0  # any_angle: its one-off preprocessing included
            out["status"] = r.status.value
            out["length_m"] = r.length_m
            out["expanded"] = r.expanded
            if measure == "any_angle":
                out["preprocess_s"] = r.extra["preprocess_s"]
                out["graph"] = r.extra["graph"]
                out["again_s"] = pp.plan(grid, start, goal, planner=measure).time_s
    out["maxrss_mib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # KiB on Linux
    return out


def run(measure: str, cells: int, seed: int) -> dict:
    cmd = [sys.executable, __file__, "--child", measure, "--cells", str(cells), "--seeds", str(seed)]
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise SystemExit(f"{measure} (seed {seed}) failed:\n{proc.stderr}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cells", type=int, default=4096, help="map side in cells (default 4096)")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0], help="plant seeds (default 0)")
    ap.add_argument("--repeat", type=int, default=3, help="fresh processes per measurement and seed")
    ap.add_argument("--measures", nargs="+", choices=MEASURES, default=list(MEASURES))
    ap.add_argument("--child", choices=MEASURES, default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        print(json.dumps(child(args.child, args.cells, args.seeds[0])))
        return

    print(
        f"{args.cells} x {args.cells} plant maps, seeds {args.seeds}, {args.repeat} fresh processes each; "
        f"{platform.processor() or platform.machine()}, Python {platform.python_version()}"
    )
    print()
    print("| measure | median s | min s | max s | target s | peak RSS MiB (max) | note |")
    print("|---|---:|---:|---:|---:|---:|---|")
    for measure in args.measures:
        rows = [run(measure, args.cells, seed) for seed in args.seeds for _ in range(args.repeat)]
        key = {"import": "import_s", "generate": "generate_s", "generate+zones": "generate_s"}.get(measure, "plan_s")
        times = [r[key] for r in rows]
        rss = max(r["maxrss_mib"] for r in rows)
        note = ""
        if measure in SEARCHES:
            note = "status " + ",".join(sorted({r["status"] for r in rows}))
            note += f"; length {statistics.median(r['length_m'] for r in rows):.1f} m"
            note += f"; expanded {int(statistics.median(r['expanded'] for r in rows))}"
            if measure == "any_angle":
                pre = statistics.median(r["preprocess_s"] for r in rows)
                note += f"; graph {rows[0]['graph']}, preprocessing {pre:.2f} s"
                note += f", the same query again {statistics.median(r['again_s'] for r in rows) * 1e3:.2f} ms"
        elif measure != "import":
            note = f"blocked {statistics.median(r['blocked'] for r in rows):.1%}"
        target = TARGETS.get(measure.split("+")[0]) if measure != "generate+zones" else None
        print(
            f"| {measure} | {statistics.median(times):.3f} | {min(times):.3f} | {max(times):.3f} | "
            f"{'' if target is None else target} | {rss:.0f} | {note} |"
        )


if __name__ == "__main__":
    main()
