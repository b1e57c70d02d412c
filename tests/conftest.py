import os
import sys

os.environ.setdefault("MPLBACKEND", "Agg")
if "numpy" in sys.modules:  # configure() below could no longer give NumPy's BLAS one thread, as the command does
    raise RuntimeError(
        "NumPy was imported before tests/conftest.py (by a pytest plugin?): its BLAS would run one thread per core "
        "in each test process; disable that plugin in pyproject.toml's addopts, as for jaxtyping"
    )

import pytest  # noqa: E402

import transient  # noqa: E402
import transient.process  # noqa: E402

transient.process.configure()  # the tests' process set up as the `transient` command sets up its own

BASE = dict(
    radius=5e-3,
    cylinder_density=2500.0,
    liquid_density=1000.0,
    viscosity=1.0,
    layer_thickness=1e-4,
    shear_modulus=3e5,
    lame_lambda=3e5,
    angle_deg=10.0,
    gravity=9.81,
    wall_law="winkler",  # the thin Winkler law: these families vary the moduli far outside the thin law's validity
)


@pytest.fixture
def base_flat():
    return dict(BASE)


def params_with_lambda_star(target: float, **over) -> "transient.Parameters":
    """Parameters whose closed-form Lambda* equals target, by scaling the layer's moduli (Lambda* ~ (2G+lambda)^(-1/5))."""
    p = transient.Parameters.from_flat(**{**BASE, **over})
    L0 = transient.closed_forms.buoyancy_closed_form(p).Lambda_star
    k = (L0 / target) ** 5
    return p.replace(shear_modulus=p.layer.shear_modulus * k, lame_lambda=p.layer.lame_lambda * k)


def winkler_layer_with_lambda_star(target: float) -> dict:
    """A scenario's [layer] table (Winkler) whose closed-form Lambda* equals target (`params_with_lambda_star`)."""
    p = params_with_lambda_star(target)
    return dict(
        model="winkler",
        thickness_m=p.layer.thickness,
        shear_modulus_Pa=p.layer.shear_modulus,
        lame_lambda_Pa=p.layer.lame_lambda,
    )
