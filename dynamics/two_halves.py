"""A long tracking simulation on two cores: its second half begun at once from the
reference, then joined to the first half where the two agree.

A closed loop that tracks (computed torque, PD+) forgets where it started: two runs of it
from nearby states converge at the rate of its error dynamics (e'' + kd e' + kp e = 0,
notes 002 eq. 4.29: about (1 + w t) e^(-w t), w = sqrt(kp), at the default kd = 2 sqrt(kp)).
So while the calling thread simulates steps [0, m) from the true start, a second thread
simulates [m, K) from the reference state at instant m. The first then goes on from its true
state at m, a chunk at a time, comparing its state with the second's at every instant; from
the first instant where they agree to AGREE (rad and rad/s) the second's steps are taken as
they are. Where they never agree (saturated torques, an unstable loop) the first simulates
every step itself, and the result is the one-thread simulation's exactly. Steps are taken in
order and compared by value, so the result never depends on the threads' timing.

Pays when the trajectory is several times longer than the loop takes to forget (a 7 s
Kinova answer's simulation: about 0.6x the time alone), and only with a core to spare (see
`spare_core`). The
joined simulation is the one-thread one to about 1e-13 rad, not bit for bit: a process
that splits and one that does not (a pool with a worker on every core) report tracking
errors that differ in their last digits; each is deterministic.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable

import numpy as np

AGREE = 1e-12
"""rad and rad/s: the two runs agree at an instant where every joint's position and speed
differ by at most this (rounding is about 1e-16 rad)."""

CHUNK = 256
"""Steps per kernel call: how often the runs are compared, and the second publishes."""

FORGET = 22.0
"""The loop is taken to forget a 1e-4 rad difference to AGREE within FORGET / sqrt(kp) s,
(1 + x) e^-x = 1e-8 at x = 21.6: what the two halves are balanced by."""

_spare = True


def spare_core(spare: bool | None = None) -> bool:
    """Whether this process may take a second core for one simulation (default True); a
    worker of a pool with as many workers as cores sets it False, as every core is busy
    with a request of its own. With an argument, sets it; returns the setting."""
    global _spare
    if spare is not None:
        _spare = bool(spare)
    return _spare


def split_at(steps: np.ndarray, kp: float, controller: str) -> int | None:
    """The instant m to split K = len(steps) steps at, or None when two threads would not
    finish sooner than one: no core to spare, an uncontrolled arm (controller none never
    forgets), or fewer steps than five times the loop's forgetting time (and four chunks).
    m balances the threads: the first simulates m + forget steps, the second K - m. (The
    request's other work shares the cores meanwhile: with the split from three forgetting
    times on, the UR5's box answers after planning took 1.00x the time of one thread, the
    Kinova's 0.85x; from five, 0.93x and 0.84x.)"""
    if not _spare or controller == "none" or not kp > 0.0 or steps.size == 0:
        return None
    forget = int(math.ceil(FORGET / math.sqrt(kp) / float(np.mean(steps))))
    m = (steps.size - forget) // 2
    return m if m >= max(2 * forget, 2 * CHUNK) else None


Run = Callable[[int, int, np.ndarray, np.ndarray], tuple[np.ndarray, ...]]


def simulate_in_two(run: Run, q0: np.ndarray, v0: np.ndarray, q_ref: np.ndarray,
                    v_ref: np.ndarray, count: int, m: int) -> tuple[np.ndarray, ...]:
    """(q (K+1, dof), qd (K+1, dof), tau (K, dof), saturated (K,)) of K = count steps.

    run(k0, k1, q, qd): the steps k0 ... k1 - 1 from state (q, qd) at instant k0, as
    (q, qd at instants k0 ... k1, tau and saturated of the steps), restarting exactly (the
    same numbers as one run from the start). q0, v0: the start state; q_ref, v_ref (K+1,
    dof): the reference, whose state at instant m the second half starts from."""
    published: list[tuple[int, tuple]] = []        # (last instant, run output) a chunk
    ready = threading.Condition()
    failure: list[BaseException] = []
    stop = threading.Event()             # the caller's half failed: no more chunks needed

    def second_half() -> None:
        try:
            q, v, k = q_ref[m].copy(), v_ref[m].copy(), m
            while k < count and not stop.is_set():
                k1 = min(k + CHUNK, count)
                out = run(k, k1, q, v)
                with ready:
                    published.append((k1, out))
                    ready.notify_all()
                q, v, k = out[0][-1], out[1][-1], k1
        except BaseException as e:     # re-raised by the caller's thread
            with ready:
                failure.append(e)
                ready.notify_all()

    def chunk(i: int) -> tuple[int, tuple]:
        with ready:
            ready.wait_for(lambda: len(published) > i or failure)
            if len(published) > i:
                return published[i]
        raise failure[0]

    thread = threading.Thread(target=second_half, daemon=True, name="zenplan-tracking-half")
    thread.start()
    try:
        first = simulate_in_chunks(run, q0, v0, m)
        # (run output, its rows of instants, its rows of steps); row r of a run from
        # instant k0 is instant k0 + r, and its step r goes from instant k0 + r to the next
        pieces = [(first, slice(0, None), slice(0, None))]
        q, v, k, i = first[0][-1], first[1][-1], m, 0
        chunks = len(range(m, count, CHUNK))
        while k < count:
            k1, theirs = chunk(i)
            mine = run(k, k1, q, v)
            close = ((np.abs(mine[0][1:] - theirs[0][1:]) <= AGREE).all(axis=1)
                     & (np.abs(mine[1][1:] - theirs[1][1:]) <= AGREE).all(axis=1))
            agree = np.flatnonzero(close)
            if agree.size:              # row j: the first instant where the runs agree
                j = int(agree[0]) + 1
                pieces += [(mine, slice(1, j + 1), slice(0, j)),
                           (theirs, slice(j + 1, None), slice(j, None))]
                pieces += [(chunk(n)[1], slice(1, None), slice(0, None))
                           for n in range(i + 1, chunks)]
                break
            pieces.append((mine, slice(1, None), slice(0, None)))
            q, v, k, i = mine[0][-1], mine[1][-1], k1, i + 1
    except BaseException:
        stop.set()
        raise
    finally:
        thread.join()
    return _joined(pieces)


def simulate_in_chunks(run: Run, q0: np.ndarray, v0: np.ndarray, count: int,
                       chunk: int = 4 * CHUNK) -> tuple[np.ndarray, ...]:
    """`simulate_in_two`'s result for K = count steps on one thread, `chunk` steps a call
    (the same numbers as one call: `run` restarts exactly), so that `run` may stop the
    simulation between calls by raising; also the first half of `simulate_in_two`."""
    pieces, q, v = [], q0, v0
    for k in range(0, count, chunk):
        out = run(k, min(k + chunk, count), q, v)
        pieces.append((out, slice(0 if k == 0 else 1, None), slice(0, None)))
        q, v = out[0][-1], out[1][-1]
    if not pieces:
        pieces.append((run(0, 0, q0, v0), slice(0, None), slice(0, None)))
    return _joined(pieces)


def _joined(pieces) -> tuple[np.ndarray, ...]:
    """The pieces' rows of instants (q, qd) and of steps (tau, saturated), in order."""
    parts = [[], [], [], []]
    for (q, v, tau, saturated), instants, steps in pieces:
        for part, rows in zip(parts, (q[instants], v[instants], tau[steps], saturated[steps])):
            part.append(rows)
    return tuple(np.concatenate(part) for part in parts)
