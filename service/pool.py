"""A bounded pool of planning worker processes, for the Zenoh server.

Planning is CPU-bound Python, so requests run in worker processes that keep their loaded
worlds, collision checkers and PRM roadmaps warm (`zenplan.pipeline` caches them per process).
The caller (a Zenoh callback) never blocks: `submit` queues the request bytes and returns at
once; `on_done(answer)` later gets the JSON-ready answer from a pool thread, and the caller
replies (Zenoh queries cannot cross processes).

    submit --> waiting (FIFO) --dispatch--> worker process: pipeline.run / check.check
                                                  |
    on_done(answer) <-- reply thread <-- JSON text (or: worker died / past deadline)

Workers are started with the "spawn" method (the parent has Zenoh and numba threads, which
fork would copy in a broken state). Parent and workers exchange raw bytes and JSON text over
one pipe per worker; nothing is unpickled on either side. An answer is the worker's JSON
text, passed on undecoded (service.answer.Answer).

One supervisor thread owns the workers: it hands waiting requests to idle workers, reads
their answers, notices dead workers (process sentinels) and requests past their deadline
(zenplan.budget's rule: `deadline_s` from dispatch, or planner.time_limit + deadline_margin
from dispatch, pushed later whenever the worker reports how long the rest may take: the
planning once the request is loaded, the verification and simulation once the trajectory
is known), and replaces such workers.
A second thread calls `on_done`, so a slow callback never delays dispatch or deadlines.
Workers are born with SIGINT blocked and then ignore it: a Ctrl-C reaches the parent, which
shuts the pool down.
"""

from __future__ import annotations

import collections
import contextlib
import dataclasses
import json
import logging
import math
import multiprocessing
import os
import queue
import signal
import sys
import threading
import time
from collections.abc import Callable
from multiprocessing import connection, resource_tracker

from zenplan.budget import planning_seconds
from zenplan.errors import STATUS_CODES, InvalidRequest, MoveItCode, Status
from zenplan.planner.options import PlannerOptions
from zenplan.request import MAX_REQUEST_BYTES, deadline_of, request_id_of
from zenplan.service.answer import Answer

log = logging.getLogger("zenplan.pool")

KINDS = ("plan", "check")
_TIME_LIMIT = {f.name: f for f in dataclasses.fields(PlannerOptions)}["time_limit"]
DEFAULT_TIME_LIMIT = _TIME_LIMIT.default              # s
MAX_TIME_LIMIT = _TIME_LIMIT.metadata["maximum"]      # s
MAX_START_FAILURES = 3       # a worker slot whose process died this often before ready is broken
_STOP = b""                  # parent -> worker: exit


@dataclasses.dataclass(eq=False)
class _Job:
    """One accepted request, from `submit` until its `on_done` is queued."""

    number: int
    kind: str
    payload: bytes
    on_done: Callable[[dict], None]
    budget: float | None = None    # s, from dispatch to deadline (None: from the request)
    fixed: bool = False            # the budget is the request's own deadline_s: never extended
    given: bool = False            # the budget was submit's deadline: extended by the
                                   # trajectory's work only, not by planning's
    deadline: float | None = None  # time.monotonic() s, set at dispatch
    answered: bool = False


@dataclasses.dataclass(eq=False)
class _Worker:
    """A worker process, the parent's end of its pipe and the request it runs."""

    slot: int
    process: multiprocessing.process.BaseProcess
    conn: connection.Connection
    ready: bool = False
    job: _Job | None = None


class WorkerPool:
    """Run "plan" and "check" requests in `workers` processes, at most `max_queue` at a time.

    workers: process count (default os.cpu_count()). max_queue: requests waiting plus running
    beyond which `submit` refuses. deadline_margin: s added to a request's planner.time_limit
    (twice it for pose goals: IK and planning each get the limit) to give its deadline,
    counted from when a worker takes it. warm: built-in world names (or world file paths)
    each worker loads, with their collision checkers, before it takes requests.
    """

    def __init__(self, workers: int | None = None, *, max_queue: int = 64,
                 deadline_margin: float = 5.0, warm: tuple[str, ...] = ()):
        workers = (os.cpu_count() or 1) if workers is None else workers
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise ValueError(f"workers must be a positive integer, got {workers!r}")
        if isinstance(max_queue, bool) or not isinstance(max_queue, int) or max_queue < 1:
            raise ValueError(f"max_queue must be a positive integer, got {max_queue!r}")
        if not isinstance(deadline_margin, (int, float)) or not math.isfinite(deadline_margin):
            raise ValueError(f"deadline_margin must be a finite number of seconds, "
                             f"got {deadline_margin!r}")
        if isinstance(warm, str) or not all(isinstance(w, str) and w for w in warm):
            raise ValueError(f"warm must be a tuple of world names, got {warm!r}")
        self._count = workers
        self._max_queue = max_queue
        self._margin = float(deadline_margin)
        self._warm = tuple(warm)
        self._ctx = multiprocessing.get_context("spawn")

        self._lock = threading.Lock()
        self._changed = threading.Condition(self._lock)   # a worker became ready, or gone
        self._waiting: collections.deque[_Job] = collections.deque()
        self._outstanding = 0          # accepted and not yet answered
        self._numbers = 0
        self._closing = False
        self._close_deadline = math.inf
        self._ready_count = 0
        self._wake_r, self._wake_w = os.pipe()
        os.set_blocking(self._wake_r, False)
        os.set_blocking(self._wake_w, False)

        # supervisor-owned state
        self._workers: list[_Worker | None] = [None] * workers
        self._restart_at = [0.0] * workers
        self._start_failures = [0] * workers

        self._replies: queue.SimpleQueue = queue.SimpleQueue()
        self._reply_thread = threading.Thread(target=self._reply_loop, name="zenplan-pool-reply",
                                              daemon=True)
        self._reply_thread.start()
        # the first spawn starts multiprocessing's resource tracker, which unblocks SIGINT in
        # the calling thread on its way; start it now so _sigint_blocked holds for the workers
        resource_tracker.ensure_running()
        for slot in range(workers):
            self._start(slot)
        self._supervisor = threading.Thread(target=self._supervise, name="zenplan-pool",
                                            daemon=True)
        self._supervisor.start()

    # -- the caller's side ----------------------------------------------------------------

    @property
    def workers(self) -> int:
        """Number of worker processes the pool keeps running."""
        return self._count

    def depth(self) -> int:
        """Requests accepted and not yet answered (waiting plus running)."""
        with self._lock:
            return self._outstanding

    def running(self) -> int:
        """Requests a worker process is running now."""
        return sum(1 for w in list(self._workers) if w is not None and w.job is not None)

    def pids(self) -> list[int]:
        """Process ids of the current worker processes (those starting included)."""
        return [w.process.pid for w in list(self._workers) if w is not None]

    def wait_ready(self, timeout: float | None = None) -> bool:
        """Block until every worker has started (imports and warm worlds loaded); False on
        timeout (s) or when the pool closes first."""
        with self._changed:
            return self._changed.wait_for(
                lambda: self._closing or self._ready_count == self._count, timeout) \
                and not self._closing

    def submit(self, kind: str, payload: bytes, on_done: Callable[[dict], None], *,
               deadline: float | None = None) -> bool:
        """Queue a request; never blocks. kind: "plan" or "check"; payload: the request's
        JSON bytes, as received; deadline: s from dispatch for loading and planning, extended
        by the work the trajectory asks for once it is known (default: the request's
        `deadline_s`, else planner.time_limit + deadline_margin, extended after loading by
        the planning time and after planning by that work). False (and `on_done` is never
        called) when `max_queue` requests are already waiting or running, or the pool is closing;
        otherwise `on_done(answer)` is called exactly once, from a pool thread."""
        if kind not in KINDS:
            raise ValueError(f"kind must be one of {', '.join(KINDS)}, got {kind!r}")
        if deadline is not None and not (isinstance(deadline, (int, float))
                                         and math.isfinite(deadline) and deadline >= 0):
            raise ValueError(f"deadline must be a finite number of seconds >= 0, got {deadline!r}")
        job = _Job(0, kind, bytes(payload), on_done, budget=deadline, given=deadline is not None)
        with self._lock:
            if self._closing or self._outstanding >= self._max_queue:
                return False
            self._numbers += 1
            self._outstanding += 1
            job.number = self._numbers
            self._waiting.append(job)
            self._wake()
        return True

    def close(self, timeout: float = 10.0) -> None:
        """Stop accepting requests and stop the workers; idempotent.

        Requests running get until `timeout` (s) to finish, then an INTERNAL_ERROR answer;
        waiting ones are answered INTERNAL_ERROR "server shutting down" at once. Returns
        when every worker process has exited and every answer has been handed to `on_done`
        (unless close is called from inside an `on_done`)."""
        with self._changed:
            if not self._closing:
                self._closing = True
                self._close_deadline = time.monotonic() + max(0.0, timeout)
                self._wake()
                self._changed.notify_all()
        self._supervisor.join(max(0.0, timeout) + 30.0)
        if self._supervisor.is_alive():   # only if the supervisor is stuck: no orphans anyway
            log.error("pool supervisor did not stop; killing the worker processes")
            for worker in list(self._workers):
                if worker is not None:
                    worker.process.kill()
        self._replies.put(None)
        if threading.current_thread() is not self._reply_thread:
            self._reply_thread.join(30.0)

    def __enter__(self) -> WorkerPool:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- supervisor -----------------------------------------------------------------------

    def _wake(self) -> None:
        """Make the supervisor's wait return (called with the lock held)."""
        with contextlib.suppress(BlockingIOError):   # full: a wake-up is already pending
            os.write(self._wake_w, b"x")

    def _start(self, slot: int) -> None:
        parent_conn, child_conn = self._ctx.Pipe(duplex=True)
        # with a worker for every core, each core has a request of its own: no simulation
        # takes a second one (dynamics.two_halves)
        spare_core = self._count < (os.cpu_count() or 1)
        process = self._ctx.Process(target=_worker_main,
                                    args=(child_conn, self._warm, spare_core),
                                    name=f"zenplan-worker-{slot}", daemon=True)
        try:
            with _sigint_blocked():   # the child inherits the mask: no KeyboardInterrupt at birth
                process.start()
        except OSError as e:
            log.error("cannot start worker process %d: %s", slot, e)
            parent_conn.close()
            self._start_failed(slot)
            return
        finally:
            child_conn.close()
        self._workers[slot] = _Worker(slot, process, parent_conn)

    def _start_failed(self, slot: int) -> None:
        self._start_failures[slot] += 1
        self._restart_at[slot] = time.monotonic() + min(2.0 ** self._start_failures[slot], 30.0)

    def _supervise(self) -> None:
        try:
            while True:
                self._dispatch()
                busy = [w for w in self._workers if w is not None and w.job is not None]
                if self._closing and (not busy or time.monotonic() >= self._close_deadline):
                    return
                objects: dict = {self._wake_r: None}
                for w in self._workers:
                    if w is not None:
                        objects[w.conn] = w
                        objects[w.process.sentinel] = w
                for obj in connection.wait(list(objects), self._wait_time(busy)):
                    worker = objects[obj]
                    if worker is None:
                        with contextlib.suppress(BlockingIOError):
                            os.read(self._wake_r, 4096)
                    elif self._workers[worker.slot] is worker:   # not replaced meanwhile
                        if obj is worker.conn:
                            self._receive(worker)
                        else:
                            self._lost(worker)
                self._expire()
                self._restart()
        finally:
            self._shut_down()

    def _wait_time(self, busy: list[_Worker]) -> float | None:
        times = [w.job.deadline for w in busy]
        if self._closing:
            times.append(self._close_deadline)
        else:
            times += [t for t, w in zip(self._restart_at, self._workers) if w is None]
        return None if not times else max(0.0, min(times) - time.monotonic())

    def _dispatch(self) -> None:
        """Hand waiting requests to idle workers, oldest first."""
        if all(n >= MAX_START_FAILURES for n in self._start_failures):
            self._fail_waiting("no worker process could start; see the server log")
        for worker in self._workers:
            if worker is None or not worker.ready or worker.job is not None:
                continue
            with self._lock:
                if self._closing or not self._waiting:
                    return
                job = self._waiting.popleft()
            if job.budget is None:
                job.budget = _budget(job.kind, job.payload, self._margin)
                job.fixed = _own_deadline(_decoded(job.payload)) is not None
            try:
                worker.conn.send_bytes(f"{job.number} {job.kind}\n".encode() + job.payload)
            except OSError:   # it died since; the job goes back to the front
                with self._lock:
                    self._waiting.appendleft(job)
                self._lost(worker)
                continue
            job.deadline = time.monotonic() + job.budget
            worker.job = job

    def _receive(self, worker: _Worker) -> None:
        try:
            text = worker.conn.recv_bytes()
        except (EOFError, OSError):
            self._lost(worker)
            return
        self._handle(worker, text)

    def _handle(self, worker: _Worker, text: bytes) -> None:
        # a message is one line of JSON, and after an answer's header line its text
        header, _, answer_text = text.partition(b"\n")
        unreadable = None
        try:
            message = json.loads(header)
        except (ValueError, RecursionError) as e:
            unreadable = f"worker process {worker.process.pid} sent an unreadable answer: {e}"
            message = {"n": worker.job.number if worker.job else None}
        if not isinstance(message, dict):
            message = {}
        if message.get("ready"):
            for name, problem in message.get("warm", {}).items():
                if problem is not None:
                    log.warning("worker %d could not warm world %s: %s", worker.process.pid,
                                name, problem)
            worker.ready = True
            self._start_failures[worker.slot] = 0
            with self._changed:
                self._ready_count += 1
                self._changed.notify_all()
        elif worker.job is not None and message.get("n") == worker.job.number:
            if "work_s" in message:      # what is left of the request may take this long
                job = worker.job
                work = message["work_s"]
                planning = message.get("stage") == "plan"
                if (not job.fixed and not (job.given and planning)
                        and isinstance(work, (int, float)) and math.isfinite(work)):
                    now = time.monotonic()
                    if now + work > job.deadline:
                        job.budget += now + work - job.deadline
                        job.deadline = now + work
                return
            job, worker.job = worker.job, None
            summary = message.get("summary")
            if unreadable is not None:
                answer = _service_error(Status.INTERNAL_ERROR, unreadable)
            elif isinstance(summary, dict) and answer_text.lstrip().startswith(b"{"):
                answer = Answer(answer_text, summary)
            else:
                answer = _service_error(Status.INTERNAL_ERROR, f"worker process "
                                        f"{worker.process.pid} sent an answer without its "
                                        f"summary or text", job.payload)
            self._finish(job, answer)

    def _lost(self, worker: _Worker) -> None:
        """The worker's process exited: take any answer it sent last, answer its request
        INTERNAL_ERROR otherwise, and schedule a fresh worker."""
        with contextlib.suppress(EOFError, OSError):
            while worker.job is not None and worker.conn.poll(0):
                self._handle(worker, worker.conn.recv_bytes())
        self._discard(worker)
        code = worker.process.exitcode
        if worker.job is not None:
            log.warning("worker process %d died (exit code %s) running request %d",
                        worker.process.pid, code, worker.job.number)
            self._finish(worker.job, _service_error(
                Status.INTERNAL_ERROR, f"worker process {worker.process.pid} died (exit code "
                f"{code}) while running this request", worker.job.payload, code=MoveItCode.CRASH))
        elif not worker.ready:
            log.error("worker process %d died while starting (exit code %s)",
                      worker.process.pid, code)
            self._start_failed(worker.slot)
        else:
            log.warning("idle worker process %d died (exit code %s)", worker.process.pid, code)

    def _discard(self, worker: _Worker) -> None:
        """Kill and reap the worker's process and forget it."""
        worker.process.kill()
        worker.process.join(5.0)
        worker.conn.close()
        self._workers[worker.slot] = None
        if worker.ready:
            with self._changed:
                self._ready_count -= 1
                self._changed.notify_all()

    def _expire(self) -> None:
        """Answer TIMED_OUT the requests past their deadline, and kill their workers."""
        now = time.monotonic()
        for worker in list(self._workers):
            if worker is None or worker.job is None or worker.job.deadline > now:
                continue
            job, worker.job = worker.job, None
            log.warning("request %d passed its %.1f s deadline; killing worker process %d",
                        job.number, job.budget, worker.process.pid)
            self._finish(job, _service_error(
                Status.TIMED_OUT, f"no answer within the request's deadline of {job.budget:.1f} s; "
                f"worker process {worker.process.pid} was stopped", job.payload))
            self._discard(worker)

    def _restart(self) -> None:
        if self._closing:
            return
        now = time.monotonic()
        for slot, worker in enumerate(self._workers):
            if worker is None and now >= self._restart_at[slot]:
                self._start(slot)

    def _finish(self, job: _Job, answer: Answer) -> None:
        if job.answered:
            return
        job.answered = True
        with self._lock:
            self._outstanding -= 1
        self._replies.put((job.on_done, answer))

    def _fail_waiting(self, message: str) -> None:
        with self._lock:
            jobs, self._waiting = list(self._waiting), collections.deque()
        for job in jobs:
            self._finish(job, _service_error(Status.INTERNAL_ERROR, message, job.payload))

    def _shut_down(self) -> None:
        """Answer what is left, stop the workers (politely when idle), close the pipes."""
        with self._lock:
            self._closing = True
        self._fail_waiting("server shutting down")
        for worker in self._workers:
            if worker is not None and worker.job is not None:
                job, worker.job = worker.job, None
                self._finish(job, _service_error(
                    Status.INTERNAL_ERROR, "server shutting down: the request was still running "
                    "at the end of the shutdown timeout", job.payload))
                worker.process.kill()
            elif worker is not None and not worker.ready:   # still importing: no use waiting
                worker.process.kill()
            elif worker is not None:
                with contextlib.suppress(OSError):
                    worker.conn.send_bytes(_STOP)
        until = time.monotonic() + 2.0
        for worker in self._workers:
            if worker is not None:
                worker.process.join(max(0.0, until - time.monotonic()))
                if worker.process.is_alive():   # stuck
                    worker.process.kill()
                    worker.process.join(5.0)
                worker.conn.close()
        with self._changed:
            self._ready_count = 0
            self._changed.notify_all()
            os.close(self._wake_r)
            os.close(self._wake_w)

    def _reply_loop(self) -> None:
        while (item := self._replies.get()) is not None:
            on_done, answer = item
            try:
                on_done(answer)
            except Exception:  # noqa: BLE001 - a caller's callback must not stop the replies
                log.exception("a request's on_done callback raised")


def _budget(kind: str, payload: bytes, margin: float) -> float:
    """Seconds from dispatch to deadline, read leniently from the payload (defaults where
    absent or invalid; the pipeline reports those): its `deadline_s`, else
    `budget.planning_seconds` of planner.time_limit (capped at the options' maximum; twice
    for a planned pose goal) plus `margin`, at least 0. Without `deadline_s` the worker
    extends it by the work the trajectory asks for once that is known."""
    request = _decoded(payload)
    own = _own_deadline(request)
    if own is not None:
        return own
    limit = DEFAULT_TIME_LIMIT
    if isinstance(request, dict):
        planner = request.get("planner")
        value = planner.get("time_limit") if isinstance(planner, dict) else None
        if (isinstance(value, (int, float)) and not isinstance(value, bool)
                and math.isfinite(value) and value > 0):
            limit = min(float(value), MAX_TIME_LIMIT)
    goal = request.get("goal") if isinstance(request, dict) else None
    pose = kind == "plan" and isinstance(goal, dict) and "pose" in goal
    return max(0.0, planning_seconds(limit, pose) + margin)


def _decoded(payload: bytes):
    if len(payload) <= MAX_REQUEST_BYTES:
        with contextlib.suppress(ValueError, RecursionError):
            return json.loads(payload)
    return None


def _own_deadline(request) -> float | None:
    """A valid `deadline_s` of a decoded request, else None."""
    if not isinstance(request, dict):
        return None
    with contextlib.suppress(InvalidRequest):
        return deadline_of(request)
    return None


def _service_error(status: Status, message: str, payload: bytes | None = None, *,
                   code: MoveItCode | None = None) -> Answer:
    """An answer the pool itself gives (the worker gave none)."""
    return Answer.of({"id": None if payload is None else request_id_of(payload),
                      "status": status.value,
                      "error_code": int(STATUS_CODES[status] if code is None else code),
                      "stage": "service", "message": message})


@contextlib.contextmanager
def _sigint_blocked():
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


# -- the worker process -------------------------------------------------------------------

def _worker_main(conn: connection.Connection, warm: tuple[str, ...],
                 spare_core: bool = True) -> None:
    """Serve requests from the parent until it sends _STOP or goes away; spare_core: whether
    a simulation may take a second core (dynamics.two_halves.spare_core).

    Receives b"<number> <kind>\\n" + payload; sends JSON text {"n": number, "summary": {...}},
    a newline and the answer's JSON text (first {"ready": true, "warm": {world: null or the
    error}}, once the imports are done)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)   # the parent handles shutdown
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    from zenplan.dynamics import two_halves
    from zenplan.service.worker import answer, settle, warm_worlds

    two_halves.spare_core(spare_core)

    warmed = warm_worlds(warm)
    settle()
    conn.send_bytes(json.dumps({"ready": True, "warm": warmed}).encode())
    while True:
        try:
            message = conn.recv_bytes()
        except (EOFError, OSError):   # the parent is gone
            _exit()
        if message == _STOP:
            _exit()
        header, _, payload = message.partition(b"\n")
        number, kind = header.decode().split(" ")
        n = int(number)

        def on_work(seconds: float, stage: str) -> None:
            conn.send_bytes(json.dumps({"n": n, "work_s": seconds, "stage": stage}).encode())

        try:
            done = answer(kind, payload, on_work)
            conn.send_bytes(json.dumps({"n": n, "summary": done.summary}).encode() + b"\n"
                            + done.text)
        except OSError:
            _exit()


def _exit() -> None:
    """Leave at once: the worker holds nothing to clean up, and tearing down the interpreter
    (numba, pinocchio, OMPL modules) takes over a second."""
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)
