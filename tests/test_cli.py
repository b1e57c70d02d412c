"""The `transient` command: every verb on a shipped scenario, exit codes on bad input (the HDF5 round trip: tests/test_api.py)."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import transient
from transient import closed_forms as cf
from transient import report, simulation
from transient.cli import main
from transient.io import scenario, storage

from .helpers import SCENARIOS, write_scenario

BAD = os.path.join(os.path.dirname(__file__), "scenarios")
MODERATE = os.path.join(SCENARIOS, "moderate_compliance.toml")


@pytest.fixture(scope="module")
def trajectory(tmp_path_factory):
    out = tmp_path_factory.mktemp("run") / "moderate.h5"
    path = write_scenario(out.parent / "s.toml", "moderate_compliance.toml", output={"samples": 60})
    assert main(["run", path, "-o", str(out), "--quiet"]) == 0
    return str(out)


@pytest.mark.parametrize(
    "name,fragments",
    [
        ("unknown_key.toml", ["unknown_key.toml:4", "cylinder.colour", "radius_m"]),
        ("missing_key.toml", ["missing_key.toml", "liquid.viscosity_Pa_s"]),
        ("wrong_type.toml", ["wrong_type.toml:3", "incline.angle_deg", "number"]),
        ("out_of_range.toml", ["out_of_range.toml:3", "angle_deg", "(0, 90)"]),
        ("sinks_not.toml", ["cylinder.density_kg_m3", "must sink"]),
        ("bad_solver.toml", ["solver.method", "Kvaerno5"]),
        ("bad_linear_solver.toml", ["solver.linear_solver", "finite_volume", "allowed 'dense'"]),
        ("bad_scene.toml", ["scene.kind", "torque_free"]),
        ("bad_syntax.toml", ["bad_syntax.toml", "not valid TOML"]),
        ("bad_extends.toml", ["no_such_file.toml", "cannot read"]),
    ],
)
@pytest.mark.parametrize("verb", ["check", "steady", "run"])
def test_bad_scenarios_exit_2_with_named_key(capsys, name, fragments, verb):
    code = main([verb, os.path.join(BAD, name)])
    err = capsys.readouterr().err
    assert code == 2
    for f in fragments:
        assert f in err, (f, err)
    assert "Traceback" not in err


def test_check_valid(capsys):
    assert main(["check", *[os.path.join(SCENARIOS, f) for f in sorted(os.listdir(SCENARIOS))]]) == 0
    out = capsys.readouterr().out
    assert out.count(": valid (") == len(os.listdir(SCENARIOS))
    assert "incompressible_gel.toml: wall law incompressible: auto: the cheapest law" in out


def test_steady_json(capsys):
    assert main(["steady", MODERATE, "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    for k in ("u_c", "h_f", "omega", "Lambda", "Lambda_star", "u_c_closed", "h_f_closed", "omega_closed"):
        assert isinstance(d[k], float)
    assert set(d["parameters"]) == {
        "radius",
        "cylinder_density",
        "liquid_density",
        "viscosity",
        "layer_thickness",
        "shear_modulus",
        "poisson_ratio",
        "wall_law",
        "angle_deg",
        "gravity",
    }
    assert d["parameters"]["poisson_ratio"] == 0.25  # G = lambda
    assert d["wall_law"] == "winkler" and "winkler: error 0.00223" in d["wall_law_reason"]
    assert d["wall_law_error"] < 0.05
    assert d["Lambda_star"] == pytest.approx(0.4949525, rel=1e-6)


def test_steady_beyond_the_gap_family_is_solved_in_contact_scales(tmp_path, capsys):
    """No steady state with Lambda <= 100 in gap scales: `steady` solves it in the dry contact's scales (exit 0, no
    relaxation), and, as its Lambda* is beyond the small-compliance expansion, prints no closed form for it."""
    layer = {"shear_modulus_Pa": 1e3, "lame_lambda_Pa": 1e3}
    path = write_scenario(tmp_path / "s.toml", "moderate_compliance.toml", layer=layer)
    assert main(["steady", path]) == 0
    cap = capsys.readouterr()
    assert "relaxing" not in cap.err and "contact scales" in cap.out and "closed form: none applies" in cap.out


def test_steady_relaxes_where_every_direct_solve_fails(tmp_path, capsys, monkeypatch):
    """Both direct solvers made to fail: `steady` says why and relaxes instead, exit 0 with the relaxed state; with an
    end time too short to settle (set in the file, so kept), the relaxation's failure is exit 1, saying so."""
    import transient.models.steady as steady
    from transient.errors import NonConvergence, NotSolved

    def fails(p, n=None):
        raise NotSolved([("gap scales", NonConvergence("a stand-in", 3, 0.5))])

    monkeypatch.setattr(steady, "steady_state", fails)
    path = write_scenario(tmp_path / "s.toml", "moderate_compliance.toml")
    assert main(["steady", path, "--json"]) == 0
    cap = capsys.readouterr()
    assert "in gap scales: a stand-in" in cap.err and "relaxing instead" in cap.err
    out = json.loads(cap.out)
    assert out["method"] == "relaxation" and out["status"] == "steady"
    # then Newton from the relaxed state, in contact scales (`contact.from_profile`), reaches the root that the
    # relaxation approached: an independent computation (the DAE on its truncated grid, stopped at the steady
    # tolerance, against Newton on the whole line refined to 1e-6), agreeing to the 1e-6 of the relaxation's tests in
    # u_c, h_f and Omega; h_min, a pointwise minimum read on the run's n = 64 grid, to 1e-5 (measured 1.5e-6, as the
    # run's against the direct solve's: CHANGELOG.md)
    newton, diff = out["newton_from_relaxation"], out["newton_agreement"]
    assert newton["method"] == "contact" and newton["spatial_error"] <= 1e-6
    assert max(abs(diff[k]) for k in ("u_c", "h_f", "omega")) < 1e-6 and abs(diff["h_min"]) < 1e-5, diff
    text = "\n".join(report.relaxed_lines(transient.load_scenario(path), out, True, ""))  # what the text form prints
    assert "by relaxation: relaxed to its steady state" in text and "then Newton from its state, in contact" in text
    short = write_scenario(tmp_path / "t.toml", "moderate_compliance.toml", stop={"t_end_gap_times": 1.0})
    assert main(["steady", short]) == 1
    assert "did not reach a steady state" in capsys.readouterr().out


def test_run_failure_exits_1(tmp_path, capsys):
    path = write_scenario(
        tmp_path / "s.toml", "moderate_compliance.toml", solver={"max_steps": 20}, output={"samples": 20}
    )
    assert main(["run", path, "-o", str(tmp_path / "o.h5"), "--quiet"]) == 1
    out = capsys.readouterr().out
    assert "step_limit" in out
    tr = storage.load(str(tmp_path / "o.h5"))
    assert tr.status == "step_limit" and len(tr.t) >= 1


def test_explicit_method_on_stiff_case_says_stiff(tmp_path, capsys):
    path = write_scenario(
        tmp_path / "s.toml",
        "moderate_compliance.toml",
        solver={"method": "Tsit5", "max_steps": 2000},
        output={"samples": 20},
    )
    assert main(["run", path, "-o", str(tmp_path / "o.h5"), "--quiet"]) == 1
    assert "stiff: use an implicit method" in capsys.readouterr().out
    assert storage.load(str(tmp_path / "o.h5")).status == "stiff"


def test_inspect(trajectory, capsys):
    assert main(["inspect", trajectory]) == 0
    out = capsys.readouterr().out
    assert "steady" in out and "closed form" in out and "validity" in out and "BDF" in out
    assert main(["inspect", trajectory, "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["status"] == "steady"
    assert d["relaxation_time_s"]["h_f"] > 0
    assert set(d["validity"]) >= {
        "gap_over_radius",
        "reynolds",
        "thickness_over_contact_length",
        "deformation_over_thickness",
    }
    assert d["closed_forms"]["Lambda_star"] == pytest.approx(0.4949525, rel=1e-6)


@pytest.mark.parametrize("verb", ["check", "inspect"])
def test_a_closed_standard_output_ends_quietly_with_141(trajectory, verb):
    """`transient inspect FILE | head -1`: once the reader has closed the pipe, the command stops printing, without
    a traceback or an error line, and ends with the status a shell gives SIGPIPE."""
    r, w = os.pipe()
    os.close(r)  # the reader is gone before anything is written, so the write fails every time
    try:
        target = MODERATE if verb == "check" else trajectory
        cmd = [sys.executable, "-m", "transient.cli", verb, target]
        p = subprocess.run(cmd, stdout=w, stderr=subprocess.PIPE, text=True, timeout=300)
    finally:
        os.close(w)
    assert (p.returncode, p.stderr) == (141, "")


def test_relaxation_time_matches_the_linearised_gap_mode(trajectory):
    """The fitted late relaxation time is the slowest eigenvalue of the DAE's Jacobian at the steady state."""
    import jax

    from transient.post.analysis import relaxation_time

    tr = storage.load(trajectory)
    setup = simulation.build(scenario.load(MODERATE))
    r = simulation.run(scenario.load(MODERATE), out_path=trajectory + ".2.h5", setup=setup)
    y_end = np.concatenate([r.pressure[-1] / setup.ref.p, [r.series["h_f"][-1] / setup.ref.h, 0.0, 0.0]])
    J = np.asarray(jax.jacfwd(lambda y: setup.system.rhs(1e9, y))(y_end))
    ev = np.linalg.eigvals(J)
    slow = np.min(np.abs(ev.real[np.abs(ev) > 1e-8]))
    assert relaxation_time(tr.t, tr.h_f) == pytest.approx(setup.ref.t / slow, rel=2e-2)


@pytest.mark.parametrize("cut", [0.5, 0.9])
def test_inspect_truncated_file_is_reported(trajectory, tmp_path, capsys, cut):
    data = open(trajectory, "rb").read()
    bad = tmp_path / "cut.h5"
    bad.write_bytes(data[: int(len(data) * cut)])
    assert main(["inspect", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "cut.h5" in err and "Traceback" not in err


def test_inspect_unknown_version(trajectory, tmp_path, capsys):
    import shutil

    import h5py

    other = tmp_path / "v99.h5"
    shutil.copy(trajectory, other)
    with h5py.File(other, "a") as f:
        f.attrs["format_version"] = 99
    assert main(["inspect", str(other)]) == 2
    assert "format_version 99" in capsys.readouterr().err


def test_plot(trajectory, tmp_path):
    out = tmp_path / "p.png"
    assert main(["plot", trajectory, "-o", str(out), "--times", "0.01", "1.0"]) == 0
    assert out.stat().st_size > 10_000
    assert main(["plot", trajectory]) == 0
    assert os.path.exists(os.path.splitext(trajectory)[0] + ".png")


def test_plot_output_paths(trajectory, tmp_path, capsys):
    """-o DIR (as `figures -o DIR` takes) writes DIR/<name>.png; a missing folder or a non-PNG name is exit 2
    with a one-line reason, not a matplotlib traceback."""
    folder = tmp_path / "figs"
    folder.mkdir()
    assert main(["plot", trajectory, "-o", str(folder)]) == 0
    assert (folder / "moderate.png").stat().st_size > 10_000
    capsys.readouterr()
    for bad, reason in ((tmp_path / "missing" / "p.png", "does not exist"), (tmp_path / "p.txt", "allowed a .png")):
        assert main(["plot", trajectory, "-o", str(bad)]) == 2
        err = capsys.readouterr().err
        assert reason in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_figures(tmp_path):
    from transient.post import plots

    assert main(["figures", "-o", str(tmp_path)]) == 0
    for name in plots.FIGURES:
        assert (tmp_path / name).stat().st_size > 10_000, name
    # the data behind the figures, as the command wrote it (figures.json), not computed a second time
    data = json.loads((tmp_path / "figures.json").read_text())
    a = {k: np.asarray(v) for k, v in data["rotation_vs_compliance.png"].items()}
    assert a["beta"][0] == pytest.approx(cf.beta_series(a["Lambda"][0]), rel=1e-5)  # Lambda = 1e-3
    assert np.all(a["beta"] < 0.1) and np.all(np.diff(a["beta"]) > 0)
    b = {k: np.asarray(v) for k, v in data["deformation_profiles.png"].items()}
    X = b["X"]
    # the perturbation solution of docs/model.md section 5 (beta_2 = 21/256), independent of this code:
    # the remainder after three terms is O(Lambda^3), so it falls 8-fold when Lambda halves
    P0 = 2 * X / (1 + X**2) ** 2
    P1 = -3 * (5 * X**2 - 3) / (5 * (1 + X**2) ** 5)
    P2 = (
        -X
        * (6699 * X**10 + 39237 * X**8 + 95062 * X**6 + 121394 * X**4 + 38815 * X**2 + 87465)
        / (5600 * (X**2 + 1) ** 8)
        + 2 * X * (21 / 256) / (1 + X**2) ** 2
    )
    from transient import sliding_coefficients

    rem = [
        np.max(np.abs(P - (P0 + L * P1 + L**2 * P2)))
        for L, P in ((0.1, -b["0.1"]), (0.05, sliding_coefficients(0.05).pressure(X)))
    ]
    assert rem[0] < 0.015
    assert 6.5 < rem[0] / rem[1] < 9.5
    c = {k: np.asarray(v) for k, v in data["drag_lift_vs_compliance.png"].items()}
    assert c["drag"][0] == pytest.approx(cf.drag_series(0.01), rel=1e-7)
    assert c["lift"][0] == pytest.approx(cf.lift_series(0.01), rel=1e-5)
    assert 1.5 < c["Lambda"][np.argmax(c["lift"])] < 3.0
    d = {k: np.asarray(v) for k, v in data["buoyancy_spin_vs_modulus.png"].items()}
    rel = d["omega"] / d["omega_closed"] - 1
    assert abs(rel[0]) < 1e-3  # Lambda* = 0.01: the closed form's O(Lambda*^2) error
    assert rel[-1] < -0.1  # the softest layers: the closed form overestimates the spin


def test_every_verbs_help_prints_its_text_as_written():
    # argparse %-formats help strings but not descriptions: a '%%' in a description is printed as '%%'
    from transient.cli import build_parser

    parser = build_parser()
    for name, sub in parser._subparsers._group_actions[0].choices.items():
        assert "%%" not in sub.format_help(), name
