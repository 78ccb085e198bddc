"""The compiled loop of :func:`petropath.trajectory.hybrid_smooth.smooth`.

One call per route: from Python the loop made a few hundred calls into the kernels per route
(each checking the types of about twenty arguments), which took about as long as the curves
they tried. The rules are those of :mod:`petropath.trajectory.hybrid_smooth`; a piece is a row
``(kind, i, j)`` with its sweeps ``(psi1, psi2)``: kind :data:`PRIM` (primitive ``i``),
:data:`CSC` (a bend-line-bend from pose ``i`` to pose ``j``) or :data:`CONN` (the connector from
pose ``i`` to the goal, sweep ``psi1``), last.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from petropath.trajectory._hybrid_kernel import bend_ramp, bend_time, connector, csc

PRIM, CSC, CONN = 0, 1, 2
#: the ends tried after the whole leg, as steps from the piece's first pose
_REACH = (2, 4, 8, 16, 32)


@njit(cache=True, nogil=True)
def _speeds(direction, v_line, v_curve, v_reverse):
    """``(line speed, arc speed)`` driving forwards (+1) or backwards (-1), m/s."""
    if direction == -1:
        return min(v_line, v_reverse), min(v_curve, v_reverse)
    return v_line, v_curve


@njit(cache=True, nogil=True)
def _conn_time(radius, ramp_full, psi, length, direction, v_line, v_curve, v_reverse, yaw_half, res):
    """Seconds of a connector of sweep ``psi`` and ``length`` cells at the cost model's speeds."""
    vl, vc = _speeds(direction, v_line, v_curve, v_reverse)
    bend = radius * abs(psi) + bend_ramp(radius, ramp_full, psi)
    return bend_time(radius, ramp_full, psi, vc, yaw_half, res) + max(length - bend, 0.0) * res / vl


@njit(cache=True, nogil=True)
def smooth_pieces(
    blocked, edt, htab, need, step, radius, ramp_full, rxf, ryf, table, poses, dirs, cum, conn_psi, conn_dir,
    rest_length, gx, gy, v_line, v_curve, v_reverse, yaw_half, res,
):  # fmt: skip
    """The pieces of the smoothed route: ``(rows (k, 3) int64, sweeps (k, 2))``.

    ``poses`` ``(n + 1, 3)`` and ``dirs`` ``(n,)`` are the route's (``Route``), ``cum`` the
    cumulative primitive costs ``(n + 1,)``, seconds; ``rest_length`` the length (cells) of the
    route's own connector from the end pose."""
    n = dirs.shape[0]
    rows = np.empty((n + 1, 3), np.int64)
    sweeps = np.zeros((n + 1, 2))
    k = 0
    conn_i = n
    first = 0
    while first < n:  # one leg (a run of primitives in one direction) at a time
        d = dirs[first]
        end = first + 1
        while end < n and dirs[end] == d:
            end += 1
        stop = end
        if end == n and conn_dir == d:  # the last leg: start the connector as early as it pays
            rest = _conn_time(radius, ramp_full, conn_psi, rest_length, d, v_line, v_curve, v_reverse, yaw_half, res)
            for i in range(first, end):
                psi, length = connector(
                    blocked, edt, htab, need, step, radius, ramp_full, rxf, ryf, table,
                    poses[i, 0], poses[i, 1], poses[i, 2], gx, gy,
                )  # fmt: skip
                if length < np.inf and (
                    _conn_time(radius, ramp_full, psi, length, d, v_line, v_curve, v_reverse, yaw_half, res)
                    < cum[end] - cum[i] + rest - 1e-9
                ):
                    conn_i, conn_psi, stop = i, psi, i
                    break
        vl, vc = _speeds(d, v_line, v_curve, v_reverse)
        i = first
        while i < stop:
            f_j = -1
            f1 = f2 = 0.0
            for t in range(len(_REACH) + 1):
                j = stop if t == 0 else i + _REACH[t - 1]
                if t > 0 and j >= stop:
                    break
                if j < i + 2:
                    continue
                here = dirs[j] if j < n else conn_dir
                phb = poses[j, 2] if here == d else poses[j, 2] + math.pi  # heading of travel of this leg
                psi1, psi2, secs = csc(
                    blocked, edt, need, step, radius, ramp_full, rxf, ryf, table, poses[i, 0], poses[i, 1],
                    poses[i, 2], poses[j, 0], poses[j, 1], phb, vl, vc, yaw_half, res,
                )  # fmt: skip
                if secs < cum[j] - cum[i] - 1e-9:
                    f_j, f1, f2 = j, psi1, psi2
                    if j == stop:
                        break
                elif j != stop:
                    break
            if f_j < 0:
                rows[k, 0], rows[k, 1], rows[k, 2] = PRIM, i, -1
                i += 1
            else:
                rows[k, 0], rows[k, 1], rows[k, 2] = CSC, i, f_j
                sweeps[k, 0], sweeps[k, 1] = f1, f2
                i = f_j
            k += 1
        first = end
    rows[k, 0], rows[k, 1], rows[k, 2] = CONN, conn_i, -1
    sweeps[k, 0] = conn_psi
    return rows[: k + 1].copy(), sweeps[: k + 1].copy()
