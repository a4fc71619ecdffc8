"""TOPP-RA's reachability analysis of one straight segment with torque limits, in numba.

toppra's TOPPRA algorithm (time-optimal; Pham and Pham 2018) solves two linear programs a
grid point for the controllable sets K_i of x = s'^2, then one more a grid point in its
greedy forward pass, each through a Python call into its seidel solver: about 3 ms for the
71 grid points of a Panda segment, most of the torque-limited time law's time. Here the
same algorithm runs in one kernel call, on the same stage constraints (those toppra builds
from `timing.toppra_constraints`: StraightLimits collocated, StraightTorque interpolated),
with toppra's own numerical safeguards (its forward pass's x_{i+1} shrink, its retries at
a slightly lower x_i, the SMALL tolerance on the start's controllability).

Each stage's program has two variables, u = s'' and x, and constraints p u + r x <= t, so
it is solved exactly by eliminating u (Fourier-Motzkin): the x for which some u is feasible
is the interval where every lower bound on u stays below every upper bound, one linear
inequality in x per (lower, upper) pair; with x fixed (the forward pass), u's largest value
is the least upper bound. Solutions lie on the constraints, where toppra's seidel solver
stops about 1e-8 inside them: the torque bound is taken MARGIN (relative) inside to match.
"""

from __future__ import annotations

import math

import numpy as np

from zenplan.jit import njit

MARGIN = 1e-8
"""Relative margin kept inside the torque bound, as toppra's seidel solver keeps its
solutions about 1e-8 inside its constraints."""
# toppra's constants (toppra/constants.py): the forward pass's shrink of x_{i+1} (TINY,
# and the factor 0.9999), its retries at a lower x_i, the start's controllability tolerance
TINY = 1e-8
SMALL = 1e-5
MAX_TRIES = 10
# a stage program whose x interval is empty by less than this (relative to its width's
# scale) is taken as the single point where its bounds meet (rounding, not infeasibility)
_DEGENERATE = 1e-9

OK, UNCONTROLLABLE, START_UNCONTROLLABLE, FORWARD_FAILED = 0, 1, 2, 3
"""Codes of `path_speeds`: solved; a controllable set is empty; the start speed is outside
K_0; the forward pass found no feasible u after MAX_TRIES reductions of x_i."""


@njit(cache=True)
def path_speeds(a, b, c, bound, umax, xmax, gridpoints, sd_start, sd_end):
    """(sd (N+1,), code): TOPP-RA's path speeds s' at the grid points, as toppra's TOPPRA
    computes them, or a code of failure (sd then holds NaN).

    a, b, c (N+1, dof): the torque tau = a u + b x + c at each grid point (StraightTorque's
    coefficients, friction in c); bound (dof,) > 0: |tau| <= bound, interpolated as toppra's
    Interpolation discretization does (stage i also bounds the torque at grid point i + 1
    reached with x + 2 delta_i u); umax, xmax: |u| <= umax, 0 <= x <= xmax at each grid
    point (StraightLimits). gridpoints (N+1,) in [0, 1]; sd_start, sd_end >= 0. Stage i's
    rows are built once, in the backward pass, and its forward step takes them again (both
    passes bound x_{i+1} by the same K_{i+1}).
    """
    n = gridpoints.size - 1
    sd = np.full(n + 1, np.nan)
    m = 4 * a.shape[1] + 6
    p, r, t = np.empty((n, m)), np.empty((n, m)), np.empty((n, m))
    K = np.empty((n + 1, 2))
    x_end = sd_end * sd_end
    K[n, 0], K[n, 1] = x_end, x_end
    for i in range(n - 1, -1, -1):
        _stage_rows(a, b, c, bound, umax, xmax, gridpoints, i, K[i + 1, 0], K[i + 1, 1],
                    p[i], r[i], t[i])
        lo, hi = _x_interval(p[i], r[i], t[i])
        if not lo <= hi:
            return sd, UNCONTROLLABLE
        K[i, 0], K[i, 1] = max(lo, 0.0), hi
    x = sd_start * sd_start
    if x + SMALL < K[0, 0] or K[0, 1] + SMALL < x:
        return sd, START_UNCONTROLLABLE
    xs = np.empty(n + 1)
    xs[0] = x
    i, tries = 0, 0
    while i < n:
        u = _largest_u(p[i], r[i], t[i], xs[i])
        if math.isnan(u):
            if tries == MAX_TRIES:
                return sd, FORWARD_FAILED
            xs[i] = max(xs[i] - TINY, 0.999 * xs[i])
            tries += 1
            continue
        tries = 0
        x_next = xs[i] + 2.0 * (gridpoints[i + 1] - gridpoints[i]) * u
        x_next = max(x_next - TINY, 0.9999 * x_next)
        xs[i + 1] = min(K[i + 1, 1], max(K[i + 1, 0], x_next))
        i += 1
    for k in range(n + 1):
        sd[k] = math.sqrt(max(xs[k], 0.0))
    return sd, OK


@njit(cache=True)
def _stage_rows(a, b, c, bound, umax, xmax, gridpoints, i, next_lo, next_hi, p, r, t):
    """Stage i's constraints as rows p u + r x <= t, written into p, r, t (4 dof + 6,)."""
    delta = gridpoints[i + 1] - gridpoints[i]
    k = 0
    for j in range(a.shape[1]):
        limit = bound[j] * (1.0 - MARGIN)
        # tau at grid point i, and at i + 1 with x_{i+1} = x + 2 delta u
        for pu, rx, cc in ((a[i, j], b[i, j], c[i, j]),
                           (a[i + 1, j] + 2.0 * delta * b[i + 1, j], b[i + 1, j], c[i + 1, j])):
            p[k], r[k], t[k] = pu, rx, limit - cc
            p[k + 1], r[k + 1], t[k + 1] = -pu, -rx, limit + cc
            k += 2
    p[k], r[k], t[k] = 1.0, 0.0, umax
    p[k + 1], r[k + 1], t[k + 1] = -1.0, 0.0, umax
    p[k + 2], r[k + 2], t[k + 2] = 0.0, 1.0, xmax
    p[k + 3], r[k + 3], t[k + 3] = 0.0, -1.0, 0.0
    # x_{i+1} = x + 2 delta u within K_{i+1}
    p[k + 4], r[k + 4], t[k + 4] = 2.0 * delta, 1.0, next_hi
    p[k + 5], r[k + 5], t[k + 5] = -2.0 * delta, -1.0, -next_lo


@njit(cache=True)
def _x_interval(p, r, t):
    """(lo, hi): the x for which some u satisfies rows p u + r x <= t; lo > hi (or NaN)
    when there is none. u eliminated: a lower bound u >= (t_j - r_j x) / p_j (p_j < 0) and
    an upper one u <= (t_k - r_k x) / p_k (p_k > 0) are compatible where
    e + f x >= 0, e = t_j p_k - t_k p_j, f = r_k p_j - r_j p_k."""
    lo, hi = -np.inf, np.inf
    rows = p.size
    for j in range(rows):
        if p[j] == 0.0:
            if r[j] > 0.0:
                hi = min(hi, t[j] / r[j])
            elif r[j] < 0.0:
                lo = max(lo, t[j] / r[j])
            elif t[j] < 0.0:
                return np.inf, -np.inf
            continue
        if p[j] > 0.0:
            continue
        for k in range(rows):
            if p[k] <= 0.0:
                continue
            e = t[j] * p[k] - t[k] * p[j]
            f = r[k] * p[j] - r[j] * p[k]
            if f > 0.0:
                lo = max(lo, -e / f)
            elif f < 0.0:
                hi = min(hi, -e / f)
            elif e < 0.0:
                return np.inf, -np.inf
    if lo > hi and lo - hi <= _DEGENERATE * max(1.0, abs(hi)):
        lo = hi
    return lo, hi


@njit(cache=True)
def _largest_u(p, r, t, x):
    """The largest u with p u + r x <= t for every row at this x, NaN when none is."""
    lo, hi = -np.inf, np.inf
    for k in range(p.size):
        rest = t[k] - r[k] * x
        if p[k] > 0.0:
            hi = min(hi, rest / p[k])
        elif p[k] < 0.0:
            lo = max(lo, rest / p[k])
        elif rest < -_DEGENERATE * max(1.0, abs(t[k])):
            return np.nan
    if lo > hi + _DEGENERATE * max(1.0, abs(hi)):
        return np.nan
    return hi
