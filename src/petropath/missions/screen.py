"""Refuse what no schedule can serve, before any solver runs, with a reason naming the request.

Each test is a relaxation (one request alone, one robot driving straight to it), so a refusal is
a proof of infeasibility, never a heuristic guess.
"""

from __future__ import annotations

import math

from petropath.missions.problem import Problem
from petropath.missions.schedule import TOL

__all__ = ["screen"]


def screen(p: Problem) -> str | None:
    """The first reason why ``p`` is infeasible on its own terms, or None if none is found."""
    for k, chain in enumerate(p.requests):
        name = p.request_names[k]
        load = float(p.demand[chain[0]])
        if load > p.capacity + TOL:
            return f"{name}: load {load:g} is heavier than the carrier capacity {p.capacity:g}"
        t, here = 0.0, p.start
        for i in chain:
            leg = float(p.travel[here, p.loc[i]])
            if math.isinf(leg):
                return f"{name}: {p.node_labels[i]} cannot be reached on the map"
            t = max(t + leg, float(p.ready[i]))
            if t > p.due[i] + TOL:
                return (
                    f"{name}: even driving straight there, {p.node_labels[i]} starts at {t:.1f} s at the "
                    f"earliest, after its deadline {p.due[i]:.1f} s"
                )
            t += float(p.service[i])
            here = int(p.loc[i])
        back = float(p.travel[here, p.end])
        if math.isinf(back):
            return f"{name}: the end depot cannot be reached from {p.node_labels[chain[-1]]}"
        if t + back > p.horizon + TOL:
            return (
                f"{name}: even served alone, the robot is back at {t + back:.1f} s, "
                f"after the shift ends at {p.horizon:.1f} s"
            )
    return None
