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
- arc cost ``cost[i, j]``; a fixed cost per used vehicle (a hierarchical objective) is pursued
  around the model, not inside it: by the route minimiser and LNS
  (:mod:`~petropath.missions.routemin`, :mod:`~petropath.missions.lns`) before a polish here,
  or by route elimination here where those do not apply (see :func:`solve_ortools`).

Everything is scaled to integers by :func:`petropath.missions.scaled.scaled` (rounded toward
feasibility: every schedule feasible in integers is feasible in real time).
Search: parallel cheapest insertion (built for pickup-and-delivery), then guided local search
until the time limit.
"""

from __future__ import annotations

import functools
import time

import numpy as np

from petropath._validate import check_type
from petropath.errors import InvalidMission
from petropath.missions.lns import improve_distance
from petropath.missions.problem import Problem
from petropath.missions.routemin import RouteMinParams, applicable, minimise_routes
from petropath.missions.scaled import scaled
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


_BOOL_TRUE = 3  # OptionalBoolean.BOOL_TRUE in ortools.util.optional_boolean_pb2


def _build(p: Problem, scale: int, K: int, penalty: int | None, split_cost: int):
    """The routing model of ``p`` with ``K`` vehicles (a fresh one per search: OR-Tools solves a
    model once); with ``penalty``, a node may stay unserved at that cost. A chain spread over
    more than one vehicle costs ``split_cost`` per extra vehicle."""
    N = p.n_nodes
    z = scaled(p, scale)
    transit, horizon = z.transit, z.horizon
    manager = _routing.RoutingIndexManager(N + 2, K, [0] * K, [N + 1] * K)
    model = _routing.RoutingModel(manager)
    # matrices held by OR-Tools itself: a Python callback per arc evaluation would cost most of the search
    time_cb = model.RegisterTransitMatrix(transit.tolist())
    cost_cb = model.RegisterTransitMatrix(z.arc.tolist())
    load_cb = model.RegisterUnaryTransitVector(z.load.tolist())
    model.SetArcCostEvaluatorOfAllVehicles(cost_cb)
    # no fixed vehicle cost in the model: guided local search penalises arcs by their cost, and a
    # fixed cost rides on each route's first arc, so it would swamp every other penalty; fewer
    # vehicles come from route elimination instead (solve_ortools), the ranking from Problem.objective

    model.AddDimension(time_cb, horizon, horizon, False, "time")
    tdim = model.GetDimensionOrDie("time")
    for i in range(N):
        tdim.CumulVar(manager.NodeToIndex(i + 1)).SetRange(int(z.ready[i + 1]), int(z.due[i + 1]))
    for v in range(K):
        tdim.CumulVar(model.Start(v)).SetRange(0, horizon)
        tdim.CumulVar(model.End(v)).SetRange(0, horizon)
    model.AddDimensionWithVehicleCapacity(load_cb, 0, [z.capacity] * K, True, "load")
    for chain in p.requests:
        # the chain's ends as a pickup-and-delivery pair (same vehicle, in order, moved together by
        # the pair operators); every stop on that vehicle (a soft constraint the local search
        # filters natively, priced above any schedule; hard side constraints stall insertion);
        # and each stop after the previous one's service, at least one time unit later, which
        # orders them on the route
        idx = [manager.NodeToIndex(i + 1) for i in chain]
        if len(idx) > 1:  # a one-node chain is a plain visit
            model.AddPickupAndDelivery(idx[0], idx[-1])
        if len(idx) > 2 and K > 1:  # one vehicle cannot split a chain
            model.AddSoftSameVehicleConstraint(idx, split_cost)
        for a, b in zip(chain, chain[1:], strict=False):
            tdim.AddNodePrecedence(
                manager.NodeToIndex(a + 1), manager.NodeToIndex(b + 1), max(1, int(transit[a + 1, a + 1]))
            )
    if penalty is not None:
        for i in range(N):
            model.AddDisjunction([manager.NodeToIndex(i + 1)], penalty)
    return manager, model


def _search(
    p: Problem, scale: int, K: int, time_s: float, start: list | None = None, penalty: int | None = None,
    split_cost: int = _SPLIT_COST,
):  # fmt: skip
    """One guided-local-search run: ``(routes, unserved nodes)``, or None when nothing was found."""
    strategies = (
        _enums.FirstSolutionStrategy.PARALLEL_CHEAPEST_INSERTION,
        _enums.FirstSolutionStrategy.LOCAL_CHEAPEST_INSERTION,
    )
    t0 = time.perf_counter()
    for strategy in strategies if start is None else strategies[:1]:
        left_s = time_s - (time.perf_counter() - t0)
        if left_s <= 0:
            return None
        manager, model = _build(p, scale, K, penalty, split_cost)
        params = _routing.DefaultRoutingSearchParameters()
        params.first_solution_strategy = strategy
        params.local_search_metaheuristic = _enums.LocalSearchMetaheuristic.GUIDED_LOCAL_SEARCH
        params.time_limit.FromMilliseconds(max(1, int(left_s * 1000)))
        if penalty is not None:
            # moves that swap a served pair for an unserved one, or relocate a node to make room
            # for one: the route-elimination phase needs them (off by default)
            ops = params.local_search_operators
            for name in (
                "use_node_pair_swap_active",
                "use_relocate_and_make_active",
                "use_exchange_and_make_active",
                "use_extended_swap_active",
            ):
                setattr(ops, name, _BOOL_TRUE)
        if penalty is not None:
            # stop as soon as everything is served: any dropped node costs more than all of a schedule
            def served_all(model=model) -> None:
                if model.CostVar().Max() < penalty:
                    model.solver().FinishCurrentSearch()

            model.AddAtSolutionCallback(served_all)
        if start is None:
            solution = model.SolveWithParameters(params)
        else:
            model.CloseModelWithParameters(params)
            init = model.ReadAssignmentFromRoutes([[manager.NodeToIndex(i + 1) for i in r] for r in start], True)
            solution = None if init is None else model.SolveFromAssignmentWithParameters(init, params)
        if solution is not None:
            routes, served = [], set()
            for v in range(K):
                r, i = [], solution.Value(model.NextVar(model.Start(v)))
                while not model.IsEnd(i):
                    r.append(manager.IndexToNode(i) - 1)
                    i = solution.Value(model.NextVar(i))
                routes.append(tuple(r))
                served.update(r)
            return routes, [i for i in range(p.n_nodes) if i not in served]
    return None


#: shares of the time limit with a fixed vehicle cost: route minimiser, then LNS on distance
#: (the rest, about 5 %, is OR-Tools' guided local search from the LNS result)
ROUTEMIN_SHARE, LNS_SHARE = 0.5, 0.45


def _polish(p: Problem, scale: int, best: list, time_s: float, vehicles: int | None = None) -> list:
    """Guided local search on distance from ``best`` with ``vehicles`` (default: its own count;
    more lets the search open routes); the better of the two."""
    if time_s <= 0:
        return best
    K = len(best) if vehicles is None else max(vehicles, len(best))
    found = _search(p, scale, K, time_s, list(best) + [()] * (K - len(best)))
    if found is not None and not found[1]:
        polished = [r for r in found[0] if r]
        if p.objective(tuple(polished)) <= p.objective(tuple(best)):
            return polished
    return best


def _split(p: Problem, routes) -> str | None:
    """The first request of ``p`` whose chain runs on more than one of ``routes`` (None: none)."""
    vehicle_of = {i: v for v, r in enumerate(routes) for i in r}
    for name, chain in zip(p.request_names, p.requests, strict=True):
        if len({vehicle_of.get(i) for i in chain}) > 1:
            return name
    return None


def _eliminate(p: Problem, scale: int, T: float, left, reduce: bool, penalty: int, seed: int) -> tuple[list | str, str]:
    """OR-Tools' first schedule, then (``reduce``) route elimination, then a polish.

    Where OR-Tools finds no first schedule (or one that splits a chain) on a distance objective,
    the ejection-pool insertion of the route minimiser gives one, improved by the LNS and polished
    by OR-Tools (OR-Tools' insertion heuristics fail on tight windows with several robots: 33 of
    74 such feasible problems in a QA run had no schedule). Returns the routes, or the reason no
    schedule was found, and how they were found.
    """
    how = "route elimination, guided local search" if reduce else "guided local search"
    # a share of the time, not all of it: when the insertion heuristics find nothing they search
    # to the limit, and the fallbacks below found such schedules in 10 ms (long chains, one robot)
    found = _search(p, scale, p.n_vehicles, 0.3 * T)
    if (found is None or _split(p, found[0]) is not None) and not reduce and applicable(p) is None and left() > 0:
        first = minimise_routes(
            p, time_limit_s=min(left(), 0.3 * T), seed=seed, params=RouteMinParams(scale=scale), fewer_vehicles=False
        )
        if first is not None:
            first = improve_distance(p, first, time_limit_s=max(0.0, left() - 0.1 * T), seed=seed, scale=scale)
            polished = _polish(p, scale, first, left() if left() > 0.02 * T else 0.0, p.n_vehicles)
            return polished, "insertion with an ejection pool, LNS, guided local search"
    if found is None and left() > 0:
        # the insertion heuristics can fail on tight windows: start from nothing served instead,
        # every node optional at the penalty, and let the search bring them all in
        found = _search(p, scale, p.n_vehicles, left(), [[] for _ in range(p.n_vehicles)], penalty)
        if found is not None and found[1]:
            names = sorted({p.request_names[k] for k in p.request_of[found[1]]})
            return f"OR-Tools found no schedule serving {', '.join(names[:3])} in {T:g} s", how
    if found is None:
        return f"OR-Tools found no feasible schedule in {T:g} s", how
    best = [r for r in found[0] if r]
    if reduce:
        while len(best) > 1 and left() > 0.15 * T:
            start = sorted(best, key=len)[1:]
            found = _search(p, scale, len(start), left() - 0.1 * T, start, penalty)
            if found is None or found[1]:
                break
            best = [r for r in found[0] if r]
    best = _polish(p, scale, best, left() if left() > 0.02 * T else 0.0)
    return best, how


@functools.cache
def _compiled() -> bool:
    """Load (or compile) the route minimiser's and the LNS's kernels once per process, before any
    clock starts: a time limit is for searching, not for numba compiling on a fresh install."""
    xy = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [0.0, 1.0], [0.0, 2.0]])
    d = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))
    # due at 2.5: each request fits a route of its own but not both one route, so removing a
    # route leaves a request that only an ejection can place: its kernel is compiled here too
    tiny = Problem(
        name="warm-up",
        travel=d,
        cost=d,
        distance=d,
        loc=np.arange(1, 5),
        ready=np.zeros(4),
        due=np.full(4, 2.5),
        service=np.zeros(4),
        demand=np.array([1.0, -1.0, 1.0, -1.0]),
        requests=((0, 1), (2, 3)),
        request_names=("a", "b"),
        node_labels=(1, 2, 3, 4),
        n_vehicles=2,
        capacity=2.0,
        start=0,
        end=0,
        horizon=100.0,
        vehicle_cost=10.0,
    )
    routes = minimise_routes(tiny, time_limit_s=60.0, seed=0, params=RouteMinParams(max_steps=2))
    improve_distance(tiny, routes, time_limit_s=60.0, seed=0, max_iterations=2)
    return True


def solve_ortools(problem: Problem, *, time_limit_s: float = 10.0, seed: int = 0, scale: int = 1000) -> Schedule:
    """Solve ``problem`` with OR-Tools routing under ``time_limit_s`` (see module notes).

    With a fixed vehicle cost (a hierarchical objective: fewest vehicles first) the vehicle count
    comes from the ejection-pool route minimiser (:mod:`petropath.missions.routemin`, the first
    50 % of the budget), the distance from a large neighbourhood search with that many vehicles
    (:mod:`petropath.missions.lns`, 45 %; both seeded with ``seed``), and OR-Tools' guided local
    search polishes the result in the rest. Where the route minimiser does not apply or
    finds no first schedule, OR-Tools' own route elimination runs instead: 30 % for a first
    schedule (distance only), then drop the shortest route, make every node optional at a
    penalty above any schedule's cost, search with one vehicle fewer from the remaining routes
    until everything is served again; repeat; the last 10 % polishes the best one.

    Returns a :class:`Schedule` with ``solver="ortools"``, never proven optimal; status
    ``timeout`` when no feasible schedule was found in time. OR-Tools' routing search takes no
    seed; it is deterministic up to where the time limit stops it.

    Raises InvalidMission (field ``problem``) when ``problem`` is not a :class:`Problem`.
    """
    check_type("problem", problem, Problem, InvalidMission)
    if _routing is None:  # pragma: no cover
        from petropath.errors import InvalidParameter

        raise InvalidParameter("the OR-Tools solver needs `pip install petropath[missions]`")
    if problem.vehicle_cost > 0 and problem.n_vehicles > 1 and applicable(problem) is None:
        _compiled()
    t0 = time.perf_counter()
    p = problem
    T = float(time_limit_s)
    empty = np.flatnonzero(np.asarray(p.ready) > np.asarray(p.due))
    if empty.size:  # solve() screens these out; a direct call got "CP Solver fail" from OR-Tools
        i = int(empty[0])
        why = f"{p.node_labels[i]}: its window [{p.ready[i]:g}, {p.due[i]:g}] s is empty"
        return Schedule(p, (), Status.INFEASIBLE, why, "ortools", False, time.perf_counter() - t0, seed)

    def left() -> float:
        return T - (time.perf_counter() - t0)

    reduce = p.vehicle_cost > 0 and p.n_vehicles > 1
    finite = p.cost[np.isfinite(p.cost)]
    max_arc = int(np.ceil((finite.max() if finite.size else 1.0) * scale))
    penalty = max_arc * (p.n_nodes + 2) + int(round(p.vehicle_cost * scale)) * (p.n_vehicles + 1) + 1
    best, how = None, "guided local search"
    if reduce and applicable(p) is None:
        how = "ejection-pool route minimisation, LNS, guided local search"
        best = minimise_routes(p, time_limit_s=ROUTEMIN_SHARE * T, seed=seed, params=RouteMinParams(scale=scale))
        if best is not None:
            best = improve_distance(
                p, best, time_limit_s=max(0.0, left() - (1 - ROUTEMIN_SHARE - LNS_SHARE) * T), seed=seed, scale=scale
            )
            best = _polish(p, scale, best, left() if left() > 0.02 * T else 0.0)
    if best is None:
        best, how = _eliminate(p, scale, T, left, reduce, penalty, seed)
        if isinstance(best, str):
            return Schedule(p, (), Status.TIMEOUT, best, "ortools", False, time.perf_counter() - t0, seed)
    routes = best + [()] * (p.n_vehicles - len(best))
    elapsed = time.perf_counter() - t0
    split = _split(p, routes)
    if split is not None:
        return Schedule(
            p,
            (),
            Status.TIMEOUT,
            f"OR-Tools left {split} split over vehicles after {T:g} s",
            "ortools",
            False,
            elapsed,
            seed,
        )
    found = Schedule(
        p,
        tuple(tuple(r) for r in routes),
        Status.SUCCESS,
        f"{len(best)} vehicle{'s serve' if len(best) != 1 else ' serves'} {len(p.requests)} requests ({how})",
        "ortools",
        False,
        elapsed,
        seed,
    )
    wrong = found.check()  # the integer model's rounding, re-verified in real time (see scaled)
    if wrong:
        why = f"OR-Tools' schedule fails in real time ({wrong[0]}) after {T:g} s"
        return Schedule(p, (), Status.TIMEOUT, why, "ortools", False, elapsed, seed)
    return found
