"""The build step: a scenario's plan (`plans`) composed with its model's system and initial state into a `Setup`
ready to integrate."""

from __future__ import annotations

import dataclasses
from typing import Any

import jax.numpy as jnp
import numpy as np

from ..discretisation.films import build_film
from ..errors import SettingError
from ..io.scenario import Scenario
from ..models import scenes
from ..models.base import AbstractSystem
from ..models.loads import Loads, Prescribed
from ..models.reduced import ReducedSystem
from ..models.rigid import RigidSystem
from ..models.systems import FilmSystem
from ..physics import laws
from . import plans
from .initial import initial_state
from .plans import Plan


@dataclasses.dataclass
class Setup:
    """Everything a run needs: its plan (`plans.Plan`: scenario, reference scales, grid, options, stop
    rules, save times, output), the system built on it and the initial state (reference units inside)."""

    plan: Plan
    system: AbstractSystem
    y0: np.ndarray

    scenario = property(lambda self: self.plan.scenario)
    ref = property(lambda self: self.plan.ref)
    t_save = property(lambda self: self.plan.t_save)
    stop = property(lambda self: self.plan.stop)
    options = property(lambda self: self.plan.options)
    grid = property(lambda self: self.plan.grid)
    gap_time = property(lambda self: self.plan.gap_time)  # tau units
    save_pressure = property(lambda self: self.plan.save_pressure)
    out_path = property(lambda self: self.plan.out_path)
    block = property(lambda self: self.plan.block)  # saved times per integration block (at most MAX_BLOCKS blocks)


def build(scenario: Scenario, out_path: str | None = None, check: bool = False) -> Setup:
    """Turn a validated scenario into a ready-to-integrate setup (errors name the file, the key and its line).
    check=True validates everything but skips the consistent initial state (no JAX work)."""
    try:
        return _build(scenario, out_path, check)
    except SettingError as e:
        raise scenario.error(e) from None


def _build(scenario: Scenario, out_path: str | None, check: bool) -> Setup:
    pl = plans.plan(scenario, out_path)
    p, ref, grid = scenario.parameters, pl.ref, pl.grid
    loads = Loads(
        start=jnp.asarray(pl.start), end=jnp.asarray(pl.full), t0=jnp.asarray(0.0), duration=jnp.asarray(pl.ramp)
    )
    prescribed = None
    if pl.prescribed is not None:
        times, gaps, speeds = (jnp.asarray(v) for v in pl.prescribed)
        prescribed = Prescribed(times=times, gap=gaps, speed=speeds)
    kind = scenario.scene.kind
    common: dict[str, Any] = dict(  # what every model takes: the loads, the spin rate, the scene and its arguments
        loads=loads,
        theta_rate=jnp.asarray(pl.theta_rate),
        prescribed=prescribed,
        scene_args=jnp.asarray(scenes.get(kind).arguments(scenario.scene), dtype=float).reshape(-1),
        scene=kind,
    )
    system: AbstractSystem
    if pl.model == "reduced":
        system = ReducedSystem(X=jnp.asarray(grid.X), eps=jnp.asarray(float(ref.Lambda)), **common)
    elif pl.model == "full":
        operator = laws.get(p.wall_law).film_operator(
            float(ref.Lambda), grid, p.layer.thickness / ref.l, p.layer.poisson_ratio
        )
        system = FilmSystem(film=build_film(grid, operator), gamma=jnp.asarray(pl.gamma), **common)
    else:
        system = RigidSystem(X=jnp.asarray(grid.X), gap_time=jnp.asarray(pl.gap_time), **common)
    return Setup(pl, system, initial_state(pl, system, check))


__all__ = ["Setup", "build"]
