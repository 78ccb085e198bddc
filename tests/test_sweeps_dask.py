"""Dask executors: the same records as local processes, and no trial lost when a worker dies.

One LocalCluster (2 worker processes, 1 thread each) serves the module; tests reach it through
its address, as ``--scheduler tcp://...`` would.
"""

from __future__ import annotations

import collections
import json
import os
import signal
import time
from pathlib import Path

import pytest
from distributed import LocalCluster

from petropath.experiments.runner import run_trials
from petropath.experiments.spec import RunConfig, paper_trials
from petropath.sweeps import DaskExecutor, RecordStore, run_tasks
from petropath.sweeps.spec import parse_sweep_spec
from petropath.sweeps.sweep import run_sweep

DATA = Path(__file__).parent / "data" / "movingai"
#: fields that may differ between executors: timings (and nothing else)
TIMING = {"time_s", "time_runs_s", "efficiency_m_per_s"}


@pytest.fixture(scope="module")
def cluster():
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        yield c


def _without_timing(records):
    return [{k: v for k, v in r.items() if k not in TIMING} for r in records]


def test_same_records_on_every_executor(cluster, tmp_path):
    # the paper's experiments: two of them on one small map, every planner family (RRT included)
    cfg = RunConfig(paper_seeds=(2,), extra_seeds=(), large_seeds=(), repeats=1, experiments=("corner", "rrt"))
    trials = paper_trials(cfg)
    serial = run_trials(trials, jobs=1)  # the process pool gives the same: test_experiments
    with DaskExecutor(cluster.scheduler_address) as dask:
        assert dask.workers == 2
        on_dask = run_trials(trials, executor=dask, store=RecordStore(tmp_path / "exp.jsonl"))
    assert len(serial) == len(trials)
    assert _without_timing(serial) == _without_timing(on_dask)
    assert all(r["path"] for r in serial)  # paths compared above are real ones

    # a general sweep: plant and Moving AI maps, corner, random and scen queries
    spec = parse_sweep_spec(
        {
            "seed": 3,
            "planners": [{"planner": "astar", "grid": {"step_cells": [1, 2]}}, {"planner": "rrt_connect"}],
            "maps": [
                {"plant": {"seeds": [0, 1]}, "queries": ["corner", {"random": 2}]},
                {"movingai": str(DATA / "arena.map"), "queries": [{"scen": {"limit": 3}}]},
            ],
        }
    )
    a = run_sweep(spec, tmp_path / "serial")["records"]
    with DaskExecutor(cluster.scheduler_address) as dask:
        b = run_sweep(spec, tmp_path / "dask", executor=dask, batch=3)["records"]
    assert len(a) == spec.n_trials == 27  # 3 variants x (2 plants x 3 queries + 3 scen lines)
    assert _without_timing(a) == _without_timing(b)


def test_experiments_on_a_scheduler_address_then_resumed(cluster, tmp_path):
    from petropath.experiments import run_experiments

    cfg = RunConfig(paper_seeds=(3,), extra_seeds=(), large_seeds=(), repeats=1, experiments=("step",), simulate=False)
    first = run_experiments(tmp_path, cfg, scheduler=cluster.scheduler_address)
    assert first["meta"]["executor"] == {"kind": "dask", "address": cluster.scheduler_address, "workers": 2}
    assert first["meta"]["resumed_trials"] == 0 and len(first["records"]) == 5
    again = run_experiments(tmp_path, cfg, resume=True)  # nothing left to run: every record is kept
    assert again["meta"]["resumed_trials"] == 5 and again["meta"]["executor"]["kind"] == "serial"
    assert again["records"] == first["records"]


def _slow_square(payload):
    """A tiny pure trial that takes long enough to be killed mid-run; marks where it started."""
    i, marks = payload
    Path(marks, f"{i}-{os.getpid()}").touch()
    time.sleep(0.15)
    return {"value": i * i, "pid": os.getpid()}


def test_a_dead_worker_loses_no_trial(cluster, tmp_path):
    marks = tmp_path / "started"
    marks.mkdir()
    tasks = [(f"t{i:02d}", (i, str(marks))) for i in range(12)]
    killed = []

    with DaskExecutor(cluster.scheduler_address) as dask:

        def kill_a_busy_worker(record):
            if killed or len(os.listdir(marks)) < 3:
                return
            pids = dask.client.run(os.getpid)
            busy = [addr for addr, keys in dask.client.processing().items() if keys]
            pid = pids[busy[0]]
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

        with RecordStore(tmp_path / "records.jsonl") as store:
            ran = run_tasks(tasks, _slow_square, executor=dask, store=store, on_record=kill_a_busy_worker)

    assert killed, "the test never killed a worker"
    lines = [json.loads(x) for x in (tmp_path / "records.jsonl").read_text().splitlines()]
    counts = collections.Counter(r["trial_id"] for r in lines)
    assert ran == len(tasks) and sorted(counts) == [t for t, _ in tasks] and set(counts.values()) == {1}
    assert all(r["value"] == int(r["trial_id"][1:]) ** 2 for r in lines)
    # at least one trial started on the killed worker and was finished by another one
    started_on_killed = {int(name.split("-")[0]) for name in os.listdir(marks) if name.endswith(f"-{killed[0]}")}
    finished_elsewhere = {int(r["trial_id"][1:]) for r in lines if r["pid"] != killed[0]}
    assert started_on_killed & finished_elsewhere


def _slow_tenfold(x):
    time.sleep(0.3)
    return 10 * x


def _hundredfold(x):
    return 100 * x


def test_two_clients_with_the_same_trial_keys_get_their_own_results(cluster):
    """Task keys were the trial keys alone: a second client submitting the same keys while the
    first ran got the first one's results (two sweeps swapped records, then a KeyError)."""
    import threading

    items = [(f"trial-{i}", i) for i in range(6)]
    got: dict[str, dict] = {}
    with DaskExecutor(cluster.scheduler_address) as a, DaskExecutor(cluster.scheduler_address) as b:
        t = threading.Thread(target=lambda: got.__setitem__("a", dict(a.run(_slow_tenfold, items))))
        t.start()
        time.sleep(0.1)
        got["b"] = dict(b.run(_hundredfold, items))
        t.join(60)
    assert got["a"] == {k: 10 * v for k, v in items}
    assert got["b"] == {k: 100 * v for k, v in items}


# ---------------------------------------------------------------------------- found by a QA pass (session 20)
def _exit_worker(payload):
    os._exit(3)  # the worker process dies mid-task (the OOM killer, a segfault)


def test_a_trial_whose_workers_keep_dying_is_one_sweep_error():
    """distributed's KilledWorker reached the CLI as a 40-line traceback."""
    import dask

    from petropath.errors import SweepError

    with (
        dask.config.set({"distributed.scheduler.allowed-failures": 0}),
        LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=":0") as c,
        DaskExecutor(c.scheduler_address) as dask_ex,
        pytest.raises(SweepError) as err,
    ):
        list(dask_ex.run(_exit_worker, [("trial-a", 1)]))
    msg = str(err.value)
    assert "\n" not in msg and "trial-a" in msg and "died 1 times" in msg and "--resume" in msg


def test_a_scheduler_without_usable_workers_is_refused_at_connect(tmp_path):
    """No workers, or workers that cannot import petropath, held the sweep for ever."""
    from petropath.errors import SweepError

    hide = tmp_path / "hide_petropath.py"  # a worker preload: petropath is not installed there
    hide.write_text(
        "import sys\n"
        "class _Block:\n"
        "    def find_spec(self, name, path=None, target=None):\n"
        "        if name == 'petropath' or name.startswith('petropath.'):\n"
        "            raise ModuleNotFoundError(f'No module named {name!r}')\n"
        "sys.meta_path.insert(0, _Block())\n"
        "for k in [k for k in sys.modules if k.startswith('petropath')]:\n"
        "    del sys.modules[k]\n"
    )
    with LocalCluster(
        n_workers=0, threads_per_worker=1, processes=True, dashboard_address=":0", preload=[str(hide)]
    ) as c:
        t0 = time.perf_counter()
        with pytest.raises(SweepError, match=r"^the Dask scheduler at '.*' has no workers after 1 s"):
            DaskExecutor(c.scheduler_address, workers_timeout_s=1)
        assert time.perf_counter() - t0 < 15
        c.scale(1)
        c.wait_for_workers(1, timeout=60)
        with pytest.raises(SweepError) as err:
            DaskExecutor(c.scheduler_address, workers_timeout_s=20)
    msg = str(err.value)
    assert "\n" not in msg and c.scheduler_address in msg and "1 of 1 workers cannot import petropath" in msg
