"""The first-use compiler (zenplan.compiling): its background process's protocol."""

import subprocess
import sys

from zenplan import compiling


def test_the_background_compiler_reports_each_part_as_it_finishes():
    """`python -m zenplan.compiling PART ...` compiles (here: loads, the cache being warm)
    each part's kernels and prints the part's name when done, in order: what `wait` and
    `ready` read."""
    out = subprocess.run([sys.executable, "-m", "zenplan.compiling", *compiling.BACKGROUND],
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == list(compiling.BACKGROUND)


def test_without_a_background_compiler_every_part_is_ready():
    """A process that started no background compiler (the kernels were cached: `make test`
    compiles first) never waits, and a plan on a built-in world starts none; in a process of
    its own, whatever the tests before this one did."""
    code = ("import time; from zenplan import compiling; import zenplan; "
            "r = zenplan.plan({'world': 'arm7_table', 'start': 'start', 'goal': 'goal'}); "
            "assert r.ok, r.message; assert compiling._helper is None; "
            "assert all(compiling.ready(p) for p in compiling.BACKGROUND); "
            "t0 = time.monotonic(); compiling.wait('dynamics', timeout=5.0); "
            "assert time.monotonic() - t0 < 0.5; print('ok')")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0 and out.stdout.split() == ["ok"], out.stderr
    assert "compiling" not in out.stderr


def test_a_build_prunes_only_the_libraries_left_unused(tmp_path):
    """Each change of the kernels' sources or versions builds a library of its own (about
    1.5 MB); a build removes those neither built nor loaded for UNUSED_FOR, and keeps its
    own and the recently used ones."""
    import os
    import time

    from zenplan import kernel_library

    names = ["zenplan_kernels_old.so", "zenplan_kernels_recent.so", "zenplan_kernels_new.so",
             "zenplan_kernels_old.so.123.tmp", "unrelated.txt"]
    for name in names:
        (tmp_path / name).write_bytes(b"x")
    long_ago = time.time() - kernel_library.UNUSED_FOR - 60
    for name in ("zenplan_kernels_old.so", "zenplan_kernels_old.so.123.tmp", "unrelated.txt"):
        os.utime(tmp_path / name, (long_ago, long_ago))
    keep = tmp_path / "zenplan_kernels_new.so"
    os.utime(keep, (long_ago, long_ago))           # the one just built is kept whatever its age
    removed = kernel_library.prune(tmp_path, keep)
    assert sorted(p.name for p in removed) == ["zenplan_kernels_old.so",
                                               "zenplan_kernels_old.so.123.tmp"]
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "unrelated.txt", "zenplan_kernels_new.so", "zenplan_kernels_recent.so"]
