"""Compiled feasibility checks of routes and best insertion of a request chain into them.

The hot loop of the route minimiser (:mod:`petropath.missions.routemin`). All data are the
integer arrays of :func:`petropath.missions.scaled.scaled` (index ``0`` the start depot,
``1..N`` the nodes, ``N + 1`` the end depot). A route is an int64 row ``seq[0..n+1]`` with
``seq[0] = 0`` and ``seq[n + 1] = N + 1``.

For a route we keep, per position ``k``, the earliest service start ``E[k]`` (leave the depot at
0, wait when early), the latest start ``Lt[k]`` that keeps every later stop in its window, and the
load ``L[k]`` after the stop. A chain ``c_0, ..., c_{m-1}`` (a request: pickup, stations, last
stop) is inserted by a depth-first search over *gaps*: ``c_j`` goes right after route position
``g_j`` (``g_0 <= g_1 <= ...``; chain stops in one gap stay in chain order). The search carries the
service start and the extra load on board forward from ``c_0``, drops a branch as soon as a window
or the capacity is violated, and closes a complete chain in O(1) against ``Lt`` of the next route
stop; for a pickup-and-delivery pair that is the classic O(n^2) insertion.

Loads are assumed to net to zero over each chain (so the stops after the chain keep their load);
:func:`petropath.missions.routemin.applicable` checks that before these kernels run.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["route_times", "best_chain_insert", "best_insert_any", "best_ejection", "insert_chain", "repair"]

_INF = np.inf


@njit(cache=True, nogil=True)
def _work(W, m):
    """Work space of one insertion search on rows of width ``W`` for chains of up to ``m`` stops:
    ``E, Lt, L, gaps, pool, pcost, stack`` (see :func:`best_chain_insert`)."""
    # states per first gap: a pair needs 2n + 1, a chain of m stops O(n^(m-1)); capped for long chains
    P = min((m + 1) * W ** max(m - 1, 0) + 64, 1 << 15)
    return (
        np.empty(W, np.int64),
        np.empty(W, np.int64),
        np.empty(W, np.int64),
        np.empty(m, np.int64),
        np.empty((P, 6), np.int64),
        np.empty(P),
        np.empty(P, np.int64),
    )


@njit(cache=True, nogil=True)
def route_times(seq, n, transit, ready, due, load, cap, E, Lt, L):
    """Fill ``E``, ``Lt``, ``L`` for ``seq[0..n+1]``; False when the route itself is infeasible."""
    E[0] = 0
    L[0] = 0
    for k in range(1, n + 2):
        a = seq[k - 1]
        b = seq[k]
        t = E[k - 1] + transit[a, b]
        if t < ready[b]:
            t = ready[b]
        if t > due[b]:
            return False
        E[k] = t
        L[k] = L[k - 1] + load[b]
        if L[k] > cap or L[k] < 0:
            return False
    Lt[n + 1] = due[seq[n + 1]]
    for k in range(n, -1, -1):
        x = Lt[k + 1] - transit[seq[k], seq[k + 1]]
        d = due[seq[k]]
        Lt[k] = x if x < d else d
    return True


@njit(cache=True, nogil=True)
def best_chain_insert(seq, n, chain, m, transit, cost, ready, due, load, cap, E, Lt, L, gaps, pool, pcost, stack):
    """Cheapest feasible insertion of ``chain[0..m-1]`` into ``seq`` (times already in E, Lt, L).

    Returns the added cost (``inf`` when no insertion is feasible) and writes the gaps of the
    best insertion into ``gaps[0..m-1]``. ``pool`` (int64, shape (P, 6)), ``pcost`` (float, P) and
    ``stack`` (int64, P) are work space (:func:`_work`); a search that would need more states
    than P is cut short there (still a feasible answer, maybe not the cheapest: only chains of
    four or more stops on long routes can need that many).
    """
    best = _INF
    P = pool.shape[0]
    # pool columns: 0 chain stops placed j, 1 gap k, 2 start time t, 3 last index visited,
    # 4 extra load on board, 5 parent state (-1: first stop); cost kept apart as float
    c0 = chain[0]
    for k0 in range(n + 1):
        if E[k0] > due[c0]:
            break  # E never decreases along a route, and transit times are >= 0
        last = seq[k0]
        t = E[k0] + transit[last, c0]
        if t < ready[c0]:
            t = ready[c0]
        if t > due[c0]:
            continue
        x = load[c0]
        if L[k0] + x > cap or L[k0] + x < 0:
            continue
        pool[0, 0] = 1
        pool[0, 1] = k0
        pool[0, 2] = t
        pool[0, 3] = c0
        pool[0, 4] = x
        pool[0, 5] = -1
        pcost[0] = cost[last, c0]
        size = 1
        stack[0] = 0
        top = 1
        while top > 0:
            top -= 1
            s = stack[top]
            j = pool[s, 0]
            k = pool[s, 1]
            t = pool[s, 2]
            last = pool[s, 3]
            x = pool[s, 4]
            c = pcost[s]
            nxt = seq[k + 1]
            if j == m:  # complete: the next route stop must still be able to start in time
                tn = t + transit[last, nxt]
                if tn < ready[nxt]:
                    tn = ready[nxt]
                if tn <= Lt[k + 1]:
                    d = c + cost[last, nxt] - cost[seq[k], nxt]
                    if d < best:
                        best = d
                        q = s
                        while q >= 0:  # a state that placed stop j has just visited it
                            if pool[q, 3] == chain[pool[q, 0] - 1]:
                                gaps[pool[q, 0] - 1] = pool[q, 1]
                            q = pool[q, 5]
                continue
            if size + 2 > P:
                continue
            cj = chain[j]
            tc = t + transit[last, cj]
            if tc < ready[cj]:
                tc = ready[cj]
            if tc <= due[cj] and 0 <= L[k] + x + load[cj] <= cap:
                pool[size, 0] = j + 1
                pool[size, 1] = k
                pool[size, 2] = tc
                pool[size, 3] = cj
                pool[size, 4] = x + load[cj]
                pool[size, 5] = s
                pcost[size] = c + cost[last, cj]
                stack[top] = size
                top += 1
                size += 1
            if k + 1 <= n:  # carry the partial chain past the next route stop
                tn = t + transit[last, nxt]
                if tn < ready[nxt]:
                    tn = ready[nxt]
                if tn <= due[nxt] and 0 <= L[k + 1] + x <= cap:
                    pool[size, 0] = j
                    pool[size, 1] = k + 1
                    pool[size, 2] = tn
                    pool[size, 3] = nxt
                    pool[size, 4] = x
                    pool[size, 5] = s
                    pcost[size] = c + cost[last, nxt] - cost[seq[k], nxt]
                    stack[top] = size
                    top += 1
                    size += 1
    return best


@njit(cache=True, nogil=True)
def insert_chain(seq, n, chain, m, gaps, out):
    """Write ``seq`` with ``chain`` inserted at ``gaps`` into ``out``; return the new stop count."""
    w = 0
    j = 0
    for k in range(n + 2):
        out[w] = seq[k]
        w += 1
        while j < m and gaps[j] == k:
            out[w] = chain[j]
            w += 1
            j += 1
    return n + m


@njit(cache=True, nogil=True)
def best_insert_any(R, lens, chain, m, skip, transit, cost, ready, due, load, cap, gaps):
    """Cheapest feasible insertion of ``chain`` over the routes ``R[v, :lens[v] + 2]`` (``v != skip``).

    Returns ``(route, added cost)``, ``(-1, inf)`` when it fits nowhere; the gaps go to ``gaps``.
    """
    W = R.shape[1]
    E, Lt, L, g, pool, pcost, stack = _work(W, m)
    best = _INF
    bv = -1
    for v in range(R.shape[0]):
        if v == skip:
            continue
        n = lens[v]
        if not route_times(R[v], n, transit, ready, due, load, cap, E, Lt, L):
            continue
        d = best_chain_insert(R[v], n, chain, m, transit, cost, ready, due, load, cap, E, Lt, L, g, pool, pcost, stack)
        if d < best:
            best = d
            bv = v
            gaps[:m] = g[:m]
    return bv, best


@njit(cache=True, nogil=True)
def best_ejection(R, lens, req_of, chain, m, penalty, kmax, max_evals, transit, cost, ready, due, load, cap, eject):
    """The cheapest way to make room for ``chain`` by ejecting at most ``kmax`` requests from one route.

    "Cheapest" is Nagata and Kobayashi's lexicographic order: the smallest sum of the ejected
    requests' ``penalty`` (how often each failed to be inserted), then the smallest added cost.
    At most ``max_evals`` insertion searches are run. Returns the route (-1: none found) and
    writes the ejected request ids to ``eject`` (padded with -1).
    """
    W = R.shape[1]
    E, Lt, L, g, pool, pcost, stack = _work(W, m)
    red = np.empty(W, np.int64)
    idx = np.empty(kmax, np.int64)
    best_p = np.iinfo(np.int64).max
    best_c = _INF
    bv = -1
    evals = 0
    eject[:] = -1
    for v in range(R.shape[0]):
        n = lens[v]
        # the requests on route v, fewest failures first (so a too-expensive prefix stops a loop)
        reqs = np.empty(n, np.int64)
        nr = 0
        for k in range(1, n + 1):
            r = req_of[R[v, k]]
            seen = False
            for a in range(nr):
                if reqs[a] == r:
                    seen = True
                    break
            if not seen:
                reqs[nr] = r
                nr += 1
        reqs = reqs[:nr]
        reqs = reqs[np.argsort(penalty[reqs], kind="mergesort")]
        for size in range(1, min(kmax, nr) + 1):
            for a in range(size):
                idx[a] = a
            while True:
                ps = 0
                for a in range(size):
                    ps += penalty[reqs[idx[a]]]
                if ps <= best_p and evals < max_evals:
                    evals += 1
                    w = 0
                    for k in range(n + 2):
                        r = req_of[R[v, k]]
                        out = False
                        for a in range(size):
                            if reqs[idx[a]] == r:
                                out = True
                                break
                        if not out:
                            red[w] = R[v, k]
                            w += 1
                    nn = w - 2
                    if route_times(red, nn, transit, ready, due, load, cap, E, Lt, L):
                        d = best_chain_insert(
                            red, nn, chain, m, transit, cost, ready, due, load, cap, E, Lt, L, g, pool, pcost, stack
                        )
                        if d < _INF and (ps < best_p or d < best_c):
                            best_p = ps
                            best_c = d
                            bv = v
                            eject[:] = -1
                            for a in range(size):
                                eject[a] = reqs[idx[a]]
                # next combination; sorted penalties: once the sum is too high, so is every later
                # choice of the last index
                a = size - 1
                if ps > best_p and a > 0:
                    a -= 1
                while a >= 0 and idx[a] == nr - size + a:
                    a -= 1
                if a < 0:
                    break
                idx[a] += 1
                for b in range(a + 1, size):
                    idx[b] = idx[b - 1] + 1
    return bv


@njit(cache=True, nogil=True)
def repair(R, lens, K, reqs, chains, M, route_of, regret, transit, cost, ready, due, load, cap):
    """Insert the requests ``reqs`` into rows ``0..K-1``, cheapest first or by regret-2.

    Greedy (``regret`` False) inserts, each step, the request whose best insertion adds the
    least; regret-2 (Ropke and Pisinger, 2006) the one that loses the most if its best route is
    taken away (requests with one feasible route first). Only the changed route's insertions are
    re-evaluated after each step. Returns the added cost, ``inf`` when a request fits nowhere
    (the rows are then partly filled: the caller restores them).
    """
    q = len(reqs)
    W = R.shape[1]
    mm = chains.shape[1]
    cst = np.full((q, K), _INF)
    G = np.zeros((q, K, mm), np.int64)
    E, Lt, L, g, pool, pcost, stack = _work(W, mm)
    buf = np.empty(W, np.int64)
    done = np.zeros(q, np.bool_)
    for v in range(K):
        if route_times(R[v], lens[v], transit, ready, due, load, cap, E, Lt, L):
            for a in range(q):
                r = reqs[a]
                cst[a, v] = best_chain_insert(
                    R[v],
                    lens[v],
                    chains[r],
                    M[r],
                    transit,
                    cost,
                    ready,
                    due,
                    load,
                    cap,
                    E,
                    Lt,
                    L,
                    g,
                    pool,
                    pcost,
                    stack,
                )
                G[a, v, : M[r]] = g[: M[r]]
    total = 0.0
    for _ in range(q):
        ba = -1
        bkey = _INF
        bv = -1
        for a in range(q):
            if done[a]:
                continue
            b1 = _INF
            b2 = _INF
            v1 = -1
            for v in range(K):
                c = cst[a, v]
                if c < b1:
                    b2 = b1
                    b1 = c
                    v1 = v
                elif c < b2:
                    b2 = c
            if v1 < 0:
                return _INF
            key = b1
            if regret:  # a request with one feasible route left goes first
                key = -1e18 if b2 == _INF else -(b2 - b1)
            if key < bkey:
                bkey = key
                ba = a
                bv = v1
        r = reqs[ba]
        n = lens[bv]
        total += cst[ba, bv]
        insert_chain(R[bv], n, chains[r], M[r], G[ba, bv], buf)
        R[bv, : n + M[r] + 2] = buf[: n + M[r] + 2]
        lens[bv] = n + M[r]
        route_of[r] = bv
        done[ba] = True
        ok = route_times(R[bv], lens[bv], transit, ready, due, load, cap, E, Lt, L)
        for a in range(q):
            if not done[a]:
                ra = reqs[a]
                if ok:
                    cst[a, bv] = best_chain_insert(
                        R[bv],
                        lens[bv],
                        chains[ra],
                        M[ra],
                        transit,
                        cost,
                        ready,
                        due,
                        load,
                        cap,
                        E,
                        Lt,
                        L,
                        g,
                        pool,
                        pcost,
                        stack,
                    )
                    G[a, bv, : M[ra]] = g[: M[ra]]
                else:
                    cst[a, bv] = _INF
    return total
