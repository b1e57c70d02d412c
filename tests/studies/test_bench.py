"""The quick benchmark through the CLI."""

import json
import math

from transient.cli import main


def test_bench_quick_json(tmp_path, capsys):
    """The quick benchmark runs and reports the lead (structure and errors; no timing is asserted). One repeat: the
    spreads' structure is the same with one (min = median = max), and a second would double the test's cost. The finite
    volumes' second order and the explicit methods' stiffness, once checked here, are the full run's: they are
    tested in tests/discretisation/test_films.py and tests/test_cli.py."""
    assert main(["bench", "--quick", "--json", "--repeats", "1", "-o", str(tmp_path)]) == 0
    d = json.loads(capsys.readouterr().out)
    assert {"scipy_best_over_default", "sundials_over_default"} <= set(d["ratios"])
    for k, (lo, hi) in d["ratio_spread"].items():  # the median's ratio lies inside its spread
        assert lo <= d["ratios"][k] <= hi or not math.isfinite(d["ratios"][k]), k
    assert d["compile_s_second_process"] > 0
    table = json.load(open(tmp_path / "bench.json"))
    default = [r for r in table["rows"] if r["name"] == "default"]
    errs = [r["error"] for r in default]
    assert all(r["status"] == "t_end" for r in default)
    assert [r["rtol"] for r in default][-1] == 1e-11  # as the peers, two decades beyond 1e-9
    assert errs[-1] < errs[0] / 100 and errs[-1] < 1e-6  # rtol 1e-4 -> 1e-11
    # the lead at each target error: the default's own time, and the ratio at 1e-6 the headline one
    lead = table["lead_by_target_error"]
    assert set(lead) == {"0.0001", "1e-05", "1e-06", "1e-07", "1e-08", "1e-09"}
    assert lead["1e-06"]["default_s"] > 0 and math.isfinite(lead["1e-06"]["default_s"])
    assert lead["1e-06"]["sundials_over_default"] == d["ratios"]["sundials_over_default"]
    # the peers' tolerances reach two decades further, so CVODE (its spin error ~100x rtol) reaches the 1e-6 target:
    # measured 1.4e-6 at rtol = 1e-8 and 1.7e-7 at 1e-9
    cvode = [r["error"] for r in table["rows"] if r["name"] == "sundials_cvode" and r["rtol"] == 1e-9]
    assert cvode and cvode[0] < 1e-6
    assert all(r["wall_s_min"] <= r["wall_s"] <= r["wall_s_max"] for r in table["rows"] if "wall_s_min" in r)
    for name in ("scipy_bdf", "scipy_radau"):  # run down to its first failure at most, none tighter after it
        statuses = [r["status"] for r in table["rows"] if r["name"] == name]
        assert all(st == "t_end" for st in statuses[:-1]), (name, statuses)
        assert len(statuses) + sum(k.startswith(name + " ") for k in table["skipped"]) == 8
    for f in ("work_precision.png", "bench.csv"):
        assert (tmp_path / f).stat().st_size > 0
    assert not (tmp_path / "grid.png").exists()  # one grid: the grid study is the full run's
