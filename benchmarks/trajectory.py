"""Trajectories against their targets, in one run; prints Markdown tables.

Run on demand (not part of the test suite)::

    .venv/bin/python benchmarks/trajectory.py                 # 50 maps at 10 m, 10 at 50 m
    .venv/bin/python benchmarks/trajectory.py --small 10 --large 3 --repeat 1   # a quick look

Maps: ``petropath.plant_map(seed, width_m=S, height_m=S)`` for seeds ``0..small-1`` at 10 m
(100 x 100 cells) and ``0..large-1`` at 50 m (500 x 500), each with the corner-to-corner query of
``petropath.plant_query``; the default ``Robot()`` (radius 0.15 m, safety 0.05 m, 0.5 m/s).

1. **Lower bound.** ``plan_trajectory`` (default planner) against the physical lower bound: the
   shortest any-angle length on the map inflated by ``inflation_m`` (the ``any_angle`` planner
   when it is registered; otherwise Lazy Theta*'s length, which is *not* below the optimum, so
   the ratio is then an under-estimate and says so) driven at full speed, plus the time to
   accelerate from rest and brake to rest (the closed-form rest-to-rest time of that length).
2. **The same robot driving other planners' paths as they are** (planned on the same inflated
   map): the polyline's travel time (a stop and a pivot at every corner, ``petropath.motion``),
   its turns, and the smoothed trajectory of the same path (``petropath.trajectory``).
3. **Speed.** ``plan_trajectory`` wall time (inflation, planning, rounding, timing, sampling)
   against ``plan(grid, ..., "astar")`` on the raw 500 x 500 maps, best of ``--repeat``,
   interleaved in the same run, for each planner ``plan_trajectory`` is run with
   (``--traj-planners``; the median ratio of per-map ratios is reported).
4. **Safety.** Every trajectory built here: how many come closer to an obstacle centre than
   ``radius_m`` (exact distance on the curve; the target is zero).
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np

import petropath as pp
from petropath.metrics import turn_angles_deg
from petropath.motion import travel_time_s
from petropath.planners.registry import available_planners
from petropath.trajectory.api import DEFAULT_PLANNER

PLANNERS = ("astar", "improved_astar", "theta_star", "rrt_star")


def rest_to_rest(L: float, robot: pp.Robot) -> float:
    v, (a, d) = robot.max_speed_mps, robot.tangential_accel_mps2()
    s_acc, s_dec = v * v / (2 * a), v * v / (2 * d)
    if s_acc + s_dec <= L:
        return v / a + v / d + (L - s_acc - s_dec) / v
    vp = math.sqrt(2 * a * d * L / (a + d))
    return vp / a + vp / d


def best_of(repeat: int, fn, *args, **kwargs):
    best, out = math.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn(*args, **kwargs)
        best = min(best, time.perf_counter() - t0)
    return best, out


def fresh(grid: pp.GridMap) -> pp.GridMap:
    """A copy of the map without any of its caches (inflations, padded arrays)."""
    return pp.GridMap(grid.blocked, grid.resolution_m, grid.origin_m, grid.name, cost=grid.cost)


def med(xs):
    xs = [x for x in xs if x is not None and math.isfinite(x)]
    return statistics.median(xs) if xs else math.nan


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--small", type=int, default=50, help="plant maps at 10 m (seeds 0..N-1)")
    ap.add_argument("--large", type=int, default=10, help="plant maps at 50 m (seeds 0..N-1)")
    ap.add_argument("--repeat", type=int, default=3, help="timed runs per query (best kept)")
    ap.add_argument("--rrt-seed", type=int, default=0, help="seed of rrt_star")
    ap.add_argument(
        "--traj-planners",
        nargs="+",
        default=None,
        help="planners plan_trajectory is run with (default: its default, astar, and any_angle when registered)",
    )
    args = ap.parse_args()
    robot = pp.Robot()
    optimal = "any_angle" if "any_angle" in available_planners() else None
    bound_planner = optimal or "theta_star"
    traj_planners = args.traj_planners or list(
        dict.fromkeys([DEFAULT_PLANNER, "astar"] + ([optimal] if optimal else []))
    )
    # warm up every compiled kernel
    g0 = pp.plant_map(0, width_m=5, height_m=5)
    for name in dict.fromkeys(PLANNERS + tuple(traj_planners)):
        pp.plan(g0.inflate(robot.inflation_m), *pp.plant_query(g0), name)
    pp.plan_trajectory(g0, *pp.plant_query(g0))

    too_close = 0
    built = 0
    print(
        f"robot: {robot}\nplan_trajectory default planner: {DEFAULT_PLANNER}; length bound from: {bound_planner}"
        + ("" if optimal else " (any_angle not registered: the bound is Theta*'s length, not the optimum)")
    )
    sets = [("10 m", 10.0, args.small), ("50 m", 50.0, args.large)]
    table1, drive_rows, speed = [], [], []
    for label, size, n in sets:
        per_traj = {p: {"ratio": [], "time": [], "bound": [], "stops": [], "ok": 0} for p in traj_planners}
        per_planner: dict[str, dict[str, list]] = {
            p: {"poly": [], "turns": [], "smooth": [], "stops": [], "len": []} for p in PLANNERS
        }
        for seed in range(n):
            grid = pp.plant_map(seed, width_m=size, height_m=size)
            s, g = pp.plant_query(grid)
            inflated = grid.inflate(robot.inflation_m)
            ref = pp.plan(inflated, s, g, bound_planner)
            bound = rest_to_rest(ref.length_m, robot) if ref.success else math.nan
            timings = {}
            for tp in traj_planners:
                if size >= 50.0:
                    t_cold, _ = best_of(1, pp.plan_trajectory, fresh(grid), s, g, robot=robot, planner=tp)
                    t_traj, tr = best_of(args.repeat, pp.plan_trajectory, grid, s, g, robot=robot, planner=tp)
                    timings[tp] = (t_traj, tr.plan.time_s if tr.plan is not None else math.nan, t_cold)
                else:
                    tr = pp.plan_trajectory(grid, s, g, robot=robot, planner=tp)
                built += 1
                too_close += bool(tr.success and tr.min_clearance_m < robot.radius_m)
                if not tr.success:
                    continue
                rec = per_traj[tp]
                rec["ok"] += 1
                rec["ratio"].append(tr.travel_time_s / bound)
                rec["time"].append(tr.travel_time_s)
                rec["bound"].append(bound)
                rec["stops"].append(tr.stops)
            if size >= 50.0:
                t_astar, _ = best_of(args.repeat, pp.plan, grid, s, g, "astar")
                t_astar_cold, _ = best_of(1, pp.plan, fresh(grid), s, g, "astar")
                t_inflate, _ = best_of(1, fresh(grid).inflate, robot.inflation_m)
                speed.append((seed, timings, t_astar, t_inflate, t_astar_cold))
            if not ref.success:
                continue
            for name in PLANNERS:
                opts = {"seed": args.rrt_seed} if name == "rrt_star" else {}
                r = pp.plan(inflated, s, g, name, **opts)
                if not r.success:
                    continue
                rec = per_planner[name]
                rec["poly"].append(travel_time_s(r.path, robot, grid.resolution_m))
                rec["turns"].append(len(turn_angles_deg(r.path)))
                sm = pp.trajectory(grid, r.path, robot)
                built += 1
                too_close += bool(sm.success and sm.min_clearance_m < robot.radius_m)
                rec["smooth"].append(sm.travel_time_s)
                rec["stops"].append(sm.stops if sm.success else math.nan)
                rec["len"].append(r.length_m)
        for tp in traj_planners:
            rec = per_traj[tp]
            table1.append(
                f"| {label} | {tp} | {n} | {med(rec['ratio']):.4f} | {max(rec['ratio'], default=math.nan):.4f} | "
                f"{med(rec['time']):.2f} | {med(rec['bound']):.2f} | {med(rec['stops']):.0f} | {rec['ok']}/{n} |"
            )
        drive_rows.append((label, per_planner, med(per_traj[traj_planners[0]]["time"])))

    print("\n## 1. Travel time of plan_trajectory / physical lower bound\n")
    print(
        "| maps | planner | n | median ratio | max ratio | median time (s) | median bound (s) | median stops "
        "| success |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    print("\n".join(table1))

    print("\n## 2. The same robot driving each planner's path (planned on the inflated map)\n")
    print(
        "| maps | planner | n | median length (m) | median turns = stops as is | median time as is (s) | "
        "median time smoothed (s) | median stops smoothed | as is / plan_trajectory |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for label, per_planner, t_best in drive_rows:
        for name in PLANNERS:
            rec = per_planner[name]
            print(
                f"| {label} | {name} | {len(rec['poly'])} | {med(rec['len']):.2f} | {med(rec['turns']):.0f} | "
                f"{med(rec['poly']):.2f} | {med(rec['smooth']):.2f} | {med(rec['stops']):.0f} | "
                f"{med(rec['poly']) / t_best:.3f} |"
            )

    print("\n## 3. Speed on the 500 x 500 maps (same run)\n")
    print(
        "Warm: best of --repeat on the same map object (its inflation for the robot is cached on it); cold: "
        "the first query on a fresh copy of the map (inflation included), against a cold plain A* on another "
        "fresh copy. Ratios are per map, then the median.\n"
    )
    head = " | ".join(f"{tp}: warm (ms) / planning (ms) / warm ratio / cold ratio" for tp in traj_planners)
    print(f"| seed | {head} | inflate cold (ms) | plain A* warm (ms) | plain A* cold (ms) |")
    print("|---|" + "---|" * (len(traj_planners) + 3))

    def cell(tp, x):
        warm, planning, cold = x[1][tp]
        return f"{warm * 1e3:.1f} / {planning * 1e3:.1f} / {warm / x[2]:.2f} / {cold / x[4]:.2f}"

    for x in speed:
        cells = " | ".join(cell(tp, x) for tp in traj_planners)
        print(f"| {x[0]} | {cells} | {x[3] * 1e3:.1f} | {x[2] * 1e3:.1f} | {x[4] * 1e3:.1f} |")
    if speed:
        cells = " | ".join(
            f"{med([x[1][tp][0] for x in speed]) * 1e3:.1f} / {med([x[1][tp][1] for x in speed]) * 1e3:.1f} / "
            f"{med([x[1][tp][0] / x[2] for x in speed]):.2f} / {med([x[1][tp][2] / x[4] for x in speed]):.2f}"
            for tp in traj_planners
        )
        print(
            f"| median | {cells} | {med([x[3] for x in speed]) * 1e3:.1f} | {med([x[2] for x in speed]) * 1e3:.1f} "
            f"| {med([x[4] for x in speed]) * 1e3:.1f} |"
        )

    print(
        f"\n## 4. Safety\n\n{too_close} of {built} trajectories come closer than radius_m "
        f"({robot.radius_m} m) to an obstacle centre."
    )


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
