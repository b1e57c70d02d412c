"""Output safety: a good trajectory is never destroyed by a worse run, one writer per path, refused paths."""

import json
import os
import shutil
import socket
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

import transient
from transient.cli import main
from transient.integration.interrupts import HOOK_VARIABLE
from transient.io.output import OutputBusy, OutputError, OutputLock, check_output_path

from ..helpers import write_scenario

FAST = {"samples": 40}


def _cli(*args, env=None, timeout=600):
    return subprocess.run(
        [sys.executable, "-m", "transient.cli", *args],
        capture_output=True,
        text=True,
        env={**os.environ, **(env or {})},
        timeout=timeout,
    )


@pytest.fixture(scope="module")
def good(tmp_path_factory):
    """A scenario and the successful (steady) trajectory it wrote, copied fresh for each test."""
    d = tmp_path_factory.mktemp("good")
    path = write_scenario(d / "s.toml", "moderate_compliance.toml", output=FAST)
    out = d / "o.h5"
    assert main(["run", path, "-o", str(out), "--quiet"]) == 0
    return path, str(out)


def _fresh(good, tmp_path):
    path, out = good
    target = tmp_path / "o.h5"
    shutil.copy(out, target)
    return path, str(target), transient.load(str(target))


def _same(a, b):
    assert a.status == b.status and len(a.t) == len(b.t)
    np.testing.assert_array_equal(a.h_f, b.h_f)


def test_interrupted_rerun_keeps_the_good_file(good, tmp_path):
    path, target, before = _fresh(good, tmp_path)
    proc = _cli("run", path, "-o", target, "--quiet", env={HOOK_VARIABLE: "block"})
    assert proc.returncode == 1 and "interrupted" in proc.stdout
    _same(transient.load(target), before)  # the steady trajectory is intact
    kept = tmp_path / "o.interrupted.h5"
    assert str(kept) in proc.stdout and transient.load(str(kept)).status == "interrupted"
    assert not os.path.exists(tmp_path / "o.partial.h5") and not os.path.exists(target + ".lock")


def test_replace_lets_an_interrupted_run_overwrite(good, tmp_path):
    path, target, _ = _fresh(good, tmp_path)
    proc = _cli("run", path, "-o", target, "--quiet", "--replace", env={HOOK_VARIABLE: "block"})
    assert proc.returncode == 1
    assert transient.load(target).status == "interrupted"


def test_interrupted_run_without_earlier_file_writes_the_target(good, tmp_path):
    path, _ = good
    target = tmp_path / "new.h5"
    proc = _cli("run", path, "-o", str(target), "--quiet", env={HOOK_VARIABLE: "block"})
    assert proc.returncode == 1 and transient.load(str(target)).status == "interrupted"


def test_start_up_failure_keeps_the_good_file(good, tmp_path):
    """A run that fails while it is set up (here: a restart file that is not a trajectory) leaves the target alone."""
    _, target, before = _fresh(good, tmp_path)
    bad_restart = tmp_path / "not_a_trajectory.h5"
    bad_restart.write_bytes(b"")
    path = write_scenario(
        tmp_path / "r.toml",
        "moderate_compliance.toml",
        initial={"kind": "restart", "restart_file": str(bad_restart)},
        output=FAST,
    )
    proc = _cli("run", path, "-o", target, "--quiet")
    assert proc.returncode == 2 and "initial.restart_file" in proc.stderr and "Traceback" not in proc.stderr
    _same(transient.load(target), before)


def test_a_second_writer_is_refused_naming_the_holder(good, tmp_path):
    """Two real processes: this one holds the output's lock, `transient run` on the same path is refused (exit 2,
    the holder's pid named) and the file is untouched."""
    path, target, before = _fresh(good, tmp_path)
    with OutputLock(target):
        proc = _cli("run", path, "-o", target, "--quiet")
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert f"pid {os.getpid()}" in proc.stderr and "Traceback" not in proc.stderr
    _same(transient.load(target), before)


def test_two_cli_runs_on_one_path(good, tmp_path):
    """Two `transient run` processes on one path: the second is refused while the first runs; the first ends
    normally (here: interrupted on purpose once the second has been refused) and leaves an intact file."""
    path, _ = good
    long = write_scenario(
        tmp_path / "long.toml",
        "moderate_compliance.toml",
        stop={"t_end_gap_times": 1e4, "steady_tol": 1e-30},
        output={"samples": 100000, "spacing": "linear"},
    )
    target = str(tmp_path / "shared.h5")
    first = subprocess.Popen(
        [sys.executable, "-m", "transient.cli", "run", long, "-o", target, "--quiet"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.time() + 300
        while not os.path.exists(target + ".lock") and time.time() < deadline and first.poll() is None:
            time.sleep(0.05)
        second = _cli("run", path, "-o", target, "--quiet")
        assert second.returncode == 2 and f"pid {first.pid}" in second.stderr, second.stderr
    finally:
        first.send_signal(2)  # SIGINT
        out, err = first.communicate(timeout=300)
    assert first.returncode == 1 and "interrupted" in out, out + err
    assert transient.load(target).status == "interrupted"


def test_a_stale_lock_is_taken_over(good, tmp_path):
    path, target, _ = _fresh(good, tmp_path)
    with open(target + ".lock", "w") as f:  # a holder that no longer exists on this host
        json.dump({"pid": 999999999, "host": socket.gethostname(), "command": "old", "since": "earlier"}, f)
    assert main(["run", path, "-o", target, "--quiet"]) == 0
    assert not os.path.exists(target + ".lock")


def test_output_pointing_at_the_scenario_is_refused(tmp_path, capsys):
    path = write_scenario(tmp_path / "s.toml", "moderate_compliance.toml", output=FAST)
    text = open(path).read()
    for verb in ("run", "check"):
        args = [verb, path, "-o", path] if verb == "run" else [verb, path]
        if verb == "check":  # output.path in the file itself pointing at the file
            with open(path, "a") as f:
                f.write(f'path = "{path}"\n')
            text = open(path).read()
        assert main(args) == 2
        err = capsys.readouterr().err
        assert "is the scenario file" in err and "Traceback" not in err
        assert open(path).read() == text


def test_same_named_scenarios_are_refused_before_running(tmp_path, capsys):
    paths = []
    for d in ("d1", "d2"):
        (tmp_path / d).mkdir()
        paths.append(
            write_scenario(
                tmp_path / d / "same.toml",
                "moderate_compliance.toml",
                output={**FAST, "path": str(tmp_path / "same.h5")},
            )
        )
    assert main(["run", *paths, "--quiet"]) == 2
    err = capsys.readouterr().err
    assert paths[0] in err and paths[1] in err and "would both write" in err
    assert not os.path.exists(tmp_path / "same.h5")


@pytest.mark.parametrize("kind", ["empty", "folder", "under_a_file", "long_name", "read_only", "not_hdf5"])
def test_unwritable_output_paths_are_refused_before_any_work(tmp_path, kind):
    (tmp_path / "file").write_text("x")
    (tmp_path / "notes.txt").write_text("keep me")
    ro = tmp_path / "ro"
    ro.mkdir()
    path = {
        "empty": "",
        "folder": str(tmp_path),
        "under_a_file": str(tmp_path / "file" / "o.h5"),
        "long_name": str(tmp_path / ("x" * 250 + ".h5")),
        "read_only": "/proc/o.h5",
        "not_hdf5": str(tmp_path / "notes.txt"),
    }[kind]
    with pytest.raises(OutputError):
        check_output_path(path)
    scen = write_scenario(tmp_path / "s.toml", "moderate_compliance.toml", output=FAST)
    assert main(["run", scen, "-o", path, "--quiet"]) == 2
    assert (tmp_path / "notes.txt").read_text() == "keep me"


def test_lock_is_exclusive_within_a_process(tmp_path):
    target = str(tmp_path / "o.h5")
    with OutputLock(target), pytest.raises(OutputBusy):
        OutputLock(target).acquire()
    assert not os.path.exists(target + ".lock")
    with h5py.File(target, "w"):
        pass
    assert check_output_path(target) == target  # an existing HDF5 file may be replaced (by a good run)


def test_a_json_record_is_replaced_whole_or_not_at_all(tmp_path):
    """`write_json`: the record appears whole; a value that cannot be written (mid-dump) leaves the earlier record
    as it was and no temporary file beside it."""
    from transient.io.output import write_json

    path = tmp_path / "fit.json"
    write_json(str(path), {"a": [1, 2]}, indent=1)
    assert json.loads(path.read_text()) == {"a": [1, 2]}
    with pytest.raises(TypeError):
        write_json(str(path), {"a": [1, 2], "b": object()})
    assert json.loads(path.read_text()) == {"a": [1, 2]}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fit.json"]
