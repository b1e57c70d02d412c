import dataclasses
import math

import pytest

from transient import ParameterError, Parameters

# (field, bad value, fragment of the allowed range in the message)
BAD = (
    [
        (f, v, allowed)
        for f in ("radius", "cylinder_density", "liquid_density", "viscosity", "shear_modulus", "gravity")
        for v, allowed in (
            (0.0, "(0, inf)"),
            (-1.0, "(0, inf)"),
            (math.nan, "finite"),
            (math.inf, "finite"),
            ("1", "finite"),
        )
    ]
    + [
        (f, v, allowed)
        for f in ("layer_thickness", "lame_lambda")
        for v, allowed in ((-1e-6, "[0, inf)"), (math.nan, "finite"), (-math.inf, "finite"), (True, "finite"))
    ]
    + [
        ("angle_deg", 0.0, "(0, 90)"),
        ("angle_deg", 90.0, "(0, 90)"),
        ("angle_deg", -10.0, "(0, 90)"),
        ("angle_deg", math.nan, "finite"),
        ("cylinder_density", 1000.0, "must sink"),  # equal to the liquid's
        ("cylinder_density", 900.0, "must sink"),
    ]
)


@pytest.mark.parametrize("field,value,allowed", BAD)
def test_bad_parameter_names_field_value_and_range(base_flat, field, value, allowed):
    with pytest.raises(ParameterError) as e:
        Parameters.from_flat(**{**base_flat, field: value})
    assert e.value.field == field
    msg = str(e.value)
    assert field in msg and allowed in msg
    assert (repr(value) in msg) or (repr(float(value)) in msg)


def test_missing_and_unknown_fields(base_flat):
    del base_flat["viscosity"]
    with pytest.raises(ParameterError, match="viscosity"):
        Parameters.from_flat(**base_flat)
    with pytest.raises(ParameterError, match="radiu"):
        Parameters.from_flat(**{**base_flat, "viscosity": 1.0, "radiu": 1.0})


def test_parameters_are_immutable_and_round_trip(base_flat):
    p = Parameters.from_flat(**base_flat)
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.gravity = 1.0
    assert Parameters.from_flat(**p.flat()) == p
    assert p.layer.kappa == pytest.approx(1e-4 / 9e5, rel=1e-15)
    assert p.weight == pytest.approx(1500 * 9.81 * math.pi * 25e-6, rel=1e-15)
