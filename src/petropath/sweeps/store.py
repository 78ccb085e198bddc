"""A resumable record store: one JSON line per finished trial, keyed by a stable trial id.

Records are appended (one ``write`` of one whole line, then a flush) the moment a trial finishes,
so an interrupted run loses at most the line being written. Opening the store again with
``resume=True`` reads what is there, cuts off a torn last line (a write interrupted by a kill),
and reports the ids already done; :meth:`RecordStore.add` ignores an id it already holds, so a
trial that ran twice (a retried task, a resumed run) is stored exactly once.

:func:`trial_id` makes the key from what defines a trial (never from its position in a list), so
the same trial has the same id in every run of every configuration that contains it.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

from petropath.errors import RecordStoreError
from petropath.records import to_jsonable

__all__ = ["RecordStore", "trial_id", "to_json_line"]

ID_FIELD = "trial_id"


def to_json_line(record: dict[str, Any]) -> str:
    """One record as one line of JSON (no newline inside), keys in their given order."""
    return json.dumps(to_jsonable(record), allow_nan=False)


def trial_id(definition: dict[str, Any]) -> str:
    """A stable id (16 hex digits) for the trial that ``definition`` describes.

    The definition must hold everything that decides the trial's result (planner, options, map,
    query, seeds, repeats) and nothing that varies between runs (indices, timings, hosts).
    """
    canon = json.dumps(to_jsonable(definition), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(canon.encode()).hexdigest()[:16]


class RecordStore:
    """Append-only JSONL records in ``path``, deduplicated by ``record["trial_id"]``.

    Parameters
    ----------
    path : path-like or None
        The JSONL file (created with its folder if missing); None keeps records in memory only.
    resume : bool
        Keep the records already in the file (default False: start the file afresh).
    required : tuple of str
        Fields every record read back must have (a line holding only a trial id was taken for
        a finished trial, then broke the tables).

    Raises
    ------
    RecordStoreError
        For a line that is not a JSON record with a trial id and the ``required`` fields (other
        than a torn last line), or a file that cannot be written.
    """

    def __init__(self, path: str | os.PathLike | None, *, resume: bool = False, required: tuple[str, ...] = ()):
        self.records: dict[str, dict[str, Any]] = {}
        self.required = tuple(required)
        self.torn_bytes = 0
        self.duplicates = 0  # lines of a trial already read, dropped on resume
        self._file = None
        if path is None:
            self.path = None
            return
        self.path = Path(path)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            # opened without truncating, then locked: a second run on the same folder wrote
            # every record twice (or would have emptied the file under the first)
            self._file = open(self.path, "a", encoding="utf-8")  # noqa: SIM115 (open for the store's life)
            unique = self._load() if resume else None  # before the lock: closing its own handle would release it
            self._lock()
            if not resume:
                self._file.truncate(0)
            elif unique is not None:  # a line twice (by hand, or a copy): one line per trial again
                self._file.truncate(0)
                self._file.write("".join(unique))
                self._file.flush()
                os.fsync(self._file.fileno())
        except OSError as exc:
            self.close()
            raise RecordStoreError(f"{self.path}: cannot write the record store ({exc.strerror})") from None

    def _lock(self) -> None:
        """A POSIX record lock on the file, held by this process alone: worker processes forked
        later do not inherit it (an ``flock`` they inherited kept the folder locked after the
        store closed), and it goes when the store closes its file."""
        try:
            import fcntl
        except ImportError:  # not on this platform: no lock
            return
        try:
            fcntl.lockf(self._file.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            self._file.close()
            raise RecordStoreError(
                f"{self.path}: another run is writing these records (a second sweep or experiments run with the "
                "same --out); wait for it to finish, or use another folder"
            ) from None

    def _load(self) -> list[str] | None:
        """Read the records back; the lines to keep if some trial has more than one line (its
        first is kept, as :meth:`add` keeps the first), else None."""
        data = self.path.read_bytes()
        end = data.rfind(b"\n") + 1
        if end < len(data):
            # a torn last line: the run was killed while writing it; its trial is simply redone
            self.torn_bytes = len(data) - end
            with open(self.path, "r+b") as f:
                f.truncate(end)
        keep: list[str] = []
        self.duplicates = 0
        for n, line in enumerate(data[:end].splitlines(), start=1):
            if not line.strip():
                continue
            try:
                rec = json.loads(line)
            except (ValueError, RecursionError):
                raise RecordStoreError(f"{self.path}: line {n} is not a JSON record") from None
            if not isinstance(rec, dict) or not isinstance(rec.get(ID_FIELD), str):
                raise RecordStoreError(f"{self.path}: line {n} has no {ID_FIELD!r}")
            missing = [k for k in self.required if k not in rec]
            if missing:
                raise RecordStoreError(
                    f"{self.path}: line {n} is not a whole record (no {', '.join(missing)}); delete the line to redo "
                    "its trial"
                )
            if rec[ID_FIELD] in self.records:
                self.duplicates += 1
                continue
            self.records[rec[ID_FIELD]] = rec
            keep.append(line.decode("utf-8", "replace") + "\n")
        return keep if self.duplicates else None

    def __contains__(self, tid: object) -> bool:
        return tid in self.records

    def __len__(self) -> int:
        return len(self.records)

    def add(self, record: dict[str, Any]) -> bool:
        """Append ``record`` unless its trial id is stored already; True if it was written."""
        tid = record.get(ID_FIELD)
        if not isinstance(tid, str):
            raise RecordStoreError(f"a record needs a string {ID_FIELD!r}, got {tid!r}")
        if tid in self.records:
            return False
        line = to_json_line(record) + "\n"
        if self._file is not None:
            try:
                self._file.write(line)
                self._file.flush()
            except OSError as exc:  # a full disk: named, as the open's errors are
                raise RecordStoreError(f"{self.path}: cannot write the record store ({exc.strerror or exc})") from None
        # the stored form is the JSON form, so a fresh record equals one read back on resume
        self.records[tid] = json.loads(line)
        return True

    def close(self) -> None:
        if self._file is not None and not self._file.closed:
            self._file.flush()
            os.fsync(self._file.fileno())
            self._file.close()

    def __enter__(self) -> RecordStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
