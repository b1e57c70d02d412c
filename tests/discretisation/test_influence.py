"""The exact layer's influence operator: against an independent quadrature, and its thin-layer limits in the steady
sliding problem."""

import numpy as np
import pytest
from scipy.integrate import quad

from transient.discretisation.grids import Truncated, WholeLine
from transient.discretisation.influence import layer_multiplier, reach_for, truncated_operator, whole_line_operator
from transient.physics.laws.elastic_layer import _sampling


@pytest.mark.parametrize("tau, nu", [(0.1, 0.3), (1.0, 0.3), (1.0, 0.5), (5.0, 0.45)])
def test_operator_matches_a_quadrature_of_the_multiplier(tau, nu):
    # For P0 = 2X/(1 + X^2)^2 (Fourier transform -i pi k e^{-|k|}) the opening is int_0^inf m(k) k e^{-k} sin(kX) dk,
    # a 1-D oscillatory quadrature independent of the FFT construction; measured agreement ~1e-13, tolerance 1e-10.
    grid = WholeLine(64)
    A = whole_line_operator(grid, lambda k: layer_multiplier(k, tau, nu))
    X = grid.X[1:-1]
    P0 = np.concatenate([[0.0], 2 * X / (1 + X**2) ** 2, [0.0]])
    opening = (A @ P0)[1:-1]
    sel = np.abs(X) < 20
    m = lambda k: float(layer_multiplier(np.array([k]), tau, nu)[0])  # noqa: E731
    ref = np.array([quad(lambda k: m(k) * k * np.exp(-k), 0, 60, weight="sin", wvar=x, limit=400)[0] for x in X[sel]])
    assert np.max(np.abs(opening[sel] - ref)) < 1e-10 * np.max(np.abs(ref))


@pytest.mark.parametrize("tau, nu", [(50.0, 0.5), (1e4, 0.3), (1e6, 0.5)])
def test_a_thick_layers_operator_carries_its_low_wavenumbers_and_far_pressure(tau, nu):
    # An even pressure carries the k = 0 end of the multiplier, which for a thick layer varies over k ~ 1/tau: a
    # periodic box's sum must be many thicknesses wide (`BOX_PER_SLENDERNESS`, tau = 50), or the low wavenumbers and
    # the pressure beyond a narrow box taken apart (`discretisation.thick`, tau = 1e4 and 1e6). Two pressures, against
    # one-dimensional quadratures of the multiplier independent of the FFT, the panels and the real-space tail:
    # P = 1/(1 + X^2)^2, transform (pi/2)(1 + |k|) e^{-|k|}, and P = (1 + X^2)^(-3/2), transform 2 |k| K_1(|k|), whose
    # X^-3 tail is the film's. Measured: 1e-14 to 3e-13. On the 1000-length box alone tau = 100 was 4e-5 to 1e-4 off;
    # without the far pressure, tau = 1e4 was 4e-7 off for the second. Tolerance 1e-10.
    from scipy.special import k1

    grid = WholeLine(64)
    A = whole_line_operator(grid, lambda k: layer_multiplier(k, tau, nu), *_sampling(grid, tau))
    X = grid.X[1:-1]
    sel = np.flatnonzero(np.abs(X) < 20)[::2]
    m = lambda k: float(layer_multiplier(np.array([k]), tau, nu)[0])  # noqa: E731
    for P, transform in (
        (1 / (1 + X**2) ** 2, lambda k: 0.5 * np.pi * (1 + k) * np.exp(-k)),
        ((1 + X**2) ** -1.5, lambda k: 2 * k * k1(k) if k > 0 else 2.0),
    ):
        opening = (A @ np.concatenate([[0.0], P, [0.0]]))[1:-1]
        ref = np.array(
            [
                quad(lambda k, t=transform: m(k) * t(k), 0, 60, weight="cos", wvar=x, limit=4000, epsabs=1e-15)[0]
                / np.pi
                for x in X[sel]
            ]
        )
        assert np.max(np.abs(opening[sel] - ref)) < 1e-10 * np.max(np.abs(ref))


def test_the_operator_is_built_in_blocks_as_in_one_piece():
    # `whole_line_operators` builds a group of columns at a time and sums the phases at the nodes by a nonuniform FFT
    # (`_at_nodes`, Gaussian gridding, whose truncation and aliasing errors are ~4e-17): against the docstring's
    # formula A = Re(E diag(mult) F I) formed whole, with its phases summed directly, on blocks of a few columns
    # (BLOCK made small). Round-off only: 1e-13.
    from transient.discretisation import influence, spectral

    grid, tau, nu, box, spacing = WholeLine(24, 1.2, (-0.5, 0.4, 0.1)), 0.7, 0.4, 300.0, 0.05
    N = 2 * int(np.ceil(box / (2 * spacing)))
    x = (np.arange(N) - N // 2) * spacing
    I = spectral.interpolation_matrix(grid.n, grid.xi_of(x))
    I[:, 0] = I[:, -1] = 0.0
    kappa = 2 * np.pi * np.fft.fftfreq(N, d=spacing)
    X = grid.X[1:-1]
    E = np.exp(1j * np.outer(X - x[0], kappa)) / N
    whole = (E @ (np.fft.fft(I, axis=0) * layer_multiplier(kappa, tau, nu)[:, None])).real
    old = influence.BLOCK
    try:
        influence.BLOCK = 3 * N  # three columns at a time, and a few wavenumbers
        A = whole_line_operator(grid, lambda k: layer_multiplier(k, tau, nu), box, spacing)
    finally:
        influence.BLOCK = old
    assert np.max(np.abs(A[1:-1] - whole)) < 1e-13 * np.max(np.abs(whole))


def test_a_thick_layers_operator_is_built_in_blocks_as_in_one_piece():
    # With the low wavenumbers and the far pressure taken apart (`thick.Thick`), the blocks of columns carry the
    # samples' moments too: a few columns at a time against all at once. Round-off only: 1e-13.
    from transient.discretisation import influence

    grid, tau, nu = WholeLine(24, 1.2, (-0.5, 0.4, 0.1)), 1e4, 0.4
    whole = whole_line_operator(grid, lambda k: layer_multiplier(k, tau, nu), 300.0, 0.05, tau)
    old = influence.BLOCK
    try:
        influence.BLOCK = 3 * 6000  # three columns at a time, and a few wavenumbers
        A = whole_line_operator(grid, lambda k: layer_multiplier(k, tau, nu), 300.0, 0.05, tau)
    finally:
        influence.BLOCK = old
    assert np.max(np.abs(A - whole)) < 1e-13 * np.max(np.abs(whole))


@pytest.mark.parametrize("tau, nu", [(0.1, 0.3), (1.0, 0.5), (1.3, 0.35)])
@pytest.mark.parametrize("n", [64, 128])
def test_truncated_operator_matches_a_quadrature_of_the_multiplier(tau, nu, n):
    # The transient film's operator (LGL grid on |X| <= 30, far-field tail P(X_L) (X_L/X)^3 beyond) on the same P0,
    # whose own tail 2/X^3 (1 - 2/X^2 + ...) the extension matches to ~1e-7 of P0's peak at X_L; the kernel's reach
    # being a few thicknesses, that difference is invisible for |X| < 25. Measured agreement 4e-12 to 1.3e-10 (the
    # quadrature's own accuracy at epsabs = 1e-16 included); tolerance 1e-9.
    grid = Truncated(n)
    A = truncated_operator(grid, lambda k: layer_multiplier(k, tau, nu), reach_for(tau))
    X = grid.X
    opening = A @ (2 * X / (1 + X**2) ** 2)
    sel = np.abs(X) < 25
    m = lambda k: float(layer_multiplier(np.array([k]), tau, nu)[0])  # noqa: E731
    ref = np.array(
        [
            quad(lambda k: m(k) * k * np.exp(-k), 0, 60, weight="sin", wvar=x, limit=2000, epsabs=1e-16)[0]
            for x in X[sel]
        ]
    )
    assert np.max(np.abs(opening[sel] - ref)) < 1e-9 * np.max(np.abs(ref))


@pytest.mark.parametrize("nu, law", [(0.3, "winkler"), (0.5, "incompressible")])
def test_exact_layer_tends_to_the_thin_layer_laws(nu, law):
    # Steady torque-free sliding on the exact layer of slenderness tau, at the same effective compliance as the thin
    # law: Winkler's kappa = tau (1 - 2 nu)/(2 (1 - nu)^2) per unit half-space compliance, the incompressible layer's
    # (2/3) tau^3. The differences must fall like tau^2, the next order of the layer's multiplier (measured ratios
    # 3.98 and 3.96 when tau halves; 4 within 5 %).
    from transient.models.steady import sliding_coefficients

    thin = {
        "winkler": (0.3, lambda t: t * (1 - 2 * nu) / (2 * (1 - nu) ** 2)),
        "incompressible": (0.003, lambda t: 2 * t**3 / 3),
    }
    L, per_unit = thin[law]
    ref = sliding_coefficients(L, law=law)
    diffs = []
    for tau in (0.02, 0.01):
        e = sliding_coefficients(L / per_unit(tau), law="elastic_layer", slenderness=tau, poisson_ratio=nu)
        diffs.append((abs(e.lift / ref.lift - 1), abs(e.beta / ref.beta - 1)))
    for k in range(2):
        assert diffs[0][k] / diffs[1][k] == pytest.approx(4.0, rel=0.05)
    assert diffs[1][0] < 3e-3


def test_exact_layer_buoyancy_state_tends_to_winkler():
    # The buoyancy-driven state on the exact layer (fixed point on h_e/l) against Winkler's at the same kappa: a thin
    # compressible layer (nu = 0.3) halved in thickness and in G keeps kappa, so Winkler's state is unchanged and
    # h_e/l halves (0.056 -> 0.028). The differences must fall like (h_e/l)^2: measured ratios 3.93 (h_f), 3.91 (u_c),
    # 3.79 (Omega); asked: 4 within 10 %, and below 2e-3.
    from transient.models.steady import exact_layer_steady_state, steady_state
    from transient.physics.params import MODERATE, Parameters

    base = {k: v for k, v in MODERATE.items() if k != "lame_lambda"}
    diffs = []
    for h in (8e-6, 4e-6):
        p = Parameters.from_flat(
            **{
                **base,
                "layer_thickness": h,
                "shear_modulus": 9e4 * h / 3e-5,
                "poisson_ratio": 0.3,
                "wall_law": "winkler",
            }
        )
        w, e = steady_state(p), exact_layer_steady_state(p)
        diffs.append([abs(getattr(e, k) / getattr(w, k) - 1) for k in ("h_f", "u_c", "omega")])
    for k in range(3):
        assert diffs[0][k] / diffs[1][k] == pytest.approx(4.0, rel=0.1)
        assert diffs[0][k] < 2e-3


def test_a_sampling_too_fine_for_its_box_is_refused_by_name():
    # A quarter of a boundary layer 1e-4 contact lengths wide over 1000 of them: 4e7 samples. The operator is
    # refused, naming its sample count and h_e/l, instead of being built on a narrower box or a coarser spacing.
    from transient.errors import NonConvergence, Unsampled

    with pytest.raises(Unsampled, match=r"4e\+07 samples.*h_e/l = 0\.5\b.*more than 4194304") as e:
        _sampling(WholeLine(64, 1.0, (-0.5, 0.5, 1e-4)), 0.5)
    assert isinstance(e.value, NonConvergence)


def test_a_thick_layers_derivative_operators_are_its_operators_derivatives():
    # The fit differentiates the operator through its multiplier's derivatives (`whole_line_operators`); with the low
    # wavenumbers and far pressure taken apart, the split's window and tail take them too. Against central differences
    # of the split operator in h_e/l and nu: the differences fall as h^2 (measured 1.9e-9 and 8.5e-8 at h = 1e-4,
    # 9e-11 and 8.7e-10 at 1e-5), so at 1e-5 the tolerance is 1e-8.
    from transient.discretisation.influence import layer_multiplier_derivatives, whole_line_operators

    grid, tau, nu, box, spacing, h = WholeLine(32, 1.0), 1e4, 0.45, 1000.0, 0.05, 1e-5
    d_tau, d_nu = whole_line_operators(grid, lambda k: layer_multiplier_derivatives(k, tau, nu), box, spacing, tau)

    def A(t, n):
        return whole_line_operator(grid, lambda k: layer_multiplier(k, t, n), box, spacing, tau)

    fd_tau = (A(tau * (1 + h), nu) - A(tau * (1 - h), nu)) / (2 * h * tau)
    fd_nu = (A(tau, nu + h) - A(tau, nu - h)) / (2 * h)
    assert np.max(np.abs(d_tau - fd_tau)) < 1e-8 * np.max(np.abs(fd_tau))
    assert np.max(np.abs(d_nu - fd_nu)) < 1e-8 * np.max(np.abs(fd_nu))
