"""The auto choice of wall law: each thin law's deformation error against the exact layer, and the choice."""

from __future__ import annotations

import math

import numpy as np

from ..params import Parameters
from .base import get, names
from .exact import exact_multiplier

LAW_TOLERANCE = 0.05
"""The auto choice takes the cheapest law whose deformation error (`law_errors`) is at most this."""


# The rigid-wall pressure 2X/(1 + X^2)^2 has the Fourier transform ~ |kl| e^{-|kl|}: the deformation error is
# weighted by it over the band that carries the pressure (kl in (0, 12], the rest < 1e-4 of it).
_KL = np.linspace(1e-3, 12.0, 4000)
_WEIGHT = _KL * np.exp(-_KL)


def law_error(p: Parameters, law: str, h_f: float) -> float:
    """Relative deformation error of `law` against the exact layer, at contact length l = sqrt(2 a h_f):
    int |m_law - m| |p_hat| dk / int m |p_hat| dk with the rigid-wall pressure's spectrum."""
    layer = p.layer
    l = math.sqrt(2.0 * p.cylinder.radius * h_f)
    k = _KL / l
    m = exact_multiplier(k, layer.thickness, layer.shear_modulus, layer.poisson_ratio)
    m_law = get(law).multiplier(p, k)
    return float(np.sum(np.abs(m_law - m) * _WEIGHT) / np.sum(m * _WEIGHT))


def thin_laws() -> tuple[str, ...]:
    """The registered thin-layer laws, cheapest first: the auto choice's candidates."""
    return tuple(n for n in names() if get(n).thin)


def law_errors(p: Parameters) -> dict:
    """Each thin law's deformation error (`law_error`) at its own closed-form steady gap, and that gap's h_e/l; a
    law that cannot model the layer (`AbstractLaw.unavailable`) has an infinite error and says why."""
    out = {}
    for name in thin_laws():
        law = get(name)
        why = law.unavailable(p.layer)
        if why is not None:
            out[name] = {"error": math.inf, "slenderness": math.nan, "why": why}
            continue
        h = law.closed_form(p).h_f
        out[name] = {
            "error": law_error(p, name, h),
            "slenderness": p.layer.thickness / math.sqrt(2 * p.cylinder.radius * h),
        }
    return out


def choose(p: Parameters) -> tuple[str, str]:
    """(wall law, reason with the deciding numbers) for these parameters: 'rigid' without a layer; the asked-for
    law; or, for 'auto', the cheapest thin law whose deformation error is within LAW_TOLERANCE, else the cheapest
    law that is no thin limit (the exact elastic layer); the reason says which numbers decided."""
    layer = p.layer
    if not layer.compliant:
        return "rigid", "layer_thickness = 0"
    try:
        with np.errstate(all="ignore"):  # inputs that overflow are refused right after, by `check_scales`
            errors = law_errors(p)
    except (OverflowError, ZeroDivisionError, ValueError):
        errors = {}
    numbers = ", ".join(
        f"{name}: error {e['error']:.3g} at h_e/l = {e['slenderness']:.3g}"
        if math.isfinite(e["error"])
        else f"{name}: {e.get('why', 'none')}"
        for name, e in errors.items()
    )
    where = f"nu = {layer.poisson_ratio:.4g}; deformation error against the exact layer at each law's gap: {numbers}"
    if layer.model != "auto":
        return layer.model, f"asked for (layer.model = {layer.model!r}); {where}"
    for name in thin_laws():
        if name in errors and errors[name]["error"] <= LAW_TOLERANCE:
            return name, f"auto: the cheapest law within {LAW_TOLERANCE:g}; {where}"
    if not errors:
        fallback = next(n for n in thin_laws() if get(n).unavailable(layer) is None)
        return fallback, f"auto: {where}"
    exact = next(n for n in names() if not get(n).thin)
    return exact, f"auto: no thin law within {LAW_TOLERANCE:g}, the exact elastic layer; {where}"


__all__ = ["LAW_TOLERANCE", "choose", "law_error", "law_errors", "thin_laws"]
