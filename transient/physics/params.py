"""Physical parameters in SI units: immutable, validated on construction (no JAX here)."""

from __future__ import annotations

import copy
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


def _poisson(value) -> float:
    """A Poisson ratio in [0, 1/2] (1/2: incompressible)."""
    return check_range("poisson_ratio", _number("poisson_ratio", value), 0.0, 0.5, closed_lo=True, error=ParameterError)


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


def wall_law_choices() -> tuple[str, ...]:
    """Values of the layer's `model`: "auto" (the cheapest accurate law, `physics.laws.choose`) or a registered wall
    law's name (`physics.laws.names`)."""
    from .laws import names  # the laws import this module

    return ("auto", *names())


@dataclasses.dataclass(frozen=True)
class Layer:
    """Elastic coating bonded to a rigid base: thickness [m] (0 = rigid wall), shear modulus G [Pa], Poisson ratio nu
    in [0, 1/2] (1/2: incompressible), and the wall law asked for (`wall_law_choices`)."""

    thickness: float
    shear_modulus: float
    poisson_ratio: float
    model: str = "auto"

    def __post_init__(self):
        object.__setattr__(self, "thickness", _non_negative("layer_thickness", self.thickness))
        object.__setattr__(self, "shear_modulus", _positive("shear_modulus", self.shear_modulus))
        object.__setattr__(self, "poisson_ratio", _poisson(self.poisson_ratio))
        if self.model not in wall_law_choices():
            raise ParameterError("wall_law", self.model, f"one of {list(wall_law_choices())}")
        if self.model != "auto":
            from .laws import get

            get(self.model).check_layer(self)

    @classmethod
    def from_moduli(
        cls, thickness, shear_modulus=None, lame_lambda=None, youngs_modulus=None, poisson_ratio=None, model="auto"
    ) -> Layer:
        """From the thickness and one pair of elastic constants: (G, lambda), (G, nu) or (E, nu) [Pa, Pa or -]."""
        values = {
            "shear_modulus": shear_modulus,
            "lame_lambda": lame_lambda,
            "youngs_modulus": youngs_modulus,
            "poisson_ratio": poisson_ratio,
        }
        given = {k for k, v in values.items() if v is not None}
        pairs = (
            {"shear_modulus", "lame_lambda"},
            {"shear_modulus", "poisson_ratio"},
            {"youngs_modulus", "poisson_ratio"},
        )
        if given not in pairs:
            field = sorted(given - {"shear_modulus", "poisson_ratio"} or given or {"shear_modulus"})[0]
            raise ParameterError(
                field,
                values[field],
                f"exactly one pair of elastic constants: (shear_modulus, lame_lambda), (shear_modulus, poisson_ratio) "
                f"or (youngs_modulus, poisson_ratio); given: {sorted(given)}",
            )
        if "lame_lambda" in given:
            G = _positive("shear_modulus", shear_modulus)
            lam = _non_negative("lame_lambda", lame_lambda)
            nu = lam / (2.0 * (lam + G))
        elif "youngs_modulus" in given:
            E = _positive("youngs_modulus", youngs_modulus)
            nu = _poisson(poisson_ratio)
            G = E / (2.0 * (1.0 + nu))
        else:
            G, nu = shear_modulus, poisson_ratio
        return cls(thickness, G, nu, model)

    @property
    def compliant(self) -> bool:
        """Whether there is a layer at all (thickness > 0)."""
        return self.thickness > 0

    @property
    def lame_lambda(self) -> float:
        """Lame's first parameter 2 G nu/(1 - 2 nu) [Pa]; inf when incompressible."""
        nu = self.poisson_ratio
        return math.inf if nu == 0.5 else 2.0 * self.shear_modulus * nu / (1.0 - 2.0 * nu)

    @property
    def youngs_modulus(self) -> float:
        """E = 2 G (1 + nu) [Pa]."""
        return 2.0 * self.shear_modulus * (1.0 + self.poisson_ratio)

    @property
    def kappa(self) -> float:
        """Winkler compliance h_e/(2G + lambda) = h_e (1 - 2 nu)/(2 G (1 - nu)) [m/Pa]: 0 when incompressible."""
        nu = self.poisson_ratio
        return self.thickness * (1.0 - 2.0 * nu) / (2.0 * self.shear_modulus * (1.0 - nu))

    @property
    def bending(self) -> float:
        """Incompressible thin-layer compliance h_e^3/(3G) [m^3/Pa]: opening = -(h_e^3/(3G)) p_xx."""
        return self.thickness**3 / (3.0 * self.shear_modulus)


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
        return self.angle_deg * (math.pi / 180.0)  # math.radians's own product, in arithmetic a traced value takes


@dataclasses.dataclass(frozen=True)
class Parameters:
    """Everything the physics needs, SI units."""

    cylinder: Cylinder
    liquid: Liquid
    layer: Layer
    incline: Incline
    gravity: float = 9.81

    wall_law: str = dataclasses.field(init=False, compare=False, repr=False, default="rigid")
    """The law the layer is modelled by (`physics.laws.choose`): rigid, winkler, incompressible or elastic_layer."""
    wall_law_reason: str = dataclasses.field(init=False, compare=False, repr=False, default="")
    """Why: the numbers that decided it."""

    def __post_init__(self):
        object.__setattr__(self, "gravity", _positive("gravity", self.gravity))
        if self.cylinder.density <= self.liquid.density:
            raise ParameterError(
                "cylinder_density",
                self.cylinder.density,
                f"(liquid_density = {self.liquid.density!r}, inf): the cylinder must sink",
            )
        from .closed_forms import check_scales  # closed_forms and laws import this module
        from .laws import choose

        law, reason = choose(self)
        object.__setattr__(self, "wall_law", law)
        object.__setattr__(self, "wall_law_reason", reason)
        check_scales(self)

    @classmethod
    def from_flat(cls, **values) -> Parameters:
        """Build from the flat SI names used in scenarios and JSON (see `FLAT_FIELDS`)."""
        missing = [k for k in FLAT_FIELDS if k not in values and k not in OPTIONAL_FIELDS]
        if missing:
            raise ParameterError(missing[0], None, "a value (missing)")
        unknown = sorted(set(values) - set(FLAT_FIELDS))
        if unknown:
            raise ParameterError(unknown[0], values[unknown[0]], f"one of the keys {list(FLAT_FIELDS)}")
        return cls(
            cylinder=Cylinder(values["radius"], values["cylinder_density"]),
            liquid=Liquid(values["liquid_density"], values["viscosity"]),
            layer=Layer.from_moduli(
                values["layer_thickness"],
                **{k: values[k] for k in ELASTIC_FIELDS if k in values},
                model=values.get("wall_law", "auto"),
            ),
            incline=Incline(values["angle_deg"]),
            gravity=values.get("gravity", 9.81),
        )

    def traced(self, **fields) -> Parameters:
        """A copy with some of the `NUMERIC_FIELDS` set to values unchecked (JAX tracers: the fit differentiates the
        scale formulas through them), the wall law kept. Not for solving: nothing is validated."""
        parts = {"cylinder": self.cylinder, "liquid": self.liquid, "layer": self.layer, "incline": self.incline}
        out = copy.copy(self)
        for name, value in fields.items():
            part, attr = NUMERIC_FIELDS[name]
            if part is None:  # held by the parameters themselves
                object.__setattr__(out, attr, value)
                continue
            parts[part] = copy.copy(parts[part])
            object.__setattr__(parts[part], attr, value)
        for part, obj in parts.items():
            object.__setattr__(out, part, obj)
        return out

    def flat(self) -> dict:
        """The inputs under their flat SI names."""
        return {
            "radius": self.cylinder.radius,
            "cylinder_density": self.cylinder.density,
            "liquid_density": self.liquid.density,
            "viscosity": self.liquid.viscosity,
            "layer_thickness": self.layer.thickness,
            "shear_modulus": self.layer.shear_modulus,
            "poisson_ratio": self.layer.poisson_ratio,
            "wall_law": self.layer.model,
            "angle_deg": self.incline.angle_deg,
            "gravity": self.gravity,
        }

    def replace(self, **flat_values) -> Parameters:
        """A copy with some flat fields changed (elastic constants given as any one pair replace the layer's)."""
        base = self.flat()
        if set(flat_values) & set(ELASTIC_FIELDS):
            for k in ELASTIC_FIELDS:
                base.pop(k, None)
            if set(flat_values) & set(ELASTIC_FIELDS) == {"lame_lambda"}:
                base["shear_modulus"] = self.layer.shear_modulus
            if set(flat_values) & set(ELASTIC_FIELDS) <= {"youngs_modulus", "shear_modulus"}:
                base["poisson_ratio"] = self.layer.poisson_ratio
        return Parameters.from_flat(**{**base, **flat_values})

    @property
    def rho_star(self) -> float:
        """Density excess rho_c - rho_f [kg/m^3]."""
        return self.cylinder.density - self.liquid.density

    @property
    def weight(self) -> float:
        """Net (buoyant) weight per unit length, rho* g pi a^2 [N/m]."""
        return self.rho_star * self.gravity * math.pi * self.cylinder.radius**2


NUMERIC_FIELDS = {
    "radius": ("cylinder", "radius"),
    "cylinder_density": ("cylinder", "density"),
    "liquid_density": ("liquid", "density"),
    "viscosity": ("liquid", "viscosity"),
    "layer_thickness": ("layer", "thickness"),
    "shear_modulus": ("layer", "shear_modulus"),
    "poisson_ratio": ("layer", "poisson_ratio"),
    "angle_deg": ("incline", "angle_deg"),
    "gravity": (None, "gravity"),
}
"""The numbers that define the parameters, by flat name: (part, attribute) where each is held (`traced`; part None:
`Parameters` itself)."""

FLAT_FIELDS = {
    "radius": "m",
    "cylinder_density": "kg/m^3",
    "liquid_density": "kg/m^3",
    "viscosity": "Pa s",
    "layer_thickness": "m",
    "shear_modulus": "Pa",
    "lame_lambda": "Pa",
    "youngs_modulus": "Pa",
    "poisson_ratio": "1",
    "wall_law": "",
    "angle_deg": "deg",
    "gravity": "m/s^2",
}
"""Flat SI names of the inputs and their units (wall_law: a name from `wall_law_choices`)."""

ELASTIC_FIELDS = ("shear_modulus", "lame_lambda", "youngs_modulus", "poisson_ratio")
"""The layer's elastic constants: give one pair, (G, lambda), (G, nu) or (E, nu)."""
OPTIONAL_FIELDS = ("gravity", "wall_law", *ELASTIC_FIELDS)

MODERATE: dict = {
    "radius": 5e-3,
    "cylinder_density": 2500.0,
    "liquid_density": 1000.0,
    "viscosity": 1.0,
    "layer_thickness": 3e-5,
    "shear_modulus": 9e4,
    "lame_lambda": 9e4,
    "angle_deg": 10.0,
    "wall_law": "winkler",
}
"""The default scenario's inputs (scenarios/moderate_compliance.toml) under their flat SI names: the family the
figures and the standard cases vary (the Winkler layer, asked for by name as the scenario does)."""
