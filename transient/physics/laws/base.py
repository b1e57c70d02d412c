"""What a wall law is (`AbstractLaw`), and the one registry of them (`register`, `get`).

A wall law says how the coating's surface opens under the film pressure. Each law is one module of this package
holding one `AbstractLaw` subclass, which owns everything about it: its compliance and the multiplier m(k) of its
opening, its closed forms and small-compliance coefficients where it has them, its dry contact, its validity
indicators, its operators (on a run's grid for the film, on the whole line for the steady solver), the grids and
continuation its solves start from, and the inputs of the auto choice. The rest of the package asks the law and
never tests its name. A new law is a new module that subclasses `AbstractLaw` and calls `register` on an
instance (tests/test_plugin_law.py defines one, outside the package).

Physics here needs no JAX; the operator methods import the discretisation (and JAX) when they are called.
"""

from __future__ import annotations

import abc
import math
from typing import TYPE_CHECKING

import numpy as np

from ..._registry import Registry

if TYPE_CHECKING:  # pragma: no cover
    from ..closed_forms import BuoyancyClosedForm
    from ..params import Layer, Parameters


class AbstractLaw(abc.ABC):
    """A wall law: its name (the scenario's `layer.model`), its constants and its behaviour (the methods)."""

    name: str
    """The law's name: `layer.model` in a scenario, `wall_law` in the results."""
    title: str = ""
    """Its name in a sentence (default: `name`)."""
    lift_1: float = math.nan
    """lift = lift_1 Lambda + O(Lambda^3) in torque-free sliding (lift normalised by 2 mu u_c a/h_f); NaN: no series."""
    beta_2: float = math.nan
    """a Omega/u_c = beta_2 Lambda^2 + O(Lambda^4) in torque-free sliding; NaN: no series."""
    length_power: int = 1
    """s in Lambda = C mu u_c l^s/h_f^3 (C = `compliance_constant`, l = sqrt(2 a h_f))."""
    deformation_label: str = r"deformation $\delta$ [m]"
    """The axis label of its deformation profile (`deformation`), in matplotlib's TeX."""
    compliance_label: str = "compliance constant"
    """What C is, with its unit (the check of derived scales names it, `closed_forms.check_scales`)."""
    cost: int = 0
    """The auto choice's order: it takes the cheapest law within `choice.LAW_TOLERANCE` of the exact layer."""
    thin: bool = True
    """A thin-layer limit of the exact layer: it has closed forms, and the auto choice measures its error."""
    local: bool = False
    """The opening at a node depends on the pressure there only (any discretisation of the film takes it)."""
    reduced_model: bool = False
    """The small-compliance reduced model (`models.reduced`) is derived for it."""
    shape_dependent: bool = False
    """Its opening per unit Lambda depends on the layer's slenderness h_e/l and Poisson ratio (the exact layer), so
    that its steady operator changes with the gap (`steady_operator`'s `shape`)."""
    sampled: bool = False
    """Its steady operator samples the pressure on a uniform grid (`WholeLine.sampling`): a refined steady solve
    also checks that sampling, halving its spacing until two agree."""
    steady_first: str = "gap"
    """The steady solver tried first: "gap" (scaled by l = sqrt(2 a h_f)) or "contact" (by the dry contact)."""
    start_compliance: float = 0.3
    """The compliance of the shallow state the contact-scaled continuation starts from."""
    continuation: tuple = (0.5, 1.6)
    """(first, factor): the steady continuation in Lambda goes straight to `first`, then by factors of `factor`."""
    leading_order_start: float = 0.3
    """Below this closed-form Lambda* the leading order is a good start for the steady Newton solve."""

    # -- physics -------------------------------------------------------------------------------------------------

    @abc.abstractmethod
    def compliance_constant(self, p: Parameters) -> float:
        """C in Lambda = C mu u_c l^s/h_f^3 (SI: m/Pa for s = 1)."""

    @abc.abstractmethod
    def multiplier(self, p: Parameters, k) -> np.ndarray:
        """m(k) [m/Pa]: the opening of the mode e^{ikx} per unit pressure, at wavenumbers k > 0 [1/m]."""

    def unavailable(self, layer: Layer) -> str | None:
        """Why this law cannot model the layer (a scenario asking for it is refused, the auto choice passes it
        over), or None."""
        return None

    def contact_factor(self, p: Parameters, l: float) -> float:
        """The opening at the contact wavenumber 1/l per unit `compliance_constant` (1 for a law with no length of
        its own)."""
        return 1.0

    def shape_factor(self, shape: tuple | None) -> float:
        """The effective compliance per unit Lambda at the contact wavenumber for an operator of this `shape` (1
        where the law is not `shape_dependent`)."""
        return 1.0

    def first_order_lift(self) -> float:
        """The first-order lift coefficient a shallow start is built with (`lift_1` where the law has a series)."""
        return self.lift_1

    def check_layer(self, layer: Layer) -> None:
        """Raise ParameterError where a scenario asks for this law on a layer it cannot model (`unavailable`)."""
        why = self.unavailable(layer)
        if why is not None and layer.thickness > 0:
            from ...errors import ParameterError

            raise ParameterError("wall_law", self.name, f"a law that models this layer ({self.name}: {why})")

    def Lambda(self, p: Parameters, u_c: float, h_f: float) -> float:
        """The law's dimensionless compliance at a sliding state (u_c [m/s], h_f [m])."""
        from ..closed_forms import contact_length, law_compliance

        Lam = law_compliance(
            self.compliance_constant(p), self.length_power, p.liquid.viscosity, u_c, p.cylinder.radius, h_f
        )
        return Lam * self.contact_factor(p, contact_length(p.cylinder.radius, h_f))

    def closed_form(self, p: Parameters) -> BuoyancyClosedForm:
        """The leading-order buoyancy-driven steady state: the drag balance W sin(alpha) = 2 sqrt(2) pi mu u_c
        (a/h_f)^(1/2) and the lift balance W cos(alpha) = lift_1 Lambda 2 mu u_c a/h_f (docs/wall_laws.md section 3)."""
        from ..closed_forms import BuoyancyClosedForm, single_gap

        a, alpha, mu = p.cylinder.radius, p.incline.alpha, p.liquid.viscosity
        C, Ws = self.compliance_constant(p), p.weight * math.sin(alpha)
        h_f = single_gap(self, C, Ws, alpha, a, 1.0)
        u_c = Ws * math.sqrt(h_f) / (2 * math.sqrt(2) * math.pi * mu * math.sqrt(a))
        Lambda_star = self.Lambda(p, u_c, h_f)
        beta = self.beta_2 * Lambda_star**2
        return BuoyancyClosedForm(
            u_c=u_c, h_f=h_f, omega=beta * u_c / a, Lambda_star=Lambda_star, beta=beta, law=self.name
        )

    def dry_contact(self, p: Parameters):
        """The law's dry contact in closed form (`physics.contact.DryContact`) under the normal load W cos(alpha)."""
        raise ValueError(f"the {self.name} law has no dry contact in closed form")

    def contact_half_width(self, p: Parameters) -> float:
        """The dry contact's half-width [m]: the length scale of the contact-scaled steady solve."""
        return self.dry_contact(p).half_width

    def validity(self, p: Parameters, h: np.ndarray, l: np.ndarray, pressure=None) -> dict:
        """The law's own validity indicators over a trajectory (SI series: the film's scale h, the contact length
        l, the pressure field if saved): name -> largest value (limits in `validity.LIMITS`). The thin laws add
        their deformation error against the exact layer at the thinnest film."""
        if not self.thin or not np.any(h > 0):
            return {}
        from .choice import law_error

        return {"wall_law_error": law_error(p, self.name, float(np.min(h[h > 0])))}

    def deformation(self, p: Parameters, x: np.ndarray, pressure: np.ndarray) -> np.ndarray:
        """delta(x) [m] (negative: pushed in) under the pressure sampled on the uniform points x [m], by the
        multiplier applied to the samples' Fourier transform (zero-padded: the pressure decays)."""
        n = len(x)
        m = 4 * n
        k = 2 * math.pi * np.fft.rfftfreq(m, d=float(x[1] - x[0]))
        mult = np.zeros_like(k)
        mult[1:] = self.multiplier(p, k[1:])
        mult[0] = mult[1]
        return -np.fft.irfft(mult * np.fft.rfft(pressure, m), m)[:n]

    # -- numerics ------------------------------------------------------------------------------------------------

    def boundary_layer_width(self, H_min: float, U: float, beta: float, Lam: float, shape: tuple | None) -> float:
        """The width, in the dry contact's units, of the film's boundary layers at a deep contact's edges (the
        contact-scaled solve gathers nodes over it), at thinnest film H_min, speed U, spin beta, compliance Lam: on a
        local layer a departure from the film H_min relaxes over H_min^3/(6 U (1 + beta) Lam) (docs/wall_laws.md
        section 7)."""
        return H_min**3 / (6 * U * (1 + beta) * Lam)

    def steady_n(self, Lambda: float) -> int:
        """Grid intervals of the gap-scaled steady solve at compliance Lambda (tests/models/test_steady.py)."""
        for bound, n in ((1.5, 96), (5.0, 128), (20.0, 160)):
            if Lambda <= bound:
                return n
        return 192

    def transient_grid_n(self, Lambda_max: float | None) -> tuple[int, str] | None:
        """A run's spectral grid for solver.grid_n = "auto" where the law needs its own, with why; None: the
        compliance decides (`simulation.plans.auto_grid_n`)."""
        return None

    @abc.abstractmethod
    def steady_operator(self, grid, shape: tuple | None = None):
        """The opening per unit Lambda as a matrix on a `WholeLine` grid's nodes (a JAX array); `shape` = (h_e/l,
        nu) where `shape_dependent`."""

    def finer_opening(self, grid, shape: tuple | None, P):
        """The opening per unit Lambda of the nodal pressure P on a `WholeLine` grid, its sampling one level finer
        than the grid's (numpy), without building that operator: a refined steady solve's check, where `sampled`."""
        raise NotImplementedError(f"the {self.name} law's steady operator samples nothing")

    def steady_operator_derivatives(self, grid, shape: tuple) -> tuple | None:
        """(d/d(h_e/l), d/d nu) of `steady_operator` at `shape` (JAX arrays; the fit's sensitivities), where the law
        is `shape_dependent`; None where its operator depends on nothing but the grid."""
        if self.shape_dependent:
            raise NotImplementedError(f"the {self.name} law gives no derivatives of its steady operator")
        return None

    @abc.abstractmethod
    def film_operator(self, Lambda_r: float, grid, slenderness: float, poisson_ratio: float):
        """The film's wall law on a run's grid (`physics.wall.AbstractWallLaw`) at the reference compliance
        Lambda_r, for a layer of slenderness h_e/l_r and Poisson ratio nu."""

    def film_operator_tangents(self, wall, grid, slenderness: float, poisson_ratio: float, d_log_C, d_tau, d_nu):
        """The derivatives of the film's wall law `wall` (`film_operator`'s, with Lambda_r = C p_r l_r^(s-1)/h_r
        times `contact_factor` at l_r) along changes of ln(C p_r l_r^(s-1)/h_r), of the slenderness h_e/l_r and of
        nu, one change per entry of the three sequences: a list of pytrees shaped like `wall` (the forward
        sensitivities of a run, `fitting.forward`). Here: a law whose operator is Lambda_r times one that depends on
        the grid alone, and whose contact factor is 1."""
        import jax
        import jax.numpy as jnp

        if self.shape_dependent:
            raise NotImplementedError(f"the {self.name} law gives no derivatives of its film operator")
        zero = jax.tree.map(jnp.zeros_like, wall)
        return [_with_Lambda(zero, wall.Lambda_r * c) for c in d_log_C]


def _with_Lambda(tangent, d_Lambda):
    """`tangent` (a wall law's pytree) with its Lambda_r's entry set to d_Lambda."""
    import equinox as eqx
    import jax.numpy as jnp

    return eqx.tree_at(lambda w: w.Lambda_r, tangent, jnp.asarray(d_Lambda, dtype=float))


_REGISTRY: Registry[AbstractLaw] = Registry(
    "wall law", AbstractLaw, order=lambda law: (law.cost, law.name), reserved=("auto", "rigid")
)
"""Every wall law, by name, cheapest first."""
register, unregister, get, find, names = _REGISTRY.functions()


def reduced_model_laws() -> str:
    """The laws the reduced model is derived for, in words ("the Winkler law")."""
    titles = [get(n).title or n for n in names() if get(n).reduced_model]
    return f"the {' and '.join(titles)} law" + ("s" if len(titles) > 1 else "")


__all__ = ["AbstractLaw", "find", "get", "names", "reduced_model_laws", "register", "unregister"]
