"""A solved mission: routes per vehicle, their timetable, totals, and an independent check.

:class:`Schedule` is the one result type of :func:`petropath.missions.solve`, whichever solver
ran. Its timetable is recomputed here from the :class:`~petropath.missions.problem.Problem` (each
vehicle leaves its depot at time 0 and starts every service as early as allowed), never copied
from a solver; :meth:`Schedule.check` then re-verifies every constraint with its own loop.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from petropath.missions.problem import Problem
from petropath.planners.result import Status

__all__ = ["Schedule", "Visit", "TOL"]

TOL = 1e-6  # slack for float comparisons of times and loads (seconds, load units)


@dataclass(frozen=True)
class Visit:
    """One stop of a route: node, its label, and times in seconds; ``load`` is on board after it."""

    node: int
    label: Any
    arrival_s: float
    start_s: float
    departure_s: float
    load: float


@dataclass(frozen=True, eq=False)
class Schedule:
    """Routes for a :class:`Problem` and what they mean.

    Parameters
    ----------
    problem : Problem
    routes : tuple of tuple of int
        One node sequence per vehicle (``problem.n_vehicles`` of them; empty = unused), depots
        excluded. Empty when the status is not success.
    status : Status
        ``success``; ``infeasible`` (proven, or screened before solving: the reason names the
        sample); ``timeout`` (no schedule found within the time limit).
    reason : str
    solver : str
        ``"exact"`` (the dynamic programme), ``"ortools"``, ``"screen"`` (refused before solving),
        or ``"travel matrix"`` (its build ran out of time: every travel time is unknown, ``inf``).
    optimal : bool
        Proven: with status success, optimal for ``problem.objective``; with status infeasible,
        that no schedule exists (the screen, or the exact solver by exhaustion).
    time_s : float
        Wall-clock solve time.
    seed : int or None
        Seed the solver was run with.
    leg_path : callable, optional
        ``leg_path(a, b)`` gives the driven path between locations ``a`` and ``b`` (cells), for records.
    """

    problem: Problem
    routes: tuple[tuple[int, ...], ...]
    status: Status
    reason: str
    solver: str
    optimal: bool = False
    time_s: float = 0.0
    seed: int | None = None
    leg_path: Callable[[int, int], np.ndarray] | None = field(default=None, repr=False)

    @property
    def success(self) -> bool:
        return self.status is Status.SUCCESS

    @cached_property
    def visits(self) -> tuple[tuple[Visit, ...], ...]:
        """Per vehicle, the earliest-start timetable of its route."""
        p = self.problem
        out = []
        for route in self.routes:
            t, load, here, visits = 0.0, 0.0, p.start, []
            for i in route:
                arrival = t + float(p.travel[here, p.loc[i]])
                start = max(arrival, float(p.ready[i]))
                load += float(p.demand[i])
                t = start + float(p.service[i])
                visits.append(Visit(int(i), p.node_labels[i], arrival, start, t, load))
                here = int(p.loc[i])
            out.append(tuple(visits))
        return tuple(out)

    def return_s(self, v: int) -> float:
        """When vehicle ``v`` is back at the end depot, seconds (0 when unused)."""
        p, route = self.problem, self.routes[v]
        if not route:
            return 0.0
        last = self.visits[v][-1]
        return last.departure_s + float(p.travel[p.loc[route[-1]], p.end])

    def arcs(self, v: int) -> list[tuple[int, int]]:
        """The location pairs vehicle ``v`` drives, depot to depot (empty when unused)."""
        p, route = self.problem, self.routes[v]
        if not route:
            return []
        stops = [p.start, *(int(p.loc[i]) for i in route), p.end]
        return list(zip(stops, stops[1:], strict=False))

    @property
    def vehicles(self) -> int:
        """Vehicles used (routes that serve at least one node)."""
        return sum(1 for r in self.routes if r)

    @property
    def distance(self) -> float:
        """Total driven distance (metres on plant maps, Li & Lim units)."""
        return float(sum(self.problem.distance[a, b] for v in range(len(self.routes)) for a, b in self.arcs(v)))

    @property
    def travel_time_s(self) -> float:
        """Total driving time, seconds (no waiting or service)."""
        return float(sum(self.problem.travel[a, b] for v in range(len(self.routes)) for a, b in self.arcs(v)))

    @property
    def makespan_s(self) -> float:
        """When the last vehicle is back at its depot, seconds (0 when nothing is served)."""
        return max((self.return_s(v) for v in range(len(self.routes))), default=0.0)

    @property
    def lateness_s(self) -> float:
        """Summed lateness past the deadlines, seconds: 0 for every schedule that checks."""
        return float(sum(max(0.0, x.start_s - self.problem.due[x.node]) for vs in self.visits for x in vs))

    @property
    def objective(self) -> float:
        return self.problem.objective(self.routes)

    def check(self) -> list[str]:
        """Re-verify every constraint from the problem data; return the violations (empty: valid).

        Checked: each node served exactly once, by one vehicle; each request's chain in order on
        one vehicle; the load never negative nor above capacity; every service starts inside its
        window given the travel times (recomputed here, with waiting); each vehicle back by the
        horizon; no more vehicles than available.
        """
        p = self.problem
        bad: list[str] = []
        if not self.success:
            return bad if not any(self.routes) else [f"status {self.status} but routes are given"]
        if len(self.routes) > p.n_vehicles:
            bad.append(f"{len(self.routes)} routes for {p.n_vehicles} vehicles")
        where: dict[int, tuple[int, int]] = {}
        for v, route in enumerate(self.routes):
            for pos, i in enumerate(route):
                if not 0 <= i < p.n_nodes:
                    bad.append(f"vehicle {v}: unknown node {i}")
                elif i in where:
                    bad.append(f"node {p.node_labels[i]} served twice")
                else:
                    where[i] = (v, pos)
        missing = [p.node_labels[i] for i in range(p.n_nodes) if i not in where]
        if missing:
            bad.append(f"nodes never served: {missing[:10]}")
        for k, chain in enumerate(p.requests):
            placed = [where.get(i) for i in chain]
            if None in placed:
                continue
            if len({v for v, _ in placed}) != 1:
                bad.append(f"{p.request_names[k]}: split over vehicles")
            elif any(a[1] >= b[1] for a, b in zip(placed, placed[1:], strict=False)):
                bad.append(f"{p.request_names[k]}: chain out of order")
        for v, route in enumerate(self.routes):
            if any(not 0 <= i < p.n_nodes for i in route):
                continue
            t, load, here = 0.0, 0.0, p.start
            for i in route:
                t = max(t + float(p.travel[here, p.loc[i]]), float(p.ready[i]))
                if t > p.due[i] + TOL:
                    bad.append(f"vehicle {v}: node {p.node_labels[i]} starts at {t:.3f} after its due {p.due[i]:.3f}")
                load += float(p.demand[i])
                if load < -TOL or load > p.capacity + TOL:
                    bad.append(f"vehicle {v}: load {load:g} outside [0, {p.capacity:g}] after {p.node_labels[i]}")
                t += float(p.service[i])
                here = int(p.loc[i])
            if route:
                back = t + float(p.travel[here, p.end])
                if back > p.horizon + TOL:
                    bad.append(f"vehicle {v}: back at {back:.3f} after the horizon {p.horizon:.3f}")
                if abs(load) > TOL:
                    bad.append(f"vehicle {v}: returns with load {load:g}")
        return bad

    def to_record(self) -> dict[str, Any]:
        """The schedule as plain JSON-ready data (one serialiser for CLI, service and benchmarks).

        ``routes`` lists each used vehicle's node labels in visiting order (for Li & Lim files:
        the task ids, depot excluded); ``vehicle_routes`` gives every vehicle's timetable.
        """
        p = self.problem
        vehicle_routes = []
        for v, route in enumerate(self.routes):
            stops = [
                {
                    "node": x.label,
                    "arrival_s": x.arrival_s,
                    "start_s": x.start_s,
                    "departure_s": x.departure_s,
                    "load": x.load,
                }
                for x in self.visits[v]
            ]
            entry: dict[str, Any] = {"vehicle": v, "stops": stops, "return_s": self.return_s(v)}
            if self.leg_path is not None and route:
                entry["legs"] = [np.asarray(self.leg_path(a, b)).tolist() for a, b in self.arcs(v)]
            vehicle_routes.append(entry)
        return {
            "problem": p.name,
            "status": str(self.status),
            "reason": self.reason,
            "solver": self.solver,
            "optimal": self.optimal,
            "seed": self.seed,
            "solve_time_s": self.time_s,
            "vehicles": self.vehicles,
            "distance": self.distance,
            "distance_unit": p.distance_unit,
            "travel_time_s": self.travel_time_s,
            "makespan_s": self.makespan_s,
            "lateness_s": self.lateness_s,
            "objective": self.objective if self.success else None,
            "routes": [[p.node_labels[i] for i in r] for r in self.routes if r],
            "vehicle_routes": vehicle_routes,
        }
