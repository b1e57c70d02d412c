"""`WholeLine.opening_interpolation`: the film between the nodes from an opening whose far nodes are inaccurate."""

import numpy as np
import pytest

from transient.discretisation.grids import WholeLine


@pytest.mark.parametrize("n", [144, 324])
def test_errors_at_the_far_nodes_stay_there(n):
    """A smooth opening 1/(1 + X^2) with errors of 0.1 added at every node beyond |X| = 50 (as the exact layer's far
    rows carry): between the nodes over the contact (|X| <= 3), the weighted interpolant's error is bounded by the
    errors times cos^2 s <= 1/2500 there, so below 1e-4; the plain interpolant spreads them, above 1e-3 (measured
    1.5e-3 to 1e-2), which is what the weight is for."""
    g = WholeLine(n, 1.0)
    X = g.X
    finite = np.isfinite(X)
    values = np.where(finite, 1.0 / (1.0 + np.where(finite, X, 0.0) ** 2), 0.0)
    values = values + 0.1 * (np.abs(X) > 50) * np.random.default_rng(0).standard_normal(n + 1)
    x = np.linspace(-3.0, 3.0, 1001)
    exact = 1.0 / (1.0 + x**2)
    assert np.max(np.abs(g.interpolate_opening(values, x) - exact)) < 1e-4
    assert np.max(np.abs(g.interpolate(values, x) - exact)) > 1e-3


def test_a_clean_opening_is_interpolated_to_round_off():
    """Without far errors: exp(-X^2), which the map resolves to round-off by n = 144, is interpolated to 1e-14 by both
    (measured 9e-16); the weight's division costs nothing over the contact."""
    g = WholeLine(216, 1.3)
    X = g.X
    finite = np.isfinite(X)
    values = np.where(finite, np.exp(-(np.where(finite, X, 0.0) ** 2)), 0.0)
    x = np.linspace(-3.0, 3.0, 501)
    assert g.interpolate_opening(values, x) == pytest.approx(np.exp(-(x**2)), abs=1e-14)
    assert g.interpolate(values, x) == pytest.approx(np.exp(-(x**2)), abs=1e-14)
