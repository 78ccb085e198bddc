"""Every CLI error is one line on the output with exit code 1 (click's CliRunner)."""

from __future__ import annotations

from click.testing import CliRunner

from petropath.cli import cli


def _invoke(args):
    return CliRunner().invoke(cli, [str(a) for a in args])


def _fails_in_one_line(args, needle: str) -> str:
    res = _invoke(args)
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


# ------------------------------------------------------------------ the default query of a plant map
def test_default_query_of_a_tiny_plant_map_is_free_and_connected():
    # 10 x 10 cells at 5 cm: the robot stands 4 cells in, and a shape buried the corner (1, 1)
    res = _invoke(["plan", "--plant", 0, "--size-m", 0.5, "--resolution-m", 0.05, "--no-figure"])
    assert res.exit_code == 0, res.output
    assert "success" in res.output and "(1, 1) -> (9, 9)" in res.output


def test_a_blocked_default_query_names_the_option(tmp_path):
    m = tmp_path / "walled.map"
    m.write_text("type octile\nheight 4\nwidth 4\nmap\n@@@@\n@..@\n@..@\n@@@@\n")
    _fails_in_one_line(["plan", "--map", m], "the default goal (3, 3) is inside an obstacle on this map: give --goal")
    res = _invoke(["plan", "--map", m, "--goal", 2, 2])  # a query given is planned as it is
    assert res.exit_code == 0, res.output


# ------------------------------------------------------------------ a lossy map format warns in one line
def test_lossy_map_format_warns_in_one_line_on_stderr(tmp_path, monkeypatch):
    import warnings

    from petropath import cli as cli_module

    with warnings.catch_warnings():
        warnings.simplefilter("always")
        monkeypatch.setattr(warnings, "showwarning", cli_module._one_line_warning)  # as main() sets it
        res = _invoke(["map", "generate", "--caution-zones", 2, "--out", tmp_path / "p.png"])
    assert res.exit_code == 0, res.output
    lines = res.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("warning: "), res.stderr
    assert "not written: the cost layer, the resolution (0.1 m per cell" in lines[0]
    assert ".yaml keeps all of it (costs as 8-bit levels); .npy keeps the cost layer exactly" in lines[0]
    assert (tmp_path / "p.png").exists()


# ------------------------------------------------------------------ sweep: one line, no banner before it
def test_sweep_error_after_the_spec_is_read_prints_no_banner(tmp_path):
    spec = tmp_path / "tiny.yaml"
    spec.write_text("name: tiny\nplanners:\n  - planner: astar\nmaps:\n  - plant: {seeds: [0], size_m: 2}\n")
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    res = _invoke(["sweep", spec, "--out", blocker / "sub", "--jobs", 1, "--no-progress"])
    assert res.exit_code == 1, res.output
    assert res.stderr.splitlines() == [f"Error: {blocker / 'sub' / 'records.jsonl'}: cannot write the record store "
                                       "(Not a directory)"], res.stderr  # fmt: skip
    assert "trials on" not in res.output
    ok = _invoke(["sweep", spec, "--out", tmp_path / "ok", "--jobs", 1, "--no-progress"])
    assert ok.exit_code == 0 and ok.stderr.startswith("tiny: 1 trials on "), ok.output  # the banner when it runs


# ------------------------------------------------------------------ every write error names its file
def _with_file_size_limit(limit: int, args):
    """Invoke with RLIMIT_FSIZE: a write past it fails after the open (EFBIG, an OSError naming no file)."""
    import resource

    soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    resource.setrlimit(resource.RLIMIT_FSIZE, (limit, hard))
    try:
        return _invoke(args)
    finally:
        resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))


def test_write_errors_after_the_open_name_the_file(tmp_path):
    _invoke(["plan", "--plant", 0, "--no-figure"])  # compiled and cached before the limit
    for limit, args, target in (
        (512, ["plan", "--plant", 0, "--no-figure", "--out", tmp_path / "o"], tmp_path / "o" / "result.json"),
        (2048, ["map", "generate", "--out", tmp_path / "m.map"], tmp_path / "m.map"),
        (2048, ["map", "generate", "--out", tmp_path / "m.yaml"], tmp_path / "m.pgm"),  # Pillow truncated it silently
        (20_000, ["plan", "--plant", 0, "--out", tmp_path / "f"], tmp_path / "f" / "plan.png"),  # 9 kB json, 39 kB png
    ):
        res = _with_file_size_limit(limit, args)
        assert res.exit_code == 1, (args, res.output)
        assert res.stderr.splitlines() == [f"Error: cannot write {target}: File too large"], res.stderr


def test_writing_to_a_device_names_the_file(tmp_path):
    full = tmp_path / "full.png"
    full.symlink_to("/dev/full")  # savefig wrote into it: "Error: No space left on device"
    _fails_in_one_line(["view", "--plant", 0, "--save", full], f"cannot write {full}: not a regular file")
    spec = tmp_path / "tiny.yaml"
    spec.write_text("name: tiny\nplanners:\n  - planner: astar\nmaps:\n  - plant: {seeds: [0], size_m: 2}\n")
    (tmp_path / "sw").mkdir()
    (tmp_path / "sw" / "run.json").symlink_to("/dev/full")
    _fails_in_one_line(
        ["sweep", spec, "--out", tmp_path / "sw", "--jobs", 1, "--no-progress"],
        f"cannot write {tmp_path / 'sw' / 'run.json'}: not a regular file",
    )


# ------------------------------------------------------------------ a Li & Lim file without tasks
def test_lilim_header_only_says_it_has_no_tasks(tmp_path):
    f = tmp_path / "lc-empty.txt"
    f.write_text("25\t200\t1\n\n")  # was "mission must be a mapping, got str" (read as YAML)
    _fails_in_one_line(
        ["mission", f, "--out", tmp_path / "o"], f"{f}: the Li & Lim file has only its header line: no depot and no"
    )
    f.write_text("25\t200\t1\n0\t40\t50\t0\t0\t1236\t0\t0\t0\n")
    _fails_in_one_line(["mission", f, "--out", tmp_path / "o"], f"{f}: the Li & Lim file has a depot line but no tasks")


def test_a_bad_inflation_names_the_option(tmp_path):
    # the library's message named its own parameter (radius_m), not the option the user typed
    for value in ("nan", "-1", "inf"):
        _fails_in_one_line(["plan", "--plant", 1, "--inflate-m", value, "--out", tmp_path / "o"], "--inflate-m must be")
    src = tmp_path / "a.npy"
    assert _invoke(["map", "generate", "--out", src]).exit_code == 0
    _fails_in_one_line(["map", "convert", src, tmp_path / "b.npy", "--inflate-m", "nan"], "--inflate-m must be")


def test_an_out_that_is_not_a_folder_is_refused_before_the_work(tmp_path):
    # `plan --out /dev/null` printed the plan's ten lines, then "File exists"
    import os

    afile = tmp_path / "a-fifo"  # neither a folder nor a regular file (click refuses those itself)
    os.mkfifo(afile)
    route = ["route", "--plant", 0, "--stop", 5, 5, "--stop", 90, 90]
    for cmd in (["plan", "--plant", 0], ["simulate", "--plant", 0, "--temporary", 0], route):
        res = _invoke([*cmd, "--out", afile])
        assert res.exit_code == 1 and res.output.strip().splitlines() == [
            f"Error: cannot write {afile}: not a folder (the results are written into one)"
        ], res.output
