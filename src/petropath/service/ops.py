"""What the endpoints compute: plain functions of (store, config, request) run off the event loop.

Each returns JSON-ready records made by the results' own ``to_record()``; nothing here knows HTTP.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable
from typing import Any

import numpy as np

import petropath
from petropath.api import plan
from petropath.errors import InvalidGoal, InvalidParameter, InvalidQuery, InvalidStart
from petropath.maps.grid import GridMap
from petropath.motion import travel_time_s
from petropath.records import pack_mask, to_jsonable
from petropath.robot import Robot
from petropath.routes import plan_route
from petropath.service.config import ServiceConfig
from petropath.service.models import MissionRequest, PlanRequest, SimulateRequest, TrajectoryRequest
from petropath.service.store import MapStore

__all__ = ["limited_params", "plan_record", "trajectory_record", "mission_record", "check_simulation", "run_simulation"]

_SIM_DEFAULT_S = 120.0


def limited_params(config: ServiceConfig, params: dict[str, Any]) -> dict[str, Any]:
    """The planner parameters with the service's time limit: the default when none is given,
    refused above the maximum."""
    out = dict(params)
    limit = out.get("time_limit_s")
    if limit is None:
        out["time_limit_s"] = config.default_time_limit_s
    elif isinstance(limit, int | float) and not isinstance(limit, bool) and limit > config.max_time_limit_s:
        raise InvalidParameter(
            f"time_limit_s must be at most {config.max_time_limit_s:g} s on this service, got {limit!r}"
        )
    return out


def plan_record(store: MapStore, config: ServiceConfig, req: PlanRequest) -> dict[str, Any]:
    """``POST /api/plan``: :meth:`PlanResult.to_record` of the query."""
    grid = store.get(req.map)
    result = plan(grid, req.start, req.goal, req.planner, **limited_params(config, req.params))
    return result.to_record(explored=req.explored)


def _profile_trajectory(grid: GridMap, path_m: np.ndarray) -> dict[str, Any]:
    """A timed polyline from :func:`petropath.motion.travel_time_s` (its exact speed profile)."""
    total, profile = travel_time_s(path_m, return_profile=True)
    p = np.asarray(path_m, dtype=float).reshape(-1, 2)
    if len(p) == 0:
        return {"status": "no_path", "t_s": [], "xy_m": [], "speed_mps": [], "travel_time_s": None}
    s_v = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])
    xy = np.column_stack([np.interp(profile.s_m, s_v, p[:, 0]), np.interp(profile.s_m, s_v, p[:, 1])])
    return {
        "status": "success",
        "t_s": profile.t_s,
        "xy_m": xy,
        "speed_mps": profile.v_mps,
        "travel_time_s": total,
        "length_m": float(s_v[-1]),
    }


def trajectory_record(store: MapStore, config: ServiceConfig, req: TrajectoryRequest) -> dict[str, Any]:
    """``POST /api/trajectory``: the timed route.

    With :func:`petropath.plan_trajectory` (the trajectory layer) its ``Trajectory``; without it,
    the planner's path timed by :func:`petropath.motion.travel_time_s` (no corner rounding).
    Both answer ``{"source", "plan", "trajectory": {"t_s", "xy_m", "speed_mps", ...}}``.
    """
    grid = store.get(req.map)
    params = limited_params(config, req.params)
    plan_trajectory = getattr(petropath, "plan_trajectory", None)
    if plan_trajectory is not None:
        record = plan_trajectory(grid, req.start, req.goal, planner=req.planner, **params).to_record()
        return {"source": "petropath.plan_trajectory", "plan": record.pop("plan", None), "trajectory": record}
    result = plan(grid, req.start, req.goal, req.planner, **params)
    return {
        "source": "petropath.motion.travel_time_s",
        "plan": result.to_record(),
        "trajectory": to_jsonable(_profile_trajectory(grid, result.path_m)),
    }


def mission_record(store: MapStore, config: ServiceConfig, req: MissionRequest) -> dict[str, Any]:
    """``POST /api/mission``: one robot visits the stops (order optimised or given) with a schedule.

    Built on :func:`petropath.routes.plan_route`; the schedule drives each leg in its
    motion-model travel time (default robot) and waits ``service_time_s`` at every stop reached.
    """
    if len(req.stops) > config.max_stops:
        raise InvalidQuery(f"stops: at most {config.max_stops} stops on this service, got {len(req.stops)}")
    grid = store.get(req.map)
    route = plan_route(
        grid,
        req.stops,
        req.planner,
        optimize_order=req.optimize_order,
        return_to_start=req.return_to_start,
        **limited_params(config, req.params),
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


def check_simulation(store: MapStore, req: SimulateRequest) -> GridMap:
    """Refuse a bad simulation request at once (before a job is made): the map, start and goal."""
    grid = store.get(req.map)
    grid.check_cell(req.start, "start", InvalidStart)
    grid.check_cell(req.goal, "goal", InvalidGoal)
    return grid


def _simulation_fields(result: Any) -> dict[str, Any]:
    names = (
        "status", "reason", "t", "x", "y", "theta", "v", "omega", "collided", "min_clearance_m",
        "robot_radius_m", "replans", "replan_log", "global_paths", "start", "goal", "sim_time_s",
        "wall_time_s", "driven_length_m", "planner",
    )  # fmt: skip
    return to_jsonable({k: getattr(result, k) for k in names if hasattr(result, k)})


def run_simulation(
    grid: GridMap, config: ServiceConfig, req: SimulateRequest, progress: Callable[[float], None]
) -> dict[str, Any]:
    """The simulation job: seeded temporary obstacles on the route, then DWA driving through them."""
    from petropath.local import SimParams, place_temporary_obstacles, simulate

    scenario = place_temporary_obstacles(grid, req.start, req.goal, req.temporary, seed=req.seed, planner=req.planner)
    limit = min(req.time_limit_s or _SIM_DEFAULT_S, config.max_sim_time_s)
    kwargs: dict[str, Any] = {
        "true_map": scenario.true_map,
        "planner": req.planner,
        "params": SimParams(time_limit_s=limit),
    }
    if "progress" in inspect.signature(simulate).parameters:
        kwargs["progress"] = progress
    result = simulate(scenario.known_map, scenario.start, scenario.goal, **kwargs)
    record = result.to_record() if hasattr(result, "to_record") else _simulation_fields(result)
    return {
        "simulation": record,
        "temporary": to_jsonable(scenario.as_dict()),
        "temporary_mask": pack_mask(scenario.mask),
        "robot_radius_m": float(getattr(result, "robot_radius_m", Robot().radius_m)),
    }
