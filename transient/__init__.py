"""transient: time-dependent soft lubrication of a cylinder sliding down a soft-coated incline."""

from . import _jax  # noqa: F401  (float64 and the compilation cache, before any JAX use)
from . import closed_forms
from .newton import NonConvergence
from .params import Cylinder, Incline, Layer, Liquid, ParameterError, Parameters
from .steady import SlidingSolution, SteadyState, sliding_coefficients, steady_state

__version__ = "0.1.0"

__all__ = [
    "Cylinder",
    "Incline",
    "Layer",
    "Liquid",
    "NonConvergence",
    "ParameterError",
    "Parameters",
    "SlidingSolution",
    "SteadyState",
    "closed_forms",
    "sliding_coefficients",
    "steady_state",
]
