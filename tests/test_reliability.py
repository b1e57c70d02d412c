"""Issue-driven edge cases of a run: no NaN written as a success, no false failure at the end time, a refinement
pass's files named for what they are, a restart that cannot overwrite its source, a full file system."""

import contextlib
import os
import shutil
import subprocess

import jax.numpy as jnp
import numpy as np
import pytest

import transient
from transient.cli import main
from transient.integration.integrate import _read_block, integrate
from transient.integration.options import SolverOptions, StopRules
from transient.integration.outcomes import Status
from transient.io.recorders import StateRecorder

from .helpers import write_scenario
from .integration.test_integrate import Relaxation

FAST = {"samples": 30}


def test_a_run_past_its_steady_state_to_the_end_time_writes_no_nan(tmp_path, capsys):
    """The reported case: the default scene with a 300 s load ramp and end time, linear save times. BDF's step that
    landed on the end time was rescaled to the zero time left, and every later save (read off its polynomial) was
    NaN from t ~ 150 s, with status t_end and exit 0; auto's error estimate was NaN too, so it reran at n = 128.
    Now: t_end, exit 0, every saved value finite, the state at the end the direct steady state (to 1e-7: the
    relaxation's own agreement, README), and no refinement (the estimate is finite and small)."""
    path = write_scenario(
        tmp_path / "s.toml",
        "moderate_compliance.toml",
        initial={"load_ramp_s": 300.0},
        stop={"t_end_s": 300.0},
        output={"spacing": "linear"},
    )
    out = tmp_path / "o.h5"
    assert main(["run", path, "-o", str(out), "--quiet"]) == 0
    tr = transient.load(str(out))
    assert tr.status == "t_end" and tr.t[-1] == pytest.approx(300.0, rel=1e-12) and len(tr.t) == 201
    for name, values in tr.series.items():
        assert np.all(np.isfinite(values)), name
    assert tr.groups["solver"]["grid_n"] == 64
    s = tr.steady
    for k in ("u_c", "h_f", "omega"):
        assert abs(getattr(s, f"rel_diff_{k}_direct")) < 1e-7, (k, getattr(s, f"rel_diff_{k}_direct"))
    assert "nan" not in capsys.readouterr().out


def test_a_loose_tolerance_ends_at_the_end_time_not_in_underflow(tmp_path):
    """rtol = atol = 0.1 on the default scene: its last step, sized to end on the end time, ended a few ulps short
    of it, and the step left (~1e-14 s) counted as a step-size underflow at t = t_end. The end time is reached."""
    path = write_scenario(
        tmp_path / "s.toml", "moderate_compliance.toml", solver={"rtol": 0.1, "atol": 0.1}, output=FAST
    )
    out = tmp_path / "o.h5"
    assert main(["run", path, "-o", str(out), "--quiet"]) == 0
    tr = transient.load(str(out))
    assert tr.status in ("steady", "t_end") and np.all(np.isfinite(tr.h_f))


def test_a_non_finite_saved_state_ends_the_run_at_the_last_finite_one():
    """A solve whose saves turn NaN after the second: `_read_block` (every method, lone and batched) ends the run
    as non_finite there, with the saves before it and the last finite state."""
    ts = np.array([1.0, 2.0, 3.0, 4.0, 4.0])  # four saves, then t1
    ys = np.array([[1.0], [2.0], [np.nan], [np.nan], [np.nan]])
    status, saved_t, saved_y, t_end, y_end = _read_block(ts, ys, 0, (False,) * 3, 10, SolverOptions(), 0.0, [0.5])
    assert status is Status.non_finite and list(saved_t) == [1.0, 2.0] and t_end == 2.0 and y_end[0] == 2.0
    status, saved_t, _, t_end, y_end = _read_block(ts, ys * np.nan, 0, (False,) * 3, 10, SolverOptions(), 0.5, [7.0])
    assert status is Status.non_finite and len(saved_t) == 0 and (t_end, y_end[0]) == (0.5, 7.0)


def test_a_non_finite_estimate_ends_the_run_at_the_last_finite_point():
    """An observed series (here a stand-in estimate, NaN from t > 3.2) is checked like the state: the run ends as
    non_finite, the recorders get the finite points only, the outcome is the last finite state."""
    states = StateRecorder()

    def observe(ts, ys):
        return {"estimate": np.where(ts > 3.2, np.nan, 1.0)}

    o = integrate(
        Relaxation(),
        jnp.array([2.0, 0.0, 0.0]),
        np.linspace(0.5, 10.0, 20),
        SolverOptions(rtol=1e-8, atol=1e-10),
        StopRules(t_end=10.0, steady_tol=0.0),
        [states],
        block=10,
        observe=observe,
    )
    assert o.status is Status.non_finite and not o.status.succeeded
    assert states.t[-1] == 3.0 and o.t == 3.0 and abs(o.y[0] - 1.0 - np.exp(-3.0)) < 1e-7


def test_a_restart_onto_its_own_source_is_refused(tmp_path, capsys):
    """initial.restart_file equal to the output path: the source would be replaced by its continuation. Refused
    (exit 2, naming both) before any work, the source untouched."""
    first = write_scenario(tmp_path / "a.toml", "moderate_compliance.toml", output=FAST)
    src = tmp_path / "src.h5"
    assert main(["run", first, "-o", str(src), "--quiet"]) == 0
    before = src.read_bytes()
    again = write_scenario(
        tmp_path / "b.toml",
        "moderate_compliance.toml",
        initial={"kind": "restart", "restart_file": "src.h5"},
        output={**FAST, "path": str(src)},
    )
    capsys.readouterr()
    assert main(["run", again, "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "is the restart file (initial.restart_file)" in err and "src.h5" in err
    assert src.read_bytes() == before
    assert main(["run", again, "-o", str(src), "--quiet"]) == 2  # the same through -o
    with pytest.raises(transient.TransientError, match="restart file"):
        transient.run(again)
    assert src.read_bytes() == before and sorted(os.listdir(tmp_path)) == ["a.toml", "b.toml", "src.h5"]


def test_a_refinement_whose_repeat_is_interrupted_keeps_the_repeat_at_the_output_path(tmp_path):
    """grid_n = "auto" with solver.accuracy = 1e-9 (below n = 64's estimate, ~1e-6) repeats the run at n = 128; the
    repeat is signalled at its start (fault injection). The output path holds the repeat (this run's own final
    answer, interrupted), the first pass is kept beside it as <name>.n64.h5, and the note says which is which
    (it used to keep the first pass at the path as "the earlier successful" file)."""
    from transient.integration.interrupts import HOOK_VARIABLE

    path = write_scenario(
        tmp_path / "s.toml", "moderate_compliance.toml", solver={"accuracy": 1e-9, "grid_n": "auto"}, output=FAST
    )
    out = tmp_path / "o.h5"
    proc = subprocess.run(
        ["transient", "run", path, "-o", str(out), "--quiet"],
        capture_output=True,
        text=True,
        env={**os.environ, HOOK_VARIABLE: "refined-startup"},
        timeout=600,
    )
    assert proc.returncode == 1, proc.stdout + proc.stderr
    repeat, first = transient.load(str(out)), transient.load(str(tmp_path / "o.n64.h5"))
    assert repeat.status == "interrupted" and repeat.groups["solver"]["grid_n"] == 128
    assert first.status == "steady" and first.groups["solver"]["grid_n"] == 64
    assert "is the repeat at n = 128 (interrupted); the first pass at n = 64 (steady" in proc.stdout
    assert sorted(os.listdir(tmp_path)) == ["o.h5", "o.n64.h5", "s.toml"]


def test_a_successful_refinement_leaves_only_its_answer(tmp_path):
    path = write_scenario(
        tmp_path / "s.toml", "moderate_compliance.toml", solver={"accuracy": 1e-9, "grid_n": "auto"}, output=FAST
    )
    r = transient.run(path, out_path=str(tmp_path / "o.h5"))
    assert r.status == "steady" and r.setup.grid.n == 128 and r.note == ""
    assert sorted(os.listdir(tmp_path)) == ["o.h5", "s.toml"]


@contextlib.contextmanager
def _small_file_system(folder, size):
    folder.mkdir()
    try:
        subprocess.run(
            ["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(folder)], check=True, capture_output=True
        )
    except (OSError, subprocess.CalledProcessError) as e:
        pytest.skip(f"cannot mount a small tmpfs here (needs root): {e}")
    try:
        yield folder
    finally:
        subprocess.run(["umount", str(folder)], check=False)


def test_a_full_file_system_is_one_line_and_leaves_nothing(tmp_path):
    """A tmpfs of 400 KiB holds a 30-sample trajectory without the pressure but not a 200-sample one with it: the
    second run fails writing. One line naming the file and "no space left", exit 2, no partial file or lock
    left, and the good file already at the output path untouched (it used to be h5py tracebacks, exit 3)."""
    with _small_file_system(tmp_path / "small", "400k") as small:
        good = write_scenario(
            tmp_path / "good.toml", "moderate_compliance.toml", output={**FAST, "save_pressure": False}
        )
        target = small / "o.h5"
        assert main(["run", good, "-o", str(target), "--quiet"]) == 0
        before = target.read_bytes()
        big = write_scenario(tmp_path / "big.toml", "moderate_compliance.toml", output={"samples": 400})
        proc = subprocess.run(["transient", "run", big, "-o", str(target), "--quiet"], capture_output=True, text=True)
        assert proc.returncode == 2, proc.stdout + proc.stderr
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and "no space left" in lines[0] and "o.partial.h5" in lines[0], proc.stderr
        assert os.listdir(small) == ["o.h5"] and target.read_bytes() == before
        shutil.copy(target, tmp_path / "kept.h5")
    assert transient.load(str(tmp_path / "kept.h5")).status == "steady"
