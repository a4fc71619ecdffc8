"""Planner options, as in the request's `planner` block."""

from __future__ import annotations

from dataclasses import dataclass

from worlds.options import option, validate

PLANNER_TYPES = ("rrtconnect",)


@dataclass(frozen=True)
class PlannerOptions:
    """Which planner to run and for how long."""

    type: str = option("rrtconnect", "planner algorithm", choices=PLANNER_TYPES)
    time_limit: float = option(5.0, "wall-clock budget for finding a path", minimum=0.0,
                               exclusive_minimum=True, maximum=600.0, unit="s")
    seed: int | None = option(1, "seed of OMPL's random number generator; null draws one "
                                 "(reported in the response)", minimum=1, maximum=2**31 - 1)
    simplify: bool = option(True, "shorten the path with OMPL's path simplifier")
    resolution: float = option(0.05, "largest joint step between the states an edge check "
                                     "starts from (edges are certified in between)",
                               minimum=1e-4, maximum=0.5, unit="rad")

    def __post_init__(self):
        validate(self)
