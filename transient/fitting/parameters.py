"""The free parameters of a fit: scenario keys, their bounds and the coordinates the solver moves in.

A free key is fitted in an unbounded coordinate phi: log theta for a positive quantity (the default), theta itself
otherwise, and within bounds (lo, hi) a logistic map of phi onto them (on log theta where log). The Poisson ratio is
bounded by (0, 1/2) unless told otherwise.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..errors import FitError
from ..io.scenario import SCHEMA, Scenario
from .sensitivity import FIELDS

NUMERIC_KEYS = {
    f"{section}.{key}": name
    for section, keys in SCHEMA.items()
    for key, (name, typ, _) in keys.items()
    if name is not None and typ is float
}
"""Scenario keys a fit may free or a data row may set, and their flat names (`Parameters.from_flat`)."""
POISSON_BOUNDS = (0.0, 0.5)


@dataclasses.dataclass(frozen=True)
class Free:
    """A free scenario key: bounds (lower, upper) or None, and whether it is fitted in log."""

    key: str
    lower: float | None = None
    upper: float | None = None
    log: bool = True

    def theta(self, phi: float) -> float:
        """The key's value at the solver's coordinate phi (inf past float64's range: an interval's end)."""
        if self.lower is None:
            return _exp(phi) if self.log else phi
        lo, hi = (math.log(self.lower), math.log(self.upper)) if self.log else (self.lower, self.upper)
        t = lo + (hi - lo) * _sigmoid(phi)
        return math.exp(t) if self.log else t

    def phi(self, theta: float) -> float:
        """The solver's coordinate of the value theta."""
        t = math.log(theta) if self.log else theta
        if self.lower is None:
            return t
        lo, hi = (math.log(self.lower), math.log(self.upper)) if self.log else (self.lower, self.upper)
        s = (t - lo) / (hi - lo)
        return math.log(s / (1.0 - s))

    def slope(self, phi: float) -> float:
        """d theta/d phi."""
        h = self.theta(phi)
        if self.lower is None:
            return h if self.log else 1.0
        lo, hi = (math.log(self.lower), math.log(self.upper)) if self.log else (self.lower, self.upper)
        s = _sigmoid(phi)
        dt = (hi - lo) * s * (1.0 - s)
        return h * dt if self.log else dt


def _exp(x: float) -> float:
    """e^x, inf past float64's range, NaN at NaN."""
    return math.inf if x >= 709.0 else math.exp(x)


def _sigmoid(x: float) -> float:
    """1/(1 + e^-x) without overflow at either end."""
    if x >= 0:
        return 1.0 / (1.0 + math.exp(-x))
    e = math.exp(x)
    return e / (1.0 + e)


def parse_free(spec: str, scenario: Scenario, linear: bool = False) -> Free:
    """`KEY` or `KEY=LO:HI` (bounds), checked against the scenario: a numeric key it gives (or an elastic constant),
    within the bounds; fitted in log where positive unless `linear`."""
    key, _, bounds = spec.partition("=")
    key = key.strip()
    if key not in NUMERIC_KEYS:
        raise FitError(f"--free {spec!r}: {key!r} is not a numeric scenario key; allowed: {sorted(NUMERIC_KEYS)}")
    value = value_of(scenario, key)
    lower = upper = None
    if bounds:
        try:
            lower, upper = (float(b) for b in bounds.split(":"))
        except ValueError:
            raise FitError(f"--free {spec!r}: bounds must read LO:HI (two numbers)") from None
        if not (math.isfinite(lower) and math.isfinite(upper) and lower < upper):
            raise FitError(f"--free {spec!r}: the bounds must be finite with LO < HI (LO = {lower:g}, HI = {upper:g})")
        if not lower < value < upper:
            raise FitError(
                f"--free {spec!r}: the start {key} = {value:g} (the scenario's) must lie inside the bounds "
                f"({lower:g}, {upper:g})"
            )
    elif key.endswith("poisson_ratio"):
        lower, upper = POISSON_BOUNDS
        if not lower < value < upper:
            raise FitError(
                f"--free {spec!r}: the start poisson_ratio = {value:g} must lie inside (0, 0.5) to be fitted "
                "(give bounds KEY=LO:HI)"
            )
    log = not linear and value > 0 and not key.endswith("poisson_ratio") and (lower is None or lower > 0)
    if lower is None and not log and not linear:
        raise FitError(f"--free {spec!r}: {key} = {value:g} is not positive; give bounds KEY=LO:HI")
    return Free(key, lower, upper, log)


def value_of(scenario: Scenario, key: str) -> float:
    """A numeric key's value in the scenario (elastic constants derived from its pair where not written)."""
    flat = scenario.parameters.flat()
    name = NUMERIC_KEYS[key]
    if name in flat:
        return float(flat[name])
    return float(getattr(scenario.parameters.layer, name))


def _elastic_derivatives(pair: frozenset, v: dict) -> dict:
    """d(G, nu)/d(each constant of the pair) at the values v, from `Layer.from_moduli`'s conversions:
    G = E/(2 (1 + nu)) for (E, nu); nu = lambda/(2 (lambda + G)) for (G, lambda); (G, nu) themselves."""
    if pair == {"youngs_modulus", "poisson_ratio"}:
        E, nu = v["youngs_modulus"], v["poisson_ratio"]
        return {"youngs_modulus": (1 / (2 * (1 + nu)), 0.0), "poisson_ratio": (-E / (2 * (1 + nu) ** 2), 1.0)}
    if pair == {"shear_modulus", "lame_lambda"}:
        G, lam = v["shear_modulus"], v["lame_lambda"]
        return {"shear_modulus": (1.0, -lam / (2 * (lam + G) ** 2)), "lame_lambda": (0.0, G / (2 * (lam + G) ** 2))}
    return {"shear_modulus": (1.0, 0.0), "poisson_ratio": (0.0, 1.0)}


ELASTIC = ("youngs_modulus", "poisson_ratio", "shear_modulus", "lame_lambda")


def field_jacobian(scenario: Scenario, keys) -> np.ndarray:
    """d (the sensitivity's `FIELDS`)/d (the scenario keys `keys`), at the scenario: the identity for keys that are
    fields, the elastic pair's conversion to (G, nu) for the layer's constants."""
    layer = scenario.table.get("layer", {})
    pair = frozenset(NUMERIC_KEYS[f"layer.{k}"] for k in layer if f"layer.{k}" in NUMERIC_KEYS) & set(ELASTIC)
    out = np.zeros((len(FIELDS), len(keys)))
    for j, key in enumerate(keys):
        name = NUMERIC_KEYS[key]
        if name in ELASTIC:
            if name not in pair:
                raise FitError(f"{key} is not among the layer's elastic constants {sorted(pair)}")
            values = {k: value_of(scenario, f"layer.{k}" + ("" if k == "poisson_ratio" else "_Pa")) for k in pair}
            dG, dnu = _elastic_derivatives(pair, values)[name]
            out[FIELDS.index("shear_modulus"), j], out[FIELDS.index("poisson_ratio"), j] = dG, dnu
        else:
            out[FIELDS.index(name), j] = 1.0
    return out


__all__ = ["NUMERIC_KEYS", "Free", "field_jacobian", "parse_free", "value_of"]
