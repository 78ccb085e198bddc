"""The search spec: one typed, validated description of a grid search, handed to the kernel whole.

:func:`make_spec` is the one place where search options are checked against each other and
against the map; an illegal combination raises :class:`~petropath.errors.InvalidParameter`
naming both options. The result, a :class:`SearchSpec` (a ``NamedTuple`` of scalars and arrays,
which numba compiles as a record), is what :func:`petropath.search._kernel.grid_search` takes,
so no call site passes bare positional flags.

Move models (``SearchSpec.model``), one successor function each in the kernel:

========== ===================================================================================
plain      one cell per move, one state per cell (8 or 4 directions); honours the cost layer
heading    states (cell, heading of the entering move): turn limit, turn penalty, steps, cost
stepped    one state per cell, moves of ``step_cells`` (or per-cell adaptive) cells, cost
jump       jump point search (8 directions, unit moves, uniform cost only)
any_angle  Lazy Theta* parents (8 directions, unit moves, uniform cost only)
========== ===================================================================================
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from petropath.errors import InvalidMap, InvalidParameter
from petropath.maps.grid import GridMap
from petropath.search import heuristics as hz
from petropath.search.jump_bits import jump_bits

__all__ = [
    "SearchSpec",
    "make_spec",
    "check_options",
    "adaptive_steps",
    "MAX_STATES",
    "MODEL_NAMES",
    "MV_PLAIN",
    "MV_HEADING",
    "MV_STEPPED",
    "MV_JUMP",
    "MV_ANY_ANGLE",
]

MV_PLAIN, MV_HEADING, MV_STEPPED, MV_JUMP, MV_ANY_ANGLE = 0, 1, 2, 3, 4
MODEL_NAMES = {
    MV_PLAIN: "plain",
    MV_HEADING: "heading",
    MV_STEPPED: "stepped",
    MV_JUMP: "jump",
    MV_ANY_ANGLE: "any_angle",
}

#: the kernel stores states as int32 (parents, heap, stack)
MAX_STATES = 2**31


class SearchSpec(NamedTuple):
    """A validated grid search, as the kernel reads it. Build it with :func:`make_spec`.

    Arrays are in the padded layout (the map inside one ring of blocked cells, flattened
    row-major): ``blocked`` uint8 (H+2, W+2); ``cost`` float64 ((H+2) * (W+2),) multipliers, or
    shape (1,) for a uniform map; ``steps`` int32 (1,) uniform step or one per padded cell;
    ``h_table`` float64 per padded cell and ``h_valid`` uint8 per padded cell (bit 2 set where
    ``h_table`` holds the exact cost to the goal) for the ``grid_distance`` heuristic, else (1,).
    """

    blocked: np.ndarray
    jump_bits: np.ndarray  # uint64 bit lines for the jump model (search.jump_bits), else (1, 1)
    cost: np.ndarray
    steps: np.ndarray
    h_table: np.ndarray
    h_valid: np.ndarray
    model: int
    dir_stride: int  # 1: 8 directions, 2: the 4 axis directions
    n_headings: int  # 1, or 8 for the heading model
    max_turn_steps: int  # largest heading change per vertex, 45-degree units (0..4)
    turn_penalty: float  # cost per 45 degrees of heading change, cells
    heuristic_id: int
    heuristic_weight: float
    start_heading: int  # kernel direction index, -1: any
    max_expansions: int  # <= 0: unlimited
    time_limit_s: float  # <= 0: unlimited
    cost_bound: float  # states with f >= cost_bound are not generated (inf: no bound)

    @property
    def model_name(self) -> str:
        return MODEL_NAMES[self.model]


def adaptive_steps(grid: GridMap, max_step_cells: int) -> np.ndarray:
    """Per-cell step (int32, padded layout) from the clearance map: the paper's future work.

    A straight move of s cells from a cell whose clearance is c cells stays inside the free disc
    when s < c, so the step is ``clip(ceil(c) - 1, 1, max_step_cells)``: long strides in open
    floor, single cells beside equipment. (Every move is still checked cell by cell.)
    """
    c = grid.clearance_cells
    steps = np.clip(np.ceil(c) - 1, 1, max_step_cells).astype(np.int32)
    return np.pad(steps, 1, constant_values=1).ravel()


def _heading_index(deg: int | None) -> int:
    """Kernel direction index for a world heading (counter-clockwise, y up); -1 for None."""
    if deg is None:
        return -1
    return int(round(-deg / 45.0)) % 8


def _refuse(a: str, b: str, why: str) -> None:
    raise InvalidParameter(f"{a} cannot be combined with {b}: {why}")


def readonly(a: np.ndarray) -> np.ndarray:
    """A read-only view of ``a``. Every array of a spec is read-only: numba compiles a kernel
    apart for each writable/read-only combination of its arguments, and the first query of a
    new combination (a cost layer, jump bits) paid that compilation inside its clock (168 s
    for a first ``jps`` query with a cold cache)."""
    v = a.view()
    v.setflags(write=False)
    return v


_EMPTY_F = readonly(np.empty(1))
_EMPTY_U8 = readonly(np.zeros(1, np.uint8))
_UNIFORM = readonly(np.ones(1))
_EMPTY_BITS = readonly(np.zeros((1, 1), np.uint64))


def check_options(
    *,
    connectivity: int = 8,
    max_turn_deg: int | None = None,
    turn_penalty: float = 0.0,
    start_heading_deg: int | None = None,
    step_cells: int | str = 1,
    heuristic: str = "zero",
    any_angle: bool = False,
    jump_points: bool = False,
    has_cost: bool = False,
) -> None:
    """The combination rules of :func:`make_spec`, on their own (for parameter dataclasses,
    which know no map: ``has_cost`` False). Raises InvalidParameter naming both options."""
    hid = hz.heuristic_id(heuristic)
    heading_aware = max_turn_deg is not None or turn_penalty > 0 or start_heading_deg is not None
    stepped = step_cells != 1
    for flag, name in ((jump_points, "jps (jump points)"), (any_angle, "theta_star (any-angle moves)")):
        if not flag:
            continue
        if heading_aware:
            opt = (
                "max_turn_deg"
                if max_turn_deg is not None
                else "turn_penalty"
                if turn_penalty > 0
                else "start_heading_deg"
            )
            _refuse(name, opt, "it is defined on plain 8-connected moves")
        if stepped:
            _refuse(name, f"step_cells={step_cells!r}", "it is defined on single-cell moves")
        if connectivity != 8:
            _refuse(name, f"connectivity={connectivity}", "it needs the 8 directions")
        if has_cost:
            _refuse(name, "a map with a cost layer", "it assumes every cell costs the same; use astar or dijkstra")
    if jump_points and any_angle:
        _refuse("jps (jump points)", "theta_star (any-angle moves)", "choose one successor model")
    if any_angle and hid == hz.HEURISTICS["grid_distance"]:
        _refuse(
            "theta_star (any-angle moves)",
            "heuristic='grid_distance'",
            "any-angle paths are shorter than grid paths, so it would overestimate; use euclidean",
        )


def make_spec(
    grid: GridMap,
    *,
    connectivity: int = 8,
    max_turn_deg: int | None = None,
    turn_penalty: float = 0.0,
    start_heading_deg: int | None = None,
    step_cells: int | str = 1,
    max_step_cells: int = 4,
    heuristic: str = "zero",
    heuristic_weight: float = 1.0,
    any_angle: bool = False,
    jump_points: bool = False,
    max_expansions: int | None = None,
    time_limit_s: float | None = None,
    cost_bound: float = np.inf,
) -> SearchSpec:
    """Validate a combination of search options on ``grid`` and build its :class:`SearchSpec`.

    Single options are validated by the planners' parameter dataclasses
    (:mod:`petropath.planners.params`); this function checks what they cannot see: how options
    combine with each other and with the map. A heading-aware search (turn limit, penalty or
    start heading) uses the heading model; a step other than 1 the stepped model.

    Raises
    ------
    InvalidParameter
        An illegal combination, naming both options: ``jump_points`` or ``any_angle`` with
        headings, steps, 4-connectivity, each other, or a map with a cost layer; ``any_angle``
        with the ``grid_distance`` heuristic; an unknown heuristic.
    InvalidMap
        More search states than the kernel can index.
    """
    check_options(
        connectivity=connectivity,
        max_turn_deg=max_turn_deg,
        turn_penalty=turn_penalty,
        start_heading_deg=start_heading_deg,
        step_cells=step_cells,
        heuristic=heuristic,
        any_angle=any_angle,
        jump_points=jump_points,
        has_cost=grid.has_cost,
    )
    hid = hz.heuristic_id(heuristic)
    heading_aware = max_turn_deg is not None or turn_penalty > 0 or start_heading_deg is not None
    stepped = step_cells != 1
    if jump_points:
        model = MV_JUMP
    elif any_angle:
        model = MV_ANY_ANGLE
    elif heading_aware:
        model = MV_HEADING
    elif stepped:
        model = MV_STEPPED
    else:
        model = MV_PLAIN
    n_headings = 8 if model == MV_HEADING else 1
    n_states = (grid.height + 2) * (grid.width + 2) * n_headings
    if n_states >= MAX_STATES:
        raise InvalidMap(
            f"a {grid.width} x {grid.height} map has {n_states} search states"
            f"{' with headings' if n_headings > 1 else ''}; the kernel indexes at most {MAX_STATES - 1}"
        )
    steps = adaptive_steps(grid, max_step_cells) if step_cells == "adaptive" else np.array([step_cells], dtype=np.int32)
    max_turn = max_turn_deg if max_turn_deg is not None else 180
    return SearchSpec(
        blocked=readonly(grid.padded_blocked),
        jump_bits=readonly(jump_bits(grid)) if model == MV_JUMP else _EMPTY_BITS,
        cost=readonly(grid.padded_cost.ravel()) if grid.has_cost else _UNIFORM,
        steps=readonly(steps),
        h_table=_EMPTY_F,
        h_valid=_EMPTY_U8,
        model=model,
        dir_stride=1 if connectivity == 8 else 2,
        n_headings=n_headings,
        max_turn_steps=max_turn // 45,
        turn_penalty=float(turn_penalty),
        heuristic_id=hid,
        heuristic_weight=float(heuristic_weight),
        start_heading=_heading_index(start_heading_deg),
        max_expansions=int(max_expansions or 0),
        time_limit_s=float(time_limit_s or 0.0),
        cost_bound=float(cost_bound),
    )
