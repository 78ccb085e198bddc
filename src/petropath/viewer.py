"""An interactive viewer: click a start and a goal on a map and watch the planners answer.

Two layers:

* :class:`Viewer` holds the state (map, start, goal, planner, options, last results) and has one
  pure method per action (:meth:`~Viewer.set_start`, :meth:`~Viewer.set_goal`,
  :meth:`~Viewer.set_planner`, :meth:`~Viewer.toggle_corner`, :meth:`~Viewer.set_step`,
  :meth:`~Viewer.cycle_heuristic`, :meth:`~Viewer.replan`, ...). It needs no display and no
  matplotlib, plans only through :func:`petropath.plan`, and never raises for a bad click or an
  option a planner does not take: the message goes to :attr:`~Viewer.message` and the panel.
* :class:`ViewerWindow` draws a :class:`Viewer` into a matplotlib figure and wires the widgets
  (planner radio buttons, check buttons) and the mouse and keyboard events to those methods.

Controls: left click sets the start (or the goal after ``g``; ``s`` switches back), right click
sets the goal; ``c`` toggles the corner constraint (``max_turn_deg`` 45 <-> None), ``1``-``4`` set
``step_cells``, ``h`` cycles the heuristic, ``e`` and ``a`` toggle the explored area and the plain
A* comparison. Every change replans at once.

>>> import petropath as pp
>>> v = Viewer(pp.plant_map(0), planner="astar")
>>> v.result.status.value, v.set_step(2), v.result.params.step_cells
('success', None, 2)
"""

from __future__ import annotations

import textwrap
from dataclasses import fields
from pathlib import Path
from typing import Any

import numpy as np

from petropath._files import writing
from petropath.api import plan
from petropath.errors import InvalidGoal, InvalidParameter, InvalidStart, PlanningError
from petropath.maps.grid import Cell, GridMap
from petropath.maps.plant import plant_query
from petropath.metrics import path_metrics
from petropath.planners.registry import available_planners, get_planner, make_params
from petropath.planners.result import PlanResult
from petropath.search.heuristics import HEURISTICS

__all__ = ["Viewer", "ViewerWindow", "NoDisplay", "save_view", "show_viewer", "STEP_KEYS", "CORNER_DEG"]

#: the corner constraint the ``c`` key switches on (the paper's 45 degrees, internal angles >= 135)
CORNER_DEG = 45
#: keys setting ``step_cells``
STEP_KEYS = ("1", "2", "3", "4")
#: the planner the comparison overlay runs, with its default parameters
BASELINE = "astar"
#: order of ``h``: the library's heuristics
HEURISTIC_CYCLE: tuple[str, ...] = ("octile", "euclidean", "chebyshev", "manhattan", "direction_guided", "zero")
HEURISTIC_CYCLE = tuple(h for h in HEURISTIC_CYCLE if h in HEURISTICS) + tuple(
    sorted(set(HEURISTICS) - set(HEURISTIC_CYCLE))
)


class NoDisplay(RuntimeError):
    """No interactive matplotlib backend is available (no display)."""


def _nearest_free(grid: GridMap, cell: Cell) -> Cell | None:
    free = np.argwhere(grid.free)  # rows of (row, col)
    if len(free) == 0:
        return None
    d = (free[:, 1] - cell[0]) ** 2 + (free[:, 0] - cell[1]) ** 2
    r, c = free[int(np.argmin(d))]
    return (int(c), int(r))


class Viewer:
    """The viewer's state and actions; no display needed.

    Parameters
    ----------
    grid : GridMap
        The map.
    start, goal : (int, int), optional
        The query; validated (InvalidStart / InvalidGoal) when given. Default: the plant query's
        corners (:func:`~petropath.maps.plant.plant_query`), moved to the nearest free cell.
    planner : str
        A registered planner name.
    show_explored, compare : bool
        Draw the explored area; overlay plain A* (default parameters).

    Attributes
    ----------
    corner : bool or None
        Corner constraint chosen with ``c`` (None: the planner's default).
    step_cells : int or None
        Step chosen with ``1``-``4`` (None: the planner's default).
    heuristic : str or None
        Heuristic chosen with ``h`` (None: the planner's default).
    result, baseline : PlanResult or None
        The last plan and, with ``compare``, the plain A* plan of the same query.
    message : str
        The last error or note for the panel ('' when none).
    dropped : dict
        Option -> why it was not passed to the current planner.
    """

    def __init__(
        self,
        grid: GridMap,
        start: Cell | None = None,
        goal: Cell | None = None,
        planner: str = "astar",
        *,
        show_explored: bool = True,
        compare: bool = False,
    ) -> None:
        self.grid = grid
        self.planners: tuple[str, ...] = tuple(available_planners())
        self.planner = get_planner(planner).name
        default_start, default_goal = plant_query(grid)
        self.start = grid.check_cell(start, "start", InvalidStart) if start is not None else None
        self.goal = grid.check_cell(goal, "goal", InvalidGoal) if goal is not None else None
        if self.start is None:
            self.start = _nearest_free(grid, default_start)
        if self.goal is None:
            self.goal = _nearest_free(grid, default_goal)
        self.show_explored = bool(show_explored)
        self.compare = bool(compare)
        self.corner: bool | None = None
        self.step_cells: int | None = None
        self.heuristic: str | None = None
        self.click_target = "start"
        self.result: PlanResult | None = None
        self.baseline: PlanResult | None = None
        self._baseline_key: tuple | None = None
        self.message = ""
        self.dropped: dict[str, str] = {}
        self.replan()

    # ------------------------------------------------------------------ options
    def options(self) -> dict[str, Any]:
        """The options chosen in the viewer (before dropping those a planner does not take)."""
        out: dict[str, Any] = {}
        if self.corner is not None:
            out["max_turn_deg"] = CORNER_DEG if self.corner else None
        if self.step_cells is not None:
            out["step_cells"] = self.step_cells
        if self.heuristic is not None:
            out["heuristic"] = self.heuristic
        return out

    def params_for(self, planner: str | None = None) -> tuple[Any, dict[str, str]]:
        """The planner's parameters with the viewer's options, and the options dropped (-> why).

        An option is dropped when the planner's parameters dataclass has no such field, or when
        the planner rejects its value (e.g. theta_star takes no step); it is never passed to raise.
        """
        spec = get_planner(planner or self.planner)
        names = {f.name for f in fields(spec.params_type)}
        accepted: dict[str, Any] = {}
        dropped: dict[str, str] = {}
        for key, value in self.options().items():
            if key not in names:
                dropped[key] = f"{spec.name} has no {key}"
                continue
            try:
                make_params(spec, **accepted, **{key: value})
            except InvalidParameter as exc:
                dropped[key] = str(exc)
            else:
                accepted[key] = value
        return make_params(spec, **accepted), dropped

    def _current_params(self) -> Any:
        if self.result is not None and self.result.planner == self.planner:
            return self.result.params
        return self.params_for()[0]

    # ------------------------------------------------------------------ actions
    def _set_cell(self, which: str, cell: Any) -> bool:
        error = InvalidStart if which == "start" else InvalidGoal
        try:
            checked = self.grid.check_cell(cell, which, error)
        except PlanningError as exc:
            self.message = str(exc)
            return False
        setattr(self, which, checked)
        self.replan()
        return True

    def set_start(self, cell: Any) -> bool:
        """Move the start to ``cell`` and replan; False (query unchanged, message set) if invalid."""
        return self._set_cell("start", cell)

    def set_goal(self, cell: Any) -> bool:
        """Move the goal to ``cell`` and replan; False (query unchanged, message set) if invalid."""
        return self._set_cell("goal", cell)

    def set_planner(self, name: str) -> bool:
        """Switch planner and replan; False (message set) for an unknown name."""
        try:
            self.planner = get_planner(name).name
        except PlanningError as exc:
            self.message = str(exc)
            return False
        self.replan()
        return True

    def toggle_corner(self) -> None:
        """Corner constraint on (``max_turn_deg`` 45) or off (None), from the current planner's value."""
        self.corner = getattr(self._current_params(), "max_turn_deg", None) != CORNER_DEG
        self.replan()

    def set_step(self, step: int) -> None:
        """Set ``step_cells`` (1..8) for the planners that take it, and replan."""
        self.step_cells = int(step)
        self.replan()

    def cycle_heuristic(self) -> str | None:
        """The next heuristic after the current planner's one; a note and no change without one."""
        params = self._current_params()
        if not any(f.name == "heuristic" for f in fields(params)):
            self.message = f"{self.planner} has no heuristic"
            return None
        current = getattr(params, "heuristic_name", None) or params.heuristic
        i = HEURISTIC_CYCLE.index(current) if current in HEURISTIC_CYCLE else -1
        self.heuristic = HEURISTIC_CYCLE[(i + 1) % len(HEURISTIC_CYCLE)]
        self.replan()
        return self.heuristic

    def toggle_explored(self) -> None:
        """Show or hide the explored area (no replan needed)."""
        self.show_explored = not self.show_explored

    def toggle_compare(self) -> None:
        """Overlay plain A* (default parameters) or not."""
        self.compare = not self.compare
        self.replan()

    def click(self, x: float | None, y: float | None, button: int = 1) -> bool:
        """A click at map coordinates ``(x, y)`` (cells; None: outside the map).

        Button 1 sets :attr:`click_target` (start unless ``g`` was pressed), button 3 the goal.
        """
        which = "goal" if button == 3 else self.click_target if button == 1 else None
        if which is None:
            return False
        if x is None or y is None or not (np.isfinite(x) and np.isfinite(y)):
            self.message = f"{which}: the click is off the map"
            return False
        cell = (int(np.floor(x + 0.5)), int(np.floor(y + 0.5)))
        return self._set_cell(which, cell)

    def key(self, key: str | None) -> bool:
        """Apply a key press; False for a key the viewer does not use."""
        if key == "c":
            self.toggle_corner()
        elif key in STEP_KEYS:
            self.set_step(int(key))
        elif key == "h":
            self.cycle_heuristic()
        elif key in ("s", "g"):
            self.click_target = "start" if key == "s" else "goal"
            self.message = f"left click now sets the {self.click_target}"
        elif key == "e":
            self.toggle_explored()
        elif key == "a":
            self.toggle_compare()
        else:
            return False
        return True

    def replan(self) -> PlanResult | None:
        """Plan the current query with the current planner and options (and the A* baseline)."""
        self.message = ""
        if self.start is None or self.goal is None:
            self.message = "click to set the start and the goal"
            return None
        try:
            params, self.dropped = self.params_for()
            self.result = plan(self.grid, self.start, self.goal, self.planner, params=params)
            if self.compare:
                key = (self.start, self.goal)
                if self._baseline_key != key:
                    self.baseline = plan(self.grid, self.start, self.goal, BASELINE)
                    self._baseline_key = key
        except PlanningError as exc:
            self.message = str(exc)
            return None
        return self.result

    # ------------------------------------------------------------------ reporting
    def metrics(self) -> dict[str, Any]:
        """The panel's numbers for the last result (empty without one)."""
        r = self.result
        if r is None:
            return {}
        m = path_metrics(self.grid, r.path)
        return {
            "status": r.status.value,
            "reason": r.reason,
            "length_m": r.length_m,
            "turns": m["turns"],
            "max_turn_deg": m["max_turn_deg"],
            "expanded": r.expanded,
            "time_ms": r.time_s * 1e3,
            "travel_time_s": m["travel_time_s"],
        }

    def panel_text(self, width: int = 46) -> str:
        """The text panel: planner and options, metrics, comparison, last message."""
        lines = []
        if self.message:
            lines += textwrap.wrap("! " + self.message, width) + [""]
        lines.append(f"planner   {self.planner}")
        params = self._current_params()
        names = {f.name for f in fields(params)}
        shown = [f"{k}={getattr(params, k)!r}" for k in ("max_turn_deg", "step_cells") if k in names]
        if "heuristic" in names:
            shown.append(f"heuristic={getattr(params, 'heuristic_name', None) or params.heuristic!r}")
        lines += textwrap.wrap("options   " + (", ".join(shown) or "-"), width, subsequent_indent=" " * 10)
        for k, why in self.dropped.items():
            lines += textwrap.wrap(f"ignored   {k}: {why}", width, subsequent_indent=" " * 10)
        lines.append(f"query     {self.start} -> {self.goal}")
        m = self.metrics()
        if m:
            lines.append(f"status    {m['status']}")
            lines += textwrap.wrap(f"reason    {m['reason']}", width, subsequent_indent=" " * 10)
            lines += [
                f"length    {m['length_m']:.2f} m",
                f"turns     {m['turns']} (largest {m['max_turn_deg']:.0f} deg)",
                f"expanded  {m['expanded']}",
                f"time      {m['time_ms']:.1f} ms",
                f"travel    {m['travel_time_s']:.1f} s",
            ]
        if self.compare and self.baseline is not None:
            b = self.baseline
            bm = path_metrics(self.grid, b.path)
            lines += [
                "",
                f"plain A*  {b.status.value}, {b.length_m:.2f} m, {bm['turns']} turns",
                f"          {b.expanded} expanded, {b.time_s * 1e3:.1f} ms",
            ]
        lines += [
            "",
            f"left click: {self.click_target} (s/g)  right: goal",
            "c corner  1-4 step  h heuristic",
            "e explored  a compare A*",
        ]
        return "\n".join(lines)


# ============================================================================ matplotlib layer
_FREE, _EXPLORED, _BLOCKED = 1.0, 0.78, 0.0


class ViewerWindow:
    """A :class:`Viewer` drawn into a matplotlib figure, with its widgets and event handlers.

    Parameters
    ----------
    viewer : Viewer
        The state; every event calls one of its methods, then :meth:`refresh`.
    fig : matplotlib Figure, optional
        Drawn into (e.g. ``plt.figure()`` for a window); default a new headless Agg figure.
    """

    def __init__(self, viewer: Viewer, fig: Any = None) -> None:
        from matplotlib.widgets import CheckButtons, RadioButtons

        if fig is None:
            from matplotlib.backends.backend_agg import FigureCanvasAgg
            from matplotlib.figure import Figure

            fig = Figure(figsize=(12, 7.5))
            FigureCanvasAgg(fig)
        self.viewer = viewer
        self.fig = fig
        grid = viewer.grid
        self.ax_map = fig.add_axes((0.05, 0.07, 0.55, 0.86))
        self.ax_radio = fig.add_axes((0.63, 0.56, 0.17, 0.38))
        self.ax_check = fig.add_axes((0.81, 0.79, 0.17, 0.15))
        self.ax_text = fig.add_axes((0.63, 0.02, 0.36, 0.52))
        self.ax_radio.set_title("planner", fontsize=9)
        self.ax_check.set_title("show", fontsize=9)
        self.ax_text.set_axis_off()

        ax = self.ax_map
        self.image = ax.imshow(
            self._image(),
            interpolation="nearest",
            origin="upper",
            extent=(-0.5, grid.width - 0.5, grid.height - 0.5, -0.5),
        )
        ax.set_xlim(-0.5, grid.width - 0.5)
        ax.set_ylim(grid.height - 0.5, -0.5)
        ax.set_aspect("equal")
        ax.set_xlabel("x (cells)")
        ax.set_ylabel("y (cells)")
        (self.base_line,) = ax.plot([], [], "--", color="tab:red", lw=1.4, label="plain A*")
        (self.path_line,) = ax.plot([], [], "-", color="tab:blue", lw=1.8, label="path")
        (self.start_marker,) = ax.plot([], [], marker="^", color="tab:green", ms=9, mec="k", ls="none", label="start")
        (self.goal_marker,) = ax.plot([], [], marker="o", color="tab:red", ms=9, mec="k", ls="none", label="goal")
        self.legend = ax.legend(loc="lower left", fontsize=8, framealpha=0.9)

        self.radio = RadioButtons(self.ax_radio, list(viewer.planners), active=viewer.planners.index(viewer.planner))
        for label in self.radio.labels:
            label.set_fontsize(9)
        self.check_labels = ("explored area", "compare A*")
        self.check = CheckButtons(self.ax_check, list(self.check_labels), [viewer.show_explored, viewer.compare])
        self.radio.on_clicked(self.on_planner)
        self.check.on_clicked(self.on_check)
        self.text = self.ax_text.text(
            0.0, 1.0, "", va="top", ha="left", family="monospace", fontsize=8.5, transform=self.ax_text.transAxes
        )

        canvas = fig.canvas
        manager = getattr(canvas, "manager", None)
        self._default_keys = None
        if manager is not None and getattr(manager, "key_press_handler_id", None) is not None:
            # our keys (s, g, c, h, ...) collide with matplotlib's defaults: handle those first
            canvas.mpl_disconnect(manager.key_press_handler_id)
            from matplotlib.backend_bases import key_press_handler

            self._default_keys = key_press_handler
        self._cids = [
            canvas.mpl_connect("button_press_event", self.on_click),
            canvas.mpl_connect("key_press_event", self.on_key),
        ]
        self.refresh()

    def _image(self) -> np.ndarray:
        v = self.viewer
        img = np.full(v.grid.shape + (3,), _FREE)
        if v.show_explored and v.result is not None:
            img[np.asarray(v.result.explored, bool)] = _EXPLORED
        img[v.grid.blocked] = _BLOCKED
        return img

    def refresh(self) -> None:
        """Redraw everything from the viewer's state."""
        v = self.viewer
        self.image.set_data(self._image())
        r = v.result
        p = np.asarray(r.path, float).reshape(-1, 2) if r is not None else np.zeros((0, 2))
        self.path_line.set_data(p[:, 0], p[:, 1])
        self.path_line.set_label(f"{r.planner} ({r.length_m:.2f} m)" if r is not None and r.success else v.planner)
        b = np.asarray(v.baseline.path, float).reshape(-1, 2) if v.compare and v.baseline is not None else None
        self.base_line.set_data(*(b.T if b is not None else ([], [])))
        self.base_line.set_visible(b is not None)
        for marker, cell in ((self.start_marker, v.start), (self.goal_marker, v.goal)):
            marker.set_data(*(([cell[0]], [cell[1]]) if cell is not None else ([], [])))
        handles = [self.path_line, self.start_marker, self.goal_marker] + ([self.base_line] if b is not None else [])
        self.legend.remove()
        self.legend = self.ax_map.legend(handles=handles, loc="lower left", fontsize=8, framealpha=0.9)
        status = r.status.value if r is not None else "-"
        name = v.grid.name or "map"
        self.ax_map.set_title(f"{name}: {v.planner}, {status}", fontsize=10)
        self.text.set_text(v.panel_text())
        self.fig.canvas.draw_idle()

    # ------------------------------------------------------------------ event handlers
    def on_planner(self, label: str | None) -> None:
        if label is not None and label != self.viewer.planner:
            self.viewer.set_planner(label)
        self.refresh()

    def on_check(self, label: str | None) -> None:
        if label == self.check_labels[0]:
            self.viewer.toggle_explored()
        elif label == self.check_labels[1]:
            self.viewer.toggle_compare()
        self.refresh()

    def on_click(self, event: Any) -> None:
        if event.inaxes in (self.ax_radio, self.ax_check):
            return  # the widgets' own handlers
        toolbar = getattr(self.fig.canvas, "toolbar", None)
        if toolbar is not None and getattr(toolbar, "mode", ""):
            return  # zooming or panning
        button = int(event.button) if event.button is not None else 0
        if event.inaxes is self.ax_map:
            changed = self.viewer.click(event.xdata, event.ydata, button)
        else:
            changed = self.viewer.click(None, None, button)
        if changed or self.viewer.message:
            self.refresh()

    def on_key(self, event: Any) -> None:
        key = event.key
        if key == "e":
            self.check.set_active(0)  # its callback toggles the viewer and refreshes
        elif key == "a":
            self.check.set_active(1)
        elif self.viewer.key(key):
            self.refresh()
        elif self._default_keys is not None:
            self._default_keys(event, self.fig.canvas, getattr(self.fig.canvas, "toolbar", None))

    def save(self, path: str | Path, dpi: int = 100) -> Path:
        """Write the current view as an image (the format from the suffix: .png, .pdf, .svg, ...)."""
        path = Path(path)
        formats = self.fig.canvas.get_supported_filetypes()
        if path.suffix.lower().lstrip(".") not in formats:
            raise InvalidParameter(f"cannot save a view as {path.suffix or 'a file without a suffix'!r}; use one of "
                                   f"{', '.join('.' + f for f in sorted(formats))}")  # fmt: skip
        with writing(path) as p:
            p.parent.mkdir(parents=True, exist_ok=True)
            self.fig.savefig(p, dpi=dpi)
        return path


def save_view(viewer: Viewer, path: str | Path, dpi: int = 100) -> Path:
    """Render the viewer's window headless (Agg) into ``path`` (PNG) and return it."""
    return ViewerWindow(viewer).save(path, dpi=dpi)


def _interactive_backend() -> str | None:
    """The name of the interactive backend pyplot will use, or None without one."""
    import matplotlib
    from matplotlib.backends import BackendFilter, backend_registry

    backend = str(matplotlib.get_backend()).lower()
    interactive = set(backend_registry.list_builtin(BackendFilter.INTERACTIVE))
    return backend if backend in interactive or backend.startswith("module://") else None


def show_viewer(viewer: Viewer) -> ViewerWindow:
    """Open the viewer in a window and block until it is closed; NoDisplay without a display."""
    backend = _interactive_backend()
    if backend is None:
        import matplotlib

        raise NoDisplay(
            f"no interactive display (matplotlib backend {matplotlib.get_backend()!r}); "
            "set DISPLAY or MPLBACKEND, or use --save PNG"
        )
    import matplotlib.pyplot as plt

    fig = plt.figure("petropath viewer", figsize=(12, 7.5))
    window = ViewerWindow(viewer, fig)
    plt.show()
    return window
