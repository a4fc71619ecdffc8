"""Closed-loop simulation of a controller tracking a timed trajectory.

The plant is the rigid-body model M(q) qdd + C(q, qd) qd + g(q) = u (notes 002,
eq. 4.26 without friction), integrated forward with pinocchio's ABA by fixed-step
RK4. The controller is inverse dynamics (computed torque) control (notes 002,
ch. 4.2.2, eqs. 4.27 and 4.29), held constant over each step and clipped at the
effort limits.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from dynamics.inverse import _check_model, _effort_limit, _trajectory
from dynamics.options import TrackingOptions
from timing.trajectory import Trajectory
from worlds.errors import InvalidRequest


@dataclass(frozen=True, eq=False)
class TrackingReport:
    """How closely the simulated arm followed the reference.

    The error is e = q_d - q (rad), evaluated at the K + 1 control instants t.
    rms_error: sqrt(mean of e^2 over all instants and joints), rad.
    max_error: max over instants of the max-abs joint error, i.e. max |e|, rad.
    final_error: max-abs joint error at the final instant (t = duration), rad.
    saturated_fraction: fraction of the K control steps in which at least one
    joint's commanded torque exceeded its effort limit and was clipped (0 to 1).
    t: (K+1,) s, control instants 0, dt, 2 dt, ..., duration (last step may be shorter).
    q: (K+1, dof) rad, simulated positions at t.
    error: (K+1, dof) rad, q_d(t) - q.
    tau: (K, dof) N m, torque applied over step k (after clipping).
    """

    rms_error: float
    max_error: float
    final_error: float
    saturated_fraction: float
    t: np.ndarray
    q: np.ndarray
    error: np.ndarray
    tau: np.ndarray

    def as_dict(self) -> dict:
        """JSON-ready scalars: rms_error, max_error, final_error (rad), saturated_fraction."""
        return {"rms_error": float(self.rms_error), "max_error": float(self.max_error),
                "final_error": float(self.final_error),
                "saturated_fraction": float(self.saturated_fraction)}


def _control_times(duration: float, dt: float) -> np.ndarray:
    """(K+1,) s: 0, dt, ..., with the last instant exactly `duration` (last step <= dt)."""
    steps = int(np.ceil(duration / dt - 1e-9)) if duration > 0.0 else 0
    times = np.arange(steps + 1, dtype=np.float64) * dt
    times[-1] = duration
    return times


def _reference(t, q, qd, qdd, times):
    """Reference (q_d, qd_d, qdd_d), each (len(times), dof), at `times` (s).

    q_d is the cubic Hermite interpolant of the samples q (rad) with slopes qd
    (rad/s) on each sample interval, qd_d its time derivative (so q_d and qd_d are
    consistent), and qdd_d the linear interpolation of the samples qdd (rad/s^2).
    """
    n = t.size
    if n == 1:
        rep = np.ones((times.size, 1))
        return rep * q[0], rep * qd[0], rep * qdd[0]
    i = np.clip(np.searchsorted(t, times, side="right") - 1, 0, n - 2)
    h = (t[i + 1] - t[i])[:, None]
    s = np.clip((times[:, None] - t[i][:, None]) / h, 0.0, 1.0)
    s2, s3 = s * s, s * s * s
    q0, q1, v0, v1 = q[i], q[i + 1], qd[i] * h, qd[i + 1] * h
    q_d = ((2 * s3 - 3 * s2 + 1) * q0 + (s3 - 2 * s2 + s) * v0
           + (-2 * s3 + 3 * s2) * q1 + (s3 - s2) * v1)
    qd_d = ((6 * s2 - 6 * s) * q0 + (3 * s2 - 4 * s + 1) * v0
            + (-6 * s2 + 6 * s) * q1 + (3 * s2 - 2 * s) * v1) / h
    qdd_d = (1.0 - s) * qdd[i] + s * qdd[i + 1]
    return q_d, qd_d, qdd_d


def simulate_tracking(model: pin.Model, effort_limit, traj: Trajectory,
                      options: TrackingOptions | None = None) -> TrackingReport:
    """Simulate `options.controller` tracking `traj` and measure the tracking error.

    effort_limit: (dof,) N m, each > 0 (inf = unlimited); commanded torques are clipped to it.
    traj: reference samples (N, dof) in rad, rad/s, rad/s^2, possibly coarser than dt;
    it is interpolated at the control instants as documented in `_reference`
    (cubic Hermite on q with qd, its derivative for qd, linear for qdd).

    The state starts at (traj.q[0], traj.qd[0]) and is advanced over traj.duration in
    steps of options.dt s (the last one shortened to land on duration) by classical RK4 on
    (q, qd)' = (qd, ABA(q, qd, u)), with u held constant over the step (zero-order hold).
    Controllers, with e = q_d - q at the start of the step:
      computed_torque: u = M(q) (qdd_d + kp e + kd e') + C(q, qd) qd + g(q)
        (notes 002, 4.27 with a_q of 4.29); evaluated in one RNEA call,
        rnea(q, qd, a_q) = M(q) a_q + nle(q, qd), identical to crba/nonLinearEffects.
      none: u = 0 (the arm falls under gravity).
    One pinocchio Data is created per call and reused for every step.
    """
    options = TrackingOptions() if options is None else options
    if not isinstance(options, TrackingOptions):
        raise InvalidRequest(f"options must be TrackingOptions, got {type(options).__name__}",
                             field="options")
    dof = _check_model(model)
    lim = _effort_limit(effort_limit, dof)
    t_ref, q_s, qd_s, qdd_s = _trajectory(traj, dof)

    times = _control_times(float(t_ref[-1]), options.dt)
    q_d, qd_d, qdd_d = _reference(t_ref, q_s, qd_s, qdd_s, times)
    steps = times.size - 1
    hs = np.diff(times).tolist()

    q = np.empty((steps + 1, dof))
    v = np.empty((steps + 1, dof))
    q[0], v[0] = q_s[0], qd_s[0]
    commanded = np.zeros((steps, dof))
    tau = np.zeros((steps, dof))

    data = model.createData()
    aba, rnea = pin.aba, pin.rnea
    computed_torque = options.controller == "computed_torque"
    kp, kd = options.kp, options.kd
    neg_lim = -lim
    zero = np.zeros(dof)

    for k in range(steps):
        qk, vk, h = q[k], v[k], hs[k]
        if computed_torque:
            a_q = qdd_d[k] + kp * (q_d[k] - qk) + kd * (qd_d[k] - vk)
            commanded[k] = rnea(model, data, qk, vk, a_q)
            u = np.clip(commanded[k], neg_lim, lim)
            tau[k] = u
        else:
            u = zero
        hh = 0.5 * h
        a1 = aba(model, data, qk, vk, u)
        v2 = vk + hh * a1
        a2 = aba(model, data, qk + hh * vk, v2, u)
        v3 = vk + hh * a2
        a3 = aba(model, data, qk + hh * v2, v3, u)
        v4 = vk + h * a3
        a4 = aba(model, data, qk + h * v3, v4, u)
        q[k + 1] = qk + (h / 6.0) * (vk + 2.0 * (v2 + v3) + v4)
        v[k + 1] = vk + (h / 6.0) * (a1 + 2.0 * (a2 + a3) + a4)

    saturated = (np.abs(commanded) > lim).any(axis=1)
    error = q_d - q
    abs_err = np.abs(error)
    return TrackingReport(
        rms_error=float(np.sqrt(np.mean(error * error))),
        max_error=float(abs_err.max()),
        final_error=float(abs_err[-1].max()),
        saturated_fraction=float(saturated.mean()) if steps else 0.0,
        t=times, q=q, error=error, tau=tau)
