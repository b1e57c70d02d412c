"""Sweeps: the same numbers as separate runs (in this process and on a Dask LocalCluster), resuming without
recomputing, a failing point recorded while the rest go on, a second writer refused, sweep files checked."""

import os

import h5py
import numpy as np
import pytest

import transient
from tests.helpers import SCENARIOS, write_scenario
from transient.cli import main
from transient.errors import ScenarioError
from transient.io.output import OutputBusy, OutputLock
from transient.sweeps import load, load_sweep, run_sweep
from transient.sweeps import runner as sweep_runner

ANGLES = [4.0, 6.0, 8.0, 10.0, 12.0, 14.0, 16.0, 18.0]


def _sweep_file(tmp_path, base, angles, name="sweep.toml", extra=""):
    path = tmp_path / name
    path.write_text(
        f'base = "{base}"\n[axes]\n"incline.angle_deg" = {angles!r}\n{extra}[output]\npath = "{tmp_path / "table.h5"}"\n'
    )
    return str(path)


@pytest.fixture
def fast_base(tmp_path):
    """The default scenario with 20 saved samples (the steady state is the same)."""
    return write_scenario(tmp_path / "base.toml", extends="moderate_compliance.toml", output={"samples": 20})


def _separate(tmp_path, base, angles):
    out = []
    for i, a in enumerate(angles):
        path = write_scenario(
            tmp_path / f"single_{i}.toml",
            extends=base,
            incline={"angle_deg": a},
            output={"path": str(tmp_path / "s.h5")},
        )
        out.append(transient.run(path).steady)
    return out


def test_eight_angles_match_eight_separate_runs_and_a_local_cluster(tmp_path, fast_base):
    """Point by point the sweep's steady outputs equal separate `transient.run` calls, in this process and on a
    LocalCluster of 2 worker processes.

    Point by point (--batch 1) the programs and the arithmetic are those of the separate runs: 1e-12 (checked on
    three of the points, first, middle and last but one; the eight share one program). Batched (the default), the
    points step together in one vmapped program whose arithmetic differs from a lone run's in round-off; the
    adaptive steps then differ slightly, and each final state is one on which the steady test (relative gap rate
    below 1e-8 per gap time) passed. Two such states agree to about that tolerance, so rtol = 1e-8 against the
    point-by-point sweep (measured: at most 3e-9). The cluster runs the same chunks with the same programs: 1e-12."""
    sweep = load(_sweep_file(tmp_path, fast_base, ANGLES))
    table = load_sweep(run_sweep(sweep))
    assert list(table.columns["status"]) == ["steady"] * 8
    assert list(table.columns["model"]) == ["full"] * 8
    np.testing.assert_array_equal(table.columns["incline.angle_deg"], ANGLES)
    checked = [0, 3, 6]
    single = _separate(tmp_path, fast_base, [ANGLES[i] for i in checked])
    alone = load_sweep(run_sweep(sweep, batch=1, out_path=str(tmp_path / "alone.h5")))
    for k in ("u_c", "h_f", "h_min", "omega"):
        np.testing.assert_allclose(alone.columns[k][checked], [getattr(s, k) for s in single], rtol=1e-12, atol=0)
        np.testing.assert_allclose(table.columns[k], alone.columns[k], rtol=1e-8, atol=0)
    dask_path = str(tmp_path / "dask.h5")
    on_cluster = load_sweep(run_sweep(sweep, workers=2, dask=True, out_path=dask_path))
    for k in ("u_c", "h_f", "h_min", "omega"):
        np.testing.assert_allclose(on_cluster.columns[k], table.columns[k], rtol=1e-12, atol=0)
    ds = table.to_xarray()
    assert ds["u_c"].dims == ("incline.angle_deg",) and ds["u_c"].attrs["units"] == "m/s"


def test_batch_members_stop_each_by_their_own_rule(tmp_path, fast_base):
    """In one batch, two points reach the steady state while the middle one is stopped at its end time (1 s, before
    it settles); the steady ones hand their slots to it. Each ends as its separate run does, with the same saved
    trajectory (rtol 1e-8, as above)."""
    path = tmp_path / "zip.toml"
    path.write_text(
        f'base = "{fast_base}"\ncombine = "zip"\n[axes]\n"incline.angle_deg" = [10.0, 12.0, 14.0]\n'
        f'"stop.t_end_s" = [1000.0, 1.0, 1000.0]\n[keep]\ntrajectories = true\n[output]\npath = "{tmp_path / "z.h5"}"\n'
    )
    table = load_sweep(run_sweep(load(str(path))))
    assert list(table.columns["status"]) == ["steady", "t_end", "steady"]
    for i, (angle, t_end) in enumerate([(10.0, 1000.0), (12.0, 1.0), (14.0, 1000.0)]):
        single = write_scenario(
            tmp_path / f"z{i}.toml",
            extends=fast_base,
            incline={"angle_deg": angle},
            stop={"t_end_s": t_end},
            output={"path": str(tmp_path / "zs.h5")},
        )
        r = transient.run(single)
        trajectory = table.trajectories[i]
        for k in ("h_f", "u_c", "omega"):
            assert len(trajectory[k]) == len(r.series[k])
            np.testing.assert_allclose(trajectory[k], r.series[k], rtol=1e-8, atol=0)


def test_interrupted_sweep_resumes_and_computes_each_point_once(tmp_path, monkeypatch):
    """The second chunk's run is interrupted (KeyboardInterrupt); run again, the sweep computes only the points not
    in its table: every point is run exactly once overall, and the table is complete. A table begun before one of
    the columns existed (here h_min, removed between the two) resumes without it."""
    sweep = load(_sweep_file(tmp_path, os.path.join(SCENARIOS, "stiff_film.toml"), [8.0, 10.0, 12.0, 14.0, 16.0]))
    calls = []
    real = sweep_runner.run_chunk

    def counting(jobs, batch):
        if len(calls) == 2 and "interrupted" not in calls:
            calls.append("interrupted")
            raise KeyboardInterrupt
        calls.extend(job[2] for job in jobs)
        return real(jobs, batch)

    monkeypatch.setattr(sweep_runner, "run_chunk", counting)
    with pytest.raises(KeyboardInterrupt):
        run_sweep(sweep, workers=1, batch=2)  # chunks [0, 1], [2, 3], [4], here (the patch is in this process)
    partial = load_sweep(sweep.out_path)
    assert [bool(s) for s in partial.columns["status"]] == [True, True, False, False, False]
    with h5py.File(sweep.out_path, "a") as f:  # as a table begun before the column h_min existed
        del f["points/h_min"]
    run_sweep(sweep, workers=1, batch=2)  # the lock was released; resume
    ran = [c for c in calls if c != "interrupted"]
    assert sorted(ran) == [0, 1, 2, 3, 4]  # each once
    table = load_sweep(sweep.out_path)
    assert list(table.columns["status"]) == ["steady"] * 5
    assert list(table.columns["model"]) == ["reduced"] * 5
    assert "h_min" not in table.columns and np.all(np.isfinite(table.columns["h_f"]))


def test_a_failing_point_is_recorded_and_the_rest_go_on(tmp_path, capsys):
    path = _sweep_file(tmp_path, os.path.join(SCENARIOS, "stiff_film.toml"), [10.0, 95.0, 12.0])
    assert main(["sweep", path, "--quiet"]) == 1
    out = capsys.readouterr().out
    assert "3 points, 2 with a result, 1 failed" in out
    table = load_sweep(str(tmp_path / "table.h5"))
    assert list(table.columns["status"]) == ["steady", "failed", "steady"]
    assert "angle_deg" in table.columns["message"][1] and "95" in table.columns["message"][1]
    assert table.columns["attempts"][1] == 2  # retried once
    assert np.isnan(table.columns["u_c"][1]) and np.isfinite(table.columns["u_c"][0])


def test_a_second_writer_is_refused_and_another_sweeps_table_is_not_mixed(tmp_path):
    sweep = load(_sweep_file(tmp_path, os.path.join(SCENARIOS, "stiff_film.toml"), [10.0]))
    with OutputLock(sweep.out_path), pytest.raises(OutputBusy):
        run_sweep(sweep)
    run_sweep(sweep)
    other = load(_sweep_file(tmp_path, os.path.join(SCENARIOS, "stiff_film.toml"), [11.0], name="other.toml"))
    with pytest.raises(transient.TrajectoryFileError, match="holds another sweep"):
        run_sweep(other)


@pytest.mark.parametrize(
    "axes, fragment",
    [
        ('"incline.slope" = [1.0]', "axis 'incline.slope' is not a scenario key"),
        ('"incline.angle_deg" = { log = [0.0, 10.0, 3] }', "positive ends"),
        ('"output.path" = ["a.h5"]', "the output section is the sweep's"),
    ],
)
def test_check_names_the_bad_axis(tmp_path, axes, fragment, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(f'base = "{os.path.join(SCENARIOS, "moderate_compliance.toml")}"\n[axes]\n{axes}\n')
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert fragment in err and "bad.toml:3" in err


def test_check_plans_every_point(tmp_path, capsys):
    path = _sweep_file(tmp_path, os.path.join(SCENARIOS, "moderate_compliance.toml"), [10.0, 95.0])
    assert main(["check", path]) == 2
    err = capsys.readouterr().err  # the point and its reason, checked in memory (no temporary file to name)
    assert (
        "point 1 {'incline.angle_deg': 95.0}: 'incline.angle_deg' (angle_deg) = 95.0 is invalid: allowed (0, 90)" in err
    )
    with pytest.raises(ScenarioError, match="combine = 'zip' needs axes of one length"):
        p = tmp_path / "zip.toml"
        p.write_text(
            f'base = "{os.path.join(SCENARIOS, "moderate_compliance.toml")}"\ncombine = "zip"\n[axes]\n'
            '"incline.angle_deg" = [5.0, 10.0]\n"liquid.viscosity_Pa_s" = [1.0]\n'
        )
        load(str(p))


def test_points_that_differ_only_in_values_share_their_programs(tmp_path):
    """A second batch of other angles (same model, grid and number of samples) compiles nothing: every program it
    needs is found in the process's table of compiled programs (`transient._jax`), none is added."""
    from transient import _jax
    from transient.io.scenario import load as load_scenario
    from transient.simulation import run_batch

    def scenarios(angles):
        return [
            load_scenario(
                write_scenario(
                    tmp_path / f"p{a}.toml",
                    extends=os.path.join(SCENARIOS, "stiff_film.toml"),
                    incline={"angle_deg": a},
                    output={"path": str(tmp_path / "p.h5")},
                )
            )
            for a in angles
        ]

    first = run_batch(scenarios([8.0, 9.0]))
    programs = set(_jax._AOT)
    second = run_batch(scenarios([11.0, 13.0]))
    assert set(_jax._AOT) == programs
    assert [str(r.status) for r in first + second] == ["steady"] * 4
    assert len({r.steady.u_c for r in first + second}) == 4  # four different points were run
