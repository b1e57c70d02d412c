"""solver.grid_n = "auto": the a priori size, the spatial error estimate against the true error on a closing-gap
transient, and the one refinement when the estimate exceeds solver.accuracy."""

import h5py
import numpy as np
import pytest

import transient
from tests.conftest import winkler_layer_with_lambda_star
from tests.helpers import write_scenario
from transient.simulation.plans import plan


def _closing(tmp_path, n, lam=0.3):
    """Torque-free start at 0.5 h* (the gap first closes, then opens to h*), Lambda* = lam, ten gap times."""
    layer = winkler_layer_with_lambda_star(lam)
    return write_scenario(
        tmp_path / f"closing_{n}.toml",
        extends="small_compliance.toml",
        layer=layer,
        solver={"model": "full", "grid_n": n},
        initial={"gap_over_steady": 0.5},
        stop={"t_end_gap_times": 10.0},
        output={"samples": 60, "path": str(tmp_path / f"closing_{n}.h5")},
    )


def test_auto_grid_counts_the_closing_gap(tmp_path):
    """Lambda* = 0.3 alone asks for n = 64; the start at 0.5 h* raises the local compliance to 0.3/0.5^2 = 1.2, so
    auto takes n = 128 (where n = 64 carries a spin error of 1.5e-3 mid-transient, next test)."""
    pl = plan(transient.load_scenario(_closing(tmp_path, "auto")))
    assert pl.grid.n == 128
    assert "local compliance reaching 1.2" in pl.grid_reason
    relaxing = write_scenario(tmp_path / "r.toml", extends="moderate_compliance.toml")
    assert plan(transient.load_scenario(relaxing)).grid.n == 64


@pytest.mark.slow
def test_spatial_error_estimate_tracks_the_largest_error_on_a_closing_gap(tmp_path):
    """Against n = 128 (itself within ~1e-7 of finer grids): the estimate's largest value over the run is within a
    factor 4 of the largest spin error (measured ratios 0.64, 0.51, 1.5, 3.8 at n = 24, 32, 48, 64) and above the
    largest u_c and h_f errors (each relative to the quantity's largest value). Point by point it does not track:
    their ratio spans 3e-2 to 3e2 along the run (docs/model.md section 6)."""
    ref = transient.run(_closing(tmp_path, 128)).series
    for n in (32, 48):
        s = transient.run(_closing(tmp_path, n)).series
        np.testing.assert_allclose(s["t"], ref["t"], rtol=1e-14)
        err = {k: np.max(np.abs(s[k] - ref[k])) / np.max(np.abs(ref[k])) for k in ("u_c", "h_f", "omega")}
        estimate = np.max(s["spatial_error"])
        assert 0.25 <= estimate / err["omega"] <= 4.0, (n, estimate, err)
        assert estimate > max(err["u_c"], err["h_f"]), (n, estimate, err)


def test_auto_grid_refines_once_when_the_estimate_exceeds_the_accuracy(tmp_path):
    """The default scenario's estimate over its first two gap times at n = 64 is 3.8e-9: asking for
    solver.accuracy = 1e-9 makes the run repeat itself at n = 128, once, and say so in the file."""
    path = write_scenario(
        tmp_path / "s.toml",
        extends="moderate_compliance.toml",
        solver={"accuracy": 1e-9},
        stop={"t_end_gap_times": 2.0},
        output={"samples": 20, "path": str(tmp_path / "s.h5")},
    )
    r = transient.run(path)
    assert r.setup.grid.n == 128
    assert "so the run was repeated at n = 128" in r.setup.plan.grid_reason
    with h5py.File(tmp_path / "s.h5") as f:
        assert f["solver"].attrs["grid_n"] == 128
        assert "repeated at n = 128" in f["solver"].attrs["grid_reason"]
        assert f.attrs["status"] == "t_end"
    forced = write_scenario(tmp_path / "f.toml", extends="moderate_compliance.toml", solver={"grid_n": 48})
    assert plan(transient.load_scenario(forced)).grid_reason == "solver.grid_n = 48"


def test_a_deep_contact_starts_on_the_finer_grid():
    """Where the dry contact under the load is wider than the reference length (the deformation deeper than the
    film) the small-compliance Lambda* says nothing of the film's edges: n = 128 from the start. Measured at n = 64:
    hydrogel.toml (1.22 reference lengths) and pdms_film.toml (1.10) had spatial error estimates of 2e-3 and 1.5e-3
    against solver.accuracy = 1e-3, and their runs were repeated at n = 128; centimetre_gel.toml (0.66) and
    thick_coating.toml (0.34) stay within it at 64."""
    from pathlib import Path

    from transient.io.scenario import load

    scenarios = Path(__file__).resolve().parents[2] / "scenarios"
    for name, n in (("hydrogel", 128), ("pdms_film", 128), ("centimetre_gel", 64), ("thick_coating", 64)):
        pl = plan(load(str(scenarios / f"{name}.toml")))
        assert pl.grid.n == n, (name, pl.grid_reason)
        assert ("reference lengths wide" in pl.grid_reason) == (n == 128), (name, pl.grid_reason)
