"""Analysis of a trajectory: steady values and how they were detected, the late relaxation time,
the transient spin peak, the closed forms, and the model's validity indicators (docs/model.md section 7)."""

from __future__ import annotations

import numpy as np

from ..io.storage import Trajectory
from ..physics import closed_forms as cf
from ..physics.validity import LIMITS, warnings
from ..physics.validity import validity as _validity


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
    """`transient.physics.validity.validity` of a trajectory read back."""
    return _validity(tr.parameters, tr.h_f, tr.min_gap, tr.u_c, tr.pressure)


def analyse(tr: Trajectory) -> dict:
    """Everything `transient inspect` reports, as plain numbers."""
    s = tr.steady.as_dict() if tr.steady is not None else {}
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
        if p.layer.compliant:
            c = cf.buoyancy_closed_form(p)
            out["time_scales_s"] = vars(cf.time_scales(p.cylinder.radius, c.u_c, c.h_f, c.Lambda_star))
    out["warnings"] = warnings(out["validity"])
    out["notes"] = _notes(tr, out)
    return out


def _notes(tr: Trajectory, out: dict) -> list[str]:
    """Plain words on a trajectory that did not end as planned, and what that means for the fitted numbers."""
    notes = []
    if tr.status == "running":
        notes.append(
            "status 'running': the run that wrote this file was killed, or is still writing it; the "
            "trajectory is partial (up to its last flushed block)"
        )
    elif tr.status == "interrupted":
        notes.append("the run was interrupted: the trajectory is partial (up to the interrupt)")
    if tr.status != "steady" and out.get("relaxation_time_s") and any(out["relaxation_time_s"].values()):
        notes.append(
            "the late relaxation time is fitted to a trajectory that did not reach its steady state: "
            "it measures the approach to the last saved value, not to the steady state"
        )
    return notes


__all__ = ["LIMITS", "analyse", "relaxation_time", "validity"]
