"""The reduced soft model (docs/reduced_model.md): its coefficients by an independent quadrature, its error against
the full DAE and the order of that error, the instability of the naive truncation, and rigid = full as kappa -> 0."""

import math

import numpy as np
import pytest
from numpy.polynomial import Chebyshev

import transient
from tests.conftest import params_with_lambda_star, winkler_layer_with_lambda_star
from tests.helpers import write_scenario
from transient.models import reduced

PI = math.pi
HALF = (-PI / 2, PI / 2)


def _cheb(f, deg=240):
    """Chebyshev series in s of f(s) on (-pi/2, pi/2) (X = eta^(1/2) tan s maps the line onto it)."""
    return Chebyshev.interpolate(f, deg, domain=HALF)


def _line_integral(g, eta):
    """int g(X) dX over the line, as int g(X(s)) dX/ds ds."""
    r = math.sqrt(eta)
    c = _cheb(lambda s: g(r * np.tan(s)) * r / np.cos(s) ** 2).integ()
    return c(HALF[1]) - c(HALF[0])


def _cumulative(g, eta, start):
    """X -> int_{X(start)}^X g dX' as a callable (start = 0: from X = 0; start = -pi/2: from X = -inf)."""
    r = math.sqrt(eta)
    c = _cheb(lambda s: g(r * np.tan(s)) * r / np.cos(s) ** 2).integ()
    return lambda X: c(np.arctan(X / r)) - c(start)


def first_order(eta, V, d1, dV, d2):
    """(int P1, int X P1, int P1/H0^2) by quadrature of the O(eps) problem
    (H0^3 P1_X/12)_X = P0_tau - (H0^2 P0 P0_X/4 + P0 V/2)_X, P1(+-inf) = 0 (docs/reduced_model.md section 2)."""
    H = lambda X: eta + X**2
    P0 = lambda X: (2 * V * X - 3 * d1) / H(X) ** 2
    P0X = lambda X: 2 * V / H(X) ** 2 - 4 * X * (2 * V * X - 3 * d1) / H(X) ** 3
    P0t = lambda X: -2 * (2 * V * X - 3 * d1) / H(X) ** 3 * d1 + 2 * X / H(X) ** 2 * dV - 3 / H(X) ** 2 * d2
    A = _cumulative(P0t, eta, 0.0)
    F = lambda X: A(X) - (H(X) ** 2 * P0(X) * P0X(X) / 4 + P0(X) * V / 2)
    C1 = -_line_integral(lambda X: F(X) / H(X) ** 3, eta) / _line_integral(lambda X: 1 / H(X) ** 3, eta)
    P1X = lambda X: 12 * (F(X) + C1) / H(X) ** 3
    G = _cumulative(lambda X: 1 / H(X) ** 2, eta, 0.0)
    return (
        _line_integral(lambda X: -X * P1X(X), eta),
        _line_integral(lambda X: -(X**2) * P1X(X) / 2, eta),
        _line_integral(lambda X: -P1X(X) * G(X), eta),
    )


def second_order_moment(eta, V):
    """int X P2 dX of steady sliding, by quadrature of the O(eps^2) problem (H0^3 P2_X/12 + 3 H0^2 P0 P1_X/12
    + (3 H0^2 P1 + 3 H0 P0^2) P0_X/12 + P1 V/2)_X = 0 on the steady O(eps) pressure P1."""
    H = lambda X: eta + X**2
    P0 = lambda X: 2 * V * X / H(X) ** 2
    P0X = lambda X: 2 * V / H(X) ** 2 - 8 * V * X**2 / H(X) ** 3
    F = lambda X: -(H(X) ** 2 * P0(X) * P0X(X) / 4 + P0(X) * V / 2)
    C1 = -_line_integral(lambda X: F(X) / H(X) ** 3, eta) / _line_integral(lambda X: 1 / H(X) ** 3, eta)
    P1X = lambda X: 12 * (F(X) + C1) / H(X) ** 3
    P1 = _cumulative(P1X, eta, HALF[0])
    B2 = lambda X: H(X) ** 2 * P0(X) * P1X(X) / 4 + (H(X) ** 2 * P1(X) + H(X) * P0(X) ** 2) * P0X(X) / 4 + P1(X) * V / 2
    C2 = _line_integral(lambda X: B2(X) / H(X) ** 3, eta) / _line_integral(lambda X: 1 / H(X) ** 3, eta)
    return _line_integral(lambda X: -(X**2) * 6 * (-B2(X) + C2) / H(X) ** 3, eta)


@pytest.mark.parametrize("eta", [1.0, 2.0])
def test_coefficients_match_an_independent_quadrature(eta):
    """The module's closed-form coefficients against a Chebyshev quadrature of the perturbation problems, at two gaps
    (the second checks the powers of eta). Tolerance 1e-9: the quadrature converges to ~1e-12 at degree 240."""
    V, d1, dV, d2 = 0.7, -0.3, 0.45, 0.2
    eps = 1.0  # the O(eps) parts below are read off at eps = 1
    lift1, mom1, inv1 = first_order(eta, V, d1, dV, d2)
    expected_lift = reduced.lift(eps, eta, V, d1, d2) + 1.5 * PI * d1 / eta**1.5
    expected_mom = (
        reduced.moment(eps, eta, V, d1, dV) - PI * V / math.sqrt(eta) - reduced.MOMENT_SECOND * V**3 / eta**5.5
    )
    assert float(expected_lift) == pytest.approx(lift1, rel=1e-9)
    assert float(expected_mom) == pytest.approx(mom1, rel=1e-9)
    # int dX/H = int 1/H0 - eps int P0/H0^2 + eps^2 (int P0^2/H0^3 - int P1/H0^2): the O(eps) term in closed form
    # (int P0/H0^2 = -3 eta' int H0^-4 = -(15 pi/16) eta'/eta^(7/2)), the steady O(eps^2) one by quadrature
    _, _, inv1_steady = first_order(eta, V, 0.0, 0.0, 0.0)
    p0sq = _line_integral(lambda X: (2 * V * X) ** 2 / (eta + X**2) ** 7, eta)
    assert reduced.GAP_SECOND * V**2 / eta**5.5 == pytest.approx(p0sq - inv1_steady, rel=1e-9)
    assert reduced.MOMENT_SECOND * V**3 / eta**5.5 == pytest.approx(second_order_moment(eta, V), rel=1e-9)
    assert inv1 != inv1_steady  # the transient parts of int P1/H0^2 are there (and O(eps^4) in the model)


def test_coefficients_reproduce_the_small_compliance_closed_forms():
    """Steady torque-free and held sliding from the expansions reproduce the closed forms of docs/model.md section 5 at O(Lambda^2):
    a Omega/u_c = 21/256 Lambda^2, drag factor 1 - 441/1280 Lambda^2, held torque 21/256 Lambda^2 (units
    2 pi mu u_c a l/h_f), and the first-order transient spin (docs/transient_rotation.md)."""
    eps, eta, V = 1e-4, 1.0, 1.0  # at eta = 1 the local compliance is eps V; terms O(eps^4) are below 1e-15
    M = float(reduced.moment(eps, eta, V, 0.0, 0.0))
    S = float(reduced.inverse_gap(eps, eta, V, 0.0))
    W = M / S  # torque-free: int tau = -M + W S = 0
    U = 0.5 * (V + W)
    Lam = eps * U
    assert (V - W) / (V + W) == pytest.approx(21 / 256 * Lam**2, rel=1e-6)
    assert 2 * M / (2 * PI * U) == pytest.approx(1 - 441 / 1280 * Lam**2, rel=1e-12)
    held_torque = (-M + V * S) / (2 * PI)
    held_drag = (M + V * S) / (2 * PI * V)
    assert held_torque == pytest.approx(21 / 256 * (eps * V) ** 2, rel=1e-6)
    assert held_drag == pytest.approx(1 - 441 / 1280 * (eps * V) ** 2, rel=1e-12)
    # prescribed kinematics, first order: a Omega/u_r = (V - W)/2 = (eps/8) d/dtau (U/eta^2)
    dU, deta = 0.3, -0.2
    Mt = float(reduced.moment(eps, eta, U, deta, dU)) - eps**2 * reduced.MOMENT_SECOND * U**3
    St = float(reduced.inverse_gap(eps, eta, U, deta)) - eps**2 * reduced.GAP_SECOND * U**2
    Wt = (2 * PI * U / math.sqrt(eta) + Mt - PI * U / math.sqrt(eta)) / (St + PI / math.sqrt(eta))
    spin = 0.5 * ((2 * U - Wt) - Wt)
    assert spin == pytest.approx(eps / 8 * (dU / eta**2 - 2 * U * deta / eta**3), rel=1e-3)  # O(eps) relative rest


def _pair(tmp_path, lam, samples=60, t_end_gap_times=10.0):
    p = params_with_lambda_star(lam)
    layer = winkler_layer_with_lambda_star(lam)
    out = {}
    for m in ("full", "reduced"):
        path = write_scenario(
            tmp_path / f"{m}_{lam}.toml",
            extends="small_compliance.toml",
            layer=layer,
            solver={"model": m},
            initial={"gap_over_steady": 2.0},
            stop={"t_end_gap_times": t_end_gap_times},
            output={"samples": samples, "path": str(tmp_path / f"{m}_{lam}.h5")},
        )
        out[m] = transient.run(path)
    return p, out["full"], out["reduced"]


@pytest.mark.slow
def test_reduced_agrees_with_full_within_its_error_and_at_order_two(tmp_path):
    """Torque-free relaxation from 2 h* (the rigid-pressure start) at Lambda* = 0.01, 0.02, 0.04: the reduced model's
    largest error over the run (h_f, u_c; Omega after the initial elastic layer of 20 elastic times, which the reduced
    model starts beyond) is within the choice's estimate C Lambda*^2 and falls at order 2 (1.8-2.2: the neglected
    terms are O(Lambda^3) in the lift, O(Lambda^4) in the moment)."""
    from transient.models.choice import REDUCED_ERROR_COEFFICIENT

    errors = []
    for lam in (0.01, 0.02, 0.04):
        p, full, red = _pair(tmp_path, lam)
        assert full.setup.plan.model == "full" and red.setup.plan.model == "reduced"
        f, g = full.series, red.series
        np.testing.assert_allclose(f["t"], g["t"], rtol=1e-14)
        after = f["t"] > 20 * full.setup.ref.Lambda * full.setup.ref.t
        e = {k: np.max(np.abs(g[k] / f[k] - 1)) for k in ("h_f", "u_c")}
        e["omega"] = np.max(np.abs(g["omega"][after] / f["omega"][after] - 1))
        assert max(e.values()) <= REDUCED_ERROR_COEFFICIENT * lam**2, (lam, e)
        errors.append(e)
    for k in ("h_f", "u_c", "omega"):
        order = math.log(errors[2][k] / errors[0][k]) / math.log(4.0)
        assert 1.8 <= order <= 2.2, (k, order, errors)


def test_naive_truncation_grows_and_reduction_of_order_does_not(tmp_path):
    """With eta'' and V' kept as unknowns (the naive truncation) the model has modes growing like exp(8 tau/(15 eps)):
    started on the reduced model's state, it leaves it by O(1) within two reference times, while the reduced model
    stays within 1e-3 of the full DAE over the same span (after the elastic layer) and over the whole run."""
    from scipy.integrate import solve_ivp

    p, full, red = _pair(tmp_path, 0.02, samples=40, t_end_gap_times=1.0)
    system, ref = red.setup.system, red.setup.ref
    eps = float(system.eps)
    eta0 = float(red.setup.plan.eta0)
    V0, deta0, _ = (float(x) for x in system.unknowns(0.0, eta0))
    sol = solve_ivp(
        lambda tau, z: np.asarray(reduced.naive_rates(system, tau, z)),
        (0.0, 2.0),
        [eta0, deta0, V0],
        method="LSODA",
        rtol=1e-10,
        atol=1e-12,
        dense_output=True,
    )
    taus = np.linspace(0.0, sol.t[-1], 200)
    eta_naive = sol.sol(taus)[0]
    eta_reduced = np.interp(taus, red.series["t"] / ref.t, red.series["h_f"] / ref.h)
    growth = np.max(np.abs(eta_naive / eta_reduced - 1))
    assert not sol.success or growth > 0.5, (sol.message, growth)  # it blows up (or the integrator gives up)
    assert 8 * 2.0 / (15 * eps) > 50  # the growth factor exp(53) the mode allows over this span
    rel = np.abs(red.series["h_f"] / full.series["h_f"] - 1)
    assert np.max(rel) < 1e-3


def _sediment(tmp_path, thickness, model):
    path = write_scenario(
        tmp_path / f"{model}_{thickness}.toml",
        extends="small_compliance.toml",
        layer={"model": "winkler", "thickness_m": thickness},
        solver={"model": model, "rtol": 1e-11, "atol": 1e-14},
        initial={"gap_m": 2e-5},
        stop={"t_end_s": 2.0},
        output={"samples": 30, "spacing": "linear", "path": str(tmp_path / f"{model}_{thickness}.h5")},
    )
    return transient.run(path)


def test_rigid_equals_full_as_the_compliance_vanishes(tmp_path):
    """A cylinder sinking from 20 um for 2 s towards a 3 um coating, and towards coatings 10x and 100x thinner (the
    compliance kappa falls with them): the full DAE's gap departs from the rigid model's by an amount that falls like
    kappa (order 0.9-1.1), to below 1e-6 relative at the thinnest. At rtol 1e-11: the difference at the thinnest is
    ~7e-9, and the default BDF's gap error is ~30x its rtol (3e-7 at the default 1e-8, docs/numerics.md)."""
    diffs = []
    for h_e in (3e-6, 3e-7, 3e-8):
        rigid, full = _sediment(tmp_path, h_e, "rigid"), _sediment(tmp_path, h_e, "full")
        assert rigid.setup.plan.model == "rigid" and full.setup.plan.model == "full"
        diffs.append(np.max(np.abs(full.series["h_f"] / rigid.series["h_f"] - 1)))
    orders = [math.log10(diffs[i] / diffs[i + 1]) for i in range(2)]
    assert all(0.9 <= o <= 1.1 for o in orders), (diffs, orders)
    assert diffs[-1] < 1e-6, diffs
