"""The dry elastic contact of a rigid cylinder pressed into the layer: the limit the film's pressure reaches when the
deformation is many film thicknesses deep, and the length scale of the deep steady solve (docs/wall_laws.md
section 7, derived there).

Under the normal load W_n = W cos(alpha) per unit length [N/m], the contact |x| < b carries:
- `winkler` (opening = kappa p): p = (b^2 - x^2)/(2 a kappa), b = (3 a kappa W_n/2)^(1/3), indentation b^2/(2a).
- `incompressible` (opening = -C p_xx, C = h_e^3/(3G)): p = (b^2 - x^2)^2/(24 a C) (p and p_x vanish at the edges),
  b = (45 a C W_n/2)^(1/5), indentation b^2/(6a).
- half-space (opening_hat = (1 - nu)/(G |k|) p_hat, the thick layer): Hertz's p = (2 W_n/(pi b^2)) sqrt(b^2 - x^2),
  b^2 = 2 a W_n (1 - nu)/(pi G); its indentation is not finite in plane strain (NaN).
The exact layer's own dry contact has no closed form: its scale is the smaller of the half-space's width and the thin
layer's (whose two terms, kappa and b(nu) h_e^3 k^2, add), which a layer of finite thickness cannot exceed.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .params import Parameters


@dataclasses.dataclass(frozen=True)
class DryContact:
    """A dry contact: `law`, half-width b [m], peak pressure [Pa], indentation below the undeformed surface [m] (NaN
    where it is not finite), radius a [m] and load W_n [N/m]."""

    law: str
    half_width: float
    peak_pressure: float
    indentation: float
    radius: float
    load: float

    def pressure(self, x) -> np.ndarray:
        """p(x) [Pa] at positions x [m] (0 outside the contact)."""
        x = np.asarray(x, dtype=float)
        b = self.half_width
        inside = np.clip(1.0 - (x / b) ** 2, 0.0, None)
        shape = {"winkler": inside, "incompressible": inside**2, "half_space": np.sqrt(inside)}[self.law]
        return self.peak_pressure * shape


def normal_load(p: Parameters) -> float:
    """W_n = W cos(alpha) [N/m], the load pressing the cylinder into the layer."""
    return p.weight * math.cos(p.incline.alpha)


def dry_contact(p: Parameters, law: str) -> DryContact:
    """The dry contact of `law` ('winkler', 'incompressible' or 'half_space') under the parameters' normal load."""
    a, W, layer = p.cylinder.radius, normal_load(p), p.layer
    if law == "winkler":
        kappa = layer.kappa
        if not kappa > 0:
            raise ValueError("the Winkler dry contact needs a compressible layer (poisson_ratio < 1/2)")
        b = (1.5 * a * kappa * W) ** (1.0 / 3.0)
        return DryContact(law, b, b**2 / (2 * a * kappa), b**2 / (2 * a), a, W)
    if law == "incompressible":
        C = layer.bending
        b = (22.5 * a * C * W) ** 0.2
        return DryContact(law, b, b**4 / (24 * a * C), b**2 / (6 * a), a, W)
    if law == "half_space":
        b = math.sqrt(2 * a * W * (1 - layer.poisson_ratio) / (math.pi * layer.shear_modulus))
        return DryContact(law, b, 2 * W / (math.pi * b), math.nan, a, W)
    raise ValueError(f"dry contact law {law!r} is invalid: allowed ['winkler', 'incompressible', 'half_space']")


def _bending_term(p: Parameters) -> float:
    """b(nu) h_e^3 [m^3/Pa], the thin layer's k^2 term (`closed_forms.thin_layer_estimate`; 0 below nu = 1/4)."""
    layer, nu = p.layer, p.layer.poisson_ratio
    b = nu * (4 * nu - 1) / (6 * layer.shear_modulus * (1 - nu) ** 2)
    return max(b, 0.0) * layer.thickness**3


def contact_half_width(p: Parameters, law: str) -> float:
    """The dry contact's half-width [m] under a wall law: the law's own (`dry_contact`); for the exact layer, the
    smaller of the half-space's and the thin layer's, the thin layer's the larger of its Winkler and bending widths."""
    if law in ("winkler", "incompressible"):
        return dry_contact(p, law).half_width
    if law != "elastic_layer":
        raise ValueError(f"wall law {law!r} is invalid: allowed ['winkler', 'incompressible', 'elastic_layer']")
    a, W = p.cylinder.radius, normal_load(p)
    thin = [(22.5 * a * _bending_term(p) * W) ** 0.2]
    if p.layer.kappa > 0:
        thin.append(dry_contact(p, "winkler").half_width)
    return min(dry_contact(p, "half_space").half_width, max(thin))


__all__ = ["DryContact", "contact_half_width", "dry_contact", "normal_load"]
