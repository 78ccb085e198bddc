"""``petropath sweep SPEC.yaml --out DIR``: planners x parameter grids x maps x queries, on any executor.

Also the ``--scheduler`` option shared with ``petropath experiments``.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import click

__all__ = ["sweep_cmd", "scheduler_option"]


def scheduler_option(func: Any) -> Any:
    """``--scheduler ADDRESS|local``: run the trials on Dask instead of local processes."""
    return click.option(
        "--scheduler",
        default=None,
        metavar="ADDRESS|local",
        help="run the trials on a Dask cluster: a scheduler address (tcp://host:8786), or 'local' for a "
        "LocalCluster on this machine (needs pip install 'petropath[dask]'); default: local processes",
    )(func)


@click.command("sweep")
@click.argument("spec_path", metavar="SPEC.yaml", type=click.Path(dir_okay=False))
@click.option("--out", "out_dir", type=click.Path(file_okay=False), required=True, help="output folder")
@scheduler_option
@click.option("--jobs", type=click.IntRange(min=1), default=None, help="worker processes (default: all cores)")
@click.option(
    "--resume", is_flag=True, help="continue an interrupted sweep in --out: recorded trials are not run again"
)
@click.option(
    "--batch",
    type=click.IntRange(min=1),
    default=1,
    show_default=True,
    help="trials per task (larger batches cut a cluster's per-task overhead on tiny trials)",
)
@click.option("--no-progress", is_flag=True, help="no progress bar")
def sweep_cmd(spec_path, out_dir, scheduler, jobs, resume, batch, no_progress) -> None:
    """Run a sweep spec (see examples/sweep.yaml) and write records.parquet, records.csv, records.jsonl."""
    from petropath.sweeps import open_executor
    from petropath.sweeps.spec import load_sweep_spec
    from petropath.sweeps.sweep import run_sweep

    spec = load_sweep_spec(spec_path)
    out = Path(out_dir)
    if resume and not (out / "records.jsonl").exists():
        raise click.UsageError(f"--resume: {out} holds no records.jsonl to continue")
    if not resume and (out / "records.jsonl").exists():
        raise click.UsageError(f"{out} holds records already: pass --resume to continue, or choose a new --out")
    with open_executor(scheduler, jobs=jobs or os.cpu_count() or 1) as executor:

        def banner(trials: int, resumed: int) -> None:  # once everything is checked: no error line follows it
            click.echo(
                f"{spec.name}: {trials} trials{f' ({resumed} resumed)' if resumed else ''} on "
                f"{executor.describe()['kind']} ({executor.workers} workers)",
                err=True,
            )

        run = run_sweep(
            spec, out, executor=executor, resume=resume, batch=batch, progress=not no_progress, on_start=banner
        )
    meta = run["meta"]
    statuses: dict[str, int] = {}
    for r in run["records"]:
        statuses[r["status"]] = statuses.get(r["status"], 0) + 1
    summary = ", ".join(f"{n} {s}" for s, n in sorted(statuses.items()))
    click.echo(
        f"{meta['trials']} trials ({meta['ran_trials']} run now, {meta['resumed_trials']} resumed): {summary}; "
        f"wrote {out}/records.parquet, records.csv, records.jsonl, run.json in {meta['wall_time_s']:.1f} s"
    )
