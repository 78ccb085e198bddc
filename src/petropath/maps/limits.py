"""Size limits checked before a map is allocated: a header that claims a billion rows is refused
before anything is read or allocated.

The limit on map cells is :data:`DEFAULT_MAX_CELLS` (2**28 = 268,435,456 cells, a 16384 x 16384
grid: 256 MiB as a boolean array, 2 GiB as a float64 cost layer). Set the environment variable
``PETROPATH_MAX_CELLS`` to a positive integer to change it for a process (it is read at every
check, so tests and services may set it at run time), or pass ``limit=`` to :func:`check_cells`.

Every check raises :class:`~petropath.errors.InvalidMap` (or the subclass the caller names, such
as :class:`~petropath.errors.MapFormatError` for files) with one line naming the size and the limit.
"""

from __future__ import annotations

import os

from petropath.errors import InvalidMap, InvalidParameter, PlanningError

__all__ = [
    "DEFAULT_MAX_CELLS", "ENV_MAX_CELLS", "max_cells", "check_cells", "MAX_TEXT_BYTES", "MAX_YAML_BYTES",
    "RESOLUTION_RANGE_M", "MAX_ORIGIN_M", "check_resolution",
]  # fmt: skip

#: the cell sizes a map may have, metres: work that scales with the robot's size in cells (its
#: clearance searches, Hybrid A* primitives sampled every 0.2 cells) grows with 1 / resolution^2,
#: and 1e-9 m cells made a simulation step run for minutes; 1e300 m cells overflowed the geometry
RESOLUTION_RANGE_M = (1e-3, 1e3)
#: the largest distance of a map's origin from (0, 0), metres (a plant is not 1e9 m from its datum)
MAX_ORIGIN_M = 1e9

#: default largest number of cells of any map (16384 x 16384)
DEFAULT_MAX_CELLS = 2**28
#: environment variable that overrides :data:`DEFAULT_MAX_CELLS`
ENV_MAX_CELLS = "PETROPATH_MAX_CELLS"
#: largest Moving AI scenario file read, bytes (the largest benchmark sets are a few MB)
MAX_TEXT_BYTES = 64 * 2**20
#: largest ROS map YAML read, bytes (real ones are a few hundred bytes; deeply nested YAML is slow to refuse)
MAX_YAML_BYTES = 64 * 2**10


def check_resolution(value: float, error: type[PlanningError] = InvalidMap, where: str = "") -> float:
    """``value`` as a float if it is a cell size in :data:`RESOLUTION_RANGE_M`, else ``error``
    naming the range (``where``: a prefix such as a file name)."""
    lo, hi = RESOLUTION_RANGE_M
    try:
        res = float(value)
    except (TypeError, ValueError, OverflowError):
        raise error(f"{where}resolution_m must be a number, got {value!r}", field="resolution_m") from None
    if isinstance(value, bool) or not (lo <= res <= hi):  # NaN fails too
        raise error(
            f"{where}resolution_m must be a number of metres in [{lo:g}, {hi:g}], got {value!r}", field="resolution_m"
        )
    return res


def max_cells() -> int:
    """The current limit on map cells: ``PETROPATH_MAX_CELLS`` if set, else :data:`DEFAULT_MAX_CELLS`.

    Raises
    ------
    InvalidParameter
        When the environment variable is set but is not a positive integer.
    """
    text = os.environ.get(ENV_MAX_CELLS)
    if text is None or not text.strip():
        return DEFAULT_MAX_CELLS
    try:
        value = int(text.strip())
    except ValueError:
        raise InvalidParameter(f"{ENV_MAX_CELLS} must be a positive integer, got {text!r}") from None
    if value < 1:
        raise InvalidParameter(f"{ENV_MAX_CELLS} must be a positive integer, got {text!r}")
    return value


def check_cells(
    height: int, width: int, what: str = "map", *, limit: int | None = None, error: type[InvalidMap] = InvalidMap
) -> int:
    """Refuse a ``height`` x ``width`` map above the cell limit; return the number of cells.

    Python integers do not overflow, so a header claiming 10**12 x 10**12 cells is measured exactly.

    Parameters
    ----------
    height, width : int
        Rows and columns the map would have.
    what : str
        What is being checked, for the message (a file name, "plant map").
    limit : int, optional
        Overrides :func:`max_cells`.
    error : type
        The exception class raised (an :class:`~petropath.errors.InvalidMap` subclass).
    """
    cap = max_cells() if limit is None else int(limit)
    cells = int(height) * int(width)
    if cells > cap:
        # a 600-digit count is not a message
        size = f"{int(height)} x {int(width)} = {cells} cells" if cells < 10**30 else f"10^{len(str(cells)) - 1}+ cells"
        raise error(f"{what}: {size} exceeds the limit of {cap} cells (set {ENV_MAX_CELLS} to change it)")
    return cells
