"""The stability map ('Where methods fail'): the quick map through the CLI, and the contact rule."""

import json
import math

import numpy as np
import pytest

from transient.cli import main
from transient.studies import cases, stability


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    """The quick map (Lambda* 0.01, 3, 10; n = 32; rtol 1e-6; default and Tsit5; rigid control), via the CLI."""
    out = tmp_path_factory.mktemp("stability")
    assert main(["stability", "--quick", "--json", "-o", str(out)]) == 0
    for f in ("stability.json", "stability.csv", "stability.png"):
        assert (out / f).stat().st_size > 0
    return json.load(open(out / "stability.json"))


def _row(table, method, L, n=32, rtol=1e-6, where="rows"):
    (r,) = [
        r for r in table[where] if r["method"] == method and r["Lambda_star"] == L and r["n"] == n and r["rtol"] == rtol
    ]
    return r


def test_explicit_method_on_stiff_case_is_stiff(quick):
    r = _row(quick, "tsit5", 0.01)
    assert r["status"] == "stiff" and r["class"] == "stiff" and r["kind"] == "numerics"
    assert "use an implicit method" in r["message"]
    assert r["steps"] >= stability.MAX_STEPS
    assert r["t_final_gap_times"] < 1e-3  # it got nowhere: the stability limit, not the accuracy, sets its step


def test_default_succeeds_at_small_compliance(quick):
    r = _row(quick, "default", 0.01)
    assert r["status"] == "t_end" and r["numerics"] == "success" and r["physics"] == "none"
    assert abs(r["rel_err_direct"]) < 1e-6  # the relaxed gap is the direct Newton steady state
    # the standard family (a = 5 mm, h_e = 30 um) at Lambda* = 0.01 has h_e/l ~ 9: Winkler is not valid there
    assert "thickness_over_contact_length" in r["violated"]


def test_large_compliance_fails_in_the_physics_not_the_numerics(quick):
    # Expectation of the issue: no steady state above Lambda* ~ 1.1 (transient.steady raises NoSteadyState), so the
    # gap should close. Measured instead: the DAE settles, grid-converged (h_f = -18.1, -18.34, -18.39 h* at n = 32,
    # 64, 128), with the cylinder below the undeformed layer surface (h_f < 0) and a film of ~1.1 h*; NoSteadyState
    # marks the end of the gap-scaled solver's h_f > 0, Lambda <= 100 family, not the absence of a steady state; the
    # solver in the dry contact's scales does not resolve this one by n = 324 either (its grids differ by 4e-4). What
    # fails is the Winkler model: the indentation is ~90 layer thicknesses (|delta|/h_e limit 0.1).
    r = _row(quick, "default", 10.0)
    assert r["numerics"] == "success" and r["kind"] == "physics"
    assert r["physics"] == "indented" and r["h_f_over_hstar"] < -10 and r["min_gap_over_hstar"] > 0.5
    assert "deformation_over_thickness" in r["violated"]
    case = [c for c in quick["cases"] if c["Lambda_star"] == 10.0][0]
    reason = case["steady_solver"]["reason"]
    assert (
        not case["steady_solver"]["exists"] and "in gap scales: no buoyancy steady state with Lambda <= 100" in reason
    )
    assert "in contact scales:" in reason


def test_spurious_contact_is_numerics(quick):
    # n = 32 closes the film at Lambda* = 3 (at every rtol from 1e-4 to 1e-8 and with Kvaerno3 too: a grid artefact);
    # n = 64 settles with a film of 0.98 h*. The contact rule refines n and rtol together, so it catches this.
    r = _row(quick, "default", 3.0)
    assert r["status"] == "contact" and r["class"] == "non_physical" and r["kind"] == "numerics"
    assert r["confirmed_by"] == ["default", 3.0, 64, 1e-8] and "not reproduced" in r["reason"]
    c = _row(quick, "default", 3.0, n=64, rtol=1e-8, where="confirmations")
    assert c["status"] == "t_end" and c["min_gap_over_hstar"] > 0.5


def test_rigid_wall_contact_is_physics(quick):
    # Control: on a rigid wall h_f^(-1/2) grows linearly, h_f/h_0 = (1 + t/gap time)^-2, so the film reaches
    # 0.01 h_0 at t = 9 gap times exactly: a contact the rule must call physical, for an explicit method too.
    for method in ("default", "tsit5"):
        r = _row(quick, method, 0.0, n=0, where="controls")
        assert r["status"] == "contact" and r["class"] == "contact" and r["kind"] == "physics", r["reason"]
        assert r["t_contact_gap_times"] == pytest.approx(9.0, rel=5e-3)


def test_counts(quick):
    assert quick["counts"]["tsit5"] == {"stiff": 3}
    assert quick["counts"]["default"] == {"success": 2, "non_physical": 1}


def _rec(min_gaps, t=5.0, status="contact", n=32, rtol=1e-6):
    g = np.asarray(min_gaps, float)
    return {
        "status": status,
        "n": n,
        "rtol": rtol,
        "min_gap_over_hstar": float(g[-1]),
        "h_f_over_hstar": 0.5,
        "t_contact_gap_times": t,
        "_series": {"t": np.arange(len(g), dtype=float), "min_gap": g},
    }


def test_contact_rule():
    smooth = [0.5, 0.1, 0.005]
    assert stability.contact_rule(_rec(smooth), _rec(smooth, t=5.2, n=64, rtol=1e-8))[:2] == ("success", "contact")
    # jumped negative within a step
    num, _, why = stability.contact_rule(_rec([0.5, 0.1, -0.2]), _rec(smooth, n=64))
    assert num == "non_physical" and "jumped" in why
    # not a steady approach
    assert stability.contact_rule(_rec([0.1, 0.5, 0.005]), _rec(smooth, n=64))[0] == "non_physical"
    # the refined run stays open, or closes at another time
    assert stability.contact_rule(_rec(smooth), _rec([1.0, 0.98, 0.98], status="t_end", n=64))[0] == "non_physical"
    assert stability.contact_rule(_rec(smooth, t=5.0), _rec(smooth, t=7.0, n=64))[0] == "non_physical"
    assert stability._crossing(np.array([1.0, 2.0]), np.array([0.1, 0.001]), 0.01) == pytest.approx(1.5)
    # a save time inside the stopping step already lies below the threshold: interpolate before it
    assert stability._crossing(
        np.array([0.0, 1.0, 2.0, 9.0]), np.array([1.0, 0.1, 0.001, 1e-4]), 0.01
    ) == pytest.approx(1.5)


def test_case_setup_is_the_standard_case():
    """At 10 degrees the map's case is cases.standard_setup; a lowered angle changes only SI values (the problem
    in reference units depends on Lambda* alone), which is what lets Lambda* = 10 keep h* = 0.01 a."""
    a, b = cases.case_setup(16, 0.5), cases.standard_setup(16, 0.5)
    np.testing.assert_array_equal(a.y0, b.y0)
    c = cases.case_setup(16, 0.5, angle=3.0)
    np.testing.assert_allclose(c.y0[:-2], a.y0[:-2], rtol=1e-9, atol=1e-12)  # pressure and gap (not x, theta)
    assert c.ref.h < 0.2 * a.ref.h
    assert cases.case_angle(10.0) < 10.0 and cases.case_angle(1.0) == 10.0
    assert math.isclose(cases.case_setup(16, 10.0).ref.h / 5e-3, cases.MAX_GAP_OVER_RADIUS, rel_tol=1e-9)


def test_bad_input(tmp_path):
    with pytest.raises(ValueError, match="quick"):
        stability.stability_map(quick="yes", outdir=str(tmp_path))
    with pytest.raises(ValueError, match="rtols"):
        stability.stability_map(outdir=str(tmp_path), rtols=[1e-6, 5])
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["stability", "--quick", "-o", str(f)]) == 2
