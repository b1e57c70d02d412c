"""Integrator settings (reference units) and the diffrax solver and controller they build (JAX imported only then)."""

from __future__ import annotations

import dataclasses

from .methods import EXPLICIT, IMPLICIT, LINEARLY_IMPLICIT


@dataclasses.dataclass(frozen=True)
class SolverOptions:
    """Integrator settings; tolerances apply to the state in reference units (P in p_r, eta in h_r).
    Values are validated where the user gives them (`transient.io.settings.SolverSettings`)."""

    method: str = "Rodas5"
    rtol: float = 1e-8
    atol: float = 1e-11
    root_finder: str = "state"
    max_steps: int = 200_000
    pcoeff: float = 0.3
    icoeff: float = 0.3
    linear_solver: str = "dense"

    @property
    def implicit(self) -> bool:
        """Whether the method handles stiffness (a step limit then is not a stiffness diagnosis)."""
        return self.method in IMPLICIT + LINEARLY_IMPLICIT

    def build(self):
        """(diffrax solver, step-size controller)."""
        import diffrax as dfx  # here, not at the top: a plan (`transient.planning`) needs no JAX
        import jax.numpy as jnp

        from . import rosenbrock
        from .rootfind import StateChord

        # tolerances as arrays: traced values, so a new tolerance reuses the compiled solve
        rtol, atol = jnp.asarray(self.rtol), jnp.asarray(self.atol)
        if self.method in LINEARLY_IMPLICIT:
            solver = getattr(rosenbrock, self.method)(self.linear_solver)
        elif self.method in IMPLICIT:
            rf = (
                StateChord(rtol=rtol, atol=atol) if self.root_finder == "state" else dfx.VeryChord(rtol=rtol, atol=atol)
            )
            solver = getattr(dfx, self.method)(root_finder=rf)
        elif self.method in EXPLICIT:
            solver = getattr(dfx, self.method)()
        else:
            raise ValueError(f"unknown method {self.method!r}")
        controller = dfx.PIDController(rtol=rtol, atol=atol, pcoeff=self.pcoeff, icoeff=self.icoeff)
        return solver, controller


@dataclasses.dataclass(frozen=True)
class StopRules:
    """When to stop (reference units): end time, steady tolerance (the system's steady measure, checked
    after `steady_after`), contact threshold on the minimum gap."""

    t_end: float
    steady_tol: float = 1e-8
    steady_after: float = 0.0
    contact_gap: float = 1e-2


__all__ = ["SolverOptions", "StopRules"]
