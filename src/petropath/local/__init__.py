"""Local planning: the robot driving a global path with the dynamic window approach.

The paper closes (its Fig. 12) by pairing interval-step A* with a dynamic window planner that
avoids obstacles the global plan never saw. This package provides that pairing for the one robot
model, :class:`petropath.Robot`:

* :mod:`~petropath.local.kinematics` - :func:`unicycle_arc`, :func:`wrap_angle`;
* :class:`ClearanceField` - exact and bilinear clearance of world points, shared by DWA and the
  simulation;
* :class:`DWAParams`, :func:`dwa_step` - one vectorised dynamic-window decision;
* :mod:`~petropath.local.reference` - the planning rule (the robot's ``inflation_m``) and the
  reference curve the robot tracks;
* :class:`Simulation`, :func:`simulate` - global plan, sensing, DWA, replanning, recovery
  (:class:`Mode`), collision checks -> :class:`SimulationResult`;
* :func:`place_temporary_obstacles` - seeded temporary obstacles across the global path;
* :class:`MovingObstacle`, :func:`place_moving_obstacles` - people and carts walking routes
  across it (:mod:`~petropath.local.movers`), predicted by DWA at constant velocity.

Nothing here imports matplotlib; figures are in :mod:`petropath.plotting`
(:func:`~petropath.plotting.plot_simulation`, :func:`~petropath.plotting.animate_simulation`).
"""

from __future__ import annotations

from petropath.local.clearance import ClearanceField
from petropath.local.dwa import DWAChoice, DWAParams, dwa_step, dynamic_window, pursuit_command
from petropath.local.kinematics import unicycle_arc, wrap_angle
from petropath.local.movers import (
    MOVER_KINDS,
    MoverKind,
    MoverPrediction,
    MoverScenario,
    MovingObstacle,
    mover_positions,
    place_moving_obstacles,
)
from petropath.local.reference import GlobalPlan, ReferencePath, plan_global, planning_inflations
from petropath.local.scenario import TemporaryObstacle, TemporaryScenario, obstacle_mask, place_temporary_obstacles
from petropath.local.simulate import (
    Mode,
    Recovery,
    SimParams,
    SimStatus,
    Simulation,
    SimulationResult,
    check_start_clearance,
    simulate,
)

__all__ = [
    "ClearanceField",
    "DWAParams",
    "DWAChoice",
    "GlobalPlan",
    "MOVER_KINDS",
    "Mode",
    "MoverKind",
    "MoverPrediction",
    "MoverScenario",
    "MovingObstacle",
    "Recovery",
    "ReferencePath",
    "SimParams",
    "SimStatus",
    "Simulation",
    "SimulationResult",
    "TemporaryObstacle",
    "TemporaryScenario",
    "check_start_clearance",
    "pursuit_command",
    "dwa_step",
    "dynamic_window",
    "mover_positions",
    "obstacle_mask",
    "place_moving_obstacles",
    "place_temporary_obstacles",
    "plan_global",
    "planning_inflations",
    "simulate",
    "unicycle_arc",
    "wrap_angle",
]
