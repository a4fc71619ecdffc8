"""TOPP-RA constraints of one straight segment q(s) = qa + s d, s in [0, 1], computed for all
grid points at once.

On a straight segment q' = d and q'' = 0, so joint velocity and acceleration limits are
bounds on the path velocity and acceleration alone (x = s'^2 <= min_j (v_j / |d_j|)^2,
|u| = |s''| <= min_j a_j / |d_j|), and the torque tau = M(q) d u + c(q, d) x + g(q)
(+ Fs sgn(d)) has its coefficients from three inverse-dynamics batches instead of three
calls per grid point. The constraints are what toppra's JointVelocityConstraint,
JointAccelerationConstraint and JointTorqueConstraint give on such a segment (a test checks
the solutions agree); building them formats no strings and calls no Python per grid point.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from zenplan.timing.toppra_import import toppra

DiscretizationType = toppra.constraint.DiscretizationType
LinearConstraint = toppra.constraint.LinearConstraint
canlinear_colloc_to_interpolate = toppra.constraint.linear_constraint.canlinear_colloc_to_interpolate
AbstractGeometricPath = toppra.interpolator.AbstractGeometricPath


class StraightLine(AbstractGeometricPath):
    """The geometric path qa + s d, s in [0, 1] (toppra's interface, without a spline)."""

    def __init__(self, qa: np.ndarray, qb: np.ndarray):
        self.qa = np.asarray(qa, dtype=np.float64)
        self.d = np.asarray(qb, dtype=np.float64) - self.qa

    def __call__(self, path_positions, order=0):
        s = np.atleast_1d(np.asarray(path_positions, dtype=np.float64))
        if order == 0:
            out = self.qa + s[:, None] * self.d
        elif order == 1:
            out = np.broadcast_to(self.d, (len(s), len(self.d))).copy()
        else:
            out = np.zeros((len(s), len(self.d)))
        return out if np.ndim(path_positions) else out[0]

    @property
    def dof(self) -> int:
        return len(self.d)

    @property
    def path_interval(self) -> np.ndarray:
        return np.array([0.0, 1.0])


class StraightLimits(LinearConstraint):
    """Joint velocity limits v and acceleration limits a ((dof,), in the solver's time unit)
    on a straight segment of direction d, as bounds on x = s'^2 and u = s''."""

    def __init__(self, d: np.ndarray, v: np.ndarray, a: np.ndarray):
        super().__init__()
        moving = np.abs(d) > 0
        self.dof = len(d)
        self.xmax = float(np.min(v[moving] / np.abs(d[moving])) ** 2)
        self.umax = float(np.min(a[moving] / np.abs(d[moving])))

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        n = len(gridpoints)
        return (None, None, None, None, None, np.tile([-self.umax, self.umax], (n, 1)),
                np.tile([0.0, self.xmax], (n, 1)))


class StraightTorque(LinearConstraint):
    """|tau| <= bound on a straight segment qa + s d, in the solver's time unit tau_s:
    inverse_dynamics(q, qd, qdd) (N, dof) rows -> N m is evaluated at qd = d s' / tau_s and
    qdd = d s'' / tau_s^2, so a = (M d) / tau_s^2, b = c(q, d) / tau_s^2, c = g(q) + Fs sgn(d)
    (notes 000, the torque of a motion along a path). Interpolation discretization, as the
    joint torque constraint zenplan used before."""

    def __init__(self, qa: np.ndarray, d: np.ndarray, time_unit: float,
                 inverse_dynamics: Callable, bound: np.ndarray, coulomb: np.ndarray):
        super().__init__()
        self.dof = len(d)
        self._qa, self._d, self._unit = qa, d, time_unit
        self._inverse_dynamics = inverse_dynamics
        self._bound, self._coulomb = np.asarray(bound, dtype=np.float64), coulomb
        self.set_discretization_type(DiscretizationType.Interpolation)
        self.identical = True

    @property
    def bound(self) -> np.ndarray:
        """(dof,) N m: |tau| <= bound."""
        return self._bound

    def coefficients(self, gridpoints) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(a, b, c), each (N+1, dof): tau = a u + b x + c at each grid point (u = s'', x =
        s'^2 in the solver's time unit)."""
        s = np.asarray(gridpoints, dtype=np.float64)
        q = self._qa + s[:, None] * self._d
        zero = np.zeros_like(q)
        along = np.broadcast_to(self._d, q.shape) / self._unit
        g = self._inverse_dynamics(q, zero, zero)
        a = (self._inverse_dynamics(q, zero, along / self._unit) - g)
        b = (self._inverse_dynamics(q, along, zero) - g)
        return a, b, g + self._coulomb * np.sign(self._d)

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        s = np.asarray(gridpoints, dtype=np.float64)
        a, b, c = self.coefficients(s)
        dof = self.dof
        F = np.vstack([np.eye(dof), -np.eye(dof)])
        h = np.concatenate([self._bound, self._bound])
        return canlinear_colloc_to_interpolate(a, b, c, F, h, None, None, s, identical=True)
