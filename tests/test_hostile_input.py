"""Hostile input (issue 25, items 8-11 and 15): each bad input gets one line naming it and what is allowed, and the
exit code of its family; nothing becomes a traceback. Trajectories are written here by hand (no run): the layout of
`transient.io.storage`, the values of a shipped scenario."""

import dataclasses
import math
import os

import h5py
import numpy as np
import pytest

import transient
from transient.cli import main
from transient.discretisation.grids import make_grid
from transient.io import storage
from transient.physics.reference import Reference

from .helpers import SCENARIOS, write_scenario

MODERATE = os.path.join(SCENARIOS, "moderate_compliance.toml")


def _one_line(err: str) -> str:
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def write_trajectory(path, *, status="steady", scenario_path="/elsewhere/other.toml", **parameters) -> str:
    """A small trajectory of moderate_compliance.toml's layer (parameters overridden by flat name), as `run` lays it
    out: the series, the pressure on the spectral n = 64 grid, /parameters, /reference, /solver, /steady."""
    p = transient.load_scenario(MODERATE).parameters
    p = p.replace(**parameters) if parameters else p
    ref = Reference.for_parameters(p)
    grid = make_grid("spectral", 64, 30.0, 1.0)
    t = np.geomspace(1e-3, 10.0, 8)
    values = {name: np.zeros_like(t) for name in storage.SERIES}
    values |= {
        "t": t,
        "h_f": ref.h * (1 + np.exp(-t)),
        "min_gap": ref.h * np.ones_like(t),
        "u_c": ref.u * np.ones_like(t),
    }
    with h5py.File(path, "w") as f:
        f.attrs.update(
            format=storage.FORMAT,
            format_version=storage.FORMAT_VERSION,
            status=status,
            message="",
            scenario_path=scenario_path,
        )
        f.create_group("parameters").attrs.update(p.flat())
        f.create_group("reference").attrs.update(l_m=ref.l, h_m=ref.h)
        f.create_group("solver").attrs.update(
            discretisation="spectral", grid_n=64, domain_half_width=30.0, map_scale=1.0
        )
        f.create_group("steady")
        f["grid/x"] = grid.X * ref.l
        for name, v in values.items():
            f[f"trajectory/{name}"] = v
        f["trajectory/pressure"] = np.outer(np.ones_like(t), ref.p / (1 + grid.X**2))
    return str(path)


# 8: a scenario file that is not UTF-8 text
@pytest.mark.parametrize(
    "kind,expected",
    [
        ("utf16", ["not a TOML text file", "UTF-16", "byte-order mark FF FE", "UTF-8"]),
        ("bytes", ["not a TOML text file", "byte 0x80 at offset 0 is not UTF-8"]),
        ("utf8_bom", ["UTF-8 byte-order mark", "without a BOM"]),
    ],
)
@pytest.mark.parametrize("verb", ["check", "run", "sweep"])
def test_8_scenario_not_utf8_text(tmp_path, capsys, kind, expected, verb):
    text = open(MODERATE).read().replace('extends = "', f'extends = "{SCENARIOS}/')
    raw = {
        "utf16": text.encode("utf-16"),
        "bytes": bytes(range(0x80, 0x100)) * 3,
        "utf8_bom": b"\xef\xbb\xbf" + text.encode(),
    }[kind]
    path = tmp_path / f"{kind}.toml"
    path.write_bytes(raw)
    assert main([verb, str(path)]) == 2
    line = _one_line(capsys.readouterr().err)
    assert f"{kind}.toml" in line
    for fragment in expected:
        assert fragment in line, line


def test_8_sweep_base_not_utf8_text(tmp_path, capsys):
    base = tmp_path / "base.toml"
    base.write_bytes(open(MODERATE).read().encode("utf-16"))
    sweep = tmp_path / "sweep.toml"
    sweep.write_text('base = "base.toml"\n[axes]\n"incline.angle_deg" = [5.0, 10.0]\n')
    for verb in ("check", "sweep"):
        assert main([verb, str(sweep)]) == 2
        line = _one_line(capsys.readouterr().err)
        assert "base.toml" in line and "not a TOML text file" in line and "UTF-16" in line, line


# 9: format_version an array
@pytest.mark.parametrize("verb", ["inspect", "plot"])
def test_9_format_version_a_list(tmp_path, capsys, verb):
    path = write_trajectory(tmp_path / "v11.h5")
    with h5py.File(path, "a") as f:
        f.attrs["format_version"] = [1, 1]
    assert main([verb, path]) == 2
    line = _one_line(capsys.readouterr().err)
    assert "v11.h5" in line and "unknown format version" in line and "[1, 1]" in line, line


# 10: plot on a trajectory without /solver
def test_10_plot_without_solver_group(tmp_path, capsys):
    path = write_trajectory(tmp_path / "nosolver.h5")
    with h5py.File(path, "a") as f:
        del f["solver"]
    out = tmp_path / "nosolver.png"
    assert main(["plot", path, "-o", str(out)]) == 0
    captured = capsys.readouterr()
    line = _one_line(captured.err)
    assert "nosolver.h5" in line and "no /solver group" in line and "deformation is not drawn" in line, line
    assert out.stat().st_size > 0 and "no deformation" in captured.out


# 11: the API given the wrong types, and a Scenario changed in code to invalid settings
def test_11_api_checks_what_it_is_given(monkeypatch, tmp_path):
    from transient import simulation

    def ran(*args, **kwargs):
        raise AssertionError("the run started unchecked")

    monkeypatch.setattr(simulation, "run", ran)
    for bad in ({"solver": {"rtol": 1e-6}}, None):
        with pytest.raises(transient.ScenarioError, match="expected a Scenario .* or a scenario file's path"):
            transient.run(bad)
    with pytest.raises(transient.TrajectoryFileError, match=r"path = 123 \(int\): expected a trajectory file's path"):
        transient.load(123)
    sc = transient.load_scenario(MODERATE)
    cases = [
        (
            dataclasses.replace(sc, solver=dataclasses.replace(sc.solver, rtol=-1)),
            r"solver\.rtol = -1.0 .*\[1e-15, 0\.1\]",
        ),
        (
            dataclasses.replace(sc, stop=dataclasses.replace(sc.stop, t_end_s=math.nan)),
            r"stop\.t_end_s' = nan must be finite",
        ),
        (dataclasses.replace(sc, output=dataclasses.replace(sc.output, samples=0)), r"output\.samples = 0 is invalid"),
        (dataclasses.replace(sc, solver=None), "solver = None: expected a transient.io.settings.SolverSettings"),
    ]
    for bad, message in cases:
        with pytest.raises(transient.ScenarioError, match=message):
            transient.run(bad, out_path=tmp_path / "x.h5")
    with pytest.raises(transient.SettingError, match="out_path = 5"):
        transient.run(sc, out_path=5)


# 15: check warns as run does; a restart file that is a killed run's partial, or another scenario's
def _restart(tmp_path, source) -> str:
    return write_scenario(
        tmp_path / f"restart_{os.path.basename(source)}.toml",
        "moderate_compliance.toml",
        initial={"kind": "restart", "restart_file": str(source)},
        output={"path": str(tmp_path / "restart.h5")},
    )


def test_15_check_warns_and_restarts_are_named(tmp_path, capsys, monkeypatch):
    winkler_at_half = write_scenario(
        tmp_path / "nu.toml",
        cylinder={"radius_m": 0.01, "density_kg_m3": 2500.0},
        liquid={"density_kg_m3": 1000.0, "viscosity_Pa_s": 1.0},
        layer={"model": "winkler", "thickness_m": 3e-5, "shear_modulus_Pa": 9e4, "poisson_ratio": 0.4999999999},
        incline={"angle_deg": 10.0},
        output={"path": str(tmp_path / "nu.h5")},
    )
    rigid = write_scenario(
        tmp_path / "rigid.toml",
        "moderate_compliance.toml",
        solver={"model": "rigid"},
        output={"path": str(tmp_path / "r.h5")},
    )
    other = write_trajectory(tmp_path / "other.h5", angle_deg=20.0)
    killed = write_trajectory(tmp_path / "killed.partial.h5", status="running", scenario_path=MODERATE)
    cases = [
        (winkler_at_half, ["at the closed-form steady state", "wall_law_error = 1 exceeds 0.05"]),
        (rigid, ["the rigid model's estimated error inf exceeds solver.accuracy = 0.001"]),
        (
            _restart(tmp_path, other),
            ["other.h5' was written by another scenario (/elsewhere/other.toml)", "angle_deg 20.0 -> 10.0"],
        ),
        (_restart(tmp_path, killed), ["killed.partial.h5' is a partial file (status 'running')", "killed"]),
    ]
    for path, fragments in cases:
        assert main(["check", path]) == 0
        out = capsys.readouterr().out
        warnings = [line for line in out.splitlines() if ": warning: " in line]
        for fragment in fragments:
            assert any(fragment in w for w in warnings), (fragment, out)
    # `run` says it of the restart file before it runs (the run itself stubbed: its warnings are the run's own)
    from transient import simulation

    def stop(*args, **kwargs):
        raise transient.ScenarioError("stopped where the run would start")

    monkeypatch.setattr(simulation, "run", stop)
    assert main(["run", "--quiet", _restart(tmp_path, killed)]) == 2
    err = capsys.readouterr().err
    assert "warning: initial.restart_file" in err and "is a partial file (status 'running')" in err, err
    assert err.index("partial file") < err.index("stopped where the run would start")


@pytest.mark.parametrize(
    "verb, flag", [("bench", "--from-json"), ("laboratory", "--from-json"), ("laboratory", "--retry")]
)
@pytest.mark.parametrize("content, why", [("{not json", "not JSON"), ('{"a": 1}', "it lacks")])
def test_a_study_result_that_is_not_one_is_named_not_a_traceback(tmp_path, capsys, verb, flag, content, why):
    """A bench.json or laboratory.json given back to its command (`--from-json`, `--retry`) that is not JSON, or
    lacks what the command reads: exit 2, naming the flag, the file and what was expected; nothing written."""
    from transient.cli import main

    bad = tmp_path / "result.json"
    bad.write_text(content)
    assert main([verb, flag, str(bad), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert flag in err and str(bad) in err and why in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result.json"]
