"""Closed-loop simulation of a controller tracking a timed trajectory.

The plant is the rigid-body model with joint friction,
M(q) qdd + C(q, qd) qd + g(q) + Fv qd + Fs sgn(qd) = u (notes 002, eq. 4.26 with B = Fv,
plus the Coulomb term of notes 000), integrated forward with the articulated-body algorithm
(ABA) by a fixed-step Runge-Kutta method (Ralston's RK3, or the classical RK4). The
controller (notes 002, ch. 4.2) runs at the same step, its torque held constant over each
step (zero-order hold) and clipped at the effort limits. The controller may use a
mismatched model (`TrackingOptions.mass_scale`); the plant always has the true one. The
loop runs in numba (`dynamics.kernels.simulate`, a chunk of steps a call), a long one in
two halves on two cores (`dynamics.two_halves`); a model `dynamics.kernels.pack` cannot
pack runs the same loop in Python over pinocchio.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from zenplan.dynamics import kernels, two_halves
from zenplan.dynamics.friction import Friction, friction_arrays
from zenplan.dynamics.inverse import _check_model, _effort_limit, _trajectory
from zenplan.dynamics.models import with_mass_scale
from zenplan.dynamics.options import TrackingOptions
from zenplan.errors import InvalidRequest
from zenplan.timing.trajectory import Trajectory


@dataclass(frozen=True, eq=False)
class TrackingReport:
    """How closely the simulated arm followed the reference.

    The error is e = q_d - q (rad), evaluated at the K + 1 control instants t, which span
    the trajectory and then `settle_time` s more with the reference held at its end.
    rms_error: sqrt(mean of e^2 over all instants and joints), rad.
    max_error: max over instants of the max-abs joint error, i.e. max |e|, rad.
    final_error: max-abs joint error at the final instant (t = duration + settle_time), rad.
    saturated_fraction: fraction of the K control steps in which at least one
    joint's commanded torque exceeded its effort limit and was clipped (0 to 1).
    t: (K+1,) s, control instants 0, dt, 2 dt, ..., duration (last step may be shorter),
    then on to duration + settle_time in steps of dt.
    q: (K+1, dof) rad, simulated positions at t.
    error: (K+1, dof) rad, q_d(t) - q.
    tau: (K, dof) N m, torque applied over step k (after clipping).
    max_joint_error: (dof,) rad, max over instants of |e| per joint.
    controller, mass_scale, settle_time (s), integrator: the options simulated.
    """

    rms_error: float
    max_error: float
    final_error: float
    saturated_fraction: float
    t: np.ndarray
    q: np.ndarray
    error: np.ndarray
    tau: np.ndarray
    max_joint_error: np.ndarray | None = None
    controller: str = "computed_torque"
    mass_scale: float = 1.0
    settle_time: float = 0.0
    integrator: str = "rk3"

    def as_dict(self) -> dict:
        """JSON-ready: rms_error, max_error, final_error (rad), saturated_fraction,
        max_joint_error (list, rad), controller, mass_scale, settle_time (s), integrator."""
        return {"rms_error": float(self.rms_error), "max_error": float(self.max_error),
                "final_error": float(self.final_error),
                "saturated_fraction": float(self.saturated_fraction),
                "max_joint_error": (None if self.max_joint_error is None else
                                    [float(e) for e in self.max_joint_error]),
                "controller": self.controller, "mass_scale": float(self.mass_scale),
                "settle_time": float(self.settle_time), "integrator": self.integrator}


def _control_times(duration: float, dt: float, settle_time: float = 0.0) -> np.ndarray:
    """(K+1,) s: 0, dt, ..., with an instant exactly at `duration` (last step before it <= dt),
    then duration + dt, ... up to exactly duration + settle_time."""
    times = _grid(duration, dt)
    if settle_time > 0.0:
        times = np.concatenate([times, duration + _grid(settle_time, dt)[1:]])
    return times


def _grid(total: float, dt: float) -> np.ndarray:
    steps = int(np.ceil(total / dt - 1e-9)) if total > 0.0 else 0
    times = np.arange(steps + 1, dtype=np.float64) * dt
    times[-1] = total
    return times


def _reference(traj: Trajectory, t, q, qd, qdd, times, samples: Trajectory | None = None):
    """Reference (q_d, qd_d) at `times` (K+1,) s, each (K+1, dof), and a_d (K, dof).

    With a law (`traj(t, order)`) q_d and qd_d are its exact values (those of `samples`,
    the law evaluated already, when they are at these very times up to traj.duration);
    otherwise q_d is the quintic Hermite interpolant of the samples q, qd, qdd on each
    sample interval and qd_d its derivative. After traj.duration the reference rests at
    q_d(duration).
    a_d[k] = (qd_d(t[k+1]) - qd_d(t[k])) / (t[k+1] - t[k]) is the mean desired acceleration
    over control step k: the zero-order-hold feedforward that gives the desired change of
    speed over the step even when qdd_d jumps inside it (TOPP-RA's and the blends'
    accelerations are piecewise constant and jump between control instants). Interpolating
    the 10 ms qdd samples linearly instead smears those jumps into feedforward errors of up
    to 36 rad/s^2 on the arm7_table demo (max tracking error 2.3e-3 rad, 1.8e-4 now).
    """
    duration = float(t[-1])
    inside = times <= duration
    span = times[inside]
    if traj.law is None:
        q_in, qd_in = _hermite5(t, q, qd, qdd, span)
    elif samples is not None and samples.law is traj.law and np.array_equal(samples.t, span):
        q_in, qd_in = samples.q, samples.qd
    else:
        q_in, qd_in = traj.values(span, (0, 1))
    dof = q.shape[1]
    q_d = np.empty((times.size, dof))
    qd_d = np.zeros((times.size, dof))
    q_d[inside], qd_d[inside] = q_in, qd_in
    q_d[~inside] = q_in[-1]
    a_d = np.diff(qd_d, axis=0) / np.diff(times)[:, None]
    return q_d, qd_d, a_d


def _hermite5(t, q, qd, qdd, times):
    """Quintic Hermite interpolant of samples (q, qd, qdd) at times t, and its derivative,
    at `times` (each (len(times), dof)); exact for motions quintic on each interval."""
    n = t.size
    if n == 1:
        rep = np.ones((times.size, 1))
        return rep * q[0], rep * qd[0]
    i = np.clip(np.searchsorted(t, times, side="right") - 1, 0, n - 2)
    h = (t[i + 1] - t[i])[:, None]
    s = np.clip((times[:, None] - t[i][:, None]) / h, 0.0, 1.0)
    p0, p1 = q[i], q[i + 1]
    v0, v1 = qd[i] * h, qd[i + 1] * h
    a0, a1 = qdd[i] * h * h, qdd[i + 1] * h * h
    s2, s3, s4, s5 = s * s, s ** 3, s ** 4, s ** 5
    h00 = 1 - 10 * s3 + 15 * s4 - 6 * s5
    h10 = s - 6 * s3 + 8 * s4 - 3 * s5
    h20 = 0.5 * (s2 - 3 * s3 + 3 * s4 - s5)
    h01 = 10 * s3 - 15 * s4 + 6 * s5
    h11 = -4 * s3 + 7 * s4 - 3 * s5
    h21 = 0.5 * (s3 - 2 * s4 + s5)
    d00 = -30 * s2 + 60 * s3 - 30 * s4
    d10 = 1 - 18 * s2 + 32 * s3 - 15 * s4
    d20 = 0.5 * (2 * s - 9 * s2 + 12 * s3 - 5 * s4)
    d01 = -d00
    d11 = -12 * s2 + 28 * s3 - 15 * s4
    d21 = 0.5 * (3 * s2 - 8 * s3 + 5 * s4)
    pos = h00 * p0 + h10 * v0 + h20 * a0 + h01 * p1 + h11 * v1 + h21 * a1
    vel = (d00 * p0 + d10 * v0 + d20 * a0 + d01 * p1 + d11 * v1 + d21 * a1) / h
    return pos, vel


class SimulationStopped(Exception):
    """simulate_tracking was stopped by its `stop` event before it finished."""


class StopSignal(threading.Event):
    """A threading.Event that the numba simulation loop sees too: set() also raises its
    `flag` ((1,) uint8), which the loop looks at every kernels.STOP_POLL steps, so a
    simulation given it as `stop` ends within that many steps of set() rather than at the
    end of its chunk of steps (a fifth of the Panda's answers stop one begun on a
    trajectory that their torque check then refuses)."""

    def __init__(self):
        super().__init__()
        self.flag = np.zeros(1, dtype=np.uint8)

    def set(self) -> None:
        self.flag[0] = 1
        super().set()


def simulate_tracking(model: pin.Model, effort_limit, traj: Trajectory,
                      options: TrackingOptions | None = None, *,
                      friction: Friction | None = None,
                      stop: threading.Event | None = None,
                      samples: Trajectory | None = None) -> TrackingReport:
    """Simulate `options.controller` tracking `traj` and measure the tracking error.

    model: the plant (the true robot, payload included); effort_limit: (dof,) N m, each > 0
    (inf = unlimited); commanded torques are clipped to it. traj: reference, evaluated at
    the control instants through its law when it has one, else interpolated from its
    samples (see `_reference`). friction: joint friction of the plant, None for none; the
    controllers that model the dynamics (computed_torque) compensate it, pd_plus does not.
    stop: an event that, once set, ends the simulation with SimulationStopped at its next
    chunk of steps, a StopSignal within kernels.STOP_POLL steps (a caller's simulation of a
    trajectory that turned out not to be the answer); the steps are the same with it as
    without. samples: traj's law evaluated every options.dt s already
    (`dynamics.resampled(traj, options.dt)`, as the torque check on the verification grid
    has it), taken as the reference instead of evaluating the law again; ignored unless
    its law is traj's and its times the control instants'.

    The state starts at (traj.q[0], traj.qd[0]) and is advanced over traj.duration +
    options.settle_time in steps of options.dt s (the step before duration shortened to land
    on it) by a fixed-step Runge-Kutta method (options.integrator: Ralston's third-order
    rk3 by default, or the classical rk4) on (q, qd)' = (qd, ABA(q, qd, u - Fv qd -
    Fs sgn(qd))), u held constant over the step (zero-order hold). With e = q_d - q at the
    start of step k, a_d the mean desired acceleration over the step, and hats for the
    controller's model (masses and inertias times options.mass_scale):
      computed_torque: u = M^(q) (a_d + kp e + kd e') + c^(q, qd) + g^(q) + Fv v_d + Fs sgn(v_d)
        (notes 002, 4.27 with a_q of 4.29), the rigid-body part in one RNEA call; friction
        is compensated at v_d, the mean desired speed over the step, rather than at the
        measured qd as in 4.27: held over a step, a compensation at the step's starting speed
        lags the plant's friction (for a light wrist joint Fv dt / M is ~0.1 at dt = 1 ms)
        and flips sign late at every stop.
      pd_plus: u = g^(q) + Kp e + Kd e', Kp = kp D, Kd = kd D, D = diag(M^(q_d(0)))
        (notes 002, 4.2.1 and its PD+ row of the controller table: gravity compensation
        only, no feedforward of M qdd_d or C qd_d, no friction compensation).
      none: u = 0 (the arm falls under gravity).
    The plant and the controller's model are packed once (`dynamics.kernels.pack`) and the
    loop runs in numba, a chunk of steps a call (a long one in two halves at once, joined
    where they agree: `dynamics.two_halves`); for a model that cannot be packed the same
    loop runs over pinocchio's rnea, aba and computeGeneralizedGravity
    (`_simulate_with_pinocchio`).
    """
    options = TrackingOptions() if options is None else options
    if not isinstance(options, TrackingOptions):
        raise InvalidRequest(f"options must be TrackingOptions, got {type(options).__name__}",
                             field="options")
    dof = _check_model(model)
    lim = _effort_limit(effort_limit, dof)
    t_ref, q_s, qd_s, qdd_s = _trajectory(traj, dof)
    viscous, coulomb = friction_arrays(friction, dof)
    has_friction = friction is not None and bool(np.any(viscous) or np.any(coulomb))

    times = _control_times(float(t_ref[-1]), options.dt, options.settle_time)
    q_d, qd_d, a_d = _reference(traj, t_ref, q_s, qd_s, qdd_s, times, samples)
    steps = times.size - 1
    v_d = np.diff(q_d, axis=0) / np.diff(times)[:, None]    # mean desired speed over a step

    ctrl = model if options.mass_scale == 1.0 else with_mass_scale(model, options.mass_scale)
    plant_arrays, ctrl_arrays = kernels.pack(model), kernels.pack(ctrl)
    packed = plant_arrays is not None and ctrl_arrays is not None
    controller = options.controller
    kp, kd = np.full(dof, float(options.kp)), np.full(dof, float(options.kd))
    if controller == "pd_plus":
        if packed:
            inertia = np.diag(kernels.mass_matrix(ctrl_arrays, q_d[0])).copy()
        else:
            inertia = np.diag(pin.crba(ctrl, ctrl.createData(), q_d[0])).copy()
        kp, kd = kp * inertia, kd * inertia
    hs = np.diff(times)
    if packed:

        flag = stop.flag if isinstance(stop, StopSignal) else None

        def run(k0, k1, q0, v0):
            if stop is not None and stop.is_set():
                raise SimulationStopped("the tracking simulation was stopped")
            out = kernels.simulate(
                plant_arrays, ctrl_arrays, controller, q0, v0, q_d[k0:k1 + 1],
                qd_d[k0:k1 + 1], a_d[k0:k1], v_d[k0:k1], hs[k0:k1], kp, kd, viscous, coulomb,
                has_friction, lim, ctrl is model, options.integrator, with_velocity=True,
                stop_flag=flag)
            if out[2].shape[0] < k1 - k0:         # the loop saw the flag: steps left untaken
                raise SimulationStopped("the tracking simulation was stopped")
            return out

        halves = two_halves.split_at(hs, float(options.kp), controller)
        if halves is not None:
            q, _, tau, saturated = two_halves.simulate_in_two(run, q_s[0], qd_s[0], q_d, qd_d,
                                                              steps, halves)
        else:
            q, _, tau, saturated = two_halves.simulate_in_chunks(run, q_s[0], qd_s[0], steps)
    else:
        q, tau, saturated = _simulate_with_pinocchio(
            model, ctrl, controller, q_s[0], qd_s[0], q_d, qd_d, a_d, v_d, hs, kp, kd, viscous,
            coulomb, has_friction, lim, options.integrator)

    error = q_d - q
    abs_err = np.abs(error)
    with np.errstate(over="ignore", invalid="ignore"):     # a diverged simulation: inf, nan
        rms = float(np.sqrt(np.mean(error * error)))
    return TrackingReport(
        rms_error=rms,
        max_error=float(abs_err.max()),
        final_error=float(abs_err[-1].max()),
        saturated_fraction=float(saturated.mean()) if steps else 0.0,
        t=times, q=q, error=error, tau=tau, max_joint_error=abs_err.max(axis=0),
        controller=controller, mass_scale=float(options.mass_scale),
        settle_time=float(options.settle_time), integrator=options.integrator)


def _simulate_with_pinocchio(model: pin.Model, ctrl: pin.Model, controller: str, q0, qd0, q_d,
                             qd_d, a_d, v_d, hs, kp, kd, viscous, coulomb,
                             has_friction: bool, lim, integrator: str = "rk3"):
    """`dynamics.kernels.simulate` (same arguments, same results) in Python over pinocchio:
    the path for models `kernels.pack` cannot pack. model: the plant, ctrl: the controller's
    model. Two pinocchio Data (plant, controller) are created and reused for every step."""
    steps, dof = hs.size, q0.size
    hs = hs.tolist()
    q = np.empty((steps + 1, dof))
    v = np.empty((steps + 1, dof))
    q[0], v[0] = q0, qd0
    commands = np.zeros((steps, dof))
    tau = np.zeros((steps, dof))
    data, ctrl_data = model.createData(), ctrl.createData()
    aba, rnea, gravity = pin.aba, pin.rnea, pin.computeGeneralizedGravity
    neg_lim = -lim
    zero = np.zeros(dof)

    def accel(qs, vs, u):
        if has_friction:
            u = u - viscous * vs - coulomb * np.sign(vs)
        return aba(model, data, qs, vs, u)

    # the first stage's acceleration is the commanded one (see kernels.simulate)
    inverse_of_plant = ctrl is model and controller == "computed_torque" and not has_friction
    for k in range(steps):
        qk, vk, h = q[k], v[k], hs[k]
        commanded = None
        if controller == "none":
            u = zero
        else:
            e, e_dot = q_d[k] - qk, qd_d[k] - vk
            if controller == "computed_torque":
                desired = a_d[k] + kp * e + kd * e_dot
                cmd = rnea(ctrl, ctrl_data, qk, vk, desired)
                if has_friction:
                    cmd = cmd + viscous * v_d[k] + coulomb * np.sign(v_d[k])
            else:
                cmd = gravity(ctrl, ctrl_data, qk) + kp * e + kd * e_dot
            commands[k] = cmd
            u = np.clip(cmd, neg_lim, lim)
            tau[k] = u
            if inverse_of_plant and not (np.abs(cmd) > lim).any():
                commanded = desired
        hh = 0.5 * h
        a1 = accel(qk, vk, u) if commanded is None else commanded
        v2 = vk + hh * a1
        a2 = accel(qk + hh * vk, v2, u)
        if integrator == "rk3":
            v3 = vk + 0.75 * h * a2
            a3 = accel(qk + 0.75 * h * v2, v3, u)
            q[k + 1] = qk + (h / 9.0) * (2.0 * vk + 3.0 * v2 + 4.0 * v3)
            v[k + 1] = vk + (h / 9.0) * (2.0 * a1 + 3.0 * a2 + 4.0 * a3)
            continue
        v3 = vk + hh * a2
        a3 = accel(qk + hh * v2, v3, u)
        v4 = vk + h * a3
        a4 = accel(qk + h * v3, v4, u)
        q[k + 1] = qk + (h / 6.0) * (vk + 2.0 * (v2 + v3) + v4)
        v[k + 1] = vk + (h / 6.0) * (a1 + 2.0 * (a2 + a3) + a4)
    return q, tau, (np.abs(commands) > lim).any(axis=1)
