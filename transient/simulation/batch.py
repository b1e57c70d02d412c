"""Several scenarios integrated in this process, batched by structure into vmapped programs, no file written."""

from __future__ import annotations

import dataclasses
import os

import numpy as np

from ..io.records import SolverStats
from ..io.scenario import Scenario
from .observation import observer
from .refinement import refinement
from .result import RunResult
from .setup import build
from .summary import final_pressure, steady_summary


def run_batch(
    scenarios: list[Scenario], keep_series: bool = False, batch: int = 16, refined_from: list | None = None
) -> list:
    """Integrate several scenarios in this process without writing files: per scenario a `RunResult` (path "",
    no pressure, no validity warnings; its steady summary without the direct steady solve) or the exception its
    set-up raised. Scenarios whose systems share one structure (model, grid, scene, wall law, method, number of
    save times) run together, `batch` at a time, in one vmapped program (`integrate.integrate_batch`); each gets
    the outcome and saved points that `run` gives it alone, to round-off. `keep_series`: the whole SI series,
    else only its final point. solver.grid_n = "auto" refines as `run` does, in a second batch."""
    from .._jax import structure_key
    from ..integration.integrate import integrate_batch

    results: list = [None] * len(scenarios)
    setups: dict = {}
    groups: dict = {}
    for i, scenario in enumerate(scenarios):
        try:
            setups[i] = build(scenario, os.devnull)
        except Exception as e:  # noqa: BLE001 - the caller records it against its point
            results[i] = e
            continue
        if refined_from and refined_from[i]:
            setups[i].plan.grid_reason = refined_from[i]
        st = setups[i]
        key = (structure_key(st.system), st.options, len(st.t_save), st.block)
        groups.setdefault(key, []).append(i)
    finer, finer_at, whys = [], [], []
    for members in groups.values():
        for c in range(0, len(members), batch):
            chunk = members[c : c + batch]
            size = min(batch, 1 << (len(chunk) - 1).bit_length())
            slots = chunk + [chunk[-1]] * (size - len(chunk))  # padded to a power of two: fewer programs
            runs = integrate_batch(
                [setups[i].system for i in slots],
                [setups[i].y0 for i in slots],
                [setups[i].t_save for i in slots],
                [setups[i].stop for i in slots],
                setups[chunk[0]].options,
                setups[chunk[0]].block,
            )
            for i, m in zip(chunk, runs):
                st, status = setups[i], m.outcome.status
                full = st.plan.model == "full"
                worst = float(np.max(st.grid.error_estimate(m.y[:, : st.system.n_nodes]))) if full else 0.0
                refine = refinement(st, worst, status)
                if refine is not None:
                    n, why = refine
                    finer.append(
                        dataclasses.replace(scenarios[i], solver=dataclasses.replace(scenarios[i].solver, grid_n=n))
                    )
                    finer_at.append(i)
                    whys.append(why)
                    continue
                series = observer(st)(m.t, m.y) if keep_series else observer(st)(m.t[-1:], m.y[-1:])
                steady = steady_summary(st, series, status, direct=False, y=m.y[-1])
                o = m.outcome
                solver = SolverStats(str(status), o.steps, o.rejected, o.wall_s, o.compile_s)  # run_s: the batch's
                results[i] = RunResult(
                    status,
                    status.message,
                    "",
                    series,
                    None,
                    st.grid.X * st.ref.l,
                    steady,
                    solver,
                    st,
                    note="not written: a batch run keeps its results in memory",
                    final_pressure=final_pressure(st, m.y[-1]),
                )
    if finer:
        for i, r in zip(finer_at, run_batch(finer, keep_series, batch, whys)):
            results[i] = r
    return results


__all__ = ["run_batch"]
