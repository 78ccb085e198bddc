"""Drive the robot along a global plan with DWA while temporary obstacles appear: :func:`simulate`.

The loop follows the paper's proposal (its Fig. 12): plan globally on the map the robot knows,
then let the dynamic window planner drive between the path's vertices. The *true* map may hold
temporary obstacles the global planner never saw. Every control period the robot

1. senses the true obstacles within ``sensor_range_m`` of its centre (a distance test on cell
   centres, vectorised) and adds them to its known map;
2. replans globally on the updated known map when the remaining global path now crosses a
   sensed obstacle (inflated by radius + safety margin), when it has drifted more than
   ``max_path_deviation_m`` from the path, or when it has made no progress for
   ``progress_window_s``;
3. picks ``(v, omega)`` with :func:`~petropath.local.dwa.dwa_step` on the known map and moves
   along the exact unicycle arc for ``dt_s``. Where the path ahead is narrow (a cell under it
   within ``narrow_window_m`` has a clearance below radius + margin + ``narrow_clearance_m``),
   and for a while after DWA stalls, it drives the pure-pursuit command towards the path's
   carrot instead whenever the same collision test admits it (every other stall it first
   escapes up the clearance gradient);
4. checks the true map. **Collision** means: at one of ``5`` evenly spaced instants of the
   period's arc (its end included) the exact distance from the robot centre to the nearest
   blocked cell centre of the true map (cells outside the map count as blocked) is below the
   robot radius, i.e. the robot disc contains a blocked cell centre. Blocked cells are modelled
   by their centres, the convention of :meth:`GridMap.inflate` that the global planners'
   inflated maps use; DWA keeps radius + ``safety_margin_m`` on its roll-outs (a hard floor
   of radius + 5 mm), which covers the motion between the sampled instants.

It stops with ``reached`` (within ``goal_tolerance_m`` of the goal), ``collided``, ``stuck`` (no
global path exists any more on what it knows, or no progress despite replanning) or ``timeout``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

import numpy as np
from scipy import ndimage

from petropath._validate import check_number
from petropath.api import plan
from petropath.errors import InvalidGoal, InvalidMap, InvalidStart
from petropath.geometry import path_is_free
from petropath.local.dwa import DWAParams, clearance_at, dwa_step, exact_clearance_at, pursuit_command
from petropath.local.robot import RobotModel, unicycle_arc
from petropath.maps.grid import Cell, GridMap

__all__ = ["SimParams", "SimStatus", "SimulationResult", "simulate"]

_DENSE_STEP_CELLS = 0.5  # spacing of the densified global path, in cells
_STALL_MOVE_M = 0.1  # moving less than this within SimParams.stall_s is a stall
_ESCAPE_M = 0.3  # an escape drives towards the point this far up the clearance gradient
_TRUE_SUBSTEPS = 5  # the true clearance is checked at this many instants per control period
_TRUE_CAP_M = 0.65  # ... exactly up to this distance (bilinear beyond, only for the record)


class SimStatus(StrEnum):
    """How a simulation ended."""

    REACHED = "reached"
    COLLIDED = "collided"
    STUCK = "stuck"
    TIMEOUT = "timeout"

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True)
class SimParams:
    """Parameters of the simulation loop (SI units).

    Parameters
    ----------
    sensor_range_m : float
        True obstacles whose cell centre lies within this distance of the robot centre become
        known, metres, in (0, inf). Keep it above ``max_speed * horizon + radius + margin`` so
        every DWA roll-out stays inside what the robot has sensed. Default 1.5 m.
    goal_tolerance_m : float
        The goal is reached when the robot centre is this close to the goal cell's centre,
        metres, in (0, inf). Default 0.1 m (one cell of the paper's grid).
    time_limit_s : float
        Simulated time limit, seconds, in (0, inf); status ``timeout`` when hit. Default 120 s.
    progress_window_s : float
        No progress means the distance still to drive along the current global path did not
        drop by more than ``progress_epsilon_m`` within this many simulated seconds, in (0, inf).
        Default 6 s.
    progress_epsilon_m : float
        See ``progress_window_s``; metres, in [0, inf). Default 0.1 m.
    max_no_progress_replans : int
        Replans for lack of progress allowed in a row before the status becomes ``stuck``, in
        [0, 1000]. Default 3.
    max_path_deviation_m : float
        Replan when the robot is farther than this from the global path, metres, in (0, inf).
        Default 1.0 m.
    plan_extra_clearance_m : float
        The global planner first tries the known map inflated by radius + safety margin + this
        (metres, in [0, inf)), so the path leaves the DWA room; if that has no path, it plans on
        the map inflated by radius + safety margin only. Default 0.1 m.
    start_theta_rad : float or None
        Initial heading, radians counter-clockwise from +x; ``None`` faces the global path.
    narrow_clearance_m : float
        Narrow-passage mode: while a cell under the global path within ``narrow_window_m``
        ahead has a clearance below radius + safety margin + this (metres, in [0, inf)), the
        robot drives the pure-pursuit command of :func:`~petropath.local.dwa.pursuit_command`
        whenever the dynamic window's collision test admits it (DWA's best score otherwise).
        Default 0.1 m.
    narrow_window_m : float
        See ``narrow_clearance_m``; metres along the path, in (0, inf). Default 1.0 m.
    narrow_speed_mps : float
        Pure-pursuit speed in the narrow-passage mode, m/s, in (0, inf) (at most the robot's
        largest speed is used). Default 0.25 m/s.
    stall_s : float
        Recovery: when the robot has moved less than 0.1 m for this long (seconds, in (0, inf)),
        DWA sits in a local minimum; it then drives in the narrow-passage mode (pure pursuit of
        the global path, rotating on the spot towards it first if needed) for ``stall_track_s``.
        Every second stall is an escape instead: pure pursuit of the point 0.3 m up the known
        clearance gradient (turn away from the nearest obstacle, then drive off). Every command
        still passes the dynamic window's collision test. Default 2 s.
    stall_track_s : float
        See ``stall_s``; seconds, in (0, inf). Default 4 s.

    Raises
    ------
    InvalidParameter
        When a value is out of its range; the message gives the range.
    """

    sensor_range_m: float = 1.5
    goal_tolerance_m: float = 0.1
    time_limit_s: float = 120.0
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

    def __post_init__(self) -> None:
        s = object.__setattr__
        for name in (
            "sensor_range_m",
            "goal_tolerance_m",
            "time_limit_s",
            "progress_window_s",
            "max_path_deviation_m",
            "narrow_window_m",
            "narrow_speed_mps",
            "stall_s",
            "stall_track_s",
        ):
            s(self, name, check_number(name, getattr(self, name), lo=0, lo_open=True))
        for name in ("progress_epsilon_m", "plan_extra_clearance_m", "narrow_clearance_m"):
            s(self, name, check_number(name, getattr(self, name), lo=0))
        s(
            self,
            "max_no_progress_replans",
            check_number("max_no_progress_replans", self.max_no_progress_replans, lo=0, hi=1000, integer=True),
        )
        s(self, "start_theta_rad", check_number("start_theta_rad", self.start_theta_rad, allow_none=True))


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """The record of one simulated run.

    Attributes
    ----------
    status : SimStatus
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
        Simulated seconds.
    wall_time_s : float
        Wall-clock seconds the simulation took (planning included).
    robot, dwa, params : dataclass
        The parameters used.
    planner : str
        The global planner's registry name.
    """

    status: SimStatus
    reason: str
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    v: np.ndarray
    omega: np.ndarray
    n_admissible: np.ndarray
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
    robot: RobotModel
    dwa: DWAParams
    params: SimParams
    planner: str
    extra: dict[str, Any] = field(default_factory=dict)
    """``tracking_steps``: periods driven in the narrow-passage / recovery mode; ``stalls``."""

    @property
    def reached(self) -> bool:
        """True when the robot reached the goal."""
        return self.status is SimStatus.REACHED

    @property
    def xy(self) -> np.ndarray:
        """Driven positions, shape (N, 2), metres."""
        return np.column_stack([self.x, self.y])

    @property
    def driven_length_m(self) -> float:
        """Length of the driven polyline, metres."""
        return float(np.hypot(np.diff(self.x), np.diff(self.y)).sum())

    @property
    def realtime_factor(self) -> float:
        """Simulated seconds per wall-clock second."""
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else float("inf")

    def trajectory_records(self) -> list[dict[str, float]]:
        """The trajectory as a list of ``{"t", "x", "y", "theta", "v", "omega"}`` dicts."""
        cols = (self.t, self.x, self.y, self.theta, self.v, self.omega)
        names = ("t", "x", "y", "theta", "v", "omega")
        return [dict(zip(names, map(float, row), strict=True)) for row in zip(*cols, strict=True)]

    def __repr__(self) -> str:
        return (
            f"<SimulationResult {self.status.value}: {self.sim_time_s:.1f} s simulated, "
            f"{self.driven_length_m:.2f} m driven, {self.replans} replans, "
            f"min clearance {self.min_clearance_m:.3f} m>"
        )


class _GlobalPath:
    """A global path densified for projection and look-ahead, in world metres."""

    def __init__(self, grid: GridMap, cells: np.ndarray, n_core: int | None = None) -> None:
        self.cells = np.asarray(cells).reshape(-1, 2)
        self.n_core = len(self.cells) if n_core is None else n_core  # vertices the planner gave
        self.world = grid.cells_to_world(self.cells)
        seg = np.hypot(*np.diff(self.world, axis=0).T) if len(self.world) > 1 else np.zeros(0)
        s_v = np.concatenate([[0.0], np.cumsum(seg)])
        self.length = float(s_v[-1])
        step = _DENSE_STEP_CELLS * grid.resolution_m
        s = np.arange(0.0, self.length, step)
        s = np.append(s, self.length) if self.length > 0 else np.zeros(1)
        self.s = s
        self.dense = np.column_stack([np.interp(s, s_v, self.world[:, 0]), np.interp(s, s_v, self.world[:, 1])])
        self.vertex_of = np.clip(np.searchsorted(s_v, s, side="right") - 1, 0, len(self.cells) - 1)
        self.step = step
        self.proj = 0
        r = grid.resolution_m
        cols = np.clip(np.floor((self.dense[:, 0] - grid.origin_m[0]) / r).astype(np.intp), 0, grid.width - 1)
        rows = np.clip(
            grid.height - 1 - np.floor((self.dense[:, 1] - grid.origin_m[1]) / r).astype(np.intp), 0, grid.height - 1
        )
        self.dense_rc = (rows, cols)  # the cell under every dense point

    def project(self, p: np.ndarray, ahead_m: float) -> float:
        """Move the projection to the nearest dense point near the last one; return the distance."""
        lo = max(0, self.proj - int(0.5 / self.step))
        hi = min(len(self.dense), self.proj + int(ahead_m / self.step) + 2)
        d = np.hypot(self.dense[lo:hi, 0] - p[0], self.dense[lo:hi, 1] - p[1])
        k = int(np.argmin(d))
        self.proj = lo + k
        return float(d[k])

    def remaining(self, p: np.ndarray) -> float:
        """Distance still to drive: to the projection, then along the path, metres."""
        q = self.dense[self.proj]
        return float(np.hypot(q[0] - p[0], q[1] - p[1]) + self.length - self.s[self.proj])

    def lookahead_index(self, ahead_m: float) -> int:
        return min(len(self.dense) - 1, int(np.searchsorted(self.s, self.s[self.proj] + ahead_m)))

    def clearance_ahead(self, clearance_m: np.ndarray, window_m: float) -> float:
        """Smallest clearance (metres) of the cells under the path from the projection to ``window_m`` ahead."""
        hi = self.lookahead_index(window_m) + 1
        rows, cols = self.dense_rc
        return float(clearance_m[rows[self.proj : hi], cols[self.proj : hi]].min())

    def remaining_cells(self) -> np.ndarray:
        """The planner's vertices from the robot's segment on (an appended goal excluded)."""
        return self.cells[min(self.vertex_of[self.proj], self.n_core - 1) : self.n_core]


def _snap_free(blocked: np.ndarray, cell: Cell, max_cells: float) -> Cell | None:
    """``cell`` if free, else the nearest free cell within ``max_cells``, else None."""
    x, y = cell
    if not blocked[y, x]:
        return cell
    dist, idx = ndimage.distance_transform_edt(blocked, return_indices=True)
    if dist[y, x] > max_cells or not (~blocked).any():
        return None
    return (int(idx[1][y, x]), int(idx[0][y, x]))


def _plan_global(
    known: GridMap,
    start: Cell,
    goal: Cell,
    inflations: list[float],
    planner: str,
    options: dict[str, Any],
    snap_start_cells: float = 5.0,
    snap_goal_cells: float = 3.0,
) -> tuple[np.ndarray | None, int, str]:
    """Try each inflation in turn.

    Returns the path cells (or None), how many of its leading vertices the planner itself gave
    (the goal is appended when it had to be moved to the nearest free cell of the inflated
    map), and a sentence.
    """
    reasons = []
    for infl in inflations:
        g = known.inflate(infl, border_is_obstacle=True)
        s = _snap_free(g.blocked, start, snap_start_cells)
        q = _snap_free(g.blocked, goal, snap_goal_cells)
        if s is None or q is None:
            which = "start" if s is None else "goal"
            reasons.append(f"{which} enclosed at inflation {infl:.2f} m")
            continue
        res = plan(g, s, q, planner, **options)
        if res.success:
            cells = np.asarray(res.path).reshape(-1, 2)
            n_core = len(cells)
            if q != goal:
                cells = np.vstack([cells, np.array([goal], dtype=cells.dtype)])
            return cells, n_core, f"planned with {planner} at inflation {infl:.2f} m"
        reasons.append(f"{res.status.value} at inflation {infl:.2f} m")
    return None, 0, "no global path on the known map (" + "; ".join(reasons) + ")"


def simulate(
    known_map: GridMap,
    start: Cell,
    goal: Cell,
    *,
    true_map: GridMap | None = None,
    robot: RobotModel | None = None,
    dwa: DWAParams | None = None,
    params: SimParams | None = None,
    planner: str = "astar",
    planner_options: dict[str, Any] | None = None,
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
    robot : RobotModel, optional
        Radius and limits (default :class:`RobotModel()`).
    dwa : DWAParams, optional
        Local planner parameters; ``dwa.dt_s`` is also the simulation step.
    params : SimParams, optional
        Sensing, goal tolerance, time limit, progress and replanning rules.
    planner : str
        Registered global planner (default ``astar``); it plans on the known map inflated by
        the robot radius plus margins (see :class:`SimParams`).
    planner_options : dict, optional
        Extra keyword options for :func:`petropath.plan`.

    Returns
    -------
    SimulationResult
        The trajectory, status, clearance, replans and global paths.

    Raises
    ------
    InvalidMap
        When the maps differ in shape, resolution or origin.
    InvalidStart, InvalidGoal
        When the start or goal is off the map or blocked in either map.
    InvalidParameter, UnknownPlanner
        For bad parameters or planner names.
    """
    wall0 = time.perf_counter()
    robot = robot or RobotModel()
    dwa = dwa or DWAParams()
    params = params or SimParams()
    options = dict(planner_options or {})
    if not isinstance(known_map, GridMap):
        raise InvalidMap(f"known_map must be a GridMap, got {type(known_map).__name__}")
    true_map = known_map if true_map is None else true_map
    if not isinstance(true_map, GridMap):
        raise InvalidMap(f"true_map must be a GridMap, got {type(true_map).__name__}")
    if (true_map.shape, true_map.resolution_m, true_map.origin_m) != (
        known_map.shape,
        known_map.resolution_m,
        known_map.origin_m,
    ):
        raise InvalidMap("true_map must have the known map's shape, resolution and origin")
    start = known_map.check_cell(start, "start", InvalidStart)
    goal = known_map.check_cell(goal, "goal", InvalidGoal)
    true_map.check_cell(start, "start (in the true map)", InvalidStart)
    true_map.check_cell(goal, "goal (in the true map)", InvalidGoal)

    dt = dwa.dt_s
    need = robot.radius_m + dwa.safety_margin_m
    inflations = [need + params.plan_extra_clearance_m, need] if params.plan_extra_clearance_m > 0 else [need]
    true_clear = true_map.clearance_m
    goal_m = np.array(known_map.cell_to_world(goal))

    # obstacles the robot may discover: true obstacles missing from its map
    known_blocked = known_map.blocked.copy()
    hidden = true_map.blocked & ~known_blocked
    hidden_rc = np.argwhere(hidden)  # (K, 2) rows, cols
    hidden_xy = known_map.cells_to_world(hidden_rc[:, ::-1]) if len(hidden_rc) else np.zeros((0, 2))
    hidden_seen = np.zeros(len(hidden_rc), bool)
    sensed = np.zeros(known_map.shape, bool)
    known = known_map
    known_clear = known.clearance_m
    check_blocked = known.inflate(need, border_is_obstacle=True).blocked

    global_paths: list[np.ndarray] = []
    replan_log: list[tuple[float, str]] = []
    cells, n_core, why = _plan_global(known, start, goal, inflations, planner, options)

    def _true_clearance(points: np.ndarray) -> np.ndarray:
        return exact_clearance_at(true_map, points, _TRUE_CAP_M, true_clear)

    sub_t = dt * np.arange(1, _TRUE_SUBSTEPS + 1) / _TRUE_SUBSTEPS
    n_narrow = n_stalls = 0
    anchor_p, anchor_t, track_until = np.array(known_map.cell_to_world(start)), 0.0, -1.0
    escape_pt = None
    p = np.array(known_map.cell_to_world(start))
    rec_t, rec_x, rec_y, rec_th, rec_v, rec_w, rec_n = [0.0], [p[0]], [p[1]], [0.0], [0.0], [0.0], [0]
    min_clear = float(_true_clearance(p[None, :])[0])
    t = 0.0

    def finish(status: SimStatus, reason: str) -> SimulationResult:
        return SimulationResult(
            status=status,
            reason=reason,
            t=np.array(rec_t),
            x=np.array(rec_x),
            y=np.array(rec_y),
            theta=np.array(rec_th),
            v=np.array(rec_v),
            omega=np.array(rec_w),
            n_admissible=np.array(rec_n),
            collided=status is SimStatus.COLLIDED,
            min_clearance_m=min_clear,
            robot_radius_m=robot.radius_m,
            replans=len(replan_log),
            replan_log=replan_log,
            global_paths=global_paths,
            global_paths_m=[known_map.cells_to_world(c) for c in global_paths],
            sensed=sensed,
            start=start,
            goal=goal,
            sim_time_s=t,
            wall_time_s=time.perf_counter() - wall0,
            robot=robot,
            dwa=dwa,
            params=params,
            planner=planner,
            extra={"tracking_steps": n_narrow, "stalls": n_stalls},
        )

    if cells is None:
        return finish(SimStatus.STUCK, why)
    path = _GlobalPath(known_map, cells, n_core)
    global_paths.append(path.cells)
    ahead = dwa.lookahead_m + robot.max_speed_mps * dt + 0.5
    n_local = int((robot.max_speed_mps * dwa.horizon_s + dwa.lookahead_m) / path.step) + 2
    if params.start_theta_rad is None:
        tgt = path.dense[path.lookahead_index(dwa.lookahead_m)]
        theta = float(np.arctan2(tgt[1] - p[1], tgt[0] - p[0])) if np.hypot(*(tgt - p)) > 1e-9 else 0.0
    else:
        theta = float(params.start_theta_rad)
    rec_th[0] = theta
    v = w = 0.0
    best_remaining = path.remaining(p)
    t_best = 0.0
    no_progress = 0

    if np.hypot(*(p - goal_m)) <= params.goal_tolerance_m:
        return finish(SimStatus.REACHED, "the start is within the goal tolerance")

    while True:
        # 1. sense
        replan_reason = None
        if len(hidden_rc):
            near = ((hidden_xy - p) ** 2).sum(axis=1) <= params.sensor_range_m**2
            new = near & ~hidden_seen
            if new.any():
                hidden_seen |= new
                rc = hidden_rc[new]
                sensed[rc[:, 0], rc[:, 1]] = True
                known_blocked[rc[:, 0], rc[:, 1]] = True
                known = known_map.with_blocked(known_blocked)
                known_clear = known.clearance_m
                check_blocked = known.inflate(need, border_is_obstacle=True).blocked
                rest = path.remaining_cells()
                if not path_is_free(check_blocked, rest):
                    replan_reason = "the global path crosses a sensed obstacle"
        # 2. where on the path; progress
        deviation = path.project(p, ahead)
        if replan_reason is None and deviation > params.max_path_deviation_m:
            replan_reason = f"{deviation:.2f} m off the global path"
        remaining = path.remaining(p)
        if remaining < best_remaining - params.progress_epsilon_m:
            best_remaining, t_best, no_progress = remaining, t, 0
        elif replan_reason is None and t - t_best > params.progress_window_s:
            no_progress += 1
            if no_progress > params.max_no_progress_replans:
                return finish(
                    SimStatus.STUCK,
                    f"no progress for {params.progress_window_s:g} s after {params.max_no_progress_replans} replans",
                )
            replan_reason = f"no progress for {params.progress_window_s:g} s"
        if replan_reason is not None:
            cur = known_map.world_to_cell((p[0], p[1]))
            cells, n_core, why = _plan_global(known, cur, goal, inflations, planner, options)
            replan_log.append((t, replan_reason))
            if cells is None:
                return finish(SimStatus.STUCK, f"{replan_reason}; {why}")
            path = _GlobalPath(known_map, cells, n_core)
            global_paths.append(path.cells)
            path.project(p, path.length + 1.0)
            best_remaining, t_best = path.remaining(p), t
        # 3. local planning: DWA, or in a narrow passage pure pursuit checked like any DWA sample
        k_tgt = path.lookahead_index(dwa.lookahead_at(v, robot.max_speed_mps))
        target = path.dense[k_tgt]
        local = path.dense[max(0, path.proj - 2) : path.proj + n_local : 2]
        ahead_clear = path.clearance_ahead(known_clear, params.narrow_window_m)
        narrow = ahead_clear < need + params.narrow_clearance_m
        if np.hypot(*(p - anchor_p)) > _STALL_MOVE_M:
            anchor_p, anchor_t = p.copy(), t
        elif t - anchor_t > params.stall_s:
            # DWA stalls in a local minimum: follow the path for a while; if that stalls too,
            # first escape up the clearance gradient (turn on the spot, then drive off)
            track_until, anchor_p, anchor_t = t + params.stall_track_s, p.copy(), t
            n_stalls += 1
            escape_pt = None
            if n_stalls % 2 == 0:
                hs = 0.5 * known_map.resolution_m
                probe = np.array([[p[0] + hs, p[1]], [p[0] - hs, p[1]], [p[0], p[1] + hs], [p[0], p[1] - hs]])
                cx1, cx0, cy1, cy0 = clearance_at(known, probe, known_clear)
                grad = np.array([cx1 - cx0, cy1 - cy0])
                if np.hypot(*grad) > 1e-12:
                    escape_pt = p + _ESCAPE_M * grad / np.hypot(*grad)
        track = narrow or t < track_until
        carrot = path.dense[path.lookahead_index(dwa.pursuit_lookahead_m)]
        if escape_pt is not None and t < track_until:
            carrot = escape_pt
        v_des = robot.max_speed_mps
        if narrow:
            v_des = min(params.narrow_speed_mps, robot.max_speed_mps)
        v_des = min(v_des, float(np.sqrt(2.0 * robot.max_accel_mps2 * max(path.remaining(p), 0.0))) + 0.05)
        pursuit = pursuit_command((p[0], p[1], theta), (carrot[0], carrot[1]), v_des, robot)
        choice = dwa_step(
            (p[0], p[1], theta),
            (v, w),
            known,
            (target[0], target[1]),
            local,
            robot,
            dwa,
            known_clear,
            pursuit=pursuit,
            track=track,
            goal_m=(goal_m[0], goal_m[1]),
            goal_tolerance_m=params.goal_tolerance_m,
        )
        n_narrow += track
        v, w = choice.v, choice.omega
        sub_x, sub_y, _ = unicycle_arc(p[0], p[1], theta, v, w, sub_t)
        nx, ny, nth = unicycle_arc(p[0], p[1], theta, v, w, dt)
        p = np.array([float(nx), float(ny)])
        theta = float((nth + np.pi) % (2 * np.pi) - np.pi)
        t = round(t + dt, 9)
        rec_t.append(t)
        rec_x.append(p[0])
        rec_y.append(p[1])
        rec_th.append(theta)
        rec_v.append(v)
        rec_w.append(w)
        rec_n.append(choice.admissible)
        # 4. check against the truth: exact clearance along the period's arc
        c = float(_true_clearance(np.column_stack([sub_x, sub_y])).min())
        min_clear = min(min_clear, c)
        if c < robot.radius_m:
            return finish(
                SimStatus.COLLIDED, f"true clearance {c:.3f} m < radius {robot.radius_m:g} m at t = {t:.1f} s"
            )
        if np.hypot(*(p - goal_m)) <= params.goal_tolerance_m:
            return finish(SimStatus.REACHED, f"reached the goal in {t:.1f} s")
        if t >= params.time_limit_s - 1e-9:
            return finish(SimStatus.TIMEOUT, f"time limit {params.time_limit_s:g} s reached")
