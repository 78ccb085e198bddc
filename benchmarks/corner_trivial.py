"""Fixed cost of the corner-constrained search: trivial queries, plain A* against heading-aware A*.

Run on demand (not part of the test suite)::

    .venv/bin/python benchmarks/corner_trivial.py [--seed 1] [--queries 30]

On a 500 x 500 plant map (``plant_map(seed, width_m=50, height_m=50)``), ``--queries`` seeded
start cells each with a free goal 3 cells away; prints the median over queries of the best of 5
``pp.plan`` wall times (warm kernel), for plain A* and for ``max_turn_deg=45`` and
``turn_penalty=1`` (both heading-aware, default heuristic ``grid_distance``), and the ratios.
The target is a ratio <= 3: no per-call work proportional to the states of the whole map.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import petropath as pp


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seed", type=int, default=1, help="plant map seed (default 1)")
    ap.add_argument("--queries", type=int, default=30, help="number of trivial queries (default 30)")
    args = ap.parse_args()
    grid = pp.plant_map(seed=args.seed, width_m=50, height_m=50)
    free = np.argwhere(~grid.blocked)
    rng = np.random.default_rng(args.seed)
    queries = []
    while len(queries) < args.queries:
        y, x = free[rng.integers(len(free))]
        for dx, dy in ((3, 0), (0, 3), (2, 2), (-3, 1)):
            gx, gy = int(x) + dx, int(y) + dy
            if 0 <= gx < grid.width and 0 <= gy < grid.height and not grid.blocked[gy, gx]:
                queries.append(((int(x), int(y)), (gx, gy)))
                break
    variants = {"plain A*": {}, "max_turn_deg=45": {"max_turn_deg": 45}, "turn_penalty=1": {"turn_penalty": 1.0}}
    for kw in variants.values():
        pp.plan(grid, *queries[0], **kw)  # load the kernels
    medians = {}
    for name, kw in variants.items():
        best = []
        for s, g in queries:
            times = []
            for _ in range(5):
                t0 = time.perf_counter()
                pp.plan(grid, s, g, **kw)
                times.append(time.perf_counter() - t0)
            best.append(min(times))
        medians[name] = statistics.median(best) * 1e3
    print(f"plant map seed {args.seed} (500 x 500), {args.queries} queries 3 cells long, seed {args.seed}")
    print("| search | median ms | / plain A* |")
    print("|---|---:|---:|")
    for name, ms in medians.items():
        print(f"| {name} | {ms:.3f} | {ms / medians['plain A*']:.2f} |")


if __name__ == "__main__":
    main()
