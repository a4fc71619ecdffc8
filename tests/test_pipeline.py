import json
import threading

import numpy as np
import pytest

from zenplan.errors import Status
from zenplan.pipeline import run
from zenplan.request import MAX_REQUEST_BYTES, request_schema

BASE = {"world": "planar2r_wall", "start": "start", "goal": "goal"}


def test_success_has_every_part():
    response = run({**BASE, "id": "ok-1"})
    assert response.status is Status.SUCCESS, response.message
    out = response.to_dict()
    assert out["id"] == "ok-1"
    traj = out["trajectory"]
    n = len(traj["t"])
    for key in ("q", "qd", "qdd", "tau"):
        assert np.asarray(traj[key]).shape == (n, 2)
    assert np.allclose(np.diff(traj["t"])[:-1], 0.01)
    assert out["feasibility"]["torque_ok"] is True
    assert len(out["feasibility"]["peak_torque_ratio"]) == 2
    assert out["tracking"]["max_error"] < 1e-3
    assert set(out["timings_ms"]) == {"load", "plan", "timing", "dynamics", "verify", "tracking", "total"}
    # tracking ran on its own thread beside verification, timed by itself, and is over
    assert 0.0 < out["timings_ms"]["tracking"] < out["timings_ms"]["total"]
    assert not [t for t in threading.enumerate() if t.name == "zenplan-tracking"]
    json.dumps(out)  # plain JSON


@pytest.mark.parametrize("payload, status, field", [
    (b"{not json", Status.INVALID_REQUEST, "request"),
    (b"[1, 2]", Status.INVALID_REQUEST, "request"),
    (b'{"world": "planar2r_wall", "start": [0, NaN], "goal": "goal"}', Status.INVALID_REQUEST,
     "start[1]"),
    (b'{"world": "planar2r_wall", "start": "start", "goal": "goal", "planner": {"time_limit": '
     b'Infinity}}', Status.INVALID_REQUEST, "planner.time_limit"),
    ({**BASE, "start": [0.0, 0.0, 0.0]}, Status.INVALID_REQUEST, "start"),
    ({**BASE, "goal": [0.1]}, Status.INVALID_REQUEST, "goal"),
    ({**BASE, "start": [0.0, "x"]}, Status.INVALID_REQUEST, "start[1]"),
    ({**BASE, "start": "nowhere"}, Status.INVALID_REQUEST, "start"),
    ({**BASE, "world": "atlantis"}, Status.UNKNOWN_WORLD, "world"),
    ({**BASE, "start": [0.7854, 0.0]}, Status.INVALID_START, "start"),
    ({**BASE, "goal": [0.7854, 0.0]}, Status.INVALID_GOAL, "goal"),
    ({**BASE, "goal": [0.0, 3.0]}, Status.INVALID_GOAL, "goal"),
    ({**BASE, "planner": {"type": "nope"}}, Status.INVALID_REQUEST, "planner.type"),
    ({**BASE, "planner": {"time_limit": "5"}}, Status.INVALID_REQUEST, "planner.time_limit"),
    ({**BASE, "timing": {"dt": 0}}, Status.INVALID_REQUEST, "timing.dt"),
    ({**BASE, "tracking": {"speed": 1}}, Status.INVALID_REQUEST, "tracking.speed"),
    ({**BASE, "colour": "red"}, Status.INVALID_REQUEST, "colour"),
    (b" " * (MAX_REQUEST_BYTES + 1), Status.INVALID_REQUEST, "request"),
])
def test_bad_requests_get_a_status_and_the_field(payload, status, field):
    response = run(payload)
    assert response.status is status, response.message
    assert response.field == field
    assert field.split("[")[0].split(".")[-1] in response.message


def test_start_in_collision_names_the_pair():
    response = run({**BASE, "start": [0.7854, 0.0]})
    assert response.status is Status.INVALID_START
    assert "link2 - wall" in response.message


def test_goal_out_of_limits_names_the_joint():
    response = run({**BASE, "goal": [0.0, 3.0]})
    assert "joint2" in response.message


def test_id_is_echoed_on_errors():
    assert run({**BASE, "id": "e-1", "world": "atlantis"}).id == "e-1"


def test_torque_infeasible():
    """A trajectory too fast for the motors fails the torque check, naming the joint (0)."""
    from zenplan.dynamics import check_torque
    from zenplan.timing import Trajectory
    from zenplan.worlds import load_world

    robot = load_world("planar2r_wall").robot
    t = np.linspace(0, 1, 101)
    q = np.column_stack([np.sin(8 * t), 0 * t])
    qd = np.column_stack([8 * np.cos(8 * t), 0 * t])
    qdd = np.column_stack([-64 * np.sin(8 * t), 0 * t])
    report = check_torque(robot.model, robot.effort_limit, Trajectory(t, q, qd, qdd))
    assert not report.torque_ok and report.first_violation[1] == 0


def test_schema_lists_every_block():
    schema = request_schema()
    assert schema["required"] == ["world"]
    assert {"required": ["start", "goal"]} in schema["anyOf"]
    for block in ("planner", "timing", "dynamics", "tracking"):
        assert schema["properties"][block]["additionalProperties"] is False
    assert schema["properties"]["planner"]["properties"]["time_limit"]["default"] == 5.0


def _hand_pose(q):
    """World pose of arm7_hand at q, by pinocchio FK (independent of the IK solver)."""
    import pinocchio as pin

    from zenplan.worlds import load_world

    model = load_world("arm7_table").robot.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, np.asarray(q, dtype=float))
    M = data.oMf[model.getFrameId("arm7_hand")]
    return M.translation.copy(), pin.Quaternion(M.rotation).coeffs().copy()   # xyzw


def test_pose_goal_is_reached_within_tolerance():
    from zenplan.worlds import load_world

    goal_q = load_world("arm7_table").configurations["goal"]
    position, quat = _hand_pose(goal_q)
    request = {"world": "arm7_table", "start": "start",
               "goal": {"pose": {"frame": "arm7_hand", "position": position.tolist(),
                                 "orientation_xyzw": quat.tolist()},
                        "tolerance": {"position": 1e-3, "orientation": 1e-2}}}
    response = run(request)
    assert response.status is Status.SUCCESS, response.message
    assert response.planner_stats["ik_solutions"] >= 1
    reached, reached_quat = _hand_pose(response.path[-1])
    assert np.linalg.norm(reached - position) <= 1e-3
    assert 2 * np.arccos(min(1.0, abs(float(reached_quat @ quat)))) <= 1e-2
    np.testing.assert_allclose(response.trajectory["q"][-1], response.path[-1], atol=1e-9)


def test_unreachable_pose_goal_is_invalid_goal():
    response = run({"world": "arm7_table", "start": "start",
                    "goal": {"pose": {"frame": "arm7_hand", "position": [3.0, 0.0, 0.5]}}})
    assert response.status is Status.INVALID_GOAL
    assert response.field == "goal.pose"
    bad = run({"world": "arm7_table", "start": "start",
               "goal": {"pose": {"frame": "nope", "position": [0.5, 0.0, 0.5]}}})
    assert bad.status is Status.INVALID_REQUEST and bad.field == "goal.pose.frame"


def test_potential_field_runs_through_the_pipeline():
    response = run({**BASE, "planner": {"type": "potential_field", "seed": 2}})
    assert response.status is Status.SUCCESS, response.message
    assert response.planner_stats["iterations"] > 0


@pytest.mark.parametrize("extra, field", [
    ({"timing": {"duration": 1e9}}, "timing.duration"),
    ({"tracking": {"settle_time": 1e9}}, "tracking.settle_time"),
    ({"timing": {"velocity_scale": 1e-300}}, "timing.velocity_scale"),
    ({"timing": {"acceleration_scale": 1e-300}}, "timing.acceleration_scale"),
    ({"tracking": {"dt": 1e-9}}, "tracking.dt"),
    ({"timing": {"duration": 200}, "verify": {"rate": 20000}}, "verify.rate"),
    ({"timing": {"duration": 100, "dt": 1e-4}}, "timing.dt"),
])
def test_requests_over_a_sample_cap_are_refused_naming_the_field(extra, field):
    """Before anything is allocated (these would take terabytes or hours): INVALID_REQUEST
    naming what breaks the cap, within a second."""
    response = run({**BASE, **extra})
    assert response.status is Status.INVALID_REQUEST and response.field == field, response.message
    assert "cap" in response.message and response.timings_ms["total"] < 1000


def test_deadline_s_is_validated():
    for bad in (0, -1, float("inf"), "soon", True, 1e6):
        response = run({**BASE, "deadline_s": bad})
        assert response.status is Status.INVALID_REQUEST and response.field == "deadline_s"
    assert run({**BASE, "deadline_s": 30}).ok


def test_planner_stats_say_where_the_collision_time_went():
    """Every collision layer is reported with its entries and seconds: each state and edge
    the planner checked entered the sphere layer at least once, the layers' seconds fit in
    the plan stage, and a request that fails to plan reports them too."""
    layers = ("spheres", "planes", "hulls", "pieces", "exact")
    out = run({**BASE, "planner": {"seed": 3}}).to_dict()
    stats = out["planner_stats"]
    report = stats["collision_layers"]
    assert tuple(report) == layers
    assert report["spheres"]["calls"] >= stats["states_checked"] + stats["edges_checked"]
    assert sum(report[k]["time_s"] for k in layers) * 1e3 <= out["timings_ms"]["plan"]
    assert all(report[k]["time_s"] > 0 for k in layers if report[k]["calls"])
    failed = run({**BASE, "planner": {"time_limit": 1e-6}}).to_dict()
    assert failed["status"] == "TIMED_OUT", failed["message"]
    assert set(failed["planner_stats"]["collision_layers"]) == set(layers)


def test_a_diverging_tracking_simulation_is_not_a_success():
    """A control step far too long for the gains (0.5 s at kp 400) makes the simulation
    diverge: TIMING_FAILED naming tracking.dt (MoveIt's CONTROL_FAILED), and the answer
    stays strict JSON (no inf or nan)."""
    answer = run({"world": "planar2r_wall", "start": "start", "goal": "goal",
                  "tracking": {"dt": 0.5}}).to_dict()
    assert answer["status"] == "TIMING_FAILED" and answer["field"] == "tracking.dt"
    assert answer["error_code"] == -4 and "diverged" in answer["message"]
    json.dumps(answer, allow_nan=False)


def test_a_boundary_velocity_the_path_following_fallback_cannot_keep_is_a_timing_failure():
    """A quintic law with a goal velocity whose corner-cutting motion collides falls back
    to TOPP-RA along the certified path, which cannot keep that velocity: the answer is
    TIMING_FAILED saying so, not INVALID_REQUEST (the request itself is valid)."""
    answer = run({"world": "arm7_table", "start": "start", "goal": "goal", "timing": {
        "method": "quintic", "duration": 10.0,
        "goal_velocity": [0.173, -0.268, 0.099, 0.187, 0.216, 0.297, -0.119]}}).to_dict()
    assert answer["status"] == "TIMING_FAILED", answer["message"]
    assert "collides" in answer["message"] and answer["field"] == "timing.goal_velocity"
