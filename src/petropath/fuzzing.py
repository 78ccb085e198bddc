"""Mutation fuzzing of every file loader: valid seed files, mutated, must only ever raise
:class:`~petropath.errors.PlanningError`.

A *target* is a name, a function that writes valid seed files into a folder, and the loader to
call on a (mutated) file. :func:`default_targets` returns a fresh dict of them; add a format by
adding one entry there (mission files, sweep specs ...)::

    targets = default_targets()
    targets["mission"] = FuzzTarget(write_mission_seeds, load_mission, ".yaml")

Mutations (:func:`mutate`): flipped bits, inserted and deleted byte runs, truncation, duplicated
chunks, absurd numbers in text headers ("999999999999", "-1", "1e309", "nan", 5000 digits) and in
binary headers (32-bit words), absurd PNG sizes with a valid chunk CRC, and PNG chunk CRCs
repaired after a mutation (so the decoder reads past the CRC check). :func:`run_input` calls the
loader on one input and returns None (it loaded, or raised a PlanningError) or a
:class:`Failure`: any other exception, or a run longer than the time limit.

Used by ``tests/test_fuzz_loaders.py`` (hypothesis, a bounded budget in CI) and
``benchmarks/fuzz_loaders.py`` (longer runs on demand).
"""

from __future__ import annotations

import random
import re
import signal
import struct
import time
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from petropath.errors import PlanningError

__all__ = ["FuzzTarget", "Failure", "default_targets", "mutate", "run_input", "write_seeds"]


@dataclass(frozen=True)
class FuzzTarget:
    """One loader under fuzzing.

    Parameters
    ----------
    seeds : callable
        ``seeds(folder) -> list[Path]``: writes valid files into ``folder`` and returns them.
    load : callable
        ``load(path)``: reads one file (the return value is ignored).
    suffix : str
        Suffix given to mutated files (loaders may dispatch on it).
    """

    seeds: Callable[[Path], list[Path]]
    load: Callable[[Path], object]
    suffix: str


@dataclass(frozen=True)
class Failure:
    """A loader that raised something other than a PlanningError, or ran too long."""

    target: str
    kind: str  # exception type name, or "hang"
    message: str
    data: bytes

    @property
    def key(self) -> tuple[str, str, str]:
        """Groups failures of one cause: target, kind and the message's first 80 characters."""
        return (self.target, self.kind, self.message.splitlines()[0][:80] if self.message else "")


# ------------------------------------------------------------------------------------ mutations
_ABSURD_TEXT = (
    b"0",
    b"-1",
    b"-0",
    b"999999999999",
    b"4294967296",
    b"18446744073709551617",
    b"1e309",
    b"-1e309",
    b"nan",
    b"inf",
    b"0x10",
    b"1_000",
    b"9" * 5000,
    b"",
)
_ABSURD_WORDS = (0, 1, 0x7FFFFFFF, 0x80000000, 0xFFFFFFFF, 65535, 65536, 10**9)
_SPECIAL_BYTES = (b"\x00", b"\xff", b"\n", b"\r\n", b" ", b"-", b"[", b"{", b"'", b'"', b":", b"*a", b"&a ", b"!!")


def _flip(data: bytearray, rng: random.Random) -> None:
    for _ in range(rng.randint(1, 8)):
        i = rng.randrange(len(data))
        data[i] ^= 1 << rng.randrange(8)


def _insert(data: bytearray, rng: random.Random) -> None:
    i = rng.randrange(len(data) + 1)
    if rng.random() < 0.5:
        chunk = bytes(rng.randrange(256) for _ in range(rng.randint(1, 16)))
    else:
        chunk = rng.choice(_SPECIAL_BYTES) * rng.randint(1, 4)
    data[i:i] = chunk


def _delete(data: bytearray, rng: random.Random) -> None:
    i = rng.randrange(len(data))
    del data[i : i + rng.randint(1, max(1, len(data) // 8))]


def _truncate(data: bytearray, rng: random.Random) -> None:
    del data[rng.randrange(len(data)) :]


def _duplicate(data: bytearray, rng: random.Random) -> None:
    i = rng.randrange(len(data))
    chunk = data[i : i + rng.randint(1, 64)]
    j = rng.randrange(len(data) + 1)
    data[j:j] = chunk


def _absurd_number(data: bytearray, rng: random.Random) -> None:
    runs = [m.span() for m in re.finditer(rb"-?\d+(?:\.\d+)?", bytes(data[:2048]))]
    if runs:
        a, b = rng.choice(runs)
        data[a:b] = rng.choice(_ABSURD_TEXT)
    elif len(data) >= 8:  # a binary header: overwrite one 32-bit word
        i = rng.randrange(0, min(len(data) - 4, 64))
        data[i : i + 4] = struct.pack(rng.choice(("<I", ">I")), rng.choice(_ABSURD_WORDS))


_PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _png_chunks(data: bytes) -> list[tuple[int, int]]:
    """(offset, length) of each chunk whose length field fits in the data."""
    out, i = [], len(_PNG_MAGIC)
    while i + 12 <= len(data):
        (n,) = struct.unpack(">I", data[i : i + 4])
        if i + 12 + n > len(data):
            break
        out.append((i, n))
        i += 12 + n
    return out


def _fix_png_crcs(data: bytearray) -> None:
    """Recompute every chunk CRC, so a mutation inside a chunk reaches the decoder."""
    for i, n in _png_chunks(bytes(data)):
        data[i + 8 + n : i + 12 + n] = struct.pack(">I", zlib.crc32(bytes(data[i + 4 : i + 8 + n])) & 0xFFFFFFFF)


def _png_size(data: bytearray, rng: random.Random) -> None:
    """Absurd width and height in IHDR (its CRC repaired afterwards)."""
    if not data.startswith(_PNG_MAGIC) or len(data) < 33:
        return _absurd_number(data, rng)
    data[16:24] = struct.pack(">II", rng.choice(_ABSURD_WORDS), rng.choice(_ABSURD_WORDS))
    _fix_png_crcs(data)
    return None


_MUTATORS = (_flip, _insert, _delete, _truncate, _duplicate, _absurd_number, _png_size)


def mutate(data: bytes, rng: random.Random, n_ops: int = 1) -> bytes:
    """``data`` after ``n_ops`` random mutations drawn from ``rng`` (see the module docstring)."""
    out = bytearray(data)
    for _ in range(n_ops):
        if not out:
            out.extend(rng.choice(_SPECIAL_BYTES))
            continue
        rng.choice(_MUTATORS)(out, rng)
    if out.startswith(_PNG_MAGIC) and rng.random() < 0.5:
        _fix_png_crcs(out)
    return bytes(out)


# ------------------------------------------------------------------------------------ running
class _Hang(BaseException):
    """Raised by the alarm; a BaseException so no loader's ``except`` can swallow it."""


def _on_alarm(signum: int, frame: object) -> None:
    raise _Hang


def run_input(name: str, target: FuzzTarget, data: bytes, folder: Path, time_limit_s: float = 5.0) -> Failure | None:
    """Write ``data`` to a file in ``folder`` and load it; a Failure unless it loads or raises a
    PlanningError within ``time_limit_s`` (enforced with SIGALRM on the main thread of POSIX
    systems, else measured after the fact)."""
    path = folder / f"input{target.suffix}"
    path.write_bytes(data)
    use_alarm = hasattr(signal, "setitimer") and _is_main_thread()
    old = signal.signal(signal.SIGALRM, _on_alarm) if use_alarm else None
    t0 = time.perf_counter()
    try:
        if use_alarm:
            signal.setitimer(signal.ITIMER_REAL, time_limit_s)
        target.load(path)
    except PlanningError:
        pass
    except _Hang:
        return Failure(name, "hang", f"no answer within {time_limit_s:g} s", data)
    except Exception as exc:  # the point of fuzzing: anything else is a finding
        return Failure(name, type(exc).__name__, str(exc), data)
    finally:
        if use_alarm:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, old)
    if time.perf_counter() - t0 > time_limit_s:
        return Failure(name, "hang", f"took {time.perf_counter() - t0:.1f} s", data)
    return None


def _is_main_thread() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread()


# ------------------------------------------------------------------------------------ targets
def _small_grid(seed: int, shape: tuple[int, int] = (7, 9)):
    from petropath.maps.grid import GridMap

    rng = np.random.default_rng(seed)
    return GridMap(rng.random(shape) < 0.3, resolution_m=0.1, origin_m=(-0.5, 0.25))


def _cost_grid(seed: int):
    g = _small_grid(seed)
    rng = np.random.default_rng(seed + 100)
    return g.with_cost(np.round(1.0 + 3.0 * rng.random(g.shape), 2))


def _seeds_movingai(folder: Path) -> list[Path]:
    from petropath.maps.formats import write_movingai_map

    p = folder / "a.map"
    write_movingai_map(_small_grid(0), p)
    q = folder / "b.map"
    q.write_bytes(b"type octile\r\nheight 2\r\nwidth 4\r\nmap\r\n.GS@\r\nOTW.\r\n")
    return [p, q]


def _seeds_scen(folder: Path) -> list[Path]:
    p = folder / "a.map.scen"
    p.write_text("version 1\n0\tmaps/x/a.map\t9\t7\t0\t0\t3\t2\t3.82842712\n1\ta.map\t9\t7\t1\t1\t8\t6\t9.07106781\n")
    return [p]


def _seeds_png(folder: Path) -> list[Path]:
    from PIL import Image

    from petropath.maps.formats import write_image_map

    gray = folder / "gray.png"
    write_image_map(_small_grid(1), gray)
    rgb = folder / "rgb.png"
    Image.fromarray((np.random.default_rng(2).random((5, 6, 3)) * 255).astype(np.uint8)).save(rgb)
    deep = folder / "deep.png"
    Image.fromarray(np.array([[0, 30000, 65535], [65535, 1, 2]], np.uint16)).save(deep)
    pal = folder / "pal.png"
    Image.fromarray(np.array([[0, 255], [128, 7]], np.uint8)).convert("P").save(pal)
    return [gray, rgb, deep, pal]


def _seeds_pgm(folder: Path) -> list[Path]:
    from petropath.maps.formats import write_image_map

    binary = folder / "b.pgm"
    write_image_map(_small_grid(3), binary)
    ascii_ = folder / "a.pgm"
    ascii_.write_bytes(b"P2\n# a comment\n4 2\n255\n0 64 128 255\n255 128 64 0\n")
    deep = folder / "d.pgm"
    deep.write_bytes(b"P5\n3 1\n65535\n" + np.array([0, 40000, 65535], ">u2").tobytes())
    return [binary, ascii_, deep]


def _seeds_costmap_png(folder: Path) -> list[Path]:
    from petropath.maps.formats import write_costmap_image

    p = folder / "cost.png"
    write_costmap_image(_cost_grid(4), p)
    return [p]


def _write_ros_pair(folder: Path, grid, stem: str) -> Path:
    from petropath.maps.formats import write_ros_map

    y = folder / f"{stem}.yaml"
    write_ros_map(grid, y)
    return y


def _seeds_ros_yaml(folder: Path) -> list[Path]:
    plain = _write_ros_pair(folder, _small_grid(5), "plain")
    cost = _write_ros_pair(folder, _cost_grid(6), "cost")
    handmade = folder / "hand.yaml"
    handmade.write_text(
        "image: plain.pgm\nresolution: 0.05\norigin: [-1.0, 2.0, 0.0]\nnegate: 1\n"
        "occupied_thresh: 0.7\nfree_thresh: 0.2\nmode: scale\n"
    )
    return [plain, cost, handmade]


def _load_ros_yaml(path: Path) -> object:
    from petropath.maps.formats import read_ros_map

    # the mutated YAML names the seed images, which live beside the seed files
    return read_ros_map(path)


def _load_ros_image(path: Path) -> object:
    from petropath.maps.formats import read_ros_map

    y = path.with_name("ros_image.yaml")
    y.write_text(f"image: {path.name}\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\n")
    read_ros_map(y)
    y.write_text(f"image: {path.name}\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nmode: costmap\n")
    return read_ros_map(y)


def _seeds_ros_image(folder: Path) -> list[Path]:
    from petropath.maps.formats import write_costmap_image, write_image_map

    a = folder / "img.pgm"
    write_image_map(_small_grid(7), a)
    b = folder / "costimg.pgm"
    write_costmap_image(_cost_grid(8), b)
    return [a, b]


def _seeds_npy(folder: Path) -> list[Path]:
    g = _small_grid(9)
    paths = []
    arrays = {
        "bool": g.blocked,
        "int": g.blocked.astype(np.int16) * 3,
        "float": g.blocked.astype(">f8"),
        "fortran": np.asfortranarray(g.blocked.astype(np.uint8)),
    }
    for name, arr in arrays.items():
        p = folder / f"{name}.npy"
        np.save(p, arr, allow_pickle=False)
        paths.append(p)
    v2 = folder / "v2.npy"
    with open(v2, "wb") as f:
        np.lib.format.write_array(f, np.asarray(g.blocked), version=(2, 0))
    paths.append(v2)
    return paths


def _seeds_cost_npy(folder: Path) -> list[Path]:
    from petropath.maps.formats import save_map

    p = folder / "cost.npy"
    save_map(_cost_grid(10), p)
    return [p]


def _load_map(**kw: object) -> Callable[[Path], object]:
    def load(path: Path) -> object:
        from petropath.maps.formats import load_map

        return load_map(path, **kw)

    return load


def _load_scen(path: Path) -> object:
    from petropath.maps.formats import read_movingai_scen

    return read_movingai_scen(path)


def _load_costmap_image(path: Path) -> object:
    from petropath.maps.formats import read_costmap_image

    return read_costmap_image(path)


def _seeds_sweep_spec(folder: Path) -> list[Path]:
    from petropath.maps.formats import write_movingai_map

    grid = _small_grid(0)
    write_movingai_map(grid, folder / "s.map")
    (sx, sy), (gx, gy) = (tuple(int(v) for v in c[::-1]) for c in np.argwhere(~grid.blocked)[[0, -1]])
    (folder / "s.map.scen").write_text(f"version 1\n0\ts.map\t{grid.width}\t{grid.height}\t{sx}\t{sy}\t{gx}\t{gy}\t1\n")
    spec = folder / "sweep.yaml"
    spec.write_text(
        "name: fuzz\nseed: 3\nrepeats: 1\nplanners:\n"
        "  - planner: astar\n    options: {heuristic: octile}\n    grid: {max_turn_deg: [null, 45]}\n"
        "  - {planner: rrt, options: {max_iterations: 50}}\n"
        "maps:\n  - plant: {seeds: {start: 0, stop: 2}, size_m: 2, resolution_m: 0.1}\n"
        "  - movingai: s.map\n    queries: [{scen: {limit: 1}}, {random: {count: 2, connected: false}}]\n"
        "queries: [corner, {random: 2}]\n"
    )
    return [spec]


def _load_sweep_spec(path: Path) -> object:
    from petropath.sweeps.spec import load_sweep_spec

    return load_sweep_spec(path, max_trials=10_000, max_maps=20)


def _seeds_mission(folder: Path) -> list[Path]:
    from petropath.maps.plant import plant_map
    from petropath.robot import Robot

    seen = plant_map(3).inflate(Robot().inflation_m, border_is_obstacle=True)
    free = np.argwhere(~seen.blocked)
    cells = [[int(c), int(r)] for r, c in free[np.random.default_rng(0).choice(len(free), 5, replace=False)]]
    p = folder / "mission.yaml"
    p.write_text(
        "name: fuzz\nseed: 0\nmap:\n  plant: {seed: 3, size_m: 10, resolution_m: 0.1}\nshift_s: 3600\n"
        f"robots:\n  count: 2\n  start: {cells[0]}\n  capacity: 3\n  robot: {{max_speed_mps: 0.8}}\n"
        f"stations:\n  - {{name: density, cell: {cells[1]}, service_s: 60}}\n"
        f"  - {{name: water, cell: {cells[2]}, service_s: 90}}\n"
        f"samples:\n  - {{name: a, pickup: {cells[3]}, ready_s: 0, deadline_s: 1500, load: 1, assays: [density]}}\n"
        f"  - {{name: b, pickup: {cells[4]}, ready_s: 120, max_age_s: 1500, load: 1, assays: [water, density]}}\n"
    )
    return [p]


def _load_mission(path: Path) -> object:
    from petropath.missions.loader import load

    return load(path)


def default_targets() -> dict[str, FuzzTarget]:
    """Every loader petropath has, by name (a new dict each call: extend it freely)."""
    return {
        "movingai_map": FuzzTarget(_seeds_movingai, _load_map(), ".map"),
        "movingai_scen": FuzzTarget(_seeds_scen, _load_scen, ".scen"),
        "png": FuzzTarget(_seeds_png, _load_map(), ".png"),
        "pgm": FuzzTarget(_seeds_pgm, _load_map(), ".pgm"),
        "costmap_png": FuzzTarget(_seeds_costmap_png, _load_costmap_image, ".png"),
        "ros_yaml": FuzzTarget(_seeds_ros_yaml, _load_ros_yaml, ".yaml"),
        "ros_image": FuzzTarget(_seeds_ros_image, _load_ros_image, ".pgm"),
        "npy": FuzzTarget(_seeds_npy, _load_map(), ".npy"),
        "cost_npy": FuzzTarget(_seeds_cost_npy, _load_map(cost=True), ".npy"),
        "sweep_spec": FuzzTarget(_seeds_sweep_spec, _load_sweep_spec, ".yaml"),
        "mission": FuzzTarget(_seeds_mission, _load_mission, ".yaml"),
    }


def write_seeds(targets: dict[str, FuzzTarget], folder: Path) -> dict[str, list[bytes]]:
    """Write every target's seed files under ``folder/<name>/``; return their bytes by target.

    Mutated inputs are written into the same per-target folder, so a mutated ROS YAML still finds
    the seed images it names.
    """
    out = {}
    for name, target in targets.items():
        sub = folder / name
        sub.mkdir(parents=True, exist_ok=True)
        seeds = [p.read_bytes() for p in target.seeds(sub)]
        for data in seeds:  # the seeds themselves must load, without any error
            path = sub / f"input{target.suffix}"
            path.write_bytes(data)
            target.load(path)
        out[name] = seeds
    return out
