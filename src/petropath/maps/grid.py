"""The occupancy grid every planner reads: :class:`GridMap`.

Conventions
-----------
* ``blocked`` is a boolean array indexed ``[row, col]``; True means the cell is an obstacle.
* Cells are addressed as ``(x, y) = (col, row)``, row 0 at the top, as in Moving AI files and
  images.
* World coordinates are metres in a frame whose y axis points *up* (as in ROS): ``origin_m`` is
  the world position of the lower-left corner of the grid, and a cell's world position is its
  centre. So cell ``(x, y)`` lies at ``(ox + (x + 0.5) r, oy + (H - y - 0.5) r)``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from functools import cached_property
from typing import Any

import numpy as np
from scipy import ndimage

from petropath._validate import check_flag, check_number, check_reals, check_type, ordered_items, show
from petropath.errors import InvalidMap, InvalidParameter, InvalidQuery
from petropath.maps.limits import MAX_ORIGIN_M, check_cells, check_resolution

__all__ = ["GridMap", "Cell", "cell_pair", "cell_in", "check_grid", "check_cost_layer", "check_path_points"]

Cell = tuple[int, int]

#: largest cost multiplier a map may carry (keeps costs finite and comparable)
MAX_COST = 1e6
#: :meth:`GridMap.inflate` dilates by a disc below this radius (cells), else thresholds the EDT
_DILATE_BELOW_CELLS = 3.0


def check_cost_layer(
    cost: Any, shape: tuple[int, int] | None = None, blocked: np.ndarray | None = None, error: type = InvalidMap
) -> np.ndarray:
    """A cost layer as a float64 array, or ``error`` (field ``cost``) naming what is wrong.

    The rule of every cost layer: real numbers, 2-D (of ``shape`` when given), each multiplier
    finite and in ``[1, MAX_COST]`` (values on ``blocked`` cells are set to 1 first, when a mask
    is given). :class:`GridMap` raises :class:`~petropath.errors.InvalidMap`;
    :func:`petropath.motion.travel_time_s` the same rule as :class:`~petropath.errors.InvalidParameter`.
    """
    try:
        raw = np.asarray(cost)  # a ragged list: ValueError
        if np.iscomplexobj(raw):  # a cast would drop the imaginary part with a mere warning
            raise error("cost must be an array of real numbers, got complex values", field="cost")
        if raw.dtype.kind in "bUS":  # booleans and strings are not multipliers
            raise TypeError
        arr = np.array(raw, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):  # OverflowError: an int too large for a float
        raise error(f"cost must be a 2-D array of numbers, got {show(cost, 60)}", field="cost") from None
    if shape is not None and arr.shape != shape:
        raise error(f"cost has shape {arr.shape} but the map has shape {shape}", field="cost")
    if arr.ndim != 2 or arr.size == 0:
        raise error(f"cost must be a 2-D array of at least one cell, got shape {arr.shape}", field="cost")
    if blocked is not None:
        arr[blocked] = 1.0
    bad = ~np.isfinite(arr) | (arr < 1.0) | (arr > MAX_COST)
    if bad.any():
        r, c = np.argwhere(bad)[0]
        where = "" if blocked is None else " on free cells"
        raise error(
            f"cost multipliers must be finite numbers in [1, {MAX_COST:g}]{where}; "
            f"cell (x={c}, y={r}) has {float(arr[r, c])!r}",
            field="cost",
        )
    return arr


def _check_cost(cost: np.ndarray | None, blocked: np.ndarray) -> np.ndarray | None:
    """Validate a cost layer against ``blocked``; None when absent or uniform."""
    if cost is None:
        return None
    arr = check_cost_layer(cost, blocked.shape, blocked)
    if (arr == 1.0).all():
        return None
    arr.setflags(write=False)
    return arr


def cell_pair(cell: Any, what: str = "cell", error: type = InvalidQuery) -> Cell:
    """``cell`` as a pair of ints ``(x, y)``, on a map or not; raises ``error`` naming ``what``
    when it is not two integers in order: a tuple, a list, an array, a pandas row or any other
    iterable of two. Bools, fractional floats, strings, bytes, mappings and sets are refused (a
    dict was read as its keys, bytes as their byte values, and a set has no order)."""
    if type(cell) is tuple and len(cell) == 2 and type(cell[0]) is int and type(cell[1]) is int:
        return cell  # the common case, checked without building lists
    vals = ordered_items(cell, 3)  # three at most: an endless iterator is not a pair
    if vals is None or len(vals) != 2:
        raise error(f"{what} must be a pair of integers (x, y), got {show(cell, 60)}", field=what)
    out = []
    for v in vals:
        if isinstance(v, (bool, np.bool_)) or not (
            isinstance(v, (int, np.integer)) or (isinstance(v, (float, np.floating)) and float(v).is_integer())
        ):
            raise error(f"{what} must be a pair of integers (x, y), got {show(cell, 60)}", field=what)
        out.append(int(v))
    return (out[0], out[1])


def cell_in(cell: Iterable[int], shape: tuple[int, int], what: str = "cell", error: type = InvalidQuery) -> Cell:
    """``cell`` as a pair of ints ``(x, y)`` inside an array of ``shape`` (H, W); raises ``error``
    naming ``what`` when it is not two integers (:func:`cell_pair`) or is off it."""
    x, y = cell_pair(cell, what, error)
    h, w = shape
    if not (0 <= x < w and 0 <= y < h):
        raise error(f"{what} ({x}, {y}) is off the map: x must be in [0, {w - 1}] and y in [0, {h - 1}]", field=what)
    return (x, y)


def check_grid(value: Any, name: str = "grid") -> GridMap:
    """``value`` if it is a :class:`GridMap`, else :class:`~petropath.errors.InvalidMap` naming
    ``name`` (the one type check of every public function that takes a map)."""
    return check_type(name, value, GridMap, InvalidMap)


def _points(value: Any, what: str, error: type) -> np.ndarray:
    """``value`` as an (N, 2) float array of finite numbers (one pair or an (N, 2) array), else
    ``error`` naming ``what``: the cheap check of the vectorised cell/world conversions."""
    a = check_reals(what, value, finite=True, error=error)
    if a.shape[-1:] != (2,) and a.size:
        raise error(f"{what} must be an (N, 2) array of numbers (x, y), got shape {a.shape}", field=what)
    return a.reshape(-1, 2)


def check_path_points(path: Any, what: str = "path", shape: tuple[int, int] | None = None) -> np.ndarray:
    """A caller's path as an (N, 2) float array of finite ``(x, y)``, on a ``shape`` = (H, W)
    grid when given (within every cell's square: ``-0.5 <= x <= W - 0.5``, the same for y).

    Raises :class:`~petropath.errors.InvalidParameter` naming ``what`` when it is not real
    numbers in two columns (rows of three, a flat list, strings and booleans are refused, not
    reshaped or converted), a vertex is not finite, or one lies off the grid. An empty path is a
    (0, 2) array.
    """
    where = "" if shape is None else f" on the {shape[1]} x {shape[0]} map"
    want = f"an (N, 2) array of numbers (x, y){where}"
    try:
        raw = np.asarray(path)
        if raw.dtype.kind not in "iufO" and raw.size:  # booleans, strings, complex numbers
            raise TypeError
        listed = raw.dtype.kind == "O" or not isinstance(path, np.ndarray)  # a list: numpy reads True as 1
        if listed and any(isinstance(v, (bool, np.bool_, str, bytes)) for v in np.asarray(path, dtype=object).ravel()):
            raise TypeError
        p = np.asarray(raw, dtype=float)
    except (TypeError, ValueError):
        raise InvalidParameter(f"{what} must be {want}, got {show(path, 60)}", field=what) from None
    if p.size == 0:
        return np.zeros((0, 2))
    if p.ndim != 2 or p.shape[1] != 2:
        raise InvalidParameter(f"{what} must be {want}, got shape {p.shape}", field=what)
    if not np.isfinite(p).all():
        raise InvalidParameter(f"{what} vertices must be finite numbers", field=what)
    if shape is not None:
        h, w = shape
        off = (p[:, 0] < -0.5) | (p[:, 0] > w - 0.5) | (p[:, 1] < -0.5) | (p[:, 1] > h - 0.5)
        if off.any():
            i = int(np.argmax(off))
            raise InvalidParameter(f"{what} vertex {i} ({p[i, 0]:g}, {p[i, 1]:g}) is off the {w} x {h} map", field=what)
    return p


class GridMap:
    """An immutable occupancy grid in metric units.

    Parameters
    ----------
    blocked : array_like of bool, shape (H, W)
        True where the cell is an obstacle. Copied and made read-only. At most
        :func:`petropath.maps.limits.max_cells` cells (default 2**28; ``PETROPATH_MAX_CELLS``).
    resolution_m : float
        Side of one square cell in metres, in [0.001, 1000] (:data:`~petropath.maps.limits.RESOLUTION_RANGE_M`).
        The paper uses 0.1 m (1 dm).
    origin_m : (float, float)
        World position in metres of the grid's lower-left corner.
    name : str
        A label for figures and records.
    cost : array_like of float, shape (H, W), optional
        Per-cell cost multipliers >= 1 (1 = open floor; 2 = a zone driven at half speed). The
        cost of a move from cell u to cell v is its length in cells times ``(cost[u] + cost[v]) / 2``
        (scikit-image's ``MCP_Geometric`` convention), so cost is proportional to travel time.
        Values on blocked cells are ignored (stored as 1). Copied and made read-only; ``None`` (or
        an array of ones) means a uniform map, and :attr:`cost` is then ``None``.

    Raises
    ------
    InvalidMap
        When ``blocked`` is not a 2-D array of booleans or real numbers (a ragged list included),
        the resolution is out of range, ``origin_m`` is not two numbers within
        :data:`~petropath.maps.limits.MAX_ORIGIN_M` of (0, 0), or a cost layer is unusable
        (:func:`check_cost_layer`); ``field`` names the argument.

    Examples
    --------
    >>> import numpy as np
    >>> g = GridMap(np.zeros((3, 4), bool), resolution_m=0.5)
    >>> g.width, g.height
    (4, 3)
    >>> g.cell_to_world((0, 2))
    (0.25, 0.25)
    """

    __slots__ = ("_blocked", "_cost", "resolution_m", "origin_m", "name", "__dict__")

    def __init__(
        self,
        blocked: np.ndarray,
        resolution_m: float = 1.0,
        origin_m: tuple[float, float] = (0.0, 0.0),
        name: str = "",
        cost: np.ndarray | None = None,
    ) -> None:
        try:
            arr = np.asarray(blocked)
        except (TypeError, ValueError, OverflowError):  # a ragged list of rows
            raise InvalidMap(f"blocked must be a 2-D array, got {show(blocked, 60)}", field="blocked") from None
        if arr.ndim != 2:
            raise InvalidMap(f"blocked must be a 2-D array, got shape {arr.shape}", field="blocked")
        if arr.shape[0] < 1 or arr.shape[1] < 1:
            raise InvalidMap(f"blocked must have at least one cell, got shape {arr.shape}", field="blocked")
        check_cells(arr.shape[0], arr.shape[1], "map")  # before the copies below are allocated
        if arr.dtype != bool:
            if not np.issubdtype(arr.dtype, np.number) or np.issubdtype(arr.dtype, np.complexfloating):
                raise InvalidMap(f"blocked must be boolean or real numbers, got dtype {arr.dtype}", field="blocked")
            if np.issubdtype(arr.dtype, np.floating) and np.isnan(arr).any():
                # NaN != 0 would block the cell: say so rather than guess what an unknown value means
                raise InvalidMap(
                    f"blocked has {int(np.isnan(arr).sum())} NaN values; mark each cell 0 (free) or 1", field="blocked"
                )
            arr = arr != 0
        arr = np.ascontiguousarray(arr, dtype=bool).copy()
        arr.setflags(write=False)
        res = check_resolution(resolution_m)
        try:
            parts = ordered_items(origin_m, 3)  # once: a generator is read a single time
            if parts is None or any(isinstance(v, (bool, np.bool_, str, bytes)) for v in parts):
                raise TypeError
            ox, oy = (float(v) for v in parts)
        except (TypeError, ValueError, OverflowError):  # OverflowError: an int too large for a float
            raise InvalidMap(
                f"origin_m must be a pair of numbers, got {show(origin_m, 60)}", field="origin_m"
            ) from None
        if not (abs(ox) <= MAX_ORIGIN_M and abs(oy) <= MAX_ORIGIN_M):  # NaN fails too
            raise InvalidMap(
                f"origin_m must be within {MAX_ORIGIN_M:g} m of (0, 0), got {show(origin_m, 60)}", field="origin_m"
            )
        self._blocked = arr
        self._cost = _check_cost(cost, arr)
        self.resolution_m = res
        self.origin_m = (ox, oy)
        self.name = str(name)

    # ----------------------------------------------------------------- basic facts
    @property
    def blocked(self) -> np.ndarray:
        """Read-only boolean array ``[row, col]``, True where blocked."""
        return self._blocked

    @property
    def cost(self) -> np.ndarray | None:
        """Read-only float64 cost multipliers ``[row, col]`` (>= 1, 1 on blocked cells), or None
        for a uniform map (every multiplier 1)."""
        return self._cost

    @property
    def has_cost(self) -> bool:
        """True when the map carries a non-uniform cost layer."""
        return self._cost is not None

    @property
    def free(self) -> np.ndarray:
        """Boolean array ``[row, col]``, True where free."""
        return ~self._blocked

    @property
    def shape(self) -> tuple[int, int]:
        """``(height, width)`` in cells."""
        return self._blocked.shape  # type: ignore[return-value]

    @property
    def width(self) -> int:
        return int(self._blocked.shape[1])

    @property
    def height(self) -> int:
        return int(self._blocked.shape[0])

    @property
    def size_m(self) -> tuple[float, float]:
        """``(width, height)`` in metres."""
        return (self.width * self.resolution_m, self.height * self.resolution_m)

    def __repr__(self) -> str:
        label = f" {self.name!r}" if self.name else ""
        return (
            f"<GridMap{label} {self.width}x{self.height} cells, {self.resolution_m:g} m/cell, "
            f"{self.blocked.mean():.1%} blocked>"
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, GridMap):
            return NotImplemented
        return (
            self.shape == other.shape
            and self.resolution_m == other.resolution_m
            and self.origin_m == other.origin_m
            and bool(np.array_equal(self._blocked, other._blocked))
            and (self._cost is None) == (other._cost is None)
            and (self._cost is None or bool(np.array_equal(self._cost, other._cost)))
        )

    __hash__ = None  # type: ignore[assignment]

    # ----------------------------------------------------------------- cells and world
    def in_bounds(self, cell: Cell) -> bool:
        """True if ``cell`` (a pair of integers ``(x, y)``) is on the map.

        Raises :class:`~petropath.errors.InvalidQuery` when it is not a pair of integers
        (:func:`cell_pair`: bools, fractional floats, strings, dicts refused)."""
        x, y = cell_pair(cell)
        return 0 <= x < self.width and 0 <= y < self.height

    def is_free(self, cell: Cell) -> bool:
        """True if ``cell`` is on the map and not blocked; InvalidQuery as :meth:`in_bounds`."""
        x, y = cell_pair(cell)
        return 0 <= x < self.width and 0 <= y < self.height and not self._blocked[y, x]

    def check_path(self, path: Any, what: str = "path") -> np.ndarray:
        """A path given by a caller as an (N, 2) float array of cells ``(x, y)`` on this map
        (:func:`check_path_points`: InvalidParameter naming ``what`` for anything else, booleans
        and strings included, or a vertex off the map). An empty path is a (0, 2) array.
        """
        return check_path_points(path, what, self.shape)

    def check_cell(self, cell: Iterable[int], what: str = "cell", error: type = InvalidQuery) -> Cell:
        """Validate a query cell and return it as a tuple of ints.

        Raises ``error`` (an :class:`~petropath.errors.InvalidQuery` subclass) naming ``what``
        when the cell is not two integers, is off the map, or is blocked.
        """
        if type(cell) is tuple and len(cell) == 2 and type(cell[0]) is int and type(cell[1]) is int:
            x, y = cell  # the common case, checked without building lists
            if 0 <= x < self.width and 0 <= y < self.height and not self._blocked[y, x]:
                return cell
        x, y = cell_in(cell, self.shape, what, error)
        if self._blocked[y, x]:
            raise error(f"{what} ({x}, {y}) is inside an obstacle", field=what)
        return (x, y)

    def cell_to_world(self, cell: Cell) -> tuple[float, float]:
        """World position (metres, y up) of a cell's centre (on the map or not); InvalidQuery
        when ``cell`` is not a pair of integers (:func:`cell_pair`)."""
        x, y = cell_pair(cell)
        r = self.resolution_m
        return (self.origin_m[0] + (x + 0.5) * r, self.origin_m[1] + (self.height - y - 0.5) * r)

    def cells_to_world(self, cells: np.ndarray) -> np.ndarray:
        """Vectorised :meth:`cell_to_world` for an ``(N, 2)`` array of ``(x, y)`` (or one pair);
        floats allowed. Raises :class:`~petropath.errors.InvalidQuery` (field ``cells``) when it
        is not finite real numbers in two columns."""
        c = _points(cells, "cells", InvalidQuery)
        r = self.resolution_m
        out = np.empty_like(c)
        out[:, 0] = self.origin_m[0] + (c[:, 0] + 0.5) * r
        out[:, 1] = self.origin_m[1] + (self.height - c[:, 1] - 0.5) * r
        return out

    def world_to_cells(self, points_m: np.ndarray) -> np.ndarray:
        """The inverse of :meth:`cells_to_world`: ``(N, 2)`` world points (metres) as fractional
        cell coordinates ``(x, y)`` (cell centres at integers). Raises
        :class:`~petropath.errors.InvalidParameter` (field ``points_m``) when they are not finite
        real numbers in two columns."""
        w = _points(points_m, "points_m", InvalidParameter)
        r = self.resolution_m
        out = np.empty_like(w)
        out[:, 0] = (w[:, 0] - self.origin_m[0]) / r - 0.5
        out[:, 1] = self.height - (w[:, 1] - self.origin_m[1]) / r - 0.5
        return out

    def world_to_cell(self, point_m: tuple[float, float]) -> Cell:
        """The cell containing a world point (metres). May be off the map; check with in_bounds.

        Raises :class:`~petropath.errors.InvalidParameter` (field ``point_m``) when the point is
        not two finite real numbers."""
        try:
            parts = ordered_items(point_m, 3)  # a pandas row or any iterable of two
            if parts is None or len(parts) != 2:
                raise TypeError
            px, py = parts
            if isinstance(px, (bool, np.bool_)) or isinstance(py, (bool, np.bool_)):
                raise TypeError
            px, py = float(px), float(py)
        except (TypeError, ValueError, OverflowError):
            raise InvalidParameter(
                f"point_m must be a pair of numbers (x, y) in metres, got {show(point_m, 60)}", field="point_m"
            ) from None
        if not (math.isfinite(px) and math.isfinite(py)):
            raise InvalidParameter(f"point_m must be finite numbers, got {show(point_m, 60)}", field="point_m")
        r = self.resolution_m
        x = math.floor((px - self.origin_m[0]) / r)
        y = self.height - 1 - math.floor((py - self.origin_m[1]) / r)
        return (x, y)

    # ----------------------------------------------------------------- derived maps
    @cached_property
    def clearance_cells(self) -> np.ndarray:
        """Euclidean distance, in cells, from each cell centre to the nearest blocked cell centre.

        Cells outside the map count as blocked, so the border is an obstacle. Blocked cells are 0.
        Computed once with scipy's exact EDT and cached (read-only).
        """
        padded = np.pad(~self._blocked, 1, constant_values=False)
        dist = ndimage.distance_transform_edt(padded)[1:-1, 1:-1]
        dist.setflags(write=False)
        return dist

    @cached_property
    def padded_blocked(self) -> np.ndarray:
        """uint8 ``(H + 2, W + 2)``: the map inside one ring of blocked cells (for compiled kernels)."""
        out = np.pad(self._blocked, 1, constant_values=True).astype(np.uint8)
        out.setflags(write=False)
        return out

    @cached_property
    def padded_cost(self) -> np.ndarray:
        """float64 ``(H + 2, W + 2)``: :attr:`cost` inside a ring of ones (all ones without a cost
        layer), for compiled kernels."""
        out = np.ones((self.height + 2, self.width + 2))
        if self._cost is not None:
            out[1:-1, 1:-1] = self._cost
        out.setflags(write=False)
        return out

    def derived(self, key: str, build: Callable[[GridMap], Any]) -> Any:
        """Per-map data derived from this map, built once by ``build(self)`` and kept on it.

        For preprocessing that planners reuse across queries (e.g. a visibility graph). The map
        is immutable, so the stored value never goes stale; ``key`` names the kind of data and
        its build options. The value is shared: treat it as read-only.
        """
        store = self.__dict__.setdefault("_derived", {})
        if key not in store:
            store[key] = build(self)
        return store[key]

    @property
    def clearance_m(self) -> np.ndarray:
        """:attr:`clearance_cells` in metres."""
        return self.clearance_cells * self.resolution_m

    def inflate(self, radius_m: float, *, border_is_obstacle: bool = False) -> GridMap:
        """A new map with every cell within ``radius_m`` of an obstacle blocked.

        ``radius_m`` is usually the robot's radius plus a safety distance. A cell is blocked when
        the Euclidean distance between its centre and a blocked cell's centre is at most
        ``radius_m`` (exact EDT, no loops over cells). With ``border_is_obstacle`` the map's edge
        also inflates inwards.

        Raises :class:`~petropath.errors.InvalidParameter` for a radius that is not a number in
        ``[0, 1e12]`` or a ``border_is_obstacle`` that is not a bool.
        """
        radius = check_number("radius_m", radius_m, lo=0, hi=1e12)
        border_is_obstacle = check_flag("border_is_obstacle", border_is_obstacle)
        radius_cells = radius / self.resolution_m
        if radius_cells <= 0 or (not self._blocked.any() and not border_is_obstacle):
            return self
        # the map is immutable, so each inflation is computed once and kept with it (a robot's
        # planning map is asked for on every query)
        cache = self.__dict__.setdefault("_inflated", {})
        key = (radius_cells, border_is_obstacle)
        if key not in cache:
            cache[key] = self._inflate(radius_cells, border_is_obstacle)
        return cache[key]

    def _inflate(self, radius_cells: float, border_is_obstacle: bool) -> GridMap:
        if not border_is_obstacle and radius_cells < _DILATE_BELOW_CELLS:
            # the same cells, several times faster for the usual robot radii: a dilation by the
            # disc of integer offsets within the radius (a blocked centre within the radius of a
            # cell's centre is exactly such an offset away)
            k = int(np.floor(radius_cells + 1e-9))
            yy, xx = np.mgrid[-k : k + 1, -k : k + 1]
            disc = xx * xx + yy * yy <= (radius_cells + 1e-9) ** 2
            return self.with_blocked(ndimage.binary_dilation(self._blocked, structure=disc))
        dist = self.clearance_cells if border_is_obstacle else ndimage.distance_transform_edt(~self._blocked)
        return self.with_blocked(dist <= radius_cells + 1e-9)

    def with_blocked(self, blocked: np.ndarray, name: str | None = None) -> GridMap:
        """A map with the same geometry and cost layer and a new obstacle array."""
        return GridMap(blocked, self.resolution_m, self.origin_m, self.name if name is None else name, cost=self._cost)

    def with_cost(self, cost: np.ndarray | None) -> GridMap:
        """A map with the same obstacles and geometry and a new cost layer (None: uniform);
        InvalidMap (field ``cost``) as :func:`check_cost_layer`."""
        return GridMap(self._blocked, self.resolution_m, self.origin_m, self.name, cost=cost)

    def add_obstacles(self, cells_mask: np.ndarray) -> GridMap:
        """A map with ``cells_mask`` (same shape, bool) blocked as well; InvalidMap (field
        ``cells_mask``) when it is not an array of the map's shape."""
        try:
            mask = np.asarray(cells_mask, dtype=bool)
        except (TypeError, ValueError):  # a ragged list
            raise InvalidMap(
                f"cells_mask must be a boolean array of shape {self.shape}, got {show(cells_mask, 60)}",
                field="cells_mask",
            ) from None
        if mask.shape != self.shape:
            raise InvalidMap(f"mask shape {mask.shape} does not match the map's {self.shape}", field="cells_mask")
        return self.with_blocked(self._blocked | mask)
