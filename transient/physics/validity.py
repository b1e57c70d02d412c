"""The model's validity indicators along a trajectory (docs/model.md section 7): lubrication, the Winkler layer's
thinness and small strain, negligible inertia. No JAX."""

from __future__ import annotations

import numpy as np

from .contact import contact_half_width
from .laws import LAW_TOLERANCE, get
from .params import Parameters

# Thresholds for the validity warnings: each "<<" of docs/model.md section 7 is taken as "below 0.1" (0.3 for
# h_e/l, whose Winkler correction is O((h_e/l)^2)).
LIMITS = {
    "gap_over_radius": 0.1,
    "deformation_over_thickness": 0.1,
    "thickness_over_contact_length": 0.3,
    "reynolds": 0.1,
    "reynolds_lubrication": 0.1,
    "wall_law_error": LAW_TOLERANCE,  # the law's deformation error against the exact layer (`laws.law_error`)
    "contact_over_radius": 0.1,  # the dry contact's half-width b over a: the layer's strain in a deep contact
    "indentation_over_thickness": 0.1,  # -h_f/h_e where the cylinder is below the undeformed surface: its strain
    "film_over_contact_width": 0.1,  # h_min/max(b, l): the lubrication assumption across a deep contact
}


def validity(p: Parameters, h_f: np.ndarray, min_gap: np.ndarray, u_c: np.ndarray, pressure=None) -> dict:
    """Largest value over the trajectory (SI series) of each indicator, its limit and whether it is violated."""
    a, mu, rho_f = p.cylinder.radius, p.liquid.viscosity, p.liquid.density
    # where h_f <= 0 (the cylinder below the undeformed surface) the film's scale is its minimum thickness
    h, u = np.where(h_f > 0, h_f, min_gap), np.abs(u_c)
    with np.errstate(invalid="ignore"):  # a film jumped negative (a non-physical state): NaN, not a warning
        l = np.sqrt(2.0 * a * h)
    out = {
        "gap_over_radius": float(np.max(h / a)),
        "reynolds": float(np.max(rho_f * u * h / mu)),
        "reynolds_lubrication": float(np.max(rho_f * u * h**2 / (mu * l))),
    }
    if p.layer.thickness > 0:
        out.update(get(p.wall_law).validity(p, h, l, pressure))  # the law's own: thinness, strain, its error
        out.update(_contact(p, h_f, min_gap, l))
    return {k: {"value": v, "limit": LIMITS[k], "violated": bool(v > LIMITS[k])} for k, v in out.items()}


def _contact(p: Parameters, h_f: np.ndarray, min_gap: np.ndarray, l: np.ndarray) -> dict:
    """The deep contact's indicators (docs/wall_laws.md section 7), where the law has a dry contact."""
    try:
        b = contact_half_width(p, p.wall_law)
    except ValueError:  # Winkler at nu = 1/2: no compressibility, no contact of its own
        return {}
    with np.errstate(invalid="ignore"):
        width = np.fmax(b, l)
    return {
        "contact_over_radius": b / p.cylinder.radius,
        "indentation_over_thickness": float(np.max(np.maximum(-h_f, 0.0)) / p.layer.thickness),
        "film_over_contact_width": float(np.nanmax(min_gap / width)),
    }


def warnings(indicators: dict) -> list[str]:
    """One sentence per violated indicator."""
    return [
        f"{k} = {v['value']:.3g} exceeds {v['limit']:g}: outside the model's validity"
        for k, v in indicators.items()
        if v["violated"]
    ]


__all__ = ["LIMITS", "validity", "warnings"]
