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

2. **The physical model** :func:`travel_time_s`: the one robot (:class:`petropath.Robot`) driving
   a polyline exactly as given. A polyline's vertex has zero radius, so at every vertex that
   turns the robot brakes to rest, pivots in place (:meth:`petropath.Robot.pivot_time_s`) and
   accelerates again; along the segments the speed profile is the exact time-optimal one
   (:mod:`petropath.trajectory.profile`), capped by the cost layer's speed zones
   (``max_speed_mps / cost`` in each cell) when a cost layer is given. A robot that cannot pivot
   (``min_turn_radius_m > 0``) cannot drive a polyline corner at all: ``inf``. The smoothed
   alternative (rounded corners, no stops where an arc fits) is
   :func:`petropath.trajectory.trajectory`; :func:`path_travel_time_s` gives either.

   The paper's corner rule stays available as an explicit option,
   ``travel_time_s(path, robot, corners=PaperCornerModel())``: each vertex is passed at a cap
   set by its turn angle (a step function: full speed up to 45 degrees, a stop from 90; no time
   for turning), which is what eqs. 9-18 assume. With :func:`paper_robot` (``max_speed = v0``,
   ``accel = decel = v0^2 / (2 x)``) it reproduces the paper's ``t_before`` and ``t_later``
   exactly (see :func:`paper_scenario_paths` and tests/test_motion.py).

:func:`path_travel_time_s` is the one-call metric for a path on a map (the map's resolution
turns cells into metres, its cost layer gives the speed zones), for
:func:`petropath.metrics.path_metrics` and other consumers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from petropath._metrics_kernels import polyline_pieces
from petropath._validate import check_number
from petropath.errors import InvalidParameter
from petropath.maps.grid import GridMap, check_cost_layer, check_path_points
from petropath.robot import Robot, as_robot

__all__ = [
    "SQRT2",
    "paper_braking_time",
    "paper_t_before",
    "paper_t_later",
    "paper_time_saving",
    "paper_crossover_braking_distance",
    "paper_robot",
    "paper_scenario_paths",
    "PaperCornerModel",
    "SpeedProfile",
    "travel_time_s",
    "path_travel_time_s",
    "vertex_turn_angles_deg",
]

SQRT2 = math.sqrt(2.0)
#: the paper's intersection point I lies this many cells past the corner (Fig. 3, eqs. 15-18)
_PAPER_REJOIN_CELLS = 3.0
#: the farthest a path vertex of :func:`travel_time_s` may be from (0, 0), metres (a map's corner
#: is at most about 3e11 m away: 2**28 cells of 1 km, and its origin within 1e9 m)
MAX_PATH_M = 1e12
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


# ----------------------------------------------------------------------------- the paper's corner rule
@dataclass(frozen=True)
class PaperCornerModel:
    """The paper's corner rule as vertex speed caps (a step function of the turn angle), m/s.

    A vertex whose heading changes by ``theta`` degrees (0 = straight on) is passed at no more
    than: the robot's ``max_speed_mps`` if ``theta`` is 0; ``cap_45_mps`` if ``0 < theta <= 45``;
    ``cap_90_mps`` if ``45 < theta <= 90``; ``cap_over_90_mps`` above 90. No time is spent
    turning. The defaults are the paper's: a 45-degree turn (internal angle 135 degrees) at full
    speed, a stop before a right angle or anything sharper. This is a model of the *paper's*
    assumptions, not of a physical robot (a differential drive cannot take a polyline corner at
    speed); the physical model is the default of :func:`travel_time_s`.

    Attributes
    ----------
    cap_45_mps : float or None
        Cap at turns up to 45 degrees, m/s, >= 0; None: the robot's ``max_speed_mps``.
    cap_90_mps : float
        Cap at turns in (45, 90] degrees, m/s, in [0, cap_45_mps]; 0 (stop) as in the paper.
    cap_over_90_mps : float
        Cap at turns above 90 degrees, m/s, in [0, cap_90_mps]; default 0.
    """

    cap_45_mps: float | None = field(default=None, metadata={"help": "cap at turns <= 45 degrees, m/s"})
    cap_90_mps: float = field(default=0.0, metadata={"help": "cap at turns in (45, 90] degrees, m/s"})
    cap_over_90_mps: float = field(default=0.0, metadata={"help": "cap at turns above 90 degrees, m/s"})

    def __post_init__(self) -> None:
        hi = 100.0
        if self.cap_45_mps is not None:
            hi = float(check_number("cap_45_mps", self.cap_45_mps, lo=0, hi=100))
            object.__setattr__(self, "cap_45_mps", hi)
        c90 = float(check_number("cap_90_mps", self.cap_90_mps, lo=0, hi=hi))
        object.__setattr__(self, "cap_90_mps", c90)
        object.__setattr__(
            self, "cap_over_90_mps", float(check_number("cap_over_90_mps", self.cap_over_90_mps, lo=0, hi=c90))
        )

    def cap_for_turn(self, turn_deg: float, max_speed_mps: float) -> float:
        """Largest speed (m/s) at a vertex whose heading changes by ``turn_deg`` degrees."""
        t = abs(float(turn_deg))
        c45 = max_speed_mps if self.cap_45_mps is None else min(self.cap_45_mps, max_speed_mps)
        if t <= _STRAIGHT_TOL_DEG:
            return max_speed_mps
        if t <= 45.0 + _STRAIGHT_TOL_DEG:
            return c45
        if t <= 90.0 + _STRAIGHT_TOL_DEG:
            return min(self.cap_90_mps, c45)
        return min(self.cap_over_90_mps, self.cap_90_mps, c45)

    def as_dict(self) -> dict[str, Any]:
        return {f.name: getattr(self, f.name) for f in fields(self)}


# ----------------------------------------------------------------------------- travel time of a polyline
@dataclass(frozen=True)
class SpeedProfile:
    """The exact speed profile of :func:`travel_time_s`, sampled at its breakpoints.

    ``s_m`` (distance along the path, m), ``v_mps`` (speed, m/s) and ``t_s`` (time, s) are
    parallel arrays over every vertex and every point where the profile switches between
    accelerating, cruising and braking; between breakpoints the acceleration is constant. A pivot
    is two breakpoints at the same ``s`` and speed 0, the pivot time apart.
    ``vertex_speed_mps`` gives the speed at each (non-degenerate) vertex, ``vertex_cap_mps`` its
    cap from the corner (0 where the robot stops).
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


def _empty_profile(n: int) -> SpeedProfile:
    z = np.zeros(n)
    return SpeedProfile(z, z.copy(), z.copy(), z.copy(), z.copy())


def travel_time_s(
    path: np.ndarray,
    robot: Robot | None = None,
    resolution_m: float = 1.0,
    *,
    corners: PaperCornerModel | None = None,
    cost: np.ndarray | None = None,
    return_profile: bool = False,
) -> float | tuple[float, SpeedProfile]:
    """Fastest time (s) for ``robot`` to drive a polyline exactly as given, from rest to rest.

    Parameters
    ----------
    path : array_like, shape (N, 2)
        Vertices ``(x, y)``: in cells (planner paths) with the map's ``resolution_m``, or in
        metres with ``resolution_m=1``; finite real numbers (not booleans or strings), each at
        most :data:`MAX_PATH_M` (1e12 m) from (0, 0), and on the cost layer's cells
        (``-0.5 <= x <= W - 0.5``, the same for y) when one is given. Repeated consecutive
        vertices are ignored.
    robot : Robot, optional
        Default ``Robot()``: its speed, acceleration, braking and pivot time are used.
    resolution_m : float
        Metres per path unit (> 0).
    corners : PaperCornerModel, optional
        The paper's corner rule instead of the physical stop-and-pivot (see the module notes).
    cost : ndarray, shape (H, W), optional
        A cost layer (``GridMap.cost``; the path in cells): speed at most
        ``max_speed_mps / cost`` inside each cell. The rule of :class:`~petropath.GridMap`'s cost
        layers (:func:`petropath.maps.grid.check_cost_layer`): every multiplier finite and in
        ``[1, 1e6]``.
    return_profile : bool
        Also return the :class:`SpeedProfile`.

    Returns
    -------
    float or (float, SpeedProfile)
        ``inf`` for an empty path, or for a path with a corner when the robot cannot pivot
        (``min_turn_radius_m > 0``, physical model); 0 for a single point.

    Raises
    ------
    InvalidParameter
        Naming ``path``, ``cost``, ``resolution_m``, ``robot`` or ``corners`` when it breaks the
        rules above.

    Notes
    -----
    Physical model: every vertex that turns is a stop (speed 0) followed by
    :meth:`Robot.pivot_time_s` of its turn angle; straight-on vertices cost nothing. The profile
    between stops is exact (:func:`petropath.trajectory.profile.speed_plan`): each junction as
    fast as acceleration from the previous and braking to the next allow, each piece a trapezoid
    or triangle.
    """
    from petropath.trajectory.profile import speed_and_time_at, speed_plan

    rob = as_robot(robot)
    if corners is not None and not isinstance(corners, PaperCornerModel):
        raise InvalidParameter(f"corners must be a PaperCornerModel or None, got {type(corners).__name__}")
    res = float(check_number("resolution_m", resolution_m, lo=0, lo_open=True))
    zones = None if cost is None else check_cost_layer(cost, error=InvalidParameter)
    p = check_path_points(path, "path", None if zones is None else zones.shape)
    if len(p) == 0:
        return (math.inf, _empty_profile(0)) if return_profile else math.inf
    far = np.abs(p).max() * res
    if not far <= MAX_PATH_M:  # 1e308 overflowed the segment lengths to inf
        raise InvalidParameter(
            f"path vertices must be within {MAX_PATH_M:g} m of (0, 0), got one {far:.3g} m away", field="path"
        )
    keep = np.ones(len(p), bool)
    keep[1:] = np.hypot(*np.diff(p, axis=0).T) > 1e-12
    p = p[keep]
    n = len(p)
    if n == 1:
        return (0.0, _empty_profile(1)) if return_profile else 0.0
    vmax = rob.max_speed_mps
    turns = vertex_turn_angles_deg(p)
    vcap = np.full(n, vmax)
    vcap[0] = vcap[-1] = 0.0
    pause = np.zeros(n)
    if corners is not None:
        for i, t in enumerate(turns.tolist(), start=1):
            vcap[i] = corners.cap_for_turn(t, vmax)
    else:
        turning = np.flatnonzero(turns > _STRAIGHT_TOL_DEG) + 1
        if len(turning) and rob.min_turn_radius_m > 0:
            return (math.inf, _empty_profile(0)) if return_profile else math.inf
        vcap[turning] = 0.0
        for i in turning.tolist():
            pause[i] = rob.pivot_time_s(math.radians(turns[i - 1]))
    # CPython's math.hypot, not numba's (they differ in the last bit); the rest is compiled
    d = np.diff(p, axis=0)
    seg_m = np.fromiter(map(math.hypot, d[:, 0].tolist(), d[:, 1].tolist()), float, n - 1) * res
    zones = np.zeros((0, 0)) if zones is None else np.ascontiguousarray(zones)
    lengths, caps, jcaps, pauses, vertex_at = polyline_pieces(np.ascontiguousarray(p), seg_m, vcap, pause, vmax, zones)
    plan = speed_plan(lengths, caps, jcaps, pauses, *rob.tangential_accel_mps2())
    total = plan.total_time_s
    if not return_profile:
        return total
    s_pts, v_pts, t_pts = [0.0], [0.0], [0.0]
    s0 = 0.0
    for j in range(len(lengths)):
        if plan.pauses_s[j] > 0:
            s_pts.append(s0)
            v_pts.append(0.0)
            t_pts.append(float(plan.arrive_s[j] + plan.pauses_s[j]))
        s1, s2 = plan.breakpoints(j)
        local = np.array([s1, s2, plan.lengths_m[j]])
        v, t = speed_and_time_at(plan, j, local)
        for ds, vv, tt in zip(local, v, t, strict=True):
            s_pts.append(s0 + float(ds))
            v_pts.append(float(vv))
            t_pts.append(float(tt))
        s0 += float(plan.lengths_m[j])
    idx = vertex_at
    prof = SpeedProfile(np.array(s_pts), np.array(v_pts), np.array(t_pts), plan.junction_speed_mps[idx].copy(), vcap)
    return total, prof


def path_travel_time_s(grid: GridMap, path: np.ndarray, robot: Robot | None = None, *, smoothed: bool = False) -> float:
    """Travel time (s) of a planner path (cells) on ``grid`` for ``robot`` (default ``Robot()``).

    The polyline as given (stops and pivots at its corners, the map's cost layer as speed
    zones), or with ``smoothed`` the trajectory :func:`petropath.trajectory.trajectory` makes of
    it (rounded corners; ``inf`` when the path cannot be driven with the robot's clearance).
    ``inf`` for an empty path.
    """
    if smoothed:
        from petropath.trajectory import trajectory

        return float(trajectory(grid, path, robot).travel_time_s)
    return float(travel_time_s(path, robot, grid.resolution_m, cost=grid.cost))  # type: ignore[arg-type]


# ----------------------------------------------------------------------------- paper <-> general
def paper_robot(x: float, v0: float, resolution_m: float = 1.0) -> Robot:
    """The robot of the paper's corner model (eqs. 9-12), for use with :class:`PaperCornerModel`.

    ``x`` in cells and ``v0`` in cells/s become SI with ``resolution_m``: top speed ``v0``,
    acceleration = deceleration = ``v0^2 / (2x)`` (eq. 9, and eq. 12's ``t2 = t1``).
    """
    x, v0 = _check_xv(x, v0)
    v = v0 * resolution_m
    acc = v * v / (2.0 * x * resolution_m)
    return Robot(max_speed_mps=v, max_accel_mps2=acc, max_decel_mps2=acc)


def paper_scenario_paths(x: float, lead_cells: float = 0.0) -> tuple[np.ndarray, np.ndarray, float]:
    """The two polylines of Fig. 3 (cells), embedded in rest-to-rest trips.

    Both start at rest ``x + lead + x`` cells before the corner C = (0, 0) (so the robot is at
    ``v0`` when the window begins ``x`` cells before C) and end at rest ``lead + x`` cells past
    the end of the window (``max(x, 3)`` cells past C; the last ``x`` cells are braking). The
    *before* path turns 90 degrees at C; the *later* path goes C -> (1, 1) -> (1, 2) -> (0, 3)
    (the paper's 135-degree detour). With :func:`paper_robot` and :class:`PaperCornerModel`,
    ``travel_time_s`` of each is ``(4x + 2 lead) / v0`` (accelerating from rest, the lead-ins
    and braking to rest, identical for both) plus its window time, ``t_before`` or ``t_later``.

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
