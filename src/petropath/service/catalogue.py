"""``GET /api/planners``: every planner and its parameters, generated from the parameter dataclasses."""

from __future__ import annotations

import dataclasses
import re
from typing import Any

from petropath.planners.registry import available_planners
from petropath.records import to_jsonable

__all__ = ["planner_catalogue", "field_schema"]

_TYPES = ("bool", "int", "float", "str")


def field_schema(f: dataclasses.Field) -> dict[str, Any]:
    """One parameter: name, value types, nullable, default, choices and help, from the field itself.

    The field's annotation (a string under postponed evaluation, e.g. ``"int | str"``) gives the
    types; ``metadata["choices"]`` and ``metadata["help"]`` are the declaration's own.
    """
    annotation = f.type if isinstance(f.type, str) else getattr(f.type, "__name__", str(f.type))
    words = set(re.findall(r"[A-Za-z_]+", annotation))
    types = [t for t in _TYPES if t in words]
    default = f.default if f.default is not dataclasses.MISSING else None
    out = {
        "name": f.name,
        "types": types or ["str"],
        "nullable": "None" in words or "Optional" in words,
        "default": to_jsonable(default),
        "help": f.metadata.get("help", ""),
    }
    if "choices" in f.metadata:
        out["choices"] = to_jsonable(list(f.metadata["choices"]))
    return out


def planner_catalogue() -> list[dict[str, Any]]:
    """Every registered planner: ``{"name", "summary", "params_type", "params": [field_schema, ...]}``."""
    return [
        {
            "name": name,
            "summary": spec.summary,
            "params_type": spec.params_type.__name__,
            "params": [field_schema(f) for f in dataclasses.fields(spec.params_type)],
        }
        for name, spec in available_planners().items()
    ]
