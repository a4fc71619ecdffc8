"""The compiled kernel library: every zenplan kernel as machine code in one extension module,
loaded without numba.

numba compiles zenplan's kernels on first use and caches them on disk, but a process that
loads them from that cache still imports numba (about 0.2 s on the 2-core machine), sets up
its compiler (about 0.2 s) and reads back each kernel's code (10-35 ms each, 13 of them in
a `zenplan plan`). `build` compiles every kernel once more, ahead of time (numba.pycc, with
the one signature each has been compiled for, for this machine's CPU), into one extension
module in the zenplan cache folder (collision/disk_cache.cache_dir()); `load` imports it
in about a millisecond, and zenplan.jit binds its kernels in place of numba's.

The library's name carries a hash of what its code depends on (`key`): the kernel modules'
sources (and those of the zenplan modules they import), Python's, numba's, llvmlite's and
numpy's versions and the CPU's features (Linux's /proc/cpuinfo flags), so a change to any
of them leaves it unused (numba then serves, and the next `build` makes a new one, removing
the libraries no process has loaded for UNUSED_FOR: `prune`). With a NUMBA_ setting in the
environment besides NUMBA_CACHE_DIR (NUMBA_DISABLE_JIT, NUMBA_OPT, ...) or
ZENPLAN_KERNEL_LIBRARY=0, or on a system without /proc/cpuinfo, there is no library: numba
serves.

Arguments: a library kernel takes exactly the types of its numba signature (the kernel
modules' callers pass writable C-contiguous float64, int64 and uint8 arrays, as they do for
numba's single compilation); it does not check them. `python -m zenplan.compiling` (and so
`make test`) builds the library after compiling everything; a first use's background
compiler builds it last, at low priority (zenplan.compiling).
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import importlib.machinery
import importlib.metadata
import importlib.util
import logging
import os
import shutil
import sys
import sysconfig
import tempfile
import time
from pathlib import Path

log = logging.getLogger("zenplan")

LIBRARY_ENV = "ZENPLAN_KERNEL_LIBRARY"
# the modules whose kernels the library holds
KERNEL_MODULES = ("zenplan.collision.fast", "zenplan.collision.pieces",
                  "zenplan.collision.spheres", "zenplan.dynamics.kernels",
                  "zenplan.timing.reachability")
# the sources of the library's key: the kernel modules, the zenplan modules they import
# (numba compiles module constants into the code), the decorators' and this one (the build)
KEY_SOURCES = KERNEL_MODULES + ("zenplan.dynamics.options", "zenplan.worlds.model",
                                "zenplan.jit", "zenplan.borrowed", "zenplan.kernel_library")
# the njit options a library kernel keeps (cache is numba's own; nogil: see
# _releasing_the_gil); a kernel with any other is left to numba
BUILT_OPTIONS = {"cache", "nogil"}
_FORMAT = b"zenplan-kernel-library-1"
_NAME = "zenplan_kernels_"          # the library module's name, before its key
# a build removes the other libraries no process has loaded for this long (s): those of
# earlier sources and versions (about 1.5 MB each), which a loading process marks in use
UNUSED_FOR = 30 * 24 * 3600


def export_name(kernel) -> str:
    """The library's name for a kernel (a zenplan.jit.Deferred): module and function."""
    return kernel.__module__.rsplit(".", 1)[-1] + "__" + kernel.__name__


def enabled() -> bool:
    """Whether this process may use a library at all (see the module's docstring)."""
    if os.environ.get(LIBRARY_ENV, "1") == "0":
        return False
    return not any(k.startswith("NUMBA_") and k != "NUMBA_CACHE_DIR" for k in os.environ)


def _cpu_flags() -> bytes | None:
    try:
        with open("/proc/cpuinfo", "rb") as f:
            for line in f:
                if line.startswith(b"flags"):
                    return line
    except OSError:
        pass
    return None


@functools.lru_cache(maxsize=None)
def key() -> str | None:
    """The hash the library's name carries, or None where no library can be used."""
    flags = _cpu_flags()
    if flags is None:
        return None
    h = hashlib.sha256(_FORMAT)
    for name in KEY_SOURCES:
        module = sys.modules.get(name)
        origin = module.__file__ if module is not None else importlib.util.find_spec(name).origin
        h.update(Path(origin).read_bytes())
    for package in ("numba", "llvmlite", "numpy"):
        h.update(importlib.metadata.version(package).encode())
    h.update(sys.version.encode() + flags)
    return h.hexdigest()[:24]


def _path() -> Path | None:
    """Where this process's library lives (the zenplan cache's kernels/ folder, the name
    carrying `key`), or None when it may use none (`enabled`, `key`)."""
    from zenplan.collision.disk_cache import cache_dir

    digest = key() if enabled() else None
    if digest is None:
        return None
    suffix = sysconfig.get_config_var("EXT_SUFFIX") or ".so"
    return cache_dir() / "kernels" / f"{_NAME}{digest}{suffix}"


def _module_name(path: Path) -> str:
    return path.name.split(".", 1)[0]


def load():
    """The library's module, or None when there is none for this machine and these sources
    (or it cannot be loaded)."""
    path = _path()
    if path is None or not path.is_file():
        return None
    name = _module_name(path)
    try:
        loader = importlib.machinery.ExtensionFileLoader(name, str(path))
        spec = importlib.util.spec_from_file_location(name, path, loader=loader)
        module = importlib.util.module_from_spec(spec)
        loader.exec_module(module)
    except (ImportError, OSError) as e:
        log.warning("zenplan: the kernel library %s does not load (%s); numba serves", path, e)
        return None
    with contextlib.suppress(OSError):
        os.utime(path)                  # in use: see prune
    return module


def prune(folder: Path, keep: Path, unused_for: float = UNUSED_FOR) -> list[Path]:
    """Remove the libraries (and leftover staging files) in `folder` but `keep` that were
    neither built nor loaded within the last `unused_for` s; the paths removed. A process
    that has one loaded keeps it (the file's pages stay mapped), and one that would load a
    removed one builds it again."""
    removed = []
    now = time.time()
    for path in folder.glob(f"{_NAME}*"):
        try:
            if path != keep and now - path.stat().st_mtime > unused_for:
                path.unlink()
                removed.append(path)
        except OSError:
            pass
    return removed


def exists() -> bool:
    """Whether this process would find a library (`load`) without loading it."""
    path = _path()
    return path is not None and path.is_file()


def build() -> Path | None:
    """Compile every kernel that has been compiled by numba in this process (each with its
    one signature) into the library, unless it exists; its path, or None when no library can
    be built here (no C compiler, say: numba serves). Imports numba (zenplan.jit.use_numba)."""
    path = _path()
    if path is None or path.is_file():
        return path
    import fcntl
    import warnings

    from zenplan import compiling, jit

    jit.use_numba()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        lock = open(path.parent / ".build.lock", "w")
    except OSError as e:                # a cache folder that cannot be written: numba serves
        log.warning("zenplan: the kernel library was not built (%s)", e)
        return None
    with lock, warnings.catch_warnings():
        fcntl.flock(lock, fcntl.LOCK_EX)      # one builder at a time; the others find it built
        if path.is_file():
            return path
        warnings.simplefilter("ignore")     # numba.pycc is "pending deprecation"
        from numba.pycc import CC

        name = _module_name(path)
        with tempfile.TemporaryDirectory(prefix="zenplan-kernels-") as build_dir:
            cc = CC(name)
            cc.output_dir = build_dir
            cc.target_cpu = "host"
            cc.verbose = False
            releasing = set()              # the nogil kernels' functions
            for kernel in jit.kernels():
                signatures = kernel.real.nopython_signatures
                if len(signatures) == 1 and set(kernel.options) <= BUILT_OPTIONS:
                    cc.export(export_name(kernel), signatures[0])(kernel.py_func)
                    if kernel.options.get("nogil"):
                        releasing.add(kernel.py_func)
            try:
                with _releasing_the_gil(releasing), _host_features(), compiling.expected():
                    cc.compile()
            except Exception as e:         # no compiler, no distutils: numba serves
                log.warning("zenplan: the kernel library was not built (%s)", e)
                return None
            built = next(Path(build_dir).glob(f"{name}*"))
            staged = path.with_name(path.name + f".{os.getpid()}.tmp")
            shutil.copyfile(built, staged)
            os.replace(staged, path)       # whole or not at all, for concurrent readers
        prune(path.parent, path)
    log.info("zenplan: kernel library built: %s", path)
    return path


@contextlib.contextmanager
def _host_features():
    """numba.pycc targets the host's CPU model by name alone (`target_cpu = "host"`), with
    the features LLVM assumes for that model; within this block it takes the features LLVM
    reads off this machine instead, as numba's JIT does, so that the library's code is the
    JIT's (the tracking simulation ran 1.15-1.2x slower in the library before)."""
    from numba.core import codegen

    aot = codegen.AOTCPUCodegen
    own = aot._customize_tm_features
    aot._customize_tm_features = lambda self: self._get_host_cpu_features()
    try:
        yield
    finally:
        aot._customize_tm_features = own


@contextlib.contextmanager
def _releasing_the_gil(functions: set):
    """numba.pycc compiles every export with one set of flags, numba's defaults; within this
    block the Python wrappers of `functions` (nogil=True kernels, such as the tracking
    simulation that runs on its own thread beside verification) release the GIL, as
    numba's own do."""
    from numba.pycc import compiler

    compile_extra = compiler.compile_extra

    def with_options(typingctx, targetctx, func, args, return_type, flags, locals, library):
        if func in functions:
            flags = flags.copy()
            flags.release_gil = True
        return compile_extra(typingctx, targetctx, func, args, return_type, flags,
                             locals=locals, library=library)

    compiler.compile_extra = with_options
    try:
        yield
    finally:
        compiler.compile_extra = compile_extra
