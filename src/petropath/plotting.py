"""Figures from results, in the paper's style. Nothing else in petropath imports matplotlib.

Obstacles black, free floor white, explored cells gray (the paper's Figs. 9 and 11), the path
blue, start a triangle and goal a circle (its Fig. 12).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from petropath._files import writing
from petropath.maps.grid import GridMap

__all__ = ["plot_map", "plot_result", "plot_results", "plot_trajectory", "save_figure"]

_PATH_COLORS = ("tab:blue", "tab:red", "tab:green", "tab:orange", "tab:purple", "tab:brown")


class _Figures:
    """What the figures here need of ``matplotlib.pyplot`` (``subplots``, ``close``, ``Circle``),
    without importing pyplot, which alone costs about 0.5 s: these figures are files, drawn by the
    Agg canvas ``Figure.savefig`` picks for them."""

    @staticmethod
    def subplots(*args: Any, figsize: tuple[float, float] | None = None, **kwargs: Any) -> tuple[Any, Any]:
        from matplotlib.figure import Figure

        fig = Figure(figsize=figsize)
        return fig, fig.subplots(*args, **kwargs)

    @staticmethod
    def close(fig: Any) -> None:
        """Nothing to do: the figure was never registered with pyplot."""

    @staticmethod
    def Circle(*args: Any, **kwargs: Any) -> Any:  # noqa: N802 - pyplot's name
        from matplotlib.patches import Circle

        return Circle(*args, **kwargs)


def _mpl():
    """pyplot when a caller already uses it (the viewer's window), else the pyplot-free figures."""
    import sys

    return sys.modules.get("matplotlib.pyplot") or _Figures


#: the longest side of a map image in pixels; larger maps are drawn in blocks of cells
MAX_IMAGE_SIDE = 2048


def _blocks(mask: np.ndarray, f: int) -> np.ndarray:
    """``mask`` in blocks of ``f`` x ``f`` cells: True where any cell of the block is."""
    if f == 1:
        return mask
    h, w = mask.shape
    padded = np.zeros((-(-h // f) * f, -(-w // f) * f), bool)
    padded[:h, :w] = mask
    return padded.reshape(padded.shape[0] // f, f, padded.shape[1] // f, f).any(axis=(1, 3))


def plot_map(
    grid: GridMap, ax: Any = None, *, explored: np.ndarray | None = None, extra_gray: np.ndarray | None = None
) -> Any:
    """Draw the map (and optionally explored cells in light gray, extra obstacles in mid gray).

    A map larger than :data:`MAX_IMAGE_SIDE` pixels on a side is drawn in blocks of cells (a
    block shows the darkest layer any of its cells has, so a wall one cell thick stays visible):
    an RGB image of every cell took 24 bytes a cell, 6 GB for a 16000 x 16000 map."""
    plt = _mpl()
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 6))
    f = -(-max(grid.shape) // MAX_IMAGE_SIDE)  # cells per pixel side
    img = np.full((-(-grid.height // f), -(-grid.width // f), 3), 255, np.uint8)
    if explored is not None:
        img[_blocks(np.asarray(explored, bool), f)] = 199
    if extra_gray is not None:
        img[_blocks(np.asarray(extra_gray, bool), f)] = 128
    img[_blocks(grid.blocked, f)] = 0
    ax.imshow(img, interpolation="nearest", origin="upper", extent=(-0.5, grid.width - 0.5, grid.height - 0.5, -0.5))
    ax.set_xlim(-0.5, grid.width - 0.5)
    ax.set_ylim(grid.height - 0.5, -0.5)
    ax.set_aspect("equal")
    ax.set_xlabel("x (cells)")
    ax.set_ylabel("y (cells)")
    return ax


def _draw_path(ax: Any, path: np.ndarray, color: str, label: str | None, style: str = "-") -> None:
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    if len(p):
        ax.plot(p[:, 0], p[:, 1], style, color=color, lw=1.8, label=label)


def _draw_endpoints(ax: Any, start: Sequence[float], goal: Sequence[float]) -> None:
    ax.plot([start[0]], [start[1]], marker="^", color="tab:green", ms=9, mec="k", ls="none", label="start")
    ax.plot([goal[0]], [goal[1]], marker="o", color="tab:red", ms=9, mec="k", ls="none", label="goal")


def plot_result(
    grid: GridMap, result: Any, ax: Any = None, *, show_explored: bool = True, title: str | None = None
) -> Any:
    """One planner's result on its map: explored area gray, path blue, start and goal marked."""
    ax = plot_map(grid, ax, explored=result.explored if show_explored else None)
    _draw_path(ax, result.path, "tab:blue", f"{result.planner} ({result.length_m:.2f} m)" if result.success else None)
    _draw_endpoints(ax, result.start, result.goal)
    ax.set_title(title or f"{result.planner}: {result.status.value}, {result.expanded} expanded")
    ax.legend(loc="lower left", fontsize=8, framealpha=0.9)
    return ax


def plot_results(grid: GridMap, results: Sequence[Any], ax: Any = None, *, title: str = "") -> Any:
    """Several results' paths on one map (no explored area), one colour each."""
    ax = plot_map(grid, ax)
    for i, r in enumerate(results):
        if r.success:
            _draw_path(ax, r.path, _PATH_COLORS[i % len(_PATH_COLORS)], f"{r.planner} ({r.length_m:.2f} m)")
    if results:
        _draw_endpoints(ax, results[0].start, results[0].goal)
    ax.set_title(title)
    ax.legend(loc="lower left", fontsize=8, framealpha=0.9)
    return ax


def save_figure(ax_or_fig: Any, path: str | Path, dpi: int = 150) -> Path:
    """Save the figure owning ``ax_or_fig`` and close it."""
    plt = _mpl()
    fig = ax_or_fig.figure if hasattr(ax_or_fig, "figure") and not hasattr(ax_or_fig, "savefig") else ax_or_fig
    fig.tight_layout()
    path = Path(path)
    try:
        with writing(path) as p:
            p.parent.mkdir(parents=True, exist_ok=True)
            fig.savefig(p, dpi=dpi)
    finally:
        plt.close(fig)
    return path


def plot_panels(
    grid: GridMap,
    results: Sequence[Any],
    titles: Sequence[str],
    *,
    show_explored: bool = True,
    ncols: int | None = None,
) -> Any:
    """Several results side by side on the same map (e.g. before/after an option)."""
    plt = _mpl()
    n = len(results)
    ncols = ncols or n
    nrows = -(-n // ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(4.2 * ncols, 4.4 * nrows), squeeze=False)
    for ax, r, t in zip(axes.ravel(), results, titles, strict=False):
        plot_result(grid, r, ax, show_explored=show_explored, title=t)
        ax.title.set_fontsize(9)
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    return fig


def line_chart(
    x: Sequence[Any], series: dict[str, Sequence[float]], *, xlabel: str, ylabel: str, title: str = ""
) -> Any:
    """One line per series over the same x (the paper's Figs. 7 and 8)."""
    plt = _mpl()
    fig, ax = plt.subplots(figsize=(6.4, 4))
    for i, (name, ys) in enumerate(series.items()):
        ax.plot(list(range(len(x))), ys, marker="os^dv<>"[i % 7], label=name, color=_PATH_COLORS[i % len(_PATH_COLORS)])
    ax.set_xticks(list(range(len(x))), [str(v) for v in x])
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def bar_chart(
    x: Sequence[Any],
    series: dict[str, Sequence[float]],
    *,
    xlabel: str,
    ylabel: str,
    title: str = "",
    log: bool = False,
) -> Any:
    """Grouped bars, one group per x, one bar per series (the paper's Fig. 10)."""
    plt = _mpl()
    fig, ax = plt.subplots(figsize=(6.4, 4))
    n = max(1, len(series))
    width = 0.8 / n
    for i, (name, ys) in enumerate(series.items()):
        pos = [j + (i - (n - 1) / 2) * width for j in range(len(x))]
        ax.bar(pos, ys, width=width, label=name, color=_PATH_COLORS[i % len(_PATH_COLORS)])
    ax.set_xticks(list(range(len(x))), [str(v) for v in x])
    if log:
        ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3, axis="y")
    ax.legend(fontsize=8)
    return fig


def plot_route(grid: GridMap, route: Any, ax: Any = None) -> Any:
    """A multi-stop route: legs in alternating colours, stops numbered in visiting order."""
    ax = plot_map(grid, ax)
    for i, leg in enumerate(route.legs):
        if leg.success:
            _draw_path(ax, leg.path, _PATH_COLORS[i % len(_PATH_COLORS)], f"leg {i + 1} ({leg.length_m:.2f} m)")
    for rank, idx in enumerate(route.order):
        x, y = route.stops[idx]
        ax.plot(
            [x], [y], marker="s" if rank else "^", color="tab:green" if rank == 0 else "gold", ms=9, mec="k", ls="none"
        )
        ax.annotate(str(rank), (x, y), textcoords="offset points", xytext=(6, 6), fontsize=9, weight="bold")
    ax.set_title(f"route: {route.status.value}, {route.length_m:.2f} m, order {route.method}")
    if any(leg.success for leg in route.legs):  # else matplotlib warns "no artists with labels"
        ax.legend(loc="best", fontsize=8, framealpha=0.9)
    return ax


# ----------------------------------------------------------------------------- local planning
def _sim_axes(grid: GridMap, result: Any, ax: Any, temporary: np.ndarray | None) -> Any:
    """Map with temporary obstacles gray, global paths dotted, start and goal marked."""
    ax = plot_map(grid, ax, extra_gray=temporary)
    for i, cells in enumerate(result.global_paths):
        p = np.asarray(cells, dtype=float).reshape(-1, 2)
        if len(p):
            label = "global path (planned)" if i == 0 else ("replanned paths" if i == 1 else None)
            ax.plot(
                p[:, 0],
                p[:, 1],
                ":",
                color="tab:blue" if i == 0 else "tab:cyan",
                lw=1.6 if i == 0 else 0.9,
                alpha=1.0 if i == 0 else 0.6,
                label=label,
            )
    _draw_endpoints(ax, result.start, result.goal)
    return ax


def _world_to_cells(grid: GridMap, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    shape = np.shape(x)
    c = grid.world_to_cells(np.column_stack([np.ravel(x), np.ravel(y)]))
    return c[:, 0].reshape(shape), c[:, 1].reshape(shape)


_MOVER_COLOURS = {"person": "tab:purple", "cart": "tab:brown"}


def _mover_colour(kind: str) -> str:
    return _MOVER_COLOURS.get(kind, "tab:pink")


def _draw_mover_routes(ax: Any, grid: GridMap, movers: Sequence[Any]) -> None:
    """Each mover's route dashed in its kind's colour, its first waypoint a small square."""
    labelled: set[str] = set()
    for m in movers:
        wx, wy = _world_to_cells(grid, m.waypoints_m[:, 0], m.waypoints_m[:, 1])
        label = None if m.kind in labelled else f"{m.kind} route"
        labelled.add(m.kind)
        colour = _mover_colour(m.kind)
        ax.plot(wx, wy, "--", color=colour, lw=1.2, alpha=0.8, label=label)
        ax.plot(wx[:1], wy[:1], "s", color=colour, ms=4)


def plot_simulation(
    grid: GridMap,
    result: Any,
    ax: Any = None,
    *,
    temporary: np.ndarray | None = None,
    title: str | None = None,
    show_robot: bool = True,
) -> Any:
    """A local-planning run in the style of the paper's Fig. 12.

    Fixed obstacles black, temporary obstacles gray, the first global path dotted blue (replans
    dotted cyan), the driven path solid blue, start a triangle and goal a circle.

    Parameters
    ----------
    grid : GridMap
        The fixed map (what the robot knew at the start).
    result : SimulationResult
        From :func:`petropath.local.simulate`.
    ax : matplotlib Axes, optional
        Drawn into; a new 6 x 6 inch figure by default.
    temporary : ndarray of bool, shape (H, W), optional
        Temporary obstacle cells (e.g. ``TemporaryScenario.mask``), drawn gray.
    title : str, optional
        Default: status, time and replans.
    show_robot : bool
        Draw the robot's disc (its true radius) at the final pose.

    The routes of the run's moving obstacles (``result.movers``) are dashed, people purple and
    carts brown, with their discs where they were when the run ended.

    Returns
    -------
    matplotlib Axes
    """
    ax = _sim_axes(grid, result, ax, temporary)
    movers = tuple(getattr(result, "movers", ()))
    _draw_mover_routes(ax, grid, movers)
    cx, cy = _world_to_cells(grid, result.x, result.y)
    ax.plot(cx, cy, "-", color="tab:blue", lw=1.8, label=f"driven ({result.driven_length_m:.2f} m)")
    if show_robot and len(cx):
        plt = _mpl()
        r_cells = result.robot_radius_m / grid.resolution_m
        ax.add_patch(plt.Circle((cx[-1], cy[-1]), r_cells, fill=False, color="tab:orange", lw=1.5))
    if movers:
        plt = _mpl()
        for m in movers:
            mx, my = _world_to_cells(grid, *m.position_at(result.sim_time_s)[None, :].T)
            ax.add_patch(
                plt.Circle((mx[0], my[0]), m.radius_m / grid.resolution_m, fill=False, color=_mover_colour(m.kind))
            )
    ax.set_title(
        title
        or f"DWA: {result.status.value}, {result.sim_time_s:.1f} s, {result.replans} replans, "
        f"min clearance {result.min_clearance_m:.2f} m",
        fontsize=9,
    )
    ax.legend(loc="lower left", fontsize=7, framealpha=0.9)
    return ax


def animate_simulation(
    grid: GridMap,
    result: Any,
    path: str | Path,
    *,
    temporary: np.ndarray | None = None,
    fps: int = 15,
    max_frames: int = 150,
    dpi: int = 80,
) -> Path:
    """Write a GIF of the run (matplotlib's PillowWriter): the robot disc driving its path, the
    run's moving obstacles (``result.movers``) as discs walking their dashed routes.

    Parameters
    ----------
    grid : GridMap
        The fixed map.
    result : SimulationResult
        From :func:`petropath.local.simulate`.
    path : str or Path
        Output ``.gif`` file; parent folders are created.
    temporary : ndarray of bool, shape (H, W), optional
        Temporary obstacle cells, drawn gray.
    fps : int
        Frames per second of the GIF.
    max_frames : int
        Trajectory samples are thinned evenly to at most this many frames.
    dpi : int
        Resolution of the frames.

    Returns
    -------
    Path
        The written file.
    """
    plt = _mpl()
    from matplotlib.animation import PillowWriter

    fig, ax = plt.subplots(figsize=(5, 5))
    _sim_axes(grid, result, ax, temporary)
    cx, cy = _world_to_cells(grid, result.x, result.y)
    (line,) = ax.plot([], [], "-", color="tab:blue", lw=1.8, label="driven")
    r_cells = result.robot_radius_m / grid.resolution_m
    disc = plt.Circle((cx[0], cy[0]), r_cells, fill=True, color="tab:orange", alpha=0.8)
    ax.add_patch(disc)
    movers = tuple(getattr(result, "movers", ()))
    _draw_mover_routes(ax, grid, movers)
    ax.legend(loc="lower left", fontsize=7, framealpha=0.9)
    frames = np.unique(np.linspace(0, len(cx) - 1, min(max_frames, len(cx))).astype(int))
    # every mover's disc at every frame's time, in cells
    centres = [m.position_at(result.t[frames]) for m in movers]
    moving = [_world_to_cells(grid, c[:, 0], c[:, 1]) for c in centres]
    mover_discs = [
        plt.Circle((mx[0], my[0]), m.radius_m / grid.resolution_m, fill=True, color=_mover_colour(m.kind), alpha=0.6)
        for m, (mx, my) in zip(movers, moving, strict=True)
    ]
    for patch in mover_discs:
        ax.add_patch(patch)
    path = Path(path)
    writer = PillowWriter(fps=fps)
    try:
        with writing(path) as p:
            p.parent.mkdir(parents=True, exist_ok=True)
            with writer.saving(fig, str(p), dpi):
                for i, k in enumerate(frames):
                    line.set_data(cx[: k + 1], cy[: k + 1])
                    disc.center = (cx[k], cy[k])
                    for patch, (mx, my) in zip(mover_discs, moving, strict=True):
                        patch.center = (mx[i], my[i])
                    ax.set_title(f"t = {result.t[k]:.1f} s   v = {result.v[k]:.2f} m/s", fontsize=9)
                    writer.grab_frame()
    finally:
        plt.close(fig)
    return path


__all__ += ["plot_simulation", "animate_simulation"]


def plot_trajectory(grid: GridMap, traj: Any, *, title: str | None = None) -> Any:
    """A :class:`~petropath.trajectory.Trajectory`: the curve on the map coloured by speed (the
    planner's polyline thin and gray, pivots marked), and its speed profile against time with the
    robot's top speed. Returns the figure."""
    plt = _mpl()
    from matplotlib.collections import LineCollection

    fig, (ax, ax_v) = plt.subplots(1, 2, figsize=(12, 5.6), gridspec_kw={"width_ratios": [1.1, 1.0]})
    plot_map(grid, ax)
    vmax = traj.robot.max_speed_mps
    if traj.plan is not None and traj.plan.success:
        _draw_path(ax, traj.plan.path, "0.6", f"{traj.plan.planner} path", style="-")
    if len(traj.t_s) >= 2:
        x, y = _world_to_cells(grid, traj.xy_m[:, 0], traj.xy_m[:, 1])
        pts = np.column_stack([x, y])
        segs = np.stack([pts[:-1], pts[1:]], axis=1)
        lc = LineCollection(segs, cmap="viridis", linewidths=2.6)
        lc.set_array(0.5 * np.abs(traj.speed_mps[:-1] + traj.speed_mps[1:]))  # reversing: its magnitude
        lc.set_clim(0.0, vmax)
        ax.add_collection(lc)
        fig.colorbar(lc, ax=ax, fraction=0.046, pad=0.04, label="|speed| (m/s)")
        # a pivot: two samples at the same point, time passing between them
        still = np.flatnonzero((np.hypot(*np.diff(traj.xy_m, axis=0).T) < 1e-12) & (np.diff(traj.t_s) > 0))
        if len(still):
            ax.plot(x[still], y[still], "o", mfc="none", mec="tab:red", ms=8, label=f"pivots ({len(still)})")
        # a cusp: the signed speed changes sign (through rest) where the robot shifts direction
        moving = np.flatnonzero(traj.speed_mps != 0)
        flips = moving[1:][np.sign(traj.speed_mps[moving[1:]]) != np.sign(traj.speed_mps[moving[:-1]])]
        if len(flips):
            ax.plot(x[flips], y[flips], "s", mfc="none", mec="tab:orange", ms=8, label=f"cusps ({len(flips)})")
        _draw_endpoints(ax, (x[0], y[0]), (x[-1], y[-1]))
        ax_v.plot(traj.t_s, traj.speed_mps, color="tab:blue", lw=1.6, label="speed")
    ax_v.axhline(vmax, color="0.5", ls="--", lw=1, label=f"max speed {vmax:g} m/s")
    ax_v.set_xlabel("time (s)")
    ax_v.set_ylabel("speed (m/s)")
    ax_v.set_ylim(-vmax * 1.1 if (traj.speed_mps < 0).any() else 0.0, vmax * 1.1)
    ax_v.grid(alpha=0.3)
    ax_v.legend(loc="lower center", fontsize=8)
    ax_v.set_title(f"{traj.travel_time_s:.2f} s over {traj.length_m:.2f} m, {traj.stops} stops")
    ax.set_title(title or f"trajectory: {traj.status.value}, clearance {traj.min_clearance_m:.3f} m")
    ax.legend(loc="lower left", fontsize=8, framealpha=0.9)
    return fig
