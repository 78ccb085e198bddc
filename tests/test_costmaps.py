"""Cost layers in files: ROS costmap values (image, YAML mode: costmap) and .npy multipliers."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from click.testing import CliRunner
from PIL import Image

import petropath as pp
from petropath.cli import cli
from petropath.errors import LossyFormatWarning
from petropath.maps import costmap
from petropath.maps.formats import read_costmap_image, read_ros_map, write_costmap_image


def _cost_grid(seed: int = 0, shape=(9, 13)) -> pp.GridMap:
    rng = np.random.default_rng(seed)
    blocked = rng.random(shape) < 0.25
    cost = 1.0 + np.round(rng.random(shape) * 3.0, 3)
    return pp.GridMap(blocked, resolution_m=0.05, origin_m=(-1.0, 0.5), cost=cost)


def test_mapping_table():
    values = np.arange(256, dtype=np.uint8).reshape(16, 16)
    blocked, cost = costmap.costmap_to_cost(values, 2.0)
    flat_b, flat_c = blocked.ravel(), cost.ravel()
    assert not flat_b[:253].any() and flat_b[253:].all()  # 253 inscribed, 254 lethal, 255 unknown
    assert flat_c[0] == 1.0 and flat_c[126] == pytest.approx(2.0) and flat_c[252] == pytest.approx(3.0)
    np.testing.assert_allclose(flat_c[:253], 1.0 + 2.0 * np.arange(253) / 252)  # linear in the value
    assert np.all(flat_c[253:] == 1.0)
    relaxed_b, relaxed_c = costmap.costmap_to_cost(values, 2.0, unknown_is_blocked=False)
    assert not relaxed_b.ravel()[255] and relaxed_c.ravel()[255] == pytest.approx(3.0)
    with pytest.raises(pp.InvalidParameter, match="cost_travel_multiplier"):
        costmap.costmap_to_cost(values, -1.0)


def test_costmap_image_round_trip(tmp_path):
    g = _cost_grid(1)
    p = tmp_path / "c.png"
    k = write_costmap_image(g, p)
    assert k == pytest.approx(float(g.cost.max()) - 1.0)  # no multiplier clipped
    with Image.open(p) as im:
        values = np.asarray(im)
    assert np.all(values[g.blocked] == costmap.LETHAL) and values[~g.blocked].max() <= costmap.MAX_FREE
    back = read_costmap_image(p, resolution_m=0.05, cost_travel_multiplier=k)
    np.testing.assert_array_equal(back.blocked, g.blocked)
    np.testing.assert_allclose(back.cost, g.cost, atol=k / 504 + 1e-12)  # half a quantisation step
    assert pp.load_map(p, cost=True).has_cost


def test_ros_costmap_yaml_round_trip(tmp_path):
    g = _cost_grid(2)
    y = tmp_path / "floor.yaml"
    pp.save_map(g, y)
    meta = yaml.safe_load(y.read_text())
    assert meta["mode"] == "costmap" and meta["cost_travel_multiplier"] > 0
    back = pp.load_map(y, cost=True)
    assert back.resolution_m == g.resolution_m and back.origin_m == g.origin_m
    np.testing.assert_array_equal(back.blocked, g.blocked)
    np.testing.assert_allclose(back.cost, g.cost, atol=meta["cost_travel_multiplier"] / 504 + 1e-12)
    plain = pp.GridMap(g.blocked, resolution_m=0.05)
    pp.save_map(plain, tmp_path / "plain.yaml")
    assert yaml.safe_load((tmp_path / "plain.yaml").read_text())["mode"] == "trinary"
    with pytest.raises(pp.MapFormatError, match="mode: costmap"):
        pp.load_map(tmp_path / "plain.yaml", cost=True)


def test_cost_npy_round_trip(tmp_path):
    g = _cost_grid(3)
    p = tmp_path / "c.npy"
    pp.save_map(g, p)
    raw = np.load(p, allow_pickle=False)
    assert raw.dtype == np.float64 and np.all(np.isinf(raw[g.blocked])) and np.all(raw[~g.blocked] >= 1)
    assert pp.load_map(p, resolution_m=0.05, cost=True) == pp.GridMap(g.blocked, 0.05, cost=g.cost)
    # read back without being told: the CLI could not (it read every multiplier as an obstacle)
    assert pp.load_map(p, resolution_m=0.05) == pp.GridMap(g.blocked, 0.05, cost=g.cost)
    assert pp.load_map(p, cost=False).blocked.all()  # occupancy on request: every multiplier is non-zero
    occupancy = tmp_path / "o.npy"
    np.save(occupancy, g.blocked.astype(np.float64))  # 0.0 / 1.0: occupancy, not costs
    assert pp.load_map(occupancy) == pp.GridMap(g.blocked)
    with pytest.raises(pp.MapFormatError, match="cost must be"):
        pp.load_map(p, cost="yes")


@pytest.mark.parametrize(
    ("array", "needle"),
    [
        (np.array([[1.0, 0.5]]), "cell (x=1, y=0) has 0.5"),
        (np.array([[1.0, np.nan]]), "nan"),
        (np.array([[-np.inf, 1.0]]), "-inf"),
        (np.array([[1.0, 1e300]]), "1e+300"),
        (np.array([["a", "b"]]), "dtype"),
        (np.ones((2, 2, 2)), "2-D"),
    ],
)
def test_bad_cost_npy(tmp_path, array, needle):
    p = tmp_path / "bad.npy"
    np.save(p, array)
    with pytest.raises(pp.MapFormatError, match="bad.npy") as info:
        pp.load_map(p, cost=True)
    assert needle in str(info.value)


def test_bad_costmap_files(tmp_path):
    Image.fromarray(np.zeros((2, 2), np.uint16)).save(tmp_path / "deep.png")
    with pytest.raises(pp.MapFormatError, match="8-bit"):
        read_costmap_image(tmp_path / "deep.png")
    Image.fromarray(np.zeros((2, 2), np.uint8)).save(tmp_path / "c.pgm")
    base = "image: c.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nmode: costmap\n"
    for extra, needle in (
        ("negate: 1\n", "negate"),
        ("cost_travel_multiplier: -2\n", "cost_travel_multiplier"),
        ("cost_travel_multiplier: abc\n", "cost_travel_multiplier must be a number"),
    ):
        y = tmp_path / "m.yaml"
        y.write_text(base + extra)
        with pytest.raises(pp.MapFormatError, match=needle):
            read_ros_map(y)
    with pytest.raises(pp.MapFormatError, match="no cost layer"):
        pp.load_map(tmp_path / "x.map", cost=True)


def test_cli_caution_zones(tmp_path):
    runner = CliRunner()
    out = tmp_path / "zones.yaml"
    res = runner.invoke(cli, ["map", "generate", "--seed", "2", "--caution-zones", "4", "--out", str(out)])
    assert res.exit_code == 0, res.output
    grid = pp.load_map(out)
    assert grid.has_cost and grid == pp.plant_map(2, caution_zones=4).with_cost(grid.cost)
    res = runner.invoke(cli, ["map", "info", str(out)])
    assert res.exit_code == 0 and "cost multipliers 1..4" in res.output
    res = runner.invoke(cli, ["plan", "--map", str(out), "--caution-zones", "2"])
    assert res.exit_code == 1 and "--plant maps only" in res.output


# ---------------------------------------------------------------- 8-bit costs: exact or a warning
def test_yaml_warns_when_costs_do_not_read_back(tmp_path):
    cost = np.ones((4, 4))
    np.fill_diagonal(cost, [1.37, 2.0001, 1000.0, 1e6])
    g = pp.GridMap(np.zeros((4, 4), bool), cost=cost)
    y = tmp_path / "q.yaml"
    with pytest.warns(LossyFormatWarning) as caught:
        pp.save_map(g, y)
    (w,) = caught
    message = str(w.message)
    assert message.startswith(f"{tmp_path / 'q.pgm'}: the cost layer is written as 8-bit ROS costmap values")
    assert "largest change: cell (x=2, y=2) 1000.0 reads back as 1.0" in message
    assert ".npy keeps the cost layer exactly" in message
    assert w.filename == __file__  # the warning points at the caller's line
    assert pp.load_map(y).cost.diagonal().tolist() == [1.0, 1.0, 1.0, 1e6]  # what the warning says
    with pytest.warns(LossyFormatWarning, match=r"cell \(x=2, y=2\) 1000.0 reads back as 1.0") as caught:
        k = write_costmap_image(g, tmp_path / "c.png")
    assert caught[0].filename == __file__
    assert read_costmap_image(tmp_path / "c.png", cost_travel_multiplier=k).cost[2, 2] == 1.0


def test_exact_costs_write_silently_and_read_back_identically(tmp_path):
    import warnings

    maps = [pp.plant_map(seed, caution_zones=1 + seed % 5) for seed in range(12)]  # 0.25 steps in 2..4
    whole = np.ones((4, 4))
    np.fill_diagonal(whole, [1, 5, 50, 100])  # k = 99 read them back as 1, 4.93, 50.11, 100
    maps.append(pp.GridMap(np.zeros((4, 4), bool), cost=whole))
    for i, g in enumerate(maps):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            pp.save_map(g, tmp_path / f"m{i}.yaml")
        back = pp.load_map(tmp_path / f"m{i}.yaml")
        np.testing.assert_array_equal(back.cost, g.cost)  # bit for bit
        assert costmap.quantisation_change(g.blocked, g.cost, costmap.travel_multiplier_for(g.cost)) is None


def test_travel_multiplier_never_clips_and_keeps_the_default_for_inexact_costs():
    rng = np.random.default_rng(0)
    cost = 1.0 + np.round(rng.random((9, 13)) * 3.0, 3)  # not representable in any 253 levels
    assert costmap.travel_multiplier_for(cost) == float(cost.max()) - 1.0
    for top in (1.5, 2.25, 3.75, 17.0, 64.0):
        c = np.arange(1.0, top + 0.125, 0.25)[None]
        k = costmap.travel_multiplier_for(c)
        assert k >= max(2.0, top - 1.0)
        assert costmap.quantisation_change(np.zeros(c.shape, bool), c, k) is None
