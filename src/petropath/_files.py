"""Output files: written only as regular files, and every failure to write one names it.

Opening an existing FIFO for writing blocks until a reader comes (``petropath plan --out DIR``
with a FIFO named ``DIR/result.json`` hung for ever), and a device is not a result file either.
An error raised by a write after the open (a full disk, a file size limit) names no file: the
writers run inside :func:`writing`, which raises :class:`WriteError` naming the path instead.
"""

from __future__ import annotations

import errno
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from petropath.errors import InvalidParameter, PlanningError

__all__ = ["WriteError", "check_path", "check_writable", "output_dir", "writing"]


class WriteError(OSError):
    """An output file could not be written; ``filename`` is that file (the CLI prints ``str()``:
    ``cannot write PATH: REASON``)."""

    def __str__(self) -> str:
        return f"cannot write {self.filename}: {self.strerror}"


def check_path(path: Any, what: str = "path", error: type[PlanningError] = InvalidParameter) -> Path:
    """``path`` as a :class:`Path` if it is a file name (a ``str`` or an ``os.PathLike`` of
    one), else ``error`` naming ``what`` (None, bytes and numbers raised Python's TypeError)."""
    try:
        if not isinstance(path, (str, os.PathLike)):
            raise TypeError
        return Path(path)  # a PathLike of bytes: TypeError
    except TypeError:
        raise error(f"{what} must be a file name (a str or a Path), got {type(path).__name__}", field=what) from None


def check_writable(path: str | os.PathLike) -> Path:
    """``path`` as a :class:`Path` if it is absent or a regular file; else :class:`WriteError`
    naming it (the CLI prints OSErrors as one line), or InvalidParameter (field ``path``) when it
    is not a file name (:func:`check_path`)."""
    p = check_path(path)
    if p.exists() and not p.is_file():
        raise WriteError(errno.EINVAL, "not a regular file (an output is written as one)", str(p))
    return p


def output_dir(path: str | os.PathLike) -> Path:
    """The folder ``path``, created now (with its parents) so that a command can refuse a bad
    ``--out`` before its work rather than after it (``--out /dev/null`` printed a plan's ten
    lines, then "File exists"); :class:`WriteError` naming it when it is not a folder or cannot
    be made."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise WriteError(errno.ENOTDIR, "not a folder (the results are written into one)", str(p))
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise WriteError(exc.errno, exc.strerror or str(exc), str(p)) from exc
    return p


@contextmanager
def writing(path: str | os.PathLike) -> Iterator[Path]:
    """``with writing(path) as p:`` write ``p`` (checked by :func:`check_writable`); any OSError
    raised inside becomes a :class:`WriteError` naming ``path``. A WriteError from a nested
    ``writing`` (a second file written alongside) keeps the file it names."""
    p = check_writable(path)
    try:
        yield p
    except WriteError:
        raise
    except OSError as exc:
        raise WriteError(exc.errno, exc.strerror or str(exc), str(p)) from exc
