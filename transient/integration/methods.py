"""The names of the time-stepping methods and their families (plain data, importable without JAX)."""

LINEARLY_IMPLICIT = ("Rodas5", "Rodas4")  # Rosenbrock: exact Jacobian, no nonlinear iteration (`rosenbrock`)
IMPLICIT = ("Kvaerno3", "Kvaerno4", "Kvaerno5", "ImplicitEuler")  # diffrax's, with a root finder
EXPLICIT = ("Tsit5", "Dopri5", "Dopri8", "Bosh3")
MULTISTEP = ("BDF",)  # variable-order BDF with a kept Jacobian, compiled in one loop (`bdf`)
METHODS = LINEARLY_IMPLICIT + IMPLICIT + EXPLICIT + MULTISTEP
ROOT_FINDERS = ("state", "diffrax")  # `rootfind.StateChord`, diffrax's VeryChord
LINEAR_SOLVERS = ("dense", "woodbury")  # dense LU of the Jacobian; tridiagonal + rank 4 (finite volumes)

__all__ = ["EXPLICIT", "IMPLICIT", "LINEARLY_IMPLICIT", "LINEAR_SOLVERS", "METHODS", "MULTISTEP", "ROOT_FINDERS"]
