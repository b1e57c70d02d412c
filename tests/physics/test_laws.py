"""Wall laws: the exact layer's response against an independent elasticity solve, its limits, the elastic constants as
users give them, the incompressible law's coefficients and scaling laws against the numerics, and the auto choice."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_bvp

from transient.errors import ParameterError
from transient.physics import closed_forms as cf
from transient.physics.laws import LAWS, choose, exact_multiplier, law_errors
from transient.physics.params import MODERATE, Layer, Parameters

AUTO = {k: v for k, v in MODERATE.items() if k != "wall_law"}  # the default scenario's layer, its law chosen
BASE = {k: v for k, v in AUTO.items() if k != "lame_lambda"}


def _layer_bvp(k, nu):
    """-w(0) of a bonded layer (h = G = 1, base z = -1 clamped, shear-free top under unit pressure), by collocation
    of Navier's equations in Fourier space (u = i U(z) e^{ikx}, w = W(z) e^{ikx}): independent of the closed form."""
    lam = 2 * nu / (1 - 2 * nu)

    def f(z, y):
        U, dU, W, dW = y
        ddU = k**2 * U + (lam + 1) * k * (k * U - dW)
        ddW = (k**2 * W + (lam + 1) * k * dU) / (lam + 2)
        return np.vstack([dU, ddU, dW, ddW])

    def bc(ya, yb):
        return np.array([ya[0], ya[2], yb[1] + k * yb[2], (lam + 2) * yb[3] - lam * k * yb[0] + 1.0])

    z = np.linspace(-1.0, 0.0, 200)
    sol = solve_bvp(f, bc, z, np.zeros((4, z.size)), tol=1e-10, max_nodes=100000)
    assert sol.success
    return -sol.sol(0.0)[2]


@pytest.mark.parametrize("nu", [0.0, 0.3, 0.45, 0.49])
@pytest.mark.parametrize("k", [0.1, 1.0, 4.0])
def test_exact_layer_matches_an_elasticity_solve(k, nu):
    # Two computations of the same response: the closed-form multiplier (derived in docs/wall_laws.md) and a boundary-value
    # solve of the layer's equations at tolerance 1e-10; 1e-7 leaves room for the collocation's error in the solve.
    assert exact_multiplier(k, 1.0, 1.0, nu) == pytest.approx(_layer_bvp(k, nu), rel=1e-7)


def test_exact_layer_limits():
    G, h = 1e4, 1e-4
    # thin compressible: Winkler's kappa, the error shrinking like (kh)^2 with the coefficient of the expansion
    nu = 0.3
    kappa = h * (1 - 2 * nu) / (2 * G * (1 - nu))
    b = h**3 * nu * (4 * nu - 1) / (6 * G * (1 - nu) ** 2)  # m = kappa + b k^2 + O(k^4)
    errs = [exact_multiplier(t / h, h, G, nu) / kappa - 1 for t in (0.02, 0.01)]
    assert errs[0] / errs[1] == pytest.approx(4.0, rel=1e-3)
    assert errs[1] == pytest.approx(b * (0.01 / h) ** 2 / kappa, rel=1e-3)
    # thin incompressible: h^3 k^2/(3G), relative error -(9/5)(kh)^2
    for t in (0.02, 0.01):
        m = exact_multiplier(t / h, h, G, 0.5)
        assert m / (h**3 * (t / h) ** 2 / (3 * G)) - 1 == pytest.approx(-9 / 5 * t**2, rel=1e-3)
    # thick: the half-space (1 - nu)/(G k), exponentially close
    for nu in (0.3, 0.5):
        k = 20.0 / h
        assert exact_multiplier(k, h, G, nu) == pytest.approx((1 - nu) / (G * k), rel=1e-12)


def test_elastic_constants_as_users_give_them():
    G, nu = 3e4, 0.4
    lam = 2 * G * nu / (1 - 2 * nu)
    by_g_nu = Layer.from_moduli(1e-4, shear_modulus=G, poisson_ratio=nu)
    by_e_nu = Layer.from_moduli(1e-4, youngs_modulus=2 * G * (1 + nu), poisson_ratio=nu)
    by_g_lam = Layer.from_moduli(1e-4, shear_modulus=G, lame_lambda=lam)
    for other in (by_e_nu, by_g_lam):
        assert other.shear_modulus == pytest.approx(G, rel=1e-15)
        assert other.poisson_ratio == pytest.approx(nu, rel=1e-15)
    assert by_g_nu.kappa == pytest.approx(1e-4 / (2 * G + lam), rel=1e-15)
    gel = Layer.from_moduli(1e-4, youngs_modulus=3e3, poisson_ratio=0.5)
    assert gel.kappa == 0.0 and gel.lame_lambda == math.inf and gel.shear_modulus == 1e3


@pytest.mark.parametrize(
    "given, field",
    [
        ({"shear_modulus": 1e4, "lame_lambda": 1e4, "poisson_ratio": 0.3}, "lame_lambda"),
        ({"youngs_modulus": 1e4}, "youngs_modulus"),
        ({"shear_modulus": 1e4, "youngs_modulus": 3e4}, "youngs_modulus"),
        ({"shear_modulus": 1e4, "poisson_ratio": 0.6}, "poisson_ratio"),
        ({"youngs_modulus": 1e4, "poisson_ratio": -0.1}, "poisson_ratio"),
    ],
)
def test_bad_elastic_constants_name_the_field(given, field):
    with pytest.raises(ParameterError) as e:
        Layer.from_moduli(1e-4, **given)
    assert e.value.field == field


def _p(**over):
    """The default scenario's parameters (G = lambda: nu = 1/4), or with nu given instead of lambda."""
    return Parameters.from_flat(**{**(BASE if "poisson_ratio" in over else AUTO), **over})


def test_incompressible_closed_form_balances_the_weight():
    # The closed form is the steady state whose lift_1 Lambda and unit drag carry the weight: check both balances.
    p = _p(radius=2e-2, layer_thickness=1e-5, shear_modulus=1e3, poisson_ratio=0.5)
    assert p.wall_law == "incompressible"
    c = cf.buoyancy_closed_form(p)
    a, mu, alpha = p.cylinder.radius, p.liquid.viscosity, p.incline.alpha
    drag = cf.drag_scale(mu, c.u_c, a, c.h_f)
    lift = LAWS["incompressible"].lift_1 * c.Lambda_star * cf.lift_scale(mu, c.u_c, a, c.h_f)
    assert drag == pytest.approx(p.weight * math.sin(alpha), rel=1e-12)
    assert lift == pytest.approx(p.weight * math.cos(alpha), rel=1e-12)
    m, k, target = cf.load_balance(p)
    assert c.Lambda_star * (LAWS["incompressible"].lift_1 * c.Lambda_star) ** m == pytest.approx(target, rel=1e-12)
    # the general formula reproduces the Winkler closed form (docs/model.md section 5)
    w = _p()
    general = cf.buoyancy_closed_form(w, "winkler")
    assert cf.load_balance(w)[2] == pytest.approx(cf.load_balance_target(w), rel=1e-12)
    s, C = 1, w.layer.kappa
    Ws, tan = w.weight * math.sin(w.incline.alpha), math.tan(w.incline.alpha)
    h = (LAWS["winkler"].lift_1 ** 2 * C**2 * Ws**2 * tan**2 * (2 * w.cylinder.radius) ** s / (16 * math.pi**4)) ** 0.2
    assert general.h_f == pytest.approx(h, rel=1e-12)


@pytest.mark.parametrize("law", ["winkler", "incompressible"])
def test_series_coefficients_by_extrapolation(law):
    # lift/Lambda = lift_1 - l_3 Lambda^2 + ... and beta/Lambda^2 = beta_2 - b_4 Lambda^2 + ... (odd and even in Lambda
    # by the symmetry X -> -X): Richardson from Lambda and 2 Lambda removes the Lambda^2 term. The incompressible
    # series has l_3 ~ 5700 (it holds only for Lambda << 0.01), so Lambda = 1e-3: the remainder O(Lambda^4) ~ 1e-5
    # relative, measured; the tolerance 2e-4 is ten times it, far below any misprint of a coefficient.
    from transient.models.steady import sliding_coefficients

    L = 1e-3
    one, two = (sliding_coefficients(x, law=law) for x in (L, 2 * L))
    lift_1 = (4 * one.lift / L - two.lift / (2 * L)) / 3
    beta_2 = (4 * one.beta / L**2 - two.beta / (2 * L) ** 2) / 3
    assert lift_1 == pytest.approx(LAWS[law].lift_1, rel=2e-4)
    assert beta_2 == pytest.approx(LAWS[law].beta_2, rel=5e-4)


def test_incompressible_scaling_laws_in_the_modulus():
    # The scalings for a thin incompressible layer: h_f ~ G^(-2/7), u_c ~ G^(-1/7), Omega ~ G^(-3/7) (docs/wall_laws.md
    # section 3), measured by the direct steady solver over a decade of G at small compliance (Lambda* ~ 0.003, where
    # the next order of the lift is ~1 % and of the spin ~4 %): within 5 % of each exponent.
    from transient.models.steady import steady_state

    over = dict(radius=2e-2, layer_thickness=2e-6, poisson_ratio=0.5, angle_deg=60.0, wall_law="incompressible")
    lo, hi = (steady_state(_p(shear_modulus=G, **over)) for G in (1e3, 1e4))
    assert lo.closed.Lambda_star < 0.005
    for name, expected in (("h_f", -2 / 7), ("u_c", -1 / 7), ("omega", -3 / 7)):
        slope = math.log(getattr(hi, name) / getattr(lo, name)) / math.log(10.0)
        assert slope == pytest.approx(expected, rel=0.05), name


def test_auto_choice():
    # nu = 1/4 (G = lambda): Winkler's k^2 term vanishes, Winkler is within 0.3 % of the exact layer
    law, reason = choose(_p())
    assert law == "winkler" and "winkler: error 0.00" in reason
    # a 10 micron incompressible gel under a 2 cm cylinder: h_e/l = 0.023
    gel = _p(radius=2e-2, layer_thickness=1e-5, shear_modulus=1e3, poisson_ratio=0.5)
    assert gel.wall_law == "incompressible" and "cheapest law within" in gel.wall_law_reason
    # a 300 micron gel at nu = 0.45 (h_e/l ~ 1): neither thin-layer law holds, the exact layer is chosen
    thick = _p(layer_thickness=3e-4, shear_modulus=3e4, poisson_ratio=0.45)
    errors = law_errors(thick)
    assert min(e["error"] for e in errors.values()) > 0.05
    assert thick.wall_law == "elastic_layer" and "no thin law within" in thick.wall_law_reason
    # a forced law is kept, with the numbers
    forced = _p(wall_law="incompressible")
    assert forced.wall_law == "incompressible" and "asked for" in forced.wall_law_reason


@pytest.mark.parametrize(
    "file, model, law",
    [
        ("moderate_compliance.toml", "auto", "winkler"),  # nu = 1/4, h_e/l = 0.18: Winkler within 0.3 %
        ("incompressible_gel.toml", None, "incompressible"),  # nu = 1/2, h_e/l = 0.023: within 2 %
        ("thick_coating.toml", None, "elastic_layer"),  # nu = 0.45, h_e/l ~ 1: Winkler 41 % off, incompressible 8x
    ],
)
def test_auto_choice_in_three_shipped_scenes(tmp_path, file, model, law):
    from transient.io import scenario

    from ..helpers import write_scenario

    path = write_scenario(tmp_path / "s.toml", file, **({"layer": {"model": model}} if model else {}))
    p = scenario.load(path).parameters
    assert p.layer.model == "auto" and p.wall_law == law, p.wall_law_reason


def test_winkler_forced_on_an_incompressible_layer_is_refused():
    # kappa = 0 at nu = 1/2: a Winkler layer would be a rigid wall, and its closed forms divide by zero
    with pytest.raises(ParameterError) as e:
        _p(poisson_ratio=0.5, wall_law="winkler")
    assert e.value.field == "poisson_ratio" and "incompressible" in str(e.value)
    assert _p(poisson_ratio=0.5).wall_law in ("incompressible", "elastic_layer")  # auto never picks kappa = 0
