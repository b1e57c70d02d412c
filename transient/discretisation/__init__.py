"""Discretisation: polynomial tools, the mapped grids, and the semi-discrete films on them.

May import: `transient.physics`, `transient.errors`. Imported by `models`, `simulation`, `studies`, `post`."""

from .grids import GRIDS, FiniteVolume, Truncated, WholeLine, make_grid

__all__ = ["GRIDS", "FiniteVolume", "Truncated", "WholeLine", "make_grid"]
