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

The whole acceleration, when the robot bounds it (``Robot.max_total_accel_mps2``, a friction
circle): a piece's speed never exceeds its cap, so its centripetal acceleration never exceeds
``cap^2 k_max``, and its acceleration and braking are kept within what the circle leaves there,
``sqrt(a_total^2 - (cap^2 k_max)^2)`` (:meth:`petropath.Robot.tangential_accel_mps2`); bends are
capped at :data:`petropath.robot.BEND_SHARE` of the circle so that this is never 0. This is exact
at the cap and conservative below it (a robot braking into a bend at less than its cap could brake
a little harder): the profile is the fastest *with these per-piece limits*, not the fastest the
circle allows, which has no closed form on an arc (``v dv/ds = sqrt(a^2 - v^4 k^2)``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from petropath.robot import Robot
from petropath.trajectory.curve import Arc, Clothoid, Curve, Line
from petropath.trajectory.profile import SpeedPlan, speed_plan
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
_WHOLE = np.array([0.0, 1.0])
_RAMP_CUTS = np.linspace(0.0, 1.0, _RAMP_PIECES + 1)


def time_curve(curve: Curve, robot: Robot, resolution_m: float, cost: np.ndarray | None = None) -> TimedCurve:
    """The fastest rest-to-rest profile along ``curve`` (cells) for ``robot``.

    ``cost`` is the map's cost layer (``[row, col]`` multipliers >= 1) or None. The parts are cut
    into pieces one by one; every piece's limits (see the module notes) are then computed at once.
    """
    parts = curve.parts
    res = resolution_m
    cuts, zones = [], []
    h, w = (0, 0) if cost is None else cost.shape
    for part in parts:
        if cost is None:
            t, zone = _WHOLE, np.array([math.inf])
        else:
            t, cells = _cuts(part, cost)
            zone = robot.max_speed_mps / cost[np.clip(cells[:, 1], 0, h - 1), np.clip(cells[:, 0], 0, w - 1)]
        if isinstance(part, Clothoid):  # one zone (its slowest cell), several curvature pieces
            t, zone = _RAMP_CUTS, np.full(_RAMP_PIECES, zone.min())
        cuts.append(t)
        zones.append(zone)
    n_parts = len(parts)
    if n_parts == 0:
        z = np.zeros(0)
        plan = speed_plan(z, z, np.zeros(1), np.zeros(1), z, z)
        return TimedCurve(curve, plan, np.zeros(0, np.int64), np.zeros((0, 2)))
    owner = np.repeat(np.arange(n_parts), [len(t) - 1 for t in cuts])
    u0 = np.concatenate([t[:-1] for t in cuts])
    u1 = np.concatenate([t[1:] for t in cuts])
    zone = np.concatenate(zones)
    # per part: length, curvature at both ends (linear in u on a ramp), sharpness, direction
    length = np.array([q.length for q in parts])
    ramp = np.array([isinstance(q, Clothoid) for q in parts])
    k0 = np.array([q.k0 if isinstance(q, Clothoid) else q.curvature for q in parts])
    k1 = np.array([q.k1 if isinstance(q, Clothoid) else q.curvature for q in parts])
    sharp = np.array([q.sharpness if isinstance(q, Clothoid) else 0.0 for q in parts])
    rev = np.array([curve.is_reverse(k) for k in range(n_parts)], bool)
    seg = (u1 - u0) * length[owner] * res
    keep = seg > 0.0
    owner, u0, u1, zone, seg = owner[keep], u0[keep], u1[keep], zone[keep], seg[keep]
    dk = (k1 - k0)[owner]
    k_m = np.maximum(np.abs(k0[owner] + dk * u0), np.abs(k0[owner] + dk * u1)) / res
    curved = k_m > 0.0
    k_safe = np.where(curved, k_m, 1.0)
    cap = np.where(
        curved,
        np.minimum(
            robot.max_speed_mps,
            np.minimum(np.sqrt(robot.bend_lateral_accel_mps2 / k_safe), robot.max_yaw_rate_rps / k_safe),
        ),
        robot.max_speed_mps,
    )  # Robot.curve_speed_mps, piece by piece
    half = 0.5 * robot.max_yaw_accel_rps2
    on_ramp = ramp[owner]
    sigma_m = np.where(on_ramp, sharp[owner], 1.0) / (res * res)
    cap = np.where(on_ramp, np.minimum(cap, np.sqrt(half / sigma_m)), cap)
    cap = np.where(rev[owner], np.minimum(cap, robot.max_reverse_speed_mps), cap)
    cap = np.minimum(cap, zone)
    # the piece's speed is at most its cap, so its centripetal acceleration at most cap^2 k_m
    acc, dec = robot.tangential_accel_mps2(cap * cap * k_m)
    acc = np.where(curved, np.minimum(acc, half / k_safe), acc)
    dec = np.where(curved, np.minimum(dec, half / k_safe), dec)
    # junctions: the robot stops where a part begins with a pivot or a change of direction
    stop = np.array([k > 0 and (curve.pivots_rad[k] != 0.0 or curve.is_cusp(k)) for k in range(n_parts)])
    pause = np.array([robot.pivot_time_s(curve.pivots_rad[k]) if k > 0 else 0.0 for k in range(n_parts)])
    p = len(seg)
    jcaps = np.full(p + 1, math.inf)
    pauses = np.zeros(p + 1)
    if p:
        new_part = owner[1:] != owner[:-1]
        nxt = owner[1:][new_part]
        jcaps[1:-1][new_part] = np.where(stop[nxt], 0.0, math.inf)
        pauses[1:-1][new_part] = pause[nxt]
        pauses[0] = pause[owner[0]]  # a pivot before a first part of no length
        if owner[-1] < n_parts - 1:  # ... or after the last part with length
            pauses[-1] = pause[n_parts - 1]
    jcaps[0] = jcaps[-1] = 0.0
    plan = speed_plan(seg, cap, jcaps, pauses, acc, dec)
    return TimedCurve(curve, plan, owner.astype(np.int64), np.column_stack([u0, u1]).reshape(-1, 2))


#: sample positions of one piece closer than this fraction of its length are one sample
_SAME_POINT = 1e-12


def _merge_close(piece: np.ndarray, cand: np.ndarray, breakpoint: np.ndarray, L: np.ndarray) -> tuple:
    """Candidate samples ``cand`` (distance along piece ``piece``), sorted, with the ones a rounding
    error apart (``_SAME_POINT`` of the piece's length) merged into one at the breakpoint of the
    profile among them, if any: the acceleration changes there.

    The tolerance was ``1e-9 * max(L, 1)``, which grows with the piece: on a 30 m line the
    acceleration's end 2e-8 m in was merged into the start, and the first interval's speeds
    integrated to 0.25 m for a 0.49 m chord."""
    order = np.lexsort((cand, piece))
    piece, cand, breakpoint = piece[order], cand[order], breakpoint[order]
    new = np.concatenate([[True], (piece[1:] != piece[:-1]) | (np.diff(cand) > _SAME_POINT * L[piece[1:]])])
    group = np.cumsum(new) - 1
    merged = cand[new]
    bp = np.flatnonzero(breakpoint)
    merged[group[bp]] = cand[bp]
    return piece[new], merged


def _distinct_times(t: np.ndarray) -> np.ndarray:
    """Which samples to keep so that the times strictly increase: of a run of samples not later
    than the one before, the last (the trajectory's first sample stays, its end too)."""
    keep = np.concatenate([np.diff(t) > 0.0, [True]])
    if len(t) > 2 and not keep[0]:  # the start at rest stays, the next one goes
        keep[0], keep[1] = True, False
    return keep


def sample(timed: TimedCurve, spacing_m: float, resolution_m: float) -> dict[str, np.ndarray]:
    """Samples along the timed curve, consecutive ones at most ``spacing_m`` apart along the curve.

    Returns cell-frame arrays ``xy`` (cells), ``heading`` (rad, cell frame: where the robot faces,
    against the direction of travel on a reversed part), ``curvature`` (1/cell, cell frame) and
    ``t_s``, ``speed_mps`` (negative in reverse). A pivot contributes two samples at the same
    point: arriving (old heading) and leaving (new heading) after the pause.

    Every piece gets ``ceil(L / spacing)`` even steps plus the points where its acceleration
    changes, all pieces at once (numpy); only the parts' geometry is evaluated part by part.
    """
    plan = timed.plan
    parts = timed.curve.parts
    n = len(plan.lengths_m)
    if n == 0:
        e = np.zeros(0)
        return {"xy": np.zeros((0, 2)), "heading": e, "curvature": e, "t_s": e, "speed_mps": e}
    L = plan.lengths_m
    va, vb, vp = plan.junction_speed_mps[:-1], plan.junction_speed_mps[1:], plan.peak_mps
    a, d = plan.accel_mps2, plan.decel_mps2
    s1 = np.minimum(np.maximum((vp * vp - va * va) / (2.0 * a), 0.0), L)  # SpeedPlan.breakpoints
    s2 = np.maximum(np.minimum(L - (vp * vp - vb * vb) / (2.0 * d), L), s1)
    m = np.maximum(1, np.ceil(L / spacing_m * (1 + 1e-9)).astype(np.int64))
    # candidates: the even steps k L / m (k = 0..m) and both breakpoints of every piece
    piece = np.concatenate([np.repeat(np.arange(n), m + 1), np.arange(n), np.arange(n)])
    k = np.arange(len(piece) - 2 * n) - np.repeat(np.cumsum(m + 1) - (m + 1), m + 1)
    even = k * (L / m)[piece[: len(k)]]
    even[np.cumsum(m + 1) - 1] = L  # as linspace: the last step is the length itself
    cand = np.concatenate([even, s1, s2])
    piece, cand = _merge_close(piece, cand, np.arange(len(cand)) >= len(even), L)
    end = np.concatenate([piece[1:] != piece[:-1], [True]])  # the last sample of each piece
    last_piece = np.concatenate([plan.pauses_s[1:-1] > 0.0, [True]])  # a stop after it: keep its end
    # a piece too short for two samples (a ramp of 1e-9 cells) keeps its start, unless its end is
    # kept: dropped, a cusp's rest before it was lost (the reverse run's end was dropped for the
    # next piece's start, and the robot seemed to change direction without stopping)
    single = end & np.concatenate([[True], piece[1:] != piece[:-1]]) & ~last_piece[piece]
    cand[end & ~single] = L[piece[end & ~single]]
    keep = ~end | last_piece[piece] | single  # otherwise the next piece starts there
    j, s = piece[keep], cand[keep]
    # speed and time at s along piece j (profile.speed_and_time_at, all pieces at once)
    aj, dj, Lj, vaj, vbj, vpj, s1j, s2j = a[j], d[j], L[j], va[j], vb[j], vp[j], s1[j], s2[j]
    t0 = plan.arrive_s[j] + plan.pauses_s[j]
    v_up = np.sqrt(vaj * vaj + 2.0 * aj * np.minimum(s, s1j))
    t_up = (v_up - vaj) / aj
    t_cruise = np.where((s > s1j) & (vpj > 0), (np.minimum(s, s2j) - s1j) / np.where(vpj > 0, vpj, 1.0), 0.0)
    v_dn = np.sqrt(np.maximum(vbj * vbj + 2.0 * dj * (Lj - np.maximum(s, s2j)), 0.0))
    t_dn = np.where(s > s2j, (vpj - v_dn) / dj, 0.0)
    v = np.where(s <= s1j, v_up, np.where(s <= s2j, vpj, v_dn))
    t = t0 + t_up + t_cruise + t_dn
    # two samples a rounding error apart can get the same time, or the second a time 1e-15 s
    # earlier (a speed formula rounded the other way): one sample, the second (the first at the start)
    one = _distinct_times(t)
    j, s, v, t, Lj = j[one], s[one], v[one], t[one], Lj[one]
    owner = timed.piece_part[j]
    u0, u1 = timed.piece_u[j, 0], timed.piece_u[j, 1]
    u = u0 + (u1 - u0) * s / Lj
    rev = np.array([timed.curve.is_reverse(q) for q in range(len(parts))], bool)
    xy = np.empty((len(s), 2))
    heading = np.empty(len(s))
    curvature = np.empty(len(s))
    bounds = np.flatnonzero(np.concatenate([[True], owner[1:] != owner[:-1], [True]]))
    for lo, hi in zip(bounds[:-1], bounds[1:], strict=True):  # the samples of one part
        q = int(owner[lo])
        part = parts[q]
        xy[lo:hi] = part.point_at(u[lo:hi])
        heading[lo:hi] = part.heading_at(u[lo:hi]) + (math.pi if rev[q] else 0.0)
        curvature[lo:hi] = part.curvature_at(u[lo:hi])
    return {"xy": xy, "heading": heading, "curvature": curvature, "t_s": t, "speed_mps": np.where(rev[owner], -v, v)}
