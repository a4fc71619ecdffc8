"""Sampling-based planning with OMPL 2.x driven by our collision checker."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from collision import CollisionChecker
from planner.options import PlannerOptions
from planner.registry import PLANNERS
from worlds.errors import PlanningFailed, PlanningTimedOut

ou.setLogLevel(ou.LOG_NONE)


@dataclass(frozen=True)
class PlanResult:
    """A collision-free joint path and how it was found.

    path: (N, dof) rad waypoints, start first, goal last; times in seconds.
    """

    path: np.ndarray
    seed: int
    planning_time: float
    simplify_time: float
    stats: dict = field(default_factory=dict)


class _EdgeValidator(ob.MotionValidator):
    """One Python call per edge: the checker validates the whole motion."""

    def __init__(self, si: ob.SpaceInformation, checker: CollisionChecker, dof: int):
        super().__init__(si)
        self._checker = checker
        self._dof = dof
        self.edges = 0

    def checkMotion(self, a, b) -> bool:
        self.edges += 1
        return self._checker.check_edge(_to_array(a, self._dof), _to_array(b, self._dof))


def _to_array(state, dof: int) -> np.ndarray:
    return np.array([state[i] for i in range(dof)])


def plan(checker: CollisionChecker, start: np.ndarray, goal: np.ndarray,
         options: PlannerOptions) -> PlanResult:
    """Plan a free path from start to goal (both (dof,) rad, already known valid).

    Raises PlanningTimedOut when nothing is found within the time limit and
    PlanningFailed when the planner stops without an exact solution.
    """
    robot = checker.robot
    dof = robot.dof
    seed = options.seed if options.seed is not None else int(np.random.default_rng().integers(1, 2**31 - 1))
    # OMPL seeds every RNG it creates from this sequence: fresh objects per request
    # after setSeed make the run reproducible.
    ou.RNG.setSeed(seed)
    space = ob.RealVectorStateSpace(dof)
    bounds = ob.RealVectorBounds(dof)
    for k in range(dof):
        bounds.setLow(k, float(robot.lower[k]))
        bounds.setHigh(k, float(robot.upper[k]))
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    states_checked = [0]

    def is_valid(state) -> bool:
        states_checked[0] += 1
        return checker.is_valid(_to_array(state, dof))

    si.setStateValidityChecker(is_valid)
    validator = _EdgeValidator(si, checker, dof)
    si.setMotionValidator(validator)
    si.setup()

    pdef = ob.ProblemDefinition(si)
    start_state, goal_state = si.allocState(), si.allocState()
    for k in range(dof):
        start_state[k] = float(start[k])
        goal_state[k] = float(goal[k])
    pdef.setStartAndGoalStates(start_state, goal_state)
    spec = PLANNERS[options.type]
    if spec.optimizing:
        pdef.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
    planner = spec.cls(si)
    for key, value in options.params.items():
        setter, kind = spec.params[key]
        getattr(planner, setter)(kind(value))
    planner.setProblemDefinition(pdef)
    planner.setup()

    t0 = time.perf_counter()
    if spec.optimizing and options.stop_on_first_solution:
        status = planner.solve(ob.plannerOrTerminationCondition(
            ob.timedPlannerTerminationCondition(options.time_limit),
            ob.exactSolnPlannerTerminationCondition(pdef)))
    else:
        status = planner.solve(options.time_limit)
    planning_time = time.perf_counter() - t0
    status_type = status.getStatus()
    if status_type != ob.PlannerStatus.EXACT_SOLUTION or not pdef.hasExactSolution():
        if status_type in (ob.PlannerStatus.TIMEOUT, ob.PlannerStatus.APPROXIMATE_SOLUTION):
            raise PlanningTimedOut(f"{options.type} found no path within planner.time_limit = "
                                   f"{options.time_limit} s", field="planner.time_limit")
        raise PlanningFailed(f"{options.type} stopped without a solution: {status.asString()}")

    path = pdef.getSolutionPath()
    t1 = time.perf_counter()
    if options.simplify:
        # deterministic passes (no time budget): drop vertices, rope shortcuts, drop again;
        # about as short as simplifyMax on MotionBenchMaker at a fifth of its edge checks
        simplifier = og.PathSimplifier(si)
        simplifier.reduceVertices(path)
        simplifier.ropeShortcutPath(path)
        simplifier.reduceVertices(path)
    simplify_time = time.perf_counter() - t1
    waypoints = np.array([_to_array(path.getState(i), dof) for i in range(path.getStateCount())])
    waypoints[0], waypoints[-1] = start, goal
    if not checker.check_path(waypoints):
        raise PlanningFailed("the planner's path failed re-validation")
    return PlanResult(path=waypoints, seed=seed, planning_time=planning_time,
                      simplify_time=simplify_time,
                      stats={"states_checked": states_checked[0], "edges_checked": validator.edges,
                             "waypoints": len(waypoints)})
