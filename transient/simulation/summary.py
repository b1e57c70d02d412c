"""A run's steady summary: its final values beside the closed forms and the direct steady solve (the cross-check,
solved beside the integration)."""

from __future__ import annotations

from typing import cast

import jax.numpy as jnp
import numpy as np

from ..io.records import SteadySummary
from ..models import scenes
from ..models.systems import FilmSystem
from ..physics import closed_forms as cf
from ..physics import laws
from .observation import least_films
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


def thinnest_film(setup: Setup, y) -> float | None:
    """The thinnest film [m] at the full model's state y (reference units), between the nodes (`least_films`); None
    for the other models (no film on a grid)."""
    if setup.plan.model != "full" or not np.all(np.isfinite(y)):
        return None
    system = cast(FilmSystem, setup.system)
    n = system.n_nodes
    eta = float(y[n])
    H = np.asarray(system.film.gap(jnp.asarray(y[:n]), jnp.asarray(eta)))
    return float(least_films(setup.grid, H[None, :], np.array([eta]))[0][0]) * setup.ref.h


def final_pressure(setup: Setup, y) -> np.ndarray | None:
    """The film pressure [Pa] at the grid's nodes at state y (reference units); None for the slaved models."""
    if setup.plan.model != "full" or not np.all(np.isfinite(y)):
        return None
    return np.asarray(y)[: setup.system.n_nodes] * setup.ref.p


def steady_summary(setup: Setup, series: dict, status: str, direct=True, y=None) -> SteadySummary:
    """Final values beside the closed forms and the direct Newton steady state where it applies (`direct`: True
    to solve it here, a future from `direct_steady`, or False/None for none). A failed direct solve is the
    summary's `direct_error`, beside the run's own values. `y`: the final state (reference units), from which the
    thinnest film is read between nodes (`thinnest_film`); without it, the recorded nodes' minimum."""
    p = setup.scenario.parameters
    h_min = thinnest_film(setup, np.asarray(y)) if y is not None else None
    out = {
        "u_c": series["u_c"][-1],
        "h_f": series["h_f"][-1],
        "omega": series["omega"][-1],
        "h_min": series["min_gap"][-1] if h_min is None else h_min,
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
                return SteadySummary(**out)
            out.update(u_c_direct=d.u_c, h_f_direct=d.h_f, omega_direct=d.omega, h_min_direct=d.h_min)
            out.update(contact_half_width_direct=d.half_width, direct_method=d.method)
            for k in ("u_c", "h_f", "omega"):
                out[f"rel_diff_{k}_direct"] = out[k] / out[f"{k}_direct"] - 1.0
    return SteadySummary(**out)


__all__ = ["direct_steady", "steady_summary"]
