"""A mission becomes a :class:`~petropath.missions.problem.Problem`.

Locations are the distinct cells of the depots, stations and pickups; each sample is one
request: a pickup node (window ``[ready_s, due_s]``) then one node per assay at its station
(service time of the station, the same deadline). The objective is the total travel time
(``cost = travel``); distances are reported beside it.
"""

from __future__ import annotations

import numpy as np

from petropath._validate import check_flag, check_type
from petropath.errors import InvalidMission
from petropath.missions.matrix import TravelMatrix, travel_matrix
from petropath.missions.model import Mission
from petropath.missions.problem import Problem

__all__ = ["mission_cells", "mission_problem"]


def mission_cells(mission: Mission) -> list[tuple[int, int]]:
    """The distinct cells of a mission, depots first."""
    cells: list[tuple[int, int]] = []
    for c in [
        mission.fleet.start,
        mission.fleet.end,
        *(s.cell for s in mission.stations),
        *(s.pickup for s in mission.samples),
    ]:
        if c not in cells:
            cells.append(c)
    return cells


def mission_problem(mission: Mission, matrix: TravelMatrix | None = None, *, progress: bool = False) -> Problem:
    """The routing problem of ``mission`` (builds the travel matrix when not given).

    Raises InvalidMission (field ``mission`` or ``matrix``) when ``mission`` is not a
    :class:`Mission` or ``matrix`` is neither None nor a :class:`TravelMatrix`, and
    InvalidParameter when ``progress`` is not a bool.
    """
    check_type("mission", mission, Mission, InvalidMission)
    if matrix is not None:
        check_type("matrix", matrix, TravelMatrix, InvalidMission)
    progress = check_flag("progress", progress)
    cells = mission_cells(mission)
    if matrix is None:
        matrix = travel_matrix(mission.grid, cells, mission.fleet.robot, progress=progress)
    index = {c: i for i, c in enumerate(matrix.cells)}
    loc, ready, due, service, demand, labels, requests = [], [], [], [], [], [], []
    for s in mission.samples:
        chain = []
        stops = [(s.pickup, 0.0, s.ready_s, f"{s.name}@pickup")]
        stops += [(mission.station(a).cell, mission.station(a).service_s, 0.0, f"{s.name}@{a}") for a in s.assays]
        for j, (cell, serv, rdy, label) in enumerate(stops):
            chain.append(len(loc))
            loc.append(index[cell])
            ready.append(rdy)
            due.append(min(s.due_s, mission.shift_s))
            service.append(serv)
            demand.append(s.load if j == 0 else (-s.load if j == len(stops) - 1 else 0.0))
            labels.append(label)
        requests.append(tuple(chain))
    return Problem(
        name=mission.name,
        travel=matrix.travel_s,
        cost=matrix.travel_s,
        distance=matrix.distance_m,
        loc=np.array(loc),
        ready=np.array(ready),
        due=np.array(due),
        service=np.array(service),
        demand=np.array(demand),
        requests=tuple(requests),
        request_names=tuple(s.name for s in mission.samples),
        node_labels=tuple(labels),
        n_vehicles=mission.fleet.count,
        capacity=mission.fleet.capacity,
        start=index[mission.fleet.start],
        end=index[mission.fleet.end],
        horizon=mission.shift_s,
        vehicle_cost=0.0,
        coords=np.array(matrix.cells, float),
    )
