"""Path metrics, always computed from the path itself (never stored twice).

Paths are ``(N, 2)`` arrays of ``(x, y)`` vertices in cell units; lengths are in cells unless the
name says metres. Turn angles are heading changes at interior vertices, in degrees (0 = straight
on, 45 = the paper's 135-degree internal angle, 90 = a right angle).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from petropath._metrics_kernels import (
    clearance_at,
    min_clearance_cells,
    touched_cells,
    turning_vertices,
    unique_cells,
)
from petropath.maps.grid import GridMap
from petropath.motion import path_travel_time_s
from petropath.robot import Robot

__all__ = [
    "path_length",
    "turn_angles_deg",
    "simplify_collinear",
    "dense_cells",
    "min_clearance_m",
    "path_metrics",
]


def path_length(path: np.ndarray) -> float:
    """Euclidean length of a polyline, in its own units (cells for planner paths)."""
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    if len(p) == 0:
        return float("inf")
    d = p[1:] - p[:-1]
    return float(np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]).sum())


def simplify_collinear(path: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Drop vertices where the path goes straight on (and repeated vertices)."""
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    if len(p) <= 1:
        return p.copy()
    step = np.diff(p, axis=0)
    keep = np.ones(len(p), bool)
    keep[1:] = np.any(np.abs(step) > tol, axis=1)  # repeated vertices
    idx = np.flatnonzero(keep)
    idx[-1] = len(p) - 1  # the last vertex stands for the repeats before it: the path ends exactly there
    q = p[idx]
    if len(q) <= 2:
        return q
    # a vertex stays where the heading changes or reverses (collinear runs are transitive)
    return q[turning_vertices(np.ascontiguousarray(q), float(tol))]


def turn_angles_deg(path: np.ndarray) -> np.ndarray:
    """Heading change at each turning vertex, degrees in (0, 180]; straight vertices omitted."""
    p = simplify_collinear(path)
    if len(p) < 3:
        return np.zeros(0)
    d = np.diff(p, axis=0)
    ang = np.arctan2(d[:, 1], d[:, 0])
    turn = np.abs((np.diff(ang) + np.pi) % (2 * np.pi) - np.pi)
    deg = np.degrees(turn)
    return deg[deg > 1e-6]


def dense_cells(path: np.ndarray) -> np.ndarray:
    """Every cell the polyline touches (supercover of each segment), ``(K, 2)`` of (x, y),
    sorted by x then y."""
    p = np.ascontiguousarray(np.asarray(path, dtype=float).reshape(-1, 2))
    if len(p) == 0:
        return np.zeros((0, 2), np.int64)
    if len(p) == 1:
        return np.rint(p).astype(np.int64)
    return unique_cells(touched_cells(p))


def min_clearance_m(grid: GridMap, path: np.ndarray) -> float:
    """Smallest distance (m) from a cell the path touches to the nearest obstacle cell centre."""
    p = np.ascontiguousarray(np.asarray(path, dtype=float).reshape(-1, 2))
    if len(p) == 0:
        return float("nan")
    if len(p) == 1:  # a point: its nearest cell (as dense_cells)
        x, y = np.rint(p[0]).astype(np.int64)
        x, y = min(max(int(x), 0), grid.width - 1), min(max(int(y), 0), grid.height - 1)
        return float(clearance_at(grid.blocked, x, y, np.inf) * grid.resolution_m)
    # min(c * res) == min(c) * res exactly (rounding is monotonic), without a map-sized product
    return float(min_clearance_cells(p, grid.blocked) * grid.resolution_m)


def path_metrics(grid: GridMap, path: np.ndarray, robot: Robot | None = None) -> dict[str, Any]:
    """The metrics the paper compares, from a path: length, turns, largest and total turn, clearance,
    and the travel time of :func:`petropath.motion.path_travel_time_s`: what ``robot`` (default
    ``Robot()``) needs to drive the polyline as it is, stopping to pivot at every corner, within
    the map's speed zones."""
    p = grid.check_path(path)
    if len(p) == 0:
        return {
            "length_cells": float("inf"),
            "length_m": float("inf"),
            "turns": 0,
            "max_turn_deg": 0.0,
            "total_turn_deg": 0.0,
            "min_clearance_m": float("nan"),
            "travel_time_s": float("inf"),
        }
    turns = turn_angles_deg(p)
    length = path_length(p)
    return {
        "length_cells": length,
        "length_m": length * grid.resolution_m,
        "turns": int(len(turns)),
        "max_turn_deg": float(turns.max()) if len(turns) else 0.0,
        "total_turn_deg": float(turns.sum()),
        "min_clearance_m": min_clearance_m(grid, p),
        "travel_time_s": path_travel_time_s(grid, p, robot),
    }
