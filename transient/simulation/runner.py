"""One scenario's run: integrated with its recorders (HDF5, memory, progress), summarised, written in place, and
repeated on a finer grid where solver.grid_n = "auto" asks."""

from __future__ import annotations

import dataclasses
import os

from ..integration import interrupts
from ..integration.integrate import integrate
from ..integration.outcomes import Status
from ..io import output, storage
from ..io.recorders import HDF5Recorder, ProgressMeter, SeriesRecorder
from ..io.records import SolverStats
from ..io.scenario import Scenario
from ..physics import validity
from ..physics.params import FLAT_FIELDS
from . import plans
from .observation import observer
from .plans import output_path
from .refinement import grid_warnings, refinement, worst_spatial_error
from .result import RunResult
from .setup import Setup, build
from .summary import direct_steady, final_pressure, steady_summary


def run(
    scenario: Scenario,
    out_path: str | None = None,
    quiet: bool = True,
    setup: Setup | None = None,
    replace: bool = False,
    refined_from: str | None = None,
) -> RunResult:
    """Integrate a scenario, writing its trajectory to HDF5 as it goes; see README for the layout.

    The output path is checked before any work and locked for the run (`transient.io.output`); the run writes
    beside it and moves its file into place at the end, never replacing a successful trajectory by an
    unsuccessful one unless `replace`. SIGINT ends the run as interrupted with what it computed
    (`transient.integration.interrupts`); any other failure is recorded in the file as internal_error.

    With solver.grid_n = "auto", a full-model run whose spatial error estimate exceeds solver.accuracy is run once
    more on twice the grid (`refined_from` says why, in the file's /solver grid_reason)."""
    from .. import __version__

    chosen = out_path if out_path is not None else (setup.out_path if setup else output_path(scenario))
    target = output.check_output_path(chosen, scenario.inputs())
    with interrupts.deferred_sigint(), output.OutputLock(target):
        setup = setup or build(scenario, target)
        if refined_from:
            setup.plan.grid_reason = refined_from
        interrupts.stage("refined-startup" if refined_from else "startup")
        direct = direct_steady(setup)  # solved beside the integration, for the summary
        p, ref = scenario.parameters, setup.ref
        groups = {
            "parameters": {**p.flat(), **{f"{k}_units": u for k, u in FLAT_FIELDS.items()}},
            "reference": {
                "h_m": ref.h,
                "u_m_s": ref.u,
                "l_m": ref.l,
                "p_Pa": ref.p,
                "t_s": ref.t,
                "Lambda": ref.Lambda,
            },
            "solver": {
                "method": setup.options.method,
                "rtol": setup.options.rtol,
                "atol": setup.options.atol,
                "root_finder": setup.options.root_finder,
                "linear_solver": setup.options.linear_solver,
                "discretisation": setup.grid.kind,
                "grid_n": setup.grid.n,
                "domain_half_width": setup.grid.X_L,
                "map_scale": setup.grid.c,
                "grid_reason": setup.plan.grid_reason,
                "model": setup.plan.model,
                "accuracy": scenario.solver.accuracy,
            },
        }
        writer = storage.Writer(
            output.partial_path(target),
            grid_x=setup.grid.X * ref.l,
            save_pressure=setup.save_pressure,
            attrs={
                "scenario": scenario.resolved_toml(),
                "scenario_source": scenario.text,
                "scenario_path": scenario.path,
                "package_version": __version__,
                "wall_law": p.wall_law,
                "wall_law_reason": p.wall_law_reason,
                "model": setup.plan.model,
                "model_reason": setup.plan.choice.reason,
            },
            groups=groups,
        )
        memory = SeriesRecorder()
        recorders = [HDF5Recorder(writer), memory]
        if not quiet:
            recorders.append(ProgressMeter(setup.t_save[0], setup.t_save[-1], _describe(setup)))
        try:
            outcome = integrate(
                setup.system,
                setup.y0,
                setup.t_save,
                setup.options,
                setup.stop,
                recorders,
                setup.block,
                observe=observer(setup),
                include_start=True,
            )
            for r in recorders:
                r.close()
            interrupts.stage("finish")
            status = Status.interrupted if interrupts.requested() else outcome.status
            message = f"interrupted by {interrupts.signal_name()}" if status == "interrupted" else outcome.message
            series, pressure = memory.series, memory.pressure
            steady = steady_summary(setup, series, status, direct, outcome.y)
            indicators = validity.validity(p, series["h_f"], series["min_gap"], series["u_c"], pressure)
            warnings = (
                validity.warnings(indicators) + grid_warnings(setup, series) + plans.model_warnings(setup.plan, series)
            )
            if steady.direct_error is not None:
                warnings.append(
                    f"the direct steady solve (the summary's cross-check) failed, so the run stands alone: "
                    f"{steady.direct_error}"
                )
            solver = SolverStats(str(status), outcome.steps, outcome.rejected, outcome.wall_s, outcome.compile_s)
            flat = {k: v["value"] for k, v in indicators.items()} | {
                f"{k}_limit": v["limit"] for k, v in indicators.items()
            }
            writer.finish(
                str(status),
                message,
                {"steady": steady.as_dict(), "solver": solver.as_dict(), "validity": flat},
                attrs={"warnings": "\n".join(warnings)},
            )
            writer.close()
        except storage.WriteError:  # the file is gone; the target as it was
            raise
        except Exception as e:  # keep what was computed, say why it stopped, then let the error through
            writer.finish(str(Status.internal_error), f"{Status.internal_error.message}: {type(e).__name__}: {e}", {})
            writer.close()
            output.place(target, str(Status.internal_error), replace)
            raise
        path, note = output.place(target, str(status), replace)
    refine = refinement(setup, worst_spatial_error(series), status)
    if refine is not None and not interrupts.requested():
        # the output path gets the repeat, this run's answer; the first pass waits beside it
        n, why = refine
        first = output.kept_path(target, f"n{setup.grid.n}")
        os.replace(path, first)
        finer = dataclasses.replace(scenario, solver=dataclasses.replace(scenario.solver, grid_n=n))
        try:
            r = run(finer, out_path=target, quiet=quiet, replace=replace, refined_from=why)
        except BaseException:  # the repeat wrote nothing (interrupted before its start, or a bad refined grid)
            if not os.path.exists(path):
                os.replace(first, path)
            raise
        if r.status.succeeded:
            os.remove(first)
            return r
        note = f"{r.path!r} is the repeat at n = {n} ({r.status}); the first pass at n = {setup.grid.n} ({status}, too coarse) is kept as {first!r}"
        return dataclasses.replace(r, note=f"{note}; {r.note}" if r.note else note)
    return RunResult(
        status, message, path, series, pressure, setup.grid.X * ref.l, steady, solver, setup, note, warnings,
        final_pressure(setup, outcome.y),
    )  # fmt: skip


def _describe(setup: Setup):
    n, r = setup.system.n_nodes, setup.ref
    return lambda tau, y: f"t = {tau * r.t:.4g} s  h_f = {float(y[n]) * r.h:.5g} m"


__all__ = ["run"]
