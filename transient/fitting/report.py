"""A fit's report: the text `transient fit` prints, and its figure (data against the fitted model with the
residuals; the 95 % confidence region of the first two free keys)."""

from __future__ import annotations

import math

import numpy as np

from .data import MEASURED
from .fit import FitResult

UNITS = {"u_c_m_s": "m/s", "omega_rad_s": "rad/s", "h_f_m": "m", "h_min_m": "m"}


def lines(r: FitResult) -> list[str]:
    """The report as lines: estimates with standard errors and 95 % intervals, the correlation, the fit's quality,
    the identifiability verdict, the starts."""
    out = [
        f"fit of {len(r.free)} free key(s) to {int(np.isfinite(r.residuals).sum())} measurements "
        f"({r.data.values.shape[0]} rows of {r.data.path}; wall law {', '.join(sorted(set(r.laws)))})"
    ]
    width = max(len(f.key) for f in r.free)
    for f in r.free:
        lo, hi = r.interval[f.key]
        out.append(
            f"  {f.key:<{width}} = {r.estimate[f.key]:.6g} +- {r.std_error[f.key]:.3g}   "
            f"95 % interval [{lo:.6g}, {hi:.6g}]{' (fitted in log)' if f.log else ''}"
        )
    if len(r.free) > 1:
        out.append("  correlation:")
        for j, f in enumerate(r.free):
            out.append(f"    {f.key:<{width}} " + " ".join(f"{c:+.3f}" for c in r.correlation[j]))
    weights = "sigma columns" if r.weighting == "sigma" else "equal relative errors, size from the residuals"
    chi = 2 * r.cost
    out.append(
        f"  residuals: sum of squares {chi:.4g} over {r.dof} degrees of freedom ({weights}); "
        f"residual scale {math.sqrt(r.scale) if math.isfinite(r.scale) else math.nan:.3g}"
        + (f"; chi-square P(>=) = {r.p_value:.2g}" if math.isfinite(r.p_value) else "")
    )
    if r.data.times is None:  # series: every evaluation is already a run from the start
        out.append(
            f"  the optimum re-solved from scratch changes the predictions by {r.resolved_change:.2g} (relative)"
        )
    for w in r.warnings:
        out.append(f"  warning: {w}")
    for u in r.undetermined:
        out.append(
            f"  NOT IDENTIFIABLE: {u['in_words']} (singular value {u['relative_singular_value']:.1e} of the largest)"
        )
    for k, s in enumerate(r.starts):
        values = ", ".join(f"{key} = {v:.4g}" for key, v in s.values.items())
        out.append(f"  start {k + 1}: {values}: cost {s.cost:.6g}, {s.steps} steps, {s.outcome}")
    return out


def figure(r: FitResult, path: str) -> str:
    """Write the fit's figure to `path` (PNG): per measured column, data (with sigma bars) and model against the
    first varied key (series: against time, one line per experiment), the weighted residuals beneath; and the 95 %
    confidence ellipse of the first two free keys (linearised, in their fitting coordinates) where there are two."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    d = r.data
    cols = list(d.columns)
    region = len(r.free) >= 2 and np.all(np.isfinite(r.covariance[:2, :2]))
    ncol = len(cols) + (1 if region else 0)
    fig, axes = plt.subplots(2, ncol, figsize=(4.2 * ncol, 6.0), squeeze=False, gridspec_kw={"height_ratios": [3, 1]})
    if d.times is not None:  # series: each experiment's samples against time, its model joined
        x, xlabel, lines_of = d.times, "time [s]", d.experiments()
    else:
        x = d.settings[:, 0] if d.keys else np.arange(d.values.shape[0])
        xlabel, lines_of = (d.keys[0] if d.keys else "row"), [np.argsort(x)]
    for j, c in enumerate(cols):
        ax, ax_r = axes[0, j], axes[1, j]
        m = np.isfinite(d.values[:, j])
        err = d.sigma[m, j] if d.sigma is not None else None
        ax.errorbar(x[m], d.values[m, j], yerr=err, fmt="o", ms=4, color="k", label="data")
        for k, rows in enumerate(lines_of):
            label = "fitted model (at the rows)" if k == 0 else None
            ax.plot(x[rows], r.predictions[rows, j], "s-", ms=3, color="C0", label=label)
        ax.set_ylabel(f"{MEASURED[c]} [{UNITS[c]}]")
        ax.legend(fontsize=8)
        ax_r.axhline(0.0, color="0.6", lw=0.8)
        ax_r.plot(x[m], r.residuals[m, j], "o", ms=4, color="C3")
        ax_r.set_xlabel(xlabel)
        ax_r.set_ylabel("residual" + (" / sigma" if r.weighting == "sigma" else " (relative)"))
    if region:
        ax = axes[0, -1]
        f0, f1 = r.free[0], r.free[1]
        phi = np.array([f0.phi(r.estimate[f0.key]), f1.phi(r.estimate[f1.key])])
        s = np.array([f0.slope(phi[0]), f1.slope(phi[1])])
        C = r.covariance[:2, :2] / np.outer(s, s)
        w, V = np.linalg.eigh(C)
        t = np.linspace(0, 2 * math.pi, 200)
        k = math.sqrt(5.991464547107979)  # chi-square, 2 degrees of freedom, 95 %
        ring = phi[:, None] + V @ (k * np.sqrt(np.maximum(w, 0))[:, None] * np.array([np.cos(t), np.sin(t)]))
        xs = [f0.theta(a) for a in ring[0]]
        ys = [f1.theta(b) for b in ring[1]]
        ax.plot(xs, ys, color="C0")
        ax.plot([r.estimate[f0.key]], [r.estimate[f1.key]], "+", color="C0", ms=10)
        ax.set_xlabel(f0.key)
        ax.set_ylabel(f1.key)
        ax.set_title("95 % confidence region", fontsize=9)
        axes[1, -1].axis("off")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


__all__ = ["figure", "lines"]
