"""A cheap proof that a goal cannot be reached: its free region is small and holds no start.

Every grid planner moves within the 4-connected region of free cells around its start (a
diagonal move needs both side cells free, a longer move or an any-angle segment crosses only
side-sharing cells), so when a breadth-first flood from the goal runs out of cells before it
meets the start, no planner can find a path. On a large map an unreachable goal inside a walled
enclosure otherwise costs a search of everything the start can reach (96 s and 4.7 GB for a
heading-model query on a 6000 x 6000 map with no time limit, found by QA). The flood is bounded
(:data:`FLOOD_CELLS`) and uses the search's scratch ``mark`` (bit 2), clearing what it marked.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["FLOOD_CELLS", "goal_enclosed"]

#: most cells the flood from the goal visits before it gives up (proves nothing)
FLOOD_CELLS = 4096


@njit(cache=True, nogil=True)
def goal_enclosed(mark, wp, start, goal, budget):  # pragma: no cover - compiled
    """Flood the 4-connected free cells (``mark & 1`` clear) from padded cell ``goal``.

    Returns the size of the goal's region when the flood ran out of cells without meeting
    ``start`` (a proof that it is unreachable), else -1 (it met the start, or visited ``budget``
    cells first). ``mark`` is left as it came."""
    queue = np.empty(budget + 4, dtype=np.int32)
    queue[0] = goal
    mark[goal] |= 2
    head, tail = 0, 1
    found = False
    while head < tail and not found and tail < budget:
        c = queue[head]
        head += 1
        for n in (c + 1, c - 1, c + wp, c - wp):
            if mark[n] & 3:  # blocked (the padded ring too) or seen
                continue
            if n == start:
                found = True
                break
            mark[n] |= 2
            queue[tail] = n
            tail += 1
    exhausted = head >= tail and not found
    for i in range(tail):
        mark[queue[i]] &= 1
    return tail if exhausted else -1
