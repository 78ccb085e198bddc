"""The service's settings and per-request limits, validated once."""

from __future__ import annotations

import ipaddress
import os
from dataclasses import dataclass
from pathlib import Path

from petropath._validate import check_number
from petropath.errors import InvalidParameter

__all__ = ["ServiceConfig", "is_local_host"]

MiB = 1 << 20


def is_local_host(host: str) -> bool:
    """True for a loopback address or ``localhost`` (binding there needs no token)."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


@dataclass(frozen=True)
class ServiceConfig:
    """What the service serves and how much one request may ask for.

    Parameters
    ----------
    maps_dir : Path or None
        The map store: maps in this folder (``.map``, ``.yaml``, ``.npy``, images) are served by
        their file stem; ``None`` serves only generated and uploaded maps.
    token : str or None
        With a token every ``/api`` request needs ``Authorization: Bearer TOKEN``.
    body_timeout_s : float
        A request body that has not all arrived this many seconds after it began gets 408.
        Default 60 s (the largest body at about 0.5 MB/s).
    max_body_bytes : int
        Request bodies above this get 413. Default 32 MiB.
    max_cells : int
        Largest map, in cells, generated or uploaded. Default 4 000 000 (2000 x 2000).
    default_time_limit_s, max_time_limit_s : float
        A plan without ``time_limit_s`` gets the default; more than the maximum is refused (422).
    max_stops : int
        Most cells in a one-robot route mission, its start and goal included. Default 12.
    max_samples : int
        Most samples in a sample mission (``petropath.missions``). Default 50.
    max_sim_time_s : float
        Longest simulated run, seconds. Default 300 s.
    max_sim_wall_s : float
        Longest wall-clock time of a simulation job, seconds (status ``timeout`` when hit: a job
        holds a job thread while it runs). Default 120 s (a run takes about a second).
    map_cache_size : int
        Generated or loaded maps kept in memory (least recently used dropped). Default 16.
    max_uploads : int
        Uploaded maps kept (the oldest dropped). Default 32.
    threads : int
        Planning threads (the compiled search releases the GIL). Default: the number of cores.
    job_threads : int
        Threads for simulation jobs. Default 1.
    max_jobs : int
        Finished jobs remembered. Default 64.
    max_pending_jobs : int
        Jobs queued or running at once; one more gets 429. Default 16.
    max_pending_jobs_per_client : int
        Jobs one client (one address, the connection's own: ``petropath serve`` ignores
        ``X-Forwarded-For``, which any local client could forge; behind a proxy every client is
        the proxy) may have queued
        or running at once; one more gets 429. Default 4, at most ``max_pending_jobs``.
    """

    maps_dir: Path | None = None
    token: str | None = None
    max_body_bytes: int = 32 * MiB
    body_timeout_s: float = 60.0
    max_cells: int = 4_000_000
    default_time_limit_s: float = 10.0
    max_time_limit_s: float = 60.0
    max_stops: int = 12
    max_samples: int = 50
    max_sim_time_s: float = 300.0
    max_sim_wall_s: float = 120.0
    map_cache_size: int = 16
    max_uploads: int = 32
    threads: int = max(2, os.cpu_count() or 1)
    job_threads: int = 1
    max_jobs: int = 64
    max_pending_jobs: int = 16
    max_pending_jobs_per_client: int = 4

    def __post_init__(self) -> None:
        s = object.__setattr__
        if self.maps_dir is not None:
            path = Path(self.maps_dir).resolve()
            if not path.is_dir():
                raise InvalidParameter(f"maps_dir {self.maps_dir} is not a folder")
            s(self, "maps_dir", path)
        if self.token is not None and (not isinstance(self.token, str) or len(self.token) < 8):
            raise InvalidParameter("token must be a string of at least 8 characters")
        for name in (
            "max_body_bytes", "max_cells", "max_stops", "max_samples", "map_cache_size", "max_uploads", "threads",
        ):  # fmt: skip
            s(self, name, check_number(name, getattr(self, name), lo=1, integer=True))
        for name in ("job_threads", "max_jobs", "max_pending_jobs", "max_pending_jobs_per_client"):
            s(self, name, check_number(name, getattr(self, name), lo=1, hi=1024, integer=True))
        for name in ("default_time_limit_s", "max_time_limit_s", "max_sim_time_s", "max_sim_wall_s", "body_timeout_s"):
            s(self, name, check_number(name, getattr(self, name), lo=0, lo_open=True))
        if self.max_pending_jobs_per_client > self.max_pending_jobs:
            raise InvalidParameter("max_pending_jobs_per_client must not exceed max_pending_jobs")
        if self.default_time_limit_s > self.max_time_limit_s:
            raise InvalidParameter("default_time_limit_s must not exceed max_time_limit_s")
