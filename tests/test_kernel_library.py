"""The compiled kernel library (zenplan/kernel_library.py, zenplan/jit.py): the same answers
as numba's kernels, loaded without numba.

`make test` builds the library first (`python -m zenplan.compiling`); without it (another
machine's cache folder, a build that failed) these tests skip."""

import json
import os
import subprocess
import sys

import pytest

from zenplan import kernel_library

pytestmark = pytest.mark.skipif(not kernel_library.exists(),
                                reason="no kernel library built (python -m zenplan.compiling)")

PLAN = ("import json, sys, zenplan; "
        "r = zenplan.plan({'world': 'arm7_table', 'start': 'start', 'goal': 'goal'}).to_dict(); "
        "print(json.dumps({'numba': 'numba' in sys.modules, 'status': r['status'], "
        "'path': r['path'], 'trajectory': r['trajectory'], 'tracking': r['tracking']}))")


def _plan_in_a_process(**env) -> dict:
    out = subprocess.run([sys.executable, "-c", PLAN], capture_output=True, text=True,
                         timeout=600, env={**os.environ, **env})
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def test_a_plan_from_the_library_never_imports_numba_and_answers_as_numba_does():
    library = _plan_in_a_process()
    numba = _plan_in_a_process(ZENPLAN_KERNEL_LIBRARY="0")
    assert library["status"] == numba["status"] == "SUCCESS"
    assert not library["numba"] and numba["numba"]
    # the same path, trajectory (torques included) and tracking simulation, to the bit
    for key in ("path", "trajectory", "tracking"):
        assert library[key] == numba[key], key


COMPARE = """
import numpy as np
from zenplan import jit, kernel_library
from zenplan.collision import CollisionChecker, fast
from zenplan.worlds import load_world

library = kernel_library.load()
jit.use_numba()                  # numba's objects in the kernel modules from now on
checker = CollisionChecker(load_world("arm7_table"))
robot = checker.robot
rng = np.random.default_rng(5)
Q = rng.uniform(robot.lower, robot.upper, size=(300, robot.dof))
flags = [np.empty((len(Q), checker._one_flags.shape[1]), np.uint8) for _ in range(2)]
args = (checker._lower, checker._upper, *checker._args)
assert fast.state_check(Q, *args, flags[0]) == library.fast__state_check(Q, *args, flags[1])
assert np.array_equal(flags[0], flags[1])
answers = []
for qa, qb in zip(Q[::2], Q[1::2]):
    pieces = []
    for kernel in (fast.edge_check, library.fast__edge_check):
        out, out_flags = np.zeros_like(checker._pieces), np.zeros_like(checker._piece_flags)
        n = kernel(qa.copy(), qb.copy(), checker._lower, checker._upper, checker.resolution,
                   True, checker._sweep, *checker._args, out, out_flags)
        pieces.append((n, out[:max(n, 0)].tobytes(), out_flags[:max(n, 0)].tobytes()))
    assert pieces[0] == pieces[1]
    answers.append(pieces[0][0])
print(min(answers), answers.count(0), max(answers))
"""


def test_library_kernels_answer_as_numba_kernels_on_random_edges_and_states():
    """The sphere layer's library kernels against numba's, called with the same arguments
    in one process: arm7_table's states and edges at random, flags and pieces compared."""
    out = subprocess.run([sys.executable, "-c", COMPARE], capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, out.stderr
    least, free, most = map(int, out.stdout.split())
    # certain collisions, free edges and uncertain pieces all among them
    assert least < 0 and free > 0 and most > 0


def test_the_library_is_keyed_by_the_kernel_sources_and_off_on_request(monkeypatch):
    digest = kernel_library.key()
    assert digest and kernel_library.load() is not None
    monkeypatch.setenv("ZENPLAN_KERNEL_LIBRARY", "0")
    assert kernel_library.load() is None and not kernel_library.exists()
    monkeypatch.delenv("ZENPLAN_KERNEL_LIBRARY")
    monkeypatch.setenv("NUMBA_DISABLE_JIT", "1")     # not what the library was compiled for
    assert kernel_library.load() is None


def test_the_library_tracking_simulation_releases_the_gil(monkeypatch):
    """The tracking simulation runs on its own thread beside verification (its numba kernel
    is nogil); the library's must let the main thread run meanwhile too."""
    import threading
    import time

    import numpy as np

    import zenplan
    from zenplan.dynamics import kernels

    simulate = kernel_library.load().kernels___simulate
    calls = []

    def recording(*args):
        calls.append([a.copy() if isinstance(a, np.ndarray) else a for a in args])
        return simulate(*args)

    monkeypatch.setattr(kernels, "_simulate", recording)
    assert zenplan.plan({"world": "arm7_table", "start": "start", "goal": "goal"}).ok
    args = calls[0]

    def run():
        for _ in range(20):
            simulate(*[a.copy() if isinstance(a, np.ndarray) else a for a in args])

    def beats_per_second(busy: threading.Thread | None) -> float:
        beats, started = 0, time.perf_counter()
        if busy is not None:
            busy.start()
        while (busy.is_alive() if busy is not None else time.perf_counter() - started < 0.1):
            beats += 1
        return beats / (time.perf_counter() - started)

    alone = beats_per_second(None)
    beside = beats_per_second(threading.Thread(target=run))
    # held through each call, the GIL would leave the main thread only the moments between
    # calls (about 1% of the time); released, it runs on the other core
    assert beside > 0.2 * alone, (beside, alone)
