"""Segment supercover: a segment is free only if every cell whose closed square it touches is free."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from petropath.geometry import path_is_free, segment_cells, segment_is_free
from petropath.metrics import dense_cells


def cellset(cells) -> set[tuple[int, int]]:
    return {(int(x), int(y)) for x, y in np.asarray(cells).reshape(-1, 2)}


# ---------------------------------------------------------------- brute-force references
def touches_box(a, b, cx, cy, half) -> bool:
    """Exact (Fraction) Liang-Barsky test: does segment a-b meet the closed square of side 2*half?"""
    ax, ay, bx, by = (Fraction(v) for v in (*a, *b))
    lo, hi = Fraction(0), Fraction(1)
    for p0, d, c in ((ax, bx - ax, Fraction(cx)), (ay, by - ay, Fraction(cy))):
        mn, mx = c - half, c + half
        if d == 0:
            if not (mn <= p0 <= mx):
                return False
            continue
        t1, t2 = (mn - p0) / d, (mx - p0) / d
        lo, hi = max(lo, min(t1, t2)), min(hi, max(t1, t2))
        if lo > hi:
            return False
    return True


def exact_cells(a, b, half=Fraction(1, 2)) -> set[tuple[int, int]]:
    x0, x1 = sorted((a[0], b[0]))
    y0, y1 = sorted((a[1], b[1]))
    return {
        (cx, cy)
        for cx in range(math.floor(x0) - 1, math.ceil(x1) + 2)
        for cy in range(math.floor(y0) - 1, math.ceil(y1) + 2)
        if touches_box(a, b, cx, cy, half)
    }


def sampled_distances(a, b) -> tuple[dict[tuple[int, int], float], float]:
    """Brute-force sampler: for cells near the segment, the smallest Chebyshev distance from the
    cell centre to one of many sample points along it, and the spacing of the samples."""
    length = math.hypot(b[0] - a[0], b[1] - a[1])
    n = int(200 * length) + 2
    t = np.linspace(0.0, 1.0, n)
    xs = a[0] + t * (b[0] - a[0])
    ys = a[1] + t * (b[1] - a[1])
    cx = np.arange(math.floor(min(a[0], b[0])) - 1, math.ceil(max(a[0], b[0])) + 2)
    cy = np.arange(math.floor(min(a[1], b[1])) - 1, math.ceil(max(a[1], b[1])) + 2)
    out = {}
    for x in cx:
        dx = np.abs(xs - x)
        for y in cy:
            out[(int(x), int(y))] = float(np.maximum(dx, np.abs(ys - y)).min())
    return out, length / (n - 1)


def test_reference_on_known_cases():
    assert exact_cells((0, 0), (1, 1)) == {(0, 0), (1, 0), (0, 1), (1, 1)}
    assert exact_cells((0, 0), (2, 0)) == {(0, 0), (1, 0), (2, 0)}


# ---------------------------------------------------------------- hand-made cases
@pytest.mark.parametrize(
    ("a", "b", "expected"),
    [
        ((0, 0), (3, 0), {(0, 0), (1, 0), (2, 0), (3, 0)}),
        ((1, 0), (1, 3), {(1, 0), (1, 1), (1, 2), (1, 3)}),
        # through the shared vertex of four cells: all four touched (no corner cutting)
        ((0, 0), (1, 1), {(0, 0), (1, 0), (0, 1), (1, 1)}),
        ((1, 0), (0, 1), {(0, 0), (1, 0), (0, 1), (1, 1)}),
        # along a cell boundary: both rows
        ((0, 0.5), (2, 0.5), {(0, 0), (1, 0), (2, 0), (0, 1), (1, 1), (2, 1)}),
        ((0.5, 0), (0.5, 1), {(0, 0), (1, 0), (0, 1), (1, 1)}),
        # slope 1/2 passes exactly through the edge midpoint (1, 0.5)
        ((0, 0), (2, 1), {(0, 0), (1, 0), (1, 1), (2, 1)}),
        # a point
        ((2, 3), (2, 3), {(2, 3)}),
        ((0.5, 0.5), (0.5, 0.5), {(0, 0), (1, 0), (0, 1), (1, 1)}),
        # shallow line that stays inside row 0
        ((0, 0), (4, 0.4), {(0, 0), (1, 0), (2, 0), (3, 0), (4, 0)}),
    ],
)
def test_segment_cells_hand_made(a, b, expected):
    assert cellset(segment_cells(a, b)) == expected
    assert cellset(segment_cells(b, a)) == expected
    assert exact_cells(a, b) == expected


def test_segment_is_free_corner_rule():
    blocked = np.zeros((3, 3), bool)
    blocked[0, 1] = True  # cell (1, 0)
    assert not segment_is_free(blocked, (0, 0), (1, 1))  # diagonal past a blocked corner
    assert not segment_is_free(blocked, (0, 1), (2, 0))
    assert segment_is_free(blocked, (0, 1), (2, 1))
    assert segment_is_free(blocked, (0, 2), (2, 2))
    assert segment_is_free(blocked, (0, 0), (0, 2))
    assert not segment_is_free(blocked, (1, 0), (1, 0))
    # off the map counts as blocked
    assert not segment_is_free(blocked, (0, 2), (0, 3))
    assert not segment_is_free(blocked, (-1, 1), (0, 1))
    assert segment_is_free(np.zeros((3, 3), bool), (0, 0), (2, 2))
    assert not segment_is_free(np.zeros((3, 3), bool), (0, 0), (2.6, 2))


def test_path_is_free():
    blocked = np.zeros((4, 4), bool)
    blocked[1, 1] = True
    assert path_is_free(blocked, np.array([[0, 0], [3, 0], [3, 3]]))
    assert not path_is_free(blocked, np.array([[0, 0], [3, 0], [0, 3]]))  # through vertex (1.5, 1.5) of (1, 1)
    assert not path_is_free(blocked, np.array([[0, 0], [2, 2]]))
    assert path_is_free(blocked, np.array([[0, 0]]))
    assert not path_is_free(blocked, np.array([[1, 1]]))


# ---------------------------------------------------------------- against brute force
quarter = st.integers(-2, 40).map(lambda v: v / 4)


@settings(deadline=None, max_examples=300)
@given(quarter, quarter, quarter, quarter)
def test_segment_cells_exact_on_quarter_grid(x0, y0, x1, y1):
    # endpoints on a quarter-cell lattice hit vertices and edges often; the answer is exact
    a, b = (x0, y0), (x1, y1)
    got = cellset(segment_cells(a, b))
    assert got == exact_cells(a, b)
    assert len(got) == len(segment_cells(a, b))  # no duplicates


coord = st.floats(-0.5, 9.5, allow_nan=False)


@settings(deadline=None, max_examples=150)
@given(coord, coord, coord, coord)
def test_segment_cells_vs_sampler(x0, y0, x1, y1):
    a, b = (x0, y0), (x1, y1)
    got = cellset(segment_cells(a, b))
    dist, step = sampled_distances(a, b)
    # the Chebyshev distance along the segment changes by at most `step` between samples, so:
    # cells clearly inside the swept band must be reported ...
    assert {c for c, d in dist.items() if d <= 0.5 - step - 1e-7} <= got
    # ... and nothing beyond touching distance (with tolerance for corners touched to ~1e-9)
    assert got <= {c for c, d in dist.items() if d <= 0.5 + step + 1e-7}
    # exact check with a small tolerance either way
    assert (
        exact_cells(a, b, Fraction(1, 2) - Fraction(1, 10**7))
        <= got
        <= exact_cells(a, b, Fraction(1, 2) + Fraction(1, 10**7))
    )


@settings(deadline=None, max_examples=200)
@given(st.integers(0, 2**32 - 1), quarter, quarter, quarter, quarter)
def test_segment_is_free_agrees_with_cells(seed, x0, y0, x1, y1):
    rng = np.random.default_rng(seed)
    blocked = rng.random((9, 11)) < 0.15
    a, b = (x0, y0), (x1, y1)
    cells = exact_cells(a, b)
    expected = all(0 <= x < 11 and 0 <= y < 9 and not blocked[y, x] for x, y in cells)
    assert segment_is_free(blocked, a, b) == expected
    assert segment_is_free(blocked.astype(np.uint8), a, b) == expected
    assert path_is_free(blocked, np.array([a, b])) == expected


@pytest.mark.parametrize("seed", range(4))
def test_segment_is_free_on_long_segments_between_cell_centres(seed):
    # long shallow and steep segments between cell centres (the kernel tests a shallow one row by
    # row, a steep one column by column); they pass through grid vertices often, e.g. at
    # (1.5, 0.5) on (0, 0) -> (3, 1), where the closed rule needs all four cells free
    rng = np.random.default_rng(seed)
    h, w = 24, 72
    blocked = rng.random((h, w)) < 0.02
    for _ in range(120):
        x0, x1 = (int(v) for v in rng.integers(-1, w + 1, 2))
        y0, y1 = (int(v) for v in rng.integers(-1, h + 1, 2))
        if rng.random() < 0.5:  # steep: the long axis vertical
            y0, y1 = (int(v) for v in rng.integers(-1, h + 1, 2))
            x1 = x0 + int(rng.integers(-8, 9))
        cells = exact_cells((x0, y0), (x1, y1))
        expected = all(0 <= x < w and 0 <= y < h and not blocked[y, x] for x, y in cells)
        assert segment_is_free(blocked, (x0, y0), (x1, y1)) == expected, (x0, y0, x1, y1)
        assert segment_is_free(blocked, (x1, y1), (x0, y0)) == expected


def test_pull_taut_keeps_ends_and_only_the_bends_it_needs():
    from petropath.geometry import pull_taut

    open_map = np.zeros((5, 5), bool)
    stair = np.array([[0, 0], [1, 1], [2, 1], [3, 2], [4, 4]])
    out = pull_taut(open_map, stair)
    assert out.dtype == stair.dtype and out.tolist() == [[0, 0], [4, 4]]
    wall = np.zeros((5, 5), bool)
    wall[0:4, 2] = True  # the way round passes below the wall's end at row 4
    around = np.array([[0, 0], [1, 4], [2, 4], [3, 4], [4, 0]])
    kept = pull_taut(wall, around)
    assert kept[0].tolist() == [0, 0] and kept[-1].tolist() == [4, 0] and len(kept) >= 3
    assert path_is_free(wall, kept)
    assert len(pull_taut(open_map, np.zeros((0, 2), np.int64))) == 0


@settings(max_examples=300, deadline=None)
@given(seed=st.integers(0, 10**6), density=st.floats(0.0, 0.6))
def test_beside_end_blocked_only_rejects_blocked_segments(seed, density):
    """The early rejection of the any-angle kernels is sound: when it fires, the segment touches a
    blocked cell (and it does fire when the cell beside the end along the segment is blocked)."""
    from petropath.geometry import beside_end_blocked, segment_free_kernel

    rng = np.random.default_rng(seed)
    b = rng.random((9, 9)) < density
    for ox, oy, tx, ty in rng.integers(0, 9, size=(40, 4)):
        if b[ty, tx] or b[oy, ox] or (ox, oy) == (tx, ty):
            continue
        if beside_end_blocked(b, tx, ty, ox, oy):
            assert not segment_free_kernel(b, float(ox), float(oy), float(tx), float(ty))
        if abs(ox - tx) > abs(oy - ty) and b[ty, tx + np.sign(ox - tx)]:
            assert beside_end_blocked(b, tx, ty, ox, oy)


@pytest.mark.parametrize("dx", [2.225073858507203e-309, 1.1125369292536007e-308, 5e-324, -5e-324])
def test_a_segment_with_a_denormal_run_is_a_vertical_one(dx):
    # the slope overflowed to inf and inf * 0 made NaN rows: the cells came out as garbage
    # (-9223372036854775808) and the segment test refused a free segment
    cells = segment_cells((0.0, 0.0), (dx, 2.0))
    assert cells.tolist() == [[0, 0], [0, 1], [0, 2]]
    assert segment_is_free(np.zeros((3, 1), bool), (0.0, 0.0), (dx, 2.0))
    assert dense_cells(np.array([[0.0, 0.0], [0.0, 0.0], [dx, 1.0]])).tolist() == [[0, 0], [0, 1]]
