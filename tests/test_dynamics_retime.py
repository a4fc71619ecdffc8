"""Retiming a too-fast 2R trajectory until its torques fit, verified by the closed forms.

Truth is the closed-form 2R dynamics of notes 000 (tests/test_dynamics.py), evaluated from
the analytic law of each trajectory at 1 kHz, independently of pinocchio.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from test_dynamics import EFFORT, URDF, closed_form_tau

from zenplan.dynamics import CHECK_DT, Friction, RetimeMethod, check_torque, retime, slowed_down
from zenplan.dynamics.retiming import resampled
from zenplan.errors import TorqueInfeasible
from zenplan.timing import TimingOptions, time_parameterize
from zenplan.timing.timeline import time_grid
from zenplan.timing.trajectory import Trajectory

Q0, Q1 = np.array([-0.5, 0.3]), np.array([1.0, -0.9])
FAST = 0.5                          # s: far too fast for joint 1 (limit 80 N m)
VLIM, ALIM = np.array([2.0, 2.0]), np.array([20.0, 20.0])
FRICTION = Friction(viscous=[2.0, 1.0], coulomb=[3.0, 2.0])


@pytest.fixture(scope="module")
def model() -> pin.Model:
    return pin.buildModelFromUrdf(str(URDF))


def quintic(duration: float, dt: float = 0.01) -> Trajectory:
    """Rest-to-rest quintic Q0 -> Q1 along the straight segment, with its analytic law."""
    d = Q1 - Q0

    def law(t, order):
        s = (np.asarray(t, dtype=float) / duration)[:, None]
        return [Q0 + d * (10 * s**3 - 15 * s**4 + 6 * s**5),
                d / duration * (30 * s**2 - 60 * s**3 + 30 * s**4),
                d / duration**2 * (60 * s - 180 * s**2 + 120 * s**3),
                d / duration**3 * (60 - 360 * s + 360 * s**2)][order]

    t = time_grid(duration, dt)
    return Trajectory(t=t, q=law(t, 0), qd=law(t, 1), qdd=law(t, 2), qddd=law(t, 3), law=law)


def true_torque(traj: Trajectory, friction: Friction | None = None):
    """(t, tau): closed-form torques (N m) of traj's law every 1 ms, friction added."""
    t = time_grid(traj.duration, CHECK_DT)
    q, qd, qdd = traj(t, 0), traj(t, 1), traj(t, 2)
    tau = closed_form_tau(q, qd, qdd)
    if friction is not None:
        tau = tau + friction.viscous * qd + friction.coulomb * np.sign(qd)
    return t, tau


def assert_fits(traj, friction=None, effort=EFFORT):
    _, tau = true_torque(traj, friction)
    ratio = np.abs(tau).max(axis=0) / effort
    assert ratio.max() <= 1.0 + 1e-9, ratio
    return ratio


def test_too_fast_trajectory_is_reported_with_joint_and_time(model):
    traj = quintic(FAST)
    report = check_torque(model, EFFORT, traj)
    truth = closed_form_tau(traj.q, traj.qd, traj.qdd)
    over = np.abs(truth) > EFFORT
    k = int(np.flatnonzero(over.any(axis=1))[0])
    assert not report.torque_ok
    assert report.first_violation == (pytest.approx(traj.t[k], abs=1e-12),
                                      int(np.flatnonzero(over[k])[0]))
    assert report.first_violation[1] == 0        # the shoulder, carrying both masses
    assert report.peak_torque_ratio[0] > 1.5
    assert report.margin[0] < -0.5


def test_toppra_with_torque_constraint_makes_it_feasible(model):
    traj = quintic(FAST)
    out = retime(traj, model, EFFORT, path=np.vstack([Q0, Q1]), velocity_limit=VLIM,
                 acceleration_limit=ALIM, joint_names=("joint1", "joint2"))
    assert out.method is RetimeMethod.TOPPRA and out.scale == 1.0
    assert not out.original.torque_ok and out.verified.torque_ok and out.report.torque_ok
    assert out.report.tau.shape == out.trajectory.q.shape        # at the samples
    assert out.verified.tau.shape[0] > out.trajectory.t.size     # at 1 kHz
    new = out.trajectory
    ratio = assert_fits(new)
    assert ratio[0] > 0.98                        # the torque limit is what bounds it
    # it stays on the segment Q0 -> Q1, from rest to rest, within the kinematic limits
    t = time_grid(new.duration, CHECK_DT)
    q = new(t, 0)
    s = (q - Q0) @ (Q1 - Q0) / ((Q1 - Q0) @ (Q1 - Q0))
    np.testing.assert_allclose(q, Q0 + s[:, None] * (Q1 - Q0), atol=1e-9)
    np.testing.assert_allclose(new.q[[0, -1]], [Q0, Q1], atol=1e-9)
    np.testing.assert_allclose(new.qd[[0, -1]], 0.0, atol=1e-9)
    assert (np.abs(new(t, 1)) <= VLIM + 1e-6).all()
    assert out.as_dict()["method"] == "toppra"


def test_uniform_slow_down_is_the_smallest_that_fits(model):
    traj = quintic(FAST)
    out = retime(traj, model, EFFORT)                 # no path: TOPP-RA cannot run
    assert out.method is RetimeMethod.TIME_SCALING
    assert "not tried" in out.toppra_failure
    k = out.scale
    assert 1.0 < k < 10.0
    assert out.trajectory.duration == pytest.approx(k * FAST, rel=1e-12)
    assert_fits(out.trajectory)
    # the same motion, k times slower: q_k(k t) = q(t), qd_k = qd / k, qdd_k = qdd / k^2
    t = np.linspace(0.0, FAST, 7)
    for order in range(3):
        np.testing.assert_allclose(out.trajectory(k * t, order), traj(t, order) / k**order,
                                   rtol=1e-12, atol=1e-12)
    # a little faster no longer fits (closed form at 1 kHz)
    _, tau = true_torque(slowed_down(traj, k * (1.0 - 1e-3)))
    assert (np.abs(tau) > EFFORT).any()
    # so the fastest uniform scaling is a quintic of duration k FAST: check against it
    assert_fits(quintic(k * FAST))


@pytest.mark.parametrize("with_path", [True, False])
def test_retime_includes_friction(model, with_path):
    traj = quintic(FAST)
    kwargs = dict(path=np.vstack([Q0, Q1]), velocity_limit=VLIM,
                  acceleration_limit=ALIM) if with_path else {}
    out = retime(traj, model, EFFORT, friction=FRICTION, **kwargs)
    assert out.method is (RetimeMethod.TOPPRA if with_path else RetimeMethod.TIME_SCALING)
    ratio = assert_fits(out.trajectory, FRICTION)
    frictionless = retime(traj, model, EFFORT, **kwargs).trajectory
    assert out.trajectory.duration > frictionless.duration     # friction costs time
    assert ratio.max() > 0.9


def test_a_path_is_timed_torque_feasible(model):
    out = retime(np.vstack([Q0, Q1, [0.2, 0.8]]), model, EFFORT, velocity_limit=VLIM,
                 acceleration_limit=ALIM, dt=0.005)
    assert out.method is RetimeMethod.TOPPRA and out.original is None
    assert out.trajectory.t[1] == pytest.approx(0.005)
    assert_fits(out.trajectory)


@pytest.mark.parametrize("max_deviation", [0.0, 0.05])
def test_toppra_is_shorter_than_the_trapezoidal_law_under_the_same_limits(model, max_deviation):
    """Velocity, acceleration and effort limits: TOPP-RA with the torque constraint against
    the trapezoidal law (stopping at the corners, or blending them) made torque-feasible the
    only way it can be, by its smallest uniform slow-down, which loses time wherever the
    torque does not bind. (With kinematic limits alone both are time-optimal along a
    straight segment and tie: tests/test_verification.py.)"""
    path = np.vstack([Q0, Q1, [0.2, 0.8]])
    trapezoidal = time_parameterize(path, VLIM, ALIM, TimingOptions(
        method="trapezoidal", max_deviation=max_deviation, dt=0.005))
    slowed = retime(trapezoidal, model, EFFORT)          # no path: uniform slow-down only
    assert slowed.method is RetimeMethod.TIME_SCALING and slowed.scale > 1.0
    optimal = retime(path, model, EFFORT, velocity_limit=VLIM, acceleration_limit=ALIM, dt=0.005)
    assert optimal.method is RetimeMethod.TOPPRA
    for traj in (slowed.trajectory, optimal.trajectory):
        assert_fits(traj)
        t = time_grid(traj.duration, CHECK_DT)
        assert (np.abs(traj(t, 1)) <= VLIM * (1 + 1e-6)).all()
        assert (np.abs(traj(t, 2)) <= ALIM * (1 + 1e-6)).all()
    assert optimal.trajectory.duration < 0.95 * slowed.trajectory.duration


def test_feasible_trajectory_is_unchanged(model):
    traj = quintic(3.0)
    out = retime(traj, model, EFFORT)
    assert out.method is RetimeMethod.UNCHANGED and out.trajectory is traj and out.scale == 1.0


def test_samples_only_trajectory_is_slowed_down(model):
    law = quintic(FAST)
    traj = Trajectory(t=law.t, q=law.q, qd=law.qd, qdd=law.qdd)    # no law
    out = retime(traj, model, EFFORT)
    assert out.method is RetimeMethod.TIME_SCALING
    new = out.trajectory
    np.testing.assert_allclose(new.t, law.t * out.scale)
    assert (np.abs(closed_form_tau(new.q, new.qd, new.qdd)) <= EFFORT).all()


def test_gravity_beyond_the_limit_is_torque_infeasible(model):
    """Arm stretched out horizontally: g1 = (m1 + m2) g L1 + m2 g L2 = 29.4 N m > 15 N m."""
    traj = quintic(FAST)
    with pytest.raises(TorqueInfeasible, match="slowing down cannot help") as info:
        retime(traj, model, [15.0, 40.0], path=np.vstack([Q0, Q1]), velocity_limit=VLIM,
               acceleration_limit=ALIM, joint_names=("joint1", "joint2"))
    assert "joint 'joint1'" in info.value.message and "TOPP-RA" in info.value.message


def test_slow_down_beyond_max_is_torque_infeasible(model):
    with pytest.raises(TorqueInfeasible, match="even slowed down 1.05 times"):
        retime(quintic(FAST), model, EFFORT, max_slowdown=1.05)


def test_toppra_segments_judged_coarsely_first_then_refined_where_the_check_grid_fails(model):
    """retime solves every segment on the coarse grid first and verifies the whole
    trajectory at 1 kHz; the segments over the limits there are solved again with the fine
    check. Its answer fits at 1 kHz by the closed form, is no slower than the all-fine
    solve (every segment checked finely from the start), and every candidate it offers
    but the last is one that failed its check; each comes with its samples on the check
    grid (what the pipeline's tracking simulation takes as its reference)."""
    from zenplan.timing.toppra_law import TorqueLimit, toppra_trajectory

    path = np.vstack([Q0, Q1, [0.2, 0.8], [-0.9, -0.2]])
    effort = 0.6 * EFFORT               # its first, coarse round fails at 1 kHz
    offered, grids = [], []
    out = retime(path, model, effort, velocity_limit=VLIM, acceleration_limit=ALIM,
                 on_candidate=lambda candidate, samples: (offered.append(candidate),
                                                          grids.append(samples)))
    assert out.method is RetimeMethod.TOPPRA and out.verified.torque_ok
    assert_fits(out.trajectory, effort=effort)
    assert len(offered) == 2 and offered[-1] is out.trajectory
    assert not check_torque(model, effort, resampled(offered[0], CHECK_DT)).torque_ok
    for candidate, samples in zip(offered, grids):
        again = resampled(candidate, CHECK_DT)
        assert samples.law is candidate.law
        np.testing.assert_array_equal(samples.t, again.t)
        np.testing.assert_array_equal(samples.q, again.q)
        np.testing.assert_array_equal(samples.qd, again.qd)
    all_fine = toppra_trajectory(path, VLIM, ALIM, 0.01, torque=TorqueLimit(model, effort))
    assert out.trajectory.duration <= all_fine.duration * (1 + 1e-9)


def test_the_segments_over_the_limits_are_found_by_time(model):
    """_segments_over: a violation inside a segment names it, one at a waypoint's time
    names both segments that meet there."""
    from zenplan.dynamics.inverse import FeasibilityReport
    from zenplan.dynamics.retiming import _segments_over
    from zenplan.timing.toppra_law import toppra_trajectory

    traj = toppra_trajectory(np.vstack([Q0, Q1, [0.2, 0.8], [-0.9, -0.2]]), VLIM, ALIM, 0.01)
    ends = traj.waypoint_times
    t = np.sort(np.concatenate([np.linspace(0.0, traj.duration, 301), ends[1:2]]))
    tau = np.zeros((t.size, 2))
    tau[np.searchsorted(t, ends[1]), 0] = 2 * EFFORT[0]                 # at waypoint 1
    tau[np.searchsorted(t, 0.5 * (ends[2] + ends[3])), 1] = -2 * EFFORT[1]   # inside 2
    report = FeasibilityReport(tau=tau, peak_torque_ratio=np.ones(2), torque_ok=False,
                               first_violation=None, samples=Trajectory(t=t, q=tau, qd=tau,
                                                                        qdd=tau))
    assert _segments_over(traj, report, EFFORT) == {0, 1, 2}
    tau[:] = 0.0
    assert _segments_over(traj, report, EFFORT) == frozenset()


def test_tracking_takes_its_reference_from_samples_at_its_control_instants(model):
    """simulate_tracking's samples (the law on the verification grid, which the torque check
    evaluated already) are its reference when they are at its control instants: the same
    simulation as evaluating the law itself; samples at other instants are ignored, and
    moved samples at these move the reference (they are what it uses)."""
    import dataclasses

    from zenplan.dynamics import TrackingOptions, simulate_tracking
    from zenplan.timing.toppra_law import toppra_trajectory

    traj = toppra_trajectory(np.vstack([Q0, Q1, [0.2, 0.8]]), VLIM, ALIM, 0.01)
    options = TrackingOptions()
    alone = simulate_tracking(model, EFFORT, traj, options)
    grid = resampled(traj, options.dt)
    np.testing.assert_array_equal(
        simulate_tracking(model, EFFORT, traj, options, samples=grid).q, alone.q)
    np.testing.assert_array_equal(simulate_tracking(
        model, EFFORT, traj, options, samples=resampled(traj, 2 * options.dt)).q, alone.q)
    moved = dataclasses.replace(grid, q=grid.q + 1e-3)
    shifted = simulate_tracking(model, EFFORT, traj, options, samples=moved)
    assert np.abs(shifted.error - alone.error).max() > 5e-4
