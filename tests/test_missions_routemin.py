"""The route minimiser, the LNS and their compiled insertion against independent oracles.

Oracles: brute-force insertion over every gap tuple with an integer route checker written here;
``Schedule.check`` and ``route_feasible`` (missions_cases) on every result; the Li & Lim checker
on the raw file. Step and iteration limits (with generous time limits) make every result a
function of the seed, so nothing here depends on machine speed.
"""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from missions_cases import random_problem, route_feasible
from petropath.errors import InvalidParameter
from petropath.missions.insertion import best_chain_insert, route_times
from petropath.missions.lilim import read_lilim
from petropath.missions.lns import improve_distance
from petropath.missions.ortools_model import solve_ortools
from petropath.missions.problem import Problem
from petropath.missions.routemin import RouteMinParams, applicable, minimise_routes
from petropath.missions.scaled import scaled
from petropath.missions.schedule import Schedule
from petropath.planners.result import Status
from test_missions_solvers import LILIM, _bks, lilim_check

GENEROUS_S = 600.0  # time limits that never bind here: the step limits end every search


def _int_feasible(z, seq: list[int]) -> bool:
    """An integer route (depot, indices..., depot) checked from scratch on the scaled data."""
    t, load = 0, 0
    for a, b in itertools.pairwise(seq):
        t = max(t + int(z.transit[a, b]), int(z.ready[b]))
        if t > z.due[b]:
            return False
        load += int(z.load[b])
        if load < 0 or load > z.capacity:
            return False
    return True


def _as_schedule(p: Problem, routes: list[tuple[int, ...]]) -> Schedule:
    padded = tuple(routes) + ((),) * (p.n_vehicles - len(routes))
    return Schedule(p, padded, Status.SUCCESS, "", "test")


def _assert_valid(p: Problem, routes: list[tuple[int, ...]]) -> None:
    assert len(routes) <= p.n_vehicles
    assert _as_schedule(p, routes).check() == []
    assert all(route_feasible(p, r) for r in routes)


# ----------------------------------------------------------------------------- the compiled insertion
@pytest.mark.parametrize("seed", range(12))
def test_chain_insertion_equals_brute_force(seed: int) -> None:
    p = random_problem(seed, n_requests=4, max_chain=2 + seed % 2, tight=2.0 + seed % 3, capacity=3.0 + seed % 4)
    z = scaled(p, 1000)
    rng = np.random.default_rng(seed)
    order = rng.permutation(len(p.requests))
    route = [i + 1 for r in order[:-1] for i in p.requests[r]]
    seq = [0, *route, p.n_nodes + 1]
    if not _int_feasible(z, seq):  # a route the kernel may assume feasible: shorten until it is
        seq = [0, *(i + 1 for i in p.requests[order[0]]), p.n_nodes + 1]
        if not _int_feasible(z, seq):
            seq = [0, p.n_nodes + 1]
    chain = np.array([i + 1 for i in p.requests[order[-1]]], np.int64)
    m, n = len(chain), len(seq) - 2
    best = math.inf
    for gaps in itertools.combinations_with_replacement(range(n + 1), m):
        new = [x for k in range(n + 2) for x in (seq[k], *(c for c, g in zip(chain, gaps, strict=True) if g == k))]
        if _int_feasible(z, new):
            best = min(best, sum(z.cost[a, b] for a, b in itertools.pairwise(new))
                       - sum(z.cost[a, b] for a, b in itertools.pairwise(seq)))
    W = p.n_nodes + 2
    E, Lt, L = (np.empty(W, np.int64) for _ in range(3))
    arr = np.zeros(W, np.int64)
    arr[: n + 2] = seq
    assert route_times(arr, n, z.transit, z.ready, z.due, z.load, z.capacity, E, Lt, L)
    P = 5 * W**3 + 64  # every state a chain of up to 4 stops can need
    gaps = np.empty(m, np.int64)
    got = best_chain_insert(arr, n, chain, m, z.transit, z.cost, z.ready, z.due, z.load, z.capacity, E, Lt, L,
                            gaps, np.empty((P, 6), np.int64), np.empty(P), np.empty(P, np.int64))
    if math.isinf(best):
        assert math.isinf(got)
    else:
        assert got == pytest.approx(best, abs=1e-9)
        new = [x for k in range(n + 2) for x in (seq[k], *(c for c, g in zip(chain, gaps, strict=True) if g == k))]
        assert _int_feasible(z, new)
        assert sum(z.cost[a, b] for a, b in itertools.pairwise(new)) == pytest.approx(
            sum(z.cost[a, b] for a, b in itertools.pairwise(seq)) + best, abs=1e-9)


# ----------------------------------------------------------------------------- route minimisation
def test_route_minimiser_closes_routes_of_a_trivial_start() -> None:
    # lc101 with one vehicle per request, each request alone on its own route
    p = read_lilim(LILIM / "instances" / "lc101.txt")
    p = dataclasses.replace(p, n_vehicles=len(p.requests))
    trivial = [tuple(c) for c in p.requests]
    routes = minimise_routes(p, time_limit_s=GENEROUS_S, seed=0, params=RouteMinParams(max_steps=300), start=trivial)
    _assert_valid(p, routes)
    assert len(routes) <= _bks()["lc101"][0] + 1 < len(trivial)
    # and the LNS keeps it feasible, never longer, never more vehicles
    better = improve_distance(p, routes, time_limit_s=GENEROUS_S, seed=0, max_iterations=300)
    _assert_valid(p, better)
    assert len(better) <= len(routes)
    assert p.objective(tuple(better)) <= p.objective(tuple(routes)) + 1e-9
    vehicles, dist = lilim_check(LILIM / "instances" / "lc101.txt", [[p.node_labels[i] for i in r] for r in better])
    assert vehicles == len(better) and dist == pytest.approx(_as_schedule(p, better).distance, rel=1e-9)


def test_route_minimiser_reaches_one_vehicle_when_one_serves_all() -> None:
    p = random_problem(1, n_requests=6, max_chain=2, n_vehicles=6, tight=4.0, capacity=20.0, vehicle_cost=100.0)
    witness = tuple(i for r in sorted(range(6), key=lambda r: p.due[p.requests[r][-1]]) for i in p.requests[r])
    assert route_feasible(p, witness)  # one vehicle can serve everything: the minimiser must find one
    trivial = [tuple(c) for c in p.requests]
    routes = minimise_routes(p, time_limit_s=GENEROUS_S, seed=3, params=RouteMinParams(max_steps=2000), start=trivial)
    _assert_valid(p, routes)
    assert len(routes) == 1


@pytest.mark.parametrize("name", ["lr104", "lrc106"])
def test_route_minimiser_on_tight_lilim_sets(name: str) -> None:
    # the tight-window random sets where OR-Tools' route elimination stalled 2-3 above best-known
    path = LILIM / "instances" / f"{name}.txt"
    p = read_lilim(path)
    routes = minimise_routes(p, time_limit_s=GENEROUS_S, seed=0, params=RouteMinParams(max_steps=1500))
    _assert_valid(p, routes)
    vehicles, _ = lilim_check(path, [[p.node_labels[i] for i in r] for r in routes])
    assert vehicles == len(routes) <= _bks()[name][0] + 1


problems = st.builds(
    lambda seed, n, chain, k, tight, cap: random_problem(seed, n_requests=n, max_chain=chain, n_vehicles=k,
                                                         tight=tight, capacity=cap, vehicle_cost=50.0),
    st.integers(0, 10**6), st.integers(1, 6), st.integers(1, 3), st.integers(1, 4),
    st.sampled_from([0.5, 1.0, 2.0, 4.0]), st.sampled_from([3.0, 4.0, 8.0]),
)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(p=problems, seed=st.integers(0, 3))
def test_route_minimiser_and_lns_properties(p: Problem, seed: int) -> None:
    assert applicable(p) is None
    prm = RouteMinParams(max_steps=40)
    routes = minimise_routes(p, time_limit_s=GENEROUS_S, seed=seed, params=prm)
    assert routes == minimise_routes(p, time_limit_s=GENEROUS_S, seed=seed, params=prm)  # seeded
    if routes is None:  # no first schedule within the step limit: allowed, but then none exists alone
        return
    _assert_valid(p, routes)
    again = minimise_routes(p, time_limit_s=GENEROUS_S, seed=seed + 1, params=prm, start=routes)
    _assert_valid(p, again)
    assert len(again) <= len(routes)  # never more vehicles than the start
    better = improve_distance(p, again, time_limit_s=GENEROUS_S, seed=seed, max_iterations=30)
    _assert_valid(p, better)
    assert len(better) <= len(again)
    assert p.objective(tuple(better)) <= p.objective(tuple(again)) + 1e-9


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(p=problems)
def test_solve_with_vehicle_cost_is_always_checked(p: Problem) -> None:
    s = solve_ortools(p, time_limit_s=0.3, seed=1)
    assert s.check() == []
    if s.success:
        assert all(route_feasible(p, r) for r in s.routes)


def test_bad_start_and_parameters_are_refused() -> None:
    p = random_problem(2, n_requests=3, max_chain=1, n_vehicles=3, vehicle_cost=10.0)
    with pytest.raises(InvalidParameter):
        minimise_routes(p, time_limit_s=1.0, start=[tuple(p.requests[0])])  # not every request served
    with pytest.raises(InvalidParameter):
        RouteMinParams(kmax=0)
    with pytest.raises(InvalidParameter):
        RouteMinParams(max_steps=-1)


def test_the_warm_up_compiles_every_kernel_the_searches_call():
    """A time limit is for searching: every kernel the route minimiser and the LNS call from
    Python is compiled by the warm-up, before the clock starts (the ejection kernel once was
    not, and a fresh install spent lc101's 3 s budget compiling it)."""
    from petropath.missions import insertion, ortools_model

    ortools_model._compiled()
    for name in ("route_times", "insert_chain", "best_insert_any", "best_ejection", "repair"):
        assert getattr(insertion, name).signatures, name


def test_shaw_relatedness_with_an_open_deadline_is_finite() -> None:
    # a QA find: a deadline of inf (a Problem built in code) made inf - inf, the whole matrix NaN
    # (a RuntimeWarning) and Shaw removal a random one
    import warnings

    from petropath.missions.lns import _relatedness

    xy = np.array([[0, 0], [1, 0], [2, 0], [3, 0.0]])
    d = np.hypot(*(xy[:, None] - xy[None]).transpose(2, 0, 1))
    p = Problem(
        name="inf", travel=d, cost=d, distance=d, loc=np.array([1, 2, 3, 1]), ready=np.zeros(4),
        due=np.array([np.inf, np.inf, 50, 50]), service=np.zeros(4), demand=np.array([1, -1, 1, -1.0]),
        requests=((0, 1), (2, 3)), request_names=("a", "b"), node_labels=(1, 2, 3, 4), n_vehicles=2, capacity=2.0,
        start=0, end=0, horizon=100.0, vehicle_cost=10,
    )  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = _relatedness(p)
        better = improve_distance(p, [(0, 1), (2, 3)], time_limit_s=GENEROUS_S, seed=0, max_iterations=50)
    assert np.all(np.isfinite(r)) and r[0, 0] == r[1, 1] == 0.0 and r[0, 1] == r[1, 0] > 0
    # the open deadline counts as the horizon: the same matrix as with due = horizon
    q = dataclasses.replace(p, due=np.array([100.0, 100.0, 50, 50]))
    assert np.array_equal(r, _relatedness(q))
    _assert_valid(p, better)


@pytest.mark.parametrize("seed", range(3))
def test_the_distance_search_keeps_routes_feasible_without_the_triangle_inequality(seed):
    # loc 2 is reachable in time only via loc 1: taking B's stop out of the second route left C
    # late, and the cheaper broken schedule was kept (QA, session 25)
    from petropath.missions.lns import improve_distance
    from petropath.missions.problem import Problem

    T = np.ones((4, 4))
    np.fill_diagonal(T, 0)
    T[0, 2] = T[3, 2] = 100.0
    C = np.ones((4, 4))
    np.fill_diagonal(C, 0)
    C[1, 2] = 50.0
    p = Problem(name="nm", travel=T, cost=C, distance=T, loc=np.array([1, 2, 3, 3, 3]), ready=np.zeros(5),
                due=np.array([1000, 10, 1000, 1000, 1000.0]), service=np.zeros(5), demand=np.zeros(5),
                requests=((0,), (1,), (2,), (3,), (4,)), request_names=tuple("ABCDE"), node_labels=tuple("ABCDE"),
                n_vehicles=2, capacity=1.0, start=0, end=0, horizon=1000.0)  # fmt: skip
    start = [(0, 1), (2, 3, 4)]
    routes = improve_distance(p, start, time_limit_s=5.0, seed=seed, max_iterations=300)
    assert all(route_feasible(p, r) for r in routes)
    assert p.objective(routes) <= p.objective(start) + 1e-9
