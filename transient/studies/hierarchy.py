"""The models' error and cost against Lambda*: rigid, reduced and full on one relaxation (docs/reduced_model.md
section 7), and its chart."""

from __future__ import annotations

import os
import tempfile
from typing import Any

import numpy as np
from matplotlib.figure import Figure  # no pyplot: no global backend

from ..io.scenario import load

MODELS_FIGURE = "models_error_cost.png"
LAMBDA_STARS = (0.005, 0.01, 0.02, 0.04, 0.08, 0.16, 0.3)
REFERENCE_TOLERANCES = (1e-10, 1e-13)
"""(rtol, atol) of the full-model run the errors are measured against."""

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
    """For each Lambda*: each model's largest relative error against the full model at REFERENCE_TOLERANCES over
    the run (h_f, u_c; Omega after 20 elastic times; the rigid one over the time before it reaches contact), and its
    steps and integration time at the scenario's tolerances (warm: each model's programs loaded by a first,
    unrecorded run)."""
    from ..simulation import run

    rows = []
    with tempfile.TemporaryDirectory() as folder:
        for m in ("full", "reduced", "rigid"):  # unrecorded: the first run of each loads its programs
            run(_scenario(folder, lambda_stars[0], m))
        for lam in lambda_stars:
            results = {m: run(_scenario(folder, lam, m)) for m in ("full", "reduced", "rigid")}
            # the errors' reference: the full model at REFERENCE_TOLERANCES, whose own spin error at the
            # defaults (~rtol/Lambda*^2, a difference of two velocities) exceeds the reduced one's at small Lambda*
            tight = dict(zip(("solver.rtol", "solver.atol"), REFERENCE_TOLERANCES))
            full = run(_scenario(folder, lam, "full").replace({**tight, "output.path": f"{folder}/reference.h5"}))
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
                    "steps": r.solver.steps,
                    "run_s": r.solver.run_s,
                    "status": str(r.status),
                }
            rows.append(row)
    return {"rows": rows}


def figure_models(path: str, data: dict | None = None) -> dict:
    """Left: the reduced and rigid models' errors against the full one with the choice's estimate 1.5 Lambda*^2,
    and the full model's own spin error at its default tolerances; right: steps and integration time of each model."""
    from ..models.choice import REDUCED_ERROR_COEFFICIENT

    data = data or error_and_cost()
    rows = data["rows"]
    lam = np.array([r["Lambda_star"] for r in rows])
    fig = Figure(figsize=(11, 4.2), constrained_layout=True)
    a1, a2 = fig.subplots(1, 2)
    for q, mark in (("h_f", "o"), ("u_c", "s"), ("omega", "^")):
        a1.loglog(lam, [r["reduced"]["errors"][q] for r in rows], mark + "-", label=f"reduced: {q}")
    a1.loglog(lam, [max(r["rigid"]["errors"].values()) for r in rows], "kx--", label="rigid: largest")
    a1.loglog(lam, [r["full"]["errors"]["omega"] for r in rows], "^--", color="0.5", label="full, default rtol: omega")
    a1.loglog(lam, REDUCED_ERROR_COEFFICIENT * lam**2, "k:", label=f"estimate {REDUCED_ERROR_COEFFICIENT:g} Lambda*^2")
    a1.axhline(1e-3, color="0.6", lw=0.8)
    a1.text(lam[0], 1.15e-3, "default solver.accuracy", color="0.4", fontsize=8)
    a1.set_xlabel("Lambda*")
    a1.set_ylabel("largest relative error against the full model, rtol 1e-10")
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


TRUNCATION_FIGURE = "naive_truncation.png"


def truncation(lam: float = 0.02, elastic_times: float = 50.0) -> dict:
    """The full, reduced and naively truncated models from 2 h* at Lambda* = lam, over `elastic_times` elastic times
    and the full run: the naive truncation started on the reduced model's state (docs/oscillations.md)."""
    import diffrax
    import jax.numpy as jnp

    from ..models import reduced
    from ..simulation import run

    with tempfile.TemporaryDirectory() as folder:
        full, red = (run(_scenario(folder, lam, m)) for m in ("full", "reduced"))
    system: Any = red.setup.system  # the reduced model's ReducedSystem
    ref = red.setup.ref
    eps = float(system.eps)
    eta0 = float(red.setup.plan.eta0)
    V0, deta0, _ = (float(x) for x in system.unknowns(0.0, eta0))
    term = diffrax.ODETerm(lambda tau, z, args: reduced.naive_rates(system, tau, z))
    taus = jnp.linspace(0.0, elastic_times * eps, 400)
    sol = diffrax.diffeqsolve(
        term,
        diffrax.Tsit5(),
        0.0,
        float(taus[-1]),
        eps / 100,
        jnp.array([eta0, deta0, V0]),
        saveat=diffrax.SaveAt(ts=taus),
        stepsize_controller=diffrax.PIDController(rtol=1e-9, atol=1e-12),
        max_steps=10**6,
    )
    z = np.asarray(sol.ys)
    return {
        "Lambda_star": lam,
        "eps": eps,
        "naive": {"tau": np.asarray(taus) / eps, "h_f": z[:, 0], "u_c": z[:, 2]},  # its V: u_c to O(eps^2)
        "full": {
            "tau": full.series["t"] / ref.t / eps,
            "h_f": full.series["h_f"] / ref.h,
            "u_c": full.series["u_c"] / ref.u,
        },
        "reduced": {
            "tau": red.series["t"] / ref.t / eps,
            "h_f": red.series["h_f"] / ref.h,
            "u_c": red.series["u_c"] / ref.u,
        },
    }


def figure_truncation(path: str, data: dict | None = None) -> dict:
    """h_f and u_c against time in elastic times: the naive truncation leaves the motion within a few elastic times."""
    data = data or truncation()
    fig = Figure(figsize=(11, 4.0), constrained_layout=True)
    axes = fig.subplots(1, 2)
    for ax, q, label in ((axes[0], "h_f", "h_f / h*"), (axes[1], "u_c", "u_c / u*")):
        for m, style in (("full", "k-"), ("reduced", "C1--"), ("naive", "C3-")):
            d = data[m]
            keep = (d["tau"] > 0) & (d["tau"] <= data["naive"]["tau"][-1])
            ax.semilogx(d["tau"][keep], d[q][keep], style, label={"naive": "naive truncation"}.get(m, m))
        ax.set_xlabel("t / elastic time")
        ax.set_ylabel(label)
        ax.axhline(0.0, color="0.7", lw=0.6)
    axes[0].legend(fontsize=8)
    fig.suptitle(
        f"Lambda* = {data['Lambda_star']:g}, start at 2 h*: the naive truncation's growing modes (rate 8/(15 eps))"
    )
    fig.savefig(path, dpi=120)
    return data


def write(outdir: str) -> list[str]:
    """Both figures under outdir, with the error-and-cost data (models_error_cost.json); their paths."""
    import json
    import os

    os.makedirs(outdir, exist_ok=True)
    paths = [os.path.join(outdir, MODELS_FIGURE), os.path.join(outdir, TRUNCATION_FIGURE)]
    with open(os.path.join(outdir, "models_error_cost.json"), "w") as f:
        json.dump(figure_models(paths[0]), f, indent=1)
    figure_truncation(paths[1])
    return paths


__all__ = [
    "LAMBDA_STARS",
    "MODELS_FIGURE",
    "TRUNCATION_FIGURE",
    "error_and_cost",
    "figure_models",
    "figure_truncation",
    "truncation",
    "write",
]
