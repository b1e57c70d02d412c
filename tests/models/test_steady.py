"""Steady sliding and the buoyancy steady state against the small-compliance closed forms (docs/model.md section 5) and our own convergence studies."""

import math

import numpy as np
import pytest

import transient
from transient import closed_forms as cf
from transient import sliding_coefficients, steady_state

from ..conftest import params_with_lambda_star


def _richardson(f, lams):
    """Extrapolate c(Lambda) = c0 + c1 Lambda^2 + c2 Lambda^4 to Lambda = 0 from three values (even series)."""
    h = np.asarray(lams) ** 2
    V = np.vander(h, 3, increasing=True)
    return np.linalg.solve(V, [f(l) for l in lams])[0]


LAMS = (0.01, 0.02, 0.04)
# Tolerance: the first neglected term of the even series is O(Lambda^6) = 4e-9 at Lambda = 0.04 times
# a coefficient of order 1-10; the Newton solves are converged to ~1e-14 absolute, which divided by
# Lambda^2 = 1e-4 gives 1e-10. 1e-6 relative leaves room for both and still tests 6 digits.
TOL = 1e-6


def test_beta_over_lambda2_tends_to_21_over_256():
    b2 = _richardson(lambda l: sliding_coefficients(l).beta / l**2, LAMS)
    print(f"\nbeta/Lambda^2 -> {b2:.9f} (21/256 = {21 / 256:.9f})")
    assert b2 == pytest.approx(21 / 256, rel=TOL)


def test_drag_correction_tends_to_441_over_1280():
    d2 = _richardson(lambda l: (1 - sliding_coefficients(l).drag) / l**2, LAMS)
    print(f"\n(1 - drag)/Lambda^2 -> {d2:.9f} (441/1280 = {441 / 1280:.9f})")
    assert d2 == pytest.approx(441 / 1280, rel=TOL)


def test_lift_series_coefficients():
    # lift/Lambda = l1 - l3 Lambda^2 + O(Lambda^4): both coefficients from one extrapolation
    h = np.asarray(LAMS) ** 2
    vals = [sliding_coefficients(l).lift / l for l in LAMS]
    l1, m3, _ = np.linalg.solve(np.vander(h, 3, increasing=True), vals)
    print(
        f"\nlift: linear {l1:.9f} (3pi/8 = {3 * math.pi / 8:.9f}); cubic {-m3:.7f} (2157pi/2048 = {2157 * math.pi / 2048:.7f});"
        f" cubic/linear = {-m3 / l1:.7f} (2157/768 = {2157 / 768:.7f})"
    )
    assert l1 == pytest.approx(3 * math.pi / 8, rel=TOL)
    # the cubic coefficient comes from a difference of order Lambda^2 = 1e-4 of the values: 1e-4 relative
    assert -m3 == pytest.approx(2157 * math.pi / 2048, rel=1e-4)
    assert -m3 / l1 == pytest.approx(2157 / 768, rel=1e-4)


def test_held_cylinder_torque_is_21_over_256_lambda2():
    t2 = _richardson(lambda l: sliding_coefficients(l, torque_free=False).torque / l**2, LAMS)
    print(f"\nheld torque/Lambda^2 -> {t2:.9f}")
    assert t2 == pytest.approx(21 / 256, rel=TOL)
    held = sliding_coefficients(0.3, torque_free=False)
    assert held.beta == 0.0
    # cubic lift coefficient with beta_2 = 0 (docs/model.md section 5): 3 pi 761/2048
    h = np.asarray(LAMS) ** 2
    vals = [sliding_coefficients(l, torque_free=False).lift / l for l in LAMS]
    _, m3, _ = np.linalg.solve(np.vander(h, 3, increasing=True), vals)
    assert -m3 == pytest.approx(cf.lift_3(0.0), rel=1e-4)


def _golden_max(f, a, b, tol):
    g = (math.sqrt(5) - 1) / 2
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = f(c), f(d)
    while b - a > tol:
        if fc > fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            fd = f(d)
    return 0.5 * (a + b)


def test_lift_maximum_near_2_2():
    """An independent steady-sliding computation, read off its published figure, puts the lift maximum at about
    Lambda = 2.2: the 0.15 band is the reading's precision (ours is 2.140)."""
    lam_max = _golden_max(lambda l: sliding_coefficients(l).lift, 1.0, 4.0, 1e-4)
    print(f"\nlift maximum at Lambda = {lam_max:.5f}; lift there {sliding_coefficients(lam_max).lift:.6f}")
    assert round(lam_max, 1) == pytest.approx(2.2, abs=0.15)
    # 3 significant digits: the bracket (1e-4) is far below the last digit
    assert sliding_coefficients(lam_max).lift > max(
        sliding_coefficients(lam_max * 0.99).lift, sliding_coefficients(lam_max * 1.01).lift
    )


def test_beta_below_0_1_up_to_lambda_100():
    lams = np.geomspace(1e-3, 100, 12)
    betas = [sliding_coefficients(l).beta for l in lams]
    print("\nbeta(Lambda):", ", ".join(f"{l:.3g}:{b:.4g}" for l, b in zip(lams, betas)))
    assert max(betas) < 0.1
    assert np.all(np.diff(betas) > 0)


@pytest.mark.parametrize("Lam", [0.05, 1.0, 10.0, 100.0])
def test_torque_free_and_tangential_balance(Lam):
    s = sliding_coefficients(Lam)
    assert abs(s.torque) < 1e-10
    assert s.drag == pytest.approx(s.pressure_moment, abs=1e-10)
    # independent check of the pressure moment: trapezoid rule (step 1e-4, error ~1e-9) on the
    # interpolated profile over |X| < L, plus both far-field tails from the expansion of
    # P' = (C - 6(1+beta)H)/H^3 for H ~ X^2: P = 2(1+beta)/X^3 - (C + 12(1+beta))/(5 X^5) + O(Lambda X^-8),
    # so each tail of int X P dX is 2(1+beta)/L - (C + 12(1+beta))/(15 L^3), error O(L^-5) = 1e-8 at L = 40
    L = 40.0
    X = np.linspace(-L, L, 800001)
    P = s.pressure(X)
    tail = 2 * (2 * (1 + s.beta) / L - (s.flux + 12 * (1 + s.beta)) / (15 * L**3))
    moment = np.trapezoid(X * P, X) + tail
    assert moment / math.pi == pytest.approx(s.pressure_moment, rel=1e-6)


def test_pressure_far_field_decay():
    s = sliding_coefficients(0.5)
    X = np.array([-100.0, -50.0, 50.0, 100.0])
    P = s.pressure(X)
    # P ~ 2 (1 + beta)/X^3 - (C + 12(1 + beta))/(5 X^5) (expansion of the integrated Reynolds
    # equation for H ~ X^2; PHYSICS.md section 7 gives the leading term); next term O(X^-7) = 1e-7 relative
    # at X = 50. The interpolated profile between nodes is good to ~1e-11 absolute out there, where
    # P ~ 2e-6 at X = 100: hence 1e-5 relative. The O(X^-5) term (4e-4 of the value at X = 50) is resolved.
    expected = 2 * (1 + s.beta) - (s.flux + 12 * (1 + s.beta)) / (5 * X**2)
    assert P * X**3 == pytest.approx(expected, rel=1e-5)
    assert not P * X**3 == pytest.approx(2 * (1 + s.beta), rel=1e-4)


@pytest.mark.slow
def test_buoyancy_steady_differences_shrink_like_lambda_star_squared():
    lstars = np.geomspace(0.01, 0.2, 5)
    diffs = []
    for L in lstars:
        st = steady_state(params_with_lambda_star(L))
        # the steady state balances the loads with its own coefficients
        p = st.parameters
        drag = cf.drag_scale(p.liquid.viscosity, st.u_c, p.cylinder.radius, st.h_f) * st.drag
        lift = cf.lift_scale(p.liquid.viscosity, st.u_c, p.cylinder.radius, st.h_f) * st.lift
        assert drag == pytest.approx(p.weight * math.sin(p.incline.alpha), rel=1e-12)
        assert lift == pytest.approx(p.weight * math.cos(p.incline.alpha), rel=1e-12)
        assert st.Lambda == pytest.approx(
            cf.compliance(p.liquid.viscosity, st.u_c, p.cylinder.radius, st.h_f, p.layer.kappa), rel=1e-12
        )
        diffs.append([abs(v) for v in st.relative_differences.values()])
    diffs = np.array(diffs)
    orders = [np.polyfit(np.log(lstars), np.log(diffs[:, k]), 1)[0] for k in range(3)]
    print("\nLambda*:", lstars, "\n|rel diff| (u_c, h_f, omega):\n", diffs, "\nmeasured orders:", orders)
    for order in orders:
        assert 1.8 <= order <= 2.2


def test_buoyancy_steady_matches_sliding_solution():
    """The augmented Newton solve and a plain sliding solve at its Lambda must agree (independent paths)."""
    st = steady_state(params_with_lambda_star(0.4))
    sl = sliding_coefficients(st.Lambda)
    assert (st.beta, st.drag, st.lift) == pytest.approx((sl.beta, sl.drag, sl.lift), rel=1e-9)


def test_too_soft_layer_has_no_steady_state_in_gap_scales_but_one_in_contact_scales():
    """Beyond Lambda = 100 the gap-scaled family ends (NoSteadyState); `steady_state` then solves in the dry
    contact's scales, where the state is deep (Lambda far above 100) and resolved on its own grids."""
    from transient.models.steady import gap_steady_state

    p = params_with_lambda_star(1.5)
    with pytest.raises(transient.NoSteadyState, match="no buoyancy steady state with Lambda <= 100"):
        gap_steady_state(p)
    s = steady_state(p)
    assert s.method == "contact" and s.spatial_error <= 1e-6 and (s.Lambda is None or s.Lambda > 100)


@pytest.mark.slow
def test_grid_convergence_and_map_independence():
    """Spectral convergence in the grid; the map scale c (which replaces a domain size) does not matter."""
    from transient.models.steady import DEFAULT_N, default_n

    cases = [(0.3, None), (1.0, None), (10.0, None)]
    for Lam, _ in cases:
        n0 = default_n(Lam)
        ns = [16, 24, 32, 48, 64, 96, 128]
        ref = sliding_coefficients(Lam, n=2 * n0 if 2 * n0 > 128 else 256)
        errs = []
        for n in ns:
            s = sliding_coefficients(Lam, n=n)
            errs.append(max(abs(s.beta / ref.beta - 1), abs(s.drag / ref.drag - 1), abs(s.lift / ref.lift - 1)))
        rate = -np.polyfit(ns[:4], np.log(np.maximum(errs[:4], 1e-16)), 1)[0]
        print(
            f"\nLambda = {Lam}: max rel error vs n = 256 reference:",
            dict(zip(ns, [f"{e:.1e}" for e in errs])),
            f"geometric rate {rate:.2f} per node (error ~ exp(-{rate:.2f} n))",
        )
        s = sliding_coefficients(Lam)
        err = max(abs(s.beta / ref.beta - 1), abs(s.drag / ref.drag - 1), abs(s.lift / ref.lift - 1))
        assert err < 1e-6, (Lam, err)
        assert errs[0] > 10 * errs[3]  # the study resolves something: it is not already flat
    # map-scale independence at the default resolution
    import transient.models.steady as st

    base = sliding_coefficients(1.0)
    orig = st.map_scale
    try:
        for scale in (0.7, 1.5):
            st.map_scale = lambda L, k=scale: k
            alt = sliding_coefficients(1.0, n=DEFAULT_N)
            assert (alt.beta, alt.drag, alt.lift) == pytest.approx((base.beta, base.drag, base.lift), rel=1e-6)
    finally:
        st.map_scale = orig


def test_steady_state_default_resolution_within_1e6():
    p = params_with_lambda_star(0.5)
    a, b = steady_state(p), steady_state(p, n=192)
    for k in ("u_c", "h_f", "omega"):
        assert getattr(a, k) == pytest.approx(getattr(b, k), rel=1e-6)


def test_sliding_rejects_bad_lambda():
    for bad in (-0.1, 101.0, math.nan):
        with pytest.raises(ValueError, match="Lambda"):
            sliding_coefficients(bad)


@pytest.mark.parametrize("scenario", ["centimetre_gel.toml", "pdms_film.toml"])
def test_the_thinnest_film_is_the_interpolants_minimum(scenario):
    # The reported h_min against the film's interpolant sampled densely (2e5 points) between the thinnest node's
    # neighbours, an independent read of the same curve: to 1e-12, the interpolant's own rounding. (Read off 401
    # samples, as before, h_min stood 2.7e-9 and 5.7e-9 above it.)
    import os

    from transient.models import contact
    from transient.models.steady import film_extent

    from ..helpers import SCENARIOS

    p = transient.load_scenario(os.path.join(SCENARIOS, scenario)).parameters
    s = steady_state(p)
    root, n = s.root, s.root.grid.n
    if root.formulation == "contact":
        Lam, H_f = contact.scales(p, root.law, root.length).compliance, root.z[n + 3]
    else:
        Lam, H_f = float(np.exp(root.z[n + 3])), 1.0
    opening = np.asarray(root.Op) @ root.z[: n + 1]
    X = root.grid.X
    i = 1 + int(np.argmin(H_f + X[1:-1] ** 2 + Lam * opening[1:-1]))
    x = np.linspace(X[i - 1], X[i + 1], 200_001)
    dense = np.min(H_f + x**2 + Lam * root.grid.interpolate_opening(opening, x))
    assert film_extent(root.z, root.grid, root.Op, Lam, H_f)[0] == pytest.approx(dense, rel=1e-12)


def test_an_interrupted_bracket_leaves_the_next_as_a_fresh_walk_gives_it(monkeypatch):
    """The sliding solves that bracket the steady compliance are kept per law for the process
    (`steady._sliding_table`): an interrupt in the middle of their walk must not leave a table that ends there. The
    next bracket walks again and returns, bit for bit, the compliance a fresh table gives."""
    from transient.models import steady as st

    st._sliding_table.cache_clear()
    lam, lift, drag = st._sliding_table("winkler").point(4)
    target = 0.9 * lam * lift**4 / drag**3  # bracketed near the fifth point: five sliding solves
    fresh = st._bracket_compliance(target, "winkler", (4, 3))
    assert fresh > st.laws.get("winkler").leading_order_start  # found by the walk, not the closed form
    st._sliding_table.cache_clear()
    real, calls = st.solve, []

    def interrupted(*args, **kwargs):
        calls.append(None)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(st, "solve", interrupted)
    with pytest.raises(KeyboardInterrupt):
        st._bracket_compliance(target, "winkler", (4, 3))
    monkeypatch.setattr(st, "solve", real)
    assert st._bracket_compliance(target, "winkler", (4, 3)) == fresh
