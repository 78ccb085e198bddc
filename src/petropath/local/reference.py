"""The global plan the local planner follows: the planning rule and the reference curve.

Planning rule (one rule for the simulation, its replans and the temporary-obstacle scenarios):
the global planner plans on the known map inflated by the robot's
:attr:`~petropath.Robot.inflation_m` (``radius_m + safety_m``) plus ``extra_clearance_m``, so the
path leaves the dynamic window some room; when that map has no path, on the map inflated by
``inflation_m`` alone. A start or goal inside the inflated obstacles is moved to the nearest free
cell within a few cells (the goal itself is then appended to the path, so the robot still drives
to it).

:class:`ReferencePath` is what the robot tracks: a curve in world metres sampled at most half a
cell apart, with a desired speed at every sample and the planner's vertices (for the
"does the rest of the path still fit" test after sensing).
"""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import ndimage

from petropath._validate import check_number, check_type
from petropath.api import plan
from petropath.maps.grid import Cell, GridMap
from petropath.robot import Robot
from petropath.trajectory import Trajectory, plan_trajectory

__all__ = [
    "GlobalPlan",
    "Legs",
    "ReferencePath",
    "desired_speed",
    "planning_inflations",
    "plan_global",
    "plan_route",
    "reverse_robot",
    "snap_free",
]

_DENSE_STEP_CELLS = 0.5  # spacing of the densified reference, in cells
_SNAP_CELLS = 2.0  # a route with reversing starts at most this far (cells) from the robot's cell


def planning_inflations(robot: Robot, extra_clearance_m: float) -> tuple[float, ...]:
    """Inflations (metres) the global planner tries in turn: ``inflation_m + extra``, then ``inflation_m``.
    InvalidParameter when ``robot`` is not a Robot or ``extra_clearance_m`` not a number >= 0."""
    check_type("robot", robot, Robot)
    extra_clearance_m = check_number("extra_clearance_m", extra_clearance_m, lo=0, hi=1e6)
    base = robot.inflation_m
    return (round(base + extra_clearance_m, 12), base) if extra_clearance_m > 0 else (base,)


def desired_speed(speed_mps: np.ndarray, curvature_1pm: np.ndarray, robot: Robot) -> np.ndarray:
    """A trajectory's speed profile as the desired speed of a robot that may already be moving.

    The profile starts at rest; a robot that replans while driving should not slow down for that.
    So up to the profile's first local maximum the desired speed is that maximum, or the speed
    the curve allows there (:meth:`Robot.curve_speed_mps`) where lower; from there on it is the
    profile (bends, pivots, the goal). The dynamic window still limits every change of speed.

    Parameters
    ----------
    speed_mps, curvature_1pm : ndarray, shape (N,)
        The trajectory's samples: speed (m/s) and curvature (1/m).
    robot : Robot
        The robot (its speed, lateral acceleration and yaw-rate limits).

    Returns
    -------
    ndarray, shape (N,)
        Desired speed, m/s.

    Examples
    --------
    >>> desired_speed(np.array([0.0, 0.3, 0.5, 0.5, 0.2, 0.0]), np.zeros(6), Robot()).tolist()
    [0.5, 0.5, 0.5, 0.5, 0.2, 0.0]
    """
    v = np.asarray(speed_mps, dtype=float).copy()
    if len(v) < 2:
        return v
    falls = np.flatnonzero(np.diff(v) < -1e-9)
    k = int(falls[0]) if len(falls) else len(v) - 1
    curv = np.abs(np.asarray(curvature_1pm, dtype=float)[:k])
    with np.errstate(divide="ignore"):
        bend = np.minimum(np.sqrt(robot.bend_lateral_accel_mps2 / curv), robot.max_yaw_rate_rps / curv)
    v[:k] = np.minimum(np.minimum(v[k], bend), robot.max_speed_mps)
    return v


def snap_free(blocked: np.ndarray, cell: Cell, max_cells: float) -> Cell | None:
    """``cell`` if free, else the nearest free cell within ``max_cells``, else None."""
    x, y = cell
    if not blocked[y, x]:
        return cell
    if not (~blocked).any():
        return None
    dist, idx = ndimage.distance_transform_edt(blocked, return_indices=True)
    if dist[y, x] > max_cells:
        return None
    return (int(idx[1][y, x]), int(idx[0][y, x]))


@dataclass(frozen=True, eq=False)
class GlobalPlan:
    """A global path on the known map.

    Attributes
    ----------
    cells : ndarray of int, shape (K, 2)
        Path vertices ``(x, y)``; ends at the goal (appended when the planner had to aim at the
        nearest free cell of the inflated map).
    n_core : int
        How many leading vertices the planner itself returned.
    inflation_m : float
        The inflation it was planned at, metres.
    reason : str
        A sentence saying how it was planned.
    """

    cells: np.ndarray
    n_core: int
    inflation_m: float
    reason: str


def plan_global(
    known: GridMap,
    start: Cell,
    goal: Cell,
    robot: Robot,
    *,
    extra_clearance_m: float,
    planner: str,
    options: dict[str, Any] | None = None,
    snap_start_cells: float = 5.0,
    snap_goal_cells: float = 3.0,
) -> tuple[GlobalPlan | None, str]:
    """Plan from ``start`` to ``goal`` on ``known`` by the planning rule of this module.

    Returns
    -------
    (GlobalPlan or None, str)
        The plan (None when no inflation gives a path) and a sentence saying why.
    """
    reasons = []
    for infl in planning_inflations(robot, extra_clearance_m):
        g = known.inflate(infl, border_is_obstacle=True)
        s = snap_free(g.blocked, start, snap_start_cells)
        q = snap_free(g.blocked, goal, snap_goal_cells)
        if s is None or q is None:
            reasons.append(f"{'start' if s is None else 'goal'} enclosed at inflation {infl:.2f} m")
            continue
        res = plan(g, s, q, planner, **(options or {}))
        if res.success:
            cells = np.asarray(res.path).reshape(-1, 2)
            n_core = len(cells)
            if q != goal:
                cells = np.vstack([cells, np.array([goal], dtype=cells.dtype)])
            why = f"planned with {planner} at inflation {infl:.2f} m"
            return GlobalPlan(cells, n_core, infl, why), why
        reasons.append(f"{res.status.value} at inflation {infl:.2f} m")
    return None, "no global path on the known map (" + "; ".join(reasons) + ")"


class ReferencePath:
    """The curve the robot tracks, densified for projection and look-ahead (world metres).

    Parameters
    ----------
    grid : GridMap
        Geometry (cell size, origin).
    plan : GlobalPlan
        The planner's vertices.
    curve_m : ndarray, shape (N, 2), optional
        The curve to track (e.g. a smoothed trajectory's ``xy_m``); default the plan's polyline.
    speed_mps : ndarray, shape (N,), optional
        Desired speed at every point of ``curve_m``; default the robot's top speed everywhere.
    max_speed_mps : float
        The default desired speed.
    """

    def __init__(
        self,
        grid: GridMap,
        plan: GlobalPlan,
        curve_m: np.ndarray | None = None,
        speed_mps: np.ndarray | None = None,
        *,
        max_speed_mps: float,
    ) -> None:
        self.plan = plan
        self.cells = plan.cells
        self.n_core = plan.n_core
        self.vertices_m = grid.cells_to_world(self.cells)
        src = self.vertices_m if curve_m is None else np.asarray(curve_m, dtype=float).reshape(-1, 2)
        seg = np.hypot(*np.diff(src, axis=0).T) if len(src) > 1 else np.zeros(0)
        s_src = np.concatenate([[0.0], np.cumsum(seg)])
        self.length = float(s_src[-1])
        step = _DENSE_STEP_CELLS * grid.resolution_m
        s = np.arange(0.0, self.length, step)
        s = np.append(s, self.length) if self.length > 0 else np.zeros(1)
        self.s = s
        self.step = step
        self.dense = np.column_stack([np.interp(s, s_src, src[:, 0]), np.interp(s, s_src, src[:, 1])])
        self.timed = speed_mps is not None  # a speed profile to follow (a trajectory), or top speed
        if speed_mps is None:
            self.speed = np.full(len(s), float(max_speed_mps))
        else:
            self.speed = np.interp(s, s_src, np.asarray(speed_mps, dtype=float))
        if curve_m is None:  # the vertex at the start of each point's segment, by arc length
            self.vertex_of = np.clip(np.searchsorted(s_src, s, side="right") - 1, 0, len(self.cells) - 1)
        else:
            self.vertex_of = self._segment_of(self.dense)
        self.proj = 0
        r = grid.resolution_m
        cols = np.clip(np.floor((self.dense[:, 0] - grid.origin_m[0]) / r).astype(np.intp), 0, grid.width - 1)
        rows = np.clip(
            grid.height - 1 - np.floor((self.dense[:, 1] - grid.origin_m[1]) / r).astype(np.intp), 0, grid.height - 1
        )
        self.dense_rc = (rows, cols)  # the cell under every dense point

    def _segment_of(self, pts: np.ndarray) -> np.ndarray:
        """For every point, the index of the planner's segment it lies along (non-decreasing)."""
        v = self.vertices_m
        if len(v) < 2:
            return np.zeros(len(pts), dtype=np.intp)
        a, b = v[:-1], v[1:]
        ab = b - a
        den = np.maximum((ab**2).sum(axis=1), 1e-18)
        u = np.clip(((pts[:, None, :] - a[None]) * ab[None]).sum(axis=2) / den[None], 0.0, 1.0)
        foot = a[None] + u[..., None] * ab[None]
        d2 = ((pts[:, None, :] - foot) ** 2).sum(axis=2)
        return np.maximum.accumulate(np.argmin(d2, axis=1))

    def project(self, p: np.ndarray, ahead_m: float) -> float:
        """Move the projection to the nearest dense point near the last one; return the distance."""
        lo = max(0, self.proj - int(0.5 / self.step))
        hi = min(len(self.dense), self.proj + int(ahead_m / self.step) + 2)
        d = np.hypot(self.dense[lo:hi, 0] - p[0], self.dense[lo:hi, 1] - p[1])
        k = int(np.argmin(d))
        self.proj = lo + k
        return float(d[k])

    def remaining(self, p: np.ndarray) -> float:
        """Distance still to drive: to the nearest point of the curve's pieces on either side of
        the projection, then along the curve, metres. (Measured to the dense point itself, it grew
        for half a step after the robot passed each point: a robot slower than 4.5 mm/s made no
        progress in the simulation's window and ended stuck at top speed.)"""
        best = math.inf
        for k in (self.proj - 1, self.proj):
            if k < 0 or k + 1 >= len(self.dense):
                continue
            a, b = self.dense[k], self.dense[k + 1]
            ab = b - a
            seg = float(ab @ ab)
            u = 0.0 if seg <= 0.0 else min(1.0, max(0.0, float((p - a) @ ab) / seg))
            foot = a + u * ab
            along = self.s[k] + u * (self.s[k + 1] - self.s[k])
            best = min(best, math.hypot(foot[0] - p[0], foot[1] - p[1]) + self.length - along)
        if best == math.inf:  # a one-point curve
            q = self.dense[self.proj]
            best = math.hypot(q[0] - p[0], q[1] - p[1]) + self.length - self.s[self.proj]
        return float(best)

    def lookahead_index(self, ahead_m: float) -> int:
        """Index of the dense point ``ahead_m`` along the curve beyond the projection."""
        return min(len(self.dense) - 1, int(np.searchsorted(self.s, self.s[self.proj] + ahead_m)))

    def speed_ahead(self, ahead_m: float) -> float:
        """Desired speed ``ahead_m`` beyond the projection, m/s."""
        return float(self.speed[self.lookahead_index(ahead_m)])

    def clearance_ahead(self, clearance_m: np.ndarray, window_m: float) -> float:
        """Smallest clearance (metres) of the cells under the curve from the projection to ``window_m`` ahead."""
        hi = self.lookahead_index(window_m) + 1
        rows, cols = self.dense_rc
        return float(clearance_m[rows[self.proj : hi], cols[self.proj : hi]].min())

    def remaining_cells(self) -> np.ndarray:
        """The planner's vertices from the robot's segment on (an appended goal excluded)."""
        return self.cells[min(self.vertex_of[self.proj], self.n_core - 1) : self.n_core]


def reverse_robot(robot: Robot) -> Robot:
    """``robot`` as the local planner sees it while reversing: in the frame of travel (heading
    turned by pi, speed ``-v``) reversing is driving forwards at ``max_reverse_speed_mps``."""
    return dataclasses.replace(robot, max_speed_mps=min(robot.max_speed_mps, robot.max_reverse_speed_mps))


def plan_route(
    known: GridMap,
    cell: Cell,
    goal: Cell,
    robot: Robot,
    *,
    heading_rad: float | None,
    extra_clearance_m: float,
    margin_m: float,
    planner: str,
    options: dict[str, Any] | None = None,
) -> tuple[Trajectory | None, str]:
    """The planning rule for a robot that cannot pivot: :func:`petropath.plan_trajectory` from
    ``cell`` with the robot's heading (``heading_rad``, world frame; None: free), so a Hybrid A*
    route with reversing where it needs one.

    Planned on ``known`` walled in by a ring of blocked cells (the simulation's truth counts
    cells off the map as blocked), keeping ``radius_m + margin_m`` (the local planner's own
    margin: a route it admits) with the safety band plus ``extra_clearance_m``, then the safety
    band, then none. A robot hugging an obstacle may sit in a cell its planning map blocks: the
    route then starts from the nearest free cell within ``_SNAP_CELLS`` (the tracker closes the
    gap). The trajectory is in ``known``'s world frame; its plan's cells are the walled map's
    (one more than ``known``'s in x and y).

    Returns
    -------
    (Trajectory or None, str)
        The route and a sentence saying how it was planned, or None and every refusal.
    """
    r = known.resolution_m
    cost = None if known.cost is None else np.pad(known.cost, 1, mode="edge")
    origin = (known.origin_m[0] - r, known.origin_m[1] - r)
    walled = GridMap(np.pad(known.blocked, 1, constant_values=True), r, origin, known.name, cost=cost)
    start, end = (cell[0] + 1, cell[1] + 1), (goal[0] + 1, goal[1] + 1)
    reasons = []
    for safety in dict.fromkeys((robot.safety_m + extra_clearance_m, robot.safety_m, 0.0)):
        rob = dataclasses.replace(
            robot, radius_m=robot.radius_m + margin_m, safety_m=round(max(safety - margin_m, 0.0), 12)
        )
        planning = walled.inflate(rob.inflation_m).blocked
        s = snap_free(planning, start, _SNAP_CELLS)
        if s is None:
            reasons.append(f"safety {safety:.2f} m: no free cell within {_SNAP_CELLS:g} cells of the robot")
            continue
        if planning[end[1], end[0]]:  # said here: plan_trajectory would name the walled map's cell
            reasons.append(
                f"safety {safety:.2f} m: the goal {tuple(goal)} is within {rob.inflation_m:g} m of an obstacle or "
                "the map's edge"
            )
            continue
        traj = plan_trajectory(
            walled, s, end, robot=rob, planner=planner, start_heading_rad=heading_rad, **(options or {})
        )
        if traj.success:
            return traj, f"planned with {planner} at safety {safety:.2f} m: {traj.reason}"
        reasons.append(f"safety {safety:.2f} m: {_known_cells(traj.reason)}")
    return None, "no route on the known map (" + "; ".join(reasons) + ")"


def _known_cells(reason: str) -> str:
    """A reason of the walled map's planner with its cells ``(x, y)`` named as ``known``'s (one
    less in x and y): "the corner (26, 54)" of the walled map is (25, 53) on the robot's map."""
    return re.sub(r"\((\d+), (\d+)\)", lambda m: f"({int(m[1]) - 1}, {int(m[2]) - 1})", reason)


class Legs:
    """A route with reversing as the robot tracks it: one :class:`ReferencePath` per leg (a run
    in one direction, from rest to rest), the current one first.

    Parameters
    ----------
    grid : GridMap
        Geometry of the map the robot drives on (the route's world frame).
    traj : Trajectory
        The route (:func:`plan_route`): signed speeds, at rest at every change of direction.
    robot : Robot
        Its limits: each leg's desired speed (:func:`desired_speed`), backwards at
        :func:`reverse_robot`'s speed.

    Attributes
    ----------
    legs : list of (ReferencePath, int)
        Every leg and its direction (+1 forwards, -1 backwards).
    index : int
        The leg being driven.
    plan : GlobalPlan
        The planner's cells, on ``grid`` (the route was planned on it walled in by one cell).
    """

    def __init__(self, grid: GridMap, traj: Trajectory, robot: Robot) -> None:
        speed = np.asarray(traj.speed_mps)
        moving = np.flatnonzero(speed != 0.0)
        sign = np.sign(speed[moving])
        flips = moving[1:][sign[1:] != sign[:-1]]  # the first moving sample of each later leg
        # each leg runs from the rest point before its first moving sample to the rest point after
        cuts = [0] + [int(k) - 1 for k in flips] + [len(speed) - 1]
        cells = np.asarray(traj.plan.path, dtype=np.int64).reshape(-1, 2) - 1
        self.plan = GlobalPlan(cells, len(cells), traj.robot.inflation_m, traj.reason)
        backwards = reverse_robot(robot)
        self.legs: list[tuple[ReferencePath, int]] = []
        for a, b in zip(cuts[:-1], cuts[1:], strict=True):
            leg = slice(a, b + 1)
            d = 1 if not len(moving) or speed[a + 1 : b + 1].min(initial=0.0) >= 0.0 else -1
            rob = robot if d == 1 else backwards
            v = desired_speed(np.abs(speed[leg]), np.asarray(traj.curvature_1pm)[leg], rob)
            self.legs.append((ReferencePath(grid, self.plan, traj.xy_m[leg], v, max_speed_mps=rob.max_speed_mps), d))
        self.index = 0

    @property
    def reference(self) -> ReferencePath:
        """The leg being driven."""
        return self.legs[self.index][0]

    @property
    def direction(self) -> int:
        """+1 when the leg being driven goes forwards, -1 backwards."""
        return self.legs[self.index][1]

    @property
    def last(self) -> bool:
        """Whether the leg being driven is the last (it ends at the goal)."""
        return self.index + 1 >= len(self.legs)

    def remaining(self, p: np.ndarray) -> float:
        """Distance still to drive from ``p`` (world metres): along this leg, then the later ones."""
        return self.reference.remaining(p) + sum(ref.length for ref, _ in self.legs[self.index + 1 :])

    def ahead_m(self) -> np.ndarray:
        """The dense points still to drive, from the projection on (world metres, shape (K, 2))."""
        ref = self.reference
        return np.concatenate([ref.dense[ref.proj :]] + [r.dense for r, _ in self.legs[self.index + 1 :]])

    def at_cusp(self, tolerance_m: float) -> bool:
        """Whether the robot's projection has come within ``tolerance_m`` of the end of a leg
        that is not the last (or within half its length, for a leg shorter than twice that).

        The lateral offset is the next leg's to correct: asking it to be within the tolerance
        too, or a 5 cm tolerance, made the robot creep and stall at the ends of short legs, and a
        leg shorter than the tolerance as a whole was skipped."""
        ref = self.reference
        return not self.last and ref.length - ref.s[ref.proj] <= min(tolerance_m, 0.5 * ref.length)

    def advance(self) -> None:
        """Take the next leg (at rest, at a cusp)."""
        self.index = min(self.index + 1, len(self.legs) - 1)
