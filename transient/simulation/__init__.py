"""A run, composed from the stages: its plan (`plans`: every number validated, no JAX), the build step (`setup`:
system and `initial` state), the integration with recorders (`runner`; `batch` for several scenarios in this
process), what it records (`observation`), its `summary` and `refinement`, the steady state by `relaxation`, and
the `result`. Holds no defaults of its own (they are in `transient.io.settings` and `transient.defaults`).

May import: `physics`, `discretisation`, `integration`, `models`, `io`, `errors` (`plans`: only what `transient
check` needs without JAX). Imported by `sweeps`, `studies`, `cli` and the package's API. Exports load their module
on first use, so `plans` (and `transient check`) import no JAX."""

from .._lazy import exports

__all__ = [
    "BLOCK",
    "MAX_BLOCKS",
    "Plan",
    "Relaxed",
    "RunResult",
    "SOFT_LAMBDA_STAR",
    "Setup",
    "auto_grid_n",
    "build",
    "direct_steady",
    "expected_warnings",
    "model_warnings",
    "observe",
    "observer",
    "output_path",
    "plan",
    "relax",
    "run",
    "run_batch",
    "steady",
    "steady_summary",
    "to_si",
]
__getattr__, __dir__ = exports(
    __name__,
    {
        "BLOCK": ".plans",
        "MAX_BLOCKS": ".plans",
        "Plan": ".plans",
        "SOFT_LAMBDA_STAR": ".plans",
        "auto_grid_n": ".plans",
        "expected_warnings": ".plans",
        "model_warnings": ".plans",
        "output_path": ".plans",
        "plan": ".plans",
        "Setup": ".setup",
        "build": ".setup",
        "observe": ".observation",
        "observer": ".observation",
        "to_si": ".observation",
        "RunResult": ".result",
        "direct_steady": ".summary",
        "steady_summary": ".summary",
        "run": ".runner",
        "run_batch": ".batch",
        "relax": ".relaxation",
        "Relaxed": ".relaxation",
        "steady": ".relaxation",
    },
)
