"""`zenplan batch` against real `zenplan serve` processes on loopback (scouting off): every
problem gets exactly one result line, spread over the live servers, through overload and a
server killed mid-batch; --resume and --local."""

import collections
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from zenplan.errors import InvalidRequest
from zenplan.tools.batch import ResultFile
from zenplan.tools.problems import load_problems

from support import MBM, Server, free_port

ROOT = Path(__file__).resolve().parents[1]
# --workers 0 (a thread in the server): `--workers N` works too, but each server then takes
# ~8 s to start its warmed-up worker processes, which this module's budget cannot afford
WORKERS = ("--workers", "0")
# cheap requests (~0.1 s): coarse trajectory sampling, verification and tracking steps. The
# planner needs milliseconds here; its generous time_limit only covers numba compiling a
# kernel inside the planning budget when its on-disk cache is stale (seen: a 6 s TIMED_OUT
# at time_limit 1 s while collision/ was being edited)
CHEAP = {"timing": {"dt": 0.05}, "verify": {"rate": 100}, "tracking": {"dt": 0.01}}


def good(seed: int, **extra) -> dict:
    return {"world": "planar2r_wall", "start": "start", "goal": "goal",
            "planner": {"seed": seed, "time_limit": 10.0}, **CHEAP, **extra}


@pytest.fixture(scope="module")
def servers():
    """Servers started together, each used by one test only: a client connecting to two of
    them makes them peers (Zenoh gossip), after which either one reveals the other."""
    started = {"single": Server(*WORKERS), "a": Server(*WORKERS), "b": Server(*WORKERS),
               "busy": Server(*WORKERS, "--max-queue", "1"), "victim": Server(*WORKERS)}
    try:
        yield {name: s.ready() for name, s in started.items()}
    finally:
        for s in started.values():
            s.stop()


def batch(*args, wait: bool = True):
    """`zenplan batch ARGS`: the finished process (stdout, stderr as text), or the running one."""
    command = [sys.executable, "-m", "zenplan.cli", "batch", *map(str, args)]
    if not wait:
        return subprocess.Popen(command, cwd=ROOT, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
    return subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=120)


def connect(*servers: Server) -> list[str]:
    return [a for s in servers for a in ("--connect", s.endpoint)]


def write_jsonl(path: Path, items: list) -> Path:
    path.write_text("".join((item if isinstance(item, str) else json.dumps(item)) + "\n"
                            for item in items))
    return path


def results(path: Path) -> dict[str, dict]:
    """Result lines by problem id; each id must occur once."""
    lines = [json.loads(line) for line in path.read_text().splitlines()]
    by_id = {r["problem"]: r for r in lines}
    assert len(by_id) == len(lines), collections.Counter(r["problem"] for r in lines).most_common(3)
    return by_id


# ---------------------------------------------------------------------------- no servers

def test_problem_ids_are_unique_and_stable(tmp_path):
    jsonl = write_jsonl(tmp_path / "set.jsonl", [good(1, id="a"), "{not json", good(2),
                                                 good(3, id="a"), good(4, id=7)])
    with (tmp_path / "set.jsonl").open("a") as f:
        f.write("\n" + json.dumps(good(5)) + "\n")        # a blank line keeps line numbers
    single = tmp_path / "one.json"
    single.write_text(json.dumps(good(6)))
    problems = load_problems([str(jsonl), str(single)])
    assert [p.id for p in problems] == ["a", "set:2", "set:3", "a#2", "set:5", "set:7", "one"]
    assert problems[1].payload == b"{not json"
    assert json.loads(problems[2].payload)["id"] == "set:3"
    assert [p.id for p in load_problems([str(jsonl), str(single)])] == [p.id for p in problems]


@pytest.mark.mbm
def test_moveit_folders_give_family_ids():
    problems = load_problems([str(MBM / "problems" / "box_panda")],
                             urdf=str(MBM / "panda" / "panda.urdf"),
                             srdf=str(MBM / "panda" / "panda.srdf"))
    assert problems[0].id == "box_panda/0001" and len({p.id for p in problems}) == len(problems)
    assert json.loads(problems[0].payload)["moveit_request"].endswith("request0001.yaml")


def test_resume_cuts_an_unfinished_last_line(tmp_path):
    out = tmp_path / "out.jsonl"
    out.write_text('{"problem": "a", "status": "SUCCESS"}\nnot a result\n{"problem": "b", "sta')
    with pytest.raises(InvalidRequest, match="--resume"):
        ResultFile(out, resume=False)
    f = ResultFile(out, resume=True)
    f.write({"problem": "c"})
    f.close()
    assert f.done == {"a"}
    kept, rest = out.read_text().split("not a result\n")
    assert kept == '{"problem": "a", "status": "SUCCESS"}\n'     # the lines before, as they were
    assert rest.endswith("\n") and rest.count("\n") == 1 and json.loads(rest) == {"problem": "c"}


@pytest.mark.slow
def test_no_server_fails_fast(tmp_path):
    problems = write_jsonl(tmp_path / "p.jsonl", [good(1)])
    t0 = time.monotonic()
    out = batch(problems, "-o", tmp_path / "out.jsonl", "--connect",
                f"tcp/127.0.0.1:{free_port()}")
    assert out.returncode == 1 and "no zenplan server" in out.stderr, out.stderr
    assert time.monotonic() - t0 < 15
    assert not (tmp_path / "out.jsonl").read_text()


def test_usage_errors_exit_2(tmp_path):
    problems = write_jsonl(tmp_path / "p.jsonl", [good(1)])
    assert batch(tmp_path / "missing.jsonl", "-o", tmp_path / "o.jsonl", "--local").returncode == 2
    assert batch(problems, "-o", tmp_path / "o.jsonl", "--local", "--connect",
                 "tcp/127.0.0.1:1").returncode == 2
    assert batch(problems, "-o", tmp_path / "o.jsonl", "--local", "--jobs", "0").returncode == 2


def test_local(tmp_path):
    problems = write_jsonl(tmp_path / "p.jsonl", [good(1), good(2, id="two"), "[1, 2]",
                                                  good(3, start=[9.0, 9.0])])
    out = batch(problems, "-o", tmp_path / "out.jsonl", "--local")
    assert out.returncode == 0, out.stderr
    by_id = results(tmp_path / "out.jsonl")
    assert {k: r["status"] for k, r in by_id.items()} == {
        "p:1": "SUCCESS", "two": "SUCCESS", "p:3": "INVALID_REQUEST", "p:4": "INVALID_START"}
    assert {r["served_by"] for r in by_id.values()} == {"local"}
    assert "SUCCESS" in out.stdout and "p95" in out.stdout and "4/4 done" in out.stderr
    # settled (service.worker.settle), and unfrozen at exit: no binding reports leaks
    assert "leaked" not in out.stderr, out.stderr


# ---------------------------------------------------------------------------- servers

@pytest.mark.slow
def test_one_server_statuses_and_resume(servers, tmp_path):
    server = servers["single"]
    items = [good(k) for k in range(1, 17)] + [
        "{not json", good(17, extra=1), good(18, start=[9.0, 9.0]), good(19, world="nope")]
    problems = write_jsonl(tmp_path / "p.jsonl", items)
    out_path = tmp_path / "out.jsonl"
    out = batch(problems, "-o", out_path, *connect(server))
    assert out.returncode == 0, out.stderr
    by_id = results(out_path)
    expected = {f"p:{k}": "SUCCESS" for k in range(1, 17)}
    expected.update({"p:17": "INVALID_REQUEST", "p:18": "INVALID_REQUEST",
                     "p:19": "INVALID_START", "p:20": "UNKNOWN_WORLD"})
    assert {k: r["status"] for k, r in by_id.items()} == expected
    assert {r["served_by"] for r in by_id.values()} == {server.id}
    assert by_id["p:3"]["problem"] == by_id["p:3"]["id"] == "p:3"
    assert server.id in out.stdout and "UNKNOWN_WORLD" in out.stdout

    # interrupted: 12 lines kept and half of the 13th; --resume runs exactly the missing 8
    lines = out_path.read_text().splitlines(keepends=True)
    out_path.write_text("".join(lines[:12]) + lines[12][:40])
    assert batch(problems, "-o", out_path, *connect(server)).returncode == 2   # no --resume
    out = batch(problems, "-o", out_path, *connect(server), "--resume")
    assert out.returncode == 0, out.stderr
    assert "8/8 done" in out.stderr and "12 already there" in out.stdout
    again = results(out_path)
    assert {k: r["status"] for k, r in again.items()} == expected
    kept = [json.loads(line)["problem"] for line in lines[:12]]
    assert [json.loads(line)["problem"] for line in out_path.read_text().splitlines()[:12]] == kept


@pytest.mark.slow
def test_a_batch_is_spread_over_two_servers(servers, tmp_path):
    pair = servers["a"], servers["b"]
    problems = write_jsonl(tmp_path / "p.jsonl", [good(k) for k in range(1, 101)])
    out = batch(problems, "-o", tmp_path / "out.jsonl", *connect(*pair))
    assert out.returncode == 0, out.stderr
    by_id = results(tmp_path / "out.jsonl")
    assert len(by_id) == 100
    assert collections.Counter(r["status"] for r in by_id.values()) == {"SUCCESS": 100}
    served = collections.Counter(r["served_by"] for r in by_id.values())
    assert set(served) == {s.id for s in pair} and min(served.values()) >= 30, served


@pytest.mark.slow
def test_overloaded_requests_are_sent_again(servers, tmp_path):
    """A server that takes one request at a time, three sent at once: the OVERLOADED ones go
    again (and the client sends it fewer at once)."""
    problems = write_jsonl(tmp_path / "p.jsonl", [good(k) for k in range(1, 13)])
    out = batch(problems, "-o", tmp_path / "out.jsonl", *connect(servers["busy"]), "--jobs", "3")
    assert out.returncode == 0, out.stderr
    by_id = results(tmp_path / "out.jsonl")
    assert [r["status"] for r in by_id.values()] == ["SUCCESS"] * 12
    retried = [r for r in by_id.values() if r["batch"]["attempts"] > 1]
    assert retried and all(f["kind"] == "overloaded" for r in retried
                           for f in r["batch"]["failures"])


@pytest.mark.slow
def test_a_server_killed_mid_batch_loses_nothing(servers, tmp_path):
    survivor, victim = servers["single"], servers["victim"]
    out_path = tmp_path / "out.jsonl"
    problems = write_jsonl(tmp_path / "p.jsonl", [good(k) for k in range(1, 61)])
    running = batch(problems, "-o", out_path, *connect(survivor, victim), wait=False)
    try:
        deadline = time.monotonic() + 60
        while not out_path.exists() or len(out_path.read_text().splitlines()) < 15:
            assert running.poll() is None and time.monotonic() < deadline, running.stderr.read()
            time.sleep(0.05)
        os.kill(victim.process.pid, signal.SIGKILL)
        written_before_kill = len(out_path.read_text().splitlines())
        _, stderr = running.communicate(timeout=90)
    finally:
        if running.poll() is None:
            running.kill()
            running.wait()
    assert running.returncode == 0, stderr
    by_id = results(out_path)
    assert len(by_id) == 60
    assert collections.Counter(r["status"] for r in by_id.values()) == {"SUCCESS": 60}
    served = collections.Counter(r["served_by"] for r in by_id.values())
    # the victim answered nothing after its death: everything written later (but the few
    # answers already received, at most the 4 requests in flight) came from the survivor
    assert set(served) == {survivor.id, victim.id}, served
    assert served[survivor.id] >= 60 - written_before_kill - 4, (served, written_before_kill)
    lost = [r for r in by_id.values()
            if any(f["server"] == victim.id for f in r["batch"].get("failures", []))]
    assert lost, "the victim had requests in flight when killed: they were sent again"
