"""Corner rounding: a polyline becomes lines and circular arcs that keep their distance.

Each turning vertex gets the largest circular arc tangent to both of its legs that

* has a radius of at least the robot's ``min_turn_radius_m``,
* fits its legs (the two tangent lengths at the ends of a leg never overlap: a leg shared by two
  corners is split between them in proportion to what each needs for a full-speed arc), and
* keeps every one of its points at least ``clearance`` from every blocked cell centre, checked
  exactly on the arc (:func:`petropath.trajectory.clearance.arc_clearance`), not on samples.

The radii tried run from the largest that fits down to the radius that allows full speed and then
in steps of 0.7x (a larger arc is shorter and no slower). Where no arc fits the robot stops and
pivots in place; a robot that cannot pivot (``min_turn_radius_m > 0``) cannot drive that corner
and the rounding reports it. The straight parts are pieces of the original legs, whose clearance
the caller has checked.
"""

from __future__ import annotations

import math

import numpy as np

from petropath.robot import Robot
from petropath.trajectory.clearance import arc_clearance
from petropath.trajectory.curve import Arc, Curve, Line

__all__ = ["round_corners", "full_speed_radius_m"]

#: heading changes below this (rad) are straight on
_STRAIGHT_RAD = 1e-9
#: turns sharper than this (rad) are reversals: no arc, a pivot
_REVERSAL_RAD = math.pi - 1e-6
#: each smaller radius tried is this fraction of the previous one
_RADIUS_STEP = 0.7
#: the smallest radius tried, as a fraction of the full-speed radius (robots that can pivot)
_SMALLEST_FRACTION = 0.7**14


def full_speed_radius_m(robot: Robot) -> float:
    """Smallest bend radius (m) the robot takes at ``max_speed_mps``: lateral acceleration and yaw
    rate both within their limits (and at least ``min_turn_radius_m``)."""
    v = robot.max_speed_mps
    return max(v * v / robot.max_lateral_accel_mps2, v / robot.max_yaw_rate_rps, robot.min_turn_radius_m)


def _turns(pts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    d = np.diff(pts, axis=0)
    legs = np.hypot(d[:, 0], d[:, 1])
    u = d / legs[:, None]
    cross = u[:-1, 0] * u[1:, 1] - u[:-1, 1] * u[1:, 0]
    dot = np.sum(u[:-1] * u[1:], axis=1)
    return legs, u, np.arctan2(cross, dot)


def _radii(r_max: float, r_full: float, r_min: float) -> list[float]:
    out = [r_max]
    r = min(r_full, r_max)
    floor = r_min if r_min > 0 else r_full * _SMALLEST_FRACTION
    while r >= floor:
        if r < out[-1] * (1 - 1e-9):
            out.append(r)
        r *= _RADIUS_STEP
    if r_min > 0 and r_min <= r_max and out[-1] > r_min:
        out.append(r_min)
    return [x for x in out if x >= floor * (1 - 1e-12) and x > 0]


def round_corners(
    blocked: np.ndarray, points: np.ndarray, robot: Robot, resolution_m: float, clearance_cells: float
) -> tuple[Curve | None, str]:
    """Round the corners of ``points`` (``(N, 2)`` cells, no repeated or collinear vertices).

    Returns the curve (or None) and a sentence: what was done, or why the robot cannot drive it.
    """
    pts = np.asarray(points, float).reshape(-1, 2)
    if len(pts) < 2:
        return Curve((), (0.0,)), "a single point"
    legs, u, theta = _turns(pts)
    n_v = len(theta)
    r_full = full_speed_radius_m(robot) / resolution_m
    r_min = robot.min_turn_radius_m / resolution_m
    half = np.abs(theta) / 2.0
    want = np.where(np.abs(theta) < _REVERSAL_RAD, r_full * np.tan(np.minimum(half, 0.5 * _REVERSAL_RAD)), 0.0)
    # tangent budget of each corner on its leg behind (index i) and ahead (index i + 1)
    want_ext = np.concatenate([[0.0], want, [0.0]])  # by vertex index 0..N-1
    share = np.empty(len(legs))  # share of leg j that belongs to its *start* vertex j
    for j, L in enumerate(legs):
        ws, we = want_ext[j], want_ext[j + 1]
        if j == 0:
            share[j] = 0.0  # the start is not a corner: the whole first leg is its corner's
        elif j == len(legs) - 1:
            share[j] = L
        elif ws + we <= L:
            share[j] = ws + 0.5 * (L - ws - we)  # both get what they want, and half the slack
        else:
            share[j] = L * ws / (ws + we)
    tangents = np.zeros(n_v)
    arcs: list[Arc | None] = [None] * n_v
    pivots = np.zeros(n_v)
    reach = clearance_cells + 1.0
    for i in range(n_v):
        th = float(theta[i])
        if abs(th) <= _STRAIGHT_RAD:
            continue
        fit = None
        if abs(th) < _REVERSAL_RAD:
            t_back = legs[i] - share[i]  # the end of leg i belongs to vertex i + 1 (this corner)
            t_fwd = share[i + 1]
            tan_h = math.tan(abs(th) / 2.0)
            r_max = min(t_back, t_fwd) / tan_h
            v = pts[i + 1]
            normal_in = np.array([-u[i, 1], u[i, 0]]) * math.copysign(1.0, th)
            for r in _radii(r_max, r_full, r_min) if r_max >= r_min else []:
                t = r * tan_h
                a = v - t * u[i]
                c = a + r * normal_in
                phi0 = math.atan2(a[1] - c[1], a[0] - c[0])
                if arc_clearance(blocked, c[0], c[1], r, phi0, th, reach) >= clearance_cells:
                    fit = (t, Arc((float(c[0]), float(c[1])), float(r), phi0, th))
                    break
        if fit is None:
            if robot.min_turn_radius_m > 0:
                x, y = pts[i + 1]
                return None, (
                    f"no arc of radius >= min_turn_radius_m ({robot.min_turn_radius_m:g} m) keeps "
                    f"{clearance_cells * resolution_m:g} m from the obstacles at the corner ({x:g}, {y:g}), "
                    "and the robot cannot turn in place"
                )
            pivots[i] = th
        else:
            tangents[i], arcs[i] = fit
    parts: list[Line | Arc] = []
    piv: list[float] = [0.0]
    pending = 0.0
    for j in range(len(legs)):
        a = pts[j] + (tangents[j - 1] if j > 0 else 0.0) * u[j]
        b = pts[j + 1] - (tangents[j] if j < n_v else 0.0) * u[j]
        if np.hypot(*(b - a)) > 1e-12:
            parts.append(Line((float(a[0]), float(a[1])), (float(b[0]), float(b[1]))))
            piv.append(0.0)
            piv[-2] = pending
            pending = 0.0
        if j < n_v:
            if arcs[j] is not None:
                parts.append(arcs[j])  # type: ignore[arg-type]
                piv.append(0.0)
                piv[-2] = pending
                pending = 0.0
            else:
                pending += float(pivots[j])
    n_piv = int(np.count_nonzero(pivots))
    n_arc = sum(a is not None for a in arcs)
    return Curve(tuple(parts), tuple(piv)), f"{n_arc} corners rounded, {n_piv} pivots in place"
