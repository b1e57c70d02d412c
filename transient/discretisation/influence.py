"""Influence operators of nonlocal wall laws on a grid (numpy, built once): the opening at the nodes caused by the
pressure interpolant, for a Fourier multiplier given as a function of the wavenumber (docs/wall_laws.md section 6).

The interpolant of the nodal pressure is sampled on a fine uniform grid over a box far wider than the pressure's
support, transformed, multiplied and evaluated back at the nodes as a band-limited sum, column by column:
A = Re(E diag(mult) F I). Used for the exact elastic layer, whose multiplier (1 - nu) K(kappa tau)/kappa (in
contact lengths, tau = h_e/l) tends to Winkler's constant for thin compressible layers, to the incompressible
layer's tau^3 kappa^2/3 at nu = 1/2, and to the half-space's 1/|kappa| for thick ones.
"""

from __future__ import annotations

import math

import numpy as np

from ..physics.laws import kernel
from . import spectral
from .grids import WholeLine


def layer_multiplier(kappa, tau: float, nu: float) -> np.ndarray:
    """K(|kappa| tau)/|kappa| (units of l): the exact layer's opening per unit (1 - nu) p_r l_r/(G h_r), with its
    limit tau (1 - 2 nu)/(2 (1 - nu)^2) at kappa = 0."""
    kappa = np.abs(np.asarray(kappa, dtype=float))
    out = np.empty_like(kappa)
    small = kappa * tau < 1e-6
    out[small] = tau * (1 - 2 * nu) / (2 * (1 - nu) ** 2)
    k = kappa[~small]
    out[~small] = kernel(k * tau, nu) / k
    return out


def whole_line_operator(grid: WholeLine, multiplier, box: float = 1000.0, spacing: float = 0.02) -> np.ndarray:
    """A ((n+1) x (n+1)) with opening_i = sum_j A_ij P_j at the nodes of a `WholeLine` grid (P = 0 at X = +-inf, and
    the opening there 0), for `multiplier(kappa)` (kappa in 1/l). The box [-box/2, box/2) truncates the pressure
    where it is ~ 16/box^3 of its peak; `spacing` resolves the contact."""
    N = 2 * int(math.ceil(box / (2 * spacing)))
    x = (np.arange(N) - N // 2) * spacing
    I = spectral.interpolation_matrix(grid.n, np.arctan(x / grid.c) / (0.5 * math.pi))
    I[:, 0] = I[:, -1] = 0.0  # the end values are P(+-inf) = 0
    kappa = 2 * math.pi * np.fft.fftfreq(N, d=spacing)
    spec = np.fft.fft(I, axis=0) * multiplier(kappa)[:, None]
    X = grid.X
    inner = np.isfinite(X)
    E = np.exp(1j * np.outer(X[inner] - x[0], kappa)) / N
    A = np.zeros((grid.n + 1, grid.n + 1))
    A[inner] = (E @ spec).real
    return A


__all__ = ["layer_multiplier", "whole_line_operator"]
