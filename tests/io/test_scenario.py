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


def test_a_scenario_built_in_code_is_checked_as_a_file_is(tmp_path):
    """`Scenario.from_dict` and `Scenario.replace`: the same checks as `load`, and a replaced scenario written with
    the one TOML writer (`resolved_toml`) loads back to the same parameters and settings."""
    import os
    import re

    import numpy as np

    from transient.io.scenario import Scenario, toml_value

    from ..helpers import SCENARIOS, write_scenario

    base = load(os.path.join(SCENARIOS, "moderate_compliance.toml"))
    same = Scenario.from_dict(base.table)
    assert same.parameters == base.parameters and same.solver == base.solver
    moved = base.replace({"incline.angle_deg": 5.0}, layer={"youngs_modulus_Pa": 2e5})
    assert moved.parameters.incline.angle_deg == 5.0
    assert moved.parameters.layer.poisson_ratio == base.parameters.layer.poisson_ratio  # E paired with nu
    assert moved.parameters.layer.shear_modulus == pytest.approx(2e5 / 2.5, rel=1e-15)
    # one thing said two ways (`settings.ALTERNATIVES`): the key set in code replaces the file's other spelling
    relative = base.replace({"initial.gap_over_steady": 3.0, "stop.t_end_gap_times": 5.0})
    metres = relative.replace({"initial.gap_m": 4e-6, "stop.t_end_s": 2.0})
    assert "gap_over_steady" not in metres.table["initial"] and "t_end_gap_times" not in metres.table["stop"]
    assert (metres.initial.gap_m, metres.stop.t_end_s) == (4e-6, 2.0)
    assert metres.replace({"initial.gap_over_steady": 3.0}).initial.gap_m is None
    path = tmp_path / "moved.toml"
    path.write_text(moved.resolved_toml())
    again = load(str(path))
    assert again.parameters == moved.parameters and again.stop == moved.stop
    in_code = re.escape(f"{base.path} (set in code): ")
    with pytest.raises(ScenarioError, match=in_code + r"'incline.angle_deg' \(angle_deg\) = 95.0 is invalid: allowed"):
        base.replace({"incline.angle_deg": 95.0})
    with pytest.raises(ScenarioError, match=in_code + "unknown key 'layer.thicknes'"):
        base.replace(layer={"thicknes": 1e-4})
    with pytest.raises(ScenarioError, match=in_code + r"solver.rtol = -1.0 is invalid"):
        moved.replace({"solver.rtol": -1.0})
    # a key the file gives, made invalid by a change of another key, is named at its line in the file
    solver = {"discretisation": "finite_volume", "grid_n": 1000}
    fine = load(write_scenario(tmp_path / "fine.toml", "moderate_compliance.toml", solver=solver))
    line = fine.text.splitlines().index("grid_n = 1000") + 1
    with pytest.raises(ScenarioError, match=re.escape(f"{fine.path}:{line}: solver.grid_n = 1000 is invalid")):
        fine.replace({"solver.discretisation": "spectral"})
    with pytest.raises(ScenarioError, match=r"^<in code>: 'incline.angle_deg' \(angle_deg\) = 95.0"):
        Scenario.from_dict({**base.table, "incline": {"angle_deg": 95.0}})
    with pytest.raises(ScenarioError, match="expected 'section.key'"):
        base.replace({"angle_deg": 5.0})
    with pytest.raises(ScenarioError, match="layer = 5: expected a dict"):
        base.replace(layer=5)
    with pytest.raises(ScenarioError, match="changes = .*expected a dict"):
        base.replace([("incline.angle_deg", 5.0)])
    assert [toml_value(v) for v in (np.float64(0.5), np.int64(3), True, [1, 2.5], 'a "b"')] == [
        "0.5", "3", "true", "[1, 2.5]", '"a \\"b\\""'
    ]  # fmt: skip
