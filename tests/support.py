"""What tests share: the repo and shared-data paths, free loopback ports, polling until a
condition holds (instead of sleeping), and `zenplan serve` subprocesses."""

import importlib.metadata
import importlib.util
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MBM = ROOT.parent / "shared" / "mbm"     # the shared MotionBenchMaker data (tests marked mbm)


def missing_robots_extra() -> str | None:
    """The distribution of the optional `robots` extra that is not installed (the test
    robots' meshes: example-robot-data, pycollada for its .dae files), or None."""
    for dist, module in (("example-robot-data", None), ("pycollada", "collada")):
        try:
            importlib.metadata.distribution(dist)
        except importlib.metadata.PackageNotFoundError:
            return dist
        if module and importlib.util.find_spec(module) is None:
            return dist
    return None


def plate_world_file(folder: Path) -> Path:
    """A world file in folder: the planar 2R arm and one 4 mm plate its links sweep
    through, tilted (edges grazing it are where the layers' bounds are tested hardest)."""
    path = folder / "plate.toml"
    path.write_text(
        '[robot]\nurdf = "%s"\nacceleration_limits = [5.0, 5.0]\n'
        '[[obstacles]]\nname = "plate"\ntype = "box"\nsize = [0.6, 0.6, 0.004]\n'
        'xyz = [1.2, 0.0, 0.6]\nrpy = [0.0, 0.3, 0.0]\n'
        % (ROOT / "worlds" / "data" / "planar2r.urdf"))
    return path


def random_edges(checker, seed: int, states: int, step: float, count: int | None = None):
    """(qa, qb) edges, in order: qa each valid one of `states` states uniform in the joint
    limits (the first `count` of them), qb a uniform step of up to `step` rad per joint from
    it, clipped to the limits; all drawn from one generator seeded by `seed`."""
    import numpy as np

    robot = checker.robot
    rng = np.random.default_rng(seed)
    Q = rng.uniform(robot.lower, robot.upper, (states, robot.dof))
    for qa in Q[checker.check_states(Q)][:count]:
        qa = qa.copy()
        yield qa, np.clip(qa + rng.uniform(-step, step, robot.dof), robot.lower, robot.upper)


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def free_endpoint() -> str:
    """A Zenoh endpoint on a free loopback port."""
    return f"tcp/127.0.0.1:{free_port()}"


def wait_until(condition, timeout: float = 10.0, interval: float = 0.05, what: str = "condition"):
    """Poll `condition()` until it returns something truthy (returned), failing the test
    after `timeout` s."""
    deadline = time.monotonic() + timeout
    while True:
        value = condition()
        if value:
            return value
        assert time.monotonic() < deadline, f"{what} did not hold within {timeout} s"
        time.sleep(interval)


class Server:
    """A `zenplan serve` subprocess; `ready()` waits until it serves and reads its id."""

    def __init__(self, *args: str):
        self.endpoint = free_endpoint()
        self.process = subprocess.Popen(
            [sys.executable, "-m", "zenplan.cli", "serve", "--listen", self.endpoint, *args],
            cwd=ROOT, stderr=subprocess.PIPE, text=True)
        self.id = None

    def ready(self, timeout: float = 90.0) -> "Server":
        deadline = time.monotonic() + timeout
        line = ""
        while "zenplan serving" not in line:
            line = self.process.stderr.readline()
            assert line and time.monotonic() < deadline, "server did not start"
        self.id = line.split(" as ")[1].split()[0]
        threading.Thread(target=self.process.stderr.read, daemon=True).start()   # drain logs
        return self

    def stop(self) -> int:
        """SIGTERM (unless it already exited) and its exit code."""
        if self.process.poll() is None:
            self.process.terminate()
        return self.process.wait(timeout=30)
