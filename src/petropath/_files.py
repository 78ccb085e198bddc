"""Output files: written only as regular files.

Opening an existing FIFO for writing blocks until a reader comes (``petropath plan --out DIR``
with a FIFO named ``DIR/result.json`` hung for ever), and a device is not a result file either.
"""

from __future__ import annotations

import errno
import os
from pathlib import Path

__all__ = ["check_writable"]


def check_writable(path: str | os.PathLike) -> Path:
    """``path`` as a :class:`Path` if it is absent or a regular file; else :class:`OSError`
    naming it (the CLI prints OSErrors as one line)."""
    p = Path(path)
    if p.exists() and not p.is_file():
        raise OSError(errno.EINVAL, "not a regular file (an output is written as one)", str(p))
    return p
