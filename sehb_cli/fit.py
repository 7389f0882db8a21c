"""Parameter identification: the spec's values that were not measured, fitted to what was.

``fit(spec, parameters, data)`` adjusts numeric spec fields (named by their dotted path) so that
the step response of the nonlinear model (:mod:`sehb_cli.simulate`) matches measured data: time
series of any state or signal, event times with tolerances, and one-sided limits on response
metrics. The method is bounded nonlinear least squares (scipy.optimize.least_squares, trust-region
reflective) on the logarithms of the parameters, so that each moves by factors and stays positive.
Beside the spec's values it can fit what belongs to the measurement, not the brake: the time of
the step on the data's clock, and a pure delay and a first-order lag of each sensor (applied to
the simulated signal, never to the model). The Jacobian's central-difference columns are one
batched compiled integration (:func:`sehb_cli.ode.compiled.solve` on a batch); several starts
within the bounds guard against a local minimum.

The model is then tested against the data: each signal's noise is estimated (from the record
before the step, from a high-pass of the record, or as the user gives it) and the residuals must
look like it: their RMS within :data:`RATIO_LIMIT` of the noise, and white (lag-1 autocorrelation
and the mean over windows of the record, each within :data:`Z_LIMIT` standard errors). A fit whose
residuals are not noise is not passed: the model does not explain the data.

Confidence: the covariance of the parameters is s^2 (J^T J)^-1 at the optimum (the Gauss-Newton
approximation, e.g. Bates and Watts, *Nonlinear Regression Analysis and Its Applications*, Wiley
1988, Sec. 2.3), with the residuals weighted by each signal's noise and s^2 = SSR / (m - n), the
measured residual variance; the 95 % interval is p +- t(0.975, m - n) sigma (on log p for a spec
value), each principal direction's width read from the cost itself where it is wider (the edge of
the likelihood-ratio region, :func:`_profiled`). With events and limits alone the tolerances are
read as standard deviations (s^2 = 1) and the interval is the values' sensitivity to the events'
tolerances, not a confidence interval. Values that enter the model only as a combination (the
model's own null directions, :func:`structural_null`), and directions the cost does not rise
along, leave the values in them not determined; the combination of two that the data do
determine is reported with its interval.

No I/O here: the data come as arrays (:mod:`sehb_cli.fitdata` reads the files).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections import OrderedDict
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
DIFF_STEP = 1e-2
"""Central-difference step of the Jacobian in the log-parameters, [-] (1 %: a step that moves
the ringing at the block by whole samples rather than by a fraction of one, so that the
difference sees the trend and not the ringing's phase; the error of the central difference is
of the order of the step squared)."""
TIME_STEP = 0.2
"""Central-difference step of a step time, a delay or a lag, [ms] (two samples of the model's
0.1 ms grid)."""
TIME_UNIT = 1e-3
"""A step time, a delay or a lag is fitted in milliseconds, [s]: a move of one is of the order of
a move of one in a log-parameter (a factor e)."""
RANK_TOLERANCE = 1e-6
"""Singular values of the weighted Jacobian below this fraction of the largest count as zero:
the data do not determine the parameter combination along them."""
PROFILE_MIN = 0.02
"""Smallest base move along a direction at which the cost is profiled (2 % of a spec value):
twice the Jacobian's step, over the ringing's bumps."""
PROFILE_RESTARTS = 2
"""How many times the local fit goes on from a profile point of lower cost than its optimum."""
PROFILE_MULTIPLES = (1.0, 1.5, 2.0, 3.0)
"""Moves along a direction, as multiples of the base move (the Jacobian's 95 % half-width), at
which the cost is profiled, both ways."""
VALUE_PROFILE_MULTIPLES = (1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0)
"""Moves along one value at which its profile is taken, as multiples of its 95 % half-width from
the Jacobian, both ways (:func:`_value_profiles`)."""
VALUE_PROFILE_REACH = 0.15
"""Least reach of a value's profile (log units, 16 % of a spec value): the march goes on by
factors of 1.5 to it, to find another valley along the value."""
VALUE_PROFILE_SPREAD = 1.5
"""A value's profile reaches at least this many times as far as the starts' ends lie from the
best (starts that end far apart say the valley is rugged: another basin may lie beyond them)."""
VALUE_PROFILE_FARTHEST = 1.0
"""The farthest a value's profile reaches, log units (a factor e)."""
VALLEY_FITS = 2
"""How many dips of the values' profiles beyond their edges (another valley) are fitted from."""
PROFILE_LIMIT = 0.5
"""Largest move along a direction at which the cost is profiled (log units, a factor 1.65 of a
spec value; milliseconds of a time)."""
STRUCTURAL_TOLERANCE = 1e-7
"""Singular values of the model parameters' derivative below this fraction of the largest are
zero: the model does not change along that direction (rounding of the mapping is near 1e-14)."""
CHI2_95 = 3.841
"""chi^2(0.95, 1): the rise of SSR / s^2 along a direction that a 95 % interval allows."""
CORRELATION_LIMIT = 0.95
"""|correlation| above which two fitted parameters are named as strongly correlated, [-]."""
NOISE_RESOLUTION = 1e-3
"""The smallest noise assumed, as a fraction of a signal's range, [-]: a logger's quantisation
(12 bits over its span are 2.4e-4) and the model's own integration error (relative tolerance
1e-5) lie below it; residuals below it are noise whatever their shape."""
PRE_STEP_SAMPLES = 20
"""Samples before the step from which a signal's noise is estimated (fewer: a high-pass of the
record, the median absolute second difference)."""
RATIO_LIMIT = 1.5
"""Largest residual RMS over the estimated noise of a signal whose residuals are noise, [-]."""
Z_LIMIT = 4.5
"""Largest lag-1 autocorrelation times sqrt(n), and largest window mean over its standard error,
of residuals that are white, [-] (p about 1e-4 each: a handful of signals and windows keep the
chance of a false refusal near 1e-3)."""
WINDOWS = 20
"""Windows of the record (equal numbers of samples) over which the residual's mean is tested."""
STEP_SEARCH = 0.03
"""How far the fitted step time may move from the estimate of the data's onset, either way, [s]."""
ONSET_LEVEL = (6.0, 0.05)
"""A signal's onset: where it first leaves its starting level by more than the larger of this
many noise and this fraction of its range, for three samples running."""
ONSET_START = 5e-3
"""The start of a record over which its starting level is taken, [s] (a few samples at 1 kHz, the
first sample at 200 Hz: the brake moves within some ten milliseconds of the step)."""
SENSOR_BOUNDS = (0.0, 0.05)
"""Bounds of a fitted sensor delay or lag, [s]."""
LAG_TEST_P = 1e-3
"""Chance that the sensor-lag test (:func:`_lag_test`) refuses a fit whose model is right: its
likelihood ratio is compared with chi^2(1 - p, 1) (the residual test's own limits are near 1e-4
each, a handful of them)."""
COARSE_LOGGING = 2e-3
"""A sample interval, [s], from which a logger's anti-alias lag is a fair part of a sample (500 Hz
and coarser): a lag not declared is fitted (:func:`_with_coarse_lags`)."""
LAG_TEST_LEAST = 1e-4
"""A fitted lag below this (one sample of the model's grid), [s], is no lag: a lower cost found
with it is the optimum's, not the lag's (see :func:`_lag_test`)."""
SCREEN_PER_PARAMETER = 8
"""Points of the screen that picks the starts, per fitted parameter (one batched run)."""
VERBOSE = 0
SMOOTHING_WINDOWS = (0.05, 0.02)
"""Width of the moving average, [s], over which measured and simulated series are compared first:
a ripple (the supporting piston ringing on its oil column at some hundred hertz when the
accumulator blocks) sampled at a few milliseconds makes the residual rise and fall along the
valley of the parameters as its phase moves; averaged over 20 ms the valley is smooth, and the
fit refines on the raw series from there (a continuation)."""
MAX_EVALUATIONS = 60
"""Largest number of model evaluations (excluding Jacobians) of one start."""
BARRIER_POINTS = (0.25, 0.5, 0.75)
"""Where on the line from the best minimum to another the cost is read for a barrier between them."""
MINIMA_SIGMAS = 3.0
"""Two minima whose costs differ by less than this many standard deviations of that difference
under the noise are equal within the noise (see :func:`_minima`)."""
CONFIDENCE = "95 % confidence"
SENSITIVITY = "sensitivity to the events' tolerances"
"""What an interval is: a confidence interval (time series, residual variance measured), or how
far the values move when the events move by their tolerances (events and limits alone)."""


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
    """A measured signal (SI) at times [s]: from the step, or on the data's own clock when the
    step time is fitted (:attr:`FitData.auto_step`). ``noise`` is its noise as the user gives it
    (one standard deviation, SI; None: estimated)."""

    signal: str
    t: np.ndarray
    values: np.ndarray
    source: str = ""
    noise: float | None = None

    @property
    def scale(self) -> float:
        span = float(np.ptp(self.values))
        return span if span > 0 else max(abs(float(np.mean(self.values))), 1.0)


@dataclass(frozen=True)
class Sensor:
    """What a signal's sensor adds to the brake's response: a pure delay, a first-order lag,
    each fitted (``delay``, ``lag``) or declared, known (``known_delay``, ``known_lag``, [s]: a
    logger's anti-alias filter as its data sheet gives it)."""

    signal: str
    delay: bool = False
    lag: bool = False
    known_delay: float | None = None
    known_lag: float | None = None


@dataclass(frozen=True)
class FitData:
    """Everything measured on one step response: the step applied [N], the events, limits and
    series, the files they came from with their sha256 (provenance); whether the step time is
    fitted (``auto_step``: the series are on the data's clock) and the sensors to fit."""

    step: float
    t_end: float
    events: tuple[EventTarget, ...] = ()
    limits: tuple[LimitTarget, ...] = ()
    series: tuple[Series, ...] = ()
    files: tuple[tuple[str, str], ...] = ()
    auto_step: bool = False
    sensors: tuple[Sensor, ...] = ()
    step_at: float = 0.0
    coarse_lags: tuple[str, ...] = ()
    """Signals of a coarse record with no anti-alias lag declared, whose lag the fit therefore
    fits and whose fit it does not pass (set by the fit, :func:`_with_coarse_lags`)."""

    def __post_init__(self) -> None:
        if not (self.events or self.limits or self.series):
            raise SpecError("--data: nothing to fit; give a time series, events or limits", field="--data")
        if not any((self.events, self.series)):
            raise SpecError(
                "--data: limits alone do not determine a parameter; give a time series or event times",
                field="--data",
            )
        names = {s.signal for s in self.series}
        for sensor in self.sensors:
            if sensor.signal not in names:
                raise SpecError(
                    f"--sensor {sensor.signal}: no time series of that signal is fitted; expected one of "
                    f"{', '.join(sorted(names)) or '(none: give a CSV)'}",
                    field="--sensor",
                )


@dataclass(frozen=True)
class Structural:
    """A fitted quantity of the measurement, not of the brake: the step time on the data's clock
    (``kind`` "step_at"), a sensor's delay or lag; SI seconds."""

    name: str
    kind: str
    signal: str
    initial: float
    lower: float
    upper: float
    unit: str = "s"


@dataclass(frozen=True)
class ParameterResult:
    """One fitted parameter (SI): value, interval, start, bounds, and whether the data determine
    it (``reason`` says why not). ``interval`` says what the interval is; ``ci_at_bound`` that it
    was clipped at a bound; ``kind`` "spec" for a spec field, else the measurement's quantity;
    ``ci_method`` "profile" where a side of the interval is the value's own profile's (skewed),
    else "linearisation"."""

    name: str
    value: float
    ci95: tuple[float, float]
    initial: float
    lower: float
    upper: float
    unit: str
    identifiable: bool
    reason: str = ""
    interval: str = CONFIDENCE
    ci_at_bound: bool = False
    kind: str = "spec"
    ci_method: str = "linearisation"

    def to_dict(self) -> dict[str, Any]:
        return {
            "value": self.value,
            "ci95": list(self.ci95),
            "initial": self.initial,
            "bounds": [self.lower, self.upper],
            "unit": self.unit,
            "identifiable": self.identifiable,
            "reason": self.reason,
            "interval": self.interval,
            "ci_at_bound": self.ci_at_bound,
            "kind": self.kind,
            "ci_method": self.ci_method,
            "ci95_below": self.value - self.ci95[0],
            "ci95_above": self.ci95[1] - self.value,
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
    residual_test: dict[str, dict[str, Any]] = field(default_factory=dict)
    combinations: list[dict[str, Any]] = field(default_factory=list)
    interval: str = CONFIDENCE
    residual_dof: int = 0
    allow_undetermined: bool = False
    simulated: dict[str, np.ndarray] = field(default_factory=dict)
    lag_test: dict[str, Any] | None = None

    @property
    def targets_met(self) -> bool:
        return all(t["met"] for t in self.targets)

    @property
    def at_bound(self) -> list[str]:
        return [p.name for p in self.parameters if p.reason.startswith("it sits at its bound")]

    @property
    def explained(self) -> bool:
        """Every signal's residuals are noise, and no sensor lag the fit left out explains the
        data better (:func:`_lag_test`); True without time series: nothing to test."""
        lagged = self.lag_test is not None and not self.lag_test["passed"]
        return all(t["passed"] for t in self.residual_test.values()) and not lagged

    @property
    def undetermined(self) -> list[str]:
        return [p.name for p in self.parameters if not p.identifiable and p.name not in self.at_bound]

    @property
    def passed(self) -> bool:
        """Converged, every event and limit met, the residuals noise, no value at a bound, every
        value determined (unless allowed), and a coarse record's anti-alias lags declared."""
        return (
            self.converged
            and self.targets_met
            and not self.at_bound
            and self.explained
            and (self.allow_undetermined or not self.undetermined)
            and not self.data.coarse_lags
        )

    @property
    def step_time(self) -> float:
        """The step's time on the data's clock, [s]: fitted, or as given."""
        for p in self.parameters:
            if p.kind == "step_at":
                return p.value
        return self.data.step_at

    def to_dict(self) -> dict[str, Any]:
        return {
            "parameters": {p.name: p.to_dict() for p in self.parameters if p.kind == "spec"},
            "measurement": {p.name: p.to_dict() for p in self.parameters if p.kind != "spec"},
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
            "step_at": {"value": self.step_time, "fitted": self.data.auto_step and bool(self.data.series)},
            "data": [{"file": f, "sha256": h} for f, h in self.data.files],
            "signals": [s.signal for s in self.data.series],
            "notices": list(self.notices),
            "explained": self.explained,
            "residual_test": self.residual_test,
            "lag_test": self.lag_test,
            "anti_alias_undeclared": list(self.data.coarse_lags),
            "undetermined": self.undetermined,
            "combinations": self.combinations,
            "interval": self.interval,
            "residual_dof": self.residual_dof,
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

    def mapping(self, theta: np.ndarray) -> np.ndarray:
        """The derivative of the model's parameter vector (each entry relative to its size) by the
        log-parameters at ``theta``, central differences of :data:`DIFF_STEP`; no integration."""
        from sehb_cli.model.brake import BrakeModel
        from sehb_cli.model.parameters import stack_members
        from sehb_cli.simulate import step_parameters

        n = len(theta)
        step = np.diag(np.full(n, DIFF_STEP))
        thetas = np.concatenate([theta + step, theta - step])
        specs = [self.spec_at(th) for th in thetas]
        members = stack_members([step_parameters(s, self.options) for s in specs])
        rows = np.atleast_2d(BrakeModel(members).vector)
        rows = np.asarray(rows, dtype=float)
        rows = rows[:, np.all(np.isfinite(rows), axis=0)]  # an entry that is inf (no limit) does not move
        size = np.maximum(np.abs(rows).max(axis=0), 1e-300)
        return ((rows[:n] - rows[n:]) / size / (2 * DIFF_STEP)).T

    def run(self, thetas: np.ndarray) -> list[Outcome]:
        """One compiled batch over the rows of ``thetas`` (log-parameters). A row whose values the
        spec refuses (a value the data leave free, moved where the spec's own checks fail: a disc
        too thick for its ring) is a failed run, as an integration that fails is: the fit's
        residuals are large there and it turns back."""
        thetas = np.atleast_2d(thetas)
        specs: list[Spec | None] = []
        refused: dict[int, str] = {}
        for i, th in enumerate(thetas):
            try:
                specs.append(self.spec_at(th))
            except SpecError as exc:
                specs.append(None)
                refused[i] = str(exc)
        valid = [i for i in range(len(thetas)) if i not in refused]
        found = iter(self._run(thetas[valid], [specs[i] for i in valid]) if valid else [])
        return [
            Outcome({}, self.grid, {}, ok=False, message=refused[i]) if i in refused else next(found)
            for i in range(len(thetas))
        ]

    def _run(self, thetas: np.ndarray, specs: list[Any]) -> list[Outcome]:
        from sehb_cli.model import brake, core
        from sehb_cli.model.brake import SCALES, BrakeModel
        from sehb_cli.model.parameters import stack_members
        from sehb_cli.ode import compiled
        from sehb_cli.simulate import refuse_switching, response_metrics, step_parameters

        params = stack_members([step_parameters(s, self.options) for s in specs])
        refuse_switching(params, "sehb fit (its batched Jacobians)")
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


def first_order_lag(t: np.ndarray, u: np.ndarray, tau: float) -> np.ndarray:
    """``u`` through a first-order lag tau y' + y = u, starting at rest (y = u[0]), on the uniform
    grid ``t``: the exact discretisation for an input linear between samples (the triangle-hold
    equivalent, Franklin, Powell and Workman, *Digital Control of Dynamic Systems*, 3rd ed. 1998,
    ch. 6): y[k+1] = a y[k] + (1 - a) u[k] + (u[k+1] - u[k]) (1 - tau (1 - a) / h), a = exp(-h / tau)."""
    if tau <= 0 or len(u) < 2:
        return u
    from scipy.signal import lfilter, lfilter_zi

    h = float(t[1] - t[0])
    a = math.exp(-h / tau)
    c = tau * (1.0 - a) / h
    b = [1.0 - c, c - a]
    out, _ = lfilter(b, [1.0, -a], u, zi=lfilter_zi(b, [1.0, -a]) * u[0])
    return out


def noise_level(s: Series, before: float | None) -> tuple[float, str]:
    """One standard deviation of the noise of ``s`` (SI) and where it comes from: as the user
    gives it; the samples before ``before`` (the step), when there are :data:`PRE_STEP_SAMPLES`;
    else a high-pass of the record, the median absolute deviation of the second differences over
    sqrt(6) (white noise of variance v gives second differences of variance 6 v), scaled by 1.4826
    to a standard deviation (Hampel 1974, the MAD of a normal sample). Never below
    :data:`NOISE_RESOLUTION` of the signal's range."""
    floor = NOISE_RESOLUTION * s.scale
    if s.noise is not None:
        return max(s.noise, floor), "given (--noise)"
    pre = s.values[s.t < before - 2e-3] if before is not None else s.values[:0]
    if len(pre) >= PRE_STEP_SAMPLES:
        return max(float(np.std(pre, ddof=1)), floor), f"before the step ({len(pre)} samples)"
    d2 = np.diff(s.values, 2)
    sigma = 1.4826 * float(np.median(np.abs(d2 - np.median(d2)))) / math.sqrt(6.0) if len(d2) else 0.0
    return max(sigma, floor), "high-pass of the record"


def onset(t: np.ndarray, x: np.ndarray, noise: float, span: float) -> float | None:
    """Where ``x`` first leaves its starting level (the median of its samples over the first
    :data:`ONSET_START`, 1 to 20 of them) by more than
    :data:`ONSET_LEVEL`, for three samples running; None when it never does."""
    k = int(np.clip(np.searchsorted(t, t[0] + ONSET_START), 1, 20))
    level = max(ONSET_LEVEL[0] * noise, ONSET_LEVEL[1] * span)
    out = np.abs(x - np.median(x[:k])) > level
    run = out[:-2] & out[1:-1] & out[2:]
    return float(t[int(np.argmax(run))]) if np.any(run) else None


class Problem:
    """The residuals of the data against one evaluation, with the measurement's fitted quantities
    (``structurals``: the step time, sensor delays and lags) applied to the simulated signals."""

    def __init__(self, data: FitData, structurals: Sequence[Structural], noise: dict[str, float]):
        self.data = data
        self.structurals = list(structurals)
        self.noise = noise

    def measurement(self, x: np.ndarray) -> tuple[float, dict[str, float], dict[str, float]]:
        """(step time on the data's clock, delay per signal, lag per signal), SI, from the
        structural part ``x`` of the parameter vector (in ms)."""
        t0 = 0.0
        delay = {s.signal: s.known_delay for s in self.data.sensors if s.known_delay is not None}
        lag = {s.signal: s.known_lag for s in self.data.sensors if s.known_lag is not None}
        for s, value in zip(self.structurals, x, strict=True):
            v = float(value) * TIME_UNIT
            if s.kind == "step_at":
                t0 = v
            elif s.kind == "delay":
                delay[s.signal] = v
            else:  # one lag may stand for several signals' (the sensor-lag test's, "a, b")
                lag.update(dict.fromkeys(s.signal.split(", "), v))
        return t0, delay, lag

    def simulated(self, outcome: Outcome, s: Series, x: np.ndarray) -> np.ndarray:
        """The simulated signal at the data's times: lagged, delayed, on the data's clock (before
        the step the brake is at rest, the model's first sample)."""
        t0, delay, lag = self.measurement(x)
        y = outcome.signals[s.signal]
        y = first_order_lag(outcome.t, y, lag.get(s.signal, 0.0))
        return np.interp(s.t - t0 - delay.get(s.signal, 0.0), outcome.t, y)

    def residuals(self, outcome: Outcome, x: np.ndarray, window: float = 0.0) -> np.ndarray:
        """Weighted residuals: events over their tolerance, limit violations over theirs, series
        over their noise, sample by sample. A failed run or a missing event counts as the event
        at the end of the run."""
        data = self.data
        r: list[np.ndarray] = []
        for e in data.events:
            when = outcome.metrics.get(e.metric) if outcome.ok else None
            r.append(np.array([((data.t_end if when is None else when) - e.value) / e.tolerance]))
        for lim in data.limits:
            value = outcome.metrics.get(lim.metric) if outcome.ok else None
            r.append(np.array([min(lim.violation(value), 1e3)]))
        for s in data.series:
            n = len(s.t)
            if not outcome.ok:
                r.append(np.full(n, 1e3))
                continue
            simulated = box_average(s.t, self.simulated(outcome, s, x), window)
            measured = box_average(s.t, s.values, window)
            r.append((simulated - measured) / self.noise[s.signal])
        out = np.concatenate(r) if r else np.zeros(0)
        if not np.all(np.isfinite(out)):
            raise SpecError("--data: a residual is not finite; expected measured values of a brake")
        return out


def ratio_limit(samples: int) -> float:
    """The largest RMS over the noise of residuals that are noise, [-]: :data:`RATIO_LIMIT`, and
    where the noise was estimated from ``samples`` samples before the step (0: from the whole
    record or given), widened for that estimate's own error: a standard deviation from n normal
    samples has a relative standard error of 1 / sqrt(2 (n - 1)) (e.g. Ahn and Fessler, *Standard
    errors of mean, variance, and standard deviation estimators*, 2003), and the limit allows the
    estimate two of them low (20 samples: 2.2; 100: 1.75; 1000: 1.57)."""
    if samples < 2:
        return RATIO_LIMIT
    return RATIO_LIMIT / max(0.5, 1.0 - 2.0 / math.sqrt(2.0 * (samples - 1)))


def residual_test(
    t: np.ndarray, e: np.ndarray, noise: float, resolution: float, limit: float = RATIO_LIMIT
) -> dict[str, Any]:
    """Whether the residuals ``e`` (SI) of one signal at times ``t`` (from the step) are noise:
    the RMS over the noise at most ``limit`` (:func:`ratio_limit`); and white: the lag-1 autocorrelation
    r1 sqrt(n) (Box and Jenkins, *Time Series Analysis*, 1976, Sec. 8.2: r1 of white noise has
    standard error 1 / sqrt(n)) and the mean over each of :data:`WINDOWS` windows over its
    standard error, each at most :data:`Z_LIMIT`. Residuals below twice the resolution are noise
    whatever their shape. The worst window is where the misfit sits."""
    n = len(e)
    rms = float(np.sqrt(np.mean(e**2)))
    ratio = rms / noise
    total = float(e @ e)
    r1 = float(e[:-1] @ e[1:]) / total if total > 0 and n > 2 else 0.0
    windows = np.array_split(np.arange(n), int(np.clip(n // 25, 1, WINDOWS)))
    z = np.array([e[w].sum() / (rms * math.sqrt(len(w))) if rms > 0 else 0.0 for w in windows])
    worst = int(np.argmax(np.abs(z)))
    w = windows[worst]
    structured = max(r1 * math.sqrt(n), float(np.abs(z[worst]))) > Z_LIMIT and rms > 2.0 * resolution
    return {
        "noise": noise,
        "rms": rms,
        "rms_ratio": ratio,
        "lag1": r1,
        "lag1_z": r1 * math.sqrt(n),
        "worst_window": [float(t[w[0]]), float(t[w[-1]])],
        "worst_mean": float(e[w].mean()),
        "worst_z": float(z[worst]),
        "passed": bool(ratio <= limit and not structured),
    }


# --- the fit --------------------------------------------------------------------------------------


def _names(parameters: Sequence[Parameter]) -> list[str]:
    """The names of the parameters to fit: at least one, none twice."""
    if not parameters:
        raise SpecError("--param: no parameter to fit; name at least one spec field", field="--param")
    names = [p.name for p in parameters]
    if len(set(names)) != len(names):
        raise SpecError(f"--param: a parameter is named twice ({', '.join(names)})", field="--param")
    return names


def _first_step_time(
    spec: Spec, parameters: Sequence[Parameter], data: FitData, rtol: float
) -> tuple[float, list[float]]:
    """The step time on the data's clock, estimated: the data's onset less the model's (at the
    start values, sampled as the data are) on the same signals, the median over signals or one
    signal's, whichever leaves the least smoothed residual; and every candidate (each signal's,
    the median, the record's first sample: a logger triggered by the step), for the screen to
    judge at its own points. Refused when no signal shows a step."""
    from sehb_cli.limits import T_END_MAX

    onsets = {}
    for s in data.series:
        noise = noise_level(s, None)[0]
        when = onset(s.t, s.values, noise, s.scale)
        if when is not None:
            onsets[s.signal] = (when, noise, s.scale)
    if not onsets:
        raise SpecError(
            "--step-at auto: no signal leaves its starting level (by "
            f"{ONSET_LEVEL[0]:g} times its noise and {ONSET_LEVEL[1]:.0%} of its range): the record shows "
            "no step; expected a record of a step, or --step-at TIME",
            field="--step-at",
        )
    first = min(w for w, _, _ in onsets.values())
    span = max(float(s.t[-1]) for s in data.series) - first
    probe = dataclasses.replace(data, t_end=float(np.clip(span, 0.05, T_END_MAX)))
    evaluator = Evaluator(spec, parameters, probe, rtol)
    outcome = evaluator.run(np.log([p.initial for p in parameters]))[0]
    if not outcome.ok:
        raise IntegrationError("fit: the model could not be integrated at the start values")
    shifts = []
    for signal, (when, noise, scale) in onsets.items():
        # the model's onset on the data's own sampling: "three samples running" spans as long
        dt = float(np.median(np.diff(next(s.t for s in data.series if s.signal == signal))))
        t = np.arange(0.0, outcome.t[-1], max(dt, float(outcome.t[1] - outcome.t[0])))
        model = onset(t, np.interp(t, outcome.t, outcome.signals[signal]), noise, scale)
        if model is not None:
            shifts.append(when - model)
    start = min(float(s.t[0]) for s in data.series)
    if not shifts:
        return first, sorted({first, start})
    # each signal's shift, and their median: the one whose smoothed residual is least (a signal
    # whose onset the fitted values move, or whose first samples hide a small first transient,
    # would shift the step by tens of milliseconds)
    candidates = sorted({float(np.median(shifts)), *shifts})
    step_at = [Structural("step_at", "step_at", "", 0.0, -math.inf, math.inf)]
    problem = Problem(data, step_at, {s.signal: noise_level(s, None)[0] for s in data.series})
    costs = [
        float(np.sum(problem.residuals(outcome, np.array([c / TIME_UNIT]), SMOOTHING_WINDOWS[0]) ** 2))
        for c in candidates
    ]
    return candidates[int(np.argmin(costs))], sorted({*candidates, start})


def _structurals(data: FitData, t0: float | None, candidates: Sequence[float] = ()) -> list[Structural]:
    """The measurement's quantities to fit: the step time (within :data:`STEP_SEARCH` of its
    candidates), each sensor's delay and lag."""
    out = []
    if t0 is not None:
        lo, hi = min([t0, *candidates]) - STEP_SEARCH, max([t0, *candidates]) + STEP_SEARCH
        out.append(Structural("step_at", "step_at", "", t0, lo, hi))
    for sensor in data.sensors:
        lo, hi = SENSOR_BOUNDS
        if sensor.delay:
            out.append(Structural(f"sensor.{sensor.signal}.delay", "delay", sensor.signal, 1e-3, lo, hi))
        if sensor.lag:
            out.append(Structural(f"sensor.{sensor.signal}.lag", "lag", sensor.signal, 1e-3, lo, hi))
    return out


class Objective:
    """The cost of the fit and its derivatives at parameter vectors (log spec values, then the
    measurement's times in ms): the evaluations of recent spec parts kept (a move of a time alone
    re-uses its integration), a batch for the ones not yet run; ``window`` the average of the
    current stage of the continuation."""

    def __init__(self, evaluator: Evaluator, problem: Problem, lo: np.ndarray, hi: np.ndarray):
        self.evaluator, self.problem, self.lo, self.hi = evaluator, problem, lo, hi
        self.n_p, self.n = len(evaluator.names), len(lo)
        self.keep = 2 * self.n + 8
        self.window = 0.0
        self.outcomes: OrderedDict[bytes, Outcome] = OrderedDict()
        self.cache: OrderedDict[tuple[bytes, float], np.ndarray] = OrderedDict()

    def outcome_of(self, thetas: np.ndarray) -> list[Outcome]:
        """The evaluations of the rows of ``thetas``, the spec parts not yet run in one batch."""
        keys = [th[: self.n_p].tobytes() for th in thetas]
        missing = list(dict.fromkeys(k for k in keys if k not in self.outcomes))
        if missing:
            rows = np.array([np.frombuffer(k) for k in missing])
            for k, o in zip(missing, self.evaluator.run(rows), strict=True):
                self.outcomes[k] = o
        found = [self.outcomes[k] for k in keys]
        for k in keys:
            self.outcomes.move_to_end(k)
        while len(self.outcomes) > self.keep:
            self.outcomes.popitem(last=False)
        return found

    def fun(self, theta: np.ndarray) -> np.ndarray:
        key = (theta.tobytes(), self.window)
        if key not in self.cache:
            outcome = self.outcome_of(theta[None, :])[0]
            self.cache[key] = self.problem.residuals(outcome, theta[self.n_p :], self.window)
            while len(self.cache) > self.keep:
                self.cache.popitem(last=False)
        return self.cache[key]

    def jac(self, theta: np.ndarray) -> np.ndarray:
        """Central differences (one-sided at a bound), all columns as one batch (forward
        differences on the smoothed stages, half the integrations, sent the 1 kHz bench case of
        seed 0 into another minimum: the smoothed stage's end picks the basin)."""
        n, n_p = self.n, self.n_p
        h = np.concatenate([np.full(n_p, DIFF_STEP), np.full(n - n_p, TIME_STEP)])
        up, down = np.minimum(theta + h, self.hi), np.maximum(theta - h, self.lo)
        points = np.concatenate([theta + np.diag(up - theta), theta + np.diag(down - theta)])
        cols = self.residuals_at(points, self.window)
        return np.stack([(cols[i] - cols[n + i]) / (up[i] - down[i]) for i in range(n)], axis=1)

    def residuals_at(self, points: np.ndarray, window: float) -> list[np.ndarray]:
        found = self.outcome_of(points)
        return [self.problem.residuals(o, p[self.n_p :], window) for o, p in zip(found, points, strict=True)]

    def costs(self, points: np.ndarray, window: float = 0.0) -> np.ndarray:
        return np.array([0.5 * float(r @ r) for r in self.residuals_at(points, window)])

    def local(self, x0: np.ndarray) -> Any:
        """The local fit from ``x0`` at the current stage, to 1e-10 on every stage (a smoothed
        stage ended at 1e-3 saved a fifth of the runs and sent the 1 kHz bench case of seed 0
        into another minimum)."""
        from scipy.optimize import least_squares

        tol = 1e-10
        return least_squares(
            self.fun,
            x0,
            jac=self.jac,
            bounds=(self.lo, self.hi),
            method="trf",
            x_scale=1.0,
            max_nfev=MAX_EVALUATIONS,
            xtol=tol,
            ftol=tol,
            gtol=1e-8,
            verbose=VERBOSE,
        )


def _search(
    objective: Objective,
    first_points: list[np.ndarray],
    names: list[str],
    stages: list[float],
    progress: Callable[[str], None] | None,
) -> tuple[Any, list[dict[str, Any]], list[tuple[np.ndarray, np.ndarray]]]:
    """The local fit from each start, through the continuation's stages: the best solution, the
    starts' records, and each end point with its raw residuals."""
    runs: list[dict[str, Any]] = []
    solutions = []
    best = None
    n_p = objective.n_p
    for index, x0 in enumerate(first_points):
        if progress:
            progress(f"start {index + 1} of {len(first_points)}")
        try:
            sol = None
            for width in stages:  # smoothed first where there are series, then raw
                objective.window = width
                sol = objective.local(x0 if sol is None else sol.x)
        except IntegrationError:
            continue
        assert sol is not None
        cost = float(sol.cost)
        runs.append(_run_record(x0, sol, names, n_p, "start"))
        objective.window = 0.0
        solutions.append((sol.x, objective.fun(sol.x)))
        if best is None or cost < best.cost:
            best = sol
        if progress:
            progress(f"start {index + 1}: cost {cost:.4g} after {sol.nfev} evaluations")
    if best is None:
        raise IntegrationError("fit: the model could not be integrated at any start")
    objective.window = 0.0
    return best, runs, solutions


def _run_record(x0: np.ndarray, sol: Any, names: list[str], n_p: int, origin: str) -> dict[str, Any]:
    """One local fit as the report lists it (SI values), and whence it started."""
    return {
        "start": dict(zip(names, _values(x0, n_p), strict=True)),
        "value": dict(zip(names, _values(sol.x, n_p), strict=True)),
        "cost": float(sol.cost),
        "converged": bool(sol.success and sol.status > 0),
        "evaluations": int(sol.nfev),
        "from": origin,
    }


def _prepared(
    spec: Spec, parameters: Sequence[Parameter], data: FitData, rtol: float
) -> tuple[FitData, list[Structural], dict[str, tuple[float, str]], list[float]]:
    """The data with the simulated time the step time needs, the measurement's quantities to fit,
    each signal's noise (value, source) and the step time's candidates (none when it is given)."""
    from sehb_cli.limits import T_END_MAX

    data = _with_coarse_lags(data)
    t0, candidates = (
        _first_step_time(spec, parameters, data, rtol) if data.auto_step and data.series else (None, [])
    )
    if t0 is not None:
        last = max(float(s.t[-1]) for s in data.series)
        earliest = min(candidates)
        t_end = min(T_END_MAX, max(data.t_end - earliest, last - earliest + STEP_SEARCH))
        data = dataclasses.replace(data, t_end=float(t_end))
    before = t0 if t0 is not None else 0.0
    structurals = _structurals(data, t0, candidates)
    return data, structurals, {s.signal: noise_level(s, before) for s in data.series}, candidates


def sample_interval(data: FitData) -> float:
    """The finest of the series' median sample intervals, [s] (inf without series)."""
    return min((float(np.median(np.diff(s.t))) for s in data.series if len(s.t) > 1), default=math.inf)


def _with_coarse_lags(data: FitData) -> FitData:
    """On a record logged at :data:`COARSE_LOGGING` or coarser, a lag for each signal whose sensor
    has none declared or fitted, and the fit not passed until one is declared: a logger's
    anti-alias filter lags by a fair part of a sample there, a 2 ms one left out moved the values
    by 10 to 20 % at 200 Hz with residuals like noise, and neither the sensor-lag test from the
    optimum nor a fitted lag tells it reliably from point samples: the cost has narrow valleys
    side by side, and which one the search ends in decides (docs/fit.md). ``lag = 0 ms``
    declares point samples."""
    if sample_interval(data) < COARSE_LOGGING * (1.0 - 1e-6):  # 500 Hz read from a text clock
        return data
    lagged = {s.signal for s in data.sensors if s.lag or s.known_lag is not None}
    coarse = tuple(s.signal for s in data.series if s.signal not in lagged)
    if not coarse:
        return data
    sensors = (*data.sensors, *(Sensor(signal, lag=True) for signal in coarse))
    return dataclasses.replace(data, sensors=sensors, coarse_lags=coarse)


def _coarse_notice(data: FitData) -> list[str]:
    if not data.coarse_lags:
        return []
    return [
        f"logged every {sample_interval(data) * 1e3:.3g} ms: a logger's anti-alias filter lags by a fair "
        f"part of a sample there, and none was declared for {', '.join(data.coarse_lags)}; each one's lag "
        "is fitted to show what it could be, and the fit is not passed until it is declared"
    ]


def _first_points(
    objective: Objective,
    parameters: Sequence[Parameter],
    starts: int,
    seed: int,
    x_start: np.ndarray,
    candidates: Sequence[float],
    window: float,
    progress: Callable[[str], None] | None,
) -> list[np.ndarray]:
    """The starts (:func:`_starts`), judged by the smoothed cost (``window``) at each point with
    the step time's best candidate there (one integration per point: a step time only shifts
    the simulated signals), each with the measurement's quantities it starts from."""
    n_p = objective.n_p
    steps = [c / TIME_UNIT for c in candidates]
    chosen: dict[bytes, np.ndarray] = {}

    def screen(thetas: np.ndarray) -> np.ndarray:
        full = np.hstack([thetas, np.repeat(x_start[None, :], len(thetas), axis=0)])
        best = objective.costs(full, window)
        for value in steps:
            other = full.copy()
            other[:, n_p] = value
            cost = objective.costs(other, window)
            for k in np.flatnonzero(cost < best):
                best[k] = cost[k]
                chosen[thetas[k].tobytes()] = other[k, n_p:].copy()
        return best

    if progress and starts > 1:
        size = max(SCREEN_PER_PARAMETER * n_p, 2 * starts)
        progress(f"screening {size} points for {starts - 1} more starts")
    picked = _starts(parameters, starts, seed, screen)
    screen(picked[0][None, :])  # the given values' step time judged the same way
    return [np.concatenate([x, chosen.get(x.tobytes(), x_start)]) for x in picked]


def _fitted_from(
    objective: Objective,
    point: np.ndarray,
    runs: list[dict[str, Any]],
    solutions: list[tuple[np.ndarray, np.ndarray]],
    names: list[str],
) -> Any:
    """The local fit from a point the profile found, recorded with the starts ("profile")."""
    sol = objective.local(point)
    runs.append(_run_record(point, sol, names, objective.n_p, "profile"))
    solutions.append((sol.x, objective.fun(sol.x)))
    return sol


@dataclass(frozen=True)
class Plan:
    """How the fit searches: the parameters and the starts within their bounds (``starts`` of
    them, the screen seeded by ``seed``), the step time's candidates, and the continuation's
    stages (the moving averages' widths, raw last)."""

    parameters: Sequence[Parameter]
    starts: int
    seed: int
    candidates: Sequence[float]
    stages: list[float]

    def search(
        self,
        objective: Objective,
        x_start: np.ndarray,
        names: list[str],
        progress: Callable[[str], None] | None = None,
    ) -> tuple[Any, list[dict[str, Any]], list[tuple[np.ndarray, np.ndarray]]]:
        """The starts (:func:`_first_points`) and the local fit from each (:func:`_search`)."""
        points = _first_points(
            objective,
            self.parameters,
            self.starts,
            self.seed,
            x_start,
            self.candidates,
            self.stages[0],
            progress,
        )
        return _search(objective, points, names, self.stages, progress)


def fit(
    spec: Spec,
    parameters: Sequence[Parameter],
    data: FitData,
    *,
    starts: int = 3,
    seed: int = 0,
    rtol: float = 1e-5,
    allow_undetermined: bool = False,
    progress: Callable[[str], None] | None = None,
) -> FitResult:
    """Fit ``parameters`` of ``spec`` (and the step time, sensor delays and lags that ``data``
    asks for) to ``data`` (see the module's docstring); the best of ``starts`` starts (the given
    values, then the best points of a seeded screen within the bounds)."""
    from sehb_cli.resolved import Design

    names = _names(parameters)
    begin = time.perf_counter()
    spec = Design.of(spec).spec
    data, structurals, levels, candidates = _prepared(spec, parameters, data, rtol)
    problem = Problem(data, structurals, {k: v[0] for k, v in levels.items()})
    evaluator = Evaluator(spec, parameters, data, rtol)
    n_p, n = len(parameters), len(parameters) + len(structurals)
    lo = np.concatenate([np.log([p.lower for p in parameters]), [s.lower / TIME_UNIT for s in structurals]])
    hi = np.concatenate([np.log([p.upper for p in parameters]), [s.upper / TIME_UNIT for s in structurals]])
    x_start = np.array([s.initial / TIME_UNIT for s in structurals])
    objective = Objective(evaluator, problem, lo, hi)
    plan = Plan(parameters, starts, seed, candidates, [*SMOOTHING_WINDOWS, 0.0] if data.series else [0.0])
    all_names = names + [s.name for s in structurals]
    best, runs, solutions = plan.search(objective, x_start, all_names, progress)
    n_series = sum(len(s.t) for s in data.series)
    dof = len(data.events) + n_series - n  # a limit met is no residual
    lowest: list[tuple[float, np.ndarray]] = []

    def profile(points: np.ndarray) -> list[np.ndarray]:
        """The residuals at profile points; the lowest cost among them is kept."""
        found = objective.residuals_at(points, 0.0)
        k = int(np.argmin([r @ r for r in found]))
        lowest.append((0.5 * float(found[k] @ found[k]), points[k].copy()))
        return found

    for polish in range(PROFILE_RESTARTS + 1):
        theta, cost = best.x, float(best.cost)
        res = objective.fun(theta)
        base = structural_null(evaluator.mapping(theta[:n_p]))
        null = np.hstack([base, np.zeros((len(base), n - n_p))])
        interval = CONFIDENCE if n_series and len(res) > n else SENSITIVITY
        s2 = float(res @ res) / (len(res) - n) if interval == CONFIDENCE else 1.0
        lowest.clear()
        jacobian = objective.jac(theta)
        results, corr, notices, combos, sigma = _identified(
            parameters, structurals, theta, jacobian, null, s2, dof, interval, (lo, hi), cost,
            profile,
        )  # fmt: skip
        quantile = _quantile(interval, dof)
        profiled = [i for i in range(n) if results[i].identifiable and sigma[i] > 0]
        spread = np.max([np.abs(x - theta) for x, _ in solutions], axis=0)
        reach = np.clip(VALUE_PROFILE_SPREAD * spread, VALUE_PROFILE_REACH, VALUE_PROFILE_FARTHEST)
        profiles = _value_profiles(objective, theta, cost, jacobian, sigma, quantile, s2, profiled, reach)
        for pr in profiles:
            for sign, rises in pr.rises.items():
                lowest.extend((cost + r, p) for r, p in zip(rises, pr.points[sign], strict=True))
        below = min(lowest, key=lambda item: item[0]) if lowest else None
        if polish < PROFILE_RESTARTS and below is not None and below[0] <= cost - 0.5 * s2:
            # the profile found a lower cost than the starts did: the local fit goes on from there
            if progress:
                progress(f"the profile found a lower cost ({below[0]:.4g}); fitting on from there")
            sol = _fitted_from(objective, below[1], runs, solutions, all_names)
            if sol.cost < best.cost:
                best = sol
            continue
        # another valley along a value: the lowest dips of its profile beyond its edge are fitted
        # from (the profile's point is one Gauss-Newton step from the valley's floor): a lower
        # minimum there is fitted on, one of a cost equal within the noise is listed (_minima)
        level = 0.5 * quantile**2 * s2
        found = [(rise, point) for pr in profiles for rise, point, _ in pr.dips(level)]
        dips = [found[k] for k in np.argsort([rise for rise, _ in found], kind="stable")[:VALLEY_FITS]]
        lower = False
        for _, point in dips:
            if progress:
                progress("fitting from a second valley of the profile")
            sol = _fitted_from(objective, point, runs, solutions, all_names)
            if sol.cost < best.cost - 0.5 * s2:
                best, lower = sol, True
        if not lower or polish == PROFILE_RESTARTS:
            break
    results = _with_profiles(results, profiles, theta, sigma, quantile)
    results, more = _minima(results, runs, solutions, theta, cost, s2, lambda p: objective.costs(p, 0.0))
    outcome = objective.outcome_of(theta[None, :])[0]
    tests, simulated = _tested(problem, outcome, theta[n_p:], levels)
    lagged = _lag_test(objective, theta, cost, s2) if interval == CONFIDENCE else None
    return FitResult(
        parameters=results,
        correlation=corr,
        residual_rms={**{k: v["rms"] for k, v in tests.items()}, **_event_rms(outcome, data)},
        targets=_targets(outcome, data),
        converged=bool(best.success and best.status > 0),
        starts=runs,
        cost=cost,
        wall_time=time.perf_counter() - begin,
        evaluations=evaluator.count,
        fitted_spec=evaluator.spec_at(theta[:n_p]),
        outcome=outcome,
        data=data,
        notices=_coarse_notice(data) + notices + more,
        residual_test=tests,
        combinations=combos,
        interval=interval,
        residual_dof=max(dof, 0),
        allow_undetermined=allow_undetermined,
        simulated=simulated,
        lag_test=lagged,
    )


def _lag_test(main: Objective, theta: np.ndarray, cost: float, s2: float) -> dict[str, Any] | None:
    """Whether a first-order lag on the sensors the fit gives none (a logger's anti-alias filter
    that was not declared) explains the data better than the model the user fitted: the local fit
    from the optimum with one lag added, common to every such signal (one logger, one filter; a
    lag on one channel alone shows in its residuals, the residual test's), from no lag and from
    half the record's sample interval, and the likelihood ratio of the two nested models,
    (SSR - SSR_lag) / s^2 with s^2 the fit's own, against chi^2(1 - :data:`LAG_TEST_P`, 1)
    (S. S. Wilks, *Ann. Math. Statist.* 9, 1938, 60-62: twice the log-likelihood ratio of nested
    models is chi^2 with as many degrees of freedom as the larger has more parameters; for
    Gaussian noise that is the drop of SSR / sigma^2). A 2 ms lag left out at 1 kHz leaves
    residuals that look like noise and moves the values well beyond their intervals
    (docs/fit.md). None where every signal has its lag, declared or fitted (on a coarse record
    the fit gives each one, :func:`_with_coarse_lags`: there the lagged model's minimum lies in
    another valley, which a local test does not reach)."""
    from scipy import stats

    problem, evaluator = main.problem, main.evaluator
    data = problem.data
    lagged = {s.signal for s in data.sensors if s.lag or s.known_lag is not None}
    tested = [s.signal for s in data.series if s.signal not in lagged]
    if not tested or s2 <= 0:
        return None
    common = Structural("sensors.lag", "lag", ", ".join(tested), 0.0, *SENSOR_BOUNDS)
    objective = Objective(
        evaluator,
        Problem(data, [*problem.structurals, common], problem.noise),
        np.append(main.lo, SENSOR_BOUNDS[0] / TIME_UNIT),
        np.append(main.hi, SENSOR_BOUNDS[1] / TIME_UNIT),
    )
    half = float(np.clip(0.5 * sample_interval(data), 2 * LAG_TEST_LEAST, 1e-2)) / TIME_UNIT
    solutions = []
    for start in (0.0, half):
        try:
            solutions.append(objective.local(np.append(theta, start)))
        except (IntegrationError, SpecError):  # a value the data leave free wandered off the spec
            continue
    if not solutions:
        return None
    best = min(solutions, key=lambda sol: float(sol.cost))
    lag = float(best.x[-1]) * TIME_UNIT
    ratio = max(0.0, 2.0 * (cost - float(best.cost)) / s2)
    limit = float(stats.chi2.ppf(1.0 - LAG_TEST_P, 1))
    return {
        "signals": tested,
        "lag": lag,
        "likelihood_ratio": ratio,
        "dof": 1,
        "limit": limit,
        "p_value": float(stats.chi2.sf(ratio, 1)),
        "passed": bool(ratio <= limit or lag < LAG_TEST_LEAST),
    }


def _tested(
    problem: Problem, outcome: Outcome, x: np.ndarray, levels: dict[str, tuple[float, str]]
) -> tuple[dict[str, dict[str, Any]], dict[str, np.ndarray]]:
    """Each signal's residual test at the fit (see :func:`residual_test`) and its fitted signal."""
    tests, simulated = {}, {}
    t_step, _, _ = problem.measurement(x)
    for s in problem.data.series:
        sim = problem.simulated(outcome, s, x)
        simulated[s.signal] = sim
        floor = NOISE_RESOLUTION * s.scale
        source = levels[s.signal][1]
        n_pre = int(np.sum(s.t < t_step - 2e-3)) if source.startswith("before the step") else 0
        limit = ratio_limit(n_pre)
        entry = residual_test(s.t - t_step, sim - s.values, problem.noise[s.signal], floor, limit)
        entry["noise_source"] = source
        entry["rms_ratio_limit"] = limit
        tests[s.signal] = entry
    return tests, simulated


def _values(theta: np.ndarray, n_p: int) -> list[float]:
    """SI values of a parameter vector: the spec's from their logs, the times from ms."""
    return [float(v) for v in np.exp(theta[:n_p])] + [float(v) * TIME_UNIT for v in theta[n_p:]]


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


# --- what the data determine ----------------------------------------------------------------------


def _profile_rises(
    points: np.ndarray,
    keys: list[tuple[int, float]],
    theta: np.ndarray,
    jacobian: np.ndarray,
    directions: np.ndarray,
    cost: float,
    bounds: tuple[np.ndarray, np.ndarray],
    profile_residuals: Callable[[np.ndarray], list[np.ndarray]],
) -> np.ndarray:
    """The rise of the cost at each profile point over the optimum, the other directions
    re-optimised by one Gauss-Newton step from there (with the optimum's Jacobian): the profile of
    the cost along a direction is its minimum over the others, and a valley that bends between
    two minima is followed, not cut across. Two batches."""
    lo, hi = bounds
    first = profile_residuals(points)
    corrected = []
    for p, (k, _), r in zip(points, keys, first, strict=True):
        others = np.delete(directions, k, axis=0)
        if len(others) == 0:
            corrected.append(p)
            continue
        step, *_ = np.linalg.lstsq(jacobian @ others.T, -r, rcond=None)
        corrected.append(np.clip(p + step @ others, lo, hi))
    second = profile_residuals(np.array(corrected))
    pairs = zip(first, second, strict=True)
    return np.array([0.5 * min(float(a @ a), float(b @ b)) - cost for a, b in pairs])


def _profiled(
    theta: np.ndarray,
    sv: np.ndarray,
    directions: np.ndarray,
    jacobian: np.ndarray,
    s2: float,
    quantile: float,
    cost: float,
    bounds: tuple[np.ndarray, np.ndarray],
    profile_residuals: Callable[[np.ndarray], list[np.ndarray]],
) -> np.ndarray:
    """The singular values that set the covariance along each direction (rows of ``directions``,
    in the parameter vector), from the cost itself: along each, both ways, the move at which the
    cost has risen by q^2 s^2 / 2, the edge of the likelihood-ratio interval (Bates and Watts
    1988, Sec. 6.1: the profile's region, not the linearisation's), found among moves of
    :data:`PROFILE_MULTIPLES` of the Jacobian's half-width q s / sv (at least
    :data:`PROFILE_MIN`, at most :data:`PROFILE_LIMIT`, inside the bounds; one batch) with
    sqrt(rise) interpolated between them (exact for a quadratic). The wider side sets sv = q s /
    width where that is below the Jacobian's; a side that does not reach the edge by its largest
    move is read by the secant's curvature there, and a side along which the cost does not rise
    leaves the direction not seen. The Jacobian's columns see the ringing at the
    block (its phase moves with every value, sample by sample), and a step response's cost has
    minima side by side along a valley (an event shifted by a period of the ringing); the profile
    sees both."""
    lo, hi = bounds
    out = sv.copy()
    level = 0.5 * quantile**2 * s2
    points, keys, moves = [], [], []
    for k in range(len(sv)):
        half = quantile * math.sqrt(s2) / sv[k] if sv[k] > 0 else PROFILE_LIMIT
        base = float(np.clip(half, PROFILE_MIN, PROFILE_LIMIT))
        for sign in (1.0, -1.0):
            for multiple in PROFILE_MULTIPLES:
                d = min(base * multiple, PROFILE_LIMIT)
                p = np.clip(theta + sign * d * directions[k], lo, hi)
                move = abs(float((p - theta) @ directions[k]))
                if move > 1e-6:
                    points.append(p)
                    keys.append((k, sign))
                    moves.append(move)
    if not points:
        return out
    rises = _profile_rises(
        np.array(points), keys, theta, jacobian, directions, cost, bounds, profile_residuals
    )
    for k in range(len(sv)):
        widths = []
        for sign in (1.0, -1.0):
            side = sorted(
                (mv, float(r)) for key, mv, r in zip(keys, moves, rises, strict=True) if key == (k, sign)
            )
            if not side or any(r < -0.5 * s2 for _, r in side):
                continue  # below the optimum by more than the noise: the fit stopped short there
            width, before = math.inf, (0.0, 0.0)
            for mv, r in side:
                if r >= level:
                    a, b = math.sqrt(max(before[1], 0.0)), math.sqrt(r)
                    width = before[0] + (mv - before[0]) * (math.sqrt(level) - a) / (b - a) if b > a else mv
                    break
                before = (mv, r)
            if math.isinf(width) and side[-1][1] > 0:
                # not at the edge by the largest move (a bound, or the limit): the secant's curvature
                width = math.sqrt(level) * side[-1][0] / math.sqrt(side[-1][1])
            widths.append(width)
        if widths:  # the wider side; a side along which the cost does not rise at all: not seen
            w = max(widths)
            out[k] = 0.0 if math.isinf(w) else min(sv[k], quantile * math.sqrt(s2) / w)
    return out


@dataclass
class ValueProfile:
    """The profile of the cost along one value, the others re-optimised (a Gauss-Newton step from
    the valley's extrapolation at each point): the moves from the optimum (log of a spec value)
    each way, the cost's rise over the optimum at each, the points, and the widths at which the
    rise reaches the likelihood-ratio level each way (inf: not reached and the cost does not
    rise; the edge read by the secant where the moves end short of it)."""

    index: int
    moves: dict[float, list[float]]
    rises: dict[float, list[float]]
    points: dict[float, list[np.ndarray]]
    residuals: dict[float, list[np.ndarray]]
    width: dict[float, float]

    def dips(self, level: float) -> list[tuple[float, np.ndarray, np.ndarray]]:
        """Local minima of the profile beyond where it has risen above ``level`` (another valley
        along the value): (rise, point, residuals)."""
        out = []
        for sign, rises in self.rises.items():
            above = False
            for k, r in enumerate(rises):
                above = above or r >= level
                if above and k > 0 and r < rises[k - 1] and (k + 1 == len(rises) or r <= rises[k + 1]):
                    out.append((r, self.points[sign][k], self.residuals[sign][k]))
        return out


def _value_profiles(
    objective: Objective,
    theta: np.ndarray,
    cost: float,
    jacobian: np.ndarray,
    sigma: np.ndarray,
    quantile: float,
    s2: float,
    indices: Sequence[int],
    reach: np.ndarray,
) -> list[ValueProfile]:
    """The profile likelihood of each value in ``indices`` (spec values in log, the step time,
    delays and lags in ms), both ways, out to :data:`VALUE_PROFILE_MULTIPLES` of its half-width
    and at least ``reach``:
    the cost minimised over the other values at each fixed value (Bates and Watts 1988, Sec. 6.1;
    Venzon and Moolgavkar, *Appl. Statist.* 37, 1988: the profile's edge, not the linearisation's,
    makes the interval, and on each side separately). The march is sequential outwards, every
    value's both sides as one batch per move: each point starts where the valley so far leads
    (the optimum's Jacobian gives its first direction), then one Gauss-Newton step of the other
    values with a forward-difference Jacobian there, kept where it lowers the cost."""
    lo, hi = objective.lo, objective.hi
    n = len(theta)
    level = 0.5 * quantile**2 * s2
    sides = []
    for i in indices:
        half = max(quantile * float(sigma[i]), PROFILE_MIN / 2) if sigma[i] > 0 else PROFILE_LIMIT
        moves = [half * m for m in VALUE_PROFILE_MULTIPLES]
        while moves[-1] < reach[i]:
            moves.append(moves[-1] * 1.5)
        others = [j for j in range(n) if j != i]
        slope, *_ = np.linalg.lstsq(jacobian[:, others], -jacobian[:, i], rcond=None)
        tangent = np.zeros(n)
        tangent[i], tangent[others] = 1.0, slope
        for sign in (1.0, -1.0):
            sides.append({"i": i, "sign": sign, "moves": moves, "others": others, "tangent": sign * tangent,
                          "last": theta.copy(), "last_move": 0.0, "out": ([], [], [], [])})  # fmt: skip
    steps = max((len(s["moves"]) for s in sides), default=0)
    h = np.concatenate([np.full(objective.n_p, DIFF_STEP), np.full(n - objective.n_p, TIME_STEP)])
    for k in range(steps):
        active = []
        for s in sides:
            if k >= len(s["moves"]) or s.get("done"):
                continue
            i, move = s["i"], s["moves"][k]
            target = theta[i] + s["sign"] * move
            if not lo[i] <= target <= hi[i]:
                target = float(np.clip(target, lo[i], hi[i]))
                s["done"] = True
                if abs(target - s["last"][i]) < 1e-9:
                    continue
            p = np.clip(s["last"] + (abs(target - theta[i]) - s["last_move"]) * s["tangent"], lo, hi)
            p[i] = target
            active.append((s, p))
        if not active:
            break
        base = objective.residuals_at(np.array([p for _, p in active]), 0.0)
        probes = []
        for s, p in active:
            for j in s["others"]:
                q = p.copy()
                q[j] = p[j] + h[j] if p[j] + h[j] <= hi[j] else p[j] - h[j]
                probes.append(q)
        found = objective.residuals_at(np.array(probes), 0.0) if probes else []
        stepped, at = [], 0
        for (s, p), r in zip(active, base, strict=True):
            cols = []
            for j in s["others"]:
                cols.append((found[at] - r) / (probes[at][j] - p[j]))
                at += 1
            q = p.copy()
            if cols:
                step, *_ = np.linalg.lstsq(np.stack(cols, axis=1), -r, rcond=None)
                q[s["others"]] = np.clip(p[s["others"]] + step, lo[s["others"]], hi[s["others"]])
            stepped.append(q)
        improved = objective.residuals_at(np.array(stepped), 0.0)
        for (s, p), r, q, rq in zip(active, base, stepped, improved, strict=True):
            point, res = (q, rq) if rq @ rq < r @ r else (p, r)
            move = abs(float(point[s["i"]] - theta[s["i"]]))
            if s["last_move"] > 0:
                s["tangent"] = (point - s["last"]) / max(move - s["last_move"], 1e-12)
            s["last"], s["last_move"] = point, move
            moves_k, rises_k, points_k, res_k = s["out"]
            moves_k.append(move)
            rises_k.append(0.5 * float(res @ res) - cost)
            points_k.append(point)
            res_k.append(res)
    profiles = []
    for i in indices:
        mine = [s for s in sides if s["i"] == i]
        width = {}
        for s in mine:
            width[s["sign"]] = _edge(s["out"][0], s["out"][1], level)
        profiles.append(
            ValueProfile(
                i,
                {s["sign"]: s["out"][0] for s in mine},
                {s["sign"]: s["out"][1] for s in mine},
                {s["sign"]: s["out"][2] for s in mine},
                {s["sign"]: s["out"][3] for s in mine},
                width,
            )
        )
    return profiles


def _with_profiles(
    results: list[ParameterResult],
    profiles: list[ValueProfile],
    theta: np.ndarray,
    sigma: np.ndarray,
    quantile: float,
) -> list[ParameterResult]:
    """Each profiled value's interval, side by side: the wider of the linearisation's (as the
    principal directions' profile widened it, ``quantile`` ``sigma`` in the log) and the value's
    own profile on each side, so that a skewed interval is reported as skewed (``ci_method``
    "profile" where a side is the profile's), cut at the bounds."""
    out = list(results)
    for pr in profiles:
        r = results[pr.index]
        if not r.identifiable:
            continue
        centre = theta[pr.index]
        half = quantile * float(sigma[pr.index])
        down = max(half, pr.width.get(-1.0, 0.0))
        up = max(half, pr.width.get(1.0, 0.0))
        if down <= half and up <= half:
            continue
        if r.kind == "spec":
            raw = (math.exp(centre - down), math.exp(centre + up))
        else:  # the step time, a delay or a lag: in milliseconds
            raw = ((centre - down) * TIME_UNIT, (centre + up) * TIME_UNIT)
        ci = (max(raw[0], r.lower), min(raw[1], r.upper))
        spans = raw[0] <= r.lower and raw[1] >= r.upper
        out[pr.index] = dataclasses.replace(
            r,
            ci95=ci,
            ci_at_bound=r.ci_at_bound or ci != raw,
            ci_method="profile",
            identifiable=not spans,
            reason="its profile stays within the interval's level from bound to bound" if spans else "",
        )
    return out


def _edge(moves: list[float], rises: list[float], level: float) -> float:
    """The move at which a profile's rise first reaches ``level``, sqrt(rise) interpolated (exact
    for a quadratic); past the last move, by the secant's curvature there; inf where it does not
    rise."""
    before = (0.0, 0.0)
    for mv, r in zip(moves, rises, strict=True):
        if r >= level:
            a, b = math.sqrt(max(before[1], 0.0)), math.sqrt(r)
            return before[0] + (mv - before[0]) * (math.sqrt(level) - a) / (b - a) if b > a else mv
        before = (mv, r)
    if moves and rises[-1] > 0:
        return math.sqrt(level) * moves[-1] / math.sqrt(rises[-1])
    return math.inf


def structural_null(mapping: np.ndarray) -> np.ndarray:
    """The directions of the log-parameters along which the model's own parameter vector does not
    change (rows; ``mapping`` its derivative, entries by parameters): values that enter the model
    only as a combination (Q_N / sqrt(dp_N) as the valve's conductance), or not at all (the disc's
    emissivity in a step). Exact, from the model's parameters, no integration."""
    if mapping.size == 0:
        return np.zeros((0, mapping.shape[1] if mapping.ndim == 2 else 0))
    _, sv, vt = np.linalg.svd(mapping, full_matrices=True)
    top = sv[0] if len(sv) and sv[0] > 0 else 1.0
    rank = int(np.sum(sv > STRUCTURAL_TOLERANCE * top))
    return vt[rank:]


def _simple(x: float) -> float:
    """``x`` as a simple fraction (halves, thirds, quarters) when within 5 % of one."""
    for q in (1, 2, 3, 4):
        r = round(x * q) / q
        if r != 0 and abs(r - x) <= 0.05 * abs(x):
            return r
    return float(f"{x:.2g}")


def _combination(
    k_dir: np.ndarray, parameters: Sequence[Parameter], theta: np.ndarray, cov: np.ndarray, quantile: float
) -> dict[str, Any] | None:
    """The product of two spec values that the data determine where each alone is not: along the
    weak direction v (log-parameters, two entries), p_i p_j^(-v_i / v_j) does not change."""
    n_p = len(parameters)
    v = k_dir[:n_p]
    big = [i for i in range(n_p) if abs(v[i]) > 0.25 * float(np.abs(k_dir).max())]
    if len(big) != 2 or float(np.abs(k_dir[n_p:]).max(initial=0.0)) > 0.25 * float(np.abs(k_dir).max()):
        return None
    i, j = big
    exponent = _simple(-v[i] / v[j])
    e = np.zeros(len(theta))
    e[i], e[j] = 1.0, exponent
    log_value = float(e @ theta)
    sigma = math.sqrt(max(float(e @ cov @ e), 0.0))
    pi, pj = parameters[i], parameters[j]
    return {
        "name": f"{pi.name} * {pj.name}^{exponent:g}",
        "parameters": [pi.name, pj.name],
        "exponents": [1.0, exponent],
        "value": math.exp(log_value),
        "ci95": [math.exp(log_value - quantile * sigma), math.exp(log_value + quantile * sigma)],
        "unit": f"{pi.unit} * ({pj.unit})^{exponent:g}",
    }


def _covariance(
    theta: np.ndarray,
    jacobian: np.ndarray,
    null: np.ndarray,
    s2: float,
    quantile: float,
    bounds: tuple[np.ndarray, np.ndarray],
    cost: float,
    profile_residuals: Callable[[np.ndarray], list[np.ndarray]],
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(covariance, which values have a finite one, the principal directions, their singular
    values as profiled, which the data see): in the complement of the model's own null
    directions, for the data see only what the model sees."""
    n = len(theta)
    if len(null):
        basis = np.linalg.svd(null, full_matrices=True)[2][len(null) :]
    else:
        basis = np.eye(n)
    _, sv, vt_r = np.linalg.svd(jacobian @ basis.T, full_matrices=False)
    vt = vt_r @ basis
    sv_eff = _profiled(theta, sv, vt, jacobian, s2, quantile, cost, bounds, profile_residuals)
    top = sv_eff.max() if len(sv_eff) and sv_eff.max() > 0 else 1.0
    seen = sv_eff > RANK_TOLERANCE * top
    inv = np.where(seen, 1.0 / np.where(seen, sv_eff, 1.0) ** 2, 0.0)
    cov = (vt.T * inv) @ vt * s2
    blind = np.concatenate([null, vt[~seen]])
    finite = ~(np.abs(blind).max(axis=0) > 1e-3) if len(blind) else np.ones(n, bool)
    return cov, finite, vt, sv_eff, seen


def _traded_sensors(
    results: list[ParameterResult], blind: np.ndarray, names: list[str]
) -> list[ParameterResult]:
    """Where a direction the data do not see is mostly a sensor's delay against its lag (nine
    tenths of it or more: for a signal slower than both, a lag of tau reads as a delay of tau,
    and their sum is what the data fix), the values it leaves not determined say so and what to
    do: fit one of the two."""
    out = list(results)
    for row in blind:
        top = np.argsort(-np.abs(row))[:2]
        a, b = (names[k] for k in top)
        signal = a.removeprefix("sensor.").rsplit(".", 1)[0]
        pair = {a, b} == {f"sensor.{signal}.delay", f"sensor.{signal}.lag"}
        if not pair or float(np.sum(row[top] ** 2)) < 0.9 * float(row @ row):
            continue
        reason = (
            f"the data do not tell {signal}'s sensor delay from its lag (they trade against each other, "
            f"the cost flat along delay - lag; their sum is fixed): fit one, --sensor '{signal}: lag'"
        )
        for k, r in enumerate(out):
            if abs(row[k]) > 1e-3 and r.reason.startswith("the data do not see it"):
                out[k] = dataclasses.replace(r, reason=reason)
    return out


def _results(
    entries: list[tuple[str, float, float, float, str, str]],
    theta: np.ndarray,
    sigma: np.ndarray,
    finite: np.ndarray,
    null: np.ndarray,
    quantile: float,
    interval: str,
    n_p: int,
) -> list[ParameterResult]:
    """Each value with its interval (on the log of a spec value, cut at the bounds) and, where the
    data do not determine it, why."""
    n = len(theta)
    results = []
    for i, (name, initial, lower, upper, unit, kind) in enumerate(entries):
        if i < n_p:
            value = float(math.exp(theta[i]))
            raw = (
                (math.exp(theta[i] - quantile * sigma[i]), math.exp(theta[i] + quantile * sigma[i]))
                if finite[i]
                else (0.0, math.inf)
            )
        else:
            value = float(theta[i]) * TIME_UNIT
            half = quantile * sigma[i] * TIME_UNIT if finite[i] else math.inf
            raw = (value - half, value + half)
        ci = (max(raw[0], lower), min(raw[1], upper))
        reason = ""
        partners = [
            entries[j][0]
            for row in null
            if abs(row[i]) > 1e-3
            for j in range(n)
            if j != i and abs(row[j]) > 1e-3
        ]
        if any(abs(row[i]) > 1e-3 for row in null):
            reason = (
                f"it enters the model only in a combination with {', '.join(dict.fromkeys(partners))}"
                if partners
                else "the model does not depend on it (not in a step response)"
            )
        elif not finite[i]:
            reason = "the data do not see it (a direction of J without gain; the cost is flat along it)"
        elif raw[0] <= lower and raw[1] >= upper:
            reason = "its 95 % interval is wider than the bounds"
        results.append(
            ParameterResult(
                name,
                value,
                ci,
                initial,
                lower,
                upper,
                unit,
                not reason,
                reason,
                interval,
                ci != raw,
                kind,
            )  # fmt: skip
        )
    return results


def _quantile(interval: str, dof: int) -> float:
    """The 97.5 % point that makes a 95 % interval: Student's t of the residual degrees of freedom
    for a confidence interval, the normal's for a sensitivity."""
    from scipy import stats

    if interval == CONFIDENCE and dof > 0:
        return float(stats.t.ppf(0.975, dof))
    return float(stats.norm.ppf(0.975))


def _identified(
    parameters: Sequence[Parameter],
    structurals: Sequence[Structural],
    theta: np.ndarray,
    jacobian: np.ndarray,
    null_space: np.ndarray | None,
    s2: float,
    dof: int,
    interval: str,
    bounds: tuple[np.ndarray, np.ndarray],
    cost: float,
    profile_residuals: Callable[[np.ndarray], list[np.ndarray]],
) -> tuple[list[ParameterResult], np.ndarray, list[str], list[dict[str, Any]], np.ndarray]:
    """Each fitted value with its interval (from s^2 (J^T J)^-1 at the optimum, the doubtful
    directions' curvature from the profile) and whether the data determine it: not where a
    direction of J without gain involves it, where its interval is wider than its bounds, or where
    it sits at a bound. Returns the results, the correlation matrix, the notices, the
    combinations of two values the data determine where each alone is not, and each value's
    standard deviation (log of a spec value, ms of a time; 0 where not finite)."""

    lo, hi = bounds
    n_p, n = len(parameters), len(theta)
    quantile = _quantile(interval, dof)
    null = np.zeros((0, n)) if null_space is None else null_space
    cov, finite, vt, sv_eff, seen = _covariance(
        theta, jacobian, null, s2, quantile, bounds, cost, profile_residuals
    )
    sigma = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(sigma, sigma)
    corr = np.where(np.outer(finite, finite) & (np.outer(sigma, sigma) > 0), corr, np.nan)
    np.fill_diagonal(corr, 1.0)
    entries: list[tuple[str, float, float, float, str, str]] = [
        (p.name, p.initial, p.lower, p.upper, p.unit, "spec") for p in parameters
    ] + [(s.name, s.initial, s.lower, s.upper, s.unit, s.kind) for s in structurals]
    results = _results(entries, theta, sigma, finite, null, quantile, interval, n_p)
    results = _traded_sensors(results, vt[~seen], [e[0] for e in entries])
    notices: list[str] = []
    for i in range(n):
        partners = [
            entries[j][0]
            for j in range(i + 1, n)
            if np.isfinite(corr[i, j]) and abs(corr[i, j]) > CORRELATION_LIMIT
        ]
        if partners:
            notices.append(
                f"{entries[i][0]} is correlated with {', '.join(partners)} (|r| > "
                f"{CORRELATION_LIMIT:g}): the data fix a combination better than each"
            )
    at_bound = [
        entries[i][0]
        for i in range(n)
        if min(theta[i] - lo[i], hi[i] - theta[i]) < 1e-3
        # a delay or lag of 0 is no bound reached: there is none
        and not (i >= n_p and entries[i][2] == 0.0 and theta[i] - lo[i] < 1e-3)
        # nor is a value's that the model leaves free (a combination): it lies anywhere along it
        and not any(abs(row[i]) > 1e-3 for row in null)
    ]
    if at_bound:
        notices.append(f"at a bound: {', '.join(at_bound)} (widen the bounds, or the model lacks something)")
        # pinned to a bound, the value is not where the data put it: its interval is the bound's
        results = [
            dataclasses.replace(r, identifiable=False, reason="it sits at its bound; the data ask for more")
            if r.name in at_bound
            else r
            for r in results
        ]
    combos = []
    weak = [vt[k] for k in range(len(sv_eff)) if not seen[k] or quantile * math.sqrt(s2) / sv_eff[k] > 0.1]
    for direction in [*null, *weak]:
        involved = [i for i in range(n) if abs(direction[i]) > 0.25 * float(np.abs(direction).max())]
        if any(not results[i].identifiable for i in involved):
            combo = _combination(direction, parameters, theta, cov, quantile)
            if combo is not None:
                combos.append(combo)
                names = " and ".join(combo["parameters"])
                notices.append(f"{names} enter as one combination: the data determine {combo['name']}")
    return results, corr, notices, combos, np.where(finite, sigma, 0.0)


def _minima(
    results: list[ParameterResult],
    runs: list[dict[str, Any]],
    solutions: list[tuple[np.ndarray, np.ndarray]],
    theta: np.ndarray,
    cost: float,
    s2: float,
    costs_at: Callable[[np.ndarray], np.ndarray],
) -> tuple[list[ParameterResult], list[str]]:
    """Starts that ended at other values with a cost equal within the noise: the difference of
    two minima's costs, 0.5 (|r_i|^2 - |r_best|^2) with the data y = f + e, carries the noise
    e^T (f_best - f_i) / sigma^2, of standard deviation |r_i - r_best| s (weighted residuals); a
    cost within :data:`MINIMA_SIGMAS` times that (or within chi^2(0.95, 1) / 2 s^2) is one another
    noise draw could rank first, and it lies in the likelihood-ratio region of the best. Each
    such start is listed; the interval of each value they disagree on (outside the best's) spans
    them all where the cost between them (at :data:`BARRIER_POINTS` on the line from the best)
    stays within that noise of the higher minimum (one valley with bumps: the ringing's phase);
    where it rises more (a barrier: another valley), or where the minima span the bounds, the
    value is not determined. The fit does not pick one: the interval holds each."""
    best_r = next(r for x, r in solutions if np.array_equal(x, theta))
    equal = []
    for run, (x, r) in zip(runs, solutions, strict=True):
        run["cost_noise"] = float(np.linalg.norm(r - best_r)) * math.sqrt(s2)
        spread = MINIMA_SIGMAS * run["cost_noise"]
        if run["cost"] - cost <= max(0.5 * CHI2_95 * s2, spread) and not np.allclose(x, theta, atol=1e-6):
            equal.append((run, x, max(0.5 * CHI2_95 * s2, spread)))
    if equal:  # the cost on the line between the best and each: one batch
        line = np.array([theta + f * (x - theta) for _, x, _ in equal for f in BARRIER_POINTS])
        between = costs_at(line).reshape(len(equal), len(BARRIER_POINTS))
        for (run, _, allowed), row in zip(equal, between, strict=True):
            run["barrier"] = float(row.max() - max(cost, run["cost"]))
            run["apart"] = bool(run["barrier"] > allowed)
    disagree: dict[str, list[float]] = {}
    apart_of: dict[str, bool] = {}
    for run, _, _ in equal:
        run["equal_cost"] = True
        for r in results:
            other = run["value"][r.name]
            if not r.ci95[0] <= other <= r.ci95[1]:
                disagree.setdefault(r.name, [r.value]).append(other)
                apart_of[r.name] = apart_of.get(r.name, False) or run["apart"]
    if not disagree:
        return results, []
    out = []
    for r in results:
        if r.name not in disagree:
            out.append(r)
            continue
        values = disagree[r.name]
        low, high = min(r.ci95[0], *values), max(r.ci95[1], *values)
        spans = low <= r.lower * (1 + 1e-9) and high >= r.upper * (1 - 1e-9)
        spans = spans or apart_of[r.name]
        out.append(
            dataclasses.replace(
                r,
                ci95=(max(low, r.lower), min(high, r.upper)),
                identifiable=r.identifiable and not spans,
                reason=r.reason
                or (
                    "several minima of equal cost, in valleys apart: " + _in_units(values, r.unit)
                    if spans
                    else ""
                ),
            )
        )
    units = {r.name: r.unit for r in results}
    listed = "; ".join(f"{name}: {_in_units(values, units[name])}" for name, values in disagree.items())
    apart = [r.name for r in out if r.name in disagree and not r.identifiable]
    return out, [
        f"{len(equal) + 1} starts end at different values with costs equal within the noise ({listed}): "
        + (f"in valleys apart, not determined: {', '.join(apart)}" if apart else "the intervals span them")
    ]


def _in_units(values: Sequence[float], si: str) -> str:
    """Values of one quantity in the unit engineers read (:data:`DISPLAY_UNITS`): "3.8, 4.1 bar"."""
    factor, unit = DISPLAY_UNITS.get(si, (1.0, "" if si == "1" else si.replace("**", "^")))
    return (", ".join(f"{v / factor:.4g}" for v in values) + f" {unit}").rstrip()


def _event_rms(outcome: Outcome, data: FitData) -> dict[str, float]:
    """Residual RMS over the events (s)."""
    if not data.events:
        return {}
    errors = [
        (outcome.metrics.get(e.metric) if outcome.metrics.get(e.metric) is not None else data.t_end) - e.value
        for e in data.events
    ]
    return {"events": float(np.sqrt(np.mean(np.square(errors))))}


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
    value's interval (the spec's [calibration] table). A value the data do not determine is
    listed with its reason and the start value the spec keeps."""
    table: dict[str, Any] = {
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
        "explained": result.explained,
        "interval": result.interval,
        "starts": len(result.starts),
        "parameters": {
            p.name: (
                {
                    "value": quantity_text(p.value, p.unit),
                    "ci95": [quantity_text(p.ci95[0], p.unit), quantity_text(p.ci95[1], p.unit)],
                    "initial": quantity_text(p.initial, p.unit),
                    "identifiable": True,
                    **({"ci_at_bound": True} if p.ci_at_bound else {}),
                }
                if p.identifiable
                else {
                    "value": quantity_text(p.initial, p.unit),
                    "initial": quantity_text(p.initial, p.unit),
                    "identifiable": False,
                    "reason": f"not determined, kept at its start value: {p.reason}",
                }
            )
            for p in result.parameters
            if p.kind == "spec"
        },
    }
    undetermined = [p.name for p in result.parameters if p.kind == "spec" and not p.identifiable]
    if undetermined:
        table["not_determined"] = undetermined
    if result.lag_test is not None:
        test = result.lag_test
        table["sensor_lag_test"] = {
            "likelihood_ratio": round(test["likelihood_ratio"], 4),
            "limit": round(test["limit"], 4),
            "passed": test["passed"],
        }
    if result.data.coarse_lags:
        table["anti_alias_undeclared"] = list(result.data.coarse_lags)
    measurement = {
        p.name: f"{p.value * 1e3:.4g} ms (95 %: {p.ci95[0] * 1e3:.4g} to {p.ci95[1] * 1e3:.4g} ms)"
        + ("" if p.identifiable else f", not determined: {p.reason}")
        for p in result.parameters
        if p.kind != "spec"
    }
    if measurement:
        table["measurement"] = measurement
    if result.combinations:
        table["combinations"] = {
            c["name"]: {"value": f"{c['value']:.6g} {c['unit']}", "ci95": [f"{x:.6g}" for x in c["ci95"]]}
            for c in result.combinations
        }
    return table


def _limit_unit(metric: str) -> str:
    return "Pa" if metric.startswith("peak_") else "1"


def fitted_document(raw: dict[str, Any], result: FitResult, calibration: dict[str, Any]) -> dict[str, Any]:
    """The user's spec as read (``raw``) with the fitted values that the data determine set (a
    value not determined keeps the spec's) and the [calibration] table."""
    out = {k: dict(v) if isinstance(v, dict) else v for k, v in raw.items()}
    for p in result.parameters:
        if p.kind != "spec" or not p.identifiable:
            continue
        section, _, key = p.name.partition(".")
        out.setdefault(section, {})[key] = quantity_text(p.value, p.unit)
    out["calibration"] = calibration
    return out


def written_combinations(result: FitResult) -> list[str]:
    """Where -o keeps the members of a determined combination at their start values (each is not
    determined), what the written spec's combination is against the fitted one: the values
    fitted beside them were fitted with the fitted combination, so the written spec does not
    reproduce the data; one sentence per combination."""
    start = {p.name: p.initial for p in result.parameters}
    out = []
    for c in result.combinations:
        if not all(name in start for name in c["parameters"]):
            continue
        written = math.prod(start[n] ** e for n, e in zip(c["parameters"], c["exponents"], strict=True))
        off = written / c["value"] - 1.0
        if abs(off) > 1e-3:
            out.append(
                f"-o keeps {' and '.join(c['parameters'])} at their start values (neither is determined): "
                f"their combination there is {off:+.1%} from the fitted one, so the written spec does not "
                "reproduce the data; set them so that the combination is the fitted one"
            )
    return out
