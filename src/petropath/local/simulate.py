"""Drive the robot along a global plan with DWA while temporary obstacles appear: :func:`simulate`.

The loop follows the paper's proposal (its Fig. 12): plan globally on the map the robot knows,
then let the dynamic window planner drive along the plan. The *true* map may hold temporary
obstacles the global planner never saw. :class:`Simulation` holds the state of one run; every
control period (:meth:`Simulation.step`) the robot

1. **senses** (:meth:`~Simulation.sense`) the true obstacles within ``sensor_range_m`` of its
   centre (a distance test on cell centres, vectorised) and adds them to its known map;
2. **replans** (:meth:`~Simulation.replan`) globally on the updated known map when the remaining
   global path now crosses a sensed obstacle (inflated by the robot's
   :attr:`~petropath.Robot.inflation_m`, the planning rule of :mod:`petropath.local.reference`),
   when it has drifted more than ``max_path_deviation_m`` from the path, or when it has made no
   progress for ``progress_window_s``;
3. **recovers** (:meth:`~Simulation.recover`): the explicit :class:`Mode` of the period. Where
   the path ahead is narrow (a cell under it within ``narrow_window_m`` has a clearance below
   radius + DWA margin + ``narrow_clearance_m``) it is ``narrow``; when DWA stalls (the robot
   moved less than 0.1 m for ``stall_s``) it is ``tracking`` for ``stall_track_s``, and every
   second stall ``escaping`` (towards the point 0.3 m up the known clearance gradient) instead;
   otherwise ``driving``. In every mode but ``driving`` the robot drives the pure-pursuit command
   towards the carrot whenever DWA's collision test admits it;
4. picks ``(v, omega)`` with :func:`~petropath.local.dwa.dwa_step` on the known map, no faster
   than the reference's desired speed, and moves along the exact unicycle arc for ``dt_s``;
5. checks the true map. **Collision** means: at one of ``5`` (more for a fast robot or a long
   period: a dip into a cell centre between two instants stays under 1 mm) evenly spaced instants
   of the period's arc (its end included) the exact distance from the robot centre to the nearest
   blocked cell centre of the true map (cells outside the map count as blocked) is below the
   robot radius, i.e. the robot disc contains a blocked cell centre. Blocked cells are modelled
   by their centres, the convention of :meth:`GridMap.inflate` that the global planners'
   inflated maps use; DWA keeps radius + ``safety_margin_m`` on its roll-outs (a hard floor
   of radius + 5 mm), which covers the motion between the sampled instants.

**Moving obstacles** (``movers``, :mod:`petropath.local.movers`: people and carts walking their
routes, ignoring the robot) are sensed when their disc comes within ``sensor_range_m`` of the
robot centre (no line of sight), with their position and velocity, and predicted at constant
velocity by DWA (:meth:`Simulation.sense_movers`); they are never written into the known map,
so no replan walls off an aisle a person walked through. The truth against them is *passive
safety*: at the period's instants (its start included) the robot disc is tested against every
mover's true disc; a contact while the robot moves faster than ``MOVING_MPS`` (0.01 m/s) is
its fault and ends the run ``collided``, naming the mover; a contact at rest is counted
(``contacts_at_rest``).

The reference the robot tracks (:class:`~petropath.local.reference.ReferencePath`) is the smoothed
trajectory of every global path (:func:`petropath.trajectory`: rounded corners, pivots where no
arc fits, a time-optimal speed profile): its curve is the path DWA and pure pursuit follow, its
speed profile (:func:`~petropath.local.reference.desired_speed`) caps every command. Where no
trajectory can be built (e.g. a goal closer to an obstacle than the radius allows) or with
``track_trajectory=False`` it is the polyline at the robot's top speed. The run reports the first
plan's travel time (the trajectory's, or the polyline's physical travel time,
:func:`petropath.motion.path_travel_time_s`) next to the driven time.

It stops with ``reached`` (within ``goal_tolerance_m`` of the goal), ``collided``, ``stuck`` (no
global path exists any more on what it knows, or no progress despite replanning) or ``timeout``.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum
from typing import Any

import numpy as np

from petropath._validate import check_flag, check_number, refuse_unknown_fields
from petropath.errors import InvalidGoal, InvalidMap, InvalidParameter, InvalidStart
from petropath.geometry import path_is_free
from petropath.local.clearance import ClearanceField
from petropath.local.dwa import HARD_MARGIN_M, DWAChoice, DWAParams, chord_limit_m, dwa_step, pursuit_command
from petropath.local.kinematics import unicycle_arc, wrap_angle
from petropath.local.movers import MoverPrediction, MovingObstacle, mover_positions
from petropath.local.reference import (
    GlobalPlan,
    Legs,
    ReferencePath,
    desired_speed,
    plan_global,
    plan_route,
    reverse_robot,
)
from petropath.maps.grid import Cell, GridMap, check_grid
from petropath.motion import path_travel_time_s
from petropath.planners.result import Status
from petropath.records import to_jsonable
from petropath.robot import Robot
from petropath.trajectory import Trajectory, trajectory

__all__ = ["Mode", "Recovery", "SimParams", "SimStatus", "Simulation", "SimulationResult", "simulate"]

_STALL_MOVE_M = 0.1  # moving less than this within SimParams.stall_s is a stall
_AUTO_TIME_LIMIT_S = 120.0  # the least automatic time limit (SimParams.time_limit_s=None)
# ... and the most: a robot of 1e-6 m/s planned 1.7e7 s, and three times that was hours of stepping
_AUTO_TIME_CAP_S = 14_400.0
# an explicit limit: a day simulated is about ten minutes of stepping (inf had no bound at all)
_MAX_TIME_LIMIT_S = 86_400.0
# ... at 0.1 s periods: the bound is on periods, for a shorter dt_s steps (and records) more of them
_MAX_PERIODS = 864_000
_ESCAPE_M = 0.3  # an escape drives towards the point this far up the clearance gradient
_TRUE_SUBSTEPS = 5  # the true clearance is checked at this many instants per control period (at least)
_SENSOR_RANGE_M = 1.5  # SimParams.sensor_range_m's default, for a robot that stops within it
_TRUE_CAP_M = 0.65  # ... exactly up to this distance (bilinear beyond, only for the record)
_MIN_CAP_MPS = 0.05  # the reference's speed cap never drops below this (m/s): no stall at rest points
#: a robot slower than this (m/s) is at rest: a mover's contact then is not its fault (passive safety)
MOVING_MPS = 0.01


#: how a simulation ends: reached, collided, stuck, timeout or no_path (the known map has no path
#: for the query: the robot never moved), members of the one status vocabulary, Status (this
#: name, kept for callers of earlier versions, is the same enum)
SimStatus = Status


@refuse_unknown_fields()
@dataclass(frozen=True)
class SimParams:
    """Parameters of the simulation loop (SI units).

    Parameters
    ----------
    sensor_range_m : float or None
        True obstacles whose cell centre lies within this distance of the robot centre become
        known, metres, in (0, inf). Keep it above ``max_speed * horizon + radius + margin`` so
        every DWA roll-out stays inside what the robot has sensed. Default ``None``: 1.5 m, or
        more for a robot whose stopping distance from top speed (one period late) plus its
        radius, the DWA margin and 0.5 m exceeds that (a 2 m/s robot braking at 0.5 m/s^2 needs
        4.2 m; with 1.5 m it drove into an obstacle it sensed too late).
    mover_range_m : float or None
        People and carts whose disc comes within this distance of the robot centre are seen,
        metres, in (0, inf). Default ``None``: the sensor range plus the way the fastest of them
        walks while the robot is three periods late and brakes to rest, and its radius (seen
        within the sensor range, a person walking straight at a robot braking at 0.1-0.6 m/s^2
        hit it while it moved).
    goal_tolerance_m : float
        The goal is reached when the robot centre is this close to the goal cell's centre,
        metres, in (0, inf). Default 0.1 m (one cell of the paper's grid).
    time_limit_s : float or None
        Simulated time limit, seconds, in (0, 86400] (a day), and at most 864,000 control periods
        (``DWAParams.dt_s`` each, checked by the simulation); status ``timeout`` when hit. Default 120 s.
        ``None``: three times the first plan's time, at least 120 s (a robot slow enough to
        need 846 s for its route timed out at 120 s) and at most 4 hours (and 864,000 periods).
    wall_limit_s : float or None
        Wall-clock limit of :meth:`Simulation.run`, seconds, in (0, inf), checked after every
        control period; status ``timeout`` when hit. Default ``None``: none (a service running
        simulations as jobs sets one, so that no job holds its worker for ever).
    progress_window_s : float
        No progress means the distance still to drive along the current global path did not
        drop by more than ``progress_epsilon_m`` within this many simulated seconds, in (0, inf).
        Default 6 s.
    progress_epsilon_m : float
        See ``progress_window_s``; metres, in [0, inf), at most a quarter of what the robot covers
        in the window at top speed (a slow robot makes progress too). Default 0.1 m.
    max_no_progress_replans : int
        Replans for lack of progress allowed in a row before the status becomes ``stuck``, in
        [0, 1000]. Default 3.
    max_path_deviation_m : float
        Replan when the robot is farther than this from the global path, metres, in (0, inf).
        Default 1.0 m.
    plan_extra_clearance_m : float
        The global planner first tries the known map inflated by the robot's ``inflation_m`` +
        this (metres, in [0, inf)), so the path leaves the DWA room; if that has no path, it
        plans on the map inflated by ``inflation_m`` only (:mod:`petropath.local.reference`).
        Default 0.1 m.
    start_theta_rad : float or None
        Initial heading, radians counter-clockwise from +x; ``None`` faces the global path.
    narrow_clearance_m : float
        Narrow-passage mode: while a cell under the global path within ``narrow_window_m``
        ahead has a clearance below radius + DWA safety margin + this (metres, in [0, inf)), the
        robot drives the pure-pursuit command of :func:`~petropath.local.dwa.pursuit_command`
        whenever the dynamic window's collision test admits it (DWA's best score otherwise).
        Default 0.1 m.
    narrow_window_m : float
        See ``narrow_clearance_m``; metres along the path, in (0, inf). Default 1.0 m.
    narrow_speed_mps : float
        Pure-pursuit speed in the narrow-passage mode while tracking a polyline, m/s, in
        (0, inf) (at most the robot's largest speed is used); along a trajectory its own speed
        profile sets the pace there too (slowing to 0.25 m/s made runs 28 % slower than planned,
        median over plant seeds 0-14, for the same reach rate and clearance). Default 0.25 m/s.
    stall_s : float
        Recovery: when the robot has moved less than 0.1 m for this long (seconds, in (0, inf)),
        DWA sits in a local minimum; it then drives in the narrow-passage mode (pure pursuit of
        the global path, rotating on the spot towards it first if needed) for ``stall_track_s``.
        Every second stall is an escape instead: pure pursuit of the point 0.3 m up the known
        clearance gradient (turn away from the nearest obstacle, then drive off). Every command
        still passes the dynamic window's collision test. Default 2 s.
    stall_track_s : float
        See ``stall_s``; seconds, in (0, inf). Default 4 s.
    track_trajectory : bool
        Follow the smoothed trajectory of every global path (True, default) or the polyline at
        top speed (False).
    mover_line_of_sight : bool
        See a mover only when a ray from the robot centre reaches its disc past the true map's
        blocked cells (True, default: a sensor does not see through equipment), or whenever it is
        within ``mover_range_m`` (False: the earlier, optimistic sensor).

    Raises
    ------
    InvalidParameter
        When a value is out of its range; the message gives the range.
    """

    sensor_range_m: float | None = None
    mover_range_m: float | None = None
    goal_tolerance_m: float = 0.1
    time_limit_s: float | None = 120.0
    wall_limit_s: float | None = None
    progress_window_s: float = 6.0
    progress_epsilon_m: float = 0.1
    max_no_progress_replans: int = 3
    max_path_deviation_m: float = 1.0
    plan_extra_clearance_m: float = 0.1
    start_theta_rad: float | None = None
    narrow_clearance_m: float = 0.1
    narrow_window_m: float = 1.0
    narrow_speed_mps: float = 0.25
    stall_s: float = 2.0
    stall_track_s: float = 4.0
    track_trajectory: bool = True
    mover_line_of_sight: bool = True

    def __post_init__(self) -> None:
        s = object.__setattr__
        s(self, "track_trajectory", check_flag("track_trajectory", self.track_trajectory))
        s(self, "mover_line_of_sight", check_flag("mover_line_of_sight", self.mover_line_of_sight))
        if self.time_limit_s is not None:
            limit = check_number("time_limit_s", self.time_limit_s, lo=0, lo_open=True, hi=_MAX_TIME_LIMIT_S)
            s(self, "time_limit_s", limit)
        if self.wall_limit_s is not None:
            s(self, "wall_limit_s", check_number("wall_limit_s", self.wall_limit_s, lo=0, lo_open=True))
        for name in ("sensor_range_m", "mover_range_m"):
            if getattr(self, name) is not None:
                s(self, name, check_number(name, getattr(self, name), lo=0, lo_open=True))
        for name in (
            "goal_tolerance_m",
            "progress_window_s",
            "max_path_deviation_m",
            "narrow_window_m",
            "narrow_speed_mps",
            "stall_s",
            "stall_track_s",
        ):
            s(self, name, check_number(name, getattr(self, name), lo=0, lo_open=True))
        # finite: an infinite tolerance "reached" the goal at t = 0
        s(self, "goal_tolerance_m", check_number("goal_tolerance_m", self.goal_tolerance_m, lo=0, lo_open=True, hi=1e6))
        for name in ("progress_epsilon_m", "plan_extra_clearance_m", "narrow_clearance_m"):
            # 1e300 passed here and failed later naming radius_m
            s(self, name, check_number(name, getattr(self, name), lo=0, hi=1000.0))
        s(
            self,
            "max_no_progress_replans",
            check_number("max_no_progress_replans", self.max_no_progress_replans, lo=0, hi=1000, integer=True),
        )
        s(self, "start_theta_rad", check_number("start_theta_rad", self.start_theta_rad, allow_none=True))
        if self.start_theta_rad is not None and not math.isfinite(self.start_theta_rad):
            # inf was accepted here and failed inside the first step (float NaN to integer)
            raise InvalidParameter(f"start_theta_rad must be a finite number of radians, got {self.start_theta_rad!r}")


class Mode(StrEnum):
    """What the robot does in one control period (the recovery state machine's output).

    ``driving``: DWA's best-scoring command. ``narrow``: a narrow passage ahead, pure pursuit of
    the path whenever admissible (at ``narrow_speed_mps`` along a polyline). ``tracking``: recovering from a stall,
    pure pursuit of the path for ``stall_track_s``. ``escaping``: recovering from a second stall,
    pure pursuit of a point up the clearance gradient.
    """

    DRIVING = "driving"
    NARROW = "narrow"
    TRACKING = "tracking"
    ESCAPING = "escaping"


@dataclass
class Recovery:
    """Stall detection and the recovery it starts: the explicit state behind :class:`Mode`.

    A stall is less than ``move_m`` of motion within ``SimParams.stall_s``: ``_STALL_MOVE_M``
    (0.1 m), or a quarter of what the robot drives from rest in that time when that is less
    (:meth:`petropath.Robot.reach_from_rest_m`: a robot slower than 0.05 m/s stalled at its top
    speed before, and one speeding up at 0.01 m/s^2 while it set off). Each
    stall starts a recovery lasting ``stall_track_s``: odd stalls track the path, even stalls
    escape towards the point 0.3 m up the known clearance gradient (tracking when the gradient
    is flat). A stall re-arms the detector, so a recovery that stalls too is followed by the
    other kind.

    Attributes
    ----------
    anchor_m : ndarray, shape (2,)
        Where the robot was when the stall clock last restarted, metres.
    anchor_t_s : float
        When it restarted, seconds.
    until_s : float
        The recovery in force ends at this time, seconds (-1: none yet).
    escape_to_m : ndarray or None
        The escape point of an escaping recovery.
    stalls : int
        Stalls so far.
    move_m : float
        Less motion than this within ``stall_s`` is a stall, metres.
    """

    anchor_m: np.ndarray
    anchor_t_s: float = 0.0
    until_s: float = -1.0
    escape_to_m: np.ndarray | None = None
    stalls: int = 0
    move_m: float = _STALL_MOVE_M

    def update(self, p: np.ndarray, t: float, params: SimParams, field: ClearanceField) -> None:
        """Restart the stall clock when the robot has moved; start a recovery when it stalled."""
        if math.hypot(p[0] - self.anchor_m[0], p[1] - self.anchor_m[1]) > self.move_m:
            self.anchor_m, self.anchor_t_s = p.copy(), t
        elif t - self.anchor_t_s > params.stall_s:
            self.anchor_m, self.anchor_t_s = p.copy(), t
            self.until_s = t + params.stall_track_s
            self.stalls += 1
            up = field.uphill(p) if self.stalls % 2 == 0 else None
            self.escape_to_m = None if up is None else p + _ESCAPE_M * up

    def mode(self, t: float) -> Mode | None:
        """The recovery mode in force at ``t``, or None."""
        if t >= self.until_s:
            return None
        return Mode.TRACKING if self.escape_to_m is None else Mode.ESCAPING


@dataclass
class _Progress:
    """Distance still to drive along the current plan: the best so far, when, and the
    no-progress replans in a row."""

    best_m: float
    t_best_s: float
    misses: int = 0


class _Recorder:
    """The timestamped trajectory, one row per control period (sample 0: the start at rest)."""

    columns = ("t", "x", "y", "theta", "v", "omega", "n_admissible", "mode")

    def __init__(self) -> None:
        self.rows: list[tuple[float, float, float, float, float, float, int, str]] = []

    def add(self, t: float, p: np.ndarray, theta: float, v: float, omega: float, n: int, mode: Mode) -> None:
        self.rows.append((t, float(p[0]), float(p[1]), theta, v, omega, n, mode.value))

    def arrays(self) -> dict[str, np.ndarray]:
        cols = list(zip(*self.rows, strict=True))
        out = {name: np.array(col, dtype=float) for name, col in zip(self.columns[:6], cols[:6], strict=True)}
        out["n_admissible"] = np.array(cols[6], dtype=np.int64)
        out["mode"] = np.array(cols[7], dtype=str)
        return out


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """The record of one simulated run.

    Attributes
    ----------
    status : Status
        ``reached``, ``collided``, ``stuck`` or ``timeout``.
    reason : str
        A sentence saying why the run ended.
    t, x, y, theta, v, omega : ndarray, shape (N,)
        The timestamped trajectory: time (s), position (m, world frame, y up), heading (rad,
        counter-clockwise from +x), and the command in force when the sample was taken (m/s,
        rad/s). Sample 0 is the start at rest; sample k > 0 is the state after k control periods,
        reached by driving ``(v[k], omega[k])`` for one period.
    n_admissible : ndarray of int, shape (N,)
        Admissible DWA samples behind each command (0 at the start and for the fallback).
    mode : ndarray of str, shape (N,)
        The :class:`Mode` each command was chosen in (``driving`` at the start).
    collided : bool
        True if the run ended in a collision (see the module docstring for the exact rule).
    min_clearance_m : float
        Smallest true clearance along the trajectory, m: the exact distance from the robot
        centre to the nearest blocked cell centre of the true map, at 5 instants per period.
    robot_radius_m : float
        The robot radius, metres.
    replans : int
        Global replans after the first plan.
    replan_log : list of (float, str)
        Simulated time and reason of each replan.
    global_paths : list of ndarray, shape (K, 2)
        Every global path used, as ``(x, y)`` cells, the initial one first.
    global_paths_m : list of ndarray, shape (K, 2)
        The same in world metres.
    sensed : ndarray of bool, shape (H, W)
        True-map obstacle cells the robot discovered (not in its initial map).
    start, goal : (int, int)
        The query cells.
    sim_time_s : float
        Simulated seconds (the driven time when the goal was reached).
    wall_time_s : float
        Wall-clock seconds the simulation took (planning included).
    planned_time_s : float
        Travel time of the first global plan, seconds: its trajectory's ``travel_time_s``, or
        the polyline's physical travel time (stopping and pivoting at its corners) when it
        tracked the polyline (``nan`` without a plan).
    planned_length_m : float
        Length of the first global plan's reference curve, metres (``nan`` without a plan).
    reference : str
        What the robot tracked on the first plan: ``"trajectory"`` (the smoothed trajectory),
        ``"polyline"`` (the global path at top speed) or ``"none"`` (no plan).
    smoothed_plans : int
        How many of the global paths were tracked as smoothed trajectories.
    stalls : int
        How many times DWA stalled and a recovery started.
    robot : Robot
        The robot.
    dwa, params : dataclass
        The local planner's and the loop's parameters.
    planner : str
        The global planner's registry name.
    movers : tuple of MovingObstacle
        The moving obstacles of the run (none by default).
    min_mover_clearance_m : float
        Smallest distance between the robot's disc and any mover's true disc (centre distance
        minus both radii), metres, at the check instants of the periods in which the robot moved
        (faster than 0.01 m/s); ``inf`` when it never moved near a mover.
    contacts_at_rest : int
        Contacts with a mover while the robot was at rest (a mover walked into it): counted, not
        failures. One contact is one mover touching the robot in consecutive periods.
    mover_wait_s : float
        Seconds the robot stood at rest because of movers: periods in which it stopped with a
        mover in sight while DWA, asked again without the movers, would have driven.
    """

    status: Status
    reason: str
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    v: np.ndarray
    omega: np.ndarray
    n_admissible: np.ndarray
    mode: np.ndarray
    collided: bool
    min_clearance_m: float
    robot_radius_m: float
    replans: int
    replan_log: list[tuple[float, str]]
    global_paths: list[np.ndarray]
    global_paths_m: list[np.ndarray]
    sensed: np.ndarray
    start: Cell
    goal: Cell
    sim_time_s: float
    wall_time_s: float
    planned_time_s: float
    planned_length_m: float
    reference: str
    smoothed_plans: int
    stalls: int
    robot: Robot
    dwa: DWAParams
    params: SimParams
    planner: str
    movers: tuple[MovingObstacle, ...] = ()
    min_mover_clearance_m: float = math.inf
    contacts_at_rest: int = 0
    mover_wait_s: float = 0.0

    @property
    def reached(self) -> bool:
        """True when the robot reached the goal."""
        return self.status is Status.REACHED

    @property
    def xy(self) -> np.ndarray:
        """Driven positions, shape (N, 2), metres."""
        return np.column_stack([self.x, self.y])

    @property
    def driven_length_m(self) -> float:
        """Length of the driven polyline, metres."""
        return float(np.hypot(np.diff(self.x), np.diff(self.y)).sum())

    @property
    def driven_time_s(self) -> float:
        """Seconds it took to reach the goal (``nan`` when it was not reached)."""
        return self.sim_time_s if self.reached else float("nan")

    @property
    def time_ratio(self) -> float:
        """Driven over planned time (``nan`` when not reached or nothing was planned)."""
        if not self.reached or not (self.planned_time_s > 0):
            return float("nan")
        return self.sim_time_s / self.planned_time_s

    @property
    def tracking_steps(self) -> int:
        """Control periods driven in a mode other than ``driving``."""
        return int((self.mode[1:] != Mode.DRIVING.value).sum())

    @property
    def reverse_time_s(self) -> float:
        """Seconds driven backwards (only a robot that cannot pivot reverses)."""
        return float(self.dwa.dt_s * np.count_nonzero(self.v[1:] < 0))

    @property
    def cusps(self) -> int:
        """Changes of the direction of travel (forwards to backwards or back)."""
        moving = np.sign(self.v[np.abs(self.v) > 1e-12])
        return int(np.count_nonzero(moving[1:] != moving[:-1]))

    @property
    def realtime_factor(self) -> float:
        """Simulated seconds per wall-clock second."""
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else float("inf")

    def trajectory_records(self) -> list[dict[str, float]]:
        """The trajectory as a list of ``{"t", "x", "y", "theta", "v", "omega"}`` dicts."""
        cols = (self.t, self.x, self.y, self.theta, self.v, self.omega)
        names = ("t", "x", "y", "theta", "v", "omega")
        return [dict(zip(names, map(float, row), strict=True)) for row in zip(*cols, strict=True)]

    def to_record(self) -> dict[str, Any]:
        """The run as plain JSON types (arrays as lists, non-finite numbers as None): what
        ``petropath simulate`` writes to ``result.json``."""
        record = {
            "status": self.status,
            "reason": self.reason,
            "planner": self.planner,
            "start": self.start,
            "goal": self.goal,
            "collided": self.collided,
            "min_clearance_m": self.min_clearance_m,
            "robot_radius_m": self.robot_radius_m,
            "replans": self.replans,
            "replan_log": self.replan_log,
            "stalls": self.stalls,
            "tracking_steps": self.tracking_steps,
            "reverse_time_s": self.reverse_time_s,
            "cusps": self.cusps,
            "reference": self.reference,
            "smoothed_plans": self.smoothed_plans,
            "planned_time_s": self.planned_time_s,
            "planned_length_m": self.planned_length_m,
            "driven_time_s": self.driven_time_s,
            "time_ratio": self.time_ratio,
            "sim_time_s": self.sim_time_s,
            "wall_time_s": self.wall_time_s,
            "driven_length_m": self.driven_length_m,
            "robot": self.robot.as_dict(),
            "dwa": dataclasses.asdict(self.dwa),
            "sim": dataclasses.asdict(self.params),
            # each mover with its centre at every recorded instant (metres, to the millimetre: a
            # playback's, and 40 movers over 3,000 instants took 4 MB at full precision)
            "movers": [
                {**m.as_dict(), "track_m": np.round(xy, 3)}
                for m, xy in zip(self.movers, mover_positions(self.movers, self.t), strict=True)
            ],
            "min_mover_clearance_m": self.min_mover_clearance_m,
            "contacts_at_rest": self.contacts_at_rest,
            "mover_wait_s": self.mover_wait_s,
            "global_paths": self.global_paths,
            "trajectory": {name: getattr(self, name) for name in _Recorder.columns},
        }
        return to_jsonable(record)

    def __repr__(self) -> str:
        return (
            f"<SimulationResult {self.status.value}: {self.sim_time_s:.1f} s simulated "
            f"(planned {self.planned_time_s:.1f} s), {self.driven_length_m:.2f} m driven, "
            f"{self.replans} replans, min clearance {self.min_clearance_m:.3f} m>"
        )


class Simulation:
    """One run of the drive-and-replan loop (see the module docstring); :func:`simulate` runs it.

    The parameters are those of :func:`simulate`. Build it, then either :meth:`run` it to the end
    or call :meth:`step` (which returns the final status once the run is over) and look at
    :attr:`mode`, :attr:`recovery`, :attr:`pose` in between.

    Attributes
    ----------
    known : GridMap
        What the robot knows now (its initial map plus what it sensed).
    field : ClearanceField
        Clearance of :attr:`known`.
    reference : ReferencePath or None
        The curve it tracks (None before the first plan succeeded).
    recovery : Recovery
        The stall detector's state.
    mode : Mode
        The mode of the last control period.
    t_s : float
        Simulated time, seconds.
    """

    def __init__(
        self,
        known_map: GridMap,
        start: Cell,
        goal: Cell,
        *,
        true_map: GridMap | None = None,
        robot: Robot | None = None,
        dwa: DWAParams | None = None,
        params: SimParams | None = None,
        planner: str = "astar",
        planner_options: dict[str, Any] | None = None,
        movers: tuple[MovingObstacle, ...] | list[MovingObstacle] | None = None,
    ) -> None:
        self._wall0 = time.perf_counter()
        if movers is not None and not isinstance(movers, (list, tuple)):  # one mover, or a number
            raise InvalidParameter(
                f"movers must be a list of petropath.local.MovingObstacle, got {type(movers).__name__}", field="movers"
            )
        self.movers = tuple(movers) if movers is not None else ()
        for k, m in enumerate(self.movers):
            if not isinstance(m, MovingObstacle):
                raise InvalidParameter(
                    f"movers[{k}] must be a petropath.local.MovingObstacle, got {type(m).__name__}", field="movers"
                )
        self.robot = Robot() if robot is None else robot
        # by type, not truthiness: {} or 0 ran with the defaults, a dict of options was an AttributeError
        for name, value, kind in (("dwa", dwa, DWAParams), ("params", params, SimParams)):
            if value is not None and not isinstance(value, kind):
                raise InvalidParameter(
                    f"{name} must be a petropath.local.{kind.__name__}, got {type(value).__name__}", field=name
                )
        self.dwa = DWAParams() if dwa is None else dwa
        self.params = SimParams() if params is None else params
        self.dwa.check_robot(self.robot)
        limit_s = self.params.time_limit_s
        if limit_s is not None and limit_s / self.dwa.dt_s > _MAX_PERIODS * (1 + 1e-12):
            raise InvalidParameter(
                f"time_limit_s / dt_s must be at most {_MAX_PERIODS:,} control periods (a day at 0.1 s), got "
                f"{limit_s:g} s / {self.dwa.dt_s:g} s = {limit_s / self.dwa.dt_s:,.0f}",
                field="time_limit_s",
            )
        #: a robot that cannot pivot tracks a route with reversing (see :meth:`_plan_route`)
        self.car = self.robot.min_turn_radius_m > 0
        if self.car and not self.params.track_trajectory:
            raise InvalidParameter(
                "a robot that cannot pivot (min_turn_radius_m > 0) must track its trajectory (track_trajectory=True)"
            )
        if self.car and self.dwa.min_speed_mps > 0:
            raise InvalidParameter(
                "a robot that cannot pivot stops where it changes direction: it needs DWAParams.min_speed_mps = 0"
            )
        self._reverse_robot = reverse_robot(self.robot)
        self.planner = planner
        self.options = dict(planner_options or {})
        check_grid(known_map, "known_map")
        true_map = check_grid(known_map if true_map is None else true_map, "true_map")
        if (true_map.shape, true_map.resolution_m, true_map.origin_m) != (
            known_map.shape,
            known_map.resolution_m,
            known_map.origin_m,
        ):
            raise InvalidMap("true_map must have the known map's shape, resolution and origin")
        self.start = known_map.check_cell(start, "start", InvalidStart)
        self.goal = known_map.check_cell(goal, "goal", InvalidGoal)
        true_map.check_cell(self.start, "start (in the true map)", InvalidStart)
        true_map.check_cell(self.goal, "goal (in the true map)", InvalidGoal)
        self.initial_map = known_map
        self._true_map = true_map
        self.true_field = ClearanceField(true_map)
        self.goal_m = np.array(known_map.cell_to_world(self.goal))

        # obstacles the robot may discover: true obstacles missing from its map
        self._known_blocked = known_map.blocked.copy()
        hidden_rc = np.argwhere(true_map.blocked & ~self._known_blocked)  # (K, 2) rows, cols
        self._hidden_rc = hidden_rc
        self._hidden_xy = known_map.cells_to_world(hidden_rc[:, ::-1]) if len(hidden_rc) else np.zeros((0, 2))
        self._hidden_seen = np.zeros(len(hidden_rc), bool)
        self.sensed = np.zeros(known_map.shape, bool)
        self._set_known(known_map)

        self.global_paths: list[np.ndarray] = []
        self.replan_log: list[tuple[float, str]] = []
        self.t_s = 0.0
        self.p = np.array(known_map.cell_to_world(self.start))
        self.theta = 0.0
        self.v = self.omega = 0.0
        self.mode = Mode.DRIVING
        self.narrow = False
        self.recovery = Recovery(
            self.p.copy(), move_m=min(_STALL_MOVE_M, 0.25 * self.robot.reach_from_rest_m(self.params.stall_s))
        )
        self.recorder = _Recorder()
        self.min_clearance_m = check_start_clearance(true_map, self.start, self.robot, self.dwa, self.true_field)
        self.planned_time_s = self.planned_length_m = float("nan")
        self.reference_kind = "none"
        self.smoothed_plans = 0
        # instants close enough that a dip into a cell centre between two of them is under 1 mm
        speed = max(self.robot.max_speed_mps, self.robot.max_reverse_speed_mps)
        n_true = max(_TRUE_SUBSTEPS, math.ceil(speed * self.dwa.dt_s / chord_limit_m(self.robot.radius_m, 1e-3)))
        self._sub_t = self.dwa.dt_s * np.arange(1, n_true + 1) / n_true
        self._init_movers(speed)
        stop_m = speed * self.dwa.dt_s + self.robot.braking_distance_m(self.robot.max_speed_mps)
        self.sensor_range_m = (
            self.params.sensor_range_m
            if self.params.sensor_range_m is not None
            else max(_SENSOR_RANGE_M, stop_m + self.robot.radius_m + self.dwa.safety_margin_m + 0.5)
        )
        # a mover walking straight at the robot closes in while the robot brakes, so movers are
        # seen that much farther out (a robot braking at 0.1-0.6 m/s^2 was hit by a person who
        # never turned, seen at 1.5-2 m): the fastest one's walk while the robot is three periods
        # late and brakes to rest, and its radius. Static obstacles keep the sensor range.
        stop_s = 3.0 * self.dwa.dt_s + self.robot.max_speed_mps / self.robot.tangential_accel_mps2()[1]
        closing_m = max((m.speed_mps * stop_s + m.radius_m for m in self.movers), default=0.0)
        #: movers within this distance of the robot centre are seen, metres
        self.mover_range_m = (
            self.params.mover_range_m if self.params.mover_range_m is not None else self.sensor_range_m + closing_m
        )
        self._ahead_m = self.dwa.lookahead_m + self.robot.max_speed_mps * self.dwa.dt_s + 0.5
        self._narrow_below_m = self.robot.radius_m + self.dwa.safety_margin_m + self.params.narrow_clearance_m
        self.reference: ReferencePath | None = None
        # a route with reversing is tracked one leg (a run in one direction) at a time
        self.legs: Legs | None = None
        self._route_clearance_m = math.inf
        self._replan_for_stall = False
        self._end: tuple[Status, str] | None = None

        planned, why = self._new_plan(self.start, self.params.start_theta_rad)
        if planned is None:
            self._end = (Status.NO_PATH, why)
        else:
            self.planned_time_s, self.planned_length_m = planned
            self.reference_kind = "trajectory" if self.smoothed_plans else "polyline"
            if self.car:
                if self.params.start_theta_rad is None:
                    self.theta = self._start_heading
            elif self.params.start_theta_rad is None:
                tgt = self.reference.dense[self.reference.lookahead_index(self.dwa.lookahead_m)]
                d = tgt - self.p
                self.theta = float(np.arctan2(d[1], d[0])) if np.hypot(*d) > 1e-9 else 0.0
            if np.hypot(*(self.p - self.goal_m)) <= self.params.goal_tolerance_m:
                self._end = (Status.REACHED, "the start is within the goal tolerance")
        if self.params.start_theta_rad is not None:
            self.theta = float(self.params.start_theta_rad)
        #: the time limit in force (SimParams.time_limit_s, or the automatic one)
        self.time_limit_s = self.params.time_limit_s
        if self.time_limit_s is None:
            planned_s = self.planned_time_s if math.isfinite(self.planned_time_s) else 0.0
            cap_s = min(_AUTO_TIME_CAP_S, _MAX_PERIODS * self.dwa.dt_s)
            self.time_limit_s = min(max(_AUTO_TIME_LIMIT_S, 3.0 * planned_s), cap_s)
        self.recorder.add(0.0, self.p, self.theta, 0.0, 0.0, 0, Mode.DRIVING)
        self._progress = _Progress(self._remaining() if self.reference else 0.0, 0.0)

    # ------------------------------------------------------------------ state helpers
    @property
    def pose(self) -> tuple[float, float, float]:
        """``(x, y, theta)`` now: metres and radians."""
        return float(self.p[0]), float(self.p[1]), self.theta

    @property
    def direction(self) -> int:
        """+1 while the reference is driven forwards, -1 backwards (a leg of a route with reversing)."""
        return 1 if self.legs is None else self.legs.direction

    @property
    def done(self) -> bool:
        """True once the run has ended."""
        return self._end is not None

    def _set_known(self, known: GridMap) -> None:
        self.known = known
        self.field = ClearanceField(known)
        self._check_blocked = known.inflate(self.robot.inflation_m, border_is_obstacle=True).blocked

    def _true_clearance(self, points: np.ndarray) -> np.ndarray:
        return self.true_field.exact(points, _TRUE_CAP_M)

    def _plan_from(self, cell: Cell) -> tuple[GlobalPlan | None, str]:
        return plan_global(
            self.known,
            cell,
            self.goal,
            self.robot,
            extra_clearance_m=self.params.plan_extra_clearance_m,
            planner=self.planner,
            options=self.options,
        )

    def _new_plan(self, cell: Cell, heading_rad: float | None) -> tuple[tuple[float, float] | None, str]:
        """Plan from ``cell`` and make the plan the reference: its travel time (s) and length (m),
        or None and why there is none. ``heading_rad`` is the robot's heading, used by a robot
        that cannot pivot (None: free)."""
        if self.car:
            traj, why = self._plan_route(cell, heading_rad)
            return (None, why) if traj is None else (self._follow_route(traj), why)
        plan, why = self._plan_from(cell)
        return (None, why) if plan is None else (self._follow(plan), why)

    def _plan_route(self, cell: Cell, heading_rad: float | None) -> tuple[Trajectory | None, str]:
        return plan_route(
            self.known,
            cell,
            self.goal,
            self.robot,
            heading_rad=heading_rad,
            extra_clearance_m=self.params.plan_extra_clearance_m,
            margin_m=self.dwa.safety_margin_m,
            planner=self.planner,
            options=self.options,
        )

    def _follow_route(self, traj: Trajectory) -> tuple[float, float]:
        """Make the route ``traj`` (of a robot that cannot pivot) the reference, leg by leg
        (:class:`~petropath.local.reference.Legs`); its travel time (s) and length (m)."""
        self.legs = Legs(self.initial_map, traj, self.robot)
        self.reference = self.legs.reference
        self._route_clearance_m = float(traj.min_clearance_m)
        self._start_heading = float(traj.heading_rad[0])
        self.smoothed_plans += 1
        self.global_paths.append(self.initial_map.world_to_cells(traj.xy_m))
        return float(traj.travel_time_s), float(traj.length_m)

    def _remaining(self) -> float:
        """Distance still to drive along the reference, later legs included, metres."""
        return self.legs.remaining(self.p) if self.legs is not None else self.reference.remaining(self.p)

    def _follow(self, plan: GlobalPlan) -> tuple[float, float]:
        """Make ``plan`` the reference (its trajectory where one can be built); its travel time
        (seconds) and length (metres)."""
        robot = self.robot
        traj = trajectory(self.known, plan.cells, robot) if self.params.track_trajectory else None
        if traj is not None and traj.success:
            speed = desired_speed(traj.speed_mps, traj.curvature_1pm, robot)
            self.reference = ReferencePath(self.initial_map, plan, traj.xy_m, speed, max_speed_mps=robot.max_speed_mps)
            self.smoothed_plans += 1
            planned = float(traj.travel_time_s), float(traj.length_m)
        else:
            self.reference = ReferencePath(self.initial_map, plan, max_speed_mps=robot.max_speed_mps)
            planned = path_travel_time_s(self.known, plan.cells, robot), self.reference.length
        self.global_paths.append(self.reference.cells)
        return planned

    def _init_movers(self, speed_mps: float) -> None:
        """The movers' truth: check instants close enough that two discs closing at the robot's
        and the fastest mover's speed cannot dip more than 1 mm into each other between two;
        the record's counters."""
        self.prediction: MoverPrediction | None = None
        self.min_mover_clearance_m = math.inf
        self.contacts_at_rest = 0
        self.mover_wait_s = 0.0
        self._waiting_for_movers = False
        self._in_contact = np.zeros(len(self.movers), bool)
        if not self.movers:
            return
        closing = speed_mps + max(m.speed_mps for m in self.movers)
        radius = self.robot.radius_m + min(m.radius_m for m in self.movers)
        n = max(_TRUE_SUBSTEPS, math.ceil(closing * self.dwa.dt_s / chord_limit_m(radius, 1e-3)))
        self._mover_t = self.dwa.dt_s * np.arange(0, n + 1) / n  # from the start: a robot may set off touching
        self._mover_r = np.array([m.radius_m for m in self.movers])

    def sense_movers(self) -> MoverPrediction | None:
        """The movers whose disc is within ``mover_range_m`` of the robot centre now and, with
        ``SimParams.mover_line_of_sight``, in its line of sight past the true map's obstacles,
        with their position and velocity: DWA predicts them at constant velocity. They are never
        written into the known map."""
        if not self.movers:
            return None
        seen = MoverPrediction.seen(self.movers, self.t_s, self.p, self.mover_range_m)
        self.prediction = seen.in_sight(self._true_map, self.p) if self.params.mover_line_of_sight else seen
        return self.prediction

    def _check_movers(self, t0_s: float, p0: np.ndarray, theta0: float) -> None:
        """The truth against the movers over the period just driven from ``(p0, theta0)`` at
        ``t0_s``: a contact while the robot moves ends the run (collided: its fault); one at rest
        is counted."""
        tau = self._mover_t
        xs, ys, _ = unicycle_arc(p0[0], p0[1], theta0, self.v, self.omega, tau)
        centres = mover_positions(self.movers, t0_s + tau)  # (M, n, 2)
        gap = np.hypot(centres[..., 0] - xs, centres[..., 1] - ys) - self._mover_r[:, None] - self.robot.radius_m
        touching = (gap < 0).any(axis=1)
        if abs(self.v) <= MOVING_MPS:
            self.contacts_at_rest += int((touching & ~self._in_contact).sum())
            self._in_contact = touching
            return
        self._in_contact = touching
        self.min_mover_clearance_m = min(self.min_mover_clearance_m, float(gap.min()))
        if touching.any():
            k = int(np.argmin(gap.min(axis=1)))
            i = int(np.argmax(gap[k] < 0))
            m = self.movers[k]
            self._end = (
                Status.COLLIDED,
                f"contact with mover {k} ({m.kind}, {m.speed_mps:g} m/s) at t = {t0_s + tau[i]:.2f} s while "
                f"the robot moved at {abs(self.v):.2f} m/s",
            )

    # ------------------------------------------------------------------ the loop's parts
    def sense(self) -> str | None:
        """Add the true obstacles within sensor range to the known map.

        Returns a replan reason when the rest of the global path no longer keeps the robot's
        ``inflation_m`` from what is now known, else None.
        """
        if not len(self._hidden_rc):
            return None
        near = ((self._hidden_xy - self.p) ** 2).sum(axis=1) <= self.sensor_range_m**2
        new = near & ~self._hidden_seen
        if not new.any():
            return None
        self._hidden_seen |= new
        rc = self._hidden_rc[new]
        self.sensed[rc[:, 0], rc[:, 1]] = True
        self._known_blocked[rc[:, 0], rc[:, 1]] = True
        self._set_known(self.initial_map.with_blocked(self._known_blocked))
        if self.legs is not None:  # the route's own promise: what it kept when planned, up to inflation_m
            keep = min(self._route_clearance_m, self.robot.inflation_m)
            if float(self.field.exact(self.legs.ahead_m(), keep + 0.05).min()) < keep - 1e-9:
                return "the route crosses a sensed obstacle"
            return None
        if not path_is_free(self._check_blocked, self.reference.remaining_cells()):
            return "the global path crosses a sensed obstacle"
        return None

    def _progress_check(self, reason: str | None) -> str | None:
        """Project the robot on the reference; the replan reason (``reason`` if one is pending,
        else leaving the path or making no progress). Ends the run (stuck) after too many
        no-progress replans in a row."""
        deviation = self.reference.project(self.p, self._ahead_m)
        if reason is None and deviation > self.params.max_path_deviation_m:
            reason = f"{deviation:.2f} m off the global path"
        prog, params = self._progress, self.params
        remaining = self._remaining()
        # progress is what the robot could make: a quarter of what it drives from rest in the
        # window at most, as for stalls (a robot at 0.01 m/s could not gain 0.1 m in 6 s and
        # ended stuck; one speeding up at 0.01 m/s^2 covers 0.02 m in a 2 s stall window)
        epsilon = min(params.progress_epsilon_m, 0.25 * self.robot.reach_from_rest_m(params.progress_window_s))
        if remaining < prog.best_m - epsilon:
            prog.best_m, prog.t_best_s, prog.misses = remaining, self.t_s, 0
        elif reason is None and self.t_s - prog.t_best_s > params.progress_window_s:
            prog.misses += 1
            if prog.misses > params.max_no_progress_replans:
                self._end = (
                    Status.STUCK,
                    f"no progress for {params.progress_window_s:g} s after {params.max_no_progress_replans} replans",
                )
                return None
            return f"no progress for {params.progress_window_s:g} s"
        return reason

    def replan(self, reason: str, *, restart_progress: bool = True) -> bool:
        """Plan again from the robot's cell on the known map; False (and the run ends stuck)
        when there is no path any more. Without ``restart_progress`` the no-progress clock keeps
        running (a replan at a stall is not progress: otherwise stalls and replans could repeat
        until the time limit)."""
        cur = self.initial_map.world_to_cell((self.p[0], self.p[1]))
        planned, why = self._new_plan(cur, self.theta)
        self.replan_log.append((self.t_s, reason))
        if planned is None:
            self._end = (Status.STUCK, f"{reason}; {why}")
            return False
        self.reference.project(self.p, self.reference.length + 1.0)
        self._progress.best_m = self._remaining()
        if restart_progress:
            self._progress.t_best_s = self.t_s
        return True

    def recover(self) -> Mode:
        """Update the stall detector and the narrow-passage test; decide this period's :class:`Mode`
        (a recovery in force first, then ``narrow``, else ``driving``). A robot that cannot pivot
        replans from its pose at its odd stalls instead of tracking (:meth:`step` does it) and
        backs up at the even ones."""
        ahead = self.reference.clearance_ahead(self.field.clearance_m, self.params.narrow_window_m)
        self.narrow = ahead < self._narrow_below_m
        stalls = self.recovery.stalls
        self.recovery.update(self.p, self.t_s, self.params, self.field)
        if self.car:
            self._car_recovery(stalls)
        mode = self.recovery.mode(self.t_s)
        if mode is None:
            mode = Mode.NARROW if self.narrow else Mode.DRIVING
        return mode

    def _brake_or_switch(self, direction: int) -> DWAChoice | None:
        """A robot that cannot pivot, at the end of a leg or moving against ``direction``: brake
        along the current arc (a car's steering holds), and once at rest take the next leg.
        None when DWA should choose."""
        if self.legs is None:
            return None
        at_cusp = self.legs.at_cusp(self.params.goal_tolerance_m)
        against = self.v * direction < -1e-9
        if not (at_cusp or against):
            return None
        if abs(self.v) > 1e-9:
            # on the arc the yaw rate falls with the speed (omega = v k): brake no harder than
            # the yaw acceleration allows (at full braking it fell 9x faster than the limit)
            k = abs(self.omega / self.v)
            decel = self.robot.tangential_accel_mps2(abs(self.v * self.omega))[1]
            if k > 0:
                decel = min(decel, self.robot.max_yaw_accel_rps2 / k)
            speed = max(0.0, abs(self.v) - decel * self.dwa.dt_s)
            v = math.copysign(speed, self.v)
            return DWAChoice(v, self.omega * v / self.v, 0, 0, float("nan"), np.zeros((0, 2)))
        if at_cusp:  # a leg driven is progress: the stall clock restarts (short legs move little)
            self.legs.advance()
            self.reference = self.legs.reference
            self.omega = 0.0
            self.recovery.anchor_m, self.recovery.anchor_t_s = self.p.copy(), self.t_s
        return None

    def _car_recovery(self, stalls_before: int) -> None:
        """A robot that cannot pivot answers its odd stalls with a route from where it is (pure
        pursuit of the old one is what stalled) and backs up ``_ESCAPE_M`` straight at the even
        ones; the back-up ends once it has got that far."""
        rec = self.recovery
        ahead = np.array([math.cos(self.theta), math.sin(self.theta)])
        if rec.stalls > stalls_before:
            if rec.stalls % 2 == 1:
                rec.until_s = -1.0
                self._replan_for_stall = True
            else:
                rec.escape_to_m = self.p - _ESCAPE_M * ahead
        backing_up = rec.escape_to_m is not None and rec.mode(self.t_s) is Mode.ESCAPING
        if backing_up and float(np.dot(rec.escape_to_m - self.p, ahead)) >= 0.0:
            rec.until_s = self.t_s

    def _command(self, mode: Mode) -> DWAChoice:
        """DWA's choice for this period, with the pursuit command the mode asks for.

        Backwards, DWA and pure pursuit work in the frame of travel: heading turned by pi and
        speed ``-v``, in which reversing is driving forwards (the unicycle's ``x' = v cos theta``
        is the same), at the robot's ``max_reverse_speed_mps``. A robot that cannot pivot escapes
        a stall by backing up straight (Nav2's BackUp recovery) instead of turning on the spot."""
        backing_up = self.car and mode is Mode.ESCAPING
        d = -1 if backing_up else self.direction
        choice = self._brake_or_switch(d)
        if choice is not None:
            return choice
        ref, dwa, params = self.reference, self.dwa, self.params
        robot = self.robot if d == 1 else self._reverse_robot
        pose = self.pose if d == 1 else (self.pose[0], self.pose[1], float(wrap_angle(self.theta + math.pi)))
        v_travel = d * self.v
        target = ref.dense[ref.lookahead_index(dwa.lookahead_at(v_travel, robot.max_speed_mps))]
        n_local = int((robot.max_speed_mps * dwa.horizon_s + dwa.lookahead_m) / ref.step) + 2
        local = ref.dense[max(0, ref.proj - 2) : ref.proj + n_local : 2]
        carrot = ref.dense[ref.lookahead_index(dwa.pursuit_lookahead_m)]
        if mode is Mode.ESCAPING:
            carrot = self.recovery.escape_to_m
        # the reference's desired speed one period ahead caps every sample; a floor of 5 cm/s
        # keeps the robot from stalling where the reference comes to rest (the goal, a pivot)
        cap = min(max(ref.speed_ahead(v_travel * dwa.dt_s), _MIN_CAP_MPS), robot.max_speed_mps)
        # pure pursuit also brakes for the goal (or the leg's end) and slows down in narrow passages
        v_des = min(cap, math.sqrt(2.0 * robot.tangential_accel_mps2()[1] * max(ref.remaining(self.p), 0.0)) + 0.05)
        if self.narrow and not ref.timed:  # a trajectory's profile already knows the passage
            v_des = min(v_des, params.narrow_speed_mps)
        pursuit = pursuit_command(pose, (carrot[0], carrot[1]), v_des, robot)
        aim = self.goal_m if self.legs is None or self.legs.last else ref.dense[-1]
        decide = functools.partial(
            dwa_step,
            pose,
            (v_travel, self.omega),
            self.field,
            (target[0], target[1]),
            local,
            robot,
            dwa,
            pursuit=pursuit,
            # a robot that cannot pivot drives pure pursuit whenever it is admissible (DWA is its
            # safety filter, as Nav2's regulated pure pursuit for car-like robots): DWA's own choice
            # crept at a few mm/s where its path term's 0.1 m steps outweighed its speed term
            track=mode is not Mode.DRIVING or self.car,
            goal_m=(aim[0], aim[1]),
            goal_tolerance_m=params.goal_tolerance_m,
            speed_cap_mps=cap,
        )
        seen = self.prediction
        if seen is None or not len(seen):
            choice = decide()
        else:
            choice = decide(movers=seen)
            # a stop is the movers' doing when DWA, asked again without them, would have driven
            self._waiting_for_movers = abs(choice.v) <= MOVING_MPS and abs(decide().v) > MOVING_MPS
        return choice if d == 1 else dataclasses.replace(choice, v=-choice.v)

    def step(self) -> Status | None:
        """One control period: sense, replan if needed, recover, choose, move, check the truth.

        Returns the final status when the run ends in this period (or had ended), else None.
        """
        if self._end is not None:
            return self._end[0]
        reason = self._progress_check(self.sense())
        if self._end is not None:
            return self._end[0]
        if reason is not None and not self.replan(reason):
            return self._end[0]
        self.mode = self.recover()
        if self._replan_for_stall:
            self._replan_for_stall = False
            if not self.replan("stalled: a route from the robot's pose", restart_progress=False):
                return self._end[0]
        self.sense_movers()
        self._waiting_for_movers = False
        choice = self._command(self.mode)
        self.v, self.omega = choice.v, choice.omega
        if self._waiting_for_movers:
            self.mover_wait_s = round(self.mover_wait_s + self.dwa.dt_s, 9)
        t0, p0, theta0 = self.t_s, self.p, self.theta
        dt = self.dwa.dt_s
        sub_x, sub_y, _ = unicycle_arc(self.p[0], self.p[1], self.theta, self.v, self.omega, self._sub_t)
        nx, ny, nth = unicycle_arc(self.p[0], self.p[1], self.theta, self.v, self.omega, dt)
        self.p = np.array([float(nx), float(ny)])
        self.theta = float(wrap_angle(float(nth)))
        self.t_s = round(self.t_s + dt, 9)
        self.recorder.add(self.t_s, self.p, self.theta, self.v, self.omega, choice.admissible, self.mode)
        # the truth: exact clearance along the period's arc
        c = float(self._true_clearance(np.column_stack([sub_x, sub_y])).min())
        self.min_clearance_m = min(self.min_clearance_m, c)
        if c < self.robot.radius_m:
            why = f"true clearance {c:.3f} m < radius {self.robot.radius_m:g} m at t = {self.t_s:.1f} s"
            self._end = (Status.COLLIDED, why)
        elif self.movers:
            self._check_movers(t0, p0, theta0)
        if self._end is None:
            if np.hypot(*(self.p - self.goal_m)) <= self.params.goal_tolerance_m:
                self._end = (Status.REACHED, f"reached the goal in {self.t_s:.1f} s")
            elif self.t_s >= self.time_limit_s - 1e-9:
                self._end = (Status.TIMEOUT, f"time limit {self.time_limit_s:g} s reached")
        return None if self._end is None else self._end[0]

    def run(self, progress: Callable[[float], None] | None = None) -> SimulationResult:
        """Step until the run ends and return its record; ``progress`` (optional) is called with
        the fraction of the time limit simulated, about once per simulated second."""
        every = max(1, int(round(1.0 / self.dwa.dt_s)))
        wall = self.params.wall_limit_s
        n = 0
        while self.step() is None:
            n += 1
            if progress is not None and n % every == 0:
                progress(self.t_s / self.time_limit_s)
            if wall is not None and time.perf_counter() - self._wall0 >= wall:
                why = f"wall-clock limit {wall:g} s reached after {self.t_s:.1f} s simulated"
                self._end = (Status.TIMEOUT, why)
                break
        return self.result()

    def _why_slow(self) -> str:
        """What held a run that timed out or got stuck back, when the record alone can tell: the
        time it stood for people and carts, and a braking limit that caps its speed (DWA admits
        only a speed it can brake from within its horizon: ``v <= 2 d (horizon - dt)``)."""
        notes = []
        if self.mover_wait_s > 0:
            notes.append(f"it stood {self.mover_wait_s:.1f} s for people and carts")
        decel, dwa = self.robot.tangential_accel_mps2()[1], self.dwa
        cap = 2.0 * decel * (dwa.horizon_s - dwa.dt_s)
        if cap < 0.5 * self.robot.max_speed_mps:
            notes.append(
                f"its braking ({decel:g} m/s^2) lets it drive at most {cap:.3g} m/s within DWA's "
                f"{dwa.horizon_s:g} s horizon"
            )
        return "".join(f"; {n}" for n in notes)

    def result(self) -> SimulationResult:
        """The record of the run so far (its status is the final one only once it ended)."""
        status, reason = self._end if self._end is not None else (Status.TIMEOUT, "not finished")
        if status in (Status.TIMEOUT, Status.STUCK):
            reason += self._why_slow()
        return SimulationResult(
            status=status,
            reason=reason,
            **self.recorder.arrays(),
            collided=status is Status.COLLIDED,
            min_clearance_m=self.min_clearance_m,
            robot_radius_m=self.robot.radius_m,
            replans=len(self.replan_log),
            replan_log=list(self.replan_log),
            global_paths=list(self.global_paths),
            global_paths_m=[self.initial_map.cells_to_world(c) for c in self.global_paths],
            sensed=self.sensed.copy(),
            start=self.start,
            goal=self.goal,
            sim_time_s=self.t_s,
            wall_time_s=time.perf_counter() - self._wall0,
            planned_time_s=self.planned_time_s,
            planned_length_m=self.planned_length_m,
            reference=self.reference_kind,
            smoothed_plans=self.smoothed_plans,
            stalls=self.recovery.stalls,
            robot=self.robot,
            dwa=self.dwa,
            # the record says the ranges used, also when the defaults chose them (a replay is the same)
            params=dataclasses.replace(
                self.params, sensor_range_m=self.sensor_range_m, mover_range_m=self.mover_range_m
            ),
            planner=self.planner,
            movers=self.movers,
            min_mover_clearance_m=self.min_mover_clearance_m,
            contacts_at_rest=self.contacts_at_rest,
            mover_wait_s=self.mover_wait_s,
        )


def check_start_clearance(
    true_map: GridMap,
    start: Cell,
    robot: Robot | None = None,
    dwa: DWAParams | None = None,
    field: ClearanceField | None = None,
) -> float:
    """The robot's clearance at ``start`` in ``true_map`` (metres from its centre to the nearest
    blocked cell centre), or :class:`~petropath.errors.InvalidStart` when a simulation could not
    start there: the disc overlaps an obstacle or the map's edge, or keeps less than DWA's hard
    margin (``min(dwa.safety_margin_m, HARD_MARGIN_M)``) from it.

    :class:`Simulation` checks this itself; callers that do work before simulating (placing
    temporary obstacles) call it first, so a bad start is the first thing they report.
    ``field``: the map's :class:`ClearanceField` when built already.
    """
    robot = Robot() if robot is None else robot
    dwa = DWAParams() if dwa is None else dwa
    start = true_map.check_cell(start, "start", InvalidStart)
    field = ClearanceField(true_map) if field is None else field
    clearance_m = float(field.exact(np.array([true_map.cell_to_world(start)], float), _TRUE_CAP_M)[0])
    # a start on its radius is refused too: DWA's roll-out points keep a hard floor (radius + up to
    # 5 mm) that covers the motion between them, and from inside it nothing does (a start exactly
    # on its radius at the map's edge drove 0.06 mm into it in 5 of 12 headings)
    floor_m = robot.radius_m + min(dwa.safety_margin_m, HARD_MARGIN_M)
    if clearance_m < floor_m:  # below the radius it was run, and collided at t = 0.1 s
        raise InvalidStart(
            f"start {start}: the robot's disc ({robot.radius_m:g} m) overlaps an obstacle or the "
            f"map's edge there, or keeps less than {floor_m - robot.radius_m:.3g} m from it "
            f"({clearance_m:.4f} m from the nearest blocked cell centre)",
            field="start",
        )
    return clearance_m


def simulate(
    known_map: GridMap,
    start: Cell,
    goal: Cell,
    *,
    true_map: GridMap | None = None,
    robot: Robot | None = None,
    dwa: DWAParams | None = None,
    params: SimParams | None = None,
    planner: str = "astar",
    planner_options: dict[str, Any] | None = None,
    progress: Callable[[float], None] | None = None,
    movers: tuple[MovingObstacle, ...] | list[MovingObstacle] | None = None,
) -> SimulationResult:
    """Plan globally on ``known_map`` and drive the plan with DWA through ``true_map``.

    Parameters
    ----------
    known_map : GridMap
        What the robot knows at the start (fixed obstacles): the global planner's map.
    start, goal : (int, int)
        Cells ``(x, y)``; must be free in both maps.
    true_map : GridMap, optional
        The world as it is: fixed plus temporary obstacles, same shape and geometry as
        ``known_map``. Default ``known_map`` (nothing unexpected).
    robot : Robot, optional
        Size and limits (default :class:`petropath.Robot()`); the global plan keeps its
        ``inflation_m`` (:mod:`petropath.local.reference`).
    dwa : DWAParams, optional
        Local planner parameters; ``dwa.dt_s`` is also the simulation step.
    params : SimParams, optional
        Sensing, goal tolerance, time limit, progress, replanning and recovery rules.
    planner : str
        Registered global planner (default ``astar``).
    planner_options : dict, optional
        Extra keyword options for :func:`petropath.plan`.
    progress : callable, optional
        Called with the fraction of ``params.time_limit_s`` simulated so far, about once per
        simulated second (for job progress).
    movers : sequence of MovingObstacle, optional
        People and carts walking their routes (:mod:`petropath.local.movers`), ignoring the
        robot. Seen within ``sensor_range_m``, predicted at constant velocity by DWA, never
        written into the known map. A contact while the robot moves ends the run ``collided``;
        one at rest is counted (``contacts_at_rest``). None or empty: the run is bit for bit
        the one without movers.

    Returns
    -------
    SimulationResult
        The trajectory, status, clearance, replans, global paths, planned and driven time.

    Raises
    ------
    InvalidMap
        When the maps differ in shape, resolution or origin.
    InvalidStart, InvalidGoal
        When the start or goal is off the map or blocked in either map.
    InvalidParameter, UnknownPlanner
        For bad parameters or planner names.
    """
    return Simulation(
        known_map,
        start,
        goal,
        true_map=true_map,
        robot=robot,
        dwa=dwa,
        params=params,
        planner=planner,
        planner_options=planner_options,
        movers=movers,
    ).run(progress)
