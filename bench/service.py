"""Service figures: round trip of a small planning request over Zenoh against the same
request in-process, and throughput of a batch with 1 and 2 worker processes.

Usage: python bench/service.py [--requests 30] [--batch 40] [--mbm ../shared/mbm --problems 20]

The request is planar2r_wall start -> goal (seeded); the server is a `zenplan serve`
subprocess on a loopback port. Figures are medians (latency) and requests per second over a
batch sent with up to 8 in flight. With --mbm, also the first --problems Panda box problems
of MotionBenchMaker, each asked in-process and over Zenoh (`zenplan.Client.ask`: the answer
decoded as a client gets it) three times alternately: the median of each problem's added
time (its median over Zenoh less its median in-process) and the answers' median size.
"""

from __future__ import annotations

import argparse
import collections
import ctypes
import faulthandler
import json
import signal
import socket
import statistics
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import zenoh

ROOT = Path(__file__).resolve().parents[1]

from zenplan.pipeline import run
from zenplan.service.client import Client
from zenplan.service.transport import session_config
from zenplan.tools.problems import load_problems

PR_SET_PDEATHSIG = 1        # prctl option: a signal for this process when its parent ends
SERVER_WAIT = 60.0
"""s a server gets to declare its queryables, and to exit once asked to."""
REQUEST = {"world": "planar2r_wall", "start": "start", "goal": "goal", "planner": {"seed": 5}}


def serve(workers: int, world_dirs: tuple[Path, ...] = ()) -> tuple[subprocess.Popen, str]:
    """A `zenplan serve` subprocess on a free loopback port, once it declares its
    queryables (RuntimeError with its stderr after SERVER_WAIT s without); its stderr's
    last lines are kept as `process.tail` (what `stop` shows of a server that hangs)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        endpoint = f"tcp/127.0.0.1:{s.getsockname()[1]}"
    dirs = [arg for d in world_dirs for arg in ("--world-dir", str(d))]
    process = subprocess.Popen([sys.executable, "-m", "zenplan.cli", "serve", "--listen", endpoint,
                                "--workers", str(workers), *dirs], stderr=subprocess.PIPE, text=True,
                               cwd=ROOT, preexec_fn=_ending_with_parent())
    process.tail = collections.deque(maxlen=200)
    serving, decided = threading.Event(), threading.Event()   # decided: serving, or stderr closed

    def read() -> None:
        for line in process.stderr:
            process.tail.append(line)
            if "zenplan serving" in line:
                serving.set()
                decided.set()
        decided.set()

    threading.Thread(target=read, daemon=True).start()
    decided.wait(SERVER_WAIT)
    if not serving.is_set():
        stop(process)
        raise RuntimeError(f"zenplan serve did not start within {SERVER_WAIT:g} s:\n"
                           + "".join(process.tail))
    return process, endpoint


def _ending_with_parent():
    """A preexec_fn for a server (Linux; None elsewhere): SIGTERM to it when this script's
    process ends, however it ends, so that a killed benchmark leaves no server behind (one
    did, idle, for an hour and a half). libc's prctl is looked up here, before the fork:
    the child only calls it."""
    try:
        prctl = ctypes.CDLL(None).prctl
    except (OSError, AttributeError):
        return None
    return lambda: prctl(PR_SET_PDEATHSIG, int(signal.SIGTERM))


def stop(process: subprocess.Popen) -> None:
    """SIGTERM, and the server's exit within SERVER_WAIT s; else its thread stacks (SIGUSR1,
    see `zenplan serve`) and last stderr lines in a RuntimeError, the process killed."""
    process.terminate()
    try:
        process.wait(SERVER_WAIT)
        return
    except subprocess.TimeoutExpired:
        process.send_signal(signal.SIGUSR1)
        time.sleep(1.0)
        process.kill()
        process.wait()
    raise RuntimeError(f"zenplan serve did not exit within {SERVER_WAIT:g} s of SIGTERM; its "
                       "last stderr lines, thread stacks last:\n" + "".join(process.tail))


def ask(session, payload: bytes) -> dict:
    replies = list(session.get("zenplan/plan", payload=payload, timeout=60))
    return json.loads(replies[0].ok.payload.to_bytes())


def mbm_round_trips(mbm: Path, count: int) -> str:
    """In-process against over Zenoh, on the first `count` Panda box problems (module doc)."""
    problems = load_problems([str(mbm / "problems" / "box_panda")], urdf=str(mbm / "panda" / "panda.urdf"),
                             srdf=str(mbm / "panda" / "panda.srdf"))[:count]
    bodies = [json.dumps(p.request).encode() for p in problems]
    run(bodies[0])      # warm this process
    process, endpoint = serve(1, (mbm,))
    added, local_ms, sizes = [], [], []
    try:
        with Client(endpoint) as client:
            time.sleep(0.3)
            client.ask("plan", bodies[0])
            for body in bodies:
                here, there = [], []
                for _ in range(3):
                    t0 = time.perf_counter()
                    assert run(body).ok
                    here.append((time.perf_counter() - t0) * 1e3)
                    t0 = time.perf_counter()
                    assert client.ask("plan", body)["status"] == "SUCCESS"
                    there.append((time.perf_counter() - t0) * 1e3)
                local_ms.append(statistics.median(here))
                added.append(statistics.median(there) - statistics.median(here))
                sizes.append(len(run(body).to_json()) / 1e3)
    finally:
        stop(process)
    return (f"round trip, {len(bodies)} Panda box problems: in-process median "
            f"{statistics.median(local_ms):.1f} ms; Zenoh, the worker hand-off and the answer's "
            f"encoding and decoding add {statistics.median(added):.1f} ms median "
            f"(p95 {np.percentile(added, 95):.1f}) to answers of {statistics.median(sizes):.0f} kB")


def main(argv: list[str] | None = None) -> int:
    faulthandler.register(signal.SIGUSR1, all_threads=True)   # `kill -USR1`: where it waits
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--requests", type=int, default=30, help="round trips measured")
    parser.add_argument("--batch", type=int, default=40, help="requests per throughput batch")
    parser.add_argument("--mbm", type=Path, help="MotionBenchMaker folder (panda/, problems/)")
    parser.add_argument("--problems", type=int, default=20, help="Panda box problems with --mbm")
    args = parser.parse_args(argv)
    if args.mbm is not None:
        print(mbm_round_trips(args.mbm, args.problems), flush=True)
    payload = json.dumps(REQUEST).encode()
    run(payload)   # warm this process
    local = []
    for _ in range(args.requests):
        t0 = time.perf_counter()
        assert run(payload).ok
        local.append((time.perf_counter() - t0) * 1e3)
    process, endpoint = serve(1)
    try:
        with zenoh.open(session_config(connect=[endpoint])) as session:
            time.sleep(0.3)
            ask(session, payload)
            remote = []
            for _ in range(args.requests):
                t0 = time.perf_counter()
                assert ask(session, payload)["status"] == "SUCCESS"
                remote.append((time.perf_counter() - t0) * 1e3)
    finally:
        stop(process)
    print(f"round trip, planar2r_wall start -> goal, {args.requests} requests: in-process median "
          f"{statistics.median(local):.1f} ms (p95 {np.percentile(local, 95):.1f}), over Zenoh "
          f"median {statistics.median(remote):.1f} ms (p95 {np.percentile(remote, 95):.1f}); "
          f"Zenoh and the worker hand-off add {statistics.median(remote) - statistics.median(local):.1f} ms")
    rates = {}
    for workers in (1, 2):
        process, endpoint = serve(workers)
        try:
            with zenoh.open(session_config(connect=[endpoint])) as session:
                time.sleep(0.3)
                bodies = [json.dumps({**REQUEST, "planner": {"seed": k + 1}}).encode()
                          for k in range(args.batch)]
                t0 = time.perf_counter()
                with ThreadPoolExecutor(8) as pool:
                    statuses = list(pool.map(lambda b: ask(session, b)["status"], bodies))
                rates[workers] = args.batch / (time.perf_counter() - t0)
                assert statuses.count("SUCCESS") == args.batch, statuses
        finally:
            stop(process)
    print(f"throughput, {args.batch} requests, 8 in flight: 1 worker {rates[1]:.1f} req/s, "
          f"2 workers {rates[2]:.1f} req/s ({rates[2] / rates[1]:.2f}x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
