"""Li & Lim PDPTW, 100-task set: `solve_ortools` against the best-known solutions.

    python benchmarks/lilim.py --time-limit-s 60            # the target setting
    python benchmarks/lilim.py --time-limit-s 10 --only lc1  # a subset, a shorter limit

Every solution is re-checked against the raw file (`tests/test_missions_solvers.py::lilim_check`,
written independently of the solver); the table gives vehicles and distance against best-known
(SINTEF, copied in tests/data/lilim/best_known.csv) and the distance gap where vehicles match.
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from petropath.missions.lilim import read_lilim  # noqa: E402
from petropath.missions.ortools_model import solve_ortools  # noqa: E402
from test_missions_solvers import lilim_check  # noqa: E402

DATA = ROOT / "tests" / "data" / "lilim"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--time-limit-s", type=float, default=60.0)
    ap.add_argument("--only", default="", help="instance name prefix")
    ap.add_argument("--names", nargs="*", default=None, help="exactly these instances")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--csv", type=Path, default=None, help="also write the rows here")
    args = ap.parse_args()
    with open(DATA / "best_known.csv") as f:
        bks = {r["instance"]: (int(r["routes"]), float(r["distance"])) for r in csv.DictReader(f)}
    rows = []
    print(f"time limit {args.time_limit_s:g} s per instance, seed {args.seed}")
    print("| instance | vehicles | best-known | distance | best-known | gap % | feasible | time s |")
    print("|---|---|---|---|---|---|---|---|")
    for name in sorted(bks):
        if not name.startswith(args.only) or (args.names is not None and name not in args.names):
            continue
        path = DATA / "instances" / f"{name}.txt"
        t0 = time.perf_counter()
        s = solve_ortools(read_lilim(path), time_limit_s=args.time_limit_s, seed=args.seed)
        wall = time.perf_counter() - t0
        bv, bd = bks[name]
        if s.success:
            v, d = lilim_check(path, s.to_record()["routes"])
            gap = 100.0 * (d / bd - 1.0) if v == bv else float("nan")
        else:
            v, d, gap = -1, float("nan"), float("nan")
        rows.append(dict(instance=name, vehicles=v, bks_vehicles=bv, distance=d, bks_distance=bd, gap_pct=gap,
                         feasible=s.success, time_s=wall))
        print(f"| {name} | {v} | {bv} | {d:.2f} | {bd:.2f} | {gap:.2f} | {s.success} | {wall:.1f} |", flush=True)
    ok = [r for r in rows if r["feasible"]]
    same = [r for r in ok if r["vehicles"] == r["bks_vehicles"]]
    over1 = [r for r in ok if r["vehicles"] == r["bks_vehicles"] + 1]
    worse = [r for r in ok if r["vehicles"] > r["bks_vehicles"] + 1]
    within = [r for r in same if r["gap_pct"] <= 5.0]
    print(f"\n{len(ok)}/{len(rows)} feasible; best-known vehicles on {len(same)}, one above on {len(over1)}, "
          f"more than one above on {len(worse)}; distance within 5 % on {len(within)}/{len(same)} "
          f"of those with best-known vehicles"
          + (f" (median gap {sorted(r['gap_pct'] for r in same)[len(same) // 2]:.2f} %)" if same else ""))
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)


if __name__ == "__main__":
    main()
