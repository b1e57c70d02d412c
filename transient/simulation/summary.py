"""A run's steady summary: its final values beside the closed forms and the direct steady solve (the cross-check,
solved beside the integration)."""

from __future__ import annotations

from ..models import scenes
from ..physics import closed_forms as cf
from ..physics import laws
from .setup import Setup


def direct_steady(setup: Setup):
    """The direct Newton steady state of the setup's parameters started in a background thread, where the summary
    will use it (compliant layer, torque-free scene), else None: a future whose result is the steady state.

    It needs programs of its own (one per grid and mode, residual, Jacobian and observables together: three for
    the default scene), which load and run while the main thread integrates: on two or more cores the comparison
    then costs little of the run's wall time."""
    p = setup.scenario.parameters
    if not p.layer.compliant or not scenes.get(setup.system.scene).buoyancy_steady:
        return None
    import concurrent.futures

    from ..models.steady import steady_state

    pool = concurrent.futures.ThreadPoolExecutor(1, thread_name_prefix="transient-direct-steady")
    future = pool.submit(steady_state, p)
    pool.shutdown(wait=False)  # the thread ends with its solve
    return future


def steady_summary(setup: Setup, series: dict, status: str, direct=True) -> dict:
    """Final values beside the closed forms and the direct Newton steady state where it applies (`direct`: True
    to solve it here, a future from `direct_steady`, or False/None for none)."""
    p = setup.scenario.parameters
    out = {
        "u_c": series["u_c"][-1],
        "h_f": series["h_f"][-1],
        "omega": series["omega"][-1],
        "h_min": series["min_gap"][-1],
        "t_final": series["t"][-1],
        "reached": status == "steady",
    }
    if p.layer.compliant:
        c = cf.buoyancy_closed_form(p)
        out.update(u_c_closed=c.u_c, h_f_closed=c.h_f, omega_closed=c.omega, Lambda_star=c.Lambda_star)
        out["closed_form_law"] = c.law
        out["closed_form_applies"] = cf.closed_form_applies(p, c)
        for k in ("u_c", "h_f", "omega"):
            out[f"rel_diff_{k}"] = out[k] / out[f"{k}_closed"] - 1.0
        if out["h_f"] > 0:  # undefined for a cylinder below the undeformed surface (no NaN in the summary)
            out["Lambda"] = laws.get(p.wall_law).Lambda(p, out["u_c"], out["h_f"])
        if direct and scenes.get(setup.system.scene).buoyancy_steady:
            from ..models.steady import steady_state

            try:
                d = steady_state(p) if direct is True else direct.result()
            except Exception as e:  # noqa: BLE001 - a cross-check: its failure is a warning beside the run's result
                out["direct_error"] = f"{type(e).__name__}: {e}"
                return out
            out.update(u_c_direct=d.u_c, h_f_direct=d.h_f, omega_direct=d.omega, h_min_direct=d.h_min)
            out.update(contact_half_width_direct=d.half_width, direct_method=d.method)
            for k in ("u_c", "h_f", "omega"):
                out[f"rel_diff_{k}_direct"] = out[k] / out[f"{k}_direct"] - 1.0
    return out


__all__ = ["direct_steady", "steady_summary"]
