"""The sweep loop: skip what is done, run the rest on an executor, store each record as it lands.

:func:`run_tasks` is the one loop behind ``petropath experiments`` and ``petropath sweep``: the
caller gives ``(trial_id, payload)`` tasks and a pure ``fn(payload) -> record``; trials already in
the :class:`~petropath.sweeps.store.RecordStore` are skipped, the others run on the executor (in
batches of ``batch`` trials per task, to amortise a cluster's per-task overhead on tiny trials),
and every finished record is appended to the store at once, with a progress bar over the
futures as they complete.
"""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable, Iterable, Sequence
from typing import Any

from petropath.errors import InvalidParameter
from petropath.sweeps.executors import Executor
from petropath.sweeps.store import ID_FIELD, RecordStore

__all__ = ["run_tasks"]

Task = tuple[str, Any]


def _run_batch(fn: Callable[[Any], dict[str, Any]], batch: list[Task]) -> list[tuple[str, dict[str, Any]]]:
    return [(tid, fn(payload)) for tid, payload in batch]


def _batches(tasks: list[Task], size: int) -> Iterable[tuple[str, list[Task]]]:
    for i in range(0, len(tasks), size):
        chunk = tasks[i : i + size]
        yield chunk[0][0], chunk


def run_tasks(
    tasks: Sequence[Task],
    fn: Callable[[Any], dict[str, Any]],
    *,
    executor: Executor,
    store: RecordStore,
    batch: int = 1,
    progress: bool = False,
    desc: str = "trials",
    on_record: Callable[[dict[str, Any]], None] | None = None,
) -> int:
    """Run every task whose id is not in ``store`` yet; return how many were run now.

    Parameters
    ----------
    tasks : sequence of (str, object)
        ``(trial_id, payload)``; a repeated id is run once.
    fn : callable
        Pure and picklable: ``fn(payload)`` returns the trial's record (a flat dict). It must not
        depend on where it runs, so that a task retried elsewhere gives the same record.
    executor : Executor
        Where to run (see :func:`petropath.sweeps.open_executor`).
    store : RecordStore
        Where records go, as they finish; its ``trial_id`` field is set from the task.
    batch : int
        Trials per submitted task (>= 1).
    progress : bool
        Show a tqdm bar on stderr (starting at the number already done).
    on_record : callable, optional
        Called with each new record after it is stored.
    """
    if not isinstance(batch, int) or isinstance(batch, bool) or batch < 1:
        raise InvalidParameter(f"batch must be an integer >= 1, got {batch!r}")
    unique: dict[str, Any] = {}
    for tid, payload in tasks:
        unique.setdefault(tid, payload)
    todo = [(tid, p) for tid, p in unique.items() if tid not in store]
    from tqdm import tqdm

    ran = 0
    with tqdm(
        total=len(unique),
        initial=len(unique) - len(todo),
        desc=desc,
        unit="trial",
        file=sys.stderr,
        disable=not progress,
    ) as bar:
        for _, results in executor.run(functools.partial(_run_batch, fn), _batches(todo, batch)):
            for tid, record in results:
                if store.add({ID_FIELD: tid, **record}):
                    ran += 1
                    if on_record is not None:
                        on_record(store.records[tid])
                bar.update(1)
    return ran
