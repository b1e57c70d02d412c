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
import numpy as np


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
    def lift_rate(self, R, volume_rate):
        """d/dtau of the interior lift sum_j w_j P_j, from the residual R or the film's volume rate sum_j w_j R_j
        (which the summation-by-parts films give exactly as boundary fluxes)."""


class Winkler(AbstractWallLaw):
    """Compressible thin layer (Winkler mattress): delta = -kappa p, kappa = h_e/(2G + lambda); in reference
    units the opening is Lambda_r P, local, and the mass operator is Lambda_r times the identity."""

    Lambda_r: jnp.ndarray

    def opening(self, P):
        return self.Lambda_r * P

    def pressure_rate(self, R):
        return R / self.Lambda_r

    def lift_rate(self, R, volume_rate):
        return volume_rate / self.Lambda_r


class AbstractNonlocalLaw(AbstractWallLaw):
    """A nonlocal law: the opening Lambda_r Op P with a dense operator Op built once per grid, and the mass operator
    M (Op, or Op with rows changed where the film meets the far field), kept as M^{-1} and w^T M^{-1}."""

    Op: eqx.AbstractVar[jnp.ndarray]  # opening per unit Lambda_r at the nodes
    M_inv: eqx.AbstractVar[jnp.ndarray]
    lift_row: eqx.AbstractVar[jnp.ndarray]  # w^T M^{-1}

    @staticmethod
    def _operators(Lambda_r, Op: np.ndarray, M: np.ndarray, weights: np.ndarray) -> dict:
        M_inv = np.linalg.inv(M)
        return {
            "Lambda_r": jnp.asarray(Lambda_r),
            "Op": jnp.asarray(Op),
            "M_inv": jnp.asarray(M_inv),
            "lift_row": jnp.asarray(weights @ M_inv),
        }

    def opening(self, P):
        return self.Lambda_r * (self.Op @ P)

    def pressure_rate(self, R):
        return (self.M_inv @ R) / self.Lambda_r

    def lift_rate(self, R, volume_rate):
        return (self.lift_row @ R) / self.Lambda_r


class Incompressible(AbstractNonlocalLaw):
    """Thin incompressible layer: delta = (h_e^3/(3G)) p_xx, the opening -Lambda_r P_XX (Lambda_r = h_e^3 p_r/(3 G l_r^2
    h_r)). Its mass operator M = -d^2/dX^2 has constants and lines in its kernel; at the two end nodes, where the film
    meets the quasi-static far field, its rows are those of the identity, so that the weakly imposed far-field closure
    relaxes there as it does for a Winkler layer (docs/wall_laws.md section 5; the steady state does not depend on
    those rows)."""

    Lambda_r: jnp.ndarray
    Op: jnp.ndarray
    M_inv: jnp.ndarray
    lift_row: jnp.ndarray

    @classmethod
    def build(cls, Lambda_r, D_X: np.ndarray, weights: np.ndarray) -> Incompressible:
        """From the nodal derivative d/dX (a matrix) and the quadrature weights of a grid."""
        Op = -(D_X @ D_X)
        M = Op.copy()
        M[0], M[-1] = 0.0, 0.0
        M[0, 0] = M[-1, -1] = 1.0
        return cls(**cls._operators(Lambda_r, Op, M, weights))


class ElasticLayer(AbstractNonlocalLaw):
    """The exact linear-elastic layer bonded to a rigid base (any thickness, any Poisson ratio): the opening
    Lambda_r A P with A the influence operator of the multiplier K(kappa tau)/(kappa K(tau)) on the truncated grid
    (tau = h_e/l_r), the far-field pressure tails included (`transient.discretisation.influence.truncated_operator`),
    and Lambda_r = (1 - nu) p_r l_r K(tau)/(G h_r), the compliance at the contact wavenumber (Winkler's or the
    incompressible layer's own in their limits). Its mass operator is A itself: positive definite, with its smallest
    eigenvalues ~ tau^2/X_L^2 of its largest at nu = 1/2 (docs/wall_laws.md section 6)."""

    Lambda_r: jnp.ndarray
    Op: jnp.ndarray
    M_inv: jnp.ndarray
    lift_row: jnp.ndarray

    @classmethod
    def build(cls, Lambda_r, A: np.ndarray, weights: np.ndarray) -> ElasticLayer:
        """From the influence operator A on a grid and its quadrature weights."""
        return cls(**cls._operators(Lambda_r, A, A, weights))


__all__ = ["AbstractNonlocalLaw", "AbstractWallLaw", "ElasticLayer", "Incompressible", "Winkler"]
