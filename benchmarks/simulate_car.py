"""Robots that cannot pivot in :func:`petropath.local.simulate`: reach rate, turning-radius
violations, clearance, reversing and driven/planned time; prints a Markdown table.

Run on demand (not part of the test suite)::

    .venv/bin/python benchmarks/simulate_car.py [--seeds 30] [--radii 0 0.5 1.0] [--temporary 1 3]

Per turning radius (0 = the default robot, which pivots) and number of temporary obstacles: plant
seeds ``0..N-1`` (100 x 100 cells of 0.1 m, ``petropath.plant_query``), obstacles placed with the
same seed across the route (:func:`petropath.local.place_temporary_obstacles`). Everything is
computed from the run's record, so the script measures any version of petropath:

* ``violations``: control periods whose command turns tighter than the robot can,
  ``|omega| > |v| / min_turn_radius_m`` (turning at rest included), and runs with any;
* ``min clearance``: the smallest exact distance from the robot centre to a true obstacle centre
  over all runs (the robot radius is 0.15 m);
* ``driven / planned``: the driven time over the first plan's travel time, median and max over the
  runs that reached the goal;
* ``reversing``: runs that drove backwards, and the total seconds.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import petropath as pp
from petropath.local import place_temporary_obstacles, simulate


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=30)
    ap.add_argument("--radii", type=float, nargs="*", default=[0.0, 0.5, 1.0])
    ap.add_argument("--temporary", type=int, nargs="*", default=[1, 3])
    args = ap.parse_args()
    print(f"plant seeds 0..{args.seeds - 1}, petropath from {pp.__file__}\n")
    print(
        "| turn radius m | temporary | reached | statuses otherwise (seeds) | violating periods | runs with "
        "violations | min clearance m | driven / planned (median, max) | runs reversing | reversing s | "
        "replans (median) | wall s |"
    )
    print("|---:|---:|---:|---|---:|---:|---:|---|---:|---:|---:|---:|")
    for radius in args.radii:
        robot = pp.Robot(min_turn_radius_m=radius)
        for n in args.temporary:
            t0 = time.perf_counter()
            reached, others, bad_periods, bad_runs, clear = 0, [], 0, 0, np.inf
            ratios, rev_runs, rev_s, replans = [], 0, 0.0, []
            for seed in range(args.seeds):
                grid = pp.plant_map(seed)
                s, g = pp.plant_query(grid)
                try:
                    sc = place_temporary_obstacles(grid, s, g, n, seed=seed, robot=robot)
                except pp.InvalidParameter:
                    others.append(f"no path ({seed})")
                    continue
                r = simulate(grid, s, g, true_map=sc.true_map, robot=robot)
                v, w = np.asarray(r.v[1:]), np.asarray(r.omega[1:])
                if radius > 0:
                    bad = int(np.count_nonzero(np.abs(w) > np.abs(v) / radius + 1e-9))
                    bad_periods += bad
                    bad_runs += bad > 0
                clear = min(clear, r.min_clearance_m)
                replans.append(r.replans)
                back = float(np.count_nonzero(v < -1e-9)) * r.dwa.dt_s
                rev_runs += back > 0
                rev_s += back
                if r.reached:
                    reached += 1
                    ratios.append(r.time_ratio)
                else:
                    others.append(f"{r.status.value} ({seed})")
            ratio = f"{statistics.median(ratios):.2f}, {max(ratios):.2f}" if ratios else "-"
            print(
                f"| {radius:g} | {n} | {reached}/{args.seeds} | {', '.join(others) or '-'} | "
                f"{bad_periods if radius > 0 else '-'} | {bad_runs if radius > 0 else '-'} | {clear:.4f} | {ratio} | "
                f"{rev_runs} | {rev_s:.1f} | {statistics.median(replans) if replans else 0:g} | "
                f"{time.perf_counter() - t0:.0f} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
