"""The time-stepping methods behind one protocol (`AbstractMethod`), registered once by name (`register`, `get`).

A method says what it can do (`stiff`, whether it takes a root finder or the structured linear solve), builds its
solve for given tolerances, keeps the history a block hands to the next, and solves one block of a run. The
integrator (`integrate`) asks the method for all of it; the scenario settings, the CLI and the studies read the names
and capabilities from here. Importable without JAX: the solves import diffrax, or this package's BDF, when traced.
A new method is one module that subclasses `AbstractMethod` and registers an instance.
"""

from __future__ import annotations

import abc

from .._registry import Registry

ROOT_FINDERS = ("state", "diffrax")  # `rootfind.StateChord`, diffrax's VeryChord
LINEAR_SOLVERS = ("dense", "woodbury")  # dense LU of the Jacobian; tridiagonal + rank 4 (finite volumes)


class AbstractMethod(abc.ABC):
    """A time-stepping method: its name (`solver.method`), its capabilities, and its block solve."""

    name: str
    kind: str
    """Its family in words (the stability map's labels): "explicit", "implicit", "Rosenbrock" or "multistep"."""
    stiff: bool = True
    """It handles stiffness (a step limit is then no stiffness diagnosis)."""
    root_finder: bool = False
    """It takes `solver.root_finder` (a nonlinear stage solve)."""
    linear_solver: bool = False
    """It can use the structured (Woodbury) solve of a finite-volume film (`solver.linear_solver`)."""
    traced_step_limit: bool = False
    """Its block solve takes `max_steps` as a traced integer array (runs that differ in `stop.max_steps` share one
    compiled program); otherwise it is a static Python int."""

    def empty_history(self, n: int, linear_solver: str = "dense"):
        """What a run's first block starts from (a one-step method keeps none; `n` the state's size)."""
        return ()

    @abc.abstractmethod
    def solve_block(self, system, settings, tol, y0, t0, ts, t_bound, max_steps, stops, history):
        """One block of a run from (t0, y0) through the save times ts, the run ending at t_bound, going on from
        `history`; `settings` the static `options.MethodSettings`, `tol` (rtol, atol) traced, `max_steps` the step
        limit (an int, or an int array where `traced_step_limit`), `stops` the event
        functions (steady, contact, non-finite). Returns (saved times, saved states, outcome code of
        `integrate._CODES`, event flags, steps, rejected steps, history for the next block)."""


class DiffraxMethod(AbstractMethod):
    """A one-step method solved by `diffrax.diffeqsolve`: diffrax's own (explicit, or implicit with a root finder)
    or this package's Rosenbrock methods (`rosenbrock`)."""

    def __init__(self, name: str, kind: str):
        self.name, self.kind = name, kind
        self.stiff = kind != "explicit"
        self.root_finder = kind == "implicit"
        self.linear_solver = kind == "Rosenbrock"

    def build(self, settings, rtol, atol):
        """(diffrax solver, step-size controller) for these tolerances (arrays while traced)."""
        import diffrax as dfx

        from . import rosenbrock
        from .rootfind import StateChord

        if self.kind == "Rosenbrock":
            solver = getattr(rosenbrock, self.name)(settings.linear_solver)
        elif self.kind == "implicit":
            rf = (
                StateChord(rtol=rtol, atol=atol)
                if settings.root_finder == "state"
                else dfx.VeryChord(rtol=rtol, atol=atol)
            )
            solver = getattr(dfx, self.name)(root_finder=rf)
        else:
            solver = getattr(dfx, self.name)()
        controller = dfx.PIDController(rtol=rtol, atol=atol, pcoeff=settings.pcoeff, icoeff=settings.icoeff)
        return solver, controller

    def solve_block(self, system, settings, tol, y0, t0, ts, t_bound, max_steps, stops, history):
        import diffrax as dfx
        import jax.numpy as jnp

        from .integrate import _CODES

        solver, controller = self.build(settings, *tol)
        event = dfx.Event(tuple(lambda t, y, args, stop=stop, **kw: stop(t, y) for stop in stops))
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
        code = jnp.asarray(len(_CODES) - 1)  # diffrax's RESULTS item as one of our codes (what jax.export returns)
        for i, name in enumerate(_CODES[:-1]):
            code = jnp.where(sol.result._value == int(getattr(dfx.RESULTS, name)._value), i, code)
        return sol.ts, sol.ys, code, sol.event_mask, sol.stats["num_steps"], sol.stats["num_rejected_steps"], history


class VariableOrderBDF(AbstractMethod):
    """This package's variable-order BDF (`bdf`): a kept Jacobian, compiled in one loop, its history (the backward
    differences, order, step, Jacobian and LU) going on from block to block."""

    name = "BDF"
    kind = "multistep"
    linear_solver = True
    traced_step_limit = True

    def empty_history(self, n: int, linear_solver: str = "dense"):
        from . import bdf

        return bdf.empty_history(n, linear_solver)

    def solve_block(self, system, settings, tol, y0, t0, ts, t_bound, max_steps, stops, history):
        from . import bdf

        return bdf.solve_block(system, tol, y0, t0, ts, t_bound, max_steps, stops, history, settings.linear_solver)


_REGISTRY: Registry[AbstractMethod] = Registry("method", AbstractMethod)
"""Every method, by name, in registration order."""
register, unregister, get, find, names = _REGISTRY.functions()


for _name in ("Rodas5", "Rodas4"):  # Rosenbrock: exact Jacobian, no nonlinear iteration (`rosenbrock`)
    register(DiffraxMethod(_name, "Rosenbrock"))
for _name in ("Kvaerno3", "Kvaerno4", "Kvaerno5", "ImplicitEuler"):  # diffrax's, with a root finder
    register(DiffraxMethod(_name, "implicit"))
for _name in ("Tsit5", "Dopri5", "Dopri8", "Bosh3"):
    register(DiffraxMethod(_name, "explicit"))
register(VariableOrderBDF())

__all__ = [
    "LINEAR_SOLVERS",
    "ROOT_FINDERS",
    "AbstractMethod",
    "DiffraxMethod",
    "VariableOrderBDF",
    "find",
    "get",
    "names",
    "register",
    "unregister",
]
