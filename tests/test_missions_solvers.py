"""The mission solvers against independent oracles: brute force, each other, Li & Lim best-known."""

from __future__ import annotations

import csv
import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from missions_cases import brute_force, random_problem, route_feasible, witness_problem
from petropath.errors import InvalidMission
from petropath.missions.exact import solve_exact
from petropath.missions.lilim import read_lilim
from petropath.missions.ortools_model import solve_ortools
from petropath.missions.schedule import Schedule
from petropath.planners.result import Status

LILIM = Path(__file__).parent / "data" / "lilim"


def _bks() -> dict[str, tuple[int, float]]:
    with open(LILIM / "best_known.csv") as f:
        return {r["instance"]: (int(r["routes"]), float(r["distance"])) for r in csv.DictReader(f)}


# ----------------------------------------------------------------------------- exact vs brute force
CASES = [dict(n_requests=2, max_chain=2, tight=t, vehicle_cost=c, capacity=cap)
         for t in (0.6, 1.0) for c in (0.0, 5.0) for cap in (2.0, 4.0)]
CASES += [dict(n_requests=3, max_chain=1, tight=t, vehicle_cost=c) for t in (0.5, 1.0) for c in (0.0, 20.0)]


@pytest.mark.parametrize("case", range(len(CASES)))
@pytest.mark.parametrize("seed", range(3))
def test_exact_equals_brute_force(case: int, seed: int) -> None:
    p = random_problem(1000 * case + seed, **CASES[case])
    best = brute_force(p)
    s = solve_exact(p)
    assert s is not None and s.optimal and s.solver == "exact"
    if math.isinf(best):
        assert s.status is Status.INFEASIBLE and not s.routes
    else:
        assert s.status is Status.SUCCESS
        assert s.check() == []
        assert all(route_feasible(p, r) for r in s.routes)
        assert s.objective == pytest.approx(best, rel=1e-9, abs=1e-9)


def test_exact_label_budget_gives_up() -> None:
    assert solve_exact(random_problem(5, n_requests=4, max_chain=2), max_labels=10) is None


# ----------------------------------------------------------------------------- OR-Tools vs exact
@pytest.mark.parametrize("seed", range(6))
def test_ortools_reaches_the_exact_optimum(seed: int) -> None:
    p = random_problem(100 + seed, n_requests=3, max_chain=2, vehicle_cost=0.0)
    exact = solve_exact(p)
    o = solve_ortools(p, time_limit_s=0.5, seed=seed)
    if exact.status is Status.INFEASIBLE:  # proven: OR-Tools must not find anything
        assert not o.success
        return
    assert o.status is Status.SUCCESS and o.solver == "ortools" and not o.optimal
    assert o.check() == [] and all(route_feasible(p, r) for r in o.routes)
    assert o.objective >= exact.objective - 1e-6  # nothing beats a proven optimum
    assert o.objective == pytest.approx(exact.objective, rel=1e-6)


@pytest.mark.parametrize("seed", range(3))
def test_ortools_pickup_delivery_with_vehicle_cost(seed: int) -> None:
    p = random_problem(200 + seed, n_requests=4, max_chain=1, vehicle_cost=30.0)
    exact, o = solve_exact(p), solve_ortools(p, time_limit_s=0.5)
    assert o.check() == []
    assert o.vehicles == exact.vehicles
    assert o.objective == pytest.approx(exact.objective, rel=1e-6)


# ----------------------------------------------------------------------------- the checker itself
def test_check_finds_broken_schedules() -> None:
    p = random_problem(3, n_requests=2, max_chain=2, tight=3.0, capacity=10.0)
    good = solve_exact(p)
    assert good.success and good.check() == []
    route = next(r for r in good.routes if r)
    chain = p.requests[0]
    swapped = list(route)
    a, b = swapped.index(chain[0]), swapped.index(chain[1])
    swapped[a], swapped[b] = swapped[b], swapped[a]
    broken = [tuple(swapped) if r == route else r for r in good.routes]
    assert any("order" in v or "load" in v for v in Schedule(p, tuple(broken), Status.SUCCESS, "", "test").check())
    missing = [tuple(i for i in r if i != chain[-1]) for r in good.routes]
    assert any("never served" in v for v in Schedule(p, tuple(missing), Status.SUCCESS, "", "test").check())
    tight = random_problem(3, n_requests=2, max_chain=2, tight=3.0, capacity=0.5)
    assert any("load" in v for v in Schedule(tight, good.routes, Status.SUCCESS, "", "test").check())


# ----------------------------------------------------------------------------- Li & Lim
def lilim_check(path: Path, routes: list[list[int]]) -> tuple[int, float]:
    """Verify routes (task ids) against the raw file; return (vehicles, distance)."""
    lines = [ln.split() for ln in path.read_text().splitlines() if ln.strip()]
    K, Q = int(lines[0][0]), float(lines[0][1])
    t = {int(r[0]): [float(x) for x in r[1:]] for r in lines[1:]}  # x y dem ready due service p d
    seen = [i for r in routes for i in r]
    assert sorted(seen) == sorted(k for k in t if k), "every task exactly once"
    assert len([r for r in routes if r]) <= K
    total = 0.0
    for r in routes:
        time_, load, here, pos = 0.0, 0.0, 0, {}
        for k, i in enumerate(r):
            x, y, dem, ready, due, serv, pick, deliv = t[i]
            d = math.dist(t[here][:2], (x, y))
            total += d
            time_ = max(time_ + d, ready)
            assert time_ <= due + 1e-6, f"task {i} late"
            load += dem
            assert -1e-9 <= load <= Q + 1e-9, f"capacity after task {i}"
            if pick:  # a delivery: its pickup earlier on this route
                assert int(pick) in pos, f"delivery {i} before its pickup"
            pos[i] = k
            time_ += serv
            here = i
        d = math.dist(t[here][:2], t[0][:2])
        total += d
        assert time_ + d <= t[0][4] + 1e-6, "back after the depot closes"
    return len([r for r in routes if r]), total


def _sintef_routes(path: Path) -> list[list[int]]:
    return [[int(x) for x in ln.split(":")[1].split()] for ln in path.read_text().splitlines()
            if ln.startswith("Route")]


@pytest.mark.parametrize("name", ["lc101", "lc201", "lr101", "lr201", "lrc101"])
def test_lilim_checker_accepts_the_best_known(name: str) -> None:
    routes = _sintef_routes(LILIM / "solutions" / f"{name}.txt")
    vehicles, dist = lilim_check(LILIM / "instances" / f"{name}.txt", routes)
    assert (vehicles, round(dist, 2)) == (_bks()[name][0], round(_bks()[name][1], 2))


@pytest.mark.parametrize("name", ["lc101", "lc201"])
def test_ortools_on_lilim(name: str) -> None:
    path = LILIM / "instances" / f"{name}.txt"
    s = solve_ortools(read_lilim(path), time_limit_s=3.0)
    assert s.success and s.check() == []
    rec = s.to_record()
    vehicles, dist = lilim_check(path, rec["routes"])
    assert vehicles == rec["vehicles"] and dist == pytest.approx(rec["distance"], rel=1e-9)
    assert rec["distance_unit"] == "units"  # the benchmark's coordinates have no unit
    bks_v, bks_d = _bks()[name]
    assert vehicles <= bks_v + 1
    if vehicles == bks_v:
        assert dist <= 1.05 * bks_d


@pytest.mark.parametrize(
    "text",
    ["", "25 200\n0 40 50 0 0 1236 0 0 0\n", "25 200 1\n0 40 50 0 0 1236 0 0 0\n1 1 1 10 0 9 1 0 2\n",
     "25 200 1\n0 40 50 0 0 1236 0 0 0\n1 1 1 10 0 9 1 0 2\n2 1 1 -10 0 9 1 1 0\n3 x 1 1 1 1 1 1 1\n",
     "25 200 1\n0 40 50 0 0 1236 0 0 0\n1 1 1 10 0 9 1 0 5\n2 1 1 -10 0 9 1 1 0\n",
     "1.5 200 1\n0 40 50 0 0 1236 0 0 0\n1 1 1 10 0 9 1 0 2\n2 1 1 -10 0 9 1 1 0\n",
     "2 200 1\n0 40 50 0 0 nan 0 0 0\n1 1 1 10 0 9 1 0 2\n2 1 1 -10 0 9 1 1 0\n"],
)
def test_lilim_reader_rejects_malformed(text: str) -> None:
    with pytest.raises(InvalidMission):
        read_lilim("bad.txt", text=text)


@pytest.mark.parametrize(
    "text, why",
    [
        ("25 200 2\n0 40 50 0 0 1236 0 0 0\n1 1 1 10 0 9 1 0 2\n2 1 1 -10 0 9 1 1 0\n", "vehicle speed 2"),
        ("25 200 1\n0 40 50 0 100 1236 0 0 0\n1 1 1 10 0 9 1 0 2\n2 1 1 -10 0 9 1 1 0\n", "ready time 100"),
    ],
)
def test_lilim_reader_refuses_fields_it_would_misread(text: str, why: str) -> None:
    # a speed of 2 and a depot opening at 100 were silently read as 1 and 0 (QA, session 25)
    with pytest.raises(InvalidMission, match=why):
        read_lilim("x.txt", text=text)
    read_lilim("x.txt", text=text.replace("25 200 2", "25 200 0").replace(" 0 100 1236", " 0 0 1236"))


def test_lilim_reader_shape() -> None:
    p = read_lilim(LILIM / "instances" / "lc101.txt")
    assert (p.n_nodes, len(p.requests), p.n_vehicles, p.capacity) == (106, 53, 25, 200.0)
    assert np.allclose(p.travel, p.travel.T) and p.node_labels[0] == 1


@pytest.mark.parametrize("seed", range(6))
def test_ortools_serves_long_chains_with_one_robot(seed: int) -> None:
    # chains of 3-4 stops and one robot: OR-Tools' soft same-vehicle constraint stalled every
    # search (3 of 6 loose missions "found no schedule"), though serving them in turn is valid
    import dataclasses

    p = random_problem(100 + seed, n_requests=6, max_chain=3, n_vehicles=1, tight=100.0, capacity=100.0)
    p = dataclasses.replace(p, horizon=1e6)
    s = solve_ortools(p, time_limit_s=1.0)
    assert s.status is Status.SUCCESS and s.check() == [], s.reason


def test_ortools_windows_narrower_than_its_unit_and_unbounded_ones() -> None:
    import dataclasses

    p = random_problem(7, n_requests=2, max_chain=2, n_vehicles=1, tight=100.0)
    first = p.requests[0][0]
    ready = p.ready.copy()
    due = p.due.copy()
    ready[first] = due[first] = 10.0004  # no millisecond inside: an empty range made OR-Tools raise
    due[p.requests[1][0]] = math.inf
    q = dataclasses.replace(p, ready=ready, due=due)
    s = solve_ortools(q, time_limit_s=1.0)
    assert s.status is Status.SUCCESS and s.check() == [], s.reason
    ready[first] = due[first] + 1  # an empty window, called directly (solve() screens it out)
    s = solve_ortools(dataclasses.replace(p, ready=ready, due=due), time_limit_s=1.0)
    assert s.status is Status.INFEASIBLE and "window" in s.reason


def test_the_exact_solver_keeps_the_time_limit():
    # 12 one-stop requests, 12 robots: 53,248 states, under the exact solver's limit, took 13 s
    # under time_limit_s=1 (the limit was only recorded for it)
    import time

    from petropath.missions.exact import EXACT_STATE_LIMIT, exact_state_bound
    from petropath.missions.problem import Problem
    from petropath.missions.solve import solve

    rng = np.random.default_rng(0)
    n = 12
    travel = rng.random((n + 1, n + 1)) * 100
    np.fill_diagonal(travel, 0)
    cost = 100.0 - travel
    np.fill_diagonal(cost, 0)
    ready = rng.random(n) * 1000
    p = Problem(
        name="t", travel=travel, cost=cost, distance=cost, loc=np.arange(1, n + 1), ready=ready, due=ready + 1e5,
        service=np.zeros(n), demand=np.zeros(n), requests=tuple((i,) for i in range(n)),
        request_names=tuple(f"s{i}" for i in range(n)), node_labels=tuple(range(1, n + 1)), n_vehicles=n,
        capacity=0.0, start=0, end=0, horizon=1e6, vehicle_cost=0.0,
    )  # fmt: skip
    assert exact_state_bound(p) <= EXACT_STATE_LIMIT
    t0 = time.perf_counter()
    s = solve(p, time_limit_s=1.0)
    assert time.perf_counter() - t0 < 3.0 and s.status.value == "success" and s.check() == []
    t0 = time.perf_counter()
    s = solve(p, time_limit_s=0.3, solver="exact")
    assert time.perf_counter() - t0 < 2.0 and s.status.value == "timeout" and "exact solver" in s.reason


def test_a_deadline_set_by_the_shift_is_named_as_the_shift():
    # a QA find: a mission caps every deadline by its shift, and a sample its 1 s shift could not
    # serve was refused "after its deadline 1.0 s" though its own deadline was 729 s
    from petropath.missions.problem import Problem
    from petropath.missions.screen import screen

    def problem(due: float, horizon: float) -> Problem:
        travel = np.array([[0.0, 30.0], [30.0, 0.0]])
        return Problem(
            name="t", travel=travel, cost=travel, distance=travel, loc=np.array([1]), ready=np.array([25.0]),
            due=np.array([due]), service=np.zeros(1), demand=np.zeros(1), requests=((0,),), request_names=("s0",),
            node_labels=("s0@pickup",), n_vehicles=1, capacity=1.0, start=0, end=0, horizon=horizon, vehicle_cost=0.0,
        )  # fmt: skip

    assert screen(problem(1.0, 1.0)).endswith("after the shift ends at 1.0 s")
    assert screen(problem(10.0, 100.0)).endswith("after its deadline at 10.0 s")


@pytest.mark.parametrize("seed", range(10))
def test_ortools_schedules_tight_windows_with_several_robots(seed: int) -> None:
    # feasible by construction; OR-Tools' insertion heuristics alone found no schedule (or one
    # splitting a chain) for a third of such problems: the ejection-pool insertion steps in
    rng = np.random.default_rng(seed)
    p = witness_problem(seed, n_requests=int(rng.integers(8, 15)), n_vehicles=int(rng.integers(2, 5)), slack=0.3)
    s = solve_ortools(p, time_limit_s=1.0, seed=seed)
    assert s.status is Status.SUCCESS and s.check() == [], s.reason
    assert all(route_feasible(p, r) for r in s.routes)
    assert sorted(i for r in s.routes for i in r) == list(range(p.n_nodes))  # each stop once


def _line_problem(demand: list[float], n_vehicles: int, vehicle_cost: float = 0.0, due: float = 100.0):
    # a QA find: the nodes of one chain on a line, 1 m apart, all loads in one chain
    from petropath.missions.problem import Problem

    n = len(demand)
    xy = np.arange(n + 1, dtype=float)
    d = np.abs(xy[:, None] - xy[None])
    return Problem(
        name="round", travel=d, cost=d, distance=d, loc=np.arange(1, n + 1), ready=np.zeros(n), due=np.full(n, due),
        service=np.zeros(n), demand=np.array(demand), requests=(tuple(range(n)),), request_names=("a",),
        node_labels=tuple(range(1, n + 1)), n_vehicles=n_vehicles, capacity=1.0, start=0, end=0, horizon=100.0,
        vehicle_cost=vehicle_cost,
    )  # fmt: skip


@pytest.mark.parametrize(
    ("demand", "n_vehicles", "vehicle_cost"),
    [([1.0, -1 / 3, -1 / 3, -(1 - 2 / 3)], 1, 0.0), ([0.001, -0.0005, -0.0005], 2, 0.0),
     ([0.001, -0.0005, -0.0005], 2, 10.0)],
)  # fmt: skip
def test_a_chains_integer_loads_net_to_zero(demand: list[float], n_vehicles: int, vehicle_cost: float) -> None:
    # a QA find: each negative load change was rounded up in size on its own, so +1, -1/3, -1/3,
    # -1/3 became +1000, -334, -334, -334 and OR-Tools "found no schedule" that the exact solver found
    from petropath.missions.scaled import scaled
    from petropath.missions.solve import solve

    p = _line_problem(demand, n_vehicles, vehicle_cost)
    z = scaled(p, 1000)
    carried = np.cumsum(z.load[1:-1])
    assert carried[-1] == 0 and carried.min() >= 0
    assert np.all(carried >= np.cumsum(p.demand) * 1000 - 1e-6)  # feasible-side: never below the real load
    for solver in ("exact", "ortools"):
        s = solve(p, time_limit_s=2.0, solver=solver)
        assert s.status is Status.SUCCESS and s.check() == [] and s.routes[0] == tuple(range(len(demand))), s.reason


def test_auto_says_where_its_time_went_when_nothing_is_found(monkeypatch) -> None:
    # auto gives the exact solver half the limit and OR-Tools the rest; OR-Tools' reason gives its
    # own share ("in 0.496587 s" for a 1 s limit), so the reason now says the exact solver ran first
    import importlib

    solve_mod = importlib.import_module("petropath.missions.solve")  # the package's `solve` is the function

    p = random_problem(3, n_requests=2, max_chain=2, n_vehicles=1, tight=100.0)
    monkeypatch.setattr(solve_mod, "solve_exact", lambda problem, time_limit_s: None)
    monkeypatch.setattr(
        solve_mod, "solve_ortools",
        lambda problem, time_limit_s, seed: Schedule(
            problem, (), Status.TIMEOUT, f"OR-Tools found no feasible schedule in {time_limit_s:g} s", "ortools",
            False, time_limit_s, seed,
        ),
    )  # fmt: skip
    s = solve_mod.solve(p, time_limit_s=1.0)
    assert s.status is Status.TIMEOUT
    assert s.reason.startswith("the exact solver did not finish in ") and ", then OR-Tools found no" in s.reason


@pytest.mark.parametrize("seed", range(8))
def test_exact_respects_capacity_at_every_stop_of_a_chain(seed: int) -> None:
    # it checked a chain's load only at its first stop: a chain of +1, +1, -2 under capacity 1
    # came back "proven optimal" at load 2 (QA, session 25); loads that rise mid-chain are legal
    rng = np.random.default_rng(seed)
    p = random_problem(7000 + seed, n_requests=2, max_chain=3, tight=1.0, vehicle_cost=0.0, capacity=2.0)
    demand = np.zeros(p.n_nodes)
    for chain in p.requests:  # random steps that keep the chain's own load in [0, 2] and end at 0
        load = 0.0
        for i in chain[:-1]:
            step = float(rng.integers(-int(load), 3 - int(load)))
            demand[i], load = step, load + step
        demand[chain[-1]] = -load
    p = dataclasses.replace(p, demand=demand, capacity=float(rng.choice([1.0, 2.0])))
    best = brute_force(p)
    s = solve_exact(p)
    assert s is not None and s.optimal
    if math.isinf(best):
        assert s.status is Status.INFEASIBLE and not s.routes
    else:
        assert s.status is Status.SUCCESS and s.check() == []
        assert s.objective == pytest.approx(best, rel=1e-9, abs=1e-9)
