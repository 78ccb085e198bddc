"""The paper's two planners as presets of A*: ``improved_astar`` and ``paper_astar``.

Each preset is A* (:func:`~petropath.planners.grid_planners.run_grid_search`, the one compiled
search loop) with its own frozen parameters dataclass, a subclass of
:class:`~petropath.planners.params.AStarParams` that only changes defaults, so every field can
still be overridden (``plan(grid, s, g, "improved_astar", step_cells=1)``).

``improved_astar`` -- the paper's combination (section "Optimize A* algorithm", Fig. 1):

* from the paper: the corner constraint (eqs. 5 and 8: internal angles of 180 or 135 degrees
  only, i.e. ``max_turn_deg=45``); the direction-guided heuristic (eq. 19, ``heuristic=
  "direction_guided"``, read as ``sqrt(|dx|^3 + |dy|^3)`` because the printed formula takes the
  root of a negative number); the interval step (section "Path search step optimization",
  Table 1) with Euclidean move costs (unit straight, sqrt(2) diagonal cells, the ``g`` of eqs.
  6-7);
* our choices: ``step_cells=2`` (the paper shows 1, 2 and 3 cells apart and picks none; 2 is
  its "spaced one step apart" X31-X33-X35 example); 8 directions without corner cutting; no
  turn penalty; a long move is cut short at an obstacle or the goal's row, column or diagonal
  (so the goal is always reachable along a straight run); the heading at the start is free. The
  paper's local dynamic-window repair (Fig. 12) is not part of this planner.
* consequences: eq. 19 is not admissible, so paths may be longer than the shortest
  turn-constrained path; the step-2 lattice may miss a path that a one-cell search finds (status
  ``no_path`` with a reason naming the lattice; use ``step_cells=1`` or ``"adaptive"``).

``paper_astar`` -- the paper's "original A*" baseline: 8 directions, unit and sqrt(2) move
costs, one cell per move, no turn limit, and the Manhattan heuristic (eq. 2), which the paper
itself notes can overestimate with diagonal moves (so this baseline is not guaranteed optimal;
use ``astar`` with ``octile`` for the exact optimum).
"""

from __future__ import annotations

from dataclasses import dataclass

from petropath._validate import refuse_unknown_fields
from petropath.planners.grid_planners import _astar_solver
from petropath.planners.params import AStarParams, _f
from petropath.planners.registry import register

__all__ = ["ImprovedAStarParams", "PaperAStarParams"]


@refuse_unknown_fields()
@dataclass(frozen=True)
class ImprovedAStarParams(AStarParams):
    """The paper's improved A*: corner constraint 45 degrees, eq. 19 heuristic, interval step 2.

    Defaults differ from :class:`AStarParams` only in ``max_turn_deg`` (45, the paper's),
    ``heuristic`` (``direction_guided``, eq. 19) and ``step_cells`` (2, our choice); see the
    module docstring for which parts are the paper's.
    """

    max_turn_deg: int | None = _f(
        45,
        "largest heading change at a vertex, degrees (45, 90, 135, 180; None: unconstrained); "
        "45 is the paper's corner constraint (eq. 8: internal angles of 135 or 180 degrees)",
        choices=(None, 45, 90, 135, 180),
    )
    step_cells: int | str = _f(
        2,
        "cells per move, 1..8, or 'adaptive'; 2 (X31-X33-X35, paper Table 1) is our default",
    )
    heuristic: str | None = _f(
        "direction_guided",
        "distance to the goal; direction_guided is the paper's eq. 19 (fast, not admissible)",
    )


@refuse_unknown_fields()
@dataclass(frozen=True)
class PaperAStarParams(AStarParams):
    """The paper's original A* baseline: 8 directions, one cell per move, Manhattan heuristic.

    The Manhattan distance (eq. 2) can overestimate 8-connected distances by up to 41 %, so the
    result may be longer than optimal (as the paper notes of it).
    """

    heuristic: str | None = _f(
        "manhattan",
        "distance to the goal; manhattan (eq. 2) is the paper's baseline (overestimates diagonals)",
    )


register(
    "improved_astar",
    ImprovedAStarParams,
    "The paper's improved A*: 45-degree corner constraint, direction guidance (eq. 19), step 2",
)(_astar_solver("improved_astar"))
register("paper_astar", PaperAStarParams, "The paper's original A* baseline: 8 directions, Manhattan heuristic")(
    _astar_solver("paper_astar")
)
