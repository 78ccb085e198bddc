"""A general sweep's trials: one (variant, map, query), planned ``repeats`` times, as a tidy record.

:func:`sweep_tasks` expands a :class:`~petropath.sweeps.spec.SweepSpec` into ``(trial_id, trial)``
tasks; :func:`run_sweep_trial` runs one anywhere (it rebuilds the map from its recipe) and returns
a flat record whose metrics are recomputed from the returned path by
:func:`petropath.metrics.path_metrics`. A planner with a ``seed`` parameter gets the sweep's seed
unless the spec sets one, and the record says which.
"""

from __future__ import annotations

import dataclasses
import statistics
from dataclasses import dataclass
from typing import Any

from petropath.api import plan
from petropath.errors import SweepSpecError
from petropath.metrics import path_metrics
from petropath.planners.registry import get_planner
from petropath.sweeps.spec import MapRef, Query, SweepSpec, Variant, same_value
from petropath.sweeps.store import trial_id

__all__ = ["SweepTrial", "sweep_tasks", "run_sweep_trial", "RECORD_FIELDS", "COLUMN_TYPES"]

#: fields a sweep's record read back on resume must have (see :func:`run_sweep_trial`)
RECORD_FIELDS = ("sweep", "planner", "variant", "map", "status", "time_s")
#: Parquet types of the record fields that may be null: a column null in every row (no scen
#: query, no map file, every trial failed) was typed ``null`` and did not concatenate with others
COLUMN_TYPES = {
    **dict.fromkeys(("planner_seed", "map_seed", "query_seed", "turns"), "int64"),
    **dict.fromkeys(("map_file", "reason"), "string"),
    **dict.fromkeys(("scen_optimal_length", "cost", "length_cells", "length_m", "max_turn_deg", "total_turn_deg",
                     "min_clearance_m", "travel_time_s"), "float64"),
}  # fmt: skip
#: path metrics a trial without a path records as null (missing), as its length and cost
_TURN_FIELDS = ("turns", "max_turn_deg", "total_turn_deg")


@dataclass(frozen=True)
class SweepTrial:
    """Everything one trial needs, picklable and small (the map travels as its recipe)."""

    sweep: str
    variant: Variant
    map: MapRef
    query: Query
    repeats: int

    def definition(self) -> dict[str, Any]:
        """What the trial is: its id is made from this. Besides what decides the result, the
        variant's label and which query of the map it is (kind and index), so that two trials of
        the spec never share an id (a second variant with another label, a scen line equal to a
        random pair, were merged into one record before)."""
        return {
            "planner": self.variant.planner,
            "label": self.variant.label,
            "query": [self.query.kind, self.query.index],
            "options": self.variant.options_dict(),
            "map": self.map.identity(),
            "start": list(self.query.start),
            "goal": list(self.query.goal),
            "repeats": self.repeats,
        }


def _seeded(variant: Variant, seed: int) -> Variant:
    names = {f.name for f in dataclasses.fields(get_planner(variant.planner).params_type)}
    if "seed" not in names or "seed" in variant.options_dict():
        return variant
    return dataclasses.replace(variant, options=tuple(sorted({**variant.options_dict(), "seed": seed}.items())))


def sweep_tasks(spec: SweepSpec) -> list[tuple[str, SweepTrial]]:
    """Every trial of the spec with its id, map by map, query by query, variant by variant."""
    variants = [_seeded(v, spec.seed) for v in spec.variants]
    out = []
    seen: dict[str, SweepTrial] = {}
    for m in spec.maps:
        for q in m.queries:
            for v in variants:
                t = SweepTrial(spec.name, v, m.ref, q, spec.repeats)
                tid = trial_id(t.definition())
                # options 1 and 1.0 are one trial, also under the labels "w=1" and "w=1.0" of one grid
                same = trial_id(same_value({**t.definition(), "label": v.entry_label or v.label}))
                if same in seen:  # the same variant on the same query twice: one record would hide the other
                    raise SweepSpecError(
                        f"the spec asks for one trial twice: {v.label} on {m.ref.label}, {q.kind} query {q.index} "
                        "(give the variants different labels or options, and each scen line once)"
                    )
                seen[same] = t
                out.append((tid, t))
    return out


def run_sweep_trial(trial: SweepTrial) -> dict[str, Any]:
    """Plan the trial ``repeats`` times (same answer each time; the median time is kept)."""
    grid = trial.map.build()
    opts = trial.variant.options_dict()
    q = trial.query
    times = []
    result = None
    for _ in range(trial.repeats):
        result = plan(grid, q.start, q.goal, trial.variant.planner, **opts)
        times.append(result.time_s)
    assert result is not None
    metrics = path_metrics(grid, result.path)
    if len(result.path) == 0:  # no path: no turns either (path_metrics says 0, like a straight path)
        metrics.update(dict.fromkeys(_TURN_FIELDS))
    return {
        "sweep": trial.sweep,
        "planner": trial.variant.planner,
        "variant": trial.variant.label,
        "options": opts,
        "planner_seed": opts.get("seed"),
        "map": trial.map.label,
        "map_kind": trial.map.kind,
        "map_seed": trial.map.seed,
        "map_file": trial.map.path,
        "map_width": grid.width,
        "map_height": grid.height,
        "resolution_m": grid.resolution_m,
        "inflate_m": trial.map.inflate_m,
        "query_kind": q.kind,
        "query_index": q.index,
        "query_seed": q.seed,
        "start_x": q.start[0],
        "start_y": q.start[1],
        "goal_x": q.goal[0],
        "goal_y": q.goal[1],
        "scen_optimal_length": q.optimal_length,
        "repeats": trial.repeats,
        "status": result.status.value,
        "reason": result.reason,
        "time_s": statistics.median(times),
        "expanded": int(result.expanded),
        "cost": float(result.cost),
        **{k: metrics[k] for k in metrics},
        "path": result.path.tolist(),
    }
