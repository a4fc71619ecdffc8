"""The numba rigid-body kernels (dynamics.kernels) against independent truth.

Truth is pinocchio's rnea, aba, crba and computeGeneralizedGravity on the built-in worlds'
robots, the shared Panda (reduced to panda_arm), payload and mass-scaled variants and a
hand-made tree with every supported joint type (unaligned revolute and prismatic axes,
tilted gravity, rotor inertias); and the closed-form planar 2R (notes 000). Then the tracking
simulation and the inverse dynamics along a trajectory, kernels against the pinocchio path
they replace (`kernels.pinocchio_only`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from test_dynamics import closed_form_tau
from test_dynamics_closed_form import gravity as closed_form_gravity
from test_dynamics_closed_form import mass_matrix as closed_form_mass_matrix
from test_dynamics_tracking import DEMO_PATHS

from zenplan import compiling
from zenplan.dynamics import (
    Friction,
    TrackingOptions,
    check_torque,
    inverse_dynamics,
    kernels,
    simulate_tracking,
    with_mass_scale,
    with_point_mass,
)
from zenplan.timing import TimingOptions, time_parameterize
from zenplan.timing.trajectory import Trajectory
from zenplan.worlds import load_world


@pytest.fixture(autouse=True)
def _kernels_compiled():
    """On a first use (empty numba cache) the first kernel call starts a background
    compiler, and `kernels.pack` returns None until it has the dynamics kernels ready
    (zenplan.compiling): these tests are about the kernels themselves, so each waits."""
    compiling.wait("dynamics")


RTOL = 1e-9     # relative to the largest entry of the pinocchio result
STATES = 40


def hand_made_model(seed: int = 3) -> pin.Model:
    """A branching tree of 8 bodies with every joint type `pack` supports, random
    placements and inertias, rotor inertias and gravity off the vertical; the unaligned
    prismatic axis is not a unit vector (pinocchio moves the joint q times it).

    joint:  RevoluteUnaligned, PrismaticUnaligned, RY, PX (on joint 2), RX, PZ (on the base),
            RZ, PY (on joint 6); parents 0, 1, 2, 2, 4, 0, 6, 7.
    """
    rng = np.random.default_rng(seed)

    def unit(v):
        v = np.asarray(v, dtype=np.float64)
        return v / np.linalg.norm(v)

    joints = [(0, pin.JointModelRevoluteUnaligned(unit([0.3, -0.8, 0.5]))),
              (1, pin.JointModelPrismaticUnaligned(1.5 * unit([-0.6, 0.2, 0.7]))),
              (2, pin.JointModelRY()), (2, pin.JointModelPX()), (4, pin.JointModelRX()),
              (0, pin.JointModelPZ()), (6, pin.JointModelRZ()), (7, pin.JointModelPY())]
    model = pin.Model()
    model.name = "hand_made"
    for k, (parent, joint) in enumerate(joints):
        placement = pin.SE3(pin.rpy.rpyToMatrix(*rng.uniform(-np.pi, np.pi, 3)),
                            rng.uniform(-0.4, 0.4, 3))
        joint_id = model.addJoint(parent, joint, placement, f"joint{k + 1}")
        a = rng.normal(size=(3, 3)) * 0.1
        inertia = pin.Inertia(float(rng.uniform(0.5, 3.0)), rng.uniform(-0.2, 0.2, 3),
                              a @ a.T + 0.01 * np.eye(3))
        model.appendBodyToJoint(joint_id, inertia, pin.SE3.Identity())
    model.armature = rng.uniform(0.0, 0.2, model.nv)
    model.gravity = pin.Motion(np.array([0.8, -0.5, -9.7]), np.zeros(3))
    return model


def arm7():
    return load_world("arm7_table").robot.model


def planar2r():
    return load_world("planar2r_wall").robot.model


MODELS = {
    "arm7_table": arm7,
    "planar2r_wall": planar2r,
    "arm7_table+payload": lambda: with_point_mass(arm7(), "arm7_link7", 1.3, [0.02, -0.03, 0.1]),
    "arm7_table*0.8": lambda: with_mass_scale(arm7(), 0.8),
    "hand_made": hand_made_model,
}


def random_states(model: pin.Model, n: int, seed: int):
    """(q, qd, qdd), each (n, dof): q within the limits where they are finite."""
    rng = np.random.default_rng(seed)
    lower = np.where(np.isfinite(model.lowerPositionLimit), model.lowerPositionLimit, -np.pi)
    upper = np.where(np.isfinite(model.upperPositionLimit), model.upperPositionLimit, np.pi)
    q = rng.uniform(np.maximum(lower, -np.pi), np.minimum(upper, np.pi), size=(n, model.nv))
    return q, rng.uniform(-3.0, 3.0, size=(n, model.nv)), rng.uniform(-10.0, 10.0,
                                                                        size=(n, model.nv))


def assert_close(actual, expected):
    """Equal to RTOL relative to the largest entry of `expected`."""
    expected = np.asarray(expected)
    np.testing.assert_allclose(actual, expected, rtol=RTOL,
                               atol=RTOL * max(1.0, float(np.abs(expected).max())))


def symmetric(m):
    return np.triu(m) + np.triu(m, 1).T


def check_against_pinocchio(model: pin.Model, seed: int):
    arrays = kernels.pack(model)
    assert arrays is not None and arrays.dof == model.nv
    data = model.createData()
    q, qd, qdd = random_states(model, STATES, seed)
    for x, v, a in zip(q, qd, qdd):
        tau = pin.rnea(model, data, x, v, a).copy()
        assert_close(kernels.rnea(arrays, x, v, a), tau)
        assert_close(kernels.aba(arrays, x, v, tau), pin.aba(model, data, x, v, tau))
        assert_close(kernels.aba(arrays, x, v, tau), a)
        assert_close(kernels.mass_matrix(arrays, x), symmetric(pin.crba(model, data, x)))
        assert_close(kernels.gravity(arrays, x), pin.computeGeneralizedGravity(model, data, x))
    batch = kernels.rnea_batch(arrays, q, qd, qdd)
    assert batch.shape == q.shape
    assert_close(batch, np.array([pin.rnea(model, data, *s) for s in zip(q, qd, qdd)]))


@pytest.mark.parametrize("name", sorted(MODELS))
def test_kernels_match_pinocchio(name):
    check_against_pinocchio(MODELS[name](), seed=sorted(MODELS).index(name))


@pytest.mark.mbm
def test_kernels_match_pinocchio_on_the_reduced_panda(mbm):
    from zenplan.worlds.moveit import moveit_world

    world = moveit_world(Path(mbm / "panda" / "panda.urdf"), Path(mbm / "panda" / "panda.srdf"))
    model = world.robot.model
    assert model.nv == 7 and model.njoints == 8     # the fingers are locked
    check_against_pinocchio(model, seed=21)
    check_against_pinocchio(with_point_mass(model, "panda_hand", 0.8, [0.0, 0.0, 0.1]),
                            seed=22)


def test_planar_2r_closed_form():
    """tau = M qdd + c + g, M and g of notes 000's 2R example (m = L = 1, g = 9.81)."""
    arrays = kernels.pack(planar2r())
    q, qd, qdd = random_states(planar2r(), STATES, seed=31)
    np.testing.assert_allclose(kernels.rnea_batch(arrays, q, qd, qdd),
                               closed_form_tau(q, qd, qdd), rtol=0, atol=1e-9)
    for x, v, a in zip(q, qd, qdd):
        np.testing.assert_allclose(kernels.mass_matrix(arrays, x), closed_form_mass_matrix(x),
                                   rtol=0, atol=1e-12)
        np.testing.assert_allclose(kernels.gravity(arrays, x), closed_form_gravity(x), rtol=0,
                                   atol=1e-12)
        tau = closed_form_tau(x[None], v[None], a[None])[0]
        np.testing.assert_allclose(kernels.aba(arrays, x, v, tau), a, rtol=0, atol=1e-9)


def test_pack_is_cached_per_model_and_fields_are_read_only():
    model = arm7()
    arrays = kernels.pack(model)
    assert kernels.pack(model) is arrays
    assert kernels.pack(pin.Model(model)) is not arrays            # another object
    assert not any(a.flags.writeable for a in arrays.as_tuple())
    np.testing.assert_array_equal(arrays.parent, np.arange(7) - 1)   # a chain
    assert arrays.spatial_inertia.shape == (7, 6, 6)
    np.testing.assert_allclose(arrays.gravity, [0.0, 0.0, -9.81, 0.0, 0.0, 0.0])
    with kernels.pinocchio_only():
        assert kernels.pack(model) is None
    assert kernels.pack(model) is arrays


def unsupported_model() -> pin.Model:
    """nq == nv, but a 3-dof translation joint `pack` does not know: a planar 2R on a
    translating base."""
    model = pin.Model()
    base = model.addJoint(0, pin.JointModelTranslation(), pin.SE3.Identity(), "base")
    model.appendBodyToJoint(base, pin.Inertia(2.0, np.zeros(3), 0.1 * np.eye(3)),
                            pin.SE3.Identity())
    parent = base
    for k in range(2):
        placement = pin.SE3(np.eye(3), np.array([1.0 if k else 0.0, 0.0, 0.0]))
        parent = model.addJoint(parent, pin.JointModelRY(), placement, f"joint{k + 1}")
        model.appendBodyToJoint(parent, pin.Inertia(1.0, np.array([1.0, 0.0, 0.0]),
                                                    0.01 * np.eye(3)), pin.SE3.Identity())
    return model


def test_unsupported_joints_are_not_packed_and_keep_the_pinocchio_path():
    model = unsupported_model()
    assert model.nq == model.nv == 5
    assert kernels.pack(model) is None
    assert kernels.pack(pin.buildModelFromXML(
        '<robot name="c"><link name="a"/><link name="b"/><joint name="j" type="continuous">'
        '<parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint></robot>')) is None
    q, qd, qdd = random_states(model, 5, seed=41)
    data = model.createData()
    np.testing.assert_array_equal(inverse_dynamics(model, q, qd, qdd),
                                  [pin.rnea(model, data, *s) for s in zip(q, qd, qdd)])
    t = np.linspace(0.0, 0.5, 51)
    traj = Trajectory(t=t, q=np.zeros((51, 5)), qd=np.zeros((51, 5)), qdd=np.zeros((51, 5)))
    report = simulate_tracking(model, np.full(5, 100.0), traj)
    assert report.max_error < 1e-6


# tracking and inverse dynamics: the kernels against the pinocchio path they replace


@pytest.fixture(scope="module", params=sorted(DEMO_PATHS))
def demo(request):
    robot = load_world(request.param).robot
    traj = time_parameterize(np.array(DEMO_PATHS[request.param]), robot.velocity_limit,
                             robot.acceleration_limit, TimingOptions())
    return robot, traj


def both_paths(function, *args, **kwargs):
    fast = function(*args, **kwargs)
    with kernels.pinocchio_only():
        slow = function(*args, **kwargs)
    return fast, slow


@pytest.mark.parametrize("controller, mass_scale, friction_kind, limit_scale, integrator", [
    ("computed_torque", 1.0, None, 1.0, "rk3"),
    ("computed_torque", 1.0, None, 1.0, "rk4"),
    ("computed_torque", 0.8, "both", 1.0, "rk3"),
    ("computed_torque", 1.0, "both", 0.15, "rk3"),          # clipped at the effort limits
    ("pd_plus", 1.0, "viscous", 1.0, "rk4"),
    ("pd_plus", 1.2, None, 0.3, "rk3"),
    ("none", 1.0, "both", 1.0, "rk3"),
])
def test_tracking_kernel_matches_the_pinocchio_loop(demo, controller, mass_scale,
                                                    friction_kind, limit_scale, integrator):
    """The same trajectories to 1e-9 rad. (The cases are chosen well conditioned: with
    limit_scale 0.15, pd_plus and mass_scale 1.2 the arm7_table loop itself turns a 1e-15 rad
    change of its start into 1e-5 rad at t = 1 s, either way. And pd_plus gets no Coulomb
    friction: it starts at rest with gravity compensated exactly, so the first step's
    speeds are rounding noise of about 1e-17 rad/s whose signs, Fs sgn(qd), decide 1e-5 rad
    later on; two exact algorithms that round differently part there.)"""
    robot, traj = demo
    dof = robot.model.nv
    friction = None if friction_kind is None else Friction(
        viscous=np.linspace(0.2, 1.0, dof),
        coulomb=np.linspace(0.5, 0.1, dof) if friction_kind == "both" else np.zeros(dof))
    options = TrackingOptions(controller=controller, mass_scale=mass_scale, settle_time=0.2,
                              integrator=integrator)
    fast, slow = both_paths(simulate_tracking, robot.model, robot.effort_limit * limit_scale,
                            traj, options, friction=friction)
    np.testing.assert_array_equal(fast.t, slow.t)
    np.testing.assert_allclose(fast.q, slow.q, rtol=0, atol=1e-9)
    np.testing.assert_allclose(fast.tau, slow.tau, rtol=0,
                               atol=1e-9 * max(1.0, float(np.abs(slow.tau).max())))
    assert fast.saturated_fraction == slow.saturated_fraction
    if limit_scale < 1.0 and controller != "none":
        assert fast.saturated_fraction > 0.0
    for field in ("rms_error", "max_error", "final_error"):
        assert getattr(fast, field) == pytest.approx(getattr(slow, field), rel=1e-6, abs=1e-12)


def test_the_first_stage_shortcut_of_an_exact_computed_torque_loop_changes_nothing(demo):
    """With the controller's model the plant's (computed_torque, no friction, no clipping),
    the first stage takes the commanded acceleration instead of ABA(q, qd, u): the same
    simulation to rounding, with either integrator, clipped steps included (they take the
    ABA call)."""
    robot, traj = demo
    arrays = kernels.pack(robot.model)
    dof = robot.model.nv
    t = np.linspace(0.0, traj.duration, 400)
    q_d, qd_d, qdd_d = traj(t, 0), traj(t, 1), traj(t, 2)
    q0 = q_d[0] + 1e-3              # an initial error for the loop to take out
    for limit_scale, integrator in ((1.0, "rk3"), (0.15, "rk3"), (1.0, "rk4")):
        args = (arrays, arrays, "computed_torque", q0, qd_d[0], q_d, qd_d, qdd_d[:-1],
                np.diff(q_d, axis=0) / np.diff(t)[:, None], np.diff(t), np.full(dof, 400.0),
                np.full(dof, 40.0), np.zeros(dof), np.zeros(dof), False,
                robot.effort_limit * limit_scale)
        full, short = (kernels.simulate(*args, same, integrator) for same in (False, True))
        np.testing.assert_allclose(short[0], full[0], rtol=0, atol=1e-11)
        np.testing.assert_allclose(short[1], full[1], rtol=0,
                                   atol=1e-11 * max(1.0, float(np.abs(full[1]).max())))
        np.testing.assert_array_equal(short[2], full[2])


def test_torque_check_kernel_matches_pinocchio(demo):
    robot, traj = demo
    dof = robot.model.nv
    friction = Friction(viscous=np.full(dof, 0.4), coulomb=np.full(dof, 0.7))
    for model in (robot.model, with_point_mass(robot.model, robot.model.frames[-1].name, 2.0)):
        fast, slow = both_paths(check_torque, model, robot.effort_limit, traj,
                                friction=friction)
        assert_close(fast.tau, slow.tau)
        np.testing.assert_allclose(fast.peak_torque_ratio, slow.peak_torque_ratio, rtol=1e-9)
        assert fast.torque_ok == slow.torque_ok
        assert fast.first_violation == slow.first_violation
