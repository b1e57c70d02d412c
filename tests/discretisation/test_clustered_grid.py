"""A `WholeLine` grid with nodes gathered at two points: its map, quadrature, integration and derivative."""

import math

import numpy as np
import pytest

from transient.discretisation.grids import WholeLine


def test_clustering_gathers_nodes_and_keeps_the_ends():
    plain, packed = WholeLine(96, 1.0), WholeLine(96, 1.0, (-1.1, 0.9, 0.01))
    assert packed.s[0] == -math.pi / 2 and packed.s[-1] == math.pi / 2 and np.all(np.diff(packed.s) > 0)
    near = lambda g: np.sum(np.abs(g.X[1:-1] + 1.1) < 0.05)  # noqa: E731
    assert near(packed) >= 5 * max(near(plain), 1)
    assert packed.xi_of(packed.X[1:-1]) == pytest.approx(-np.cos(np.pi * np.arange(1, 96) / 96), abs=1e-13)


def test_clustered_quadrature_integration_and_derivative_converge_geometrically():
    """f = cos^4 s e^(sin s), smooth in s: on a grid gathered at X = -1.1 and 0.9 over 0.02 the quadrature, the running
    integral and d/ds converge geometrically, at a rate set by the cluster's width (the map is analytic in a strip of
    about that width): each tripling of n gains at least 1e4 in the quadrature (measured 1e-4, 1e-7, 4e-13 at n = 64,
    128, 256). A boundary layer of that width (a sech^2 bump, integral 0.04 in X) is integrated to 1e-10 by the
    clustered rule at n = 256 (measured 1.2e-11; 1.3e-6 at n = 128), where the plain one is still 9 % off."""
    from scipy.integrate import quad

    exact = quad(lambda t: math.cos(t) ** 4 * math.exp(math.sin(t)), -math.pi / 2, math.pi / 2, epsabs=1e-14)[0]
    errors, slopes = [], []
    for n in (64, 192):
        g = WholeLine(n, 1.0, (-1.1, 0.9, 0.02))
        s = g.s
        f = np.cos(s) ** 4 * np.exp(np.sin(s))
        errors.append(abs(g.weights @ f / exact - 1))
        assert (g.integration @ f)[-1] == pytest.approx(g.weights @ f, rel=1e-13)
        slopes.append(np.max(np.abs(g.derivative @ np.sin(s) - np.cos(s))))
    assert errors[1] < 1e-4 * errors[0] and slopes[1] < 1e-2 * slopes[0], (errors, slopes)

    def layer(grid):  # int sech^2((X + 1.1)/0.02) dX written in s: dX = c ds/cos^2 s
        X = grid.X
        inner = np.isfinite(X)
        v = np.zeros_like(X)
        e = np.exp(-2 * np.abs(X[inner] + 1.1) / 0.02)
        v[inner] = 4 * e / (1 + e) ** 2 * grid.c / grid.cos2[inner]  # sech^2, without overflow
        return grid.weights @ v

    assert layer(WholeLine(256, 1.0, (-1.1, 0.9, 0.02))) == pytest.approx(0.04, rel=1e-10)
    assert abs(layer(WholeLine(256, 1.0)) / 0.04 - 1) > 1e-2
