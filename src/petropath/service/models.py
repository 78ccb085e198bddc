"""Request bodies (pydantic): shapes and size limits, checked before any work.

A body that does not fit gets 422 naming the field (FastAPI's validation error); values the
library has rules for (a start in a wall, a planner parameter out of range) are left to the
library, whose message the service passes on.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, StrictBool, StrictFloat, StrictInt, model_validator

__all__ = ["PlanRequest", "TrajectoryRequest", "MissionRequest", "SimulateRequest", "MapUpload", "REQUEST_FIELDS"]

# Strict: a JSON true, "10" or 8.0 is not taken for a number (true would plan from (1, 1))
Coord = Annotated[StrictInt, Field(ge=-(2**31), lt=2**31)]
CellXY = tuple[Coord, Coord]
MapId = Annotated[str, Field(min_length=1, max_length=100, description="plant:SEED[:SIZE_M] or a name in the store")]
ParamValue = int | float | str | bool | None
Params = Annotated[dict[Annotated[str, Field(max_length=64)], ParamValue], Field(max_length=32)]
PlannerName = Annotated[str, Field(min_length=1, max_length=64)]


class _Body(BaseModel):
    model_config = ConfigDict(extra="forbid")


class PlanRequest(_Body):
    """``POST /api/plan``: one query."""

    map: MapId
    start: CellXY
    goal: CellXY
    planner: PlannerName = "astar"
    params: Params = Field(default_factory=dict)
    explored: StrictBool = Field(False, description="also return the explored cells (packed bits)")


#: :class:`petropath.Robot` fields by name (the rest keep their defaults; null only for an optional
#: limit such as ``max_total_accel_mps2``, as records write it)
RobotFields = Annotated[dict[Annotated[str, Field(max_length=64)], StrictFloat | None], Field(max_length=16)]
#: a heading, radians counter-clockwise from +x in the world frame
Heading = Annotated[StrictFloat, Field(ge=-1e6, le=1e6)]


class TrajectoryRequest(PlanRequest):
    """``POST /api/trajectory``: a query whose path becomes a timed trajectory, for ``robot``
    (:class:`petropath.Robot` fields; the rest keep their defaults) starting with heading
    ``start_heading_rad`` (radians, world frame; only for a robot that cannot pivot)."""

    robot: RobotFields = Field(default_factory=dict)
    start_heading_rad: Heading | None = None
    planner: PlannerName | None = Field(None, description="default: any_angle (astar on a cost layer)")


class MissionRequest(_Body):
    """``POST /api/mission``: exactly one of

    * ``stops``: one robot visits the cells (the first is where it starts), in the best order or
      as given, with ``service_time_s`` at each (:func:`petropath.routes.plan_route`);
    * ``mission``: a sample mission as :func:`petropath.missions.from_dict` reads it (robots,
      stations, samples, shift_s), without its ``map``, which is the request's ``map``; solved by
      :func:`petropath.missions.solve` within ``time_limit_s``.
    """

    map: MapId
    stops: Annotated[list[CellXY], Field(min_length=2, max_length=64)] | None = None
    mission: dict[str, Any] | None = None
    planner: PlannerName = "astar"
    params: Params = Field(default_factory=dict)
    optimize_order: StrictBool = True
    return_to_start: StrictBool = False
    service_time_s: Annotated[StrictFloat, Field(ge=0, le=3600)] = 0.0
    time_limit_s: Annotated[StrictFloat, Field(gt=0)] | None = None
    seed: Annotated[StrictInt, Field(ge=0, lt=2**31)] = 0

    @model_validator(mode="after")
    def _one_kind(self) -> MissionRequest:
        if (self.stops is None) == (self.mission is None):
            raise ValueError("give exactly one of stops (one robot's route) or mission (a sample mission)")
        return self

    def fields_of_the_other_kind(self) -> tuple[list[str], str]:
        """The fields set that only the other kind of request takes (they would be ignored
        silently, so the service refuses them, naming the first as the error's field), and
        what this request is."""
        if self.mission is not None:
            return sorted(self.model_fields_set & _ROUTE_ONLY), "a sample mission (mission)"
        return sorted(self.model_fields_set & _MISSION_ONLY), "a route (stops); its time limit is params.time_limit_s"


#: the fields of :class:`MissionRequest` only a route (``stops``) or only a sample mission takes
_ROUTE_ONLY = frozenset({"planner", "params", "optimize_order", "return_to_start", "service_time_s"})
_MISSION_ONLY = frozenset({"time_limit_s", "seed"})


class SimulateRequest(_Body):
    """``POST /api/simulate``: drive the plan with DWA around seeded temporary obstacles and
    ``people`` and ``carts`` crossing it (placed with ``movers_seed``, default ``seed``) (a job),
    for ``robot`` (:class:`petropath.Robot` fields; one with ``min_turn_radius_m > 0`` tracks a
    route with reversing) starting with heading ``start_heading_rad`` (default: facing its route)."""

    map: MapId
    start: CellXY
    goal: CellXY
    planner: PlannerName = "astar"
    temporary: Annotated[StrictInt, Field(ge=0, le=20)] = 3
    seed: Annotated[StrictInt, Field(ge=0, lt=2**31)] = 0
    people: Annotated[StrictInt, Field(ge=0, le=20, description="people walking across the route")] = 0
    carts: Annotated[StrictInt, Field(ge=0, le=20, description="carts pushed across the route")] = 0
    movers_seed: Annotated[StrictInt, Field(ge=0, lt=2**31, description="default: seed")] | None = None
    time_limit_s: Annotated[StrictFloat, Field(gt=0)] | None = None
    robot: RobotFields = Field(default_factory=dict)
    start_heading_rad: Heading | None = None


class MapUpload(_Body):
    """``POST /api/maps``: a map file's bytes, base64-encoded, in a format the library reads."""

    name: Annotated[str, Field(pattern=r"^[A-Za-z0-9_-]{1,64}$")]
    format: Literal["map", "npy", "png", "pgm"]
    data_base64: str
    resolution_m: Annotated[StrictFloat, Field(ge=1e-3, le=1000)] | None = None  # maps.limits.RESOLUTION_RANGE_M


#: the fields of every request body: the names a library error may point at (``PlanningError.field``)
REQUEST_FIELDS = frozenset(
    name for model in (PlanRequest, TrajectoryRequest, MissionRequest, SimulateRequest, MapUpload)
    for name in model.model_fields
)  # fmt: skip
