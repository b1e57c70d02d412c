"""The damped Newton iteration's stopping rule (`integration.newton.solve`).

Expected values are the roots themselves (1 and sqrt(2)); the noisy residual stands for an ill-conditioned discrete
problem whose residual carries cancellation noise far above its state's (the deep incompressible contact: residual
1e-10 to 1e-9 at updates of 1e-14 to 1e-13): Newton there has converged as far as the arithmetic allows, and must
say so instead of failing."""

import math

import numpy as np
import pytest

from transient.errors import NonConvergence
from transient.integration.newton import ROUNDOFF_FLOOR, solve


def noisy(scale: float, noise: float, seed: int = 0):
    """r(z) = scale (z - 1 + eta), eta ~ noise: a root at 1 known to `noise`, its residual noisy at scale x noise."""
    rng = np.random.default_rng(seed)

    def evaluate(z):
        eta = noise * rng.standard_normal(z.shape)
        return scale * (z - 1.0 + eta), scale * np.eye(z.size), None

    return evaluate


def test_newton_stops_at_the_round_off_floor_where_its_updates_stop_falling():
    # updates ~1e-12 (between tol 1e-13 and the floor 1e-10), residual ~1e-9: neither older test could stop it
    r = solve(noisy(1e3, 1e-12), np.full(5, 3.0), what="noisy", max_iter=40)
    assert np.max(np.abs(r.z - 1.0)) < 1e-11
    assert r.iterations <= 4  # one step to the root, then two noise-sized updates
    assert r.residual > 1e-10  # the residual alone would not have said converged


def test_newton_still_fails_where_the_noise_is_above_the_floor():
    # updates ~1e-8: the state is not known to the floor's 1e-10, so this is no convergence
    with pytest.raises(NonConvergence):
        solve(noisy(1e3, 1e-8), np.full(5, 3.0), what="noisy", max_iter=20)
    assert ROUNDOFF_FLOOR < 1e-8


def test_a_quadratically_converging_iteration_goes_on_to_its_tolerance():
    def evaluate(z):
        return z**2 - 2.0, np.diag(2.0 * z), None

    r = solve(evaluate, np.array([1.0]), what="sqrt 2")
    assert abs(r.z[0] - math.sqrt(2.0)) <= 4e-16  # to round-off, not stopped at the floor's 1e-10
