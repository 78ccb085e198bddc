"""Reading and writing maps and scenarios in the formats people already have.

* Moving AI ``.map`` (octile grids) and ``.map.scen`` (benchmark queries with optimal lengths);
* images (PNG, PGM, any format Pillow reads): dark pixels are obstacles, with a threshold;
* ROS map_server YAML + image (resolution, origin, negate, occupied_thresh, free_thresh);
* NumPy ``.npy`` (a boolean or 0/1 array, True = blocked).

Every reader raises :class:`~petropath.errors.MapFormatError` naming the file and the problem.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from petropath.errors import MapFormatError
from petropath.maps.grid import GridMap

__all__ = [
    "Scenario",
    "read_movingai_map",
    "write_movingai_map",
    "read_movingai_scen",
    "read_image_map",
    "write_image_map",
    "read_ros_map",
    "write_ros_map",
    "load_map",
    "save_map",
]

#: Moving AI terrain that a plain 8-connected planner may cross
MOVINGAI_PASSABLE = frozenset(".GS")
MOVINGAI_KNOWN = frozenset(".GS@OTW")


@dataclass(frozen=True)
class Scenario:
    """One Moving AI benchmark query. ``start`` and ``goal`` are (x, y) cells."""

    bucket: int
    map_name: str
    width: int
    height: int
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal_length: float


def _text(path: Path) -> str:
    try:
        data = Path(path).read_bytes()
    except FileNotFoundError:
        raise MapFormatError(f"{path}: no such file") from None
    except OSError as exc:
        raise MapFormatError(f"{path}: cannot read ({exc.strerror})") from None
    try:
        return data.decode("ascii")
    except UnicodeDecodeError:
        raise MapFormatError(f"{path}: not an ASCII Moving AI file") from None


def read_movingai_map(path: str | os.PathLike, resolution_m: float = 1.0) -> GridMap:
    """Read a Moving AI ``.map``: ``.``, ``G`` and ``S`` are free; ``@ O T W`` blocked.

    Accepts LF or CRLF line endings. Raises MapFormatError for a bad header, a wrong number of
    rows or columns (a truncated file), or unknown characters.
    """
    path = Path(path)
    lines = _text(path).splitlines()
    if len(lines) < 4:
        raise MapFormatError(f"{path}: too short for a Moving AI header (type, height, width, map)")
    header: dict[str, str] = {}
    for i, line in enumerate(lines[:4]):
        parts = line.split()
        if i == 3:
            if parts != ["map"]:
                raise MapFormatError(f"{path}: line 4 must be 'map', got {line!r}")
            break
        if len(parts) != 2:
            raise MapFormatError(f"{path}: header line {i + 1} must be 'key value', got {line!r}")
        header[parts[0]] = parts[1]
    for key in ("type", "height", "width"):
        if key not in header:
            raise MapFormatError(f"{path}: header has no {key!r} line")
    try:
        h, w = int(header["height"]), int(header["width"])
    except ValueError:
        raise MapFormatError(
            f"{path}: height and width must be integers, got {header['height']!r}, {header['width']!r}"
        ) from None
    if h <= 0 or w <= 0:
        raise MapFormatError(f"{path}: height and width must be positive, got {h} x {w}")
    rows = [r for r in lines[4:]]
    while rows and rows[-1] == "":
        rows.pop()
    if len(rows) != h:
        raise MapFormatError(f"{path}: header says height {h} but the file has {len(rows)} grid rows (truncated?)")
    grid = np.frombuffer("".join(rows).encode("ascii"), dtype=np.uint8) if all(len(r) == w for r in rows) else None
    if grid is None:
        bad = next(i for i, r in enumerate(rows) if len(r) != w)
        raise MapFormatError(f"{path}: row {bad} has {len(rows[bad])} cells, header says width {w}")
    grid = grid.reshape(h, w)
    chars = set(np.unique(grid).tobytes().decode("ascii"))
    unknown = chars - MOVINGAI_KNOWN
    if unknown:
        raise MapFormatError(f"{path}: unknown map characters {''.join(sorted(unknown))!r}")
    passable = np.isin(grid, np.frombuffer("".join(sorted(MOVINGAI_PASSABLE)).encode(), np.uint8))
    return GridMap(~passable, resolution_m=resolution_m, name=path.stem)


def write_movingai_map(grid: GridMap, path: str | os.PathLike) -> None:
    """Write ``grid`` as a Moving AI ``.map`` (``.`` free, ``@`` blocked; LF line endings)."""
    rows = np.where(grid.blocked, ord("@"), ord(".")).astype(np.uint8)
    body = "\n".join(r.tobytes().decode("ascii") for r in rows)
    Path(path).write_text(f"type octile\nheight {grid.height}\nwidth {grid.width}\nmap\n{body}\n", encoding="ascii")


def read_movingai_scen(path: str | os.PathLike) -> list[Scenario]:
    """Read a Moving AI ``.map.scen`` (``version 1`` or ``1.0``), splitting on any whitespace.

    The map column keeps its basename only (files carry varying folder prefixes).
    """
    path = Path(path)
    lines = _text(path).splitlines()
    if not lines or not lines[0].split() or lines[0].split()[0] != "version":
        raise MapFormatError(f"{path}: first line must be 'version 1', got {lines[0] if lines else ''!r}")
    out: list[Scenario] = []
    for n, line in enumerate(lines[1:], start=2):
        parts = line.split()
        if not parts:
            continue
        if len(parts) != 9:
            raise MapFormatError(f"{path}: line {n} has {len(parts)} columns, expected 9")
        try:
            b, w, h, sx, sy, gx, gy = (int(parts[i]) for i in (0, 2, 3, 4, 5, 6, 7))
            opt = float(parts[8])
        except ValueError:
            raise MapFormatError(f"{path}: line {n} has a non-numeric column: {line!r}") from None
        if not math.isfinite(opt) or opt < 0:
            raise MapFormatError(f"{path}: line {n} has an invalid optimal length {parts[8]!r}")
        out.append(Scenario(b, parts[1].replace("\\", "/").rsplit("/", 1)[-1], w, h, (sx, sy), (gx, gy), opt))
    return out


def _read_gray(path: Path) -> np.ndarray:
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(path) as im:
            im.load()
            if im.mode in ("I;16", "I;16B", "I"):
                # 16-bit images (PIL reads them as I;16 or I): full scale is 65535
                return np.clip(np.asarray(im, dtype=np.float64) / 65535.0, 0.0, 1.0)
            return np.asarray(im.convert("L"), dtype=np.float64) / 255.0
    except FileNotFoundError:
        raise MapFormatError(f"{path}: no such file") from None
    except (UnidentifiedImageError, OSError, SyntaxError) as exc:
        raise MapFormatError(f"{path}: not a readable image ({exc})") from None


def read_image_map(
    path: str | os.PathLike, *, resolution_m: float = 1.0, threshold: float = 0.5, negate: bool = False
) -> GridMap:
    """Read an image: pixels darker than ``threshold`` (0..1 of full brightness) are obstacles.

    With ``negate`` bright pixels are obstacles instead. Row 0 is the image's top row.
    """
    path = Path(path)
    if not 0.0 < threshold < 1.0:
        raise MapFormatError(f"threshold must be in (0, 1), got {threshold!r}")
    gray = _read_gray(path)
    blocked = gray > threshold if negate else gray < threshold
    return GridMap(blocked, resolution_m=resolution_m, name=path.stem)


def write_image_map(grid: GridMap, path: str | os.PathLike) -> None:
    """Write ``grid`` as an 8-bit image (obstacles black, free white); format from the suffix."""
    from PIL import Image

    Image.fromarray(np.where(grid.blocked, 0, 254).astype(np.uint8)).save(path)


def read_ros_map(path: str | os.PathLike, *, unknown_is_blocked: bool = True) -> GridMap:
    """Read a ROS map_server map: a YAML file naming an image, with its metadata.

    Implements map_server's trinary rule: with p = (255 - v) / 255 (or v / 255 with ``negate:
    1``), a pixel is occupied when p > occupied_thresh, free when p < free_thresh, unknown
    otherwise (blocked unless ``unknown_is_blocked`` is False). ``origin`` [x, y, yaw] is the
    world pose of the lower-left pixel; a non-zero yaw is rejected (a rotated map is not a grid in
    the world frame). ROS's y axis points up, which is the GridMap world convention too.
    """
    import yaml

    path = Path(path)
    try:
        meta = yaml.safe_load(path.read_text())
    except FileNotFoundError:
        raise MapFormatError(f"{path}: no such file") from None
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise MapFormatError(f"{path}: not valid YAML ({exc})") from None
    if not isinstance(meta, dict):
        raise MapFormatError(f"{path}: a ROS map YAML must be a mapping with image, resolution and origin")
    for key in ("image", "resolution", "origin"):
        if key not in meta:
            raise MapFormatError(f"{path}: missing required key {key!r}")
    try:
        res = float(meta["resolution"])
        origin = [float(v) for v in meta["origin"]]
        occ = float(meta.get("occupied_thresh", 0.65))
        free = float(meta.get("free_thresh", 0.196))
        negate = int(meta.get("negate", 0))
    except (TypeError, ValueError):
        raise MapFormatError(f"{path}: resolution, origin, thresholds and negate must be numbers") from None
    if not math.isfinite(res) or res <= 0:
        raise MapFormatError(f"{path}: resolution must be positive, got {meta['resolution']!r}")
    if len(origin) != 3:
        raise MapFormatError(f"{path}: origin must be [x, y, yaw], got {meta['origin']!r}")
    if abs(origin[2]) > 1e-12:
        raise MapFormatError(f"{path}: origin yaw {origin[2]} is not supported (only axis-aligned maps)")
    if not 0 <= free <= occ <= 1:
        raise MapFormatError(f"{path}: need 0 <= free_thresh ({free}) <= occupied_thresh ({occ}) <= 1")
    mode = meta.get("mode", "trinary")
    if mode not in ("trinary", "scale", "raw"):
        raise MapFormatError(f"{path}: unknown mode {mode!r}")
    image = Path(meta["image"])
    if not image.is_absolute():
        image = path.parent / image
    gray = _read_gray(image)
    p = gray if negate else 1.0 - gray
    occupied = p > occ
    unknown = ~occupied & ~(p < free)
    blocked = occupied | unknown if unknown_is_blocked else occupied
    return GridMap(blocked, resolution_m=res, origin_m=(origin[0], origin[1]), name=path.stem)


def write_ros_map(grid: GridMap, yaml_path: str | os.PathLike) -> Path:
    """Write ``grid`` as ROS map_server YAML plus a PGM beside it; returns the PGM path."""
    import yaml

    yaml_path = Path(yaml_path)
    pgm = yaml_path.with_suffix(".pgm")
    write_image_map(grid, pgm)
    meta = {
        "image": pgm.name,
        "resolution": grid.resolution_m,
        "origin": [grid.origin_m[0], grid.origin_m[1], 0.0],
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
        "mode": "trinary",
    }
    yaml_path.write_text(yaml.safe_dump(meta, sort_keys=False))
    return pgm


def load_map(path: str | os.PathLike, *, resolution_m: float | None = None, threshold: float = 0.5) -> GridMap:
    """Load a map, choosing the reader by suffix: .map, .yaml/.yml, .npy, or an image.

    ``resolution_m`` sets metres per cell for formats that do not store it (default 1.0);
    for ROS YAML the file's own resolution is used and passing a different one is an error.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if resolution_m is not None and (not isinstance(resolution_m, (int, float)) or not resolution_m > 0):
        raise MapFormatError(f"resolution_m must be positive, got {resolution_m!r}")
    res = 1.0 if resolution_m is None else float(resolution_m)
    if suffix == ".map":
        return read_movingai_map(path, resolution_m=res)
    if suffix in (".yaml", ".yml"):
        grid = read_ros_map(path)
        if resolution_m is not None and abs(grid.resolution_m - res) > 1e-12:
            raise MapFormatError(f"{path}: file says resolution {grid.resolution_m}, caller asked for {res}")
        return grid
    if suffix == ".npy":
        try:
            arr = np.load(path, allow_pickle=False)
        except FileNotFoundError:
            raise MapFormatError(f"{path}: no such file") from None
        except (ValueError, OSError) as exc:
            raise MapFormatError(f"{path}: not a valid .npy array ({exc})") from None
        if arr.ndim != 2 or not (arr.dtype == bool or np.issubdtype(arr.dtype, np.number)):
            raise MapFormatError(f"{path}: expected a 2-D boolean or numeric array, got {arr.dtype} {arr.shape}")
        return GridMap(arr != 0, resolution_m=res, name=path.stem)
    if suffix in (".png", ".pgm", ".ppm", ".bmp", ".tif", ".tiff", ".jpg", ".jpeg", ".gif"):
        return read_image_map(path, resolution_m=res, threshold=threshold)
    raise MapFormatError(f"{path}: unknown map format {suffix!r}; use .map, .yaml, .npy or an image")


def save_map(grid: GridMap, path: str | os.PathLike) -> None:
    """Save a map, choosing the writer by suffix (.map, .yaml, .npy or an image)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".map":
        write_movingai_map(grid, path)
    elif suffix in (".yaml", ".yml"):
        write_ros_map(grid, path)
    elif suffix == ".npy":
        np.save(path, np.asarray(grid.blocked))
    elif suffix in (".png", ".pgm", ".bmp", ".tif", ".tiff"):
        write_image_map(grid, path)
    else:
        raise MapFormatError(f"{path}: unknown map format {suffix!r}; use .map, .yaml, .npy or an image")
