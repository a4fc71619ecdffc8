"""MoveIt MotionPlanRequest semantics: velocity and acceleration scaling factors (a safety
matter: a request scaled to 0.1 must never run faster) and the allowed planning time."""

import numpy as np
import pytest
import yaml

from zenplan.errors import Status
from zenplan.pipeline import run

from support import MBM

pytestmark = pytest.mark.mbm
PANDA = MBM / "panda"


def _request(tmp_path, family="box_panda", **fields) -> dict:
    """MBM problem 1 of `family` with these MotionPlanRequest fields set."""
    data = yaml.safe_load((MBM / "problems" / family / "request0001.yaml").read_text())
    data.update(fields)
    path = tmp_path / "request.yaml"
    path.write_text(yaml.safe_dump(data))
    return {"world": {"urdf": str(PANDA / "panda.urdf"), "srdf": str(PANDA / "panda.srdf"),
                      "moveit_scene": str(MBM / "problems" / family / "scene0001.yaml")},
            "moveit_request": str(path)}


def _urdf_velocity_limits(answer) -> np.ndarray:
    from zenplan.worlds.srdf import load_srdf
    from zenplan.worlds.urdf import load_robot

    robot = load_robot(PANDA / "panda.urdf", srdf=load_srdf(PANDA / "panda.srdf"),
                       group="panda_arm")
    assert list(robot.joint_names) == answer["joint_names"]
    return robot.velocity_limit


@pytest.mark.parametrize("factor", [0.1, 0.5])
def test_velocity_scaling_bounds_the_peak_joint_speed(tmp_path, factor):
    """max_velocity_scaling_factor f: peak |qd| <= f x URDF limit on every joint, at the
    returned samples and at the 1 kHz verification."""
    answer = run(_request(tmp_path, max_velocity_scaling_factor=factor,
                          max_acceleration_scaling_factor=factor)).to_dict()
    assert answer["status"] == "SUCCESS", answer["message"]
    urdf = _urdf_velocity_limits(answer)
    np.testing.assert_allclose(answer["limits"]["velocity"], factor * urdf)
    peak = np.abs(np.array(answer["trajectory"]["qd"])).max(axis=0)
    assert np.all(peak <= factor * urdf * (1 + 1e-6)), peak / urdf
    assert max(answer["verification"]["limit_usage"]["velocity"]) <= 1 + 1e-6


@pytest.mark.parametrize("factor", [0, 1.0])
def test_a_factor_of_0_or_1_uses_the_full_limits(tmp_path, factor):
    answer = run(_request(tmp_path, max_velocity_scaling_factor=factor,
                          max_acceleration_scaling_factor=factor)).to_dict()
    assert answer["status"] == "SUCCESS", answer["message"]
    np.testing.assert_allclose(answer["limits"]["velocity"], _urdf_velocity_limits(answer))


@pytest.mark.parametrize("factor", [-0.5, 1.5])
def test_factors_outside_0_1_are_invalid(tmp_path, factor):
    response = run(_request(tmp_path, max_velocity_scaling_factor=factor))
    assert response.status is Status.INVALID_REQUEST
    assert response.field == "moveit_request.max_velocity_scaling_factor"


def test_inline_factors_override_the_file_and_the_smaller_scale_wins(tmp_path):
    request = _request(tmp_path, max_velocity_scaling_factor=0.5)
    answer = run({**request, "max_velocity_scaling_factor": 0.2}).to_dict()
    urdf = _urdf_velocity_limits(answer)
    np.testing.assert_allclose(answer["limits"]["velocity"], 0.2 * urdf)
    answer = run({**request, "timing": {"velocity_scale": 0.3}}).to_dict()
    np.testing.assert_allclose(answer["limits"]["velocity"], 0.3 * urdf)
    bad = run({**request, "max_velocity_scaling_factor": 2})
    assert bad.status is Status.INVALID_REQUEST and bad.field == "max_velocity_scaling_factor"


def test_allowed_planning_time_is_the_time_limit_unless_the_request_gives_one(tmp_path):
    """A 1e-6 s allowed_planning_time times out; planner.time_limit in the request wins."""
    request = _request(tmp_path, allowed_planning_time=1e-6)
    assert run(request).status is Status.TIMED_OUT
    assert run({**request, "planner": {"time_limit": 5.0}}).ok


# ------------------------------------------------------------------------- error codes

def test_error_codes_of_the_moveit_causes(tmp_path):
    """error_code carries moveit_msgs/msg/MoveItErrorCodes: start in collision -10, goal in
    collision -12, start outside its limits -26, an unknown group -15, goal constraints
    that are not joint constraints -16, success 1."""
    from zenplan.errors import MoveItCode

    assert run(_request(tmp_path)).to_dict()["error_code"] == MoveItCode.SUCCESS == 1
    problem = yaml.safe_load((MBM / "problems" / "box_panda" / "request0001.yaml").read_text())
    names = problem["start_state"]["joint_state"]["name"][:7]
    base = {k: v for k, v in _request(tmp_path).items() if k != "moveit_request"}
    inside = {"world": base["world"], "goal": dict(zip(names, [0.0, -0.785, 0, -2.356, 0, 1.571, 0.785]))}
    # the arm folded onto the box's floor, and a joint past its limit
    hit = dict(zip(names, [0.0, 1.2, 0.0, -0.5, 0.0, 1.6, 0.8]))
    assert run({**inside, "start": hit}).to_dict()["error_code"] == MoveItCode.START_STATE_IN_COLLISION == -10
    assert run({**inside, "start": inside["goal"], "goal": hit}).to_dict()["error_code"] == -12
    out = dict(inside["goal"], panda_joint1=9.0)
    assert run({**inside, "start": out}).to_dict()["error_code"] == MoveItCode.START_STATE_INVALID
    assert run(_request(tmp_path, group_name="no_such_group")).to_dict()["error_code"] == -15
    pose_only = _request(tmp_path, goal_constraints=[{"position_constraints": []}])
    assert run(pose_only).to_dict()["error_code"] == MoveItCode.INVALID_GOAL_CONSTRAINTS == -16


# ------------------------------------------------------------------------- planner choice

def test_planner_id_chooses_the_planner_unless_planner_type_is_given(tmp_path):
    # RRT* (single tree) solves table_pick_panda's first problem; box_panda's is too hard
    answer = run({**_request(tmp_path, "table_pick_panda", planner_id="RRTstarkConfigDefault"),
                  "planner": {"time_limit": 5.0, "stop_on_first_solution": True,
                              "attempts": 1}}).to_dict()
    assert answer["status"] == "SUCCESS", answer["message"]
    assert answer["planner_stats"]["planner"] == "rrtstar"
    answer = run({**_request(tmp_path, planner_id="RRTstarkConfigDefault"),
                  "planner": {"type": "rrtconnect"}}).to_dict()
    assert answer["planner_stats"]["planner"] == "rrtconnect"
    assert run(_request(tmp_path, planner_id="BKPIECEGood")).to_dict()["planner_stats"][
        "planner"] == "bkpiece"
    bad = run(_request(tmp_path, planner_id="MyFavouritePlanner"))
    assert bad.status is Status.INVALID_REQUEST and bad.field == "moveit_request.planner_id"
    assert "RRTConnectkConfigDefault" in bad.message


def test_attempts_keep_the_shortest_path(tmp_path):
    """num_planning_attempts 3: attempts with seeds 7, 8, 9; the answer's path is the
    shortest of the three single attempts'."""
    request = {**_request(tmp_path, num_planning_attempts=3),
               "planner": {"type": "rrtconnect", "seed": 7}}
    answer = run(request).to_dict()
    assert answer["status"] == "SUCCESS" and answer["planner_stats"]["attempts"] == 3

    def length(path):
        return float(np.linalg.norm(np.diff(np.array(path), axis=0), axis=1).sum())

    singles = [run({**_request(tmp_path), "planner": {"type": "rrtconnect", "seed": s,
                                                      "attempts": 1}}).to_dict()
               for s in (7, 8, 9)]
    assert length(answer["path"]) == pytest.approx(min(length(s["path"]) for s in singles))
    assert answer["seed"] in (7, 8, 9)


def test_a_pose_goal_from_position_and_orientation_constraints(tmp_path):
    """The hand's pose at the file's joint goal as a position constraint (a 2 mm sphere) and
    an orientation constraint (0.01 rad): solved through IK; the final hand pose is inside
    the region and within the angle, checked with pinocchio's forward kinematics."""
    import pinocchio as pin

    from zenplan.worlds.srdf import load_srdf
    from zenplan.worlds.urdf import load_robot

    robot = load_robot(PANDA / "panda.urdf", srdf=load_srdf(PANDA / "panda.srdf"),
                       group="panda_arm")
    data = yaml.safe_load((MBM / "problems" / "box_panda" / "request0001.yaml").read_text())
    goal = {c["joint_name"]: c["position"] for c in data["goal_constraints"][0]["joint_constraints"]}
    model, pdata = robot.model, robot.model.createData()
    frame = model.getFrameId("panda_hand")
    pin.framesForwardKinematics(model, pdata, np.array([goal[j] for j in robot.joint_names]))
    target = pdata.oMf[frame]
    quat = pin.Quaternion(target.rotation)
    constraints = [{
        "position_constraints": [{"link_name": "panda_hand", "constraint_region": {
            "primitives": [{"type": 2, "dimensions": [0.002]}],
            "primitive_poses": [{"position": target.translation.tolist(),
                                 "orientation": [0, 0, 0, 1]}]}}],
        "orientation_constraints": [{"link_name": "panda_hand",
                                     "orientation": [quat.x, quat.y, quat.z, quat.w],
                                     "absolute_x_axis_tolerance": 0.01,
                                     "absolute_y_axis_tolerance": 0.01,
                                     "absolute_z_axis_tolerance": 0.01}]}]
    answer = run({**_request(tmp_path, goal_constraints=constraints),
                  "planner": {"type": "rrtconnect"}}).to_dict()
    assert answer["status"] == "SUCCESS", answer["message"]
    assert answer["planner_stats"]["ik_solutions"] >= 1
    pin.framesForwardKinematics(model, pdata, np.array(answer["path"][-1]))
    reached = pdata.oMf[frame]
    assert np.linalg.norm(reached.translation - target.translation) <= 0.002 + 1e-9
    assert np.linalg.norm(pin.log3(reached.rotation @ target.rotation.T)) <= 0.01 + 1e-9


def test_path_constraints_are_refused(tmp_path):
    request = _request(tmp_path, path_constraints={"joint_constraints": [
        {"joint_name": "panda_joint1", "position": 0.0, "tolerance_above": 0.1,
         "tolerance_below": 0.1}]})
    response = run(request)
    assert response.status is Status.INVALID_REQUEST
    assert response.field == "moveit_request.path_constraints"


def test_primitive_types_as_ros2_integers(tmp_path):
    """BOX = 1, SPHERE = 2, CYLINDER = 3 load as their names do; CONE = 4 is refused."""
    from zenplan.worlds.moveit import moveit_world

    scene = yaml.safe_load((MBM / "problems" / "box_panda" / "scene0001.yaml").read_text())
    names = {"box": 1, "sphere": 2, "cylinder": 3}
    numbered = yaml.safe_load(yaml.safe_dump(scene))
    for obj in numbered["world"]["collision_objects"]:
        for prim in obj["primitives"]:
            prim["type"] = names[prim["type"]]
    paths = []
    for k, data in enumerate((scene, numbered)):
        paths.append(tmp_path / f"scene{k}.yaml")
        paths[-1].write_text(yaml.safe_dump(data))
    worlds = [moveit_world(PANDA / "panda.urdf", PANDA / "panda.srdf", p) for p in paths]
    for a, b in zip(worlds[0].obstacles, worlds[1].obstacles):
        assert a.shape.kind == b.shape.kind and np.allclose(a.pose, b.pose)
        assert (a.shape.size, a.shape.radius, a.shape.length) == (b.shape.size, b.shape.radius,
                                                                   b.shape.length)
    numbered["world"]["collision_objects"][0]["primitives"][0]["type"] = 4
    cone = tmp_path / "cone.yaml"
    cone.write_text(yaml.safe_dump(numbered))
    response = run({**_request(tmp_path), "world": {"urdf": str(PANDA / "panda.urdf"),
                                                    "srdf": str(PANDA / "panda.srdf"),
                                                    "moveit_scene": str(cone)}})
    assert response.status is Status.INVALID_REQUEST and "cone" in response.message.lower()


def test_a_scene_rewritten_at_the_same_path_is_read_again(tmp_path):
    """A server keeps loaded worlds; a scene file changed since must not be planned in as it
    was (the answer's world_hash already follows the file's content)."""
    import os

    from zenplan.pipeline import load_problem
    from zenplan.request import parse_request

    scene = yaml.safe_load((MBM / "problems" / "box_panda" / "scene0001.yaml").read_text())
    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump(scene))
    request = _request(tmp_path)
    request["world"]["moveit_scene"] = str(path)
    first = load_problem(parse_request(request)).world
    assert load_problem(parse_request(request)).world is first       # cached while unchanged
    scene["world"]["collision_objects"] = scene["world"]["collision_objects"][:2]
    path.write_text(yaml.safe_dump(scene))
    stat = path.stat()
    os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns + 1_000_000))   # a coarse clock
    again = load_problem(parse_request(request)).world
    assert len(first.obstacles) > 2 and len(again.obstacles) == 2
