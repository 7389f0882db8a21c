"""Train engine: a whole train of SEHB and conventional vehicles braked to a stop.

Two methods side by side, as EN 14531 has them:

* the simplified calculation of EN 14531-1 ([EN1] below; its worked form in [RPA]): each
  vehicle's mean brake force F_B,i and equivalent response time t_e,i; the train's
  t_e = sum(t_e,i F_B,i) / (sum F_B,i + F_ext) (external forces act from the command on, t_e = 0);
  a_e = (sum F_B,i + F_ext) / m_dyn with m_dyn = sum(m_st + m_rot); s = v0 t_e + v0^2 / (2 a_e);
  the adhesion an axle demands, tau = (F_B,i - m_rot,i a_e) / (m_st,i g);
* the step-by-step integration of EN 14531-2: speed and distance over time under forces that
  depend on time, speed and position (each vehicle's build-up, mu(v), the ED brake blended in
  service braking, the running resistance A + B v + C v^2, the gradient under each vehicle along
  its length, the adhesion cap on each vehicle's force), by the classical Runge-Kutta method on a
  fixed step whose grid holds every kink of the build-ups (so that a piecewise-linear force is
  integrated exactly), vectorised over Monte Carlo samples.

An SEHB vehicle's brake is not a time constant: its force history comes from the coupled brake and
vehicle model of :mod:`sehb_cli.stop` (one simulated stop of that vehicle from the train's speed).
**Departure, stated:** each distinct SEHB vehicle type is simulated once, on its own, and its force
history is applied to every vehicle of that type in the train: over time through the build-up,
then as a function of the speed (the train passes through the same speeds as the vehicle alone,
at its own pace). The SEHB controls its force to the reference whatever the speed trajectory, so
the history hardly depends on how the train decelerates; the friction coefficient's residual
influence is taken from constant-mu stops of the same vehicle on a grid of mu
(:func:`force_ratio`). Coupling every vehicle's full 20-state stop model into one integration would
cost a stiff solve per vehicle and sample.

Sources:
[EN1] EN 14531-1:2015, Railway applications - Methods for calculation of stopping and slowing
      distances and immobilisation braking - Part 1: General algorithms utilizing mean value
      calculation for train sets or single vehicles (the equations as quoted above).
[EN2] EN 14531-2:2015, Part 2: Step by step calculations for train sets or single vehicles.
[RPA] RailProfAC/RailwayBrakeCalculation, BrakeCalculationAverageValues.ipynb (commit c232ace,
      2023-01-02): the EN 14531-1 mean-value calculation of a two-car multiple unit, worked in
      Python with its results printed (tests/test_train.py reproduces them).
[S026] ERA SUBSET-026-3 (ETCS system requirements), 3.13.3: the conversion model from a braked
      weight percentage lambda to the emergency deceleration A_brake_emergency(V) and the brake
      build-up time T_brake_emergency; coefficients as implemented in cesarBLG/ETCS,
      EVC/Supervision/conversion_model.cpp (see :func:`conversion_deceleration`).

No I/O, no printing.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from sehb_cli.errors import SpecError, ValidityError
from sehb_cli.physics.brake import GRAVITY, wheel_adhesion_demand
from sehb_cli.sizing import Check
from sehb_cli.train_spec import TrainSpec, TrainVehicle

MU_FACTOR_RANGE = (0.3, 2.0)
"""A Monte Carlo sample's friction coefficient is clipped to this range of its mean, [-] (a normal
tail beyond is no pad)."""
MU_GRID = 5
"""Constant-mu stops of an SEHB vehicle that give its force against mu for the Monte Carlo, [-]."""
MU_GRID_SPAN = 0.3
"""The grid spans the nominal mu times 1 -+ this (three standard deviations at mu_scatter 0.1), [-];
beyond it the force is held."""
COST_PER_SAMPLE_VEHICLE = 0.008
"""Work of one Monte Carlo sample per vehicle of the train on one core, [s]: measured on the
regional train (400 samples of 5 vehicles, SEHB and conventional, each with every draw and with mu
alone, in 28 s on a 2-core machine shared with other work, before the two sets were stacked into
one integration; 12 s for the metro train's 400 samples of 4 after), rounded up. An estimate, not a
promise."""
T_MAX_FACTOR = 4.0
"""The integration runs to this many times the simplified stopping time (plus 30 s) before a train
that has not stopped counts as not stopping, [-]."""


# --- the resolved train ---------------------------------------------------------------------------


@dataclass(frozen=True)
class SehbHistory:
    """An SEHB vehicle's simulated brake force: times from the command [s], vehicle retarding force
    [N] (all discs, at the rail), the mean after the build-up [N], and the force against mu."""

    t: np.ndarray
    force: np.ndarray
    steady: float  # mean over the distance braked after the build-up (EN 14531-1 mean force) [N]
    t_a: float  # command to 10 % force [s]
    t_b: float  # 10 % to 90 % [s]
    t_e: float  # t_a + t_b / 2 [s]
    mu_nominal: float
    speed: np.ndarray = field(default_factory=lambda: np.array([]))  # vehicle speed [m/s]
    # the conventional counterpart's force over its mean against speed, after the build-up
    conventional_speed: np.ndarray = field(default_factory=lambda: np.array([0.0]))
    conventional_shape: np.ndarray = field(default_factory=lambda: np.array([1.0]))
    mu_grid: np.ndarray = field(default_factory=lambda: np.array([]))
    ratio_grid: np.ndarray = field(default_factory=lambda: np.array([]))
    source: str = ""
    metrics: dict[str, Any] = field(default_factory=dict)
    hold_checks: list[Check] = field(default_factory=list)  # the stop's hold (sehb_cli.verdicts)
    support_mean: float = 0.0  # measured supporting force after the build-up [N]
    seal_force: float = 0.0  # the supporting cylinder's Coulomb (seal) friction of the spec [N]


@dataclass(frozen=True)
class Unit:
    """One vehicle of the train, SI. ``kind`` is 'sehb' or 'conventional'."""

    name: str
    kind: str
    mass: float  # m_st [kg]
    rotating_mass: float  # m_rot [kg]
    length: float  # [m]
    axles: int
    offset: float  # its front behind the train's front [m]
    mu_scatter: float  # standard deviation / mean [-]
    t_a: float  # [s]
    t_ab: float  # build-up (conventional: t_ab; SEHB: its 10-90 % time t_b) [s]
    t_e: float  # equivalent response time [s]
    force_per_mu: float  # conventional: F_B / mu (units F_b 2 r_S / D) [N]
    mu_speeds: np.ndarray  # conventional mu(v): speeds [m/s]
    mu_values: np.ndarray  # and mu [-]
    ed_speeds: np.ndarray | None
    ed_forces: np.ndarray | None
    history: SehbHistory | None = None
    details: dict[str, Any] = field(default_factory=dict)
    mass_scatter: float = 0.0  # standard deviations over the nominal, for the Monte Carlo [-]
    response_scatter: float = 0.0
    sensor_scatter: float = 0.0
    seal_scatter: float = 0.0

    def mu_at(self, v: Any) -> Any:
        return np.interp(v, self.mu_speeds, self.mu_values)

    def mean_mu(self, v0: float) -> float:
        """mu averaged over the distance of a uniform deceleration from v0: int mu v dv / int v dv."""
        v = np.linspace(0.0, v0, 401)
        mu = self.mu_at(v)
        return float(np.trapezoid(mu * v, v) / np.trapezoid(v, v))


@dataclass(frozen=True)
class Train:
    """The resolved train: its vehicles and line, SI."""

    units: tuple[Unit, ...]
    speed: float
    braking: str
    davis: tuple[float, float, float]
    gradient_x: np.ndarray  # profile positions [m]
    gradient_cum: np.ndarray  # integral of the gradient (rising positive, [-]) over position [m]
    profile_start: float
    profile_end: float  # inf for a constant gradient
    start: float
    adhesion_speeds: np.ndarray
    adhesion_values: np.ndarray
    mu_common: float
    time_step: float
    source: str = ""
    notices: tuple[str, ...] = ()
    adhesion_scatter: float = 0.0  # standard deviation of the adhesion over its value [-]

    @property
    def length(self) -> float:
        return float(sum(u.length for u in self.units))

    @property
    def mass(self) -> float:
        return float(sum(u.mass for u in self.units))

    @property
    def dynamic_mass(self) -> float:
        return float(sum(u.mass + u.rotating_mass for u in self.units))

    def mean_gradient(self, front: Any, unit: Unit) -> Any:
        """The sine of the inclination (rising positive, [-]) averaged over the length of ``unit``
        with the train's front at ``front`` [m]: its height gain over its length (the gradient
        force on a vehicle whose mass is spread evenly along it is m g times this, exactly)."""
        a = front - unit.offset - unit.length
        b = front - unit.offset
        ga = np.interp(a, self.gradient_x, self.gradient_cum)
        gb = np.interp(b, self.gradient_x, self.gradient_cum)
        return (gb - ga) / unit.length

    def path_mean_gradient(self, start: float, distance: float, unit: Unit) -> float:
        """:meth:`mean_gradient` averaged over the front's path from ``start`` over ``distance``
        [m], exactly (the double integral of the piecewise-linear height profile), [-]."""
        if distance <= 0:
            return float(self.mean_gradient(np.array([start]), unit)[0])
        xs, cum = self.gradient_x, self.gradient_cum
        front, rear = start - unit.offset, start - unit.offset - unit.length
        ahead = _height_integral(front, front + distance, xs, cum)
        behind = _height_integral(rear, rear + distance, xs, cum)
        return (ahead - behind) / (unit.length * distance)

    def with_gradient(self, per_mille: float) -> Train:
        """The same train on a constant gradient (per mille, rising positive)."""
        x, cum = _profile(((0.0, per_mille),), math.inf, self.start - self.length)
        return dataclasses.replace(
            self, gradient_x=x, gradient_cum=cum, profile_start=-math.inf, profile_end=math.inf
        )


def _profile(
    points: tuple[tuple[float, float], ...], end: float, rear: float
) -> tuple[np.ndarray, np.ndarray]:
    """Positions and the cumulative integral of a piecewise-constant gradient (per mille rows,
    each from its position to the next, to ``end``); a constant one extends far both ways."""
    if len(points) == 1 and not math.isfinite(end):
        g = _sine(points[0][1])
        far = 1e7
        return np.array([-far, far]), np.array([-far * g, far * g])
    xs = [p[0] for p in points] + [end]
    cum = [0.0]
    for (x0, g), x1 in zip(points, xs[1:], strict=True):
        cum.append(cum[-1] + _sine(g) * (x1 - x0))
    return np.array(xs), np.array(cum)


def _sine(per_mille: float) -> float:
    """The sine of a gradient's inclination, sin(atan(i)) with i = per_mille / 1000 (rise over
    horizontal run), [-]: the gradient force is m g sin(theta) exactly, not the small-angle
    m g i (5.8e-3 more at the 80 per mille the spec accepts)."""
    i = per_mille / 1000.0
    return i / math.sqrt(1.0 + i * i)  # sin(atan(i))


def _height_integral(p: float, q: float, xs: np.ndarray, cum: np.ndarray) -> float:
    """The integral of the height profile (``cum`` over ``xs``, held beyond its ends as np.interp
    holds it) from ``p`` to ``q``, exact for its piecewise-linear shape (the trapezoid rule on its
    own nodes), [m^2]."""
    nodes = np.concatenate([[p], xs[(xs > p) & (xs < q)], [q]])
    return float(np.trapezoid(np.interp(nodes, xs, cum), nodes))


def _conventional_unit(
    v: TrainVehicle, name: str, offset: float, mass: float, rot: float, where: str = "", index: int = 0
) -> Unit:
    c = v.conventional
    assert c is not None
    # [RPA] / [EN1]: F_C = p_C A_C i_C eta_C - F_s,C; F_b = F_C i_rig eta_rig,dyn - F_s,rig;
    # F_B = F_b mu_m 2 r_S / D per brake unit
    f_c = (
        c.cylinder_pressure * c.cylinder_area * c.cylinder_ratio * c.cylinder_efficiency
        - c.cylinder_spring_force
    )
    f_b = f_c * c.rigging_ratio * c.rigging_efficiency - c.rigging_spring_force
    radius = c.friction_radius if c.friction_radius is not None else c.wheel_diameter / 2.0
    if f_b <= 0:
        raise SpecError(
            f"{where}vehicles[{index}].conventional ({name}): the pad force F_b = {f_b:,.0f} N is not "
            "positive; the return springs take the whole cylinder force (raise cylinder_pressure or lower "
            "the spring forces)",
            field=f"vehicles[{index}].conventional",
        )
    mu = np.array(c.mu)
    return Unit(
        name,
        "conventional",
        mass,
        rot,
        v.length,
        v.axles,
        offset,
        v.mu_scatter,
        c.t_a,
        c.t_ab,
        c.t_a + c.t_ab / 2.0,  # [EN1] t_e = t_a + t_ab / 2
        c.units * f_b * 2.0 * radius / c.wheel_diameter,
        mu[:, 0],
        mu[:, 1],
        *_ed(v),
        details={"cylinder_force": f_c, "pad_force": f_b},
    )


def _ed(v: TrainVehicle) -> tuple[np.ndarray | None, np.ndarray | None]:
    if v.ed_brake is None:
        return None, None
    table = np.array(v.ed_brake)
    return table[:, 0], table[:, 1]


def sehb_history(spec: Any, speed: float, source: str, with_grid: bool) -> SehbHistory:
    """Simulate one SEHB vehicle's stop from ``speed`` (:func:`sehb_cli.stop.run`) and return its
    brake force at the rail over time; ``with_grid`` adds the force against a constant mu."""
    from sehb_cli import stop

    s = stop.setup(spec, stop.StopOptions(speed=speed, compare=False))
    run = stop.run(s)
    m = run.metrics
    veh = s.vehicle
    discs = s.spec.vehicle.discs
    factor = discs * veh.lever  # retarding force at the rail per friction force of one disc
    if m["equivalent_response_time"] is None or m["friction_force_mean"] is None:
        raise ValidityError(
            f"{source}: the SEHB brake does not build up its force in the stop from {speed * 3.6:.0f} km/h "
            f"({speed:.1f} m/s); expected a vehicle spec whose brake passes sehb stop at that speed"
        )
    fr = s.spec.friction
    nominal = 0.5 * (fr.mu_min + fr.mu_max)
    # The conventional counterpart (the same vehicle with a calliper that holds its normal force,
    # as sehb stop compares): its force follows the spec's mu at the sliding speed and the pad
    # pressure of F_N = F_target / (2 mu_min) (stop.conventional), scaled to the SEHB's mean force.
    grid_v = np.linspace(0.0, speed, 81)
    if fr.model == "state-dependent":
        from sehb_cli.sizing import friction_model

        pressure = s.friction_target / (2.0 * fr.mu_min) / s.params.pad_area
        mu_v = np.asarray(
            friction_model(s.spec).mu(np.full_like(grid_v, pressure), grid_v * veh.lever), float
        )
    else:
        mu_v = np.full_like(grid_v, nominal)
    mean_mu = float(np.trapezoid(mu_v * grid_v, grid_v) / np.trapezoid(grid_v, grid_v))
    t = np.asarray(run.t, float)
    force = np.maximum(np.asarray(run.signals["friction_force"], float), 0.0) * factor
    v = np.asarray(run.speed, float)
    t90 = float(m["delay_time_t_a"]) + float(m["build_up_time_t_b"])
    after = t >= t90
    # the mean force over the distance braked after the build-up: int F v dt / int v dt
    steady = float(np.trapezoid(force[after] * v[after], t[after]) / np.trapezoid(v[after], t[after]))
    history = SehbHistory(
        t=t,
        force=force,
        steady=steady,
        t_a=float(m["delay_time_t_a"]),
        t_b=float(m["build_up_time_t_b"]),
        t_e=float(m["equivalent_response_time"]),
        mu_nominal=nominal,
        speed=v,
        conventional_speed=grid_v,
        conventional_shape=mu_v / mean_mu,
        source=source,
        metrics={k: m[k] for k in ("stopping_distance", "mean_deceleration", "peak_disc_temperature")},
        hold_checks=[c for c in stop.stop_checks(s, m, at_max_speed=False) if c.name in stop.HOLD_CHECKS],
        support_mean=float(np.mean(np.asarray(run.signals["support_force"], float)[after])),
        seal_force=float(s.spec.support_cylinder.coulomb_force),
    )
    if not with_grid:
        return history
    return force_ratio(history, spec, speed)


def force_ratio(history: SehbHistory, spec: Any, speed: float) -> SehbHistory:
    """The SEHB vehicle's mean brake force at constant mu on a grid around its nominal mu,
    relative to the force at the nominal mu (constant-mu stops, one batch integration)."""
    from sehb_cli import stop

    span = np.linspace(1 - MU_GRID_SPAN, 1 + MU_GRID_SPAN, MU_GRID)
    grid = np.unique(np.clip(history.mu_nominal * span, 0.05, 1.0))
    grid = np.unique(np.concatenate([grid, [history.mu_nominal]]))
    setups = [
        stop.setup(spec, stop.StopOptions(speed=speed, friction="constant", mu=float(mu), compare=False))
        for mu in grid
    ]
    metrics = stop.run_batch(setups)
    forces = np.array([m["friction_force_mean"] or 0.0 for m in metrics])
    ref = float(np.interp(history.mu_nominal, grid, forces))
    ratio = forces / ref if ref > 0 else np.ones_like(forces)
    # beyond the grid the force is held (the controller's reach is not extrapolated)
    return dataclasses.replace(history, mu_grid=grid, ratio_grid=ratio)


def resolve(
    spec: TrainSpec,
    base: Path | None = None,
    source: str = "",
    monte_carlo: bool = False,
    progress: Callable[[str], None] | None = None,
) -> Train:
    """The train of a validated spec: vehicle files loaded, each distinct SEHB vehicle simulated once."""
    from sehb_cli import io

    t = spec.train
    where = f"{source}: " if source else ""
    units: list[Unit] = []
    notices: list[str] = []
    histories: dict[str, tuple[Any, SehbHistory]] = {}
    offset = 0.0
    for i, v in enumerate(spec.vehicles):
        label = v.name or f"vehicle {i + 1}"
        if v.sehb is not None:
            path = Path(v.sehb) if base is None else (base / v.sehb)
            key = str(path.resolve())
            if key not in histories:
                if not path.exists():
                    raise SpecError(
                        f"{where}vehicles[{i}].sehb: '{v.sehb}': no such file ({path}; paths are "
                        "relative to the train file)",
                        field=f"vehicles[{i}].sehb",
                    )
                loaded = io.load_spec(path)
                if progress is not None:
                    progress(f"simulating the SEHB stop of {v.sehb} from {t.speed * 3.6:.0f} km/h")
                try:
                    history = sehb_history(loaded.spec, t.speed, v.sehb, monte_carlo)
                except ValidityError as exc:  # named as the train file's field that points to it
                    field_name = f"vehicles[{i}].sehb"
                    raise ValidityError(f"{where}{field_name}: {exc}", field=field_name) from None
                histories[key] = (loaded.spec, history)
                if t.speed > loaded.spec.vehicle.max_speed + 1e-9:
                    notices.append(
                        f"{v.sehb}: the train's {t.speed * 3.6:.0f} km/h is above the vehicle's max_speed "
                        f"{loaded.spec.vehicle.max_speed * 3.6:.0f} km/h its brake was sized for"
                    )
            vspec, history = histories[key]
            mass = vspec.vehicle.mass
            if v.mass is not None:
                raise SpecError(
                    f"{where}vehicles[{i}].mass: an SEHB vehicle's mass is its spec's vehicle.mass "
                    f"({mass / 1e3:g} t, which its brake was sized for); remove mass from the train entry",
                    field=f"vehicles[{i}].mass",
                )
            share = (
                v.rotating_mass_share
                if v.rotating_mass_share is not None
                else vspec.vehicle.rotary_inertia_factor - 1
            )
            rot = v.rotating_mass if v.rotating_mass is not None else share * mass
        else:
            assert v.mass is not None
            mass = v.mass
            rot = v.rotating_mass if v.rotating_mass is not None else (v.rotating_mass_share or 0.0) * mass
        for k in range(v.count):
            name = label if v.count == 1 else f"{label} {k + 1}"
            if v.sehb is not None:
                h = histories[key][1]
                unit = Unit(
                    name, "sehb", mass, rot, v.length, v.axles, offset, v.mu_scatter, h.t_a, h.t_b, h.t_e,
                    0.0, np.array([0.0]), np.array([h.mu_nominal]), *_ed(v), history=h,
                )  # fmt: skip
            else:
                unit = _conventional_unit(v, name, offset, mass, rot, where, i)
            unit = dataclasses.replace(
                unit,
                mass_scatter=v.mass_scatter,
                response_scatter=v.response_scatter,
                sensor_scatter=v.sensor_scatter if unit.kind == "sehb" else 0.0,
                seal_scatter=v.seal_scatter if unit.kind == "sehb" else 0.0,
            )
            units.append(unit)
            offset += v.length
    train_length = offset
    if isinstance(t.gradient, tuple):
        x, cum = _profile(t.gradient, float(t.profile_end or math.inf), t.start - train_length)
        p_start, p_end = t.gradient[0][0], float(t.profile_end or math.inf)
        if t.start - train_length < p_start - 1e-9:
            raise SpecError(
                f"{where}train.gradient: the profile starts at {p_start:g} m, ahead of the train's rear "
                f"at the command ({t.start - train_length:g} m = start - train length {train_length:g} m); "
                "expected a profile that begins under the whole train",
                field="train.gradient",
            )
    else:
        x, cum = _profile(((0.0, float(t.gradient)),), math.inf, t.start - train_length)
        p_start, p_end = -math.inf, math.inf
    adhesion = np.array(t.adhesion)
    return Train(
        tuple(units),
        t.speed,
        t.braking,
        (t.davis_a, t.davis_b, t.davis_c),
        x,
        cum,
        p_start,
        p_end,
        t.start,
        adhesion[:, 0],
        adhesion[:, 1],
        t.mu_common,
        t.time_step,
        source,
        tuple(notices),
        t.adhesion_scatter,
    )


# --- the simplified method (EN 14531-1) ------------------------------------------------------------


@dataclass(frozen=True)
class Simplified:
    """The EN 14531-1 mean-value result, SI."""

    forces: np.ndarray  # F_B,i [N]
    t_e_units: np.ndarray  # t_e,i [s]
    resistance: float  # mean running resistance F_Ra [N]
    gradient_force: float  # mean gradient force (retarding positive) [N]
    t_e: float  # [s]
    a_e: float  # [m/s^2]
    distance: float  # [m]
    adhesion_demand: np.ndarray  # per vehicle [-]


def mean_resistance(davis: tuple[float, float, float], v0: float, v_fin: float = 0.0) -> float:
    """[RPA] / [EN1] the running resistance A + B v + C v^2 averaged over the distance of a uniform
    deceleration: A + 2/3 B (v0^2 + v0 vf + vf^2) / (v0 + vf) + 1/2 C (v0^2 + vf^2)."""
    a, b, c = davis
    return a + 2.0 / 3.0 * b * (v0**2 + v0 * v_fin + v_fin**2) / (v0 + v_fin) + 0.5 * c * (v0**2 + v_fin**2)


def simplified(train: Train, speed: float | None = None) -> Simplified:
    """EN 14531-1: F_B,i, t_e,i; t_e, a_e and s of the train; the adhesion each vehicle's axles demand."""
    v0 = train.speed if speed is None else speed
    forces = np.array([_mean_force(u, v0) for u in train.units])
    t_es = np.array([u.t_e for u in train.units])
    resistance = mean_resistance(train.davis, v0)
    m_dyn = train.dynamic_mass
    distance = 0.0
    grad_force = 0.0
    for _ in range(50):  # the mean gradient over the front's path [start, start + s], by iteration
        grad_force = _mean_gradient_force(train, distance)
        f_ext = resistance + grad_force
        total = float(forces.sum()) + f_ext
        if total <= 0:
            raise ValidityError(
                f"{train.source + ': ' if train.source else ''}train.gradient: the train does not stop: "
                f"brake force {forces.sum():,.0f} N against a gradient force of {-grad_force:,.0f} N "
                "downhill; expected more brake force or a gentler gradient",
                field="train.gradient",
            )
        t_e = float((t_es * forces).sum() / total)  # [EN1] external forces with t_e = 0
        a_e = total / m_dyn  # [EN1] a_e = (sum F_B + F_ext) / m_dyn
        new = v0 * t_e + v0**2 / (2.0 * a_e)  # [EN1] s = v0 t_e + v0^2 / (2 a_e)
        if abs(new - distance) < 1e-10 * new:
            distance = new
            break
        distance = new
    masses = np.array([u.mass for u in train.units])
    rot = np.array([u.rotating_mass for u in train.units])
    demand = (forces - rot * a_e) / (masses * GRAVITY)  # [RPA] tau_req = (F_B,i - m_rot,i a_e) / (m_st,i g)
    return Simplified(forces, t_es, resistance, grad_force, t_e, a_e, distance, demand)


def _mean_force(u: Unit, v0: float) -> float:
    if u.kind == "conventional":
        return u.force_per_mu * u.mean_mu(v0)
    assert u.history is not None
    return u.history.steady


def _mean_gradient_force(train: Train, distance: float) -> float:
    """Retarding force of the gradient (rising positive) averaged over the front's path of
    ``distance``, exactly (it was a plain mean of 201 samples: 2.8e-3 off on a train that crosses a
    change of gradient), [N]."""
    return float(
        sum(u.mass * GRAVITY * train.path_mean_gradient(train.start, distance, u) for u in train.units)
    )


# --- the step-by-step method (EN 14531-2) ----------------------------------------------------------


@dataclass(frozen=True)
class Trajectory:
    """The time-step integration: per sample, stopping distance and time, and (for one sample) the
    history. Distances from the command, SI."""

    distance: np.ndarray  # [m]; nan where the train did not stop
    time: np.ndarray  # [s]
    peak_adhesion: np.ndarray  # (samples, vehicles) peak adhesion demand
    min_margin: np.ndarray  # (samples, vehicles) smallest available minus demanded adhesion
    capped: np.ndarray  # (samples, vehicles) whether the adhesion cap acted
    friction_energy: np.ndarray  # (samples, vehicles) energy into the friction brake [J]
    t: np.ndarray | None = None  # history of sample 0
    v: np.ndarray | None = None
    x: np.ndarray | None = None
    a: np.ndarray | None = None


def _build(u: Unit, t: float, right: bool = False) -> float:
    """The brake demand's build-up, as a fraction of the full demand: a conventional brake's ramp
    from t_a over t_ab [EN2]; an SEHB vehicle's simulated force over its mean after build-up (up to
    the end of its build-up; after it, its force against speed, see :class:`_Forces`). At a force
    that steps on (t_ab = 0) the value is its limit from the left, or with ``right`` from the
    right: the step that starts there sees the force on, the step that ends there off."""
    if u.history is not None:
        h = u.history
        return float(np.interp(t, h.t, h.force, right=h.steady)) / h.steady
    if t < u.t_a or (t == u.t_a and not right):
        return 0.0
    if u.t_ab <= 0:
        return 1.0
    return min((t - u.t_a) / u.t_ab, 1.0)


def _kinks(train: Train) -> list[float]:
    """The times where a force steps or bends: a conventional brake's t_a and t_a + t_ab, an SEHB
    vehicle's end of build-up (where its force changes from the history over time to the one over
    speed)."""
    out = []
    for u in train.units:
        if u.history is None:
            out += [u.t_a, u.t_a + u.t_ab]
        else:
            out.append(u.history.t_a + u.history.t_b)
    return sorted(set(out))


KINK_MERGE = 1e-6
"""A step of the fixed grid closer than this to a kink is merged into it, [s]: the kink is kept
exactly, so that a step never straddles a discontinuity."""


def _grid(train: Train, t_max: float) -> np.ndarray:
    dt = train.time_step
    grid = np.arange(0.0, t_max + dt, dt)
    kinks = np.array([k for k in _kinks(train) if 0 < k < t_max])
    if len(kinks):
        near = np.min(np.abs(grid[:, None] - kinks[None, :]), axis=1) <= KINK_MERGE
        near[0] = False  # the command stays
        grid = np.unique(np.concatenate([grid[~near], kinks]))
    return grid


@dataclass(frozen=True)
class Draws:
    """One batch of Monte Carlo draws, each a factor on its nominal value, (samples, vehicles) or
    (samples,): the friction coefficient, the mass ready for service (the load), the response times
    (t_a and the build-up), the SEHB's friction force through its force measurement (sensor and
    seal friction; 1 for a conventional brake), and the available adhesion (the whole train). None:
    nominal."""

    mu: np.ndarray
    mass: np.ndarray | None = None
    response: np.ndarray | None = None
    force: np.ndarray | None = None
    adhesion: np.ndarray | None = None


def _ramp(t: float, t_a: np.ndarray, t_ab: np.ndarray, right: bool) -> np.ndarray:
    """:func:`_build` of a conventional brake whose t_a and t_ab differ between samples."""
    on = (t > t_a) | ((t == t_a) & right)
    ramp = np.where(t_ab > 0, (t - t_a) / np.where(t_ab > 0, t_ab, 1.0), 1.0)
    return np.where(on, np.minimum(ramp, 1.0), 0.0)


class _Forces:
    """Every force on the train for a batch of samples; ``factors`` (samples, vehicles) scale each
    vehicle's friction coefficient, ``draws`` the rest of what a Monte Carlo draws."""

    def __init__(
        self, train: Train, factors: np.ndarray, sehb_as_conventional: bool, draws: Draws | None = None
    ):
        self.train = train
        self.units = train.units
        self.n = factors.shape[0]
        self.factors = factors
        base = np.array([u.mass for u in train.units])
        self.rot = np.array([u.rotating_mass for u in train.units])
        d = draws if draws is not None else Draws(factors)
        self.masses = base * (d.mass if d.mass is not None else np.ones_like(factors))
        self.m_dyn = (self.masses + self.rot).sum(axis=1)
        self.response = d.response
        self.adhesion = np.ones(self.n) if d.adhesion is None else d.adhesion
        self.service = train.braking == "service"
        # per vehicle: the friction brake's actual force over its nominal, at the sample's mu
        self.sehb = [i for i, u in enumerate(self.units) if u.kind == "sehb"]
        self.conv = [i for i, u in enumerate(self.units) if u.kind == "conventional"]
        scale = np.array(factors, dtype=float)
        if not sehb_as_conventional:
            for i in self.sehb:
                h = self.units[i].history
                assert h is not None
                if len(h.mu_grid):
                    scale[:, i] = np.interp(h.mu_nominal * factors[:, i], h.mu_grid, h.ratio_grid)
                else:
                    scale[:, i] = 1.0
                if d.force is not None:  # the controller holds the measured force, not the actual
                    scale[:, i] *= d.force[:, i]
        self.scale = scale
        self.nominal = np.array([_mean_force(u, train.speed) for u in self.units])
        # An SEHB vehicle's force over its mean after its build-up, against speed: the controlled
        # force varies only with what the speed changes (mu over the sliding speed, the seal and
        # spring forces the controller does not see), and the train passes through the same
        # speeds as the vehicle alone, at its own pace.
        self.after = {}
        for i in self.sehb:
            h = self.units[i].history
            assert h is not None
            keep = h.t >= h.t_a + h.t_b
            speed, force = h.speed[keep][::-1], h.force[keep][::-1] / h.steady
            if len(speed) > 1000:  # ascending speeds, thinned for the look-up
                idx = np.unique(np.linspace(0, len(speed) - 1, 1000).astype(int))
                speed, force = speed[idx], force[idx]
            if sehb_as_conventional:  # the counterpart's force follows mu(v), not the controller
                speed, force = h.conventional_speed, h.conventional_shape
            self.after[i] = (h.t_a + h.t_b, speed, force)

    def _builds(self, t: float, right: bool) -> np.ndarray:
        """Each vehicle's build-up (samples, vehicles) at time t; with response-time draws a
        conventional brake's t_a and t_ab, and an SEHB vehicle's history over time, stretched by
        the sample's factor."""
        if self.response is None:
            build = np.array([_build(u, t, right) for u in self.units])
            return np.broadcast_to(build, (self.n, len(self.units)))
        out = np.empty((self.n, len(self.units)))
        for i, u in enumerate(self.units):
            f = self.response[:, i]
            if u.history is not None:
                h = u.history
                out[:, i] = np.interp(t / f, h.t, h.force, right=h.steady) / h.steady
            else:
                out[:, i] = _ramp(t, u.t_a * f, u.t_ab * f, right)
        return out

    def __call__(
        self, t: float, x: np.ndarray, v: np.ndarray, right: bool = False
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Deceleration (samples,), each vehicle's brake force at the rail and its friction part
        (samples, vehicles), where the adhesion caps it, and the force the brake asks before the
        cap, at time t (at a kink its limit from the left, or with ``right`` from the right), the
        front's position x and speed v."""
        units = self.units
        vp = np.maximum(v, 0.0)
        build = self._builds(t, right)
        demand = np.empty((self.n, len(units)))
        for i, u in enumerate(units):
            if u.kind == "conventional":
                demand[:, i] = build[:, i] * u.force_per_mu * u.mu_at(vp)  # nominal mu(v)
            else:
                t90, speed, shape = self.after[i]
                end = t90 if self.response is None else t90 * self.response[:, i]
                after = (t > end) | ((t == end) & right)
                demand[:, i] = np.where(after, np.interp(vp, speed, shape), build[:, i]) * self.nominal[i]
        ed = np.zeros_like(demand)
        if self.service:
            for i, u in enumerate(units):
                if u.ed_speeds is not None and u.ed_forces is not None:
                    ed[:, i] = np.minimum(np.interp(vp, u.ed_speeds, u.ed_forces), demand[:, i])
        friction = (demand - ed) * self.scale  # friction supplies the rest of the demand
        asked = ed + friction
        a, b, c = self.train.davis
        resistance = np.where(v > 0, a + b * vp + c * vp**2, 0.0)
        grad = np.empty_like(asked)
        for i, u in enumerate(units):
            grad[:, i] = self.masses[:, i] * GRAVITY * self.train.mean_gradient(x, u)
        external = resistance + grad.sum(axis=1)
        # The adhesion caps the force between wheel and rail, F_i - m_rot,i a (the brake also
        # decelerates the rotating masses): the definition of the adhesion demand, [RPA]
        # tau = (F_i - m_rot,i a) / (m_st,i g), so that a vehicle is capped exactly where its demand
        # exceeds the adhesion. A capped vehicle brakes with limit + m_rot,i a, and a depends on
        # it: solved for the set of capped vehicles, which only grows as a falls (at most one pass
        # per vehicle). Ideal wheel-slide protection holds a capped axle at the limit.
        adhesion = np.interp(vp, self.train.adhesion_speeds, self.train.adhesion_values) * self.adhesion
        limit = adhesion[:, None] * (self.masses * GRAVITY)  # per vehicle: adhesion x axle load x axles
        decel = (asked.sum(axis=1) + external) / self.m_dyn  # none capped: the common case
        capped = asked - self.rot * decel[:, None] > limit
        while capped.any():
            free = np.where(capped, 0.0, asked).sum(axis=1)
            held = np.where(capped, limit, 0.0).sum(axis=1)
            inertia = np.where(capped, self.rot, 0.0).sum(axis=1)
            decel = (free + held + external) / (self.m_dyn - inertia)
            now = capped | (asked - self.rot * decel[:, None] > limit)
            if np.array_equal(now, capped):
                break
            capped = now
        force = np.where(capped, limit + self.rot * decel[:, None], asked)
        friction = np.where(capped, np.maximum(force - ed, 0.0), friction)
        return decel, force, friction, capped, asked


def integrate(
    train: Train,
    factors: np.ndarray | None = None,
    sehb_as_conventional: bool = False,
    record: bool = False,
    t_max: float | None = None,
    draws: Draws | None = None,
) -> Trajectory:
    """EN 14531-2 step by step: dv/dt = -(sum F_i(t, v) + F_R(v) + sum m_i g sin_i(x)) / m_dyn,
    dx/dt = v, from the command at v0 to standstill, for every row of ``factors`` (the friction
    coefficient of each vehicle over its mean; default one sample at the mean) and of ``draws``
    (the Monte Carlo's other factors; default nominal)."""
    n_units = len(train.units)
    if factors is None:
        factors = np.ones((1, n_units))
    forces = _Forces(train, factors, sehb_as_conventional, draws)
    if t_max is None:
        est = simplified(train)
        t_max = T_MAX_FACTOR * (est.t_e + train.speed / est.a_e) + 30.0
    grid = _grid(train, t_max)
    n = factors.shape[0]
    x = np.full(n, train.start)
    v = np.full(n, train.speed)
    done = np.zeros(n, bool)
    s_stop = np.full(n, np.nan)
    t_stop = np.full(n, np.nan)
    masses = forces.masses
    peak = np.zeros((n, n_units))
    margin = np.full((n, n_units), np.inf)
    capped_any = np.zeros((n, n_units), bool)
    energy = np.zeros((n, n_units))
    hist_t, hist_v, hist_x, hist_a = [], [], [], []

    kinks = set(_kinks(train))

    def evaluate(
        t: float, xx: np.ndarray, vv: np.ndarray, active: np.ndarray, right: bool
    ) -> tuple[np.ndarray, np.ndarray]:
        decel, _, friction, capped, asked = forces(t, xx, vv, right)
        # the adhesion the brake asks for (before the cap): (F_i - m_rot,i a) / (m_st,i g); above
        # the adhesion exactly where the cap acts
        demand = wheel_adhesion_demand(asked, forces.rot, decel[:, None], masses)
        avail = np.interp(np.maximum(vv, 0), train.adhesion_speeds, train.adhesion_values)
        avail = (avail * forces.adhesion)[:, None]
        peak[active] = np.maximum(peak[active], demand[active])
        margin[active] = np.minimum(margin[active], (avail - demand)[active])
        capped_any[active] |= capped[active]
        return decel, friction

    # each step starts from the forces' limit from the right of its start and ends on their limit
    # from the left of its end: a force that steps on at a kink (t_ab = 0) is integrated exactly
    decel0, friction0 = evaluate(0.0, x, v, ~done, right=True)
    for k in range(len(grid) - 1):
        t0, t1 = float(grid[k]), float(grid[k + 1])
        h = t1 - t0
        active = ~done
        if not active.any():
            break
        # classical Runge-Kutta (4th order) on y = (x, v), dv/dt = -decel
        k1v = -decel0
        k1x = v
        d2 = forces(t0 + h / 2, x + h / 2 * k1x, v + h / 2 * k1v)[0]
        k2v, k2x = -d2, v + h / 2 * k1v
        d3 = forces(t0 + h / 2, x + h / 2 * k2x, v + h / 2 * k2v)[0]
        k3v, k3x = -d3, v + h / 2 * k2v
        d4 = forces(t1, x + h * k3x, v + h * k3v, right=False)[0]
        k4v, k4x = -d4, v + h * k3v
        v_new = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        x_new = x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
        stopping = active & (v_new <= 0)
        if stopping.any():
            # the last step to standstill: the deceleration over the step as constant, v^2 / (2 a)
            a_step = (v[stopping] - v_new[stopping]) / h
            tau = v[stopping] / a_step
            s_stop[stopping] = x[stopping] + v[stopping] ** 2 / (2 * a_step) - train.start
            t_stop[stopping] = t0 + tau
            done |= stopping
        moving = active & ~stopping
        energy[moving] += 0.5 * (friction0[moving] * v[moving, None]) * h
        x = np.where(moving, x_new, x)
        v = np.where(moving, v_new, np.where(stopping, 0.0, v))
        decel0, friction0 = evaluate(t1, x, v, moving, right=False)
        energy[moving] += 0.5 * (friction0[moving] * v[moving, None]) * h
        if t1 in kinks:  # the next step starts from the right of the kink
            decel0, friction0 = evaluate(t1, x, v, moving, right=True)
        if record:
            hist_t.append(t1)
            hist_v.append(float(v[0]))
            hist_x.append(float(x[0] - train.start))
            hist_a.append(float(decel0[0]))
    if record:
        hist_t.insert(0, 0.0)
        hist_v.insert(0, train.speed)
        hist_x.insert(0, 0.0)
        hist_a.insert(
            0, float(forces(0.0, np.array([train.start]), np.array([train.speed]), right=True)[0][0])
        )
        if done[0]:
            hist_t[-1], hist_v[-1], hist_x[-1] = float(t_stop[0]), 0.0, float(s_stop[0])
    return Trajectory(
        s_stop,
        t_stop,
        peak,
        margin,
        capped_any,
        energy,
        *((np.array(hist_t), np.array(hist_v), np.array(hist_x), np.array(hist_a)) if record else ()),
    )


# --- equivalent braked weight percentage (ETCS conversion model) -----------------------------------

LAMBDA_RANGE = (30.0, 250.0)
"""[S026] 3.13.3.2: the conversion model holds for braked weight percentages 30 to 250 %."""
CONVERSION_MAX_SPEED = 200.0 / 3.6
"""[S026] 3.13.3.2: and for speeds up to 200 km/h, [m/s]."""
CONVERSION_MAX_LENGTH = 900.0
"""[S026] 3.13.3.2: and passenger trains up to 900 m, [m]."""
_BANDS = (0.0, 100.0, 120.0, 150.0, 180.0)
"""[S026] 3.13.3.4: the speed bands [km/h] of the deceleration steps above V_lim."""
_COEFFICIENTS = (
    (0.0663, 4.72e-3, 6.1e-5, -6.3e-7),
    (0.13, 5.14e-3, -4.54e-6, 2.73e-7),
    (0.0479, 5.81e-3, -6.76e-6, 5.58e-8),
    (0.048, 5.52e-3, -3.85e-6, 3e-8),
    (0.0559, 5.06e-3, 1.66e-6, 3.23e-9),
)
"""[S026] 3.13.3.4 table: AD_n = a0 + a1 lambda + a2 lambda^2 + a3 lambda^3 for the bands n = 1..5."""


def conversion_deceleration(lam: float) -> tuple[np.ndarray, np.ndarray]:
    """[S026] 3.13.3.4: A_brake_emergency(V) of braked weight percentage ``lam`` as a step function:
    the lower band edges [m/s] and the deceleration from each edge up [m/s^2].

    Below V_lim = 16.85 lambda^0.428 km/h the deceleration is AD_0 = 0.0075 lambda + 0.076; above,
    the band's polynomial; a band that V_lim cuts takes its polynomial from V_lim on (as in
    cesarBLG/ETCS conversion_acceleration())."""
    v_lim = 16.85 * lam**0.428
    steps = {0.0: 0.0075 * lam + 0.076}
    ad = [a0 + a1 * lam + a2 * lam**2 + a3 * lam**3 for a0, a1, a2, a3 in _COEFFICIENTS]
    edges = (*_BANDS[1:], math.inf)
    for n, (lo, hi) in enumerate(zip(_BANDS, edges, strict=True)):
        if v_lim >= hi:
            continue
        steps[max(lo, v_lim)] = ad[n]
    speeds = np.array(sorted(steps)) / 3.6
    return speeds, np.array([steps[k] for k in sorted(steps)])


def conversion_time(length: float) -> float:
    """[S026] 3.13.3.3: T_brake_emergency_cm0 of a passenger train braked in P:
    T_brake_basic_eb = a + b (L / 100) + c (L / 100)^2 with a = 2.30, b = 0, c = 0.17 s and
    L = max(400 m, train length), [s]."""
    ell = max(400.0, length) / 100.0
    return 2.30 + 0.0 * ell + 0.17 * ell**2


def conversion_distance(lam: float, v0: float, length: float) -> float:
    """Stopping distance of the conversion model on level track: v0 T_be + int v dv / A(v), [m]."""
    speeds, decel = conversion_deceleration(lam)
    edges = np.append(speeds, math.inf)
    s = v0 * conversion_time(length)
    for lo, hi, a in zip(edges[:-1], edges[1:], decel, strict=True):
        top = min(hi, v0)
        if top > lo:
            s += (top**2 - lo**2) / (2.0 * a)
    return float(s)


def equivalent_lambda(distance: float, v0: float, length: float) -> tuple[float | None, str]:
    """The braked weight percentage whose ETCS conversion model gives ``distance`` from ``v0``, and
    why there is none (outside the model's range) when there is none."""
    from scipy.optimize import brentq

    if v0 > CONVERSION_MAX_SPEED + 1e-9:
        return None, f"the conversion model holds up to {CONVERSION_MAX_SPEED * 3.6:.0f} km/h"
    if length > CONVERSION_MAX_LENGTH:
        return None, f"the conversion model holds for trains up to {CONVERSION_MAX_LENGTH:.0f} m"
    lo, hi = LAMBDA_RANGE
    s_lo, s_hi = conversion_distance(lo, v0, length), conversion_distance(hi, v0, length)
    if distance > s_lo:
        return None, f"below {lo:.0f} % (the distance exceeds the model's {s_lo:,.0f} m at {lo:.0f} %)"
    if distance < s_hi:
        return (
            None,
            f"above {hi:.0f} % (the distance is shorter than the model's {s_hi:,.0f} m at {hi:.0f} %)",
        )
    lam = brentq(lambda x: conversion_distance(x, v0, length) - distance, lo, hi, xtol=1e-6)
    return float(lam), ""


# --- Monte Carlo ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TrainChunk:
    """One Monte Carlo task: the resolved train and standard normal draws (samples, columns): the
    friction coefficient's common part and each vehicle's own first (as before any other draw, so
    that the same seed gives the same mu), then the adhesion, and each vehicle's mass, response
    time, force sensor and seal friction (see :func:`draw_names`)."""

    index: int
    train: Train
    values: np.ndarray


DRAWS = (
    {
        "name": "mu",
        "field": "vehicles.mu_scatter",
        "default": 0.1,
        "distribution": "mu_i = mean (1 + sigma (sqrt(c) z_0 + sqrt(1 - c) z_i)), c = train.mu_common, "
        "clipped to 0.3 to 2 times the mean",
        "applies_to": "every vehicle: a conventional brake's force in proportion; an SEHB vehicle through "
        "its force against mu (constant-mu stops), which its controller holds",
        "source": "assumption, stated: a pad's mu within about +-30 % of its mean at three standard "
        "deviations (the scatter between pads, temperature and wetness); the SEHB's spec band mu_min to "
        "mu_max spans the same",
    },
    {
        "name": "adhesion",
        "field": "train.adhesion_scatter",
        "default": 0.1,
        "distribution": "adhesion(v) x (1 + sigma z), one z for the whole train (one rail), clipped to "
        "0.3 to 2",
        "applies_to": "every vehicle's adhesion cap and margin",
        "source": "assumption, stated: the day-to-day scatter of a dry to damp rail about the adhesion the "
        "train file states (a wet or contaminated rail is a case of its own, not a tail of this one)",
    },
    {
        "name": "mass",
        "field": "vehicles.mass_scatter",
        "default": 0.05,
        "distribution": "m_st,i x (1 + sigma z_i), clipped to 0.7 to 1.3; the rotating mass and the "
        "brake force held (no load-weighing)",
        "applies_to": "every vehicle: its inertia, gradient force and axle load",
        "source": "assumption, stated: a regional or metro car's passenger load is about 10 to 25 % of its "
        "mass in working order (EN 15663:2017 defines the load cases), taken as +-10 % at two standard "
        "deviations about the stated mass",
    },
    {
        "name": "response",
        "field": "vehicles.response_scatter",
        "default": 0.08,
        "distribution": "t_a and the build-up x (1 + sigma z_i), clipped to 0.5 to 1.5 (an SEHB "
        "vehicle's simulated force over time stretched by the factor)",
        "applies_to": "every vehicle",
        "source": "EN 15355 (UIC 540): a distributor's brake-cylinder filling time in P is 3 to 5 s, "
        "+-25 % about 4 s, read as three standard deviations; the SEHB taken alike (assumption)",
    },
    {
        "name": "sensor",
        "field": "vehicles.sensor_scatter",
        "default": 0.01,
        "distribution": "the measured supporting force x (1 + sigma z_i); the controller holds the "
        "measured force, so the actual one is 1 / (1 + sigma z_i) of it",
        "applies_to": "SEHB vehicles (a conventional brake measures no force)",
        "source": "assumption, stated: pressure transducers of the 0.5 % full-scale class, read at about "
        "half scale, 1 % of the reading (the paper does not state its sensors)",
    },
    {
        "name": "seal",
        "field": "vehicles.seal_scatter",
        "default": 0.5,
        "distribution": "the supporting cylinder's Coulomb friction F_c x (1 + sigma z_i), at least 0; "
        "the measured force carries it, so the actual force is short of the measured one by its "
        "difference over the mean supporting force",
        "applies_to": "SEHB vehicles",
        "source": "assumption, stated: a seal's friction scatters by tens of per cent with pressure, "
        "temperature and wear, and the paper gives only a breakaway force (docs/assumptions.md, "
        "NOTES 6: 'the breakaway force itself is uncertain in a real brake')",
    },
)
"""What the train's Monte Carlo draws, each with its field in the train file, its default
standard deviation, its distribution, where it acts and its source (the JSON's ``draws``)."""

FACTOR_RANGES = {"adhesion": (0.3, 2.0), "mass": (0.7, 1.3), "response": (0.5, 1.5), "force": (0.5, 1.5)}
"""Each draw's factor is clipped to this range of its nominal, [-] (a normal tail beyond is no
vehicle); mu's is :data:`MU_FACTOR_RANGE`."""


def draw_names(train: Train) -> list[str]:
    """The columns of a chunk's draws, in order."""
    n = range(len(train.units))
    return [
        "train.mu_common",
        *(f"vehicles[{i}].mu" for i in n),
        "train.adhesion",
        *(f"vehicles[{i}].{kind}" for kind in ("mass", "response", "sensor", "seal") for i in n),
    ]


def mu_factors(train: Train, z: np.ndarray) -> np.ndarray:
    """Each vehicle's friction coefficient over its mean: 1 + sigma_i (sqrt(c) z_0 + sqrt(1 - c) z_i)."""
    sigma = np.array([u.mu_scatter for u in train.units])
    c = train.mu_common
    mix = math.sqrt(c) * z[:, :1] + math.sqrt(1.0 - c) * z[:, 1 : 1 + len(train.units)]
    return np.clip(1.0 + sigma * mix, *MU_FACTOR_RANGE)


def draws_of(train: Train, z: np.ndarray) -> Draws:
    """Every factor a chunk's standard normal draws ``z`` (columns of :func:`draw_names`) give."""
    n = len(train.units)
    units = train.units

    def block(k: int) -> np.ndarray:
        return z[:, 2 + n + k * n : 2 + n + (k + 1) * n]

    def sigma(name: str) -> np.ndarray:
        return np.array([getattr(u, name) for u in units])

    mass = np.clip(1.0 + sigma("mass_scatter") * block(0), *FACTOR_RANGES["mass"])
    response = np.clip(1.0 + sigma("response_scatter") * block(1), *FACTOR_RANGES["response"])
    measured = 1.0 + sigma("sensor_scatter") * block(2)
    seal = np.maximum(sigma("seal_scatter") * block(3), -1.0) * np.array(
        [u.history.seal_force if u.history is not None else 0.0 for u in units]
    )
    support = np.array([u.history.support_mean if u.history is not None else 1.0 for u in units])
    # the controller holds the measured supporting force: the actual one is the measured one over
    # the sensor's factor, less the seal friction's difference from the spec's (which the measured
    # force carries and the model at the nominal seal already holds)
    force = np.clip(1.0 / measured - seal / np.maximum(support, 1.0), *FACTOR_RANGES["force"])
    adhesion = np.clip(1.0 + train.adhesion_scatter * z[:, 1 + n], *FACTOR_RANGES["adhesion"])
    return Draws(mu_factors(train, z), mass, response, force, adhesion)


def run_train_chunk(chunk: TrainChunk) -> list[dict[str, Any]]:
    """Stopping distances of the SEHB train and of the same train with conventional brakes, for
    every sample of the chunk: with mu alone drawn (``sehb``, ``conventional``) and with every draw
    (``sehb_every``, ``conventional_every``; the conventional counterpart has no force measurement
    to draw). Both sets of a brake in one vectorised integration (the mu-alone rows first)."""
    train = chunk.train
    every = draws_of(train, chunk.values)
    n = len(chunk.values)
    t_max = _t_max(train)

    def stacked(force: bool) -> Draws:
        def both(values: np.ndarray | None) -> np.ndarray | None:
            return None if values is None else np.concatenate([np.ones_like(values), values])

        return Draws(
            np.concatenate([every.mu, every.mu]),
            both(every.mass),
            both(every.response),
            both(every.force) if force else None,
            both(every.adhesion),
        )

    sehb_draws, conv_draws = stacked(True), stacked(False)
    sehb = integrate(train, sehb_draws.mu, t_max=t_max, draws=sehb_draws).distance
    conv = integrate(train, conv_draws.mu, sehb_as_conventional=True, t_max=t_max, draws=conv_draws).distance
    columns = {
        "sehb": sehb[:n],
        "conventional": conv[:n],
        "sehb_every": sehb[n:],
        "conventional_every": conv[n:],
    }
    return [{key: None if math.isnan(d[k]) else float(d[k]) for key, d in columns.items()} for k in range(n)]


def _t_max(train: Train) -> float:
    est = simplified(train)
    return T_MAX_FACTOR * (est.t_e + train.speed / est.a_e) + 30.0


def estimated_time(samples: int, vehicles: int, workers: int) -> float:
    """Estimated wall time of a Monte Carlo, [s]: samples times vehicles times the cost of one,
    over the workers (the SEHB vehicles' stops simulated before it are not counted)."""
    return samples * vehicles * COST_PER_SAMPLE_VEHICLE / max(workers, 1)


def check_cost(samples: int, vehicles: int, workers: int, confirmed: bool) -> None:
    """Refuse, before any work, fewer than two samples, and a Monte Carlo estimated above
    :data:`sehb_cli.sweep.MAX_UNASKED_TIME` unless ``confirmed`` (--yes), as ``sehb sweep`` does."""
    from sehb_cli import sweep

    if samples < 2:
        raise ValidityError(
            f"--samples: {samples}; expected a whole number >= 2 (0 for no Monte Carlo)", field="--samples"
        )
    estimate = estimated_time(samples, vehicles, workers)
    if estimate > sweep.MAX_UNASKED_TIME and not confirmed:
        raise ValidityError(
            f"--samples: {samples:,} samples of a train of {vehicles} vehicles take about "
            f"{sweep.duration(estimate)} on {workers} process{'es' if workers > 1 else ''} (estimate: "
            f"{COST_PER_SAMPLE_VEHICLE * 1e3:g} ms per sample, vehicle and core), above the "
            f"{sweep.duration(sweep.MAX_UNASKED_TIME)} a run takes unasked; add --yes to run it, or fewer "
            "samples, or more --jobs",
            field="--samples",
        )


@dataclass
class Distribution:
    """Stopping distances over the samples, [m]."""

    values: np.ndarray

    def to_dict(self) -> dict[str, Any]:
        v = self.values[np.isfinite(self.values)]
        if not len(v):
            return {"samples": len(self.values), "stopped": 0}
        p5, p50, p95 = (float(np.quantile(v, q)) for q in (0.05, 0.5, 0.95))
        return {
            "samples": len(self.values),
            "stopped": len(v),
            "mean": float(v.mean()),
            "std": float(v.std(ddof=1)) if len(v) > 1 else 0.0,
            "p5": p5,
            "median": p50,
            "p95": p95,
            "spread": (p95 - p5) / p50,
            "min": float(v.min()),
            "max": float(v.max()),
        }


@dataclass
class MonteCarlo:
    """The stopping-distance distributions: ``sehb`` and ``conventional`` with the friction
    coefficient alone drawn (what this result held from its first version), ``sehb_every`` and
    ``conventional_every`` with every draw of :data:`DRAWS`."""

    samples: int
    seed: int
    executor: str
    sehb: Distribution
    conventional: Distribution
    wall_time: float
    sehb_every: Distribution | None = None
    conventional_every: Distribution | None = None
    draws: tuple[dict[str, Any], ...] = ()

    def to_dict(self) -> dict[str, Any]:
        mu_alone = {"sehb": self.sehb.to_dict(), "conventional": self.conventional.to_dict()}
        every = None
        if self.sehb_every is not None and self.conventional_every is not None:
            every = {"sehb": self.sehb_every.to_dict(), "conventional": self.conventional_every.to_dict()}
        return {
            "samples": self.samples,
            "seed": self.seed,
            "executor": self.executor,
            "wall_time": self.wall_time,
            **mu_alone,  # the keys of the first version: mu alone drawn
            "mu_alone": mu_alone,
            "every_draw": every,
            "draws": [dict(d) for d in self.draws],
            "spread_definition": "(p95 - p5) / median of the stopping distance",
        }


def monte_carlo(
    train: Train,
    samples: int,
    seed: int = 1,
    *,
    jobs: int = 1,
    scheduler: str | None = None,
    chunk_size: int = 250,
    on_done: Callable[[Any], None] | None = None,
) -> MonteCarlo:
    """The stopping-distance distribution over every draw of :data:`DRAWS` (each vehicle's
    friction coefficient, independent between vehicles with the train's common share; the
    adhesion; each vehicle's mass, response time, and an SEHB vehicle's force sensor and seal
    friction), and over mu alone beside it, drawn, chunked and run as ``sehb sweep`` does
    (:func:`sehb_cli.sweep.draw`, :func:`sehb_cli.sweep.execute`: this process, local processes or
    a Dask cluster give the same numbers)."""
    import time

    from sehb_cli import sweep

    if samples < 2:
        raise ValidityError(f"--samples: {samples}; expected a whole number >= 2 (0 for no Monte Carlo)")
    names = draw_names(train)
    variations = [sweep.Variation(name, "normal", (0.0, 1.0), f"{name}=normal(0, 1)") for name in names]
    z = sweep.draw(variations, samples, seed)
    chunks = [
        TrainChunk(i // chunk_size, train, z[i : i + chunk_size]) for i in range(0, samples, chunk_size)
    ]
    start = time.perf_counter()
    done = [0]

    def count(chunk: Any) -> None:
        done[0] += len(chunk.values)
        if on_done is not None:
            on_done(chunk)

    try:
        results, executor = sweep.execute(
            chunks,  # type: ignore[arg-type]  # any chunk with an index, run by ``worker``
            jobs=jobs,
            scheduler=scheduler,
            on_done=count,
            worker=run_train_chunk,
        )
    except KeyboardInterrupt as exc:  # the workers are stopped by then (sweep.execute)
        from sehb_cli.errors import Interrupted, interrupted_by

        how = interrupted_by(exc).removeprefix("interrupted ")
        raise Interrupted(
            f"Monte Carlo interrupted {how} after {done[0]} of {samples} samples "
            f"({time.perf_counter() - start:.1f} s); nothing written"
        ) from None
    rows = sweep.collect(chunks, results)  # type: ignore[arg-type]
    wall = time.perf_counter() - start

    def column(key: str) -> Distribution:
        return Distribution(np.array([math.nan if r[key] is None else r[key] for r in rows]))

    defaults = {
        "mu": [u.mu_scatter for u in train.units],
        "adhesion": [train.adhesion_scatter],
        "mass": [u.mass_scatter for u in train.units],
        "response": [u.response_scatter for u in train.units],
        "sensor": [u.sensor_scatter for u in train.units if u.kind == "sehb"],
        "seal": [u.seal_scatter for u in train.units if u.kind == "sehb"],
    }
    draws = tuple({**d, "sigma": sorted(set(defaults[d["name"]]))} for d in DRAWS)
    return MonteCarlo(
        samples,
        seed,
        executor,
        column("sehb"),
        column("conventional"),
        wall,
        column("sehb_every"),
        column("conventional_every"),
        draws,
    )


# --- the result -------------------------------------------------------------------------------------


@dataclass
class TrainResult:
    train: Train
    simple: Simplified
    steps: Trajectory
    level: Trajectory | None
    lambda_equivalent: float | None
    lambda_note: str
    checks: list[Check]
    monte_carlo: MonteCarlo | None = None
    notices: list[str] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    @property
    def stopping_distance(self) -> float | None:
        d = float(self.steps.distance[0])
        return None if math.isnan(d) else d

    @property
    def difference(self) -> float | None:
        """(time-step - simplified) / simplified, [-]."""
        d = self.stopping_distance
        return None if d is None else (d - self.simple.distance) / self.simple.distance

    def vehicles(self) -> list[dict[str, Any]]:
        avail = float(np.min(self.train.adhesion_values))
        out = []
        for i, u in enumerate(self.train.units):
            demand = float(self.simple.adhesion_demand[i])
            out.append(
                {
                    "name": u.name,
                    "brake": u.kind,
                    "mass": u.mass,
                    "rotating_mass": u.rotating_mass,
                    "length": u.length,
                    "axles": u.axles,
                    "brake_force": float(self.simple.forces[i]),
                    "t_e": u.t_e,
                    "t_a": u.t_a,
                    "build_up_time": u.t_ab,
                    "adhesion_demand": demand,
                    "adhesion_margin": avail - demand,
                    "adhesion_demand_peak": float(self.steps.peak_adhesion[0, i]),
                    "adhesion_margin_min": float(self.steps.min_margin[0, i]),
                    "adhesion_capped": bool(self.steps.capped[0, i]),
                    "friction_energy": float(self.steps.friction_energy[0, i]),
                    "source": u.history.source if u.history is not None else None,
                }
            )
        return out

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of ``sehb train --json`` (a public contract), SI units."""
        t, s = self.train, self.simple
        return {
            "speed": t.speed,
            "braking": t.braking,
            "train_length": t.length,
            "mass": t.mass,
            "dynamic_mass": t.dynamic_mass,
            "stopping_distance": self.stopping_distance,
            "stopping_time": None if math.isnan(self.steps.time[0]) else float(self.steps.time[0]),
            "stopping_distance_simplified": s.distance,
            "method_difference": self.difference,
            "t_e": s.t_e,
            "a_e": s.a_e,
            "mean_resistance": s.resistance,
            "mean_gradient_force": s.gradient_force,
            "lambda_equivalent": self.lambda_equivalent,
            "lambda_note": self.lambda_note,
            "lambda_level_distance": None
            if self.level is None or math.isnan(self.level.distance[0])
            else float(self.level.distance[0]),
            "adhesion_demand_max": float(np.max(s.adhesion_demand)),
            "vehicles": self.vehicles(),
            "monte_carlo": self.monte_carlo.to_dict() if self.monte_carlo is not None else None,
            "checks": [dataclasses.asdict(c) for c in self.checks],
            "passed": self.passed,
            "notices": self.notices,
        }


def checks(spec: TrainSpec, train: Train, simple: Simplified, steps: Trajectory) -> list[Check]:
    req = spec.requirements
    out: list[Check] = []
    if req.stopping_distance is not None:
        if req.gradient is not None:
            steps = integrate(train.with_gradient(req.gradient))
            where = f"on {req.gradient:g} per mille"
        else:
            where = "on the train's line"
        d = float(steps.distance[0])
        out.append(
            Check.of(
                "stopping_distance",
                None if math.isnan(d) else d,
                "<=",
                req.stopping_distance,
                "m",
                f"Stopping distance from {train.speed * 3.6:.0f} km/h {where} (time-step, EN 14531-2)",
                "requirements.stopping_distance",
            )
        )
    if req.max_adhesion_demand is not None:
        out.append(
            Check.of(
                "adhesion_demand",
                float(max(np.max(simple.adhesion_demand), np.max(steps.peak_adhesion[0]))),
                "<=",
                req.max_adhesion_demand,
                "1",
                "Largest adhesion an axle demands (EN 14531-1 mean and time-step peak, before the cap), "
                "against the design's limit; the rail's own adhesion ([train] adhesion) is the vehicles' "
                "margin column, and where it is lower the cap acts",
                "requirements.max_adhesion_demand",
            )
        )
    if req.deceleration_min is not None:
        out.append(
            Check.of("deceleration_min", simple.a_e, ">=", req.deceleration_min, "m/s^2",
                     "Equivalent deceleration a_e (EN 14531-1)", "requirements.deceleration_min")
        )  # fmt: skip
    if req.deceleration_max is not None:
        out.append(
            Check.of("deceleration_max", simple.a_e, "<=", req.deceleration_max, "m/s^2",
                     "Equivalent deceleration a_e (EN 14531-1)", "requirements.deceleration_max")
        )  # fmt: skip
    # each SEHB vehicle type's hold over its own stop (its spec's requirements, sehb_cli.verdicts)
    seen: set[str] = set()
    for unit in train.units:
        h = unit.history
        if h is None or h.source in seen:
            continue
        seen.add(h.source)
        out += [
            dataclasses.replace(c, name=f"{h.source}.{c.name}", description=f"{h.source}: {c.description}")
            for c in h.hold_checks
        ]
    return out


def run(
    spec: TrainSpec,
    base: Path | None = None,
    source: str = "",
    *,
    samples: int = 0,
    seed: int = 1,
    jobs: int = 1,
    scheduler: str | None = None,
    progress: Callable[[str], None] | None = None,
    on_chunk: Callable[[Any], None] | None = None,
    confirmed: bool = False,
) -> TrainResult:
    """Brake the train of ``spec``: both methods, lambda, the requirements, and (``samples`` > 0) the
    Monte Carlo of the SEHB train against the same train with conventional brakes. A Monte Carlo
    estimated above the time a run takes unasked is refused before any work unless ``confirmed``."""
    if samples > 0:
        check_cost(samples, sum(v.count for v in spec.vehicles), jobs, confirmed)
    train = resolve(spec, base, source, monte_carlo=samples > 0, progress=progress)
    simple = simplified(train)
    if progress is not None:
        progress("integrating the stop step by step")
    steps = integrate(train, record=True)
    notices = list(train.notices)
    stop_x = train.start + (float(steps.distance[0]) if not math.isnan(steps.distance[0]) else 0.0)
    if math.isnan(steps.distance[0]):
        notices.append("the train did not stop within the integration time (time-step method)")
    elif stop_x > train.profile_end:
        raise SpecError(
            f"{train.source + ': ' if train.source else ''}train.profile_end: {train.profile_end:g} m; "
            f"the train stops at {stop_x:,.0f} m, beyond the end "
            "of the gradient profile; expected a profile that covers the stop",
            field="train.profile_end",
        )
    level = None
    lam, note = None, ""
    if train.braking == "emergency":
        level_train = train.with_gradient(0.0)
        level = steps if _is_level(train) else integrate(level_train)
        d = float(level.distance[0])
        if math.isnan(d):
            note = "the train does not stop on level track"
        else:
            lam, note = equivalent_lambda(d, train.speed, train.length)
    else:
        note = "lambda is defined for the emergency brake; this is a service stop"
    checks_ = checks(spec, train, simple, steps)
    capped = [u.name for i, u in enumerate(train.units) if steps.capped[0, i]]
    if capped:
        notices.append(
            "the adhesion caps the brake force of " + ", ".join(capped) + "; wheel-slide protection is "
            "taken as ideal (the axle held at the available adhesion, no loss of adhesion or recovery)"
        )
    if any(u.kind == "sehb" for u in train.units):
        notices.append(
            "each SEHB vehicle type's brake force history is simulated once, on its own, and applied to "
            "every vehicle of that type"
        )
    mc = None
    if samples > 0:
        if progress is not None:
            progress(f"Monte Carlo: {samples} samples, every draw and mu alone")
        mc = monte_carlo(train, samples, seed, jobs=jobs, scheduler=scheduler, on_done=on_chunk)
    return TrainResult(train, simple, steps, level, lam, note, checks_, mc, notices)


def _is_level(train: Train) -> bool:
    return bool(np.allclose(train.gradient_cum, 0.0))
