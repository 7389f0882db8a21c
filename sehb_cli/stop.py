"""Stop engine: a whole braking manoeuvre, from the brake command at speed to standstill.

``stop(spec, options)`` couples the nonlinear brake (:mod:`sehb_cli.model.brake`) to the
longitudinal dynamics of one disc's mass share (:mod:`sehb_cli.model.vehicle`) and integrates the
stop with RODAS4. The superior control unit of [PTMC07] Sec. 2 turns the design deceleration into
a supporting-force reference (Eq. 7, 8, 2: :func:`sehb_cli.sizing.support_force_demand`) after a
configurable delay. The friction coefficient follows the spec's model as speed and pad pressure
change.

Beside it, the same stop with a conventional calliper that holds the normal force (no
self-energisation, no force feedback), for each of several friction cases: its retardation moves
with mu, the SEHB's should not. No I/O, no printing.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from sehb_cli import verdicts
from sehb_cli.errors import IntegrationError, ValidityError
from sehb_cli.model import core
from sehb_cli.model.brake import INDEX
from sehb_cli.model.brake import initial_state as brake_initial_state
from sehb_cli.model.parameters import BrakeParameters
from sehb_cli.model.vehicle import (
    DISC,
    DISTANCE,
    ENERGY,
    SPEED,
    STOP_SPEED,
    StopModel,
    Vehicle,
)
from sehb_cli.ode import Event, compiled, solve
from sehb_cli.physics import brake
from sehb_cli.physics.brake import GRAVITY
from sehb_cli.resolved import Design
from sehb_cli.simulate import StepOptions as _StepOptions
from sehb_cli.simulate import step_parameters
from sehb_cli.sizing import Check, deceleration, friction_model, support_force_demand
from sehb_cli.spec import Spec

BUILD_UP_LEVELS = (0.1, 0.9)
"""Fractions of the commanded braking force that bound the build-up time t_b (EN 14531-1 manner:
t_e = t_a + t_b / 2, t_a from the command to the first level, t_b between the levels)."""
SAMPLE_BUILD_UP = 1e-3
"""Sampling over the first second of braking (force build-up), [s]."""
RIPPLE_DELAY = verdicts.HOLD_DELAY
"""The force deviation is measured from this long after the 90 % force on (past the build-up's
overshoot), [s]."""
SAMPLE_BRAKING = 1e-2
"""Sampling after the first second, [s]."""
DEFAULT_RTOL = 1e-4
"""Relative tolerance of a stop: measured against 1e-5, the stopping distance moves by 0.03 m
(metro car, stable) and 0.2 m of 452 m (prototype at mu 0.3, hunting), at a ninth and four fifths
of the time."""
TIME_RESERVE = 2.0
"""The integration runs to this many times the stop at the design deceleration (plus 5 s) before
a vehicle that has not stopped counts as not stopping, [-]."""


@dataclass(frozen=True)
class StopOptions:
    """What to stop. Speeds in m/s, times in s (SI)."""

    speed: float | None = None
    delay: float = 0.0
    gain: float | None = None
    friction: Literal["constant", "state-dependent"] | None = None
    mu: float | None = None
    direction: Literal["forward", "reverse"] = "forward"
    rtol: float = DEFAULT_RTOL
    compare: bool = True
    faults: tuple[str, ...] = ()  # "KIND:component@start=magnitude" (sehb_cli.faults.parse)

    def validate(self) -> None:
        """Raise ValidityError with the option name when a value cannot be stopped from, or lies
        outside the plausible range of :mod:`sehb_cli.limits` (bounded work, no numerical failure)."""
        from sehb_cli.limits import DELAY_MAX, GAIN_MAX, GAIN_MIN, MAX_SPEED

        if self.speed is not None and not STOP_SPEED < self.speed <= MAX_SPEED:
            raise ValidityError(
                f"--speed: {self.speed * 3.6:.4g} km/h; expected a speed above {STOP_SPEED * 3.6:.2g} km/h "
                f"and up to {MAX_SPEED * 3.6:.0f} km/h such as '120 km/h'",
                field="--speed",
            )
        if not 0 <= self.delay <= DELAY_MAX:
            raise ValidityError(
                f"--delay: {self.delay:.4g} s; expected a time from 0 to {DELAY_MAX:g} s such as '0.2 s'",
                field="--delay",
            )
        if self.gain is not None and not GAIN_MIN <= self.gain <= GAIN_MAX:
            raise ValidityError(
                f"--gain: {self.gain:.4g} 1/N; expected a gain from {GAIN_MIN:g} to {GAIN_MAX:g} 1/N "
                "such as 0.9e-3",
                field="--gain",
            )
        if self.mu is not None and not 0 < self.mu <= 1:
            raise ValidityError(
                f"--mu: {self.mu:.4g}; expected a friction coefficient in (0, 1]", field="--mu"
            )
        if not 0 < self.rtol < 1:
            raise ValidityError(
                f"--rtol: {self.rtol:.4g}; expected a value between 0 and 1 such as 1e-5", field="--rtol"
            )


@dataclass(frozen=True)
class StopSetup:
    """Everything a stop integrates from, derived once from a resolved spec and the options."""

    spec: Spec
    params: BrakeParameters
    vehicle: Vehicle
    speed: float  # at the command, [m/s]
    delay: float  # [s]
    reference: float  # supporting-force reference, [N]
    friction_target: float  # the friction force the reference stands for, F_ref i_L [N]
    deceleration: float  # design deceleration, [m/s^2]
    t_end: float  # integration limit from the command, [s]
    disc_profile: np.ndarray | None = None  # the disc's temperatures at the command [K]; None: uniform


def setup(spec: Spec | Design, options: StopOptions) -> StopSetup:
    """The brake and vehicle parameters of a stop (spec resolved, reference from the sizing)."""
    options.validate()
    spec = Design.of(spec).spec
    reference = support_force_demand(spec)
    speed = spec.vehicle.max_speed if options.speed is None else options.speed
    params = step_parameters(
        spec,
        _StepOptions(
            step=reference,
            gain=options.gain,
            friction=options.friction,
            mu=options.mu,
            speed=speed,
            direction=options.direction,
        ),
    )
    veh = spec.vehicle
    vehicle = Vehicle(
        mass_per_disc=veh.mass / veh.discs,
        rotary_inertia_factor=veh.rotary_inertia_factor,
        slope=spec.requirements.slope,
        wheel_diameter=spec.wheel.diameter_new,
        friction_radius=spec.disc.friction_radius,
    )
    d, _ = deceleration(spec)
    t_end = options.delay + TIME_RESERVE * speed / d + 5.0
    return StopSetup(
        spec, params, vehicle, speed, options.delay, reference, reference * spec.calliper.ratio, d, t_end
    )


def _coast(s: StopSetup) -> tuple[float, float]:
    """Speed and distance at the end of the delay: the brake released, the gradient accelerating
    k_r m dv/dt = m g s (closed form of the vehicle equation with F_brake = 0)."""
    acc = GRAVITY * s.vehicle.slope / s.vehicle.rotary_inertia_factor
    return s.speed + acc * s.delay, s.speed * s.delay + 0.5 * acc * s.delay**2


def initial_state(s: StopSetup) -> np.ndarray:
    """The released brake at rest (as for a step), the vehicle at the speed after the delay, the
    disc at its initial temperature throughout (or at ``disc_profile``)."""
    brake_state = brake_initial_state(s.params)
    v, x = _coast(s)
    cells = int(s.params.disc_cells)
    if s.disc_profile is not None:
        disc = np.asarray(s.disc_profile, dtype=float)
        if disc.shape != (cells,):
            raise ValueError(f"disc_profile: {disc.shape[0]} temperatures for a disc of {cells}")
    else:
        disc = np.full(cells, float(s.params.initial_temperature))
    tail = np.concatenate([[v, x, 0.0], disc])
    tail = np.broadcast_to(tail, (*brake_state.shape[:-1], len(tail)))
    return np.concatenate([brake_state, tail], axis=-1)


def sample_grid(t0: float, t1: float) -> np.ndarray:
    """Output times: dense over the first second of braking, coarser after."""
    dense_end = min(t0 + 1.0, t1)
    dense = np.linspace(t0, dense_end, int(round((dense_end - t0) / SAMPLE_BUILD_UP)) + 1)
    if dense_end >= t1:
        return dense
    n = max(int(math.ceil((t1 - dense_end) / SAMPLE_BRAKING)), 1)
    return np.concatenate([dense, np.linspace(dense_end, t1, n + 1)[1:]])


@dataclass
class StopRun:
    """One simulated stop: samples from the command (t = 0), signals, metrics and checks."""

    t: np.ndarray
    states: np.ndarray
    signals: dict[str, np.ndarray]
    metrics: dict[str, Any]
    integrator: dict[str, Any] = field(default_factory=dict)

    @property
    def speed(self) -> np.ndarray:
        return self.states[:, SPEED]

    @property
    def distance(self) -> np.ndarray:
        return self.states[:, DISTANCE]

    def table(self) -> dict[str, np.ndarray]:
        columns = {"t": self.t}
        names = core.stop_states(self.states.shape[1] - DISC)
        columns.update({name: self.states[:, i] for i, name in enumerate(names)})
        columns.update({k: np.broadcast_to(v, self.t.shape) for k, v in self.signals.items()})
        return columns

    def units(self) -> dict[str, str]:
        """SI units of the columns of :meth:`table` (the CSV header)."""
        from sehb_cli.model.columns import CSV_UNITS

        return CSV_UNITS


def _crossing(t: np.ndarray, x: np.ndarray, level: float, rising: bool = True) -> float | None:
    """First time x reaches level (linear between samples), or None."""
    hit = np.nonzero(x >= level if rising else x <= level)[0]
    if len(hit) == 0:
        return None
    i = hit[0]
    if i == 0:
        return float(t[0])
    return float(t[i - 1] + (level - x[i - 1]) / (x[i] - x[i - 1]) * (t[i] - t[i - 1]))


def stop_metrics(
    s: StopSetup, t: np.ndarray, y: np.ndarray, signals: dict[str, np.ndarray]
) -> dict[str, Any]:
    """Metrics of one stop (times from the brake command; SI)."""
    speed = y[:, SPEED]
    friction = signals["friction_force"]
    support = signals["support_force"]
    t_stop = _crossing(t, -speed, -STOP_SPEED * (1.0 + 1e-6))  # the terminal event ends on v_stop
    t10 = _crossing(t, friction, BUILD_UP_LEVELS[0] * s.friction_target)
    t90 = _crossing(t, friction, BUILD_UP_LEVELS[1] * s.friction_target)
    stopped = t_stop is not None
    v0, _ = _coast(s)
    braked = (t >= (t90 if t90 is not None else t[0])) & (t <= (t_stop if stopped else t[-1]))
    if not braked.any():
        braked = np.ones_like(t, bool)
    steady = braked & (t >= (t90 if t90 is not None else t[0]) + RIPPLE_DELAY)
    if not steady.any():
        steady = braked
    decel = signals["deceleration"]
    distance = energy = None
    if t_stop is not None:
        distance = float(np.interp(t_stop, t, y[:, DISTANCE]))
        # the last v_stop in closed form at the deceleration of the last sample braked
        d_end = float(decel[braked][-1])
        distance += STOP_SPEED**2 / (2.0 * d_end) if d_end > 0 else 0.0
        energy = float(np.interp(t_stop, t, y[:, ENERGY]))
    t_e = (t10 + (t90 - t10) / 2.0) if (t10 is not None and t90 is not None) else None
    mean_decel = None
    if stopped and t90 is not None and t_stop is not None and t_stop > t90:
        mean_decel = float((np.interp(t90, t, speed) - STOP_SPEED) / (t_stop - t90))
    veh = s.vehicle
    # the hold: from the build-up's end (90 % + RIPPLE_DELAY) to standstill (or the end of the run)
    hold_from = float(t[steady][0])
    hold_to = float(t_stop if stopped else t[-1])
    hold = {
        **verdicts.stroke_metrics(
            t,
            y[:, INDEX["x_support"]],
            float(s.params.stroke_a),
            float(s.params.stroke_b),
            hold_from,
            hold_to,
        ),
        **verdicts.hunting(t, [support, signals["support_force_total"]], s.reference, hold_from, hold_to),
        **verdicts.end_stop_force(t, signals["support_stop_force"], hold_from, hold_to),
        "hold_from": hold_from,
        "hold_to": hold_to,
    }
    return {
        "initial_speed": s.speed,
        "delay": s.delay,
        "stopped": stopped,
        "stopping_time": t_stop,
        "stopping_distance": distance,
        "delay_time_t_a": t10,
        "build_up_time_t_b": (t90 - t10) if (t10 is not None and t90 is not None) else None,
        "equivalent_response_time": t_e,
        "mean_deceleration": mean_decel,
        "peak_deceleration": float(decel.max()),
        "design_deceleration": s.deceleration,
        "peak_adhesion_demand": float(brake.adhesion_demand(float(decel.max()), veh.slope)),
        "mu_min": float(signals["mu"][braked].min()),
        "mu_max": float(signals["mu"][braked].max()),
        "mu_mean": float(signals["mu"][braked].mean()),
        "pad_pressure_min": float(signals["pad_pressure"][braked].min()),
        "pad_pressure_max": float(signals["pad_pressure"][braked].max()),
        "initial_sliding_speed": float(v0 * veh.lever),
        "energy_per_disc": energy,
        "peak_power_per_disc": float(signals["friction_power"].max()),
        "support_force_reference": s.reference,
        "force_deviation_max": float(np.max(np.abs(support[steady] / s.reference - 1.0))),
        "braking_force_deviation_max": float(
            np.max(np.abs(signals["support_force_total"][steady] / s.reference - 1.0))
        ),
        "friction_force_mean": float(friction[braked].mean()),
        "support_force_mean": float(support[braked].mean()),
        "support_seal_force_mean": float(signals["support_seal_force"][braked].mean()),
        "support_spring_force_mean": float(signals["support_spring_force"][braked].mean()),
        "support_stop_force_mean": float(signals["support_stop_force"][braked].mean()),
        "peak_support_pressure": float(max(y[:, INDEX["p_a"]].max(), y[:, INDEX["p_b"]].max())),
        **hold,
        **thermal_metrics(t, y, signals, t_stop, float(s.params.heat_partition)),
    }


def _integral(t: np.ndarray, x: np.ndarray) -> float:
    """Trapezoidal integral of samples x over t."""
    return float(np.sum(0.5 * (x[1:] + x[:-1]) * np.diff(t)))


def thermal_metrics(
    t: np.ndarray, y: np.ndarray, signals: dict[str, np.ndarray], t_stop: float | None, partition: float
) -> dict[str, Any]:
    """Disc temperatures of a stop, [K]: peaks over the run, and at standstill (or the end).

    The friction surface's peak is taken on the samples (1 ms over the first second, 10 ms after:
    it moves by far less than 1e-3 K between them at its maximum); the heat into the disc is
    gamma E from the energy state, the heat to the air integrated from the samples."""
    end = t_stop if t_stop is not None else float(t[-1])
    mean = signals["disc_mean_temperature"]
    surface = signals["disc_surface_temperature"]
    return {
        "peak_disc_temperature": float(surface.max()),
        "peak_disc_bulk_temperature": float(signals["disc_bulk_temperature"].max()),
        "final_disc_temperature": float(np.interp(end, t, mean)),
        "final_disc_surface_temperature": float(np.interp(end, t, surface)),
        "initial_disc_temperature": float(mean[0]),
        "disc_heat": partition * float(y[-1, ENERGY] - y[0, ENERGY]),
        "disc_cooling_heat": _integral(t, signals["disc_cooling"]),
        "fade_min": float(signals["fade"].min()),
        "peak_disc_surface_rise": float(surface.max() - surface[0]),
    }


def _coast_samples(s: StopSetup, y0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The delay: brake released, vehicle coasting (closed form), sampled from the command."""
    tc = np.linspace(0.0, s.delay, max(int(round(s.delay / SAMPLE_BUILD_UP)), 1), endpoint=False)
    coast = np.repeat(y0[None], len(tc), axis=0)
    acc = GRAVITY * s.vehicle.slope / s.vehicle.rotary_inertia_factor
    coast[:, SPEED] = s.speed + acc * tc
    coast[:, DISTANCE] = s.speed * tc + 0.5 * acc * tc**2
    return tc, coast


def _trim(grid: np.ndarray, ys: np.ndarray, t_last: float) -> tuple[np.ndarray, np.ndarray]:
    """The samples up to the end of the integration, and the state at that end as the last one."""
    keep = grid < t_last
    return np.append(grid[keep], t_last), ys[keep]


def _run_switching(s: StopSetup, rtol: float) -> StopRun:
    """:func:`run` for the four seat valves ([valve] kind '2/2 switching'): the hybrid integration
    of :mod:`sehb_cli.switching`, its switchings per valve in the metrics."""
    from sehb_cli import switching

    model = StopModel(s.params, s.vehicle)
    y0 = initial_state(s)
    grid = sample_grid(s.delay, s.t_end)
    law = switching.law_of(s.spec, s.reference, s.delay)
    r = switching.integrate(
        model.problem(),
        (s.delay, s.t_end),
        y0,
        model.vector,
        grid,
        law,
        switching.timing_of(s.spec),
        stop=True,
        rtol=rtol,
        atol=rtol * model.scales,
    )
    if not np.all(np.isfinite(r.y_end)):
        raise IntegrationError("integration of the stop produced a non-finite state")
    keep = r.t < r.t_end
    ts = np.append(r.t[keep], r.t_end)
    ys = np.concatenate([r.y[keep], r.y_end[None]])
    signals = {
        name: np.append(r.signals[keep, i], r.end_signals[i]) for i, name in enumerate(core.STOP_SIGNALS)
    }
    if s.delay > 0:
        tc, coast = _coast_samples(s, y0)
        coast_signals = model.signals(0.0, coast)
        ts, ys = np.concatenate([tc, ts]), np.concatenate([coast, ys])
        signals = {k: np.concatenate([coast_signals[k], v]) for k, v in signals.items()}
    metrics = stop_metrics(s, ts, ys, signals)
    metrics.update(switching.switching_metrics(r.switchings))
    stats = {"method": "rodas4 (switching segments)", **r.stats, "rtol": rtol}
    return StopRun(ts, ys, signals, metrics, stats)


def run(s: StopSetup, rtol: float = DEFAULT_RTOL) -> StopRun:
    """Integrate one stop from the end of the delay to v_stop; samples from the command on."""
    if s.spec.valve.kind == "2/2 switching":
        return _run_switching(s, rtol)
    model = StopModel(s.params, s.vehicle)
    y0 = initial_state(s)
    grid = sample_grid(s.delay, s.t_end)
    start = time.perf_counter()
    result = compiled.solve(
        model.problem(), (s.delay, s.t_end), y0, model.vector, grid, rtol=rtol, atol=rtol * model.scales
    )
    wall = time.perf_counter() - start
    if not result.success or not np.all(np.isfinite(result.y_end)):
        raise IntegrationError(f"integration of the stop failed (rodas4): {result.message}")
    ts, ys = _trim(grid, result.y, float(result.t_end))
    ys = np.concatenate([ys, result.y_end[None]])
    if s.delay > 0:
        tc, coast = _coast_samples(s, y0)
        ts, ys = np.concatenate([tc, ts]), np.concatenate([coast, ys])
    signals = model.signals(0.0, ys)
    if not np.all(np.isfinite(ys)):
        raise IntegrationError("integration of the stop produced a non-finite state")
    metrics = stop_metrics(s, ts, ys, signals)
    stats = {
        "method": "rodas4",
        "steps": result.nsteps,
        "rejected": result.nrejected,
        "rhs_evaluations": result.nfev,
        "jacobians": result.njev,
        "wall_time": wall,
        "rtol": rtol,
    }
    return StopRun(ts, ys, signals, metrics, stats)


def run_batch(setups: list[StopSetup], rtol: float = DEFAULT_RTOL) -> list[dict[str, Any]]:
    """The metrics of one stop per setup, each its own compiled integration, in parallel.

    Members may differ in any numeric brake parameter and in the vehicle (mass share, slope,
    speed); they must share the command delay.
    """
    t0 = setups[0].delay
    if any(s.spec.valve.kind == "2/2 switching" for s in setups):
        return [run(s, rtol).metrics for s in setups]  # each its own hybrid integration
    if any(s.delay != t0 for s in setups):
        raise ValidityError("a batch of stops needs one command delay")
    models = [StopModel(s.params, s.vehicle) for s in setups]
    if any(m.cells != models[0].cells for m in models):
        raise ValidityError("a batch of stops needs one disc model and grid ([thermal] model, cells)")
    y0 = np.stack([initial_state(s) for s in setups])
    t_end = np.array([s.t_end for s in setups])
    grid = sample_grid(t0, float(t_end.max()))
    vectors = np.stack([m.vector for m in models])
    result = compiled.solve(
        models[0].problem(), (t0, t_end), y0, vectors, grid, rtol=rtol, atol=rtol * models[0].scales
    )
    if not result.success:
        raise IntegrationError(f"integration of the stops failed (rodas4 batch): {result.message}")
    out = []
    for i, (s, model) in enumerate(zip(setups, models, strict=True)):
        ts, ys = _trim(grid, result.y[i], float(result.t_end[i]))
        ys = np.concatenate([ys, result.y_end[i][None]])
        out.append(stop_metrics(s, ts, ys, model.signals(0.0, ys)))
    return out


# --- the hold at standstill --------------------------------------------------------------------

HOLD_TIME = 60.0
"""How long the vehicle is held at standstill after the stop, [s]."""


def standstill(
    s: StopSetup, y_stop: np.ndarray, rtol: float = DEFAULT_RTOL, duration: float = HOLD_TIME
) -> dict[str, Any]:
    """The hold after a stop: the vehicle at rest on its down-gradient, the brake alone from its
    state at v_stop, for ``duration`` (SI).

    The SEHB needs sliding to pressurise: at rest the pads' static friction carries only what holds
    the vehicle, F = m g s / (2 r_f / d_wheel) per disc ([PTMC07] Eq. 7 and 8 at dv/dt = 0), up to
    their capacity 2 mu F_N; the supporting cylinder carries that force's F / i_L, the controller
    keeps the reference (the paper says nothing of the hold). Reported: the normal force and the
    capacity at v = 0 and at the end, and from when the capacity falls below what holds the vehicle
    (it would roll: not modelled further)."""
    from sehb_cli.model.brake import SCALES, BrakeModel

    veh = s.vehicle
    needed = float(veh.mass_per_disc * GRAVITY * veh.slope / veh.lever)
    params = dataclasses.replace(s.params, sliding_speed=0.0, hold_friction_force=max(needed, 0.0))
    model = BrakeModel(params)
    grid = np.linspace(0.0, duration, int(duration * 10) + 1)
    y0 = np.asarray(y_stop[: core.N_STATES], dtype=float)
    result = compiled.solve(
        model.problem(events=False), (0.0, duration), y0, model.vector, grid, rtol=rtol, atol=rtol * SCALES
    )
    if not result.success or not np.all(np.isfinite(result.y_end)):
        raise IntegrationError(f"integration of the hold at standstill failed (rodas4): {result.message}")
    signals = model.signals(0.0, result.y)
    capacity = 2.0 * signals["mu"] * signals["normal_force"]
    short = np.nonzero(capacity < needed)[0]
    return {
        "hold_time": duration,
        "valve_leakage": float(s.params.valve_leakage),
        "friction_force_needed": needed,
        "normal_force_at_stop": float(signals["normal_force"][0]),
        "capacity_at_stop": float(capacity[0]),
        "normal_force_after_hold": float(signals["normal_force"][-1]),
        "capacity_after_hold": float(capacity[-1]),
        "holds": bool(len(short) == 0),
        "rolls_from": float(grid[short[0]]) if len(short) else None,
        "hp_pressure_after_hold": float(result.y[-1, INDEX["p_hp"]]),
        "support_position_after_hold": float(result.y[-1, INDEX["x_support"]]),
    }


# --- the conventional calliper -----------------------------------------------------------------


def conventional(s: StopSetup, build_up: tuple[np.ndarray, np.ndarray], mu: float | None) -> dict[str, Any]:
    """The same stop with a calliper that holds the normal force: F_brake = 2 mu F_N(t).

    F_N is set, as the sizing sets it (Eq. 10 with mu_min), for the design friction force:
    F_N = F_brake,target / (2 mu_min); it builds up as the SEHB's supporting force does
    (``build_up``: times and the fraction of the reference reached), so the two stops differ in
    the friction alone. ``mu`` is a constant, or None for the spec's state-dependent model.
    """
    veh = s.vehicle
    model = friction_model(s.spec)
    normal_target = s.friction_target / (2.0 * s.spec.friction.mu_min)
    tb, fraction = build_up
    pad_area = s.params.pad_area

    def friction_force(t: float, v: float) -> tuple[float, float]:
        normal = normal_target * float(np.interp(t, tb, fraction, left=0.0, right=1.0))
        if mu is not None:
            coefficient = mu
        else:
            coefficient = float(model.mu(normal / pad_area, v * veh.lever))
        return 2.0 * coefficient * normal, coefficient

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        v = float(y[0])
        force, _ = friction_force(t, v)
        acc = (veh.mass_per_disc * GRAVITY * veh.slope - force * veh.lever) / (
            veh.rotary_inertia_factor * veh.mass_per_disc
        )  # [PTMC07] Eq. 7 and 8, as in the SEHB stop
        return np.array([acc, v]) * min(max(v / STOP_SPEED, 0.0), 1.0)

    v0, x0 = _coast(s)
    result = solve(
        rhs,
        (s.delay, s.t_end),
        np.array([v0, x0]),
        method="dopri5",
        rtol=1e-8,
        atol=np.array([1e-6, 1e-5]),
        max_step=0.05,
        events=[Event("stop", lambda t, y: float(y[0] - STOP_SPEED), terminal=True, direction=-1)],
    )
    times = result.t_events.get("stop") or []
    if not times:
        return {"stopped": False, "stopping_distance": None, "mean_deceleration": None, "mu_mean": None}
    t_stop = times[0]
    y_stop = result.sol(np.array([t_stop]))[0]
    force, coefficient = friction_force(t_stop, STOP_SPEED)
    d_end = (force * veh.lever - veh.mass_per_disc * GRAVITY * veh.slope) / (
        veh.rotary_inertia_factor * veh.mass_per_disc
    )
    ts = np.linspace(s.delay, t_stop, 400)
    ys = result.sol(ts)
    forces = np.array([friction_force(t, v) for t, v in zip(ts, ys[:, 0], strict=True)])
    full = ts >= tb[int(np.argmax(fraction >= BUILD_UP_LEVELS[1]))]  # from 90 %, as for the SEHB
    decel = (forces[:, 0] * veh.lever - veh.mass_per_disc * GRAVITY * veh.slope) / (
        veh.rotary_inertia_factor * veh.mass_per_disc
    )
    return {
        "stopped": True,
        "stopping_time": float(t_stop),
        "stopping_distance": float(y_stop[1] + (STOP_SPEED**2 / (2 * d_end) if d_end > 0 else 0.0)),
        "mean_deceleration": float(decel[full].mean()) if full.any() else float(decel.mean()),
        "mu_mean": float(forces[:, 1].mean()),
        "normal_force": normal_target,
    }


def build_up(run: StopRun, reference: float) -> tuple[np.ndarray, np.ndarray]:
    """The SEHB's force build-up as a fraction of the reference, rising to 1 and held there."""
    fraction = np.minimum(
        np.maximum.accumulate(np.maximum(run.signals["support_force"], 0.0)) / reference, 1.0
    )
    full = np.nonzero(fraction >= 1.0)[0]
    end = full[0] + 1 if len(full) else len(fraction)
    return run.t[:end], fraction[:end]


# --- the command's result ----------------------------------------------------------------------


@dataclass
class FrictionCase:
    """The SEHB stop and the conventional stop at one friction case."""

    label: str
    mu: float | None  # None: the spec's state-dependent model
    sehb: dict[str, Any]
    conventional: dict[str, Any]
    stop_metrics: dict[str, Any] = field(default_factory=dict, repr=False)  # the SEHB stop's, whole

    def to_dict(self) -> dict[str, Any]:
        return {"case": self.label, "mu": self.mu, "sehb": self.sehb, "conventional": self.conventional}


@dataclass
class RangeCase:
    """The stop's checks at one friction case of the verdict (:func:`range_cases`)."""

    label: str
    mu: float | None  # None: the spec's state-dependent model
    metrics: dict[str, Any]
    checks: list[Check]

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    def to_dict(self) -> dict[str, Any]:
        return {
            "case": self.label,
            "mu": self.mu,
            "passed": self.passed,
            "checks": [dataclasses.asdict(c) for c in self.checks],
            "metrics": self.metrics,
        }


@dataclass
class StopResult:
    options: StopOptions
    setup: StopSetup
    run: StopRun
    checks: list[Check]
    cases: list[FrictionCase]
    notices: list[str] = field(default_factory=list)
    friction_range: list[RangeCase] = field(default_factory=list)
    """The checks at each friction case of the verdict; ``checks`` is the worst of them (one case:
    empty, ``checks`` are the main stop's)."""

    @property
    def metrics(self) -> dict[str, Any]:
        return self.run.metrics

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    def spread(self, brake_kind: str) -> float | None:
        """(max - min) / min of the stopping distance over the friction cases, [-]."""
        distances = [getattr(c, brake_kind)["stopping_distance"] for c in self.cases]
        if not distances or any(d is None for d in distances):
            return None
        return (max(distances) - min(distances)) / min(distances)

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of ``sehb stop --json`` (a public contract)."""
        return {
            "metrics": self.metrics,
            "checks": [dataclasses.asdict(c) for c in self.checks],
            "passed": self.passed,
            "comparison": {
                "cases": [c.to_dict() for c in self.cases],
                "sehb_distance_spread": self.spread("sehb"),
                "conventional_distance_spread": self.spread("conventional"),
            },
            "friction_range": {
                "cases": [c.to_dict() for c in self.friction_range],
                "note": "checks is the worst of these cases per check (its case names the one that "
                "decided it); metrics is the main stop's (the spec's friction: mu_min, or its "
                "state-dependent model)",
            },
            "integrator": self.run.integrator,
            "notices": self.notices,
            "options": dataclasses.asdict(self.options),
        }


HOLD_CHECKS = ("hold_force", "hold_end_stop", "hold_hunting", "stroke_reserve")
"""The checks of the hold over a stop (:func:`sehb_cli.verdicts.hold_checks`)."""


def stop_checks(s: StopSetup, metrics: dict[str, Any], at_max_speed: bool) -> list[Check]:
    req = s.spec.requirements
    checks = []
    if at_max_speed:
        checks.append(
            Check.of(
                "stopping_distance",
                metrics["stopping_distance"],
                "<=",
                req.stopping_distance,
                "m",
                "Simulated stopping distance from max speed",
                "requirements.stopping_distance",
            )
        )
    checks.append(
        Check.of(
            "response_time",
            metrics["equivalent_response_time"],
            "<=",
            req.response_time,
            "s",
            "Equivalent response time t_a + t_b / 2 (as the sizing assumed)",
            "requirements.response_time",
        )
    )
    horizon = f"hold {metrics['hold_from']:.1f} to {metrics['hold_to']:.1f} s" + (
        "" if metrics["stopped"] else " (not stopped)"
    )
    ripple = None
    if "switchings" in metrics:
        from sehb_cli import switching

        ripple = switching.ripple_limit(s.spec)
    checks += verdicts.hold_checks(
        req,
        metrics,
        s.reference,
        horizon,
        ripple,
        # the seat valves pass nothing when closed; only the 4/3 spool leaks (valve.leakage)
        leakage=0.0 if s.spec.valve.kind == "2/2 switching" else float(s.spec.valve.leakage),
        mu_required=float(
            brake.mu_required(s.params.gear_ratio, s.params.area_a, s.params.actuator_area_bore)
        ),
    )
    if req.adhesion_limit is not None:
        checks.append(
            Check.of(
                "adhesion",
                metrics["peak_adhesion_demand"],
                "<=",
                req.adhesion_limit,
                "1",
                "Peak adhesion demand (d + s g) / g",
                "requirements.adhesion_limit",
            )
        )
    if req.max_disc_temperature is not None:
        checks.append(
            Check.of(
                "disc_temperature",
                metrics["peak_disc_temperature"],
                "<=",
                req.max_disc_temperature,
                "K",
                "Peak friction-surface temperature of the disc over the stop",
                "requirements.max_disc_temperature",
            )
        )
    if req.max_pressure is not None:
        checks.append(
            Check.of(
                "peak_pressure",
                metrics["peak_support_pressure"],
                "<=",
                req.max_pressure,
                "Pa",
                "Peak supporting pressure over the stop",
                "requirements.max_pressure",
            )
        )
    if at_max_speed and "switchings" in metrics and req.valve_life_stops is not None:
        from sehb_cli import switching

        checks.append(switching.life_check(s.spec, metrics, req.valve_life_stops))
    return checks


def range_cases(spec: Spec, options: StopOptions) -> list[tuple[str, float | None]]:
    """The friction cases the stop's verdict is taken over, the main stop's first.

    One case where the options pin the friction (``--mu``, ``--friction``) or set faults. Else the
    spec's friction range, over which a verdict must hold: with a constant model its two ends,
    mu_min (the main stop) and mu_max; with the state-dependent model the model's stop (the main
    one: mu follows pad pressure, speed and temperature through the stop) and a stop at constant
    mu_min and at constant mu_max, a pad at either end of the range it is declared for over the
    whole stop (what the sizing, Eq. 11, and check-stability assume of it)."""
    fr = spec.friction
    if options.mu is not None or options.friction is not None or options.faults:
        return []
    ends = [(f"mu {mu:.3g}", mu) for mu in dict.fromkeys((fr.mu_min, fr.mu_max))]
    if fr.model == "state-dependent":
        return [("state-dependent", None), *ends]
    return ends


def worst_checks(cases: list[RangeCase]) -> list[Check]:
    """Per check (in the first case's order), the one of the case with the least margin (a failure
    before a pass at the same margin, the first case at a tie), named by its ``case`` and at the
    end of its description."""
    names = list(dict.fromkeys(ch.name for c in cases for ch in c.checks))
    out = []
    for name in names:
        candidates = [(ch, c.label) for c in cases for ch in c.checks if ch.name == name]
        check, label = min(candidates, key=lambda cl: (cl[0].margin, cl[0].passed))
        words = "the state-dependent mu" if label == "state-dependent" else label
        out.append(dataclasses.replace(check, case=label, description=f"{check.description}; at {words}"))
    return out


def friction_cases(spec: Spec, options: StopOptions) -> list[tuple[str, float | None]]:
    """The friction cases of the comparison: the spec's model (if state-dependent) and constant
    mu_min, the middle of the range and mu_max."""
    fr = spec.friction
    cases: list[tuple[str, float | None]] = []
    if (options.friction or fr.model) == "state-dependent" and options.mu is None:
        cases.append(("state-dependent", None))
    for mu in (fr.mu_min, 0.5 * (fr.mu_min + fr.mu_max), fr.mu_max):
        cases.append((f"mu {mu:.3g}", mu))
    return cases


def _case(
    s: StopSetup, label: str, mu: float | None, rtol: float, main: StopRun | None = None
) -> FrictionCase:
    """The SEHB stop (``main`` when it is the same case) and the conventional one at one mu."""
    sehb_run = (
        main
        if main is not None
        else run(dataclasses.replace(s, params=dataclasses.replace(s.params, mu=mu)), rtol)
    )
    return FrictionCase(
        label,
        mu,
        _case_metrics(sehb_run.metrics),
        conventional(s, build_up(sehb_run, s.reference), mu),
        sehb_run.metrics,
    )


def _range_metrics(s: StopSetup, mu: float | None, rtol: float) -> dict[str, Any]:
    """The metrics of the SEHB stop at one friction case of the verdict, without the comparison."""
    return run(dataclasses.replace(s, params=dataclasses.replace(s.params, mu=mu)), rtol).metrics


def stop(spec: Spec | Design, options: StopOptions, jobs: int = 1) -> StopResult:
    """Simulate the stop, check it, and compare with the conventional calliper over mu.

    The friction cases are independent stops; with ``jobs`` > 1 they run in that many processes
    beside the main one.
    """
    s = setup(spec, options)
    if options.faults:
        return _faulted(s, options)
    cases_wanted = friction_cases(s.spec, options) if options.compare else []

    def is_main(mu: float | None) -> bool:
        return (mu is None and s.params.mu is None) or (mu is not None and s.params.mu == mu)

    others = [(label, mu) for label, mu in cases_wanted if not is_main(mu)]
    # the verdict's friction cases the comparison does not run already (none when it is on)
    compared = {mu for _, mu in cases_wanted}
    verdict_cases = range_cases(s.spec, options)
    extra = [(label, mu) for label, mu in verdict_cases if not is_main(mu) and mu not in compared]
    results: dict[str, FrictionCase] = {}
    extra_metrics: dict[str, dict[str, Any]] = {}
    # a process pool costs about a second to start, more than the verdict's own stops take (0.4 to
    # 1.5 s each, measured): the pool only for the comparison, and those stops with it
    if jobs > 1 and others:
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=min(jobs - 1, len(others) + len(extra))) as pool:
            futures = {label: pool.submit(_case, s, label, mu, options.rtol) for label, mu in others}
            extra_futures = {label: pool.submit(_range_metrics, s, mu, options.rtol) for label, mu in extra}
            main = run(s, options.rtol)
            results = {label: future.result() for label, future in futures.items()}
            extra_metrics = {label: future.result() for label, future in extra_futures.items()}
    else:
        main = run(s, options.rtol)
        results = {label: _case(s, label, mu, options.rtol) for label, mu in others}
        extra_metrics = {label: _range_metrics(s, mu, options.rtol) for label, mu in extra}
    cases = [
        _case(s, label, mu, options.rtol, main) if is_main(mu) else results[label]
        for label, mu in cases_wanted
    ]
    notices = []
    at_max = options.speed is None or abs(options.speed - s.spec.vehicle.max_speed) < 1e-9
    if not at_max:
        notices.append("stopping distance not checked: the requirement is from max speed")
    if options.speed is not None and options.speed > s.spec.vehicle.max_speed * (1 + 1e-9):
        notices.append(
            f"a what-if beyond the design: {options.speed * 3.6:.0f} km/h is above vehicle.max_speed "
            f"{s.spec.vehicle.max_speed * 3.6:.0f} km/h, for which the brake was sized (its energy, "
            "heat and the longest stop of check-stability)"
        )
    if not main.metrics["stopped"]:
        notices.append(f"the vehicle did not stop within {s.t_end:.0f} s")
    m = main.metrics
    if m["mean_deceleration"] is not None and abs(m["mean_deceleration"] / s.deceleration - 1) > 0.01:
        excess = (m["mean_deceleration"] / s.deceleration - 1) * 100
        drive = m["friction_force_mean"] / s.spec.calliper.ratio
        parts = [
            (m["support_seal_force_mean"], "seal friction"),
            (m["support_spring_force_mean"], "centring springs"),
            (m["support_stop_force_mean"], "end stops"),
        ]
        ranked = sorted(parts, key=lambda p: -abs(p[0]))
        shares = ", ".join(f"{name} {value:,.0f} N" for value, name in ranked if abs(value) >= 0.5)
        note = (
            f"mean deceleration {excess:+.1f} % from the design: the controller holds the supporting "
            f"force measured from the chamber pressures ({m['support_force_mean']:,.0f} N mean); the "
            f"friction force / i_L ({drive:,.0f} N mean) also carries the supporting piston's {shares}"
        )
        if m["force_deviation_max"] > 0.02:
            note += f", and the force hunts by up to {m['force_deviation_max'] * 100:.0f} %"
        notices.append(note)
    checks = stop_checks(s, main.metrics, at_max)
    by_mu = {c.mu: c.stop_metrics for c in cases}
    ranged = []
    for label, mu in verdict_cases:
        metrics = main.metrics if is_main(mu) else extra_metrics.get(label) or by_mu[mu]
        case_setup = dataclasses.replace(s, params=dataclasses.replace(s.params, mu=mu))
        ranged.append(RangeCase(label, mu, metrics, stop_checks(case_setup, metrics, at_max)))
    if len(ranged) > 1:
        checks = worst_checks(ranged)
    else:
        ranged = []
    return StopResult(options, s, main, checks, cases, notices, ranged)


def _faulted(s: StopSetup, options: StopOptions) -> StopResult:
    """The stop with the options' faults (:func:`sehb_cli.faults.run`), no comparison: the row of
    ``sehb faults`` for these faults at this friction."""
    from sehb_cli import faults

    chosen = [faults.parse(text) for text in options.faults]
    main = faults.run(s, chosen, options.rtol)
    at_max = options.speed is None or abs(options.speed - s.spec.vehicle.max_speed) < 1e-9
    named = ", ".join(_fault_words(text, f, s) for text, f in zip(options.faults, chosen, strict=True))
    notices = [
        f"faults: {named}, each in every brake unit alike (a common "
        "cause; one faulty unit among nominal ones: sehb faults' veh. column); no comparison over mu "
        "with a fault"
    ]
    if not main.metrics["stopped"]:
        notices.append(f"the vehicle did not stop within {s.t_end:.0f} s")
    checks = [  # the hints say what to change in a healthy design; the fault is the cause here
        dataclasses.replace(
            c,
            hint=""
            if c.passed
            else "caused by the fault (the design hints hold for a healthy brake; sehb faults "
            "ranks the faults)",
        )
        for c in stop_checks(s, main.metrics, at_max)
    ]
    return StopResult(options, s, main, checks, [], notices)


def _fault_words(text: str, fault: Any, s: StopSetup) -> str:
    """A fault as the user wrote it where it states its magnitude; else its label with the
    default magnitude in SI, said to be the default."""
    from sehb_cli.units import si_label

    if "=" in text:
        return text.strip()
    label = fault.label(s)
    unit = fault.kind.unit
    if unit not in (None, "1") and "=" in label:
        label = label.replace(f" {unit}", f" {si_label(unit)}") + " (the default)"
    return label


def _case_metrics(metrics: dict[str, Any]) -> dict[str, Any]:
    keys = ("stopped", "stopping_time", "stopping_distance", "mean_deceleration", "mu_mean")
    return {k: metrics[k] for k in keys}
