"""The map store: map ids to maps, without ever turning a request into a file path.

An id is ``plant:SEED[:SIZE_M]`` (the seeded plant generator, 0.1 m cells, ``SIZE_M`` metres a
side, default the paper's 10 m) or a name: a file stem in the store folder or an uploaded map.
Names must match ``[A-Za-z0-9_-]{1,64}``; folder names are looked up in a listing of the folder,
so an id such as ``../../etc/passwd`` is simply unknown. Maps are immutable
(:class:`~petropath.GridMap`) and shared between threads; the least recently used generated or
loaded ones are dropped beyond ``map_cache_size``.
"""

from __future__ import annotations

import io
import re
import tempfile
import threading
from collections import OrderedDict
from pathlib import Path
from typing import Any

import numpy as np

from petropath.errors import InvalidParameter, MapFormatError
from petropath.maps.formats import load_map
from petropath.maps.grid import Cell, GridMap
from petropath.maps.plant import PAPER_RESOLUTION_M, PAPER_SIZE_M, plant_map, plant_query
from petropath.service.config import ServiceConfig

__all__ = ["MapStore", "UnknownMap", "NAME_RE", "UPLOAD_FORMATS", "describe"]

NAME_RE = re.compile(r"[A-Za-z0-9_-]{1,64}")
_PLANT_RE = re.compile(r"plant:(\d{1,9})(?::(\d{1,4}(?:\.\d{1,3})?))?", re.ASCII)  # ASCII: "٣" is not a seed


def _plant(map_id: str) -> re.Match[str] | None:
    """The parts of a plant id, None for any other id. A malformed plant id (``plant:1:-5``,
    ``plant:1:1000000``) names no map (404), and the answer says what a plant id is."""
    m = _PLANT_RE.fullmatch(map_id)
    if m is None and map_id.startswith("plant:"):
        raise UnknownMap(
            f"unknown map {map_id!r}: a plant id is plant:SEED[:SIZE_M], SEED up to 9 digits and SIZE_M the side "
            "in metres (up to 4 digits and 3 decimals, at least 1, e.g. plant:3:50)"
        )
    return m
#: file suffixes the store folder may hold, in order of preference for one stem
_STORE_SUFFIXES = (".yaml", ".yml", ".map", ".npy", ".png", ".pgm")
#: formats an upload may have (ROS YAML needs its image beside it, so it is not uploadable)
UPLOAD_FORMATS = ("map", "npy", "png", "pgm")


class UnknownMap(LookupError):
    """No map has this id (the service answers 404)."""


class MapStore:
    """Maps by id: generated, from the store folder, or uploaded. Thread-safe."""

    def __init__(self, config: ServiceConfig) -> None:
        self.config = config
        self._lock = threading.Lock()
        self._cache: OrderedDict[str, GridMap] = OrderedDict()
        self._uploads: OrderedDict[str, GridMap] = OrderedDict()

    # ------------------------------------------------------------------ lookup
    def _folder_files(self) -> dict[str, Path]:
        """Stem -> file of every map in the store folder (listed, never built from a request)."""
        folder = self.config.maps_dir
        if folder is None:
            return {}
        out: dict[str, Path] = {}
        for suffix in _STORE_SUFFIXES:
            for f in sorted(folder.iterdir()):
                if f.is_file() and f.suffix.lower() == suffix and NAME_RE.fullmatch(f.stem):
                    out.setdefault(f.stem, f)
        return out

    def ids(self) -> list[dict[str, str]]:
        """Every named map: ``{"id", "source"}`` with source ``store`` or ``upload``."""
        with self._lock:
            uploads = list(self._uploads)
        rows = [{"id": name, "source": "store"} for name in self._folder_files()]
        return rows + [{"id": name, "source": "upload"} for name in uploads if name not in self._folder_files()]

    def get(self, map_id: str) -> GridMap:
        """The map with this id; raises :class:`UnknownMap` or InvalidParameter (too large)."""
        if not isinstance(map_id, str):
            raise UnknownMap(f"unknown map {map_id!r}")
        m = _plant(map_id)
        # one cache entry per plant map, however its id is spelled ("plant:03:50.0" is "plant:3:50")
        key = f"plant:{int(m.group(1))}:{float(m.group(2) or PAPER_SIZE_M):g}" if m else map_id
        with self._lock:
            if map_id in self._uploads:
                return self._uploads[map_id]
            if key in self._cache:
                self._cache.move_to_end(key)
                return self._cache[key]
        grid = self._make(map_id)
        self._put(self._cache, key, grid, self.config.map_cache_size)
        return grid

    def _put(self, table: OrderedDict[str, GridMap], key: str, grid: GridMap, limit: int) -> None:
        """Keep ``grid`` as the newest entry of ``table``, dropping the oldest beyond ``limit``."""
        with self._lock:
            table[key] = grid
            table.move_to_end(key)
            while len(table) > limit:
                table.popitem(last=False)

    def _make(self, map_id: str) -> GridMap:
        m = _plant(map_id)
        if m:
            seed = int(m.group(1))
            size_m = float(m.group(2)) if m.group(2) else PAPER_SIZE_M
            cells = round(size_m / PAPER_RESOLUTION_M) ** 2
            if not size_m >= 1.0 or cells > self.config.max_cells:
                raise InvalidParameter(
                    f"map {map_id!r}: plant size must be >= 1 m and at most {self.config.max_cells} cells, "
                    f"got {size_m:g} m ({cells} cells)",
                    field="map",
                )
            return plant_map(seed, width_m=size_m, height_m=size_m)
        if NAME_RE.fullmatch(map_id):
            path = self._folder_files().get(map_id)
            if path is not None:
                grid = load_map(path)
                self._check_size(grid, map_id, "map")
                return grid
        raise UnknownMap(f"unknown map {map_id!r}: use plant:SEED[:SIZE_M] or a name from GET /api/maps")

    def mission_map(self, map_id: str) -> tuple[dict[str, Any], Path]:
        """The ``map`` entry of a mission for this id, and the folder its ``file`` is relative to.

        Plant ids become ``{"plant": ...}``; store names the file from the folder's listing
        (so the name is never a path); uploaded maps have no file to name.
        """
        m = _plant(map_id)
        if m:
            self.get(map_id)  # the size limit, with the same message as for plans
            size_m = float(m.group(2)) if m.group(2) else PAPER_SIZE_M
            return {"plant": {"seed": int(m.group(1)), "size_m": size_m, "resolution_m": PAPER_RESOLUTION_M}}, Path(".")
        path = self._folder_files().get(map_id) if NAME_RE.fullmatch(map_id) else None
        if path is not None:
            return {"file": path.name}, path.parent
        with self._lock:
            uploaded = map_id in self._uploads
        if uploaded:
            raise InvalidParameter(
                f"map {map_id!r}: missions run on plant:SEED[:SIZE_M] or store maps, not uploads", field="map"
            )
        raise UnknownMap(f"unknown map {map_id!r}: use plant:SEED[:SIZE_M] or a name from GET /api/maps")

    def _check_size(self, grid: GridMap, what: str, field: str) -> None:
        if grid.width * grid.height > self.config.max_cells:
            raise InvalidParameter(
                f"map {what!r} has {grid.width * grid.height} cells, more than the limit {self.config.max_cells}",
                field=field,
            )

    # ------------------------------------------------------------------ upload
    def add_upload(self, name: str, fmt: str, data: bytes, resolution_m: float | None = None) -> GridMap:
        """Parse ``data`` (a map file's bytes in format ``fmt``) with the library's loaders and keep it.

        The bytes go to a fresh temporary folder under a fixed file name, so the name given
        never reaches the file system.
        """
        if not NAME_RE.fullmatch(name) or _PLANT_RE.fullmatch(name):
            raise InvalidParameter(f"name must match [A-Za-z0-9_-]{{1,64}}, got {name!r}", field="name")
        if fmt not in UPLOAD_FORMATS:
            raise InvalidParameter(f"format must be one of {', '.join(UPLOAD_FORMATS)}, got {fmt!r}", field="format")
        if name in self._folder_files():
            raise InvalidParameter(f"name {name!r} is taken by a map in the store folder", field="name")
        if fmt in ("png", "pgm"):
            self._check_image_size(data)
        with tempfile.TemporaryDirectory(prefix="petropath-upload-") as tmp:
            path = Path(tmp) / f"upload.{fmt}"
            path.write_bytes(data)
            try:
                grid = load_map(path, resolution_m=resolution_m)
            except MapFormatError as exc:
                raise MapFormatError(str(exc).replace(str(path), "upload")) from None
            except (ValueError, OSError, UnicodeDecodeError, IndexError) as exc:  # a loader's gap: still bad input
                raise MapFormatError(f"upload: not a readable {fmt} map ({type(exc).__name__})") from None
        self._check_size(grid, name, "data_base64")
        grid = GridMap(grid.blocked, grid.resolution_m, grid.origin_m, name, cost=grid.cost)
        self._put(self._uploads, name, grid, self.config.max_uploads)
        return grid

    def _check_image_size(self, data: bytes) -> None:
        """Refuse an image whose header promises more cells than allowed, before decoding it."""
        from PIL import Image, UnidentifiedImageError

        try:
            with Image.open(io.BytesIO(data)) as im:
                w, h = im.size
        except UnidentifiedImageError:
            raise MapFormatError("upload: not a readable image (unknown or damaged image format)") from None
        except Image.DecompressionBombError as exc:  # Pillow's own guard: far above any map limit
            raise InvalidParameter(f"upload: image too large ({exc})", field="data_base64") from None
        except (OSError, ValueError) as exc:
            raise MapFormatError(f"upload: not a readable image ({type(exc).__name__}: {exc})") from None
        if w * h > self.config.max_cells:
            raise InvalidParameter(
                f"upload: image has {w * h} cells, more than the limit {self.config.max_cells}", field="data_base64"
            )


def _nearest_free(grid: GridMap, cell: Cell) -> Cell | None:
    """``cell`` if it is free, else the free cell nearest to it (None: the map has none)."""
    x, y = cell
    if not grid.blocked[y, x]:
        return cell
    free = np.argwhere(~grid.blocked)
    if not len(free):
        return None
    fy, fx = free[int(np.argmin((free[:, 0] - y) ** 2 + (free[:, 1] - x) ** 2))]
    return int(fx), int(fy)


def describe(map_id: str, grid: GridMap) -> dict[str, Any]:
    """Metadata of a map: size, resolution, origin, blocked fraction, cost layer, and a default
    query the console can plan at once: :func:`plant_query`'s cells, each moved to the nearest
    free cell (``None`` on a map with no free cell)."""
    start, goal = (_nearest_free(grid, c) for c in plant_query(grid))
    return {
        "id": map_id,
        "name": grid.name,
        "width": grid.width,
        "height": grid.height,
        "resolution_m": grid.resolution_m,
        "origin_m": list(grid.origin_m),
        "blocked_fraction": float(np.mean(grid.blocked)),
        "has_cost": grid.has_cost,
        "default_start": list(start) if start else None,
        "default_goal": list(goal) if goal else None,
    }
