"""Robots that cannot pivot: corner rounding alone against rounding plus the Hybrid A* routes with
reversing (``petropath.trajectory.hybrid``); prints Markdown tables.

Run on demand (not part of the test suite)::

    .venv/bin/python benchmarks/hybrid.py --plants 20 --radii 0.4 0.8

Per plant map (``petropath.plant_map(seed, width_m=S, height_m=S)``, ``--size-m S``, 50 m = 500 x 500 cells, query
``petropath.plant_query``) and turning radius: ``rounding`` is :func:`petropath.trajectory` on the
any_angle path planned on the inflated map (what ``plan_trajectory`` returned before the Hybrid A*
fallback), ``hybrid`` is :func:`petropath.plan_trajectory`. With ``--headings`` the start heading
is fixed (seeded, uniform), which only the Hybrid A* honours. Times are wall clock of one call
after a warm-up, against plain A* on the same map in the same run (cold: the map's first query,
its preprocessing included; warm: the same query again); travel times against the
rest-to-rest bound of the straight line (top speed, accelerating from and braking to rest) and
against the same robot able to pivot (``min_turn_radius_m=0``, its rounded any-angle route).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import statistics
import time

import numpy as np

import petropath as pp
from petropath.trajectory import plan_trajectory, trajectory


def rest_to_rest_s(length_m: float, robot: pp.Robot) -> float:
    v, (a, d) = robot.max_speed_mps, robot.tangential_accel_mps2()
    ramp = v * v / (2 * a) + v * v / (2 * d)
    if length_m >= ramp:
        return length_m / v + v / (2 * a) + v / (2 * d)
    peak = math.sqrt(2 * length_m * a * d / (a + d))
    return peak / a + peak / d


def med(xs: list[float]) -> str:
    return f"{statistics.median(xs):.2f}" if xs else "-"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--plants", type=int, default=20)
    ap.add_argument("--radii", type=float, nargs="*", default=[0.4, 0.8])
    ap.add_argument("--headings", action="store_true", help="also fix a seeded random start heading")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--size-m", type=float, default=50.0,
        help="plant map side in metres (0.1 m cells; 38.4 gives the 147k cells of Smac's documented map)",
    )
    args = ap.parse_args()
    grid0 = pp.plant_map(1, width_m=10, height_m=10)
    s0, g0 = pp.plant_query(grid0)
    plan_trajectory(grid0, s0, g0, robot=pp.Robot(min_turn_radius_m=0.4), start_heading_rad=0.0)  # compile
    rng = np.random.default_rng(args.seed)
    print(f"seed {args.seed}, plants 1..{args.plants}, {args.size_m:g} m maps\n")
    print(
        "| radius m | start heading | rounding ok | with Hybrid A* ok | Hybrid A* routes | cusps (max) "
        "| Hybrid A* time / A* (median) | warm: time / A* (median) | warm: ms (median) "
        "| travel time / bound (median, Hybrid A* routes) "
        "| travel time / a pivoting robot's (median, Hybrid A* routes) |"
    )
    print("|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for radius in args.radii:
        robot = pp.Robot(min_turn_radius_m=radius)
        for fixed in [False, True] if args.headings else [False]:
            n_round = n_ok = n_hyb = 0
            cusps, ratios, bounds, pivoting, warm, warm_ms = [], [], [], [], [], []
            for seed in range(1, args.plants + 1):
                grid = pp.plant_map(seed, width_m=args.size_m, height_m=args.size_m)
                s, g = pp.plant_query(grid)
                heading = float(rng.uniform(-math.pi, math.pi)) if fixed else None
                inflated = grid.inflate(robot.inflation_m)
                path = pp.plan(inflated, s, g, "any_angle").path
                n_round += bool(trajectory(grid, path, robot)) and not fixed
                t0 = time.perf_counter()
                pp.plan(grid, s, g, "astar")
                t_a = time.perf_counter() - t0
                t0 = time.perf_counter()
                tr = plan_trajectory(grid, s, g, robot=robot, start_heading_rad=heading)
                t_h = time.perf_counter() - t0
                # warm: the same query again, the map's preprocessing (inflation, any_angle's graph) cached
                t0 = time.perf_counter()
                plan_trajectory(grid, s, g, robot=robot, start_heading_rad=heading)
                t_warm = time.perf_counter() - t0
                t0 = time.perf_counter()
                pp.plan(grid, s, g, "astar")
                t_a_warm = time.perf_counter() - t0
                n_ok += tr.success
                if tr.success and "Hybrid A*" in tr.reason:
                    n_hyb += 1
                    moving = np.sign(tr.speed_mps[tr.speed_mps != 0])
                    cusps.append(int(np.count_nonzero(moving[1:] != moving[:-1])))
                    ratios.append(t_h / t_a)
                    warm.append(t_warm / t_a_warm)
                    warm_ms.append(1e3 * t_warm)
                    straight = float(np.hypot(*(np.subtract(g, s)))) * grid.resolution_m
                    bounds.append(tr.travel_time_s / rest_to_rest_s(straight, robot))
                    free = dataclasses.replace(robot, min_turn_radius_m=0.0)
                    pivoting.append(tr.travel_time_s / plan_trajectory(grid, s, g, robot=free).travel_time_s)
            print(
                f"| {radius:g} | {'fixed' if fixed else 'free'} | {n_round if not fixed else '-'}/{args.plants} "
                f"| {n_ok}/{args.plants} | {n_hyb} | {max(cusps, default=0)} | {med(ratios)} | {med(warm)} "
                f"| {med(warm_ms)} | {med(bounds)} "
                f"| {med(pivoting)} |"
            )


if __name__ == "__main__":
    main()
