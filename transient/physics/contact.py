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
    where it is not finite), radius a [m], load W_n [N/m], and the pressure's shape p = peak (1 - x^2/b^2)^power."""

    law: str
    half_width: float
    peak_pressure: float
    indentation: float
    radius: float
    load: float
    power: float

    def pressure(self, x) -> np.ndarray:
        """p(x) [Pa] at positions x [m] (0 outside the contact)."""
        x = np.asarray(x, dtype=float)
        inside = np.clip(1.0 - (x / self.half_width) ** 2, 0.0, None)
        return self.peak_pressure * inside**self.power


def normal_load(p: Parameters, xp=math) -> float:
    """W_n = W cos(alpha) [N/m], the load pressing the cylinder into the layer (`xp`: as in
    `closed_forms.load_balance_for`)."""
    return p.weight * xp.cos(p.incline.alpha)


def hertz(p: Parameters) -> DryContact:
    """The half-space's dry contact (the thick layer's limit): b^2 = 2 a W_n (1 - nu)/(pi G), p = (2 W_n/(pi b^2))
    sqrt(b^2 - x^2)."""
    a, W = p.cylinder.radius, normal_load(p)
    b = math.sqrt(2 * a * W * (1 - p.layer.poisson_ratio) / (math.pi * p.layer.shear_modulus))
    return DryContact("half_space", b, 2 * W / (math.pi * b), math.nan, a, W, 0.5)


def dry_contact(p: Parameters, law: str) -> DryContact:
    """The dry contact of a wall law with a closed one (`AbstractLaw.dry_contact`: 'winkler', 'incompressible'), or
    of the half-space ('half_space', `hertz`), under the parameters' normal load."""
    if law == "half_space":
        return hertz(p)
    from .laws import get

    return get(law).dry_contact(p)


def bending_term(p: Parameters) -> float:
    """b(nu) h_e^3 [m^3/Pa], the thin layer's k^2 term (`closed_forms.thin_layer_estimate`; 0 below nu = 1/4)."""
    layer, nu = p.layer, p.layer.poisson_ratio
    b = nu * (4 * nu - 1) / (6 * layer.shear_modulus * (1 - nu) ** 2)
    return max(b, 0.0) * layer.thickness**3


def contact_half_width(p: Parameters, law: str) -> float:
    """The dry contact's half-width [m] under a wall law (`laws.AbstractLaw.contact_half_width`)."""
    from .laws import get

    return get(law).contact_half_width(p)


__all__ = ["DryContact", "bending_term", "contact_half_width", "dry_contact", "hertz", "normal_load"]
