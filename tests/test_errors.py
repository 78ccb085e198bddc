"""Bad input raises a PlanningError subclass with a useful message; limits give a status."""

from __future__ import annotations

import numpy as np
import pytest

import petropath as pp
from petropath.planners.params import AStarParams, GridSearchParams
from petropath.planners.result import Status


@pytest.fixture(scope="module")
def grid() -> pp.GridMap:
    b = np.zeros((6, 8), bool)
    b[2, 3] = True
    return pp.GridMap(b)


def test_hierarchy():
    for exc in (
        pp.InvalidParameter,
        pp.InvalidMap,
        pp.MapFormatError,
        pp.InvalidQuery,
        pp.InvalidStart,
        pp.InvalidGoal,
        pp.UnknownPlanner,
    ):
        assert issubclass(exc, pp.PlanningError)
        assert issubclass(exc, ValueError)
    assert issubclass(pp.InvalidStart, pp.InvalidQuery) and issubclass(pp.InvalidGoal, pp.InvalidQuery)
    assert issubclass(pp.MapFormatError, pp.InvalidMap)
    assert issubclass(pp.UnknownPlanner, KeyError)


@pytest.mark.parametrize("planner", ["astar", "dijkstra", "theta_star"])
@pytest.mark.parametrize(
    ("cell", "needle"),
    [
        ((8, 0), "(8, 0) is off the map"),
        ((-1, 2), "(-1, 2) is off the map"),
        ((0, 6), "(0, 6) is off the map"),
        ((3, 2), "(3, 2) is inside an obstacle"),
        ((1.5, 2), "1.5"),
        (("a", 2), "'a'"),
        ((1, 2, 3), "(1, 2, 3)"),
        ((True, 1), "True"),
        (5, "5"),
    ],
)
def test_bad_start_and_goal(grid, planner, cell, needle):
    with pytest.raises(pp.InvalidStart) as info:
        pp.plan(grid, cell, (0, 0), planner)
    assert needle in str(info.value) and "start" in str(info.value)
    with pytest.raises(pp.InvalidGoal) as info:
        pp.plan(grid, (0, 0), cell, planner)
    assert needle in str(info.value) and "goal" in str(info.value)


def test_off_map_message_gives_ranges(grid):
    with pytest.raises(pp.InvalidStart, match=r"x must be in \[0, 7\] and y in \[0, 5\]"):
        pp.plan(grid, (9, 9), (0, 0))


def test_integer_like_cells_accepted(grid):
    r = pp.plan(grid, (np.int64(0), 0.0), np.array([7, 5]))
    assert r.success and r.start == (0, 0) and r.goal == (7, 5)
    assert all(type(v) is int for v in r.start + r.goal)


def test_unknown_planner_lists_names(grid):
    with pytest.raises(pp.UnknownPlanner) as info:
        pp.plan(grid, (0, 0), (1, 1), "astra")
    msg = str(info.value)
    assert "'astra'" in msg
    for name in ("astar", "dijkstra", "theta_star"):
        assert name in msg
    assert isinstance(info.value, pp.InvalidParameter)
    with pytest.raises(pp.UnknownPlanner):
        pp.get_planner(None)


def test_available_planners():
    names = pp.available_planners()
    assert {"astar", "dijkstra", "theta_star"} <= set(names)
    assert list(names) == sorted(names)
    assert pp.get_planner("astar").params_type is AStarParams


def test_unknown_option(grid):
    with pytest.raises(pp.InvalidParameter, match="'heuristc'") as info:
        pp.plan(grid, (0, 0), (1, 1), "astar", heuristc="octile")
    assert "heuristic" in str(info.value)  # lists the real parameters
    with pytest.raises(pp.InvalidParameter, match="'heuristic'"):
        pp.plan(grid, (0, 0), (1, 1), "dijkstra", heuristic="octile")


def test_unknown_option_with_params_object(grid):
    # options override fields of a given params object; an unknown one must still be a clean error
    with pytest.raises(pp.InvalidParameter, match="heuristc"):
        pp.plan(grid, (0, 0), (1, 1), "astar", params=AStarParams(), heuristc="octile")


def test_wrong_params_type(grid):
    with pytest.raises(pp.InvalidParameter, match="AStarParams"):
        pp.plan(grid, (0, 0), (1, 1), "astar", params=GridSearchParams())


@pytest.mark.parametrize(
    ("planner", "options", "needle"),
    [
        ("astar", {"connectivity": 6}, "connectivity"),
        ("astar", {"connectivity": True}, "connectivity"),
        ("dijkstra", {"connectivity": 6}, "connectivity"),
        ("astar", {"max_turn_deg": 30}, "max_turn_deg"),
        ("astar", {"max_turn_deg": 200}, "max_turn_deg"),
        ("astar", {"max_turn_deg": 45, "connectivity": 4}, "max_turn_deg"),
        ("astar", {"heuristic": "foo"}, "foo"),
        ("astar", {"heuristic_weight": -1}, "heuristic_weight"),
        ("astar", {"time_limit_s": -1.0}, "time_limit_s"),
        ("astar", {"time_limit_s": 0}, "time_limit_s"),
        ("dijkstra", {"max_expansions": 0}, "max_expansions"),
        ("dijkstra", {"max_expansions": 2.5}, "max_expansions"),
        ("astar", {"step_cells": 0}, "step_cells"),
        ("astar", {"step_cells": 9}, "step_cells"),
        ("astar", {"step_cells": "big"}, "step_cells"),
        ("astar", {"turn_penalty": -0.5}, "turn_penalty"),
        ("astar", {"start_heading_deg": 30}, "start_heading_deg"),
        ("astar", {"max_step_cells": 0}, "max_step_cells"),
        ("theta_star", {"connectivity": 4}, "theta_star"),
        ("theta_star", {"step_cells": 2}, "theta_star"),
    ],
)
def test_bad_parameters(grid, planner, options, needle):
    with pytest.raises(pp.InvalidParameter, match=needle):
        pp.plan(grid, (0, 0), (7, 5), planner, **options)


def test_heuristic_error_lists_choices(grid):
    with pytest.raises(pp.InvalidParameter) as info:
        pp.plan(grid, (0, 0), (1, 1), heuristic="foo")
    for h in ("octile", "euclidean", "manhattan", "zero"):
        assert h in str(info.value)


@pytest.mark.parametrize("res", [0, -0.1, float("nan"), float("inf"), "abc"])
def test_bad_resolution(res):
    with pytest.raises(pp.InvalidMap, match="resolution"):
        pp.GridMap(np.zeros((3, 3), bool), resolution_m=res)


@pytest.mark.parametrize("origin", [(0.0,), (1.0, float("nan")), "ab", None])
def test_bad_origin(origin):
    with pytest.raises(pp.InvalidMap, match="origin"):
        pp.GridMap(np.zeros((3, 3), bool), origin_m=origin)


def test_plan_needs_gridmap():
    with pytest.raises(pp.InvalidMap, match="GridMap"):
        pp.plan(np.zeros((3, 3), bool), (0, 0), (1, 1))


# ---------------------------------------------------------------- limits
def test_expansion_limit(movingai_map, movingai_scen):
    g = movingai_map("random512-10-0.map")
    s = movingai_scen("random512-10-0.map")[-1]
    r = pp.plan(g, s.start, s.goal, "astar", max_expansions=10)
    assert r.status is Status.EXPANSION_LIMIT
    assert not r and len(r.path) == 0
    assert "expansion limit of 10" in r.reason
    assert r.explored.sum() <= 11


def test_timeout(movingai_map, movingai_scen):
    g = movingai_map("random512-10-0.map")
    s = movingai_scen("random512-10-0.map")[-1]
    r = pp.plan(g, s.start, s.goal, "dijkstra", time_limit_s=1e-4)
    assert r.status is Status.TIMEOUT
    assert not r and len(r.path) == 0
    assert "time limit" in r.reason
    # the same query without a limit succeeds, so the status came from the limit
    assert pp.plan(g, s.start, s.goal, "astar", time_limit_s=60).success


def test_generous_limits_do_not_interfere(grid):
    r = pp.plan(grid, (0, 0), (7, 5), "astar", max_expansions=10_000, time_limit_s=30)
    assert r.success
    assert r.cost == pytest.approx(pp.plan(grid, (0, 0), (7, 5), "astar").cost)


def test_map_too_large_for_int32_states_is_refused_before_search(monkeypatch):
    from petropath.search import spec

    monkeypatch.setattr(spec, "MAX_STATES", 1000)
    g = pp.GridMap(np.zeros((20, 20), bool))  # 22 * 22 = 484 plain states, 3872 with headings
    assert pp.plan(g, (0, 0), (19, 19)).success
    with pytest.raises(pp.InvalidMap, match="search states with headings"):
        pp.plan(g, (0, 0), (19, 19), max_turn_deg=45)


def _constructed_param_classes() -> list[tuple[type, type]]:
    from petropath.anyangle.planner import AnyAngleParams
    from petropath.local.dwa import DWAParams
    from petropath.local.movers import MoverKind, MovingObstacle
    from petropath.local.scenario import TemporaryObstacle
    from petropath.local.simulate import SimParams
    from petropath.missions.model import Fleet, Mission, Sample, Station
    from petropath.missions.routemin import RouteMinParams
    from petropath.planners.registry import available_planners, get_planner
    from petropath.trajectory.hybrid import HybridParams

    out = [(pp.Robot, pp.InvalidRobot)]
    out += [(c, pp.InvalidParameter) for c in (SimParams, DWAParams, AnyAngleParams, HybridParams, RouteMinParams)]
    out += [(c, pp.InvalidParameter) for c in (MoverKind, MovingObstacle, TemporaryObstacle)]
    out += [(c, pp.InvalidMission) for c in (Station, Sample, Fleet, Mission)]
    out += [(get_planner(n).params_type, pp.InvalidParameter) for n in available_planners()]
    return out


@pytest.mark.parametrize("cls,error", _constructed_param_classes(), ids=lambda v: getattr(v, "__name__", str(v)))
def test_unknown_keyword_names_the_field(cls, error):
    # Robot(radius=0.2) raised Python's "unexpected keyword argument" TypeError
    with pytest.raises(error, match=r"unknown .*field 'radius'; the fields are .*") as e:
        cls(radius=0.2)
    assert type(e.value) is error
    import inspect

    assert "radius" not in inspect.signature(cls).parameters  # the wrapped __init__ keeps its signature
    assert list(inspect.signature(cls).parameters)[:1] != ["args"]


def test_robot_unknown_field_message_lists_the_fields():
    with pytest.raises(pp.InvalidRobot, match="unknown robot field 'radius'; the fields are .*radius_m"):
        pp.Robot(radius=0.2)
    with pytest.raises(pp.InvalidRobot, match="unknown robot field 'radius'"):
        pp.Robot.from_dict({"radius": 0.2})
    assert pp.Robot(radius_m=0.2).radius_m == 0.2
