"""Synthetic measurements: a scenario's steady states, or samples of its runs, over a set of rows, with seeded
Gaussian noise, written as the CSV a fit reads (`fitting.data`). The worked examples of the README and the fit's
tests are made this way."""

from __future__ import annotations

import csv
import itertools
import os

import numpy as np

from ..errors import FitFailed
from ..io.scenario import Scenario
from .data import MEASURED, TIME


def synthesize(
    scenario: Scenario,
    vary: dict,
    columns=("u_c_m_s", "omega_rad_s"),
    noise: float = 0.01,
    seed: int = 0,
    path: str | None = None,
    series_s: float | None = None,
    samples: int = 10,
) -> list[dict]:
    """Rows for every combination of `vary` (scenario key -> values): the steady state's measured `columns`, each
    multiplied by (1 + noise N(0, 1)) (seeded), with sigma_ columns noise x the noiseless value. With `series_s`,
    each combination is a run (`simulation.run`, its file in a temporary folder) to stop.t_end_s = series_s and its
    `samples` evenly spaced saved times are the rows (a `time_s` column). Written to `path` as CSV where given;
    returned as dicts."""
    for c in columns:
        if c not in MEASURED:
            raise ValueError(f"column {c!r} is invalid: allowed {list(MEASURED)}")
    rng = np.random.default_rng(seed)
    keys = list(vary)
    rows = []
    for combo in itertools.product(*(vary[k] for k in keys)):
        sc = scenario.replace(dict(zip(keys, combo)))
        setting: dict = dict(zip(keys, (float(v) for v in combo)))
        for sample in _samples(sc, series_s, samples):
            row = {**setting, **sample.pop("time")}
            for c in columns:
                exact = float(sample[MEASURED[c]])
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


def _samples(sc: Scenario, series_s: float | None, samples: int) -> list[dict]:
    """The observables (`MEASURED`'s names) of one row: its steady state, or its run's samples (with "time")."""
    if series_s is None:
        from ..models.steady import steady_state

        s = steady_state(sc.parameters)
        return [{"time": {}, **{q: getattr(s, q) for q in MEASURED.values()}}]
    import tempfile

    from ..simulation import run
    from ..simulation.plans import BLOCK

    if samples < 1 or samples % BLOCK:
        raise ValueError(f"samples = {samples!r} is invalid: allowed a positive multiple of {BLOCK} (a run's block)")
    sc = sc.replace({"stop.t_end_s": series_s, "output.samples": samples, "output.spacing": "linear"})
    with tempfile.TemporaryDirectory() as folder:
        r = run(sc, out_path=os.path.join(folder, "series.h5"))
    if r.status.name == "interrupted":
        raise KeyboardInterrupt
    s = r.series
    if r.status.name != "t_end" or len(s["t"]) != samples + 1:
        raise FitFailed(f"the synthetic run ended {r.status.name} ({r.message}) before t = {series_s:g} s")
    quantities = {"u_c": s["u_c"], "omega": s["omega"], "h_f": s["h_f"], "h_min": s["h_min"]}
    return [
        {"time": {TIME: float(s["t"][i])}, **{q: v[i] for q, v in quantities.items()}} for i in range(1, samples + 1)
    ]


__all__ = ["synthesize"]
