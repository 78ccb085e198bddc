"""Random small routing problems for the mission tests (seeded), and an independent evaluator."""

from __future__ import annotations

import itertools

import numpy as np

from petropath.missions.problem import Problem


def random_problem(seed: int, *, n_requests: int = 2, max_chain: int = 2, n_vehicles: int = 2,
                   tight: float = 1.0, capacity: float | None = None, vehicle_cost: float = 0.0) -> Problem:
    """Euclidean locations in a 10 x 10 square; request r visits a pickup then 1..max_chain stations."""
    rng = np.random.default_rng(seed)
    n_stations = 3
    pts = rng.uniform(0, 10, size=(1 + n_stations + n_requests, 2))  # depot, stations, pickups
    d = np.hypot(*(pts[:, None] - pts[None, :]).transpose(2, 0, 1))
    loc, ready, due, service, demand, requests = [], [], [], [], [], []
    for r in range(n_requests):
        m = int(rng.integers(1, max_chain + 1))
        stations = rng.choice(n_stations, size=m, replace=False) + 1
        q = float(rng.integers(1, 4))
        r0 = float(rng.uniform(0, 20))
        deadline = r0 + tight * float(rng.uniform(20, 60))
        chain = []
        for j, location in enumerate([1 + n_stations + r, *stations]):
            chain.append(len(loc))
            loc.append(int(location))
            ready.append(r0 if j == 0 else 0.0)
            due.append(deadline)
            service.append(float(rng.uniform(0, 3)))
            demand.append(q if j == 0 else (-q if j == m else 0.0))
        requests.append(tuple(chain))
    return Problem(
        name=f"random-{seed}", travel=d, cost=d, distance=d, loc=np.array(loc), ready=np.array(ready),
        due=np.array(due), service=np.array(service), demand=np.array(demand), requests=tuple(requests),
        request_names=tuple(f"s{r}" for r in range(n_requests)), node_labels=tuple(range(len(loc))),
        n_vehicles=n_vehicles, capacity=float(capacity if capacity is not None else 4.0), start=0, end=0,
        horizon=150.0, vehicle_cost=vehicle_cost,
    )


def route_feasible(p: Problem, route: tuple[int, ...]) -> bool:
    """One vehicle's route from scratch: windows with waiting, capacity, chain order, empty at the end."""
    t, load, here = 0.0, 0.0, p.start
    served: set[int] = set()
    for i in route:
        for chain in p.requests:
            if i in chain:
                before = chain[: chain.index(i)]
                if any(b not in served for b in before):
                    return False
        t = max(t + p.travel[here, p.loc[i]], p.ready[i])
        if t > p.due[i] + 1e-6:
            return False
        load += p.demand[i]
        if load > p.capacity + 1e-6:
            return False
        t += p.service[i]
        here = p.loc[i]
        served.add(i)
    if any((set(c) & served) and not set(c) <= served for c in p.requests):
        return False
    return t + p.travel[here, p.end] <= p.horizon + 1e-6


def brute_force(p: Problem) -> float:
    """Best objective over every permutation of the nodes split into at most n_vehicles routes (inf if none)."""
    best = float("inf")
    n = p.n_nodes
    for perm in itertools.permutations(range(n)):
        for cuts in range(min(p.n_vehicles, n)):
            for where in itertools.combinations(range(1, n), cuts):
                bounds = (0, *where, n)
                routes = tuple(perm[a:b] for a, b in itertools.pairwise(bounds))
                if all(route_feasible(p, r) for r in routes):
                    best = min(best, p.objective(routes))
    return best


def witness_problem(seed: int, *, n_requests: int, n_vehicles: int, max_chain: int = 4, slack: float = 1.0) -> Problem:
    """A problem built around a schedule known to be valid (so feasible by construction): each
    request's chain is given to a random vehicle, the vehicles' stops interleaved at random and
    driven in that order, and every window drawn around the time the stop is reached there
    (ready at most ``50 slack`` s before, due at most ``100 slack`` s after), the capacity the
    largest load on board and the horizon after the last return. Distance objective (no vehicle
    cost). From a QA session's generator (session 24), where OR-Tools alone found no schedule for
    33 of 74 such problems with several robots."""
    rng = np.random.default_rng(seed)
    R, K = n_requests, n_vehicles
    L = int(rng.integers(3, 2 * R + 4))
    xy = rng.uniform(0, 100, (L, 2))
    d = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))
    lens = [int(rng.integers(1, max_chain + 1)) for _ in range(R)]
    loads = [float(rng.integers(1, 3)) if m > 1 else 0.0 for m in lens]
    vehicle = rng.integers(0, K, R)
    n = sum(lens)
    locs = [int(rng.integers(1, L)) for _ in range(n)]
    service = np.array([float(rng.choice([0.0, 10.0, 30.0])) for _ in range(n)])
    starts = np.cumsum([0, *lens])
    requests = tuple(tuple(range(starts[k], starts[k + 1])) for k in range(R))
    demand = np.zeros(n)
    for k, chain in enumerate(requests):
        if len(chain) > 1:
            demand[chain[0]], demand[chain[-1]] = loads[k], -loads[k]
    end = int(rng.integers(0, L))
    ready, due = np.zeros(n), np.zeros(n)
    most, horizon = 0.0, 0.0
    for v in range(K):
        left = {k: 0 for k in range(R) if vehicle[k] == v}
        t, here, load = 0.0, 0, 0.0
        while left:
            k = int(rng.choice(list(left)))
            i = requests[k][left[k]]
            left[k] += 1
            if left[k] == len(requests[k]):
                del left[k]
            t += d[here, locs[i]] + (float(rng.uniform(0, 20)) if rng.random() < 0.3 else 0.0)
            ready[i] = max(0.0, t - float(rng.uniform(0, 50 * slack))) if rng.random() < 0.5 else t
            due[i] = t + float(rng.uniform(0, 100 * slack))
            load += demand[i]
            most = max(most, load)
            t += service[i]
            here = locs[i]
        horizon = max(horizon, t + d[here, end])
    horizon += float(rng.uniform(0, 100 * slack))
    return Problem(
        name=f"witness-{seed}", travel=d, cost=d, distance=d, loc=np.array(locs), ready=ready, due=due,
        service=service, demand=demand, requests=requests, request_names=tuple(f"r{k}" for k in range(R)),
        node_labels=tuple(range(n)), n_vehicles=K, capacity=most, start=0, end=end, horizon=horizon,
        vehicle_cost=0.0, coords=xy,
    )  # fmt: skip
