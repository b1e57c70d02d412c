"""The `transient` command. Thin: parsing, printing and exit codes; the work is elsewhere.

Exit codes: 0 success, 1 the computation failed (reason printed), 2 bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
import time


def _steady(args) -> int:
    from .scenario import load
    from .steady import NoSteadyState, steady_state
    from .newton import NonConvergence

    scenario = load(args.scenario)
    t0 = time.perf_counter()
    try:
        s = steady_state(scenario.parameters)
    except (NoSteadyState, NonConvergence) as e:
        print(f"transient steady: {e}", file=sys.stderr)
        return 1
    out = s.as_dict()
    out["wall_s"] = time.perf_counter() - t0
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        d = s.relative_differences
        print(f"{scenario.path}: buoyancy-driven steady state (Lambda = {s.Lambda:.6g}, Lambda* = {s.closed.Lambda_star:.6g})")
        print(f"  {'':8s} {'numerical':>14s} {'closed form':>14s} {'rel. diff':>11s}")
        for name, unit, num, closed in (
            ("u_c", "m/s", s.u_c, s.closed.u_c),
            ("h_f", "m", s.h_f, s.closed.h_f),
            ("omega", "rad/s", s.omega, s.closed.omega),
        ):
            print(f"  {name + ' [' + unit + ']':14s} {num:14.8e} {closed:14.8e} {d[name]:+11.3e}")
        print(f"  a Omega/u_c = {s.beta:.6e}; solved in {out['wall_s']:.2f} s ({s.iterations} Newton iterations, n = {s.n})")
    return 0


def _run(args) -> int:
    from .scenario import load
    from .simulation import run

    if args.output and len(args.scenarios) > 1:
        print("transient run: -o/--output takes one scenario; give one, or set output.path in each file", file=sys.stderr)
        return 2
    scenarios = [load(path) for path in args.scenarios]  # all validated before any runs
    code = 0
    for sc in scenarios:
        result = run(sc, out_path=args.output, quiet=args.quiet)
        print(_summary(sc.path, result))
        if result.status not in ("steady", "t_end"):
            code = 1
    return code


def _summary(path, r) -> str:
    s, sv = r.steady, r.solver
    lines = [
        f"{path} -> {r.path}",
        f"  status: {r.status} ({r.message}) at t = {s['t_final']:.6g} s",
        f"  solver: {sv['steps']} steps ({sv['rejected_steps']} rejected); compile {sv['compile_s']:.2f} s, run {sv['run_s']:.2f} s",
    ]
    if "u_c_closed" in s:
        direct = "u_c_direct" in s
        head = f"  {'':14s} {'final':>14s}" + (f" {'direct Newton':>14s} {'rel. diff':>10s}" if direct else "") + f" {'closed form':>14s} {'rel. diff':>10s}"
        lines.append(head)
        for k, unit in (("u_c", "m/s"), ("h_f", "m"), ("omega", "rad/s")):
            row = f"  {k + ' [' + unit + ']':14s} {s[k]:14.8e}"
            if direct:
                row += f" {s[k + '_direct']:14.8e} {s['rel_diff_' + k + '_direct']:+10.2e}"
            row += f" {s[k + '_closed']:14.8e} {s['rel_diff_' + k]:+10.2e}"
            lines.append(row)
        lines.append(f"  Lambda = {s['Lambda']:.6g} (closed-form Lambda* = {s['Lambda_star']:.6g})")
    else:
        lines.append(f"  final: u_c = {s['u_c']:.6e} m/s, h_f = {s['h_f']:.6e} m, omega = {s['omega']:.6e} rad/s")
    return "\n".join(lines)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="transient", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="verb", required=True)
    p = sub.add_parser(
        "steady",
        help="solve the buoyancy-driven steady state of a scenario directly (Newton)",
        description="Solve the torque-free buoyancy-driven steady state (u_c, h_f, Omega) at finite "
        "compliance and compare it with the seed's closed forms. Exit 0 on success, 1 if no steady "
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
    p.set_defaults(func=_run)
    return parser


def main(argv=None) -> int:
    from .params import ParameterError
    from .scenario import ScenarioError
    from .simulation import RunSetupError

    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (ScenarioError, ParameterError, RunSetupError) as e:
        print(f"transient {args.verb}: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
