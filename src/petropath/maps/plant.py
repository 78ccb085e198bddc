"""A seeded generator of the paper's environment: a petrochemical plant floor.

The paper's maps are 100 dm x 100 dm with 1 dm cells, equipment areas and hazardous areas
placed at random and "expanded" by a safety distance (its Fig. 5). :func:`plant_map` builds
the same from a seed: rectangular equipment (process units, pipe racks, analyser houses) and
round hazardous zones (tanks, flare and relief areas), inflated by ``safety_distance_m``, with
the start and goal corners kept free and always connected. Sizes scale with the map, so the
500 x 500 variant (the paper's Fig. 6, start (10, 10), goal (490, 490)) looks like the small one.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from petropath._validate import check_number
from petropath.errors import InvalidParameter
from petropath.maps.grid import Cell, GridMap
from petropath.maps.limits import check_cells

__all__ = ["plant_map", "plant_query", "PAPER_SIZE_M", "PAPER_RESOLUTION_M"]

PAPER_SIZE_M = 10.0  # 100 dm
PAPER_RESOLUTION_M = 0.1  # 1 dm


def plant_query(grid: GridMap) -> tuple[Cell, Cell]:
    """The corner-to-corner query of a plant map: 2 % of the side in from top-left to bottom-right.

    For 500 x 500 cells this is the paper's (10, 10) -> (490, 490); for 100 x 100, (2, 2) -> (98, 98).
    """
    mx = max(1, round(0.02 * grid.width))
    my = max(1, round(0.02 * grid.height))
    return (mx, my), (min(grid.width - 1, grid.width - mx), min(grid.height - 1, grid.height - my))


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
) -> GridMap:
    """Generate a plant map from ``seed``.

    Parameters
    ----------
    seed : int
        Seed of ``numpy.random.default_rng``; the same seed and arguments give the same map.
    width_m, height_m, resolution_m : float
        Floor size and cell side in metres (paper: 10 m, 10 m, 0.1 m).
    n_equipment, n_hazards : int, optional
        Number of rectangular equipment blocks and round hazardous zones (default 12 and 4;
        their sizes are fractions of the floor's side, so any size looks alike).
    safety_distance_m : float, optional
        Obstacles are inflated by this distance (EDT); default 1 % of the shorter side (0.1 m,
        one cell, on the paper's floor).
    max_tries : int
        Shapes that would bury the start or goal, or cut them apart, are redrawn up to this many times.

    Returns
    -------
    GridMap
        With ``name`` ``plant-<seed>``; :func:`plant_query` gives its start and goal.
    """
    seed = check_number("seed", seed, lo=0, integer=True)
    for name, v in (("width_m", width_m), ("height_m", height_m), ("resolution_m", resolution_m)):
        check_number(name, v, lo=0, lo_open=True)
    w = int(round(width_m / resolution_m))
    h = int(round(height_m / resolution_m))
    if w < 10 or h < 10:
        raise InvalidParameter(f"a plant map needs at least 10 x 10 cells, got {w} x {h} (width_m/resolution_m)")
    check_cells(h, w, "plant map")
    n_eq = check_number("n_equipment", 12 if n_equipment is None else n_equipment, lo=0, integer=True)
    n_hz = check_number("n_hazards", 4 if n_hazards is None else n_hazards, lo=0, integer=True)
    safety = (
        0.01 * min(width_m, height_m)
        if safety_distance_m is None
        else check_number("safety_distance_m", safety_distance_m, lo=0)
    )
    rng = np.random.default_rng(seed)
    base = GridMap(np.zeros((h, w), bool), resolution_m=resolution_m)
    start, goal = plant_query(base)
    yy, xx = np.mgrid[0:h, 0:w]
    side = min(w, h)
    # keep-out discs: no shape may come closer than this to the start or goal (in cells)
    keep = 0.04 * side + safety / resolution_m

    def near_endpoint(mask: np.ndarray) -> bool:
        for sx, sy in (start, goal):
            d2 = (xx - sx) ** 2 + (yy - sy) ** 2
            if mask[d2 <= keep * keep].any():
                return True
        return False

    blocked = np.zeros((h, w), bool)
    shapes = [("rect", i) for i in range(n_eq)] + [("disc", i) for i in range(n_hz)]
    tries = 0
    for kind, _ in shapes:
        while tries < max_tries:
            tries += 1
            if kind == "rect":
                if rng.random() < 0.25:  # pipe rack: long and thin
                    long_, thin = rng.uniform(0.25, 0.45) * side, rng.uniform(0.02, 0.04) * side
                    rw, rh = (long_, thin) if rng.random() < 0.5 else (thin, long_)
                else:
                    rw, rh = rng.uniform(0.06, 0.16, size=2) * side
                x0, y0 = rng.uniform(0, w - rw), rng.uniform(0, h - rh)
                mask = (xx >= x0) & (xx < x0 + rw) & (yy >= y0) & (yy < y0 + rh)
            else:
                r = rng.uniform(0.04, 0.09) * side
                cx, cy = rng.uniform(r, w - r), rng.uniform(r, h - r)
                mask = (xx - cx) ** 2 + (yy - cy) ** 2 <= r * r
            if near_endpoint(mask):
                continue
            trial = GridMap(blocked | mask, resolution_m=resolution_m).inflate(safety).blocked
            labels, _ = ndimage.label(~trial)  # 4-connectivity: the same reachability as 8 without corner cuts
            if labels[start[1], start[0]] == 0 or labels[start[1], start[0]] != labels[goal[1], goal[0]]:
                continue
            blocked |= mask
            break
    grid = GridMap(blocked, resolution_m=resolution_m, name=f"plant-{seed}").inflate(safety)
    return grid
