"""The paper's experiments end to end: trials -> records -> tables, figures, verdicts -> files.

``run_experiments(out_dir, config)`` writes into ``out_dir``:

* ``records.csv`` and ``records.jsonl`` (one tidy record per trial, paths in the JSON),
* ``run.json`` (configuration, seeds, versions, machine, wall time),
* ``tables.md`` (every table and the verdict table), and ``figures/*.png``.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from petropath._files import output_dir, writing
from petropath.experiments import tables
from petropath.experiments.runner import run_trials
from petropath.experiments.spec import CORNER, EXPERIMENTS, GUIDED, ORIGINAL, MapSpec, RunConfig, paper_trials
from petropath.sweeps.meta import machine as _machine
from petropath.sweeps.meta import versions as _versions
from petropath.sweeps.store import to_json_line

__all__ = ["run_experiments", "write_docs"]


def _jsonable(v: Any) -> Any:
    if isinstance(v, float) and not np.isfinite(v):
        return None
    if isinstance(v, dict):
        return {k: _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, np.generic):
        return v.item()
    return v


def _write_records(out: Path, records: list[dict[str, Any]]) -> None:
    # records.jsonl was the run's record store (in finishing order); rewrite it in trial order,
    # atomically, so an interruption here leaves the store intact for --resume
    tmp = out / "records.jsonl.tmp"
    with writing(out / "records.jsonl") as final:
        with open(tmp, "w") as f:
            for r in records:
                f.write(to_json_line(r) + "\n")
        os.replace(tmp, final)
    flat_keys = [k for k in records[0] if k not in ("path", "time_runs_s")] if records else []
    with writing(out / "records.csv") as p, open(p, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=flat_keys, extrasaction="ignore")
        w.writeheader()
        for r in records:
            row = {k: r.get(k) for k in flat_keys}  # a record resumed from an older run may lack a newer field
            w.writerow({k: json.dumps(v, sort_keys=True) if isinstance(v, (dict, list)) else v for k, v in row.items()})


def _tables_markdown(records: list[dict[str, Any]], config: RunConfig) -> str:
    parts = ["# The paper's experiments, reproduced\n"]
    baselines = {"corner": "original", "guidance": "corner", "step": "step_1", "rrt": "original"}
    for exp in config.experiments:
        title, ref, variants = EXPERIMENTS[exp]
        parts.append(f"\n## {title} ({ref})\n")
        parts.append(
            "Variants: "
            + "; ".join(f"`{v.key}` = {v.label}" + (" [paper]" if v.paper else "") for v in variants)
            + "\n"
        )
        seeds = ", ".join(map(str, config.paper_seeds))
        parts.append(f"\n### The paper's maps, one row each (100 x 100 cells, seeds {seeds})\n\n")
        parts.append(tables.to_markdown(tables.paper_maps_table(records, exp, config.paper_seeds)))
        for size, label in ((10.0, "100 x 100"), (50.0, "500 x 500, (10, 10) -> (490, 490)")):
            rows = tables.summary_table(records, exp, size, baselines[exp])
            if rows:
                parts.append(f"\n### Over all seeds, {label}: mean ± sd, ratios are medians of per-map ratios\n\n")
                parts.append(tables.to_markdown(rows))
    parts.append("\n## Verdicts\n\n")
    if config.repeats < 3:
        # a verdict on time from one timed run per trial can flip between identical runs on a
        # shared machine (a QA pair of --quick runs: "an order of magnitude" confirmed, then partly)
        parts.append(
            f"Times are the median of {config.repeats} timed run(s) per trial: verdicts on time near their "
            "threshold can differ between runs; lengths, costs and expansions do not.\n\n"
        )
    parts.append(tables.to_markdown(tables.verdicts(records)))
    return "".join(parts)


def _figures(out: Path, records: list[dict[str, Any]], config: RunConfig, sim: dict[str, Any] | None) -> list[Path]:
    from petropath import plotting
    from petropath.api import plan
    from petropath.maps.plant import plant_query

    figs = out / "figures"
    figs.mkdir(parents=True, exist_ok=True)
    made: list[Path] = []
    seed = config.paper_seeds[0]
    big = MapSpec(config.large_seeds[0], 50.0) if config.large_seeds else MapSpec(seed, 10.0)
    grid = big.build()
    s, g = plant_query(grid)
    if any(r["experiment"] == "corner" for r in records):  # not for a run without corner trials
        res = [plan(grid, s, g, v.planner, **v.options_dict()) for v in (ORIGINAL, CORNER)]
        made.append(
            plotting.save_figure(
                plotting.plot_panels(
                    grid,
                    res,
                    [
                        f"{v.label}\n{r.length_m:.2f} m, {r.time_s * 1e3:.0f} ms"
                        for v, r in zip((ORIGINAL, CORNER), res, strict=True)
                    ],
                    show_explored=False,
                ),
                figs / "fig6_corner_paths.png",
            )
        )

    def per_seed(exp: str, key: str, field: str, scale: float = 1.0) -> list[float]:
        by = {
            r["map_seed"]: r
            for r in records
            if r["experiment"] == exp and r["variant"] == key and r["map_size_m"] == 10.0
        }
        return [
            by[s][field] * scale if s in by and by[s]["status"] == "success" else float("nan")
            for s in config.paper_seeds
        ]

    x = [f"map {s}" for s in config.paper_seeds]
    if "corner" in config.experiments:
        made.append(
            plotting.save_figure(
                plotting.line_chart(
                    x,
                    {
                        ORIGINAL.label: per_seed("corner", "original", "time_s", 1e3),
                        CORNER.label: per_seed("corner", "corner", "time_s", 1e3),
                        "A* octile (optimal)": per_seed("corner", "octile", "time_s", 1e3),
                    },
                    xlabel="experiment",
                    ylabel="planning time (ms)",
                    title="Planning time before and after the corner constraint",
                ),
                figs / "fig7_corner_time.png",
            )
        )
        made.append(
            plotting.save_figure(
                plotting.line_chart(
                    x,
                    {
                        ORIGINAL.label: per_seed("corner", "original", "length_m"),
                        CORNER.label: per_seed("corner", "corner", "length_m"),
                        "A* octile (optimal)": per_seed("corner", "octile", "length_m"),
                    },
                    xlabel="experiment",
                    ylabel="path length (m)",
                    title="Path length before and after the corner constraint",
                ),
                figs / "fig8_corner_length.png",
            )
        )
    small = MapSpec(seed, 10.0).build()
    s, g = plant_query(small)
    if "guidance" in config.experiments:
        res = [plan(small, s, g, v.planner, **v.options_dict()) for v in (CORNER, GUIDED)]
        made.append(
            plotting.save_figure(
                plotting.plot_panels(
                    small,
                    res,
                    [
                        f"{v.label}\n{r.expanded} expanded, {r.length_m:.2f} m"
                        for v, r in zip((CORNER, GUIDED), res, strict=True)
                    ],
                ),
                figs / "fig9_guidance_explored.png",
            )
        )
        made.append(
            plotting.save_figure(
                plotting.bar_chart(
                    x,
                    {
                        CORNER.label: per_seed("guidance", "corner", "time_s", 1e3),
                        GUIDED.label: per_seed("guidance", "guided", "time_s", 1e3),
                        "weighted w=1.5": per_seed("guidance", "weighted_1.5", "time_s", 1e3),
                    },
                    xlabel="experiment",
                    ylabel="search time (ms, log)",
                    title="Search time with and without direction guidance",
                    log=True,
                ),
                figs / "fig10_guidance_time.png",
            )
        )
    if "step" in config.experiments:
        _, _, steps = EXPERIMENTS["step"]
        res = [plan(small, s, g, v.planner, **v.options_dict()) for v in steps]
        made.append(
            plotting.save_figure(
                plotting.plot_panels(
                    small, res, [f"{v.label}\n{r.expanded} expanded" for v, r in zip(steps, res, strict=True)], ncols=3
                ),
                figs / "fig11_steps.png",
            )
        )
    if "rrt" in config.experiments:
        _, _, vs = EXPERIMENTS["rrt"]
        eff = {}
        for v in vs:
            vals = [
                r["efficiency_m_per_s"]
                for r in records
                if r["experiment"] == "rrt"
                and r["variant"] == v.key
                and r["map_size_m"] == 10.0
                and r["status"] == "success"
            ]
            eff[v.label] = [float(np.median(vals)) if vals else float("nan")]
        made.append(
            plotting.save_figure(
                plotting.bar_chart(
                    ["100 x 100 maps"],
                    eff,
                    xlabel="",
                    ylabel="length / planning time (m/s), log",
                    title="Table 4: the paper's efficiency",
                    log=True,
                ),
                figs / "table4_efficiency.png",
            )
        )
    if sim is not None:
        made.append(sim["figure"])
    return made


def _simulate(out: Path, seed: int, planner: str = "improved_astar") -> dict[str, Any]:
    """Fig. 12: a temporary obstacle on the global path, and the DWA run around it.

    The global planner is the improved A* (interval step), as in the paper's closing section.
    """
    from petropath import plotting
    from petropath.local import place_temporary_obstacles, simulate
    from petropath.maps.plant import plant_query

    grid = MapSpec(seed, 10.0).build()
    start, goal = plant_query(grid)
    scenario = place_temporary_obstacles(grid, start, goal, 1, seed=seed, planner=planner)
    result = simulate(scenario.known_map, scenario.start, scenario.goal, true_map=scenario.true_map, planner=planner)
    fig = plotting.plot_simulation(grid, result, temporary=scenario.mask)
    path = plotting.save_figure(fig, out / "figures" / "fig12_local_planning.png")
    return {
        "figure": path,
        "map": grid.name,
        "seed": seed,  # of the map and of the obstacles' placement: the run can be replayed
        "global_planner": planner,
        "temporary_obstacles": len(scenario.obstacles),
        "obstacles": [o.as_dict() for o in scenario.obstacles],
        "status": result.status.value,
        "collided": bool(result.collided),
        "min_clearance_m": round(float(result.min_clearance_m), 4),
        "robot_radius_m": float(result.robot_radius_m),
        "replans": int(result.replans),
        "driven_m": round(float(result.driven_length_m), 3),
        "sim_time_s": round(float(result.sim_time_s), 2),
    }


def run_experiments(
    out_dir: str | Path,
    config: RunConfig | None = None,
    *,
    jobs: int = 1,
    progress: bool = False,
    scheduler: str | None = None,
    resume: bool = False,
) -> dict[str, Any]:
    """Run the configured experiments and write every table, figure and record into ``out_dir``.

    ``scheduler`` runs the trials on Dask (an address, or ``"local"``) instead of ``jobs`` local
    processes. Records go to ``out_dir/records.jsonl`` as trials finish; ``resume`` keeps the
    ones already there and runs only the rest.
    """
    from petropath.sweeps import RecordStore, open_executor

    config = config or RunConfig()
    out = Path(out_dir)
    t0 = time.time()
    trials = paper_trials(config)
    # the folder is made once the executor is up (it connects on opening): a scheduler that
    # cannot be reached left an empty --out folder behind
    with (
        open_executor(scheduler, jobs=jobs) as executor,
        RecordStore(
            output_dir(out) / "records.jsonl", resume=resume, required=("experiment", "variant", "status")
        ) as store,
    ):
        resumed = len(store)
        records = run_trials(trials, progress=progress, executor=executor, store=store)
        executor_info = executor.describe()
    _write_records(out, records)
    sim = _simulate(out, config.paper_seeds[0]) if config.simulate else None
    md = _tables_markdown(records, config)
    if sim is not None:
        md += "\n## Local planning (Fig. 12)\n\n" + tables.to_markdown(
            [{k: str(v) for k, v in sim.items() if k not in ("figure", "obstacles")}]
        )
    figures = _figures(out, records, config, sim)
    with writing(out / "tables.md") as p:
        p.write_text(md)
    meta = {
        "config": asdict(config),
        "trials": len(trials),
        "jobs": jobs,
        "executor": executor_info,
        "resumed_trials": resumed,
        "machine": _machine(),
        "versions": _versions(),
        "started": time.strftime("%Y-%m-%dT%H:%M:%S", time.localtime(t0)),
        "wall_time_s": time.time() - t0,
        "figures": [str(p.relative_to(out)) for p in figures],
        "simulation": {k: v for k, v in (sim or {}).items() if k != "figure"},
    }
    with writing(out / "run.json") as p:
        p.write_text(json.dumps(_jsonable(meta), indent=2) + "\n")
    return {"records": records, "tables_md": md, "figures": figures, "meta": meta, "out": out}


def write_docs(run: dict[str, Any], docs_dir: str | Path, command: str) -> Path:
    """Write ``docs/experiments.md`` (tables, figures, verdicts, the command) from a finished run."""
    docs = Path(docs_dir)
    fig_dir = docs / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    for p in run["figures"]:
        shutil.copy(p, fig_dir / Path(p).name)
    meta = run["meta"]
    head = (
        f"# Experiments\n\nGenerated by `{command}` on {meta['started']} "
        f"({meta['machine']['cpus']} CPUs, {meta['machine']['cpu'] or 'unknown CPU'}; {meta['trials']} trials, "
        f"{meta['wall_time_s']:.0f} s wall). Versions: "
        + ", ".join(f"{k} {v}" for k, v in meta["versions"].items())
        + ".\n\n"
        + (f"Times are medians of {n} runs" if (n := meta["config"]["repeats"]) > 1 else "Times are single runs")
        + " in one process; compare ratios within a table, not across machines.\n\n"
    )
    figs = "\n## Figures\n\n" + "".join(f"![{Path(p).stem}](figures/{Path(p).name})\n\n" for p in run["figures"])
    body = run["tables_md"].split("\n", 1)[1]
    path = docs / "experiments.md"
    with writing(path) as p:
        p.write_text(head + body + figs)
    return path
