"""Planner options, as in the request's `planner` block."""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType

from zenplan.collision.defaults import DEFAULT_RESOLUTION
from zenplan.errors import InvalidRequest
from zenplan.options import option, validate
from zenplan.planner.registry import PARAM_BOUNDS, PLANNERS

POTENTIAL_FIELD = "potential_field"
MAX_TIME_LIMIT = 600.0   # s, the most planner.time_limit may be
PLANNER_TYPES = (*PLANNERS, POTENTIAL_FIELD)


@dataclass(frozen=True)
class PlannerOptions:
    """Which planner to run and for how long."""

    type: str = option("rrtconnect", "planner algorithm", choices=PLANNER_TYPES)
    time_limit: float = option(5.0, "wall-clock budget for finding a path", minimum=0.0,
                               exclusive_minimum=True, maximum=MAX_TIME_LIMIT, unit="s")
    seed: int | None = option(1, "seed of OMPL's random number generator; null draws one "
                                 "(reported in the response)", minimum=1, maximum=2**31 - 1)
    attempts: int = option(1, "independent attempts with seeds seed, seed + 1, ... within the "
                              "one time limit, the shortest path kept (MoveIt's "
                              "num_planning_attempts)", minimum=1, maximum=100)
    simplify: bool = option(True, "shorten the path with OMPL's path simplifier (vertex "
                                  "reduction and rope shortcutting)")
    params: dict[str, float] | None = option(None, "planner parameters by name, e.g. "
                                      "{\"range\": 0.5} (names per planner: see README)")
    stop_on_first_solution: bool = option(False, "optimizing planners: stop at the first "
                                                 "solution instead of using the whole time limit")
    fresh_roadmap: bool = option(False, "prm, prmstar: build a new roadmap instead of reusing "
                                        "(and growing) the one earlier queries on this world "
                                        "built; only a fresh roadmap is reproducible from the seed")
    escape: bool = option(True, "non-optimizing OMPL planners: when not solved within the first "
                                "escape_after edge checks, take the arm's tip straight out of "
                                "a confined start or goal (along the last joint's axis, else "
                                "up) and plan to there as well, the path coming back along it "
                                "(planner/escape.py)")
    lazy: bool = option(True, "single-query, non-optimizing OMPL planners (rrtconnect, rrt, "
                              "kpiece, ...): take a tree edge at once when only the "
                              "certification of its near-contact parts is left, and certify "
                              "it only if it lies on the path found (one that fails is "
                              "refused and the search begins again)")
    escape_after: int = option(200, "edge checks before the escape motions are tried",
                               minimum=0, maximum=10**9)
    resolution: float = option(DEFAULT_RESOLUTION, "largest joint step between the states an "
                                                   "edge check starts from (edges are "
                                                   "certified in between)",
                               minimum=1e-4, maximum=0.5, unit="rad")

    def __post_init__(self):
        validate(self)
        if self.type == POTENTIAL_FIELD:
            potential_field_params(self.params)
            object.__setattr__(self, "params", MappingProxyType(dict(self.params or {})))
            return
        spec = PLANNERS[self.type]
        for key, value in (self.params or {}).items():
            if key not in spec.params:
                valid = ", ".join(sorted(spec.params)) or "none"
                raise InvalidRequest(f"params.{key} is not a parameter of {self.type}; valid: "
                                     f"{valid}", field=f"params.{key}")
            kind = spec.params[key][1]
            ok = isinstance(value, bool) if kind is bool else (
                not isinstance(value, bool) and isinstance(value, (int, float))
                and math.isfinite(value) and (kind is float or float(value).is_integer()))
            if not ok:
                raise InvalidRequest(f"params.{key} must be {kind.__name__}, got {value!r}",
                                     field=f"params.{key}")
            if key in PARAM_BOUNDS and not within(value, *PARAM_BOUNDS[key]):
                low, high, excluded = PARAM_BOUNDS[key]
                bound = f"{'>' if excluded else '>='} {low:g}" + (
                    f" and <= {high:g}" if math.isfinite(high) else "")
                raise InvalidRequest(f"params.{key} must be {bound}, got {value!r}",
                                     field=f"params.{key}")
        object.__setattr__(self, "params", MappingProxyType(dict(self.params or {})))


def run_seed(seed: int | None) -> int:
    """The seed a run uses: `seed`, or one drawn afresh when it is None (responses report
    it, so the run can be repeated)."""
    if seed is not None:
        return seed
    import numpy as np

    return int(np.random.default_rng().integers(1, 2**31 - 1))


def within(value: float, low: float, high: float, low_excluded: bool) -> bool:
    """low <= value <= high (low < value when low_excluded)."""
    return (value > low if low_excluded else value >= low) and value <= high


POTENTIAL_FIELD_PARAMS: dict[str, tuple[type, float, str]] = {
    "zeta": (float, 1.0, "attractive gain, 1/m^2 (U_att of one marker is zeta times notes 5.6)"),
    "d": (float, 0.2, "m, distance of a marker from its goal position where the attractive "
                      "potential turns from quadratic to conic (notes 5.6)"),
    "eta": (float, 1e-3, "repulsive gain, m^2 (U_rep of one ball is eta times notes 5.7); "
                         "0 disables repulsion"),
    "rho0": (float, 0.1, "m, influence distance: obstacles farther from a robot ball do not "
                         "repel it (notes 5.7)"),
    "rho0_self": (float, 0.02, "m, influence distance between robot links that may collide; "
                               "0 leaves self collision to the checker alone"),
    "marker": (float, 0.3, "m, offset of the two attracted markers on each joint frame's x "
                           "and y axes (with its origin they fix the frame's pose)"),
    "alpha": (float, 0.1, "rad, initial and largest joint-space step of the normalised "
                          "descent (Algorithm 1)"),
    "min_alpha": (float, 1e-3, "rad, the descent is stuck when its step has shrunk below this"),
    "epsilon": (float, 0.05, "rad, goal tolerance on ||q - q_goal||, after which the goal is "
                             "connected by a straight checked edge"),
    "stall_iterations": (int, 100, "descent steps without lowering the best potential by "
                                   "0.1 % after which the descent counts as stuck"),
    "max_iterations": (int, 20000, "budget of descent and random-walk steps (accepted or not)"),
    "max_escapes": (int, 20, "random walks allowed out of local minima; 0 disables escapes"),
    "walk_steps": (int, 30, "steps of one random walk"),
    "walk_sigma": (float, 0.3, "rad, standard deviation per joint of one random-walk step"),
}

# may be zero; every other parameter must be > 0
MAY_BE_ZERO = frozenset({"eta", "rho0_self", "max_escapes"})


def potential_field_params(params) -> dict:
    """The documented defaults overridden by `params` ({name: value}); raises InvalidRequest
    naming the field for unknown names and wrong or out-of-range values."""
    out = {name: kind(default) for name, (kind, default, _) in POTENTIAL_FIELD_PARAMS.items()}
    for name, value in dict(params or {}).items():
        if name not in POTENTIAL_FIELD_PARAMS:
            valid = ", ".join(sorted(POTENTIAL_FIELD_PARAMS))
            raise InvalidRequest(f"params.{name} is not a parameter of potential_field; valid: "
                                 f"{valid}", field=f"params.{name}")
        kind = POTENTIAL_FIELD_PARAMS[name][0]
        ok = (not isinstance(value, bool) and isinstance(value, (int, float))
              and math.isfinite(value) and (kind is float or float(value).is_integer()))
        if not ok:
            raise InvalidRequest(f"params.{name} must be {kind.__name__}, got {value!r}",
                                 field=f"params.{name}")
        if value < 0 or (value == 0 and name not in MAY_BE_ZERO):
            bound = ">= 0" if name in MAY_BE_ZERO else "> 0"
            raise InvalidRequest(f"params.{name} must be {bound}, got {value!r}",
                                 field=f"params.{name}")
        out[name] = kind(value)
    return out
