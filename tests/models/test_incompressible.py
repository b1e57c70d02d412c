"""The transient DAE with the incompressible thin-layer law (a nonlocal mass operator): relaxation to that law's direct
steady state, two independent discretisations (truncated LGL film in time, whole-line Chebyshev Newton)."""

import pytest

import transient
from transient import simulation
from transient.io import scenario

from ..helpers import write_scenario


def test_incompressible_relaxes_to_its_direct_steady_state(tmp_path):
    path = write_scenario(tmp_path / "s.toml", "incompressible_gel.toml", output={"samples": 40})
    sc = scenario.load(path)
    assert sc.parameters.wall_law == "incompressible"
    r = simulation.run(sc, out_path=str(tmp_path / "o.h5"))
    assert r.status == "steady"
    assert r.setup.grid.n == 128
    # The direct solve at n = 256 is within 1e-7 of n = 384 (its own convergence, default_n). The film at n = 128 was
    # measured 2.6e-6 (u_c), 5e-6 (h_f), 4.4e-5 (Omega) from it, and 4.4e-5, 8.4e-5, 6e-4 at n = 64: the difference
    # is the transient grid's, converging. Tolerances: about four times the n = 128 differences.
    direct = transient.steady_state(sc.parameters)
    for k, tol in (("u_c", 1e-5), ("h_f", 2e-5), ("omega", 2e-4)):
        assert r.steady[k] == pytest.approx(getattr(direct, k), rel=tol), k
    tr = transient.load(r.path)  # the file records the law and why
    assert tr.attrs["wall_law"] == "incompressible"
    assert "h_e/l = 0.0233" in tr.attrs["wall_law_reason"]
