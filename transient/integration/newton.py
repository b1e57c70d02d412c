"""Damped Newton iteration for small dense steady systems (residual and Jacobian from one program of the caller)."""

from __future__ import annotations

import dataclasses
import threading
from typing import Any

import numpy as np

from ..errors import NonConvergence
from . import interrupts


@dataclasses.dataclass(frozen=True)
class NewtonResult:
    z: np.ndarray
    iterations: int
    residual: float
    aux: Any = None  # what `evaluate` gave beside the residual and Jacobian at z


ROUNDOFF_FLOOR = 1e-10
"""A relative update this small is within reach of round-off on an ill-conditioned Jacobian: taken in full, and the
iteration stops where such updates stop falling (Newton's next would be its square)."""


def solve(evaluate, z0, *, what: str, tol: float = 1e-13, max_iter: int = 40) -> NewtonResult:
    """Solve r(z) = 0 from z0, where evaluate(z) = (r, dr/dz, aux); stop when the update is below tol relative to
    max(|z|, 1), or at the round-off floor: an update below ROUNDOFF_FLOOR that is not under half the one before (on
    a Jacobian of condition 3e7 the updates stall at 1e-14 to 1e-13 and the residual at 1e-10 to 1e-9, noise that
    neither tol nor the residual's decrease can judge). One evaluation per iterate: the Jacobian comes with the
    residual that accepted the step.

    Steps are halved while the residual norm grows (at most 8 halvings; not once the update is at the round-off
    floor, where the residual's changes are noise), so a distant start walks in rather than jumping off; a non-finite
    residual counts as growth. An interrupt requested under
    `interrupts.deferred_sigint` raises KeyboardInterrupt at the next iterate on the main thread.
    """
    z = np.asarray(z0, dtype=np.float64)
    r, J, aux = evaluate(z)
    r = np.asarray(r)
    rn = np.linalg.norm(r)
    before = np.inf
    for it in range(1, max_iter + 1):
        interrupts.stage("newton")
        if interrupts.requested() and threading.current_thread() is threading.main_thread():
            raise KeyboardInterrupt  # a run's cross-check on its own thread finishes: the run awaits it
        try:
            dz = np.linalg.solve(np.asarray(J), -r)
        except np.linalg.LinAlgError:  # a singular Jacobian: no Newton step from here
            raise NonConvergence(what, it, float(rn)) from None
        if not np.all(np.isfinite(dz)):
            raise NonConvergence(what, it, float(rn))
        update = np.max(np.abs(dz)) / max(1.0, np.max(np.abs(z)))
        step = 1.0
        for _ in range(8):
            z_new = z + step * dz
            r_new, J_new, aux_new = evaluate(z_new)
            r_new = np.asarray(r_new)
            with np.errstate(over="ignore", invalid="ignore"):  # a residual too large to square is growth
                rn_new = np.linalg.norm(r_new)
            if np.isfinite(rn_new) and (rn_new <= rn or rn_new < 1e-12 or update <= ROUNDOFF_FLOOR):
                break
            step *= 0.5
        z, r, rn, J, aux = z_new, r_new, rn_new, J_new, aux_new
        if step == 1.0 and (update <= tol or ROUNDOFF_FLOOR >= update > 0.5 * before):
            return NewtonResult(z, it, float(rn), aux)
        before = update if step == 1.0 else np.inf
    if np.isfinite(rn) and rn < 1e-10:
        return NewtonResult(z, max_iter, float(rn), aux)
    raise NonConvergence(what, max_iter, float(rn))
