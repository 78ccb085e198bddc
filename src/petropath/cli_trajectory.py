"""``petropath plan --trajectory``: the robot's options, the printed rows and the files
(trajectory.csv, trajectory.png, the trajectory's metrics in result.json)."""

from __future__ import annotations

import csv
import dataclasses
from pathlib import Path
from typing import Any

import click
import numpy as np

from petropath._files import writing
from petropath.errors import InvalidParameter
from petropath.robot import Robot

__all__ = ["robot_option", "parse_robot", "trajectory_rows", "write_trajectory"]

_CSV_COLUMNS = ("t_s", "x_m", "y_m", "heading_rad", "speed_mps", "curvature_1pm")


_HEADING_HELP = (
    "for a robot with min_turn_radius_m > 0: its heading at the start, radians counter-clockwise from +x "
    "(world frame); it reverses where it must"
)


def robot_fields_option(func: Any, what: str = "", heading_help: str = _HEADING_HELP, robot_help: str = "") -> Any:
    """``--robot FIELD=VALUE`` (repeatable) and ``--start-heading RAD``; ``what`` prefixes their
    help, ``robot_help`` the robot's."""
    names = ", ".join(f.name for f in dataclasses.fields(Robot))
    func = click.option(
        "--start-heading",
        "start_heading_rad",
        type=float,
        default=None,
        metavar="RAD",
        help=what + heading_help,
    )(func)
    return click.option(
        "--robot",
        "robot_fields",
        multiple=True,
        metavar="FIELD=VALUE",
        help=f"{what}{robot_help}a robot parameter (repeatable; fields: {names})",
    )(func)


def robot_option(func: Any) -> Any:
    """``--robot FIELD=VALUE`` (repeatable), ``--start-heading RAD`` and ``--trajectory``."""
    func = robot_fields_option(
        func, heading_help="with --trajectory, " + _HEADING_HELP, robot_help="the robot the travel time is for (with "
        "--trajectory, the one planned for): "
    )
    return click.option(
        "--trajectory",
        "with_trajectory",
        is_flag=True,
        help="plan for the robot (map inflated by its radius + safety), round the corners and time it; "
        "writes trajectory.csv and trajectory.png with --out",
    )(func)


def parse_robot(items: tuple[str, ...]) -> Robot:
    """A :class:`Robot` from ``FIELD=VALUE`` strings (bad fields raise :class:`InvalidParameter`)."""
    known = {f.name for f in dataclasses.fields(Robot)}
    values: dict[str, float | None] = {}
    for item in items:
        name, sep, text = item.partition("=")
        name = name.strip().replace("-", "_")
        if not sep or name not in known:
            raise InvalidParameter(
                f"--robot expects FIELD=VALUE with FIELD one of {', '.join(sorted(known))}, got {item!r}"
            )
        if name in values:  # the last one silently won
            raise InvalidParameter(f"--robot {name} is given twice")
        if text.strip().lower() in ("none", "null"):  # an optional limit left off, as records write it
            values[name] = None
            continue
        try:
            values[name] = float(text)
        except ValueError:
            raise InvalidParameter(f"--robot {name} must be a number, got {text!r}") from None
    return Robot.from_dict(values)


def trajectory_rows(traj: Any) -> list[tuple[str, str]]:
    """The lines ``petropath plan --trajectory`` prints about the trajectory."""
    rows = [("trajectory", f"{traj.status.value} ({traj.reason})")]
    if traj.success:
        rows += [
            ("driven length", f"{traj.length_m:.3f} m"),
            ("travel time", f"{traj.travel_time_s:.2f} s (smoothed, {traj.stops} stops to pivot or reverse)"),
            ("top speed", f"{float(np.max(traj.speed_mps)):.3f} m/s"),
            ("curve clearance", f"{traj.min_clearance_m:.3f} m (robot radius {traj.robot.radius_m:g} m)"),
        ]
    return rows


def write_trajectory(out: Path, grid: Any, traj: Any, *, figure: bool) -> list[Path]:
    """Write trajectory.csv (and trajectory.png) into ``out``; returns the paths written."""
    out.mkdir(parents=True, exist_ok=True)
    path = out / "trajectory.csv"
    with writing(path) as p, p.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(_CSV_COLUMNS)
        cols = (traj.t_s, traj.xy_m[:, 0], traj.xy_m[:, 1], traj.heading_rad, traj.speed_mps, traj.curvature_1pm)
        for row in zip(*cols, strict=True):
            w.writerow([f"{float(v):.6f}" for v in row])
    written = [path]
    if figure:
        from petropath.plotting import plot_trajectory, save_figure

        written.append(save_figure(plot_trajectory(grid, traj), out / "trajectory.png"))
    return written
