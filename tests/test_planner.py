import numpy as np
import pytest

from collision import CollisionChecker
from dense_check import DenseChecker
from planner import PlannerOptions, plan
from worlds import load_world
from worlds.errors import InvalidRequest, PlanningTimedOut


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


def test_path_is_free_at_a_tenth_of_the_planning_resolution(world, result):
    resolution = PlannerOptions().resolution
    assert not DenseChecker(world).path_collides(result.path, resolution / 10)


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


@pytest.mark.parametrize("planner_type", [t for t in __import__("planner").PLANNER_TYPES])
def test_every_planner_solves_the_wall_world(world, planner_type):
    checker = CollisionChecker(world)
    options = PlannerOptions(type=planner_type, time_limit=0.5, seed=2, stop_on_first_solution=True)
    result = plan(checker, world.configurations["start"], world.configurations["goal"], options)
    assert not DenseChecker(world).path_collides(result.path, options.resolution / 10)


def test_planner_parameters_are_validated():
    assert PlannerOptions(type="rrtstar", params={"range": 0.3, "rewire_factor": 1.2}).params["range"] == 0.3
    with pytest.raises(InvalidRequest, match="valid: range"):
        PlannerOptions(type="rrtconnect", params={"rewire_factor": 1.0})
    with pytest.raises(InvalidRequest, match="params.range must be float"):
        PlannerOptions(type="rrtconnect", params={"range": "far"})


def test_every_registered_setter_exists():
    from planner.registry import PLANNERS

    for spec in PLANNERS.values():
        for setter, _ in spec.params.values():
            assert hasattr(spec.cls, setter), (spec.ompl_class, setter)
