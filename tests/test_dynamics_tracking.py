"""Tracking the demo trajectories: computed torque (exact and mismatched model) and PD+.

The demo trajectories are the built-in worlds' start -> goal motions as the service times
them: TOPP-RA (timing defaults) over the paths `zenplan.pipeline.run({"world": W, "start":
"start", "goal": "goal"})` plans with the default planner options (seed 1), stored here so
these tests need neither the planner nor the collision checker.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_dynamics import closed_form_tau

from zenplan.dynamics import Friction, TrackingOptions, simulate_tracking
from zenplan.errors import InvalidRequest
from zenplan.timing import TimingOptions, time_parameterize
from zenplan.worlds import load_world

DEMO_PATHS = {
    "planar2r_wall": [
        [0.0, 0.0],
        [-0.7585937904702322, 1.5080289212467353],
        [0.1610244135030836, 1.5591976349467034],
        [0.6309496090020557, 1.039465089964469],
        [1.5708, 0.0]],
    "arm7_table": [
        [0.513, 0.636, 0.17, -1.854, -0.164, 2.477, 1.564],
        [0.08369016212948527, 0.44385365475282784, 0.2869609155782464, -1.7516384178607856,
         0.07213443154219451, 2.460514581653208, 0.8631433636539871],
        [-0.40141311716068634, 0.3798048730037704, 0.21261455410432856, -1.7175178904810473,
         0.2601792420562594, 2.4550194422042777, -0.41314218179468387],
        [-0.513, 0.636, -0.17, -1.854, 0.164, 2.477, -1.564]],
}
SETTLE = 1.0   # s simulated after the trajectory ends for PD+ (20 rad/s: ~20 time constants)


@pytest.fixture(scope="module", params=sorted(DEMO_PATHS))
def demo(request):
    robot = load_world(request.param).robot
    traj = time_parameterize(np.array(DEMO_PATHS[request.param]), robot.velocity_limit,
                             robot.acceleration_limit, TimingOptions())
    exact = simulate_tracking(robot.model, robot.effort_limit, traj, TrackingOptions())
    return request.param, robot, traj, exact


def test_computed_torque_with_exact_model_tracks_within_1e_3(demo):
    name, robot, traj, report = demo
    assert traj.law is not None and traj.t[1] == pytest.approx(0.01)   # coarse samples
    assert report.max_error < 1e-3, name
    assert report.saturated_fraction == 0.0
    assert report.t[-1] == pytest.approx(traj.duration)
    assert report.controller == "computed_torque" and report.settle_time == 0.0


def test_mass_mismatch_grows_the_error_and_is_reported(demo):
    name, robot, traj, exact = demo
    report = simulate_tracking(robot.model, robot.effort_limit, traj,
                               TrackingOptions(mass_scale=0.8))
    assert report.max_error > 10 * exact.max_error, name
    assert report.rms_error > 10 * exact.rms_error
    d = report.as_dict()
    assert d["mass_scale"] == 0.8 and d["max_error"] == report.max_error
    # the plant kept the true model: the run with the exact model is unchanged
    again = simulate_tracking(robot.model, robot.effort_limit, traj, TrackingOptions())
    assert again.max_error == exact.max_error


def test_pd_plus_settles_at_the_goal(demo):
    name, robot, traj, exact = demo
    report = simulate_tracking(robot.model, robot.effort_limit, traj,
                               TrackingOptions(controller="pd_plus", settle_time=SETTLE))
    assert report.t[-1] == pytest.approx(traj.duration + SETTLE)
    assert np.diff(report.t).max() <= 0.001 + 1e-12
    end = int(np.searchsorted(report.t, traj.duration))
    lag = np.abs(report.error[end]).max()
    assert report.max_error > exact.max_error          # no feedforward: it lags the motion
    assert report.final_error < 1e-4 < lag, name       # ... and then settles at the goal
    np.testing.assert_allclose(report.q[-1], traj.q[-1], atol=1e-4)
    assert report.saturated_fraction == 0.0
    assert report.as_dict()["settle_time"] == SETTLE


def test_pd_plus_with_mass_mismatch_settles_off_the_goal(demo):
    """g^ = 0.8 g: the steady-state error is Kp^-1 (g - g^) != 0 (for the 2R arm, ending
    stretched upright, gravity has no torque at the goal and it still settles)."""
    name, robot, traj, _ = demo
    report = simulate_tracking(robot.model, robot.effort_limit, traj,
                               TrackingOptions(controller="pd_plus", settle_time=SETTLE,
                                               mass_scale=0.8))
    if name == "arm7_table":
        assert report.final_error > 1e-3
    else:
        assert report.final_error < 1e-4


def test_computed_torque_compensates_plant_friction():
    """2R quintic rest to rest with viscous and Coulomb friction in the plant: the torques
    applied are the closed form M qdd + c + g + Fv qd + Fs sgn(qd) of the reference."""
    robot = load_world("planar2r_wall").robot
    traj = time_parameterize(np.array([[0.0, 0.0], [0.8, -0.6]]), robot.velocity_limit,
                             robot.acceleration_limit, TimingOptions(method="quintic"))
    fr = Friction(viscous=[1.5, 0.8], coulomb=[2.0, 1.0])
    report = simulate_tracking(robot.model, robot.effort_limit, traj, friction=fr)
    assert report.max_error < 1e-3
    t = report.t[:-1] + 0.0005                     # torque over a step ~ reference at mid-step
    q, qd, qdd = traj(t, 0), traj(t, 1), traj(t, 2)
    expected = closed_form_tau(q, qd, qdd) + fr.viscous * qd + fr.coulomb * np.sign(qd)
    inner = slice(5, -5)                           # Coulomb switches at the ends
    np.testing.assert_allclose(report.tau[inner], expected[inner], atol=0.1)
    free = simulate_tracking(robot.model, robot.effort_limit, traj,
                             TrackingOptions(controller="none"))
    rubbing = simulate_tracking(robot.model, robot.effort_limit, traj,
                                TrackingOptions(controller="none"), friction=fr)
    assert not np.allclose(free.q, rubbing.q)      # the plant does feel the friction


def test_the_integrators_converge_at_their_order():
    """The free 2R arm (controller none: u = 0 at any rate) against rk4 at 0.1 ms: halving
    the step divides rk3's error by about 2^3 and rk4's by about 2^4."""
    robot = load_world("planar2r_wall").robot
    traj = time_parameterize(np.array(DEMO_PATHS["planar2r_wall"]), robot.velocity_limit,
                             robot.acceleration_limit, TimingOptions())

    def end(integrator, dt):
        options = TrackingOptions(controller="none", integrator=integrator, dt=dt)
        return simulate_tracking(robot.model, robot.effort_limit, traj, options).q[-1]

    truth = end("rk4", 1e-4)
    for integrator, order in (("rk3", 3), ("rk4", 4)):
        coarse, fine = (np.abs(end(integrator, dt) - truth).max() for dt in (2e-3, 1e-3))
        assert 2 ** (order - 0.5) < coarse / fine < 2 ** (order + 0.5), integrator


def test_rk3_tracks_like_rk4(demo):
    """Under control (the default computed torque) the default rk3 follows rk4's simulation
    to 1e-7 rad, far below the tracking error it reports."""
    name, robot, traj, rk3 = demo
    rk4 = simulate_tracking(robot.model, robot.effort_limit, traj,
                            TrackingOptions(integrator="rk4"))
    assert rk3.integrator == "rk3" and rk4.as_dict()["integrator"] == "rk4"
    np.testing.assert_allclose(rk3.q, rk4.q, rtol=0, atol=1e-7)
    assert rk3.max_error == pytest.approx(rk4.max_error, rel=1e-3), name


def test_tracking_options():
    opts = TrackingOptions()
    assert opts.mass_scale == 1.0 and opts.settle_time == 0.0
    assert TrackingOptions(controller="pd_plus").controller == "pd_plus"
    with pytest.raises(InvalidRequest, match="mass_scale must be > 0"):
        TrackingOptions(mass_scale=0.0)
    with pytest.raises(InvalidRequest, match="settle_time"):
        TrackingOptions(settle_time=-1.0)
    with pytest.raises(InvalidRequest, match="integrator"):
        TrackingOptions(integrator="euler")
