"""Planners by name: each entry pairs a parameters dataclass with a solve function.

The CLI, the experiments and the viewer list and call planners only through this registry,
so adding a planner is one ``@register`` away.
"""

from __future__ import annotations

import functools
import importlib
from collections.abc import Callable
from dataclasses import dataclass, fields, replace
from typing import Any

from petropath.errors import InvalidParameter, UnknownPlanner

__all__ = ["PlannerSpec", "register", "get_planner", "available_planners", "make_params"]

SolveFn = Callable[..., Any]


@dataclass(frozen=True)
class PlannerSpec:
    """A registered planner: ``solve(grid, start, goal, params) -> PlanResult``."""

    name: str
    params_type: type
    solve: SolveFn
    summary: str


_REGISTRY: dict[str, PlannerSpec] = {}


def register(name: str, params_type: type, summary: str) -> Callable[[SolveFn], SolveFn]:
    """Decorator adding ``solve`` to the registry under ``name``."""

    def deco(solve: SolveFn) -> SolveFn:
        if name in _REGISTRY:
            raise ValueError(f"planner {name!r} is registered twice")
        _REGISTRY[name] = PlannerSpec(name, params_type, solve, summary)
        return solve

    return deco


#: modules whose import registers the built-in planners (via their @register decorators)
_BUILTIN_MODULES: tuple[str, ...] = (
    "petropath.planners.grid_planners",
    "petropath.planners.presets",
    "petropath.planners.sampling",
    "petropath.anyangle.planner",
)


@functools.cache
def _load_builtin() -> None:
    for module in _BUILTIN_MODULES:
        importlib.import_module(module)


def available_planners() -> dict[str, PlannerSpec]:
    """Name -> spec of every registered planner, sorted by name."""
    _load_builtin()
    return dict(sorted(_REGISTRY.items()))


def get_planner(name: str) -> PlannerSpec:
    """The spec registered under ``name``; raises UnknownPlanner listing the names."""
    _load_builtin()
    try:
        return _REGISTRY[name]
    except (KeyError, TypeError):
        planners = available_planners()
        raise UnknownPlanner(f"unknown planner {name!r}; choose one of {', '.join(planners)}") from None


@functools.cache
def _field_names(params_type: type) -> frozenset[str]:
    return frozenset(f.name for f in fields(params_type))


def make_params(spec: PlannerSpec, params: Any = None, **overrides: Any) -> Any:
    """Build (and so validate) a planner's parameters from keywords, naming any unknown one.

    With a ready ``params`` object, ``overrides`` replace its fields (validated again).
    """
    # the exact type: a subclass (AStarParams for dijkstra) carries fields the planner ignores,
    # which the result's record would then report as used
    if params is not None and type(params) is not spec.params_type:
        raise InvalidParameter(f"planner {spec.name!r} takes {spec.params_type.__name__}, got {type(params).__name__}")
    names = _field_names(spec.params_type)
    unknown = sorted(set(overrides) - names)
    if unknown:
        raise InvalidParameter(
            f"planner {spec.name!r} has no parameter {', '.join(map(repr, unknown))}; "
            f"its parameters are {', '.join(sorted(names))}"
        )
    if params is None:
        return spec.params_type(**overrides)
    return replace(params, **overrides) if overrides else params
