"""Planner parameters: small frozen dataclasses, validated once on construction.

Each field carries ``metadata["help"]`` (and ``"choices"`` where it has a fixed set), from which
the CLI builds its options, so the declaration here is the only one. Units are in the names.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from petropath._validate import check_number, refuse_unknown_fields, show
from petropath.errors import InvalidParameter
from petropath.search.heuristics import HEURISTICS

__all__ = [
    "SearchLimits",
    "GridSearchParams",
    "AStarParams",
    "param_help",
    "check_number",
]


def _f(default: Any, help: str, **extra: Any) -> Any:
    return field(default=default, metadata={"help": help, **extra})


@refuse_unknown_fields()
@dataclass(frozen=True)
class SearchLimits:
    """Limits shared by every planner. ``None`` means no limit."""

    max_expansions: int | None = _f(None, "stop after this many expanded states (status expansion_limit)")
    time_limit_s: float | None = _f(None, "stop after this many seconds of search (status timeout)")

    def __post_init__(self) -> None:
        self._set(
            "max_expansions", check_number("max_expansions", self.max_expansions, lo=1, integer=True, allow_none=True)
        )
        self._set("time_limit_s", check_number("time_limit_s", self.time_limit_s, lo=0, lo_open=True, allow_none=True))

    def _set(self, name: str, value: Any) -> None:
        object.__setattr__(self, name, value)

    def as_dict(self) -> dict[str, Any]:
        return {f.name: getattr(self, f.name) for f in fields(self)}


@refuse_unknown_fields()
@dataclass(frozen=True)
class GridSearchParams(SearchLimits):
    """Moves of a grid search (paper sections "Corner constraint" and "Path search step").

    Headings are in degrees counter-clockwise from +x with y up (the world frame), so 0 is east
    and 90 is north (up the image).
    """

    connectivity: int = _f(8, "4 (axis moves) or 8 (also diagonals; never cutting a blocked corner)", choices=(4, 8))
    max_turn_deg: int | None = _f(
        None,
        "largest heading change at a vertex, degrees (45, 90, 135, 180); 45 is the paper's corner "
        "constraint (internal angles of 180 or 135 only). None: unconstrained cell search",
        choices=(None, 45, 90, 135, 180),
    )
    turn_penalty: float = _f(0.0, "cost added per 45 degrees of heading change, cells (>= 0)")
    start_heading_deg: int | None = _f(None, "heading at the start, degrees, a multiple of 45; None: any")
    step_cells: int | str = _f(
        1,
        "cells per move, 1..8 (the paper's interval step: 2 is X31-X33-X35), or 'adaptive' (from "
        "the clearance map, up to max_step_cells)",
        choices=(1, 2, 3, 4, 5, 6, 7, 8, "adaptive"),
    )
    max_step_cells: int = _f(4, "largest step for step_cells='adaptive', 1..8")

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.connectivity not in (4, 8) or isinstance(self.connectivity, bool | np.bool_):
            raise InvalidParameter(f"connectivity must be 4 or 8, got {self.connectivity!r}", field="connectivity")
        self._set("connectivity", int(self.connectivity))  # 8.0 is 8, and says so in every record
        if self.max_turn_deg is not None:
            turn = check_number("max_turn_deg", self.max_turn_deg, lo=45, hi=180, integer=True)
            if turn % 45:
                raise InvalidParameter(
                    f"max_turn_deg must be one of 45, 90, 135, 180 or None, got {self.max_turn_deg!r}"
                )
            if self.connectivity == 4 and turn < 90:
                raise InvalidParameter("with connectivity 4 every turn is 90 degrees: max_turn_deg must be >= 90")
            self._set("max_turn_deg", turn)
        self._set("turn_penalty", check_number("turn_penalty", self.turn_penalty, lo=0, hi=1e9))
        if self.start_heading_deg is not None:
            h = check_number("start_heading_deg", self.start_heading_deg, integer=True)
            if h % 45:
                raise InvalidParameter(f"start_heading_deg must be a multiple of 45, got {self.start_heading_deg!r}")
            if self.connectivity == 4 and h % 90:
                raise InvalidParameter(f"with connectivity 4, start_heading_deg must be a multiple of 90, got {h}")
            self._set("start_heading_deg", h % 360)
        if self.step_cells != "adaptive":
            try:
                self._set("step_cells", check_number("step_cells", self.step_cells, lo=1, hi=8, integer=True))
            except InvalidParameter as e:  # name the one string it also takes
                raise InvalidParameter(f"{e} (or 'adaptive')", field="step_cells") from None
        self._set("max_step_cells", check_number("max_step_cells", self.max_step_cells, lo=1, hi=8, integer=True))

    @property
    def heading_aware(self) -> bool:
        """True when the search state needs a heading (a turn limit, penalty or start heading)."""
        return self.max_turn_deg is not None or self.turn_penalty > 0 or self.start_heading_deg is not None


@refuse_unknown_fields()
@dataclass(frozen=True)
class AStarParams(GridSearchParams):
    """A*: grid moves plus a heuristic (paper eqs. 1-4, 7, 19) and its weight."""

    heuristic: str | None = _f(
        None,
        "distance to the goal: octile, euclidean, chebyshev, manhattan, direction_guided (paper eq. "
        "19, not admissible), grid_distance (exact plain-grid cost, one reverse A* from the goal first) or zero; "
        "None: grid_distance for heading-aware search, else octile (8-connected) or manhattan (4)",
        choices=(None, *sorted(HEURISTICS)),
    )
    heuristic_weight: float = _f(1.0, "w multiplying the heuristic (>= 0); w > 1 is weighted A*, cost <= w x optimal")

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.heuristic is not None and (not isinstance(self.heuristic, str) or self.heuristic not in HEURISTICS):
            raise InvalidParameter(
                f"unknown heuristic {show(self.heuristic, 60)}; choose one of {', '.join(sorted(HEURISTICS))}",
                field="heuristic",
            )
        self._set("heuristic_weight", check_number("heuristic_weight", self.heuristic_weight, lo=0, hi=1e6))

    @property
    def heuristic_name(self) -> str:
        """The heuristic used: ``heuristic``, or for None the best admissible default.

        Heading-aware searches (turn limit, penalty or start heading) expand several states per
        cell, so they get ``grid_distance``, whose one reverse octile A* (goal to start) costs less
        than the states it saves; plain searches get ``octile`` (8-connected) or ``manhattan`` (4-connected).
        """
        if self.heuristic is not None:
            return self.heuristic
        if self.heading_aware:
            return "grid_distance"
        return "octile" if self.connectivity == 8 else "manhattan"


def param_help(params_type: type) -> dict[str, str]:
    """Field name -> help text, for the CLI and documentation."""
    return {f.name: f.metadata.get("help", "") for f in fields(params_type)}
