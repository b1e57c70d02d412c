"""The fit's gradients: the implicit-function-theorem derivatives of a steady state (`fitting.sensitivity`) against
central finite differences of the same discrete steady state (Newton from the root on its grid, `steady.resolve`),
for each wall law and both formulations of the direct solve.

Tolerance 1e-6 relative (to the column's largest entry): the differences' truncation error at a relative step 1e-5
is ~1e-10 and their round-off ~1e-16/1e-5 times the residual's conditioning (~1e-9 measured); a wrong term in the
chain (a missed dependence of the scales or of the operator) is O(1).
"""

import numpy as np
import pytest

from transient.fitting.sensitivity import FIELDS, sensitivities
from transient.io.scenario import load
from transient.models.steady import resolve, steady_state
from transient.physics.laws.exact import kernel, kernel_derivatives
from transient.physics.params import Parameters

from ..helpers import SCENARIOS

STEP = 1e-5


def _differences(state, fields):
    p = state.parameters
    base = {k: v for k, v in p.flat().items() if k not in ("lame_lambda", "youngs_modulus")}
    out = {}
    for f in fields:
        v, h = base[f], STEP * base[f]
        ends = []
        for x in (v + h, v - h):
            q = Parameters.from_flat(**{**base, f: x, "wall_law": p.wall_law})
            s = resolve(state, q)
            ends.append(np.array([s.u_c, s.omega, s.h_f, s.h_min]))
        out[f] = (ends[0] - ends[1]) / (2 * h)
    return out


@pytest.mark.parametrize(
    "scenario, formulation, fields",
    [
        ("moderate_compliance.toml", "gap", FIELDS),  # Winkler
        ("incompressible_gel.toml", "gap", [f for f in FIELDS if f != "poisson_ratio"]),  # nu = 1/2: its end
        ("thick_coating.toml", "contact", ["layer_thickness", "shear_modulus", "poisson_ratio", "angle_deg", "radius"]),
    ],
)
def test_steady_gradients_equal_finite_differences_of_the_discrete_steady_state(scenario, formulation, fields):
    state = steady_state(load(f"{SCENARIOS}/{scenario}").parameters)
    assert state.root.formulation == formulation
    s = sensitivities(state)
    assert np.allclose(s.values, [state.u_c, state.omega, state.h_f, state.h_min], rtol=1e-12, atol=0)
    for f, fd in _differences(state, fields).items():
        j = FIELDS.index(f)
        err = np.abs(s.jacobian[:, j] - fd) / max(np.max(np.abs(fd)), 1e-300)
        assert np.all(err < 1e-6), (f, err)


def test_the_kernels_derivatives_equal_finite_differences():
    """dK/dt and dK/dnu in closed form (the exact layer's operator derivatives are built from them) against
    central differences (steps 1e-6 t and 1e-6: truncation ~1e-12, round-off ~1e-10; tolerance 1e-7)."""
    for nu in (0.0, 0.3, 0.45, 0.49):
        for t in (1e-4, 0.03, 0.3, 0.49, 0.51, 1.7, 6.0):
            K_t, K_nu = kernel_derivatives(t, nu)
            h = 1e-6 * t
            assert abs(K_t - (kernel(t + h, nu) - kernel(t - h, nu)) / (2 * h)) < 1e-7 * max(1.0, abs(K_t))
            d = (kernel(t, nu + 1e-6) - kernel(t, nu - 1e-6)) / 2e-6
            assert abs(K_nu - d) < 1e-7 * max(1.0, abs(K_nu))


@pytest.mark.parametrize(
    "pair",
    [
        {"layer.youngs_modulus_Pa": 2.5e5, "layer.poisson_ratio": 0.3},
        {"layer.shear_modulus_Pa": 9e4, "layer.lame_lambda_Pa": 9e4},
        {"layer.shear_modulus_Pa": 9e4, "layer.poisson_ratio": 0.45},
    ],
)
def test_a_free_elastic_constant_maps_to_the_shear_modulus_and_poisson_ratio(pair):
    """`field_jacobian` against central differences of the scenario's own conversion (`Layer.from_moduli`, through
    `Scenario.replace`), relative step 1e-6: agreement to 1e-8 of the column's scale."""
    from transient.fitting.parameters import field_jacobian

    sc = load(f"{SCENARIOS}/moderate_compliance.toml").replace(pair)
    J = field_jacobian(sc, list(pair))
    for j, (key, value) in enumerate(pair.items()):
        h = 1e-6 * value
        up, down = (sc.replace({**pair, key: value + s}).parameters.flat() for s in (h, -h))
        for f in ("shear_modulus", "poisson_ratio"):
            fd = (up[f] - down[f]) / (2 * h)
            scale = max(abs(fd), abs(J[FIELDS.index(f), j]), 1e-300 if f == "poisson_ratio" else 1.0)
            assert abs(J[FIELDS.index(f), j] - fd) <= 1e-8 * max(scale, 1e-12), (key, f)
