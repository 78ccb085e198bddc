"""The mapping between ROS costmap values (0..255) and petropath's cost multipliers (>= 1).

ROS costmaps (``costmap_2d``, Nav2) store one byte per cell:

======== ================================= ==========================================
value    ROS meaning                       petropath
======== ================================= ==========================================
0        FREE_SPACE                        free, multiplier 1
1..252   increasing cost (inflation, zones) free, multiplier ``1 + k * value / 252``
253      INSCRIBED_INFLATED_OBSTACLE       blocked (the robot's body would touch an obstacle)
254      LETHAL_OBSTACLE                   blocked
255      NO_INFORMATION                    blocked (``unknown_is_blocked=False``: free, multiplier ``1 + k``)
======== ================================= ==========================================

``k`` is the *cost travel multiplier* (default :data:`DEFAULT_COST_TRAVEL_MULTIPLIER` = 2, so
the costliest free cell is driven at a third of full speed). A multiplier is proportional to
travel time (see :class:`~petropath.maps.grid.GridMap`), so a ROS cost of 126 with k = 2 means
"twice as slow as open floor". Writing quantises multipliers to the 253 free levels: the error is
at most ``k / 504``. :func:`travel_multiplier_for` picks ``k`` >= the largest multiplier - 1 so
that no multiplier is clipped, and among such ``k`` one whose levels hold every multiplier exactly
when there is one of the form ``1008 / n`` (so multipliers in steps of 0.25 up to 64, as the
plant generator's caution zones, and whole multipliers up to 253 read back identically).
:func:`quantisation_change` says what a written layer loses.
"""

from __future__ import annotations

import numpy as np

from petropath._validate import check_number

__all__ = [
    "FREE",
    "MAX_FREE",
    "INSCRIBED",
    "LETHAL",
    "UNKNOWN",
    "DEFAULT_COST_TRAVEL_MULTIPLIER",
    "costmap_to_cost",
    "cost_to_costmap",
    "travel_multiplier_for",
    "quantisation_change",
]

FREE = 0
MAX_FREE = 252
INSCRIBED = 253
LETHAL = 254
UNKNOWN = 255
DEFAULT_COST_TRAVEL_MULTIPLIER = 2.0


def _check_k(k: float) -> float:
    return check_number("cost_travel_multiplier", k, lo=0, hi=1e6)


def _multiplier_table(k: float) -> np.ndarray:
    """The multiplier every byte value reads as (255, unknown, as ``1 + k`` when it is free)."""
    table = 1.0 + k * np.minimum(np.arange(256), MAX_FREE) / MAX_FREE
    table[UNKNOWN] = 1.0 + k
    return table


def _free_levels(cost: np.ndarray, k: float) -> np.ndarray:
    """The free byte values (0..252) multipliers are written as, clipped above ``1 + k``."""
    if k <= 0:
        return np.zeros(np.shape(cost), np.uint8)
    return np.clip(np.rint((np.asarray(cost) - 1.0) * (MAX_FREE / k)), 0, MAX_FREE).astype(np.uint8)


def costmap_to_cost(
    values: np.ndarray,
    cost_travel_multiplier: float = DEFAULT_COST_TRAVEL_MULTIPLIER,
    *,
    unknown_is_blocked: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """``(blocked, cost)`` from a uint8 array of ROS costmap values (see the module table)."""
    k = _check_k(cost_travel_multiplier)
    v = np.asarray(values, dtype=np.uint8)
    # one multiplier per byte value, so a 2**28-cell map costs one lookup, not float arithmetic per cell
    table = _multiplier_table(k)
    blocked_table = np.zeros(256, bool)
    blocked_table[INSCRIBED : LETHAL + 1] = True
    blocked_table[UNKNOWN] = unknown_is_blocked
    blocked = blocked_table[v]
    cost = table[v]
    cost[blocked] = 1.0
    return blocked, cost


#: the ``k`` :func:`travel_multiplier_for` tries are ``EXACT_K_NUMERATOR / n`` (63 / t holds 0.25 steps)
EXACT_K_NUMERATOR = 4 * MAX_FREE


def travel_multiplier_for(cost: np.ndarray | None) -> float:
    """The ``k`` :func:`cost_to_costmap` uses.

    ``k0`` = the largest multiplier - 1, at least the default (so nothing is clipped); then the
    smallest ``1008 / n`` >= ``k0`` whose 253 levels hold every multiplier exactly (read back
    bit for bit), if there is one (multipliers in steps of 0.25 up to 64 have ``k = 63 / t``,
    whole multipliers up to 253 ``k = 252 / t``); else ``k0``.
    """
    if cost is None:
        return DEFAULT_COST_TRAVEL_MULTIPLIER
    k0 = max(DEFAULT_COST_TRAVEL_MULTIPLIER, float(np.max(cost)) - 1.0)
    distinct = np.unique(cost)
    if distinct.size > MAX_FREE + 1 or _largest_change(distinct, k0)[0] == 0.0:
        return k0  # more values than levels cannot be exact; or k0 already is
    for n in range(int(EXACT_K_NUMERATOR // k0), 0, -1):
        k = EXACT_K_NUMERATOR / n
        if k >= k0 and _largest_change(distinct, k)[0] == 0.0:
            return k
    return k0


def _largest_change(cost: np.ndarray, k: float) -> tuple[float, int]:
    """The largest ``|read back - written|`` of free multipliers ``cost`` written with ``k``, and
    the flat index of a cell where it happens."""
    back = _multiplier_table(k)[_free_levels(cost, k)]
    change = np.abs(back - np.asarray(cost, dtype=np.float64)).ravel()
    i = int(np.argmax(change)) if change.size else 0
    return (float(change[i]) if change.size else 0.0), i


def quantisation_change(
    blocked: np.ndarray, cost: np.ndarray | None, k: float
) -> tuple[tuple[int, int], float, float] | None:
    """Where a cost layer written with ``k`` (:func:`cost_to_costmap`) does not read back
    identically (:func:`costmap_to_cost` with the same ``k``): ``((x, y), written, read back)``
    at the free cell whose multiplier changes most, or None when every free cell reads back
    bit for bit."""
    if cost is None:
        return None
    free = ~np.asarray(blocked, bool)
    change, i = _largest_change(np.asarray(cost)[free], k)
    if change == 0.0:
        return None
    r, c = np.argwhere(free)[i]
    written = float(cost[r, c])
    return (int(c), int(r)), written, float(_multiplier_table(k)[_free_levels(written, k)])


def cost_to_costmap(
    blocked: np.ndarray, cost: np.ndarray | None, cost_travel_multiplier: float | None = None
) -> tuple[np.ndarray, float]:
    """ROS costmap bytes for a map: blocked cells 254, free cells ``round(252 (m - 1) / k)``.

    Returns the uint8 array and the ``k`` used (:func:`travel_multiplier_for` unless given;
    multipliers above ``1 + k`` are clipped to 252).
    """
    k = travel_multiplier_for(cost) if cost_travel_multiplier is None else _check_k(cost_travel_multiplier)
    out = np.zeros(np.shape(blocked), np.uint8)
    if cost is not None:
        out[:] = _free_levels(cost, k)
    out[np.asarray(blocked, bool)] = LETHAL
    return out, k
