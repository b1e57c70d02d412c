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
    return parser


def main(argv=None) -> int:
    from .params import ParameterError
    from .scenario import ScenarioError

    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (ScenarioError, ParameterError) as e:
        print(f"transient {args.verb}: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
