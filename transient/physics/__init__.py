"""Physics: parameters (SI), the leading-order closed forms, reference scales and the wall laws.

May import: `transient.errors` (and JAX/equinox in `wall` only; a wall law's operator methods in `laws`, the
discretisation, when called). Imported by every other stage."""

from . import closed_forms
from .params import FLAT_FIELDS, Cylinder, Incline, Layer, Liquid, Parameters
from .reference import Reference

__all__ = ["FLAT_FIELDS", "Cylinder", "Incline", "Layer", "Liquid", "Parameters", "Reference", "closed_forms"]
