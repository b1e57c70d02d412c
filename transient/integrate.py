"""Time integration with diffrax: solver choice, events, block-wise saving, named outcomes.

The trajectory is integrated block by block (a fixed number of save times per block) with one
compiled solve; after each block the caller's `on_block` records it (so output is streamed and an
interrupted run keeps what it computed). Every way a run can end has a name in `STATUSES`.
"""

from __future__ import annotations

import dataclasses
import time

import diffrax as dfx
import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from . import _jax  # noqa: F401
from . import rosenbrock
from .rootfind import StateChord

IMPLICIT = ("Kvaerno3", "Kvaerno4", "Kvaerno5", "ImplicitEuler")
LINEARLY_IMPLICIT = ("Rodas5", "Rodas4")  # Rosenbrock: exact Jacobian, no nonlinear iteration (transient.rosenbrock)
EXPLICIT = ("Tsit5", "Dopri5", "Dopri8", "Bosh3")
METHODS = LINEARLY_IMPLICIT + IMPLICIT + EXPLICIT
ROOT_FINDERS = ("state", "diffrax")
LINEAR_SOLVERS = ("dense", "woodbury")  # dense LU of the Jacobian; tridiagonal + rank 4 (finite volumes)
STATUSES = {
    "steady": "steady state reached (relative rates below the tolerance)",
    "contact": "contact: the minimum gap fell below the contact threshold",
    "t_end": "end time reached",
    "step_limit": "step limit reached",
    "stiff": "stiff: use an implicit method (explicit solver hit its step limit)",
    "step_size_underflow": "step size underflow",
    "nonconvergence": "the implicit stage equations did not converge (steps rejected until the limit)",
    "non_finite": "non-finite state (NaN or inf)",
    "interrupted": "interrupted by the user (SIGINT)",
    "internal_error": "internal solver error",
}


@dataclasses.dataclass(frozen=True)
class SolverOptions:
    """Integrator settings; tolerances apply to the state in reference units (P in p_r, eta in h_r)."""

    method: str = "Rodas5"
    rtol: float = 1e-8
    atol: float = 1e-11
    root_finder: str = "state"
    max_steps: int = 200_000
    pcoeff: float = 0.3
    icoeff: float = 0.3
    linear_solver: str = "dense"

    def __post_init__(self):
        if self.method not in METHODS:
            raise ValueError(f"solver.method = {self.method!r} is invalid: allowed {list(METHODS)}")
        if self.linear_solver not in LINEAR_SOLVERS:
            raise ValueError(f"solver.linear_solver = {self.linear_solver!r} is invalid: allowed {list(LINEAR_SOLVERS)}")
        if self.linear_solver == "woodbury" and self.method not in LINEARLY_IMPLICIT:
            raise ValueError(f"solver.linear_solver = 'woodbury' needs a Rosenbrock method {list(LINEARLY_IMPLICIT)}, "
                             f"not solver.method = {self.method!r}")
        if self.root_finder not in ROOT_FINDERS:
            raise ValueError(f"solver.root_finder = {self.root_finder!r} is invalid: allowed {list(ROOT_FINDERS)}")
        for name in ("rtol", "atol"):
            v = getattr(self, name)
            if not (isinstance(v, float) and 1e-15 <= v <= 1e-1):
                raise ValueError(f"solver.{name} = {v!r} is invalid: allowed [1e-15, 0.1]")
        if not (isinstance(self.max_steps, int) and 10 <= self.max_steps <= 10**8):
            raise ValueError(f"solver.max_steps = {self.max_steps!r} is invalid: allowed [10, 1e8]")

    @property
    def implicit(self) -> bool:
        """Whether the method handles stiffness (a step limit then is not a stiffness diagnosis)."""
        return self.method in IMPLICIT + LINEARLY_IMPLICIT

    def build(self):
        # tolerances as arrays: traced values, so a new tolerance reuses the compiled solve
        rtol, atol = jnp.asarray(self.rtol), jnp.asarray(self.atol)
        if self.method in LINEARLY_IMPLICIT:
            solver = getattr(rosenbrock, self.method)(self.linear_solver)
        elif self.method in IMPLICIT:
            cls = getattr(dfx, self.method)
            rf = (
                StateChord(rtol=rtol, atol=atol)
                if self.root_finder == "state"
                else dfx.VeryChord(rtol=rtol, atol=atol)
            )
            solver = cls(root_finder=rf)
        else:
            solver = getattr(dfx, self.method)()
        controller = dfx.PIDController(rtol=rtol, atol=atol, pcoeff=self.pcoeff, icoeff=self.icoeff)
        return solver, controller


@dataclasses.dataclass(frozen=True)
class StopRules:
    """When to stop (reference units): end time, steady tolerance (relative rate x gap time,
    checked after `steady_after`), contact threshold on the minimum gap."""

    t_end: float
    steady_tol: float = 1e-8
    steady_after: float = 0.0
    contact_gap: float = 1e-2


@dataclasses.dataclass
class Outcome:
    """How the run ended, with the final state and the solver's statistics."""

    status: str
    message: str
    t: float
    y: np.ndarray
    steps: int = 0
    rejected: int = 0
    wall_s: float = 0.0
    compile_s: float = 0.0


_COMPILED: dict = {}


def _compiled(*args):
    """Ahead-of-time compiled `_solve_block` for these argument structures, cached per process (scenarios
    that differ only in values share it; the persistent cache in `_jax` serves later processes)."""
    dynamic, static = eqx.partition(args, eqx.is_array)
    key = (jax.tree_util.tree_structure(dynamic), tuple((a.shape, a.dtype) for a in jax.tree_util.tree_leaves(dynamic)), repr(static))
    hit = key in _COMPILED
    if not hit:
        _COMPILED[key] = _solve_block.lower(*args).compile()
    return _COMPILED[key], hit


@eqx.filter_jit
def _solve_block(system, solver, controller, y0, t0, ts, max_steps, stop_args):
    steady_tol, steady_after, contact_gap = stop_args

    def steady(t, y, args, **kw):
        return (t > steady_after) & (system.steady_measure(t, y) < steady_tol)

    def contact(t, y, args, **kw):
        return system.min_gap(t, y) < contact_gap

    def nonfinite(t, y, args, **kw):
        return ~jnp.all(jnp.isfinite(y))

    event = dfx.Event((steady, contact, nonfinite))
    if getattr(solver, "lands_on_save_times", False):
        # no dense output that is accurate for the stiff components: step onto the save times
        c = controller
        controller = dfx.PIDController(rtol=c.rtol, atol=c.atol, pcoeff=c.pcoeff, icoeff=c.icoeff, step_ts=ts)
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
    return sol.ts, sol.ys, sol.result, sol.event_mask, sol.stats["num_steps"], sol.stats["num_rejected_steps"]


def integrate(system, y0, t_save, options: SolverOptions, stop: StopRules, on_block, block: int = 10, progress=None):
    """Integrate from t = 0 through the save times `t_save` (increasing, > 0, length a multiple of
    `block`); call on_block(ts, ys) with each block's saved points (the final point of an early stop
    included). Returns an `Outcome`; KeyboardInterrupt ends the run as 'interrupted'."""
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
    try:
        for b in range(0, len(t_save), block):
            ts = jnp.asarray(t_save[b : b + block])
            if b == 0:
                tic = time.perf_counter()
                compiled, _ = _compiled(system, solver, controller, y, jnp.asarray(t0), ts, options.max_steps, stop_args)
                compile_s = time.perf_counter() - tic
            out = compiled(system, solver, controller, y, jnp.asarray(t0), ts, options.max_steps, stop_args)
            out_ts, out_ys, result, mask, nsteps, nrej = jax.block_until_ready(out)
            steps += int(nsteps)
            rejected += int(nrej)
            out_ts, out_ys = np.asarray(out_ts), np.asarray(out_ys)
            done = np.isfinite(out_ts[:-1]) & (out_ts[:-1] <= out_ts[-1])
            t_last, y_last = float(out_ts[-1]), out_ys[-1]
            status = _classify(result, mask, options)
            if status is None and steps >= options.max_steps:
                status = "step_limit" if options.implicit else "stiff"
            if status is None:  # block completed normally: the last save time is t1
                on_block(out_ts[:-1], out_ys[:-1])
                t0, y = float(ts[-1]), jnp.asarray(out_ys[-1])
                if progress:
                    progress(t0, y)
                continue
            if not np.isfinite(t_last):  # diffrax leaves the t1 slot empty after an event: the stop state is in ts
                last = np.nonzero(done)[0]
                t_last, y_last = (float(out_ts[last[-1]]), out_ys[last[-1]]) if len(last) else (t0, np.asarray(y))
            keep = done & (out_ts[:-1] < t_last)
            ts_out = np.concatenate([out_ts[:-1][keep], [t_last]])
            ys_out = np.concatenate([out_ys[:-1][keep], [y_last]])
            if np.all(np.isfinite(y_last)):
                on_block(ts_out, ys_out)
            elif keep.any():
                on_block(out_ts[:-1][keep], out_ys[:-1][keep])
            return Outcome(status, STATUSES[status], t_last, y_last, steps, rejected, time.perf_counter() - start - compile_s, compile_s)
    except KeyboardInterrupt:
        return Outcome("interrupted", STATUSES["interrupted"], t0, np.asarray(y), steps, rejected, time.perf_counter() - start - compile_s, compile_s)
    return Outcome("t_end", STATUSES["t_end"], t0, np.asarray(y), steps, rejected, time.perf_counter() - start - compile_s, compile_s)


def _classify(result, mask, options: SolverOptions) -> str | None:
    R = dfx.RESULTS
    if result == R.successful:
        return None
    if result == R.event_occurred:
        steady, contact, nonfinite = (bool(m) for m in mask)
        if nonfinite:
            return "non_finite"
        if contact:
            return "contact"
        if steady:
            return "steady"
        return "internal_error"
    if result == R.max_steps_reached:
        return "step_limit" if options.implicit else "stiff"
    if result == R.dt_min_reached:
        return "step_size_underflow"
    if result == R.max_steps_rejected:
        return "nonconvergence"
    return "internal_error"
