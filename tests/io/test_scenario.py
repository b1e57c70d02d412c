"""Scenario files: extends, unknown keys with their line, the resolved text, typed settings (no JAX needed)."""

import pytest

from transient.errors import ScenarioError
from transient.io.scenario import load

from ..helpers import write_scenario


def test_typed_settings_and_their_defaults(tmp_path):
    sc = load(write_scenario(tmp_path / "s.toml", "moderate_compliance.toml", solver={"rtol": 1e-6}))
    assert sc.solver.rtol == 1e-6 and sc.solver.method == "BDF" and sc.scene.kind == "torque_free"
    assert sc.initial.kind == "rigid_pressure" and sc.stop.steady_tol == 1e-9 and sc.output.spacing == "log"
    assert sc.parameters.layer.thickness == 3e-5  # from the extended moderate scenario


def test_resolved_text_loads_to_the_same_scenario(tmp_path):
    sc = load(write_scenario(tmp_path / "s.toml", "moderate_compliance.toml", stop={"t_end_gap_times": 5.0}))
    again = tmp_path / "resolved.toml"
    again.write_text(sc.resolved_toml())
    other = load(str(again))
    assert (other.parameters, other.solver, other.stop, other.output) == (sc.parameters, sc.solver, sc.stop, sc.output)


def test_extends_cycle_is_reported(tmp_path):
    (tmp_path / "a.toml").write_text('extends = "b.toml"\n')
    (tmp_path / "b.toml").write_text('extends = "a.toml"\n')
    with pytest.raises(ScenarioError, match="forms a cycle"):
        load(str(tmp_path / "a.toml"))


def test_bad_setting_names_file_line_and_key(tmp_path):
    path = write_scenario(tmp_path / "s.toml", "moderate_compliance.toml", output={"samples": 0})
    with pytest.raises(ScenarioError) as e:
        load(path)
    line = next(i for i, t in enumerate(open(path).read().splitlines(), 1) if t.startswith("samples"))
    assert f"s.toml:{line}: output.samples = 0 is invalid: allowed (1, 1e+06]" in str(e.value)
