"""Reading and writing maps and scenarios in the formats people already have.

* Moving AI ``.map`` (octile grids) and ``.map.scen`` (benchmark queries with optimal lengths);
* images (PNG, PGM, any format Pillow reads): dark pixels are obstacles, with a threshold;
* ROS map_server YAML + image (resolution, origin, negate, occupied_thresh, free_thresh; modes
  trinary, scale and raw as in :func:`read_ros_map`);
* NumPy ``.npy`` (a boolean or 0/1 array, True = blocked);
* cost layers: ROS costmap values (0..255) in an image or a ROS YAML with ``mode: costmap``
  (mapping in :mod:`petropath.maps.costmap`), and ``.npy`` float multipliers (>= 1, inf blocked).

Every reader raises only :class:`~petropath.errors.MapFormatError` (a
:class:`~petropath.errors.PlanningError`) on any input, naming the file and the problem: sizes in
headers are checked against :func:`petropath.maps.limits.max_cells` before anything is read or
allocated, text files are size-capped, YAML is read with ``safe_load`` and every field is
type-checked, ``.npy`` headers are parsed without unpickling, and the errors of the third-party
decoders (Pillow, numpy, PyYAML) are caught at the call and reported in one line. The loaders are
fuzzed (``tests/test_fuzz_loaders.py``, ``benchmarks/fuzz_loaders.py``).
"""

from __future__ import annotations

import io
import math
import os
import stat
import struct
import sys
import tokenize
import warnings
import zlib
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from petropath._files import check_path, writing
from petropath._validate import show
from petropath.errors import InvalidMap, LossyFormatWarning, MapFormatError
from petropath.maps import costmap
from petropath.maps.grid import MAX_COST, GridMap, check_grid
from petropath.maps.limits import MAX_TEXT_BYTES, MAX_YAML_BYTES, check_cells, check_resolution

__all__ = [
    "Scenario",
    "read_movingai_map",
    "write_movingai_map",
    "read_movingai_scen",
    "read_image_map",
    "write_image_map",
    "read_ros_map",
    "write_ros_map",
    "read_costmap_image",
    "write_costmap_image",
    "read_npy_array",
    "read_cost_npy",
    "load_map",
    "map_cells",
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


# What third-party decoders (Pillow, numpy's header parser, PyYAML) raise on malformed bytes.
# Caught only around those calls, so a bug in petropath itself still shows its traceback.
_DECODER_ERRORS: tuple[type[BaseException], ...] = (
    OSError,
    ValueError,  # includes UnicodeDecodeError
    TypeError,
    SyntaxError,
    EOFError,
    IndexError,
    KeyError,
    OverflowError,
    MemoryError,
    RecursionError,
    struct.error,
    zlib.error,
    tokenize.TokenError,
)


_show = show  # a value read from a file, in a message: bounded (see petropath._validate.show)


def _regular_file(path: Path, cap: int | None = None) -> int:
    """Size in bytes of ``path``; MapFormatError if it is missing, not a regular file (a FIFO or a
    device would block or never end), or larger than ``cap`` bytes."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise MapFormatError(f"{path}: no such file") from None
    except (OSError, ValueError) as exc:  # ValueError: an embedded NUL byte in the name
        raise MapFormatError(f"{path}: cannot read ({getattr(exc, 'strerror', None) or exc})") from None
    if not stat.S_ISREG(st.st_mode):
        raise MapFormatError(f"{path}: not a regular file")
    if cap is not None and st.st_size > cap:
        raise MapFormatError(f"{path}: {st.st_size} bytes is larger than the {cap} bytes this format allows")
    return st.st_size


def _read_bytes(path: Path, cap: int | None = None, offset: int = 0, length: int = -1) -> bytes:
    _regular_file(path, cap)
    try:
        with open(path, "rb") as f:
            f.seek(offset)
            return f.read(length)
    except OSError as exc:
        raise MapFormatError(f"{path}: cannot read ({exc.strerror or exc})") from None


def _text(path: Path, cap: int | None = None) -> str:
    data = _read_bytes(path, cap)
    try:
        return data.decode("ascii")
    except UnicodeDecodeError:
        raise MapFormatError(f"{path}: not an ASCII Moving AI file") from None


def _positive_int(text: str, what: str, path: Path) -> int:
    if not (text.isascii() and text.isdigit()) or len(text) > 18:
        raise MapFormatError(f"{path}: height and width must be positive integers, got {what} {_show(text)}")
    value = int(text)
    if value <= 0:
        raise MapFormatError(f"{path}: height and width must be positive, got {what} {value}")
    return value


#: longest Moving AI header line read, line end included
_MAX_HEADER_LINE = 256


def _movingai_header(path: Path) -> tuple[int, int, int, int]:
    """A Moving AI map's height, width (checked against the cell limit), file size and the offset
    of its grid rows."""
    size = _regular_file(path)
    try:
        with open(path, "rb") as f:
            head = [f.readline(_MAX_HEADER_LINE) for _ in range(4)]
    except OSError as exc:
        raise MapFormatError(f"{path}: cannot read ({exc.strerror or exc})") from None
    long = next((i for i, b in enumerate(head) if len(b) == _MAX_HEADER_LINE and not b.endswith(b"\n")), None)
    if long is not None:
        raise MapFormatError(
            f"{path}: header line {long + 1} is longer than {_MAX_HEADER_LINE} bytes (a Moving AI header line is "
            "'key value' or 'map')"
        )
    try:
        lines = [b.decode("ascii").rstrip("\r\n") for b in head]
    except UnicodeDecodeError:
        raise MapFormatError(f"{path}: not an ASCII Moving AI file") from None
    if len(lines) < 4 or not head[3]:
        raise MapFormatError(f"{path}: too short for a Moving AI header (type, height, width, map)")
    header: dict[str, str] = {}
    for i, line in enumerate(lines[:3]):
        parts = line.split()
        if len(parts) != 2:
            raise MapFormatError(f"{path}: header line {i + 1} must be 'key value', got {_show(line)}")
        header[parts[0]] = parts[1]
    if lines[3].split() != ["map"]:
        raise MapFormatError(f"{path}: line 4 must be 'map', got {_show(lines[3])}")
    for key in ("type", "height", "width"):
        if key not in header:
            raise MapFormatError(f"{path}: header has no {key!r} line")
    h = _positive_int(header["height"], "height", path)
    w = _positive_int(header["width"], "width", path)
    check_cells(h, w, str(path), error=MapFormatError)
    body_offset = sum(len(b) for b in head)
    return h, w, size, body_offset


def read_movingai_map(path: str | os.PathLike, resolution_m: float = 1.0) -> GridMap:
    """Read a Moving AI ``.map``: ``.``, ``G`` and ``S`` are free; ``@ O T W`` blocked.

    Accepts LF, CRLF or CR line endings (any other control character is an unknown map
    character). Raises MapFormatError for a bad header, a wrong number of
    rows or columns (a truncated file), unknown characters, or a header whose height x width
    exceeds :func:`~petropath.maps.limits.max_cells` (checked before the grid is read).
    """
    path = Path(path)
    h, w, size, body_offset = _movingai_header(path)
    if size - body_offset > h * (w + 2) + 4096:  # rows of w cells and CRLF, plus trailing blank lines
        raise MapFormatError(f"{path}: {size} bytes is more than a {h} x {w} map holds")
    body = _read_bytes(path, offset=body_offset)
    try:
        # LF, CRLF or a lone CR end a row; str.splitlines() also split on VT, FF and \x1c-\x1e,
        # which then read as rows instead of unknown map characters
        rows = body.decode("ascii").replace("\r\n", "\n").replace("\r", "\n").split("\n")
    except UnicodeDecodeError:
        raise MapFormatError(f"{path}: not an ASCII Moving AI file") from None
    while rows and rows[-1] == "":
        rows.pop()
    cells = np.frombuffer("".join(rows).encode("ascii"), dtype=np.uint8)
    unknown = set(np.unique(cells).tobytes().decode("ascii")) - MOVINGAI_KNOWN  # before the shape: a stray
    if unknown:  # control character is named, not counted as a line end or a missing cell
        raise MapFormatError(f"{path}: unknown map characters {_show(''.join(sorted(unknown)))}")
    if len(rows) != h:
        raise MapFormatError(f"{path}: header says height {h} but the file has {len(rows)} grid rows (truncated?)")
    bad = next((i for i, r in enumerate(rows) if len(r) != w), None)
    if bad is not None:
        raise MapFormatError(f"{path}: row {bad} has {len(rows[bad])} cells, header says width {w}")
    grid = cells.reshape(h, w)
    passable = np.isin(grid, np.frombuffer("".join(sorted(MOVINGAI_PASSABLE)).encode(), np.uint8))
    return GridMap(~passable, resolution_m=resolution_m, name=path.stem)


def write_movingai_map(grid: GridMap, path: str | os.PathLike) -> None:
    """Write ``grid`` as a Moving AI ``.map`` (``.`` free, ``@`` blocked; LF line endings)."""
    rows = np.where(grid.blocked, ord("@"), ord(".")).astype(np.uint8)
    body = "\n".join(r.tobytes().decode("ascii") for r in rows)
    with writing(path) as p:
        p.write_text(f"type octile\nheight {grid.height}\nwidth {grid.width}\nmap\n{body}\n", encoding="ascii")


def read_movingai_scen(path: str | os.PathLike) -> list[Scenario]:
    """Read a Moving AI ``.map.scen`` (``version 1`` or ``1.0``), splitting on any whitespace.

    The map column keeps its basename only (files carry varying folder prefixes).

    Raises MapFormatError naming the file and line for a malformed line: not 9 columns, a
    non-numeric column, a map size below 1 x 1, a start or goal off the line's own map size,
    or a negative or non-finite optimal length (and for a ``path`` that is not a file name).
    """
    path = check_path(path, "path", MapFormatError)
    lines = _text(path, MAX_TEXT_BYTES).splitlines()
    if not lines or not lines[0].split() or lines[0].split()[0] != "version":
        raise MapFormatError(f"{path}: first line must be 'version 1', got {_show(lines[0] if lines else '')}")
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
            raise MapFormatError(f"{path}: line {n} has a non-numeric column: {_show(line)}") from None
        if not math.isfinite(opt) or opt < 0:
            raise MapFormatError(f"{path}: line {n} has an invalid optimal length {_show(parts[8])}")
        if w < 1 or h < 1:
            raise MapFormatError(f"{path}: line {n} gives a map of {w} x {h} cells; both must be at least 1")
        for what, (x, y) in (("start", (sx, sy)), ("goal", (gx, gy))):
            if not (0 <= x < w and 0 <= y < h):  # (-5, 0) was loaded and failed only when planned
                raise MapFormatError(
                    f"{path}: line {n} has its {what} ({x}, {y}) off its own {w} x {h} map: "
                    f"x must be in [0, {w - 1}] and y in [0, {h - 1}]"
                )
        out.append(Scenario(b, parts[1].replace("\\", "/").rsplit("/", 1)[-1], w, h, (sx, sy), (gx, gy), opt))
    return out


@contextmanager
def _opened_image(path: Path) -> Iterator[Any]:
    """The image at ``path``, opened lazily (only its header read), its size checked against the
    cell limit; Pillow's errors inside the block become :class:`MapFormatError` naming the file."""
    from PIL import Image

    _regular_file(path)
    try:
        with Image.open(path) as im:
            w, h = im.size
            check_cells(h, w, str(path), error=MapFormatError)
            yield im
    except MapFormatError:
        raise
    except (Image.DecompressionBombError, Image.DecompressionBombWarning) as exc:
        raise MapFormatError(f"{path}: refused by Pillow's decompression-bomb guard ({exc})") from None
    except _DECODER_ERRORS as exc:
        raise MapFormatError(f"{path}: not a readable image ({type(exc).__name__}: {exc})") from None


def _image_cells(path: Path) -> int:
    """An image's pixels, from its header, checked against the cell limit."""
    with _opened_image(path) as im:
        return im.size[0] * im.size[1]


@contextmanager
def _decoded_image(path: Path) -> Iterator[Any]:
    """The image at ``path``, decoded (32-bit float images refused), inside
    :func:`_opened_image`'s checks.

    The size in the header is checked against the cell limit before any pixel is decoded
    (Pillow opens lazily). Pillow's own decompression-bomb guard (``Image.MAX_IMAGE_PIXELS``,
    left at its default) refuses images above about 179 million pixels first.
    """
    with _opened_image(path) as im:
        im.load()
        if im.mode == "F":
            # 32-bit float pixels have no full scale: converting them to 8 bits clipped
            # 0..1 to levels 0 and 1, and a 0/1 float map read as all blocked
            raise MapFormatError(
                f"{path}: 32-bit float images have no gray scale to read occupancy from; "
                "save the map as an 8- or 16-bit gray image"
            )
        yield im


def _gray_levels(im: Any) -> tuple[np.ndarray, int]:
    """A decoded image's gray levels as unsigned integers and their full scale (255 or 65535)."""
    if im.mode in ("I;16", "I;16B", "I;16L", "I;16N", "I"):
        # 16-bit images (PIL reads them as I;16 or I): full scale is 65535
        return np.clip(np.asarray(im), 0, 65535).astype(np.uint16), 65535
    return np.asarray(im.convert("L"), dtype=np.uint8), 255


def _read_pixels(path: Path) -> tuple[np.ndarray, int]:
    """The gray levels and full scale (:func:`_gray_levels`) of the image at ``path``."""
    with _decoded_image(path) as im:
        return _gray_levels(im)


def _raw_values(im: Any, path: Path) -> np.ndarray:
    """The pixel values of an 8-bit gray image, as they are (ROS ``mode: raw``)."""
    if im.mode != "L":
        raise MapFormatError(
            f"{path}: mode: raw reads each pixel value as an occupancy percentage, so it needs an "
            f"8-bit gray image without alpha, got Pillow mode {im.mode}"
        )
    return np.asarray(im, dtype=np.uint8)


def _opaque(im: Any) -> np.ndarray | None:
    """Which pixels of a decoded image are fully opaque, or None when it has no transparency."""
    if not im.has_transparency_data:
        return None
    return np.asarray(im.convert("RGBA").getchannel("A")) == 255


def _level_table(full_scale: int) -> np.ndarray:
    """Brightness 0..1 of every gray level, the same float64 arithmetic for every pixel."""
    return np.arange(full_scale + 1, dtype=np.float64) / float(full_scale)


def _check_fraction(name: str, value: object, lo_open: bool = True) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise MapFormatError(f"{name} must be a number in (0, 1), got {_show(value)}")
    v = float(value)
    if not 0.0 < v < 1.0:
        raise MapFormatError(f"{name} must be in (0, 1), got {_show(value)}")
    return v


def read_image_map(
    path: str | os.PathLike, *, resolution_m: float = 1.0, threshold: float = 0.5, negate: bool = False
) -> GridMap:
    """Read an image: pixels darker than ``threshold`` (0..1 of full brightness) are obstacles.

    With ``negate`` bright pixels are obstacles instead. Row 0 is the image's top row. Colour
    images are converted to gray (ITU-R 601-2 luma); 16-bit images use 65535 as full scale.
    """
    path = Path(path)
    threshold = _check_fraction("threshold", threshold)
    levels, scale = _read_pixels(path)
    gray = _level_table(scale)
    table = gray > threshold if negate else gray < threshold
    return GridMap(table[levels], resolution_m=resolution_m, name=path.stem)


def read_costmap_image(
    path: str | os.PathLike,
    *,
    resolution_m: float = 1.0,
    origin_m: tuple[float, float] = (0.0, 0.0),
    cost_travel_multiplier: float = costmap.DEFAULT_COST_TRAVEL_MULTIPLIER,
    unknown_is_blocked: bool = True,
) -> GridMap:
    """Read an 8-bit image of ROS costmap values (0 free .. 252 costly, 253/254 blocked, 255
    unknown) into a map with a cost layer; the mapping is :mod:`petropath.maps.costmap`'s."""
    path = Path(path)
    levels, scale = _read_pixels(path)
    if scale != 255:
        raise MapFormatError(f"{path}: a costmap image must be 8-bit gray (values 0..255), got 16-bit")
    blocked, cost = costmap.costmap_to_cost(levels, cost_travel_multiplier, unknown_is_blocked=unknown_is_blocked)
    return GridMap(blocked, resolution_m=resolution_m, origin_m=origin_m, name=path.stem, cost=cost)


def _save_image(image: Any, path: str | os.PathLike) -> None:
    """Encode ``image`` in memory (format from the suffix), then write the bytes: Pillow writing a
    PGM straight to the file ignored a short write (a file size limit left a truncated file and no
    error); Python's own write raises, and :func:`writing` names the file."""
    from PIL import Image

    with writing(path) as p:
        fmt = Image.registered_extensions().get(p.suffix.lower())
        if fmt is None:  # Pillow's own error for a suffix it does not know
            image.save(p)
            return
        buf = io.BytesIO()
        image.save(buf, format=fmt)
        p.write_bytes(buf.getvalue())


def write_image_map(grid: GridMap, path: str | os.PathLike) -> None:
    """Write ``grid`` as an 8-bit image (obstacles black, free white); format from the suffix."""
    from PIL import Image

    _save_image(Image.fromarray(np.where(grid.blocked, 0, 254).astype(np.uint8)), path)


def write_costmap_image(grid: GridMap, path: str | os.PathLike, cost_travel_multiplier: float | None = None) -> float:
    """Write ``grid`` as an 8-bit image of ROS costmap values; returns the ``k`` used
    (:func:`petropath.maps.costmap.cost_to_costmap`), which reading needs back.

    The 253 free levels hold multipliers ``1 + k * v / 252`` only: when a free cell's multiplier
    does not read back identically (with this ``k``), a
    :class:`~petropath.errors.LossyFormatWarning` names the cell whose multiplier changes most
    (the file is written all the same; ``.npy`` keeps a cost layer exactly).
    """
    from PIL import Image

    values, k = costmap.cost_to_costmap(grid.blocked, grid.cost, cost_travel_multiplier)
    _save_image(Image.fromarray(values), path)
    change = costmap.quantisation_change(grid.blocked, grid.cost, k)
    if change is not None:
        (x, y), written, back = change
        _warn_lossy(
            f"{path}: the cost layer is written as 8-bit ROS costmap values (multiplier 1 + {k:g} * v / 252) "
            f"and does not read back exactly; the largest change: cell (x={x}, y={y}) {written!r} reads back as "
            f"{back!r} (.npy keeps the cost layer exactly)"
        )
    return k


def _warn_lossy(message: str) -> None:
    """A LossyFormatWarning pointing at the first caller outside this module (save_map,
    write_ros_map and write_costmap_image all warn about the caller's line)."""
    frame, level = sys._getframe(), 1
    while frame is not None and frame.f_code.co_filename == __file__:
        frame, level = frame.f_back, level + 1
    warnings.warn(message, LossyFormatWarning, stacklevel=level)


_ROS_MODES = ("trinary", "scale", "raw", "costmap")

#: occupancy probability of every ``mode: raw`` pixel value: v / 100, NaN (unknown) above 100
_RAW_OCCUPANCY = np.where(np.arange(256) <= 100, np.arange(256) / 100.0, np.nan)
_MAX_YAML_DEPTH = 32


def _yaml_number(meta: dict, key: str, path: Path, default: float | None = None) -> float:
    value = meta.get(key, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise MapFormatError(f"{path}: {key} must be a number, got {_show(value)}")
    try:
        v = float(value)
    except OverflowError:  # a YAML integer with hundreds of digits
        v = math.inf
    if not math.isfinite(v):
        raise MapFormatError(f"{path}: {key} must be a finite number, got {_show(value)}")
    return v


def _read_yaml(path: Path) -> dict:
    """The mapping in a small YAML file (safe_load, size-capped), or MapFormatError."""
    import yaml

    from petropath._yaml import safe_load

    data = _read_bytes(path, MAX_YAML_BYTES)
    # PyYAML's pure-Python scanner is quadratic in the flow nesting depth ("[[[[..."), so a
    # 64 KiB file could take minutes: refuse deep nesting first (counting brackets inside quotes
    # too, which only errs on the side of refusing; a ROS map YAML nests two levels)
    b = np.frombuffer(data, np.uint8)
    depth = np.cumsum(np.isin(b, (ord("["), ord("{"))).astype(np.int32) - np.isin(b, (ord("]"), ord("}"))))
    if depth.size and depth.max() > _MAX_YAML_DEPTH:
        raise MapFormatError(f"{path}: not valid YAML for a map (brackets nest deeper than {_MAX_YAML_DEPTH} levels)")
    try:
        meta = safe_load(data.decode("utf-8"))  # YAML 1.2 floats too: ROS writes resolution: 5e-2
    except (yaml.YAMLError, *_DECODER_ERRORS) as exc:
        raise MapFormatError(f"{path}: not valid YAML ({type(exc).__name__}: {_show(str(exc))})") from None
    if not isinstance(meta, dict):
        raise MapFormatError(f"{path}: a ROS map YAML must be a mapping with image, resolution and origin")
    return meta


def _ros_image(path: Path, meta: dict) -> Path:
    """The image a ROS map YAML names (its required keys checked)."""
    for key in ("image", "resolution", "origin"):
        if key not in meta:
            raise MapFormatError(f"{path}: missing required key {key!r}")
    if not isinstance(meta["image"], str) or not meta["image"].strip():
        raise MapFormatError(f"{path}: image must be a file name, got {_show(meta['image'])}")
    image = Path(meta["image"])
    return image if image.is_absolute() else path.parent / image


def _blocked_table(p: np.ndarray, occupied_thresh: float, free_thresh: float, unknown_is_blocked: bool) -> np.ndarray:
    """Blocked, per pixel value, from its occupancy probability ``p`` (NaN: unknown): occupied
    when p > occupied_thresh, free when p < free_thresh; anything else (between the thresholds,
    or unknown) is blocked when ``unknown_is_blocked``."""
    occupied = p > occupied_thresh
    free = p < free_thresh  # NaN is neither
    return occupied | (~free & unknown_is_blocked)


def read_ros_map(path: str | os.PathLike, *, unknown_is_blocked: bool = True) -> GridMap:
    """Read a ROS map_server map: a YAML file naming an image, with its metadata.

    Every pixel gets an occupancy probability p, as map_server computes it, and one rule: it is
    occupied (blocked) when p > occupied_thresh, free when p < free_thresh, and otherwise (between
    the thresholds, or unknown) blocked unless ``unknown_is_blocked`` is False. The modes:

    * ``trinary`` (the default): p = (255 - v) / 255 of the gray level v (or v / 255 with
      ``negate: 1``); map_server calls the in-between pixels unknown.
    * ``scale``: the same p; a pixel that is not fully opaque is unknown (ROS 2's map_server;
      ROS 1's applies transparency to in-between pixels only, which it grades 0..99 between the
      thresholds: petropath's grid has no partial occupancy, so they are blocked as in trinary).
    * ``raw``: the pixel value v is the occupancy in percent, p = v / 100, and v > 100 is unknown
      (ROS 2's map_server); the image must be 8-bit gray, and ``negate: 1`` is refused (ROS 1
      inverts raw values, ROS 2 ignores negate there).

    ``origin`` [x, y, yaw] is the world pose of the lower-left pixel; a non-zero yaw is rejected
    (a rotated map is not a grid in the world frame), an origin beyond GridMap's range is a
    MapFormatError naming the field. ROS's y axis points up, which is the GridMap world
    convention too.

    ``mode: costmap`` (petropath's extension) reads the image as ROS costmap values with a cost
    layer (:mod:`petropath.maps.costmap`; optional key ``cost_travel_multiplier``, default 2);
    ``negate`` and the thresholds do not apply to it. Every field is type-checked and the YAML
    file may be at most 64 KiB.
    """
    path = Path(path)
    meta = _read_yaml(path)
    image = _ros_image(path, meta)
    res = check_resolution(_yaml_number(meta, "resolution", path), MapFormatError, f"{path}: ")
    raw_origin = meta["origin"]
    if not isinstance(raw_origin, list) or len(raw_origin) != 3:
        raise MapFormatError(f"{path}: origin must be [x, y, yaw], got {_show(raw_origin)}")
    origin = [_yaml_number({"origin": v}, "origin", path) for v in raw_origin]
    if abs(origin[2]) > 1e-12:
        raise MapFormatError(f"{path}: origin yaw {origin[2]} is not supported (only axis-aligned maps)")
    occ = _yaml_number(meta, "occupied_thresh", path, 0.65)
    free = _yaml_number(meta, "free_thresh", path, 0.196)
    negate = meta.get("negate", 0)
    if negate not in (0, 1):
        raise MapFormatError(f"{path}: negate must be one of the numbers 0 or 1, got {_show(negate)}")
    if not 0 <= free <= occ <= 1:
        raise MapFormatError(f"{path}: need 0 <= free_thresh ({free}) <= occupied_thresh ({occ}) <= 1")
    mode = meta.get("mode", "trinary")
    if not isinstance(mode, str) or mode not in _ROS_MODES:
        raise MapFormatError(f"{path}: unknown mode {_show(mode)}; use one of {', '.join(_ROS_MODES)}")
    cost = None
    if mode == "costmap":
        if negate:
            raise MapFormatError(f"{path}: negate: 1 does not apply to mode: costmap (values are costs)")
        k = _yaml_number(meta, "cost_travel_multiplier", path, costmap.DEFAULT_COST_TRAVEL_MULTIPLIER)
        if not 0 <= k <= 1e6:
            raise MapFormatError(f"{path}: cost_travel_multiplier must be in [0, 1e6], got {k}")
        grid = read_costmap_image(
            image, resolution_m=res, cost_travel_multiplier=k, unknown_is_blocked=unknown_is_blocked
        )
        blocked, cost = grid.blocked, grid.cost
    else:
        if mode == "raw" and negate:
            raise MapFormatError(
                f"{path}: negate: 1 with mode: raw is refused (ROS 1's map_server inverts raw values, ROS 2's ignores "
                "negate in raw mode)"
            )
        blocked = _occupancy_blocked(image, mode, bool(negate), occ, free, unknown_is_blocked)
    with _file_values(path, "origin"):
        return GridMap(blocked, resolution_m=res, origin_m=(origin[0], origin[1]), name=path.stem, cost=cost)


def _occupancy_blocked(
    image: Path, mode: str, negate: bool, occupied_thresh: float, free_thresh: float, unknown_is_blocked: bool
) -> np.ndarray:
    """The blocked cells of a ROS occupancy image in ``mode`` trinary, scale or raw
    (:func:`read_ros_map` states the rule)."""
    with _decoded_image(image) as im:
        if mode == "raw":
            levels, p = _raw_values(im, image), _RAW_OCCUPANCY
        else:
            levels, scale = _gray_levels(im)
            gray = _level_table(scale)
            p = gray if negate else 1.0 - gray
        opaque = _opaque(im) if mode == "scale" else None
    blocked = _blocked_table(p, occupied_thresh, free_thresh, unknown_is_blocked)[levels]
    if opaque is not None:  # not fully opaque: unknown
        blocked = np.where(opaque, blocked, unknown_is_blocked)
    return blocked


@contextmanager
def _file_values(path: Path, field: str | None = None) -> Iterator[None]:
    """GridMap's :class:`InvalidMap` for values a file gave, as MapFormatError naming the file
    (and the file's ``field``)."""
    try:
        yield
    except MapFormatError:
        raise
    except InvalidMap as exc:
        raise MapFormatError(f"{path}: {field + ': ' if field else ''}{exc}", field=field) from None


def write_ros_map(grid: GridMap, yaml_path: str | os.PathLike) -> Path:
    """Write ``grid`` as ROS map_server YAML plus a PGM beside it; returns the PGM path.

    A map with a cost layer is written in ``mode: costmap`` (ROS costmap values, the
    ``cost_travel_multiplier`` recorded), so :func:`read_ros_map` reads it back with its costs.
    """
    import yaml

    yaml_path = Path(yaml_path)
    pgm = yaml_path.with_suffix(".pgm")
    meta = {
        "image": pgm.name,
        "resolution": grid.resolution_m,
        "origin": [grid.origin_m[0], grid.origin_m[1], 0.0],
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
        "mode": "trinary",
    }
    if grid.has_cost:
        meta["mode"] = "costmap"
        meta["cost_travel_multiplier"] = write_costmap_image(grid, pgm)
    else:
        write_image_map(grid, pgm)
    with writing(yaml_path) as p:
        p.write_text(yaml.safe_dump(meta, sort_keys=False))
    return pgm


_NPY_KINDS = "biuf"  # bool, signed and unsigned integers, floats


def read_npy_array(path: str | os.PathLike) -> np.ndarray:
    """A 2-D boolean or real numeric array from a ``.npy`` file, never unpickling anything.

    The header (magic, version 1.0 or 2.0, dtype, shape) is parsed and checked first: the shape
    against the cell limit and the data size against the file size, before the data is read.
    """
    path = Path(path)
    h, w, fortran, dtype, offset = _npy_header(path)
    data = _read_bytes(path, offset=offset, length=h * w * dtype.itemsize)
    return np.frombuffer(data, dtype=dtype).reshape((h, w), order="F" if fortran else "C")


def _npy_header(path: Path) -> tuple[int, int, bool, np.dtype, int]:
    """A ``.npy`` file's rows, columns (checked against the cell limit and the file size),
    order, dtype and data offset, from its header alone."""
    size = _regular_file(path)
    fmt = np.lib.format
    try:
        with open(path, "rb") as f:
            version = fmt.read_magic(f)
            if version == (1, 0):
                shape, fortran, dtype = fmt.read_array_header_1_0(f)
            elif version == (2, 0):
                shape, fortran, dtype = fmt.read_array_header_2_0(f)
            else:
                raise MapFormatError(f"{path}: .npy format version {version} is not supported (1.0 or 2.0)")
            offset = f.tell()
    except MapFormatError:
        raise
    except _DECODER_ERRORS as exc:
        raise MapFormatError(f"{path}: not a valid .npy array ({type(exc).__name__}: {_show(str(exc))})") from None
    if dtype.hasobject or dtype.kind not in _NPY_KINDS or dtype.subdtype is not None or dtype.names:
        raise MapFormatError(f"{path}: expected a 2-D boolean or numeric array, got dtype {dtype}")
    if len(shape) != 2:
        raise MapFormatError(f"{path}: expected a 2-D boolean or numeric array, got shape {_show(shape)}")
    h, w = (int(n) for n in shape)
    if h < 1 or w < 1:
        raise MapFormatError(f"{path}: the array has no cells (shape {shape})")
    check_cells(h, w, str(path), error=MapFormatError)
    nbytes = h * w * dtype.itemsize
    if size - offset < nbytes:
        raise MapFormatError(
            f"{path}: truncated: the header promises {nbytes} bytes of data, the file has {size - offset}"
        )
    return h, w, bool(fortran), dtype, offset


def read_cost_npy(
    path: str | os.PathLike, *, resolution_m: float = 1.0, origin_m: tuple[float, float] = (0.0, 0.0)
) -> GridMap:
    """A map from a ``.npy`` of cost multipliers: >= 1 on free cells, ``inf`` on blocked cells.

    Raises MapFormatError for NaN, values below 1 or finite values above
    :data:`petropath.maps.grid.MAX_COST`, naming the first bad cell.
    """
    path = Path(path)
    return _cost_grid(read_npy_array(path), path, resolution_m, origin_m)


def _cost_grid(arr: np.ndarray, path: Path, resolution_m: float, origin_m: tuple[float, float]) -> GridMap:
    arr = arr.astype(np.float64)
    blocked = np.isposinf(arr)
    bad = ~blocked & ~((arr >= 1.0) & (arr <= MAX_COST))  # NaN fails both comparisons
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise MapFormatError(
            f"{path}: cost multipliers must be numbers in [1, {MAX_COST:g}] or inf (blocked); "
            f"cell (x={c}, y={r}) has {float(arr[r, c])!r}"
        )
    arr[blocked] = 1.0
    return GridMap(blocked, resolution_m=resolution_m, origin_m=origin_m, name=path.stem, cost=arr)


def _image_suffixes() -> tuple[str, ...]:
    return (".png", ".pgm", ".ppm", ".bmp", ".tif", ".tiff", ".jpg", ".jpeg", ".gif")


def load_map(
    path: str | os.PathLike, *, resolution_m: float | None = None, threshold: float = 0.5, cost: bool | None = None
) -> GridMap:
    """Load a map, choosing the reader by suffix: .map, .yaml/.yml, .npy, or an image.

    ``resolution_m`` sets metres per cell for formats that do not store it (default 1.0);
    for ROS YAML the file's own resolution is used and passing a different one is an error.

    ``cost=True`` reads the file as a cost layer: a ``.npy`` of multipliers (>= 1, ``inf``
    blocked; :func:`read_cost_npy`) or an 8-bit image of ROS costmap values
    (:func:`read_costmap_image`). A ROS YAML says itself whether it is a costmap (``mode:
    costmap``); ``cost=True`` then requires that mode. Moving AI maps carry no costs.
    ``cost=None`` (the default) tells a ``.npy`` of cost multipliers from an occupancy array by
    its content: a float array whose every value is at least 1 (``inf`` included) is what
    :func:`save_map` writes for a map with a cost layer (as occupancy it would be all blocked);
    a float array of 0s and 1s, or any other dtype, is occupancy, non-zero blocked; a float array
    with other values is refused as ambiguous (``cost=False`` reads it as occupancy). Images are
    occupancy unless ``cost=True``.
    ``cost=False`` always reads occupancy.
    """
    if cost is not None and not isinstance(cost, bool):
        raise MapFormatError(f"cost must be True, False or None, got {type(cost).__name__}")
    path = check_path(path, "path", MapFormatError)
    suffix = path.suffix.lower()
    if resolution_m is not None and not isinstance(resolution_m, (int, float)):
        raise MapFormatError(f"resolution_m must be a number of metres, got {resolution_m!r}")
    res = 1.0 if resolution_m is None else check_resolution(resolution_m, MapFormatError)
    if suffix == ".map":
        if cost:
            raise MapFormatError(f"{path}: Moving AI maps carry no cost layer (cost=True)")
        return read_movingai_map(path, resolution_m=res)
    if suffix in (".yaml", ".yml"):
        grid = read_ros_map(path)
        if resolution_m is not None and abs(grid.resolution_m - res) > 1e-12:
            raise MapFormatError(f"{path}: file says resolution {grid.resolution_m}, caller asked for {res}")
        if cost and not grid.has_cost and _read_yaml(path).get("mode") != "costmap":
            raise MapFormatError(f"{path}: cost=True needs a ROS YAML with mode: costmap")
        return grid
    if suffix == ".npy":
        if cost:
            return read_cost_npy(path, resolution_m=res)
        arr = read_npy_array(path)
        if cost is None and arr.dtype.kind == "f" and arr.size and bool(np.all(arr >= 1.0)):  # NaN fails
            return _cost_grid(arr, path, res, (0.0, 0.0))  # the multipliers save_map writes
        if cost is None and arr.dtype.kind == "f" and arr.size and not bool(np.all((arr == 0) | (arr == 1))):
            # neither reading is safe to guess: [[1, 1.5], [0.99, 1]] came back all blocked
            finite = arr[np.isfinite(arr)]
            low = f"{float(finite.min()):g}" if finite.size else "nan"
            raise MapFormatError(
                f"{path}: a float array with values other than 0 and 1 (smallest {low}) is neither an "
                "occupancy grid (0 free, 1 blocked) nor a cost layer (every multiplier >= 1); "
                "load_map(..., cost=False) reads non-zero as blocked"
            )
        with _file_values(path):  # non-zero is blocked; NaN is refused (it used to count as non-zero)
            return GridMap(arr, resolution_m=res, name=path.stem)
    if suffix in _image_suffixes():
        if cost:
            return read_costmap_image(path, resolution_m=res)
        return read_image_map(path, resolution_m=res, threshold=threshold)
    raise MapFormatError(f"{path}: unknown map format {suffix!r}; use .map, .yaml, .npy or an image")


def map_cells(path: str | os.PathLike) -> int:
    """The cells of the map :func:`load_map` would read from ``path``, from the file's header
    alone (a Moving AI header, an image's size, a ``.npy`` shape, a ROS YAML's image), checked
    against the cell limit; nothing is decoded. MapFormatError as :func:`load_map` would raise."""
    path = check_path(path, "path", MapFormatError)
    suffix = path.suffix.lower()
    if suffix == ".map":
        h, w, _, _ = _movingai_header(path)
        return h * w
    if suffix in (".yaml", ".yml"):
        return _image_cells(_ros_image(path, _read_yaml(path)))
    if suffix == ".npy":
        h, w, _, _, _ = _npy_header(path)
        return h * w
    if suffix in _image_suffixes():
        return _image_cells(path)
    raise MapFormatError(f"{path}: unknown map format {suffix!r}; use .map, .yaml, .npy or an image")


#: what a map file of each kind keeps beyond the obstacles (other suffixes: obstacles only)
_KEEPS = {".yaml": ("cost", "resolution", "origin"), ".yml": ("cost", "resolution", "origin"), ".npy": ("cost",)}


def _not_written(grid: GridMap, suffix: str) -> list[str]:
    """What of ``grid`` a ``suffix`` file would not keep: its cost layer, its resolution (unless
    1 m per cell, what such a file reads back as) and its origin (unless (0, 0))."""
    keeps = _KEEPS.get(suffix, ())
    lost = []
    if grid.has_cost and "cost" not in keeps:
        lost.append("the cost layer")
    if grid.resolution_m != 1.0 and "resolution" not in keeps:
        lost.append(f"the resolution ({grid.resolution_m:g} m per cell; it reads back as 1 m unless told)")
    if tuple(grid.origin_m) != (0.0, 0.0) and "origin" not in keeps:
        lost.append(f"the origin ({grid.origin_m[0]:g}, {grid.origin_m[1]:g}) m")
    return lost


def save_map(grid: GridMap, path: str | os.PathLike) -> None:
    """Save a map, choosing the writer by suffix (.map, .yaml, .npy or an image).

    ``.yaml`` (ROS map_server YAML plus a PGM) keeps the resolution, the origin and a cost layer
    (``mode: costmap``), the costs as 8-bit ROS costmap values: 253 free levels
    ``1 + k * v / 252`` (``k`` chosen by :func:`petropath.maps.costmap.travel_multiplier_for`,
    exact for multipliers in steps of 0.25 up to 64). ``.npy`` keeps a cost layer
    exactly (float64 multipliers, ``inf`` on blocked cells; read back by ``load_map``, which
    recognises them) but not the resolution or origin. A ``.map`` or image file (.png, .pgm,
    .bmp, .tif) stores obstacles only. The file is written all the same, and when it loses
    something the map has (a cost layer, a resolution other than 1 m per cell, an origin other
    than (0, 0), or, in ``.yaml``, a multiplier the 8-bit levels do not hold exactly, naming the
    cell that changes most) a :class:`~petropath.errors.LossyFormatWarning` says what was lost and
    the format that keeps it (the CLI prints it as one ``warning:`` line on stderr).

    Raises MapFormatError for a suffix it cannot write, InvalidMap when ``grid`` is not a
    GridMap, InvalidParameter (field ``path``) when ``path`` is not a file name (a str or a
    Path), and :class:`~petropath._files.WriteError` (an OSError naming the file) when writing fails.
    """
    check_grid(grid)
    with writing(path) as path:  # a FIFO there blocked the write for ever
        suffix = path.suffix.lower()
        if suffix == ".map":
            write_movingai_map(grid, path)
        elif suffix in (".yaml", ".yml"):
            write_ros_map(grid, path)
        elif suffix == ".npy":
            if grid.has_cost:
                np.save(path, np.where(grid.blocked, np.inf, grid.cost), allow_pickle=False)
            else:
                np.save(path, np.asarray(grid.blocked), allow_pickle=False)
        elif suffix in (".png", ".pgm", ".bmp", ".tif", ".tiff"):
            write_image_map(grid, path)
        else:  # lossy formats (.jpg) would blur the obstacles' edges
            raise MapFormatError(
                f"{path}: cannot write {suffix!r} maps; use .map, .yaml, .npy, .png, .pgm, .bmp or .tif"
            )
    lost = _not_written(grid, suffix)
    if lost:
        keeps = ".yaml keeps all of it" + (
            " (costs as 8-bit levels); .npy keeps the cost layer exactly" if grid.has_cost and suffix != ".npy" else ""
        )
        _warn_lossy(
            f"{path}: a {suffix} map stores {'obstacles and costs' if suffix == '.npy' else 'obstacles'} only; "
            f"not written: {', '.join(lost)} ({keeps})"
        )
