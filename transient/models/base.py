"""The interface every model of the cylinder's motion implements (the integrator and the recorders need no more)."""

from __future__ import annotations

import abc
from typing import NamedTuple

import equinox as eqx
import jax

from .loads import Loads, Prescribed
from .scenes import SCENES


class Elimination(NamedTuple):
    """What `solve` returns: the algebraic unknowns u = (V, eta', W) at (tau, y), and the film quantities
    there (reference units; at least lift, drag and shear, the integrated loads on the cylinder)."""

    u: jax.Array
    film: dict


class AbstractSystem(eqx.Module):
    """A model of the coupled motion in reference units: state y, time tau, scene (`SCENES`), loads."""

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

__all__ = ["OBSERVED", "SCENES", "AbstractSystem", "Elimination"]
