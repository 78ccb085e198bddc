"""Run trials into tidy records (one flat dict per trial), on any executor of :mod:`petropath.sweeps`.

A record holds what was asked (experiment, variant, planner, options, map seed and size, planner
seed) and what came out (status, time, expansions, and every path metric *recomputed from the
returned path* by :mod:`petropath.metrics` and :mod:`petropath.motion`, never copied from the
planner's own bookkeeping). The path itself is kept so that checks and figures can use it.

Trials run through :func:`petropath.sweeps.run_tasks`: in this process, a process pool or a Dask
cluster, each record stored as it finishes under a stable :func:`trial_key`, so a run can resume.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Iterable
from typing import Any

import numpy as np

from petropath.api import plan
from petropath.errors import RecordStoreError
from petropath.experiments.spec import Trial
from petropath.maps.plant import plant_query
from petropath.metrics import path_metrics
from petropath.robot import Robot
from petropath.sweeps import Executor, LocalExecutor, RecordStore, run_tasks, trial_id
from petropath.trajectory import path_clearance_m, trajectory

__all__ = ["run_trial", "run_trials", "trial_key"]

#: record fields that are NaN (or inf) when a trial found no path: JSON stores them as null
_FLOAT_FIELDS = (
    "length_cells",
    "length_m",
    "max_turn_deg",
    "total_turn_deg",
    "min_clearance_m",
    "travel_time_s",
    "efficiency_m_per_s",
    "cost_reported",
    "trajectory_travel_time_s",
)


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
        "map_width": grid.width,  # cells (it was "map_cells", the side only)
        "map_height": grid.height,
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
        # a path that does not exist has no turns (it said 0): null / NaN, like its length
        "turns": metrics["turns"] if result.success else None,
        "max_turn_deg": metrics["max_turn_deg"] if result.success else float("nan"),
        "total_turn_deg": metrics["total_turn_deg"] if result.success else float("nan"),
        "min_clearance_m": metrics["min_clearance_m"],
        "travel_time_s": metrics["travel_time_s"] if result.success else float("nan"),
        "trajectory_travel_time_s": float("nan") if traj_time is None else traj_time,
        "efficiency_m_per_s": length_m / time_s if result.success and time_s > 0 else float("nan"),
        "cost_reported": float(result.cost),
        "path": np.asarray(result.path).tolist(),
    }


def trial_key(trial: Trial) -> str:
    """The trial's stable id: everything that decides its result, not its position in the run."""
    return trial_id(
        {
            "experiment": trial.experiment,
            "variant": trial.variant.key,
            "planner": trial.variant.planner,
            "options": _planner_options(trial),
            "map_seed": trial.map.seed,
            "map_size_m": trial.map.size_m,
            "repeats": trial.repeats,
        }
    )


def _revive(record: dict[str, Any], index: int) -> dict[str, Any]:
    # the stored (JSON) form writes NaN as null; the tables expect NaN
    out = dict(record, index=index)
    for k in _FLOAT_FIELDS:
        if out.get(k, 0.0) is None:
            out[k] = math.nan
    return out


def run_trials(
    trials: Iterable[Trial],
    *,
    jobs: int = 1,
    progress: bool = False,
    executor: Executor | None = None,
    store: RecordStore | None = None,
) -> list[dict[str, Any]]:
    """Run every trial not yet in ``store``; records come back in trial order.

    Without ``executor``, ``jobs`` local processes run the trials (1: this process). Without
    ``store``, records are kept in memory only. Refuses a store holding trials of another
    configuration, so a resumed run never mixes two runs.
    """
    todo = list(trials)
    keys = [trial_key(t) for t in todo]
    store = store if store is not None else RecordStore(None)
    foreign = set(store.records) - set(keys)
    if foreign:
        raise RecordStoreError(
            f"{store.path} holds {len(foreign)} records of trials this run does not have: "
            "resume with the same options as the interrupted run, or write to a new folder"
        )
    own = executor is None
    executor = executor or LocalExecutor(jobs)
    try:
        run_tasks(
            list(zip(keys, todo, strict=True)),
            run_trial,
            executor=executor,
            store=store,
            progress=progress,
            desc="experiments",
        )
    finally:
        if own:
            executor.close()
    return [_revive(store.records[k], t.index) for k, t in zip(keys, todo, strict=True)]
