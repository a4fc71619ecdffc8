"""First use of the numba kernels: compiled on both cores, said once on stderr.

numba compiles zenplan's kernels on their first call and caches them on disk
(`NUMBA_CACHE_DIR`, else `__pycache__` beside the sources), so only the first process on a
machine (or after an upgrade) pays: about a minute of one core's time. To answer that first
request sooner, the process that finds the kernels uncompiled (a `numba:compile` event for
one of them: a cache miss) starts one background process, `python -m zenplan.compiling`,
which compiles the parts named in `BACKGROUND` into the same cache while this process
compiles the rest:

- "collision": the kernels of the proofs behind the sphere layer (separating planes, the
  convex pieces: CollisionChecker.warm_up_proofs); the checker waits for them (`wait`)
  after compiling the sphere kernels itself, then loads them from the cache;
- "dynamics": the rigid-body kernels (dynamics/kernels.py) and the torque-limited time
  law's (timing/reachability.py); until they are ready (`ready`), this process takes the
  pinocchio and toppra code paths, which give the same results;
- "clearance": the spheres' clearance bounds (fast.clearance_bounds); until they are ready,
  CollisionChecker.min_clearance's branch and bound goes without them (the same answer).

- "library": last and at low priority, every kernel once more, ahead of time, into the
  compiled kernel library (zenplan/kernel_library.py), which later processes load without
  numba (zenplan.jit).

The background process builds a small built-in world to get arguments of the kernels' one
signature each (every world's arrays have the same types) and reports each part on its
stdout as it finishes; it outlives a one-shot `zenplan plan`, so the cache is complete for
the next process. `ZENPLAN_BACKGROUND_COMPILE=0` turns it off (everything compiles in the
process that needs it, on first call, and no library is built). `python -m
zenplan.compiling` compiles everything at once and builds the library (`compile_all`).
"""

from __future__ import annotations

import contextlib
import os
import select
import subprocess
import sys
import time

BACKGROUND = ("collision", "dynamics", "clearance", "library")
"""The parts the background process compiles, in this order."""
_NOTICE = ("zenplan: compiling the numba kernels (first use on this machine or after an "
           "upgrade; about half a minute, then cached on disk) ...")

_helper: subprocess.Popen | None = None
_done: set[str] = set()
_announced = False
_listening = False


def listen() -> None:
    """From now on in this process, the first compilation of a zenplan kernel (a cache
    miss) says so on stderr, once, and starts the background compiler for `BACKGROUND`.
    numba reports compilations as events, so nothing is checked while the cache serves.
    Called by zenplan.jit when the kernels become numba's; idempotent."""
    global _listening
    if not _listening:
        from numba.core import event

        notice = type("_Notice", (event.Listener,), {"on_start": _on_compile_start,
                                                     "on_end": lambda self, ev: None})
        event.register("numba:compile", notice())
        _listening = True


def _kernel(function) -> bool:
    from zenplan.kernel_library import KERNEL_MODULES

    return getattr(function, "__module__", "") in KERNEL_MODULES


@contextlib.contextmanager
def expected():
    """Within this block a compilation is no first use: it says nothing and starts no
    background compiler (the kernel library's build, which compiles every kernel again)."""
    global _expected
    _expected += 1
    try:
        yield
    finally:
        _expected -= 1


_expected = 0


def _on_compile_start(self, ev) -> None:
    global _announced
    if _announced or _expected or not _kernel(getattr(ev.data.get("dispatcher"), "py_func",
                                                       None)):
        return
    _announced = True
    print(_NOTICE, file=sys.stderr, flush=True)
    _start_helper()


def _start_helper() -> None:
    global _helper
    if _helper is not None or os.environ.get("ZENPLAN_BACKGROUND_COMPILE", "1") == "0" or (
            os.environ.get("_ZENPLAN_COMPILING") == "1"):
        return
    try:
        _helper = subprocess.Popen(
            [sys.executable, "-m", "zenplan.compiling", *BACKGROUND], stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, start_new_session=True,
            env={**os.environ, "_ZENPLAN_COMPILING": "1"})
    except OSError:
        _helper = None


def _forget_helper() -> None:
    """In a forked child: the helper's reports are the parent's to read."""
    global _helper
    _helper = None


os.register_at_fork(after_in_child=_forget_helper)


def _read(timeout: float) -> None:
    """Take the helper's reports (its finished parts, one per line), waiting at most
    `timeout` s for the first."""
    global _helper
    while _helper is not None and select.select([_helper.stdout], [], [], timeout)[0]:
        line = _helper.stdout.readline()
        if not line:                  # it exited: what it did not report compiles here
            _helper.wait()
            _helper = None
            return
        _done.add(line.decode().strip())
        timeout = 0.0


def ready(part: str) -> bool:
    """Whether `part`'s kernels may be called without compiling them here: no background
    compiler of this process is still working on it."""
    if _helper is None or part in _done:
        return True
    _read(0.0)
    return _helper is None or part in _done


def wait(part: str, timeout: float = 300.0) -> None:
    """Wait (at most `timeout` s) for the background compiler to finish `part`, if this
    process started one; then the part's kernels load from the cache."""
    end = time.monotonic() + timeout
    while not ready(part) and time.monotonic() < end:
        _read(min(1.0, end - time.monotonic()))


def _compile(parts: list[str]) -> None:
    """The background compiler: each part's kernels called once, reported on stdout."""
    from zenplan import jit

    jit.use_numba()             # a compiler: numba's kernels, not the library's
    for part in parts:
        _compile_part(part)
        try:
            print(part, flush=True)
        except OSError:               # the process that started it is gone: go on quietly
            sys.stdout = open(os.devnull, "w")


def _compile_part(part: str) -> None:
    """Call each kernel of `part` once: numba compiles it, or loads it from the cache."""
    import numpy as np

    from zenplan.worlds import load_world

    world = load_world("planar2r_wall")
    if part == "collision":
        from zenplan.collision.checker import CollisionChecker

        CollisionChecker(world, warm=False).warm_up_proofs()
    elif part == "clearance":
        from zenplan.collision.checker import CollisionChecker

        CollisionChecker(world, warm=False).warm_up_clearance()
    elif part == "library":
        _build_library()
    elif part == "dynamics":
        from zenplan.dynamics import kernels

        arrays = kernels._pack(world.robot.model)   # (pack() defers to a background compiler)
        dof = arrays.dof
        q = np.zeros((2, dof))
        kernels.rnea_batch(arrays, q, q, q)
        kernels.mass_matrix(arrays, q[0])
        kernels.simulate(arrays, arrays, "computed_torque", q[0], q[0], q, q, q[:1], q[:1],
                         np.full(1, 1e-3), q[0], q[0], q[0], q[0], True, np.ones(dof))
        from zenplan.timing import reachability     # the torque-limited time law's kernel

        reachability.path_speeds(q, q, q, np.ones(dof), 1.0, 1.0, np.linspace(0.0, 1.0, 2),
                                 0.0, 0.0)


def compile_all() -> None:
    """Compile (or load) every kernel now, as a first use would, wait for the background
    compiler, and build the kernel library: `python -m zenplan.compiling` (`make test` runs
    it first, so that no test races a compilation). Every part is called here once more at
    the end, so the cache is complete when this returns even if a background compiler died
    or belongs to another process."""
    from zenplan import jit, kernel_library

    jit.use_numba()
    _compile_sphere_kernels()       # here, the rest beside
    for part in BACKGROUND:
        wait(part)
    # here too: loaded from the cache when the background compiler (this process's, or one
    # a previous process left running) has finished them, else compiled now
    _compile_parts()
    kernel_library.build()          # every kernel has its signature in this process now


def _compile_parts() -> None:
    """The kernels of every part but the library, and the probes', called once (numba
    compiles each, or loads it from its cache)."""
    for part in BACKGROUND:
        if part != "library":
            _compile_part(part)
    _compile_probes()


def _compile_sphere_kernels() -> None:
    """The sphere layer's kernels (a checker's warm-up) and a mesh's sphere model's."""
    import numpy as np
    import trimesh

    from zenplan.collision.checker import CollisionChecker
    from zenplan.collision.spheres import _surface_spheres
    from zenplan.worlds import load_world

    CollisionChecker(load_world("planar2r_wall"))
    # a mesh's sphere model, convex (hull planes) and not (inside tests on the faces)
    corners = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float) * 0.1
    _surface_spheres(corners[[[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]]])
    ring = trimesh.creation.annulus(r_min=0.02, r_max=0.05, height=0.02)
    _surface_spheres(np.asarray(ring.vertices)[np.asarray(ring.faces)])


def _build_library() -> None:
    """The background compiler's "library" part: unless the library exists, every kernel
    called once (numba compiles it or loads it from its cache) for its signature, then the
    library built from them, at low priority (it takes about a minute of one core)."""
    from zenplan import kernel_library

    if kernel_library.exists():
        return
    try:
        os.nice(10)
    except OSError:
        pass
    _compile_sphere_kernels()
    _compile_parts()
    kernel_library.build()


def _compile_probes() -> None:
    """The kernels only tests and benchmarks call (single-state RNEA, ABA and gravity, the
    witness and pair-table probes), so that after `compile_all` nothing compiles in a test:
    a compilation there would start the background compiler, and the dynamics kernels
    would wait for it (`ready`)."""
    import numpy as np

    from zenplan.collision import fast, pieces
    from zenplan.collision.checker import CollisionChecker
    from zenplan.dynamics import kernels
    from zenplan.worlds import load_world

    world = load_world("planar2r_wall")
    checker = CollisionChecker(world, warm=False)
    q = np.ascontiguousarray((world.robot.lower + world.robot.upper)[None] / 2)
    fast.table_bounds(q, *checker._args)
    fast.first_witness(q, checker._one_flags.copy(), *checker._args)
    # the clearance tables' builders (a new robot's; the built-in worlds' come from the
    # disk cache), on one node of the base and link 2 (the pair hangs on joints 1 and 2)
    a, b, _ = checker._pairs[0]
    joints, one = np.array([1, 2], dtype=np.int64), np.ones(2, dtype=np.int64)
    fast.pair_table(*checker._args, 0, joints, np.zeros(2), np.ones(2), one, np.zeros(2),
                    np.zeros((len(checker._s_radius), 2)), 0.1)
    pieces.pair_table(*checker._chain, *checker._geometry_frames, checker._body_geometries[a],
                      checker._body_geometries[b], joints, np.zeros(2), np.ones(2), one,
                      np.zeros(2), checker._piece_lip(a, b, [1, 2]), 0.1,
                      *checker._convex.arrays())
    arrays = kernels._pack(world.robot.model)
    kernels.rnea(arrays, q[0], q[0], q[0])
    kernels.aba(arrays, q[0], q[0], q[0])
    kernels.gravity(arrays, q[0])


if __name__ == "__main__":
    if sys.argv[1:]:
        _compile(sys.argv[1:])
    else:
        compile_all()
