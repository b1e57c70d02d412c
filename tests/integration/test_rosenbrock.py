"""The Rosenbrock solvers against exact solutions: classical orders and the dense output.

Problem: y0' = lam (y0 - sin t) + cos t (Prothero-Robinson, exact sin t, stiff with lam = -1e4) with a
non-stiff rotation y1' = -y2, y2' = y1 (exact cos t, sin t). On the rotation a method of classical
order p has a global error falling as h^p (Hairer & Wanner: RODAS p = 4, RODAS5 p = 5); on the stiff
component Rosenbrock methods (stage order 1) converge at a reduced order, but stay accurate.
"""

import diffrax as dfx
import jax.numpy as jnp
import numpy as np
import pytest

from transient.integration.rosenbrock import Rodas4, Rodas5

LAM = -1e4


def _f(t, y, args):
    return jnp.stack([LAM * (y[0] - jnp.sin(t)) + jnp.cos(t), -y[2], y[1]])


def _errors(solver, n, t_mid=(0.37, 1.1)):
    sol = dfx.diffeqsolve(
        dfx.ODETerm(_f),
        solver,
        0.0,
        2.0,
        2.0 / n,
        jnp.array([0.0, 1.0, 0.0]),
        saveat=dfx.SaveAt(ts=jnp.array([*t_mid, 2.0])),
        stepsize_controller=dfx.ConstantStepSize(),
        max_steps=10_000,
    )
    exact = np.array([[np.sin(t), np.cos(t), np.sin(t)] for t in (*t_mid, 2.0)])
    return np.abs(np.asarray(sol.ys) - exact)


@pytest.mark.parametrize("solver, order", [(Rodas4, 4), (Rodas5, 5)])
def test_classical_order_on_the_non_stiff_part(solver, order):
    e = [_errors(solver(), n)[-1, 1:].max() for n in (20, 40, 80)]
    measured = np.log2(np.array(e[:-1]) / np.array(e[1:]))
    # the observed order within 0.6 of the classical one (pre-asymptotic at n = 20)
    assert np.all(np.abs(measured - order) < 0.6), (e, measured)
    # the stiff component: accurate to lam^-1 h-scale, converging (no instability at |h lam| = 1000)
    stiff = [_errors(solver(), n)[-1, 0] for n in (20, 40, 80)]
    assert stiff[-1] < stiff[0] and stiff[-1] < 1e-7, stiff


def test_rodas4_dense_output_is_third_order():
    # at the midpoints of steps the interpolant is third order: error O(h^4) locally, falling >= 8x per
    # halving (the same relative position in the step at each n: t = (k + 1/2) h near t = 0.5 and 1.5)
    e = [
        _errors(Rodas4(), n, t_mid=((n // 4 + 0.5) * 2.0 / n, (3 * n // 4 + 0.5) * 2.0 / n))[:2, 1:].max()
        for n in (20, 40, 80)
    ]
    assert e[0] / e[1] > 8 and e[1] / e[2] > 8, e


def test_rodas5_dense_output_is_accurate_on_the_stiff_component():
    """Between steps the RODAS5 interpolant must be right for the stiff component too (a cubic Hermite fit of
    y0, y1, h f0, h f1 is off by O(1) there, since h f is not small at |h lam| = 1000): at step midpoints the
    stiff component's error stays at the step's own accuracy, and the rotation's falls at least 8x per halving
    (third order or better)."""
    e = [_errors(Rodas5(), n, t_mid=((n // 4 + 0.5) * 2.0 / n, (3 * n // 4 + 0.5) * 2.0 / n))[:2] for n in (20, 40, 80)]
    rotation = [x[:, 1:].max() for x in e]
    stiff = [x[:, 0].max() for x in e]
    at_steps = [_errors(Rodas5(), n)[-1, 0] for n in (20, 40, 80)]
    assert rotation[0] / rotation[1] > 8 and rotation[1] / rotation[2] > 8, rotation
    assert all(s < 10 * max(a, 1e-12) for s, a in zip(stiff, at_steps)) and stiff[-1] < 1e-7, (stiff, at_steps)
