"""Sample missions: pickups, ordered assay chains, carrier capacity, deadlines, several robots.

    >>> from petropath import missions
    >>> m = missions.load("examples/plant_mission.yaml")        # doctest: +SKIP
    >>> s = missions.solve(m, time_limit_s=10, seed=0)          # doctest: +SKIP
    >>> s.status, s.solver, s.optimal, s.vehicles, s.makespan_s  # doctest: +SKIP
    >>> s.check()                                               # doctest: +SKIP
    []

Modules: :mod:`.model` (Mission, Fleet, Station, Sample), :mod:`.loader` (YAML + shipped JSON
Schema), :mod:`.matrix` (travel times, one search per stop), :mod:`.problem` (the solver-neutral
PDPTW with chains), :mod:`.build` (mission -> problem), :mod:`.screen` (proven-infeasible
requests), :mod:`.exact` (dynamic programme), :mod:`.ortools_model` (OR-Tools routing),
:mod:`.schedule` (Schedule, check, to_record), :mod:`.lilim` (Li & Lim reader), :mod:`.solve`.
"""

from __future__ import annotations

from petropath.missions.build import mission_problem
from petropath.missions.exact import solve_exact
from petropath.missions.lilim import is_lilim, read_lilim
from petropath.missions.loader import from_dict, load, schema
from petropath.missions.matrix import TravelMatrix, travel_matrix
from petropath.missions.model import Fleet, Mission, Sample, Station
from petropath.missions.ortools_model import solve_ortools
from petropath.missions.problem import Problem
from petropath.missions.schedule import Schedule, Visit
from petropath.missions.solve import solve

__all__ = [
    "Mission",
    "Fleet",
    "Station",
    "Sample",
    "load",
    "from_dict",
    "schema",
    "Problem",
    "mission_problem",
    "TravelMatrix",
    "travel_matrix",
    "solve",
    "solve_exact",
    "solve_ortools",
    "Schedule",
    "Visit",
    "read_lilim",
    "is_lilim",
]
