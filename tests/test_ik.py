"""Pose goals by damped least squares (planner/ik.py) against forward kinematics and the
closed-form planar elbow IK, with the real collision checker."""

import math

import numpy as np
import pinocchio as pin
import pytest

from zenplan.collision import CollisionChecker
from zenplan.errors import InvalidGoal, InvalidRequest
from zenplan.planner.goals import PoseGoal, pose_goal_from_json
from zenplan.planner.ik import descend, solve_pose
from zenplan.worlds import load_world


@pytest.fixture(scope="module")
def arm7():
    return CollisionChecker(load_world("arm7_table"))


@pytest.fixture(scope="module")
def planar():
    return CollisionChecker(load_world("planar2r_wall"))


def _pose(checker, q, frame):
    """World pose (position (3,), rotation (3, 3)) of `frame` at q, by pinocchio FK."""
    model = checker.robot.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    M = data.oMf[model.getFrameId(frame)]
    return M.translation.copy(), M.rotation.copy()


def _random_valid(checker, rng):
    while True:
        q = rng.uniform(checker.robot.lower, checker.robot.upper)
        if checker.is_valid(q):
            return q


def _assert_solves(checker, goal, solutions):
    assert solutions
    R_goal = None
    if goal.orientation_xyzw is not None:
        x, y, z, w = goal.orientation_xyzw
        R_goal = pin.Quaternion(w, x, y, z).toRotationMatrix()
    for q in solutions:
        assert q.shape == (checker.robot.dof,) and q.dtype == np.float64
        assert checker.within_limits(q) and checker.is_valid(q)
        p, R = _pose(checker, q, goal.frame)
        assert np.linalg.norm(p - goal.position) <= goal.position_tolerance
        if R_goal is not None:
            assert np.linalg.norm(pin.log3(R.T @ R_goal)) <= goal.orientation_tolerance


@pytest.mark.parametrize("trial", range(4))
def test_round_trip_full_pose(arm7, trial):
    rng = np.random.default_rng(100 + trial)
    q_star = _random_valid(arm7, rng)
    p, R = _pose(arm7, q_star, "arm7_hand")
    goal = PoseGoal("arm7_hand", p, pin.Quaternion(R).coeffs().copy())
    near = arm7.world.configurations["ready"]
    solutions = solve_pose(arm7, goal, seed=trial, near=near)
    _assert_solves(arm7, goal, solutions)
    distances = [np.linalg.norm(q - near) for q in solutions]
    assert distances == sorted(distances)
    for a in range(len(solutions)):
        for b in range(a):
            assert np.max(np.abs(solutions[a] - solutions[b])) > 1e-4


def test_round_trip_position_only_from_start(arm7):
    q_star = arm7.world.configurations["goal"]
    p, _ = _pose(arm7, q_star, "arm7_link7")
    goal = PoseGoal("arm7_link7", p, None, position_tolerance=1e-4)
    start = arm7.world.configurations["start"]
    solutions = solve_pose(arm7, goal, seed=3, near=start, restarts=8, max_solutions=2)
    _assert_solves(arm7, goal, solutions)
    assert len(solutions) <= 2


def test_same_seed_same_solutions(arm7):
    p, R = _pose(arm7, arm7.world.configurations["start"], "arm7_hand")
    goal = PoseGoal("arm7_hand", p, pin.Quaternion(R).coeffs().copy())
    first = solve_pose(arm7, goal, seed=7)
    second = solve_pose(arm7, goal, seed=7)
    assert len(first) == len(second) > 0
    for a, b in zip(first, second):
        np.testing.assert_array_equal(a, b)


def _elbow_solutions(x, z):
    """Closed-form IK of the planar elbow (L1 = L2 = 1 m): both (q1, q2) reaching (x, z)."""
    c2 = (x * x + z * z - 2.0) / 2.0
    out = []
    for q2 in (math.acos(c2), -math.acos(c2)):
        q1 = math.atan2(z, x) - math.atan2(math.sin(q2), 1.0 + math.cos(q2))
        out.append(np.array([q1, q2]))
    return out


def test_planar_elbow_closed_form(planar):
    x, z = 1.2, -0.6
    closed = _elbow_solutions(x, z)
    for q in closed:  # the closed form itself, checked by FK and the checker
        assert np.allclose(_pose(planar, q, "tip")[0], [x, 0.0, z], atol=1e-12)
        assert planar.is_valid(q)
    goal = PoseGoal("tip", np.array([x, 0.0, z]), None, position_tolerance=1e-6)
    near = planar.world.configurations["start"]
    solutions = solve_pose(planar, goal, seed=1, near=near)
    _assert_solves(planar, goal, solutions)
    assert len(solutions) == 2
    matched = [min(range(2), key=lambda k: np.max(np.abs(q - closed[k]))) for q in solutions]
    assert sorted(matched) == [0, 1]
    for q, k in zip(solutions, matched):
        np.testing.assert_allclose(q, closed[k], atol=1e-4)
    # sorted by distance to near: the first is the closed-form solution nearer the start
    nearest = min(closed, key=lambda q: np.linalg.norm(q - near))
    np.testing.assert_allclose(solutions[0], nearest, atol=1e-4)


def test_descend_follows_the_branch_it_starts_on(planar):
    """ik.descend: one run from the given state, no restarts: started near one closed-form
    elbow solution it ends at that one (not the other), and None when the pose is out of
    reach."""
    x, z = 1.2, -0.6
    goal = PoseGoal("tip", np.array([x, 0.0, z]), None, position_tolerance=1e-6)
    for closed in _elbow_solutions(x, z):
        q = descend(planar.robot, goal, closed + 0.05)
        assert q is not None
        np.testing.assert_allclose(q, closed, atol=1e-4)
    far = PoseGoal("tip", np.array([2.5, 0.0, 0.0]), None)        # beyond L1 + L2 = 2 m
    assert descend(planar.robot, far, np.zeros(2)) is None


def test_unreachable_pose(arm7):
    goal = PoseGoal("arm7_hand", np.array([3.0, 0.0, 0.5]), np.array([0.0, 0.0, 0.0, 1.0]))
    with pytest.raises(InvalidGoal) as e:
        solve_pose(arm7, goal, seed=1)
    assert e.value.field == "goal.pose" and "unreachable" in e.value.message


def test_position_inside_obstacle(arm7):
    goal = PoseGoal("arm7_hand", np.array([0.55, 0.0, 0.125]), None)  # centre of the box
    with pytest.raises(InvalidGoal) as e:
        solve_pose(arm7, goal, seed=1)
    assert e.value.field == "goal.pose" and "in collision" in e.value.message


def test_unknown_frame(planar):
    goal = PoseGoal("gripper", np.array([1.0, 0.0, 1.0]), None)
    with pytest.raises(InvalidRequest) as e:
        solve_pose(planar, goal, seed=1)
    assert e.value.field == "goal.pose.frame"
    assert "gripper" in e.value.message and "tip" in e.value.message


GOOD = {"pose": {"frame": "arm7_hand", "position": [0.5, 0.1, 0.3],
                 "orientation_xyzw": [1.0, 0.0, 0.0, 0.0]},
        "tolerance": {"position": 0.002, "orientation": 0.02}}


def test_parse_good():
    goal = pose_goal_from_json(GOOD)
    assert goal.frame == "arm7_hand"
    np.testing.assert_array_equal(goal.position, [0.5, 0.1, 0.3])
    np.testing.assert_array_equal(goal.orientation_xyzw, [1.0, 0.0, 0.0, 0.0])
    assert (goal.position_tolerance, goal.orientation_tolerance) == (0.002, 0.02)
    bare = pose_goal_from_json({"pose": {"frame": "tip", "position": [1, 0, 1]}})
    assert bare.orientation_xyzw is None and bare.position_tolerance == 1e-3
    nearly = pose_goal_from_json({"pose": {**GOOD["pose"], "orientation_xyzw": [0, 0, 0, 1.0005]}})
    assert np.linalg.norm(nearly.orientation_xyzw) == pytest.approx(1.0, abs=1e-12)


def _with(path, value):
    """GOOD with the value at a dotted path replaced (None: removed)."""
    body = {"pose": dict(GOOD["pose"]), "tolerance": dict(GOOD["tolerance"])}
    *parents, key = path.split(".")
    target = body
    for p in parents:
        target = target[p]
    if value is None:
        del target[key]
    else:
        target[key] = value
    return body


@pytest.mark.parametrize("path, value, field", [
    ("pose.position", [0.5, float("nan"), 0.3], "goal.pose.position"),
    ("pose.position", [0.5, 0.1], "goal.pose.position"),
    ("pose.position", [0.5, 0.1, float("inf")], "goal.pose.position"),
    ("pose.position", None, "goal.pose.position"),
    ("pose.orientation_xyzw", [0.0, 0.0, 0.0, 2.0], "goal.pose.orientation_xyzw"),
    ("pose.orientation_xyzw", [0.0, 0.0, 1.0], "goal.pose.orientation_xyzw"),
    ("pose.frame", None, "goal.pose.frame"),
    ("pose.frame", 3, "goal.pose.frame"),
    ("pose.euler", [0, 0, 0], "goal.pose.euler"),
    ("tolerance.position", -1.0, "goal.tolerance.position"),
    ("tolerance.angle", 0.1, "goal.tolerance.angle"),
    ("pose", None, "goal.pose"),
    ("extra", 1, "goal.extra"),
])
def test_parse_errors(path, value, field):
    with pytest.raises(InvalidRequest) as e:
        pose_goal_from_json(_with(path, value))
    assert e.value.field == field
    assert field in e.value.message


def test_parse_field_prefix():
    with pytest.raises(InvalidRequest) as e:
        pose_goal_from_json({"pose": {"frame": "tip", "position": [1, 0]}}, field="goals[1]")
    assert e.value.field == "goals[1].pose.position"
