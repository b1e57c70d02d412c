"""What a scene is (`AbstractScene`), and the one registry of them (`register`, `get`).

A scene says what is imposed on the cylinder and which three equations close the motion's unknowns
(V, eta', W) = ((u_c + a Omega)/u_r, dh_f/dtau, (u_c - a Omega)/u_r) (docs/model.md section 6). Each scene is one
module of this package holding one `AbstractScene` subclass, which owns everything about it: its equations for the
full film and for the rigid wall (and for the reduced model where it is derived), the scenario keys it reads and
their checks, and what its steady state means. The rest of the package asks the scene and never tests its name. A
new scene is a new module that subclasses `AbstractScene` and calls `register` on an instance
(tests/test_plugin_scene.py defines one, outside the package).

No JAX at import (the scenario's checks read the registry); the equations import it when they are called.
"""

from __future__ import annotations

import abc
import dataclasses

from ..._keys import Key
from ..._registry import Registry

MODELS = ("rigid", "reduced", "full")
"""The models a run can integrate, cheapest first (`transient.models.choice`, docs/reduced_model.md)."""


@dataclasses.dataclass(frozen=True, kw_only=True)
class SceneKey(Key):
    """A [scene] key of a scene's own (`AbstractScene.own_keys`): a `Key` (type, allowed range or choices, in the
    units its name gives) with its name and default, those two given by name."""

    name: str
    default: object = None


class AbstractScene(abc.ABC):
    """A scene: its name (the scenario's `scene.kind`), what it reads and means, and its equations."""

    name: str
    """`scene.kind` in a scenario."""
    description: str = ""
    """One line: what is imposed."""
    keys: tuple[str, ...] = ()
    """The shipped [scene] keys (`io.settings.SceneSettings`) it reads besides `kind` (the others are refused as
    unused)."""
    own_keys: tuple[SceneKey, ...] = ()
    """[scene] keys of its own, which no other scene reads (a scenario may give them when the scene is registered;
    `SceneSettings.value` reads them)."""
    kinematics_given: bool = False
    """The gap and the speed are given (as tables in time): no loads, the run starts at the first gap, and the
    film's relaxation, not the gap's, says when it is steady."""
    buoyancy_steady: bool = False
    """Its steady state is the buoyancy-driven torque-free one of `steady_state` (what `transient steady` solves and
    `run` cross-checks)."""
    models: tuple[str, ...] = MODELS
    """The models it is derived for (the rigid wall always, for a rigid layer)."""
    not_rigid_because: str = ""
    """Why the rigid model is not derived for it, where `models` omits it (a compliant run's model choice says so)."""

    def reads(self, key: str) -> bool:
        """Whether it reads the [scene] key `key` (a shipped one in `keys`, or one of its own)."""
        return key in self.keys or any(k.name == key for k in self.own_keys)

    def arguments(self, settings) -> tuple[float, ...]:
        """The numbers its equations take from its [scene] settings, in the order they read them (`args` of
        `film_rows` and `rigid_unknowns`; `scene_args` of the reduced system). Traced, so a new value reuses the
        compiled run."""
        return ()

    def check(self, settings) -> None:
        """Raise `SettingError` for [scene] settings (`io.settings.SceneSettings`) it cannot run (a `scene.torque_N`
        on a scene whose `keys` lack it is refused before)."""
        return None

    @abc.abstractmethod
    def film_rows(self, rows: dict, u, ev: dict, tau, prescribed, args):
        """The three equations, affine in u = (V, eta', W), of the full film at time tau: from the balances `rows`
        (lift, drag and torque residuals, each affine in u), u itself, the film's quantities `ev`, the
        prescribed kinematics (`loads.Prescribed` or None) and the scene's `arguments`. A tuple of three scalars."""

    @abc.abstractmethod
    def rigid_unknowns(self, tau, eta, loads, prescribed, args):
        """(V, eta', W) on a rigid wall at gap eta (`rigid.RigidSystem`'s closed-form loads: int P dX =
        -3 pi eta'/(2 eta^(3/2)), drag 2 pi V/eta^(1/2) + pi (W - V)/eta^(1/2), torque pi (W - V)/eta^(1/2)); `args`:
        the scene's `arguments`."""

    def reduced_leading(self, system, tau, eta):
        """(V, eta') at leading order on the slow manifold of the reduced model (`reduced.ReducedSystem`)."""
        raise NotImplementedError(f"the reduced model is not derived for the {self.name} scene")

    def reduced_unknowns(self, system, tau, eta, leading):
        """(V, eta', W) of the reduced model at (tau, eta), `leading` = (V0, eta0', V0', eta0'') on its manifold."""
        raise NotImplementedError(f"the reduced model is not derived for the {self.name} scene")

    def kinematics(self, settings) -> tuple | None:
        """(times [s], gaps [m], speeds [m/s]) where the kinematics are given (`kinematics_given`), else None."""
        return None

    def applied_torque(self, settings) -> float:
        """The external torque [N m/m] the scene applies (`scene.torque_N` where it reads it)."""
        return 0.0


_REGISTRY: Registry[AbstractScene] = Registry("scene", AbstractScene)
register, unregister, get, find, names = _REGISTRY.functions()

__all__ = ["MODELS", "AbstractScene", "SceneKey", "find", "get", "names", "register", "unregister"]
