"""What a run records about where it ran: machine and library versions (never part of a trial's record)."""

from __future__ import annotations

import os
import platform
import sys
from pathlib import Path
from typing import Any

__all__ = ["machine", "versions"]


def machine() -> dict[str, Any]:
    """Platform, Python, CPU count and model of this machine."""
    cpu = ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"platform": platform.platform(), "python": sys.version.split()[0], "cpus": os.cpu_count(), "cpu": cpu}


def versions() -> dict[str, str]:
    """Versions of petropath and the libraries that decide its results."""
    import numba
    import numpy as np
    import scipy

    import petropath

    return {
        "petropath": petropath.__version__,
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "numba": numba.__version__,
    }
