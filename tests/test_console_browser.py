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


def serve(config: ServiceConfig):
    port = free_port()
    server = uvicorn.Server(uvicorn.Config(create_app(config), host="127.0.0.1", port=port, log_level="warning"))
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
def base_url():
    yield from serve(ServiceConfig(threads=2))


TOKEN = "console-test-token"


@pytest.fixture(scope="module")
def token_url():
    yield from serve(ServiceConfig(threads=1, token=TOKEN))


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


def wait_status(page, text: str, timeout: int = 30_000) -> str:
    page.wait_for_function(
        "(t) => document.getElementById('status').textContent.includes(t)", arg=text, timeout=timeout
    )
    return page.text_content("#status")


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
    page.fill("#sim-people", "")  # an empty box is the service's default (0), not a refused ""
    page.fill("#sim-carts", " ")
    page.click("#simulate")
    page.wait_for_selector("body[data-sim-state=playing]", timeout=90_000)
    during = float(page.evaluate("() => document.body.dataset.simProgress || '0'"))
    page.wait_for_selector("body[data-sim-state=played]", timeout=30_000)
    data = dataset(page)
    assert data["simStatus"] == "reached" and float(data["simProgress"]) == 1.0 and during < 1.0
    assert page.locator("#sim-progress").evaluate("(el) => el.value") == 1
    assert "reached" in page.locator("#sim-status").inner_text() and int(data["simMovers"]) == 0
    assert page.errors == []


def test_simulation_with_people_and_carts_plays_them_back(page, base_url):
    """People and carts typed in the console walk across the route in the playback: the run the
    library gives (the same movers, status and contacts at rest), their discs drawn each frame."""
    page.goto(f"{base_url}/?{QUERY}")
    wait_plan(page)
    page.fill("#sim-temporary", "0")
    page.fill("#sim-people", "2")
    page.fill("#sim-carts", "1")
    page.click("#simulate")
    page.wait_for_selector("body[data-sim-state=playing]", timeout=90_000)
    before = page.evaluate("() => document.getElementById('canvas-a').toDataURL()")
    page.wait_for_selector("body[data-sim-state=played]", timeout=60_000)
    data = dataset(page)
    from petropath.local import SimParams, place_moving_obstacles, place_temporary_obstacles, simulate

    grid = pp.plant_map(1)
    robot = pp.Robot()
    sc = place_temporary_obstacles(grid, (2, 2), (98, 98), 0, seed=0, planner="astar", robot=robot)
    crowd = place_moving_obstacles(
        sc.true_map, grid.cells_to_world(sc.reference_path), people=2, carts=1, seed=0, robot=robot
    )
    want = simulate(
        sc.known_map, sc.start, sc.goal, true_map=sc.true_map, robot=robot, planner="astar",
        params=SimParams(time_limit_s=120.0), movers=crowd.movers,
    )  # fmt: skip
    assert len(crowd.movers) > 0 and int(data["simMovers"]) == len(crowd.movers)
    assert data["simStatus"] == want.status.value and int(data["simContactsAtRest"]) == want.contacts_at_rest
    n = len(crowd.movers)  # of 3 asked: the status says how many found a route
    assert (f"{n} movers" if n == 3 else f"{n} of 3 movers placed") in page.locator("#sim-status").inner_text()
    # the last frame differs from one during the playback (the robot and the movers moved), and
    # shows each mover's disc, in its kind's colour, where the library has it at the last instant
    assert page.evaluate("() => document.getElementById('canvas-a').toDataURL()") != before
    colour = {"person": [0x8E, 0x24, 0xAA], "cart": [0xEF, 0x6C, 0x00]}
    ends = [m.position_at(want.t[-1]) for m in crowd.movers]
    cells = [[x / grid.resolution_m - 0.5, grid.height - 0.5 - y / grid.resolution_m] for x, y in ends]
    got = pixels(page, cells)
    assert [g for g, m in zip(got, crowd.movers, strict=True) if g == colour[m.kind]], (got, ends)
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
    """Not planners, so named as unknown (and, since F5, nothing is planned with a substitute)."""
    page.goto(f"{base_url}/?map=plant:1&start=2,2&goal=98,98&planner=constructor&compare=__proto__")
    wait_status(page, "unknown planner 'constructor'")
    assert "unknown planner '__proto__' (compare)" in page.text_content("#status")
    assert dataset(page)["ready"] == "true" and "planSeq" not in dataset(page)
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
    wait_status(page, "start ',' is not x,y")
    assert page.evaluate("() => window.petropath.state.start") is None  # not (0, 0), nor the default (F5)
    page.goto(f"{base_url}/?map=plant:1&start=2,2&goal=98,98&planner=astar")
    seq = int(wait_plan(page)["planSeq"])
    page.locator("#params [name=param-time_limit_s]").fill("1e999")
    page.locator("#params [name=param-time_limit_s]").press("Tab")
    data = wait_plan(page, seq)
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


# ---------------------------------------------------------------------------- found by a second UI QA pass (F1-F13)
def canvas_count(page, rgb, canvas="canvas-a") -> int:
    """Pixels of exactly this colour on a canvas."""
    return page.evaluate(
        """([id, rgb]) => { const c = document.getElementById(id);
                  const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
                  let n = 0;
                  for (let i = 0; i < d.length; i += 4)
                      n += d[i] === rgb[0] && d[i + 1] === rgb[1] && d[i + 2] === rgb[2];
                  return n; }""",
        [canvas, rgb],
    )


def metrics_rows(page) -> dict:
    return page.evaluate(
        """() => Object.fromEntries([...document.querySelectorAll("#metrics tr")].map(
                  (tr) => [tr.cells[0].textContent, [...tr.cells].slice(1).map((c) => c.textContent)]))"""
    )


def test_the_last_map_loaded_wins(page, base_url):
    """F1: the first Load's answers held back until the second map is drawn and planned: the
    late answers are dropped (they used to replace the map, the URL and the plans' map)."""
    page.goto(f"{base_url}/?map=plant:1&start=2,2&goal=98,98")
    seq = int(wait_plan(page)["planSeq"])
    held = []
    page.route(lambda url: "/api/maps/plant%3A5%3A20" in url, held.append)
    page.fill("#map-id", "plant:5:20")
    page.click("#load-map")
    page.fill("#map-id", "plant:2")
    page.click("#load-map")
    data = wait_plan(page, seq)
    assert data["planStatus"] == "success" and page.evaluate("() => window.petropath.state.map") == "plant:2"
    for _ in range(100):
        if len(held) == 2:
            break
        page.wait_for_timeout(50)
    assert len(held) == 2  # the map and its grid
    for route in held:
        route.continue_()
    page.wait_for_timeout(1500)
    assert page.evaluate("() => window.petropath.state.map") == "plant:2"
    assert "map=plant%3A2&" in page.url and page.input_value("#map-id") == "plant:2"
    assert dataset(page)["planSeq"] == data["planSeq"] and dataset(page)["ready"] == "true"
    assert page.errors == []


def test_metrics_rows_belong_to_one_route(page, base_url):
    """F2: for a robot that cannot pivot the trajectory (Hybrid A*) is not the grid path: its own
    length and stops get rows of their own, the path's are labelled as the path's."""
    page.goto(f"{base_url}/?{QUERY}&explored=0&trajectory=1&turn=0.6&heading=0")
    data = wait_plan(page)
    robot = pp.Robot(min_turn_radius_m=0.6)
    want = pp.plan_trajectory(pp.plant_map(1), (2, 2), (98, 98), planner="astar", robot=robot, start_heading_rad=0.0)
    assert want.success and abs(want.length_m - want.plan.length_m) > 0.01
    rows = metrics_rows(page)
    assert "length m" not in rows and "turns" not in rows
    assert rows["path length m"] == [f"{want.plan.length_m:.2f}"]
    assert rows["path turns"] == [f"{want.plan.metrics['turns']:.0f}"]
    assert rows["trajectory length m"] == [f"{want.length_m:.2f}"]
    assert rows["trajectory stops"] == [str(want.stops)]
    assert rows["travel time s"] == [f"{want.travel_time_s:.1f}"]
    assert float(data["trajectoryLengthM"]) == pytest.approx(want.length_m)
    assert page.errors == []


def test_the_token_is_typed_in_its_field_and_kept_out_of_the_url(page, token_url):
    """F3: a 401 points at the token field; the token typed there is kept for the tab; a
    ?token= link is read once and taken out of the address bar, never written back."""
    page.goto(f"{token_url}/?{QUERY}&explored=0")
    assert "token" in wait_status(page, '"token" field')
    field = page.get_by_label("token", exact=True)
    assert field.get_attribute("type") == "password"
    field.fill(TOKEN)
    field.press("Enter")
    data = wait_plan(page)
    assert data["planStatus"] == "success" and "token" not in page.url
    assert page.evaluate("() => sessionStorage.getItem('petropath.token')") == TOKEN
    page.evaluate("() => sessionStorage.clear()")
    page.goto(f"{token_url}/?{QUERY}&explored=0&token={TOKEN}")  # an old link with the token in it
    data = wait_plan(page)
    assert data["planStatus"] == "success"
    assert "token" not in page.url and TOKEN not in page.evaluate("() => location.href")
    click_cell(page, (5, 90), "right")  # a replan writes the URL again, still without it
    wait_plan(page, int(data["planSeq"]))
    assert "token" not in page.url and page.input_value("#token") == TOKEN
    assert [e for e in page.errors if "401" not in e] == []  # the refused requests are logged by the browser


def test_map_ids_the_service_cannot_know_are_refused_by_name(page, base_url):
    """F4: "." and ".." are never sent (the URL parser made /api/maps/./grid /api/maps/grid)."""
    page.goto(f"{base_url}/?{QUERY}&explored=0")
    wait_plan(page)
    sent = []
    page.on("request", lambda r: sent.append(r.url) if "/api/maps/" in r.url else None)
    for bad in [".", "..", "../../etc/passwd", "a/b", "plant:1/.."]:
        page.fill("#map-id", bad)
        page.click("#load-map")
        text = wait_status(page, f"unknown map '{bad}'")
        assert "Cannot read" not in text and page.get_attribute("#status", "class") == "error"
        assert page.input_value("#map-id") == "plant:1"  # the map shown, not the refused id (F12)
    assert sent == [] and page.evaluate("() => window.petropath.state.map") == "plant:1"
    assert dataset(page)["ready"] == "true" and page.errors == []


def test_bad_url_values_are_named_and_nothing_is_planned(page, base_url):
    """F5: a bad planner, parameter or cell in the URL is named; no plan with a substitute, and
    the URL is left as it was."""
    posted = []
    page.on("request", lambda r: posted.append(r.url) if r.url.endswith("/api/plan") else None)
    cases = {
        "start=2,2&goal=98,98&planner=bogus": "unknown planner 'bogus'",
        "start=2,2&goal=98,98&planner=astar&p.bogus=3": "unknown parameter 'p.bogus' for astar",
        "start=a,b&goal=98,98": "start 'a,b' is not x,y",
        "start=2,2,2&goal=98,98": "start '2,2,2' is not x,y",
        "start=,&goal=98,98": "start ',' is not x,y",
        "start=99999999999999999999999,2&goal=98,98": "start '99999999999999999999999,2' is not x,y",
        "start=2,2&goal=1.5,2": "goal '1.5,2' is not x,y",
    }
    for query, message in cases.items():
        page.goto(f"{base_url}/?map=plant:1&{query}")
        text = wait_status(page, message)
        assert text.startswith("not planned") and page.get_attribute("#status", "class") == "error"
        assert "planSeq" not in dataset(page) and page.url.endswith(f"?map=plant:1&{query}")
    assert posted == [] and page.errors == []


def test_a_new_plan_stops_the_playback(page, base_url):
    """F6: changing the planner while a simulation plays stops and clears the playback."""
    page.goto(f"{base_url}/?{QUERY}&explored=0")
    seq = int(wait_plan(page)["planSeq"])
    page.fill("#sim-temporary", "1")
    page.click("#simulate")
    page.wait_for_selector("body[data-sim-state=playing]", timeout=90_000)
    page.select_option("#planner", "dijkstra")
    wait_plan(page, seq)
    page.wait_for_timeout(700)
    assert dataset(page)["simState"] == "cancelled"
    assert canvas_count(page, [21, 101, 192]) == 0 and canvas_count(page, [30, 136, 229]) == 0  # robot, track
    assert page.locator("#sim-progress").evaluate("(el) => el.value") == 0
    assert page.text_content("#sim-status") == "" and not page.locator("#simulate").is_disabled()
    assert page.errors == []


def test_zoom_is_bounded_and_fit_map_restores_it(page, base_url):
    """F7: 4000 wheel steps out used to underflow the scale to 0 (the map never came back)."""
    page.goto(f"{base_url}/?{QUERY}&explored=0")
    wait_plan(page)
    scale = "() => window.petropath.cellToCanvas([1, 0])[0] - window.petropath.cellToCanvas([0, 0])[0]"
    wheel = """(dy) => { const c = document.getElementById("canvas-a");
                 for (let i = 0; i < 4000; i++)
                     c.dispatchEvent(new WheelEvent("wheel", {deltaY: dy, clientX: 200, clientY: 200})); }"""
    fit = page.evaluate(scale)
    assert fit == pytest.approx(6.4)
    page.evaluate(wheel, 100)
    assert page.evaluate(scale) == pytest.approx(fit / 8)
    assert canvas_count(page, [55, 60, 66]) > 100  # the obstacles are still drawn
    page.evaluate(wheel, -100)
    assert page.evaluate(scale) == pytest.approx(64)
    page.get_by_role("button", name="Fit map").click()
    assert page.evaluate(scale) == pytest.approx(fit)
    assert page.errors == []


def test_controls_have_accessible_names_and_enter_loads_the_map(page, base_url):
    """F8 (start and goal from the keyboard: the next test)."""
    page.goto(f"{base_url}/?{QUERY}&explored=0")
    wait_plan(page)
    for role, name in [
        ("combobox", "compare with planner"),
        ("img", "map: left click sets the start, right click the goal"),
        ("img", "map of the compared planner"),
        ("img", "mission schedule chart"),
        ("progressbar", "simulation progress"),
    ]:
        assert page.get_by_role(role, name=name, exact=True, include_hidden=True).count() == 1, name
    page.click("#mission")  # start to goal, no stops
    page.wait_for_selector("body[data-mission-status=success]", timeout=30_000)
    text = page.text_content("#gantt-text")
    assert page.get_attribute("#gantt", "aria-describedby") == "gantt-text" and "leg 1: drive 0 s to" in text
    page.fill("#map-id", "plant:2")
    page.press("#map-id", "Enter")
    page.wait_for_function("() => window.petropath.state.map === 'plant:2'", timeout=30_000)
    assert page.errors == []


def test_start_and_goal_are_placed_from_the_keyboard(page, base_url):
    """The canvas takes clicks only: the start and goal cells can be typed (x,y, Enter) instead;
    the fields show the cells placed by clicks too, and a bad or off-map cell is named."""
    page.goto(f"{base_url}/?{QUERY}&explored=0")
    seq = int(wait_plan(page)["planSeq"])
    assert page.input_value("#start-cell") == "2,2" and page.input_value("#goal-cell") == "98,98"
    page.get_by_label("goal", exact=True).fill("50,60")
    page.press("#goal-cell", "Enter")
    wait_plan(page, seq)
    assert page.evaluate("() => window.petropath.state.goal") == [50, 60]
    assert "goal=50%2C60" in page.url or "goal=50,60" in page.url
    page.fill("#start-cell", "a,b")
    page.press("#start-cell", "Enter")
    assert "start 'a,b' is not x,y" in wait_status(page, "is not x,y")
    page.fill("#start-cell", "100,5")
    page.press("#start-cell", "Enter")
    assert "off the map (100 x 100 cells)" in wait_status(page, "off the map")
    assert page.evaluate("() => window.petropath.state.start") == [2, 2]
    assert page.errors == []


def test_turn_radius_and_heading_are_not_ignored_silently(page, base_url):
    """F9: a turn radius typed while "trajectory" is off ticks it and replans; unticking it shows
    a hint that the plan no longer uses them."""
    page.goto(f"{base_url}/?{QUERY}&explored=0")
    seq = int(wait_plan(page)["planSeq"])
    assert page.locator("#robot-hint").is_hidden()
    page.fill("#turn-radius", "0.6")
    page.press("#turn-radius", "Tab")
    data = wait_plan(page, seq)
    assert page.is_checked("#show-trajectory") and "trajectory=1" in page.url and "turn=0.6" in page.url
    want = pp.plan_trajectory(pp.plant_map(1), (2, 2), (98, 98), planner="astar", robot=pp.Robot(min_turn_radius_m=0.6))
    assert float(data["trajectoryTravelTimeS"]) == pytest.approx(want.travel_time_s, rel=1e-9)
    page.uncheck("#show-trajectory")
    wait_plan(page, int(data["planSeq"]))
    assert page.locator("#robot-hint").is_visible() and "Simulate only" in page.text_content("#robot-hint")
    assert page.errors == []


def test_a_mission_refused_for_its_size_counts_start_and_goal(page, base_url):
    """F10: the start and goal count towards the service's 12 cells, and the message says so."""
    page.goto(f"{base_url}/?{QUERY}&explored=0")
    wait_plan(page)
    free = pp.plant_map(1).free
    cells = [[x, y] for y in range(10, 90, 9) for x in range(10, 90, 9) if free[y, x]][:11]
    for cell in cells:
        page.locator("#canvas-a").click(position=page_pos(page, cell), modifiers=["Shift"])
    page.click("#mission")
    text = wait_status(page, "at most 12 cells")
    assert "the start, the stops and the goal" in text and "got 13" in text


def test_a_plant_id_out_of_bounds_says_which_part(page, base_url):
    """F11: plant:1:99999 follows plant:SEED[:SIZE_M]; the message says its size is too large."""
    page.goto(f"{base_url}/?{QUERY}&explored=0")
    wait_plan(page)
    page.fill("#map-id", "plant:1:99999")
    page.click("#load-map")
    text = wait_status(page, "at most 9999 m")
    assert "use plant:SEED" not in text and page.input_value("#map-id") == "plant:1"


def test_small_maps_get_a_thin_path_and_the_middle_button_places_nothing(page, base_url):
    """F12 and F13: the path line is 0.6 of a cell wide (it was at least 2 cells); the middle
    button does not place the start; explored=0 does not ask for the explored cells."""
    bodies = []
    page.on("request", lambda r: bodies.append(r.post_data_json) if r.url.endswith("/api/plan") else None)
    page.goto(f"{base_url}/?map=plant:1:2&start=1,1&goal=18,18&planner=astar&explored=0")
    data = wait_plan(page)
    assert bodies and all(b["explored"] is False for b in bodies)
    want = pp.plan(pp.plant_map(1, width_m=2, height_m=2), (1, 1), (18, 18), "astar")
    scale = page.evaluate("() => window.petropath.cellToCanvas([1, 0])[0] - window.petropath.cellToCanvas([0, 0])[0]")
    width_cells = canvas_count(page, PATH_RGB) / (want.length_m / 0.1 * scale) / scale
    assert 0.3 < width_cells < 0.8, width_cells
    start = page.evaluate("() => window.petropath.state.start")
    click_cell(page, [10, 3], button="middle")
    page.wait_for_timeout(300)
    assert page.evaluate("() => window.petropath.state.start") == start and dataset(page)["planSeq"] == data["planSeq"]
    assert page.errors == []
