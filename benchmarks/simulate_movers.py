"""DWA among moving people and carts: reach rate, passive safety and the time lost to movers.

On the paper's 100 x 100 plant maps (0.1 m cells), one run per plant seed and mover count: the
default robot (:class:`petropath.Robot`, 0.15 m, 0.5 m/s) drives the corner query while seeded
people (0.25 m, 1.0-1.4 m/s) and carts (0.4 m, 0.6-0.8 m/s) patrol routes across its global
path (:func:`petropath.local.place_moving_obstacles`, half of each count people, the rest
carts; the movers' seed is the plant seed). Per mover count:

* reached, and collided (a contact with a mover while the robot moved: its fault; or a wall),
  each such run listed with whether the mover had just turned round unforeseen;
* contacts at rest (a mover walked into the stopped robot: counted, not a failure), and in how
  many runs;
* the smallest distance between the robot's and a mover's disc while the robot moved;
* the driven time over the same seed's time without movers (median and max, runs reached both
  ways), and the seconds stood still for movers (median per run).

    python benchmarks/simulate_movers.py [--seeds 20] [--counts 0 2 4] [--temporary 0] [--through-walls]

Movers are seen in line of sight only (``SimParams.mover_line_of_sight``, the default);
``--through-walls`` runs the earlier sensor that saw them through equipment.
"""

from __future__ import annotations

import argparse
import re
import time
from collections import Counter

import numpy as np

import petropath as pp
from petropath.cli_trajectory import parse_robot
from petropath.local import SimParams, place_moving_obstacles, place_temporary_obstacles, simulate
from petropath.planners.result import Status


def _run(seed: int, count: int, temporary: int, robot: pp.Robot, params: SimParams):
    grid = pp.plant_map(seed)
    start, goal = pp.plant_query(grid)
    sc = place_temporary_obstacles(grid, start, goal, temporary, seed=seed, robot=robot)
    people = (count + 1) // 2
    crowd = place_moving_obstacles(
        sc.true_map, grid.cells_to_world(sc.reference_path), people=people, carts=count - people, seed=seed,
        robot=robot,
    )
    r = simulate(sc.known_map, start, goal, true_map=sc.true_map, robot=robot, movers=crowd.movers, params=params)
    return r, len(crowd.movers)


def _turned_before(r) -> str:
    """For a run ended by a mover's contact: whether that mover changed its velocity (turned round
    at its route's end) within the robot's reaction and braking time before it, which its
    constant-velocity prediction could not foresee."""
    found = re.search(r"mover (\d+) .* t = ([\d.]+) s", r.reason)
    if found is None:
        return "not a mover"
    m, t = r.movers[int(found.group(1))], float(found.group(2))
    react_s = 2 * r.dwa.dt_s + r.robot.max_speed_mps / r.robot.tangential_accel_mps2()[1]
    v = m.velocity_at(np.linspace(t - react_s, t, 200))
    return "it had turned round unforeseen" if np.ptp(v, axis=0).max() > 1e-9 else "its prediction held"


def table(seeds: list[int], counts: list[int], temporary: int, robot: pp.Robot, params: SimParams) -> None:
    base: dict[int, float] = {}
    print("| movers asked (placed) | reached | collided | other | contacts at rest (runs) | min mover clearance "
          "moving m | driven / without movers (median, max) | stood for movers s (median) | wall s |")  # fmt: skip
    print("|---|---:|---:|---|---:|---:|---|---:|---:|")
    for count in counts:
        statuses: Counter[str] = Counter()
        placed = contacts = runs_contact = 0
        clearance, ratios, waits, faults = [], [], [], []
        t0 = time.perf_counter()
        for seed in seeds:
            r, n = _run(seed, count, temporary, robot, params)
            placed += n
            statuses[r.status.value] += 1
            if r.status is Status.COLLIDED:
                faults.append(f"{seed}: {r.reason}: {_turned_before(r)} within the robot's reaction and braking time")
            contacts += r.contacts_at_rest
            runs_contact += r.contacts_at_rest > 0
            clearance.append(r.min_mover_clearance_m)
            waits.append(r.mover_wait_s)
            if count == 0 and r.reached:
                base[seed] = r.sim_time_s
            elif r.reached and seed in base:
                ratios.append(r.sim_time_s / base[seed])
        wall = time.perf_counter() - t0
        n_runs = len(seeds)
        other = ", ".join(f"{k} {v}" for k, v in sorted(statuses.items()) if k not in ("reached", "collided")) or "-"
        finite = [c for c in clearance if np.isfinite(c)]
        ratio = f"{np.median(ratios):.2f}, {max(ratios):.2f}" if ratios else "-"
        clear = f"{min(finite):.3f}" if finite else "-"
        print(
            f"| {count} ({placed}) | {statuses['reached']}/{n_runs} | {statuses['collided']} | {other} | "
            f"{contacts} ({runs_contact}) | {clear} | {ratio} | {np.median(waits):.1f} | {wall:.0f} |"
        )
        for line in faults:
            print(f"  collided, seed {line}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20, help="plant map seeds 0..N-1")
    ap.add_argument("--counts", type=int, nargs="+", default=[0, 2, 4], help="movers per run (0 first: the baseline)")
    ap.add_argument("--temporary", type=int, default=0, help="temporary obstacles per run as well")
    ap.add_argument("--robot", action="append", default=[], metavar="FIELD=VALUE", help="a robot field (repeatable)")
    ap.add_argument(
        "--through-walls", action="store_true", help="the robot sees movers through walls (mover_line_of_sight=False)"
    )
    args = ap.parse_args()
    counts = sorted(set(args.counts) | {0})
    robot = parse_robot(tuple(args.robot))
    params = SimParams(mover_line_of_sight=not args.through_walls)
    sight = "through walls" if args.through_walls else "in line of sight only"
    print(f"robot: {robot}; plant seeds 0-{args.seeds - 1}, {args.temporary} temporary obstacles; movers seen {sight}")
    table(list(range(args.seeds)), counts, args.temporary, robot, params)


if __name__ == "__main__":
    main()
