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
at most ``k / 504``; :func:`cost_to_costmap` picks ``k`` = the largest multiplier - 1 so that no
multiplier is clipped.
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
]

FREE = 0
MAX_FREE = 252
INSCRIBED = 253
LETHAL = 254
UNKNOWN = 255
DEFAULT_COST_TRAVEL_MULTIPLIER = 2.0


def _check_k(k: float) -> float:
    return check_number("cost_travel_multiplier", k, lo=0, hi=1e6)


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
    table = 1.0 + k * np.minimum(np.arange(256), MAX_FREE) / MAX_FREE
    table[UNKNOWN] = 1.0 + k
    blocked_table = np.zeros(256, bool)
    blocked_table[INSCRIBED : LETHAL + 1] = True
    blocked_table[UNKNOWN] = unknown_is_blocked
    blocked = blocked_table[v]
    cost = table[v]
    cost[blocked] = 1.0
    return blocked, cost


def travel_multiplier_for(cost: np.ndarray | None) -> float:
    """The ``k`` :func:`cost_to_costmap` uses: the largest multiplier - 1, at least the default."""
    if cost is None:
        return DEFAULT_COST_TRAVEL_MULTIPLIER
    return max(DEFAULT_COST_TRAVEL_MULTIPLIER, float(np.max(cost)) - 1.0)


def cost_to_costmap(
    blocked: np.ndarray, cost: np.ndarray | None, cost_travel_multiplier: float | None = None
) -> tuple[np.ndarray, float]:
    """ROS costmap bytes for a map: blocked cells 254, free cells ``round(252 (m - 1) / k)``.

    Returns the uint8 array and the ``k`` used (:func:`travel_multiplier_for` unless given;
    multipliers above ``1 + k`` are clipped to 252).
    """
    k = travel_multiplier_for(cost) if cost_travel_multiplier is None else _check_k(cost_travel_multiplier)
    out = np.zeros(np.shape(blocked), np.uint8)
    if cost is not None and k > 0:
        out[:] = np.clip(np.rint((np.asarray(cost) - 1.0) * (MAX_FREE / k)), 0, MAX_FREE).astype(np.uint8)
    out[np.asarray(blocked, bool)] = LETHAL
    return out, k
