"""Integration: time-stepping methods (Rosenbrock, diffrax's), root finder, Newton, linear algebra, the block-wise
integrator and its outcomes.

May import: `transient.errors`, `transient._jax` and the recorders' `Block` (`transient.io.recorders`). Knows models
only through the `AbstractSystem` interface they are passed as; imported by `models`, `simulation`, `studies`."""

from .._lazy import exports

__all__ = ["Outcome", "SolverOptions", "Status", "StopRules", "integrate"]
__getattr__, __dir__ = exports(
    __name__,
    {
        "Outcome": ".integrate",
        "integrate": ".integrate",
        "SolverOptions": ".options",
        "StopRules": ".options",
        "Status": ".outcomes",
    },
)
