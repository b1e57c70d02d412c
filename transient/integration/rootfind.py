"""Chord iteration for diffrax's implicit Runge-Kutta stages, converged in state space.

diffrax's `VeryChord` iterates on the stage derivative f_i and measures its updates against
atol + rtol |f_i|. Near a steady state f_i -> 0, so that scale falls to atol, while the round-off
of f itself does not fall: in this stiff film (eigenvalues up to ~1e8 in reference units) the
slow components of f carry round-off of ~1e-12, the iteration stagnates there, every step is
rejected and the step size collapses. What the step needs is the stage *state*
z_i = y_partial + a_ii h f_i to the step's tolerance, so this finder measures a_ii h df against
atol + rtol |z_i|, and accepts a stagnated iteration once its updates are below that tolerance
(they cannot shrink below round-off). The Jacobian is built and factorised once per step, as in
VeryChord (diffrax evaluates it at the first implicit stage and passes it to the others).

The nonlinear-solve arguments are diffrax's documented tuple for implicit stages:
(stage_index, diagonal, vf, prod, ti, yi_partial, args, control).
"""

from __future__ import annotations

from collections.abc import Callable

import equinox as eqx
import jax
import jax.numpy as jnp
import lineax as lx
import optimistix as optx


class _NoAux(eqx.Module):
    fn: Callable

    def __call__(self, y, args):
        return self.fn(y, args)[0]


class _State(eqx.Module):
    linear_state: tuple
    diffsize: jax.Array
    diffsize_prev: jax.Array
    result: optx.RESULTS
    step: jax.Array


class StateChord(optx.AbstractRootFinder):
    """Chord method with a state-space convergence test (see module docstring)."""

    rtol: float
    atol: float
    kappa: float = 1e-2
    norm: Callable = optx.max_norm
    linear_solver: lx.AbstractLinearSolver = lx.LU()

    def init(self, fn, y, args, options, f_struct, aux_struct, tags):
        if "init_state" in options:
            return options["init_state"]
        jac = lx.linearise(lx.JacobianLinearOperator(_NoAux(fn), y, args, tags=tags))
        ls = self.linear_solver.init(jac, options={})
        dynamic, static = eqx.partition(ls, eqx.is_array)
        ls = eqx.combine(jax.lax.stop_gradient(dynamic), static)
        dtype = jnp.result_type(*jax.tree_util.tree_leaves(y))
        return _State(
            linear_state=(jac, ls),
            diffsize=jnp.array(jnp.inf, dtype),
            diffsize_prev=jnp.array(1.0, dtype),
            result=optx.RESULTS.successful,
            step=jnp.array(0),
        )

    def step(self, fn, y, args, options, state: _State, tags):
        fx, aux = fn(y, args)
        jac, ls = state.linear_state
        sol = lx.linear_solve(jac, fx, self.linear_solver, state=jax.lax.stop_gradient(ls), throw=False)
        new_y = jax.tree_util.tree_map(lambda a, b: a - b, y, sol.value)
        _, diagonal, _, prod, _, yi_partial, _, control = args
        dz = jax.tree_util.tree_map(lambda d: diagonal * d, prod(sol.value, control))
        z = jax.tree_util.tree_map(lambda a, b: a + diagonal * b, yi_partial, prod(new_y, control))
        scaled = jax.tree_util.tree_map(lambda d, zz: d / (self.atol + self.rtol * jnp.abs(zz)), dz, z)
        new_state = _State(
            linear_state=state.linear_state,
            diffsize=self.norm(scaled),
            diffsize_prev=state.diffsize,
            result=optx.RESULTS.promote(sol.result),
            step=state.step + 1,
        )
        return new_y, new_state, aux

    def terminate(self, fn, y, args, options, state: _State, tags):
        rate = state.diffsize / state.diffsize_prev
        tiny = state.diffsize < self.kappa
        contracting = (rate < 1) & (state.diffsize * rate / (1 - rate) < self.kappa)
        stagnated = (state.step >= 3) & (state.diffsize < 1.0) & (rate > 0.5)
        diverged = (state.step >= 1) & (~jnp.isfinite(state.diffsize) | ((state.step >= 2) & (rate > 2.0)))
        done = (state.step >= 1) & (tiny | contracting | stagnated | diverged)
        result = optx.RESULTS.where(diverged, optx.RESULTS.nonlinear_divergence, optx.RESULTS.successful)
        failed = state.result != optx.RESULTS.successful
        return done | failed, optx.RESULTS.where(failed, state.result, result)

    def postprocess(self, fn, y, aux, args, options, state, tags, result):
        return y, aux, {}


__all__ = ["StateChord"]
