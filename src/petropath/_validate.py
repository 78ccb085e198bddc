"""Validation helpers shared by every parameter dataclass."""

from __future__ import annotations

import math
from typing import Any

from petropath.errors import InvalidParameter

__all__ = ["check_number"]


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
        raise InvalidParameter(f"{name} must be {kind} in {rng}, got {_short(value)}", field=name) from None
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


def _short(value: Any, limit: int = 60) -> str:
    """``repr(value)``, cut to ``limit`` characters (a 400-digit integer is not a message)."""
    text = repr(value)
    return text if len(text) <= limit else f"{text[: limit - 3]}..."
