"""Damped Newton iteration for small dense steady systems (residual and Jacobian jitted by the caller)."""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import NonConvergence


@dataclasses.dataclass(frozen=True)
class NewtonResult:
    z: np.ndarray
    iterations: int
    residual: float


def solve(fun, jac, z0, *, what: str, tol: float = 1e-13, max_iter: int = 40) -> NewtonResult:
    """Solve fun(z) = 0 from z0; stop when the update is below tol relative to max(|z|, 1).

    Steps are halved while the residual norm grows (at most 8 halvings), so a distant start
    walks in rather than jumping off; a non-finite residual counts as growth.
    """
    z = np.asarray(z0, dtype=np.float64)
    r = np.asarray(fun(z))
    rn = np.linalg.norm(r)
    for it in range(1, max_iter + 1):
        dz = np.linalg.solve(np.asarray(jac(z)), -r)
        if not np.all(np.isfinite(dz)):
            raise NonConvergence(what, it, float(rn))
        step = 1.0
        for _ in range(8):
            z_new = z + step * dz
            r_new = np.asarray(fun(z_new))
            rn_new = np.linalg.norm(r_new)
            if np.isfinite(rn_new) and (rn_new <= rn or rn_new < 1e-12):
                break
            step *= 0.5
        z, r, rn = z_new, r_new, rn_new
        if step == 1.0 and np.max(np.abs(dz)) <= tol * max(1.0, np.max(np.abs(z))):
            return NewtonResult(z, it, float(rn))
    if np.isfinite(rn) and rn < 1e-10:
        return NewtonResult(z, max_iter, float(rn))
    raise NonConvergence(what, max_iter, float(rn))
