"""Measurements to fit: a CSV with one row per experiment, or per sample of one (`read_data`).

Columns: the scenario keys the experiments vary ("incline.angle_deg", any numeric key a sweep may vary), the
measured quantities `u_c_m_s`, `omega_rad_s`, `h_f_m`, `h_min_m` (any subset; an empty cell: not measured in that
row), and optional `sigma_<measured>` (the measurement's standard deviation, same unit, > 0). With a `time_s`
column the data are series: each row is a sample at that time (s, > 0) of the run of its experiment, the rows with
the same keys' values being one experiment; without it each row is a steady state.
"""

from __future__ import annotations

import csv
import dataclasses
import math

import numpy as np

from ..errors import FitError

MEASURED = {"u_c_m_s": "u_c", "omega_rad_s": "omega", "h_f_m": "h_f", "h_min_m": "h_min"}
"""The measured columns and the observable each is (`fitting.sensitivity.QUANTITIES`)."""
TIME = "time_s"
"""The column of series data: the sample's time since the run's start [s]."""


@dataclasses.dataclass(frozen=True)
class Data:
    """The experiments: `settings[i, j]` the value of `keys[j]` in row i; `values[i, j]` the measured `columns[j]`
    (NaN where the row does not measure it); `sigma` the same shape, or None where the file gives none."""

    path: str
    keys: tuple
    settings: np.ndarray
    columns: tuple
    values: np.ndarray
    sigma: np.ndarray | None
    times: np.ndarray | None = None
    """Series data: the time [s] of each row's sample (None: steady data)."""

    @property
    def measured(self) -> np.ndarray:
        """Which entries of `values` are measurements."""
        return np.isfinite(self.values)

    def experiments(self) -> list[np.ndarray]:
        """Series data: the rows of each experiment (the same keys' values), in the order of their first row."""
        groups: dict = {}
        for i, row in enumerate(map(tuple, self.settings)):
            groups.setdefault(row, []).append(i)
        return [np.array(g) for g in groups.values()]


def _number(path: str, row: int, column: str, text: str, what: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise FitError(f"{path}: row {row}, column {column!r}: {text!r} is not a finite number ({what})")
    return value


def read_data(path: str, numeric_keys) -> Data:
    """Read and check a measurement CSV (module docstring): `numeric_keys` the scenario keys a row may set. Errors
    name the row (1 is the first after the header) and the column."""
    try:
        with open(path, newline="", encoding="utf-8-sig") as f:  # a spreadsheet's byte-order mark is not a column
            rows = list(csv.reader(f))
    except OSError as e:
        raise FitError(f"{path}: cannot read the data ({e.strerror or e})") from None
    rows = [r for r in rows if any(cell.strip() for cell in r)]
    if len(rows) < 2:
        raise FitError(f"{path}: expected a header and at least one row of measurements")
    header = [h.strip() for h in rows[0]]
    if len(set(header)) != len(header):
        raise FitError(f"{path}: a column is named twice in the header {header}")
    columns = tuple(h for h in header if h in MEASURED)
    if not columns:
        raise FitError(f"{path}: no measured column; expected at least one of {list(MEASURED)}")
    sigmas = [h for h in header if h.startswith("sigma_")]
    for name in sigmas:
        if name.removeprefix("sigma_") not in columns:
            raise FitError(f"{path}: column {name!r} has no measured column {name.removeprefix('sigma_')!r}")
    keys = tuple(h for h in header if h not in columns and h not in sigmas and h != TIME)
    for k in keys:
        if k not in numeric_keys:
            raise FitError(
                f"{path}: column {k!r} is neither a measured column ({list(MEASURED)}), a sigma_ column, nor a "
                f"numeric scenario key ({sorted(numeric_keys)})"
            )
    if sigmas and len(sigmas) != len(columns):
        missing = [f"sigma_{c}" for c in columns if f"sigma_{c}" not in sigmas]
        raise FitError(f"{path}: give a sigma_ column for every measured column or for none (missing {missing})")
    settings, values, sigma, times = [], [], [], []
    for i, r in enumerate(rows[1:], start=1):
        if len(r) != len(header):
            raise FitError(f"{path}: row {i} has {len(r)} cells, the header {len(header)}")
        cell = dict(zip(header, (c.strip() for c in r)))
        settings.append([_number(path, i, k, cell[k], "a scenario key's value") for k in keys])
        if TIME in cell:
            t = _number(path, i, TIME, cell[TIME], "a time in seconds")
            if not t > 0:
                raise FitError(f"{path}: row {i}, column {TIME!r}: {cell[TIME]} is invalid: allowed (0, inf) s")
            times.append(t)
        v = [math.nan if cell[c] == "" else _number(path, i, c, cell[c], "a measurement") for c in columns]
        if all(math.isnan(x) for x in v):
            raise FitError(f"{path}: row {i} measures nothing (every measured column is empty)")
        values.append(v)
        if sigmas:
            s: list[float] = []
            for c, x in zip(columns, v):
                text = cell[f"sigma_{c}"]
                if math.isnan(x) and text == "":
                    s.append(math.nan)
                    continue
                value = _number(path, i, f"sigma_{c}", text, "a standard deviation")
                if not value > 0:
                    raise FitError(f"{path}: row {i}, column 'sigma_{c}': {text} is invalid: allowed (0, inf)")
                s.append(value)
            sigma.append(s)
    data = Data(
        path=path,
        keys=keys,
        settings=np.array(settings, dtype=float).reshape(len(values), len(keys)),
        columns=columns,
        values=np.array(values, dtype=float),
        sigma=np.array(sigma, dtype=float) if sigmas else None,
        times=np.array(times, dtype=float) if TIME in header else None,
    )
    if data.times is not None:
        for rows in data.experiments():
            t = data.times[rows]
            if np.any(np.diff(t) <= 0):
                k = int(np.argmax(np.diff(t) <= 0))
                raise FitError(
                    f"{path}: row {rows[k + 1] + 1}, column {TIME!r}: {t[k + 1]:g} s does not follow its experiment's "
                    f"row {rows[k] + 1} ({t[k]:g} s): give each experiment's samples in increasing time"
                )
    return data


__all__ = ["MEASURED", "TIME", "Data", "read_data"]
