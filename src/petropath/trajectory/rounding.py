"""Corner rounding: a polyline becomes lines, clothoid ramps and circular arcs that keep their
distance.

Each turning vertex gets a symmetric clothoid-arc-clothoid bend tangent to both legs: a ramp on
which the curvature grows linearly from 0 to ``1 / R``, the arc of radius ``R``, and a ramp back
to 0. A ramp's length ``L`` is the shortest that keeps the yaw acceleration ``v^2 / (R L)`` (at
the arc's top speed ``v``) within half of ``max_yaw_accel_rps2`` (the other half is for speed
changes on a curve, :mod:`petropath.trajectory.timing`); on a slight bend the two ramps can take
the whole turn (no arc between them, and a lower speed cap). The bend chosen is the one with the
largest ``R`` that

* has a radius of at least the robot's ``min_turn_radius_m``,
* fits its legs (the two tangent lengths at the ends of a leg never overlap: a leg shared by two
  corners is split between them in proportion to what each needs for a full-speed arc), and
* keeps every one of its points at least ``clearance`` from every blocked cell centre: exactly on
  the arc (:func:`petropath.trajectory.clearance.arc_clearance`), and on the ramps from points at
  most ``_RAMP_STEP`` cells apart less half that spacing (the distance to a point changes by at
  most the arc length travelled), a lower bound, never an optimistic sample.

The radii tried run from the largest whose bend fits (in steps of 0.85x) down to the radius that
allows full speed and then in steps of 0.7x (a larger arc is shorter and no slower). Where no bend
fits the robot stops and pivots in place; a robot that cannot pivot (``min_turn_radius_m > 0``)
cannot drive that corner and the rounding reports it. The straight parts are pieces of the
original legs, whose clearance the caller has checked.
"""

from __future__ import annotations

import math

import numpy as np

from petropath.robot import Robot
from petropath.trajectory.clearance import arc_clearance, ramp_clearance, segment_clearance
from petropath.trajectory.curve import Arc, Clothoid, Curve, Line

__all__ = ["round_corners", "pivot_curve", "full_speed_radius_m", "ramp_length_cells", "parts_clearance"]

#: heading changes below this (rad) are straight on
_STRAIGHT_RAD = 1e-9
#: turns sharper than this (rad) are reversals: no arc, a pivot
_REVERSAL_RAD = math.pi - 1e-6
#: each smaller radius tried is this fraction of the previous one
_RADIUS_STEP = 0.7
#: the smallest radius tried, as a fraction of the full-speed radius (robots that can pivot)
_SMALLEST_FRACTION = 0.7**14
#: radii above the full-speed one are tried in steps of this fraction, from the largest that fits
_FIT_STEP = 0.85
#: at most this many radii of each kind are tried
_MAX_TRIES = 200
#: Gauss-Legendre rule for a ramp's end point
_GL_X, _GL_W = np.polynomial.legendre.leggauss(24)
#: the clearance of a ramp is checked at points at most this far apart (cells)
_RAMP_STEP = 0.02


def full_speed_radius_m(robot: Robot) -> float:
    """Smallest bend radius (m) the robot takes at ``max_speed_mps``: lateral acceleration and yaw
    rate both within their limits (and at least ``min_turn_radius_m``)."""
    v = robot.max_speed_mps
    return max(v * v / robot.bend_lateral_accel_mps2, v / robot.max_yaw_rate_rps, robot.min_turn_radius_m)


def ramp_length_cells(radius_cells: float, turn_rad: float, robot: Robot, resolution_m: float) -> float:
    """Length (cells) of each clothoid ramp of a bend of radius ``radius_cells`` turning by
    ``turn_rad``: the shortest keeping ``v^2 / (R L)`` (yaw acceleration at the arc's top speed
    ``v``) within ``max_yaw_accel_rps2 / 2``, but at most ``R |turn|`` (each ramp turns by
    ``L / (2 R)``: two such ramps take the whole turn and meet without an arc)."""
    r_m = radius_cells * resolution_m
    v = robot.curve_speed_mps(1.0 / r_m)
    need_m = v * v / (0.5 * robot.max_yaw_accel_rps2 * r_m)
    # however short, the ramp is kept: without it the yaw rate would jump by v k at once (a robot
    # with a yaw acceleration of 1000 rad/s^2 and a tiny yaw rate had ramps under 1e-6 cells)
    return min(need_m / resolution_m, radius_cells * abs(turn_rad))


def _ramp_end(radius: float, ramp: float) -> tuple[float, float]:
    """End ``(X, Y)`` of a ramp of length ``ramp`` from curvature 0 to ``1 / radius``, in the frame
    of its start (heading +x, turning towards +y): ``L * int_0^1 (cos, sin)(theta_s t^2) dt`` with
    ``theta_s = L / (2 R)`` the ramp's turn."""
    if ramp <= 0.0:
        return 0.0, 0.0
    t = 0.5 * (_GL_X + 1.0)
    a = (ramp / (2.0 * radius)) * t * t
    return 0.5 * ramp * float(_GL_W @ np.cos(a)), 0.5 * ramp * float(_GL_W @ np.sin(a))


def _tangent(radius: float, ramp: float, turn: float) -> float:
    """Distance from the corner to where a clothoid-arc-clothoid bend leaves each leg, cells."""
    half = 0.5 * abs(turn)
    th_s = ramp / (2.0 * radius)
    x, y = _ramp_end(radius, ramp)
    shift = y - radius * (1.0 - math.cos(th_s))
    return x - radius * math.sin(th_s) + (radius + shift) * math.tan(half)


def _bend(v: np.ndarray, u_in: np.ndarray, turn: float, radius: float, ramp: float, t: float) -> list:
    """The parts of a bend at corner ``v`` (cells): entry ramp, arc (if any), exit ramp."""
    sgn = math.copysign(1.0, turn)
    h_in = math.atan2(u_in[1], u_in[0])
    a = v - t * u_in
    if ramp <= 0.0:
        parts: list = []
        e, h_e = a, h_in
    else:
        entry = Clothoid((float(a[0]), float(a[1])), h_in, 0.0, sgn / radius, ramp)
        parts = [entry]
        e = entry.point_at(np.array([1.0]))[0]
        h_e = h_in + sgn * ramp / (2.0 * radius)
    sweep = sgn * (abs(turn) - ramp / radius)
    f, h_f = e, h_e
    if abs(sweep) > 1e-12:
        c = e + sgn * radius * np.array([-math.sin(h_e), math.cos(h_e)])
        phi0 = math.atan2(e[1] - c[1], e[0] - c[0])
        arc = Arc((float(c[0]), float(c[1])), float(radius), phi0, sweep)
        parts.append(arc)
        f = arc.point_at(np.array([1.0]))[0]
        h_f = h_e + sweep
    if ramp > 0.0:
        parts.append(Clothoid((float(f[0]), float(f[1])), h_f, sgn / radius, 0.0, ramp))
    return parts


def parts_clearance(blocked: np.ndarray, parts, reach: float) -> float:
    """``min(distance, reach)`` from curve parts to the nearest blocked centre, cells: exact on
    lines and arcs, a lower bound within ``_RAMP_STEP / 2`` on ramps."""
    best = reach
    for p in parts:
        if isinstance(p, Arc):
            d = arc_clearance(blocked, p.centre[0], p.centre[1], p.radius, p.phi0, p.sweep, best)
        elif isinstance(p, Line):
            d = segment_clearance(blocked, p.a[0], p.a[1], p.b[0], p.b[1], best)
        else:
            x, y = p.start
            d = ramp_clearance(blocked, x, y, p.heading0, p.k0, p.k1, p.length_cells, _RAMP_STEP, best)
        best = min(best, d)
    return best


def _turns(pts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    d = np.diff(pts, axis=0)
    legs = np.hypot(d[:, 0], d[:, 1])
    u = d / legs[:, None]
    cross = u[:-1, 0] * u[1:, 1] - u[:-1, 1] * u[1:, 0]
    dot = np.sum(u[:-1] * u[1:], axis=1)
    return legs, u, np.arctan2(cross, dot)


def _candidate_radii(r_max: float, r_full: float, r_min: float) -> list[float]:
    """Radii to try, largest first: from ``r_max`` down in steps of ``_FIT_STEP`` while above the
    full-speed radius, then :func:`_radii`'s."""
    if r_max < r_min:
        return []
    out = []
    r = r_max
    while r > r_full and len(out) < _MAX_TRIES:
        out.append(r)
        r *= _FIT_STEP
    return out + [x for x in _radii(r_max, r_full, r_min) if not out or x < out[-1] * (1 - 1e-9)]


def _radii(r_max: float, r_full: float, r_min: float) -> list[float]:
    out = [r_max]
    r = min(r_full, r_max)
    floor = r_min if r_min > 0 else r_full * _SMALLEST_FRACTION
    # bounded however large the radii (an infinite one, from a robot with a lateral limit of
    # 1e-320 m/s^2, looped for ever before Robot refused such limits)
    for _ in range(_MAX_TRIES):
        if r < floor:
            break
        if r < out[-1] * (1 - 1e-9):
            out.append(r)
        r *= _RADIUS_STEP
    if r_min > 0 and r_min <= r_max and out[-1] > r_min:
        out.append(r_min)
    return [x for x in out if x >= floor * (1 - 1e-12) and x > 0]


def pivot_curve(points: np.ndarray) -> Curve:
    """The polyline as it is: its legs, and a stop and pivot in place at every turning vertex."""
    pts = np.asarray(points, float).reshape(-1, 2)
    if len(pts) < 2:
        return Curve((), (0.0,))
    _, _, theta = _turns(pts)
    parts = tuple(
        Line((float(a[0]), float(a[1])), (float(b[0]), float(b[1]))) for a, b in zip(pts[:-1], pts[1:], strict=True)
    )
    piv = (0.0,) + tuple(float(t) if abs(t) > _STRAIGHT_RAD else 0.0 for t in theta) + (0.0,)
    return Curve(parts, piv)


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
    want = np.array(
        [
            _tangent(r_full, ramp_length_cells(r_full, th, robot, resolution_m), th)
            if _STRAIGHT_RAD < abs(th) < _REVERSAL_RAD
            else 0.0
            for th in theta
        ]
    )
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
    bends: list[list | None] = [None] * n_v
    pivots = np.zeros(n_v)
    reach = clearance_cells + 1.0
    for i in range(n_v):
        th = float(theta[i])
        if abs(th) <= _STRAIGHT_RAD:
            continue
        fit = None
        if abs(th) < _REVERSAL_RAD:
            budget = min(legs[i] - share[i], share[i + 1])  # the end of leg i belongs to this corner
            r_max = budget / math.tan(abs(th) / 2.0)  # no bend of a larger radius fits
            for r in _candidate_radii(r_max, r_full, r_min):
                ramp = ramp_length_cells(r, th, robot, resolution_m)
                t = _tangent(r, ramp, th)
                if t > budget:
                    continue
                parts = _bend(pts[i + 1], u[i], th, r, ramp, t)
                if parts_clearance(blocked, parts, reach) >= clearance_cells:
                    fit = (t, parts)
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
            tangents[i], bends[i] = fit
    parts: list[Line | Arc | Clothoid] = []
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
            if bends[j] is not None:
                for part in bends[j]:  # type: ignore[union-attr]
                    parts.append(part)
                    piv.append(0.0)
                    piv[-2] = pending
                    pending = 0.0
            else:
                pending += float(pivots[j])
    n_piv = int(np.count_nonzero(pivots))
    n_arc = sum(b is not None for b in bends)
    return Curve(tuple(parts), tuple(piv)), f"{n_arc} corners rounded, {n_piv} pivots in place"
