"""What the paper's experiments run: trials as data (planner x options x map x repeats).

Each experiment of the paper's "Simulation analysis" is a list of variants (a planner name and
its options) run on seeded plant maps; :func:`paper_trials` expands them into independent
:class:`Trial` jobs, so a sweep can use every core and a record names everything it came from.
Variants marked ``paper`` are the paper's configuration as described; the others are the
principled alternatives we run beside them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

from petropath.maps.grid import GridMap
from petropath.maps.plant import plant_map

__all__ = ["MapSpec", "Variant", "Trial", "EXPERIMENTS", "paper_trials", "RunConfig"]


@dataclass(frozen=True)
class MapSpec:
    """A seeded plant map: ``size_m`` square at 0.1 m cells (10 m: the paper's 100 x 100 floor)."""

    seed: int
    size_m: float = 10.0

    @property
    def label(self) -> str:
        n = round(self.size_m / 0.1)
        return f"plant-{self.seed} ({n}x{n})"

    def build(self) -> GridMap:
        return _build_map(self.seed, self.size_m)


@lru_cache(maxsize=64)
def _build_map(seed: int, size_m: float) -> GridMap:
    return plant_map(seed, width_m=size_m, height_m=size_m)


@dataclass(frozen=True)
class Variant:
    """One configuration: ``label`` for tables, a registered ``planner`` and its ``options``."""

    key: str
    label: str
    planner: str
    options: tuple[tuple[str, Any], ...] = ()
    paper: bool = False

    def options_dict(self) -> dict[str, Any]:
        return dict(self.options)


def _v(key: str, label: str, planner: str, paper: bool = False, **options: Any) -> Variant:
    return Variant(key, label, planner, tuple(sorted(options.items())), paper)


ORIGINAL = _v("original", "original A* (paper: 8 dirs, Manhattan)", "paper_astar", paper=True)
OPTIMAL = _v("octile", "A* octile (optimal 8-connected)", "astar")
CORNER = _v(
    "corner",
    "corner-constrained A* (paper: 45 deg, Euclidean)",
    "astar",
    paper=True,
    max_turn_deg=45,
    heuristic="euclidean",
)
CORNER_PENALTY = _v(
    "corner_penalty",
    "corner 45 deg + turn penalty 0.5",
    "astar",
    max_turn_deg=45,
    heuristic="euclidean",
    turn_penalty=0.5,
)
CORNER_EXACT_H = _v(
    "corner_gd",
    "corner 45 deg, grid-distance heuristic (ours: same cost, faster)",
    "astar",
    max_turn_deg=45,
    heuristic="grid_distance",
)
GUIDED = _v(
    "guided",
    "corner A* + direction guidance (paper eq. 19)",
    "astar",
    paper=True,
    max_turn_deg=45,
    heuristic="direction_guided",
)
WEIGHTED_15 = _v(
    "weighted_1.5",
    "corner A* + weighted Euclidean w=1.5 (cost <= 1.5 opt)",
    "astar",
    max_turn_deg=45,
    heuristic="euclidean",
    heuristic_weight=1.5,
)
WEIGHTED_3 = _v(
    "weighted_3",
    "corner A* + weighted Euclidean w=3 (cost <= 3 opt)",
    "astar",
    max_turn_deg=45,
    heuristic="euclidean",
    heuristic_weight=3.0,
)
IMPROVED = _v("improved", "improved A* preset (all the paper's parts)", "improved_astar", paper=True)
RRT = _v("rrt", "RRT (seeded, shortcut-free)", "rrt", paper=True)
RRT_SMOOTH = _v("rrt_smooth", "RRT + shortcut smoothing", "rrt", smooth=True)
RRT_STAR = _v("rrt_star", "RRT*", "rrt_star")
THETA = _v("theta", "Theta* (any-angle)", "theta_star")


def _steps() -> list[Variant]:
    out = [
        _v(
            f"step_{k}",
            f"A* step {k}" + (" (paper: 'one step apart')" if k == 2 else ""),
            "astar",
            paper=k <= 4,
            step_cells=k,
        )
        for k in (1, 2, 3, 4)
    ]
    out.append(
        _v("step_adaptive", "A* adaptive step (clearance, <= 4)", "astar", step_cells="adaptive", max_step_cells=4)
    )
    return out


#: experiment key -> (title, paper reference, variants)
EXPERIMENTS: dict[str, tuple[str, str, list[Variant]]] = {
    "corner": ("Corner constraint", "Table 2, Figs. 6-8", [ORIGINAL, OPTIMAL, CORNER, CORNER_PENALTY, CORNER_EXACT_H]),
    "guidance": ("Direction guidance", "Table 3, Figs. 9-10", [CORNER, GUIDED, WEIGHTED_15, WEIGHTED_3]),
    "step": ("Interval search step", "Table 1, Fig. 11", _steps()),
    "rrt": ("RRT, A* and improved A*", "Table 4", [RRT, RRT_SMOOTH, RRT_STAR, ORIGINAL, OPTIMAL, IMPROVED, THETA]),
}


@dataclass(frozen=True)
class Trial:
    """One independent job: a variant of an experiment on one map, timed over ``repeats`` runs."""

    index: int
    experiment: str
    variant: Variant
    map: MapSpec
    repeats: int
    seed: int = 0  # planner seed (sampling planners)


@dataclass(frozen=True)
class RunConfig:
    """How much to run. ``paper_seeds`` are the five maps of the paper's tables."""

    paper_seeds: tuple[int, ...] = (1, 2, 3, 4, 5)
    extra_seeds: tuple[int, ...] = tuple(range(6, 51))
    large_seeds: tuple[int, ...] = tuple(range(1, 11))
    repeats: int = 3
    experiments: tuple[str, ...] = tuple(EXPERIMENTS)
    simulate: bool = True
    extra: dict[str, Any] = field(default_factory=dict, compare=False)

    @classmethod
    def quick(cls) -> RunConfig:
        return cls(paper_seeds=(1, 2, 3), extra_seeds=(), large_seeds=(1,), repeats=1)


def paper_trials(config: RunConfig) -> list[Trial]:
    """Expand the experiments into trials: every variant on every map of the config."""
    maps = [MapSpec(s, 10.0) for s in (*config.paper_seeds, *config.extra_seeds)]
    maps += [MapSpec(s, 50.0) for s in config.large_seeds]
    trials: list[Trial] = []
    for exp in config.experiments:
        _, _, variants = EXPERIMENTS[exp]
        for m in maps:
            for v in variants:
                trials.append(Trial(len(trials), exp, v, m, config.repeats, seed=m.seed))
    return trials
