"""The model choice (transient.models.choice): auto in three shipped scenes built to need each model, forced models,
and the errors for a model a scene cannot use."""

import math

import h5py
import pytest

import transient
from tests.helpers import SCENARIOS, write_scenario
from transient.models.choice import rigid_error
from transient.simulation.plans import plan


@pytest.mark.parametrize(
    "name, model",
    [("far_approach.toml", "rigid"), ("stiff_film.toml", "reduced"), ("moderate_compliance.toml", "full")],
)
def test_auto_picks_each_model_in_a_shipped_scene(name, model):
    """far_approach: settling from 750 h* for 2 s (rigid estimate ~1e-6); stiff_film: Lambda* = 0.02 (reduced
    estimate 6e-4 <= 1e-3); moderate_compliance: Lambda* = 0.495, beyond the reduced model's 0.3."""
    pl = plan(transient.load_scenario(f"{SCENARIOS}/{name}"))
    assert pl.model == model, pl.choice.reason
    assert pl.choice.reason.startswith("auto:")
    chosen = pl.choice.estimates[model]
    assert chosen <= pl.scenario.solver.accuracy
    cheaper = {"rigid": [], "reduced": ["rigid"], "full": ["rigid", "reduced"]}[model]
    assert all(pl.choice.estimates[m] > pl.scenario.solver.accuracy for m in cheaper)


def test_a_tighter_accuracy_moves_the_stiff_film_to_the_full_model(tmp_path):
    path = write_scenario(tmp_path / "s.toml", extends="stiff_film.toml", solver={"accuracy": 1e-4})
    pl = plan(transient.load_scenario(path))
    assert pl.model == "full"
    assert "reduced 0.00058" in pl.choice.reason


def test_rigid_estimate_is_infinite_when_the_rigid_gap_would_close():
    e, why = rigid_error(0.05, (0.06, 6.3, 0.0), 2.0, 2000.0, "torque_free", True, contact=0.01)
    assert math.isinf(e) and "contact" in why


@pytest.mark.parametrize(
    "scene, solver, message",
    [
        ("thick_coating.toml", {"model": "reduced"}, "solver.model = 'reduced' is derived for the Winkler law"),
        ("moderate_compliance.toml", {"model": "exact"}, "solver.model"),
        ("moderate_compliance.toml", {"accuracy": 0.5}, "solver.accuracy"),
    ],
)
def test_bad_model_settings_name_the_key(tmp_path, scene, solver, message):
    path = write_scenario(tmp_path / "s.toml", extends=scene, solver=solver)
    with pytest.raises(transient.TransientError, match=message.replace("(", r"\(").replace(".", r"\.")):
        plan(transient.load_scenario(path))


def test_the_file_and_the_cli_record_the_model(tmp_path, capsys):
    from transient.cli import main

    path = write_scenario(
        tmp_path / "s.toml",
        extends="stiff_film.toml",
        stop={"t_end_gap_times": 1.0},
        output={"samples": 20, "path": str(tmp_path / "s.h5")},
    )
    assert main(["run", path]) == 0
    out = capsys.readouterr().out
    assert "model: reduced (auto: the cheapest model within solver.accuracy = 0.001" in out
    with h5py.File(tmp_path / "s.h5") as f:
        assert f.attrs["model"] == "reduced"
        assert "reduced 0.00058" in f.attrs["model_reason"]
        assert f["solver"].attrs["model"] == "reduced"


def test_run_steady_only_is_the_direct_solve(capsys):
    """`transient run --steady-only` integrates nothing: it prints the direct steady solve, as `transient steady`."""
    from transient.cli import main

    assert main(["run", "--steady-only", f"{SCENARIOS}/moderate_compliance.toml"]) == 0
    run_out = capsys.readouterr().out
    assert main(["steady", f"{SCENARIOS}/moderate_compliance.toml"]) == 0
    steady_out = capsys.readouterr().out
    strip = lambda text: [line for line in text.splitlines() if "solved in" not in line and " s)" not in line]
    assert "buoyancy-driven steady state" in run_out and "steps" not in run_out
    assert strip(run_out)[1:] == strip(steady_out)[1:]
