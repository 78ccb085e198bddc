"""Refuse what no schedule can serve, before any solver runs, with a reason naming the request.

Each test is a relaxation (one request alone, one robot driving to it by the fastest way between
locations), so a refusal is a proof of infeasibility, never a heuristic guess. The fastest way is
the shortest-path closure of the travel matrix, not its direct leg: a matrix built on a map need
not obey the triangle inequality (on a cost layer a leg follows the cheapest path, not the
fastest), and the direct leg refused a mission that a schedule through another stop served.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from petropath.missions.problem import Problem
from petropath.missions.schedule import TOL

__all__ = ["screen"]


def screen(p: Problem) -> str | None:
    """The first reason why ``p`` is infeasible on its own terms, or None if none is found."""
    fastest = _closure(p.travel)
    for k, chain in enumerate(p.requests):
        name = p.request_names[k]
        # the heaviest the chain alone makes the carrier (its loads may rise after the first stop)
        load = max(itertools.accumulate(float(p.demand[i]) for i in chain))
        if load > p.capacity + TOL:
            return f"{name}: load {load:g} is heavier than the carrier capacity {p.capacity:g}"
        t, here = 0.0, p.start
        for i in chain:
            leg = float(fastest[here, p.loc[i]])
            if math.isinf(leg):
                return f"{name}: {p.node_labels[i]} cannot be reached on the map"
            t = max(t + leg, float(p.ready[i]))
            if t > p.due[i] + TOL:
                # a deadline at the shift's end is the shift's (a mission caps every deadline by it)
                why = "the shift ends" if p.due[i] >= p.horizon - TOL else "its deadline"
                return (
                    f"{name}: even driving the fastest way there, {p.node_labels[i]} starts at {t:.1f} s at the "
                    f"earliest, after {why} at {p.due[i]:.1f} s"
                )
            t += float(p.service[i])
            here = int(p.loc[i])
        back = float(fastest[here, p.end])
        if math.isinf(back):
            return f"{name}: the end depot cannot be reached from {p.node_labels[chain[-1]]}"
        if t + back > p.horizon + TOL:
            return (
                f"{name}: even served alone, the robot is back at {t + back:.1f} s, "
                f"after the shift ends at {p.horizon:.1f} s"
            )
    return None


def _closure(travel: np.ndarray) -> np.ndarray:
    """Shortest travel times between locations through any others (Floyd-Warshall, one numpy
    pass per location: about 10^8 operations for 500 locations)."""
    d = np.array(travel, dtype=float)
    for k in range(d.shape[0]):
        np.minimum(d, d[:, k : k + 1] + d[k : k + 1, :], out=d)
    return d
