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
from .grids import Truncated, WholeLine
from .thick import Thick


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


def layer_multiplier_derivatives(kappa, tau: float, nu: float) -> tuple[np.ndarray, np.ndarray]:
    """(d/dtau, d/dnu) of `layer_multiplier`: K_t(|kappa| tau) and K_nu(|kappa| tau)/|kappa| (`kernel_derivatives`),
    at kappa = 0 the limit's (1 - 2 nu)/(2 (1 - nu)^2) and -nu tau/(1 - nu)^3."""
    from ..physics.laws.exact import kernel_derivatives

    kappa = np.abs(np.asarray(kappa, dtype=float))
    d_tau, d_nu = np.empty_like(kappa), np.empty_like(kappa)
    small = kappa * tau < 1e-6
    d_tau[small] = (1 - 2 * nu) / (2 * (1 - nu) ** 2)
    d_nu[small] = -nu * tau / (1 - nu) ** 3
    k = kappa[~small]
    K_t, K_nu = kernel_derivatives(k * tau, nu)
    d_tau[~small], d_nu[~small] = K_t, K_nu / k
    return d_tau, d_nu


def whole_line_operator(
    grid: WholeLine, multiplier, box: float = 1000.0, spacing: float = 0.02, tau: float | None = None
) -> np.ndarray:
    """A ((n+1) x (n+1)) with opening_i = sum_j A_ij P_j at the nodes of a `WholeLine` grid (P = 0 at X = +-inf, and
    the opening there 0), for `multiplier(kappa)` (kappa in 1/l). The box [-box/2, box/2) truncates the pressure
    where it is ~ 16/box^3 of its peak; `spacing` resolves the contact. `tau`: a layer's slenderness, whose low
    wavenumbers and far pressure are then taken apart from the box (`thick.Thick`); None: the box alone, which must
    then be many thicknesses wide."""
    return whole_line_operators(grid, lambda kappa: (multiplier(kappa),), box, spacing, tau)[0]


BLOCK = 2**26
"""Doubles in a working block of `whole_line_operators` (the samples of a group of columns; for `_at_nodes`, the
twice-finer sums of a group): the spectra of all columns are kept (N (n - 1) complex numbers), nothing else of that
size."""


def whole_line_operators(
    grid: WholeLine, multipliers, box: float = 1000.0, spacing: float = 0.02, tau: float | None = None
) -> list:
    """`whole_line_operator` for each multiplier `multipliers(kappa)` returns (a tuple), sharing the sampling: the
    operator is linear in its multiplier, so a multiplier's derivative gives the operator's. The samples are
    transformed, and summed at the nodes, a group of columns at a time (`BLOCK`)."""
    n = grid.n
    x, xi, kappa, shift = _samples(grid, box, spacing)
    thick = None if tau is None else Thick(grid, tau, x, spacing)
    high = 1.0 if thick is None else thick.high(kappa)
    factors = [np.asarray(m) * shift * high for m in multipliers(kappa)]
    F = np.empty((kappa.size, n - 1), dtype=complex)  # the spectra of the inner columns (the end ones are 0)
    moments = None if thick is None else np.empty((thick.E.shape[1], n - 1))
    denominator = spectral.barycentric_denominator(n, xi)
    width = max(1, BLOCK // x.size)
    for j in range(1, n, width):
        columns = slice(j, min(n, j + width))
        I = spectral.interpolation_columns(n, xi, columns, denominator)
        F[:, j - 1 : columns.stop - 1] = np.fft.rfft(I, axis=0)
        if thick is not None:
            moments[:, j - 1 : columns.stop - 1] = thick.moments(I)
    out = []
    for factor in factors:
        A = np.zeros((n + 1, n + 1))
        A[:, 1:n] = _at_nodes(grid, kappa, F, factor)
        out.append(A)
    if thick is not None:
        tail = spectral.interpolation_columns(n, thick.xi_tail, slice(1, n))
        for A, low in zip(out, thick.openings(grid, multipliers, moments, tail)):
            A[:, 1:n] += low
    return out


def whole_line_opening(
    grid: WholeLine, multiplier, P: np.ndarray, box: float = 1000.0, spacing: float = 0.02, tau: float | None = None
):
    """`whole_line_operator(grid, multiplier, box, spacing, tau) @ P` without forming the operator: one column's
    work, on the interpolant of the nodal pressure P (its end values, P(+-inf), taken as 0)."""
    x, xi, kappa, shift = _samples(grid, box, spacing)
    thick = None if tau is None else Thick(grid, tau, x, spacing)
    values = np.asarray(P, dtype=float).copy()
    values[0] = values[-1] = 0.0
    samples = spectral.interpolate(values, xi)[:, None]
    factor = np.asarray(multiplier(kappa)) * shift * (1.0 if thick is None else thick.high(kappa))
    out = _at_nodes(grid, kappa, np.fft.rfft(samples, axis=0), factor)[:, 0]
    if thick is not None:
        tail = spectral.interpolate(values, thick.xi_tail)[:, None]
        out += thick.openings(grid, lambda k: (multiplier(k),), thick.moments(samples), tail)[0][:, 0]
    return out


def _samples(grid: WholeLine, box: float, spacing: float) -> tuple:
    """The uniform samples of a whole-line operator: points x (N of them, N even and quick to transform, so the box
    may grow a little), their xi, the half spectrum's wavenumbers and the factor each term carries (its weight, and
    the phase of the samples' start x[0])."""
    N = _fast_size(2 * int(math.ceil(box / (2 * spacing))))
    x = (np.arange(N) - N // 2) * spacing
    # the samples are real and the multiplier even: the half spectrum (rfft), the others' terms by symmetry (weight 2)
    kappa = 2 * math.pi * np.fft.rfftfreq(N, d=spacing)
    weight = np.full(kappa.size, 2.0)
    weight[0] = weight[-1] = 1.0  # the mean and the Nyquist term (N is even) appear once
    return x, grid.xi_of(x), kappa, weight * np.exp(-1j * x[0] * kappa) / N


SPREAD = 16
"""Half-width, in steps of the twice-finer grid, of `_at_nodes`' Gaussian: its truncation and aliasing errors are
e^(-3 pi SPREAD/4) ~ 4e-17 (Gaussian gridding with oversampling 2)."""


def _at_nodes(grid: WholeLine, kappa, F, factor) -> np.ndarray:
    """Re(sum_kappa e^{i X kappa} factor(kappa) F(kappa, :)) at the grid's nodes (0 at X = +-inf): a nonuniform FFT
    (Gaussian gridding). The sum, deconvolved by a Gaussian's transform, is summed by an inverse FFT on a grid twice
    as fine as the samples, then convolved with that Gaussian at each node; a group of columns at a time. Against
    the direct sum: ~1e-15 of the operator's largest entry (tests/discretisation/test_influence.py)."""
    X = grid.X
    inner = np.flatnonzero(np.isfinite(X))
    K = kappa.size  # the half spectrum of N = 2 (K - 1) samples over a box 2 pi/kappa[1] wide
    N = 2 * (K - 1)
    M = 2 * N
    t_g = math.pi * SPREAD / (3.0 * N**2)  # the Gaussian e^{-y^2/(4 t_g)} in the phase y = 2 pi X/box
    scale = math.sqrt(math.pi / t_g) * np.exp(np.arange(K) ** 2 * t_g) * factor
    u = X[inner] * (M * kappa[1] / (2 * math.pi))  # the nodes in steps of the fine grid, signed (exact near X = 0)
    start = np.floor(u)
    offsets = np.arange(1 - SPREAD, SPREAD + 1)
    gauss = np.exp(-((((u - start)[:, None] - offsets) * (2 * math.pi / M)) ** 2) / (4 * t_g)) / M
    rows = np.mod(start.astype(np.int64)[:, None] + offsets, M)
    out = np.zeros((X.size, F.shape[1]))
    width = max(1, BLOCK // (2 * M))
    for j in range(0, F.shape[1], width):
        columns = slice(j, j + width)
        b = np.zeros((M // 2 + 1, F[:, columns].shape[1]), dtype=complex)
        b[:K] = F[:, columns] * scale[:, None]
        b[0] = 2.0 * b[0].real  # Re(sum_k b_k e^{i k y}) = (M/2) irfft(b with b_0 doubled)
        fine = np.fft.irfft(b, n=M, axis=0) * (M / 2)
        out[inner, columns] = np.einsum("ij,ijc->ic", gauss, fine[rows])
    return out


def _fast_size(m: int) -> int:
    """The least even size >= m whose prime factors are 2, 3 and 5: large prime factors cost an FFT tens of times
    more."""
    from scipy.fft import next_fast_len

    size = next_fast_len(m, real=True)
    while size % 2:
        size = next_fast_len(size + 1, real=True)
    return size


def truncated_operator(grid: Truncated, multiplier, reach: float, resolution: int = 4) -> np.ndarray:
    """A ((n+1) x (n+1)) with opening_i = sum_j A_ij P_j at the nodes of a `Truncated` grid, for `multiplier(kappa)`.

    Inside |X| <= X_L the pressure is its interpolant; beyond, the quasi-static far field's leading order
    P = P(+-X_L) (X_L/|X|)^3, carried by the end columns. The periodic sampling box reaches `reach` (units of l;
    `reach_for` a layer) past X_L on either side, so the wrapped tail and the kernel's spread (exponential beyond a
    few thicknesses) are negligible at the nodes; the spacing is the smallest node spacing
    over `resolution`, so the grid's own modes are sampled too (the operator's inverse is the mass operator)."""
    X = grid.X
    spacing = float(np.min(np.diff(X))) / resolution
    half = grid.X_L + reach
    N = 2 * int(math.ceil(half / spacing))
    x = (np.arange(N) - N // 2) * spacing
    inside = np.abs(x) <= grid.X_L
    I = np.zeros((N, grid.n + 1))
    xi = np.arctan(x[inside] / grid.c) / grid.s_L
    I[inside] = spectral.interpolation_matrix(grid.n, xi, grid.xi)
    I[x > grid.X_L, -1] = (grid.X_L / x[x > grid.X_L]) ** 3
    I[x < -grid.X_L, 0] = (grid.X_L / -x[x < -grid.X_L]) ** 3
    kappa = 2 * math.pi * np.fft.fftfreq(N, d=spacing)
    spec = np.fft.fft(I, axis=0) * multiplier(kappa)[:, None]
    E = np.exp(1j * np.outer(X - x[0], kappa)) / N
    return (E @ spec).real


def reach_for(tau: float) -> float:
    """How far past X_L (units of l) the truncated operator samples the pressure for a layer of slenderness tau."""
    return 30.0 * max(1.0, tau)


__all__ = [
    "layer_multiplier",
    "layer_multiplier_derivatives",
    "reach_for",
    "truncated_operator",
    "whole_line_opening",
    "whole_line_operator",
    "whole_line_operators",
]
