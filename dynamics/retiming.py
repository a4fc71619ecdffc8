"""Retiming a trajectory whose joint torques exceed the effort limits.

Two remedies, tried in order:
  1. TOPP-RA along the geometric path with the torque constraint
     |M qdd + c + g + Fv qd + Fs sgn(qd)| <= effort limit (timing.toppra_trajectory);
  2. a uniform slow-down t -> k t (qd / k, qdd / k^2), k > 1 the smallest that fits, found
     by bisection on the torque check.
Slowing down leaves tau -> g(q) + Fs sgn(qd) as k -> inf: when that alone exceeds a limit
somewhere on the motion no k helps, and neither can TOPP-RA (it keeps the path), so the
motion is TorqueInfeasible.
"""

from __future__ import annotations

import enum
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from zenplan.dynamics.friction import Friction, friction_arrays
from zenplan.dynamics.inverse import (
    FeasibilityReport,
    _check_model,
    _effort_limit,
    _trajectory,
    check_torque,
    inverse_dynamics,
)
from zenplan.errors import InvalidRequest, TimingFailed, TorqueInfeasible
from zenplan.timing.limits import as_path, positive_vector
from zenplan.timing.timeline import time_grid
from zenplan.timing.toppra_law import TorqueLimit, toppra_trajectory
from zenplan.timing.trajectory import Trajectory, law_values

CHECK_DT = 1e-3
"""s, grid on which retime checks torques of a trajectory with a law (1 kHz)."""

LIKELY_FEASIBLE = 0.98
"""A trajectory whose torques at its samples stay at or below this fraction of the effort
limits is offered to on_candidate as likely to pass the check grid too (on 150
MotionBenchMaker answers 50 such, every one passed; a wrong guess costs the caller time,
never correctness)."""

_K_RTOL = 1e-4            # relative width of the final bisection bracket on k
_VERIFY_RETRIES = 5       # bisections, each refined by the points where the last failed
_INF_EFFORT = 1e9         # N m, stands in for an unlimited joint in TOPP-RA's constraint


class RetimeMethod(str, enum.Enum):
    """Which remedy produced a torque-feasible trajectory."""

    UNCHANGED = "unchanged"          # the input was feasible already
    TOPPRA = "toppra"                # TOPP-RA with the torque constraint
    TIME_SCALING = "time_scaling"    # uniform slow-down by `Retimed.scale`


@dataclass(frozen=True, eq=False)
class Retimed:
    """A torque-feasible trajectory and how it was obtained.

    trajectory: the feasible trajectory (the input itself when UNCHANGED).
    method: RetimeMethod. scale: the slow-down factor k (1.0 unless TIME_SCALING).
    report: torque check of `trajectory` at its own samples (tau aligned with trajectory.t).
    verified: torque check of `trajectory` on the check grid (1 kHz when it has a law);
    torque_ok always holds for it.
    original: the check of the input, at its samples when they already exceed the limits,
    else on the check grid (None when a path was given).
    toppra_failure: why TOPP-RA did not produce the result (not tried, no feasible
    parameterization, ...), None when it did or was not needed.
    """

    trajectory: Trajectory
    method: RetimeMethod
    scale: float
    report: FeasibilityReport
    verified: FeasibilityReport
    original: FeasibilityReport | None = None
    toppra_failure: str | None = None

    def as_dict(self) -> dict:
        """JSON-ready summary: method, scale, duration (s), toppra_failure."""
        return {"method": self.method.value, "scale": float(self.scale),
                "duration": self.trajectory.duration, "toppra_failure": self.toppra_failure}


@dataclass(frozen=True)
class _ScaledLaw:
    """law run k times slower: q_k(t) = q(t / k), order-n derivative / k^n."""

    law: object
    k: float

    def __call__(self, t: np.ndarray, order: int) -> np.ndarray | None:
        return self.values(t, (order,))[0]

    def values(self, t: np.ndarray, orders) -> list[np.ndarray | None]:
        found = law_values(self.law, np.asarray(t, dtype=np.float64) / self.k, orders)
        return [None if out is None else out / self.k ** order
                for order, out in zip(orders, found)]


def resampled(traj: Trajectory, dt: float) -> Trajectory:
    """`traj` evaluated from its law every `dt` s (last sample at its duration); a
    trajectory without a law is returned as it is (only its samples are known)."""
    if traj.law is None:
        return traj
    t = time_grid(traj.duration, dt)
    q, qd, qdd, qddd = traj.values(t)
    return Trajectory(t=t, q=q, qd=qd, qdd=qdd, qddd=qddd,
                      path_deviation=traj.path_deviation, waypoint_times=traj.waypoint_times,
                      law=traj.law)


def slowed_down(traj: Trajectory, k: float, dt: float | None = None) -> Trajectory:
    """`traj` run k times slower (t -> k t): qd / k, qdd / k^2, qddd / k^3.

    With a law the result is sampled every `dt` s (default: traj's own sampling step) and
    carries the scaled law; without one, its samples are scaled (time step k times larger).
    """
    if not k >= 1.0:
        raise InvalidRequest(f"slow-down factor must be >= 1, got {k!r}", field="scale")
    waypoints = None if traj.waypoint_times is None else traj.waypoint_times * k
    if traj.law is None:
        return Trajectory(t=traj.t * k, q=traj.q, qd=traj.qd / k, qdd=traj.qdd / k ** 2,
                          qddd=None if traj.qddd is None else traj.qddd / k ** 3,
                          path_deviation=traj.path_deviation, waypoint_times=waypoints)
    if dt is None:
        dt = float(traj.t[1] - traj.t[0]) if traj.t.size > 1 else 0.01
    law = _ScaledLaw(traj.law, float(k))
    t = time_grid(traj.duration * k, dt)
    t_law = np.minimum(t, traj.duration * k)
    q, qd, qdd, qddd = law.values(t_law, (0, 1, 2, 3))
    return Trajectory(t=t, q=q, qd=qd, qdd=qdd, qddd=qddd, path_deviation=traj.path_deviation,
                      waypoint_times=waypoints, law=law)


def retime(path_or_traj, model: pin.Model, effort_limit, *, friction: Friction | None = None,
           path=None, velocity_limit=None, acceleration_limit=None, dt: float | None = None,
           max_slowdown: float = 10.0, check_dt: float = CHECK_DT,
           joint_names: tuple[str, ...] | None = None,
           on_candidate: Callable[[Trajectory, Trajectory], None] | None = None) -> Retimed:
    """A torque-feasible timing of a trajectory, or of a path, for `model`.

    path_or_traj: a Trajectory, or (N, dof) rad waypoints of a piecewise-linear path.
    model: pinocchio model (payload included); effort_limit: (dof,) N m, each > 0 (inf =
    unlimited); friction: Fv, Fs of the joints (included in every torque), None for none.
    path: (N, dof) rad waypoints the trajectory follows (lets TOPP-RA retime it along them);
    velocity_limit, acceleration_limit: (dof,) rad/s, rad/s^2 for TOPP-RA (the limits the
    time law applied); dt: s, sampling step of a new trajectory (default the input's, or
    0.01 s for a path); max_slowdown: largest k tried; check_dt: s, torque check grid;
    joint_names: (dof,) names for the messages (indices when None); on_candidate: called
    with a trajectory about to be checked on the check grid that will likely pass (it is
    then returned as it is): the input when its torques at its samples stay within
    LIKELY_FEASIBLE of the limits, TOPP-RA's torque-limited one (each round's), and with
    its samples on the check grid (`resampled(trajectory, check_dt)`, which the check
    goes on with); lets a caller begin work on it meanwhile (the pipeline's tracking
    simulation, which it stops when another follows, and which takes its reference from
    those samples rather than evaluating the law again).

    A trajectory with a law is checked at its law resampled every check_dt s (1 kHz), one
    without at its samples. A feasible input comes back UNCHANGED. Otherwise TOPP-RA with the
    torque constraint runs along `path` (needs path and both limits; viscous friction enters
    it conservatively, as Fv times the velocity limit taken off each effort limit), its
    segments judged on a coarse grid, and is verified on the check grid; the segments over
    the limits there are solved again with a fine check along each, until none is new
    (`_toppra`); failing that, a trajectory is slowed down by the smallest
    k in (1, max_slowdown] found by bisection (relative tolerance 1e-4) and re-verified: the
    torque-constrained TOPP-RA one when TOPP-RA solved but its torques exceed the limits
    between its grid points (k is then close to 1), else the input (for a path input:
    TOPP-RA's kinematic time-optimal one). A path input always comes back
    TOPPRA or TIME_SCALING. TOPP-RA's motion runs along the straight segments of `path`
    (the planner's, which a cubic or quintic trajectory leaves), at rest at every waypoint
    and at both ends; a slow-down keeps the geometric motion and divides the boundary
    velocities by k.

    Raises TorqueInfeasible when neither helps: g(q) + Fs sgn(qd) alone exceeds a limit
    (slowing down cannot help), or even k = max_slowdown does not fit. InvalidRequest on
    bad input (a path without velocity and acceleration limits).
    """
    dof = _check_model(model)
    lim = _effort_limit(effort_limit, dof)
    viscous, coulomb = friction_arrays(friction, dof)
    if not (isinstance(max_slowdown, (int, float)) and max_slowdown > 1.0):
        raise InvalidRequest(f"max_slowdown must be > 1, got {max_slowdown!r}",
                             field="max_slowdown")
    limits_given = velocity_limit is not None and acceleration_limit is not None
    if isinstance(path_or_traj, Trajectory):
        traj = path_or_traj
        _trajectory(traj, dof)
        if dt is None:
            dt = float(traj.t[1] - traj.t[0]) if traj.t.size > 1 else 0.01
    else:
        traj, path = None, path_or_traj
        dt = 0.01 if dt is None else dt
        if not limits_given:
            raise InvalidRequest("retiming a path needs velocity_limit and acceleration_limit",
                                 field="velocity_limit")
    if path is not None:
        path = as_path(path)
        if path.shape[1] != dof:
            raise InvalidRequest(f"path has {path.shape[1]} joints, the model {dof}",
                                 field="path")

    def name(j: int) -> str:
        return repr(joint_names[j]) if joint_names is not None else str(j)

    def check(candidate: Trajectory, offer: bool = False) -> FeasibilityReport:
        """The torques of candidate on the check grid; offer: it goes to on_candidate
        first, with its samples there."""
        samples = resampled(candidate, check_dt)
        if offer and on_candidate is not None:
            on_candidate(candidate, samples)
        return check_torque(model, lim, samples, friction=friction)

    def done(new: Trajectory, method: RetimeMethod, k: float, verified: FeasibilityReport,
             why: str | None) -> Retimed:
        at_samples = check_torque(model, lim, new, friction=friction)
        return Retimed(new, method, k, at_samples, verified, original, why)

    original = None
    if traj is not None:
        # a trajectory over the limits at its own samples needs retiming whatever the check
        # grid shows: the grid's check only when the samples pass
        at_samples = original = check_torque(model, lim, traj, friction=friction)
        if at_samples.torque_ok:
            original = check(traj, offer=np.max(at_samples.peak_torque_ratio) <= LIKELY_FEASIBLE)
            if original.torque_ok:
                return Retimed(traj, RetimeMethod.UNCHANGED, 1.0, at_samples, original,
                               original, None)

    failure = "not tried: no path with velocity and acceleration limits was given"
    if path is not None and limits_given:
        vlim = positive_vector("velocity_limit", velocity_limit, dof)
        alim = positive_vector("acceleration_limit", acceleration_limit, dof)
        result, failure = _toppra(path, vlim, alim, dt, model, lim, viscous, coulomb, check,
                                  name)
        if result is not None and result[1].torque_ok:
            return done(result[0], RetimeMethod.TOPPRA, 1.0, result[1], None)
        if result is not None:      # feasible at its grid points, slightly over between them
            traj = result[0]
        if traj is None:
            try:
                traj = toppra_trajectory(path, vlim, alim, dt)
            except TimingFailed as e:
                raise TorqueInfeasible(f"TOPP-RA with torques failed ({failure}) and so did "
                                       f"the kinematic one to slow down: {e.message}",
                                       field="torque") from None

    # The torque of the motion slowed down k times, at the point it passes at original
    # time t, is quadratic(t) / k^2 + linear(t) / k + static(t) (see _speed_terms): bisect
    # on that at the check grid's points, then verify on the slowed trajectory's own check
    # grid; points where verification fails join the grid and the bisection is repeated.
    times = resampled(traj, check_dt).t
    quadratic, linear, static = _speed_terms(model, traj, times, viscous, coulomb)
    excess = np.abs(static) > lim
    if excess.any():
        k_at = int(np.flatnonzero(excess.any(axis=1))[0])
        j = int(np.flatnonzero(excess[k_at])[0])
        raise TorqueInfeasible(
            f"joint {name(j)} needs |g(q) + Fs sgn(qd)| = {abs(static[k_at, j]):.4g} N m > its "
            f"effort limit {lim[j]:g} N m at t = {times[k_at]:.3f} s even at vanishing speed: "
            f"slowing down cannot help, and TOPP-RA keeps the path ({failure})", field="torque")

    def fits(k: float) -> bool:
        tau = quadratic / k ** 2 + linear / k + static
        return bool((np.abs(tau) <= lim).all())

    for _ in range(_VERIFY_RETRIES):
        k = _smallest_scale(fits, max_slowdown)
        if k is None:
            raise TorqueInfeasible(f"even slowed down {max_slowdown:g} times the torques exceed "
                                   f"the effort limits (TOPP-RA: {failure})", field="torque")
        slow = slowed_down(traj, k, dt)
        report = check(slow)
        if report.torque_ok:
            return done(slow, RetimeMethod.TIME_SCALING, k, report, failure)
        more = resampled(slow, check_dt).t / k
        terms = _speed_terms(model, traj, more, viscous, coulomb)
        quadratic, linear, static = (np.vstack([a, b]) for a, b in
                                     zip((quadratic, linear, static), terms))
    raise TorqueInfeasible(f"slowed down {k:.4g} times the torques still exceed the effort "
                           f"limits on the check grid (TOPP-RA: {failure})", field="torque")


def _toppra(path, vlim, alim, dt, model, lim, viscous, coulomb, check, name):
    """((trajectory, report on the check grid), why it does not fit or None) from TOPP-RA
    with torques, or (None, why it failed); each round's trajectory is offered to the
    caller's on_candidate by its check."""
    bound = np.where(np.isfinite(lim), lim, _INF_EFFORT) - viscous * vlim
    if not (bound > 0.0).all():
        j = int(np.flatnonzero(~(bound > 0.0))[0])
        return None, (f"viscous friction at the velocity limit takes joint {name(j)}'s whole "
                      "effort limit")
    limit = TorqueLimit(model=model, effort_limit=bound,
                        friction=coulomb if coulomb.any() else None)
    # every segment judged on the coarse grid first, the whole trajectory then checked on
    # the check grid; the segments over the limits there are solved again with the fine
    # check (their neighbours' samples move with them), until no new segment is over
    solved, fine = {}, frozenset()
    while True:
        try:
            traj = toppra_trajectory(path, vlim, alim, dt, torque=limit, fine=fine,
                                     solved=solved)
        except TimingFailed as e:
            return None, e.message
        report = check(traj, offer=True)
        if report.torque_ok:
            return (traj, report), None
        over = fine | _segments_over(traj, report, lim)
        if over == fine:
            break
        fine = over
    t, j = report.first_violation
    return (traj, report), (f"its trajectory exceeds joint {name(j)}'s limit at t = "
                            f"{t:.3f} s on the check grid")


def _segments_over(traj: Trajectory, report: FeasibilityReport, lim) -> frozenset[int]:
    """The segments of a TOPP-RA trajectory (between its waypoint_times) where the torques
    of `report` (on its samples' times) exceed lim; both segments at a waypoint's time."""
    times = report.samples.t[(np.abs(report.tau) > lim).any(axis=1)]
    ends = traj.waypoint_times
    last = len(ends) - 2
    after = np.clip(np.searchsorted(ends, times, side="right") - 1, 0, last)
    before = np.clip(np.searchsorted(ends, times, side="left") - 1, 0, last)
    return frozenset(int(k) for k in np.concatenate([after, before]))


def _speed_terms(model, traj: Trajectory, times: np.ndarray, viscous, coulomb):
    """(quadratic, linear, static), each (len(times), dof) N m, at original times `times`
    (the law's; a trajectory without one: its samples, `times` being traj.t * scale).

    The torque of the motion slowed down k times, where it passes q(t), is
    quadratic / k^2 + linear / k + static, with quadratic = M(q) qdd + c(q, qd) (c is
    quadratic in qd), linear = Fv qd, static = g(q) + Fs sgn(qd) (the sign does not change).
    """
    if traj.law is None:
        q, qd, qdd = traj.q, traj.qd, traj.qdd
    else:
        q, qd, qdd = traj.values(times, (0, 1, 2))
    rest = np.zeros_like(q)
    rigid = inverse_dynamics(model, q, qd, qdd)
    gravity = inverse_dynamics(model, q, rest, rest)
    return rigid - gravity, viscous * qd, gravity + coulomb * np.sign(qd)


def _smallest_scale(fits, max_slowdown: float) -> float | None:
    """Smallest k in (1, max_slowdown] with fits(k), by bracketing (doubling) then bisection;
    the feasible end of the final bracket. None when fits(max_slowdown) is False."""
    lo, hi = 1.0, min(2.0, max_slowdown)
    while not fits(hi):
        if hi >= max_slowdown:
            return None
        lo, hi = hi, min(2.0 * hi, max_slowdown)
    while hi - lo > _K_RTOL * lo:
        mid = 0.5 * (lo + hi)
        if fits(mid):
            hi = mid
        else:
            lo = mid
    return hi
