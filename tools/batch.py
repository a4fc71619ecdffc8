"""`zenplan batch`: run a problem set through zenplan servers (or in this process) and write
one JSON result line per problem.

    problems --> pending --dispatch--> {prefix}/worker/{id}/plan on the live server with the
       ^                               fewest of our requests in flight
       |                                    |
       +-- OVERLOADED, error reply, no reply, server gone (bounded attempts) --+
                                            |
                                   answer + "problem" --> RESULTS.jsonl (append, flush)

Live servers come from their liveliness tokens `{prefix}/workers/{id}`: a query at start, then
a subscriber that adds servers as they appear and takes them away (resubmitting what they
had in flight) as they vanish. Zenoh does no load balancing; spreading is done here.

Every problem gets exactly one result line: the server's answer with "problem" (the batch's
id for it) and "batch" (attempts, wall_ms, failures) added, or, after MAX_ATTEMPTS failed sends,
an INTERNAL_ERROR line of stage "batch" saying why no server answered. OVERLOADED answers
have their own, larger bound: a busy server is working, and the retry backs off.
"""

from __future__ import annotations

import collections
import enum
import json
import math
import multiprocessing
import queue
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TextIO

import numpy as np

from zenplan import jsonio
from zenplan.errors import InvalidRequest, MoveItCode, Status, ZenplanError
from zenplan.request import request_id_of
from zenplan.response import STAGES
from zenplan.service.retry import Backoff
from zenplan.service.transport import DEFAULT_PREFIX
from zenplan.tools.problems import Problem
from zenplan.tools.progress import Progress

MAX_ATTEMPTS = 5           # failed sends of a problem before its result is "no server answered"
DISCOVERY_WAIT = 3.0       # s a fresh session waits to learn the live servers
REGAIN_WAIT = 10.0         # s with no live server mid-batch before giving up
COOL_DOWN = 1.0            # s after a failed send that its server is passed over for others
LOCAL_SERVER = "local"     # served_by of answers computed in this process
BACKOFF = Backoff()        # pauses before re-sending after an OVERLOADED or error reply


class NoServer(ZenplanError):
    """No zenplan server is reachable (at start, or none came back after all went away)."""

    status = Status.INTERNAL_ERROR


@dataclass(frozen=True)
class BatchOptions:
    """How to run a batch.

    connect: Zenoh endpoints (remote mode); local: plan in this process instead; jobs:
    requests in flight (remote; None: 2 per live server) or processes (local; None: 1);
    timeout: s to wait for one answer; resume: skip problems already in the output.
    """

    connect: tuple[str, ...] = ()
    local: bool = False
    jobs: int | None = None
    resume: bool = False
    prefix: str = DEFAULT_PREFIX
    timeout: float = 120.0
    max_attempts: int = MAX_ATTEMPTS

    def __post_init__(self):
        if self.local == bool(self.connect):
            raise InvalidRequest("give either endpoints to connect to or local, not both or "
                                 "neither", field="connect")
        if self.jobs is not None and self.jobs < 1:
            raise InvalidRequest(f"jobs must be >= 1, got {self.jobs}", field="jobs")
        if not self.timeout > 0:
            raise InvalidRequest(f"timeout must be > 0 s, got {self.timeout}", field="timeout")
        if self.max_attempts < 1:
            raise InvalidRequest(f"max_attempts must be >= 1, got {self.max_attempts}",
                                 field="max_attempts")


@dataclass
class BatchReport:
    """What a batch run did. `results` holds, per result line written in this run, its
    status, server, stage timings (ms) and wall time (ms); complete: every problem of the
    batch has a result line in the output."""

    total: int
    skipped: int
    results: list[dict] = field(default_factory=list)
    elapsed: float = 0.0          # s
    retries: int = 0
    complete: bool = False
    message: str = ""


# ---------------------------------------------------------------------------- output

class ResultFile:
    """The JSONL output: one line per answer, appended and flushed as each completes."""

    def __init__(self, path: Path, *, resume: bool):
        self.path = path
        self.done: set[str] = set()
        if path.exists() and path.stat().st_size > 0:
            if not resume:
                raise InvalidRequest(f"{path} already exists: pass --resume to continue it, "
                                     f"or remove it", field="output")
            self.done = self._read_done()
        path.parent.mkdir(parents=True, exist_ok=True)
        self._file = path.open("a", encoding="utf-8")

    def _read_done(self) -> set[str]:
        """Ids of the result lines already written; an unfinished last line (a run
        interrupted mid-write) is cut off."""
        raw = self.path.read_bytes()
        done, keep = set(), 0
        for line in raw.splitlines(keepends=True):
            try:
                result = json.loads(line)
            except ValueError:
                result = None
            if not line.endswith(b"\n") and result is None:
                break
            keep += len(line)
            if isinstance(result, dict) and isinstance(result.get("problem"), str):
                done.add(result["problem"])
        with self.path.open("r+b") as f:
            f.truncate(keep)
            if keep and raw[keep - 1:keep] != b"\n":
                f.seek(keep)
                f.write(b"\n")
        return done

    def write(self, result: dict) -> None:
        self._file.write(jsonio.dumps(result).decode() + "\n")
        self._file.flush()

    def close(self) -> None:
        self._file.close()


# ---------------------------------------------------------------------------- running

def run_batch(problems: list[Problem], output: Path, options: BatchOptions, *,
              progress: TextIO | None = sys.stderr) -> BatchReport:
    """Run `problems` (skipping, with options.resume, those already in `output`), appending
    a result line to `output` for each. Raises NoServer when no server is reachable at the
    start; if every server goes away for good mid-batch the report is incomplete."""
    results = ResultFile(output, resume=options.resume)
    todo = [p for p in problems if p.id not in results.done]
    report = BatchReport(total=len(problems), skipped=len(problems) - len(todo))
    meter = Progress("batch", len(todo), stream=progress) if progress is not None and todo else None
    if meter is not None:
        meter.show()
    t0 = time.monotonic()

    def record(problem: Problem, answer: dict, batch_info: dict) -> None:
        answer["problem"] = problem.id
        answer["batch"] = batch_info
        results.write(answer)
        report.results.append({"status": answer.get("status"),
                               "served_by": answer.get("served_by"),
                               "timings_ms": answer.get("timings_ms") or {},
                               "wall_ms": batch_info["wall_ms"]})
        if meter is not None:
            meter.advance(f"{report.retries} resubmitted" if report.retries else "")

    try:
        if options.local and todo:
            _run_local(todo, options.jobs or 1, record)
        elif todo:
            _Dispatcher(options, report).run(todo, record)
        report.complete = len(report.results) == len(todo)
    finally:
        results.close()
        report.elapsed = time.monotonic() - t0
        if meter is not None and meter.done < meter.total:
            meter.show(final=True)      # interrupted or incomplete: the last line stays
    return report


def _local_answer(payload: bytes) -> tuple[dict, float]:
    """The pipeline's answer for one payload and its wall time (ms); top level, so that a
    process pool can run it."""
    from zenplan.service.worker import answer

    t0 = time.perf_counter()
    out = answer("plan", payload)
    return out, (time.perf_counter() - t0) * 1e3


def _run_local(todo: list[Problem], jobs: int,
               record: Callable[[Problem, dict, dict], None]) -> None:
    """In this process, or in `jobs` worker processes forked from it once it has answered
    the first problem: the workers start with the modules imported and numba's kernels
    loaded (spawned ones spent ~3 s each on that before their first answer, which cost a
    sixth of the second job's throughput on 100 problems)."""
    def done(problem, out, wall_ms):
        out = dict(out)          # the Answer decoded: the result line adds to it
        out.setdefault("served_by", LOCAL_SERVER)
        record(problem, out, {"attempts": 1, "wall_ms": round(wall_ms, 3)})

    from zenplan.service.worker import settle

    first, rest = todo[0], todo[1:]
    done(first, *_local_answer(first.payload))
    settle()              # what the first answer loaded, kept for the batch (and the forks)
    if jobs == 1 or not rest or "fork" not in multiprocessing.get_all_start_methods():
        for problem in rest:
            done(problem, *_local_answer(problem.payload))
        return
    import concurrent.futures

    with concurrent.futures.ProcessPoolExecutor(
            jobs, mp_context=multiprocessing.get_context("fork")) as pool:
        futures = {pool.submit(_local_answer, p.payload): p for p in rest}
        try:
            for future in concurrent.futures.as_completed(futures):
                done(futures[future], *future.result())
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            raise


class Failure(enum.Enum):
    """Why a send of a problem to a server gave no answer."""

    OVERLOADED = "overloaded"   # the server's queue was full
    TIMEOUT = "timeout"         # no answer in time; the server may still be working on it
    NO_REPLY = "no reply"       # the query ended without a reply (no such queryable any more)
    ERROR = "error"             # an error reply, or a reply that is not a JSON object
    GONE = "gone"               # the server's liveliness token went away


@dataclass(eq=False)
class _Task:
    """One problem from its first send until its result line."""

    problem: Problem
    failures: list[dict] = field(default_factory=list)   # {"server", "kind", "error"} per send
    tried: set[str] = field(default_factory=set)
    exclude: set[str] = field(default_factory=set)       # servers it timed out on
    first_sent: float | None = None                      # time.monotonic() s
    not_before: float = 0.0                              # time.monotonic() s
    current: _Attempt | None = None
    finished: bool = False


@dataclass(eq=False)
class _Attempt:
    """One send of a task to one server; `replies` are filled by Zenoh's callback thread as
    (ok payload bytes, None) or (None, error text)."""

    task: _Task
    server: str
    replies: list[tuple[bytes | None, str | None]] = field(default_factory=list)


class _Dispatcher:
    """The remote mode: one thread owns all state and reacts to events that Zenoh's
    callbacks put on a queue (a send is complete, a server appeared or went away)."""

    def __init__(self, options: BatchOptions, report: BatchReport):
        self.options = options
        self.report = report
        self.events: queue.Queue = queue.Queue()
        self.live: set[str] = set()
        self.in_flight: dict[str, set[_Attempt]] = collections.defaultdict(set)
        self.sent: collections.Counter = collections.Counter()
        self.cool_until: dict[str, float] = {}   # server -> time.monotonic() s
        self.cap: dict[str, float] = {}          # server -> our sends it takes, after OVERLOADED
        self.pending: collections.deque[_Task] = collections.deque()
        self.left = 0                            # tasks without a result line

    def run(self, todo: list[Problem], record: Callable[[Problem, dict, dict], None]) -> None:
        import zenoh

        from zenplan.service.transport import session_config

        self.record = record
        self.pending.extend(_Task(p) for p in todo)
        self.left = len(todo)
        tokens = f"{self.options.prefix}/workers/*"
        with zenoh.open(session_config(connect=list(self.options.connect))) as session:
            self.session = session
            subscriber = session.liveliness().declare_subscriber(tokens, self._on_token)
            try:
                self._discover(tokens)
                lonely_since = None
                while self.left:
                    self._dispatch()
                    now = time.monotonic()
                    if self.live:
                        lonely_since = None
                    elif lonely_since is None:
                        lonely_since = now
                    elif now - lonely_since > REGAIN_WAIT:
                        self.report.message = (f"every zenplan server went away and none came "
                                               f"back within {REGAIN_WAIT:.0f} s; {self.left} "
                                               f"problems have no result line (run again with "
                                               f"--resume)")
                        return
                    try:
                        self._handle(self.events.get(timeout=self._wait()))
                    except queue.Empty:
                        pass
            finally:
                subscriber.undeclare()

    def _discover(self, tokens: str) -> None:
        """The servers alive now; a fresh session needs a moment to learn them."""
        deadline = time.monotonic() + DISCOVERY_WAIT
        while True:
            for reply in self.session.liveliness().get(tokens, timeout=1.0):
                if reply.ok is not None:
                    self.live.add(str(reply.ok.key_expr).rsplit("/", 1)[-1])
            if self.live or time.monotonic() > deadline:
                break
            time.sleep(0.1)
        if not self.live:
            raise NoServer(f"no zenplan server (liveliness {tokens}) is reachable via "
                           f"{', '.join(self.options.connect)} within {DISCOVERY_WAIT:.0f} s")

    def _on_token(self, sample) -> None:
        import zenoh

        server = str(sample.key_expr).rsplit("/", 1)[-1]
        self.events.put(("gone" if sample.kind == zenoh.SampleKind.DELETE else "live", server))

    def _wait(self) -> float:
        """s until the next thing to do without an event: a backed-off retry, or checking
        whether a server came back."""
        now = time.monotonic()
        later = min((t.not_before for t in self.pending if t.not_before > now), default=math.inf)
        return min(0.5, max(0.01, later - now))

    def _limit(self) -> int:
        return self.options.jobs or 2 * len(self.live)

    def _dispatch(self) -> None:
        """Send pending tasks while fewer than the limit are in flight: each to the live
        server with the fewest in flight (among those below the cap an OVERLOADED answer set
        and those it has not timed out on), preferring servers that have not failed a send
        in the last COOL_DOWN s, then servers the task has not been sent to."""
        now = time.monotonic()
        waiting = collections.deque()
        while self.pending and sum(map(len, self.in_flight.values())) < self._limit():
            open_ = [s for s in self.live if len(self.in_flight[s]) < self.cap.get(s, math.inf)]
            if not open_:
                break
            task = self.pending.popleft()
            if task.finished:     # answered by a send thought lost while this one waited
                continue
            allowed = [s for s in open_ if s not in task.exclude]
            if task.not_before > now or not allowed:
                waiting.append(task)
                continue
            server = min(allowed, key=lambda s: (self.cool_until.get(s, 0.0) > now,
                                                 len(self.in_flight[s]), s in task.tried,
                                                 self.sent[s], s))
            self._send(task, server)
        self.pending.extendleft(reversed(waiting))

    def _send(self, task: _Task, server: str) -> None:
        import zenoh

        attempt = _Attempt(task, server)
        task.current = attempt
        task.tried.add(server)
        if task.first_sent is None:
            task.first_sent = time.monotonic()
        self.in_flight[server].add(attempt)
        self.sent[server] += 1

        def on_reply(reply) -> None:
            if reply.ok is not None:
                attempt.replies.append((reply.ok.payload.to_bytes(), None))
            else:
                attempt.replies.append((None, reply.err.payload.to_string()))

        handler = zenoh.handlers.Callback(on_reply, lambda: self.events.put(("done", attempt)))
        try:
            self.session.get(f"{self.options.prefix}/worker/{server}/plan", handler,
                             payload=task.problem.payload, timeout=self.options.timeout)
        except zenoh.ZError as e:
            attempt.replies.append((None, f"zenoh error: {e}"))
            self.events.put(("done", attempt))

    def _handle(self, event: tuple) -> None:
        kind, value = event
        if kind == "live":
            self.live.add(value)
        elif kind == "gone":
            self.live.discard(value)
            self.cap.pop(value, None)
            for attempt in self.in_flight.pop(value, set()):
                if attempt.task.current is attempt and not attempt.task.finished:
                    self._failed(attempt, Failure.GONE, f"server {value} went away")
            for task in self.pending:      # a task that timed out on every live server
                self._give_up_if_stuck(task)
        else:
            self._done(value)

    def _done(self, attempt: _Attempt) -> None:
        """A send is complete: record its answer, or send the task again."""
        server, task = attempt.server, attempt.task
        self.in_flight[server].discard(attempt)
        answer, failure, error = _outcome(attempt.replies, self.options.timeout)
        if answer is not None and server in self.cap:
            self.cap[server] += 1 / self.cap[server]      # additive increase, per cap answers
            if self.cap[server] > self._limit():
                del self.cap[server]
        elif failure is Failure.OVERLOADED and server in self.live:
            # send it no more than it holds of ours now
            self.cap[server] = max(1, len(self.in_flight[server]))
        if task.finished:
            return
        if answer is not None:
            task.finished = True
            self.left -= 1
            wall_ms = (time.monotonic() - task.first_sent) * 1e3
            info = {"attempts": len(task.failures) + 1, "wall_ms": round(wall_ms, 3)}
            if task.failures:
                info["failures"] = task.failures
            self.record(task.problem, answer, info)
        elif task.current is attempt:     # else a stale send, superseded when its server went
            self._failed(attempt, failure, error)

    def _failed(self, attempt: _Attempt, failure: Failure, error: str) -> None:
        """Send the task again (after a pause, doubling per failure, unless the failure says
        where it can go at once), or give up on it after max_attempts failed sends,
        BACKOFF.attempts busy answers, or timeouts on every live server."""
        task, server = attempt.task, attempt.server
        task.failures.append({"server": server, "kind": failure.value, "error": error})
        task.current = None
        self.cool_until[server] = time.monotonic() + COOL_DOWN
        if failure is Failure.TIMEOUT:
            task.exclude.add(server)      # it is still working on it
        n = len(task.failures)
        busy = sum(f["kind"] == Failure.OVERLOADED.value for f in task.failures)
        if n - busy >= self.options.max_attempts or busy >= BACKOFF.attempts:
            self._give_up(task)
            return
        self._give_up_if_stuck(task)
        if task.finished:
            return
        self.report.retries += 1
        # no reply: its server is most likely going away, which its token will say shortly
        pause = failure in (Failure.ERROR, Failure.NO_REPLY) or (
            failure is Failure.OVERLOADED and not self.in_flight[server])   # busy with others
        if pause:
            task.not_before = time.monotonic() + BACKOFF.delay(n)
        self.pending.appendleft(task)

    def _give_up_if_stuck(self, task: _Task) -> None:
        """Give up on a task that timed out on every live server."""
        if not task.finished and self.live and self.live <= task.exclude:
            self._give_up(task)

    def _give_up(self, task: _Task) -> None:
        """The result line of a task no server answered."""
        task.finished = True
        self.left -= 1
        n = len(task.failures)
        wall_ms = (time.monotonic() - task.first_sent) * 1e3
        last = "; ".join(f"{f['server']}: {f['error']}" for f in task.failures[-3:])
        self.record(task.problem, {
            "id": request_id_of(task.problem.payload), "status": Status.INTERNAL_ERROR.value,
            "error_code": int(MoveItCode.COMMUNICATION_FAILURE),
            "stage": "batch", "message": f"no server answered after {n} attempts ({last})",
            "timings_ms": {}},
            {"attempts": n, "wall_ms": round(wall_ms, 3), "failures": task.failures})


def _outcome(replies: list[tuple[bytes | None, str | None]],
             timeout: float) -> tuple[dict | None, Failure | None, str]:
    """The answer in a send's replies, or None, the kind of failure and what it was."""
    if not replies:
        return None, Failure.NO_REPLY, "no reply"
    body, error = replies[0]
    if body is None:
        if error.strip().lower() == "timeout":
            return None, Failure.TIMEOUT, f"no answer within {timeout:g} s"
        return None, Failure.ERROR, f"error reply: {error[:200]}"
    try:
        answer = jsonio.loads(body)
    except ValueError:
        return None, Failure.ERROR, f"reply is not JSON: {body[:100]!r}"
    if not isinstance(answer, dict):
        return None, Failure.ERROR, f"reply is not a JSON object: {body[:100]!r}"
    if answer.get("status") == Status.OVERLOADED.value:
        return None, Failure.OVERLOADED, "overloaded"
    return answer, None, ""


# ---------------------------------------------------------------------------- summary

def summary(report: BatchReport, output: Path) -> str:
    """The table printed after a batch: status and server counts, median and p95 of each
    stage's time and of the wall time (ms)."""
    rows = report.results
    rate = len(rows) / report.elapsed if report.elapsed > 0 else 0.0
    lines = [f"{report.total} problems: {len(rows)} results written to {output} in "
             f"{report.elapsed:.1f} s ({rate:.1f}/s)"
             + (f", {report.skipped} already there" if report.skipped else "")
             + (f", {report.retries} sends retried" if report.retries else "")]
    if report.message:
        lines.append(report.message)
    if not rows:
        return "\n".join(lines)

    def counts(title: str, values: list) -> None:
        table = collections.Counter(values).most_common()
        width = max(len(title), *(len(str(k)) for k, _ in table))
        lines.append("")
        lines.append(f"{title:<{width}}  {'count':>6}")
        lines.extend(f"{str(k):<{width}}  {n:>6}" for k, n in table)

    counts("status", [r["status"] for r in rows])
    counts("server", [r["served_by"] or "-" for r in rows])
    stages = [*STAGES, "total"]
    stages += sorted({k for r in rows for k in r["timings_ms"]} - set(stages))
    series = [(s, [r["timings_ms"][s] for r in rows if isinstance(r["timings_ms"].get(s),
                                                                   (int, float))])
              for s in stages]
    series.append(("wall", [r["wall_ms"] for r in rows]))
    lines.append("")
    lines.append(f"{'ms':<9}  {'n':>5}  {'median':>9}  {'p95':>9}")
    for name, values in series:
        if values:
            median, p95 = np.percentile(values, [50, 95])
            lines.append(f"{name:<9}  {len(values):>5}  {median:>9.1f}  {p95:>9.1f}")
    return "\n".join(lines)
