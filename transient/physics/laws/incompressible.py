"""The thin incompressible layer: opening = -(h_e^3/(3G)) p_xx (docs/wall_laws.md sections 2 and 5)."""

from __future__ import annotations

import math

import numpy as np

from .base import AbstractLaw, register


class IncompressibleLaw(AbstractLaw):
    """Thin and incompressible (nu = 1/2): nonlocal (the pressure's curvature), lift 45 pi/16 Lambda_i and spin
    1521/128 Lambda_i^2, with Lambda_i = h_e^3 mu u_c/(3 G l h_f^3)."""

    name = "incompressible"
    lift_1 = 45 * math.pi / 16
    beta_2 = 1521 / 128
    length_power = -1
    compliance_label = "layer compliance h_e^3/(3G) [m^3/Pa]"
    deformation_label = r"deformation $\delta = h_e^3 p_{xx}/(3G)$ [m]"
    cost = 1
    start_compliance = 0.02
    continuation = (0.02, 1.25)  # its series stops holding above 0.02
    leading_order_start = 0.005

    def compliance_constant(self, p):
        return p.layer.bending

    def multiplier(self, p, k):
        return p.layer.bending * np.asarray(k, dtype=float) ** 2

    def dry_contact(self, p):
        """p = (b^2 - x^2)^2/(24 a C) (p and p_x vanish at the edges), b = (45 a C W_n/2)^(1/5), indentation
        b^2/(6a), C = h_e^3/(3G) (docs/wall_laws.md section 7)."""
        from ..contact import DryContact, normal_load

        a, W, C = p.cylinder.radius, normal_load(p), p.layer.bending
        b = (22.5 * a * C * W) ** 0.2
        return DryContact(self.name, b, b**4 / (24 * a * C), b**2 / (6 * a), a, W, 2.0)

    def deformation(self, p, x, pressure):
        return p.layer.bending * np.gradient(np.gradient(np.asarray(pressure), x), x)

    def steady_n(self, Lambda):
        """256: within ~1e-7 of n = 384 in u_c, h_f and Omega up to Lambda = 0.07 (its inlet kink converges slowly,
        tests/models/test_nonlocal_laws.py)."""
        return 256

    def transient_grid_n(self, Lambda_max):
        # the nonlocal layer steepens the inlet side of the gap (a kink in H near X = -1): at Lambda* = 0.043 the
        # steady state agrees with the direct solve at n = 384 to 5e-6 at n = 128, 8e-5 at n = 64 (docs/model.md)
        return 128, "auto: n = 128 for the incompressible law"

    def steady_operator(self, grid, shape=None):
        """-d^2/dX^2 on the whole line: d/dX = (cos^2 s/c) d/ds, exactly zero at X = +-inf."""
        import jax.numpy as jnp

        Ds, g = grid.derivative, grid.cos2
        return jnp.asarray(-((g[:, None] * Ds) @ (g[:, None] * Ds)) / grid.c**2)

    def film_operator(self, Lambda_r, grid, slenderness, poisson_ratio):
        from ...discretisation.grids import Truncated
        from ..wall import Incompressible

        _needs_spectral(self.name, grid, Truncated)
        return Incompressible.build(Lambda_r, grid.D_X, grid.weights)


def _needs_spectral(name, grid, Truncated):
    if not isinstance(
        grid, Truncated
    ):  # scenarios are refused earlier, naming solver.discretisation (`simulation.plans`)
        raise ValueError(f"the {name} wall law needs a spectral (Truncated) grid, not {type(grid).__name__}")


INCOMPRESSIBLE = register(IncompressibleLaw())

__all__ = ["INCOMPRESSIBLE", "IncompressibleLaw"]
