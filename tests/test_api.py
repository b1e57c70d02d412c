"""The public API of `transient/__init__.py`, and what importing the package does (and does not do) to a process."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import transient

from .helpers import SCENARIOS, write_scenario


def test_public_names():
    for name in (
        "load",
        "load_scenario",
        "run",
        "steady",
        "steady_state",
        "sliding_coefficients",
        "ParameterError",
        "ScenarioError",
        "SettingError",
        "TrajectoryFileError",
        "NonConvergence",
        "NoSteadyState",
        "TransientError",
        "Parameters",
        "closed_forms",
        "__version__",
    ):
        assert hasattr(transient, name), name
    fresh = subprocess.run(  # a fresh process: here, other tests' imports add the subpackages they loaded
        [sys.executable, "-c", "import transient; print(' '.join(dir(transient)))"], capture_output=True, text=True
    )
    public = {n for n in fresh.stdout.split() if not n.startswith("_")} - {"errors"}  # the error module, public too
    assert public == set(transient.__all__) - {"__version__"}, "the namespace is what __all__ exports"
    for name in ("RunResult", "Relaxed", "Scenario", "Trajectory", "SweepResult"):  # the result types, exported
        assert isinstance(getattr(transient, name), type), name
    from importlib.metadata import version

    assert transient.__version__ == version("transient")


def test_import_changes_no_environment_variable_and_loads_no_jax():
    """`import transient` must leave os.environ alone (EQX_ON_ERROR used to be set) and import neither JAX
    nor matplotlib's pyplot (the verbs that integrate nothing stay light)."""
    code = (
        "import json, os, sys; before = dict(os.environ); import transient; "
        "print(json.dumps({'env': dict(os.environ) == before, 'mods': sorted(m for m in ('jax', 'matplotlib.pyplot', "
        "'h5py', 'equinox') if m in sys.modules)}))"
    )
    env = {k: v for k, v in os.environ.items() if k != "EQX_ON_ERROR"}
    out = json.loads(
        subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True).stdout
    )
    assert out == {"env": True, "mods": []}


def test_run_and_load_round_trip(tmp_path):
    path = write_scenario(tmp_path / "s.toml", "moderate_compliance.toml", output={"samples": 20})
    sc = transient.load_scenario(path)
    assert sc.solver.method == "BDF" and sc.output.samples == 20 and sc.scene.kind == "torque_free"
    r = transient.run(path, out_path=str(tmp_path / "o.h5"))
    tr = transient.load(r.path)
    assert tr.status == r.status == "steady"
    for k, v in r.series.items():
        np.testing.assert_array_equal(tr.series[k], v)
    np.testing.assert_array_equal(tr.pressure, r.pressure)
    np.testing.assert_array_equal(tr.grid_x, r.grid_x)
    assert tr.parameters == sc.parameters and tr.steady == r.steady  # the same record, read back from the file
    assert isinstance(r.steady, transient.SteadySummary) and r.steady.u_c_direct is not None
    assert transient.SolverStats.from_dict(tr.groups["solver"]) == r.solver
    # the stored scenario is self-contained: it loads and gives the same parameters
    again = tmp_path / "again.toml"
    again.write_text(tr.attrs["scenario"])
    assert transient.load_scenario(str(again)).parameters == tr.parameters


def test_errors_are_one_family():
    for cls in (
        transient.ParameterError,
        transient.ScenarioError,
        transient.SettingError,
        transient.TrajectoryFileError,
        transient.NonConvergence,
        transient.NoSteadyState,
    ):
        assert issubclass(cls, transient.TransientError)
    with pytest.raises(transient.TrajectoryFileError, match="no_such.h5"):
        transient.load("no_such.h5")


def test_check_loads_no_jax():
    """`transient check` validates a run (the plan of `transient.simulation.plans`) without importing JAX."""
    code = (
        "import json, sys; from transient.cli import main; rc = main(['check', sys.argv[1], sys.argv[2]]); "
        "print(json.dumps({'rc': rc, 'mods': sorted(m for m in ('jax', 'diffrax', 'equinox') if m in sys.modules)}))"
    )
    paths = [os.path.join(SCENARIOS, f) for f in ("moderate_compliance.toml", "incompressible_gel.toml")]
    out = subprocess.run([sys.executable, "-c", code, *paths], capture_output=True, text=True, check=True).stdout
    assert json.loads(out.splitlines()[-1]) == {"rc": 0, "mods": []}


def test_steady_of_a_scenario_is_the_direct_solve_or_its_relaxation(tmp_path, monkeypatch):
    """`transient.steady` is what `transient steady` prints: the direct solve's `SteadyState` (the same as
    `steady_state` of the scenario's parameters, bitwise), or, with the direct solve made to fail, the relaxation
    (`Relaxed`) whose record is the command's JSON; where no relaxation applies (a held cylinder's scene carries no
    loads to a steady state) the direct solve's error itself."""
    import transient.models.steady as steady
    from transient.errors import NonConvergence, NotSolved

    path = write_scenario(tmp_path / "s.toml", "moderate_compliance.toml")
    direct = transient.steady(path)
    assert isinstance(direct, transient.SteadyState)
    assert direct.u_c == transient.steady_state(transient.load_scenario(path).parameters).u_c

    def fails(p, n=None):
        raise NotSolved([("gap scales", NonConvergence("a stand-in", 3, 0.5))])

    monkeypatch.setattr(steady, "steady_state", fails)
    relaxed = transient.steady(path)
    assert isinstance(relaxed, transient.Relaxed) and relaxed.succeeded
    record = relaxed.as_dict()
    assert record["method"] == "relaxation" and "a stand-in" in record["direct_error"]
    assert record["u_c"] == relaxed.run.steady.u_c and abs(record["u_c"] / direct.u_c - 1) < 1e-6
    assert record["newton_from_relaxation"]["method"] == "contact"
    held = write_scenario(tmp_path / "h.toml", "moderate_compliance.toml", scene={"kind": "held"})
    with pytest.raises(NotSolved, match="a stand-in"):
        transient.steady(held)
