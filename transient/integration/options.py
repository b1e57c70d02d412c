"""Integrator settings (reference units) and the diffrax solver and controller they build (diffrax imported only
then, where the solve is traced)."""

from __future__ import annotations

import dataclasses
from typing import NamedTuple

from .. import defaults
from .methods import get


@dataclasses.dataclass(frozen=True)
class SolverOptions:
    """Integrator settings; tolerances apply to the state in reference units (P in p_r, eta in h_r).
    Values are validated where the user gives them (`transient.io.settings.SolverSettings`)."""

    method: str = "BDF"
    rtol: float = defaults.RTOL
    atol: float = defaults.ATOL
    root_finder: str = "state"
    max_steps: int = defaults.MAX_STEPS
    pcoeff: float = 0.3
    icoeff: float = 0.3
    linear_solver: str = "dense"

    @property
    def implicit(self) -> bool:
        """Whether the method handles stiffness (a step limit then is not a stiffness diagnosis)."""
        return get(self.method).stiff

    @property
    def method_settings(self) -> MethodSettings:
        """What fixes the compiled solve besides the system: everything but the tolerances (traced values)."""
        return MethodSettings(self.method, self.root_finder, self.pcoeff, self.icoeff, self.linear_solver)


class MethodSettings(NamedTuple):
    """The static part of `SolverOptions`: the method and its settings, without the tolerances, so one compiled
    solve serves every tolerance. A tuple of plain values: the same key in every process."""

    method: str
    root_finder: str
    pcoeff: float
    icoeff: float
    linear_solver: str

    def build(self, rtol, atol):
        """(diffrax solver, step-size controller) for these tolerances (`methods.DiffraxMethod.build`)."""
        return get(self.method).build(self, rtol, atol)


@dataclasses.dataclass(frozen=True)
class StopRules:
    """When to stop (reference units): end time, steady tolerance (the system's steady measure, checked
    after `steady_after`), contact threshold on the minimum gap."""

    t_end: float
    steady_tol: float = defaults.STEADY_TOL
    steady_after: float = 0.0
    contact_gap: float = defaults.CONTACT_GAP_OVER_REFERENCE


__all__ = ["MethodSettings", "SolverOptions", "StopRules"]
