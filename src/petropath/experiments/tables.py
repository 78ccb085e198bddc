"""Tables and verdicts, made from records only (see :mod:`petropath.experiments.runner`)."""

from __future__ import annotations

import math
import statistics
from collections import defaultdict
from collections.abc import Sequence
from typing import Any

from petropath.experiments.spec import EXPERIMENTS

__all__ = ["paper_maps_table", "summary_table", "verdicts", "to_markdown", "paired_ratios"]

Record = dict[str, Any]

#: columns per experiment: (record field, header, format)
_COLUMNS: dict[str, list[tuple[str, str, str]]] = {
    "corner": [
        ("time_s", "time (ms)", "ms"),
        ("length_m", "length (m)", ".2f"),
        ("turns", "turns", ".0f"),
        ("max_turn_deg", "largest turn (deg)", ".0f"),
        ("travel_time_s", "travel (s)", ".2f"),
        ("trajectory_travel_time_s", "smoothed travel (s)", ".2f"),
    ],
    "guidance": [("time_s", "time (ms)", "ms"), ("expanded", "expanded", ".0f"), ("length_m", "length (m)", ".2f")],
    "step": [
        ("expanded", "expanded", ".0f"),
        ("time_s", "time (ms)", "ms"),
        ("length_m", "length (m)", ".2f"),
        ("turns", "turns", ".0f"),
    ],
    "rrt": [
        ("length_m", "length (m)", ".2f"),
        ("time_s", "time (ms)", "ms"),
        ("efficiency_m_per_s", "efficiency (m/s of planning)", ".1f"),
        ("turns", "turns", ".0f"),
    ],
}


def _fmt(value: Any, fmt: str) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    if fmt == "ms":
        return f"{value * 1e3:.2f}"
    return format(value, fmt)


def _ok(records: Sequence[Record]) -> list[Record]:
    return [r for r in records if r["status"] == "success"]


def paper_maps_table(
    records: Sequence[Record], experiment: str, seeds: Sequence[int], size_m: float = 10.0
) -> list[dict[str, str]]:
    """One row per map (the paper's five experiments), one column group per variant."""
    _, _, variants = EXPERIMENTS[experiment]
    cols = _COLUMNS[experiment]
    by = {
        (r["variant"], r["map_seed"]): r for r in records if r["experiment"] == experiment and r["map_size_m"] == size_m
    }
    rows = []
    for seed in seeds:
        row = {"map": f"plant-{seed}"}
        for v in variants:
            r = by.get((v.key, seed))
            for fld, head, fmt in cols[:2]:
                val = r[fld] if r and r["status"] == "success" else None
                row[f"{v.key}: {head}"] = _fmt(val, fmt) if r else "n/a"
        rows.append(row)
    return rows


def _mean_sd(vals: list[float], fmt: str) -> str:
    vals = [v for v in vals if v is not None and math.isfinite(v)]
    if not vals:
        return "-"
    scale = 1e3 if fmt == "ms" else 1.0
    f = ".2f" if fmt == "ms" else fmt
    m = statistics.fmean(vals) * scale
    if len(vals) == 1:
        return format(m, f)
    return f"{format(m, f)} ± {format(statistics.stdev(vals) * scale, f)}"


def paired_ratios(
    records: Sequence[Record], experiment: str, a: str, b: str, field: str, size_m: float | None = None
) -> list[float]:
    """Per map, ``a``'s ``field`` divided by ``b``'s (both successful), for paired comparisons."""
    vals: dict[tuple[str, int, float], dict[str, float]] = defaultdict(dict)
    for r in records:
        if r["experiment"] != experiment or r["status"] != "success":
            continue
        if size_m is not None and r["map_size_m"] != size_m:
            continue
        vals[(r["map"], r["map_seed"], r["map_size_m"])][r["variant"]] = r[field]
    out = []
    for d in vals.values():
        if a in d and b in d and d[b] and math.isfinite(d[a]) and math.isfinite(d[b]):
            out.append(d[a] / d[b])
    return out


def summary_table(
    records: Sequence[Record], experiment: str, size_m: float, baseline: str | None = None
) -> list[dict[str, str]]:
    """Mean ± standard deviation per variant over every map of one size, plus ratios to ``baseline``."""
    _, _, variants = EXPERIMENTS[experiment]
    cols = _COLUMNS[experiment]
    rows = []
    sel = [r for r in records if r["experiment"] == experiment and r["map_size_m"] == size_m]
    for v in variants:
        rs = [r for r in sel if r["variant"] == v.key]
        if not rs:
            continue
        ok = _ok(rs)
        row = {
            "variant": v.label + (" [paper]" if v.paper else ""),
            "maps": str(len(rs)),
            "success": f"{len(ok)}/{len(rs)}",
        }
        for fld, head, fmt in cols:
            row[head] = _mean_sd([r[fld] for r in ok], fmt)
        if baseline and v.key != baseline:
            for fld, head, _ in cols[:2]:
                ratios = paired_ratios(sel, experiment, v.key, baseline, fld)
                row[f"{head.split(' (')[0]} / {baseline}"] = f"{statistics.median(ratios):.3f}" if ratios else "-"
        rows.append(row)
    return rows


def to_markdown(rows: Sequence[dict[str, str]]) -> str:
    if not rows:
        return "(no rows)\n"
    heads = list(rows[0])
    for r in rows[1:]:
        for h in r:
            if h not in heads:
                heads.append(h)
    lines = ["| " + " | ".join(heads) + " |", "|" + "|".join("---" for _ in heads) + "|"]
    for r in rows:
        lines.append("| " + " | ".join(str(r.get(h, "")) for h in heads) + " |")
    return "\n".join(lines) + "\n"


def _median(vals: list[float]) -> float:
    return statistics.median(vals) if vals else float("nan")


#: ratios within this of 1 count as equal (float noise in lengths and costs)
_TOL = 1e-6


def _lower(v: float, than: float = 1.0) -> bool:
    return v < than * (1 - _TOL)


def _higher(v: float) -> bool:
    return v > 1 + _TOL


def _share(vals: list[float], pred: Any) -> float:
    return sum(1 for v in vals if pred(v)) / len(vals) if vals else float("nan")


def _verdict_lower(ratios: list[float], strong: float = 1.0) -> str:
    """The verdict on "a is lower than b" from per-map ratios a / b.

    confirmed: lower (by the factor ``strong``) on >= 80 % of maps; partly: lower on most maps,
    or lower on some and higher on at most 20 % (mostly a tie); refuted: otherwise.
    """
    if not ratios:
        return "not measured"
    share = _share(ratios, lambda v: _lower(v, strong))
    higher = _share(ratios, _higher)
    if share >= 0.8:
        return "confirmed"
    if share > 0.5 or _lower(_median(ratios)):
        return "partly"
    if share > 0 and higher <= 0.2:
        return "partly (mostly equal)"
    return "refuted"


def verdicts(records: Sequence[Record]) -> list[dict[str, str]]:
    """Each claim of the paper beside our measured numbers and a verdict (with its baseline)."""
    out: list[dict[str, str]] = []

    def add(
        claim: str, paper: str, baseline: str, ratios: list[float], measured_what: str, verdict: str, strong: float = 1
    ) -> None:
        # a verdict on a factor (3x, an order of magnitude) says how often that factor held: "lower
        # on 100 %" beside "partly" read as a contradiction
        factor = f", below {strong:g}x on {_share(ratios, lambda v: _lower(v, strong)):.0%}" if strong != 1 else ""
        measured = (
            (
                f"median {measured_what} ratio {_median(ratios):.3f} over {len(ratios)} maps "
                f"(lower on {_share(ratios, _lower):.0%}, higher on {_share(ratios, _higher):.0%}{factor})"
            )
            if ratios
            else "not measured"
        )
        out.append({"claim": claim, "paper": paper, "baseline": baseline, "measured": measured, "verdict": verdict})

    for base, base_label in (("original", "original A* (Manhattan, as the paper)"), ("octile", "optimal A* (octile)")):
        r = paired_ratios(records, "corner", "corner", base, "length_m")
        add("corner constraint gives shorter paths", "Table 2, Fig. 8", base_label, r, "length", _verdict_lower(r))
        r = paired_ratios(records, "corner", "corner", base, "time_s")
        add("corner constraint plans faster", "Table 2, Fig. 7", base_label, r, "time", _verdict_lower(r))
        r = paired_ratios(records, "corner", "corner", base, "travel_time_s")
        add("obtuse turns make the route faster to drive", "eqs. 9-18", base_label, r, "travel time", _verdict_lower(r))
        r = paired_ratios(records, "corner", "corner", base, "trajectory_travel_time_s")
        add(
            "(ours) obtuse turns make the route faster to drive once both are smoothed into trajectories",
            "eqs. 9-18",
            base_label,
            r,
            "smoothed travel time",
            _verdict_lower(r),
        )
    r = paired_ratios(records, "corner", "corner_gd", "octile", "time_s")
    add(
        "(ours) the exact corner-constrained search, grid-distance heuristic, within 3x plain A*'s time",
        "-",
        "optimal A* (octile)",
        r,
        "time",
        _verdict_lower(r, strong=3.0),
        strong=3.0,
    )
    r = paired_ratios(records, "guidance", "guided", "corner", "time_s")
    add(
        "direction guidance cuts search time by an order of magnitude",
        "Table 3, Fig. 10",
        "corner A* with Euclidean heuristic",
        r,
        "time",
        _verdict_lower(r, strong=0.1),
        strong=0.1,
    )
    r = paired_ratios(records, "guidance", "guided", "corner", "expanded")
    add(
        "direction guidance expands fewer nodes (smaller gray area)",
        "Fig. 9",
        "corner A* with Euclidean heuristic",
        r,
        "expanded",
        _verdict_lower(r),
    )
    r = paired_ratios(records, "guidance", "guided", "corner", "length_m")
    add(
        "direction guidance keeps the optimal path",
        "Fig. 9 text",
        "corner A* with Euclidean heuristic",
        r,
        "length",
        "confirmed" if r and max(r) <= 1 + 1e-9 else ("refuted" if r else "not measured"),
    )
    r = paired_ratios(records, "guidance", "weighted_1.5", "corner", "time_s")
    add(
        "(ours) weighted A* w=1.5 is faster with cost <= 1.5 x optimal",
        "-",
        "corner A* with Euclidean heuristic",
        r,
        "time",
        _verdict_lower(r),
    )
    for k in (2, 3):
        r = paired_ratios(records, "step", f"step_{k}", "step_1", "expanded")
        add(
            f"a step of {k} cells expands fewer nodes",
            "Table 1, Fig. 11",
            "A* step 1",
            r,
            "expanded",
            _verdict_lower(r),
        )
        r = paired_ratios(records, "step", f"step_{k}", "step_1", "time_s")
        add(f"a step of {k} cells plans faster", "Table 1 text", "A* step 1", r, "time", _verdict_lower(r))
    for other, label in (("original", "original A*"), ("improved", "improved A*")):
        r = paired_ratios(records, "rrt", "rrt", other, "efficiency_m_per_s")
        share = _share(r, _higher)
        verdict = "not measured" if not r else ("confirmed" if share >= 0.8 else "partly" if share > 0.5 else "refuted")
        out.append(
            {
                "claim": f"RRT is the most efficient (length / planning time) vs {label}",
                "paper": "Table 4",
                "baseline": label,
                "measured": (f"median efficiency ratio {_median(r):.2f} over {len(r)} maps (higher on {share:.0%})")
                if r
                else "not measured",
                "verdict": verdict,
            }
        )
    r = paired_ratios(records, "rrt", "improved", "original", "efficiency_m_per_s")
    share = _share(r, _higher)
    out.append(
        {
            "claim": "improved A* is more efficient than the original A*",
            "paper": "Table 4",
            "baseline": "original A*",
            "measured": (f"median efficiency ratio {_median(r):.2f} over {len(r)} maps (higher on {share:.0%})")
            if r
            else "not measured",
            "verdict": "not measured"
            if not r
            else ("confirmed" if share >= 0.8 else "partly" if share > 0.5 else "refuted"),
        }
    )
    return out
