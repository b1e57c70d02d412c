"""The Winkler law: a thin compressible layer, opening = kappa p, kappa = h_e/(2G + lambda) (docs/model.md section 2)."""

from __future__ import annotations

import math

import numpy as np

from .base import AbstractLaw, register


class WinklerLaw(AbstractLaw):
    """Thin and compressible: local, with the seed's closed forms (lift 3 pi/8 Lambda, spin 21/256 Lambda^2)."""

    name = "winkler"
    title = "Winkler"
    lift_1 = 3 * math.pi / 8
    beta_2 = 21 / 256
    length_power = 1
    compliance_label = "Winkler compliance kappa [m/Pa]"
    deformation_label = r"deformation $\delta = -\kappa p$ [m]"
    cost = 0
    local = True
    reduced_model = True

    def compliance_constant(self, p):
        return p.layer.kappa

    def multiplier(self, p, k):
        return p.layer.kappa * np.ones_like(np.asarray(k, dtype=float))

    def unavailable(self, layer):
        return "none at nu = 1/2 (kappa = 0)" if layer.poisson_ratio == 0.5 else None

    def check_layer(self, layer):
        if layer.poisson_ratio == 0.5 and layer.thickness > 0:
            from ...errors import ParameterError

            raise ParameterError(
                "poisson_ratio",
                0.5,
                "[0, 0.5) with layer.model = 'winkler' (its compliance h_e/(2G + lambda) vanishes at 1/2: use "
                "'incompressible' or 'auto')",
            )

    def closed_form(self, p):
        """The seed's law: u_c = A rho* g a^2 sin(alpha)/mu eps^(1/5) tan^(2/5), h_f = B a eps^(2/5) tan^(4/5), Omega
        from 21/128 (docs/model.md section 5)."""
        from ..closed_forms import A, B, BuoyancyClosedForm, epsilon

        a, alpha, mu = p.cylinder.radius, p.incline.alpha, p.liquid.viscosity
        tan = math.tan(alpha)
        eps = epsilon(p)
        if eps <= 0.0:
            raise ValueError("the Winkler closed forms need a compressible layer (poisson_ratio < 1/2)")
        u_c = A * p.rho_star * p.gravity * a**2 * math.sin(alpha) / mu * eps**0.2 * tan**0.4
        h_f = B * a * eps**0.4 * tan**0.8
        Lambda_star = math.sqrt(2.0) * A / B**2.5 * eps**0.2 * tan**-0.6
        beta = 21 / 128 * A**2 / B**5 * eps**0.4 * tan**-1.2
        return BuoyancyClosedForm(u_c=u_c, h_f=h_f, omega=beta * u_c / a, Lambda_star=Lambda_star, beta=beta)

    def dry_contact(self, p):
        """p = (b^2 - x^2)/(2 a kappa), b = (3 a kappa W_n/2)^(1/3), indentation b^2/(2a) (docs/wall_laws.md
        section 7)."""
        from ..contact import DryContact, normal_load

        a, W, kappa = p.cylinder.radius, normal_load(p), p.layer.kappa
        if not kappa > 0:
            raise ValueError("the Winkler dry contact needs a compressible layer (poisson_ratio < 1/2)")
        b = (1.5 * a * kappa * W) ** (1.0 / 3.0)
        return DryContact(self.name, b, b**2 / (2 * a * kappa), b**2 / (2 * a), a, W, 1.0)

    def validity(self, p, h, l, pressure=None):
        """Besides the deformation error: the thickness against the contact length (the thin-layer assumption)
        and, with the pressure, the deformation against the thickness (small strain)."""
        out = {"thickness_over_contact_length": float(np.max(p.layer.thickness / l))}
        out.update(super().validity(p, h, l, pressure))
        if pressure is not None:
            out["deformation_over_thickness"] = float(p.layer.kappa * np.max(np.abs(pressure)) / p.layer.thickness)
        return out

    def deformation(self, p, x, pressure):
        return -p.layer.kappa * np.asarray(pressure)

    def steady_operator(self, grid, shape=None):
        import jax.numpy as jnp

        return jnp.eye(grid.n + 1)

    def film_operator(self, Lambda_r, grid, slenderness, poisson_ratio):
        import jax.numpy as jnp

        from ..wall import Winkler

        return Winkler(Lambda_r=jnp.asarray(Lambda_r))


WINKLER = register(WinklerLaw())

__all__ = ["WINKLER", "WinklerLaw"]
