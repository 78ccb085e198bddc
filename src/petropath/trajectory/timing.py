"""Time parametrisation: the fastest speed profile along a
:class:`~petropath.trajectory.curve.Curve`.

Every part is cut into pieces of constant cap (at most ``max_reverse_speed_mps`` on a part driven
backwards): a line allows ``max_speed_mps``, an arc of
curvature ``k`` allows :meth:`petropath.Robot.curve_speed_mps` (``v^2 k <= a_lat`` and ``v k <=
w_max``), a clothoid ramp the same at its largest curvature and ``v^2 sigma <= max_yaw_accel_rps2
/ 2`` for its sharpness ``sigma = dk/ds``; and with a cost layer each piece inside cell ``c`` also
allows at most ``max_speed_mps / cost[c]`` (lines and arcs are cut exactly where they cross cell
boundaries, :mod:`petropath.trajectory.zones`; a ramp, a few cells long, takes the slowest cell
its samples touch).

Yaw acceleration: the yaw rate is ``v k``, so its rate is ``dv/dt k + v^2 dk/ds``. The ramps keep
the second term within half of ``max_yaw_accel_rps2``; on every curved piece acceleration and
braking are limited to ``max_yaw_accel_rps2 / (2 k_max)`` so the first stays within the other
half. Lines and arcs meet ramps where the curvature is equal, so the yaw rate never jumps.

A pivot is a stop with a pause of :meth:`petropath.Robot.pivot_time_s`.
:func:`petropath.trajectory.profile.speed_plan` then gives the exact time-optimal rest-to-rest
profile, and :func:`sample` lays samples along it at most a given spacing apart, including every
point where the acceleration changes (so between two samples the acceleration is constant).

Not modelled: the combined lateral plus tangential acceleration (each is bounded on its own).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from petropath.robot import Robot
from petropath.trajectory.curve import Arc, Clothoid, Curve, Line
from petropath.trajectory.profile import SpeedPlan, speed_and_time_at, speed_plan
from petropath.trajectory.zones import arc_cuts, line_cuts

__all__ = ["TimedCurve", "time_curve", "sample"]


@dataclass(frozen=True, eq=False)
class TimedCurve:
    """A curve cut into pieces, with its speed plan.

    ``piece_part[j]`` is the part that piece ``j`` lies on and ``piece_u[j]`` its ``(u0, u1)``
    fraction of that part.
    """

    curve: Curve
    plan: SpeedPlan
    piece_part: np.ndarray
    piece_u: np.ndarray

    @property
    def total_time_s(self) -> float:
        return self.plan.total_time_s


#: a ramp's cells under a cost layer are found from points this far apart (cells)
_RAMP_CELL_STEP = 0.05


def _cuts(part: Line | Arc | Clothoid, cost: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cut fractions of a part and the cell of each piece (for a ramp: one piece, its slowest cell)."""
    if isinstance(part, Line):
        return line_cuts(np.asarray(part.a), np.asarray(part.b))
    if isinstance(part, Arc):
        return arc_cuts(np.asarray(part.centre), part.radius, part.phi0, part.sweep)
    h, w = cost.shape
    pts = part.point_at(np.linspace(0.0, 1.0, max(2, math.ceil(part.length / _RAMP_CELL_STEP) + 1)))
    cells = []
    for a, b in zip(pts[:-1], pts[1:], strict=True):
        cells.append(line_cuts(a, b)[1])
    c = np.concatenate(cells)
    c[:, 0] = np.clip(c[:, 0], 0, w - 1)
    c[:, 1] = np.clip(c[:, 1], 0, h - 1)
    worst = c[np.argmax(cost[c[:, 1], c[:, 0]])]
    return np.array([0.0, 1.0]), worst[None, :]


#: a ramp is timed as this many pieces, each capped at its own largest curvature
_RAMP_PIECES = 4


def _limits(
    part: Line | Arc | Clothoid, u0: float, u1: float, robot: Robot, resolution_m: float
) -> tuple[float, float, float]:
    """Speed cap (m/s), acceleration and braking limits (m/s^2) on the fractions ``[u0, u1]`` of
    a part (see the module notes)."""
    k_m = float(np.abs(part.curvature_at(np.array([u0, u1]))).max()) / resolution_m
    cap = robot.curve_speed_mps(k_m) if k_m > 0 else robot.max_speed_mps
    a, d = robot.max_accel_mps2, robot.max_decel_mps2
    half = 0.5 * robot.max_yaw_accel_rps2
    if isinstance(part, Clothoid):
        sigma_m = part.sharpness / (resolution_m * resolution_m)
        cap = min(cap, math.sqrt(half / sigma_m))
    if k_m > 0:
        a, d = min(a, half / k_m), min(d, half / k_m)
    return cap, a, d


def time_curve(curve: Curve, robot: Robot, resolution_m: float, cost: np.ndarray | None = None) -> TimedCurve:
    """The fastest rest-to-rest profile along ``curve`` (cells) for ``robot``.

    ``cost`` is the map's cost layer (``[row, col]`` multipliers >= 1) or None.
    """
    lengths, caps, jcaps, pauses, owner, us, acc, dec = [], [], [0.0], [0.0], [], [], [], []
    h, w = (0, 0) if cost is None else cost.shape
    for k, part in enumerate(curve.parts):
        if k > 0:
            piv = curve.pivots_rad[k]
            jcaps[-1] = 0.0 if piv != 0.0 or curve.is_cusp(k) else math.inf
            pauses[-1] = robot.pivot_time_s(piv)
        if cost is None:
            t = np.array([0.0, 1.0])
            zone = np.array([math.inf])
        else:
            t, cells = _cuts(part, cost)
            cx = np.clip(cells[:, 0], 0, w - 1)
            cy = np.clip(cells[:, 1], 0, h - 1)
            zone = robot.max_speed_mps / cost[cy, cx]
        if isinstance(part, Clothoid):  # one zone (its slowest cell), several curvature pieces
            t = np.linspace(0.0, 1.0, _RAMP_PIECES + 1)
            zone = np.full(_RAMP_PIECES, zone.min())
        seg = np.diff(t) * part.length * resolution_m
        for i in range(len(seg)):
            if seg[i] <= 0.0:
                continue
            cap, a_i, d_i = _limits(part, t[i], t[i + 1], robot, resolution_m)
            if curve.is_reverse(k):
                cap = min(cap, robot.max_reverse_speed_mps)
            lengths.append(seg[i])
            caps.append(min(cap, zone[i]))
            acc.append(a_i)
            dec.append(d_i)
            owner.append(k)
            us.append((t[i], t[i + 1]))
            jcaps.append(math.inf)
            pauses.append(0.0)
    jcaps[-1] = 0.0
    plan = speed_plan(
        np.array(lengths),
        np.array(caps),
        np.array(jcaps),
        np.array(pauses),
        np.array(acc),
        np.array(dec),
    )
    return TimedCurve(curve, plan, np.array(owner, np.int64), np.array(us, float).reshape(-1, 2))


def sample(timed: TimedCurve, spacing_m: float, resolution_m: float) -> dict[str, np.ndarray]:
    """Samples along the timed curve, consecutive ones at most ``spacing_m`` apart along the curve.

    Returns cell-frame arrays ``xy`` (cells), ``heading`` (rad, cell frame: where the robot faces,
    against the direction of travel on a reversed part), ``curvature`` (1/cell, cell frame) and
    ``t_s``, ``speed_mps`` (negative in reverse). A pivot contributes two samples at the same
    point: arriving (old heading) and leaving (new heading) after the pause.
    """
    plan = timed.plan
    parts = timed.curve.parts
    xs, hs, ks, ts, vs = [], [], [], [], []
    n = len(plan.lengths_m)
    us: list[np.ndarray] = []  # fractions along the current part, evaluated once per part

    def flush(k: int) -> None:
        if us:
            u = np.concatenate(us)
            xs.append(parts[k].point_at(u))
            hs.append(parts[k].heading_at(u) + (math.pi if timed.curve.is_reverse(k) else 0.0))
            ks.append(parts[k].curvature_at(u))
            us.clear()

    for j in range(n):
        L = float(plan.lengths_m[j])
        s1, s2 = plan.breakpoints(j)
        m = max(1, math.ceil(L / spacing_m * (1 + 1e-9)))
        # a breakpoint a rounding error away from another sample would be a second sample at the
        # same point, its time up to 1e-15 s earlier (found by benchmarks/trajectory_invariants.py)
        s = np.unique(np.concatenate([np.linspace(0.0, L, m + 1), [s1, s2]]))
        s = s[np.concatenate([[True], np.diff(s) > 1e-9 * max(L, 1.0)])]
        s[-1] = L
        last = j == n - 1 or plan.pauses_s[j + 1] > 0.0
        if not last:
            s = s[:-1]  # the next piece starts there
        v, t = speed_and_time_at(plan, j, s)
        u0, u1 = timed.piece_u[j]
        us.append(u0 + (u1 - u0) * s / L)
        ts.append(t)
        vs.append(-v if timed.curve.is_reverse(int(timed.piece_part[j])) else v)
        if j == n - 1 or timed.piece_part[j + 1] != timed.piece_part[j]:
            flush(int(timed.piece_part[j]))
    if not xs:
        e = np.zeros(0)
        return {"xy": np.zeros((0, 2)), "heading": e, "curvature": e, "t_s": e, "speed_mps": e}
    return {
        "xy": np.concatenate(xs),
        "heading": np.concatenate(hs),
        "curvature": np.concatenate(ks),
        "t_s": np.concatenate(ts),
        "speed_mps": np.concatenate(vs),
    }
