"""Multi-stop routes: the order optimiser against brute force, and the joined path."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import petropath as pp
from petropath.geometry import path_is_free
from petropath.routes import best_order, plan_route


def _brute(cost: np.ndarray, ret: bool) -> float:
    n = cost.shape[0]
    best = math.inf
    for perm in itertools.permutations(range(1, n)):
        o = (0, *perm)
        c = sum(cost[a, b] for a, b in itertools.pairwise(o)) + (cost[o[-1], 0] if ret else 0.0)
        best = min(best, c)
    return best


def _total(cost: np.ndarray, order: list[int], ret: bool) -> float:
    return sum(cost[a, b] for a, b in itertools.pairwise(order)) + (cost[order[-1], 0] if ret else 0.0)


@settings(max_examples=60, deadline=None)
@given(n=st.integers(2, 7), seed=st.integers(0, 10_000), ret=st.booleans())
def test_exact_order_matches_brute_force(n: int, seed: int, ret: bool) -> None:
    rng = np.random.default_rng(seed)
    cost = rng.uniform(1, 100, size=(n, n))
    np.fill_diagonal(cost, 0)
    order, method = best_order(cost, ret)
    assert method == "exact" and order[0] == 0 and sorted(order) == list(range(n))
    assert _total(cost, order, ret) == pytest.approx(_brute(cost, ret))


def test_heuristic_order_beyond_exact_limit_is_a_permutation_and_no_worse_than_given() -> None:
    rng = np.random.default_rng(4)
    pts = rng.uniform(0, 100, size=(16, 2))
    cost = np.hypot(*(pts[:, None, :] - pts[None, :, :]).transpose(2, 0, 1))
    order, method = best_order(cost)
    assert method in ("exact", "ortools") and sorted(order) == list(range(16)) and order[0] == 0
    assert _total(cost, order, False) <= _total(cost, list(range(16)), False)


def test_route_joins_legs_and_optimised_order_is_no_longer() -> None:
    g = pp.plant_map(2)
    stops = [(2, 2), (90, 10), (10, 90), (50, 50), (98, 98)]
    given_order = plan_route(g, stops)
    best = plan_route(g, stops, optimize_order=True)
    assert given_order.success and best.success
    assert best.cost <= given_order.cost + 1e-9
    for r in (given_order, best):
        assert tuple(r.path[0]) == stops[0]
        assert path_is_free(g.blocked, r.path)
        assert r.length == pytest.approx(sum(leg.length for leg in r.legs))
        # legs chain end to start
        for a, b in itertools.pairwise(r.legs):
            assert a.goal == b.start
    assert sorted(best.order) == list(range(len(stops)))


def test_route_round_trip_returns_to_start() -> None:
    g = pp.plant_map(1)
    r = plan_route(g, [(2, 2), (98, 98), (2, 98)], optimize_order=True, return_to_start=True, max_turn_deg=45)
    assert r.success and tuple(r.path[-1]) == (2, 2)
    assert all(leg.params.max_turn_deg == 45 for leg in r.legs)


def test_route_reports_unreachable_stop_as_status() -> None:
    blocked = np.zeros((10, 10), bool)
    blocked[:, 5] = True
    g = pp.GridMap(blocked)
    r = plan_route(g, [(0, 0), (2, 2), (8, 8)])
    assert r.status is pp.Status.NO_PATH and "(2, 2) -> (8, 8)" in r.reason


def test_route_bad_stops_raise() -> None:
    g = pp.GridMap(np.zeros((5, 5), bool))
    with pytest.raises(pp.InvalidQuery, match="at least two stops"):
        plan_route(g, [(0, 0)])
    with pytest.raises(pp.InvalidQuery, match="stop 1"):
        plan_route(g, [(0, 0), (9, 9)])


def test_best_order_is_the_brute_force_optimum_with_unreachable_pairs():
    """An unreachable pair (inf) must not read as an unreachable stop: the stop may be reached
    through another one. Against every permutation, on seeded random matrices with infs (the
    order came back as given, or no_path, before session 19 when the start could not reach a
    stop directly)."""

    def tour(c, seq):
        return sum(c[a, b] for a, b in itertools.pairwise(seq))

    rng = np.random.default_rng(3)
    for _ in range(60):
        n = int(rng.integers(3, 7))
        c = rng.uniform(1, 10, (n, n))
        c[rng.random((n, n)) < 0.3] = np.inf
        np.fill_diagonal(c, 0)
        for back in (False, True):
            close = [0] if back else []
            best = min(tour(c, [0, *p, *close]) for p in itertools.permutations(range(1, n)))
            order, method = best_order(c, back)
            if np.isinf(best):
                assert method == "given"
            else:
                assert tour(c, order + close) == pytest.approx(best)
    assert best_order(np.array([[0, np.inf, 5.0], [np.inf, 0, 8.0], [5.0, 8.0, 0]])) == ([0, 2, 1], "exact")
