"""What every planner returns."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class PlanResult:
    """A collision-free joint path and how it was found.

    path: (N, dof) rad waypoints, start first, goal last; times in seconds; stats: planner
    counters (states and edges checked, waypoints, roadmap size for PRM, ...).
    """

    path: np.ndarray
    seed: int
    planning_time: float
    simplify_time: float
    stats: dict = field(default_factory=dict)
