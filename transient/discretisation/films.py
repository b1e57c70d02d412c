"""The time-dependent film on a truncated mapped grid with an exact far-field closure (docs/model.md section 6).

Reference scales (`transient.physics.Reference`): gap h_r, speed u_r, l_r = sqrt(2 a h_r),
p_r = mu u_r l_r/h_r^2, t_r = l_r/u_r, Lambda_r = kappa p_r/h_r. In them, with eta = h_f/h_r,
V = (u_c + a Omega)/u_r, W = (u_c - a Omega)/u_r and H = eta + X^2 + opening(P) (the wall law's; Lambda_r P
for a Winkler layer), the Reynolds equation reads

    d opening(P)/dtau = -dQ/dX - deta/dtau,      Q = -(H^3 P_X/12 + H V/2).

On `Truncated` (LGL nodes on |X| <= X_L) the collocation derivative and the quadrature are summation-by-parts:
sum_j w_j (D Q)_j = Q_N - Q_0 exactly, and the scheme conserves the film volume discretely. Beyond X_L the
deformation (~2 Lambda_r/X_L^3) is negligible against X^2 and the film is quasi-static, so the flux there is
Q(X) = Q_L - eta' (X - X_L) and the pressure is an integral of known functions: the tail fixes the boundary
flux Q^cl as a linear function of the boundary pressure, eta' and V, imposed weakly (SAT), and the tails of
int P, int X P and int tau are linear in (Q^cl, eta', V, W).

For comparison, `FiniteVolumeFilm` on `FiniteVolume`: second-order vertex-centred volumes uniform in s, the
same far-field closure imposed as the boundary fluxes.
"""

from __future__ import annotations

import abc

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from .. import _jax  # noqa: F401
from ..physics.wall import AbstractWallLaw
from . import spectral
from .grids import FiniteVolume, Truncated

_GL_U, _GL_W = np.polynomial.legendre.leggauss(24)
_GL_U, _GL_W = 0.5 * (_GL_U + 1.0), 0.5 * _GL_W  # on (0, 1)


def _tail_integrals(eta, L):
    """int_{X_L}^inf X^k/(eta + X^2)^m dX by Gauss-Legendre in u = X_L/X (smooth on [0, 1])."""
    u, w = jnp.asarray(_GL_U), jnp.asarray(_GL_W)
    den = eta * u**2 + L**2

    def I(k, m):
        return jnp.sum(w * L ** (k + 1) * u ** (2 * m - k - 2) / den**m)

    return {
        "T0": I(0, 3),
        "T1": I(1, 3),
        "T2": I(2, 3),
        "T3": I(3, 3),
        "U0": I(0, 2),
        "U1": I(1, 2),
        "U2": I(2, 2),
        "V0": I(0, 1),
    }


class AbstractFilm(eqx.Module):
    """A semi-discrete film: nodes X, quadrature weights, a wall law, and `evaluate`, a pure function of
    (P, eta, u = (V, eta', W)) in reference units."""

    X: eqx.AbstractVar[jnp.ndarray]
    weights: eqx.AbstractVar[jnp.ndarray]
    X_L: eqx.AbstractVar[jnp.ndarray]  # scalars as arrays, so that scenarios differing in values share one compilation
    wall: eqx.AbstractVar[AbstractWallLaw]

    @abc.abstractmethod
    def evaluate(self, P, eta, u) -> dict:
        """Gap H, the volume-rate residual R (d opening(P)/dtau = R), the integrated loads (tails included):
        keys H, R, lift_int, lift, moment, shear, drag, volume_rate."""

    @property
    def Lambda_r(self):
        """The wall's compliance at the reference state."""
        return self.wall.Lambda_r

    def pressure_rate(self, R):
        """dP/dtau from the residual R (the wall law's inverse mass operator)."""
        return self.wall.pressure_rate(R)

    def gap(self, P, eta):
        """H = eta + X^2 + opening(P) at the nodes."""
        return eta + self.X**2 + self.wall.opening(P)


class SpectralFilm(AbstractFilm):
    """The film on `Truncated` (LGL collocation, summation by parts)."""

    X: jnp.ndarray
    X_xi: jnp.ndarray
    weights: jnp.ndarray
    D: jnp.ndarray
    X_L: jnp.ndarray
    wall: AbstractWallLaw

    @classmethod
    def build(cls, grid: Truncated, wall: AbstractWallLaw) -> SpectralFilm:
        return cls(
            X=jnp.asarray(grid.X),
            X_xi=jnp.asarray(grid.X_xi),
            weights=jnp.asarray(grid.weights),
            D=jnp.asarray(spectral.lobatto_differentiation(grid.n)),
            X_L=jnp.asarray(float(grid.X_L)),
            wall=wall,
        )

    def evaluate(self, P, eta, u):
        V, deta, W = u[0], u[1], u[2]
        L = self.X_L
        H = self.gap(P, eta)
        P_X = (self.D @ P) / self.X_xi
        Q0, Qn, t = _closure(P[0], P[-1], eta, V, deta, L)
        # Q + eta' X is smooth in s (it tends to constants in the quasi-static far field), Q itself
        # grows like eta' X: differentiate the smooth one. -dQ/dX - eta' = -d(Q + eta' X)/dX.
        Qs = -(H**3 * P_X / 12.0 + H * V / 2.0) + deta * self.X
        R = -(self.D @ Qs) / self.X_xi
        R = R.at[-1].add((Qs[-1] - (Qn + deta * L)) / self.weights[-1])
        R = R.at[0].add(-(Qs[0] - (Q0 - deta * L)) / self.weights[0])
        interior = (self.weights @ P, self.weights @ (self.X * P), self.weights @ (P_X * H / 2.0 + W / H))
        return _with_tails(H, R, interior, Q0, Qn, t, V, deta, W, L)


def _closure(P0, Pn, eta, V, deta, L):
    """Boundary fluxes (Q(-X_L), Q(X_L)) of the quasi-static far field, linear in the boundary
    pressures, eta' and V, and the tail integrals they need."""
    t = _tail_integrals(eta, L)
    J0, JH, K = t["T0"], t["U0"], t["T1"] - L * t["T0"]
    Qn = (Pn + 12.0 * deta * K - 6.0 * V * JH) / (12.0 * J0)
    Q0 = -(P0 + 12.0 * deta * K + 6.0 * V * JH) / (12.0 * J0)
    return Q0, Qn, t


def _with_tails(H, R, interior, Q0, Qn, t, V, deta, W, L):
    """The evaluation's dictionary: the interior integrals (int P, int X P, int tau over |X| <= X_L)
    completed by the far-field tails."""
    lift_int, moment_int, shear_int = interior
    lift = (
        lift_int
        + 12.0 * (Qn - Q0) * (t["T1"] - L * t["T0"])
        - 24.0 * deta * (t["T2"] - 2 * L * t["T1"] + L**2 * t["T0"])
    )
    moment = moment_int + 6.0 * (Qn + Q0) * (t["T2"] - L**2 * t["T0"]) + 6.0 * V * (t["U2"] - L**2 * t["U0"])
    shear = shear_int - 6.0 * (Qn + Q0) * t["U0"] + 2.0 * (W - 3.0 * V) * t["V0"]
    return {
        "H": H,
        "R": R,
        "lift_int": lift_int,
        "lift": lift,
        "moment": moment,
        "shear": shear,
        "drag": 2.0 * moment + shear,
        "volume_rate": -(Qn - Q0) - 2.0 * L * deta,  # = sum of (weights x R) exactly: the schemes conserve volume
    }


class FiniteVolumeFilm(AbstractFilm):
    """The same film on `FiniteVolume` cells: fluxes at the faces from two-point differences and the
    face gap (the mean pressure there), the far-field closure fluxes at X = +-X_L; integrals by the
    midpoint rule in s. Every rate depends on three neighbouring pressures, eta and u."""

    X: jnp.ndarray
    faces: jnp.ndarray
    dX: jnp.ndarray  # node spacings X_{i+1} - X_i
    weights: jnp.ndarray
    X_L: jnp.ndarray
    wall: AbstractWallLaw

    @classmethod
    def build(cls, grid: FiniteVolume, wall: AbstractWallLaw) -> FiniteVolumeFilm:
        X = grid.X
        return cls(
            X=jnp.asarray(X),
            faces=jnp.asarray(grid.faces),
            dX=jnp.asarray(np.diff(X)),
            weights=jnp.asarray(grid.weights),
            X_L=jnp.asarray(float(grid.X_L)),
            wall=wall,
        )

    def evaluate(self, P, eta, u):
        V, deta, W = u[0], u[1], u[2]
        L = self.X_L
        H = self.gap(P, eta)
        dP = P[1:] - P[:-1]
        opening = self.wall.opening(P)
        Hf = eta + self.faces**2 + 0.5 * (opening[1:] + opening[:-1])
        Qf = -(Hf**3 * dP / self.dX / 12.0 + Hf * V / 2.0)
        Q0, Qn, t = _closure(P[0], P[-1], eta, V, deta, L)
        Q = jnp.concatenate([Q0[None], Qf, Qn[None]])
        R = -(Q[1:] - Q[:-1]) / self.weights - deta
        interior = (self.weights @ P, self.weights @ (self.X * P), jnp.sum(dP * Hf) / 2.0 + self.weights @ (W / H))
        return _with_tails(H, R, interior, Q0, Qn, t, V, deta, W, L)


def build_film(grid: Truncated | FiniteVolume, wall: AbstractWallLaw) -> AbstractFilm:
    """The film of a grid's discretisation, with this wall law."""
    if isinstance(grid, Truncated):
        return SpectralFilm.build(grid, wall)
    return FiniteVolumeFilm.build(grid, wall)


__all__ = ["AbstractFilm", "FiniteVolumeFilm", "SpectralFilm", "build_film"]
