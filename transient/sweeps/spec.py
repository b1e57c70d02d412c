"""Sweep files: a base scenario, its axes and what to keep, validated like scenarios (file, key, line, what is allowed).

    description = "..."
    base = "moderate_compliance.toml"        # relative to the sweep file
    combine = "product"                       # or "zip": the axes' values taken together, one point per index
    [axes]
    "incline.angle_deg" = [5.0, 10.0, 20.0]                 # a list
    "layer.shear_modulus_Pa" = { log = [1e4, 1e6, 5] }     # first, last, count (geometric)
    "liquid.viscosity_Pa_s" = { linear = [0.5, 2.0, 4] }   # first, last, count
    [keep]
    trajectories = false                      # the steady outputs are always kept
    [output]
    path = "outputs/angle_sweep.h5"

No JAX here: `transient check` validates a sweep by planning each of its points. A sweep has at most MAX_POINTS
points, counted from its axes' lengths before any value or point is computed.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
import os

import numpy as np

from ..errors import ScenarioError
from ..io import scenario as sc

try:
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python < 3.11
    import tomli as tomllib  # type: ignore[no-redef]

COMBINE = ("product", "zip")
TOP = {"description", "base", "combine", "axes", "keep", "output"}
MAX_POINTS = 100_000  # points a sweep may have (each is planned before the sweep starts; the table ~200 bytes a point)


@dataclasses.dataclass(frozen=True)
class Sweep:
    """A validated sweep: its file, base scenario, axes (key -> values) and points (one dict key -> value each)."""

    path: str
    text: str
    base: str  # absolute path of the base scenario
    combine: str
    axes: dict
    keep_trajectories: bool
    out_path: str
    description: str = ""

    @functools.cached_property
    def points(self) -> list[dict]:
        keys = list(self.axes)
        if self.combine == "zip":
            rows = zip(*self.axes.values())
        else:
            rows = itertools.product(*self.axes.values())
        return [dict(zip(keys, row)) for row in rows]

    def point_table(self, point: dict, out_path: str) -> dict:
        """The scenario table of one point: the base extended with the point's values and its output path."""
        tables: dict = {}
        for key, value in point.items():
            section, name = key.split(".")
            tables.setdefault(section, {})[name] = value
        tables.setdefault("output", {})["path"] = out_path
        return {"extends": self.base, **tables}

    def point_toml(self, point: dict, out_path: str) -> str:
        """`point_table` as TOML text (what a point's run reads, in its own process or on a worker)."""
        return sc.dumps(self.point_table(point, out_path))

    def point_scenario(self, index: int, out_path: str) -> sc.Scenario:
        """Point `index`'s scenario, checked as its file would be (errors name the sweep file and the point)."""
        point = self.points[index]
        return sc.Scenario.from_dict(self.point_table(point, out_path), path=f"{self.path} point {index}")


def is_sweep(path: str) -> bool:
    """Whether a TOML file is a sweep (it has 'base' or an [axes] table: `scenario.sweep_marks`) rather than a
    scenario."""
    try:
        with open(path, "rb") as f:
            return bool(sc.sweep_marks(tomllib.load(f)))
    except (OSError, ValueError):  # TOMLDecodeError, or UnicodeDecodeError: read_toml says what is wrong
        return False


def _axis(where: str, key: str, spec) -> tuple[int, object]:
    """An axis's number of values and a function computing them, from a list or {linear|log = [first, last, count]}:
    validated, nothing computed (the count is checked against MAX_POINTS first)."""
    if isinstance(spec, list):
        if not spec or not all(isinstance(v, (int, float, str)) and not isinstance(v, bool) for v in spec):
            raise ScenarioError(f"{where}: axis '{key}' = {spec!r}: allowed a non-empty list of numbers or strings")
        return len(spec), lambda: list(spec)
    if isinstance(spec, dict) and len(spec) == 1 and next(iter(spec)) in ("linear", "log"):
        kind, r = next(iter(spec.items()))
        ok = (
            isinstance(r, list)
            and len(r) == 3
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in r)
            and isinstance(r[2], int)
            and r[2] >= 1
        )
        if not ok or (kind == "log" and min(r[0], r[1]) <= 0):
            raise ScenarioError(
                f"{where}: axis '{key}' = {{{kind} = {r!r}}}: allowed [first, last, count] with an integer count >= 1"
                + (" and positive ends" if kind == "log" else "")
            )
        a, b, n = float(r[0]), float(r[1]), r[2]
        return n, lambda: [float(v) for v in (np.geomspace(a, b, n) if kind == "log" else np.linspace(a, b, n))]
    raise ScenarioError(
        f"{where}: axis '{key}' = {spec!r}: allowed a list, {{linear = [a, b, n]}} or {{log = [a, b, n]}}"
    )


def load(path: str) -> Sweep:
    """Read and validate a sweep file (the base scenario is read; each point is checked by `check`)."""
    table, text = sc.read_toml(path)
    where = lambda key: sc.where_in(path, text, key)  # noqa: E731
    if not sc.sweep_marks(table):
        raise ScenarioError(
            f'{path}: expected a sweep file (base = "SCENARIO.toml" and an [axes] table), given a scenario file '
            "(it has neither); `transient run` runs a scenario"
        )
    for key in table:
        if key not in TOP:
            raise ScenarioError(f"{where(key)}: unknown key '{key}' in a sweep; allowed: {sorted(TOP)}")
    if not isinstance(table.get("base"), str):
        raise ScenarioError(f"{path}: 'base' (the base scenario file, relative to the sweep) is required")
    base = os.path.join(os.path.dirname(os.path.abspath(path)), table["base"])
    if is_sweep(base):
        raise ScenarioError(
            f"{where('base')}: base = {table['base']!r}: expected a scenario file, given a sweep file (it has "
            f"{sc.sweep_marks(sc.read_toml(base)[0])}); a sweep's base is one scenario, its axes are all in one file"
        )
    sc.load(base)  # the base must be a valid scenario on its own
    combine = table.get("combine", "product")
    if combine not in COMBINE:
        raise ScenarioError(f"{where('combine')}: 'combine' = {combine!r}; allowed: {list(COMBINE)}")
    axes_table = table.get("axes")
    if not isinstance(axes_table, dict) or not axes_table:
        raise ScenarioError(f"{where('axes')}: [axes] must name at least one 'section.key'")
    counts: dict = {}
    values: dict = {}
    for key, spec in axes_table.items():
        section, _, name = key.partition(".")
        keys = sc.schema()
        if section not in keys or name not in keys[section]:
            allowed = sorted(f"{s}.{k}" for s, ks in keys.items() for k in ks if s != "output")
            raise ScenarioError(f"{where(key)}: axis '{key}' is not a scenario key; allowed: {allowed}")
        if section == "output":
            raise ScenarioError(f"{where(key)}: axis '{key}': the output section is the sweep's, not an axis")
        counts[key], values[key] = _axis(where(key), key, spec)
    if combine == "zip" and len(set(counts.values())) > 1:
        raise ScenarioError(f"{where('combine')}: combine = 'zip' needs axes of one length, not {counts}")
    n = math.prod(counts.values()) if combine == "product" else next(iter(counts.values()))
    if n > MAX_POINTS:
        largest = max(counts, key=counts.get)
        how = (
            " x ".join(f"{k}: {c}" for k, c in counts.items())
            if combine == "product"
            else f"zip of {len(counts)} axes of {n} values"
        )
        raise ScenarioError(
            f"{where(largest)}: {n} points ({how}): allowed at most {MAX_POINTS} points in a sweep "
            "(transient.sweeps.spec.MAX_POINTS); split it into sweeps of fewer points"
        )
    axes = {key: make() for key, make in values.items()}
    keep = table.get("keep", {})
    if (
        not isinstance(keep, dict)
        or set(keep) - {"trajectories"}
        or not isinstance(keep.get("trajectories", False), bool)
    ):
        raise ScenarioError(f"{where('keep')}: [keep] allows only trajectories = true or false")
    out = table.get("output", {})
    if not isinstance(out, dict) or set(out) - {"path"} or not isinstance(out.get("path", ""), str):
        raise ScenarioError(f'{where("output")}: [output] allows only path = "FILE.h5"')
    out_path = out.get("path") or os.path.join("outputs", os.path.splitext(os.path.basename(path))[0] + ".h5")
    return Sweep(
        path=path,
        text=text,
        base=base,
        combine=combine,
        axes=axes,
        keep_trajectories=keep.get("trajectories", False),
        out_path=out_path,
        description=str(table.get("description", "")),
    )


__all__ = ["COMBINE", "MAX_POINTS", "Sweep", "is_sweep", "load"]
