"""The compiled variable-order BDF (`transient.integration.bdf`, `solver.method = "BDF"`): against a closed form, against
the Rosenbrock reference on the film, and its stop rules through `integrate`."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from transient.integration import bdf
from transient.integration.integrate import integrate
from transient.integration.options import SolverOptions, StopRules
from transient.io.recorders import StateRecorder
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
    history = bdf.empty_history(2)
    solve = jax.jit(
        lambda y0, r: bdf.solve_block(_ProtheroRobinson(), (r, r * 1e-3), y0, 0.0, ts, ts[-1], 100_000, (), history)
    )
    out_ts, out_ys, code, *_ = solve(_g(0.0), rtol)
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
    ref_ys, status, *_ = bench.run_diffrax(s, "Rodas5", rtol=1e-11, atol=1e-14, max_steps=400_000)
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


def test_a_tight_tolerance_is_reached_when_newton_stagnates_in_round_off(standard):
    # at rtol 1e-10 the Newton tolerance asks for updates of ~10 eps |y|, below the right-hand side's round-off:
    # without accepting a stagnated iteration the step collapsed (step limit after 34759 steps; SciPy's BDF, the
    # same controller, collapses there too). Measured 611 steps and 2.9e-8 in Omega, 7.1e-10 in h_f (bounds 3.5x).
    s, ref = standard
    run = bench.run_diffrax(s, method="BDF", rtol=1e-10, max_steps=5_000)
    assert run.status == "t_end", run.status
    errors = np.max(np.abs(bench._observables(s, run.ys) / ref - 1.0), axis=1)
    assert errors[0] < 2.5e-9 and errors[2] < 1e-7, errors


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


def _run(s, t_save, block, **options):
    states = StateRecorder()
    stop = StopRules(t_end=float(t_save[-1]), steady_tol=0.0, contact_gap=1e-2)
    o = integrate(s.system, s.y0, t_save, SolverOptions(rtol=1e-8, atol=1e-11, **options), stop, [states], block=block)
    assert o.status.name == "t_end", o.status
    return o, np.asarray(states.t), np.asarray(states.y)


def test_blocks_and_saved_samples_change_neither_its_steps_nor_its_values():
    # the history goes on from block to block and saved times are read off its polynomial, so a run of 10 samples
    # in one block, 1000 samples in blocks of 10, and 10 samples in blocks of 1 take the same steps; their common
    # samples differ only by where each is interpolated from (the step that covers it, or the next block's start)
    s = standard_setup()
    t_end = float(s.t_save[-1])
    few = np.linspace(t_end / 10, t_end, 10)
    many = np.linspace(t_end / 1000, t_end, 1000)
    runs = {
        "one block": _run(s, few, 10, method="BDF"),
        "1000 samples": _run(s, many, 10, method="BDF"),
        "blocks of 1": _run(s, few, 1, method="BDF"),
    }
    steps = {k: (o.steps, o.rejected) for k, (o, _, _) in runs.items()}
    assert len(set(steps.values())) == 1, steps
    _, t_few, y_few = runs["one block"]
    for key in ("1000 samples", "blocks of 1"):
        _, t, y = runs[key]
        at = np.searchsorted(t, t_few)
        np.testing.assert_allclose(t[at], t_few, rtol=1e-14)
        # a decade below rtol: the interpolants of one step's history agree far inside the step error
        np.testing.assert_allclose(y[at], y_few, rtol=1e-9, atol=1e-12)


def test_the_structured_solve_gives_the_dense_solve_on_finite_volumes():
    # the Woodbury solve (tridiagonal plus rank 4) against the dense LU of the same Jacobian: the same steps, and
    # values equal to round-off amplified by the step control (measured 2e-11 relative in Omega; bound 50x)
    s = standard_setup(n=128, discretisation="finite_volume")
    (o_w, _, y_w), (o_d, _, y_d) = (_run(s, s.t_save, 20, method="BDF", linear_solver=k) for k in ("woodbury", "dense"))
    assert (o_w.steps, o_w.rejected) == (o_d.steps, o_d.rejected)
    obs_w, obs_d = bench._observables(s, y_w), bench._observables(s, y_d)
    assert np.max(np.abs(obs_w / obs_d - 1.0)) < 1e-9


def test_runs_that_differ_in_their_step_limit_share_one_program():
    """The BDF takes `max_steps` traced (`AbstractMethod.traced_step_limit`): a run limited to 5 steps compiles
    nothing new after a run with the default limit, stops at its limit with exactly 5 attempted steps, and the
    unlimited run it repeats is unchanged."""
    from transient import _jax

    s = standard_setup()
    stop = StopRules(t_end=float(s.t_save[-1]), steady_tol=0.0, contact_gap=1e-2)

    def run(max_steps):
        return integrate(s.system, s.y0, s.t_save, SolverOptions(max_steps=max_steps), stop, block=10)

    free = run(100_000)
    programs = set(_jax._AOT)
    limited = run(5)
    assert set(_jax._AOT) == programs
    assert limited.status.name == "step_limit" and limited.steps + limited.rejected == 5
    again = run(100_000)
    assert again.status.name == free.status.name == "t_end" and again.steps == free.steps
    np.testing.assert_array_equal(again.y, free.y)
