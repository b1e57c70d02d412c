"""Running a sweep: each point a `transient.run` of its own scenario, in this process or in spawned worker processes,
with the results table written as points finish (resumable; the output locked against a second sweep)."""

from __future__ import annotations

import concurrent.futures
import multiprocessing
import os
import sys
import tempfile
import time

from .. import process
from ..io import output
from . import table
from .spec import Sweep

RETRIES = 1  # a failed point is run once more before it is recorded as failed


BATCH = 16  # points of one structure integrated together (vmapped); measured in CHANGELOG.md, "Sweep throughput"
CONNECT_TIMEOUT_S = 5  # how long `--scheduler ADDRESS` waits for the scheduler to answer (Dask's default: 30 s)


def _row(index: int, r, attempt: int, keep_trajectory: bool) -> dict:
    """A point's table row from its `RunResult`."""
    row = {"index": index, "status": str(r.status), "message": r.message, "model": r.setup.plan.model}
    row.update(attempts=attempt, wall_s=0.0, trajectory=None)
    steady = r.steady.as_dict()
    row.update({k: float(steady[k]) for k in table.STEADY if k in steady})
    if keep_trajectory:
        row["trajectory"] = {k: r.series[k] for k in table.TRAJECTORY}
    return row


def _failed(index: int, e: Exception) -> dict:
    from ..errors import TransientError

    why = f"{type(e).__name__}: {e}" if isinstance(e, TransientError) else f"internal error: {type(e).__name__}: {e}"
    return {"index": index, "status": "failed", "message": why, "model": "", "wall_s": 0.0, "trajectory": None}


def _write(toml: str, folder: str, index: int) -> str:
    path = os.path.join(folder, f"point_{index}.toml")
    with open(path, "w") as f:
        f.write(toml)
    return path


def run_point(toml: str, folder: str, index: int, keep_trajectory: bool, first_attempt: int = 1) -> dict:
    """Run one point (its scenario text) alone with `transient.run`, retried until RETRIES + 1 attempts in all, and
    return its row for the table (picklable: workers call it)."""
    from ..io.scenario import load
    from ..simulation import run

    path = _write(toml, folder, index)
    t0 = time.perf_counter()
    row = _failed(index, RuntimeError("not run"))
    for attempt in range(first_attempt, RETRIES + 2):
        try:
            row = _row(index, run(load(path)), attempt, keep_trajectory)
        except Exception as e:  # noqa: BLE001 - a point's error is recorded, the sweep goes on
            row = _failed(index, e)
            continue
        if row["status"] in table.DONE:
            break
    row["wall_s"] = time.perf_counter() - t0
    return row


def run_chunk(jobs: list, batch: int = BATCH) -> list[dict]:
    """Run a chunk of points together (`simulation.run_batch`: one vmapped program per structure) and return their
    rows; a point that fails there is run once more alone (`run_point`). Each row's wall time is its share of the
    chunk's. Picklable: workers call it."""
    from ..io.scenario import load
    from ..simulation import run_batch

    t0 = time.perf_counter()
    scenarios, rows = {}, {}
    for toml, folder, index, _ in jobs:
        try:
            scenarios[index] = load(_write(toml, folder, index))
        except Exception as e:  # noqa: BLE001
            rows[index] = _failed(index, e)
    keep = {index: k for _, _, index, k in jobs}
    results = run_batch(list(scenarios.values()), keep_series=any(keep.values()), batch=batch)
    for index, r in zip(scenarios, results):
        rows[index] = _failed(index, r) if isinstance(r, Exception) else _row(index, r, 1, keep[index])
    share = (time.perf_counter() - t0) / max(len(jobs), 1)
    out = []
    for toml, folder, index, k in jobs:
        row = rows[index]
        if row["status"] in table.DONE:
            row["wall_s"] = share
        else:
            row = run_point(toml, folder, index, k, first_attempt=2)
            row["wall_s"] += share
        out.append(row)
    return out


def chunks(sweep: Sweep, todo: list[int], folder: str, batch: int, quiet: bool = True) -> list[list]:
    """The points to run as jobs (scenario text, folder, index, keep), grouped by what fixes their compiled program
    (model, grid, scene, wall law, solver settings, number of saved times; read from each point's plan, no JAX)
    and cut into chunks of at most `batch`. A point whose plan fails goes alone (its run records why). A progress bar on
    stderr unless quiet."""
    from ..io.scenario import load
    from ..simulation.plans import plan

    groups: dict = {}
    points = sweep.points
    if not quiet:
        from tqdm import tqdm

        todo = tqdm(todo, desc="planning", unit="point", file=sys.stderr, dynamic_ncols=True, leave=False)
    for i in todo:
        toml = sweep.point_toml(points[i], os.path.join(folder, f"point_{i}.h5"))
        job = (toml, folder, i, sweep.keep_trajectories)
        try:
            pl = plan(load(_write(toml, folder, i)))
            key = (pl.model, pl.grid.kind, pl.grid.n, pl.scenario.parameters.wall_law, pl.scenario.scene.kind)
            key += (pl.options, len(pl.t_save), pl.block, pl.prescribed is not None, pl.y_restart is not None)
        except Exception:  # noqa: BLE001 - recorded when the point runs
            key = ("alone", i)
        groups.setdefault(key, []).append(job)
    return [g[c : c + batch] for g in groups.values() for c in range(0, len(g), max(batch, 1))]


def run_sweep(
    sweep: Sweep,
    workers: int | None = None,
    quiet: bool = True,
    out_path: str | None = None,
    scheduler: str | None = None,
    dask: bool = False,
    batch: int = BATCH,
) -> str:
    """Run every point not already in the output table; returns the table's path.

    Points are grouped by what fixes their compiled program and run `batch` at a time as one vmapped integration
    (`run_chunk`; batch = 1: one `transient.run` per point). workers = 1 runs the chunks here, one after another;
    workers > 1 spawns that many processes (spawned, not forked: JAX is not fork-safe); None (the default) spawns
    one per core this process may use, at most one per chunk, and runs a single chunk here. `scheduler` (an address)
    or `dask` (a `dask.distributed.LocalCluster` of `workers` processes) runs them on a Dask cluster instead; the
    table is written here either way, a chunk's rows as it finishes. A new table is created only once the cluster
    answers (a scheduler within CONNECT_TIMEOUT_S) and the points are planned; a sweep that ends before its first
    row removes the table it created, and the output's lock is released however the sweep ends."""
    target = output.check_output_path(
        out_path or sweep.out_path, [(sweep.path, "the sweep file"), (sweep.base, "its base scenario")]
    )
    on_dask = scheduler is not None or dask
    if workers is None and on_dask:
        workers = cores()
    client, cluster = _connect(scheduler, workers) if on_dask else (None, None)  # before anything is written
    try:
        with output.OutputLock(target):
            points = sweep.points
            fresh = not os.path.exists(target)
            done = set() if fresh else table.open_table(target, sweep)  # another sweep's table refused here
            todo = [i for i in range(len(points)) if i not in done]
            with tempfile.TemporaryDirectory(prefix="transient-sweep-") as folder:
                work = chunks(sweep, todo, folder, batch, quiet)
                if workers is None:
                    workers = min(cores(), len(work))
                progress = _progress(len(points), len(done), quiet)
                written = []

                def record(rows):
                    for row in rows:
                        table.append(target, sweep, points[row["index"]], row)
                        written.append(row["index"])
                        progress(row)

                try:
                    if fresh:
                        table.open_table(target, sweep)  # created now that the sweep can start
                    if client is not None:
                        for rows in _on_dask(work, client, batch):
                            record(rows)
                    elif workers <= 1:
                        for jobs in work:
                            record(_run_jobs(jobs, batch))
                    else:
                        ctx = multiprocessing.get_context("spawn")
                        with concurrent.futures.ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
                            config = process.settings()
                            futures = [pool.submit(_run_jobs, jobs, batch, config) for jobs in work]
                            for fut in concurrent.futures.as_completed(futures):
                                record(fut.result())
                except BaseException:
                    if fresh and not written and os.path.exists(target):
                        os.remove(target)  # no row written: the sweep leaves no empty table
                    raise
            progress(None)
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    return target


def cores() -> int:
    """The cores this process may run on (its affinity where the system reports it)."""
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:  # not on Linux
        return max(os.cpu_count() or 1, 1)


def _run_jobs(jobs: list, batch: int, config: dict | None = None) -> list[dict]:
    """A chunk's rows: together when batching, else point by point. `config`: the submitting process's
    `transient.process` settings, for a worker process to take on."""
    if config is not None:
        from .. import process

        process.configure(**config)
    return run_chunk(jobs, batch) if batch > 1 else [run_point(*job) for job in jobs]


def _connect(scheduler: str | None, workers: int):
    """A Dask client and the LocalCluster of `workers` single-threaded processes it runs on when no scheduler address
    is given (else None). A scheduler that does not answer within CONNECT_TIMEOUT_S, or an address that is not one,
    is a SchedulerError naming the address."""
    from dask.distributed import Client, LocalCluster

    from ..errors import SchedulerError

    if scheduler is None:
        cluster = LocalCluster(n_workers=max(workers, 1), threads_per_worker=1, processes=True, dashboard_address=None)
        try:
            return Client(cluster), cluster
        except BaseException:
            cluster.close()
            raise
    try:
        return Client(scheduler, timeout=CONNECT_TIMEOUT_S), None
    except ValueError as e:
        raise SchedulerError(f"Dask scheduler {scheduler!r}: not a scheduler address ({e})") from None
    except OSError as e:
        raise SchedulerError(
            f"Dask scheduler {scheduler!r} did not answer within {CONNECT_TIMEOUT_S} s ({e}); nothing was written: "
            "start the scheduler (`dask scheduler`) or check the address"
        ) from None


def _on_dask(work: list, client, batch: int):
    """Rows of each chunk as the Dask cluster of `client` finishes them. The points' files go to each worker's own
    temporary folder."""
    from dask.distributed import as_completed

    config = process.settings()
    futures = [
        client.submit(_run_anywhere, [(t, i, k) for t, _, i, k in jobs], batch, config, pure=False) for jobs in work
    ]
    for fut in as_completed(futures):
        yield fut.result()


def _run_anywhere(jobs: list, batch: int, config: dict | None = None) -> list[dict]:
    """`_run_jobs` in a temporary folder of the machine it runs on (a cluster worker's), the points' output paths
    redirected there too."""
    with tempfile.TemporaryDirectory(prefix="transient-point-") as folder:
        local = []
        for toml, index, keep in jobs:
            lines = [
                f'path = "{os.path.join(folder, f"point_{index}.h5")}"' if line.startswith("path = ") else line
                for line in toml.splitlines()
            ]
            local.append(("\n".join(lines) + "\n", folder, index, keep))
        return _run_jobs(local, batch, config)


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


__all__ = ["BATCH", "RETRIES", "chunks", "cores", "run_chunk", "run_point", "run_sweep"]
