"""prescribed: the gap and the speed are given as tables in time (`scene.times_s`, `scene.gap_m`,
`scene.speed_m_s`); the cylinder spins freely and the forces it takes are recorded."""

from __future__ import annotations

from ...errors import SettingError
from .base import AbstractScene, register

TABLES = ("times_s", "gap_m", "speed_m_s")


class Prescribed(AbstractScene):
    """Given eta(tau) and u_c(tau) (`loads.Prescribed`): eta' and (V + W)/2 imposed, the torque balance for W."""

    name = "prescribed"
    description = "gap and speed given as functions of time; the forces and the torque-free spin recorded"
    keys = TABLES
    kinematics_given = True
    models = ("reduced", "full")
    not_rigid_because = "the prescribed scene records the soft forces, which a rigid wall has not"

    def check(self, settings) -> None:
        times, gaps, speeds = (tuple(getattr(settings, k) or ()) for k in TABLES)
        if not (len(times) >= 2 and len(times) == len(gaps) == len(speeds)):
            raise SettingError(
                "scene.times_s",
                None,
                "equal-length lists of at least 2 values",
                "scene.times_s, scene.gap_m, scene.speed_m_s: allowed equal-length lists of at least 2 values",
            )
        if times[0] != 0.0 or any(b <= a for a, b in zip(times, times[1:])):
            raise SettingError("scene.times_s", list(times), "increasing, starting at 0")
        if any(g <= 0 for g in gaps):
            raise SettingError("scene.gap_m", list(gaps), "values in (0, inf)")

    def kinematics(self, settings) -> tuple:
        return tuple(tuple(float(v) for v in getattr(settings, k)) for k in TABLES)

    def film_rows(self, rows, u, ev, tau, prescribed, args):
        return u[1] - prescribed.eta_rate(tau), 0.5 * (u[0] + u[2]) - prescribed.u(tau), ev["shear"]

    def rigid_unknowns(self, tau, eta, loads, prescribed, args):
        import jax.numpy as jnp

        V = prescribed.u(tau)
        return jnp.stack([V, prescribed.eta_rate(tau), V])  # torque-free on a rigid wall: W = V

    def reduced_leading(self, system, tau, eta):
        return system.prescribed.u(tau), system.prescribed.eta_rate(tau)

    def reduced_unknowns(self, system, tau, eta, leading):
        """int tau = -int X P + W int dX/H = 0 with V = 2U - W, the O(eps) terms taken at the leading order
        (V = U)."""
        import jax.numpy as jnp

        from ..reduced import PI, inverse_gap, moment

        eps = system.eps
        U, deta, dV0 = leading[0], leading[1], leading[2]
        S = inverse_gap(eps, eta, U, deta)
        M_rest = moment(eps, eta, U, deta, dV0) - PI * U / jnp.sqrt(eta)
        W = (2.0 * PI * U / jnp.sqrt(eta) + M_rest) / (S + PI / jnp.sqrt(eta))
        return jnp.stack([2.0 * U - W, deta, W])


register(Prescribed())

__all__ = ["Prescribed"]
