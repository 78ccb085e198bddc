"""What a trajectory query returns: :class:`Trajectory`, and its one serialiser :meth:`Trajectory.to_record`."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from petropath.planners.result import PlanResult, Status
from petropath.records import to_jsonable
from petropath.robot import Robot

__all__ = ["Trajectory"]


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A timed route the robot can drive, from rest to rest.

    Attributes
    ----------
    status : Status
        ``success``, or why there is no trajectory (the planner's status, or ``no_path`` when the
        path cannot be driven with the robot's clearance or turning radius).
    reason : str
        A sentence for people.
    t_s : ndarray, shape (N,)
        Time of each sample, seconds from the start, non-decreasing (a pivot in place is two
        samples at the same point, its duration apart).
    xy_m : ndarray, shape (N, 2)
        Sample positions, world metres, y up (the map's frame).
    heading_rad : ndarray, shape (N,)
        Where the robot faces, radians, counter-clockwise from +x (world frame): the direction of
        travel, except while it reverses (a route from :mod:`petropath.trajectory.hybrid`).
    speed_mps : ndarray, shape (N,)
        Signed speed along the heading, m/s: negative while reversing, 0 at both ends, at every
        pivot and at every change of direction.
    curvature_1pm : ndarray, shape (N,)
        Signed curvature of the path at the sample, 1/m (positive turning left, world frame);
        continuous along the curve (clothoid ramps join lines and arcs), except at pivots.
    travel_time_s : float
        Rest-to-rest time, seconds (``inf`` without a trajectory).
    length_m : float
        Length of the curve, metres.
    min_clearance_m : float
        Smallest distance from any point of the curve (not only the samples) to a blocked cell
        centre of the map, metres (``inf`` on a map without obstacles): exact on lines and arcs,
        a lower bound within 0.001 m per 0.1 m cell on clothoid ramps.
    stops : int
        Stops on the way: pivots in place (corners where no arc fits) and changes of direction.
    plan : PlanResult or None
        The planner's result the trajectory came from (None for a given path).
    robot : Robot
        The robot it was built for.

    Consecutive samples are at most half a cell apart; between them the acceleration is constant.
    """

    status: Status
    reason: str
    t_s: np.ndarray
    xy_m: np.ndarray
    heading_rad: np.ndarray
    speed_mps: np.ndarray
    curvature_1pm: np.ndarray
    travel_time_s: float
    length_m: float
    min_clearance_m: float
    stops: int = 0
    plan: PlanResult | None = field(default=None, repr=False)
    robot: Robot = field(default_factory=Robot, repr=False)

    @property
    def success(self) -> bool:
        return self.status is Status.SUCCESS

    def __bool__(self) -> bool:
        return self.success

    @classmethod
    def failed(
        cls,
        status: Status,
        reason: str,
        robot: Robot,
        plan: PlanResult | None = None,
        min_clearance_m: float = math.nan,
    ) -> Trajectory:
        """A trajectory that is not there: empty arrays, infinite time."""
        e = np.zeros(0)
        return cls(status, reason, e, np.zeros((0, 2)), e, e, e, math.inf, math.inf, min_clearance_m, 0, plan, robot)

    @property
    def metrics(self) -> dict[str, Any]:
        """The scalar facts: travel time, length, clearance, stops, top speed."""
        return {
            "status": self.status.value,
            "reason": self.reason,
            "travel_time_s": self.travel_time_s,
            "length_m": self.length_m,
            "min_clearance_m": self.min_clearance_m,
            "stops": self.stops,
            "max_speed_mps": float(self.speed_mps.max()) if len(self.speed_mps) else math.nan,
            "samples": int(len(self.t_s)),
        }

    def to_record(self) -> dict[str, Any]:
        """A JSON-ready dict (:func:`petropath.records.to_jsonable`): the metrics, the robot, the
        plan's own record (:meth:`PlanResult.to_record`, or None) and every sample array as lists;
        non-finite numbers are None."""
        return to_jsonable(
            {
                **self.metrics,
                "robot": self.robot.as_dict(),
                "plan": self.plan.to_record() if self.plan is not None else None,
                "t_s": self.t_s,
                "xy_m": self.xy_m,
                "heading_rad": self.heading_rad,
                "speed_mps": self.speed_mps,
                "curvature_1pm": self.curvature_1pm,
            }
        )

    def __repr__(self) -> str:
        return (
            f"<Trajectory {self.status.value}: {self.length_m:.2f} m in {self.travel_time_s:.2f} s, "
            f"{self.stops} stops, clearance {self.min_clearance_m:.3f} m, {len(self.t_s)} samples>"
        )
