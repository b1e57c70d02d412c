"""The thinnest film between a run's nodes (`observation.least_films`): the interpolation rows each grid's
`interpolate` applies, and the nested search against a dense evaluation of the same interpolant."""

import numpy as np
import pytest

from transient.discretisation.grids import FiniteVolume, Truncated
from transient.simulation.observation import least_films

GRIDS = [Truncated(32), Truncated(64, c=0.7), FiniteVolume(64)]


def _films(grid, centres, depth=0.4):
    """Films eta + X^2 + opening with a smooth dimple (the opening, width ~1) centred between nodes: one per centre."""
    X = grid.X
    eta = np.full(len(centres), 1.0)
    opening = np.array([-depth / (1 + (X - x0) ** 2) for x0 in centres])
    return eta[:, None] + X[None, :] ** 2 + opening, eta


@pytest.mark.parametrize("grid", GRIDS, ids=lambda g: f"{g.kind}-{g.n}")
def test_the_rows_are_the_interpolants(grid):
    """rows @ values is `interpolate`, on a smooth field at points between the nodes and at nodes."""
    values = np.cos(grid.X / 3) * np.exp(-((grid.X / 5) ** 2))
    points = np.concatenate([np.linspace(-4.9, 4.9, 37), grid.X[10:14]])
    np.testing.assert_allclose(
        grid.interpolation_rows(points) @ values, grid.interpolate(values, points), rtol=0, atol=1e-13
    )


@pytest.mark.parametrize("grid", GRIDS, ids=lambda g: f"{g.kind}-{g.n}")
def test_the_least_film_is_the_dense_minimum_of_the_interpolant(grid):
    """Against the least of 200 001 evaluations of `interpolate` between the thinnest node's neighbours (independent
    of the nested samples; with the nodes, where the finite volumes' interpolant has kinks): a spacing of ~1e-6 leaves
    the dense minimum above the true one by at most ~f'' dx^2 ~ 1e-12, so 1e-10 relative. Most of the films' thinnest points lie between nodes, where the nodes' minimum stands
    above; where none between is thinner, the node's value is the least."""
    centres = (0.013, -0.21, 0.37)
    H, eta = _films(grid, centres)
    least, at = least_films(grid, H, eta)
    X = grid.X
    for s in range(len(centres)):
        i = int(np.argmin(H[s]))
        x = np.union1d(np.linspace(X[i - 1], X[i + 1], 200_001), X[i - 1 : i + 2])  # the nodes: the linear one's kinks
        dense = eta[s] + x**2 + grid.interpolate(H[s] - eta[s] - X**2, x)
        assert least[s] == pytest.approx(dense.min(), rel=1e-10)
        if np.isnan(at[s]):  # no point between is thinner than the node
            assert least[s] == H[s, i]
        else:
            assert at[s] == pytest.approx(x[np.argmin(dense)], abs=1e-4) and least[s] < H[s, i]
    assert np.sum(~np.isnan(at)) >= 1  # a point between, found
