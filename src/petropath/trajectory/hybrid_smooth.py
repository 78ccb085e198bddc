"""Smoothing a Hybrid A* route: runs of primitives replaced by quicker bend-line-bend curves.

A route from :mod:`petropath.trajectory.hybrid` is a chain of motion primitives whose headings
are multiples of the heading bin, so where the best course lies between two bins it zig-zags.
Within each run driven in one direction (a *leg*, between changes of direction), :func:`smooth`

1. on the last leg, starts the connector to the goal (bend, then a straight line to it) from the
   earliest pose where one is clear and quicker than the rest of the route;
2. replaces primitives ``i .. j`` by the quickest clear bend-line-bend between poses ``i`` and
   ``j`` (two bends of the primitives' shape, so the curvature stays continuous and the headings
   at both ends are kept) when that is quicker, trying the whole leg first and then ``j = i + 2,
   i + 4, ...`` while the curves stay clear and quicker.

Every curve is checked at the search's samples and margin (``_hybrid_kernel.clear_point``), and
times use the search's cost model (cruise speed on each part), so a replacement never makes the
route slower by that model. The assembled curve is checked exactly by the caller.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from petropath.trajectory import _hybrid_kernel as hk
from petropath.trajectory import _smooth_kernel as sk
from petropath.trajectory.curve import Arc, Clothoid, Line
from petropath.trajectory.rounding import _bend, _tangent

__all__ = ["Geometry", "Route", "smooth", "assemble", "moved", "bend_parts", "tangent_line", "DEGENERATE_LINE_M"]


@dataclass(frozen=True, eq=False)
class Geometry:
    """What the curves of a search share: the map, the clearance samples, the bends' shape
    (cells) and the speeds of the cost model (m/s)."""

    blocked: np.ndarray
    edt: np.ndarray
    need: float
    step: float
    radius: float
    ramp_full: float
    v_line: float
    v_curve: float
    v_reverse: float
    yaw_half: float
    res: float
    htab: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))  # the search's heuristic table

    @property
    def ramp_end(self) -> tuple[float, float]:
        return hk._ramp_end(self.radius, self.ramp_full)


@dataclass(frozen=True, eq=False)
class Route:
    """A search's answer: ``poses[k] = (x, y, heading of travel of primitive k)`` for each of the
    ``n`` primitives plus the end pose (its heading that of the connector), the primitives'
    directions (+1 / -1), ids and costs (s), and the connector's sweep and direction."""

    poses: np.ndarray
    dirs: np.ndarray
    prims: np.ndarray
    costs: np.ndarray
    conn_psi: float
    conn_dir: int


def smooth(geo: Geometry, route: Route, goal: tuple[float, float], table: tuple) -> list[tuple]:
    """The route as pieces: ``("prim", k)``, ``("csc", i, j, psi1, psi2)`` (from pose ``i`` to
    pose ``j``) and, last, ``("conn", i, psi)`` (from pose ``i`` to the goal); the loop is
    compiled (:func:`petropath.trajectory._smooth_kernel.smooth_pieces`)."""
    gx, gy = goal
    rxf, ryf = geo.ramp_end
    poses = np.ascontiguousarray(route.poses, float)
    cum = np.concatenate([[0.0], np.cumsum(route.costs)])
    x, y, ph = poses[-1]
    rest = _conn_length(geo, x, y, ph, route.conn_psi, gx, gy)
    rows, sweeps = sk.smooth_pieces(
        geo.blocked, geo.edt, geo.htab, geo.need, geo.step, geo.radius, geo.ramp_full, rxf, ryf, table, poses,
        np.ascontiguousarray(route.dirs, np.int64), cum, float(route.conn_psi), int(route.conn_dir), rest,
        float(gx), float(gy), geo.v_line, geo.v_curve, geo.v_reverse, geo.yaw_half, geo.res,
    )  # fmt: skip
    pieces: list[tuple] = []
    for (kind, i, j), (psi1, psi2) in zip(rows.tolist(), sweeps.tolist(), strict=True):
        if kind == sk.PRIM:
            pieces.append(("prim", i))
        elif kind == sk.CSC:
            pieces.append(("csc", i, j, psi1, psi2))
        else:
            pieces.append(("conn", i, psi1))
    return pieces


def _conn_length(geo: Geometry, x: float, y: float, ph: float, psi: float, gx: float, gy: float) -> float:
    bx, by, blen = hk.bend_end(geo.radius, geo.ramp_full, psi)
    c, s = math.cos(ph), math.sin(ph)
    ex, ey = x + c * bx - s * by, y + s * bx + c * by
    return blen + math.hypot(gx - ex, gy - ey)


def moved(part: Line | Arc | Clothoid, x: float, y: float, th: float) -> Line | Arc | Clothoid:
    """``part`` (drawn from the origin heading +x) rotated by ``th`` and moved to ``(x, y)``."""
    c, s = math.cos(th), math.sin(th)

    def at(p: tuple[float, float]) -> tuple[float, float]:
        return (x + c * p[0] - s * p[1], y + s * p[0] + c * p[1])

    if isinstance(part, Line):
        return Line(at(part.a), at(part.b), None if part.heading is None else part.heading + th)
    if isinstance(part, Arc):
        return Arc(at(part.centre), part.radius, part.phi0 + th, part.sweep)
    return Clothoid(at(part.start), part.heading0 + th, part.k0, part.k1, part.length_cells)


#: a straight between two bends shorter than this (metres) takes their tangent as its heading
DEGENERATE_LINE_M = 1e-6


def tangent_line(a: tuple | np.ndarray, b: tuple | np.ndarray, tangent: float, short_cells: float) -> Line:
    """The line ``a -> b`` leaving a bend whose end heading is ``tangent``; shorter than
    ``short_cells`` it is driven along ``tangent``: the bends are placed to within a root
    finder's tolerance (about 1e-9 cells), so the direction from ``a`` to a ``b`` 1e-8 cells away
    was 0.08 rad off its neighbours' for 7 us (a heading spike)."""
    a, b = (float(a[0]), float(a[1])), (float(b[0]), float(b[1]))
    short = math.hypot(b[0] - a[0], b[1] - a[1]) < short_cells
    return Line(a, b, tangent if short else None)


def bend_parts(radius: float, ramp_full: float, psi: float) -> list:
    """A bend of sweep ``psi`` from the origin heading +x (ramp, arc, ramp)."""
    ramp = hk.bend_ramp(radius, ramp_full, psi)
    t = _tangent(radius, ramp, psi)
    return _bend(np.array([t, 0.0]), np.array([1.0, 0.0]), psi, radius, ramp, t)


def assemble(geo: Geometry, route: Route, pieces: list[tuple], goal: tuple[float, float], shapes: list) -> tuple:
    """The curve parts of ``pieces`` and whether each is driven backwards (``shapes[m]``:
    primitive ``m``'s parts from the origin heading +x)."""
    parts: list = []
    rev: list[bool] = []
    poses = route.poses

    def leg_dir(i: int) -> int:
        return int(route.dirs[i]) if i < len(route.dirs) else route.conn_dir

    def bend_at(x: float, y: float, ph: float, psi: float) -> tuple[list, np.ndarray]:
        if abs(psi) <= 1e-12:
            return [], np.array([x, y])
        qs = [moved(q, x, y, ph) for q in bend_parts(geo.radius, geo.ramp_full, psi)]
        return qs, qs[-1].point_at(np.array([1.0]))[0]

    def straight(a: tuple | np.ndarray, b: tuple | np.ndarray, tangent: float) -> Line:
        return tangent_line(a, b, tangent, DEGENERATE_LINE_M / geo.res)

    for piece in pieces:
        kind, i = piece[0], piece[1]
        x, y, ph = poses[i]
        back = leg_dir(i) == -1 if kind != "conn" else route.conn_dir == -1
        if kind == "prim":
            new = [moved(q, x, y, ph) for q in shapes[int(route.prims[i])]]
        elif kind == "csc":
            j, psi1, psi2 = piece[2], piece[3], piece[4]
            first, e1 = bend_at(x, y, ph, psi1)
            bx, by, _ = hk.bend_end(geo.radius, geo.ramp_full, psi2)
            h = ph + psi1
            c, s = math.cos(h), math.sin(h)
            s2 = poses[j][:2] - np.array([c * bx - s * by, s * bx + c * by])
            second, _ = bend_at(s2[0], s2[1], h, psi2)
            new = [*first, straight(e1, s2, h), *second]
        else:  # the connector, from the end pose or an earlier one of its leg
            bend, e = bend_at(x, y, ph, piece[2])
            new = [*bend, straight(e, goal, ph + piece[2])]
        parts += new
        rev += [back] * len(new)
    return parts, rev
