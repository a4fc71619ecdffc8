"""bench/scenes.py's goals inside a box or cage (its default, --goals way_in): the tool of
each goal can be drawn straight back out of the opening. Re-checked here apart from the
generator's own check: the motion followed with planner.ik.descend until every point of
the hand's and fingers' meshes is above the rim, and that motion re-checked densely by the
independent checker of tests/dense_check.py."""

import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest

from zenplan.pipeline import load_problem
from zenplan.planner.goals import PoseGoal
from zenplan.planner.ik import descend
from zenplan.request import parse_request
from zenplan.tools.problems import load_problems

from dense_check import DenseChecker
from support import MBM, ROOT

pytestmark = pytest.mark.mbm
TCP = "panda_hand"
TOOL_LINKS = ("panda_hand", "panda_leftfinger", "panda_rightfinger")
STEP = 0.01             # m of tcp travel per step back
MAX_STEPS = 40          # the generator's way in is at most insertion + tip + 2 cm (< 0.4 m)
DENSE_STEP = 0.002      # rad


def _tool_points(world, q: np.ndarray) -> np.ndarray:
    """(N, 3) world points of the hand's and fingers' collision meshes at q."""
    model, data = world.robot.model, world.robot.model.createData()
    pin.framesForwardKinematics(model, data, q)
    points = []
    for g in world.robot.geometries:
        if g.link in TOOL_LINKS and g.shape.kind == "mesh":
            T = data.oMf[model.getFrameId(g.link)].homogeneous @ g.pose
            points.append(np.asarray(g.shape.vertices) @ T[:3, :3].T + T[:3, 3])
    return np.vstack(points)


def test_cage_goals_have_a_straight_way_out_of_the_opening(tmp_path):
    urdf, srdf = MBM / "panda" / "panda.urdf", MBM / "panda" / "panda.srdf"
    subprocess.run([sys.executable, str(ROOT / "bench" / "scenes.py"), "--urdf", str(urdf),
                    "--srdf", str(srdf), "--group", "panda_arm", "--start-state", "ready",
                    "--tcp", TCP, "--family", "cage", "--count", "2", "--seed", "3",
                    "--out", str(tmp_path)], check=True, capture_output=True, timeout=300)
    folder = tmp_path / "cage_panda"
    problems = load_problems([str(folder)], urdf=str(urdf), srdf=str(srdf))
    assert len(problems) == 2
    for number, problem in enumerate(problems, 1):
        loaded = load_problem(parse_request(problem.request))
        world, goal = loaded.world, np.asarray(loaded.goal, dtype=float)
        obstacles = {o.name: o for o in world.obstacles}
        # the box frame: the floor's pose raised by half its thickness; the rim inner_depth above
        floor, side = obstacles["box_floor"], obstacles["box_side_front"]
        wall, inner_depth = floor.shape.size[2], side.shape.size[2]
        R_box = floor.pose[:3, :3]
        origin = floor.pose[:3, 3] + R_box[:, 2] * wall / 2

        def height(points):          # above the box's floor, along its axis
            return (points - origin) @ R_box[:, 2]

        assert height(_tool_points(world, goal)).min() < inner_depth    # the goal is inside
        model, data = world.robot.model, world.robot.model.createData()
        pin.framesForwardKinematics(model, data, goal)
        tcp = data.oMf[model.getFrameId(TCP)]
        quat = pin.Quaternion(tcp.rotation)
        xyzw = np.array([quat.x, quat.y, quat.z, quat.w])
        path = [goal]
        for k in range(1, MAX_STEPS + 1):
            if height(_tool_points(world, path[-1])).min() > inner_depth:
                break
            target = tcp.translation - tcp.rotation[:, 2] * k * STEP
            q = descend(world.robot, PoseGoal(TCP, target, xyzw), path[-1])
            assert q is not None, f"problem {number}: the tcp leaves its line {k} cm back"
            path.append(q)
        assert height(_tool_points(world, path[-1])).min() > inner_depth, number
        assert not DenseChecker(world).path_collides(np.array(path), DENSE_STEP), number
