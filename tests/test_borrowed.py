"""Borrowed views (zenplan/borrowed.py): the kernels' loops count no references, and every
kernel still frees exactly what it allocates.

In a subprocess with numba's allocation statistics on (NUMBA_NRT_STATS=1; numba's own
kernels, not the library's): a view with no owner freed twice, or an array kept alive past
its kernel, shows as allocations and frees that differ."""

import json
import os
import subprocess
import sys

SCRIPT = """
import json
import numpy as np
from zenplan import jit
jit.use_numba()
from numba.core.runtime import rtsys
from zenplan.borrowed import borrowed, keep_alive
from zenplan.collision import CollisionChecker
from zenplan.dynamics import kernels
from zenplan.worlds import load_world


@jit.njit
def fill(n):
    owned = (np.zeros(n), np.zeros((n, 2)))
    a, b = borrowed(owned)
    for i in range(n):
        a[i] = i
        b[i, 1] = 2.0 * i
    keep_alive(owned)
    return owned


def balance(work):
    work()                                   # compiled, or loaded from numba's cache
    before = rtsys.get_allocation_stats()
    work()
    after = rtsys.get_allocation_stats()
    return [after.alloc - before.alloc, after.free - before.free,
            after.mi_alloc - before.mi_alloc, after.mi_free - before.mi_free]


a, b = fill(5)
world = load_world("arm7_table")
checker = CollisionChecker(world)
robot = checker.robot
Q = np.random.default_rng(5).uniform(robot.lower, robot.upper, size=(100, robot.dof))
arrays = kernels.pack(robot.model)
dof = robot.dof
t = np.linspace(0.0, 1.0, 201)
q_ref = 0.2 * np.sin(t[:, None] * np.arange(1, dof + 1))
qd_ref = np.gradient(q_ref, t, axis=0)
zero, steps = np.zeros(dof), np.diff(t)


def edges():
    return [checker.check_edge(qa, qb) for qa, qb in zip(Q[::2], Q[1::2])]


def tracking():
    kernels.simulate(arrays, arrays, "computed_torque", q_ref[0], qd_ref[0], q_ref, qd_ref,
                     np.diff(qd_ref, axis=0) / steps[:, None], qd_ref[1:], steps,
                     np.full(dof, 400.0), np.full(dof, 40.0), zero, zero, False,
                     np.full(dof, 1e9))
    kernels.rnea_batch(arrays, q_ref, qd_ref, q_ref)


print(json.dumps({"fill": [a.tolist(), b[:, 1].tolist()], "free_edges": sum(edges()),
                  "edges": balance(edges), "tracking": balance(tracking)}))
"""


def test_kernels_with_borrowed_views_free_exactly_what_they_allocate():
    out = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True,
                         timeout=600, env={**os.environ, "NUMBA_NRT_STATS": "1"})
    assert out.returncode == 0, out.stderr
    answer = json.loads(out.stdout.splitlines()[-1])
    # writes through the borrowed views reach the arrays the kernel returns
    assert answer["fill"] == [[0.0, 1.0, 2.0, 3.0, 4.0], [0.0, 2.0, 4.0, 6.0, 8.0]]
    assert 0 < answer["free_edges"] < 50            # free and colliding edges both checked
    for work in ("edges", "tracking"):
        alloc, free, mi_alloc, mi_free = answer[work]
        assert alloc > 0 and alloc == free and mi_alloc == mi_free, (work, answer[work])
