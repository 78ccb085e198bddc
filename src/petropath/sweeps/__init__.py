"""Sweeps beyond one machine: executors (process pool, Dask), a resumable record store, sweep specs.

``petropath experiments --scheduler ADDRESS`` and ``petropath sweep SPEC.yaml`` both run through
:func:`run_tasks` on an :class:`Executor` from :func:`open_executor`, storing each record in a
:class:`RecordStore` as the trial finishes, keyed by :func:`trial_id`.
"""

from petropath.sweeps.executors import DaskExecutor, Executor, LocalExecutor, open_executor, warm_kernels
from petropath.sweeps.run import run_tasks
from petropath.sweeps.store import RecordStore, trial_id

__all__ = [
    "Executor",
    "LocalExecutor",
    "DaskExecutor",
    "open_executor",
    "warm_kernels",
    "RecordStore",
    "trial_id",
    "run_tasks",
]
