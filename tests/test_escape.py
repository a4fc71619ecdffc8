"""Escape motions (planner/escape.py): a goal inside a cage is left straight back along the
last joint's axis, every edge free under an independent dense check, and planning to it
goes through the escape."""

import dataclasses
import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest

from zenplan.collision import CollisionChecker
from zenplan.pipeline import load_problem
from zenplan.planner import PlannerOptions, plan
from zenplan.planner.escape import CLEARANCE, confined, escape_path, tip_bodies
from zenplan.request import parse_request
from zenplan.tools.problems import load_problems
from zenplan.worlds import load_world
from zenplan.worlds.model import Placed, Shape

from dense_check import DenseChecker
from support import MBM, ROOT

GAP = 0.02          # m between the hand and each side wall
INSERTION = 0.05    # m of the hand inside the cage
WALL = 0.01         # m


def _cage(world, q) -> tuple[Placed, ...]:
    """Five walls around the hand at q, open towards the wrist: the hand's box corners in
    the last joint's frame give the inner size."""
    model = world.robot.model
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    tip = model.njoints - 1
    tool = data.oMi[tip]
    corners = []
    for g in world.robot.geometries:
        if g.link != "arm7_hand":
            continue
        half = np.asarray(g.shape.size) / 2
        for signs in np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).T.reshape(-1, 3):
            placed = data.oMf[model.getFrameId(g.link)].act(g.pose[:3, :3] @ (signs * half) + g.pose[:3, 3])
            corners.append(tool.actInv(placed))
    corners = np.array(corners)
    low, high = corners.min(axis=0), corners.max(axis=0)
    x0, x1 = low[0] - GAP, high[0] + GAP
    y0, y1 = low[1] - GAP, high[1] + GAP
    z0, z1 = high[2] - INSERTION, high[2] + 0.01          # opening plane, floor

    def wall(name, lo, hi):
        lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
        pose = np.eye(4)
        pose[:3, :3] = tool.rotation
        pose[:3, 3] = tool.act((lo + hi) / 2)
        return Placed(name=name, shape=Shape("box", size=tuple(hi - lo)), pose=pose)

    return (wall("cage_floor", (x0 - WALL, y0 - WALL, z1), (x1 + WALL, y1 + WALL, z1 + WALL)),
            wall("cage_x0", (x0 - WALL, y0 - WALL, z0), (x0, y1 + WALL, z1)),
            wall("cage_x1", (x1, y0 - WALL, z0), (x1 + WALL, y1 + WALL, z1)),
            wall("cage_y0", (x0, y0 - WALL, z0), (x1, y0, z1)),
            wall("cage_y1", (x0, y1, z0), (x1, y1 + WALL, z1)))


@pytest.fixture(scope="module")
def caged():
    world = load_world("arm7_table")
    goal = world.configurations["goal"]
    world = dataclasses.replace(world, obstacles=world.obstacles + _cage(world, goal))
    checker = CollisionChecker(world)
    assert checker.is_valid(goal) and checker.is_valid(world.configurations["start"])
    return world, checker, goal


def _tool_poses(world, path):
    model = world.robot.model
    data = model.createData()
    out = []
    for q in path:
        pin.forwardKinematics(model, data, q)
        out.append(data.oMi[model.njoints - 1].copy())
    return out


def test_a_caged_goal_escapes_straight_back_along_the_tool_axis(caged):
    world, checker, goal = caged
    path = escape_path(checker, goal)
    assert path is not None and len(path) > 2
    assert np.array_equal(path[0], goal)
    poses = _tool_poses(world, path)
    axis = poses[0].rotation[:, 2]
    for pose in poses:
        moved = pose.translation - poses[0].translation
        # along -axis (out of the opening), orientation kept, within the line tolerance
        assert np.linalg.norm(moved + (moved @ -axis) * axis) < 2e-3
        assert moved @ -axis >= -1e-9
        assert np.abs(pin.log3(pose.rotation @ poses[0].rotation.T)).max() < 2e-3
    travelled = (poses[-1].translation - poses[0].translation) @ -axis
    assert travelled > INSERTION     # the hand is out of the cage
    assert checker.world_clearance_bound(path[-1], tip_bodies(checker)) >= CLEARANCE
    assert confined(checker, goal) and not confined(checker, path[-1])
    assert not DenseChecker(world).path_collides(path, 1e-3)


def test_a_free_tip_needs_no_escape():
    world = load_world("arm7_table")
    checker = CollisionChecker(world)
    assert escape_path(checker, world.configurations["ready"]) is None


def test_planning_into_the_cage_goes_through_the_escape(caged):
    world, checker, goal = caged
    start = world.configurations["start"]
    options = PlannerOptions(time_limit=20.0, seed=3, escape_after=0)
    result = plan(checker, start, goal, options)
    assert result.stats["escapes_used"] >= 1
    assert np.array_equal(result.path[0], start) and np.array_equal(result.path[-1], goal)
    assert not DenseChecker(world).path_collides(result.path, 2e-3)
    again = plan(checker, start, goal, options)
    assert np.array_equal(again.path, result.path)          # same seed, same path


def test_planning_out_of_the_cage_begins_along_the_escape(caged):
    world, checker, inside = caged
    outside = world.configurations["start"]
    result = plan(checker, inside, outside, PlannerOptions(time_limit=20.0, seed=3,
                                                           escape_after=0))
    assert result.stats["escapes_used"] >= 1
    assert np.array_equal(result.path[0], inside) and np.array_equal(result.path[-1], outside)
    assert not DenseChecker(world).path_collides(result.path, 2e-3)


def test_without_escape_the_planner_reports_none(caged):
    world, checker, goal = caged
    options = PlannerOptions(time_limit=20.0, seed=3, escape=False)
    result = plan(checker, world.configurations["start"], goal, options)
    assert "escapes_used" not in result.stats


@pytest.mark.mbm
def test_a_goal_with_joints_at_their_limits_escapes_by_moving_them_away(tmp_path):
    """bench/scenes.py's Panda cage problem 53 (seed 1): the goal's first joint sits at its
    limit, and the hand's straight way out moves it away from there. The escape's steps weight down only motion towards a limit (weighted
    least norm); weighting every motion of a joint near its limit stopped this escape after
    6 cm, inside the cage, and left the problem unsolved in 30 s."""
    urdf, srdf = MBM / "panda" / "panda.urdf", MBM / "panda" / "panda.srdf"
    subprocess.run([sys.executable, str(ROOT / "bench" / "scenes.py"), "--urdf", str(urdf),
                    "--srdf", str(srdf), "--group", "panda_arm", "--start-state", "ready",
                    "--tcp", "panda_hand", "--family", "cage", "--first", "53", "--count", "1",
                    "--seed", "1", "--out", str(tmp_path)], check=True, capture_output=True,
                   timeout=300)
    problem, = load_problems([str(tmp_path / "cage_panda")], urdf=str(urdf), srdf=str(srdf))
    loaded = load_problem(parse_request(problem.request))
    checker = CollisionChecker(loaded.world)
    goal = np.asarray(loaded.goal, dtype=float)
    robot = checker.robot
    assert np.minimum(goal - robot.lower, robot.upper - goal).min() < 1e-9
    path = escape_path(checker, goal)
    assert path is not None and np.array_equal(path[0], goal)
    assert checker.world_clearance_bound(path[-1], tip_bodies(checker)) >= CLEARANCE
    assert not DenseChecker(loaded.world).path_collides(path, 2e-3)
