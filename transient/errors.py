"""Every error the package raises on purpose: one family, each naming what was wrong and what is allowed."""

from __future__ import annotations

import math


class TransientError(Exception):
    """Base of the package's errors (the CLI maps each family to an exit code)."""


class ParameterError(TransientError, ValueError):
    """A physical input outside its allowed range; names the field, the value and the range."""

    def __init__(self, field: str, value, allowed: str):
        self.field, self.value, self.allowed = field, value, allowed
        super().__init__(f"{field} = {value!r} is invalid: allowed {allowed}")


class SettingError(TransientError, ValueError):
    """A run setting (scenario key) outside its allowed values; names the key, the value and what is allowed.

    `key` is the scenario key as the user writes it (`solver.rtol`); `value` None means "missing" or
    "inconsistent", and the message then says why."""

    def __init__(self, key: str, value, allowed: str, message: str | None = None):
        self.key, self.value, self.allowed = key, value, allowed
        super().__init__(message or f"{key} = {value!r} is invalid: allowed {allowed}")


class ScenarioError(TransientError, ValueError):
    """A bad scenario file: says which file, key and line, and what is allowed."""


class TrajectoryFileError(TransientError, RuntimeError):
    """A trajectory file that cannot be read: missing, truncated, or of an unknown format version."""


class SchedulerError(TransientError, ValueError):
    """A Dask scheduler address (`transient sweep --scheduler`) where no scheduler answers, or not an address."""


class NonConvergence(TransientError, RuntimeError):
    """A steady solve that did not converge; `iterations` and `residual` say how far it got."""

    def __init__(self, what: str, iterations: int, residual: float):
        self.iterations, self.residual = iterations, residual
        super().__init__(f"{what}: Newton did not converge in {iterations} iterations (residual {residual:.3e})")


class Unresolved(NonConvergence):
    """A steady solve that converged on every grid it tried, the finest of which still does not resolve it."""

    def __init__(self, what: str, n: int, estimate: float | None, limit: float, step: str = "grid"):
        self.iterations, self.residual = 0, math.inf if estimate is None else estimate
        change = (
            f"started at n = {n}, the finest allowed, with no coarser {step} to compare it with"
            if estimate is None
            else f"u_c, h_f or Omega still changed by {estimate:.2g} (relative) from the previous {step} at n = {n}, "
            f"the finest tried (allowed {limit:g})"
        )
        TransientError.__init__(self, f"{what}: not resolved: {change}; `transient run` relaxes to it")


class Unsampled(NonConvergence):
    """A steady solve whose wall law's operator would need more samples of the pressure than allowed."""

    def __init__(self, what: str):
        self.iterations, self.residual = 0, float("inf")
        TransientError.__init__(self, what)


class NotSolved(NonConvergence):
    """Every direct steady solver tried failed: `failures` holds (solver, exception) for each, in the order tried."""

    def __init__(self, failures: list):
        self.failures = failures
        self.iterations = max((getattr(e, "iterations", 0) for _, e in failures), default=0)
        self.residual = min((getattr(e, "residual", float("inf")) for _, e in failures), default=float("inf"))
        TransientError.__init__(self, "; ".join(f"in {name}: {e}" for name, e in failures))


class NoSteadyState(TransientError, ValueError):
    """No buoyancy-driven steady state with h_f > 0 in the solver's compliance range."""


class NotDifferentiable(TransientError, ValueError):
    """A steady state whose solve kept no residual to differentiate (`fitting.sensitivity`)."""


class FitError(TransientError, ValueError):
    """A fit that cannot start: bad data (naming the row and column), a free key that is not a number."""


class FitFailed(TransientError, RuntimeError):
    """A fit whose model failed: a row with no steady state at an iterate, in every start (or a synthetic data set's
    run that ended before its last sample)."""


def check_range(
    key: str,
    value,
    lo: float = 0.0,
    hi: float = float("inf"),
    *,
    closed_lo: bool = False,
    closed_hi: bool = True,
    units: str = "",
    error: type = SettingError,
):
    """`value` if lo < value <= hi (brackets per closed_lo/closed_hi), else `error(key, value, allowed)`: a
    SettingError naming the scenario key, or (error=ParameterError) naming the physical field. The one range
    check of every scenario value."""
    ok_lo = value >= lo if closed_lo else value > lo
    ok_hi = value <= hi if closed_hi else value < hi
    if not (ok_lo and ok_hi):
        close = "]" if closed_hi and hi != float("inf") else ")"
        allowed = f"{'[' if closed_lo else '('}{lo:g}, {hi:g}{close}" + (f" {units}" if units else "")
        raise error(key, value, allowed)
    return value


__all__ = [
    "FitError",
    "FitFailed",
    "NotDifferentiable",
    "NoSteadyState",
    "NonConvergence",
    "NotSolved",
    "ParameterError",
    "ScenarioError",
    "SchedulerError",
    "SettingError",
    "TransientError",
    "TrajectoryFileError",
    "Unresolved",
    "Unsampled",
    "check_range",
]
