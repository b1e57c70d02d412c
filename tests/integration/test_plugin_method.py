"""A time-stepping method added from outside the package, in this one file: diffrax's Kvaerno5 with this package's
state-space chord, registered under another name. A scenario then names it in `solver.method` and runs with it;
nothing else in the package knows it. Expected values: the shipped Kvaerno5 on the same scenario, the same
arithmetic by another route (equal to 1e-12, round-off)."""

import pytest

import transient
from transient.integration import methods
from transient.integration.methods import DiffraxMethod

from ..helpers import write_scenario


class CopiedKvaerno5(DiffraxMethod):
    def __init__(self):
        super().__init__("Kvaerno5", "implicit")
        self.name = "copied_kvaerno5"

    def build(self, settings, rtol, atol):
        import diffrax as dfx

        from transient.integration.rootfind import StateChord

        solver = dfx.Kvaerno5(root_finder=StateChord(rtol=rtol, atol=atol))
        return solver, dfx.PIDController(rtol=rtol, atol=atol, pcoeff=settings.pcoeff, icoeff=settings.icoeff)


@pytest.fixture
def copied():
    method = methods.register(CopiedKvaerno5())
    yield method
    methods.unregister(method.name)


def test_a_registered_method_runs_a_scenario(copied, tmp_path):
    results = {}
    for name in ("copied_kvaerno5", "Kvaerno5"):
        path = write_scenario(
            tmp_path / f"{name}.toml",
            "moderate_compliance.toml",
            solver={"method": name, "rtol": 1e-7},
            stop={"t_end_gap_times": 5.0},
            output={"path": str(tmp_path / f"{name}.h5"), "samples": 10},
        )
        results[name] = transient.run(str(path))
    a, b = results["copied_kvaerno5"], results["Kvaerno5"]
    assert a.status == b.status == "t_end" and a.solver.steps == b.solver.steps
    for k in ("u_c", "h_f", "omega"):
        assert getattr(a.steady, k) == pytest.approx(getattr(b.steady, k), rel=1e-12), k


def test_an_unregistered_method_is_refused_by_name(tmp_path):
    path = write_scenario(tmp_path / "x.toml", "moderate_compliance.toml", solver={"method": "copied_kvaerno5"})
    with pytest.raises(transient.ScenarioError, match="copied_kvaerno5"):
        transient.load_scenario(path)
