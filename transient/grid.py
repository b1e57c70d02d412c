"""Grids in the lubrication coordinate X = x/l.

`WholeLine`: X = c tan(s), s = (pi/2) xi on Chebyshev-Lobatto nodes xi. The map sends the ends
to X = +-inf, so no domain truncation: P ~ 1/X^3 becomes P ~ cos^3 s, analytic at s = +-pi/2,
and 1 + X^2 = sec^2 s for c = 1, so the rigid-wall pressure 2 sin s cos^3 s is entire in s.
Every integrand the steady problem needs is written without division by cos s (see `steady`),
so the spectral accuracy survives at the ends.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from . import spectral


@dataclasses.dataclass(frozen=True)
class WholeLine:
    """Mapped Chebyshev grid over the whole line: n + 1 nodes, map scale c (in units of l)."""

    n: int
    c: float = 1.0

    def __post_init__(self):
        if self.n < 4:
            raise ValueError(f"grid size n = {self.n} is invalid: allowed [4, inf)")
        if not self.c > 0:
            raise ValueError(f"map scale c = {self.c} is invalid: allowed (0, inf)")

    @property
    def s(self) -> np.ndarray:
        """Mapped coordinate s in [-pi/2, pi/2]."""
        return 0.5 * math.pi * spectral.nodes(self.n)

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
        return 0.5 * math.pi * spectral.weights(self.n)

    @property
    def integration(self) -> np.ndarray:
        """Integration from s = -pi/2 to each node, in s."""
        return 0.5 * math.pi * spectral.integration(self.n)

    def interpolate(self, values: np.ndarray, X: np.ndarray) -> np.ndarray:
        """Evaluate the polynomial interpolant (in xi) of nodal values at points X (barycentric formula)."""
        xi = np.atleast_1d(np.arctan(np.asarray(X, dtype=float) / self.c) / (0.5 * math.pi))
        return spectral.interpolate(np.asarray(values, dtype=float), xi)
