"""The result of a run."""

from __future__ import annotations

import dataclasses

import numpy as np

from ..integration.outcomes import Status
from ..io.records import SolverStats, SteadySummary
from .setup import Setup


@dataclasses.dataclass
class RunResult:
    """The outcome of `run`: status, message, the trajectory (SI arrays) and summaries."""

    status: Status
    message: str
    path: str
    series: dict
    pressure: np.ndarray | None
    grid_x: np.ndarray
    steady: SteadySummary
    solver: SolverStats
    setup: Setup
    note: str = ""  # where the file went, when it did not replace the target
    warnings: list = dataclasses.field(default_factory=list)  # validity indicators over their limits
    final_pressure: np.ndarray | None = None  # [Pa] at grid_x at the final time (the full model), saved or not


__all__ = ["RunResult"]
