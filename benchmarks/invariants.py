#!/usr/bin/env python3
"""Invariants at volume: seeded random queries through every registered planner, every answer checked.

Maps: random grids (2-48 cells a side, 0-45 % blocked), seeded plant maps (100 x 100) and the
Moving AI maps in ``tests/data/movingai`` (random pairs and their ``.scen`` lines). Queries: seeded
pairs of free cells, half drawn inside the start's component (solvable), half anywhere (often not).
Every query runs through every planner of :func:`petropath.available_planners` (so planners added
later are covered; sampling planners get a small iteration budget), and every answer is checked:

* ``crash``: an exception other than a documented :class:`~petropath.errors.PlanningError`
  (documented ones on these valid queries are counted apart, as ``refused``);
* ``status``: a status outside :class:`~petropath.Status`, or success without a path;
* ``endpoints``: the path does not start at the start or end at the goal;
* ``collision``, ``corner_cut``, ``bad_move``: the path breaks the planner's own rule. Grid
  planners move along the 8 directions (``bad_move`` otherwise), every cell free, no diagonal
  between two blocked sides; any-angle and sampling planners (and any planner not known here)
  are judged by the supercover segment test :func:`petropath.geometry.path_is_free`;
* ``length``: the reported length (cells or metres) differs from the recomputed polyline length;
* ``not_optimal``: an exact planner (astar, dijkstra, jps, or a spec flagged ``exact``) differs
  from the independent Dijkstra below; ``below_optimum``: a grid path shorter than that optimum,
  or any path shorter than the straight line (either means a wrong path or a wrong oracle);
* ``above_8conn``: an any-angle planner longer than the 8-connected optimum;
* ``above_theta``: ``any_angle`` longer than ``theta_star`` (Lazy Theta*) on the same query, when
  both ran (the optimal any-angle planner must never lose to the heuristic one);
* ``false_no_path``: ``no_path`` on a solvable query by a planner that claims completeness
  (every unconstrained grid planner, the any-angle planners, and sampling planners, whose
  ``no_path`` is a component proof); ``missed``: a complete grid planner without any limit
  returned anything but success on a solvable query; ``false_success``: success on a query the
  oracle calls unsolvable;
* ``turn_limit``: a turn sharper than the planner's ``max_turn_deg``.

The oracle is written here, independent of petropath's kernels: the 8-connected grid graph
(moves 1 and sqrt 2, a diagonal only with both side cells free: the Moving AI rule) as a sparse
matrix, solved by :func:`scipy.sparse.csgraph.dijkstra` from every query's start. The test suite
checks this oracle against its own plain-Python Dijkstra (``tests/test_invariants.py``).

    python benchmarks/invariants.py                       # 100,000 queries (a few minutes)
    python benchmarks/invariants.py --queries 5000 --jobs 2
    python benchmarks/invariants.py --scheduler local     # on a Dask LocalCluster
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import math
import sys
import time
import traceback
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy import ndimage
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

import petropath as pp
from petropath.errors import PlanningError
from petropath.geometry import path_is_free

ROOT = Path(__file__).resolve().parents[1]
MOVINGAI = ROOT / "tests" / "data" / "movingai"
SQRT2 = math.sqrt(2.0)

#: exact on the 8-connected grid with their default options
EXACT = frozenset({"astar", "dijkstra", "jps"})
#: any-angle planners: never longer than the 8-connected optimum
ANY_ANGLE = frozenset({"theta_star", "any_angle"})
#: a planner never longer than another's answer to the same query: (planner, reference, kind)
NOT_LONGER_THAN = (("any_angle", "theta_star", "above_theta"),)
#: planners whose paths follow the grid's 8 directions
GRID = frozenset({"astar", "dijkstra", "jps", "paper_astar", "improved_astar"})
#: iteration budget of sampling planners (those with a max_iterations parameter)
SAMPLING_ITERATIONS = 150
#: relative tolerance of length comparisons (float sums of 1 and sqrt 2)
RTOL = 1e-9

VIOLATIONS = (
    "crash",
    "status",
    "endpoints",
    "collision",
    "corner_cut",
    "bad_move",
    "length",
    "not_optimal",
    "below_optimum",
    "above_8conn",
    "false_no_path",
    "missed",
    "false_success",
    "turn_limit",
)


# ---------------------------------------------------------------- planners and their rules
@dataclass(frozen=True)
class Rule:
    """How a planner is judged."""

    name: str
    grid_moves: bool  # 8-directional moves checked cell by cell; else the supercover segment test
    exact: bool
    any_angle: bool
    sampling: bool
    options: tuple[tuple[str, Any], ...] = ()

    @property
    def kind(self) -> str:
        if self.sampling:
            return "sampling"
        if self.any_angle:
            return "any-angle"
        return "grid, exact" if self.exact else "grid"


def planner_rules(names: list[str] | None = None) -> list[Rule]:
    """A rule for every registered planner (or the named ones)."""
    out = []
    for name, spec in pp.available_planners().items():
        if names and name not in names:
            continue
        fields = {f.name for f in dataclasses.fields(spec.params_type)}
        sampling = "max_iterations" in fields
        options = (("max_iterations", SAMPLING_ITERATIONS),) if sampling else ()
        out.append(
            Rule(
                name,
                grid_moves=name in GRID,
                exact=name in EXACT or bool(getattr(spec, "exact", False)),
                any_angle=name in ANY_ANGLE or bool(getattr(spec, "any_angle", False)),
                sampling=sampling,
                options=options,
            )
        )
    return out


# ---------------------------------------------------------------- the independent oracle
def grid_graph(blocked: np.ndarray) -> csr_matrix:
    """The 8-connected graph of free cells (node y * W + x), no corner cutting, as a sparse matrix."""
    h, w = blocked.shape
    free = ~np.asarray(blocked, bool)
    rows, cols, weights = [], [], []
    idx = np.arange(h * w).reshape(h, w)
    for dx, dy in ((1, 0), (0, 1), (1, 1), (-1, 1)):
        # source cells (x, y) with (x + dx, y + dy) inside the map
        xs = slice(max(0, -dx), w - max(0, dx))
        ys = slice(0, h - dy)
        xt = slice(max(0, dx), w - max(0, -dx))
        yt = slice(dy, h)
        ok = free[ys, xs] & free[yt, xt]
        if dx and dy:  # both side cells free
            ok &= free[ys, xt] & free[yt, xs]
        a, b = idx[ys, xs][ok], idx[yt, xt][ok]
        wgt = SQRT2 if dx and dy else 1.0
        rows += [a, b]
        cols += [b, a]
        weights += [np.full(a.size, wgt), np.full(a.size, wgt)]
    r = np.concatenate(rows) if rows else np.zeros(0, int)
    c = np.concatenate(cols) if cols else np.zeros(0, int)
    v = np.concatenate(weights) if weights else np.zeros(0)
    return csr_matrix((v, (r, c)), shape=(h * w, h * w))


def oracle_distances(blocked: np.ndarray, starts: list[tuple[int, int]], graph: csr_matrix | None = None) -> np.ndarray:
    """8-connected shortest distances (cells) from each start to every cell; inf if unreachable."""
    w = blocked.shape[1]
    src = sorted({y * w + x for x, y in starts})
    dist = dijkstra(grid_graph(blocked) if graph is None else graph, directed=True, indices=src)
    dist = np.atleast_2d(dist)
    row = {s: i for i, s in enumerate(src)}
    return np.stack([dist[row[y * w + x]] for x, y in starts])


# ---------------------------------------------------------------- path checks
def grid_move_violation(blocked: np.ndarray, path: np.ndarray) -> str | None:
    """``bad_move``, ``collision`` or ``corner_cut`` for an 8-directional grid path, else None."""
    p = np.asarray(path)
    if not np.issubdtype(p.dtype, np.integer):
        if not np.all(p == np.round(p)):
            return "bad_move"
        p = p.astype(np.int64)
    h, w = blocked.shape

    def blocked_at(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        off = (x < 0) | (x >= w) | (y < 0) | (y >= h)
        return off | blocked[np.clip(y, 0, h - 1), np.clip(x, 0, w - 1)]

    if blocked_at(p[:1, 0], p[:1, 1]).any():
        return "collision"
    d = np.diff(p, axis=0)
    if not len(d):
        return None
    ax, ay = np.abs(d[:, 0]), np.abs(d[:, 1])
    if (((ax != ay) & (ax != 0) & (ay != 0)) | ((ax == 0) & (ay == 0))).any():
        return "bad_move"
    n = np.maximum(ax, ay)
    s = np.sign(d)
    seg = np.repeat(np.arange(len(d)), n)
    k = np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)
    frm = p[:-1][seg] + s[seg] * k[:, None]
    step = s[seg]
    to = frm + step
    if blocked_at(to[:, 0], to[:, 1]).any():
        return "collision"
    diag = (step[:, 0] != 0) & (step[:, 1] != 0)
    if diag.any():
        f, st = frm[diag], step[diag]
        if (blocked_at(f[:, 0] + st[:, 0], f[:, 1]) | blocked_at(f[:, 0], f[:, 1] + st[:, 1])).any():
            return "corner_cut"
    return None


def polyline_length(path: np.ndarray) -> float:
    p = np.asarray(path, dtype=np.float64)
    return float(np.hypot(*np.diff(p, axis=0).T).sum()) if len(p) > 1 else 0.0


def max_turn_deg(path: np.ndarray) -> float:
    p = np.asarray(path, dtype=np.float64)
    d = np.diff(p, axis=0)
    d = d[np.hypot(d[:, 0], d[:, 1]) > 0]
    if len(d) < 2:
        return 0.0
    a = np.arctan2(d[:, 1], d[:, 0])
    turn = np.abs((np.diff(a) + math.pi) % (2 * math.pi) - math.pi)
    return float(np.degrees(turn.max()))


def check(rule: Rule, grid: pp.GridMap, start, goal, r: pp.PlanResult, optimum: float) -> list[str]:
    """Every violated invariant of one answer (an empty list: all hold)."""
    bad: list[str] = []
    solvable = math.isfinite(optimum)
    params = r.params
    limited = any(getattr(params, f, None) is not None for f in ("max_expansions", "time_limit_s"))
    constrained = getattr(params, "max_turn_deg", None) is not None
    if r.status not in set(pp.Status):
        return ["status"]
    if not r.success:
        if r.status is pp.Status.NO_PATH and solvable and not constrained:
            bad.append("false_no_path")
        if solvable and not (constrained or limited or rule.sampling) and r.status is not pp.Status.NO_PATH:
            bad.append("missed")
        return bad
    path = np.asarray(r.path)
    if path.ndim != 2 or path.shape[1] != 2 or len(path) == 0:
        return ["status"]
    if not solvable:
        bad.append("false_success")
    if not (np.allclose(path[0], start, rtol=0, atol=1e-9) and np.allclose(path[-1], goal, rtol=0, atol=1e-9)):
        bad.append("endpoints")
    if rule.grid_moves:
        v = grid_move_violation(grid.blocked, path)
        if v:
            bad.append(v)
    elif not path_is_free(grid.blocked, path):
        bad.append("collision")
    length = polyline_length(path)
    tol = RTOL * max(1.0, length)
    if abs(r.length - length) > tol or abs(r.length_m - length * grid.resolution_m) > tol * grid.resolution_m:
        bad.append("length")
    if solvable:
        if rule.exact and abs(length - optimum) > RTOL * max(1.0, optimum):
            bad.append("not_optimal")
        if rule.grid_moves and length < optimum - RTOL * max(1.0, optimum):
            bad.append("below_optimum")
        if rule.any_angle and length > optimum + RTOL * max(1.0, optimum):
            bad.append("above_8conn")
    if length < math.dist(start, goal) - 1e-9:
        bad.append("below_optimum")
    if constrained and max_turn_deg(path) > params.max_turn_deg + 1e-6:
        bad.append("turn_limit")
    return bad


# ---------------------------------------------------------------- jobs: a map and its queries
@dataclass(frozen=True)
class Job:
    """One map (random, plant or Moving AI) and ``n`` seeded queries on it."""

    kind: str  # "random", "plant", "movingai", "scen"
    seed: int
    n: int
    name: str = ""
    planners: tuple[str, ...] = ()
    goals_per_start: int = 1  # > 1 on big maps: one oracle run serves several queries
    offset: int = 0  # scen jobs: this slice of the seeded permutation of the scenario lines


@functools.lru_cache(maxsize=8)
def _movingai(name: str) -> pp.GridMap:
    return pp.load_map(MOVINGAI / name)


@functools.lru_cache(maxsize=8)
def _movingai_graph(name: str) -> csr_matrix:
    return grid_graph(_movingai(name).blocked)


def job_map(job: Job) -> pp.GridMap:
    if job.kind == "random":
        rng = np.random.default_rng([job.seed, 1])
        h, w = (int(v) for v in rng.integers(2, 49, size=2))
        return pp.GridMap(rng.random((h, w)) < rng.uniform(0.0, 0.45), name=f"random-{job.seed}")
    if job.kind == "plant":
        return pp.plant_map(job.seed)
    return _movingai(job.name)


def job_queries(job: Job, grid: pp.GridMap) -> list[tuple[tuple[int, int], tuple[int, int]]]:
    """Seeded free pairs: the goal inside the start's 4-connected component for even queries.

    ``goals_per_start`` consecutive queries share a start (the oracle runs once per start).
    """
    if job.kind == "scen":
        lines = pp.read_movingai_scen(MOVINGAI / f"{job.name}.scen")
        order = np.random.default_rng([job.seed, 3]).permutation(len(lines))
        return [(lines[i].start, lines[i].goal) for i in order[job.offset : job.offset + job.n]]
    rng = np.random.default_rng([job.seed, 2])
    blocked = grid.blocked
    free = np.flatnonzero(~blocked.ravel())
    if free.size == 0:
        return []
    labels = ndimage.label(~blocked)[0].ravel()
    w = grid.width
    out = []
    a = 0
    for i in range(job.n):
        if i % job.goals_per_start == 0:
            a = int(free[rng.integers(free.size)])
        if i % 2 == 0:
            comp = np.flatnonzero(labels == labels[a])
            b = int(comp[rng.integers(comp.size)])
        else:
            b = int(free[rng.integers(free.size)])
        out.append(((a % w, a // w), (b % w, b // w)))
    return out


def run_job(job: Job) -> dict[str, Any]:
    """Counts per planner: queries, successes, statuses, violations by kind, a few examples."""
    grid = job_map(job)
    queries = job_queries(job, grid)
    rules = planner_rules(list(job.planners) or None)
    out: dict[str, Any] = {}
    if not queries:
        return {"planners": out, "queries": 0}
    graph = _movingai_graph(job.name) if job.kind in ("movingai", "scen") else None
    dist = oracle_distances(grid.blocked, [s for s, _ in queries], graph)
    w = grid.width
    lengths: dict[str, dict[int, float]] = {}  # per planner, per query: lengths of checked successes
    for rule in rules:
        c: Counter = Counter()
        examples = []
        lengths[rule.name] = {}
        for qi, (s, g) in enumerate(queries):
            optimum = float(dist[qi, g[1] * w + g[0]])
            opts = dict(rule.options)
            if rule.sampling:
                opts["seed"] = job.seed * 1000 + qi
            c["queries"] += 1
            try:
                r = pp.plan(grid, s, g, rule.name, **opts)
            except PlanningError:
                c["refused"] += 1
                continue
            except Exception:  # noqa: BLE001 (a crash is what this benchmark counts)
                c["v:crash"] += 1
                if len(examples) < 3:
                    examples.append(
                        {
                            "query": [job.kind, job.seed, job.name, s, g],
                            "kinds": ["crash"],
                            "trace": traceback.format_exc(limit=-2),
                        }
                    )
                continue
            c[f"s:{r.status.value}"] += 1
            bad = check(rule, grid, s, g, r, optimum)
            for k in bad:
                c[f"v:{k}"] += 1
            if bad and len(examples) < 3:
                examples.append({"query": [job.kind, job.seed, job.name, list(s), list(g)], "kinds": bad})
            if r.success and not bad:
                lengths[rule.name][qi] = float(r.length)
        out[rule.name] = {"counts": dict(c), "examples": examples}
    for name, qi, kind in cross_violations(lengths):
        counts = out[name]["counts"]
        counts[f"v:{kind}"] = counts.get(f"v:{kind}", 0) + 1
        if len(out[name]["examples"]) < 3:
            s, g = queries[qi]
            out[name]["examples"].append({"query": [job.kind, job.seed, job.name, list(s), list(g)], "kinds": [kind]})
    return {"planners": out, "queries": len(queries)}


def cross_violations(lengths: dict[str, dict[int, float]]) -> list[tuple[str, int, str]]:
    """``(planner, query index, kind)`` for every answer longer than its reference planner's
    (:data:`NOT_LONGER_THAN`) on the same query; ``lengths`` holds per planner the lengths of
    the successes that passed :func:`check`."""
    bad = []
    for name, ref, kind in NOT_LONGER_THAN:
        mine, theirs = lengths.get(name, {}), lengths.get(ref, {})
        for qi in sorted(mine.keys() & theirs.keys()):
            if mine[qi] > theirs[qi] + RTOL * max(1.0, theirs[qi]):
                bad.append((name, qi, kind))
    return bad


def make_jobs(total: int, seed: int, planners: tuple[str, ...] = ()) -> list[Job]:
    """Jobs holding ``total`` queries: about 83 % on random maps, 15 % plant, 2 % Moving AI."""
    maps = sorted(p.name for p in MOVINGAI.glob("*.map"))
    jobs: list[Job] = []
    n_ai = max(len(maps) * 2, round(0.02 * total)) if total >= 200 else 0
    n_plant = round(0.15 * total)
    n_random = total - n_ai - n_plant
    per = 20
    for i in range(0, n_random, per):
        jobs.append(Job("random", seed * 1_000_003 + i, min(per, n_random - i), planners=planners))
    for i in range(0, n_plant, 40):
        jobs.append(Job("plant", seed * 1000 + i // 40, min(40, n_plant - i), planners=planners, goals_per_start=2))
    for j, name in enumerate(maps):
        n = n_ai // len(maps) + (j < n_ai % len(maps))  # every query of n_ai placed
        n_lines = len(pp.read_movingai_scen(MOVINGAI / f"{name}.scen"))
        n_scen = min(n // 2, n_lines)  # a small map's scen file may hold fewer lines
        n_pairs = n - n_scen
        for i in range(0, n_pairs, 20):
            jobs.append(Job("movingai", seed * 1_000_000 + j * 10_000 + i, min(20, n_pairs - i), name, planners, 5))
        for i in range(0, n_scen, 20):
            jobs.append(Job("scen", seed * 1000 + j, min(20, n_scen - i), name, planners, offset=i))
    return jobs


def aggregate(results: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    total: dict[str, dict[str, Any]] = {}
    for res in results:
        for name, pr in res["planners"].items():
            t = total.setdefault(name, {"counts": Counter(), "examples": []})
            t["counts"].update(pr["counts"])
            t["examples"] += pr["examples"][: max(0, 5 - len(t["examples"]))]
    return total


def table(total: dict[str, dict[str, Any]]) -> str:
    rules = {r.name: r for r in planner_rules()}
    lines = [
        "| planner | kind | queries | success | no_path | other status | refused | violations | by kind |",
        "|---|---|---:|---:|---:|---:|---:|---:|---|",
    ]
    grand: Counter = Counter()
    for name in sorted(total):
        c = total[name]["counts"]
        grand.update(c)
        v = {k[2:]: n for k, n in c.items() if k.startswith("v:")}
        other = sum(n for k, n in c.items() if k.startswith("s:") and k not in ("s:success", "s:no_path"))
        kind = rules[name].kind if name in rules else "?"
        lines.append(
            f"| {name} | {kind} | {c['queries']} | {c['s:success']} | {c['s:no_path']} | {other} | "
            f"{c['refused']} | {sum(v.values())} | {', '.join(f'{k} {n}' for k, n in sorted(v.items())) or '-'} |"
        )
    gv = sum(n for k, n in grand.items() if k.startswith("v:"))
    other = sum(n for k, n in grand.items() if k.startswith("s:") and k not in ("s:success", "s:no_path"))
    lines.append(
        f"| **all planners** (query x planner) | | {grand['queries']} | {grand['s:success']} | "
        f"{grand['s:no_path']} | {other} | {grand['refused']} | {gv} | |"
    )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--queries", type=int, default=100_000, help="distinct queries (each through every planner)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--jobs", type=int, default=None, help="local worker processes (default: all cores)")
    ap.add_argument("--scheduler", default=None, help="Dask scheduler address, or 'local'")
    ap.add_argument("--planner", action="append", default=[], help="only these planners (repeat)")
    args = ap.parse_args(argv)

    from petropath.sweeps import RecordStore, open_executor, run_tasks, trial_id

    jobs = make_jobs(args.queries, args.seed, tuple(args.planner))
    tasks = [(trial_id(dataclasses.asdict(j)), j) for j in jobs]
    store = RecordStore(None)
    t0 = time.time()
    with open_executor(args.scheduler, jobs=args.jobs) as ex:
        run_tasks(tasks, run_job, executor=ex, store=store, progress=True, desc="invariants", batch=1)
        where = ex.describe()
    results = [store.records[t] for t, _ in tasks]
    total = aggregate(results)
    n_queries = sum(r["queries"] for r in results)
    print(
        f"{n_queries} queries x {len(total)} planners (seed {args.seed}) on {len(jobs)} maps, "
        f"{where['kind']} x {where['workers']}, {time.time() - t0:.0f} s\n"
    )
    print(table(total))
    bad = [(n, e) for n, t in total.items() for e in t["examples"]]
    for name, e in bad[:20]:
        print(f"\n{name}: {e}")
    return 1 if any(k.startswith("v:") for t in total.values() for k in t["counts"]) else 0


if __name__ == "__main__":
    sys.exit(main())
