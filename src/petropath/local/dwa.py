"""The dynamic window approach (DWA): local planning between the global path's vertices.

Each control period the robot samples commands ``(v, omega)`` inside the *dynamic window* (the
speeds reachable within one period under its acceleration limits; commands with
``|v omega| > max_lateral_accel_mps2`` are inadmissible), rolls every command out over a short
horizon at once with numpy (arrays of shape ``(n_samples, n_steps)``, no loop over trajectory
points), rejects roll-outs that come too close to an obstacle of the map the robot
*knows* (exact distance to the nearest blocked cell centre,
:meth:`~petropath.local.clearance.ClearanceField.exact`, below radius + ``safety_margin_m``), and
scores the rest. A preferred command (the pure pursuit of the
path's carrot, :func:`pursuit_command`) is always among the samples; in the narrow-passage mode
it is driven whenever it is admissible. This is the paper's remedy for interval steps that jump over small
obstacles (its Fig. 12): the global path gives the direction, the dynamic window the motion.

Scoring
-------
Every term is normalised to [0, 1] by a fixed physical scale (so scores do not depend on which
other samples happened to be admissible) and weighted by a gain of :class:`DWAParams`:

* heading: ``1 - |bearing error| / pi`` at the end of the roll-out, the bearing taken towards the
  look-ahead point on the global path: the path point one look-ahead distance beyond the end's
  nearest path point (so a fast roll-out is not penalised for passing a fixed carrot);
* progress: the arc length along the global path gained between the robot's and the roll-out
  end's nearest path points (towards the look-ahead point when no path is given), divided by
  the farthest the robot can drive in one horizon, mapped from [-1, 1] to [0, 1];
* clearance: the roll-out's smallest clearance minus the robot radius, capped at
  ``clearance_norm_m`` and divided by it;
* speed: ``v / max_speed_mps``;
* path: ``1 - d / path_norm_m`` with ``d`` the end point's distance to the global path (capped).

The admissible sample with the largest weighted sum wins. When only turning on the spot is
admissible (the robot stands on its margin facing into it), it turns up the clearance gradient
instead, so that driving off becomes admissible. When no sample is admissible the
robot brakes along its current arc as hard as it may while the yaw rate can follow (holding the
arc's curvature), and turns towards the look-ahead point once stopped (rotating in place): the
braking its last admissible arc was admitted with.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from petropath._validate import check_number, check_reals, check_type, refuse_unknown_fields
from petropath.errors import InvalidParameter
from petropath.local.clearance import ClearanceField
from petropath.local.kinematics import unicycle_arc, wrap_angle
from petropath.local.movers import MoverPrediction
from petropath.robot import Robot, as_robot

#: roll-out points never come closer than radius + this (see DWAParams.safety_margin_m)
HARD_MARGIN_M = 0.005
_GRAZE_M = 0.003  # on its margin the robot may graze this much closer than it is
#: of the hard margin, the share the chord between two roll-out points may dip (the rest is for
#: the arc's bulge beyond its chord)
_CHORD_SHARE = 0.6


def chord_limit_m(radius_m: float, margin_m: float) -> float:
    """The longest chord whose every point keeps ``radius_m`` from a point obstacle when its two
    ends keep ``radius_m + margin_m``, metres: ``2 sqrt(2 r d + d^2)``."""
    d = max(margin_m, 0.0)
    return 2.0 * math.sqrt(2.0 * radius_m * d + d * d)


def rollout_substeps(speed_mps: float, dt_s: float, radius_m: float, margin_m: float) -> int:
    """Roll-out points per control period for a robot at most ``speed_mps`` fast: enough that two
    consecutive points are at most :func:`chord_limit_m` apart (with ``_CHORD_SHARE`` of the
    margin), so the hard margin covers the motion between them. 1 for the default robot and
    period (0.5 m/s, 0.1 s: 0.05 m against 0.06 m); a 2 m/s robot at 1 s periods needs 34."""
    limit = chord_limit_m(radius_m, _CHORD_SHARE * margin_m)
    if limit <= 0.0:
        return 1
    return max(1, math.ceil(speed_mps * dt_s / limit - 1e-9))
#: most roll-out points a DWA period evaluates (DWAParams: samples x steps; 2,100 by default)
MAX_ROLLOUT_POINTS = 1_000_000

__all__ = [
    "DWAParams",
    "DWAChoice",
    "dynamic_window",
    "dwa_step",
    "chord_limit_m",
    "rollout_substeps",
    "pursuit_command",
]


@refuse_unknown_fields()
@dataclass(frozen=True)
class DWAParams:
    """Parameters of the dynamic window planner (SI units).

    The robot's size and limits come from :class:`petropath.Robot`; these are the planner's own
    choices (sampling, horizon, gains, margins).

    Parameters
    ----------
    dt_s : float
        Control period and roll-out step, seconds, in [0.005, 1]. Default 0.1 s.
    horizon_s : float
        Roll-out length, seconds, in [dt_s, 10]. Should exceed the robot's braking time so the
        robot can always stop along an arc it knows is free. Default 2.0 s.
    v_samples : int
        Linear speeds sampled across the window, in [1, 101]. Default 7.
    w_samples : int
        Yaw rates sampled across the window, in [1, 201]. Default 15. A period rolls out
        ``v_samples * w_samples * horizon_s / dt_s`` points (2,100 by default), at most
        :data:`MAX_ROLLOUT_POINTS`: 1e-3 s steps over 10 s with 101 x 201 samples made one period
        take a minute and 14 GB, and 1e-300 s steps raised from numpy.
    heading_gain : float
        Weight of the heading-to-look-ahead term, >= 0. Default 1.0.
    progress_gain : float
        Weight of the progress-along-the-path term, >= 0. Default 1.0.
    clearance_gain : float
        Weight of the clearance term, >= 0. Default 0.4.
    speed_gain : float
        Weight of the speed term, >= 0. Default 0.3.
    path_gain : float
        Weight of the distance-to-global-path term, >= 0. Default 0.5.
    lookahead_m : float
        Distance along the global path, metres, from the robot's projection on it to the point
        the heading and progress terms aim at when driving at full speed, in (0, inf). Default 0.8 m.
    min_lookahead_m : float
        The look-ahead at standstill, metres, in (0, lookahead_m]; in between it grows linearly
        with speed (as in pure pursuit), so a slow robot aims at the path close by and turns
        back onto it instead of cutting towards a far point. Default 0.3 m.
    min_speed_mps : float
        Smallest forward speed the planner commands, m/s, in [0, robot.max_speed_mps]; 0 lets the
        robot stop and turn on the spot (it never reverses). Default 0.
    safety_margin_m : float
        Roll-out points must keep an *exact* clearance (:meth:`ClearanceField.exact`: distance to
        the nearest blocked cell centre) of at least robot radius + this, metres, in [0, inf).
        This is the local planner's margin for its own sampling; the global plan keeps the
        robot's :attr:`~petropath.Robot.inflation_m`.
        A robot already on its margin may graze up to 3 mm closer than it is, but never closer
        than radius + min(this, 5 mm), the hard floor. The roll-out points lie close enough that
        the floor covers the motion between them (:func:`rollout_substeps`: a chord of ``L``
        between two points at clearance ``r + d`` keeps ``sqrt((r + d)^2 - L^2 / 4) >= r`` for
        ``L <= 2 sqrt(2 r d + d^2)``, with 0.6 of the floor for the chord and the rest for the
        arc's bulge): one point per period for the default robot and period, more for a fast or
        small robot or a long period. Default 0.015 m.
    clearance_norm_m : float
        Clearance beyond the radius at which the clearance term saturates, metres, > 0. Default 0.5 m.
    path_norm_m : float
        Distance from the global path at which the path term reaches 0, metres, > 0. Default 0.5 m.
    pursuit_lookahead_m : float
        Look-ahead of the pure-pursuit command (:func:`pursuit_command`) that is always among the
        samples and that the narrow-passage mode drives when it is admissible, metres, in
        (0, inf). Default 0.25 m.
    mover_margin_m : float
        Against moving obstacles (:mod:`petropath.local.movers`): roll-out points, and every
        instant of the braking that follows a command until the robot is at rest, keep the
        robot's radius + the mover's radius + this from each *predicted* mover disc at that
        instant, metres, in [0, 10]; the instants lie close enough (for the robot's and the
        movers' relative speed) that the margin covers the motion between them. Default 0.05 m.

    Raises
    ------
    InvalidParameter
        When a value is out of its range; the message gives the range.
    """

    dt_s: float = 0.1
    horizon_s: float = 2.0
    v_samples: int = 7
    w_samples: int = 15
    heading_gain: float = 1.0
    progress_gain: float = 1.0
    clearance_gain: float = 0.4
    speed_gain: float = 0.3
    path_gain: float = 0.5
    lookahead_m: float = 0.8
    min_lookahead_m: float = 0.3
    min_speed_mps: float = 0.0
    safety_margin_m: float = 0.015
    clearance_norm_m: float = 0.5
    path_norm_m: float = 0.5
    pursuit_lookahead_m: float = 0.25
    mover_margin_m: float = 0.05

    def __post_init__(self) -> None:
        s = object.__setattr__
        s(self, "dt_s", check_number("dt_s", self.dt_s, lo=0.005, hi=1.0))
        s(self, "horizon_s", check_number("horizon_s", self.horizon_s, lo=self.dt_s, hi=10.0))
        s(self, "v_samples", check_number("v_samples", self.v_samples, lo=1, hi=101, integer=True))
        s(self, "w_samples", check_number("w_samples", self.w_samples, lo=1, hi=201, integer=True))
        points = self.v_samples * self.w_samples * self.n_steps
        if points > MAX_ROLLOUT_POINTS:
            raise InvalidParameter(
                f"v_samples x w_samples x horizon_s / dt_s must be at most {MAX_ROLLOUT_POINTS:,} roll-out points "
                f"a period, got {self.v_samples} x {self.w_samples} x {self.n_steps} = {points:,}",
                field="dt_s",
            )
        for name in ("heading_gain", "progress_gain", "clearance_gain", "speed_gain", "path_gain"):
            s(self, name, check_number(name, getattr(self, name), lo=0))
            if not np.isfinite(getattr(self, name)):
                raise InvalidParameter(f"{name} must be a finite number in [0, inf), got {getattr(self, name)!r}")
        for name in ("lookahead_m", "clearance_norm_m", "path_norm_m", "pursuit_lookahead_m"):
            s(self, name, check_number(name, getattr(self, name), lo=0, lo_open=True))
        s(
            self,
            "min_lookahead_m",
            check_number("min_lookahead_m", self.min_lookahead_m, lo=0, lo_open=True, hi=self.lookahead_m),
        )
        s(self, "safety_margin_m", check_number("safety_margin_m", self.safety_margin_m, lo=0))
        s(self, "mover_margin_m", check_number("mover_margin_m", self.mover_margin_m, lo=0, hi=10.0))
        s(self, "min_speed_mps", check_number("min_speed_mps", self.min_speed_mps, lo=0))
        for name in ("safety_margin_m", "min_speed_mps"):
            if not np.isfinite(getattr(self, name)):
                raise InvalidParameter(f"{name} must be a finite number in [0, inf), got {getattr(self, name)!r}")

    def check_robot(self, robot: Robot) -> None:
        """Raise :class:`InvalidParameter` unless these parameters suit ``robot``."""
        as_robot(robot, allow_none=False)
        if self.min_speed_mps > robot.max_speed_mps:
            raise InvalidParameter(
                f"min_speed_mps must be a number in [0, {robot.max_speed_mps:g}] (the robot's max_speed_mps), "
                f"got {self.min_speed_mps!r}"
            )
        m = self.substeps(robot)
        points = self.v_samples * self.w_samples * self.n_steps * m
        if points > MAX_ROLLOUT_POINTS:
            raise InvalidParameter(
                f"v_samples x w_samples x horizon_s / dt_s x {m} points a period (for this robot's speed and "
                f"radius) must be at most {MAX_ROLLOUT_POINTS:,} roll-out points, got {points:,}: a shorter dt_s "
                "or horizon_s, or fewer samples",
                field="dt_s",
            )

    def substeps(self, robot: Robot) -> int:
        """Roll-out points per control period at the robot's top speed (:func:`rollout_substeps`)."""
        speed = max(robot.max_speed_mps, robot.max_reverse_speed_mps)
        return rollout_substeps(speed, self.dt_s, robot.radius_m, min(self.safety_margin_m, HARD_MARGIN_M))

    def lookahead_at(self, v: float, max_speed_mps: float) -> float:
        """Look-ahead distance in metres at speed ``v`` (m/s): linear from min to full at max speed."""
        frac = min(max(v / max_speed_mps, 0.0), 1.0) if max_speed_mps > 0 else 1.0
        return self.min_lookahead_m + frac * (self.lookahead_m - self.min_lookahead_m)

    @property
    def n_steps(self) -> int:
        """Control periods in a roll-out: ``round(horizon_s / dt_s)`` (each of
        :meth:`substeps` points)."""
        return max(1, int(round(self.horizon_s / self.dt_s)))


@dataclass(frozen=True)
class DWAChoice:
    """What one DWA step decided.

    Attributes
    ----------
    v, omega : float
        Command for the next period: m/s and rad/s.
    admissible : int
        How many sampled commands passed the clearance test (0: braking/rotating fallback).
    n_samples : int
        How many commands were sampled.
    score : float
        Weighted score of the chosen command (``nan`` for the fallback).
    trajectory_m : ndarray, shape (n_steps x substeps, 2)
        The chosen command's roll-out, metres (for figures and debugging).
    """

    v: float
    omega: float
    admissible: int
    n_samples: int
    score: float
    trajectory_m: np.ndarray


def pursuit_command(
    pose: tuple[float, float, float], carrot_m: tuple[float, float], v_des: float, robot: Robot
) -> tuple[float, float]:
    """Pure-pursuit command ``(v, omega)`` that drives from ``pose`` on an arc through ``carrot_m``.

    The curvature is ``2 sin(alpha) / L`` (``alpha`` the carrot's bearing from the heading, ``L``
    its distance); the speed is ``v_des`` scaled by ``cos(alpha)`` (0 when the carrot is more than
    60 degrees off: then the robot turns on the spot towards it). A robot that cannot pivot
    (``robot.min_turn_radius_m > 0``) never turns on the spot: its curvature is clipped to
    ``1 / min_turn_radius_m`` and it keeps at least a quarter of ``v_des``. Not clipped to any window.

    Raises InvalidParameter naming the argument when ``pose`` is not three finite numbers,
    ``carrot_m`` two, ``v_des`` a number or ``robot`` a :class:`~petropath.Robot`.
    """
    x0, y0, th0 = (float(a) for a in check_reals("pose", pose, finite=True, length=3))
    cx, cy = check_reals("carrot_m", carrot_m, finite=True, length=2)
    v_des = check_number("v_des", v_des)
    check_type("robot", robot, Robot)
    dx, dy = float(cx) - x0, float(cy) - y0
    dist = float(np.hypot(dx, dy))
    if dist < 1e-9:
        return 0.0, 0.0
    alpha = float(wrap_angle(np.arctan2(dy, dx) - th0))
    kappa = 2.0 * np.sin(alpha) / dist
    if robot.min_turn_radius_m > 0:
        k_max = 1.0 / robot.min_turn_radius_m
        kappa = float(np.clip(kappa if abs(alpha) <= 0.5 * np.pi else np.sign(alpha) * k_max, -k_max, k_max))
        v = v_des * max(np.cos(alpha), 0.25)
    elif abs(alpha) > np.pi / 3:
        return 0.0, float(np.clip(2.0 * alpha, -robot.max_yaw_rate_rps, robot.max_yaw_rate_rps))
    else:
        v = max(0.0, v_des * np.cos(alpha) * (1.0 - abs(alpha) / (np.pi / 3)) ** 0.5)
    if abs(kappa) * v > robot.max_yaw_rate_rps:  # slow down to turn as sharply as the arc needs
        v = robot.max_yaw_rate_rps / abs(kappa)
    if abs(kappa) * v * v > robot.bend_lateral_accel_mps2:  # ... and within the lateral acceleration
        v = float(np.sqrt(robot.bend_lateral_accel_mps2 / abs(kappa)))
    return float(v), float(kappa * v)


def dynamic_window(v: float, omega: float, robot: Robot, params: DWAParams) -> tuple[float, float, float, float]:
    """Speeds reachable within one period: ``(v_lo, v_hi, w_lo, w_hi)`` in m/s and rad/s.

    Speeding up and braking are limited as on a line (``robot.tangential_accel_mps2()``:
    ``max_accel_mps2``, ``max_decel_mps2``, within ``max_total_accel_mps2`` when set; on a bend
    :func:`dwa_step` keeps the whole acceleration within it), the yaw rate by
    ``robot.max_yaw_accel_rps2``; the speed stays in ``[params.min_speed_mps, robot.max_speed_mps]``.

    Raises InvalidParameter naming the argument when ``v`` or ``omega`` is not a number, ``robot``
    not a :class:`~petropath.Robot` or ``params`` not a :class:`DWAParams`.
    """
    v, omega = check_number("v", v), check_number("omega", omega)
    check_type("robot", robot, Robot)
    check_type("params", params, DWAParams)
    dt_s = params.dt_s
    dw = robot.max_yaw_accel_rps2 * dt_s
    accel, decel = robot.tangential_accel_mps2()
    v_lo = max(params.min_speed_mps, v - decel * dt_s)
    v_hi = min(robot.max_speed_mps, v + accel * dt_s)
    w_lo = max(-robot.max_yaw_rate_rps, omega - dw)
    w_hi = min(robot.max_yaw_rate_rps, omega + dw)
    if v_lo > v_hi:  # only if the current speed is outside the limits; head back into them
        v_lo = v_hi = float(np.clip(v, v_lo, v_hi))
    if w_lo > w_hi:
        w_lo = w_hi = float(np.clip(omega, w_lo, w_hi))
    return v_lo, v_hi, w_lo, w_hi


def _axis(lo: float, hi: float, n: int, extra: tuple[float, ...]) -> np.ndarray:
    vals = np.linspace(lo, hi, n) if n > 1 else np.array([0.5 * (lo + hi)])
    keep = [e for e in extra if lo <= e <= hi]
    return np.unique(np.concatenate([vals, keep])) if keep else vals


def _within_circle(V: np.ndarray, W: np.ndarray, v0: float, w0: float, dt_s: float, total_mps2: float) -> np.ndarray:
    """The sampled speeds ``V`` (with yaw rates ``W``), each moved towards ``v0`` as far as the
    friction circle needs: the change ``(V - v0) / dt_s`` and the larger centripetal acceleration,
    now or at the command, within ``total_mps2``. A faster sample moved down keeps the circle (its
    centripetal part only falls); a slower one that turns harder than now may break it once moved
    up, and :func:`dwa_step`'s admissibility test refuses it. (Refusing every sample outside the
    circle left a narrow-passage robot, whose pursuit command sped up while it turned, with no
    way forward.)"""
    lateral = np.maximum(abs(v0 * w0), np.abs(V * W))
    room = dt_s * np.sqrt(np.maximum(total_mps2 * total_mps2 - lateral * lateral, 0.0))
    return v0 + np.clip(V - v0, -room, room)


def _brakes_clear_of_movers(
    pose: tuple[float, float, float],
    V: np.ndarray,
    W: np.ndarray,
    decel: np.ndarray,
    movers: MoverPrediction,
    need_m: float,
    robot: Robot,
    params: DWAParams,
) -> np.ndarray:
    """Per sample: True when driving ``(V, W)`` for one period and then braking along the same
    arc (speed falling by ``decel * dt_s`` a period, as :func:`dwa_step`'s fallback brakes)
    keeps ``need_m`` from every predicted mover disc at every instant while the robot moves,
    the present one included.

    The instants lie close enough that the margin beyond the radii covers the relative motion
    between two (:func:`rollout_substeps` at the robot's plus the fastest mover's speed); one
    array of shape ``(samples, periods, instants)`` against all movers at once."""
    dt = params.dt_s
    live = V > 1e-9
    if not live.any():
        return np.ones(V.shape, bool)
    if float(movers.clearance_m(np.array(pose[:2]), 0.0)) < need_m:
        return ~live  # within the margin of a mover now (one walking off the robot, say): do not start
    margin = need_m - robot.radius_m
    radius = robot.radius_m + float(movers.radius_m.min())
    m = rollout_substeps(float(V.max()) + movers.max_speed_mps, dt, radius, margin)
    periods = 1 + int(math.ceil(float((V[live] / decel[live]).max()) / dt - 1e-9))
    j = np.arange(periods)
    if robot.max_total_accel_mps2 is None:
        speed = np.maximum(V[:, None] - j[None, :] * (decel * dt)[:, None], 0.0)  # (S, P): period j's speed
        speed[:, 0] = V
    else:  # the fallback's braking grows as the centripetal part falls: period by period, as it brakes
        speed = np.empty((V.size, periods))
        speed[:, 0] = V
        kappa = np.abs(W) / np.where(live, V, 1.0)
        yaw_limited = robot.max_yaw_accel_rps2 / np.maximum(kappa, 1e-12)
        for k in range(1, periods):
            prev = speed[:, k - 1]
            d = np.minimum(robot.tangential_accel_mps2(kappa * prev * prev)[1], yaw_limited)
            speed[:, k] = np.maximum(prev - d * dt, 0.0)
    s_end = np.concatenate([np.zeros((V.size, 1)), np.cumsum(speed * dt, axis=1)], axis=1)
    frac = np.arange(1, m + 1) / m
    s = s_end[:, :-1, None] + speed[:, :, None] * (dt * frac)  # (S, P, m): arc length driven
    tau = dt * (j[:, None] + frac[None, :])  # (P, m): seconds after the sighting
    v_safe = np.where(live, V, 1.0)[:, None, None]
    xs, ys, _ = unicycle_arc(pose[0], pose[1], pose[2], v_safe, W[:, None, None], s / v_safe)
    c = movers.clearance_m(np.stack([xs, ys], axis=-1), tau[None])
    bad = (speed[:, :, None] > 0) & (c < need_m)
    return ~live | ~bad.any(axis=(1, 2))


def dwa_step(
    pose: tuple[float, float, float],
    velocity: tuple[float, float],
    field: ClearanceField,
    target_m: tuple[float, float],
    path_m: np.ndarray,
    robot: Robot,
    params: DWAParams,
    *,
    pursuit: tuple[float, float] | None = None,
    track: bool = False,
    goal_m: tuple[float, float] | None = None,
    goal_tolerance_m: float = 0.1,
    speed_cap_mps: float | None = None,
    movers: MoverPrediction | None = None,
) -> DWAChoice:
    """Choose the next ``(v, omega)`` with the dynamic window approach.

    Parameters
    ----------
    pose : (float, float, float)
        ``(x, y, theta)``: metres and radians, world frame.
    velocity : (float, float)
        Current ``(v, omega)``: m/s and rad/s.
    field : ClearanceField
        Clearance of the map the robot knows: :meth:`~ClearanceField.exact` decides
        admissibility, :meth:`~ClearanceField.uphill` where to turn when only turning is
        admissible.
    target_m : (float, float)
        The look-ahead point on the global path from the robot, metres: the robot turns towards
        it when no command is admissible, and heads for it when ``path_m`` has < 2 points.
    path_m : ndarray, shape (K, 2)
        The global path from near the robot onwards, metres, densely sampled and covering at
        least one horizon of driving; used by the progress and path terms.
    robot : Robot
        Radius and dynamic limits.
    params : DWAParams
        Sampling, horizon, gains and margins.
    pursuit : (float, float), optional
        A preferred command ``(v, omega)`` (e.g. :func:`pursuit_command` towards the path's
        carrot); clipped to the dynamic window it is always among the samples, and it is judged
        by the same admissibility test as every other sample.
    track : bool
        Narrow-passage mode: drive ``pursuit`` whenever it is admissible instead of the best
        score (which is used otherwise). Safety does not depend on the mode.
    goal_m : (float, float), optional
        The goal, metres: an admissible roll-out that comes within ``goal_tolerance_m`` of it
        before its first inadmissible point wins (the earliest such one), so the robot does not
        stall in front of the path's end.
    goal_tolerance_m : float
        See ``goal_m``.
    speed_cap_mps : float, optional
        Desired top speed now (e.g. the tracked trajectory's speed profile), m/s: no sample is
        faster, except that braking towards it stays within ``robot.max_decel_mps2``.
    movers : MoverPrediction, optional
        The moving obstacles the robot sees, predicted at constant velocity. A roll-out point at
        roll-out time ``tau`` is checked against every predicted disc at ``tau`` (folded into the
        clearance that truncates and scores the roll-out), and a command that moves is admissible
        only if braking after it (one period at the command, then as the fallback brakes)
        keeps ``mover_margin_m`` from every predicted disc until the robot is at rest: a
        contact can then only happen at rest (passive safety). None or empty: no mover, and
        the same decision bit for bit as without the argument.

    Returns
    -------
    DWAChoice
        The command, how many samples were admissible, and the chosen roll-out.

    Raises
    ------
    InvalidParameter
        Naming the argument, when ``pose`` is not three finite numbers, ``velocity`` or
        ``target_m`` two, ``path_m`` not a (K, 2) array of numbers, ``field`` not a
        :class:`ClearanceField`, ``params`` not a :class:`DWAParams`, or ``robot`` not a
        :class:`~petropath.Robot` these parameters can drive.
    """
    x0, y0, th0 = (float(a) for a in check_reals("pose", pose, finite=True, length=3))
    v0, w0 = (float(a) for a in check_reals("velocity", velocity, finite=True, length=2))
    check_type("field", field, ClearanceField)
    check_type("params", params, DWAParams)
    target_m = check_reals("target_m", target_m, finite=True, length=2)
    path_m = check_reals("path_m", path_m, finite=True)
    if path_m.size and (path_m.ndim != 2 or path_m.shape[1] != 2):
        raise InvalidParameter(f"path_m must be a (K, 2) array of metres, got shape {path_m.shape}", field="path_m")
    params.check_robot(robot)
    dt = params.dt_s
    v_lo, v_hi, w_lo, w_hi = dynamic_window(v0, w0, robot, params)
    if speed_cap_mps is not None:
        v_hi = max(v_lo, min(v_hi, float(speed_cap_mps)))
    vs = _axis(v_lo, v_hi, params.v_samples, (v0, 0.0))
    ws = _axis(w_lo, w_hi, params.w_samples, (w0, 0.0))
    V, W = (a.ravel() for a in np.meshgrid(vs, ws, indexing="ij"))
    k_max = 1.0 / robot.min_turn_radius_m if robot.min_turn_radius_m > 0 else math.inf
    if k_max < math.inf:  # a robot that cannot pivot: also its sharpest bends at every speed
        V = np.concatenate([V, vs, vs])
        W = np.concatenate([W, np.clip(vs * k_max, w_lo, w_hi), np.clip(-vs * k_max, w_lo, w_hi)])
    k_pursuit = -1
    if pursuit is not None:
        pv = float(np.clip(pursuit[0], v_lo, v_hi))
        pw = float(np.clip(pursuit[1], w_lo, w_hi))
        if pursuit[0] > 1e-9 and pv > 1e-9 and abs(pw - pursuit[1]) > 1e-12:
            pv = min(pv, abs(pw) * pursuit[0] / max(abs(pursuit[1]), 1e-12))  # keep the curvature
            pv = float(np.clip(pv, v_lo, v_hi))
        V, W = np.append(V, pv), np.append(W, pw)
        k_pursuit = V.size - 1
    if robot.max_total_accel_mps2 is not None:
        V = _within_circle(V, W, v0, w0, dt, robot.max_total_accel_mps2)
    # roll-out points close enough that the hard margin covers the motion between them (a 2 m/s
    # robot at 1 s periods passed through a cell centre between two points a metre apart)
    m = rollout_substeps(max(abs(v_lo), abs(v_hi)), dt, robot.radius_m, min(params.safety_margin_m, HARD_MARGIN_M))
    n = params.n_steps * m
    dt_pt = dt / m
    t = dt_pt * np.arange(1, n + 1)
    xs, ys, ths = unicycle_arc(x0, y0, th0, V[:, None], W[:, None], t[None, :])  # (S, n)

    # --- admissibility: every roll-out point keeps an exact clearance of radius + margin (or at
    # least what it has now); beyond the exact range the clearance score sees the bilinear value
    need = robot.radius_m + params.safety_margin_m
    cap = need + 0.1
    pts = np.stack([xs, ys], axis=-1)
    c = field.exact(pts, cap)  # (S, n): exact below cap, bilinear beyond
    cmin = c.min(axis=1)
    c_here = float(field.exact(np.array([x0, y0]), cap))
    floor = robot.radius_m + min(params.safety_margin_m, HARD_MARGIN_M)
    # keep radius + margin, or, on the margin already, do not get more than a grazing slack closer
    # than now (a row of cell centres makes the exact clearance ripple by a few mm along it);
    # never below the hard floor, which covers the motion between roll-out points. Already
    # inside the floor (an obstacle just appeared): do not get closer.
    need = max(floor, min(need, c_here) - _GRAZE_M) if c_here >= floor else max(robot.radius_m + 1e-6, c_here - 1e-6)
    bad = c < need
    mover_need = robot.radius_m + params.mover_margin_m
    if movers is not None and len(movers):
        c_mov = movers.clearance_m(pts, t)  # (S, n): each roll-out point against the discs at its time
        bad |= c_mov < mover_need
        c = np.minimum(c, c_mov)
        cmin = c.min(axis=1)
    any_bad = bad.any(axis=1)
    first_bad = np.where(any_bad, np.argmax(bad, axis=1), n)  # roll-out points before it are free
    if params.min_speed_mps == 0.0:
        # admissible if the robot can still stop, one period late, before the first bad point,
        # or within the roll-out when it is free: beyond its end nothing was checked (a robot
        # braking at 0.07 m/s^2 drove at 0.6 m/s into a wall it knew, seen too late)
        # braking along the arc holds its curvature k = omega / v, so the yaw rate falls at k times
        # the braking: no faster than max_yaw_accel_rps2 allows (a robot braking faster than
        # its yaw rate could fall curled into a wall)
        # (and within what the friction circle leaves: the centripetal part only falls as it brakes)
        decel = np.minimum(
            robot.tangential_accel_mps2(np.abs(V * W))[1],
            robot.max_yaw_accel_rps2 * np.abs(V) / np.maximum(np.abs(W), 1e-12),
        )
        # at rest nothing brakes (and no 0 / 0); outside the circle (refused below) no braking at all
        decel = np.where(V > 0, np.maximum(decel, 1e-12), 1.0)
        stop_m = V * dt + V * V / (2.0 * decel)
        ok = np.where(V > 0, stop_m <= V * first_bad * dt_pt, ~any_bad)
    else:  # it cannot stop: the whole roll-out must be free
        ok = ~any_bad
    ok &= np.abs(V * W) <= robot.bend_lateral_accel_mps2 + 1e-9  # the robot's lateral limit, v^2 k = v omega
    if robot.max_total_accel_mps2 is not None:  # the friction circle, over the change from (v0, w0)
        lateral = np.maximum(abs(v0 * w0), np.abs(V * W))
        ok &= np.hypot((V - v0) / dt, lateral) <= robot.max_total_accel_mps2 + 1e-9
    if k_max < math.inf:
        ok &= np.abs(W) <= np.abs(V) * k_max + 1e-9  # and its turning radius: |omega| <= |v| / r
    if params.min_speed_mps == 0.0 and movers is not None and len(movers) and ok.any():
        # last, on the samples every other test admits (outside the circle nothing brakes at all)
        ok[ok] = _brakes_clear_of_movers((x0, y0, th0), V[ok], W[ok], decel[ok], movers, mover_need, robot, params)
    n_ok = int(ok.sum())
    tx, ty = float(target_m[0]), float(target_m[1])

    if n_ok == 0:  # brake along the current arc; once stopped, turn towards the target (if it can)
        v_cmd = v_lo
        if v0 > 1e-9 and abs(w0) > 1e-12:
            # the yaw rate falls with the speed on the arc, but no faster than its limit allows:
            # brake that much less, so the curvature holds (braking harder than the yaw rate can
            # follow tightens the arc: a robot with a low yaw acceleration curled into a wall)
            decel = min(robot.tangential_accel_mps2(abs(v0 * w0))[1], robot.max_yaw_accel_rps2 * v0 / abs(w0))
            v_cmd = min(v0, max(v_lo, v0 - decel * dt))
        if v0 > 1e-9:
            w_cmd = float(np.clip(w0 * v_cmd / v0, w_lo, w_hi))
            if k_max < math.inf:  # the curvature first: a car's steering holds while it brakes
                w_cmd = float(np.clip(w_cmd, -v_cmd * k_max, v_cmd * k_max))
        elif k_max < math.inf:
            w_cmd = float(np.clip(0.0, w_lo, w_hi))
        else:
            err = float(wrap_angle(np.arctan2(ty - y0, tx - x0) - th0))
            w_cmd = float(np.clip(np.sign(err) * robot.max_yaw_rate_rps, w_lo, w_hi)) if abs(err) > 1e-3 else 0.0
            if not (w_lo <= w_cmd <= w_hi):
                w_cmd = float(np.clip(0.0, w_lo, w_hi))
        xs1, ys1, _ = unicycle_arc(x0, y0, th0, v_cmd, w_cmd, t)
        return DWAChoice(float(v_cmd), w_cmd, 0, V.size, float("nan"), np.stack([xs1, ys1], axis=-1))

    if track and k_pursuit >= 0 and ok[k_pursuit]:
        k = k_pursuit
        return DWAChoice(float(V[k]), float(W[k]), n_ok, V.size, float("nan"), pts[k].copy())
    if goal_m is not None:
        gd = np.hypot(xs - float(goal_m[0]), ys - float(goal_m[1])) <= goal_tolerance_m
        k_goal = np.where(gd.any(axis=1), np.argmax(gd, axis=1), n)
        hits = np.flatnonzero(ok & (k_goal < first_bad) & (V > 1e-9))
        if hits.size:  # the earliest arrival, the faster one among equals
            k = int(hits[np.lexsort((-V[hits], k_goal[hits]))[0]])
            return DWAChoice(float(V[k]), float(W[k]), n_ok, V.size, float("nan"), pts[k].copy())

    idx = np.flatnonzero(ok)
    last = np.maximum(first_bad[idx] - 1, 0)  # score a truncated roll-out at its last free point
    ex, ey, eth = xs[idx, last], ys[idx, last], ths[idx, last]
    reach = max(robot.max_speed_mps * params.horizon_s, 1e-9)
    path = np.asarray(path_m, dtype=float).reshape(-1, 2)
    if len(path) >= 2:
        # project every roll-out end on the path; aim at the point one look-ahead beyond it and
        # count progress as the arc length between the robot's and the end's projections
        s_path = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(path, axis=0).T))])
        d2 = (path[None, :, 0] - ex[:, None]) ** 2 + (path[None, :, 1] - ey[:, None]) ** 2
        nearest = np.argmin(d2, axis=1)
        d = np.sqrt(d2[np.arange(idx.size), nearest])
        s0 = s_path[int(np.argmin((path[:, 0] - x0) ** 2 + (path[:, 1] - y0) ** 2))]
        gained = s_path[nearest] - s0
        path_term = 1.0 - np.minimum(d, params.path_norm_m) / params.path_norm_m
        ahead = params.lookahead_at(v0, robot.max_speed_mps)
        k_aim = np.minimum(np.searchsorted(s_path, s_path[nearest] + ahead), len(path) - 1)
        aim_x, aim_y = path[k_aim, 0], path[k_aim, 1]
    else:  # no path to follow: approach the target
        gained = np.hypot(tx - x0, ty - y0) - np.hypot(tx - ex, ty - ey)
        path_term = np.zeros(idx.size)
        aim_x, aim_y = tx, ty
    bearing = np.arctan2(aim_y - ey, aim_x - ex)
    heading = 1.0 - np.abs(wrap_angle(bearing - eth)) / np.pi
    progress = 0.5 + 0.5 * np.clip(gained / reach, -1.0, 1.0)
    clear_free = np.where(any_bad[idx], robot.radius_m, cmin[idx])  # a roll-out that runs into the margin: 0
    clearance = np.clip(clear_free - robot.radius_m, 0.0, params.clearance_norm_m) / params.clearance_norm_m
    speed = V[idx] / robot.max_speed_mps
    score = (
        params.heading_gain * heading
        + params.progress_gain * progress
        + params.clearance_gain * clearance
        + params.speed_gain * speed
        + params.path_gain * path_term
    )
    best = int(np.argmax(score))
    k = idx[best]
    if V[idx].max() <= 1e-9 and v0 <= 1e-9 and k_max == math.inf:
        # only turning on the spot is admissible (the robot sits on its margin facing into it):
        # turn towards increasing clearance, along which driving becomes admissible again
        up = field.uphill((x0, y0))
        if up is not None:
            err = float(wrap_angle(np.arctan2(up[1], up[0]) - th0))
            w_cmd = float(np.clip(np.sign(err) * robot.max_yaw_rate_rps, w_lo, w_hi))
            cand = np.flatnonzero(ok & (np.abs(W - w_cmd) <= np.abs(W[idx] - w_cmd).min() + 1e-12))
            if abs(err) > 0.05 and len(cand):
                k = int(cand[0])
                return DWAChoice(float(V[k]), float(W[k]), n_ok, V.size, float("nan"), pts[k].copy())
    return DWAChoice(float(V[k]), float(W[k]), n_ok, V.size, float(score[best]), pts[k].copy())
