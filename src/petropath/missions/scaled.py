"""A :class:`~petropath.missions.problem.Problem` scaled to integers, rounded toward feasibility.

Both the OR-Tools model and the route minimiser search on these arrays, so a schedule one of
them finds is a schedule the other accepts. Index ``0`` is the start depot, ``1..N`` the nodes,
``N + 1`` the end depot. Durations, ready times and the load on board along each request chain
are rounded **up** (the chain's integer load changes are the differences of its rounded running
load, so they net exactly to zero), deadlines, the horizon and the capacity **down** (``scale``
units per second or load unit), so every schedule that is feasible in integers is feasible in
real time (:meth:`Schedule.check` confirms), except where a window is narrower than one unit and
holds no integer time: it becomes its deadline's unit, and the solvers check the real schedule.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from petropath.missions.problem import Problem

__all__ = ["Scaled", "scaled", "up", "down"]


def up(x: float, scale: int) -> int:
    # a hair of tolerance so 1.0 * 1000 does not become 1001 through float noise
    return int(math.ceil(x * scale - 1e-7))


def down(x: float, scale: int) -> int:
    return int(math.floor(x * scale + 1e-7))


@dataclass(frozen=True, eq=False)
class Scaled:
    """Integer data of a problem (see module notes); arrays indexed ``0..N+1``.

    Attributes
    ----------
    transit : ndarray of int64, shape (N+2, N+2)
        ``service[i] + travel[i, j]`` in scaled seconds, capped at ``horizon + 1`` (never usable).
    arc : ndarray of int64, shape (N+2, N+2)
        Arc cost in scaled cost units (0 where unreachable: ``transit`` forbids those arcs).
    cost : ndarray of float64, shape (N+2, N+2)
        The unscaled arc cost (for comparing insertions).
    ready, due : ndarray of int64, shape (N+2,)
        Scaled window of each index (depots: ``[0, horizon]``).
    load : ndarray of int64, shape (N+2,)
        Scaled load change (0 at the depots); each chain's changes sum to exactly 0 and their
        running sum is at least the real load on board, scaled.
    capacity, horizon : int
    """

    scale: int
    transit: np.ndarray
    arc: np.ndarray
    cost: np.ndarray
    ready: np.ndarray
    due: np.ndarray
    load: np.ndarray
    capacity: int
    horizon: int


def _chain_loads(p: Problem, scale: int) -> np.ndarray:
    """Scaled load changes, indexed ``0..N+1``: per chain, the load on board rounded up, differenced.

    Rounding each change on its own let a chain's integer loads net below zero (``+1, -1/3, -1/3,
    -1/3`` became ``+1000, -334, -334, -334``), a load no schedule can unload. The running load on
    board after each stop of a chain is rounded **up** instead (at least the real one, so the
    integer capacity binds first), its last stop is exactly ``0``, and the changes are the
    differences: each chain nets exactly to zero and never drops below nothing.
    """
    load = np.zeros(p.n_nodes + 2, np.int64)
    for chain in p.requests:
        idx = list(chain)
        carried = np.maximum(np.ceil(np.cumsum(p.demand[idx]) * scale - 1e-7), 0.0).astype(np.int64)
        carried[-1] = 0  # Problem checked that the chain sums to zero (within float noise)
        load[[i + 1 for i in idx]] = np.diff(carried, prepend=0)
    return load


def scaled(p: Problem, scale: int) -> Scaled:
    """The integer data of ``p`` with ``scale`` units per second (cost unit, load unit)."""
    locs = np.concatenate([[p.start], p.loc, [p.end]]).astype(np.int64)
    service = np.concatenate([[0.0], p.service, [0.0]])
    travel = p.travel[np.ix_(locs, locs)]
    horizon = down(p.horizon, scale)
    transit = np.where(  # any transit longer than the horizon is never usable: cap it there
        np.isfinite(travel), np.minimum(np.ceil((service[:, None] + travel) * scale - 1e-7), horizon + 1), horizon + 1
    ).astype(np.int64)
    cost = p.cost[np.ix_(locs, locs)]
    arc = np.rint(np.where(np.isfinite(cost), cost, 0) * scale).astype(np.int64)
    load = _chain_loads(p, scale)
    due = np.array([horizon, *(min(down(d, scale), horizon) if d < math.inf else horizon for d in p.due), horizon])
    ready = np.array([0, *(up(r, scale) for r in p.ready), 0], np.int64)
    # a window narrower than a unit that holds no integer time (ready = due = 100.0004 s) is
    # kept as its deadline's unit: the integer schedule then arrives up to one unit early, and
    # the real one waits there (Schedule.check confirms; an empty range failed inside OR-Tools)
    real_ok = np.concatenate([[True], np.asarray(p.ready) <= np.asarray(p.due), [True]])
    ready = np.where((ready > due) & real_ok, due, ready)
    return Scaled(
        scale, transit, arc, np.where(np.isfinite(cost), cost, 0.0), ready, due, load, down(p.capacity, scale), horizon
    )
