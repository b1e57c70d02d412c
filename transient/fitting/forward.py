"""Forward sensitivities of a run: u_c, Omega, h_f and h_min at given times and their derivatives with respect to
the physical parameters, the run's equations and their tangent equations integrated together (docs/fitting.md,
"Series data").

The run is held in the base scenario's reference units (its plan's h_r, u_r, l_r and t_r) and on its grid; only
the pressure unit p_r = mu u_r l_r/h_r^2 follows the viscosity. In these units the film system depends on the
parameters q through its loads and its wall law (Lambda_r, and the exact layer's operator), and the start is held
in seconds and metres at the base scenario's values (the initial gap, the load ramp, the contact gap), whatever
the scenario wrote them in. The cylinder's radius fixes l_r = sqrt(2 a h_r): it is held too. With y' = f(y, q),
the sensitivity S = dy/dq d along a direction d of the parameters obeys S' = f_y S + f_q d from S(0) = dy_0/dq d;
the state (y, S_1, ..., S_k) is integrated as one system by the BDF (`METHOD`, whatever the scenario's method), its
error control covering the sensitivities (its Newton convergence test does not: `TangentSystem.newton_weights`).
"""

from __future__ import annotations

import dataclasses
from typing import Any

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from .. import _jax
from ..errors import FitError, FitFailed
from ..integration.integrate import integrate
from ..integration.options import StopRules
from ..io.scenario import Scenario
from ..models import scenes
from ..models.systems import FilmSystem
from ..physics import laws
from ..physics.params import Parameters
from .sensitivity import FIELDS, QUANTITIES, field_values

HELD = ("radius",)
"""Fields a transient sensitivity holds: the radius sets the length unit l_r = sqrt(2 a h_r) of the grid."""


METHOD = "BDF"
"""The method a run with sensitivities is integrated by, whatever the scenario's: the one whose Newton test leaves
the sensitivities out (`TangentSystem.newton_weights`)."""


def moves_held(directions) -> np.ndarray:
    """Which columns of `directions` (FIELDS x k) move a `HELD` field."""
    rows = np.asarray(directions, dtype=float)[[FIELDS.index(name) for name in HELD]]
    return np.any(rows != 0.0, axis=0)


@dataclasses.dataclass(frozen=True)
class SeriesSensitivity:
    """The observables (`QUANTITIES`, SI) at `times` [s], values[i, m], and their derivatives along the directions,
    jacobian[i, m, j] = d quantity_m(t_i)/d direction_j; `steps` the integrator's accepted steps."""

    times: np.ndarray
    values: np.ndarray
    jacobian: np.ndarray
    steps: int


class TangentSystem(eqx.Module):
    """A film system with the sensitivities of its state along k directions: state (y, S_1, ..., S_k), where
    `tangents` holds the derivatives of the system's inexact arrays along each direction (leading axis k)."""

    system: Any
    tangents: Any

    def _parts(self, Y):
        k = jax.tree.leaves(self.tangents)[0].shape[0]
        n = Y.shape[0] // (k + 1)
        return Y[:n], Y[n:].reshape(k, n)

    def rhs(self, tau, Y, args=None):
        y, S = self._parts(Y)
        arrays, static = eqx.partition(self.system, eqx.is_inexact_array)
        f, along_y = jax.linearize(lambda y: self.system.rhs(tau, y), y)

        def through_system(a):  # the system's own rhs differentiates in (y, tau) only: here through the elimination
            s = eqx.combine(a, static)
            return s._rates(*s.solve(tau, y))

        along_q = jax.linearize(through_system, arrays)[1]
        dS = jax.vmap(lambda s, t: along_y(s) + along_q(t))(S, self.tangents)
        return jnp.concatenate([f, dS.reshape(-1)])

    def newton_weights(self, size: int):
        """The BDF's Newton convergence test covers y, not the sensitivities (their equations are linear, and their
        errors stay under the error control; docs/fitting.md, "Series data")."""
        n = size // (jax.tree.leaves(self.tangents)[0].shape[0] + 1)
        return jnp.concatenate([jnp.ones(n), jnp.zeros(size - n)])

    def steady_measure(self, tau, Y):
        return self.system.steady_measure(tau, self._parts(Y)[0])

    def min_gap(self, tau, Y):
        return self.system.min_gap(tau, self._parts(Y)[0])


class HeldUnits:
    """A scenario's film system in its own reference units, at other parameters: `system_at(q)` at the values q of
    `FIELDS`, `tangents(directions, q)` its exact derivatives, `start_tangents` its initial state's, `series` the
    run and its sensitivities (module docstring). `setup` is the base scenario's build (the full model)."""

    def __init__(self, scenario: Scenario):
        from ..simulation.setup import build

        sc = scenario if scenario.solver.model == "full" else scenario.replace({"solver.model": "full"})
        p = sc.parameters
        kind = scenes.get(sc.scene.kind)
        if not p.layer.compliant:
            raise FitError("a transient fit needs a compliant layer (layer.thickness_m > 0)")
        if kind.kinematics_given:
            raise FitError(f"scene.kind = {sc.scene.kind!r} prescribes the motion: a transient fit needs its loads")
        if sc.initial.kind not in ("rest", "rigid_pressure"):
            raise FitError(
                f"initial.kind = {sc.initial.kind!r}: a transient fit starts from 'rest' or 'rigid_pressure'"
            )
        self.setup = setup = build(sc)
        self.parameters, self.law, ref = p, laws.get(p.wall_law), setup.ref
        self.q0 = field_values(p)
        self.system: FilmSystem = setup.system  # type: ignore[assignment]
        full, start = np.asarray(setup.plan.full), np.asarray(setup.plan.start)
        self.start_loaded = bool(np.any(start != 0.0))  # the rigid-pressure start: the loads from t = 0
        self._torque = full[2] * p.liquid.viscosity  # the applied torque's share, over the viscosity
        self._ref = ref

    def _scalars(self, q, xp=jnp) -> dict:
        """The numbers the system takes from q (JAX-traceable): ln(C p_r l_r^(s-1)/h_r), tau = h_e/l_r, nu and
        the full loads."""
        p: Parameters = self.parameters.traced(**dict(zip(FIELDS, q)))
        r, law = self._ref, self.law
        mu = p.liquid.viscosity
        p_r = mu * r.u * r.l / r.h**2
        W, alpha = p.weight, p.incline.alpha
        C = law.compliance_constant(p)
        full = [W * xp.cos(alpha) / (p_r * r.l), W * xp.sin(alpha) / (mu * r.u * r.l / r.h), self._torque / mu]
        return {
            "log_C": xp.log(C * p_r * r.l ** (law.length_power - 1) / r.h),
            "tau": p.layer.thickness / r.l,
            "nu": p.layer.poisson_ratio,
            "full": xp.stack(full),
        }

    def system_at(self, q) -> FilmSystem:
        """The system at parameters q (values of `FIELDS`), built as a run builds its own (the law's operator)."""
        q = np.asarray(q, dtype=float)
        s = self._scalars(q, np)
        p = self.parameters.traced(**dict(zip(FIELDS, (float(v) for v in q))))
        Lambda_r = float(np.exp(s["log_C"])) * self.law.contact_factor(p, self._ref.l)
        wall = self.law.film_operator(Lambda_r, self.setup.grid, float(s["tau"]), float(s["nu"]))
        full = jnp.asarray(s["full"])
        start = full if self.start_loaded else self.system.loads.start
        return eqx.tree_at(lambda m: (m.film.wall, m.loads.start, m.loads.end), self.system, (wall, start, full))

    def tangents(self, directions: np.ndarray, q=None):
        """The derivatives of `system_at(q)` (q: the base values by default) along each column of `directions`
        (FIELDS x k), as one pytree of the system's inexact arrays stacked along a leading axis k."""
        if q is None:
            return self._tangents(self.system, self.q0, directions)
        return self._tangents(self.system_at(q), np.asarray(q, dtype=float), directions)

    def _tangents(self, system: FilmSystem, q: np.ndarray, directions: np.ndarray):
        """`tangents` of `system`, the system at q."""
        directions = np.asarray(directions, dtype=float)
        k = directions.shape[1]
        d = [jax.jvp(self._scalars, (jnp.asarray(q),), (jnp.asarray(directions[:, j]),))[1] for j in range(k)]
        grid, s0 = self.setup.grid, self._scalars(q, np)
        walls = self.law.film_operator_tangents(
            system.film.wall,
            grid,
            float(s0["tau"]),
            float(s0["nu"]),
            [float(x["log_C"]) for x in d],
            [float(x["tau"]) for x in d],
            [float(x["nu"]) for x in d],
        )
        arrays = eqx.partition(system, eqx.is_inexact_array)[0]
        zero = jax.tree.map(jnp.zeros_like, arrays)
        out = []
        for j in range(k):
            full = d[j]["full"]
            start = full if self.start_loaded else zero.loads.start
            out.append(eqx.tree_at(lambda m: (m.film.wall, m.loads.start, m.loads.end), zero, (walls[j], start, full)))
        return jax.tree.map(lambda *a: jnp.stack(a), *out)

    def start(self, system: FilmSystem) -> np.ndarray:
        """The initial state of `system` (the base's, or `system_at` another q), as the base run starts its own."""
        from ..simulation.initial import initial_state

        return self.setup.y0 if system is self.system else initial_state(self.setup.plan, system)

    def start_tangents(self, system: FilmSystem, y0: np.ndarray, tangents) -> np.ndarray:
        """dy_0 along each direction (k x state) of `system`'s start y0: its pressure (the rigid-wall lubrication
        pressure of the loads, or none at rest) and its symmetric correction alpha/H^2, which makes the lift equal
        the load at t = 0 (`simulation.initial.consistent`), differentiated by the implicit function theorem on
        that equation."""
        setup = self.setup
        rest = setup.scenario.initial.kind == "rest"
        args = (system, tangents, jnp.asarray(y0), jnp.asarray(setup.grid.X), jnp.asarray(setup.plan.eta0), rest)
        return np.asarray(_jax.aot("forward_start", _start_tangents, *args)[0](*args))

    def series(self, times_s, directions, rtol: float | None = None, q=None) -> SeriesSensitivity:
        """`series_sensitivities` of the base scenario's run, or of the run at parameters q (values of `FIELDS`)
        in the base's held units: one compiled program for every q."""
        times_s = np.asarray(times_s, dtype=float)
        directions = np.asarray(directions, dtype=float).reshape(len(FIELDS), -1)
        if times_s.ndim != 1 or not len(times_s) or np.any(times_s <= 0) or np.any(np.diff(times_s) <= 0):
            raise FitError("the times of a transient sensitivity must be positive and increasing")
        if np.any(moves_held(directions)):
            raise FitError(f"a transient fit holds the {', '.join(HELD)} (the grid's length unit): it cannot be free")
        setup = self.setup
        system = self.system if q is None else self.system_at(q)
        q = self.q0 if q is None else np.asarray(q, dtype=float)
        # relative directions: the sensitivities then have the state's own size
        rel = np.max(np.abs(directions / np.where(q == 0.0, 1.0, q)[:, None]), axis=0)
        scale = 1.0 / np.where(rel > 0.0, rel, 1.0)
        tangents = self._tangents(system, q, directions * scale)
        y0 = self.start(system)
        S0 = self.start_tangents(system, y0, tangents)
        Y0 = np.concatenate([np.asarray(y0), S0.reshape(-1)])
        options = dataclasses.replace(setup.options, method=METHOD, linear_solver="dense")
        if rtol is not None:
            options = dataclasses.replace(options, rtol=rtol, atol=setup.options.atol * rtol / setup.options.rtol)
        taus = times_s / setup.ref.t
        stop = StopRules(t_end=float(taus[-1]), steady_tol=0.0, steady_after=np.inf, contact_gap=setup.stop.contact_gap)
        saved: list = []
        augmented = TangentSystem(system, tangents)
        outcome = integrate(augmented, Y0, taus, options, stop, recorders=[saved.append], block=len(taus))
        if outcome.status.name == "interrupted":  # the caller's interrupt (a fit's), not a failed run
            raise KeyboardInterrupt
        ts = np.concatenate([b.t for b in saved]) if saved else np.zeros(0)
        if outcome.status.name != "t_end" or len(ts) != len(taus):
            raise FitFailed(
                f"the run with sensitivities ended {outcome.status.name} at t = {outcome.t * setup.ref.t:.6g} s "
                f"({outcome.message}), before the last time {times_s[-1]:.6g} s"
            )
        Ys = np.concatenate([b.y for b in saved])
        values, jac = _observe(augmented, setup, ts, Ys)
        return SeriesSensitivity(times=times_s, values=values, jacobian=jac / scale, steps=outcome.steps)


def _start_tangents(system, tangents, y0, X, eta0, rest: bool):
    """`HeldUnits.start_tangents` as one program."""
    from ..simulation.initial import _rigid_start, squeeze_shape

    n = system.n_nodes
    arrays, static = eqx.partition(system, eqx.is_inexact_array)

    def base(a):
        s = eqx.combine(a, static)
        P = jnp.zeros(n) if rest else _rigid_start(X, eta0, s.loads, s.prescribed, s.scene, s.scene_args)
        return jnp.concatenate([P, jnp.zeros(3)])

    def residual(y, a):
        o = eqx.combine(a, static).observe(0.0, y)
        return o["lift"] - o["load_lift"]

    shape = jnp.zeros_like(y0).at[:n].set(squeeze_shape(X, eta0))
    per_shape = jax.jvp(lambda y: residual(y, arrays), (y0,), (shape,))[1]

    def one(t):
        d_base = jax.jvp(base, (arrays,), (t,))[1]
        d_r = jax.jvp(residual, (y0, arrays), (d_base, t))[1]
        return d_base - (d_r / per_shape) * shape

    return jax.vmap(one)(tangents)


def held_start(scenario: Scenario) -> dict:
    """The scenario's start in metres and seconds, as the keys that say so (the initial gap, the load ramp, the
    contact gap), at its own parameters: set on the scenario at other parameters, the start is the same physical
    release (a fit holds each experiment's start so, from the scenario it starts from)."""
    from ..simulation.plans import plan

    pl = plan(scenario)
    r = pl.ref
    return {
        "initial.gap_m": pl.eta0 * r.h,
        "initial.load_ramp_s": pl.ramp * r.t,
        "stop.contact_gap_m": pl.stop.contact_gap * r.h,
    }


def series_sensitivities(scenario: Scenario, times_s, directions, rtol: float | None = None) -> SeriesSensitivity:
    """The observables of the scenario's run at `times_s` (> 0, increasing, seconds) and their derivatives along
    the columns of `directions` (FIELDS x k; the radius's row zero: `HELD`), by forward sensitivities in the held
    units (module docstring); `rtol` the integrator's relative tolerance (default the scenario's), atol scaled with
    it. FitFailed where the run stops before the last time (contact, step limit, a non-finite state)."""
    return HeldUnits(scenario).series(times_s, directions, rtol)


def _observables(system, tau, y, scales):
    """`QUANTITIES` at one state, in SI, as a run records them (`observation.kinematics`)."""
    from ..simulation.observation import kinematics

    return jnp.stack(kinematics(system.observe(tau, y), *scales))


def _observe(augmented: TangentSystem, setup, ts, Ys):
    """(values, jacobian) of `QUANTITIES` at the saved states: the observables and their tangents along each
    direction (through the state's sensitivities and the system's own), as one program; h_min the thinnest film
    between the nodes (`observation.least_films`), its tangent the film's there (the envelope theorem)."""
    from ..simulation.observation import least_films

    r = setup.ref
    scales = jnp.asarray([r.u, r.h, setup.scenario.parameters.cylinder.radius])
    args = (augmented, jnp.asarray(ts), jnp.asarray(Ys), scales)
    values, jac, H, dH = (np.array(a) for a in _jax.aot("forward_observe", _observe_all, *args)[0](*args))
    n = QUANTITIES.index("h_min")
    least, at = least_films(setup.grid, H, Ys[:, augmented.system.n_nodes])
    values[:, n] = least * r.h
    for s, x in enumerate(at):
        if np.isnan(x):  # the thinnest node itself
            jac[s, n] = dH[s][:, int(np.argmin(H[s]))] * r.h
        else:
            jac[s, n] = setup.grid.interpolation_rows(np.array([x]))[0] @ dH[s].T * r.h
    return values, jac


def _observe_all(augmented, ts, Ys, scales):
    arrays, static = eqx.partition(augmented.system, eqx.is_inexact_array)

    def observed(y, a, tau):
        system = eqx.combine(a, static)
        P, eta, _, _ = system.split(y)
        return _observables(system, tau, y, scales), system.film.gap(P, eta)

    def at(tau, Y):
        y, S = augmented._parts(Y)
        (value, H), tangent = jax.linearize(lambda y, a: observed(y, a, tau), y, arrays)
        d_value, d_H = jax.vmap(tangent)(S, augmented.tangents)
        return value, d_value.T, H, d_H

    return jax.vmap(at)(ts, Ys)


__all__ = [
    "HELD",
    "METHOD",
    "HeldUnits",
    "moves_held",
    "SeriesSensitivity",
    "TangentSystem",
    "held_start",
    "series_sensitivities",
]
