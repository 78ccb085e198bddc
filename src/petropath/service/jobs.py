"""Long runs as jobs: submit returns an id at once; :meth:`JobStore.status` gives progress, then the result."""

from __future__ import annotations

import json
import logging
import threading
import time
import uuid
from collections import OrderedDict
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any

from petropath.errors import PlanningError

__all__ = ["JobStore", "Job", "TooManyJobs"]

log = logging.getLogger("petropath.service")

#: a job's work: called with a progress callback taking a fraction in [0, 1]; returns a JSON-ready dict
Work = Callable[[Callable[[float], None]], dict[str, Any]]


class TooManyJobs(Exception):
    """The job queue is full: the caller should retry later (the service answers 429)."""


@dataclass
class Job:
    """One job's state (``queued``, ``running``, ``done``, ``failed``)."""

    id: str
    kind: str
    client: str = ""  # who asked (the client's address): the per-client queue limit counts by it
    state: str = "queued"
    progress: float | None = None
    created: float = field(default_factory=time.monotonic)
    started: float | None = None
    finished: float | None = None
    result_json: str | None = None  # the result, serialised once when the job ends
    error: str | None = None

    def record_json(self) -> str:
        """The job's state as JSON text; a finished job's result is spliced in as it was
        serialised when the job ended (a 5 MB simulation was encoded again, on the event loop, at
        every poll: 4 clients polling it held other requests up to 0.9 s)."""
        end = self.finished or time.monotonic()
        out: dict[str, Any] = {
            "id": self.id,
            "kind": self.kind,
            "state": self.state,
            "progress": self.progress,
            "elapsed_s": round(end - self.started, 3) if self.started else 0.0,
        }
        if self.state == "failed":
            out["error"] = self.error
        text = json.dumps(out, allow_nan=False)
        if self.state == "done":
            text = f'{text[:-1]}, "result": {self.result_json}}}'
        return text


class JobStore:
    """Runs jobs on a small thread pool, holds at most ``max_pending`` queued or running (at most
    ``max_pending_per_client`` of them from one client, so one client cannot fill the queue), and
    remembers the last ``max_jobs`` finished ones."""

    def __init__(
        self, threads: int, max_jobs: int, max_pending: int, max_pending_per_client: int | None = None
    ) -> None:
        self._pool = ThreadPoolExecutor(max_workers=threads, thread_name_prefix="petropath-job")
        self._jobs: OrderedDict[str, Job] = OrderedDict()
        self._lock = threading.Lock()
        self._max = max_jobs
        self._max_pending = max_pending
        self._max_per_client = max_pending if max_pending_per_client is None else max_pending_per_client

    def submit(self, kind: str, work: Work, client: str = "") -> Job:
        """Queue ``work`` for ``client``; raises :class:`TooManyJobs` when ``max_pending`` jobs,
        or ``max_pending_per_client`` of this client's, are queued or running."""
        job = Job(uuid.uuid4().hex, kind, client)
        with self._lock:
            pending = [j for j in self._jobs.values() if j.state in ("queued", "running")]
            if len(pending) >= self._max_pending:
                n = len(pending)
                raise TooManyJobs(f"{n} jobs are queued or running, the most this service holds; retry later")
            mine = sum(j.client == client for j in pending)
            if mine >= self._max_per_client:
                raise TooManyJobs(
                    f"{mine} of your jobs are queued or running, the most one client may have; retry when one ends"
                )
            self._jobs[job.id] = job
            self._forget_old()
        self._pool.submit(self._run, job, work)
        return job

    def _forget_old(self) -> None:
        done = [k for k, j in self._jobs.items() if j.state in ("done", "failed")]
        for k in done[: max(0, len(self._jobs) - self._max)]:
            del self._jobs[k]

    def _run(self, job: Job, work: Work) -> None:
        job.state, job.started, job.progress = "running", time.monotonic(), 0.0

        def progress(fraction: float) -> None:
            job.progress = min(1.0, max(0.0, float(fraction)))

        try:
            job.result_json = json.dumps(work(progress), allow_nan=False)
            job.state, job.progress = "done", 1.0
        except PlanningError as exc:  # bad input found while running: its message is for the caller
            job.state, job.error = "failed", str(exc)
        except Exception:  # anything else is our bug: logged here, no traceback leaves the service
            log.exception("job %s failed", job.id)
            job.state, job.error = "failed", "internal error"
        finally:
            job.finished = time.monotonic()

    def get(self, job_id: str) -> Job | None:
        with self._lock:
            return self._jobs.get(job_id)

    def shutdown(self) -> None:
        self._pool.shutdown(wait=False, cancel_futures=True)
