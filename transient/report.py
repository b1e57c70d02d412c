"""The text the verbs print: one function per report, from results to lines (no printing, no I/O, no JAX).

`steady_lines` (`transient steady`), `relaxed_lines` (its relaxation fallback), `run_lines` (`transient run`, one
scenario), `inspect_lines` (`transient inspect`); units in every row's label.
"""

from __future__ import annotations


def no_closed_form(Lambda_star: float, law: str) -> str:
    """Why no closed form is shown (`closed_forms.closed_form_applies`): the expansion's range or the stand-in law."""
    from .physics.closed_forms import CLOSED_FORM_MAX_LAMBDA

    if Lambda_star > CLOSED_FORM_MAX_LAMBDA:
        why = f"Lambda* = {Lambda_star:.3g} > {CLOSED_FORM_MAX_LAMBDA:g}: beyond the small-compliance expansion"
    else:
        why = f"the {law} law's closed form stands in for a layer that law does not describe"
    return f"closed form: none applies ({why})"


def closed_label(law: str, wall_law: str) -> str:
    """The closed-form column's head, naming the thin law whose closed form stands in for the exact layer's."""
    return "closed form" if law == wall_law else f"{law} form"


def steady_lines(scenario, s, out: dict) -> list[str]:
    """A direct steady state `s` of `scenario` beside its closed form (`out`: `s.as_dict()` with `wall_s`)."""
    d = s.relative_differences
    lam = f"{s.Lambda:.6g}" if s.Lambda is not None else "undefined (h_f <= 0)"
    lines = [
        f"{scenario.path}: buoyancy-driven steady state (Lambda = {lam}, Lambda* = {s.closed.Lambda_star:.6g})",
        f"  wall law {scenario.parameters.wall_law}: {scenario.parameters.wall_law_reason}",
    ]
    applies = out["closed_form_applies"]
    lines.append(
        f"  {'':8s} {'numerical':>14s} {closed_label(s.closed.law, s.parameters.wall_law):>14s} {'rel. diff':>11s}"
    )
    for name, unit, num, closed in (
        ("u_c", "m/s", s.u_c, s.closed.u_c),
        ("h_f", "m", s.h_f, s.closed.h_f),
        ("omega", "rad/s", s.omega, s.closed.omega),
    ):
        tail = f"{closed:14.8e} {d[name]:+11.3e}" if applies else f"{'n/a':>14s} {'':11s}"
        lines.append(f"  {name + ' [' + unit + ']':14s} {num:14.8e} {tail}")
    lines.append(
        f"  h_min [m]      {s.h_min:14.8e}  (the thinnest film; h_f is the lowest point's height above the undeformed surface)"
    )
    lines.append(f"  half-width [m] {s.half_width:14.8e}  (where the film is thinner than 2 h_min)")
    if not applies:
        lines.append(f"  {no_closed_form(s.closed.Lambda_star, s.closed.law)}")
    lines.append(
        f"  a Omega/u_c = {s.beta:.6e}; solved in {out['wall_s']:.2f} s ({s.iterations} Newton iterations, n = {s.n}, "
        f"{s.method} scales)"
    )
    return lines


def relaxed_lines(scenario, out: dict, ok: bool, message: str) -> list[str]:
    """The steady state found by relaxation (`out`: the record `transient steady --json` prints for it)."""
    how = "relaxed to its steady state" if ok else f"did not reach a steady state ({message})"
    lines = [
        f"{scenario.path}: buoyancy-driven steady state by relaxation: {how} at t = {out['t_final']:.6g} s",
        f"  wall law {scenario.parameters.wall_law}: {scenario.parameters.wall_law_reason}",
    ]
    for name, unit in (("u_c", "m/s"), ("h_f", "m"), ("h_min", "m"), ("omega", "rad/s")):
        lines.append(f"  {name + ' [' + unit + ']':14s} {out[name]:14.8e}")
    lines.append(
        f"  steady measure {out['steady_measure']:.3g}; {out['steps']} steps on spectral n = {out['grid_n']}; "
        f"{out['wall_s']:.2f} s in all"
    )
    newton = out.get("newton_from_relaxation")
    if newton is not None:
        lines.append(
            f"  then Newton from its state, in {newton['method']} scales (n = {newton['grid_n']}): u_c {newton['u_c']:.8e} "
            f"m/s, h_f {newton['h_f']:.8e} m, h_min {newton['h_min']:.8e} m, omega {newton['omega']:.8e} rad/s; "
            f"half-width {newton['contact_half_width']:.8e} m; the relaxation's differences: "
            + ", ".join(f"{k} {v:+.2g}" for k, v in out["newton_agreement"].items())
        )
    elif out.get("newton_error"):
        lines.append(f"  Newton from its state failed too: {out['newton_error']}")
    return lines


def run_lines(path, r) -> list[str]:
    """A run's outcome (`simulation.RunResult`): status, model, grid, solver, and the final state beside the direct
    steady state and the closed form where they apply."""
    s, sv = r.steady, r.solver
    lines = [
        f"{path} -> {r.path}",
        f"  status: {r.status} ({r.message}) at t = {s.t_final:.6g} s",
        f"  model: {r.setup.plan.model} ({r.setup.plan.choice.reason})",
        f"  solver: {sv.steps} steps ({sv.rejected_steps} rejected); compile {sv.compile_s:.2f} s, run {sv.run_s:.2f} s",
    ]
    if r.setup.plan.model == "full":
        lines.insert(3, f"  grid: {r.setup.grid.kind} n = {r.setup.grid.n} ({r.setup.plan.grid_reason})")
    if s.u_c_closed is None:
        lines.append(f"  final: u_c = {s.u_c:.6e} m/s, h_f = {s.h_f:.6e} m, omega = {s.omega:.6e} rad/s")
        return lines
    direct = s.u_c_direct is not None
    lines.append(
        f"  {'':14s} {'final':>14s}"
        + (f" {'direct Newton':>14s} {'rel. diff':>10s}" if direct else "")
        + f" {closed_label(s.closed_form_law, r.setup.scenario.parameters.wall_law):>14s} {'rel. diff':>10s}"
    )
    applies = s.closed_form_applies is not False
    for k, unit in (("u_c", "m/s"), ("h_f", "m"), ("omega", "rad/s")):
        row = f"  {k + ' [' + unit + ']':14s} {getattr(s, k):14.8e}"
        if direct:
            row += f" {getattr(s, k + '_direct'):14.8e} {getattr(s, 'rel_diff_' + k + '_direct'):+10.2e}"
        closed, diff = getattr(s, k + "_closed"), getattr(s, "rel_diff_" + k)
        row += f" {closed:14.8e} {diff:+10.2e}" if applies else f" {'n/a':>14s}"
        lines.append(row)
    thinnest = f"  h_min [m]      {s.h_min:14.8e}" + (f" {s.h_min_direct:14.8e}" if direct else "")
    lines.append(thinnest + "  (the thinnest film)")
    if direct and s.contact_half_width_direct is not None:
        lines.append(
            f"  half-width [m] {'':14s} {s.contact_half_width_direct:14.8e}  (where the film is thinner than "
            f"2 h_min; the direct solve in {s.direct_method} scales)"
        )
    lam = (
        f"{s.Lambda:.6g}"
        if s.Lambda is not None
        else "undefined (h_f <= 0: the cylinder is below the undeformed surface)"
    )
    lines.append(f"  Lambda = {lam} (closed-form Lambda* = {s.Lambda_star:.6g})")
    if not applies:
        lines.append(f"  {no_closed_form(s.Lambda_star, s.closed_form_law)}")
    p = r.setup.scenario.parameters
    lines.append(f"  wall law {p.wall_law}: {p.wall_law_reason}")
    return lines


def inspect_lines(file: str, tr, a: dict) -> list[str]:
    """A trajectory file's summary: `tr` as `io.storage.load` reads it, `a` its `post.analysis.analyse`."""
    from .integration.methods import find

    lines = [
        f"{file}: {a['status']} ({a['message']}); {a['samples']} samples to t = {a['t_final_s']:.6g} s",
        f"  scenario: {tr.attrs.get('scenario_path', '')} (resolved text in the file's 'scenario' attribute)",
        "  parameters: "
        + ", ".join(
            f"{k} = {v:g}" if not isinstance(v, str) else f"{k} = {v}" for k, v in tr.parameters.flat().items()
        ),
        f"  wall law: {tr.parameters.wall_law} ({tr.parameters.wall_law_reason})",
    ]
    if "model" in tr.attrs:
        lines.append(f"  model: {tr.attrs['model']} ({tr.attrs.get('model_reason', '')})")
    s, f = (tr.steady.as_dict() if tr.steady is not None else {}), a["final"]
    applies = s.get("closed_form_applies", True)
    for k, unit in (("u_c", "m/s"), ("h_f", "m"), ("omega", "rad/s")):
        row = f"  {k:6s} final {f[k]:.8e} {unit}"
        if f"{k}_direct" in s:
            row += f"; direct Newton {s[k + '_direct']:.8e} ({s['rel_diff_' + k + '_direct']:+.2e})"
        if f"{k}_closed" in s and applies:
            row += f"; closed form {s[k + '_closed']:.8e} ({s['rel_diff_' + k]:+.2e})"
        lines.append(row)
    if "h_min" in s:
        row = f"  h_min  final {s['h_min']:.8e} m (the thinnest film; the run's, read between its nodes)"
        if s.get("h_min_direct") is not None:
            row += f"; direct Newton {s['h_min_direct']:.8e}"
        lines.append(row)
    if s.get("contact_half_width_direct") is not None:
        lines.append(
            f"  half-width {s['contact_half_width_direct']:.8e} m (where the film is thinner than 2 h_min; the direct "
            f"solve in {s.get('direct_method')} scales)"
        )
    if "u_c_closed" in s and not applies:
        lines.append(f"  {no_closed_form(s['Lambda_star'], s['closed_form_law'])}")
    d = a["steady_detection"]
    lines.append(
        f"  steady: {'reached' if d['reached'] else 'not reached'}; criterion {d['criterion']}, final value {d['final_measure']:.2e}"
    )
    if a.get("relaxation_time_s"):
        rt = a["relaxation_time_s"]
        lines.append(
            "  late relaxation time: " + ", ".join(f"{k} {v:.4g} s" if v else f"{k} n/a" for k, v in rt.items())
        )
    if a.get("spin_peak"):
        sp = a["spin_peak"]
        lines.append(f"  spin peak: omega = {sp['omega']:.4e} rad/s at t = {sp['t_s']:.4g} s")
    sv = a["solver"]
    method = find(str(sv.get("method", "")))
    rf = f" (root finder {sv.get('root_finder')})" if method is not None and method.root_finder else ""
    grid = (
        f"{sv.get('discretisation', 'spectral')} n = {sv.get('grid_n')}"
        if sv.get("model", "full") in ("full", "film")
        else f"no grid ({sv.get('model')} model)"
    )
    lines.append(
        f"  solver: {sv.get('method')}{rf}, {grid}, rtol {sv.get('rtol')}, atol {sv.get('atol')}, "
        f"{sv.get('steps')} steps ({sv.get('rejected_steps')} rejected), compile {sv.get('compile_s', 0):.2f} s, run {sv.get('run_s', 0):.2f} s"
    )
    lines.append(
        "  validity: "
        + ", ".join(f"{k} = {v['value']:.3g}" + (" (!)" if v["violated"] else "") for k, v in a["validity"].items())
    )
    lines += [f"  warning: {w}" for w in a["warnings"]]
    lines += [f"  note: {note}" for note in a["notes"]]
    return lines


def bench_lines(r: dict) -> list[str]:
    """`transient bench`'s summary of its result `r` (`studies.bench.bench`): each run, the times to 1e-6, the
    ratios, the Pareto check and the start-up."""
    lines = [
        r["case"],
        f"{'name':16s} {'rtol':>8s} {'status':>12s} {'error':>10s} {'total err':>10s} {'wall [s]':>9s} {'compile [s]':>11s}",
    ]
    for row in r["rows"]:
        if "rtol" not in row:
            lines.append(f"{row['name']:16s} {row['status']}")
            continue
        err, tot = (f"{row[k]:.2e}" if row.get(k) is not None else "-" for k in ("error", "total_error"))
        lines.append(
            f"{row['name']:16s} {row['rtol']:8.0e} {row['status'][:12]:>12s} {err:>10s} {tot:>10s} {row['wall_s']:9.3f} "
            f"{row['compile_s']:11.2f}"
        )
    lines.append("wall time to 1e-6 error: " + ", ".join(f"{k} {v:.3g} s" for k, v in r["time_at_1e-6"].items()))
    lines.append(
        f"ratios (above 1: the default is faster; medians of {r['repeats']} runs, spread in brackets): "
        + ", ".join(
            f"{k} {v:.3g}" + (" [{:.3g}, {:.3g}]".format(*r["ratio_spread"][k]) if k in r["ratio_spread"] else "")
            for k, v in r["ratios"].items()
        )
    )
    dom = r["pareto_dominated_default_points"]
    beaten = "; ".join(
        f"rtol {d['rtol']:g} ({d['error']:.2e} in {d['wall_s']:.3f} s) beaten by {d['beaten_by']} ({d['its_error']:.2e} in "
        f"{d['its_wall_s']:.3f} s)"
        for d in dom
    )
    lines.append(
        "default on the Pareto front (total error against wall time)" + (": yes" if not dom else f", except: {beaten}")
    )
    su = r["start_up"]
    lines.append(
        f"'transient run' on the default scenario, fresh cache: first process compile {su['compile_s_first_process']:.2f} s "
        f"(wall {su['wall_s_first_process']:.2f} s), second process compile {su['compile_s_second_process']:.2f} s "
        f"(wall {su['wall_s_second_process']:.2f} s)"
    )
    return lines


__all__ = [
    "bench_lines",
    "closed_label",
    "inspect_lines",
    "no_closed_form",
    "relaxed_lines",
    "run_lines",
    "steady_lines",
]
