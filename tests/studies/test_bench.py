"""The quick benchmark through the CLI."""

import json
import math

from transient.cli import main


def test_bench_quick_json(tmp_path, capsys):
    """The benchmark runs and reports every method (structure and errors; no timing is asserted). One repeat: the
    spreads' structure is the same with one (min = median = max), and a second repeat cost CI ~100 s."""
    assert main(["bench", "--quick", "--json", "--repeats", "1", "-o", str(tmp_path)]) == 0
    d = json.loads(capsys.readouterr().out)
    assert {"scipy_best_over_default", "sundials_over_default", "diffrax_plain_over_default"} <= set(d["ratios"])
    for k, (lo, hi) in d["ratio_spread"].items():  # the median's ratio lies inside its spread
        assert lo <= d["ratios"][k] <= hi or not math.isfinite(d["ratios"][k]), k
    assert d["compile_s_second_process"] > 0
    table = json.load(open(tmp_path / "bench.json"))
    default = [r for r in table["rows"] if r["name"] == "default"]
    errs = [r["error"] for r in default]
    assert all(r["status"] == "t_end" for r in default)
    assert errs[-1] < errs[0] / 10 and errs[-1] < 1e-5  # rtol 1e-5 -> 1e-7
    # second-order finite volumes: the total error falls ~4x from n = 64 to 128 (a convergence study
    # against the spectral solution; 3x allowed for the pre-asymptotic far field)
    fv = {r["n"]: r["total_error"] for r in table["rows"] if r["name"].startswith("fv_plain") and r["rtol"] == 1e-6}
    assert fv[64] / fv[128] > 3.0, fv
    assert any(r["name"] == "tsit5" and r["status"] == "stiff" for r in table["rows"])
    # the peers' tolerances reach two decades further, so CVODE (its spin error ~100x rtol) reaches the 1e-6 target:
    # measured 9.9e-8 at rtol = 1e-9, the quick run's tightest
    cvode = [r["error"] for r in table["rows"] if r["name"] == "sundials_cvode" and r["rtol"] == 1e-9]
    assert cvode and cvode[0] < 1e-6
    assert all(r["wall_s_min"] <= r["wall_s"] <= r["wall_s_max"] for r in table["rows"] if "wall_s_min" in r)
    for f in ("work_precision.png", "grid.png", "bench.csv"):
        assert (tmp_path / f).stat().st_size > 0
