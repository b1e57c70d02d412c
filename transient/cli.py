"""The `transient` command. Thin: parsing, printing and exit codes; the work is elsewhere.

Exit codes (`EXIT_CODES`): 0 success, 1 the computation failed or was interrupted, 2 bad input, 3 an internal error.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time


def _steady(args) -> int:
    from . import report
    from .errors import NonConvergence, NoSteadyState
    from .integration import interrupts
    from .io.scenario import load, unused_settings
    from .physics import laws
    from .simulation import Relaxed, steady

    def relaxing(e):
        print(f"transient steady: the direct Newton solve failed ({e}); relaxing instead", file=sys.stderr)

    interrupts.stage("jax")
    scenario = load(args.scenario)
    t0 = time.perf_counter()
    try:
        s = steady(scenario, on_relax=relaxing)
    except (NoSteadyState, NonConvergence) as e:
        print(f"transient steady: {e}", file=sys.stderr)
        return 1
    if isinstance(s, Relaxed):
        if s.run.status == "interrupted":  # the command's interrupt (`main`): its name and exit code, no state printed
            raise KeyboardInterrupt
        out = s.as_dict() | {"wall_s": time.perf_counter() - t0}
        lines = report.relaxed_lines(scenario, out, s.succeeded, s.run.message)
        print(json.dumps(out, indent=2) if args.json else "\n".join(lines))
        return 0 if s.succeeded else 1
    for w in unused_settings(scenario, verb="steady"):
        print(f"transient steady: warning: {w}", file=sys.stderr)
    if s.wall_law_error > laws.LAW_TOLERANCE:
        print(
            f"transient steady: warning: the {s.parameters.wall_law} law is {s.wall_law_error:.3g} from the exact elastic "
            f"layer at this gap (tolerance {laws.LAW_TOLERANCE:g}): outside its validity",
            file=sys.stderr,
        )
    out = s.as_dict()
    out["wall_s"] = time.perf_counter() - t0
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print("\n".join(report.steady_lines(scenario, s, out)))
    return 0


def _run(args) -> int:
    from . import report
    from .integration import interrupts
    from .io.scenario import load, unused_settings
    from .simulation import run

    interrupts.stage("jax")

    if args.output and len(args.scenarios) > 1:
        print(
            "transient run: -o/--output takes one scenario; give one, or set output.path in each file", file=sys.stderr
        )
        return 2
    if args.steady_only:  # the direct steady solve, not a transient: what `transient steady` does, per scenario
        codes = [_steady(argparse.Namespace(scenario=path, json=False)) for path in args.scenarios]
        return max(codes)
    scenarios = [load(path) for path in args.scenarios]  # all validated before any runs
    _check_outputs(scenarios, args.output)
    for sc in scenarios:
        for w in unused_settings(sc):
            print(f"transient run: {sc.path}: warning: {w}", file=sys.stderr)
        if sc.initial.kind == "restart":  # what its file is (a killed run's, another scenario's), before the run
            from .simulation.plans import plan

            for w in plan(sc, args.output).notices:
                print(f"transient run: {sc.path}: warning: {w}", file=sys.stderr)
    code = 0
    for k, sc in enumerate(scenarios):
        if interrupts.requested():
            raise KeyboardInterrupt
        result = run(sc, out_path=args.output, quiet=args.quiet, replace=args.replace)
        print("\n".join(report.run_lines(sc.path, result)))
        for w in result.warnings:
            print(f"  warning: {w}")
        if result.note:
            print(f"  note: {result.note}")
        interrupts.stage("report")
        if interrupts.requested():  # a signal after the run had ended: its result stands, the rest is not run
            left = len(scenarios) - k - 1
            print(
                f"transient run: interrupted by {interrupts.signal_name()} after {sc.path} ended {result.status} "
                f"(its result is kept){f'; {left} scenario(s) after it not run' if left else ''}",
                file=sys.stderr,
            )
            return interrupts.exit_code()
        if not result.status.succeeded:
            code = 1
    return code


def _check_outputs(scenarios, out: str | None) -> dict:
    """Every scenario's output path checked (before any run), and no two runs of one command on one file."""
    from .io.output import OutputError, check_output_path
    from .simulation.plans import output_path

    targets: dict = {}
    for sc in scenarios:
        target = os.path.abspath(check_output_path(output_path(sc, out), [i for s in scenarios for i in s.inputs()]))
        if target in targets:
            raise OutputError(
                f"{targets[target]} and {sc.path} would both write {target!r}: set output.path in one of them, "
                "or run them one at a time with -o"
            )
        targets[target] = sc.path
    return targets


def _check(args) -> int:
    from .io.scenario import load, unused_settings
    from .simulation.plans import expected_warnings, plan
    from .sweeps import is_sweep

    sweeps = [path for path in args.scenarios if is_sweep(path)]
    for path in sweeps:
        _check_sweep(path)
    scenarios = [load(path) for path in args.scenarios if path not in sweeps]
    _check_outputs(scenarios, None)
    for path, sc in zip([p for p in args.scenarios if p not in sweeps], scenarios):
        setup = plan(sc)  # everything a run validates, without JAX
        for w in unused_settings(sc) + setup.notices + expected_warnings(setup):
            print(f"{path}: warning: {w}")
        p, r = sc.parameters, setup.ref
        kind = "rigid wall" if not p.layer.compliant else f"{p.wall_law} layer, Lambda* = {r.Lambda:.4g}"
        print(
            f"{path}: valid ({kind}; scene {sc.scene.kind}; grid n = {setup.grid.n}, X_L = {setup.grid.X_L:g}; "
            f"{len(setup.t_save)} samples to t = {setup.t_save[-1] * r.t:.4g} s; output {setup.out_path})"
        )
        if p.layer.compliant:
            print(f"{path}: wall law {p.wall_law}: {p.wall_law_reason}")
        print(f"{path}: model {setup.model}: {setup.choice.reason}")
    return 0


def _check_sweep(path: str) -> None:
    """A sweep file and each of its points' scenarios, planned (no JAX); the error names the point."""
    from .errors import ScenarioError, TransientError
    from .simulation.plans import plan
    from .sweeps import load as load_sweep_file

    sweep = load_sweep_file(path)
    points = sweep.points
    models: dict = {}
    for i, point in enumerate(points):
        try:
            m = plan(sweep.point_scenario(i, os.devnull)).model
        except TransientError as e:  # the point's name, given below with its values, left out
            why = str(e).removeprefix(f"{sweep.path} point {i}: ")
            raise ScenarioError(f"{path}: point {i} {point}: {why}") from None
        models[m] = models.get(m, 0) + 1
    axes = ", ".join(f"{k} ({len(v)})" for k, v in sweep.axes.items())
    print(
        f"{path}: valid (sweep: {len(points)} points, {sweep.combine} of {axes}; models {models}; output {sweep.out_path})"
    )


def _inspect(args) -> int:
    from . import report
    from .io.storage import json_default, load
    from .post.analysis import analyse

    tr = load(args.file)
    if len(tr.t) == 0:
        print(f"transient inspect: {args.file} holds no saved time (status {tr.status!r})", file=sys.stderr)
        return 2
    a = analyse(tr)
    if args.json:
        a["scenario"] = tr.attrs.get("scenario", "")
        a["parameters"] = tr.parameters.flat()
        print(json.dumps(a, indent=2, default=json_default))
        return 0
    print("\n".join(report.inspect_lines(args.file, tr, a)))
    return 0


def _plot(args) -> int:
    import os

    from .io.storage import load
    from .post.plots import plot_trajectory

    bad = [t for t in args.times or () if not (math.isfinite(t) and t >= 0)]
    if bad:
        print(f"transient plot: --times {bad[0]!r} is invalid: allowed finite times >= 0 [s]", file=sys.stderr)
        return 2
    from .sweeps.table import is_sweep_table

    if is_sweep_table(args.file):
        return _plot_sweep(args)
    tr = load(args.file)
    if len(tr.t) == 0:
        print(f"transient plot: {args.file} holds no saved time (status {tr.status!r})", file=sys.stderr)
        return 2
    name = os.path.splitext(os.path.basename(args.file))[0] + ".png"
    out = args.output or os.path.join(os.path.dirname(args.file), name)
    if os.path.isdir(out) or out.endswith(os.sep):  # a folder, as `figures -o DIR` takes
        out = os.path.join(out, name)
    folder = os.path.dirname(os.path.abspath(out))
    if not os.path.isdir(folder):
        print(f"transient plot: -o/--output = {args.output!r}: folder {folder!r} does not exist", file=sys.stderr)
        return 2
    if not out.lower().endswith(".png"):
        print(
            f"transient plot: -o/--output = {args.output!r}: allowed a .png file or an existing folder", file=sys.stderr
        )
        return 2
    info = plot_trajectory(tr, out, times=args.times)
    if info["left_out"]:  # a file without what the deformation needs: the rest is plotted
        print(
            f"transient plot: warning: {args.file}: the deformation is not drawn: {info['left_out']}", file=sys.stderr
        )
        print(f"{out}: h_f, u_c, omega against time; no deformation ({info['left_out']})")
        return 0
    print(
        f"{out}: h_f, u_c, omega against time; deformation at t = "
        + ", ".join(f"{t:.4g}" for t in info["profile_times"])
        + " s"
    )
    return 0


def _plot_sweep(args) -> int:
    from .sweeps import load_sweep
    from .sweeps.plot import plot_sweep

    out = args.output or os.path.splitext(args.file)[0] + ".png"
    if os.path.isdir(out):
        out = os.path.join(out, os.path.splitext(os.path.basename(args.file))[0] + ".png")
    info = plot_sweep(load_sweep(args.file), out)
    print(f"{out}: u_c, h_f, omega against {', '.join(info['axes'])} ({info['failed']} failed points left out)")
    return 0


def _figures(args) -> int:
    import os

    from .post.plots import WALL_LAW_FIGURE, figure_wall_laws, steady_figures

    if args.models:
        from .studies import hierarchy

        print("\n".join(hierarchy.write(args.output)))
        return 0
    if args.regimes:
        from .studies import regimes

        regimes.write(args.output, progress=lambda line: print(line, file=sys.stderr))
        print(os.path.join(args.output, regimes.FIGURE))
        return 0
    if args.wall_laws:
        os.makedirs(args.output, exist_ok=True)
        figure_wall_laws(os.path.join(args.output, WALL_LAW_FIGURE))
        print(os.path.join(args.output, WALL_LAW_FIGURE))
        return 0
    data = steady_figures(args.output)
    from .io.storage import json_default

    with open(os.path.join(args.output, "figures.json"), "w") as f:  # the data behind the four figures
        json.dump(data, f, indent=1, default=json_default)
    for name in data:
        print(os.path.join(args.output, name))
    return 0


def _bounded_int(flag: str, low: int, high: int):
    """An argparse type: an integer in [low, high], else an error naming the flag, the value and the range."""

    def parse(text: str) -> int:
        try:
            n = int(text)
        except ValueError:
            n = None
        if n is None or not low <= n <= high:
            raise argparse.ArgumentTypeError(f"{flag} = {text!r} is invalid: allowed an integer in [{low}, {high}]")
        return n

    return parse


def _study_json(flag: str, path: str, keys: tuple, what: str) -> dict:
    """A study's earlier result read back (`--from-json`, `--retry`): a SettingError naming the flag, the file and
    what was expected where it is not JSON or lacks the keys the command reads."""
    from .errors import SettingError

    with open(path) as f:
        try:
            r = json.load(f)
        except ValueError as e:
            raise SettingError(flag, path, f"a {what} (not JSON: {e})") from None
    missing = [k for k in keys if not isinstance(r, dict) or k not in r]
    if missing:
        raise SettingError(flag, path, f"a {what} (it lacks {missing})")
    return r


BENCH_KEYS = ("case", "machine", "repeats", "default_method", "lead_by_target_error")
"""What the performance table reads from bench.json (`studies.bench.performance_table`)."""
LABORATORY_KEYS = ("axes", "rows", "solved", "wall_s")
"""What the laboratory table and --retry read from laboratory.json (`studies.laboratory.table`)."""


def _table_from_json(args, what: str, md_name: str, keys: tuple, table, readme_table, begin: str, end: str) -> int:
    """`--from-json`: a study's table from its earlier JSON, written to `md_name` beside it, printed, and with
    `--readme` between the README's marker lines (`readme_table`); nothing is computed."""
    from .studies.readme import replace_block

    r = _study_json("--from-json", args.from_json, keys, what)
    with open(os.path.join(os.path.dirname(args.from_json) or ".", md_name), "w") as f:
        f.write(table(r))
    if args.readme:
        replace_block(args.readme, begin, end, readme_table(r))
    print(table(r), end="")
    return 0


def _bench(args) -> int:
    from . import report
    from .studies import bench as b
    from .studies.readme import replace_block

    if args.from_json:
        table = b.performance_table
        return _table_from_json(
            args, "bench.json of this command", "performance.md", BENCH_KEYS, table, table, b.README_BEGIN, b.README_END
        )
    try:
        import scipy  # noqa: F401
    except ImportError:
        print(
            "transient bench: needs SciPy (and scikit-sundae for SUNDIALS): pip install -e '.[bench]'", file=sys.stderr
        )
        return 2
    r = b.bench(quick=args.quick, outdir=args.output, repeats=args.repeats)
    if args.readme:
        replace_block(args.readme, b.README_BEGIN, b.README_END, b.performance_table(r))
    if args.json:
        from .io.storage import json_default

        keys = (
            "case",
            "machine",
            "ratios",
            "ratio_spread",
            "repeats",
            "compile_s_second_process",
            "start_up",
            "time_at_1e-6",
        )
        print(json.dumps({k: r[k] for k in keys}, default=json_default))
        return 0
    print("\n".join(report.bench_lines(r)))
    print(f"charts and table in {args.output}/")
    return 0


def _not_a_folder(args) -> bool:
    """Whether a study's -o/--output exists and is not a folder (said on stderr: the verb exits 2)."""
    if os.path.exists(args.output) and not os.path.isdir(args.output):
        print(f"transient {args.verb}: -o/--output = {args.output!r} is not a folder", file=sys.stderr)
        return True
    return False


def _check_files(outputs: dict, inputs: tuple) -> None:
    """Before any work: each output file other than a trajectory (flag -> path, None where not asked) must be a file
    name in a folder that can be written, and none of the command's inputs (SettingError naming the flag, the path
    and why)."""
    from .errors import SettingError
    from .io.output import unwritable

    for flag, path in outputs.items():
        if path is None:
            continue
        target = os.path.abspath(path)
        if os.path.isdir(target):
            raise SettingError(flag, path, "a file name, not a folder")
        if any(os.path.exists(p) and os.path.exists(target) and os.path.samefile(p, target) for p in inputs):
            raise SettingError(flag, path, "a file other than the command's inputs (it would overwrite one)")
        folder = os.path.dirname(target)
        if not os.path.isdir(folder):
            raise SettingError(flag, path, f"a file in an existing folder ({folder!r} is not one)")
        why = unwritable(folder)
        if why:
            raise SettingError(flag, path, f"a file in a folder that can be written ({why})")


def _progress_line(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def _stability(args) -> int:
    from .studies.stability import stability_map, summary_lines

    if _not_a_folder(args):
        return 2
    r = stability_map(quick=args.quick, outdir=args.output, progress=_progress_line)
    code = 1 if any(row["class"] == "internal_error" for row in r["rows"] + r["controls"]) else 0
    if args.json:
        from .io.storage import json_default

        keys = ("case", "machine", "grid", "counts", "cases", "wall_s_total")
        print(json.dumps({k: r[k] for k in keys}, default=json_default))
        return code
    print("\n".join(summary_lines(r)))
    print(f"table and chart in {args.output}/ (stability.json, stability.csv, stability.png)")
    return code


def _fit(args) -> int:
    from .fitting import NUMERIC_KEYS, fit, read_data, report
    from .io.output import write_json
    from .io.scenario import load
    from .io.storage import json_default

    _check_files({"-o/--output": args.output, "--figure": args.figure}, (args.data, args.scenario))
    scenario = load(args.scenario)
    data = read_data(args.data, NUMERIC_KEYS)
    progress = None if args.json else _progress_line
    r = fit(data, scenario, args.free, starts=args.starts, seed=args.seed, linear=args.linear, progress=progress)
    record = r.as_dict()
    if args.output:
        write_json(args.output, record, indent=1, default=json_default)
    if args.figure:
        report.figure(r, args.figure)
    if args.json:
        print(json.dumps(record, default=json_default))
    else:
        print("\n".join(report.lines(r)))
        written = [x for x in (args.output, args.figure) if x]
        if written:
            print("written: " + ", ".join(written))
    return 0


def _synthesize(args) -> int:
    from .errors import SettingError
    from .fitting.synthetic import synthesize
    from .io.scenario import load

    _check_files({"-o/--output": args.output}, (args.scenario,))
    scenario = load(args.scenario)
    vary = {}
    for spec in args.vary:
        key, eq, values = spec.partition("=")
        try:
            vary[key.strip()] = [float(v) for v in values.split(",")]
        except ValueError:
            raise SettingError("--vary", spec, "KEY=V1,V2,... (numbers)") from None
        if not eq or not vary[key.strip()]:
            raise SettingError("--vary", spec, "KEY=V1,V2,... (numbers)")
    if args.series is not None and not args.series > 0:
        raise SettingError("--series", args.series, "(0, inf) s")
    if not 0 < args.noise < 1:
        raise SettingError("--noise", args.noise, "(0, 1) (relative; the sigma_ columns must be > 0)")
    rows = synthesize(scenario, vary, args.columns, args.noise, args.seed, args.output, series_s=args.series)
    print(f"{len(rows)} rows written to {args.output}")
    return 0


def _laboratory(args) -> int:
    from .studies import laboratory as lab
    from .studies.readme import replace_block

    def brief(r):
        return lab.table(r, unsolved=False)  # the README's: the unsolved counted, listed in laboratory.md

    if args.from_json:
        return _table_from_json(
            args,
            "laboratory.json of this command",
            "laboratory.md",
            LABORATORY_KEYS,
            lab.table,
            brief,
            lab.README_BEGIN,
            lab.README_END,
        )
    if _not_a_folder(args):
        return 2
    previous = None
    if args.retry:
        previous = _study_json("--retry", args.retry, LABORATORY_KEYS, "laboratory.json of this command")
    r = lab.laboratory_map(quick=args.quick, outdir=args.output, progress=_progress_line, retry=previous)
    if args.readme:
        replace_block(args.readme, lab.README_BEGIN, lab.README_END, brief(r))
    if args.json:
        from .io.storage import json_default

        print(json.dumps(r, default=json_default))
    else:
        print("\n".join(lab.summary_lines(r)))
        print(f"table in {args.output}/ (laboratory.json, laboratory.csv, laboratory.md)")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="transient", description=__doc__.splitlines()[0], epilog=EXIT_CODES)
    parser.add_argument("--debug", action="store_true", help="let errors through with their traceback")
    sub = parser.add_subparsers(dest="verb", required=True)
    p = sub.add_parser(
        "steady",
        help="solve the buoyancy-driven steady state of a scenario directly (Newton)",
        description="Solve the torque-free buoyancy-driven steady state (u_c, h_f, Omega) at finite "
        "compliance and compare it with the leading-order closed forms. Exit 0 on success, 1 if no steady "
        "state is found, 2 on a bad scenario.",
    )
    p.add_argument("scenario", help="scenario TOML file")
    p.add_argument("--json", action="store_true", help="print one JSON object (SI units)")
    p.set_defaults(func=_steady)

    p = sub.add_parser(
        "run",
        help="integrate one or several scenarios in time, writing HDF5 trajectories",
        description="Integrate the coupled film-cylinder DAE of each scenario from its initial state until "
        "steady state, contact, the end time or a solver failure, streaming the trajectory to HDF5 "
        "(default outputs/<scenario>.h5, or output.path in the file). Exit 0 when every run ends steady "
        "or at its end time, 1 when one ends otherwise (contact, step limit, non-convergence: the reason "
        "is printed and stored), 2 on a bad scenario.",
    )
    p.add_argument("scenarios", nargs="+", metavar="SCENARIO", help="scenario TOML file(s)")
    p.add_argument("-o", "--output", help="HDF5 output path (one scenario only)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument(
        "--steady-only",
        action="store_true",
        help="only the steady state: the direct Newton solve of `transient steady`, no transient and no file",
    )
    p.add_argument(
        "--replace",
        action="store_true",
        help="let an unsuccessful run (interrupted, contact, a solver failure) replace a successful trajectory "
        "at the output path (by default its file is kept beside it as <name>.<status>.h5)",
    )
    p.set_defaults(func=_run)

    p = sub.add_parser(
        "check",
        help="validate scenario files without running them",
        description="Load each scenario (following 'extends'), check every key, type and range, and "
        "build the run without integrating. Exit 0 when all are valid, 2 otherwise (file, key, line and "
        "the allowed values are printed).",
    )
    p.add_argument("scenarios", nargs="+", metavar="SCENARIO")
    p.set_defaults(func=_check)

    p = sub.add_parser(
        "inspect",
        help="summarise an HDF5 trajectory",
        description="Print a trajectory's scenario, status, final values against the direct steady state "
        "and the closed forms, how the steady state was detected, the late relaxation time, the spin peak, "
        "the solver statistics and the validity indicators (warnings where violated). --json for machines. "
        "Exit 2 if the file cannot be read (truncated, not a trajectory, unknown format version).",
    )
    p.add_argument("file", help="HDF5 trajectory written by 'transient run'")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_inspect)

    p = sub.add_parser(
        "plot",
        help="plot a trajectory (or a sweep's table) to PNG",
        description="Plot h_f, u_c and Omega against time (final, direct-steady and closed-form values "
        "marked) and the deformation -kappa p at chosen times, as a PNG next to the file or at -o. For a sweep's "
        "table: each steady output against each axis, with the closed forms.",
    )
    p.add_argument("file", help="HDF5 trajectory or sweep table")
    p.add_argument("-o", "--output", help="PNG path (default: the trajectory's name with .png)")
    p.add_argument(
        "--times",
        type=float,
        nargs="+",
        metavar="T",
        help="times [s] of the deformation profiles (default: four, log-spaced)",
    )
    p.set_defaults(func=_plot)

    p = sub.add_parser(
        "figures",
        help="the steady figures: rotation, deformation, drag and lift, spin against modulus",
        description="Write the four steady figures from this project's solvers: (a) a Omega/u_c against "
        "Lambda with 21/256 Lambda^2, (b) the deformation -P(X) for Lambda = 0.1, 0.4, 1, 3, (c) drag and lift "
        "against Lambda with their series, (d) the buoyancy-driven Omega against the layer modulus with the "
        "21/128 law.",
    )
    p.add_argument("-o", "--output", default="outputs/figures", help="output folder (default outputs/figures)")
    p.add_argument(
        "--wall-laws",
        action="store_true",
        help="instead: the wall-law figure (a 300 um coating under each law and the exact layer)",
    )
    p.add_argument(
        "--regimes",
        action="store_true",
        help="instead: the regime map (the thinnest film against the speed, small to large deformation, per wall law)",
    )
    p.add_argument(
        "--models",
        action="store_true",
        help="instead: the rigid, reduced and full models' error and cost against Lambda*",
    )
    p.set_defaults(func=_figures)

    p = sub.add_parser(
        "bench",
        help="speed against accuracy: this project's solvers against SciPy and SUNDIALS",
        description="On the standard relaxation case (Lambda* = 0.1 from 2 h*), time and measure the error "
        "of the default path (BDF, variable order, with a kept structured exact Jacobian), Rodas5, Kvaerno5 with the "
        "state-space chord root finder, diffrax's plain Kvaerno5, other diffrax solvers, explicit Tsit5/Dopri5, "
        "second-order finite volumes, SciPy BDF/Radau with the exact JAX Jacobian and "
        "SUNDIALS CVODE (scikit-sundae), side by side in one process; also the grid error and the cost per "
        "step against n, and the compile time of a second process. Writes bench.json, bench.csv and charts.",
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="the lead only: the default against SciPy and SUNDIALS at every tolerance, one grid",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object with the ratios")
    p.add_argument(
        "--repeats",
        type=_bounded_int("--repeats", 1, 100),
        default=3,
        help="timed runs of each point after its warm-up (default 3): the median is reported, with the spread",
    )
    p.add_argument("-o", "--output", default="outputs/bench", help="output folder (default outputs/bench)")
    p.add_argument(
        "--readme",
        metavar="FILE",
        help="also write the performance table into FILE (README.md), between its table's marker lines",
    )
    p.add_argument(
        "--from-json",
        metavar="BENCH_JSON",
        help="measure nothing: write the table (performance.md beside it, and --readme) from this earlier bench.json",
    )
    p.set_defaults(func=_bench)

    p = sub.add_parser(
        "fit",
        help="fit free scenario keys (a coating's modulus, thickness, ...) to measured steady states or series",
        description="Fit the free keys of a scenario to measurements (one CSV row per experiment: the scenario keys it "
        "varies, the measured u_c_m_s, omega_rad_s, h_f_m, h_min_m, and optional sigma_ columns; with a time_s "
        "column, one row per sample of an experiment's run) by Levenberg-Marquardt on exact gradients of the direct "
        "steady solve (series: forward sensitivities through the integrator, the start held in metres and seconds). "
        "Prints the estimates with their standard "
        "errors, 95 % intervals and correlations, and says which combination the data leave undetermined. Exit 0 "
        "when fitted, 1 when the model failed at every start, 2 on bad input.",
    )
    p.add_argument("data", help="the measurements (CSV)")
    p.add_argument("--scenario", required=True, help="the base scenario (TOML) every row changes")
    p.add_argument("--free", nargs="+", required=True, metavar="KEY", help="the keys to fit: KEY or KEY=LO:HI (bounds)")
    p.add_argument(
        "--linear", nargs="+", default=[], metavar="KEY", help="free keys fitted in their own units (default: in log)"
    )
    p.add_argument("--starts", type=int, default=1, help="solver starts (the first from the scenario; default 1)")
    p.add_argument("--seed", type=int, default=0, help="seed of the further starts (default 0)")
    p.add_argument(
        "-o", "--output", metavar="JSON", help="write the fit's record (estimates, covariance, data, scenario)"
    )
    p.add_argument("--figure", metavar="PNG", help="write the figure: data and model, residuals, confidence region")
    p.add_argument("--json", action="store_true", help="print the record as one JSON object")
    p.set_defaults(func=_fit)

    p = sub.add_parser(
        "synthesize",
        help="synthetic measurements: a scenario's steady states over rows, with seeded noise (CSV for `fit`)",
        description="Solve the scenario's steady state (with --series, run it to T seconds and take 10 evenly spaced "
        "samples) at every combination of the --vary values and write the measured columns, each with relative "
        "Gaussian noise (seeded) and its sigma_ column, as the CSV `transient fit` reads. Exit 0 when written, 1 when "
        "a steady state or a run fails, 2 on bad input.",
    )
    p.add_argument("scenario", help="the scenario (TOML)")
    p.add_argument("--vary", nargs="+", required=True, metavar="KEY=V1,V2", help="scenario keys and their values")
    p.add_argument(
        "--columns",
        nargs="+",
        default=["u_c_m_s", "omega_rad_s"],
        choices=["u_c_m_s", "omega_rad_s", "h_f_m", "h_min_m"],
        help="the measured columns (default: u_c_m_s omega_rad_s)",
    )
    p.add_argument("--noise", type=float, default=0.01, help="relative standard deviation of the noise (default 0.01)")
    p.add_argument("--seed", type=int, default=0, help="the noise's seed (default 0)")
    p.add_argument("--series", type=float, metavar="T", help="series data: samples of each run up to T seconds")
    p.add_argument("-o", "--output", required=True, help="the CSV to write")
    p.set_defaults(func=_synthesize)

    p = sub.add_parser(
        "laboratory",
        help="the laboratory map: the steady state of a grid of PDMS and hydrogel coatings",
        description="Solve the steady state of each coating of a grid (Poisson ratio, thickness, Young's modulus, "
        "radius, viscosity; a steel cylinder in a silicone oil at 5 degrees) as `transient steady` does: the direct "
        "solve, else the relaxation. Prints the fraction solved, the methods and laws used and the median time per "
        "point; writes laboratory.json and laboratory.csv. Exit 0 when the map is written (unsolved points are "
        "results), 2 on bad input.",
    )
    p.add_argument("--quick", action="store_true", help="a CI-sized map (two thin PDMS films)")
    p.add_argument("--json", action="store_true", help="print the whole map as one JSON object")
    p.add_argument("-o", "--output", default="outputs/laboratory", help="folder for the table (default: %(default)s)")
    p.add_argument("--readme", metavar="FILE", help="also write the table into FILE (README.md), between its markers")
    p.add_argument(
        "--from-json", metavar="LABORATORY_JSON", help="solve nothing: write the table from an earlier laboratory.json"
    )
    p.add_argument(
        "--retry",
        metavar="LABORATORY_JSON",
        help="keep an earlier map's points with a direct steady state (a root) and solve its others again (after a "
        "change to the solvers)",
    )
    p.set_defaults(func=_laboratory)

    p = sub.add_parser(
        "stability",
        help="where methods fail: a stability map over compliance, grid and tolerance",
        description="Run the standard relaxation case over Lambda*, grid n and rtol with the default method (BDF), "
        "Kvaerno5 + StateChord, Kvaerno5 + VeryChord (plain), Kvaerno3 and explicit Tsit5, and classify each run: numerics "
        "(success, stiff, step_limit, step_size_underflow, divergence, non_finite, non_physical) apart from "
        "physics (contact reproduced at 2n and rtol/100, a state indented below the undeformed layer, the "
        "validity limits). Writes stability.json, stability.csv and stability.png. Exit 0 when the map is "
        "written (failing methods are results), 1 when a run ended with an internal error, 2 on bad input.",
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="a CI-sized map (Lambda* 0.01, 3, 10; n = 32; rtol 1e-6; default and Tsit5)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object (counts per class and method, the cases)")
    p.add_argument("-o", "--output", default="outputs/stability", help="output folder (default outputs/stability)")
    p.set_defaults(func=_stability)

    p = sub.add_parser(
        "sweep",
        help="run a parameter sweep (a sweep TOML: a base scenario and its axes) into one HDF5 table",
        description="Run every point of a sweep file (its base scenario with the axes' values), writing one row "
        "per point (inputs, status, model, steady outputs, wall time) to the sweep's HDF5 table as points finish. "
        "An interrupted sweep resumes: points already in the table are not run again. Exit 0 when every point "
        "ended with a result, 1 when one failed (its reason is in the table), 2 on a bad sweep file.",
    )
    p.add_argument("sweep", help="sweep TOML file")
    p.add_argument("-o", "--output", help="HDF5 table path (default: the sweep's output.path)")
    p.add_argument(
        "-j",
        "--workers",
        type=_bounded_int("--workers", 1, 256),
        help="worker processes (spawned; 1: in this process; default: one per core, at most one per chunk of "
        "--batch points; with --dask: the LocalCluster's workers, default one per core)",
    )
    p.add_argument(
        "--batch",
        type=_bounded_int("--batch", 1, 256),
        help="points of one structure integrated together as one vmapped program (default 16, "
        "transient.sweeps.runner.BATCH; 1: each point a separate transient.run)",
    )
    p.add_argument("--dask", action="store_true", help="run on a dask.distributed LocalCluster of --workers processes")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run on the Dask cluster at this scheduler address")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_sweep)
    return parser


def _sweep(args) -> int:
    from .sweeps import load, load_sweep, run_sweep
    from .sweeps.runner import BATCH

    sweep = load(args.sweep)
    t0 = time.perf_counter()
    path = run_sweep(
        sweep,
        workers=args.workers,
        quiet=args.quiet,
        out_path=args.output,
        scheduler=args.scheduler,
        dask=args.dask,
        batch=args.batch or BATCH,
    )
    res = load_sweep(path)
    status = res.columns["status"]
    failed = [i for i, s in enumerate(status) if s not in ("steady", "t_end", "contact")]
    print(
        f"{args.sweep} -> {path}: {len(status)} points, {len(status) - len(failed)} with a result, {len(failed)} failed "
        f"({time.perf_counter() - t0:.1f} s)"
    )
    for i in failed[:10]:
        print(f"  point {i}: {status[i]}: {res.columns['message'][i]}")
    return 1 if failed else 0


EXIT_CODES = """Exit codes: 0 success; 1 the computation failed or was interrupted (the reason is printed, and stored
in the output file); 2 bad input (a scenario, setting, parameter, path or trajectory file; the reason names it);
3 an internal error (a bug: rerun with --debug for the traceback); 141 standard output was closed by its reader (as
in `| head`): nothing more is printed, and a file the verb writes is complete."""


def main(argv=None) -> int:
    from .process import configure

    configure()  # this command's process: one XLA thread (unless PJRT_NPROC is set) and the compilation cache
    args = build_parser().parse_args(argv)
    if args.verb in DEFERRED:  # a signal from here on is a request the verb honours, wherever it lands
        from .integration import interrupts

        with interrupts.deferred_sigint():
            try:
                return _verb(args)
            except KeyboardInterrupt:
                print(f"transient {args.verb}: interrupted by {interrupts.signal_name()}", file=sys.stderr)
                return interrupts.exit_code()
    return _verb(args)


DEFERRED = ("run", "steady", "fit", "synthesize")
"""The verbs under `interrupts.deferred_sigint`: a run's integrator and the steady solves' Newton iterations (those of
`fit` and `synthesize` too) honour the request (a KeyboardInterrupt raised at once can be lost inside JAX's
callbacks: a fit ran on to its end, exit 0, after a SIGINT)."""


def _verb(args) -> int:
    """The verb's exit code, its errors as messages (`EXIT_CODES`)."""
    from .errors import FitFailed, NonConvergence, NoSteadyState, TransientError

    if args.debug:
        return args.func(args)
    try:
        return args.func(args)
    except (NonConvergence, NoSteadyState, FitFailed, ArithmeticError) as e:  # the computation failed
        return _fail(args, e, 1)
    except BrokenPipeError:  # an OSError, but not a file's: the reader of standard output has gone
        return _reader_gone()
    except (TransientError, OSError) as e:  # bad input, or a file that cannot be read or written
        return _fail(args, e, 2)
    except KeyboardInterrupt:
        if args.verb in DEFERRED:
            raise
        print(f"transient {args.verb}: interrupted", file=sys.stderr)
        return 1
    except Exception as e:  # a bug: one line, the traceback with --debug
        return _fail(args, e, 3, f"internal error ({type(e).__name__}: {e}); rerun with --debug for the traceback")


def _fail(args, e: BaseException, code: int, text: str | None = None) -> int:
    if text is None:
        text = str(e) if isinstance(e, Exception) and not isinstance(e, OSError) else _os_error(e)
    print(f"transient {args.verb}: {' '.join(text.split())}", file=sys.stderr)
    return code


def _reader_gone() -> int:
    """Standard output's reader has closed it (`| head`): stop writing there, quietly, and report it as a shell
    reports SIGPIPE (141). Later flushes, the interpreter's own at exit included, go to the null device."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    os.close(devnull)
    return 141


def _os_error(e: BaseException) -> str:
    if isinstance(e, OSError) and e.filename:
        return f"{e.filename}: {e.strerror or e}"
    return f"{type(e).__name__}: {e}"


def entry() -> None:
    """The console script: `main`, then the exit. Once JAX is loaded, the interpreter's teardown (freeing XLA's
    executables and JAX's objects) is slow and useless once everything is written and closed; the exit handlers
    still run (h5py, logging, multiprocessing, Dask), then the process ends without that teardown."""
    try:
        code = main()
        sys.stdout.flush()  # a pipe's buffered output is written here, so its reader's close shows here
    except BrokenPipeError:  # from --help, or from the flush
        code = _reader_gone()
    if "jax" not in sys.modules:
        sys.exit(code)
    import atexit
    import logging

    try:
        logging.shutdown()
        atexit._run_exitfuncs()
        sys.stdout.flush()
        sys.stderr.flush()
    finally:
        os._exit(code)


if __name__ == "__main__":
    entry()
