"""Validation helpers shared by every parameter dataclass."""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
import reprlib
from collections.abc import Callable, Iterable, Mapping
from collections.abc import Set as AbstractSet
from typing import Any, TypeVar

import numpy as np

from petropath.errors import InvalidParameter, PlanningError

__all__ = [
    "check_number", "check_flag", "check_reals", "check_type", "check_field_names", "refuse_unknown_fields", "show",
    "ordered_items", "ordered_list", "MAX_INT",
]  # fmt: skip

_C = TypeVar("_C", bound=type)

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


def check_reals(
    name: str,
    value: Any,
    *,
    finite: bool = False,
    length: int | None = None,
    error: type[PlanningError] = InvalidParameter,
) -> np.ndarray:
    """``value`` (a number or an array of any shape) as a float64 array, or ``error`` (field
    ``name``) when it is not real numbers: booleans, strings, None, dicts, complex numbers and
    ragged lists are refused, as are non-finite values when ``finite`` and anything but a vector
    of ``length`` numbers when that is given (a pose: 3). Cheap for an array already of floats
    (no copy): for the entry of vectorised helpers."""
    try:
        a = np.asarray(value)
        if a.dtype.kind not in "iuf":
            raise TypeError
        a = a.astype(np.float64, copy=False)  # a Python int past float64's range: OverflowError
    except (TypeError, ValueError, OverflowError):
        want = "a number or an array of numbers" if length is None else f"{length} numbers"
        raise error(f"{name} must be {want}, got {show(value, 60)}", field=name) from None
    if length is not None and a.shape != (length,):
        raise error(f"{name} must be {length} numbers, got {show(value, 60)}", field=name)
    if finite and not np.isfinite(a).all():  # faster than a max and a min, or a sum (which can overflow)
        raise error(f"{name} must be finite numbers, got {show(value, 60)}", field=name)
    return a


def check_type(
    name: str, value: Any, kind: type | tuple[type, ...], error: type[PlanningError] = InvalidParameter
) -> Any:
    """``value`` if it is an instance of ``kind``, else ``error`` (field ``name``) saying what was
    expected and what came (``None`` as a mission raised "'NoneType' object has no attribute")."""
    if not isinstance(value, kind):
        kinds = kind if isinstance(kind, tuple) else (kind,)
        want = " or ".join(k.__name__ for k in kinds)
        article = "an" if want[0] in "AEIOU" else "a"
        raise error(f"{name} must be {article} {want}, got {type(value).__name__}", field=name)
    return value


def check_field_names(
    cls: type, names: Iterable[Any], error: type[PlanningError] = InvalidParameter, what: str | None = None
) -> None:
    """Raise ``error`` naming every name in ``names`` that is not an init field of the dataclass
    ``cls``, and listing the fields (``what`` labels them: "unknown robot field 'radius'; the
    fields are ...")."""
    known = {f.name for f in dataclasses.fields(cls) if f.init}
    unknown = sorted(show(n, 40) if not isinstance(n, str) else repr(n) for n in set(names) - known)
    if unknown:
        label = what if what is not None else cls.__name__
        raise error(f"unknown {label} field {', '.join(unknown)}; the fields are {', '.join(sorted(known))}")


def refuse_unknown_fields(error: type[PlanningError] = InvalidParameter, what: str | None = None) -> Callable[[_C], _C]:
    """Class decorator for a parameter dataclass that users construct directly: an unknown
    keyword raises ``error`` (a :class:`~petropath.errors.PlanningError`) naming it and listing
    the fields (:func:`check_field_names`), not Python's raw TypeError. Apply it above
    ``@dataclass``; the wrapped ``__init__`` keeps its signature (``inspect.signature``) and
    the check costs one set difference per construction. Subclasses need it too (a dataclass
    writes its own ``__init__``)."""

    def decorate(cls: _C) -> _C:
        init = cls.__init__
        known = frozenset(f.name for f in dataclasses.fields(cls) if f.init)

        @functools.wraps(init)
        def checked_init(self: Any, *args: Any, **kwargs: Any) -> None:
            if not known.issuperset(kwargs):
                check_field_names(cls, kwargs, error, what)
            init(self, *args, **kwargs)

        cls.__init__ = checked_init  # type: ignore[misc]
        return cls

    return decorate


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


def ordered_items(value: Any, limit: int) -> list[Any] | None:
    """The first ``limit`` items of ``value`` when it is an ordered collection (a tuple, a list,
    an array, a pandas row or column, a generator), else None: strings, bytes, mappings (a dict
    was read as its keys), sets (no order) and non-iterables. ``limit`` bounds the reading (an
    endless iterator would never end) and reads a generator once."""
    if isinstance(value, (str, bytes, bytearray, Mapping, AbstractSet)) or not isinstance(value, Iterable):
        return None
    return list(itertools.islice(value, limit))


def ordered_list(
    name: str, value: Any, error: type[PlanningError] = InvalidParameter, max_items: int = 1_000_000
) -> list[Any]:
    """``value``'s items as a list (:func:`ordered_items`), or ``error`` naming ``name`` when it
    is not an ordered collection or has more than ``max_items`` items."""
    items = ordered_items(value, max_items + 1)
    if items is None:
        raise error(f"{name} must be an ordered collection (a list, a tuple, an array), got {show(value, 60)}",
                    field=name)  # fmt: skip
    if len(items) > max_items:
        raise error(f"{name} has more than {max_items:,} items", field=name)
    return items
