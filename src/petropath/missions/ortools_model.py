"""The OR-Tools routing model of a :class:`~petropath.missions.problem.Problem`.

Pinned to OR-Tools 9.x (``ortools>=9.12,<10``): the routing wrapper lives in
``ortools.constraint_solver.pywrapcp`` up to 9.15 and moved to ``ortools.routing`` in some
builds; both names are tried.

The model, kept small:

- one vehicle per robot, all starting at ``start`` and ending at ``end`` (OR-Tools indices:
  0 the start depot, ``1..N`` the nodes, ``N + 1`` the end depot);
- a **time** dimension whose transit ``i -> j`` is ``service[i] + travel[i, j]``, with slack
  (waiting) and a window per node; a **load** dimension with the vehicle capacity;
- each request's first and last nodes as a pickup-and-delivery pair, its other stops on the
  same vehicle and each stop after the previous one (node precedences on the time dimension);
- arc cost ``cost[i, j]`` plus a fixed cost per used vehicle.

Everything is scaled to integers (``scale`` units per second or cost unit). Durations, ready
times and loads are rounded **up**, deadlines, the horizon and the capacity **down**, so every
schedule that is feasible in integers is feasible in real time (:meth:`Schedule.check` confirms).
Search: parallel cheapest insertion (built for pickup-and-delivery), then guided local search
until the time limit.
"""

from __future__ import annotations

import math
import time

import numpy as np

from petropath.missions.problem import Problem
from petropath.missions.schedule import Schedule
from petropath.planners.result import Status

__all__ = ["solve_ortools", "ortools_available"]

try:  # newer wheels
    from ortools.routing import enums_pb2 as _enums  # type: ignore[import-not-found]
    from ortools.routing import pywraprouting as _routing  # type: ignore[import-not-found]
except ImportError:  # 9.x up to 9.15
    try:
        from ortools.constraint_solver import pywrapcp as _routing
        from ortools.constraint_solver import routing_enums_pb2 as _enums
    except ImportError:  # pragma: no cover - only without the `missions` extra
        _routing = _enums = None


def ortools_available() -> bool:
    return _routing is not None


_SPLIT_COST = 10**15  # per extra vehicle a chain is spread over: never worth it


def _up(x: float, scale: int) -> int:
    # a hair of tolerance so 1.0 * 1000 does not become 1001 through float noise
    return int(math.ceil(x * scale - 1e-7))


def _down(x: float, scale: int) -> int:
    return int(math.floor(x * scale + 1e-7))


def _build(p: Problem, scale: int):
    """The routing model of ``p`` (a fresh one per search: OR-Tools solves a model once)."""
    N, K = p.n_nodes, p.n_vehicles
    locs = np.concatenate([[p.start], p.loc, [p.end]]).astype(np.int64)
    service = np.concatenate([[0.0], p.service, [0.0]])
    travel = p.travel[np.ix_(locs, locs)]
    horizon = _down(p.horizon, scale)
    transit = np.where(  # any transit longer than the horizon is never usable: cap it there
        np.isfinite(travel), np.minimum(np.ceil((service[:, None] + travel) * scale - 1e-7), horizon + 1), horizon + 1
    ).astype(np.int64)
    cost = p.cost[np.ix_(locs, locs)]
    arc = np.rint(np.where(np.isfinite(cost), cost, 0) * scale).astype(np.int64)
    q = np.concatenate([[0.0], p.demand, [0.0]])
    qint = np.where(q > 0, np.ceil(q * scale - 1e-7), -np.ceil(-q * scale - 1e-7)).astype(np.int64)

    manager = _routing.RoutingIndexManager(N + 2, K, [0] * K, [N + 1] * K)
    model = _routing.RoutingModel(manager)
    node = manager.IndexToNode
    transit_l, arc_l, q_l = transit.tolist(), arc.tolist(), qint.tolist()
    time_cb = model.RegisterTransitCallback(lambda a, b: transit_l[node(a)][node(b)])
    cost_cb = model.RegisterTransitCallback(lambda a, b: arc_l[node(a)][node(b)])
    load_cb = model.RegisterUnaryTransitCallback(lambda a: q_l[node(a)])
    model.SetArcCostEvaluatorOfAllVehicles(cost_cb)
    model.SetFixedCostOfAllVehicles(int(round(p.vehicle_cost * scale)))

    model.AddDimension(time_cb, horizon, horizon, False, "time")
    tdim = model.GetDimensionOrDie("time")
    for i in range(N):
        tdim.CumulVar(manager.NodeToIndex(i + 1)).SetRange(_up(p.ready[i], scale), _down(p.due[i], scale))
    for v in range(K):
        tdim.CumulVar(model.Start(v)).SetRange(0, horizon)
        tdim.CumulVar(model.End(v)).SetRange(0, horizon)
    model.AddDimensionWithVehicleCapacity(load_cb, 0, [_down(p.capacity, scale)] * K, True, "load")
    for chain in p.requests:
        # the chain's ends as a pickup-and-delivery pair (same vehicle, in order, moved together by
        # the pair operators); every stop on that vehicle (a soft constraint the local search
        # filters natively, priced above any schedule; hard side constraints stall insertion);
        # and each stop after the previous one's service, at least one time unit later, which
        # orders them on the route
        idx = [manager.NodeToIndex(i + 1) for i in chain]
        model.AddPickupAndDelivery(idx[0], idx[-1])
        if len(idx) > 2:
            model.AddSoftSameVehicleConstraint(idx, _SPLIT_COST)
        for a, b in zip(chain, chain[1:], strict=False):
            tdim.AddNodePrecedence(manager.NodeToIndex(a + 1), manager.NodeToIndex(b + 1),
                                   max(1, int(transit[a + 1, a + 1])))
    return manager, model


def solve_ortools(problem: Problem, *, time_limit_s: float = 10.0, seed: int = 0, scale: int = 1000) -> Schedule:
    """Solve ``problem`` with OR-Tools routing under ``time_limit_s`` (see module notes).

    Returns a :class:`Schedule` with ``solver="ortools"``, never proven optimal; status
    ``timeout`` when no feasible schedule was found in time. OR-Tools' routing search takes no
    seed; ``seed`` is recorded and the search is deterministic up to where the time limit stops it.
    """
    if _routing is None:  # pragma: no cover
        from petropath.errors import InvalidParameter

        raise InvalidParameter("the OR-Tools solver needs `pip install petropath[missions]`")
    t0 = time.perf_counter()
    p = problem
    # insertion built for pickup-and-delivery first; the other insertion heuristic only when the
    # first finds nothing (it can fail on tight windows), each then improved by guided local search
    solution = None
    strategies = (_enums.FirstSolutionStrategy.PARALLEL_CHEAPEST_INSERTION,
                  _enums.FirstSolutionStrategy.LOCAL_CHEAPEST_INSERTION)
    for strategy in strategies:
        left_s = time_limit_s - (time.perf_counter() - t0)
        if left_s <= 0:
            break
        manager, model = _build(p, scale)
        params = _routing.DefaultRoutingSearchParameters()
        params.first_solution_strategy = strategy
        params.local_search_metaheuristic = _enums.LocalSearchMetaheuristic.GUIDED_LOCAL_SEARCH
        params.time_limit.FromMilliseconds(max(1, int(left_s * 1000)))
        solution = model.SolveWithParameters(params)
        if solution is not None:
            break
    elapsed = time.perf_counter() - t0
    if solution is None:
        return Schedule(p, (), Status.TIMEOUT, f"OR-Tools found no feasible schedule in {time_limit_s:g} s",
                        "ortools", False, elapsed, seed)
    routes = []
    for v in range(p.n_vehicles):
        r, i = [], solution.Value(model.NextVar(model.Start(v)))
        while not model.IsEnd(i):
            r.append(manager.IndexToNode(i) - 1)
            i = solution.Value(model.NextVar(i))
        routes.append(tuple(r))
    vehicle_of = {i: v for v, r in enumerate(routes) for i in r}
    split = [name for name, chain in zip(p.request_names, p.requests, strict=True)
             if len({vehicle_of[i] for i in chain}) > 1]
    if split:
        return Schedule(p, (), Status.TIMEOUT, f"OR-Tools left {split[0]} split over vehicles after {time_limit_s:g} s",
                        "ortools", False, elapsed, seed)
    n_used = sum(1 for r in routes if r)
    return Schedule(p, tuple(routes), Status.SUCCESS, f"{n_used} vehicles serve {len(p.requests)} requests",
                    "ortools", False, elapsed, seed)
