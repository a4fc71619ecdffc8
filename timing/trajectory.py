"""The one trajectory type every time law produces."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Trajectory:
    """A joint trajectory sampled on a uniform grid.

    t: (N,) s, starting at 0, step `dt` (the last step may be shorter so the
    final sample lands exactly on `duration`).
    q: (N, dof) rad, qd: (N, dof) rad/s, qdd: (N, dof) rad/s^2.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray

    @property
    def duration(self) -> float:
        return float(self.t[-1])

    @property
    def dof(self) -> int:
        return self.q.shape[1]
