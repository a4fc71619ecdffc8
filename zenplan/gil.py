"""A short interpreter switch interval while a helper thread runs GIL-free kernels.

The tracking simulation runs on a thread of its own (zenplan.pipeline) in numba kernels that
release the GIL, but it needs the GIL back between kernel calls (a chunk of steps each,
dynamics.two_halves) and for its Python set-up. Meanwhile the request's thread verifies
the trajectory: Python and numba kernels that hold the GIL. A thread that waits for the GIL
gets it only when the holder drops it, which CPython asks for after the switch interval (5
ms by default): each of the simulation's few dozen kernel returns could wait that long
(beside a loop of GIL-holding kernel calls, an 8 ms simulation took 233 ms). Measured with a
0.2 ms interval, problem by problem against 5 ms: the simulation's own time 0.60x on
quintic Panda answers (whose verification checks every sample's motion), 0.98x on the
Kinova's generated table problems (10 s trajectories), 1.0x on the Panda's box problems.

While at least one such thread runs, `quick_handoff` lowers the process's switch interval
to SWITCH_INTERVAL and then puts back the one it found. The setting is the interpreter's,
shared by every thread; nested and concurrent uses are counted, so the last one out
restores it.
"""

from __future__ import annotations

import contextlib
import sys
import threading
from collections.abc import Iterator

SWITCH_INTERVAL = 2e-4
"""s, the switch interval while a GIL-free helper thread runs."""

_lock = threading.Lock()
_active = 0
_saved = 0.0


@contextlib.contextmanager
def quick_handoff() -> Iterator[None]:
    """Within this block the interpreter's switch interval is at most SWITCH_INTERVAL."""
    global _active, _saved
    with _lock:
        if _active == 0:
            _saved = sys.getswitchinterval()
            sys.setswitchinterval(min(_saved, SWITCH_INTERVAL))
        _active += 1
    try:
        yield
    finally:
        with _lock:
            _active -= 1
            if _active == 0:
                sys.setswitchinterval(_saved)
