"""Spectral operators on [-1, 1]: Chebyshev-Lobatto nodes, integration and Clenshaw-Curtis weights (steady
solver); Legendre-Gauss-Lobatto nodes, weights and the SBP differentiation matrix (transient film);
barycentric interpolation; a function's least value between nodes by nested samples (`nested_argmin`).

Built once per size with numpy (float64) and cached; the numerics pass them to JAX as constants.
"""

from __future__ import annotations

import functools

import numpy as np
from numpy.polynomial import chebyshev as C


@functools.cache
def nodes(n: int) -> np.ndarray:
    """Chebyshev-Lobatto points xi_j = -cos(pi j/n), j = 0..n, ascending."""
    return -np.cos(np.pi * np.arange(n + 1) / n)


@functools.cache
def integration(n: int) -> np.ndarray:
    """S with (S f)_i = integral of the interpolant of f from -1 to xi_i."""
    x = nodes(n)
    V = C.chebvander(x, n)
    coef_of_values = np.linalg.inv(V)
    integ = np.stack([C.chebint(np.eye(n + 1)[k], lbnd=-1.0) for k in range(n + 1)], axis=1)
    return C.chebvander(x, n + 1) @ integ @ coef_of_values


@functools.cache
def differentiation(n: int) -> np.ndarray:
    """D with (D f)_i = derivative of the interpolant of f at the Chebyshev-Lobatto node xi_i."""
    x = nodes(n)
    V = C.chebvander(x, n)
    der = np.stack([np.concatenate([C.chebder(np.eye(n + 1)[k]), [0.0]]) for k in range(n + 1)], axis=1)
    return V @ der @ np.linalg.inv(V)


@functools.cache
def weights(n: int) -> np.ndarray:
    """Clenshaw-Curtis weights: sum_j w_j f_j = integral over [-1, 1] of the interpolant."""
    return integration(n)[-1].copy()


def _barycentric_weights(n: int, points: np.ndarray | None):
    """Nodes and barycentric weights: Chebyshev-Lobatto (closed form) unless `points` gives others (e.g. LGL)."""
    if points is None:
        w = (-1.0) ** np.arange(n + 1)
        w[0] *= 0.5
        w[-1] *= 0.5
        return nodes(n), w
    x = np.asarray(points, dtype=float)
    diff = x[:, None] - x[None, :]
    np.fill_diagonal(diff, 1.0)
    logs = np.log(np.abs(diff)).sum(axis=1)  # weights 1/prod(x_j - x_k), scaled to avoid under/overflow
    return x, np.sign(np.prod(np.sign(diff), axis=1)) * np.exp(-(logs - logs.min()))


def interpolation_matrix(n: int, xi: np.ndarray, points: np.ndarray | None = None) -> np.ndarray:
    """I (len(xi) x (n + 1)) with I v the interpolant of nodal values v at the points xi (second barycentric form);
    nodes as in `_barycentric_weights`."""
    return interpolation_columns(n, xi, slice(None), points=points)


def interpolation_columns(
    n: int,
    xi: np.ndarray,
    columns: slice,
    denominator: np.ndarray | None = None,
    points: np.ndarray | None = None,
    chunk: int = 65536,
) -> np.ndarray:
    """`interpolation_matrix(n, xi, points)[:, columns]` without forming the other columns; the calls for each group
    of columns at the same xi may share `barycentric_denominator(n, xi, points)`."""
    x, w = _barycentric_weights(n, points)
    xi = np.asarray(xi, dtype=float)
    denominator = barycentric_denominator(n, xi, points, chunk) if denominator is None else denominator
    out = np.empty((xi.size, len(range(n + 1)[columns])))
    for i in range(0, xi.size, chunk):
        d = xi[i : i + chunk, None] - x[None, columns]
        exact = d == 0.0
        d[exact] = 1.0
        rows = w[columns] / d / denominator[i : i + chunk, None]
        on_node = np.isinf(denominator[i : i + chunk])  # xi is a node: the interpolant is that node's value
        rows[on_node] = exact[on_node].astype(float)
        out[i : i + chunk] = rows
    return out


def barycentric_denominator(n: int, xi: np.ndarray, points: np.ndarray | None = None, chunk: int = 65536):
    """sum_k w_k/(xi - x_k) over the nodes (`_barycentric_weights`) at each point xi; inf where xi is a node."""
    x, w = _barycentric_weights(n, points)
    xi = np.asarray(xi, dtype=float)
    out = np.empty(xi.size)
    for i in range(0, xi.size, chunk):
        d = xi[i : i + chunk, None] - x[None, :]
        hit = d == 0.0
        d[hit] = 1.0
        out[i : i + chunk] = np.where(hit.any(axis=1), np.inf, (w / d).sum(axis=1))
    return out


def interpolate(values: np.ndarray, xi: np.ndarray, points: np.ndarray | None = None, chunk: int = 65536) -> np.ndarray:
    """Barycentric interpolation of nodal values at points xi (`interpolation_matrix`, applied in chunks of xi)."""
    n = len(values) - 1
    out = np.empty(len(xi))
    for i in range(0, len(xi), chunk):
        out[i : i + chunk] = interpolation_matrix(n, xi[i : i + chunk], points) @ values
    return out


@functools.cache
def lobatto_nodes(n: int) -> np.ndarray:
    """Legendre-Gauss-Lobatto points on [-1, 1], ascending: +-1 and the roots of P_n'.

    Newton on f = P_{n-1} - x P_n (zero where (1 - x^2) P_n' = n f is), f' = -(n + 1) P_n.
    """
    leg = np.polynomial.legendre.legval
    x = -np.cos(np.pi * np.arange(n + 1) / n)
    for _ in range(100):
        P = leg(x, np.eye(n + 1)[n])
        step = (leg(x, np.eye(n + 1)[n - 1]) - x * P) / ((n + 1) * P)
        step[0] = step[-1] = 0.0
        x = x + step
        if np.max(np.abs(step)) < 1e-16:
            break
    return x


@functools.cache
def lobatto_weights(n: int) -> np.ndarray:
    """LGL quadrature weights 2/(n(n+1) P_n(x_j)^2): exact for polynomials of degree 2n - 1."""
    x = lobatto_nodes(n)
    P = np.polynomial.legendre.legval(x, np.eye(n + 1)[n])
    return 2.0 / (n * (n + 1) * P**2)


@functools.cache
def lobatto_differentiation(n: int) -> np.ndarray:
    """Collocation derivative on the LGL nodes; with w the weights, diag(w) D + (diag(w) D)^T = diag(-1, 0.., 1) (SBP)."""
    x = lobatto_nodes(n)
    P = np.polynomial.legendre.legval(x, np.eye(n + 1)[n])
    dx = x[:, None] - x[None, :]
    np.fill_diagonal(dx, 1.0)
    D = (P[:, None] / P[None, :]) / dx
    np.fill_diagonal(D, 0.0)
    np.fill_diagonal(D, -D.sum(axis=1))  # exact for constants, less roundoff than the closed-form diagonal
    return D


REFINE_SAMPLES, REFINE_LEVELS = 65, 4
"""A function is read between nodes by nested samples: REFINE_SAMPLES over the bracket, then as many again over the
best one's neighbourhood, REFINE_LEVELS times: a resolution finer than 1e-6 of the bracket from 260 evaluations
(single samples at that resolution would need 1e6)."""


def nested_argmin(f, a: float, b: float) -> float:
    """Where f (vectorised) is least on [a, b], by nested samples (`REFINE_SAMPLES`, `REFINE_LEVELS`)."""
    return float(nested_argmins(lambda x: f(x[0])[None, :], np.array([a]), np.array([b]))[0])


def nested_argmins(f, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """`nested_argmin` of several functions at once: row r's on [a_r, b_r], f taking points (rows x samples) and
    returning their values (the same shape)."""
    rows = np.arange(len(a))
    for _ in range(REFINE_LEVELS):
        x = np.linspace(a, b, REFINE_SAMPLES, axis=1)
        k = np.argmin(f(x), axis=1)
        a, b = x[rows, np.maximum(k - 1, 0)], x[rows, np.minimum(k + 1, REFINE_SAMPLES - 1)]
    return x[rows, k]
