"""Time integration with diffrax: events, block-wise saving fed to recorders, named outcomes.

The trajectory is integrated block by block (a fixed number of save times per block) with one compiled solve;
after each block every recorder is fed it (so output is streamed and an interrupted run keeps what it
computed). Every way a run can end is a `Status`.
"""

from __future__ import annotations

import contextlib
import dataclasses
import time

import diffrax as dfx
import jax
import jax.numpy as jnp
import numpy as np

from .. import _jax
from ..io.recorders import Block
from . import interrupts
from .options import SolverOptions, StopRules
from .outcomes import Status


@dataclasses.dataclass
class Outcome:
    """How the run ended, with the final state (reference units) and the solver's statistics."""

    status: Status
    t: float
    y: np.ndarray
    steps: int = 0
    rejected: int = 0
    wall_s: float = 0.0
    compile_s: float = 0.0

    @property
    def message(self) -> str:
        return self.status.message


@contextlib.contextmanager
def _errors_as_nan():
    # equinox's runtime checks (inside diffrax) are host callbacks by default, and XLA programs with host
    # callbacks are never written to the persistent compilation cache; as NaNs they are not. Scoped to the
    # tracing of the integrator: every solve runs with throw=False and its result code is classified here.
    try:
        from equinox import _errors
    except ImportError:  # pragma: no cover - a future equinox without the module: checks stay callbacks
        yield
        return
    previous = _errors.EQX_ON_ERROR
    _errors.EQX_ON_ERROR = "nan"
    try:
        yield
    finally:
        _errors.EQX_ON_ERROR = previous


def _compiled(*args):
    """`_solve_block` compiled ahead of time for these argument structures (`_jax.aot`: scenarios that differ
    only in values share it, and a later process loads the exported program instead of tracing it again)."""
    with _errors_as_nan():
        return _jax.aot("solve_block", _solve_block, *args)


def _solve_block(system, solver, controller, y0, t0, ts, max_steps, stop_args):
    steady_tol, steady_after, contact_gap = stop_args

    def steady(t, y, args, **kw):
        return (t > steady_after) & (system.steady_measure(t, y) < steady_tol)

    def contact(t, y, args, **kw):
        return system.min_gap(t, y) < contact_gap

    def nonfinite(t, y, args, **kw):
        return ~jnp.all(jnp.isfinite(y))

    event = dfx.Event((steady, contact, nonfinite))
    sol = dfx.diffeqsolve(
        dfx.ODETerm(system.rhs),
        solver,
        t0,
        ts[-1],
        None,
        y0,
        saveat=dfx.SaveAt(ts=ts, t1=True),
        stepsize_controller=controller,
        max_steps=max_steps,
        event=event,
        args=system,  # structured linear solves ask the system (Rosenbrock with linear_solver = "woodbury")
        throw=False,
    )
    code = sol.result._value  # the RESULTS item as its integer code (what jax.export can return)
    return sol.ts, sol.ys, code, sol.event_mask, sol.stats["num_steps"], sol.stats["num_rejected_steps"]


def integrate(
    system,
    y0,
    t_save,
    options: SolverOptions,
    stop: StopRules,
    recorders=(),
    block: int = 10,
    observe=None,
    include_start: bool = False,
) -> Outcome:
    """Integrate from t = 0 through the save times `t_save` (increasing, > 0, length a multiple of `block`),
    feeding each recorder every block of saved points as a `Block` (the final point of an early stop
    included; `include_start`: the initial state first). `observe(ts, ys)` gives the blocks' `series`.
    A requested interrupt (`interrupts.deferred_sigint`) or KeyboardInterrupt ends the run as interrupted."""
    solver, controller = options.build()
    t_save = np.asarray(t_save, dtype=float)
    if len(t_save) % block:
        raise ValueError("number of save times must be a multiple of the block size")
    stop_args = (jnp.asarray(stop.steady_tol), jnp.asarray(stop.steady_after), jnp.asarray(stop.contact_gap))
    y = jnp.asarray(y0)
    t0 = 0.0
    steps = rejected = 0
    start = time.perf_counter()
    compile_s = 0.0

    def feed(ts, ys):
        b = Block(np.asarray(ts), np.asarray(ys), observe)
        for r in recorders:
            r(b)

    def ended(status, t, y_end):
        return Outcome(
            Status(status), t, np.asarray(y_end), steps, rejected, time.perf_counter() - start - compile_s, compile_s
        )

    try:
        if include_start:
            feed(np.array([0.0]), np.asarray(y0)[None, :])
        for b in range(0, len(t_save), block):
            if interrupts.requested():
                return ended(Status.interrupted, t0, y)
            ts = jnp.asarray(t_save[b : b + block])
            if b == 0:
                tic = time.perf_counter()
                compiled, _ = _compiled(
                    system, solver, controller, y, jnp.asarray(t0), ts, options.max_steps, stop_args
                )
                compile_s = time.perf_counter() - tic
                interrupts.stage("compile")
                if interrupts.requested():
                    return ended(Status.interrupted, t0, y)
            out = compiled(system, solver, controller, y, jnp.asarray(t0), ts, options.max_steps, stop_args)
            out_ts, out_ys, result, mask, nsteps, nrej = jax.block_until_ready(out)
            steps += int(nsteps)
            rejected += int(nrej)
            out_ts, out_ys = np.asarray(out_ts), np.asarray(out_ys)
            done = np.isfinite(out_ts[:-1]) & (out_ts[:-1] <= out_ts[-1])
            t_last, y_last = float(out_ts[-1]), out_ys[-1]
            status = _classify(result, mask, options)
            if status is None and steps >= options.max_steps:
                status = Status.step_limit if options.implicit else Status.stiff
            if status is None:  # block completed normally: the last save time is t1
                feed(out_ts[:-1], out_ys[:-1])
                t0, y = float(ts[-1]), jnp.asarray(out_ys[-1])
                interrupts.stage("block")
                continue
            if not np.isfinite(t_last):  # diffrax leaves the t1 slot empty after an event: the stop state is in ts
                last = np.nonzero(done)[0]
                t_last, y_last = (float(out_ts[last[-1]]), out_ys[last[-1]]) if len(last) else (t0, np.asarray(y))
            keep = done & (out_ts[:-1] < t_last)
            if np.all(np.isfinite(y_last)):
                feed(np.concatenate([out_ts[:-1][keep], [t_last]]), np.concatenate([out_ys[:-1][keep], [y_last]]))
            elif keep.any():
                feed(out_ts[:-1][keep], out_ys[:-1][keep])
            return ended(status, t_last, y_last)
    except KeyboardInterrupt:
        return ended(Status.interrupted, t0, y)
    return ended(Status.t_end, t0, y)


def _classify(result, mask, options: SolverOptions) -> Status | None:
    R = dfx.RESULTS
    code = int(result)
    if code == _code(R.successful):
        return None
    if code == _code(R.event_occurred):
        steady, contact, nonfinite = (bool(m) for m in mask)
        if nonfinite:
            return Status.non_finite
        if contact:
            return Status.contact
        if steady:
            return Status.steady
        return Status.internal_error
    if code == _code(R.max_steps_reached):
        return Status.step_limit if options.implicit else Status.stiff
    if code == _code(R.dt_min_reached):
        return Status.step_size_underflow
    if code == _code(R.max_steps_rejected):
        return Status.nonconvergence
    return Status.internal_error


def _code(item) -> int:
    """A `diffrax.RESULTS` item's integer code (what `_solve_block` returns)."""
    return int(item._value)


__all__ = ["Outcome", "integrate"]
