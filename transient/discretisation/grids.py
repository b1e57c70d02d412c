"""Grids in the lubrication coordinate X = x/l (units of the contact length), all built on the map X = c tan(s).

- `WholeLine` (steady problems): s = (pi/2) xi on Chebyshev-Lobatto nodes xi. The map sends the ends to
  X = +-inf, so no domain truncation: P ~ 1/X^3 becomes P ~ cos^3 s, analytic at s = +-pi/2, and
  1 + X^2 = sec^2 s for c = 1, so the rigid-wall pressure 2 sin s cos^3 s is entire in s. Every integrand
  the steady problem needs is written without division by cos s (`transient.models.steady`), so the
  spectral accuracy survives at the ends.
- `Truncated` (the transient film): |X| <= X_L, s = s_L xi on Legendre-Gauss-Lobatto nodes xi, so the
  collocation derivative and the quadrature are summation-by-parts; the far field beyond X_L is closed
  exactly by the film (`films`).
- `FiniteVolume` (for comparison): n + 1 nodes uniform in xi on the same truncated map, faces at the
  midpoints.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from typing import ClassVar

import numpy as np

from .. import defaults
from ..errors import SettingError, check_range
from . import spectral

DOMAIN_HALF_WIDTH = (10.0, 1e5)
"""Allowed X_L [contact lengths], closed."""
MAP_SCALE = (0.05, 100.0)
"""Allowed map scale c [contact lengths], closed."""


CLUSTER_SHARE = 1.0 / math.pi
"""A clustered `WholeLine`'s weight of each pair of clusters against the uniform part (about half the nodes in them)."""


@dataclasses.dataclass(frozen=True)
class WholeLine:
    """Mapped Chebyshev grid over the whole line: n + 1 nodes, map scale c (in units of l); `cluster` = (X_a, X_b, w)
    gathers nodes at X_a and X_b over a width w (the edges of a deep contact, where the film's boundary layers are)
    through s = (pi/2) sigma(xi), the inverse of the analytic
        xi(sigma) = [sigma + A (atan((sigma - sigma_a)/eps_a) + atan((sigma - sigma_b)/eps_b)) - m]/N,
    A = CLUSTER_SHARE, sigma_a, eps_a the images of X_a and w (sigma = (2/pi) atan(X/c)), m and N so that
    xi(+-1) = +-1; () is the plain map sigma = xi. `sampling`: how many times the operators that sample a pressure
    on it (a nonlocal law's, `elastic_layer`) halve their spacing, the steady solve's check of that sampling; -1 a
    continuation's cheaper sampling, for states that only lead to the next."""

    n: int
    c: float = 1.0
    cluster: tuple = ()
    sampling: int = 0

    def __post_init__(self):
        if self.n < 4:
            raise ValueError(f"grid size n = {self.n} is invalid: allowed [4, inf)")
        if not self.c > 0:
            raise ValueError(f"map scale c = {self.c} is invalid: allowed (0, inf)")
        if self.cluster and not (len(self.cluster) == 3 and self.cluster[2] > 0):
            raise ValueError(f"cluster {self.cluster!r} is invalid: allowed () or (X_a, X_b, width > 0)")
        if not (isinstance(self.sampling, int) and self.sampling >= -1):
            raise ValueError(f"sampling = {self.sampling!r} is invalid: allowed an integer in [-1, inf)")

    def _cluster_map(self):
        *centres, w = self.cluster
        A, c = CLUSTER_SHARE, self.c
        se = [math.atan(X / c) / (0.5 * math.pi) for X in centres]
        eps = [w * c / (c**2 + X**2) / (0.5 * math.pi) for X in centres]

        def raw(sig):
            return sig + A * sum(np.arctan((sig - a) / e) for a, e in zip(se, eps))

        def draw(sig):
            return 1.0 + A * sum(e / (e**2 + (sig - a) ** 2) for a, e in zip(se, eps))

        hi, lo = float(raw(np.array(1.0))), float(raw(np.array(-1.0)))
        m, N = 0.5 * (hi + lo), 0.5 * (hi - lo)
        return (lambda sig: (raw(sig) - m) / N), (lambda sig: draw(sig) / N)

    def xi_of(self, X) -> np.ndarray:
        """The Chebyshev coordinate xi of points X."""
        sig = np.arctan(np.asarray(X, dtype=float) / self.c) / (0.5 * math.pi)
        return sig if not self.cluster else self._cluster_map()[0](sig)

    @functools.cached_property
    def _sigma(self) -> tuple[np.ndarray, np.ndarray]:
        """(sigma, d sigma/d xi) at the nodes."""
        xi = spectral.nodes(self.n)
        if not self.cluster:
            return xi, np.ones_like(xi)
        f, df = self._cluster_map()
        lo, hi = -np.ones_like(xi), np.ones_like(xi)
        for _ in range(64):  # bisection on the increasing xi(sigma), then a Newton step to round-off
            mid = 0.5 * (lo + hi)
            below = f(mid) < xi
            lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
        sig = 0.5 * (lo + hi)
        sig = np.clip(sig - (f(sig) - xi) / df(sig), -1.0, 1.0)
        sig[0], sig[-1] = -1.0, 1.0
        return sig, 1.0 / df(sig)

    @property
    def s(self) -> np.ndarray:
        """Mapped coordinate s in [-pi/2, pi/2]."""
        return 0.5 * math.pi * self._sigma[0]

    @property
    def cos2(self) -> np.ndarray:
        """cos^2 s, exactly 0 at the ends."""
        g = np.cos(self.s) ** 2
        g[0] = g[-1] = 0.0
        return g

    @property
    def sin(self) -> np.ndarray:
        return np.sin(self.s)

    @property
    def sincos(self) -> np.ndarray:
        sc = np.sin(self.s) * np.cos(self.s)
        sc[0] = sc[-1] = 0.0
        return sc

    @property
    def X(self) -> np.ndarray:
        """X at the nodes (+-inf at the ends)."""
        X = self.c * np.tan(self.s)
        X[0], X[-1] = -np.inf, np.inf
        return X

    @property
    def weights(self) -> np.ndarray:
        """Quadrature weights in s: sum_j w_j f(s_j) ~ integral of f ds over [-pi/2, pi/2]."""
        return 0.5 * math.pi * spectral.weights(self.n) * self._sigma[1]

    @property
    def integration(self) -> np.ndarray:
        """Integration from s = -pi/2 to each node, in s."""
        return 0.5 * math.pi * spectral.integration(self.n) * self._sigma[1][None, :]

    @property
    def derivative(self) -> np.ndarray:
        """d/ds at the nodes."""
        return spectral.differentiation(self.n) / (0.5 * math.pi * self._sigma[1][:, None])

    def interpolate(self, values: np.ndarray, X: np.ndarray) -> np.ndarray:
        """Evaluate the polynomial interpolant (in xi) of nodal values at points X (barycentric formula)."""
        return spectral.interpolate(np.asarray(values, dtype=float), np.atleast_1d(self.xi_of(X)))

    def opening_interpolation(self, X: np.ndarray) -> np.ndarray:
        """Rows (len(X) x (n + 1)) interpolating, at points X, a layer's opening at the nodes: the polynomial
        interpolant of cos^2 s times it, divided by cos^2 s at X. The exact layer's opening is least accurate at the far
        nodes, where the film is X^2 and does not feel it; the plain interpolant spreads those errors over the
        contact (1e-3 of the thinnest film of a 3 mm layer, at every n), the weight cos^2 s ~ X^-2 damps them."""
        X = np.atleast_1d(np.asarray(X, dtype=float))
        rows = spectral.interpolation_matrix(self.n, self.xi_of(X)) * self.cos2[None, :]
        return rows * (1.0 + (X / self.c) ** 2)[:, None]

    def interpolate_opening(self, values: np.ndarray, X: np.ndarray) -> np.ndarray:
        """Nodal values at points X by `opening_interpolation`."""
        return self.opening_interpolation(X) @ np.asarray(values, dtype=float)


@dataclasses.dataclass(frozen=True)
class _Mapped:
    """Nodes xi in [-1, 1] on |X| <= X_L (units of l_r) through X = c tan(s), s = s_L xi."""

    kind: ClassVar[str]
    n_max: ClassVar[int]
    n: int
    X_L: float = defaults.X_L
    c: float = 1.0

    def __post_init__(self):
        check_range("solver.grid_n", self.n, 8, self.n_max, closed_lo=True, units=f"for the {self.kind} grid")
        check_range("solver.domain_half_width", self.X_L, *DOMAIN_HALF_WIDTH, closed_lo=True, units="contact lengths")
        check_range("solver.map_scale", self.c, *MAP_SCALE, closed_lo=True)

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
    error_warning: ClassVar[float] = 1e-3  # error_estimate above which a run warns (the true error is smaller)
    n: int = 64

    @property
    def xi(self) -> np.ndarray:
        return spectral.lobatto_nodes(self.n)

    @property
    def X_xi(self) -> np.ndarray:
        """dX/dxi at the nodes."""
        return self.c * self.s_L / np.cos(self.s_L * self.xi) ** 2

    @property
    def D_X(self) -> np.ndarray:
        """d/dX at the nodes: the LGL collocation derivative over dX/dxi."""
        return spectral.lobatto_differentiation(self.n) / self.X_xi[:, None]

    @property
    def weights(self) -> np.ndarray:
        """Quadrature weights in X."""
        return spectral.lobatto_weights(self.n) * self.X_xi

    def error_estimate(self, P: np.ndarray) -> np.ndarray:
        """Spatial error indicator of nodal fields P (k, n + 1): the largest of the last three Legendre coefficients
        relative to the largest coefficient. Measured on the default scenario's relaxed state it exceeds the true
        relative error of h_f and Omega (against the direct steady solve) by 2x at n = 8, 40-170x at n = 32 and
        ~2000x at n = 64: a pessimistic indicator, not an error bar."""
        a = np.linalg.solve(_legendre_vandermonde(self.n), np.atleast_2d(P).T).T
        return np.max(np.abs(a[:, -3:]), axis=1) / np.maximum(np.max(np.abs(a), axis=1), defaults.FLOOR)

    def interpolate(self, values: np.ndarray, X: np.ndarray) -> np.ndarray:
        """The nodal values' polynomial interpolant in xi, evaluated at points X (|X| <= X_L)."""
        xi = np.arctan(np.asarray(X, dtype=float) / self.c) / self.s_L
        return spectral.interpolate(np.asarray(values, dtype=float), np.atleast_1d(xi), self.xi)

    def interpolation_rows(self, X: np.ndarray) -> np.ndarray:
        """The rows (len(X) x (n + 1)) of `interpolate` at points X (|X| <= X_L)."""
        xi = np.arctan(np.asarray(X, dtype=float) / self.c) / self.s_L
        return spectral.interpolation_matrix(self.n, np.atleast_1d(xi), self.xi)


@dataclasses.dataclass(frozen=True)
class FiniteVolume(_Mapped):
    """Second-order vertex-centred finite volumes: n + 1 nodes uniform in xi, control-volume faces at the
    midpoints in xi (half volumes at the two ends)."""

    kind: ClassVar[str] = "finite_volume"
    n_max: ClassVar[int] = 8192
    error_warning: ClassVar[float] = 1e-5  # error_estimate above which a run warns (the spin's error is ~100x it)
    n: int = 512

    @property
    def xi(self) -> np.ndarray:
        return np.linspace(-1.0, 1.0, self.n + 1)

    @property
    def faces(self) -> np.ndarray:
        xi = self.xi
        return self.c * np.tan(self.s_L * 0.5 * (xi[1:] + xi[:-1]))

    @property
    def weights(self) -> np.ndarray:
        """Control-volume widths in X (they sum to 2 X_L): the quadrature weights."""
        edges = np.concatenate([[-self.X_L], self.faces, [self.X_L]])
        return np.diff(edges)

    def error_estimate(self, P: np.ndarray) -> np.ndarray:
        """Spatial error indicator of nodal fields P (k, n + 1): the largest second difference over 8 (the error of
        linear interpolation at the faces), relative to max |P|. It estimates the pressure's own error; the spin,
        a second-order small difference of shear integrals, carries ~100x more (measured: 1e-4 against an Omega
        error of 1.3e-2 at n = 512)."""
        P = np.atleast_2d(P)
        d2 = np.abs(P[:, 2:] - 2.0 * P[:, 1:-1] + P[:, :-2])
        return np.max(d2, axis=1) / 8.0 / np.maximum(np.max(np.abs(P), axis=1), defaults.FLOOR)

    def interpolate(self, values: np.ndarray, X: np.ndarray) -> np.ndarray:
        """Piecewise-linear interpolant of the nodal values at points X (|X| <= X_L)."""
        return np.interp(np.asarray(X, dtype=float), self.X, np.asarray(values, dtype=float))

    def interpolation_rows(self, X: np.ndarray) -> np.ndarray:
        """The rows (len(X) x (n + 1)) of `interpolate` at points X (|X| <= X_L): two hat functions' values each."""
        X, nodes = np.atleast_1d(np.asarray(X, dtype=float)), self.X
        j = np.clip(np.searchsorted(nodes, X) - 1, 0, self.n - 1)
        w = np.clip((X - nodes[j]) / (nodes[j + 1] - nodes[j]), 0.0, 1.0)
        rows = np.zeros((X.size, self.n + 1))
        rows[np.arange(X.size), j] = 1.0 - w
        rows[np.arange(X.size), j + 1] += w
        return rows


@functools.cache
def _legendre_vandermonde(n: int) -> np.ndarray:
    return np.polynomial.legendre.legvander(spectral.lobatto_nodes(n), n)


GRIDS = {"spectral": Truncated, "finite_volume": FiniteVolume}


def make_grid(discretisation: str = "spectral", n: int | None = None, X_L: float = defaults.X_L, c: float = 1.0):
    """The grid of a discretisation (`GRIDS`); n defaults to 64 (spectral) or 512 (finite volumes)."""
    if discretisation not in GRIDS:
        raise SettingError("solver.discretisation", discretisation, str(list(GRIDS)))
    grid = GRIDS[discretisation]
    return grid(X_L=X_L, c=c) if n is None else grid(n=n, X_L=X_L, c=c)
