"""Linear algebra the integrators need beyond a dense LU: small inverses and the Woodbury solve."""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp


def inv3(A):
    # the 3x3 inverse, to apply to many right-hand sides: inside a while loop XLA's CPU solve with a
    # wide right-hand side (3 x N, or batched by jacfwd) is pathologically slow (CHANGELOG.md)
    return jnp.linalg.inv(A)


class WoodburySolve(eqx.Module):
    """x = (shift I - J)^{-1} b for a finite-volume film, from J = T + U V^T: T tridiagonal (the pressure
    rates at fixed eta and u depend on three neighbouring pressures), U V^T of rank 4 (the gap column, and
    the unknowns u, which depend on every pressure through the load integrals). Woodbury:
    x = B^{-1} b + Z K^{-1} V^T B^{-1} b with B = shift I - T, Z = B^{-1} U, K = I - V^T Z. O(N) per solve."""

    dl: jax.Array
    d: jax.Array
    du: jax.Array
    Z: jax.Array
    V: jax.Array  # (4, N)
    K_lu: tuple

    def __call__(self, b):
        x0 = jax.lax.linalg.tridiagonal_solve(self.dl, self.d, self.du, b[:, None])[:, 0]
        return x0 + self.Z @ jax.scipy.linalg.lu_solve(self.K_lu, self.V @ x0)


__all__ = ["WoodburySolve", "inv3"]
