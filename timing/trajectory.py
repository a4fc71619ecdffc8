"""The one trajectory type every time law produces."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from zenplan.errors import TimingFailed


@dataclass(frozen=True)
class Trajectory:
    """A joint trajectory sampled on a uniform grid, and the law it was sampled from.

    t: (N,) s, starting at 0, step `dt` (the last step may be shorter so the
    final sample lands exactly on `duration`).
    q: (N, dof) rad, qd: (N, dof) rad/s, qdd: (N, dof) rad/s^2.
    qddd: (N, dof) rad/s^3 ("quintic", "ruckig"), or None when the law's jerk is undefined
    (TOPP-RA's, the parabolic blends' and the cubic's accelerations jump, so their jerk is
    impulsive).
    path_deviation: rad, an upper bound on the joint-space inf-norm distance from the motion
    to the piecewise-linear path it was made from (analytic for "trapezoidal", measured at
    the samples otherwise); None when not known.
    waypoint_times: (K,) s, when the motion is at each distinct waypoint of the path (for
    "trapezoidal", at the middle of each corner blend, its closest pass); None if unknown.
    law: the continuous law, `law(t, order) -> (len(t), dof)` or None for an order it does
    not define; `traj(t, order)` evaluates it (None for trajectories built from samples only).
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    qddd: np.ndarray | None = None
    path_deviation: float | None = None
    waypoint_times: np.ndarray | None = None
    law: Callable[[np.ndarray, int], np.ndarray | None] | None = dataclasses.field(
        default=None, repr=False, compare=False)

    @property
    def duration(self) -> float:
        return float(self.t[-1])

    @property
    def dof(self) -> int:
        return self.q.shape[1]

    def __call__(self, t, order: int = 0) -> np.ndarray | None:
        """Derivative `order` (0 position ... 3 jerk) at times `t` (s): (len(t), dof).

        Times outside [0, duration] are clamped. None when the law leaves that order undefined.
        """
        return self.values(t, (order,))[0]

    def values(self, t, orders=(0, 1, 2, 3)) -> list[np.ndarray | None]:
        """[self(t, k) for k in orders], the law evaluated once for all of them."""
        if self.law is None:
            raise TimingFailed("this trajectory has only samples, no continuous law to evaluate",
                               field="trajectory")
        t = np.clip(np.atleast_1d(np.asarray(t, dtype=np.float64)), 0.0, self.duration)
        return law_values(self.law, t, orders)


def law_values(law, t: np.ndarray, orders) -> list[np.ndarray | None]:
    """[law(t, k) for k in orders]: in one pass over the times where the law (a segment, a
    timeline) has `values(t, orders)`, which finds each time's place once for all orders."""
    many = getattr(law, "values", None)
    if many is not None:
        return many(t, orders)
    return [law(t, k) for k in orders]
