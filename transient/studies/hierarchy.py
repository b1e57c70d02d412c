"""The models' error and cost against Lambda*: rigid, reduced and full on one relaxation (docs/reduced_model.md
section 7), and its chart."""

from __future__ import annotations

import os
import tempfile

import numpy as np
from matplotlib.figure import Figure  # no pyplot: no global backend

from ..io.scenario import load

MODELS_FIGURE = "models_error_cost.png"
LAMBDA_STARS = (0.005, 0.01, 0.02, 0.04, 0.08, 0.16, 0.3)

_SCENARIO = """extends = "{base}"
[layer]
model = "winkler"
thickness_m = {thickness!r}
[initial]
gap_over_steady = 2.0
[solver]
model = "{model}"
[stop]
t_end_gap_times = 10.0
[output]
samples = 60
path = "{out}"
"""


def _scenario(folder: str, lam: float, model: str):
    """small_compliance.toml with the thickness that gives Lambda* = lam (Lambda* ~ kappa^(1/5) ~ h_e^(1/5))."""
    from ..physics import closed_forms as cf

    base = os.path.join(os.path.dirname(__file__), "..", "..", "scenarios", "small_compliance.toml")
    base = os.path.abspath(base)
    p = load(base).parameters
    thickness = p.layer.thickness * (lam / cf.buoyancy_closed_form(p).Lambda_star) ** 5
    path = os.path.join(folder, f"{model}_{lam:g}.toml")
    with open(path, "w") as f:
        f.write(_SCENARIO.format(base=base, thickness=thickness, model=model, out=path[:-5] + ".h5"))
    return load(path)


def error_and_cost(lambda_stars=LAMBDA_STARS) -> dict:
    """For each Lambda*: each model's largest relative error against the full model over the run (h_f, u_c; Omega
    after 20 elastic times; the rigid one over the time before it reaches contact), its steps and integration time."""
    from ..simulation import run

    rows = []
    with tempfile.TemporaryDirectory() as folder:
        for lam in lambda_stars:
            results = {m: run(_scenario(folder, lam, m)) for m in ("full", "reduced", "rigid")}
            full = results["full"]
            f, ref = full.series, full.setup.ref
            row = {"Lambda_star": lam}
            for m, r in results.items():
                g = r.series
                k = min(len(g["t"]), len(f["t"]))
                after = f["t"][:k] > 20 * ref.Lambda * ref.t
                err = {q: float(np.max(np.abs(g[q][:k] / f[q][:k] - 1))) for q in ("h_f", "u_c")}
                om = np.abs(g["omega"][:k][after] / f["omega"][:k][after] - 1)
                err["omega"] = float(np.max(om)) if om.size else float("nan")
                row[m] = {
                    "errors": err,
                    "steps": r.solver["steps"],
                    "run_s": r.solver["run_s"],
                    "status": str(r.status),
                }
            rows.append(row)
    return {"rows": rows}


def figure_models(path: str, data: dict | None = None) -> dict:
    """Left: the reduced and rigid models' errors against the full one with the choice's estimate 1.5 Lambda*^2;
    right: steps and integration time of each model."""
    from ..models.choice import REDUCED_ERROR_COEFFICIENT

    data = data or error_and_cost()
    rows = data["rows"]
    lam = np.array([r["Lambda_star"] for r in rows])
    fig = Figure(figsize=(11, 4.2), constrained_layout=True)
    a1, a2 = fig.subplots(1, 2)
    for q, mark in (("h_f", "o"), ("u_c", "s"), ("omega", "^")):
        a1.loglog(lam, [r["reduced"]["errors"][q] for r in rows], mark + "-", label=f"reduced: {q}")
    a1.loglog(lam, [max(r["rigid"]["errors"].values()) for r in rows], "kx--", label="rigid: largest")
    a1.loglog(lam, REDUCED_ERROR_COEFFICIENT * lam**2, "k:", label=f"estimate {REDUCED_ERROR_COEFFICIENT:g} Lambda*^2")
    a1.axhline(1e-3, color="0.6", lw=0.8)
    a1.text(lam[0], 1.15e-3, "default solver.accuracy", color="0.4", fontsize=8)
    a1.set_xlabel("Lambda*")
    a1.set_ylabel("largest relative error against the full model")
    a1.set_title("relaxation from 2 h*, 10 gap times")
    a1.legend(fontsize=8)
    for m, c in (("full", "C0"), ("reduced", "C1"), ("rigid", "C2")):
        a2.loglog(lam, [r[m]["steps"] for r in rows], "o-", color=c, label=f"{m}: steps")
        a2.loglog(lam, [1e3 * r[m]["run_s"] for r in rows], "s--", color=c, label=f"{m}: integration [ms]")
    a2.set_xlabel("Lambda*")
    a2.set_title("cost (rigid: until contact)")
    a2.legend(fontsize=8)
    fig.savefig(path, dpi=120)
    return data


__all__ = ["LAMBDA_STARS", "MODELS_FIGURE", "error_and_cost", "figure_models"]
