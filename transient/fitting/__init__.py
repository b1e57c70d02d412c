"""Fitting a coating to measured steady states: exact gradients through the steady solve (`sensitivity`), the
measurements (`data`), the free keys (`parameters`), the solver and its uncertainty (`fit`), the report (`report`)
and synthetic data (`synthetic`)."""

from __future__ import annotations

from .data import MEASURED, Data, read_data
from .fit import FitResult, Start
from .parameters import NUMERIC_KEYS, Free, parse_free


def fit(data, scenario, free, starts: int = 1, seed: int = 0, linear=(), progress=None) -> FitResult:
    """Fit free scenario keys to measured steady states (docs/fitting.md). `data`: a CSV path (`read_data`'s
    columns) or `Data`; `scenario`: a path or `Scenario` (the base every row changes); `free`: the keys to fit,
    "KEY" or "KEY=LO:HI" (bounds) or `Free`; `starts`: solver starts (the others spread about the first, seeded by
    `seed`); `linear`: free keys fitted in their own units rather than in log. Raises FitError on bad input,
    FitFailed where no start reaches an optimum."""
    from ..io.scenario import Scenario, load
    from .fit import fit as _fit

    if not isinstance(scenario, Scenario):
        scenario = load(str(scenario))
    if not isinstance(data, Data):
        data = read_data(str(data), NUMERIC_KEYS)
    free = [f if isinstance(f, Free) else parse_free(str(f), scenario, linear=_key(f) in linear) for f in free]
    unknown = sorted(set(linear) - {f.key for f in free})
    if unknown:
        from ..errors import FitError

        raise FitError(f"--linear {unknown}: not among the free keys {[f.key for f in free]}")
    return _fit(scenario, data, free, starts=starts, seed=seed, progress=progress)


def _key(spec) -> str:
    return spec.key if isinstance(spec, Free) else str(spec).partition("=")[0].strip()


__all__ = ["MEASURED", "NUMERIC_KEYS", "Data", "FitResult", "Free", "Start", "fit", "parse_free", "read_data"]
