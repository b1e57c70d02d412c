"""Rosenbrock (linearly implicit) solvers for diffrax, for small dense or structured stiff systems.

Why: on this film (68 unknowns at n = 64) diffrax's Kvaerno5 spends most of a step in its implicit machinery
even on a trivial linear problem of that size (the optimistix root-find loops, the lineax operator, the
conditional Jacobian; measured in CHANGELOG.md). A Rosenbrock step has no
Newton iteration at all: one Jacobian (the structured one of `system`), one LU of I/(h gamma) - J
(or the system's structured solve), and one right-hand side plus one solve per stage. The order
conditions assume the exact Jacobian at (t0, y0), which the structured JVP supplies, and the
non-autonomous term h d_i df/dt, which it supplies too (the loads ramp in time).

Methods (`Tableau`, one class each): RODAS (Hairer & Wanner, Solving ODEs II, 2nd ed., section VI.4; code rodas.f,
coefficient set 1; 6 stages, order 4(3), third-order dense output) and RODAS5 (Di Marzo 1993;
8 stages, order 5(4); its dense output from OrdinaryDiffEq.jl's tableau), both stiffly accurate and L-stable. In the
transformed variables U_i:

    (I/(h gamma) - J) U_i = f(t0 + c_i h, y0 + sum_j a_ij U_j) + sum_j (C_ij/h) U_j + h d_i f_t,

where the stages after the last row of a are the solution itself (y_i = y_{i-1} + U_{i-1}),
y1 = y_last + U_last, and the error estimate is U_last (the difference from the embedded solution). The stages after
the first are one loop over the tableau as arrays (`_arrays`), so the right-hand side is compiled once, not once per
stage: fewer kernels for XLA to compile and, in a later process, to load.
"""

from __future__ import annotations

from typing import ClassVar, NamedTuple

import diffrax as dfx
import equinox as eqx
import jax
import jax.numpy as jnp
import jax.scipy.linalg as jsl

from .. import _jax  # noqa: F401


class Tableau(NamedTuple):
    """A stiffly accurate Rosenbrock method in the transformed form of the module docstring: rows of
    `a` for the stages before the solution stages, rows of `c` for every stage after the first,
    stage nodes, the d_i of the time derivative, and the dense-output rows (see `RodasInterpolation`)."""

    gamma: float
    a: tuple
    c: tuple
    nodes: tuple
    d: tuple
    dense: tuple
    order: int


# RODAS (Hairer & Wanner, Solving ODEs II, section VI.4; code rodas.f, coefficient set 1)
RODAS4 = Tableau(
    gamma=0.25,
    a=(
        (1.544,),
        (0.9466785280815826, 0.2557011698983284),
        (3.314825187068521, 2.896124015972201, 0.9986419139977817),
        (1.221224509226641, 6.019134481288629, 12.53708332932087, -0.6878860361058950),
    ),
    c=(
        (-5.6688,),
        (-2.430093356833875, -0.2063599157091915),
        (-0.1073529058151375, -9.594562251023355, -20.47028614809616),
        (7.496443313967647, -10.24680431464352, -33.99990352819905, 11.70890893206160),
        (8.083246795921522, -7.981132988064893, -31.52159432874371, 16.31930543123136, -6.058818238834054),
    ),
    nodes=(0.0, 0.386, 0.21, 0.63, 1.0, 1.0),
    d=(0.25, -0.1043, 0.1035, -0.0362, 0.0, 0.0),
    dense=(
        (10.12623508344586, -7.487995877610167, -34.80091861555747, -7.992771707568823, 1.025137723295662),
        (-0.6762803392801253, 6.087714651680015, 16.43084320892478, 24.76722511418386, -6.594389125716872),
    ),
    order=4,
)

# RODAS5 (Di Marzo 1993; Hairer & Wanner's rodas5 coefficients): 8 stages, order 5(4), stiffly accurate
RODAS5 = Tableau(
    gamma=0.19,
    a=(
        (2.0,),
        (3.040894194418781, 1.041747909077569),
        (2.576417536461461, 1.622083060776640, -0.9089668560264532),
        (2.760842080225597, 1.446624659844071, -0.3036980084553738, 0.2877498600325443),
        (-14.09640773051259, 6.925207756232704, -41.47510893210728, 2.343771018586405, 24.13215229196062),
    ),
    c=(
        (-10.31323885133993,),
        (-21.04823117650003, -7.234992135176716),
        (32.22751541853323, -4.943732386540191, 19.44922031041879),
        (-20.69865579590063, -8.816374604402768, 1.260436877740897, -0.7495647613787146),
        (-46.22004352711257, -17.49534862857472, -289.6389582892057, 93.60855400400906, 318.3822534212147),
        (
            34.20013733472935,
            -14.15535402717690,
            57.82335640988400,
            25.83362985412365,
            1.408950972071624,
            -6.551835421242162,
        ),
        (
            42.57076742291101,
            -13.80770672017997,
            93.98938432427124,
            18.77919633714503,
            -31.58359187223370,
            -6.685968952921985,
            -5.810979938412932,
        ),
    ),
    nodes=(0.0, 0.38, 0.3878509998321533, 0.4839718937873840, 0.4570477008819580, 1.0, 1.0, 1.0),
    d=(0.19, -0.1823079225333714636, -0.319231832186874912, 0.3449828624725343, -0.377417564392089818, 0.0, 0.0, 0.0),
    # the stiffly accurate dense output of OrdinaryDiffEq.jl's Rodas5 (rows h2., h3., h4. of its tableau; the
    # interpolant of `RodasInterpolation` with three rows), checked here on the stiff Prothero-Robinson component
    # and on the film (tests/integration/test_rosenbrock.py, tests/models/test_full_model.py)
    dense=(
        (
            27.354592673333357,
            -6.925207756232857,
            26.40037733258859,
            0.5635230501052979,
            -4.699151156849391,
            -1.6008677469422725,
            -1.5306074446748028,
            -1.3929872940716344,
        ),
        (
            44.19024239501722,
            1.3677947663381929e-13,
            202.93261852171622,
            -35.5669339789154,
            -181.91095152160645,
            3.4116351403665033,
            2.5793540257308067,
            2.2435122582734066,
        ),
        (
            -44.0988150021747,
            -5.755396159656812e-13,
            -181.26175034586677,
            56.99302194811676,
            183.21182741427398,
            -7.480257918273637,
            -5.792426076169686,
            -5.32503859794143,
        ),
    ),
    order=5,
)


def _arrays(tb: Tableau, dtype):
    """The tableau as arrays: A (s + 1, s), each stage's point y0 + A[i] U and the solution's y0 + A[s] U (the
    stages after the last row of `a` adding one U each); C (s, s), with C[i] U the stage's sum over C_ij U_j; the
    nodes, the d_i, and the three dense rows over all stages (zero-padded: RODAS has two rows of five)."""
    s = len(tb.nodes)
    A = [[0.0] * s for _ in range(s + 1)]
    for i in range(1, s + 1):
        if i <= len(tb.a):
            A[i][: len(tb.a[i - 1])] = tb.a[i - 1]
        else:
            A[i] = list(A[i - 1])
            A[i][i - 1] += 1.0
    C = [[0.0] * s for _ in range(s)]
    for i in range(1, s):
        C[i][: len(tb.c[i - 1])] = tb.c[i - 1]
    dense = [list(r) + [0.0] * (s - len(r)) for r in tb.dense] + [[0.0] * s] * (3 - len(tb.dense))
    return tuple(jnp.asarray(x, dtype) for x in (A, C, tb.nodes, tb.d, dense))


class RodasInterpolation(dfx.AbstractLocalInterpolation):
    """Dense output of a step from the method's dense rows (combinations k_a, k_b, k_c of the stage vectors):
    y(theta) = (1 - theta) y0 + theta (y1 + (1 - theta)(k_a + theta (k_b + theta k_c))); RODAS has two rows
    (k_c = 0, third order), RODAS5 three."""

    t0: jax.Array  # type: ignore[misc]
    t1: jax.Array  # type: ignore[misc]
    y0: jax.Array
    y1: jax.Array
    k_a: jax.Array
    k_b: jax.Array
    k_c: jax.Array

    def _at(self, t):
        th = (t - self.t0) / (self.t1 - self.t0)
        return (1.0 - th) * self.y0 + th * (self.y1 + (1.0 - th) * (self.k_a + th * (self.k_b + th * self.k_c)))

    def evaluate(self, t0, t1=None, left: bool = True):
        del left
        if t1 is None:
            return self._at(t0)
        return self._at(t1) - self._at(t0)


class AbstractRosenbrock(dfx.AbstractAdaptiveSolver):
    """A stiffly accurate Rosenbrock method (its class's `tableau`) with the exact Jacobian of the vector
    field at the start of each step; for ODE terms dy/dt = f(t, y) with a flat array state.
    `linear_solver`: "dense" (LU of I/(h gamma) - J) or "woodbury" (the system's `shifted_solver`, passed
    as the solve's args)."""

    tableau: ClassVar[Tableau]
    linear_solver: str = eqx.field(static=True, default="dense")
    term_structure: ClassVar = dfx.AbstractTerm
    interpolation_cls: ClassVar = RodasInterpolation

    def order(self, terms):
        return self.tableau.order

    def error_order(self, terms):
        return self.tableau.order  # the estimate is the difference from the order p - 1 solution: O(h^p)

    def init(self, terms, t0, t1, y0, args):
        return None

    def step(self, terms, t0, t1, y0, args, solver_state, made_jump):
        del solver_state, made_jump
        tb = self.tableau
        h = t1 - t0

        def f(t, y):
            return terms.vf(t, y, args)

        if self.linear_solver == "woodbury":
            f0, f_t = jax.jvp(lambda t: f(t, y0), (t0,), (jnp.ones_like(t0),))
            solve = args.shifted_solver(t0, y0, 1.0 / (h * tb.gamma))
        else:
            # f, df/dt and df/dy in one forward pass over the n + 1 directions of (t, y)
            basis = jnp.eye(y0.shape[0] + 1, dtype=y0.dtype)
            f0, df = jax.vmap(lambda e: jax.jvp(f, (t0, y0), (e[0], e[1:])), out_axes=(None, 0))(basis)
            f_t, J = df[0], df[1:].T
            lu = jsl.lu_factor(jnp.eye(y0.shape[0], dtype=y0.dtype) / (h * tb.gamma) - J)
            solve = lambda b: jsl.lu_solve(lu, b)  # noqa: E731
        # the stages after the first in one loop (module docstring): the right-hand side is compiled once
        A, C, nodes, d, dense = _arrays(tb, y0.dtype)
        s = len(tb.nodes)
        U0 = jnp.zeros((s,) + y0.shape, y0.dtype).at[0].set(solve(f0 + (h * d[0]) * f_t))

        def stage(i, U):
            fi = f(t0 + nodes[i] * h, y0 + A[i] @ U)
            return U.at[i].set(solve(fi + (h * d[i]) * f_t + (C[i] @ U) / h))

        U = jax.lax.fori_loop(1, s, stage, U0)
        y1 = y0 + A[s] @ U
        k_a, k_b, k_c = dense @ U
        dense_info = dict(y0=y0, y1=y1, k_a=k_a, k_b=k_b, k_c=k_c)
        return y1, U[-1], dense_info, None, dfx.RESULTS.successful

    def func(self, terms, t0, y0, args):
        return terms.vf(t0, y0, args)


class Rodas4(AbstractRosenbrock):
    """RODAS: 6 stages, order 4(3), third-order dense output."""

    tableau: ClassVar[Tableau] = RODAS4


class Rodas5(AbstractRosenbrock):
    """RODAS5: 8 stages, order 5(4), a stiffly accurate dense output (saved times cost no steps)."""

    tableau: ClassVar[Tableau] = RODAS5


__all__ = ["RODAS4", "RODAS5", "AbstractRosenbrock", "Rodas4", "Rodas5", "RodasInterpolation", "Tableau"]
