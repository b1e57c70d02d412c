"""The sweep benchmark: throughput of a 64-point angle sweep of the default scenario run each way a user can,
each way as its own whole process (import, compilation or program loading, runs, writing), repeated and
interleaved so the machine's drift falls on every mode alike.

Modes: `loop` (one process calling `transient.run` per point), `sweep` (`transient sweep` as it defaults: batched,
one spawned process per core), `j1` (`-j 1`: batched, in one process), `batch1` (`-j 1 --batch 1`: point by point
in one process), `dask` (`--dask -j 2`: batched on a LocalCluster of two workers), and `separate` (one `transient
run` process per point; `--separate K` of them are timed and the mean scaled to all points, since each is
independent of the others).

    python -m transient.studies.sweep_bench [--points 64] [--repeats 2] [--separate 16] [-o outputs/sweep_bench.json]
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

SCENARIOS = os.path.join(os.path.dirname(__file__), "..", "..", "scenarios")
MODES = ("loop", "sweep", "j1", "batch1", "dask", "separate")


def _sweep_file(folder: str, points: int) -> str:
    base = os.path.abspath(os.path.join(SCENARIOS, "moderate_compliance.toml"))
    path = os.path.join(folder, "bench_sweep.toml")
    with open(path, "w") as f:
        f.write(
            f'base = "{base}"\n[axes]\n"incline.angle_deg" = {{ linear = [3.0, 24.0, {points}] }}\n'
            f'[output]\npath = "{os.path.join(folder, "table.h5")}"\n'
        )
    return path


def _point_files(folder: str, sweep_path: str) -> list[str]:
    from ..sweeps import load

    sweep = load(sweep_path)
    paths = []
    for i, point in enumerate(sweep.points):
        path = os.path.join(folder, f"point_{i}.toml")
        with open(path, "w") as f:
            f.write(sweep.point_toml(point, os.path.join(folder, f"point_{i}.h5")))
        paths.append(path)
    return paths


def _loop(paths: list[str]) -> None:
    """The baseline: `transient.run` of each point, one after another, in this process."""
    import transient

    for path in paths:
        transient.run(path)


def _timed(cmd: list[str]) -> float:
    tic = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - tic


def _clear(folder: str) -> None:
    for name in os.listdir(folder):
        if name.endswith(".h5"):
            os.remove(os.path.join(folder, name))


def measure(points: int, repeats: int, separate: int, modes=MODES) -> dict:
    """{mode: [seconds for all points, one per repeat]} and the medians' throughput ratios."""
    exe = os.path.join(os.path.dirname(sys.executable), "transient")
    with tempfile.TemporaryDirectory(prefix="transient-sweep-bench-") as folder:
        sweep = _sweep_file(folder, points)
        paths = _point_files(folder, sweep)
        list_file = os.path.join(folder, "points.json")
        with open(list_file, "w") as f:
            json.dump(paths, f)
        commands = {
            "loop": [sys.executable, "-m", "transient.studies.sweep_bench", "--loop", list_file],
            "sweep": [exe, "sweep", sweep, "--quiet"],
            "j1": [exe, "sweep", sweep, "--quiet", "-j", "1"],
            "batch1": [exe, "sweep", sweep, "--quiet", "-j", "1", "--batch", "1"],
            "dask": [exe, "sweep", sweep, "--quiet", "--dask", "-j", "2"],
        }
        _timed(commands["sweep"])  # warm-up: every compiled program the batches and the points need, on disk
        _clear(folder)
        times: dict = {m: [] for m in modes}
        for _ in range(repeats):
            for mode in modes:
                if mode == "separate":
                    each = [_timed([exe, "run", p, "--quiet"]) for p in paths[:: max(len(paths) // separate, 1)]]
                    times[mode].append(statistics.mean(each) * len(paths))
                else:
                    times[mode].append(_timed(commands[mode]))
                _clear(folder)
    med = {m: statistics.median(v) for m, v in times.items()}
    from ..sweeps.runner import cores

    out = {"points": points, "repeats": repeats, "separate_timed": separate, "cores": cores(), "seconds": times}
    out["median_s"] = med
    if "loop" in med:
        out["throughput_over_loop"] = {m: med["loop"] / v for m, v in med.items()}
    if "separate" in med:
        out["throughput_over_separate"] = {m: med["separate"] / v for m, v in med.items()}
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=64)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--separate", type=int, default=16, help="separate processes timed (scaled to all points)")
    ap.add_argument("--modes", default=",".join(MODES))
    ap.add_argument("-o", "--output", default="outputs/sweep_bench.json")
    ap.add_argument("--loop", help=argparse.SUPPRESS)  # internal: the baseline's own process
    args = ap.parse_args(argv)
    if args.loop:
        with open(args.loop) as f:
            _loop(json.load(f))
        return 0
    result = measure(args.points, args.repeats, args.separate, tuple(args.modes.split(",")))
    os.makedirs(os.path.dirname(args.output) or ".", exist_ok=True)
    with open(args.output, "w") as f:
        json.dump(result, f, indent=1)
    print(json.dumps(result, indent=1))
    return 0


if __name__ == "__main__":
    from transient.process import configure

    configure()  # as the `transient` command does for its process
    sys.exit(main())
