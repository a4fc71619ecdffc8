"""numba's decorators for zenplan's kernels, applied only when a kernel needs numba.

The kernel modules (collision/fast.py, collision/pieces.py, collision/spheres.py,
dynamics/kernels.py) decorate with `njit`, `register_jitable` and `intrinsic` from here.
Each gives back a `Deferred`: the function and numba's options, nothing compiled and numba
not imported. A kernel's first call from Python resolves it (`resolve`):

- from the compiled kernel library (zenplan/kernel_library.py) when the machine has one
  built from these very sources: the library's kernels are bound in place of their
  `Deferred`s in the kernel modules, and numba is not imported (a one-shot `zenplan plan`
  saves numba's import, its compiler's set-up and the loading of each kernel from numba's
  cache: about half of its wall time on the 2-core machine);
- else by numba (`use_numba`): every `Deferred` becomes numba's own object, in every
  kernel module that holds it, so that numba compiles (or loads from its cache) exactly
  what it would had it decorated them itself, calls between kernels included. A kernel
  the library lacks (one no first use calls, such as the clearance tables' builders of a
  new robot) switches the process this way too.

A `register_jitable` helper called from Python is the plain Python function either way.
"""

from __future__ import annotations

import sys
import threading

_deferred: list[Deferred] = []
_lock = threading.RLock()
_numba = False                  # every kernel is numba's object now (use_numba)
_library = None                 # the kernel library's module, False when there is none
_slots: dict[str, dict[str, Deferred]] = {}   # kernel module -> global name -> Deferred


class Deferred:
    """A kernel (or helper) as written, with the numba decorator meant for it: `kind` is
    "njit", "jitable" or "intrinsic", `options` the decorator's keywords. Called from
    Python, it resolves itself and calls what it resolved to (`real`)."""

    def __init__(self, kind: str, options: dict, func):
        self.kind, self.options, self.py_func = kind, options, func
        self.real = None
        self.__name__, self.__qualname__ = func.__name__, func.__qualname__
        self.__module__, self.__doc__, self.__wrapped__ = func.__module__, func.__doc__, func

    def __call__(self, *args, **kwargs):
        return (self.real or resolve(self))(*args, **kwargs)

    def __repr__(self) -> str:
        return f"<deferred {self.kind} {self.__module__}.{self.__qualname__}>"


def _decorator(kind: str):
    def decorate(*args, **options):
        if args and callable(args[0]) and not options:       # @njit
            return _defer(kind, {}, args[0])
        return lambda func: _defer(kind, options, func)      # @njit(cache=True)

    decorate.__name__ = kind
    return decorate


def _defer(kind: str, options: dict, func):
    d = Deferred(kind, options, func)
    with _lock:
        _deferred.append(d)
        if _numba:                  # a kernel module imported after the switch
            _make_real(d)
            return d.real
    return d


njit = _decorator("njit")
register_jitable = _decorator("jitable")
intrinsic = _decorator("intrinsic")


def kernels() -> list[Deferred]:
    """Every njit kernel decorated so far (those of the imported kernel modules)."""
    return [d for d in _deferred if d.kind == "njit"]


def resolve(d: Deferred):
    """What `d` stands for: the plain function (a helper called from Python), the kernel
    library's compiled kernel, or numba's object."""
    if d.kind == "jitable" and not _numba:
        return d.py_func
    with _lock:
        if d.real is None and not _numba:
            _bind_library()
        if d.real is None:
            use_numba()
    return d.real


def _bind_library() -> None:
    """Each unresolved kernel bound to the kernel library's, where it has one (the library
    loaded on the first call)."""
    global _library
    from zenplan import kernel_library

    if _library is None:
        _library = kernel_library.load() or False
    if _library:
        for k in kernels():
            if k.real is None:
                k.real = getattr(_library, kernel_library.export_name(k), None)
        _rebind()


def use_numba() -> None:
    """From now on every kernel is numba's (compiled on first call, or loaded from numba's
    cache), also those bound from the kernel library before: for a kernel the library
    lacks, for compiling (zenplan.compiling) and for tests of the numba path. Imports
    numba; idempotent."""
    global _numba
    with _lock:
        if _numba:
            return
        from zenplan import compiling

        compiling.listen()
        for d in _deferred:
            _make_real(d)
        _numba = True
        _rebind()


def _make_real(d: Deferred) -> None:
    import numba
    from numba import extending

    decorator = {"njit": numba.njit, "jitable": extending.register_jitable,
                 "intrinsic": extending.intrinsic}[d.kind]
    d.real = decorator(**d.options)(d.py_func) if d.options else decorator(d.py_func)


def _rebind() -> None:
    """Each global of a kernel module that held a Deferred (its own or one it imported from
    another kernel module) holds what that resolved to: calls from Python then skip the
    Deferred, and numba finds its own objects among the globals of what it compiles."""
    for name in {d.__module__ for d in _deferred}:
        module = sys.modules.get(name)
        if module is None:
            continue
        slots = _slots.setdefault(name, {})
        slots.update((key, value) for key, value in vars(module).items()
                     if isinstance(value, Deferred))
        for key, d in slots.items():
            if d.real is not None:
                setattr(module, key, d.real)
