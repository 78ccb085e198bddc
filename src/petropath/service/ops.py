"""What the endpoints compute: plain functions of (store, config, request) run off the event loop.

Each returns JSON-ready records made by the results' own ``to_record()``; nothing here knows HTTP.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

from petropath.api import plan
from petropath.errors import InvalidGoal, InvalidMission, InvalidParameter, InvalidQuery, InvalidStart
from petropath.maps.grid import GridMap
from petropath.records import pack_mask, to_jsonable
from petropath.robot import Robot
from petropath.routes import plan_route
from petropath.service.config import ServiceConfig
from petropath.service.models import MissionRequest, PlanRequest, SimulateRequest, TrajectoryRequest
from petropath.service.store import MapStore
from petropath.trajectory import default_planner, plan_trajectory

__all__ = [
    "limited_params", "plan_record", "trajectory_record", "mission_record", "check_simulation", "run_simulation",
    "RequestFieldError",
]  # fmt: skip


class RequestFieldError(InvalidParameter):
    """A service limit on a top-level field of the request (``field``), such as a sample
    mission's ``time_limit_s``: named as it is, although planners have parameters of that name."""

_SIM_DEFAULT_S = 120.0

#: the most a request may set the parameters that bound the work of a planner with no time
#: limit: ``any_angle``'s graph sizes at their defaults (a request may lower them, not raise
#: them), its exact stage and refinement at about four times theirs (a plant map's query then
#: takes 5 ms, a Berlin_0_256 one at most 53 ms; exact_cells=1000000 took 133 s)
WORK_CAPS: dict[str, dict[str, float]] = {
    "any_angle": {
        "max_graph_cells": 10_000, "max_diagonal_cells": 20_000, "exact_cells": 2048,
        "refine_rounds": 16, "window_cells": 2, "thin_cells": 4.0, "theta_check_cells": 16_384,
    },
}  # fmt: skip


def limited_params(config: ServiceConfig, params: dict[str, Any], planner: str) -> dict[str, Any]:
    """The planner parameters with the service's limits: the default time limit when none is
    given (for a planner that has one), refused above the maximum; for a planner without one
    (``any_angle``), the parameters that bound its work refused above :data:`WORK_CAPS`."""
    for name, cap in WORK_CAPS.get(planner, {}).items():
        value = params.get(name)
        if isinstance(value, int | float) and not isinstance(value, bool) and value > cap:
            raise InvalidParameter(f"{name} must be at most {cap:g} on this service, got {value!r}", field="params")
    out = dict(params)
    limit = out.get("time_limit_s")
    if limit is None:
        if _has_time_limit(planner):
            out["time_limit_s"] = config.default_time_limit_s
    elif isinstance(limit, int | float) and not isinstance(limit, bool) and limit > config.max_time_limit_s:
        raise InvalidParameter(
            f"time_limit_s must be at most {config.max_time_limit_s:g} s on this service, got {limit!r}"
        )
    return out


def _has_time_limit(planner: str) -> bool:
    """Whether the planner takes ``time_limit_s`` (an unknown name is left to the library's error)."""
    from dataclasses import fields

    from petropath.errors import UnknownPlanner
    from petropath.planners.registry import get_planner

    try:
        return "time_limit_s" in {f.name for f in fields(get_planner(planner).params_type)}
    except UnknownPlanner:
        return True


def plan_record(store: MapStore, config: ServiceConfig, req: PlanRequest) -> dict[str, Any]:
    """``POST /api/plan``: :meth:`PlanResult.to_record` of the query."""
    grid = store.get(req.map)
    result = plan(grid, req.start, req.goal, req.planner, **limited_params(config, req.params, req.planner))
    return result.to_record(explored=req.explored)


def trajectory_record(store: MapStore, config: ServiceConfig, req: TrajectoryRequest) -> dict[str, Any]:
    """``POST /api/trajectory``: :func:`petropath.plan_trajectory`'s timed route for the request's
    robot (the default one unless ``robot`` names fields).

    Answers ``{"plan": PlanResult.to_record(), "trajectory": Trajectory.to_record()}``: the plan
    the trajectory was built on (on the map inflated for the robot; with ``explored`` when asked)
    beside the trajectory's record without its nested copy of it.
    """
    grid = store.get(req.map)
    planner = req.planner or default_planner(grid)
    params = limited_params(config, req.params, planner)
    # a route with reversing (a robot that cannot pivot) gets the plan's time limit again: its
    # Hybrid A* searches ran a minute for a 100 m turning radius whatever the limit said
    reversing_s = params.get("time_limit_s", config.default_time_limit_s)
    traj = plan_trajectory(
        grid, req.start, req.goal, robot=Robot.from_dict(req.robot), planner=planner,
        start_heading_rad=req.start_heading_rad, reversing_time_limit_s=reversing_s, **params,
    )  # fmt: skip
    record = traj.to_record()
    record.pop("plan", None)
    plan_rec = traj.plan.to_record(explored=req.explored) if traj.plan is not None else None
    return {"plan": plan_rec, "trajectory": record}


def mission_record(store: MapStore, config: ServiceConfig, req: MissionRequest) -> dict[str, Any]:
    """``POST /api/mission``: a sample mission solved, or one robot's route through stops."""
    wrong, kind = req.fields_of_the_other_kind()
    if wrong:  # checked here, not in the model, so that the answer's field is the field itself
        raise RequestFieldError(f"{', '.join(wrong)}: not a field of {kind}", field=wrong[0])
    if req.mission is not None:
        return _sample_mission(store, config, req)
    return _route_mission(store, config, req)


def _sample_mission(store: MapStore, config: ServiceConfig, req: MissionRequest) -> dict[str, Any]:
    """:func:`petropath.missions.solve` on the request's mission, on the request's map:
    ``{"source", "schedule": Schedule.to_record()}``."""
    from petropath import missions

    spec = dict(req.mission)
    if "map" in spec:
        raise InvalidMission("mission.map: the map is the request's map field (a request never names a file)")
    samples = spec.get("samples")
    if isinstance(samples, list) and len(samples) > config.max_samples:
        raise InvalidMission(
            f"mission.samples: at most {config.max_samples} samples on this service, got {len(samples)}"
        )
    limit = config.default_time_limit_s if req.time_limit_s is None else req.time_limit_s
    if limit > config.max_time_limit_s:
        raise RequestFieldError(
            f"time_limit_s must be at most {config.max_time_limit_s:g} s on this service, got {limit}",
            field="time_limit_s",
        )
    spec["map"], base = store.mission_map(req.map)
    mission = missions.from_dict(spec, base=base, name=str(spec.get("name", "mission")))
    # the travel matrix (n (n - 1) timed legs) is bounded by the limit too, or a large mission
    # would run for minutes whatever limit it asked for
    schedule = missions.solve(mission, time_limit_s=limit, seed=req.seed, build_time_limit_s=limit)
    return {"source": "petropath.missions.solve", "schedule": schedule.to_record()}


def _route_mission(store: MapStore, config: ServiceConfig, req: MissionRequest) -> dict[str, Any]:
    """One robot visits the stops (order optimised or given) with a schedule; the searches of
    the whole route share one time budget, ``params.time_limit_s`` (or the service's default).

    Built on :func:`petropath.routes.plan_route`; the schedule drives each leg in its
    motion-model travel time (default robot) and waits ``service_time_s`` at every stop reached.
    """
    if len(req.stops) > config.max_stops:
        raise InvalidQuery(
            f"stops: at most {config.max_stops} cells on this service (the start, the stops and the goal), "
            f"got {len(req.stops)}"
        )
    grid = store.get(req.map)
    params = limited_params(config, req.params, req.planner)
    route = plan_route(
        grid,
        req.stops,
        req.planner,
        optimize_order=req.optimize_order,
        return_to_start=req.return_to_start,
        # one budget for every search of the route (ordering 12 stops searches 132 pairs)
        time_budget_s=params.get("time_limit_s", config.default_time_limit_s),
        **params,
    )
    rows, t = [], 0.0
    for leg_index, leg in enumerate(route.legs):
        drive = leg.metrics["travel_time_s"] if leg.success else math.inf
        rows.append(
            {"kind": "drive", "leg": leg_index, "from": leg.start, "to": leg.goal, "start_s": t, "end_s": t + drive}
        )
        t += drive
        if req.service_time_s > 0 and math.isfinite(t):
            rows.append(
                {"kind": "service", "leg": leg_index, "at": leg.goal, "start_s": t, "end_s": t + req.service_time_s}
            )
            t += req.service_time_s
    return to_jsonable(
        {"source": "petropath.routes.plan_route", "route": route.to_record(), "schedule": rows, "makespan_s": t}
    )


def check_simulation(store: MapStore, config: ServiceConfig, req: SimulateRequest) -> GridMap:
    """Refuse a bad simulation request at once (before a job is made): the map, start, goal,
    planner, robot and a time limit above the service's (it was cut to it silently)."""
    from petropath.planners.registry import get_planner

    if req.time_limit_s is not None and req.time_limit_s > config.max_sim_time_s:
        raise RequestFieldError(
            f"time_limit_s must be at most {config.max_sim_time_s:g} s on this service, got {req.time_limit_s:g}",
            field="time_limit_s",
        )
    grid = store.get(req.map)
    get_planner(req.planner)
    grid.check_cell(req.start, "start", InvalidStart)
    grid.check_cell(req.goal, "goal", InvalidGoal)
    Robot.from_dict(req.robot)
    return grid


def run_simulation(
    grid: GridMap, config: ServiceConfig, req: SimulateRequest, progress: Callable[[float], None]
) -> dict[str, Any]:
    """The simulation job: seeded temporary obstacles on the route and people and carts across
    it, then DWA driving through them."""
    from petropath.local import SimParams, place_moving_obstacles, place_temporary_obstacles, simulate

    t0 = time.perf_counter()  # the job's wall-clock budget covers the placing too
    robot = Robot.from_dict(req.robot)
    scenario = place_temporary_obstacles(
        grid, req.start, req.goal, req.temporary, seed=req.seed, planner=req.planner, robot=robot
    )
    crowd = place_moving_obstacles(
        scenario.true_map,  # the world: people walk round the temporary obstacles too
        grid.cells_to_world(scenario.reference_path),
        people=req.people,
        carts=req.carts,
        seed=req.seed if req.movers_seed is None else req.movers_seed,
        robot=robot,
    )
    limit = min(req.time_limit_s or _SIM_DEFAULT_S, config.max_sim_time_s)
    # (on a 4M-cell map placing 20 + 20 movers and 20 obstacles took 55 s of a 120 s budget,
    # and the job ran 135 s)
    wall = max(config.max_sim_wall_s - (time.perf_counter() - t0), 1e-3)
    result = simulate(
        scenario.known_map,
        scenario.start,
        scenario.goal,
        true_map=scenario.true_map,
        robot=robot,
        planner=req.planner,
        params=SimParams(
            time_limit_s=limit, wall_limit_s=wall, start_theta_rad=req.start_heading_rad
        ),
        progress=progress,
        movers=crowd.movers,
    )
    return {
        "simulation": result.to_record(),
        "temporary": to_jsonable(scenario.as_dict()),
        "mover_placement": to_jsonable(crowd.as_dict()),
        "temporary_mask": pack_mask(scenario.mask),
    }
