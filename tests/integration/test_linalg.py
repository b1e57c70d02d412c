"""The Woodbury solve of the finite-volume Jacobian against the dense LU."""

import numpy as np


def test_woodbury_solve_equals_the_dense_solve(tmp_path):
    """The finite-volume structured solve (tridiagonal + rank 4) against LU of the dense Jacobian from
    autodiff, at a state off equilibrium, for shifts across the range a Rosenbrock step uses."""
    import jax
    import jax.numpy as jnp

    from transient.studies.cases import standard_setup

    setup = standard_setup(n=48, discretisation="finite_volume")
    system = setup.system
    y = jnp.asarray(setup.y0) * (1.0 + 0.05 * jnp.sin(jnp.arange(len(setup.y0))))
    J = np.asarray(jax.jit(jax.jacfwd(lambda z: system.rhs(0.7, z)))(y))
    b = np.cos(np.arange(len(y)) * 0.37)
    solve = jax.jit(lambda shift: system.shifted_solver(0.7, y, shift)(jnp.asarray(b)))  # one program, not op by op
    for shift in (1e-2, 1.0, 1e4):
        x = np.asarray(solve(shift))
        x_dense = np.linalg.solve(shift * np.eye(len(y)) - J, b)
        # round-off of two different factorisations of the same matrix, scaled by its condition
        assert np.max(np.abs(x - x_dense)) < 1e-9 * np.max(np.abs(x_dense)), shift
