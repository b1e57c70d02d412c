"""A variable-order BDF (the numerical differentiation formulas, orders 1 to 5) compiled into one `lax.while_loop`.

The history is the array D of backward differences of the solution (rows 0..order+2), rescaled when the step
changes. Each step predicts y from D, corrects it by Newton iterations on (I - c J) with c = h/alpha[order], keeps
the Jacobian J across steps (refreshed only when Newton fails to converge with a stale one) and the LU until the
step or the order changes; the error estimate is error_const[order] times the correction. After order + 1 equal
steps the next step and order come from the error estimates at orders order - 1, order and order + 1. Saved times
are interpolated by the polynomial through the differences, so they cost no steps. The history (differences, order,
step, Jacobian, LU) is handed from block to block: a block ends at its last save time without shortening a step
(only the run's last time t_bound is stepped onto), and the next block goes on from the same history, so dividing a
run into blocks changes neither its steps nor its values. Same outputs as the diffrax block (`integrate._solve_block`):
saved times and states (t1 last), an outcome code, the event flags and the step counts, and then the history.
"""

from __future__ import annotations

from typing import Any

import jax
import jax.numpy as jnp
import jax.scipy.linalg as jsl
import numpy as np
from jax import lax

from .linalg import WoodburySolve

MAX_ORDER = 5
NEWTON_MAXITER = 4
STAGNATION = 1e-2
"""Newton updates (in units of the error tolerance) below which an iteration that stops contracting has converged:
it is then round-off, and changes the step's solution and error estimate by at most 1% of the tolerance."""
_KAPPA = np.array([0.0, -0.1850, -1.0 / 9.0, -0.0823, -0.0415, 0.0])
_GAMMA = np.hstack((0.0, np.cumsum(1.0 / np.arange(1, MAX_ORDER + 1))))
_ALPHA = (1.0 - _KAPPA) * _GAMMA
_ERROR_CONST = _KAPPA * _GAMMA + 1.0 / np.arange(1, MAX_ORDER + 2)
_ROWS = MAX_ORDER + 3


def _rms(x):
    return jnp.sqrt(jnp.mean(x * x))


def _R(factor):
    """The (MAX_ORDER + 1)-square matrix whose leading (k + 1) block rescales the differences of order k by factor."""
    i = jnp.arange(1, MAX_ORDER + 1, dtype=float)[:, None]
    j = jnp.arange(1, MAX_ORDER + 1, dtype=float)[None, :]
    M = jnp.zeros((MAX_ORDER + 1, MAX_ORDER + 1)).at[1:, 1:].set((i - 1.0 - factor * j) / i).at[0].set(1.0)
    return jnp.cumprod(M, axis=0)


def _rescale(D, order, factor):
    """D for a step factor times the current one (rows 0..order; the others unchanged)."""
    k = jnp.arange(MAX_ORDER + 1)
    block = (k[:, None] <= order) & (k[None, :] <= order)
    RU = jnp.where(block, _R(factor), 0.0) @ jnp.where(block, _R(1.0), 0.0) + jnp.diag(jnp.where(k > order, 1.0, 0.0))
    return D.at[: MAX_ORDER + 1].set(RU.T @ D[: MAX_ORDER + 1])


class _Dense:
    """(I - c J) by a dense LU of the Jacobian J."""

    @staticmethod
    def empty(n):
        return np.zeros((n, n)), (np.zeros((n, n)), np.zeros(n, np.int32))

    @staticmethod
    def jacobian(system, t, y):
        return jax.jacfwd(lambda z: system.rhs(t, z))(y)

    @staticmethod
    def factor(system, J, c):
        return jsl.lu_factor(jnp.eye(J.shape[0], dtype=J.dtype) - c * J)

    @staticmethod
    def solve(fac, b):
        return jsl.lu_solve(fac, b)


class _Woodbury:
    """(I - c J) = c (I / c - J) by the system's structured solve (`shifted_solver`, finite volumes): "the Jacobian"
    is the point (t, y) it is taken at, its factorisation the solve's arrays (plain arrays: they are exported)."""

    @staticmethod
    def empty(n):
        fac = (
            *(np.zeros(n) for _ in range(3)),
            np.zeros((n, 4)),
            np.zeros((4, n)),
            (np.zeros((4, 4)), np.zeros(4, np.int32)),
        )
        return (np.asarray(0.0), np.zeros(n)), (fac, np.asarray(1.0))

    @staticmethod
    def jacobian(system, t, y):
        return jnp.asarray(t, y.dtype), y

    @staticmethod
    def factor(system, J, c):
        W = system.shifted_solver(J[0], J[1], 1.0 / c)
        return (W.dl, W.d, W.du, W.Z, W.V, W.K_lu), c

    @staticmethod
    def solve(fac, b):
        arrays, c = fac
        return WoodburySolve(*arrays)(b) / c


_LINEAR: dict[str, Any] = {"dense": _Dense, "woodbury": _Woodbury}


def empty_history(n: int, linear_solver: str = "dense") -> dict:
    """The history a run's first block starts from (NumPy arrays: creating it dispatches nothing to XLA); `n` the
    state's size. `started` false: the block starts afresh from (t0, y0)."""
    J, lu = _LINEAR[linear_solver].empty(n)
    return dict(
        started=np.asarray(False),
        t=np.asarray(0.0),
        D=np.zeros((_ROWS, n)),
        order=np.asarray(1),
        h=np.asarray(0.0),
        equal=np.asarray(0),
        J=J,
        lu=lu,
        lu_ok=np.asarray(False),
        fresh=np.asarray(True),
    )


_HISTORY = tuple(empty_history(1))


def _interpolate(t_s, t, h, order, D):
    """The state at t_s from the polynomial of degree `order` through the differences D at t, t - h, t - 2h, ..."""
    j = jnp.arange(MAX_ORDER)
    x = (t_s - (t - h * j)) / (h * (1.0 + j))
    p = jnp.where(j < order, jnp.cumprod(x), 0.0)
    return D[0] + p @ D[1 : MAX_ORDER + 1]


def solve_block(system, tol, y0, t0, ts, t_bound, max_steps, events, history, linear_solver="dense"):
    """Integrate dy/dt = system.rhs through the save times ts, from `history` when it has started (`empty_history`,
    or the one the previous block returned) and else from (t0, y0), stopping at the first accepted step where one of
    `events` (callables (t, y) -> bool) holds; no step goes past t_bound. Newton's convergence test covers the components
    that `system.newton_weights(n)` marks 1 where the system has that method (a run's sensitivities, whose equations
    are linear, are left out of it, not of the error tests), else all. Returns (saved times with t1 last, saved
    states, code index into `integrate._CODES`, event flags, accepted steps, rejected steps, the history to go on
    from); unreached saves are inf, and a completed block's t1 is its last save time. `linear_solver`: "dense" or
    "woodbury" (the system's structured solve), as `empty_history` was made for."""
    rtol, atol = tol
    linear = _LINEAR[linear_solver]
    n = y0.shape[0]
    dtype = y0.dtype
    gamma, alpha, error_const = (jnp.asarray(a, dtype) for a in (_GAMMA, _ALPHA, _ERROR_CONST))
    rows = jnp.arange(_ROWS)
    n_save = ts.shape[0]

    def f(t, y):
        return system.rhs(t, y)

    def jac(t, y):
        return linear.jacobian(system, t, y)

    weights = system.newton_weights(n) if hasattr(system, "newton_weights") else None

    def newton_norm(x):
        """The RMS norm of Newton's convergence test, over the components the system's `newton_weights` marks 1
        where it has them (a run's sensitivities are left out), else over all."""
        return _rms(x) if weights is None else jnp.sqrt(jnp.sum(weights * x * x) / jnp.sum(weights))

    newton_tol = jnp.maximum(10.0 * jnp.finfo(dtype).eps / rtol, jnp.minimum(0.03, jnp.sqrt(rtol)))

    def afresh():
        f0 = f(t0, y0)
        scale0 = atol + rtol * jnp.abs(y0)
        d0, d1 = _rms(y0 / scale0), _rms(f0 / scale0)
        h0 = jnp.minimum(jnp.where((d0 < 1e-5) | (d1 < 1e-5), 1e-6, 0.01 * d0 / d1), t_bound - t0)
        return dict(
            started=jnp.asarray(True),
            t=jnp.asarray(t0, dtype),
            D=jnp.zeros((_ROWS, n), dtype).at[0].set(y0).at[1].set(f0 * h0),
            order=jnp.asarray(1),
            h=h0,
            equal=jnp.asarray(0),
            J=jac(t0, y0),
            lu=history["lu"],
            lu_ok=jnp.asarray(False),
            fresh=jnp.asarray(True),
        )

    start = lax.cond(history["started"], lambda: jax.tree.map(jnp.asarray, history), afresh)

    def pending(c_, t):
        return (c_[0] < n_save) & (ts[jnp.minimum(c_[0], n_save - 1)] <= t)

    def saves_until(t, h, order, D, idx, out):
        """Every pending save time up to t, from the polynomial (t, h, order, D)."""

        def save(c_):
            i, out = c_
            return i + 1, out.at[i].set(_interpolate(ts[i], t, h, order, D))

        return lax.while_loop(lambda c_: pending(c_, t), save, (idx, out))

    idx0, out0 = saves_until(
        start["t"], start["h"], start["order"], start["D"], jnp.asarray(0), jnp.full((n_save, n), jnp.inf, dtype)
    )  # the saves the previous block's last step covered
    state = dict(
        start,
        idx=idx0,
        out=out0,
        accepted=jnp.asarray(0),
        attempts=jnp.asarray(0),
        code=jnp.where(idx0 >= n_save, 0, -1),  # -1 running; then 0 successful, 1 event, 2 step limit, 3 underflow
        mask=jnp.zeros(len(events), bool),
    )

    def running(s):
        return s["code"] < 0

    def attempt(s):
        order, h, D = s["order"], s["h"], s["D"]
        # a step sized to end on t_bound ends on it exactly: t + (t_bound - t) may round off either side of it
        t_new = jnp.where(
            jnp.abs(t_bound - (s["t"] + h)) <= 4.0 * jnp.finfo(dtype).eps * jnp.abs(t_bound), t_bound, s["t"] + h
        )
        c = h / alpha[order]
        lu = lax.cond(s["lu_ok"], lambda: s["lu"], lambda: linear.factor(system, s["J"], c))
        low = rows <= order
        y_pred = jnp.sum(jnp.where(low[:, None], D, 0.0), axis=0)
        scale = atol + rtol * jnp.abs(y_pred)
        weights = jnp.where((rows >= 1) & low, jnp.concatenate([gamma, jnp.zeros(_ROWS - MAX_ORDER - 1, dtype)]), 0.0)
        psi = (weights @ D) / alpha[order]

        def newton(k):
            fy = f(t_new, k["y"])
            dy = linear.solve(lu, c * fy - psi - k["d"])
            dy_norm = newton_norm(dy / scale)
            started = k["i"] > 0
            rate = dy_norm / k["dy_norm"]
            finite = jnp.all(jnp.isfinite(fy))
            diverging = (
                started & ((rate >= 1.0) | (rate ** (NEWTON_MAXITER - k["i"]) / (1.0 - rate) * dy_norm > newton_tol))
            ) | ~finite
            # stagnated in round-off: no longer contracting, with updates far below the error tolerance (at tight
            # rtol, newton_tol asks for updates of ~10 eps |y|, below the right-hand side's round-off)
            stagnated = started & (rate >= 1.0) & (jnp.maximum(dy_norm, k["dy_norm"]) < STAGNATION) & finite
            y = jnp.where(diverging, k["y"], k["y"] + dy)
            d = jnp.where(diverging, k["d"], k["d"] + dy)
            converged = stagnated | (
                ~diverging & ((dy_norm == 0.0) | (started & (rate / (1.0 - rate) * dy_norm < newton_tol)))
            )
            return dict(y=y, d=d, i=k["i"] + 1, dy_norm=dy_norm, done=diverging | converged, converged=converged)

        k = lax.while_loop(
            lambda k: ~k["done"] & (k["i"] < NEWTON_MAXITER),
            newton,
            dict(
                y=y_pred,
                d=jnp.zeros(n, dtype),
                i=jnp.asarray(0),
                dy_norm=jnp.asarray(1.0, dtype),
                done=jnp.asarray(False),
                converged=jnp.asarray(False),
            ),
        )
        converged, y_new, d = k["converged"], k["y"], k["d"]
        safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + k["i"])
        scale_new = atol + rtol * jnp.abs(y_new)
        error = _rms(error_const[order] * d / scale_new)
        accept = converged & (error <= 1.0)
        refresh = ~converged & ~s["fresh"]  # Newton failed with a stale Jacobian: a fresh one, same step
        J = lax.cond(refresh, lambda: jac(t_new, y_pred), lambda: s["J"])
        shrink = jnp.where(
            converged, jnp.maximum(0.2, safety * error ** (-1.0 / (order + 1))), jnp.where(refresh, 1.0, 0.5)
        )
        # the accepted step's differences
        Da = D.at[order + 2].set(d - D[order + 1]).at[order + 1].set(d)
        upto = (rows <= order + 1)[:, None]
        Da = jnp.where(low[:, None], jnp.flip(jnp.cumsum(jnp.flip(jnp.where(upto, Da, 0.0), 0), 0), 0), Da)

        idx, out = lax.cond(
            accept, lambda: saves_until(t_new, h, order, Da, s["idx"], s["out"]), lambda: (s["idx"], s["out"])
        )
        flags = jnp.stack([e(t_new, y_new) for e in events]) & accept if events else jnp.zeros(0, bool)
        # the next step and order, after order + 1 equal steps
        equal = s["equal"] + 1
        change = accept & (equal >= order + 1)
        e_lo = jnp.where(order > 1, _rms(error_const[jnp.maximum(order - 1, 0)] * Da[order] / scale_new), jnp.inf)
        e_hi = jnp.where(
            order < MAX_ORDER, _rms(error_const[jnp.minimum(order + 1, MAX_ORDER)] * Da[order + 2] / scale_new), jnp.inf
        )
        factors = jnp.stack([e_lo, error, e_hi]) ** (-1.0 / (order + jnp.arange(3)))
        factors = jnp.where(jnp.isfinite(factors), factors, 0.0)
        t_next = jnp.where(accept, t_new, s["t"])
        # the step that reached t_bound keeps its order, step and differences: they are the polynomial the later
        # blocks' saves are read off (a step rescaled to the zero left would divide them by zero)
        finished = accept & (t_next >= t_bound)
        change = change & ~finished
        order_next = jnp.where(change, order + jnp.argmax(factors) - 1, order)
        factor = jnp.where(accept, jnp.where(change, jnp.minimum(10.0, safety * jnp.max(factors)), 1.0), shrink)
        left = t_bound - t_next
        factor = jnp.where(~finished & accept & (h * factor > left), left / h, factor)  # the last step ends on t_bound
        D_next = jnp.where(accept, Da, D)
        D_next = lax.cond(factor != 1.0, lambda: _rescale(D_next, order_next, factor), lambda: D_next)
        h_next = h * factor
        attempts = s["attempts"] + 1
        done = accept & (idx >= n_save)
        code = jnp.where(
            jnp.any(flags),
            1,
            jnp.where(
                done,
                0,
                jnp.where(
                    attempts >= max_steps,
                    2,
                    jnp.where(h_next <= 10.0 * jnp.finfo(dtype).eps * jnp.abs(t_next), 3, -1),
                ),
            ),
        )
        return dict(
            started=s["started"],
            t=t_next,
            D=D_next,
            order=order_next,
            h=h_next,
            equal=jnp.where(factor != 1.0, 0, jnp.where(accept, equal, s["equal"])),
            J=J,
            lu=lu,
            lu_ok=(factor == 1.0) & ~refresh,
            fresh=jnp.where(accept, False, s["fresh"] | refresh),
            idx=idx,
            out=out,
            accepted=s["accepted"] + accept,
            attempts=attempts,
            code=code,
            mask=flags,
        )

    s = lax.while_loop(running, attempt, state)
    completed = s["code"] == 0
    t_last = jnp.where(completed, ts[-1], s["t"])
    y_last = jnp.where(completed, s["out"][-1], s["D"][0])
    out_ts = jnp.concatenate([jnp.where(jnp.arange(n_save) < s["idx"], ts, jnp.inf), t_last[None]])
    out_ys = jnp.concatenate([s["out"], y_last[None]])
    return (
        out_ts,
        out_ys,
        s["code"],
        tuple(s["mask"][i] for i in range(len(events))),
        s["accepted"],
        s["attempts"] - s["accepted"],
        {key: s[key] for key in _HISTORY},
    )


__all__ = ["MAX_ORDER", "empty_history", "solve_block"]
