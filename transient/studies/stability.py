"""Where methods fail: a stability map over compliance Lambda*, grid n and tolerance rtol, per method.

Every run is the standard relaxation case of `bench` (h_f(0) = 2 h* with the rigid-wall pressure,
torque-free, the layer modulus setting Lambda*) and is classified twice:

- numerics: did the integrator deliver a trajectory to its end? `success`, or `stiff` (explicit method
  at the step limit), `step_limit`, `step_size_underflow`, `divergence` (implicit stages did not
  converge), `non_finite`, `non_physical` (a contact that is an artefact: the film thickness jumps
  negative within a step, or the contact is not reproduced at 2n and rtol/100);
- physics: `contact` (the film closes, and does so again at 2n and rtol/100), `indented` (the run
  settles with the rigid-body gap h_f < 0: the cylinder sits below the undeformed layer surface, a
  state outside `transient.steady`'s h_f > 0 family), `beyond_steady_solver` (steady.NoSteadyState
  although the run settles with h_f > 0) or `none`; and the validity indicators of
  `transient.physics.validity.LIMITS` (docs/model.md section 7) that the trajectory violates.

Horizon: 40 x max(gap time, elastic time) = 40 t_r max(1/Lambda*, Lambda*) (the standard 40 gap times
for Lambda* <= 1; a softer layer needs its elastic time). No steady stop: the plain root finder fails
near the steady state, and the steady measure |dh_f/dt|/h_f is negative once h_f < 0.
Where 10 degrees would put h* above 0.01 a (Lambda* > 2.1), the incline angle is lowered so that
h* = 0.01 a: the dimensionless problem depends on Lambda* alone (the loads in reference units are
2 pi and 3 pi Lambda*/8), so only the SI values (and the validity indicators) change.
"""

from __future__ import annotations

import csv
import json
import math
import os
import sys
import time

import numpy as np

from .. import (
    _jax,  # noqa: F401
    simulation,
)
from ..errors import NonConvergence, NoSteadyState
from ..integration.integrate import integrate
from ..integration.methods import get as registered_method
from ..integration.options import SolverOptions, StopRules
from ..integration.outcomes import Status
from ..io.recorders import StateRecorder
from ..io.storage import json_default
from ..physics.validity import validity
from ..post import analysis
from .cases import case_setup, rigid_setup

METHODS = {  # name -> (solver, root finder); "default" is the project's default method (SolverOptions.method)
    "default": (SolverOptions.method, "state"),
    "kvaerno5": ("Kvaerno5", "state"),
    "plain": ("Kvaerno5", "diffrax"),
    "kvaerno3": ("Kvaerno3", "state"),
    "tsit5": ("Tsit5", "state"),
}
FULL = {
    "lambda_stars": (1e-3, 1e-2, 0.1, 0.5, 1.0, 3.0, 10.0),
    "ns": (32, 64, 128),
    "rtols": (1e-4, 1e-6, 1e-8),
    "methods": ("default", "kvaerno5", "plain", "kvaerno3", "tsit5"),
}
QUICK = {"lambda_stars": (0.01, 3.0, 10.0), "ns": (32,), "rtols": (1e-6,), "methods": ("default", "tsit5")}
NUMERICS = {  # integrate status -> numerical class ('contact' is decided by the contact rule)
    "t_end": "success",
    "steady": "success",
    "stiff": "stiff",
    "step_limit": "step_limit",
    "step_size_underflow": "step_size_underflow",
    "nonconvergence": "divergence",
    "non_finite": "non_finite",
    "internal_error": "internal_error",
}
CLASSES = (
    "success",
    "contact",
    "stiff",
    "step_limit",
    "step_size_underflow",
    "divergence",
    "non_finite",
    "non_physical",
    "internal_error",
)
HORIZON = 40.0  # in max(gap time, elastic time)
MAX_STEPS = 20_000
SAMPLES = 60  # saved times, log-spaced from 0.01 gap times
CONTACT_GAP = 1e-2  # contact: minimum film thickness below this, in h*
CONFIRM_TIME_TOL = 0.1  # a contact is reproduced if the confirming run closes within 10 % of its time


def horizon(setup: simulation.Setup) -> float:
    """End time [t_r]: HORIZON x max(gap time, elastic time Lambda* t_r)."""
    compliant = setup.scenario.parameters.layer.compliant
    return HORIZON * max(setup.gap_time, setup.ref.Lambda if compliant else 0.0)


def _validity(setup: simulation.Setup, ts, obs) -> dict:
    """The validity indicators of the trajectory (`transient.physics.validity`)."""
    si = simulation.to_si(setup, np.asarray(ts), obs)
    p = setup.scenario.parameters
    pressure = np.asarray(obs["pressure"]) * setup.ref.p if p.layer.compliant else None
    return validity(p, si["h_f"], si["min_gap"], si["u_c"], pressure)


def run_case(setup: simulation.Setup, method: str, rtol: float, max_steps: int = MAX_STEPS) -> dict:
    """One run of `setup` with METHODS[method] at rtol (atol = 1e-3 rtol), no steady stop, to `horizon`.
    Returns the raw record (status, statistics, final state over h*, validity) and, under '_series',
    the saved min film thickness for the contact rule."""
    solver, rf = METHODS[method]
    options = SolverOptions(
        method=solver, rtol=float(rtol), atol=float(rtol) * 1e-3, root_finder=rf, max_steps=max_steps
    )
    t_end = horizon(setup)
    stop = StopRules(t_end=t_end, steady_tol=1e-30, steady_after=math.inf, contact_gap=CONTACT_GAP)
    t_save = np.geomspace(min(0.01 * setup.gap_time, t_end / 100), t_end, SAMPLES)
    states = StateRecorder()
    o = integrate(setup.system, setup.y0, t_save, options, stop, [states], block=SAMPLES, include_start=True)
    if o.status == "interrupted":
        raise KeyboardInterrupt
    ts, ys = states.t, states.y
    ok = np.all(np.isfinite(ys), axis=1)
    ts, ys = ts[ok], ys[ok]
    obs = simulation.observe(setup.system, ts, ys)
    val = _validity(setup, ts, obs)
    p = setup.scenario.parameters
    rec = {
        "method": method,
        "solver": solver,
        "root_finder": rf,
        "Lambda_star": setup.ref.Lambda if p.layer.compliant else 0.0,
        "n": setup.grid.n if p.layer.compliant else 0,
        "rtol": float(rtol),
        "atol": float(rtol) * 1e-3,
        "status": o.status,
        "message": o.message,
        "steps": o.steps,
        "rejected": o.rejected,
        "wall_s": o.wall_s,
        "compile_s": o.compile_s,
        # the last finite saved state (integrate's Outcome.t is inf after an event stop)
        "t_final_gap_times": float(ts[-1] / setup.gap_time),
        "horizon_gap_times": float(t_end / setup.gap_time),
        "h_f_over_hstar": float(obs["eta"][-1]),
        "min_gap_over_hstar": float(obs["min_gap"][-1]),
        "residual_lift": float((obs["lift"][-1] - obs["load_lift"][-1]) / obs["load_lift"][-1]),
        "angle_deg": p.incline.angle_deg,
        "validity": {k: v["value"] for k, v in val.items()},
        "violated": [k for k, v in val.items() if v["violated"]],
        "_series": {"t": ts / setup.gap_time, "min_gap": np.asarray(obs["min_gap"])},
    }
    if o.status == "contact":
        rec["t_contact_gap_times"] = _crossing(rec["_series"]["t"], rec["_series"]["min_gap"], CONTACT_GAP)
    return rec


def _crossing(t, g, level):
    """Time where g first falls below `level`, interpolated linearly in log g between the saved points either
    side (the event stops at the end of the step that crossed, which can lie well past the crossing; save
    times inside that step come from the dense output)."""
    below = np.nonzero(g < level)[0]
    i = int(below[0]) if len(below) else len(g) - 1
    if i == 0 or not (g[i - 1] > level > g[i] > 0):
        return float(t[i])
    w = (math.log(g[i - 1]) - math.log(level)) / (math.log(g[i - 1]) - math.log(g[i]))
    return float(t[i - 1] + w * (t[i] - t[i - 1]))


def steady_verdict(setup: simulation.Setup) -> dict:
    """What transient.steady says about this case: the direct steady gap over h*, or why there is none."""
    from ..models.steady import steady_state

    p = setup.scenario.parameters
    if not p.layer.compliant:
        return {"exists": False, "reason": "rigid wall: no steady state under buoyancy (h_f ~ t^-2)"}
    try:
        s = steady_state(p)
    except NoSteadyState as e:
        return {"exists": False, "reason": f"NoSteadyState: {e}"}
    except NonConvergence as e:
        return {"exists": False, "reason": f"NonConvergence: {e}"}
    return {"exists": True, "h_f_over_hstar": s.h_f / setup.ref.h, "Lambda": s.Lambda}


def _stop_fault(rec: dict) -> str | None:
    """Rules (1) and (2) of `contact_rule` on a run's own stopping state: the reason it fails, or None."""
    g = rec["min_gap_over_hstar"]
    if not math.isfinite(g) or g < 0:
        return f"the minimum film thickness jumped to {g:.3g} h* within one step"
    tail = rec["_series"]["min_gap"][-3:]
    if len(tail) >= 2 and np.any(np.diff(tail) > 0):
        return "the minimum film thickness did not fall steadily before contact"
    return None


def contact_rule(rec: dict, confirm: dict | None) -> tuple[str, str, str]:
    """(numerics, physics, reason) for a run that stopped on contact.

    Physical contact needs all three: (1) the stopping film thickness is finite and >= 0 (it crossed the
    threshold, it did not jump negative within a step); (2) it approached from above: the minimum film
    thickness fell over the last three saved times; (3) the default method at 2n and rtol/100 (a rigid
    wall: rtol/100) closes too, passing (1) and (2), within CONFIRM_TIME_TOL of the same time. Anything
    else is a numerical non-physical state. confirm=None: the run is itself a confirming run; (3) is skipped."""
    fault = _stop_fault(rec)
    if fault:
        return "non_physical", "none", fault
    t1 = rec["t_contact_gap_times"]
    if confirm is None:
        return "success", "contact", f"contact at {t1:.4g} gap times, approached smoothly (confirming run)"
    where = (
        f"the default method at n = {confirm['n']}, rtol = {confirm['rtol']:g}"
        if confirm["n"]
        else f"the default method at rtol = {confirm['rtol']:g}"
    )
    if confirm["status"] != "contact":
        return (
            "non_physical",
            "none",
            f"contact not reproduced by {where}: it ends {confirm['status']} with film thickness "
            f"{confirm['min_gap_over_hstar']:.3g} h* (h_f = {confirm['h_f_over_hstar']:.3g} h*)",
        )
    fault = _stop_fault(confirm)
    if fault:
        return "non_physical", "none", f"the contact of {where} is itself non-physical: {fault}"
    t2 = confirm["t_contact_gap_times"]
    if abs(t1 / t2 - 1.0) > CONFIRM_TIME_TOL:
        return "non_physical", "none", f"contact at {t1:.4g} gap times, but at {t2:.4g} with {where}"
    return "success", "contact", f"physical contact at {t1:.4g} gap times, reproduced by {where} (at {t2:.4g})"


def _check_args(quick, outdir, charts, grid, max_steps):
    if not isinstance(quick, bool):
        raise ValueError(f"quick = {quick!r} is invalid: allowed True or False")
    if not isinstance(charts, bool):
        raise ValueError(f"charts = {charts!r} is invalid: allowed True or False")
    if not isinstance(outdir, (str, os.PathLike)) or (os.path.exists(outdir) and not os.path.isdir(outdir)):
        raise ValueError(f"outdir = {outdir!r} is invalid: allowed a folder path")
    if not (isinstance(max_steps, int) and 10 <= max_steps <= 10**8):
        raise ValueError(f"max_steps = {max_steps!r} is invalid: allowed an integer in [10, 1e8]")
    for key, ok, allowed in (
        ("lambda_stars", lambda v: isinstance(v, (int, float)) and 1e-4 <= v <= 100, "numbers in [1e-4, 100]"),
        ("ns", lambda v: isinstance(v, int) and 8 <= v <= 512, "integers in [8, 512]"),
        ("rtols", lambda v: isinstance(v, float) and 1e-12 <= v <= 1e-2, "floats in [1e-12, 1e-2]"),
        ("methods", lambda v: v in METHODS, f"names in {list(METHODS)}"),
    ):
        vals = grid[key]
        if not isinstance(vals, (list, tuple)) or not vals or not all(ok(v) for v in vals):
            raise ValueError(f"{key} = {vals!r} is invalid: allowed a non-empty list of {allowed}")


def stability_map(
    quick: bool = False,
    outdir: str = "outputs/stability",
    charts: bool = True,
    *,
    lambda_stars=None,
    ns=None,
    rtols=None,
    methods=None,
    max_steps: int = MAX_STEPS,
    progress=None,
) -> dict:
    """Run the map (FULL, or QUICK for CI; lists override either), classify every run, write
    outdir/stability.json, stability.csv and (charts) stability.png; returns the table.
    progress: optional callable receiving one line per run."""
    grid: dict = dict(QUICK if quick else FULL)
    for k, v in (("lambda_stars", lambda_stars), ("ns", ns), ("rtols", rtols), ("methods", methods)):
        if v is not None:
            grid[k] = tuple(v)
    _check_args(quick, outdir, charts, grid, max_steps)
    say = progress or (lambda line: None)
    start = time.perf_counter()
    os.makedirs(outdir, exist_ok=True)

    setups = {}  # built once per (n, Lambda*)

    def setup_for(n, Ls):
        if (n, Ls) not in setups:
            setups[(n, Ls)] = rigid_setup() if Ls == 0 else case_setup(n, Ls)
        return setups[(n, Ls)]

    runs = {}  # (method, Lambda*, n, rtol) -> record

    def run(method, Ls, n, rtol):
        key = (method, Ls, n, rtol)
        if key not in runs:
            r = run_case(setup_for(n, Ls), method, rtol, max_steps)
            r["Lambda_star"] = Ls  # the requested value (the built one differs by round-off)
            runs[key] = r
            say(
                f"{method:9s} Lambda* = {Ls:<6g} n = {n:<4d} rtol = {rtol:<6g} {r['status']:20s} {r['steps']:6d} steps "
                f"{r['wall_s']:7.2f} s (compile {r['compile_s']:.1f} s)"
            )
        return runs[key]

    # loops: method and n outside (one compilation each: tolerances are traced values; where they are compile-time
    # constants, each rtol compiles once too), Lambda* innermost (values only: the same compiled solve)
    grid_keys = []
    for m in grid["methods"]:
        for n in grid["ns"]:
            for rt in grid["rtols"]:
                for Ls in grid["lambda_stars"]:
                    run(m, Ls, n, rt)
                    grid_keys.append((m, Ls, n, rt))
        for rt in grid["rtols"]:  # the rigid-wall control: physical contact
            run(m, 0.0, 0, rt)
            grid_keys.append((m, 0.0, 0, rt))

    verdicts = {Ls: steady_verdict(setup_for(grid["ns"][0], Ls)) for Ls in (*grid["lambda_stars"], 0.0)}

    def classify(r, confirming=False):
        st = r["status"]
        phys = "none"
        if st == "contact":
            c = None
            if not confirming:
                Ls, n, rt = r["Lambda_star"], r["n"], r["rtol"]
                ck = ("default", Ls, 2 * n, max(float(f"{rt / 100:.3g}"), 1e-10))
                c = run(*ck)
                r["confirmed_by"] = list(ck)
            num, phys, reason = contact_rule(r, c)
        else:
            num, reason = NUMERICS.get(st, "internal_error"), Status(st).message
            v = verdicts.get(r["Lambda_star"]) or {}
            if num == "success":
                if r["h_f_over_hstar"] < 0:
                    phys = "indented"
                    reason += f"; settles with h_f = {r['h_f_over_hstar']:.3g} h* < 0 (below the undeformed surface)"
                elif v and not v.get("exists", True):
                    phys = "beyond_steady_solver"
                if v.get("exists"):
                    r["rel_err_direct"] = r["h_f_over_hstar"] / v["h_f_over_hstar"] - 1.0
        r["numerics"], r["physics"], r["reason"] = num, phys, reason
        r["class"] = "contact" if phys == "contact" else num
        r["kind"] = "numerics" if num != "success" else ("physics" if phys != "none" or r["violated"] else "ok")

    for k in grid_keys:
        classify(runs[k])
    grid_set = set(grid_keys)
    extra = [k for k in runs if k not in grid_set]  # confirming runs outside the grid
    for k in extra:
        classify(runs[k], confirming=True)

    def public(r):
        return {k: v for k, v in r.items() if not k.startswith("_")}

    rows = [public(runs[k]) for k in grid_keys if k[1] != 0.0]
    controls = [public(runs[k]) for k in grid_keys if k[1] == 0.0]
    confirmations = [public(runs[k]) for k in extra]
    counts = {
        m: {c: sum(1 for r in rows if r["method"] == m and r["class"] == c) for c in CLASSES} for m in grid["methods"]
    }
    counts = {m: {c: k for c, k in v.items() if k} for m, v in counts.items()}
    cases = []
    for Ls in grid["lambda_stars"]:
        s = setup_for(grid["ns"][0], Ls)
        ref = _reference_row(rows + confirmations, Ls)
        cases.append(
            {
                "Lambda_star": Ls,
                "angle_deg": math.degrees(s.scenario.parameters.incline.alpha),
                "modulus_2G_plus_lambda_Pa": 2 * s.scenario.parameters.layer.shear_modulus
                + s.scenario.parameters.layer.lame_lambda,
                "h_star_m": s.ref.h,
                "h_star_over_radius": s.ref.h / s.scenario.parameters.cylinder.radius,
                "steady_solver": verdicts[Ls],
                "reference_run": None if ref is None else [ref["method"], ref["n"], ref["rtol"]],
                "h_f_over_hstar": None if ref is None else ref["h_f_over_hstar"],
                "min_gap_over_hstar": None if ref is None else ref["min_gap_over_hstar"],
                "physics": None if ref is None else ref["physics"],
                "validity": None if ref is None else ref["validity"],
                "violated": None if ref is None else ref["violated"],
            }
        )
    result = {
        "case": "standard relaxation (h_f(0) = 2 h*, rigid-wall pressure, torque-free); layer modulus sets Lambda*; "
        f"horizon {HORIZON:g} x max(gap time, elastic time); no steady stop; contact at min film {CONTACT_GAP:g} h*; "
        f"max_steps {max_steps}; atol = 1e-3 rtol",
        "machine": f"{os.cpu_count()} CPU cores, {sys.platform}",
        "grid": {k: list(v) for k, v in grid.items()},
        "methods": {k: list(METHODS[k]) for k in grid["methods"]},
        "limits": dict(analysis.LIMITS),
        "rows": rows,
        "controls": controls,
        "confirmations": confirmations,
        "cases": cases,
        "counts": counts,
        "wall_s_total": time.perf_counter() - start,
    }
    if charts:
        _chart(result, os.path.join(outdir, "stability.png"))
    result["wall_s_total"] = time.perf_counter() - start
    _write(result, outdir)
    return result


def _reference_row(rows, Ls):
    """The best-resolved numerically successful run at this Lambda*: the default method first, then the largest
    n, then the smallest rtol; None if no run succeeded."""
    ok = [r for r in rows if r["Lambda_star"] == Ls and r["numerics"] == "success"]
    if not ok:
        return None
    return min(ok, key=lambda r: (r["method"] != "default", -r["n"], r["rtol"]))


CSV_FIELDS = (
    "method",
    "solver",
    "root_finder",
    "Lambda_star",
    "n",
    "rtol",
    "status",
    "numerics",
    "physics",
    "kind",
    "class",
    "steps",
    "rejected",
    "wall_s",
    "compile_s",
    "t_final_gap_times",
    "t_contact_gap_times",
    "horizon_gap_times",
    "h_f_over_hstar",
    "min_gap_over_hstar",
    "rel_err_direct",
    "violated",
    "reason",
)


def _write(result, outdir):
    with open(os.path.join(outdir, "stability.json"), "w") as f:
        json.dump(result, f, indent=1, default=json_default)
    with open(os.path.join(outdir, "stability.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(("set",) + CSV_FIELDS)
        for name in ("rows", "controls", "confirmations"):
            for r in result[name]:
                w.writerow((name,) + tuple(";".join(r[k]) if k == "violated" else r.get(k, "") for k in CSV_FIELDS))


COLOURS = {
    "success": "#2ca02c",
    "contact": "#1f77b4",
    "stiff": "#ff7f0e",
    "step_limit": "#d62728",
    "step_size_underflow": "#9467bd",
    "divergence": "#8c564b",
    "non_finite": "#000000",
    "non_physical": "#e377c2",
    "internal_error": "#7f7f7f",
}
MARKERS = {"none": "o", "indented": "v", "beyond_steady_solver": "s", "contact": "*"}


def _chart(result, path):
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Rectangle

    g = result["grid"]
    lstars, ns, rts, methods = g["lambda_stars"], g["ns"], g["rtols"], g["methods"]
    cols = ["rigid"] + [f"{Ls:g}" for Ls in lstars]
    ncol = 2 if len(methods) > 1 else 1
    nrow = math.ceil(len(methods) / ncol)
    fig = Figure(figsize=(6.2 * ncol, 2.6 * nrow + 3.2), constrained_layout=True)
    gs = fig.add_gridspec(nrow + 1, ncol, height_ratios=[1.0] * nrow + [1.15])
    width = 0.8 / max(len(ns), 1)
    for i, m in enumerate(methods):
        ax = fig.add_subplot(gs[i // ncol, i % ncol])
        solver, rf = result["methods"][m]
        for r in result["rows"] + result["controls"]:
            if r["method"] != m:
                continue
            x = 0 if r["n"] == 0 else 1 + lstars.index(r["Lambda_star"])
            if r["n"]:
                x += (ns.index(r["n"]) - (len(ns) - 1) / 2) * width
            y = rts.index(r["rtol"])
            ax.scatter(
                x,
                y,
                s=110 if r["physics"] == "contact" else 60,
                marker=MARKERS[r["physics"]],
                c=COLOURS[r["class"]],
                edgecolors="k",
                linewidths=0.5,
                zorder=3,
            )
        ax.set_xticks(range(len(cols)), cols)
        ax.set_yticks(range(len(rts)), [f"{rt:g}" for rt in rts])
        ax.set_xlim(-0.6, len(cols) - 0.4)
        ax.set_ylim(-0.6, len(rts) - 0.4)
        ax.axvline(0.5, color="0.6", lw=0.8)
        for j in range(1, len(cols)):
            ax.axvspan(j - 0.45, j + 0.45, color="0.93", zorder=0)
        family = registered_method(solver).kind
        kind = (
            " + StateChord"
            if family == "implicit" and rf == "state"
            else " + diffrax VeryChord"
            if family == "implicit"
            else {"multistep": " (variable-order multistep)"}.get(family, f" ({family})")
        )
        ax.set_title(f"{m}: {solver}{kind}", fontsize=10)
        ax.set_xlabel(
            "Lambda*  (within each grey cell: n = " + ", ".join(str(n) for n in ns) + " left to right)", fontsize=8
        )
        ax.set_ylabel("rtol")
    # physics panel: validity indicators of the best-resolved run per Lambda*
    ax = fig.add_subplot(gs[nrow, :])
    keys = list(result["limits"])
    labels = {
        "gap_over_radius": "h_f / a",
        "deformation_over_thickness": "|delta| / h_e",
        "thickness_over_contact_length": "h_e / l",
        "reynolds": "Re",
        "reynolds_lubrication": "Re (lubrication)",
        "wall_law_error": "wall-law error",
        "contact_over_radius": "b / a",
        "indentation_over_thickness": "-h_f / h_e",
        "film_over_contact_width": "h_min / max(b, l)",
    }
    rows_y = keys + ["steady_solver", "final"]
    for j, case in enumerate(result["cases"]):
        x = 1 + j
        for k, key in enumerate(keys):
            val = (case["validity"] or {}).get(key)
            if val is None:
                continue
            bad = val > result["limits"][key]
            ax.add_patch(Rectangle((x - 0.45, k - 0.45), 0.9, 0.9, color="#f4a3a3" if bad else "#bfe5bf", zorder=1))
            ax.text(x, k, f"{val:.2g}", ha="center", va="center", fontsize=7.5, zorder=2)
        v = case["steady_solver"]
        ax.add_patch(
            Rectangle((x - 0.45, len(keys) - 0.45), 0.9, 0.9, color="#bfe5bf" if v["exists"] else "#f4d8a3", zorder=1)
        )
        ax.text(
            x,
            len(keys),
            f"h_f = {v['h_f_over_hstar']:.3g} h*" if v["exists"] else "NoSteadyState",
            ha="center",
            va="center",
            fontsize=7,
            zorder=2,
        )
        if case["h_f_over_hstar"] is not None:
            txt = f"h_f = {case['h_f_over_hstar']:.3g} h*\nmin film {case['min_gap_over_hstar']:.2g} h*"
            colour = {
                "none": "#bfe5bf",
                "indented": "#f4d8a3",
                "contact": "#a3c4f4",
                "beyond_steady_solver": "#f4d8a3",
            }[case["physics"]]
            ax.add_patch(Rectangle((x - 0.45, len(keys) + 1 - 0.45), 0.9, 0.9, color=colour, zorder=1))
            ax.text(x, len(keys) + 1, txt, ha="center", va="center", fontsize=6.5, zorder=2)
    ax.set_xlim(0.4, len(cols) - 0.4)
    ax.set_ylim(len(rows_y) - 0.5, -0.5)
    ax.set_xticks(
        range(1, len(cols)),
        [
            c + ("" if case["angle_deg"] == 10.0 else f"\n(incline {case['angle_deg']:.2g} deg)")
            for c, case in zip(cols[1:], result["cases"])
        ],
        fontsize=9,
    )
    ax.set_yticks(
        range(len(rows_y)),
        [f"{labels[k]} (limit {result['limits'][k]:g})" for k in keys] + ["transient.steady", "DAE end state"],
        fontsize=8,
    )
    ax.set_xlabel("Lambda*")
    ax.set_title(
        "where the physics fails (best-resolved successful run per Lambda*; red: validity limit exceeded, "
        "orange: beyond the steady solver / closed forms)",
        fontsize=9,
    )
    ax.tick_params(length=0)
    for s in ax.spines.values():
        s.set_visible(False)
    used = result["rows"] + result["controls"]
    handles = [
        Line2D([], [], ls="", marker="o", mfc=COLOURS[c], mec="k", ms=8, label=c.replace("_", " "))
        for c in CLASSES
        if c != "contact" and any(r["class"] == c for r in used)
    ]
    shapes = (
        ("indented", "w", "success, settles with h_f < 0 (indented)"),
        ("beyond_steady_solver", "w", "success, beyond the steady solver"),
        ("contact", COLOURS["contact"], "physical contact (reproduced at 2n, rtol/100)"),
    )
    handles += [
        Line2D([], [], ls="", marker=MARKERS[p], mfc=fc, mec="k", ms=11 if p == "contact" else 8, label=lab)
        for p, fc, lab in shapes
        if any(r["physics"] == p for r in used)
    ]
    fig.legend(handles=handles, loc="outside lower center", ncol=min(len(handles), 4), fontsize=8.5, frameon=False)
    fig.suptitle(
        "Where methods fail: the standard relaxation case from 2 h* ('rigid': rigid-wall control, "
        "where contact is physical)",
        fontsize=11,
    )
    fig.savefig(path, dpi=110)


def summary_lines(result: dict) -> list[str]:
    """Readable summary: counts per class per method, notable failures, wall time."""
    out = [result["case"]]
    for m, c in result["counts"].items():
        out.append(f"  {m:9s} " + ", ".join(f"{k} {v}" for k, v in c.items()))
    for r in result["controls"]:
        out.append(f"  control (rigid wall) {r['method']:9s} rtol {r['rtol']:g}: {r['class']} ({r['reason']})")
    for case in result["cases"]:
        v = case["steady_solver"]
        out.append(
            f"  Lambda* = {case['Lambda_star']:<6g} steady solver: "
            + (f"h_f = {v['h_f_over_hstar']:.4g} h*" if v["exists"] else "no steady state (NoSteadyState)")
            + (
                f"; DAE h_f = {case['h_f_over_hstar']:.4g} h*, physics {case['physics']}"
                if case["h_f_over_hstar"] is not None
                else ""
            )
            + (f"; outside validity: {', '.join(case['violated'])}" if case["violated"] else "")
        )
    bad = [r for r in result["rows"] if r["class"] not in ("success", "contact")]
    if bad:
        out.append("  failures:")
        for r in bad:
            out.append(
                f"    {r['method']:9s} Lambda* = {r['Lambda_star']:<6g} n = {r['n']:<4d} rtol = {r['rtol']:<6g} {r['class']}: {r['reason']}"
            )
    out.append(f"  total wall time {result['wall_s_total']:.1f} s")
    return out
