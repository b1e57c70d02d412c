"""The steady state in the dry contact's scales (`models.contact`) against the one in gap scales, a second solver
with other unknowns, scales and (for the exact layer) no fixed point on h_e/l; its deep states; and the dry contacts
of `physics.contact` it tends to."""

import math
import os

import numpy as np
import pytest

import transient
from transient.io import scenario
from transient.models.contact import contact_steady_state
from transient.models.steady import exact_layer_steady_state, gap_steady_state
from transient.physics.contact import dry_contact

from ..conftest import BASE
from ..helpers import SCENARIOS


@pytest.mark.parametrize("name", ["moderate_compliance.toml", "centimetre_gel.toml", "pdms_film.toml"])
def test_contact_scales_agree_with_gap_scales(name):
    """Both solvers converge on their own grids (two grids agreeing to 1e-6, `EXACT_AGREEMENT`); measured, they agree
    to 1e-11 (Winkler) and 1e-12 (the PDMS film's exact layer) in u_c, h_f and Omega. Tolerance: 1e-8, far above that
    agreement and far below any difference of model. The film's minimum and extent are read off each grid's
    interpolant (measured 1e-8 apart): to the solvers' own 1e-6."""
    p = scenario.load(os.path.join(SCENARIOS, name)).parameters
    gap = exact_layer_steady_state(p) if p.wall_law == "elastic_layer" else gap_steady_state(p)
    deep = contact_steady_state(p)
    assert deep.method == "contact" and gap.method == "gap"
    for k, tol in (("u_c", 1e-8), ("h_f", 1e-8), ("omega", 1e-8), ("h_min", 1e-6), ("half_width", 1e-6)):
        assert getattr(deep, k) == pytest.approx(getattr(gap, k), rel=tol), k


def test_a_deep_winkler_contact_is_resolved_with_nodes_at_its_edges():
    """1 degree: the cylinder sits 0.45 of the dry indentation below the surface and the pressure has a cusp at the
    outlet's constriction, which the plain map does not resolve by n = 324 (its grids differ by 7e-5). With nodes
    gathered at the film's edges two grids agree to 1e-6; the state is then the same on a finer fixed grid to 1e-7."""
    p = transient.Parameters.from_flat(**{**BASE, "angle_deg": 1.0})
    s = contact_steady_state(p)
    assert s.h_f < 0 < s.h_min and s.spatial_error <= 1e-6
    finer = contact_steady_state(p, n=s.n * 3 // 2)
    for k in ("u_c", "h_f", "omega"):
        assert getattr(finer, k) == pytest.approx(getattr(s, k), rel=1e-7), k


def test_the_film_tends_to_the_dry_winkler_contact_as_it_slows():
    """As the incline flattens (10, 3, 1 degrees; the load barely changes) the film thins against the contact and the
    pressure, the film's extent and the depth tend to the dry Winkler contact's closed form, p = (b^2 - x^2)/(2 a kappa),
    b = (3 a kappa W_n/2)^(1/3), indentation b^2/(2a) (docs/wall_laws.md section 7): each measure of the difference
    falls at every step."""
    rows = []
    for angle in (10.0, 3.0, 1.0):
        p = transient.Parameters.from_flat(**{**BASE, "angle_deg": angle})
        d, s = dry_contact(p, "winkler"), contact_steady_state(p)
        rows.append(
            (
                np.max(np.abs(s.p - d.pressure(s.x))) / d.peak_pressure,
                abs(s.half_width / d.half_width - 1),
                abs(-s.h_f / d.indentation - 1),
                s.h_min / d.half_width,
            )
        )
    rows = np.array(rows)
    assert np.all(np.diff(rows, axis=0) < 0), rows


def test_the_film_tends_to_the_hertz_contact_of_a_thick_layer_as_it_slows():
    """A 2 cm exact layer under the 5 mm cylinder (G = 100 kPa, nu = 0.3: h_e/b ~ 125, a half-space to the contact)
    as the incline flattens (10, 3, 1 degrees): the pressure, the film's extent and the thinnest film tend to the
    Hertz contact of a cylinder on a half-space (`physics.contact.hertz`), p = p_0 (1 - x^2/b^2)^(1/2),
    b^2 = 4 a W_n/(pi E*) with E* = 2G/(1 - nu), p_0 = 2 W_n/(pi b): each measure of the difference falls at every
    step (measured: the half-width 0.82, 0.30, 0.12 too wide; the pressure's largest difference 0.73, 0.55, 0.41 of
    p_0; h_min/b 0.041, 0.013, 0.005)."""
    flat = {**BASE, "wall_law": "elastic_layer", "layer_thickness": 0.02, "shear_modulus": 1e5, "poisson_ratio": 0.3}
    flat.pop("lame_lambda")
    rows = []
    for angle in (10.0, 3.0, 1.0):
        p = transient.Parameters.from_flat(**{**flat, "angle_deg": angle})
        d, s = dry_contact(p, "half_space"), contact_steady_state(p)
        assert s.spatial_error <= 1e-6
        rows.append(
            (
                np.max(np.abs(s.p - d.pressure(s.x))) / d.peak_pressure,
                abs(s.half_width / d.half_width - 1),
                s.h_min / d.half_width,
            )
        )
    rows = np.array(rows)
    assert np.all(np.diff(rows, axis=0) < 0), rows


@pytest.mark.parametrize("law", ["winkler", "incompressible", "half_space"])
def test_dry_contact_carries_its_load_and_closes_the_gap(law):
    """Each dry pressure integrates to the load W_n (in x = b sin t, where every profile is smooth: Gauss-Legendre
    in t, exact to round-off), and, where the law is local, its opening fills the indentation less the parabola: kappa p = d - x^2/(2a)
    (Winkler), -C p'' = d - x^2/(2a) (incompressible, C = h_e^3/(3G); p'' by central differences, error ~ 1e-8)."""
    over = {"layer_thickness": 1e-4}
    if law != "winkler":
        over.update(lame_lambda=None, poisson_ratio=0.5)
    flat = {**BASE, **over, "wall_law": "winkler" if law == "winkler" else "incompressible"}
    flat = {k: v for k, v in flat.items() if v is not None}
    p = transient.Parameters.from_flat(**flat)
    d = dry_contact(p, law)
    t, w = np.polynomial.legendre.leggauss(64)
    t, w = 0.5 * math.pi * t, 0.5 * math.pi * w
    load = d.half_width * np.sum(w * np.cos(t) * d.pressure(d.half_width * np.sin(t)))
    assert load == pytest.approx(p.weight * math.cos(p.incline.alpha), rel=1e-12)
    x = d.half_width * np.linspace(-0.9, 0.9, 7)
    gap_closed = d.indentation - x**2 / (2 * p.cylinder.radius)
    if law == "winkler":
        assert p.layer.kappa * d.pressure(x) == pytest.approx(gap_closed, rel=1e-12)
    elif law == "incompressible":
        e = 1e-4 * d.half_width
        pxx = (d.pressure(x + e) - 2 * d.pressure(x) + d.pressure(x - e)) / e**2
        assert -p.layer.bending * pxx == pytest.approx(gap_closed, rel=1e-6)


def test_a_near_miss_at_the_finest_grid_earns_one_grid_more():
    """`steady.finer_grid`: past EXACT_N_MAX only a change within NEAR_MISS x EXACT_AGREEMENT, or one whose geometric
    fall from the change before predicts the next within it, gets EXACT_N_NEAR; a far miss, and any change at
    EXACT_N_NEAR, is `Unresolved`."""
    from transient.models import steady as st

    reach = st.NEAR_MISS * st.EXACT_AGREEMENT
    assert st.finer_grid(216, 1e-3, "a solve") == 324
    assert st.finer_grid(st.EXACT_N_MAX, 0.5 * reach, "a near miss") == st.EXACT_N_NEAR
    # a deep Winkler contact's changes, 3.4e-4 then 3.0e-5: a fall by 11 predicts 2.7e-6 next, within reach
    assert st.finer_grid(st.EXACT_N_MAX, 3.0e-5, "a converging miss", 3.4e-4) == st.EXACT_N_NEAR
    for n, change, before in (
        (st.EXACT_N_MAX, 2 * reach, None),
        (st.EXACT_N_MAX, 3.0e-5, 6e-5),  # a fall by 2 predicts 1.5e-5: not spent on
        (st.EXACT_N_MAX, 3.0e-5, 1e-5),  # growing: no prediction
        (st.EXACT_N_NEAR, 1e-7, 1e-5),
    ):
        with pytest.raises(transient.errors.Unresolved):
            st.finer_grid(n, change, "a miss", before)
    # a solve started on the finest grid (`contact.from_gap` from a gap state at n = 324) has nothing to compare with
    with pytest.raises(transient.errors.Unresolved, match="no coarser grid to compare it with"):
        st.finer_grid(st.EXACT_N_MAX, None, "a start")


def test_a_thick_layers_thinnest_film_converges_with_the_grid():
    """A 1 mm exact layer (thick_coating.toml's, G = 101 kPa, h_e = 1.048 mm) at 3 degrees. Its thinnest film is read
    off the opening's interpolant between the nodes; the plain interpolant carried the far nodes' errors into it
    (grids 216 and 324 differed by 2.3e-6 in h_min, by 4e-14 in u_c). Weighted (`WholeLine.opening_interpolation`) two
    grids agree by n = 216, and a fixed finer grid (n = 486, the solver's own convergence study) gives the same u_c,
    h_f, Omega and h_min to 1e-7."""
    from transient.io.scenario import load

    sc = load(f"{SCENARIOS}/thick_coating.toml")
    changes = {"incline.angle_deg": 3.0, "layer.shear_modulus_Pa": 101428.0, "layer.thickness_m": 1.04818e-3}
    p = sc.replace(changes).parameters
    s = contact_steady_state(p)
    assert s.n <= 216 and s.spatial_error < 1e-6
    finer = contact_steady_state(p, n=486)
    for k in ("u_c", "h_f", "omega", "h_min"):
        assert getattr(finer, k) == pytest.approx(getattr(s, k), rel=1e-7), k


def test_a_thin_gel_whose_contact_walk_fails_is_solved_in_contact_scales_from_its_gap_state():
    # The laboratory map's point 202 (10 um of nu = 1/2 gel at E = 1 MPa under the 2 cm cylinder): the contact walk
    # fails at its shallow start, the exact layer's gap-scaled fixed point converges; the contact-scaled Newton
    # started from it (`contact.from_gap`) is another formulation of the same discrete physics (other unknowns,
    # scales and grid), so they agree to the fixed point's own tolerance (measured 3e-11 to 2e-10; asked 1e-8), and
    # its root is the one the fit differentiates.
    from transient.fitting.sensitivity import sensitivities
    from transient.studies import laboratory

    flat = dict(poisson_ratio=0.5, layer_thickness=1e-5, youngs_modulus=1e6, radius=0.02, viscosity=0.01)
    p = transient.Parameters.from_flat(**laboratory.FIXED, **flat, wall_law="auto")
    assert p.wall_law == "elastic_layer"
    with pytest.raises(transient.NonConvergence):
        contact_steady_state(p)
    gap = exact_layer_steady_state(p)
    s = transient.steady_state(p)
    assert s.method == "contact" and s.root is not None and s.spatial_error <= 1e-6
    for k in ("u_c", "h_f", "beta"):
        assert getattr(s, k) == pytest.approx(getattr(gap, k), rel=1e-8), k
    assert np.all(np.isfinite(sensitivities(s).jacobian))


def test_a_sampling_too_coarse_for_the_pressure_is_found_and_refined(monkeypatch):
    """pdms_film.toml's steady state with the exact layer's operator sampled 16 times more coarsely than its default
    (`elastic_layer.SPACING`): the refined solve's check of its sampling (one level finer, on its own pressure) finds
    the difference, refines the sampling until two levels agree, and lands within its reported spatial error of the
    state at the default sampling (the expected value: the same solver on an adequate sampling, whose own check
    passed at its first level). Measured: the coarse state on the same grid is off by 0.1; the checked one, on the
    grid the refinement chose, within 7e-11. Without the check the test fails."""
    from transient.physics.laws import elastic_layer

    p = scenario.load(f"{SCENARIOS}/pdms_film.toml").parameters
    fine = contact_steady_state(p)
    assert fine.root.grid.sampling == 0 and fine.spatial_error <= 1e-6
    monkeypatch.setattr(elastic_layer, "SPACING", 16 * elastic_layer.SPACING)
    elastic_layer._sampled.cache_clear()
    try:
        coarse = contact_steady_state(p, n=fine.n)
        s = contact_steady_state(p)
    finally:
        elastic_layer._sampled.cache_clear()
    off = max(abs(coarse.u_c / fine.u_c - 1), abs(coarse.h_min / fine.h_min - 1), abs(coarse.beta / fine.beta - 1))
    assert off > 1e-3, off  # the coarse sampling alone is visibly wrong
    assert s.root.grid.sampling >= 1 and s.spatial_error <= 1e-6
    for k in ("u_c", "h_min", "beta"):
        assert getattr(s, k) == pytest.approx(getattr(fine, k), rel=2 * 1e-6), k


@pytest.mark.parametrize("tau", [2.0, 1e4])
def test_the_finer_opening_is_the_finer_operators_product(tau):
    """`ElasticLayerLaw.finer_opening` (one column's work on the pressure itself) against the operator built one
    sampling level finer, times the same pressure: the same sums, to round-off (1e-13), on a box alone (h_e/l = 2)
    and with a thick layer's low wavenumbers and far pressure taken apart (1e4)."""
    import dataclasses

    from transient.discretisation.grids import WholeLine
    from transient.physics.laws import elastic_layer

    grid, shape = WholeLine(48, 1.3, (-0.6, 0.5, 0.2)), (tau, 0.45)
    assert (elastic_layer._sampling(grid, tau)[2] is None) == (tau < 10)
    P = np.concatenate([[0.0], np.exp(-(grid.X[1:-1] ** 2)), [0.0]])
    finer = elastic_layer._influence(dataclasses.replace(grid, sampling=1), *shape)
    opening = elastic_layer.ELASTIC_LAYER.finer_opening(grid, shape, P)
    assert np.max(np.abs(opening - finer @ P)) < 1e-13 * np.max(np.abs(finer @ P))
