"""Recorders: callables the integrator feeds block by block, beside the solver (as py-pde's trackers).

Each block of saved points is a `Block`: times and states in reference units, and `series`, the block observed
in SI units (computed once, on first use, by the observer the run supplies). No JAX here.
"""

from __future__ import annotations

import abc
import functools
import math
import sys

import numpy as np


class Block:
    """Saved points of one block: `t` (n,), `y` (n, state) in reference units; `series` the SI observation."""

    def __init__(self, t: np.ndarray, y: np.ndarray, observe=None):
        self.t, self.y, self._observe = t, y, observe

    @functools.cached_property
    def series(self) -> dict:
        if self._observe is None:
            raise ValueError("this block has no observer: its SI series are unavailable")
        return self._observe(self.t, self.y)

    def finite_points(self) -> int:
        """How many leading points have a finite state and, with an observer, finite series (every estimate)."""
        ok = np.all(np.isfinite(self.y), axis=1)
        if self._observe is not None:
            for v in self.series.values():
                ok &= np.all(np.isfinite(np.reshape(v, (len(ok), -1))), axis=1)
        return len(ok) if ok.all() else int(np.argmin(ok))

    def head(self, k: int) -> Block:
        """The first k points (the series sliced, not observed again)."""
        b = Block(self.t[:k], self.y[:k], self._observe)
        if "series" in self.__dict__:
            b.__dict__["series"] = {key: v[:k] for key, v in self.series.items()}
        return b


class AbstractRecorder(abc.ABC):
    """Fed every block of a run; `close` once the run has ended."""

    @abc.abstractmethod
    def __call__(self, block: Block) -> None:
        """Record one block."""

    def close(self) -> None:  # noqa: B027 - optional: most recorders need no ending
        """The run has ended (nothing more will be fed)."""


class StateRecorder(AbstractRecorder):
    """Keeps the raw saved states: `t` and `y` (reference units) once the run has ended."""

    def __init__(self):
        self._t, self._y = [], []

    def __call__(self, block: Block) -> None:
        self._t.append(block.t)
        self._y.append(block.y)

    @property
    def t(self) -> np.ndarray:
        return np.concatenate(self._t) if self._t else np.zeros(0)

    @property
    def y(self) -> np.ndarray:
        return np.concatenate(self._y) if self._y else np.zeros((0, 0))


class SeriesRecorder(AbstractRecorder):
    """Keeps the SI series in memory: `series` (name -> array) and `pressure` (or None)."""

    def __init__(self):
        self._blocks = []

    def __call__(self, block: Block) -> None:
        self._blocks.append(block.series)

    @property
    def series(self) -> dict:
        names = [k for k in (self._blocks[0] if self._blocks else {}) if k != "pressure"]
        return {k: np.concatenate([b[k] for b in self._blocks]) for k in names}

    @property
    def pressure(self) -> np.ndarray | None:
        if not self._blocks or "pressure" not in self._blocks[0]:
            return None
        return np.concatenate([b["pressure"] for b in self._blocks])


class HDF5Recorder(AbstractRecorder):
    """Appends each block's SI series to a `transient.io.storage.Writer` (flushed per block)."""

    def __init__(self, writer):
        self.writer = writer

    def __call__(self, block: Block) -> None:
        self.writer.append(block.series)


class ProgressMeter(AbstractRecorder):
    """A tqdm bar on stderr, advanced after each block: progress through the saved times (in log time, as they are
    spaced by default), with the simulated time and gap of the block's last point. On a terminal the bar is
    redrawn in place; elsewhere (a log file, a pipe) tqdm rewrites it with carriage returns, not a line a block."""

    def __init__(self, t_first: float, t_last: float, describe, stream=None):
        """`describe(t, y)` -> the bar's text for the block's last point; t_first, t_last: the save-time range."""
        from tqdm import tqdm

        self.t_first, self.t_last, self.describe = t_first, t_last, describe
        self.bar = tqdm(
            total=1000,
            file=stream or sys.stderr,
            bar_format="{percentage:3.0f}%|{bar}| {elapsed} elapsed, {remaining} left  {desc}",
            dynamic_ncols=True,
            mininterval=0.5,
        )

    def __call__(self, block: Block) -> None:
        t = float(block.t[-1])
        if self.t_last > self.t_first:
            frac = math.log(max(t, self.t_first) / self.t_first) / math.log(self.t_last / self.t_first)
        else:
            frac = 1.0
        self.bar.set_description_str(self.describe(t, block.y[-1]), refresh=False)
        self.bar.update(int(1000 * min(max(frac, 0.0), 1.0)) - self.bar.n)

    def close(self) -> None:
        self.bar.close()


__all__ = ["AbstractRecorder", "Block", "HDF5Recorder", "ProgressMeter", "SeriesRecorder", "StateRecorder"]
