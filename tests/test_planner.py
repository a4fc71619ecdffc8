import numpy as np
import pytest

from zenplan.collision import CollisionChecker
from zenplan.errors import InvalidRequest, PlanningTimedOut
from zenplan.planner import PLANNER_TYPES, PlannerOptions, plan
from zenplan.planner.ompl_planner import _new_setup
from zenplan.planner.registry import PLANNERS
from zenplan.worlds import load_world

from dense_check import DenseChecker

# joint step (rad) of the independent re-check of planned paths
DENSE_STEP = 0.005


@pytest.fixture(scope="module")
def world():
    return load_world("planar2r_wall")


@pytest.fixture(scope="module")
def result(world):
    checker = CollisionChecker(world)
    return plan(checker, world.configurations["start"], world.configurations["goal"],
                PlannerOptions(seed=3))


def test_path_goes_around_the_wall(world, result):
    path = result.path
    np.testing.assert_array_equal(path[0], world.configurations["start"])
    np.testing.assert_array_equal(path[-1], world.configurations["goal"])
    assert len(path) >= 3  # the straight line is blocked
    assert result.seed == 3


def test_path_is_free_when_rechecked_densely(world, result):
    assert not DenseChecker(world).path_collides(result.path, DENSE_STEP)


def test_same_seed_same_path(world, result):
    again = plan(CollisionChecker(world), world.configurations["start"],
                 world.configurations["goal"], PlannerOptions(seed=3))
    np.testing.assert_array_equal(result.path, again.path)
    other = plan(CollisionChecker(world), world.configurations["start"],
                 world.configurations["goal"], PlannerOptions(seed=4))
    assert not np.array_equal(result.path, other.path)


def test_no_path_within_the_time_limit_is_timed_out(world):
    checker = CollisionChecker(world)
    with pytest.raises(PlanningTimedOut, match="time_limit"):
        plan(checker, world.configurations["start"], world.configurations["goal"],
             PlannerOptions(time_limit=1e-6))


def test_options_are_validated():
    with pytest.raises(InvalidRequest, match="type must be one of: prm, prmstar"):
        PlannerOptions(type="magic")
    with pytest.raises(InvalidRequest, match="time_limit"):
        PlannerOptions(time_limit=0.0)


@pytest.mark.parametrize("planner_type", PLANNER_TYPES)
def test_every_planner_solves_the_wall_world(world, planner_type):
    checker = CollisionChecker(world)
    # a budget a busy 2-core machine meets too (every planner needs well under 0.5 s alone)
    options = PlannerOptions(type=planner_type, time_limit=2.0, seed=2, stop_on_first_solution=True)
    result = plan(checker, world.configurations["start"], world.configurations["goal"], options)
    assert not DenseChecker(world).path_collides(result.path, DENSE_STEP)


@pytest.mark.parametrize("planner_type", [p for p in PLANNER_TYPES
                                         if p in PLANNERS and PLANNERS[p].optimizing])
def test_optimizing_planners_stop_at_their_first_solution_when_asked(world, planner_type):
    # without a met objective RRT*, PRM* and the like report their solution only when solve
    # returns: they would use the whole 30 s
    checker = CollisionChecker(world)
    options = PlannerOptions(type=planner_type, time_limit=30.0, seed=2,
                             stop_on_first_solution=True, fresh_roadmap=True)
    result = plan(checker, world.configurations["start"], world.configurations["goal"], options)
    assert result.planning_time < 10.0
    assert not DenseChecker(world).path_collides(result.path, DENSE_STEP)


def test_planner_parameters_are_validated():
    assert PlannerOptions(type="rrtstar", params={"range": 0.3, "rewire_factor": 1.2}).params["range"] == 0.3
    with pytest.raises(InvalidRequest, match="valid: range"):
        PlannerOptions(type="rrtconnect", params={"rewire_factor": 1.0})
    with pytest.raises(InvalidRequest, match="params.range must be float"):
        PlannerOptions(type="rrtconnect", params={"range": "far"})


def test_parameters_out_of_their_bounds_are_refused_and_the_bounds_are_accepted(world):
    """Values OMPL refuses (an exception), crashes on (FMT's radius_multiplier at 0.3 and
    less) or never returns from (a range of 1e-6 rad) are INVALID_REQUEST naming the field;
    every bound itself (just inside an excluded one) is taken by the planner's setter and
    its setup."""
    import math

    from zenplan.planner.registry import PARAM_BOUNDS

    checker = CollisionChecker(world)
    for name, (low, high, excluded) in PARAM_BOUNDS.items():
        holders = [t for t, spec in PLANNERS.items() if name in spec.params]
        assert holders, name
        for planner_type in holders:
            kind = PLANNERS[planner_type].params[name][1]
            below = low - (1 if kind is int else 1e-3 * max(abs(low), 1.0))
            for bad in (below, *((high + 1,) if math.isfinite(high) else ())):
                with pytest.raises(InvalidRequest, match=f"params.{name} must be") as e:
                    PlannerOptions(type=planner_type, params={name: kind(bad)})
                assert e.value.field == f"params.{name}"
            inside = low + (1 if kind is int else 1e-6) if excluded else low
            for good in (inside, *((high,) if math.isfinite(high) else ())):
                options = PlannerOptions(type=planner_type, params={name: kind(good)})
                setup = _new_setup(checker, options)
                setup.planner.setup()


def test_every_registered_setter_exists():
    from zenplan.planner.registry import PLANNERS

    for spec in PLANNERS.values():
        for setter, _ in spec.params.values():
            assert hasattr(spec.cls, setter), (spec.ompl_class, setter)


def _length(path: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())


def test_optimizing_planners_beat_rrtconnect_on_path_length(world):
    """Over 20 seeds without simplification, RRT* and PRM* (path-length objective, whole
    time limit) return shorter paths on average than RRT-Connect."""
    checker = CollisionChecker(world)
    start, goal = world.configurations["start"], world.configurations["goal"]

    def mean_length(planner_type, time_limit):
        return np.mean([_length(plan(checker, start, goal, PlannerOptions(
            type=planner_type, seed=seed, simplify=False, time_limit=time_limit)).path)
            for seed in range(1, 21)])

    connect = mean_length("rrtconnect", 1.0)
    assert mean_length("rrtstar", 0.2) < connect
    assert mean_length("prmstar", 0.2) < connect


def test_goal_sets_reach_one_of_their_states(world):
    checker = CollisionChecker(world)
    goals = np.array([world.configurations["goal"], world.configurations["folded"]])
    result = plan(checker, world.configurations["start"], goals, PlannerOptions(seed=5))
    assert any(np.array_equal(result.path[-1], g) for g in goals)
    assert not DenseChecker(world).path_collides(result.path, DENSE_STEP)


# plans from planar2r_wall's start to a set of two goals with every OMPL planner, printing
# per planner the goal index the path ends at and the path (JSON); run in a child process
GOAL_SET_SCRIPT = """
import json, sys
import numpy as np
from zenplan.collision import CollisionChecker
from zenplan.planner import PlannerOptions, plan
from zenplan.planner.registry import PLANNERS
from zenplan.worlds import load_world
world = load_world("planar2r_wall")
checker = CollisionChecker(world)
goals = np.array([world.configurations["goal"], world.configurations["folded"]])
for planner_type in sorted(PLANNERS):
    result = plan(checker, world.configurations["start"], goals, PlannerOptions(
        type=planner_type, seed=5, time_limit=1.0, stop_on_first_solution=True))
    ends = [k for k, g in enumerate(goals) if np.array_equal(result.path[-1], g)]
    print(json.dumps({"planner": planner_type, "ends": ends, "path": result.path.tolist()}),
          flush=True)
"""


def test_every_planner_reaches_one_of_a_goal_set(world):
    """PRM and PRM* take goal states after the first on a search thread of their own, where
    zenplan's Python validity and motion callbacks would wait for ever for the interpreter
    lock that solve holds (planner/ompl_planner.py `_problem` poses such a query reversed).
    Every planner must end at one of the goals, on a free path, within its time limit; in a
    child process, so that a deadlock fails this test instead of hanging the suite."""
    import json
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", GOAL_SET_SCRIPT], capture_output=True,
                         text=True, timeout=60)
    assert out.returncode == 0, out.stderr[-2000:]
    rows = [json.loads(line) for line in out.stdout.splitlines()]
    assert [row["planner"] for row in rows] == sorted(PLANNERS)
    start = world.configurations["start"]
    dense = DenseChecker(world)
    for row in rows:
        path = np.array(row["path"])
        assert len(row["ends"]) == 1, row["planner"]
        np.testing.assert_array_equal(path[0], start)
        assert not dense.path_collides(path, DENSE_STEP), row["planner"]


def test_a_lazily_taken_edge_that_fails_is_refused_and_the_search_goes_on(tmp_path):
    """planner.lazy: RRT (goal bias 0.5: its first extension is the straight edge) from qa
    to qb, whose straight edge grazes a 4 mm plate so that the fast layers leave it pending
    and its certification fails. The search takes it, finds the two-state path, certifies
    it, refuses the edge and goes on, several times; the path it returns is another, and
    free under the dense re-check. Eagerly the edge is refused at once: no restarts."""
    from zenplan.collision.checker import PendingEdge
    from support import plate_world_file, random_edges

    plate = load_world(str(plate_world_file(tmp_path)))
    checker = CollisionChecker(plate)
    for qa, qb in random_edges(checker, 4, 4000, 0.6):
        edge = checker.check_edge_lazily(qa, qb)
        if (isinstance(edge, PendingEdge) and not checker.finish_edge(edge)
                and checker.is_valid(qb)):
            break
    else:
        pytest.fail("no pending edge that fails")
    options = dict(type="rrt", seed=1, time_limit=2.0, params={"goal_bias": 0.5})
    lazy = plan(checker, qa, qb, PlannerOptions(**options))
    assert lazy.stats["lazy_restarts"] >= 1 and lazy.stats["edges_pending"] >= 1
    assert len(lazy.path) > 2
    assert not DenseChecker(plate).path_collides(lazy.path, 1e-3)
    eager = plan(checker, qa, qb, PlannerOptions(**options, lazy=False))
    assert "lazy_restarts" not in eager.stats
    assert not DenseChecker(plate).path_collides(eager.path, 1e-3)


# the informed planners and AORRTC on a goal equal to the start and one 0.05 rad from it,
# printing per request the path's length in states and planner_stats' `direct`
NEAR_GOAL_SCRIPT = """
import json
import numpy as np
from zenplan.collision import CollisionChecker
from zenplan.planner import PlannerOptions, plan
from zenplan.worlds import load_world
checker = CollisionChecker(load_world("planar2r_wall"))
start = np.zeros(2)
for planner_type in ("informed_rrtstar", "sorrtstar", "aorrtc"):
    for goal in (start, start + 0.05):
        result = plan(checker, start, goal, PlannerOptions(type=planner_type, time_limit=1.0))
        print(json.dumps([planner_type, len(result.path), result.stats.get("direct")]))
"""


def test_a_goal_the_start_reaches_straight_is_planned_without_a_planner():
    """A free straight edge from the start to the goal is the path (planner_stats direct),
    also for the planners that fail on such goals by themselves: informed RRT* and SORRT*
    raise on a goal equal to the start and sample for ever for one 0.05 rad from it, AORRTC
    reports it invalid. In a child process: a planner that never returns fails the test."""
    import json
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", NEAR_GOAL_SCRIPT], capture_output=True,
                         text=True, timeout=60)
    assert out.returncode == 0, out.stderr[-2000:]
    rows = [json.loads(line) for line in out.stdout.splitlines()]
    assert len(rows) == 6 and all(row[1:] == [2, True] for row in rows), rows


def test_prm_reuses_and_grows_its_roadmap_across_queries(world):
    from zenplan.planner import RoadmapCache

    checker = CollisionChecker(world)
    roadmaps = RoadmapCache()
    options = PlannerOptions(type="prm", seed=7, time_limit=1.0)
    start, goal, folded = (world.configurations[k] for k in ("start", "goal", "folded"))
    first = plan(checker, start, goal, options, roadmaps)
    second = plan(checker, folded, start, options, roadmaps)   # (folded -> goal is straight)
    assert not first.stats["roadmap_reused"] and second.stats["roadmap_reused"]
    assert second.stats["roadmap_queries"] == 2
    assert second.stats["roadmap_milestones"] >= first.stats["roadmap_milestones"] > 0
    for result in (first, second):
        assert not DenseChecker(world).path_collides(result.path, DENSE_STEP)
    fresh = plan(checker, start, goal, PlannerOptions(type="prm", seed=7, time_limit=1.0,
                                                      fresh_roadmap=True), roadmaps)
    assert not fresh.stats["roadmap_reused"]
    np.testing.assert_array_equal(fresh.path, first.path)   # a fresh roadmap is reproducible


def test_integer_time_limits_are_accepted(world):
    checker = CollisionChecker(world)
    result = plan(checker, world.configurations["start"], world.configurations["goal"],
                  PlannerOptions(time_limit=2, seed=3))
    assert len(result.path) >= 3


def test_potential_field_parameters_are_validated_in_the_request_options():
    with pytest.raises(InvalidRequest, match="not a parameter of potential_field"):
        PlannerOptions(type="potential_field", params={"range": 1.0})
    assert PlannerOptions(type="potential_field", params={"rho0": 0.2}).params["rho0"] == 0.2


def test_past_its_deadline_the_edge_validator_refuses_unchecked():
    """Simplification keeps to planner.time_limit: past the validator's deadline every
    motion is refused without a check (a shortcut is then not taken); before it, motions are
    checked as ever."""
    import time

    from zenplan.planner.ompl_planner import _new_setup

    world = load_world("planar2r_wall")
    checker = CollisionChecker(world)
    setup = _new_setup(checker, PlannerOptions(type="rrtconnect"))
    validator, space = setup.validator, setup.si
    a, b = space.allocState(), space.allocState()
    for k, x in enumerate(world.configurations["start"]):
        a[k], b[k] = x, x + 0.01
    assert validator.checkMotion(a, b) and validator.edges == 1
    validator.deadline = time.perf_counter() - 1.0
    assert not validator.checkMotion(a, b) and validator.edges == 1


def test_the_edge_validator_answers_a_repeated_edge_from_memory_either_way(world):
    """An edge asked again (either direction) gets the answer its check gave, free or not,
    without a second check; the answers are the checker's."""
    from zenplan.planner.ompl_planner import _new_setup, _state

    checker = CollisionChecker(world)
    setup = _new_setup(checker, PlannerOptions(seed=1))
    si, validator = setup.si, setup.validator
    start, goal = world.configurations["start"], world.configurations["goal"]
    free_end = start + 0.01 * (goal - start)
    assert checker.check_edge(start, free_end) and not checker.check_edge(start, goal)
    for qa, qb, expected in ((start, free_end, True), (start, goal, False)):
        a, b = _state(si, qa), _state(si, qb)
        before = validator.edges
        assert validator.checkMotion(a, b) is expected
        assert validator.checkMotion(b, a) is expected
        assert validator.checkMotion(a, b) is expected
        assert validator.edges == before + 1


def test_a_waypoint_between_the_ends_of_a_certified_motion_is_dropped(world):
    """The returned path loses each waypoint between two whose straight motion is certified
    (the time law stops at every waypoint): already, or, for a waypoint on that motion, by
    the validator then; the ends stay, and so does a corner the certified motions do not
    bypass."""
    from zenplan.planner.ompl_planner import _bypass_certified, _edge_key, _new_setup

    validator = _new_setup(CollisionChecker(world), PlannerOptions()).validator
    a = world.configurations["start"]
    c, d = a + np.array([0.02, 0.0]), a + np.array([0.02, 0.03])
    middle = a + 0.5 * (c - a)
    path = np.array([a, middle, c, d])
    # the point on a -> c goes, once the validator certifies a -> c; the corner c stays
    np.testing.assert_array_equal(_bypass_certified(path, validator), [a, c, d])
    assert _edge_key(a, c) in validator.certified and _edge_key(a, d) not in validator.certified
    # a motion certified already bypasses a corner too (each bypass from the last kept)
    validator.certified.add(_edge_key(d, a))
    np.testing.assert_array_equal(_bypass_certified(path, validator), [a, d])
    # a waypoint on a motion the validator refuses stays
    validator.certified.clear()
    validator.refused.add(_edge_key(a, c))
    np.testing.assert_array_equal(_bypass_certified(path, validator), path)
    np.testing.assert_array_equal(_bypass_certified(path[[0, 3]], validator), path[[0, 3]])
