"""petropath: route planning for a sample-transport robot in a petrochemical plant.

Quick use::

    >>> import petropath as pp
    >>> grid = pp.plant_map(seed=0)            # the paper's 100 dm x 100 dm floor, 1 dm cells
    >>> start, goal = pp.plant_query(grid)
    >>> result = pp.plan(grid, start, goal, planner="astar")
    >>> result.status
    <Status.SUCCESS: 'success'>
"""

from __future__ import annotations

from petropath.api import plan
from petropath.errors import (
    InvalidGoal,
    InvalidMap,
    InvalidMission,
    InvalidParameter,
    InvalidQuery,
    InvalidRobot,
    InvalidStart,
    MapFormatError,
    PlanningError,
    UnknownPlanner,
)
from petropath.maps.formats import Scenario, load_map, read_movingai_scen, save_map
from petropath.maps.grid import GridMap
from petropath.maps.plant import plant_map, plant_query
from petropath.metrics import path_metrics
from petropath.planners.registry import available_planners, get_planner
from petropath.planners.result import PlanResult, Status
from petropath.robot import Robot
from petropath.routes import RouteResult, plan_route

# from here on ``petropath.trajectory`` is the function; import the package's modules with
# ``from petropath.trajectory.<module> import ...``
from petropath.trajectory import Trajectory, plan_trajectory, trajectory

__version__ = "0.1.0"

__all__ = [
    "GridMap",
    "Robot",
    "load_map",
    "save_map",
    "read_movingai_scen",
    "Scenario",
    "plant_map",
    "plant_query",
    "plan",
    "plan_route",
    "RouteResult",
    "plan_trajectory",
    "trajectory",
    "Trajectory",
    "path_metrics",
    "available_planners",
    "get_planner",
    "PlanResult",
    "Status",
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
    "__version__",
]
