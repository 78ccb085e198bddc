"""Validation helpers shared by every parameter dataclass."""

from __future__ import annotations

import math
import reprlib
from typing import Any

import numpy as np

from petropath.errors import InvalidParameter

__all__ = ["check_number", "show", "MAX_INT"]

#: the largest integer parameter check_number accepts unless told otherwise
MAX_INT = 2**62


def check_number(
    name: str,
    value: Any,
    *,
    lo: float | None = None,
    hi: float | None = None,
    lo_open: bool = False,
    integer: bool = False,
    allow_none: bool = False,
) -> Any:
    """Validate one numeric parameter; raise InvalidParameter with the allowed range.

    Booleans (Python's and numpy's) are not numbers here. Integers are at most ``2**62`` unless
    ``hi`` says otherwise, so that compiled code can hold them (``2**63`` overflowed a kernel's
    int64 argument with a raw OverflowError)."""
    if value is None and allow_none:
        return None
    if integer and hi is None:
        hi = MAX_INT
    top = "inf" if hi is None else ("2**62" if hi == MAX_INT else hi)
    rng = f"{'(' if lo_open else '['}{'-inf' if lo is None else lo}, {top}]"
    kind = "an integer" if integer else "a number"
    try:
        if isinstance(value, (bool, np.bool_, str)):
            raise TypeError
        if integer and isinstance(value, (int, np.integer)):
            if (lo is not None and (value < lo or (lo_open and value == lo))) or value > hi:  # exact, no float
                raise InvalidParameter(f"{name} must be {kind} in {rng}, got {show(value, 60)}", field=name)
            return int(value)
        number = float(value)
    except (TypeError, ValueError, OverflowError):  # OverflowError: an int too large for a float
        raise InvalidParameter(f"{name} must be {kind} in {rng}, got {show(value, 60)}", field=name) from None
    if integer and not number.is_integer():
        raise InvalidParameter(f"{name} must be {kind} in {rng}, got {value!r}", field=name)
    value = int(number) if integer else number
    if (
        math.isnan(value)
        or (lo is not None and (value < lo or (lo_open and value == lo)))
        or (hi is not None and value > hi)
    ):
        raise InvalidParameter(f"{name} must be {kind} in {rng}, got {value!r}", field=name)
    return value


def check_flag(name: str, value: Any) -> bool:
    """``value`` as a bool if it is one (Python's or numpy's), else InvalidParameter naming
    ``name`` (``shortcuts="no"`` was once taken as true, ``1`` as a flag is refused too)."""
    if not isinstance(value, (bool, np.bool_)):
        raise InvalidParameter(f"{name} must be True or False, got {show(value, 60)}", field=name)
    return bool(value)


def show(value: object, limit: int = 160) -> str:
    """A short repr of a value from a caller or a file, for messages: at most ``limit``
    characters, and bounded work (YAML aliases can make a full repr exponential: a 517-byte
    sweep spec took 16 s and 1.2 GB to print; ``repr`` refuses ints of over 4300 digits)."""
    r = reprlib.Repr()
    r.maxlevel, r.maxlist, r.maxtuple, r.maxdict, r.maxset = 2, 4, 4, 4, 4
    r.maxstring, r.maxother, r.maxlong = 60, 60, 40
    try:
        text = r.repr(value)
    except (ValueError, OverflowError, RecursionError):
        text = f"<a {type(value).__name__} too large to show>"
    return text if len(text) <= limit else text[: limit - 3] + "..."
