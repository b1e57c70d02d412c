"""A sweep that cannot start says why at once and leaves nothing on disk (issue 25, items 12 and 13): too many points
(refused from the axes' lengths, before any value, point, table or lock), a Dask scheduler where nothing listens
(refused within CONNECT_TIMEOUT_S), a start interrupted before the first row; and a file of the wrong kind (a
sweep where a scenario is expected, or the reverse) named as such, not as an unknown key."""

import os
import socket

import pytest

from tests.helpers import SCENARIOS
from transient.cli import main
from transient.sweeps import runner as sweep_runner
from transient.sweeps.spec import MAX_POINTS

BASE = os.path.join(SCENARIOS, "stiff_film.toml")


def _sweep(tmp_path, axes, name="sweep.toml", base=BASE, extra=""):
    """A sweep file writing tmp_path/out/table.h5 (its folder not created yet), and that table's path."""
    table = tmp_path / "out" / "table.h5"
    path = tmp_path / name
    path.write_text(f'base = "{base}"\n{extra}[axes]\n{axes}\n[output]\npath = "{table}"\n')
    return str(path), table


def _nothing_left(table):
    assert not table.exists()
    assert not os.path.exists(str(table) + ".lock")
    assert not table.parent.exists()  # not even the output's folder


@pytest.mark.parametrize(
    "axes, extra, fragment",
    [
        (  # 10^6 points: planned for over a minute, then a 200 MB empty table and a stale lock
            '"incline.angle_deg" = { linear = [1.0, 80.0, 1000] }\n"liquid.viscosity_Pa_s" = { log = [0.1, 10.0, 1000] }',
            "",
            "1000000 points (incline.angle_deg: 1000 x liquid.viscosity_Pa_s: 1000)",
        ),
        (  # a 10^12-point axis: MemoryError, exit 3
            '"incline.angle_deg" = { linear = [1.0, 80.0, 1000000000000] }',
            "",
            "1000000000000 points (incline.angle_deg: 1000000000000)",
        ),
        (  # zip: the common length
            '"incline.angle_deg" = { linear = [1.0, 80.0, 200000] }\n"liquid.viscosity_Pa_s" = { log = [0.1, 10.0, 200000] }',
            'combine = "zip"\n',
            "200000 points (zip of 2 axes of 200000 values)",
        ),
    ],
    ids=["product-1e6", "axis-1e12", "zip-2e5"],
)
@pytest.mark.parametrize("verb", ["sweep", "check"])
def test_too_many_points_are_refused_from_the_axes_lengths(tmp_path, capsys, axes, extra, fragment, verb):
    path, table = _sweep(tmp_path, axes, extra=extra)
    assert main([verb, path] + (["--quiet"] if verb == "sweep" else [])) == 2
    err = capsys.readouterr().err
    assert fragment in err
    assert f"allowed at most {MAX_POINTS} points in a sweep (transient.sweeps.spec.MAX_POINTS)" in err
    assert MAX_POINTS == 100_000
    _nothing_left(table)


def test_a_sweep_at_the_limit_is_allowed(tmp_path):
    """Exactly MAX_POINTS points is a valid sweep (counted, not run)."""
    from transient.sweeps import load

    axes = '"incline.angle_deg" = { linear = [1.0, 80.0, 100] }\n"liquid.viscosity_Pa_s" = { log = [0.1, 10.0, 1000] }'
    path, table = _sweep(tmp_path, axes)
    assert len(load(path).points) == MAX_POINTS
    _nothing_left(table)


def test_a_scheduler_where_nothing_listens_fails_fast_and_leaves_nothing(tmp_path, capsys, monkeypatch):
    """`--scheduler` to a closed port: a SchedulerError naming the address after CONNECT_TIMEOUT_S (a few seconds,
    not Dask's 30; 1 s here to keep the test cheap), exit 2, and no table, lock or folder."""
    assert sweep_runner.CONNECT_TIMEOUT_S <= 5
    monkeypatch.setattr(sweep_runner, "CONNECT_TIMEOUT_S", 1)
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    address = f"tcp://127.0.0.1:{port}"
    path, table = _sweep(tmp_path, '"incline.angle_deg" = [8.0, 10.0]')
    assert main(["sweep", path, "--quiet", "--scheduler", address]) == 2
    err = capsys.readouterr().err
    assert f"Dask scheduler {address!r} did not answer within 1 s" in err and "nothing was written" in err
    _nothing_left(table)


def test_a_scheduler_address_that_is_not_one_is_refused(tmp_path, capsys):
    path, table = _sweep(tmp_path, '"incline.angle_deg" = [8.0, 10.0]')
    assert main(["sweep", path, "--quiet", "--scheduler", "nonsense://host"]) == 2
    assert "Dask scheduler 'nonsense://host': not a scheduler address" in capsys.readouterr().err
    _nothing_left(table)


def test_a_start_interrupted_while_planning_leaves_no_table_and_no_lock(tmp_path, capsys, monkeypatch):
    """While the points are planned the output is locked but has no table yet; interrupted there, the sweep exits 1
    and leaves neither (the output's folder stays: the lock made it)."""
    path, table = _sweep(tmp_path, '"incline.angle_deg" = [8.0, 10.0]')
    seen = {}

    def interrupted(*args, **kwargs):
        seen.update(lock=os.path.exists(str(table) + ".lock"), table=table.exists())
        raise KeyboardInterrupt

    monkeypatch.setattr(sweep_runner, "chunks", interrupted)
    assert main(["sweep", path, "--quiet", "-j", "1"]) == 1
    assert "interrupted" in capsys.readouterr().err
    assert seen == {"lock": True, "table": False}
    assert not table.exists() and not os.path.exists(str(table) + ".lock")


def test_a_sweep_that_ends_before_its_first_row_removes_its_table(tmp_path, capsys, monkeypatch):
    """The table is created once the points are planned; a sweep interrupted before any row is written removes it
    (a later run starts afresh), and the lock is released."""
    path, table = _sweep(tmp_path, '"incline.angle_deg" = [8.0, 10.0]')
    seen = {}

    def interrupted(jobs, batch):
        seen["table"] = table.exists()
        raise KeyboardInterrupt

    monkeypatch.setattr(sweep_runner, "_run_jobs", interrupted)
    assert main(["sweep", path, "--quiet", "-j", "1"]) == 1
    capsys.readouterr()
    assert seen == {"table": True}
    assert not table.exists() and not os.path.exists(str(table) + ".lock")


@pytest.mark.parametrize("verb", ["sweep", "check"])
def test_a_sweep_whose_base_is_a_sweep_says_so(tmp_path, capsys, verb):
    inner, _ = _sweep(tmp_path, '"incline.angle_deg" = [8.0]', name="inner.toml")
    path, table = _sweep(tmp_path, '"incline.angle_deg" = [10.0]', base="inner.toml")
    assert main([verb, path]) == 2
    err = capsys.readouterr().err
    assert "sweep.toml:1: base = 'inner.toml': expected a scenario file, given a sweep file" in err
    assert "unknown key" not in err
    _nothing_left(table)


@pytest.mark.parametrize("verb", ["run", "steady"])
def test_run_and_steady_on_a_sweep_file_say_so(tmp_path, capsys, verb):
    path, table = _sweep(tmp_path, '"incline.angle_deg" = [8.0]')
    assert main([verb, path]) == 2
    err = capsys.readouterr().err
    assert f"{path}: expected a scenario file, given a sweep file (it has 'base' and an [axes] table)" in err
    assert "`transient sweep` runs a sweep" in err and "unknown key" not in err
    _nothing_left(table)


def test_a_scenario_extending_a_sweep_says_so(tmp_path, capsys):
    sweep, _ = _sweep(tmp_path, '"incline.angle_deg" = [8.0]')
    scenario = tmp_path / "scenario.toml"
    scenario.write_text(f'extends = "{sweep}"\n')
    assert main(["check", str(scenario)]) == 2
    err = capsys.readouterr().err
    assert f"{scenario}: 'extends' = {sweep!r}: expected a scenario file, given a sweep file" in err


def test_sweep_on_a_scenario_says_so(tmp_path, capsys):
    scenario = tmp_path / "scenario.toml"
    scenario.write_text(f'extends = "{BASE}"\n[incline]\nangle_deg = 7.0\n[output]\npath = "{tmp_path / "out.h5"}"\n')
    assert main(["sweep", str(scenario), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert f"{scenario}: expected a sweep file" in err and "given a scenario file" in err
    assert "unknown key" not in err and "'extends'" not in err
    assert not (tmp_path / "out.h5").exists()
