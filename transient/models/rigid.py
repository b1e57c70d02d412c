"""The rigid wall (kappa = 0): the pressure slaved to the motion in closed form, an ODE for (eta, X_c, theta)."""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp

from . import scenes
from .base import AbstractSlavedSystem, Elimination
from .loads import Loads, Prescribed


def rigid_unknowns(tau, eta, loads: Loads, prescribed: Prescribed | None, scene: str, args):
    """(V, eta', W) on a rigid wall at gap eta: the scene's balance of the closed-form loads of `RigidSystem`
    (`AbstractScene.rigid_unknowns`; `args`: its `arguments`)."""
    return scenes.get(scene).rigid_unknowns(tau, eta, loads, prescribed, args)


def rigid_pressure(X, eta, V, deta):
    """Rigid-wall lubrication pressure (units p_r) for sliding V and squeeze eta' at gap eta."""
    return (2.0 * V * X - 3.0 * deta) / (eta + X**2) ** 2


class RigidSystem(AbstractSlavedSystem):
    """Rigid wall (kappa = 0): the pressure is slaved to the motion and known in closed form.

    With H = eta + X^2: P = (2 V X - 3 eta')/H^2, int P dX = -3 pi eta'/(2 eta^(3/2)),
    int X P dX = pi V/eta^(1/2), int tau dX = pi (W - V)/eta^(1/2). The state is (eta, X_c, theta);
    no pressure PDE is solved. Under buoyancy eta^(-1/2) grows linearly: h_f ~ t^(-2).
    """

    X: jnp.ndarray  # output grid for the pressure
    loads: Loads
    theta_rate: jnp.ndarray
    gap_time: jnp.ndarray  # 3 pi/l_z: the time in which eta^(-1/2) grows by one under the full lift load
    prescribed: Prescribed | None
    scene_args: jnp.ndarray  # the scene's `arguments`
    scene: str = eqx.field(static=True)

    def unknowns(self, tau, eta):
        return rigid_unknowns(tau, eta, self.loads, self.prescribed, self.scene, self.scene_args)

    def solve(self, tau, y):
        eta = y[0]
        u = self.unknowns(tau, eta)
        V, deta, W = u
        r = jnp.sqrt(eta)
        shear = jnp.pi * (W - V) / r
        forces = {"lift": -3.0 * jnp.pi * deta / (2.0 * eta**1.5), "drag": 2.0 * jnp.pi * V / r + shear, "shear": shear}
        return Elimination(u, forces)

    def pressure(self, eta, V, deta):
        return rigid_pressure(self.X, eta, V, deta)

    def deformed_min_gap(self, eta, P):
        return eta  # nothing deforms

    def steady_measure(self, tau, y):
        """|eta'|/eta x gap time; under buoyancy it is 2 eta^(1/2) and never falls to a steady tolerance
        before contact, and with a prescribed gap it is the prescribed rate."""
        return jnp.abs(self.unknowns(tau, y[0])[1]) / y[0] * self.gap_time


__all__ = ["RigidSystem", "rigid_pressure", "rigid_unknowns"]
