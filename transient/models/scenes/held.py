"""held: the cylinder is kept from spinning (Omega = 0); the torque that holds it is recorded."""

from __future__ import annotations

import math

from .base import register
from .torque_free import TorqueFree, rigid_balance


class Held(TorqueFree):
    """Omega = 0 (W = V) in place of the torque balance; lift and drag balance the loads."""

    name = "held"
    description = "Omega = 0: the cylinder slides without spinning, the torque recorded"
    buoyancy_steady = False

    def film_rows(self, rows, u, ev, tau, prescribed, args):
        return rows["lift"], rows["drag"], u[0] - u[2]

    def rigid_unknowns(self, tau, eta, loads, prescribed, args):
        return rigid_balance(eta, loads(tau), 0.0)

    def reduced_leading(self, system, tau, eta):
        import jax.numpy as jnp

        from ..reduced import gap_rate

        lz, lx, _ = system.loads(tau)
        V = lx * jnp.sqrt(eta) / (2 * math.pi)
        return V, gap_rate(system.eps, eta, V, lz)

    def reduced_unknowns(self, system, tau, eta, leading):
        """W = V and int X P + V int dX/H = l_x, the lift balance for eta'."""
        import jax.numpy as jnp

        from ..reduced import PI, corrections, gap_rate, inverse_gap

        eps = system.eps
        V0, deta0 = leading[0], leading[1]
        lz, lx, _ = system.loads(tau)
        moment_rest, squeeze = corrections(eps, eta, leading)
        S_rest = inverse_gap(eps, eta, V0, deta0) - PI / jnp.sqrt(eta)
        V = (lx - moment_rest - V0 * S_rest) * jnp.sqrt(eta) / (2 * PI)
        deta = gap_rate(eps, eta, V, lz, squeeze)
        return jnp.stack([V, deta, V])


register(Held())

__all__ = ["Held"]
