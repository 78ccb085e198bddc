"""The one robot model: :class:`Robot`, used by motion, trajectories, local planning, missions,
metrics, the CLI and the service alike. Nothing else in petropath defines a robot's size or limits.

The defaults describe a small indoor/outdoor sample-transport robot on a differential-drive base
(it can pivot in place), sized for the paper's 0.1 m grid: a 0.3 m wide body, a 5 cm safety band,
and gentle accelerations because it carries open sample bottles.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from petropath._validate import check_field_names, check_number, refuse_unknown_fields
from petropath.errors import InvalidParameter, InvalidRobot, PlanningError

__all__ = ["BEND_SHARE", "Robot"]

#: with a total acceleration limit, the share of it a bend may take as steady centripetal
#: acceleration: what remains, sqrt(1 - 0.995^2) = 0.0999 of it, lets the robot still speed up
#: and brake on the bend (at 1.0 it could not change speed there at all), for top speeds on
#: bends 0.25 % (1 - sqrt 0.995) below the steady limit
BEND_SHARE = 0.995

#: the smallest turning radius other than 0 (pivots in place), metres
_MIN_TURN_RADIUS_M = 1e-3
#: the smallest size, speed, acceleration or rate (SI units): a millionth
_SMALLEST = 1e-6


@refuse_unknown_fields(InvalidRobot, "robot")
@dataclass(frozen=True)
class Robot:
    """Size and dynamic limits of the transport robot, SI units, validated once.

    Parameters
    ----------
    radius_m : float
        Radius of the disc that contains the robot, metres, in [1e-6, 100]. Default 0.15 m.
    safety_m : float
        Extra distance kept from every obstacle on top of the radius, metres, in [0, 100].
        Planning maps are inflated by ``radius_m + safety_m`` (:attr:`inflation_m`). Default 0.05 m.
    max_speed_mps : float
        Largest forward speed, m/s, in [1e-6, 100]. Default 0.5 m/s (a laboratory/plant AGV among people).
    max_reverse_speed_mps : float
        Largest speed backwards, m/s, in [1e-6, 100] (only a robot that cannot pivot ever reverses;
        see :mod:`petropath.trajectory.hybrid`). Default 0.25 m/s: half the forward speed, its
        sensors facing forwards.
    max_accel_mps2 : float
        Largest forward acceleration, m/s^2, in [1e-6, 100]. Default 0.5 m/s^2.
    max_decel_mps2 : float
        Largest braking deceleration, m/s^2, in [1e-6, 100]. Default 1.0 m/s^2.
    max_lateral_accel_mps2 : float
        Largest centripetal acceleration ``v^2 * curvature``, m/s^2, in [1e-6, 100]. Default 0.5 m/s^2
        (a 0.5 m radius bend at 0.5 m/s).
    max_yaw_rate_rps : float
        Largest turning rate, rad/s, in [1e-6, 100]. Default 1.5 rad/s.
    max_yaw_accel_rps2 : float
        Largest change of the turning rate per second, rad/s^2, in [1e-6, 1000]. Default 3.0 rad/s^2.
    min_turn_radius_m : float
        Smallest radius of a bend it can drive, metres: 0, meaning it can pivot in place (a
        differential drive), or in [0.001, 100]. Default 0.
    max_total_accel_mps2 : float or None
        Largest magnitude of the whole acceleration, tangential and centripetal together (a
        friction circle: the grip of the wheels, or what an open sample bottle tolerates), m/s^2,
        in [1e-6, 100]; ``None`` (default): each limit above holds on its own. When set, the robot
        speeds up and brakes on a line within ``min(max_accel_mps2, max_total_accel_mps2)`` (and the
        same for braking), holds a bend at a steady centripetal acceleration of at most
        :data:`BEND_SHARE` of it (:attr:`bend_lateral_accel_mps2`), and speeds up or brakes on a
        bend within what the circle leaves at the bend's top speed
        (:meth:`tangential_accel_mps2`: at least 0.0999 of it).

    Raises
    ------
    InvalidRobot
        (an :class:`InvalidParameter`) when a value is not a finite number in its range (the
        message gives the range), or a keyword is not a field (the message lists the fields).

    Examples
    --------
    >>> r = Robot()
    >>> r.inflation_m
    0.2
    >>> round(r.braking_distance_m(r.max_speed_mps), 3)
    0.125
    """

    radius_m: float = 0.15
    safety_m: float = 0.05
    max_speed_mps: float = 0.5
    max_reverse_speed_mps: float = 0.25
    max_accel_mps2: float = 0.5
    max_decel_mps2: float = 1.0
    max_lateral_accel_mps2: float = 0.5
    max_yaw_rate_rps: float = 1.5
    max_yaw_accel_rps2: float = 3.0
    min_turn_radius_m: float = 0.0
    max_total_accel_mps2: float | None = None

    def __post_init__(self) -> None:
        positive = {
            "radius_m": 100.0,
            "max_speed_mps": 100.0,
            "max_reverse_speed_mps": 100.0,
            "max_accel_mps2": 100.0,
            "max_decel_mps2": 100.0,
            "max_lateral_accel_mps2": 100.0,
            "max_yaw_rate_rps": 100.0,
            "max_yaw_accel_rps2": 1000.0,
        }
        try:
            # at least _SMALLEST: 1e-320 m/s^2 made the full-speed bend radius overflow, and corner
            # rounding looped for ever (a service request froze its planning threads)
            for name, hi in positive.items():
                value = check_number(name, getattr(self, name), lo=_SMALLEST, hi=hi)
                object.__setattr__(self, name, float(value))
            for name in ("safety_m", "min_turn_radius_m"):
                object.__setattr__(self, name, float(check_number(name, getattr(self, name), lo=0, hi=100.0)))
            if self.max_total_accel_mps2 is not None:
                total = check_number("max_total_accel_mps2", self.max_total_accel_mps2, lo=_SMALLEST, hi=100.0)
                object.__setattr__(self, "max_total_accel_mps2", float(total))
        except InvalidParameter as e:
            raise InvalidRobot(str(e), field=e.field) from None
        if 0 < self.min_turn_radius_m < _MIN_TURN_RADIUS_M:  # 1e-300 divided by zero in the timing
            raise InvalidRobot(
                f"min_turn_radius_m must be 0 (it pivots in place) or in [{_MIN_TURN_RADIUS_M:g}, 100] m, "
                f"got {self.min_turn_radius_m!r}",
                field="min_turn_radius_m",
            )

    @property
    def inflation_m(self) -> float:
        """``radius_m + safety_m``: how far planning maps are inflated for this robot, metres."""
        return round(self.radius_m + self.safety_m, 12)

    @property
    def diameter_m(self) -> float:
        """Twice :attr:`radius_m`, metres."""
        return 2.0 * self.radius_m

    @property
    def bend_lateral_accel_mps2(self) -> float:
        """The centripetal acceleration ``v^2 k`` a bend may take at a steady speed, m/s^2:
        ``max_lateral_accel_mps2``, and at most :data:`BEND_SHARE` of ``max_total_accel_mps2``
        when that is set (so that some of the circle remains to speed up and brake)."""
        a = self.max_lateral_accel_mps2
        return a if self.max_total_accel_mps2 is None else min(a, BEND_SHARE * self.max_total_accel_mps2)

    def tangential_accel_mps2(self, lateral_mps2: Any = 0.0) -> tuple[Any, Any]:
        """``(speeding up, braking)`` limits, m/s^2, while the centripetal acceleration is at most
        ``lateral_mps2`` (a float or an array, at most :attr:`bend_lateral_accel_mps2`; 0 on a
        line): ``max_accel_mps2`` and ``max_decel_mps2``, each within
        ``sqrt(max_total_accel_mps2^2 - lateral^2)`` when the total is set."""
        if self.max_total_accel_mps2 is None:
            if np.ndim(lateral_mps2) == 0:
                return self.max_accel_mps2, self.max_decel_mps2
            shape = np.shape(lateral_mps2)
            return np.full(shape, self.max_accel_mps2), np.full(shape, self.max_decel_mps2)
        a = self.max_total_accel_mps2
        left = np.sqrt(np.maximum(a * a - np.square(lateral_mps2), 0.0))
        acc, dec = np.minimum(self.max_accel_mps2, left), np.minimum(self.max_decel_mps2, left)
        return (float(acc), float(dec)) if np.ndim(lateral_mps2) == 0 else (acc, dec)

    def braking_distance_m(self, speed_mps: float) -> float:
        """Distance to brake from ``speed_mps`` to rest on a line, metres."""
        return speed_mps * speed_mps / (2.0 * self.tangential_accel_mps2()[1])

    def accel_distance_m(self, speed_mps: float) -> float:
        """Distance to reach ``speed_mps`` from rest on a line, metres."""
        return speed_mps * speed_mps / (2.0 * self.tangential_accel_mps2()[0])

    def reach_from_rest_m(self, duration_s: float) -> float:
        """The farthest the robot drives along a line from rest in ``duration_s`` seconds (speeding
        up as a line allows, then at top speed), metres."""
        a, v, t = self.tangential_accel_mps2()[0], self.max_speed_mps, max(float(duration_s), 0.0)
        return 0.5 * a * t * t if t <= v / a else v * t - v * v / (2.0 * a)

    def curve_speed_mps(self, curvature_1pm: float) -> float:
        """Largest steady speed on a bend of curvature ``curvature_1pm`` (1/m): the lateral
        acceleration (``v^2 k <=`` :attr:`bend_lateral_accel_mps2`), yaw rate (``v k <= w_max``)
        and speed limits together."""
        k = abs(float(curvature_1pm))
        v = self.max_speed_mps
        if k > 0.0:
            v = min(v, math.sqrt(self.bend_lateral_accel_mps2 / k), self.max_yaw_rate_rps / k)
        return v

    def pivot_time_s(self, angle_rad: float) -> float:
        """Time to turn in place by ``angle_rad`` from rest to rest: bang-bang on the yaw rate
        (``max_yaw_accel_rps2``), capped at ``max_yaw_rate_rps``, seconds."""
        a = abs(float(angle_rad))
        if a == 0.0:
            return 0.0
        w, al = self.max_yaw_rate_rps, self.max_yaw_accel_rps2
        if a <= w * w / al:  # triangle: never reaches the largest yaw rate
            return 2.0 * math.sqrt(a / al)
        return a / w + w / al

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> Robot:
        """A robot from field names and numbers (a record, a request body, a CLI option); the
        fields not given keep their defaults.

        Raises
        ------
        InvalidRobot
            A name that is not a field (the message lists the fields) or a value out of range.
        """
        check_field_names(cls, values, InvalidRobot, "robot")
        return cls(**values)

    def as_dict(self) -> dict[str, Any]:
        """The parameters as a plain dict (for records)."""
        return asdict(self)


def as_robot(
    value: Any,
    name: str = "robot",
    *,
    error: type[PlanningError] = InvalidParameter,
    allow_none: bool = True,
) -> Robot:
    """``value`` when it is a :class:`Robot`, the default ``Robot()`` for None (``allow_none``),
    else ``error`` naming the argument: the one check behind every function taking a robot."""
    if value is None and allow_none:
        return Robot()
    if not isinstance(value, Robot):
        raise error(f"{name} must be a petropath.Robot, got {type(value).__name__}", field=name)
    return value
