"""Travel time of a path for a robot that must slow down at corners.

Two models live here.

1. **The paper's corner model** (section "Corner constraint", eqs. 9-18, Fig. 3), as plain
   functions of the braking distance ``x`` and the cruise speed ``v0``, both in unit-cell
   lengths (``x`` in cells, ``v0`` in cells per second, times in seconds):
   :func:`paper_braking_time` (eq. 11), :func:`paper_t_before` (eqs. 13, 15, 17),
   :func:`paper_t_later` (eqs. 14, 16, 18) and :func:`paper_crossover_braking_distance`.

   Reconstruction of Fig. 3 (the figure itself is not in our copy of the text; the geometry below
   is the one that reproduces every one of eqs. 13-18 term by term). Take the right-angle corner
   C at the origin, the original path arriving along +x and leaving along +y:

   * *before* (original A*): the robot cruises at ``v0``, brakes uniformly over the last ``x``
     cells to stop at C (eq. 9, ``v0^2 = 2 a x``; eq. 11, ``t1 = 2x / v0``), turns on the spot, and
     accelerates at the same rate (eq. 12, ``t2 = t1``) back to ``v0``;
   * *later* (corner-constrained path, internal angles 135 degrees only): the robot keeps ``v0``
     throughout (the paper assumes a 135-degree vertex needs no slowing), goes straight through
     C, then C -> (1, 1) -> (1, 2) -> (0, 3): one diagonal, one straight cell, one diagonal, four
     45-degree heading changes, length ``2 sqrt2 + 1`` = 3.83 cells, and rejoins the original
     path at the "intersection point" I = (0, 3), three cells past C;
   * the comparison window is the ``x`` cells before C plus ``max(x, 3)`` cells after C (the
     original path needs ``x`` cells after C to regain ``v0``; I is 3 cells after C).

   What we found when checking the algebra:

   * eqs. 13-18 are *consistent* with that geometry and with each other: eq. 15 is eq. 13 at
     ``x = 3`` (``4x / v0 = 12 / v0``), and eq. 17 (``(3x + 3) / v0``) equals it there too, so
     ``t_before`` is continuous; eq. 14 at ``x = 3`` (``2x + 2 sqrt2 - 2 = 4 + 2 sqrt2``) equals
     eqs. 16/18 (``x + 2 sqrt2 + 1``), so ``t_later`` is continuous. Eq. 17 is smaller than eq. 13
     below ``x = 3`` because the robot is back at ``v0`` before I and cruises the remaining
     ``3 - x`` cells (that is the ``t_e`` term). The x = 3 case is only the boundary of the other
     two, not a third behaviour.
   * the crossover comes only from the ``x < 3`` branch: ``3x + 3 > x + 2 sqrt2 + 1`` iff
     ``x > sqrt2 - 1``. For ``x > 3`` eq. 13 > eq. 14 iff ``x > sqrt2 - 1`` too, which always
     holds there, so the paper's summary ("faster when the braking distance exceeds sqrt2 - 1
     cells") is right for every ``x > 0``, and at ``x = sqrt2 - 1`` the two times are equal.
   * oddities the paper does not state: the corner-constrained detour is *longer* than the
     original (3.83 vs 3 cells over the window); it wins only because it never stops. The
     comparison assumes 45-degree heading changes at full speed and equal acceleration and
     deceleration. Its eqs. 5-7 also swap the usual names (it calls the cost-so-far h and the
     estimate g) and the "x = 3" case needs no separate formula.

2. **The general model** :class:`RobotKinematics` + :func:`travel_time_s`: a speed-limited
   robot (SI units) with separate acceleration and deceleration and a speed cap at each vertex
   by its turn angle, over any polyline (grid, interval-step or any-angle paths). A
   forward-backward pass gives the fastest feasible vertex speeds (start and goal at rest) and
   each segment is then an exact trapezoid or triangle profile. With ``max_speed = v0``,
   ``accel = decel = v0^2 / (2 x)``, no cap at 45 degrees and a stop at 90 degrees it
   reproduces the paper's ``t_before - t_later`` exactly (see :func:`paper_scenario_paths` and
   tests/test_motion.py).

:func:`path_travel_time_s` is the one-call metric for a path on a map (the map's resolution
turns cells into metres), for :func:`petropath.metrics.path_metrics` and other consumers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from petropath._validate import check_number
from petropath.errors import InvalidParameter
from petropath.maps.grid import GridMap

__all__ = [
    "SQRT2",
    "paper_braking_time",
    "paper_t_before",
    "paper_t_later",
    "paper_time_saving",
    "paper_crossover_braking_distance",
    "paper_kinematics",
    "paper_scenario_paths",
    "RobotKinematics",
    "SpeedProfile",
    "travel_time_s",
    "path_travel_time_s",
    "vertex_turn_angles_deg",
]

SQRT2 = math.sqrt(2.0)
#: the paper's intersection point I lies this many cells past the corner (Fig. 3, eqs. 15-18)
_PAPER_REJOIN_CELLS = 3.0
#: heading changes below this many degrees count as straight (no cap)
_STRAIGHT_TOL_DEG = 1e-6


# ----------------------------------------------------------------------------- the paper's model
def _check_xv(x: float, v0: float) -> tuple[float, float]:
    x = check_number("x (braking distance, cells)", x, lo=0, lo_open=True)
    v0 = check_number("v0 (speed, cells/s)", v0, lo=0, lo_open=True)
    return float(x), float(v0)


def paper_braking_time(x: float, v0: float) -> float:
    """Time to brake uniformly from ``v0`` to rest over ``x`` cells, seconds (eqs. 9-11).

    From ``v0^2 = 2 a x`` (eq. 9) and ``x = a t1^2 / 2`` (eq. 10): ``t1 = 2 x / v0`` (eq. 11).
    By eq. 12 the acceleration back to ``v0`` takes the same time ``t2 = t1``.
    """
    x, v0 = _check_xv(x, v0)
    return 2.0 * x / v0


def paper_t_before(x: float, v0: float) -> float:
    """Time through the corner window on the *original* path (stop at the right angle), s.

    ``x`` is the braking distance in cells, ``v0`` the cruise speed in cells/s.

    * ``x > 3``: eq. 13, ``t1 + t2 = 4x / v0``;
    * ``x == 3``: eq. 15, ``12 / v0`` (the same as eq. 13 and eq. 17 there);
    * ``x < 3``: eq. 17, ``t1 + t2 + t_e = (3x + 3) / v0`` (back at ``v0`` before the
      intersection point, then ``3 - x`` cells at ``v0``).
    """
    x, v0 = _check_xv(x, v0)
    if x > _PAPER_REJOIN_CELLS:
        return 4.0 * x / v0  # eq. 13
    if x == _PAPER_REJOIN_CELLS:
        return 12.0 / v0  # eq. 15
    return (3.0 * x + 3.0) / v0  # eq. 17


def paper_t_later(x: float, v0: float) -> float:
    """Time through the same window on the *corner-constrained* path (135-degree turns), s.

    ``x`` is the braking distance in cells, ``v0`` the cruise speed in cells/s; the robot keeps
    ``v0`` throughout.

    * ``x > 3``: eq. 14, ``(2x + 2 sqrt2 - 2) / v0``;
    * ``x == 3``: eq. 16, ``(x + 2 sqrt2 + 1) / v0 = (4 + 2 sqrt2) / v0``;
    * ``x < 3``: eq. 18, ``(x + 2 sqrt2 + 1) / v0``.

    Eq. 14 is eq. 18 plus the ``x - 3`` cells of window past the intersection point.
    """
    x, v0 = _check_xv(x, v0)
    if x > _PAPER_REJOIN_CELLS:
        return (2.0 * x + 2.0 * SQRT2 - 2.0) / v0  # eq. 14
    return (x + 2.0 * SQRT2 + 1.0) / v0  # eqs. 16 and 18


def paper_time_saving(x: float, v0: float) -> float:
    """``t_before - t_later`` (s): positive when the corner-constrained path is faster."""
    return paper_t_before(x, v0) - paper_t_later(x, v0)


def paper_crossover_braking_distance() -> float:
    """Braking distance (cells) above which the 135-degree path is faster: ``sqrt2 - 1``.

    From eqs. 17 = 18: ``3x + 3 = x + 2 sqrt2 + 1``. Eqs. 13 = 14 give the same root, outside
    their ``x > 3`` range, so for every ``x > sqrt2 - 1`` the constrained path wins, for
    ``0 < x < sqrt2 - 1`` it loses, and at the root the times are equal. Independent of ``v0``.
    """
    return SQRT2 - 1.0


# ----------------------------------------------------------------------------- general model
def _f(default: Any, help: str) -> Any:
    return field(default=default, metadata={"help": help})


@dataclass(frozen=True)
class RobotKinematics:
    """Speed limits of the transport robot, SI units.

    A vertex whose heading change is ``theta`` degrees (0 = straight on) is passed at no more
    than: ``max_speed_mps`` if ``theta`` is 0; ``speed_cap_45_mps`` if ``0 < theta <= 45``;
    ``speed_cap_90_mps`` if ``45 < theta <= 90``; ``speed_cap_over_90_mps`` above 90 (a step
    function, conservative for any-angle paths). The defaults follow the paper: a 45-degree turn
    (internal angle 135 degrees) at full speed, a stop before a right angle or anything sharper.
    The start and the goal are at rest.

    Attributes
    ----------
    max_speed_mps : float
        Cruise speed, m/s, in (0, 100].
    accel_mps2, decel_mps2 : float
        Uniform acceleration and braking, m/s^2, in (0, 100].
    speed_cap_45_mps : float or None
        Cap at turns up to 45 degrees, m/s, in [0, max_speed_mps]; None: ``max_speed_mps``.
    speed_cap_90_mps : float
        Cap at turns in (45, 90] degrees, m/s, in [0, speed_cap_45]; 0 (stop) as in the paper.
    speed_cap_over_90_mps : float
        Cap at turns above 90 degrees, m/s, in [0, speed_cap_90_mps]; default 0.
    """

    max_speed_mps: float = _f(1.0, "cruise speed, m/s, in (0, 100]")
    accel_mps2: float = _f(0.5, "acceleration, m/s^2, in (0, 100]")
    decel_mps2: float = _f(0.5, "braking deceleration, m/s^2, in (0, 100]")
    speed_cap_45_mps: float | None = _f(None, "speed cap at turns <= 45 degrees, m/s; None: max speed")
    speed_cap_90_mps: float = _f(0.0, "speed cap at turns in (45, 90] degrees, m/s; 0: stop")
    speed_cap_over_90_mps: float = _f(0.0, "speed cap at turns above 90 degrees, m/s; 0: stop")

    def __post_init__(self) -> None:
        vmax = check_number("max_speed_mps", self.max_speed_mps, lo=0, lo_open=True, hi=100)
        self._set("max_speed_mps", float(vmax))
        for name in ("accel_mps2", "decel_mps2"):
            self._set(name, float(check_number(name, getattr(self, name), lo=0, lo_open=True, hi=100)))
        c45 = vmax if self.speed_cap_45_mps is None else self.speed_cap_45_mps
        c45 = float(check_number("speed_cap_45_mps", c45, lo=0, hi=vmax))
        self._set("speed_cap_45_mps", c45)
        c90 = float(check_number("speed_cap_90_mps", self.speed_cap_90_mps, lo=0, hi=c45))
        self._set("speed_cap_90_mps", c90)
        c_over = float(check_number("speed_cap_over_90_mps", self.speed_cap_over_90_mps, lo=0, hi=c90))
        self._set("speed_cap_over_90_mps", c_over)

    def _set(self, name: str, value: Any) -> None:
        object.__setattr__(self, name, value)

    def cap_for_turn(self, turn_deg: float) -> float:
        """Largest speed (m/s) at a vertex whose heading changes by ``turn_deg`` degrees."""
        t = abs(float(turn_deg))
        if t <= _STRAIGHT_TOL_DEG:
            return self.max_speed_mps
        if t <= 45.0 + _STRAIGHT_TOL_DEG:
            return float(self.speed_cap_45_mps)  # type: ignore[arg-type]
        if t <= 90.0 + _STRAIGHT_TOL_DEG:
            return self.speed_cap_90_mps
        return self.speed_cap_over_90_mps

    def as_dict(self) -> dict[str, Any]:
        return {f.name: getattr(self, f.name) for f in fields(self)}


@dataclass(frozen=True)
class SpeedProfile:
    """The exact speed profile of :func:`travel_time_s`, sampled at its breakpoints.

    ``s_m`` (distance along the path, m), ``v_mps`` (speed, m/s) and ``t_s`` (time, s) are
    parallel arrays over every vertex and every point where a segment switches between
    accelerating, cruising and braking; between breakpoints the acceleration is constant.
    ``vertex_speed_mps`` gives the speed at each (non-degenerate) vertex, ``vertex_cap_mps`` its
    cap from the turn angle.
    """

    s_m: np.ndarray
    v_mps: np.ndarray
    t_s: np.ndarray
    vertex_speed_mps: np.ndarray
    vertex_cap_mps: np.ndarray

    @property
    def total_time_s(self) -> float:
        return float(self.t_s[-1]) if len(self.t_s) else 0.0


def vertex_turn_angles_deg(points: np.ndarray) -> np.ndarray:
    """Heading change at each interior vertex of a polyline, degrees in [0, 180].

    One value per interior vertex (``len(points) - 2`` values; repeated points must be removed
    first). 0 is straight on, 45 the paper's 135-degree internal angle.
    """
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(p) < 3:
        return np.zeros(0)
    d = np.diff(p, axis=0)
    ang = np.arctan2(d[:, 1], d[:, 0])
    turn = np.abs((np.diff(ang) + np.pi) % (2 * np.pi) - np.pi)
    return np.degrees(turn)


def _segment_time(
    L: float, va: float, vb: float, vmax: float, a: float, d: float
) -> tuple[float, list[tuple[float, float, float]]]:
    """Fastest time over a segment of length ``L`` from speed ``va`` to ``vb`` (feasible pair).

    Returns the time and the interior breakpoints ``(ds, v, dt)`` relative to the segment start.
    """
    # peak of the triangle profile: accelerate from va, brake to vb, meeting at vp
    vp2 = (2.0 * a * d * L + d * va * va + a * vb * vb) / (a + d)
    vp = math.sqrt(max(vp2, 0.0))
    if vp <= vmax:
        vp = max(vp, va, vb)  # rounding guard
        t_acc = (vp - va) / a
        s_acc = (vp * vp - va * va) / (2.0 * a)
        t = t_acc + (vp - vb) / d
        return t, [(s_acc, vp, t_acc)]
    s_acc = (vmax * vmax - va * va) / (2.0 * a)
    s_dec = (vmax * vmax - vb * vb) / (2.0 * d)
    t_acc = (vmax - va) / a
    cruise = max(L - s_acc - s_dec, 0.0)
    t_cruise = cruise / vmax
    t = t_acc + t_cruise + (vmax - vb) / d
    return t, [(s_acc, vmax, t_acc), (s_acc + cruise, vmax, t_acc + t_cruise)]


def travel_time_s(
    path: np.ndarray,
    kinematics: RobotKinematics | None = None,
    resolution_m: float = 1.0,
    *,
    return_profile: bool = False,
) -> float | tuple[float, SpeedProfile]:
    """Fastest time (s) to drive a polyline from rest to rest under ``kinematics``.

    Parameters
    ----------
    path : array_like, shape (N, 2)
        Vertices ``(x, y)``: in cells (planner paths) with the map's ``resolution_m``, or in
        metres with ``resolution_m=1``. Repeated consecutive vertices are ignored.
    kinematics : RobotKinematics, optional
        Default ``RobotKinematics()``.
    resolution_m : float
        Metres per path unit (> 0).
    return_profile : bool
        Also return the :class:`SpeedProfile`.

    Returns
    -------
    float or (float, SpeedProfile)
        ``inf`` for an empty path, 0 for a single point.

    Notes
    -----
    Each interior vertex gets the cap of its turn angle (:meth:`RobotKinematics.cap_for_turn`),
    the ends get 0. A forward pass limits each vertex speed by what acceleration allows from the
    previous one, a backward pass by what braking allows to the next one; the result is the
    pointwise-largest feasible vertex speeds. Each segment is then the time-optimal
    bang-cruise-bang profile: a trapezoid, or a triangle if it is too short to reach the cruise
    speed.
    """
    kin = RobotKinematics() if kinematics is None else kinematics
    if not isinstance(kin, RobotKinematics):
        raise InvalidParameter(f"kinematics must be a RobotKinematics, got {type(kin).__name__}")
    res = float(check_number("resolution_m", resolution_m, lo=0, lo_open=True))
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    if len(p) == 0:
        if return_profile:
            empty = np.zeros(0)
            return math.inf, SpeedProfile(empty, empty, empty, empty, empty)
        return math.inf
    if not np.all(np.isfinite(p)):
        raise InvalidParameter("path vertices must be finite numbers")
    p = p * res
    keep = np.ones(len(p), bool)
    keep[1:] = np.hypot(*np.diff(p, axis=0).T) > 1e-12
    p = p[keep]
    n = len(p)
    if n == 1:
        if return_profile:
            z = np.zeros(1)
            return 0.0, SpeedProfile(z, z.copy(), z.copy(), z.copy(), z.copy())
        return 0.0
    seg = np.hypot(*np.diff(p, axis=0).T)
    caps = np.zeros(n)
    turns = vertex_turn_angles_deg(p)
    for i, t in enumerate(turns, start=1):
        caps[i] = kin.cap_for_turn(t)
    a, d, vmax = kin.accel_mps2, kin.decel_mps2, kin.max_speed_mps
    v = np.minimum(caps, vmax)
    for i in range(1, n):  # forward: acceleration limit
        v[i] = min(v[i], math.sqrt(v[i - 1] ** 2 + 2.0 * a * seg[i - 1]))
    for i in range(n - 2, -1, -1):  # backward: braking limit
        v[i] = min(v[i], math.sqrt(v[i + 1] ** 2 + 2.0 * d * seg[i]))
    total = 0.0
    s_pts, v_pts, t_pts = [0.0], [float(v[0])], [0.0]
    s0 = 0.0
    for i in range(n - 1):
        t, inner = _segment_time(float(seg[i]), float(v[i]), float(v[i + 1]), vmax, a, d)
        if return_profile:
            for ds, vv, dt in inner:
                s_pts.append(s0 + ds)
                v_pts.append(vv)
                t_pts.append(total + dt)
            s_pts.append(s0 + float(seg[i]))
            v_pts.append(float(v[i + 1]))
            t_pts.append(total + t)
        total += t
        s0 += float(seg[i])
    if return_profile:
        return total, SpeedProfile(np.array(s_pts), np.array(v_pts), np.array(t_pts), v.copy(), caps)
    return total


def path_travel_time_s(grid: GridMap, path: np.ndarray, kinematics: RobotKinematics | None = None) -> float:
    """Travel time (s) of a planner path (cells) on ``grid``, using the map's resolution.

    The metric consumers call (e.g. ``path_metrics``): ``inf`` for an empty path.
    """
    return float(travel_time_s(path, kinematics, grid.resolution_m))  # type: ignore[arg-type]


# ----------------------------------------------------------------------------- paper <-> general
def paper_kinematics(x: float, v0: float, resolution_m: float = 1.0) -> RobotKinematics:
    """The :class:`RobotKinematics` of the paper's corner model (eqs. 9-12).

    ``x`` in cells and ``v0`` in cells/s become SI with ``resolution_m``: cruise ``v0``,
    acceleration = deceleration = ``v0^2 / (2x)`` (eq. 9, and eq. 12's ``t2 = t1``), full speed at
    45-degree turns, a stop at right angles.
    """
    x, v0 = _check_xv(x, v0)
    v = v0 * resolution_m
    acc = v * v / (2.0 * x * resolution_m)
    return RobotKinematics(max_speed_mps=v, accel_mps2=acc, decel_mps2=acc, speed_cap_45_mps=v)


def paper_scenario_paths(x: float, lead_cells: float = 0.0) -> tuple[np.ndarray, np.ndarray, float]:
    """The two polylines of Fig. 3 (cells), embedded in rest-to-rest trips.

    Both start at rest ``x + lead + x`` cells before the corner C = (0, 0) (so the robot is at
    ``v0`` when the window begins ``x`` cells before C) and end at rest ``lead + x`` cells past
    the end of the window (``max(x, 3)`` cells past C; the last ``x`` cells are braking). The
    *before* path turns 90 degrees at C; the *later* path goes C -> (1, 1) -> (1, 2) -> (0, 3)
    (the paper's 135-degree detour). With
    :func:`paper_kinematics`, ``travel_time_s`` of each is ``(4x + 2 lead) / v0`` (accelerating
    from rest, the lead-ins and braking to rest, identical for both) plus its window time,
    ``t_before`` or ``t_later``.

    Returns ``(before, later, window_after_cells)``.
    """
    x = float(check_number("x (braking distance, cells)", x, lo=0, lo_open=True))
    lead = float(check_number("lead_cells", lead_cells, lo=0))
    run_in = 2.0 * x + lead
    w_after = max(x, _PAPER_REJOIN_CELLS)
    end_y = w_after + lead + x
    before = np.array([[-run_in, 0.0], [0.0, 0.0], [0.0, end_y]])
    later = np.array([[-run_in, 0.0], [0.0, 0.0], [1.0, 1.0], [1.0, 2.0], [0.0, 3.0], [0.0, end_y]])
    return before, later, w_after
