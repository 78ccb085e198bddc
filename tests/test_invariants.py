"""The invariant sweep (benchmarks/invariants.py) in small: its oracle, its checks, and a CI-sized run."""

from __future__ import annotations

import dataclasses
import importlib.util
import math
import sys
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given

import petropath as pp
from helpers import PROPS, dijkstra_from, random_query

ROOT = Path(__file__).resolve().parents[1]


def _load_benchmark():
    spec = importlib.util.spec_from_file_location("invariants_benchmark", ROOT / "benchmarks" / "invariants.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses need the module registered
    spec.loader.exec_module(mod)
    return mod


inv = _load_benchmark()


@PROPS
@given(random_query(max_side=14))
def test_sparse_oracle_equals_a_plain_python_dijkstra(query):
    grid, start, _ = query
    ours = inv.oracle_distances(grid.blocked, [start])[0]
    ref = dijkstra_from(grid.blocked, start)
    w = grid.width
    for y in range(grid.height):
        for x in range(w):
            expected = ref.get((x, y), math.inf)
            assert math.isclose(ours[y * w + x], expected, rel_tol=1e-12) or ours[y * w + x] == expected


def test_checks_catch_planted_faults():
    grid = pp.GridMap(np.array([[0, 0, 0], [0, 1, 0], [0, 0, 0]], bool))
    rules = {r.name: r for r in inv.planner_rules()}
    s, g = (0, 0), (2, 2)
    good = pp.plan(grid, s, g, "astar")
    opt = 4.0  # around the centre block: two straight moves each way
    assert inv.check(rules["astar"], grid, s, g, good, opt) == []

    def fake(path, **kw):
        p = np.asarray(path)
        length = float(np.hypot(*np.diff(p, axis=0).T).sum())
        return dataclasses.replace(good, path=p, length=kw.get("length", length), length_m=kw.get("length", length))

    astar, theta = rules["astar"], rules["theta_star"]
    assert "corner_cut" in inv.check(astar, grid, s, g, fake([[0, 0], [0, 1], [1, 2], [2, 2]]), opt)
    assert "collision" in inv.check(astar, grid, s, g, fake([[0, 0], [1, 1], [2, 2]]), opt)
    assert "bad_move" in inv.check(astar, grid, s, g, fake([[0, 0], [2, 1], [2, 2]]), opt)
    assert "endpoints" in inv.check(astar, grid, s, g, fake([[0, 0], [1, 0], [2, 0], [2, 1]]), opt)
    assert "length" in inv.check(astar, grid, s, g, fake(good.path, length=3.9), opt)
    assert "collision" in inv.check(astar, grid, s, g, fake([[0, 0], [1, 0], [2, 0], [2, 1], [1, 1], [2, 2]]), opt)
    assert "not_optimal" in inv.check(astar, grid, s, g, fake(good.path), opt - 1)
    assert "above_8conn" in inv.check(theta, grid, s, g, fake([[0, 0], [0, 2], [2, 2]]), opt - 1)
    assert "collision" in inv.check(theta, grid, s, g, fake([[0, 0], [2, 2]]), opt)  # through the block
    none = dataclasses.replace(good, status=pp.Status.NO_PATH, path=np.zeros((0, 2), int))
    assert inv.check(astar, grid, s, g, none, opt) == ["false_no_path"]
    limited = dataclasses.replace(good, status=pp.Status.EXPANSION_LIMIT, path=np.zeros((0, 2), int))
    assert inv.check(astar, grid, s, g, limited, opt) == ["missed"]
    assert "false_success" in inv.check(astar, grid, s, g, good, math.inf)
    # the corner constraint: no 45-degree path exists around the block (a no_path that is right) ...
    sharp = pp.plan(grid, s, g, "astar", max_turn_deg=45)
    assert sharp.status is pp.Status.NO_PATH and inv.check(astar, grid, s, g, sharp, opt) == []
    # ... and the free path with its 90-degree turn breaks that planner's own rule
    bent = dataclasses.replace(good, params=sharp.params)
    assert inv.check(astar, grid, s, g, bent, opt) == ["turn_limit"]


def test_any_angle_longer_than_theta_star_is_a_violation():
    lengths = {"any_angle": {0: 5.0, 1: 4.0, 2: 3.0}, "theta_star": {0: 4.5, 1: 4.0, 3: 1.0}}
    assert inv.cross_violations(lengths) == [("any_angle", 0, "above_theta")]
    assert inv.cross_violations({"any_angle": {0: 5.0}}) == []  # no reference answer: nothing to judge


def test_every_registered_planner_is_judged():
    rules = inv.planner_rules()
    assert {r.name for r in rules} == set(pp.available_planners())
    kinds = {r.name: r.kind for r in rules}
    assert kinds["astar"] == kinds["jps"] == kinds["dijkstra"] == "grid, exact"
    assert kinds["theta_star"] == "any-angle" and kinds["rrt"] == "sampling"


@pytest.mark.slow
def test_a_few_thousand_queries_break_no_invariant():
    jobs = inv.make_jobs(2000, seed=1)
    total: Counter = Counter()
    examples = []
    n = 0
    for job in jobs:
        res = inv.run_job(job)
        n += res["queries"]
        for name, pr in res["planners"].items():
            total.update({f"{name} {k}": v for k, v in pr["counts"].items()})
            examples += [(name, e) for e in pr["examples"]]
    assert n == 2000
    assert {k.split()[0] for k in total} == set(pp.available_planners())
    violations = {k: v for k, v in total.items() if " v:" in k and k != "any_angle v:above_theta"}
    assert not violations, (violations, examples[:5])
    # any_angle longer than Lazy Theta* is measured, not prevented: where the exact stage cannot
    # run, the corner graph plus local refinement can miss a grazing bend far from any corner,
    # or take the other of two near-equal routes (1 of these 2,000 queries: plant seed 1000,
    # (38, 68) -> (96, 83), 63.66 against 63.62; 2 of 18,376 successes in a 20,000-query run).
    # At most one in a thousand.
    assert total["any_angle v:above_theta"] <= total["any_angle s:success"] // 1000
    # the sample is not trivial: solvable and unsolvable queries, every kind of map
    assert total["astar s:success"] > 1200 and total["astar s:no_path"] > 50
    assert {j.kind for j in jobs} == {"random", "plant", "movingai", "scen"}
