"""Sampling-based planning with OMPL 2.x driven by our collision checker."""

from __future__ import annotations

import functools
import math
import operator
import time
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from zenplan.collision import CollisionChecker
from zenplan.collision.checker import PendingEdge
from zenplan.errors import PlanningFailed, PlanningTimedOut
from zenplan.planner.escape import confined, escape_path
from zenplan.planner.options import PlannerOptions, run_seed
from zenplan.planner.registry import PLANNERS
from zenplan.planner.result import PlanResult

ou.setLogLevel(ou.LOG_NONE)

# exact-layer queries a shortcut's certification may make (CollisionChecker.check_edge's
# exact_budget); one needing more is refused and the path keeps its certified edges. A
# shortcut grazing a fine-meshed link can need hundreds of FCL queries of a millisecond or
# more each; those refused cost the simplifier its budget's worth each (BENCHMARKS.md,
# 2026-12-25 c: 4 against 8)
SHORTCUT_EXACT_BUDGET = 4
# rad (joint-space distance): the rope shortcut pass tries shortcuts from states this far
# apart along the path (OMPL's ropeShortcutPath delta, default 1.0). Against 1.0, in
# interleaved runs: plan p50 on the Panda's bookshelf 16 -> 12 ms, box 23 -> 14, table_pick
# 5.1 -> 4.0, the UR5's box 367 -> 228, cage 577 -> 480, the Kinova's cage 79 -> 59, with
# trajectories as short or shorter (median duration: the Panda's box 2.2 -> 2.4 s, its mean
# 2.4 both ways; the UR5's box 4.2 -> 3.6 s: fewer waypoints, fewer stops). Only the path's
# vertices (no subdivision) or 3.0 is cheaper still but leaves the Panda's box motions
# 2.7 s long
ROPE_DELTA = 2.0
# lazy certification (planner.lazy): after a solution's pending edge fails, the search goes
# on with its trees (the failed edge refused, so a path through it fails again at once);
# every LAZY_CLEAR_EVERY-th failure it begins again from empty trees instead, so that a
# subtree reached through a failed edge cannot keep offering paths
LAZY_CLEAR_EVERY = 3
# rad: a waypoint this close to the straight motion between its neighbours lies on it (the
# rope shortcut's subdivision points are within 1e-15 of theirs)
COLLINEAR = 1e-9


class _EdgeValidator(ob.MotionValidator):
    """One Python call per edge: the checker validates the whole motion. Past `deadline`
    (time.perf_counter() s; set while simplifying) every motion is refused unchecked: a
    simplifier then keeps the path's own edges, which are certified already; with
    `exact_budget` (set while simplifying) a motion whose certification needs more
    exact-layer queries is refused too, for the same reason. Every answer
    is remembered by the edge's end states' bytes, either order (a straight motion is the
    same set of states both ways): the edges certified free (`certified`), so that the
    path's re-validation does not certify them again, and the refused ones (`refused`).
    The simplification passes and the planner ask about the same edge again (on the Panda's
    box and bookshelf families 6-16% of the questions, 16-24% of the edge-checking time);
    those get the remembered answer. `edges` counts the edges checked; `stop_at` ends a
    solve after a number of them (see _solve). While `lazy`, a motion that only the
    certification of its uncertain parts stands between and free (check_edge_lazily) is
    accepted and kept `pending`; `certify_path` certifies those on a solution, and any
    question about a pending motion while not lazy certifies it."""

    def __init__(self, si: ob.SpaceInformation, checker: CollisionChecker, dof: int):
        super().__init__(si)
        self._checker = checker
        self._values = _values(dof)
        self.edges = 0
        self.deadline = math.inf
        self.exact_budget: int | None = None
        # (edges, problem, termination condition): the condition is ended once this many
        # edges are checked without an exact solution (the escape budget, see _solve)
        self.stop_at: tuple | None = None
        self.certified: set[tuple[bytes, bytes]] = set()
        self.refused: set[tuple[bytes, bytes]] = set()
        self.lazy = False
        self.pending: dict[tuple[bytes, bytes], PendingEdge] = {}
        self.accepted_pending = 0     # motions accepted while pending (this query)

    def begin_query(self) -> None:
        """Forget the answers of earlier queries (the remembered motions are this query's)."""
        self.certified.clear()
        self.refused.clear()
        self.pending.clear()
        self.accepted_pending = 0

    def checkMotion(self, a, b) -> bool:
        if time.perf_counter() >= self.deadline:
            return False
        qa, qb = np.array(self._values(a)), np.array(self._values(b))
        key = _edge_key(qa, qb)
        if key in self.certified:
            return True
        if key in self.refused:
            return False
        if self.lazy and key in self.pending:
            return True
        self.edges += 1
        if self.stop_at is not None and self.edges >= self.stop_at[0]:
            _, pdef, condition = self.stop_at
            if not pdef.hasExactSolution():
                condition.terminate()
                self.stop_at = None
        if self.lazy:
            answer = self._checker.check_edge_lazily(qa, qb)
            if isinstance(answer, PendingEdge):
                self.pending[key] = answer
                self.accepted_pending += 1
                return True
        else:
            self.pending.pop(key, None)
            answer = self._checker.check_edge(qa, qb, self.exact_budget)
        if not answer:
            self.refused.add(key)
            return False
        self.certified.add(key)
        return True

    def certify_path(self, states: list[np.ndarray]) -> bool:
        """Certify every motion between consecutive states not certified yet: a pending
        one by finish_edge, another (a part of a motion, as a simplifier leaves) by
        check_edge; False at the first that fails, which is refused from then on, or at a
        refused one."""
        for qa, qb in zip(states[:-1], states[1:]):
            key = _edge_key(qa, qb)
            if key in self.certified:
                continue
            if key in self.refused:
                return False
            edge = self.pending.pop(key, None)
            if not (self._checker.check_edge(qa, qb) if edge is None
                    else self._checker.finish_edge(edge)):
                self.refused.add(key)
                return False
            self.certified.add(key)
        return True


def _bypass_certified(waypoints: np.ndarray, validator: _EdgeValidator) -> np.ndarray:
    """The (N, dof) waypoints without each one between the last kept and the next when the
    straight motion between those two is certified: already (validator.certified, to the
    bit), or, when the waypoint lies on it (a point of a straight stretch, within
    COLLINEAR rad), by the validator now (one check in place of the two its halves would
    get). The path stays certified and is no longer."""
    kept = [waypoints[0]]
    for i in range(1, len(waypoints) - 1):
        a, m, b = kept[-1], waypoints[i], waypoints[i + 1]
        if _edge_key(a, b) in validator.certified:
            continue
        if _on_segment(m, a, b) and validator.certify_path([a, b]):
            continue
        kept.append(m)
    kept.append(waypoints[-1])
    return np.array(kept)


def _on_segment(m: np.ndarray, a: np.ndarray, b: np.ndarray) -> bool:
    """Whether m lies on the straight motion a -> b, strictly between its ends, within
    COLLINEAR rad in every joint."""
    u = b - a
    length = float(np.dot(u, u))
    if length == 0.0:
        return False
    t = float(np.dot(m - a, u)) / length
    return 0.0 < t < 1.0 and float(np.abs(a + t * u - m).max()) <= COLLINEAR


def _edge_key(qa: np.ndarray, qb: np.ndarray) -> tuple[bytes, bytes]:
    a, b = qa.tobytes(), qb.tobytes()
    return (a, b) if a <= b else (b, a)


def _path_states(path, dof: int) -> list[np.ndarray]:
    """The states (dof,) rad of an OMPL path, in order."""
    return [_to_array(path.getState(i), dof) for i in range(path.getStateCount())]


def _to_array(state, dof: int) -> np.ndarray:
    return np.array(_values(dof)(state))


@functools.cache
def _values(dof: int):
    """A state's dof values as a tuple, in one C call (operator.itemgetter): about 0.4 us
    where indexing it from Python costs 1.2 (the planner converts about 400 states a
    problem)."""
    get = operator.itemgetter(*range(dof))
    return get if dof > 1 else (lambda state: (get(state),))


@dataclass
class _Setup:
    """An OMPL space, planner and validators bound to one checker (kept alive together:
    OMPL calls back into the Python objects)."""

    checker: CollisionChecker
    si: ob.SpaceInformation
    planner: ob.Planner
    validator: _EdgeValidator
    states_checked: list
    queries: int = 0


class RoadmapCache:
    """Multi-query roadmaps (PRM, PRM*) per checker, planner type and parameters, reused
    across requests and grown by each query that needs more (notes 5.3). Least recently
    used entries are dropped beyond `size`. Not thread-safe: one per worker."""

    def __init__(self, size: int = 8):
        self.size = size
        self._items: OrderedDict[tuple, _Setup] = OrderedDict()

    def get(self, checker: CollisionChecker, options: PlannerOptions) -> _Setup | None:
        key = _roadmap_key(checker, options)
        setup = self._items.get(key)
        if setup is None or setup.checker is not checker:
            return None
        self._items.move_to_end(key)
        return setup

    def put(self, checker: CollisionChecker, options: PlannerOptions, setup: _Setup) -> None:
        self._items[_roadmap_key(checker, options)] = setup
        while len(self._items) > self.size:
            self._items.popitem(last=False)

    def clear(self) -> None:
        self._items.clear()


def _roadmap_key(checker: CollisionChecker, options: PlannerOptions) -> tuple:
    return id(checker), options.type, tuple(sorted(options.params.items()))


def plan_ompl(checker: CollisionChecker, start: np.ndarray, goals: np.ndarray,
              options: PlannerOptions, roadmaps: RoadmapCache | None = None) -> PlanResult:
    """Plan a free path from start ((dof,) rad) to any of goals ((k, dof) rad), all
    already known valid.

    With `roadmaps`, PRM and PRM* reuse the roadmap of earlier queries on the same checker
    (unless options.fresh_roadmap); a reused roadmap's samples depend on the queries before,
    so only a fresh one is reproducible from the seed alone.
    With options.escape, a non-optimizing planner that has checked options.escape_after
    edges without a solution, while the start's or a goal's tip is confined, starts the
    query again with the ends of their escape motions (planner/escape.py) as further start
    and goal states; a path through one comes back along its escape. When neither is
    confined, its solve goes on where it stopped.
    With options.lazy, a single-query, non-optimizing planner takes an edge before the
    certification of its uncertain pieces, which only the edges of its solution get; a
    solution whose pending edge fails is dropped and the search goes on (_solve_certified).
    Raises PlanningTimedOut when nothing is found within the time limit and
    PlanningFailed when the planner stops without an exact solution.
    """
    dof = checker.robot.dof
    spec = PLANNERS[options.type]
    seed = run_seed(options.seed)
    # OMPL seeds every RNG it creates from this sequence: fresh objects per request
    # after setSeed make the run reproducible.
    ou.RNG.setSeed(seed)
    setup = None
    if roadmaps is not None and spec.multi_query and not options.fresh_roadmap:
        setup = roadmaps.get(checker, options)
    reused = setup is not None
    if setup is None:
        setup = _new_setup(checker, options)
        if roadmaps is not None and spec.multi_query:
            roadmaps.put(checker, options, setup)
    else:
        setup.planner.clearQuery()
    si, planner, validator = setup.si, setup.planner, setup.validator
    edges_before, states_before = validator.edges, setup.states_checked[0]
    setup.queries += 1

    goals = np.atleast_2d(goals)
    first_solution = spec.optimizing and options.stop_on_first_solution
    pdef, reverse = _problem(si, spec, [start], goals, first_solution)
    planner.setProblemDefinition(pdef)
    planner.setup()

    validator.begin_query()
    lazy = options.lazy and not spec.optimizing and not spec.multi_query
    restarts = [0]
    t0 = time.perf_counter()
    time_limit = float(options.time_limit)
    deadline = t0 + time_limit
    # optimizing planners keep their whole time (their solutions reach the problem only when
    # solve returns, so an edge budget would cut their optimization short): no escapes.
    # Whether the start or a goal is confined (clearance bounds on convex stand-ins, a few
    # tenths of a millisecond: a tenth of a median Panda query's solve) is asked only of a
    # query the edge budget did not solve
    may_escape = options.escape and not spec.optimizing
    budget = validator.edges + options.escape_after if may_escape else None
    status = _solve_certified(planner, pdef, spec, options, deadline, validator, budget,
                              lazy, dof, restarts)
    escaping = False
    if may_escape and not pdef.hasExactSolution() and time.perf_counter() < deadline:
        escaping = any(confined(checker, q) for q in (start, *goals))
        if not escaping:        # the solve goes on with its trees
            status = _solve_certified(planner, pdef, spec, options, deadline, validator, None,
                                      lazy, dof, restarts)
    escapes, escape_stats = ([], []), {}
    if escaping:
        t_escape = time.perf_counter()
        escapes = (_escapes(checker, [start], validator, deadline),
                   _escapes(checker, goals, validator, deadline))
        escape_stats = {"escape_time_s": time.perf_counter() - t_escape,
                        "escapes_found": len(escapes[0]) + len(escapes[1])}
        # a new query (not every planner resumes a stopped solve): the escapes' ends as
        # extra starts and goals, the goals' first (RRT-Connect adds a further goal state
        # only once its goal tree has grown, which a confined goal's tree hardly does)
        pdef, reverse = _problem(si, spec, [start, *(e[-1] for e in escapes[0])],
                                 [*(e[-1] for e in escapes[1]), *goals], first_solution)
        if spec.multi_query:
            planner.clearQuery()        # the roadmap stays
        else:
            planner.clear()
        planner.setProblemDefinition(pdef)
        planner.setup()
        status = _solve_certified(planner, pdef, spec, options, deadline, validator, None,
                                  lazy, dof, restarts)
    planning_time = time.perf_counter() - t0
    status_type = status.getStatus()
    if status_type != ob.PlannerStatus.EXACT_SOLUTION or not pdef.hasExactSolution():
        if status_type in (ob.PlannerStatus.TIMEOUT, ob.PlannerStatus.APPROXIMATE_SOLUTION):
            raise PlanningTimedOut(f"{options.type} found no path within planner.time_limit = "
                                   f"{options.time_limit} s", field="planner.time_limit")
        raise PlanningFailed(f"{options.type} stopped without a solution: {status.asString()}")

    path = pdef.getSolutionPath()
    if reverse:
        path.reverse()
    used = _splice_escapes(si, path, dof, *escapes)
    if escape_stats:
        escape_stats["escapes_used"] = used
    t1 = time.perf_counter()
    passes, simplify_stats = 0, {}
    if options.simplify:
        # deterministic passes: drop vertices, rope shortcuts (ROPE_DELTA), drop again (at
        # delta 1.0 about as short as simplifyMax on MotionBenchMaker at a fifth of its edge
        # checks). They keep to planner.time_limit (from the solve's start): a pass starts
        # only while it is not spent, and past it the validator refuses every shortcut (one
        # pass took 25 s on a fine-meshed UR5 after a 0.8 s solve), so the plan stage ends
        # within about one edge check of the limit
        simplifier = og.PathSimplifier(si)
        validator.deadline = t0 + time_limit
        validator.exact_budget = SHORTCUT_EXACT_BUDGET
        over_budget = checker.over_budget
        try:
            for simplify_pass in (simplifier.reduceVertices,
                                  lambda p: simplifier.ropeShortcutPath(p, ROPE_DELTA),
                                  simplifier.reduceVertices):
                if time.perf_counter() - t0 >= time_limit:
                    break
                simplify_pass(path)
                passes += 1
        finally:
            validator.deadline, validator.exact_budget = math.inf, None
        simplify_stats["shortcuts_over_budget"] = checker.over_budget - over_budget
    simplify_time = time.perf_counter() - t1
    waypoints = np.array(_path_states(path, dof))
    end = goals[np.argmin(np.abs(goals - waypoints[-1]).max(axis=1))]
    waypoints[0], waypoints[-1] = start, end
    # a waypoint goes where the straight motion between its neighbours is certified (or,
    # the waypoint lying on it, gets certified): the time law stops at every waypoint, and
    # the rope shortcut leaves points of its subdivision on straight stretches (a quarter
    # of the interior waypoints of the UR5's box and cage answers)
    waypoints = _bypass_certified(waypoints, validator)
    # re-validation: every edge of the returned path certified free, by the validator when it
    # certified this very edge (same end states to the bit), else here (the ends replaced
    # by the request's start and goal, say)
    if not validator.certify_path(list(waypoints)):
        raise PlanningFailed("the planner's path failed re-validation")
    stats = {"states_checked": setup.states_checked[0] - states_before,
             "edges_checked": validator.edges - edges_before, "waypoints": len(waypoints),
             "simplify_passes": passes, **simplify_stats, **escape_stats}
    if lazy:
        stats.update(edges_pending=validator.accepted_pending, lazy_restarts=restarts[0])
    if spec.multi_query:
        stats.update(roadmap_milestones=planner.milestoneCount(), roadmap_edges=planner.edgeCount(),
                     roadmap_reused=reused, roadmap_queries=setup.queries)
    return PlanResult(path=waypoints, seed=seed, planning_time=planning_time,
                      simplify_time=simplify_time, stats=stats)


def _problem(si: ob.SpaceInformation, spec, starts, goals,
             first_solution: bool = False) -> tuple[ob.ProblemDefinition, bool]:
    """A query from the start states (the first is the request's) to any of the goals, and
    whether it is posed reversed; an optimizing planner's objective is met by any path when
    `first_solution` (OMPL's way to stop RRT*, PRM* and the like at their first solution:
    they report solutions to the problem only when solve returns, so the exact-solution
    condition alone waits for the time limit).

    A planner that takes goal states after the first on a thread of its own
    (spec.goals_on_thread: PRM, PRM*) would wait there for the interpreter lock that solve
    holds, for ever; it takes every start state before that thread begins. So a query with
    several goals goes to it reversed, from the goals to the request's start alone (start
    states of escapes dropped), and its solution path is to be reversed."""
    reverse = spec.goals_on_thread and len(goals) > 1
    if reverse:
        starts, goals = goals, starts[:1]
    pdef = ob.ProblemDefinition(si)
    for q in starts:
        pdef.addStartState(_state(si, q))
    if len(goals) == 1:
        pdef.setGoalState(_state(si, goals[0]))
    else:
        goal_set = ob.GoalStates(si)
        for g in goals:
            goal_set.addState(_state(si, g))
        pdef.setGoal(goal_set)
    if spec.optimizing:
        objective = ob.PathLengthOptimizationObjective(si)
        if first_solution:
            objective.setCostThreshold(ob.Cost(math.inf))
        pdef.setOptimizationObjective(objective)
    return pdef, reverse


def _solve(planner, pdef, spec, options: PlannerOptions, deadline: float,
           validator: _EdgeValidator, edge_budget: int | None):
    """planner.solve until `deadline` (time.perf_counter() s), an optimizing planner's
    first solution when options.stop_on_first_solution, or, with `edge_budget`, once the
    validator has checked that many edges without an exact solution. Every condition is
    OMPL's own, evaluated without Python: PRM evaluates it on a thread of its own, which
    would wait for the GIL that solve holds while it joins that thread."""
    condition = ob.timedPlannerTerminationCondition(max(deadline - time.perf_counter(), 0.0))
    if spec.optimizing and options.stop_on_first_solution:
        condition = ob.plannerOrTerminationCondition(
            condition, ob.exactSolnPlannerTerminationCondition(pdef))
    validator.stop_at = None if edge_budget is None else (edge_budget, pdef, condition)
    try:
        return planner.solve(condition)
    finally:
        validator.stop_at = None


def _solve_certified(planner, pdef, spec, options: PlannerOptions, deadline: float,
                     validator: _EdgeValidator, edge_budget: int | None, lazy: bool, dof: int,
                     restarts: list[int]):
    """_solve; with `lazy`, the motions of the solution not certified yet are then
    certified, and while one fails (it is refused from then on) the solution is dropped and
    the search goes on (from empty trees every LAZY_CLEAR_EVERY-th time) until a solution
    certifies or the deadline passes. restarts[0] counts the solutions dropped."""
    while True:
        validator.lazy = lazy
        try:
            status = _solve(planner, pdef, spec, options, deadline, validator, edge_budget)
        finally:
            validator.lazy = False
        if not lazy or not pdef.hasExactSolution():
            return status
        path = pdef.getSolutionPath()
        if validator.certify_path(_path_states(path, dof)):
            return status
        restarts[0] += 1
        pdef.clearSolutionPaths()
        if restarts[0] % LAZY_CLEAR_EVERY == 0:
            planner.clear()
        if time.perf_counter() >= deadline:
            return ob.PlannerStatus(ob.PlannerStatus.TIMEOUT)


def _escapes(checker: CollisionChecker, states, validator: _EdgeValidator,
             deadline: float) -> list[np.ndarray]:
    """The escape motions (planner/escape.py) of the states that have one, each (K, dof)
    from its state; their edges, certified on the way, join the validator's memory."""
    found = []
    for q in states:
        path = escape_path(checker, q, deadline)
        if path is not None:
            found.append(path)
            validator.certified.update(_edge_key(a, b) for a, b in zip(path[:-1], path[1:]))
    return found


def _splice_escapes(si: ob.SpaceInformation, path, dof: int, starts: list[np.ndarray],
                    goals: list[np.ndarray]) -> int:
    """Extend a solution that begins at a start escape's end back along it to the start, and
    one that ends at a goal escape's end on along it to the goal; the number extended."""
    used = 0
    for escapes, first, extend in ((starts, True, path.prepend), (goals, False, path.append)):
        end = _to_array(path.getState(0 if first else path.getStateCount() - 1), dof)
        for escape in escapes:
            if np.array_equal(end, escape[-1]):
                for q in escape[-2::-1]:      # prepended one by one: the start comes first
                    extend(_state(si, q))
                used += 1
                break
    return used


def _new_setup(checker: CollisionChecker, options: PlannerOptions) -> _Setup:
    robot = checker.robot
    dof = robot.dof
    space = ob.RealVectorStateSpace(dof)
    bounds = ob.RealVectorBounds(dof)
    for k in range(dof):
        bounds.setLow(k, float(robot.lower[k]))
        bounds.setHigh(k, float(robot.upper[k]))
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    states_checked = [0]
    values = _values(dof)

    def is_valid(state) -> bool:
        states_checked[0] += 1
        return checker.is_valid(np.array(values(state)))

    si.setStateValidityChecker(is_valid)
    validator = _EdgeValidator(si, checker, dof)
    si.setMotionValidator(validator)
    si.setup()
    spec = PLANNERS[options.type]
    planner = spec.cls(si)
    for key, value in {**spec.defaults, **options.params}.items():
        setter, kind = spec.params[key]
        getattr(planner, setter)(kind(value))
    return _Setup(checker=checker, si=si, planner=planner, validator=validator,
                  states_checked=states_checked)


def _state(si: ob.SpaceInformation, q: np.ndarray):
    state = si.allocState()
    for k in range(len(q)):
        state[k] = float(q[k])
    return state
