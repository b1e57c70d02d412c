"""Which model a run integrates: rigid, reduced or full, from a priori error estimates (no JAX; docs/reduced_model.md
section 6).

The accuracy target is a relative error of h_f and u_c, and of a Omega measured against u_c: the spin is a soft
effect with no rigid value, so measured against itself it would rule out every model but the full one.
"""

from __future__ import annotations

import dataclasses
import math

from ..physics.laws import find, reduced_model_laws
from . import scenes
from .scenes import MODELS

# The reduced model's largest error against the full DAE along the torque-free relaxation from 2 h*, as C Lambda*^2
# (tests/models/test_reduced.py, Lambda* = 0.01, 0.02, 0.04): C = 1.17 for h_f, 0.58 for u_c, 0.81 for Omega against
# itself once the initial elastic layer is over; rounded up from the largest.
REDUCED_ERROR_COEFFICIENT = 1.5
# Beyond this local compliance the reduced model's series is not used even if asked to be accurate enough: its
# second-order terms (21/256 Lambda^2, 441/1280 Lambda^2) reach a few percent.
REDUCED_LAMBDA_MAX = 0.3


@dataclasses.dataclass(frozen=True)
class Choice:
    """The model a run uses and why (the numbers that decided it)."""

    model: str
    reason: str
    estimates: dict  # model -> estimated relative error (inf: not applicable)


def rigid_error(
    eps: float, loads, eta0: float, t_end: float, scene: str, compliant: bool, contact: float = 0.0
) -> tuple[float, str]:
    """Estimated relative error of the rigid model and what it is (reference units: eps = Lambda_r)."""
    if not compliant:
        return 0.0, "rigid wall"
    kind = scenes.get(scene)
    if "rigid" not in kind.models:
        return math.inf, kind.not_rigid_because or f"the rigid model is not derived for the {scene} scene"
    lz, lx, lt = loads
    lm = 0.5 * (lx - lt)
    if lz <= 0:
        return math.inf, "no load on the gap"
    # Along the rigid trajectory s = eta^(-1/2) grows like l_z tau/(3 pi); the soft lift's share of d(ln eta)/dtau,
    # eps (l_m/pi)^2 eta^-2/4, integrated along it, is the relative gap error.
    s0 = eta0**-0.5
    s1 = s0 + lz * t_end / (3 * math.pi)
    if contact > 0 and s1 >= contact**-0.5:
        return math.inf, "on a rigid wall the gap would close to the contact gap within the run"
    gap = eps * lm**2 / (4 * math.pi**2) * (3 * math.pi / lz) * (s1**5 - s0**5) / 5.0
    spin = 21.0 / 256.0 * (eps * lm / math.pi * s1**4) ** 2  # a Omega/u_c that a rigid wall lacks, at the end gap
    return gap + spin, f"gap {gap:.2g}, spin {spin:.2g} over the run"


def local_compliance_max(eps: float, loads, eta0: float, scene: str, prescribed=None) -> float:
    """The largest local compliance Lambda = eps U eta^(-5/2) expected along the run (reference units)."""
    if scenes.get(scene).kinematics_given and prescribed is not None:
        _, gaps, speeds = prescribed
        return max(eps * abs(u) * g**-2.5 for g, u in zip(gaps, speeds))
    lz, lx, lt = loads
    lm = 0.5 * (lx - lt)
    eta = min(eta0, 1.0)  # a compliant run relaxes towards the reference gap (its steady state, eta ~ 1)
    return eps * abs(lm) / math.pi * eta**-2.0


def reduced_error(
    eps: float, loads, eta0: float, scene: str, wall_law: str, initial: str, compliant: bool, prescribed=None
) -> tuple[float, str]:
    """Estimated relative error of the reduced model and what it is."""
    if not compliant:
        return 0.0, "rigid wall"
    law = find(wall_law)
    if law is None or not law.reduced_model:
        return math.inf, f"the reduced model is derived for {reduced_model_laws()}, not {wall_law}"
    if "reduced" not in scenes.get(scene).models:
        return math.inf, f"the reduced model is not derived for the {scene} scene"
    if initial == "restart":
        return math.inf, "a restart carries a pressure field, which the reduced model has not"
    lam = local_compliance_max(eps, loads, eta0, scene, prescribed)
    if lam > REDUCED_LAMBDA_MAX:
        return math.inf, f"local compliance up to {lam:.2g} > {REDUCED_LAMBDA_MAX:g}, outside its series"
    return REDUCED_ERROR_COEFFICIENT * lam**2, f"{REDUCED_ERROR_COEFFICIENT:g} Lambda^2 at Lambda = {lam:.2g}"


def choose(
    requested: str,
    accuracy: float,
    *,
    eps: float,
    loads,
    eta0: float,
    t_end: float,
    scene: str,
    wall_law: str,
    initial: str,
    compliant: bool,
    prescribed=None,
    contact: float = 0.0,
) -> Choice:
    """The model: `requested` unless it is "auto", else the cheapest whose estimated error is at most `accuracy`."""
    if not compliant:
        return Choice("rigid", "rigid wall (layer.thickness_m = 0): the pressure is slaved to the motion", {})
    e_rigid, why_rigid = rigid_error(eps, loads, eta0, t_end, scene, compliant, contact)
    e_red, why_red = reduced_error(eps, loads, eta0, scene, wall_law, initial, compliant, prescribed)
    estimates = {"rigid": e_rigid, "reduced": e_red, "full": 0.0}
    reasons = {"rigid": why_rigid, "reduced": why_red, "full": "the discretisation's"}
    summary = "; ".join(f"{m} {estimates[m]:.2g} ({reasons[m]})" for m in ("rigid", "reduced"))
    if requested != "auto":
        return Choice(requested, f"solver.model = {requested!r}; estimated errors: {summary}", estimates)
    if initial == "restart":
        return Choice("full", "auto: a restart continues the full model's pressure field", estimates)
    for m in MODELS:
        if estimates[m] <= accuracy:
            return Choice(m, f"auto: the cheapest model within solver.accuracy = {accuracy:g}; {summary}", estimates)
    raise AssertionError("the full model's estimate is 0")  # pragma: no cover


__all__ = ["MODELS", "Choice", "choose", "local_compliance_max", "reduced_error", "rigid_error"]
