"""SIGINT at every stage of a run ends it as interrupted, exit 1, with a valid file."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from transient.integration.interrupts import HOOK_VARIABLE
from transient.io import storage

from ..helpers import SCENARIOS, write_scenario


def _signalled(args: list[str], stage: str) -> tuple[subprocess.CompletedProcess, str]:
    """`transient ARGS` with the process signalling itself at `stage` (`interrupts.HOOK_VARIABLE`: "name" sends
    SIGINT, "name:SIGTERM" SIGTERM): the finished process and the signal's name, once its exit code (1, or 143 for
    SIGTERM) and the absence of a traceback are asserted."""
    proc = subprocess.run(
        [sys.executable, "-m", "transient.cli", *args],
        capture_output=True,
        env={**os.environ, HOOK_VARIABLE: stage},
        text=True,
        timeout=600,
    )
    signal_name = stage.partition(":")[2] or "SIGINT"
    assert proc.returncode == (143 if signal_name == "SIGTERM" else 1), proc.stdout + proc.stderr
    assert "Traceback" not in proc.stderr
    return proc, signal_name


def test_sigint_leaves_valid_file(tmp_path):
    path = write_scenario(
        tmp_path / "s.toml",
        "moderate_compliance.toml",
        stop={"t_end_gap_times": 1e4, "steady_tol": 1e-30},
        output={"samples": 200000, "spacing": "linear"},
        solver={"rtol": 1e-11},  # many more steps than at the default rtol: the run goes on well past the signal
    )
    out = tmp_path / "o.h5"
    env = {**os.environ, "HDF5_USE_FILE_LOCKING": "FALSE"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "transient.cli", "run", path, "-o", str(out)],
        stderr=subprocess.PIPE,
        stdout=subprocess.PIPE,
        env=env,
        text=True,
    )
    shown = ""
    deadline = time.time() + 300
    # the first redraw of the progress bar with a state: a block is recorded and the integration goes on (after three,
    # a run on one XLA thread had sometimes finished before the signal and exited 0)
    while shown.count("h_f =") < 1 and time.time() < deadline:
        ch = proc.stderr.read(1)
        if not ch:
            break
        shown += ch
    proc.send_signal(signal.SIGINT)
    stdout, _ = proc.communicate(timeout=120)
    assert proc.returncode == 1
    assert "interrupted" in stdout
    tr = storage.load(str(out))
    assert tr.status == "interrupted"
    assert len(tr.t) > 1 and np.all(np.isfinite(tr.h_f))


@pytest.mark.parametrize(
    "stage, samples",
    [
        ("jax", 0),
        ("startup", 1),
        ("compile", 1),
        ("block", 11),
        ("finish", None),
        ("jax:SIGTERM", 0),
        ("block:SIGTERM", 11),
    ],
)
def test_a_signal_at_each_stage_ends_interrupted_with_a_valid_file(tmp_path, stage, samples):
    """The process signals itself at a chosen stage (`transient.integration.interrupts.stage`), so the test does
    not depend on timing: JAX just loaded (the signal lands inside a garbage-collector callback, where a
    KeyboardInterrupt is lost: the run used to go on to the end and exit 0), start-up done, integrator compiled,
    first block recorded, integration finished. SIGTERM as SIGINT, with exit 143; the lock released."""
    path = write_scenario(tmp_path / "s.toml", "moderate_compliance.toml", output={"samples": 40})
    out = tmp_path / "o.h5"
    proc, signal_name = _signalled(["run", path, "-o", str(out), "--quiet"], stage)
    if samples == 0:  # before the run began: it ends there, and writes nothing
        assert f"transient run: interrupted by {signal_name}" in proc.stderr
        assert os.listdir(tmp_path) == ["s.toml"]
        return
    assert "status: interrupted" in proc.stdout
    assert sorted(os.listdir(tmp_path)) == ["o.h5", "s.toml"]  # no lock, no partial file
    tr = storage.load(str(out))
    assert tr.status == "interrupted" and tr.attrs["message"] == f"interrupted by {signal_name}"
    assert np.all(np.isfinite(tr.h_f)) and np.all(np.isfinite(tr.u_c))
    if samples is None:  # interrupted while writing the end: everything computed is kept
        assert len(tr.t) > 11
    else:
        assert len(tr.t) == samples


@pytest.mark.parametrize("stage", ["report", "report:SIGTERM"])
def test_a_signal_after_the_run_ended_keeps_its_result_and_says_so(tmp_path, stage):
    """A signal once the run has ended and its report is printed (the steady cross-check done): the file keeps the
    run's own outcome, whole, and the command names the signal and what it kept, exit 1 or 143. Before, it exited 1
    with no word after a report that read as a success."""
    path = write_scenario(tmp_path / "s.toml", "moderate_compliance.toml", output={"samples": 40})
    out = tmp_path / "o.h5"
    proc, signal_name = _signalled(["run", path, "-o", str(out), "--quiet"], stage)
    assert f"transient run: interrupted by {signal_name} after {path} ended steady (its result is kept)" in proc.stderr
    tr = storage.load(str(out))
    assert tr.status == "steady" and len(tr.t) > 11 and np.all(np.isfinite(tr.h_f))


@pytest.mark.parametrize("stage", ["newton", "newton:SIGTERM", "jax"])
def test_a_signal_during_a_steady_solve_ends_it_with_its_name(tmp_path, stage):
    """`transient steady` defers SIGINT and SIGTERM as `run` does, and every Newton iterate of its direct solves
    honours the request: the command ends at the next iterate with the signal's name and exit 1 (SIGINT) or 143
    (SIGTERM), printing no steady state. Before, a SIGINT during the solve (or inside a JAX callback) was lost and the
    command went on to exit 0."""
    path = write_scenario(tmp_path / "s.toml", "moderate_compliance.toml")
    proc, signal_name = _signalled(["steady", path], stage)
    assert f"transient steady: interrupted by {signal_name}" in proc.stderr
    assert "buoyancy-driven steady state" not in proc.stdout


@pytest.mark.parametrize("stage", ["newton", "newton:SIGTERM"])
def test_a_signal_during_a_fit_ends_it_with_its_name_and_writes_nothing(tmp_path, stage):
    """`transient fit` defers SIGINT and SIGTERM as `steady` does: the signal at a Newton iterate of a row's solve ends
    the fit there, exit 1 or 143, naming it, with no record written. Before, a SIGINT was lost and the fit went on to
    write its record and exit 0."""
    data = tmp_path / "d.csv"
    data.write_text("incline.angle_deg,u_c_m_s\n5,5e-4\n10,1e-3\n")
    out = tmp_path / "fit.json"
    scenario = os.path.join(SCENARIOS, "moderate_compliance.toml")
    args = ["fit", str(data), "--scenario", scenario, "--free", "liquid.viscosity_Pa_s", "-o", str(out)]
    proc, signal_name = _signalled(args, stage)
    assert f"transient fit: interrupted by {signal_name}" in proc.stderr
    assert not out.exists() and proc.stdout == ""
