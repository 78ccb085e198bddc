"""Exceptions for bad input.

Every exception petropath raises on purpose derives from :class:`PlanningError`, and each is
raised at the boundary (map loading, parameter construction, query validation), before any
search runs. A query that is valid but has no solution is *not* an error: the planner returns a
:class:`~petropath.planners.result.PlanResult` whose status says ``no_path`` and why.
"""

from __future__ import annotations

__all__ = [
    "PlanningError",
    "InvalidParameter",
    "InvalidRobot",
    "InvalidMap",
    "MapFormatError",
    "InvalidQuery",
    "InvalidStart",
    "InvalidGoal",
    "UnknownPlanner",
    "InvalidMission",
    "SweepError",
    "SweepSpecError",
    "RecordStoreError",
    "PlacementWarning",
    "LossyFormatWarning",
]


class PlanningError(Exception):
    """Base class of every error petropath raises for bad input.

    ``field`` (optional) names the input the error is about (a parameter such as
    ``"start_heading_rad"``, or ``"map"``), for callers that report errors per field, like the
    service's 422 answers.
    """

    def __init__(self, *args: object, field: str | None = None) -> None:
        super().__init__(*args)
        self.field = field


class InvalidParameter(PlanningError, ValueError):
    """A planner, map or robot parameter is out of its allowed range or of the wrong kind."""


class InvalidRobot(InvalidParameter):
    """A robot field is unknown or its value out of range (:class:`petropath.Robot`)."""


class InvalidMap(PlanningError, ValueError):
    """A map array or its metadata (resolution, origin) is unusable."""


class MapFormatError(InvalidMap):
    """A map or scenario file is malformed, truncated or of an unknown format."""


class InvalidQuery(PlanningError, ValueError):
    """A start or goal is off the map, blocked, or not a pair of integers."""


class InvalidStart(InvalidQuery):
    """The start cell is off the map or blocked."""


class InvalidGoal(InvalidQuery):
    """The goal cell is off the map or blocked."""


class UnknownPlanner(InvalidParameter, KeyError):
    """No planner is registered under the requested name."""

    def __str__(self) -> str:  # KeyError quotes its message; keep it a plain sentence
        return str(self.args[0]) if self.args else ""


class InvalidMission(PlanningError, ValueError):
    """A mission file (or a Li & Lim instance) is malformed: the message names the field."""


class SweepError(PlanningError, ValueError):
    """A sweep (its spec, its records folder or its scheduler) is unusable."""


class SweepSpecError(SweepError):
    """A sweep spec is malformed; the message names the field (``maps[1].plant.seeds``)."""


class RecordStoreError(SweepError):
    """A sweep's record file cannot be read back or written."""


class PlacementWarning(UserWarning):
    """A generator made less than it was asked for (a plant map that could not place all its
    equipment and hazard shapes without burying or cutting off the query's start or goal); the
    result is valid, only sparser."""


class LossyFormatWarning(UserWarning):
    """A map was written to a format that cannot hold all of it (a cost layer, its resolution or
    origin in a ``.map``, image or ``.npy`` file); the message names what was not written and the
    format that keeps it. The file holds the obstacles as they are."""
