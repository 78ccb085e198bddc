"""A general sweep end to end: spec -> trials on an executor -> records -> tidy tables.

``run_sweep(spec, out_dir)`` writes into ``out_dir``:

* ``records.jsonl``: the record store, one line per trial as it finished (paths included);
  with ``resume=True`` the trials already there are not run again;
* ``records.parquet`` and ``records.csv``: one row per trial in spec order, scalar columns only
  (options flattened to ``opt_<name>``; the path stays in the JSONL);
* ``run.json``: the spec's file (absolute path), its text and sha256 (what reproduces the run), seed,
  trial counts, executor, machine, versions, wall time.
"""

from __future__ import annotations

import csv
import hashlib
import json
import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from petropath._files import writing
from petropath._validate import show as _show
from petropath.errors import InvalidParameter, RecordStoreError
from petropath.sweeps.executors import Executor, LocalExecutor
from petropath.sweeps.meta import machine, versions
from petropath.sweeps.run import run_tasks
from petropath.sweeps.spec import SweepSpec
from petropath.sweeps.store import RecordStore, to_json_line
from petropath.sweeps.trials import COLUMN_TYPES, RECORD_FIELDS, run_sweep_trial, sweep_tasks

__all__ = ["run_sweep", "tidy_rows", "write_tables"]

_NESTED = ("options", "path")


def tidy_rows(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Flat rows: options spread into ``opt_<name>`` columns, the path left out."""
    opt_names = sorted({k for r in records for k in r.get("options", {})})
    rows = []
    for r in records:
        row = {k: v for k, v in r.items() if k not in _NESTED}
        opts = r.get("options", {})
        row.update({f"opt_{k}": opts.get(k) for k in opt_names})
        rows.append(row)
    return rows


def _columns(rows: list[dict[str, Any]]) -> list[str]:
    cols: dict[str, None] = {}
    for r in rows:
        cols.update(dict.fromkeys(r))
    return list(cols)


def _require_pyarrow() -> None:
    try:
        import pyarrow  # noqa: F401
    except ImportError:  # the optional extra is not installed: say so before any trial runs
        raise InvalidParameter(
            "petropath sweep writes Parquet through pyarrow: pip install 'petropath[dask]'"
        ) from None


def write_tables(
    records: list[dict[str, Any]], out_dir: str | os.PathLike, types: dict[str, str] | None = None
) -> list[Path]:
    """Write ``records.parquet`` (pyarrow) and ``records.csv`` from the records; return the paths.

    A column whose values mix types (an option that is 2 in one variant and "adaptive" in
    another) is written as text in Parquet, so every column has one type; a column null in every
    row gets its type from ``types`` (column -> pyarrow type name), if there.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    out = Path(out_dir)
    rows = tidy_rows(records)
    cols = _columns(rows)
    arrays = {}
    for c in cols:
        values = [r.get(c) for r in rows]
        try:
            arrays[c] = pa.array(values)
            if pa.types.is_null(arrays[c].type) and c in (types or {}):
                arrays[c] = pa.array(values, type=types[c])
        except (pa.ArrowInvalid, pa.ArrowTypeError, TypeError, OverflowError):
            arrays[c] = pa.array([v if v is None or isinstance(v, str) else json.dumps(v) for v in values])
    table = pa.table(arrays) if cols else pa.table({})
    with writing(out / "records.parquet") as final:
        pq.write_table(table, out / "records.parquet.tmp")
        os.replace(out / "records.parquet.tmp", final)
    with writing(out / "records.csv") as final:  # a failure names the file the user asked for
        with open(out / "records.csv.tmp", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=cols)
            w.writeheader()
            for r in rows:
                w.writerow({k: "" if r.get(k) is None else r.get(k) for k in cols})
        os.replace(out / "records.csv.tmp", final)
    return [out / "records.parquet", out / "records.csv"]


def run_sweep(
    spec: SweepSpec,
    out_dir: str | os.PathLike,
    *,
    executor: Executor | None = None,
    resume: bool = False,
    batch: int = 1,
    progress: bool = False,
    on_start: Callable[[int, int], None] | None = None,
) -> dict[str, Any]:
    """Run every trial of ``spec`` (those not yet in ``out_dir`` with ``resume``) and write the tables.

    ``on_start(trials, resumed)``, if given, is called once everything is checked (pyarrow, the
    spec's trials, the record store and its records) and just before the first trial runs: a
    banner printed there is never followed by an input error.

    Returns ``{"records": [...], "meta": {...}, "files": [...]}``, records in spec order.
    """
    _require_pyarrow()
    out = Path(out_dir)
    t0 = time.time()
    tasks = sweep_tasks(spec)
    ids = [tid for tid, _ in tasks]
    own = executor is None
    executor = executor or LocalExecutor(1)
    try:
        with RecordStore(out / "records.jsonl", resume=resume, required=RECORD_FIELDS) as store:
            foreign = set(store.records) - set(ids)
            if foreign:
                raise RecordStoreError(
                    f"{store.path} holds {len(foreign)} records of trials this spec does not have: "
                    "resume with the same spec, or write to a new folder"
                )
            names = sorted({str(r.get("sweep")) for r in store.records.values()} - {spec.name})
            if names:  # the name is in every record, not in the trial id: the table would mix both
                raise RecordStoreError(
                    f"{store.path} holds records of the sweep named {_show(names[0])}, this spec is named "
                    f"{_show(spec.name)}: resume with the same spec, or write to a new folder"
                )
            resumed = len(store)
            if on_start is not None:
                on_start(len(ids), resumed)
            ran = run_tasks(
                tasks, run_sweep_trial, executor=executor, store=store, batch=batch, progress=progress, desc=spec.name
            )
            records = [store.records[tid] for tid in dict.fromkeys(ids)]
    finally:
        if own:
            executor.close()
    files = write_tables(records, out, COLUMN_TYPES)
    meta = {
        "spec": spec.source,
        "spec_sha256": hashlib.sha256(spec.text.encode()).hexdigest() if spec.text else None,
        "spec_text": spec.text or None,
        "name": spec.name,
        "seed": spec.seed,
        "repeats": spec.repeats,
        "trials": len(records),
        "resumed_trials": resumed,
        "ran_trials": ran,
        "executor": executor.describe(),
        "machine": machine(),
        "versions": versions(),
        "started": time.strftime("%Y-%m-%dT%H:%M:%S", time.localtime(t0)),
        "wall_time_s": time.time() - t0,
    }
    with writing(out / "run.json") as p:
        p.write_text(to_json_line(meta) + "\n")
    return {"records": records, "meta": meta, "files": [*files, out / "records.jsonl", out / "run.json"]}
