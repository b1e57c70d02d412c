"""transient: time-dependent soft lubrication of a cylinder sliding down a soft-coated incline.

The public API (imported on first use, so `import transient` loads neither JAX nor h5py):

- `load_scenario(path)` -> `Scenario` (validated parameters and typed run settings)
- `run(scenario_or_path, out_path=None, quiet=True)` -> `RunResult` (integrates, writes HDF5)
- `load(path)` -> `Trajectory` (an HDF5 trajectory read back)
- `steady(scenario_or_path)` -> `SteadyState`, or `Relaxed` where the direct solve failed and the scenario's run
  relaxed instead (what `transient steady` does)
- `steady_state(parameters)`, `sliding_coefficients(Lambda)`: the direct steady solves
- `load_sweep(path)` -> `SweepResult` (a sweep's table: `columns`, `to_xarray()`)
- `Parameters` and its parts, `closed_forms`, and the error types of `transient.errors`
- the result types `Scenario`, `RunResult` (its `steady`: `SteadySummary`, its `solver`: `SolverStats`), `Trajectory`,
  `SweepResult`
- `fit(data, scenario, free)` -> `FitResult`: free scenario keys fitted to measured steady states (`transient.fitting`)
- `configure()`: this process's XLA threads and compilation cache (`transient.process`; the command calls it)
"""

from importlib.metadata import PackageNotFoundError as _NotInstalled
from importlib.metadata import version as _version

from ._lazy import exports as _exports
from .errors import (
    NonConvergence,
    NoSteadyState,
    ParameterError,
    ScenarioError,
    SettingError,
    TrajectoryFileError,
    TransientError,
)

try:
    __version__ = _version("transient")
except _NotInstalled:  # pragma: no cover - a source tree that was never installed
    __version__ = "0+unknown"


def _is_path(value) -> bool:
    return isinstance(value, str) or hasattr(value, "__fspath__")


def load_scenario(path: str):
    """Read and validate a scenario file: `Scenario` with `parameters`, `initial`, `scene`, `solver`, `stop`, `output`."""
    from .io.scenario import load as _load

    if not _is_path(path):
        raise ScenarioError(
            f"path = {path!r} ({type(path).__name__}): expected a scenario file's path (str or os.PathLike)"
        )
    return _load(str(path))


def load(path: str):
    """Read an HDF5 trajectory written by `run`; raises `TrajectoryFileError` with the reason if it cannot."""
    from .io.storage import load as _load

    if not _is_path(path):
        raise TrajectoryFileError(
            f"path = {path!r} ({type(path).__name__}): expected a trajectory file's path (str or os.PathLike)"
        )
    return _load(str(path))


def run(scenario, out_path: str | None = None, quiet: bool = True):
    """Integrate a scenario (a `Scenario` or a path to its TOML file), writing its trajectory to HDF5. A `Scenario`
    is checked first as its file was (`transient.io.scenario.validate`): one changed in code with
    `dataclasses.replace` is held to the same keys and ranges; a bad one raises `ScenarioError`."""
    from .io.scenario import validate

    if out_path is not None and not _is_path(out_path):
        raise SettingError("out_path", out_path, "None or a file path (str or os.PathLike)")
    scenario = load_scenario(scenario) if _is_path(scenario) else validate(scenario)
    from .simulation import run as _run

    result = _run(scenario, out_path=None if out_path is None else str(out_path), quiet=quiet)
    result.warnings[:0] = result.setup.plan.notices  # what the CLI says before a run (a restart file's state)
    return result


def steady(scenario):
    """The steady state of a scenario (a `Scenario` or a path to its TOML file): the direct solve, a `SteadyState`;
    or, where it fails for a compliant layer whose steady state carries the loads, the relaxation of its run to its
    steady stop (no file) and Newton from the relaxed film, a `Relaxed` (`succeeded`, `run`, `root`, `as_dict()`).
    `NoSteadyState` or `NonConvergence` where neither gives one."""
    from .io.scenario import validate

    scenario = load_scenario(scenario) if _is_path(scenario) else validate(scenario)
    from .simulation import steady as _steady

    return _steady(scenario)


__all__ = [
    "Cylinder",
    "FitResult",
    "Relaxed",
    "RunResult",
    "Scenario",
    "SweepResult",
    "Trajectory",
    "configure",
    "Incline",
    "Layer",
    "Liquid",
    "NoSteadyState",
    "NonConvergence",
    "ParameterError",
    "Parameters",
    "ScenarioError",
    "SettingError",
    "SlidingSolution",
    "SolverStats",
    "SteadyState",
    "SteadySummary",
    "TrajectoryFileError",
    "TransientError",
    "__version__",
    "closed_forms",
    "fit",
    "load",
    "load_scenario",
    "load_sweep",
    "run",
    "sliding_coefficients",
    "steady",
    "steady_state",
]
__getattr__, __dir__ = _exports(
    __name__,
    {
        "FitResult": ".fitting",
        "fit": ".fitting",
        "Relaxed": ".simulation",
        "RunResult": ".simulation",
        "Scenario": ".io.scenario",
        "SolverStats": ".io.records",
        "SteadySummary": ".io.records",
        "SweepResult": ".sweeps.table",
        "Trajectory": ".io.storage",
        "configure": ".process",
        "Cylinder": ".physics.params",
        "Incline": ".physics.params",
        "Layer": ".physics.params",
        "Liquid": ".physics.params",
        "Parameters": ".physics.params",
        "closed_forms": ".physics.closed_forms",
        "SlidingSolution": ".models.steady",
        "SteadyState": ".models.steady",
        "sliding_coefficients": ".models.steady",
        "steady_state": ".models.steady",
        "load_sweep": ".sweeps.table",
    },
)
