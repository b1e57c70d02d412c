"""Scenes as plug-ins: one module per scene, each an `AbstractScene` registered once (`base.register`).

- `base`: `AbstractScene` (what a scene owns), `SceneKey` (a [scene] key of a scene's own), the registry (`register`, `get`, `find`, `names`) and `MODELS`;
- `torque_free`, `held`, `torque`, `prescribed`: the shipped scenes.

A new scene is one module anywhere that subclasses `AbstractScene` and registers an instance. No JAX at import.
"""

from . import torque_free  # noqa: I001, F401  (each registers its scene, in this order: the default first)
from . import held, torque, prescribed  # noqa: I001, F401
from .base import MODELS, AbstractScene, SceneKey, find, get, names, register, unregister

SCENES = names()
"""The shipped scenes' names (`names()` reads the registry, plug-ins included)."""

__all__ = ["MODELS", "SCENES", "AbstractScene", "SceneKey", "find", "get", "names", "register", "unregister"]
