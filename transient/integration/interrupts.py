"""SIGINT and SIGTERM during a run: the first is a request the integrator honours between blocks, so it can never be
raised (and lost) inside a callback or compiled code; a second one interrupts at once."""

from __future__ import annotations

import contextlib
import gc
import os
import signal
import threading

_requested = threading.Event()
_received: list[int] = []  # the signal that made the request
SIGNALS = (signal.SIGINT, signal.SIGTERM)

HOOK_VARIABLE = "TRANSIENT_TEST_SIGINT_AT"
"""Fault injection for tests: `STAGE` or `STAGE:SIGNAL` (a stage `jax`, `startup`, `refined-startup`, `compile`,
`block`, `finish`, `newton` (each Newton iterate of a steady solve), `report` (a run's report printed); SIGINT unless a
signal is named) at which the process sends itself the signal, so that interrupt
tests do not depend on timing. At `jax` (JAX has just loaded) it arrives inside a garbage-collector callback, as
it does when JAX's own callbacks run: an exception raised there is lost."""


def _handler(signum, frame):
    if _requested.is_set():
        raise KeyboardInterrupt
    _received.append(signum)
    _requested.set()


@contextlib.contextmanager
def deferred_sigint():
    """Within: SIGINT or SIGTERM sets the request flag (`requested()`); a second one raises KeyboardInterrupt. Nested
    in another, it keeps the outer one's request; the outermost clears it on leaving."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {s: signal.signal(s, _handler) for s in SIGNALS}
    outermost = all(p is not _handler for p in previous.values())
    try:
        yield
    finally:
        for s, p in previous.items():
            signal.signal(s, p)
        if outermost:
            _requested.clear()
            _received.clear()


def requested() -> bool:
    """Whether an interrupt was requested since `deferred_sigint` was entered."""
    return _requested.is_set()


def signal_name() -> str:
    """The signal that requested the interrupt ("SIGINT" when none did)."""
    return signal.Signals(_received[0]).name if _received else "SIGINT"


def exit_code() -> int:
    """The command's exit code for an interrupted run: 1 for SIGINT (a computation that did not finish), 143 for
    SIGTERM (128 + 15, as a shell reports a terminated process)."""
    return 128 + signal.SIGTERM if signal_name() == "SIGTERM" else 1


def stage(name: str) -> None:
    """Mark a stage of a run; sends the signal `HOOK_VARIABLE` names to this process at its stage (tests only)."""
    where, _, sig = os.environ.get(HOOK_VARIABLE, "").partition(":")
    if where != name:
        return
    signum = getattr(signal, sig or "SIGINT")
    if name != "jax":
        os.kill(os.getpid(), signum)
        return

    def inside_gc(phase, info):
        gc.callbacks.remove(inside_gc)
        os.kill(os.getpid(), signum)

    gc.callbacks.append(inside_gc)
    gc.collect()


__all__ = ["HOOK_VARIABLE", "SIGNALS", "deferred_sigint", "exit_code", "requested", "signal_name", "stage"]
