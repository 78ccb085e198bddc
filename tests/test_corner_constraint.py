"""Corner constraint (paper eqs. 5-8): heading-aware search equals a brute-force Dijkstra.

The reference below is written independently of the kernel, in plain Python with heapq, over
the product graph of (cell, heading) states: 8 directions, no corner cutting, costs 1 and
sqrt(2), a heading change measured as the circular difference of direction indices in
45-degree units, any heading at the start unless one is given, any heading at the goal.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import petropath as pp
from helpers import SQRT2, WORLD_DIRS, dijkstra_from, grid_from, random_query, reference_cost
from petropath.geometry import path_is_free
from petropath.maps.plant import plant_query
from petropath.metrics import turn_angles_deg
from petropath.planners.result import Status


def check_path(blocked: np.ndarray, path: np.ndarray, start, goal) -> None:
    assert tuple(path[0]) == tuple(start) and tuple(path[-1]) == tuple(goal)
    d = np.diff(path, axis=0)
    assert (np.abs(d).max(axis=1) == 1).all(), "1-step path with a non-neighbour move"
    for (x, y), (dx, dy) in zip(path[:-1], d, strict=True):
        if dx and dy:
            assert not blocked[y, x + dx] and not blocked[y + dy, x], "cuts a corner"
    assert path_is_free(blocked, path)


def heading_changes(path: np.ndarray) -> list[int]:
    """Heading change at each interior vertex, in 45-degree units (0..4), from the moves."""
    idx = [WORLD_DIRS.index((int(dx), int(dy))) for dx, dy in np.diff(path, axis=0)]
    out = []
    for a, b in zip(idx[:-1], idx[1:], strict=True):
        diff = abs(a - b) % 8
        out.append(min(diff, 8 - diff))
    return out


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    q=random_query(max_side=7),
    max_turn_deg=st.sampled_from([45, 90, 135]),
    turn_penalty=st.sampled_from([0.0, 0.5]),
    planner=st.sampled_from(["astar", "dijkstra"]),
)
def test_heading_aware_cost_equals_brute_force(q, max_turn_deg, turn_penalty, planner):
    grid, s, g = q
    blocked = np.asarray(grid.blocked)
    r = pp.plan(grid, s, g, planner, max_turn_deg=max_turn_deg, turn_penalty=turn_penalty)
    ref = reference_cost(blocked, s, g, max_turn_deg, turn_penalty)
    if math.isinf(ref):
        assert r.status is Status.NO_PATH
        assert f"turns at most {max_turn_deg} degrees" in r.reason
        return
    assert r.status is Status.SUCCESS, r.reason
    assert r.cost == pytest.approx(ref, abs=1e-9)
    check_path(blocked, r.path, s, g)
    changes = heading_changes(r.path)
    assert all(c <= max_turn_deg // 45 for c in changes)
    # the cost is the path's length plus its penalties
    assert r.cost == pytest.approx(r.length + turn_penalty * sum(changes), abs=1e-9)
    assert (turn_angles_deg(r.path) <= max_turn_deg + 1e-6).all()


@settings(max_examples=60, deadline=None)
@given(
    q=random_query(max_side=7),
    max_turn_deg=st.sampled_from([45, 90, 135]),
    heading=st.sampled_from(range(0, 360, 45)),
)
def test_start_heading_equals_brute_force(q, max_turn_deg, heading):
    grid, s, g = q
    blocked = np.asarray(grid.blocked)
    r = pp.plan(grid, s, g, "astar", max_turn_deg=max_turn_deg, start_heading_deg=heading)
    ref = reference_cost(blocked, s, g, max_turn_deg, 0.0, start_heading_deg=heading)
    if math.isinf(ref):
        assert r.status is Status.NO_PATH
        return
    assert r.status is Status.SUCCESS
    assert r.cost == pytest.approx(ref, abs=1e-9)
    if len(r.path) > 1:  # the first move turns at most max_turn from the given heading
        dx, dy = (int(v) for v in r.path[1] - r.path[0])
        d = WORLD_DIRS.index((dx, dy))
        diff = abs(d - heading // 45) % 8
        assert min(diff, 8 - diff) <= max_turn_deg // 45


def test_start_heading_convention_north_is_up_the_image():
    """90 degrees is north = dy -1: with a 45-degree limit the first move must go up-ish."""
    grid = pp.GridMap(np.zeros((7, 7), bool))
    s, g = (3, 3), (3, 5)
    r = pp.plan(grid, s, g, "astar", max_turn_deg=45, start_heading_deg=90)
    assert r.success
    dx, dy = r.path[1] - r.path[0]
    assert dy == -1  # leaves northwards although the goal is south
    assert r.cost == pytest.approx(reference_cost(grid.blocked, s, g, 45, 0.0, 90), abs=1e-9)
    assert r.cost > 6
    free = pp.plan(grid, s, g, "astar", max_turn_deg=45)
    assert free.cost == pytest.approx(2.0)
    # too small to turn round with 45-degree turns: no path, and the reason says why
    small = pp.GridMap(np.zeros((5, 5), bool))
    r5 = pp.plan(small, (2, 2), (2, 4), "astar", max_turn_deg=45, start_heading_deg=90)
    assert r5.status is Status.NO_PATH and "45 degrees" in r5.reason
    assert math.isinf(reference_cost(small.blocked, (2, 2), (2, 4), 45, 0.0, 90))


def test_unconstrained_when_turns_are_free():
    """max_turn 180 and no penalty gives the plain 8-connected optimum."""
    rng = np.random.default_rng(3)
    blocked = rng.random((12, 12)) < 0.25
    blocked[0, 0] = blocked[11, 11] = False
    grid = pp.GridMap(blocked)
    plain = pp.plan(grid, (0, 0), (11, 11), "dijkstra")
    turned = pp.plan(grid, (0, 0), (11, 11), "astar", max_turn_deg=180)
    assert plain.status is turned.status
    if plain:
        assert turned.cost == pytest.approx(plain.cost)


L_CORRIDOR = """
.....
####.
####.
####.
####.
"""


def test_l_corridor_needs_a_right_angle():
    grid = grid_from(L_CORRIDOR)
    s, g = (0, 0), (4, 4)
    r45 = pp.plan(grid, s, g, "astar", max_turn_deg=45)
    assert r45.status is Status.NO_PATH
    assert "turns at most 45 degrees" in r45.reason
    assert math.isinf(reference_cost(grid.blocked, s, g, 45, 0.0))
    r90 = pp.plan(grid, s, g, "astar", max_turn_deg=90)
    assert r90.success and r90.cost == pytest.approx(8.0)
    assert turn_angles_deg(r90.path).tolist() == pytest.approx([90.0])
    assert pp.plan(grid, s, g, "improved_astar").status is Status.NO_PATH


FIG3 = """
######
......
####..
####..
####..
####.#
####.#
"""


def test_fig3_detour_replaces_the_right_angle():
    """The paper's Fig. 3: C -> (1, 1) -> (1, 2) -> (0, 3) instead of a stop at the corner C.

    The unconstrained optimum turns 90 degrees at C = (4, 1); with the 45-degree limit the path
    uses the pocket east of the exit column, 2 sqrt2 + 1 cells instead of 3 (eqs. 16 and 18).
    """
    grid = grid_from(FIG3)
    s, g = (0, 1), (4, 6)
    plain = pp.plan(grid, s, g, "dijkstra")
    assert plain.cost == pytest.approx(9.0)
    assert turn_angles_deg(plain.path).tolist() == pytest.approx([90.0])
    r = pp.plan(grid, s, g, "astar", max_turn_deg=45)
    assert r.success
    assert r.cost == pytest.approx(9.0 - 3.0 + 2 * SQRT2 + 1.0)
    assert r.cost == pytest.approx(reference_cost(grid.blocked, s, g, 45, 0.0))
    assert r.path[4:8].tolist() == [[4, 1], [5, 2], [5, 3], [4, 4]]
    assert turn_angles_deg(r.path).tolist() == pytest.approx([45.0] * 4)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
@pytest.mark.parametrize("max_turn_deg", [45, 90])
def test_plant_maps_never_turn_more_than_allowed(seed, max_turn_deg):
    grid = pp.plant_map(seed)
    s, g = plant_query(grid)
    r = pp.plan(grid, s, g, "astar", max_turn_deg=max_turn_deg, turn_penalty=0.25)
    assert r.success, r.reason
    assert (turn_angles_deg(r.path) <= max_turn_deg + 1e-6).all()
    assert path_is_free(grid.blocked, r.path)
    opt = pp.plan(grid, s, g, "dijkstra")
    assert r.length >= opt.length - 1e-9


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(q=random_query(max_side=12), max_turn_deg=st.sampled_from([45, 90]), step=st.sampled_from([1, 2]))
def test_grid_distance_heuristic_keeps_the_optimum(q, max_turn_deg, step):
    """The default heuristic of heading-aware search (exact plain-grid distance, one reverse
    Dijkstra) gives the same cost as octile, and so as the product-graph optimum."""
    grid, s, g = q
    kw = {"max_turn_deg": max_turn_deg, "step_cells": step}
    fast = pp.plan(grid, s, g, "astar", **kw)
    assert fast.params.heuristic_name == "grid_distance"
    ref = pp.plan(grid, s, g, "astar", heuristic="octile", **kw)
    assert fast.status is ref.status
    if ref.success:
        assert fast.cost == pytest.approx(ref.cost, abs=1e-9)
        assert path_is_free(grid.blocked, fast.path)


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(q=random_query(max_side=14), connectivity=st.sampled_from([4, 8]))
def test_grid_distance_table_is_an_admissible_consistent_bound(q, connectivity):
    from petropath.search.field import reverse_table

    grid, s, g = q
    blocked = np.asarray(grid.blocked)
    exact = dijkstra_from(blocked, g, connectivity)
    raw, valid, _, reached, _, _ = reverse_table(grid, g, s, connectivity)
    if s not in exact:
        assert not reached
        return
    assert reached
    table = np.where(valid & 2, raw, -1.0)  # -1: not closed, the kernel bounds it
    wp = grid.width + 2

    def octile(a, b):
        dx, dy = abs(a[0] - b[0]), abs(a[1] - b[1])
        return max(dx, dy) + (math.sqrt(2.0) - 1.0) * min(dx, dy)

    c_start = table[(s[1] + 1) * wp + s[0] + 1]
    h_of = {}
    for y in range(grid.height):
        for x in range(grid.width):
            v = table[(y + 1) * wp + x + 1]
            # cells the reverse search did not close get the bound the kernel uses
            h_of[(x, y)] = v if v >= 0 else max(octile((x, y), g), c_start - octile((x, y), s))
    assert h_of[g] == 0.0 and h_of[s] == pytest.approx(exact[s], abs=1e-9)
    for cell, d in exact.items():
        assert h_of[cell] <= d + 1e-9  # admissible
    moves = [(1, 0), (-1, 0), (0, 1), (0, -1)] + ([(1, 1), (1, -1), (-1, 1), (-1, -1)] if connectivity == 8 else [])
    for x, y in exact:
        for dx, dy in moves:
            nb = (x + dx, y + dy)
            if nb not in exact or (dx and dy and (blocked[y, x + dx] or blocked[y + dy, x])):
                continue
            step = math.sqrt(2.0) if dx and dy else 1.0
            assert h_of[(x, y)] <= step + h_of[nb] + 1e-9  # consistent


def test_theta_star_refuses_grid_distance():
    with pytest.raises(pp.InvalidParameter, match="grid_distance"):
        pp.plan(pp.GridMap(np.zeros((3, 3), bool)), (0, 0), (2, 2), "theta_star", heuristic="grid_distance")


def test_explicit_grid_distance_on_plain_search_is_exact():
    g = pp.plant_map(4)
    s, t = pp.plant_query(g)
    r = pp.plan(g, s, t, "astar", heuristic="grid_distance")
    d = pp.plan(g, s, t, "dijkstra")
    assert r.cost == pytest.approx(d.cost, abs=1e-9) and r.expanded < d.expanded
