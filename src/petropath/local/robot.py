"""The robot: a disc on a unicycle base, its dynamic limits and its kinematics.

Poses are world metres with the y axis up (the frame of :meth:`GridMap.cell_to_world`), and the
heading ``theta`` is in radians counter-clockwise from +x. A unicycle driven at constant linear
speed ``v`` (m/s) and yaw rate ``omega`` (rad/s) follows a circular arc (a line for omega = 0);
:func:`unicycle_arc` gives that arc in closed form, so the simulator and the dynamic-window
planner's roll-outs move the robot the same way exactly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from petropath._validate import check_number
from petropath.errors import InvalidParameter

__all__ = ["RobotModel", "unicycle_arc", "wrap_angle"]

_W_EPS = 1e-9  # |omega| below this (rad/s) is treated as driving straight


@dataclass(frozen=True)
class RobotModel:
    """A disc-shaped differential-drive (unicycle) robot and its dynamic limits, SI units.

    The defaults describe a small indoor sample-transport AGV for the paper's 0.1 m grid.

    Parameters
    ----------
    radius_m : float
        Radius of the disc that contains the robot, metres, in (0, inf). Default 0.15 m.
    max_speed_mps : float
        Largest forward speed, m/s, in (0, inf). Default 0.5 m/s.
    min_speed_mps : float
        Smallest forward speed, m/s, in [0, max_speed_mps]; 0 lets the robot stop and turn on the
        spot (the robot never reverses). Default 0.
    max_accel_mps2 : float
        Largest change of forward speed per second (accelerating or braking), m/s^2, in (0, inf).
        Default 1.0 m/s^2.
    max_yaw_rate_rps : float
        Largest |omega|, rad/s, in (0, inf). Default 1.5 rad/s.
    max_yaw_accel_rps2 : float
        Largest change of omega per second, rad/s^2, in (0, inf). Default 3.0 rad/s^2.

    Raises
    ------
    InvalidParameter
        When a value is not a finite number in its range; the message gives the range.
    """

    radius_m: float = 0.15
    max_speed_mps: float = 0.5
    min_speed_mps: float = 0.0
    max_accel_mps2: float = 1.0
    max_yaw_rate_rps: float = 1.5
    max_yaw_accel_rps2: float = 3.0

    def __post_init__(self) -> None:
        for name in ("radius_m", "max_speed_mps", "max_accel_mps2", "max_yaw_rate_rps", "max_yaw_accel_rps2"):
            value = check_number(name, getattr(self, name), lo=0, lo_open=True)
            if not np.isfinite(value):
                raise InvalidParameter(f"{name} must be a finite number in (0, inf), got {value!r}")
            object.__setattr__(self, name, value)
        vmin = check_number("min_speed_mps", self.min_speed_mps, lo=0, hi=self.max_speed_mps)
        object.__setattr__(self, "min_speed_mps", vmin)

    @property
    def diameter_m(self) -> float:
        """Twice :attr:`radius_m`, metres."""
        return 2.0 * self.radius_m

    @property
    def braking_time_s(self) -> float:
        """Seconds to brake from full speed to ``min_speed_mps`` at ``max_accel_mps2``."""
        return (self.max_speed_mps - self.min_speed_mps) / self.max_accel_mps2


def wrap_angle(angle: np.ndarray | float) -> np.ndarray | float:
    """Wrap angles (radians) into ``[-pi, pi)``; arrays are handled element-wise."""
    return (np.asarray(angle) + np.pi) % (2.0 * np.pi) - np.pi


def unicycle_arc(
    x: float,
    y: float,
    theta: float,
    v: np.ndarray | float,
    omega: np.ndarray | float,
    t: np.ndarray | float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Poses of a unicycle driven at constant ``(v, omega)`` for times ``t``, in closed form.

    Parameters
    ----------
    x, y : float
        Start position, metres (world frame, y up).
    theta : float
        Start heading, radians counter-clockwise from +x.
    v, omega : float or ndarray
        Linear speed (m/s) and yaw rate (rad/s); arrays broadcast against ``t``, e.g. shape
        ``(n_samples, 1)`` against ``t`` of shape ``(n_steps,)`` rolls out every sample at once.
    t : float or ndarray
        Elapsed times, seconds.

    Returns
    -------
    xs, ys, thetas : ndarray
        Positions (metres) and headings (radians, not wrapped) at ``t``, broadcast shape.

    Examples
    --------
    >>> xs, ys, th = unicycle_arc(0.0, 0.0, 0.0, 1.0, np.pi / 2, 1.0)
    >>> round(float(xs), 4), round(float(ys), 4), round(float(th), 4)
    (0.6366, 0.6366, 1.5708)
    """
    v = np.asarray(v, dtype=float)
    w = np.asarray(omega, dtype=float)
    t = np.asarray(t, dtype=float)
    th = theta + w * t
    turning = np.abs(w) > _W_EPS
    w_safe = np.where(turning, w, 1.0)
    sin0, cos0 = np.sin(theta), np.cos(theta)
    arc_x = np.where(turning, (np.sin(th) - sin0) / w_safe, t * cos0)
    arc_y = np.where(turning, (cos0 - np.cos(th)) / w_safe, t * sin0)
    return x + v * arc_x, y + v * arc_y, th
