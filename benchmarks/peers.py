"""Exact 8-connected A* (petropath) against other grid path planners; prints a Markdown table.

Run on demand (not part of the test suite)::

    /work/venv/bin/python benchmarks/peers.py                      # every map, 50 queries each
    /work/venv/bin/python benchmarks/peers.py --maps arena maze512-32-9 --queries 20 --repeat 3
    /work/venv/bin/python benchmarks/peers.py --peers tcod pyastar2d --all

Maps: every Moving AI map in ``tests/data/movingai``, five built-in plant maps
(``petropath.plant_map(seed=1..5, width_m=50, height_m=50)``, 500 x 500 cells, each with the
paper's query (10, 10) -> (490, 490) from ``petropath.plant_query``) and three dense random
maps (``dense512-20``, ``-30``, ``-40``: 512 x 512, each cell blocked with probability 0.2, 0.3,
0.4, seed ``--map-seed``; ``--queries`` random pairs of cells of the largest 8-connected free
component without corner cutting, seed ``--seed``). For a Moving AI map, ``--queries N`` scenario lines are taken
deterministically: the longest half (by optimal length, so the longest buckets are always in)
plus a ``--seed``-ed sample of the rest.

A second table (unless ``--no-cost``) runs the weighted search on the same maps and queries
with a seeded cost layer (``cost_layer``: rectangular speed zones with multipliers 1.5..4 over
about a third of the map, seed ``--map-seed``): petropath's exact A* (octile; a move costs its
length times the mean multiplier of its two cells) against pyastar2d's weighted A* (a move
costs the multiplier of the cell entered) and scikit-image's ``MCP_Geometric`` (petropath's
cost model, fully connected, stops at the goal). Path costs are recomputed here with
petropath's model; peers that cut corners can come out below it.

Every planner answers the same queries. The time of one query is the best of ``--repeat`` runs
(wall clock of the planner's public call, after a per-map set-up that is not timed: tcod's and
scikit-image's objects, pyastar2d's weight array, networkx's graph). petropath is warmed up first,
so numba's compile (or cache load) is excluded. Reported per (map, planner):

* median ms per query, and its ratio to petropath's median in the same run;
* mean and max of length / optimal, with every length computed here from the returned cells
  (straight step 1, diagonal sqrt 2); optimal is the scenario's value (Moving AI) or petropath's
  cost (plant map: exact A* with a consistent heuristic);
* ``no corner cut``: whether every returned path is a chain of 8-neighbour steps over free cells
  whose diagonal steps have both orthogonal neighbours free (the Moving AI rule).

Peers (each skipped with a note when not installed): ``pyastar2d``, ``tcod`` (``tcod.path.AStar``
with ``diagonal=sqrt 2``; ``tcod.path.Pathfinder`` on a ``SimpleGraph`` with integer costs 70/99),
``skimage`` (``skimage.graph.MCP_Geometric``, fully connected), ``pathfinding`` (python-pathfinding
``AStarFinder``, ``DiagonalMovement.only_when_no_obstacle``) and ``networkx`` (``astar_path`` with
an octile heuristic on a grid graph with Moving AI edges). The two pure-Python peers are slow:
they get at most ``--slow-queries`` queries per map and skip maps above 256 x 256 unless ``--all``.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import math
import os
import platform
import statistics
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from tqdm import tqdm

import petropath as pp

ROOT = Path(__file__).resolve().parents[1]
MOVINGAI = ROOT / "tests" / "data" / "movingai"
PLANT = "plant500"
DENSE = "dense512"
DENSE_SHARES = (20, 30, 40)
SQRT2 = math.sqrt(2.0)
ALL_PEERS = ("petropath_jps", "pyastar2d", "tcod", "tcod_pathfinder", "skimage", "pathfinding", "networkx")
COST_PEERS = ("pyastar2d_weighted", "skimage_weighted")
SLOW_PEERS = ("pathfinding", "networkx")


@dataclass
class Query:
    start: tuple[int, int]  # (x, y)
    goal: tuple[int, int]
    optimal: float | None  # None: take petropath's cost


@dataclass
class Row:
    times: list[float] = field(default_factory=list)
    ratios: list[float] = field(default_factory=list)
    clean: bool = True
    failures: int = 0
    note: str = ""


# ---------------------------------------------------------------- maps and queries


def dense_map(share: int, seed: int, side: int = 512) -> pp.GridMap:
    """A side x side map, each cell blocked with probability share / 100 (seeded)."""
    rng = np.random.default_rng([seed, share])
    return pp.GridMap(rng.random((side, side)) < share / 100, name=f"{DENSE}-{share}")


def random_queries(grid: pp.GridMap, n: int, seed: int) -> list[Query]:
    """n seeded random pairs of cells in the largest free component (without corner cutting, the
    8-connected components are the 4-connected ones)."""
    from scipy import ndimage

    labels, _ = ndimage.label(~grid.blocked)
    biggest = np.bincount(labels.ravel())[1:].argmax() + 1
    cells = np.argwhere(labels == biggest)
    rng = np.random.default_rng(seed)
    pairs = cells[rng.integers(len(cells), size=(n, 2))]
    return [Query((int(a[1]), int(a[0])), (int(b[1]), int(b[0])), None) for a, b in pairs]


def cost_layer(grid: pp.GridMap, seed: int) -> np.ndarray:
    """Seeded speed zones: rectangles of multipliers 1.5..4 (the largest wins where they overlap)."""
    rng = np.random.default_rng([seed, 7])
    h, w = grid.shape
    cost = np.ones(grid.shape)
    for _ in range(24):
        zh, zw = rng.integers(max(2, h // 20), max(3, h // 5)), rng.integers(max(2, w // 20), max(3, w // 5))
        y, x = rng.integers(0, h - zh + 1), rng.integers(0, w - zw + 1)
        cost[y : y + zh, x : x + zw] = np.maximum(cost[y : y + zh, x : x + zw], rng.choice([1.5, 2.0, 3.0, 4.0]))
    cost[grid.blocked] = 1.0
    return cost


def path_cost(cost: np.ndarray, cells: np.ndarray) -> float:
    """petropath's cost of a unit-step path: length x mean multiplier of the two cells, summed."""
    c = densify(cells)
    d = np.diff(c, axis=0).astype(np.float64)
    m = cost[c[:, 1], c[:, 0]]
    return float((np.hypot(d[:, 0], d[:, 1]) * 0.5 * (m[:-1] + m[1:])).sum())


def load_maps(
    names: list[str] | None, n_queries: int, seed: int, map_seed: int = 0
) -> dict[str, tuple[pp.GridMap, list[Query]]]:
    out: dict[str, tuple[pp.GridMap, list[Query]]] = {}
    for path in sorted(MOVINGAI.glob("*.map")):
        name = path.stem
        if names and name not in names:
            continue
        grid = pp.load_map(path)
        scen = pp.read_movingai_scen(path.with_suffix(".map.scen"))
        order = sorted(range(len(scen)), key=lambda i: (-scen[i].optimal_length, i))
        n = min(n_queries, len(scen))
        longest = order[: (n + 1) // 2]
        rest = sorted(order[(n + 1) // 2 :])
        rng = np.random.default_rng(seed)
        picked = longest + sorted(rng.choice(rest, size=n - len(longest), replace=False).tolist())
        out[name] = (grid, [Query(scen[i].start, scen[i].goal, scen[i].optimal_length) for i in picked])
    if not names or PLANT in names or any(n.startswith(PLANT) for n in names):
        # the paper's corner-to-corner query on five 500 x 500 plant maps (seeds 1-5), each map with
        # its own grid; optimal = petropath's exact cost (checked against Dijkstra in the tests)
        for plant_seed in range(1, 6):
            grid = pp.plant_map(seed=plant_seed, width_m=50, height_m=50)
            start, goal = pp.plant_query(grid)
            out[f"{PLANT}-{plant_seed}"] = (grid, [Query(tuple(start), tuple(goal), None)])
    for share in DENSE_SHARES:
        name = f"{DENSE}-{share}"
        if names and name not in names and DENSE not in names:
            continue
        grid = dense_map(share, map_seed)
        out[name] = (grid, random_queries(grid, n_queries, seed))
    return out


# ---------------------------------------------------------------- path checks


def path_length(cells: np.ndarray) -> float:
    """Sum of Euclidean step lengths (1 straight, sqrt 2 diagonal)."""
    d = np.diff(np.asarray(cells, dtype=np.float64), axis=0)
    return float(np.hypot(d[:, 0], d[:, 1]).sum())


def densify(cells: np.ndarray) -> np.ndarray:
    """Expand straight or diagonal runs between vertices (jump points) into single-cell steps."""
    c = np.asarray(cells, dtype=np.int64)
    if len(c) < 2 or np.abs(np.diff(c, axis=0)).max() <= 1:
        return c
    out = [c[:1]]
    for a, b in zip(c[:-1], c[1:], strict=True):
        d = b - a
        n = int(np.abs(d).max())
        if n == 0 or not (d[0] == 0 or d[1] == 0 or abs(d[0]) == abs(d[1])):
            return c  # not a run along the 8 directions: leave it for the checker to reject
        out.append(a + np.outer(np.arange(1, n + 1), d // n))
    return np.concatenate(out)


def respects_corners(blocked: np.ndarray, cells: np.ndarray, q: Query) -> bool:
    """8-neighbour steps over free cells, both orthogonal neighbours free on a diagonal step.

    A path of jump points (runs along the 8 directions) is first expanded into its cells.
    """
    c = densify(cells)
    if len(c) == 0 or tuple(c[0]) != q.start or tuple(c[-1]) != q.goal:
        return False
    if blocked[c[:, 1], c[:, 0]].any():
        return False
    d = np.diff(c, axis=0)
    if np.any(np.abs(d) > 1) or np.any((d == 0).all(axis=1)):
        return False
    diag = (d[:, 0] != 0) & (d[:, 1] != 0)
    a, b = c[:-1][diag], d[diag]
    return not (blocked[a[:, 1], a[:, 0] + b[:, 0]].any() or blocked[a[:, 1] + b[:, 1], a[:, 0]].any())


# ---------------------------------------------------------------- planners
# Each factory takes the map and returns (solve, note); solve(query) returns (N, 2) (x, y) cells or
# None. Set-up work done in the factory is not timed.


def make_petropath(grid: pp.GridMap):
    def solve(q: Query):
        r = pp.plan(grid, q.start, q.goal, planner="astar", heuristic="octile", connectivity=8)
        return r.path if r.status is pp.Status.SUCCESS else None

    return solve, "exact A*, octile"


def make_petropath_jps(grid: pp.GridMap):
    def solve(q: Query):
        r = pp.plan(grid, q.start, q.goal, planner="jps")
        return r.path if r.status is pp.Status.SUCCESS else None

    return solve, "jump point search (exact 8-connected, same costs as A*)"


def make_pyastar2d(grid: pp.GridMap):
    import pyastar2d

    weights = np.where(grid.blocked, np.inf, grid.cost if grid.has_cost else 1.0).astype(np.float32)

    def solve(q: Query):
        p = pyastar2d.astar_path(weights, (q.start[1], q.start[0]), (q.goal[1], q.goal[0]), allow_diagonal=True)
        return None if p is None else p[:, ::-1]

    return solve, "allow_diagonal=True" + (", weights = multipliers (a move costs the cell entered)" * grid.has_cost)


def make_tcod(grid: pp.GridMap):
    import tcod.path

    astar = tcod.path.AStar((~grid.blocked).astype(np.int8), diagonal=SQRT2)

    def solve(q: Query):
        p = astar.get_path(q.start[1], q.start[0], q.goal[1], q.goal[0])
        if not p:
            return None
        return np.array([(q.start[1], q.start[0]), *p], dtype=np.int64)[:, ::-1]

    return solve, "AStar, diagonal=sqrt2"


def make_tcod_pathfinder(grid: pp.GridMap):
    import tcod.path

    graph = tcod.path.SimpleGraph(cost=(~grid.blocked).astype(np.int8), cardinal=70, diagonal=99)
    graph.set_heuristic(cardinal=70, diagonal=99)

    def solve(q: Query):
        pf = tcod.path.Pathfinder(graph)
        pf.add_root((q.start[1], q.start[0]))
        p = pf.path_to((q.goal[1], q.goal[0]))
        return None if len(p) == 0 else p[:, ::-1]

    return solve, "Pathfinder on SimpleGraph, costs 70/99, A* heuristic 70/99"


def make_skimage(grid: pp.GridMap):
    from skimage.graph import MCP_Geometric

    mcp = MCP_Geometric(np.where(grid.blocked, np.inf, grid.cost if grid.has_cost else 1.0), fully_connected=True)

    def solve(q: Query):
        s, t = (q.start[1], q.start[0]), (q.goal[1], q.goal[0])
        cum, _ = mcp.find_costs([s], [t])
        if not np.isfinite(cum[t]):
            return None
        return np.array(mcp.traceback(t), dtype=np.int64)[:, ::-1]

    return solve, "MCP_Geometric, fully_connected" + (", costs = multipliers" * grid.has_cost)


def make_pathfinding(grid: pp.GridMap):
    from pathfinding.core.diagonal_movement import DiagonalMovement
    from pathfinding.core.grid import Grid
    from pathfinding.finder.a_star import AStarFinder

    pgrid = Grid(matrix=(~grid.blocked).astype(int).tolist())
    finder = AStarFinder(diagonal_movement=DiagonalMovement.only_when_no_obstacle)

    def solve(q: Query):
        pgrid.cleanup()
        path, _ = finder.find_path(pgrid.node(*q.start), pgrid.node(*q.goal), pgrid)
        return np.array([(n.x, n.y) for n in path], dtype=np.int64) if path else None

    return solve, "AStarFinder, only_when_no_obstacle"


def make_networkx(grid: pp.GridMap):
    import networkx as nx

    t0 = time.perf_counter()
    free = ~grid.blocked
    G = nx.Graph()
    h, w = free.shape
    for y, x in zip(*np.nonzero(free), strict=True):
        G.add_node((int(x), int(y)))
        for dx, dy in ((1, 0), (0, 1), (1, 1), (-1, 1)):
            nx_, ny_ = x + dx, y + dy
            if not (0 <= nx_ < w and 0 <= ny_ < h and free[ny_, nx_]):
                continue
            if dx and dy and not (free[y, nx_] and free[ny_, x]):
                continue
            G.add_edge((int(x), int(y)), (int(nx_), int(ny_)), weight=SQRT2 if dx and dy else 1.0)
    build = time.perf_counter() - t0

    def octile(a, b):
        dx, dy = abs(a[0] - b[0]), abs(a[1] - b[1])
        return max(dx, dy) + (SQRT2 - 1.0) * min(dx, dy)

    def solve(q: Query):
        try:
            return np.array(nx.astar_path(G, q.start, q.goal, heuristic=octile, weight="weight"), dtype=np.int64)
        except nx.NetworkXNoPath:
            return None

    return solve, f"astar_path; graph build {build:.2f} s not timed"


def make_petropath_cost(grid: pp.GridMap):
    def solve(q: Query):
        r = pp.plan(grid, q.start, q.goal, planner="astar", heuristic="octile", connectivity=8)
        return r.path if r.status is pp.Status.SUCCESS else None

    return solve, "exact A*, octile, cost layer"


COST_FACTORIES = {  # the same peers, fed the multipliers (their factories read grid.cost)
    "pyastar2d_weighted": ("pyastar2d", make_pyastar2d),
    "skimage_weighted": ("scikit-image", make_skimage),
}

FACTORIES = {
    "petropath_jps": ("numba", make_petropath_jps),
    "pyastar2d": ("pyastar2d", make_pyastar2d),
    "tcod": ("tcod", make_tcod),
    "tcod_pathfinder": ("tcod", make_tcod_pathfinder),
    "skimage": ("scikit-image", make_skimage),
    "pathfinding": ("pathfinding", make_pathfinding),
    "networkx": ("networkx", make_networkx),
}


# ---------------------------------------------------------------- run


def version(dist: str) -> str | None:
    try:
        return importlib.metadata.version(dist)
    except importlib.metadata.PackageNotFoundError:
        return None


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def time_call(solve, q: Query, repeat: int):
    best, out = math.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = solve(q)
        best = min(best, time.perf_counter() - t0)
    return best, out


def run_section(maps, make_ref, peers, factories, args, bar, measure) -> dict[tuple[str, str], Row]:
    """Time petropath (``make_ref``) and each peer on every map's queries.

    ``measure(grid, path)`` is the figure compared with the optimum (length or cost); the
    optimum is the query's (Moving AI) or petropath's own figure.
    """
    results: dict[tuple[str, str], Row] = {}
    for mname, (grid, queries) in maps.items():
        blocked = grid.blocked
        solve, SETUP_NOTES["petropath"] = make_ref(grid)
        ref = Row()
        results[(mname, "petropath")] = ref
        opts = []
        for q in queries:
            t, path = time_call(solve, q, args.repeat)
            bar.update()
            if path is None:
                ref.failures += 1
                opts.append(q.optimal)
                continue
            value = measure(grid, path)
            opt = q.optimal if q.optimal is not None and not grid.has_cost else value
            opts.append(opt)
            ref.times.append(t)
            ref.ratios.append(value / opt if opt > 0 else 1.0)
            ref.clean &= respects_corners(blocked, path, q)
        for peer in peers:
            row = Row()
            results[(mname, peer)] = row
            qs = list(zip(queries, opts, strict=True))
            if peer in SLOW_PEERS:
                if max(grid.shape) > 256 and not args.all:
                    row.note = "skipped (> 256 x 256; --all runs it)"
                    bar.update(len(qs))
                    continue
                if len(qs) > args.slow_queries:
                    row.note = f"first {args.slow_queries} of {len(qs)} queries"
                    bar.update(len(qs) - args.slow_queries)
                    qs = qs[: args.slow_queries]
            solve, SETUP_NOTES[peer] = factories[peer][1](grid)
            for q, opt in qs:
                t, path = time_call(solve, q, args.repeat)
                bar.update()
                if path is None or len(path) == 0:
                    row.failures += 1
                    continue
                row.times.append(t)
                value = measure(grid, path)
                row.ratios.append(value / opt if opt else (1.0 if value == 0 else math.inf))
                row.clean &= respects_corners(blocked, path, q)
    return results


def print_table(maps, results, peers, what: str) -> dict[tuple[str, str], float]:
    """The Markdown table of one section; returns the median ms per (map, planner)."""
    print(
        f"| map | planner | queries | median ms | time / petropath | mean {what}/opt | max {what}/opt "
        "| no corner cut | note |"
    )
    print("|---|---|---:|---:|---:|---:|---:|---|---|")
    medians = {}
    for mname in maps:
        ref_med = statistics.median(results[(mname, "petropath")].times) * 1e3
        for p in ["petropath", *peers]:
            row = results[(mname, p)]
            if not row.times:
                print(f"| {mname} | {p} | 0 | | | | | | {row.note or 'no path returned'} |")
                continue
            med = statistics.median(row.times) * 1e3
            medians[(mname, p)] = med
            note = row.note + (f"; {row.failures} failed" if row.failures else "")
            print(
                f"| {mname} | {p} | {len(row.times)} | {med:.2f} | {med / ref_med:.2f} | "
                f"{statistics.mean(row.ratios):.4f} | {max(row.ratios):.4f} | {'yes' if row.clean else 'no'} | {note} |"
            )
    return medians


def verdict(maps, medians, label: str, mine: str, peer: str) -> None:
    """Print whether ``mine``'s median is <= ``peer``'s on every map where both ran."""
    pairs = [(m, medians[(m, mine)], medians[(m, peer)]) for m in maps if (m, mine) in medians and (m, peer) in medians]
    if not pairs:
        return
    missed = [f"{m}: {a:.2f} vs {b:.2f} ms" for m, a, b in pairs if a > b]
    print(f"- {label}: " + ("met" if not missed else "NOT met (" + ", ".join(missed) + ")"))


SETUP_NOTES: dict[str, str] = {}


def _positive(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text}")
    return value


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "--maps",
        nargs="*",
        help=f"map names (Moving AI stems, {PLANT}: five plant maps, {DENSE}-20/30/40 or {DENSE}); default all",
    )
    ap.add_argument("--queries", type=_positive, default=50, help="queries per Moving AI or dense map (default 50)")
    ap.add_argument("--repeat", type=_positive, default=3, help="runs per query; the best counts (default 3)")
    ap.add_argument("--peers", nargs="*", default=list(ALL_PEERS), choices=ALL_PEERS, help="peers to run")
    ap.add_argument("--seed", type=int, default=0, help="seed of the query sample (default 0)")
    ap.add_argument("--map-seed", type=int, default=0, help="seed of the dense maps and cost layers (default 0)")
    ap.add_argument("--no-cost", action="store_true", help="skip the weighted search on cost layers")
    ap.add_argument("--slow-queries", type=int, default=10, help="query cap of the pure-Python peers (default 10)")
    ap.add_argument("--all", action="store_true", help="run the pure-Python peers on the 512 x 512 maps too")
    args = ap.parse_args(argv)

    maps = load_maps(args.maps, args.queries, args.seed, args.map_seed)
    unknown = sorted(set(args.maps or ()) - set(maps) - {PLANT, DENSE})
    if unknown or not maps:
        ap.error(f"unknown map names: {', '.join(unknown) or '(none left)'}; see --help")
    peers, notes = [], []
    for name in args.peers:
        dist, _ = FACTORIES[name]
        if version(dist) is None:
            notes.append(f"{name}: not installed, skipped")
        else:
            peers.append(name)
    cost_peers = [] if args.no_cost else [p for p in COST_PEERS if version(COST_FACTORIES[p][0]) is not None]
    cost_maps = (
        {} if args.no_cost else {m: (g.with_cost(cost_layer(g, args.map_seed)), qs) for m, (g, qs) in maps.items()}
    )

    # warm-up: the first call loads (or compiles) the numba kernel; it is not measured
    t0 = time.perf_counter()
    pp.plan(pp.GridMap(np.zeros((3, 3), bool)), (0, 0), (2, 2), planner="astar", heuristic="octile")
    warm = time.perf_counter() - t0

    n_q = sum(len(qs) for _, qs in maps.values())
    bar = tqdm(total=n_q * (1 + len(peers)) + n_q * (1 + len(cost_peers)) * bool(cost_maps), file=sys.stderr)
    results = run_section(maps, make_petropath, peers, FACTORIES, args, bar, lambda g, p: path_length(p))
    cost_results = {}
    if cost_maps:
        cost_results = run_section(
            cost_maps, make_petropath_cost, cost_peers, COST_FACTORIES, args, bar, lambda g, p: path_cost(g.cost, p)
        )
    bar.close()

    print(f"# petropath {pp.__version__} vs grid planners")
    print()
    print(f"- machine: {cpu_model()}, nproc {os.cpu_count()}, Python {platform.python_version()}, {platform.system()}")
    vers = ["numpy", "numba", *sorted({FACTORIES[p][0] for p in peers} - {"numba"})]
    print("- versions: " + ", ".join(f"{d} {version(d)}" for d in vers))
    print(f"- command: `{' '.join([Path(sys.executable).name, *sys.argv])}`")
    print(f"- petropath warm-up (numba compile or cache load, excluded): {warm:.2f} s")
    print(
        f"- queries per Moving AI / dense map: {args.queries} (seed {args.seed}), repeat {args.repeat}, "
        f"dense maps and cost layers seed {args.map_seed}"
    )
    for n in notes:
        print(f"- {n}")
    for p in ["petropath", *peers, *cost_peers]:
        if p in SETUP_NOTES:
            print(f"- {p}: {SETUP_NOTES[p]}")
    print()
    print("## Exact 8-connected search, uniform cost")
    print()
    med = print_table(maps, results, peers, "len")
    print()
    print("Targets (medians, this run):")
    verdict(maps, med, "A* <= tcod.path.AStar on every map", "petropath", "tcod")
    verdict(maps, {**med, **{(m, "astar"): v for (m, p), v in med.items() if p == "petropath"}},
            "JPS <= A* on every map", "petropath_jps", "astar")  # fmt: skip
    verdict(maps, med, "JPS <= pyastar2d on every map", "petropath_jps", "pyastar2d")
    if cost_maps:
        print()
        print("## Weighted search on a cost layer (same maps and queries)")
        print()
        cmed = print_table(cost_maps, cost_results, cost_peers, "cost")
        print()
        print("Targets (medians, this run):")
        verdict(cost_maps, cmed, "weighted A* <= pyastar2d weighted A* on every map", "petropath", "pyastar2d_weighted")
        verdict(cost_maps, cmed, "weighted A* <= skimage MCP_Geometric on every map", "petropath", "skimage_weighted")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
