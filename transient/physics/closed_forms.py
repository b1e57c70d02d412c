"""The leading-order closed forms (docs/model.md section 5) and the scales built from them.

All dimensional quantities are SI. Normalisations (docs/model.md section 4):
drag by ``2 sqrt(2) pi mu u_c a^(1/2) / h_f^(1/2)``, lift by ``2 mu u_c a / h_f``,
torque by ``2 pi mu u_c a sqrt(2 a h_f) / h_f``, pressure by ``mu u_c l / h_f^2``.
Sign conventions and derivations: docs/model.md.
"""

from __future__ import annotations

import dataclasses
import math

from .params import Parameters

A = 3.0 ** (1 / 5) / 2.0 ** (12 / 5)
"""Speed prefactor of the buoyancy-driven law (dimensionless)."""
B = 3.0 ** (2 / 5) / 2.0 ** (9 / 5)
"""Gap prefactor of the buoyancy-driven law (dimensionless)."""

BETA_2 = 21 / 256
"""a Omega/u_c = BETA_2 Lambda^2 + O(Lambda^4) for torque-free sliding."""
DRAG_2 = 441 / 1280
"""Normalised drag = 1 - DRAG_2 Lambda^2 + O(Lambda^4)."""
LIFT_1 = 3 * math.pi / 8
"""Normalised lift = LIFT_1 Lambda - lift_3() Lambda^3 + O(Lambda^5)."""


def lift_3(beta_2: float = BETA_2) -> float:
    """Cubic lift coefficient 3 pi (761 - 512 beta_2)/2048; beta_2 = 0 when held (docs/model.md section 5)."""
    return 3 * math.pi * (761 - 512 * beta_2) / 2048


def contact_length(radius: float, h_f: float) -> float:
    """l = sqrt(2 a h_f) [m]."""
    return math.sqrt(2.0 * radius * h_f)


def compliance(viscosity: float, u_c: float, radius: float, h_f: float, kappa: float) -> float:
    """Lambda = sqrt(2) mu u_c a^(1/2) kappa / h_f^(5/2), kappa = h_e/(2G+lambda) (dimensionless)."""
    return math.sqrt(2.0) * viscosity * u_c * math.sqrt(radius) * kappa / h_f**2.5


def drag_scale(viscosity: float, u_c: float, radius: float, h_f: float) -> float:
    """2 sqrt(2) pi mu u_c a^(1/2) / h_f^(1/2) [N/m]: the rigid-wall drag."""
    return 2.0 * math.sqrt(2.0) * math.pi * viscosity * u_c * math.sqrt(radius / h_f)


def lift_scale(viscosity: float, u_c: float, radius: float, h_f: float) -> float:
    """2 mu u_c a / h_f [N/m]."""
    return 2.0 * viscosity * u_c * radius / h_f


def torque_scale(viscosity: float, u_c: float, radius: float, h_f: float) -> float:
    """2 pi mu u_c a sqrt(2 a h_f) / h_f [N m/m]."""
    return 2.0 * math.pi * viscosity * u_c * radius * contact_length(radius, h_f) / h_f


def beta_series(Lambda):
    """Torque-free a Omega/u_c = 21/256 Lambda^2 (leading order)."""
    return BETA_2 * Lambda**2


def drag_series(Lambda):
    """Normalised drag 1 - 441/1280 Lambda^2."""
    return 1.0 - DRAG_2 * Lambda**2


def lift_series(Lambda):
    """Normalised torque-free lift 3 pi/8 Lambda - 2157 pi/2048 Lambda^3."""
    return LIFT_1 * Lambda - lift_3() * Lambda**3


def epsilon(p: Parameters) -> float:
    """eps = rho* g h_e cos(alpha)/(2G+lambda) (dimensionless)."""
    return p.rho_star * p.gravity * p.layer.kappa * math.cos(p.incline.alpha)


@dataclasses.dataclass(frozen=True)
class BuoyancyClosedForm:
    """Leading-order buoyancy-driven steady state (docs/model.md section 5)."""

    u_c: float  # m/s
    h_f: float  # m
    omega: float  # rad/s
    Lambda_star: float  # dimensionless (the asked-for law's compliance at this state)
    beta: float  # a Omega / u_c
    law: str = "winkler"  # the thin law whose closed form this is


def buoyancy_closed_form(p: Parameters, law: str | None = None) -> BuoyancyClosedForm:
    """The leading-order buoyancy-driven steady state under `law` (default: the parameters' wall law).

    Winkler: u_c = A rho* g a^2 sin(alpha)/mu eps^(1/5) tan^(2/5), h_f = B a eps^(2/5) tan^(4/5), Omega from 21/128.
    Any law with lift = lift_1 Lambda, Lambda = C mu u_c l^s/h_f^3 (`laws.AbstractLaw.closed_form`): the drag balance
    W sin(alpha) = 2 sqrt(2) pi mu u_c (a/h_f)^(1/2) and the lift balance W cos(alpha) = lift_1 Lambda 2 mu u_c a/h_f give
    h_f^(6 - s) = lift_1^2 C^2 W^2 sin^2(alpha) tan^2(alpha) (2a)^s/(16 pi^4) (docs/wall_laws.md section 3).
    The exact elastic layer has no closed form: `thin_layer_estimate`, continuous in every input (nu -> 1/2 too).
    """
    from .laws import find

    k = find(p.wall_law if law is None else law)
    if not p.layer.compliant or k is None:
        raise ValueError("the buoyancy closed forms need a compliant layer (layer_thickness > 0)")
    return k.closed_form(p)


CLOSED_FORM_MAX_LAMBDA = 1.0
"""Largest Lambda* at which a closed form is shown beside a steady state: beyond it the small-compliance expansion it
leads is no estimate (its next order is as large as it)."""


def closed_form_applies(p: Parameters, c: BuoyancyClosedForm) -> bool:
    """Whether the leading-order closed form `c` is an estimate of the steady state of `p`: Lambda* at most
    CLOSED_FORM_MAX_LAMBDA, and, where it stands in for the exact layer, its thin law within the auto choice's
    tolerance of the layer (`laws.law_errors`: where the auto choice would take a thin law)."""
    from .laws import LAW_TOLERANCE, law_errors

    if not c.Lambda_star <= CLOSED_FORM_MAX_LAMBDA:
        return False
    return c.law == p.wall_law or any(e["error"] <= LAW_TOLERANCE for e in law_errors(p).values())


def thin_layer_estimate(p: Parameters) -> BuoyancyClosedForm:
    """The steady state of the exact layer's thin-layer expansion m(k) = kappa + b(nu) h_e^3 k^2 (docs/wall_laws.md
    section 1; b = nu (4 nu - 1)/(6 G (1 - nu)^2), taken as 0 below nu = 1/4 where it is negative): the two terms'
    first-order lifts add, so the lift balance is sum_i lift_i C_i (2 a h)^(s_i/2) h^-3 = 4 pi^2/(W sin(alpha) tan(alpha)),
    one decreasing function of h, solved by bisection in log h. It is Winkler's closed form for nu <= 1/4 and the
    incompressible layer's at nu = 1/2, continuous between (as kappa -> 0 the bending term takes over). The spin is
    each term's own beta_2 Lambda_i^2 summed (their cross term is not known): an estimate, as the whole is."""
    from .laws import get

    layer, a, alpha = p.layer, p.cylinder.radius, p.incline.alpha
    nu, G = layer.poisson_ratio, layer.shear_modulus
    b = max(nu * (4 * nu - 1) / (6 * G * (1 - nu) ** 2), 0.0) * layer.thickness**3
    terms = [(get("winkler"), layer.kappa), (get("incompressible"), b)]  # the expansion's two thin limits
    terms = [(k, C) for k, C in terms if C > 0]
    Ws = p.weight * math.sin(alpha)
    target = 4 * math.pi**2 / (Ws * math.tan(alpha))

    def excess(log_h):  # log of the left side over the right: decreasing in log h
        h = math.exp(log_h)
        return (
            math.log(sum(k.lift_1 * C * (2 * a * h) ** (k.length_power / 2) for k, C in terms))
            - 3 * log_h
            - math.log(target)
        )

    # each term carrying the whole balance alone gives a gap below the root; each carrying a 1/(2n) share, one above
    lo = min(math.log(single_gap(k, C, Ws, alpha, a, 1.0)) for k, C in terms)
    hi = max(math.log(single_gap(k, C, Ws, alpha, a, 0.5 / len(terms))) for k, C in terms)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if excess(mid) > 0 else (lo, mid)
        if hi - lo < 1e-15:
            break
    h_f = math.exp(0.5 * (lo + hi))
    u_c = Ws * math.sqrt(h_f) / (2 * math.sqrt(2) * math.pi * p.liquid.viscosity * math.sqrt(a))
    lams = [law_compliance(C, k.length_power, p.liquid.viscosity, u_c, a, h_f) for k, C in terms]
    beta = sum(k.beta_2 * lam**2 for (k, _), lam in zip(terms, lams))
    law = terms[0][0].name if len(terms) == 1 else "thin_layer"
    return BuoyancyClosedForm(u_c=u_c, h_f=h_f, omega=beta * u_c / a, Lambda_star=sum(lams), beta=beta, law=law)


def single_gap(k, C: float, Ws: float, alpha: float, a: float, share: float) -> float:
    """The gap at which one term (law constants k, compliance C) carries `share` of the lift balance alone:
    h^(6 - s) = lift_1^2 C^2 Ws^2 tan^2 (2a)^s/(16 pi^4 share^2)."""
    s = k.length_power
    return (k.lift_1**2 * C**2 * Ws**2 * math.tan(alpha) ** 2 * (2 * a) ** s / (16 * math.pi**4 * share**2)) ** (
        1.0 / (6 - s)
    )


def law_compliance(C: float, s: int, viscosity: float, u_c: float, radius: float, h_f: float) -> float:
    """Lambda = C mu u_c l^s/h_f^3, l = sqrt(2 a h_f): a wall law's compliance (Winkler: C = kappa, s = 1)."""
    return C * viscosity * u_c * contact_length(radius, h_f) ** s / h_f**3


def load_balance(p: Parameters, law: str | None = None, xp=math) -> tuple[int, int, float]:
    """(m, n, T) of `load_balance_for` for a named wall law (default: the parameters')."""
    from .laws import get

    k = get(p.wall_law if law is None else law)
    return load_balance_for(p, k.compliance_constant(p), k.length_power, xp)


def load_balance_for(p: Parameters, C: float, s: int, xp=math) -> tuple[int, int, float]:
    """(m, n, T) with Lambda lift^m/drag^n = T the one equation left for the steady compliance once u_c and h_f are
    eliminated between the drag and lift balances (lift, drag normalised, weight rho* g pi a^2 per length):
    m = 5 - s, n = 4 - s for Lambda = C mu u_c l^s/h_f^3; Winkler: Lambda lift^4/drag^3 = 2 pi^4 eps/tan^3(alpha).
    `xp`: the functions' namespace (`jax.numpy` for `Parameters.traced` values, which the fit differentiates)."""
    a, alpha = p.cylinder.radius, p.incline.alpha
    tan = xp.tan(alpha)
    K0 = (
        C
        * p.weight
        * xp.sin(alpha)
        * (2 * a) ** (s / 2)
        * (a * tan**2 / (2 * math.pi**2)) ** ((s - 5) / 2)
        / (2 * math.sqrt(2) * math.pi * xp.sqrt(a))
    )
    return 5 - s, 4 - s, K0


def load_balance_target(p: Parameters) -> float:
    """Right side of Lambda lift(Lambda)^4 / drag(Lambda)^3 = 2 pi^4 eps / tan(alpha)^3 (Winkler).

    Eliminating u_c and h_f between the drag and lift balances (weight rho* g pi a^2 per length) leaves this
    one equation for the steady compliance; with lift = 3 pi Lambda/8 and drag = 1 it gives Lambda*.
    """
    return 2.0 * math.pi**4 * epsilon(p) / math.tan(p.incline.alpha) ** 3


def state_from_coefficients(p: Parameters, drag: float, lift: float, xp=math) -> tuple[float, float]:
    """(u_c, h_f) [m/s, m] that balance the weight given the normalised drag and lift coefficients (`xp`: as in
    `load_balance_for`)."""
    a, alpha, mu = p.cylinder.radius, p.incline.alpha, p.liquid.viscosity
    h_f = a * lift**2 * xp.tan(alpha) ** 2 / (2.0 * math.pi**2 * drag**2)
    u_c = p.weight * xp.sin(alpha) * xp.sqrt(h_f) / (2.0 * math.sqrt(2.0) * math.pi * mu * xp.sqrt(a) * drag)
    return u_c, h_f


@dataclasses.dataclass(frozen=True)
class TimeScales:
    """Characteristic times [s] at a sliding state (u_c, h_f, Lambda)."""

    advective: float  # l/u_c: the film is swept once
    elastic: float  # Lambda l/u_c: the layer's deformation relaxes
    gap: float  # l/(Lambda u_c): the gap settles to its load-bearing value


def time_scales(radius: float, u_c: float, h_f: float, Lambda: float) -> TimeScales:
    """Time scales of the coupled motion (docs/model.md, time scales)."""
    t = contact_length(radius, h_f) / u_c
    return TimeScales(advective=t, elastic=Lambda * t, gap=t / Lambda if Lambda > 0 else math.inf)


SCALE_RANGE = (1e-100, 1e100)
"""Derived SI scales outside this range mean inputs far outside any physical scene (and float64 would overflow
or underflow in the solvers): refused."""

TYPICAL = {
    "radius": 5e-3,
    "cylinder_density": 2.5e3,
    "liquid_density": 1e3,
    "viscosity": 1.0,
    "layer_thickness": 1e-4,
    "shear_modulus": 1e5,
    "gravity": 9.81,
}
"""Orders of magnitude of the inputs, to say which input made a scale overflow (the farthest from its typical)."""


def check_scales(p: Parameters) -> None:
    """Raise ParameterError if a derived scale (weight, compliance, closed-form speed, gap, pressure, time) is not a
    finite number in SCALE_RANGE, naming the input farthest from its typical order of magnitude among those it
    depends on."""
    from ..errors import ParameterError

    weight_inputs = ("radius", "cylinder_density", "liquid_density", "gravity")
    scales: dict[str, tuple] = {"net weight per length [N/m]": (_safe(lambda: p.weight), weight_inputs)}
    if p.layer.thickness > 0:
        every = tuple(TYPICAL)
        layer_inputs = ("layer_thickness", "shear_modulus")
        from .laws import get

        law = get(p.wall_law)
        scales[law.compliance_label] = (_safe(lambda: law.compliance_constant(p)), layer_inputs)
        c = _safe(lambda: buoyancy_closed_form(p))
        if isinstance(c, BuoyancyClosedForm):
            l = _safe(lambda: contact_length(p.cylinder.radius, c.h_f))
            scales["closed-form speed u_c* [m/s]"] = (c.u_c, every)
            scales["closed-form gap h_f* [m]"] = (c.h_f, every)
            scales["pressure scale mu u_c* l/h_f*^2 [Pa]"] = (
                _safe(lambda: p.liquid.viscosity * c.u_c * l / c.h_f**2),
                every,
            )
            scales["time scale l/u_c* [s]"] = (_safe(lambda: l / c.u_c), every)
        else:
            scales["closed-form steady state"] = (c, every)
    lo, hi = SCALE_RANGE
    flat = p.flat()
    for what, (value, fields) in scales.items():
        if not (math.isfinite(value) and lo <= abs(value) <= hi):
            field = max(fields, key=lambda f: abs(math.log10(flat[f] / TYPICAL[f])) if flat[f] > 0 else 0.0)
            raise ParameterError(
                field,
                flat[field],
                f"a value whose derived scales are finite: {what} = {value:.3g} is outside [{lo:g}, {hi:g}]",
            )


def _safe(fn):
    """fn(), or inf where Python's floats overflow (** raises where * gives inf) or divide by zero."""
    try:
        return fn()
    except (OverflowError, ZeroDivisionError):
        return math.inf
