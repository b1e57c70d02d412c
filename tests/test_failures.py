"""Hostile but realistic input: no wrong answer reported as a silent success, no traceback where exit 2 is promised."""

import json
import os
import shutil

import h5py
import numpy as np
import pytest

import transient
from transient import cli
from transient.cli import main

from .helpers import write_scenario

FAST = {"samples": 30}


@pytest.fixture(scope="module")
def trajectory(tmp_path_factory):
    out = tmp_path_factory.mktemp("traj") / "t.h5"
    path = write_scenario(out.parent / "s.toml", "moderate_compliance.toml", output=FAST)
    assert main(["run", path, "-o", str(out), "--quiet"]) == 0
    return str(out)


@pytest.mark.parametrize("disc, n", [("spectral", 8), ("finite_volume", 8)])
def test_too_coarse_a_grid_warns(tmp_path, capsys, disc, n):
    """Spectral n = 8 settles with h_f 14 % off, finite volumes n = 8 with the spin of the wrong sign: the run must
    say that its grid may not resolve the scene (printed and stored), not end as a silent success."""
    path = write_scenario(
        tmp_path / "s.toml", "moderate_compliance.toml", solver={"discretisation": disc, "grid_n": n}, output=FAST
    )
    out = tmp_path / "o.h5"
    main(["run", path, "-o", str(out), "--quiet"])
    text = capsys.readouterr().out
    assert "warning: spatial error estimate" in text and f"solver.grid_n = {n}" in text
    tr = transient.load(str(out))
    assert "spatial error estimate" in tr.attrs["warnings"]
    assert np.max(tr.spatial_error) > 1e-3


def test_default_grid_does_not_warn(trajectory):
    tr = transient.load(trajectory)
    assert tr.attrs["warnings"] == "" and np.max(tr.spatial_error) < 1e-4


def test_state_outside_validity_is_reported_by_run_without_nan(tmp_path, capsys):
    """A very soft layer settles with the cylinder below the undeformed surface (h_f < 0): `run` prints the
    validity warnings it stores, and no summary value is NaN."""
    path = write_scenario(
        tmp_path / "s.toml",
        "moderate_compliance.toml",
        layer={"shear_modulus_Pa": 300.0, "lame_lambda_Pa": 300.0},
        output=FAST,
    )
    main(["run", path, "-o", str(tmp_path / "o.h5"), "--quiet"])
    cap = capsys.readouterr()
    assert "warning: deformation_over_thickness" in cap.out
    assert "nan" not in cap.out.lower() and "RuntimeWarning" not in cap.err
    tr = transient.load(str(tmp_path / "o.h5"))
    assert tr.h_f[-1] < 0 and "deformation_over_thickness" in tr.attrs["warnings"]
    assert all(np.isfinite(v) for v in tr.steady.as_dict().values() if isinstance(v, float))


@pytest.mark.parametrize(
    "section, key, value",
    [
        ("cylinder", "radius_m", 1e300),
        ("layer", "shear_modulus_Pa", 1e300),
        ("cylinder", "density_kg_m3", 1e300),
        ("layer", "thickness_m", 1e-300),
        ("liquid", "viscosity_Pa_s", 1e300),
    ],
)
@pytest.mark.parametrize("verb", ["check", "steady", "run"])
def test_extreme_values_are_refused_naming_the_key(tmp_path, capsys, section, key, value, verb):
    path = write_scenario(tmp_path / "s.toml", "moderate_compliance.toml", **{section: {key: value}})
    args = [verb, path] + (["-o", str(tmp_path / "o.h5"), "--quiet"] if verb == "run" else [])
    assert main(args) == 2
    err = capsys.readouterr().err
    assert f"{section}.{key}" in err and "derived scales" in err and "Traceback" not in err
    assert "initial.gap_m" not in err
    assert not os.path.exists(tmp_path / "o.h5")


def test_default_start_too_far_from_the_wall_names_what_the_user_wrote(tmp_path, capsys):
    """A layer so soft that 2 h* exceeds 0.1 radius: the error is about the start the user did not choose
    (initial.gap_over_steady, the closed-form gap), not about initial.gap_m, which the file never wrote."""
    path = write_scenario(
        tmp_path / "s.toml", "moderate_compliance.toml", layer={"shear_modulus_Pa": 1e-2, "lame_lambda_Pa": 1e-2}
    )
    assert main(["check", path]) == 2
    err = capsys.readouterr().err
    assert "initial.gap_over_steady" in err and "closed-form steady gap" in err and "Traceback" not in err


def test_steady_on_a_rigid_wall_says_there_is_none(tmp_path, capsys):
    path = write_scenario(tmp_path / "s.toml", "moderate_compliance.toml", layer={"thickness_m": 0.0})
    assert main(["steady", path]) == 1
    err = capsys.readouterr().err
    assert "rigid wall" in err and "no buoyancy-driven steady state" in err and "Traceback" not in err


def _damage(src, dst, how):
    shutil.copy(src, dst)
    with h5py.File(dst, "r+") as f:
        if how == "missing_attribute":
            del f.attrs["status"]
        elif how == "wrong_shape":
            del f["trajectory/h_f"]
            f["trajectory/h_f"] = np.zeros(3)
        elif how == "wrong_type":
            del f["trajectory/u_c"]
            f["trajectory/u_c"] = np.array([b"a", b"b"])
        elif how == "pressure_shape":
            del f["trajectory/pressure"]
            f["trajectory/pressure"] = np.zeros((2, 2))
        elif how == "zero_samples":
            for name in list(f["trajectory"]):
                shape = f["trajectory"][name].shape
                del f["trajectory"][name]
                f["trajectory"].create_dataset(name, shape=(0,) + shape[1:], dtype="f8")
        elif how == "bad_parameters":
            f["parameters"].attrs["radius"] = -1.0


@pytest.mark.parametrize(
    "how, reason",
    [
        ("missing_attribute", "root attribute 'status'"),
        ("wrong_shape", "trajectory/h_f has 3 values"),
        ("wrong_type", "not a 1-D float array"),
        ("pressure_shape", "trajectory/pressure has shape"),
        ("zero_samples", "holds no saved time"),
        ("bad_parameters", "not a valid parameter set"),
    ],
)
@pytest.mark.parametrize("verb", ["inspect", "plot"])
def test_malformed_trajectory_files_exit_2_with_the_reason(trajectory, tmp_path, capsys, how, reason, verb):
    bad = tmp_path / "bad.h5"
    _damage(trajectory, bad, how)
    assert main([verb, str(bad)] + (["-o", str(tmp_path / "p.png")] if verb == "plot" else [])) == 2
    err = capsys.readouterr().err
    assert reason in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_a_file_being_written_is_named_as_such(trajectory, tmp_path, capsys):
    """The run's partial file, while its run holds the output's lock (here: this process holds it)."""
    from transient.io.output import OutputLock, partial_path

    target = str(tmp_path / "o.h5")
    shutil.copy(trajectory, partial_path(target))
    with OutputLock(target):
        assert main(["inspect", partial_path(target)]) == 2
    err = capsys.readouterr().err
    assert "still being written by pid" in err and str(os.getpid()) in err


def test_a_killed_run_is_said_so_plainly(tmp_path, capsys):
    """A file left 'running' (its run killed): inspect says so, and caveats the relaxation time it fits (200
    samples, so that the fit has points)."""
    path = write_scenario(tmp_path / "s.toml", "moderate_compliance.toml")
    killed = tmp_path / "killed.h5"
    assert main(["run", path, "-o", str(killed), "--quiet"]) == 0
    with h5py.File(killed, "r+") as f:
        f.attrs["status"] = "running"
    capsys.readouterr()
    assert main(["inspect", str(killed)]) == 0
    out = capsys.readouterr().out
    assert "late relaxation time: h_f" in out
    assert "killed" in out and "partial" in out and "did not reach its steady state" in out


@pytest.mark.parametrize("times", [["-1"], ["nan"], ["inf"]])
def test_plot_times_must_be_finite_and_non_negative(trajectory, tmp_path, capsys, times):
    assert main(["plot", trajectory, "-o", str(tmp_path / "p.png"), "--times", *times]) == 2
    assert "--times" in capsys.readouterr().err


def test_unexpected_errors_are_one_line_exit_3_and_a_traceback_with_debug(tmp_path, capsys, monkeypatch):
    def broken(args):
        raise RuntimeError("something internal")

    parser = cli.build_parser()
    monkeypatch.setattr(cli, "build_parser", lambda: _with(parser, "check", broken))
    assert main(["check", "x.toml"]) == 3
    err = capsys.readouterr().err
    assert "internal error (RuntimeError: something internal)" in err and "--debug" in err
    assert len(err.strip().splitlines()) == 1
    with pytest.raises(RuntimeError):
        main(["--debug", "check", "x.toml"])


def _with(parser, verb, func):
    sub = next(a for a in parser._actions if a.dest == "verb")
    sub.choices[verb].set_defaults(func=func)
    return parser


def test_os_errors_exit_2_with_one_line(tmp_path, capsys):
    folder = tmp_path / "a_folder.h5"
    folder.mkdir()
    assert main(["inspect", str(folder)]) == 2
    err = capsys.readouterr().err
    assert "a_folder.h5" in err and "Traceback" not in err


@pytest.mark.parametrize(
    "extra, warning",
    [
        ({"scene": {"times_s": [0.0, 1.0]}}, "scene.times_s is not used"),
        ({"initial": {"restart_file": "x.h5"}}, "initial.restart_file is not used"),
        # the default start has its loads full from the first instant: a ramp from them to them does nothing
        ({"initial": {"load_ramp_s": 3.0}}, "initial.load_ramp_s is not used: the loads start at their full values"),
    ],
)
def test_settings_given_but_not_used_are_warned_about(tmp_path, capsys, extra, warning):
    path = write_scenario(tmp_path / "s.toml", "moderate_compliance.toml", **extra)
    assert main(["check", path]) == 0
    assert warning in capsys.readouterr().out


def test_scene_kind_in_steady_is_warned_about(tmp_path, capsys):
    path = write_scenario(tmp_path / "s.toml", "moderate_compliance.toml", scene={"kind": "held"})
    assert main(["steady", path, "--json"]) == 0
    cap = capsys.readouterr()
    assert "scene.kind = 'held' is not used" in cap.err
    json.loads(cap.out)  # the JSON on stdout stays clean
