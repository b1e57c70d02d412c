"""The transient DAE with the nonlocal wall laws (a dense mass operator): the incompressible thin layer and the exact
elastic layer each relax to that law's direct steady state, two independent discretisations (truncated LGL film in
time, whole-line Chebyshev Newton)."""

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
        assert getattr(r.steady, k) == pytest.approx(getattr(direct, k), rel=tol), k
    tr = transient.load(r.path)  # the file records the law and why
    assert tr.attrs["wall_law"] == "incompressible"
    assert "h_e/l = 0.0233" in tr.attrs["wall_law_reason"]


def test_elastic_layer_relaxes_to_its_direct_steady_state(tmp_path):
    # The thick coating (h_e/l ~ 1.5, nu = 0.45): the film with the exact layer's dense influence operator on the
    # truncated LGL grid, against the exact-layer steady state on the whole-line Chebyshev grid (an independent
    # construction of the operator: FFT on a different grid, no truncation, fixed point on h_e/l). The direct solve is
    # converged to 1e-14 at its n = 96 (n = 128, 160 agree). The transient's difference, measured: 3.7e-5 (u_c) at
    # n = 32, 2e-8 at n = 48, 4e-10 at n = 64 and 128: spectral convergence down to the steady stop's own floor
    # (steady_tol = 1e-9). Tolerances: 1e-8 at the default grid (n = 64), and the difference at n = 32 at least
    # 1000x the default grid's (measured 9e4x): what separates the two is the grid.
    from transient.models.steady import exact_layer_steady_state

    sc = scenario.load(write_scenario(tmp_path / "s.toml", "thick_coating.toml", output={"samples": 40}))
    assert sc.parameters.wall_law == "elastic_layer"
    direct = exact_layer_steady_state(sc.parameters)
    diffs = {}
    for n in (None, 32):
        path = write_scenario(
            tmp_path / f"s{n}.toml",
            "thick_coating.toml",
            output={"samples": 40},
            **({"solver": {"grid_n": n}} if n else {}),
        )
        r = simulation.run(scenario.load(path), out_path=str(tmp_path / f"o{n}.h5"))
        assert r.status == "steady"
        diffs[n] = max(abs(getattr(r.steady, k) / getattr(direct, k) - 1) for k in ("u_c", "h_f", "omega"))
    assert diffs[None] < 1e-8, diffs
    assert diffs[None] < diffs[32] / 1000, diffs
    tr = transient.load(str(tmp_path / "oNone.h5"))
    assert tr.attrs["wall_law"] == "elastic_layer" and "no thin law within" in tr.attrs["wall_law_reason"]
