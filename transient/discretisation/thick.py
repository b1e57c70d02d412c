"""A thick layer's whole-line operator on a narrow box (docs/wall_laws.md section 6).

A layer's multiplier varies over kappa ~ 1/tau at low wavenumbers: a periodic box's sum resolves that only on a box
many thicknesses wide. Here the box stays narrow and the multiplier is split by a smooth window w(kappa), 1 below
FLAT/tau and 0 above:
- (1 - w) m is smooth on the box's scale: its part is the box's periodic sum (`influence`), unchanged;
- w m is integrated over kappa by Gauss-Legendre panels, against the transform of the same samples at those kappa
  (a local Taylor expansion of the phases over blocks of samples, exact to round-off);
- the pressure beyond the box acts on the nodes within a quarter box through the real-space kernel
  G(y) = (1/pi) [int_0^K m cos(kappa y) dkappa - A Ci(K |y|)], K = FLAT/tau, where m = A/|kappa| beyond K, on panels
  in log|x| out to TAIL_THICKNESSES tau.
Nodes farther out than a quarter box (half a box for the low part) are as on the narrow box alone: the film is X^2/2
thick there and the opening a negligible part of it.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import erfc, sici

FLAT = 25.0
"""A layer's multiplier equals A/|kappa| beyond kappa = FLAT/tau to round-off: K(t) - 1 and its derivatives fall as
t^2 e^(-2t)."""
TAPER = 12.0
"""The window's edge is an erfc of width TAPER/box: the high part's kernel then falls by e^-9 over half a box."""
EDGE = 7.0
"""The window is flat to 1e-22 this many widths inside its edge's centre, and 0 to 1e-22 as far outside."""
TERMS = 20
"""Taylor terms of the phases over a block of samples (|kappa| times the block's half-width <= 1: 1/20! ~ 4e-19)."""
POINTS = 16
"""Gauss-Legendre points per panel; a panel spans at most PHASE radians of the phases it integrates."""
PHASE = 16.0
TAIL_THICKNESSES = 40.0
"""The pressure beyond the box is taken out to this many layer thicknesses, where the kernel has fallen by e^-40."""
LOG_PANEL = 0.25
"""Width in log|x| of the tail's panels."""


class Thick:
    """The low wavenumbers and the far pressure of a layer of slenderness `tau` on a box of samples x (uniform,
    spacing h): the window, the low part's panels and the tail's quadrature."""

    def __init__(self, grid, tau: float, x: np.ndarray, spacing: float):
        self.tau = float(tau)
        box = x.size * spacing
        self.sigma = TAPER / box
        self.mid = FLAT / self.tau + EDGE * self.sigma
        top = self.mid + EDGE * self.sigma
        X = grid.X
        self.low = np.flatnonzero(np.isfinite(X) & (np.abs(X) <= 0.5 * box))
        self.near = np.flatnonzero(np.isfinite(X) & (np.abs(X) <= 0.25 * box))
        self.kq, self.wq = _panels(self.tau, top, 0.5 * box + np.max(np.abs(X[self.low])))
        half = 1.0 / top  # a block's half-width
        self.B = max(1, int(2 * half / spacing))
        self.blocks = -(-x.size // self.B)
        self.R = 0.5 * self.B * spacing
        d = (np.arange(self.B) - 0.5 * (self.B - 1)) * spacing / self.R
        self.T = np.stack([d**m / math.factorial(m) for m in range(TERMS)], axis=1)  # B x TERMS
        centres = x[0] + spacing * (np.arange(self.blocks) * self.B + 0.5 * (self.B - 1))
        E = np.exp(-1j * np.outer(self.kq, centres))[:, :, None] * (-1j * self.R * self.kq)[:, None, None] ** np.arange(
            TERMS
        )
        self.E = spacing * E.reshape(self.kq.size, -1)
        self.size = x.size
        self.xt, self.wt = _tail_points(0.5 * box, max(TAIL_THICKNESSES * self.tau, box))
        self.xi_tail = grid.xi_of(self.xt)
        self.K = FLAT / self.tau
        self.kt, self.wkt = _panels(self.tau, self.K, np.max(np.abs(X[self.near]), initial=0.0) + np.max(self.xt))

    def high(self, kappa) -> np.ndarray:
        """1 - w(kappa): the share of the multiplier left to the box's periodic sum."""
        return 1.0 - self.window(kappa)

    def window(self, kappa) -> np.ndarray:
        return 0.5 * erfc((np.abs(kappa) - self.mid) / self.sigma)

    def moments(self, I: np.ndarray) -> np.ndarray:
        """The blocks' Taylor moments ((blocks TERMS) x columns) of samples I (size x columns)."""
        padded = np.zeros((self.blocks * self.B, I.shape[1]))
        padded[: self.size] = I
        return np.einsum("bsj,sm->bmj", padded.reshape(self.blocks, self.B, -1), self.T).reshape(-1, I.shape[1])

    def openings(self, grid, multipliers, moments, tail_columns) -> list[np.ndarray]:
        """The low part's and the tail's opening at the nodes (nodes x columns) for each multiplier `multipliers`
        returns (a tuple, as `influence.whole_line_operators` takes), from the samples' `moments` and the pressure's
        values at the tail points `tail_columns`: the transform, phases and kernel's cosines computed once."""
        X = grid.X
        spectrum = self.E @ moments  # the samples' transform at the panels' kappa
        phase = np.outer(X[self.low], self.kq)
        cos, sin = np.cos(phase), np.sin(phase)
        windowed = self.wq * self.window(self.kq) / math.pi
        near = X[self.near]
        cX, sX = np.cos(np.outer(near, self.kt)), np.sin(np.outer(near, self.kt))
        cx, sx = np.cos(np.outer(self.kt, self.xt)), np.sin(np.outer(self.kt, self.xt))
        ci = sici(self.K * np.abs(near[:, None] - self.xt[None, :]))[1] / math.pi
        far = 1e3 * self.K  # there m = A/|kappa|
        out = []
        for m_low, m_tail, m_far in zip(multipliers(self.kq), multipliers(self.kt), multipliers(np.array([far]))):
            f = (windowed * np.asarray(m_low))[:, None]
            opening = np.zeros((X.size, moments.shape[1]))
            opening[self.low] = cos @ (f * spectrum.real) - sin @ (f * spectrum.imag)
            if self.near.size:
                g = self.wkt * np.asarray(m_tail) / math.pi
                G = (cX * g) @ cx + (sX * g) @ sx - far * float(np.asarray(m_far)[0]) * ci  # G(X_i - x_t)
                opening[self.near] += (G * self.wt) @ tail_columns
            out.append(opening)
        return out


def _panels(tau: float, top: float, span: float) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre points and weights on [0, top]: panels doubling from 1/(16 tau) (the multiplier varies over
    1/tau), none wider than PHASE/span (the phases at distances up to span)."""
    t, w = np.polynomial.legendre.leggauss(POINTS)
    doublings = range(-4, max(-4, math.ceil(math.log2(top * tau))))
    geometric = [0.0] + [2.0**j / tau for j in doublings if 2.0**j / tau < top] + [top]
    edges = [0.0]
    for a, b in zip(geometric, geometric[1:]):
        m = max(1, int(math.ceil((b - a) * span / PHASE)))
        edges += list(np.linspace(a, b, m + 1)[1:])
    e = np.array(edges)
    a, b = e[:-1, None], e[1:, None]
    return (0.5 * (b - a) * t + 0.5 * (b + a)).ravel(), (0.5 * (b - a) * w).ravel()


def _tail_points(start: float, end: float) -> tuple[np.ndarray, np.ndarray]:
    """Points and weights on start <= |x| <= end, panels of LOG_PANEL in log|x| (the far pressure ~ x^-3 and the
    kernel vary on the scale of x)."""
    t, w = np.polynomial.legendre.leggauss(POINTS)
    e = np.linspace(math.log(start), math.log(end), max(1, int(math.ceil(math.log(end / start) / LOG_PANEL))) + 1)
    a, b = e[:-1, None], e[1:, None]
    u = (0.5 * (b - a) * t + 0.5 * (b + a)).ravel()
    x, wx = np.exp(u), (0.5 * (b - a) * w).ravel() * np.exp(u)
    return np.concatenate([-x[::-1], x]), np.concatenate([wx[::-1], wx])


__all__ = ["FLAT", "Thick"]
