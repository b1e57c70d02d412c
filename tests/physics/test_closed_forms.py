"""The closed forms against each other: A, B and Lambda* (docs/model.md section 5) must follow from the
small-compliance drag and lift."""

import math

import pytest

from transient import closed_forms as cf

from ..conftest import params_with_lambda_star


def test_prefactors():
    assert cf.A == pytest.approx(3**0.2 / 2**2.4, rel=1e-15)
    assert cf.B == pytest.approx(3**0.4 / 2**1.8, rel=1e-15)
    assert cf.lift_3(21 / 256) == pytest.approx(2157 * math.pi / 2048, rel=1e-14)


@pytest.mark.parametrize("Lstar", [0.01, 0.3, 2.0])
def test_buoyancy_closed_form_balances_leading_order_loads(Lstar):
    """u_c, h_f from (A, B) must balance W sin and W cos with drag = rigid drag, lift = 3 pi/8 Lambda."""
    p = params_with_lambda_star(Lstar)
    c = cf.buoyancy_closed_form(p)
    a, mu = p.cylinder.radius, p.liquid.viscosity
    Lam = cf.compliance(mu, c.u_c, a, c.h_f, p.layer.kappa)
    assert Lam == pytest.approx(c.Lambda_star, rel=1e-12)
    assert c.Lambda_star == pytest.approx(Lstar, rel=1e-12)
    drag = cf.drag_scale(mu, c.u_c, a, c.h_f)
    lift = cf.lift_scale(mu, c.u_c, a, c.h_f) * cf.LIFT_1 * Lam
    assert drag == pytest.approx(p.weight * math.sin(p.incline.alpha), rel=1e-12)
    assert lift == pytest.approx(p.weight * math.cos(p.incline.alpha), rel=1e-12)
    assert c.beta == pytest.approx(cf.beta_series(Lam), rel=1e-12)
    # state_from_coefficients inverts the same balances
    u, h = cf.state_from_coefficients(p, 1.0, cf.LIFT_1 * Lam)
    assert (u, h) == pytest.approx((c.u_c, c.h_f), rel=1e-12)
    # and the one-equation form Lambda lift^4/drag^3 = target gives Lambda* back
    assert Lam * (cf.LIFT_1 * Lam) ** 4 == pytest.approx(cf.load_balance_target(p), rel=1e-12)


def test_time_scales_values():
    """The three times at a state with round numbers, computed by hand: l = sqrt(2 a h_f) = sqrt(1e-7) m, so
    advective l/u_c = 0.316228 s, elastic Lambda l/u_c = 0.0316228 s, gap l/(Lambda u_c) = 3.16228 s; a rigid
    wall (Lambda = 0) has no gap time."""
    t = cf.time_scales(5e-3, 1e-3, 1e-5, 0.1)
    assert (t.advective, t.elastic, t.gap) == pytest.approx((0.31622777, 0.031622777, 3.1622777), rel=1e-7)
    assert cf.time_scales(5e-3, 1e-3, 1e-5, 0.0).gap == math.inf
