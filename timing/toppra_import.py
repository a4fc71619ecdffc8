"""toppra, imported without matplotlib and without scipy.interpolate.

toppra imports matplotlib.pyplot when it is imported (for plotting methods zenplan never
calls), which costs about 0.8 s of every process's start. `toppra` here is the package
imported with stand-ins for matplotlib and matplotlib.pyplot in `sys.modules` for the
duration of that import only: a stand-in imports the real module the first time one of its
attributes is used, so toppra's plots still work, and any later `import matplotlib` gets
the real one. toppra also binds scipy.interpolate's CubicSpline, UnivariateSpline, PPoly
and BPoly when it is imported (about 0.25 s), for path classes zenplan does not use (its
straight segments are `toppra_constraints.StraightLine`): during the import they are bound
to stand-ins that import scipy.interpolate when first called or asked for an attribute.
Its ECOS solver wrapper (zenplan's TOPP-RA takes seidel) imports scipy.sparse (about 0.1 s,
numpy.f2py with it): a stand-in during the import, so the module it binds is scipy, whose
`scipy.sparse` imports the real one when the wrapper first asks for it.
Import toppra through this module (`from zenplan.timing.toppra_import import
toppra`) before any `toppra.*` import.

Every TOPP-RA instance asks `toppra.solverwrapper.available_solvers()`, which looks for the
optional solver packages with `importlib.util.find_spec` each time (about 0.5 ms, several
times a request); the answer cannot change within a process, so it is asked once here.
"""

from __future__ import annotations

import functools
import importlib
import sys
import types


class _OnFirstUse(types.ModuleType):
    """A module that imports the real `name` when an attribute is first asked for."""

    def __getattr__(self, attribute):
        if sys.modules.get(self.__name__) is self:      # still standing in: nothing to give
            raise AttributeError(attribute)
        return getattr(importlib.import_module(self.__name__), attribute)


class _Deferred:
    """Stands for `name` of module `module` (a class or function bound by a `from module
    import name` at import time): calling it or reading an attribute imports the module and
    hands over to the real object."""

    def __init__(self, module: str, name: str):
        self._module, self._name = module, name

    def _real(self):
        return getattr(importlib.import_module(self._module), self._name)

    def __call__(self, *args, **kwargs):
        return self._real()(*args, **kwargs)

    def __getattr__(self, attribute):
        return getattr(self._real(), attribute)


class _DeferredNames(_OnFirstUse):
    """A stand-in module whose attributes are `_Deferred` names of the real module."""

    def __getattr__(self, attribute):
        if attribute.startswith("__"):
            raise AttributeError(attribute)
        return _Deferred(self.__name__, attribute)


def _import_toppra():
    stand_ins = {name: _OnFirstUse(name) for name in ("matplotlib", "matplotlib.pyplot")
                 if name not in sys.modules}
    if len(stand_ins) == 2:
        stand_ins["matplotlib"].pyplot = stand_ins["matplotlib.pyplot"]
    if "scipy.interpolate" not in sys.modules:
        stand_ins["scipy.interpolate"] = _DeferredNames("scipy.interpolate")
    if "scipy.sparse" not in sys.modules:      # for the ECOS solver wrapper only
        stand_ins["scipy.sparse"] = _OnFirstUse("scipy.sparse")
    sys.modules.update(stand_ins)
    try:
        import toppra
        import toppra.algorithm  # (it imports matplotlib.pyplot too)
    finally:
        for name, module in stand_ins.items():
            if sys.modules.get(name) is module:
                del sys.modules[name]
    found = functools.lru_cache(maxsize=None)(toppra.solverwrapper.available_solvers)
    toppra.solverwrapper.available_solvers = lambda output_msg=True: found(False)
    return toppra


toppra = _import_toppra()
