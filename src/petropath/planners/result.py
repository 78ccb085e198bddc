"""What every planner returns: :class:`PlanResult` with a :class:`Status`."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from functools import cached_property
from typing import Any

import numpy as np

from petropath.records import pack_mask, to_jsonable

__all__ = ["Status", "PlanResult"]


class Status(StrEnum):
    """Outcome of a valid query, plan, schedule or simulation: the one status vocabulary of
    petropath's results. Bad input raises instead (see :mod:`petropath.errors`)."""

    SUCCESS = "success"
    NO_PATH = "no_path"
    TIMEOUT = "timeout"
    EXPANSION_LIMIT = "expansion_limit"
    ITERATION_LIMIT = "iteration_limit"
    INFEASIBLE = "infeasible"  # a mission no schedule can serve (the reason names the sample)
    # how a simulated drive ends (petropath.local.simulate): the goal reached, a collision, or no
    # progress; it shares no_path (the known map has none) and timeout (the time limit) above
    REACHED = "reached"
    COLLIDED = "collided"
    STUCK = "stuck"

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True, eq=False)
class PlanResult:
    """A planner's answer.

    Attributes
    ----------
    status : Status
        ``success`` or why not.
    reason : str
        A sentence for people: why the search stopped.
    path : ndarray, shape (N, 2)
        Path vertices as ``(x, y)``; start first, goal last; empty unless success. Grid planners
        give integer cells (consecutive vertices may be several cells apart with interval steps or
        any-angle parents); sampling planners give real-valued cell coordinates.
    path_m : ndarray, shape (N, 2)
        The same vertices in world metres (y up).
    length : float
        Euclidean length of the polyline, in cells (``inf`` without a path).
    length_m : float
        ``length`` in metres.
    cost : float
        The objective the planner minimised (length plus any turn penalties), in cells.
    expanded : int
        States expanded (grid planners) or tree nodes added (sampling planners).
    explored : ndarray of bool, shape (H, W)
        Cells with an expanded state: the paper's gray area.
    time_s : float
        Wall-clock planning time, seconds, excluding validation and compilation.
    planner : str
        Registry name of the planner.
    params : dataclass
        The validated parameters used.
    start, goal : (int, int)
        The query.
    grid : GridMap
        The map it was planned on (a reference, not a copy), for :attr:`metrics`.
    robot : Robot or None
        The robot :attr:`metrics` times the path for (None: the default one);
        :func:`petropath.plan_trajectory` sets its own.

    The paper's comparison metrics (length, turns, largest turn, clearance, motion-model travel
    time, plus planning time and expansions) are :attr:`metrics`, computed from the path on
    first use by :func:`petropath.metrics.path_metrics`, so planning itself pays nothing for them.
    """

    status: Status
    reason: str
    path: np.ndarray
    path_m: np.ndarray
    length: float
    length_m: float
    cost: float
    expanded: int
    explored: np.ndarray
    time_s: float
    planner: str
    params: Any
    start: tuple[int, int]
    goal: tuple[int, int]
    extra: dict[str, Any] = field(default_factory=dict)
    grid: Any = field(default=None, repr=False, compare=False)
    robot: Any = field(default=None, repr=False, compare=False)

    @cached_property
    def metrics(self) -> dict[str, Any]:
        """Path metrics (see :func:`petropath.metrics.path_metrics`, for ``robot``: the default
        :class:`petropath.Robot` when None) plus ``time_s`` and ``expanded``."""
        from petropath.metrics import path_metrics

        if self.grid is None:
            raise ValueError("this result carries no map; call petropath.metrics.path_metrics(grid, result.path)")
        return {**path_metrics(self.grid, self.path, self.robot), "time_s": self.time_s, "expanded": self.expanded}

    @property
    def success(self) -> bool:
        return self.status is Status.SUCCESS

    def params_record(self) -> dict[str, Any]:
        """The parameters as a dict, an automatic heuristic (``None``) replaced by the one used."""
        out = to_jsonable(self.params)
        if isinstance(out, dict) and out.get("heuristic", "") is None and hasattr(self.params, "heuristic_name"):
            out["heuristic"] = self.params.heuristic_name
        return out

    def to_record(self, *, explored: bool = False) -> dict[str, Any]:
        """The result as a JSON-ready dict: the one format of the CLI's ``result.json`` and the service.

        Keys: ``status``, ``reason``, ``planner``, ``params`` (automatic heuristic resolved),
        ``start``, ``goal``, ``length_cells``, ``length_m``, ``cost``, ``expanded``, ``time_s``,
        ``metrics`` (None without a map), ``path`` (cells) and ``path_m`` (metres); with
        ``explored=True`` also ``explored``, the gray area packed by
        :func:`petropath.records.pack_mask`. Non-finite numbers (no path: infinite length) are None.
        """
        record = {
            "status": self.status.value,
            "reason": self.reason,
            "planner": self.planner,
            "params": self.params_record(),
            "start": self.start,
            "goal": self.goal,
            "length_cells": self.length,
            "length_m": self.length_m,
            "cost": self.cost,
            "expanded": self.expanded,
            "time_s": self.time_s,
            "metrics": self.metrics if self.grid is not None else None,
            "path": self.path,
            "path_m": self.path_m,
        }
        if explored:
            record["explored"] = pack_mask(self.explored)
        return to_jsonable(record)

    def __bool__(self) -> bool:  # a result is truthy when it found a path
        return self.success

    def __repr__(self) -> str:
        return (
            f"<PlanResult {self.planner} {self.status.value}: length {self.length:.3f} cells, "
            f"{self.expanded} expanded, {self.time_s * 1e3:.2f} ms>"
        )
