"""Every default of a run, defined once: the typed settings of a scenario (`io.settings`), the integrator's options
(`integration.options`), the grids and the planner read them from here. Reference units where not SI."""

METHOD = "BDF"
"""The integration method (`integration.methods`)."""
RTOL = 1e-8
"""Relative step tolerance."""
ATOL = 1e-11
"""Absolute step tolerance (the state in reference units, the pressure O(1))."""
MAX_STEPS = 200_000
"""The step budget of a run."""
STEADY_TOL = 1e-9
"""Steady when the gap's relative rate times the gap time falls below this."""
CONTACT_GAP_OVER_REFERENCE = 1e-2
"""Contact when the thinnest film falls below this share of the reference gap."""
X_L = 30.0
"""X_L: the spectral film's half-width in contact lengths (its far field beyond is quasi-static)."""
FLOOR = 1e-300
"""The floor of a magnitude that divides (a ratio of two maxima that may both vanish reads 0, not NaN)."""

__all__ = ["ATOL", "CONTACT_GAP_OVER_REFERENCE", "FLOOR", "MAX_STEPS", "METHOD", "RTOL", "STEADY_TOL", "X_L"]
