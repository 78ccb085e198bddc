"""Every CLI error is one line on the output with exit code 1 (click's CliRunner)."""

from __future__ import annotations

from click.testing import CliRunner

from petropath.cli import cli


def _fails_in_one_line(args, needle: str) -> str:
    res = CliRunner().invoke(cli, [str(a) for a in args])
    assert res.exit_code == 1, f"exit {res.exit_code}: {res.output}\n{res.exception!r}"
    lines = [ln for ln in res.output.splitlines() if ln.startswith("Error:")]
    assert len(lines) == 1 and needle in lines[0], res.output
    assert "Traceback" not in res.output
    return lines[0]


def test_huge_plant_is_refused_in_one_line():
    line = _fails_in_one_line(["plan", "--plant", 0, "--size-m", "1e9"], "exceeds the limit of")
    assert "10000000000 x 10000000000" in line


def test_unwritable_out_names_the_path(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    _fails_in_one_line(["plan", "--plant", 0, "--no-figure", "--out", blocker / "sub"], str(blocker / "sub"))
    _fails_in_one_line(["map", "generate", "--out", blocker / "plant.yaml"], str(blocker))


def test_bad_map_file_and_bad_cell_limit(tmp_path, monkeypatch):
    p = tmp_path / "m.npy"
    p.write_bytes(b"\x93NUMPY garbage")
    _fails_in_one_line(["plan", "--map", p], "m.npy")
    _fails_in_one_line(["map", "info", tmp_path / "missing.map"], "no such file")
    monkeypatch.setenv("PETROPATH_MAX_CELLS", "many")
    _fails_in_one_line(["plan", "--plant", 0], "PETROPATH_MAX_CELLS must be a positive integer")


def test_map_and_plant_together_is_one_line(tmp_path):
    _fails_in_one_line(["plan", "--plant", 0, "--map", tmp_path / "x.map"], "exactly one of --map")
