"""Sampling planners on the occupancy grid: RRT, RRT-Connect and RRT*.

* :mod:`.params` - their frozen parameter dataclasses;
* :mod:`.tree` - the node arrays and the bucket-grid nearest-neighbour index (compiled);
* :mod:`.grow` - the one compiled growth loop the three variants share;
* :mod:`.smoothing` - collision-checked shortcut smoothing;
* :mod:`.planner` - validation, the registered solve functions and their results.
"""

from __future__ import annotations

from petropath.planners.sampling.params import RRTParams, RRTStarParams, SamplingParams
from petropath.planners.sampling.planner import (
    run_sampling,
    same_component,
    solve_rrt,
    solve_rrt_connect,
    solve_rrt_star,
)
from petropath.planners.sampling.smoothing import shortcut_path

__all__ = [
    "SamplingParams",
    "RRTParams",
    "RRTStarParams",
    "run_sampling",
    "shortcut_path",
    "same_component",
    "solve_rrt",
    "solve_rrt_connect",
    "solve_rrt_star",
]
