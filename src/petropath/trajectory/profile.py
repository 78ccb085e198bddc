"""The time-optimal speed profile along a path made of pieces with constant speed caps.

A path is cut into *pieces* (a straight segment, a circular arc, or the part of either inside one
cost-layer cell), each with a constant speed cap (the robot's top speed, its curve speed
``min(sqrt(a_lat / k), w_max / k)`` on an arc, the speed zone of a cost cell). Pieces meet at
*junctions*; a junction may force a stop (a vertex the robot pivots on, and the two ends) and add
a pause there (the pivot time).

For piecewise-constant caps the fastest profile under ``|dv/dt| <= a`` (speeding up) and ``d``
(braking), each constant on a piece too (a curved piece may allow less, so that the yaw
acceleration ``dv/dt k`` stays bounded there), is classic and exact: a forward pass bounds each
junction speed by what acceleration allows from the previous one, a backward pass by what braking
allows to the next one, and each piece is then the bang-cruise-bang trapezoid (or triangle)
between its junction speeds, capped by its own limit. Every instant of the profile is inside the
limits, and no feasible profile is faster. Used by :func:`petropath.motion.travel_time_s`
(polylines) and by the trajectories.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

__all__ = ["SpeedPlan", "speed_plan", "speed_and_time_at"]


@njit(cache=True, nogil=True)
def _passes(lengths, caps, junction_caps, pauses, a, d):
    """Junction speeds, per-piece peak speeds and the arrival time at each junction."""
    p = lengths.shape[0]
    v = np.empty(p + 1)
    for j in range(p + 1):
        c = junction_caps[j]
        if j > 0 and caps[j - 1] < c:
            c = caps[j - 1]
        if j < p and caps[j] < c:
            c = caps[j]
        v[j] = c
    v[0] = 0.0
    v[p] = 0.0
    for j in range(1, p + 1):  # forward: what acceleration allows
        lim = math.sqrt(v[j - 1] * v[j - 1] + 2.0 * a[j - 1] * lengths[j - 1])
        if lim < v[j]:
            v[j] = lim
    for j in range(p - 1, -1, -1):  # backward: what braking allows
        lim = math.sqrt(v[j + 1] * v[j + 1] + 2.0 * d[j] * lengths[j])
        if lim < v[j]:
            v[j] = lim
    peak = np.empty(p)
    t_arrive = np.empty(p + 1)
    t = 0.0
    for j in range(p):
        t_arrive[j] = t
        t += pauses[j]
        L, va, vb, aj, dj = lengths[j], v[j], v[j + 1], a[j], d[j]
        vp = math.sqrt(max((2.0 * aj * dj * L + dj * va * va + aj * vb * vb) / (aj + dj), 0.0))
        vp = min(vp, caps[j])
        vp = max(vp, va, vb)  # rounding guard: the passes make (va, vb) feasible
        peak[j] = vp
        s_acc = (vp * vp - va * va) / (2.0 * aj)
        s_dec = (vp * vp - vb * vb) / (2.0 * dj)
        cruise = max(L - s_acc - s_dec, 0.0)
        t += (vp - va) / aj + (vp - vb) / dj + (cruise / vp if cruise > 0.0 else 0.0)
    t_arrive[p] = t
    return v, peak, t_arrive


@dataclass(frozen=True, eq=False)
class SpeedPlan:
    """The fastest profile over a sequence of pieces (see the module notes).

    Attributes
    ----------
    lengths_m, caps_mps : ndarray, shape (P,)
        Piece lengths (m) and speed caps (m/s).
    junction_speed_mps : ndarray, shape (P + 1,)
        Speed at each junction, m/s (0 at the ends and at stops).
    peak_mps : ndarray, shape (P,)
        Highest speed reached on each piece, m/s.
    pauses_s : ndarray, shape (P + 1,)
        Time spent at rest at each junction (pivots), s.
    arrive_s : ndarray, shape (P + 1,)
        Time the robot reaches each junction, s (it leaves after the pause).
    accel_mps2, decel_mps2 : ndarray, shape (P,)
        The acceleration and braking limits of each piece, m/s^2.
    """

    lengths_m: np.ndarray
    caps_mps: np.ndarray
    junction_speed_mps: np.ndarray
    peak_mps: np.ndarray
    pauses_s: np.ndarray
    arrive_s: np.ndarray
    accel_mps2: np.ndarray
    decel_mps2: np.ndarray

    @property
    def total_time_s(self) -> float:
        """Rest-to-rest time including the pauses, s (the last pause is counted too)."""
        return float(self.arrive_s[-1] + self.pauses_s[-1])

    def breakpoints(self, j: int) -> tuple[float, float]:
        """Where piece ``j`` stops accelerating and starts braking, metres from its start."""
        L, va, vb, vp = self.lengths_m[j], self.junction_speed_mps[j], self.junction_speed_mps[j + 1], self.peak_mps[j]
        s1 = min(max((vp * vp - va * va) / (2.0 * self.accel_mps2[j]), 0.0), L)
        s2 = max(min(L - (vp * vp - vb * vb) / (2.0 * self.decel_mps2[j]), L), s1)
        return float(s1), float(s2)


def speed_plan(
    lengths_m: np.ndarray,
    caps_mps: np.ndarray,
    junction_caps_mps: np.ndarray,
    pauses_s: np.ndarray,
    accel_mps2: float | np.ndarray,
    decel_mps2: float | np.ndarray,
) -> SpeedPlan:
    """The fastest rest-to-rest profile over pieces of constant cap.

    Parameters
    ----------
    lengths_m : ndarray, shape (P,)
        Piece lengths, metres, > 0.
    caps_mps : ndarray, shape (P,)
        Speed cap on each piece, m/s, > 0.
    junction_caps_mps : ndarray, shape (P + 1,)
        Extra cap at each junction, m/s (``inf`` for none, 0 for a stop); the ends are stops.
    pauses_s : ndarray, shape (P + 1,)
        Time at rest at each junction, s (only meaningful where the junction cap is 0).
    accel_mps2, decel_mps2 : float or ndarray, shape (P,)
        Largest acceleration and braking, m/s^2 (> 0), for every piece or one per piece.
    """
    lengths = np.ascontiguousarray(lengths_m, dtype=np.float64)
    caps = np.ascontiguousarray(caps_mps, dtype=np.float64)
    jc = np.ascontiguousarray(junction_caps_mps, dtype=np.float64)
    pauses = np.ascontiguousarray(pauses_s, dtype=np.float64)
    a = np.ascontiguousarray(np.broadcast_to(np.asarray(accel_mps2, dtype=np.float64), lengths.shape))
    d = np.ascontiguousarray(np.broadcast_to(np.asarray(decel_mps2, dtype=np.float64), lengths.shape))
    v, peak, arrive = _passes(lengths, caps, jc, pauses, a, d)
    return SpeedPlan(lengths, caps, v, peak, pauses, arrive, a, d)


def speed_and_time_at(plan: SpeedPlan, j: int, s_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Speed (m/s) and time (s) at distances ``s_m`` (from the piece's start) along piece ``j``.

    The time counts from the start of the whole profile and includes the pause at the piece's
    first junction.
    """
    s = np.clip(np.asarray(s_m, dtype=float), 0.0, plan.lengths_m[j])
    a, d = plan.accel_mps2[j], plan.decel_mps2[j]
    L, va, vb, vp = plan.lengths_m[j], plan.junction_speed_mps[j], plan.junction_speed_mps[j + 1], plan.peak_mps[j]
    s1, s2 = plan.breakpoints(j)
    t0 = plan.arrive_s[j] + plan.pauses_s[j]
    v_up = np.sqrt(va * va + 2.0 * a * np.minimum(s, s1))
    t_up = (v_up - va) / a
    t_cruise = np.where(s > s1, (np.minimum(s, s2) - s1) / vp if vp > 0 else 0.0, 0.0)
    v_dn = np.sqrt(np.maximum(vb * vb + 2.0 * d * (L - np.maximum(s, s2)), 0.0))
    t_dn = np.where(s > s2, (vp - v_dn) / d, 0.0)
    v = np.where(s <= s1, v_up, np.where(s <= s2, vp, v_dn))
    return v, t0 + t_up + t_cruise + t_dn
