"""What a planning worker does, in a worker process or the server's own thread: warm its
caches, settle, and answer one query's bytes (its JSON text, never raises)."""

from __future__ import annotations

import logging

from zenplan.service.answer import Answer

log = logging.getLogger("zenplan.worker")


def answer(kind: str, payload: bytes, on_work=None) -> Answer:
    """The pipeline's answer (kind "plan") or the start/goal check (kind "check"), encoded
    here (service.answer); on_work: see `pipeline.run`."""
    from zenplan import pipeline
    from zenplan.check import check
    from zenplan.request import request_id_of

    try:
        return Answer.of(pipeline.run(payload, on_work=on_work).to_dict(lists=False)
                         if kind == "plan" else check(payload))
    except Exception as e:  # noqa: BLE001 - run() and check() answer errors themselves; belt and braces
        log.exception("failed to answer a query")
        return Answer.of({"id": request_id_of(payload), "status": "INTERNAL_ERROR",
                          "stage": "service", "message": f"internal error: {type(e).__name__}: {e}"})


def warm_worlds(names) -> dict[str, str | None]:
    """Load each world and build its default-resolution checker (numba kernels compiled or
    loaded from cache) in this process, so that the first request does not pay for it; the
    error message of each that fails, else None."""
    from zenplan import pipeline
    from zenplan.errors import ZenplanError
    from zenplan.planner.options import PlannerOptions
    from zenplan.worlds import load_world

    out = {}
    for name in names:
        try:
            pipeline.checker_for(load_world(name), PlannerOptions().resolution)
            out[name] = None
        except ZenplanError as e:
            out[name] = e.message
    return out


def settle() -> None:
    """Once a worker process holds what it keeps for its life (modules, worlds, checkers,
    kernels): collect, then move every object alive into the garbage collector's permanent
    generation (gc.freeze), so that the collector's full passes during requests stop
    traversing them all (the bindings of pinocchio, OMPL and FCL, numpy, the worlds). With
    its kernels from the kernel library, so without numba's many objects to space the full
    passes out, a worker answers the Panda's MotionBenchMaker problems in 0.90x the time
    (bench/pipeline.py, which settles the same way). For worker processes only:
    `zenplan.plan` leaves its caller's collector alone. At exit they are unfrozen, so that
    the interpreter's last collections free them (else nanobind, OMPL's binding, reports
    its objects as leaked)."""
    import atexit
    import gc

    gc.collect()
    gc.freeze()
    atexit.unregister(gc.unfreeze)      # once, however often a process settles
    atexit.register(gc.unfreeze)
