"""The exact elastic layer: any thickness, any Poisson ratio in [0, 1/2], m(k) = (1 - nu)/(G k) K(k h_e)
(docs/wall_laws.md sections 1, 4 and 6)."""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np

from .base import AbstractLaw, register
from .exact import exact_multiplier, kernel

SAMPLES_MAX = 2**22
"""Most uniform samples of the pressure's interpolant for the whole-line operator (`steady_operator`): past it the
operator is refused (`Unsampled`), not built on a narrower box or a coarser spacing than its accuracy needs."""
SPACING = 0.02
"""The whole-line operator's sampling spacing in map scales (`_sampling`), before the steady solve's check."""
PER_BOUNDARY_LAYER = 4
"""Samples per boundary-layer width of a clustered grid, where that is finer than SPACING."""
BOX_PER_SLENDERNESS = 48.0
"""The whole-line operator's sampling box is at least this many layer thicknesses wide (h_e/l of them, in contact
lengths): the box is periodic, and the images of the opening fall off exponentially over the layer's thickness
(tests/discretisation/test_influence.py: against a quadrature of the multiplier, independent of the FFT)."""
SPLIT_BOXES = 4.0
"""Past this many 1000-map-scale boxes the layer's box stays at one, its low wavenumbers and far pressure taken apart
(`discretisation.thick`): cheaper than the wide box, and as accurate (tests/discretisation/test_influence.py)."""


class ElasticLayerLaw(AbstractLaw):
    """The exact bonded layer: no closed form (the closed-form column shows its thin-layer expansion's,
    `closed_forms.thin_layer_estimate`), a dense influence operator, and a compliance taken at the contact
    wavenumber, Lambda = (1 - nu) mu u_c l^2 K(h_e/l)/(G h_f^3), which tends to each thin law's own in its limit."""

    name = "elastic_layer"
    length_power = 2
    compliance_label = "half-space compliance (1 - nu)/G [1/Pa]"
    deformation_label = r"deformation $\delta$ of the exact layer [m]"
    cost = 2
    thin = False
    shape_dependent = True
    steady_first = "contact"  # its gap scales need a fixed point on h_e/l; the contact's are known beforehand
    sampled = True

    def compliance_constant(self, p):
        return (1.0 - p.layer.poisson_ratio) / p.layer.shear_modulus

    def multiplier(self, p, k):
        layer = p.layer
        return exact_multiplier(k, layer.thickness, layer.shear_modulus, layer.poisson_ratio)

    def contact_factor(self, p, l):
        """K(h_e/l): the opening at kl = 1 per unit half-space compliance."""
        return float(kernel(p.layer.thickness / l, p.layer.poisson_ratio))

    def shape_factor(self, shape) -> float:
        """K(tau) for shape = (tau, nu): the effective compliance per unit Lambda at the contact wavenumber."""
        from ...discretisation.influence import layer_multiplier

        return float(layer_multiplier(np.array([1.0]), *shape)[0])

    def first_order_lift(self) -> float:
        """A start's first-order lift coefficient: Winkler's (the layer has no series of its own; a start is only a
        start)."""
        return 3 * math.pi / 8

    def closed_form(self, p):
        import dataclasses

        from ..closed_forms import thin_layer_estimate

        c = thin_layer_estimate(p)
        return dataclasses.replace(c, Lambda_star=self.Lambda(p, c.u_c, c.h_f))

    def contact_half_width(self, p):
        """The smaller of the half-space's Hertz width and the thin layer's, the thin layer's the larger of its
        Winkler and bending widths."""
        from ..contact import bending_term, hertz, normal_load
        from .winkler import WINKLER

        a, W = p.cylinder.radius, normal_load(p)
        thin = [(22.5 * a * bending_term(p) * W) ** 0.2]
        if p.layer.kappa > 0:
            thin.append(WINKLER.dry_contact(p).half_width)
        return min(hertz(p).half_width, max(thin))

    def boundary_layer_width(self, H_min, U, beta, Lam, shape):
        """A half-space's where the layer is thicker than it, (H_min/Lam)^(2/3) (a pressure change over the width
        moves the surface by Lam width^(3/2) near the dry edge, docs/wall_laws.md section 7); else a local layer's."""
        width = (H_min / Lam) ** (2 / 3)
        return width if shape[0] > width else super().boundary_layer_width(H_min, U, beta, Lam, shape)

    def steady_operator(self, grid, shape=None):
        import jax.numpy as jnp

        tau, nu = shape
        return jnp.asarray(_influence(grid, float(tau), float(nu)))

    def finer_opening(self, grid, shape, P):
        from ...discretisation.influence import layer_multiplier, whole_line_opening

        tau, nu = (float(v) for v in shape)
        finer = dataclasses.replace(grid, sampling=max(grid.sampling, 0) + 1)
        return whole_line_opening(finer, lambda k: layer_multiplier(k, tau, nu), P, *_sampling(finer, tau))

    def steady_operator_derivatives(self, grid, shape):
        import jax.numpy as jnp

        tau, nu = shape
        return tuple(jnp.asarray(A) for A in _influence_derivatives(grid, float(tau), float(nu)))

    def film_operator(self, Lambda_r, grid, slenderness, poisson_ratio):
        from ...discretisation.grids import Truncated
        from ...discretisation.influence import layer_multiplier, reach_for, truncated_operator
        from ..wall import ElasticLayer

        if not isinstance(grid, Truncated):  # scenarios are refused earlier, naming solver.discretisation
            raise ValueError(f"the {self.name} wall law needs a spectral (Truncated) grid, not {type(grid).__name__}")
        if slenderness is None:
            raise ValueError("the elastic_layer wall law needs the layer's slenderness h_e/l_r")
        K = float(kernel(slenderness, poisson_ratio))  # Lambda_r counts the opening at kappa = 1
        A = truncated_operator(
            grid, lambda k: layer_multiplier(k, slenderness, poisson_ratio) / K, reach_for(slenderness)
        )
        return ElasticLayer.build(Lambda_r, A, grid.weights)

    def film_operator_tangents(self, wall, grid, slenderness, poisson_ratio, d_log_C, d_tau, d_nu):
        """Lambda_r = C p_r l_r/h_r K(tau) and A = op(m(tau, nu))/K(tau) (`film_operator`): dLambda_r = Lambda_r (d ln C
        + dK/K), dA = (op(m_tau) dtau + op(m_nu) dnu)/K - A dK/K (the operator is linear in its multiplier, so the
        multiplier's derivatives give the operator's, on the same sampling), d(A^-1) = -A^-1 dA A^-1 and the lift
        row's w^T d(A^-1)."""
        import jax.numpy as jnp

        from ...discretisation.influence import layer_multiplier_derivatives, reach_for, truncated_operator
        from .base import _with_Lambda
        from .exact import kernel_derivatives

        tau, nu = float(slenderness), float(poisson_ratio)
        K = float(kernel(tau, nu))
        K_t, K_nu = (float(v) for v in kernel_derivatives(tau, nu))
        ops = [
            truncated_operator(grid, lambda k, i=i: layer_multiplier_derivatives(k, tau, nu)[i], reach_for(tau))
            for i in (0, 1)
        ]
        A, M_inv, row = (np.asarray(a) for a in (wall.Op, wall.M_inv, wall.lift_row))
        out = []
        for c, dt, dn in zip(d_log_C, d_tau, d_nu):
            dK = K_t * dt + K_nu * dn
            dA = (ops[0] * dt + ops[1] * dn) / K - A * (dK / K)
            dM_inv = -M_inv @ dA @ M_inv
            tangent = type(wall)(
                Lambda_r=jnp.asarray(0.0),
                Op=jnp.asarray(dA),
                M_inv=jnp.asarray(dM_inv),
                lift_row=jnp.asarray(row @ dA @ -M_inv),
            )
            out.append(_with_Lambda(tangent, float(wall.Lambda_r) * (c + dK / K)))
        return out


def _influence(grid, tau: float, nu: float):
    """The layer's operator on a `WholeLine` grid, on `_sampling`'s box, spacing and split."""
    return _sampled(dataclasses.replace(grid, sampling=0), tau, nu, *_sampling(grid, tau))


@functools.lru_cache(maxsize=16)
def _sampled(grid, tau: float, nu: float, box: float, spacing: float, split: float | None):
    from ...discretisation.influence import layer_multiplier, whole_line_operator

    return whole_line_operator(grid, lambda k: layer_multiplier(k, tau, nu), box, spacing, split)


@functools.lru_cache(maxsize=4)
def _influence_derivatives(grid, tau: float, nu: float):
    """(d/dtau, d/dnu) of `_influence`, on its sampling."""
    from ...discretisation.influence import layer_multiplier_derivatives, whole_line_operators

    return whole_line_operators(grid, lambda k: layer_multiplier_derivatives(k, tau, nu), *_sampling(grid, tau))


def _sampling(grid, tau: float) -> tuple[float, float, float | None]:
    """(box, spacing, split) of `_influence` for a layer of slenderness tau, in contact lengths. The spacing: SPACING
    map scales (c, where above 1: the pressure's width in the contact-scaled solver's shallow states), or a
    PER_BOUNDARY_LAYER-th of a clustered grid's boundary-layer width where finer, halved `grid.sampling` times. The
    box: 1000 map scales (the pressure's tail ~ X^-3 is ~ 16/box^3 of its peak there) or BOX_PER_SLENDERNESS tau,
    the wider; past SPLIT_BOXES of the first, the first, with the low wavenumbers and the far pressure taken apart
    (split = tau, `discretisation.thick`); a continuation's sampling (-1) keeps the first box alone. `Unsampled`
    past SAMPLES_MAX samples."""
    from ...errors import Unsampled

    c = max(grid.c, 1.0)
    spacing = SPACING * c if not grid.cluster else min(SPACING * c, grid.cluster[2] / PER_BOUNDARY_LAYER)
    spacing /= 2 ** max(grid.sampling, 0)
    box, split = 1000.0 * c, None
    if grid.sampling >= 0 and BOX_PER_SLENDERNESS * tau > box:
        box, split = (BOX_PER_SLENDERNESS * tau, None) if BOX_PER_SLENDERNESS * tau <= SPLIT_BOXES * box else (box, tau)
    if box / spacing > SAMPLES_MAX:
        raise Unsampled(
            f"the elastic layer's operator would need {box / spacing:.3g} samples of the pressure (box {box:.4g}, "
            f"spacing {spacing:.3g} contact lengths, for h_e/l = {tau:.4g}), more than {SAMPLES_MAX}"
        )
    return box, spacing, split


ELASTIC_LAYER = register(ElasticLayerLaw())

__all__ = ["ELASTIC_LAYER", "ElasticLayerLaw", "SAMPLES_MAX"]
