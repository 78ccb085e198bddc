"""One YAML reader for every file petropath loads (ROS map YAML, missions, sweep specs).

PyYAML follows YAML 1.1, where ``5e-2``, ``1e10`` and ``-1e1`` are strings (a float needs a dot
there: ``5.0e-2``). ROS ``map_server`` and YAML 1.2 read them as numbers, so a valid map file
was refused with "resolution must be a number, got '5e-2'". The loader here resolves them as
floats too, and refuses a mapping that names a key twice; everything else is PyYAML's safe
loader (libyaml's when PyYAML has it).
"""

from __future__ import annotations

import re
from typing import Any

import yaml

__all__ = ["safe_load", "describe_error"]

_FLOAT = re.compile(
    r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
    |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
    |[-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+\.[0-9_]*
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""",
    re.X,
)


class _Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # type: ignore[misc]
    """The safe loader, with YAML 1.2's floats (``1e10`` without a dot)."""


# replace the 1.1 float resolver (it is tried in order, and the first match wins)
_Loader.yaml_implicit_resolvers = {
    first: [(tag, rx) for tag, rx in rules if tag != "tag:yaml.org,2002:float"]
    for first, rules in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
_Loader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT, list("-+0123456789."))


def _mapping_without_duplicates(loader: _Loader, node: yaml.MappingNode) -> Any:
    """A mapping whose explicit keys are distinct: PyYAML keeps the last of two equal keys, so a
    mission with ``shift_s`` twice ran with the second one and said nothing. Merge keys (``<<``)
    may still be overridden, as YAML means them to be."""
    seen: set[Any] = set()
    for key_node, _ in node.value:
        if key_node.tag == "tag:yaml.org,2002:merge":
            continue
        key = loader.construct_object(key_node, deep=True)
        try:
            duplicate = key in seen
            seen.add(key)
        except TypeError:  # an unhashable key: construct_mapping says so
            continue
        if duplicate:
            raise yaml.constructor.ConstructorError(
                "while constructing a mapping", node.start_mark, f"found the key {key!r} twice", key_node.start_mark
            )
    return loader.construct_yaml_map(node)


_Loader.add_constructor("tag:yaml.org,2002:map", _mapping_without_duplicates)


def safe_load(text: str) -> Any:
    """Parse ``text`` with the safe constructors (see the module notes)."""
    return yaml.load(text, Loader=_Loader)  # noqa: S506 - a SafeLoader subclass


def describe_error(exc: BaseException) -> str:
    """One line about a parse error: PyYAML's problem and where (its first line alone was often
    only the context, "while constructing a mapping")."""
    if isinstance(exc, yaml.MarkedYAMLError) and exc.problem:
        mark = exc.problem_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        return f"{exc.problem}{where}"
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__
