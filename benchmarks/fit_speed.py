"""Paired whole-process timings of `transient fit` (issue 28's speed bar: a three-key fit of 8 steady points under
a minute, warm caches): three keys of the default scenario (shear modulus, viscosity, radius) fitted to 8 synthetic
rows (u_c, Omega, h_f at 4-18 degrees, `transient synthesize`, seeded), alternated with `transient steady` of the
default scenario as the baseline each repeat, so that the machine's drift falls on both. Writes
outputs/bench/fit_speed.json: the wall times, their medians and ranges, and the ratio fit/steady per repeat.

    python benchmarks/fit_speed.py [--repeats 5]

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
GUESS = "scenarios/fit_guess.toml"
FREE = ("layer.shear_modulus_Pa", "liquid.viscosity_Pa_s", "cylinder.radius_m")


def _time(args: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "transient.cli", *args], check=True, capture_output=True)
    return time.perf_counter() - t0


def _summary(values: list[float]) -> dict:
    return {"median": statistics.median(values), "min": min(values), "max": max(values)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("-o", "--output", default="outputs/bench/fit_speed.json")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        data = os.path.join(folder, "data.csv")
        angles = "incline.angle_deg=4,6,8,10,12,14,16,18"
        columns = ["--columns", "u_c_m_s", "omega_rad_s", "h_f_m"]
        subprocess.run(
            [
                sys.executable,
                "-m",
                "transient.cli",
                "synthesize",
                DEFAULT,
                "--vary",
                angles,
                *columns,
                "--seed",
                "2",
                "-o",
                data,
            ],
            check=True,
            capture_output=True,
        )
        fit = ["fit", data, "--scenario", GUESS, "--free", *FREE]
        steady = ["steady", DEFAULT]
        _time(fit), _time(steady)  # warm-up: fills the compilation cache
        times: dict = {"fit": [], "steady": []}
        for _ in range(args.repeats):
            times["fit"].append(_time(fit))
            times["steady"].append(_time(steady))
    ratios = [a / b for a, b in zip(times["fit"], times["steady"])]
    result = {
        "repeats": args.repeats,
        "free": FREE,
        "rows": 8,
        "wall_s": times,
        "fit_s": _summary(times["fit"]),
        "steady_s": _summary(times["steady"]),
        "ratio_fit_to_steady": {**_summary(ratios), "values": ratios},
        "machine": {"cpus": os.cpu_count(), "python": sys.version.split()[0]},
    }
    os.makedirs(os.path.dirname(args.output), exist_ok=True)
    with open(args.output, "w") as f:
        json.dump(result, f, indent=1)
    print(json.dumps({k: result[k] for k in ("fit_s", "steady_s", "ratio_fit_to_steady")}, indent=1))


if __name__ == "__main__":
    main()
