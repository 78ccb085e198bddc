"""One entry point: :func:`solve` a mission (or a problem) with the right solver."""

from __future__ import annotations

import time

from petropath._validate import check_number
from petropath.errors import InvalidParameter
from petropath.missions.build import mission_cells, mission_problem
from petropath.missions.exact import EXACT_STATE_LIMIT, exact_state_bound, solve_exact
from petropath.missions.matrix import MatrixTimeout, TravelMatrix, travel_matrix
from petropath.missions.model import Mission
from petropath.missions.ortools_model import solve_ortools
from petropath.missions.problem import Problem
from petropath.missions.schedule import Schedule
from petropath.missions.screen import screen
from petropath.planners.result import Status

__all__ = ["solve", "SOLVERS"]

SOLVERS = ("auto", "exact", "ortools")


def solve(
    mission: Mission | Problem,
    *,
    time_limit_s: float = 10.0,
    seed: int = 0,
    solver: str = "auto",
    progress: bool = False,
    build_time_limit_s: float | None = None,
) -> Schedule:
    """Solve a mission: screen it, then the exact DP when it is small enough, else OR-Tools.

    Parameters
    ----------
    mission : Mission or Problem
        A loaded mission (its travel matrix is built here, one search per stop) or a problem
        (e.g. :func:`~petropath.missions.lilim.read_lilim`).
    time_limit_s : float
        OR-Tools' search time, seconds, in (0, 86400].
    seed : int
        Recorded in the schedule (the exact solver is deterministic; see :func:`solve_ortools`).
    solver : {"auto", "exact", "ortools"}
        ``auto``: exact when :func:`exact_state_bound` <= ``EXACT_STATE_LIMIT``, else OR-Tools.
    progress : bool
        A progress bar while the travel matrix builds.
    build_time_limit_s : float or None
        The most seconds the travel matrix of a mission may take (``None``: no bound); past it
        the schedule's status is ``timeout`` with a reason, and no solver runs. Its n (n - 1)
        timed legs take longer than the search on large missions (about a minute for 100 stops).

    Returns
    -------
    Schedule
        ``schedule.solver`` says which solver ran, ``schedule.optimal`` whether it is proven.
    """
    time_limit_s = float(check_number("time_limit_s", time_limit_s, lo=0, lo_open=True, hi=86400))
    seed = int(check_number("seed", seed, lo=0, integer=True))
    if build_time_limit_s is not None:
        build_time_limit_s = float(check_number("build_time_limit_s", build_time_limit_s, lo=0, lo_open=True))
    if solver not in SOLVERS:
        raise InvalidParameter(f"solver must be one of {', '.join(SOLVERS)}, got {solver!r}")
    t0 = time.perf_counter()
    leg_path = None
    if isinstance(mission, Mission):
        cells = mission_cells(mission)
        try:
            matrix = travel_matrix(
                mission.grid, cells, mission.fleet.robot, progress=progress, time_limit_s=build_time_limit_s
            )
        except MatrixTimeout as exc:
            unknown = mission_problem(mission, TravelMatrix.unknown(cells, mission.grid.resolution_m))
            spent = time.perf_counter() - t0
            return Schedule(unknown, (), Status.TIMEOUT, str(exc), "travel matrix", False, spent, seed)
        problem = mission_problem(mission, matrix)
        leg_path = matrix.path
    elif isinstance(mission, Problem):
        problem = mission
    else:
        raise InvalidParameter(f"solve needs a Mission or a Problem, got {type(mission).__name__}")
    reason = screen(problem)
    if reason is not None:
        return Schedule(
            problem, (), Status.INFEASIBLE, reason, "screen", True, time.perf_counter() - t0, seed, leg_path
        )
    result, exact_s = None, None
    if solver == "exact" or (solver == "auto" and exact_state_bound(problem) <= EXACT_STATE_LIMIT):
        # the time limit bounds the DP too (53,248 states took 13 s under a 1 s limit); auto gives
        # it half, and OR-Tools the rest when it does not finish
        t_exact = time.perf_counter()
        result = solve_exact(problem, time_limit_s=time_limit_s if solver == "exact" else 0.5 * time_limit_s)
        if result is None and solver == "exact":
            if time.perf_counter() - t_exact > time_limit_s:
                return Schedule(
                    problem, (), Status.TIMEOUT, f"the exact solver did not finish within {time_limit_s:g} s",
                    "exact", False, time.perf_counter() - t0, seed, leg_path,
                )  # fmt: skip
            raise InvalidParameter("the mission is too large for the exact solver; use solver='auto' or 'ortools'")
        exact_s = time.perf_counter() - t_exact
        time_limit_s = max(0.1 * time_limit_s, time_limit_s - exact_s)
    reason = None
    if result is None:
        result = solve_ortools(problem, time_limit_s=time_limit_s, seed=seed)
        if exact_s is not None and not result.success:
            # OR-Tools' reason gives its own share of the limit: say where the rest went
            reason = f"the exact solver did not finish in {exact_s:.3g} s, then {result.reason}"
    return Schedule(
        problem,
        result.routes,
        result.status,
        reason or result.reason,
        result.solver,
        result.optimal,
        time.perf_counter() - t0,
        seed,
        leg_path,
    )
