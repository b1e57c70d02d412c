"""The full film model (DAE): state layout, the elimination of the algebraic unknowns, the structured Jacobian.

State y = (P_0..P_n, eta, X_c, theta): the film pressure at the grid nodes (units p_r), the gap
eta = h_f/h_r, the travelled distance X_c = x/l_r and the angle theta [rad], in time tau = t/t_r.
Algebraic unknowns u = (V, eta', W), V = (u_c + a Omega)/u_r, W = (u_c - a Omega)/u_r.

At every evaluation u solves three equations, affine in u, chosen by the scene:
(docs/model.md section 6.)
- lift (index-reduced): d/dtau int P dX = l_z'(tau) + gamma (l_z - int P dX). The film-volume
  identity of the SBP scheme turns the left side into boundary fluxes and eta', so this is the
  exact time derivative of the interior lift; gamma = solver.lift_stabilisation/Lambda_r pulls the residual back, which
  bounds the drift that the quasi-static tails (lift tail ~ 2 eta'/X_L^3) would otherwise add up.
- drag (index 1): 2 int X P dX + int tau dX = l_x(tau), tails included (the moment tail is ~4 V/X_L).
- torque (index 1): int tau dX = l_t(tau); or Omega = 0 (held); or, for prescribed kinematics,
  eta' and u_c given and only the torque equation left.
Drag and torque hold to round-off at every evaluation; the lift holds as the integrator's
invariant, to its tolerance and the stabilisation.
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp

from .. import defaults
from ..discretisation.films import AbstractFilm, FiniteVolumeFilm
from ..integration.linalg import WoodburySolve, inv3
from . import scenes
from .base import AbstractSystem, Elimination
from .loads import Loads, Prescribed


class FilmSystem(AbstractSystem):
    """The film pressure as part of the state: right-hand side and algebraic elimination for one scene
    (`scene`: a registered scene's name, `scenes`)."""

    film: AbstractFilm
    loads: Loads
    theta_rate: jnp.ndarray  # l_r/(2a): dtheta/dtau = theta_rate (V - W)
    gamma: jnp.ndarray  # lift stabilisation rate
    prescribed: Prescribed | None
    scene_args: jnp.ndarray  # the scene's `arguments`
    scene: str = eqx.field(static=True)

    @property
    def n_nodes(self) -> int:
        return self.film.X.shape[0]

    def split(self, y):
        n = self.n_nodes
        return y[:n], y[n], y[n + 1], y[n + 2]

    def _rows(self, tau, P, eta, u):
        ev = self.film.evaluate(P, eta, u)
        lz, lx, lt = self.loads(tau)
        rows = {
            "lift": self.film.wall.lift_rate(ev["R"], ev["volume_rate"])
            - self.loads.rate(tau)[0]
            - self.gamma * (lz - ev["lift"]),
            "drag": ev["drag"] - lx,
            "torque": ev["shear"] - lt,
        }
        chosen = scenes.get(self.scene).film_rows(rows, u, ev, tau, self.prescribed, self.scene_args)
        return jnp.stack(chosen), ev

    def solve(self, tau, y):
        """Algebraic unknowns u and the film quantities at (tau, y)."""
        P, eta, _, _ = self.split(y)
        u0 = jnp.zeros(3, dtype=y.dtype)
        (r0, ev0), lin = jax.linearize(lambda u: self._rows(tau, P, eta, u), u0)
        J = jax.vmap(lambda e: lin(e)[0], out_axes=1)(jnp.eye(3, dtype=y.dtype))
        u = jnp.linalg.solve(J, -r0)
        dev = lin(u)[1]
        ev = jax.tree_util.tree_map(lambda a, b: a + b, ev0, dev)  # everything is affine in u
        return Elimination(u, ev)

    def rhs(self, tau, y, args=None):
        return _film_rhs(self, tau, y)

    def shifted_solver(self, tau, y, shift):
        """A callable b -> (shift I - df/dy)^{-1} b at (tau, y) that exploits the grid's structure
        (finite volumes: tridiagonal plus rank 4, `WoodburySolve`)."""
        if not isinstance(self.film, FiniteVolumeFilm):
            raise ValueError("solver.linear_solver = 'woodbury' needs solver.discretisation = 'finite_volume'")
        return woodbury_solver(self, tau, y, shift)

    def _rates(self, u, ev):
        V, deta, W = u
        dP = self.film.pressure_rate(ev["R"])
        return jnp.concatenate([dP, jnp.stack([deta, 0.5 * (V + W), self.theta_rate * (V - W)])])

    def observe(self, tau, y):
        """Everything recorded at a saved time, in reference units (see `Observation`)."""
        P, eta, Xc, theta = self.split(y)
        u, ev = self.solve(tau, y)
        dy = self._rates(u, ev)
        lz, lx, lt = self.loads(tau)
        return {
            "eta": eta,
            "Xc": Xc,
            "theta": theta,
            "V": u[0],
            "deta": u[1],
            "W": u[2],
            "lift": ev["lift"],
            "drag": ev["drag"],
            "shear": ev["shear"],
            "load_lift": lz,
            "load_drag": lx,
            "load_torque": lt,
            "min_gap": jnp.min(ev["H"]),
            "film": ev["H"],  # at the nodes: the thinnest film is read between them (observation.least_films)
            "pressure": P,
            "steady_measure": self._steady_measure(tau, y, dy),
        }

    def _steady_measure(self, tau, y, dy):
        """Relative rate of the gap, |dh_f/dt|/h_f, in units of the gap time 1/Lambda_r (prescribed kinematics:
        and of the film, which the scene leaves free).

        The gap is the slow variable: once the elastic transient (time ~ Lambda_r) is over, the
        pressure, u_c and Omega are slaved to it, so its rate bounds theirs. The rates of the
        pressure and of u_c are not used: the fast far-field modes carry round-off of order
        (largest eigenvalue) x (machine epsilon), a floor of ~1e-7 on any measure built from them.
        """
        _, eta, _, _ = self.split(y)
        n = self.n_nodes
        gap = jnp.abs(dy[n]) / jnp.abs(eta) / self.film.Lambda_r  # |eta|: soft layers settle with h_f < 0
        if not scenes.get(self.scene).kinematics_given:
            return gap
        # The scene sets the gap's rate (zero once its table is flat) and leaves the film free; lift, drag and spin
        # are algebraic in the pressure at given kinematics, so the film's relaxation is what must have settled. It
        # is read through moments of the pressure weighted towards the contact (int P, int P g, int X P g with
        # g = exp(-(X/3)^2)): their rates' round-off floor is ~1e-13, where nodal rates carry the far field's ~1e-7.
        P, dP = y[:n], dy[:n]
        X, w = self.film.X, self.film.weights
        g = jnp.exp(-((X / 3.0) ** 2))
        moments = jnp.stack([w @ P, w @ (g * P), w @ (g * X * P)])
        rates = jnp.stack([w @ dP, w @ (g * dP), w @ (g * X * dP)])
        film = jnp.max(jnp.abs(rates)) / jnp.maximum(jnp.max(jnp.abs(moments)), defaults.FLOOR)
        return jnp.maximum(gap, film / self.film.Lambda_r)

    def steady_measure(self, tau, y):
        return self._steady_measure(tau, y, self.rhs(tau, y))

    def min_gap(self, tau, y):
        P, eta, _, _ = self.split(y)
        return jnp.min(self.film.gap(P, eta))


def woodbury_solver(system: FilmSystem, tau, y, shift) -> WoodburySolve:
    """The structured solve of (shift I - df/dy) at (tau, y) for a `FiniteVolumeFilm` system."""
    n = system.n_nodes
    N = y.shape[0]
    P, eta, _, _ = system.split(y)
    u, _ = system.solve(tau, y)

    def f_P(Pw):
        return system.film.pressure_rate(system.film.evaluate(Pw, eta, u)["R"])

    # tridiagonal of d f_P/dP at fixed (eta, u), by three JVPs with every third node seeded
    idx = jnp.arange(n)
    probes = [jax.jvp(f_P, (P,), ((idx % 3 == k).astype(y.dtype),))[1] for k in range(3)]

    def pick(offset):  # row i's entry in column i + offset lies in the probe seeded at (i + offset) mod 3
        k = (idx + offset) % 3
        return jnp.where(k == 0, probes[0], jnp.where(k == 1, probes[1], probes[2]))

    T_d, T_up, T_lo = pick(0), pick(1), pick(-1)
    dl = jnp.concatenate([jnp.zeros(1, y.dtype), -T_lo[1:], jnp.zeros(N - n, y.dtype)])
    du = jnp.concatenate([-T_up[:-1], jnp.zeros(N - n + 1, y.dtype)])
    d = jnp.concatenate([shift - T_d, jnp.full(N - n, shift, y.dtype)])

    # U: the gap column at fixed u and the response to u; V^T: e_eta and du/dy = -A^{-1} d rows/dy
    def rates_at(w, v):
        Pw, etaw, _, _ = system.split(w)
        return system._rates(v, system.film.evaluate(Pw, etaw, v))

    e_eta = jnp.zeros(N, y.dtype).at[n].set(1.0)
    col_eta = jax.jvp(lambda e: rates_at(y.at[n].set(e), u), (eta,), (jnp.ones_like(eta),))[1]
    col_u = jax.jacfwd(lambda v: rates_at(y, v))(u)  # (N, 3)
    rows_y = jax.jacrev(lambda w: system._rows(tau, system.split(w)[0], system.split(w)[1], u)[0])(y)  # (3, N)
    A = jax.jacfwd(lambda v: system._rows(tau, P, eta, v)[0])(u)
    du_dy = -inv3(A) @ rows_y
    U = jnp.concatenate([col_eta[:, None], col_u], axis=1)
    V = jnp.concatenate([e_eta[None, :], du_dy], axis=0)
    Z = jax.lax.linalg.tridiagonal_solve(dl, d, du, U)
    K = jnp.eye(4, dtype=y.dtype) - V @ Z
    return WoodburySolve(dl, d, du, Z, V, jax.scipy.linalg.lu_factor(K))


@eqx.filter_jit
def _film_rhs(system: FilmSystem, tau, y):
    # A jit boundary inside the solver's trace: the right-hand side is traced once and its jaxpr
    # reused at every stage and Jacobian evaluation, which cuts the tracing time of a solve.
    return _structured_rhs(y, tau, system=system)


@eqx.filter_custom_jvp
def _structured_rhs(y, tau, *, system: FilmSystem):
    u, ev = system.solve(tau, y)
    return system._rates(u, ev)


@_structured_rhs.def_jvp
def _structured_rhs_jvp(primals, tangents, *, system: FilmSystem):
    """The derivative in (y, tau) from the structure (the system, a keyword, is not differentiated):
    the rows and the rates are affine in u, so df = (df/dy at fixed u) dy + (df/dtau at fixed u) dtau
    + (df/du) du with du = -A^{-1} (d rows at fixed u), A = d rows/du. Autodiff through the elimination
    would push every tangent through the linearisation and the 3x3 solve: a Jacobian then costs ~24
    right-hand sides. tau enters through the loads and the prescribed kinematics (Rosenbrock methods
    need df/dtau)."""
    (y, tau), (dy, dtau) = primals, tangents
    dy = jnp.zeros_like(y) if dy is None else dy
    tau = jnp.asarray(tau, dtype=y.dtype)
    dtau = jnp.zeros_like(tau) if dtau is None else jnp.asarray(dtau, dtype=y.dtype)
    P, eta, _, _ = system.split(y)
    u, ev = system.solve(tau, y)

    def at_fixed_u(w, s):
        Pw, etaw, _, _ = system.split(w)
        rows, evw = system._rows(s, Pw, etaw, u)
        return rows, system._rates(u, evw)

    def in_u(v):
        rows, evv = system._rows(tau, P, eta, v)
        return rows, system._rates(v, evv)

    _, (drows, dout) = jax.jvp(at_fixed_u, (y, tau), (dy, dtau))
    A, B = jax.jacfwd(in_u)(u)
    du = -inv3(A) @ drows
    return system._rates(u, ev), dout + B @ du


__all__ = ["FilmSystem", "woodbury_solver"]
