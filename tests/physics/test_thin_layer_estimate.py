"""The exact layer's stand-in closed form (`closed_forms.thin_layer_estimate`) is continuous in nu up to 1/2.

It used to be the nearer thin law's closed form: Winkler's until nu = 1/2 exactly, whose gap vanishes with kappa, so
Lambda* read 0.42, 5.4, 2e4, 1.4e6 for nu -> 0.4999999999 and then 0.05 at 0.5, and the end time followed."""

import math

import numpy as np
import pytest

import transient
from transient.physics import closed_forms as cf

LAYER = dict(
    radius=5e-3,
    cylinder_density=2500.0,
    liquid_density=1000.0,
    viscosity=1.0,
    layer_thickness=3e-5,
    shear_modulus=9e4,
    angle_deg=10.0,
)


def exact(nu):
    return transient.Parameters.from_flat(**LAYER, poisson_ratio=nu, wall_law="elastic_layer")


def test_the_estimate_tends_to_the_incompressible_closed_form_as_nu_tends_to_one_half():
    """The departure from nu = 1/2 falls in proportion to 1/2 - nu (kappa ~ (1 - 2 nu)), with no jump: each decade
    closer divides it by ~10 (8-12 allowed: the bending coefficient b(nu) moves at the same order), and at
    1/2 - 1e-10 it is ~1e-8 in Lambda*, h_f and the time scale l/u_c (below 1e-7 asked: the old jump there was a
    factor 3e7 in Lambda*)."""
    half = cf.buoyancy_closed_form(exact(0.5))
    inc = cf.buoyancy_closed_form(transient.Parameters.from_flat(**LAYER, poisson_ratio=0.5, wall_law="incompressible"))
    assert half.h_f == pytest.approx(inc.h_f, rel=1e-12) and half.u_c == pytest.approx(inc.u_c, rel=1e-12)
    gaps = 10.0 ** -np.arange(3, 11)
    dev = []
    for g in gaps:
        c = cf.buoyancy_closed_form(exact(0.5 - g))
        t, t_half = cf.contact_length(5e-3, c.h_f) / c.u_c, cf.contact_length(5e-3, half.h_f) / half.u_c
        dev.append(max(abs(c.Lambda_star / half.Lambda_star - 1), abs(c.h_f / half.h_f - 1), abs(t / t_half - 1)))
    ratios = np.array(dev[:-1]) / np.array(dev[1:])
    assert np.all((ratios > 8) & (ratios < 12)), ratios
    assert dev[-1] < 1e-7


def test_the_estimate_is_winklers_closed_form_up_to_nu_one_quarter():
    """b(nu) = nu (4 nu - 1)/(6 G (1 - nu)^2) is zero at nu = 1/4 and negative below: only the Winkler term."""
    for nu in (0.0, 0.2, 0.25):
        c = cf.buoyancy_closed_form(exact(nu))
        w = cf.buoyancy_closed_form(transient.Parameters.from_flat(**LAYER, poisson_ratio=nu, wall_law="winkler"))
        assert c.law == "winkler"
        assert c.h_f == pytest.approx(w.h_f, rel=1e-12) and c.u_c == pytest.approx(w.u_c, rel=1e-12)


@pytest.mark.parametrize("nu", [0.3, 0.45, 0.49, 0.4999])
def test_the_estimate_satisfies_both_balances(nu):
    """Recomputed here from docs/wall_laws.md section 4: the drag balance W sin(alpha) = 2 sqrt2 pi mu u_c (a/h)^(1/2)
    and the lift balance W cos(alpha) = (2 mu u_c a/h) (3pi/8 Lambda_w + 45pi/16 Lambda_b), Lambda_w = kappa mu u_c
    l/h^3, Lambda_b = b h_e^3 mu u_c/(l h^3), to round-off (the bisection stops at 1e-15 in log h)."""
    p = exact(nu)
    c = cf.buoyancy_closed_form(p)
    a, mu, h, u = 5e-3, 1.0, c.h_f, c.u_c
    G, he = p.layer.shear_modulus, p.layer.thickness
    kappa = he * (1 - 2 * nu) / (2 * G * (1 - nu))
    b = nu * (4 * nu - 1) / (6 * G * (1 - nu) ** 2) * he**3
    l = math.sqrt(2 * a * h)
    W = p.weight
    alpha = math.radians(10.0)
    assert W * math.sin(alpha) == pytest.approx(2 * math.sqrt(2) * math.pi * mu * u * math.sqrt(a / h), rel=1e-12)
    lift = (
        2 * mu * u * a / h * (3 * math.pi / 8 * kappa * mu * u * l / h**3 + 45 * math.pi / 16 * b * mu * u / (l * h**3))
    )
    assert lift == pytest.approx(W * math.cos(alpha), rel=1e-12)
    assert c.law == "thin_layer"


def test_the_run_plan_is_continuous_in_nu(tmp_path):
    """The planned end time [s] (a multiple of the time scale) at nu = 1/2 - 1e-10 and at 1/2 agree to 1e-7, as
    the scales do (it was 2.3e-5 s at 1/2 - 1e-10)."""
    from transient.simulation.plans import plan

    from ..helpers import write_scenario

    ends = []
    for nu in (0.4999999999, 0.5):
        path = write_scenario(
            tmp_path / f"s{nu}.toml",
            cylinder={"radius_m": 5e-3, "density_kg_m3": 2500.0},
            liquid={"density_kg_m3": 1000.0, "viscosity_Pa_s": 1.0},
            layer={"model": "elastic_layer", "thickness_m": 3e-5, "shear_modulus_Pa": 9e4, "poisson_ratio": nu},
            incline={"angle_deg": 10.0},
        )
        pl = plan(transient.load_scenario(path))
        ends.append(pl.t_save[-1] * pl.ref.t)
    assert ends[0] == pytest.approx(ends[1], rel=1e-7)
