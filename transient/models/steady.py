"""Steady problems solved directly by Newton: prescribed sliding and the buoyancy-driven steady state.

Steady Reynolds equation in the scaling of docs/model.md section 4, integrated once:
    H^3 P' + 6 H (1 + beta) = C,    H = 1 + X^2 + Lambda P,    P(+-inf) = 0,
with the flux constant C and, when torque-free, beta fixed by int tau dX = 0.
On the `WholeLine` grid (X = c tan s) with Hg = H cos^2 s and Phi = (dP/ds)/cos^2 s,
    Phi = c (C cos^2 s - 6 (1 + beta) Hg) / Hg^3,       P(s) = int_{-pi/2}^{s} cos^2 Phi ds,
and, integrating by parts so nothing is divided by cos s,
    int P dX   = -c   int sin s cos s Phi ds,
    int X P dX = -c^2/2 int sin^2 s Phi ds,
    int tau dX =      int (Hg Phi/2 + c (1 - beta)/Hg) ds     (tau in units of mu u_c/h_f).
All integrands are analytic on the closed interval, so Clenshaw-Curtis converges spectrally.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
import threading
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from .. import _jax
from ..discretisation.grids import WholeLine
from ..discretisation.spectral import REFINE_LEVELS, REFINE_SAMPLES, nested_argmin
from ..errors import NonConvergence, NoSteadyState, NotSolved, Unresolved
from ..integration.newton import solve
from ..physics import closed_forms as cf
from ..physics import laws
from ..physics.params import Parameters

DEFAULT_N = 96
"""Grid intervals for Lambda <= 1.5 (see tests/models/test_steady.py for the convergence study)."""


def default_n(Lambda: float, law: str = "winkler") -> int:
    """Grid intervals of the gap-scaled steady solve at compliance Lambda under `law` (`AbstractLaw.steady_n`:
    ~1e-8 relative in beta, drag and lift up to Lambda = 100 for Winkler, tests/models/test_steady.py)."""
    return laws.get(law).steady_n(Lambda)


def map_scale(Lambda: float) -> float:
    """Map scale c (units of l): 1 for a stiff layer, widening with the soft contact for Lambda > 1."""
    return max(1.0, Lambda**0.25)


def _parts(P, opening, C, beta, Lam, g, sn, sc, c):
    Hg = g * (1.0 + Lam * opening) + c**2 * sn**2
    Phi = c * (C * g - 6.0 * (1.0 + beta) * Hg) / Hg**3
    return {
        "F": g * Phi,
        "shear": Hg * Phi / 2.0 + c * (1.0 - beta) / Hg,
        "lift": -c * sc * Phi,
        "moment": -0.5 * c**2 * sn**2 * Phi,
    }


@functools.cache
def residual_functions(n: int, mode: str, powers: tuple = (4, 3)):
    """(residual, observables) of the gap-scaled steady problem on grid n as plain JAX functions:
    residual(z, Lam, c, target, Op) and observables(z, Lam, c, Op) -> (parts, {"shear", "lift", "moment", "drag"}).
    mode: 'free' (torque-free), 'held' (beta = 0), 'buoyancy' (Lambda lift^m/drag^k = target, (m, k) = powers, and
    z's last entry log Lambda)."""
    grid = WholeLine(n)
    g, sn, sc = (jnp.asarray(a) for a in (grid.cos2, grid.sin, grid.sincos))
    w, S = jnp.asarray(grid.weights), jnp.asarray(grid.integration)

    def observables(z, Lam, c, Op):
        P, C, beta = z[: n + 1], z[n + 1], z[n + 2]
        p = _parts(P, Op @ P, C, beta, Lam, g, sn, sc, c)
        out = {k: w @ p[k] for k in ("shear", "lift", "moment")}
        out["drag"] = (2.0 * out["moment"] + out["shear"]) / (2.0 * math.pi)
        return p, out

    def residual(z, Lam, c, target, Op):
        if mode == "buoyancy":
            Lam = jnp.exp(z[n + 3])
        P, beta = z[: n + 1], z[n + 2]
        p, o = observables(z, Lam, c, Op)
        rows = [P - S @ p["F"], (w @ p["F"])[None]]
        rows.append((o["shear"] if mode != "held" else beta)[None])
        if mode == "buoyancy":
            m, k = powers
            rows.append((z[n + 3] + m * jnp.log(o["lift"]) - k * jnp.log(o["drag"]) - jnp.log(target))[None])
        return jnp.concatenate(rows)

    return residual, observables


@functools.cache
def _compiled(n: int, mode: str, powers: tuple = (4, 3)):
    """One program giving the residual, its Jacobian and the observables at (z, Lambda, c, target, Op) (Newton's
    `evaluate`: one program to load per grid and mode, not three) of `residual_functions`; c and the opening
    operator Op (`_operator`) are traced, so neither the map scale nor the wall law recompiles."""
    residual, observables = residual_functions(n, mode, powers)

    def evaluate(z, Lam, c, target, Op):
        J, r = jax.jacfwd(lambda v: (residual(v, Lam, c, target, Op),) * 2, has_aux=True)(z)
        return r, J, observables(z, jnp.exp(z[n + 3]) if mode == "buoyancy" else Lam, c, Op)[1]

    return _jax.aot_later(f"steady_{n}_{mode}_{powers[0]}_{powers[1]}", evaluate)


def _operator(law: str, grid: WholeLine, shape: tuple | None = None) -> jnp.ndarray:
    """The opening per unit Lambda as a matrix on the grid's nodes (`AbstractLaw.steady_operator`)."""
    return laws.get(law).steady_operator(grid, shape)


@dataclasses.dataclass(frozen=True)
class SlidingSolution:
    """Steady sliding at fixed gap and speed, in the normalisation of docs/model.md section 4.

    beta = a Omega/u_c; drag, lift, torque normalised as in `closed_forms` (torque is the
    viscous torque int tau dX/(2 pi), zero when torque-free); `X`, `P` the
    pressure profile at the finite grid nodes (P in units of mu u_c l/h_f^2).
    """

    Lambda: float
    torque_free: bool
    beta: float
    drag: float
    lift: float
    torque: float
    pressure_moment: float  # int X P dX / pi: the drag's pressure part (all of it when torque-free)
    flux: float  # C in H^3 P' + 6 H (1 + beta) = C
    X: np.ndarray
    P: np.ndarray
    n: int
    c: float
    iterations: int

    def pressure(self, X) -> np.ndarray:
        """P interpolated spectrally at points X."""
        grid = WholeLine(self.n, self.c)
        return grid.interpolate(np.concatenate([[0.0], self.P, [0.0]]), X)


def _initial(grid: WholeLine) -> np.ndarray:
    """Rigid-wall solution P0 = 2X/(1+X^2)^2, C = 8, beta = 0, on `grid`."""
    g, sn, sc, c = grid.cos2, grid.sin, grid.sincos, grid.c
    Hg = g + c**2 * sn**2
    P = 2.0 * c * sc * g / Hg**2
    w = grid.weights
    C = 6.0 * (w @ (g / Hg**2)) / (w @ (g**2 / Hg**3))
    return np.concatenate([P, [C, 0.0]])


def _regrid(z: np.ndarray, old: WholeLine, new: WholeLine) -> np.ndarray:
    P = old.interpolate(z[: old.n + 1], new.X[1:-1])
    return np.concatenate([[0.0], P, [0.0], z[old.n + 1 :]])


def sliding_coefficients(
    Lambda: float,
    torque_free: bool = True,
    n: int | None = None,
    law: str = "winkler",
    slenderness: float | None = None,
    poisson_ratio: float | None = None,
) -> SlidingSolution:
    """Steady sliding at dimensionless compliance Lambda in [0, 100] (prescribed u_c and h_f) under a wall law
    (`physics.laws`; Lambda is that law's compliance, `AbstractLaw.Lambda`). A law whose operator depends on the
    layer's shape (the exact layer: `shape_dependent`) needs its slenderness h_e/l and Poisson ratio nu; there Lambda =
    (1 - nu) mu u_c l^2/(G h_f^3) is its half-space compliance.

    torque_free=True: beta from zero torque (torque = 0). False: held, beta = 0, torque reported.
    Solved by Newton with continuation in Lambda from the rigid-wall solution.
    """
    shape = None
    if laws.get(law).shape_dependent:
        if slenderness is None or poisson_ratio is None or not (slenderness > 0 and 0 <= poisson_ratio <= 0.5):
            raise ValueError(
                f"{law} needs slenderness > 0 and poisson_ratio in [0, 0.5]: got {slenderness!r}, {poisson_ratio!r}"
            )
        shape = (float(slenderness), float(poisson_ratio))
    Lambda = float(Lambda)
    scale = laws.get(law).shape_factor(shape)  # the effective compliance: the multiplier at the contact's 1/l
    if not (math.isfinite(Lambda) and 0.0 <= Lambda * scale <= 100.0):
        raise ValueError(f"Lambda = {Lambda!r} is invalid: allowed [0, {100.0 / scale:g}]")
    n = default_n(Lambda, law) if n is None else n
    mode = "free" if torque_free else "held"
    path = [x / scale for x in _continuation_path(Lambda * scale, law)]
    *_, (_, z, grid, it, obs) = _walk(n, mode, path, law, shape, scale)  # the last solve of the continuation
    o = {k: float(v) for k, v in obs.items()}
    return SlidingSolution(
        Lambda=Lambda,
        torque_free=torque_free,
        beta=float(z[n + 2]),
        drag=o["drag"],
        lift=o["lift"],
        torque=o["shear"] / (2.0 * math.pi),
        pressure_moment=o["moment"] / math.pi,
        flux=float(z[n + 1]),
        X=grid.X[1:-1],
        P=z[1:n],
        n=n,
        c=grid.c,
        iterations=it,
    )


def _at(evaluate, lam, c, Op, v):
    return evaluate(v, lam, c, 1.0, Op)


def _walk(n: int, mode: str, path, law: str = "winkler", shape: tuple | None = None, scale: float = 1.0):
    """Newton solves along a path of Lambda values, each started from the last: yields (Lambda, z, grid, iterations,
    observables at z). `scale` converts Lambda to the effective compliance that sets the map scale (elastic_layer).
    A sampled law's operator (`AbstractLaw.sampled`) samples at a continuation's cost before the last Lambda."""
    evaluate = _compiled(n, mode)
    z = grid = None
    for i, lam in enumerate(path):
        new_grid = WholeLine(n, map_scale(lam * scale), sampling=-1 if i < len(path) - 1 else 0)
        z = _initial(new_grid) if z is None else _regrid(z, grid, new_grid)
        grid, c = new_grid, new_grid.c
        Op = _operator(law, grid, shape)
        r = solve(functools.partial(_at, evaluate, lam, c, Op), z, what=f"sliding at Lambda = {lam:g}")
        z = r.z
        yield lam, z, grid, r.iterations, {k: float(v) for k, v in r.aux.items()}


def _continuation_path(Lambda: float, law: str = "winkler") -> list[float]:
    """Lambda values walked from the rigid wall: direct up to the law's first step, then by its factor
    (`AbstractLaw.continuation`: 0.5 and 1.6 by default)."""
    first, factor = laws.get(law).continuation
    if Lambda <= first:
        return [Lambda]
    path = [first]
    while path[-1] * factor < Lambda:
        path.append(path[-1] * factor)
    return path + [Lambda]


MAX_STEADY_LAMBDA = 100.0
"""Largest steady compliance searched; beyond it the Winkler film model is far outside its validity."""


class _SlidingTable:
    """(Lambda, lift, drag) of the free sliding solves along the continuation path to MAX_STEADY_LAMBDA on its grid
    (`_walk`): they depend on the law alone, so each law's are solved once in a process, as far as a bracket asks."""

    def __init__(self, law: str):
        self.law = law
        self.points: list[tuple[float, float, float]] = []
        self.failure: NonConvergence | None = None
        self.walk: Any = None
        self.lock = threading.Lock()

    def point(self, i: int) -> tuple | None:
        """The i-th point, None past the path's end; the walk's NonConvergence at the point where it stopped."""
        with self.lock:
            while len(self.points) <= i:
                if self.failure is not None:
                    raise self.failure
                if self.walk is None:
                    n = default_n(MAX_STEADY_LAMBDA, self.law)
                    self.walk = _walk(n, "free", _continuation_path(MAX_STEADY_LAMBDA, self.law), self.law)
                try:
                    lam, _, _, _, o = next(self.walk)
                except StopIteration:
                    return None
                except NonConvergence as e:
                    self.failure = e
                    raise
                except BaseException:  # an interrupt ends the walk's generator: the next bracket walks again
                    self.points, self.walk = [], None
                    raise
                self.points.append((lam, o["lift"], o["drag"]))
            return self.points[i]


@functools.cache
def _sliding_table(law: str) -> _SlidingTable:
    return _SlidingTable(law)


def _bracket_compliance(target: float, law: str = "winkler", powers: tuple = (4, 3)) -> float:
    """A start for the steady compliance: Lambda where Lambda lift^m/drag^k = target, from
    sliding solves along the continuation path (log-linear interpolation between path points);
    the closed form Lambda* when it lies below the first path point."""
    m, k = powers
    Lstar = (target / laws.get(law).lift_1 ** m) ** (1.0 / (m + 1))
    if Lstar <= laws.get(law).leading_order_start:  # where the leading order is a good start for Newton
        return Lstar
    prev, table = None, _sliding_table(law)
    for i in itertools.count():
        try:
            point = table.point(i)
        except NonConvergence as e:
            raise NoSteadyState(
                f"no buoyancy steady state found: the loads need Lambda lift^{m}/drag^{k} = {target:.4g}, reached only "
                f"{prev[1] if prev else 0.0:.4g} before steady sliding stopped converging ({e}); the {law} film has no "
                f"steady sliding state beyond Lambda ~ {prev[0] if prev else 0.0:.3g} on this path"
            ) from None
        if point is None:
            break
        lam, lift, drag = point
        f = lam * lift**m / drag**k
        if f >= target:
            if prev is None:
                return lam
            l0, t = prev[0], (math.log(target) - math.log(prev[1])) / (math.log(f) - math.log(prev[1]))
            return math.exp(math.log(l0) + t * (math.log(lam) - math.log(l0)))
        prev = (lam, f)
    raise NoSteadyState(
        f"no buoyancy steady state with Lambda <= {MAX_STEADY_LAMBDA:g}: the loads need "
        f"Lambda lift^{m}/drag^{k} = {target:.4g} but it reaches only {prev[1]:.4g} "
        f"(closed-form Lambda* = {Lstar:.3g}). Softer layers settle with h_f < 0, the cylinder indenting the "
        f"layer (found by `transient run`, outside this solver's family) where the Winkler model is not valid"
    )


@dataclasses.dataclass(frozen=True)
class Root:
    """The discrete solution a direct steady solve converged to, with what its residual needs (the fit
    differentiates it, `fitting.sensitivity`). `formulation`: "gap" (`residual_functions`' buoyancy residual,
    z = (P, C, beta, log Lambda), powers (m, k)) or "contact" (`contact.residual_functions`, z = (P, C, beta, H_f,
    log U), the half-width L it was scaled by in `length`); the grid, the opening operator Op and the law's name;
    `shape` = (h_e/L, nu) where the law's operator depends on it."""

    formulation: str
    z: np.ndarray
    grid: WholeLine
    Op: object
    law: str
    powers: tuple = (4, 3)
    length: float | None = None
    shape: tuple | None = None


@dataclasses.dataclass(frozen=True)
class SteadyState:
    """Buoyancy-driven steady state (SI) beside the leading-order closed forms."""

    u_c: float  # m/s
    h_f: float  # m: the cylinder's lowest point above the undeformed surface
    h_min: float  # m: the thinnest film (at the grid's nodes)
    omega: float  # rad/s
    Lambda: float  # the steady state's own compliance
    beta: float  # a Omega/u_c
    drag: float  # normalised drag coefficient at the steady state
    lift: float  # normalised lift coefficient
    closed: cf.BuoyancyClosedForm
    parameters: Parameters
    iterations: int
    n: int
    law: str = ""  # the law solved, where the solver says (the exact-layer and contact solvers)
    spatial_error: float | None = None  # the change in u_c, h_f, beta from the previous grid, where it refined
    method: str = "gap"  # "gap": scaled by l = sqrt(2 a h_f); "contact": by the dry contact (`models.contact`)
    half_width: float | None = None  # m: half the length over which the film is thinner than 2 h_min
    x: np.ndarray | None = dataclasses.field(default=None, repr=False)  # m: the grid's finite nodes (contact scales)
    p: np.ndarray | None = dataclasses.field(default=None, repr=False)  # Pa: the film pressure there
    root: Root | None = dataclasses.field(default=None, repr=False, compare=False)  # the solution, for the fit

    @property
    def relative_differences(self) -> dict:
        """(numerical - closed)/closed for u_c, h_f, omega."""
        c = self.closed
        return {
            "u_c": self.u_c / c.u_c - 1.0,
            "h_f": self.h_f / c.h_f - 1.0,
            "omega": self.omega / c.omega - 1.0,
        }

    @property
    def wall_law_error(self) -> float:
        """The wall law's deformation error against the exact elastic layer at this steady gap (`laws.law_error`)."""
        if not laws.get(self.law or self.parameters.wall_law).thin:  # the exact layer itself
            return 0.0
        h = self.h_f if self.method == "gap" else self.half_width**2 / (2 * self.parameters.cylinder.radius)
        return laws.law_error(self.parameters, self.parameters.wall_law, h)

    def as_dict(self) -> dict:
        """JSON-ready summary (SI)."""
        d = self.relative_differences
        return {
            "u_c": self.u_c,
            "h_f": self.h_f,
            "h_min": self.h_min,
            "contact_half_width": self.half_width,
            "omega": self.omega,
            "Lambda": self.Lambda,
            "beta": self.beta,
            "Lambda_star": self.closed.Lambda_star,
            "closed_form_applies": cf.closed_form_applies(self.parameters, self.closed),
            "u_c_closed": self.closed.u_c,
            "h_f_closed": self.closed.h_f,
            "omega_closed": self.closed.omega,
            "rel_diff_u_c": d["u_c"],
            "rel_diff_h_f": d["h_f"],
            "rel_diff_omega": d["omega"],
            "drag_coefficient": self.drag,
            "lift_coefficient": self.lift,
            "grid_n": self.n,
            "spatial_error": self.spatial_error,
            "newton_iterations": self.iterations,
            "method": self.method,
            "wall_law": self.parameters.wall_law,
            "wall_law_reason": self.parameters.wall_law_reason,
            "wall_law_error": self.wall_law_error,
            "parameters": self.parameters.flat(),
        }


def steady_state(params: Parameters, n: int | None = None) -> SteadyState:
    """Buoyancy-driven torque-free steady state at finite compliance, by the direct solvers in turn: for a thin law
    the one in gap scales (`gap_steady_state`), then, if it fails, the one in the dry contact's scales
    (`contact.contact_steady_state`, any depth of deformation, h_f <= 0 too); for the exact layer the contact one
    first (no fixed point on the gap), then `exact_layer_steady_state`. `NotSolved` names each one's failure. A rigid
    wall (layer_thickness = 0) has none: NoSteadyState."""
    if not params.layer.compliant:
        raise NoSteadyState(
            "a rigid wall (layer.thickness_m = 0) has no buoyancy-driven steady state: the cylinder sinks, "
            "h_f ~ t^-2, until contact (`transient run` integrates that)"
        )
    from .contact import contact_steady_state

    law = laws.get(params.wall_law)
    gap = _exact_layer_then_contact if law.shape_dependent else gap_steady_state
    order = (("contact scales", contact_steady_state), ("gap scales", gap))
    if law.steady_first == "gap":
        order = order[::-1]
    failures = []
    for name, solver in order:
        try:
            return solver(params, n)
        except (NonConvergence, NoSteadyState) as e:
            failures.append((name, e))
    raise NotSolved(failures)


def gap_steady_state(params: Parameters, n: int | None = None) -> SteadyState:
    """Buoyancy-driven torque-free steady state of a thin law, in the gap's scales.

    One Newton solve for (P, C, beta, log Lambda) closes the steady Reynolds equation, zero
    torque and Lambda lift^m/drag^k = T (`closed_forms.load_balance`: the drag and lift balances with
    u_c and h_f eliminated); u_c and h_f then follow from the balances. Started from the
    sliding solution at the compliance where that balance is bracketed along the continuation path.
    """
    law = params.wall_law
    if laws.get(law).shape_dependent:
        raise ValueError(f"the {law} law's steady state in gap scales is `exact_layer_steady_state`")
    closed = cf.buoyancy_closed_form(params)
    m, k, target = cf.load_balance(params)
    Lam0 = _bracket_compliance(target, law, (m, k))
    n = default_n(Lam0, law) if n is None else n
    *_, (lam, z, grid, _, _) = _walk(n, "free", _continuation_path(Lam0, law), law)
    evaluate = _compiled(n, "buoyancy", (m, k))
    c = grid.c
    z0 = np.concatenate([z, [math.log(lam)]])
    Op = _operator(law, grid)
    r = solve(lambda v: evaluate(v, 0.0, c, target, Op), z0, what="buoyancy steady state")
    return _gap_state(params, r, grid, Op, (m, k), closed)


def _gap_state(params: Parameters, r, grid: WholeLine, Op, powers: tuple, closed=None, spatial_error=None):
    """The SteadyState of a converged gap-scaled buoyancy solve (Newton's result r on `grid`)."""
    z, n = r.z, grid.n
    Lam = math.exp(z[n + 3])
    o = {k: float(v) for k, v in r.aux.items()}
    u_c, h_f = cf.state_from_coefficients(params, o["drag"], o["lift"])
    beta = float(z[n + 2])
    h_min, left, right = film_extent(z, grid, Op, Lam)
    half = 0.5 * (right - left)
    return SteadyState(
        u_c=u_c,
        h_f=h_f,
        h_min=h_f * h_min,
        omega=beta * u_c / params.cylinder.radius,
        Lambda=Lam,
        beta=beta,
        drag=o["drag"],
        lift=o["lift"],
        closed=cf.buoyancy_closed_form(params) if closed is None else closed,
        parameters=params,
        iterations=r.iterations,
        n=n,
        spatial_error=spatial_error,
        half_width=half * cf.contact_length(params.cylinder.radius, h_f),
        root=Root("gap", np.asarray(z), grid, Op, params.wall_law, powers),
    )


def resolve(state: SteadyState, params: Parameters) -> SteadyState:
    """The steady state at new parameters of the same wall law by Newton from `state`'s root on its grid, held
    (its map scale and, in contact scales, its half-width L): no continuation and no refinement, for nearby
    parameters (the fit's iterates). NonConvergence if Newton fails from there; NotDifferentiable (the fit's
    error) where `state` kept no root."""
    root = state.root
    if root is None:
        from ..errors import NotDifferentiable

        raise NotDifferentiable(f"the steady state found by {state.method!r} kept no root to start from")
    if params.wall_law != root.law:
        raise ValueError(f"resolve keeps the wall law: {root.law} asked, the parameters choose {params.wall_law}")
    if root.formulation == "contact":
        from .contact import resolve as contact_resolve

        return contact_resolve(root, params, state.spatial_error)
    m, k, target = cf.load_balance(params)
    grid, n = root.grid, root.grid.n
    evaluate = _compiled(n, "buoyancy", (m, k))
    r = solve(lambda v: evaluate(v, 0.0, grid.c, target, root.Op), root.z, what="buoyancy steady state (resolved)")
    return _gap_state(params, r, grid, root.Op, (m, k), spatial_error=state.spatial_error)


def film_extent(z: np.ndarray, grid: WholeLine, Op, Lam: float, H_f: float = 1.0) -> tuple[float, float, float]:
    """(thinnest film, first and last X where the film is thinner than twice it) of H = H_f + X^2 + Lam (Op P), in
    the grid's units, from the opening's interpolant (`WholeLine.opening_interpolation`): the minimum sampled finely
    between the thinnest node's neighbours (H_f when nothing deforms; above it where the pressure pushes the layer in
    at the lowest point, below it where the deformation constricts the film downstream), the crossings of 2 H_min
    sampled finely between nodes. Their half-distance is l's 1 when nothing deforms and tends to the dry contact's
    half-width as the deformation deepens."""
    n = grid.n
    opening = np.asarray(Op) @ np.asarray(z[: n + 1])
    X = grid.X

    def H(x):
        return H_f + x**2 + Lam * grid.interpolate_opening(opening, x)

    nodes = H_f + X[1:-1] ** 2 + Lam * opening[1:-1]
    x_min, i = _thinnest(opening, grid, Lam, H_f)
    h_min = float(np.min(H(np.array([x_min]))))
    inside = np.flatnonzero(nodes <= 2 * h_min) + 1

    def crossing(a, b):  # H(a) <= 2 h_min < H(b), either order: bracketed by nested samples, then linear between
        for _ in range(REFINE_LEVELS):
            x = np.linspace(a, b, REFINE_SAMPLES)
            k = max(int(np.argmax(H(x) > 2 * h_min)), 1)
            a, b = x[k - 1], x[k]
        (h0, h1) = H(np.array([a, b]))
        return a + (2 * h_min - h0) * (b - a) / (h1 - h0) if h1 != h0 else a

    j0, j1 = (inside[0], inside[-1]) if inside.size else (i, i)
    left = crossing(X[j0], X[j0 - 1]) if j0 > 1 else X[1]
    right = crossing(X[j1], X[j1 + 1]) if j1 < n - 1 else X[n - 1]
    return h_min, float(left), float(right)


def thinnest(z: np.ndarray, grid: WholeLine, Op, Lam: float, H_f: float = 1.0) -> float:
    """Where H = H_f + X^2 + Lam (Op P) is least (grid units): between the thinnest node's neighbours, by nested
    samples (`spectral.nested_argmin`; `film_extent`'s H_min is H there)."""
    return _thinnest(np.asarray(Op) @ np.asarray(z[: grid.n + 1]), grid, Lam, H_f)[0]


def _thinnest(opening: np.ndarray, grid: WholeLine, Lam: float, H_f: float) -> tuple[float, int]:
    """`thinnest` from the opening at the nodes: (X there, the thinnest node's index)."""
    n, X = grid.n, grid.X
    i = 1 + int(np.argmin(H_f + X[1:-1] ** 2 + Lam * opening[1:-1]))
    a, b = X[max(i - 1, 1)], X[min(i + 1, n - 1)]
    return nested_argmin(lambda x: H_f + x**2 + Lam * grid.interpolate_opening(opening, x), a, b), i


def _at_target(evaluate, c, target, Op, v):
    return evaluate(v, 0.0, c, target, Op)


MAX_PASSES = 80
"""Passes of the exact layer's fixed point on h_e/l (each one Newton solve of the film)."""
MAX_HALVINGS = 30
"""Times a pass whose Newton solve fails may be retried halfway back towards the last h_e/l that converged."""
EXACT_AGREEMENT = 1e-6
"""The exact layer's steady solve refines its grid (x 1.5) until two successive grids agree to this, relative, in
u_c, h_f and a Omega/u_c (a convergence study in every solve: the pressure's Chebyshev tail did not bound the gap's
error where the deformation is many gaps deep, 5e-7 beside an h_f off by 4e-3)."""
EXACT_N_MAX = 324
"""The finest grid the exact layer's steady solve refines to (96, 144, 216, 324), but for a near miss."""
EXACT_N_NEAR = 486
NEAR_MISS = 10.0
"""Past EXACT_N_MAX, one grid more (EXACT_N_NEAR) for a near miss: where the last two grids already agree to
NEAR_MISS x EXACT_AGREEMENT, or where the changes' geometric fall (the last over the one before) predicts the next
within it: a solve converging with the grid that ran out of grids short of the tolerance (a deep Winkler contact:
3.8e-3, 3.4e-4, 3.0e-5 from n = 144 to 324, then 2.5e-7 at 486); one predicted further apart is not spent on."""


def finer_grid(n: int, change: float | None, what: str, before: float | None = None) -> int:
    """The next grid of a refining steady solve (x 1.5, even), or `Unresolved` past EXACT_N_MAX (`change`: the last
    two grids' difference, `before`: the one before it), unless a near miss earns it EXACT_N_NEAR."""
    finer = int(1.5 * n) // 2 * 2
    reach = NEAR_MISS * EXACT_AGREEMENT
    falling = change is not None and before is not None and change < before
    near = change is not None and (change <= reach or (falling and change * change / before <= reach))
    if finer > EXACT_N_MAX and not (near and finer <= EXACT_N_NEAR):
        raise Unresolved(what, n, change, EXACT_AGREEMENT)
    return finer


SAMPLING_MAX = 3
"""The most halvings of a sampled operator's spacing (`AbstractLaw.sampled`) a refined steady solve tries."""


def finer_sampling(grid: WholeLine, change: float | None, what: str) -> WholeLine:
    """The grid with its operator's sampling spacing halved once more, or `Unresolved` past SAMPLING_MAX (`change`:
    the last two samplings' difference)."""
    if grid.sampling >= SAMPLING_MAX:
        raise Unresolved(what, grid.n, change, EXACT_AGREEMENT, "sampling of the layer's operator (spacing halved)")
    return dataclasses.replace(grid, sampling=grid.sampling + 1)


def _exact_layer_then_contact(params: Parameters, n: int | None = None) -> SteadyState:
    """`exact_layer_steady_state`, then, for a refined solve (n None), the contact-scaled state started from it
    (`contact.from_gap`): the walk in contact scales failed before (from its shallow start), and a contact-scaled
    root is the one the fit differentiates (the fixed point on h_e/l is not). The gap-scaled state where that fails."""
    from .contact import from_gap

    s, z, grid = _exact_layer_gap(params, n)
    if n is not None:
        return s
    try:
        return from_gap(params, s.law, z, grid, s.u_c, s.h_f, s.beta)
    except NonConvergence:
        return s


def exact_layer_steady_state(params: Parameters, n: int | None = None, tol: float = 1e-12) -> SteadyState:
    """The buoyancy-driven torque-free steady state on the exact elastic layer (docs/wall_laws.md section 6).

    The layer's shape in contact lengths, tau = h_e/sqrt(2 a h_f), depends on the unknown gap: a fixed point on tau,
    each pass one Newton solve for (P, C, beta, log Lambda_h) closing Lambda_h lift^3/drag^2 = T (s = 2 in
    `closed_forms.load_balance`, Lambda_h = (1 - nu) mu u_c l^2/(G h_f^3)), until tau changes by less than tol; a
    pass whose Newton solve fails is retried halfway back to the last tau that converged (continuation). Starts
    from the thin-layer estimate (`closed`, kept for comparison). With n None the grid is refined (x 1.5 from
    DEFAULT_N, each grid started from the last one's solution) until two successive grids agree to EXACT_AGREEMENT
    (reported as `spatial_error`): `Unresolved` if they still do not at EXACT_N_MAX."""
    return _exact_layer_gap(params, n, tol)[0]


def _exact_layer_gap(params: Parameters, n: int | None = None, tol: float = 1e-12) -> tuple:
    """`exact_layer_steady_state`, with the solution z it converged to and its grid."""
    if not params.layer.compliant:
        raise NoSteadyState("a rigid wall (layer.thickness_m = 0) has no buoyancy-driven steady state")
    p, layer, law = params, params.layer, laws.get(params.wall_law)
    if not law.shape_dependent:  # the exact layer under parameters that chose a thin law (to compare with it)
        law = laws.get("elastic_layer")
    a, nu = p.cylinder.radius, layer.poisson_ratio
    closed = cf.buoyancy_closed_form(p)
    C, mu = law.compliance_constant(p), p.liquid.viscosity  # Lambda_h = C mu u_c l^s/h_f^3
    h = closed.h_f
    tau = layer.thickness / cf.contact_length(a, h)
    u = p.weight * math.sin(p.incline.alpha) / cf.drag_scale(mu, 1.0, a, h)  # the drag balance, linear in u_c
    Lam0 = cf.law_compliance(C, law.length_power, mu, u, a, h)
    fixed = n is not None
    n = DEFAULT_N if n is None else n
    scale = law.shape_factor((tau, nu))
    path = [x / scale for x in _continuation_path(Lam0 * scale, law.name)]
    *_, (lam, z, grid, _, _) = _walk(n, "free", path, law.name, (tau, nu), scale)
    z = np.concatenate([z, [math.log(lam)]])
    iterations, previous, change, before, on_grid = 0, None, None, None, None
    while True:
        z, tau, o, passes = _exact_layer_fixed_point(p, law, n, grid, z, tau, tol)
        iterations += passes
        u_c, h_f = cf.state_from_coefficients(p, o["drag"], o["lift"])
        beta = float(z[n + 2])
        now = np.array([u_c, h_f, beta])
        if previous is not None:
            change = float(np.max(np.abs(now / previous - 1.0)))
        if fixed:
            break
        agreed = change is not None and change <= EXACT_AGREEMENT
        if agreed and (grid.sampling > 0 or not law.sampled):
            change = change if on_grid is None else max(change, on_grid)
            break
        previous = now
        if agreed or grid.sampling > 0:  # the grids agree: check the operator's sampling at half its spacing
            on_grid = change if on_grid is None else on_grid
            grid = finer_sampling(grid, change, "exact-layer steady state")
            continue
        finer = finer_grid(n, change, "exact-layer steady state", before)
        before = change
        new_grid = WholeLine(finer, grid.c)
        z = np.concatenate([_regrid(z[: n + 3], grid, new_grid), z[n + 3 :]])
        n, grid = finer, new_grid
    Op = _operator(law.name, grid, (tau, nu))
    h_min, left, right = film_extent(z, grid, Op, math.exp(z[n + 3]))
    half = 0.5 * (right - left)
    return (
        SteadyState(
            u_c=u_c,
            h_f=h_f,
            h_min=h_f * h_min,
            omega=beta * u_c / a,
            Lambda=math.exp(z[n + 3]) * law.contact_factor(p, layer.thickness / tau),  # at the contact wavenumber
            beta=beta,
            drag=o["drag"],
            lift=o["lift"],
            closed=closed,
            parameters=p,
            iterations=iterations,
            n=n,
            law=law.name,
            spatial_error=change,
            half_width=half * cf.contact_length(a, h_f),
        ),
        z,
        grid,
    )


def _exact_layer_fixed_point(p: Parameters, law, n: int, grid: WholeLine, z: np.ndarray, tau: float, tol: float):
    """`exact_layer_steady_state`'s fixed point on tau on one grid, from (z, tau): (z, tau, observables, Newton
    iterations) at convergence."""
    layer, a, nu = p.layer, p.cylinder.radius, p.layer.poisson_ratio
    m, k, K0 = cf.load_balance_for(p, law.compliance_constant(p), law.length_power)
    evaluate = _compiled(n, "buoyancy", (m, k))
    iterations, halvings = 0, 0
    history = []  # (tau, residual of the fixed point): secant steps once two are known
    good = None  # the last tau solved, and its solution: a step that fails is halved towards it
    what = f"exact-layer steady state (n = {n})"
    for _ in range(MAX_PASSES):
        Op = _operator(law.name, grid, (tau, nu))
        try:
            r = solve(functools.partial(_at_target, evaluate, grid.c, K0, Op), z, what=what)
        except NonConvergence as e:
            if good is None or halvings >= MAX_HALVINGS:
                reached = "" if good is None else f"; converged up to h_e/l = {good[0]:.6g}, not at {tau:.6g}"
                raise NonConvergence(
                    f"{what} (Newton on the film, fixed point on h_e/l{reached})", e.iterations, e.residual
                ) from None
            halvings += 1
            tau, z = 0.5 * (good[0] + tau), good[1]  # continuation: a shorter step from the state that converged
            continue
        z, iterations = r.z, iterations + r.iterations
        good = (tau, z)
        o = {key: float(v) for key, v in r.aux.items()}
        _, h_f = cf.state_from_coefficients(p, o["drag"], o["lift"])
        new = layer.thickness / cf.contact_length(a, h_f)
        if abs(new / tau - 1.0) < tol:
            return z, new, o, iterations
        history.append((tau, new - tau))
        if len(history) >= 2 and history[-1][1] != history[-2][1]:
            (t0, g0), (t1, g1) = history[-2], history[-1]
            tau = t1 - g1 * (t1 - t0) / (g1 - g0)
        else:
            tau = new
        if not tau > 0:  # a secant step past h_e/l = 0: the fixed-point step instead
            tau = new
    raise NonConvergence(f"{what} (fixed point on h_e/l)", MAX_PASSES, abs(new / tau - 1.0))


__all__ = [
    "DEFAULT_N",
    "Root",
    "SlidingSolution",
    "SteadyState",
    "default_n",
    "exact_layer_steady_state",
    "film_extent",
    "finer_grid",
    "finer_sampling",
    "gap_steady_state",
    "residual_functions",
    "resolve",
    "thinnest",
    "sliding_coefficients",
    "steady_state",
]
