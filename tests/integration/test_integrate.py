"""The block-wise integrator on a model small enough to know exactly: y' = 1 - y (eta relaxing to 1)."""

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from transient.integration import interrupts
from transient.integration.integrate import integrate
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
