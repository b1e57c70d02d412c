"""The exact layer's kernel K(t) against a 60-digit evaluation of its formula (Python's decimal module): at
nu = 1/2 its numerator sinh 2t - 2t cancels as t -> 0, where the double-precision formula lost every digit
(relative error 1e-6 at t = 1e-5, K = 0 at t = 1e-8)."""

from decimal import Decimal, getcontext

import numpy as np
import pytest

from transient.physics.laws import kernel


def reference(t: float, nu: float) -> float:
    getcontext().prec = 60
    t, nu = Decimal(t), Decimal(nu)
    e, f = (2 * t).exp(), (-2 * t).exp()
    sinh, cosh = (e - f) / 2, (e + f) / 2
    a = 3 - 4 * nu
    return float((a * sinh - 2 * t) / (a * cosh + 2 * t * t + 5 - 12 * nu + 8 * nu * nu))


@pytest.mark.parametrize("nu", [0.5, 0.4999999, 0.49, 0.45, 0.25, 0.0])
def test_kernel_to_round_off_at_every_thickness(nu):
    """Relative error below 1e-14 (a few ulps: the formula's own rounding) from t = 1e-8 to 30, across the switch
    between the small-t and the large-t forms at t = 1/2; K(0) = 0 and K -> 1 as t -> inf."""
    t = np.concatenate([np.logspace(-8, 1.5, 80), [0.4999999, 0.5, 0.5000001]])
    got = kernel(t, nu)
    want = np.array([reference(float(x), nu) for x in t])
    np.testing.assert_allclose(got, want, rtol=1e-14, atol=0)
    assert kernel(0.0, nu) == 0.0 and kernel(1e3, nu) == pytest.approx(1.0, rel=1e-15)
