"""One entry point over every planner: OMPL's and our potential field, one attempt or
several with consecutive seeds within one time limit."""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from zenplan.collision import CollisionChecker
from zenplan.planner.ompl_planner import RoadmapCache, plan_ompl
from zenplan.planner.options import POTENTIAL_FIELD, PlannerOptions, run_seed
from zenplan.planner.potential_field import plan_potential_field
from zenplan.errors import PlanningFailed, PlanningTimedOut
from zenplan.planner.result import PlanResult


def plan(checker: CollisionChecker, start: np.ndarray, goal: np.ndarray,
         options: PlannerOptions, roadmaps: RoadmapCache | None = None) -> PlanResult:
    """A free path from start ((dof,) rad) to goal ((dof,) rad, or (k, dof): any of k goal
    states, e.g. the IK solutions of a pose goal), all already known valid, with the planner
    `options.type`. roadmaps: multi-query roadmap store for PRM and PRM* (None: fresh).

    With options.attempts = n > 1 (MoveIt's num_planning_attempts), attempts with seeds
    seed, seed + 1, ... run one after the other within the one time limit, each given what
    is left of it, and the shortest path found (joint-space length) is kept; the result
    reports its seed. Attempts after the first stop once the time is spent.

    Before any OMPL planner, the straight edges from the start to the goal states are
    checked (nearest first): the first one certified free is the path, two states
    (planner_stats `direct`), the shortest there is; no planner runs. Besides sparing the
    search, this answers what some planners cannot: informed RRT* and SORRT* fail on a
    goal equal to the start and sample for ever for one a few centidegrees from it; AORRTC
    reports an invalid goal close to the start."""
    if options.type != POTENTIAL_FIELD:
        direct = _direct(checker, start, goal, options)
        if direct is not None:
            return direct
    if options.attempts == 1:
        return _plan_once(checker, start, goal, options, roadmaps)
    t0 = time.perf_counter()
    best, error, made = None, None, 0
    first = options.seed if options.seed is not None else int(np.random.SeedSequence().entropy
                                                                % (2**31 - 1)) + 1
    for k in range(options.attempts):
        left = options.time_limit - (time.perf_counter() - t0)
        if k and left <= 1e-3:
            break
        seed = (first - 1 + k) % (2**31 - 1) + 1
        attempt = dataclasses.replace(options, attempts=1, seed=seed,
                                      time_limit=max(left, 1e-3))
        made += 1
        try:
            result = _plan_once(checker, start, goal, attempt, roadmaps)
        except (PlanningFailed, PlanningTimedOut) as e:
            error = e
            continue
        if best is None or _length(result.path) < _length(best.path):
            best = result
    if best is None:
        raise error
    return dataclasses.replace(best, planning_time=time.perf_counter() - t0,
                               stats={**best.stats, "attempts": made, "attempt_seed": best.seed})


def _direct(checker: CollisionChecker, start: np.ndarray, goal: np.ndarray,
            options: PlannerOptions) -> PlanResult | None:
    """The straight path to the nearest goal state whose edge from start is certified
    free, or None."""
    t0 = time.perf_counter()
    goals = np.atleast_2d(np.asarray(goal, dtype=float))
    start = np.asarray(start, dtype=float)
    for k, g in enumerate(goals[np.argsort(np.linalg.norm(goals - start, axis=1))]):
        if checker.check_edge(start, g):
            return PlanResult(path=np.array([start, g]), seed=run_seed(options.seed),
                              planning_time=time.perf_counter() - t0, simplify_time=0.0,
                              stats={"direct": True, "edges_checked": k + 1,
                                     "states_checked": 0, "waypoints": 2})
    return None


def _length(path: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())


def _plan_once(checker: CollisionChecker, start: np.ndarray, goal: np.ndarray,
               options: PlannerOptions, roadmaps: RoadmapCache | None) -> PlanResult:
    goals = np.atleast_2d(np.asarray(goal, dtype=float))
    if options.type == POTENTIAL_FIELD:
        # descent needs one target: the goal state nearest the start
        nearest = goals[np.argmin(np.linalg.norm(goals - start, axis=1))]
        return plan_potential_field(checker, start, nearest, options)
    return plan_ompl(checker, start, goals, options, roadmaps)
