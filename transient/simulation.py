"""A run: scenario -> reference scales, grid, system, consistent initial state -> integration with
the trajectory streamed to HDF5 -> a result in SI units. (The PyBaMM-style `Simulation` layer.)"""

from __future__ import annotations

import dataclasses
import math
import os
import sys
import time

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from . import _jax  # noqa: F401
from . import closed_forms as cf
from . import storage
from .film import FiniteVolume, Reference, Truncated, make_grid
from .integrate import LINEARLY_IMPLICIT, SolverOptions, StopRules, integrate
from .params import FLAT_FIELDS
from .scenario import Scenario, ScenarioError
from .system import SCENES, Loads, Prescribed, RigidSystem, System, rigid_pressure, rigid_unknowns

INITIAL_KINDS = ("rigid_pressure", "rest", "restart")
SPACINGS = ("log", "linear")
BLOCK = 10


# Above this closed-form Lambda* the default spectral grid is n = 128, not 64. Measured relaxed-state error of
# n = 64 against the direct steady state (n = 128 agrees to <= 1e-9): 3e-9 at Lambda* = 0.495, 7e-8 at 0.7,
# 2e-6 at 1 (steady Lambda 0.84, 2.15, 17.5).
SOFT_LAMBDA_STAR = 0.6


class RunSetupError(ValueError):
    """A scenario whose run settings are inconsistent (names the key and what is allowed)."""


def _get(table, section, key, default):
    return table.get(section, {}).get(key, default)


def _positive(value, what, lo=0.0, hi=math.inf, closed_lo=False):
    ok = (value >= lo if closed_lo else value > lo) and value <= hi
    if not ok:
        raise RunSetupError(f"{what} = {value!r} is invalid: allowed {'[' if closed_lo else '('}{lo:g}, {hi:g}]")
    return value


@dataclasses.dataclass
class Setup:
    """Everything a run needs, built from a scenario (reference units inside)."""

    scenario: Scenario
    ref: Reference
    system: object
    y0: np.ndarray
    t_save: np.ndarray
    stop: StopRules
    options: SolverOptions
    grid: Truncated | FiniteVolume
    gap_time: float  # tau units
    save_pressure: bool
    out_path: str


def build(scenario: Scenario, out_path: str | None = None, check: bool = False) -> Setup:
    """Turn a validated scenario into a ready-to-integrate setup (errors name the file and the key).
    check=True validates everything but skips the consistent initial state (no JAX work)."""
    try:
        return _build(scenario, out_path, check)
    except ScenarioError:
        raise
    except ValueError as e:  # RunSetupError and the range checks of the grid and solver options
        raise RunSetupError(f"{scenario.path}: {e}") from None


def _build(scenario: Scenario, out_path: str | None, check: bool) -> Setup:
    t, p = scenario.table, scenario.parameters
    kind = _get(t, "initial", "kind", "rigid_pressure")
    if kind not in INITIAL_KINDS:
        raise RunSetupError(f"initial.kind = {kind!r} is invalid: allowed {list(INITIAL_KINDS)}")
    scene = _get(t, "scene", "kind", "torque_free")
    if scene not in SCENES:
        raise RunSetupError(f"scene.kind = {scene!r} is invalid: allowed {list(SCENES)}")
    compliant = p.layer.kappa > 0

    gap_m = _get(t, "initial", "gap_m", None)
    gap_ratio = _get(t, "initial", "gap_over_steady", None)
    if gap_m is not None and gap_ratio is not None:
        raise RunSetupError("initial.gap_m and initial.gap_over_steady both given: allowed one of them")
    if scene == "prescribed":
        times, gaps, speeds = (np.asarray(_get(t, "scene", k, []), float) for k in ("times_s", "gap_m", "speed_m_s"))
        if not (len(times) >= 2 and len(times) == len(gaps) == len(speeds)):
            raise RunSetupError("scene.times_s, scene.gap_m, scene.speed_m_s: allowed equal-length lists of at least 2 values")
        if np.any(np.diff(times) <= 0) or times[0] != 0.0:
            raise RunSetupError(f"scene.times_s = {times.tolist()} is invalid: allowed increasing, starting at 0")
        if np.any(gaps <= 0):
            raise RunSetupError(f"scene.gap_m = {gaps.tolist()} is invalid: allowed values in (0, inf)")
        gap_m = float(gaps[0])
    if not compliant and gap_m is None:
        raise RunSetupError("a rigid wall (layer.thickness_m = 0) has no steady gap: give initial.gap_m")
    ref = Reference.for_parameters(p) if compliant else Reference.for_parameters(p, h=gap_m)
    if gap_m is None:
        gap_m = ref.h * (2.0 if gap_ratio is None else _positive(gap_ratio, "initial.gap_over_steady", 0, 1e3))
    _positive(gap_m, "initial.gap_m", 0, 0.1 * p.cylinder.radius)
    eta0 = gap_m / ref.h

    # loads in reference units
    W, alpha = p.weight, p.incline.alpha
    torque = _get(t, "scene", "torque_N", 0.0)
    if torque != 0.0 and scene != "torque":
        raise RunSetupError(f"scene.torque_N = {torque!r} needs scene.kind = 'torque'")
    # third component: the hydrodynamic torque the balance asks for, minus the external torque
    full = np.array([W * math.cos(alpha) / ref.lift, W * math.sin(alpha) / ref.shear_force, -torque / ref.torque])
    gap_time = 1.0 / ref.Lambda if compliant else 3.0 * math.pi / full[0]

    ramp_s = _get(t, "initial", "load_ramp_s", None)
    ramp_gt = _get(t, "initial", "load_ramp_gap_times", None)
    if ramp_s is not None and ramp_gt is not None:
        raise RunSetupError("initial.load_ramp_s and initial.load_ramp_gap_times both given: allowed one of them")
    ramp = (ramp_s / ref.t) if ramp_s is not None else (ramp_gt * gap_time if ramp_gt is not None else None)

    # grid and system
    sv = t.get("solver", {})
    discretisation = sv.get("discretisation", "spectral")
    grid_n = sv.get("grid_n")
    if grid_n is None and discretisation == "spectral" and compliant and ref.Lambda > SOFT_LAMBDA_STAR:
        grid_n = 128  # the deformation sharpens the pressure: see SOFT_LAMBDA_STAR
    grid = make_grid(discretisation, grid_n, sv.get("domain_half_width", 30.0), sv.get("map_scale", 1.0))
    method = sv.get("method", SolverOptions.method)
    structured = grid.kind == "finite_volume" and method in LINEARLY_IMPLICIT
    options = SolverOptions(
        method=method,
        linear_solver=sv.get("linear_solver", "woodbury" if structured else "dense"),
        rtol=sv.get("rtol", 1e-8),
        atol=sv.get("atol", 1e-11),
        root_finder=sv.get("root_finder", "state"),
        max_steps=sv.get("max_steps", 200_000),
    )
    if options.linear_solver == "woodbury" and grid.kind != "finite_volume":
        raise RunSetupError(f"solver.linear_solver = 'woodbury' needs solver.discretisation = 'finite_volume', "
                            f"not {grid.kind!r}: allowed 'dense' on the spectral grid")
    a = p.cylinder.radius
    prescribed = None
    if scene == "prescribed":
        prescribed = Prescribed(times=jnp.asarray(times / ref.t), gap=jnp.asarray(gaps / ref.h), speed=jnp.asarray(speeds / ref.u))

    start = full.copy()
    if kind == "rest":
        start = np.zeros(3)
        ramp = 0.05 * gap_time if ramp is None else ramp
    y_restart = None
    if kind == "restart":
        y_restart, start = _restart_state(scenario, ref, grid, compliant)
        ramp = 0.05 * gap_time if ramp is None else ramp
    ramp = 0.0 if ramp is None else _positive(ramp, "initial.load_ramp", 0.0, closed_lo=True)
    if scene == "prescribed":
        start = full = np.zeros(3)
    loads = Loads(start=jnp.asarray(start), end=jnp.asarray(full), t0=jnp.asarray(0.0), duration=jnp.asarray(ramp))
    theta_rate = jnp.asarray(ref.l / (2.0 * a))
    if compliant:
        film = grid.build_film(ref.Lambda)
        stab = sv.get("lift_stabilisation", 1e10)
        system = System(film=film, loads=loads, theta_rate=theta_rate, gamma=jnp.asarray(_positive(stab, "solver.lift_stabilisation", 0, 1e12) / ref.Lambda),
                        prescribed=prescribed, scene=scene)
    else:
        system = RigidSystem(X=jnp.asarray(grid.X), loads=loads, theta_rate=theta_rate, prescribed=prescribed, scene=scene)

    # initial state
    if y_restart is not None:
        y0 = y_restart
    elif not compliant:
        y0 = np.array([eta0, 0.0, 0.0])
    elif kind == "rest":
        y0 = np.concatenate([np.zeros(grid.n + 1), [eta0, 0.0, 0.0]])
    else:
        y0 = rigid_pressure_state(system, eta0, grid)
    if compliant and not check:
        y0 = consistent(system, y0)

    # stopping and saving
    st = t.get("stop", {})
    if "t_end_s" in st and "t_end_gap_times" in st:
        raise RunSetupError("stop.t_end_s and stop.t_end_gap_times both given: allowed one of them")
    t_end = st["t_end_s"] / ref.t if "t_end_s" in st else st.get("t_end_gap_times", 100.0) * gap_time
    _positive(t_end, "stop.t_end", 0)
    if "contact_gap_m" in st:
        contact = _positive(st["contact_gap_m"], "stop.contact_gap_m", 0) / ref.h
    else:
        contact = _positive(st.get("contact_gap_over_reference", 1e-2), "stop.contact_gap_over_reference", 0, 1)
    # steady is checked once the load ramp and twenty elastic times (Lambda_r t_r each) are over
    after = ramp + (20.0 * ref.Lambda if compliant else 0.0)
    stop = StopRules(t_end=t_end, steady_tol=_positive(st.get("steady_tol", 1e-9), "stop.steady_tol", 0, 1), steady_after=after, contact_gap=contact)
    out = t.get("output", {})
    samples = _positive(out.get("samples", 200), "output.samples", 1, 10**6)
    samples = BLOCK * math.ceil(samples / BLOCK)
    spacing = out.get("spacing", "log")
    if spacing not in SPACINGS:
        raise RunSetupError(f"output.spacing = {spacing!r} is invalid: allowed {list(SPACINGS)}")
    if spacing == "log":
        first = _positive(out.get("first_sample_gap_times", 1e-4), "output.first_sample_gap_times", 0, 1) * gap_time
        t_save = np.geomspace(min(first, t_end / 10), t_end, samples)
    else:
        t_save = np.linspace(t_end / samples, t_end, samples)
    if out_path is None:
        out_path = out.get("path") or os.path.join("outputs", os.path.splitext(os.path.basename(scenario.path))[0] + ".h5")
    return Setup(scenario, ref, system, np.asarray(y0), t_save, stop, options, grid, gap_time, out.get("save_pressure", True), out_path)


def rigid_pressure_state(system: System, eta0: float, grid: Truncated | FiniteVolume) -> np.ndarray:
    """Start (a): the rigid-wall lubrication pressure at gap eta0 with the sliding and squeeze rates
    that carry the loads on a rigid wall (prescribed scene: the prescribed rates)."""
    V, deta, _ = rigid_unknowns(0.0, eta0, system.loads, system.prescribed, system.scene)
    P = rigid_pressure(grid.X, eta0, V, deta)
    return np.concatenate([np.asarray(P), [eta0, 0.0, 0.0]])


def consistent(system: System, y0: np.ndarray, iterations: int = 6) -> np.ndarray:
    """Adjust the symmetric part of the pressure (by a multiple of 1/H^2, the squeeze shape) until the
    discrete lift, tails included, equals the load at t = 0. Drag and torque hold by construction."""
    if system.scene == "prescribed":
        return y0
    y0 = jnp.asarray(y0)
    n = system.n_nodes
    shape = 1.0 / (y0[n] + system.film.X**2) ** 2

    def residual(alpha):
        y = y0.at[:n].add(alpha * shape)
        return system.solve(0.0, y)[1]["lift"] - system.loads(0.0)[0]

    alpha = 0.0
    f = jax.jit(jax.value_and_grad(residual))
    for _ in range(iterations):
        r, g = f(alpha)
        if g == 0:
            break
        alpha = alpha - float(r) / float(g)
    return np.asarray(y0.at[:n].add(alpha * shape))


def _restart_state(scenario: Scenario, ref: Reference, grid: Truncated | FiniteVolume, compliant: bool):
    """Start (c): the last state of an earlier trajectory, interpolated onto this grid; returns the
    state and the earlier run's loads (reference units of this run), the start of the ramp."""
    path = scenario.table.get("initial", {}).get("restart_file")
    if not path:
        raise RunSetupError("initial.kind = 'restart' needs initial.restart_file")
    if not os.path.isabs(path):
        path = os.path.join(os.path.dirname(os.path.abspath(scenario.path)), path)
    try:
        old = storage.load(path)
    except storage.TrajectoryFileError as e:
        raise RunSetupError(f"initial.restart_file: {e}") from None
    if len(old.t) == 0:
        raise RunSetupError(f"initial.restart_file = {path!r} holds no saved state")
    if old.pressure is None:
        raise RunSetupError(f"initial.restart_file = {path!r} was written without the pressure (output.save_pressure = false)")
    start = np.array([old.load_lift[-1] / ref.lift, old.load_drag[-1] / ref.shear_force, -old.load_torque[-1] / ref.torque])
    state = [old.h_f[-1] / ref.h, old.x[-1] / ref.l, old.theta[-1]]
    if not compliant:
        return np.array(state), start
    x_new = grid.X * ref.l
    P = np.interp(x_new, old.grid_x, old.pressure[-1], left=0.0, right=0.0) / ref.p
    return np.concatenate([P, state]), start


@dataclasses.dataclass
class RunResult:
    """The outcome of `run`: status, message, the trajectory (SI arrays) and summaries."""

    status: str
    message: str
    path: str
    series: dict
    pressure: np.ndarray | None
    grid_x: np.ndarray
    steady: dict
    solver: dict
    setup: Setup


def to_si(setup: Setup, ts: np.ndarray, obs: dict) -> dict:
    """Observations (reference units) -> the SI series of storage.SERIES.

    Residuals of the balances are relative to the full loads (the end of any ramp): lift to
    W cos(alpha), drag and torque (over a) to W sin(alpha). A prescribed-kinematics scene imposes
    no load, so its lift and drag residuals are 0 and its torque residual is relative to the drag.
    """
    r, a = setup.ref, setup.scenario.parameters.cylinder.radius
    end = np.asarray(setup.system.loads.end)
    if setup.system.scene == "prescribed":
        zero = np.zeros_like(obs["lift"])
        res_lift, res_drag = zero, zero
        drag_scale = np.maximum(np.max(np.abs(obs["drag"])), 1e-300)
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


def run(scenario: Scenario, out_path: str | None = None, quiet: bool = True, setup: Setup | None = None) -> RunResult:
    """Integrate a scenario, writing its trajectory to HDF5 as it goes; see README for the layout."""
    from . import __version__

    setup = setup or build(scenario, out_path)
    p = scenario.parameters
    os.makedirs(os.path.dirname(os.path.abspath(setup.out_path)), exist_ok=True)
    ref = setup.ref
    groups = {
        "parameters": {**p.flat(), **{f"{k}_units": u for k, u in FLAT_FIELDS.items()}},
        "reference": {"h_m": ref.h, "u_m_s": ref.u, "l_m": ref.l, "p_Pa": ref.p, "t_s": ref.t, "Lambda": ref.Lambda},
        "solver": {
            "method": setup.options.method, "rtol": setup.options.rtol, "atol": setup.options.atol,
            "root_finder": setup.options.root_finder, "linear_solver": setup.options.linear_solver, "discretisation": setup.grid.kind, "grid_n": setup.grid.n,
            "domain_half_width": setup.grid.X_L, "map_scale": setup.grid.c, "model": "film" if p.layer.kappa > 0 else "rigid",
        },
    }
    writer = storage.Writer(
        setup.out_path, grid_x=setup.grid.X * ref.l, save_pressure=setup.save_pressure,
        attrs={"scenario": scenario.resolved_toml(), "scenario_source": scenario.text, "scenario_path": scenario.path,
               "package_version": __version__},
        groups=groups,
    )
    kept = {"series": [], "pressure": []}

    def on_block(ts, ys):
        obs = observe(setup.system, ts, ys)
        block = to_si(setup, np.asarray(ts), obs)
        if setup.save_pressure:
            block["pressure"] = obs["pressure"] * ref.p
        writer.append(block)
        kept["series"].append({k: v for k, v in block.items() if k != "pressure"})
        kept["pressure"].append(block.get("pressure"))

    progress = None if quiet else _Progress(setup)
    try:
        on_block(np.array([0.0]), setup.y0[None, :])
        outcome = integrate(setup.system, setup.y0, setup.t_save, setup.options, setup.stop, on_block, BLOCK,
                            progress=progress)
        if progress:
            progress.close()
        series = {k: np.concatenate([b[k] for b in kept["series"]]) for k in storage.SERIES}
        pressure = np.concatenate(kept["pressure"]) if setup.save_pressure else None
        steady = steady_summary(setup, series, outcome.status)
        solver = {"status": outcome.status, "steps": outcome.steps, "rejected_steps": outcome.rejected,
                  "run_s": outcome.wall_s, "compile_s": outcome.compile_s}
        writer.finish(outcome.status, outcome.message, {"steady": steady, "solver": solver})
    finally:
        writer.close()
    return RunResult(outcome.status, outcome.message, setup.out_path, series, pressure, setup.grid.X * ref.l, steady, solver, setup)


@eqx.filter_jit
def _observe_block(system, ts, ys):
    return jax.vmap(system.observe)(ts, ys)


def observe(system, ts, ys) -> dict:
    """system.observe at each (t, y), evaluated in padded blocks of BLOCK so one compilation serves all."""
    ts, ys = np.asarray(ts, float), np.asarray(ys, float)
    k = len(ts)
    pad = (-k) % BLOCK
    tp = np.concatenate([ts, np.repeat(ts[-1:], pad)])
    yp = np.concatenate([ys, np.repeat(ys[-1:], pad, axis=0)])
    out = None
    for b in range(0, len(tp), BLOCK):
        o = _observe_block(system, jnp.asarray(tp[b : b + BLOCK]), jnp.asarray(yp[b : b + BLOCK]))
        o = {key: np.asarray(v) for key, v in o.items()}
        out = o if out is None else {key: np.concatenate([out[key], o[key]]) for key in o}
    return {key: v[:k] for key, v in out.items()}


def steady_summary(setup: Setup, series: dict, status: str) -> dict:
    """Final values beside the closed forms (and the direct Newton steady state where it applies)."""
    p = setup.scenario.parameters
    out = {"u_c": series["u_c"][-1], "h_f": series["h_f"][-1], "omega": series["omega"][-1], "t_final": series["t"][-1],
           "reached": status == "steady"}
    if p.layer.kappa > 0:
        c = cf.buoyancy_closed_form(p)
        out.update(u_c_closed=c.u_c, h_f_closed=c.h_f, omega_closed=c.omega, Lambda_star=c.Lambda_star)
        for k in ("u_c", "h_f", "omega"):
            out[f"rel_diff_{k}"] = out[k] / out[f"{k}_closed"] - 1.0
        out["Lambda"] = cf.compliance(p.liquid.viscosity, out["u_c"], p.cylinder.radius, out["h_f"], p.layer.kappa)
        if setup.system.scene == "torque_free":
            from .steady import NoSteadyState, steady_state

            try:
                d = steady_state(p)
            except NoSteadyState:
                return out
            out.update(u_c_direct=d.u_c, h_f_direct=d.h_f, omega_direct=d.omega)
            for k in ("u_c", "h_f", "omega"):
                out[f"rel_diff_{k}_direct"] = out[k] / out[f"{k}_direct"] - 1.0
    return out


class _Progress:
    """One status line on stderr, rewritten after each block: simulated time and gap."""

    def __init__(self, setup: Setup):
        self.setup, self.t0, self.tty = setup, time.perf_counter(), sys.stderr.isatty()

    def __call__(self, tau, y):
        s = self.setup
        frac = math.log(max(tau, s.t_save[0]) / s.t_save[0]) / math.log(s.t_save[-1] / s.t_save[0]) if s.t_save[-1] > s.t_save[0] else 1.0
        n = s.system.n_nodes
        bar = "#" * int(30 * frac)
        line = (f"[{bar:<30s}] t = {tau * s.ref.t:.4g} s  h_f = {float(y[n]) * s.ref.h:.5g} m  "
                f"({time.perf_counter() - self.t0:.1f} s)")
        print(("\r" if self.tty else "") + line, end="" if self.tty else "\n", file=sys.stderr, flush=True)

    def close(self):
        if self.tty:
            print(file=sys.stderr)


__all__ = ["run", "build", "RunResult", "RunSetupError", "Setup", "to_si"]
