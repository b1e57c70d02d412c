"""Typed run settings: one small frozen dataclass per scenario section, each holding its defaults and ranges.

`FIELDS` of each class names every key of its section with its type, default and allowed values; `from_table`
checks a section's values against them (after `transient.io.scenario` has checked the types) and the
cross-field rules in `__post_init__`. Every violation is a `SettingError` naming the key. No JAX here.
"""

from __future__ import annotations

import dataclasses
import math
from typing import ClassVar

from .. import defaults
from .._keys import Key
from ..discretisation.grids import DOMAIN_HALF_WIDTH, GRIDS, MAP_SCALE
from ..errors import SettingError, check_range
from ..integration.methods import LINEAR_SOLVERS, ROOT_FINDERS
from ..integration.methods import names as method_names
from ..models.scenes import MODELS
from ..models.scenes import get as get_scene
from ..models.scenes import names as scene_names

INF = math.inf


class _Section:
    """Mixin: `from_table` validates a section's dict against the class's `KEYS` and builds the dataclass."""

    SECTION: ClassVar[str] = ""
    KEYS: ClassVar[dict] = {}

    @classmethod
    def from_table(cls, values: dict):
        kwargs = {}
        for name, spec in cls.KEYS.items():
            if name in values:
                kwargs[name] = spec.check(f"{cls.SECTION}.{name}", values[name])
        return cls(**kwargs)

    def given(self, name: str) -> bool:
        return getattr(self, name) is not None


INITIAL_KINDS = ("rigid_pressure", "rest", "restart")


@dataclasses.dataclass(frozen=True)
class InitialSettings(_Section):
    """[initial]: how the run starts. Gap as a multiple of the closed-form steady gap or in metres; load ramp."""

    kind: str = "rigid_pressure"
    gap_over_steady: float | None = None  # default 2.0 (compliant layers)
    gap_m: float | None = None
    load_ramp_s: float | None = None
    load_ramp_gap_times: float | None = None  # default 0.05 gap times for rest/restart, else 0
    restart_file: str | None = None

    SECTION: ClassVar[str] = "initial"
    KEYS: ClassVar[dict] = {
        "kind": Key(str, choices=INITIAL_KINDS),
        "gap_over_steady": Key(float, 0.0, 1e3),
        "gap_m": Key(float, 0.0, INF, units="m"),
        "load_ramp_s": Key(float, 0.0, INF, closed_lo=True, units="s"),
        "load_ramp_gap_times": Key(float, 0.0, INF, closed_lo=True),
        "restart_file": Key(str),
    }

    def __post_init__(self):
        _one_of_each(self)
        if self.kind == "restart" and not self.restart_file:
            raise SettingError(
                "initial.restart_file", None, "a trajectory file", "initial.kind = 'restart' needs initial.restart_file"
            )


@dataclasses.dataclass(frozen=True)
class SceneSettings(_Section):
    """[scene]: what is imposed on the cylinder (a registered scene, `models.scenes`, and the keys it reads; a
    plug-in scene's keys of its own in `own`, read by `value`)."""

    kind: str = "torque_free"
    torque_N: float = 0.0
    times_s: tuple | None = None
    gap_m: tuple | None = None
    speed_m_s: tuple | None = None
    own: tuple = ()  # (key, value) pairs of the registered scenes' own keys (`AbstractScene.own_keys`), sorted

    SECTION: ClassVar[str] = "scene"
    KEYS: ClassVar[dict] = {
        "kind": Key(str, choices=scene_names),
        "torque_N": Key(float),
        "times_s": Key(list),
        "gap_m": Key(list),
        "speed_m_s": Key(list),
    }

    @classmethod
    def from_table(cls, values: dict):
        kwargs = {name: spec.check(f"scene.{name}", values[name]) for name, spec in cls.KEYS.items() if name in values}
        own_keys = own_scene_keys()
        own = {name: own_keys[name].check(f"scene.{name}", v) for name, v in values.items() if name in own_keys}
        return cls(**kwargs, own=tuple(sorted(own.items())))

    def value(self, name: str):
        """A key of the scene's own: as given, else its `SceneKey` default."""
        given = dict(self.own)
        return (
            given[name] if name in given else next(k for k in get_scene(self.kind).own_keys if k.name == name).default
        )

    def __post_init__(self):
        for name in ("times_s", "gap_m", "speed_m_s"):
            if isinstance(getattr(self, name), list):
                object.__setattr__(self, name, tuple(getattr(self, name)))
        scene = get_scene(self.kind)
        if self.torque_N != 0.0 and not scene.reads("torque_N"):
            users = " or ".join(f"scene.kind = {s!r}" for s in scene_names() if get_scene(s).reads("torque_N"))
            raise SettingError(
                "scene.torque_N", self.torque_N, users, f"scene.torque_N = {self.torque_N!r} needs {users}"
            )
        scene.check(self)


def own_scene_keys() -> dict[str, Key]:
    """The registered scenes' keys of their own (`AbstractScene.own_keys`, each a `Key`): name -> key."""
    return {spec.name: spec for name in scene_names() for spec in get_scene(name).own_keys}


def structured() -> tuple[str, ...]:
    """The methods that can use the structured (Woodbury) solve of a finite-volume film."""
    return method_names(lambda m: m.linear_solver)


@dataclasses.dataclass(frozen=True)
class SolverSettings(_Section):
    """[solver]: discretisation, grid and time stepping."""

    method: str = defaults.METHOD
    rtol: float = defaults.RTOL
    atol: float = defaults.ATOL
    root_finder: str = "state"
    linear_solver: str | None = None  # default: woodbury on finite volumes with BDF or a Rosenbrock method, else dense
    discretisation: str = "spectral"
    grid_n: int | str = "auto"  # "auto": from the scene, then checked (`transient.simulation.plans.auto_grid_n`)
    domain_half_width: float = defaults.X_L
    map_scale: float = 1.0
    max_steps: int = defaults.MAX_STEPS
    lift_stabilisation: float = 1e10
    model: str = "auto"  # rigid, reduced, full or auto (`transient.models.choice`)
    accuracy: float = 1e-3  # the relative error the model choice allows (h_f, u_c, and a Omega against u_c)

    SECTION: ClassVar[str] = "solver"
    KEYS: ClassVar[dict] = {
        "method": Key(str, choices=method_names),
        "rtol": Key(float, 1e-15, 0.1, closed_lo=True),
        "atol": Key(float, 1e-15, 0.1, closed_lo=True),
        "root_finder": Key(str, choices=ROOT_FINDERS),
        "linear_solver": Key(str, choices=LINEAR_SOLVERS),
        "discretisation": Key(str, choices=tuple(GRIDS)),
        "grid_n": Key((int, str)),
        "domain_half_width": Key(float, *DOMAIN_HALF_WIDTH, closed_lo=True, units="contact lengths"),
        "map_scale": Key(float, *MAP_SCALE, closed_lo=True),
        "max_steps": Key(int, 10, 10**8, closed_lo=True),
        "lift_stabilisation": Key(float, 0.0, 1e12),
        "model": Key(str, choices=("auto", *MODELS)),
        "accuracy": Key(float, 0.0, 0.1),
    }

    def __post_init__(self):
        if isinstance(self.grid_n, str) and self.grid_n != "auto":
            raise SettingError(
                "solver.grid_n", self.grid_n, f"'auto' or an integer in [8, {GRIDS[self.discretisation].n_max}]"
            )
        if isinstance(self.grid_n, int):
            check_range(
                "solver.grid_n",
                self.grid_n,
                8,
                GRIDS[self.discretisation].n_max,
                closed_lo=True,
                units=f"for the {self.discretisation} grid",
            )
        if self.linear_solver == "woodbury":
            if self.method not in structured():
                raise SettingError(
                    "solver.linear_solver",
                    "woodbury",
                    f"a solver.method in {list(structured())}",
                    f"solver.linear_solver = 'woodbury' needs solver.method in {list(structured())}, not {self.method!r}",
                )
            if self.discretisation != "finite_volume":
                raise SettingError(
                    "solver.linear_solver",
                    "woodbury",
                    "'dense' on the spectral grid",
                    f"solver.linear_solver = 'woodbury' needs solver.discretisation = 'finite_volume', "
                    f"not {self.discretisation!r}: allowed 'dense' on the spectral grid",
                )

    @property
    def linear_solver_used(self) -> str:
        """The linear solver the run uses (the default resolved)."""
        if self.linear_solver is not None:
            return self.linear_solver
        woodbury = self.discretisation == "finite_volume" and self.method in structured()
        return "woodbury" if woodbury else "dense"


@dataclasses.dataclass(frozen=True)
class StopSettings(_Section):
    """[stop]: end time, steady tolerance, contact threshold."""

    t_end_s: float | None = None
    t_end_gap_times: float | None = None  # default 100
    steady_tol: float = defaults.STEADY_TOL
    contact_gap_m: float | None = None
    contact_gap_over_reference: float | None = None  # default defaults.CONTACT_GAP_OVER_REFERENCE

    SECTION: ClassVar[str] = "stop"
    KEYS: ClassVar[dict] = {
        "t_end_s": Key(float, 0.0, INF, units="s"),
        "t_end_gap_times": Key(float, 0.0, INF),
        "steady_tol": Key(float, 0.0, 1.0),
        "contact_gap_m": Key(float, 0.0, INF, units="m"),
        "contact_gap_over_reference": Key(float, 0.0, 1.0),
    }

    def __post_init__(self):
        _one_of_each(self)


SPACINGS = ("log", "linear")


@dataclasses.dataclass(frozen=True)
class OutputSettings(_Section):
    """[output]: where and what to save."""

    path: str | None = None  # default outputs/<scenario name>.h5
    samples: int = 200
    spacing: str = "log"
    save_pressure: bool = True
    first_sample_gap_times: float = 1e-4

    SECTION: ClassVar[str] = "output"
    KEYS: ClassVar[dict] = {
        "path": Key(str),
        "samples": Key(int, 1, 10**6),
        "spacing": Key(str, choices=SPACINGS),
        "save_pressure": Key(bool),
        "first_sample_gap_times": Key(float, 0.0, 1.0),
    }


ALTERNATIVES = (
    ("initial.gap_m", "initial.gap_over_steady"),
    ("initial.load_ramp_s", "initial.load_ramp_gap_times"),
    ("stop.t_end_s", "stop.t_end_gap_times"),
    ("stop.contact_gap_m", "stop.contact_gap_over_reference"),
)
"""Pairs of keys that say one thing two ways (in SI, or in the run's own scales): a scenario gives at most one of
each (`Scenario.replace` setting one drops the other)."""


def _one_of_each(settings):
    """At most one key of each of the section's `ALTERNATIVES`."""
    for a, b in ALTERNATIVES:
        if a.startswith(f"{settings.SECTION}.") and settings.given(a.split(".")[1]) and settings.given(b.split(".")[1]):
            raise SettingError(a, None, f"one of {a} and {b}", f"{a} and {b} both given: allowed one of them")


SECTIONS = {cls.SECTION: cls for cls in (InitialSettings, SceneSettings, SolverSettings, StopSettings, OutputSettings)}
"""Section name -> its settings class."""

__all__ = [
    "ALTERNATIVES",
    "SECTIONS",
    "InitialSettings",
    "Key",
    "OutputSettings",
    "SceneSettings",
    "SolverSettings",
    "StopSettings",
]
