"""The laboratory map: the steady state of a grid of laboratory coatings, by the direct solve and, where it fails,
by relaxation then Newton from the relaxed film (what `transient steady` does), with each point's law, method,
outcome and time.

The coatings are PDMS films and hydrogels under steel cylinders in oils (issue 26's ranges): Poisson ratio, layer
thickness, Young's modulus, radius and viscosity over a product grid, the rest fixed (`FIXED`).
"""

from __future__ import annotations

import csv
import itertools
import math
import os
import time

import numpy as np

from ..errors import NonConvergence, NoSteadyState
from ..io.output import write_json
from ..physics.params import Parameters

FIXED = {"cylinder_density": 7800.0, "liquid_density": 970.0, "angle_deg": 5.0, "gravity": 9.81}
"""A steel cylinder in a silicone oil on a 5 degree incline."""

AXES = {
    "poisson_ratio": (0.3, 0.45, 0.49, 0.5),
    "layer_thickness": (1e-5, 1e-4, 1e-3, 3e-3),
    "youngs_modulus": (1e4, 1e5, 1e6, 1e7),
    "radius": (1e-3, 2e-2),
    "viscosity": (0.01, 10.0),
}
"""The full map (256 points): SI values."""

QUICK = {
    "poisson_ratio": (0.5,),
    "layer_thickness": (3e-5,),
    "youngs_modulus": (1e6, 1e7),
    "radius": (1e-2,),
    "viscosity": (1.0,),
}
"""A CI-sized map: two thin PDMS films that the direct solve takes."""

FIELDS = (
    "index",
    *AXES,
    "wall_law",
    "method",
    "status",
    "u_c",
    "h_f",
    "h_min",
    "omega",
    "newton_agreement",
    "wall_s",
    "error",
)
"""The CSV's columns. `method`: newton_contact or newton_gap (the direct solve), relaxation_newton (relaxed, then
Newton from the relaxed film: the values are that root's) or relaxation (the relaxed state's values: Newton from it
failed, `error` says why); `newton_agreement`: the largest relative difference in u_c, h_f and Omega between the
relaxed state and the root found from it."""


def points(axes: dict) -> list[dict]:
    """The product grid of `axes` (name -> values), one dict of flat parameters per point."""
    names = list(axes)
    return [dict(zip(names, values)) for values in itertools.product(*(axes[n] for n in names))]


def solve_point(flat: dict) -> dict:
    """One coating's steady state: the direct solve, else the relaxation of its default transient (no file). The
    row says which method gave it, its status (`steady`, or why it failed) and its wall time."""
    from ..models.steady import steady_state

    p = Parameters.from_flat(**FIXED, **flat, wall_law="auto")
    row = {**flat, "wall_law": p.wall_law, "error": ""}
    t0 = time.perf_counter()
    try:
        s = steady_state(p)
        row.update(method=f"newton_{s.method}", status="steady", **_values(s))
    except (NonConvergence, NoSteadyState) as e:
        row["error"] = f"{type(e).__name__}: {e}"
        row.update(_relaxed(flat, row["error"]))
    row["wall_s"] = time.perf_counter() - t0
    return row


def _relaxed(flat: dict, error: str) -> dict:
    """The point relaxed, then Newton from the relaxed film (`FIELDS` says what the row holds); `error` is why the
    direct solve failed, kept in the row's."""
    from ..io.scenario import Scenario
    from ..simulation import relax
    from ..simulation.relaxation import newton_checked

    table = {
        "cylinder": {"radius_m": flat["radius"], "density_kg_m3": FIXED["cylinder_density"]},
        "liquid": {"density_kg_m3": FIXED["liquid_density"], "viscosity_Pa_s": flat["viscosity"]},
        "layer": {
            "model": "auto",
            "thickness_m": flat["layer_thickness"],
            "youngs_modulus_Pa": flat["youngs_modulus"],
            "poisson_ratio": flat["poisson_ratio"],
        },
        "incline": {"angle_deg": FIXED["angle_deg"]},
    }
    try:
        r = relax(Scenario.from_dict(table, path="laboratory point"))
    except Exception as e:  # noqa: BLE001 - a point that fails is a result of the map
        return {"method": "relaxation", "status": "failed", "error": f"{type(e).__name__}: {e}"}
    row = {"method": "relaxation", "status": str(r.status), **_values(r.steady)}
    if r.status != "steady":
        return row
    root, d, why = newton_checked(r)
    if root is None:
        return {**row, "error": f"{error}; Newton from the relaxed state: {why}"} if why else row
    return {
        **row,
        "method": "relaxation_newton",
        **_values(root),
        "newton_agreement": float(max(abs(d[k]) for k in KEYS)),
    }


KEYS = ("u_c", "h_f", "omega")
"""What `newton_agreement` compares."""


def _values(s) -> dict:
    return {k: float(getattr(s, k)) for k in ("u_c", "h_f", "h_min", "omega")}


def laboratory_map(
    quick: bool = False, outdir: str = "outputs/laboratory", progress=None, retry: dict | None = None
) -> dict:
    """Solve every point of the map (`QUICK` or `AXES`); write laboratory.json, laboratory.csv and laboratory.md
    under outdir. `retry`: an earlier map's result (laboratory.json) whose points with a direct steady state (`_direct`)
    are kept and the others, and those it lacks (an interrupted map), solved (`retried` counts them). Returns {"axes",
    "rows", "solved", "by_method", "by_law", "wall_s"}: `solved` the fraction with a steady state (by either method)."""
    axes = QUICK if quick else AXES
    if retry is not None:
        axes = {k: tuple(v) for k, v in retry["axes"].items()}
    kept = {r["index"]: r for r in (retry or {}).get("rows", []) if _direct(r)}
    grid = points(axes)
    rows: list[dict] = []
    for i, flat in enumerate(grid):
        if i in kept:
            rows.append(kept[i])
            continue
        row = {"index": i, **solve_point(flat)}
        rows.append(row)
        _write(_summary(axes, rows, len(grid), kept, retry), outdir)  # an interrupted map keeps its points
        if progress:
            progress(
                f"[{i + 1}/{len(grid)}] nu = {flat['poisson_ratio']:g}, h_e = {flat['layer_thickness']:g} m, "
                f"E = {flat['youngs_modulus']:g} Pa, a = {flat['radius']:g} m, mu = {flat['viscosity']:g} Pa s: "
                f"{row['wall_law']}, {row['method']}, {row['status']} ({row['wall_s']:.1f} s)"
            )
    summary = _summary(axes, rows, len(grid), kept, retry)
    _write(summary, outdir)
    return summary


def _direct(row: dict) -> bool:
    """Whether a row holds a direct steady state (a root: the direct solve's, or Newton's from the relaxed film), what
    `--retry` keeps; a relaxed state without one is solved again."""
    return row["status"] == "steady" and row["method"] != "relaxation"


def _summary(axes: dict, rows: list[dict], n: int, kept: dict, retry) -> dict:
    """The map's record so far: `complete` once every one of the `n` points has a row (a partial map, written
    after each point, is resumed by `--retry`: its missing and unsolved points are solved)."""
    return {
        "axes": {k: list(v) for k, v in axes.items()},
        "fixed": FIXED,
        "complete": len(rows) == n,
        "rows": rows,
        "solved": sum(r["status"] == "steady" for r in rows) / max(len(rows), 1),
        "by_method": _count(rows, "method"),
        "by_law": _count(rows, "wall_law"),
        "wall_s": {m: _median([r["wall_s"] for r in rows if r["method"] == m]) for m in _count(rows, "method")},
        "retried": len(rows) - len(kept) if retry is not None else 0,
    }


def _write(summary: dict, outdir: str) -> None:
    os.makedirs(outdir, exist_ok=True)
    write_json(os.path.join(outdir, "laboratory.json"), summary, indent=1)
    with open(os.path.join(outdir, "laboratory.md"), "w") as f:
        f.write(table(summary))
    with open(os.path.join(outdir, "laboratory.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        for r in summary["rows"]:
            w.writerow({k: r.get(k, "") for k in FIELDS})


def _count(rows, key) -> dict:
    out: dict = {}
    for r in rows:
        out[r[key]] = out.get(r[key], 0) + 1
    return out


def _median(values) -> float:
    return float(np.median(values)) if len(values) else math.nan


README_BEGIN = "<!-- laboratory table: written by `transient laboratory --readme README.md` from laboratory.json -->"
README_END = "<!-- end of the laboratory table -->"


def table(r: dict, unsolved: bool = True) -> str:
    """The laboratory map as markdown: per Poisson ratio and thickness, the points with a steady state and by which
    method; the median time per point by method; each unsolved point with its outcome (`unsolved`; the README's
    table counts them only)."""
    rows = r["rows"]
    nus, thicknesses = r["axes"]["poisson_ratio"], r["axes"]["layer_thickness"]
    n = math.prod(len(v) for v in r["axes"].values())
    lines = [
        ("" if len(rows) == n else f"Incomplete map ({len(rows)} of {n} points; `--retry` resumes it): ")
        + f"{len(rows)} coatings; {sum(x['status'] == 'steady' for x in rows)} with a steady state "
        f"({r['solved']:.0%}). Cells: solved/points (direct solves + relaxations) over modulus, radius and "
        "viscosity.",
        "",
        "| Poisson ratio | " + " | ".join(f"h_e = {h * 1e6:g} um" for h in thicknesses) + " |",
        "|---|" + "---|" * len(thicknesses),
    ]
    for nu in nus:
        cells = []
        for h in thicknesses:
            sel = [x for x in rows if x["poisson_ratio"] == nu and x["layer_thickness"] == h]
            ok = [x for x in sel if x["status"] == "steady"]
            direct = sum(x["method"].startswith("newton") for x in ok)
            cells.append(f"{len(ok)}/{len(sel)} ({direct} + {len(ok) - direct})")
        lines.append(f"| {nu:g} | " + " | ".join(cells) + " |")
    lines += ["", "Median time per point: " + ", ".join(f"{m} {t:.2g} s" for m, t in r["wall_s"].items()) + "."]
    left = [x for x in rows if x["status"] != "steady"]
    if left and unsolved:
        lines += ["", "Unsolved:", ""]
        lines += [
            f"- nu = {x['poisson_ratio']:g}, h_e = {x['layer_thickness'] * 1e3:g} mm, E = {x['youngs_modulus']:g} Pa, "
            f"a = {x['radius'] * 1e3:g} mm, mu = {x['viscosity']:g} Pa s: {x['method']} {x['status']}"
            for x in left
        ]
    elif left:
        lines[-1] += f" Unsolved: {len(left)} (listed in laboratory.md)."
    return "\n".join(lines) + "\n"


def summary_lines(r: dict) -> list[str]:
    """The map's outcome in a few lines: the fraction solved, by method and law, and the median time per solve."""
    n = len(r["rows"])
    lines = [f"laboratory map: {n} coatings, {r['solved']:.0%} with a steady state"]
    lines.append("  by method: " + ", ".join(f"{m} {c}" for m, c in r["by_method"].items()))
    lines.append("  by wall law: " + ", ".join(f"{m} {c}" for m, c in r["by_law"].items()))
    lines.append("  median time per point: " + ", ".join(f"{m} {t:.1f} s" for m, t in r["wall_s"].items()))
    failed = [row for row in r["rows"] if row["status"] != "steady"]
    for row in failed:
        lines.append(f"  unsolved #{row['index']}: {row['status']}: {row['error'][:160]}")
    return lines


__all__ = ["AXES", "FIXED", "QUICK", "laboratory_map", "points", "solve_point", "summary_lines", "table"]
