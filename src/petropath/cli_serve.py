"""``petropath serve``: the planning service and browser console on uvicorn."""

from __future__ import annotations

import json
import math
import os

import click

__all__ = ["serve_cmd"]


@click.command("serve")
@click.option(
    "--maps", "maps_dir", type=click.Path(file_okay=False, exists=True), default=None, help="map store folder"
)
@click.option("--host", default="127.0.0.1", show_default=True, help="address to bind (non-local needs --token)")
@click.option("--port", type=click.IntRange(0, 65535), default=8000, show_default=True, help="port")
@click.option("--token", default=None, envvar="PETROPATH_TOKEN", help="require 'Authorization: Bearer TOKEN' on /api")
@click.option(
    "--workers",
    type=click.IntRange(min=1),
    default=1,
    show_default=True,
    help="server processes; one process with --threads = cores already uses every core for plans (see "
    "docs/service_scaling.md); with more, uploaded maps and simulation jobs stay in the process that got them",
)
@click.option("--threads", type=click.IntRange(min=1), default=None, help="planning threads (default: cores)")
@click.option(
    "--max-body-mib", type=click.FloatRange(min=0, max=4096, min_open=True), default=32.0, show_default=True,
    help="body limit, MiB"
)
def serve_cmd(maps_dir, host, port, token, workers, threads, max_body_mib) -> None:
    """Serve the planning API (/api, OpenAPI docs at /docs) and the browser console (/)."""
    import uvicorn

    from petropath.service.app import CONFIG_ENV
    from petropath.service.config import ServiceConfig, is_local_host

    if not math.isfinite(max_body_mib):  # click's range lets NaN through (every comparison is false)
        raise click.BadParameter(f"{max_body_mib!r} is not a number in (0, 4096]", param_hint="'--max-body-mib'")
    if not is_local_host(host) and not token:
        raise click.ClickException(f"refusing to bind {host} without --token: anyone on the network could plan")
    options = {"maps_dir": maps_dir, "token": token, "max_body_bytes": int(max_body_mib * (1 << 20))}
    if threads:
        options["threads"] = threads
    ServiceConfig(**options)  # validate here, with one-line errors, before uvicorn starts
    os.environ[CONFIG_ENV] = json.dumps(options)  # the factory reads it in every worker process
    click.echo(f"petropath console at http://{host}:{port}/  (API docs at /docs)")
    if workers > 1:
        click.echo(f"{workers} worker processes: uploaded maps and simulation jobs are per process (not shared)")
    # proxy_headers=False: uvicorn otherwise takes X-Forwarded-For from a loopback peer as the
    # client's address, and any local client could name itself anew to pass the per-client job limit
    uvicorn.run(
        "petropath.service.app:app_from_env", factory=True, host=host, port=port, workers=workers,
        log_level="warning", proxy_headers=False,
    )  # fmt: skip
