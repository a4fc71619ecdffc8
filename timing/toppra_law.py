"""Time-optimal parameterization of a piecewise-linear path with TOPP-RA.

Each straight segment is parameterized rest to rest (the first may start, the last may end,
moving along its own direction), so the trajectory follows the planner's (verified) path
exactly. Constraints: joint velocity and acceleration limits, and optionally joint torques
through inverse dynamics, tau = rnea(q, qd, qdd) (+ dry friction), against effort limits.

On a straight segment q(s) = qa + s (qb - qa), so qd = (qb - qa) s' and qdd = (qb - qa) s'':
with TOPP-RA's constant-acceleration parameterization s'' is piecewise constant and s'
monotone between grid points, hence velocity and acceleration limits hold at every instant,
not only at the grid points. Torques vary between grid points, so each segment's torques
are checked at a fine time step and the segment is recomputed with tightened effort limits
until they hold there. A segment whose kinematic time-optimal motion meets the effort
limits at that step keeps it (optimal under fewer constraints and within the rest, it is
optimal under all): about half the segments of the Panda's torque-retimed answers.
Under velocity and acceleration limits alone TOPP-RA's problem on a straight segment is
two boxes, whose reachability analysis has a closed form (`_reachable_speeds`): those
segments are solved without the solver's two LPs a grid point. With the torque constraint,
TOPP-RA's algorithm runs in one numba kernel (timing/reachability.py) on the stage
constraints toppra would be given; toppra's solver serves while the kernels compile and
wherever the kernel finds no parameterization.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from zenplan import compiling
from zenplan.errors import InvalidRequest, TimingFailed
from zenplan.timing import reachability
from zenplan.timing.limits import as_path, boundary_velocity, distinct_waypoints, positive_vector
from zenplan.timing.timeline import ScaledSegment, Timeline, sample, stationary
from zenplan.timing.toppra_constraints import StraightLimits, StraightLine, StraightTorque
from zenplan.timing.toppra_import import toppra
from zenplan.timing.trajectory import Trajectory, law_values

toppra.setup_logging("CRITICAL")

# grid points per segment: with velocity and acceleration limits only, the constant path
# acceleration between grid points meets the limits at every instant and the duration is
# within ~1e-5 of the finer grid's; torques vary between grid points, so a torque-limited
# segment gets a finer grid (fewer retries with tightened limits). 71 points: on 60 Panda
# MBM answers (and again with 2.5 kg in the hand) as many solves and the same remedies as
# with 101, durations 3e-4 longer, the retime in 0.8x the time; 51 needed a slow-down once
_GRIDPOINTS = 51
_TORQUE_GRIDPOINTS = 71
_TORQUE_CHECK_DT = 1e-3   # s, step of the torque check along each segment
_TORQUE_COARSE_DT = 1e-2  # s, step of the first look at a kinematic segment's torques
_TORQUE_RETRIES = 8


@dataclass(frozen=True)
class TorqueLimit:
    """Joint torque constraint: |rnea(model, q, qd, qdd) + friction sign(qd)| <= effort_limit.

    model: pinocchio model with nq == nv == dof (fixed; each call makes its own Data);
    effort_limit: (dof,) N m; friction: (dof,) N m dry-friction torques, None for none.
    """

    model: pin.Model
    effort_limit: np.ndarray
    friction: np.ndarray | None = None

    @classmethod
    def of(cls, torque) -> TorqueLimit:
        """A TorqueLimit from itself or a (model, effort_limit[, friction]) tuple."""
        if isinstance(torque, TorqueLimit):
            return torque
        if not isinstance(torque, tuple) or len(torque) not in (2, 3):
            raise InvalidRequest("torque must be (model, effort_limit) or (model, effort_limit, "
                                 "friction)", field="torque")
        model, effort = torque[0], torque[1]
        friction = torque[2] if len(torque) == 3 else None
        dof = model.nv
        if model.nq != dof:
            raise InvalidRequest(f"torque model has nq={model.nq} != nv={dof}", field="torque")
        effort = positive_vector("effort_limit", effort, dof)
        if friction is not None:
            friction = np.asarray(friction, dtype=np.float64)
            if friction.shape != (dof,) or not np.all(np.isfinite(friction) & (friction >= 0)):
                raise InvalidRequest(f"friction must be ({dof},) finite values >= 0",
                                     field="torque")
        return cls(model=model, effort_limit=effort, friction=friction)


@dataclass(frozen=True)
class StraightSegment:
    """TOPP-RA's solution on the straight segment q(s) = qa + s d, s in [0, 1], evaluated in
    its local time tau (s) for all times at once.

    Between grid points ss[i] and ss[i + 1] the path acceleration is constant (TOPP-RA's
    ParametrizeConstAccel): s'' = u_i = (sd_{i+1}^2 - sd_i^2) / (2 (ss_{i+1} - ss_i)), reached
    at ts_{i+1} = ts_i + 2 (ss_{i+1} - ss_i) / (sd_i + sd_{i+1}); then qd = d s', qdd = d s''.
    qa, d: (dof,) rad; ss, sd: (K,) grid points and path speeds (1/s) from the solver.
    """

    qa: np.ndarray
    d: np.ndarray
    ss: np.ndarray
    sd: np.ndarray
    ts: np.ndarray
    us: np.ndarray

    @classmethod
    def of(cls, qa: np.ndarray, qb: np.ndarray, ss: np.ndarray, sd: np.ndarray) -> StraightSegment:
        ds = np.diff(ss)
        us = 0.5 * np.diff(sd * sd) / ds
        ts = np.concatenate([[0.0], np.cumsum(2.0 * ds / (sd[:-1] + sd[1:]))])
        return cls(qa=np.asarray(qa, dtype=np.float64), d=np.asarray(qb - qa, dtype=np.float64),
                   ss=ss, sd=sd, ts=ts, us=us)

    @property
    def duration(self) -> float:
        return float(self.ts[-1])

    def __call__(self, tau: np.ndarray, order: int) -> np.ndarray | None:
        return self.values(tau, (order,))[0]

    def values(self, tau: np.ndarray, orders) -> list[np.ndarray | None]:
        """[self(tau, k) for k in orders], each time's grid interval found once."""
        tau = np.asarray(tau, dtype=np.float64)
        i = np.clip(np.searchsorted(self.ts, tau, side="right") - 1, 0, len(self.us) - 1)
        h = tau - self.ts[i]
        u = self.us[i]
        out = []
        for order in orders:
            if order == 0:
                s = self.ss[i] + h * (self.sd[i] + 0.5 * h * u)
                out.append(self.qa + s[:, None] * self.d)
            elif order == 1:
                out.append((self.sd[i] + h * u)[:, None] * self.d)
            elif order == 2:
                out.append(u[:, None] * self.d)
            else:
                out.append(None)
        return out


def toppra_trajectory(path: np.ndarray, velocity_limit: np.ndarray, acceleration_limit: np.ndarray,
                      dt: float, *, torque: TorqueLimit | tuple | None = None,
                      start_velocity=None, goal_velocity=None,
                      duration: float | None = None, fine: frozenset[int] | None = None,
                      solved: dict | None = None) -> Trajectory:
    """Time-optimal motion along each segment of `path`, at rest at interior waypoints.

    path: (N, dof) rad waypoints; velocity_limit, acceleration_limit: (dof,) rad/s, rad/s^2
    (already scaled); dt: s, sampling period of the result. torque: optional TorqueLimit or
    (model, effort_limit[, friction]). start_velocity, goal_velocity: (dof,) rad/s, each
    along its segment (TOPP-RA keeps to the path); None for rest. duration: s target, by
    uniform time scaling (rest at both ends only).
    fine: with torque, the segments (indices among the distinct waypoints' segments) whose
    torques are checked every _TORQUE_CHECK_DT s, a torque-limited solve retried with
    tightened limits until they hold there; None: all of them. The others are judged on
    the coarse grid and take their first torque-limited solve: the caller checks the whole
    trajectory (dynamics.retime does, on its check grid). solved: a dict in which the
    torque-limited solves are kept for another call on the same path, limits and torques.
    """
    path = distinct_waypoints(as_path(path))
    vlim = positive_vector("velocity_limit", velocity_limit, path.shape[1])
    alim = positive_vector("acceleration_limit", acceleration_limit, path.shape[1])
    v0 = boundary_velocity("start_velocity", start_velocity, vlim)
    vf = boundary_velocity("goal_velocity", goal_velocity, vlim)
    limit = None if torque is None else TorqueLimit.of(torque)
    dof = path.shape[1]
    if len(path) == 1:
        if np.any(v0) or np.any(vf):
            raise InvalidRequest("a single-waypoint path cannot start or end moving",
                                 field="timing.start_velocity")
        return stationary(path[0], dt, duration)
    n = len(path) - 1
    segments = []
    for k in range(n):
        qa, qb = path[k], path[k + 1]
        sd_start = _path_speed(v0, qb - qa, "start_velocity") if k == 0 else 0.0
        sd_end = _path_speed(vf, qb - qa, "goal_velocity") if k == n - 1 else 0.0
        segments.append(_segment(qa, qb, vlim, alim, limit, sd_start, sd_end,
                                 fine is None or k in fine,
                                 None if solved is None else solved.setdefault(k, {})))
    timeline = Timeline(segments, dof, has_jerk=False)
    if duration is not None:
        timeline = _stretched(timeline, duration, v0, vf)
    # on its segments by construction (q = qa + s (qb - qa), s in [0, 1]): nothing to measure
    return sample(timeline, dt, end_time=duration, path=path, path_deviation=0.0)


def _stretched(timeline: Timeline, duration: float, v0, vf) -> Timeline:
    fastest = timeline.duration
    if duration < fastest:
        raise TimingFailed(f"duration {duration:g} s is shorter than the time-optimal "
                           f"trajectory ({fastest:.6g} s)", field="timing.duration")
    if np.any(v0) or np.any(vf):
        raise TimingFailed("toppra: a duration target needs rest at both ends (uniform time "
                           "scaling would change the start/goal velocity); use cubic, quintic or "
                           "ruckig", field="timing.duration")
    return timeline.scaled(duration / fastest)


def _path_speed(v: np.ndarray, d: np.ndarray, name: str) -> float:
    """s' (1/s) with v = s' d, s' >= 0, for a boundary velocity v (dof,) along segment d."""
    if not np.any(v):
        return 0.0
    c = float(v @ d / (d @ d))
    if c < 0.0 or np.max(np.abs(v - c * d)) > 1e-9 * np.max(np.abs(v)):
        raise InvalidRequest(f"toppra keeps to the path, so {name} must point along its "
                             "segment; methods cubic, quintic and ruckig take any boundary "
                             "velocity", field=f"timing.{name}")
    return c


def _segment(qa, qb, vlim, alim, torque: TorqueLimit | None, sd_start: float, sd_end: float,
             fine: bool = True, solved: dict | None = None):
    """The time-optimal motion qa -> qb as a Segment in real time.

    TOPP-RA solves it in a time unit tau of about the segment's own duration (limits
    vlim tau, alim tau^2, torques rnea(q, qd / tau, qdd / tau^2)), so that s' and s'' are of
    order one even for very short segments, where the unscaled solver fails. fine, solved:
    see `toppra_trajectory` (solved: this segment's solves, by effort bound).
    """
    fastest = _kinematic_segment(qa, qb, vlim, alim, sd_start, sd_end)
    if torque is None:
        return fastest
    friction = np.zeros(len(qa)) if torque.friction is None else torque.friction
    # time-optimal without the torque constraint and within it: optimal with it too (a
    # segment over the limits on a coarse grid already is solved without the fine check)
    if (_torque_ratio(fastest, torque, friction, _TORQUE_COARSE_DT, least=11) <= 1.0
            and (not fine or _torque_ratio(fastest, torque, friction) <= 1.0)):
        return fastest
    from zenplan.dynamics.inverse import inverse_dynamics   # dynamics imports timing: here

    tau, line, kinematic = _scaled_line(qa, qb, vlim, alim)
    ends = (sd_start * tau, sd_end * tau)

    def rigid(q, qd, qdd):
        return inverse_dynamics(torque.model, q, qd, qdd)

    bound = torque.effort_limit.copy()
    solved = {} if solved is None else solved
    for _ in range(_TORQUE_RETRIES):
        segment = solved.get(bound.tobytes())
        if segment is None:
            effort = StraightTorque(line.qa, line.d, tau, rigid, bound, friction)
            segment = ScaledSegment(_solve_torque(kinematic, effort, line, qa, qb, *ends), tau)
            solved[bound.tobytes()] = segment
        if not fine:
            return segment
        ratio = _torque_ratio(segment, torque, friction)
        if ratio <= 1.0:
            return segment
        bound = bound / (ratio * (1.0 + 1e-4))
    raise TimingFailed(f"toppra: torques along the segment {np.round(qa, 4).tolist()} -> "
                       f"{np.round(qb, 4).tolist()} still exceed the effort limits between grid "
                       "points", field="torque")


def _kinematic_segment(qa, qb, vlim, alim, sd_start: float, sd_end: float) -> ScaledSegment:
    """TOPP-RA's motion qa -> qb under the velocity and acceleration limits alone (see
    `_segment`), remembered for the last segments asked: the torque-limited retime of a
    trajectory asks again for the segments its time law solved, and keeps those whose
    torques fit."""
    key = tuple(np.ascontiguousarray(a, dtype=np.float64).tobytes() for a in (qa, qb, vlim, alim))
    return _kinematic_cached(key + (float(sd_start), float(sd_end)))


@functools.lru_cache(maxsize=256)
def _kinematic_cached(key) -> ScaledSegment:
    qa, qb, vlim, alim = (np.frombuffer(b, dtype=np.float64) for b in key[:4])
    sd_start, sd_end = key[4:]
    tau, line, kinematic = _scaled_line(qa, qb, vlim, alim)
    limits = kinematic[0]
    sd = _reachable_speeds(limits.xmax, limits.umax, sd_start * tau, sd_end * tau, _GRIDPOINTS)
    if sd is None:              # not controllable: toppra's own solve says why
        return ScaledSegment(_solve(kinematic, line, qa, qb, sd_start * tau, sd_end * tau), tau)
    return ScaledSegment(StraightSegment.of(qa, qb, np.linspace(0.0, 1.0, _GRIDPOINTS), sd),
                         tau)


_SOLVER_MARGIN = 1e-8
"""Relative margin the closed form keeps inside the limits, as toppra's solver keeps its
solutions about 1e-8 inside theirs (its seidel LP's slack)."""


def _reachable_speeds(xmax: float, umax: float, sd_start: float, sd_end: float,
                      gridpoints: int) -> np.ndarray | None:
    """TOPP-RA's path speeds sd (gridpoints,) on a straight segment under velocity and
    acceleration limits alone, in closed form; None when the boundary speeds are not
    controllable.

    There the constraints are the boxes x = s'^2 <= xmax and |u| = |s''| <= umax at every
    grid point (StraightLimits), so with TOPP-RA's x_{i+1} = x_i + 2 delta u_i the
    controllable sets are K_i = [max(0, x_N - 2 delta umax (N - i)),
    min(xmax, x_N + 2 delta umax (N - i))] and the greedy forward pass, the largest u_i
    that keeps x_{i+1} in K_{i+1}, gives x_i = min(x_0 + 2 delta umax i, sup K_i): what
    toppra's reachability analysis computes by two LPs a grid point, to its solver's
    slack (1e-8; tested), in a fiftieth of the time."""
    n = gridpoints - 1
    xmax, umax = xmax * (1.0 - _SOLVER_MARGIN), umax * (1.0 - _SOLVER_MARGIN)
    x_start, x_end = sd_start * sd_start, sd_end * sd_end
    reach = 2.0 * umax / n * np.arange(n, -1, -1)          # 2 delta umax (N - i)
    upper = np.minimum(xmax, x_end + reach)
    lower = np.maximum(0.0, x_end - reach)
    if not (x_end <= xmax and lower[0] <= x_start <= upper[0]):
        return None
    x = np.minimum(x_start + reach[::-1], upper)
    x[-1] = x_end
    return np.sqrt(x)


def _scaled_line(qa, qb, vlim, alim):
    """(tau, line, [limits]): the segment qa -> qb and its velocity and acceleration limits
    in the time unit tau (s) of about its own duration (see `_segment`)."""
    d = np.abs(qb - qa)
    tau = float(np.max(np.maximum(d / vlim, 2.0 * np.sqrt(d / alim))))
    line = StraightLine(qa, qb)
    return tau, line, [StraightLimits(line.d, vlim * tau, alim * tau ** 2)]


def _solve(constraints, line, qa, qb, sd_start, sd_end, torque: bool = False) -> StraightSegment:
    grid = _TORQUE_GRIDPOINTS if torque else _GRIDPOINTS
    instance = toppra.algorithm.TOPPRA(constraints, line, gridpoints=np.linspace(0, 1, grid),
                                       parametrizer="ParametrizeConstAccel")
    instance.compute_parameterization(sd_start, sd_end)
    data = instance.problem_data
    if data.return_code != toppra.algorithm.ParameterizationReturnCode.Ok:
        why = " within the effort limits" if torque else ""
        raise TimingFailed(f"TOPP-RA found no feasible parameterization{why} of the segment "
                           f"{np.round(qa, 4).tolist()} -> {np.round(qb, 4).tolist()}",
                           field="torque" if torque else "timing.method")
    return StraightSegment.of(qa, qb, np.asarray(data.gridpoints, dtype=np.float64),
                              np.maximum(np.asarray(data.sd_vec, dtype=np.float64), 0.0))


def _solve_torque(kinematic, effort: StraightTorque, line, qa, qb, sd_start: float,
                  sd_end: float) -> StraightSegment:
    """`_solve` with the torque constraint: TOPP-RA's algorithm in one kernel call
    (timing/reachability.py, the same speeds to about 1e-6 in a fifth of the time), or
    toppra's solver while the kernels compile (zenplan.compiling) and wherever the kernel
    finds no parameterization (toppra then fails with its own reason, or solves)."""
    if compiling.ready("dynamics"):
        grid = np.linspace(0.0, 1.0, _TORQUE_GRIDPOINTS)
        a, b, c = effort.coefficients(grid)
        limits = kinematic[0]
        sd, code = reachability.path_speeds(
            a, b, c, np.array(effort.bound, dtype=np.float64), float(limits.umax),
            float(limits.xmax), grid, float(sd_start), float(sd_end))
        if code == reachability.OK:
            return StraightSegment.of(qa, qb, grid, sd)
    return _solve(kinematic + [effort], line, qa, qb, sd_start, sd_end, torque=True)


def _torque_ratio(segment, torque: TorqueLimit, friction, dt: float = _TORQUE_CHECK_DT,
                  least: int = 201) -> float:
    """max over joints and a time grid of steps of about dt s, `least` points at least, of
    |tau| / effort_limit along one segment."""
    t = np.linspace(0.0, segment.duration, max(int(np.ceil(segment.duration / dt)) + 1, least))
    from zenplan.dynamics.inverse import inverse_dynamics   # dynamics imports timing: here

    q, qd, qdd = law_values(segment, t, (0, 1, 2))
    w = inverse_dynamics(torque.model, q, qd, qdd) + friction * np.sign(qd)
    return float(np.max(np.abs(w) / torque.effort_limit))
