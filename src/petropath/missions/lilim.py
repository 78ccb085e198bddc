"""Reader for the Li & Lim pickup-and-delivery benchmark (PDPTW) text format.

The format (Li and Lim, 2001; the files of SINTEF's TOP pages): a first line ``K Q S`` (vehicles,
capacity, speed), then one line per task ``id x y demand ready due service pickup delivery``. Task
0 is the depot; a pickup has ``pickup = 0`` and names its delivery, a delivery names its pickup.
Distances are real-valued Euclidean, travel time equals distance, and the benchmark ranks
solutions by vehicles first, then total distance. Routes are reported as task ids.
"""

from __future__ import annotations

import math
import stat
from pathlib import Path

import numpy as np

from petropath._validate import check_type
from petropath.errors import InvalidMission
from petropath.missions.problem import MAX_TIME_S, Problem

__all__ = ["read_lilim", "is_lilim", "read_capped", "BOM", "MAX_LILIM_BYTES", "MAX_LILIM_TASKS", "MAX_LILIM_VEHICLES"]

MAX_LILIM_BYTES = 4_000_000
#: tasks (depot included) and vehicles a file may name: the largest published instances have about
#: 1,000 tasks; 5,000 kept the O(n^3) screen busy for minutes, K = 10^9 allocated 24 GB
MAX_LILIM_TASKS = 1_201
MAX_LILIM_VEHICLES = 10_000


def read_capped(path: Path, max_bytes: int, what: str) -> str:
    """The UTF-8 text of ``path``, refusing files above ``max_bytes`` (InvalidMission naming ``what``).

    Only regular files: a device or a pipe reports size 0 and then streams without end
    (``/dev/zero`` grew to 10 GB, a FIFO without a writer hung), and at most ``max_bytes + 1``
    bytes are ever read, whatever the size said."""
    try:
        if not stat.S_ISREG(path.stat().st_mode):
            raise InvalidMission(f"{path}: not a regular file (a {what} is read from a file)")
        with path.open("rb") as f:
            data = f.read(max_bytes + 1)
        if len(data) > max_bytes:
            raise InvalidMission(f"{path}: larger than {max_bytes} bytes")
        return data.decode("utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise InvalidMission(f"cannot read {what} {path}: {e}") from None


#: a UTF-8 byte order mark, as some editors write it at a file's start: skipped, as YAML does
BOM = "\ufeff"


def _short(text: str, limit: int = 40) -> str:
    """``text`` cut to about ``limit`` characters for a message (a 300-digit number filled a screen)."""
    return text if len(text) <= limit else f"{text[: limit - 12]}...{text[-8:]} ({len(text)} characters)"


def _numbers(path: Path, line: str, lineno: int, count: int) -> list[float]:
    parts = line.split()
    if len(parts) != count:
        raise InvalidMission(f"{path}: line {lineno}: expected {count} numbers, got {len(parts)}")
    values = []
    for p in parts:
        try:
            if "_" in p:  # Python reads 1_0 as 10: not a number the format knows
                raise ValueError
            values.append(float(p))
        except ValueError:
            raise InvalidMission(f"{path}: line {lineno}: not a number: {_short(p)!r}") from None
    if not all(math.isfinite(v) for v in values):
        raise InvalidMission(f"{path}: line {lineno}: numbers must be finite")
    return values


def is_lilim(text: str) -> bool:
    """Whether ``text`` looks like a Li & Lim file: its first non-blank line (after a UTF-8 byte
    order mark, if any) is a row of numbers, as the header ``K Q S`` is (a YAML mission starts with
    a key, a comment or ``---``, and a YAML comment of three words is not three numbers). A damaged
    header (two numbers, ``nan``, ``1_0``) still counts, so :func:`read_lilim` names the fault; an
    empty text does not. InvalidParameter (field ``text``) when ``text`` is not a str."""
    check_type("text", text, str)
    for ln in text.removeprefix(BOM).splitlines()[:100]:
        parts = ln.split()
        if parts:
            try:
                [float(p) for p in parts]  # lenient on purpose (nan, 1_0): read_lilim refuses them by name
            except ValueError:
                return False
            return True
    return False


def read_lilim(path: str | Path, *, text: str | None = None) -> Problem:
    """Read a Li & Lim instance into a :class:`Problem` (hierarchical objective).

    Node ``i`` is task ``i + 1``; its label is the task id. ``vehicle_cost`` exceeds the distance
    of any solution, so one vehicle fewer always wins.

    Raises
    ------
    InvalidMission
        When the file is not a consistent Li & Lim instance (the message names the file and the
        line). A leading UTF-8 byte order mark is skipped; numbers are plain decimals (``1_0``
        and ``0x10`` are refused, ``nan`` and ``inf`` too).
    """
    path = Path(path)
    if text is None:
        text = read_capped(path, MAX_LILIM_BYTES, "Li & Lim file")
    rows = [(i + 1, ln) for i, ln in enumerate(text.removeprefix(BOM).splitlines()) if ln.strip()]
    if not rows:
        raise InvalidMission(f"{path}: an empty Li & Lim file (it needs a header line, a depot line and tasks)")
    if len(rows) < 2:
        raise InvalidMission(
            f"{path}: the Li & Lim file has only its header line: no depot and no tasks (pickup/delivery customers)"
        )
    K, Q, speed = _numbers(path, rows[0][1], rows[0][0], 3)
    if speed not in (0, 1):
        # the published instances say 1 or 0 (unused) and drive at unit speed; another speed was
        # silently read as 1
        raise InvalidMission(
            f"{path}: line {rows[0][0]}: vehicle speed {speed:g} is not supported (travel times are the "
            "distances: the published instances give 1, or 0 for unused)"
        )
    if not (1 <= K <= MAX_LILIM_VEHICLES and K.is_integer() and 0 <= Q <= MAX_TIME_S):
        raise InvalidMission(
            f"{path}: line {rows[0][0]}: vehicles must be an integer in [1, {MAX_LILIM_VEHICLES}] and capacity "
            f"in [0, {MAX_TIME_S:g}], got {K:g} and {Q:g}"
        )
    if len(rows) - 1 > MAX_LILIM_TASKS:
        raise InvalidMission(f"{path}: {len(rows) - 1} tasks; at most {MAX_LILIM_TASKS} (depot included)")
    tasks = np.array([_numbers(path, ln, no, 9) for no, ln in rows[1:]])
    n = len(tasks)
    ids = tasks[:, 0]
    if not np.array_equal(ids, np.arange(n)):
        raise InvalidMission(f"{path}: task ids must be 0, 1, ..., {n - 1} in order")
    if n == 1:
        raise InvalidMission(f"{path}: the Li & Lim file has a depot line but no tasks (pickup/delivery customers)")
    if n < 3 or (n - 1) % 2:
        raise InvalidMission(f"{path}: needs a depot and pickup/delivery pairs, got {n} tasks")
    if np.abs(tasks[:, 1:7]).max() > MAX_TIME_S:
        # coordinates, demands and times: the OR-Tools model scales them to int64 milliseconds
        raise InvalidMission(f"{path}: coordinates, demands and times must be at most {MAX_TIME_S:g} in size")
    line_of = [no for no, _ in rows[1:]]
    if tasks[0, 4] != 0:  # vehicles leave at 0: a later depot opening would be read as 0
        raise InvalidMission(
            f"{path}: line {line_of[0]}: the depot's ready time {tasks[0, 4]:g} is not supported (vehicles "
            "leave at 0, as in the published instances)"
        )
    if tasks[0, 5] < 0:
        raise InvalidMission(f"{path}: line {line_of[0]}: the depot's due time (the horizon) must be >= 0")
    bad = np.flatnonzero(tasks[:, 6] < 0)
    if bad.size:
        raise InvalidMission(f"{path}: line {line_of[bad[0]]}: service time must be >= 0, got {tasks[bad[0], 6]:g}")
    frac = np.flatnonzero((tasks[:, 7] != np.floor(tasks[:, 7])) | (tasks[:, 8] != np.floor(tasks[:, 8])))
    if frac.size:  # int() truncated 2.7 to 2: a pairing nobody wrote
        raise InvalidMission(f"{path}: line {line_of[frac[0]]}: pickup and delivery references must be task ids")
    far = np.flatnonzero((tasks[:, 7:9].min(axis=1) < 0) | (tasks[:, 7:9].max(axis=1) >= n))
    if far.size:  # named with :g (a reference of 1e300 was printed with all its 301 digits)
        ref = tasks[far[0], 7] if not 0 <= tasks[far[0], 7] < n else tasks[far[0], 8]
        raise InvalidMission(
            f"{path}: line {line_of[far[0]]}: pickup and delivery references must be task ids in [0, {n - 1}], "
            f"got {ref:g}"
        )
    requests = []
    for t in range(1, n):
        dem, pick, deliv = tasks[t, 3], int(tasks[t, 7]), int(tasks[t, 8])
        if pick == 0 and dem < 0:
            raise InvalidMission(f"{path}: line {line_of[t]}: pickup {t} has a negative demand {dem:g}")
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
        distance_unit="units",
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
