"""The reduced soft model (Winkler layer, small compliance): the pressure eliminated adiabatically, an ODE for
(eta, X_c, theta) whose loads are the small-compliance expansions of docs/reduced_model.md.

In reference units, eps = Lambda_r, H0 = eta + X^2 (docs/reduced_model.md sections 2-4):

    int P dX    = -(3 pi/2) eta'/eta^(3/2) + eps [ (3 pi/8) V^2/eta^(7/2) + (45 pi/16) eta''/eta^(7/2)
                                                   - (63 pi/8) eta'^2/eta^(9/2) ]                     + O(eps^3)
    int X P dX  = pi V/eta^(1/2) + eps [ (23 pi/16) V eta'/eta^(7/2) - (pi/4) V'/eta^(5/2) ]
                  - eps^2 (273 pi/640) V^3/eta^(11/2)                                                  + O(eps^4)
    int dX/H    = pi/eta^(1/2) + eps (15 pi/16) eta'/eta^(7/2) - eps^2 (21 pi/80) V^2/eta^(11/2)          + O(eps^4)

The rates eta'' and V' inside the O(eps) brackets are replaced by their leading-order values (reduction of order):
kept as unknowns, they make the lift and drag balances differential in eta' and V with coefficients of order eps,
whose extra modes grow like exp(8 tau/(15 eps)) and exp(4 tau/eps) (`naive_rates` keeps them, for the test that
shows it).
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp

from .. import _jax  # noqa: F401  (float64)
from . import scenes
from .base import AbstractSlavedSystem, Elimination
from .loads import Loads, Prescribed

PI = jnp.pi
# coefficients of the expansions above, at eta = 1 (each term's power of eta follows from the scaling symmetry)
LIFT_SLIDING = 3 * PI / 8  # V^2
LIFT_SQUEEZE_RATE = 45 * PI / 16  # eta''
LIFT_SQUEEZE_SQUARE = -63 * PI / 8  # eta'^2
MOMENT_SQUEEZE = 23 * PI / 16  # V eta'
MOMENT_ACCELERATION = -PI / 4  # V'
MOMENT_SECOND = -273 * PI / 640  # V^3
GAP_SQUEEZE = 15 * PI / 16  # eta' in int dX/H
GAP_SECOND = -21 * PI / 80  # V^2 in int dX/H
STEADY_PRESSURE_1 = -3.0 / 5.0  # P1 = V^2/eta^4 * (-3/5)(5 xi^2 - 3)/(1 + xi^2)^5, xi = X/eta^(1/2), steady sliding


def lift(eps, eta, V, deta, d2eta):
    """int P dX to O(eps) (units p_r l_r)."""
    return -1.5 * PI * deta / eta**1.5 + eps * (
        LIFT_SLIDING * V**2 / eta**3.5 + LIFT_SQUEEZE_RATE * d2eta / eta**3.5 + LIFT_SQUEEZE_SQUARE * deta**2 / eta**4.5
    )


def moment(eps, eta, V, deta, dV):
    """int X P dX to O(eps^2) (units p_r l_r^2)."""
    return (
        PI * V / jnp.sqrt(eta)
        + eps * (MOMENT_SQUEEZE * V * deta / eta**3.5 + MOMENT_ACCELERATION * dV / eta**2.5)
        + eps**2 * MOMENT_SECOND * V**3 / eta**5.5
    )


def inverse_gap(eps, eta, V, deta):
    """int dX/H to O(eps^2) (units l_r/h_r)."""
    return PI / jnp.sqrt(eta) + eps * GAP_SQUEEZE * deta / eta**3.5 + eps**2 * GAP_SECOND * V**2 / eta**5.5


def gap_rate(eps, eta, V, lz, squeeze=0.0):
    """eta' from the lift balance at sliding V under the lift load l_z, with the lift's squeeze terms `squeeze`
    (zero at leading order): (2 eta^(3/2)/(3 pi)) (eps (3 pi/8) V^2/eta^(7/2) + squeeze - l_z)."""
    return (2.0 * eta**1.5 / (3 * PI)) * (eps * LIFT_SLIDING * V**2 / eta**3.5 + squeeze - lz)


def corrections(eps, eta, leading):
    """(the moment's O(eps) terms, the lift's eta'' and eta'^2 terms) on the leading-order manifold `leading` =
    (V0, eta0', V0', eta0'')."""
    V0, deta0, dV0, d2eta0 = leading
    moment_rest = moment(eps, eta, V0, deta0, dV0) - PI * V0 / jnp.sqrt(eta)
    squeeze = lift(eps, eta, 0.0, deta0, d2eta0) + 1.5 * PI * deta0 / eta**1.5
    return moment_rest, squeeze


def pressure(X, eps, eta, V, deta):
    """The rigid-wall pressure plus the steady O(eps) deformation correction (units p_r): what the reduced model
    records as its pressure profile (the transient O(eps) parts are not included)."""
    H0 = eta + X**2
    xi2 = X**2 / eta
    P1 = STEADY_PRESSURE_1 * V**2 / eta**4 * (5.0 * xi2 - 3.0) / (1.0 + xi2) ** 5
    return (2.0 * V * X - 3.0 * deta) / H0**2 + eps * P1


class ReducedSystem(AbstractSlavedSystem):
    """Small-compliance Winkler layer: state (eta, X_c, theta); the loads of the module docstring, balanced per scene.

    Torque-free or applied torque: int P = l_z, int X P = (l_x - l_t)/2, W int dX/H = (l_x + l_t)/2 (the drag
    2 int X P + int tau with int tau = -int X P + W int dX/H). Held: W = V and int X P + V int dX/H = l_x.
    Prescribed: eta' and (V + W)/2 given, int tau = 0.
    """

    X: jnp.ndarray  # output grid for the pressure
    eps: jnp.ndarray  # Lambda_r
    loads: Loads
    theta_rate: jnp.ndarray
    prescribed: Prescribed | None
    scene_args: jnp.ndarray  # the scene's `arguments`
    scene: str = eqx.field(static=True)

    def _leading(self, tau, eta):
        """Leading-order (V, eta') as functions of (tau, eta): the slow manifold the corrections are evaluated on."""
        return scenes.get(self.scene).reduced_leading(self, tau, eta)

    def _leading_rates(self, tau, eta):
        """(V, eta', V', eta'') on the slow manifold: the total tau-derivatives of `_leading` along eta' itself."""
        V, deta = self._leading(tau, eta)
        (dV, d2eta) = jax.jvp(self._leading, (tau, eta), (jnp.ones_like(tau), deta))[1]
        return V, deta, dV, d2eta

    def unknowns(self, tau, eta):
        """(V, eta', W) at (tau, eta): the scene's balances of the loads above (`AbstractScene.reduced_unknowns`)."""
        return scenes.get(self.scene).reduced_unknowns(self, tau, eta, self._leading_rates(tau, eta))

    def solve(self, tau, y):
        eta = y[0]
        u = self.unknowns(tau, eta)
        V, deta, W = u
        _, _, dV0, d2eta0 = self._leading_rates(tau, eta)
        M = moment(self.eps, eta, V, deta, dV0)
        S = inverse_gap(self.eps, eta, V, deta)
        shear = -M + W * S
        forces = {"lift": lift(self.eps, eta, V, deta, d2eta0), "drag": M + W * S, "shear": shear}
        return Elimination(u, forces)

    def pressure(self, eta, V, deta):
        return pressure(self.X, self.eps, eta, V, deta)

    def deformed_min_gap(self, eta, P):
        return jnp.min(eta + self.X**2 + self.eps * P)

    def steady_measure(self, tau, y):
        """|eta'|/eta in units of the gap time 1/Lambda_r, as for the film."""
        return jnp.abs(self.unknowns(tau, y[0])[1]) / jnp.abs(y[0]) / self.eps


def naive_rates(system: ReducedSystem, tau, z):
    """The naive truncation, for the stability test only: the same expansions with eta'' and V' kept as unknowns.

    State z = (eta, eta', V); the lift balance is solved for eta'' and the moment balance for V' (torque-free scene).
    Returns dz/dtau. Its two extra modes grow like exp(8 tau/(15 eps)) and exp(4 tau/eps) at eta = 1.
    """
    eta, deta, V = z
    eps = system.eps
    lz, lx, lt = system.loads(tau)
    rest = lift(eps, eta, V, deta, 0.0)
    d2eta = (lz - rest) * eta**3.5 / (eps * LIFT_SQUEEZE_RATE)
    m_rest = moment(eps, eta, V, deta, 0.0)
    dV = (0.5 * (lx - lt) - m_rest) * eta**2.5 / (eps * MOMENT_ACCELERATION)
    return jnp.stack([deta, d2eta, dV])


__all__ = ["ReducedSystem", "corrections", "gap_rate", "inverse_gap", "lift", "moment", "naive_rates", "pressure"]
