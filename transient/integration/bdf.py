"""A variable-order BDF (the numerical differentiation formulas, orders 1 to 5) compiled into one `lax.while_loop`.

The history is the array D of backward differences of the solution (rows 0..order+2), rescaled when the step
changes. Each step predicts y from D, corrects it by Newton iterations on (I - c J) with c = h/alpha[order], keeps
the Jacobian J across steps (refreshed only when Newton fails to converge with a stale one) and the LU until the
step or the order changes; the error estimate is error_const[order] times the correction. After order + 1 equal
steps the next step and order come from the error estimates at orders order - 1, order and order + 1. Saved times
are interpolated by the polynomial through the differences. Same outputs as the diffrax block (`integrate._solve_block`):
saved times and states (t1 last), an outcome code, the event flags and the step counts.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import jax.scipy.linalg as jsl
import numpy as np
from jax import lax

MAX_ORDER = 5
NEWTON_MAXITER = 4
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


def solve_block(system, tol, y0, t0, ts, max_steps, events):
    """Integrate dy/dt = system.rhs from (t0, y0) through the save times ts, stopping at the first accepted step
    where one of `events` (callables (t, y) -> bool) holds. Returns (saved times with t1 last, saved states, code
    index into `integrate._CODES`, event flags, accepted steps, rejected steps); unreached saves are inf."""
    rtol, atol = tol
    n = y0.shape[0]
    dtype = y0.dtype
    gamma, alpha, error_const = (jnp.asarray(a, dtype) for a in (_GAMMA, _ALPHA, _ERROR_CONST))
    rows = jnp.arange(_ROWS)
    n_save = ts.shape[0]
    t_end = ts[-1]

    def f(t, y):
        return system.rhs(t, y)

    def jac(t, y):
        return jax.jacfwd(lambda z: f(t, z))(y)

    newton_tol = jnp.maximum(10.0 * jnp.finfo(dtype).eps / rtol, jnp.minimum(0.03, jnp.sqrt(rtol)))
    f0 = f(t0, y0)
    scale0 = atol + rtol * jnp.abs(y0)
    d0, d1 = _rms(y0 / scale0), _rms(f0 / scale0)
    h0 = jnp.where((d0 < 1e-5) | (d1 < 1e-5), 1e-6, 0.01 * d0 / d1)
    h0 = jnp.minimum(h0, t_end - t0)
    eye = jnp.eye(n, dtype=dtype)
    state = dict(
        t=jnp.asarray(t0, dtype),
        D=jnp.zeros((_ROWS, n), dtype).at[0].set(y0).at[1].set(f0 * h0),
        order=jnp.asarray(1),
        h=h0,
        equal=jnp.asarray(0),
        J=jac(t0, y0),
        lu=jsl.lu_factor(eye),
        lu_ok=jnp.asarray(False),
        fresh=jnp.asarray(True),
        idx=jnp.asarray(0),
        out=jnp.full((n_save, n), jnp.inf, dtype),
        accepted=jnp.asarray(0),
        attempts=jnp.asarray(0),
        code=jnp.asarray(-1),  # -1 running; then 0 successful, 1 event, 2 step limit, 3 step underflow
        mask=jnp.zeros(len(events), bool),
    )

    def running(s):
        return s["code"] < 0

    def attempt(s):
        order, h, D = s["order"], s["h"], s["D"]
        t_new = s["t"] + h
        c = h / alpha[order]
        lu = lax.cond(s["lu_ok"], lambda: s["lu"], lambda: jsl.lu_factor(eye - c * s["J"]))
        low = rows <= order
        y_pred = jnp.sum(jnp.where(low[:, None], D, 0.0), axis=0)
        scale = atol + rtol * jnp.abs(y_pred)
        weights = jnp.where((rows >= 1) & low, jnp.concatenate([gamma, jnp.zeros(_ROWS - MAX_ORDER - 1, dtype)]), 0.0)
        psi = (weights @ D) / alpha[order]

        def newton(k):
            fy = f(t_new, k["y"])
            dy = jsl.lu_solve(lu, c * fy - psi - k["d"])
            dy_norm = _rms(dy / scale)
            started = k["i"] > 0
            rate = dy_norm / k["dy_norm"]
            diverging = (
                started & ((rate >= 1.0) | (rate ** (NEWTON_MAXITER - k["i"]) / (1.0 - rate) * dy_norm > newton_tol))
            ) | ~jnp.all(jnp.isfinite(fy))
            y = jnp.where(diverging, k["y"], k["y"] + dy)
            d = jnp.where(diverging, k["d"], k["d"] + dy)
            converged = ~diverging & ((dy_norm == 0.0) | (started & (rate / (1.0 - rate) * dy_norm < newton_tol)))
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

        def save(carry):
            i, out = carry
            x = (ts[i] - (t_new - h * jnp.arange(MAX_ORDER))) / (h * (1.0 + jnp.arange(MAX_ORDER)))
            p = jnp.where(jnp.arange(MAX_ORDER) < order, jnp.cumprod(x), 0.0)
            return i + 1, out.at[i].set(Da[0] + p @ Da[1 : MAX_ORDER + 1])

        def saves():
            return lax.while_loop(
                lambda c_: (c_[0] < n_save) & (ts[jnp.minimum(c_[0], n_save - 1)] <= t_new), save, (s["idx"], s["out"])
            )

        idx, out = lax.cond(accept, saves, lambda: (s["idx"], s["out"]))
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
        order_next = jnp.where(change, order + jnp.argmax(factors) - 1, order)
        factor = jnp.where(accept, jnp.where(change, jnp.minimum(10.0, safety * jnp.max(factors)), 1.0), shrink)
        t_next = jnp.where(accept, t_new, s["t"])
        left = t_end - t_next
        factor = jnp.where(accept & (h * factor > left), left / h, factor)  # the last step ends on the last save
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
                    jnp.where(~done & (h_next <= 10.0 * jnp.finfo(dtype).eps * jnp.abs(t_next)), 3, -1),
                ),
            ),
        )
        return dict(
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
    y_last = s["D"][0]
    out_ts = jnp.concatenate([jnp.where(jnp.arange(n_save) < s["idx"], ts, jnp.inf), s["t"][None]])
    out_ys = jnp.concatenate([s["out"], y_last[None]])
    return (
        out_ts,
        out_ys,
        s["code"],
        tuple(s["mask"][i] for i in range(len(events))),
        s["accepted"],
        s["attempts"] - s["accepted"],
    )


__all__ = ["MAX_ORDER", "solve_block"]
