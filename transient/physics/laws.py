"""Wall laws as physics (no JAX): each law's compliance, its small-compliance coefficients, and the choice of law.

An elastic layer of thickness h_e, shear modulus G and Poisson ratio nu, bonded to a rigid base with a shear-free
surface, answers a surface pressure p_hat(k) e^{ikx} with the opening (the surface pushed into the layer)

    opening_hat(k) = m(k) p_hat(k),   m(k) = (1 - nu)/(G k) K(k h_e),
    K(t) = ((3 - 4 nu) sinh 2t - 2t) / ((3 - 4 nu) cosh 2t + 2 t^2 + 5 - 12 nu + 8 nu^2)

(docs/wall_laws.md section 1, derived there), with m(k) = h_e/(2G + lambda) + b(nu) h_e^3 k^2 + O(k^4) for a thin
layer. The laws here are its limits:
- `winkler`: m = kappa = h_e/(2G + lambda) (thin, compressible): opening = kappa p.
- `incompressible`: m = h_e^3 k^2/(3G) (thin, nu = 1/2): opening = -(h_e^3/(3G)) p_xx.
- `elastic_layer`: m(k) itself (any thickness, any nu): a dense influence operator on the grid.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .params import Parameters

LAW_TOLERANCE = 0.05
"""The auto choice takes the cheapest law whose deformation error (`law_errors`) is at most this."""

THIN_LAWS = ("winkler", "incompressible")
"""The thin-layer limits, with closed forms."""
LAW_COST = (*THIN_LAWS, "elastic_layer")
"""The laws from cheapest to dearest (the exact layer: a dense operator, and the spectral film only)."""


def _sinh_minus_x(x):
    """sinh x - x for x >= 0 without the cancellation at small x: its series below x = 1 (terms to x^21, the next
    x^23/23! < 4e-23 of it), the difference above."""
    x = np.asarray(x, dtype=float)
    small = np.minimum(x, 1.0)
    term, total = small**3 / 6.0, np.zeros_like(small)
    for k in range(5, 24, 2):
        total = total + term
        term = term * small**2 / ((k - 1) * k)
    with np.errstate(over="ignore"):
        return np.where(x < 1.0, total, np.sinh(np.minimum(x, 700.0)) - x)


def kernel(t, nu):
    """K(t) of the exact bonded layer (t = k h_e >= 0): K -> 1 (half-space) as t -> inf. The numerator is written
    a (sinh 2t - 2t) + (a - 1) 2t (a = 3 - 4 nu), so that at small t, where sinh 2t and 2t cancel (nu near 1/2,
    where a -> 1), it keeps full relative precision; above t = 1/2, where nothing cancels, through by cosh 2t
    (no overflow at large t)."""
    t = np.asarray(t, dtype=float)
    a = 3.0 - 4.0 * nu
    c = 5 - 12 * nu + 8 * nu**2
    with np.errstate(over="ignore", invalid="ignore"):
        sech = np.where(t < 300, 1.0 / np.cosh(np.minimum(2 * t, 700)), 0.0)
        large = (a * np.tanh(2 * t) - 2 * t * sech) / (a + (2 * t**2 + c) * sech)
        tt = np.minimum(t, 0.5)
        small = (a * _sinh_minus_x(2 * tt) + (a - 1.0) * 2 * tt) / (a * np.cosh(2 * tt) + 2 * tt**2 + c)
    return np.where(t < 0.5, small, large)


def exact_multiplier(k, thickness, shear_modulus, nu):
    """m(k) [m/Pa] of the exact layer at wavenumbers k > 0 [1/m]."""
    k = np.asarray(k, dtype=float)
    return (1.0 - nu) / (shear_modulus * k) * kernel(k * thickness, nu)


@dataclasses.dataclass(frozen=True)
class LawConstants:
    """A law's compliance Lambda = compliance(layer) mu u_c l^s / h_f^3 (s = +1 Winkler, -1 incompressible, +2 the
    exact layer's half-space compliance, times `contact_factor`; l = sqrt(2 a h_f)) and, for the thin laws, its torque-free sliding series:
    lift = lift_1 Lambda, a Omega/u_c = beta_2 Lambda^2 (lift normalised by 2 mu u_c a/h_f; docs/wall_laws.md
    section 3). The exact layer has no such series (its coefficients depend on h_e/l too): NaN."""

    name: str
    lift_1: float
    beta_2: float
    length_power: int

    def compliance_constant(self, p: Parameters) -> float:
        """kappa [m/Pa] (Winkler), h_e^3/(3G) [m^3/Pa] (incompressible) or (1 - nu)/G [1/Pa] (elastic_layer)."""
        if self.name == "elastic_layer":
            return (1.0 - p.layer.poisson_ratio) / p.layer.shear_modulus
        return p.layer.kappa if self.name == "winkler" else p.layer.bending

    def Lambda(self, p: Parameters, u_c: float, h_f: float) -> float:
        """The law's dimensionless compliance at a sliding state (u_c [m/s], h_f [m]); the exact layer's is taken at
        the contact wavenumber 1/l (times `contact_factor`), so that it tends to each thin law's own in its limit."""
        from .closed_forms import contact_length, law_compliance

        C, s = self.compliance_constant(p), self.length_power
        Lam = law_compliance(C, s, p.liquid.viscosity, u_c, p.cylinder.radius, h_f)
        return Lam * self.contact_factor(p, contact_length(p.cylinder.radius, h_f))

    def contact_factor(self, p: Parameters, l: float) -> float:
        """K(h_e/l) for the exact layer at contact length l [m] (its opening per unit half-space compliance at
        kl = 1), 1 for the thin laws."""
        if self.name != "elastic_layer":
            return 1.0
        return float(kernel(p.layer.thickness / l, p.layer.poisson_ratio))

    def multiplier(self, p: Parameters, k):
        """The law's m(k) [m/Pa]."""
        k = np.asarray(k, dtype=float)
        if self.name == "elastic_layer":
            layer = p.layer
            return exact_multiplier(k, layer.thickness, layer.shear_modulus, layer.poisson_ratio)
        c = self.compliance_constant(p)
        return c * np.ones_like(k) if self.name == "winkler" else c * k**2


LAWS = {
    "winkler": LawConstants("winkler", lift_1=3 * math.pi / 8, beta_2=21 / 256, length_power=1),
    "incompressible": LawConstants("incompressible", lift_1=45 * math.pi / 16, beta_2=1521 / 128, length_power=-1),
    "elastic_layer": LawConstants("elastic_layer", lift_1=math.nan, beta_2=math.nan, length_power=2),
}
"""Each law's constants. Winkler's and the incompressible layer's from the same perturbation expansion
(docs/wall_laws.md section 3), both checked by extrapolating the steady solver (tests/physics/test_laws.py)."""

# The rigid-wall pressure 2X/(1 + X^2)^2 has the Fourier transform ~ |kl| e^{-|kl|}: the deformation error is
# weighted by it over the band that carries the pressure (kl in (0, 12], the rest < 1e-4 of it).
_KL = np.linspace(1e-3, 12.0, 4000)
_WEIGHT = _KL * np.exp(-_KL)


def law_error(p: Parameters, law: str, h_f: float) -> float:
    """Relative deformation error of `law` against the exact layer, at contact length l = sqrt(2 a h_f):
    int |m_law - m| |p_hat| dk / int m |p_hat| dk with the rigid-wall pressure's spectrum."""
    layer = p.layer
    l = math.sqrt(2.0 * p.cylinder.radius * h_f)
    k = _KL / l
    m = exact_multiplier(k, layer.thickness, layer.shear_modulus, layer.poisson_ratio)
    m_law = LAWS[law].multiplier(p, k)
    return float(np.sum(np.abs(m_law - m) * _WEIGHT) / np.sum(m * _WEIGHT))


def law_errors(p: Parameters) -> dict:
    """Each thin law's deformation error (`law_error`) at its own closed-form steady gap, and that gap's h_e/l."""
    from .closed_forms import buoyancy_closed_form

    out = {}
    for name in THIN_LAWS:
        if name == "winkler" and p.layer.poisson_ratio == 0.5:
            out[name] = {"error": math.inf, "slenderness": math.nan}
            continue
        h = buoyancy_closed_form(p, name).h_f
        out[name] = {
            "error": law_error(p, name, h),
            "slenderness": p.layer.thickness / math.sqrt(2 * p.cylinder.radius * h),
        }
    return out


def choose(p: Parameters) -> tuple[str, str]:
    """(wall law, reason with the deciding numbers) for these parameters: 'rigid' without a layer; the asked-for
    law; or, for 'auto', the cheapest thin law (`LAW_COST`) whose deformation error is within LAW_TOLERANCE, else the
    exact elastic layer (the reason says which numbers decided)."""
    layer = p.layer
    if not layer.compliant:
        return "rigid", "layer_thickness = 0"
    try:
        with np.errstate(all="ignore"):  # inputs that overflow are refused right after, by `check_scales`
            errors = law_errors(p)
    except (OverflowError, ZeroDivisionError, ValueError):
        errors = {}
    numbers = ", ".join(
        f"{name}: error {e['error']:.3g} at h_e/l = {e['slenderness']:.3g}"
        if math.isfinite(e["error"])
        else f"{name}: none at nu = 1/2 (kappa = 0)"
        for name, e in errors.items()
    )
    where = f"nu = {layer.poisson_ratio:.4g}; deformation error against the exact layer at each law's gap: {numbers}"
    if layer.model != "auto":
        return layer.model, f"asked for (layer.model = {layer.model!r}); {where}"
    for name in THIN_LAWS:
        if name in errors and errors[name]["error"] <= LAW_TOLERANCE:
            return name, f"auto: the cheapest law within {LAW_TOLERANCE:g}; {where}"
    if not errors:
        return ("incompressible" if layer.poisson_ratio == 0.5 else "winkler"), f"auto: {where}"
    return "elastic_layer", f"auto: no thin law within {LAW_TOLERANCE:g}, the exact elastic layer; {where}"


__all__ = [
    "LAWS",
    "LAW_COST",
    "LAW_TOLERANCE",
    "LawConstants",
    "THIN_LAWS",
    "choose",
    "exact_multiplier",
    "kernel",
    "law_error",
    "law_errors",
]
