"""Fitting a coating (`transient.fit`): synthetic data from the simulator with known noise, recovered with
intervals that cover the truth as often as they say; the Winkler layer's thickness-modulus degeneracy named; bad
data refused by row and column; the command's report, record and figure."""

import dataclasses
import json
import math

import numpy as np
import pytest
import scipy.stats

import transient
from transient.cli import main
from transient.errors import FitError
from transient.fitting import Data, Free, read_data
from transient.fitting.fit import GOODNESS
from transient.fitting.parameters import NUMERIC_KEYS
from transient.io.scenario import load
from transient.models.steady import steady_state

from ..helpers import SCENARIOS, write_scenario

ANGLES = (4.0, 10.0, 16.0)
COLUMNS = ("u_c_m_s", "omega_rad_s")
NOISE = 0.01


@pytest.fixture(scope="module")
def winkler():
    """The default scenario (a Winkler layer) and its noiseless u_c and Omega at three angles."""
    sc = load(f"{SCENARIOS}/moderate_compliance.toml")
    states = [steady_state(sc.replace({"incline.angle_deg": a}).parameters) for a in ANGLES]
    return sc, np.array([[s.u_c, s.omega] for s in states])


def _data(exact, values):
    return Data("synthetic", ("incline.angle_deg",), np.array(ANGLES)[:, None], COLUMNS, values, NOISE * exact)


def _binomial_region(n: int, p: float, level: float = 0.01) -> tuple[int, int]:
    """The counts k with P(X < k) > level/2 and P(X > k) > level/2 for X ~ Binomial(n, p): where an estimator whose
    intervals cover with probability p lands but for a chance of `level`."""
    pmf = [math.comb(n, k) * p**k * (1 - p) ** (n - k) for k in range(n + 1)]
    cdf = np.cumsum(pmf)
    lo = next(k for k in range(n + 1) if cdf[k] > level / 2)
    hi = next(k for k in range(n + 1) if 1 - (cdf[k - 1] if k else 0) <= level / 2 or k == n)
    return lo, hi


def test_fitted_intervals_cover_the_truth_as_often_as_they_say(winkler):
    """30 seeded trials of 1 % Gaussian noise on u_c and Omega at three angles; the shear modulus fitted (from a start
    twice too stiff) with its sigma-weighted 95 % interval. The standardised errors z = (log G_fit - log G)/sd must
    fall inside 1.96 as often as a 95 % interval and inside 1 as often as a 68.3 % one, each count inside its
    binomial acceptance region at level 1 % (the two levels together catch intervals too wide as well as too
    narrow). The truth is the scenario's own modulus; the data the simulator's own steady states."""
    sc, exact = winkler
    G = sc.parameters.layer.shear_modulus
    start = sc.replace({"layer.shear_modulus_Pa": 2 * G, "layer.poisson_ratio": sc.parameters.layer.poisson_ratio})
    rng = np.random.default_rng(20261222)
    z, p = [], []
    trials = 30
    for _ in range(trials):
        values = exact * (1 + NOISE * rng.standard_normal(exact.shape))
        r = transient.fit(_data(exact, values), start, [Free("layer.shear_modulus_Pa")])
        p.append(r.p_value)
        sd = r.std_error["layer.shear_modulus_Pa"] / r.estimate["layer.shear_modulus_Pa"]  # of log G
        z.append((math.log(r.estimate["layer.shear_modulus_Pa"]) - math.log(G)) / sd)
        lo, hi = r.interval["layer.shear_modulus_Pa"]
        assert (lo < G < hi) == (abs(z[-1]) < 1.959963984540054)
    z = np.abs(np.array(z))
    for level, q in ((0.95, 1.959963984540054), (0.682689492137086, 1.0)):
        lo, hi = _binomial_region(trials, level)
        assert lo <= int(np.sum(z < q)) <= hi, (level, np.sum(z < q), (lo, hi))
    # the goodness of fit: with the model right and the sigmas the noise's, each sum of squares is chi-square with
    # N - k = 5 degrees of freedom (to the model's linearisation over 1 % noise), so its tail probabilities are
    # uniform on (0, 1): Kolmogorov-Smirnov at level 1 %
    assert scipy.stats.kstest(p, "uniform").pvalue > 0.01, sorted(p)


def test_residuals_the_sigmas_cannot_explain_are_warned_of(winkler):
    """The viscosity fitted with the modulus held at twice the truth, to noiseless data with 1 % sigmas: no
    viscosity explains both u_c and Omega at three angles, the sum of squares lies far in its chi-square tail, and
    the fit says so beside its estimate; fitted together with the modulus, the same data leave no warning (a
    sum of squares of 0, far in the lower tail, would be warned of as sigmas too large: the data here carry the
    noise the sigmas state)."""
    sc, exact = winkler
    held = sc.replace({"layer.shear_modulus_Pa": 2 * sc.parameters.layer.shear_modulus})
    values = exact * (1 + NOISE * np.random.default_rng(7).standard_normal(exact.shape))
    r = transient.fit(_data(exact, values), held, [Free("liquid.viscosity_Pa_s")])
    assert r.p_value < 1e-12 and math.isfinite(r.estimate["liquid.viscosity_Pa_s"])
    assert any("larger than the sigmas allow" in w for w in r.warnings), r.warnings
    r = transient.fit(_data(exact, values), held, [Free("liquid.viscosity_Pa_s"), Free("layer.shear_modulus_Pa")])
    assert GOODNESS < r.p_value < 1 - GOODNESS
    assert not any("sigmas" in w for w in r.warnings), r.warnings


def test_the_winkler_thickness_modulus_degeneracy_is_named(winkler):
    """Under the Winkler law the layer enters only through kappa = h_e (1 - 2 nu)/(2 G (1 - nu)): fitting the
    thickness and the shear modulus together, the fit reports the direction G x t, h_e x t as undetermined (its
    singular value at round-off), gives those two no error bars, and says h_e/G is what the data determine, while
    the viscosity, free beside them, keeps its interval."""
    sc, exact = winkler
    free = [Free("layer.shear_modulus_Pa"), Free("layer.thickness_m"), Free("liquid.viscosity_Pa_s")]
    r = transient.fit(_data(exact, exact.copy()), sc, free)
    assert len(r.undetermined) == 1
    u = r.undetermined[0]
    assert u["relative_singular_value"] < 1e-12
    d = u["direction"]
    assert (
        set(d) == {"layer.shear_modulus_Pa", "layer.thickness_m"}
        and abs(d["layer.thickness_m"] / d["layer.shear_modulus_Pa"] - 1) < 1e-6
    )
    assert "determine layer.shear_modulus_Pa^1 * layer.thickness_m^-1" in u["in_words"]
    assert math.isnan(r.std_error["layer.thickness_m"]) and math.isnan(r.std_error["layer.shear_modulus_Pa"])
    assert math.isfinite(r.std_error["liquid.viscosity_Pa_s"])
    kappa = r.estimate["layer.thickness_m"] / r.estimate["layer.shear_modulus_Pa"]
    truth = sc.parameters.layer.thickness / sc.parameters.layer.shear_modulus
    assert abs(kappa / truth - 1) < 1e-6  # noiseless data: the determined combination is the truth's


def test_a_row_the_direct_solve_misses_is_relaxed_and_fitted_as_the_others(winkler, monkeypatch):
    """The direct solve made to fail at 10 degrees (a stand-in that raises): that row's first state comes from its
    relaxation and Newton from the relaxed film (`relaxation.newton_from`), in the dry contact's scales, the others'
    from the gap-scaled direct solve. On noiseless data from a start twice too viscous the fit still recovers the
    viscosity, and the same estimate as with every direct solve: the two roots of the 10 degree row are two
    formulations of one discrete state (they agree to ~1e-9, CHANGELOG.md), asked 1e-7 of the estimates."""
    import transient.models.steady as steady
    from transient.errors import NonConvergence, NotSolved

    sc, exact = winkler
    start = sc.replace({"liquid.viscosity_Pa_s": 2 * sc.parameters.liquid.viscosity})
    free = [Free("liquid.viscosity_Pa_s")]
    direct = transient.fit(_data(exact, exact.copy()), start, free)
    real = steady.steady_state

    def misses_ten_degrees(p, n=None):
        if p.incline.angle_deg == 10.0:
            raise NotSolved([("gap scales", NonConvergence("a stand-in", 3, 0.5))])
        return real(p) if n is None else real(p, n)

    monkeypatch.setattr(steady, "steady_state", misses_ten_degrees)
    relaxed = transient.fit(_data(exact, exact.copy()), start, free)
    (note,) = [w for w in relaxed.warnings if "found by relaxation" in w]
    assert note.startswith("row 2 of synthetic: no steady state at liquid.viscosity_Pa_s = ")
    mu = sc.parameters.liquid.viscosity
    assert relaxed.estimate["liquid.viscosity_Pa_s"] == pytest.approx(mu, rel=1e-7)
    assert relaxed.estimate["liquid.viscosity_Pa_s"] == pytest.approx(
        direct.estimate["liquid.viscosity_Pa_s"], rel=1e-7
    )


def test_as_many_keys_as_measurements_without_sigmas_leave_no_error_bars_and_say_so(winkler):
    """One speed, one free key, no sigmas: the fit matches it (N = k), and with no residual left to size the
    errors the key has no standard error and its interval no ends (NaN: an interval through an undefined width was
    once printed [inf, inf]), and the report says why. The same speed with its sign reversed is named."""
    sc, exact = winkler
    data = Data("one", ("incline.angle_deg",), np.array([[10.0]]), ("u_c_m_s",), exact[1:2, :1], None)
    r = transient.fit(
        data, sc.replace({"liquid.viscosity_Pa_s": 2 * sc.parameters.liquid.viscosity}), [Free("liquid.viscosity_Pa_s")]
    )
    assert r.dof == 0 and r.estimate["liquid.viscosity_Pa_s"] == pytest.approx(sc.parameters.liquid.viscosity, rel=1e-7)
    assert math.isnan(r.std_error["liquid.viscosity_Pa_s"])
    assert all(math.isnan(end) for end in r.interval["liquid.viscosity_Pa_s"])
    assert any("no residual is left to size the errors" in w for w in r.warnings), r.warnings
    assert not any("opposite sign" in w for w in r.warnings)
    # the speed measured up the slope (the sign convention's commonest slip): no viscosity reverses the model's
    # speed, and the fit names the row
    flipped = dataclasses.replace(data, values=-data.values)
    r = transient.fit(flipped, sc, [Free("liquid.viscosity_Pa_s")])
    assert any("opposite sign to the fitted model's (row 1 u_c_m_s)" in w for w in r.warnings), r.warnings


@pytest.mark.parametrize(
    "text, message",
    [
        ("incline.angle_deg,u_c_m_s\n4,nan\n", "row 1, column 'u_c_m_s': 'nan' is not a finite number"),
        ("incline.angle_deg,u_c_m_s,sigma_u_c_m_s\n4,1e-4,0\n", "row 1, column 'sigma_u_c_m_s': 0 is invalid"),
        ("incline.angle_deg,u_c_m_s\n4,1e-4\n5,x\n", "row 2, column 'u_c_m_s': 'x' is not a finite number"),
        ("incline.angle_deg\n4\n", "no measured column"),
        ("incline.colour,u_c_m_s\n4,1e-4\n", "column 'incline.colour' is neither"),
        ("incline.angle_deg,u_c_m_s\n4,1e-4,3\n", "row 1 has 3 cells, the header 2"),
        ("incline.angle_deg,u_c_m_s,omega_rad_s\n4,,\n", "row 1 measures nothing"),
        ("u_c_m_s,sigma_omega_rad_s\n1e-4,1\n", "column 'sigma_omega_rad_s' has no measured column"),
    ],
)
def test_bad_data_is_refused_naming_row_and_column(tmp_path, text, message):
    path = tmp_path / "d.csv"
    path.write_text(text)
    with pytest.raises(FitError, match=message.replace("(", r"\(").replace(")", r"\)")):
        read_data(str(path), NUMERIC_KEYS)


def test_the_fit_command_reports_writes_its_record_and_figure(tmp_path, capsys):
    """`transient synthesize` then `transient fit` on it: exit 0, the estimate inside its interval, the record
    (estimates, covariance, data, the scenario text) and the figure written; a key that is not numeric is exit 2."""
    csv = tmp_path / "d.csv"
    scenario = f"{SCENARIOS}/moderate_compliance.toml"
    assert main(["synthesize", scenario, "--vary", "incline.angle_deg=5,12", "--seed", "3", "-o", str(csv)]) == 0
    out, fig = tmp_path / "fit.json", tmp_path / "fit.png"
    args = ["fit", str(csv), "--scenario", scenario, "--free", "liquid.viscosity_Pa_s", "-o", str(out)]
    assert main([*args, "--figure", str(fig)]) == 0
    text = capsys.readouterr().out
    assert "liquid.viscosity_Pa_s  = " in text or "liquid.viscosity_Pa_s = " in text
    record = json.loads(out.read_text())
    lo, hi = record["interval_95"]["liquid.viscosity_Pa_s"]
    mid = record["estimate"]["liquid.viscosity_Pa_s"]
    assert lo < mid < hi
    assert record["covariance"]["keys"] == ["liquid.viscosity_Pa_s"] and "[cylinder]" in record["scenario"]
    assert fig.stat().st_size > 10_000
    # in its own units (--linear) the interval is symmetric about the estimate; in log it is not
    assert main([*args, "--linear", "liquid.viscosity_Pa_s", "--json"]) == 0
    linear = json.loads(capsys.readouterr().out)
    (lo_l, hi_l), mid = linear["interval_95"]["liquid.viscosity_Pa_s"], linear["estimate"]["liquid.viscosity_Pa_s"]
    assert abs((hi_l - mid) - (mid - lo_l)) < 1e-9 * mid and abs((hi - mid) - (mid - lo)) > 1e-6 * mid
    assert main(["fit", str(csv), "--scenario", scenario, "--free", "layer.model"]) == 2
    assert "is not a numeric scenario key" in capsys.readouterr().err


@pytest.mark.parametrize(
    "args, message",
    [
        (["missing.csv", "--free", "liquid.viscosity_Pa_s"], "cannot read the data"),
        (["DATA", "--free", "liquid.viscosity_Pa_s=1:x"], "bounds must read LO:HI"),
        (["DATA", "--free", "liquid.viscosity_Pa_s=2:3"], "viscosity_Pa_s = 1 (the scenario's) must lie inside"),
        (["DATA", "--free", "liquid.viscosity_Pa_s=5:0.1"], "finite with LO < HI (LO = 5, HI = 0.1)"),
        (["DATA", "--free", "liquid.viscosity_Pa_s=0.1:inf"], "finite with LO < HI (LO = 0.1, HI = inf)"),
        (["DATA", "--free", "incline.angle_deg"], "are both free and set by the data's columns"),
        (["DATA", "--free", "liquid.viscosity_Pa_s", "liquid.viscosity_Pa_s"], "named twice"),
        (["DATA", "--free", "liquid.viscosity_Pa_s", "--starts", "0"], "starts = 0 is invalid"),
        (["ZERO", "--free", "liquid.viscosity_Pa_s"], "a measurement of 0 cannot be weighted"),
        (["DATA", "--free", "liquid.viscosity_Pa_s", "-o", "DATA"], "a file other than the command's inputs"),
        (["DATA", "--free", "liquid.viscosity_Pa_s", "--figure", "/nonexistent/f.png"], "in an existing folder"),
        (["DATA", "--free", "liquid.viscosity_Pa_s", "-o", "/tmp"], "a file name, not a folder"),
    ],
)
def test_the_fit_command_refuses_bad_input_naming_it(tmp_path, capsys, args, message):
    """Exit 2 with the reason, before anything is solved."""
    data, zero = tmp_path / "d.csv", tmp_path / "z.csv"
    data.write_text("incline.angle_deg,u_c_m_s\n5,5e-4\n10,1e-3\n")
    zero.write_text("incline.angle_deg,u_c_m_s\n5,0\n")
    text = data.read_text()
    args = [str(data) if a == "DATA" else str(zero) if a == "ZERO" else a for a in args]
    assert main(["fit", *args, "--scenario", f"{SCENARIOS}/moderate_compliance.toml"]) == 2
    assert message in capsys.readouterr().err
    assert data.read_text() == text  # the data are never written over


@pytest.mark.parametrize(
    "args, message",
    [
        (["--vary", "incline.angle_deg=5,x"], "--vary"),
        (["--vary", "incline.angle_deg"], "--vary"),
        (["--vary", "incline.angle_deg=5", "--noise", "2"], "--noise"),
        (["--vary", "incline.angle_deg=5", "-o", "SCENARIO"], "a file other than the command's inputs"),
    ],
)
def test_the_synthesize_command_refuses_bad_input_naming_it(tmp_path, capsys, args, message):
    """Exit 2 before anything is solved; nothing written, the scenario untouched."""
    out, scenario = tmp_path / "d.csv", write_scenario(tmp_path / "s.toml", "moderate_compliance.toml")
    text = open(scenario).read()
    args = [scenario if a == "SCENARIO" else a for a in args]
    if "-o" not in args:
        args += ["-o", str(out)]
    assert main(["synthesize", scenario, *args]) == 2
    assert message in capsys.readouterr().err and not out.exists() and open(scenario).read() == text


def test_a_spreadsheets_byte_order_mark_is_not_part_of_the_first_column(tmp_path):
    path = tmp_path / "d.csv"
    path.write_bytes(b"\xef\xbb\xbfincline.angle_deg,u_c_m_s,omega_rad_s\n5,5e-4,\n10,,2e-3\n")
    d = read_data(str(path), NUMERIC_KEYS)
    assert d.keys == ("incline.angle_deg",) and d.columns == ("u_c_m_s", "omega_rad_s")
    assert d.measured.tolist() == [[True, False], [False, True]] and d.sigma is None
