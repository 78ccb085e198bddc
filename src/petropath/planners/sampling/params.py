"""Parameters of the sampling planners: frozen dataclasses, validated once, metres in the names."""

from __future__ import annotations

from dataclasses import dataclass

from petropath._validate import check_flag, refuse_unknown_fields
from petropath.errors import InvalidParameter
from petropath.maps.grid import GridMap
from petropath.planners.params import _f, check_number

__all__ = ["SamplingParams", "RRTParams", "RRTStarParams", "MAX_ITERATIONS"]

MAX_ITERATIONS = 1_000_000


@refuse_unknown_fields()
@dataclass(frozen=True)
class SamplingParams:
    """Parameters shared by the sampling planners (the whole set for ``rrt_connect``).

    Distances are in metres and converted with the map's ``resolution_m``; the trees themselves
    work in cells.
    """

    step_m: float | None = _f(
        None,
        "longest tree edge, metres (> 0); None: 5 cells (0.5 m on the paper's 1-dm floor)",
    )
    goal_bias: float = _f(
        0.05,
        "probability in [0, 1] that a sample is the goal (rrt_connect: the other tree's root)",
    )
    max_iterations: int = _f(
        10_000,
        f"samples drawn before giving up (status iteration_limit), 1..{MAX_ITERATIONS}",
    )
    time_limit_s: float | None = _f(None, "stop after this many seconds of sampling (> 0; status timeout); None: none")
    seed: int | None = _f(0, "random seed, 0..2**32-1 (same seed, same map: same path); None: fresh entropy")
    smooth: bool = _f(False, "shorten the path with collision-checked shortcuts (never longer, never colliding)")
    smooth_iterations: int = _f(200, "random shortcut attempts after the greedy pass when smooth is on, 0..1000000")

    def __post_init__(self) -> None:
        if self.step_m is not None:
            self._set("step_m", check_number("step_m", self.step_m, lo=0, lo_open=True, hi=1e9))
        self._set("goal_bias", check_number("goal_bias", self.goal_bias, lo=0, hi=1))
        self._set(
            "max_iterations",
            check_number("max_iterations", self.max_iterations, lo=1, hi=MAX_ITERATIONS, integer=True),
        )
        self._set(
            "time_limit_s",
            check_number("time_limit_s", self.time_limit_s, lo=0, lo_open=True, hi=1e9, allow_none=True),
        )
        self._set("seed", check_number("seed", self.seed, lo=0, hi=2**32 - 1, integer=True, allow_none=True))
        self._set("smooth", check_flag("smooth", self.smooth))
        self._set(
            "smooth_iterations",
            check_number("smooth_iterations", self.smooth_iterations, lo=0, hi=1_000_000, integer=True),
        )

    def _set(self, name: str, value: object) -> None:
        object.__setattr__(self, name, value)

    def step_cells(self, grid: GridMap) -> float:
        """The edge length on ``grid``, in cells (at least 0.05 cells, else InvalidParameter)."""
        if self.step_m is None:
            return 5.0
        step = self.step_m / grid.resolution_m
        if step < 0.05:
            raise InvalidParameter(
                f"step_m {self.step_m} m is {step:.3g} cells on this {grid.resolution_m} m/cell map; "
                f"it must be at least 0.05 cells ({0.05 * grid.resolution_m:g} m)"
            )
        return step


@refuse_unknown_fields()
@dataclass(frozen=True)
class RRTParams(SamplingParams):
    """RRT: :class:`SamplingParams` plus when the goal counts as reached."""

    goal_tolerance_m: float | None = _f(
        None,
        "a node this close to the goal (metres, >= 0) with a free segment to it completes the path, "
        "which then ends exactly at the goal; None: one step",
    )

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.goal_tolerance_m is not None:
            self._set("goal_tolerance_m", check_number("goal_tolerance_m", self.goal_tolerance_m, lo=0, hi=1e9))

    def tolerance_cells(self, grid: GridMap, step_cells: float) -> float:
        """The goal tolerance on ``grid``, in cells."""
        return step_cells if self.goal_tolerance_m is None else self.goal_tolerance_m / grid.resolution_m


@refuse_unknown_fields()
@dataclass(frozen=True)
class RRTStarParams(RRTParams):
    """RRT*: :class:`RRTParams` plus the rewiring radius.

    With ``rewire_radius_m=None`` the radius shrinks as the tree grows, as in OMPL's RRTstar:
    ``r(n) = min(step, rewire_factor * gamma * sqrt(log(n) / n))`` in cells, with ``n`` the tree
    size plus one and ``gamma = 2 * sqrt(1.5 * A_free / pi)`` (``A_free`` the free area in cells),
    the bound above which RRT* is asymptotically optimal in 2-D (Karaman & Frazzoli 2011, Thm. 38).
    A fixed ``rewire_radius_m`` replaces it (and is not capped at the step). Each sample then
    tests the nodes within that radius (the first 1024 the bucket grid yields): a radius spanning
    the map makes RRT* quadratic in the samples (100,000 samples on a 20 x 20 map took 100 s
    with ``rewire_radius_m=1e9``), so bound such runs with ``time_limit_s`` (the service sets one).
    """

    rewire_radius_m: float | None = _f(
        None, "fixed rewiring radius, metres (> 0); None: the shrinking gamma-based radius"
    )
    rewire_factor: float = _f(1.1, "multiplier of gamma in the shrinking radius, in (0, 100]; >= 1 keeps optimality")

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.rewire_radius_m is not None:
            self._set(
                "rewire_radius_m", check_number("rewire_radius_m", self.rewire_radius_m, lo=0, lo_open=True, hi=1e9)
            )
        self._set("rewire_factor", check_number("rewire_factor", self.rewire_factor, lo=0, lo_open=True, hi=100))
