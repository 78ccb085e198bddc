"""simplify_collinear (plain-float loop) against the per-vertex numpy rule it replaced."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from petropath.metrics import simplify_collinear


def reference(path, tol=1e-9):
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    if len(p) <= 2:
        return p.copy()
    keep = [0]
    for i in range(1, len(p) - 1):
        a, b, c = p[keep[-1]], p[i], p[i + 1]
        if np.allclose(b, c, atol=tol):
            continue
        u, v = b - a, c - b
        if np.hypot(*u) <= tol:
            continue
        cross = u[0] * v[1] - u[1] * v[0]
        if abs(cross) > tol * max(1.0, np.hypot(*u) * np.hypot(*v)) or np.dot(u, v) < 0:
            keep.append(i)
    keep.append(len(p) - 1)
    return p[keep]


steps = st.sampled_from([(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1), (0, 0), (2, 1)])


@settings(max_examples=300)
@given(st.lists(steps, min_size=0, max_size=60), st.integers(-5, 500), st.integers(-5, 500))
def test_same_vertices_as_the_numpy_rule_on_cell_paths(moves, x0, y0):
    path = np.cumsum([(x0, y0), *moves], axis=0)
    np.testing.assert_array_equal(simplify_collinear(path), reference(path))


@settings(max_examples=200)
@given(st.lists(st.tuples(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3)), min_size=0, max_size=30))
def test_same_vertices_as_the_numpy_rule_on_real_paths(points):
    path = np.array(points, dtype=float).reshape(-1, 2)
    np.testing.assert_array_equal(simplify_collinear(path), reference(path))
