"""Simulation engine: the closed-loop step response of the nonlinear brake ([PTMC07] Sec. 5, Fig. 10).

``step_response(spec, options)`` integrates the model of :mod:`sehb_cli.model.brake` with one of our
integrators from a released brake, the force reference stepping at t = 0, and returns the
trajectory, the events of the paper's Fig. 10 sequence, the response metrics and the checks against
the spec's requirements. No I/O, no printing.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from sehb_cli import verdicts
from sehb_cli.errors import IntegrationError, ValidityError
from sehb_cli.model import brake, core
from sehb_cli.model.brake import INDEX, JAC_SPARSITY, SCALES, STATES, BrakeModel
from sehb_cli.model.parameters import BrakeParameters, from_spec
from sehb_cli.ode import METHODS, Event, compiled, solve
from sehb_cli.resolved import Design
from sehb_cli.sizing import Check, friction_model
from sehb_cli.spec import Spec

DEFAULT_METHOD = "rodas4"
"""RODAS4: the plant is stiff (eigenvalues to -6e5 1/s, NOTES 5), so explicit methods are held to
microsecond steps by stability; an L-stable Rosenbrock method takes steps set by accuracy alone,
with one Jacobian and one LU per step and no Newton iteration (see the benchmark in the README)."""
DEFAULT_RTOL = 1e-5
"""Relative tolerance: keeps the supporting force within 0.1 % of the step of a tight reference."""
SAMPLE_INTERVAL = 1e-4
"""Sampling of the dense output for metrics and CSV, [s]."""
TAIL_FRACTION = 0.25
"""The tail of a run, where settling and a sustained oscillation are judged: its last quarter, [-]."""
TAIL_WINDOWS = 3
"""The tail is cut into this many windows; an oscillation is sustained when every window shows it."""
CREEP_SHARE = 0.1
"""Share of tail samples moving against the rest below which the tail is a creep, [-]."""
DECAY_RATIO = 0.7
"""An oscillation whose peak-to-peak in the last tail window is below this share of the first's is
decaying (not yet settled), not sustained, [-]."""
OSCILLATION_THRESHOLD = verdicts.OSCILLATION_THRESHOLD
"""Peak-to-peak of the force in a tail window, as a fraction of the step, above which the window
oscillates, [-]. An oscillation in some windows but not all is a burst (reported, not settled)."""
PRESSURE_CEILING = 1e8
"""Peak supporting pressure a run is held to where the spec gives no max_pressure, [Pa] (1000 bar:
the top of requirements.max_pressure's plausible range; open-loop runaways reach it)."""
END_STOP_THRESHOLD = verdicts.END_STOP_THRESHOLD
"""End-stop force, as a fraction of the step, above which a piston counts as on its end stop, [-]."""


@dataclass(frozen=True)
class StepOptions:
    """What to simulate. Forces in N, times in s, speeds in m/s (SI)."""

    step: float
    t_end: float = 0.6
    gain: float | None = None
    friction: Literal["constant", "state-dependent"] | None = None
    mu: float | None = None
    mu_change: tuple[float, float] | None = None
    speed: float | None = None
    direction: Literal["forward", "reverse"] = "forward"
    method: str = DEFAULT_METHOD
    rtol: float = DEFAULT_RTOL
    atol: float | None = None
    max_step: float = math.inf
    valve_open: float | None = None
    compiled: bool = True

    def validate(self) -> None:
        """Raise ValidityError with the option name when a value cannot be simulated, or lies
        outside the plausible range of :mod:`sehb_cli.limits` (bounded work, no numerical failure)."""
        from sehb_cli.limits import (
            GAIN_MAX,
            GAIN_MIN,
            MAX_SPEED,
            MAX_STEP_MIN,
            STEP_MAX,
            STEP_MIN,
            T_END_MAX,
        )

        if not STEP_MIN <= self.step <= STEP_MAX:
            raise ValidityError(
                f"--step: {self.step:.4g} N; expected a force from {STEP_MIN:g} to {STEP_MAX:g} N "
                "such as '5000N'",
                field="--step",
            )
        if not 0 < self.t_end <= T_END_MAX:
            raise ValidityError(
                f"--t-end: {self.t_end:.4g} s; expected a time above 0 and up to {T_END_MAX:g} s "
                "(a force step settles within a second) such as '0.6 s'",
                field="--t-end",
            )
        if self.method not in METHODS:
            raise ValidityError(
                f"--method: '{self.method}'; expected one of {', '.join(METHODS)}", field="--method"
            )
        if not (self.max_step > 0 and (self.max_step >= MAX_STEP_MIN or math.isinf(self.max_step))):
            raise ValidityError(
                f"--max-step: {self.max_step:.4g} s; expected a time of at least {MAX_STEP_MIN * 1e6:g} us "
                "such as '1 ms'",
                field="--max-step",
            )
        if self.method == "rk4" and math.isinf(self.max_step):
            raise ValidityError(
                "--method rk4: a fixed-step method, it takes its step from --max-step; the brake is stiff "
                "(eigenvalues to -6e5 1/s), so rk4 is stable only below about 4 us: add --max-step 2us",
                field="--max-step",
            )
        if not 0 < self.rtol < 1:
            raise ValidityError(
                f"--rtol: {self.rtol:.4g}; expected a value between 0 and 1 such as 1e-5", field="--rtol"
            )
        if self.gain is not None and not GAIN_MIN <= self.gain <= GAIN_MAX:
            raise ValidityError(
                f"--gain: {self.gain:.4g} 1/N; expected a gain from {GAIN_MIN:g} to {GAIN_MAX:g} 1/N "
                "such as 0.9e-3",
                field="--gain",
            )
        for name, mu in (("--mu", self.mu), ("--mu-change", self.mu_change[1] if self.mu_change else None)):
            if mu is not None and not 0 < mu <= 1:
                raise ValidityError(
                    f"{name}: {mu:.4g}; expected a friction coefficient in (0, 1]", field=name
                )
        if self.mu_change is not None and not 0 < self.mu_change[0] < self.t_end:
            raise ValidityError(
                f"--mu-change: at {self.mu_change[0]:.4g} s; expected a time inside the run "
                f"(0 to {self.t_end:g} s)",
                field="--mu-change",
            )
        if self.speed is not None and not 0 <= self.speed <= MAX_SPEED:
            raise ValidityError(
                f"--speed: {self.speed:.4g} m/s; expected a speed from 0 to {MAX_SPEED:.4g} m/s "
                f"({MAX_SPEED * 3.6:.0f} km/h)",
                field="--speed",
            )
        if self.valve_open is not None and not -1 <= self.valve_open <= 1:
            raise ValidityError(
                f"--valve-open: {self.valve_open:.4g}; expected an opening in [-1, 1]", field="--valve-open"
            )


@dataclass
class StepResponse:
    """A simulated step response: samples, events, metrics (SI), checks and integrator statistics."""

    options: StepOptions
    params: BrakeParameters
    t: np.ndarray
    states: np.ndarray
    signals: dict[str, np.ndarray]
    events: dict[str, float | None]
    metrics: dict[str, float | bool | None]
    checks: list[Check]
    integrator: dict[str, Any]
    notices: list[str] = field(default_factory=list)
    switchings: dict[str, int] | None = None
    """Switchings per seat valve ([valve] kind '2/2 switching'; None for the 4/3 valve)."""

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of ``sehb simulate --json`` (a public contract)."""
        return {
            "metrics": self.metrics,
            "events": self.events,
            "integrator": self.integrator,
            "checks": [dataclasses.asdict(c) for c in self.checks],
            "passed": self.passed,
            "notices": self.notices,
            "options": dataclasses.asdict(self.options),
            **({} if self.switchings is None else {"switchings": self.switchings}),
        }

    def table(self) -> dict[str, np.ndarray]:
        """Every state and derived signal over time (for CSV), SI units."""
        columns = {"t": self.t}
        columns.update({name: self.states[:, i] for i, name in enumerate(STATES)})
        columns.update(self.signals)
        return columns

    def units(self) -> dict[str, str]:
        """SI units of the columns of :meth:`table` (the CSV header)."""
        from sehb_cli.model.columns import CSV_UNITS

        return CSV_UNITS


def step_parameters(spec: Spec, options: StepOptions) -> BrakeParameters:
    """Model parameters for the options: the friction model, the gain, the direction, the speed."""
    friction = options.friction or spec.friction.model
    mu = options.mu if options.mu is not None else (spec.friction.mu_min if friction == "constant" else None)
    return from_spec(
        spec,
        reference=options.step,
        direction=options.direction,
        speed=options.speed,
        mu=mu,
        gain=options.gain,
        open_loop_opening=options.valve_open,
        friction_model=friction_model(spec),
    )


def _events(params: BrakeParameters, options: StepOptions) -> list[Event]:
    """The events of [PTMC07] Fig. 10 for the Python integrators (the compiled path has them in
    :func:`sehb_cli.model.core.step_events`, the same functions)."""
    vector = BrakeModel(params).vector

    def event(i: int):
        return lambda t, y: float(_step_event_values(y, vector)[i])

    return [Event(name, event(i), direction=1) for i, name in enumerate(core.STEP_EVENTS)]


def _step_event_values(y: np.ndarray, vector: np.ndarray) -> np.ndarray:
    """g_i(y) of the step events, through the compiled callback (one definition)."""
    import ctypes

    out = np.empty(len(core.STEP_EVENTS))
    y = np.ascontiguousarray(y, dtype=float)
    dp = ctypes.POINTER(ctypes.c_double)
    core.step_events.ctypes(
        0.0, y.ctypes.data_as(dp), len(y), vector.ctypes.data_as(dp), out.ctypes.data_as(dp)
    )
    return out


def _solver_options(method: str) -> dict[str, Any]:
    """A single run on the Python RODAS4: the Jacobian by grouped differences of single-state calls."""
    return (
        {"vectorized": False, "jac_sparsity": JAC_SPARSITY, "autonomous": True} if method == "rodas4" else {}
    )


def _segment_grid(t0: float, t1: float, first: bool) -> np.ndarray:
    n = max(2, int(round((t1 - t0) / SAMPLE_INTERVAL)) + 1)
    ts = np.linspace(t0, t1, n)
    return ts if first else ts[1:]


def _integrate_segments(segments, y, options: StepOptions):
    """Integrate the segments one after the other; returns (t, states, signals, events, stats)."""
    atol = (options.atol if options.atol is not None else options.rtol) * SCALES
    events: dict[str, float | None] = {}
    stats = {"steps": 0, "rejected": 0, "rhs_evaluations": 0, "jacobians": 0}
    t_parts, y_parts, sig_parts = [], [], []
    start = time.perf_counter()
    for index, (t0, t1, seg_params) in enumerate(segments):
        model = BrakeModel(seg_params)
        ts = _segment_grid(t0, t1, index == 0)
        if options.compiled and options.method == "rodas4":
            r = compiled.solve(
                model.problem(),
                (t0, t1),
                y,
                model.vector,
                ts,
                rtol=options.rtol,
                atol=atol,
                max_step=options.max_step,
            )
            if not r.success:
                raise IntegrationError(f"integration failed ({options.method}): {r.message}")
            ys = r.y
            for name, when in zip(core.STEP_EVENTS, r.t_events, strict=True):
                if not math.isnan(when) and events.get(name) is None:
                    events[name] = float(when)
            y = r.y_end
            counts = (r.nsteps, r.nrejected, r.nfev, r.njev)
        else:
            with np.errstate(all="ignore"):  # a diverging state is caught as non-finite by the solver
                result = solve(
                    model.rhs,
                    (t0, t1),
                    y,
                    method=options.method,
                    rtol=options.rtol,
                    atol=atol,
                    max_step=options.max_step,
                    events=_events(seg_params, options),
                    **_solver_options(options.method),
                )
            if not result.success:
                raise IntegrationError(f"integration failed ({options.method}): {result.message}")
            for name, times in result.t_events.items():
                if times and events.get(name) is None:
                    events[name] = times[0]
            ys = result.sol(ts)
            y = result.y[-1]
            counts = (result.nsteps, result.nrejected, result.nfev, result.njev)
        for key, value in zip(("steps", "rejected", "rhs_evaluations", "jacobians"), counts, strict=True):
            stats[key] += int(value)
        t_parts.append(ts)
        y_parts.append(ys)
        sig_parts.append(model.signals(0.0, ys))
    for name in core.STEP_EVENTS:
        events.setdefault(name, None)
    t = np.concatenate(t_parts)
    states = np.concatenate(y_parts)
    signals = {k: np.concatenate([s[k] for s in sig_parts]) for k in sig_parts[0]}
    stats["wall_time"] = time.perf_counter() - start
    return t, states, signals, events, stats


def _integrate_switching(spec: Spec, params: BrakeParameters, y0: np.ndarray, options: StepOptions):
    """The step with the four seat valves ([valve] kind '2/2 switching'): the hybrid integration of
    :mod:`sehb_cli.switching`; returns what :func:`_integrate_segments` returns and the switchings."""
    from sehb_cli import switching

    for name, given in (
        ("--mu-change", options.mu_change is not None),
        ("--valve-open", options.valve_open is not None),
        (f"--method {options.method}", options.method != "rodas4" or not options.compiled),
    ):
        if given:
            raise ValidityError(
                f"{name}: not available with [valve] kind '2/2 switching' (the seat valves are driven by "
                "their switching law on the compiled RODAS4); drop the option or use kind '4/3 proportional'",
                field=name.split()[0],
            )
    model = BrakeModel(params)
    grid = _segment_grid(0.0, options.t_end, True)
    r = switching.integrate(
        model.problem(),
        (0.0, options.t_end),
        y0,
        model.vector,
        grid,
        switching.law_of(spec, options.step, 0.0),
        switching.timing_of(spec),
        rtol=options.rtol,
        atol=(options.atol if options.atol is not None else options.rtol) * SCALES,
        max_step=options.max_step,
    )
    if len(r.t) != len(grid):
        raise IntegrationError("the switching integration did not reach the end of the run")
    signals = {name: r.signals[:, i] for i, name in enumerate(core.SIGNALS)}
    events = {
        name: (None if math.isnan(when) else float(when))
        for name, when in zip(core.STEP_EVENTS, r.t_events, strict=True)
    }
    return r.t, r.y, signals, events, r.stats, r.switchings


def _metrics(spec: Spec, params: BrakeParameters, options: StepOptions, t, signals, states, events):
    """The response metrics of one step, the supporting piston's drift over its tail included."""
    stroke = (float(params.stroke_a), float(params.stroke_b))
    band = spec.requirements.settling_band
    return response_metrics(t, signals, states, options.step, band, events, stroke=stroke)


def step_response(spec: Spec | Design, options: StepOptions) -> StepResponse:
    """Simulate the closed-loop step of the supporting-force reference from a released brake."""
    options.validate()
    spec = Design.of(spec).spec
    params = step_parameters(spec, options)
    if spec.valve.kind == "2/2 switching":
        y0 = BrakeModel(params).initial_state()
        t, states, signals, events, counts, switchings = _integrate_switching(spec, params, y0, options)
        metrics = _metrics(spec, params, options, t, signals, states, events)
        law = spec.controller.switching_law
        per_valve = ", ".join(f"{name} {n}" for name, n in switchings.items())
        total = sum(switchings.values())
        notices = [f"four 2/2 seat valves, {law} law: {total} switchings in the step ({per_valve})"]
        stats = {"method": "rodas4 (switching segments)", **counts, "rtol": options.rtol}
        checks = requirement_checks(spec, metrics, options)
        return StepResponse(
            options, params, t, states, signals, events, metrics, checks, stats, notices, switchings
        )
    segments = [(0.0, options.t_end, params)]
    notices = []
    if options.mu_change is not None:
        t_change, mu_after = options.mu_change
        segments = [
            (0.0, t_change, params),
            (t_change, options.t_end, dataclasses.replace(params, mu=mu_after)),
        ]
        notices.append(f"friction coefficient set to {mu_after:g} at t = {t_change:g} s")
    y0 = BrakeModel(params).initial_state()
    t, states, signals, events, counts = _integrate_segments(segments, y0, options)
    if not np.all(np.isfinite(states)):
        raise IntegrationError("integration produced a non-finite state")
    compiled_path = options.compiled and options.method == "rodas4"
    stats = {
        "method": options.method + ("" if compiled_path else " (python)"),
        **counts,
        "rtol": options.rtol,
    }
    metrics = _metrics(spec, params, options, t, signals, states, events)
    checks = requirement_checks(spec, metrics, options)
    if options.valve_open is not None:
        notices.append(f"open loop: valve held at {options.valve_open:+g} of full opening, no controller")
    notices += drift_notice(spec, metrics, options)
    return StepResponse(options, params, t, states, signals, events, metrics, checks, stats, notices)


def drift_notice(spec: Spec, metrics: dict[str, Any], options: StepOptions) -> list[str]:
    """What the step's tail says of a whole stop: the piston's drift towards its loaded end stop and
    how long the stroke left lasts at it, against the longest stop of the spec (the step judges
    neither; ``sehb stop`` and ``check-stability`` do)."""
    from sehb_cli.sizing import deceleration

    rate, reserve = metrics.get("drift_rate"), metrics.get("stroke_reserve")
    if rate is None or reserve is None or rate <= 1e-6:  # below 1 um/s: no drift worth a line
        return []
    d, _ = deceleration(spec)
    longest = spec.vehicle.max_speed / d
    lasts = reserve / rate
    return [
        f"over the last {TAIL_FRACTION * options.t_end:g} s the supporting piston drifts "
        f"{rate * 1e3:+.2f} mm/s "
        f"towards its end stop, {reserve * 1e3:.1f} mm left: {lasts:.1f} s at that rate, against a stop of "
        f"up to {longest:.1f} s from {spec.vehicle.max_speed * 3.6:.0f} km/h (a step judges neither; "
        "sehb stop judges the hold, sehb check-stability the gain over the stop)"
    ]


def _first_crossing(t: np.ndarray, x: np.ndarray, level: float) -> float | None:
    above = np.nonzero(x >= level)[0]
    if len(above) == 0:
        return None
    i = above[0]
    if i == 0:
        return float(t[0])
    # linear interpolation between samples
    return float(t[i - 1] + (level - x[i - 1]) / (x[i] - x[i - 1]) * (t[i] - t[i - 1]))


def tail_oscillation(t: np.ndarray, forces: list[np.ndarray], step: float) -> dict[str, Any]:
    """What is left of the response in the tail of a run (the last :data:`TAIL_FRACTION` of it).

    The tail is cut into :data:`TAIL_WINDOWS` windows; a window is unsettled when the peak-to-peak of
    any of ``forces`` exceeds :data:`OSCILLATION_THRESHOLD` of the step there. What moves in the
    tail is classified as a *creep* (a slow approach: fewer than two crossings of the tail's trend
    line), an oscillation *decaying* (the last window's peak-to-peak below :data:`DECAY_RATIO` of the
    first's), *sustained* (every window unsettled and not decaying) or *intermittent* (some windows:
    bursts). The amplitude (half the peak-to-peak, [N]) and the frequency ([Hz], the peak of the
    spectrum of the detrended tail) are those of the force with the largest peak-to-peak."""
    tail = t >= t[-1] - TAIL_FRACTION * (t[-1] - t[0])
    tt = t[tail]
    edges = np.linspace(tt[0], t[-1], TAIL_WINDOWS + 1)
    window_pp = []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        sel = (t >= a) & (t <= b)
        window_pp.append(max(float(np.ptp(f[sel])) for f in forces) / step)
    pps = [float(np.ptp(f[tail])) for f in forces]
    worst = forces[int(np.argmax(pps))][tail]
    trend = np.polyval(np.polyfit(tt - tt[0], worst, 1), tt - tt[0])
    detrended = worst - trend
    crossings = int(np.sum(np.signbit(detrended[1:]) != np.signbit(detrended[:-1])))
    unsettled = [pp > OSCILLATION_THRESHOLD for pp in window_pp]
    rising = float(np.mean(np.diff(worst) > 0.0))
    creep = any(unsettled) and (crossings < 2 or rising > 1.0 - CREEP_SHARE or rising < CREEP_SHARE)
    decaying = any(unsettled) and not creep and window_pp[-1] < DECAY_RATIO * window_pp[0]
    frequency = 0.0
    if any(unsettled) and not creep and len(tt) > 8:
        n = 8 * len(tt)  # zero-padded: the peak between the bins of the short tail
        spectrum = np.abs(np.fft.rfft(detrended * np.hanning(len(tt)), n))
        freqs = np.fft.rfftfreq(n, d=float(tt[1] - tt[0]))
        spectrum[freqs < 1.0 / (tt[-1] - tt[0])] = 0.0  # below one period in the tail: the trend
        frequency = float(freqs[int(np.argmax(spectrum))])

    return {
        "tail_peak_to_peak": max(window_pp),
        "oscillation_sustained": all(unsettled) and not creep and not decaying,
        "oscillation_intermittent": any(unsettled) and not all(unsettled) and not creep and not decaying,
        "oscillation_decaying": bool(decaying),
        "creeping": bool(creep),
        "oscillation_amplitude": max(pps) / 2.0,
        "oscillation_frequency": frequency,
    }


def _overshoot(force: np.ndarray, step: float) -> float:
    return max(0.0, float(force.max() - step) / step)


def _settling(t: np.ndarray, force: np.ndarray, step: float, band: float) -> float | None:
    inside = np.abs(force - step) <= band * step
    if not inside[-1]:
        return None
    outside = np.nonzero(~inside)[0]
    return float(t[outside[-1] + 1]) if len(outside) else float(t[0])


def valve_reopening(t: np.ndarray, opening: np.ndarray, until: float | None) -> float:
    """How far the valve opens again after it has begun to close, up to the first entry into the
    settling band (the whole run if never), as a fraction of the full opening, [-].

    [PTMC07] Sec. 5 on Fig. 10: "The control valve closes continuously while the supporting force
    rises": 0 for a valve that closes monotonically from its widest opening; a pressure spike
    that makes the controller close and reopen the valve shows as the rise after the dip."""
    end = len(t) if until is None else int(np.searchsorted(t, until, side="right"))
    o = opening[: max(end, 1)]
    after = o[int(np.argmax(o)) :]
    return float(np.max(after - np.minimum.accumulate(after)))


def response_metrics(
    t: np.ndarray,
    signals: dict[str, np.ndarray],
    states: np.ndarray,
    step: float,
    band: float,
    events: dict[str, float | None],
    stroke: tuple[float, float] | None = None,
) -> dict[str, float | bool | None]:
    """Step-response metrics (SI; times from the step at t = 0; fractions of the step).

    Two forces are measured: the supporting force the controller sees, p_A A_A - p_B A_B
    (``overshoot``, ``settling_time``: its pressure spikes load the cylinder), and the braking force
    the vehicle feels, F_brake / i_L in the same units (``*_braking``), which also carries the
    seals, the centring springs and the end stops of the supporting piston. ``steady`` holds when
    the measured force ends inside the band and no oscillation of either force is left in the tail (see
    :func:`tail_oscillation`); ``settled`` is the older, weaker reading: the measured force inside
    the band from ``settling_time`` to the end. With ``stroke`` (the supporting piston's travel to
    its end stops of chamber A and B) the piston's drift over the tail is measured
    (:func:`sehb_cli.verdicts.stroke_metrics`): ``drift_rate`` [m/s, positive towards A's stop],
    ``stroke_reserve`` at the end [m] and ``hold_time``, the reserve over the drift [s] (None: no
    drift towards the stop), and the hunting test of a stop's hold over the step's hold (from
    :data:`sehb_cli.verdicts.HOLD_DELAY` after 90 % to the end): ``hold_hunting_peak_to_peak`` (a
    fraction of the step; None where the force never reached 90 %) and ``hold_hunting_worst_at``."""
    force = signals["support_force"]
    braking = signals["support_force_total"]
    t10 = _first_crossing(t, force, 0.1 * step)
    t90 = _first_crossing(t, force, 0.9 * step)
    entered = _first_crossing(t, -np.abs(force - step), -band * step)
    settling = _settling(t, force, step, band)
    settling_braking = _settling(t, braking, step, band)
    tail = t >= t[-1] - 0.05 * (t[-1] - t[0])
    long_tail = t >= t[-1] - TAIL_FRACTION * (t[-1] - t[0])
    saturated = np.abs(signals["command"]) >= 1.0 - 1e-12
    dt = np.gradient(t)
    oscillation = tail_oscillation(t, [force, braking], step)
    final_deviation = float(np.max(np.abs(force[tail] - step)) / step)
    braking_deviation = float(np.max(np.abs(braking[tail] - step)) / step)
    steady = final_deviation <= band and oscillation["tail_peak_to_peak"] <= OSCILLATION_THRESHOLD
    reopening = valve_reopening(t, signals["opening"], entered)
    hold: dict[str, Any] = {"drift_rate": None, "hold_time": None, "stroke_reserve": None}
    if stroke is not None:
        # the drift over the tail (the horizon of the steady test), the hold time at that rate
        stroke_a, stroke_b = stroke
        held = verdicts.stroke_metrics(
            t, states[:, INDEX["x_support"]], stroke_a, stroke_b, t[long_tail][0], t[-1]
        )
        hold = {k: held[k] for k in ("drift_rate", "drift_horizon", "stroke_reserve")}
        hold["hold_time"] = verdicts.hold_time(held["stroke_reserve"], held["drift_rate"])
        # the hunting test of a stop's hold, over the same window of the step: from
        # verdicts.HOLD_DELAY after the force first reaches 90 % to the end of the run
        hold_from = (t90 + verdicts.HOLD_DELAY) if t90 is not None else None
        if hold_from is not None and hold_from < t[-1]:
            hunt = verdicts.hunting(t, [force, braking], step, hold_from, float(t[-1]))
            hold["hold_hunting_peak_to_peak"] = hunt["hunting_peak_to_peak"]
            hold["hold_hunting_worst_at"] = hunt["hunting_worst_at"]
        else:
            hold["hold_hunting_peak_to_peak"] = None
            hold["hold_hunting_worst_at"] = None
    return {
        "time_to_contact": events.get("contact"),
        "time_to_breakaway": events.get("breakaway"),
        "time_to_accumulator_block": events.get("accumulator_on_block"),
        "time_to_first_force": events.get("first_force"),
        "rise_time_10_90": (t90 - t10) if (t10 is not None and t90 is not None) else None,
        "time_to_band": entered,
        "settling_time": settling,
        "settled": settling is not None,
        "steady": bool(steady),
        "overshoot": _overshoot(force, step),
        "overshoot_braking": _overshoot(braking, step),
        "settling_time_braking": settling_braking,
        "peak_support_force": float(force.max()),
        "peak_braking_force": float(braking.max()),
        "steady_state_error": float(np.mean(step - force[tail]) / step),
        "final_support_force": float(force[-1]),
        "final_braking_force": float(braking[-1]),
        "final_friction_force": float(signals["friction_force"][-1]),
        "final_normal_force": float(signals["normal_force"][-1]),
        "final_mu": float(signals["mu"][-1]),
        "final_support_seal_force": float(np.mean(signals["support_seal_force"][long_tail])),
        "final_support_spring_force": float(np.mean(signals["support_spring_force"][long_tail])),
        "final_support_stop_force": float(np.mean(signals["support_stop_force"][long_tail])),
        "peak_support_stop_force": float(np.max(np.abs(signals["support_stop_force"]))),
        "peak_support_pressure": float(max(states[:, INDEX["p_a"]].max(), states[:, INDEX["p_b"]].max())),
        "peak_hp_pressure": float(states[:, INDEX["p_hp"]].max()),
        "peak_actuator_pressure": float(states[:, INDEX["p_bore"]].max()),
        "peak_ring_pressure": float(states[:, INDEX["p_ring"]].max()),
        "valve_saturated_time": float(np.sum(dt[saturated])),
        "valve_reopening": reopening,
        "final_deviation": final_deviation,
        "final_deviation_braking": braking_deviation,
        **oscillation,
        **hold,
    }


def _oscillation(metrics: dict[str, Any]) -> tuple[str, str]:
    """What is left in the tail of the run, in words, and what to change if it is too much."""
    if metrics["oscillation_sustained"]:
        osc = (
            f"sustained oscillation +-{metrics['oscillation_amplitude']:,.0f} N at "
            f"{metrics['oscillation_frequency']:.0f} Hz"
        )
    elif metrics["oscillation_decaying"]:
        osc = (
            f"oscillation still decaying, +-{metrics['oscillation_amplitude']:,.0f} N at "
            f"{metrics['oscillation_frequency']:.0f} Hz (a longer run may settle)"
        )
    elif metrics["oscillation_intermittent"]:
        osc = f"oscillation in bursts, up to +-{metrics['oscillation_amplitude']:,.0f} N"
    elif metrics["creeping"]:
        moved = metrics["oscillation_amplitude"] * 2
        osc = f"still creeping towards the reference ({moved:,.0f} N in the tail)"
    else:
        osc = "no oscillation left"
    osc_hint = (
        "controller.gain higher (the force creeps: the loop is slow), within its verified range (sehb tune)"
        if metrics["creeping"]
        else "controller.gain lower, below the bound sehb check-stability verifies (or sehb tune)"
    )
    return osc, osc_hint


def _closed_loop_checks(check: Callable[..., None], req: Any, metrics: dict[str, Any]) -> None:
    """Settled in the band, no oscillation left, the braking force in its band; and the settling
    time, overshoot and steady-state error where the spec requires them."""
    band = req.settling_band
    check(
        "settles",
        max(metrics["final_deviation"], 1e-12),
        "<=",
        band,
        "1",
        f"Measured force within +-{band * 100:g} % of the step at the end of the run",
        "requirements.settling_band",
    )
    osc, osc_hint = _oscillation(metrics)
    check(
        "no_oscillation",
        max(metrics["tail_peak_to_peak"], 1e-12),
        "<=",
        OSCILLATION_THRESHOLD,
        "1",
        f"Force peak-to-peak in the last {TAIL_FRACTION * 100:g} % of the run: {osc}",
        "simulate.OSCILLATION_THRESHOLD",
        osc_hint,
    )
    shares = (
        f"end stop {round(metrics['final_support_stop_force']):,} N, centring springs "
        f"{metrics['final_support_spring_force']:,.0f} N, seal "
        f"{metrics['final_support_seal_force']:,.0f} N"
    )
    check(
        "braking_force",
        max(metrics["final_deviation_braking"], 1e-12),
        "<=",
        req.braking_force_band,
        "1",
        f"Braking force F_brake / i_L within +-{req.braking_force_band * 100:g} % of the step at the end "
        f"({metrics['final_braking_force']:,.0f} N; besides the measured force the piston carries: "
        f"{shares})",
        "requirements.braking_force_band",
    )
    if req.settling_time is not None:
        check(
            "settling_time",
            metrics["settling_time"],
            "<=",
            req.settling_time,
            "s",
            "Settling time",
            hint="a higher controller.gain within its verified range (sehb tune), or a valve with more "
            "valve.nominal_flow (sehb design)",
        )
    if req.max_overshoot is not None:
        check(
            "overshoot",
            max(metrics["overshoot"], 1e-12),
            "<=",
            req.max_overshoot,
            "1",
            "Overshoot of the measured supporting force",
        )
        check(
            "overshoot_braking",
            max(metrics["overshoot_braking"], 1e-12),
            "<=",
            req.max_overshoot,
            "1",
            "Overshoot of the braking force F_brake / i_L",
        )
    if req.max_steady_state_error is not None:
        check(
            "steady_state_error",
            max(abs(metrics["steady_state_error"]), 1e-12),
            "<=",
            req.max_steady_state_error,
            "1",
            "Steady-state error",
        )


def _limit_checks(check: Callable[..., None], req: Any, metrics: dict[str, Any], step: float) -> None:
    """The supporting piston off its end stops, the supporting pressure under its limit."""
    check(
        "end_stop",
        max(metrics["peak_support_stop_force"], 1e-12),
        "<=",
        END_STOP_THRESHOLD * step,
        "N",
        "Supporting piston off its end stops (peak end-stop force "
        f"{metrics['peak_support_stop_force']:,.0f} N)",
        "simulate.END_STOP_THRESHOLD",
        "controller.gain lower (the hunting walks the piston onto its stop), or "
        "support_cylinder.chamber_volume larger",
    )
    limit = req.max_pressure if req.max_pressure is not None else PRESSURE_CEILING
    peak = metrics["peak_support_pressure"]
    check(
        "peak_pressure",
        peak,
        "<=",
        limit,
        "Pa",
        "Peak supporting pressure"
        + (
            ""
            if req.max_pressure is not None
            else " (no max_pressure: the most a hydraulic part is rated for)"
        ),
        hint="support_cylinder.bore larger (the peak scales with 1 / area: x "
        f"{math.sqrt(peak / limit):.3f} on "
        f"the bore), or requirements.max_pressure >= {peak / 1e5:.1f} bar",
    )


def requirement_checks(spec: Spec, metrics: dict[str, Any], options: StepOptions) -> list[Check]:
    """The response against the spec's requirements (each where given), the settling band, the
    oscillation left in the tail, the braking force and the end stops."""
    checks: list[Check] = []

    def check(name, value, relation, limit, unit, description, source="spec", hint=""):
        made = Check.of(name, value, relation, limit, unit, description, source, hint)
        checks.append(made if not made.passed else dataclasses.replace(made, hint=""))

    if options.valve_open is None:
        _closed_loop_checks(check, spec.requirements, metrics)
    _limit_checks(check, spec.requirements, metrics, options.step)
    return checks


@dataclass
class BatchResponse:
    """Step responses of m parameter sets integrated together (one common step sequence)."""

    options: StepOptions
    params: BrakeParameters
    t: np.ndarray
    states: np.ndarray  # (k, m, 15)
    final_support_force: np.ndarray
    integrator: dict[str, Any]


def refuse_switching(params: BrakeParameters, what: str) -> None:
    """ValidityError where a member has the four seat valves: their laws switch them at events
    between segments (:mod:`sehb_cli.switching`), which one compiled batch has not."""
    if np.any(np.asarray(params.valve_kind) == core.SWITCHING):
        raise ValidityError(
            f"valve.kind: '2/2 switching' is not available in {what}; simulate, stop, check, "
            "check-stability and compare-valves take it, or use kind '4/3 proportional'",
            field="valve.kind",
        )


def _integrate_batch(params: BrakeParameters, options: StepOptions, t_eval: np.ndarray) -> tuple[Any, Any]:
    """One compiled batch integration of the step from the released brake (rtol, atol as a single
    run): every member its own RODAS4 integration, in parallel over the cores."""
    refuse_switching(params, "a batch of step responses (sweep, check-stability's 4/3 bounds)")
    model = BrakeModel(params)
    atol = (options.atol if options.atol is not None else options.rtol) * SCALES
    result = compiled.solve(
        model.problem(events=True),
        (0.0, options.t_end),
        model.initial_state(),
        np.atleast_2d(model.vector),
        t_eval,
        rtol=options.rtol,
        atol=atol,
        max_step=options.max_step,
    )
    if not result.success:
        raise IntegrationError(f"integration failed (rodas4 batch): {result.message}")
    return model, result


def _grid(t_end: float) -> np.ndarray:
    return np.linspace(0.0, t_end, max(2, int(round(t_end / SAMPLE_INTERVAL)) + 1))


def step_response_batch(
    spec: Spec | Design, options: StepOptions, t_eval: np.ndarray | None = None, **arrays: Any
) -> BatchResponse:
    """Integrate one step response for each member of a parameter batch.

    ``arrays`` name :class:`~sehb_cli.model.parameters.BrakeParameters` fields with one value per
    member (for example ``mu=np.linspace(0.3, 0.45, 100)``). Each member keeps its own step size
    (:func:`sehb_cli.ode.compiled.solve`), so it is integrated as accurately as alone. ``t_eval``
    samples the trajectories (default: the ends); states come back as (k, m, 15).
    """
    options.validate()
    if options.method != "rodas4" or options.mu_change is not None:
        raise ValidityError("a batch runs with --method rodas4 and without --mu-change")
    spec = Design.of(spec).spec
    params = step_parameters(spec, options).stack(**arrays)
    grid = np.array([0.0, options.t_end]) if t_eval is None else np.asarray(t_eval, dtype=float)
    model, result = _integrate_batch(params, options, grid)
    y_end = result.y_end
    force = y_end[:, INDEX["p_a"]] * params.area_a - y_end[:, INDEX["p_b"]] * params.area_b
    stats = {
        "method": "rodas4-batch",
        "steps": int(np.max(result.nsteps)),
        "steps_total": int(np.sum(result.nsteps)),
        "rejected": int(np.sum(result.nrejected)),
        "rhs_evaluations": int(np.sum(result.nfev)),
    }
    return BatchResponse(options, params, grid, result.y.transpose(1, 0, 2), force, stats)


def _member(value: Any, i: int) -> float:
    """Member ``i`` of a batch parameter (a scalar is every member's)."""
    arr = np.asarray(value, dtype=float)
    return float(arr) if arr.ndim == 0 else float(arr[i])


def batch_metrics(specs: list[Spec], options: StepOptions, params: BrakeParameters) -> list[dict[str, Any]]:
    """The response metrics of each member of a parameter batch, integrated together.

    ``specs`` (resolved, one per member) give each member's settling band; ``params`` is the
    stacked batch (:func:`sehb_cli.model.parameters.stack_members`). The trajectories are sampled
    as a single run's are, so the metrics are those of :func:`step_response`, the events' times
    included (each member locates its own).
    """
    options.validate()
    if options.method != "rodas4" or options.mu_change is not None or options.valve_open is not None:
        raise ValidityError("a batch runs closed loop with --method rodas4 and without --mu-change")
    m = params.batch or 1
    grid = _grid(options.t_end)
    model, result = _integrate_batch(params, options, grid)
    steps = np.broadcast_to(np.asarray(params.reference, dtype=float), (m,))
    rows = np.atleast_2d(model.vector)
    out = []
    for i in range(m):
        states = result.y[i]
        sig = brake.signals(rows[i if len(rows) > 1 else 0], states)
        events = {
            name: (None if math.isnan(when) else float(when))
            for name, when in zip(core.STEP_EVENTS, np.atleast_2d(result.t_events)[i], strict=True)
        }
        strokes = (_member(params.stroke_a, i), _member(params.stroke_b, i))
        out.append(
            response_metrics(
                grid, sig, states, float(steps[i]), specs[i].requirements.settling_band, events, strokes
            )
        )
    return out


def warm_up(spec: Spec | Design) -> None:
    """Compile (or load from numba's cache) every part of the compiled core up front: every
    callback and evaluator of the model (the step's, the stop's, the duty's:
    :func:`sehb_cli.model.core.compile_all`), a short step of ``spec``, alone and as a batch, and
    the linearisation. The commands compile each part where they first need it; this is for a
    command about to start worker processes, and for an installation that compiles all at once.
    The integrator's signature does not depend on the problem (a C callback's address), so the
    one integrator serves the stop and the duty too."""
    core.compile_all()
    options = StepOptions(step=1000.0, t_end=0.01)
    spec = Design.of(spec)
    response = step_response(spec, options)
    step_response_batch(spec, options, t_eval=np.array([0.0, 0.01]), gain=np.array([5e-4, 1e-3]))
    model = BrakeModel(response.params)
    compiled.jacobian(model.problem(events=False), 0.0, model.initial_state(), model.vector)
