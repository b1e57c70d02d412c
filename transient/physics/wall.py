"""Wall laws: how the coating's surface moves under the film pressure (docs/model.md section 2).

A wall law is a linear operator from the nodal pressure P (units p_r) to the gap opening it causes
(units h_r), and the inverse of its mass operator, which turns the film's volume-rate residual R into
dP/dtau. The film asks its wall law for both and assumes nothing else, so another law (a nonlocal,
incompressible or finite-thickness layer) plugs in here without touching the films.
"""

from __future__ import annotations

import abc

import equinox as eqx
import jax.numpy as jnp


class AbstractWallLaw(eqx.Module):
    """A linear, instantaneous elastic response of the wall, in reference units."""

    Lambda_r: eqx.AbstractVar[jnp.ndarray]
    """The compliance at the reference state (the law's own measure of softness)."""

    @abc.abstractmethod
    def opening(self, P):
        """Gap opening (units h_r) at the nodes for nodal pressure P (units p_r): H = eta + X^2 + opening(P)."""

    @abc.abstractmethod
    def pressure_rate(self, R):
        """dP/dtau from the film's volume-rate residual R, where d(opening(P))/dtau = R at every node."""

    @abc.abstractmethod
    def lift_rate(self, volume_rate):
        """d/dtau of the interior lift int P dX, from the film's volume rate sum_j w_j R_j (which the
        summation-by-parts films give exactly as boundary fluxes)."""


class Winkler(AbstractWallLaw):
    """Compressible thin layer (Winkler mattress): delta = -kappa p, kappa = h_e/(2G + lambda); in reference
    units the opening is Lambda_r P, local, and the mass operator is Lambda_r times the identity."""

    Lambda_r: jnp.ndarray

    def opening(self, P):
        return self.Lambda_r * P

    def pressure_rate(self, R):
        return R / self.Lambda_r

    def lift_rate(self, volume_rate):
        return volume_rate / self.Lambda_r


WALL_LAWS = {"winkler": Winkler}

__all__ = ["AbstractWallLaw", "WALL_LAWS", "Winkler"]
