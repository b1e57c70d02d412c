"""Loads (ramped smoothly in time) and prescribed kinematics, in reference units."""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp

from .. import defaults


def smoothstep(z):
    """C^2 ramp 0 -> 1 on z in [0, 1] (10 z^3 - 15 z^4 + 6 z^5), flat outside."""
    z = jnp.clip(z, 0.0, 1.0)
    return z**3 * (10.0 + z * (-15.0 + 6.0 * z))


class Loads(eqx.Module):
    """Loads in reference units, ramped smoothly from `start` to `end` over [t0, t0 + duration].

    Components: lift l_z = F_g cos(alpha)/(p_r l_r), drag l_x = F_g sin(alpha)/(mu u_r l_r/h_r), and
    the hydrodynamic torque l_t = -T_ext/(a mu u_r l_r/h_r) that balances an external torque T_ext.
    """

    start: jnp.ndarray  # (3,)
    end: jnp.ndarray  # (3,)
    t0: jnp.ndarray
    duration: jnp.ndarray

    def __call__(self, tau):
        s = smoothstep((tau - self.t0) / jnp.maximum(self.duration, defaults.FLOOR))
        s = jnp.where(self.duration > 0, s, 1.0)
        return self.start + (self.end - self.start) * s

    def rate(self, tau):
        return jax.jvp(self.__call__, (tau,), (jnp.ones_like(tau),))[1]


class Prescribed(eqx.Module):
    """Prescribed gap eta(tau) and speed u_c/u_r (tau): piecewise-linear tables in reference units."""

    times: jnp.ndarray
    gap: jnp.ndarray
    speed: jnp.ndarray

    def eta(self, tau):
        return jnp.interp(tau, self.times, self.gap)

    def eta_rate(self, tau):
        return jax.jvp(self.eta, (tau,), (jnp.ones_like(tau),))[1]

    def u(self, tau):
        return jnp.interp(tau, self.times, self.speed)


__all__ = ["Loads", "Prescribed", "smoothstep"]
