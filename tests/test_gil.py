"""zenplan.gil: the short switch interval while GIL-free helper threads run, and its
restoration by the last of overlapping users."""

from __future__ import annotations

import sys
import threading

import pytest

from zenplan.gil import SWITCH_INTERVAL, quick_handoff


def interval():
    """The switch interval in s (CPython keeps whole microseconds, rounded down)."""
    return pytest.approx(sys.getswitchinterval(), abs=2e-6)


def test_nested_and_concurrent_uses_restore_the_interval_they_found():
    before = sys.getswitchinterval()
    assert before > SWITCH_INTERVAL              # CPython's default, 5 ms
    inside, release = threading.Event(), threading.Event()
    seen = []

    def helper():
        with quick_handoff():
            seen.append(round(sys.getswitchinterval(), 6))
            inside.set()
            release.wait(10)

    thread = threading.Thread(target=helper)
    with quick_handoff():
        assert interval() == SWITCH_INTERVAL
        thread.start()
        assert inside.wait(10)
        with quick_handoff():                      # nested
            assert interval() == SWITCH_INTERVAL
    assert interval() == SWITCH_INTERVAL   # the helper is still in
    release.set()
    thread.join(10)
    assert seen == [SWITCH_INTERVAL]
    assert interval() == before


def test_an_exception_inside_restores_the_interval():
    before = sys.getswitchinterval()
    try:
        with quick_handoff():
            raise RuntimeError("inside")
    except RuntimeError:
        pass
    assert interval() == before


def test_a_shorter_interval_already_set_is_kept():
    before = sys.getswitchinterval()
    sys.setswitchinterval(SWITCH_INTERVAL / 2)
    try:
        with quick_handoff():
            assert interval() == SWITCH_INTERVAL / 2
        assert interval() == SWITCH_INTERVAL / 2
    finally:
        sys.setswitchinterval(before)
