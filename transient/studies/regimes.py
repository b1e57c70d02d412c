"""The regime map: the thinnest film against the sliding speed, from small to large deformation, for the Winkler, the
thin incompressible and a thick exact layer, in the dry contact's scales (docs/wall_laws.md section 7), where each
law's steady states lie on one curve.

In those scales a steady state depends on the speed U = 4 a^2 mu u_c/(L^2 W_n) alone (Lam is fixed by L = b for the
thin laws, and h_e/L is large for the thick layer), so the map is drawn by varying the layer's modulus under the
BASE cylinder at 10 degrees: a stiffer layer, a faster and shallower state. Beside each law: its small-compliance
closed form (the thin laws), and the large-deformation slopes of section 7's boundary-layer scalings
(H_min ~ U^(1/2) on a Winkler layer, U^(3/5) on a half-space), drawn through the deepest state computed.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from ..errors import NonConvergence, NoSteadyState
from ..physics import closed_forms as cf
from ..physics.contact import normal_load
from ..physics.params import Parameters

FIGURE = "regime_map.png"
BASE = dict(radius=5e-3, cylinder_density=2500.0, liquid_density=1000.0, viscosity=1.0, angle_deg=10.0, gravity=9.81)
"""The cylinder, liquid and incline of every state (the layer varies)."""
CASES: dict[str, dict] = {
    "winkler": dict(wall_law="winkler", layer_thickness=3e-5, poisson_ratio=0.25, width_power=3),
    "incompressible": dict(wall_law="incompressible", layer_thickness=3e-5, poisson_ratio=0.5, width_power=5),
    "thick exact layer": dict(wall_law="elastic_layer", layer_thickness=0.1, poisson_ratio=0.3, width_power=2),
}
"""Each law's layer; width_power k: the dry half-width goes as G^(-1/k), so T = (a/L) tan(alpha) as G^(1/k)."""
TARGETS = np.geomspace(0.1, 1000.0, 13)
"""The tangential loads (a/L) tan(alpha) mapped: from a deep contact (0.1) to a shallow film (1000)."""
SLOPES = {"winkler": 0.5, "thick exact layer": 0.6}
"""Large-deformation exponents of H_min in U (docs/wall_laws.md section 7)."""


def _parameters(case: dict, G: float) -> Parameters:
    layer = {k: v for k, v in case.items() if k != "width_power"}
    return Parameters.from_flat(**BASE, **layer, shear_modulus=G)


def regime_map(targets=TARGETS, progress=None, cases=None) -> dict:
    """For each case, the steady states (`steady_state`) at the tangential loads `targets`: (U, H_min, H_f, beta),
    and the closed form's (U, H_f) where the law has one. Points whose solve fails are listed with the reason."""
    from ..models.contact import scales
    from ..models.steady import steady_state

    out = {}
    for name in CASES if cases is None else cases:
        case = CASES[name]
        law = case["wall_law"]
        p0 = _parameters(case, 3e5)
        T0 = scales(p0, law).target
        rows, failed, closed = [], [], []
        for T in targets:
            p = _parameters(case, 3e5 * (T / T0) ** case["width_power"])
            sc = scales(p, law)
            a, W, mu = p.cylinder.radius, normal_load(p), p.liquid.viscosity
            to_U = 4 * a**2 * mu / (sc.length**2 * W)
            try:
                s = steady_state(p)
            except (NonConvergence, NoSteadyState) as e:
                failed.append({"target": float(T), "reason": f"{type(e).__name__}: {e}"})
                continue
            rows.append([s.u_c * to_U, s.h_min / sc.gap, s.h_f / sc.gap, s.beta])
            if law != "elastic_layer":
                c = cf.buoyancy_closed_form(p)
                closed.append([c.u_c * to_U, c.h_f / sc.gap])
            if progress:
                progress(f"{name}: T = {T:.3g}, U = {rows[-1][0]:.3g}, H_min = {rows[-1][1]:.3g} ({s.method} scales)")
        out[name] = {"states": rows, "closed": closed, "failed": failed}
    return out


def figure(data: dict, path: str) -> None:
    """H_min and a Omega/u_c against U per law, with the closed forms (dashed) and the large-deformation slopes
    (dotted)."""
    fig = Figure(figsize=(11, 4.4), constrained_layout=True)
    a1, a2 = fig.subplots(1, 2)
    for j, (name, d) in enumerate(data.items()):
        if not d["states"]:
            continue
        S = np.array(d["states"])
        color = f"C{j}"
        a1.loglog(S[:, 0], S[:, 1], "o-", color=color, label=f"{name}: numerical $H_{{min}}$")
        if d["closed"]:
            C = np.array(d["closed"])
            a1.loglog(
                C[:, 0], C[:, 1], "--", color="k", lw=1, zorder=3, label=f"{name}: small-compliance closed form $H_f$"
            )
        if name in SLOPES:
            k = SLOPES[name]
            U = np.geomspace(S[:, 0].min() / 3, S[:, 0].min() * 30, 10)
            deep = S[np.argmin(S[:, 0])]
            a1.loglog(U, deep[1] * (U / deep[0]) ** k, ":", color=color, lw=1.5, label=f"{name}: slope {k:g}")
        a2.loglog(S[:, 0], S[:, 3], "o-", color=color, label=name)
    a1.set_xlabel(r"speed $U = 4 a^2 \mu u_c/(L^2 W_n)$")
    a1.set_ylabel(r"thinnest film $H_{min} = 2 a h_{min}/L^2$")
    a1.set_title("film thickness, dry-contact scales ($L$: the dry half-width)", fontsize=10)
    a1.legend(fontsize=7)
    a2.set_xlabel(r"speed $U$")
    a2.set_ylabel(r"spin $a\Omega/u_c$")
    a2.set_title("spin: it grows as the contact deepens", fontsize=10)
    a2.legend(fontsize=8)
    fig.savefig(path, dpi=110)


def local_slopes(states) -> np.ndarray:
    """d log H_min/d log U between successive states, ordered by U."""
    S = np.array(sorted(states))
    return np.diff(np.log(S[:, 1])) / np.diff(np.log(S[:, 0]))


def write(outdir: str, progress=None) -> dict:
    """Compute the map, write regime_map.png and regime_map.json under outdir; the data."""
    import json
    import os

    os.makedirs(outdir, exist_ok=True)
    data = regime_map(progress=progress)
    figure(data, os.path.join(outdir, FIGURE))
    with open(os.path.join(outdir, "regime_map.json"), "w") as f:
        json.dump(data, f, indent=1)
    return data


__all__ = ["CASES", "FIGURE", "SLOPES", "TARGETS", "figure", "local_slopes", "regime_map", "write"]
