"""Forward sensitivities of a run (`fitting.forward`): against central differences of the run itself for each wall
law, the held units against the simulator's own, and a fit of series data recovering the parameters that made
them."""

import numpy as np
import pytest

from transient.errors import FitError
from transient.fitting import fit, read_data
from transient.fitting.forward import HeldUnits, series_sensitivities
from transient.fitting.parameters import NUMERIC_KEYS
from transient.fitting.sensitivity import FIELDS
from transient.fitting.synthetic import synthesize
from transient.io.scenario import load

from ..helpers import SCENARIOS

QUANTITIES = ("u_c", "omega", "h_f", "h_min")
CASES = {  # (scenario, law, direction (relative changes of fields), rtol, H, the quantities compared)
    "winkler": ("moderate_compliance", "winkler", ({"shear_modulus": 1.0}, {"viscosity": 0.5, "angle_deg": 0.3}), 1e-10,
                3e-3, QUANTITIES),
    "incompressible": ("incompressible_gel", "incompressible", {"layer_thickness": 1.0}, 1e-10, 3e-3, QUANTITIES),
    "incompressible_loads": ("incompressible_gel", "incompressible", {"cylinder_density": 1.0, "viscosity": 0.5},
                             1e-9, 1e-2, ("u_c", "omega", "h_f")),
    "elastic_layer": ("moderate_compliance", "elastic_layer",
                      {"poisson_ratio": 1.0, "layer_thickness": 0.5, "shear_modulus": -0.3}, 1e-10, 3e-3, QUANTITIES),
}  # fmt: skip
"""Per case the runs' tolerance and the differences' relative step H: the runs' noise over the step (measured:
~10 rtol/H) <= 1e-6, the four-point stencil's truncation error ~H^4 <= 1e-8. Along the incompressible layer's loads
its runs take ~6 600 steps at rtol 1e-9 and ~121 000 at 1e-10, and at 1e-9 the differences of h_min are themselves
noisy (3.5e-6 and 5.0e-6 from the sensitivity at H and H/3; 7.7e-7 at 1e-10): h_min is compared in the other cases."""
TIMES_GAP = np.linspace(0.5, 2.0, 10)
"""The sample times, in gap times (1/Lambda_r t_r): the approach to the steady state, where the film still moves
(ten, as the fit's series below: the two share their compiled programs)."""


def _scenario(name: str, law: str):
    """The scenario with the law, the full model on 32 intervals, and its start at twice its closed-form gap (in
    metres)."""
    sc = load(f"{SCENARIOS}/{name}.toml").replace({"layer.model": law, "solver.model": "full", "solver.grid_n": 32})
    return sc.replace({"initial.gap_m": 2.0 * HeldUnits(sc).setup.ref.h})


def _direction(q0, spec) -> np.ndarray:
    """The directions (FIELDS x k) of one dict of relative changes, or of a tuple of them."""
    specs = spec if isinstance(spec, tuple) else (spec,)
    D = np.zeros((len(FIELDS), len(specs)))
    for j, changes in enumerate(specs):
        for name, c in changes.items():
            D[FIELDS.index(name), j] = c * q0[FIELDS.index(name)]
    return D


@pytest.mark.parametrize("case", list(CASES))
def test_sensitivities_equal_central_differences_of_the_run(case):
    """d(u_c, Omega, h_f, h_min)(t)/d(direction) by forward sensitivities against the four-point central differences
    of the run itself at q +- H, +- 2H along a direction that moves several fields at once (`HeldUnits.series` at
    each q: the system rebuilt by the law's own operator, so the exact layer's operator derivatives are checked
    against its operator; one compiled program for all five runs), all at the case's rtol: equal to 1e-6 of each
    quantity's largest derivative over the times (the differences' own error, from the tolerance and the step;
    `CASES`)."""
    name, law, spec, rtol, H, compared = CASES[case]
    sc = _scenario(name, law)
    model = HeldUnits(sc)
    D = _direction(model.q0, spec)
    times = TIMES_GAP * model.setup.plan.gap_time * model.setup.ref.t
    s = model.series(times, D, rtol)
    for j in range(D.shape[1]):
        f = {c: model.series(times, D, rtol, q=model.q0 + c * H * D[:, j]).values for c in (-2, -1, 1, 2)}
        fd = (8 * (f[1] - f[-1]) - (f[2] - f[-2])) / (12 * H)
        err = np.max(np.abs(s.jacobian[:, :, j] - fd), axis=0) / np.max(np.abs(fd), axis=0)
        index = [QUANTITIES.index(q) for q in compared]
        assert np.all(err[index] < 1e-6), (case, j, err)


def test_the_series_thinnest_film_is_read_between_the_nodes_as_a_finer_grid_finds_it(tmp_path):
    """h_min of a run with sensitivities on 32 intervals against the thinnest film of the simulator's run on 64
    (a convergence study: the 32-interval film's own spatial error is 5.3e-6 of it, 64 against 256 agree to
    5e-10), tolerance 2e-5; the nodes' least value on 32 intervals stands up to 2.8e-3 above (it converges as n^-2: 8.6e-4
    at 64, 1.9e-4 at 128), which is what a series once reported. The run on 32 intervals, read the same way,
    gives the run with sensitivities' value to 1e-9 (two computations of one discrete film)."""
    from transient.simulation import run

    sc = _scenario("moderate_compliance", "winkler")
    model = HeldUnits(sc)
    times = TIMES_GAP * model.setup.plan.gap_time * model.setup.ref.t
    D = _direction(model.q0, CASES["winkler"][2])  # the winkler case's run: its compiled program
    h_min = model.series(times, D, CASES["winkler"][3]).values[:, QUANTITIES.index("h_min")]
    for n, tol in ((32, 1e-9), (64, 2e-5)):
        on = {"solver.grid_n": n, "solver.rtol": 1e-10, "solver.atol": 1e-13, "output.path": str(tmp_path / f"{n}.h5")}
        # 60 linear samples up to the last time hold the ten times (in gap times 0.5 + j/6 = 2 i/60)
        r = run(sc.replace({**on, "output.samples": 60, "output.spacing": "linear", "stop.t_end_s": float(times[-1])}))
        at = [int(np.argmin(np.abs(r.series["t"] - t))) for t in times]
        np.testing.assert_allclose(r.series["t"][at], times, rtol=1e-12)
        thinnest = r.series["h_min"][at]
        assert np.max(np.abs(h_min / thinnest - 1)) < tol, n
        if n == 32:
            above = r.series["min_gap"][at] / thinnest - 1  # the nodes' minimum: as the contact passes a node
            assert np.all(above >= 0) and np.max(above) > 1e-3


def test_a_run_with_sensitivities_is_the_bdfs_whatever_the_scenarios_method():
    """A scenario that asks for another method (Kvaerno5, whose Newton iteration takes no weights) gets the run with
    sensitivities of the BDF (`forward.METHOD`): the same values, derivatives and steps, bit for bit, as the
    scenario that asks for the BDF."""
    name, law, spec, _, _, _ = CASES["winkler"]
    sc = _scenario(name, law)
    model = HeldUnits(sc)
    times = TIMES_GAP * model.setup.plan.gap_time * model.setup.ref.t
    D = _direction(model.q0, spec)
    bdf = series_sensitivities(sc, times, D)
    other = series_sensitivities(sc.replace({"solver.method": "Kvaerno5"}), times, D)
    assert other.steps == bdf.steps
    np.testing.assert_array_equal(other.values, bdf.values)
    np.testing.assert_array_equal(other.jacobian, bdf.jacobian)


def test_a_fit_of_series_data_recovers_the_parameters_that_made_them(tmp_path):
    """Series of u_c, h_f and h_min sampled from the simulator's own run (`transient.run`: the film system alone, in
    its own reference units and grid) at the scenario's shear modulus and viscosity, with noise 1e-9 of each value
    (h_min the thinnest film between the nodes in both: the nodes' minimum, on two grids, differs by ~1e-4); the fit
    (the run with sensitivities, in the held units) starts from 1.5 times the modulus and a fifth more viscous oil and
    must recover both to 1e-6: the held units' model differs from the simulator's run by its spatial error on
    another set of nodes (~1e-8 of u_c and h_f). So the state's part of the run with sensitivities is the film
    system's own run (`TangentSystem.rhs`: the same equations for every law)."""
    sc = _scenario("moderate_compliance", "winkler")
    path = str(tmp_path / "series.csv")
    synthesize(
        sc, {"incline.angle_deg": [10.0]}, columns=("u_c_m_s", "h_f_m", "h_min_m"), noise=1e-9, series_s=1.0, path=path
    )
    data = read_data(path, NUMERIC_KEYS)
    assert data.times is not None and len(data.times) == 10
    p = sc.parameters
    start = sc.replace({"layer.shear_modulus_Pa": 1.5 * p.layer.shear_modulus, "liquid.viscosity_Pa_s": 1.2})
    r = fit(data, start, ["layer.shear_modulus_Pa", "liquid.viscosity_Pa_s"])
    assert abs(r.estimate["layer.shear_modulus_Pa"] / p.layer.shear_modulus - 1) < 1e-6
    assert abs(r.estimate["liquid.viscosity_Pa_s"] / p.liquid.viscosity - 1) < 1e-6
    assert np.isfinite(r.covariance).all()


def test_series_data_are_checked_by_row_and_column(tmp_path):
    """A non-positive time, an experiment's samples out of order, and a radius set free for series data are refused
    with the row, the column or the key named."""
    bad = tmp_path / "bad.csv"
    bad.write_text("incline.angle_deg,time_s,u_c_m_s\n10,0.1,1e-3\n10,0,1e-3\n")
    with pytest.raises(FitError, match=r"row 2, column 'time_s': 0 is invalid"):
        read_data(str(bad), NUMERIC_KEYS)
    bad.write_text("incline.angle_deg,time_s,u_c_m_s\n10,0.2,1e-3\n12,0.1,1e-3\n10,0.1,1e-3\n")
    with pytest.raises(FitError, match=r"row 3, column 'time_s': 0.1 s does not follow its experiment's row 1"):
        read_data(str(bad), NUMERIC_KEYS)
    good = tmp_path / "good.csv"
    good.write_text("incline.angle_deg,time_s,u_c_m_s\n10,0.1,1e-3\n10,0.2,1e-3\n")
    sc = load(f"{SCENARIOS}/moderate_compliance.toml")
    with pytest.raises(FitError, match="cylinder.radius_m"):
        fit(str(good), sc, ["cylinder.radius_m"])
    with pytest.raises(FitError, match="holds the radius"):
        series_sensitivities(sc, [0.1], np.eye(len(FIELDS))[:, [FIELDS.index("radius")]])


def test_a_held_start_is_the_same_release_at_other_parameters():
    """A start given in the run's own scales (twice the closed-form steady gap, a load ramp of 0.1 gap times from
    rest) is, once held (`held_start`), the same gap in metres and ramp in seconds at a modulus twice as large; not
    held, it moves with the closed form (the plans' own numbers: no JAX)."""
    from transient.fitting.forward import held_start
    from transient.simulation.plans import plan

    sc = load(f"{SCENARIOS}/moderate_compliance.toml").replace(
        {"initial.kind": "rest", "initial.gap_over_steady": 2.0, "initial.load_ramp_gap_times": 0.1}
    )
    stiffer = {"layer.shear_modulus_Pa": 2 * sc.parameters.layer.shear_modulus}

    def start(s):
        pl = plan(s)
        return np.array([pl.eta0 * pl.ref.h, pl.ramp * pl.ref.t, pl.stop.contact_gap * pl.ref.h])

    held = held_start(sc)
    assert set(held) == {"initial.gap_m", "initial.load_ramp_s", "stop.contact_gap_m"}
    np.testing.assert_allclose(start(sc.replace({**held, **stiffer})), start(sc), rtol=1e-15)
    assert abs(start(sc.replace(stiffer))[0] / start(sc)[0] - 1) > 0.1


def test_an_interrupted_run_is_the_callers_interrupt(monkeypatch):
    """A run with sensitivities that ends interrupted (a fit's SIGINT) raises KeyboardInterrupt: a failed run would be
    a rejected iterate, and the fit would go on."""
    from transient.fitting import forward
    from transient.integration.integrate import Outcome
    from transient.integration.outcomes import Status

    monkeypatch.setattr(forward, "integrate", lambda *a, **k: Outcome(Status.interrupted, 0.0, np.zeros(1)))
    name, law, spec, _, _, _ = CASES["winkler"]
    sc = _scenario(name, law)
    with pytest.raises(KeyboardInterrupt):
        series_sensitivities(sc, [0.1, 0.2], _direction(HeldUnits(sc).q0, spec))
