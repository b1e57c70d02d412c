"""Do the full model's trajectories oscillate, or approach the wall singularly? A scan of the transient DAE.

The question comes from Salez & Mahadevan (2015), whose reduced (small-compliance, truncated) equations for this
problem show spontaneous oscillations of a sliding cylinder and a sedimentation singularity. This study integrates
the full inertia-free model (docs/model.md section 6) with `transient.run` (`simulation.run`) over initial gaps,
initial states and compliances `Lambda*`, and measures in each trajectory what an oscillation or a singular approach
would leave:

- sign changes of dh_f/dt, du_c/dt and dOmega/dt after the first few elastic times, counted with hysteresis (only
  between rates beyond RATE_TOL, so round-off near the steady state is not counted);
- the overshoot of h_f and u_c past their final values, the extrema of h_f, the minimum film thickness, the status
  (steady, contact, end time) and the final state against the direct steady solve;
- the slowest eigenvalues of the DAE's Jacobian at the final state (complex ones would mean a damped oscillation).

The model has no inertia: the speed is slaved to the pressure, so what can be varied at t = 0 is the initial gap,
the initial pressure (`rigid_pressure` or `rest`), the load ramp, and (`initial.kind = "restart"`) a change of
the incline under a sliding steady state. Per Lambda*, the runs with the most sign changes (late, and over the
whole run), and every oscillating one, are rerun on another grid (`check_grid`) and at rtol REFINE_RTOL. Runs that
differ only in parameter values share compiled programs; the direct steady solve `run` ends with is shared by the
runs of one parameter set (`shared_steady_solves`).

`python -m transient.studies.oscillations` writes outputs/oscillation_scan.json and
outputs/figures/oscillation_scan.png; trajectories go to a temporary directory.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import tempfile
import time

import numpy as np

from .. import simulation
from ..errors import NonConvergence, NoSteadyState
from ..io import scenario as scenario_io
from ..io.storage import json_default
from ..physics import closed_forms as cf
from ..post.analysis import relaxation_time
from ..simulation.plans import SOFT_LAMBDA_STAR

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENARIOS = os.path.join(ROOT, "scenarios")
FAMILY = "moderate_compliance.toml"  # other Lambda*: this layer with its modulus scaled (Lambda* ~ (2G+lambda)^-1/5)

# a scan point's compliance: a shipped scenario as it is, or a closed-form Lambda* on the FAMILY layer
LAMBDAS = ("small_compliance.toml", 0.15, "moderate_compliance.toml", 1.0, 1.5, 3.0)
GAPS = (0.2, 0.5, 1.5, 3.0, 10.0)
KINDS = ("rigid_pressure", "rest")
SLOW_RAMP = 1.0  # gap times: the slow-ramp variant of `rest`, at the smallest gap
RESTART_LAMBDAS = (0.15, "moderate_compliance.toml")  # incline steps 10 <-> STEP_ANGLE degrees
STEP_ANGLE = 20.0
MAX_HSTAR_OVER_RADIUS = 0.008  # `angle_for`: 10 h* must stay below the planner's 0.1 a
FIGURE_LAMBDAS = ("small_compliance.toml", "moderate_compliance.toml", 1.0, 3.0)

SAMPLES = 200
T_END = 100.0  # end time: T_END x max(gap time, elastic time)
SKIP_ELASTIC_TIMES = 3.0  # sign changes are "late" after this many elastic times (and after any load ramp)
RATE_TOL = 1e-7  # |rate| x gap time / |final value| below which a rate's sign is not trusted
OVERSHOOT_TOL = 1e-6  # relative overshoot past the final value that counts
REFINE_RTOL = 1e-10  # tolerance of the checks (default 1e-8; atol = 1e-3 rtol throughout)
CHECK_N_SOFT = 96  # grid check of runs on n = 128 (`check_grid`)
OSCILLATION_CHANGES = 3  # late sign changes of one rate that make an oscillation (two reversals, not one overshoot)


# ---------------------------------------------------------------------------------------------- scenarios


def base_file(lam) -> str:
    """The shipped scenario a scan point extends."""
    return os.path.join(SCENARIOS, lam if isinstance(lam, str) else FAMILY)


def angle_for(lam) -> float:
    """Incline angle [deg]: 10, or lower where 10 degrees puts h* above MAX_HSTAR_OVER_RADIUS (so that the largest
    initial gap stays a lubrication gap). With the Winkler law the problem in reference units depends on Lambda*
    alone (the loads are 2 pi and 3 pi Lambda*/8), so the angle changes only SI values."""
    c = cf.B**6 / (2.0 * cf.A**2)  # h*/a = c Lambda*^2 tan^2(alpha), from the closed forms
    tan = min(math.tan(math.radians(10.0)), math.sqrt(MAX_HSTAR_OVER_RADIUS / c) / lambda_star(lam))
    return 10.0 if tan >= math.tan(math.radians(10.0)) else math.degrees(math.atan(tan))


def layer_for(lam, angle_deg: float = 10.0) -> tuple[float, float]:
    """(G, lambda) [Pa]: the shipped layer, or the FAMILY layer scaled to closed-form Lambda* = lam at angle_deg."""
    p = scenario_io.load(base_file(lam)).parameters
    if isinstance(lam, str) and angle_deg == p.incline.angle_deg:
        return p.layer.shear_modulus, p.layer.lame_lambda
    target = lambda_star(lam)
    now = cf.buoyancy_closed_form(p.replace(angle_deg=angle_deg)).Lambda_star
    f = (now / target) ** 5  # Lambda* ~ kappa^(1/5), kappa = h_e/(2G + lambda)
    return p.layer.shear_modulus * f, p.layer.lame_lambda * f


def lambda_star(lam, layer: tuple[float, float] | None = None, angle_deg: float = 10.0) -> float:
    """Closed-form Lambda* of a scan point (of its base with `layer` = (G, lambda) at angle_deg, if given)."""
    if layer is None and not isinstance(lam, str):
        return float(lam)
    p = scenario_io.load(base_file(lam)).parameters.replace(angle_deg=angle_deg)
    if layer is not None:
        p = p.replace(shear_modulus=layer[0], lame_lambda=layer[1])
    return cf.buoyancy_closed_form(p).Lambda_star


def grid_n(lam) -> int:
    """The spectral grid of a scan point, given explicitly (no automatic choice or refinement): 64, or 128 for the
    soft layers (closed-form Lambda* above simulation.plans.SOFT_LAMBDA_STAR), the project's rule for them."""
    return 128 if lambda_star(lam) > SOFT_LAMBDA_STAR else 64


def scenario_text(lam, *, kind, gap=None, ramp=None, angle_deg=None, layer=None, n=None, rtol=1e-8, restart=None):
    """TOML text of one run: the shipped base, layer.model = "winkler", the layer's moduli, the incline (default
    `angle_for`), the run settings (solver.model = "full": the DAE, never a reduced model). The end time is T_END x max(gap time, elastic time) of the run's own Lambda*."""
    angle_deg = angle_for(lam) if angle_deg is None else angle_deg
    G, lam_e = layer if layer is not None else layer_for(lam, angle_deg)
    Ls = lambda_star(lam, (G, lam_e), angle_deg)
    lines = [
        f'extends = "{base_file(lam)}"',
        "[layer]",
        'model = "winkler"',
        f"shear_modulus_Pa = {G!r}",
        f"lame_lambda_Pa = {lam_e!r}",
        "[incline]",
        f"angle_deg = {float(angle_deg)!r}",
        "[initial]",
        f'kind = "{kind}"',
    ]
    if gap is not None:
        lines.append(f"gap_over_steady = {float(gap)!r}")
    if ramp is not None:
        lines.append(f"load_ramp_gap_times = {float(ramp)!r}")
    if restart is not None:
        lines.append(f'restart_file = "{restart}"')
    lines += ["[solver]", 'model = "full"', f"rtol = {rtol!r}", f"atol = {rtol * 1e-3!r}"]
    lines.append(f"grid_n = {int(n or grid_n(lam))}")
    lines += ["[stop]", f"t_end_gap_times = {T_END * max(1.0, Ls**2)!r}", "[output]", f"samples = {SAMPLES}"]
    return "\n".join(lines) + "\n"


def load_text(text: str, directory: str, name: str):
    """A Scenario from TOML text (written to `directory/name.toml`: the loader is the one way in)."""
    path = os.path.join(directory, name + ".toml")
    with open(path, "w") as f:
        f.write(text)
    return scenario_io.load(path)


# ---------------------------------------------------------------------------------------------- analysis


def sign_changes(x: np.ndarray, tol: float) -> list[int]:
    """Indices where x changes sign, with hysteresis: only samples with |x| > tol take part."""
    last, where = 0, []
    for i, v in enumerate(x):
        if not (abs(v) > tol):
            continue
        s = 1 if v > 0 else -1
        if last and s != last:
            where.append(i)
        last = s
    return where


def overshoot(x: np.ndarray, final: float, start: float) -> float:
    """Largest excursion of x past `final` on the side opposite to `start`, relative to |final| (0 if none)."""
    side = np.sign(start - final)
    if side == 0 or len(x) == 0:
        return 0.0
    return float(max(0.0, np.max(-side * (x - final)) / abs(final)))


def verdict(counts: dict, over_h: float, status: str, steps: int) -> str:
    """oscillation (OSCILLATION_CHANGES or more late sign changes of dh_f/dt or du_c/dt), two_turns (two),
    overshoot (h_f passes its final value), one_turn (one sign change of dh_f/dt, or one late of du_c/dt),
    monotone; start_contact (the initial state has no film: no trajectory), or the run's status if it did not end
    steady or at its end time."""
    if status == "contact" and steps == 0:
        return "start_contact"
    if status not in ("steady", "t_end"):
        return str(status)
    late = max(counts[k]["late"] for k in ("dh_f_dt", "du_c_dt"))
    if late >= OSCILLATION_CHANGES:
        return "oscillation"
    if late == 2:
        return "two_turns"
    if over_h > OVERSHOOT_TOL:
        return "overshoot"
    if late == 1 or counts["dh_f_dt"]["all"] >= 1:
        return "one_turn"
    return "monotone"


def analyse(result) -> tuple[dict, dict]:
    """The record of one run (plain numbers) and its dimensionless trajectory (time in gap times; h_f, u_c, Omega
    over their final values)."""
    setup, s = result.setup, result.series
    ref, p = setup.ref, setup.scenario.parameters
    T = ref.t * setup.gap_time  # gap time [s]
    tg = s["t"] / T
    Ls = float(ref.Lambda)
    hF, uF, wF = (float(s[k][-1]) for k in ("h_f", "u_c", "omega"))
    w_scale = abs(wF) if wF != 0 else 1.0
    ramp = float(setup.system.loads.duration) / setup.gap_time
    skip = max(SKIP_ELASTIC_TIMES * Ls**2, ramp)  # the elastic time is Lambda*^2 gap times
    t_mid = 0.5 * (tg[1:] + tg[:-1])
    with np.errstate(divide="ignore", invalid="ignore"):  # a run stopped at t = 0 has two equal times
        rates = {
            "dh_f_dt": (tg, s["dh_f_dt"] * T / abs(hF)),
            "du_c_dt": (t_mid, np.diff(s["u_c"]) / np.diff(tg) / abs(uF)),
            "domega_dt": (t_mid, np.diff(s["omega"]) / np.diff(tg) / w_scale),
        }
    counts = {}
    for name, (t, r) in rates.items():
        late = sign_changes(r[t > skip], RATE_TOL)
        counts[name] = {
            "all": len(sign_changes(r, RATE_TOL)),
            "late": len(late),
            "late_at_gap_times": [float(t[t > skip][i]) for i in late],
        }
    counts["omega"] = {"all": len(sign_changes(s["omega"] / w_scale, RATE_TOL))}
    late = tg > skip
    over_h = overshoot(s["h_f"], hF, float(s["h_f"][0]))
    over_u = overshoot(s["u_c"][late], uF, float(s["u_c"][late][0])) if late.any() else 0.0
    steps = int(result.solver.steps)
    steady = result.steady
    rec = {
        "Lambda_star": Ls,
        "model": str(getattr(setup.plan, "model", "full")),
        "grid_n": int(setup.grid.n),
        "rtol": float(setup.options.rtol),
        "angle_deg": float(p.incline.angle_deg),
        "shear_modulus_Pa": float(p.layer.shear_modulus),
        "layer_thickness_m": float(p.layer.thickness),
        "kind": setup.scenario.initial.kind,
        "gap_over_steady": setup.scenario.initial.gap_over_steady,
        "ramp_gap_times": ramp,
        "status": str(result.status),
        "message": result.message,
        "steps": steps,
        "rejected": int(result.solver.rejected_steps),
        "integration_s": float(result.solver.run_s),
        "compile_s": float(result.solver.compile_s),
        "samples": int(len(tg)),
        "t_final_gap_times": float(tg[-1]),
        "t_end_gap_times": float(setup.stop.t_end / setup.gap_time),
        "elastic_time_gap_times": Ls**2,
        "late_after_gap_times": skip,
        "sign_changes": counts,
        "h_f_overshoot": over_h if over_h > OVERSHOOT_TOL else 0.0,
        "u_c_overshoot_late": over_u if over_u > OVERSHOOT_TOL else 0.0,
        "h_f_start_over_hstar": float(s["h_f"][0] / ref.h),
        "h_f_min_over_hstar": float(np.min(s["h_f"]) / ref.h),
        "h_f_max_over_hstar": float(np.max(s["h_f"]) / ref.h),
        "t_h_f_min_gap_times": float(tg[int(np.argmin(s["h_f"]))]),
        "min_film_over_hstar": float(np.min(s["min_gap"]) / ref.h),
        "min_film_start_over_hstar": float(s["min_gap"][0] / ref.h),
        "spatial_error_max": float(np.max(s["spatial_error"])),
        "t_min_film_gap_times": float(tg[int(np.argmin(s["min_gap"]))]),
        "u_c_start_over_final": float(s["u_c"][0] / uF),
        "u_c_max_over_final": float(np.max(s["u_c"]) / uF),
        "omega_extreme_over_final": float(s["omega"][int(np.argmax(np.abs(s["omega"])))] / w_scale),
        "final": {
            "h_f_over_hstar": hF / ref.h,
            "u_c_over_ustar": uF / ref.u,
            "a_omega_over_u_c": wF * p.cylinder.radius / uF,
            "rel_diff_h_f_direct": steady.rel_diff_h_f_direct,
            "steady_measure": float(s["steady_measure"][-1]),
        },
        "relaxation_time_gap_times": _relaxation(s["t"], s["h_f"], T),
        "verdict": verdict(counts, over_h, str(result.status), steps),
        "warnings": list(result.warnings),
    }
    traj = {"t": tg, "h": s["h_f"] / hF, "u": s["u_c"] / uF, "w": s["omega"] / w_scale}
    return rec, traj


def _relaxation(t, h, T):
    r = relaxation_time(t, h) if abs(h[-1]) > 0 else None
    return None if r is None else r / T


_JACOBIAN: dict = {}


def slow_modes(result, count: int = 6) -> dict:
    """The slowest eigenvalues (units 1/gap time) of d(rhs)/dy at the run's final state, loads at their end values
    (the travelled distance and the angle are neutral and left out), and the least damped oscillatory one among
    them: its amplitude falls by exp(-2 pi |Re|/|Im|) per period."""
    import equinox as eqx
    import jax

    setup = result.setup
    if "f" not in _JACOBIAN:
        _JACOBIAN["f"] = eqx.filter_jit(jax.jacfwd(lambda system, y: system.rhs(1e12, y), argnums=1))
    y = np.concatenate([result.pressure[-1] / setup.ref.p, [result.series["h_f"][-1] / setup.ref.h, 0.0, 0.0]])
    k = setup.system.n_nodes + 1  # pressures and gap; the rates do not depend on the distance or the angle
    J = np.asarray(_JACOBIAN["f"](setup.system, jax.numpy.asarray(y)))[:k, :k]
    ev = np.linalg.eigvals(J) * setup.gap_time
    ev = ev[np.argsort(np.abs(ev.real))][:count]
    pairs = ev[np.abs(ev.imag) > 1e-9 * np.abs(ev.real)]
    least = pairs[np.argmax(np.abs(pairs.imag) / np.abs(pairs.real))] if len(pairs) else None
    return {
        "Lambda_star": float(setup.ref.Lambda),
        "grid_n": int(setup.grid.n),
        "from_run": os.path.splitext(os.path.basename(result.path))[0],
        "slowest_per_gap_time": [[float(e.real), float(e.imag)] for e in ev],
        "slowest_is_real": bool(abs(ev[0].imag) <= 1e-9 * abs(ev[0].real)),
        "least_damped_pair": None if least is None else [float(least.real), float(abs(least.imag))],
        "least_damped_decay_per_period": None
        if least is None
        else float(math.exp(-2 * math.pi * abs(least.real) / abs(least.imag))),
    }


@contextlib.contextmanager
def shared_steady_solves():
    """`run` ends with the direct steady solve of its parameters (costly: soft layers search the whole continuation
    path before NoSteadyState). Within this context that solve is done once per parameter set: the scan's runs
    that differ only in their run settings share it."""
    from ..models import steady

    original, cache = steady.steady_state, {}

    def once(params, n=None):
        key = (tuple(sorted(params.flat().items())), n)
        if key not in cache:
            try:
                cache[key] = (original(params, n), None)
            except (NoSteadyState, NonConvergence) as e:
                cache[key] = (None, e)
        value, error = cache[key]
        if error is not None:
            raise error
        return value

    steady.steady_state = once
    try:
        yield
    finally:
        steady.steady_state = original


# ---------------------------------------------------------------------------------------------- the scan


def _run(text, directory, name, log):
    sc = load_text(text, directory, name)
    t0 = time.perf_counter()
    r = simulation.run(sc, out_path=os.path.join(directory, name + ".h5"))
    rec, traj = analyse(r)
    rec["name"], rec["wall_s"] = name, time.perf_counter() - t0
    _say(rec, log)
    return r, rec, traj


def _label(lam) -> str:
    return lam.split("_")[0] if isinstance(lam, str) else f"{lam:g}"


def _say(rec, log):
    c = rec["sign_changes"]
    log(
        f"  {rec['name']:<38} {rec['status']:<8} {rec['t_final_gap_times']:8.3g} tg  late dh {c['dh_f_dt']['late']} "
        f"du {c['du_c_dt']['late']} dW {c['domega_dt']['late']} (all {c['dh_f_dt']['all']} {c['du_c_dt']['all']} "
        f"{c['domega_dt']['all']})  over_h {rec['h_f_overshoot']:.2g}  h_f min {rec['h_f_min_over_hstar']:.3g} "
        f"film min {rec['min_film_over_hstar']:.3g}  final {rec['final']['h_f_over_hstar']:.4g} h*  "
        f"{rec['verdict']}  ({rec['wall_s']:.1f} s)"
    )


def scan(lambdas=LAMBDAS, gaps=GAPS, kinds=KINDS, restarts=RESTART_LAMBDAS, checks=True, log=print) -> dict:
    """Run the scan. Returns {'records', 'modes', 'checks', 'trajectories'}: one record per run (`analyse`), the
    slow eigenvalues per Lambda* (`slow_modes`), the checks of `refine`, and the trajectories by record name."""
    records, modes, trajectories = [], [], {}
    with tempfile.TemporaryDirectory(prefix="transient-oscillations-") as d, shared_steady_solves():
        for lam in lambdas:
            log(f"Lambda* = {lambda_star(lam):.4g} (grid n = {grid_n(lam)})")
            points: list = [(k, g, None) for k in kinds for g in gaps]
            if "rest" in kinds:
                points.append(("rest", min(gaps), SLOW_RAMP))
            steady_file = None
            for kind, gap, ramp in points:
                name = f"L{_label(lam)}_{kind}_g{gap:g}" + (f"_ramp{ramp:g}" if ramp else "")
                r, rec, traj = _run(scenario_text(lam, kind=kind, gap=gap, ramp=ramp), d, name, log)
                rec["lam"] = lam
                records.append(rec)
                trajectories[name] = traj
                if steady_file is None and rec["status"] == "steady":
                    steady_file = r.path
                    modes.append(slow_modes(r))
            if lam in restarts and steady_file is not None:
                records += _incline_steps(lam, steady_file, d, trajectories, log)
        checks = refine(records, d, modes, log) if checks else []
    return {"records": records, "modes": modes, "checks": checks, "trajectories": trajectories}


def _incline_steps(lam, steady_file, d, trajectories, log) -> list:
    """A change of slope under a sliding steady state (the one way to start a run at a speed that is not the one
    its loads give): 10 -> STEP_ANGLE degrees from `steady_file`, and STEP_ANGLE -> 10 from a run relaxed at
    STEP_ANGLE on the same layer; the loads change over the default ramp (0.05 gap times)."""
    layer = layer_for(lam)
    src = scenario_text(lam, kind="rigid_pressure", gap=1.0, angle_deg=STEP_ANGLE, layer=layer)
    r0 = simulation.run(load_text(src, d, f"src_{_label(lam)}"), out_path=os.path.join(d, f"src_{_label(lam)}.h5"))
    out = []
    for a0, a1, start in ((10.0, STEP_ANGLE, steady_file), (STEP_ANGLE, 10.0, r0.path)):
        name = f"L{_label(lam)}_incline{a0:g}to{a1:g}"
        text = scenario_text(lam, kind="restart", angle_deg=a1, layer=layer, restart=start)
        _, rec, traj = _run(text, d, name, log)
        rec.update(lam=lam, step_from_angle_deg=a0, step_from_status=str(r0.status) if a0 != 10.0 else "steady")
        out.append(rec)
        trajectories[name] = traj
    return out


def check_grid(n: int) -> int:
    """The grid of a grid check: twice the run's, or CHECK_N_SOFT for runs already on the soft layers' n = 128
    (above n = 128 a step costs about 20 times more on this project's 2-core machine)."""
    return 2 * n if n < 128 else CHECK_N_SOFT


def refine(records: list, directory: str, modes: list | None = None, log=print) -> list:
    """Rerun, per Lambda*, the run with the most late sign changes of dh_f/dt and du_c/dt (ties: dOmega/dt, then
    the overshoot), the run with the most sign changes over the whole run (the elastic transient included) if it
    is another, and every oscillating run, on the grid `check_grid` and at rtol REFINE_RTOL. The check records
    carry what changed; the slow eigenvalues of a steady grid check are added to `modes`."""

    def late(r):
        c = r["sign_changes"]
        return (c["dh_f_dt"]["late"] + c["du_c_dt"]["late"], c["domega_dt"]["late"], r["h_f_overshoot"])

    def whole(r):
        return sum(r["sign_changes"][k]["all"] for k in ("dh_f_dt", "du_c_dt", "domega_dt"))

    pool = [r for r in records if r["kind"] != "restart" and r["verdict"] != "start_contact"]
    todo = []
    for Ls in dict.fromkeys(r["Lambda_star"] for r in pool):
        mine = [r for r in pool if r["Lambda_star"] == Ls]
        for r in (max(mine, key=late), max(mine, key=whole)):
            if r not in todo:
                todo.append(r)
    todo += [r for r in pool if r["verdict"] == "oscillation" and r not in todo]
    log(f"checks: another grid, and rtol {REFINE_RTOL:g}")
    out = []
    for rec in todo:
        ramp = rec["ramp_gap_times"] if rec["kind"] == "rest" else None
        n0 = rec["grid_n"]
        for label, n, rtol in ((f"n{check_grid(n0)}", check_grid(n0), rec["rtol"]), ("rtol", n0, REFINE_RTOL)):
            text = scenario_text(rec["lam"], kind=rec["kind"], gap=rec["gap_over_steady"], ramp=ramp, n=n, rtol=rtol)
            r, c, _ = _run(text, directory, f"{rec['name']}_{label}", log)
            c.update(lam=rec["lam"], check_of=rec["name"], check=label, differences=_compare(rec, c))
            out.append(c)
            done = {(m["Lambda_star"], m["grid_n"]) for m in modes} if modes is not None else set()
            if modes is not None and c["status"] == "steady" and (c["Lambda_star"], n) not in done:
                modes.append(slow_modes(r))
    return out


def _compare(a: dict, b: dict) -> dict:
    """What changed between a run (a) and its check (b)."""
    return {
        "sign_changes": {
            k: {w: [a["sign_changes"][k][w], b["sign_changes"][k][w]] for w in ("late", "all")}
            for k in ("dh_f_dt", "du_c_dt", "domega_dt")
        },
        "h_f_overshoot": [a["h_f_overshoot"], b["h_f_overshoot"]],
        "h_f_min_rel": b["h_f_min_over_hstar"] / a["h_f_min_over_hstar"] - 1.0,
        "omega_extreme_rel": b["omega_extreme_over_final"] / a["omega_extreme_over_final"] - 1.0,
        "min_film_rel": b["min_film_over_hstar"] / a["min_film_over_hstar"] - 1.0,
        "final_h_f_rel": b["final"]["h_f_over_hstar"] / a["final"]["h_f_over_hstar"] - 1.0,
        "verdict": [a["verdict"], b["verdict"]],
    }


# ---------------------------------------------------------------------------------------------- figure


def figure(result: dict, path: str, lambdas=FIGURE_LAMBDAS) -> str:
    """h_f/h_f,final, u_c/u_c,final and Omega/Omega_final against t/(gap time), one column per Lambda*: the five
    initial gaps (colour), rigid-pressure (solid) and rest (dashed) starts; skipped runs (no film at t = 0) are
    listed in the panel."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    recs = [r for r in result["records"] if r["kind"] in KINDS and r["ramp_gap_times"] < SLOW_RAMP]
    cols = [lam for lam in lambdas if any(r["lam"] == lam for r in recs)]
    gaps = sorted({r["gap_over_steady"] for r in recs})
    colours = dict(zip(gaps, plt.cm.viridis(np.linspace(0.0, 0.9, len(gaps)))))
    fig, axes = plt.subplots(3, len(cols), figsize=(4.2 * len(cols), 9.5), sharex="col", squeeze=False)
    rows = (
        ("h", r"$h_f / h_{f,\mathrm{final}}$"),
        ("u", r"$u_c / u_{c,\mathrm{final}}$"),
        ("w", r"$\Omega / \Omega_\mathrm{final}$"),
    )
    for j, lam in enumerate(cols):
        mine = [r for r in recs if r["lam"] == lam]
        skipped = []
        for r in mine:
            tr = result["trajectories"][r["name"]]
            if r["verdict"] == "start_contact" or len(tr["t"]) < 3:
                skipped.append(f"{r['kind']} {r['gap_over_steady']:g}")
                continue
            ok = tr["t"] > 0
            for i, (key, _) in enumerate(rows):
                axes[i, j].plot(
                    tr["t"][ok],
                    tr[key][ok],
                    color=colours[r["gap_over_steady"]],
                    ls="-" if r["kind"] == "rigid_pressure" else "--",
                    lw=1.3,
                )
        Ls = mine[0]["Lambda_star"]
        settled = [r for r in mine if r["status"] == "steady"] or mine
        final = settled[0]["final"]["h_f_over_hstar"]
        crosses = any(np.min(result["trajectories"][r["name"]]["h"]) <= 0 for r in settled)
        axes[0, j].set_title(rf"$\Lambda^* = {Ls:.3g}$ ($h_{{f,\mathrm{{final}}}} = {final:.3g}\,h^*$)", fontsize=11)
        for i in range(3):
            ax = axes[i, j]
            ax.set_xscale("log")
            ax.axhline(1.0, color="0.5", lw=0.7, zorder=0)
            ax.axvline(Ls**2, color="0.7", lw=0.7, ls=":", zorder=0)
            ax.grid(alpha=0.25)
        axes[2, j].set_yscale("symlog", linthresh=1.0)
        if crosses:  # h_f passes through 0 (the cylinder's lowest point below the undeformed surface)
            axes[0, j].set_yscale("symlog", linthresh=0.1)
        else:
            axes[0, j].set_yscale("log")
        if skipped:
            axes[0, j].text(
                0.03,
                0.03,
                "no film at t = 0 (not run):\n" + "\n".join(skipped),
                transform=axes[0, j].transAxes,
                fontsize=8,
                va="bottom",
            )
        axes[2, j].set_xlabel("t / gap time")
    for i, (_, label) in enumerate(rows):
        axes[i, 0].set_ylabel(label)
    handles = [plt.Line2D([], [], color=colours[g], label=f"$h_f(0) = {g:g}\\,h^*$") for g in gaps]
    handles += [
        plt.Line2D([], [], color="k", ls="-", label="rigid-wall pressure start"),
        plt.Line2D([], [], color="k", ls="--", label="rest start (load ramp 0.05 gap times)"),
        plt.Line2D([], [], color="0.7", ls=":", label="elastic time"),
    ]
    fig.legend(handles=handles, loc="lower center", ncol=4, fontsize=9, frameon=False)
    fig.suptitle(
        "Full transient model (Winkler layer, torque-free): relaxation from five gaps and two starts", fontsize=12
    )
    fig.tight_layout(rect=(0, 0.06, 1, 0.97))
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


# ---------------------------------------------------------------------------------------------- main


def _jsonable(result: dict, command: str, wall: float) -> dict:
    strip = lambda r: {k: v for k, v in r.items() if k != "lam"} | {"base": base_file(r["lam"])}  # noqa: E731
    return {
        "command": command,
        "wall_s": wall,
        "settings": {
            "gaps_over_steady": list(GAPS),
            "kinds": list(KINDS),
            "slow_ramp_gap_times": SLOW_RAMP,
            "incline_step_deg": [10.0, STEP_ANGLE],
            "angle": f"10 degrees, or lower where h* > {MAX_HSTAR_OVER_RADIUS:g} a (angle_for)",
            "samples": SAMPLES,
            "t_end": f"{T_END:g} x max(gap time, elastic time)",
            "late": f"t > max({SKIP_ELASTIC_TIMES:g} elastic times, load ramp)",
            "rate_tol": RATE_TOL,
            "overshoot_tol": OVERSHOOT_TOL,
            "oscillation": f">= {OSCILLATION_CHANGES} late sign changes of dh_f/dt or du_c/dt",
            "check_rtol": REFINE_RTOL,
            "check_grid": f"2n, or {CHECK_N_SOFT} for runs on n = 128",
            "units": "times in gap times t_r/Lambda* (elastic time = Lambda*^2 gap times); gaps in h* (closed form)",
        },
        "records": [strip(r) for r in result["records"]],
        "slow_modes": result["modes"],
        "checks": [strip(r) for r in result["checks"]],
    }


def main(argv=None) -> int:
    """Run the scan, write outputs/oscillation_scan.json and outputs/figures/oscillation_scan.png."""
    ap = argparse.ArgumentParser(prog="python -m transient.studies.oscillations", description=__doc__.split("\n")[0])
    ap.add_argument("-o", "--out", default="outputs", help="folder for the json (the png goes to OUT/figures)")
    ap.add_argument("--quick", action="store_true", help="two compliances, two gaps, one incline step (smoke test)")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    if args.quick:
        result = scan(lambdas=(FAMILY, 1.5), gaps=(0.5, 3.0), restarts=(FAMILY,))
    else:
        result = scan()
    command = "python -m transient.studies.oscillations" + (" --quick" if args.quick else "")
    data = _jsonable(result, command, time.perf_counter() - t0)
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "oscillation_scan.json")
    with open(path, "w") as f:
        json.dump(data, f, indent=1, default=json_default)
    png = figure(result, os.path.join(args.out, "figures", "oscillation_scan.png"))
    print(f"wrote {path} and {png} ({data['wall_s']:.0f} s)")
    return 0


if __name__ == "__main__":
    from transient.process import configure

    configure()  # as the `transient` command does for its process
    raise SystemExit(main())
