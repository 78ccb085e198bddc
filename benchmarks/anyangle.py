"""The ``any_angle`` planner against A*, Lazy Theta* and extremitypathfinder; prints Markdown tables.

Run on demand (not part of the test suite)::

    .venv/bin/python benchmarks/anyangle.py                          # plant maps + every Moving AI map
    .venv/bin/python benchmarks/anyangle.py --plants 5 --queries 20 --repeat 3 --maps arena Berlin_0_256

Maps: ``petropath.plant_map(seed, width_m=50, height_m=50)`` for seeds 1..``--plants`` (500 x 500
cells, query ``petropath.plant_query``) and the Moving AI maps in ``tests/data/movingai`` with
``--queries`` scenario lines each (the longest plus a ``--seed``-ed sample of the rest).

Per map: the any_angle preprocessing (its corner visibility graph, built on a fresh copy of the
map and cached on it) and extremitypathfinder's set-up (polygon tracing, ``store`` and
``prepare``) are timed once and reported apart from the queries. A query's time is the best of
``--repeat`` runs of the planner's public call (``PlanResult.time_s`` for petropath; wall clock
of ``find_shortest_path`` for extremitypathfinder), after a warm-up. Lengths are in cells:
any_angle against the 8-connected optimum (A*) and against Lazy Theta*; ``> theta`` counts the
queries where any_angle is longer than Theta* (by more than 1e-9 cells).

extremitypathfinder solves the continuous problem (paths may touch obstacles and run along
their edges between cell corners), so its lengths are a lower bound of ours, not a peer's;
its time per query and set-up are the anchor. Its set-up grows fast with the number of
obstacle vertices: maps with more than ``--epf-max-vertices`` are skipped with a note.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from collections import defaultdict
from pathlib import Path

import numpy as np
from scipy import ndimage

import petropath as pp
from petropath.anyangle import corner_graph
from petropath.maps.formats import read_movingai_map

ROOT = Path(__file__).resolve().parents[1]
MOVINGAI = ROOT / "tests" / "data" / "movingai"


# ---------------------------------------------------------------- queries
def plant_cases(n: int):
    for seed in range(1, n + 1):
        grid = pp.plant_map(seed, width_m=50, height_m=50)
        yield f"plant{seed}", grid, [pp.plant_query(grid)]


def random_cases(sides: list[int], n_queries: int, seed: int, density: float = 0.25):
    """Small seeded random maps, one per side, with ``n_queries`` random free start/goal pairs:
    where the exact stage runs (regions up to ``exact_cells`` free cells) and what it costs."""
    rng = np.random.default_rng(seed)
    for side in sides:
        blocked = rng.random((side, side)) < density
        free = np.argwhere(~blocked)[:, ::-1]
        pairs = [tuple(map(tuple, free[rng.choice(len(free), 2, replace=False)])) for _ in range(n_queries)]
        yield f"random{side}-{density:g} (seed {seed})", pp.GridMap(blocked), [
            ((int(a[0]), int(a[1])), (int(b[0]), int(b[1]))) for a, b in pairs
        ]


def movingai_cases(names: list[str], n_queries: int, seed: int):
    rng = np.random.default_rng(seed)
    for name in names:
        grid = read_movingai_map(MOVINGAI / f"{name}.map")
        scen = pp.read_movingai_scen(MOVINGAI / f"{name}.map.scen")
        order = sorted(range(len(scen)), key=lambda i: -scen[i].optimal_length)
        pick = order[:1] + sorted(rng.choice(order[1:], size=min(n_queries - 1, len(order) - 1), replace=False))
        yield name, grid, [(scen[i].start, scen[i].goal) for i in pick]


# ---------------------------------------------------------------- extremitypathfinder
def free_space_polygons(blocked: np.ndarray, keep: tuple[int, int]):
    """Boundary (counter-clockwise) and holes (clockwise) of the free region containing ``keep``.

    The free region is the 4-connected component of free cells containing ``keep`` (other free
    cells are filled). Its outline is traced along cell edges in extremitypathfinder's frame,
    where cell ``(x, y)`` is the unit square ``[x, x + 1] x [y, y + 1]``; collinear vertices are
    dropped.
    """
    labels, _ = ndimage.label(~blocked)
    free = labels == labels[keep[1], keep[0]]
    h, w = free.shape
    pad = np.pad(free, 1)
    nxt: dict[tuple[int, int], list[tuple[int, int]]] = defaultdict(list)
    # directed edges with the free cell on the left (y grows downwards in the grid, so in the
    # frame x right / y down "left of the direction" means the usual orientation flipped)
    ys, xs = np.nonzero(free)
    for x, y in zip(xs.tolist(), ys.tolist(), strict=True):
        px, py = x + 1, y + 1
        if not pad[py - 1, px]:  # top edge, walk from (x + 1, y) to (x, y)
            nxt[(x + 1, y)].append((x, y))
        if not pad[py + 1, px]:  # bottom edge, (x, y + 1) -> (x + 1, y + 1)
            nxt[(x, y + 1)].append((x + 1, y + 1))
        if not pad[py, px - 1]:  # left edge, (x, y) -> (x, y + 1)
            nxt[(x, y)].append((x, y + 1))
        if not pad[py, px + 1]:  # right edge, (x + 1, y + 1) -> (x + 1, y)
            nxt[(x + 1, y + 1)].append((x + 1, y))
    loops = []
    while nxt:
        v0 = next(iter(nxt))
        loop = [v0]
        prev = None
        v = v0
        while True:
            outs = nxt[v]
            if len(outs) == 1 or prev is None:
                u = outs.pop(0)
            else:  # a pinch vertex: keep turning the same way so loops never cross
                dx, dy = v[0] - prev[0], v[1] - prev[1]
                u = min(outs, key=lambda o: ((dy * (o[0] - v[0]) - dx * (o[1] - v[1])) > 0, o))
                outs.remove(u)
            if not outs:
                del nxt[v]
            prev, v = v, u
            if v == v0:
                break
            loop.append(v)
        loops.append(_simplify(loop))
    area = [_area(lp) for lp in loops]
    outer = int(np.argmax(np.abs(area)))
    boundary = loops[outer]
    if _area(boundary) < 0:
        boundary = boundary[::-1]
    holes = [lp if _area(lp) < 0 else lp[::-1] for i, lp in enumerate(loops) if i != outer]
    return boundary, holes


def _simplify(loop):
    out = []
    n = len(loop)
    for i in range(n):
        a, b, c = loop[i - 1], loop[i], loop[(i + 1) % n]
        if (b[0] - a[0]) * (c[1] - b[1]) != (b[1] - a[1]) * (c[0] - b[0]):
            out.append(b)
    return out


def _area(loop) -> float:
    x = np.array([p[0] for p in loop], float)
    y = np.array([p[1] for p in loop], float)
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def epf_setup(grid: pp.GridMap, queries, max_vertices: int):
    try:
        from extremitypathfinder import PolygonEnvironment
    except ImportError:
        return None, "not installed (pip install -e '.[bench]')", math.nan
    t0 = time.perf_counter()
    boundary, holes = free_space_polygons(grid.blocked, queries[0][0])
    n_vertices = len(boundary) + sum(len(h) for h in holes)
    if n_vertices > max_vertices:
        return None, f"skipped: {n_vertices} polygon vertices > --epf-max-vertices", math.nan
    env = PolygonEnvironment()
    env.store(boundary, holes, validate=False)
    env.prepare()
    return env, f"{n_vertices} polygon vertices", time.perf_counter() - t0


def epf_query(env, s, g) -> tuple[float, tuple[float, list]]:
    t0 = time.perf_counter()
    path, length = env.find_shortest_path((s[0] + 0.5, s[1] + 0.5), (g[0] + 0.5, g[1] + 0.5), verify=False)
    return time.perf_counter() - t0, (math.inf if length is None else float(length), path)


def epf_path_valid(blocked: np.ndarray, path) -> bool:
    """True unless a point of the path (sampled every 0.05 cells) lies strictly inside a blocked cell."""
    h, w = blocked.shape
    for a, b in zip(path[:-1], path[1:], strict=True):
        n = max(2, int(math.dist(a, b) / 0.05) + 1)
        for u in np.linspace(0.0, 1.0, n):
            x = a[0] + u * (b[0] - a[0])
            y = a[1] + u * (b[1] - a[1])
            cx, cy = math.floor(x), math.floor(y)
            inside = min(x - cx, cx + 1 - x, y - cy, cy + 1 - y) > 1e-6
            if inside and (not (0 <= cx < w and 0 <= cy < h) or blocked[cy, cx]):
                return False
    return True


# ---------------------------------------------------------------- the run
def best_time(repeat: int, fn, *args):
    best = math.inf
    out = None
    for _ in range(repeat):
        out = fn(*args)
        best = min(best, out[0])
    return best, out[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--plants", type=int, default=5, help="plant maps, seeds 1..N (500 x 500)")
    ap.add_argument("--maps", nargs="*", default=sorted(p.stem for p in MOVINGAI.glob("*.map")))
    ap.add_argument("--queries", type=int, default=20, help="scenario lines per Moving AI map")
    ap.add_argument("--repeat", type=int, default=3, help="runs per query; the best counts")
    ap.add_argument("--seed", type=int, default=0, help="seed of the scenario sample")
    ap.add_argument("--epf-max-vertices", type=int, default=20000)
    ap.add_argument("--no-epf", action="store_true", help="skip extremitypathfinder")
    ap.add_argument("--random-sides", type=int, nargs="*", default=[16, 24, 32, 48, 64],
                    help="sides of small random maps (25 %% blocked, --queries random queries each)")
    args = ap.parse_args()

    warm = pp.plant_map(0)
    for planner in ("any_angle", "astar", "theta_star"):
        pp.plan(warm, *pp.plant_query(warm), planner)

    cases = (
        list(plant_cases(args.plants))
        + list(movingai_cases(args.maps, args.queries, args.seed))
        + list(random_cases(args.random_sides, args.queries, args.seed))
    )
    rows = []
    for name, grid, queries in cases:
        t0 = time.perf_counter()
        graph = corner_graph(grid)
        pre_s = time.perf_counter() - t0
        env, epf_note, epf_setup_s = (None, "--no-epf", math.nan)
        if not args.no_epf:
            env, epf_note, epf_setup_s = epf_setup(grid, queries, args.epf_max_vertices)
        t = defaultdict(list)
        L = defaultdict(list)
        epf_invalid = 0
        for s, g in queries:
            for planner in ("any_angle", "astar", "theta_star"):
                dt, (length, proven) = best_time(args.repeat, _pp, grid, s, g, planner)
                t[planner].append(dt)
                L[planner].append(length)
                if planner == "any_angle":
                    t["proven"].append(bool(proven))
            if env is not None:
                dt, (length, epath) = best_time(args.repeat, epf_query, env, s, g)
                t["epf"].append(dt)
                L["epf"].append(length)
                epf_invalid += not epf_path_valid(grid.blocked, epath)
        aa, a8, th = (np.array(L[k]) for k in ("any_angle", "astar", "theta_star"))
        epf_none = int(np.isinf(np.array(L["epf"])).sum()) if env is not None else 0
        if epf_none:
            epf_note += f"; epf found no path on {epf_none} of {len(queries)} queries"
        if epf_invalid:
            epf_note += f"; {epf_invalid} of {len(queries)} epf paths cross an obstacle (polygon conversion)"
        ok = np.isfinite(aa) & np.isfinite(a8)
        rows.append(
            dict(
                name=name,
                size=f"{grid.width}x{grid.height}",
                q=len(queries),
                graph=f"{graph.kind} {graph.cells.shape[0]} cells {graph.n_edges} edges",
                pre_ms=pre_s * 1e3,
                ms={k: statistics.median(v) * 1e3 for k, v in t.items()},
                epf_setup_s=epf_setup_s,
                epf_note=epf_note,
                vs8=(aa[ok] / a8[ok]) if ok.any() else np.array([math.nan]),
                vsth=(aa[ok] / th[ok]) if ok.any() else np.array([math.nan]),
                epf_ratio=_epf_ratio(aa, np.array(L["epf"]), ok) if env is not None else None,
                longer=int((aa[ok] > th[ok] + 1e-9).sum()),
                mismatch=int((np.isfinite(aa) != np.isfinite(a8)).sum()),
                proven=int(sum(t.pop("proven"))),
            )
        )
        _print_row(rows[-1], header=len(rows) == 1)
    total = sum(r["longer"] for r in rows)
    print(f"\nany_angle longer than theta_star: {total} of {sum(r['q'] for r in rows)} queries")
    ratios = [r["ms"]["any_angle"] / r["ms"]["astar"] for r in rows]
    print(f"median over maps of (any_angle median ms / astar median ms): {statistics.median(ratios):.3f}")


def _epf_ratio(aa: np.ndarray, epf: np.ndarray, ok: np.ndarray) -> np.ndarray | None:
    """any_angle / epf length on the queries both answered (None if there are none)."""
    both = ok & np.isfinite(epf)
    return aa[both] / epf[both] if both.any() else None


def _pp(grid, s, g, planner):
    r = pp.plan(grid, s, g, planner)
    return r.time_s, (r.length, r.extra.get("optimal"))


def _print_row(r, header: bool) -> None:
    if header:
        print(
            "| map | size | queries | any_angle ms | astar ms | theta* ms | epf ms | aa/astar time | preprocess ms "
            "| epf set-up s | len aa/A* mean (max) | len aa/theta* mean (max) | len aa/epf mean | aa > theta* "
            "| aa proven optimal | graph | epf note |"
        )
        print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---|")
    ms = r["ms"]
    epf_ms = f"{ms['epf']:.2f}" if "epf" in ms else ""
    epf_s = "" if math.isnan(r["epf_setup_s"]) else f"{r['epf_setup_s']:.2f}"
    epf_ratio = "" if r["epf_ratio"] is None else f"{np.mean(r['epf_ratio']):.4f}"
    print(
        f"| {r['name']} | {r['size']} | {r['q']} | {ms['any_angle']:.2f} | {ms['astar']:.2f} | {ms['theta_star']:.2f} "
        f"| {epf_ms} | {ms['any_angle'] / ms['astar']:.2f} | {r['pre_ms']:.0f} | {epf_s} "
        f"| {np.mean(r['vs8']):.4f} ({np.max(r['vs8']):.4f}) | {np.mean(r['vsth']):.4f} ({np.max(r['vsth']):.4f}) "
        f"| {epf_ratio} | {r['longer']} | {r['proven']}/{r['q']} | {r['graph']} | {r['epf_note']} |",
        flush=True,
    )


if __name__ == "__main__":
    main()
