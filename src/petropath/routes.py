"""Multi-stop transport routes: a sample run visits several stations in the best order.

The paper's robot carries samples "to multiple destinations" whose order matters. A route is a
chain of legs, each planned by any registered planner; :func:`plan_route` can keep the given
order, or find the order of the intermediate stops that minimises the total cost: exactly
(Held-Karp dynamic programming, up to 12 stops) or by nearest neighbour plus 2-opt beyond that.
The first stop is where the robot starts; with ``return_to_start`` it comes back there.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from petropath.api import plan
from petropath.errors import InvalidParameter, InvalidQuery
from petropath.maps.grid import Cell, GridMap
from petropath.planners.result import PlanResult, Status
from petropath.records import to_jsonable

__all__ = ["RouteResult", "plan_route", "best_order"]

EXACT_LIMIT = 12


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


def best_order(cost: np.ndarray, return_to_start: bool = False) -> tuple[list[int], str]:
    """Order of nodes 0..n-1 starting at 0 minimising the summed ``cost[i, j]`` (may be asymmetric).

    Exact Held-Karp for n <= 12, else nearest neighbour improved by 2-opt. Infinite costs
    (unreachable pairs) are avoided when any finite order exists.
    """
    n = cost.shape[0]
    if n <= 2:
        return list(range(n)), "exact"
    if n <= EXACT_LIMIT:
        # dp[mask][j]: cheapest path from 0 visiting mask (over nodes 1..n-1), ending at j
        full = 1 << (n - 1)
        dp = np.full((full, n), math.inf)
        back = np.full((full, n), -1, dtype=np.int64)
        for j in range(1, n):
            dp[1 << (j - 1), j] = cost[0, j]
        for mask in range(1, full):
            for j in range(1, n):
                if not mask & (1 << (j - 1)) or not math.isfinite(dp[mask, j]):
                    continue
                for k in range(1, n):
                    bit = 1 << (k - 1)
                    if mask & bit:
                        continue
                    c = dp[mask, j] + cost[j, k]
                    if c < dp[mask | bit, k]:
                        dp[mask | bit, k] = c
                        back[mask | bit, k] = j
        last = dp[full - 1] + (cost[:, 0] if return_to_start else 0.0)
        j = int(np.argmin(last[1:]) + 1)
        order, mask = [], full - 1
        while j > 0:
            order.append(j)
            pj = int(back[mask, j])
            mask &= ~(1 << (j - 1))
            j = pj
        return [0, *reversed(order)], "exact"

    def total(o: Sequence[int]) -> float:
        s = sum(cost[a, b] for a, b in itertools.pairwise(o))
        return s + (cost[o[-1], o[0]] if return_to_start else 0.0)

    order = [0]
    left = set(range(1, n))
    while left:
        j = min(left, key=lambda k: cost[order[-1], k])
        order.append(j)
        left.remove(j)
    improved = True
    while improved:
        improved = False
        for i in range(1, n - 1):
            for k in range(i + 1, n):
                cand = order[:i] + order[i : k + 1][::-1] + order[k + 1 :]
                if total(cand) < total(order) - 1e-12:
                    order, improved = cand, True
    return order, "nearest neighbour + 2-opt"


def plan_route(
    grid: GridMap,
    stops: Sequence[Cell],
    planner: str = "astar",
    *,
    optimize_order: bool = False,
    return_to_start: bool = False,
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
    **options
        Parameters of ``planner``, e.g. ``max_turn_deg=45``.
    """
    if len(stops) < 2:
        raise InvalidQuery(f"a route needs at least two stops, got {len(stops)}")
    checked = tuple(grid.check_cell(s, f"stop {i}") for i, s in enumerate(stops))
    n = len(checked)
    if optimize_order and n > 64:
        raise InvalidParameter(f"optimize_order handles at most 64 stops, got {n}")
    legs_cache: dict[tuple[int, int], PlanResult] = {}

    def leg(a: int, b: int) -> PlanResult:
        if (a, b) not in legs_cache:
            legs_cache[(a, b)] = plan(grid, checked[a], checked[b], planner, **options)
        return legs_cache[(a, b)]

    if optimize_order and n > 2:
        cost = np.zeros((n, n))
        for a in range(n):
            for b in range(n):
                if a != b:
                    r = leg(a, b)
                    cost[a, b] = r.cost if r.success else math.inf
        order, method = best_order(cost, return_to_start)
    else:
        order, method = list(range(n)), "given"
    seq = order + ([0] if return_to_start else [])
    legs = tuple(leg(a, b) for a, b in itertools.pairwise(seq))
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
