"""What every compiled planning loop shares: its status codes and its clock.

The grid kernel (:mod:`petropath.search._kernel`), the distance field
(:mod:`petropath.search.field`) and the sampling loop (:mod:`petropath.planners.sampling`)
return one of these integer codes; :data:`STATUS` maps them to the public
:class:`~petropath.planners.result.Status`, so there is one status vocabulary.
"""

from __future__ import annotations

import time

from numba import njit, objmode

from petropath.planners.result import Status

__all__ = [
    "ST_SUCCESS",
    "ST_NO_PATH",
    "ST_TIMEOUT",
    "ST_EXPANSION_LIMIT",
    "ST_ITERATION_LIMIT",
    "ST_CAPACITY",
    "STATUS",
    "now",
]

ST_SUCCESS = 0
ST_NO_PATH = 1
ST_TIMEOUT = 2
ST_EXPANSION_LIMIT = 3
ST_ITERATION_LIMIT = 4
#: a sampling tree filled its preallocated capacity (reported as an iteration limit)
ST_CAPACITY = 5

#: kernel status code -> public status
STATUS: dict[int, Status] = {
    ST_SUCCESS: Status.SUCCESS,
    ST_NO_PATH: Status.NO_PATH,
    ST_TIMEOUT: Status.TIMEOUT,
    ST_EXPANSION_LIMIT: Status.EXPANSION_LIMIT,
    ST_ITERATION_LIMIT: Status.ITERATION_LIMIT,
    ST_CAPACITY: Status.ITERATION_LIMIT,
}


@njit(cache=True)
def now():
    """Wall clock in seconds (``time.perf_counter``) from compiled code, for time limits."""
    with objmode(t="float64"):
        t = time.perf_counter()
    return t
