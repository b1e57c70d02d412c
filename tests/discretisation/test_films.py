"""The two discretisations of the film operator against closed forms on a rigid wall.

On a rigid wall (Lambda_r = 0) the lubrication pressure P = (2 V X - 3 eta')/H^2, H = eta + X^2, is
known, and so are its loads: int P dX = -3 pi eta'/(2 eta^(3/2)), int X P dX = pi V/eta^(1/2),
int tau dX = pi (W - V)/eta^(1/2) (Reynolds 1886; `transient.models.rigid.RigidSystem`). Its flux is uniform,
Q = -(H^3 P_X/12 + H V/2) = eta' X + const, so the exact rate -dQ/dX - eta' is zero. Both schemes,
fed the exact nodal pressure, must reproduce these: the spectral one to round-off-level error, the
finite-volume one with load errors falling as n^-2.
"""

import math

import numpy as np
import pytest

from transient.discretisation.films import build_film
from transient.discretisation.grids import FiniteVolume, Truncated, make_grid
from transient.physics.wall import Winkler

ETA, V, DETA, W = 0.7, 1.3, -0.4, 1.1


def _errors(grid):
    film = build_film(grid, Winkler(Lambda_r=np.asarray(0.0)))
    X = grid.X
    P = (2.0 * V * X - 3.0 * DETA) / (ETA + X**2) ** 2
    ev = film.evaluate(P, ETA, np.array([V, DETA, W]))
    r = math.sqrt(ETA)
    exact = {
        "lift": -3.0 * math.pi * DETA / (2.0 * ETA**1.5),
        "moment": math.pi * V / r,
        "shear": math.pi * (W - V) / r,
    }
    err = {k: abs(float(ev[k]) - v) / abs(v) for k, v in exact.items()}
    err["rate"] = float(np.max(np.abs(np.asarray(ev["R"]))))  # the exact rate is zero
    # conservation: the weighted sum of the rates equals the boundary-flux volume rate exactly
    err["volume"] = abs(float(np.asarray(film.weights) @ np.asarray(ev["R"]) - ev["volume_rate"]))
    return err


def test_spectral_film_is_exact_to_round_off_on_the_rigid_solution():
    e = _errors(Truncated(n=64, X_L=30.0))
    # tolerance: the grid error of n = 64 is ~exp(-0.31 n) ~ 1e-9 (README grid study)
    assert max(e["lift"], e["moment"], e["shear"]) < 1e-8, e
    assert e["volume"] < 1e-10, e


def test_finite_volume_film_converges_at_second_order():
    errs = [_errors(FiniteVolume(n=n, X_L=30.0, c=3.0)) for n in (128, 256, 512)]
    # the rate itself is not checked for order: on a stretched grid the node is not the centroid of
    # its volume, so the local truncation error is O(h) there while the solution error is O(h^2)
    # (supraconvergence; the benchmark's trajectories fall 4x per doubling of n)
    for k in ("lift", "moment", "shear"):
        e = np.array([x[k] for x in errs])
        order = np.log2(e[:-1] / e[1:])
        # second order: each halving of the spacing divides the error by ~4 (orders 1.8-2.2 allowed
        # for the pre-asymptotic mix of the near and far fields)
        assert np.all((order > 1.8) & (order < 2.2)), (k, e, order)
    for x in errs:
        assert x["volume"] < 1e-10, x  # the telescoping flux sum conserves volume exactly


def test_make_grid_rejects_unknown_discretisation():
    with pytest.raises(ValueError, match="solver.discretisation = 'fem' is invalid: allowed"):
        make_grid("fem")
    with pytest.raises(ValueError, match="grid_n = 4 is invalid"):
        make_grid("finite_volume", 4)
