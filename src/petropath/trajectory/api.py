"""The two entry points: :func:`plan_trajectory` (plan for the robot, then smooth and time) and
:func:`trajectory` (smooth and time a path from any planner)."""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable
from typing import Any

import numpy as np

from petropath._validate import check_flag, check_number
from petropath.api import plan
from petropath.errors import InvalidGoal, InvalidParameter, InvalidStart
from petropath.maps.grid import Cell, GridMap, check_grid
from petropath.planners.registry import get_planner, make_params
from petropath.planners.result import PlanResult, Status
from petropath.robot import Robot, as_robot
from petropath.trajectory.clearance import polyline_clearance
from petropath.trajectory.curve import Curve, Line
from petropath.trajectory.result import Trajectory
from petropath.trajectory.rounding import parts_clearance, pivot_curve, round_corners
from petropath.trajectory.shortcut import shortcut
from petropath.trajectory.timing import sample, time_curve

__all__ = ["plan_trajectory", "trajectory", "path_clearance_m", "default_planner", "DEFAULT_PLANNER", "MAX_CLEARANCE_M"]

#: the planner :func:`plan_trajectory` uses unless told otherwise: the shortest any-angle path
DEFAULT_PLANNER = "any_angle"
#: ... and on a map with a cost layer, which ``any_angle`` and ``theta_star`` (length only) refuse:
#: exact A* over the cost layer, whose path the trajectory then tightens and rounds
DEFAULT_COST_PLANNER = "astar"
#: the largest ``clearance_m`` :func:`trajectory` accepts, metres (a kilometre beyond any plant;
#: 1e20 m once overflowed the clearance kernels' cell indices and was reported as met)
MAX_CLEARANCE_M = 1e6
#: how far apart consecutive samples may be, in cells
_SPACING_CELLS = 0.5
#: a point of a straight segment inside a free cell of a map inflated by ``r`` is at least
#: ``r - sqrt(2) / 2`` cells from a blocked centre: the worst case of the inflated plan
_HALF_DIAGONAL = math.sqrt(0.5)


def default_planner(grid: GridMap) -> str:
    """The planner :func:`plan_trajectory` uses on ``grid`` when none is named:
    :data:`DEFAULT_PLANNER`, or :data:`DEFAULT_COST_PLANNER` on a map with a cost layer."""
    return DEFAULT_COST_PLANNER if grid.has_cost else DEFAULT_PLANNER


def _robot(robot: Robot | None) -> Robot:
    return as_robot(robot)


def _curve_clearance(blocked: np.ndarray, curve: Curve, start_reach: float) -> float:
    """Smallest distance (cells) from the curve to a blocked centre (``inf`` if none): exact on
    lines and arcs, a lower bound within 0.01 cells on clothoid ramps."""
    if not blocked.any():
        return math.inf
    reach = max(start_reach, 1.0)
    limit = math.hypot(*blocked.shape) + 1.0
    while True:
        best = parts_clearance(blocked, curve.parts, reach)
        # a ramp's bound, min(d, reach + h) - h, can round to just below reach when nothing is
        # within it: that is not a distance found, so search wider
        if best < reach * (1.0 - 1e-9) or reach > limit:
            return float(best)
        reach *= 4.0


def _to_world(grid: GridMap, samples: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    # cell frame: y down; world frame: y up, so headings and curvatures change sign
    return {
        "xy_m": grid.cells_to_world(samples["xy"]),
        "heading_rad": np.arctan2(-np.sin(samples["heading"]), np.cos(samples["heading"])),
        "curvature_1pm": -samples["curvature"] / grid.resolution_m,
        "t_s": samples["t_s"],
        "speed_mps": samples["speed_mps"],
    }


def _build(
    grid: GridMap,
    path: np.ndarray,
    robot: Robot,
    clearance_m: float,
    plan_result: PlanResult | None,
    shortcuts: bool = True,
    reversing: Callable[[], tuple[Curve | None, str]] | None = None,
    start_heading: float | None = None,
) -> Trajectory:
    """Round and time ``path``; where no corner rounding works, a robot that cannot pivot takes
    ``reversing()`` (a Hybrid A* route between the path's ends), if given."""
    from petropath.metrics import simplify_collinear  # metrics -> motion -> trajectory: import late

    res = grid.resolution_m
    pts = simplify_collinear(np.asarray(path, float).reshape(-1, 2))
    if len(pts) == 0:
        return Trajectory.failed(Status.NO_PATH, "the path is empty", robot, plan_result)
    need = clearance_m / res
    blocked = grid.blocked
    got = polyline_clearance(blocked, pts, max(need, robot.inflation_m / res) + 1.0)
    if got < need - 1e-9:
        return Trajectory.failed(
            Status.NO_PATH,
            f"the path passes {got * res:.3f} m from an obstacle cell centre, closer than the "
            f"{clearance_m:g} m the robot needs",
            robot,
            plan_result,
            got * res,
        )
    # a fixed start heading: Hybrid A* below, unless start and goal coincide (any heading is fine there)
    candidates = [pts] if start_heading is None or len(pts) == 1 else []
    if shortcuts and len(pts) > 2 and candidates:
        # keep what the path keeps (at most the robot's safety band): shortcuts never go closer
        keep_cells = max(need, min(robot.inflation_m / res, got))
        taut = simplify_collinear(shortcut(blocked, pts, keep_cells - 1e-9))  # a path back to its start: one point
        # a shortcut may cross a slow zone the path went around: with a cost layer both are
        # timed and the faster one kept
        candidates = [taut, pts] if grid.has_cost and len(taut) < len(pts) else [taut]
    best, refusal = None, ""
    for cand in candidates:
        curve, note = round_corners(blocked, cand, robot, res, need)
        if curve is None:  # a corner the robot can neither round nor pivot on
            refusal = refusal or note
            continue
        options = [(curve, note)]
        if robot.min_turn_radius_m == 0 and curve.parts and len(cand) > 2:
            # a robot slow to change its yaw rate can be faster stopping at every corner than
            # taking the bends: never slower than driving the polyline as it is
            pivots = f"stops and pivots at all {len(cand) - 2} corners (faster than the bends)"
            options.append((pivot_curve(cand), pivots))
        for c, n in options:
            timed = time_curve(c, robot, res, grid.cost) if c.parts else None
            if best is None or (timed is not None and timed.total_time_s < best[2].total_time_s - 1e-12):
                best = (c, n, timed)
    if best is None and reversing is not None and robot.min_turn_radius_m > 0:
        # a corner too tight for the robot's smallest bend: look for a route with reversing
        curve, note = reversing()
        if curve is None:
            refusal = f"{refusal}; {note}" if refusal else note
        else:
            best = (curve, note, time_curve(curve, robot, res, grid.cost) if curve.parts else None)
    if best is None:
        return Trajectory.failed(Status.NO_PATH, refusal, robot, plan_result)
    curve, note, timed = best
    if timed is None:  # start == goal
        xy = grid.cells_to_world(pts[:1])
        z = np.zeros(1)
        clear0 = _point_clearance(blocked, pts[0]) * res
        heading = z.copy() if start_heading is None else np.array([-start_heading])  # back to the world frame
        return Trajectory(
            Status.SUCCESS,
            "start and goal coincide",
            z,
            xy,
            heading,
            z.copy(),
            z.copy(),
            0.0,
            0.0,
            clear0,
            0,
            plan_result,
            robot,
        )
    world = _to_world(grid, sample(timed, _SPACING_CELLS * res, res))
    return Trajectory(
        Status.SUCCESS,
        note,
        world["t_s"],
        world["xy_m"],
        world["heading_rad"],
        world["speed_mps"],
        world["curvature_1pm"],
        timed.total_time_s,
        curve.length * res,
        _curve_clearance(blocked, curve, need + 2.0) * res,
        curve.stops,
        plan_result,
        robot,
    )


def _reversing_route(
    grid: GridMap,
    start: np.ndarray,
    goal: np.ndarray,
    robot: Robot,
    need: float,
    start_heading: float | None,
    time_limit_s: float,
) -> tuple[Curve | None, str]:
    """A Hybrid A* route (:func:`petropath.trajectory.hybrid.reversing_route`) keeping the
    robot's safety band if one does, else only its radius (``need`` cells); the obstacles'
    distance transform is kept with the map."""
    from petropath.trajectory.hybrid import obstacle_edt, reversing_route

    res = grid.resolution_m
    wide = max(need, robot.inflation_m / res)
    clearances = (wide, need) if wide > need else (need,)
    edt = grid.derived("hybrid_obstacle_edt", lambda g: obstacle_edt(g.blocked))
    return reversing_route(
        grid.blocked, start, goal, robot, res, clearances, start_heading, grid.cost, edt, time_limit_s
    )


def _point_clearance(blocked: np.ndarray, p: np.ndarray) -> float:
    if not blocked.any():
        return math.inf
    rows, cols = np.nonzero(blocked)
    return float(np.hypot(cols - p[0], rows - p[1]).min())


def path_clearance_m(grid: GridMap, path: np.ndarray) -> float:
    """Exact smallest distance (m) from the polyline ``path`` (cells) to a blocked cell centre of
    ``grid`` (``inf`` on a map without obstacles, ``nan`` for an empty path)."""
    pts = grid.check_path(path)
    if len(pts) == 0:
        return math.nan
    if len(pts) == 1:
        return _point_clearance(grid.blocked, pts[0]) * grid.resolution_m
    parts = tuple(Line((a[0], a[1]), (b[0], b[1])) for a, b in zip(pts[:-1], pts[1:], strict=True))
    return _curve_clearance(grid.blocked, Curve(parts, (0.0,) * (len(parts) + 1)), 2.0) * grid.resolution_m


def trajectory(
    grid: GridMap,
    path: np.ndarray,
    robot: Robot | None = None,
    *,
    clearance_m: float | None = None,
    shortcuts: bool = True,
) -> Trajectory:
    """Round the corners of ``path`` and time it for ``robot``: a drivable, timed trajectory.

    Parameters
    ----------
    grid : GridMap
        The map the robot drives on (obstacles *not* inflated for the robot: the clearance is
        measured to its blocked cells).
    path : array_like, shape (N, 2)
        Vertices ``(x, y)`` in cells, e.g. ``PlanResult.path`` of any planner.
    robot : Robot, optional
        Default ``Robot()``.
    clearance_m : float, optional
        Smallest distance every point of the curve keeps from every blocked cell centre, metres,
        in [0, :data:`MAX_CLEARANCE_M`] (1e6; a boolean is refused); default ``robot.radius_m``
        (the robot's disc never covers an obstacle centre).
    shortcuts : bool
        First pull the path taut (:mod:`petropath.trajectory.shortcut`): a vertex is skipped
        where the straight segment past it keeps as much distance from the obstacles as the path
        itself does (at most ``robot.inflation_m``). On a map with a cost layer the path with and
        without shortcuts are both timed and the faster is kept (a shortcut may cross a slow
        zone). False: round the path's own corners only.

    Returns
    -------
    Trajectory
        ``success``, or ``no_path`` with the reason when the path itself comes closer to an
        obstacle than ``clearance_m``, or a corner can be neither rounded nor pivoted on.

    Raises
    ------
    InvalidMap, InvalidParameter
        ``grid`` not a GridMap; ``path`` not finite numbers (booleans and strings refused) in an
        (N, 2) array on the map; ``clearance_m`` not a number in [0, :data:`MAX_CLEARANCE_M`];
        ``shortcuts`` not a boolean; ``robot`` not a Robot. Each names its field.

    Notes
    -----
    After the optional shortcuts, corners get the largest bend that fits, a clothoid ramp, a
    circular arc and a ramp back (:mod:`petropath.trajectory.rounding`: the curvature is
    continuous), the clearance is checked on the bends and segments (exactly on lines and arcs,
    a lower bound within 0.01 cells on ramps); where no bend fits the robot stops and pivots. The
    speed profile is the time-optimal one under per-piece limits
    (:mod:`petropath.trajectory.timing`): speed, acceleration, braking, lateral acceleration, yaw
    rate and yaw acceleration, the friction circle when the robot has one, and the cost layer's
    speed zones, from rest to rest.
    """
    check_grid(grid)
    robot = _robot(robot)
    if clearance_m is None:
        clear = robot.radius_m
    else:
        clear = float(check_number("clearance_m", clearance_m, lo=0, hi=MAX_CLEARANCE_M))
    return _build(grid, grid.check_path(path), robot, clear, None, check_flag("shortcuts", shortcuts))


def plan_trajectory(
    grid: GridMap,
    start: Cell,
    goal: Cell,
    *,
    robot: Robot | None = None,
    planner: str | None = None,
    shortcuts: bool = True,
    start_heading_rad: float | None = None,
    reversing_time_limit_s: float = 10.0,
    **options: Any,
) -> Trajectory:
    """Plan the route for ``robot`` and return its smooth, timed trajectory.

    A robot that cannot pivot (``min_turn_radius_m > 0``) and meets a corner too tight for its
    smallest bend gets a route with reversing where it needs one, from a Hybrid A* search
    (:mod:`petropath.trajectory.hybrid`), and so does every such robot given
    ``start_heading_rad`` (its heading at the start, radians counter-clockwise from +x in the
    world frame; by default the robot starts facing along the route).

    Plans with ``planner`` (any registered name, default :func:`default_planner`: ``any_angle``,
    or ``astar`` on a map with a cost layer; ``options`` are its parameters) on ``grid``
    inflated by ``robot.inflation_m`` (radius plus safety), then (with ``shortcuts``) pulls the
    path taut, rounds and times it as :func:`trajectory` does, keeping ``robot.radius_m`` from the
    original map's obstacles.

    A straight segment through the free cells of a map inflated by ``r`` can pass up to
    ``sqrt(2)/2`` cells closer than ``r`` to an obstacle centre; on the rare path where that eats
    the whole safety band, the route is planned once more on the map inflated by
    ``radius_m + sqrt(2)/2`` cells, which rules it out; when that map closes the passage (or the
    start), the default planner's route is the 8-connected optimum (``astar``) on the first map,
    rounded the same way, and the reason says so. A planner asked for by name is not replaced:
    its refusal is the first map's.

    ``reversing_time_limit_s`` (seconds, in [0, 3600], 0: none) bounds the Hybrid A* searches
    for a route with reversing, all of them together; the planner's own limits are its options.

    Returns
    -------
    Trajectory
        With :attr:`Trajectory.plan` the planner's result; ``no_path`` when the start or the goal
        is within ``inflation_m`` of an obstacle or the planner finds no path.

    Raises
    ------
    InvalidStart, InvalidGoal
        A start or goal off the map or inside an obstacle.
    UnknownPlanner, InvalidParameter
        An unknown planner, a bad option, a robot that is not a :class:`~petropath.Robot`,
        ``shortcuts`` that is not a boolean, or a ``start_heading_rad`` that is not a finite
        number or is given for a robot that pivots.
    """
    check_grid(grid)
    robot = _robot(robot)
    shortcuts = check_flag("shortcuts", shortcuts)
    reversing_time_limit_s = check_number("reversing_time_limit_s", reversing_time_limit_s, lo=0, hi=3600)
    heading_cells = None
    if start_heading_rad is not None:
        check_number("start_heading_rad", start_heading_rad, lo=-1e6, hi=1e6)
        if robot.min_turn_radius_m == 0:
            raise InvalidParameter(
                "start_heading_rad is for a robot that cannot pivot (min_turn_radius_m > 0); "
                "one that can turns in place to face its route",
                field="start_heading_rad",
            )
        heading_cells = -float(start_heading_rad)  # the cell frame's y axis points down
    start = grid.check_cell(start, "start", InvalidStart)
    goal = grid.check_cell(goal, "goal", InvalidGoal)
    chosen = planner is not None
    planner = default_planner(grid) if planner is None else planner
    res = grid.resolution_m
    # (inflation, planner) in turn until one gives a trajectory: the map inflated by radius plus
    # safety; if that path's straight segments come too close (see above), the stricter map; and,
    # for the default planner, the 8-connected optimum on the first map, whose unit moves keep
    # nearer their free cell centres (a passage the stricter map closes can still be driven:
    # 17 of 6,200 random queries the default refused, astar drove)
    attempts = [(robot.inflation_m, planner)]
    worst_case = robot.radius_m + _HALF_DIAGONAL * res
    if worst_case > robot.inflation_m:
        attempts.append((worst_case, planner))
    if not chosen and planner != "astar" and len(attempts) > 1:
        attempts.append((robot.inflation_m, "astar"))
    out: Trajectory | None = None
    # the route with reversing depends on the ends, not on the path: a second inflation's pass
    # reuses the first's search (it ran again: 5 s of a 10 s refusal on a 10 m map)
    reversing = functools.cache(
        functools.partial(
            _reversing_route, grid, np.array(start, float), np.array(goal, float), robot, robot.radius_m / res,
            heading_cells, reversing_time_limit_s,
        )
    )  # fmt: skip
    for k, (inflation, name) in enumerate(attempts):
        inflated = grid.inflate(inflation)
        ends = [(what, cell) for what, cell in (("start", start), ("goal", goal)) if inflated.blocked[cell[1], cell[0]]]
        if ends:
            if k > 0:  # a later attempt's stricter map: the first attempt's refusal stands
                continue
            make_params(get_planner(planner), None, **options)  # bad options raise all the same
            what, cell = ends[0]
            return Trajectory.failed(
                Status.NO_PATH,
                f"the {what} {cell} is within {inflation:g} m of an obstacle (the robot's radius plus safety)",
                robot,
                None,
            )
        # the plan's own metrics (its travel time) are for this robot, not the default one
        got = plan(inflated, start, goal, name, **(options if name == planner else {}))
        result = dataclasses.replace(got, robot=robot)
        if not result.success:
            if k > 0:
                continue
            return Trajectory.failed(result.status, result.reason, robot, result)
        built = _build(grid, result.path, robot, robot.radius_m, result, shortcuts, reversing, heading_cells)
        if built.success:
            if out is not None and name != planner:  # say why the route is not the default planner's
                why = out.reason.replace("the path", f"the {planner} path", 1)
                built = dataclasses.replace(built, reason=f"{built.reason} (planned with {name}: {why})")
            return built
        out = out or built  # the first refusal is the one about the map the robot asked for
    assert out is not None
    return out
