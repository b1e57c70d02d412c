"""Reference scales of a run (SI): the closed-form steady state of a compliant layer, or a given gap."""

from __future__ import annotations

import dataclasses
import math

from . import closed_forms as cf
from .laws import LAWS
from .params import Parameters


@dataclasses.dataclass(frozen=True)
class Reference:
    """Reference scales (SI): gap h [m], speed u [m/s]; the rest derived."""

    h: float
    u: float
    radius: float
    viscosity: float
    compliance: float  # the law's constant C: kappa [m/Pa] (Winkler), h_e^3/(3G) [m^3/Pa], (1 - nu)/G [1/Pa] (exact)
    length_power: int = 1  # s in Lambda = C p_r l_r^(s - 1)/h_r
    contact_factor: float = 1.0  # the exact layer's K(h_e/l_r) (`laws.AbstractLaw.contact_factor`)

    @property
    def l(self) -> float:
        """l_r = sqrt(2 a h_r) [m]."""
        return math.sqrt(2.0 * self.radius * self.h)

    @property
    def p(self) -> float:
        """p_r = mu u_r l_r/h_r^2 [Pa]."""
        return self.viscosity * self.u * self.l / self.h**2

    @property
    def t(self) -> float:
        """t_r = l_r/u_r [s]."""
        return self.l / self.u

    @property
    def Lambda(self) -> float:
        """Lambda_r = C p_r l_r^(s-1)/h_r (Winkler: kappa p_r/h_r; the exact layer: times K(h_e/l_r)): the wall law's
        compliance at the reference state."""
        return self.compliance * self.p * self.l ** (self.length_power - 1) / self.h * self.contact_factor

    @property
    def lift(self) -> float:
        """Force per length of unit int P dX: p_r l_r = 2 mu u_r a/h_r [N/m]."""
        return self.p * self.l

    @property
    def shear_force(self) -> float:
        """Force per length of unit (2 int X P + int tau) dX: mu u_r l_r/h_r [N/m]."""
        return self.viscosity * self.u * self.l / self.h

    @property
    def torque(self) -> float:
        """Torque per length of unit int tau dX: a mu u_r l_r/h_r [N m/m]."""
        return self.radius * self.shear_force

    @classmethod
    def for_parameters(cls, p: Parameters, h: float | None = None) -> Reference:
        """The closed-form steady state for a compliant layer; for a rigid wall (or when h is
        given) the gap h and the rigid-wall drag speed F_g sin(alpha) h^(1/2)/(2 sqrt(2) pi mu a^(1/2))."""
        a, mu = p.cylinder.radius, p.liquid.viscosity
        law = LAWS.get(p.wall_law)
        C, s = (law.compliance_constant(p), law.length_power) if law else (0.0, 1)
        if h is None and law is not None:
            c = cf.buoyancy_closed_form(p)
            K = law.contact_factor(p, cf.contact_length(a, c.h_f))
            return cls(h=c.h_f, u=c.u_c, radius=a, viscosity=mu, compliance=C, length_power=s, contact_factor=K)
        if h is None:
            raise ValueError("a rigid wall has no steady gap: give the reference gap h")
        u = p.weight * math.sin(p.incline.alpha) / cf.drag_scale(mu, 1.0, a, h)  # the drag is linear in u_c
        K = law.contact_factor(p, cf.contact_length(a, h)) if law else 1.0
        return cls(h=h, u=u, radius=a, viscosity=mu, compliance=C, length_power=s, contact_factor=K)
