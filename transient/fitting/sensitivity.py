"""Exact derivatives of a direct steady state with respect to the physical parameters, by the implicit function
theorem on the residual the solve converged on (docs/fitting.md).

A direct steady solve ends at a root z of its discrete residual R(z; g(q)) = 0 (`models.steady.Root`), where the
groups g (the target of the load balance in gap scales; the compliance, the tangential load and the layer's
slenderness in contact scales, with the half-width L held) and, for the exact layer, the opening operator
Op(h_e/L, nu) depend on the parameters q. Then

    dz/dq = -R_z^{-1} (R_g dg/dq + R_Op dOp/dq),      dy/dq = y_z dz/dq + y_q

for the observables y = (u_c, Omega, h_f, h_min). The groups and y are the physics' own formulas evaluated on traced
parameters (`Parameters.traced`), differentiated by JAX; dOp/dq is the operator built from its multiplier's exact
derivatives (`AbstractLaw.steady_operator_derivatives`). The grid is held: this is the derivative of the converged
discrete solution, which agrees with the solution's own derivative to the solve's spatial accuracy. h_min is the
film's least thickness: its derivative is the film's at the thinnest point (the envelope theorem).
"""

from __future__ import annotations

import dataclasses
import functools

import jax
import jax.numpy as jnp
import numpy as np

from ..errors import NotDifferentiable
from ..models import contact
from ..models import steady as st
from ..physics import closed_forms as cf
from ..physics import laws
from ..physics.params import NUMERIC_FIELDS, Parameters

FIELDS = tuple(NUMERIC_FIELDS)
"""The parameters differentiated, under their flat SI names (`Parameters.traced`)."""
QUANTITIES = ("u_c", "omega", "h_f", "h_min")
"""The observables: u_c [m/s], Omega [rad/s], h_f [m], h_min [m]."""


@dataclasses.dataclass(frozen=True)
class Sensitivity:
    """A steady state's observables (`QUANTITIES`, SI) and their derivatives with respect to `FIELDS`
    (jacobian[i, j] = d quantity_i/d field_j, SI)."""

    values: np.ndarray
    jacobian: np.ndarray
    state: st.SteadyState


def field_values(p: Parameters) -> np.ndarray:
    """The values of `FIELDS` in p."""
    flat = p.flat()
    return np.array([float(flat[f]) for f in FIELDS])


def sensitivities(state: st.SteadyState) -> Sensitivity:
    """The observables of a direct steady state and their derivatives (module docstring). NotDifferentiable where
    the solve kept no root (the relaxation; the exact layer's gap-scaled fallback, whose fixed point on h_e/l is not
    one residual)."""
    root, p = state.root, state.parameters
    if root is None:
        raise NotDifferentiable(
            f"the steady state found by {state.method!r} has no residual to differentiate (only the direct solves' "
            "roots have: the contact-scaled one, and the gap-scaled one of a thin law)"
        )
    law, n, grid = laws.get(root.law), root.grid.n, root.grid
    if root.formulation == "gap":
        Lam, H_f, arrays, length = float(np.exp(root.z[n + 3])), 1.0, (), 0.0
    else:
        Lam, H_f = contact.scales(p, root.law, root.length).compliance, float(root.z[n + 3])
        arrays, length = contact.grid_arrays(grid), root.length
    x_min = st.thinnest(root.z, grid, root.Op, Lam, H_f)
    w_min = grid.opening_interpolation(np.array([x_min]))[0]
    dOps = law.steady_operator_derivatives(grid, root.shape) if root.shape is not None else None
    program = _program(root.formulation, n, root.powers, p)
    values, jacobian = program(root.z, field_values(p), root.Op, grid.c, length, arrays, w_min, x_min, dOps)
    return Sensitivity(values=np.asarray(values), jacobian=np.asarray(jacobian), state=state)


_PROGRAMS: dict = {}


def _program(formulation: str, n: int, powers: tuple, p: Parameters):
    """The compiled sensitivity of one formulation on grid n for p's wall law (p's numbers are all traced: one
    program serves every parameter set of that law)."""
    key = (formulation, n, tuple(powers), p.wall_law)
    if key not in _PROGRAMS:
        _PROGRAMS[key] = jax.jit(_sensitivity_function(formulation, n, tuple(powers), p))
    return _PROGRAMS[key]


def _sensitivity_function(formulation: str, n: int, powers: tuple, template: Parameters):
    law = template.wall_law
    P = slice(0, n + 1)

    def view(q):
        return template.traced(**dict(zip(FIELDS, q)))

    if formulation == "gap":
        residual, observables = st.residual_functions(n, "buoyancy", powers)

        def groups(q, length):
            return {"target": cf.load_balance(view(q), law, jnp)[2]}

        def R(z, g, Op, c, arrays):
            return residual(z, 0.0, c, g["target"], Op)

        def outputs(z, q, Op, c, length, w_min, x_min):
            v = view(q)
            Lam = jnp.exp(z[n + 3])
            o = observables(z, Lam, c, Op)[1]
            u_c, h_f = cf.state_from_coefficients(v, o["drag"], o["lift"], jnp)
            H_min = 1.0 + x_min**2 + Lam * (w_min @ (Op @ z[P]))
            return jnp.stack([u_c, z[n + 2] * u_c / v.cylinder.radius, h_f, h_f * H_min])

    else:
        residual, _ = contact.residual_functions(n)

        def groups(q, length):
            sc = contact.scales(view(q), law, length, jnp)
            return {"Lam": sc.compliance, "target": sc.target, "tau": sc.slenderness}

        def R(z, g, Op, c, arrays):
            return residual(z, g["Lam"], c, g["target"], Op, 1.0, arrays)

        def outputs(z, q, Op, c, length, w_min, x_min):
            v = view(q)
            sc = contact.scales(v, law, length, jnp)
            u_c, h_f, beta = contact.state(v, sc, z, n, jnp)
            H_min = z[n + 3] + x_min**2 + sc.compliance * (w_min @ (Op @ z[P]))
            return jnp.stack([u_c, beta * u_c / v.cylinder.radius, h_f, H_min * sc.gap])

    def sensitivity(z0, q0, Op0, c, length, arrays, w_min, x_min, dOps):
        g0 = groups(q0, length)
        R_z = jax.jacfwd(R)(z0, g0, Op0, c, arrays)
        R_q = jax.jacfwd(lambda q: R(z0, groups(q, length), Op0, c, arrays))(q0)
        y = functools.partial(outputs, c=c, length=length, w_min=w_min, x_min=x_min)
        y_z = jax.jacfwd(y)(z0, q0, Op0)
        y_q = jax.jacfwd(y, argnums=1)(z0, q0, Op0)
        if dOps is not None:  # Op(h_e/L, nu): its derivatives along h_e/L and nu, chained to q
            d_tau = jax.jacfwd(lambda q: groups(q, length)["tau"])(q0)
            d_nu = jnp.zeros_like(q0).at[FIELDS.index("poisson_ratio")].set(1.0)
            for dOp, dshape in zip(dOps, (d_tau, d_nu)):
                R_O = jax.jvp(lambda O: R(z0, g0, O, c, arrays), (Op0,), (dOp,))[1]
                y_O = jax.jvp(lambda O: y(z0, q0, O), (Op0,), (dOp,))[1]
                R_q = R_q + jnp.outer(R_O, dshape)
                y_q = y_q + jnp.outer(y_O, dshape)
        dz = -jnp.linalg.solve(R_z, R_q)
        return y(z0, q0, Op0), y_z @ dz + y_q

    return sensitivity


__all__ = ["FIELDS", "QUANTITIES", "Sensitivity", "field_values", "sensitivities"]
