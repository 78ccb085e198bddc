"""Independent test oracles, path checks and the one random-map strategy, shared by the test files.

Everything here is written in plain Python (heapq, deque) without touching petropath's kernels,
so it can judge them: a 4-connected BFS, an 8-connected Dijkstra (Moving AI rules: no corner
cutting), a Dijkstra over (cell, heading) states for the corner constraint, and the Moving AI
query sample every exact planner is checked on. Test files import from here, never from each other.
"""

from __future__ import annotations

import heapq
import math
import time
from collections import deque
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

import petropath as pp
from petropath.geometry import path_is_free

SQRT2 = math.sqrt(2.0)
DATA_DIR = Path(__file__).parent / "data" / "movingai"
MOVINGAI_MAPS = sorted(p.name for p in DATA_DIR.glob("*.map"))
#: hypothesis settings of the property tests
PROPS = settings(deadline=None, max_examples=200, suppress_health_check=[HealthCheck.too_slow])
# (dx, dy) in image coordinates (y down), counter-clockwise in the world frame (y up) from east:
# index i is the world heading 45 * i degrees (0 east, 2 north = dy -1, 4 west, 6 south).
WORLD_DIRS = [(1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1), (0, 1), (1, 1)]

assert MOVINGAI_MAPS, f"no Moving AI maps found in {DATA_DIR}"


# ---------------------------------------------------------------- small maps
def grid_from(art: str) -> pp.GridMap:
    """A map from ASCII art: '.' free, '#' blocked; rows top to bottom."""
    rows = [r.strip() for r in art.strip().splitlines()]
    return pp.GridMap(np.array([[c == "#" for c in r] for r in rows], bool))


@st.composite
def random_query(draw, min_side: int = 2, max_side: int = 16, min_height: int | None = None, max_density: float = 0.5):
    """``(GridMap, start, goal)``: a random map (seeded density in [0, max_density]) and two
    random free cells (possibly equal, possibly disconnected). The one random-map strategy."""
    h = draw(st.integers(min_side if min_height is None else min_height, max_side))
    w = draw(st.integers(min_side, max_side))
    density = draw(st.floats(0.0, max_density))
    seed = draw(st.integers(0, 2**32 - 1))
    blocked = np.random.default_rng(seed).random((h, w)) < density
    free = np.argwhere(~blocked)
    if len(free) == 0:
        blocked[0, 0] = False
        free = np.argwhere(~blocked)
    i = draw(st.integers(0, len(free) - 1))
    j = draw(st.integers(0, len(free) - 1))
    return pp.GridMap(blocked), (int(free[i][1]), int(free[i][0])), (int(free[j][1]), int(free[j][0]))


# ---------------------------------------------------------------- oracles
def random_boxes(rng: np.random.Generator, h: int, w: int, n: int) -> np.ndarray:
    """An ``(h, w)`` obstacle array of ``n`` random rectangles, 2-8 cells a side (rooms for the
    simulation properties)."""
    blocked = np.zeros((h, w), bool)
    for _ in range(n):
        x0, y0 = rng.integers(0, w - 3), rng.integers(0, h - 3)
        blocked[y0 : y0 + rng.integers(2, 9), x0 : x0 + rng.integers(2, 9)] = True
    return blocked


def simulate_in_room(grid, robot, rng, n_temp: int, seed: int, *, time_limit_s: float, heading=None, farthest=False):
    """One seeded simulation run in a room (the simulation properties and
    ``benchmarks/simulate_invariants.py``): a start among the free cells of the map inflated for
    the robot plus 0.1 m, a goal among them too (``farthest``: the farthest one, a long way to
    drive), ``n_temp`` temporary obstacles across the route, a sensor range covering every DWA
    roll-out. Returns ``(result, scenario, dwa)``, or None when the room has no two free cells or
    no path for this robot."""
    from petropath.local import DWAParams, SimParams, place_temporary_obstacles, simulate

    free = np.argwhere(~grid.inflate(robot.inflation_m + 0.1, border_is_obstacle=True).blocked)
    if len(free) < 2:
        return None
    a = free[rng.integers(len(free))]
    b = free[np.argmax(np.hypot(*(free - a).T))] if farthest else free[rng.integers(len(free))]
    start, goal = (int(a[1]), int(a[0])), (int(b[1]), int(b[0]))
    try:
        sc = place_temporary_obstacles(grid, start, goal, n_temp, seed=seed, robot=robot, keep_out_m=0.5)
    except pp.InvalidParameter:  # no path for this robot at all
        return None
    dwa = DWAParams()
    reach = robot.max_speed_mps * dwa.horizon_s + robot.radius_m + dwa.safety_margin_m
    params = SimParams(time_limit_s=time_limit_s, sensor_range_m=reach + 0.2, start_theta_rad=heading)
    r = simulate(sc.known_map, start, goal, true_map=sc.true_map, robot=robot, dwa=dwa, params=params)
    return r, sc, dwa


def bfs_distance(blocked: np.ndarray, start, goal) -> int | None:
    """4-connected BFS distance in moves, or None if unreachable."""
    h, w = blocked.shape
    dist = {tuple(start): 0}
    q = deque([tuple(start)])
    while q:
        x, y = q.popleft()
        if (x, y) == tuple(goal):
            return dist[(x, y)]
        for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            nx, ny = x + dx, y + dy
            if 0 <= nx < w and 0 <= ny < h and not blocked[ny][nx] and (nx, ny) not in dist:
                dist[(nx, ny)] = dist[(x, y)] + 1
                q.append((nx, ny))
    return None


def dijkstra_from(blocked: np.ndarray, src, connectivity: int = 8) -> dict:
    """Plain Dijkstra from ``src`` to every reachable cell: ``{(x, y): cost}`` (1 / sqrt 2 moves,
    no corner cutting)."""
    h, w = blocked.shape
    moves = [(1, 0), (-1, 0), (0, 1), (0, -1)]
    if connectivity == 8:
        moves += [(1, 1), (1, -1), (-1, 1), (-1, -1)]
    src = tuple(src)
    dist = {src: 0.0}
    heap = [(0.0, src)]
    while heap:
        d, (x, y) = heapq.heappop(heap)
        if d > dist[(x, y)]:
            continue
        for dx, dy in moves:
            nx, ny = x + dx, y + dy
            if not (0 <= nx < w and 0 <= ny < h) or blocked[ny][nx]:
                continue
            if dx and dy and (blocked[y][nx] or blocked[ny][x]):
                continue
            nd = d + (SQRT2 if dx and dy else 1.0)
            if nd < dist.get((nx, ny), math.inf):
                dist[(nx, ny)] = nd
                heapq.heappush(heap, (nd, (nx, ny)))
    return dist


def dijkstra_8(blocked: np.ndarray, start, goal) -> float:
    """8-connected shortest path cost (1 / sqrt 2, no corner cutting); inf if unreachable."""
    return dijkstra_from(blocked, start, 8).get(tuple(goal), math.inf)


def reference_cost(
    blocked: np.ndarray,
    start: tuple[int, int],
    goal: tuple[int, int],
    max_turn_deg: int,
    turn_penalty: float,
    start_heading_deg: int | None = None,
) -> float:
    """Shortest heading-constrained cost by Dijkstra over (cell, heading); inf if none.

    The product graph of (cell, heading) states: 8 directions, no corner cutting, costs 1 and
    sqrt(2), a heading change measured as the circular difference of direction indices in
    45-degree units, any heading at the start unless one is given, any heading at the goal.
    """
    h, w = blocked.shape
    max_turn = max_turn_deg // 45

    def free(x: int, y: int) -> bool:
        return 0 <= x < w and 0 <= y < h and not blocked[y, x]

    START = -1  # the start state before any move: heading free (or the given one)
    first = -1 if start_heading_deg is None else (start_heading_deg // 45) % 8
    dist: dict[tuple[int, int, int], float] = {(start[0], start[1], START): 0.0}
    heap: list[tuple[float, int, int, int]] = [(0.0, start[0], start[1], START)]
    done: set[tuple[int, int, int]] = set()
    while heap:
        g, x, y, hd = heapq.heappop(heap)
        if (x, y, hd) in done:
            continue
        done.add((x, y, hd))
        if (x, y) == goal:
            return g
        cur = first if hd == START else hd
        for d, (dx, dy) in enumerate(WORLD_DIRS):
            turn = 0
            if cur >= 0:
                diff = abs(d - cur) % 8
                turn = min(diff, 8 - diff)
                if turn > max_turn:
                    continue
            nx, ny = x + dx, y + dy
            if not free(nx, ny):
                continue
            if dx and dy and (not free(x + dx, y) or not free(x, y + dy)):
                continue  # no corner cutting
            ng = g + (SQRT2 if dx and dy else 1.0) + turn_penalty * turn
            key = (nx, ny, d)
            if ng < dist.get(key, math.inf) - 1e-12:
                dist[key] = ng
                heapq.heappush(heap, (ng, nx, ny, d))
    return math.inf


# ---------------------------------------------------------------- path checks
def optimal_tol(optimal: float) -> float:
    """Tolerance for comparing with a .scen optimal_length: 1e-3 absolute or 1e-5 relative."""
    return max(1e-3, 1e-5 * abs(optimal))


def rest_to_rest(L: float, vmax: float, a: float, d: float) -> float:
    """Closed form: fastest rest-to-rest time (s) over a straight line of length ``L`` (m) with top
    speed ``vmax``, acceleration ``a`` and braking ``d``: a trapezoid, or a triangle when short."""
    s_acc, s_dec = vmax**2 / (2 * a), vmax**2 / (2 * d)
    if s_acc + s_dec <= L:
        return vmax / a + vmax / d + (L - s_acc - s_dec) / vmax
    vp = math.sqrt(2 * a * d * L / (a + d))
    return vp / a + vp / d


def polyline_length(path: np.ndarray) -> float:
    """Independent Euclidean length of a polyline (plain Python)."""
    pts = [tuple(map(float, v)) for v in np.asarray(path).reshape(-1, 2)]
    return sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(pts[:-1], pts[1:], strict=True))


def check_grid_path(blocked: np.ndarray, path: np.ndarray, start, goal, *, connectivity: int = 8) -> None:
    """Assert a 1-step grid path is valid: endpoints, neighbours, free cells, no corner cutting."""
    blocked = np.asarray(blocked, bool)
    p = np.asarray(path)
    assert p.ndim == 2 and p.shape[1] == 2 and len(p) >= 1, f"bad path shape {p.shape}"
    assert tuple(p[0]) == tuple(start), f"path starts at {tuple(p[0])}, not {tuple(start)}"
    assert tuple(p[-1]) == tuple(goal), f"path ends at {tuple(p[-1])}, not {tuple(goal)}"
    h, w = blocked.shape
    for x, y in p:
        assert 0 <= x < w and 0 <= y < h, f"cell {(x, y)} off the map"
        assert not blocked[y, x], f"cell {(x, y)} is blocked"
    d = np.diff(p, axis=0)
    if len(d):
        cheb = np.abs(d).max(axis=1)
        assert (cheb == 1).all(), f"consecutive vertices not 8-neighbours at {np.flatnonzero(cheb != 1)[:5]}"
        if connectivity == 4:
            assert (np.abs(d).sum(axis=1) == 1).all(), "4-connected path takes a diagonal move"
    for (x0, y0), (dx, dy) in zip(p[:-1], d, strict=True):
        if dx != 0 and dy != 0:
            assert not blocked[y0, x0 + dx], f"diagonal {(x0, y0)}->{(x0 + dx, y0 + dy)} cuts a corner"
            assert not blocked[y0 + dy, x0], f"diagonal {(x0, y0)}->{(x0 + dx, y0 + dy)} cuts a corner"
    assert path_is_free(blocked, p), "path_is_free rejects the path"


# ---------------------------------------------------------------- the Moving AI query sample
def _n_lines(name: str) -> int:
    text = (DATA_DIR / f"{name}.scen").read_text()
    return sum(1 for line in text.splitlines()[1:] if line.strip())


def _sample(n: int, spread: int = 9) -> list[int]:
    """The first line, an even spread, and the last three (the longest bucket)."""
    idx = set(np.linspace(0, n - 1, spread).round().astype(int).tolist())
    idx |= {0, n - 3, n - 2, n - 1}
    return sorted(i for i in idx if 0 <= i < n)


#: (map file name, scenario line index) pairs every exact planner is checked on
MOVINGAI_QUERIES = [(name, i) for name in MOVINGAI_MAPS for i in _sample(_n_lines(name))]
MOVINGAI_IDS = [f"{name.removesuffix('.map')}#{i}" for name, i in MOVINGAI_QUERIES]


def finished_job(client, job_id: str, polls: int = 600) -> dict:
    """Poll the service's ``/api/jobs/{job_id}`` every 0.1 s until it is done or failed (or
    ``polls`` run out); the last answer."""
    for _ in range(polls):
        job = client.get(f"/api/jobs/{job_id}").json()
        if job["state"] in ("done", "failed"):
            break
        time.sleep(0.1)
    return job
