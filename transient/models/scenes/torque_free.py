"""torque_free: the cylinder is free to spin; the drag, lift and torque balances close (V, eta', W)."""

from __future__ import annotations

import math

from .base import AbstractScene, register


class TorqueFree(AbstractScene):
    """No external torque: the hydrodynamic torque vanishes (the seed's sliding, sinking and spinning cylinder)."""

    name = "torque_free"
    description = "no torque: the cylinder spins freely"
    buoyancy_steady = True

    def film_rows(self, rows, u, ev, tau, prescribed, args):
        return rows["lift"], rows["drag"], rows["torque"]  # the torque load l_t is the applied torque (0 here)

    def rigid_unknowns(self, tau, eta, loads, prescribed, args):
        at = loads(tau)
        return rigid_balance(eta, at, at[2])

    def reduced_leading(self, system, tau, eta):
        import jax.numpy as jnp

        from ..reduced import PI, gap_rate

        lz, lx, lt = system.loads(tau)
        V = 0.5 * (lx - lt) * jnp.sqrt(eta) / PI
        return V, gap_rate(system.eps, eta, V, lz)

    def reduced_unknowns(self, system, tau, eta, leading):
        """int X P = (l_x - l_t)/2 and W int dX/H = (l_x + l_t)/2 (the drag 2 int X P + int tau, with int tau =
        -int X P + W int dX/H, and the torque int tau = l_t), the lift balance for eta'."""
        import jax.numpy as jnp

        from ..reduced import PI, corrections, gap_rate, inverse_gap

        eps = system.eps
        lz, lx, lt = system.loads(tau)
        moment_rest, squeeze = corrections(eps, eta, leading)
        V = (0.5 * (lx - lt) - moment_rest) * jnp.sqrt(eta) / PI
        deta = gap_rate(eps, eta, V, lz, squeeze)
        W = 0.5 * (lx + lt) / inverse_gap(eps, eta, V, deta)
        return jnp.stack([V, deta, W])


def rigid_balance(eta, loads_at, tq):
    """Rigid-wall (V, eta', W) under the loads (l_z, l_x, .) with hydrodynamic torque tq: drag 2 pi V/r +
    pi (W - V)/r = l_x and torque pi (W - V)/r = tq, r = eta^(1/2)."""
    import jax.numpy as jnp

    lz, lx, _ = loads_at
    r = jnp.sqrt(eta)
    deta = -2.0 * eta**1.5 * lz / (3.0 * math.pi)
    V = (lx - tq) * r / (2.0 * math.pi)
    return jnp.stack([V, deta, V + tq * r / math.pi])


register(TorqueFree())

__all__ = ["TorqueFree", "rigid_balance"]
