"""A scenario's steady state (`steady`): the direct solve, or, where it fails, the relaxation, a transient run to its
steady stop in this process, and Newton from the relaxed film."""

from __future__ import annotations

import dataclasses

from .. import defaults
from ..errors import NonConvergence, NoSteadyState
from ..integration.outcomes import Status
from ..io.scenario import Scenario
from ..models import contact, scenes
from ..models.steady import SteadyState
from ..physics import laws
from ..physics.reference import Reference
from . import plans
from .batch import run_batch
from .result import RunResult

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
        longer = dataclasses.replace(stop, t_end_gap_times=plans.DEFAULT_T_END_GAP_TIMES * RELAX_LONGER)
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
    d = differences(first.steady, longer.steady)
    change = max(abs(d[k]) for k in ("u_c", "omega", "h_f"))
    if not change <= RELAX_AGREEMENT:
        return longer
    message = (
        f"steady state reached: the state at {RELAX_LONGER:g} times the default end time equals the one at the "
        f"default end time to {change:.2g} (relative), while the rate criterion stayed at its round-off floor "
        f"(above stop.steady_tol)"
    )
    return dataclasses.replace(longer, status=Status.steady, message=message)


def differences(a, b) -> dict[str, float]:
    """a's state relative to b's (any two records with u_c, h_f, omega and h_min, SI): (a - b)/|b|, Omega against
    FLOOR where b's is 0, and h_f against the film's scale max(|h_f|, h_min) (a deep contact's h_f may be near 0)."""
    film = max(abs(b.h_f), b.h_min or 0.0)
    return {
        "u_c": (a.u_c - b.u_c) / abs(b.u_c),
        "h_f": (a.h_f - b.h_f) / film,
        "omega": (a.omega - b.omega) / max(abs(b.omega), defaults.FLOOR),
        "h_min": (a.h_min - b.h_min) / max(abs(b.h_min), defaults.FLOOR),
    }


def newton_from(r: RunResult):
    """The direct steady state a relaxed run approached: Newton in the dry contact's scales started from its final
    film profile (`contact.from_profile`), a root refined as the direct solve's is. None where the run kept no
    profile (a model without the film); NonConvergence or NoSteadyState where Newton fails."""
    if r.final_pressure is None:
        return None
    s, p = r.steady, r.setup.scenario.parameters
    beta = s.omega * p.cylinder.radius / s.u_c
    return contact.from_profile(p, laws.get(p.wall_law).name, r.grid_x, r.final_pressure, s.u_c, s.h_f, beta)


def newton_checked(r: RunResult) -> tuple:
    """`newton_from(r)` reported: (root, the relaxed state's `differences` from it, ""), or (None, None, why Newton
    failed), or (None, None, "") where the run kept no profile."""
    try:
        root = newton_from(r)
    except (NonConvergence, NoSteadyState) as e:
        return None, None, f"{type(e).__name__}: {e}"
    return (None, None, "") if root is None else (root, differences(r.steady, root), "")


@dataclasses.dataclass
class Relaxed:
    """The steady state of a scenario whose direct solve failed, by relaxation (`steady`): the run (`RunResult`,
    no file; its `steady` the relaxed state, SI), why the direct solve failed, and Newton from the relaxed film
    (`newton_checked`): its root with the relaxation's `differences` from it, or why it failed ("" where the run kept
    no film)."""

    run: RunResult
    direct_error: str
    root: SteadyState | None
    agreement: dict | None
    newton_error: str

    @property
    def succeeded(self) -> bool:
        """Whether the relaxation reached the steady state."""
        return self.run.status == "steady"

    def as_dict(self) -> dict:
        """The record `transient steady --json` prints for it (SI)."""
        r, p = self.run, self.run.setup.scenario.parameters
        s = r.steady
        out = {
            "method": "relaxation",
            "status": str(r.status),
            "direct_error": self.direct_error,
            "u_c": s.u_c,
            "h_f": s.h_f,
            "h_min": s.h_min,
            "omega": s.omega,
            "t_final": s.t_final,
            "steady_measure": float(r.series["steady_measure"][-1]),
            "steps": r.solver.steps,
            "grid_n": r.setup.grid.n,
            "wall_law": p.wall_law,
            "wall_law_reason": p.wall_law_reason,
            "parameters": p.flat(),
        }
        if self.root is not None:
            out["newton_from_relaxation"], out["newton_agreement"] = self.root.as_dict(), self.agreement
        elif self.newton_error:
            out["newton_error"] = self.newton_error
        return out


def steady(scenario: Scenario, on_relax=None) -> SteadyState | Relaxed:
    """The steady state of a scenario: the direct solve (`models.steady.steady_state`, a `SteadyState`), or, for a
    compliant layer in a scene whose steady state carries the loads, where that fails, the relaxation (`Relaxed`;
    `on_relax(error)` is called before it starts). Its run settings are checked first (`plans.plan`), as every
    command checks them. NoSteadyState or NonConvergence where the direct solve fails and no relaxation applies."""
    from ..models.steady import steady_state

    compliant = scenario.parameters.layer.compliant
    if compliant:
        plans.plan(scenario)
    try:
        return steady_state(scenario.parameters)
    except (NoSteadyState, NonConvergence) as e:
        if not compliant or not scenes.get(scenario.scene.kind).buoyancy_steady:
            raise
        failure = e
    if on_relax is not None:
        on_relax(failure)
    r = relax(scenario)
    root, agreement, why = newton_checked(r) if r.status == "steady" else (None, None, "")
    return Relaxed(r, f"{type(failure).__name__}: {failure}", root, agreement, why)


def _lubricated_start(scenario: Scenario) -> Scenario:
    """The scenario, or, where its default start is refused as beyond lubrication, the same started at half the
    largest gap allowed (`plans.MAX_GAP_OVER_RADIUS`)."""
    ini, p = scenario.initial, scenario.parameters
    if ini.gap_over_steady is not None or ini.gap_m is not None or ini.kind != "rigid_pressure":
        return scenario
    if not p.layer.compliant or scenes.get(scenario.scene.kind).kinematics_given:
        return scenario
    limit = plans.MAX_GAP_OVER_RADIUS * p.cylinder.radius  # the plan's test of the default start
    if plans.DEFAULT_GAP_OVER_STEADY * Reference.for_parameters(p).h <= limit:
        return scenario
    return dataclasses.replace(scenario, initial=dataclasses.replace(ini, gap_m=0.5 * limit))


def _relaxed(scenario: Scenario) -> RunResult:
    r = run_batch([scenario])[0]
    if isinstance(r, Exception):
        raise r
    return r


__all__ = ["Relaxed", "differences", "newton_checked", "newton_from", "relax", "steady"]
