"""The full model's structured Jacobian and time derivative against autodiff through the elimination."""

import numpy as np

from transient import simulation
from transient.io import scenario

from ..helpers import write_scenario


def test_structured_jacobian_equals_autodiff_through_the_elimination():
    """The custom JVP of the film right-hand side (affine structure in the algebraic unknowns) gives
    the same Jacobian as differentiating through the elimination, to round-off."""
    import jax
    import jax.numpy as jnp

    from transient.studies.cases import standard_setup

    setup = standard_setup(n=32)
    system, y = setup.system, jnp.asarray(setup.y0)

    def through_elimination(z):
        u, ev = system.solve(0.3, z)
        return system._rates(u, ev)

    J_structured = np.asarray(jax.jacfwd(lambda z: system.rhs(0.3, z))(y))
    J_autodiff = np.asarray(jax.jacfwd(through_elimination)(y))
    assert np.max(np.abs(J_structured - J_autodiff)) < 1e-12 * np.max(np.abs(J_autodiff))


def test_structured_time_derivative_equals_autodiff_during_a_load_ramp(tmp_path):
    """d f/d tau (Rosenbrock methods need it) from the structured JVP equals differentiating through
    the elimination, while the loads ramp (where it is non-zero)."""
    import jax
    import jax.numpy as jnp

    path = write_scenario(
        tmp_path / "s.toml",
        "moderate_compliance.toml",
        initial={"kind": "rest", "load_ramp_gap_times": 1.0},
        solver={"grid_n": 24},
    )
    setup = simulation.build(scenario.load(path))
    system, y = setup.system, jnp.asarray(setup.y0) + 0.01
    tau = 0.5 * setup.gap_time

    def through_elimination(t):
        u, ev = system.solve(t, y)
        return system._rates(u, ev)

    dT_structured = np.asarray(jax.jvp(lambda t: system.rhs(t, y), (tau,), (1.0,))[1])
    dT_autodiff = np.asarray(jax.jvp(through_elimination, (tau,), (1.0,))[1])
    assert np.max(np.abs(dT_autodiff)) > 0
    assert np.max(np.abs(dT_structured - dT_autodiff)) < 1e-12 * np.max(np.abs(dT_autodiff))
