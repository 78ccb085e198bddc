"""Exact solver for small problems: dynamic programming over precedence-closed states.

A state is how far each request's chain has progressed (a vector ``prog``, ``0 <= prog[r] <=
len(chain_r)``: only precedence-closed sets of served nodes exist) together with the node the
current vehicle stands at, or ``-1`` between vehicles. Vehicles are used one after another
(identical vehicles, so their order does not matter): a vehicle may only return to the depot
with nothing on board, and the next one then leaves the depot at time 0.

Each state keeps the Pareto set of labels ``(vehicles used, departure time, cost)``: a label
dominates another when it is no worse in all three, because waiting is allowed (an earlier
departure can always imitate a later one) and the remaining problem only depends on the
state. Every transition serves one more node, so states are processed layer by layer by the
number of nodes served; the best label of the full state with no vehicle active is optimal for
:meth:`Problem.objective`, and an unreachable full state proves the problem infeasible.
"""

from __future__ import annotations

import math
import time

from petropath._validate import check_type
from petropath.errors import InvalidMission
from petropath.missions.problem import Problem
from petropath.missions.schedule import TOL, Schedule
from petropath.planners.result import Status

__all__ = ["solve_exact", "exact_state_bound", "EXACT_STATE_LIMIT"]

EXACT_STATE_LIMIT = 60_000  # states (progress vectors x positions) the DP handles in about a second
_EPS = 1e-9


def exact_state_bound(problem: Problem) -> int:
    """Upper bound on the DP's states: ``prod(len(chain) + 1) * (nodes + 1)``."""
    n = problem.n_nodes + 1
    for chain in problem.requests:
        n *= len(chain) + 1
        if n > 10**12:
            break
    return n


def _insert(front: list, label: tuple) -> bool:
    """Add ``label`` (k, t, cost, ...) to a Pareto ``front`` unless dominated; drop what it dominates."""
    k, t, c = label[0], label[1], label[2]
    for o in front:
        if o[0] <= k and o[1] <= t + _EPS and o[2] <= c + _EPS:
            return False
    front[:] = [o for o in front if not (k <= o[0] and t <= o[1] + _EPS and c <= o[2] + _EPS)]
    front.append(label)
    return True


def solve_exact(problem: Problem, *, max_labels: int = 2_000_000, time_limit_s: float | None = None) -> Schedule | None:
    """Optimal schedule of ``problem`` by dynamic programming, or None beyond ``max_labels`` labels
    or ``time_limit_s`` seconds (checked between label groups; 53,248 states took 13 s).

    Returns a :class:`Schedule` with ``solver="exact"`` and ``optimal=True`` (status success), or
    status ``infeasible`` with ``optimal=True`` when no schedule exists (proven by exhaustion).

    Raises InvalidMission (field ``problem``) when ``problem`` is not a :class:`Problem`.
    """
    check_type("problem", problem, Problem, InvalidMission)
    t0 = time.perf_counter()
    p = problem
    chains = p.requests
    R = len(chains)
    travel, cost, loc = p.travel, p.cost, p.loc
    ready, due, service, demand = p.ready, p.due, p.service, p.demand
    full = tuple(len(c) for c in chains)
    # load on board after serving the first `j` nodes of request r
    onboard = [[sum(float(demand[i]) for i in c[:j]) for j in range(len(c) + 1)] for c in chains]

    # layers[s]: {(prog, cur): [labels]}; label = (k, t, cost, prev_label, node or -1 for a return)
    n_total = sum(full)
    layers: list[dict] = [dict() for _ in range(n_total + 1)]
    root = (0, 0.0, 0.0, None, None)
    layers[0][(tuple([0] * R), -1)] = [root]
    n_labels = 1

    def extend(prog: tuple, here_loc: int, k: int, t: float, c: float, prev: tuple, load: float, s: int) -> None:
        nonlocal n_labels
        for r in range(R):
            j = prog[r]
            if j == full[r]:
                continue
            i = chains[r][j]
            # every stop, not only a chain's first: a Problem's chain may load more mid-way
            # (a chain of +1, +1, -2 under capacity 1 came back "proven optimal" at load 2)
            if load + float(demand[i]) > p.capacity + TOL:
                continue
            start = max(t + float(travel[here_loc, loc[i]]), float(ready[i]))
            if start > due[i] + TOL:
                continue
            new = prog[:r] + (j + 1,) + prog[r + 1 :]
            label = (k, start + float(service[i]), c + float(cost[here_loc, loc[i]]), prev, i)
            if _insert(layers[s + 1].setdefault((new, i), []), label):
                n_labels += 1

    for s in range(n_total + 1):
        layer = layers[s]
        # vehicles standing at a node: serve one more, or return empty to the depot
        for (prog, cur), labels in list(layer.items()):
            if cur < 0:
                continue
            empty = all(j in (0, f) for j, f in zip(prog, full, strict=False))
            load = sum(onboard[r][prog[r]] for r in range(R))
            for label in labels:
                k, t, c = label[0], label[1], label[2]
                if s < n_total:
                    extend(prog, int(loc[cur]), k, t, c, label, load, s)
                if empty:
                    back = t + float(travel[loc[cur], p.end])
                    if back <= p.horizon + TOL:
                        closed = (k, 0.0, c + float(cost[loc[cur], p.end]), label, -1)
                        if _insert(layer.setdefault((prog, -1), []), closed):
                            n_labels += 1
            if n_labels > max_labels or (time_limit_s is not None and time.perf_counter() - t0 > time_limit_s):
                return None
        if s == n_total:
            break
        # between vehicles: the next vehicle leaves the depot at time 0
        for (prog, cur), labels in list(layer.items()):
            if cur >= 0:
                continue
            for label in labels:
                if label[0] < p.n_vehicles:
                    extend(prog, p.start, label[0] + 1, 0.0, label[2] + p.vehicle_cost, label, 0.0, s)
            if n_labels > max_labels or (time_limit_s is not None and time.perf_counter() - t0 > time_limit_s):
                return None
    elapsed = time.perf_counter() - t0
    goal = layers[n_total].get((full, -1), [])
    if not goal:
        return Schedule(
            p,
            (),
            Status.INFEASIBLE,
            "no schedule serves every request within its windows, the capacity, the shift and the fleet "
            "(proven by exhaustive search)",
            "exact",
            True,
            elapsed,
        )
    best = min(goal, key=lambda lab: lab[2])
    routes: list[list[int]] = []
    label = best
    current: list[int] = []
    while label is not None and label[4] is not None:
        if label[4] == -1:
            if current:
                routes.append(current[::-1])
            current = []
        else:
            current.append(int(label[4]))
        label = label[3]
    if current:
        routes.append(current[::-1])
    routes.reverse()
    routes += [[] for _ in range(p.n_vehicles - len(routes))]
    out = tuple(tuple(r) for r in routes)
    assert math.isclose(p.objective(out), best[2], rel_tol=1e-9, abs_tol=1e-6)
    return Schedule(
        p, out, Status.SUCCESS, f"{sum(1 for r in out if r)} vehicles, proven optimal", "exact", True, elapsed
    )
