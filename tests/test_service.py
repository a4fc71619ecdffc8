"""The Zenoh service against real `zenplan serve` processes on loopback (scouting off): its
keys, limits and robustness, and the same answers in-process and over Zenoh from the CLI."""

import contextlib
import json
import random
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import jsonschema
import pytest
import zenoh

from zenplan.response import response_schema
from zenplan.service.client import request
from zenplan.service.transport import session_config

from support import ROOT, Server, free_endpoint, wait_until

pytestmark = pytest.mark.slow   # starts servers

GOOD = {"world": "planar2r_wall", "start": "start", "goal": "goal", "planner": {"seed": 5}}
STRUCTURED = {"id", "status", "message"}


@pytest.fixture(scope="module")
def server():
    s = Server("--workers", "0", "--world-dir", str(ROOT / "tests")).ready()
    yield s
    assert s.stop() == 0


@contextlib.contextmanager
def connected(endpoint: str):
    """A session to `endpoint` once it has learnt the server's queryables."""
    with zenoh.open(session_config(connect=[endpoint])) as s:
        wait_until(lambda: list(s.get("zenplan/health", timeout=2.0)), what="a health answer")
        yield s


@pytest.fixture(scope="module")
def session(server):
    with connected(server.endpoint) as s:
        yield s


def get(session, key: str, payload: bytes | None = None, timeout: float = 30.0) -> dict:
    replies = list(session.get(key, payload=payload, timeout=timeout))
    assert replies, f"no reply on {key}"
    assert replies[0].ok is not None, replies[0].err.payload.to_string()
    return json.loads(replies[0].ok.payload.to_bytes())


def test_health_worlds_and_liveliness(server, session):
    health = get(session, "zenplan/health")
    assert health["status"] == "ok" and health["server"] == server.id
    assert health["queue_depth"] == 0 and health["version"]
    worlds = {w["name"]: w for w in get(session, "zenplan/worlds")["worlds"]}
    assert [j["name"] for j in worlds["planar2r_wall"]["joints"]] == ["joint1", "joint2"]
    assert "arm7_table" in worlds
    tokens = [str(r.ok.key_expr) for r in session.liveliness().get("zenplan/workers/*", timeout=5)]
    assert f"zenplan/workers/{server.id}" in tokens


def test_answers_carry_provenance_and_the_server(server, session):
    out = get(session, "zenplan/plan", json.dumps(GOOD).encode())
    assert out["status"] == "SUCCESS", out["message"]
    assert out["served_by"] == server.id
    prov = out["provenance"]
    assert prov["seed"] == 5 and len(prov["world_hash"]) == 16
    assert set(prov) >= {"zenplan", "ompl", "fcl", "pinocchio", "toppra", "ruckig"}
    own = get(session, f"zenplan/worker/{server.id}/plan", json.dumps(GOOD).encode())
    assert own["path"] == out["path"]    # same seed, same path, on the server's own key


def test_files_outside_the_world_directories_are_refused(session, tmp_path):
    outside = tmp_path / "w.toml"
    shutil.copy(ROOT / "worlds" / "data" / "planar2r_wall.toml", outside)
    for world, field in ((str(outside), "world"), ("../../../etc/passwd", "world"),
                         ({"urdf": "/etc/passwd"}, "world.urdf")):
        out = get(session, "zenplan/plan", json.dumps({**GOOD, "world": world}).encode())
        assert out["status"] == "INVALID_REQUEST" and out["field"] == field, out
        assert out["stage"] == "load"


def test_errors_name_their_stage(session):
    out = get(session, "zenplan/plan", json.dumps({**GOOD, "start": [9.0, 9.0]}).encode())
    assert out["status"] == "INVALID_START" and out["stage"] == "load"
    assert out["detail"] == {"field": "start"}


def _mutations(rng: random.Random) -> list[bytes]:
    good = json.dumps(GOOD)
    out = [b"", b"{", b"null", b"[]", b"\xff\xfe", b'{"world": 1}', b'{"world": "../../etc"}',
           b'{"world": "planar2r_wall", "start": [NaN, 0], "goal": "goal"}',
           json.dumps({**GOOD, "start": [0.0] * 100000}).encode(),
           json.dumps({**GOOD, "planner": {"time_limit": -1}}).encode(),
           json.dumps({**GOOD, "planner": {"type": "nope"}}).encode(),
           json.dumps({**GOOD, "world": {"urdf": "../" * 20 + "etc/passwd"}}).encode(),
           b"x" * (2 << 20)]
    values = [None, True, -1, 1e308, "x", [], {}, [1, 2, 3], "../../etc/passwd"]
    while len(out) < 1000:
        kind = rng.randrange(4)
        if kind == 0:      # random bytes
            out.append(bytes(rng.randrange(256) for _ in range(rng.randrange(1, 200))))
        elif kind == 1:    # truncated JSON
            out.append(good[: rng.randrange(1, len(good))].encode())
        elif kind == 2:    # a field replaced by a wrong value
            body = json.loads(good)
            key = rng.choice(["world", "start", "goal", "planner", "timing", "id", "extra"])
            body[key] = rng.choice(values)
            out.append(json.dumps(body).encode())
        else:              # a byte flipped
            raw = bytearray(good.encode())
            raw[rng.randrange(len(raw))] = rng.randrange(256)
            out.append(bytes(raw))
    return out


def test_fuzz_every_payload_gets_a_structured_answer(session):
    rng = random.Random(7)
    statuses = {}
    for payload in _mutations(rng):
        out = get(session, "zenplan/plan", payload, timeout=30)
        assert STRUCTURED <= set(out), out
        assert "Traceback" not in out["message"]
        statuses[out["status"]] = statuses.get(out["status"], 0) + 1
    assert statuses.get("INVALID_REQUEST", 0) > 500
    assert "INTERNAL_ERROR" not in statuses, statuses
    assert get(session, "zenplan/health")["status"] == "ok"
    assert get(session, "zenplan/plan", json.dumps(GOOD).encode())["status"] == "SUCCESS"


def test_a_full_queue_answers_overloaded_at_once():
    server = Server("--workers", "0", "--max-queue", "1").ready()
    try:
        with connected(server.endpoint) as s:
            slow = json.dumps({**GOOD, "planner": {"type": "rrtstar", "time_limit": 2.0}}).encode()
            first = threading.Thread(target=lambda: get(s, "zenplan/plan", slow))
            first.start()
            wait_until(lambda: get(s, "zenplan/health")["running"] == 1, what="the slow request running")
            t0 = time.monotonic()
            out = get(s, "zenplan/plan", json.dumps(GOOD).encode())
            assert out["status"] == "OVERLOADED" and time.monotonic() - t0 < 1.0
            jsonschema.Draft202012Validator(response_schema()).validate(out)
            first.join()
            assert get(s, "zenplan/plan", json.dumps(GOOD).encode())["status"] == "SUCCESS"
    finally:
        assert server.stop() == 0


def _rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    raise AssertionError("no VmRSS")


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="needs /proc for RSS")
def test_soak_keeps_resident_memory_flat(server, session):
    """2000 small requests (start/goal checks, requests failing validation, and every 20th a
    full plan): resident memory after them stays within 50 MB of where it was after 100."""
    check = json.dumps({**GOOD, "id": "soak"}).encode()
    invalid = json.dumps({**GOOD, "start": [9.0, 9.0]}).encode()
    baseline = None
    for k in range(2000):
        if k % 20 == 0:
            key, payload = "zenplan/plan", json.dumps({**GOOD, "planner": {"seed": 1 + k}}).encode()
        else:
            key, payload = ("zenplan/check", check) if k % 2 else ("zenplan/plan", invalid)
        assert get(session, key, payload)["status"] in ("SUCCESS", "INVALID_START")
        if k == 99:
            baseline = _rss_mb(server.process.pid)
    assert _rss_mb(server.process.pid) - baseline < 50


def test_a_killed_worker_costs_only_its_request():
    """With worker processes: SIGKILL the worker running a request; that request is answered
    INTERNAL_ERROR, the worker is replaced and the next request succeeds."""
    import os
    import signal

    server = Server("--workers", "1").ready()
    try:
        with connected(server.endpoint) as s:
            pids = get(s, "zenplan/health")["worker_pids"]
            assert len(pids) == 1
            slow = json.dumps({**GOOD, "id": "doomed",
                               "planner": {"type": "rrtstar", "time_limit": 3.0}}).encode()
            answers = []
            asking = threading.Thread(target=lambda: answers.append(get(s, "zenplan/plan", slow)))
            asking.start()
            wait_until(lambda: get(s, "zenplan/health")["running"] == 1, what="the request running")
            os.kill(pids[0], signal.SIGKILL)
            asking.join(timeout=30)
            assert answers and answers[0]["status"] == "INTERNAL_ERROR", answers
            assert answers[0]["id"] == "doomed" and answers[0]["stage"] == "service"
            jsonschema.Draft202012Validator(response_schema()).validate(answers[0])
            out = get(s, "zenplan/plan", json.dumps(GOOD).encode(), timeout=90)
            assert out["status"] == "SUCCESS", out["message"]
            assert get(s, "zenplan/health")["worker_pids"] != pids
    finally:
        assert server.stop() == 0


def test_servers_behind_a_router_form_one_pool(tmp_path):
    """Two servers and a client that know only the router's endpoint: the client sees both
    servers' liveliness tokens and gets answers through the router."""
    import subprocess
    import sys

    router_endpoint = free_endpoint()
    router = subprocess.Popen([sys.executable, "-m", "zenplan.cli", "router", "--listen",
                               router_endpoint], cwd=ROOT, stderr=subprocess.PIPE, text=True)
    assert "zenplan router" in router.stderr.readline()
    servers = [Server("--workers", "0", "--connect", router_endpoint).ready() for _ in range(2)]
    try:
        with zenoh.open(session_config(connect=[router_endpoint])) as s:
            def tokens():
                return {str(r.ok.key_expr) for r in s.liveliness().get("zenplan/workers/*",
                                                                       timeout=5)}

            # (a liveliness get through the router can come back before its replies do:
            # the tokens are asked until both are seen, not once more after that)
            want = {f"zenplan/workers/{srv.id}" for srv in servers}
            wait_until(lambda: tokens() == want, what="both servers' liveliness tokens")
            for srv in servers:
                out = get(s, f"zenplan/worker/{srv.id}/plan", json.dumps(GOOD).encode())
                assert out["status"] == "SUCCESS" and out["served_by"] == srv.id
    finally:
        for srv in servers:
            srv.stop()
        router.terminate()
        assert router.wait(timeout=20) == 0


# --- the CLI against a server with worker processes ----------------------------------------

REQUEST = {"id": "svc-1", "world": "planar2r_wall", "start": "start", "goal": "goal",
           "planner": {"seed": 5}}


def zenplan(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "zenplan.cli", *args], capture_output=True,
                          text=True, timeout=timeout)


@pytest.fixture(scope="module")
def endpoint():
    endpoint = free_endpoint()
    server = subprocess.Popen([sys.executable, "-m", "zenplan.cli", "serve", "--listen", endpoint],
                              stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 30
    line = ""
    while "zenplan serving" not in line:
        line = server.stderr.readline()
        assert line and time.monotonic() < deadline, "server did not start"
    yield endpoint
    server.terminate()
    assert server.wait(timeout=20) == 0


def ask(endpoint, payload: bytes) -> dict:
    return json.loads(request(payload, connect=[endpoint], timeout=60))


def test_same_path_in_process_and_over_zenoh(endpoint, tmp_path):
    file = tmp_path / "request.json"
    file.write_text(json.dumps(REQUEST))
    remote = zenplan("request", "--connect", endpoint, str(file), "--json")
    assert remote.returncode == 0, remote.stderr
    local = zenplan("plan", "--world", "planar2r_wall", "--start", "start", "--goal", "goal",
                    "--seed", "5", "--json")
    assert local.returncode == 0, local.stderr
    remote, local = json.loads(remote.stdout), json.loads(local.stdout)
    assert remote["status"] == local["status"] == "SUCCESS"
    assert remote["id"] == "svc-1"
    assert remote["path"] == local["path"]


def test_bad_requests_over_zenoh_then_a_good_one(endpoint):
    bad = ask(endpoint, b'{"world": "planar2r_wall", "start": ')
    assert bad["status"] == "INVALID_REQUEST" and bad["field"] == "request"
    assert "JSON" in bad["message"] and "Traceback" not in bad["message"]
    wrong_dof = ask(endpoint, json.dumps({**REQUEST, "start": [0.0, 0.0, 0.0]}).encode())
    assert wrong_dof["status"] == "INVALID_REQUEST" and wrong_dof["field"] == "start"
    assert "start" in wrong_dof["message"]
    empty = ask(endpoint, b"")
    assert empty["status"] == "INVALID_REQUEST"
    good = ask(endpoint, json.dumps(REQUEST).encode())
    assert good["status"] == "SUCCESS"


def test_cli_exit_codes(endpoint, tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"world": "atlantis", "start": "a", "goal": "b"}')
    result = zenplan("request", "--connect", endpoint, str(bad))
    assert result.returncode == 1 and "UNKNOWN_WORLD" in result.stdout
    assert zenplan("plan", "--world", "planar2r_wall").returncode == 2
    assert zenplan("plan", "--bogus-flag").returncode == 2
    schema = zenplan("schema")
    assert schema.returncode == 0 and json.loads(schema.stdout)["title"]


def test_check_over_zenoh(endpoint):
    from zenplan.service.transport import CHECK_KEY

    ok = json.loads(request(json.dumps(REQUEST).encode(), connect=[endpoint], key=CHECK_KEY))
    assert ok["status"] == "SUCCESS" and ok["start"]["valid"] and ok["start"]["clearance"] > 0
    bad = json.loads(request(json.dumps({**REQUEST, "start": [0.7854, 0.0]}).encode(),
                             connect=[endpoint], key=CHECK_KEY))
    assert bad["status"] == "INVALID_START"
    assert bad["start"]["contacts"] == [["link2", "wall"]]


def _children(pid: int) -> dict[int, str]:
    """{child pid: state letter} of the processes whose parent is pid (from /proc)."""
    out = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out[int(stat.parent.name)] = fields[0]
    return out


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
def test_a_worker_stopped_at_its_deadline_is_reaped():
    """deadline_s 0.5 on a 3 s RRT*: TIMED_OUT at about 0.5 s; the stopped worker process is
    gone (no defunct child of the server), a new one serves the next request."""
    server = Server("--workers", "1").ready()
    try:
        with connected(server.endpoint) as s:
            before = get(s, "zenplan/health")["worker_pids"]
            slow = json.dumps({**GOOD, "id": "late", "deadline_s": 0.5,
                               "planner": {"type": "rrtstar", "time_limit": 3.0}}).encode()
            out = get(s, "zenplan/plan", slow)
            assert out["status"] == "TIMED_OUT" and out["id"] == "late", out
            jsonschema.Draft202012Validator(response_schema()).validate(out)
            assert get(s, "zenplan/plan", json.dumps(GOOD).encode(), timeout=90)["status"] == "SUCCESS"
            children = _children(server.process.pid)
            assert "Z" not in children.values(), children
            assert not set(before) & set(children)
    finally:
        assert server.stop() == 0


def test_sigusr1_writes_the_servers_thread_stacks_and_it_serves_on():
    """`kill -USR1` makes a server write every thread's stack to stderr (how a server that
    seems stuck shows where it waits); it answers the next request and exits on SIGTERM."""
    import signal

    server = Server("--workers", "0")
    lines: list[str] = []
    while "zenplan serving" not in (line := server.process.stderr.readline()):
        assert line, "server did not start"
    threading.Thread(target=lambda: lines.extend(server.process.stderr), daemon=True).start()
    try:
        server.process.send_signal(signal.SIGUSR1)
        wait_until(lambda: any("most recent call first" in line for line in lines),
                   what="the thread stacks on stderr")
        assert any("cmd_serve" in line for line in lines), "".join(lines)
        with connected(server.endpoint) as s:
            assert get(s, "zenplan/plan", json.dumps(GOOD).encode())["status"] == "SUCCESS"
    finally:
        assert server.stop() == 0


_TGKILL = {"x86_64": 234, "aarch64": 131}.get(__import__("os").uname().machine)


@pytest.mark.skipif(sys.platform != "linux" or _TGKILL is None,
                    reason="tgkill (a signal to one thread of another process) is Linux's")
def test_sigterm_to_any_thread_stops_the_server():
    """The kernel delivers a process's SIGTERM to any of its threads. Sent to one of the
    server's other threads (zenoh's, the worker pool's), it still stops the server."""
    import ctypes
    import os
    import signal

    server = Server("--workers", "1").ready()
    try:
        pid = server.process.pid
        others = [int(t) for t in os.listdir(f"/proc/{pid}/task") if int(t) != pid]
        assert others, "the server has no thread but its main one"
        libc = ctypes.CDLL(None, use_errno=True)
        assert libc.syscall(_TGKILL, pid, others[-1], int(signal.SIGTERM)) == 0, ctypes.get_errno()
        assert server.process.wait(timeout=30) == 0
    finally:
        if server.process.poll() is None:
            server.process.kill()
