"""The exact bonded layer's response (no JAX): the kernel K(k h_e) and the multiplier m(k).

An elastic layer of thickness h_e, shear modulus G and Poisson ratio nu, bonded to a rigid base with a shear-free
surface, answers a surface pressure p_hat(k) e^{ikx} with the opening (the surface pushed into the layer)

    opening_hat(k) = m(k) p_hat(k),   m(k) = (1 - nu)/(G k) K(k h_e),
    K(t) = ((3 - 4 nu) sinh 2t - 2t) / ((3 - 4 nu) cosh 2t + 2 t^2 + 5 - 12 nu + 8 nu^2)

(docs/wall_laws.md section 1, derived there), with m(k) = h_e/(2G + lambda) + b(nu) h_e^3 k^2 + O(k^4) for a thin
layer: the Winkler and incompressible laws are its limits.
"""

from __future__ import annotations

import numpy as np


def _sinh_minus_x(x):
    """sinh x - x for x >= 0 without the cancellation at small x: its series below x = 1 (terms to x^21, the next
    x^23/23! < 4e-23 of it), the difference above."""
    x = np.asarray(x, dtype=float)
    small = np.minimum(x, 1.0)
    term, total = small**3 / 6.0, np.zeros_like(small)
    for k in range(5, 24, 2):
        total = total + term
        term = term * small**2 / ((k - 1) * k)
    with np.errstate(over="ignore"):
        return np.where(x < 1.0, total, np.sinh(np.minimum(x, 700.0)) - x)


def kernel(t, nu):
    """K(t) of the exact bonded layer (t = k h_e >= 0): K -> 1 (half-space) as t -> inf. The numerator is written
    a (sinh 2t - 2t) + (a - 1) 2t (a = 3 - 4 nu), so that at small t, where sinh 2t and 2t cancel (nu near 1/2,
    where a -> 1), it keeps full relative precision; above t = 1/2, where nothing cancels, through by cosh 2t
    (no overflow at large t)."""
    t = np.asarray(t, dtype=float)
    a = 3.0 - 4.0 * nu
    c = 5 - 12 * nu + 8 * nu**2
    with np.errstate(over="ignore", invalid="ignore"):
        sech = np.where(t < 300, 1.0 / np.cosh(np.minimum(2 * t, 700)), 0.0)
        large = (a * np.tanh(2 * t) - 2 * t * sech) / (a + (2 * t**2 + c) * sech)
        tt = np.minimum(t, 0.5)
        small = (a * _sinh_minus_x(2 * tt) + (a - 1.0) * 2 * tt) / (a * np.cosh(2 * tt) + 2 * tt**2 + c)
    return np.where(t < 0.5, small, large)


def kernel_derivatives(t, nu):
    """(dK/dt, dK/dnu) of `kernel` at t = k h_e >= 0, in closed form from K = N/D (N, D as in `kernel`): below
    t = 1/2 as written there (the numerator's t-derivative 4 a sinh^2 t + 2 (a - 1) and nu-derivative
    -4 (sinh 2t - 2t) - 8t keep their precision), above it through by cosh 2t."""
    t = np.asarray(t, dtype=float)
    a, c = 3.0 - 4.0 * nu, 5 - 12 * nu + 8 * nu**2
    with np.errstate(over="ignore", invalid="ignore"):
        tt = np.minimum(t, 0.5)
        N = a * _sinh_minus_x(2 * tt) + (a - 1.0) * 2 * tt
        D = a * np.cosh(2 * tt) + 2 * tt**2 + c
        N_t, D_t = 4 * a * np.sinh(tt) ** 2 + 2 * (a - 1.0), 2 * a * np.sinh(2 * tt) + 4 * tt
        N_nu, D_nu = -4 * _sinh_minus_x(2 * tt) - 8 * tt, -4 * np.cosh(2 * tt) - 12 + 16 * nu
        small = ((N_t * D - N * D_t) / D**2, (N_nu * D - N * D_nu) / D**2)
        sech = np.where(t < 300, 1.0 / np.cosh(np.minimum(2 * t, 700)), 0.0)
        th = np.tanh(2 * t)
        N, D = a * th - 2 * t * sech, a + (2 * t**2 + c) * sech
        N_t, D_t = 2 * a * (1 - sech) + 2 * (a - 1.0) * sech, 2 * a * th + 4 * t * sech
        N_nu, D_nu = -4 * th, -4 + (-12 + 16 * nu) * sech
        large = ((N_t * D - N * D_t) / D**2, (N_nu * D - N * D_nu) / D**2)
    return tuple(np.where(t < 0.5, s, l) for s, l in zip(small, large))


def exact_multiplier(k, thickness, shear_modulus, nu):
    """m(k) [m/Pa] of the exact layer at wavenumbers k > 0 [1/m]."""
    k = np.asarray(k, dtype=float)
    return (1.0 - nu) / (shear_modulus * k) * kernel(k * thickness, nu)


__all__ = ["exact_multiplier", "kernel", "kernel_derivatives"]
