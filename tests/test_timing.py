"""Every time law against truth: limits at 1 kHz, derivative identities, waypoints, closed
forms, the piecewise-linear path, inverse dynamics, and duration targets; and TOPP-RA's own
guarantees on a fixed 3-joint path (time-optimal at the limits, on the path, consistent)."""

import numpy as np
import pinocchio as pin
import pytest

from zenplan.errors import InvalidRequest, TimingFailed
from zenplan.timing import (
    DEFAULT_JERK_PER_ACCELERATION,
    TIMING_METHODS,
    TimingOptions,
    limits_block,
    time_parameterize,
)
from zenplan.worlds import load_world

DT = 0.001  # 1 kHz
TOL = 1e-6

VEL7 = np.array([1.7, 1.7, 1.9, 2.2, 2.6, 2.6, 3.0])
ACC7 = np.array([6.0, 5.0, 7.0, 8.0, 9.0, 10.0, 12.0])
ROBOT2 = load_world("planar2r_wall").robot
PATH2 = np.array([[0.0, 0.0], [0.8, 0.9], [1.5708, 0.2], [1.2, -0.6]])


def _path7(seed, n=5):
    rng = np.random.default_rng(seed)
    return np.cumsum(np.vstack([np.zeros(7), rng.uniform(-0.8, 0.8, (n - 1, 7))]), axis=0)


CASES = {"2r": (PATH2, ROBOT2.velocity_limit, ROBOT2.acceleration_limit),
         "7dof-a": (_path7(1), VEL7, ACC7),
         "7dof-b": (_path7(2, 4), VEL7, ACC7)}


def _run(method, case, **kw):
    path, vel, acc = CASES[case]
    opts = {k: kw.pop(k) for k in list(kw) if k in TimingOptions.__dataclass_fields__}
    return time_parameterize(path, vel, acc, TimingOptions(method=method, dt=DT, **opts), **kw)


# -- independent measures -------------------------------------------------------------------

def _polyline_distance(q, path):
    """(M,) inf-norm distance of each row of q to the polyline, exactly: the minimum over s of
    max_j |r_j - s d_j| is at s = 0, s = 1 or where two of the lines +-(r_j - s d_j) cross."""
    best = np.full(len(q), np.inf)
    for a, b in zip(path[:-1], path[1:]):
        r, d = q - a, b - a
        cands = [np.zeros(len(q)), np.ones(len(q))]
        for i in range(len(d)):
            for j in range(i + 1, len(d)):
                for sgn in (1.0, -1.0):
                    den = d[i] - sgn * d[j]
                    if abs(den) > 1e-15:
                        cands.append((r[:, i] - sgn * r[:, j]) / den)
        for i in range(len(d)):
            if abs(d[i]) > 1e-15:
                cands.append(r[:, i] / d[i])
        s = np.clip(np.stack(cands, axis=1), 0.0, 1.0)                    # (M, C)
        f = np.max(np.abs(r[:, None, :] - s[..., None] * d), axis=2)      # (M, C)
        best = np.minimum(best, f.min(axis=1))
    return best


def _check_limits(traj, vel, acc, jerk=None):
    assert np.all(np.abs(traj.qd) <= vel * (1 + TOL)), np.max(np.abs(traj.qd) / vel)
    assert np.all(np.abs(traj.qdd) <= acc * (1 + TOL)), np.max(np.abs(traj.qdd) / acc)
    if jerk is not None:
        assert np.all(np.abs(traj.qddd) <= jerk * (1 + TOL)), np.max(np.abs(traj.qddd) / jerk)


SMOOTH_ACCELERATION = ("quintic", "ruckig")   # qdd continuous, so it integrates qddd


def _check_derivatives(traj, acc, method):
    """Sampled q, qd, qdd (and qddd where qdd is continuous) are each other's derivatives.

    q vs qd: per step, |dq - h (qd_i + qd_i+1) / 2| <= acc h^2 / 4 (trapezoid rule for a
    function with slope <= acc). qd vs qdd (and qdd vs qddd): the running trapezoid integral
    matches, within h |jump| / 2 per step where the derivative jumps and (J h^2 / 4) where it
    is smooth with rate J.
    """
    h = np.diff(traj.t)[:, None]
    assert np.all(h > 0) and np.allclose(h[:-1], DT)
    err = np.abs(np.diff(traj.q, axis=0) - h * (traj.qd[1:] + traj.qd[:-1]) / 2)
    assert np.all(err <= acc * h ** 2 / 4 * (1 + TOL) + 1e-12), (err / h ** 2).max()
    pairs = [(traj.qd, traj.qdd, traj.qddd)]
    if method in SMOOTH_ACCELERATION:
        pairs.append((traj.qdd, traj.qddd, None))
    for f, df, ddf in pairs:
        rate = 0.0 if ddf is None else np.max(np.abs(ddf), axis=0)
        step_bound = h * np.abs(np.diff(df, axis=0)) / 2 + rate * h ** 2 / 4
        integral = np.cumsum(h * (df[1:] + df[:-1]) / 2, axis=0)
        drift = np.abs(f[1:] - f[0] - integral)
        assert np.all(drift <= np.cumsum(step_bound, axis=0) * (1 + TOL) + 1e-9)
        # and the bound is far below the motion itself: the test has teeth
        assert np.cumsum(step_bound, axis=0)[-1].max() < 0.25 * np.abs(f).max()


def _check_ends(traj, path, v0=None, vf=None):
    dof = path.shape[1]
    v0 = np.zeros(dof) if v0 is None else v0
    vf = np.zeros(dof) if vf is None else vf
    T = traj.duration
    np.testing.assert_allclose(traj.q[0], path[0], atol=1e-12)
    np.testing.assert_allclose(traj.q[-1], path[-1], atol=1e-9)
    np.testing.assert_allclose(traj.qd[0], v0, atol=1e-9)
    np.testing.assert_allclose(traj.qd[-1], vf, atol=1e-9)
    np.testing.assert_allclose(traj(0.0, 1)[0], v0, atol=1e-9)
    np.testing.assert_allclose(traj(T, 1)[0], vf, atol=1e-9)


# -- every method ---------------------------------------------------------------------------

@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.parametrize("method", TIMING_METHODS)
def test_limits_derivatives_and_ends(method, case):
    path, vel, acc = CASES[case]
    traj = _run(method, case)
    jerk = DEFAULT_JERK_PER_ACCELERATION * acc if method == "ruckig" else None
    _check_limits(traj, vel, acc, jerk)
    _check_derivatives(traj, acc, method)
    _check_ends(traj, path)
    assert (traj.qddd is not None) == (method in SMOOTH_ACCELERATION)
    # the law between samples agrees with the samples
    np.testing.assert_allclose(traj(traj.t[::37], 1), traj.qd[::37], atol=1e-12)
    # time-optimal under its own rules: some joint reaches a limit
    assert max(np.max(np.abs(traj.qd) / vel), np.max(np.abs(traj.qdd) / acc)) > 1 - 1e-3


@pytest.mark.parametrize("method", ["cubic", "quintic", "ruckig"])
def test_boundary_velocities(method):
    path, vel, acc = CASES["7dof-a"]
    rng = np.random.default_rng(7)
    v0, vf = (0.5 * vel * rng.uniform(-1, 1, 7) for _ in range(2))
    traj = _run(method, "7dof-a", start_velocity=v0, goal_velocity=vf)
    _check_limits(traj, vel, acc, DEFAULT_JERK_PER_ACCELERATION * acc if method == "ruckig"
                  else None)
    _check_derivatives(traj, acc, method)
    _check_ends(traj, path, v0, vf)


def test_boundary_velocity_rules():
    path, vel, acc = CASES["2r"]
    along = 0.5 * (path[1] - path[0])
    traj = _run("toppra", "2r", start_velocity=along)
    _check_ends(traj, path, along, None)
    _check_limits(traj, vel, acc)
    with pytest.raises(InvalidRequest) as e:
        _run("toppra", "2r", start_velocity=np.array([0.3, -0.3]))
    assert e.value.field == "timing.start_velocity"
    with pytest.raises(InvalidRequest) as e:
        _run("trapezoidal", "2r", goal_velocity=np.array([0.1, 0.0]))
    assert e.value.field == "timing.goal_velocity" and "cubic" in e.value.message
    with pytest.raises(InvalidRequest) as e:
        _run("cubic", "2r", start_velocity=np.array([3.0, 0.0]))
    assert "start_velocity[0]" in e.value.message


@pytest.mark.parametrize("seed", range(6))
def test_random_paths(seed):
    """Seeded random property suite: any dof, short, collinear and reversing segments,
    boundary velocities: finite, within limits, at the goal, blends within the bound."""
    rng = np.random.default_rng(1000 + seed)
    dof, n = int(rng.integers(1, 8)), int(rng.integers(2, 8))
    steps = rng.uniform(-1, 1, (n - 1, dof)) * rng.choice([1e-4, 0.05, 0.6, 2.0], (n - 1, 1))
    path = np.cumsum(np.vstack([rng.uniform(-1, 1, dof), steps]), axis=0)
    if n > 2:  # a collinear continuation or a reversal
        path[2] = path[1] + rng.choice([0.5, -0.5]) * (path[1] - path[0])
    vel, acc = rng.uniform(0.5, 3.0, dof), rng.uniform(1.0, 15.0, dof)
    bound = float(rng.choice([0.0, 0.01, 0.2]))
    for method in TIMING_METHODS:
        kw = {}
        if method in ("cubic", "quintic", "ruckig"):
            kw = {"start_velocity": 0.8 * vel * rng.uniform(-1, 1, dof),
                  "goal_velocity": 0.8 * vel * rng.uniform(-1, 1, dof)}
        opts = TimingOptions(method=method, dt=0.002, max_deviation=bound)
        traj = time_parameterize(path, vel, acc, opts, **kw)
        assert all(np.isfinite(a).all() for a in (traj.t, traj.q, traj.qd, traj.qdd))
        _check_limits(traj, vel, acc, DEFAULT_JERK_PER_ACCELERATION * acc
                      if method == "ruckig" else None)
        np.testing.assert_allclose(traj.q[-1], path[-1], atol=1e-9)
        np.testing.assert_allclose(traj.qd[-1], kw.get("goal_velocity", 0.0), atol=1e-9)
        if method == "trapezoidal":
            assert _polyline_distance(traj.q, path).max() <= bound + 1e-9


# -- polynomials ----------------------------------------------------------------------------

@pytest.mark.parametrize("case", ["2r", "7dof-a"])
@pytest.mark.parametrize("method", ["cubic", "quintic"])
def test_polynomials_through_waypoints_continuous_and_tight(method, case):
    path, vel, acc = CASES[case]
    traj = _run(method, case)
    tw = traj.waypoint_times
    assert len(tw) == len(path) and tw[0] == 0.0 and tw[-1] == traj.duration
    np.testing.assert_allclose(traj(tw), path, atol=1e-12)
    eps = 1e-9
    jump_v = traj(tw[1:-1] + eps, 1) - traj(tw[1:-1] - eps, 1)
    assert np.abs(jump_v).max() < 1e-6
    jump_a = np.abs(traj(tw[1:-1] + eps, 2) - traj(tw[1:-1] - eps, 2)).max()
    if method == "quintic":
        assert jump_a < 1e-5
    # shortest duration: on every segment a joint reaches its velocity or acceleration limit
    for a, b in zip(tw[:-1], tw[1:]):
        t = a + (b - a) * np.linspace(0.0, 1.0 - 1e-12, 4001)   # t = b belongs to the next one
        ratio = max(np.max(np.abs(traj(t, 1)) / vel), np.max(np.abs(traj(t, 2)) / acc))
        assert 1 - 1e-4 < ratio <= 1 + TOL


def test_cubic_single_segment_is_the_closed_form():
    qa, qb = np.array([0.2, -0.4]), np.array([1.1, 0.5])
    vel, acc = np.array([2.0, 1.0]), np.array([5.0, 3.0])
    traj = time_parameterize(np.vstack([qa, qb]), vel, acc, TimingOptions(method="cubic", dt=DT))
    d = np.abs(qb - qa)
    # peak |qd| = 1.5 d / T at mid-segment, peak |qdd| = 6 d / T^2 at the ends
    T = np.max(np.maximum(1.5 * d / vel, np.sqrt(6 * d / acc)))
    assert traj.duration == pytest.approx(T, rel=1e-9)
    s = traj.t / traj.duration
    np.testing.assert_allclose(traj.q, qa + np.outer(3 * s ** 2 - 2 * s ** 3, qb - qa), atol=1e-9)
    np.testing.assert_allclose(traj.qd, np.outer((6 * s - 6 * s ** 2) / traj.duration, qb - qa),
                               atol=1e-8)


# -- trapezoidal blends ---------------------------------------------------------------------

@pytest.mark.parametrize("case", ["2r", "7dof-a", "7dof-b"])
def test_trapezoidal_deviation_is_bounded(case):
    path, vel, acc = CASES[case]
    durations = []
    for bound in (0.1, 0.02, 0.0):
        traj = _run("trapezoidal", case, max_deviation=bound)
        dist = _polyline_distance(traj.q, path)
        assert dist.max() <= bound + 1e-9
        assert traj.path_deviation <= bound + 1e-12
        _check_limits(traj, vel, acc)
        durations.append(traj.duration)
        if bound > 0:
            assert dist.max() > 0.1 * bound         # the blends do cut the corners
        else:                                       # stop at every waypoint
            np.testing.assert_allclose(traj(traj.waypoint_times), path, atol=1e-12)
            np.testing.assert_allclose(traj(traj.waypoint_times, 1), 0.0, atol=1e-12)
    assert durations[0] < durations[1] < durations[2]


# -- on the path: toppra and ruckig ---------------------------------------------------------

@pytest.mark.parametrize("case", ["2r", "7dof-a"])
@pytest.mark.parametrize("method", ["toppra", "ruckig"])
def test_stays_on_each_segment(method, case):
    path, _, _ = CASES[case]
    traj = _run(method, case)
    tw = traj.waypoint_times
    np.testing.assert_allclose(traj(tw), path, atol=1e-12)
    for k, (a, b) in enumerate(zip(path[:-1], path[1:])):
        mask = (traj.t >= tw[k]) & (traj.t <= tw[k + 1])
        dist = _polyline_distance(traj.q[mask], np.vstack([a, b]))
        assert dist.max() <= 1e-9 * np.max(np.abs(b - a))
    assert traj.path_deviation <= 1e-9


def test_toppra_torque_constraint_is_respected_and_slows_down():
    model, effort = ROBOT2.model, 0.5 * ROBOT2.effort_limit
    free = _run("toppra", "2r")
    data = model.createData()

    def peak_ratio(traj):
        tau = np.array([pin.rnea(model, data, q, qd, qdd)
                        for q, qd, qdd in zip(traj.q, traj.qd, traj.qdd)])
        return np.max(np.abs(tau) / effort)

    assert peak_ratio(free) > 1.05                  # the scaled limits do bind
    limited = _run("toppra", "2r", torque=(model, effort))
    assert peak_ratio(limited) <= 1 + TOL
    assert limited.duration > free.duration * 1.01
    assert _polyline_distance(limited.q, PATH2).max() < 1e-9
    _check_limits(limited, ROBOT2.velocity_limit, ROBOT2.acceleration_limit)
    with pytest.raises(TimingFailed):             # cannot even hold the arm up against gravity
        _run("toppra", "2r", torque=(model, 0.05 * ROBOT2.effort_limit))


def test_toppra_segments_the_torque_limit_does_not_bind_keep_their_kinematic_timing():
    """Per segment (rest to rest): with limits just below the kinematic motion's peak torque
    the binding segments slow down and meet them at 1 kHz, the others keep exactly the
    kinematic segment's duration."""
    model, data = ROBOT2.model, ROBOT2.model.createData()
    free = _run("toppra", "2r")

    def segment_peaks(traj):
        tau = np.abs([pin.rnea(model, data, q, qd, qdd)
                      for q, qd, qdd in zip(traj.q, traj.qd, traj.qdd)])
        k = np.clip(np.searchsorted(traj.waypoint_times, traj.t, side="right") - 1, 0,
                    len(traj.waypoint_times) - 2)
        return np.array([tau[k == s].max(axis=0) for s in range(len(traj.waypoint_times) - 1)])

    peaks = segment_peaks(free)
    effort = 0.97 * peaks.max(axis=0)           # binds on the segments at a joint's peak
    binding = (peaks > effort).any(axis=1)
    assert binding.any() and not binding.all()
    limited = _run("toppra", "2r", torque=(model, effort))
    assert (segment_peaks(limited) <= effort * (1 + TOL)).all()
    durations = np.diff(limited.waypoint_times), np.diff(free.waypoint_times)
    np.testing.assert_allclose(durations[0][~binding], durations[1][~binding], rtol=1e-9)
    assert (durations[0][binding] > durations[1][binding]).all()


# -- duration targets -----------------------------------------------------------------------

@pytest.mark.parametrize("method", TIMING_METHODS)
def test_duration_target(method):
    path, vel, acc = CASES["2r"]
    fastest = _run(method, "2r").duration
    target = 1.37 * fastest
    traj = _run(method, "2r", duration=target)
    assert traj.t[-1] == target and traj.waypoint_times[-1] == target
    _check_ends(traj, path)
    _check_limits(traj, vel, acc)
    _check_derivatives(traj, acc, method)
    assert np.max(np.abs(traj.qd)) < np.max(np.abs(_run(method, "2r").qd))
    with pytest.raises(TimingFailed) as e:
        _run(method, "2r", duration=0.9 * fastest)
    assert e.value.field == "timing.duration" and "shorter" in e.value.message


@pytest.mark.parametrize("method", ["cubic", "ruckig"])
def test_duration_target_keeps_boundary_velocities(method):
    path, vel, acc = CASES["2r"]
    v0, vf = np.array([0.4, 0.3]), np.array([-0.2, -0.5])
    fastest = _run(method, "2r", start_velocity=v0, goal_velocity=vf).duration
    traj = _run(method, "2r", start_velocity=v0, goal_velocity=vf, duration=1.2 * fastest)
    assert traj.t[-1] == 1.2 * fastest
    _check_ends(traj, path, v0, vf)
    _check_limits(traj, vel, acc)


def test_toppra_duration_with_moving_end_is_refused():
    along = 0.5 * (PATH2[1] - PATH2[0])
    with pytest.raises(TimingFailed) as e:
        _run("toppra", "2r", start_velocity=along, duration=10.0)
    assert e.value.field == "timing.duration"


# -- options and limits ---------------------------------------------------------------------

def test_options_and_limits_block():
    with pytest.raises(InvalidRequest) as e:
        TimingOptions(method="spline")
    assert "ruckig" in e.value.message
    for bad in ({"duration": 0.0}, {"max_deviation": -0.1}, {"jerk_scale": 1.5}):
        with pytest.raises(InvalidRequest):
            TimingOptions(**bad)
    vel, acc = ROBOT2.velocity_limit, ROBOT2.acceleration_limit
    opts = TimingOptions(method="ruckig", velocity_scale=0.5, acceleration_scale=0.25,
                         jerk_scale=0.5)
    block = limits_block(vel, acc, opts)
    assert block["velocity"] == (0.5 * vel).tolist()
    assert block["acceleration"] == (0.25 * acc).tolist()
    assert block["jerk"] == (0.5 * DEFAULT_JERK_PER_ACCELERATION * acc).tolist()
    assert limits_block(vel, acc, TimingOptions(), effort_limit=ROBOT2.effort_limit)["effort"] \
        == ROBOT2.effort_limit.tolist()
    assert limits_block(vel, acc, TimingOptions(method="cubic"))["jerk"] is None
    # the jerk limit applied is the one reported
    traj = time_parameterize(PATH2, vel, acc, TimingOptions(method="ruckig", dt=DT, jerk_scale=0.5))
    assert np.max(np.abs(traj.qddd) / (0.5 * DEFAULT_JERK_PER_ACCELERATION * acc)) == \
        pytest.approx(1.0, abs=1e-9)


@pytest.mark.parametrize("method", TIMING_METHODS)
def test_single_point_and_repeated_waypoints(method):
    vel, acc = ROBOT2.velocity_limit, ROBOT2.acceleration_limit
    traj = time_parameterize(PATH2[:1], vel, acc, TimingOptions(method=method))
    assert traj.duration == 0.0 and traj.q.shape == (1, 2)
    doubled = np.repeat(PATH2, 2, axis=0)
    a = time_parameterize(doubled, vel, acc, TimingOptions(method=method))
    b = time_parameterize(PATH2, vel, acc, TimingOptions(method=method))
    assert a.duration == pytest.approx(b.duration, rel=1e-12)


# --- TOPP-RA on a fixed 3-joint path -------------------------------------------------------

VEL = np.array([2.0, 1.5, 2.5])
ACC = np.array([5.0, 3.0, 8.0])
PATH = np.array([[0.0, 0.0, 0.0], [0.5, -0.3, 1.0], [1.2, 0.4, 0.2], [1.2, 0.4, -0.8]])


@pytest.mark.parametrize("scale", [1.0, 0.5])
def test_limits_hold_at_every_sample(scale):
    opts = TimingOptions(velocity_scale=scale, acceleration_scale=scale, dt=0.001)
    traj = time_parameterize(PATH, VEL, ACC, opts)
    assert np.all(np.abs(traj.qd) <= VEL * scale * (1 + 1e-6))
    assert np.all(np.abs(traj.qdd) <= ACC * scale * (1 + 1e-6))
    # time-optimal: some joint reaches its velocity or acceleration limit
    assert np.isclose(np.abs(traj.qd / (VEL * scale)).max(), 1.0, atol=1e-3) or \
        np.isclose(np.abs(traj.qdd / (ACC * scale)).max(), 1.0, atol=1e-3)


def test_trajectory_follows_the_path_and_is_consistent():
    traj = time_parameterize(PATH, VEL, ACC, TimingOptions(dt=0.001))
    np.testing.assert_allclose(traj.q[0], PATH[0], atol=1e-12)
    np.testing.assert_allclose(traj.q[-1], PATH[-1], atol=1e-9)
    np.testing.assert_allclose(traj.qd[[0, -1]], 0.0, atol=1e-9)
    assert np.all(np.diff(traj.t) > 0) and np.allclose(np.diff(traj.t)[:-1], 0.001)
    # every sample lies on a segment of the path (rest-to-rest per segment)
    for q in traj.q[::25]:
        dist = min(_segment_distance(q, a, b) for a, b in zip(PATH[:-1], PATH[1:]))
        assert dist < 1e-9
    # velocity is the derivative of position (finite differences)
    fd = np.gradient(traj.q, traj.t, axis=0)
    np.testing.assert_allclose(fd[1:-2], traj.qd[1:-2], atol=2e-2)


def _segment_distance(q, a, b):
    d = b - a
    s = np.clip((q - a) @ d / (d @ d), 0.0, 1.0)
    return np.linalg.norm(q - (a + s * d))


def test_single_point_path():
    traj = time_parameterize(PATH[:1], VEL, ACC, TimingOptions())
    assert traj.duration == 0.0 and traj.q.shape == (1, 3)


def test_straight_segments_evaluate_as_toppras_own_parametrizer():
    """The vectorised constant-acceleration evaluation of a TOPP-RA solution agrees with
    toppra's ParametrizeConstAccel (its reference implementation, point by point)."""
    import toppra
    import toppra.algorithm
    import toppra.constraint

    from zenplan.timing.toppra_law import StraightSegment

    rng = np.random.default_rng(7)
    for _ in range(5):
        qa, qb = rng.uniform(-1, 1, 7), rng.uniform(-1, 1, 7)
        line = toppra.SplineInterpolator([0.0, 1.0], np.vstack([qa, qb]), bc_type="natural")
        constraints = [toppra.constraint.JointVelocityConstraint(np.column_stack([-VEL7, VEL7])),
                       toppra.constraint.JointAccelerationConstraint(np.column_stack([-ACC7, ACC7]))]
        instance = toppra.algorithm.TOPPRA(constraints, line, gridpoints=np.linspace(0, 1, 51),
                                           parametrizer="ParametrizeConstAccel")
        reference = instance.compute_trajectory(0.0, 0.0)
        data = instance.problem_data
        ours = StraightSegment.of(qa, qb, data.gridpoints, data.sd_vec)
        assert ours.duration == pytest.approx(reference.duration, rel=1e-12)
        tau = np.linspace(0.0, ours.duration, 333)
        for order in range(3):
            np.testing.assert_allclose(ours(tau, order), reference(tau, order), rtol=1e-9,
                                       atol=1e-9)


def test_straight_segment_constraints_solve_as_toppras_own():
    """Our straight-segment constraints (limits as path bounds, torques from batched inverse
    dynamics) give TOPP-RA the same problem as toppra's joint velocity, acceleration and
    torque constraints: the same path speeds on the same grid."""
    import pinocchio as pin
    import toppra
    import toppra.algorithm
    import toppra.constraint

    from zenplan.dynamics.inverse import inverse_dynamics
    from zenplan.timing.toppra_constraints import StraightLimits, StraightLine, StraightTorque

    robot = load_world("arm7_table").robot
    model, data = robot.model, robot.model.createData()
    effort = 0.6 * robot.effort_limit
    rng = np.random.default_rng(11)
    solved = 0
    for _ in range(6):
        qa, qb = (rng.uniform(robot.lower, robot.upper) for _ in range(2))
        line = toppra.SplineInterpolator([0.0, 1.0], np.vstack([qa, qb]), bc_type="natural")
        friction = np.full(7, 0.5)
        theirs = [toppra.constraint.JointVelocityConstraint(np.column_stack([-VEL7, VEL7])),
                  toppra.constraint.JointAccelerationConstraint(np.column_stack([-ACC7, ACC7])),
                  toppra.constraint.JointTorqueConstraint(
                      lambda q, qd, qdd: pin.rnea(model, data, q, qd, qdd),
                      np.column_stack([-effort, effort]), friction,
                      discretization_scheme=toppra.constraint.DiscretizationType.Interpolation)]
        ours = [StraightLimits(qb - qa, VEL7, ACC7),
                StraightTorque(qa, qb - qa, 1.0, lambda q, qd, qdd: inverse_dynamics(
                    model, q, qd, qdd), effort, friction)]
        speeds, codes = [], []
        for constraints, path in ((theirs, line), (ours, StraightLine(qa, qb))):
            instance = toppra.algorithm.TOPPRA(constraints, path, gridpoints=np.linspace(0, 1, 41))
            instance.compute_parameterization(0.0, 0.0)
            speeds.append(instance.problem_data.sd_vec)
            codes.append(instance.problem_data.return_code)
        assert codes[0] == codes[1]
        if speeds[0] is not None:
            solved += 1
            np.testing.assert_allclose(speeds[1], speeds[0], rtol=1e-7, atol=1e-9)
    assert solved >= 3


@pytest.mark.parametrize("method", TIMING_METHODS)
def test_the_law_evaluated_for_several_orders_at_once_is_the_law(method):
    """Trajectory.values (one pass over the times for all orders) equals the law asked one
    order at a time, on a sampling grid, at times out of order, and slowed down."""
    from zenplan.dynamics.retiming import resampled, slowed_down

    traj = _run(method, "7dof-a")
    rng = np.random.default_rng(3)
    grid = np.linspace(0.0, traj.duration, 977)
    for t in (grid, rng.permutation(grid), grid[[5]]):
        for one, many in zip((traj(t, k) for k in range(4)), traj.values(t)):
            assert (one is None) == (many is None)
            if one is not None:
                np.testing.assert_array_equal(many, one)
    slow = slowed_down(traj, 1.7, 0.01)
    dense = resampled(slow, DT)
    for k, samples in enumerate((dense.q, dense.qd, dense.qdd)):
        np.testing.assert_array_equal(samples, slow(dense.t, k))


def test_kinematic_segments_in_closed_form_are_toppras_solution():
    """A straight segment under velocity and acceleration limits alone is solved in closed
    form (`_reachable_speeds`): the path speeds toppra computes for its own joint velocity
    and acceleration constraints on the same grid, to its solver's slack (1e-8 a grid point,
    adding up along an acceleration), at rest or moving at either end, within the limits;
    an uncontrollable end is left to toppra, which refuses it."""
    import toppra
    import toppra.algorithm
    import toppra.constraint

    from zenplan.timing import toppra_law
    from zenplan.timing.toppra_law import StraightSegment

    rng = np.random.default_rng(5)
    grid = np.linspace(0.0, 1.0, toppra_law._GRIDPOINTS)
    compared = refused = 0
    for k in range(40):
        qa = rng.uniform(-1, 1, 7)
        qb = qa + rng.uniform(-1, 1, 7) * rng.choice([1e-3, 0.1, 1.0])
        if k % 5 == 0:
            qb[k % 7] = qa[k % 7]                            # a joint that does not move
        vel, acc = VEL7 * rng.uniform(0.3, 2.0, 7), ACC7 * rng.uniform(0.3, 2.0, 7)
        tau, line, kinematic = toppra_law._scaled_line(qa, qb, vel, acc)
        ends = (0.0, 0.0) if k % 2 else tuple(rng.uniform(0.0, 1.5, 2))
        theirs = [toppra.constraint.JointVelocityConstraint(np.column_stack([-vel, vel]) * tau),
                  toppra.constraint.JointAccelerationConstraint(
                      np.column_stack([-acc, acc]) * tau ** 2)]
        path = toppra.SplineInterpolator([0.0, 1.0], np.vstack([qa, qb]), bc_type="natural")
        instance = toppra.algorithm.TOPPRA(theirs, path, gridpoints=grid)
        instance.compute_parameterization(*ends)
        expected = instance.problem_data.sd_vec
        ours = toppra_law._reachable_speeds(kinematic[0].xmax, kinematic[0].umax, *ends,
                                            len(grid))
        if expected is None:
            assert ours is None
            refused += 1
            continue
        if ours is None:          # within the margin of a limit: toppra's own solve answers
            continue
        compared += 1
        np.testing.assert_allclose(ours ** 2, expected ** 2, rtol=0,
                                   atol=1e-8 * len(grid) * max(1.0, float(np.max(ours ** 2))))
        durations = [StraightSegment.of(qa, qb, grid, sd).duration for sd in (ours, expected)]
        assert durations[0] == pytest.approx(durations[1], rel=1e-6)
        assert np.all(ours ** 2 <= kinematic[0].xmax)
        assert np.all(np.abs(np.diff(ours ** 2)) * (len(grid) - 1) / 2 <= kinematic[0].umax)
    assert compared >= 25 and refused >= 1


def test_torque_limited_segments_in_the_kernel_are_toppras_solution():
    """TOPP-RA with the torque constraint in one kernel call (timing/reachability.py): the
    path speeds toppra's TOPPRA computes for the same stage constraints (StraightLimits,
    StraightTorque with friction) on the same grid, to its solver's slack, at rest or moving
    at the ends; where toppra finds no parameterization (an effort bound below gravity's
    torque, an end too fast to stop) the kernel finds none either. The torques at the
    kernel's grid points keep within the bound."""
    import toppra.algorithm

    from zenplan.dynamics.inverse import inverse_dynamics
    from zenplan.timing import reachability, toppra_law
    from zenplan.timing.toppra_constraints import StraightTorque
    from zenplan.timing.toppra_law import StraightSegment

    robot = load_world("arm7_table").robot
    model = robot.model
    rng = np.random.default_rng(17)
    grid = np.linspace(0.0, 1.0, toppra_law._TORQUE_GRIDPOINTS)
    compared = refused = 0
    for k in range(30):
        qa = rng.uniform(robot.lower, robot.upper)
        qb = np.clip(qa + rng.normal(0.0, 0.7, 7), robot.lower, robot.upper)
        effort = robot.effort_limit * (0.02 if k % 6 == 5 else rng.uniform(0.3, 1.0))
        friction = np.full(7, 0.3) if k % 3 == 0 else np.zeros(7)
        tau, line, kinematic = toppra_law._scaled_line(qa, qb, VEL7, ACC7)
        ends = (0.0, 0.0) if k % 4 else tuple(rng.uniform(0.0, 1.0, 2))
        torque = StraightTorque(line.qa, line.d, tau, lambda q, qd, qdd: inverse_dynamics(
            model, q, qd, qdd), effort, friction)
        instance = toppra.algorithm.TOPPRA(kinematic + [torque], line, gridpoints=grid)
        instance.compute_parameterization(*ends)
        theirs = instance.problem_data.sd_vec
        ok = instance.problem_data.return_code == toppra.algorithm.ParameterizationReturnCode.Ok
        a, b, c = torque.coefficients(grid)
        ours, code = reachability.path_speeds(a, b, c, effort.copy(), kinematic[0].umax,
                                              kinematic[0].xmax, grid, *ends)
        assert (code == reachability.OK) == ok, (k, code)
        if not ok:
            assert np.isnan(ours).all()
            refused += 1
            continue
        compared += 1
        np.testing.assert_allclose(ours, theirs, rtol=1e-5, atol=1e-7)
        durations = [StraightSegment.of(qa, qb, grid, sd).duration for sd in (ours, theirs)]
        assert durations[0] == pytest.approx(durations[1], rel=1e-5)
        x, u = ours ** 2, 0.5 * np.diff(ours ** 2) / np.diff(grid)
        assert np.all(np.abs(a[:-1] * u[:, None] + b[:-1] * x[:-1, None] + c[:-1])
                      <= effort * (1 + 1e-9))
    assert compared >= 15 and refused >= 3, (compared, refused)


def test_toppra_is_imported_without_matplotlib_or_scipy_interpolate_and_its_splines_work():
    """toppra binds scipy.interpolate's classes at import and imports scipy.sparse for its
    ECOS wrapper; zenplan's import defers them (0.25 s and 0.1 s of every process) and they
    still work once called: a SplineInterpolator through its waypoints, a SimplePath's BPoly,
    the ECOS wrapper's scipy.sparse."""
    import subprocess
    import sys

    code = ("import sys; from zenplan.timing.toppra_import import toppra; "
            "print(sorted(m for m in ('matplotlib', 'scipy.interpolate', 'scipy.sparse') "
            "if m in sys.modules)); "
            "import numpy as np; p = toppra.SplineInterpolator([0, 1, 2], [[0.0], [1.0], [0.5]]); "
            "s = toppra.SimplePath([0, 1], np.array([[0.0], [2.0]])); "
            "from toppra.solverwrapper import ecos_solverwrapper as e; "
            "m = e.scipy.sparse.csc_matrix(np.eye(2)); "
            "print(float(p(np.array([1.0]))[0, 0]), float(s(np.array([0.5]))[0, 0]), m.nnz)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd="/")
    assert out.returncode == 0, out.stderr
    first, second = out.stdout.strip().splitlines()
    assert first == "[]"
    assert [float(x) for x in second.split()] == pytest.approx([1.0, 1.0, 2.0])
