"""Input and output at the user's boundary: scenarios (TOML) and their typed settings, HDF5 trajectories, the records
kept beside them (steady summary, solver statistics), and the recorders the integrator feeds. No JAX.

May import: `physics` (parameters), `errors`, and the plain-data name lists of `discretisation.grids`,
`integration.methods`, `models.scenes`. Imported by `simulation`, `post`, `studies`, `cli`."""

from .._lazy import exports

__all__ = ["Scenario", "SolverStats", "SteadySummary", "Trajectory", "Writer"]
__getattr__, __dir__ = exports(
    __name__,
    {
        "Scenario": ".scenario",
        "SolverStats": ".records",
        "SteadySummary": ".records",
        "Trajectory": ".storage",
        "Writer": ".storage",
    },
)
