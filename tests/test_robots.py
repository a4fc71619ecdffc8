"""Robots beyond the Panda: the test robots of bench/robots.py on their fixed problems from
bench/scenes.py (tests/data/robots: URDF + SRDF per robot, meshes named by
package://example-robot-data/... URIs resolved against the installed package; problems in
problems/FAMILY_ROBOT/). Needs the optional extra `robots` (example-robot-data, and pycollada
for its .dae meshes); skipped without it.

ur5_gripper collides with high-resolution meshes, and building its sphere model takes long:
its tests are marked slow. Planned paths are re-checked every DENSE_STEP rad by the
independent checker of tests/dense_check.py, on the meshes as trimesh reads them (the
world's shapes).
"""

import filecmp
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from zenplan.worlds.moveit import load_moveit_request, moveit_world

from dense_check import DenseChecker
from support import ROOT, missing_robots_extra


MISSING = missing_robots_extra()
pytestmark = pytest.mark.skipif(
    MISSING is not None,
    reason=f"{MISSING} not installed: the test robots need the optional extra "
           "(pip install 'zenplan[robots]')")

DATA = Path(__file__).resolve().parent / "data" / "robots"
DENSE_STEP = 0.002      # rad, joint step of the independent re-check of planned paths
TIME_LIMIT = 10.0       # s, planning budget per problem
FINE = "ur5_gripper"
# robot -> the joints outside the planning group, locked (rad or m)
LOCKED = {
    "kinova_j2s6s200": {"j2s6s200_joint_finger_1", "j2s6s200_joint_finger_tip_1",
                        "j2s6s200_joint_finger_2", "j2s6s200_joint_finger_tip_2"},
    "ur5_gripper_coarse": {"panda_finger_joint1", "panda_finger_joint2"},
    FINE: {"panda_finger_joint1", "panda_finger_joint2"},
}


def _robot_param(name: str):
    return pytest.param(name, marks=pytest.mark.slow) if name == FINE else name


ROBOT_PARAMS = [_robot_param(name) for name in LOCKED]


def files(robot: str) -> tuple[Path, Path]:
    return DATA / robot / f"{robot}.urdf", DATA / robot / f"{robot}.srdf"


def problems(robot: str) -> list[tuple[str, Path, Path]]:
    """(family folder, scene, request) of the robot's fixed problems."""
    found = []
    for folder in sorted((DATA / "problems").glob(f"*_{robot}")):
        for request in sorted(folder.glob("request*.yaml")):
            found.append((folder.name, folder / request.name.replace("request", "scene"), request))
    return found


def load(robot: str, scene: Path, request: Path):
    """The world the pipeline builds for a problem, and its start and goal (rad)."""
    urdf, srdf = files(robot)
    problem = load_moveit_request(request)
    world = moveit_world(urdf, srdf, scene, group=problem.group, joint_values=problem.start)
    names = world.robot.joint_names
    return world, np.array([problem.start[j] for j in names]), np.array([problem.goal[j] for j in names])


# planned in `make check`; the pipeline's verify stage takes seconds on these robots, so the
# other problems are marked slow
QUICK = {"box_kinova_j2s6s200/request0002", "cage_ur5_gripper_coarse/request0002"}


def _problem_param(robot, family, scene, request):
    name = f"{family}/{request.stem}"
    marks = [] if name in QUICK else [pytest.mark.slow]
    return pytest.param(robot, scene, request, id=name, marks=marks)


PROBLEM_PARAMS = [_problem_param(robot, *problem) for robot in LOCKED for problem in problems(robot)]


def test_every_robot_has_problems_in_every_family():
    families = {folder.name.split("_", 1)[0] for folder in (DATA / "problems").iterdir()}
    assert families == {"table", "shelf", "box", "cage"}
    for robot in LOCKED:
        assert {f for f, _, _ in problems(robot)} == {f"{family}_{robot}" for family in families}


@pytest.mark.parametrize("robot", ROBOT_PARAMS)
def test_robot_loads_with_its_meshes_from_the_installed_package(robot):
    from zenplan.collision import CollisionChecker
    from zenplan.worlds.erd import erd_robots_dir
    from zenplan.worlds.srdf import load_srdf

    urdf, srdf = files(robot)
    states = load_srdf(srdf).group_states
    world = moveit_world(urdf, srdf, group="arm", joint_values=states[("gripper", "open")])
    robot_model = world.robot
    assert robot_model.dof == 6
    assert set(robot_model.locked) == LOCKED[robot]
    meshes = [g for g in robot_model.geometries if g.shape.kind == "mesh"]
    erd = erd_robots_dir().resolve()
    assert meshes and all(Path(g.shape.source).is_relative_to(erd) for g in meshes)
    finest = max(len(g.shape.faces) for g in meshes)
    assert finest > (10_000 if robot != "ur5_gripper_coarse" else 500)
    home = np.array([states[("arm", "home")][j] for j in robot_model.joint_names])
    assert CollisionChecker(world).is_valid(home)


@pytest.mark.parametrize("robot", ROBOT_PARAMS)
def test_starts_and_goals_are_valid_and_not_joined_by_a_free_straight_line(robot):
    from zenplan.collision import CollisionChecker

    for family, scene, request in problems(robot):
        world, start, goal = load(robot, scene, request)
        checker, dense = CollisionChecker(world), DenseChecker(world)
        for name, q in (("start", start), ("goal", goal)):
            assert checker.within_limits(q), (family, request.stem, name)
            assert checker.is_valid(q), (family, request.stem, name, checker.contacts(q))
            assert not dense.in_collision(q), (family, request.stem, name)
        assert not checker.check_edge(start, goal), (family, request.stem)


@pytest.mark.parametrize("robot, scene, request_path", PROBLEM_PARAMS)
def test_rrtconnect_solves_and_the_path_is_free_when_rechecked_densely(robot, scene, request_path):
    import zenplan

    urdf, srdf = files(robot)
    response = zenplan.plan({
        "world": {"urdf": str(urdf), "srdf": str(srdf), "moveit_scene": str(scene)},
        "moveit_request": str(request_path),
        "planner": {"type": "rrtconnect", "seed": 1, "time_limit": TIME_LIMIT}})
    assert response.status is zenplan.Status.SUCCESS, response.message
    world, start, goal = load(robot, scene, request_path)
    np.testing.assert_array_equal(response.path[[0, -1]], [start, goal])
    assert not DenseChecker(world).path_collides(response.path, DENSE_STEP)


@pytest.mark.slow
def test_robot_files_are_what_bench_robots_writes(tmp_path):
    subprocess.run([sys.executable, str(ROOT / "bench" / "robots.py"), "--out", str(tmp_path)],
                   check=True, capture_output=True)
    for robot in LOCKED:
        for path in files(robot):
            assert filecmp.cmp(path, tmp_path / robot / path.name, shallow=False), path.name


@pytest.mark.slow
def test_problems_are_what_bench_scenes_writes(tmp_path):
    # the fixed problems were drawn before --goals way_in (the default now) existed
    robot = "kinova_j2s6s200"
    subprocess.run([sys.executable, str(ROOT / "bench" / "scenes.py"), "--robot", robot,
                    "--robots", str(DATA), "--count", "2", "--seed", "1", "--goals", "first",
                    "--out", str(tmp_path)],
                   check=True, capture_output=True)
    for family, scene, request in problems(robot):
        for path in (scene, request):
            _assert_same_yaml(path, tmp_path / family / path.name)


def _assert_same_yaml(expected: Path, written: Path) -> None:
    """The same YAML document, numbers equal to 1e-12 relative: the joint values come out
    of an IK solve whose last digits follow the BLAS and numpy build."""
    def walk(a, b, where):
        if isinstance(a, dict):
            assert isinstance(b, dict) and a.keys() == b.keys(), where
            for k in a:
                walk(a[k], b[k], f"{where}.{k}")
        elif isinstance(a, list):
            assert isinstance(b, list) and len(a) == len(b), where
            for k, (x, y) in enumerate(zip(a, b)):
                walk(x, y, f"{where}[{k}]")
        elif isinstance(a, float):
            assert b == pytest.approx(a, rel=1e-12, abs=1e-12), where
        else:
            assert a == b, where

    walk(yaml.safe_load(expected.read_text()), yaml.safe_load(written.read_text()), expected.name)
