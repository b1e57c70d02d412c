"""A sweep table's chart: each steady output against each axis, with the closed forms beside the computed values."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure  # no pyplot: no global backend

from .. import defaults

OUTPUTS = (("u_c", "speed u_c [m/s]"), ("h_f", "gap h_f [m]"), ("omega", "spin Omega [rad/s]"))


def plot_sweep(result, path: str) -> dict:
    """One row per axis, one column per steady output; failed points are left out and counted in the title."""
    axes_names = [k for k, v in result.axes.items() if all(isinstance(x, (int, float)) for x in v)]
    ok = np.array([s in ("steady", "t_end", "contact") for s in result.columns["status"]])
    fig = Figure(figsize=(12, 3.6 * max(len(axes_names), 1)), constrained_layout=True)
    grid = fig.subplots(max(len(axes_names), 1), len(OUTPUTS), squeeze=False)
    for i, key in enumerate(axes_names):
        x = np.asarray(result.columns[key], float)
        order = np.argsort(x)
        for j, (q, label) in enumerate(OUTPUTS):
            ax = grid[i, j]
            y = np.asarray(result.columns[q], float)
            sel = order[ok[order]]
            ax.plot(x[sel], y[sel], "o-", label="computed")
            closed = result.columns.get(f"{q}_closed")
            if closed is not None and np.isfinite(closed).any():
                ax.plot(x[sel], np.asarray(closed, float)[sel], "k--", label="closed form (leading order)")
            ax.set_xlabel(key)
            ax.set_ylabel(label)
            if np.all(x[sel] > 0) and x[sel].max() / max(x[sel].min(), defaults.FLOOR) > 20:
                ax.set_xscale("log")
            if np.all(y[sel] > 0) and y[sel].max() / max(y[sel].min(), defaults.FLOOR) > 20:
                ax.set_yscale("log")
        grid[i, 0].legend(fontsize=8)
    failed = int((~ok).sum())
    fig.suptitle(f"{result.path}: {len(ok)} points" + (f", {failed} failed (not shown)" if failed else ""))
    fig.savefig(path, dpi=110)
    return {"axes": axes_names, "failed": failed}


__all__ = ["plot_sweep"]
