"""Figures of mission schedules: the routes on the map and a Gantt chart, one lane per robot."""

from __future__ import annotations

from typing import Any

import numpy as np

from petropath.maps.grid import GridMap
from petropath.plotting import _PATH_COLORS, _mpl, plot_map

__all__ = ["plot_schedule", "plot_gantt"]


def plot_schedule(schedule: Any, grid: GridMap | None = None, ax: Any = None, *, title: str = "") -> Any:
    """Each vehicle's route: its driven legs on ``grid`` (plant missions), or straight lines between
    the problem's ``coords`` (Li & Lim)."""
    plt = _mpl()
    p = schedule.problem
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 7))
    if grid is not None:
        plot_map(grid, ax)
    for v, route in enumerate(schedule.routes):
        if not route:
            continue
        color = _PATH_COLORS[v % len(_PATH_COLORS)]
        stops = [p.start, *(int(p.loc[i]) for i in route), p.end]
        first = True
        for a, b in zip(stops, stops[1:], strict=False):
            if schedule.leg_path is not None:
                leg = np.asarray(schedule.leg_path(a, b), float).reshape(-1, 2)
            elif p.coords is not None:
                leg = p.coords[[a, b]]
            else:
                continue
            if len(leg):
                ax.plot(leg[:, 0], leg[:, 1], "-", color=color, lw=1.5, label=f"robot {v}" if first else None)
                first = False
    if p.coords is not None:
        ax.plot(p.coords[:, 0], p.coords[:, 1], "o", color="k", ms=4, mfc="w")
        ax.plot(*p.coords[p.start], "s", color="k", ms=7)
    if title:
        ax.set_title(title)
    if any(schedule.routes):
        ax.legend(loc="upper right", fontsize=8)
    return ax


def plot_gantt(schedule: Any, ax: Any = None, *, title: str = "", label_every: int = 1) -> Any:
    """One lane per vehicle: driving (light), waiting (hatched) and service (dark, labelled) over time."""
    plt = _mpl()
    n = max(1, len(schedule.routes))
    if ax is None:
        _, ax = plt.subplots(figsize=(11, 1.2 + 0.9 * n))
    p = schedule.problem
    for v, visits in enumerate(schedule.visits):
        color = _PATH_COLORS[v % len(_PATH_COLORS)]
        t = 0.0
        for k, x in enumerate(visits):
            ax.barh(v, x.arrival_s - t, left=t, height=0.35, color=color, alpha=0.3)
            if x.start_s > x.arrival_s:
                ax.barh(
                    v,
                    x.start_s - x.arrival_s,
                    left=x.arrival_s,
                    height=0.35,
                    color="none",
                    edgecolor="0.5",
                    hatch="///",
                )
            ax.barh(v, max(x.departure_s - x.start_s, 1e-9), left=x.start_s, height=0.6, color=color)
            if k % label_every == 0:
                ax.text(x.start_s, v + 0.38, str(x.label), fontsize=6, rotation=40, ha="left", va="bottom")
            t = x.departure_s
        if visits:
            back = schedule.return_s(v)
            ax.barh(v, back - t, left=t, height=0.35, color=color, alpha=0.3)
    ax.axvline(p.horizon, color="k", ls="--", lw=0.8)
    ax.set_yticks(range(n), [f"robot {v}" for v in range(n)])
    ax.set_ylim(-0.6, n - 0.1 + 0.6)
    ax.set_xlabel("time (s): light = driving, hatched = waiting, dark = service; dashed = end of shift")
    ax.set_title(title or f"{p.name}: {schedule.vehicles} vehicles, makespan {schedule.makespan_s:.0f} s")
    return ax
