"""The plan of a run: every number a run needs (reference scales, grid, loads, ramp, solver options, stop rules,
save times, output path), validated, and no JAX, so that `transient check` stays light. `setup`
builds the system on it."""

from __future__ import annotations

import dataclasses
import math
import os

import numpy as np

from .. import defaults
from ..discretisation.grids import FiniteVolume, Truncated, make_grid
from ..errors import SettingError, TrajectoryFileError, check_range
from ..integration.options import SolverOptions, StopRules
from ..io import storage
from ..io.scenario import Scenario
from ..models.choice import Choice, choose, local_compliance_max
from ..models.scenes import get as get_scene
from ..physics import validity
from ..physics.contact import contact_half_width
from ..physics.laws import find, get, reduced_model_laws
from ..physics.reference import Reference

BLOCK = 10  # saved times per observation chunk, and the smallest integration block
MAX_BLOCKS = 10  # integration blocks per run: each block restarts the step-size control, so more cost steps

# Above this local compliance along the run (`auto_grid_n`) the spectral grid is n = 128, not 64. Measured
# relaxed-state error of n = 64 against the direct steady state (n = 128 agrees to <= 1e-9): 3e-9 at
# Lambda* = 0.495, 7e-8 at 0.7, 2e-6 at 1 (steady Lambda 0.84, 2.15, 17.5).
SOFT_LAMBDA_STAR = 0.6
# Where the dry contact under the normal load is wider than this many reference lengths, n = 128 too: the
# deformation is deeper than the film, its boundary layers narrower than l, and the small-compliance Lambda* is no
# estimate there. The shipped scenarios on either side: hydrogel (1.22) and pdms_film (1.10) were repeated at
# n = 128 after a first pass at 64, centimetre_gel (0.66) and thick_coating (0.34) are within solver.accuracy at 64.
DEEP_SPREAD = 1.0
DEFAULT_GAP_OVER_STEADY = 2.0
DEFAULT_T_END_GAP_TIMES = 100.0
DEFAULT_CONTACT_GAP_OVER_REFERENCE = defaults.CONTACT_GAP_OVER_REFERENCE
DEFAULT_RAMP_GAP_TIMES = 0.05  # rest and restart starts
STEADY_AFTER_ELASTIC_TIMES = 20.0
MAX_GAP_OVER_RADIUS = 0.1


@dataclasses.dataclass
class Plan:
    """A validated run before any JAX work: reference units inside."""

    scenario: Scenario
    ref: Reference
    grid: Truncated | FiniteVolume
    options: SolverOptions
    stop: StopRules
    t_save: np.ndarray
    block: int
    gap_time: float  # tau units
    eta0: float  # initial gap
    start: np.ndarray  # loads at the start of the ramp (lift, drag, torque)
    full: np.ndarray  # loads after it
    ramp: float  # ramp duration
    prescribed: tuple | None  # (times, gaps, speeds) in reference units, prescribed scenes
    y_restart: np.ndarray | None
    out_path: str
    choice: Choice  # the model (rigid, reduced, full) and why
    grid_reason: str  # how the grid size was chosen (and checked, after a refinement)
    notices: list = dataclasses.field(default_factory=list)  # what `check` and `run` warn of the start (a restart's)

    @property
    def model(self) -> str:
        return self.choice.model

    @property
    def compliant(self) -> bool:
        return self.scenario.parameters.layer.compliant

    @property
    def theta_rate(self) -> float:
        """l_r/(2a): dtheta/dtau = theta_rate (V - W)."""
        return self.ref.l / (2.0 * self.scenario.parameters.cylinder.radius)

    @property
    def gamma(self) -> float:
        """The lift stabilisation rate (compliant layers)."""
        return self.scenario.solver.lift_stabilisation / self.ref.Lambda if self.compliant else 0.0

    @property
    def save_pressure(self) -> bool:
        return self.scenario.output.save_pressure


def auto_grid_n(
    discretisation: str, Lambda_max: float | None, law: str = "rigid", spread: float | None = None
) -> tuple[int | None, str]:
    """The a priori grid size for solver.grid_n = "auto" (None: the grid's own default) and why. `Lambda_max` is the
    largest local compliance expected along the run (`models.choice.local_compliance_max`): a start below the steady
    gap sharpens the pressure beyond what Lambda* says. `spread`: the dry contact's half-width under the normal load
    in reference lengths, where the scene's steady state carries that load (None elsewhere). `simulation.run` then
    checks the run's spatial error estimate against solver.accuracy and refines once if it is above."""
    if discretisation != "spectral":
        return None, "auto: the finite-volume default"
    registered = find(law)  # None for "rigid"
    own = registered.transient_grid_n(Lambda_max) if registered is not None else None
    if own is not None:  # a law with a grid of its own (`AbstractLaw.transient_grid_n`)
        return own
    if Lambda_max is not None and Lambda_max > SOFT_LAMBDA_STAR:
        return 128, f"auto: n = 128, the local compliance reaching {Lambda_max:.3g} > {SOFT_LAMBDA_STAR:g}"
    if spread is not None and spread > DEEP_SPREAD:
        return 128, (
            f"auto: n = 128, the dry contact {spread:.3g} reference lengths wide (> {DEEP_SPREAD:g}: a deep contact, "
            "whose film's edges are finer than the local compliance says)"
        )
    lam = "a rigid wall" if Lambda_max is None else f"the local compliance at most {Lambda_max:.3g}"
    return 64, f"auto: n = 64, {lam}"


def plan(scenario: Scenario, out_path: str | None = None) -> Plan:
    """The run's plan (errors name the file, the key and its line)."""
    try:
        return _plan(scenario, out_path)
    except SettingError as e:
        raise scenario.error(e) from None


def _plan(scenario: Scenario, out_path: str | None) -> Plan:
    p, ini, scene, sv, so, out = (
        scenario.parameters,
        scenario.initial,
        scenario.scene,
        scenario.solver,
        scenario.stop,
        scenario.output,
    )
    compliant = p.layer.compliant
    kind = get_scene(scene.kind)
    kinematics = kind.kinematics(scene)  # (times, gaps, speeds) in SI where the scene gives them
    gap_m = ini.gap_m
    if kinematics is not None:
        gap_m = kinematics[1][0]
    if not compliant and gap_m is None:
        raise SettingError(
            "initial.gap_m",
            None,
            "a gap in metres",
            "a rigid wall (layer.thickness_m = 0) has no steady gap: give initial.gap_m",
        )
    ref = Reference.for_parameters(p) if compliant else Reference.for_parameters(p, h=gap_m)
    if gap_m is None:
        gap_m = ref.h * (DEFAULT_GAP_OVER_STEADY if ini.gap_over_steady is None else ini.gap_over_steady)
    _check_initial_gap(gap_m, ref, p.cylinder.radius, ini, kinematics is not None)
    eta0 = gap_m / ref.h

    # loads in reference units; third component: the hydrodynamic torque the balance asks for, minus the external
    weight, alpha = p.weight, p.incline.alpha
    full = np.array(
        [
            weight * math.cos(alpha) / ref.lift,
            weight * math.sin(alpha) / ref.shear_force,
            -kind.applied_torque(scene) / ref.torque,
        ]
    )
    gap_time = 1.0 / ref.Lambda if compliant else 3.0 * math.pi / full[0]
    ramp = (
        ini.load_ramp_s / ref.t
        if ini.load_ramp_s is not None
        else ini.load_ramp_gap_times * gap_time
        if ini.load_ramp_gap_times is not None
        else None
    )

    prescribed = None
    if kinematics is not None:
        times, gaps, speeds = (np.asarray(v, float) for v in kinematics)
        prescribed = (times / ref.t, gaps / ref.h, speeds / ref.u)
    if sv.grid_n == "auto":
        lam = local_compliance_max(ref.Lambda, tuple(full), eta0, scene.kind, prescribed) if compliant else None
        loaded = compliant and kind.buoyancy_steady and prescribed is None
        spread = contact_half_width(p, p.wall_law) / ref.l if loaded else None
        grid_n, grid_reason = auto_grid_n(sv.discretisation, lam, p.wall_law, spread)
    else:
        grid_n, grid_reason = int(sv.grid_n), f"solver.grid_n = {sv.grid_n}"
    grid = make_grid(sv.discretisation, grid_n, sv.domain_half_width, sv.map_scale)
    if compliant and not get(p.wall_law).local and sv.discretisation != "spectral":
        raise SettingError(
            "solver.discretisation",
            sv.discretisation,
            "'spectral'",
            f"the {p.wall_law} wall law needs the spectral film (solver.discretisation = 'spectral')",
        )
    options = SolverOptions(
        method=sv.method,
        rtol=sv.rtol,
        atol=sv.atol,
        root_finder=sv.root_finder,
        max_steps=sv.max_steps,
        linear_solver=sv.linear_solver_used,
    )
    start = full.copy()
    if ini.kind == "rest":
        start = np.zeros(3)
        ramp = DEFAULT_RAMP_GAP_TIMES * gap_time if ramp is None else ramp
    y_restart, notices = None, []
    if ini.kind == "restart":
        y_restart, start, notices = _restart_state(scenario, ref, grid, compliant)
        ramp = DEFAULT_RAMP_GAP_TIMES * gap_time if ramp is None else ramp
    ramp = 0.0 if ramp is None else ramp
    if kinematics is not None:  # no loads: the scene gives the motion
        start = full = np.zeros(3)
    # stopping and saving
    if so.t_end_s is not None:
        t_end = so.t_end_s / ref.t
    else:
        t_end = (DEFAULT_T_END_GAP_TIMES if so.t_end_gap_times is None else so.t_end_gap_times) * gap_time
    if so.contact_gap_m is not None:
        contact = so.contact_gap_m / ref.h
    else:
        contact = (
            DEFAULT_CONTACT_GAP_OVER_REFERENCE
            if so.contact_gap_over_reference is None
            else so.contact_gap_over_reference
        )
    # steady is checked once the load ramp and twenty elastic times (Lambda_r t_r each) are over
    after = ramp + (STEADY_AFTER_ELASTIC_TIMES * ref.Lambda if compliant else 0.0)
    stop = StopRules(t_end=t_end, steady_tol=so.steady_tol, steady_after=after, contact_gap=contact)
    block = BLOCK * math.ceil(out.samples / (BLOCK * MAX_BLOCKS))
    samples = block * math.ceil(out.samples / block)
    if out.spacing == "log":
        first = out.first_sample_gap_times * gap_time
        t_save = np.geomspace(min(first, t_end / 10), t_end, samples)
    else:
        t_save = np.linspace(t_end / samples, t_end, samples)
    choice = choose(
        sv.model,
        sv.accuracy,
        eps=ref.Lambda if compliant else 0.0,
        loads=tuple(full),
        eta0=eta0,
        t_end=t_end,
        scene=scene.kind,
        wall_law=p.wall_law,
        initial=ini.kind,
        compliant=compliant,
        prescribed=prescribed,
        contact=contact,
    )
    if choice.model != "full" and ini.kind == "restart":
        raise SettingError(
            "solver.model",
            choice.model,
            "'full' or 'auto'",
            f"solver.model = {choice.model!r} cannot restart from a saved pressure field (initial.kind = 'restart'): "
            "allowed 'full' or 'auto'",
        )
    if choice.model == "reduced" and not (compliant and get(p.wall_law).reduced_model):
        raise SettingError(
            "solver.model",
            "reduced",
            "'rigid', 'full' or 'auto'",
            f"solver.model = 'reduced' is derived for {reduced_model_laws()}, not {p.wall_law!r}: allowed 'rigid', 'full' "
            "or 'auto'",
        )
    return Plan(
        scenario=scenario,
        ref=ref,
        grid=grid,
        options=options,
        stop=stop,
        t_save=t_save,
        block=block,
        gap_time=gap_time,
        eta0=eta0,
        start=start,
        full=full,
        ramp=ramp,
        prescribed=prescribed,
        y_restart=y_restart,
        out_path=output_path(scenario, out_path),
        choice=choice,
        grid_reason=grid_reason,
        notices=notices,
    )


def output_path(scenario: Scenario, out_path: str | None = None) -> str:
    """The run's output file: `out_path`, else the scenario's output.path, else outputs/<scenario name>.h5."""
    if out_path is not None:
        return str(out_path)
    return scenario.output.path or os.path.join("outputs", os.path.splitext(os.path.basename(scenario.path))[0] + ".h5")


def _check_initial_gap(gap_m: float, ref: Reference, radius: float, ini, given: bool) -> None:
    """The initial gap within lubrication (<= 0.1 radius), the error naming the key the user wrote (`given`: the
    scene's kinematics give it, as the first of `scene.gap_m`)."""
    limit = MAX_GAP_OVER_RADIUS * radius
    if gap_m <= limit:
        return
    if given:
        check_range("scene.gap_m", gap_m, 0.0, limit, units="m (0.1 of the radius) for the first value")
    if ini.gap_m is not None:
        check_range("initial.gap_m", gap_m, 0.0, limit, units="m (0.1 of the radius)")
    ratio = DEFAULT_GAP_OVER_STEADY if ini.gap_over_steady is None else ini.gap_over_steady
    reason = (
        f"the closed-form steady gap h* = {ref.h:.3g} m is {ref.h / radius:.3g} of the radius, so a start at {ratio:g} h* "
        f"exceeds 0.1 radius (lubrication needs h_f << a)"
    )
    if ini.gap_over_steady is not None:
        check_range("initial.gap_over_steady", ratio, 0.0, limit / ref.h, units=f"({reason})")
    raise SettingError(
        "initial.gap_over_steady",
        None,
        "",
        f"{reason}: set initial.gap_over_steady (at most "
        f"{limit / ref.h:.3g}) or initial.gap_m, or stiffen the layer or lower the angle",
    )


def _restart_state(scenario: Scenario, ref: Reference, grid: Truncated | FiniteVolume, compliant: bool):
    """Start (c): the last state of an earlier trajectory, interpolated onto this grid; returns the
    state, the earlier run's loads (reference units of this run), the start of the ramp, and what to say of the file
    (`_restart_notices`)."""
    path = scenario.restart_path
    try:
        old = storage.load(path)
    except TrajectoryFileError as e:
        raise SettingError(
            "initial.restart_file", path, "a readable trajectory", f"initial.restart_file: {e}"
        ) from None
    if len(old.t) == 0:
        raise SettingError(
            "initial.restart_file",
            path,
            "a trajectory with a saved state",
            f"initial.restart_file = {path!r} holds no saved state",
        )
    if old.pressure is None:
        raise SettingError(
            "initial.restart_file",
            path,
            "a trajectory with the pressure",
            f"initial.restart_file = {path!r} was written without the pressure (output.save_pressure = false)",
        )
    start = np.array(
        [old.load_lift[-1] / ref.lift, old.load_drag[-1] / ref.shear_force, -old.load_torque[-1] / ref.torque]
    )
    state = [old.h_f[-1] / ref.h, old.x[-1] / ref.l, old.theta[-1]]
    notices = _restart_notices(path, old, scenario)
    if not compliant:
        return np.array(state), start, notices
    x_new = grid.X * ref.l
    P = np.interp(x_new, old.grid_x, old.pressure[-1], left=0.0, right=0.0) / ref.p
    return np.concatenate([P, state]), start, notices


def _restart_notices(path: str, old: storage.Trajectory, scenario: Scenario) -> list[str]:
    """What a run says of its restart file: a partial one (status 'running': a killed run's), one whose run ended
    without a result, and one another scenario wrote (with the parameters that differ)."""
    out, key = [], f"initial.restart_file = {path!r}"
    at = f"this run starts from its last saved state, t = {old.t[-1]:.6g} s"
    if old.status == "running" or path.endswith(".partial.h5"):
        out.append(
            f"{key} is a partial file (status {old.status!r}): the run that wrote it was killed or cut off before "
            f"its end; {at}"
        )
    elif old.status not in ("steady", "t_end"):
        out.append(f"{key} holds a run that ended {old.status!r} ({old.attrs.get('message', '')}), not a result; {at}")
    source = str(old.attrs.get("scenario_path", ""))
    same = (
        source and os.path.exists(source) and os.path.exists(scenario.path) and os.path.samefile(source, scenario.path)
    )
    if not same:
        mine, theirs = scenario.parameters.flat(), old.parameters.flat()
        changed = [f"{k} {theirs.get(k)!r} -> {v!r}" for k, v in mine.items() if theirs.get(k) != v]
        what = f"other parameters ({', '.join(changed)})" if changed else "the same parameters"
        out.append(f"{key} was written by another scenario ({source or 'unnamed'}), with {what}; {at}")
    return out


def model_warnings(plan: Plan, series: dict | None = None) -> list[str]:
    """A forced model whose estimated error exceeds the accuracy target, and (given the run's SI `series`) a reduced
    run whose local compliance left the range of its series: what `run` warns, and `check` before it."""
    from ..models.choice import REDUCED_LAMBDA_MAX

    choice, accuracy = plan.choice, plan.scenario.solver.accuracy
    out = []
    estimate = choice.estimates.get(choice.model, 0.0)
    if estimate > accuracy:
        out.append(
            f"the {choice.model} model's estimated error {estimate:.2g} exceeds solver.accuracy = {accuracy:g} "
            f"({choice.reason})"
        )
    if choice.model == "reduced" and series is not None and len(series["h_f"]):
        r = plan.ref  # Winkler: Lambda = Lambda_r (u_c/u_r) (h_f/h_r)^(-5/2)
        ok = series["h_f"] > 0
        lam = r.Lambda * np.abs(series["u_c"][ok]) / r.u * (series["h_f"][ok] / r.h) ** -2.5
        worst = float(np.max(lam)) if ok.all() else np.inf
        if worst > REDUCED_LAMBDA_MAX:
            out.append(
                f"the local compliance reached {worst:.2g} > {REDUCED_LAMBDA_MAX:g}, outside the reduced model's "
                "series: run solver.model = 'full'"
            )
    return out


def expected_warnings(plan: Plan) -> list[str]:
    """The warnings of `run` that its plan already shows, for `transient check`: `model_warnings`, and the validity
    warnings (`physics.validity`, the run's own) at the state the run heads for: the closed-form steady state of a
    torque-free compliant scene, or a prescribed scene's gaps and speeds. `run` reports them over its trajectory."""
    sc = plan.scenario
    kind = get_scene(sc.scene.kind)
    if plan.prescribed is not None:
        h, u = (np.asarray(v, float) for v in kind.kinematics(sc.scene)[1:])
        at = "at the prescribed gaps and speeds"
    elif plan.compliant and kind.buoyancy_steady:
        h, u = np.array([plan.ref.h]), np.array([plan.ref.u])
        at = f"at the closed-form steady state (h_f = {plan.ref.h:.4g} m)"
    else:
        return model_warnings(plan)
    indicators = validity.validity(sc.parameters, h, h, u)
    return model_warnings(plan) + [f"{at}: {w}" for w in validity.warnings(indicators)]
