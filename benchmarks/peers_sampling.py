"""Sampling planners against OMPL on the same grids and queries; prints a Markdown table.

Run on demand (not part of the test suite)::

    /work/venv/bin/python benchmarks/peers_sampling.py            # full run
    /work/venv/bin/python benchmarks/peers_sampling.py --quick    # a smoke run

What is compared
----------------
petropath's ``rrt``, ``rrt_connect`` and ``rrt_star`` against OMPL's (``pip install ompl``, 2.x
bindings) ``RRT``, ``RRTConnect`` and ``RRTstar`` on the plant maps (``petropath.plant_map(seed)``
with ``petropath.plant_query``) and on Moving AI maps from ``tests/data/movingai`` (a few of
their scenarios). Both sides use the same state space, collision rule and settings:

* states are real ``(x, y)`` in cell units in ``[-0.5, W - 0.5] x [-0.5, H - 0.5]``;
* OMPL's motion validator is a custom :class:`ompl.base.MotionValidator` that calls
  :func:`petropath.geometry.segment_free_kernel` (the exact supercover segment test petropath
  uses), and its state validity checker is the same test on a zero-length segment, so neither
  side samples along edges and both accept exactly the same edges;
* the same range (edge length, ``--step`` cells), goal bias 0.05 (OMPL's RRTConnect has none),
  an exact goal (OMPL threshold 1e-9, petropath ``goal_tolerance_m=0``), no smoothing;
* ``rrt`` / ``rrt_connect``: until the first solution, at most ``--iterations`` samples and
  ``--time-limit`` seconds; ``rrt_star``: exactly ``--star-iterations`` samples for both (OMPL
  through a termination condition counting its loop iterations), so the lengths compare like
  for like.

Caveat for the times: OMPL calls the Python validators through its bindings (roughly a few
microseconds per call), whereas petropath's loop calls the compiled test directly, so the OMPL
times are an upper bound for what OMPL would do with a C++ validator. Success counts only exact,
collision-free solutions (each returned path is rechecked with ``path_is_free``).
"""

from __future__ import annotations

import argparse
import gc
import statistics
import sys
import time
from collections import defaultdict
from pathlib import Path

import numpy as np
from tqdm import tqdm

import petropath as pp
from petropath.geometry import path_is_free, segment_free_kernel
from petropath.metrics import path_length

DATA = Path(__file__).resolve().parents[1] / "tests" / "data" / "movingai"
PLANNERS = {"rrt": "RRT", "rrt_connect": "RRTConnect", "rrt_star": "RRTstar"}

try:  # OMPL is optional: without it the table has petropath only, with a note
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_NONE)
    OMPL_ERROR = ""
except Exception as exc:  # pragma: no cover - depends on the environment
    ob = og = ou = None
    OMPL_ERROR = f"{type(exc).__name__}: {exc}"


def queries(quick: bool) -> list[tuple[str, pp.GridMap, tuple[int, int], tuple[int, int]]]:
    """(label, map, start, goal): plant maps with the corner query, then Moving AI scenarios."""
    out = []
    for seed in (0, 1) if quick else (0, 1, 2):
        grid = pp.plant_map(seed)
        s, g = pp.plant_query(grid)
        out.append((f"plant-{seed}", grid, s, g))
    names = ["arena"] if quick else ["arena", "Berlin_0_256", "random512-10-0"]
    for name in names:
        grid = pp.load_map(DATA / f"{name}.map")
        scen = pp.read_movingai_scen(DATA / f"{name}.map.scen")
        picks = [len(scen) // 2, len(scen) - 1] if not quick else [len(scen) - 1]
        for i in picks:
            out.append((f"{name}#{i}", grid, scen[i].start, scen[i].goal))
    return out


class GridMotionValidator(ob.MotionValidator if ob else object):  # type: ignore[misc]
    """OMPL motion validator: petropath's exact supercover segment test on the grid."""

    def __init__(self, si, blocked: np.ndarray) -> None:
        super().__init__(si)
        self.blocked = blocked

    def checkMotion(self, a, b) -> bool:  # noqa: N802 - OMPL's name
        return bool(segment_free_kernel(self.blocked, a[0], a[1], b[0], b[1]))


def run_ompl(grid, start, goal, planner: str, seed: int, step: float, max_iter: int, time_limit: float, star_iter: int):
    """One OMPL run: (success, time_s, length_cells, iterations)."""
    blocked = grid.blocked
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, -0.5)
    bounds.setHigh(0, grid.width - 0.5)
    bounds.setLow(1, -0.5)
    bounds.setHigh(1, grid.height - 0.5)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(lambda s: bool(segment_free_kernel(blocked, s[0], s[1], s[0], s[1])))
    mv = GridMotionValidator(si, blocked)
    si.setMotionValidator(mv)
    si.setup()
    ou.RNG.setSeed(seed + 1)  # OMPL rejects seed 0
    pdef = ob.ProblemDefinition(si)
    a, b = si.allocState(), si.allocState()
    a[0], a[1] = float(start[0]), float(start[1])
    b[0], b[1] = float(goal[0]), float(goal[1])
    pdef.setStartAndGoalStates(a, b, 1e-9)
    pdef.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
    pl = getattr(og, PLANNERS[planner])(si)
    pl.setRange(step)
    if planner != "rrt_connect":
        pl.setGoalBias(0.05)
    pl.setProblemDefinition(pdef)
    pl.setup()
    count = [0]
    limit = star_iter if planner == "rrt_star" else max_iter
    t0 = time.perf_counter()

    def stop() -> bool:
        count[0] += 1
        return count[0] > limit or (planner != "rrt_star" and time.perf_counter() - t0 > time_limit)

    pl.solve(ob.PlannerTerminationCondition(stop))
    elapsed = time.perf_counter() - t0
    ok, length = False, float("inf")
    if pdef.hasExactSolution():
        pts = np.array([[s[0], s[1]] for s in pdef.getSolutionPath().getStates()])
        ok = path_is_free(blocked, pts) and np.allclose(pts[0], start) and np.allclose(pts[-1], goal)
        length = path_length(pts) if ok else float("inf")
    del pl, pdef, mv, si
    return ok, elapsed, length, min(count[0], limit)


def run_petropath(grid, start, goal, planner: str, seed: int, step: float, max_iter: int, time_limit: float, star_iter):
    """One petropath run: (success, time_s, length_cells, iterations)."""
    kw = {} if planner == "rrt_connect" else {"goal_tolerance_m": 0.0}
    r = pp.plan(
        grid, start, goal, planner=planner, seed=seed, step_m=step * grid.resolution_m,
        max_iterations=star_iter if planner == "rrt_star" else max_iter,
        time_limit_s=None if planner == "rrt_star" else time_limit, **kw,
    )  # fmt: skip
    ok = r.success and path_is_free(grid.blocked, r.path)
    return ok, r.time_s, r.length if ok else float("inf"), r.extra["iterations"]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=5, help="seeds per query and planner")
    ap.add_argument("--step", type=float, default=5.0, help="edge length (range), cells")
    ap.add_argument("--iterations", type=int, default=200_000, help="sample cap for rrt / rrt_connect")
    ap.add_argument("--time-limit", type=float, default=5.0, help="seconds per rrt / rrt_connect run")
    ap.add_argument("--star-iterations", type=int, default=5000, help="samples of every rrt_star run")
    ap.add_argument("--quick", action="store_true", help="two plant maps, one Moving AI query, 2 seeds")
    args = ap.parse_args(argv)
    seeds = 2 if args.quick else args.seeds
    qs = queries(args.quick)
    libs = [("petropath", run_petropath)] + ([("OMPL", run_ompl)] if ob else [])

    # warm up: numba kernels (loaded from cache or compiled) and the validators, outside any timing
    g0, s0, t0 = qs[0][1], qs[0][2], qs[0][3]
    for _lib, fn in libs:
        for planner in PLANNERS:
            fn(g0, s0, t0, planner, 0, args.step, 200, 1.0, 50)

    results: dict[tuple[str, str, str], list[tuple[bool, float, float, int]]] = defaultdict(list)
    jobs = [(q, lib, p, s) for q in qs for lib in libs for p in PLANNERS for s in range(seeds)]
    for (label, grid, start, goal), (lib, fn), planner, seed in tqdm(jobs, desc="runs", file=sys.stderr):
        results[(label, planner, lib)].append(
            fn(grid, start, goal, planner, seed, args.step, args.iterations, args.time_limit, args.star_iterations)
        )
        gc.collect()

    print(
        f"Sampling planners, {seeds} seeds per row; range {args.step:g} cells, goal bias 0.05, exact goal; "
        f"rrt/rrt_connect: first solution (cap {args.iterations} samples, {args.time_limit:g} s); "
        f"rrt_star: {args.star_iterations} samples. Lengths in cells (medians over successful runs).\n"
    )
    if not ob:
        print(f"> OMPL skipped: it did not import ({OMPL_ERROR}). Install with `pip install ompl`.\n")
    print("| query | planner | library | success | median time (ms) | median length | median iterations |")
    print("|---|---|---|---|---|---|---|")
    for label, *_ in qs:
        for planner in PLANNERS:
            for lib, _ in libs:
                runs = results[(label, planner, lib)]
                good = [r for r in runs if r[0]]
                med_t = statistics.median(r[1] for r in runs) * 1e3
                med_l = f"{statistics.median(r[2] for r in good):.2f}" if good else "-"
                med_i = statistics.median(r[3] for r in runs)
                print(
                    f"| {label} | {planner} | {lib} | {len(good)}/{len(runs)} | {med_t:.2f} | {med_l} | {med_i:.0f} |"
                )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
