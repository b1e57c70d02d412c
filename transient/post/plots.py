"""Figures: a trajectory's plot, and the four steady figures from this project's solvers.

Each figure function returns the data it drew (so tests check numbers, not pixels) and writes a PNG.
"""

from __future__ import annotations

import os

import numpy as np
from matplotlib.figure import Figure  # a figure without pyplot: no global backend is chosen

from ..io.storage import Trajectory
from ..physics import closed_forms as cf
from ..physics.laws import get


def plot_trajectory(tr: Trajectory, path: str, times: list[float] | None = None) -> dict:
    """h_f, u_c and Omega against time (steady and closed-form values marked) and the deformation
    delta = -kappa p at chosen times [s] (default: four log-spaced saved times). Writes a PNG."""
    t = tr.t
    s = tr.steady.as_dict() if tr.steady is not None else {}
    has_profiles = tr.pressure is not None and tr.parameters.layer.compliant
    fig = Figure(figsize=(11, 7.5), constrained_layout=True)
    axes = fig.subplots(2, 2)
    tt = np.where(t > 0, t, np.nan)
    for ax, key, label, unit in (
        (axes[0, 0], "h_f", "gap $h_f$", "m"),
        (axes[0, 1], "u_c", "speed $u_c$", "m/s"),
        (axes[1, 0], "omega", r"spin $\Omega$", "rad/s"),
    ):
        ax.semilogx(tt, getattr(tr, key), "k-", lw=1.5, label="transient")
        if key in s:
            ax.axhline(s[key], color="C0", ls=":", label=f"final ({tr.status})")
        if f"{key}_direct" in s:
            ax.axhline(s[f"{key}_direct"], color="C2", ls="--", lw=1, label="direct steady (Newton)")
        if f"{key}_closed" in s:
            ax.axhline(s[f"{key}_closed"], color="C3", ls="-.", lw=1, label="closed form")
        ax.set_xlabel("time $t$ [s]")
        ax.set_ylabel(f"{label} [{unit}]")
        ax.legend(fontsize=8)
    ax = axes[1, 1]
    chosen = []
    left_out = ""
    if has_profiles:
        grid, l_ref, left_out = _profile_grid(tr)
        has_profiles = grid is not None
    if has_profiles:
        if times is None:
            times = np.geomspace(t[t > 0][0], t[-1], 4)
        idx = sorted({int(np.argmin(np.abs(t - ti))) for ti in times})
        X = np.linspace(-6.0, 6.0, 601)
        law = get(tr.parameters.wall_law)
        for i in idx:
            p_X = grid.interpolate(tr.pressure[i], X)
            delta = law.deformation(tr.parameters, X * l_ref, p_X)  # the law's own response to the pressure
            ax.plot(X * l_ref * 1e3, delta, "-", label=f"t = {t[i]:.3g} s")
            chosen.append(float(t[i]))
        ax.set_xlabel("position $x$ relative to the lowest point [mm]")
        ax.set_ylabel(law.deformation_label)
        ax.legend(fontsize=8)
    else:
        ax.text(
            0.5,
            0.5,
            "rigid wall: no deformation"
            if not tr.parameters.layer.compliant
            else f"deformation not drawn:\n{left_out}"
            if left_out
            else "pressure not saved",
            ha="center",
            va="center",
            transform=ax.transAxes,
        )
        ax.set_axis_off()
    fig.suptitle(f"{os.path.basename(tr.attrs.get('scenario_path', ''))}: {tr.status}")
    fig.savefig(path, dpi=110)
    return {"path": path, "profile_times": chosen, "left_out": left_out}


def _profile_grid(tr: Trajectory):
    """(grid, l_ref, "") of the deformation profiles, from the file's /solver and /reference groups, or (None, None,
    why not) when a file lacks them (the rest of the plot needs neither)."""
    from ..discretisation.grids import make_grid

    sv, ref = tr.groups.get("solver"), tr.groups.get("reference")
    if sv is None or ref is None:
        return None, None, f"the file has no /{'solver' if sv is None else 'reference'} group"
    try:
        grid = make_grid(
            str(sv.get("discretisation", "spectral")),
            int(sv["grid_n"]),
            float(sv["domain_half_width"]),
            float(sv["map_scale"]),
        )
        l_ref = float(ref["l_m"])
    except KeyError as e:
        group = "reference" if e.args and e.args[0] == "l_m" else "solver"
        return None, None, f"the file's /{group} group has no attribute {e.args[0]!r}"
    except (TypeError, ValueError) as e:
        return (
            None,
            None,
            f"the file's /solver and /reference groups do not describe a grid ({' '.join(str(e).split())})",
        )
    if len(grid.X) != tr.pressure.shape[1]:
        return None, None, f"the file's /solver grid has {len(grid.X)} nodes, its pressure {tr.pressure.shape[1]}"
    return grid, l_ref, ""


def figure_rotation(path: str) -> dict:
    """(a) a Omega/u_c against Lambda (torque-free sliding), with 21/256 Lambda^2."""
    from ..models.steady import sliding_coefficients

    lam = np.geomspace(1e-3, 1e2, 26)
    beta = np.array([sliding_coefficients(L).beta for L in lam])
    fig = Figure(figsize=(5.5, 4.2), constrained_layout=True)
    ax = fig.subplots()
    ax.loglog(lam, beta, "ko", ms=4, label="numerical (this project)")
    fine = np.geomspace(1e-3, 1e2, 200)
    ax.loglog(fine, cf.beta_series(fine), "C3-", lw=1, label=r"$\frac{21}{256}\Lambda^2$")
    ax.set_xlabel(r"compliance $\Lambda$")
    ax.set_ylabel(r"$a\Omega/u_c$")
    ax.set_ylim(1e-8, 1)
    ax.legend()
    fig.savefig(path, dpi=110)
    return {"Lambda": lam, "beta": beta}


def figure_deformation(path: str) -> dict:
    """(b) the rescaled deformation Delta/Lambda = -P(X) for Lambda = 0.1, 0.4, 1, 3."""
    from ..models.steady import sliding_coefficients

    X = np.linspace(-5, 5, 401)
    out: dict = {"X": X}
    fig = Figure(figsize=(5.5, 4.2), constrained_layout=True)
    ax = fig.subplots()
    for L in (0.1, 0.4, 1.0, 3.0):
        P = sliding_coefficients(L).pressure(X)
        out[L] = -P
        ax.plot(X, -P, label=rf"$\Lambda = {L:g}$")
    ax.set_xlabel(r"$X = x/\sqrt{2 a h_f}$")
    ax.set_ylabel(r"$\Delta/\Lambda = -P$")
    ax.legend()
    fig.savefig(path, dpi=110)
    return out


def figure_forces(path: str) -> dict:
    """(c) normalised drag and lift against Lambda with their asymptotic series."""
    from ..models.steady import sliding_coefficients

    lam = np.geomspace(1e-2, 1e2, 25)
    sols = [sliding_coefficients(L) for L in lam]
    drag, lift = np.array([s.drag for s in sols]), np.array([s.lift for s in sols])
    fig = Figure(figsize=(10, 4.2), constrained_layout=True)
    a1, a2 = fig.subplots(1, 2)
    fine = np.geomspace(1e-2, 1e2, 300)
    a1.semilogx(lam, drag, "ko", ms=4, label="numerical")
    ok = cf.drag_series(fine) > 0
    a1.semilogx(fine[ok], cf.drag_series(fine[ok]), "C3-", lw=1, label=r"$1 - \frac{441}{1280}\Lambda^2$")
    a1.set_xlabel(r"$\Lambda$")
    a1.set_ylabel(r"drag / $(2\sqrt{2}\pi\mu u_c a^{1/2} h_f^{-1/2})$")
    a1.set_ylim(0, 1.1)
    a1.legend()
    a2.semilogx(lam, lift, "ko", ms=4, label="numerical")
    series = cf.lift_series(fine)
    ok = series > 0
    a2.semilogx(fine[ok], series[ok], "C3-", lw=1, label=r"$\frac{3\pi}{8}\Lambda - \frac{2157\pi}{2048}\Lambda^3$")
    a2.semilogx(fine, cf.LIFT_1 * fine, "C0:", lw=1, label=r"$\frac{3\pi}{8}\Lambda$")
    a2.set_xlabel(r"$\Lambda$")
    a2.set_ylabel(r"lift / $(2\mu u_c a/h_f)$")
    a2.set_ylim(0, 0.7)
    a2.legend()
    fig.savefig(path, dpi=110)
    return {"Lambda": lam, "drag": drag, "lift": lift}


def figure_buoyancy_spin(path: str, params=None) -> dict:
    """(d) buoyancy-driven steady spin Omega against the layer's softness 1/(2G + lambda), numerical
    (finite compliance) against the 21/128 closed form, for a fixed cylinder and angle."""
    from ..errors import NoSteadyState
    from ..models.steady import steady_state
    from ..physics.params import MODERATE, Parameters

    if params is None:  # the moderate scenario's cylinder, liquid, layer thickness and angle
        params = Parameters.from_flat(**MODERATE)
    # 2G + lambda spanning Lambda* from 0.01 to the softest layer with a steady state (Lambda* ~ 1.1)
    L0 = cf.buoyancy_closed_form(params).Lambda_star
    M0 = 2 * params.layer.shear_modulus + params.layer.lame_lambda
    lstars = np.geomspace(0.01, 1.05, 18)
    moduli = M0 * (L0 / lstars) ** 5
    num, closed, kept = [], [], []
    for M in moduli:
        p = params.replace(shear_modulus=M / 3, lame_lambda=M / 3)
        try:
            num.append(steady_state(p).omega)
        except NoSteadyState:
            continue
        closed.append(cf.buoyancy_closed_form(p).omega)
        kept.append(M)
    kept, num, closed = np.array(kept), np.array(num), np.array(closed)
    fig = Figure(figsize=(5.5, 4.2), constrained_layout=True)
    ax = fig.subplots()
    ax.loglog(kept, num, "ko", ms=4, label="numerical steady state")
    ax.loglog(kept, closed, "C3-", lw=1, label="closed form (21/128 law)")
    ax.invert_xaxis()
    ax.set_xlabel(r"layer modulus $2G + \lambda$ [Pa] (softer to the right)")
    ax.set_ylabel(r"spin $\Omega$ [rad/s]")
    ax.set_title(
        f"a = {params.cylinder.radius * 1e3:g} mm, alpha = {params.incline.angle_deg:g} deg, h_e = {params.layer.thickness * 1e6:g} um",
        fontsize=9,
    )
    ax.legend()
    fig.savefig(path, dpi=110)
    return {"modulus": kept, "omega": num, "omega_closed": closed}


def figure_wall_laws(path: str) -> dict:
    """(e) a realistic coating (300 um, nu = 0.3 to 0.5): the buoyancy-driven steady spin and gap against G on the
    exact elastic layer (solid) and under the thin-layer law for that nu (dashed: Winkler below 1/2, incompressible
    at 1/2), and each thin law's deformation error against the exact layer (`physics.laws.law_error`)."""
    from ..errors import NonConvergence, NoSteadyState
    from ..models.steady import exact_layer_steady_state, steady_state
    from ..physics.laws import LAW_TOLERANCE, law_error
    from ..physics.params import MODERATE, Parameters

    base = {k: v for k, v in MODERATE.items() if k != "lame_lambda"}
    base.update(layer_thickness=3e-4)
    moduli = np.geomspace(1e4, 1e7, 10)
    fig = Figure(figsize=(14, 4.4), constrained_layout=True)
    a1, a2, a3 = fig.subplots(1, 3)
    out: dict = {"G": moduli}
    cases = [("winkler", nu) for nu in (0.3, 0.45, 0.49)] + [("incompressible", 0.5)]
    for j, (law, nu) in enumerate(cases):
        thin, exact, errors = [], [], []
        for G in moduli:
            p = Parameters.from_flat(**{**base, "shear_modulus": G, "poisson_ratio": nu, "wall_law": law})
            try:
                s = steady_state(p)
                thin.append((G, s.omega, s.h_f))
                errors.append((G, s.wall_law_error))
            except (NoSteadyState, NonConvergence):  # the error at the law's closed-form gap
                errors.append((G, law_error(p, law, cf.buoyancy_closed_form(p).h_f)))
            try:
                e = exact_layer_steady_state(p)
                exact.append((G, e.omega, e.h_f))
            except (NoSteadyState, NonConvergence):
                pass
        key = f"nu{nu:g}"
        out[key] = {"law": law, "thin": np.array(thin), "exact": np.array(exact), "error": np.array(errors)}
        color = f"C{j}"
        if exact:
            G, om, hf = np.array(exact).T
            a1.loglog(G, om, "-", color=color, marker="o", ms=3, label=f"exact layer, nu = {nu:g}")
            a2.loglog(G, hf * 1e6, "-", color=color, marker="o", ms=3)
        if thin:
            G, om, hf = np.array(thin).T
            a1.loglog(G, om, "--", color=color, lw=1, label=f"{law}, nu = {nu:g}")
            a2.loglog(G, hf * 1e6, "--", color=color, lw=1)
        G, err = np.array(errors).T
        a3.loglog(
            G, err, "--", color=color, marker="o", ms=3, mfc="none" if not thin else color, label=f"{law}, nu = {nu:g}"
        )
    a3.axhline(LAW_TOLERANCE, color="k", lw=0.8, ls=":")
    a3.text(1.1e4, LAW_TOLERANCE * 1.15, "auto's tolerance", fontsize=8)
    for ax, ylabel in (
        (a1, r"steady spin $\Omega$ [rad/s]"),
        (a2, r"steady gap $h_f$ [$\mu$m]"),
        (a3, "thin law's deformation error against the exact layer"),
    ):
        ax.set_xlabel("shear modulus G [Pa]")
        ax.set_ylabel(ylabel)
    a1.legend(fontsize=7)
    a3.legend(fontsize=7)
    a1.set_title("h_e = 300 um, a = 5 mm, 10 deg, 1 Pa s; solid: exact layer, dashed: thin law", fontsize=8)
    a3.set_title("at the steady gap (hollow: no thin-law steady state)", fontsize=9)
    fig.savefig(path, dpi=110)
    return out


FIGURES = {
    "rotation_vs_compliance.png": figure_rotation,
    "deformation_profiles.png": figure_deformation,
    "drag_lift_vs_compliance.png": figure_forces,
    "buoyancy_spin_vs_modulus.png": figure_buoyancy_spin,
}
WALL_LAW_FIGURE = "wall_laws_vs_modulus.png"
"""`transient figures --wall-laws` (`figure_wall_laws`): minutes of exact-layer solves, so not with the steady four."""


def steady_figures(outdir: str) -> dict:
    """Write the four steady figures into outdir; returns {file name: data}."""
    os.makedirs(outdir, exist_ok=True)
    return {name: fn(os.path.join(outdir, name)) for name, fn in FIGURES.items()}
