"""The final verification stage and the time laws through the pipeline."""

import numpy as np
import pytest

from zenplan.collision import CollisionChecker
from zenplan.errors import Status
from zenplan.pipeline import run
from zenplan.timing import TimingOptions, time_parameterize
from zenplan.verify import VerifyOptions, verify_trajectory
from zenplan.worlds import load_world

from dense_check import DenseChecker

METHODS = ("toppra", "cubic", "quintic", "trapezoidal", "ruckig")


@pytest.fixture(scope="module")
def arm7():
    return load_world("arm7_table")


@pytest.mark.parametrize("method", METHODS)
def test_every_method_returns_a_verified_trajectory(method):
    out = run({"world": "arm7_table", "start": "start", "goal": "goal",
               "timing": {"method": method}}).to_dict()
    assert out["status"] == "SUCCESS", out["message"]
    v, limits = out["verification"], out["limits"]
    assert v["ok"] and v["collision_free"] and v["rate_hz"] == 1000.0
    assert max(v["limit_usage"]["velocity"]) <= 1 + 1e-6
    assert max(v["limit_usage"]["acceleration"]) <= 1 + 1e-6
    assert v["min_clearance"] > 0
    # the client can verify the samples itself against the limits block
    traj = out["trajectory"]
    assert np.all(np.abs(traj["qd"]) <= np.asarray(limits["velocity"]) * (1 + 1e-6))
    assert np.all(np.abs(traj["tau"]) <= np.asarray(limits["effort"]) * (1 + 1e-6))
    assert (limits["jerk"] is not None) == (method == "ruckig")
    # whatever the law, the motion is free: independent dense FCL check of the samples
    q = np.asarray(traj["q"])
    assert not DenseChecker(load_world("arm7_table")).path_collides(q, 0.005)


def test_a_trajectory_beyond_its_limits_fails_verification(arm7):
    checker = CollisionChecker(arm7)
    path = np.array([arm7.configurations["ready"], arm7.configurations["goal"]])
    robot = arm7.robot
    traj = time_parameterize(path, robot.velocity_limit, robot.acceleration_limit, TimingOptions())
    limits = {"velocity": (robot.velocity_limit * 0.5).tolist(),
              "acceleration": robot.acceleration_limit.tolist(), "jerk": None, "effort": None}
    report = verify_trajectory(traj, checker, limits, VerifyOptions())
    assert not report.ok
    kind, joint, at = report.violation
    assert kind == "velocity" and 0 < at < traj.duration
    used = np.abs(traj.qd).max(axis=0) / (robot.velocity_limit * 0.5)
    assert joint == robot.joint_names[int(np.argmax(used > 1 + 1e-6))] or used[robot.joint_names.index(joint)] > 1


def test_a_corner_cutting_law_that_collides_falls_back_to_the_exact_path():
    """planar2r_wall: the path bends around the wall; a cubic through its waypoints swings
    wide. Whatever the verification finds, SUCCESS means a collision-free verified motion."""
    out = run({"world": "planar2r_wall", "start": "start", "goal": "goal",
               "planner": {"seed": 3, "simplify": False}, "timing": {"method": "cubic"}}).to_dict()
    assert out["status"] == "SUCCESS", out["message"]
    assert out["verification"]["collision_free"]
    q = np.asarray(out["trajectory"]["q"])
    assert not DenseChecker(load_world("planar2r_wall")).path_collides(q, 0.002)


def test_toppra_is_time_optimal_against_the_trapezoidal_law_on_the_same_path():
    """Both follow the path exactly (trapezoidal with max_deviation 0 stops at corners). On a
    straight segment the trapezoidal profile in the path parameter is itself time-optimal,
    so TOPP-RA can only match it, up to its grid; with blends the trapezoidal law is faster
    because it leaves the path."""
    world = load_world("arm7_table")
    robot = world.robot
    path = np.array([world.configurations[k] for k in ("start", "ready", "goal")])
    durations = {m: time_parameterize(path, robot.velocity_limit, robot.acceleration_limit,
                                      TimingOptions(method=m, max_deviation=0.0)).duration
                 for m in ("toppra", "trapezoidal")}
    assert durations["toppra"] <= durations["trapezoidal"] * (1 + 1e-3)


def test_boundary_velocities_and_target_duration_reach_the_trajectory():
    out = run({"world": "planar2r_wall", "start": "start", "goal": "goal",
               "timing": {"method": "quintic", "start_velocity": [0.2, -0.1], "duration": 6.0}}).to_dict()
    assert out["status"] == "SUCCESS", out["message"]
    traj = out["trajectory"]
    assert traj["t"][-1] == pytest.approx(6.0)
    np.testing.assert_allclose(traj["qd"][0], [0.2, -0.1], atol=1e-9)
    short = run({"world": "planar2r_wall", "start": "start", "goal": "goal",
                 "timing": {"duration": 0.01}})
    assert short.status is Status.TIMING_FAILED and short.field == "timing.duration"
    bad = run({"world": "planar2r_wall", "start": "start", "goal": "goal",
               "timing": {"start_velocity": [0.1]}})
    assert bad.status is Status.INVALID_REQUEST and bad.field == "timing.start_velocity"


def test_a_too_fast_trajectory_is_retimed_and_verified():
    """planar2r_wall with effort limits far below what full-speed motion needs (via strong
    viscous friction): without retime TORQUE_INFEASIBLE names a joint; with retime the
    trajectory becomes feasible and passes the 1 kHz verification including effort."""
    friction = {"viscous": {"joint1": 40.0, "joint2": 40.0}}
    base = {"world": "planar2r_wall", "start": "start", "goal": "goal",
            "dynamics": {"friction": friction, "retime": False}}
    strict = run(base)
    assert strict.status is Status.TORQUE_INFEASIBLE, strict.message
    assert "joint" in strict.message
    fixed = run({**base, "dynamics": {"friction": friction, "retime": True}}).to_dict()
    assert fixed["status"] == "SUCCESS", fixed["message"]
    assert fixed["retimed"]["method"] in ("toppra", "time_scaling")
    assert max(fixed["verification"]["limit_usage"]["effort"]) <= 1 + 1e-6
    assert fixed["retimed"]["duration"] > 0


def test_a_payload_at_a_named_frame_reaches_the_torques():
    base = {"world": "planar2r_wall", "start": "start", "goal": "goal", "timing": {"duration": 8.0}}
    light = run(base).to_dict()
    heavy = run({**base, "dynamics": {"payload": {"frame": "tip", "mass": 1.0}}}).to_dict()
    assert light["status"] == heavy["status"] == "SUCCESS", heavy["message"]
    # slow motion: the torques are nearly static, g grows with the tip mass (notes 000: the
    # 2R point-mass arm; a second kilogram at the tip adds m g L cos terms)
    assert max(heavy["feasibility"]["peak_torque_ratio"]) > max(light["feasibility"]["peak_torque_ratio"])
    assert light["path"] == heavy["path"]
    bad = run({**base, "dynamics": {"payload": {"frame": "nope", "mass": 1.0}}})
    assert bad.status is Status.INVALID_REQUEST and bad.field == "dynamics.payload.frame"
    bad = run({**base, "dynamics": {"payload": {"frame": "tip", "mass": -1.0}}})
    assert bad.status is Status.INVALID_REQUEST and bad.field == "dynamics.payload.mass"


def test_only_motions_on_one_certified_edge_skip_the_collision_check():
    """Samples on one edge of the path: certified; across a waypoint, or off the path by more
    than rounding: not."""
    from zenplan.verify.check import ON_EDGE, on_one_edge

    path = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    s = np.linspace(0.0, 1.0, 11)
    first = np.column_stack([s, 0 * s])
    second = np.column_stack([1 + 0 * s, s])
    q = np.vstack([first[:-1], [[0.999, 0.0], [1.0, 0.001]], second[1:]])
    on = on_one_edge(q, path)
    assert on[:10].all() and not on[10] and on[11:].all()
    off = q.copy()
    off[3, 1] += 100 * ON_EDGE
    assert list(np.flatnonzero(~on_one_edge(off, path))) == [2, 3, 10]


def test_on_one_edge_in_chunks_answers_as_against_every_edge():
    """on_one_edge takes samples a chunk at a time against the edges whose boxes meet the
    chunk's: on random paths (revisited waypoints, samples along them in order, some off by
    1 mm, some exactly at vertices, more samples than a chunk) it answers exactly as the
    test of every sample against every edge; half the paths have at most FEW_EDGES edges,
    which on_one_edge takes edge by edge."""
    from zenplan.verify.check import FEW_EDGES, ON_EDGE_CHUNK, _on_one_of, on_one_edge

    rng = np.random.default_rng(0)
    for trial in range(80):
        dof = int(rng.integers(1, 8))
        k = int(rng.integers(2, FEW_EDGES + 2) if trial % 4 < 2 else rng.integers(2, 60))
        path = np.cumsum(rng.normal(size=(k, dof)), axis=0)
        if trial % 3 == 0:
            path[rng.integers(0, k)] = path[0]
        s = np.sort(rng.uniform(0, k - 1, size=int(rng.integers(2, 3 * ON_EDGE_CHUNK))))
        i = np.minimum(s.astype(int), k - 2)
        q = path[i] + (s - i)[:, None] * (path[i + 1] - path[i])
        if trial % 2:
            q[rng.integers(0, len(q), 5)] += rng.normal(size=(5, dof)) * 1e-3
        q[rng.integers(0, len(q))] = path[rng.integers(0, k)]
        expected = _on_one_of(q, path[:-1], np.diff(path, axis=0))
        np.testing.assert_array_equal(on_one_edge(q, path), expected)


def test_torques_are_judged_at_the_verification_rate_not_at_the_samples():
    """planar2r_wall with a 1.5 kg payload at the tip and samples every 0.3 s, at the first
    planner seed whose kinematic TOPP-RA trajectory is within the effort limits at its
    samples but not between them. The torque check sees it at the verification rate, so
    the answer is retimed and passes the 1 kHz verification instead of failing there."""
    from zenplan.dynamics import check_torque, resampled, with_point_mass

    robot = load_world("planar2r_wall").robot
    model = with_point_mass(robot.model, "tip", 1.5)
    for seed in range(1, 30):
        base = {"world": "planar2r_wall", "start": "start", "goal": "goal",
                "timing": {"dt": 0.3}, "planner": {"seed": seed},
                "dynamics": {"payload": {"frame": "tip", "mass": 1.5}}}
        kinematic = run({**base, "dynamics": {"check_torque": False}})
        traj = time_parameterize(kinematic.path, robot.velocity_limit,
                                 robot.acceleration_limit, TimingOptions(dt=0.3))
        if (check_torque(model, robot.effort_limit, traj).torque_ok
                and not check_torque(model, robot.effort_limit, resampled(traj, 1e-3)).torque_ok):
            break
    else:
        pytest.fail("no seed's trajectory exceeds the limits only between its samples")
    answer = run(base).to_dict()
    assert answer["status"] == "SUCCESS", answer["message"]
    assert answer["retimed"]["method"] in ("toppra", "time_scaling")
    assert max(answer["verification"]["limit_usage"]["effort"]) <= 1 + 1e-6


def test_torques_computed_on_the_verification_grid_are_reused_exactly(arm7):
    """The dynamics stage's torque check on the verification grid hands its samples and
    torques to the verification: the report is the one computed from scratch, and torques
    of another grid or another trajectory are not taken."""
    from zenplan.dynamics import check_torque, resampled

    checker = CollisionChecker(arm7)
    robot = arm7.robot
    path = np.array([arm7.configurations["ready"], arm7.configurations["goal"]])
    traj = time_parameterize(path, robot.velocity_limit, robot.acceleration_limit, TimingOptions())
    limits = {"velocity": robot.velocity_limit.tolist(),
              "acceleration": robot.acceleration_limit.tolist(), "jerk": None,
              "effort": robot.effort_limit.tolist()}
    options = VerifyOptions()
    fresh = verify_trajectory(traj, checker, limits, options, model=robot.model, path=path)
    on_grid = check_torque(robot.model, robot.effort_limit, resampled(traj, 1.0 / options.rate))
    reused = verify_trajectory(traj, checker, limits, options, model=robot.model, path=path,
                               effort=on_grid)
    assert reused.as_dict() == fresh.as_dict()
    # wrong torques on another grid, or of another trajectory on the same grid (the way
    # back), are ignored
    coarse = check_torque(robot.model, robot.effort_limit, resampled(traj, 0.01))
    back = time_parameterize(path[::-1], robot.velocity_limit, robot.acceleration_limit,
                             TimingOptions())
    assert back.duration == traj.duration
    foreign = check_torque(robot.model, robot.effort_limit, resampled(back, 1.0 / options.rate))
    for effort in (coarse, foreign):
        effort.tau[:] = 1e6           # would fail the effort check if it were used
        assert verify_trajectory(traj, checker, limits, options, model=robot.model, path=path,
                                 effort=effort).as_dict() == fresh.as_dict()
