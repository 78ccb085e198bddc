"""Shared fixtures: the Moving AI test maps (loaded once per session) and path checks."""

from __future__ import annotations

import functools
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import strategies as st

import petropath as pp
from petropath.geometry import path_is_free
from petropath.maps.formats import read_movingai_map

DATA_DIR = Path(__file__).parent / "data" / "movingai"
MOVINGAI_MAPS = sorted(p.name for p in DATA_DIR.glob("*.map"))
SQRT2 = math.sqrt(2.0)

assert MOVINGAI_MAPS, f"no Moving AI maps found in {DATA_DIR}"


def optimal_tol(optimal: float) -> float:
    """Tolerance for comparing with a .scen optimal_length: 1e-3 absolute or 1e-5 relative."""
    return max(1e-3, 1e-5 * abs(optimal))


@functools.cache
def _load_map(name: str) -> pp.GridMap:
    return read_movingai_map(DATA_DIR / name)


@functools.cache
def _load_scen(name: str) -> tuple[pp.Scenario, ...]:
    return tuple(pp.read_movingai_scen(DATA_DIR / f"{name}.scen"))


@pytest.fixture(scope="session")
def movingai_dir() -> Path:
    return DATA_DIR


@pytest.fixture(scope="session")
def movingai_map():
    """``movingai_map(name)`` -> GridMap, each file parsed once per session."""
    return _load_map


@pytest.fixture(scope="session")
def movingai_scen():
    """``movingai_scen(name)`` -> tuple of Scenario, each file parsed once per session."""
    return _load_scen


@pytest.fixture(scope="session")
def plant0() -> pp.GridMap:
    return pp.plant_map(0)


@pytest.fixture(scope="session")
def open_grid() -> pp.GridMap:
    return pp.GridMap(np.zeros((30, 30), bool), resolution_m=0.1, name="open30")


def check_grid_path(blocked: np.ndarray, path: np.ndarray, start, goal, *, connectivity: int = 8) -> None:
    """Assert a 1-step grid path is valid: endpoints, neighbours, free cells, no corner cutting."""
    blocked = np.asarray(blocked, bool)
    p = np.asarray(path)
    assert p.ndim == 2 and p.shape[1] == 2 and len(p) >= 1, f"bad path shape {p.shape}"
    assert tuple(p[0]) == tuple(start), f"path starts at {tuple(p[0])}, not {tuple(start)}"
    assert tuple(p[-1]) == tuple(goal), f"path ends at {tuple(p[-1])}, not {tuple(goal)}"
    h, w = blocked.shape
    for x, y in p:
        assert 0 <= x < w and 0 <= y < h, f"cell {(x, y)} off the map"
        assert not blocked[y, x], f"cell {(x, y)} is blocked"
    d = np.diff(p, axis=0)
    if len(d):
        cheb = np.abs(d).max(axis=1)
        assert (cheb == 1).all(), f"consecutive vertices not 8-neighbours at {np.flatnonzero(cheb != 1)[:5]}"
        if connectivity == 4:
            assert (np.abs(d).sum(axis=1) == 1).all(), "4-connected path takes a diagonal move"
    for (x0, y0), (dx, dy) in zip(p[:-1], d, strict=True):
        if dx != 0 and dy != 0:
            assert not blocked[y0, x0 + dx], f"diagonal {(x0, y0)}->{(x0 + dx, y0 + dy)} cuts a corner"
            assert not blocked[y0 + dy, x0], f"diagonal {(x0, y0)}->{(x0 + dx, y0 + dy)} cuts a corner"
    assert path_is_free(blocked, p), "path_is_free rejects the path"


def polyline_length(path: np.ndarray) -> float:
    """Independent Euclidean length of a polyline (plain Python)."""
    pts = [tuple(map(float, v)) for v in np.asarray(path).reshape(-1, 2)]
    return sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(pts[:-1], pts[1:], strict=True))


@pytest.fixture(scope="session")
def assert_grid_path():
    return check_grid_path


@pytest.fixture(scope="session")
def length_of():
    return polyline_length


@st.composite
def random_query(draw, max_side: int = 16, min_height: int = 2, blocked_share: int = 3):
    """A small random map (about 1 in ``blocked_share`` cells blocked) with a free start and goal.

    Returns ``(GridMap, start, goal)``; the query may have no path.
    """
    h = draw(st.integers(min_height, max_side))
    w = draw(st.integers(2, max_side))
    kinds = [False] * (blocked_share - 1) + [True]
    cells = draw(st.lists(st.sampled_from(kinds), min_size=h * w, max_size=h * w))
    blocked = np.array(cells, bool).reshape(h, w)
    free = [(x, y) for y in range(h) for x in range(w)]
    s = draw(st.sampled_from(free))
    g = draw(st.sampled_from(free))
    blocked[s[1], s[0]] = False
    blocked[g[1], g[0]] = False
    return pp.GridMap(blocked), s, g
