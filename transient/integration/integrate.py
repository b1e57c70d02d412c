"""Time integration with diffrax: events, block-wise saving fed to recorders, named outcomes.

The trajectory is integrated block by block (a fixed number of save times per block) with one compiled solve;
after each block every recorder is fed it (so output is streamed and an interrupted run keeps what it
computed). Every way a run can end is a `Status`.
"""

from __future__ import annotations

import contextlib
import dataclasses
import time

import jax
import jax.numpy as jnp
import numpy as np

from .. import _jax
from ..io.recorders import Block
from . import interrupts, methods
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


def _solve_batch(systems, method, tol, y0, t0, ts, t_bound, max_steps, stop_args, history):
    """`_solve_block` over a batch: systems stacked leaf by leaf, with their states, start times, save times, last
    times, stop arguments and histories (one row each); method, tolerances and step limit shared."""

    def one(system, y, t, tt, tb, stop, hist):
        return _solve_block(system, method, tol, y, t, tt, tb, max_steps, stop, hist)

    return jax.vmap(one)(systems, y0, t0, ts, t_bound, stop_args, history)


def _empty_history(method, n: int):
    """What a run's first block gets as the solver's history (`AbstractMethod.empty_history`: the multistep
    method's; the one-step methods keep none)."""
    return methods.get(method.method).empty_history(n, method.linear_solver)


def _method_and_tolerances(options: SolverOptions):
    """(`MethodSettings`, static; (rtol, atol) as arrays, traced: a new tolerance reuses the compiled solve; the step
    limit, traced too where the method takes it so (`AbstractMethod.traced_step_limit`))."""
    settings = options.method_settings
    limit = options.max_steps
    if methods.get(settings.method).traced_step_limit:
        limit = jnp.asarray(limit)
    return settings, (jnp.asarray(options.rtol), jnp.asarray(options.atol)), limit


def _solve_block(system, method, tol, y0, t0, ts, t_bound, max_steps, stop_args, history):
    """One block's solve from (t0, y0) through the save times ts, in a run that ends at t_bound, going on from the
    previous block's `history` (`_empty_history` for the first); `method` (`MethodSettings`) is static and `tol`
    (rtol, atol) traced. Returns the saved times and states (t1 last), our outcome code (`_CODES`), the event flags,
    the step counts and the history for the next block. diffrax is imported here, where the solve is traced: a
    process that loads the program from disk does not need it, and never imports it."""
    steady_tol, steady_after, contact_gap = stop_args
    stops = (  # (t, y) -> bool, in the order of the event flags: steady, contact, non-finite
        lambda t, y: (t > steady_after) & (system.steady_measure(t, y) < steady_tol),
        lambda t, y: system.min_gap(t, y) < contact_gap,
        lambda t, y: ~jnp.all(jnp.isfinite(y)),
    )
    return methods.get(method.method).solve_block(system, method, tol, y0, t0, ts, t_bound, max_steps, stops, history)


_CODES = ("successful", "event_occurred", "max_steps_reached", "dt_min_reached", "max_steps_rejected", "other")
"""The outcome codes a solve returns: diffrax's `RESULTS` items by name, in this order, and any other last."""


class _Lockstep:
    """The block loop of `integrate` and `integrate_batch`: k members (one row each) go through their save times a
    block at a time, one compiled solve per block (`solve(args, Y, T0, ts, history)`, its outputs with a leading
    member axis). Each running member's block is read (`_read_block`) and its steps counted; a member that stops
    hands its slot to a running one (its row computed twice, read once), so it costs nothing after it stopped.
    `args` are what the solve takes per member besides the state (the stacked systems, stop arguments and last
    times); they are re-indexed, with the history, when the slots change."""

    def __init__(self, solve, args, Y, history, options: SolverOptions):
        import equinox as eqx

        self._is_array = eqx.is_array
        self.solve, self.options = solve, options
        self.stacked = self.args = args
        self.Y, self.history = Y, history
        k = Y.shape[0]
        self.T0 = np.zeros(k)
        self.rows = np.arange(k)
        self.steps, self.rejected = np.zeros(k, int), np.zeros(k, int)
        self.ended: list = [None] * k  # (status, t, y) of a member that has stopped

    def running(self) -> list[int]:
        return [i for i, e in enumerate(self.ended) if e is None]

    def advance(self, ts: np.ndarray) -> list[tuple]:
        """Every running member through its save times ts[member]; (member, status or None, saved times, saved
        states) for each of them (the stop state included in what a stopped member saved)."""
        rows = self.rows
        out = self.solve(self.args, self.Y, jnp.asarray(self.T0[rows]), jnp.asarray(ts[rows]), self.history)
        *out, self.history = jax.block_until_ready(out)
        out_ts, out_ys, result, mask, nsteps, nrej = (np.asarray(a) for a in out)
        mask = mask.T  # (events, members) -> one row of event flags per member
        y_now = np.asarray(self.Y)
        read = []
        for i in self.running():
            self.steps[i] += int(nsteps[i])
            self.rejected[i] += int(nrej[i])
            status, s_ts, s_ys, t_end, y_end = _read_block(
                out_ts[i], out_ys[i], result[i], mask[i], int(self.steps[i]), self.options, float(self.T0[i]), y_now[i]
            )
            self.T0[i] = t_end
            if status is not None:
                self.ended[i] = (status, t_end, y_end)
            read.append((i, status, s_ts, s_ys))
        live = self.running()
        if live:
            new_rows = np.array([i if self.ended[i] is None else live[0] for i in range(len(self.ended))])
            if not np.array_equal(new_rows, rows):
                self.rows = rows = new_rows
                self.args = jax.tree.map(lambda a: a[rows] if self._is_array(a) else a, self.stacked)
                self.history = jax.tree.map(lambda a: a[rows], self.history)
            self.Y = jnp.asarray(out_ys[rows, -1])
        return read

    def final(self, i: int) -> tuple:
        """(status, t, y) where member i stopped, or (t_end, its last time and state) where it ran to the end."""
        if self.ended[i] is not None:
            return self.ended[i]
        return Status.t_end, float(self.T0[i]), np.asarray(self.Y[i])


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
    method, tol, limit = _method_and_tolerances(options)
    t_save = np.asarray(t_save, dtype=float)
    if len(t_save) % block:
        raise ValueError("number of save times must be a multiple of the block size")
    stop_args = (jnp.asarray(stop.steady_tol), jnp.asarray(stop.steady_after), jnp.asarray(stop.contact_gap))
    y = jnp.asarray(y0)
    t_bound = jnp.asarray(t_save[-1])
    start = time.perf_counter()
    compile_s = 0.0
    loop = None

    def feed(ts, ys) -> Block | None:
        """Record the points up to the first whose state or observed series is not finite; None when all were
        finite, else the finite points recorded (the run ends non_finite there)."""
        b = Block(np.asarray(ts), np.asarray(ys), observe)
        k = b.finite_points()
        head = b if k == len(b.t) else b.head(k)
        if k:
            for r in recorders:
                r(head)
        return None if head is b else head

    def ended(status, t=None, y_end=None, good: Block | None = None):
        """The outcome: at (t, y_end), else where the loop stands (the start before it is built), or at the last
        finite point of `good`."""
        if t is None:
            t, y_end = loop.final(0)[1:] if loop is not None else (0.0, y)
        if good is not None and len(good.t):
            t, y_end = float(good.t[-1]), good.y[-1]
        steps, rejected = (int(loop.steps[0]), int(loop.rejected[0])) if loop is not None else (0, 0)
        return Outcome(
            status, t, np.asarray(y_end), steps, rejected, time.perf_counter() - start - compile_s, compile_s
        )

    try:
        if include_start and (good := feed(np.array([0.0]), np.asarray(y0)[None, :])) is not None:
            return ended(Status.non_finite, good=good)
        if interrupts.requested():
            return ended(Status.interrupted)
        history = _empty_history(method, y.shape[0])
        tic = time.perf_counter()
        compiled, _ = _compiled(
            system, method, tol, y, jnp.asarray(0.0), jnp.asarray(t_save[:block]), t_bound, limit, stop_args,
            history,
        )  # fmt: skip
        compile_s = time.perf_counter() - tic
        interrupts.stage("compile")

        def solve(args, Y, T0, ts, history):
            out = compiled(system, method, tol, Y[0], T0[0], ts[0], t_bound, limit, stop_args, history)
            out_ts, out_ys, result, mask, nsteps, nrej, history = out
            one = (jnp.asarray(a)[None] for a in (out_ts, out_ys, result))
            return (*one, jnp.asarray(mask)[:, None], jnp.asarray(nsteps)[None], jnp.asarray(nrej)[None], history)

        loop = _Lockstep(solve, (), y[None, :], history, options)
        for b in range(0, len(t_save), block):
            if interrupts.requested():
                return ended(Status.interrupted)
            before = (float(loop.T0[0]), loop.Y[0])
            ((_, status, saved_ts, saved_ys),) = loop.advance(t_save[None, b : b + block])
            if len(saved_ts) and (good := feed(saved_ts, saved_ys)) is not None:
                return ended(Status.non_finite, *before, good)
            if status is not None:
                return ended(status)
            interrupts.stage("block")
    except KeyboardInterrupt:
        return ended(Status.interrupted)
    return ended(Status.t_end)


@dataclasses.dataclass
class Member:
    """One batch member's run: its outcome and its saved times and states (reference units, the start first)."""

    outcome: Outcome
    t: np.ndarray
    y: np.ndarray


def integrate_batch(
    systems: list, y0s: list, t_saves: list, stops: list, options: SolverOptions, block: int = 10
) -> list[Member]:
    """`integrate` for several systems of one structure (same static parts and shapes, save times of one length)
    at once: their leaves are stacked and each block is one vmapped solve, so they step in lockstep and a block
    lasts as long as its slowest member (`_Lockstep`). Each member's outcome and saved points are those
    `integrate(..., include_start=True)` gives it alone, to round-off: the same blocks, the same events, the same
    classification. A requested interrupt or KeyboardInterrupt propagates (nothing is kept)."""
    import equinox as eqx

    method, tol, limit = _method_and_tolerances(options)
    k = len(systems)
    parts = [eqx.partition(s, eqx.is_array) for s in systems]
    stacked = eqx.combine(jax.tree.map(lambda *a: jnp.stack(a), *(d for d, _ in parts)), parts[0][1])
    stop_args = tuple(
        jnp.asarray([getattr(s, f) for s in stops]) for f in ("steady_tol", "steady_after", "contact_gap")
    )
    saves = np.stack([np.asarray(t, dtype=float) for t in t_saves])
    if saves.shape[1] % block:
        raise ValueError("number of save times must be a multiple of the block size")
    Y = jnp.stack([jnp.asarray(y) for y in y0s])
    t_bound = jnp.asarray(saves[:, -1])
    history = jax.tree.map(lambda a: np.stack([a] * k), _empty_history(method, Y.shape[1]))
    saved = [([np.zeros(1)], [np.asarray(y)[None, :]]) for y in y0s]
    start = time.perf_counter()
    with _errors_as_nan():
        compiled, _ = _jax.aot(
            "solve_batch", _solve_batch, stacked, method, tol, Y, jnp.asarray(np.zeros(k)),
            jnp.asarray(saves[:, :block]), t_bound, limit, stop_args, history,
        )  # fmt: skip
    compile_s = time.perf_counter() - start

    def solve(args, Y, T0, ts, history):
        systems_now, stops_now, bounds_now = args
        return compiled(systems_now, method, tol, Y, T0, ts, bounds_now, limit, stops_now, history)

    loop = _Lockstep(solve, (stacked, stop_args, t_bound), Y, history, options)
    for b in range(0, saves.shape[1], block):
        if interrupts.requested():
            raise KeyboardInterrupt
        for i, _, s_ts, s_ys in loop.advance(saves[:, b : b + block]):
            if len(s_ts):
                saved[i][0].append(s_ts)
                saved[i][1].append(s_ys)
        if not loop.running():
            break
    wall = time.perf_counter() - start - compile_s
    members = []
    for i in range(k):
        status, t_end, y_end = loop.final(i)
        outcome = Outcome(
            Status.named(status), t_end, np.asarray(y_end), int(loop.steps[i]), int(loop.rejected[i]), wall, compile_s
        )
        members.append(Member(outcome, np.concatenate(saved[i][0]), np.concatenate(saved[i][1])))
    return members


def _read_block(out_ts, out_ys, result, mask, steps: int, options: SolverOptions, t0: float, y):
    """One block's solve read: (status, or None when the block completed; the saved times and states to record,
    the stop state included; t and y at the block's end). `steps` counts the run's steps so far."""
    status = _classify(result, mask, options)
    if status is None and steps >= options.max_steps:
        status = Status.step_limit if options.implicit else Status.stiff
    bad = ~np.all(np.isfinite(out_ys), axis=1) & np.isfinite(out_ts)  # a non-finite state saved, never kept
    if bad.any():
        first = int(np.argmax(bad))
        return _non_finite(out_ts[:first], out_ys[:first], t0, y)
    if status is None:
        return None, out_ts[:-1], out_ys[:-1], float(out_ts[-1]), out_ys[-1]
    done = np.isfinite(out_ts[:-1]) & (out_ts[:-1] <= out_ts[-1])
    t_last, y_last = float(out_ts[-1]), out_ys[-1]
    if not np.isfinite(t_last):  # diffrax leaves the t1 slot empty after an event: the stop state is in ts
        last = np.nonzero(done)[0]
        t_last, y_last = (float(out_ts[last[-1]]), out_ys[last[-1]]) if len(last) else (t0, np.asarray(y))
    keep = done & (out_ts[:-1] < t_last)
    if np.all(np.isfinite(y_last)):
        return (
            status,
            np.concatenate([out_ts[:-1][keep], [t_last]]),
            np.concatenate([out_ys[:-1][keep], [y_last]]),
            t_last,
            y_last,
        )
    return status, out_ts[:-1][keep], out_ys[:-1][keep], t_last, y_last


def _non_finite(ts, ys, t0: float, y):
    """`_read_block`'s answer for a block whose saved states turned non-finite after `ts`, `ys` (the finite ones):
    the run ends there as non_finite, at the last finite state (the block's start `t0`, `y` when none is)."""
    done = np.isfinite(ts)
    ts, ys = ts[done], ys[done]
    if len(ts):
        return Status.non_finite, ts, ys, float(ts[-1]), ys[-1]
    return Status.non_finite, ts, ys, t0, np.asarray(y)


def _classify(result, mask, options: SolverOptions) -> Status | None:
    outcome = _CODES[int(result)]
    if outcome == "successful":
        return None
    if outcome == "event_occurred":
        steady, contact, nonfinite = (bool(m) for m in mask)
        if nonfinite:
            return Status.non_finite
        if contact:
            return Status.contact
        if steady:
            return Status.steady
        return Status.internal_error
    if outcome == "max_steps_reached":
        return Status.step_limit if options.implicit else Status.stiff
    if outcome == "dt_min_reached":
        return Status.step_size_underflow
    if outcome == "max_steps_rejected":
        return Status.nonconvergence
    return Status.internal_error


__all__ = ["Member", "Outcome", "integrate", "integrate_batch"]
