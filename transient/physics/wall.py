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


class Incompressible(AbstractWallLaw):
    """Thin incompressible layer: delta = (h_e^3/(3G)) p_xx, the opening -Lambda_r P_XX (Lambda_r = h_e^3 p_r/(3 G l_r^2
    h_r)), nonlocal. Its mass operator M = Lambda_r (-d^2/dX^2) has constants and lines in its kernel; at the two end
    nodes, where the film meets the quasi-static far field, its rows are Lambda_r times those of the identity, so that
    the weakly imposed far-field closure relaxes there as it does for a Winkler layer (docs/wall_laws.md section 5; the
    steady state does not depend on those rows). Built once per grid: M^{-1} and w^T M^{-1} as matrices."""

    Lambda_r: jnp.ndarray
    D2: jnp.ndarray  # d^2/dX^2 at the nodes
    M_inv: jnp.ndarray  # M^{-1} Lambda_r
    lift_row: jnp.ndarray  # w^T M^{-1} Lambda_r

    @classmethod
    def build(cls, Lambda_r, D_X: np.ndarray, weights: np.ndarray) -> Incompressible:
        """From the nodal derivative d/dX (a matrix) and the quadrature weights of a grid."""
        D2 = D_X @ D_X
        M = -D2.copy()
        M[0], M[-1] = 0.0, 0.0
        M[0, 0] = M[-1, -1] = 1.0
        M_inv = np.linalg.inv(M)
        return cls(
            Lambda_r=jnp.asarray(Lambda_r),
            D2=jnp.asarray(D2),
            M_inv=jnp.asarray(M_inv),
            lift_row=jnp.asarray(weights @ M_inv),
        )

    def opening(self, P):
        return -self.Lambda_r * (self.D2 @ P)

    def pressure_rate(self, R):
        return (self.M_inv @ R) / self.Lambda_r

    def lift_rate(self, R, volume_rate):
        return (self.lift_row @ R) / self.Lambda_r


WALL_LAWS = {"winkler": Winkler, "incompressible": Incompressible}


def wall_law(name: str, Lambda_r: float, grid) -> AbstractWallLaw:
    """The law `name` at compliance Lambda_r on a grid (nonlocal laws need a `Truncated` spectral grid)."""
    if name == "winkler":
        return Winkler(Lambda_r=jnp.asarray(Lambda_r))
    if name == "incompressible":
        D_X = getattr(grid, "D_X", None)
        if D_X is None:  # scenarios are refused earlier, naming solver.discretisation (`transient.planning`)
            raise ValueError(
                f"the incompressible wall law needs a spectral (Truncated) grid, not {type(grid).__name__}"
            )
        return Incompressible.build(Lambda_r, D_X, grid.weights)
    raise ValueError(f"wall law {name!r} is invalid: allowed {list(WALL_LAWS)}")


__all__ = ["AbstractWallLaw", "Incompressible", "WALL_LAWS", "Winkler", "wall_law"]
