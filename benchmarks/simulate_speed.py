"""Simulated seconds per wall-clock second of :func:`petropath.local.simulate`.

On the paper's 100 x 100 plant map (0.1 m cells) with temporary obstacles on the global path,
one run per seed, single process. The first run is repeated once beforehand so numba
compilation and caches are excluded. Target: >= 50x faster than real time on one core.

    python benchmarks/simulate_speed.py [--seeds 10] [--temporary 3]
"""

from __future__ import annotations

import argparse

import numpy as np

import petropath as pp
from petropath.local import place_temporary_obstacles, simulate


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10, help="plant map seeds 0..N-1")
    ap.add_argument("--temporary", type=int, default=3, help="temporary obstacles per scenario")
    args = ap.parse_args()
    scenarios = []
    for seed in range(args.seeds):
        grid = pp.plant_map(seed)
        start, goal = pp.plant_query(grid)
        scenarios.append(place_temporary_obstacles(grid, start, goal, args.temporary, seed=seed))
    s0 = scenarios[0]
    simulate(s0.known_map, s0.start, s0.goal, true_map=s0.true_map)  # warm-up: compile and cache
    header = (
        f"{'seed':>4} {'obst':>4} {'status':>8} {'replans':>7} {'driven m':>8} {'sim s':>7} {'wall s':>7} {'x real':>7}"
    )
    print(header)
    print("-" * len(header))
    sims, walls = [], []
    for seed, sc in enumerate(scenarios):
        r = simulate(sc.known_map, sc.start, sc.goal, true_map=sc.true_map)
        sims.append(r.sim_time_s)
        walls.append(r.wall_time_s)
        print(
            f"{seed:>4} {len(sc.obstacles):>4} {r.status.value:>8} {r.replans:>7} {r.driven_length_m:>8.2f} "
            f"{r.sim_time_s:>7.1f} {r.wall_time_s:>7.3f} {r.realtime_factor:>7.0f}"
        )
    factors = np.array(sims) / np.array(walls)
    print("-" * len(header))
    print(
        f"total: {sum(sims):.1f} simulated s in {sum(walls):.2f} wall s = {sum(sims) / sum(walls):.0f}x real time "
        f"(per run: min {factors.min():.0f}x, median {np.median(factors):.0f}x)"
    )


if __name__ == "__main__":
    main()
