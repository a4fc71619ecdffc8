"""Collision checking on the shared MotionBenchMaker Panda problems (../shared/mbm)."""


import numpy as np
import pytest

from zenplan.collision import CollisionChecker
from zenplan.worlds.moveit import load_moveit_request, moveit_world

from dense_check import DenseChecker
from support import MBM

pytestmark = pytest.mark.mbm
URDF, SRDF = MBM / "panda" / "panda.urdf", MBM / "panda" / "panda.srdf"


def problems():
    for family in sorted((MBM / "problems").iterdir()):
        for request in sorted(family.glob("request*.yaml")):
            yield family.name, request.parent / request.name.replace("request", "scene"), request


def load(scene, request):
    problem = load_moveit_request(request)
    world = moveit_world(URDF, SRDF, scene, group=problem.group, joint_values=problem.start)
    names = world.robot.joint_names
    return world, np.array([problem.start[j] for j in names]), np.array([problem.goal[j] for j in names])


@pytest.mark.slow
def test_every_start_and_goal_is_valid_and_pushing_a_joint_into_the_scene_is_not():
    """MoveIt generated these states collision-free with FCL; ours must agree. Then joint 2
    of the goal is turned until the arm touches the scene (per the independent dense checker): that
    state must be invalid, and the last state before it valid."""
    disagreements, counted, pushed = [], 0, 0
    for family, scene, request in problems():
        world, start, goal = load(scene, request)
        checker, dense = CollisionChecker(world), DenseChecker(world)
        for name, q in (("start", start), ("goal", goal)):
            counted += 1
            if not checker.is_valid(q):
                disagreements.append(f"{family}/{request.stem} {name}: {checker.contacts(q)}")
        pushed += _push(world, checker, dense, goal, f"{family}/{request.stem}", disagreements)
    assert counted == 600
    assert pushed > 250
    assert not disagreements, "\n".join(disagreements[:20])


def _push(world, checker, dense, start, name, disagreements) -> int:
    """Turn one joint at a time (2, then 4, then 1, both ways) until the arm touches the scene."""
    for joint in (1, 3, 0):
        for end in (world.robot.upper[joint], world.robot.lower[joint]):
            previous = start
            for value in np.linspace(start[joint], end, 40)[1:]:
                q = start.copy()
                q[joint] = value
                if dense.world_contact(q):
                    if checker.is_valid(q):
                        disagreements.append(f"{name} joint {joint + 1} = {value:.3f}: reported valid")
                    if not dense.in_collision(previous) and not checker.is_valid(previous):
                        disagreements.append(f"{name} just before the push: reported invalid")
                    return 1
                previous = q
    return 0


def test_edges_reported_free_are_free_at_a_thousandth_of_a_radian():
    rng = np.random.default_rng(3)
    free = blocked = 0
    for family, scene, request in list(problems())[::25]:
        world, start, goal = load(scene, request)
        checker, dense = CollisionChecker(world), DenseChecker(world)
        for _ in range(3):
            target = goal + rng.uniform(-0.4, 0.4, size=7)
            target = np.clip(target, world.robot.lower, world.robot.upper)
            qa = goal
            if checker.check_edge(qa, target):
                free += 1
                assert not dense.path_collides(np.vstack([qa, target]), 1e-3), (family, request.stem)
            else:
                blocked += 1
    assert free >= 5 and blocked >= 1


@pytest.mark.slow
def test_planned_paths_are_free_at_a_thousandth_of_a_radian():
    """RRT-Connect on two problems per family; every edge of the simplified path is
    re-checked at 1e-3 rad steps by the independent FCL checker."""
    from zenplan.planner import PlannerOptions, plan

    for family, scene, request in [p for k, p in enumerate(problems()) if k % 100 in (3, 50)]:
        world, start, goal = load(scene, request)
        result = plan(CollisionChecker(world), start, goal, PlannerOptions(seed=1, time_limit=10.0))
        np.testing.assert_array_equal(result.path[[0, -1]], [start, goal])
        assert not DenseChecker(world).path_collides(result.path, 1e-3), (family, request.stem)


def test_hand_folded_into_the_base_is_a_self_collision():
    world = moveit_world(URDF, SRDF)
    checker = CollisionChecker(world)
    q = np.array([-1.202, -0.413, -1.97, -2.899, 2.203, 3.308, -0.232])
    assert not checker.is_valid(q)
    pairs = {frozenset((c.first, c.second)) for c in checker.contacts(q)}
    assert frozenset(("panda_link0", "panda_hand")) in pairs
    assert DenseChecker(world).in_collision(q)


def test_srdf_disabled_pairs_are_never_reported():
    world = moveit_world(URDF, SRDF)
    checker = CollisionChecker(world)
    disabled = world.robot.disabled_pairs
    rng = np.random.default_rng(0)
    seen = 0
    for _ in range(300):
        q = rng.uniform(world.robot.lower, world.robot.upper)
        for c in checker.contacts(q):
            seen += 1
            assert frozenset((c.first, c.second)) not in disabled
    assert seen > 0


def test_ik_restarts_go_on_until_a_pose_among_obstacles_has_a_free_solution(monkeypatch):
    """The hand pose of MBM table_pick 5's goal: the first 16 restarts reach it only in
    collision with the scene. Restarts go on (planner/ik.py MAX_RESTARTS) until one is free:
    a valid configuration at the pose; capped at 16 the goal is INVALID_GOAL 'all in
    collision'."""
    import pinocchio as pin

    from zenplan.errors import InvalidGoal
    from zenplan.planner import ik
    from zenplan.planner.goals import PoseGoal

    folder = MBM / "problems" / "table_pick_panda"
    world, start, goal = load(folder / "scene0005.yaml", folder / "request0005.yaml")
    checker = CollisionChecker(world)
    model, data = world.robot.model, world.robot.model.createData()
    frame = model.getFrameId("panda_hand")
    pin.framesForwardKinematics(model, data, goal)
    pose = data.oMf[frame]
    q = pin.Quaternion(pose.rotation)
    target = PoseGoal("panda_hand", pose.translation.copy(), np.array([q.x, q.y, q.z, q.w]))
    solutions = ik.solve_pose(checker, target, seed=1, near=start, time_limit=5.0)
    for s in solutions:
        assert checker.is_valid(s)
        pin.framesForwardKinematics(model, data, s)
        assert np.linalg.norm(data.oMf[frame].translation - pose.translation) <= 1e-3
    monkeypatch.setattr(ik, "MAX_RESTARTS", 16)
    with pytest.raises(InvalidGoal, match="all in collision"):
        ik.solve_pose(checker, target, seed=1, near=start, time_limit=5.0)
