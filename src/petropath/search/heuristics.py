"""Heuristic distances to the goal, by name.

All are in cells. With unit straight moves and sqrt(2) diagonals (8-connected, no corner cutting):

* ``octile``  max + (sqrt2 - 1) min: exact in free space, admissible and consistent. Default.
* ``euclidean`` (paper eq. 4 and 7): admissible, weaker than octile.
* ``chebyshev`` (eq. 3): max(|dx|, |dy|); admissible, weaker still.
* ``manhattan`` (eq. 2): |dx| + |dy|; exact for 4-connected moves, *not* admissible for
  8-connected ones (it can overestimate a diagonal by up to 41 %, as the paper notes).
* ``direction_guided`` (paper eq. 19): the paper prints sqrt(sum (x - goal)^3), which takes the
  root of a negative number whenever the goal lies at larger x or y. We use absolute values,
  sqrt(|dx|^3 + |dy|^3). It grows like d^1.5, so far from the goal it dominates g and the search
  turns greedy: fast, but *not admissible*, so the path may be longer than optimal.
* ``grid_distance``: the exact cheapest cost to the goal on the plain grid (same connectivity
  and cost layer, no turn limit), from one reverse octile A* run from the goal that stops when
  it reaches the start (:func:`petropath.search.field.reverse_table`); cells it did not close
  get the bound max(octile to the goal, C - octile to the start), C the start's cost. It
  ignores headings, so it is admissible and consistent for every heading-aware and stepped
  search, and far tighter than octile around obstacles; its reverse search costs about one
  plain A*. The default for heading-aware searches.
* ``zero``: Dijkstra.

On a map with a cost layer (multipliers >= 1) every move costs at least its length, so every
heuristic above that is admissible (consistent) on the uniform grid stays so.

Every heuristic is multiplied by the planner's ``heuristic_weight`` w; for an admissible
heuristic and w >= 1 the returned cost is at most w times the optimum (weighted A*).
"""

from __future__ import annotations

from petropath.errors import InvalidParameter

__all__ = ["HEURISTICS", "ADMISSIBLE_8", "ADMISSIBLE_4", "heuristic_id"]

# the kernel's heuristic ids
H_ZERO, H_MANHATTAN, H_CHEBYSHEV, H_EUCLIDEAN, H_OCTILE, H_DIRECTION_GUIDED, H_TABLE = 0, 1, 2, 3, 4, 5, 6

HEURISTICS: dict[str, int] = {
    "zero": H_ZERO,
    "manhattan": H_MANHATTAN,
    "chebyshev": H_CHEBYSHEV,
    "euclidean": H_EUCLIDEAN,
    "octile": H_OCTILE,
    "direction_guided": H_DIRECTION_GUIDED,
    "grid_distance": H_TABLE,
}

#: heuristics that never overestimate with 8-connected (or any-angle) moves
ADMISSIBLE_8 = frozenset({"zero", "chebyshev", "euclidean", "octile", "grid_distance"})
#: heuristics that never overestimate with 4-connected moves
ADMISSIBLE_4 = frozenset({"zero", "chebyshev", "euclidean", "octile", "manhattan", "grid_distance"})


def heuristic_id(name: str) -> int:
    """The kernel's id for a heuristic name; raises InvalidParameter naming the choices."""
    try:
        return HEURISTICS[name]
    except (KeyError, TypeError):
        raise InvalidParameter(f"unknown heuristic {name!r}; choose one of {', '.join(sorted(HEURISTICS))}") from None
