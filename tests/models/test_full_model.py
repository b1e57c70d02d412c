"""The transient DAE: relaxation to the direct steady state, force balances along the trajectory,
closed-form trends, the rigid-wall sink, the first-order transient spin law, convergence, restarts."""

import math
import os

import numpy as np
import pytest

import transient
from transient import closed_forms as cf
from transient import simulation
from transient.io import scenario, storage

from ..helpers import SCENARIOS, write_scenario

FAST_OUT = {"samples": 40}


def run(path, out):
    return simulation.run(scenario.load(path), out_path=str(out))


@pytest.mark.parametrize("ratio", [2.0, 0.5])
def test_relaxation_reaches_direct_steady_state(tmp_path, ratio):
    path = write_scenario(
        tmp_path / "s.toml", "moderate_compliance.toml", initial={"gap_over_steady": ratio}, output=FAST_OUT
    )
    r = run(path, tmp_path / "o.h5")
    assert r.status == "steady"
    direct = transient.steady_state(scenario.load(path).parameters)
    for k in ("u_c", "h_f", "omega"):
        # steady_tol = 1e-9 on the gap rate x gap time leaves ~1e-9 of the way to go; the discretisation
        # (n = 64, X_L = 30) is converged to ~1e-8 here (test_grid_convergence)
        assert getattr(r.steady, k) == pytest.approx(getattr(direct, k), rel=1e-6), k
    print(
        f"\nh_f(0) = {ratio} h*: relative difference from the direct steady state:",
        {k: f"{getattr(r.steady, 'rel_diff_' + k + '_direct'):.2e}" for k in ("u_c", "h_f", "omega")},
    )


def test_force_and_torque_balance_along_trajectory(tmp_path):
    path = write_scenario(tmp_path / "s.toml", "moderate_compliance.toml", output={"samples": 60})
    r = run(path, tmp_path / "o.h5")
    tr = storage.load(r.path)
    for k in ("residual_lift", "residual_drag", "residual_torque"):
        assert np.max(np.abs(getattr(tr, k))) < 1e-9, k
    # independent check of the lift at a mid-transient time: interpolate the stored pressure in the
    # grid's own coordinate xi (X = c tan(xi atan(X_L/c)), barycentric on the LGL nodes) onto a fine
    # uniform grid, trapezoid rule (step 1.5e-4 l), plus the far-field tails: the odd part ~2V/X^3
    # cancels between them and the even part ~c4/X^4 adds p_even(L) L/3 each (next term O(L^-2) smaller)
    i = len(tr.t) // 2
    sv = tr.groups["solver"]
    x, p = tr.grid_x, tr.pressure[i]
    l = tr.groups["reference"]["l_m"]
    XL, c = sv["domain_half_width"], sv["map_scale"]
    xf = np.linspace(x[0], x[-1], 400001)
    from transient.discretisation.grids import Truncated

    pf = Truncated(n=sv["grid_n"], X_L=XL, c=c).interpolate(p, xf / l)
    tail = (p[0] + p[-1]) * x[-1] / 3.0
    lift = np.trapezoid(pf, xf) + tail
    assert lift == pytest.approx(tr.load_lift[i], rel=1e-6)


def test_small_compliance_trend_through_the_transient(tmp_path):
    """Relaxed steady states approach the A, B, 21/128 closed forms like Lambda*^2."""
    from ..conftest import params_with_lambda_star

    lstars = [0.02, 0.06, 0.18]
    diffs = []
    for L in lstars:
        p = params_with_lambda_star(L)
        path = write_scenario(
            tmp_path / "s.toml",
            "moderate_compliance.toml",
            layer={"shear_modulus_Pa": p.layer.shear_modulus, "lame_lambda_Pa": p.layer.lame_lambda},
            solver={"model": "full"},  # auto takes the reduced model at Lambda* = 0.02
            output=FAST_OUT,
        )
        r = run(path, tmp_path / "o.h5")
        assert r.status == "steady"
        diffs.append([abs(getattr(r.steady, f"rel_diff_{k}")) for k in ("u_c", "h_f", "omega")])
    diffs = np.array(diffs)
    orders = [np.polyfit(np.log(lstars), np.log(diffs[:, k]), 1)[0] for k in range(3)]
    print("\nLambda*:", lstars, "\n|relaxed/closed - 1| (u_c, h_f, omega):\n", diffs, "\norders:", orders)
    for o in orders:
        assert 1.8 <= o <= 2.2


def test_rigid_wall_sinks_like_t_minus_2_and_ends_in_contact(tmp_path):
    h0 = 5e-6
    path = write_scenario(
        tmp_path / "s.toml",
        "moderate_compliance.toml",
        layer={"thickness_m": 0.0},
        initial={"gap_m": h0},
        stop={"contact_gap_over_reference": 1e-4},
        output={"samples": 100},
    )
    r = run(path, tmp_path / "o.h5")
    assert r.status == "contact" and "contact" in r.message
    p = scenario.load(path).parameters
    # squeeze film under a cylinder (derived independently of the code: p = -6 mu a h'/h^2, lift
    # = -3 sqrt(2) pi mu a^(3/2) h'/h^(3/2)): h^(-1/2) = h0^(-1/2) + W cos(alpha) t/(6 sqrt(2) pi mu a^(3/2))
    t, h = r.series["t"], r.series["h_f"]
    c = (
        p.weight
        * math.cos(p.incline.alpha)
        / (6 * math.sqrt(2) * math.pi * p.liquid.viscosity * p.cylinder.radius**1.5)
    )
    expected = (h0**-0.5 + c * t) ** -2
    assert h == pytest.approx(expected, rel=1e-7)
    late = t > 0.5 * t[-1]
    slope = np.polyfit(np.log(t[late]), np.log(h[late]), 1)[0]
    print(f"\nrigid wall: late-time slope d ln h_f/d ln t = {slope:.3f} (-2 asymptotically); final gap {h[-1]:.3e} m")
    assert -2.2 < slope < -1.8
    assert h[-1] < 1.01e-4 * h0
    assert np.all(r.series["omega"] == 0.0)


def _spin_law(kappa, mu, t, h, dh, u, du):
    """First-order torque-free spin for prescribed h_f(t), u_c(t) (docs/transient_rotation.md):
    Omega_1 = (kappa mu/4) d/dt(u_c/h_f^2)."""
    return kappa * mu / 4.0 * (du / h**2 - 2.0 * u * dh / h**3)


@pytest.mark.parametrize("case", ["closing_gap", "speed_ramp"])
def test_transient_spin_matches_first_order_law(tmp_path, case):
    h0, u0, T = 5e-6, 2.5e-4, 0.5  # l/u = 0.9 s; elastic time Lambda l/u < 0.02 s
    if case == "closing_gap":
        gap, speed = [h0, 0.8 * h0], [u0, u0]
    else:
        gap, speed = [h0, h0], [u0, 2.0 * u0]
    errors, lams = [], []
    for thickness in (7.5e-6, 1.875e-6):  # with G = lambda = 90 kPa: Lambda(0) = 0.0125 and 0.0031
        path = write_scenario(
            tmp_path / "s.toml",
            "moderate_compliance.toml",
            layer={"thickness_m": thickness},
            scene={"kind": "prescribed", "times_s": [0.0, T], "gap_m": gap, "speed_m_s": speed},
            solver={"model": "full"},  # the law is checked against the DAE (auto would take the reduced model)
            stop={"t_end_s": T},
            output={"samples": 60, "spacing": "linear"},
        )
        r = run(path, tmp_path / "o.h5")
        assert r.status == "t_end"
        p = scenario.load(path).parameters
        s = r.series
        dh = (gap[1] - gap[0]) / T
        du = (speed[1] - speed[0]) / T
        law = _spin_law(p.layer.kappa, p.liquid.viscosity, s["t"], s["h_f"], dh, s["u_c"], du)
        window = s["t"] > 0.5 * T
        # the prescribed kinematics are followed
        assert s["h_f"] == pytest.approx(np.interp(s["t"], [0, T], gap), rel=1e-9)
        assert s["u_c"] == pytest.approx(np.interp(s["t"], [0, T], speed), rel=1e-9)
        assert np.max(np.abs(s["torque"])) < 1e-9 * np.max(np.abs(s["drag"])) * p.cylinder.radius
        err = np.max(np.abs(s["omega"][window] - law[window])) / np.max(np.abs(law[window]))
        errors.append(err)
        lams.append(cf.compliance(p.liquid.viscosity, u0, p.cylinder.radius, h0, p.layer.kappa))
    order = math.log(errors[0] / errors[1]) / math.log(lams[0] / lams[1])
    print(f"\n{case}: Lambda(0) = {lams}, relative error of the spin law = {errors}, order {order:.2f}")
    assert errors[0] < 0.1
    assert 0.85 < order < 1.2  # the neglected terms are one order higher in the compliance


@pytest.mark.slow
@pytest.mark.parametrize("method", ["Rodas5", "Kvaerno5"])
def test_time_tolerance_convergence(tmp_path, method):
    """Against a run at rtol = 1e-11 (same grid): the error falls monotonically with the tolerance.
    Kvaerno5's error is close to proportional to it (measured order 0.71); Rodas5 is far more accurate
    than its tolerance at loose settings (8e-7 at rtol = 1e-4) and then falls more slowly (order ~0.3:
    the stage-order-1 error of the stiff components, as on the Prothero-Robinson problem), so for it
    the test asks for the monotone fall and convergence below 1e-7 at rtol = 1e-8."""
    base = dict(stop={"t_end_gap_times": 5.0, "steady_tol": 1e-30}, output={"samples": 20, "spacing": "linear"})

    def series(rtol):
        path = write_scenario(
            tmp_path / "s.toml",
            "moderate_compliance.toml",
            solver={"rtol": rtol, "atol": rtol * 1e-3, "method": method},
            **base,
        )
        return run(path, tmp_path / "o.h5").series

    ref = series(1e-11)
    rtols = [1e-4, 1e-5, 1e-6, 1e-7, 1e-8]
    errs = []
    for rt in rtols:
        s = series(rt)
        errs.append(max(np.max(np.abs(s[k][1:] / ref[k][1:] - 1)) for k in ("h_f", "u_c", "omega")))
    slope = np.polyfit(np.log(rtols), np.log(errs), 1)[0]
    print(
        "\nrtol:",
        rtols,
        "\nmax relative trajectory error (h_f, u_c, omega):",
        [f"{e:.2e}" for e in errs],
        f"\nobserved order in the tolerance: {slope:.2f}",
    )
    assert all(b < a for a, b in zip(errs, errs[1:]))
    if method == "Kvaerno5":
        assert slope > 0.6
    else:
        assert errs[-1] < 1e-7


@pytest.mark.slow
def test_grid_convergence(tmp_path):
    def final(n, XL=30.0):
        path = write_scenario(
            tmp_path / "s.toml",
            "moderate_compliance.toml",
            solver={"grid_n": n, "domain_half_width": XL},
            output=FAST_OUT,
        )
        r = run(path, tmp_path / "o.h5")
        return np.array([getattr(r.steady, k) for k in ("u_c", "h_f", "omega")])

    ref = final(128)
    ns = [24, 32, 48, 64]
    errs = [np.max(np.abs(final(n) / ref - 1)) for n in ns]
    rate = -np.polyfit(ns, np.log(errs), 1)[0]
    print(
        "\nn:",
        ns,
        "\nmax relative error of the relaxed (u_c, h_f, omega) against n = 128:",
        [f"{e:.1e}" for e in errs],
        f"\ngeometric rate {rate:.3f} per node",
    )
    assert errs[3] < 1e-7  # the default n = 64
    assert errs[0] > 10 * errs[3]
    # the truncation of the domain: tails quasi-static and undeformed beyond X_L, error ~ Lambda P/X_L^2 ~ X_L^-5
    d = {XL: np.max(np.abs(final(128, XL) / ref - 1)) for XL in (10.0, 15.0, 20.0)}  # the reference's grid, moved
    order = math.log(d[10.0] / d[20.0]) / math.log(2.0)
    print(
        "domain half-width X_L: error",
        {k: f"{v:.1e}" for k, v in d.items()},
        f"observed order {order:.2f} (the tails' estimate: at least ~5)",
    )
    assert order > 3.5


def test_start_from_rest_with_load_ramp(tmp_path):
    path = write_scenario(
        tmp_path / "s.toml",
        "moderate_compliance.toml",
        initial={"kind": "rest", "gap_over_steady": 1.5, "load_ramp_gap_times": 0.5},
        output=FAST_OUT,
    )
    r = run(path, tmp_path / "o.h5")
    assert r.status == "steady"
    s = r.series
    assert s["load_lift"][0] == 0.0 and s["u_c"][0] == 0.0
    for k in ("residual_lift", "residual_drag", "residual_torque"):
        assert np.max(np.abs(s[k][1:])) < 1e-9, k
    for k in ("u_c", "h_f", "omega"):
        assert abs(getattr(r.steady, f"rel_diff_{k}_direct")) < 1e-6


def test_restart_with_new_angle(tmp_path):
    first = run(write_scenario(tmp_path / "a.toml", "moderate_compliance.toml", output=FAST_OUT), tmp_path / "a.h5")
    assert first.status == "steady"
    path = write_scenario(
        tmp_path / "b.toml",
        "moderate_compliance.toml",
        incline={"angle_deg": 15.0},
        initial={"kind": "restart", "restart_file": str(tmp_path / "a.h5"), "load_ramp_gap_times": 1.0},
        output=FAST_OUT,
    )
    r = run(path, tmp_path / "b.h5")
    assert r.status == "steady"
    s = r.series
    assert s["h_f"][0] == pytest.approx(first.series["h_f"][-1], rel=1e-12)
    assert s["load_drag"][0] == pytest.approx(first.series["load_drag"][-1], rel=1e-12)
    for k in ("residual_lift", "residual_drag", "residual_torque"):
        assert np.max(np.abs(s[k])) < 1e-9, k
    direct = transient.steady_state(scenario.load(path).parameters)
    for k in ("u_c", "h_f", "omega"):
        assert getattr(r.steady, k) == pytest.approx(getattr(direct, k), rel=1e-6)


def test_held_cylinder_torque_matches_held_sliding_solution(tmp_path):
    path = write_scenario(tmp_path / "s.toml", "moderate_compliance.toml", scene={"kind": "held"}, output=FAST_OUT)
    r = run(path, tmp_path / "o.h5")
    assert r.status == "steady"
    assert np.all(np.abs(r.series["omega"]) < 1e-15)
    p = scenario.load(path).parameters
    mu, a = p.liquid.viscosity, p.cylinder.radius
    u, h = r.steady.u_c, r.steady.h_f
    held = transient.sliding_coefficients(cf.compliance(mu, u, a, h, p.layer.kappa), torque_free=False)
    assert r.series["torque"][-1] == pytest.approx(held.torque * cf.torque_scale(mu, u, a, h), rel=1e-6)
    assert r.series["lift"][-1] == pytest.approx(held.lift * cf.lift_scale(mu, u, a, h), rel=1e-6)


def test_applied_torque_is_carried(tmp_path):
    p = scenario.load(os.path.join(SCENARIOS, "moderate_compliance.toml")).parameters
    torque = 0.01 * p.weight * p.cylinder.radius * math.sin(p.incline.alpha)
    path = write_scenario(
        tmp_path / "s.toml", "moderate_compliance.toml", scene={"kind": "torque", "torque_N": torque}, output=FAST_OUT
    )
    r = run(path, tmp_path / "o.h5")
    assert r.status == "steady"
    # the fluid's torque balances the external one
    assert r.series["torque"] == pytest.approx(np.full_like(r.series["t"], -torque), rel=1e-9)
    assert np.all(r.series["load_torque"] == torque)
    assert r.steady.omega > 1.05 * transient.steady_state(p).omega  # a torque in the rolling sense spins it faster


def test_default_grid_grows_for_soft_layers(tmp_path):
    """n = 64 by default; n = 128 above closed-form Lambda* = 0.6, where n = 64's relaxed state is off by
    7e-8 (Lambda* = 0.7) to 2e-6 (Lambda* = 1) against the direct steady state (simulation.SOFT_LAMBDA_STAR)."""
    moderate = simulation.build(scenario.load(write_scenario(tmp_path / "m.toml", "moderate_compliance.toml")))
    assert moderate.grid.n == 64 and moderate.ref.Lambda < simulation.SOFT_LAMBDA_STAR
    # Lambda* ~ (2G + lambda)^(-1/5): moduli / 20 give Lambda* = 0.495 x 20^0.2 = 0.89
    soft = simulation.build(
        scenario.load(
            write_scenario(
                tmp_path / "s.toml",
                "moderate_compliance.toml",
                layer={"shear_modulus_Pa": 4.5e3, "lame_lambda_Pa": 4.5e3},
            )
        )
    )
    assert soft.ref.Lambda > simulation.SOFT_LAMBDA_STAR and soft.grid.n == 128
    explicit = simulation.build(
        scenario.load(
            write_scenario(
                tmp_path / "e.toml",
                "moderate_compliance.toml",
                layer={"shear_modulus_Pa": 4.5e3, "lame_lambda_Pa": 4.5e3},
                solver={"grid_n": 48},
            )
        )
    )
    assert explicit.grid.n == 48


def test_prescribed_scene_is_steady_only_once_the_film_has_relaxed(tmp_path):
    """Prescribed constant gap and speed from the rigid-wall pressure: the gap's rate is zero from the start, so a
    steady test on it alone stops at once with the film unrelaxed (the lift then ~10 % off). The run must go on
    until the lift, drag and spin it leaves free have settled, and end on the steady sliding solution at that
    compliance (the independent whole-line Newton solve, `sliding_coefficients`, torque-free)."""
    h, u = 2.5e-6, 5e-4
    path = write_scenario(
        tmp_path / "s.toml",
        "moderate_compliance.toml",
        scene={"kind": "prescribed", "times_s": [0.0, 1.0], "gap_m": [h, h], "speed_m_s": [u, u]},
        stop={"t_end_s": 200.0},
        output={"samples": 60},
    )
    r = run(path, tmp_path / "o.h5")
    p = scenario.load(path).parameters
    mu, a = p.liquid.viscosity, p.cylinder.radius
    Lam = cf.compliance(mu, u, a, h, p.layer.kappa)
    elastic = Lam * cf.contact_length(a, h) / u  # the film's relaxation time [s]
    assert r.status == "steady", r.message
    assert r.series["t"][-1] > 10 * elastic  # not at the first check (20 elastic times after the start)
    s = transient.sliding_coefficients(Lam)
    # tolerance: the film relaxes as exp(-t/elastic) to the steady tolerance 1e-9 per gap time; the two solvers'
    # grid errors are ~1e-9 (n = 64 here, n = 96 there)
    assert r.series["lift"][-1] == pytest.approx(s.lift * cf.lift_scale(mu, u, a, h), rel=1e-6)
    assert r.series["omega"][-1] == pytest.approx(s.beta * u / a, rel=1e-5)
    assert abs(r.series["lift"][0] / r.series["lift"][-1] - 1) > 0.05  # the start was far from relaxed


def _relaxation(tmp_path, name, solver=None, output=None):
    path = write_scenario(
        tmp_path / f"{name}.toml",
        "moderate_compliance.toml",
        solver=solver or {},
        output=output or {},
        stop={"steady_tol": 1e-30, "t_end_gap_times": 40.0},
    )
    return run(path, tmp_path / f"{name}.h5")
