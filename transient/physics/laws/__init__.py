"""Wall laws as plug-ins: one module per law, each an `AbstractLaw` registered once (`base.register`).

- `base`: `AbstractLaw` (what a law owns) and the registry (`register`, `get`, `find`, `names`);
- `exact`: the exact bonded layer's kernel K(k h_e) and multiplier m(k), which every law is measured against;
- `winkler`, `incompressible`, `elastic_layer`: the shipped laws (cheapest first);
- `choice`: each thin law's deformation error against the exact layer, and the auto choice.

A new law is one module anywhere that subclasses `AbstractLaw` and registers an instance.
"""

from . import elastic_layer, incompressible, winkler  # noqa: F401  (each registers its law)
from .base import _REGISTRY, AbstractLaw, find, get, names, reduced_model_laws, register, unregister
from .choice import LAW_TOLERANCE, choose, law_error, law_errors, thin_laws
from .exact import exact_multiplier, kernel

LAWS = _REGISTRY.items
"""The registered laws by name (read only: `register` adds one)."""

__all__ = [
    "LAWS",
    "LAW_TOLERANCE",
    "AbstractLaw",
    "choose",
    "exact_multiplier",
    "find",
    "get",
    "kernel",
    "law_error",
    "law_errors",
    "names",
    "reduced_model_laws",
    "register",
    "thin_laws",
    "unregister",
]
