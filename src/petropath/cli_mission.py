"""``petropath mission FILE``: solve a mission file (or a Li & Lim instance) and write the schedule."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING

import click

if TYPE_CHECKING:  # the command imports the missions package (and OR-Tools) only when it runs
    from petropath.missions.schedule import Schedule

__all__ = ["mission_cmd", "summary_table"]


def summary_table(schedule: Schedule, unit: str = "m") -> str:
    """The schedule as a small text table: one row per used vehicle, then the totals. ``unit``
    names the distances; times are seconds, except on a benchmark's unitless data (``unit``
    "units"), where they are in its time units too."""
    time_unit = "units" if unit == "units" else "s"
    rows = [("robot", "stops", f"distance {unit}", f"driving {time_unit}", f"back at {time_unit}")]
    for v, route in enumerate(schedule.routes):
        if route:
            arcs = schedule.arcs(v)
            d = sum(schedule.problem.distance[a, b] for a, b in arcs)
            t = sum(schedule.problem.travel[a, b] for a, b in arcs)
            rows.append((str(v), str(len(route)), f"{d:.2f}", f"{t:.1f}", f"{schedule.return_s(v):.1f}"))
    rows.append(
        (
            "total",
            str(sum(len(r) for r in schedule.routes)),
            f"{schedule.distance:.2f}",
            f"{schedule.travel_time_s:.1f}",
            f"{schedule.makespan_s:.1f}",
        )
    )
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    return "\n".join("  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)) for r in rows)


@click.command("mission")
@click.argument("file", type=click.Path(dir_okay=False, exists=True))
@click.option(
    "--time-limit-s",
    type=click.FloatRange(0, 86400, min_open=True),
    default=10.0,
    show_default=True,
    help="OR-Tools search time, seconds",
)
@click.option(
    "--build-time-limit-s",
    type=click.FloatRange(0, 86400, min_open=True),
    default=600.0,
    show_default=True,
    help="most seconds the travel matrix may take (n (n - 1) timed legs: about a minute for 100 stops); "
    "past it the schedule is 'timeout'",
)
@click.option("--seed", type=click.IntRange(0), default=0, show_default=True, help="seed, recorded in schedule.json")
@click.option(
    "--solver",
    type=click.Choice(["auto", "exact", "ortools"]),
    default="auto",
    show_default=True,
    help="auto: the exact DP when the mission is small enough, else OR-Tools",
)
@click.option("--out", "out_dir", type=click.Path(file_okay=False), required=True, help="output folder")
@click.option("--no-figure", is_flag=True, help="skip schedule.png and gantt.png")
def mission_cmd(
    file: str, time_limit_s: float, build_time_limit_s: float, seed: int, solver: str, out_dir: str, no_figure: bool
) -> None:
    """Solve a mission FILE (YAML, see the shipped schema; or a Li & Lim PDPTW instance).

    .yaml, .yml and .json files are missions, .txt files Li & Lim instances; any other file is a
    Li & Lim instance when its first line is a row of numbers, else a mission.

    Writes schedule.json (per robot the stops with arrival, service start, departure and load,
    the legs' paths; totals), schedule.png (routes), gantt.png (one lane per robot) into --out,
    and prints a summary table. Exits 2 when there is no schedule (infeasible, with the reason
    naming the sample, or none found in time), 1 on bad input.
    """
    from petropath import missions
    from petropath.cli import write_json
    from petropath.errors import InvalidMission
    from petropath.missions.lilim import BOM, MAX_LILIM_BYTES, read_capped

    path = Path(file)
    suffix = path.suffix.lower()
    if suffix in (".yaml", ".yml", ".json"):
        lilim = False
    elif suffix == ".txt":  # the benchmark's own suffix: a damaged file gets read_lilim's message
        lilim = True  # (it was sniffed, and nan, a BOM or a short header made it "not a mapping")
    else:  # a regular file of bounded size only: a FIFO or a device hung here before any check
        text = read_capped(path, MAX_LILIM_BYTES, "mission or Li & Lim file")
        if not text.removeprefix(BOM).strip():
            raise InvalidMission(f"{path}: the file is empty (a mission or a Li & Lim instance was expected)")
        lilim = missions.is_lilim(text)
    mission = None
    if lilim:
        target = missions.read_lilim(path)
    else:
        target = mission = missions.load(path)
    schedule = missions.solve(
        target, time_limit_s=time_limit_s, seed=seed, solver=solver, progress=True,
        build_time_limit_s=build_time_limit_s,
    )  # fmt: skip
    record = schedule.to_record()
    record["input"] = {
        "file": str(path), "format": "li_lim" if lilim else "mission", "time_limit_s": time_limit_s,
        "build_time_limit_s": build_time_limit_s,
    }  # fmt: skip
    if mission is not None:
        record["input"].update(
            map=mission.map_source,
            robot=mission.fleet.robot.as_dict(),
            resolution_m=mission.grid.resolution_m,
            mission_seed=mission.seed,
        )
    problems = schedule.check()
    record["check"] = problems
    out = Path(out_dir)
    write_json(out / "schedule.json", record)
    click.echo(f"status      {schedule.status} ({schedule.reason})")
    if schedule.success:
        proof = "proven optimal" if schedule.optimal else "not proven optimal"
    elif schedule.status.value == "infeasible":  # the screen or the exhaustive exact solver proves it
        proof = "proven infeasible" if schedule.optimal else "not proven infeasible"
    else:  # a timeout: no schedule, nothing proven (it said "not proven optimal")
        proof = "no schedule"
    click.echo(f"solver      {schedule.solver} ({proof}), {schedule.time_s:.1f} s")
    if schedule.success:
        click.echo(f"vehicles    {schedule.vehicles} of {schedule.problem.n_vehicles}")
        click.echo(f"check       {'all constraints hold' if not problems else '; '.join(problems)}")
        click.echo(summary_table(schedule, schedule.problem.distance_unit))
    click.echo(f"wrote {out / 'schedule.json'}")
    if not no_figure and schedule.success:
        from petropath.plotting import save_figure
        from petropath.plotting_missions import plot_gantt, plot_schedule

        grid = None if mission is None else mission.grid
        routes_ax = plot_schedule(schedule, grid, title=schedule.problem.name)
        click.echo(f"wrote {save_figure(routes_ax, out / 'schedule.png')}")
        click.echo(f"wrote {save_figure(plot_gantt(schedule), out / 'gantt.png')}")
    if not schedule.success:  # as `plan` and `route`: a valid mission without a schedule exits 2
        sys.exit(2)
