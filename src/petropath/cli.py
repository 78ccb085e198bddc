"""The command line: parse, call the library, print, write files. Nothing else lives here.

petropath plan --plant 0 --out out/            # plan across the built-in plant map
petropath plan --map arena.map --start 1 11 --goal 1 12 --planner dijkstra --out out/
petropath map generate --seed 3 --out plant.yaml
petropath planners
"""

from __future__ import annotations

import dataclasses
import functools
import json
import sys
import warnings
from pathlib import Path
from typing import Any

import click

from petropath._files import WriteError, output_dir, writing
from petropath._validate import check_number
from petropath.cli_mission import mission_cmd
from petropath.cli_serve import serve_cmd
from petropath.cli_sweep import scheduler_option, sweep_cmd
from petropath.cli_trajectory import parse_robot, robot_fields_option, robot_option, trajectory_rows, write_trajectory
from petropath.errors import InvalidGoal, InvalidParameter, InvalidStart, PlanningError
from petropath.maps.formats import load_map, save_map
from petropath.maps.grid import GridMap
from petropath.maps.plant import PAPER_RESOLUTION_M, PAPER_SIZE_M, plant_map, plant_query
from petropath.planners.registry import available_planners, get_planner, make_params
from petropath.planners.result import Status
from petropath.records import to_jsonable

__all__ = ["main", "cli"]


def _planner_fields() -> dict[str, dataclasses.Field]:
    """Every parameter field of every registered planner, by name (first declaration wins)."""
    out: dict[str, dataclasses.Field] = {}
    for spec in available_planners().values():
        for f in dataclasses.fields(spec.params_type):
            out.setdefault(f.name, f)
    return out


def _parse_value(text: str) -> Any:
    low = text.strip().lower()
    if low in ("none", "null", ""):
        return None
    if low in ("true", "false"):
        return low == "true"
    for conv in (int, float):
        try:
            return conv(text)
        except ValueError:
            pass
    return text


def _planner_options(func: Any) -> Any:
    for name, f in reversed(list(_planner_fields().items())):
        opt = "--" + name.replace("_", "-")
        func = click.option(opt, name, default=None, metavar="VALUE", help=f.metadata.get("help", ""))(func)
    return func


def write_json(path: Path, data: Any) -> None:
    with writing(path) as p:
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(json.dumps(to_jsonable(data), indent=2) + "\n")


class _OneLineErrors(click.Group):
    """Turn input errors into one-line CLI errors (exit code 1) instead of tracebacks: petropath's
    own (:class:`PlanningError`), click's usage errors (bad or missing options), files that
    cannot be written or read (OSError, naming the path), and running out of memory."""

    def parse_args(self, ctx: click.Context, args: list[str]) -> list[str]:
        for k, arg in enumerate(args):
            # an empty value was taken as no value: `--out ""` wrote nothing, `--planner ""` ran astar
            if arg == "" or (isinstance(arg, str) and arg.startswith("--") and arg.endswith("=")):
                what = arg[:-1] if arg else (args[k - 1] if k else "an argument")
                raise click.ClickException(f"{what}: an empty value")
        try:
            return super().parse_args(ctx, args)
        except click.UsageError as exc:
            if type(exc).__name__ == "NoArgsIsHelpError":  # bare `petropath`: the help, as click prints it
                raise
            raise click.ClickException(_one_line(exc.format_message())) from None

    def invoke(self, ctx: click.Context) -> Any:
        try:
            return super().invoke(ctx)
        except click.UsageError as exc:
            # click's own exit code 2 (with usage lines) is the code of "a valid query, no
            # path": a bad option is a one-line error with exit code 1 like every other
            if type(exc).__name__ == "NoArgsIsHelpError":  # `petropath map`: its help
                raise
            raise click.ClickException(_one_line(exc.format_message())) from None
        except PlanningError as exc:
            raise click.ClickException(_one_line(str(exc))) from None
        except BrokenPipeError:
            raise  # click's own handling (a closed pipe, e.g. `| head`, is not an error to report)
        except WriteError as exc:  # an output: "cannot write PATH: REASON" (the writer named the file)
            raise click.ClickException(_one_line(str(exc))) from None
        except OSError as exc:
            where = exc.filename if exc.filename is not None else ""
            what = exc.strerror or str(exc)
            raise click.ClickException(_one_line(f"{where}: {what}" if where else what)) from None
        except MemoryError:
            raise click.ClickException("out of memory (try a smaller map or set PETROPATH_MAX_CELLS lower)") from None


def _one_line(text: str) -> str:
    return " ".join(text.split())


@click.group(cls=_OneLineErrors)
@click.version_option(package_name="petropath")
def cli() -> None:
    """petropath: routes for a sample-transport robot across a petrochemical plant."""


def _inflated(grid: GridMap, inflate_m: float) -> GridMap:
    """``grid`` inflated by ``--inflate-m`` (checked under that name: the library's says radius_m)."""
    inflate_m = check_number("--inflate-m", inflate_m, lo=0, hi=1e12)
    return grid.inflate(inflate_m) if inflate_m else grid


def _load_grid(
    map_path: str | None, plant: int | None, size_m: float, resolution_m: float | None, inflate_m: float
) -> tuple[GridMap, dict]:
    if (map_path is None) == (plant is None):
        raise click.ClickException("give exactly one of --map FILE or --plant SEED")
    ctx = click.get_current_context(silent=True)
    zones = ctx.meta.get("petropath.caution_zones", 0) if ctx is not None else 0
    if plant is not None:
        grid = plant_map(
            plant,
            width_m=size_m,
            height_m=size_m,
            resolution_m=PAPER_RESOLUTION_M if resolution_m is None else resolution_m,
            caution_zones=zones,
        )
        source = {"plant_seed": plant, "size_m": size_m, **({"caution_zones": zones} if zones else {})}
    else:
        if zones:
            raise click.ClickException("--caution-zones applies to --plant maps only")
        if ctx is not None and ctx.get_parameter_source("size_m") is click.core.ParameterSource.COMMANDLINE:
            raise click.ClickException("--size-m applies to --plant maps only (a map file has its own size)")
        grid = load_map(map_path, resolution_m=resolution_m)
        source = {"map_file": str(map_path)}
    grid = _inflated(grid, inflate_m)
    source.update(
        name=grid.name,
        width=grid.width,
        height=grid.height,
        resolution_m=grid.resolution_m,
        origin_m=grid.origin_m,
        inflate_m=inflate_m,
        blocked_fraction=float(grid.blocked.mean()),
    )
    return grid, source


def _caution_zones_option() -> Any:
    """--caution-zones N, kept in the context (not a parameter) so commands' signatures stay as they are."""

    def remember(ctx: click.Context, _param: click.Parameter, value: int) -> int:
        ctx.meta["petropath.caution_zones"] = value
        return value

    return click.option(
        "--caution-zones",
        type=click.IntRange(min=0),
        default=0,
        show_default=True,
        expose_value=False,
        callback=remember,
        help="plant only: add N caution zones (passable, cost multiplier 2-4) as a cost layer",
    )


def _map_options(func: Any) -> Any:
    opts = [
        click.option(
            "--map", "map_path", type=click.Path(dir_okay=False), help="map file: .map, .yaml (ROS), .npy or an image"
        ),
        click.option(
            "--plant", type=int, default=None, metavar="SEED", help="generate the plant map with this seed instead"
        ),
        click.option(
            "--size-m",
            type=float,
            default=PAPER_SIZE_M,
            show_default=True,
            help="plant floor side, metres (--plant only)",
        ),
        click.option(
            "--resolution-m",
            type=float,
            default=None,
            help="metres per cell (plant default 0.1; files: their own or 1.0)",
        ),
        click.option(
            "--inflate-m", type=float, default=0.0, show_default=True, help="inflate obstacles by this radius, metres"
        ),
        _caution_zones_option(),
    ]
    for o in reversed(opts):
        func = o(func)
    return func


def _query(grid: GridMap, start: Any, goal: Any, *, free: bool = False) -> tuple[tuple[int, int], tuple[int, int]]:
    """The given start and goal, or the plant query's corners for those not given.

    A plant map's corners are always free and connected; on a map file (or an inflated map) a
    corner may be blocked, and with ``free`` that is an error naming the default and the option
    to give instead (``simulate`` snaps a blocked start or goal to a free cell itself)."""
    defaults = plant_query(grid)
    cells = []
    kinds = (("start", InvalidStart), ("goal", InvalidGoal))
    for given, default, (what, error) in zip((start, goal), defaults, kinds, strict=True):
        if given:
            cells.append(tuple(given))
            continue
        if free and grid.blocked[default[1], default[0]]:
            raise error(f"the default {what} {default} is inside an obstacle on this map: give --{what} X Y")
        cells.append(default)
    return cells[0], cells[1]


def _query_options(func: Any) -> Any:
    """--start X Y and --goal X Y, defaulting to the plant query's corners."""
    func = click.option(
        "--goal", nargs=2, type=int, default=None, metavar="X Y",
        help="goal cell (default: 2 % of the side in from the bottom-right corner, the plant query)",
    )(func)  # fmt: skip
    return click.option(
        "--start", nargs=2, type=int, default=None, metavar="X Y",
        help="start cell (default: 2 % of the side in from the top-left corner, at least 1 cell)",
    )(func)  # fmt: skip


@cli.command("plan")
@_map_options
@_query_options
@click.option(
    "--planner",
    default=None,
    help="planner name (see `petropath planners`); default astar, or the trajectory planner with --trajectory",
)
@_planner_options
@robot_option
@click.option(
    "--out", "out_dir", type=click.Path(file_okay=False), default=None, help="write result.json and plan.png here"
)
@click.option("--no-figure", is_flag=True, help="skip plan.png")
def plan_cmd(
    map_path,
    plant,
    size_m,
    resolution_m,
    inflate_m,
    start,
    goal,
    planner,
    with_trajectory,
    robot_fields,
    start_heading_rad,
    out_dir,
    no_figure,
    **options,
) -> None:
    """Plan one route and print its metrics; optionally write result.json and plan.png."""
    from petropath.api import plan
    from petropath.trajectory.api import default_planner, plan_trajectory

    if out_dir:
        output_dir(out_dir)

    grid, source = _load_grid(map_path, plant, size_m, resolution_m, inflate_m)
    start, goal = _query(grid, start, goal, free=True)
    planner = planner or (default_planner(grid) if with_trajectory else "astar")
    spec = get_planner(planner)
    given = {k: _parse_value(v) for k, v in options.items() if v is not None}
    params = make_params(spec, **given)
    traj = None
    if with_trajectory:
        traj = plan_trajectory(
            grid, start, goal, robot=parse_robot(robot_fields), planner=planner, start_heading_rad=start_heading_rad,
            **given,
        )  # fmt: skip
        if traj.plan is None:  # refused before planning (e.g. the start too close to an obstacle)
            click.echo(f"trajectory  {traj.status.value} ({traj.reason})")
            if out_dir:  # "a valid query without a path exits 2 after writing its record"
                record = {"map": source, "start": list(start), "goal": list(goal), "planner": planner}
                record["trajectory"] = {**traj.metrics, "robot": traj.robot.as_dict()}
                write_json(Path(out_dir) / "result.json", record)
                click.echo(f"wrote {Path(out_dir) / 'result.json'}")
            sys.exit(2)
        result = traj.plan
    else:
        if start_heading_rad is not None:
            raise InvalidParameter(
                "--start-heading needs --trajectory (a grid planner takes its own start_heading_deg option)"
            )
        result = plan(grid, start, goal, planner, params=params)
        if robot_fields:  # the printed travel time is this robot's, not the default one's
            result = dataclasses.replace(result, robot=parse_robot(robot_fields))
    metrics = result.metrics
    rows = [
        ("map", f"{grid.name or '-'} {grid.width}x{grid.height} @ {grid.resolution_m:g} m"),
        ("planner", planner),
        ("status", f"{result.status.value} ({result.reason})"),
        ("start -> goal", f"{result.start} -> {result.goal}"),
        ("length", f"{result.length:.3f} cells = {result.length_m:.3f} m"),
        ("cost", f"{result.cost:.3f}"),
        (
            "turns",
            f"{metrics['turns']} (max {metrics['max_turn_deg']:.0f} deg, total {metrics['total_turn_deg']:.0f} deg)",
        ),
        (
            "min clearance",
            f"{metrics['min_clearance_m']:.3f} m" + (" (on the map inflated for the robot)" if with_trajectory else ""),
        ),
        ("travel time", f"{metrics['travel_time_s']:.2f} s (the robot stopping to pivot at each corner)"),
        ("expanded", f"{result.expanded}"),
        ("time", f"{result.time_s * 1e3:.2f} ms"),
    ]
    if traj is not None:
        rows += trajectory_rows(traj)
    width = max(len(k) for k, _ in rows)
    for k, v in rows:
        click.echo(f"{k:<{width}}  {v}")
    if out_dir:
        out = Path(out_dir)
        record = {"map": source, **result.to_record()}
        if traj is not None:
            record["trajectory"] = {**traj.metrics, "robot": traj.robot.as_dict()}
        write_json(out / "result.json", record)
        click.echo(f"wrote {out / 'result.json'}")
        if not no_figure:
            from petropath.plotting import plot_result, save_figure

            fig_path = save_figure(plot_result(result.grid, result), out / "plan.png")
            click.echo(f"wrote {fig_path}")
        if traj is not None and traj.success:
            for written in write_trajectory(out, grid, traj, figure=not no_figure):
                click.echo(f"wrote {written}")
    if not result.success or (traj is not None and not traj.success):
        sys.exit(2)


@cli.command("planners")
def planners_cmd() -> None:
    """List the registered planners and their parameters."""
    for name, spec in available_planners().items():
        click.echo(f"{name}: {spec.summary}")
        for f in dataclasses.fields(spec.params_type):
            click.echo(f"    --{f.name.replace('_', '-')} (default {f.default!r}): {f.metadata.get('help', '')}")


@cli.group("map")
def map_group() -> None:
    """Generate, convert, inflate and describe maps."""


@map_group.command("generate")
@click.option("--seed", type=int, default=0, show_default=True, help="random seed")
@click.option("--size-m", type=float, default=PAPER_SIZE_M, show_default=True, help="floor side, metres")
@click.option("--resolution-m", type=float, default=PAPER_RESOLUTION_M, show_default=True, help="metres per cell")
@click.option("--equipment", type=int, default=None, help="number of equipment blocks (default 12)")
@click.option("--hazards", type=int, default=None, help="number of hazardous zones (default 4)")
@click.option("--safety-m", type=float, default=None, help="safety distance the obstacles are inflated by, metres")
@_caution_zones_option()
@click.option(
    "--out", "out_path", type=click.Path(dir_okay=False), required=True, help="output: .map, .yaml, .npy, .png or .pgm"
)
def map_generate(seed, size_m, resolution_m, equipment, hazards, safety_m, out_path) -> None:
    """Generate a seeded plant map and save it."""
    grid = plant_map(
        seed,
        width_m=size_m,
        height_m=size_m,
        resolution_m=resolution_m,
        n_equipment=equipment,
        n_hazards=hazards,
        safety_distance_m=safety_m,
        caution_zones=click.get_current_context().meta.get("petropath.caution_zones", 0),
    )
    save_map(grid, out_path)
    s, g = plant_query(grid)
    click.echo(
        f"wrote {out_path}: {grid.width}x{grid.height} cells, {grid.blocked.mean():.1%} blocked; query {s} -> {g}"
    )


@map_group.command("convert")
@click.argument("src", type=click.Path(dir_okay=False))
@click.argument("dst", type=click.Path(dir_okay=False))
@click.option("--resolution-m", type=float, default=None, help="metres per cell for formats that do not store it")
@click.option(
    "--inflate-m", type=float, default=0.0, show_default=True, help="inflate obstacles by this radius, metres"
)
def map_convert(src, dst, resolution_m, inflate_m) -> None:
    """Convert SRC to DST (formats by suffix), optionally inflating obstacles."""
    grid = _inflated(load_map(src, resolution_m=resolution_m), inflate_m)
    save_map(grid, dst)
    click.echo(f"wrote {dst}: {grid.width}x{grid.height} cells, {grid.blocked.mean():.1%} blocked")


@map_group.command("info")
@click.argument("src", type=click.Path(dir_okay=False))
@click.option("--resolution-m", type=float, default=None, help="metres per cell for formats that do not store it")
def map_info(src, resolution_m) -> None:
    """Describe a map file."""
    grid = load_map(src, resolution_m=resolution_m)
    click.echo(
        f"{src}: {grid.width}x{grid.height} cells, {grid.resolution_m:g} m/cell, origin {grid.origin_m}, "
        f"{grid.blocked.mean():.1%} blocked"
        + (
            f", cost multipliers {float(grid.cost[~grid.blocked].min()):g}..{float(grid.cost.max()):g}"
            if grid.has_cost
            else ""
        )
    )


@cli.command("route")
@_map_options
@click.option(
    "--stop",
    "stops",
    nargs=2,
    type=int,
    multiple=True,
    metavar="X Y",
    required=True,
    help="a stop (repeat; the first is the start)",
)
@click.option("--optimize-order", is_flag=True, help="visit the stops after the first in the cheapest order")
@click.option("--return-to-start", is_flag=True, help="come back to the first stop")
@click.option("--planner", default="astar", show_default=True, help="planner for every leg")
@_planner_options
@click.option(
    "--out", "out_dir", type=click.Path(file_okay=False), default=None, help="write route.json and route.png here"
)
def route_cmd(
    map_path,
    plant,
    size_m,
    resolution_m,
    inflate_m,
    stops,
    optimize_order,
    return_to_start,
    planner,
    out_dir,
    **options,
) -> None:
    """Plan a multi-stop sample run (sampling point -> testing stations)."""
    from petropath.routes import plan_route

    if out_dir:
        output_dir(out_dir)

    grid, source = _load_grid(map_path, plant, size_m, resolution_m, inflate_m)
    given = {k: _parse_value(v) for k, v in options.items() if v is not None}
    make_params(get_planner(planner), **given)  # validate once, with the planner's own messages
    r = plan_route(
        grid,
        [tuple(s) for s in stops],
        planner,
        optimize_order=optimize_order,
        return_to_start=return_to_start,
        **given,
    )
    click.echo(f"status   {r.status.value} ({r.reason})")
    click.echo(
        f"order    {' -> '.join(str(r.stops[i]) for i in r.order)}{' -> back' if return_to_start else ''} ({r.method})"
    )
    click.echo(f"length   {r.length:.3f} cells = {r.length_m:.3f} m over {len(r.legs)} legs")
    click.echo(f"time     {r.time_s * 1e3:.2f} ms")
    if out_dir:
        out = Path(out_dir)
        write_json(out / "route.json", {"map": source, **r.to_record()})
        click.echo(f"wrote {out / 'route.json'}")
        from petropath.plotting import plot_route, save_figure

        click.echo(f"wrote {save_figure(plot_route(grid, r), out / 'route.png')}")
    if not r.success:
        sys.exit(2)


@cli.command("experiments")
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False),
    default=None,
    help="output folder (default results/<timestamp>)",
)
@click.option("--quick", is_flag=True, help="a small subset (3 small maps, 1 large, 1 repeat) for CI")
@click.option("--jobs", type=click.IntRange(min=1), default=None, help="worker processes (default: all cores)")
@click.option(
    "--only",
    "only",
    multiple=True,
    type=click.Choice(["corner", "guidance", "step", "rrt"]),
    help="run only these experiments (repeat)",
)
@click.option(
    "--seeds",
    type=click.IntRange(min=0, max=10_000),
    default=None,
    help="number of extra 100 x 100 seeds beyond the paper's five (at most 10,000)",
)
@click.option("--no-simulation", is_flag=True, help="skip the DWA run of Fig. 12")
@scheduler_option
@click.option(
    "--resume",
    "resume_dir",
    type=click.Path(file_okay=False),
    default=None,
    help="continue the interrupted run in this folder: trials already recorded there are not run again",
)
@click.option(
    "--docs",
    "docs_dir",
    type=click.Path(file_okay=False),
    default=None,
    help="also write DOCS/experiments.md and DOCS/figures/ from this run",
)
def experiments_cmd(out_dir, quick, jobs, only, seeds, no_simulation, scheduler, resume_dir, docs_dir) -> None:
    """Reproduce the paper's tables and figures from seeded maps, with verdicts."""
    import dataclasses as dc
    import os
    import time as _time

    from petropath.experiments import RunConfig, run_experiments, write_docs

    config = RunConfig.quick() if quick else RunConfig()
    changes = {}
    only = tuple(dict.fromkeys(only))  # "--only corner --only corner" ran and counted every trial twice
    if only:
        changes["experiments"] = only
    if seeds is not None:
        changes["extra_seeds"] = tuple(range(6, 6 + seeds))
    if no_simulation:
        changes["simulate"] = False
    config = dc.replace(config, **changes)
    if resume_dir and out_dir and Path(resume_dir) != Path(out_dir):
        raise click.UsageError("--resume DIR continues the run in DIR; give --out only if it is the same folder")
    if resume_dir and not (Path(resume_dir) / "records.jsonl").exists():
        raise click.UsageError(f"--resume: {resume_dir} holds no records.jsonl to continue")
    out_dir = resume_dir or out_dir
    out = Path(out_dir) if out_dir else Path("results") / _time.strftime("%Y%m%d-%H%M%S")
    if not resume_dir and (out / "records.jsonl").exists():  # as sweep does: hours of records are not discarded
        raise click.UsageError(f"{out} holds records already: pass --resume {out} to continue, or choose a new --out")
    n_jobs = jobs or os.cpu_count() or 1
    run = run_experiments(out, config, jobs=n_jobs, progress=True, scheduler=scheduler, resume=bool(resume_dir))
    click.echo(run["tables_md"].split("## Verdicts", 1)[-1].strip())
    click.echo(
        f"wrote {out}/tables.md, records.csv, records.jsonl, run.json and {len(run['figures'])} figures "
        f"in {run['meta']['wall_time_s']:.0f} s"
    )
    if docs_dir:
        # every option that changes what ran, so the header's command reproduces it
        cmd = (
            "petropath experiments" + (" --quick" if quick else "") + "".join(f" --only {o}" for o in only)
            + (f" --seeds {seeds}" if seeds is not None else "") + (" --no-simulation" if no_simulation else "")
        )  # fmt: skip
        click.echo(f"wrote {write_docs(run, docs_dir, cmd)}")


@cli.command("simulate")
@_map_options
@_query_options
@click.option(
    "--temporary",
    type=click.IntRange(0, 10_000),
    default=3,
    show_default=True,
    help="temporary obstacles placed on the global path",
)
@click.option("--seed", type=int, default=0, show_default=True, help="seed for placing the temporary obstacles")
@click.option(
    "--people",
    type=click.IntRange(0, 50),
    default=0,
    show_default=True,
    help="people (0.25 m, 1.0-1.4 m/s) walking back and forth across the global path",
)
@click.option(
    "--carts",
    type=click.IntRange(0, 50),
    default=0,
    show_default=True,
    help="carts (0.4 m, 0.6-0.8 m/s) pushed back and forth across the global path",
)
@click.option(
    "--movers-seed",
    type=click.IntRange(0, 2**62),
    default=None,
    help="seed for placing the people and carts [default: --seed]",
)
@click.option("--planner", default="astar", show_default=True, help="global planner name (see `petropath planners`)")
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False),
    required=True,
    help="write result.json and simulation.png here",
)
@click.option("--gif", is_flag=True, help="also write simulation.gif")
@click.option(
    "--time-limit-s",
    type=click.FloatRange(min=0, min_open=True),
    default=None,
    help="simulated time limit, seconds [default: three times the planned time, at least 120 s]",
)
@functools.partial(
    robot_fields_option,
    heading_help="the robot's heading at the start, radians counter-clockwise from +x (world frame; default: "
    "facing its route); a robot with min_turn_radius_m > 0 reverses where it must",
)
def simulate_cmd(
    map_path,
    plant,
    size_m,
    resolution_m,
    inflate_m,
    start,
    goal,
    temporary,
    seed,
    people,
    carts,
    movers_seed,
    planner,
    out_dir,
    gif,
    time_limit_s,
    robot_fields,
    start_heading_rad,
) -> None:
    """Drive the robot with DWA along a global plan while temporary obstacles block it and
    people and carts cross it.

    A robot with min_turn_radius_m > 0 tracks a route with reversing (Hybrid A*) instead and
    never turns on the spot. Exits 2 when the known map has no path, 3 on a collision, 4 when the
    robot did not reach the goal otherwise (stuck, or out of time): 0 means it arrived."""
    from petropath.local import (
        SimParams,
        check_start_clearance,
        place_moving_obstacles,
        place_temporary_obstacles,
        simulate,
    )

    output_dir(out_dir)

    if map_path is None and plant is None:
        plant = 0
    robot = parse_robot(robot_fields)
    params = SimParams(start_theta_rad=start_heading_rad, time_limit_s=time_limit_s)
    grid, source = _load_grid(map_path, plant, size_m, resolution_m, inflate_m)
    start, goal = _query(grid, start, goal)
    check_start_clearance(grid, start, robot)  # before the placement, whose warnings would come first
    scenario = place_temporary_obstacles(grid, start, goal, temporary, seed=seed, planner=planner, robot=robot)
    if len(scenario.obstacles) < temporary:
        click.echo(f"warning: placed {len(scenario.obstacles)} of {temporary} temporary obstacles", err=True)
    movers_seed = seed if movers_seed is None else movers_seed
    crowd = place_moving_obstacles(
        scenario.true_map,  # the world: people walk round the temporary obstacles too
        grid.cells_to_world(scenario.reference_path),
        people=people,
        carts=carts,
        seed=movers_seed,
        robot=robot,
    )
    if len(crowd.movers) < people + carts:
        click.echo(f"warning: placed {len(crowd.movers)} of {people + carts} people and carts", err=True)
    result = simulate(
        scenario.known_map,
        scenario.start,
        scenario.goal,
        true_map=scenario.true_map,
        planner=planner,
        robot=robot,
        params=params,
        movers=crowd.movers,
    )
    kinds = [m.kind for m in crowd.movers]
    mover_rows = [
        ("movers", f"{kinds.count('person')} people, {kinds.count('cart')} carts (seed {movers_seed})"),
        (
            "among movers",
            f"{result.contacts_at_rest} contacts at rest, {result.mover_wait_s:.1f} s stood for them, "
            f"min clearance moving {result.min_mover_clearance_m:.3f} m",
        ),
    ]
    rows = [
        ("map", f"{grid.name or '-'} {grid.width}x{grid.height} @ {grid.resolution_m:g} m"),
        ("status", f"{result.status.value} ({result.reason})"),
        ("start -> goal", f"{result.start} -> {result.goal}"),
        ("temporary", f"{len(scenario.obstacles)} obstacles (seed {seed})"),
        *(mover_rows if crowd.movers else []),
        ("driven", f"{result.driven_length_m:.2f} m in {result.sim_time_s:.1f} s"),
        ("planned", f"{result.planned_length_m:.2f} m in {result.planned_time_s:.1f} s ({result.reference})"),
        ("driven / planned", f"{result.time_ratio:.2f}x the planned time" if result.reached else "-"),
        ("replans", f"{result.replans} ({result.stalls} stalls, {result.tracking_steps} periods tracking)"),
        *(
            [(
                "reversing",
                f"{result.reverse_time_s:.1f} s, {result.cusps} change{'' if result.cusps == 1 else 's'} of direction",
            )]
            if robot.min_turn_radius_m > 0
            else []
        ),
        ("min clearance", f"{result.min_clearance_m:.3f} m (radius {result.robot_radius_m:g} m)"),
        ("wall time", f"{result.wall_time_s:.2f} s ({result.realtime_factor:.0f}x real time)"),
    ]
    width = max(len(k) for k, _ in rows)
    for k, v in rows:
        click.echo(f"{k:<{width}}  {v}")
    out = Path(out_dir)
    record = {
        "map": source,
        "seeds": {"temporary": seed, "movers": movers_seed, **({"plant": plant} if plant is not None else {})},
        "temporary": scenario.as_dict(),
        "mover_placement": crowd.as_dict(),
        **result.to_record(),
    }
    write_json(out / "result.json", record)
    click.echo(f"wrote {out / 'result.json'}")
    from petropath.plotting import animate_simulation, plot_simulation, save_figure

    fig_path = save_figure(plot_simulation(grid, result, temporary=scenario.mask), out / "simulation.png")
    click.echo(f"wrote {fig_path}")
    if gif:
        gif_path = animate_simulation(grid, result, out / "simulation.gif", temporary=scenario.mask)
        click.echo(f"wrote {gif_path}")
    if result.collided:
        sys.exit(3)
    if result.status is Status.NO_PATH:
        sys.exit(2)
    if result.status is not Status.REACHED:  # a timeout exited 0, like an arrival
        sys.exit(4)


@cli.command("view")
@_map_options
@_query_options
@click.option("--planner", default="astar", show_default=True, help="planner shown first (see `petropath planners`)")
@click.option(
    "--save", "save_path", type=click.Path(dir_okay=False), default=None, help="render the view to this PNG and exit"
)
def view_cmd(map_path, plant, size_m, resolution_m, inflate_m, start, goal, planner, save_path) -> None:
    """Open the interactive viewer: click start and goal, switch planners and options, see metrics.

    Left click: start; right click (or `g` then left click): goal; `c` corner constraint; `1`-`4`
    step; `h` heuristic; `e` explored area; `a` compare with plain A*. Default map: --plant 0.
    """
    from petropath.viewer import NoDisplay, Viewer, save_view, show_viewer

    if map_path is None and plant is None:
        plant = 0
    grid, _ = _load_grid(map_path, plant, size_m, resolution_m, inflate_m)
    viewer = Viewer(grid, tuple(start) if start else None, tuple(goal) if goal else None, planner=planner)
    if save_path:
        click.echo(f"wrote {save_view(viewer, save_path)}")
        return
    try:
        show_viewer(viewer)
    except NoDisplay as exc:
        raise click.ClickException(str(exc)) from None


cli.add_command(serve_cmd)
cli.add_command(sweep_cmd)
cli.add_command(mission_cmd)


def _one_line_warning(message, category, filename, lineno, file=None, line=None) -> None:  # noqa: ANN001
    click.echo(f"warning: {_one_line(str(message))}", err=True)


def main() -> None:
    warnings.showwarning = _one_line_warning  # a user of the CLI gets the message, not our source line
    cli(prog_name="petropath")


if __name__ == "__main__":
    main()
