"""Re-check a finished trajectory at controller rate: limits and collision.

The time laws and the planner each guarantee their part; this stage checks the product a
controller will actually execute, independently of how it was made: every sample at
`rate` against position, velocity, acceleration, jerk and effort limits, and the straight
motion between consecutive samples with the certified edge check (so nothing between
samples is assumed). A trajectory that fails is never returned as SUCCESS.

The motion between two samples that both lie on the same edge of the certified path (the
planner's path, every edge of which the same checker certified free) is part of that edge,
so it is free without another check; only the other motions (around waypoints, and all of
a law that leaves the path) are checked edge by edge.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from zenplan.collision import CollisionChecker
from zenplan.dynamics import FeasibilityReport, inverse_dynamics
from zenplan.timing import Trajectory
from zenplan.timing.timeline import time_grid
from zenplan.verify.options import VerifyOptions


@dataclass(frozen=True)
class VerificationReport:
    """Fraction of each limit the resampled trajectory uses, per joint (1.0 = at the limit):
    position (distance from the middle of the range over the half range), velocity,
    acceleration, jerk (None where the law has no jerk) and effort (None without a model);
    the first violation found (kind, joint, time s) or None; whether the motion between
    samples is free and, if not, when it first collides; the smallest exact clearance (m)
    over `clearance_samples` states spread along the motion."""

    rate: float
    samples: int
    usage: dict[str, list[float] | None]
    violation: tuple[str, str, float] | None
    collision_free: bool
    collision_time: float | None
    min_clearance: float
    min_clearance_pair: tuple[str, str]

    @property
    def ok(self) -> bool:
        return self.violation is None and self.collision_free

    def as_dict(self) -> dict:
        return {"ok": self.ok, "rate_hz": self.rate, "samples": self.samples,
                "limit_usage": self.usage,
                "violation": None if self.violation is None else
                dict(zip(("limit", "joint", "time"), self.violation)),
                "collision_free": self.collision_free, "collision_time": self.collision_time,
                "min_clearance": self.min_clearance,
                "min_clearance_pair": list(self.min_clearance_pair)}


# rad: a sample this close to a certified edge (rounding) lies on it
ON_EDGE = 1e-12
# samples on_one_edge takes at a time
ON_EDGE_CHUNK = 256
# a path of at most this many edges (a simplified one) is taken edge by edge, every sample
# at once (`_on_edges`)
FEW_EDGES = 4


def verify_trajectory(traj: Trajectory, checker: CollisionChecker, limits: dict,
                      options: VerifyOptions, *, model=None, friction=None,
                      path: np.ndarray | None = None,
                      effort: FeasibilityReport | None = None) -> VerificationReport:
    """Resample `traj` at options.rate and check it against `limits` ({"velocity",
    "acceleration", "jerk" (or None), "effort" (or None)} per-joint lists, as applied) and
    the robot's position limits, and its motion for collision with `checker`.

    model: pinocchio model for the effort check (with payload); friction: a dynamics.Friction
    added to the inverse dynamics, or None. path: (K, dof) rad waypoints whose every edge
    `checker` certified free (the planner's path), or None to check every motion.
    effort: the torques of traj under this model and friction at exactly this check's
    samples, computed already (the dynamics stage's check on the verification grid,
    dynamics.resampled at 1 / options.rate): its samples and torques are used instead of
    evaluating them again; ignored (recomputed) unless its samples are traj's law on this
    very grid.
    """
    robot = checker.robot
    names = robot.joint_names
    t = time_grid(traj.duration, 1.0 / options.rate)
    samples = None if effort is None else effort.samples
    reuse = (traj.law is not None and samples is not None and samples.law is traj.law
             and samples.t.shape == t.shape and np.array_equal(samples.t, t))
    if reuse:
        q, qd, qdd, qddd = samples.q, samples.qd, samples.qdd, samples.qddd
    elif traj.law is not None:
        q, qd, qdd, qddd = traj.values(t)
    else:   # samples only: the samples themselves
        t, q, qd, qdd, qddd = traj.t, traj.q, traj.qd, traj.qdd, traj.qddd
    tol = 1.0 + options.tolerance
    half = (robot.upper - robot.lower) / 2
    usage = {"position": np.abs(q - (robot.upper + robot.lower) / 2) / half}
    for kind, values in (("velocity", qd), ("acceleration", qdd), ("jerk", qddd)):
        usage[kind] = None if values is None or limits.get(kind) is None else \
            np.abs(values) / np.asarray(limits[kind])
    usage["effort"] = None
    if model is not None and limits.get("effort") is not None:
        tau = effort.tau if reuse else inverse_dynamics(model, q, qd, qdd, friction=friction)
        usage["effort"] = np.abs(tau) / np.asarray(limits["effort"])
    violation = None
    for kind, used in usage.items():
        if used is None:
            continue
        over = np.argwhere(used > tol)
        if len(over):
            i, j = over[0]
            if violation is None or t[i] < violation[2]:
                violation = (kind, names[j], float(t[i]))

    collision_time = None
    inside = np.clip(q, robot.lower, robot.upper)   # excess beyond tolerance is a position violation
    certified = (np.zeros(len(q) - 1, dtype=bool) if path is None or len(path) < 2
                 else on_one_edge(inside, np.asarray(path, dtype=float)))
    for k in np.flatnonzero(~certified):
        if not checker.check_edge(inside[k], inside[k + 1]):
            collision_time = float(t[k])
            break
    picks = np.unique(np.linspace(0, len(q) - 1, min(options.clearance_samples, len(q))).astype(int))
    closest, _ = checker.min_clearance(inside[picks])
    return VerificationReport(
        rate=options.rate, samples=len(t),
        usage={k: None if v is None else [float(x) for x in v.max(axis=0)] for k, v in usage.items()},
        violation=violation, collision_free=collision_time is None, collision_time=collision_time,
        min_clearance=float(closest.distance), min_clearance_pair=(closest.first, closest.second))


def on_one_edge(q: np.ndarray, path: np.ndarray) -> np.ndarray:
    """(N - 1,) bool: samples k and k + 1 of q (N, dof) both lie (within ON_EDGE rad) on one
    and the same edge of the waypoint path (K, dof), so the straight motion between them is
    part of that edge.

    A chunk of ON_EDGE_CHUNK samples at a time, against only the edges whose box (grown by
    ON_EDGE) meets the chunk's: a sample on an edge lies in its box, so the answer is the
    same as against every edge, in time and memory that do not grow with samples x edges
    (an optimizing planner's unsimplified path of 888 waypoints under a 20 s trajectory
    took 12 s and gigabytes). A path of at most FEW_EDGES edges is taken edge by edge over
    every sample at once (`_on_edges`): (samples, dof) arrays and a few numpy calls an edge,
    0.5-0.7x the time on 3-4 edges (a 9-17 s Kinova trajectory at 1 kHz: 3.0-6.1 -> 1.4-3.0
    ms), while on 6 edges it took 1.36x."""
    a, d = path[:-1], np.diff(path, axis=0)                        # (E, dof)
    if len(a) <= FEW_EDGES:
        return _on_edges(q, a, d)
    low, high = np.minimum(path[:-1], path[1:]) - ON_EDGE, np.maximum(path[:-1], path[1:]) + ON_EDGE
    out = np.zeros(max(len(q) - 1, 0), dtype=bool)
    for first in range(0, len(q) - 1, ON_EDGE_CHUNK):
        block = q[first:first + ON_EDGE_CHUNK + 1]                  # the pairs first.. of it
        near = np.flatnonzero(np.all((high >= block.min(axis=0)) & (low <= block.max(axis=0)),
                                     axis=1))
        if near.size:
            out[first:first + len(block) - 1] = _on_one_of(block, a[near], d[near])
    return out


def _on_one_of(q: np.ndarray, a: np.ndarray, d: np.ndarray) -> np.ndarray:
    """on_one_edge of the samples q (n, dof) against the edges a + s d, s in [0, 1]."""
    length2 = np.einsum("ed,ed->e", d, d)
    s = np.einsum("ned,ed->ne", q[:, None, :] - a[None], d) / np.where(length2 > 0, length2, 1.0)
    nearest = a[None] + np.clip(s, 0.0, 1.0)[:, :, None] * d[None]  # (n, E, dof)
    on = np.abs(q[:, None, :] - nearest).max(axis=2) <= ON_EDGE     # (n, E)
    return (on[:-1] & on[1:]).any(axis=1)


def _on_edges(q: np.ndarray, a: np.ndarray, d: np.ndarray) -> np.ndarray:
    """_on_one_of edge by edge, without (samples, edges, dof) arrays: the same answer (its
    sums in another order can differ by rounding only for a sample within about 1e-16 rad of
    the ON_EDGE tolerance)."""
    out = np.zeros(max(len(q) - 1, 0), dtype=bool)
    for start, step in zip(a, d):
        length2 = float(step @ step)
        rel = q - start
        s = np.clip(rel @ step / (length2 if length2 > 0 else 1.0), 0.0, 1.0)
        rel -= s[:, None] * step
        on = np.abs(rel).max(axis=1) <= ON_EDGE
        out |= on[:-1] & on[1:]
    return out
