"""Simulated seconds per wall-clock second of :func:`petropath.local.simulate`, and its reach rate.

On the paper's 100 x 100 plant map (0.1 m cells) with temporary obstacles on the global path,
one run per seed, single process. The first run is repeated once beforehand so numba
compilation and caches are excluded. Target: >= 50x faster than real time on one core.

Then the reach-rate sweep: plant seeds 0..N-1 x {1, 3} temporary obstacles x global planners
{astar, improved_astar}; per configuration how many runs reached the goal, the other statuses
with their seeds, and the smallest exact clearance (distance from the robot centre to the
nearest blocked cell centre of the true map) over every run, against the robot radius.

The robot is :class:`petropath.Robot` with ``--safety-m`` (default 0.05 m, the default robot; a
planning inflation of 0.2 m). A scenario whose fixed map has no global path for this robot counts
as not reached, status ``no path``.

    python benchmarks/simulate_speed.py [--seeds 10] [--temporary 3] [--sweep-seeds 30] [--no-sweep]
                                         [--safety-m 0.05] [--reference trajectory|polyline]

``--reference`` is what the robot tracks: the smoothed trajectory of each global path (default)
or the polyline at top speed (the behaviour before trajectories existed).
"""

from __future__ import annotations

import argparse
import time
from collections import Counter

import numpy as np

import petropath as pp
from petropath.local import ClearanceField, SimParams, place_temporary_obstacles, simulate


def _scenario(seed: int, n: int, planner: str, robot: pp.Robot):
    grid = pp.plant_map(seed)
    start, goal = pp.plant_query(grid)
    try:
        return place_temporary_obstacles(grid, start, goal, n, seed=seed, planner=planner, robot=robot)
    except pp.InvalidParameter:  # no global path for this robot on the fixed map
        return None


def speed_table(n_seeds: int, temporary: int, robot: pp.Robot, params: SimParams) -> None:
    scenarios = [(seed, _scenario(seed, temporary, "astar", robot)) for seed in range(n_seeds)]
    scenarios = [(seed, sc) for seed, sc in scenarios if sc is not None]
    s0 = scenarios[0][1]
    simulate(
        s0.known_map, s0.start, s0.goal, true_map=s0.true_map, robot=robot, params=params
    )  # warm-up: compile and cache
    header = (
        f"{'seed':>4} {'obst':>4} {'status':>8} {'replans':>7} {'driven m':>8} {'planned s':>9} {'sim s':>7} "
        f"{'wall s':>7} {'x real':>7}"
    )
    print(header)
    print("-" * len(header))
    sims, walls = [], []
    for seed, sc in scenarios:
        r = simulate(sc.known_map, sc.start, sc.goal, true_map=sc.true_map, robot=robot, params=params)
        sims.append(r.sim_time_s)
        walls.append(r.wall_time_s)
        print(
            f"{seed:>4} {len(sc.obstacles):>4} {r.status.value:>8} {r.replans:>7} {r.driven_length_m:>8.2f} "
            f"{r.planned_time_s:>9.1f} {r.sim_time_s:>7.1f} {r.wall_time_s:>7.3f} {r.realtime_factor:>7.0f}"
        )
    factors = np.array(sims) / np.array(walls)
    print("-" * len(header))
    print(
        f"total: {sum(sims):.1f} simulated s in {sum(walls):.2f} wall s = {sum(sims) / sum(walls):.0f}x real time "
        f"(per run: min {factors.min():.0f}x, median {np.median(factors):.0f}x)"
    )


def sweep_table(n_seeds: int, robot: pp.Robot, params: SimParams) -> None:
    header = f"{'planner':<15} {'obst':>4} {'reached':>9} {'min clear m':>11} {'x real':>7}  not reached"
    print()
    print(header)
    print("-" * len(header))
    total = n_ok = 0
    for planner in ("astar", "improved_astar"):
        for n in (1, 3):
            statuses: Counter[str] = Counter()
            misses, clear, sims, walls = [], [], 0.0, 0.0
            for seed in range(n_seeds):
                sc = _scenario(seed, n, planner, robot)
                if sc is None:
                    statuses["no path"] += 1
                    misses.append(f"{seed}:no path")
                    continue
                r = simulate(
                    sc.known_map,
                    sc.start,
                    sc.goal,
                    true_map=sc.true_map,
                    planner=planner,
                    robot=robot,
                    params=params,
                )
                statuses[r.status.value] += 1
                if not r.reached:
                    misses.append(f"{seed}:{r.status.value}")
                clear.append(float(ClearanceField(sc.true_map).exact(r.xy, 1.0).min()))
                sims += r.sim_time_s
                walls += r.wall_time_s
            ok = statuses["reached"]
            total += n_seeds
            n_ok += ok
            print(
                f"{planner:<15} {n:>4} {ok:>4}/{n_seeds:<4} {min(clear):>11.4f} {sims / walls:>7.0f}  "
                f"{', '.join(misses) or '-'}"
            )
    print("-" * len(header))
    print(
        f"all: {n_ok}/{total} reached ({100.0 * n_ok / total:.1f}%), robot radius {robot.radius_m} m, "
        f"planning inflation {robot.inflation_m} m"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10, help="plant map seeds 0..N-1 for the speed table")
    ap.add_argument("--temporary", type=int, default=3, help="temporary obstacles per scenario (speed table)")
    ap.add_argument("--sweep-seeds", type=int, default=30, help="plant map seeds 0..N-1 for the reach-rate sweep")
    ap.add_argument("--no-sweep", action="store_true", help="skip the reach-rate sweep")
    ap.add_argument("--safety-m", type=float, default=0.05, help="the robot's safety_m (planning inflation - radius)")
    ap.add_argument(
        "--reference", choices=("trajectory", "polyline"), default="trajectory", help="what the robot tracks"
    )
    args = ap.parse_args()
    robot = pp.Robot(safety_m=args.safety_m)
    params = SimParams(track_trajectory=args.reference == "trajectory")
    print(f"robot: {robot}; tracking the {args.reference}")
    speed_table(args.seeds, args.temporary, robot, params)
    if not args.no_sweep:
        t0 = time.perf_counter()
        sweep_table(args.sweep_seeds, robot, params)
        print(f"sweep wall time {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
