#!/usr/bin/env python3
"""Ablation of the paper's options against plain A* (octile), printed as a Markdown table.

Queries: seeded plant maps (100 x 100 and 500 x 500 cells at 0.1 m, the corner-to-corner
:func:`~petropath.maps.plant.plant_query`) and the Moving AI maps in tests/data/movingai (the
longest few scenario lines of each, 1 m cells). Every configuration runs on the same queries in
the same process; each query's time is the best of ``--repeat`` runs (the kernel is compiled
before timing). For each configuration the table gives the median over queries of its
time, expansions, length, number of turns and travel time (petropath.motion: the default
Robot stopping to pivot at every corner, the map's resolution) *divided by plain A*'s on the same query* (queries where
both succeeded; turns only where plain A* turns at all), the largest turn seen, and the success
rate.

    /work/venv/bin/python benchmarks/ablation.py            # full run (a few minutes)
    /work/venv/bin/python benchmarks/ablation.py --quick    # small maps only
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

import petropath as pp
from petropath.maps.formats import read_movingai_map, read_movingai_scen
from petropath.maps.plant import plant_query
from petropath.metrics import turn_angles_deg
from petropath.motion import path_travel_time_s

ROOT = Path(__file__).resolve().parents[1]
MOVINGAI = ROOT / "tests" / "data" / "movingai"

#: (label, planner, options); the first is the baseline every ratio divides by
CONFIGS: list[tuple[str, str, dict[str, Any]]] = [
    ("A* octile (baseline)", "astar", {}),
    ("corner constraint 45", "astar", {"max_turn_deg": 45}),
    ("turn penalty 0.5", "astar", {"turn_penalty": 0.5}),
    ("direction guided (eq. 19)", "astar", {"heuristic": "direction_guided"}),
    ("weighted A* w=1.5", "astar", {"heuristic_weight": 1.5}),
    ("weighted A* w=2", "astar", {"heuristic_weight": 2.0}),
    ("step 2", "astar", {"step_cells": 2}),
    ("step 3", "astar", {"step_cells": 3}),
    ("step 4", "astar", {"step_cells": 4}),
    ("step adaptive", "astar", {"step_cells": "adaptive"}),
    ("corner 45 + direction guided", "astar", {"max_turn_deg": 45, "heuristic": "direction_guided"}),
    ("corner 45 + step 2", "astar", {"max_turn_deg": 45, "step_cells": 2}),
    ("direction guided + step 2", "astar", {"heuristic": "direction_guided", "step_cells": 2}),
    ("improved_astar (45 + eq. 19 + step 2)", "improved_astar", {}),
    ("paper_astar (Manhattan)", "paper_astar", {}),
]


@dataclass
class Query:
    label: str
    grid: pp.GridMap
    start: tuple[int, int]
    goal: tuple[int, int]


@dataclass
class Row:
    times: list[float] = field(default_factory=list)
    expanded: list[float] = field(default_factory=list)
    length: list[float] = field(default_factory=list)
    turns: list[float] = field(default_factory=list)
    travel: list[float] = field(default_factory=list)
    max_turn: float = 0.0
    solved: int = 0
    total: int = 0


def build_queries(quick: bool, seeds: int, scen_per_map: int) -> list[Query]:
    qs: list[Query] = []
    sizes = [10.0] if quick else [10.0, 50.0]
    for size_m in sizes:
        for seed in range(seeds):
            g = pp.plant_map(seed, width_m=size_m, height_m=size_m)
            s, t = plant_query(g)
            qs.append(Query(f"plant{g.width}-{seed}", g, s, t))
    maps = sorted(MOVINGAI.glob("*.map"))
    if quick:
        maps = [m for m in maps if m.name == "arena.map"]
    for m in maps:
        g = read_movingai_map(m)
        scen = read_movingai_scen(m.with_name(m.name + ".scen"))
        longest = sorted(scen, key=lambda sc: sc.optimal_length)[-scen_per_map:]
        for sc in longest:
            qs.append(Query(f"{m.stem}:{sc.start}->{sc.goal}", g, sc.start, sc.goal))
    return qs


def run(queries: list[Query], repeat: int) -> dict[str, Row]:
    rows = {label: Row() for label, _, _ in CONFIGS}
    pp.plan(pp.GridMap(np.zeros((3, 3), bool)), (0, 0), (2, 2))  # compile the kernel once
    for q in tqdm(queries, desc="queries", file=sys.stderr):
        base = None
        for label, planner, opts in CONFIGS:
            best = None
            for _ in range(repeat):
                r = pp.plan(q.grid, q.start, q.goal, planner, **opts)
                if best is None or r.time_s < best.time_s:
                    best = r
            assert best is not None
            row = rows[label]
            row.total += 1
            if not best.success:
                continue
            row.solved += 1
            turns = turn_angles_deg(best.path)
            rec = {
                "time": best.time_s,
                "expanded": float(best.expanded),
                "length": best.length,
                "turns": float(len(turns)),
                "travel": path_travel_time_s(q.grid, best.path),
            }
            row.max_turn = max(row.max_turn, float(turns.max()) if len(turns) else 0.0)
            if base is None:  # the baseline comes first
                base = rec
            for key in ("time", "expanded", "length", "turns", "travel"):
                if base[key] > 0:
                    getattr(row, "times" if key == "time" else key).append(rec[key] / base[key])
    return rows


def med(values: list[float]) -> str:
    return f"{statistics.median(values):.3f}" if values else "-"


def table(rows: dict[str, Row]) -> str:
    out = [
        "| configuration | time | expansions | length | turns | travel time | max turn (deg) | success |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for label, row in rows.items():
        out.append(
            f"| {label} | {med(row.times)} | {med(row.expanded)} | {med(row.length)} | {med(row.turns)} | "
            f"{med(row.travel)} | {row.max_turn:.0f} | {row.solved}/{row.total} |"
        )
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="100 x 100 plant maps and arena only")
    ap.add_argument("--seeds", type=int, default=5, help="plant map seeds per size (default 5)")
    ap.add_argument("--scen", type=int, default=3, help="longest scenario lines per Moving AI map (default 3)")
    ap.add_argument("--repeat", type=int, default=3, help="runs per query, best time kept (default 3)")
    args = ap.parse_args(argv)
    queries = build_queries(args.quick, args.seeds, args.scen)
    t0 = time.perf_counter()
    rows = run(queries, args.repeat)
    print(f"## Ablation vs plain A* (octile): {len(queries)} queries, medians of per-query ratios\n")
    print(table(rows))
    t45 = rows["corner constraint 45"].times
    if t45:
        print(
            f"\nCorner constraint 45 vs plain A* time: median {statistics.median(t45):.2f}x, "
            f"max {max(t45):.2f}x (target <= 3x). Wall time {time.perf_counter() - t0:.0f} s."
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
