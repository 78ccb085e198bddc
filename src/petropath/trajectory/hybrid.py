"""Routes with reversing for a robot that cannot pivot (``min_turn_radius_m > 0``): Hybrid A*.

Where a corner of the planned path is too tight for a bend of the robot's smallest radius, the
robot cannot take it by rounding, and a robot that cannot pivot needs another manoeuvre: drive
past, back up, go on (a three-point turn), or another way round. :func:`hybrid_curve` searches
for such a route over poses ``(x, y, heading)`` (:mod:`petropath.trajectory._hybrid_kernel`),
with motion primitives forwards and in reverse:

* a straight step of ``step_cells``;
* a bend to either side of the smallest radius ``min_turn_radius_m``, shaped like the corner
  bends of :mod:`petropath.trajectory.rounding` (clothoid ramp, arc, ramp), so every primitive
  starts and ends straight and the curvature (hence the yaw rate) stays continuous along the
  route; its sweep is the smallest multiple of the heading bin that moves at least a step.

Each primitive's cost is its time at the speed its curvature allows, times ``reverse_cost``
backwards, plus the time a stop costs at every change of direction; the heuristic is the
8-connected distance to the goal over the cells the robot fits in, at top speed, times
``heuristic_weight`` (weighted A*). The goal is
reached exactly by a connector (a bend of any sweep and a straight line). The route found keeps
``clearance_cells`` from every blocked centre at samples ``sample_cells`` apart with half that
spacing to spare, and is then checked exactly (:func:`~petropath.trajectory.rounding.parts_clearance`).

Like every Hybrid A*, this is not optimal (states are merged per cell and heading bin, and the
start's heading is free, as elsewhere in :mod:`petropath.trajectory`); it finds a drivable route
where corner rounding cannot, and the time-parametrisation then times it exactly.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from petropath._validate import check_flag, check_number, refuse_unknown_fields
from petropath.errors import InvalidParameter
from petropath.robot import Robot
from petropath.trajectory import _hybrid_kernel as hk
from petropath.trajectory.curve import Curve, Line
from petropath.trajectory.hybrid_smooth import Geometry, Route, assemble, bend_parts, smooth
from petropath.trajectory.rounding import parts_clearance, ramp_length_cells
from petropath.trajectory.timing import time_curve

__all__ = ["HybridParams", "hybrid_curve", "reversing_route", "obstacle_edt", "LADDER"]


@refuse_unknown_fields()
@dataclass(frozen=True)
class HybridParams:
    """Options of the Hybrid A* search (sizes in cells).

    Attributes
    ----------
    headings : int
        Heading bins (even, 8-128). Default 24 (15 degrees): on two sets of 20 plant routes of 50 m
        with fixed start headings it gave 0.3 % and 0.8 % less travel time in total than 32
        bins, 9,196 and 5,984 median expansions against 15,000 and 8,844, and a slowest search of
        0.57 and 0.47 s against 1.05 and 1.60 s (16 bins: one search took 23 s).
    step_cells : float
        Shortest primitive, cells, in [1, 20] (a primitive must leave its cell). Default 1.5.
    sample_cells : float
        Spacing of the clearance samples, cells, in [0.01, 0.5]. Default 0.2.
    reverse_cost : float
        Preference factor on the time of driving backwards, in [1, 100] (the time itself is
        physical: ``max_reverse_speed_mps``). Default 2.0, as Nav2 Smac's reverse penalty; it
        must exceed the heuristic's weight, or the weighted search takes backing up as progress
        (at weight 1.6 and factor 1.5 a robot facing away from its goal reversed all 31 m).
    conn_every : int
        Expansions between two connector attempts while far from the goal. Default 8.
    heuristic_weight : float
        Weight of the heuristic, in [1, 10] (weighted A*: fewer expansions, longer routes). Default
        1.0: on 20 plant routes of 50 m with fixed start headings the median search took 18.5 ms
        at 0.4 m radius and 7.5 ms at 0.8 m; 1.02 took 8.4 and 2.1 ms for 0.73 % and 0.34 % more
        travel time in total, 1.05 took 3.0 and 1.5 ms for 0.98 % and 0.52 % (an earlier session:
        1.3, 1.6 and 2.0 gave 5.2 %, 8.1 % and 10.1 % more).
    max_expansions : int
        Search budget. Default 400,000.
    time_limit_s : float
        Wall-clock budget of the search, seconds, in [0, 3600] (0: none). Default 10 s: an
        expansion's work grows with the turning radius in cells (a 100 m radius on 0.1 m cells
        spent a minute in 400,000 expansions); a route found by then is kept.
    smooth : bool
        Replace runs of primitives by quicker bend-line-bend curves
        (:mod:`petropath.trajectory.hybrid_smooth`). Default True.
    """

    headings: int = 24
    step_cells: float = 1.5
    sample_cells: float = 0.2
    reverse_cost: float = 2.0
    conn_every: int = 8
    heuristic_weight: float = 1.0
    max_expansions: int = 400_000
    time_limit_s: float = 10.0
    smooth: bool = True

    def __post_init__(self) -> None:
        for name, lo, hi, integer in (
            ("headings", 8, 128, True),
            ("step_cells", 1.0, 20.0, False),
            ("sample_cells", 0.01, 0.5, False),
            ("reverse_cost", 1.0, 100.0, False),
            ("conn_every", 1, 10_000, True),
            ("heuristic_weight", 1.0, 10.0, False),
            ("max_expansions", 1, 100_000_000, True),
            ("time_limit_s", 0.0, 3600.0, False),
        ):
            object.__setattr__(self, name, check_number(name, getattr(self, name), lo=lo, hi=hi, integer=integer))
        object.__setattr__(self, "smooth", check_flag("smooth", self.smooth))
        if self.headings % 2:
            raise InvalidParameter(f"headings must be even (reversing turns the heading by half), got {self.headings}")


def _samples(parts: list, spacing: float) -> np.ndarray:
    """Points along ``parts`` at most ``spacing`` apart, without the start, with the end."""
    out = []
    for p in parts:
        n = max(1, math.ceil(p.length / spacing))
        out.append(p.point_at(np.arange(1, n + 1) / n))
    return np.concatenate(out)


@dataclass(frozen=True, eq=False)
class _Primitives:
    shapes: list  # parts of each primitive, from the origin heading +x
    turns: np.ndarray  # heading change, bins
    costs: np.ndarray  # (2, M) seconds, forwards and backwards
    samples: np.ndarray  # (nb, M, S, 2) offsets per travel bin
    n_samples: np.ndarray
    ends: np.ndarray  # (nb, M, 2)


def _primitives(robot: Robot, res: float, radius: float, ramp_full: float, p: HybridParams, th0: float) -> _Primitives:
    nb = p.headings
    dth = 2.0 * math.pi / nb
    m = 1
    while hk.bend_end(radius, ramp_full, m * dth)[2] < p.step_cells and m < nb // 4:
        m += 1
    shapes = [[Line((0.0, 0.0), (p.step_cells, 0.0))], bend_parts(radius, ramp_full, m * dth),
              bend_parts(radius, ramp_full, -m * dth)]  # fmt: skip
    turns = np.array([0, m, -m], np.int64)
    v_max = robot.max_speed_mps
    k_m = 1.0 / (radius * res)
    ramp_m = hk.bend_ramp(radius, ramp_full, m * dth) * res
    v_bend = robot.curve_speed_mps(k_m)
    if ramp_m > 0:  # the ramp's sharpness caps the speed too (see trajectory.timing)
        v_bend = min(v_bend, math.sqrt(0.5 * robot.max_yaw_accel_rps2 * ramp_m / k_m))
    lengths = [sum(q.length for q in sh) for sh in shapes]
    speeds = np.array([v_max, v_bend, v_bend])
    # seconds at cruise speed, forwards and backwards
    costs = np.array(lengths) * res / np.stack([speeds, np.minimum(speeds, robot.max_reverse_speed_mps)])
    local = [_samples(sh, p.sample_cells) for sh in shapes]
    n_s = np.array([len(q) for q in local], np.int64)
    samples = np.zeros((nb, 3, int(n_s.max()), 2))
    ends = np.zeros((nb, 3, 2))
    for b in range(nb):
        c, s = math.cos(th0 + b * dth), math.sin(th0 + b * dth)
        rot = np.array([[c, -s], [s, c]])
        for j, q in enumerate(local):
            samples[b, j, : len(q)] = q @ rot.T
            ends[b, j] = samples[b, j, len(q) - 1]
    return _Primitives(shapes, turns, costs, samples, n_s, ends)


def obstacle_edt(blocked: np.ndarray) -> np.ndarray:
    """Distance (cells) from every cell centre to the nearest blocked centre (``inf`` on a map
    without obstacles; the map's edge is not an obstacle): the search's clearance bound, worth
    keeping with a map (``GridMap.derived``)."""
    blocked = np.asarray(blocked, bool)
    return ndimage.distance_transform_edt(~blocked) if blocked.any() else np.full(blocked.shape, np.inf)


def hybrid_curve(
    blocked: np.ndarray,
    start: np.ndarray,
    goal: np.ndarray,
    robot: Robot,
    resolution_m: float,
    clearance_cells: float,
    params: HybridParams | None = None,
    start_heading: float | None = None,
    cost: np.ndarray | None = None,
    edt: np.ndarray | None = None,
) -> tuple[Curve | None, str]:
    """A route from ``start`` to ``goal`` (cells; the goal's heading free, the start's
    ``start_heading``, cell frame radians, or free when None) for a robot that cannot pivot,
    with reversing where it needs to: ``(curve, sentence)``, or ``(None, why not)``.

    Every point of the curve keeps at least ``clearance_cells`` from every blocked centre, every
    bend has radius ``>= min_turn_radius_m`` and the curvature is continuous; the robot stops at
    each change of direction (:attr:`Curve.cusps`). With ``smooth``, the smoothed route is kept
    unless its time-optimal profile (speed zones of ``cost``, if given) is slower than the raw one's.
    ``edt`` is :func:`obstacle_edt` of ``blocked`` when the caller keeps one.
    """
    curve, note, _ = _hybrid(
        blocked, start, goal, robot, resolution_m, clearance_cells, params, start_heading, cost, edt
    )
    return curve, note


#: the lattices :func:`reversing_route` tries in turn while a search runs out of states without a
#: route: Hybrid A* keeps one state per cell and heading bin, so a finer lattice finds routes a
#: coarser one misses (of 40 refusals by the default in the scenes of
#: ``benchmarks/trajectory_invariants.py``, 48 bins with 1-cell steps found 23, 72 bins with
#: 0.1-cell samples 26, one or the other 29, each within 0.03 s but one of 0.72 s)
LADDER = (
    HybridParams(),
    HybridParams(headings=48, step_cells=1.0),
    HybridParams(headings=72, step_cells=1.0, sample_cells=0.1),
)


def reversing_route(
    blocked: np.ndarray,
    start: np.ndarray,
    goal: np.ndarray,
    robot: Robot,
    resolution_m: float,
    clearances_cells: tuple[float, ...],
    start_heading: float | None = None,
    cost: np.ndarray | None = None,
    edt: np.ndarray | None = None,
    time_limit_s: float = LADDER[0].time_limit_s,
) -> tuple[Curve | None, str]:
    """:func:`hybrid_curve` with each clearance in turn (the robot's safety band first), each
    with the lattices of :data:`LADDER` while a search runs out of states; not after one spends
    its expansion budget (a finer lattice would not finish either). All the searches share
    ``time_limit_s`` (seconds, 0: none)."""
    note = "no clearance to try"
    edt = obstacle_edt(blocked) if edt is None else edt
    deadline = time.perf_counter() + time_limit_s if time_limit_s > 0 else math.inf
    for clearance in clearances_cells:
        for params in LADDER:
            left = deadline - time.perf_counter()
            if left <= 0:
                return None, f"{note}; the {time_limit_s:g} s time limit of the Hybrid A* searches is spent"
            if math.isfinite(left):
                params = dataclasses.replace(params, time_limit_s=left)
            curve, note, exhausted = _hybrid(
                blocked, start, goal, robot, resolution_m, clearance, params, start_heading, cost, edt
            )
            if curve is not None:
                return curve, note
            if not exhausted:
                break
    return None, note


def _hybrid(
    blocked: np.ndarray,
    start: np.ndarray,
    goal: np.ndarray,
    robot: Robot,
    resolution_m: float,
    clearance_cells: float,
    params: HybridParams | None,
    start_heading: float | None,
    cost: np.ndarray | None,
    edt: np.ndarray | None = None,
) -> tuple[Curve | None, str, bool]:
    """:func:`hybrid_curve`, and whether the search ran out of states (no route on this lattice)."""
    p = params or HybridParams()
    if robot.min_turn_radius_m <= 0:
        raise InvalidParameter("hybrid_curve is for robots that cannot pivot (min_turn_radius_m > 0)")
    res = resolution_m
    radius = robot.min_turn_radius_m / res
    ramp_full = ramp_length_cells(radius, math.pi, robot, res)
    th0 = 0.0 if start_heading is None else float(start_heading)
    prim = _primitives(robot, res, radius, ramp_full, p, th0)
    blocked = np.ascontiguousarray(blocked, bool)
    edt = obstacle_edt(blocked) if edt is None else edt
    margin = 0.5 * p.sample_cells
    need = clearance_cells + margin
    sx, sy = float(start[0]), float(start[1])
    gx, gy = float(goal[0]), float(goal[1])
    safe = edt >= clearance_cells - math.sqrt(0.5)
    htab = hk.distance_table(safe, int(round(gx)), int(round(gy)))
    v_max = robot.max_speed_mps
    accel, decel = robot.tangential_accel_mps2()
    cusp_s = v_max / (2 * accel) + v_max / (2 * decel)
    conn_radius = 2.0 * (radius + ramp_full) + 4.0 * p.step_cells
    s_per_cell = p.heuristic_weight * res / v_max
    v_rev = min(v_max, robot.max_reverse_speed_mps)
    line_s = np.array([res / v_max, res / v_rev])  # seconds per cell on a line, forwards and backwards
    status, prims, dirs, first_bin, psi, direction, expanded = hk.hybrid_search(
        blocked, edt, htab, need, p.sample_cells, prim.samples, prim.n_samples, prim.ends, prim.costs, prim.turns,
        p.headings, p.reverse_cost, cusp_s, s_per_cell, line_s, radius, ramp_full, th0, start_heading is None,
        sx, sy, gx, gy, conn_radius, p.conn_every, p.max_expansions, p.time_limit_s,
    )  # fmt: skip
    if status == 2:
        return (
            None,
            f"no route with reversing found within {p.max_expansions} expansions of the Hybrid A* search",
            False,
        )
    if status == 3:
        return (
            None,
            f"no route with reversing found within the {p.time_limit_s:.3g} s time limit of the Hybrid A* search",
            False,
        )
    if status != 0:
        return (
            None,
            f"the Hybrid A* search ({p.headings} heading bins) found no route with reversing that keeps "
            f"{clearance_cells * res:.3g} m from the obstacles with turns of radius >= {robot.min_turn_radius_m:g} m",
            True,
        )
    dth = 2.0 * math.pi / p.headings
    half = p.headings // 2
    n = len(prims)
    poses = np.empty((n + 1, 3))
    x, y, b = sx, sy, int(first_bin)
    for k, (m, d) in enumerate(zip(prims.tolist(), dirs.tolist(), strict=True)):
        tb = b if d == 1 else (b + half) % p.headings
        poses[k] = (x, y, th0 + tb * dth)
        x, y = x + prim.ends[tb, m, 0], y + prim.ends[tb, m, 1]
        b = (b + int(prim.turns[m])) % p.headings
    poses[n] = (x, y, th0 + (b if direction == 1 else b + half) * dth)
    times = prim.costs[(dirs == -1).astype(np.int64), prims]  # physical, no preference factor
    route = Route(poses, dirs, prims, times, psi, int(direction))
    geo = Geometry(
        blocked, edt, need, p.sample_cells, radius, ramp_full, v_max, robot.curve_speed_mps(1.0 / (radius * res)),
        v_rev, 0.5 * robot.max_yaw_accel_rps2, res, htab,
    )  # fmt: skip
    raw = [("prim", k) for k in range(n)] + [("conn", n, psi)]
    options = [raw]
    if p.smooth:
        options.insert(0, smooth(geo, route, (gx, gy), hk.scan_table(radius, ramp_full)))
    best: tuple[float, Curve] | None = None
    got = math.inf
    for pieces in options:
        parts, rev = _merged(*assemble(geo, route, pieces, (gx, gy), prim.shapes))
        got = parts_clearance(blocked, parts, clearance_cells + 1.0)
        if got < clearance_cells - 1e-9:  # the samples' margin should always rule this out
            continue
        curve = Curve(tuple(parts), (0.0,) * (len(parts) + 1), tuple(rev))
        # the smoothing judges by cruise times; the profile decides (it was slower on 3 of 337 rooms)
        secs = time_curve(curve, robot, res, cost).total_time_s
        if best is None or secs < best[0]:
            best = (secs, curve)
    if best is None:
        return (
            None,
            f"the Hybrid A* route passes {got * res:.3f} m from an obstacle centre, closer than "
            f"{clearance_cells * res:g} m",
            False,
        )
    curve = best[1]
    return (
        curve,
        f"a Hybrid A* route ({expanded} expansions, {p.headings} heading bins): {curve.cusps} "
        f"change{'' if curve.cusps == 1 else 's'} of direction, turns of radius >= {robot.min_turn_radius_m:g} m",
        False,
    )


def _merged(parts: list, rev: list[bool]) -> tuple[list, list[bool]]:
    """Consecutive collinear lines driven the same way joined into one; empty lines dropped."""
    out: list = []
    out_rev: list[bool] = []
    for q, r in zip(parts, rev, strict=True):
        if isinstance(q, Line) and q.length <= 1e-12:
            continue
        if out and isinstance(q, Line) and isinstance(out[-1], Line) and out_rev[-1] == r:
            a, b = out[-1].a, out[-1].b
            u = (b[0] - a[0], b[1] - a[1])
            v = (q.b[0] - q.a[0], q.b[1] - q.a[1])
            if abs(u[0] * v[1] - u[1] * v[0]) <= 1e-9 * out[-1].length * q.length and u[0] * v[0] + u[1] * v[1] > 0:
                out[-1] = Line(a, q.b)
                continue
        out.append(q)
        out_rev.append(r)
    return out, out_rev
