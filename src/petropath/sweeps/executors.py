"""Where trials run: this process, a local process pool, or a Dask distributed cluster.

Every executor has one job: take ``(key, payload)`` items and a pure function, and yield
``(key, result)`` pairs *as they finish* (any order), so that the caller can store each record the
moment it exists. A bounded number of tasks is in flight at a time (``window``), so a sweep of a
million trials never holds a million futures.

* :class:`LocalExecutor` with ``jobs == 1`` runs in this process (tests, debugging);
* :class:`LocalExecutor` with ``jobs > 1`` runs a :class:`concurrent.futures.ProcessPoolExecutor`
  (the default of ``petropath experiments``);
* :class:`DaskExecutor` submits to ``dask.distributed.Client(address)``, or to a fresh
  ``LocalCluster`` for the address ``"local"``. Dask is an optional dependency
  (``pip install 'petropath[dask]'``), imported only here and only when asked for.

When a Dask worker dies, the scheduler reschedules the tasks it held on the other workers (up to
``distributed.scheduler.allowed-failures`` times per task), so a run completes without losing a
trial; because tasks are pure and results are keyed, a task computed twice is stored once. A
task whose workers die more often than that is one :class:`SweepError` (the records so far are
kept for ``--resume``). At connect time the executor waits a bounded time for a first worker and
checks that every worker imports petropath (a scheduler without usable workers hung the sweep).
On Linux, process-pool workers die with their parent (``PR_SET_PDEATHSIG``), not orphaned.
"""

from __future__ import annotations

import functools
import os
import sys
import uuid
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from petropath._validate import show as _show
from petropath.errors import InvalidParameter, SweepError

__all__ = ["Executor", "LocalExecutor", "DaskExecutor", "open_executor", "warm_kernels"]

Item = tuple[str, Any]

#: how long a Dask executor waits at connect time for a first worker (and for every worker to
#: answer the import check), seconds
WORKERS_TIMEOUT_S = 30.0


@functools.cache
def warm_kernels() -> int:
    """Load the compiled search kernels in this process once, before any timed trial.

    Cached per process: a worker that joins (or restarts) mid-run warms on its first task.
    Returns the process id (handy for tests that need a worker's pid).
    """
    import numpy as np

    from petropath.api import plan
    from petropath.maps.grid import GridMap

    plan(GridMap(np.zeros((4, 4), bool)), (0, 0), (3, 3))
    return os.getpid()


def _die_with_parent(parent_pid: int) -> None:
    """A pool worker's initializer: on Linux, ask the kernel to SIGKILL this process when its
    parent dies (``PR_SET_PDEATHSIG``); a SIGKILLed sweep left its workers running, orphaned.
    Elsewhere (no ``prctl``) it does nothing."""
    if not sys.platform.startswith("linux"):
        return
    import ctypes
    import signal

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    except (OSError, AttributeError):  # no libc with prctl: workers outlive a killed parent, as before
        return
    if os.getppid() != parent_pid:  # the parent died before the call: nobody will signal us
        os._exit(1)


_PR_SET_PDEATHSIG = 1  # linux/prctl.h


def _petropath_version() -> str:
    """petropath's version, on a worker (see :meth:`DaskExecutor._check_workers`)."""
    import petropath

    return petropath.__version__


def _call(fn: Callable[[Any], Any], payload: Any) -> Any:
    warm_kernels()
    return fn(payload)


class Executor:
    """Base class: ``run(fn, items)`` yields ``(key, fn(payload))`` as tasks finish."""

    kind = "base"
    workers = 1

    def run(self, fn: Callable[[Any], Any], items: Iterable[Item]) -> Iterator[Item]:  # pragma: no cover
        raise NotImplementedError

    def describe(self) -> dict[str, Any]:
        """What ran the trials, for the run's metadata (never part of a trial's record)."""
        return {"kind": self.kind, "workers": self.workers}

    def close(self) -> None:
        """Release processes or the cluster connection."""

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class LocalExecutor(Executor):
    """This process (``jobs == 1``) or a pool of ``jobs`` worker processes."""

    def __init__(self, jobs: int = 1, *, window: int | None = None):
        if not isinstance(jobs, int) or isinstance(jobs, bool) or jobs < 1:
            raise InvalidParameter(f"jobs must be an integer >= 1, got {jobs!r}")
        self.workers = jobs
        self.kind = "serial" if jobs == 1 else "processes"
        self.window = window or 4 * jobs
        self._pool: ProcessPoolExecutor | None = None

    def run(self, fn: Callable[[Any], Any], items: Iterable[Item]) -> Iterator[Item]:
        if self.workers == 1:
            for key, payload in items:
                yield key, _call(fn, payload)
            return
        if self._pool is None:
            self._pool = ProcessPoolExecutor(
                max_workers=self.workers, initializer=_die_with_parent, initargs=(os.getpid(),)
            )
        pending: dict[Any, str] = {}
        it = iter(items)
        exhausted = False
        while True:
            while not exhausted and len(pending) < self.window:
                try:
                    key, payload = next(it)
                except StopIteration:
                    exhausted = True
                    break
                pending[self._pool.submit(_call, fn, payload)] = key
            if not pending:
                return
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                key = pending.pop(fut)
                try:
                    result = fut.result()
                except BrokenProcessPool as exc:  # a worker was killed (the OOM killer, a signal)
                    raise SweepError(
                        f"a worker process died ({exc}); the records so far are kept: continue with --resume"
                    ) from None
                yield key, result

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None


def _import_distributed() -> Any:
    try:
        import distributed
    except ImportError:  # the optional extra is not installed
        raise InvalidParameter(
            "a Dask scheduler needs the optional dependency: pip install 'petropath[dask]'"
        ) from None
    return distributed


class DaskExecutor(Executor):
    """Tasks on a Dask distributed cluster: ``address`` of a scheduler, or ``"local"``.

    ``"local"`` starts a ``LocalCluster`` of ``jobs`` single-threaded worker processes (all cores
    by default) and closes it afterwards; an address connects to a running scheduler
    (``dask scheduler`` + ``dask worker ADDRESS`` on each machine) and leaves it running.
    """

    kind = "dask"

    def __init__(
        self,
        address: str,
        *,
        jobs: int | None = None,
        window: int | None = None,
        timeout_s: float = 20.0,
        workers_timeout_s: float = WORKERS_TIMEOUT_S,
    ):
        if not isinstance(address, str) or not address.strip():
            raise InvalidParameter(f"scheduler must be an address like tcp://host:8786 or 'local', got {address!r}")
        distributed = _import_distributed()
        self.address = address.strip()
        self._cluster = None
        try:
            if self.address == "local":
                self._cluster = distributed.LocalCluster(
                    n_workers=jobs or os.cpu_count() or 1,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=None,
                )
                self.client = distributed.Client(self._cluster)
            else:
                self.client = distributed.Client(self.address, timeout=timeout_s)
        except Exception as exc:  # the connection's boundary: unreachable, not an address, tls:// without a context
            self.close()
            raise InvalidParameter(
                f"cannot reach the Dask scheduler at {self.address!r}: {type(exc).__name__}: {exc}"
            ) from None
        try:
            self.workers = self._check_workers(workers_timeout_s)
        except BaseException:
            self.close()
            raise
        self.window = window or max(64, 8 * self.workers)

    def _check_workers(self, timeout_s: float) -> int:
        """Wait up to ``timeout_s`` for a worker, check that every worker imports petropath, and
        return the worker threads: a scheduler without workers, or workers without petropath,
        held the sweep for ever (its tasks queued, or failed to unpickle, unseen)."""
        where = f"the Dask scheduler at {self.address!r}"
        try:
            self.client.wait_for_workers(1, timeout=timeout_s)
        except TimeoutError:
            raise SweepError(f"{where} has no workers after {timeout_s:g} s: start one (dask worker ADDRESS)") from None
        try:
            # a function of this module: a worker that cannot import petropath cannot unpickle it
            found = self.client.sync(
                self.client._run, _petropath_version, on_error="return", callback_timeout=timeout_s
            )
        except TimeoutError:
            raise SweepError(f"{where}: its workers did not answer within {timeout_s:g} s") from None
        bad = {addr: v for addr, v in found.items() if not isinstance(v, str)}
        if bad:
            addr, exc = next(iter(bad.items()))
            raise SweepError(
                f"{where}: {len(bad)} of {len(found)} workers cannot import petropath ({addr}: "
                f"{type(exc).__name__}: {_show(str(exc))}); install it on every worker"
            )
        return sum(self.client.nthreads().values())

    def describe(self) -> dict[str, Any]:
        return {"kind": self.kind, "address": self.address, "workers": self.workers}

    def run(self, fn: Callable[[Any], Any], items: Iterable[Item]) -> Iterator[Item]:
        distributed = _import_distributed()
        it = iter(items)
        keys: dict[str, str] = {}
        ac = distributed.as_completed(with_results=False)
        # task keys name this run too: another client of the same scheduler submitting a task of
        # the same trial key got this one's result (two sweeps swapped records)
        run = uuid.uuid4().hex[:12]

        def submit_next() -> bool:
            try:
                key, payload = next(it)
            except StopIteration:
                return False
            # within a run the task key is the trial key: a resubmitted task is the same task
            fut = self.client.submit(_call, fn, payload, key=f"petropath-{run}-{key}", pure=False)
            keys[fut.key] = key
            ac.add(fut)
            return True

        for _ in range(self.window):
            if not submit_next():
                break
        for fut in ac:
            key = keys.pop(fut.key)
            try:
                result = fut.result()  # re-raises a trial's exception here, in the caller
            except distributed.KilledWorker as exc:  # its workers died allowed-failures + 1 times running it
                tries = exc.args[2] + 1 if len(exc.args) > 2 and isinstance(exc.args[2], int) else "too many"
                raise SweepError(
                    f"trial {key}: the Dask workers running it died {tries} times (the scheduler's "
                    "distributed.scheduler.allowed-failures); the records so far are kept: continue with --resume"
                ) from None
            fut.release()
            yield key, result
            submit_next()

    def close(self) -> None:
        client = getattr(self, "client", None)
        if client is not None:
            client.close()
            self.client = None
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None


def open_executor(scheduler: str | None = None, *, jobs: int | None = None) -> Executor:
    """The executor for a command line's ``--scheduler`` and ``--jobs``.

    ``scheduler=None`` gives the local process pool (``jobs`` processes, all cores by default;
    1 runs in this process); ``"local"`` a Dask ``LocalCluster``; anything else is a Dask
    scheduler address such as ``tcp://10.0.0.5:8786``.
    """
    if scheduler is None:
        return LocalExecutor(jobs or os.cpu_count() or 1)
    return DaskExecutor(scheduler, jobs=jobs)
