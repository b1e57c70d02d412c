"""Speed against accuracy on the standard relaxation case, in one process, side by side.

Standard case (issue "Speed against accuracy"): Lambda* = 0.1, h_f(0) = 2 h* with the rigid-wall
pressure carrying the loads, torque-free, integrated over 40 gap times; error = the largest relative
error in h_f, u_c and Omega at 20 log-spaced sample times against a reference integrated at
rtol = 1e-11 on the same grid (time-integration error), and against the spectral n = 96 solution at
rtol = 1e-11 (total error: grid plus time); both references by Rodas5 whatever the default. Methods on the
spectral n = 64 grid: the default (this project's BDF, `integration.bdf`), Rodas5, Rodas4, Kvaerno3/4/5 with
`StateChord`, plain Kvaerno5 (diffrax's VeryChord), Tsit5/Dopri5, SciPy BDF/Radau with the exact JAX
Jacobian, SUNDIALS CVODE with the same; on second-order finite volumes
(n = 64 to 8192): the default with the Woodbury solve and plain Kvaerno5 (dense). Wall times exclude
compilation (each method is run once to warm up) and are reported beside the compile times. All
methods integrate the same semi-discrete ODE (the algebraic unknowns eliminated inside the right-hand side).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import tempfile
import time
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from .. import (
    _jax,  # noqa: F401
    simulation,
)
from ..integration.integrate import integrate
from ..integration.options import SolverOptions, StopRules
from ..io.recorders import StateRecorder
from ..io.storage import json_default
from .cases import MODERATE, standard_setup

REFERENCE_METHOD = "Rodas5"
"""The method of the references (rtol 1e-11): one-step and stiffly accurate, fixed whatever the default."""


class Timed(NamedTuple):
    """A method's result: states at the sample times (None on failure), status, the wall times [s] of the repeated
    runs (compilation excluded), compile time [s] and work (steps or right-hand sides)."""

    ys: object
    status: str
    walls: list
    compile_s: float
    work: int

    @property
    def wall_s(self) -> float:
        """The median wall time [s]."""
        return float(np.median(self.walls))


def _observables(setup, ys):
    obs = simulation.observe(setup.system, np.zeros(len(ys)), ys)
    return np.stack([obs["eta"], 0.5 * (obs["V"] + obs["W"]), 0.5 * (obs["V"] - obs["W"])])


def _error(obs, ref):
    return float(np.max(np.abs(obs / ref - 1.0)))


def run_diffrax(
    setup,
    method=SolverOptions.method,
    root_finder="state",
    rtol=1e-8,
    atol=None,
    max_steps=100_000,
    linear_solver="dense",
    repeats=1,
):
    """Integrate with diffrax: one warm-up run, then `repeats` timed runs (`Timed`)."""
    options = SolverOptions(
        method=method,
        rtol=rtol,
        atol=rtol * 1e-3 if atol is None else atol,
        root_finder=root_finder,
        max_steps=max_steps,
        linear_solver=linear_solver,
    )
    stop = StopRules(t_end=setup.t_save[-1], steady_tol=0.0, contact_gap=1e-2)
    first = integrate(setup.system, setup.y0, setup.t_save, options, stop, block=len(setup.t_save))
    walls = []
    for _ in range(repeats):
        states = StateRecorder()
        o = integrate(setup.system, setup.y0, setup.t_save, options, stop, [states], block=len(setup.t_save))
        walls.append(o.wall_s)
    ys = states.y if len(states.t) else None
    ok = o.status == "t_end" and ys is not None and len(ys) == len(setup.t_save)
    compile_s = first.compile_s + max(first.wall_s - float(np.median(walls)), 0.0)
    return Timed((ys if ok else None), o.status, walls, compile_s, o.steps)


def _numpy_functions(setup):
    system = setup.system
    f = jax.jit(lambda t, y: system.rhs(t, y))
    J = jax.jit(jax.jacfwd(lambda t, y: system.rhs(t, y), argnums=1))
    y0 = jnp.asarray(setup.y0)
    tic = time.perf_counter()
    jax.block_until_ready(f(0.0, y0))
    jax.block_until_ready(J(0.0, y0))
    compile_s = time.perf_counter() - tic
    return (lambda t, y: np.asarray(f(t, y))), (lambda t, y: np.asarray(J(t, y))), compile_s


def _repeated(run, repeats, warm_up=True):
    """`run()` once to warm up (NumPy and the jitted callbacks; a method's first point is enough), then `repeats`
    timed runs: (last result, walls). A run that fails (None) is not repeated."""
    if warm_up:
        run()
    walls = []
    for _ in range(repeats):
        tic = time.perf_counter()
        sol = run()
        walls.append(time.perf_counter() - tic)
        if sol is None:
            break
    return sol, walls


PEER_MAX_RHS = 20_000
"""Right-hand sides a SciPy run may take, and steps a CVODE run may take: at rtol = 1e-10,
BDF's step collapses near t = 400 (steps of 5e-11 at order 1, Newton failing), and without a bound that one point runs
for many minutes; the most a successful peer point has needed is 12411 (Radau at rtol = 1e-10). A SciPy method is not
run at tolerances tighter than one it failed at."""


class _Budget(Exception):
    pass


def run_scipy(setup, method, rtol, fns, repeats=1, warm_up=True):
    """SciPy's `solve_ivp` (BDF or Radau) with the exact Jacobian, atol = rtol/1000, at most `PEER_MAX_RHS`
    right-hand sides (`Timed`)."""
    from scipy.integrate import solve_ivp

    f, J, compile_s = fns

    def run():
        count = [0]

        def bounded(t, y):
            count[0] += 1
            if count[0] > PEER_MAX_RHS:
                raise _Budget
            return f(t, y)

        try:
            return solve_ivp(
                bounded,
                (0.0, setup.t_save[-1]),
                setup.y0,
                method=method,
                t_eval=setup.t_save,
                rtol=rtol,
                atol=rtol * 1e-3,
                jac=J,
            )
        except _Budget:
            return None

    sol, walls = _repeated(run, repeats, warm_up)
    if sol is None:
        return Timed(None, f"step limit ({PEER_MAX_RHS} right-hand sides)", walls, compile_s, PEER_MAX_RHS)
    ok = sol.success and sol.y.shape[1] == len(setup.t_save)
    return Timed((sol.y.T if ok else None), ("t_end" if ok else sol.message), walls, compile_s, int(sol.nfev))


def run_sundials(setup, rtol, fns, repeats=1, warm_up=True):
    """SUNDIALS CVODE (BDF, maximum order 5, dense direct solve with the exact Jacobian, atol = rtol/1000; output
    at the sample times by CVODE's own interpolation) (`Timed`)."""
    from sksundae.cvode import CVODE

    f, J, compile_s = fns

    def rhs(t, y, yp):
        yp[:] = f(t, y)

    def jac(t, y, yp, JJ):
        JJ[:, :] = J(t, y)

    solver = CVODE(rhs, method="BDF", rtol=rtol, atol=rtol * 1e-3, jacfn=jac, max_num_steps=PEER_MAX_RHS)
    sol, walls = _repeated(lambda: solver.solve(np.concatenate([[0.0], setup.t_save]), setup.y0), repeats, warm_up)
    ok = bool(sol.success) and sol.y.shape[0] == len(setup.t_save) + 1
    return Timed(
        (sol.y[1:] if ok else None),
        ("t_end" if ok else str(sol.message)),
        walls,
        compile_s,
        int(getattr(sol, "nfev", 0) or 0),
    )


def _time_at(points, target):
    """Wall time to reach `target` error, log-log interpolated along a method's (error, wall) points."""
    pts = sorted((e, w) for e, w in points if e is not None and math.isfinite(e) and e > 0)
    if not pts:
        return math.inf
    if pts[0][0] > target:
        return math.inf
    for (e1, w1), (e2, w2) in zip(pts, pts[1:]):
        if e1 <= target <= e2:
            t = (math.log(target) - math.log(e1)) / (math.log(e2) - math.log(e1))
            return math.exp(math.log(w1) + t * (math.log(w2) - math.log(w1)))
    return min(w for e, w in pts if e <= target)


def process_compile_times() -> dict:
    """Wall time and compile_s of `transient run` on the default scenario in two fresh processes sharing a
    fresh persistent cache: the first process compiles everything, the second reads XLA's output back."""
    from ..io.storage import load

    out = {}
    with tempfile.TemporaryDirectory() as d:
        scen = os.path.join(d, "moderate_compliance.toml")
        with open(scen, "w") as f:
            f.write(MODERATE)
        env = {**os.environ, "TRANSIENT_JAX_CACHE": os.path.join(d, "cache")}
        h5 = os.path.join(d, "o.h5")
        for which in ("first", "second"):
            tic = time.perf_counter()
            subprocess.run(
                [sys.executable, "-m", "transient.cli", "run", scen, "-o", h5, "--quiet"],
                check=True,
                capture_output=True,
                env=env,
            )
            out[f"wall_s_{which}_process"] = time.perf_counter() - tic
            out[f"compile_s_{which}_process"] = float(load(h5).groups["solver"]["compile_s"])
    return out


PEER_SETTINGS = {
    "scipy_bdf": "scipy.integrate.solve_ivp(method='BDF'), exact JAX Jacobian (jitted), atol = rtol/1000, t_eval",
    "scipy_radau": "scipy.integrate.solve_ivp(method='Radau'), exact JAX Jacobian (jitted), atol = rtol/1000, t_eval",
    "sundials_cvode": "scikit-sundae CVODE BDF, max order 5 (lower orders measured slower at every accuracy), dense "
    "direct solve with the exact JAX Jacobian, atol = rtol/1000, output by CVODE's interpolation",
}
"""How the peers are run (reported beside the chart). Their tolerances reach 1e-11, two decades below 1e-9: the
spin, a small difference of the two speeds, carries ~100x the step error of the BDF codes (CVODE: 9e-5 at
rtol = 1e-6, 1e-7 at 1e-9), so a 1e-6 target needs rtol ~ 1e-9 from them."""


def bench(quick: bool = False, outdir: str = "outputs/bench", charts: bool = True, repeats: int = 3) -> dict:
    """Run the comparison; returns the table (and writes JSON, CSV and charts under outdir). Every timed point is
    run `repeats` times after a warm-up: wall_s is the median, wall_s_min and wall_s_max the spread."""
    os.makedirs(outdir, exist_ok=True)
    setup = standard_setup()
    ref_ys, status, *_ = run_diffrax(setup, REFERENCE_METHOD, rtol=1e-11, atol=1e-14, max_steps=400_000)
    if ref_ys is None:
        raise RuntimeError(f"reference solve failed: {status}")
    ref = _observables(setup, ref_ys)
    # the converged solution of the semi-discrete problem: the finest spectral grid, tightest tolerance
    finest = standard_setup(n=96)
    fine_ys, *_ = run_diffrax(finest, REFERENCE_METHOD, rtol=1e-11, atol=1e-14, max_steps=400_000)
    fine = _observables(finest, fine_ys)
    rtols = [1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9]  # the lead is checked at every target error these reach
    tightest = round(math.log10(rtols[-1]))
    beyond = [10.0 ** (tightest - 1), 10.0 ** (tightest - 2)]  # as decimal values
    peer_rtols = rtols + beyond  # two decades more
    # the default as far as the peers: its spin error is 30-300x its rtol (measured 1.0e-7 at 1e-9, 2.9e-8 at
    # 1e-10); the references are another method's (REFERENCE_METHOD), so at their rtol the error is still the default's
    default_rtols = peer_rtols
    rows = []

    def record(name, method, rtol, result, s=setup, same_grid_ref=ref, discretisation="spectral"):
        ys, st, walls, comp, work = result
        obs = _observables(s, ys) if ys is not None else None
        rows.append(
            {
                "name": name,
                "method": method,
                "discretisation": discretisation,
                "n": s.grid.n,
                "rtol": rtol,
                "status": st,
                "error": _error(obs, same_grid_ref) if obs is not None and same_grid_ref is not None else None,
                "total_error": _error(obs, fine) if obs is not None else None,
                "wall_s": float(np.median(walls)),
                "wall_s_min": float(np.min(walls)),
                "wall_s_max": float(np.max(walls)),
                "repeats": len(walls),
                "compile_s": comp,
                "work": work,
            }
        )

    # quick: the lead (the default against SciPy and SUNDIALS); the other methods, finite volumes and the grid
    # study compile a program each
    diffrax_methods = [("default", SolverOptions.method, "state")]
    if not quick:
        diffrax_methods += [
            ("rodas5", "Rodas5", "state"),
            ("kvaerno5", "Kvaerno5", "state"),
            ("plain", "Kvaerno5", "diffrax"),
            ("rodas4", "Rodas4", "state"),
            ("kvaerno4", "Kvaerno4", "state"),
            ("kvaerno3", "Kvaerno3", "state"),
        ]
    for name, method, rf in diffrax_methods:
        # (plain Kvaerno5 runs into its step limit at rtol <= 1e-8: a known result the quick run skips)
        for rt in default_rtols if name == "default" else rtols:
            record(
                name,
                method,
                rt,
                run_diffrax(setup, method, rf, rt, max_steps=20_000 if rf == "diffrax" else 100_000, repeats=repeats),
            )
    for method in () if quick else ("Tsit5", "Dopri5"):
        record(method.lower(), method, 1e-6, run_diffrax(setup, method, "state", 1e-6, max_steps=20_000, repeats=1))
    fns = _numpy_functions(setup)
    skipped = []
    for method in ("BDF", "Radau"):
        name = f"scipy_{method.lower()}"
        for rt in peer_rtols:
            if any(r["name"] == name and r["status"] != "t_end" for r in rows):
                skipped.append(f"{name} at rtol {rt:g}: it failed at a looser rtol")  # as its step collapse will
                continue
            record(name, method, rt, run_scipy(setup, method, rt, fns, repeats, rt == peer_rtols[0]))
    try:
        import sksundae  # noqa: F401

        for rt in peer_rtols:
            warm = rt == peer_rtols[0]
            record("sundials_cvode", "CVODE-BDF", rt, run_sundials(setup, rt, fns, repeats, warm))
    except ImportError:
        rows.append({"name": "sundials_cvode", "status": "scikit-sundae not installed"})

    # second-order finite volumes: total error (against the converged spectral solution) and cost; the
    # default path (the default method with the Woodbury solve) to large n, diffrax's plain Kvaerno5 (dense) to n = 128
    fv_runs = [
        ("fv_default", SolverOptions.method, "state", "woodbury", [128, 512, 2048, 8192]),
        ("fv_plain", "Kvaerno5", "diffrax", "dense", [64, 128]),
    ]  # n = 256 and beyond cost more than the comparison needs (CHANGELOG.md)
    fv_runs = [] if quick else fv_runs
    for name, method, rf, lin, ns in fv_runs:
        for n in ns:
            s = standard_setup(n=n, discretisation="finite_volume")
            for rt in [1e-6, 1e-8]:
                record(
                    f"{name}_n{n}",
                    method,
                    rt,
                    run_diffrax(s, method, rf, rt, max_steps=20_000, linear_solver=lin),
                    s=s,
                    same_grid_ref=None,
                    discretisation="finite_volume",
                )

    target = 1e-6
    t_at = {k: _time_at(v, target) for k, v in _points(rows, "error").items()}
    t_total = {k: _time_at(v, target) for k, v in _points(rows, "total_error").items()}
    peers = {**PEERS, **{k: names for k, names in OTHER_PEERS.items() if all(n in t_at for n in names)}}
    lead = _lead(rows, LEAD_TARGETS, peers)
    at_target = lead[f"{target:g}"]  # the headline ratios: the lead at 1e-6

    # discretisation error and cost per step against n (default solver, rtol 1e-10); finite volumes
    # from their runs above (cost per step at rtol 1e-6)
    grid = []
    for n in [64] if quick else [16, 24, 32, 48, 64, 80]:
        s = standard_setup(n=n)
        ys, st, walls, comp, steps = run_diffrax(s, rtol=1e-10)
        wall = float(np.median(walls))
        grid.append(
            {
                "discretisation": "spectral",
                "n": n,
                "status": st,
                "error_vs_n96": _error(_observables(s, ys), fine) if ys is not None else None,
                "wall_s": wall,
                "steps": steps,
                "per_step_ms": 1e3 * wall / max(steps, 1),
                "compile_s": comp,
            }
        )
    for r in rows:
        if r.get("discretisation") == "finite_volume" and r["rtol"] == 1e-6:
            grid.append(
                {
                    "discretisation": "finite_volume",
                    "method": r["method"],
                    "solver": r["name"].rsplit("_n", 1)[0],
                    "n": r["n"],
                    "status": r["status"],
                    "error_vs_n96": r["total_error"],
                    "wall_s": r["wall_s"],
                    "steps": r["work"],
                    "per_step_ms": 1e3 * r["wall_s"] / max(r["work"], 1),
                    "compile_s": r["compile_s"],
                }
            )

    result = {
        "case": "Lambda* = 0.1, h_f(0) = 2 h*, torque-free, 40 gap times, 20 samples; error vs rtol = 1e-11 on the "
        "same grid; total_error vs the spectral n = 96 solution at rtol = 1e-11",
        "machine": f"{os.cpu_count()} CPU cores, {sys.platform}, jax {jax.__version__}",
        "default_method": SolverOptions.method,
        "rows": rows,
        "grid": grid,
        "time_at_1e-6": t_at,
        "time_at_1e-6_total_error": t_total,
        "finite_volume_extrapolation": {k: _fv_extrapolation(grid, target, k) for k in ("fv_plain", "fv_default")},
        "ratios": {f"{k}_over_default": at_target[f"{k}_over_default"] for k in peers},
        "ratio_spread": {f"{k}_over_default": at_target[f"{k}_over_default_spread"] for k in peers},
        "lead_by_target_error": lead,
        "repeats": repeats,
        "peer_settings": PEER_SETTINGS,
        "skipped": skipped,
    }
    for k in ("fv_plain", "fv_default"):
        fv_time = result["finite_volume_extrapolation"][k]["time_s_lower_bound"]
        result["ratios"][f"{k}_over_default_total_error_lower_bound"] = fv_time / t_total.get("default", math.inf)
    result["pareto_dominated_default_points"] = _dominated(rows, "default", "total_error")
    result["start_up"] = process_compile_times()
    result["compile_s_second_process"] = result["start_up"]["compile_s_second_process"]
    with open(os.path.join(outdir, "bench.json"), "w") as f:
        json.dump(result, f, indent=2, default=json_default)
    keys = (
        "name",
        "method",
        "discretisation",
        "n",
        "rtol",
        "status",
        "error",
        "total_error",
        "wall_s",
        "compile_s",
        "work",
    )
    with open(os.path.join(outdir, "bench.csv"), "w") as f:
        f.write(",".join(keys) + "\n")
        for r in rows:
            f.write(",".join(str(r.get(k, "")) for k in keys) + "\n")
    with open(os.path.join(outdir, "performance.md"), "w") as f:
        f.write(performance_table(result))
    if charts:
        _charts(result, outdir)
    return result


README_BEGIN = "<!-- performance table: written by `transient bench --readme README.md` from bench.json -->"
README_END = "<!-- end of the performance table -->"


def performance_table(result: dict) -> str:
    """The README's performance table (markdown) from a bench result (`bench.json`): at each target error the wall
    time of the default, of SciPy's best and of SUNDIALS CVODE, the ratios with their spread, and the start-up of a
    first and a second process. Written by the bench, never by hand."""

    def seconds(v):
        return "not reached" if v is None or not math.isfinite(v) else f"{v:.3g} s"

    def ratio(row, key):
        v, spread = row.get(key), row.get(key + "_spread")
        if v is None or not math.isfinite(v):
            return "-"
        return f"{v:.2f}" + (f" ({spread[0]:.2f}-{spread[1]:.2f})" if spread else "")

    lines = [
        f"Case: {result['case']}. Machine: {result['machine']}; medians of {result['repeats']} runs (spread: "
        "fastest against slowest), compilation excluded.",
        "",
        "| target error | default (`" + result["default_method"] + "`) | SciPy best | SUNDIALS CVODE "
        "| SciPy / default | CVODE / default |",
        "|---|---|---|---|---|---|",
    ]
    for target, row in result["lead_by_target_error"].items():
        if row.get("default_s") is None or not math.isfinite(row["default_s"]):
            continue
        lines.append(
            f"| {float(target):.0e} | {seconds(row['default_s'])} | {seconds(row.get('scipy_best_s'))} "
            f"| {seconds(row.get('sundials_s'))} | {ratio(row, 'scipy_best_over_default')} "
            f"| {ratio(row, 'sundials_over_default')} |"
        )
    up = result.get("start_up")
    if up:
        lines += [
            "",
            f"A whole `transient run` process: {up['wall_s_first_process']:.1f} s in a fresh compilation cache "
            f"(compiling {up['compile_s_first_process']:.1f} s), {up['wall_s_second_process']:.1f} s in the next "
            f"(loading its programs {up['compile_s_second_process']:.2f} s).",
        ]
    return "\n".join(lines) + "\n"


PEERS = {"scipy_best": ("scipy_bdf", "scipy_radau"), "sundials": ("sundials_cvode",)}
"""The peers the lead is measured against (a peer's time is its fastest method's), named as in `ratios`."""
OTHER_PEERS = {"diffrax_plain": ("plain",), "kvaerno5_statechord": ("kvaerno5",)}
"""Ratios of the full run's other diffrax methods, reported where they ran."""

LEAD_TARGETS = (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9)
"""Target errors at which the default's lead over SciPy and SUNDIALS is reported (`lead_by_target_error`)."""


def _lead(rows, targets, peers):
    """At each target error: the wall time to reach it of the default and of each peer (`peers`: name -> its
    methods, the fastest counting; log-log interpolated along each method's points, inf where they do not reach
    it), with the ratios at the median walls and their spread (the peer at its fastest over the default at its
    slowest, and the reverse)."""
    walls = {w: _points(rows, "error", w) for w in ("wall_s", "wall_s_min", "wall_s_max")}

    def t(name, target, w="wall_s"):
        return _time_at(walls[w].get(name, []), target)

    out = {}
    for target in targets:
        row = {"default_s": t("default", target)}
        for key, names in peers.items():
            row[f"{key}_s"] = min(t(p, target) for p in names)
            row[f"{key}_over_default"] = _ratio(row[f"{key}_s"], row["default_s"])
            row[f"{key}_over_default_spread"] = [
                _ratio(min(t(p, target, "wall_s_min") for p in names), t("default", target, "wall_s_max")),
                _ratio(min(t(p, target, "wall_s_max") for p in names), t("default", target, "wall_s_min")),
            ]
        out[f"{target:g}"] = row
    return out


def _ratio(peer_s: float, default_s: float) -> float | None:
    """peer/default; None where neither reaches the target (both inf), inf or 0 where only one does."""
    if math.isinf(peer_s) and math.isinf(default_s):
        return None
    return peer_s / default_s


def _dominated(rows, name, key):
    """The points of method `name` that another method beats on both axes (lower or equal wall time and
    error, one strictly): an empty list means `name` lies on the work-precision Pareto front."""
    pts = [r for r in rows if r.get(key) is not None]
    out = []
    for r in (r for r in pts if r["name"] == name):
        for q in pts:
            if (
                q["name"] != name
                and q["wall_s"] <= r["wall_s"]
                and q[key] <= r[key]
                and (q["wall_s"], q[key]) != (r["wall_s"], r[key])
            ):
                out.append(
                    {
                        "rtol": r["rtol"],
                        "error": r[key],
                        "wall_s": r["wall_s"],
                        "beaten_by": q["name"],
                        "its_rtol": q["rtol"],
                        "its_error": q[key],
                        "its_wall_s": q["wall_s"],
                    }
                )
                break
    return out


def _points(rows, key, wall="wall_s"):
    by = {}
    for r in rows:
        if r.get(key) is not None:
            by.setdefault(r["name"], []).append((r[key], r[wall]))
    return by


def _fv_extrapolation(grid, target, solver):
    """Where second-order finite volumes would reach `target` total error with `solver` (fv_plain or
    fv_default): a power-law fit of their error against n, and of the cost per step over the two largest
    n with its exponent clipped to [1, 3] (a step touches every unknown; a dense LU costs N^3), times the
    step count of the largest run: a lower bound on the time."""
    g = sorted(
        (r["n"], r["error_vs_n96"], r["per_step_ms"], r["steps"])
        for r in grid
        if r["discretisation"] == "finite_volume" and r.get("solver") == solver and r["error_vs_n96"]
    )
    if len(g) < 2:
        return {"time_s_lower_bound": math.inf}
    n, e, c, st = (np.array(x, dtype=float) for x in zip(*g))
    order = -np.polyfit(np.log(n), np.log(e), 1)[0]
    cost_exp = float(np.clip(np.polyfit(np.log(n[-2:]), np.log(c[-2:]), 1)[0], 1.0, 3.0))
    n_needed = n[-1] * (e[-1] / target) ** (1.0 / order)
    per_step_s = 1e-3 * c[-1] * (n_needed / n[-1]) ** cost_exp
    return {
        "error_order": float(order),
        "cost_per_step_exponent": float(cost_exp),
        "n_needed": float(n_needed),
        "time_s_lower_bound": float(per_step_s * st[-1]),
        "largest_n_run": int(n[-1]),
        "its_error": float(e[-1]),
    }


def _charts(result, outdir):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(15, 5.2), constrained_layout=True)
    axes = fig.subplots(1, 2)
    for ax, key, title in (
        (axes[0], "error", "time-integration error (same grid, n = 64)"),
        (
            axes[1],
            "total_error",
            "total error (against spectral n = 96)"
            + (", both discretisations" if any(r["name"].startswith("fv") for r in result["rows"]) else ""),
        ),
    ):
        # one line per method; finite volumes: one line per solver and tolerance through the grid sizes
        def label(r):
            if r["name"].startswith("fv"):
                return f"{r['name'].rsplit('_n', 1)[0]} (n varies, rtol {r['rtol']:g})"
            return r["name"]

        names = sorted(
            {label(r) for r in result["rows"] if r.get(key) is not None}, key=lambda x: (x.startswith("fv"), x)
        )
        for i, name in enumerate(names):
            pts = sorted(
                (r["wall_s"], r[key], r.get("wall_s_min", r["wall_s"]), r.get("wall_s_max", r["wall_s"]))
                for r in result["rows"]
                if r.get(key) is not None and label(r) == name
            )
            x = np.array([p[0] for p in pts])
            ax.errorbar(  # the bars: the spread of the repeated runs (fastest to slowest)
                x,
                [p[1] for p in pts],
                xerr=[x - np.array([p[2] for p in pts]), np.array([p[3] for p in pts]) - x],
                fmt="s--" if name.startswith("fv") else "o-",
                color=f"C{i % 10}",
                label=name,
                ms=4,
                lw=2.5 if name == "default" else 1,
                capsize=2,
                elinewidth=0.8,
            )
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.axhline(1e-6, color="0.6", ls=":", lw=1)
        ax.set_xlabel(f"wall time (compile excluded; median of {result['repeats']}, bars: fastest to slowest) [s]")
        ax.set_ylabel("max relative error in $h_f$, $u_c$, $\\Omega$ at 20 times")
        ax.set_title(title, fontsize=10)
        if key == "error":
            ax.legend(fontsize=7, ncol=2, loc="lower left")
        else:
            ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    failed = sorted(
        {f"{r['name']}: {r['status']}" for r in result["rows"] if r.get("total_error") is None and "rtol" in r}
    )
    if failed:
        axes[0].text(
            0.02, 0.98, "failed: " + "; ".join(failed)[:300], transform=axes[0].transAxes, fontsize=7, va="top"
        )
    fig.suptitle(f"work-precision, standard relaxation case (default: {result['default_method']})", fontsize=11)
    fig.savefig(os.path.join(outdir, "work_precision.png"), dpi=110)

    if len({r["n"] for r in result["grid"]}) < 2:  # the quick run: one grid, no study to draw
        return
    fig = Figure(figsize=(11, 4.2), constrained_layout=True)
    a1, a2 = fig.subplots(1, 2)
    series = (
        ("spectral", None, "ko-", "LGL spectral (default method)"),
        ("finite_volume", "fv_default", "bs--", "finite volumes, default + Woodbury"),
        ("finite_volume", "fv_plain", "r^--", "finite volumes, Kvaerno5 plain (dense)"),
    )
    for disc, solver, style, label in series:
        g = sorted(
            (r["n"], r["error_vs_n96"], r["per_step_ms"])
            for r in result["grid"]
            if r["discretisation"] == disc and r.get("solver") == solver and r["error_vs_n96"] is not None
        )
        if g:
            a1.loglog([x[0] for x in g], [x[1] for x in g], style, label=label)
            a2.loglog([x[0] for x in g], [x[2] for x in g], style, label=label)
    a1.set_xlabel("grid intervals n")
    a1.set_ylabel("discretisation error vs spectral n = 96")
    a1.legend(fontsize=8)
    a2.set_xlabel("grid intervals n")
    a2.set_ylabel("cost per step [ms]")
    a2.set_title("spectral: rtol 1e-10; finite volumes: rtol 1e-6", fontsize=8)
    a2.legend(fontsize=8)
    fig.savefig(os.path.join(outdir, "grid.png"), dpi=110)
