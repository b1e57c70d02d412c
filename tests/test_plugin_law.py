"""A wall law added from outside the package, in this one file: a Winkler layer on a soft primer, twice as compliant
(kappa' = 2 kappa). Registered, it is a scenario's `layer.model`, and `steady`, `run` and `inspect` take it like a
shipped law; nothing else in the package knows it. Expected values: the same physics written with the shipped
Winkler law on a layer of half the moduli (2G + lambda halved, so kappa doubled), an independent route through the
code to the same equations: they must agree to round-off (1e-10 steady; the runs 1e-9, both integrated by the same
method on the same grid from the same start)."""

import math

import numpy as np
import pytest

import transient
from transient.physics import laws
from transient.physics.laws import AbstractLaw

from .helpers import write_scenario

FACTOR = 2.0


class PrimedWinkler(AbstractLaw):
    """opening = FACTOR kappa p: a Winkler mattress on a primer as compliant as itself."""

    name = "primed_winkler"
    lift_1 = 3 * math.pi / 8  # a Winkler law: the same first-order lift and spin
    beta_2 = 21 / 256
    cost = 10
    thin = False  # not a thin limit of the exact layer: the auto choice never takes it
    local = True
    compliance_label = "primed Winkler compliance [m/Pa]"

    def compliance_constant(self, p):
        return FACTOR * p.layer.kappa

    def multiplier(self, p, k):
        return self.compliance_constant(p) * np.ones_like(np.asarray(k, dtype=float))

    def dry_contact(self, p):
        return laws.get("winkler").dry_contact(p.replace(shear_modulus=p.layer.shear_modulus / FACTOR))

    def steady_operator(self, grid, shape=None):
        import jax.numpy as jnp

        return jnp.eye(grid.n + 1)

    def film_operator(self, Lambda_r, grid, slenderness, poisson_ratio):
        import jax.numpy as jnp

        from transient.physics.wall import Winkler

        return Winkler(Lambda_r=jnp.asarray(Lambda_r))


@pytest.fixture
def primed():
    law = laws.register(PrimedWinkler())
    yield law
    laws.unregister(law.name)


LAYER = {"thickness_m": 3e-5, "shear_modulus_Pa": 9e4, "lame_lambda_Pa": 9e4}  # moderate_compliance.toml's


def test_a_registered_law_is_solved_steady_like_a_shipped_one(primed):
    p = transient.Parameters.from_flat(
        radius=5e-3, cylinder_density=2500, liquid_density=1000, viscosity=1.0, layer_thickness=3e-5,
        shear_modulus=9e4, poisson_ratio=0.25, angle_deg=10, wall_law="primed_winkler",
    )  # fmt: skip
    same = p.replace(shear_modulus=9e4 / FACTOR, wall_law="winkler")
    assert p.wall_law == "primed_winkler" and p.layer.kappa * FACTOR == pytest.approx(same.layer.kappa, rel=1e-15)
    s, w = transient.steady_state(p), transient.steady_state(same)
    for k in ("u_c", "h_f", "omega", "h_min"):
        assert getattr(s, k) == pytest.approx(getattr(w, k), rel=1e-10), k
    assert s.closed.u_c == pytest.approx(w.closed.u_c, rel=1e-12)  # the base class's closed form


def test_a_registered_law_runs_in_time_and_is_read_back(primed, tmp_path):
    runs = {}
    for name, layer in (
        ("primed", {**LAYER, "model": "primed_winkler"}),
        ("winkler", {**LAYER, "model": "winkler", "shear_modulus_Pa": 9e4 / FACTOR, "lame_lambda_Pa": 9e4 / FACTOR}),
    ):
        path = write_scenario(
            tmp_path / f"{name}.toml",
            "moderate_compliance.toml",
            layer=layer,
            solver={"model": "full"},
            output={"path": str(tmp_path / f"{name}.h5"), "samples": 20},
        )
        runs[name] = transient.run(str(path))
    a, b = runs["primed"], runs["winkler"]
    assert a.status == b.status == "steady"
    for k in ("u_c", "h_f", "omega"):
        assert getattr(a.steady, k) == pytest.approx(getattr(b.steady, k), rel=1e-9), k
    tr = transient.load(str(tmp_path / "primed.h5"))
    assert tr.parameters.wall_law == "primed_winkler"
    assert np.allclose(tr.h_f, transient.load(str(tmp_path / "winkler.h5")).h_f, rtol=1e-9, atol=0)


def test_an_unregistered_law_is_refused_by_name():
    with pytest.raises(transient.ParameterError, match="primed_winkler"):
        transient.Parameters.from_flat(
            radius=5e-3, cylinder_density=2500, liquid_density=1000, viscosity=1.0, layer_thickness=3e-5,
            shear_modulus=9e4, poisson_ratio=0.25, angle_deg=10, wall_law="primed_winkler",
        )  # fmt: skip
