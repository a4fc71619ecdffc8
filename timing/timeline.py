"""A time law as consecutive segments, each evaluated in its own local time, and its sampling.

Every law in this package builds a `Timeline` and samples it into a `Trajectory`, so
all of them share the grid, the end handling and the time scaling (notes 5.5: a
trajectory associates each point of the path with a time).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from zenplan.timing.deviation import deviation_from_segments
from zenplan.timing.trajectory import Trajectory, law_values


class Segment(Protocol):
    """One piece of a law: `seg(tau, order)` for tau (M,) s in [0, duration] -> (M, dof)."""

    duration: float

    def __call__(self, tau: np.ndarray, order: int) -> np.ndarray | None: ...


@dataclass(frozen=True)
class PolySegment:
    """q(tau) = sum_i coeffs[i] tau^i, tau in [0, duration] s (notes eq. 5.10).

    coeffs: (degree + 1, dof), in rad / s^i.
    """

    coeffs: np.ndarray
    duration: float

    def __call__(self, tau: np.ndarray, order: int) -> np.ndarray:
        c = self.coeffs
        for _ in range(order):
            c = c[1:] * np.arange(1, len(c))[:, None]
        dof = self.coeffs.shape[1]
        if len(c) == 0:
            return np.zeros((len(tau), dof))
        out = np.broadcast_to(c[-1], (len(tau), dof)).copy()
        for ci in c[-2::-1]:  # Horner
            out = out * tau[:, None] + ci
        return out


@dataclass(frozen=True)
class ScaledSegment:
    """`segment` run k times slower: q(tau) = p(tau / k), so the order-n derivative scales 1/k^n."""

    segment: Segment
    k: float

    @property
    def duration(self) -> float:
        return self.segment.duration * self.k

    def __call__(self, tau: np.ndarray, order: int) -> np.ndarray | None:
        return self.values(tau, (order,))[0]

    def values(self, tau: np.ndarray, orders) -> list[np.ndarray | None]:
        return [None if out is None else out / self.k ** order
                for order, out in zip(orders, law_values(self.segment, tau / self.k, orders))]


class Timeline:
    """Segments played one after the other; `timeline(t, order)` for t (M,) s -> (M, dof).

    Segments of zero duration are dropped; a timeline to evaluate needs at least one (a path
    that does not move is `stationary`).
    has_jerk: whether order 3 is defined (finite) everywhere but at segment joints.
    """

    def __init__(self, segments: list[Segment], dof: int, *, has_jerk: bool):
        self.segments = [s for s in segments if s.duration > 0.0]
        self.dof = dof
        self.has_jerk = has_jerk
        durations = np.array([s.duration for s in self.segments], dtype=np.float64)
        self.ends = np.cumsum(durations)
        self.starts = self.ends - durations

    @property
    def duration(self) -> float:
        return float(self.ends[-1]) if len(self.ends) else 0.0

    def scaled(self, k: float) -> Timeline:
        """The same motion k times slower (k > 1 lowers qd by 1/k, qdd 1/k^2, jerk 1/k^3)."""
        return Timeline([ScaledSegment(s, k) for s in self.segments], self.dof,
                        has_jerk=self.has_jerk)

    def __call__(self, t: np.ndarray, order: int) -> np.ndarray | None:
        return self.values(t, (order,))[0]

    def values(self, t: np.ndarray, orders) -> list[np.ndarray | None]:
        """[self(t, k) for k in orders], each segment asked once for all orders (its
        `values` where it has one); times in increasing order, as every sampling grid is,
        are taken a run of one segment at a time."""
        t = np.asarray(t, dtype=np.float64)
        wanted = [k for k in orders if k != 3 or self.has_jerk]
        out = {k: np.empty((len(t), self.dof)) for k in wanted}
        which = self.segment_index(t)
        if len(t) > 1 and np.all(which[1:] >= which[:-1]):
            cuts = np.flatnonzero(np.diff(which)) + 1
            parts = [slice(a, b) for a, b in zip(np.r_[0, cuts], np.r_[cuts, len(t)])]
        else:
            parts = [which == k for k in np.unique(which)]
        for part in parts:
            k = int(which[part][0])
            seg = self.segments[k]
            tau = np.clip(t[part] - self.starts[k], 0.0, seg.duration)
            for order, value in zip(wanted, law_values(seg, tau, wanted)):
                out[order][part] = value
        return [out.get(k) for k in orders]

    def segment_index(self, t: np.ndarray) -> np.ndarray:
        """(M,) index of the segment each time falls in."""
        return np.minimum(np.searchsorted(self.ends, t, side="right"), len(self.segments) - 1)


def time_grid(total: float, dt: float) -> np.ndarray:
    """(N,) s: 0, dt, 2 dt, ... and `total` exactly as the last sample."""
    if total <= 0.0:
        return np.zeros(1)
    t = np.arange(0.0, total, dt)
    if total - t[-1] > 1e-9:
        t = np.append(t, total)
    else:
        t[-1] = total
    return t


def sample(timeline: Timeline, dt: float, *, end_time: float | None = None,
           path_deviation: float | None = None, path: np.ndarray | None = None,
           waypoint_times: np.ndarray | None = None) -> Trajectory:
    """Sample `timeline` every `dt` s into a Trajectory carrying the timeline as its law.

    end_time: s, the exact last time stamp (a duration target; the law is evaluated at
    min(t, timeline.duration)); default the timeline's duration. The timeline must move.
    path_deviation: rad, known bound; else, with `path` (K, dof) rad whose segment k the
    timeline's segment k follows, measured at the samples. waypoint_times: (K,) s, default
    (with `path`) the timeline's segment boundaries; the last is set to the end time.
    """
    total = timeline.duration if end_time is None else float(end_time)
    t = time_grid(total, dt)
    law = _ClampedLaw(timeline)
    q, qd, qdd, qddd = law.values(t, (0, 1, 2, 3))
    if path_deviation is None and path is not None:
        path_deviation = deviation_from_segments(
            path, q, timeline.segment_index(np.minimum(t, timeline.duration)))
    if waypoint_times is None and path is not None:
        waypoint_times = np.concatenate([[0.0], timeline.ends])
    if waypoint_times is not None:
        waypoint_times = np.array(waypoint_times, dtype=np.float64)
        waypoint_times[-1] = t[-1]
    return Trajectory(t=t, q=q, qd=qd, qdd=qdd, qddd=qddd,
                      path_deviation=path_deviation, waypoint_times=waypoint_times, law=law)


def stationary(q: np.ndarray, dt: float, end_time: float | None = None) -> Trajectory:
    """Rest at configuration q (dof,) rad, one sample, or sampled until `end_time` s."""
    t = time_grid(0.0 if end_time is None else float(end_time), dt)
    qs = np.repeat(np.asarray(q, dtype=np.float64)[None], len(t), axis=0)
    z = np.zeros_like(qs)
    return Trajectory(t=t, q=qs, qd=z, qdd=z.copy(), qddd=z.copy(), path_deviation=0.0,
                      waypoint_times=np.zeros(1), law=_Hold(qs[0]))


@dataclass(frozen=True)
class _Hold:
    """The law of a trajectory at rest at q (dof,)."""

    q: np.ndarray

    def __call__(self, t: np.ndarray, order: int) -> np.ndarray:
        out = np.repeat(self.q[None], len(t), axis=0)
        return out if order == 0 else np.zeros_like(out)


@dataclass(frozen=True)
class _ClampedLaw:
    """A timeline evaluated at times clamped to its own span."""

    timeline: Timeline

    def __call__(self, t: np.ndarray, order: int) -> np.ndarray | None:
        return self.values(t, (order,))[0]

    def values(self, t: np.ndarray, orders) -> list[np.ndarray | None]:
        return self.timeline.values(np.clip(t, 0.0, self.timeline.duration), orders)
