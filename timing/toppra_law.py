"""Time-optimal parameterization of a piecewise-linear path with TOPP-RA.

Each straight segment is parameterized rest to rest, so the trajectory
follows the planner's (verified) path exactly; blending corners is a later
refinement.
"""

from __future__ import annotations

import numpy as np
import toppra
import toppra.algorithm
import toppra.constraint

from timing.trajectory import Trajectory
from worlds.errors import TimingFailed

toppra.setup_logging("CRITICAL")


def toppra_trajectory(path: np.ndarray, velocity_limit: np.ndarray, acceleration_limit: np.ndarray,
                      dt: float) -> Trajectory:
    """Time-optimal rest-to-rest motion along each segment of `path`.

    path: (N, dof) rad waypoints; velocity_limit, acceleration_limit: (dof,) rad/s, rad/s^2
    (already scaled); dt: s, sampling period of the result.
    """
    segments = []
    for qa, qb in zip(path[:-1], path[1:]):
        if np.max(np.abs(qb - qa)) < 1e-12:
            continue
        segments.append(_segment(qa, qb, velocity_limit, acceleration_limit))
    if not segments:
        q = path[:1].copy()
        z = np.zeros_like(q)
        return Trajectory(t=np.zeros(1), q=q, qd=z, qdd=z.copy())
    ends = np.cumsum([s.duration for s in segments])
    starts = ends - [s.duration for s in segments]
    total = float(ends[-1])
    t = np.arange(0.0, total, dt)
    if total - t[-1] > 1e-9:
        t = np.append(t, total)
    else:
        t[-1] = total
    which = np.minimum(np.searchsorted(ends, t, side="right"), len(segments) - 1)
    dof = path.shape[1]
    q, qd, qdd = (np.empty((len(t), dof)) for _ in range(3))
    for k, seg in enumerate(segments):
        mask = which == k
        if not mask.any():
            continue
        local = np.clip(t[mask] - starts[k], 0.0, seg.duration)
        q[mask], qd[mask], qdd[mask] = seg(local), seg(local, 1), seg(local, 2)
    q[-1], qd[-1] = path[-1], 0.0
    return Trajectory(t=t, q=q, qd=qd, qdd=qdd)


def _segment(qa, qb, vlim, alim):
    line = toppra.SplineInterpolator([0.0, 1.0], np.vstack([qa, qb]), bc_type="natural")
    constraints = [
        toppra.constraint.JointVelocityConstraint(np.column_stack([-vlim, vlim])),
        toppra.constraint.JointAccelerationConstraint(np.column_stack([-alim, alim])),
    ]
    instance = toppra.algorithm.TOPPRA(constraints, line, gridpoints=np.linspace(0, 1, 101),
                                       parametrizer="ParametrizeConstAccel")
    traj = instance.compute_trajectory(0.0, 0.0)
    if traj is None:
        raise TimingFailed(f"TOPP-RA found no feasible parameterization of the segment "
                           f"{np.round(qa, 4).tolist()} -> {np.round(qb, 4).tolist()}")
    return traj
