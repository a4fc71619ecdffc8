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
    with pytest.raises(InvalidRequest, match="type must be one of: rrtconnect"):
        PlannerOptions(type="magic")
    with pytest.raises(InvalidRequest, match="time_limit"):
        PlannerOptions(time_limit=0.0)
