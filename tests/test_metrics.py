"""Path metrics on hand-made polylines."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import petropath as pp
from petropath.metrics import (
    dense_cells,
    min_clearance_m,
    path_length,
    path_metrics,
    simplify_collinear,
    turn_angles_deg,
)


@pytest.mark.parametrize(
    ("path", "length"),
    [
        ([[0, 0], [3, 4]], 5.0),
        ([[0, 0], [1, 0], [1, 1]], 2.0),
        ([[0, 0], [1, 1], [2, 2]], 2 * math.sqrt(2)),
        ([[0, 0], [2, 0], [0, 0]], 4.0),
        ([[1, 1]], 0.0),
        ([[0.5, 0.5], [0.5, 2.0]], 1.5),
    ],
)
def test_path_length(path, length):
    assert path_length(np.array(path)) == pytest.approx(length, abs=1e-12)


def test_path_length_empty_is_inf():
    assert math.isinf(path_length(np.zeros((0, 2))))


@pytest.mark.parametrize(
    ("path", "turns"),
    [
        ([[0, 0], [1, 0], [2, 0], [3, 0]], []),  # straight
        ([[0, 0], [1, 0], [2, 1]], [45.0]),  # the paper's 135-degree internal angle
        ([[0, 0], [2, 0], [2, 2]], [90.0]),
        ([[0, 0], [2, 0], [0, 1]], [180.0 - math.degrees(math.atan2(1, 2))]),
        ([[0, 0], [2, 0], [1, 0]], [180.0]),  # reversal is kept
        ([[0, 0], [1, 0], [2, 0], [2, 1], [2, 2], [3, 3]], [90.0, 45.0]),
        ([[0, 0], [1, 0], [1, 0], [2, 0]], []),  # repeated vertex
        ([[0, 0], [1, 1], [2, 0], [3, 1]], [90.0, 90.0]),  # zigzag
        ([[0, 0]], []),
        ([[0, 0], [5, 5]], []),
    ],
)
def test_turn_angles(path, turns):
    got = turn_angles_deg(np.array(path, float))
    np.testing.assert_allclose(got, turns, atol=1e-9)
    # mirrored (y down vs y up) paths turn by the same amounts
    mirrored = np.array(path, float) * [1, -1]
    np.testing.assert_allclose(turn_angles_deg(mirrored), turns, atol=1e-9)


def _simplify_reference(p, tol=1e-9):
    """The plain loop: keep a vertex when the heading from the last kept one changes or reverses;
    a path that never moves is its last point."""
    p = np.asarray(p, float)
    if np.all(np.abs(p - p[-1]) <= tol):
        return p[-1:].copy()
    if len(p) <= 2:
        return p.copy()
    keep = [0]
    for i in range(1, len(p) - 1):
        a, b, c = p[keep[-1]], p[i], p[i + 1]
        if np.allclose(b, c, atol=tol) or np.hypot(*(b - a)) <= tol:
            continue
        u, v = b - a, c - b
        cross = u[0] * v[1] - u[1] * v[0]
        if abs(cross) > tol * max(1.0, np.hypot(*u) * np.hypot(*v)) or np.dot(u, v) < 0:
            keep.append(i)
    keep.append(len(p) - 1)
    return p[keep]


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.integers(-3, 3), st.integers(-3, 3)), min_size=1, max_size=12))
def test_simplify_collinear_matches_the_loop(pts):
    np.testing.assert_array_equal(simplify_collinear(np.array(pts)), _simplify_reference(np.array(pts)))


def test_simplify_collinear():
    p = np.array([[0, 0], [1, 0], [2, 0], [2, 0], [2, 1], [2, 2]], float)
    np.testing.assert_array_equal(simplify_collinear(p), [[0, 0], [2, 0], [2, 2]])
    np.testing.assert_array_equal(simplify_collinear(np.array([[0, 0], [1, 1]])), [[0, 0], [1, 1]])
    np.testing.assert_array_equal(simplify_collinear(np.array([[2, 3], [2, 3], [2, 3]])), [[2, 3]])


def test_dense_cells():
    cells = dense_cells(np.array([[0, 0], [2, 0], [2, 1]]))
    assert {tuple(c) for c in cells} == {(0, 0), (1, 0), (2, 0), (2, 1)}
    assert len(cells) == 4  # unique
    assert dense_cells(np.zeros((0, 2))).shape == (0, 2)
    assert dense_cells(np.array([[3, 4]])).tolist() == [[3, 4]]


def test_min_clearance():
    b = np.zeros((5, 5), bool)
    b[2, 4] = True
    g = pp.GridMap(b, resolution_m=0.5)
    # along row 0: the border ring (outside the map counts as blocked) is 1 cell away
    assert min_clearance_m(g, np.array([[0, 0], [4, 0]])) == pytest.approx(0.5)
    # through the middle, passing next to the obstacle at (4, 2)
    assert min_clearance_m(g, np.array([[1, 2], [3, 2]])) == pytest.approx(0.5)
    assert min_clearance_m(g, np.array([[2, 2]])) == pytest.approx(1.0)


def test_path_metrics_keys_and_values():
    g = pp.GridMap(np.zeros((10, 10), bool), resolution_m=0.1)
    p = np.array([[1, 1], [4, 1], [4, 5], [6, 7]])
    m = path_metrics(g, p)
    assert set(m) == {
        "length_cells",
        "length_m",
        "turns",
        "max_turn_deg",
        "total_turn_deg",
        "min_clearance_m",
        "travel_time_s",
    }
    assert m["length_cells"] == pytest.approx(3 + 4 + 2 * math.sqrt(2))
    assert m["length_m"] == pytest.approx(0.1 * m["length_cells"])
    assert m["turns"] == 2
    assert m["max_turn_deg"] == pytest.approx(90.0)
    assert m["total_turn_deg"] == pytest.approx(135.0)
    assert m["min_clearance_m"] == pytest.approx(0.2)  # (1, 1) is 2 cells from the border ring
    assert isinstance(m["turns"], int)
    # travel time is the motion model's, recomputed independently here
    from petropath.motion import travel_time_s

    robot = pp.Robot()
    assert m["travel_time_s"] == pytest.approx(travel_time_s(p, robot, resolution_m=0.1))
    # slower than cruising all the way by at least the two pivots
    pivots = robot.pivot_time_s(math.pi / 2) + robot.pivot_time_s(math.pi / 4)
    assert m["travel_time_s"] > m["length_m"] / robot.max_speed_mps + pivots


def test_path_metrics_empty_path():
    g = pp.GridMap(np.zeros((3, 3), bool))
    m = path_metrics(g, np.zeros((0, 2)))
    assert math.isinf(m["length_cells"]) and math.isinf(m["length_m"])
    assert m["turns"] == 0 and math.isnan(m["min_clearance_m"]) and math.isinf(m["travel_time_s"])


def test_metrics_of_a_plan():
    g = pp.GridMap(np.zeros((8, 8), bool), resolution_m=0.1)
    r = pp.plan(g, (0, 0), (7, 3))
    m = path_metrics(g, r.path)
    assert m["length_cells"] == pytest.approx(r.length)
    assert m["length_m"] == pytest.approx(r.length_m)
    assert m["turns"] >= 1 and m["max_turn_deg"] == pytest.approx(45.0)


def test_result_metrics_are_the_path_metrics_of_its_map():
    g = pp.plant_map(2)
    s, t = pp.plant_query(g)
    for planner in ("astar", "improved_astar", "rrt"):
        r = pp.plan(g, s, t, planner)
        m = r.metrics
        assert m == {**path_metrics(g, r.path), "time_s": r.time_s, "expanded": r.expanded}
        assert m["length_m"] == pytest.approx(r.length_m)
    assert pp.plan(g, s, t, "improved_astar").metrics["max_turn_deg"] <= 45 + 1e-9
