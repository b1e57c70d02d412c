"""The laboratory map: the steady state of a grid of laboratory coatings, by the direct solve and, where it fails,
by relaxation (what `transient steady` does), with each point's law, method, outcome and time.

The coatings are PDMS films and hydrogels under steel cylinders in oils (issue 26's ranges): Poisson ratio, layer
thickness, Young's modulus, radius and viscosity over a product grid, the rest fixed (`FIXED`).
"""

from __future__ import annotations

import csv
import itertools
import json
import math
import os
import time

import numpy as np

from ..errors import NonConvergence, NoSteadyState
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

FIELDS = ("index", *AXES, "wall_law", "method", "status", "u_c", "h_f", "h_min", "omega", "wall_s", "error")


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
        row.update(method=f"newton_{s.method}", status="steady", u_c=s.u_c, h_f=s.h_f, h_min=s.h_min, omega=s.omega)
    except (NonConvergence, NoSteadyState) as e:
        row["error"] = f"{type(e).__name__}: {e}"
        row.update(_relaxed(flat))
    row["wall_s"] = time.perf_counter() - t0
    return row


def _relaxed(flat: dict) -> dict:
    import tempfile

    from ..io.scenario import load
    from ..simulation import relax

    text = "\n".join(
        [
            "[cylinder]",
            f"radius_m = {flat['radius']!r}",
            f"density_kg_m3 = {FIXED['cylinder_density']!r}",
            "[liquid]",
            f"density_kg_m3 = {FIXED['liquid_density']!r}",
            f"viscosity_Pa_s = {flat['viscosity']!r}",
            "[layer]",
            'model = "auto"',
            f"thickness_m = {flat['layer_thickness']!r}",
            f"youngs_modulus_Pa = {flat['youngs_modulus']!r}",
            f"poisson_ratio = {flat['poisson_ratio']!r}",
            "[incline]",
            f"angle_deg = {FIXED['angle_deg']!r}",
        ]
    )
    with tempfile.TemporaryDirectory(prefix="transient-lab-") as folder:
        path = os.path.join(folder, "point.toml")
        with open(path, "w") as f:
            f.write(text + "\n")
        try:
            r = relax(load(path))
        except Exception as e:  # noqa: BLE001 - a point that fails is a result of the map
            return {"method": "relaxation", "status": "failed", "error": f"{type(e).__name__}: {e}"}
    s = r.steady
    return {
        "method": "relaxation",
        "status": str(r.status),
        **{k: float(s[k]) for k in ("u_c", "h_f", "h_min", "omega")},
    }


def laboratory_map(quick: bool = False, outdir: str = "outputs/laboratory", progress=None) -> dict:
    """Solve every point of the map (`QUICK` or `AXES`); write laboratory.json and laboratory.csv under outdir.
    Returns {"axes", "rows", "solved", "by_method", "by_law", "wall_s"}: `solved` the fraction with a steady state
    (by either method)."""
    axes = QUICK if quick else AXES
    rows = []
    for i, flat in enumerate(points(axes)):
        row = {"index": i, **solve_point(flat)}
        rows.append(row)
        if progress:
            progress(
                f"[{i + 1}/{len(points(axes))}] nu = {flat['poisson_ratio']:g}, h_e = {flat['layer_thickness']:g} m, "
                f"E = {flat['youngs_modulus']:g} Pa, a = {flat['radius']:g} m, mu = {flat['viscosity']:g} Pa s: "
                f"{row['wall_law']}, {row['method']}, {row['status']} ({row['wall_s']:.1f} s)"
            )
    summary = {
        "axes": {k: list(v) for k, v in axes.items()},
        "fixed": FIXED,
        "rows": rows,
        "solved": sum(r["status"] == "steady" for r in rows) / len(rows),
        "by_method": _count(rows, "method"),
        "by_law": _count(rows, "wall_law"),
        "wall_s": {m: _median([r["wall_s"] for r in rows if r["method"] == m]) for m in _count(rows, "method")},
    }
    os.makedirs(outdir, exist_ok=True)
    with open(os.path.join(outdir, "laboratory.json"), "w") as f:
        json.dump(summary, f, indent=1)
    with open(os.path.join(outdir, "laboratory.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in FIELDS})
    return summary


def _count(rows, key) -> dict:
    out: dict = {}
    for r in rows:
        out[r[key]] = out.get(r[key], 0) + 1
    return out


def _median(values) -> float:
    return float(np.median(values)) if len(values) else math.nan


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


__all__ = ["AXES", "FIXED", "QUICK", "laboratory_map", "points", "solve_point", "summary_lines"]
