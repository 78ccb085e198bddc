"""Run trials into tidy records (one flat dict per trial), in parallel processes.

A record holds what was asked (experiment, variant, planner, options, map seed and size, planner
seed) and what came out (status, time, expansions, and every path metric *recomputed from the
returned path* by :mod:`petropath.metrics` and :mod:`petropath.motion`, never copied from the
planner's own bookkeeping). The path itself is kept so that checks and figures can use it.
"""

from __future__ import annotations

import os
import statistics
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

from petropath.api import plan
from petropath.experiments.spec import Trial
from petropath.maps.plant import plant_query
from petropath.metrics import path_metrics
from petropath.robot import Robot
from petropath.trajectory import path_clearance_m, trajectory

__all__ = ["run_trial", "run_trials"]


def _planner_options(trial: Trial) -> dict[str, Any]:
    opts = trial.variant.options_dict()
    if trial.variant.planner in ("rrt", "rrt_connect", "rrt_star"):
        opts.setdefault("seed", trial.seed)
    return opts


def run_trial(trial: Trial) -> dict[str, Any]:
    """Plan one trial ``repeats`` times (same answer each time; the median time is kept)."""
    grid = trial.map.build()
    start, goal = plant_query(grid)
    opts = _planner_options(trial)
    times = []
    result = None
    for _ in range(max(1, trial.repeats)):
        result = plan(grid, start, goal, trial.variant.planner, **opts)
        times.append(result.time_s)
    assert result is not None
    metrics = path_metrics(grid, result.path)
    # the same robot on the smoothed route: rounding never comes closer to an obstacle than the
    # path itself does (the experiment maps are already grown by the paper's safety distance)
    robot = Robot()
    traj_time = float("nan")
    if result.success:
        keep = min(robot.radius_m, path_clearance_m(grid, result.path))
        traj_time = trajectory(grid, result.path, robot, clearance_m=keep).travel_time_s
    time_s = statistics.median(times)
    length_m = metrics["length_m"]
    return {
        "index": trial.index,
        "experiment": trial.experiment,
        "variant": trial.variant.key,
        "label": trial.variant.label,
        "paper_variant": trial.variant.paper,
        "planner": trial.variant.planner,
        "options": dict(opts),
        "map": trial.map.label,
        "map_seed": trial.map.seed,
        "map_size_m": trial.map.size_m,
        "map_cells": grid.width,
        "blocked_fraction": float(grid.blocked.mean()),
        "start": list(start),
        "goal": list(goal),
        "status": result.status.value,
        "reason": result.reason,
        "time_s": time_s,
        "time_runs_s": times,
        "expanded": int(result.expanded),
        "length_cells": metrics["length_cells"],
        "length_m": length_m,
        "turns": metrics["turns"],
        "max_turn_deg": metrics["max_turn_deg"],
        "total_turn_deg": metrics["total_turn_deg"],
        "min_clearance_m": metrics["min_clearance_m"],
        "travel_time_s": metrics["travel_time_s"] if result.success else float("nan"),
        "trajectory_travel_time_s": traj_time,
        "efficiency_m_per_s": length_m / time_s if result.success and time_s > 0 else float("nan"),
        "cost_reported": float(result.cost),
        "path": np.asarray(result.path).tolist(),
    }


def _warm(_: int) -> int:
    # load the compiled kernels in a worker before any timed run
    from petropath.maps.grid import GridMap

    g = GridMap(np.zeros((4, 4), bool))
    plan(g, (0, 0), (3, 3))
    return os.getpid()


def run_trials(
    trials: Iterable[Trial],
    *,
    jobs: int = 1,
    progress: Callable[[Iterable[Any], int], Iterable[Any]] | None = None,
) -> list[dict[str, Any]]:
    """Run every trial (in ``jobs`` processes when > 1); records come back in trial order."""
    todo = list(trials)
    wrap = progress or (lambda it, total: it)
    if jobs <= 1:
        _warm(0)
        records = [run_trial(t) for t in wrap(todo, len(todo))]
    else:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            list(pool.map(_warm, range(jobs)))
            records = list(wrap(pool.map(run_trial, todo, chunksize=1), len(todo)))
    return sorted(records, key=lambda r: r["index"])
