"""The buoyancy-driven steady state in the scales of the dry contact, for deformations deeper than the film.

`steady.steady_state` scales lengths by l = sqrt(2 a h_f), which has no meaning when the cylinder sits at or below
the undeformed surface (h_f <= 0). Here every scale is fixed before the solve by the dry contact under the normal
load W_n = W cos(alpha) (`physics.contact`): x = L X with L its half-width, h = H_s H with H_s = L^2/(2a), p = P_s P with
P_s = W_n/L, so that (docs/wall_laws.md section 7)

    H = H_f + X^2 + Lam (Op P),      H^3 P' + 6 U (1 + beta) H = C,      P(+-inf) = 0,
    int P dX = 1 (lift),   int X P dX = (a/L) tan(alpha) (tangential balance),   int (P' H/2 + U (1 - beta)/H) dX = 0,

with U = 4 a^2 mu u_c/(L^2 W_n), Lam the law's compliance in these scales and Op its opening operator (`steady._operator`;
the exact layer's at h_e/L, fixed: no fixed point on the gap). The unknowns (P, C, beta, H_f, log U) are found by
Newton on the `WholeLine` grid with the integrals written as in `steady`, continued in the tangential load from a
shallow state (the rigid pressure at a gap where the law's compliance is small) down to the asked one, and the grid
refined until two grids agree.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import jax
import jax.numpy as jnp
import numpy as np

from .. import _jax
from ..discretisation.grids import WholeLine
from ..errors import NonConvergence, NoSteadyState, NotSolved
from ..integration.newton import solve
from ..physics import closed_forms as cf
from ..physics import laws
from ..physics.contact import contact_half_width, normal_load
from ..physics.params import Parameters
from . import steady as st

FIRST_STEP, MIN_STEP, MAX_STEP = 0.5, 1e-3, 1.5
"""Steps of the continuation in log(tangential load): the first, the smallest before it gives up, the largest."""
WALK_ITERATIONS = 15
"""Newton iterations allowed per continuation step (a step that needs more is halved)."""


@dataclasses.dataclass(frozen=True)
class Scales:
    """The deep solve's scales: L [m], H_s [m], P_s [Pa], the law's compliance Lam, h_e/L, and the target
    (a/L) tan(alpha)."""

    length: float
    gap: float
    pressure: float
    compliance: float
    slenderness: float
    target: float


def scales(p: Parameters, law: str, length: float | None = None, xp=math) -> Scales:
    """The contact scales of `p` under `law` (a registered law's name, `physics.laws`); `length` the half-width L
    held (default: the dry contact's), `xp` as in `closed_forms.load_balance_for` (the fit differentiates these)."""
    a, W = p.cylinder.radius, normal_load(p, xp)
    L = contact_half_width(p, law) if length is None else length
    k = laws.get(law)
    C, s = k.compliance_constant(p), k.length_power
    H_s, P_s = L**2 / (2 * a), W / L
    return Scales(L, H_s, P_s, C * P_s * L ** (s - 1) / H_s, p.layer.thickness / L, a / L * xp.tan(p.incline.alpha))


@functools.cache
def residual_functions(n: int):
    """(residual, parts) of the contact-scaled steady problem on grid n as plain JAX functions of (z, Lam, c,
    target, Op, flag, geometry): z = (P, C, beta, H_f, log U); the last row is the tangential balance (flag = 1) or
    H_f = target (flag = 0, the shallow start); the grid's geometry (`grid_arrays`) is an argument, so a clustered grid
    does not recompile."""

    def parts(z, Lam, c, Op, geometry):
        g, sn, sc, w, _ = geometry
        P, C, beta, H_f, U = z[: n + 1], z[n + 1], z[n + 2], z[n + 3], jnp.exp(z[n + 4])
        Hg = g * (H_f + Lam * (Op @ P)) + c**2 * sn**2
        Phi = c * (C * g - 6.0 * U * (1.0 + beta) * Hg) / Hg**3
        return (
            P,
            Phi,
            {
                "shear": w @ (Hg * Phi / 2.0 + c * U * (1.0 - beta) / Hg),
                "lift": -c * (w @ (sc * Phi)),
                "moment": -0.5 * c**2 * (w @ (sn**2 * Phi)),
            },
        )

    def residual(z, Lam, c, target, Op, flag, geometry):
        g, _, _, w, S = geometry
        P, Phi, o = parts(z, Lam, c, Op, geometry)
        last = flag * (o["moment"] - target) + (1.0 - flag) * (z[n + 3] - target)
        rows = [P - S @ (g * Phi), (w @ (g * Phi))[None], o["shear"][None], (o["lift"] - 1.0)[None], last[None]]
        return jnp.concatenate(rows)

    return residual, parts


@functools.cache
def _compiled(n: int):
    """Residual, Jacobian and observables at (z, Lam, c, target, Op, flag, geometry) of `residual_functions`, one
    program."""
    residual, parts = residual_functions(n)

    def evaluate(z, Lam, c, target, Op, flag, geometry):
        J, r = jax.jacfwd(lambda v: (residual(v, Lam, c, target, Op, flag, geometry),) * 2, has_aux=True)(z)
        return r, J, parts(z, Lam, c, Op, geometry)[2]

    return _jax.aot_later(f"contact_{n}", evaluate)


def grid_arrays(grid: WholeLine) -> tuple:
    """The grid's arrays the residual takes: cos^2 s, sin s, sin s cos s, weights, integration matrix."""
    return tuple(jnp.asarray(a) for a in (grid.cos2, grid.sin, grid.sincos, grid.weights, grid.integration))


CLUSTER_FROM = 0.3
"""The grid gathers nodes at the film's edges once their boundary layers are narrower than this share of the
film's half-width."""


def _grid_for(
    z: np.ndarray, grid: WholeLine, Op, sc: Scales, n: int, clustered: bool, law: str, nu: float
) -> WholeLine:
    """The grid for the state z: map scale the shallow film's width sqrt(H_f), never below the dry contact's (1);
    nodes gathered over the boundary layers' width (the law's `boundary_layer_width`) at the outlet's pressure
    minimum (the constriction, where the film's slope breaks) and at the far edge of the film thinner than 2 H_min
    (`steady.film_extent`), once that width is below CLUSTER_FROM of that film's half-width."""
    c = max(1.0, math.sqrt(max(float(z[n + 3]), 0.0)))
    if not clustered:
        return WholeLine(n, c)
    H_min, left, right = st.film_extent(z, grid, Op, sc.compliance, float(z[n + 3]))
    half = 0.5 * (right - left)
    if not (H_min > 0 and half > 0):  # a film through the layer: no edges to gather nodes at
        return WholeLine(n, c)
    delta = laws.get(law).boundary_layer_width(
        H_min, math.exp(z[n + 4]), float(z[n + 2]), sc.compliance, _shape(law, sc, nu)
    )
    if not delta < CLUSTER_FROM * half:
        return WholeLine(n, c)
    x = np.linspace(left - half, right + half, 4001)
    outlet = float(x[np.argmin(grid.interpolate(z[: n + 1], x))])
    inlet = right if abs(outlet - left) < abs(outlet - right) else left
    return WholeLine(n, c, (min(outlet, inlet), max(outlet, inlet), delta))


def _similar(a: WholeLine, b: WholeLine) -> bool:
    """Whether the grids are close enough not to regrid (map scale within 20 %, clusters within 10 % in place and a
    factor 1.5 in width: centres within half a width)."""
    if abs(math.log(a.c / b.c)) > 0.2 or bool(a.cluster) != bool(b.cluster):
        return False
    if not a.cluster:
        return True
    (a0, a1, wa), (b0, b1, wb) = a.cluster, b.cluster
    near = max(abs(a0 - b0), abs(a1 - b1)) <= 0.5 * min(wa, wb)
    return near and abs(math.log(wa / wb)) <= math.log(1.5)


def _start(p: Parameters, law: str, sc: Scales, n: int) -> tuple[np.ndarray, WholeLine]:
    """A shallow state: gap h where the law's compliance is its `start_compliance` (in gap scales: where Newton
    converges from the rigid-wall pressure) with the first-order lift carrying W_n (h^(2 - s/2) = C W_n
    (2a)^(s/2 - 1)/(lift_1 Lambda^2)), the rigid-wall pressure there in these scales."""
    a, W = p.cylinder.radius, normal_load(p)
    k = laws.get(law)
    C, s, lam = k.compliance_constant(p), k.length_power, k.start_compliance
    lift_1 = k.first_order_lift()

    def excess(log_h):  # increasing in h: the exact layer's Ce(h) = C K(h_e/l) falls as l grows
        h = math.exp(log_h)
        Ce = C * k.contact_factor(p, cf.contact_length(a, h))
        return (2 - s / 2) * log_h - math.log(Ce * W * (2 * a) ** (s / 2 - 1) / (lift_1 * lam**2))

    lo, hi = math.log(sc.gap) - 40.0, math.log(sc.gap) + 40.0
    for _ in range(100):  # bisection in log h (the fixed point h -> h(Ce(h)) diverges where K ~ (h_e/l)^3)
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if excess(mid) < 0 else (lo, mid)
    h = math.exp(0.5 * (lo + hi))
    Ce = C * k.contact_factor(p, cf.contact_length(a, h))
    mu_u = lam * h**3 / (Ce * cf.contact_length(a, h) ** s)
    H_f, U = h / sc.gap, 4 * a**2 * mu_u / (sc.length**2 * W)
    z_l = st._initial(WholeLine(n, 1.0))  # the rigid pressure in gap scales, c = 1: the same nodes in s
    grid = WholeLine(n, math.sqrt(H_f))
    P = U * H_f**-1.5 * z_l[: n + 1]
    return np.concatenate([P, [U * H_f * z_l[n + 1], 0.0, H_f, math.log(U)]]), grid


def _shape(law: str, sc: Scales, nu: float) -> tuple | None:
    """The operator's (h_e/L, nu) where the law's depends on them."""
    return (sc.slenderness, nu) if laws.get(law).shape_dependent else None


def _operator(law: str, grid: WholeLine, sc: Scales, nu: float):
    return st._operator(law, grid, _shape(law, sc, nu))


def _solve(n, z, grid, sc, Op, target, flag, what, max_iter=40):
    evaluate, geometry = _compiled(n), grid_arrays(grid)
    args = tuple(jnp.asarray(a) for a in (sc.compliance, grid.c, target, Op, flag))  # once, not per iteration
    return solve(lambda v: evaluate(v, *args, geometry), z, what=what, max_iter=max_iter)


def _walk(p: Parameters, law: str, sc: Scales, n: int, clustered: bool = False):
    """Continuation from the shallow start to the asked tangential load on grid n: (z, grid, opening operator,
    Newton iterations). The steps' operators sample at a continuation's cost (`WholeLine.sampling` -1); the last
    state is solved again on the grid's own where the law's operator samples (`AbstractLaw.sampled`)."""
    nu = p.layer.poisson_ratio
    z, grid = _start(p, law, sc, n)
    grid = dataclasses.replace(grid, sampling=-1)
    Op = _operator(law, grid, sc, nu)
    r = _solve(n, z, grid, sc, Op, z[n + 3], 0.0, f"{law} contact steady state: the shallow start")
    z, iterations = r.z, r.iterations
    logT, goal = math.log(float(r.aux["moment"])), math.log(sc.target)
    step, done, last = FIRST_STEP, False, None  # last: the step before (z, log T) on this grid, for the secant
    while not done:
        to = goal - logT
        trial = logT + math.copysign(min(step, abs(to)), to)
        done_now = abs(trial - goal) < 1e-14
        new_grid, zt, Opt = dataclasses.replace(_grid_for(z, grid, Op, sc, n, clustered, law, nu), sampling=-1), z, Op
        if not _similar(new_grid, grid):
            zt, Opt = st._regrid(z, grid, new_grid), _operator(law, new_grid, sc, nu)
        else:
            new_grid = grid
            if last is not None:  # the secant through the last two solutions, in log T: a first-order predictor
                zt = z + (z - last[0]) * ((trial - logT) / (logT - last[1]))
        try:
            r = _solve(
                n, zt, new_grid, sc, Opt, math.exp(trial), 1.0, f"{law} contact steady state", max_iter=WALK_ITERATIONS
            )
        except NonConvergence as e:
            step *= 0.5
            if step < MIN_STEP:
                raise NonConvergence(
                    f"{law} contact steady state (continuation in the tangential load stalled at "
                    f"(a/L) tan(alpha) = {math.exp(logT):.4g} of {sc.target:.4g}, h_f = {z[n + 3] * sc.gap:.3g} m)",
                    e.iterations,
                    e.residual,
                ) from None
            continue
        last = (z, logT) if new_grid is grid else None
        z, grid, Op, logT = r.z, new_grid, Opt, trial
        iterations += r.iterations
        step = min(MAX_STEP, 1.5 * step)
        done = done_now
    grid = dataclasses.replace(grid, sampling=0)
    if not laws.get(law).sampled:  # its operator samples nothing: the same on every level
        return z, grid, Op, iterations
    Op = _operator(law, grid, sc, nu)
    r = _solve(n, z, grid, sc, Op, sc.target, 1.0, f"{law} contact steady state")
    return r.z, grid, Op, iterations + r.iterations


def state(p: Parameters, sc: Scales, z, n: int, xp=math) -> tuple:
    """(u_c [m/s], h_f [m], beta) of a solution z (`xp` as in `scales`)."""
    a, mu = p.cylinder.radius, p.liquid.viscosity
    U = xp.exp(z[n + 4])
    return U * sc.length**2 * normal_load(p, xp) / (4 * a**2 * mu), z[n + 3] * sc.gap, z[n + 2]


def contact_steady_state(params: Parameters, n: int | None = None) -> st.SteadyState:
    """The buoyancy-driven torque-free steady state in the dry contact's scales, any depth of deformation (h_f may be
    negative). With n None the grid is refined (x 1.5 from `steady.DEFAULT_N`) until two grids agree to
    `steady.EXACT_AGREEMENT` in u_c, a Omega/u_c, h_f (against the thinnest film, as h_f may pass through 0) and
    h_min; first on the plain map, then, if that does not resolve it, with nodes gathered at the film's edges
    (`_grid_for`): `NotSolved`, with each one's failure, if neither does by `steady.EXACT_N_MAX`."""
    if not params.layer.compliant:
        raise NoSteadyState("a rigid wall (layer.thickness_m = 0) has no buoyancy-driven steady state")
    law = laws.get(params.wall_law).name
    try:
        return _solve_refined(params, law, n, clustered=False)
    except NonConvergence as plain:
        try:
            return _solve_refined(params, law, n, clustered=True)
        except NonConvergence as e:
            raise NotSolved([("the plain grid", plain), ("a grid gathered at the film's edges", e)]) from None


def from_gap(p: Parameters, law: str, z: np.ndarray, grid: WholeLine, u_c: float, h_f: float, beta: float):
    """The contact-scaled steady state started from a gap-scaled solution (z, grid) of the same parameters (the
    exact layer's fixed point, `steady.exact_layer_steady_state`, where the walk from a shallow start failed): its
    pressure carried to the same nodes in s (the map scale times l/L), the flux constant where the pressure peaks
    (H^3 P' = 0 there, so C = 6 U (1 + beta) H), then Newton at the asked load and the refinement of
    `contact_steady_state` from that grid. NonConvergence where either fails."""
    sc = scales(p, law)
    a, mu = p.cylinder.radius, p.liquid.viscosity
    n, l = grid.n, cf.contact_length(a, h_f)
    new_grid = WholeLine(n, grid.c * l / sc.length)
    P = np.asarray(z[: n + 1]) * (mu * u_c * l / h_f**2) / sc.pressure
    return _from_pressure(p, law, sc, new_grid, P, u_c, h_f, beta, "from the gap-scaled state")


def from_profile(
    p: Parameters, law: str, x: np.ndarray, pressure: np.ndarray, u_c: float, h_f: float, beta: float
) -> st.SteadyState:
    """The contact-scaled steady state started from a film's profile (a relaxed run's, where the direct solve from its
    own start failed): the pressure [Pa] at the points x [m] carried onto the contact grid (c = 1, piecewise linear,
    zero beyond the profile), with u_c [m/s], h_f [m] and beta = a Omega/u_c; the flux constant where the pressure
    peaks (C = 6 U (1 + beta) H, as `from_gap`), then Newton at the asked load and the refinement of
    `contact_steady_state` from that grid. NonConvergence where either fails."""
    sc = scales(p, law)
    grid = WholeLine(st.DEFAULT_N, 1.0)
    with np.errstate(invalid="ignore"):  # the grid's ends are at infinity: the profile's zero beyond it
        P = np.interp(grid.X * sc.length, x, pressure, left=0.0, right=0.0) / sc.pressure
    return _from_pressure(p, law, sc, grid, P, u_c, h_f, beta, "from the relaxed profile")


def _from_pressure(p: Parameters, law: str, sc: Scales, grid: WholeLine, P, u_c: float, h_f: float, beta: float, what):
    """`from_gap` and `from_profile` once the pressure P (contact units) is on `grid`: the flux constant where it
    peaks, Newton at the asked load, then the refinement of `contact_steady_state`."""
    a, mu, n = p.cylinder.radius, p.liquid.viscosity, grid.n
    H_f, U = h_f / sc.gap, 4 * a**2 * mu * u_c / (sc.length**2 * normal_load(p))
    Op = _operator(law, grid, sc, p.layer.poisson_ratio)
    j = 1 + int(np.argmax(P[1:-1]))
    H = H_f + grid.X[j] ** 2 + sc.compliance * float(np.asarray(Op)[j] @ P)
    start = np.concatenate([P, [6 * U * (1 + beta) * H, beta, H_f, math.log(U)]])
    r = _solve(n, start, grid, sc, Op, sc.target, 1.0, f"{law} contact steady state ({what})")
    return _solve_refined(p, law, None, clustered=False, start=(r.z, grid, Op, r.iterations))


def _solve_refined(p: Parameters, law: str, n: int | None, clustered: bool, start=None) -> st.SteadyState:
    """`contact_steady_state` on one kind of grid; `start` = (z, grid, Op, iterations) a solution to refine from in
    place of the walk from a shallow start."""
    sc = scales(p, law)
    fixed = n is not None
    if start is None:
        n = st.DEFAULT_N if n is None else n
        z, grid, Op, iterations = _walk(p, law, sc, n, clustered)
    else:
        z, grid, Op, iterations = start
        n = grid.n
    previous, change, before = None, None, None
    while True:
        s = _state_of(p, law, sc, z, grid, Op, iterations, change)
        if previous is not None:
            change = _change(previous, s)
        if fixed:
            return dataclasses.replace(s, spatial_error=change)
        if change is not None and change <= st.EXACT_AGREEMENT:
            if not laws.get(law).sampled:
                return dataclasses.replace(s, spatial_error=change)
            return _sampling_checked(p, law, sc, z, grid, Op, s, change)
        previous = s
        finer = st.finer_grid(n, change, f"{law} contact steady state", before)
        before = change
        new_grid = WholeLine(finer, grid.c, grid.cluster)
        z, n, grid = st._regrid(z, grid, new_grid), finer, new_grid
        Op = _operator(law, grid, sc, p.layer.poisson_ratio)
        r = _solve(n, z, grid, sc, Op, sc.target, 1.0, f"{law} contact steady state (n = {n})")
        z, iterations = r.z, iterations + r.iterations


def _change(a: st.SteadyState, b: st.SteadyState) -> float:
    """Two solutions' largest relative difference in u_c, a Omega/u_c, h_f (against the thinnest film, as h_f may
    pass through 0) and h_min."""
    return max(
        abs(b.u_c / a.u_c - 1), abs(b.beta / a.beta - 1), abs(b.h_f - a.h_f) / b.h_min, abs(b.h_min / a.h_min - 1)
    )


def _sampling_checked(p: Parameters, law: str, sc: Scales, z, grid: WholeLine, Op, s: st.SteadyState, on_grid: float):
    """The state s (solution z on grid) with its operator's sampling checked: Newton again with its own pressure's
    opening sampled one level finer (`AbstractLaw.finer_opening`, a rank-one change of Op exact at that pressure).
    Where the two agree to EXACT_AGREEMENT, s, its spatial error the larger of the grids' (`on_grid`) and that change;
    else the operator one level finer (`steady.finer_sampling`), checked in turn."""
    k, nu, n = laws.get(law), p.layer.poisson_ratio, grid.n
    iterations = s.iterations
    while True:
        P, A = np.asarray(z[: n + 1]), np.asarray(Op)
        d = np.asarray(k.finer_opening(grid, _shape(law, sc, nu), P)) - A @ P
        checked = jnp.asarray(A + np.outer(d, P) / (P @ P))
        r = _solve(n, z, grid, sc, checked, sc.target, 1.0, f"{law} contact steady state (its sampling checked)")
        change = _change(s, _state_of(p, law, sc, r.z, grid, checked, iterations, None))
        if change <= st.EXACT_AGREEMENT:
            return dataclasses.replace(s, spatial_error=max(on_grid, change), iterations=iterations + r.iterations)
        grid = st.finer_sampling(grid, change, f"{law} contact steady state")
        Op = _operator(law, grid, sc, nu)
        r = _solve(
            n, r.z, grid, sc, Op, sc.target, 1.0, f"{law} contact steady state (n = {n}, sampling {grid.sampling})"
        )
        z, iterations = r.z, iterations + r.iterations
        s = _state_of(p, law, sc, z, grid, Op, iterations, None)


def _state_of(p: Parameters, law: str, sc: Scales, z, grid: WholeLine, Op, iterations: int, change) -> st.SteadyState:
    """The SteadyState of a converged contact-scaled solve z on `grid`."""
    n = grid.n
    u_c, h_f, beta = (float(v) for v in state(p, sc, z, n))
    h_min, left, right = st.film_extent(z, grid, Op, sc.compliance, z[n + 3])
    h_min, half = h_min * sc.gap, 0.5 * (right - left) * sc.length
    return st.SteadyState(
        u_c=u_c,
        h_f=h_f,
        h_min=h_min,
        omega=beta * u_c / p.cylinder.radius,
        Lambda=laws.get(law).Lambda(p, u_c, h_f) if h_f > 0 else None,
        beta=beta,
        drag=None,
        lift=None,
        closed=cf.buoyancy_closed_form(p),
        parameters=p,
        iterations=iterations,
        n=n,
        law=law,
        spatial_error=change,
        method="contact",
        half_width=half,
        x=grid.X[1:-1] * sc.length,
        p=z[1:n] * sc.pressure,
        root=st.Root(
            "contact", np.asarray(z), grid, Op, law, length=sc.length, shape=_shape(law, sc, p.layer.poisson_ratio)
        ),
    )


def resolve(root: st.Root, p: Parameters, spatial_error=None) -> st.SteadyState:
    """`steady.resolve` of a contact-scaled root: Newton at p's scales with the root's half-width L held."""
    sc = scales(p, root.law, root.length)
    grid = root.grid
    Op = _operator(root.law, grid, sc, p.layer.poisson_ratio) if root.shape is not None else root.Op
    r = _solve(grid.n, root.z, grid, sc, Op, sc.target, 1.0, f"{root.law} contact steady state (resolved)")
    return _state_of(p, root.law, sc, r.z, grid, Op, r.iterations, spatial_error)


__all__ = [
    "Scales",
    "contact_steady_state",
    "from_gap",
    "from_profile",
    "grid_arrays",
    "residual_functions",
    "resolve",
    "scales",
    "state",
]
