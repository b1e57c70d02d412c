"""The time-dependent film on a truncated mapped grid with an exact far-field closure.

Reference scales (`Reference`): gap h_r, speed u_r, l_r = sqrt(2 a h_r), p_r = mu u_r l_r/h_r^2,
t_r = l_r/u_r, Lambda_r = kappa p_r/h_r. In them, with eta = h_f/h_r, V = (u_c + a Omega)/u_r,
W = (u_c - a Omega)/u_r and H = eta + X^2 + Lambda_r P, the Reynolds equation of PHYSICS.md
section 2 reads

    Lambda_r dP/dtau = -dQ/dX - deta/dtau,      Q = -(H^3 P_X/12 + H V/2).

Grid (`Truncated`): |X| <= X_L, X = c tan(s), s = s_L xi on Legendre-Gauss-Lobatto nodes xi, so the
collocation derivative and the quadrature are summation-by-parts: sum_j w_j (D Q)_j = Q_N - Q_0
exactly, and the scheme conserves the film volume discretely. Beyond X_L the deformation
Lambda_r P ~ 2 Lambda_r/X_L^3 is negligible against X^2 and the film is quasi-static, so the flux
there is Q(X) = Q_L - eta' (X - X_L) and the pressure is an integral of known functions: the tail
fixes the boundary flux Q^cl as a linear function of the boundary pressure, eta' and V, imposed
weakly (SAT), and the tails of int P, int X P and int tau are linear in (Q^cl, eta', V, W).

Second grid, for comparison (`FiniteVolume`, `FiniteVolumeFilm`): second-order vertex-centred volumes
uniform in s, the same far-field closure imposed as the boundary fluxes.
"""

from __future__ import annotations

import dataclasses
import math
from typing import ClassVar

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from . import _jax  # noqa: F401
from . import closed_forms as cf
from . import spectral
from .params import Parameters


@dataclasses.dataclass(frozen=True)
class Reference:
    """Reference scales (SI): gap h [m], speed u [m/s]; the rest derived."""

    h: float
    u: float
    radius: float
    viscosity: float
    kappa: float

    @property
    def l(self) -> float:
        """l_r = sqrt(2 a h_r) [m]."""
        return math.sqrt(2.0 * self.radius * self.h)

    @property
    def p(self) -> float:
        """p_r = mu u_r l_r/h_r^2 [Pa]."""
        return self.viscosity * self.u * self.l / self.h**2

    @property
    def t(self) -> float:
        """t_r = l_r/u_r [s]."""
        return self.l / self.u

    @property
    def Lambda(self) -> float:
        """Lambda_r = kappa p_r/h_r: the compliance at the reference state."""
        return self.kappa * self.p / self.h

    @property
    def lift(self) -> float:
        """Force per length of unit int P dX: p_r l_r = 2 mu u_r a/h_r [N/m]."""
        return self.p * self.l

    @property
    def shear_force(self) -> float:
        """Force per length of unit (2 int X P + int tau) dX: mu u_r l_r/h_r [N/m]."""
        return self.viscosity * self.u * self.l / self.h

    @property
    def torque(self) -> float:
        """Torque per length of unit int tau dX: a mu u_r l_r/h_r [N m/m]."""
        return self.radius * self.shear_force

    @classmethod
    def for_parameters(cls, p: Parameters, h: float | None = None) -> "Reference":
        """The closed-form steady state for a compliant layer; for a rigid wall (or when h is
        given) the gap h and the rigid-wall drag speed W sin(alpha) h^(1/2)/(2 sqrt(2) pi mu a^(1/2))."""
        a, mu = p.cylinder.radius, p.liquid.viscosity
        if h is None and p.layer.kappa > 0:
            c = cf.buoyancy_closed_form(p)
            return cls(h=c.h_f, u=c.u_c, radius=a, viscosity=mu, kappa=p.layer.kappa)
        if h is None:
            raise ValueError("a rigid wall has no steady gap: give the reference gap h")
        u = p.weight * math.sin(p.incline.alpha) / cf.drag_scale(mu, 1.0, a, h)  # the drag is linear in u_c
        return cls(h=h, u=u, radius=a, viscosity=mu, kappa=p.layer.kappa)


def _check_domain(X_L: float, c: float) -> None:
    if not 10.0 <= X_L <= 1e5:
        raise ValueError(f"domain_half_width = {X_L} is invalid: allowed [10, 1e5] contact lengths")
    if not 0.05 <= c <= 100.0:
        raise ValueError(f"map_scale = {c} is invalid: allowed [0.05, 100]")


@dataclasses.dataclass(frozen=True)
class _Mapped:
    """Nodes xi in [-1, 1] on |X| <= X_L (units of l_r) through X = c tan(s), s = s_L xi."""

    kind: ClassVar[str]
    n_max: ClassVar[int]
    n: int
    X_L: float = 30.0
    c: float = 1.0

    def __post_init__(self):
        if not 8 <= self.n <= self.n_max:
            raise ValueError(f"grid_n = {self.n} is invalid: allowed [8, {self.n_max}] for the {self.kind} grid")
        _check_domain(self.X_L, self.c)

    @property
    def xi(self) -> np.ndarray:
        raise NotImplementedError

    @property
    def s_L(self) -> float:
        return math.atan(self.X_L / self.c)

    @property
    def X(self) -> np.ndarray:
        X = self.c * np.tan(self.s_L * self.xi)
        X[0], X[-1] = -self.X_L, self.X_L
        return X


@dataclasses.dataclass(frozen=True)
class Truncated(_Mapped):
    """LGL grid: n + 1 Legendre-Gauss-Lobatto nodes in xi, clustered near the contact in X."""

    kind: ClassVar[str] = "spectral"
    n_max: ClassVar[int] = 512
    n: int = 64

    @property
    def xi(self) -> np.ndarray:
        return spectral.lobatto_nodes(self.n)

    @property
    def X_xi(self) -> np.ndarray:
        """dX/dxi at the nodes."""
        return self.c * self.s_L / np.cos(self.s_L * self.xi) ** 2

    @property
    def omega(self) -> np.ndarray:
        """Quadrature weights in X."""
        return spectral.lobatto_weights(self.n) * self.X_xi

    def interpolate(self, values: np.ndarray, X: np.ndarray) -> np.ndarray:
        """The nodal values' polynomial interpolant in xi, evaluated at points X (|X| <= X_L)."""
        xi = np.arctan(np.asarray(X, dtype=float) / self.c) / self.s_L
        return spectral.interpolate(np.asarray(values, dtype=float), np.atleast_1d(xi), self.xi)

    def build_film(self, Lambda_r: float) -> "Film":
        return Film.build(self, Lambda_r)


@dataclasses.dataclass(frozen=True)
class FiniteVolume(_Mapped):
    """Second-order vertex-centred finite volumes: n + 1 nodes uniform in xi, control-volume faces at the
    midpoints in xi (half volumes at the two ends)."""

    kind: ClassVar[str] = "finite_volume"
    n_max: ClassVar[int] = 8192
    n: int = 512

    @property
    def xi(self) -> np.ndarray:
        return np.linspace(-1.0, 1.0, self.n + 1)

    @property
    def faces(self) -> np.ndarray:
        xi = self.xi
        return self.c * np.tan(self.s_L * 0.5 * (xi[1:] + xi[:-1]))

    @property
    def omega(self) -> np.ndarray:
        """Control-volume widths in X (they sum to 2 X_L): the quadrature weights."""
        edges = np.concatenate([[-self.X_L], self.faces, [self.X_L]])
        return np.diff(edges)

    def interpolate(self, values: np.ndarray, X: np.ndarray) -> np.ndarray:
        """Piecewise-linear interpolant of the nodal values at points X (|X| <= X_L)."""
        return np.interp(np.asarray(X, dtype=float), self.X, np.asarray(values, dtype=float))

    def build_film(self, Lambda_r: float) -> "FiniteVolumeFilm":
        return FiniteVolumeFilm.build(self, Lambda_r)


_GL_U, _GL_W = np.polynomial.legendre.leggauss(24)
_GL_U, _GL_W = 0.5 * (_GL_U + 1.0), 0.5 * _GL_W  # on (0, 1)


def _tail_integrals(eta, L):
    """int_{X_L}^inf X^k/(eta + X^2)^m dX by Gauss-Legendre in u = X_L/X (smooth on [0, 1])."""
    u, w = jnp.asarray(_GL_U), jnp.asarray(_GL_W)
    den = eta * u**2 + L**2

    def I(k, m):
        return jnp.sum(w * L ** (k + 1) * u ** (2 * m - k - 2) / den**m)

    return {
        "T0": I(0, 3), "T1": I(1, 3), "T2": I(2, 3), "T3": I(3, 3),
        "U0": I(0, 2), "U1": I(1, 2), "U2": I(2, 2),
        "V0": I(0, 1),
    }


class Film(eqx.Module):
    """Semi-discrete film operator: everything is a pure function of (P, eta, u = (V, eta', W))."""

    X: jnp.ndarray
    X_xi: jnp.ndarray
    omega: jnp.ndarray
    D: jnp.ndarray
    X_L: jnp.ndarray  # scalars as arrays, so that scenarios differing in values share one compilation
    Lambda_r: jnp.ndarray

    @classmethod
    def build(cls, grid: Truncated, Lambda_r: float) -> "Film":
        return cls(
            X=jnp.asarray(grid.X),
            X_xi=jnp.asarray(grid.X_xi),
            omega=jnp.asarray(grid.omega),
            D=jnp.asarray(spectral.lobatto_differentiation(grid.n)),
            X_L=jnp.asarray(float(grid.X_L)),
            Lambda_r=jnp.asarray(float(Lambda_r)),
        )

    def evaluate(self, P, eta, u):
        """Gap, fluxes, the rate R (Lambda_r dP/dtau = R) and the integrated loads, tails included."""
        V, deta, W = u[0], u[1], u[2]
        L = self.X_L
        H = eta + self.X**2 + self.Lambda_r * P
        P_X = (self.D @ P) / self.X_xi
        Q0, Qn, t = _closure(P[0], P[-1], eta, V, deta, L)
        # Q + eta' X is smooth in s (it tends to constants in the quasi-static far field), Q itself
        # grows like eta' X: differentiate the smooth one. -dQ/dX - eta' = -d(Q + eta' X)/dX.
        Qs = -(H**3 * P_X / 12.0 + H * V / 2.0) + deta * self.X
        R = -(self.D @ Qs) / self.X_xi
        R = R.at[-1].add((Qs[-1] - (Qn + deta * L)) / self.omega[-1])
        R = R.at[0].add(-(Qs[0] - (Q0 - deta * L)) / self.omega[0])
        interior = (self.omega @ P, self.omega @ (self.X * P), self.omega @ (P_X * H / 2.0 + W / H))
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
    lift = lift_int + 12.0 * (Qn - Q0) * (t["T1"] - L * t["T0"]) - 24.0 * deta * (
        t["T2"] - 2 * L * t["T1"] + L**2 * t["T0"]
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


class FiniteVolumeFilm(eqx.Module):
    """The same film on `FiniteVolume` cells: fluxes at the faces from two-point differences and the
    face gap (the mean pressure there), the far-field closure fluxes at X = +-X_L; integrals by the
    midpoint rule in s. Every rate depends on three neighbouring pressures, eta and u."""

    X: jnp.ndarray
    faces: jnp.ndarray
    dX: jnp.ndarray  # node spacings X_{i+1} - X_i
    omega: jnp.ndarray
    X_L: jnp.ndarray
    Lambda_r: jnp.ndarray

    @classmethod
    def build(cls, grid: FiniteVolume, Lambda_r: float) -> "FiniteVolumeFilm":
        X = grid.X
        return cls(
            X=jnp.asarray(X),
            faces=jnp.asarray(grid.faces),
            dX=jnp.asarray(np.diff(X)),
            omega=jnp.asarray(grid.omega),
            X_L=jnp.asarray(float(grid.X_L)),
            Lambda_r=jnp.asarray(float(Lambda_r)),
        )

    def evaluate(self, P, eta, u):
        """As `Film.evaluate`."""
        V, deta, W = u[0], u[1], u[2]
        L = self.X_L
        H = eta + self.X**2 + self.Lambda_r * P
        dP = P[1:] - P[:-1]
        Hf = eta + self.faces**2 + self.Lambda_r * 0.5 * (P[1:] + P[:-1])
        Qf = -(Hf**3 * dP / self.dX / 12.0 + Hf * V / 2.0)
        Q0, Qn, t = _closure(P[0], P[-1], eta, V, deta, L)
        Q = jnp.concatenate([Q0[None], Qf, Qn[None]])
        R = -(Q[1:] - Q[:-1]) / self.omega - deta
        interior = (self.omega @ P, self.omega @ (self.X * P), jnp.sum(dP * Hf) / 2.0 + self.omega @ (W / H))
        return _with_tails(H, R, interior, Q0, Qn, t, V, deta, W, L)


GRIDS = {"spectral": Truncated, "finite_volume": FiniteVolume}


def make_grid(discretisation: str = "spectral", n: int | None = None, X_L: float = 30.0, c: float = 1.0):
    """The grid of a discretisation (`GRIDS`); n defaults to 64 (spectral) or 512 (finite volumes)."""
    if discretisation not in GRIDS:
        raise ValueError(f"solver.discretisation = {discretisation!r} is invalid: allowed {list(GRIDS)}")
    grid = GRIDS[discretisation]
    return grid(X_L=X_L, c=c) if n is None else grid(n=n, X_L=X_L, c=c)

