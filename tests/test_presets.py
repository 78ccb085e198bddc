"""The paper's presets: ``improved_astar`` and ``paper_astar``."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import petropath as pp
from petropath.geometry import path_is_free
from petropath.maps.plant import plant_query
from petropath.metrics import turn_angles_deg
from petropath.planners.params import AStarParams
from petropath.planners.presets import ImprovedAStarParams, PaperAStarParams
from petropath.planners.registry import get_planner
from petropath.planners.result import Status


def test_registered_with_their_params():
    names = pp.available_planners()
    assert "improved_astar" in names and "paper_astar" in names
    assert get_planner("improved_astar").params_type is ImprovedAStarParams
    assert get_planner("paper_astar").params_type is PaperAStarParams
    assert issubclass(ImprovedAStarParams, AStarParams) and issubclass(PaperAStarParams, AStarParams)


def test_documented_defaults():
    imp = ImprovedAStarParams()
    assert (imp.max_turn_deg, imp.heuristic, imp.step_cells) == (45, "direction_guided", 2)
    assert (imp.connectivity, imp.turn_penalty, imp.heuristic_weight, imp.start_heading_deg) == (8, 0.0, 1.0, None)
    base = PaperAStarParams()
    assert (base.heuristic, base.connectivity, base.step_cells, base.max_turn_deg) == ("manhattan", 8, 1, None)
    assert not base.heading_aware
    # only the documented defaults differ from plain A*
    plain = AStarParams()
    diff = {f.name for f in dataclasses.fields(AStarParams) if getattr(imp, f.name) != getattr(plain, f.name)}
    assert diff == {"max_turn_deg", "heuristic", "step_cells"}
    diff = {f.name for f in dataclasses.fields(AStarParams) if getattr(base, f.name) != getattr(plain, f.name)}
    assert diff == {"heuristic"}


def test_fields_can_be_overridden_and_are_validated():
    grid = pp.plant_map(0)
    s, g = plant_query(grid)
    r = pp.plan(grid, s, g, "improved_astar", step_cells=1, heuristic="octile")
    assert r.params.step_cells == 1 and r.params.heuristic == "octile" and r.params.max_turn_deg == 45
    assert r.planner == "improved_astar"
    with pytest.raises(pp.InvalidParameter, match="max_turn_deg"):
        ImprovedAStarParams(max_turn_deg=30)
    with pytest.raises(pp.InvalidParameter, match="unknown heuristic"):
        PaperAStarParams(heuristic="bogus")
    with pytest.raises(pp.InvalidParameter, match="no parameter"):
        pp.plan(grid, s, g, "paper_astar", turbo=True)


@pytest.mark.parametrize("seed", range(6))
def test_improved_astar_on_plant_maps(seed):
    grid = pp.plant_map(seed)
    s, g = plant_query(grid)
    r = pp.plan(grid, s, g, "improved_astar")
    assert r.success, r.reason
    assert tuple(r.path[0]) == s and tuple(r.path[-1]) == g
    assert path_is_free(grid.blocked, r.path)
    assert (turn_angles_deg(r.path) <= 45 + 1e-6).all()
    d = np.abs(np.diff(r.path, axis=0))
    assert ((d[:, 0] == 0) | (d[:, 1] == 0) | (d[:, 0] == d[:, 1])).all() and d.max() <= 2
    opt = pp.plan(grid, s, g, "dijkstra")
    assert r.length >= opt.length - 1e-9
    # the same search as astar with the same options (no duplicated logic)
    same = pp.plan(grid, s, g, "astar", max_turn_deg=45, heuristic="direction_guided", step_cells=2)
    assert np.array_equal(same.path, r.path) and same.expanded == r.expanded


@pytest.mark.parametrize("seed", range(4))
def test_paper_astar_on_plant_maps(seed):
    grid = pp.plant_map(seed)
    s, g = plant_query(grid)
    r = pp.plan(grid, s, g, "paper_astar")
    assert r.success and path_is_free(grid.blocked, r.path)
    assert (np.abs(np.diff(r.path, axis=0)).max(axis=1) == 1).all()
    opt = pp.plan(grid, s, g, "dijkstra")
    assert r.length >= opt.length - 1e-9
    same = pp.plan(grid, s, g, "astar", heuristic="manhattan")
    assert np.array_equal(same.path, r.path)


def test_paper_astar_can_be_suboptimal():
    """Manhattan overestimates diagonals (as the paper notes), so the baseline may be longer."""
    longer = 0
    for seed in range(8):
        grid = pp.plant_map(seed)
        s, g = plant_query(grid)
        longer += pp.plan(grid, s, g, "paper_astar").length > pp.plan(grid, s, g, "dijkstra").length + 1e-9
    assert longer >= 1


def test_improved_astar_reports_the_turn_limit():
    rows = [".....", "####.", "####.", "####.", "####."]
    grid = pp.GridMap(np.array([[c == "#" for c in r] for r in rows], bool))
    r = pp.plan(grid, (0, 0), (4, 4), "improved_astar")
    assert r.status is Status.NO_PATH
    assert "45 degrees" in r.reason and "step-2 lattice" in r.reason
