"""Inverse dynamics along a trajectory and the torque feasibility check.

tau = M(q) qdd + C(q, qd) qd + g(q) + Fv qd + Fs sgn(qd)   (notes 000, "Inverse Dynamic
Equations in Closed Form" with the friction torques; no tip wrench), the rigid-body part
evaluated by the recursive Newton-Euler algorithm at every sample, all samples in one numba
call (`dynamics.kernels.rnea_batch`; pinocchio's rnea sample by sample for a model
`dynamics.kernels.pack` cannot pack). A payload enters through the model
(`dynamics.models.with_point_mass`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from zenplan.dynamics import kernels
from zenplan.dynamics.friction import Friction, friction_arrays
from zenplan.errors import InvalidRequest
from zenplan.timing.trajectory import Trajectory


def _check_model(model: pin.Model) -> int:
    """dof of `model`; the (N, dof) layout needs nq == nv (no continuous/free joints)."""
    if model.nq != model.nv:
        raise InvalidRequest(
            f"model {model.name!r} has nq={model.nq} != nv={model.nv}; the dynamics stage "
            "supports only revolute and prismatic joints (nq == nv)", field="model")
    return model.nv


def _samples(name: str, a, dof: int, n: int | None = None) -> np.ndarray:
    """`a` as a C-contiguous (N, dof) float64 array of finite values, else InvalidRequest."""
    arr = np.ascontiguousarray(a, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != dof or (n is not None and arr.shape[0] != n):
        rows = "N" if n is None else str(n)
        raise InvalidRequest(f"{name} must have shape ({rows}, {dof}), got {arr.shape}",
                             field=name)
    if not np.isfinite(arr).all():
        raise InvalidRequest(f"{name} contains non-finite values", field=name)
    return arr


def _effort_limit(effort_limit, dof: int) -> np.ndarray:
    """(dof,) N m, every entry > 0 (inf means unlimited), else InvalidRequest naming the joint."""
    lim = np.asarray(effort_limit, dtype=np.float64)
    if lim.shape != (dof,):
        raise InvalidRequest(f"effort_limit must have shape ({dof},), got {lim.shape}",
                             field="effort_limit")
    bad = np.flatnonzero(~(lim > 0.0))
    if bad.size:
        j = int(bad[0])
        raise InvalidRequest(f"effort_limit[{j}] must be > 0 N m, got {lim[j]!r}",
                             field="effort_limit")
    return lim


def _trajectory(traj: Trajectory, dof: int) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                     np.ndarray]:
    """Validated (t (N,), q, qd, qdd (N, dof)) arrays of `traj`."""
    t = np.ascontiguousarray(traj.t, dtype=np.float64)
    if t.ndim != 1 or t.size == 0 or not np.isfinite(t).all():
        raise InvalidRequest(f"trajectory.t must be a non-empty finite (N,) array, got shape "
                             f"{t.shape}", field="trajectory.t")
    if t.size > 1 and not (np.diff(t) > 0).all():
        raise InvalidRequest("trajectory.t must be strictly increasing", field="trajectory.t")
    n = t.size
    q = _samples("trajectory.q", traj.q, dof, n)
    qd = _samples("trajectory.qd", traj.qd, dof, n)
    qdd = _samples("trajectory.qdd", traj.qdd, dof, n)
    return t, q, qd, qdd


def inverse_dynamics(model: pin.Model, q, qd, qdd, *,
                     friction: Friction | None = None) -> np.ndarray:
    """Joint torques tau = M(q) qdd + c(q, qd) + g(q) + Fv qd + Fs sgn(qd) at every sample.

    q: (N, dof) rad, qd: (N, dof) rad/s, qdd: (N, dof) rad/s^2 (dof = model.nv,
    revolute/prismatic joints only). friction: per-joint viscous Fv (N m s/rad) and Coulomb
    Fs (N m) coefficients, None for none (notes 000, friction torques). Returns tau:
    (N, dof) N m (N for prismatic). The rigid-body part is RNEA over the whole trajectory
    in one numba call (`kernels.rnea_batch`; pinocchio's rnea with its own
    `model.createData()` for a model `kernels.pack` cannot pack); gravity is
    `model.gravity`. `model` is not touched.
    """
    dof = _check_model(model)
    q = _samples("q", q, dof)
    n = q.shape[0]
    qd = _samples("qd", qd, dof, n)
    qdd = _samples("qdd", qdd, dof, n)
    viscous, coulomb = friction_arrays(friction, dof)
    arrays = kernels.pack(model)
    if arrays is not None:
        tau = kernels.rnea_batch(arrays, q, qd, qdd)
    else:
        data = model.createData()
        tau = np.empty((n, dof))
        for i in range(n):
            tau[i] = pin.rnea(model, data, q[i], qd[i], qdd[i])
    if friction is not None:
        tau += viscous * qd + coulomb * np.sign(qd)
    return tau


@dataclass(frozen=True, eq=False)
class FeasibilityReport:
    """Torques along a trajectory against the effort limits.

    tau: (N, dof) N m, inverse dynamics at the trajectory samples.
    peak_torque_ratio: (dof,) max_k |tau[k, j]| / effort_limit[j] (dimensionless).
    torque_ok: every |tau[k, j]| <= effort_limit[j] (peak_torque_ratio <= 1).
    first_violation: (time s, joint index) of the earliest sample where some joint
    exceeds its limit (the lowest joint index if several do at that sample), or None.
    margin: (dof,) 1 - peak_torque_ratio, the fraction of each joint's effort limit left
    unused at its peak (1 for an unlimited joint; negative by how much it is exceeded).
    samples: the trajectory whose samples tau is of (check_torque's input), or None: lets
    the verification reuse torques computed on exactly its own samples.
    """

    tau: np.ndarray
    peak_torque_ratio: np.ndarray
    torque_ok: bool
    first_violation: tuple[float, int] | None
    samples: Trajectory | None = None

    @property
    def margin(self) -> np.ndarray:
        return 1.0 - self.peak_torque_ratio

    def as_dict(self, joint_names: tuple[str, ...] | None = None) -> dict:
        """JSON-ready summary: torque_ok, peak_torque_ratio (list), first_violation, margin.

        first_violation is {"time": s, "joint": name} (the joint's index when
        `joint_names` is not given) or None; margin is the (dof,) list of `margin`.
        """
        fv = None
        if self.first_violation is not None:
            t, j = self.first_violation
            fv = {"time": float(t), "joint": joint_names[j] if joint_names is not None else int(j)}
        return {"torque_ok": bool(self.torque_ok),
                "peak_torque_ratio": [float(r) for r in self.peak_torque_ratio],
                "first_violation": fv,
                "margin": [float(m) for m in self.margin]}


def torque_report(t: np.ndarray, tau: np.ndarray, lim: np.ndarray,
                  samples: Trajectory | None = None) -> FeasibilityReport:
    """FeasibilityReport of torques tau (N, dof) N m at times t (N,) s against lim (dof,);
    samples: the trajectory they are of, if known."""
    abs_tau = np.abs(tau)
    ratio = abs_tau.max(axis=0) / lim
    over = abs_tau > lim
    first = None
    if over.any():
        k = int(np.flatnonzero(over.any(axis=1))[0])
        j = int(np.flatnonzero(over[k])[0])
        first = (float(t[k]), j)
    return FeasibilityReport(tau=tau, peak_torque_ratio=ratio, torque_ok=first is None,
                             first_violation=first, samples=samples)


def check_torque(model: pin.Model, effort_limit, traj: Trajectory, *,
                 friction: Friction | None = None) -> FeasibilityReport:
    """Inverse dynamics of `traj` (friction included) checked against `effort_limit`.

    effort_limit: (dof,) N m, each > 0 (inf = unlimited), e.g. `Robot.effort_limit`.
    traj: samples (N, dof) in rad, rad/s, rad/s^2. The check is at the samples only;
    a violation between samples of a coarse trajectory is not seen (`dynamics.resampled`
    gives a finer grid of a trajectory with a law). friction: see `inverse_dynamics`.
    Raises InvalidRequest on shape mismatch or non-finite input; a violation is
    reported (torque_ok False), not raised: the caller decides.
    """
    dof = _check_model(model)
    lim = _effort_limit(effort_limit, dof)
    t, q, qd, qdd = _trajectory(traj, dof)
    return torque_report(t, inverse_dynamics(model, q, qd, qdd, friction=friction), lim,
                         samples=traj)
