#!/usr/bin/env python3
"""Trajectory invariants at volume: seeded random maps, robots and queries through
:func:`petropath.plan_trajectory`, every trajectory checked from its samples and the map alone.

Per query ``i`` (``numpy.random.default_rng([seed, i])``): a map (a random grid, 8-40 cells a
side, 0-30 % blocked; rooms of random boxes; or a seeded 10 x 10 m plant map, 0.05-0.2 m cells),
a robot (random limits; half of them cannot pivot, ``min_turn_radius_m`` 0.1-1 m, and half of
those get a random start heading, so both corner rounding and the Hybrid A* routes with
reversing are exercised; half of all get a friction circle, ``max_total_accel_mps2`` 0.05-3
m/s^2, drawn last) and a start and goal among the free cells of the map inflated for the
robot. Outcomes:

* ``ok``: success, and every promise holds (``check_trajectory`` of ``tests/test_trajectory.py``:
  exact clearance against brute force on dense points, speed, reverse speed, acceleration,
  braking, lateral acceleration, the whole acceleration, yaw rate and its rate, curvature within the turning radius,
  heading against the motion, rest at both ends and at every change of direction, samples at most
  half a cell apart, monotone time), starting at the start (with the start heading when given)
  and ending at the goal;
* ``refused``: a status with a reason (``no_path``: too close to an obstacle, no route found);
* ``violation``: a success that breaks a promise (the first few are printed with their query);
* ``crash``: any exception (no query here is invalid input).

    python benchmarks/trajectory_invariants.py --queries 20000 --seed 0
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
from test_trajectory import check_trajectory  # noqa: E402


@functools.lru_cache(maxsize=64)
def _plant(seed: int, res: float) -> pp.GridMap:
    return pp.plant_map(seed, width_m=10, height_m=10, resolution_m=res)


def _scene(seed: int, i: int):
    rng = np.random.default_rng([seed, i])
    kind = ("random", "rooms", "plant")[int(rng.integers(0, 3))]
    res = float(rng.choice([0.05, 0.1, 0.2]))
    if kind == "plant":
        grid = _plant(int(rng.integers(0, 50)), res)
    else:
        h, w = int(rng.integers(8, 41)), int(rng.integers(8, 41))
        if kind == "random":
            blocked = rng.random((h, w)) < rng.uniform(0.0, 0.3)
        else:
            blocked = np.zeros((h, w), bool)
            for _ in range(int(rng.integers(1, 7))):
                y0, x0 = int(rng.integers(0, h)), int(rng.integers(0, w))
                blocked[y0 : y0 + int(rng.integers(1, 9)), x0 : x0 + int(rng.integers(1, 9))] = True
        grid = pp.GridMap(blocked, resolution_m=res)
    car = bool(rng.random() < 0.5)
    robot = pp.Robot(
        radius_m=float(rng.uniform(0.03, 0.3)),
        safety_m=float(rng.uniform(0.0, 0.1)),
        max_speed_mps=float(rng.uniform(0.1, 2.0)),
        max_reverse_speed_mps=float(rng.uniform(0.05, 1.0)),
        max_accel_mps2=float(rng.uniform(0.1, 2.0)),
        max_decel_mps2=float(rng.uniform(0.1, 2.0)),
        max_lateral_accel_mps2=float(rng.uniform(0.05, 2.0)),
        max_yaw_rate_rps=float(rng.uniform(0.2, 3.0)),
        max_yaw_accel_rps2=float(rng.uniform(0.5, 10.0)),
        min_turn_radius_m=float(rng.uniform(0.1, 1.0)) if car else 0.0,
    )
    heading = float(rng.uniform(-math.pi, math.pi)) if car and rng.random() < 0.5 else None
    free = np.argwhere(~grid.inflate(robot.inflation_m).blocked)
    if len(free) < 2:
        return None
    a, b = rng.choice(len(free), 2, replace=False)
    start, goal = (int(free[a][1]), int(free[a][0])), (int(free[b][1]), int(free[b][0]))
    if rng.random() < 0.5:  # a friction circle (drawn last: the scenes without one are those of before)
        robot = dataclasses.replace(robot, max_total_accel_mps2=float(rng.uniform(0.05, 3.0)))
    return kind, grid, robot, start, goal, heading


def _one(seed: int, i: int) -> tuple[str, str, str]:
    """``(group, outcome, detail)`` of query ``i``."""
    scene = _scene(seed, i)
    if scene is None:
        return "none", "skipped", ""
    kind, grid, robot, start, goal, heading = scene
    group = f"{kind}/{'car' if robot.min_turn_radius_m > 0 else 'pivot'}{'+heading' if heading is not None else ''}"
    group += "+circle" if robot.max_total_accel_mps2 is not None else ""
    try:
        tr = pp.plan_trajectory(grid, start, goal, robot=robot, start_heading_rad=heading)
    except Exception:  # noqa: BLE001 - every exception here is a finding
        return group, "crash", f"query {i}: {traceback.format_exc(limit=3)}"
    if not tr.success:
        return group, "refused" if tr.reason else "violation", "" if tr.reason else f"query {i}: no reason"
    try:
        check_trajectory(grid, tr, robot.radius_m)
        assert np.allclose(tr.xy_m[0], grid.cells_to_world([start])[0], atol=1e-9), "start"
        assert np.allclose(tr.xy_m[-1], grid.cells_to_world([goal])[0], atol=1e-9), "goal"
        if heading is not None:
            assert abs((tr.heading_rad[0] - heading + math.pi) % (2 * math.pi) - math.pi) < 1e-9, "heading"
    except AssertionError as e:
        return group, "violation", f"query {i} ({kind}, {start} -> {goal}): {str(e)[:300]}"
    return group, ("ok-hybrid" if "Hybrid A*" in tr.reason else "ok"), ""


def _chunk(seed: int, lo: int, hi: int) -> list[tuple[str, str, str]]:
    return [_one(seed, i) for i in range(lo, hi)]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--queries", type=int, default=20000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--jobs", type=int, default=1)
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    step = 500
    spans = [(args.seed, lo, min(lo + step, args.queries)) for lo in range(0, args.queries, step)]
    if args.jobs > 1:
        with ProcessPoolExecutor(args.jobs) as ex:
            parts = list(ex.map(_chunk, *zip(*spans, strict=True)))
    else:
        parts = [_chunk(*s) for s in spans]
    rows = [r for p in parts for r in p]
    counts: Counter = Counter((g, o) for g, o, _ in rows)
    groups = sorted({g for g, _ in counts})
    outcomes = ["ok", "ok-hybrid", "refused", "violation", "crash", "skipped"]
    print(f"seed {args.seed}, {args.queries} queries, {time.perf_counter() - t0:.0f} s\n")
    print("| group | " + " | ".join(outcomes) + " |")
    print("|---|" + "---:|" * len(outcomes))
    for g in groups:
        print(f"| {g} | " + " | ".join(str(counts[(g, o)]) for o in outcomes) + " |")
    total = Counter(o for _, o, _ in rows)
    print("| **all** | " + " | ".join(f"**{total[o]}**" for o in outcomes) + " |")
    bad = [d for _, o, d in rows if o in ("violation", "crash")]
    for d in bad[:10]:
        print("\n" + d)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
