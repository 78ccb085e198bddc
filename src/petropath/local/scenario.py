"""Temporary obstacles for local-planning experiments: :func:`place_temporary_obstacles`.

The paper's Fig. 12 adds gray "temporary" obstacles that the global planner never saw across
the planned route. This module does the same from a seed: it plans the reference route on the
fixed map by the simulation's planning rule (:mod:`petropath.local.reference`: the robot's
``inflation_m`` plus the extra clearance), then drops square or round blocks of 2-4 robot
diameters on (or near) that route, spread along it, away from the start and goal, and redraws any
block that would leave no way around (the true map, inflated as the first plan was, must still
connect start and goal).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import ndimage

from petropath._validate import check_number, check_reals, check_type, refuse_unknown_fields, show
from petropath.errors import InvalidGoal, InvalidParameter, InvalidStart
from petropath.local.reference import ReferencePath, plan_global, snap_free
from petropath.maps._connectivity import reachable
from petropath.maps.grid import Cell, GridMap, check_grid
from petropath.robot import Robot

__all__ = ["TemporaryObstacle", "TemporaryScenario", "place_temporary_obstacles", "obstacle_mask"]

_SHAPES = ("square", "disc")
#: the most temporary obstacles one scenario asks for (each is drawn from its own slot of the route)
MAX_TEMPORARY = 10_000


@refuse_unknown_fields()
@dataclass(frozen=True)
class TemporaryObstacle:
    """One temporary obstacle.

    Attributes
    ----------
    shape : str
        ``"square"`` (axis-aligned) or ``"disc"``.
    center : (float, float)
        Centre in cell coordinates ``(x, y)`` (column, row; fractional allowed).
    size_m : float
        Side of the square or diameter of the disc, metres.
    """

    shape: str
    center: tuple[float, float]
    size_m: float

    def __post_init__(self) -> None:
        if self.shape not in _SHAPES:
            shapes = ", ".join(_SHAPES)
            raise InvalidParameter(f"shape must be one of {shapes}, got {show(self.shape, 60)}", field="shape")
        cx, cy = check_reals("center", self.center, finite=True, length=2)
        object.__setattr__(self, "center", (float(cx), float(cy)))
        object.__setattr__(self, "size_m", check_number("size_m", self.size_m, lo=0, lo_open=True, hi=1e6))

    def mask(self, grid: GridMap) -> np.ndarray:
        """Boolean ``(H, W)`` array of the cells whose centres the obstacle covers."""
        return obstacle_mask(grid, self)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready description (centre also in world metres)."""
        return {"shape": self.shape, "center_cell": list(self.center), "size_m": self.size_m}


def obstacle_mask(grid: GridMap, obstacle: TemporaryObstacle) -> np.ndarray:
    """Cells of ``grid`` whose centres lie inside ``obstacle``, as a boolean ``(H, W)`` array.
    InvalidMap when ``grid`` is not a GridMap, InvalidParameter when ``obstacle`` is not a
    :class:`TemporaryObstacle`."""
    check_grid(grid)
    check_type("obstacle", obstacle, TemporaryObstacle)
    half = 0.5 * obstacle.size_m / grid.resolution_m
    cx, cy = obstacle.center
    ys, xs = np.ogrid[0 : grid.height, 0 : grid.width]
    if obstacle.shape == "square":
        return (np.abs(xs - cx) <= half) & (np.abs(ys - cy) <= half)
    return (xs - cx) ** 2 + (ys - cy) ** 2 <= half * half


@dataclass(frozen=True, eq=False)
class TemporaryScenario:
    """A fixed map plus temporary obstacles.

    Attributes
    ----------
    known_map : GridMap
        The fixed map: what the robot and its global planner know.
    true_map : GridMap
        Fixed plus temporary obstacles.
    mask : ndarray of bool, shape (H, W)
        Cells covered by temporary obstacles (some may also be fixed).
    obstacles : tuple of TemporaryObstacle
        The placed obstacles, in placement order.
    start, goal : (int, int)
        The query cells.
    reference_path : ndarray, shape (K, 2)
        The global path on the fixed map the obstacles were placed on, cells.
    n_requested : int
        How many obstacles were asked for; ``len(obstacles)`` may be smaller when no valid
        place was found within ``max_tries``.
    seed : int
        The random seed.
    """

    known_map: GridMap
    true_map: GridMap
    mask: np.ndarray
    obstacles: tuple[TemporaryObstacle, ...]
    start: Cell
    goal: Cell
    reference_path: np.ndarray
    n_requested: int
    seed: int

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {
            "seed": self.seed,
            "n_requested": self.n_requested,
            "n_placed": len(self.obstacles),
            "obstacles": [o.as_dict() for o in self.obstacles],
        }


def _inflated_near(cells: np.ndarray, radius_cells: float) -> tuple[tuple[slice, slice], np.ndarray]:
    """The cells within ``radius_cells`` of a True cell of ``cells``, on their bounding box only.

    The rule of :meth:`GridMap.inflate` (centre distance at most the radius), so inflating a map
    with these cells added is the map's inflation or this: a distance to a union of cells is the
    smaller of the distances to each part. Returns the box (row and column slices) and the mask on it.
    """
    ys, xs = np.nonzero(cells)
    grow = int(np.ceil(radius_cells)) + 1
    h, w = cells.shape
    box = (slice(max(ys.min() - grow, 0), min(ys.max() + grow + 1, h)),
           slice(max(xs.min() - grow, 0), min(xs.max() + grow + 1, w)))
    return box, ndimage.distance_transform_edt(~cells[box]) <= radius_cells + 1e-9


def place_temporary_obstacles(
    grid: GridMap,
    start: Cell,
    goal: Cell,
    n: int,
    *,
    seed: int = 0,
    robot: Robot | None = None,
    size_diameters: tuple[float, float] = (2.0, 4.0),
    shapes: tuple[str, ...] = _SHAPES,
    keep_out_m: float = 1.0,
    lateral_offset_m: float = 0.0,
    extra_clearance_m: float = 0.1,
    planner: str = "astar",
    max_tries: int = 200,
) -> TemporaryScenario:
    """Place ``n`` temporary obstacles on the global path of a query, leaving a way around.

    Parameters
    ----------
    grid : GridMap
        The fixed map.
    start, goal : (int, int)
        Query cells, free in ``grid``.
    n : int
        Number of obstacles, in [0, ``MAX_TEMPORARY``] (10,000).
    seed : int
        Seed of ``numpy.random.default_rng``.
    robot : Robot, optional
        Sets the obstacle size scale (its diameter) and the planning inflation (its
        ``inflation_m``). Default :class:`petropath.Robot()`.
    size_diameters : (float, float)
        Obstacle side/diameter range in robot diameters, uniform; default 2 to 4.
    shapes : tuple of str
        Shapes to draw from, among ``"square"`` and ``"disc"``.
    keep_out_m : float
        No obstacle cell lies within this distance of the start or goal centre, metres, >= 0.
    lateral_offset_m : float
        Obstacle centres are shifted sideways from the path by up to this much, metres (0: centred
        on the path; keep it below half the smallest size for obstacles that cover the path).
    extra_clearance_m : float
        As ``plan_extra_clearance_m`` of :class:`~petropath.local.simulate.SimParams`: the
        reference path is planned like the simulator's first plan, and connectivity is checked on
        the true map inflated as that plan was.
    planner : str
        Global planner for the reference path.
    max_tries : int
        Draws allowed in total before giving up on the remaining obstacles, >= 1.

    Returns
    -------
    TemporaryScenario
        The maps, the obstacles and the reference path.

    Raises
    ------
    InvalidParameter
        For bad sizes, shapes or counts. A query the fixed map has no path for gets no
        obstacles (and an empty reference path): the simulation then ends ``no_path``.
    InvalidStart, InvalidGoal
        For a start or goal off the map or blocked.
    InvalidMap
        When ``grid`` is not a GridMap.
    """
    check_grid(grid)
    robot = check_type("robot", Robot() if robot is None else robot, Robot)
    n = check_number("n", n, lo=0, hi=MAX_TEMPORARY, integer=True)  # 10**18 was a MemoryError
    seed = check_number("seed", seed, lo=0, integer=True)
    keep_out_m = check_number("keep_out_m", keep_out_m, lo=0)
    lateral_offset_m = check_number("lateral_offset_m", lateral_offset_m, lo=0)
    max_tries = check_number("max_tries", max_tries, lo=1, integer=True)
    extra_clearance_m = check_number("extra_clearance_m", extra_clearance_m, lo=0)
    try:
        lo, hi = (float(check_number("size_diameters", s, lo=0, lo_open=True)) for s in size_diameters)
    except TypeError:
        raise InvalidParameter(f"size_diameters must be a pair (low, high), got {size_diameters!r}") from None
    if lo > hi:
        raise InvalidParameter(f"size_diameters must be (low, high) with low <= high, got {size_diameters!r}")
    shapes = tuple(shapes)
    if not shapes or any(s not in _SHAPES for s in shapes):
        raise InvalidParameter(f"shapes must be a non-empty subset of {_SHAPES}, got {shapes!r}")
    start = grid.check_cell(start, "start", InvalidStart)
    goal = grid.check_cell(goal, "goal", InvalidGoal)

    first, why = plan_global(grid, start, goal, robot, extra_clearance_m=extra_clearance_m, planner=planner)
    if first is None:  # no path to place them on: the simulation reports it (no_path, with why)
        return TemporaryScenario(grid, grid, np.zeros(grid.shape, bool), (), start, goal, np.zeros((0, 2)), n, seed)
    ref = ReferencePath(grid, first, max_speed_mps=robot.max_speed_mps)
    inflation = first.inflation_m
    check_map = grid.inflate(inflation, border_is_obstacle=True)
    radius_cells = inflation / grid.resolution_m
    blocked_now = check_map.blocked  # the true map so far, inflated as the first plan was
    s_cell = snap_free(check_map.blocked, start, 3.0) or start
    g_cell = snap_free(check_map.blocked, goal, 3.0) or goal

    rng = np.random.default_rng(seed)
    res = grid.resolution_m
    ys, xs = np.mgrid[0 : grid.height, 0 : grid.width]
    keep = keep_out_m / res
    near_ends = ((xs - start[0]) ** 2 + (ys - start[1]) ** 2 <= keep * keep) | (
        (xs - goal[0]) ** 2 + (ys - goal[1]) ** 2 <= keep * keep
    )
    # slots along the path's arc length, away from the ends
    s_lo = keep_out_m + 0.5 * hi * robot.diameter_m
    s_hi = ref.length - s_lo
    placed: list[TemporaryObstacle] = []
    mask = np.zeros(grid.shape, bool)
    tries = 0
    if n and s_hi > s_lo:
        edges = np.linspace(s_lo, s_hi, n + 1)
        world_to_cells = np.array([1.0 / res, -1.0 / res])
        for i in range(n):
            while tries < max_tries:
                tries += 1
                s = rng.uniform(edges[i], edges[i + 1])
                k = min(len(ref.dense) - 2, int(np.searchsorted(ref.s, s)))
                k = max(k, 0)
                here, nxt = ref.dense[k], ref.dense[min(k + 1, len(ref.dense) - 1)]
                tangent = nxt - here
                tn = np.hypot(*tangent)
                normal = np.array([-tangent[1], tangent[0]]) / tn if tn > 0 else np.zeros(2)
                centre_m = here + normal * rng.uniform(-lateral_offset_m, lateral_offset_m)
                c = grid.world_to_cell((centre_m[0], centre_m[1]))
                frac = (centre_m - np.array(grid.cell_to_world(c))) * world_to_cells
                shape = str(rng.choice(shapes))
                size_m = round(float(rng.uniform(lo, hi)) * robot.diameter_m, 4)
                if size_m <= 0:  # rounded to nothing (a tiny robot): no obstacle, as an empty mask
                    continue
                obstacle = TemporaryObstacle(
                    shape=shape,
                    center=(round(c[0] + float(frac[0]), 3), round(c[1] + float(frac[1]), 3)),
                    size_m=size_m,
                )
                m = obstacle.mask(grid)
                if not m.any() or (m & near_ends).any():
                    continue
                # only the obstacle's neighbourhood is inflated again (the map's inflation is kept):
                # a whole-map distance transform per draw took seconds on a 4M-cell map
                box, near = _inflated_near(m, radius_cells)
                trial = blocked_now.copy()
                trial[box] |= near
                if not reachable(trial, s_cell, g_cell):
                    continue
                placed.append(obstacle)
                mask |= m
                blocked_now = trial
                break
    true_map = grid.add_obstacles(mask)
    if grid.name:
        true_map = true_map.with_blocked(true_map.blocked, name=f"{grid.name}+temporary")
    mask.setflags(write=False)
    return TemporaryScenario(
        known_map=grid,
        true_map=true_map,
        mask=mask,
        obstacles=tuple(placed),
        start=start,
        goal=goal,
        reference_path=ref.cells,
        n_requested=n,
        seed=seed,
    )
