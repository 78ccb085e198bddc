"""Travel times between a mission's stops: one multi-target search per stop (n, not n^2).

For each stop, one exact Dijkstra (:func:`petropath.search.distance_field`, stopping once every
other stop is settled) over the map inflated for the robot gives the cheapest grid path to every
other stop at once. Each path is pulled taut (a vertex is dropped while the straight segment
past it stays free on the inflated map; not on maps with a cost layer, whose costs the shortcut
would change), then timed for the robot: the faster of :func:`petropath.trajectory` (corners
rounded inside the free space, exact time-optimal profile) and
:func:`petropath.motion.travel_time_s` (stop and pivot at every corner); both respect the
acceleration and braking limits and the cost layer's speed zones.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from tqdm import tqdm

from petropath._validate import check_flag, check_number, check_type, ordered_list
from petropath.errors import InvalidQuery, InvalidRobot
from petropath.geometry import segment_is_free
from petropath.maps.grid import Cell, GridMap, cell_in, check_grid
from petropath.motion import travel_time_s
from petropath.robot import Robot
from petropath.search import distance_field, field_path
from petropath.trajectory import trajectory

__all__ = ["TravelMatrix", "travel_matrix", "taut_path", "MatrixTimeout"]


class MatrixTimeout(Exception):
    """The travel matrix was not built within its time limit (args: the message)."""


@dataclass(frozen=True, eq=False)
class TravelMatrix:
    """Times (s), distances (m) and driven paths (cells) between ``cells``; ``inf`` / empty when unreachable."""

    cells: tuple[Cell, ...]
    travel_s: np.ndarray
    distance_m: np.ndarray
    paths: dict[tuple[int, int], np.ndarray]
    resolution_m: float

    def path(self, a: int, b: int) -> np.ndarray:
        """The driven cells from ``cells[a]`` to ``cells[b]``, both ends included; a leg within one
        cell (``a == b``: two stops there in turn) is that one cell, an unreachable leg empty."""
        if a == b:  # was empty, while every other leg listed its end cells
            return np.array([self.cells[a]], np.int64)
        return self.paths.get((a, b), np.zeros((0, 2), np.int64))

    @classmethod
    def unknown(cls, cells: Sequence[Cell], resolution_m: float) -> TravelMatrix:
        """A matrix with no leg known (every time and distance ``inf`` but the diagonal's)."""
        n = len(cells)
        inf = np.full((n, n), np.inf)
        np.fill_diagonal(inf, 0.0)
        return cls(tuple(cells), inf, inf.copy(), {}, resolution_m)


def taut_path(grid: GridMap, path: np.ndarray) -> np.ndarray:
    """Drop the vertices of ``path`` a free straight segment can skip (greedy, from the start)."""
    p = np.asarray(path)
    if len(p) <= 2:
        return p
    blocked = grid.blocked
    out, i = [p[0]], 0
    while i < len(p) - 1:
        j = i + 1
        while j + 1 < len(p) and segment_is_free(blocked, tuple(p[i]), tuple(p[j + 1])):
            j += 1
        out.append(p[j])
        i = j
    return np.array(out)


def travel_matrix(
    grid: GridMap,
    cells: Sequence[Cell],
    robot: Robot,
    *,
    progress: bool = False,
    time_limit_s: float | None = None,
) -> TravelMatrix:
    """The travel-time matrix between ``cells`` on ``grid`` (the map as it is; searched inflated
    by ``robot.inflation_m``).

    One :func:`distance_field` per cell; ``progress`` shows a tqdm bar while it builds. A leg's
    time is the faster of its rounded-corner trajectory (:func:`petropath.trajectory`) and
    stopping to pivot at every corner (:func:`travel_time_s`); both are drivable. The n (n - 1)
    trajectories are most of the work (about 60 s for 100 stops on a 500 x 500 plant map), so
    with ``time_limit_s`` the build raises :class:`MatrixTimeout` once it has taken longer.

    Raises InvalidMap when ``grid`` is not a GridMap, InvalidRobot when ``robot`` is not a
    :class:`Robot`, InvalidQuery when ``cells`` is not a sequence of ``(x, y)`` cells on the map
    (and from the searches, a cell blocked on the inflated map), and InvalidParameter for a
    ``progress`` that is not a bool or a ``time_limit_s`` that is not a positive number.
    """
    check_grid(grid)
    check_type("robot", robot, Robot, InvalidRobot)
    cells = [cell_in(c, grid.shape, f"cells[{i}]") for i, c in enumerate(ordered_list("cells", cells, InvalidQuery))]
    progress = check_flag("progress", progress)
    time_limit_s = check_number("time_limit_s", time_limit_s, lo=0, lo_open=True, allow_none=True)
    deadline = math.inf if time_limit_s is None else time.perf_counter() + time_limit_s
    floor, grid = grid, grid.inflate(robot.inflation_m)
    n = len(cells)
    travel = np.full((n, n), np.inf)
    dist = np.full((n, n), np.inf)
    np.fill_diagonal(travel, 0.0)
    np.fill_diagonal(dist, 0.0)
    paths: dict[tuple[int, int], np.ndarray] = {}
    res = grid.resolution_m
    for a in tqdm(range(n), desc="travel times", unit="stop", disable=not progress, leave=False):
        others = [c for c in cells if c != cells[a]]
        _, parents = distance_field(grid, cells[a], targets=others or None, return_parents=True)
        for b in range(n):
            if a == b:
                continue
            if time.perf_counter() > deadline:
                raise MatrixTimeout(
                    f"the travel times between {n} stops ({n * (n - 1)} legs) were not built within "
                    f"{time_limit_s:g} s ({a * (n - 1) + b - (b > a)} legs done)"
                )
            raw = field_path(parents, cells[b])
            if len(raw) == 0:
                continue
            leg = raw if grid.has_cost else taut_path(grid, raw)
            paths[(a, b)] = leg
            dist[a, b] = float(np.hypot(*np.diff(leg, axis=0).T).sum()) * res if len(leg) > 1 else 0.0
            pivot = float(travel_time_s(leg, robot, res, cost=grid.cost))
            smooth = trajectory(floor, leg, robot)
            travel[a, b] = min(pivot, smooth.travel_time_s) if smooth.success else pivot
    return TravelMatrix(tuple(cells), travel, dist, paths, res)
