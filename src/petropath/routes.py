"""Multi-stop transport routes: a sample run visits several stations in the best order.

The paper's robot carries samples "to multiple destinations" whose order matters. A route is a
chain of legs, each planned by any registered planner; :func:`plan_route` can keep the given
order, or find the order of the intermediate stops that minimises the total cost with the
mission solvers (:mod:`petropath.missions`: the exact dynamic programme on small sets, OR-Tools
beyond). For the exact grid planners the cost matrix comes from one distance field per stop.
The first stop is where the robot starts; with ``return_to_start`` it comes back there.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from petropath._validate import check_flag, check_number, ordered_list
from petropath.api import plan
from petropath.errors import InvalidParameter, InvalidQuery
from petropath.maps.grid import Cell, GridMap, check_grid
from petropath.planners.result import PlanResult, Status
from petropath.records import to_jsonable
from petropath.search import distance_field

__all__ = ["RouteResult", "plan_route", "best_order"]

_FIELD_PLANNERS = ("astar", "dijkstra")  # exact 8-connected costs without options: a distance field's


class _BudgetSpent(Exception):
    """The route's time budget ran out before its next search (args: searches done)."""


@dataclass(frozen=True, eq=False)
class RouteResult:
    """A planned route through ``stops`` in ``order``.

    ``legs[i]`` goes from ``stops[order[i]]`` to ``stops[order[i + 1]]``; ``path`` is the legs
    joined (shared vertices once); ``length`` in cells, ``length_m`` in metres; ``status`` is
    success only when every leg succeeded, else the first failing leg's status with its reason.
    """

    status: Status
    reason: str
    stops: tuple[Cell, ...]
    order: tuple[int, ...]
    legs: tuple[PlanResult, ...]
    path: np.ndarray
    length: float
    length_m: float
    cost: float
    time_s: float
    method: str

    @property
    def success(self) -> bool:
        return self.status is Status.SUCCESS

    def to_record(self) -> dict[str, Any]:
        """The route as a JSON-ready dict (the CLI's ``route.json``, the service's answer).

        Keys: ``status``, ``reason``, ``planner`` and ``params`` (of the legs), ``stops``,
        ``order``, ``method``, ``length_cells``, ``length_m``, ``cost``, ``time_s``, ``path``
        (cells), and ``legs``: each leg's :meth:`PlanResult.to_record`. Non-finite numbers are None.
        """
        first = self.legs[0] if self.legs else None
        return to_jsonable(
            {
                "status": self.status.value,
                "reason": self.reason,
                "planner": first.planner if first else None,
                "params": first.params_record() if first else None,
                "stops": self.stops,
                "order": self.order,
                "method": self.method,
                "length_cells": self.length,
                "length_m": self.length_m,
                "cost": self.cost,
                "time_s": self.time_s,
                "path": self.path,
                "legs": [leg.to_record() for leg in self.legs],
            }
        )


def best_order(cost: np.ndarray, return_to_start: bool = False, *, time_limit_s: float = 2.0) -> tuple[list[int], str]:
    """Order of nodes 0..n-1 starting at 0 minimising the summed ``cost[i, j]`` (may be asymmetric).

    Delegates to :mod:`petropath.missions`: node 0 is the depot, every other node a one-stop
    request of one vehicle (closing the tour at 0 with ``return_to_start``, else at a free end).
    Small instances go to the exact dynamic programme (method ``"exact"``), larger ones to
    OR-Tools for ``time_limit_s`` (``"ortools"``). Infinite costs (unreachable pairs) are
    avoided when any finite order exists; without one the given order comes back (``"given"``).
    """
    from petropath.missions.problem import Problem
    from petropath.missions.solve import solve

    cost = np.asarray(cost, dtype=float)
    n = cost.shape[0]
    if n <= 2:
        return list(range(n)), "exact"
    # An unreachable pair costs a finite penalty above every finite order's cost (their sum
    # bounds any tour of finite legs), not inf: the solvers read an inf leg as "this stop cannot
    # be reached", yet it may be reachable through another stop. The cheapest order then avoids
    # penalties whenever a finite order exists, and one that needs any has none.
    finite = cost[np.isfinite(cost)]
    penalty = float(finite.sum()) + 1.0
    # locations 0..n-1 are the stops, n an extra free end for open routes (0 from everywhere)
    m = np.zeros((n + 1, n + 1))
    m[:n, :n] = np.where(np.isfinite(cost), cost, penalty)
    m[n, :] = np.inf
    m[n, n] = 0.0
    horizon = n * penalty + penalty
    problem = Problem(
        name="route order",
        travel=m,
        cost=m,
        distance=m,
        loc=np.arange(1, n),
        ready=np.zeros(n - 1),
        due=np.full(n - 1, horizon),
        service=np.zeros(n - 1),
        demand=np.zeros(n - 1),
        requests=tuple((i,) for i in range(n - 1)),
        request_names=tuple(f"stop {i}" for i in range(1, n)),
        node_labels=tuple(range(1, n)),
        n_vehicles=1,
        capacity=0.0,
        start=0,
        end=0 if return_to_start else n,
        horizon=horizon,
    )
    schedule = solve(problem, time_limit_s=time_limit_s)
    if not schedule.success:
        return list(range(n)), "given"
    order = [0, *(i + 1 for i in schedule.routes[0])]
    legs = itertools.pairwise(order + ([0] if return_to_start else []))
    if not all(np.isfinite(cost[a, b]) for a, b in legs):
        return list(range(n)), "given"  # no order of finite legs exists
    return order, schedule.solver


def plan_route(
    grid: GridMap,
    stops: Sequence[Cell],
    planner: str = "astar",
    *,
    optimize_order: bool = False,
    return_to_start: bool = False,
    time_budget_s: float | None = None,
    **options: Any,
) -> RouteResult:
    """Plan a route through ``stops`` (``(x, y)`` cells; the first is the start).

    Parameters
    ----------
    optimize_order : bool
        Reorder the stops after the first to minimise total cost (each pair's cost is the
        planner's path cost between them; unreachable pairs cost infinity).
    return_to_start : bool
        Close the loop back to the first stop.
    time_budget_s : float or None
        Wall-clock seconds for all the route's searches together (``None``: no bound). With
        ``optimize_order`` a planner with options searches every ordered pair of stops, n (n - 1)
        searches, so a per-search ``time_limit_s`` alone does not bound the route. Each search
        gets at most what is left (and at most its own ``time_limit_s``); once the budget is
        spent the route's status is ``timeout``, with a reason saying how far it got.
    **options
        Parameters of ``planner``, e.g. ``max_turn_deg=45``.

    Raises
    ------
    InvalidMap
        When ``grid`` is not a GridMap.
    InvalidQuery
        When ``stops`` is not a sequence (a list, a tuple, an array; a dict, a set or a string
        is refused) of at least two ``(x, y)`` cells, or a stop is off the map or blocked.
    InvalidParameter
        When ``optimize_order`` or ``return_to_start`` is not a bool, or another option is bad.
    """
    grid = check_grid(grid)
    stops = ordered_list("stops", stops, InvalidQuery)  # a dict was read as its keys, a set in no given order
    if len(stops) < 2:
        raise InvalidQuery(f"a route needs at least two stops, got {len(stops)}", field="stops")
    optimize_order = check_flag("optimize_order", optimize_order)
    return_to_start = check_flag("return_to_start", return_to_start)
    checked = tuple(grid.check_cell(s, f"stop {i}") for i, s in enumerate(stops))
    n = len(checked)
    if optimize_order and n > 64:
        raise InvalidParameter(f"optimize_order handles at most 64 stops, got {n}")
    if time_budget_s is not None:
        time_budget_s = float(check_number("time_budget_s", time_budget_s, lo=0, lo_open=True))
    t_start = time.perf_counter()
    legs_cache: dict[tuple[int, int], PlanResult] = {}
    fields_done = 0  # distance fields searched for the order (each one search from a stop)

    def left_s() -> float:
        return math.inf if time_budget_s is None else time_budget_s - (time.perf_counter() - t_start)

    def leg(a: int, b: int) -> PlanResult:
        if (a, b) not in legs_cache:
            left = left_s()
            if left <= 0:
                raise _BudgetSpent(fields_done + len(legs_cache))
            opts = options
            if "time_limit_s" in options and math.isfinite(left):
                opts = {**options, "time_limit_s": min(float(options["time_limit_s"]), left)}
            legs_cache[(a, b)] = plan(grid, checked[a], checked[b], planner, **opts)
        return legs_cache[(a, b)]

    try:
        if optimize_order and n > 2:
            cost = np.zeros((n, n))
            if planner in _FIELD_PLANNERS and set(options) <= {"time_limit_s"}:
                # the exact planners' costs are a distance field's: one search per stop, not n^2
                for a in range(n):
                    if left_s() <= 0:
                        raise _BudgetSpent(fields_done)
                    field = distance_field(grid, checked[a], targets=[c for c in checked if c != checked[a]] or None)
                    cost[a] = [field[c[1], c[0]] for c in checked]
                    fields_done += 1
                np.fill_diagonal(cost, 0.0)
            else:
                for a in range(n):
                    for b in range(n):
                        if a != b:
                            r = leg(a, b)
                            cost[a, b] = r.cost if r.success else math.inf
            left = left_s()
            if left <= 0:
                raise _BudgetSpent(fields_done + len(legs_cache))
            # the order's search shares the budget too (it took its own 2 s whatever was left)
            order, method = best_order(cost, return_to_start, time_limit_s=min(2.0, max(0.5 * left, 1e-3)))
        else:
            order, method = list(range(n)), "given"
        seq = order + ([0] if return_to_start else [])
        legs = tuple(leg(a, b) for a, b in itertools.pairwise(seq))
    except _BudgetSpent as spent:
        return RouteResult(
            Status.TIMEOUT,
            f"the route's time budget of {time_budget_s:g} s was spent after {spent.args[0]} searches "
            f"(ordering {n} stops searches up to {n * (n - 1)} pairs)",
            checked, tuple(range(n)), tuple(legs_cache.values()), np.zeros((0, 2), np.int64),
            math.inf, math.inf, math.inf, time.perf_counter() - t_start, "given",
        )  # fmt: skip
    failed = next((r for r in legs if not r.success), None)
    if failed is not None:
        return RouteResult(
            failed.status,
            f"leg {failed.start} -> {failed.goal}: {failed.reason}",
            checked,
            tuple(order),
            legs,
            np.zeros((0, 2), np.int64),
            math.inf,
            math.inf,
            math.inf,
            sum(r.time_s for r in legs),
            method,
        )
    parts = [legs[0].path] + [r.path[1:] for r in legs[1:]]
    path = np.concatenate(parts) if parts else np.zeros((0, 2), np.int64)
    length = float(sum(r.length for r in legs))
    return RouteResult(
        Status.SUCCESS,
        f"visited {n} stops",
        checked,
        tuple(order),
        legs,
        path,
        length,
        length * grid.resolution_m,
        float(sum(r.cost for r in legs)),
        sum(r.time_s for r in legs),
        method,
    )
