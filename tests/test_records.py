"""The one serialiser: to_jsonable, pack_mask, PlanResult.to_record, RouteResult.to_record."""

from __future__ import annotations

import json
import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import petropath as pp
from petropath.records import pack_mask, to_jsonable, unpack_mask
from petropath.routes import plan_route


def test_to_jsonable_plain_types_and_non_finite():
    out = to_jsonable({"a": np.array([1.5, np.inf, np.nan]), "b": (np.int64(3), pp.Status.NO_PATH), 4: -math.inf})
    assert out == {"a": [1.5, None, None], "b": [3, "no_path"], "4": None}
    json.dumps(out, allow_nan=False)


def test_to_jsonable_refuses_unknown_objects():
    try:
        to_jsonable(object())
    except TypeError as exc:
        assert "object" in str(exc)
    else:
        raise AssertionError("an unknown object must not pass silently")


@given(arrays(bool, st.tuples(st.integers(1, 13), st.integers(1, 13))))
def test_pack_mask_round_trip(mask):
    packed = pack_mask(mask)
    assert len(json.dumps(packed)) < 200 + mask.size // 4
    np.testing.assert_array_equal(unpack_mask(packed), mask)


def test_plan_record_matches_the_result():
    grid = pp.plant_map(1)
    start, goal = pp.plant_query(grid)
    r = pp.plan(grid, start, goal, "astar", max_turn_deg=45)
    rec = r.to_record(explored=True)
    json.dumps(rec, allow_nan=False)
    assert rec["status"] == "success" and rec["planner"] == "astar"
    assert rec["params"]["heuristic"] == "grid_distance"  # None resolved to the one used
    assert rec["length_cells"] == r.length and rec["length_m"] == r.length_m and rec["cost"] == r.cost
    assert rec["path"] == r.path.tolist() and rec["path_m"] == r.path_m.tolist()
    assert rec["start"] == list(start) and rec["metrics"]["turns"] == r.metrics["turns"]
    np.testing.assert_array_equal(unpack_mask(rec["explored"]), r.explored)


def test_no_path_record_has_none_for_infinite_numbers():
    blocked = np.zeros((5, 5), bool)
    blocked[:, 2] = True
    r = pp.plan(pp.GridMap(blocked), (0, 0), (4, 4))
    rec = r.to_record()
    assert rec["status"] == "no_path" and rec["length_m"] is None and rec["path"] == []
    json.dumps(rec, allow_nan=False)


def test_route_record_holds_leg_records():
    grid = pp.plant_map(2)
    r = plan_route(grid, [(2, 2), (90, 10), (98, 98)])
    rec = r.to_record()
    json.dumps(rec, allow_nan=False)
    assert rec["status"] == "success" and rec["length_m"] == r.length_m and rec["order"] == [0, 1, 2]
    assert [leg["start"] for leg in rec["legs"]] == [[2, 2], [90, 10]]
    assert rec["legs"][1] == r.legs[1].to_record()
