"""The interactive viewer, headless: state methods, and matplotlib events on an Agg figure."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from click.testing import CliRunner  # noqa: E402
from matplotlib.backend_bases import KeyEvent, MouseButton, MouseEvent  # noqa: E402

import petropath as pp  # noqa: E402
from petropath.cli import cli  # noqa: E402
from petropath.metrics import path_metrics  # noqa: E402
from petropath.viewer import CORNER_DEG, Viewer, ViewerWindow  # noqa: E402

# on plant_map(0): plain A* turns 90 degrees here, the corner constraint keeps it to 45
TURNY_START, TURNY_GOAL = (49, 42), (11, 76)


@pytest.fixture
def window(plant0) -> ViewerWindow:
    return ViewerWindow(Viewer(plant0, planner="astar"))


def _blocked_cell(grid: pp.GridMap) -> tuple[int, int]:
    r, c = np.argwhere(grid.blocked)[len(np.argwhere(grid.blocked)) // 2]
    return int(c), int(r)


def _click(win: ViewerWindow, cell, button=MouseButton.LEFT) -> None:
    """A real MouseEvent at the pixel of ``cell``'s centre, through the canvas callbacks."""
    win.fig.canvas.draw()
    px, py = win.ax_map.transData.transform(cell)
    event = MouseEvent("button_press_event", win.fig.canvas, px, py, button=button)
    win.fig.canvas.callbacks.process("button_press_event", event)


def _key(win: ViewerWindow, key: str) -> None:
    event = KeyEvent("key_press_event", win.fig.canvas, key, x=0, y=0)
    win.fig.canvas.callbacks.process("key_press_event", event)


def _endpoints(result):
    p = np.asarray(result.path)
    return tuple(int(v) for v in p[0]), tuple(int(v) for v in p[-1])


def test_viewer_plans_the_plant_query(plant0):
    v = Viewer(plant0)
    s, g = pp.plant_query(plant0)
    assert (v.start, v.goal) == (s, g)
    assert v.result.success and _endpoints(v.result) == (s, g)
    text = v.panel_text()
    for word in ("success", "length", "turns", "largest", "expanded", "time", "travel", "ms", " m\n", " s\n"):
        assert word in text


def test_clicks_set_start_and_goal(window):
    _click(window, (TURNY_START[0] + 0.3, TURNY_START[1] - 0.2))  # rounds to the cell
    _click(window, TURNY_GOAL, MouseButton.RIGHT)
    v = window.viewer
    assert (v.start, v.goal) == (TURNY_START, TURNY_GOAL)
    assert v.result.success and _endpoints(v.result) == (TURNY_START, TURNY_GOAL)
    line = np.column_stack(window.path_line.get_data())
    assert np.array_equal(line, np.asarray(v.result.path, float))  # the drawn path is the new one
    assert tuple(window.start_marker.get_xdata()) == (TURNY_START[0],)
    assert str(TURNY_GOAL) in window.text.get_text()


def test_key_g_makes_left_click_set_the_goal(window):
    _key(window, "g")
    _click(window, TURNY_GOAL)
    assert window.viewer.goal == TURNY_GOAL and window.viewer.start != TURNY_GOAL
    _key(window, "s")
    _click(window, TURNY_START)
    assert window.viewer.start == TURNY_START


def test_radio_buttons_switch_planner(window):
    v = window.viewer
    for name in ("dijkstra", "theta_star", "rrt_connect"):
        window.radio.set_active(v.planners.index(name))
        assert v.planner == name and v.result.planner == name and v.result.success
        assert name in window.text.get_text()
    assert v.set_planner("nope") is False and "unknown planner" in v.message
    assert v.planner == "rrt_connect"


def test_corner_toggle_limits_turns(plant0):
    v = Viewer(plant0, TURNY_START, TURNY_GOAL, planner="astar")
    assert path_metrics(plant0, v.result.path)["max_turn_deg"] > 45 + 1e-6
    v.key("c")
    assert v.result.params.max_turn_deg == CORNER_DEG
    assert v.result.success and path_metrics(plant0, v.result.path)["max_turn_deg"] <= 45 + 1e-6
    v.set_planner("dijkstra")  # the option follows to other grid planners
    assert v.result.params.max_turn_deg == CORNER_DEG
    assert path_metrics(plant0, v.result.path)["max_turn_deg"] <= 45 + 1e-6
    v.key("c")
    assert v.result.params.max_turn_deg is None
    v.set_planner("improved_astar")  # the viewer's choice (off) overrides the preset's default
    assert v.result.params.max_turn_deg is None
    w = Viewer(plant0, TURNY_START, TURNY_GOAL, planner="improved_astar")
    assert w.result.params.max_turn_deg == CORNER_DEG  # its default: the first toggle turns it off
    w.toggle_corner()
    assert w.result.params.max_turn_deg is None
    w.toggle_corner()
    assert w.result.params.max_turn_deg == CORNER_DEG


def test_step_keys_set_step_cells(window):
    v = window.viewer
    for key in "3142":
        _key(window, key)
        assert v.result.params.step_cells == int(key)
        assert f"step_cells={key}" in window.text.get_text()


def test_options_a_planner_does_not_take_are_dropped(plant0):
    v = Viewer(plant0, planner="theta_star")
    v.set_step(2)
    v.toggle_corner()
    assert v.result.success and v.result.params.step_cells == 1  # theta_star rejects both: dropped
    assert {"step_cells", "max_turn_deg"} <= set(v.dropped)
    v.set_planner("rrt")  # no such fields at all
    assert v.result.success and {"step_cells", "max_turn_deg"} <= set(v.dropped)
    assert "ignored" in v.panel_text()
    v.set_planner("astar")
    assert v.dropped == {} and v.result.params.step_cells == 2 and v.result.params.max_turn_deg == CORNER_DEG


def test_h_cycles_the_heuristic(plant0):
    v = Viewer(plant0, planner="astar")
    seen = [v.result.params.heuristic_name]
    for _ in range(3):
        v.key("h")
        seen.append(v.result.params.heuristic)
    assert len(set(seen)) == 4 and seen[1] != "octile"
    v.set_planner("rrt")
    before = v.options()
    assert v.cycle_heuristic() is None and "no heuristic" in v.message and v.options() == before


def test_click_on_obstacle_keeps_query_and_reports(window, plant0):
    v = window.viewer
    before = (v.start, v.goal, v.result)
    cell = _blocked_cell(plant0)
    _click(window, cell)
    assert (v.start, v.goal, v.result) == before
    assert "inside an obstacle" in v.message and "inside an obstacle" in window.text.get_text()
    _click(window, cell, MouseButton.RIGHT)
    assert v.goal == before[1] and "goal" in v.message
    assert v.click(None, None) is False and "off the map" in v.message  # outside the map axes
    assert v.click(plant0.width + 3, 5) is False and "off the map" in v.message
    assert (v.start, v.goal, v.result) == before
    _click(window, TURNY_START)  # and a good click clears the message
    assert v.start == TURNY_START and v.message == ""


def test_explored_and_compare_checkboxes(window):
    v = window.viewer
    gray = (window.image.get_array()[..., 0] == 0.78).sum()
    assert gray == v.result.explored.sum() - (v.result.explored & v.grid.blocked).sum()
    _key(window, "e")
    assert not v.show_explored and (window.image.get_array()[..., 0] == 0.78).sum() == 0
    window.radio.set_active(v.planners.index("improved_astar"))
    assert v.baseline is None and not window.base_line.get_visible()
    window.check.set_active(1)  # compare with plain A*
    assert v.compare and v.baseline.planner == "astar" and window.base_line.get_visible()
    assert np.array_equal(np.column_stack(window.base_line.get_data()), np.asarray(v.baseline.path, float))
    assert "plain A*" in window.text.get_text()


def test_cli_view_save_writes_png(tmp_path):
    out = tmp_path / "view.png"
    args = ["view", "--plant", "0", "--planner", "improved_astar", "--start", "49", "42", "--goal", "11", "76"]
    res = CliRunner().invoke(cli, [*args, "--save", str(out)])
    assert res.exit_code == 0, res.output
    assert out.exists() and out.stat().st_size > 5000
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_view_errors_in_one_line(tmp_path, monkeypatch):
    runner = CliRunner()
    res = runner.invoke(cli, ["view", "--plant", "0", "--planner", "nope", "--save", str(tmp_path / "x.png")])
    assert res.exit_code != 0 and "unknown planner" in res.output
    monkeypatch.setenv("MPLBACKEND", "agg")
    res = runner.invoke(cli, ["view", "--plant", "0"])  # no display under Agg
    assert res.exit_code != 0 and "no interactive display" in res.output
    assert len(res.output.strip().splitlines()) == 1


def test_show_viewer_wires_a_pyplot_window(plant0, monkeypatch):
    import matplotlib.pyplot as plt

    from petropath import viewer as viewer_mod

    monkeypatch.setattr(viewer_mod, "_interactive_backend", lambda: "tkagg")  # pretend there is a display
    monkeypatch.setattr(plt, "show", lambda *a, **k: None)
    win = viewer_mod.show_viewer(Viewer(plant0))
    try:
        assert win.fig.canvas.manager is not None and win._default_keys is not None
        _key(win, "s")  # ours, not matplotlib's "save figure"
        _key(win, "c")
        assert win.viewer.corner is True and win.viewer.result.params.max_turn_deg == CORNER_DEG
        _key(win, "k")  # not ours: forwarded to matplotlib's default key handler without error
    finally:
        plt.close(win.fig)
