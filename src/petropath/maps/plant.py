"""A seeded generator of the paper's environment: a petrochemical plant floor.

The paper's maps are 100 dm x 100 dm with 1 dm cells, equipment areas and hazardous areas
placed at random and "expanded" by a safety distance (its Fig. 5). :func:`plant_map` builds
the same from a seed: rectangular equipment (process units, pipe racks, analyser houses) and
round hazardous zones (tanks, flare and relief areas), inflated by ``safety_distance_m``, with
the start and goal corners kept free. Sizes scale with the map, so the 500 x 500 variant (the
paper's Fig. 6, start (10, 10), goal (490, 490)) looks like the small one.

The corner query (:func:`plant_query`) is always solvable *for the robot*: on the generated map
inflated by the robot's ``inflation_m`` with the map's edge as an obstacle (what
``petropath simulate`` plans on), start and goal stay free and connected; on the map itself the
corners are free too, and connected to where the robot stands (on a tiny or finely resolved map
the robot stands several cells in from them). Optional caution zones
(``caution_zones=N``) add the paper's hazardous areas that are passable but slow, as a cost layer.

Generation works on each shape's bounding box, never on the whole map per shape: a shape is
rasterised and inflated in its box (exact: the inflation of a union is the union of the
inflations), and connectivity is re-checked (a compiled flood that stops at the goal) only when
the new shape touches an obstacle already placed or the edge band. A shape that touches nothing
cannot cut the free space (an 8-connected obstacle without holes leaves its 4-connected
surroundings connected), and one final flood on the finished map verifies the guarantee.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from petropath._validate import check_number
from petropath.errors import InvalidParameter, PlacementWarning
from petropath.maps._connectivity import reachable
from petropath.maps.grid import Cell, GridMap, check_grid
from petropath.maps.limits import check_cells, check_resolution
from petropath.robot import Robot, as_robot

__all__ = ["plant_map", "plant_query", "PAPER_SIZE_M", "PAPER_RESOLUTION_M"]

PAPER_SIZE_M = 10.0  # 100 dm
PAPER_RESOLUTION_M = 0.1  # 1 dm


def plant_query(grid: GridMap) -> tuple[Cell, Cell]:
    """The corner-to-corner query of a plant map: 2 % of the side in from top-left to bottom-right.

    For 500 x 500 cells this is the paper's (10, 10) -> (490, 490); for 100 x 100, (2, 2) -> (98, 98).
    On a map from :func:`plant_map` both cells are free and connected (4-connected, so for every
    planner), whatever its size and resolution; on any other map they are just the corners.
    InvalidMap when ``grid`` is not a GridMap.
    """
    check_grid(grid)
    return _query(grid.width, grid.height)


def _query(w: int, h: int) -> tuple[Cell, Cell]:
    mx = min(w - 1, max(1, round(0.02 * w)))  # on the map even when it is one cell wide
    my = min(h - 1, max(1, round(0.02 * h)))
    return (mx, my), (max(0, min(w - 1, w - mx)), max(0, min(h - 1, h - my)))


class _Box:
    """A boolean mask placed at rows ``y0..``, columns ``x0..`` of the map."""

    __slots__ = ("y0", "x0", "mask")

    def __init__(self, y0: int, x0: int, mask: np.ndarray) -> None:
        self.y0, self.x0, self.mask = y0, x0, mask

    @property
    def rows(self) -> slice:
        return slice(self.y0, self.y0 + self.mask.shape[0])

    @property
    def cols(self) -> slice:
        return slice(self.x0, self.x0 + self.mask.shape[1])


def _disc_offsets(radius: float) -> list[tuple[int, int]]:
    """Offsets (dy, dx) within ``radius`` cells, by the EDT rule of :meth:`GridMap.inflate`."""
    r = int(math.floor(radius + 1e-9))
    return [
        (dy, dx) for dy in range(-r, r + 1) for dx in range(-r, r + 1) if math.sqrt(dy * dy + dx * dx) <= radius + 1e-9
    ]


def _dilate(box: _Box, radius: float, h: int, w: int) -> _Box:
    """Every map cell within ``radius`` cells (centre to centre) of a cell of ``box``.

    Exactly :meth:`GridMap.inflate`'s rule, computed in the box grown by the radius: OR-ed
    shifted copies for the small radii the robot needs, a local EDT for large ones.
    """
    if radius <= 0:
        return box
    r = int(math.floor(radius + 1e-9))
    y0, x0 = max(0, box.y0 - r), max(0, box.x0 - r)
    y1 = min(h, box.y0 + box.mask.shape[0] + r)
    x1 = min(w, box.x0 + box.mask.shape[1] + r)
    offsets = _disc_offsets(radius)
    if len(offsets) <= 64:
        pad = np.zeros((box.mask.shape[0] + 2 * r, box.mask.shape[1] + 2 * r), bool)
        mh, mw = box.mask.shape
        for dy, dx in offsets:
            pad[r + dy : r + dy + mh, r + dx : r + dx + mw] |= box.mask
        oy, ox = y0 - (box.y0 - r), x0 - (box.x0 - r)
        return _Box(y0, x0, pad[oy : oy + (y1 - y0), ox : ox + (x1 - x0)])
    from scipy import ndimage

    local = np.zeros((y1 - y0, x1 - x0), bool)
    local[box.y0 - y0 : box.y0 - y0 + box.mask.shape[0], box.x0 - x0 : box.x0 - x0 + box.mask.shape[1]] = box.mask
    return _Box(y0, x0, ndimage.distance_transform_edt(~local) <= radius + 1e-9)


def _rect_box(x0: float, y0: float, rw: float, rh: float, grow: float, h: int, w: int) -> _Box:
    """Cells ``x0 <= x < x0 + rw``, ``y0 <= y < y0 + rh`` grown by ``grow`` cells (exact EDT rule:
    the nearest cell of a rectangle of cells is the clamped coordinate)."""
    c0, c1 = math.ceil(x0), math.ceil(x0 + rw) - 1
    r0, r1 = math.ceil(y0), math.ceil(y0 + rh) - 1
    g = int(math.floor(grow + 1e-9)) if grow > 0 else 0
    bx0, bx1 = max(0, c0 - g), min(w - 1, c1 + g)
    by0, by1 = max(0, r0 - g), min(h - 1, r1 + g)
    xs, ys = np.arange(bx0, bx1 + 1), np.arange(by0, by1 + 1)
    dx = np.maximum(np.maximum(c0 - xs, xs - c1), 0).astype(np.float64)
    dy = np.maximum(np.maximum(r0 - ys, ys - r1), 0).astype(np.float64)
    mask = np.sqrt(dy[:, None] ** 2 + dx[None, :] ** 2) <= grow + 1e-9
    return _Box(by0, bx0, mask)


def _disc_box(cx: float, cy: float, r: float, h: int, w: int) -> _Box:
    """Cells whose centres satisfy (x - cx)^2 + (y - cy)^2 <= r^2."""
    bx0, bx1 = max(0, math.floor(cx - r)), min(w - 1, math.ceil(cx + r))
    by0, by1 = max(0, math.floor(cy - r)), min(h - 1, math.ceil(cy + r))
    xs, ys = np.arange(bx0, bx1 + 1), np.arange(by0, by1 + 1)
    return _Box(by0, bx0, (ys[:, None] - cy) ** 2 + (xs[None, :] - cx) ** 2 <= r * r)


def _touches(box: _Box, occupied: np.ndarray) -> bool:
    """True if a cell of ``box`` or one of its 8 neighbours is set in ``occupied``."""
    ring = _dilate(box, math.sqrt(2.0), *occupied.shape)
    return bool((occupied[ring.rows, ring.cols] & ring.mask).any())


def _overlaps(box: _Box, span: tuple[int, int, int, int]) -> bool:
    """True if a cell of ``box`` lies in the rectangle of cells ``(x0, y0, x1, y1)`` (inclusive)."""
    x0, y0, x1, y1 = span
    rows = slice(max(y0 - box.y0, 0), max(y1 + 1 - box.y0, 0))
    cols = slice(max(x0 - box.x0, 0), max(x1 + 1 - box.x0, 0))
    return bool(box.mask[rows, cols].any())


def _span(a: Cell, b: Cell) -> tuple[int, int, int, int]:
    """The rectangle of cells with corners ``a`` and ``b``, as ``(x0, y0, x1, y1)``."""
    return min(a[0], b[0]), min(a[1], b[1]), max(a[0], b[0]), max(a[1], b[1])


def _contains(box: _Box, cell: Cell) -> bool:
    x, y = cell
    ly, lx = y - box.y0, x - box.x0
    return 0 <= ly < box.mask.shape[0] and 0 <= lx < box.mask.shape[1] and bool(box.mask[ly, lx])


def _near(box: _Box, cell: Cell, keep: float) -> bool:
    """True if a cell of ``box`` lies within ``keep`` cells of ``cell`` (centre to centre)."""
    x, y = cell
    k = int(math.floor(keep))
    ys = np.arange(max(box.y0, y - k), min(box.y0 + box.mask.shape[0], y + k + 1))
    xs = np.arange(max(box.x0, x - k), min(box.x0 + box.mask.shape[1], x + k + 1))
    if not len(ys) or not len(xs):
        return False
    sub = box.mask[ys[0] - box.y0 : ys[-1] - box.y0 + 1, xs[0] - box.x0 : xs[-1] - box.x0 + 1]
    return bool((sub & ((ys[:, None] - y) ** 2 + (xs[None, :] - x) ** 2 <= keep * keep)).any())


def _edge_band(h: int, w: int, radius: float) -> np.ndarray:
    """Cells within ``radius`` cells of the outside of the map (``inflate(border_is_obstacle=True)``)."""
    band = np.zeros((h, w), bool)
    m = min(int(math.floor(radius + 1e-9)), h, w)
    if m > 0:
        band[:m], band[h - m :], band[:, :m], band[:, w - m :] = True, True, True, True
    return band


class _Reach:
    """Start-goal connectivity of an obstacle array that grows box by box, checked coarse to fine.

    Coarse maps mark a block blocked when any of its cells is; a path of free blocks is a path of
    free cells, so "connected" on a coarse map is exact, and only a "no" falls through to the
    next finer level (the last is the map itself). The coarse maps are refreshed per box.
    """

    def __init__(self, check: np.ndarray, start: Cell, goal: Cell) -> None:
        self.check, self.start, self.goal = check, start, goal
        h, w = check.shape
        self.factors = [f for f in (32, 8) if min(h, w) // f >= 16]
        self.coarse = [np.zeros((-(-h // f), -(-w // f)), bool) for f in self.factors]
        self.refresh(slice(0, h), slice(0, w))

    def refresh(self, rows: slice, cols: slice) -> None:
        h, w = self.check.shape
        for f, coarse in zip(self.factors, self.coarse, strict=True):
            by0, bx0 = rows.start // f, cols.start // f
            by1, bx1 = -(-rows.stop // f), -(-cols.stop // f)
            region = np.zeros(((by1 - by0) * f, (bx1 - bx0) * f), bool)
            part = self.check[by0 * f : min(by1 * f, h), bx0 * f : min(bx1 * f, w)]
            region[: part.shape[0], : part.shape[1]] = part
            coarse[by0:by1, bx0:bx1] = region.reshape(by1 - by0, f, bx1 - bx0, f).any(axis=(1, 3))

    def connected(self) -> bool:
        (sx, sy), (gx, gy) = self.start, self.goal
        for f, coarse in zip(self.factors, self.coarse, strict=True):
            if reachable(coarse, (sx // f, sy // f), (gx // f, gy // f)):
                return True
        return reachable(self.check, self.start, self.goal)


def plant_map(
    seed: int = 0,
    *,
    width_m: float = PAPER_SIZE_M,
    height_m: float = PAPER_SIZE_M,
    resolution_m: float = PAPER_RESOLUTION_M,
    n_equipment: int | None = None,
    n_hazards: int | None = None,
    safety_distance_m: float | None = None,
    max_tries: int = 200,
    robot: Robot | None = None,
    caution_zones: int = 0,
) -> GridMap:
    """Generate a plant map from ``seed``.

    Parameters
    ----------
    seed : int
        Seed of ``numpy.random.default_rng``; the same seed and arguments give the same map.
    width_m, height_m, resolution_m : float
        Floor size and cell side in metres (paper: 10 m, 10 m, 0.1 m). At most
        :func:`petropath.maps.limits.max_cells` cells (checked before anything is allocated).
    n_equipment, n_hazards : int, optional
        Number of rectangular equipment blocks and round hazardous zones (default 12 and 4;
        their sizes are fractions of the floor's side, so any size looks alike).
    safety_distance_m : float, optional
        Obstacles are inflated by this distance; default 1 % of the shorter side (0.1 m, one
        cell, on the paper's floor).
    max_tries : int
        Shapes that would bury the start or goal, or cut them apart, are redrawn; at most this
        many draws in total.
    robot : Robot, optional
        The robot the corner query must be solvable for (default ``Robot()``): on the returned
        map inflated by ``robot.inflation_m`` with the edge as an obstacle, the query's start and
        goal, each moved to the nearest cell clear of the edge band when the band covers it (a
        1-cell diagonal step for the default robot on the paper's map: the goal (98, 98) is
        0.2 m from the edge), are free and connected (4-connected, i.e. 8-connected without
        corner cuts), and no obstacle comes nearer to them than the keep-out distance.
    caution_zones : int
        Number of caution zones (hazardous areas that are passable but slow): discs and
        rectangles where the cost multiplier (:attr:`GridMap.cost`) is 2 to 4. Drawn from their
        own random stream, so the obstacles are the same with or without them. Default 0 (no
        cost layer).

    Returns
    -------
    GridMap
        With ``name`` ``plant-<seed>``; :func:`plant_query` gives its start and goal.

    Raises
    ------
    InvalidParameter
        For bad arguments, or a robot too large to stand at the query's corners.
    InvalidMap
        When the map would exceed the cell limit.
    """
    seed = check_number("seed", seed, lo=0, integer=True)
    for name, v in (("width_m", width_m), ("height_m", height_m), ("resolution_m", resolution_m)):
        check_number(name, v, lo=0, lo_open=True, hi=1e15)
    check_resolution(resolution_m, InvalidParameter)  # before anything is drawn (0.1 mm ran for minutes)
    w = int(round(width_m / resolution_m))
    h = int(round(height_m / resolution_m))
    if w < 10 or h < 10:
        raise InvalidParameter(f"a plant map needs at least 10 x 10 cells, got {w} x {h} (width_m/resolution_m)")
    check_cells(h, w, "plant map")
    # at most max_tries shapes are ever drawn, but the list of shapes was allocated whole: 10^9 took 16 GB
    n_eq = check_number("n_equipment", 12 if n_equipment is None else n_equipment, lo=0, hi=10_000, integer=True)
    n_hz = check_number("n_hazards", 4 if n_hazards is None else n_hazards, lo=0, hi=10_000, integer=True)
    n_zones = check_number("caution_zones", caution_zones, lo=0, hi=10_000, integer=True)
    max_tries = check_number("max_tries", max_tries, lo=0, integer=True)
    safety = (
        0.01 * min(width_m, height_m)
        if safety_distance_m is None
        else check_number("safety_distance_m", safety_distance_m, lo=0, hi=1e6)
    )
    robot = as_robot(robot)
    corners = _query(w, h)
    start, goal = corners
    safety_cells = safety / resolution_m
    robot_cells = robot.inflation_m / resolution_m
    edge = _edge_band(h, w, robot_cells)
    # where the robot stands for the query: the nearest cell clear of the edge band (the band
    # is axis-aligned, so clamping finds it; simulate snaps a blocked start or goal the same way)
    m = int(math.floor(robot_cells + 1e-9))
    start = (max(start[0], m), max(start[1], m))
    goal = (min(goal[0], w - 1 - m), min(goal[1], h - 1 - m))
    if (
        not (0 <= start[0] < w and 0 <= start[1] < h and 0 <= goal[0] < w and 0 <= goal[1] < h)
        or edge[start[1], start[0]]
        or edge[goal[1], goal[0]]
        or start[0] >= goal[0]
        or start[1] >= goal[1]
    ):  # a band wider than the map clamps the query off it (an IndexError before)
        raise InvalidParameter(
            f"the robot (inflation {robot.inflation_m:g} m) is too large for a {w} x {h} map at "
            f"{resolution_m:g} m per cell: no cell near the query's corners is clear of the edge"
        )

    # plant_query gives the corners themselves: kept free, with a free rectangle of cells to where
    # the robot stands (a 10 x 10 map at 5 cm moved the robot 3 cells in, and a shape buried the corner)
    clear = (_span(corners[0], start), _span(corners[1], goal))
    blocked, placed = _draw_obstacles(
        np.random.default_rng(seed), h, w, n_eq, n_hz, safety_cells, robot_cells, edge, start, goal, max_tries, clear
    )
    if placed < n_eq + n_hz:
        warnings.warn(
            f"plant map {seed}: placed {placed} of the {n_eq + n_hz} shapes asked for (n_equipment "
            f"{n_eq}, n_hazards {n_hz}) within max_tries={max_tries} draws; the others would have "
            "buried or cut off the start or goal (raise max_tries, or ask for fewer or a larger map)",
            PlacementWarning,
            stacklevel=2,
        )
    cost = _caution_cost(np.random.default_rng([seed, 1]), h, w, n_zones) if n_zones else None
    return GridMap(blocked, resolution_m=resolution_m, name=f"plant-{seed}", cost=cost)


def _draw_obstacles(
    rng: np.random.Generator,
    h: int,
    w: int,
    n_eq: int,
    n_hz: int,
    safety_cells: float,
    robot_cells: float,
    edge: np.ndarray,
    start: Cell,
    goal: Cell,
    max_tries: int,
    clear: tuple[tuple[int, int, int, int], ...] = (),
    always_check: bool = False,
) -> tuple[np.ndarray, int]:
    """The obstacle array (shapes inflated by the safety distance) and how many shapes it holds;
    see the module docstring.

    ``check`` is the map as the robot sees it (obstacles inflated by the robot, plus the edge
    band); a shape is kept when start and goal stay connected in it, and when it leaves the
    rectangles ``clear`` (``(x0, y0, x1, y1)``, from each query corner to the cell the robot
    stands on) free: so the corners are free and connected on the map itself too.
    """
    rng_state = rng.bit_generator.state
    side = min(w, h)
    # keep-out discs: no shape may come closer than this to the start or goal (in cells)
    keep = 0.04 * side + safety_cells
    blocked = np.zeros((h, w), bool)
    check = edge.copy()
    reach = _Reach(check, start, goal)
    shapes = ["rect"] * n_eq + ["disc"] * n_hz
    tries = 0
    placed = 0
    for kind in shapes:
        while tries < max_tries:
            tries += 1
            if kind == "rect":
                if rng.random() < 0.25:  # pipe rack: long and thin
                    long_, thin = rng.uniform(0.25, 0.45) * side, rng.uniform(0.02, 0.04) * side
                    rw, rh = (long_, thin) if rng.random() < 0.5 else (thin, long_)
                else:
                    rw, rh = rng.uniform(0.06, 0.16, size=2) * side
                x0, y0 = rng.uniform(0, w - rw), rng.uniform(0, h - rh)
                raw = _rect_box(x0, y0, rw, rh, 0.0, h, w)
                if not raw.mask.any() or _near(raw, start, keep) or _near(raw, goal, keep):
                    continue
                shape = _rect_box(x0, y0, rw, rh, safety_cells, h, w)
            else:
                r = rng.uniform(0.04, 0.09) * side
                cx, cy = rng.uniform(r, w - r), rng.uniform(r, h - r)
                raw = _disc_box(cx, cy, r, h, w)
                if not raw.mask.any() or _near(raw, start, keep) or _near(raw, goal, keep):
                    continue
                # the safety inflation of a disc of cell centres: the disc of radius r + safety
                shape = _disc_box(cx, cy, r + safety_cells, h, w) if safety_cells > 0 else raw
            if any(_overlaps(shape, span) for span in clear):
                continue
            seen = _dilate(shape, robot_cells, h, w)
            if _contains(seen, start) or _contains(seen, goal):
                continue
            if always_check or _touches(seen, check):
                before = check[seen.rows, seen.cols].copy()
                check[seen.rows, seen.cols] |= seen.mask
                reach.refresh(seen.rows, seen.cols)
                if not reach.connected():
                    check[seen.rows, seen.cols] = before
                    reach.refresh(seen.rows, seen.cols)
                    continue
            else:
                check[seen.rows, seen.cols] |= seen.mask
                reach.refresh(seen.rows, seen.cols)
            blocked[shape.rows, shape.cols] |= shape.mask
            placed += 1
            break
    if not always_check and not reach.connected():  # pragma: no cover - the topology argument
        rng.bit_generator.state = rng_state
        return _draw_obstacles(
            rng, h, w, n_eq, n_hz, safety_cells, robot_cells, edge, start, goal, max_tries, clear, always_check=True
        )
    return blocked, placed


def _caution_cost(rng: np.random.Generator, h: int, w: int, n: int) -> np.ndarray:
    """Cost multipliers 2..4 (step 0.25) in ``n`` discs and rectangles; 1 elsewhere."""
    side = min(w, h)
    cost = np.ones((h, w))
    for _ in range(n):
        m = 2.0 + 0.25 * int(rng.integers(0, 9))
        if rng.random() < 0.5:
            r = rng.uniform(0.05, 0.12) * side
            zone = _disc_box(rng.uniform(0, w), rng.uniform(0, h), r, h, w)
        else:
            rw, rh = rng.uniform(0.08, 0.25, size=2) * side
            zone = _rect_box(rng.uniform(0, w - rw), rng.uniform(0, h - rh), rw, rh, 0.0, h, w)
        region = cost[zone.rows, zone.cols]
        region[zone.mask] = np.maximum(region[zone.mask], m)
    return cost
