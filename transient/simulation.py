"""A run: scenario -> reference scales, grid, wall law, system, consistent initial state -> integration with
recorders beside it (HDF5, memory, progress) -> a result in SI units. The layer that composes the stages; it
holds no defaults of its own (they are in `transient.io.settings`)."""

from __future__ import annotations

import dataclasses
import os
from typing import cast

import jax
import jax.numpy as jnp
import numpy as np

from . import _jax, defaults, planning  # noqa: F401
from .discretisation.films import build_film
from .discretisation.grids import FiniteVolume, Truncated
from .errors import SettingError
from .integration import interrupts
from .integration.integrate import integrate
from .integration.outcomes import Status
from .io import output, storage
from .io.recorders import HDF5Recorder, ProgressMeter, SeriesRecorder
from .io.scenario import Scenario
from .models import scenes
from .models.base import AbstractSystem
from .models.loads import Loads, Prescribed
from .models.reduced import ReducedSystem
from .models.rigid import RigidSystem, rigid_pressure, rigid_unknowns
from .models.systems import FilmSystem
from .physics import closed_forms as cf
from .physics import laws, validity
from .physics.params import FLAT_FIELDS
from .physics.reference import Reference
from .planning import BLOCK, MAX_BLOCKS, SOFT_LAMBDA_STAR, output_path  # noqa: F401


@dataclasses.dataclass
class Setup:
    """Everything a run needs: its plan (`transient.planning.Plan`: scenario, reference scales, grid, options, stop
    rules, save times, output), the system built on it and the initial state (reference units inside)."""

    plan: planning.Plan
    system: AbstractSystem
    y0: np.ndarray

    scenario = property(lambda self: self.plan.scenario)
    ref = property(lambda self: self.plan.ref)
    t_save = property(lambda self: self.plan.t_save)
    stop = property(lambda self: self.plan.stop)
    options = property(lambda self: self.plan.options)
    grid = property(lambda self: self.plan.grid)
    gap_time = property(lambda self: self.plan.gap_time)  # tau units
    save_pressure = property(lambda self: self.plan.save_pressure)
    out_path = property(lambda self: self.plan.out_path)
    block = property(lambda self: self.plan.block)  # saved times per integration block (at most MAX_BLOCKS blocks)


def build(scenario: Scenario, out_path: str | None = None, check: bool = False) -> Setup:
    """Turn a validated scenario into a ready-to-integrate setup (errors name the file, the key and its line).
    check=True validates everything but skips the consistent initial state (no JAX work)."""
    try:
        return _build(scenario, out_path, check)
    except SettingError as e:
        raise scenario.error(e) from None


def _build(scenario: Scenario, out_path: str | None, check: bool) -> Setup:
    pl = planning.plan(scenario, out_path)
    p, ref, grid = scenario.parameters, pl.ref, pl.grid
    loads = Loads(
        start=jnp.asarray(pl.start), end=jnp.asarray(pl.full), t0=jnp.asarray(0.0), duration=jnp.asarray(pl.ramp)
    )
    prescribed = None
    if pl.prescribed is not None:
        times, gaps, speeds = (jnp.asarray(v) for v in pl.prescribed)
        prescribed = Prescribed(times=times, gap=gaps, speed=speeds)
    kind = scenario.scene.kind
    if pl.model == "reduced":
        system = ReducedSystem(
            X=jnp.asarray(grid.X),
            eps=jnp.asarray(float(ref.Lambda)),
            loads=loads,
            theta_rate=jnp.asarray(pl.theta_rate),
            prescribed=prescribed,
            scene=kind,
        )
    elif pl.model == "full":
        system = FilmSystem(
            film=build_film(
                grid,
                laws.get(p.wall_law).film_operator(
                    float(ref.Lambda), grid, p.layer.thickness / ref.l, p.layer.poisson_ratio
                ),
            ),
            loads=loads,
            theta_rate=jnp.asarray(pl.theta_rate),
            gamma=jnp.asarray(pl.gamma),
            prescribed=prescribed,
            scene=kind,
        )
    else:
        system = RigidSystem(
            X=jnp.asarray(grid.X),
            loads=loads,
            theta_rate=jnp.asarray(pl.theta_rate),
            gap_time=jnp.asarray(pl.gap_time),
            prescribed=prescribed,
            scene=kind,
        )
    # initial state
    if pl.y_restart is not None:
        y0 = pl.y_restart
    elif pl.model != "full":
        y0 = np.array([pl.eta0, 0.0, 0.0])
    elif scenario.initial.kind == "rest":
        y0 = np.concatenate([np.zeros(grid.n + 1), [pl.eta0, 0.0, 0.0]])
    else:
        y0 = rigid_pressure_state(cast(FilmSystem, system), pl.eta0, grid)  # the full model's
    if pl.model == "full" and not check:
        y0 = consistent(cast(FilmSystem, system), y0)
    return Setup(pl, system, np.asarray(y0))


def rigid_pressure_state(system: FilmSystem, eta0: float, grid: Truncated | FiniteVolume) -> np.ndarray:
    """Start (a): the rigid-wall lubrication pressure at gap eta0 with the sliding and squeeze rates
    that carry the loads on a rigid wall (prescribed scene: the prescribed rates)."""
    args = (jnp.asarray(grid.X), jnp.asarray(eta0), system.loads, system.prescribed, system.scene)
    P = _jax.aot("rigid_start", _rigid_start, *args)[0](*args)  # one program, not some twenty eager operations
    return np.concatenate([np.asarray(P), [eta0, 0.0, 0.0]])


def _rigid_start(X, eta0, loads, prescribed, scene):
    V, deta, _ = rigid_unknowns(0.0, eta0, loads, prescribed, scene)
    return rigid_pressure(X, eta0, V, deta)


def consistent(system: FilmSystem, y0: np.ndarray, iterations: int = 12) -> np.ndarray:
    """Adjust the symmetric part of the pressure (by a multiple alpha of 1/H^2, the squeeze shape) until the
    discrete lift, tails included, equals the load at t = 0. Drag and torque hold by construction.

    The lift residual is read from the run's own observation program (`observe`, needed for the run anyway, so
    the start costs no program of its own) and solved for alpha by the secant method: the residual is nearly
    affine in alpha, so it converges in two or three evaluations, to the round-off of the lift."""
    if scenes.get(system.scene).kinematics_given:  # no loads to balance
        return y0
    y0 = np.asarray(y0, dtype=float)
    n = system.n_nodes
    shape = np.zeros_like(y0)
    shape[:n] = 1.0 / (y0[n] + np.asarray(system.film.X) ** 2) ** 2
    program: list = []

    def residual(alpha):
        obs = observe(system, np.zeros(1), (y0 + alpha * shape)[None, :], program)
        return float(obs["lift"][0] - obs["load_lift"][0]), abs(float(obs["load_lift"][0]))

    a0, (r0, load) = 0.0, residual(0.0)
    a1 = 1e-3
    r1, _ = residual(a1)
    for _ in range(iterations):
        if abs(r1) <= 1e-15 * max(load, 1.0) or r1 == r0:
            break
        a0, r0, a1 = a1, r1, a1 - r1 * (a1 - a0) / (r1 - r0)
        r1, _ = residual(a1)
    return y0 + a1 * shape


@dataclasses.dataclass
class RunResult:
    """The outcome of `run`: status, message, the trajectory (SI arrays) and summaries."""

    status: Status
    message: str
    path: str
    series: dict
    pressure: np.ndarray | None
    grid_x: np.ndarray
    steady: dict
    solver: dict
    setup: Setup
    note: str = ""  # where the file went, when it did not replace the target
    warnings: list = dataclasses.field(default_factory=list)  # validity indicators over their limits


def to_si(setup: Setup, ts: np.ndarray, obs: dict) -> dict:
    """Observations (reference units) -> the SI series of storage.SERIES.

    Residuals of the balances are relative to the full loads (the end of any ramp): lift to
    F_g cos(alpha), drag and torque (over a) to F_g sin(alpha) (F_g = rho* g pi a^2). A prescribed-kinematics scene imposes
    no load, so its lift and drag residuals are 0 and its torque residual is relative to the drag.
    """
    r, a = setup.ref, setup.scenario.parameters.cylinder.radius
    end = np.asarray(setup.system.loads.end)
    if scenes.get(setup.system.scene).kinematics_given:
        zero = np.zeros_like(obs["lift"])
        res_lift, res_drag = zero, zero
        drag_scale = np.maximum(np.max(np.abs(obs["drag"])), defaults.FLOOR)
    else:
        res_lift = (obs["lift"] - obs["load_lift"]) / abs(end[0])
        res_drag = (obs["drag"] - obs["load_drag"]) / abs(end[1])
        drag_scale = abs(end[1])
    return {
        "t": ts * r.t,
        "x": obs["Xc"] * r.l,
        "h_f": obs["eta"] * r.h,
        "theta": obs["theta"],
        "u_c": 0.5 * (obs["V"] + obs["W"]) * r.u,
        "omega": 0.5 * (obs["V"] - obs["W"]) * r.u / a,
        "dh_f_dt": obs["deta"] * r.h / r.t,
        "lift": obs["lift"] * r.lift,
        "drag": obs["drag"] * r.shear_force,
        "torque": obs["shear"] * r.torque,
        "load_lift": obs["load_lift"] * r.lift,
        "load_drag": obs["load_drag"] * r.shear_force,
        "load_torque": -obs["load_torque"] * r.torque,  # the external torque (hydrodynamic + external = 0)
        "min_gap": obs["min_gap"] * r.h,
        "steady_measure": obs["steady_measure"],
        "residual_lift": res_lift,
        "residual_drag": res_drag,
        "residual_torque": (obs["shear"] - obs["load_torque"]) / drag_scale,
    }


def observer(setup: Setup):
    """(ts, ys) -> the SI series of a block (and the pressure [Pa] when the run saves it): the recorders' view."""

    program: list = []  # the run's observation program, looked up once (its key costs a repr of the system)

    def observe_si(ts, ys):
        obs = observe(setup.system, ts, ys, program)
        block = to_si(setup, np.asarray(ts), obs)
        full = setup.plan.model == "full"
        block["spatial_error"] = setup.grid.error_estimate(obs["pressure"]) if full else np.zeros(len(ts))
        if setup.save_pressure:
            block["pressure"] = obs["pressure"] * setup.ref.p
        return block

    return observe_si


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
    from . import __version__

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
            steady = steady_summary(setup, series, status, direct)
            indicators = validity.validity(p, series["h_f"], series["min_gap"], series["u_c"], pressure)
            warnings = validity.warnings(indicators) + _grid_warnings(setup, series) + _model_warnings(setup, series)
            if "direct_error" in steady:
                warnings.append(
                    f"the direct steady solve (the summary's cross-check) failed, so the run stands alone: "
                    f"{steady['direct_error']}"
                )
            solver = {
                "status": str(status),
                "steps": outcome.steps,
                "rejected_steps": outcome.rejected,
                "run_s": outcome.wall_s,
                "compile_s": outcome.compile_s,
            }
            flat = {k: v["value"] for k, v in indicators.items()} | {
                f"{k}_limit": v["limit"] for k, v in indicators.items()
            }
            writer.finish(
                str(status),
                message,
                {"steady": steady, "solver": solver, "validity": flat},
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
    refine = _refinement(setup, _worst_spatial_error(series), status)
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
        status, message, path, series, pressure, setup.grid.X * ref.l, steady, solver, setup, note, warnings
    )


def run_batch(
    scenarios: list[Scenario], keep_series: bool = False, batch: int = 16, refined_from: list | None = None
) -> list:
    """Integrate several scenarios in this process without writing files: per scenario a `RunResult` (path "",
    no pressure, no validity warnings; its steady summary without the direct steady solve) or the exception its
    set-up raised. Scenarios whose systems share one structure (model, grid, scene, wall law, method, number of
    save times) run together, `batch` at a time, in one vmapped program (`integrate.integrate_batch`); each gets
    the outcome and saved points that `run` gives it alone, to round-off. `keep_series`: the whole SI series,
    else only its final point. solver.grid_n = "auto" refines as `run` does, in a second batch."""
    from ._jax import structure_key
    from .integration.integrate import integrate_batch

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
                refine = _refinement(st, worst, status)
                if refine is not None:
                    n, why = refine
                    finer.append(
                        dataclasses.replace(scenarios[i], solver=dataclasses.replace(scenarios[i].solver, grid_n=n))
                    )
                    finer_at.append(i)
                    whys.append(why)
                    continue
                series = observer(st)(m.t, m.y) if keep_series else observer(st)(m.t[-1:], m.y[-1:])
                steady = steady_summary(st, series, status, direct=False)
                solver = {
                    "status": str(status),
                    "steps": m.outcome.steps,
                    "rejected_steps": m.outcome.rejected,
                    "run_s": m.outcome.wall_s,  # the batch's
                    "compile_s": m.outcome.compile_s,
                }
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
                )
    if finer:
        for i, r in zip(finer_at, run_batch(finer, keep_series, batch, whys)):
            results[i] = r
    return results


RELAX_LONGER = 10.0
"""How much longer than the default end time a relaxation goes on when the default was too short (`relax`)."""


def relax(scenario: Scenario) -> RunResult:
    """The steady state by relaxation (pseudo-transient continuation): the scenario's transient run to its steady
    stop in this process, no file written (`run_batch`); what `transient steady` falls back on where the direct
    Newton solve fails. A scenario that sets no end time and reaches the default one unsettled (the time scales
    of a deep contact are not the closed form's) runs once more, RELAX_LONGER times as long. Its status says
    whether it reached the steady state. Where the scenario leaves the start to the default and the default (twice
    the closed-form gap) is beyond lubrication (the closed form's gap is no estimate of a deep contact's), it starts
    at half the largest gap lubrication allows instead: where a relaxation starts does not change where it ends."""
    stop = scenario.stop
    scenario = _lubricated_start(scenario)
    r = _relaxed(scenario)
    if r.status == "t_end" and stop.t_end_s is None and stop.t_end_gap_times is None:
        longer = dataclasses.replace(stop, t_end_gap_times=planning.DEFAULT_T_END_GAP_TIMES * RELAX_LONGER)
        first, r = r, _relaxed(dataclasses.replace(scenario, stop=longer))
        if r.status == "t_end":
            r = _settled(first, r)
    return r


RELAX_AGREEMENT = 1e-9
"""A relaxation whose state at its default end time and at RELAX_LONGER times it agree to this (relative) has
settled, whatever its rate criterion reads (`_settled`)."""


def _settled(first: RunResult, longer: RunResult) -> RunResult:
    """`longer` as steady where it ends where `first` (the same run, stopped RELAX_LONGER times sooner) ended, to
    RELAX_AGREEMENT in u_c, Omega and h_f (h_f against the film's scale max(|h_f|, h_min): a deep contact's h_f may
    be near 0). The rate criterion can sit above stop.steady_tol at its round-off floor when its unit, the gap time
    of the thin-layer closed form, is far from a deep contact's; the state's change over 9 of its end times is the
    direct measure of having settled. Else `longer` as it is."""
    a, b = first.steady, longer.steady
    film = max(abs(b["h_f"]), b.get("h_min") or 0.0)
    change = max(
        abs(b["u_c"] - a["u_c"]) / abs(b["u_c"]),
        abs(b["omega"] - a["omega"]) / max(abs(b["omega"]), defaults.FLOOR),
        abs(b["h_f"] - a["h_f"]) / film,
    )
    if not change <= RELAX_AGREEMENT:
        return longer
    message = (
        f"steady state reached: the state at {RELAX_LONGER:g} times the default end time equals the one at the "
        f"default end time to {change:.2g} (relative), while the rate criterion stayed at its round-off floor "
        f"(above stop.steady_tol)"
    )
    return dataclasses.replace(longer, status=Status.steady, message=message)


def _lubricated_start(scenario: Scenario) -> Scenario:
    """The scenario, or, where its default start is refused as beyond lubrication, the same started at half the
    largest gap allowed (`planning.MAX_GAP_OVER_RADIUS`)."""
    ini, p = scenario.initial, scenario.parameters
    if ini.gap_over_steady is not None or ini.gap_m is not None or ini.kind != "rigid_pressure":
        return scenario
    if not p.layer.compliant or scenes.get(scenario.scene.kind).kinematics_given:
        return scenario
    limit = planning.MAX_GAP_OVER_RADIUS * p.cylinder.radius  # the plan's test of the default start
    if planning.DEFAULT_GAP_OVER_STEADY * Reference.for_parameters(p).h <= limit:
        return scenario
    return dataclasses.replace(scenario, initial=dataclasses.replace(ini, gap_m=0.5 * limit))


def _relaxed(scenario: Scenario) -> RunResult:
    r = run_batch([scenario])[0]
    if isinstance(r, Exception):
        raise r
    return r


def _grid_error_limit(setup: Setup) -> float:
    """The spatial error estimate above which a grid is too coarse: solver.accuracy on the spectral grid (its
    largest value over a run is within a factor ~4 of the spin's largest error, docs/model.md section 6); finite
    volumes keep their own, 1e-5 (their spin's error is ~100x their estimate)."""
    return setup.scenario.solver.accuracy if setup.grid.kind == "spectral" else setup.grid.error_warning


def _worst_spatial_error(series: dict) -> float | None:
    """The largest spatial error estimate over a run's saved points (None when none was saved)."""
    return float(np.max(series["spatial_error"])) if len(series["spatial_error"]) else None


def _refinement(setup: Setup, worst: float | None, status) -> tuple[int, str] | None:
    """(n, why) for the one refinement of solver.grid_n = "auto" (`worst`: the run's largest spatial error
    estimate), or None."""
    sv = setup.scenario.solver
    if sv.grid_n != "auto" or setup.plan.model != "full" or setup.grid.kind != "spectral":
        return None
    if str(status) not in ("steady", "t_end", "contact") or worst is None:
        return None
    limit, n = _grid_error_limit(setup), setup.grid.n
    if worst <= limit or 2 * n > setup.grid.n_max:
        return None
    return 2 * n, (
        f"{setup.plan.grid_reason}; its spatial error estimate reached {worst:.2g} > solver.accuracy = {limit:g}, "
        f"so the run was repeated at n = {2 * n}"
    )


def _model_warnings(setup: Setup, series: dict) -> list[str]:
    """A forced model whose estimated error exceeds the accuracy target, and a reduced run whose local compliance
    left the range of its series (`planning.model_warnings`, which `check` gives before the run)."""
    return planning.model_warnings(setup.plan, series)


def _grid_warnings(setup: Setup, series: dict) -> list[str]:
    worst = float(np.max(series["spatial_error"])) if len(series["spatial_error"]) else 0.0
    if worst <= _grid_error_limit(setup):
        return []
    return [
        f"spatial error estimate {worst:.2g} exceeds {_grid_error_limit(setup):g} on the {setup.grid.kind} grid "
        f"(solver.grid_n = {setup.grid.n}): it may not resolve this scene; refine it"
    ]


def _describe(setup: Setup):
    n, r = setup.system.n_nodes, setup.ref
    return lambda tau, y: f"t = {tau * r.t:.4g} s  h_f = {float(y[n]) * r.h:.5g} m"


def _observe_block(system, ts, ys):
    return jax.vmap(system.observe)(ts, ys)


def observe(system: AbstractSystem, ts, ys, program: list | None = None) -> dict:
    """system.observe at each (t, y), evaluated in padded blocks of BLOCK so one compilation serves all.
    `program`: a list the caller keeps across calls on one system, holding the compiled program once looked up."""
    ts, ys = np.asarray(ts, float), np.asarray(ys, float)
    k = len(ts)
    pad = (-k) % BLOCK
    tp = np.concatenate([ts, np.repeat(ts[-1:], pad)])
    yp = np.concatenate([ys, np.repeat(ys[-1:], pad, axis=0)])
    out = None
    if program:
        f = program[0]
    else:
        f = _jax.aot("observe_block", _observe_block, system, jnp.asarray(tp[:BLOCK]), jnp.asarray(yp[:BLOCK]))[0]
        if program is not None:
            program.append(f)
    for b in range(0, len(tp), BLOCK):  # every block has the same shapes: one lookup serves them all
        o = f(system, jnp.asarray(tp[b : b + BLOCK]), jnp.asarray(yp[b : b + BLOCK]))
        o = {key: np.asarray(v) for key, v in o.items()}
        out = o if out is None else {key: np.concatenate([out[key], o[key]]) for key in o}
    return {key: v[:k] for key, v in out.items()}


def direct_steady(setup: Setup):
    """The direct Newton steady state of the setup's parameters started in a background thread, where the summary
    will use it (compliant layer, torque-free scene), else None: a future whose result is the steady state.

    It needs programs of its own (one per grid and mode, residual, Jacobian and observables together: three for
    the default scene), which load and run while the main thread integrates: on two or more cores the comparison
    then costs little of the run's wall time."""
    p = setup.scenario.parameters
    if not p.layer.compliant or not scenes.get(setup.system.scene).buoyancy_steady:
        return None
    import concurrent.futures

    from .models.steady import steady_state

    pool = concurrent.futures.ThreadPoolExecutor(1, thread_name_prefix="transient-direct-steady")
    future = pool.submit(steady_state, p)
    pool.shutdown(wait=False)  # the thread ends with its solve
    return future


def steady_summary(setup: Setup, series: dict, status: str, direct=True) -> dict:
    """Final values beside the closed forms and the direct Newton steady state where it applies (`direct`: True
    to solve it here, a future from `direct_steady`, or False/None for none)."""
    p = setup.scenario.parameters
    out = {
        "u_c": series["u_c"][-1],
        "h_f": series["h_f"][-1],
        "omega": series["omega"][-1],
        "h_min": series["min_gap"][-1],
        "t_final": series["t"][-1],
        "reached": status == "steady",
    }
    if p.layer.compliant:
        c = cf.buoyancy_closed_form(p)
        out.update(u_c_closed=c.u_c, h_f_closed=c.h_f, omega_closed=c.omega, Lambda_star=c.Lambda_star)
        out["closed_form_law"] = c.law
        out["closed_form_applies"] = cf.closed_form_applies(p, c)
        for k in ("u_c", "h_f", "omega"):
            out[f"rel_diff_{k}"] = out[k] / out[f"{k}_closed"] - 1.0
        if out["h_f"] > 0:  # undefined for a cylinder below the undeformed surface (no NaN in the summary)
            out["Lambda"] = laws.get(p.wall_law).Lambda(p, out["u_c"], out["h_f"])
        if direct and scenes.get(setup.system.scene).buoyancy_steady:
            from .models.steady import steady_state

            try:
                d = steady_state(p) if direct is True else direct.result()
            except Exception as e:  # noqa: BLE001 - a cross-check: its failure is a warning beside the run's result
                out["direct_error"] = f"{type(e).__name__}: {e}"
                return out
            out.update(u_c_direct=d.u_c, h_f_direct=d.h_f, omega_direct=d.omega, h_min_direct=d.h_min)
            out.update(contact_half_width_direct=d.half_width, direct_method=d.method)
            for k in ("u_c", "h_f", "omega"):
                out[f"rel_diff_{k}_direct"] = out[k] / out[f"{k}_direct"] - 1.0
    return out


__all__ = [
    "RunResult",
    "Setup",
    "build",
    "direct_steady",
    "observe",
    "observer",
    "relax",
    "run",
    "run_batch",
    "steady_summary",
    "to_si",
]
