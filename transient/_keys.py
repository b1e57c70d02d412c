"""A scenario key's type and allowed values, checked (`Key`): the one spec `io.settings` gives every section's keys
and a scene its keys of its own (`models.scenes.SceneKey`). No JAX here."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

from .errors import SettingError, check_range

INF = math.inf


@dataclasses.dataclass(frozen=True)
class Key:
    """One scenario key: its type, and either a numeric range (lo, hi, bracket kinds) or a list of choices."""

    type: type | tuple
    lo: float | None = None
    hi: float = INF
    closed_lo: bool = False
    closed_hi: bool = True
    choices: tuple | Callable[[], tuple] | None = None  # a callable: a registry's names, read when checked
    units: str = ""

    def check(self, key: str, value):
        if value is None:
            return None
        choices = self.choices() if callable(self.choices) else self.choices
        if choices is not None and value not in choices:
            raise SettingError(key, value, str(list(choices)))
        if self.lo is not None:
            check_range(
                key, value, self.lo, self.hi, closed_lo=self.closed_lo, closed_hi=self.closed_hi, units=self.units
            )
        return value
