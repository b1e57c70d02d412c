"""The interface every model of the cylinder's motion implements (the integrator and the recorders need no more)."""

from __future__ import annotations

import abc
from typing import NamedTuple

import equinox as eqx
import jax
import jax.numpy as jnp

from .loads import Loads, Prescribed


class Elimination(NamedTuple):
    """What `solve` returns: the algebraic unknowns u = (V, eta', W) at (tau, y), and the film quantities
    there (reference units; at least lift, drag and shear, the integrated loads on the cylinder)."""

    u: jax.Array
    film: dict


class AbstractSystem(eqx.Module):
    """A model of the coupled motion in reference units: state y, time tau, scene (a registered scene's name, `scenes`), loads."""

    loads: eqx.AbstractVar[Loads]
    prescribed: eqx.AbstractVar[Prescribed | None]
    theta_rate: eqx.AbstractVar[jax.Array]  # l_r/(2a): dtheta/dtau = theta_rate (V - W)
    scene: eqx.AbstractVar[str]

    @property
    @abc.abstractmethod
    def n_nodes(self) -> int:
        """Number of pressure nodes in the state (0 when the pressure is slaved to the motion)."""

    @abc.abstractmethod
    def split(self, y):
        """(P or None, eta, X_c, theta) from the state."""

    @abc.abstractmethod
    def solve(self, tau, y) -> Elimination:
        """The algebraic unknowns and the film quantities at (tau, y)."""

    @abc.abstractmethod
    def rhs(self, tau, y, args=None):
        """dy/dtau (diffrax's vector field signature)."""

    @abc.abstractmethod
    def observe(self, tau, y) -> dict:
        """Everything recorded at a saved time, in reference units (keys of `OBSERVED`)."""

    @abc.abstractmethod
    def steady_measure(self, tau, y):
        """|d eta/dtau|/|eta| in units of the model's gap time: the steady stop rule's value, also recorded."""

    @abc.abstractmethod
    def min_gap(self, tau, y):
        """The minimum film thickness (units h_r): the contact stop rule's value."""


class AbstractSlavedSystem(AbstractSystem):
    """A model whose film pressure is slaved to the motion (no pressure nodes): state y = (eta, X_c, theta). A model
    gives the unknowns (V, eta', W) at (tau, eta), the loads on the cylinder (`solve`), the pressure profile it
    records on its output grid `X`, and its steady measure."""

    X: eqx.AbstractVar[jax.Array]  # output grid for the pressure

    @abc.abstractmethod
    def unknowns(self, tau, eta):
        """(V, eta', W) at (tau, eta)."""

    @abc.abstractmethod
    def pressure(self, eta, V, deta):
        """The recorded pressure profile on `X` (units p_r)."""

    @abc.abstractmethod
    def deformed_min_gap(self, eta, P):
        """The smallest film thickness on `X` under the pressure profile P (units h_r), as recorded."""

    @property
    def n_nodes(self) -> int:
        return 0

    def split(self, y):
        return None, y[0], y[1], y[2]

    def rhs(self, tau, y, args=None):
        V, deta, W = self.unknowns(tau, y[0])
        return jnp.stack([deta, 0.5 * (V + W), self.theta_rate * (V - W)])

    def observe(self, tau, y):
        eta = y[0]
        (V, deta, W), forces = self.solve(tau, y)
        lz, lx, lt = self.loads(tau)
        P = self.pressure(eta, V, deta)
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
            "min_gap": self.deformed_min_gap(eta, P),
            "pressure": P,
            "steady_measure": self.steady_measure(tau, y),
        }

    def min_gap(self, tau, y):
        """The gap at the contact point, eta: the contact stop rule's value (the slaved models' deformation is
        small against it)."""
        return y[0]


OBSERVED = (
    "eta",
    "Xc",
    "theta",
    "V",
    "deta",
    "W",
    "lift",
    "drag",
    "shear",
    "load_lift",
    "load_drag",
    "load_torque",
    "min_gap",
    "pressure",
    "steady_measure",
)
"""Keys of `AbstractSystem.observe`."""

__all__ = ["OBSERVED", "AbstractSlavedSystem", "AbstractSystem", "Elimination"]
