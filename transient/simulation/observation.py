"""What a run records: the system's observables at saved states, in compiled blocks, and their SI series."""

from __future__ import annotations

from typing import TYPE_CHECKING

import jax
import jax.numpy as jnp
import numpy as np

from .. import _jax, defaults
from ..models import scenes
from ..models.base import AbstractSystem
from .plans import BLOCK

if TYPE_CHECKING:
    from .setup import Setup


def kinematics(obs: dict, u_r, h_r, radius) -> tuple:
    """(u_c [m/s], omega [rad/s], h_f [m], min_gap [m]) of observations in reference units, with the reference speed
    u_r [m/s], gap h_r [m] and the cylinder's radius [m]: numpy or JAX arrays alike (the fit's series trace it)."""
    V, W = obs["V"], obs["W"]
    return 0.5 * (V + W) * u_r, 0.5 * (V - W) * u_r / radius, obs["eta"] * h_r, obs["min_gap"] * h_r


def least_films(grid, H: np.ndarray, eta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The thinnest film (reference units) of each row of nodal films H (samples x nodes) at gaps eta: the least
    value of the film's interpolant between the thinnest node's neighbours (`spectral.nested_argmins`; the opening
    H - eta - X^2 interpolated, X^2 exact), with the point X where it lies; the thinnest node's value and NaN where
    no point between is thinner. The nodes' minimum (a run's min_gap) stands above it, the more the wider the nodes
    at the contact."""
    from ..discretisation.spectral import nested_argmins

    H, eta, X = np.atleast_2d(np.asarray(H, dtype=float)), np.atleast_1d(np.asarray(eta, dtype=float)), grid.X
    opening = H - eta[:, None] - X[None, :] ** 2

    def film(x):  # rows x points
        weights = grid.interpolation_rows(x.ravel()).reshape(*x.shape, -1)
        return eta[:, None] + x**2 + np.einsum("spn,sn->sp", weights, opening)

    rows = np.arange(len(H))
    i = np.argmin(H, axis=1)
    at = nested_argmins(film, X[np.maximum(i - 1, 0)], X[np.minimum(i + 1, len(X) - 1)])
    least = film(at[:, None])[:, 0]
    node = ~(least < H[rows, i])
    return np.where(node, H[rows, i], least), np.where(node, np.nan, at)


def to_si(setup: Setup, ts: np.ndarray, obs: dict) -> dict:
    """Observations (reference units) -> the SI series of storage.SERIES.

    Residuals of the balances are relative to the full loads (the end of any ramp): lift to
    F_g cos(alpha), drag and torque (over a) to F_g sin(alpha) (F_g = rho* g pi a^2). A prescribed-kinematics scene imposes
    no load, so its lift and drag residuals are 0 and its torque residual is relative to the drag.
    """
    r, a = setup.ref, setup.scenario.parameters.cylinder.radius
    end = np.asarray(setup.system.loads.end)
    if scenes.get(setup.system.scene).kinematics_given:
        zero = np.zeros_like(obs["lift"])
        res_lift, res_drag = zero, zero
        drag_scale = np.maximum(np.max(np.abs(obs["drag"])), defaults.FLOOR)
    else:
        res_lift = (obs["lift"] - obs["load_lift"]) / abs(end[0])
        res_drag = (obs["drag"] - obs["load_drag"]) / abs(end[1])
        drag_scale = abs(end[1])
    u_c, omega, h_f, min_gap = kinematics(obs, r.u, r.h, a)
    return {
        "t": ts * r.t,
        "x": obs["Xc"] * r.l,
        "h_f": h_f,
        "theta": obs["theta"],
        "u_c": u_c,
        "omega": omega,
        "dh_f_dt": obs["deta"] * r.h / r.t,
        "lift": obs["lift"] * r.lift,
        "drag": obs["drag"] * r.shear_force,
        "torque": obs["shear"] * r.torque,
        "load_lift": obs["load_lift"] * r.lift,
        "load_drag": obs["load_drag"] * r.shear_force,
        "load_torque": -obs["load_torque"] * r.torque,  # the external torque (hydrodynamic + external = 0)
        "min_gap": min_gap,
        "steady_measure": obs["steady_measure"],
        "residual_lift": res_lift,
        "residual_drag": res_drag,
        "residual_torque": (obs["shear"] - obs["load_torque"]) / drag_scale,
    }


def observer(setup: Setup):
    """(ts, ys) -> the SI series of a block (and the pressure [Pa] when the run saves it): the recorders' view."""

    program: list = []  # the run's observation program, looked up once (its key costs a repr of the system)

    def observe_si(ts, ys):
        obs = observe(setup.system, ts, ys, program)
        block = to_si(setup, np.asarray(ts), obs)
        full = setup.plan.model == "full"
        block["spatial_error"] = setup.grid.error_estimate(obs["pressure"]) if full else np.zeros(len(ts))
        if full:  # the slaved models' min_gap is their closed form's
            block["h_min"] = least_films(setup.grid, obs["film"], obs["eta"])[0] * setup.ref.h
        else:
            block["h_min"] = block["min_gap"]
        if setup.save_pressure:
            block["pressure"] = obs["pressure"] * setup.ref.p
        return block

    return observe_si


def _observe_block(system, ts, ys):
    return jax.vmap(system.observe)(ts, ys)


def observe(system: AbstractSystem, ts, ys, program: list | None = None) -> dict:
    """system.observe at each (t, y), evaluated in padded blocks of BLOCK so one compilation serves all.
    `program`: a list the caller keeps across calls on one system, holding the compiled program once looked up."""
    ts, ys = np.asarray(ts, float), np.asarray(ys, float)
    k = len(ts)
    pad = (-k) % BLOCK
    tp = np.concatenate([ts, np.repeat(ts[-1:], pad)])
    yp = np.concatenate([ys, np.repeat(ys[-1:], pad, axis=0)])
    out = None
    if program:
        f = program[0]
    else:
        f = _jax.aot("observe_block", _observe_block, system, jnp.asarray(tp[:BLOCK]), jnp.asarray(yp[:BLOCK]))[0]
        if program is not None:
            program.append(f)
    for b in range(0, len(tp), BLOCK):  # every block has the same shapes: one lookup serves them all
        o = f(system, jnp.asarray(tp[b : b + BLOCK]), jnp.asarray(yp[b : b + BLOCK]))
        o = {key: np.asarray(v) for key, v in o.items()}
        out = o if out is None else {key: np.concatenate([out[key], o[key]]) for key in o}
    return {key: v[:k] for key, v in out.items()}


__all__ = ["kinematics", "least_films", "observe", "observer", "to_si"]
