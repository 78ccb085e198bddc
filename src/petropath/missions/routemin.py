"""Route minimisation by an ejection pool (after Nagata and Kobayashi, 2010/2011), for a fixed vehicle cost.

Li & Lim's benchmark (and any :class:`~petropath.missions.problem.Problem` with a large
``vehicle_cost``) ranks schedules by vehicles first. OR-Tools' guided local search optimises
distance and rarely closes a route on tight windows, so the vehicle count is taken down here
first and the distance polished by OR-Tools afterwards (:func:`petropath.missions.ortools_model.solve_ortools`).

The heuristic, as in Nagata and Kobayashi's route-minimisation phase for the PDPTW:

1. A first schedule by cheapest insertion of the requests (seeded random order), opening a
   vehicle only when a request fits in no open route.
2. Repeat while time is left: remove a random route and put its requests into the *ejection
   pool* (EP); every request's failure count ``p`` starts at 1.
3. Take the last request from the EP and insert it where it adds the least cost. When it fits
   nowhere, raise its ``p``, and find the route and the at most ``kmax`` requests on it whose
   ejection lets it in with the smallest sum of ``p`` (then least added cost): eject them into the
   EP, insert it, and perturb the schedule by random feasible request relocations, so the next
   insertions meet different routes. Requests that keep failing gain weight and are ejected
   less, so the search works around the hard ones.
4. An empty EP is a feasible schedule with one vehicle fewer: keep it, go to 2. When time runs
   out with a non-empty EP, the last complete schedule is the answer.

Not done here (and why): Nagata and Kobayashi's "squeeze" (inserting infeasibly and repairing by
local search on a penalty function) and their time-window-violation penalties; the ejection
search with a sum-of-failures bound already moves the search past the stalls of OR-Tools'
route elimination, and the rest is the distance polish's job.

Every request is a chain (pickup, stations, last stop) served by one vehicle in order, so the
moves work on whole chains and apply to assay chains of any length; the one assumption is that
each chain's loads net to zero (:func:`applicable`), true for every valid mission. Feasibility is
checked on the integer data of :func:`petropath.missions.scaled.scaled`, the very model OR-Tools
polishes, so every schedule found here is accepted there and by :meth:`Schedule.check`.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import numpy as np

from petropath._validate import refuse_unknown_fields
from petropath.errors import InvalidParameter
from petropath.missions.insertion import best_ejection, route_times
from petropath.missions.problem import Problem
from petropath.missions.routeset import RouteSet
from petropath.missions.scaled import Scaled, scaled

__all__ = ["RouteMinParams", "minimise_routes", "applicable"]

_log = logging.getLogger(__name__)


@refuse_unknown_fields()
@dataclass(frozen=True)
class RouteMinParams:
    """Knobs of the ejection-pool search (defaults from a few Li & Lim runs, not tuned per instance).

    Parameters
    ----------
    kmax : int
        Most requests ejected from one route to make room for another (Nagata and Kobayashi: 5;
        3 keeps each search short on long routes).
    max_evals : int
        Most insertion searches per ejection search (bounds one step's time on long routes).
    perturb_moves : int
        Random relocations tried after each ejection.
    scale : int
        Integer units per second / cost unit, as in the OR-Tools model.
    max_steps : int, optional
        Stop after this many ejection-pool steps (one request taken from the pool) as well as at
        the time limit: with a generous time limit the result is then a function of the seed
        alone (tests).
    """

    kmax: int = 3
    max_evals: int = 4000
    perturb_moves: int = 60
    scale: int = 1000
    max_steps: int | None = None

    def __post_init__(self) -> None:
        for name in ("kmax", "max_evals", "scale"):
            if not (isinstance(getattr(self, name), int) and getattr(self, name) >= 1):
                raise InvalidParameter(f"{name} must be an integer >= 1")
        if not (isinstance(self.perturb_moves, int) and self.perturb_moves >= 0):
            raise InvalidParameter("perturb_moves must be an integer >= 0")
        if self.max_steps is not None and not (isinstance(self.max_steps, int) and self.max_steps >= 0):
            raise InvalidParameter("max_steps must be None or an integer >= 0")


def applicable(p: Problem) -> str | None:
    """Why the route minimiser cannot run on ``p`` (None: it can)."""
    for name, chain in zip(p.request_names, p.requests, strict=True):
        if abs(float(sum(p.demand[i] for i in chain))) > 1e-9:
            return f"{name}: its loads do not net to zero over its chain"
    return None


def minimise_routes(
    p: Problem,
    *,
    time_limit_s: float,
    seed: int = 0,
    params: RouteMinParams | None = None,
    start: list[tuple[int, ...]] | None = None,
    fewer_vehicles: bool = True,
) -> list[tuple[int, ...]] | None:
    """The schedule with the fewest vehicles found in ``time_limit_s`` (see module notes).

    Parameters
    ----------
    p : Problem
        Must pass :func:`applicable`.
    time_limit_s : float
        Wall-clock budget, seconds; the search stops at the first step past it (one step is a
        bounded insertion or ejection search, milliseconds on 100-task instances).
    seed : int
        Seeds the insertion order, the routes removed and the perturbations.
    params : RouteMinParams, optional
    start : list of tuple of int, optional
        Feasible node routes (at most ``p.n_vehicles``) to start from instead of the cheapest
        insertion schedule.
    fewer_vehicles : bool
        False: stop at the first schedule (step 1, the ejection pool emptied), for a distance
        objective, where a vehicle less is no gain; it is a first schedule where OR-Tools'
        insertion heuristics find none on tight windows.

    Returns
    -------
    list of tuple of int or None
        Node routes (non-empty ones only, at most ``p.n_vehicles``), or None when not even a
        first schedule serving every request with ``p.n_vehicles`` vehicles was found in time.
    """
    t_end = time.perf_counter() + float(time_limit_s)
    prm = params or RouteMinParams()
    reason = applicable(p)
    if reason is not None:
        raise InvalidParameter(f"the route minimiser does not apply: {reason}")
    rng = np.random.default_rng(seed)
    z = scaled(p, prm.scale)
    s = RouteSet(p, z, p.n_vehicles)
    penalty = np.ones(len(p.requests), np.int64)
    budget = [prm.max_steps if prm.max_steps is not None else -1]  # pool steps left (-1: no limit)
    pool: list[int] = []
    if start is not None:
        start = [tuple(r) for r in start if r]
        if not _check(p, z, start):
            raise InvalidParameter("start must be feasible routes serving every request, at most n_vehicles")
        s.load(start)
    # 1. cheapest insertion, a new vehicle only when nothing else fits; left-overs to the pool
    for r in rng.permutation(len(p.requests)) if start is None else ():
        v, _ = s.best_insert(int(r), 0, min(s.K + 1, p.n_vehicles))
        if v < 0:
            pool.append(int(r))
            continue
        if v == s.K:
            s.K += 1
        s.insert(int(r), v)
    if pool and not _empty_pool(s, pool, penalty, rng, prm, t_end, budget):
        return None
    best = s.routes()
    total = float(z.load[z.load > 0].sum())
    lower = max(1, int(np.ceil(total / z.capacity))) if z.capacity > 0 else 1
    # 2.-4. one route fewer at a time
    while fewer_vehicles and lower < s.K and time.perf_counter() < t_end and budget[0] != 0:
        pool = s.drop_route(int(rng.integers(s.K)))
        penalty[:] = 1
        if not _empty_pool(s, pool, penalty, rng, prm, t_end, budget):
            break
        best = s.routes()
        _log.debug("%s: %d vehicles, %.2f s before the limit", p.name, len(best), t_end - time.perf_counter())
    if not _check(p, z, best):
        return None  # never expected: the kernels only build feasible routes; a guard, not a path
    return best


def _check(p: Problem, z: Scaled, routes: list[tuple[int, ...]]) -> bool:
    if len(routes) > p.n_vehicles or sorted(i for r in routes for i in r) != list(range(p.n_nodes)):
        return False
    W = p.n_nodes + 2
    E, Lt, L = np.empty(W, np.int64), np.empty(W, np.int64), np.empty(W, np.int64)
    for r in routes:
        seq = np.array([0, *(i + 1 for i in r), p.n_nodes + 1], np.int64)
        if not route_times(seq, len(r), z.transit, z.ready, z.due, z.load, z.capacity, E, Lt, L):
            return False
    return True


def _empty_pool(
    s: RouteSet,
    pool: list[int],
    penalty: np.ndarray,
    rng: np.random.Generator,
    prm: RouteMinParams,
    t_end: float,
    budget: list[int],
) -> bool:
    """Insert every pooled request into routes ``0..s.K-1`` (ejecting others as needed).

    False when the time or the step budget (``budget[0]``, counted down; -1: none) ran out first.
    """
    z = s.z
    eject = np.empty(prm.kmax, np.int64)
    while pool:
        if time.perf_counter() >= t_end or budget[0] == 0:
            return False
        budget[0] -= 1 if budget[0] > 0 else 0
        r = pool.pop()
        v, _ = s.best_insert(r, 0, s.K)
        if v >= 0:
            s.insert(r, v)
            continue
        penalty[r] += 1
        c, m = s.chain(r)
        v = best_ejection(
            s.R[: s.K],
            s.lens[: s.K],
            s.req_of,
            c,
            m,
            penalty,
            prm.kmax,
            prm.max_evals,
            z.transit,
            z.cost,
            z.ready,
            z.due,
            z.load,
            z.capacity,
            eject,
        )
        if v < 0:  # no room even after ejecting kmax requests anywhere: shake and retry later
            pool.insert(0, r)
            _perturb(s, rng, prm.perturb_moves)
            continue
        for e in eject:
            if e >= 0:
                s.remove(int(e))
                pool.append(int(e))
        w, _ = s.best_insert(r, v, v + 1)
        if w < 0:  # cannot happen (best_ejection just proved it fits); keep the request pooled
            pool.insert(0, r)
        else:
            s.insert(r, w)
        _perturb(s, rng, prm.perturb_moves)
    return s.feasible()


def _perturb(s: RouteSet, rng: np.random.Generator, moves: int) -> None:
    """Relocate random requests to their cheapest place in another random route, when feasible."""
    if s.K < 2:
        return
    placed = np.flatnonzero(s.route_of >= 0)
    if not len(placed):
        return
    for r, w in zip(rng.choice(placed, moves), rng.integers(s.K, size=moves), strict=True):
        r, w = int(r), int(w)
        if s.route_of[r] == w or s.route_of[r] < 0:
            continue
        v, _ = s.best_insert(r, w, w + 1)
        if v >= 0:
            gaps = s.gaps.copy()
            s.remove(r)
            s.gaps[:] = gaps
            s.insert(r, w)
