"""Any-angle paths through cell centres (issue 9 part 2): the ``any_angle`` planner.

Use it through :func:`petropath.plan` (``planner="any_angle"``); its per-map visibility graph is
:func:`corner_graph`, built once per map and cached on it.
"""

from petropath.anyangle.graph import CornerGraph, corner_graph
from petropath.anyangle.planner import AnyAngleParams, solve_any_angle

__all__ = ["AnyAngleParams", "solve_any_angle", "CornerGraph", "corner_graph"]
