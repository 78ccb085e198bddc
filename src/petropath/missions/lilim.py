"""Reader for the Li & Lim pickup-and-delivery benchmark (PDPTW) text format.

The format (Li and Lim, 2001; the files of SINTEF's TOP pages): a first line ``K Q S`` (vehicles,
capacity, speed), then one line per task ``id x y demand ready due service pickup delivery``. Task
0 is the depot; a pickup has ``pickup = 0`` and names its delivery, a delivery names its pickup.
Distances are real-valued Euclidean, travel time equals distance, and the benchmark ranks
solutions by vehicles first, then total distance. Routes are reported as task ids.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from petropath.errors import InvalidMission
from petropath.missions.problem import MAX_TIME_S, Problem

__all__ = ["read_lilim", "is_lilim", "read_capped", "MAX_LILIM_BYTES"]

MAX_LILIM_BYTES = 4_000_000


def read_capped(path: Path, max_bytes: int, what: str) -> str:
    """The UTF-8 text of ``path``, refusing files above ``max_bytes`` (InvalidMission naming ``what``)."""
    try:
        if path.stat().st_size > max_bytes:
            raise InvalidMission(f"{path}: larger than {max_bytes} bytes")
        return path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise InvalidMission(f"cannot read {what} {path}: {e}") from None


def _numbers(line: str, lineno: int, count: int) -> list[float]:
    parts = line.split()
    if len(parts) != count:
        raise InvalidMission(f"Li & Lim line {lineno}: expected {count} numbers, got {len(parts)}")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise InvalidMission(f"Li & Lim line {lineno}: not a number in {line.strip()!r}") from None
    if not all(math.isfinite(v) for v in values):
        raise InvalidMission(f"Li & Lim line {lineno}: numbers must be finite")
    return values


def is_lilim(text: str) -> bool:
    """Whether ``text`` looks like a Li & Lim file: three numbers, then nine per line."""
    lines = [ln for ln in text.splitlines() if ln.strip()]
    return len(lines) >= 2 and len(lines[0].split()) == 3 and len(lines[1].split()) == 9


def read_lilim(path: str | Path, *, text: str | None = None) -> Problem:
    """Read a Li & Lim instance into a :class:`Problem` (hierarchical objective).

    Node ``i`` is task ``i + 1``; its label is the task id. ``vehicle_cost`` exceeds the distance
    of any solution, so one vehicle fewer always wins.

    Raises
    ------
    InvalidMission
        When the file is not a consistent Li & Lim instance (the message names the line).
    """
    path = Path(path)
    if text is None:
        text = read_capped(path, MAX_LILIM_BYTES, "Li & Lim file")
    rows = [(i + 1, ln) for i, ln in enumerate(text.splitlines()) if ln.strip()]
    if len(rows) < 2:
        raise InvalidMission(f"{path}: a Li & Lim file needs a header line and a depot line")
    K, Q, _speed = _numbers(rows[0][1], rows[0][0], 3)
    if not (K >= 1 and K.is_integer() and Q >= 0):
        raise InvalidMission(f"{path}: vehicles must be an integer >= 1 and capacity >= 0")
    tasks = np.array([_numbers(ln, no, 9) for no, ln in rows[1:]])
    n = len(tasks)
    ids = tasks[:, 0]
    if not np.array_equal(ids, np.arange(n)):
        raise InvalidMission(f"{path}: task ids must be 0, 1, ..., {n - 1} in order")
    if n < 3 or (n - 1) % 2:
        raise InvalidMission(f"{path}: needs a depot and pickup/delivery pairs, got {n} tasks")
    if np.abs(tasks[:, 1:7]).max() > MAX_TIME_S:
        # coordinates, demands and times: the OR-Tools model scales them to int64 milliseconds
        raise InvalidMission(f"{path}: coordinates, demands and times must be at most {MAX_TIME_S:g} in size")
    requests = []
    for t in range(1, n):
        dem, pick, deliv = tasks[t, 3], int(tasks[t, 7]), int(tasks[t, 8])
        if pick == 0:  # a pickup naming its delivery
            if not (0 < deliv < n and int(tasks[deliv, 7]) == t and tasks[deliv, 3] == -dem):
                raise InvalidMission(f"{path}: pickup {t} and its delivery {deliv} do not match")
            requests.append((t - 1, deliv - 1))
        elif not (0 < pick < n and int(tasks[pick, 8]) == t):
            raise InvalidMission(f"{path}: delivery {t} names pickup {pick}, which does not name it back")
    if 2 * len(requests) != n - 1:
        raise InvalidMission(f"{path}: every task but the depot must be in one pickup/delivery pair")
    xy = tasks[:, 1:3]
    dist = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))
    horizon = float(tasks[0, 5])
    vehicle_cost = float(dist.max()) * (n + K) + 1.0
    return Problem(
        name=path.stem,
        travel=dist,
        cost=dist,
        distance=dist,
        loc=np.arange(1, n),
        ready=tasks[1:, 4],
        due=tasks[1:, 5],
        service=tasks[1:, 6],
        demand=tasks[1:, 3],
        requests=tuple(requests),
        request_names=tuple(f"task {p + 1} -> {d + 1}" for p, d in requests),
        node_labels=tuple(range(1, n)),
        n_vehicles=int(K),
        capacity=float(Q),
        start=0,
        end=0,
        horizon=horizon,
        vehicle_cost=vehicle_cost,
        coords=xy,
    )
