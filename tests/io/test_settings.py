"""Typed run settings: every range and choice lives in one class per section, and each violation names its key."""

import pytest

from transient.errors import SettingError
from transient.io.settings import InitialSettings, OutputSettings, SceneSettings, SolverSettings, StopSettings

# (class, section values, key named in the error, fragment of what is allowed)
BAD = [
    (SolverSettings, {"rtol": 0.5}, "solver.rtol", "[1e-15, 0.1]"),
    (SolverSettings, {"method": "RK45"}, "solver.method", "Kvaerno5"),
    (SolverSettings, {"grid_n": 4}, "solver.grid_n", "[8, 512]"),
    (SolverSettings, {"discretisation": "finite_volume", "grid_n": 9000}, "solver.grid_n", "[8, 8192]"),
    (SolverSettings, {"domain_half_width": 5.0}, "solver.domain_half_width", "[10, 100000]"),
    (SolverSettings, {"linear_solver": "woodbury"}, "solver.linear_solver", "'dense' on the spectral grid"),
    (
        SolverSettings,
        {"linear_solver": "woodbury", "discretisation": "finite_volume", "method": "Kvaerno5"},
        "solver.linear_solver",
        "['Rodas5', 'Rodas4', 'BDF']",
    ),
    (SolverSettings, {"lift_stabilisation": 0.0}, "solver.lift_stabilisation", "(0, 1e+12]"),
    (InitialSettings, {"gap_over_steady": -1.0}, "initial.gap_over_steady", "(0, 1000]"),
    (InitialSettings, {"gap_m": 1e-6, "gap_over_steady": 2.0}, "initial.gap_m", "allowed one of them"),
    (InitialSettings, {"kind": "restart"}, "initial.restart_file", "needs initial.restart_file"),
    (SceneSettings, {"kind": "spinning"}, "scene.kind", "torque_free"),
    (SceneSettings, {"torque_N": 1.0}, "scene.torque_N", "scene.kind = 'torque'"),
    (
        SceneSettings,
        {"kind": "prescribed", "times_s": [0.0, 1.0], "gap_m": [1e-6], "speed_m_s": [1.0, 1.0]},
        "scene.times_s",
        "equal-length",
    ),
    (
        SceneSettings,
        {"kind": "prescribed", "times_s": [0.0, 0.0], "gap_m": [1e-6, 1e-6], "speed_m_s": [1.0, 1.0]},
        "scene.times_s",
        "increasing",
    ),
    (StopSettings, {"steady_tol": 2.0}, "stop.steady_tol", "(0, 1]"),
    (StopSettings, {"t_end_s": 1.0, "t_end_gap_times": 1.0}, "stop.t_end_s", "allowed one of them"),
    (OutputSettings, {"samples": 1}, "output.samples", "(1, 1e+06]"),
    (OutputSettings, {"spacing": "cubic"}, "output.spacing", "log"),
]


@pytest.mark.parametrize("cls, values, key, allowed", BAD)
def test_bad_setting_names_key_and_allowed(cls, values, key, allowed):
    with pytest.raises(SettingError) as e:
        cls.from_table(values)
    assert e.value.key == key
    assert key in str(e.value) and allowed in str(e.value), str(e.value)


def test_defaults_live_in_the_settings():
    sv = SolverSettings.from_table({})
    assert (sv.method, sv.rtol, sv.atol, sv.discretisation, sv.linear_solver_used) == (
        "BDF",
        1e-8,
        1e-11,
        "spectral",
        "dense",
    )
    assert SolverSettings.from_table({"discretisation": "finite_volume"}).linear_solver_used == "woodbury"
    assert OutputSettings.from_table({}).samples == 200 and StopSettings.from_table({}).steady_tol == 1e-9
