"""The worker pool with real worker processes running the real pipeline."""

import json
import multiprocessing
import os
import signal
import threading
import time
from pathlib import Path

import pytest

from zenplan.errors import Status
from zenplan.service.pool import WorkerPool, _budget

from support import wait_until

pytestmark = pytest.mark.slow   # starts worker processes

REQUEST = {"world": "planar2r_wall", "start": "start", "goal": "goal"}
WARM = ("planar2r_wall",)
STARTUP = 90.0   # s: a fresh worker imports numba-compiled code; the machine may be busy


def body(request_id: str | None = None, **planner) -> bytes:
    """A plan request on the 2R wall world, with these planner options."""
    request = dict(REQUEST, planner=planner) if planner else dict(REQUEST)
    if request_id is not None:
        request["id"] = request_id
    return json.dumps(request).encode()


class Reply:
    """An on_done callback that records every answer it is given."""

    def __init__(self):
        self.answers: list[dict] = []
        self._done = threading.Event()

    def __call__(self, answer: dict) -> None:
        self.answers.append(answer)
        self._done.set()

    def result(self, timeout: float = 30.0) -> dict:
        assert self._done.wait(timeout), "no answer"
        return self.answers[0]


def submit(pool: WorkerPool, payload: bytes, kind: str = "plan", **kw) -> Reply:
    reply = Reply()
    assert pool.submit(kind, payload, reply, **kw)
    return reply


def gone(pid: int) -> bool:
    """The process has exited and been reaped."""
    return not Path(f"/proc/{pid}").exists()


def closed_cleanly(pool: WorkerPool, pids: list[int]) -> None:
    pool.close()
    assert all(gone(pid) for pid in pids)
    assert not {p.pid for p in multiprocessing.active_children()} & set(pids)


@pytest.fixture(scope="module")
def pool2():
    pool = WorkerPool(2, warm=WARM)
    assert pool.wait_ready(STARTUP)
    yield pool
    closed_cleanly(pool, pool.pids())


@pytest.fixture(scope="module")
def pool1():
    pool = WorkerPool(1, max_queue=1, warm=WARM)
    assert pool.wait_ready(STARTUP)
    yield pool
    closed_cleanly(pool, pool.pids())


def test_plan_and_check_answered_by_the_pipeline(pool2):
    assert pool2.workers == 2 and len(pool2.pids()) == 2
    plan = submit(pool2, body("p-1"))
    malformed = submit(pool2, b'{"world": ')
    check = submit(pool2, body("c-1"), kind="check")
    answer = plan.result()
    assert answer["status"] == Status.SUCCESS.value, answer["message"]
    assert answer["id"] == "p-1" and len(answer["trajectory"]["t"]) > 1
    assert malformed.result()["status"] == Status.INVALID_REQUEST.value
    assert check.result()["status"] == Status.SUCCESS.value and check.result()["id"] == "c-1"
    assert check.result()["start"]["valid"]
    assert pool2.depth() == 0
    assert [len(r.answers) for r in (plan, malformed, check)] == [1, 1, 1]


def test_two_workers_plan_concurrently(pool2):
    # rrtstar uses its whole 1 s time limit: one request after the other would take at
    # least the sum of the two requests' own run times
    t0 = time.monotonic()
    replies = [submit(pool2, body(f"c-{k}", type="rrtstar", time_limit=1.0)) for k in range(2)]
    answers = [r.result() for r in replies]
    elapsed = time.monotonic() - t0
    assert [a["status"] for a in answers] == [Status.SUCCESS.value] * 2
    assert all(a["planner_stats"]["planning_time_s"] >= 0.9 for a in answers)
    serial = sum(a["timings_ms"]["total"] for a in answers) / 1e3
    assert elapsed < serial - 0.5, f"{elapsed:.2f} s for two requests of {serial:.2f} s in all"


def test_a_raising_callback_does_not_stop_the_pool(pool2):
    def on_done(answer):
        raise RuntimeError("caller bug")

    assert pool2.submit("plan", body(), on_done)
    assert submit(pool2, body()).result()["status"] == Status.SUCCESS.value


def test_workers_ignore_sigint(pool2):
    pids = pool2.pids()
    for pid in pids:
        os.kill(pid, signal.SIGINT)   # what a Ctrl-C in the server's terminal sends them
    assert submit(pool2, body()).result()["status"] == Status.SUCCESS.value
    assert pool2.pids() == pids and not any(gone(pid) for pid in pids)


def test_overload_refused_while_a_long_request_runs(pool1):
    running = submit(pool1, body("long", type="rrtstar", time_limit=1.0))
    refused = Reply()
    assert not pool1.submit("plan", body("extra"), refused)
    assert pool1.depth() == 1
    assert running.result()["status"] == Status.SUCCESS.value
    assert refused.answers == []
    assert pool1.depth() == 0
    assert submit(pool1, body()).result()["status"] == Status.SUCCESS.value


def test_killed_worker_answers_internal_error_and_is_replaced(pool1):
    [pid] = pool1.pids()
    doomed = submit(pool1, body("doomed", type="rrtstar", time_limit=3.0))
    wait_until(lambda: pool1.running() == 1, what="the worker running it")
    os.kill(pid, signal.SIGKILL)
    answer = doomed.result(10.0)
    assert answer["status"] == Status.INTERNAL_ERROR.value and answer["stage"] == "service"
    assert answer["id"] == "doomed"
    assert f"worker process {pid} died (exit code -9)" in answer["message"]
    after = submit(pool1, body("after")).result(STARTUP)
    assert after["status"] == Status.SUCCESS.value
    assert pool1.pids() != [pid] and gone(pid)


def test_request_past_its_deadline_times_out_and_the_worker_is_replaced(pool1):
    [pid] = pool1.pids()
    t0 = time.monotonic()
    late = submit(pool1, body("late", type="rrtstar", time_limit=6.0), deadline=0.5)
    answer = late.result(10.0)
    assert time.monotonic() - t0 < 4.0  # well before the planner's own 6 s, with room for load
    assert answer["status"] == Status.TIMED_OUT.value and answer["stage"] == "service"
    assert answer["id"] == "late" and f"worker process {pid} was stopped" in answer["message"]
    assert submit(pool1, body("next")).result(STARTUP)["status"] == Status.SUCCESS.value
    assert pool1.pids() != [pid] and gone(pid)


def test_a_long_trajectory_gets_the_time_its_work_asks_for(pool1):
    """A 0.5 s budget covers loading and planning only; the worker reports the work a 1000 s
    trajectory asks for (1M verified samples, 1M simulation steps: about 2 s here, well
    over 0.5 s on a machine twice as fast), and the deadline grows by it."""
    request = json.dumps({**REQUEST, "id": "long", "timing": {"duration": 1000.0}}).encode()
    t0 = time.monotonic()
    answer = submit(pool1, request, deadline=0.5).result(180.0)
    assert answer["status"] == Status.SUCCESS.value, answer["message"]
    assert answer["trajectory"]["t"][-1] == pytest.approx(1000.0)
    assert time.monotonic() - t0 > 0.5


def test_deadline_s_is_the_whole_deadline(pool1):
    [pid] = pool1.pids()
    request = json.dumps({**REQUEST, "id": "own", "deadline_s": 0.5,
                          "planner": {"type": "rrtstar", "time_limit": 3.0}}).encode()
    t0 = time.monotonic()
    answer = submit(pool1, request).result(10.0)
    assert time.monotonic() - t0 < 1.8
    assert answer["status"] == Status.TIMED_OUT.value and "0.5 s" in answer["message"]
    assert submit(pool1, body("next")).result(STARTUP)["status"] == Status.SUCCESS.value
    assert gone(pid)


def test_deadline_is_time_limit_plus_margin():
    assert _budget("plan", body(type="rrtstar", time_limit=2.0), 5.0) == 7.0
    assert _budget("plan", body(), 5.0) == 10.0                          # default 5 s limit
    assert _budget("plan", b"not json", 1.0) == 6.0
    assert _budget("plan", body(time_limit="soon"), 1.0) == 6.0
    assert _budget("plan", body(time_limit=1e9), 0.0) == 600.0           # capped
    assert _budget("plan", body(time_limit=2.0), -3.0) == 0.0
    pose = json.dumps(dict(REQUEST, goal={"pose": {}}, planner={"time_limit": 1.0})).encode()
    assert _budget("plan", pose, 0.5) == 2.5                             # IK, then planning
    assert _budget("check", pose, 0.5) == 1.5
    assert _budget("plan", json.dumps({**REQUEST, "deadline_s": 42.0}).encode(), 5.0) == 42.0
    assert _budget("plan", json.dumps({**REQUEST, "deadline_s": -1}).encode(), 5.0) == 10.0


def test_close_answers_everything_and_leaves_no_process():
    pool = WorkerPool(1, warm=WARM)
    assert pool.wait_ready(STARTUP)
    pids = pool.pids()
    running = submit(pool, body("running", type="rrtstar", time_limit=3.0))
    wait_until(lambda: pool.running() == 1, what="the worker running it")
    waiting = [submit(pool, body(f"w-{k}")) for k in range(2)]
    pool.close(timeout=0.5)
    answer = running.result(1.0)
    assert answer["status"] == Status.INTERNAL_ERROR.value and "shutting down" in answer["message"]
    for reply in waiting:
        assert reply.result(1.0)["status"] == Status.INTERNAL_ERROR.value
        assert reply.answers[0]["message"] == "server shutting down"
    assert [len(r.answers) for r in (running, *waiting)] == [1, 1, 1]
    assert all(gone(pid) for pid in pids)
    assert not {p.pid for p in multiprocessing.active_children()} & set(pids)
    assert not pool.submit("plan", body(), Reply())
    pool.close()   # idempotent
    with WorkerPool(1) as pool:   # context manager; closing while still starting
        pids = pool.pids()
    assert all(gone(pid) for pid in pids)
