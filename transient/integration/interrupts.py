"""SIGINT during a run: the first Ctrl-C is a request the integrator honours between blocks, so it can never be
raised (and lost) inside a callback or compiled code; a second one interrupts at once."""

from __future__ import annotations

import contextlib
import os
import signal
import threading

_requested = threading.Event()

HOOK_VARIABLE = "TRANSIENT_TEST_SIGINT_AT"
"""Fault injection for tests: a stage name (`startup`, `compile`, `block`, `finish`) at which the process sends
itself SIGINT, so that interrupt tests do not depend on timing."""


@contextlib.contextmanager
def deferred_sigint():
    """Within: SIGINT sets the request flag (`requested()`); a second SIGINT raises KeyboardInterrupt."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        if _requested.is_set():
            raise KeyboardInterrupt
        _requested.set()

    previous = signal.signal(signal.SIGINT, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        _requested.clear()


def requested() -> bool:
    """Whether an interrupt was requested since `deferred_sigint` was entered."""
    return _requested.is_set()


def stage(name: str) -> None:
    """Mark a stage of a run; sends SIGINT to this process if `HOOK_VARIABLE` names it (tests only)."""
    if os.environ.get(HOOK_VARIABLE) == name:
        os.kill(os.getpid(), signal.SIGINT)


__all__ = ["HOOK_VARIABLE", "deferred_sigint", "requested", "stage"]
