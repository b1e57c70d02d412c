"""The rigid wall (kappa = 0): the pressure slaved to the motion in closed form, an ODE for (eta, X_c, theta)."""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp

from .base import AbstractSystem, Elimination
from .loads import Loads, Prescribed


def rigid_unknowns(tau, eta, loads: Loads, prescribed: Prescribed | None, scene: str):
    """(V, eta', W) on a rigid wall at gap eta: from the closed-form loads of `RigidSystem`, or the
    prescribed kinematics (torque-free, so W = V)."""
    if scene == "prescribed":
        V = prescribed.u(tau)
        return jnp.stack([V, prescribed.eta_rate(tau), V])
    lz, lx, lt = loads(tau)
    r = jnp.sqrt(eta)
    deta = -2.0 * eta**1.5 * lz / (3.0 * jnp.pi)
    tq = 0.0 if scene == "held" else lt
    # drag 2 pi V/r + pi (W - V)/r = l_x and torque pi (W - V)/r = tq (held: W = V, torque recorded)
    V = (lx - tq) * r / (2.0 * jnp.pi)
    return jnp.stack([V, deta, V + tq * r / jnp.pi])


def rigid_pressure(X, eta, V, deta):
    """Rigid-wall lubrication pressure (units p_r) for sliding V and squeeze eta' at gap eta."""
    return (2.0 * V * X - 3.0 * deta) / (eta + X**2) ** 2


class RigidSystem(AbstractSystem):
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
    scene: str = eqx.field(static=True)

    @property
    def n_nodes(self) -> int:
        return 0

    def split(self, y):
        return None, y[0], y[1], y[2]

    def solve(self, tau, y):
        eta = y[0]
        u = rigid_unknowns(tau, eta, self.loads, self.prescribed, self.scene)
        V, deta, W = u
        r = jnp.sqrt(eta)
        shear = jnp.pi * (W - V) / r
        forces = {"lift": -3.0 * jnp.pi * deta / (2.0 * eta**1.5), "drag": 2.0 * jnp.pi * V / r + shear, "shear": shear}
        return Elimination(u, forces)

    def rhs(self, tau, y, args=None):
        V, deta, W = self.solve(tau, y).u
        return jnp.stack([deta, 0.5 * (V + W), self.theta_rate * (V - W)])

    def observe(self, tau, y):
        eta = y[0]
        (V, deta, W), forces = self.solve(tau, y)
        lz, lx, lt = self.loads(tau)
        return {
            "eta": eta,
            "Xc": y[1],
            "theta": y[2],
            "V": V,
            "deta": deta,
            "W": W,
            **forces,
            "load_lift": lz,
            "load_drag": lx,
            "load_torque": lt,
            "min_gap": eta,
            "pressure": rigid_pressure(self.X, eta, V, deta),
            "steady_measure": self.steady_measure(tau, y),
        }

    def steady_measure(self, tau, y):
        """|eta'|/eta x gap time; under buoyancy it is 2 eta^(1/2) and never falls to a steady tolerance
        before contact, and with a prescribed gap it is the prescribed rate."""
        return jnp.abs(self.solve(tau, y).u[1]) / y[0] * self.gap_time

    def min_gap(self, tau, y):
        return y[0]


__all__ = ["RigidSystem", "rigid_pressure", "rigid_unknowns"]
