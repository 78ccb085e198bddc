"""Local planning: a unicycle robot driving a global path with the dynamic window approach.

The paper closes (its Fig. 12) by pairing interval-step A* with a dynamic window planner that
avoids obstacles the global plan never saw. This package provides that pairing:

* :class:`RobotModel` - radius and dynamic limits, SI units;
* :class:`DWAParams`, :func:`dwa_step` - one vectorised dynamic-window decision;
* :func:`simulate` - global plan, sensing, DWA, replanning, collision checks -> :class:`SimulationResult`;
* :func:`place_temporary_obstacles` - seeded temporary obstacles across the global path.

Nothing here imports matplotlib; figures are in :mod:`petropath.plotting`
(:func:`~petropath.plotting.plot_simulation`, :func:`~petropath.plotting.animate_simulation`).
"""

from __future__ import annotations

from petropath.local.dwa import (
    DWAChoice,
    DWAParams,
    clearance_at,
    dwa_step,
    dynamic_window,
    exact_clearance_at,
    pursuit_command,
)
from petropath.local.robot import RobotModel, unicycle_arc, wrap_angle
from petropath.local.scenario import TemporaryObstacle, TemporaryScenario, obstacle_mask, place_temporary_obstacles
from petropath.local.simulate import SimParams, SimStatus, SimulationResult, simulate

__all__ = [
    "RobotModel",
    "DWAParams",
    "DWAChoice",
    "SimParams",
    "SimStatus",
    "SimulationResult",
    "TemporaryObstacle",
    "TemporaryScenario",
    "clearance_at",
    "exact_clearance_at",
    "pursuit_command",
    "dwa_step",
    "dynamic_window",
    "obstacle_mask",
    "place_temporary_obstacles",
    "simulate",
    "unicycle_arc",
    "wrap_angle",
]
