"""Shared fixtures: the Moving AI test maps (loaded once per session) and path checks (see helpers.py)."""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pytest

import petropath as pp
from helpers import DATA_DIR, check_grid_path, polyline_length
from petropath.maps.formats import read_movingai_map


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


@pytest.fixture(scope="session")
def assert_grid_path():
    return check_grid_path


@pytest.fixture(scope="session")
def length_of():
    return polyline_length
