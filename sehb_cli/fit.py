"""Parameter identification: the spec's values that were not measured, fitted to what was.

``fit(spec, parameters, data)`` adjusts numeric spec fields (named by their dotted path) so that
the step response of the nonlinear model (:mod:`sehb_cli.simulate`) matches measured data: time
series of any state or signal, event times with tolerances, and one-sided limits on response
metrics. The method is bounded nonlinear least squares (scipy.optimize.least_squares, trust-region
reflective) on the logarithms of the parameters, so that each moves by factors and stays positive.
The Jacobian's finite-difference columns are one batched compiled integration
(:func:`sehb_cli.ode.compiled.solve` on a batch); several starts within the bounds guard against a
local minimum, and the best is reported.

Confidence: the covariance of the log-parameters is s^2 (J^T J)^-1 at the optimum (the Gauss-Newton
approximation, e.g. Bates and Watts, *Nonlinear Regression Analysis and Its Applications*, Wiley
1988, Sec. 2.3). With a time series, the residuals are weighted relative to each signal's range and
s^2 is their variance, SSR / (m - n); with events and limits alone the tolerances are read as
standard deviations (s^2 = 1). The 95 % interval is log p +- t(0.975, m - n) sigma, back in SI.
Directions of parameter space that the data do not see (singular values of J below
:data:`RANK_TOLERANCE` of the largest) give an unbounded interval.

No I/O here: the data come as arrays (:mod:`sehb_cli.fitdata` reads the files).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sehb_cli.errors import IntegrationError, SpecError
from sehb_cli.spec import Spec

EVENT_METRICS = {
    "contact": "time_to_contact",
    "breakaway": "time_to_breakaway",
    "accumulator_on_block": "time_to_accumulator_block",
    "first_force": "time_to_first_force",
    "band": "time_to_band",
    "settling": "settling_time",
}
"""Event names a data file may use, and the step-response metric (a time from the step) each is."""
TIME_METRICS = ("rise_time_10_90", "time_to_band", "settling_time", *EVENT_METRICS.values())
LIMIT_METRICS = (
    "overshoot",
    "overshoot_braking",
    "valve_reopening",
    "tail_peak_to_peak",
    "final_deviation",
    "final_deviation_braking",
    "peak_support_pressure",
    "peak_hp_pressure",
    "peak_actuator_pressure",
)
"""Response metrics a one-sided limit may bound (see :func:`sehb_cli.simulate.response_metrics`)."""
DIFF_STEP = 1e-3
"""Forward-difference step of the Jacobian in the log-parameters, [-] (1 %: far above the
integration's relative tolerance 1e-5, so that located event times difference cleanly)."""
RANK_TOLERANCE = 1e-6
"""Singular values of the weighted Jacobian below this fraction of the largest count as zero:
the data do not determine the parameter combination along them."""
CORRELATION_LIMIT = 0.95
"""|correlation| above which two fitted parameters are not told apart by the data, [-]."""
SERIES_WEIGHT = 0.01
"""A time series' residuals are divided by this fraction of its measured range (1 %), [-]: the
weights are relative, the residual variance scales the covariance."""
SCREEN_PER_PARAMETER = 8
"""Points of the screen that picks the starts, per fitted parameter (one batched run)."""
VERBOSE = 0
SMOOTHING_WINDOW = 0.02
"""Width of the moving average, [s], over which measured and simulated series are compared first:
a ripple (the supporting piston ringing on its oil column at some hundred hertz when the
accumulator blocks) sampled at a few milliseconds makes the residual rise and fall along the
valley of the parameters as its phase moves; averaged over 20 ms the valley is smooth, and the
fit refines on the raw series from there (a continuation)."""
MAX_EVALUATIONS = 60
"""Largest number of model evaluations (excluding Jacobians) of one start."""


@dataclass(frozen=True)
class Parameter:
    """A spec field to fit: dotted name, value to start from and bounds, SI (``unit``)."""

    name: str
    initial: float
    lower: float
    upper: float
    unit: str = "1"

    def __post_init__(self) -> None:
        if not 0 < self.lower < self.upper:
            raise SpecError(
                f"--param {self.name}: bounds {self.lower:.4g} to {self.upper:.4g} {self.unit}; expected "
                "0 < lower < upper",
                field="--param",
            )


@dataclass(frozen=True)
class EventTarget:
    """A measured event time from the step, [s], with its tolerance (one standard deviation)."""

    name: str
    value: float
    tolerance: float
    source: str = ""

    @property
    def metric(self) -> str:
        return EVENT_METRICS.get(self.name, self.name)


@dataclass(frozen=True)
class LimitTarget:
    """A one-sided limit on a response metric: metric <= limit (``upper``) or >= limit; the
    residual is the violation over ``tolerance`` (SI, fractions for overshoots)."""

    metric: str
    limit: float
    tolerance: float
    upper: bool = True
    source: str = ""

    def violation(self, value: float | None) -> float:
        if value is None or not math.isfinite(value):
            return 1e3
        excess = value - self.limit if self.upper else self.limit - value
        return max(excess, 0.0) / self.tolerance


@dataclass(frozen=True)
class Series:
    """A measured signal (SI) at times from the step, [s]."""

    signal: str
    t: np.ndarray
    values: np.ndarray
    source: str = ""

    @property
    def scale(self) -> float:
        span = float(np.ptp(self.values))
        return SERIES_WEIGHT * (span if span > 0 else max(abs(float(np.mean(self.values))), 1.0))


@dataclass(frozen=True)
class FitData:
    """Everything measured on one step response: the step applied [N], the events, limits and
    series, and the files they came from with their sha256 (provenance)."""

    step: float
    t_end: float
    events: tuple[EventTarget, ...] = ()
    limits: tuple[LimitTarget, ...] = ()
    series: tuple[Series, ...] = ()
    files: tuple[tuple[str, str], ...] = ()

    def __post_init__(self) -> None:
        if not (self.events or self.limits or self.series):
            raise SpecError("--data: nothing to fit; give a time series, events or limits", field="--data")
        if not any((self.events, self.series)):
            raise SpecError(
                "--data: limits alone do not determine a parameter; give a time series or event times",
                field="--data",
            )


@dataclass(frozen=True)
class ParameterResult:
    """One fitted parameter (SI): value, 95 % interval, start, bounds, and whether the data
    determine it (``reason`` says why not)."""

    name: str
    value: float
    ci95: tuple[float, float]
    initial: float
    lower: float
    upper: float
    unit: str
    identifiable: bool
    reason: str = ""

    def to_dict(self) -> dict[str, Any]:
        return {
            "value": self.value,
            "ci95": list(self.ci95),
            "initial": self.initial,
            "bounds": [self.lower, self.upper],
            "unit": self.unit,
            "identifiable": self.identifiable,
            "reason": self.reason,
        }


@dataclass
class Outcome:
    """One model evaluation: the response metrics, the sampled signals, and whether it ran."""

    metrics: dict[str, Any]
    t: np.ndarray
    signals: dict[str, np.ndarray]
    ok: bool = True
    message: str = ""


@dataclass
class FitResult:
    """The identification: fitted parameters, residuals, the fitted response beside the data."""

    parameters: list[ParameterResult]
    correlation: np.ndarray
    residual_rms: dict[str, float]
    targets: list[dict[str, Any]]
    converged: bool
    starts: list[dict[str, Any]]
    cost: float
    wall_time: float
    evaluations: int
    fitted_spec: Spec
    outcome: Outcome
    data: FitData
    notices: list[str] = field(default_factory=list)

    @property
    def targets_met(self) -> bool:
        return all(t["met"] for t in self.targets)

    @property
    def at_bound(self) -> list[str]:
        return [p.name for p in self.parameters if p.reason.startswith("it sits at its bound")]

    @property
    def passed(self) -> bool:
        """Converged, every event and limit met, and no value pinned at a bound."""
        return self.converged and self.targets_met and not self.at_bound

    def to_dict(self) -> dict[str, Any]:
        return {
            "parameters": {p.name: p.to_dict() for p in self.parameters},
            "correlation": {
                "parameters": [p.name for p in self.parameters],
                "matrix": [[float(x) for x in row] for row in self.correlation],
            },
            "residual_rms": self.residual_rms,
            "targets": self.targets,
            "converged": self.converged,
            "targets_met": self.targets_met,
            "at_bound": self.at_bound,
            "passed": self.passed,
            "starts": self.starts,
            "cost": self.cost,
            "evaluations": self.evaluations,
            "wall_time": self.wall_time,
            "step": self.data.step,
            "data": [{"file": f, "sha256": h} for f, h in self.data.files],
            "signals": [s.signal for s in self.data.series],
            "notices": list(self.notices),
        }


# --- the model, evaluated for many parameter sets at once ------------------------------------------


class Evaluator:
    """The step response at log-parameter vectors, a batch of them in one compiled integration."""

    def __init__(self, spec: Spec, parameters: Sequence[Parameter], data: FitData, rtol: float):
        from sehb_cli.simulate import SAMPLE_INTERVAL, StepOptions

        self.spec = spec
        self.names = [p.name for p in parameters]
        self.data = data
        self.options = StepOptions(step=data.step, t_end=data.t_end, rtol=rtol)
        self.options.validate()
        self.grid = np.linspace(0.0, data.t_end, max(2, int(round(data.t_end / SAMPLE_INTERVAL)) + 1))
        self.count = 0

    def spec_at(self, theta: np.ndarray) -> Spec:
        from sehb_cli.sweep import _spec_with

        return _spec_with(self.spec, self.names, np.exp(theta))

    def run(self, thetas: np.ndarray) -> list[Outcome]:
        """One compiled batch over the rows of ``thetas`` (log-parameters)."""
        from sehb_cli.model import brake, core
        from sehb_cli.model.brake import SCALES, BrakeModel
        from sehb_cli.model.parameters import stack_members
        from sehb_cli.ode import compiled
        from sehb_cli.simulate import response_metrics, step_parameters

        thetas = np.atleast_2d(thetas)
        specs = [self.spec_at(th) for th in thetas]
        params = stack_members([step_parameters(s, self.options) for s in specs])
        model = BrakeModel(params)
        y0 = np.atleast_2d(model.initial_state())
        rows = np.atleast_2d(model.vector)
        if len(y0) != len(thetas):
            y0 = np.repeat(y0, len(thetas), axis=0)
        if len(rows) != len(thetas):
            rows = np.repeat(rows, len(thetas), axis=0)
        result = compiled.solve(
            model.problem(events=True),
            (0.0, self.options.t_end),
            y0,
            rows,
            self.grid,
            rtol=self.options.rtol,
            atol=self.options.rtol * SCALES,
        )
        self.count += len(thetas)
        out = []
        status = np.atleast_1d(result.status)
        for i in range(len(thetas)):
            if status[i] < 0 or not np.all(np.isfinite(result.y[i])):
                out.append(
                    Outcome({}, self.grid, {}, ok=False, message=compiled.STATUS.get(int(status[i]), ""))
                )
                continue
            states = result.y[i]
            sig = brake.signals(rows[i], states)
            sig.update({name: states[:, j] for j, name in enumerate(brake.STATES)})
            events = {
                name: (None if math.isnan(when) else float(when))
                for name, when in zip(core.STEP_EVENTS, result.t_events[i], strict=True)
            }
            metrics = response_metrics(
                self.grid, sig, states, self.data.step, specs[i].requirements.settling_band, events
            )
            out.append(Outcome(metrics, self.grid, sig))
        return out


def box_average(t: np.ndarray, values: np.ndarray, window: float) -> np.ndarray:
    """The moving average of ``values`` over [t - window / 2, t + window / 2] at each sample (the
    window shrinks at the ends), for increasing ``t``; ``window`` 0 returns the values."""
    if window <= 0:
        return values
    total = np.concatenate(([0.0], np.cumsum(values)))
    lo = np.searchsorted(t, t - 0.5 * window, side="left")
    hi = np.searchsorted(t, t + 0.5 * window, side="right")
    return (total[hi] - total[lo]) / (hi - lo)


def residuals(outcome: Outcome, data: FitData, window: float = 0.0) -> np.ndarray:
    """Weighted residuals of one evaluation: events over their tolerance, limit violations over
    theirs, series over 1 % of their range and the square root of their length (each series
    weighs as one signal, whatever its sampling). A failed run or a missing event counts as the
    event at the end of the run."""
    r: list[float] = []
    for e in data.events:
        when = outcome.metrics.get(e.metric) if outcome.ok else None
        r.append(((data.t_end if when is None else when) - e.value) / e.tolerance)
    for lim in data.limits:
        value = outcome.metrics.get(lim.metric) if outcome.ok else None
        r.append(min(lim.violation(value), 1e3))
    for s in data.series:
        n = len(s.t)
        if not outcome.ok:
            r.extend([1e3 / math.sqrt(n)] * n)
            continue
        simulated = np.interp(s.t, outcome.t, box_average(outcome.t, outcome.signals[s.signal], window))
        measured = box_average(s.t, s.values, window)
        r.extend(((simulated - measured) / s.scale / math.sqrt(n)).tolist())
    return np.asarray(r, dtype=float)


# --- the fit --------------------------------------------------------------------------------------


def _starts(
    parameters: Sequence[Parameter], n: int, seed: int, cost: Callable[[np.ndarray], np.ndarray]
) -> list[np.ndarray]:
    """The given values first, then the n - 1 best of a screen of SCREEN_PER_PARAMETER points per
    parameter drawn by Latin hypercube in the log-bounds (seeded), judged by ``cost`` (one batch):
    a step response's residuals have local minima (an event shifted by a period of a ripple), and
    a screen of the whole box finds the basins that a local method then refines."""
    from scipy.stats import qmc

    lo = np.log([p.lower for p in parameters])
    hi = np.log([p.upper for p in parameters])
    first = np.clip(np.log([p.initial for p in parameters]), lo, hi)
    if n <= 1:
        return [first]
    size = max(SCREEN_PER_PARAMETER * len(parameters), 2 * n)
    screen = qmc.scale(qmc.LatinHypercube(d=len(parameters), seed=seed).random(size), lo, hi)
    order = np.argsort(cost(screen))
    return [first] + [screen[i] for i in order[: n - 1]]


def _covariance(jac: np.ndarray, res: np.ndarray, n_series: int) -> tuple[np.ndarray, np.ndarray, float]:
    """(covariance of the log-parameters, its finite mask, the t quantile) from the weighted
    Jacobian: s^2 (J^T J)^-1 by the SVD, with unbounded variance along unseen directions."""
    from scipy import stats

    m, n = jac.shape
    _, sv, vt = np.linalg.svd(jac, full_matrices=False)
    seen = sv > RANK_TOLERANCE * (sv[0] if len(sv) and sv[0] > 0 else 1.0)
    if n_series and m > n:
        s2 = float(res @ res) / (m - n)
        quantile = float(stats.t.ppf(0.975, m - n))
    else:
        s2 = 1.0
        quantile = float(stats.norm.ppf(0.975))
    inv = np.where(seen, 1.0 / np.where(seen, sv, 1.0) ** 2, 0.0)
    cov = (vt.T * inv) @ vt * s2
    unseen = np.abs(vt[~seen]).max(axis=0) > 1e-3 if np.any(~seen) else np.zeros(n, bool)
    return cov, ~unseen, quantile


def _identified(
    parameters: Sequence[Parameter],
    theta: np.ndarray,
    jacobian: np.ndarray,
    res: np.ndarray,
    n_series: int,
    bounds: tuple[np.ndarray, np.ndarray],
) -> tuple[list[ParameterResult], np.ndarray, list[str]]:
    """Each fitted value with its 95 % interval (from s^2 (J^T J)^-1 at the optimum, on the
    log-parameters) and whether the data determine it: not where J has no gain in its direction,
    where the interval is wider than the bounds, where it correlates above
    :data:`CORRELATION_LIMIT` with another, or where it sits at a bound. Returns the results, the
    correlation matrix and the notices."""
    lo, hi = bounds
    n = len(parameters)
    cov, finite, quantile = _covariance(jacobian, res, n_series)
    sigma = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(sigma, sigma)
    corr = np.where(np.outer(finite, finite) & (np.outer(sigma, sigma) > 0), corr, np.nan)
    np.fill_diagonal(corr, 1.0)
    results = []
    for i, p in enumerate(parameters):
        value = float(math.exp(theta[i]))
        if finite[i]:
            ci = (math.exp(theta[i] - quantile * sigma[i]), math.exp(theta[i] + quantile * sigma[i]))
        else:
            ci = (0.0, math.inf)
        reason = ""
        if not finite[i]:
            reason = "the data do not see it (a direction of J without gain)"
        elif ci[0] <= p.lower and ci[1] >= p.upper:
            reason = "its 95 % interval is wider than the bounds"
        else:
            partners = [
                parameters[j].name
                for j in range(n)
                if j != i and np.isfinite(corr[i, j]) and abs(corr[i, j]) > CORRELATION_LIMIT
            ]
            if partners:
                reason = f"|correlation| above {CORRELATION_LIMIT:g} with {', '.join(partners)}"
        results.append(
            ParameterResult(p.name, value, ci, p.initial, p.lower, p.upper, p.unit, not reason, reason)
        )
    notices = []
    at_bound = [p.name for i, p in enumerate(parameters) if min(theta[i] - lo[i], hi[i] - theta[i]) < 1e-3]
    if at_bound:
        notices.append(f"at a bound: {', '.join(at_bound)} (widen the bounds, or the model lacks something)")
        # pinned to a bound, the value is not where the data put it: its interval is the bound's
        results = [
            dataclasses.replace(r, identifiable=False, reason="it sits at its bound; the data ask for more")
            if r.name in at_bound
            else r
            for r in results
        ]
    return results, corr, notices


def _names(parameters: Sequence[Parameter]) -> list[str]:
    """The names of the parameters to fit: at least one, none twice."""
    if not parameters:
        raise SpecError("--param: no parameter to fit; name at least one spec field", field="--param")
    names = [p.name for p in parameters]
    if len(set(names)) != len(names):
        raise SpecError(f"--param: a parameter is named twice ({', '.join(names)})", field="--param")
    return names


def fit(
    spec: Spec,
    parameters: Sequence[Parameter],
    data: FitData,
    *,
    starts: int = 3,
    seed: int = 0,
    rtol: float = 1e-5,
    progress: Callable[[str], None] | None = None,
) -> FitResult:
    """Fit ``parameters`` of ``spec`` to ``data`` (see the module's docstring); the best of
    ``starts`` starts (the given values, then seeded draws within the bounds)."""
    from scipy.optimize import least_squares

    from sehb_cli.resolved import Design

    names = _names(parameters)
    begin = time.perf_counter()
    spec = Design.of(spec).spec
    evaluator = Evaluator(spec, parameters, data, rtol)
    lo = np.log([p.lower for p in parameters])
    hi = np.log([p.upper for p in parameters])
    n = len(parameters)
    cache: dict[tuple[bytes, float], np.ndarray] = {}
    window = [0.0]

    def fun(theta: np.ndarray) -> np.ndarray:
        key = (theta.tobytes(), window[0])
        if key not in cache:
            cache[key] = residuals(evaluator.run(theta)[0], data, window[0])
        return cache[key]

    def jac(theta: np.ndarray) -> np.ndarray:
        base = fun(theta)
        # forward steps, backwards where a step would leave the bounds
        steps = np.where(theta + DIFF_STEP <= hi, DIFF_STEP, -DIFF_STEP)
        thetas = theta + np.diag(steps)
        columns = [residuals(o, data, window[0]) for o in evaluator.run(thetas)]
        return np.stack([(c - base) / h for c, h in zip(columns, steps, strict=True)], axis=1)

    def local(x0: np.ndarray) -> Any:
        return least_squares(
            fun,
            x0,
            jac=jac,
            bounds=(lo, hi),
            method="trf",
            x_scale=1.0,
            max_nfev=MAX_EVALUATIONS,
            xtol=1e-10,
            ftol=1e-10,
            gtol=1e-8,
            verbose=VERBOSE,
        )

    stages = [SMOOTHING_WINDOW, 0.0] if data.series else [0.0]

    runs: list[dict[str, Any]] = []
    best = None

    def costs(thetas: np.ndarray) -> np.ndarray:
        return np.array(
            [0.5 * float(np.sum(residuals(o, data, stages[0]) ** 2)) for o in evaluator.run(thetas)]
        )

    if progress and starts > 1:
        progress(f"screening {max(SCREEN_PER_PARAMETER * n, 2 * starts)} points for {starts - 1} more starts")
    first_points = _starts(parameters, starts, seed, costs)
    for index, x0 in enumerate(first_points):
        if progress:
            progress(f"start {index + 1} of {len(first_points)}")
        try:
            sol = None
            for width in stages:  # smoothed first where there are series, then raw
                window[0] = width
                sol = local(x0 if sol is None else sol.x)
        except IntegrationError:
            continue
        assert sol is not None
        cost = float(sol.cost)
        runs.append(
            {
                "start": {name: float(v) for name, v in zip(names, np.exp(x0), strict=True)},
                "value": {name: float(v) for name, v in zip(names, np.exp(sol.x), strict=True)},
                "cost": cost,
                "converged": bool(sol.success and sol.status > 0),
                "evaluations": int(sol.nfev),
            }
        )
        if best is None or cost < best.cost:
            best = sol
        if progress:
            progress(f"start {index + 1}: cost {cost:.4g} after {sol.nfev} evaluations")
    if best is None:
        raise IntegrationError("fit: the model could not be integrated at any start")
    window[0] = 0.0
    theta = best.x
    res = fun(theta)
    jacobian = jac(theta)
    n_series = sum(len(s.t) for s in data.series)
    results, corr, notices = _identified(parameters, theta, jacobian, res, n_series, (lo, hi))
    outcome = evaluator.run(theta)[0]
    return FitResult(
        parameters=results,
        correlation=corr,
        residual_rms=_rms(outcome, data),
        targets=_targets(outcome, data),
        converged=bool(best.success and best.status > 0),
        starts=runs,
        cost=float(best.cost),
        wall_time=time.perf_counter() - begin,
        evaluations=evaluator.count,
        fitted_spec=evaluator.spec_at(theta),
        outcome=outcome,
        data=data,
        notices=notices,
    )


def _rms(outcome: Outcome, data: FitData) -> dict[str, float]:
    """Residual RMS per signal (SI) and over the events (s)."""
    out: dict[str, float] = {}
    for s in data.series:
        simulated = np.interp(s.t, outcome.t, outcome.signals[s.signal])
        out[s.signal] = float(np.sqrt(np.mean((simulated - s.values) ** 2)))
    if data.events:
        errors = [
            (outcome.metrics.get(e.metric) if outcome.metrics.get(e.metric) is not None else data.t_end)
            - e.value
            for e in data.events
        ]
        out["events"] = float(np.sqrt(np.mean(np.square(errors))))
    return out


def _targets(outcome: Outcome, data: FitData) -> list[dict[str, Any]]:
    """Each event and limit: the target, the fitted value and whether it is met."""
    rows: list[dict[str, Any]] = []
    for e in data.events:
        value = outcome.metrics.get(e.metric)
        met = value is not None and abs(value - e.value) <= e.tolerance
        rows.append(
            {
                "kind": "event",
                "name": e.name,
                "target": e.value,
                "tolerance": e.tolerance,
                "value": value,
                "met": met,
            }
        )
    for lim in data.limits:
        value = outcome.metrics.get(lim.metric)
        met = value is not None and lim.violation(value) == 0.0
        rows.append(
            {
                "kind": "limit",
                "name": lim.metric,
                "relation": "<=" if lim.upper else ">=",
                "target": lim.limit,
                "value": value,
                "met": met,
            }
        )
    return rows


# --- the fitted spec -------------------------------------------------------------------------------

DISPLAY_UNITS = {
    "N/m": (1e6, "kN/mm"),
    "m**3/s": (1.0 / 6e4, "l/min"),
    "Pa": (1e5, "bar"),
    "m**3": (1e-6, "ml"),
    "m": (1e-3, "mm"),
    "N": (1.0, "N"),
    "kg": (1.0, "kg"),
    "s": (1e-3, "ms"),
}
"""How a fitted value is written into a spec: the unit engineers read, as the prototype spec does."""


def quantity_text(value: float, si: str) -> str | float:
    """A spec value as a unit string ("34.2 kN/mm"), or the plain number for a unitless field."""
    if not math.isfinite(value):
        return "inf"
    if si == "1":
        return float(f"{value:.6g}")
    factor, unit = DISPLAY_UNITS.get(si, (1.0, si.replace("**", "^")))
    return f"{value / factor:.6g} {unit}"


def calibration_table(result: FitResult, date: str, tool: str) -> dict[str, Any]:
    """The provenance of the fitted values: when, from which data (sha256), how well, and each
    value's interval (the spec's [calibration] table)."""
    return {
        "date": date,
        "tool": tool,
        "data": [{"file": f, "sha256": h} for f, h in result.data.files],
        "step": quantity_text(result.data.step, "N"),
        "signals": [s.signal for s in result.data.series],
        "events": {
            e.name: f"{e.value * 1e3:.6g} ms +- {e.tolerance * 1e3:.6g} ms" for e in result.data.events
        },
        "limits": {
            lim.metric: f"{'<=' if lim.upper else '>='} {quantity_text(lim.limit, _limit_unit(lim.metric))}"
            for lim in result.data.limits
        },
        "residual_rms": {
            k: (f"{v * 1e3:.4g} ms" if k == "events" else v) for k, v in result.residual_rms.items()
        },
        "converged": result.converged,
        "targets_met": result.targets_met,
        "starts": len(result.starts),
        "parameters": {
            p.name: {
                "value": quantity_text(p.value, p.unit),
                "ci95": [quantity_text(p.ci95[0], p.unit), quantity_text(p.ci95[1], p.unit)],
                "initial": quantity_text(p.initial, p.unit),
                "identifiable": p.identifiable,
                **({"reason": p.reason} if p.reason else {}),
            }
            for p in result.parameters
        },
    }


def _limit_unit(metric: str) -> str:
    return "Pa" if metric.startswith("peak_") else "1"


def fitted_document(raw: dict[str, Any], result: FitResult, calibration: dict[str, Any]) -> dict[str, Any]:
    """The user's spec as read (``raw``) with the fitted values set and the [calibration] table."""
    out = {k: dict(v) if isinstance(v, dict) else v for k, v in raw.items()}
    for p in result.parameters:
        section, _, key = p.name.partition(".")
        out.setdefault(section, {})[key] = quantity_text(p.value, p.unit)
    out["calibration"] = calibration
    return out
