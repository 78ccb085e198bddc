"""Trajectories: from a grid path to a smooth, timed route the robot can drive.

* :mod:`~petropath.trajectory.clearance` -- exact distance from segments and arcs to obstacles;
* :mod:`~petropath.trajectory.curve` -- lines, arcs and pivots;
* :mod:`~petropath.trajectory.rounding` -- corner rounding under the clearance and turning radius;
* :mod:`~petropath.trajectory.hybrid` -- routes with reversing (Hybrid A*) for robots that cannot pivot;
* :mod:`~petropath.trajectory.hybrid_smooth` -- bend-line-bend shortcuts of those routes;
* :mod:`~petropath.trajectory.zones` -- where a curve crosses cells (cost-layer speed zones);
* :mod:`~petropath.trajectory.profile` -- the exact time-optimal speed profile (forward-backward);
* :mod:`~petropath.trajectory.timing` -- the time parametrisation of a curve, and its samples;
* :mod:`~petropath.trajectory.result` -- :class:`Trajectory` and its record;
* :mod:`~petropath.trajectory.api` -- :func:`plan_trajectory` and :func:`trajectory`.
"""

from __future__ import annotations

from typing import Any

__all__ = ["plan_trajectory", "trajectory", "path_clearance_m", "default_planner", "Trajectory", "DEFAULT_PLANNER"]


def __getattr__(name: str) -> Any:
    # lazy: petropath.motion uses the profile and zones modules without loading the planners
    if name in ("plan_trajectory", "trajectory", "path_clearance_m", "default_planner", "DEFAULT_PLANNER"):
        from petropath.trajectory import api

        return getattr(api, name)
    if name == "Trajectory":
        from petropath.trajectory.result import Trajectory

        return Trajectory
    raise AttributeError(f"module 'petropath.trajectory' has no attribute {name!r}")
