"""Fit free scenario keys to measured steady states: Levenberg-Marquardt (MINPACK, through SciPy) on exact gradients
(`fitting.sensitivity`), several starts, and the linearised uncertainty at the optimum (docs/fitting.md).

Each row of the data is one experiment: the base scenario with the row's keys set and the free keys at the
iterate. Its steady state is solved directly (the first time from scratch, then by Newton from the row's last
state on its grid, `models.steady.resolve`), and at the optimum once more from scratch, so that what is reported
is the simulator's own steady state there. Residuals are (model - data)/sigma, or, without sigma columns,
(model - data)/|data| (equal relative errors, their size estimated from the residuals).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..errors import (
    FitError,
    FitFailed,
    NonConvergence,
    NoSteadyState,
    NotDifferentiable,
    ScenarioError,
    TransientError,
)
from ..io.scenario import Scenario
from .data import MEASURED, Data
from .parameters import Free, field_jacobian, value_of
from .sensitivity import QUANTITIES, sensitivities

TOL = 1e-10
"""Levenberg-Marquardt (MINPACK) stops when a step reduces the cost by less than this share of it, or changes the
scaled coordinates by less than this share of them, or the gradient is below it against the residuals (SciPy's
ftol, xtol, gtol)."""
MAX_EVALUATIONS = 200
"""Model evaluations allowed per start."""
SINGULAR = 1e-7
"""A Jacobian whose smallest singular value is below this share of its largest leaves a combination of the free
parameters undetermined (exact degeneracies sit at round-off, ~1e-15; a resolved one well above)."""
GOODNESS = 1e-3
"""With sigma columns, a sum of squares in either tail of its chi-square distribution (N - k degrees of freedom)
beyond this probability is warned of: the model at its best does not explain the data within their sigmas, or the
sigmas are far too large; the intervals assume neither."""
PENALTY = 1e8
"""The weighted residual of every measurement at an iterate where the model has no value (outside the scenario's
ranges, or no steady state): the solver rejects the step and shortens the next."""
RESOLVE_AGREEMENT = 1e-6
"""The optimum's predictions re-solved from scratch must agree with the iterates' (warm, grid held) to this,
relative, or the solver goes on from there."""


@dataclasses.dataclass(frozen=True)
class Start:
    """One start of the solver: its values (free keys), the cost it reached and how it ended."""

    values: dict
    cost: float
    steps: int
    outcome: str


@dataclasses.dataclass(frozen=True)
class FitResult:
    """A fit: the estimates of the free keys, their standard errors and 95 % intervals, the covariance and
    correlation (in the order of `free`), the predictions and weighted residuals (rows x data columns, NaN where
    a row measures nothing), the identifiability verdict, the starts, and what the fit used."""

    free: tuple
    estimate: dict
    std_error: dict
    interval: dict
    covariance: np.ndarray
    correlation: np.ndarray
    predictions: np.ndarray
    residuals: np.ndarray
    cost: float
    dof: int
    scale: float
    singular_values: np.ndarray
    undetermined: list
    starts: list
    laws: list
    data: Data
    scenario: Scenario
    resolved_change: float
    weighting: str
    p_value: float = math.nan
    """With sigma columns, P(chi-square with `dof` degrees of freedom >= the sum of squares); NaN without."""
    warnings: list = dataclasses.field(default_factory=list)

    def as_dict(self) -> dict:
        """JSON-ready record (SI; intervals as [low, high])."""
        keys = [f.key for f in self.free]
        return {
            "free": [dataclasses.asdict(f) for f in self.free],
            "estimate": self.estimate,
            "std_error": self.std_error,
            "interval_95": {k: list(v) for k, v in self.interval.items()},
            "covariance": {"keys": keys, "matrix": self.covariance.tolist()},
            "correlation": {"keys": keys, "matrix": self.correlation.tolist()},
            "data": {
                "path": self.data.path,
                "keys": list(self.data.keys),
                "settings": self.data.settings.tolist(),
                "times_s": None if self.data.times is None else self.data.times.tolist(),
                "columns": list(self.data.columns),
                "values": _nan_to_none(self.data.values),
                "predictions": _nan_to_none(self.predictions),
                "residuals": _nan_to_none(self.residuals),
            },
            "cost": self.cost,
            "dof": self.dof,
            "residual_scale": self.scale,
            "weighting": self.weighting,
            "p_value": None if not math.isfinite(self.p_value) else self.p_value,
            "singular_values": self.singular_values.tolist(),
            "undetermined": self.undetermined,
            "starts": [dataclasses.asdict(s) for s in self.starts],
            "wall_laws": self.laws,
            "resolved_change": self.resolved_change,
            "warnings": self.warnings,
            "scenario": self.scenario.resolved_toml(),
        }


def _nan_to_none(a: np.ndarray) -> list:
    return [[None if not math.isfinite(x) else float(x) for x in row] for row in np.asarray(a)]


class _Model:
    """The data's rows as steady states of the scenario at the free keys' values: weighted residuals and their
    Jacobian in the solver's coordinates."""

    def __init__(self, scenario: Scenario, data: Data, free: tuple):
        self.scenario, self.data, self.free = scenario, data, free
        self.rows = [dict(zip(data.keys, (float(v) for v in row))) for row in data.settings]
        self.states: list = [None] * len(self.rows)
        start = {f.key: value_of(scenario, f.key) for f in free}
        self.laws = [self._scenario(i, start, None).parameters.wall_law for i in range(len(self.rows))]
        self.mask = data.measured
        self.index = [QUANTITIES.index(MEASURED[c]) for c in data.columns]
        if data.sigma is not None:
            self.weight, self.weighting = data.sigma, "sigma"
        else:
            self.weight, self.weighting = np.abs(data.values), "relative"
        if np.any(self.weight[self.mask] == 0):
            raise FitError(f"{data.path}: a measurement of 0 cannot be weighted by its own size; give sigma_ columns")
        self.rejected: list = []
        self.warnings: list = []
        self.held: list = []  # series: each experiment's start in metres and seconds, at the scenario's values
        if data.times is not None:
            from .forward import held_start

            self.held = [held_start(self._scenario(int(rows[0]), start, None)) for rows in data.experiments()]

    def _scenario(self, i: int, values: dict, law: str | None) -> Scenario:
        changes = {**self.rows[i], **values}
        if law is not None:
            changes["layer.model"] = law
        try:
            return self.scenario.replace(changes)
        except ScenarioError as e:
            raise FitFailed(f"row {i + 1} of {self.data.path}: {e}") from None

    def values(self, phi) -> dict:
        values = {f.key: f.theta(float(x)) for f, x in zip(self.free, phi)}
        if not all(math.isfinite(v) for v in values.values()):
            raise FitFailed(f"the iterate {values} is beyond float64's range")
        return values

    def evaluate(self, phi, fresh: bool = False):
        """(residuals over the measured entries, their Jacobian d r/d phi, predictions rows x columns)."""
        values = self.values(phi)
        slopes = np.array([f.slope(float(x)) for f, x in zip(self.free, phi)])
        keys = [f.key for f in self.free]
        predictions = np.full(self.data.values.shape, np.nan)
        J = np.zeros(self.data.values.shape + (len(self.free),))
        if self.data.times is not None:
            self._series(values, keys, slopes, predictions, J)
        else:
            for i in range(len(self.rows)):
                sc = self._scenario(i, values, self.laws[i])
                state = self._solve(i, sc, fresh)
                try:
                    s = sensitivities(state)
                except NotDifferentiable as e:
                    raise FitFailed(f"row {i + 1} of {self.data.path}: {e}") from None
                dy = s.jacobian @ field_jacobian(sc, keys) * slopes
                predictions[i] = s.values[self.index]
                J[i] = dy[self.index]
        r = (predictions - self.data.values) / np.where(self.mask, self.weight, 1.0)
        Jr = J / np.where(self.mask, self.weight, 1.0)[..., None]
        return r[self.mask], Jr[self.mask], predictions

    def _series(self, values: dict, keys: list, slopes: np.ndarray, predictions: np.ndarray, J: np.ndarray) -> None:
        """Series data: each experiment's run at the free keys' values, with its forward sensitivities
        (`forward.series_sensitivities`), into the rows of its samples."""
        from .forward import series_sensitivities

        for rows, held in zip(self.data.experiments(), self.held):
            i = int(rows[0])
            sc = self._scenario(i, {**values, **held}, self.laws[i])
            try:
                s = series_sensitivities(sc, self.data.times[rows], field_jacobian(sc, keys))
            except (FitError, FitFailed) as e:
                raise FitFailed(
                    f"the experiment of row {i + 1} of {self.data.path} at {self.values_text(sc)}: {e}"
                ) from None
            predictions[rows] = s.values[:, self.index]
            J[rows] = s.jacobian[:, self.index, :] * slopes

    def _solve(self, i: int, sc: Scenario, fresh: bool):
        from ..models.steady import resolve, steady_state

        p, previous = sc.parameters, self.states[i]
        state = None
        if previous is not None and not fresh:
            try:
                state = resolve(previous, p)
            except NonConvergence:
                state = None
        if state is None:
            try:
                state = steady_state(p)
            except (NonConvergence, NoSteadyState) as e:
                failure = f"row {i + 1} of {self.data.path}: no steady state at {self.values_text(sc)}: {e}"
                if not (fresh and previous is not None):
                    state = _from_relaxation(sc, failure)
                    self.warnings.append(
                        f"{failure}; its state was found by relaxation, then Newton from the relaxed state"
                    )
                else:  # the check failed: a warning beside the warm solve's value
                    try:
                        state = resolve(previous, p)
                    except NonConvergence as warm:
                        raise FitFailed(f"{failure}; and from its last state: {warm}") from None
                    self.warnings.append(f"{failure}; its prediction is the warm solve's, on the grid it started from")
        self.states[i] = state
        return state

    def values_text(self, sc: Scenario) -> str:
        return ", ".join(f"{f.key} = {value_of(sc, f.key):.6g}" for f in self.free)


def _from_relaxation(sc: Scenario, failure: str):
    """The direct steady state of a row whose direct solve failed: its transient relaxed to the steady stop
    (`simulation.relax`), then Newton in the dry contact's scales from the relaxed film (`relaxation.newton_from`):
    a root the sensitivities differentiate. FitFailed, after `failure`, saying which step failed."""
    from ..simulation import relax
    from ..simulation.relaxation import newton_from

    try:
        r = relax(sc)
    except TransientError as e:
        raise FitFailed(f"{failure}; its relaxation failed: {e}") from None
    if r.status == "interrupted":  # the fit's interrupt, as `transient steady` passes it on: named by the fit
        raise KeyboardInterrupt
    if r.status != "steady":
        raise FitFailed(f"{failure}; its relaxation ended {r.status}: {r.message}")
    try:
        state = newton_from(r)
    except (NonConvergence, NoSteadyState) as e:
        raise FitFailed(f"{failure}; it relaxed, and Newton from the relaxed state failed: {e}") from None
    if state is None:
        raise FitFailed(f"{failure}; it relaxed, but its model keeps no film to start Newton from")
    return state


def fit(
    scenario: Scenario,
    data: Data,
    free,
    starts: int = 1,
    seed: int = 0,
    progress=None,
) -> FitResult:
    """Fit the free keys (`Free`s) of `scenario` to `data` (module docstring): `starts` solver starts, the first
    from the scenario's values, the others spread about it (a factor up to 3 either way in log coordinates, a
    quarter of the bounds' span otherwise; seeded), the lowest cost kept."""
    free = tuple(free)
    if isinstance(starts, bool) or not isinstance(starts, int) or starts < 1:
        raise FitError(f"starts = {starts!r} is invalid: allowed an integer >= 1")
    if not free:
        raise FitError("no free key: name at least one (--free KEY)")
    if len({f.key for f in free}) != len(free):
        raise FitError(f"a free key is named twice: {[f.key for f in free]}")
    overlap = sorted({f.key for f in free} & set(data.keys))
    if overlap:
        raise FitError(f"{overlap} are both free and set by the data's columns")
    if data.times is not None:
        from .forward import moves_held

        for f, moves in zip(free, moves_held(field_jacobian(scenario, [f.key for f in free]))):
            if moves:
                raise FitError(
                    f"--free {f.key}: series data are fitted in the units of the base scenario's run, whose length unit "
                    "l_r = sqrt(2 a h_r) this key sets: hold it (or fit it to steady data)"
                )
    model = _Model(scenario, data, free)
    n_meas = int(model.mask.sum())
    if n_meas < len(free):
        raise FitError(f"{n_meas} measurements cannot determine {len(free)} free keys")
    last: dict = {}  # the model's last evaluation with its rows' present states: (phi, (r, J, predictions))

    def evaluate(phi, fresh: bool = False):
        """`_Model.evaluate`, once per phi: the solver asks for the residuals, then the Jacobian, at one phi, and the
        start's check and the optimum's cost ask again where it has been."""
        phi = np.asarray(phi, dtype=float)
        if fresh or last.get("phi") is None or not np.array_equal(last["phi"], phi):
            last.update(phi=phi.copy(), value=model.evaluate(phi, fresh))
        return last["value"]

    def lenient(phi):  # for the solver: an iterate the model cannot take is a step it rejects
        try:
            return evaluate(phi)[:2]
        except FitFailed as e:
            model.rejected.append(str(e))
            return np.full(n_meas, PENALTY), np.zeros((n_meas, len(free)))

    phi0 = np.array([f.phi(value_of(scenario, f.key)) for f in free])
    rng = np.random.default_rng(seed)
    origins = [phi0] + [phi0 + _spread(free, rng) for _ in range(starts - 1)]
    tried, best = [], None
    for k, origin in enumerate(origins):
        model.states, model.rejected = [None] * len(model.rows), []
        last.clear()
        try:
            evaluate(origin)  # the start must be a state of the model
            phi, steps, outcome = _solve(lenient, origin)
            r = evaluate(phi)[0]
        except FitFailed as e:
            tried.append(Start(model.values(origin), math.inf, 0, f"failed: {e}"))
            continue
        if model.rejected:
            outcome += f"; {len(model.rejected)} iterate(s) rejected (the last: {model.rejected[-1][:200]})"
        cost = 0.5 * float(r @ r)
        tried.append(Start(model.values(origin), cost, steps, outcome))
        if progress:
            progress(f"start {k + 1}/{len(origins)}: cost {cost:.6g} after {steps} steps ({outcome})")
        if best is None or cost < best[1]:
            best = (phi, cost, list(model.states))
    if best is None:
        raise FitFailed("every start failed: " + "; ".join(s.outcome for s in tried))
    phi, _, states = best
    model.states = states
    last.clear()
    if data.times is not None:  # series: every evaluation is already a run from the start
        (r, J, predictions), change = evaluate(phi), 0.0
    else:
        change = math.inf
        for _ in range(3):  # the optimum re-solved from scratch; on from there if the warm iterates had drifted
            warm = evaluate(phi)[2]
            r, J, predictions = evaluate(phi, fresh=True)
            change = float(np.nanmax(np.abs(predictions / warm - 1.0)))
            if change <= RESOLVE_AGREEMENT:
                break
            phi, _, _ = _solve(lenient, phi)
    return _result(model, free, phi, r, J, predictions, tried, change)


def _solve(evaluate, origin):
    """Levenberg-Marquardt (MINPACK's, through SciPy) from `origin`: (phi, evaluations, outcome)."""
    from scipy.optimize import least_squares

    origin = np.asarray(origin, dtype=float)
    sol = least_squares(  # in coordinates from the origin: MINPACK's first step bound is then 100, not 100 |phi|
        lambda x: evaluate(origin + x)[0],
        np.zeros_like(origin),
        jac=lambda x: evaluate(origin + x)[1],
        method="lm",
        ftol=TOL,
        xtol=TOL,
        gtol=TOL,
        max_nfev=MAX_EVALUATIONS,
    )
    outcome = "converged" if sol.status > 0 else f"stopped: {sol.message}"
    return origin + np.asarray(sol.x), int(sol.nfev), outcome


def _spread(free: tuple, rng) -> np.ndarray:
    out = []
    for f in free:
        if f.lower is not None:
            out.append(rng.uniform(-1.0, 1.0))  # the logistic coordinate: about a quarter of the span
        elif f.log:
            out.append(rng.uniform(-math.log(3.0), math.log(3.0)))
        else:
            out.append(0.0)
    return np.array(out)


def _result(model: _Model, free, phi, r, J_phi, predictions, starts, change) -> FitResult:
    data = model.data
    n, k = r.size, len(free)
    dof = n - k
    slopes = np.array([f.slope(float(x)) for f, x in zip(free, phi)])
    ssr = float(r @ r)
    scale = 1.0 if model.weighting == "sigma" else (ssr / dof if dof > 0 else math.nan)
    _, s, Vt = np.linalg.svd(J_phi, full_matrices=False)
    null = [(v, sv) for v, sv in zip(Vt, s) if sv < SINGULAR * s[0]]
    undetermined = [_combination(free, v, s[0], sv) for v, sv in null]
    cov_phi = scale * np.linalg.pinv(J_phi.T @ J_phi, rcond=SINGULAR**2, hermitian=True)
    for v, _ in null:  # a key that moves along an undetermined direction has no error bar
        for j in np.flatnonzero(np.abs(v) > 1e-6):
            cov_phi[j, :] = cov_phi[:, j] = np.nan
    cov = cov_phi * np.outer(slopes, slopes)
    sd_phi = np.sqrt(np.diag(cov_phi))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov_phi / np.outer(sd_phi, sd_phi)
    q = 1.959963984540054 if model.weighting == "sigma" else _t_quantile(0.975, dof)
    values = model.values(phi)
    interval = {
        f.key: tuple(sorted((f.theta(float(x) - q * sd), f.theta(float(x) + q * sd))))
        for f, x, sd in zip(free, phi, sd_phi)
    }
    residuals = np.full(data.values.shape, np.nan)
    residuals[model.mask] = r
    p_value = _chi_square_tail(ssr, dof) if model.weighting == "sigma" else math.nan
    if math.isfinite(p_value) and min(p_value, 1.0 - p_value) < GOODNESS:
        side = (
            "larger than the sigmas allow: the model at its best does not explain the data (a key held at a wrong "
            "value, a wrong wall law or scene), or the sigmas are too small"
            if p_value < 0.5
            else "much smaller than the sigmas: the sigmas are too large"
        )
        model.warnings.append(
            f"the residuals are {side} (sum of squares {ssr:.4g} over {dof} degrees of freedom, chi-square "
            f"P(>=) = {p_value:.2g}); the intervals, which assume the model and the sigmas, mean little"
        )
    with np.errstate(invalid="ignore"):
        signed = np.array([c in ("u_c_m_s", "omega_rad_s") for c in data.columns])  # h_f < 0 is a state
        opposite = np.argwhere(signed & data.measured & (np.sign(predictions) * np.sign(data.values) < 0))
    if len(opposite):
        where = ", ".join(f"row {i + 1} {data.columns[j]}" for i, j in opposite[:4])
        more = f" and {len(opposite) - 4} more" if len(opposite) > 4 else ""
        model.warnings.append(
            f"{len(opposite)} measured value(s) have the opposite sign to the fitted model's ({where}{more}): "
            "x and u_c point down the slope and Omega > 0 is rolling (docs/model.md section 1)"
        )
    if dof <= 0 and model.weighting != "sigma":
        model.warnings.append(
            f"{n} measurement(s) for {k} free key(s): no residual is left to size the errors without sigma columns, "
            "so the keys have no error bars, and nothing checks the model against the data"
        )
    for f, x in zip(free, phi):
        if f.lower is not None and abs(float(x)) > 12.0:  # within ~6e-6 of the span's end
            end = f.lower if x < 0 else f.upper
            model.warnings.append(
                f"{f.key} = {values[f.key]:.6g} ended at its bound {end:g}: the data push it there, and its error bar "
                "(linearised through the bound's map) means nothing"
            )
    return FitResult(
        free=free,
        estimate=values,
        std_error={
            f.key: float(math.sqrt(cov[j, j])) if math.isfinite(cov[j, j]) else math.nan for j, f in enumerate(free)
        },
        interval=interval,
        covariance=cov,
        correlation=corr,
        predictions=predictions,
        residuals=residuals,
        cost=0.5 * ssr,
        dof=dof,
        scale=scale,
        singular_values=s,
        undetermined=undetermined,
        starts=starts,
        laws=model.laws,
        data=data,
        scenario=model.scenario.replace(values),
        resolved_change=change,
        weighting=model.weighting,
        p_value=p_value,
        warnings=list(dict.fromkeys(model.warnings)),
    )


def _combination(free, v, s_max, s) -> dict:
    """An undetermined direction v (in the solver's coordinates, log where the key is) in words: how the keys may
    change together without changing any prediction."""
    v = v / v[np.argmax(np.abs(v))]
    terms = [(f, float(c)) for f, c in zip(free, v) if abs(c) > 1e-6]
    moves = ", ".join(f"{f.key} x t^{c:.3g}" if f.log else f"{f.key} + {c:.3g} t" for f, c in terms)
    words = f"the predictions do not change as {moves} (any t): the data cannot separate these keys"
    if len(terms) == 2 and all(f.log for f, _ in terms):
        (f0, c0), (f1, c1) = terms
        words += f"; they determine {f0.key}^{c1:.3g} * {f1.key}^{-c0:.3g}"
    return {"direction": {f.key: c for f, c in terms}, "relative_singular_value": float(s / s_max), "in_words": words}


def _chi_square_tail(ssr: float, dof: int) -> float:
    """P(X >= ssr) for X chi-square with `dof` degrees of freedom; NaN without a degree of freedom."""
    from scipy.stats import chi2

    return float(chi2.sf(ssr, dof)) if dof > 0 else math.nan


def _t_quantile(p: float, dof: int) -> float:
    """Student's t quantile with `dof` degrees of freedom."""
    from scipy.stats import t

    return float(t.ppf(p, dof)) if dof > 0 else math.nan


__all__ = ["GOODNESS", "MAX_EVALUATIONS", "SINGULAR", "TOL", "FitResult", "Free", "Start", "fit"]
