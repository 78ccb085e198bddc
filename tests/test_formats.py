"""Map and scenario files: Moving AI, images, ROS YAML, .npy."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

import petropath as pp
from helpers import DATA_DIR, MOVINGAI_MAPS
from petropath.errors import LossyFormatWarning, MapFormatError
from petropath.maps.formats import (
    map_cells,
    read_image_map,
    read_movingai_map,
    read_movingai_scen,
    read_ros_map,
    write_movingai_map,
    write_ros_map,
)


def raw_movingai(path: Path) -> tuple[int, int, list[str]]:
    """Independent parse: (height, width, rows) from the file's bytes."""
    text = path.read_bytes().decode("ascii").replace("\r\n", "\n")
    lines = text.split("\n")
    h = int(lines[1].split()[1])
    w = int(lines[2].split()[1])
    return h, w, lines[4 : 4 + h]


def small_grid(seed=0, shape=(9, 13), density=0.3, **kw) -> pp.GridMap:
    rng = np.random.default_rng(seed)
    return pp.GridMap(rng.random(shape) < density, **kw)


# ---------------------------------------------------------------- Moving AI maps
@pytest.mark.parametrize("name", MOVINGAI_MAPS)
def test_read_every_test_map(name, movingai_map):
    g = movingai_map(name)
    h, w, rows = raw_movingai(DATA_DIR / name)
    assert g.shape == (h, w)
    assert g.name == name.removesuffix(".map")
    assert g.resolution_m == 1.0
    passable = sum(sum(c in ".GS" for c in r) for r in rows)
    assert int((~g.blocked).sum()) == passable
    assert 0 < passable < h * w
    # spot-check every cell of a few rows against the raw text
    for y in (0, h // 2, h - 1):
        assert [c not in ".GS" for c in rows[y]] == g.blocked[y].tolist()


EXPECTED_SHAPES = {
    "32room_000.map": (512, 512),
    "Berlin_0_256.map": (256, 256),
    "arena.map": (49, 49),
    "maze512-32-9.map": (512, 512),
    "random512-10-0.map": (512, 512),
}


def test_known_dimensions(movingai_map):
    assert set(EXPECTED_SHAPES) == set(MOVINGAI_MAPS)
    for name, shape in EXPECTED_SHAPES.items():
        assert movingai_map(name).shape == shape
    # random512-10-0 is about 10% blocked
    assert 0.07 < movingai_map("random512-10-0.map").blocked.mean() < 0.13


def test_berlin_has_crlf_and_reads(movingai_map):
    assert b"\r\n" in (DATA_DIR / "Berlin_0_256.map").read_bytes()
    g = movingai_map("Berlin_0_256.map")
    assert g.shape == (256, 256)


def test_crlf_equals_lf(tmp_path):
    lf = (DATA_DIR / "arena.map").read_bytes()
    assert b"\r\n" not in lf
    crlf = tmp_path / "arena_crlf.map"
    crlf.write_bytes(lf.replace(b"\n", b"\r\n"))
    a = read_movingai_map(DATA_DIR / "arena.map")
    b = read_movingai_map(crlf)
    np.testing.assert_array_equal(a.blocked, b.blocked)
    # and the reverse for Berlin
    berlin_lf = tmp_path / "berlin_lf.map"
    berlin_lf.write_bytes((DATA_DIR / "Berlin_0_256.map").read_bytes().replace(b"\r\n", b"\n"))
    np.testing.assert_array_equal(
        read_movingai_map(berlin_lf).blocked, read_movingai_map(DATA_DIR / "Berlin_0_256.map").blocked
    )


def test_terrain_characters(tmp_path):
    p = tmp_path / "t.map"
    p.write_text("type octile\nheight 2\nwidth 4\nmap\n.GS@\nOTW.\n")
    g = read_movingai_map(p)
    assert g.blocked.tolist() == [[False, False, False, True], [True, True, True, False]]


@pytest.mark.parametrize("name", MOVINGAI_MAPS)
def test_movingai_write_read_round_trip(name, movingai_map, tmp_path):
    g = movingai_map(name)
    out = tmp_path / name
    write_movingai_map(g, out)
    back = read_movingai_map(out)
    np.testing.assert_array_equal(back.blocked, g.blocked)
    text = out.read_text()
    assert text.startswith(f"type octile\nheight {g.height}\nwidth {g.width}\nmap\n")
    assert set(text.split("map\n", 1)[1]) <= {".", "@", "\n"}


def test_save_load_map_suffix(tmp_path):
    g = small_grid(1)
    save_map_path = tmp_path / "x.map"
    pp.save_map(g, save_map_path)
    back = pp.load_map(save_map_path, resolution_m=0.25)
    np.testing.assert_array_equal(back.blocked, g.blocked)
    assert back.resolution_m == 0.25


def _arena_lines() -> list[str]:
    return (DATA_DIR / "arena.map").read_text().split("\n")


@pytest.mark.parametrize(
    ("mutate", "needle"),
    [
        (lambda ls: ls[:20], "height 49"),  # truncated: too few rows
        (lambda ls: ls[:4] + [ls[4][:30]] + ls[5:], "row 0"),  # short row
        (lambda ls: ls[:2], "too short"),
        (lambda ls: ["type octile", "height x", "width 49", "map", *ls[4:]], "integers"),
        (lambda ls: ["type octile", "height 49", "width 49", "mapp", *ls[4:]], "line 4"),
        (lambda ls: ["type octile", "width 49", "height 49 extra", "map", *ls[4:]], "header line 3"),
        (lambda ls: ["type octile", "height 49", "size 49", "map", *ls[4:]], "width"),
        (lambda ls: ["type octile", "height 0", "width 49", "map", *ls[4:]], "positive"),
        (lambda ls: ls[:4] + ["?" * 49] + ls[5:], "unknown map characters"),
    ],
)
def test_malformed_movingai_map(tmp_path, mutate, needle):
    p = tmp_path / "broken.map"
    p.write_text("\n".join(mutate(_arena_lines())))
    with pytest.raises(pp.MapFormatError) as info:
        read_movingai_map(p)
    msg = str(info.value)
    assert needle in msg, msg
    assert "broken.map" in msg


def test_missing_and_binary_files(tmp_path):
    with pytest.raises(pp.MapFormatError, match="no such file"):
        read_movingai_map(tmp_path / "nope.map")
    bad = tmp_path / "bin.map"
    bad.write_bytes(b"type octile\n\xff\xfe\n")
    with pytest.raises(pp.MapFormatError, match="ASCII"):
        read_movingai_map(bad)


@pytest.mark.parametrize("ch", ["\x0b", "\x0c", "\x1c", "\x1d", "\x1e"])
def test_movingai_control_characters_are_unknown_cells_not_line_ends(tmp_path, ch):
    p = tmp_path / "ff.map"
    p.write_bytes(f"type octile\nheight 2\nwidth 3\nmap\n...{ch}...\n".encode("ascii"))
    with pytest.raises(pp.MapFormatError, match="unknown map characters") as info:
        read_movingai_map(p)  # str.splitlines() split this one row in two: a 2 x 3 map of free cells
    assert repr(ch)[1:-1] in str(info.value) and "ff.map" in str(info.value)


@pytest.mark.parametrize("end", ["\n", "\r\n", "\r"])
def test_movingai_rows_end_in_lf_crlf_or_cr(tmp_path, end):
    p = tmp_path / "m.map"
    p.write_bytes(("type octile\nheight 2\nwidth 3\nmap\n" + end.join([".@.", "@.."]) + end).encode("ascii"))
    assert read_movingai_map(p).blocked.tolist() == [[False, True, False], [True, False, False]]


def test_movingai_header_line_too_long(tmp_path):
    p = tmp_path / "long.map"
    p.write_text("type octile" + " " * 300 + "\nheight 2\nwidth 3\nmap\n...\n...\n")
    with pytest.raises(pp.MapFormatError, match=r"long.map: header line 1 is longer than 256 bytes"):
        read_movingai_map(p)
    with pytest.raises(pp.MapFormatError, match="header line 1 is longer"):
        map_cells(p)
    p.write_text("type octile" + " " * 244 + "\nheight 2\nwidth 3\nmap\n...\n...\n")  # 256 bytes with its LF
    assert read_movingai_map(p).shape == (2, 3)


# ---------------------------------------------------------------- scenarios
@pytest.mark.parametrize("name", MOVINGAI_MAPS)
def test_scen_parsing(name, movingai_scen, movingai_map):
    scen = movingai_scen(name)
    lines = (DATA_DIR / f"{name}.scen").read_text().splitlines()
    assert lines[0].split()[0] == "version"
    body = [ln for ln in lines[1:] if ln.strip()]
    assert len(scen) == len(body)
    g = movingai_map(name)
    for s, line in zip(scen, body, strict=True):
        cols = line.split()
        assert s.map_name == name  # folder prefixes stripped
        assert (s.width, s.height) == (g.width, g.height)
        assert s.start == (int(cols[4]), int(cols[5])) and s.goal == (int(cols[6]), int(cols[7]))
        assert s.optimal_length == float(cols[8])
        assert s.bucket == int(cols[0]) == math.floor(s.optimal_length / 4)
        assert g.is_free(s.start) and g.is_free(s.goal)


def test_scen_prefix_stripped(movingai_scen):
    raw = (DATA_DIR / "32room_000.map.scen").read_text().splitlines()[1]
    assert raw.split()[1] == "maps/rooms/32room_000.map"
    assert movingai_scen("32room_000.map")[0].map_name == "32room_000.map"
    assert movingai_scen("32room_000.map")[0] == pp.Scenario(
        1, "32room_000.map", 512, 512, (479, 146), (477, 142), 4.82843
    )


def test_scen_spaces_and_version_1_0(tmp_path):
    p = tmp_path / "x.map.scen"
    p.write_text("version 1.0\n0 maps\\dao\\x.map 5 4 0 0 4 3 5.24264069\n\n3   y.map  5 4 1 1 2 2   1.41421\n")
    scen = read_movingai_scen(p)
    assert [s.map_name for s in scen] == ["x.map", "y.map"]
    assert scen[0].width == 5 and scen[0].height == 4 and scen[0].goal == (4, 3)
    assert scen[1].optimal_length == pytest.approx(1.41421)


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("", "version"),
        ("vers 1\n", "version"),
        ("version 1\n0 a.map 5 5 0 0 1\n", "line 2 has 7 columns"),
        ("version 1\n0 a.map 5 5 0 0 1 1 x\n", "non-numeric"),
        ("version 1\n0 a.map 5 5 0 0 1 1 -2\n", "optimal length"),
        # a start or goal off the line's own map (was loaded, and failed only when planned)
        ("version 1\n0\tx.map\t3\t3\t-5\t0\t99\t2\t1.0\n", r"line 2 has its start \(-5, 0\) off its own 3 x 3"),
        ("version 1\n0 x.map 3 3 0 0 2 3 1.0\n", r"line 2 has its goal \(2, 3\) off"),
        ("version 1\n0 x.map 0 3 0 0 0 0 1.0\n", "0 x 3 cells"),
    ],
)
def test_bad_scen(tmp_path, text, needle):
    p = tmp_path / "bad.map.scen"
    p.write_text(text)
    with pytest.raises(pp.MapFormatError, match=needle):
        read_movingai_scen(p)


def test_scen_path_must_be_a_file_name():
    with pytest.raises(pp.MapFormatError, match="path must be a file name"):
        read_movingai_scen(None)


# ---------------------------------------------------------------- images
@pytest.mark.parametrize("suffix", [".png", ".pgm", ".bmp"])
def test_image_round_trip(tmp_path, suffix):
    g = small_grid(2)
    p = tmp_path / f"m{suffix}"
    pp.save_map(g, p)
    back = pp.load_map(p, resolution_m=0.05)
    np.testing.assert_array_equal(back.blocked, g.blocked)
    assert back.resolution_m == 0.05
    with Image.open(p) as im:
        assert im.size == (g.width, g.height)  # row 0 is the top row, x the column


def test_image_threshold(tmp_path):
    values = np.array([[0, 100, 127, 128, 200, 255]], np.uint8)
    p = tmp_path / "g.png"
    Image.fromarray(values).save(p)
    assert read_image_map(p).blocked.tolist() == [[True, True, True, False, False, False]]
    assert read_image_map(p, threshold=0.8).blocked.tolist() == [[True, True, True, True, True, False]]
    assert read_image_map(p, threshold=0.2).blocked.tolist() == [[True, False, False, False, False, False]]
    assert read_image_map(p, negate=True).blocked.tolist() == [[False, False, False, True, True, True]]
    assert pp.load_map(p, threshold=0.8).blocked.tolist() == [[True, True, True, True, True, False]]
    for bad in (0.0, 1.0, 1.5):
        with pytest.raises(pp.MapFormatError, match="threshold"):
            read_image_map(p, threshold=bad)


def test_rgb_image(tmp_path):
    rgb = np.zeros((2, 2, 3), np.uint8)
    rgb[0, 0] = (255, 255, 255)
    rgb[1, 1] = (200, 220, 210)
    p = tmp_path / "c.png"
    Image.fromarray(rgb).save(p)
    assert pp.load_map(p).blocked.tolist() == [[False, True], [True, False]]


def test_sixteen_bit_image_uses_full_scale(tmp_path):
    # A 16-bit image whose brightest pixel is 20000 of 65535 is dark everywhere (< 50 %): all
    # obstacles at the default threshold. Brightness must not be relative to the image's maximum.
    p = tmp_path / "dark16.png"
    Image.fromarray(np.array([[0, 10000, 20000]], np.uint16)).save(p)
    with Image.open(p) as im:
        assert im.mode.startswith("I")
    assert read_image_map(p).blocked.tolist() == [[True, True, True]]


def test_unreadable_image(tmp_path):
    p = tmp_path / "junk.png"
    p.write_bytes(b"not an image")
    with pytest.raises(pp.MapFormatError, match="junk.png"):
        pp.load_map(p)
    with pytest.raises(pp.MapFormatError, match="no such file"):
        pp.load_map(tmp_path / "missing.png")


# ---------------------------------------------------------------- ROS YAML + PGM
def test_ros_round_trip(tmp_path):
    g = small_grid(3, resolution_m=0.05, origin_m=(-1.5, 2.25))
    y = tmp_path / "floor.yaml"
    pgm = write_ros_map(g, y)
    assert pgm == tmp_path / "floor.pgm" and pgm.exists()
    meta = yaml.safe_load(y.read_text())
    assert meta["image"] == "floor.pgm"
    assert meta["resolution"] == pytest.approx(0.05)
    assert meta["origin"] == pytest.approx([-1.5, 2.25, 0.0])
    back = read_ros_map(y)
    assert back == g  # blocked, resolution and origin
    assert back.name == "floor"
    loaded = pp.load_map(y)
    assert loaded == g
    with pytest.raises(pp.MapFormatError, match="resolution"):
        pp.load_map(y, resolution_m=0.1)
    assert pp.load_map(y, resolution_m=0.05) == g


PIXELS = np.array([[0, 50, 100, 128, 200, 255], [255, 255, 255, 255, 255, 255]], np.uint8)


def _write_ros(tmp_path, **meta) -> Path:
    Image.fromarray(PIXELS).save(tmp_path / "img.pgm")
    y = tmp_path / "m.yaml"
    base = {"image": "img.pgm", "resolution": 0.2, "origin": [-2.5, 3.0, 0.0]}
    base.update(meta)
    y.write_text(yaml.safe_dump(base))
    return y


def _trinary(v: np.ndarray, negate: bool, occ: float, free: float):
    p = v / 255.0 if negate else (255 - v) / 255.0
    occupied = p > occ
    unknown = ~occupied & ~(p < free)
    return occupied, unknown


def test_ros_negate_thresholds_origin(tmp_path):
    y = _write_ros(tmp_path, negate=1, occupied_thresh=0.7, free_thresh=0.3)
    g = read_ros_map(y)
    # negate: p = v / 255 -> 0, .196, .392, .502, .784, 1 in the first row
    assert g.blocked[0].tolist() == [False, False, True, True, True, True]  # unknown counts as blocked
    assert g.blocked[1].all()  # white is occupied when negated
    relaxed = read_ros_map(y, unknown_is_blocked=False)
    assert relaxed.blocked[0].tolist() == [False, False, False, False, True, True]
    occupied, unknown = _trinary(PIXELS.astype(float), True, 0.7, 0.3)
    np.testing.assert_array_equal(g.blocked, occupied | unknown)
    np.testing.assert_array_equal(relaxed.blocked, occupied)
    assert unknown[0].tolist() == [False, False, True, True, False, False]
    # origin is the lower-left corner of the image, y up
    assert g.resolution_m == pytest.approx(0.2)
    assert g.origin_m == pytest.approx((-2.5, 3.0))
    assert g.cell_to_world((0, 1)) == pytest.approx((-2.4, 3.1))
    assert g.cell_to_world((5, 0)) == pytest.approx((-2.5 + 1.1, 3.3))
    assert g.world_to_cell((-2.45, 3.05)) == (0, 1)


def test_ros_default_trinary(tmp_path):
    y = _write_ros(tmp_path)
    g = read_ros_map(y)
    # p = (255 - v) / 255 -> 1, .804, .608, .498, .216, 0; occupied > .65, free < .196
    assert g.blocked[0].tolist() == [True, True, True, True, True, False]
    assert read_ros_map(y, unknown_is_blocked=False).blocked[0].tolist() == [True, True, False, False, False, False]
    assert not g.blocked[1].any()


@pytest.mark.parametrize(
    ("meta", "needle"),
    [
        ({"origin": [0.0, 0.0, 0.5]}, "yaw"),
        ({"origin": [0.0, 0.0]}, "origin"),
        ({"resolution": 0}, "resolution"),
        ({"resolution": -1}, "resolution"),
        ({"free_thresh": 0.8, "occupied_thresh": 0.5}, "free_thresh"),
        ({"mode": "fancy"}, "mode"),
        ({"negate": "yes"}, "numbers"),
    ],
)
def test_ros_bad_yaml(tmp_path, meta, needle):
    y = _write_ros(tmp_path, **meta)
    with pytest.raises(pp.MapFormatError, match=needle):
        read_ros_map(y)


def test_ros_missing_keys_and_bad_yaml(tmp_path):
    y = tmp_path / "a.yaml"
    y.write_text(yaml.safe_dump({"image": "x.pgm", "resolution": 0.1}))
    with pytest.raises(pp.MapFormatError, match="origin"):
        read_ros_map(y)
    y.write_text("[1, 2")
    with pytest.raises(pp.MapFormatError, match="YAML"):
        read_ros_map(y)
    y.write_text("- 1\n- 2\n")
    with pytest.raises(pp.MapFormatError, match="mapping"):
        read_ros_map(y)
    with pytest.raises(pp.MapFormatError, match="no such file"):
        read_ros_map(tmp_path / "none.yaml")


def _write_image_yaml(tmp_path, pixels: np.ndarray, image: str = "img.png", **meta) -> Path:
    Image.fromarray(pixels).save(tmp_path / image)
    y = tmp_path / "m.yaml"
    y.write_text(yaml.safe_dump({"image": image, "resolution": 0.1, "origin": [0.0, 0.0, 0.0], **meta}))
    return y


RAW = np.array([[0, 19, 20, 65, 66, 100, 101, 255]], np.uint8)


@pytest.mark.parametrize("image", ["img.pgm", "img.png"])
def test_ros_raw_mode_reads_pixel_values_as_occupancy_percent(tmp_path, image):
    y = _write_image_yaml(tmp_path, RAW, image, mode="raw")
    # p = v / 100 -> 0, .19, .2, .65, .66, 1, unknown, unknown; free below .196, occupied above .65
    assert read_ros_map(y).blocked[0].tolist() == [False, False, True, True, True, True, True, True]
    relaxed = read_ros_map(y, unknown_is_blocked=False)
    assert relaxed.blocked[0].tolist() == [False, False, False, False, True, True, False, False]
    y = _write_image_yaml(tmp_path, np.array([[0, 100]], np.uint8), image, mode="raw")
    assert pp.load_map(y).blocked[0].tolist() == [False, True]  # read as trinary: both dark, all blocked


def test_ros_raw_mode_refuses_what_ros_reads_two_ways(tmp_path):
    y = _write_image_yaml(tmp_path, RAW, mode="raw", negate=1)
    with pytest.raises(pp.MapFormatError, match="negate: 1 with mode: raw"):
        read_ros_map(y)
    y = _write_image_yaml(tmp_path, np.zeros((2, 2, 3), np.uint8), mode="raw")
    with pytest.raises(pp.MapFormatError, match="mode: raw .* 8-bit gray .* got Pillow mode RGB"):
        read_ros_map(y)
    y = _write_image_yaml(tmp_path, np.zeros((2, 2), np.uint16), mode="raw")
    with pytest.raises(pp.MapFormatError, match="8-bit gray"):
        read_ros_map(y)


def test_ros_scale_mode_is_trinary_with_transparent_pixels_unknown(tmp_path):
    y = _write_ros(tmp_path, mode="scale")  # an opaque gray image: the same cells as trinary
    assert read_ros_map(y) == read_ros_map(_write_ros(tmp_path))
    gray = np.array([0, 128, 255, 255, 0], np.uint8)
    alpha = np.array([255, 255, 255, 0, 128], np.uint8)
    la = np.stack([gray, alpha], axis=-1)[None]
    y = _write_image_yaml(tmp_path, la, mode="scale")
    # p = 1, .498, 0, 0, 1: occupied, in between, free, then two pixels that are not opaque (unknown)
    assert read_ros_map(y).blocked[0].tolist() == [True, True, False, True, True]
    assert read_ros_map(y, unknown_is_blocked=False).blocked[0].tolist() == [True, False, False, False, False]
    y = _write_image_yaml(tmp_path, la, mode="trinary")  # trinary ignores alpha
    assert read_ros_map(y).blocked[0].tolist() == [True, True, False, False, True]


@pytest.mark.parametrize("mode", ["trinary", "costmap"])
def test_ros_origin_out_of_range_is_a_map_format_error(tmp_path, mode):
    y = _write_image_yaml(tmp_path, np.zeros((2, 2), np.uint8), mode=mode, origin=[1e308, 0, 0])
    with pytest.raises(pp.MapFormatError, match=r"m.yaml: origin: origin_m must be within") as info:
        pp.load_map(y)
    assert info.value.field == "origin"


# ---------------------------------------------------------------- .npy and suffixes
def test_npy_round_trip(tmp_path):
    g = small_grid(4)
    p = tmp_path / "m.npy"
    pp.save_map(g, p)
    assert np.load(p).dtype == bool
    back = pp.load_map(p, resolution_m=0.1)
    np.testing.assert_array_equal(back.blocked, g.blocked)
    assert back.resolution_m == 0.1 and back.name == "m"
    np.save(tmp_path / "ints.npy", g.blocked.astype(np.int32) * 7)
    np.testing.assert_array_equal(pp.load_map(tmp_path / "ints.npy").blocked, g.blocked)


def test_npy_bad(tmp_path):
    np.save(tmp_path / "three.npy", np.zeros((2, 2, 2)))
    with pytest.raises(pp.MapFormatError, match="2-D"):
        pp.load_map(tmp_path / "three.npy")
    (tmp_path / "junk.npy").write_bytes(b"garbage")
    with pytest.raises(pp.MapFormatError, match="junk.npy"):
        pp.load_map(tmp_path / "junk.npy")


def test_unknown_suffix(tmp_path):
    g = small_grid(5)
    with pytest.raises(pp.MapFormatError, match=r"\.txt"):
        pp.load_map(tmp_path / "m.txt")
    with pytest.raises(pp.MapFormatError, match=r"\.csv"):
        pp.save_map(g, tmp_path / "m.csv")
    assert not (tmp_path / "m.csv").exists()


@pytest.mark.parametrize("res", [0, -1.0, float("nan")])
def test_load_map_bad_resolution(tmp_path, res):
    p = tmp_path / "m.npy"
    np.save(p, np.zeros((3, 3), bool))
    with pytest.raises(pp.InvalidMap):
        pp.load_map(p, resolution_m=res)


# ---------------------------------------------------------------- lossy formats say what they drop
KEEPS_ALL = ".yaml keeps all of it (costs as 8-bit levels); .npy keeps the cost layer exactly"


@pytest.mark.parametrize(
    ("suffix", "lost", "keeps"),
    [
        (".png", "the cost layer, the resolution (0.25 m per cell", KEEPS_ALL),
        (".pgm", "the cost layer, the resolution (0.25 m per cell", KEEPS_ALL),
        (".map", "the cost layer, the resolution (0.25 m per cell", KEEPS_ALL),
        (".npy", "the resolution (0.25 m per cell", ".yaml keeps all of it)"),
    ],
)
def test_save_map_warns_what_a_format_does_not_keep(tmp_path, suffix, lost, keeps):
    g = small_grid(4, resolution_m=0.25, origin_m=(1.5, -2.0))
    g = pp.GridMap(g.blocked, 0.25, (1.5, -2.0), cost=np.where(g.blocked, 1.0, 2.5))
    p = tmp_path / f"m{suffix}"
    with pytest.warns(LossyFormatWarning) as caught:
        pp.save_map(g, p)
    (message,) = [str(w.message) for w in caught]
    assert message.startswith(f"{p}: a {suffix} map stores ") and f"not written: {lost}" in message
    assert "the origin (1.5, -2) m" in message and keeps in message
    np.testing.assert_array_equal(pp.load_map(p).blocked, g.blocked)  # written all the same


def test_save_map_is_silent_when_nothing_is_lost(tmp_path):
    import warnings

    plain = small_grid(5)  # 1 m per cell at (0, 0), no cost layer: what a .map or .png reads back as
    costly = pp.GridMap(plain.blocked, 0.1, (3.0, 4.0), cost=np.where(plain.blocked, 1.0, 3.0))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for suffix in (".map", ".png", ".pgm", ".npy", ".yaml"):
            pp.save_map(plain, tmp_path / f"plain{suffix}")
        pp.save_map(costly, tmp_path / "costly.yaml")  # ROS YAML keeps the resolution, origin and costs


def test_an_ambiguous_float_npy_is_refused_not_guessed(tmp_path):
    # one multiplier below 1 made a cost layer read as occupancy: every cell blocked, silently
    path = tmp_path / "c.npy"
    np.save(path, np.array([[1.0, 1.5], [0.99, 1.0]]))
    with pytest.raises(MapFormatError, match=r"smallest 0.99\) is neither an occupancy grid"):
        pp.load_map(path)
    assert pp.load_map(path, cost=False).blocked.all()  # asked for: non-zero is blocked
    np.save(path, np.array([[0.0, 1.0], [1.0, 0.0]]))  # a float occupancy grid still loads
    assert pp.load_map(path).blocked.tolist() == [[False, True], [True, False]]
