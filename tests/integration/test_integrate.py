"""The block-wise integrator on a model small enough to know exactly: y' = 1 - y (eta relaxing to 1)."""

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from transient.integration import interrupts
from transient.integration.integrate import integrate, integrate_batch
from transient.integration.options import SolverOptions, StopRules
from transient.integration.outcomes import Status
from transient.io.recorders import StateRecorder
from transient.models.base import AbstractSystem


class Relaxation(AbstractSystem):
    """State (eta, X_c, theta) with eta' = 1 - eta: steady measure |eta'|/eta, minimum gap eta."""

    loads: None = None
    prescribed: None = None
    theta_rate: jnp.ndarray = eqx.field(default_factory=lambda: jnp.asarray(0.0))
    scene: str = eqx.field(static=True, default="torque_free")

    @property
    def n_nodes(self):
        return 0

    def split(self, y):
        return None, y[0], y[1], y[2]

    def solve(self, tau, y):
        raise NotImplementedError

    def rhs(self, tau, y, args=None):
        return jnp.stack([1.0 - y[0], 0.0 * y[1], 0.0 * y[2]])

    def observe(self, tau, y):
        return {}

    def steady_measure(self, tau, y):
        return jnp.abs(1.0 - y[0]) / y[0]

    def min_gap(self, tau, y):
        return y[0]


def test_relaxes_to_steady_and_feeds_every_block_in_order():
    states = StateRecorder()
    t_save = np.linspace(0.5, 40.0, 40)
    o = integrate(
        Relaxation(),
        np.array([2.0, 0.0, 0.0]),
        t_save,
        SolverOptions(rtol=1e-10, atol=1e-12),
        StopRules(t_end=40.0, steady_tol=1e-6),
        [states],
        block=10,
        include_start=True,
    )
    assert o.status is Status.steady and o.status == "steady" and o.status.succeeded
    # exact: eta = 1 + e^-t; the measure e^-t/(1 + e^-t) crosses 1e-6 at t = ln(1e6 - 1) = 13.8155. The steady
    # event is a condition checked at step ends, so the run stops at the end of the step that crossed it
    crossing = np.log(1e6 - 1)
    assert crossing <= o.t < crossing + 0.5 and abs(o.y[0] - 1.0 - np.exp(-o.t)) < 1e-9
    assert states.t[0] == 0.0 and np.all(np.diff(states.t) > 0) and states.t[-1] == o.t
    np.testing.assert_allclose(states.y[:, 0], 1.0 + np.exp(-states.t), rtol=1e-8)


def test_a_requested_interrupt_ends_before_the_next_block():
    states = StateRecorder()
    with interrupts.deferred_sigint():
        interrupts._requested.set()
        o = integrate(
            Relaxation(),
            np.array([2.0, 0.0, 0.0]),
            np.linspace(1.0, 10.0, 10),
            SolverOptions(),
            StopRules(t_end=10.0, steady_tol=1e-30),
            [states],
            block=10,
            include_start=True,
        )
    assert o.status is Status.interrupted and o.message == Status.interrupted.message
    assert len(states.t) == 1  # only the start: what was computed is kept, nothing more
    assert not interrupts.requested()  # cleared on leaving the context


def test_every_status_has_a_message():
    assert len({s.message for s in Status}) == len(Status)
    assert {s for s in Status if s.succeeded} == {Status.steady, Status.t_end}


def test_a_batch_gives_each_member_its_lone_outcome():
    """`integrate_batch` on three copies of the relaxation with their own starts and stop rules (one settles, one runs
    to its end time, one is in contact at once): each member's status, stop time and saved points are those of
    `integrate` alone with `include_start` (to 1e-12: the same blocks and steps; the batched arithmetic of this
    linear field differs from the lone one's in round-off at most)."""
    t_save = np.linspace(0.5, 20.0, 40)
    stops = [
        StopRules(t_end=20.0, steady_tol=1e-6),
        StopRules(t_end=20.0, steady_tol=0.0),
        StopRules(t_end=20.0, steady_tol=0.0, contact_gap=5.0),
    ]
    starts = [jnp.array([2.0, 0.0, 0.0]), jnp.array([3.0, 0.0, 0.0]), jnp.array([2.5, 0.0, 0.0])]
    options = SolverOptions(method="Tsit5", rtol=1e-9, atol=1e-12)
    members = integrate_batch([Relaxation()] * 3, starts, [t_save] * 3, stops, options, block=10)
    assert [str(m.outcome.status) for m in members] == ["steady", "t_end", "contact"]
    for m, y0, stop in zip(members, starts, stops):
        states = StateRecorder()
        alone = integrate(Relaxation(), y0, t_save, options, stop, [states], block=10, include_start=True)
        assert m.outcome.status == alone.status and m.outcome.steps == alone.steps
        np.testing.assert_allclose(m.outcome.t, alone.t, rtol=1e-12)
        np.testing.assert_allclose(m.t, states.t, rtol=1e-12)
        np.testing.assert_allclose(m.y, states.y, rtol=1e-12, atol=1e-14)


def test_saved_samples_cost_no_steps_and_keep_the_accuracy(tmp_path):
    """The default method interpolates the saved times (its dense output) instead of stepping onto them: on the
    default scene over 40 gap times, 1000 samples cost at most 1.15x the steps of 10 (measured: the same 339). The
    interpolated samples are as accurate as the stepped ones: the largest error in h_f, u_c and Omega, against the
    same runs at rtol = 1e-11 (a tighter computation) and relative to each quantity's largest magnitude in the run
    (Omega changes sign, and an error relative to its value near a crossing measures nothing), is at most twice that
    of the 10-sample run or rtol (measured for h_f, u_c, Omega: 1000 samples 1.0e-8, 6.4e-9, 2.6e-7 against 10
    samples 5.5e-9, 3.4e-9, 2.2e-7: a maximum over 100 times the points). In the state's units (gap over h*, speeds
    and a Omega over u*) the 1000 interpolated samples are within 1e-7 of the reference (Rodas5's error at rtol 1e-8
    is ~4e-8 there, docs/numerics.md; 2.5x margin for the interpolant). (Merged: a second test made the same four
    runs to check the same two things.)"""
    import transient
    from tests.helpers import write_scenario

    runs = {}
    for samples in (10, 1000):
        for rtol in (1e-8, 1e-11):
            path = write_scenario(
                tmp_path / f"s{samples}_{rtol}.toml",
                "moderate_compliance.toml",
                output={"samples": samples, "path": str(tmp_path / "o.h5")},
                solver={"rtol": rtol, "atol": rtol * 1e-3, "model": "full"},
                stop={"steady_tol": 1e-30, "t_end_gap_times": 40.0},
            )
            runs[samples, rtol] = transient.run(path)
    assert all(str(r.status) == "t_end" for r in runs.values())
    assert runs[1000, 1e-8].solver.steps <= 1.15 * runs[10, 1e-8].solver.steps
    for k in ("h_f", "u_c", "omega"):
        err = {}
        for s in (10, 1000):
            ref = runs[s, 1e-11].series[k]
            err[s] = np.max(np.abs(runs[s, 1e-8].series[k] - ref)) / np.max(np.abs(ref))
        assert err[1000] <= max(2.0 * err[10], 1e-8), (k, err)
    run, ref = runs[1000, 1e-8], runs[1000, 1e-11]
    r, a = run.setup.ref, run.setup.scenario.parameters.cylinder.radius
    np.testing.assert_array_equal(run.series["t"], ref.series["t"])
    units = {"h_f": r.h, "u_c": r.u, "omega": r.u / a}
    state_err = {k: np.max(np.abs(run.series[k] - ref.series[k])) / u for k, u in units.items()}
    assert max(state_err.values()) < 1e-7, state_err
