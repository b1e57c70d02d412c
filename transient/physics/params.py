"""Physical parameters in SI units: immutable, validated on construction (no JAX here)."""

from __future__ import annotations

import dataclasses
import math

from ..errors import ParameterError, check_range


def _number(field: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(field, value, "a finite real number")
    value = float(value)
    if not math.isfinite(value):
        raise ParameterError(field, value, "a finite real number")
    return value


def _positive(field: str, value) -> float:
    return check_range(field, _number(field, value), 0.0, math.inf, error=ParameterError)


def _non_negative(field: str, value) -> float:
    return check_range(field, _number(field, value), 0.0, math.inf, closed_lo=True, error=ParameterError)


@dataclasses.dataclass(frozen=True)
class Cylinder:
    """Rigid cylinder: radius [m], density [kg/m^3]."""

    radius: float
    density: float

    def __post_init__(self):
        object.__setattr__(self, "radius", _positive("radius", self.radius))
        object.__setattr__(self, "density", _positive("cylinder_density", self.density))


@dataclasses.dataclass(frozen=True)
class Liquid:
    """Newtonian liquid: density [kg/m^3], dynamic viscosity [Pa s]."""

    density: float
    viscosity: float

    def __post_init__(self):
        object.__setattr__(self, "density", _positive("liquid_density", self.density))
        object.__setattr__(self, "viscosity", _positive("viscosity", self.viscosity))


@dataclasses.dataclass(frozen=True)
class Layer:
    """Thin elastic (Winkler) coating: thickness [m] (0 = rigid wall), shear modulus G [Pa], Lame lambda [Pa]."""

    thickness: float
    shear_modulus: float
    lame_lambda: float

    def __post_init__(self):
        object.__setattr__(self, "thickness", _non_negative("layer_thickness", self.thickness))
        object.__setattr__(self, "shear_modulus", _positive("shear_modulus", self.shear_modulus))
        object.__setattr__(self, "lame_lambda", _non_negative("lame_lambda", self.lame_lambda))

    @property
    def kappa(self) -> float:
        """Winkler compliance h_e/(2G + lambda) [m/Pa]: delta = -kappa p."""
        return self.thickness / (2.0 * self.shear_modulus + self.lame_lambda)


@dataclasses.dataclass(frozen=True)
class Incline:
    """Incline angle [degrees], strictly between 0 and 90."""

    angle_deg: float

    def __post_init__(self):
        value = _number("angle_deg", self.angle_deg)
        if not 0.0 < value < 90.0:
            raise ParameterError("angle_deg", value, "(0, 90) degrees")
        object.__setattr__(self, "angle_deg", value)

    @property
    def alpha(self) -> float:
        """Angle [rad]."""
        return math.radians(self.angle_deg)


@dataclasses.dataclass(frozen=True)
class Parameters:
    """Everything the physics needs, SI units."""

    cylinder: Cylinder
    liquid: Liquid
    layer: Layer
    incline: Incline
    gravity: float = 9.81

    def __post_init__(self):
        object.__setattr__(self, "gravity", _positive("gravity", self.gravity))
        if self.cylinder.density <= self.liquid.density:
            raise ParameterError(
                "cylinder_density",
                self.cylinder.density,
                f"(liquid_density = {self.liquid.density!r}, inf): the cylinder must sink",
            )
        from .closed_forms import check_scales  # closed_forms imports this module

        check_scales(self)

    @classmethod
    def from_flat(cls, **values) -> Parameters:
        """Build from the flat SI names used in scenarios and JSON (see `FLAT_FIELDS`)."""
        missing = [k for k in FLAT_FIELDS if k not in values and k != "gravity"]
        if missing:
            raise ParameterError(missing[0], None, "a value (missing)")
        unknown = sorted(set(values) - set(FLAT_FIELDS))
        if unknown:
            raise ParameterError(unknown[0], values[unknown[0]], f"one of the keys {list(FLAT_FIELDS)}")
        return cls(
            cylinder=Cylinder(values["radius"], values["cylinder_density"]),
            liquid=Liquid(values["liquid_density"], values["viscosity"]),
            layer=Layer(values["layer_thickness"], values["shear_modulus"], values["lame_lambda"]),
            incline=Incline(values["angle_deg"]),
            gravity=values.get("gravity", 9.81),
        )

    def flat(self) -> dict:
        """The inputs under their flat SI names."""
        return {
            "radius": self.cylinder.radius,
            "cylinder_density": self.cylinder.density,
            "liquid_density": self.liquid.density,
            "viscosity": self.liquid.viscosity,
            "layer_thickness": self.layer.thickness,
            "shear_modulus": self.layer.shear_modulus,
            "lame_lambda": self.layer.lame_lambda,
            "angle_deg": self.incline.angle_deg,
            "gravity": self.gravity,
        }

    def replace(self, **flat_values) -> Parameters:
        """A copy with some flat fields changed."""
        return Parameters.from_flat(**{**self.flat(), **flat_values})

    @property
    def rho_star(self) -> float:
        """Density excess rho_c - rho_f [kg/m^3]."""
        return self.cylinder.density - self.liquid.density

    @property
    def weight(self) -> float:
        """Net (buoyant) weight per unit length, rho* g pi a^2 [N/m]."""
        return self.rho_star * self.gravity * math.pi * self.cylinder.radius**2


FLAT_FIELDS = {
    "radius": "m",
    "cylinder_density": "kg/m^3",
    "liquid_density": "kg/m^3",
    "viscosity": "Pa s",
    "layer_thickness": "m",
    "shear_modulus": "Pa",
    "lame_lambda": "Pa",
    "angle_deg": "deg",
    "gravity": "m/s^2",
}

MODERATE = {
    "radius": 5e-3,
    "cylinder_density": 2500.0,
    "liquid_density": 1000.0,
    "viscosity": 1.0,
    "layer_thickness": 3e-5,
    "shear_modulus": 9e4,
    "lame_lambda": 9e4,
    "angle_deg": 10.0,
}
"""The default scenario's inputs (scenarios/moderate_compliance.toml) under their flat SI names: the family the
figures and the standard cases vary."""
