"""JSON-ready values: :func:`to_jsonable`, shared by every result's ``to_record()``.

One conversion for every record petropath writes (the CLI's ``result.json``, the service's
answers, experiment records), so the formats cannot drift apart.
"""

from __future__ import annotations

import base64
import dataclasses
import math
from enum import Enum
from typing import Any

import numpy as np

__all__ = ["to_jsonable", "pack_mask", "unpack_mask"]


def to_jsonable(obj: Any) -> Any:
    """``obj`` as plain JSON types: dicts, lists, str, int, float, bool, None.

    Dataclasses become dicts, arrays and tuples lists, numpy scalars Python scalars, enums their
    value, and non-finite floats (``inf``, ``nan``) ``None`` (JSON has no infinity).

    >>> to_jsonable({"a": np.array([1.5, np.inf]), "b": (1, 2)})
    {'a': [1.5, None], 'b': [1, 2]}
    """
    if isinstance(obj, Enum):
        return to_jsonable(obj.value)
    if isinstance(obj, bool | int | str) or obj is None:
        return obj
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, np.ndarray):
        # whole arrays at once (paths are thousands of numbers): only non-finite floats need a look
        if obj.dtype.kind in "biu" or (obj.dtype.kind == "f" and np.isfinite(obj).all()):
            return obj.tolist()
        return to_jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return to_jsonable(obj.item())
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_jsonable(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple | set | frozenset):
        return [to_jsonable(v) for v in obj]
    raise TypeError(f"cannot turn {type(obj).__name__} into JSON")


def pack_mask(mask: np.ndarray) -> dict[str, Any]:
    """A boolean (H, W) array as ``{"shape": [H, W], "bits": base64}``: row-major, 8 cells a byte,
    most significant bit first (:func:`numpy.packbits`), about 1/8 byte per cell."""
    m = np.asarray(mask, dtype=bool)
    if m.ndim != 2:
        raise ValueError(f"expected a 2-D mask, got shape {m.shape}")
    return {"shape": list(m.shape), "bits": base64.b64encode(np.packbits(m.ravel())).decode("ascii")}


def unpack_mask(packed: dict[str, Any]) -> np.ndarray:
    """The inverse of :func:`pack_mask`."""
    h, w = (int(v) for v in packed["shape"])
    bits = np.unpackbits(np.frombuffer(base64.b64decode(packed["bits"]), dtype=np.uint8), count=h * w)
    return bits.astype(bool).reshape(h, w)
