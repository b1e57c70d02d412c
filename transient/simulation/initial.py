"""A run's initial state: at rest, the rigid-wall lubrication pressure, or a restart, and its consistency with the
loads at t = 0."""

from __future__ import annotations

from typing import cast

import jax.numpy as jnp
import numpy as np

from .. import _jax
from ..discretisation.grids import FiniteVolume, Truncated
from ..models import scenes
from ..models.base import AbstractSystem
from ..models.rigid import rigid_pressure, rigid_unknowns
from ..models.systems import FilmSystem
from .observation import observe
from .plans import Plan


def initial_state(pl: Plan, system: AbstractSystem, check: bool = False) -> np.ndarray:
    """The run's initial state (reference units): the restart's, the rigid models' (eta0, 0, 0), or the full
    model's at rest or with the rigid-wall pressure, made consistent with the loads (`consistent`; skipped when
    `check`: no JAX work)."""
    scenario, grid = pl.scenario, pl.grid
    if pl.y_restart is not None:
        y0 = pl.y_restart
    elif pl.model != "full":
        y0 = np.array([pl.eta0, 0.0, 0.0])
    elif scenario.initial.kind == "rest":
        y0 = np.concatenate([np.zeros(grid.n + 1), [pl.eta0, 0.0, 0.0]])
    else:
        y0 = rigid_pressure_state(cast(FilmSystem, system), pl.eta0, grid)  # the full model's
    if pl.model == "full" and not check:
        y0 = consistent(cast(FilmSystem, system), y0)
    return np.asarray(y0)


def rigid_pressure_state(system: FilmSystem, eta0: float, grid: Truncated | FiniteVolume) -> np.ndarray:
    """Start (a): the rigid-wall lubrication pressure at gap eta0 with the sliding and squeeze rates
    that carry the loads on a rigid wall (prescribed scene: the prescribed rates)."""
    args = (jnp.asarray(grid.X), jnp.asarray(eta0), system.loads, system.prescribed, system.scene, system.scene_args)
    P = _jax.aot("rigid_start", _rigid_start, *args)[0](*args)  # one program, not some twenty eager operations
    return np.concatenate([np.asarray(P), [eta0, 0.0, 0.0]])


def _rigid_start(X, eta0, loads, prescribed, scene, scene_args):
    V, deta, _ = rigid_unknowns(0.0, eta0, loads, prescribed, scene, scene_args)
    return rigid_pressure(X, eta0, V, deta)


def consistent(system: FilmSystem, y0: np.ndarray, iterations: int = 12) -> np.ndarray:
    """Adjust the symmetric part of the pressure (by a multiple alpha of 1/H^2, the squeeze shape) until the
    discrete lift, tails included, equals the load at t = 0. Drag and torque hold by construction.

    The lift residual is read from the run's own observation program (`observe`, needed for the run anyway, so
    the start costs no program of its own) and solved for alpha by the secant method: the residual is nearly
    affine in alpha, so it converges in two or three evaluations, to the round-off of the lift."""
    if scenes.get(system.scene).kinematics_given:  # no loads to balance
        return y0
    y0 = np.asarray(y0, dtype=float)
    n = system.n_nodes
    shape = np.zeros_like(y0)
    shape[:n] = squeeze_shape(np.asarray(system.film.X), y0[n])
    program: list = []

    def residual(alpha):
        obs = observe(system, np.zeros(1), (y0 + alpha * shape)[None, :], program)
        return float(obs["lift"][0] - obs["load_lift"][0]), abs(float(obs["load_lift"][0]))

    a0, (r0, load) = 0.0, residual(0.0)
    a1 = 1e-3
    r1, _ = residual(a1)
    for _ in range(iterations):
        if abs(r1) <= 1e-15 * max(load, 1.0) or r1 == r0:
            break
        a0, r0, a1 = a1, r1, a1 - r1 * (a1 - a0) / (r1 - r0)
        r1, _ = residual(a1)
    return y0 + a1 * shape


def squeeze_shape(X, eta):
    """The symmetric pressure shape 1/H^2 of a rigid squeeze film at gap eta (NumPy or JAX arrays): what `consistent`
    adds to make the lift equal the load."""
    return 1.0 / (eta + X**2) ** 2


__all__ = ["consistent", "initial_state", "rigid_pressure_state", "squeeze_shape"]
