"""The exact visibility sweep and what is built on it: the swept corner graph and swept links.

Oracles: the independent integer segment test of ``test_anyangle.visibility_rows`` (every cell
centre in sight of a source), the pairwise graph build (every pair tested), and lazy links
(every taut corner cell, each link tested when popped).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components, dijkstra

import petropath as pp
from helpers import random_query
from petropath.anyangle import _exact as ex
from petropath.anyangle import _kernels as k
from petropath.anyangle import corner_graph
from petropath.anyangle._sweep import ALL, FORWARD, mean_sight, sweep, sweep_within
from test_anyangle import PROPS, visibility_rows


def sight_oracle(blocked: np.ndarray, x: int, y: int) -> set[tuple[int, int]]:
    """Every free cell centre ``(x', y')`` other than the source whose segment is free."""
    cells = np.argwhere(~blocked)[:, ::-1]
    row = int(np.flatnonzero((cells[:, 0] == x) & (cells[:, 1] == y))[0])
    vis = visibility_rows(blocked, cells, np.array([row]))[0]
    return {(int(a), int(b)) for (a, b), v in zip(cells, vis, strict=True) if v and (a, b) != (x, y)}


def swept(blocked: np.ndarray, x: int, y: int, octants: np.ndarray) -> list[tuple[int, int]]:
    h, w = blocked.shape
    ids = np.arange(h * w, dtype=np.int64).reshape(h, w)
    out = np.empty(h * w, np.int64)
    n = sweep(blocked, ids, x, y, octants, out)
    return [(int(i % w), int(i // w)) for i in out[:n]]


def same_graph(a: tuple, b: tuple) -> bool:
    """Two CSR graphs with the same rows (neighbour order aside) and weights."""
    (ok_a, ip_a, ind_a, w_a), (ok_b, ip_b, ind_b, w_b) = a, b
    if ok_a != ok_b or not np.array_equal(ip_a, ip_b):
        return False
    for i in range(len(ip_a) - 1):
        ra = sorted(zip(ind_a[ip_a[i] : ip_a[i + 1]], w_a[ip_a[i] : ip_a[i + 1]], strict=True))
        rb = sorted(zip(ind_b[ip_b[i] : ip_b[i + 1]], w_b[ip_b[i] : ip_b[i + 1]], strict=True))
        if [r[0] for r in ra] != [r[0] for r in rb] or not np.allclose([r[1] for r in ra], [r[1] for r in rb]):
            return False
    return True


# ---------------------------------------------------------------- the sweep
@PROPS
@given(random_query(min_side=1, max_side=18, max_density=0.5))
def test_sweep_is_exactly_the_cells_in_sight(q):
    grid, (x, y), _ = q
    b = grid.blocked
    got = swept(b, x, y, ALL)
    assert len(got) == len(set(got)), "a cell reported twice"
    assert set(got) == sight_oracle(b, x, y)
    forward = swept(b, x, y, FORWARD)
    assert set(forward) == {(a, c) for a, c in got if c > y or (c == y and a > x)}
    ones = np.zeros(b.shape, np.int8)
    assert sweep(b, ones, x, y, ALL, np.empty(0, np.int64)) == len(got)  # counting only


def test_sweep_on_hand_made_cases():
    open_ = pp.GridMap(np.zeros((5, 7), bool)).blocked
    assert len(swept(open_, 3, 2, ALL)) == 34  # everything but itself
    # a diagonal through a grid vertex touches all four cells around it
    b = np.zeros((4, 4), bool)
    b[1, 2] = True  # cell (2, 1)
    blocked = pp.GridMap(b).blocked
    seen = set(swept(blocked, 0, 0, ALL))
    assert (1, 1) in seen and (3, 3) not in seen and (2, 2) not in seen
    assert (3, 0) in seen and (0, 3) in seen
    # a one-row corridor: sight ends at the first blocked cell each way
    row = pp.GridMap(np.array([[0, 0, 1, 0, 0, 0, 1, 0]], bool)).blocked
    assert sorted(swept(row, 4, 0, ALL)) == [(3, 0), (5, 0)]
    # axis-only octants (mode 2) see straight along their axis edge
    axis = np.array([2, 0, 0, 0, 0, 0, 0, 0], np.int64)
    assert swept(open_, 3, 2, axis) == [(4, 2), (5, 2), (6, 2)]


def test_mean_sight_counts_forward_cells():
    blocked = pp.GridMap(np.zeros((3, 3), bool)).blocked
    cells = np.array([[0, 0], [2, 2]], np.int64)
    # from (0, 0) eight cells lie forward; from (2, 2) none
    assert mean_sight(blocked, cells, 2) == pytest.approx(4.0)
    assert mean_sight(blocked, np.zeros((0, 2), np.int64), 8) == 0.0


# ---------------------------------------------------------------- the swept graph
@PROPS
@given(random_query(min_side=1, max_side=20, max_density=0.45))
def test_swept_build_equals_the_pairwise_build(q):
    grid, _, _ = q
    b = grid.blocked
    cells, mask = k.corner_cells(b)
    assert same_graph(k.build_graph(b, cells, mask, 10**7), k.build_graph_swept(b, cells, mask, 10**7))


@pytest.mark.parametrize("name", ["arena.map", "32room_000.map"])
def test_swept_build_equals_the_pairwise_build_on_movingai_maps(name, movingai_map):
    b = movingai_map(name).blocked[:160, :160].copy()
    blocked = pp.GridMap(b).blocked
    cells, mask = k.corner_cells(blocked)
    assert same_graph(k.build_graph(blocked, cells, mask, 10**8), k.build_graph_swept(blocked, cells, mask, 10**8))


def test_edge_limit_stops_both_builds():
    blocked = pp.GridMap(np.random.default_rng(3).random((30, 30)) < 0.2).blocked
    cells, mask = k.corner_cells(blocked)
    for build in (k.build_graph, k.build_graph_swept):
        ok, indptr, indices, _ = build(blocked, cells, mask, 10)
        assert not ok and indices.shape == (0,)


# ---------------------------------------------------------------- queries: swept links, workspaces
@PROPS
@given(random_query(min_side=2, max_side=20, max_density=0.4))
def test_swept_links_find_the_same_graph_optimum_as_lazy_links(q):
    grid, s, t = q
    b = grid.blocked
    assume(s != t and not k._free(b, *s, *t))  # the planner answers those without the graph
    cells, mask = k.corner_cells(b)
    _, ip, ind, w = k.build_graph(b, cells, mask, 10**7)
    ids = k.corner_ids(b.shape, cells)
    lm = k.landmarks(ip, ind, w, min(3, len(cells)))
    ws = k.new_workspace(*lm.shape)
    lengths = []
    for swept_links in (False, True):
        path, length, _, _ = k.graph_query(b, cells, mask, ip, ind, w, ids, lm, swept_links, ws, *s, *t, np.inf)
        if path.shape[0]:
            assert tuple(path[0]) == s and tuple(path[-1]) == t
            assert path_free(b, path)
            assert length == pytest.approx(np.hypot(*np.diff(path, axis=0).T).sum())
        lengths.append(length)
    assert lengths[0] == pytest.approx(lengths[1], abs=1e-9) or lengths[0] == lengths[1] == np.inf


def graph_optimum(blocked, s, t) -> float:
    """Dijkstra over the corner graph as defined (every pair of corner cells in sight, taut at
    both ends, no pruning), with start and goal linked to every corner cell in sight that is
    taut towards them; sight from the independent oracle."""
    cells, mask = k.corner_cells(blocked)
    free = np.argwhere(~blocked)[:, ::-1]
    index = {(int(x), int(y)): i for i, (x, y) in enumerate(free)}
    rows = np.array([index[(int(x), int(y))] for x, y in cells] + [index[s], index[t]])
    vis = visibility_rows(blocked, free, rows)[:, rows]  # (n + 2) x (n + 2) among the nodes
    pts = np.vstack([cells, [s, t]])
    n = len(cells)
    dist = np.full(n + 2, np.inf)
    dist[n] = 0.0
    done = np.zeros(n + 2, bool)
    for _ in range(n + 2):
        u = int(np.argmin(np.where(done, np.inf, dist)))
        if not np.isfinite(dist[u]) or u == n + 1:
            break
        done[u] = True
        for v in range(n + 2):
            if done[v] or not vis[u, v] or v == n:
                continue
            dx, dy = pts[v] - pts[u]
            if u < n and not k._taut(mask[u], dx, dy):
                continue
            if v < n and not k._taut(mask[v], -dx, -dy):
                continue
            if u == n and v == n + 1:
                continue  # the direct segment is the planner's first test, not the graph's
            dist[v] = min(dist[v], dist[u] + float(np.hypot(dx, dy)))
    return float(dist[n + 1])


@PROPS
@given(random_query(min_side=2, max_side=14, max_density=0.4))
def test_graph_query_finds_the_graph_optimum(q):
    """The pruned graph (collinear edges dropped), both link modes and the landmark heuristic
    (none, or up to 3 landmarks) keep the optimum of the graph as defined; with a bound (its
    links swept inside the bounding box of the bound's ellipse), the optimum when it is shorter
    than the bound, and nothing otherwise."""
    grid, s, t = q
    b = grid.blocked
    assume(s != t and not k._free(b, *s, *t))
    best = graph_optimum(b, s, t)
    cells, mask = k.corner_cells(b)
    ids = k.corner_ids(b.shape, cells)
    for build in (k.build_graph, k.build_graph_swept):
        _, ip, ind, w = build(b, cells, mask, 10**7)
        for n_landmarks in (0, 3):
            lm = k.landmarks(ip, ind, w, min(n_landmarks, len(cells)))
            for swept_links in (False, True):
                _, length, _, _ = k.graph_query(
                    b, cells, mask, ip, ind, w, ids, lm, swept_links, k.new_workspace(*lm.shape), *s, *t, np.inf
                )
                assert length == pytest.approx(best, abs=1e-9) or length == best == np.inf
                # a finite bound: the same optimum when it is shorter than the bound, else none
                if np.isfinite(best):
                    for bound, found in ((best + 1e-6, True), (best + 0.5, True), (best - 1e-6, False)):
                        path, length, _, _ = k.graph_query(
                            b, cells, mask, ip, ind, w, ids, lm, swept_links, k.new_workspace(*lm.shape), *s, *t, bound
                        )
                        assert bool(path.shape[0]) == found, (bound, best)
                        if found:
                            assert length == pytest.approx(best, abs=1e-9)


def path_free(blocked, path) -> bool:
    from petropath.geometry import path_is_free

    return bool(path_is_free(blocked, path))


def test_a_reused_workspace_answers_like_a_fresh_one():
    rng = np.random.default_rng(11)
    b = pp.GridMap(rng.random((40, 40)) < 0.2).blocked
    cells, mask = k.corner_cells(b)
    _, ip, ind, w = k.build_graph_swept(b, cells, mask, 10**7)
    ids = k.corner_ids(b.shape, cells)
    free = np.argwhere(~b)[:, ::-1]
    lm = k.landmarks(ip, ind, w, 4)
    shared = k.new_workspace(*lm.shape)
    for _ in range(60):
        (sx, sy), (tx, ty) = free[rng.integers(len(free), size=2)]
        for swept_links in (True, False):
            a = k.graph_query(b, cells, mask, ip, ind, w, ids, lm, swept_links, shared, sx, sy, tx, ty, np.inf)
            f = k.graph_query(
                b, cells, mask, ip, ind, w, ids, lm, swept_links, k.new_workspace(*lm.shape), sx, sy, tx, ty, np.inf
            )
            assert a[0].tolist() == f[0].tolist() and a[1] == f[1] and a[2] == f[2]


@PROPS
@given(random_query(min_side=2, max_side=24, max_density=0.4), st.integers(1, 6))
def test_landmark_distances_are_graph_distances_from_far_nodes_of_the_largest_component(q, n_landmarks):
    """Against scipy's Dijkstra: each column is the distance from its landmark, the landmarks
    are distinct nodes of one largest component, and each is the node farthest from those
    picked before it."""
    b = q[0].blocked
    cells, mask = k.corner_cells(b)
    assume(len(cells) > 0)
    _, ip, ind, w = k.build_graph_swept(b, cells, mask, 10**7)
    n = len(cells)
    n_landmarks = min(n_landmarks, n)
    lm = k.landmarks(ip, ind, w, n_landmarks)
    graph = csr_matrix((w, ind, ip), shape=(n, n))
    sizes = np.bincount(connected_components(graph, directed=False)[1])
    picked = [int(np.flatnonzero(lm[:, c] == 0)[0]) for c in range(n_landmarks)]
    oracle = dijkstra(graph, indices=picked).T
    assert np.allclose(lm, oracle, atol=1e-9, equal_nan=False) and np.array_equal(np.isinf(lm), np.isinf(oracle))
    reach = np.isfinite(lm[:, 0])
    assert reach.sum() == sizes.max()
    for c in range(1, n_landmarks):
        near = lm[:, :c].min(axis=1)
        assert reach[picked[c]] and near[picked[c]] == pytest.approx(near[reach].max())


def test_landmarks_cut_the_expansions_and_keep_the_answers(movingai_map, movingai_scen):
    """On these 20 Berlin_0_256 queries the landmark heuristic expanded 68 nodes (median)
    against 173 with the straight-line bound alone, for the same lengths."""
    grid = movingai_map("Berlin_0_256.map")
    g = corner_graph(grid)
    b = grid.blocked
    none = g.landmarks[:, :0].copy()
    expanded = []
    for sc in movingai_scen("Berlin_0_256.map")[::61][:20]:
        graph = (b, g.cells, g.mask, g.indptr, g.indices, g.weights, g.ids)
        ends = (*sc.start, *sc.goal, np.inf)
        with_lm = k.graph_query(*graph, g.landmarks, g.swept_links, k.new_workspace(*g.landmarks.shape), *ends)
        plain = k.graph_query(*graph, none, g.swept_links, k.new_workspace(len(g.cells), 0), *ends)
        assert with_lm[1] == pytest.approx(plain[1], abs=1e-9)
        expanded.append((with_lm[2], plain[2]))
    e = np.array(expanded)
    assert np.median(e[:, 0]) < 0.5 * np.median(e[:, 1])


def test_the_cost_model_picks_pairs_for_open_maps_and_sweeps_for_cluttered_ones(movingai_map, movingai_scen):
    plant = corner_graph(pp.plant_map(1, width_m=50, height_m=50))
    city = corner_graph(movingai_map("Berlin_0_256.map"))
    assert (plant.kind, city.kind) == ("ring", "ring")
    assert not plant.swept and not plant.swept_links  # a thousand corner cells, each seeing thousands
    assert city.swept and city.swept_links  # 5,626 cells, each seeing a few thousand
    assert city.sight_cells < plant.sight_cells
    grid = movingai_map("Berlin_0_256.map")
    for sc in movingai_scen("Berlin_0_256.map")[::97][:6]:
        r = pp.plan(grid, sc.start, sc.goal, "any_angle")
        assert r.success and r.extra["graph_swept"]
        assert r.length <= sc.optimal_length + 1e-6


# ---------------------------------------------------------------- clipped sweeps and the exact stage
@PROPS
@given(random_query(min_side=2, max_side=18, max_density=0.4))
def test_a_clipped_sweep_sees_what_the_full_one_sees_inside_its_ellipse(q):
    grid, (x, y), (fx, fy) = q
    b = grid.blocked
    h, w = b.shape
    ids = np.arange(h * w, dtype=np.int64).reshape(h, w)
    bound = np.hypot(fx - x, fy - y) + 3.0
    out = np.empty(h * w, np.int64)
    n = sweep_within(b, ids, x, y, ALL, fx, fy, bound + np.sqrt(2.0) + 1e-6, out)
    clipped = {(int(i % w), int(i // w)) for i in out[:n]}

    def inside(c):
        return np.hypot(c[0] - x, c[1] - y) + np.hypot(c[0] - fx, c[1] - fy) < bound

    full = sight_oracle(b, x, y)
    assert clipped <= full  # never more than in sight
    assert {c for c in full if inside(c)} <= clipped


@PROPS
@given(random_query(min_side=2, max_side=16, max_density=0.45))
def test_both_exact_searches_agree(q):
    grid, s, t = q
    b = grid.blocked
    fast = pp.plan(grid, s, t, "any_angle", exact_cells=0)
    for bound in (np.inf, fast.length):
        scan = ex.exact_search(b, *s, *t, bound, False)
        swept_ = ex.exact_search(b, *s, *t, bound, True)
        assert scan[1] == pytest.approx(swept_[1], abs=1e-9) or scan[1] == swept_[1] == np.inf
        for path in (scan[0], swept_[0]):
            if path.shape[0]:
                assert tuple(path[0]) == s and tuple(path[-1]) == t and path_free(b, path)


def test_no_graph_when_the_build_would_take_too_long(monkeypatch):
    from petropath.anyangle import graph as graph_module

    monkeypatch.setattr(graph_module, "_RING_BUILD_S", 1e-9)
    assert corner_graph(pp.plant_map(2)).kind == "diagonal"  # the ring graph would take too long
    monkeypatch.setattr(graph_module, "_MAX_BUILD_S", 1e-9)
    grid = pp.plant_map(2)
    g = corner_graph(grid)
    assert g.kind == "none" and g.n_edges == 0 and g.n_corners > 0
    r = pp.plan(grid, *pp.plant_query(grid), "any_angle")  # Lazy Theta* plus refinement
    assert r.success and r.extra["graph"] == "none"
