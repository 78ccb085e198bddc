#!/usr/bin/env python3
"""Simulation invariants at volume: seeded random rooms, robots, headings and temporary obstacles
through :func:`petropath.local.simulate`, every run checked from its record alone.

Per run ``i`` (``numpy.random.default_rng([seed, i])``): a room of 25-60 cells a side (0.1 m
cells) with 0-7 random boxes, a robot with random limits (half of them cannot pivot,
``min_turn_radius_m`` 0.2-1.2 m, and 70 % of those get a random start heading), a start and goal
among the free cells of the map inflated for the robot, and 0-2 temporary obstacles placed across
the route. Outcomes: the run's status (``reached``, ``timeout``, ``stuck``; ``collided`` never
occurs unless a promise broke), ``skipped`` (no room or no path for the placement),
``violation`` (a promise of ``run_violations`` in ``tests/test_local_car.py`` broken: speed
both ways, acceleration and braking, a change of direction only through rest, lateral
acceleration, yaw rate, turning radius, start heading, exact clearance at 20 points per period;
the first few are printed) and ``crash`` (any exception).

    python benchmarks/simulate_invariants.py --runs 3000 --seed 0 --jobs 2
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import math
import sys
import time
import traceback
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import petropath as pp  # noqa: E402


def _robot(rng: np.random.Generator, car: bool) -> pp.Robot:
    return pp.Robot(
        radius_m=float(rng.uniform(0.08, 0.2)),
        safety_m=float(rng.uniform(0.0, 0.05)),
        max_speed_mps=float(rng.uniform(0.2, 0.8)),
        max_reverse_speed_mps=float(rng.uniform(0.1, 0.5)),
        max_accel_mps2=float(rng.uniform(0.3, 1.5)),
        max_decel_mps2=float(rng.uniform(0.5, 2.0)),
        max_lateral_accel_mps2=float(rng.uniform(0.2, 1.5)),
        max_yaw_rate_rps=float(rng.uniform(0.8, 2.5)),
        max_yaw_accel_rps2=float(rng.uniform(1.5, 6.0)),
        min_turn_radius_m=float(rng.uniform(0.2, 1.2)) if car else 0.0,
    )


def one_run(i: int, seed: int, time_limit_s: float) -> tuple[str, str, str]:
    """``(group, outcome, note)`` of run ``i``."""
    from helpers import random_boxes, simulate_in_room
    from test_local_car import run_violations

    rng = np.random.default_rng([seed, i])
    side = int(rng.integers(25, 61))
    grid = pp.GridMap(random_boxes(rng, side, side, int(rng.integers(0, 8))), resolution_m=0.1)
    car = bool(rng.random() < 0.5)
    robot = _robot(rng, car)
    heading = float(rng.uniform(-math.pi, math.pi)) if car and rng.random() < 0.7 else None
    group = "car+heading" if heading is not None else ("car" if car else "pivot")
    circle = np.random.default_rng([seed, i, 1])  # its own stream: the runs without one are those of before
    if circle.random() < 0.5:
        robot = dataclasses.replace(robot, max_total_accel_mps2=float(circle.uniform(0.3, 2.0)))
        group += "+circle"
    try:
        run = simulate_in_room(grid, robot, rng, int(rng.integers(0, 3)), i, time_limit_s=time_limit_s, heading=heading)
        if run is None:
            return group, "skipped", ""
        r, sc, dwa = run
        bad = run_violations(r, robot, sc.true_map, dwa, heading)
    except Exception:  # noqa: BLE001 - every exception is a finding here
        return group, "crash", f"run {i}: {traceback.format_exc(limit=3)}"
    if bad:
        return group, "violation", f"run {i}: {bad} ({r.status.value}: {r.reason})"
    return group, r.status.value, ""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=3000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--time-limit-s", type=float, default=40.0)
    args = ap.parse_args()
    t0 = time.perf_counter()
    work = functools.partial(one_run, seed=args.seed, time_limit_s=args.time_limit_s)
    if args.jobs > 1:
        with ProcessPoolExecutor(args.jobs) as ex:
            results = list(ex.map(work, range(args.runs), chunksize=16))
    else:
        results = [work(i) for i in range(args.runs)]
    counts: dict[str, Counter] = {}
    notes = []
    for group, outcome, note in results:
        counts.setdefault(group, Counter())[outcome] += 1
        if note and len(notes) < 10:
            notes.append(note)
    cols = ["reached", "timeout", "stuck", "no_path", "collided", "violation", "crash", "skipped"]
    print(f"seed {args.seed}, {args.runs} runs, time limit {args.time_limit_s:g} s, {time.perf_counter() - t0:.0f} s\n")
    print("| robot | " + " | ".join(cols) + " |")
    print("|---|" + "---:|" * len(cols))
    total = Counter()
    for group in sorted(counts):
        total.update(counts[group])
        print(f"| {group} | " + " | ".join(str(counts[group][c]) for c in cols) + " |")
    print("| **all** | " + " | ".join(f"**{total[c]}**" for c in cols) + " |")
    for note in notes:
        print("\n" + note)


if __name__ == "__main__":
    main()
