"""How far a motion strays from the planner's piecewise-linear path (joint-space inf-norm)."""

from __future__ import annotations

import numpy as np

_TERNARY_STEPS = 90  # (2/3)^90 ~ 1e-16 of the segment parameter


def segment_distance(q: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(M,) rad: min over s in [0, 1] of ||q_m - (a + s (b - a))||_inf.

    q: (M, dof) rad; a, b: (dof,) rad. The distance is a convex function of s (a maximum of
    absolute values of affine functions), minimized by a vectorized ternary search.
    """
    r = np.asarray(q, dtype=np.float64) - a
    d = np.asarray(b, dtype=np.float64) - a
    lo = np.zeros(len(r))
    hi = np.ones(len(r))

    def f(s):
        return np.max(np.abs(r - s[:, None] * d), axis=1)

    for _ in range(_TERNARY_STEPS):
        m1 = lo + (hi - lo) / 3.0
        m2 = hi - (hi - lo) / 3.0
        left = f(m1) <= f(m2)
        hi = np.where(left, m2, hi)
        lo = np.where(left, lo, m1)
    return f(0.5 * (lo + hi))


def deviation_from_segments(path: np.ndarray, q: np.ndarray, segment: np.ndarray) -> float:
    """rad: max over samples of the inf-norm distance of q[m] to path segment `segment[m]`.

    An upper bound on the distance to the whole polyline. path: (K, dof) rad waypoints;
    q: (M, dof) rad; segment: (M,) int, index k of the segment path[k] -> path[k + 1].
    """
    worst = 0.0
    for k in np.unique(segment):
        mask = segment == k
        worst = max(worst, float(segment_distance(q[mask], path[k], path[k + 1]).max()))
    return worst
