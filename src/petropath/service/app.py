"""The FastAPI application: :func:`create_app`.

Every planning call runs on a thread pool (the compiled search releases the GIL, so concurrent
requests use every core) and is serialised to JSON there too; the event loop only moves bytes.
"""

from __future__ import annotations

import asyncio
import base64
import binascii
import functools
import io
import json
import logging
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from contextlib import asynccontextmanager
from importlib import resources
from typing import Any

import numpy as np
from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, Response
from fastapi.staticfiles import StaticFiles
from starlette.exceptions import HTTPException as StarletteHTTPException

import petropath
from petropath.errors import (
    InvalidGoal,
    InvalidMission,
    InvalidParameter,
    InvalidQuery,
    InvalidRobot,
    InvalidStart,
    MapFormatError,
    PlanningError,
    UnknownPlanner,
)
from petropath.records import pack_mask
from petropath.robot import Robot
from petropath.service import ops
from petropath.service.catalogue import planner_catalogue
from petropath.service.config import ServiceConfig
from petropath.service.guard import Guard
from petropath.service.jobs import JobStore, TooManyJobs
from petropath.service.models import (
    REQUEST_FIELDS,
    MapUpload,
    MissionRequest,
    PlanRequest,
    SimulateRequest,
    TrajectoryRequest,
)
from petropath.service.store import MapStore, UnknownMap, describe

__all__ = ["create_app", "app_from_env", "CONFIG_ENV"]

#: environment variable holding the JSON of ServiceConfig options for :func:`app_from_env`
CONFIG_ENV = "PETROPATH_SERVICE_CONFIG"

log = logging.getLogger("petropath.service")
STATIC = resources.files("petropath.service") / "static"

#: which request field a library error is about
_FIELDS: tuple[tuple[type, str], ...] = (
    (InvalidStart, "start"),
    (InvalidGoal, "goal"),
    (UnknownPlanner, "planner"),
    (MapFormatError, "data_base64"),
    (InvalidQuery, "stops"),
    (InvalidMission, "mission"),
    (InvalidRobot, "robot"),
    (InvalidParameter, "params"),
)


@functools.cache
def _named_fields() -> frozenset[str]:
    """Request fields an error may name directly: every field of a request body that is not
    also a planner parameter (``time_limit_s``, ``seed``: in ``/api/plan`` those are ``params``)."""
    from dataclasses import fields

    from petropath.planners.registry import available_planners, get_planner

    planner_params = {f.name for name in available_planners() for f in fields(get_planner(name).params_type)}
    return REQUEST_FIELDS - planner_params


def _field(exc: PlanningError) -> str:
    """The request field an error is about: the one it names (``PlanningError.field``) when
    that is a request field, else the one its type says (a planner parameter such as
    ``max_expansions`` is ``params``)."""
    if exc.field in _named_fields() or (isinstance(exc, ops.RequestFieldError) and exc.field):
        return exc.field
    return next((name for kind, name in _FIELDS if isinstance(exc, kind)), "body")


def _json(data: Any, status: int = 200) -> Response:
    return Response(json.dumps(data, allow_nan=False), status_code=status, media_type="application/json")


def _grid_layers(grid: petropath.GridMap) -> dict[str, Any]:
    """The grid for drawing: blocked cells, the robot's inflation band, and the cost layer (8-bit)."""
    inflated = grid.inflate(Robot().inflation_m).blocked & ~grid.blocked
    out: dict[str, Any] = {
        "width": grid.width,
        "height": grid.height,
        "blocked": pack_mask(grid.blocked),
        "inflation": pack_mask(inflated),
        "inflation_m": Robot().inflation_m,
        "cost": None,
    }
    if grid.cost is not None:
        c = grid.cost
        lo, hi = float(c.min()), float(c.max())
        levels = np.zeros(c.shape, np.uint8) if hi <= lo else np.round(255 * (c - lo) / (hi - lo)).astype(np.uint8)
        out["cost"] = {"min": lo, "max": hi, "levels_base64": base64.b64encode(levels.tobytes()).decode("ascii")}
    return out


def _png(grid: petropath.GridMap) -> bytes:
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(np.where(grid.blocked, 0, 255).astype(np.uint8), mode="L").save(buf, format="PNG")
    return buf.getvalue()


def create_app(config: ServiceConfig | None = None) -> FastAPI:
    """The service as an ASGI app (run it with uvicorn; see ``petropath serve``)."""
    config = config or ServiceConfig()
    store = MapStore(config)
    pool = ThreadPoolExecutor(max_workers=config.threads, thread_name_prefix="petropath-plan")
    jobs = JobStore(config.job_threads, config.max_jobs, config.max_pending_jobs, config.max_pending_jobs_per_client)

    @asynccontextmanager
    async def lifespan(app: FastAPI):
        # load the compiled search and the record's metric kernels from numba's cache before the
        # first request needs them
        await asyncio.get_running_loop().run_in_executor(
            pool, lambda: petropath.plan(petropath.GridMap(np.zeros((4, 4), bool)), (0, 0), (3, 3)).to_record()
        )
        yield
        pool.shutdown(wait=False, cancel_futures=True)
        jobs.shutdown()

    app = FastAPI(
        title="petropath",
        version=petropath.__version__,
        summary="Routes for a sample-transport robot across a petrochemical plant",
        lifespan=lifespan,
    )
    app.state.config, app.state.store, app.state.jobs = config, store, jobs

    async def offload(fn: Callable[..., Any], *args: Any) -> Response:
        """Run ``fn`` on the planning pool and JSON-encode its answer there too."""

        def work() -> bytes:
            return json.dumps(fn(*args), allow_nan=False).encode()

        body = await asyncio.get_running_loop().run_in_executor(pool, work)
        return Response(body, media_type="application/json")

    # ------------------------------------------------------------------ errors
    @app.exception_handler(PlanningError)
    async def planning_error(request: Request, exc: PlanningError) -> Response:
        return _json({"detail": str(exc), "field": _field(exc)}, 422)

    @app.exception_handler(TooManyJobs)
    async def too_many_jobs(request: Request, exc: TooManyJobs) -> Response:
        return Response(
            json.dumps({"detail": str(exc)}), status_code=429, media_type="application/json",
            headers={"Retry-After": "5"},
        )  # fmt: skip

    @app.exception_handler(StarletteHTTPException)
    async def http_error(request: Request, exc: StarletteHTTPException) -> Response:
        # a body FastAPI cannot parse (not UTF-8, nested too deep) comes here as a bare 400:
        # answer it like every other bad body
        if exc.status_code == 400:
            errors = [{"loc": ["body"], "msg": str(exc.detail), "type": "body_parse"}]
            return _json({"detail": f"body: {exc.detail}", "field": "body", "errors": errors}, 422)
        return Response(
            json.dumps({"detail": exc.detail}), status_code=exc.status_code, media_type="application/json",
            headers=getattr(exc, "headers", None),
        )  # fmt: skip

    @app.exception_handler(UnknownMap)
    async def unknown_map(request: Request, exc: UnknownMap) -> Response:
        return _json({"detail": str(exc.args[0]), "field": "map"}, 404)

    @app.exception_handler(RequestValidationError)
    async def bad_request(request: Request, exc: RequestValidationError) -> Response:
        errors = [
            {"loc": [str(p) for p in e.get("loc", ())], "msg": e.get("msg", ""), "type": e.get("type", "")}
            for e in exc.errors()
        ]
        first = errors[0]["loc"] if errors else []
        msg = errors[0]["msg"] if errors else "invalid request"
        if errors and errors[0]["type"] == "json_invalid":  # its loc is the character, not a field
            at = next((p for p in first if p != "body"), "?")
            return _json({"detail": f"body: {msg} at character {at}", "field": "body", "errors": errors}, 422)
        field = ".".join(p for p in first if p != "body") or "body"
        return _json({"detail": f"{field}: {msg}", "field": field, "errors": errors}, 422)

    @app.exception_handler(Exception)
    async def internal(request: Request, exc: Exception) -> Response:
        log.exception("internal error on %s %s", request.method, request.url.path)
        return _json({"detail": "internal error"}, 500)

    # ------------------------------------------------------------------ endpoints
    @app.get("/api/health")
    @app.head("/api/health", include_in_schema=False)
    async def health() -> Response:
        return _json({"status": "ok", "version": petropath.__version__, "threads": config.threads})

    @app.get("/api/planners")
    @app.head("/api/planners", include_in_schema=False)
    async def planners() -> Response:
        return _json({"planners": planner_catalogue()})

    @app.get("/api/maps")
    @app.head("/api/maps", include_in_schema=False)
    async def maps() -> Response:
        return _json({"maps": store.ids(), "generated": "plant:SEED[:SIZE_M] (0.1 m cells; default 10 m)"})

    @app.get("/api/maps/{map_id}")
    @app.head("/api/maps/{map_id}", include_in_schema=False)
    async def map_info(map_id: str) -> Response:
        return await offload(lambda: describe(map_id, store.get(map_id)))

    @app.get("/api/maps/{map_id}/grid")
    @app.head("/api/maps/{map_id}/grid", include_in_schema=False)
    async def map_grid(map_id: str) -> Response:
        return await offload(lambda: _grid_layers(store.get(map_id)))

    @app.get("/api/maps/{map_id}/grid.png")
    @app.head("/api/maps/{map_id}/grid.png", include_in_schema=False)
    async def map_png(map_id: str) -> Response:
        data = await asyncio.get_running_loop().run_in_executor(pool, lambda: _png(store.get(map_id)))
        return Response(data, media_type="image/png")

    @app.post("/api/maps", status_code=201)
    async def upload(body: MapUpload) -> Response:
        try:
            data = base64.b64decode(body.data_base64, validate=True)
        except (binascii.Error, ValueError):
            raise MapFormatError("data_base64 is not valid base64") from None
        grid = await asyncio.get_running_loop().run_in_executor(
            pool, lambda: store.add_upload(body.name, body.format, data, body.resolution_m)
        )
        return _json(describe(body.name, grid), 201)

    @app.post("/api/plan")
    async def plan(body: PlanRequest) -> Response:
        return await offload(ops.plan_record, store, config, body)

    @app.post("/api/trajectory")
    async def trajectory(body: TrajectoryRequest) -> Response:
        return await offload(ops.trajectory_record, store, config, body)

    @app.post("/api/mission")
    async def mission(body: MissionRequest) -> Response:
        return await offload(ops.mission_record, store, config, body)

    @app.post("/api/simulate", status_code=202)
    async def simulate(body: SimulateRequest, request: Request) -> Response:
        grid = await asyncio.get_running_loop().run_in_executor(pool, ops.check_simulation, store, config, body)
        client = request.client.host if request.client else ""
        job = jobs.submit("simulate", functools.partial(ops.run_simulation, grid, config, body), client)
        return Response(job.record_json(), status_code=202, media_type="application/json")

    @app.get("/api/jobs/{job_id}")
    @app.head("/api/jobs/{job_id}", include_in_schema=False)
    async def job(job_id: str) -> Response:
        found = jobs.get(job_id)
        if found is None:
            return _json({"detail": f"unknown job {job_id!r}", "field": "job_id"}, 404)
        return Response(found.record_json(), media_type="application/json")

    # ------------------------------------------------------------------ console
    @app.get("/", include_in_schema=False)
    @app.head("/", include_in_schema=False)
    async def console() -> FileResponse:
        return FileResponse(str(STATIC / "index.html"), media_type="text/html")

    app.mount("/static", StaticFiles(directory=str(STATIC)), name="static")
    app.add_middleware(
        Guard, token=config.token, max_body_bytes=config.max_body_bytes, body_timeout_s=config.body_timeout_s
    )
    return app


def app_from_env() -> FastAPI:
    """The app configured from ``$PETROPATH_SERVICE_CONFIG`` (JSON of ServiceConfig options):
    the factory uvicorn calls in each worker process of ``petropath serve``."""
    import os

    return create_app(ServiceConfig(**json.loads(os.environ.get(CONFIG_ENV, "{}"))))
