"""The routes a compiled search works on: one int64 row per vehicle, and moves of whole requests."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from petropath.missions.insertion import best_insert_any, insert_chain, route_times
from petropath.missions.problem import Problem
from petropath.missions.scaled import Scaled

__all__ = ["RouteSet"]


class RouteSet:
    """A set of routes as rows of an int64 array, in the index space of :mod:`~petropath.missions.scaled`.

    Row ``v`` holds ``0, stops..., N + 1`` in ``R[v, :lens[v] + 2]``; rows ``0..K-1`` are in use.
    Requests are chains of indices (``chains[r, :M[r]]``); ``route_of[r]`` is the row serving
    ``r`` (-1: unserved). The insertion search itself is compiled (:mod:`~petropath.missions.insertion`).
    """

    def __init__(self, p: Problem, z: Scaled, rows: int) -> None:
        self.z = z
        N = p.n_nodes
        self.W = N + 2
        self.R = np.zeros((rows, self.W), np.int64)
        self.R[:, 1] = N + 1
        self.lens = np.zeros(rows, np.int64)
        self.K = 0  # routes in use: rows 0..K-1
        m = max(len(c) for c in p.requests)
        self.chains = np.full((len(p.requests), m), -1, np.int64)
        self.M = np.array([len(c) for c in p.requests], np.int64)
        for r, c in enumerate(p.requests):
            self.chains[r, : len(c)] = np.array(c) + 1
        self.req_of = np.full(self.W, -1, np.int64)
        for r, c in enumerate(p.requests):
            self.req_of[np.array(c) + 1] = r
        self.route_of = np.full(len(p.requests), -1, np.int64)
        self.gaps = np.empty(m, np.int64)
        self.buf = np.empty(self.W, np.int64)

    def chain(self, r: int) -> tuple[np.ndarray, int]:
        return self.chains[r], int(self.M[r])

    def best_insert(self, r: int, lo: int, hi: int, skip: int = -1) -> tuple[int, float]:
        z = self.z
        c, m = self.chain(r)
        v, d = best_insert_any(
            self.R[lo:hi],
            self.lens[lo:hi],
            c,
            m,
            skip - lo if skip >= 0 else -1,
            z.transit,
            z.cost,
            z.ready,
            z.due,
            z.load,
            z.capacity,
            self.gaps,
        )
        return (v + lo if v >= 0 else -1), d

    def insert(self, r: int, v: int) -> None:
        """Insert ``r`` into row ``v`` at ``self.gaps`` (from the last best_insert into ``v``)."""
        c, m = self.chain(r)
        n = int(self.lens[v])
        insert_chain(self.R[v], n, c, m, self.gaps, self.buf)
        self.R[v, : n + m + 2] = self.buf[: n + m + 2]
        self.lens[v] = n + m
        self.route_of[r] = v

    def remove(self, r: int) -> None:
        v = int(self.route_of[r])
        n = int(self.lens[v])
        row = self.R[v, : n + 2]
        keep = row[self.req_of[row] != r]
        self.R[v, : len(keep)] = keep
        self.lens[v] = len(keep) - 2
        self.route_of[r] = -1

    def drop_route(self, v: int) -> list[int]:
        """Empty row ``v`` (moving the last route into its place); return its requests in route order."""
        n = int(self.lens[v])
        reqs = list(dict.fromkeys(int(self.req_of[i]) for i in self.R[v, 1 : n + 1]))
        self.route_of[reqs] = -1
        last = self.K - 1
        if v != last:
            self.R[v] = self.R[last]
            self.lens[v] = self.lens[last]
            self.route_of[self.route_of == last] = v
        self.R[last, 0], self.R[last, 1], self.lens[last] = 0, self.W - 1, 0
        self.K -= 1
        return reqs

    def routes(self) -> list[tuple[int, ...]]:
        return [tuple(int(i) - 1 for i in self.R[v, 1 : self.lens[v] + 1]) for v in range(self.K) if self.lens[v]]

    def feasible(self, rows: Iterable[int] | None = None) -> bool:
        """Whether the routes (all, or the rows ``rows``) meet their windows and capacity."""
        z, W = self.z, self.W
        E, Lt, L = np.empty(W, np.int64), np.empty(W, np.int64), np.empty(W, np.int64)
        return all(
            route_times(self.R[v], int(self.lens[v]), z.transit, z.ready, z.due, z.load, z.capacity, E, Lt, L)
            for v in (range(self.K) if rows is None else rows)
        )

    def load(self, routes: list[tuple[int, ...]]) -> None:
        """Replace the rows with ``routes`` (node ids, as in a :class:`Schedule`)."""
        N = self.W - 2
        self.R[:, 0], self.R[:, 1], self.lens[:] = 0, N + 1, 0
        self.route_of[:] = -1
        for v, r in enumerate(routes):
            self.R[v, : len(r) + 2] = [0, *(i + 1 for i in r), N + 1]
            self.lens[v] = len(r)
            for i in r:
                self.route_of[self.req_of[i + 1]] = v
        self.K = len(routes)

    def snapshot(self) -> tuple:
        return self.R.copy(), self.lens.copy(), self.route_of.copy(), self.K

    def restore(self, snap: tuple) -> None:
        R, lens, route_of, K = snap
        self.R[:] = R
        self.lens[:] = lens
        self.route_of[:] = route_of
        self.K = K

    def cost(self) -> float:
        """Summed arc cost of the used routes (unscaled cost units)."""
        c = self.z.cost
        return float(
            sum(
                c[self.R[v, :-1][: self.lens[v] + 1], self.R[v, 1:][: self.lens[v] + 1]].sum()
                for v in range(self.K)
                if self.lens[v]
            )
        )
