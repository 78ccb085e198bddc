"""Every loader raises only PlanningError on any input: mutation fuzzing (bounded for CI; the long
run is benchmarks/fuzz_loaders.py), absurd headers refused before reading, and the cell limit."""

from __future__ import annotations

import random
import struct
import zlib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from PIL import Image

import petropath as pp
from petropath.fuzzing import default_targets, mutate, run_input, write_seeds
from petropath.maps import limits
from petropath.maps.formats import read_ros_map

TARGETS = default_targets()


@pytest.fixture(scope="module")
def seeds(tmp_path_factory):
    """Seed files of every target, and a small cell limit so absurd-but-legal headers stay cheap."""
    folder = tmp_path_factory.mktemp("fuzz")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv(limits.ENV_MAX_CELLS, str(2**20))
        yield folder, write_seeds(TARGETS, folder)


def test_every_format_has_a_target():
    expected = {"movingai_map", "movingai_scen", "png", "pgm", "ros_yaml", "ros_image", "npy", "cost_npy"}
    assert expected | {"sweep_spec", "mission"} <= set(TARGETS)


@pytest.mark.parametrize("name", sorted(TARGETS))
def test_mutated_files_raise_only_planning_errors(name, seeds):
    folder, seed_bytes = seeds

    @settings(
        max_examples=40,
        deadline=None,
        derandomize=True,  # the same inputs on every CI run; the benchmark explores further
        suppress_health_check=[HealthCheck.too_slow],
        database=None,
    )
    @given(which=st.integers(0, len(seed_bytes[name]) - 1), rng_seed=st.integers(0, 2**32 - 1), ops=st.integers(1, 4))
    def check(which, rng_seed, ops):
        data = mutate(seed_bytes[name][which], random.Random(rng_seed), ops)
        failure = run_input(name, TARGETS[name], data, folder / name, time_limit_s=10.0)
        assert failure is None, f"{failure.kind}: {failure.message} on input {data[:300]!r}"

    check()


def test_mutations_change_the_input():
    rng = random.Random(0)
    seed = b"type octile\nheight 2\nwidth 4\nmap\n.GS@\nOTW.\n"
    outs = {mutate(seed, rng, 1) for _ in range(200)}
    assert len(outs) > 150


def test_a_crashing_loader_is_reported(tmp_path):
    """The harness itself: a loader that raises something else, or hangs, is a failure."""

    def crash(path: Path) -> None:
        raise ValueError("boom")

    def refuse(path: Path) -> None:
        raise pp.MapFormatError("fine")

    def spin(path: Path) -> None:
        while True:
            pass

    target = TARGETS["npy"]
    f = run_input("x", type(target)(target.seeds, crash, ".bin"), b"abc", tmp_path)
    assert f is not None and f.kind == "ValueError" and f.message == "boom"
    assert run_input("x", type(target)(target.seeds, refuse, ".bin"), b"abc", tmp_path) is None
    hang = run_input("x", type(target)(target.seeds, spin, ".bin"), b"abc", tmp_path, time_limit_s=0.2)
    assert hang is not None and hang.kind == "hang"


# ---------------------------------------------------------------------------- absurd headers
def _one_line_error(path: Path, needle: str) -> str:
    with pytest.raises(pp.MapFormatError) as info:
        pp.load_map(path)
    msg = str(info.value)
    assert "\n" not in msg and needle in msg, msg
    return msg


def test_npy_claiming_a_billion_rows_is_refused_before_reading(tmp_path):
    p = tmp_path / "m.npy"
    np.save(p, np.zeros((3, 3), bool))
    big = tmp_path / "big.npy"
    big.write_bytes(p.read_bytes().replace(b"(3, 3)", b"(1000000000, 1000000000)"))
    msg = _one_line_error(big, "exceeds the limit")
    assert "1000000000 x 1000000000" in msg and str(limits.max_cells()) in msg
    short = tmp_path / "short.npy"
    short.write_bytes(p.read_bytes().replace(b"(3, 3)", b"(30, 30)"))
    _one_line_error(short, "truncated")


def test_npy_never_unpickles(tmp_path):
    p = tmp_path / "obj.npy"
    np.save(p, np.array([[object(), 1]], dtype=object), allow_pickle=True)
    _one_line_error(p, "dtype object")


def test_movingai_header_claiming_a_billion_rows(tmp_path):
    p = tmp_path / "big.map"
    p.write_text("type octile\nheight 1000000000\nwidth 1000000000\nmap\n..\n")
    _one_line_error(p, "exceeds the limit")


def _png_with_size(tmp_path: Path, w: int, h: int) -> Path:
    p = tmp_path / "small.png"
    Image.fromarray(np.zeros((3, 3), np.uint8)).save(p)
    d = bytearray(p.read_bytes())
    d[16:24] = struct.pack(">II", w, h)
    d[29:33] = struct.pack(">I", zlib.crc32(bytes(d[12:29])) & 0xFFFFFFFF)
    out = tmp_path / f"claims-{w}x{h}.png"
    out.write_bytes(bytes(d))
    return out


def test_image_size_checked_before_decoding(tmp_path, monkeypatch):
    monkeypatch.setenv(limits.ENV_MAX_CELLS, "1000")
    _one_line_error(_png_with_size(tmp_path, 100, 100), "100 x 100 = 10000 cells exceeds the limit of 1000")
    pgm = tmp_path / "big.pgm"
    pgm.write_bytes(b"P5\n2000 3000\n255\n\0\0")
    _one_line_error(pgm, "3000 x 2000")
    monkeypatch.delenv(limits.ENV_MAX_CELLS)
    _one_line_error(_png_with_size(tmp_path, 100000, 100000), "decompression-bomb")


def test_yaml_bounded(tmp_path):
    big = tmp_path / "big.yaml"
    big.write_text("image: a.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n# " + "x" * limits.MAX_YAML_BYTES + "\n")
    _one_line_error(big, "larger than")
    laughs = tmp_path / "laughs.yaml"
    lines = ["a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]" for i in range(1, 10)]
    laughs.write_text("\n".join(lines) + "\nimage: *a9\nresolution: *a9\norigin: *a9\n")
    msg = _one_line_error(laughs, "image must be a file name")
    assert len(msg) < 400  # a bounded repr of a 9**10-element structure
    device = tmp_path / "device.yaml"
    device.write_text("image: /dev/zero\nresolution: 0.1\norigin: [0, 0, 0]\n")
    _one_line_error(device, "not a regular file")


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("image: [a]\nresolution: 0.1\norigin: [0, 0, 0]\n", "image must be"),
        ("image: a.pgm\nresolution: '0.1'\norigin: [0, 0, 0]\n", "resolution must be a number"),
        ("image: a.pgm\nresolution: true\norigin: [0, 0, 0]\n", "resolution must be a number"),
        ("image: a.pgm\nresolution: .inf\norigin: [0, 0, 0]\n", "finite"),
        ("image: a.pgm\nresolution: 0x" + "9" * 400 + "\norigin: [0, 0, 0]\n", "finite"),
        ("image: a.pgm\nresolution: 0.1\norigin: {x: 1}\n", "origin must be"),
        ("image: a.pgm\nresolution: 0.1\norigin: [0, 0x" + "9" * 4000 + ", 0]\n", "too large to show"),
        ("image: a.pgm\nresolution: 0.1\norigin: [0, a, 0]\n", "origin must be a number"),
        ("image: a.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nmode: [1]\n", "unknown mode"),
        ("image: a.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 2\n", "negate"),
        ("image: a.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nfree_thresh: 2001-01-01\n", "free_thresh"),
        ("image: 2001-13-45\nresolution: 0.1\norigin: [0, 0, 0]\n", "YAML"),
        ("[" * 5000 + "]" * 5000, "YAML"),
    ],
)
def test_yaml_fields_type_checked(tmp_path, text, needle):
    p = tmp_path / "m.yaml"
    p.write_text(text)
    with pytest.raises(pp.MapFormatError, match=needle):
        read_ros_map(p)


# ---------------------------------------------------------------------------- the cell limit
def test_cell_limit_default_and_env(monkeypatch):
    monkeypatch.delenv(limits.ENV_MAX_CELLS, raising=False)
    assert limits.max_cells() == limits.DEFAULT_MAX_CELLS == 2**28
    monkeypatch.setenv(limits.ENV_MAX_CELLS, "100")
    assert limits.max_cells() == 100
    with pytest.raises(pp.InvalidMap, match="10 x 11 = 110 cells exceeds the limit of 100"):
        pp.GridMap(np.zeros((10, 11), bool))
    pp.GridMap(np.zeros((10, 10), bool))
    with pytest.raises(pp.InvalidMap, match="limit of 5 cells"):
        limits.check_cells(2, 3, limit=5)
    for bad in ("zero", "0", "-3"):
        monkeypatch.setenv(limits.ENV_MAX_CELLS, bad)
        with pytest.raises(pp.InvalidParameter, match=limits.ENV_MAX_CELLS):
            limits.max_cells()


def test_cell_limit_before_allocation():
    """A broadcast view allocates nothing; GridMap must refuse it before copying 10**12 cells."""
    huge = np.broadcast_to(np.zeros(1, bool), (10**6, 10**6))
    with pytest.raises(pp.InvalidMap, match="exceeds the limit"):
        pp.GridMap(huge)


def test_plant_map_cell_limit():
    with pytest.raises(pp.InvalidMap, match=r"10000000000 x 10000000000 = .* exceeds the limit"):
        pp.plant_map(0, width_m=1e9, height_m=1e9)
