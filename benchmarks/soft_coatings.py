"""Paired whole-process timings: `transient steady` and `transient run` on the soft-coating scenarios against the
default scenario, alternated in each repeat so that the machine's drift falls on both (issue 26's speed bar: each
within 3x the default's). Writes outputs/bench/soft_coatings.json: per scenario and verb the wall times, and the
median and range of the ratios to the default's run in the same repeat.

    python benchmarks/soft_coatings.py [--repeats 5]

Each process starts cold but shares the persistent compilation cache (TRANSIENT_JAX_CACHE, as a user's second run
does); one unrecorded warm-up per command fills it.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

DEFAULT = "scenarios/moderate_compliance.toml"
SOFT = ("scenarios/pdms_film.toml", "scenarios/hydrogel.toml")


def _time(args: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "transient.cli", *args], check=True, capture_output=True)
    return time.perf_counter() - t0


def _command(verb: str, scenario: str, folder: str) -> list[str]:
    if verb == "steady":
        return ["steady", scenario]
    out = os.path.join(folder, os.path.basename(scenario).replace(".toml", ".h5"))
    if os.path.exists(out):
        os.remove(out)
    return ["run", scenario, "-o", out]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("-o", "--output", default="outputs/bench/soft_coatings.json")
    args = ap.parse_args()
    result = {"repeats": args.repeats, "default": DEFAULT, "cases": {}}
    with tempfile.TemporaryDirectory() as folder:
        for verb in ("steady", "run"):
            for sc in (DEFAULT, *SOFT):  # warm-up: fills the compilation cache
                _time(_command(verb, sc, folder))
            times = {sc: [] for sc in (DEFAULT, *SOFT)}
            for _ in range(args.repeats):
                for sc in (DEFAULT, *SOFT):
                    times[sc].append(_time(_command(verb, sc, folder)))
            for sc in SOFT:
                ratios = [a / b for a, b in zip(times[sc], times[DEFAULT])]
                result["cases"][f"{verb} {sc}"] = {
                    "wall_s": times[sc],
                    "default_wall_s": times[DEFAULT],
                    "ratio_median": statistics.median(ratios),
                    "ratio_range": [min(ratios), max(ratios)],
                }
                print(f"{verb:6s} {sc}: ratio {statistics.median(ratios):.2f} ({min(ratios):.2f}-{max(ratios):.2f})")
    os.makedirs(os.path.dirname(args.output), exist_ok=True)
    with open(args.output, "w") as f:
        json.dump(result, f, indent=1)


if __name__ == "__main__":
    main()
