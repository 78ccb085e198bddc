"""The one entry point: :func:`plan`."""

from __future__ import annotations

from typing import Any

from petropath.maps.grid import Cell, GridMap, check_grid
from petropath.planners.registry import get_planner, make_params
from petropath.planners.result import PlanResult

__all__ = ["plan"]


def plan(
    grid: GridMap,
    start: Cell,
    goal: Cell,
    planner: str = "astar",
    *,
    params: Any = None,
    **options: Any,
) -> PlanResult:
    """Plan a route on ``grid`` from ``start`` to ``goal`` (``(x, y)`` cells).

    Parameters
    ----------
    grid : GridMap
        The map; never modified.
    start, goal : (int, int)
        Cells as (column, row), row 0 at the top.
    planner : str
        A registered planner name (see :func:`petropath.available_planners`).
    params : dataclass, optional
        A ready parameters object of the planner's type; ``options`` then override its fields.
    **options
        Fields of the planner's parameters dataclass, e.g. ``heuristic="euclidean"``.

    Returns
    -------
    PlanResult
        ``status`` is ``success`` or says why not (no_path, timeout, ...), with ``reason``.

    Raises
    ------
    UnknownPlanner, InvalidParameter
        For an unknown planner name or a bad option.
    InvalidStart, InvalidGoal
        For a start or goal off the map or blocked.

    Examples
    --------
    >>> import numpy as np, petropath as pp
    >>> g = pp.GridMap(np.zeros((5, 5), bool))
    >>> r = pp.plan(g, (0, 0), (4, 4))
    >>> round(r.length, 3), r.path.tolist()[:2]
    (5.657, [[0, 0], [1, 1]])
    """
    check_grid(grid)
    spec = get_planner(planner)
    p = make_params(spec, params, **options)
    return spec.solve(grid, start, goal, p)
