"""Synthetic measurements: a scenario's steady states over a set of rows, with seeded Gaussian noise, written as the
CSV a fit reads (`fitting.data`). The worked example of the README and the fit's tests are made this way."""

from __future__ import annotations

import csv
import itertools

import numpy as np

from ..io.scenario import Scenario
from .data import MEASURED


def synthesize(
    scenario: Scenario,
    vary: dict,
    columns=("u_c_m_s", "omega_rad_s"),
    noise: float = 0.01,
    seed: int = 0,
    path: str | None = None,
) -> list[dict]:
    """Rows for every combination of `vary` (scenario key -> values): the steady state's measured `columns`, each
    multiplied by (1 + noise N(0, 1)) (seeded), with sigma_ columns noise x the noiseless value. Written to `path`
    as CSV where given; returned as dicts."""
    from ..models.steady import steady_state

    for c in columns:
        if c not in MEASURED:
            raise ValueError(f"column {c!r} is invalid: allowed {list(MEASURED)}")
    rng = np.random.default_rng(seed)
    keys = list(vary)
    rows = []
    for combo in itertools.product(*(vary[k] for k in keys)):
        s = steady_state(scenario.replace(dict(zip(keys, combo))).parameters)
        row: dict = dict(zip(keys, (float(v) for v in combo)))
        for c in columns:
            exact = float(getattr(s, MEASURED[c]))
            row[c] = exact * (1.0 + noise * rng.standard_normal())
            row[f"sigma_{c}"] = noise * abs(exact)
        rows.append(row)
    if path is not None:
        with open(path, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            for row in rows:
                w.writerow({k: repr(v) for k, v in row.items()})
    return rows


__all__ = ["synthesize"]
