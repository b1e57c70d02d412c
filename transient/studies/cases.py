"""The standard cases the studies share, built in code (so they work from an installed wheel)."""

from __future__ import annotations

import math
import os
import tempfile

from .. import simulation
from ..io import scenario
from ..physics import closed_forms as cf
from ..physics import params

CYLINDER_AND_LIQUID = """
[cylinder]
radius_m = 5.0e-3
density_kg_m3 = 2500.0
[liquid]
density_kg_m3 = 1000.0
viscosity_Pa_s = 1.0
"""

MODERATE = (
    """description = "the default scenario (scenarios/moderate_compliance.toml): Lambda* = 0.495"
"""
    + CYLINDER_AND_LIQUID
    + """
[layer]
model = "winkler"
thickness_m = 3.0e-5
shear_modulus_Pa = 9.0e4
lame_lambda_Pa = 9.0e4
[incline]
angle_deg = 10.0
"""
)

STANDARD = (
    """description = "benchmark: Lambda* = {Lambda_star} relaxation from 2 h*"
"""
    + CYLINDER_AND_LIQUID
    + """
[layer]
model = "winkler"  # the thin Winkler law: the benchmark and the stability map are defined on it
thickness_m = 3.0e-5
shear_modulus_Pa = {modulus}
lame_lambda_Pa = {modulus}
[incline]
angle_deg = {angle}
[initial]
gap_over_steady = 2.0
[solver]
model = "full"  # the benchmark and the stability map measure the DAE's integration
discretisation = "{discretisation}"
grid_n = {n}
map_scale = {map_scale}
[stop]
t_end_gap_times = 40.0
steady_tol = 1e-30
[output]
samples = 20
first_sample_gap_times = 0.01
"""
)

RIGID = (
    """description = "stability control: rigid wall, h_f ~ t^-2 to contact"
"""
    + CYLINDER_AND_LIQUID
    + """
[layer]
thickness_m = 0.0
shear_modulus_Pa = 9.0e4
lame_lambda_Pa = 9.0e4
[incline]
angle_deg = 10.0
[initial]
gap_m = 1.0e-5
"""
)

MAX_GAP_OVER_RADIUS = 0.01  # h*/a above which the standard case's incline angle is lowered


def build(text: str) -> simulation.Setup:
    """A `simulation.Setup` from scenario text (through a temporary file: the scenario loader is the one way in)."""
    with tempfile.TemporaryDirectory(prefix="transient-case-") as d:
        path = os.path.join(d, "case.toml")
        with open(path, "w") as f:
            f.write(text)
        return simulation.build(scenario.load(path), out_path=os.path.join(d, "out.h5"))


def standard_setup(n: int = 64, Lambda_star: float = 0.1, discretisation: str = "spectral", angle_deg: float = 10.0):
    """The standard relaxation case as a `simulation.Setup` (reference units inside). Finite volumes use
    map scale c = 3 (their far-field cells are then 4x finer than with c = 1, which the spectral grid
    does not need). The incline angle changes only SI values: in reference units the case depends on
    Lambda* alone."""
    # moderate scenario's layer thickness; Lambda* ~ (2G + lambda)^(-1/5) fixes the modulus
    base = params.Parameters.from_flat(**{**params.MODERATE, "angle_deg": angle_deg})
    modulus = params.MODERATE["shear_modulus"] * (cf.buoyancy_closed_form(base).Lambda_star / Lambda_star) ** 5
    return build(
        STANDARD.format(
            Lambda_star=Lambda_star,
            modulus=repr(modulus),
            n=n,
            discretisation=discretisation,
            angle=repr(float(angle_deg)),
            map_scale=3.0 if discretisation == "finite_volume" else 1.0,
        )
    )


def case_angle(Lambda_star: float) -> float:
    """Incline angle [deg]: 10, or lower where 10 degrees gives h*/a > MAX_GAP_OVER_RADIUS
    (h*/a = B^6/(2 A^2) Lambda*^2 tan^2(alpha) exactly, from the closed forms)."""
    c = cf.B**6 / (2.0 * cf.A**2)
    tan = min(math.tan(math.radians(10.0)), math.sqrt(MAX_GAP_OVER_RADIUS / c) / Lambda_star)
    return 10.0 if tan >= math.tan(math.radians(10.0)) else math.degrees(math.atan(tan))


def case_setup(n: int, Lambda_star: float, angle: float | None = None) -> simulation.Setup:
    """The standard case at this grid and compliance, at `angle` (default: `case_angle`)."""
    return standard_setup(n, Lambda_star, angle_deg=case_angle(Lambda_star) if angle is None else angle)


def rigid_setup() -> simulation.Setup:
    """Control with genuine physical contact: a rigid wall from gap_m = 10 um, h_f/h_0 = (1 + t/gap time)^-2,
    so the film reaches the contact threshold 0.01 h_0 at 9 gap times."""
    return build(RIGID)


__all__ = ["MODERATE", "RIGID", "STANDARD", "build", "case_angle", "case_setup", "rigid_setup", "standard_setup"]
