"""Four 2/2 fast-switching seat valves and their laws: the hybrid integration of a switching brake.

The seat valves are the law :func:`sehb_cli.model.core._seat_valves` of the compiled model; each
valve's stroke (start, opening there, target) is part of the parameter vector and constant over a
segment of the integration. This module drives the segments: a switching law decides the valves'
commands, each command starts a stroke after the valve's delay, and every discontinuity is an
event of the integration, never a step of a fixed clock:

- time events, known in advance: a stroke's start (command + delay) and end (fully open or
  closed), the PWM law's pulse edges, the end of a valve's least time between two commands;
- state events, located by the integrator on its dense output (:mod:`sehb_cli.ode.compiled`,
  terminal events :data:`sehb_cli.model.core.SWITCH_EVENTS`): the three-level law's thresholds on
  the force error.

At each event the integration stops, the law and the valves are updated, and it restarts from the
state reached (RODAS4 is a one-step method: a restart costs a starting step and a Jacobian).

The laws ([controller] switching_law), on the force error e = F_ref - (p_A A_A - p_B A_B):

- ``three-level``: hold (the bore's seats closed, the ring vented), build (HP to bore), release
  (bore to LP; with HP to ring too, "fast", beyond a larger error): from hold, build when e > d,
  release when e < -d (d = deadband F_ref); back to hold when e returns inside the band by the
  hysteresis h, e < d - h (e > -(d - h)). A bang-bang law with a dead zone and hysteresis, the
  usual first law of on/off valves (Linjama and Vilenius, [NOTES] 9).
- ``pwm``: a pulse per period T = 1 / f_PWM: at each period's start the P controller's output
  u = K e (clipped to +-1, [PTMC07] Eq. 17, with the gain schedule if any) sets the duty |u|;
  build (u > 0) or release (u < 0) for |u| T, then hold; no pulse while |e| is within the dead
  zone ``pwm_deadband`` F_ref. Without one the law never rests: the shortest pulse the valves
  make (their least time between two commands, 1 / (2 f_max)) moves the force by more than the
  steady band (docs/valves.md, measured).

Both use the degrees of freedom a spool valve lacks ([PTMC07] Sec. 1): in hold the bore's seats
are closed, leak-free, so the actuator's bore is trapped and the supporting piston feeds no leak;
the ring's two seats stay as braking needs them (vented), not switched with the bore's. A valve
is never commanded again sooner than 1 / (2 f_max) after its last command ([valve]
max_switching_frequency): the law waits, and the PWM frequency is held to f_max by the spec.

Switchings are counted per valve: every command that changes a valve's state (an opening and a
closing count one each), the count a valve's rated life is given in.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sehb_cli.errors import IntegrationError
from sehb_cli.model import core
from sehb_cli.ode import compiled
from sehb_cli.ode.compiled import CompiledProblem
from sehb_cli.sizing import Check

HOLD, BUILD, RELEASE, FAST_RELEASE = 0, 1, -1, -2
"""The laws' modes, ordered by the flow they let into the bore."""
TARGETS = {
    HOLD: (0.0, 0.0, 0.0, 1.0),  # the bore trapped, the ring vented
    BUILD: (1.0, 0.0, 0.0, 1.0),  # HP -> bore, ring -> LP
    RELEASE: (0.0, 1.0, 0.0, 1.0),  # bore -> LP, the ring vented
    FAST_RELEASE: (0.0, 1.0, 1.0, 0.0),  # bore -> LP, HP -> ring: the actuator pulled back
}
"""The four seat valves' targets (core.SEATS order) in each mode. The degrees of freedom of four
valves ([PTMC07] Sec. 1): while braking the ring stays vented and the bore alone is switched, so
a release does not push HP oil into the ring (oil the supporting piston must pump again:
measured on the prototype's stop from 120 km/h, releasing through both paths beyond a 3.5 %
error, fast_error 0.035, runs the piston onto its end stop within half a second and loses the
force; the bore alone leaves it 18 mm); HP to the ring only where the force must fall far (an
error beyond the law's fast_error, the end of a braking)."""
NO_EVENT = 1e30
"""A threshold of the force error no run reaches, [N]: the event is off."""
TIME_TOLERANCE = 1e-12
"""Times closer than this are one time, [s]."""
MIN_DUTY = 1e-3
"""Duty below which the PWM law sends no pulse in a period, [-]."""


@dataclass(frozen=True)
class SeatTiming:
    """The seat valves' timing, [s]: delay, stroke times, least time between two commands."""

    delay: float
    opening: float
    closing: float
    dwell: float


@dataclass
class _Valves:
    """The four valves' strokes (in the parameter vector), commands and pending commands."""

    timing: SeatTiming
    vector: np.ndarray
    commanded: list[float] = field(default_factory=lambda: [0.0] * 4)
    pending: list[list[tuple[float, float]]] = field(default_factory=lambda: [[] for _ in range(4)])
    last_command: list[float] = field(default_factory=lambda: [-math.inf] * 4)
    switchings: list[int] = field(default_factory=lambda: [0] * 4)
    history: list[tuple[float, tuple[float, ...]]] = field(default_factory=list)

    def opening(self, i: int, t: float) -> float:
        from sehb_cli.physics.hydraulics import seat_valve_opening

        v = self.vector
        return seat_valve_opening(
            t,
            v[core.SEAT_START[i]],
            v[core.SEAT_FROM[i]],
            v[core.SEAT_TARGET[i]],
            self.timing.opening,
            self.timing.closing,
        )

    def command(self, t: float, targets: tuple[float, ...]) -> None:
        self.history.append((t, targets))
        for i, target in enumerate(targets):
            if target != self.commanded[i]:
                self.commanded[i] = target
                self.switchings[i] += 1
                self.last_command[i] = t
                self.pending[i].append((t + self.timing.delay, target))
        self.apply(t)

    def apply(self, t: float) -> None:
        """Start the strokes whose delay has run out by ``t``."""
        v = self.vector
        for i in range(4):
            while self.pending[i] and self.pending[i][0][0] <= t + TIME_TOLERANCE:
                start, target = self.pending[i].pop(0)
                x = self.opening(i, start)
                v[core.SEAT_START[i]] = start
                v[core.SEAT_FROM[i]] = x
                v[core.SEAT_TARGET[i]] = target

    def next_time(self, t: float) -> float:
        """The next stroke start or stroke end after ``t``."""
        v = self.vector
        times = [math.inf]
        for i in range(4):
            if self.pending[i]:
                times.append(self.pending[i][0][0])
            start, x0 = v[core.SEAT_START[i]], v[core.SEAT_FROM[i]]
            if v[core.SEAT_TARGET[i]] > 0.5:
                end = start + (1.0 - x0) * self.timing.opening
            else:
                end = start + x0 * self.timing.closing
            times.append(end)
        later = [s for s in times if s > t + TIME_TOLERANCE]
        return min(later) if later else math.inf

    def free_after(self) -> float:
        """The earliest time every valve may be commanded again."""
        return max(self.last_command) + self.timing.dwell


class ThreeLevel:
    """Hold, build, release on the force error with a deadband and hysteresis ([controller])."""

    name = "three-level"

    def __init__(self, reference: float, deadband: float, hysteresis: float, fast: float):
        self.on = deadband * reference
        self.off = (deadband - hysteresis) * reference
        self.fast_on = fast * reference
        self.fast_off = (fast - hysteresis) * reference
        self.mode = HOLD

    def thresholds(self) -> tuple[float, float]:
        """(upper, lower): the error rising above upper or falling below lower is an event."""
        return {
            HOLD: (self.on, -self.on),
            BUILD: (NO_EVENT, self.off),
            RELEASE: (-self.off, -self.fast_on),
            FAST_RELEASE: (-self.fast_off, -NO_EVENT),
        }[self.mode]

    def _level(self, error: float) -> int:
        """The mode an error calls for from hold (no hysteresis)."""
        if error > self.on:
            return BUILD
        if error < -self.fast_on:
            return FAST_RELEASE
        return RELEASE if error < -self.on else HOLD

    def decide(self, t: float, error: float, command: float, fired: int) -> int:
        """The mode after the error ``error`` [N]; ``fired`` 1 (-1) where the upper (lower)
        threshold's event stopped the segment (its side is then taken as crossed). One mode per
        crossing, or further where the error already calls for it."""
        upper, lower = self.thresholds()
        above = fired == 1 or error > upper
        below = fired == -1 or error < lower
        if not (above or below):
            return self.mode
        level = self._level(error)
        if above:
            return max(self.mode + 1, level)
        return min(self.mode - 1, level)

    def next_time(self, t: float) -> float:
        return math.inf


class Pwm:
    """A pulse per period, its duty |u| from the P controller's output u ([controller])."""

    name = "pwm"

    def __init__(self, frequency: float, t0: float, quiet: float = 0.0):
        self.period = 1.0 / frequency
        self.t0 = t0
        self.quiet = quiet
        self.mode = HOLD
        self.pulse = HOLD
        self.pulse_end = -math.inf
        self.period_start = -math.inf

    def thresholds(self) -> tuple[float, float]:
        return NO_EVENT, -NO_EVENT

    def _period(self, t: float) -> float:
        return self.t0 + math.floor((t - self.t0) / self.period + 1e-9) * self.period

    def decide(self, t: float, error: float, command: float, fired: int) -> int:
        """The pulse of the period holding ``t``, sampled at the period's first call (the P
        controller's output ``command`` there); hold once the pulse has ended. A full duty holds
        its pair open into the next period (no closing and reopening at the period's edge)."""
        start = self._period(t)
        if start > self.period_start + TIME_TOLERANCE:  # a new period: sample the duty
            self.period_start = start
            duty = min(abs(command), 1.0)
            if abs(error) < self.quiet:  # the error within the law's dead zone: no pulse
                duty = 0.0
            self.pulse = HOLD if duty < MIN_DUTY else BUILD if command > 0 else RELEASE
            self.pulse_end = start + duty * self.period
        if t < self.pulse_end - TIME_TOLERANCE or self.pulse_end >= start + self.period - TIME_TOLERANCE:
            return self.pulse
        return HOLD

    def next_time(self, t: float) -> float:
        nxt = self.period_start + self.period
        return self.pulse_end if t < self.pulse_end - TIME_TOLERANCE else nxt


def law_of(spec: Any, reference: float, t0: float) -> ThreeLevel | Pwm:
    """The spec's switching law ([controller] switching_law) for a reference [N]."""
    c = spec.controller
    if c.switching_law == "pwm":
        return Pwm(c.pwm_frequency, t0, c.pwm_deadband * reference)
    return ThreeLevel(reference, c.deadband, c.hysteresis, c.fast_error)


def timing_of(spec: Any) -> SeatTiming:
    """The seat valves' timing of the spec ([valve])."""
    v = spec.valve
    return SeatTiming(
        v.seat_delay, v.seat_opening_time, v.seat_closing_time, 1.0 / (2.0 * v.max_switching_frequency)
    )


def law_parameter(spec: Any) -> str:
    """The [controller] field that sets how often the spec's law switches."""
    return "pwm_frequency" if spec.controller.switching_law == "pwm" else "deadband and hysteresis"


def with_events(problem: CompiledProblem, stop: bool) -> CompiledProblem:
    """The model's problem with the switching law's events (terminal, rising) after its own, and
    time in its rates (the seats' strokes)."""
    own = problem.n_events
    return CompiledProblem(
        rhs=problem.rhs,
        sparsity=problem.sparsity,
        scale=problem.scale,
        events=(core.switching_stop_events if stop else core.switching_step_events).address,
        n_events=own + 2,
        directions=(*problem.directions, 1, 1),
        terminal=(*problem.terminal, True, True),
        autonomous=False,
    )


@dataclass
class HybridResult:
    """A switching run: states on the grid, the signals along them, events, counts and costs."""

    t: np.ndarray
    y: np.ndarray
    signals: np.ndarray
    y_end: np.ndarray
    end_signals: np.ndarray
    t_end: float
    t_events: np.ndarray
    stopped: bool
    switchings: dict[str, int]
    commands: list[tuple[float, tuple[float, ...]]]
    segments: int
    stats: dict[str, Any]


def integrate(
    problem: CompiledProblem,
    t_span: tuple[float, float],
    y0: np.ndarray,
    vector: np.ndarray,
    grid: np.ndarray,
    law: ThreeLevel | Pwm,
    timing: SeatTiming,
    *,
    stop: bool = False,
    rtol: float = 1e-5,
    atol: np.ndarray | None = None,
    max_step: float = math.inf,
) -> HybridResult:
    """Integrate the brake (``stop``: on its vehicle) with the seat valves switched by ``law``
    from ``t_span[0]`` to ``t_span[1]`` (or the stop's end event); ``problem`` is the model's own
    (its events first, :func:`with_events` adds the law's)."""
    full = with_events(problem, stop)
    own = problem.n_events
    t0, t1 = float(t_span[0]), float(t_span[1])
    vector = np.array(vector, dtype=float)
    valves = _Valves(timing, vector)
    n = len(y0)
    n_sig = core.N_STOP_SIGNALS if stop else core.N_SIGNALS
    series = core.stop_series if stop else core.brake_series
    y = np.array(y0, dtype=float)
    out_y = np.full((len(grid), n), np.nan)
    out_sig = np.full((len(grid), n_sig), np.nan)
    t_events = np.full(own, np.nan)
    segments = 0
    next_row = 0
    t = t0
    fired = 0
    stopped = False
    sig_now = np.empty((1, n_sig))
    work = {"steps": 0, "rejected": 0, "rhs_evaluations": 0, "jacobians": 0}
    start_clock = time.perf_counter()
    while True:
        # the law at t: its decision, the valves' commands (held until a valve is free again)
        series(np.array([t]), y[None], vector, np.empty((1, n)), sig_now)
        error = vector[core.REFERENCE] - sig_now[0, 0]
        command = sig_now[0, 8]
        if t >= valves.free_after() - TIME_TOLERANCE:
            mode = law.decide(t, error, command, fired)
            if mode != law.mode:
                law.mode = mode
                valves.command(t, TARGETS[mode])
        elif isinstance(law, Pwm):
            law.decide(t, error, command, fired)  # the period's sample; its pulse waits for the valves
        valves.apply(t)
        if stopped or t >= t1 - TIME_TOLERANCE:
            break
        waiting = t < valves.free_after() - TIME_TOLERANCE
        upper, lower = law.thresholds()
        if waiting:
            upper, lower = NO_EVENT, -NO_EVENT  # no decision before the valves are free
        vector[core.SWITCH_UPPER] = upper
        vector[core.SWITCH_LOWER] = lower
        t_next = min(t1, valves.next_time(t), law.next_time(t))
        if waiting:
            t_next = min(t_next, valves.free_after())
        rows = grid[next_row:]
        seg_grid = rows[: int(np.searchsorted(rows, t_next * (1 + 1e-15), side="right"))]
        r = compiled.solve(full, (t, t_next), y, vector, seg_grid, rtol=rtol, atol=atol, max_step=max_step)
        if not r.success:
            raise IntegrationError(f"integration of the switching valves failed (rodas4): {r.message}")
        segments += 1
        for key, value in zip(work, (r.nsteps, r.nrejected, r.nfev, r.njev), strict=True):
            work[key] += int(value)
        k = int(np.sum(~np.isnan(r.y[:, 0]))) if len(seg_grid) else 0
        if k:  # the grid points the segment reached (a prefix), with the segment's strokes
            out_y[next_row : next_row + k] = r.y[:k]
            sig = np.empty((k, n_sig))
            series(seg_grid[:k], np.ascontiguousarray(r.y[:k]), vector, np.empty((k, n)), sig)
            out_sig[next_row : next_row + k] = sig
            next_row += k
        for i in range(own):
            if not math.isnan(r.t_events[i]) and math.isnan(t_events[i]):
                t_events[i] = r.t_events[i]
        fired = 0
        if r.status == 1:
            if not math.isnan(r.t_events[own]):
                fired = 1
            elif not math.isnan(r.t_events[own + 1]):
                fired = -1
            elif stop:
                stopped = True
        t = float(r.t_end)
        y = np.array(r.y_end)
    keep = ~np.isnan(out_y[:, 0])
    stats = {**work, "segments": segments, "wall_time": time.perf_counter() - start_clock}
    end_sig = np.empty((1, n_sig))
    series(np.array([t]), y[None], vector, np.empty((1, n)), end_sig)
    return HybridResult(
        grid[keep],
        out_y[keep],
        out_sig[keep],
        y,
        end_sig[0],
        t,
        t_events,
        stopped,
        dict(zip(core.SEATS, valves.switchings, strict=True)),
        valves.history,
        segments,
        stats,
    )


def switching_metrics(switchings: dict[str, int]) -> dict[str, Any]:
    """The switchings of a run for its metrics: per valve, and the most of one valve [-]."""
    return {"switchings": dict(switchings), "switchings_max": int(max(switchings.values()))}


def life_check(spec: Any, metrics: dict[str, Any], stops: float) -> Check:
    """The valves' life: the most switchings of one valve in a stop from max speed, times the
    stops they must last ([requirements] valve_life_stops), within [valve] rated_switchings."""
    per_stop = metrics["switchings_max"]
    worst = max(metrics["switchings"], key=lambda k: metrics["switchings"][k])
    needed = per_stop * stops
    rated = spec.valve.rated_switchings
    hint = ""
    if needed > rated:
        hint = (
            f"valve {worst} switches {per_stop} times a stop, {needed:.3g} over {stops:.3g} stops: "
            f"widen [controller] {law_parameter(spec)} (fewer switchings), or fit valves rated for more"
            if spec.controller.switching_law == "three-level"
            else f"valve {worst} switches {per_stop} times a stop, {needed:.3g} over {stops:.3g} stops: "
            f"lower [controller] {law_parameter(spec)} or widen pwm_deadband (fewer pulses), or fit "
            "valves rated for more"
        )
    return Check.of(
        "valve_life",
        needed,
        "<=",
        rated,
        "1",
        f"Switchings of the busiest seat valve ({worst}: {per_stop} a stop) over the required stops",
        "valve.rated_switchings, requirements.valve_life_stops",
        hint,
    )


def ripple_limit(spec: Any) -> tuple[float, str, str] | None:
    """The hold's hunting limit for the spec's law (:func:`sehb_cli.verdicts.hold_checks`): a law
    with a dead zone steps the force within it, 2 x its deadband peak-to-peak by design (the
    three-level law's ``deadband``, the PWM law's ``pwm_deadband``); a PWM law without one none of
    its own (the steady definition, :data:`sehb_cli.verdicts.OSCILLATION_THRESHOLD`)."""
    from sehb_cli.verdicts import OSCILLATION_THRESHOLD

    c = spec.controller
    if c.switching_law == "three-level":
        band, name, law = c.deadband, "controller.deadband", "three-level law's band"
    elif c.pwm_deadband > 0:
        band, name, law = c.pwm_deadband, "controller.pwm_deadband", "PWM law's dead zone"
    else:
        return None
    return max(2.0 * band, OSCILLATION_THRESHOLD), name, f" (within the {law}, 2 x {name.split('.')[1]})"
