"""The compiled variable-order BDF (`transient.integration.bdf`, `solver.method = "BDF"`): against a closed form, against
the Rosenbrock reference on the film, and its stop rules through `integrate`."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from transient.integration import bdf
from transient.integration.integrate import integrate
from transient.integration.options import SolverOptions, StopRules
from transient.studies import bench
from transient.studies.cases import standard_setup

_A = jnp.array([[-1e4, 50.0], [0.0, -2e2]])


def _g(t):
    return jnp.stack([jnp.sin(t), jnp.cos(2.0 * t)])


class _ProtheroRobinson:
    """dy/dt = A (y - g) + g' with stiff A (eigenvalues -1e4, -200): the exact solution from y(0) = g(0) is g."""

    def rhs(self, t, y):
        return _A @ (y - _g(t)) + jax.jacfwd(_g)(t)


def _pr_error(rtol):
    ts = jnp.linspace(0.5, 10.0, 20)
    solve = jax.jit(lambda y0, r: bdf.solve_block(_ProtheroRobinson(), (r, r * 1e-3), y0, 0.0, ts, 100_000, ()))
    out_ts, out_ys, code, _, _, _ = solve(_g(0.0), rtol)
    assert int(code) == 0 and float(out_ts[-1]) == pytest.approx(10.0)
    return float(np.max(np.abs(np.asarray(out_ys[:-1]) - np.asarray(jax.vmap(_g)(ts)))))


def test_the_error_follows_the_tolerance_on_a_stiff_problem_with_a_closed_form():
    # the solution is O(1), so the error is relative; measured 0.1-0.5 rtol from 1e-4 to 1e-9: 2 rtol leaves 4x
    errors = {r: _pr_error(r) for r in (1e-5, 1e-7, 1e-9)}
    for r, e in errors.items():
        assert e < 2.0 * r, (r, e)
    assert errors[1e-9] < errors[1e-5] / 500.0  # four decades of rtol: at least 2.7 of error (measured 3.4)


@pytest.fixture(scope="module")
def standard():
    s = standard_setup()
    ref_ys, status, *_ = bench.run_diffrax(s, rtol=1e-11, atol=1e-14, max_steps=400_000)
    assert status == "t_end"
    return s, bench._observables(s, ref_ys)


def test_the_film_agrees_with_the_rosenbrock_reference(standard):
    # an independent method: Rodas5 at rtol 1e-11 (one-step, stiffly accurate) against the multistep BDF at 1e-9;
    # the spin Omega, a small difference of two speeds, carries the largest error (measured 1.0e-7; bound 5x)
    s, ref = standard
    run = bench.run_diffrax(s, method="BDF", rtol=1e-9)
    assert run.status == "t_end"
    errors = np.max(np.abs(bench._observables(s, run.ys) / ref - 1.0), axis=1)
    assert errors[0] < 5e-9 and errors[1] < 5e-9 and errors[2] < 5e-7, errors  # h_f, u_c (measured 3e-9, 2e-9)


def test_the_steady_rule_stops_it_where_it_stops_the_rosenbrock_method():
    s = standard_setup()
    stop = StopRules(t_end=float(s.t_save[-1]), steady_tol=1e-2, contact_gap=1e-2)
    ends = {}
    for method in ("BDF", "Rodas5"):
        o = integrate(s.system, s.y0, s.t_save, SolverOptions(method=method, rtol=1e-8, atol=1e-11), stop, block=20)
        assert o.status.name == "steady", (method, o.status)
        assert float(s.system.steady_measure(o.t, jnp.asarray(o.y))) < 1e-2
        ends[method] = o.t
    # each stops at the end of its first step past the crossing: steps there are a few percent of t
    assert ends["BDF"] == pytest.approx(ends["Rodas5"], rel=0.2), ends
