"""A long tracking simulation in two halves (dynamics.two_halves) against the one-thread
simulation: the same states and torques, whatever the controller, model mismatch, friction
or saturation, and exactly the same where the halves never agree."""

from __future__ import annotations

import numpy as np
import pytest
from test_dynamics_tracking import DEMO_PATHS

from zenplan.dynamics import Friction, TrackingOptions, kernels, simulate_tracking, two_halves
from zenplan.timing import TimingOptions, time_parameterize
from zenplan.worlds import load_world


@pytest.fixture(autouse=True)
def spare_core_restored():
    before = two_halves.spare_core()
    yield
    two_halves.spare_core(before)


@pytest.fixture(scope="module", params=sorted(DEMO_PATHS))
def long_demo(request):
    """A demo path timed to last 6 s (TOPP-RA slowed down uniformly)."""
    robot = load_world(request.param).robot
    traj = time_parameterize(np.array(DEMO_PATHS[request.param]), robot.velocity_limit,
                             robot.acceleration_limit, TimingOptions(duration=6.0))
    return robot, traj


def both_ways(robot, traj, options, limit_scale=1.0, friction=None):
    runs = []
    for spare in (False, True):
        two_halves.spare_core(spare)
        runs.append(simulate_tracking(robot.model, robot.effort_limit * limit_scale, traj,
                                      options, friction=friction))
    return runs


@pytest.mark.parametrize("controller, mass_scale, with_friction, limit_scale", [
    ("computed_torque", 1.0, False, 1.0),
    ("computed_torque", 0.8, True, 1.0),
    ("computed_torque", 1.0, False, 0.05),        # clipped at the effort limits
    ("pd_plus", 1.2, True, 1.0),
])
def test_two_halves_simulate_what_one_thread_does(long_demo, controller, mass_scale,
                                                  with_friction, limit_scale):
    robot, traj = long_demo
    dof = robot.model.nv
    options = TrackingOptions(controller=controller, mass_scale=mass_scale)
    steps = np.full(int(traj.duration / options.dt), options.dt)
    assert two_halves.split_at(steps, options.kp, controller) is not None
    friction = (Friction(viscous=np.linspace(0.2, 1.0, dof), coulomb=np.linspace(0.5, 0.1, dof))
                if with_friction else None)
    one, two = both_ways(robot, traj, options, limit_scale, friction)
    np.testing.assert_array_equal(two.t, one.t)
    np.testing.assert_allclose(two.q, one.q, rtol=0, atol=1e-10)
    np.testing.assert_allclose(two.tau, one.tau, rtol=0,
                               atol=1e-9 * max(1.0, float(np.abs(one.tau).max())))
    assert two.saturated_fraction == one.saturated_fraction
    if limit_scale < 1.0:
        assert one.saturated_fraction > 0.0
    assert two.max_error == pytest.approx(one.max_error, rel=1e-8, abs=1e-14)
    again = both_ways(robot, traj, options, limit_scale, friction)[1]
    np.testing.assert_array_equal(again.q, two.q)          # no dependence on timing


def test_halves_that_never_agree_give_the_one_thread_simulation_exactly(long_demo):
    """The arm falling freely (controller none) does not forget its start: called anyway,
    the first half simulates every step itself, chunk after chunk, bit for bit as one call."""
    robot, traj = long_demo
    arrays = kernels.pack(robot.model)
    dof = robot.model.nv
    t = np.arange(4001) * 1e-3
    q_d, qd_d = traj.values(np.minimum(t, traj.duration), (0, 1))
    hs = np.diff(t)
    zero = np.zeros(dof)
    gains = np.full(dof, 400.0)

    def run(k0, k1, q0, v0):
        return kernels.simulate(arrays, arrays, "none", q0, v0, q_d[k0:k1 + 1], qd_d[k0:k1 + 1],
                                np.zeros((k1 - k0, dof)), np.zeros((k1 - k0, dof)), hs[k0:k1],
                                gains, gains, zero, zero, False, robot.effort_limit,
                                with_velocity=True)

    whole = run(0, hs.size, q_d[0], qd_d[0])
    halves = two_halves.simulate_in_two(run, q_d[0], qd_d[0], q_d, qd_d, hs.size, 1500)
    for a, b in zip(halves, whole):
        np.testing.assert_array_equal(a, b)


def test_when_a_simulation_is_split():
    dt = np.full(6000, 1e-3)
    assert two_halves.split_at(dt, 400.0, "computed_torque") is not None
    m = two_halves.split_at(dt, 400.0, "computed_torque")
    forget = two_halves.FORGET / 20.0 / 1e-3
    assert abs(m + forget - (dt.size - m)) <= 1          # the threads' work balanced
    assert two_halves.split_at(dt[:2000], 400.0, "computed_torque") is None   # too short
    assert two_halves.split_at(dt, 400.0, "none") is None
    assert two_halves.split_at(dt, 1.0, "pd_plus") is None      # too slow to forget
    two_halves.spare_core(False)
    assert two_halves.split_at(dt, 400.0, "computed_torque") is None


def test_a_failure_in_the_second_half_reaches_the_caller(long_demo):
    robot, traj = long_demo

    def run(k0, k1, q0, v0):
        if k0 >= 2000:
            raise FloatingPointError("second half")
        return (np.zeros((k1 - k0 + 1, 1)), np.ones((k1 - k0 + 1, 1)),
                np.zeros((k1 - k0, 1)), np.zeros(k1 - k0, dtype=bool))

    ref = np.zeros((6001, 1))
    with pytest.raises(FloatingPointError, match="second half"):
        two_halves.simulate_in_two(run, ref[0], ref[0], ref, ref, 6000, 2000)


def test_a_simulation_in_chunks_is_the_one_call_and_can_be_stopped(long_demo):
    """With a stop event the simulation runs a chunk of steps a call: the same numbers as
    without one; once the event is set it raises SimulationStopped."""
    import threading

    from zenplan.dynamics.tracking import SimulationStopped

    robot, traj = long_demo
    two_halves.spare_core(False)
    options = TrackingOptions()
    whole = simulate_tracking(robot.model, robot.effort_limit, traj, options)
    stop = threading.Event()
    chunked = simulate_tracking(robot.model, robot.effort_limit, traj, options, stop=stop)
    np.testing.assert_array_equal(chunked.q, whole.q)
    np.testing.assert_array_equal(chunked.tau, whole.tau)
    stop.set()
    with pytest.raises(SimulationStopped):
        simulate_tracking(robot.model, robot.effort_limit, traj, options, stop=stop)


def test_a_stop_signal_ends_the_kernel_loop_within_its_poll(long_demo):
    """A StopSignal set while one kernel call simulates 6000 steps on another thread ends
    that call early (the loop looks at its flag every STOP_POLL steps, the GIL released):
    it returns the steps it took, those of the unstopped call; simulate_tracking given the
    signal then raises SimulationStopped."""
    import threading
    import time

    from zenplan.dynamics.tracking import SimulationStopped, StopSignal

    robot, traj = long_demo
    arrays = kernels.pack(robot.model)
    dof = robot.model.nv
    t = np.arange(6001) * 1e-3
    q_d, qd_d = traj.values(np.minimum(t, traj.duration), (0, 1))
    a_d = np.diff(qd_d, axis=0) / 1e-3
    gains, zero = np.full(dof, 400.0), np.zeros(dof)

    def run(flag=None):
        return kernels.simulate(arrays, arrays, "computed_torque", q_d[0], qd_d[0], q_d, qd_d,
                                a_d, a_d, np.diff(t), gains, 2 * np.sqrt(gains), zero, zero,
                                False, robot.effort_limit, True, with_velocity=True,
                                stop_flag=flag)

    whole = run()
    signal, out = StopSignal(), []
    thread = threading.Thread(target=lambda: out.append(run(signal.flag)))
    thread.start()
    time.sleep(0.002)
    signal.set()
    thread.join()
    q, v, tau, saturated = out[0]
    assert 0 < tau.shape[0] < 6000 and q.shape[0] == tau.shape[0] + 1
    np.testing.assert_array_equal(q, whole[0][:q.shape[0]])
    np.testing.assert_array_equal(tau, whole[2][:tau.shape[0]])
    with pytest.raises(SimulationStopped):
        simulate_tracking(robot.model, robot.effort_limit, traj, TrackingOptions(), stop=signal)
