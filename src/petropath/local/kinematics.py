"""Unicycle kinematics shared by the simulator and the dynamic-window roll-outs.

The robot itself (size and limits) is :class:`petropath.Robot`; this module only moves it.
Poses are world metres with the y axis up (the frame of :meth:`GridMap.cell_to_world`), and the
heading ``theta`` is in radians counter-clockwise from +x. A unicycle driven at constant linear
speed ``v`` (m/s) and yaw rate ``omega`` (rad/s) follows a circular arc (a line for omega = 0);
:func:`unicycle_arc` gives that arc in closed form, so the simulator and the dynamic-window
planner's roll-outs move the robot the same way exactly.
"""

from __future__ import annotations

import numpy as np

from petropath._validate import check_reals

__all__ = ["unicycle_arc", "wrap_angle"]

_W_EPS = 1e-9  # |omega| below this (rad/s) is treated as driving straight


def wrap_angle(angle: np.ndarray | float) -> np.ndarray | float:
    """Wrap angles (radians) into ``[-pi, pi)``; arrays are handled element-wise.
    InvalidParameter (field ``angle``) when ``angle`` is not real numbers."""
    return (check_reals("angle", angle) + np.pi) % (2.0 * np.pi) - np.pi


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

    Raises
    ------
    InvalidParameter
        (naming the argument) when one is not real numbers (None, a string, 10**400).

    Examples
    --------
    >>> xs, ys, th = unicycle_arc(0.0, 0.0, 0.0, 1.0, np.pi / 2, 1.0)
    >>> round(float(xs), 4), round(float(ys), 4), round(float(th), 4)
    (0.6366, 0.6366, 1.5708)
    """
    x, y, theta = check_reals("x", x), check_reals("y", y), check_reals("theta", theta)
    v = check_reals("v", v)
    w = check_reals("omega", omega)
    t = check_reals("t", t)
    th = theta + w * t
    turning = np.abs(w) > _W_EPS
    w_safe = np.where(turning, w, 1.0)
    sin0, cos0 = np.sin(theta), np.cos(theta)
    arc_x = np.where(turning, (np.sin(th) - sin0) / w_safe, t * cos0)
    arc_y = np.where(turning, (cos0 - np.cos(th)) / w_safe, t * sin0)
    return x + v * arc_x, y + v * arc_y, th
