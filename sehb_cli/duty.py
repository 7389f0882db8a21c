"""Duty engine: the disc's temperature over repeated stops and a drag braking, SEHB against a
conventional calliper as mu fades.

``duty(spec, options)`` runs the thermal duty of the spec's ``[duty]`` section (or its defaults:
ten stops from max speed with a dwell at standstill between them, then a drag braking on the
design gradient) twice: with the SEHB, which holds its friction force whatever mu does until
self-energisation fails, and with a conventional calliper that holds its normal force, so that its
force follows mu. Both heat the same disc (:mod:`sehb_cli.physics.thermal`: conduction through its
thickness, or the two-node model) and fade with the same law. Each phase is one compiled RODAS4
integration of :func:`sehb_cli.model.core.duty_rates`;
the brake is a force source there (the whole brake model of ``sehb stop`` follows its hydraulics
over milliseconds, which an hour of duty does not need: docs/thermal.md says what that leaves out;
with ``coupled`` the SEHB's stops run through that whole model instead, to check the force source).

Phases of one stop: the brake command at speed, the vehicle coasting (brake released) for the
equivalent response time t_e (EN 14531-1's t_e = t_a + t_b / 2: the force stepped on at t_e covers
the distance of a linear build-up), the braking to standstill, the dwell at standstill
(integrated: cooling by free convection and radiation; no closed form is used), then the next
command at speed again (the vehicle is taken back to speed at once, without the cooling of the
run: conservative).
No I/O, no printing.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from sehb_cli.errors import IntegrationError, ValidityError
from sehb_cli.limits import DWELL_MAX
from sehb_cli.model import core
from sehb_cli.model.parameters import pack
from sehb_cli.model.vehicle import DISC, DISTANCE, ENERGY, SPEED, disc_sparsity, with_vehicle
from sehb_cli.ode import compiled
from sehb_cli.physics import thermal
from sehb_cli.physics.brake import GRAVITY
from sehb_cli.resolved import Design
from sehb_cli.sizing import Check
from sehb_cli.spec import Duty, Spec
from sehb_cli.stop import StopOptions, StopSetup, setup
from sehb_cli.stop import run as run_stop

ILLUSTRATIVE_FADE = (473.15, 1.5e-3, 0.6)
"""Fade law (onset [K], rate [1/K], floor [-]) the comparison uses when the spec states none:
mu falls from 200 degC by 0.15 % per kelvin to at most 40 % less. An illustration of an organic
lining's fade, not a measured law; the report says when it is used."""
SAMPLE_BRAKING = 0.5
"""Output spacing while braking, [s]."""
SAMPLE_DWELL = 5.0
"""Output spacing at standstill and in the drag, [s]."""
TIME_RESERVE = 3.0
"""A stop not finished within this many times the stop at the design deceleration (plus 20 s)
counts as not stopping, [-]."""
RTOL = 1e-6
"""Relative tolerance of every phase (the duty model is small and smooth)."""


def duty_scales(cells: int) -> np.ndarray:
    """Typical magnitudes of the duty states (speed, distance, energy, temperatures)."""
    return np.concatenate([[1.0, 10.0, 1e5], np.full(cells, 100.0)])


def duty_sparsity(cells: int) -> np.ndarray:
    """Structure of a duty phase's Jacobian: the vehicle's rates see the speed and the surface
    cell (mu(v), the fade), the disc's the speed (heat in, convection) and their neighbours."""
    n = core.DUTY_DISC + cells
    sparsity = np.zeros((n, n), bool)
    sparsity[:, 0] = True
    sparsity[: core.DUTY_DISC + 1, core.DUTY_DISC] = True
    sparsity[core.DUTY_DISC :, core.DUTY_DISC :] = disc_sparsity(cells)
    return sparsity


BRAKES = ("sehb", "conventional")
LABELS = {"sehb": "SEHB", "conventional": "conventional calliper"}
"""How the progress lines name each brake."""
DISTANCE_GROWTH = 0.01
"""How much longer than the first (cold) stop a hot stop of the SEHB may be, [-]: the SEHB holds its
force as mu fades, so its stops should not lengthen. The duty judges the change, not the absolute
distance: its force source leaves out the brake's build-up, which sehb stop measures against
requirements.stopping_distance."""

FadeChoice = Literal["auto", "spec", "illustrative", "none"]


@dataclass(frozen=True)
class DutyOptions:
    """The duty: the spec's ``[duty]`` with these fields replaced (None: as the spec says). SI."""

    stops: int | None = None
    stop_speed: float | None = None
    dwell: float | None = None
    drag_slope: float | None = None
    drag_speed: float | None = None
    drag_distance: float | None = None
    fade: FadeChoice = "auto"
    response_time: float | None = None  # t_e at which the force steps on; None: requirements.response_time
    coupled: bool = False  # the SEHB's stops through the whole brake model of sehb stop

    def validate(self) -> None:
        if self.stops is not None and not 0 <= self.stops <= 200:
            raise ValidityError(f"--stops: {self.stops}; expected a number of stops from 0 to 200")
        if self.stop_speed is not None and not (
            self.stop_speed > core.STOP_SPEED and math.isfinite(self.stop_speed)
        ):
            raise ValidityError(f"--speed: {self.stop_speed:g} m/s; expected a speed such as '120 km/h'")
        if self.dwell is not None and not 0 <= self.dwell <= DWELL_MAX:
            raise ValidityError(
                f"--dwell: {self.dwell:g} s; expected a time from 0 to {DWELL_MAX:g} s (a day) "
                "such as '120 s'"
            )
        if self.drag_slope is not None and not 0 <= self.drag_slope <= 0.1:
            raise ValidityError(f"--drag-slope: {self.drag_slope:g}; expected a down-gradient from 0 to 10 %")
        if self.drag_speed is not None and not (self.drag_speed > 0 and math.isfinite(self.drag_speed)):
            raise ValidityError(f"--drag-speed: {self.drag_speed:g} m/s; expected a speed such as '80 km/h'")
        if self.drag_distance is not None and not (
            self.drag_distance >= 0 and math.isfinite(self.drag_distance)
        ):
            raise ValidityError(
                f"--drag-distance: {self.drag_distance:g} m; expected a distance >= 0 such as '10 km'"
            )
        if self.response_time is not None and not (
            self.response_time >= 0 and math.isfinite(self.response_time)
        ):
            raise ValidityError(
                f"--response-time: {self.response_time:g} s; expected a time >= 0 such as '0.8 s'"
            )
        if self.fade not in ("auto", "spec", "illustrative", "none"):
            raise ValidityError(f"--fade: '{self.fade}'; expected auto, spec, illustrative or none")


@dataclass(frozen=True)
class DutyPlan:
    """The duty as run, SI."""

    stops: int
    stop_speed: float
    dwell: float
    drag_slope: float
    drag_speed: float
    drag_distance: float
    fade: tuple[float, float, float]  # onset [K], rate [1/K], floor [-]
    fade_source: str  # "spec", "illustrative" or "none"
    drag_after_stops: bool = False
    response_time: float | None = None
    coupled: bool = False

    @property
    def drag(self) -> bool:
        return self.drag_slope > 0 and self.drag_distance > 0


def plan(spec: Spec, options: DutyOptions) -> DutyPlan:
    """The duty from the spec's ``[duty]`` (its defaults when the spec states none) and the options."""
    options.validate()
    d = spec.duty if spec.duty is not None else Duty()
    fr = spec.friction
    spec_fade = (fr.fade_onset, fr.fade_rate, fr.fade_floor)
    choice = options.fade
    if choice == "auto":
        choice = "spec" if fr.fade_rate > 0 else "illustrative"
    fade = {"spec": spec_fade, "illustrative": ILLUSTRATIVE_FADE, "none": (fr.fade_onset, 0.0, 1.0)}[choice]
    pick = lambda option, value: value if option is None else option  # noqa: E731
    drag_slope = pick(
        options.drag_slope, d.drag_slope if d.drag_slope is not None else spec.requirements.slope
    )
    stops = pick(options.stops, d.stops)
    drag_distance = pick(options.drag_distance, d.drag_distance)
    if stops == 0 and not (drag_slope > 0 and drag_distance > 0):
        given = "--stops" if options.stops is not None else "duty.stops"
        why = (
            f"a drag distance of {drag_distance:g} m"
            if not drag_distance > 0
            else f"a drag gradient of {max(drag_slope, 0.0):g}"
        )
        raise ValidityError(
            f"{given}: 0 stops and no drag braking ({why}): nothing to compute; give at least one stop "
            "or a drag braking (--drag-distance and --drag-slope above 0)",
            field=given,
        )
    drag_speed = pick(options.drag_speed, d.drag_speed)
    if drag_slope > 0 and drag_distance > DWELL_MAX * drag_speed:  # the drag is sampled: a day at most
        given = next(
            (name for name, option in (("--drag-distance", options.drag_distance),
                                       ("--drag-speed", options.drag_speed)) if option is not None),
            "duty.drag_distance",
        )  # fmt: skip
        raise ValidityError(
            f"{given}: a drag braking of {drag_distance / 1e3:.4g} km at {drag_speed * 3.6:.4g} km/h lasts "
            f"{drag_distance / drag_speed / 3600:.3g} h; expected a drag of at most {DWELL_MAX / 3600:g} h "
            "(a descent of some km, such as '10 km' at '80 km/h')",
            field=given,
        )
    return DutyPlan(
        stops=stops,
        stop_speed=pick(
            options.stop_speed, d.stop_speed if d.stop_speed is not None else spec.vehicle.max_speed
        ),
        dwell=pick(options.dwell, d.dwell),
        drag_slope=max(drag_slope, 0.0),
        drag_speed=drag_speed,
        drag_distance=drag_distance,
        fade=fade,
        fade_source="none" if fade[1] == 0 else choice,
        drag_after_stops=d.drag_after_stops,
        response_time=options.response_time,
        coupled=options.coupled,
    )


@dataclass
class Trace:
    """Samples of one brake's duty: time from the first command [s], case (0 stops, 1 drag),
    stop number (1...; 0 in the drag), and the duty states and signals."""

    t: list[np.ndarray] = field(default_factory=list)
    case: list[np.ndarray] = field(default_factory=list)
    index: list[np.ndarray] = field(default_factory=list)
    states: list[np.ndarray] = field(default_factory=list)
    signals: list[np.ndarray] = field(default_factory=list)

    def add(self, t: np.ndarray, case: int, index: int, states: np.ndarray, signals: np.ndarray) -> None:
        self.t.append(t)
        self.case.append(np.full(len(t), float(case)))
        self.index.append(np.full(len(t), float(index)))
        self.states.append(states)
        self.signals.append(signals)

    def columns(self, brake: int) -> dict[str, np.ndarray]:
        t = np.concatenate(self.t)
        states, signals = np.concatenate(self.states), np.concatenate(self.signals)
        names = core.duty_states(states.shape[1] - core.DUTY_DISC)
        out = {
            "t": t,
            "brake": np.full(len(t), float(brake)),
            "case": np.concatenate(self.case),
            "stop": np.concatenate(self.index),
        }
        out.update({name: states[:, i] for i, name in enumerate(names)})
        out.update({name: signals[:, i] for i, name in enumerate(core.DUTY_SIGNALS)})
        return out


def _problem(terminal: tuple[bool, bool], cells: int) -> compiled.CompiledProblem:
    return compiled.CompiledProblem(
        rhs=core.duty_rhs.address,
        sparsity=duty_sparsity(cells),
        scale=duty_scales(cells),
        events=core.duty_events.address,
        n_events=2,
        directions=(-1, 1),
        terminal=terminal,
        autonomous=True,  # the rates do not depend on t
    )


def _phase(
    vector: np.ndarray,
    y0: np.ndarray,
    duration: float,
    spacing: float,
    terminal: tuple[bool, bool] = (False, False),
) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    """Integrate one phase from t = 0: sample times, states, signals, and whether an event ended it."""
    n = max(int(math.ceil(duration / spacing)), 1)
    grid = np.linspace(0.0, duration, n + 1)
    if duration <= 0:
        ys = y0[None].copy()
        return np.zeros(1), ys, _signals(vector, ys), False
    cells = len(y0) - core.DUTY_DISC
    result = compiled.solve(
        _problem(terminal, cells),
        (0.0, duration),
        y0,
        vector,
        grid,
        rtol=RTOL,
        atol=RTOL * duty_scales(cells),
    )
    if not result.success or not np.all(np.isfinite(result.y_end)):
        raise IntegrationError(f"integration of a duty phase failed (rodas4): {result.message}")
    t_end = float(result.t_end)
    keep = grid < t_end
    ts = np.append(grid[keep], t_end)
    ys = np.concatenate([result.y[keep], result.y_end[None]])
    return ts, ys, _signals(vector, ys), int(result.status) == 1


def _signals(vector: np.ndarray, ys: np.ndarray) -> np.ndarray:
    out = np.empty((len(ys), core.N_DUTY_SIGNALS))
    core.duty_signals_many(np.ascontiguousarray(ys), vector, out)
    return out


def _vector(
    base: np.ndarray,
    brake: float,
    vehicle: float,
    force: float = 0.0,
    normal: float = 0.0,
    mu_required: float = 0.0,
    distance_end: float = math.inf,
    slope: float | None = None,
) -> np.ndarray:
    v = np.empty(core.N_DUTY_PARAMS)
    v[: core.N_PARAMS] = base
    if slope is not None:
        v[core.SLOPE] = slope
    v[core.D_BRAKE], v[core.D_FORCE], v[core.D_NORMAL] = brake, force, normal
    v[core.D_MU_REQUIRED] = mu_required if mu_required > 0 else 1e-9
    v[core.D_DISTANCE_END], v[core.D_VEHICLE] = distance_end, vehicle
    return v


@dataclass(frozen=True)
class DutySetup:
    """What both brakes' duty integrates from, derived once from the spec and the plan."""

    spec: Spec
    plan: DutyPlan
    base: np.ndarray  # the brake's parameter vector (P_NAMES), vehicle and fade included
    friction_target: float  # the SEHB's friction force for the design deceleration, [N]
    conventional_normal: float  # F_N of the conventional calliper, set for mu_min, [N]
    mu_required: float  # self-energisation limit of the loaded side, Eq. 1, [-]
    response_time: float  # t_e, [s]
    deceleration: float  # design deceleration, [m/s^2]
    mass_per_disc: float
    lever: float
    cells: int  # the disc's temperature states
    stop: StopSetup | None = None  # the coupled stop's setup (fade of the plan), when coupled

    @property
    def initial_temperature(self) -> float:
        return float(self.base[core.INITIAL_TEMPERATURE])


def duty_setup(spec: Spec | Design, p: DutyPlan) -> DutySetup:
    s = setup(spec, StopOptions(speed=p.stop_speed))
    onset, rate, floor = p.fade
    params = dataclasses.replace(
        with_vehicle(s.params, s.vehicle), fade_onset=onset, fade_rate=rate, fade_floor=floor
    )
    mu_required = float(params.gear_ratio * params.area_a / (2.0 * params.actuator_area_bore))  # Eq. 1
    return DutySetup(
        spec=s.spec,
        plan=p,
        base=pack(params),
        friction_target=s.friction_target,
        conventional_normal=s.friction_target / (2.0 * s.spec.friction.mu_min),  # as sehb stop's (Eq. 10)
        mu_required=mu_required,
        response_time=s.spec.requirements.response_time if p.response_time is None else p.response_time,
        deceleration=s.deceleration,
        mass_per_disc=float(s.vehicle.mass_per_disc),
        lever=float(s.vehicle.lever),
        cells=int(params.disc_cells),
        stop=dataclasses.replace(
            s, params=dataclasses.replace(s.params, fade_onset=onset, fade_rate=rate, fade_floor=floor)
        )
        if p.coupled
        else None,
    )


HOLD_KEYS = (
    "force_deviation_max",
    "peak_support_stop_force",
    "end_stop_from",
    "hunting_peak_to_peak",
    "hunting_window",
    "stroke_reserve",
    "stroke_reserve_fraction",
    "stroke_used",
    "drift_rate",
    "hold_time",
    "hold_from",
    "hold_to",
)
"""The hold's metrics of a coupled stop (:mod:`sehb_cli.verdicts`) that a duty row carries."""


def _coupled_stop(
    ds: DutySetup, profile: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool, float, dict[str, Any]]:
    """One SEHB stop through the whole brake model (:func:`sehb_cli.stop.run`), the disc starting
    from the temperatures the dwell leaves (``profile``); its samples thinned to the duty's
    spacing, as duty states and signals."""
    assert ds.stop is not None
    run = run_stop(dataclasses.replace(ds.stop, disc_profile=np.asarray(profile, dtype=float)))
    grid = np.arange(0.0, run.t[-1], SAMPLE_BRAKING)
    keep = np.unique(np.append(np.searchsorted(run.t, grid), len(run.t) - 1))
    index = [SPEED, DISTANCE, ENERGY, *range(DISC, DISC + ds.cells)]
    states = run.states[keep][:, index]
    signals = np.column_stack([run.signals[n][keep] for n in core.DUTY_SIGNALS])
    m = run.metrics
    distance = m["stopping_distance"] if m["stopped"] else float(run.distance[-1])
    return run.t[keep], states, signals, bool(m["stopped"]), float(distance), {k: m[k] for k in HOLD_KEYS}


def _brake_vector(
    ds: DutySetup, brake: str, vehicle: float, force: float, normal: float, **kw: Any
) -> np.ndarray:
    code = core.BRAKE_SEHB if brake == "sehb" else core.BRAKE_CONVENTIONAL
    return _vector(ds.base, code, vehicle, force=force, normal=normal, mu_required=ds.mu_required, **kw)


def _mean(ys: np.ndarray, ds: DutySetup) -> np.ndarray:
    """The disc's mean (mass-weighted) temperature of duty states, [K]."""
    return _signals(_vector(ds.base, core.BRAKE_RELEASED, core.VEHICLE_STANDSTILL), ys)[:, 7]


SURFACE, BULK = (
    core.DUTY_SIGNALS.index("disc_surface_temperature"),
    core.DUTY_SIGNALS.index("disc_bulk_temperature"),
)


def _uniform(ds: DutySetup, temperature: float) -> np.ndarray:
    """The disc's temperatures all at one temperature, [K]."""
    return np.full(ds.cells, temperature)


def run_stops(
    ds: DutySetup,
    brake: str,
    trace: Trace,
    progress: Callable[[str], None] | None = None,
) -> tuple[list[dict[str, Any]], np.ndarray, float]:
    """The repeated stops of one brake: one row per stop, the disc nodes after the last dwell, and
    the duty's time at its end."""
    p = ds.plan
    rows: list[dict[str, Any]] = []
    temps = _uniform(ds, ds.initial_temperature)
    clock = 0.0
    t_guard = TIME_RESERVE * p.stop_speed / ds.deceleration + 20.0
    for k in range(1, p.stops + 1):
        if progress is not None:
            progress(f"{LABELS[brake]}: stop {k}/{p.stops}")
        y = np.concatenate([[p.stop_speed, 0.0, 0.0], temps])
        t_cmd_mean = float(_mean(y[None], ds)[0])
        if brake == "sehb" and ds.stop is not None:
            tc, yc = np.zeros(1), y[None]
            sc = _signals(_vector(ds.base, core.BRAKE_RELEASED, core.VEHICLE_FREE), yc)
            tb, yb, sb, stopped, distance, hold = _coupled_stop(ds, temps)
            trace.add(clock + tb, 0, k, yb, sb)
        else:
            hold = {}
            coast = _vector(ds.base, core.BRAKE_RELEASED, core.VEHICLE_FREE)
            tc, yc, sc, _ = _phase(coast, y, ds.response_time, SAMPLE_BRAKING)
            trace.add(clock + tc, 0, k, yc, sc)
            vec = _brake_vector(ds, brake, core.VEHICLE_FREE, ds.friction_target, ds.conventional_normal)
            tb, yb, sb, stopped = _phase(vec, yc[-1], t_guard, SAMPLE_BRAKING, terminal=(True, False))
            trace.add(clock + tc[-1] + tb, 0, k, yb, sb)
            d_end = float(sb[-1, 8])
            distance = float(yb[-1, 1]) + (core.STOP_SPEED**2 / (2 * d_end) if stopped and d_end > 0 else 0.0)
        braked = sb[:, 0] > 0
        mu = sb[braked, 1] if braked.any() else np.array([math.nan])
        stop_time = tc[-1] + tb[-1]
        clock += stop_time
        y_stop = yb[-1].copy()
        y_stop[0] = 0.0
        held = _vector(ds.base, core.BRAKE_RELEASED, core.VEHICLE_STANDSTILL)
        td, yd, sd, _ = _phase(held, y_stop, p.dwell, SAMPLE_DWELL)
        trace.add(clock + td[1:], 0, k, yd[1:], sd[1:])
        clock += td[-1]
        temps = yd[-1, core.DUTY_DISC :].copy()
        rows.append(
            {
                "stop": k,
                "stopped": bool(stopped),
                "stopping_distance": distance if stopped else None,
                "stopping_time": float(stop_time) if stopped else None,
                "energy_per_disc": float(yb[-1, 2]),
                "temperature_at_command": t_cmd_mean,
                "peak_surface_temperature": float(max(sb[:, SURFACE].max(), sc[:, SURFACE].max())),
                "peak_bulk_temperature": float(max(sb[:, BULK].max(), sd[:, BULK].max())),
                "temperature_at_standstill": float(_mean(yb[-1:], ds)[0]),
                "temperature_after_dwell": float(_mean(yd[-1:], ds)[0]),
                "mu_mean": float(np.mean(mu)),
                "mu_min": float(np.min(mu)),
                "fade_min": float(sb[:, 2].min()),
                "mean_friction_force": float(np.mean(sb[braked, 0])) if braked.any() else 0.0,
                **({"hold": hold} if hold else {}),
            }
        )
    return rows, temps, clock


def run_drag(
    ds: DutySetup,
    brake: str,
    temps: np.ndarray,
    clock: float,
    trace: Trace,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """The drag braking of one brake at a held speed: the SEHB holds the force that balances the
    gradient, F = m g s / (2 r_f / d_wheel); the conventional calliper the normal force that gives
    it with the disc at the drag's start temperature (its force then follows mu)."""
    p = ds.plan
    if progress is not None:
        progress(f"{LABELS[brake]}: drag braking")
    force = ds.mass_per_disc * GRAVITY * p.drag_slope / ds.lever  # [PTMC07] Eq. 7, 8 with d = 0
    sliding = ds.lever * p.drag_speed
    normal = 0.0
    if brake == "conventional":
        base = _vector(ds.base, core.BRAKE_CONVENTIONAL, core.VEHICLE_SPEED_HELD)
        mu = 0.35
        for _ in range(30):  # F_N = F / (2 mu(F_N / A_pad)): the pressure the cold-start mu needs
            normal = force / (2.0 * mu)
            y = np.concatenate([[p.drag_speed, 0.0, 0.0], temps])[None]
            base[core.D_NORMAL] = normal
            mu = float(_signals(base, y)[0, 1])
        normal = force / (2.0 * mu)
    vec = _brake_vector(
        ds, brake, core.VEHICLE_SPEED_HELD, force, normal, distance_end=p.drag_distance, slope=p.drag_slope
    )
    y0 = np.concatenate([[p.drag_speed, 0.0, 0.0], temps])
    duration = p.drag_distance / p.drag_speed
    td, yd, sd, _ = _phase(vec, y0, duration, SAMPLE_DWELL)
    trace.add(clock + td, 1, 0, yd, sd)
    b = ds.base
    heat = b[core.HEAT_PARTITION] * force * sliding
    cooling = [b[i] for i in range(core.CONVECTION_AREA, core.RADIATION_AREA + 1)]  # P_NAMES order
    steady = thermal.steady_temperature(heat, b[core.AMBIENT_TEMPERATURE], p.drag_speed, *cooling)
    return {
        "duration": float(td[-1]),
        "drag_force": force,
        "friction_force_final": float(sd[-1, 0]),
        "force_held_final": float(sd[-1, 0] / force),
        "force_held_min": float(sd[:, 0].min() / force),
        "power_mean": float(yd[-1, 2] / td[-1]) if td[-1] > 0 else 0.0,
        "energy_per_disc": float(yd[-1, 2]),
        "start_temperature": float(_mean(yd[:1], ds)[0]),
        "peak_surface_temperature": float(sd[:, SURFACE].max()),
        "final_surface_temperature": float(sd[-1, SURFACE]),
        "final_mean_temperature": float(_mean(yd[-1:], ds)[0]),
        "steady_temperature_sehb": float(steady),
        "mu_min": float(np.nanmin(sd[:, 1])),
        "mu_final": float(sd[-1, 1]),
        "normal_force": normal if brake == "conventional" else float(force / (2.0 * sd[-1, 1])),
    }


DUTY_UNITS = {
    "t": "s",
    "brake": "1",
    "case": "1",
    "stop": "1",
    "speed": "m/s",
    "distance": "m",
    "energy": "J",
    "disc_surface_temperature": "K",
    "disc_bulk_temperature": "K",
    "friction_force": "N",
    "mu": "1",
    "fade": "1",
    "pad_pressure": "Pa",
    "friction_power": "W",
    "disc_heat_input": "W",
    "disc_cooling": "W",
    "disc_mean_temperature": "K",
    "deceleration": "m/s^2",
}
"""SI units of the columns of a duty's CSV (:meth:`DutyResult.table`)."""


@dataclass
class DutyResult:
    """Both brakes' duty, the closed forms beside it, the checks."""

    setup: DutySetup
    stops: dict[str, list[dict[str, Any]]]
    drag: dict[str, dict[str, Any] | None]
    traces: dict[str, dict[str, np.ndarray]]
    checks: list[Check]
    notices: list[str]

    @property
    def plan(self) -> DutyPlan:
        return self.setup.plan

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    def peak(self, brake: str = "sehb") -> float:
        """The highest friction-surface temperature of the duty, [K]."""
        values = [r["peak_surface_temperature"] for r in self.stops[brake]]
        drag = self.drag[brake]
        if drag is not None:
            values.append(drag["peak_surface_temperature"])
        return max(values) if values else self.setup.initial_temperature

    def closed_forms(self) -> dict[str, Any]:
        """The adiabatic rise of one stop, gamma E / (m c), with E the SEHB's first stop's energy
        and c at the initial temperature (with a c(T) that rises, the model's rise is smaller)."""
        b = self.setup.base
        first = self.stops["sehb"][0] if self.stops["sehb"] else None
        rise = None
        if first is not None:
            th = self.setup.spec.thermal
            _, c, _ = th.properties_at(th.initial_temperature)
            rise = thermal.adiabatic_rise(
                first["energy_per_disc"], b[core.DISC_MASS], c, b[core.HEAT_PARTITION]
            )
        drag = self.drag["sehb"]
        return {
            "adiabatic_rise_first_stop": rise,
            "adiabatic_rise_all_stops": rise * self.plan.stops if rise is not None else None,
            "drag_steady_temperature": drag["steady_temperature_sehb"] if drag is not None else None,
            "heat_partition": float(b[core.HEAT_PARTITION]),
            "mu_required": self.setup.mu_required,
        }

    def table(self) -> dict[str, np.ndarray]:
        """The temperature trajectories of both brakes, one after the other (column ``brake``)."""
        parts = [self.traces[b] for b in BRAKES if b in self.traces]
        return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}

    def units(self) -> dict[str, str]:
        """SI units of the columns of :meth:`table` (the CSV header)."""
        return DUTY_UNITS

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of ``sehb duty --json`` (SI units; temperatures in K)."""
        return {
            "plan": dataclasses.asdict(self.plan),
            "stops": self.stops,
            "drag": self.drag,
            "peak_disc_temperature": {b: self.peak(b) for b in BRAKES},
            "closed_forms": self.closed_forms(),
            "checks": [dataclasses.asdict(c) for c in self.checks],
            "passed": self.passed,
            "notices": self.notices,
        }


def duty_checks(ds: DutySetup, stops: dict[str, list[dict[str, Any]]], peak: float) -> list[Check]:
    """The thermal requirements of the SEHB's duty (``sehb duty``, ``sehb check``)."""
    req = ds.spec.requirements
    checks: list[Check] = []
    if req.max_disc_temperature is not None:
        checks.append(
            Check.of(
                "duty_disc_temperature",
                peak,
                "<=",
                req.max_disc_temperature,
                "K",
                "Peak friction-surface temperature over the duty",
                "requirements.max_disc_temperature",
            )
        )
    rows = stops["sehb"]
    if len(rows) > 1:
        distances = [r["stopping_distance"] for r in rows]
        growth = math.inf if any(d is None for d in distances) else max(distances) / distances[0]
        checks.append(
            Check.of(
                "duty_stopping_distance",
                growth,
                "<=",
                1.0 + DISTANCE_GROWTH,
                "1",
                "Longest stopping distance of the stops / the first (cold) stop's",
                "[duty]",
            )
        )
    held = [r for r in rows if "hold" in r]
    if held:
        # the coupled stops' hold, each check at its worst stop (sehb_cli.verdicts)
        from sehb_cli import verdicts

        worst = min(held, key=lambda r: r["hold"]["stroke_reserve_fraction"])["hold"]
        metrics = dict(worst)
        for key in ("force_deviation_max", "peak_support_stop_force", "hunting_peak_to_peak"):
            metrics[key] = max(r["hold"][key] for r in held)
        k = held.index(next(r for r in held if r["hold"] is worst)) + 1
        checks += verdicts.hold_checks(
            req,
            metrics,
            ds.friction_target / ds.spec.calliper.ratio,
            f"the duty's {len(held)} stops (worst: stop {k})",
            leakage=0.0 if ds.spec.valve.kind == "2/2 switching" else float(ds.spec.valve.leakage),
            mu_required=ds.mu_required,
        )
    if rows:
        mu_min = min(r["mu_min"] for r in rows)
        checks.append(
            Check.of(
                "duty_self_energisation",
                mu_min / ds.mu_required,
                ">=",
                1.0,
                "1",
                "Least mu over the stops / mu_required (self-energisation, faded)",
                "Eq. 1",
            )
        )
    return checks


def disc_notice(spec: Spec) -> str:
    """One line on the disc model and material the duty heats ([thermal])."""
    th = spec.thermal
    if th.model == "two-node":
        return (
            f"disc: two lumped nodes ([thermal] model 'two-node', a {th.surface_depth * 1e3:g} mm surface "
            "layer and the bulk): the former model, which understates the friction surface's rise over a "
            "long stop"
        )
    depth = thermal.slab_depth(th.disc_mass, th.rho, th.ring_area)
    given = [name for name in ("density", "specific_heat", "conductivity") if getattr(th, name) is not None]
    source = thermal.MATERIAL_SOURCES[th.material_code]
    if th.material != "generic" and given:
        source += f"; {', '.join(given)} as given"
    return (
        f"disc: conduction through its thickness ({th.cells} cells, {depth * 1e3:.0f} mm from each face to "
        f"the mid-plane), material {th.material}: {source}"
    )


def duty(
    spec: Spec | Design, options: DutyOptions, progress: Callable[[str], None] | None = None
) -> DutyResult:
    """Run the duty with the SEHB and with the conventional calliper."""
    design = Design.of(spec)
    p = plan(design.spec, options)
    ds = duty_setup(design, p)
    stops: dict[str, list[dict[str, Any]]] = {}
    drags: dict[str, dict[str, Any] | None] = {}
    traces: dict[str, dict[str, np.ndarray]] = {}
    for i, brake in enumerate(BRAKES):
        trace = Trace()
        rows, temps, clock = run_stops(ds, brake, trace, progress)
        stops[brake] = rows
        drags[brake] = None
        if p.drag:
            start = temps if p.drag_after_stops else _uniform(ds, ds.initial_temperature)
            drags[brake] = run_drag(ds, brake, start, clock + SAMPLE_DWELL, trace, progress)
        if not trace.t:
            y = np.concatenate([[0.0, 0.0, 0.0], _uniform(ds, ds.initial_temperature)])[None]
            trace.add(np.zeros(1), 0, 0, y, _signals(_vector(ds.base, 0.0, 2.0), y))
        traces[brake] = trace.columns(i)
    notices = [disc_notice(ds.spec)]
    if p.fade_source == "illustrative":
        onset, rate, floor = p.fade
        notices.append(
            "fade: the spec states none ([friction] fade_rate = 0); the comparison uses an illustrative law, "
            f"mu falls by {rate * 100:.2g} % per K above {onset - 273.15:.0f} degC to at least {floor:.0%} "
            "of its cold value (--fade none or spec: without it)"
        )
    if p.fade_source == "none":
        notices.append("fade: none (mu does not depend on the temperature)")
    if p.coupled:
        notices.append(
            "coupled: the SEHB's stops run through the whole brake model of sehb stop (its own build-up); "
            "the conventional calliper holds its normal force, stepped on at the response time t_e"
        )
    else:
        notices.append(
            "the brake is a force source here (the SEHB holds its friction force while mu >= mu_required, "
            "the conventional calliper its normal force); the force steps on at the response time t_e. "
            "Its checks are thermal: whether the brake holds its force over a stop (the piston's drift, "
            "its end stop) is sehb stop's or duty --coupled's verdict, not this one's"
        )
    if not p.drag:
        notices.append("no drag braking (the duty's gradient or distance is 0)")
    elif not p.drag_after_stops:
        notices.append("the drag braking starts from the initial disc temperature ([duty] drag_after_stops)")
    result = DutyResult(ds, stops, drags, traces, [], notices)
    result.checks = duty_checks(ds, stops, result.peak("sehb"))
    return result
