"""The OMPL geometric planners zenplan exposes, by request name, with their main parameters.

Each parameter maps to the planner's OMPL setter (OMPL's ParamSet is not usable from the
2.x bindings); a test checks every setter exists in the installed bindings.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass(frozen=True)
class PlannerSpec:
    """An OMPL planner: its class name, whether it optimizes path length (and then uses its
    whole time limit unless told to stop on the first solution), its parameters as
    {request name: (OMPL setter, type)}, whether its roadmap serves many queries, the
    parameter values zenplan sets where OMPL's defaults serve arms badly, and whether it
    takes goal states after the first on a thread of its own (`goals_on_thread`: PRM and
    PRM* check them there, through zenplan's Python validity and motion callbacks, which
    wait for the interpreter lock that `solve` holds on the calling thread: a query with
    several goals would never end, so it is posed the other way round, see
    planner/ompl_planner.py `_problem`)."""

    ompl_class: str
    optimizing: bool
    params: dict[str, tuple[str, type]]
    multi_query: bool = False
    defaults: dict[str, float] = field(default_factory=dict)
    goals_on_thread: bool = False

    @property
    def cls(self):
        from ompl import geometric as og  # on first use: request parsing needs no OMPL

        return getattr(og, self.ompl_class)


_RANGE = {"range": ("setRange", float)}
_GOAL_BIAS = {"goal_bias": ("setGoalBias", float)}
_RRTSTAR = {**_RANGE, **_GOAL_BIAS, "rewire_factor": ("setRewireFactor", float),
            "delay_cc": ("setDelayCC", bool), "tree_pruning": ("setTreePruning", bool),
            "prune_threshold": ("setPruneThreshold", float), "k_nearest": ("setKNearest", bool)}
_FMT = {"num_samples": ("setNumSamples", int), "radius_multiplier": ("setRadiusMultiplier", float),
        "nearest_k": ("setNearestK", bool), "cache_cc": ("setCacheCC", bool),
        "heuristics": ("setHeuristics", bool), "extended_fmt": ("setExtendedFMT", bool)}
_KPIECE = {**_RANGE, "border_fraction": ("setBorderFraction", float),
           "min_valid_path_fraction": ("setMinValidPathFraction", float)}

# bounds of the parameters OMPL would refuse (an exception), crash on or never return from:
# {name: (minimum, maximum, minimum excluded)}, checked for every planner that takes the name
# (planner/options.py); the schema carries them too
PARAM_BOUNDS: dict[str, tuple[float, float, bool]] = {
    # a connect step (RRT-Connect, AORRTC) goes on to the other tree in steps of `range`
    # without looking at the time limit: at 1e-5 rad one took 13.6 s, at 1e-6 it never ended
    "range": (0.01, math.inf, False),
    "goal_bias": (0.0, 1.0, False),
    "prune_threshold": (0.0, 1.0, False),
    "prune_threshold_fraction": (0.0, 1.0, False),
    "border_fraction": (0.0, 1.0, True),
    "min_valid_path_fraction": (0.0, 1.0, True),
    "failed_expansion_score_factor": (0.0, 1.0, True),
    # FMT and BFMT: 1 and more is what their asymptotic optimality needs; at 0.3 and less
    # OMPL's FMT ends the process (a segmentation fault)
    "radius_multiplier": (1.0, math.inf, False),
    "rewire_factor": (0.0, math.inf, True),
    "max_nearest_neighbors": (1, 10**6, False),
    # a batch (BIT*) or FMT's samples are drawn before the time limit is looked at
    "samples_per_batch": (1, 10**5, False),
    "num_samples": (1, 10**6, False),
}

PLANNERS: dict[str, PlannerSpec] = {
    "prm": PlannerSpec("PRM", False, {"max_nearest_neighbors": ("setMaxNearestNeighbors", int)},
                       multi_query=True, goals_on_thread=True),
    "prmstar": PlannerSpec("PRMstar", True, {}, multi_query=True, goals_on_thread=True),
    "rrt": PlannerSpec("RRT", False, {**_RANGE, **_GOAL_BIAS}),
    # OMPL's range, a fifth of the joint space's extent (2.6 rad on the Panda), makes long
    # extensions that mostly collide in clutter (95th percentile of planning time on the 300
    # MBM problems 0.67 s, against 0.16 s at 1 rad); with today's checker 1.25 rad gave the
    # lowest median (5.3-6.3 ms against 6.2-7.5 at 1 rad; p95 0.12-0.14 s against 0.07-0.09)
    "rrtconnect": PlannerSpec("RRTConnect", False, dict(_RANGE), defaults={"range": 1.25}),
    "rrtstar": PlannerSpec("RRTstar", True, _RRTSTAR),
    "informed_rrtstar": PlannerSpec("InformedRRTstar", True, _RRTSTAR),
    "sorrtstar": PlannerSpec("SORRTstar", True, _RRTSTAR),
    "bitstar": PlannerSpec("BITstar", True, {
        "rewire_factor": ("setRewireFactor", float), "samples_per_batch": ("setSamplesPerBatch", int),
        "use_k_nearest": ("setUseKNearest", bool), "pruning": ("setPruning", bool),
        "prune_threshold_fraction": ("setPruneThresholdFraction", float)}),
    "aorrtc": PlannerSpec("AORRTC", True, dict(_RANGE)),
    "fmt": PlannerSpec("FMT", True, _FMT),
    "bfmt": PlannerSpec("BFMT", True, _FMT),
    "kpiece": PlannerSpec("KPIECE1", False, {
        **_KPIECE, **_GOAL_BIAS,
        "failed_expansion_score_factor": ("setFailedExpansionCellScoreFactor", float)}),
    "bkpiece": PlannerSpec("BKPIECE1", False, {
        **_KPIECE, "failed_expansion_score_factor": ("setFailedExpansionCellScoreFactor", float)}),
    "lbkpiece": PlannerSpec("LBKPIECE1", False, dict(_KPIECE)),
}


def planner_for_id(planner_id: str, field: str = "planner_id") -> str:
    """The zenplan planner a MoveIt planner_id names: an OMPL class name (RRTConnect,
    KPIECE1, ...; a "geometric::" prefix allowed), a zenplan planner type, or a MoveIt
    configuration name that starts with an OMPL class name (RRTConnectkConfigDefault,
    RRTstarkConfigDefault, BKPIECEGood: the longest such class name counts). InvalidRequest
    listing the accepted names otherwise."""
    from zenplan.errors import InvalidRequest

    name = planner_id.removeprefix("geometric::")
    classes = {spec.ompl_class: key for key, spec in PLANNERS.items()}
    classes.update({spec.ompl_class.rstrip("1"): key for key, spec in PLANNERS.items()})
    if name in PLANNERS:
        return name
    if name in classes:
        return classes[name]
    prefixes = [c for c in classes if name.startswith(c)]
    if prefixes:
        return classes[max(prefixes, key=len)]
    valid = ", ".join(sorted({*(f"{c}kConfigDefault" for c in classes), *classes}))
    raise InvalidRequest(f"{field}: {planner_id!r} names no planner zenplan has; it takes an "
                         f"OMPL class name or a MoveIt configuration name starting with one: "
                         f"{valid}", field=field)
