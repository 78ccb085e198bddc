"""Validation helpers shared by every parameter dataclass."""

from __future__ import annotations

import math
import reprlib
from typing import Any

from petropath.errors import InvalidParameter

__all__ = ["check_number", "show"]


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
    """Validate one numeric parameter; raise InvalidParameter with the allowed range."""
    if value is None and allow_none:
        return None
    rng = f"{'(' if lo_open else '['}{'-inf' if lo is None else lo}, {'inf' if hi is None else hi}]"
    kind = "an integer" if integer else "a number"
    try:
        if isinstance(value, (bool, str)):
            raise TypeError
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
