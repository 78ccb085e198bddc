"""The browser console in a real Chromium (Playwright), against a real uvicorn server on loopback.

These tests never skip: without Chromium they fail with the one-line instruction to install it
(``python3 tasks.py test`` installs it when it can).
"""

from __future__ import annotations

import shutil
import socket
import threading
import time
from pathlib import Path

import pytest
import uvicorn
from playwright.sync_api import sync_playwright

import petropath as pp
from petropath.service import ServiceConfig, create_app

CHROMIUM = Path("/usr/bin/chromium")
ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--no-first-run",
]
PATH_RGB = [230, 0, 180]  # mapview.js PATH_COLOUR
QUERY = "map=plant:1&start=2,2&goal=98,98&planner=astar"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def base_url():
    port = free_port()
    server = uvicorn.Server(
        uvicorn.Config(create_app(ServiceConfig(threads=2)), host="127.0.0.1", port=port, log_level="warning")
    )
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 30
    while not server.started:
        assert time.monotonic() < deadline, "uvicorn did not start"
        time.sleep(0.05)
    yield f"http://127.0.0.1:{port}"
    server.should_exit = True
    thread.join(10)


@pytest.fixture(scope="module")
def browser():
    exe = CHROMIUM if CHROMIUM.exists() else shutil.which("chromium")
    if not exe:
        pytest.fail("Chromium is missing: run `apt-get install -y chromium` (as root) or `python3 tasks.py test`")
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=str(exe), args=ARGS)
        yield b
        b.close()


@pytest.fixture
def page(browser):
    context = browser.new_context(viewport={"width": 1280, "height": 900})
    pg = context.new_page()
    pg.errors = []
    pg.on("console", lambda m: pg.errors.append(m.text) if m.type == "error" else None)
    pg.on("pageerror", lambda e: pg.errors.append(str(e)))
    yield pg
    context.close()


def dataset(page) -> dict:
    return page.evaluate("() => ({...document.body.dataset})")


def wait_plan(page, after: int = 0) -> dict:
    page.wait_for_function(f"() => Number(document.body.dataset.planSeq || 0) > {after}", timeout=30_000)
    return dataset(page)


def pixels(page, cells) -> list[list[int]]:
    """RGB of the main canvas at the centre of each cell."""
    return page.evaluate(
        """(cells) => {
            const c = document.getElementById("canvas-a"), ctx = c.getContext("2d");
            return cells.map((cell) => {
                const [x, y] = window.petropath.cellToCanvas(cell);
                return Array.from(ctx.getImageData(Math.floor(x), Math.floor(y), 1, 1).data.slice(0, 3));
            });
        }""",
        cells,
    )


def click_cell(page, cell, button="left"):
    x, y = page.evaluate("(cell) => window.petropath.cellToCanvas(cell)", cell)
    page.locator("#canvas-a").click(position={"x": x, "y": y}, button=button)


def test_page_loads_without_console_errors(page, base_url):
    page.goto(base_url + "/")
    page.wait_for_selector("body[data-ready=true]", timeout=30_000)
    assert page.locator("#planner option").count() == len(pp.available_planners())
    assert page.locator("#params [name=param-max_turn_deg]").count() == 1  # astar's form
    assert page.errors == []


def test_url_query_plans_and_draws_the_path(page, base_url):
    page.goto(f"{base_url}/?{QUERY}&explored=0")
    data = wait_plan(page)
    want = pp.plan(pp.plant_map(1), (2, 2), (98, 98), "astar")
    assert data["ready"] == "true" and data["planStatus"] == "success"
    assert float(data["planLengthM"]) == pytest.approx(want.length_m, rel=1e-12)
    inner = [list(map(int, c)) for c in want.path[4:-4]]  # away from the start and goal markers
    colours = pixels(page, inner)
    assert sum(c == PATH_RGB for c in colours) >= 0.9 * len(inner), colours[:5]
    free = pp.plant_map(1).free
    far = [[x, y] for y in range(0, 100, 7) for x in range(0, 100, 7) if free[y, x] and abs(x - y) > 30][:20]
    assert PATH_RGB not in pixels(page, far)
    assert page.errors == []


def test_trajectory_is_drawn_coloured_by_speed(page, base_url):
    page.goto(f"{base_url}/?{QUERY}&explored=0&trajectory=1")
    data = wait_plan(page)
    grid = pp.plant_map(1)
    want = pp.plan_trajectory(grid, (2, 2), (98, 98), planner="astar")
    assert float(data["trajectoryTravelTimeS"]) == pytest.approx(want.travel_time_s, rel=1e-9)
    # the speed ramp: blue (slow, red channel 0) through green to yellow (fast, blue channel 0);
    # nothing else on the canvas has a zero red or blue channel (map greys, inflation orange,
    # magenta path, markers), so count those pixels over the whole canvas
    slow, fast = page.evaluate(
        """() => { const c = document.getElementById("canvas-a");
                  const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
                  let slow = 0, fast = 0;
                  for (let i = 0; i < d.length; i += 4) {
                      if (d[i] === 0 && d[i + 2] > 0) slow++;
                      if (d[i + 2] === 0 && d[i] > 0) fast++;
                  }
                  return [slow, fast]; }"""
    )
    assert slow > 50 and fast > 1000, (slow, fast)  # it starts and stops at rest, cruises between
    assert page.errors == []


def test_a_robot_that_cannot_pivot_gets_its_route_from_the_console(page, base_url):
    """Turn radius and start heading from the URL (the form's state): the trajectory the library
    gives that robot, drawn; a heading for a robot that pivots is refused with the field named."""
    page.goto(f"{base_url}/?{QUERY}&explored=0&trajectory=1&turn=0.6&heading=3.0")
    data = wait_plan(page)
    robot = pp.Robot(min_turn_radius_m=0.6)
    want = pp.plan_trajectory(pp.plant_map(1), (2, 2), (98, 98), planner="astar", robot=robot, start_heading_rad=3.0)
    assert want.success and "Hybrid A*" in want.reason
    assert data["planStatus"] == "success"
    assert float(data["trajectoryTravelTimeS"]) == pytest.approx(want.travel_time_s, rel=1e-9)
    assert page.input_value("#turn-radius") == "0.6" and page.input_value("#start-heading") == "3.0"
    seq = int(data["planSeq"])
    page.fill("#turn-radius", "0")
    page.click("#plan")
    data = wait_plan(page, seq)
    assert data["planStatus"] == "error" and "start_heading_rad" in page.text_content("#status")
    assert [e for e in page.errors if "422" not in e] == []  # the refused request is logged by the browser


def test_clicks_set_start_and_goal_and_replan(page, base_url):
    page.goto(f"{base_url}/?{QUERY}")
    seq = int(wait_plan(page)["planSeq"])
    grid = pp.plant_map(1)
    start, goal = (5, 90), (90, 5)
    assert grid.is_free(start) and grid.is_free(goal)
    click_cell(page, list(start))
    seq = int(wait_plan(page, seq)["planSeq"])  # a new start replans with the old goal
    click_cell(page, list(goal), button="right")
    data = wait_plan(page, seq)
    state = page.evaluate("() => [window.petropath.state.start, window.petropath.state.goal]")
    assert state == [list(start), list(goal)]
    want = pp.plan(grid, start, goal, "astar")
    assert data["planStatus"] == "success" and float(data["planLengthM"]) == pytest.approx(want.length_m, rel=1e-12)
    assert "start=5%2C90" in page.url and "goal=90%2C5" in page.url
    assert page.errors == []


def test_parameter_form_changes_the_result(page, base_url):
    page.goto(f"{base_url}/?{QUERY}")
    seq = int(wait_plan(page)["planSeq"])
    before = float(dataset(page)["planLengthM"])
    page.select_option("[name=param-connectivity]", "4")
    data = wait_plan(page, seq)
    want = pp.plan(pp.plant_map(1), (2, 2), (98, 98), "astar", connectivity=4)
    assert float(data["planLengthM"]) == pytest.approx(want.length_m, rel=1e-12) and want.length_m > before
    assert "p.connectivity=4" in page.url
    page.goto(page.url)  # the URL carries the parameter: reloading plans the same
    assert float(wait_plan(page)["planLengthM"]) == pytest.approx(want.length_m, rel=1e-12)
    assert page.errors == []


def test_compare_and_mission_views(page, base_url):
    page.goto(f"{base_url}/?{QUERY}&compare=dijkstra")
    wait_plan(page)
    assert page.locator("#view-b").is_visible()
    assert page.locator("#metrics tr").first.locator("td").count() == 3  # name, astar, dijkstra
    assert "dijkstra" in page.locator("#caption-b").inner_text()
    grid = pp.plant_map(1)
    assert grid.is_free((90, 10)) and grid.is_free((10, 50))
    click_cell(page, [90, 10], button="left")
    page.locator("#canvas-a").click(position=page_pos(page, [10, 50]), modifiers=["Shift"])
    assert page.evaluate("() => window.petropath.state.stops") == [[10, 50]]
    page.click("#mission")
    page.wait_for_selector("body[data-mission-status=success]", timeout=30_000)
    drawn = page.evaluate(
        """() => { const c = document.getElementById("gantt");
                  const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
                  let n = 0; for (let i = 3; i < d.length; i += 4) n += d[i] > 0; return n; }"""
    )
    assert drawn > 500
    assert page.errors == []


def page_pos(page, cell):
    x, y = page.evaluate("(cell) => window.petropath.cellToCanvas(cell)", cell)
    return {"x": x, "y": y}


def test_simulation_plays(page, base_url):
    page.goto(f"{base_url}/?{QUERY}")
    wait_plan(page)
    page.fill("#sim-temporary", "2")
    page.click("#simulate")
    page.wait_for_selector("body[data-sim-state=playing]", timeout=90_000)
    during = float(page.evaluate("() => document.body.dataset.simProgress || '0'"))
    page.wait_for_selector("body[data-sim-state=played]", timeout=30_000)
    data = dataset(page)
    assert data["simStatus"] == "reached" and float(data["simProgress"]) == 1.0 and during < 1.0
    assert page.locator("#sim-progress").evaluate("(el) => el.value") == 1
    assert "reached" in page.locator("#sim-status").inner_text()
    assert page.errors == []


def test_simulation_of_a_robot_that_cannot_pivot(page, base_url):
    """The form's turn radius and start heading go to the simulation too: the run the library
    gives that robot (the same cusps and seconds in reverse), played back with its reversing."""
    page.goto(f"{base_url}/?{QUERY}&turn=0.6&heading=3.14")
    wait_plan(page)
    page.fill("#sim-temporary", "1")
    page.click("#simulate")
    page.wait_for_selector("body[data-sim-state=played]", timeout=120_000)
    data = dataset(page)
    from petropath.local import SimParams, place_temporary_obstacles, simulate

    grid = pp.plant_map(1)
    robot = pp.Robot(min_turn_radius_m=0.6)
    sc = place_temporary_obstacles(grid, (2, 2), (98, 98), 1, seed=0, planner="astar", robot=robot)
    want = simulate(
        grid, (2, 2), (98, 98), true_map=sc.true_map, robot=robot, planner="astar",
        params=SimParams(time_limit_s=120.0, start_theta_rad=3.14),
    )  # fmt: skip
    assert data["simStatus"] == want.status.value == "reached"
    assert int(data["simCusps"]) == want.cusps and float(data["simReverseS"]) == pytest.approx(want.reverse_time_s)
    assert want.cusps > 0 and "reversing" in page.locator("#sim-status").inner_text()  # it backs up (3 cusps)
    assert page.errors == []


# ---------------------------------------------------------------------------- found by a UI QA pass (session 19)
def test_a_late_answer_from_an_older_plan_is_not_drawn(page, base_url):
    """Hold back the first plan's answer, plan again, then release it: the canvas keeps the
    newer plan (the late answer used to overwrite the drawing, not the metrics)."""
    held = []
    page.goto(f"{base_url}/?{QUERY}&explored=0")
    first = wait_plan(page)
    page.route("**/api/plan", lambda route: held.append(route) if not held else route.continue_())
    click_cell(page, (90, 5), "right")  # held back
    page.wait_for_function("() => document.getElementById('status').textContent.startsWith('planning')")
    click_cell(page, (5, 90), "right")
    data = wait_plan(page, int(first["planSeq"]))
    held[0].continue_()
    page.wait_for_timeout(1500)
    want = pp.plan(pp.plant_map(1), (2, 2), (5, 90), "astar")
    assert dataset(page)["planSeq"] == data["planSeq"]
    assert float(dataset(page)["planLengthM"]) == pytest.approx(want.length_m)
    old = pp.plan(pp.plant_map(1), (2, 2), (90, 5), "astar").path
    off = [tuple(map(int, c)) for c in old[len(old) // 2 : len(old) // 2 + 1]]
    assert pixels(page, off)[0] != PATH_RGB  # the late path is not on the canvas
    assert page.errors == []


def test_inherited_names_are_not_planners(page, base_url):
    page.goto(f"{base_url}/?map=plant:1&start=2,2&goal=98,98&planner=constructor&compare=__proto__")
    data = wait_plan(page)
    assert data["ready"] == "true" and data["planStatus"] == "success"
    assert page.locator("#planner").input_value() == "astar"
    assert [e for e in page.errors if "Failed to load resource" not in e] == []


def test_a_refused_query_clears_the_old_path_and_says_why(page, base_url):
    page.goto(f"{base_url}/?{QUERY}&explored=0")
    first = wait_plan(page)
    wall = next((x, 20) for x in range(100) if pp.plant_map(1).blocked[20, x])
    click_cell(page, wall, "right")
    data = wait_plan(page, int(first["planSeq"]))
    assert data["planStatus"] == "error" and "planLengthM" not in data
    assert "inside an obstacle" in page.locator("#status").text_content()
    mid = pp.plan(pp.plant_map(1), (2, 2), (98, 98), "astar").path
    assert PATH_RGB not in pixels(page, [tuple(map(int, c)) for c in mid[1:-1]])


def test_a_trajectory_the_robot_cannot_drive_is_reported(page, base_url):
    band = (51, 48)  # free, but within the robot's radius plus safety of an obstacle
    grid = pp.plant_map(1)
    assert not grid.blocked[48, 51] and grid.inflate(pp.Robot().inflation_m).blocked[48, 51]
    page.goto(f"{base_url}/?map=plant:1&start=2,2&goal={band[0]},{band[1]}&planner=astar&trajectory=1")
    data = wait_plan(page)
    assert data["planStatus"] == "error" and "within" in page.locator("#status").text_content()
    # a 5 m map: on the 10 m one the Hybrid A* search takes 15 s to exhaust before it says no
    page.goto(f"{base_url}/?map=plant:1:5&start=1,1&goal=48,48&planner=astar&trajectory=1&turn=50")
    data = wait_plan(page)
    assert data["trajectoryStatus"] == "no_path" and "cannot drive" in page.locator("#status").text_content()
    assert [e for e in page.errors if "Failed to load resource" not in e] == []


def test_url_values_mean_what_they_say(page, base_url):
    bodies = []
    page.on("request", lambda r: bodies.append(r.post_data_json) if r.url.endswith("/api/plan") else None)
    page.goto(f"{base_url}/?map=plant:1&start=2,2&goal=98,98&planner=rrt&p.smooth=false&p.max_iterations=")
    wait_plan(page)
    sent = bodies[-1]["params"]
    assert sent.get("smooth", False) is False and "max_iterations" not in sent
    page.goto(f"{base_url}/?map=plant:1&start=,&goal=98,98&planner=astar")
    page.wait_for_selector("body[data-ready=true]", timeout=30_000)
    assert page.evaluate("() => window.petropath.state.start") == list(pp.plant_query(pp.plant_map(1))[0])  # not (0, 0)
    page.locator("#params [name=param-time_limit_s]").fill("1e999")
    page.locator("#params [name=param-time_limit_s]").press("Tab")
    data = wait_plan(page)
    assert data["planStatus"] == "error" and "time_limit_s" in page.locator("#status").text_content()
    # a choice outside its choices is sent as typed and refused by name, not dropped
    page.goto(f"{base_url}/?map=plant:1&start=2,2&goal=98,98&planner=astar&p.connectivity=5")
    data = wait_plan(page)
    assert bodies[-1]["params"] == {"connectivity": 5}
    assert data["planStatus"] == "error" and "connectivity" in page.locator("#status").text_content()
    assert page.locator("#params [name=param-connectivity]").input_value() == "5"


def test_one_simulation_at_a_time_and_none_across_maps(page, base_url):
    page.goto(f"{base_url}/?{QUERY}&explored=0")
    wait_plan(page)
    page.locator("#simulate").click()
    assert page.locator("#simulate").is_disabled()
    page.locator("#map-id").fill("plant:2")
    page.locator("#load-map").click()
    page.wait_for_function("() => document.body.dataset.simState === 'cancelled'", timeout=30_000)
    assert not page.locator("#simulate").is_disabled()
    page.wait_for_timeout(3000)
    assert page.evaluate("() => window.petropath.state.map") == "plant:2"
    assert dataset(page)["simState"] == "cancelled"  # the old run is never played on the new map
