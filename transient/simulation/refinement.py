"""solver.grid_n = "auto" after a run: the grid's error limit, whether the run is repeated on a finer grid, and the
warning where a grid stays too coarse."""

from __future__ import annotations

import numpy as np

from .setup import Setup


def grid_error_limit(setup: Setup) -> float:
    """The spatial error estimate above which a grid is too coarse: solver.accuracy on the spectral grid (its
    largest value over a run is within a factor ~4 of the spin's largest error, docs/model.md section 6); finite
    volumes keep their own, 1e-5 (their spin's error is ~100x their estimate)."""
    return setup.scenario.solver.accuracy if setup.grid.kind == "spectral" else setup.grid.error_warning


def worst_spatial_error(series: dict) -> float | None:
    """The largest spatial error estimate over a run's saved points (None when none was saved)."""
    return float(np.max(series["spatial_error"])) if len(series["spatial_error"]) else None


def refinement(setup: Setup, worst: float | None, status) -> tuple[int, str] | None:
    """(n, why) for the one refinement of solver.grid_n = "auto" (`worst`: the run's largest spatial error
    estimate), or None."""
    sv = setup.scenario.solver
    if sv.grid_n != "auto" or setup.plan.model != "full" or setup.grid.kind != "spectral":
        return None
    if str(status) not in ("steady", "t_end", "contact") or worst is None:
        return None
    limit, n = grid_error_limit(setup), setup.grid.n
    if worst <= limit or 2 * n > setup.grid.n_max:
        return None
    return 2 * n, (
        f"{setup.plan.grid_reason}; its spatial error estimate reached {worst:.2g} > solver.accuracy = {limit:g}, "
        f"so the run was repeated at n = {2 * n}"
    )


def grid_warnings(setup: Setup, series: dict) -> list[str]:
    worst = float(np.max(series["spatial_error"])) if len(series["spatial_error"]) else 0.0
    if worst <= grid_error_limit(setup):
        return []
    return [
        f"spatial error estimate {worst:.2g} exceeds {grid_error_limit(setup):g} on the {setup.grid.kind} grid "
        f"(solver.grid_n = {setup.grid.n}): it may not resolve this scene; refine it"
    ]


__all__ = ["grid_error_limit", "grid_warnings", "refinement", "worst_spatial_error"]
