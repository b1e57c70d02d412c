"""Running a sweep: each point a `transient.run` of its own scenario, in this process or in spawned worker processes,
with the results table written as points finish (resumable; the output locked against a second sweep)."""

from __future__ import annotations

import concurrent.futures
import multiprocessing
import os
import sys
import tempfile
import time

from ..io import output
from . import table
from .spec import Sweep

RETRIES = 1  # a failed point is run once more before it is recorded as failed


def run_point(toml: str, folder: str, index: int, keep_trajectory: bool) -> dict:
    """Run one point (its scenario text) and return its row for the table (picklable: workers call it)."""
    from ..errors import TransientError
    from ..io.scenario import load
    from ..simulation import run

    path = os.path.join(folder, f"point_{index}.toml")
    with open(path, "w") as f:
        f.write(toml)
    t0 = time.perf_counter()
    row = {"index": index, "status": "failed", "message": "", "model": "", "wall_s": 0.0, "trajectory": None}
    for attempt in range(RETRIES + 1):
        try:
            r = run(load(path))
        except TransientError as e:
            row["message"] = f"{type(e).__name__}: {e}"
            continue
        except Exception as e:  # noqa: BLE001 - a point's internal error is recorded, the sweep goes on
            row["message"] = f"internal error: {type(e).__name__}: {e}"
            continue
        row.update(status=str(r.status), message=r.message, model=r.setup.plan.model, attempts=attempt + 1)
        row.update({k: float(r.steady[k]) for k in table.STEADY if k in r.steady})
        if keep_trajectory:
            row["trajectory"] = {k: r.series[k] for k in table.TRAJECTORY}
        if str(r.status) in table.DONE:
            break
    row["wall_s"] = time.perf_counter() - t0
    return row


def run_sweep(
    sweep: Sweep,
    workers: int = 1,
    quiet: bool = True,
    out_path: str | None = None,
    scheduler: str | None = None,
    dask: bool = False,
) -> str:
    """Run every point not already in the output table; returns the table's path.

    workers = 1 runs the points here, one after another (they share compiled programs: points differ only in values);
    workers > 1 spawns that many processes (spawned, not forked: JAX is not fork-safe). `scheduler` (an address) or
    `dask` (a `dask.distributed.LocalCluster` of `workers` processes) runs them on a Dask cluster instead; the table
    is written here either way."""
    target = output.check_output_path(out_path or sweep.out_path, [sweep.path, sweep.base])
    with output.OutputLock(target):
        points = sweep.points
        done = table.open_table(target, sweep)
        todo = [i for i in range(len(points)) if i not in done]
        progress = _progress(len(points), len(done), quiet)
        with tempfile.TemporaryDirectory(prefix="transient-sweep-") as folder:
            jobs = [
                (sweep.point_toml(points[i], os.path.join(folder, f"point_{i}.h5")), folder, i, sweep.keep_trajectories)
                for i in todo
            ]
            if scheduler is not None or dask:
                for row in _on_dask(jobs, scheduler, workers):
                    table.append(target, sweep, points[row["index"]], row)
                    progress(row)
            elif workers <= 1:
                for job in jobs:
                    row = run_point(*job)
                    table.append(target, sweep, points[row["index"]], row)
                    progress(row)
            else:
                ctx = multiprocessing.get_context("spawn")
                with concurrent.futures.ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
                    futures = [pool.submit(run_point, *job) for job in jobs]
                    for fut in concurrent.futures.as_completed(futures):
                        row = fut.result()
                        table.append(target, sweep, points[row["index"]], row)
                        progress(row)
        progress(None)
    return target


def _on_dask(jobs: list, scheduler: str | None, workers: int):
    """Rows of the jobs as a Dask cluster finishes them (a LocalCluster of `workers` single-threaded processes when
    no scheduler address is given). The points' files go to each worker's own temporary folder."""
    from dask.distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler is None:
        cluster = LocalCluster(n_workers=max(workers, 1), threads_per_worker=1, processes=True, dashboard_address=None)
    client = Client(scheduler if scheduler is not None else cluster)
    try:
        futures = [client.submit(_run_point_anywhere, toml, i, keep, pure=False) for toml, _, i, keep in jobs]
        for fut in as_completed(futures):
            yield fut.result()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _run_point_anywhere(toml: str, index: int, keep_trajectory: bool) -> dict:
    """`run_point` in a temporary folder of the machine it runs on (a cluster worker's), its output path redirected
    there too."""
    with tempfile.TemporaryDirectory(prefix="transient-point-") as folder:
        lines = [
            f'path = "{os.path.join(folder, f"point_{index}.h5")}"' if line.startswith("path = ") else line
            for line in toml.splitlines()
        ]
        return run_point("\n".join(lines) + "\n", folder, index, keep_trajectory)


def _progress(total: int, already: int, quiet: bool):
    """A progress bar on stderr (tqdm): points done, failed, time left; nothing when quiet."""
    if quiet:
        return lambda row: None
    from tqdm import tqdm

    bar = tqdm(total=total, initial=already, unit="point", file=sys.stderr, dynamic_ncols=True)
    failed = [0]

    def update(row):
        if row is None:
            bar.close()
            return
        failed[0] += row["status"] not in table.DONE
        bar.set_postfix(failed=failed[0])
        bar.update(1)

    return update


__all__ = ["RETRIES", "run_point", "run_sweep"]
