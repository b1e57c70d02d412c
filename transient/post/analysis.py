"""Analysis of a trajectory: steady values and how they were detected, the late relaxation time,
the transient spin peak, the closed forms, and the model's validity indicators (docs/model.md section 7)."""

from __future__ import annotations

import numpy as np

from ..io.storage import Trajectory
from ..physics import closed_forms as cf

# Thresholds for the validity warnings: each "<<" of docs/model.md section 7 is taken as "below 0.1" (0.3 for
# h_e/l, whose Winkler correction is O((h_e/l)^2)).
LIMITS = {
    "gap_over_radius": 0.1,
    "deformation_over_thickness": 0.1,
    "thickness_over_contact_length": 0.3,
    "reynolds": 0.1,
    "reynolds_lubrication": 0.1,
}


def relaxation_time(t: np.ndarray, y: np.ndarray, lo: float = 1e-7, hi: float = 1e-3) -> float | None:
    """Time constant [s] of the late exponential approach of y to its final value: a straight-line fit of
    ln|y - y_final| against t where the relative distance lies in [lo, hi]; None if too few points."""
    d = np.abs(y[:-1] - y[-1]) / abs(y[-1])
    sel = (d > lo) & (d < hi)
    if sel.sum() < 3:
        return None
    slope = np.polyfit(t[:-1][sel], np.log(d[sel]), 1)[0]
    return -1.0 / slope if slope < 0 else None


def validity(tr: Trajectory) -> dict:
    """Largest value over the trajectory of each indicator, its limit and whether it is violated."""
    p = tr.parameters
    a, mu, rho_f = p.cylinder.radius, p.liquid.viscosity, p.liquid.density
    # where h_f <= 0 (the cylinder below the undeformed surface) the film's scale is its minimum thickness
    h, u = np.where(tr.h_f > 0, tr.h_f, tr.min_gap), np.abs(tr.u_c)
    with np.errstate(invalid="ignore"):  # a film jumped negative (a non-physical state): NaN, not a warning
        l = np.sqrt(2.0 * a * h)
    out = {
        "gap_over_radius": float(np.max(h / a)),
        "reynolds": float(np.max(rho_f * u * h / mu)),
        "reynolds_lubrication": float(np.max(rho_f * u * h**2 / (mu * l))),
    }
    if p.layer.thickness > 0:
        out["thickness_over_contact_length"] = float(np.max(p.layer.thickness / l))
        if tr.pressure is not None:
            out["deformation_over_thickness"] = float(p.layer.kappa * np.max(np.abs(tr.pressure)) / p.layer.thickness)
    return {k: {"value": v, "limit": LIMITS[k], "violated": v > LIMITS[k]} for k, v in out.items()}


def analyse(tr: Trajectory) -> dict:
    """Everything `transient inspect` reports, as plain numbers."""
    s = tr.steady
    out = {
        "status": tr.status,
        "message": tr.attrs.get("message", ""),
        "samples": int(len(tr.t)),
        "t_final_s": float(tr.t[-1]) if len(tr.t) else None,
        "final": {k: float(getattr(tr, k)[-1]) for k in ("u_c", "h_f", "omega")} if len(tr.t) else {},
        "steady_detection": {
            "reached": bool(s.get("reached", False)),
            "criterion": "|dh_f/dt|/h_f x gap time below stop.steady_tol",
            "final_measure": float(tr.steady_measure[-1]) if len(tr.t) else None,
        },
        "closed_forms": {
            k: s[k] for k in s if k.endswith("_closed") or k.startswith("rel_diff") or k in ("Lambda_star", "Lambda")
        },
        "solver": dict(tr.groups.get("solver", {})),
        "validity": validity(tr) if len(tr.t) else {},
    }
    if len(tr.t) > 3:
        out["relaxation_time_s"] = {k: relaxation_time(tr.t, getattr(tr, k)) for k in ("h_f", "u_c")}
        i = int(np.argmax(np.abs(tr.omega)))
        out["spin_peak"] = {
            "omega": float(tr.omega[i]),
            "t_s": float(tr.t[i]),
            "over_final": float(tr.omega[i] / tr.omega[-1]) if tr.omega[-1] else None,
        }
        p = tr.parameters
        if p.layer.kappa > 0:
            c = cf.buoyancy_closed_form(p)
            out["time_scales_s"] = vars(cf.time_scales(p.cylinder.radius, c.u_c, c.h_f, c.Lambda_star))
    out["warnings"] = [
        f"{k} = {v['value']:.3g} exceeds {v['limit']:g}: outside the model's validity"
        for k, v in out["validity"].items()
        if v["violated"]
    ]
    return out
