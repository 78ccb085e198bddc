"""Large neighbourhood search on distance with the vehicle count held (after Ropke and Pisinger, 2006).

Runs after the route minimiser (:mod:`petropath.missions.routemin`): its schedules have the
fewest vehicles found but long routes, since ejections and random relocations ignore distance.
Each iteration removes ``q`` requests (random, or Shaw's *related* removal: close pickups and
last stops, similar ready times), reinserts them with the compiled greedy or regret-2 repair
(:func:`petropath.missions.insertion.repair`) into the same routes, and accepts the result by
simulated annealing on the total cost (start temperature: a schedule 5 % worse is accepted with
probability 1/2, cooled geometrically to 1/1000 of that over the budget), going back to the
best schedule whenever a tenth of the budget (time, or iterations when bounded) passes without a
new best. Removal and repair
operators are drawn uniformly (Ropke and Pisinger adapt their weights; not done here). A route
that empties is dropped, so the vehicle count can only fall.
"""

from __future__ import annotations

import math
import time

import numpy as np

from petropath.missions.insertion import repair
from petropath.missions.problem import Problem
from petropath.missions.routeset import RouteSet
from petropath.missions.scaled import scaled

__all__ = ["improve_distance"]

#: back to the best schedule after this share of the budget passes without a new best
_RESTART_SHARE = 0.1


def improve_distance(
    p: Problem,
    routes: list[tuple[int, ...]],
    *,
    time_limit_s: float,
    seed: int = 0,
    scale: int = 1000,
    max_iterations: int | None = None,
) -> list[tuple[int, ...]]:
    """Shorter routes for ``routes`` (feasible node routes of ``p``) within ``time_limit_s``.

    ``max_iterations`` also bounds the destroy-and-repair iterations (with a generous time
    limit the result is then a function of the seed alone).

    Returns the best schedule met (never worse than ``routes``, never more vehicles), as node
    routes. Loads must net to zero over each chain
    (:func:`petropath.missions.routemin.applicable`).
    """
    t_start = time.perf_counter()
    t_end = t_start + float(time_limit_s)
    rng = np.random.default_rng(seed)
    z = scaled(p, scale)
    routes = [tuple(r) for r in routes if r]
    s = RouteSet(p, z, max(1, len(routes)))
    s.load(routes)
    n_req = len(p.requests)
    if n_req < 2 or s.K < 1:
        return routes
    related = _relatedness(p)
    cur = s.cost()
    best, best_cost = s.snapshot(), cur
    T0 = 0.05 * cur / math.log(2.0) if cur > 0 else 1.0
    q_lo, q_hi = min(4, n_req), max(min(4, n_req), min(n_req, int(0.4 * n_req)))
    it = 0
    last_gain, last_gain_it = t_start, 0
    while max_iterations is None or it < max_iterations:
        it += 1
        now = time.perf_counter()
        if now >= t_end:
            break
        # a long walk without a new best (a tenth of the time, or of the iterations when they are
        # bounded, so that the result stays a function of the seed): back to the best schedule
        stale = (
            it - last_gain_it > _RESTART_SHARE * max_iterations
            if max_iterations is not None
            else now - last_gain > _RESTART_SHARE * float(time_limit_s)
        )
        if stale:
            s.restore(best)
            cur, last_gain, last_gain_it = best_cost, now, it
        temp = T0 * 0.001 ** ((now - t_start) / max(1e-9, float(time_limit_s)))
        q = int(rng.integers(q_lo, q_hi + 1))
        if rng.random() < 0.5:
            out = rng.choice(n_req, q, replace=False)
        else:
            seed_r = int(rng.integers(n_req))
            out = np.argsort(related[seed_r] * rng.uniform(1.0, 2.0, n_req))[:q]
        snap = s.snapshot()
        emptied = {int(s.route_of[r]) for r in out if s.route_of[r] >= 0}
        for r in out:
            s.remove(int(r))
        if not s.feasible(emptied):
            # travel times need not obey the triangle inequality (a cost layer): a stop taken out
            # can have been the only quick way on to the next, which then starts late (QA: such
            # schedules were kept, and the solver's final check turned them into `timeout`)
            s.restore(snap)
            continue
        added = repair(
            s.R,
            s.lens,
            s.K,
            out.astype(np.int64),
            s.chains,
            s.M,
            s.route_of,
            bool(rng.random() < 0.5),
            z.transit,
            z.cost,
            z.ready,
            z.due,
            z.load,
            z.capacity,
        )
        if not math.isfinite(added):
            s.restore(snap)
            continue
        new = s.cost()
        if new < cur - 1e-9 or rng.random() < math.exp(-(new - cur) / temp):
            cur = new
            if cur < best_cost - 1e-9:
                best, best_cost, last_gain, last_gain_it = s.snapshot(), cur, time.perf_counter(), it
        else:
            s.restore(snap)
    s.restore(best)
    return s.routes()  # only non-empty routes: an emptied vehicle is no longer used


def _relatedness(p: Problem) -> np.ndarray:
    """Shaw relatedness of request pairs (smaller: more related): distance of first and last stops,
    gaps of the first stops' ready times and of the last stops' deadlines; an open deadline
    (``inf``, a Problem built in code) counts as the horizon (``inf - inf`` made the matrix NaN)."""
    first = np.array([c[0] for c in p.requests])
    last = np.array([c[-1] for c in p.requests])
    c = np.where(np.isfinite(p.cost), p.cost, 0.0)
    d = c[np.ix_(p.loc[first], p.loc[first])] + c[np.ix_(p.loc[last], p.loc[last])]
    due = np.minimum(p.due[last], p.horizon)  # the horizon is finite (Problem checks it)
    dt = np.abs(p.ready[first][:, None] - p.ready[first][None, :]) + np.abs(due[:, None] - due[None, :])
    return d / max(d.max(), 1e-12) + dt / max(dt.max(), 1e-12)
