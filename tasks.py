#!/usr/bin/env python3
"""Developer tasks that need only Python 3.11 and pip: a local venv, then the job.

    python3 tasks.py demo     # set up .venv, plan across the built-in plant map -> out/demo/
    python3 tasks.py test     # set up .venv with test extras, run the whole test suite
    python3 tasks.py bench    # set up .venv with peer planners, run benchmarks/peers.py
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parent
VENV = ROOT / ".venv"
BIN = VENV / ("Scripts" if os.name == "nt" else "bin")
PY = BIN / "python"


def sh(*cmd: str | os.PathLike) -> int:
    print("+", " ".join(map(str, cmd)), flush=True)
    return subprocess.call([str(c) for c in cmd], cwd=ROOT)


def setup(extras: str) -> None:
    if not PY.exists():
        print(f"+ creating {VENV}", flush=True)
        venv.EnvBuilder(with_pip=True).create(VENV)
    stamp = VENV / f".installed-{extras or 'base'}"
    deps = (ROOT / "pyproject.toml").stat().st_mtime
    if stamp.exists() and stamp.stat().st_mtime >= deps:
        return
    spec = f".[{extras}]" if extras else "."
    if sh(PY, "-m", "pip", "install", "--disable-pip-version-check", "-q", "-e", spec) != 0:
        sys.exit("pip install failed")
    stamp.touch()


def demo() -> int:
    setup("")
    out = ROOT / "out" / "demo"
    # the best route petropath plans for the robot: planned on the map inflated for it, corners
    # rounded, timed (trajectory.png, trajectory.csv and result.json in out/demo)
    return sh(BIN / "petropath", "plan", "--plant", "3", "--size-m", "50", "--trajectory", "--out", out)


CHROMIUM_HINT = "Chromium is missing for the browser tests: run `apt-get install -y chromium` as root"


def ensure_chromium() -> bool:
    """Debian's Chromium for the Playwright tests (Playwright's own download needs the internet)."""
    if Path("/usr/bin/chromium").exists() or shutil.which("chromium"):
        return True
    if os.name != "posix" or os.geteuid() != 0 or not shutil.which("apt-get"):
        print(CHROMIUM_HINT, file=sys.stderr)
        return False
    env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    for cmd in (["apt-get", "update", "-q"], ["apt-get", "install", "-y", "-q", "chromium"]):
        print("+", " ".join(cmd), flush=True)
        if subprocess.call(cmd, env=env, stdout=subprocess.DEVNULL) != 0:
            print(CHROMIUM_HINT, file=sys.stderr)
            return False
    return True


def test(args: list[str]) -> int:
    setup("test")
    if not ensure_chromium():
        return 1
    if sh(PY, "-m", "ruff", "check", "src", "tests", "benchmarks") != 0:
        print("ruff check failed: fix the lint errors above", file=sys.stderr)
        return 1
    rc = sh(PY, "-m", "pytest", "-n", "2", "-q", *args)
    if rc == 5:
        print("pytest collected no tests: the suite is broken", file=sys.stderr)
        return 1
    return rc


def bench(args: list[str]) -> int:
    setup("bench")
    return sh(PY, str(ROOT / "benchmarks" / "peers.py"), *args)


def main() -> int:
    if len(sys.argv) < 2 or sys.argv[1] not in ("demo", "test", "bench"):
        print(__doc__)
        return 2
    task, rest = sys.argv[1], sys.argv[2:]
    if task == "demo":
        return demo()
    if task == "test":
        return test(rest)
    return bench(rest)


if __name__ == "__main__":
    sys.exit(main())
