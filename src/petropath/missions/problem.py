"""The routing problem every solver sees: nodes with time windows, ordered request chains, a fleet.

A :class:`Problem` is what a mission (or a Li & Lim file) becomes once the travel times between
its locations are known. It is deliberately small and solver-neutral: the OR-Tools model, the
exact dynamic programme, :class:`~petropath.missions.schedule.Schedule` and its checker all read
the same arrays.

Conventions (the Li & Lim PDPTW conventions, extended to chains):

- Locations ``0..L-1`` index the square matrices ``travel`` and ``cost``; node ``i`` sits at
  location ``loc[i]``. Several nodes may share a location (two samples bound for one station).
- A request is an ordered chain of nodes ``(pickup, stop_1, ..., stop_m)``, served by one
  vehicle in that order (a chain of one node is a plain visit, as in a travelling-salesman
  tour). Its load is on board from the pickup until its last stop
  (``demand`` is ``+load`` at the pickup, ``-load`` at the last stop, 0 in between).
- Service at node ``i`` starts at ``max(arrival, ready[i])`` and must start no later than
  ``due[i]``; the vehicle leaves ``service[i]`` later. Waiting is allowed.
- Every vehicle leaves location ``start`` at time >= 0 and must be back at ``end`` by
  ``horizon``. Only vehicles that serve something count as used.
- The objective is ``vehicle_cost * vehicles used + sum of cost[a, b] over driven arcs``; a large
  ``vehicle_cost`` makes it hierarchical (fewest vehicles first, then cost), as Li & Lim rank.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from petropath.errors import InvalidParameter

__all__ = ["Problem"]


def _array(name: str, value: object, dtype: type, shape: tuple[int, ...]) -> np.ndarray:
    a = np.array(value, dtype=dtype)
    if a.shape != shape:
        raise InvalidParameter(f"{name} must have shape {shape}, got {a.shape}")
    if dtype is float and not np.all(np.isfinite(a) | (a == np.inf)):
        raise InvalidParameter(f"{name} must not contain NaN or -inf")
    a.setflags(write=False)
    return a


#: the largest time (s) or other magnitude a mission or a Li & Lim file may name (31.7 years):
#: the OR-Tools model scales them to integer milliseconds, and 1e16 s overflowed its int64 arrays
MAX_TIME_S = 1e9


@dataclass(frozen=True, eq=False)
class Problem:
    """A pickup-and-delivery problem with time windows and ordered chains (see module notes).

    Parameters
    ----------
    name : str
        For records and messages.
    travel : ndarray, shape (L, L)
        Travel time between locations, seconds (Li & Lim: time units = distance); ``inf`` when
        one cannot reach the other.
    cost : ndarray, shape (L, L)
        Arc cost between locations (Li & Lim: the Euclidean distance).
    distance : ndarray, shape (L, L)
        Driven distance between locations (in ``distance_unit``), reported, not optimised
        unless it is also ``cost``.
    loc : ndarray, shape (N,)
        Location of each node.
    ready, due, service : ndarray, shape (N,)
        Time window and service duration of each node, seconds.
    demand : ndarray, shape (N,)
        Load change at each node.
    requests : tuple of tuple of int
        The ordered node chains; every node belongs to exactly one.
    request_names : tuple of str
        One name per request (the sample's name), used in reasons.
    node_labels : tuple
        One label per node for output (Li & Lim task ids, or ``"sample@station"``).
    n_vehicles : int
        Vehicles available.
    capacity : float
        Load each vehicle can carry at once.
    start, end : int
        Depot locations.
    horizon : float
        Latest return time to ``end``, seconds.
    vehicle_cost : float
        Fixed cost of each used vehicle, in ``cost`` units.
    coords : ndarray, shape (L, 2), optional
        Where each location is, for figures (cells ``(x, y)`` on a plant map, the plane for Li & Lim).
    distance_unit : str
        What ``distance`` (and a schedule's distance) is measured in: ``"m"`` on a plant map,
        ``"units"`` for a benchmark's unitless coordinates (Li & Lim; its times are in the same units).
    """

    name: str
    travel: np.ndarray
    cost: np.ndarray
    distance: np.ndarray
    loc: np.ndarray
    ready: np.ndarray
    due: np.ndarray
    service: np.ndarray
    demand: np.ndarray
    requests: tuple[tuple[int, ...], ...]
    request_names: tuple[str, ...]
    node_labels: tuple
    n_vehicles: int
    capacity: float
    start: int
    end: int
    horizon: float
    vehicle_cost: float = 0.0
    coords: np.ndarray | None = None
    distance_unit: str = "m"

    def __post_init__(self) -> None:
        if self.distance_unit not in ("m", "units"):
            raise InvalidParameter(f"distance_unit must be 'm' or 'units', got {self.distance_unit!r}")
        L = int(np.asarray(self.travel).shape[0]) if np.ndim(self.travel) == 2 else -1
        if L <= 0:
            raise InvalidParameter("travel must be a non-empty square matrix")
        for name in ("travel", "cost", "distance"):
            m = _array(name, getattr(self, name), float, (L, L))
            if np.any(m < 0):
                raise InvalidParameter(f"{name} must be >= 0")
            object.__setattr__(self, name, m)
        loc = _array("loc", self.loc, np.int64, (len(np.atleast_1d(self.loc)),))
        n = len(loc)
        if n and (loc.min() < 0 or loc.max() >= L):
            raise InvalidParameter(f"loc must index the {L} locations")
        object.__setattr__(self, "loc", loc)
        for name in ("ready", "due", "service", "demand"):
            object.__setattr__(self, name, _array(name, getattr(self, name), float, (n,)))
        seen = sorted(i for r in self.requests for i in r)
        if seen != list(range(n)):
            raise InvalidParameter("every node must belong to exactly one request")
        if any(len(r) < 1 for r in self.requests):
            raise InvalidParameter("a request needs at least one node")
        object.__setattr__(self, "requests", tuple(tuple(int(i) for i in r) for r in self.requests))
        if len(self.request_names) != len(self.requests) or len(self.node_labels) != n:
            raise InvalidParameter("request_names and node_labels must match requests and nodes")
        if not (isinstance(self.n_vehicles, int | np.integer) and self.n_vehicles >= 1):
            raise InvalidParameter(f"n_vehicles must be an integer >= 1, got {self.n_vehicles!r}")
        for name in ("start", "end"):
            v = getattr(self, name)
            if not (isinstance(v, int | np.integer) and 0 <= v < L):
                raise InvalidParameter(f"{name} must be a location index in [0, {L})")
        if self.coords is not None:
            object.__setattr__(self, "coords", _array("coords", self.coords, float, (L, 2)))
        if not (self.capacity >= 0 and np.isfinite(self.horizon) and self.horizon >= 0 and self.vehicle_cost >= 0):
            raise InvalidParameter("capacity, horizon and vehicle_cost must be finite and >= 0")
        # magnitudes the integer models can hold (1e20 overflowed them, and in floats a load of
        # 1e20 vanished next to a capacity of 1e21, so a 'proven optimal' schedule failed its check)
        if self.capacity > MAX_TIME_S or np.any(np.abs(self.demand) > MAX_TIME_S):
            raise InvalidParameter(f"capacity and loads must be at most {MAX_TIME_S:g}")
        if np.any(self.service < 0) or np.any(np.isinf(self.service)) or np.any(np.isinf(self.ready)):
            raise InvalidParameter("service times must be finite and >= 0, ready times finite")
        for k, chain in enumerate(self.requests):
            carried = np.cumsum(self.demand[list(chain)])
            if carried.min() < -1e-9 or abs(carried[-1]) > 1e-9 * max(1.0, float(np.abs(carried).max())):
                raise InvalidParameter(
                    f"request {self.request_names[k]!r}: its loads must never leave the vehicle with less than "
                    "nothing and must sum to zero (picked up, then delivered)"
                )

    @property
    def n_nodes(self) -> int:
        return len(self.loc)

    @property
    def request_of(self) -> np.ndarray:
        """Request index of every node."""
        r = np.empty(self.n_nodes, np.int64)
        for k, chain in enumerate(self.requests):
            r[list(chain)] = k
        return r

    def objective(self, routes: tuple[tuple[int, ...], ...]) -> float:
        """The objective of ``routes`` (node lists, depots excluded; empty routes are unused)."""
        total = 0.0
        for route in routes:
            if not route:
                continue
            stops = [self.start, *(int(self.loc[i]) for i in route), self.end]
            total += self.vehicle_cost + sum(float(self.cost[a, b]) for a, b in zip(stops, stops[1:], strict=False))
        return total
