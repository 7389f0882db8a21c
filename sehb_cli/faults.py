"""Single failures: a fault as data, a stop with faults, and the single-failure table (``sehb faults``).

A fault is a component, a kind, a start (at the brake command, in the hold, at a time from the
command or at a speed), an optional duration and a magnitude. It acts through the model's fault
vector (the ``fault_*`` entries of :data:`sehb_cli.model.core.P_NAMES`), which the laws read
where they take their inputs and outputs; at rest it is the nominal model. A fault that starts
during the stop splits the integration: the integrator stops at the start, the parameters change,
and it restarts from the state there (never a smoothed switch). What a fault takes "of the moment"
(the opening, the command, a sensor's reading) is read from the state at its start.

The table runs the nominal stop and then every fault of the catalogue (or of the spec's
``[[faults]]``) at mu_min and mu_max, the faults of one start in one compiled batch, and ranks them
by stopping distance. No I/O, no printing.
"""

from __future__ import annotations

import dataclasses
import math
import re
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sehb_cli import stop as st
from sehb_cli.errors import IntegrationError, SpecError, ValidityError
from sehb_cli.model import core
from sehb_cli.model.vehicle import StopModel
from sehb_cli.ode import compiled
from sehb_cli.physics.brake import GRAVITY, wheel_adhesion_demand
from sehb_cli.resolved import Design
from sehb_cli.sizing import Check
from sehb_cli.spec import Spec

DATA_SHEET_LEAKAGE = 0.0015e-3 / 60.0 / 1e5
"""A leakage fault's default conductance, [m^3/(s Pa)]: a size-6 spool valve's data-sheet zero-point
leakage per edge (0.0015 l/(min*bar), the default of ``valve.leakage``, docs/assumptions.md),
added to what the spec states."""
SPRING_POSITION = 0.0
"""Where a de-energised valve's springs put its spool, opening / y_max: 0, the centre. The
prototype's valve is a zero-overlapped 4/3 proportional valve ([PTMC07] Sec. 4.1); a 4/3
proportional valve is spring-centred, its centre closing all four ports (a reading, the paper
does not say). A [[faults]] entry's magnitude states another (-1: a fail-release valve)."""
DETECT_ERROR = 0.10
"""The control error that counts as detected: |F_ref - F_read| above this fraction of the
reference, [-]."""
DETECT_TIME = 0.3
"""...for longer than this after the build-up, [s]."""
DETECT_DECELERATION = 0.2
"""The superior control unit's detection: the vehicle's deceleration off the design's by more than
this fraction for longer than DETECT_TIME (from the vehicle speed it has), [-]."""
SAFE_BAND = 0.05
"""A safe state: the friction force within this fraction of the nominal's target of its final
value until the end of the stop (force held, or released), [-]."""
CANDIDATE_STARTS = ("command", "hold")
"""The starts of a fault whose start is not given: the table runs it at each and keeps the worse
(no deceleration first, then the longer stop, then the lower force fraction)."""
TSI_ADHESION = 0.15
"""The wheel-rail adhesion a row's deceleration is held against where the spec states no
``requirements.adhesion_limit``, [-]: TSI LOC&PAS (Commission Regulation (EU) No 1302/2014),
4.2.4.6.1, the limit of the calculated wheel-rail adhesion an emergency brake's performance may
assume (0.15 from 30 to 250 km/h; 0.13 for units of seven axles or fewer)."""
SLIDING_NAMED = 4
"""The faults beyond the adhesion the headline names, the most demanding first (the JSON flags
every row)."""
HELD_MASS = 1e6
"""The mass factor of a unit run "at a held speed" (the vehicle's mass so large that its speed
does not change): its friction force over the whole run, for the mixed vehicle, [-]."""


@dataclass(frozen=True)
class Moment:
    """The brake at a fault's start: the state and the signals there."""

    y: np.ndarray
    signals: dict[str, float]


Changes = dict[str, float]


@dataclass(frozen=True)
class Kind:
    """One fault kind of one component: where it acts and what it is by default."""

    component: str
    kind: str
    description: str
    unit: str | None  # SI unit of the magnitude ("1", "N", "Pa", ...); None: no magnitude
    default: Callable[[st.StopSetup], float] | None
    start: str  # the default start: "command" or "hold"
    apply: Callable[[float, Moment, st.StopSetup], Changes]
    initial: bool = False  # a condition at the command (its start must be the command)
    controller_alive: bool = True
    seize: bool = False  # zero the supporting piston's velocity at the start

    @property
    def name(self) -> str:
        return f"{self.kind}:{self.component}"

    def __reduce__(self) -> tuple[Any, tuple[str]]:
        """Pickled by name (its laws are lambdas), for worker processes."""
        return (_kind_named, (self.name,))


def _const(value: float) -> Callable[[st.StopSetup], float]:
    return lambda s: value


def _sensor_kinds(
    component: str, prefix: str, bias_unit: str, bias: Callable[[st.StopSetup], float]
) -> list[Kind]:
    what = "force measurement" if prefix == "force" else f"pressure sensor of chamber {prefix[-1].upper()}"
    return [
        Kind(
            component,
            "loss",
            f"the {what} reads zero",
            None,
            None,
            "command",
            lambda m, mo, s: {f"fault_{prefix}_gain": 0.0, f"fault_{prefix}_bias": 0.0},
        ),
        Kind(
            component,
            "bias",
            f"the {what} reads high by the magnitude",
            bias_unit,
            bias,
            "command",
            lambda m, mo, s: {f"fault_{prefix}_bias": m},
        ),
        Kind(
            component,
            "gain",
            f"the {what} reads the magnitude times the value",
            "1",
            _const(1.2),
            "command",
            lambda m, mo, s: {f"fault_{prefix}_gain": m},
        ),
        Kind(
            component,
            "freeze",
            f"the {what} holds its reading of the moment",
            None,
            None,
            "hold",
            lambda m, mo, s: {f"fault_{prefix}_frozen": mo.signals[f"read_{prefix}"]},
        ),
    ]


KINDS: list[Kind] = [
    Kind(
        "valve",
        "stuck",
        "the spool stuck at its opening of the moment",
        None,
        None,
        "hold",
        lambda m, mo, s: {"fault_opening": float(np.clip(mo.y[core.Y_V], -1.0, 1.0))},
    ),
    Kind(
        "valve",
        "stuck_at",
        "the spool stuck at the magnitude's opening / y_max (+1 apply, -1 release)",
        "1",
        _const(0.0),
        "command",
        lambda m, mo, s: {"fault_opening": m},
    ),
    Kind(
        "valve",
        "de_energised",
        "the valve de-energised: its springs take the spool to the magnitude (default the centre, closed)",
        "1",
        _const(SPRING_POSITION),
        "hold",
        lambda m, mo, s: {"fault_command": m},
    ),
    Kind(
        "valve",
        "slow",
        "the spool jammed slow: its natural frequency times the magnitude",
        "1",
        _const(0.1),
        "command",
        lambda m, mo, s: {"fault_bandwidth": m},
    ),
    Kind(
        "valve",
        "leakage",
        "clearance leakage per metering edge added (the magnitude)",
        "m**3/(s*Pa)",
        _const(DATA_SHEET_LEAKAGE),
        "command",
        lambda m, mo, s: {"fault_valve_leak": m},
    ),
    Kind(
        "controller",
        "power_loss",
        "the controller without power: the valve de-energised to its spring position, no control",
        None,
        None,
        "command",
        lambda m, mo, s: {"fault_command": SPRING_POSITION},
        controller_alive=False,
    ),
    Kind(
        "controller",
        "stuck_output",
        "the controller's output held at its command of the moment",
        None,
        None,
        "hold",
        lambda m, mo, s: {"fault_command": mo.signals["command"]},
    ),
    *_sensor_kinds("force_sensor", "force", "N", lambda s: 0.1 * s.reference),
    *_sensor_kinds("pressure_sensor_a", "pa", "Pa", _const(10e5)),
    *_sensor_kinds("pressure_sensor_b", "pb", "Pa", _const(10e5)),
    *[
        k
        for slot, label in (
            ("ah", "check_valve_a_hp"),
            ("bh", "check_valve_b_hp"),
            ("la", "check_valve_lp_a"),
            ("lb", "check_valve_lp_b"),
        )
        for k in (
            Kind(
                label,
                "stuck_open",
                "the check valve stuck open by the magnitude's fraction, both ways",
                "1",
                _const(1.0),
                "command",
                lambda m, mo, s, slot=slot: {f"fault_check_{slot}": m},
            ),
            Kind(
                label,
                "stuck_shut",
                "the check valve stuck shut",
                None,
                None,
                "command",
                lambda m, mo, s, slot=slot: {f"fault_check_{slot}": 0.0},
            ),
        )
    ],
    Kind(
        "supporting_seal",
        "leakage",
        "the supporting piston's seal leaks from A to B (the magnitude)",
        "m**3/(s*Pa)",
        _const(DATA_SHEET_LEAKAGE),
        "command",
        lambda m, mo, s: {"fault_support_leak": m},
    ),
    Kind(
        "actuator_seal",
        "leakage",
        "the actuator piston's seal leaks from bore to ring (the magnitude)",
        "m**3/(s*Pa)",
        _const(DATA_SHEET_LEAKAGE),
        "command",
        lambda m, mo, s: {"fault_actuator_leak": m},
    ),
    Kind(
        "hp_accumulator",
        "gas_loss",
        "the HP accumulator's gas precharge lost: no compliance",
        None,
        None,
        "command",
        lambda m, mo, s: {"fault_hp_gas": 0.0},
    ),
    Kind(
        "hp_accumulator",
        "empty",
        "the HP accumulator empty at the command (HP line at the magnitude)",
        "Pa",
        _const(0.0),
        "command",
        lambda m, mo, s: {"hp_initial": m},
        initial=True,
    ),
    Kind(
        "oil",
        "air",
        "undissolved air in the oil at the magnitude's volume fraction",
        "1",
        _const(0.05),
        "command",
        lambda m, mo, s: {"air_content": m},
        initial=True,
    ),
    Kind(
        "centring_spring",
        "broken",
        "the supporting piston's centring springs broken",
        None,
        None,
        "hold",
        lambda m, mo, s: {"fault_support_spring": 0.0},
    ),
    Kind(
        "actuator_spring",
        "broken",
        "the actuator's spring broken",
        None,
        None,
        "command",
        lambda m, mo, s: {"fault_actuator_spring": 0.0},
    ),
    Kind(
        "supporting_piston",
        "seized",
        "the supporting piston seized where it is",
        None,
        None,
        "command",
        lambda m, mo, s: {"fault_seized": 1.0},
        seize=True,
    ),
    Kind(
        "pads",
        "worn",
        "pads worn to the limit: the clearance at the command is the magnitude",
        "m",
        lambda s: 4.0 * float(s.params.clearance),
        "command",
        lambda m, mo, s: {"clearance": m},
        initial=True,
    ),
    Kind(
        "disc",
        "wet",
        "a wet disc: the friction coefficient times the magnitude (below mu_min)",
        "1",
        _const(0.5),
        "command",
        lambda m, mo, s: {"fault_mu": m},
    ),
]
BY_NAME = {k.name: k for k in KINDS}


def _kind_named(name: str) -> Kind:
    return BY_NAME[name]


REFUSED = {
    "drift": "a drifting reading needs the time in the right-hand side, which the stop's autonomous "
    "equations do not have; give a bias at the time of interest",
    "noise": "a noisy reading is no deterministic stop; give a bias of the noise's amplitude",
    "sample_delay": "the continuous controller has no sampling; a sample delay needs a discrete "
    "controller the model does not have",
}
"""Fault kinds the equations cannot model, each refused with its reason (exit 2)."""

CATALOGUE: tuple[tuple[str, float | None], ...] = (
    ("stuck_at:valve", 0.0),
    ("stuck_at:valve", 1.0),
    ("stuck_at:valve", -1.0),
    ("stuck:valve", None),
    ("de_energised:valve", None),
    ("slow:valve", None),
    ("leakage:valve", None),
    ("power_loss:controller", None),
    ("stuck_output:controller", None),
    *(
        (f"{kind}:{sensor}", None)
        for sensor in ("force_sensor", "pressure_sensor_a", "pressure_sensor_b")
        for kind in ("loss", "bias", "gain", "freeze")
    ),
    *(
        (f"{kind}:{valve}", None)
        for valve in ("check_valve_a_hp", "check_valve_b_hp", "check_valve_lp_a", "check_valve_lp_b")
        for kind in ("stuck_open", "stuck_shut")
    ),
    ("leakage:supporting_seal", None),
    ("leakage:actuator_seal", None),
    ("gas_loss:hp_accumulator", None),
    ("empty:hp_accumulator", None),
    ("air:oil", None),
    ("broken:centring_spring", None),
    ("broken:actuator_spring", None),
    ("seized:supporting_piston", None),
    ("worn:pads", None),
    ("wet:disc", None),
)
"""The single failures of ``sehb faults`` (kind:component, magnitude or None for the kind's
default), each at its kind's default start."""


@dataclass(frozen=True)
class Fault:
    """One fault: its kind, its start ("command", "hold", a time from the command [s], or a speed
    [m/s] in ``speed``), its duration [s] (None: to the end) and its magnitude (SI; None: the
    kind's default)."""

    kind: Kind
    start: str | float = "command"
    speed: float | None = None
    duration: float | None = None
    magnitude: float | None = None
    worst_start: bool = False  # no start given: the table tries CANDIDATE_STARTS, keeps the worse

    def value(self, s: st.StopSetup) -> float:
        if self.magnitude is not None:
            return self.magnitude
        return self.kind.default(s) if self.kind.default is not None else math.nan

    def label(self, s: st.StopSetup | None = None) -> str:
        text = self.kind.name
        if self.kind.unit is not None:
            m = self.magnitude if self.magnitude is not None or s is None else self.value(s)
            if m is not None:
                text += f"={m:+g}" if self.kind.unit == "1" else f"={m:.3g} {self.kind.unit}"
        return text

    def to_dict(self, s: st.StopSetup | None = None) -> dict[str, Any]:
        return {
            "fault": self.label(s),
            "kind": self.kind.kind,
            "component": self.kind.component,
            "start": self.start if self.speed is None else f"{self.speed:.4g} m/s",
            "duration": self.duration,
            "magnitude": self.value(s) if s is not None else self.magnitude,
            "unit": self.kind.unit,
            "description": self.kind.description,
        }


def kind_of(name: str, where: str) -> Kind:
    """The kind named "kind:component"; refused kinds and unknown names raise ValidityError."""
    kind, _, component = name.partition(":")
    if kind in REFUSED:
        raise ValidityError(f"{where}: {name!r} cannot be modelled: {REFUSED[kind]}", field=where)
    if name not in BY_NAME:
        known = ", ".join(sorted(BY_NAME))
        raise ValidityError(
            f"{where}: unknown fault {name!r}; expected KIND:component, one of: {known}", field=where
        )
    return BY_NAME[name]


def _magnitude(kind: Kind, text: Any, where: str) -> float | None:
    from sehb_cli.units import UnitError, parse_quantity

    if text is None or (isinstance(text, str) and not text.strip()):
        return None
    if kind.unit is None:
        raise ValidityError(f"{where}: {kind.name} takes no magnitude (got {text!r})", field=where)
    try:
        value = parse_quantity(text, kind.unit)
    except UnitError as error:
        raise ValidityError(f"{where}: {kind.name} magnitude: {error}", field=where) from None
    if kind.kind in ("stuck_at", "de_energised", "stuck_open") and not -1.0 <= value <= 1.0:
        raise ValidityError(
            f"{where}: {kind.name} magnitude {value:g}; expected an opening from -1 to 1", field=where
        )
    if kind.unit != "1" or kind.kind in ("gain", "slow", "wet", "air"):
        if kind.kind in ("slow", "wet") and not 0 < value <= 1:
            raise ValidityError(
                f"{where}: {kind.name} magnitude {value:g}; expected a factor in (0, 1]", field=where
            )
        if kind.kind == "air" and not 0 <= value < 0.2:
            raise ValidityError(
                f"{where}: {kind.name} magnitude {value:g}; expected an air content in [0, 0.2)", field=where
            )
        if kind.kind in ("leakage", "worn", "empty") and value < 0:
            raise ValidityError(
                f"{where}: {kind.name} magnitude {value:g}; expected a value >= 0", field=where
            )
        if kind.kind == "leakage" and value > MAX_LEAKAGE:
            bare = " (a number without a unit is SI)" if _unitless(text) else ""
            raise ValidityError(
                f"{where}: {kind.name} magnitude {value:g} m^3/(s*Pa){bare}; expected at most "
                f"{MAX_LEAKAGE:g} m^3/(s*Pa) ({MAX_LEAKAGE * 6e4 * 1e5:g} l/(min*bar)), as valve.leakage, "
                "e.g. '0.0015 l/(min*bar)'",
                field=where,
            )
    return value


MAX_LEAKAGE = 1e-10
"""The largest leakage conductance a fault may add, [m^3/(s*Pa)]: valve.leakage's own limit."""


def _unitless(text: Any) -> bool:
    try:
        float(str(text).strip())
    except ValueError:
        return False
    return True


def _start(text: Any, where: str) -> tuple[str | float, float | None]:
    """("command" | "hold" | a time [s], a speed [m/s] or None) from '2 s', '80 km/h', 'hold'."""
    from sehb_cli.units import UnitError, parse_quantity

    if text is None:
        return "default", None
    if isinstance(text, str) and text.strip() in ("command", "hold"):
        return text.strip(), None
    try:
        return float(parse_quantity(text, "s")), None
    except UnitError:
        pass
    try:
        speed = float(parse_quantity(text, "m/s"))
    except UnitError:
        raise ValidityError(
            f"{where}: start {text!r}; expected 'command', 'hold', a time from the command such as "
            "'2 s', or a speed such as '80 km/h'",
            field=where,
        ) from None
    return "speed", speed


def make(
    name: str, start: Any = None, magnitude: Any = None, duration: Any = None, where: str = "--fault"
) -> Fault:
    """A fault from its parts as written (strings with units, or SI numbers)."""
    from sehb_cli.units import UnitError, parse_quantity

    kind = kind_of(name.strip(), where)
    when, speed = _start(start, where)
    worst = when == "default" and not kind.initial
    if when == "default":
        when = kind.start
    if isinstance(when, float) and when < 0:
        raise ValidityError(f"{where}: start {when:g} s; expected a time >= 0 from the command", field=where)
    if kind.initial and when != "command":
        raise ValidityError(
            f"{where}: {kind.name} is a condition at the brake command; its start is 'command'", field=where
        )
    dur = None
    if duration is not None:
        try:
            dur = float(parse_quantity(duration, "s"))
        except UnitError as error:
            raise ValidityError(f"{where}: duration: {error}", field=where) from None
        if dur <= 0:
            raise ValidityError(f"{where}: duration {dur:g} s; expected a time > 0", field=where)
    return Fault(kind, when, speed, dur, _magnitude(kind, magnitude, where), worst)


_SYNTAX = re.compile(r"^\s*([a-z_]+:[a-z_]+)\s*(?:@\s*([^=]+?))?\s*(?:=\s*(.+?))?\s*$")


def parse(text: str, where: str = "--fault") -> Fault:
    """A fault from "KIND:component@start=magnitude" (start and magnitude optional)."""
    match = _SYNTAX.match(text)
    if match is None:
        raise ValidityError(
            f"{where}: {text!r}; expected KIND:component@start=magnitude such as "
            "'stuck_at:valve@0 s=0', 'loss:force_sensor' or 'bias:pressure_sensor_a@hold=10 bar'",
            field=where,
        )
    name, start, magnitude = match.groups()
    return make(name, start, magnitude, where=where)


def from_spec(spec: Spec) -> list[Fault]:
    """The spec's ``[[faults]]``, each checked (its index in the field name of an error)."""
    out = []
    for i, entry in enumerate(spec.faults or []):
        where = f"faults[{i}]"
        try:
            start = entry.start if entry.speed is None else f"{entry.speed} m/s"
            out.append(make(f"{entry.kind}:{entry.component}", start, entry.magnitude, entry.duration, where))
        except ValidityError as error:
            raise SpecError(str(error)) from None
    return out


# --- a stop with faults: the integration split where a fault starts or ends ----------------------


@dataclass
class Piece:
    """Samples of one segment of a stop."""

    t: np.ndarray
    y: np.ndarray
    signals: dict[str, np.ndarray]


def _signals_at(model: StopModel, y: np.ndarray) -> dict[str, float]:
    sig = model.signals(0.0, y[None])
    out = {k: float(v[0]) for k, v in sig.items()}
    vec = model.vector
    out["read_pa"] = float(vec[core.FAULT_PA_GAIN] * y[core.P_A] + vec[core.FAULT_PA_BIAS])
    out["read_pb"] = float(vec[core.FAULT_PB_GAIN] * y[core.P_B] + vec[core.FAULT_PB_BIAS])
    if not math.isnan(vec[core.FAULT_PA_FROZEN]):
        out["read_pa"] = float(vec[core.FAULT_PA_FROZEN])
    if not math.isnan(vec[core.FAULT_PB_FROZEN]):
        out["read_pb"] = float(vec[core.FAULT_PB_FROZEN])
    out["read_force"] = out["force_reading"]
    return out


def _grid(t0: float, s: st.StopSetup) -> np.ndarray:
    full = st.sample_grid(s.delay, s.t_end)
    return np.concatenate([[t0], full[full > t0 + 1e-12]])


def _integrate(
    models: list[StopModel],
    t0: float,
    t1: float,
    y0: np.ndarray,
    s: st.StopSetup,
    rtol: float,
    stats: dict[str, Any] | None = None,
) -> list[Piece]:
    """One segment [t0, t1] for each model from its state (rows of ``y0``): one compiled batch."""
    grid = _grid(t0, s)
    grid = grid[grid <= t1]
    if grid[-1] < t1:
        grid = np.append(grid, t1)
    scales = models[0].scales
    if len(models) == 1:
        r = compiled.solve(
            models[0].problem(), (t0, t1), y0[0], models[0].vector, grid, rtol=rtol, atol=rtol * scales
        )
        results = [(r.y, r.y_end, float(r.t_end))]
        ok = r.success
    else:
        vectors = np.stack([m.vector for m in models])
        r = compiled.solve(models[0].problem(), (t0, t1), y0, vectors, grid, rtol=rtol, atol=rtol * scales)
        results = [(r.y[i], r.y_end[i], float(r.t_end[i])) for i in range(len(models))]
        ok = r.success
    if not ok:
        raise IntegrationError(f"integration of a stop with a fault failed (rodas4): {r.message}")
    if stats is not None:
        for key, value in (
            ("steps", r.nsteps),
            ("rejected", r.nrejected),
            ("rhs_evaluations", r.nfev),
            ("jacobians", r.njev),
        ):
            stats[key] = stats.get(key, 0) + int(np.sum(value))
    pieces = []
    for model, (ys, y_end, t_last) in zip(models, results, strict=True):
        if not np.all(np.isfinite(y_end)):
            raise IntegrationError("integration of a stop with a fault produced a non-finite state")
        keep = grid < t_last
        ts = np.append(grid[keep], t_last)
        yk = np.concatenate([ys[keep], y_end[None]])
        pieces.append(Piece(ts, yk, model.signals(0.0, yk)))
    return pieces


def _join(pieces: list[Piece]) -> Piece:
    t = np.concatenate([p.t[:-1] for p in pieces[:-1]] + [pieces[-1].t])
    y = np.concatenate([p.y[:-1] for p in pieces[:-1]] + [pieces[-1].y])
    sig = {
        k: np.concatenate([p.signals[k][:-1] for p in pieces[:-1]] + [pieces[-1].signals[k]])
        for k in pieces[-1].signals
    }
    return Piece(t, y, sig)


def _stopped(piece: Piece, t1: float) -> bool:
    return piece.t[-1] < t1 - 1e-9


def hold_time(nominal: st.StopRun) -> float:
    """The start of a fault "in the hold": 90 % of the force plus RIPPLE_DELAY in the nominal stop
    (or, where the nominal never reaches 90 %, 1 s after the command's end of delay)."""
    t90 = nominal.metrics["delay_time_t_a"]
    if t90 is not None and nominal.metrics["build_up_time_t_b"] is not None:
        return float(t90 + nominal.metrics["build_up_time_t_b"] + st.RIPPLE_DELAY)
    return float(nominal.t[0] + 1.0)


def start_time(fault: Fault, s: st.StopSetup, nominal: st.StopRun | None) -> float:
    """The fault's start from the command, [s] (the hold and a speed read from the nominal stop)."""
    if fault.start == "command":
        return s.delay
    if fault.start == "hold":
        assert nominal is not None
        return hold_time(nominal)
    if fault.start == "speed":
        assert nominal is not None and fault.speed is not None
        v = nominal.speed
        below = np.nonzero(v <= fault.speed)[0]
        if fault.speed > v[0] or len(below) == 0:
            raise ValidityError(
                f"--fault: start at {fault.speed * 3.6:.4g} km/h: the nominal stop runs from "
                f"{v[0] * 3.6:.4g} km/h to {v[-1] * 3.6:.4g} km/h",
                field="--fault",
            )
        i = below[0]
        if i == 0:
            return float(nominal.t[0])
        return float(np.interp(fault.speed, [v[i], v[i - 1]], [nominal.t[i], nominal.t[i - 1]]))
    return max(float(fault.start), s.delay)


def _needs_nominal(faults: list[Fault]) -> bool:
    return any(f.start in ("hold", "speed") for f in faults)


def _initial(s: st.StopSetup, faults: list[Fault]) -> st.StopSetup:
    changes: Changes = {}
    for f in faults:
        if f.kind.initial:
            changes.update(f.kind.apply(f.value(s), Moment(np.empty(0), {}), s))
    return dataclasses.replace(s, params=dataclasses.replace(s.params, **changes)) if changes else s


def _params(s: st.StopSetup, active: list[tuple[Fault, Moment]]) -> Any:
    changes: Changes = {}
    for f, moment in active:
        if not f.kind.initial:
            changes.update(f.kind.apply(f.value(s), moment, s))
    return dataclasses.replace(s.params, **changes)


def run(
    s: st.StopSetup, faults: list[Fault], rtol: float = st.DEFAULT_RTOL, nominal: st.StopRun | None = None
) -> st.StopRun:
    """A stop with the faults, each from its start (for its duration): one segment per interval
    between starts and ends, the state carried across. The metrics of :func:`stop.stop_metrics`."""
    if _needs_nominal(faults) and nominal is None:
        nominal = st.run(s, rtol)
    s0 = _initial(s, faults)
    windows = []
    for f in faults:
        on = start_time(f, s, nominal)
        windows.append((f, on, math.inf if f.duration is None else on + f.duration))
    bounds = sorted({b for _, on, off in windows for b in (on, off) if s.delay < b < s0.t_end})
    y = st.initial_state(s0)
    t = s.delay
    moments: dict[int, Moment] = {}
    pieces: list[Piece] = []
    stats: dict[str, Any] = {"method": "rodas4", "steps": 0, "rejected": 0, "rhs_evaluations": 0}
    stats["jacobians"] = 0
    started = time.perf_counter()
    model = StopModel(_params(s0, []), s0.vehicle)
    for i, (_, on, _) in enumerate(windows):
        if on <= s.delay:
            moments[i] = Moment(y.copy(), _signals_at(model, y))
    for t_next in [*bounds, s0.t_end]:
        active = [(f, moments[i]) for i, (f, on, off) in enumerate(windows) if on <= t < off and i in moments]
        model = StopModel(_params(s0, active), s0.vehicle)
        y = y.copy()
        if any(f.kind.seize for f, _ in active):
            y[core.V_S] = 0.0
        (piece,) = _integrate([model], t, t_next, y[None], s0, rtol, stats)
        pieces.append(piece)
        y, t = piece.y[-1], t_next
        if _stopped(piece, t_next):
            break
        for i, (_, on, _) in enumerate(windows):
            if i not in moments and abs(on - t) < 1e-12:
                moments[i] = Moment(y.copy(), _signals_at(model, y))
    whole = _join(pieces)
    if s.delay > 0:
        tc, coast = st._coast_samples(s0, st.initial_state(s0))
        head = StopModel(s0.params, s0.vehicle).signals(0.0, coast)
        whole = Piece(
            np.concatenate([tc, whole.t]),
            np.concatenate([coast, whole.y]),
            {k: np.concatenate([head[k], whole.signals[k]]) for k in whole.signals},
        )
    metrics = st.stop_metrics(s0, whole.t, whole.y, whole.signals)
    stats.update(segments=len(pieces), rtol=rtol, wall_time=time.perf_counter() - started)
    return st.StopRun(whole.t, whole.y, whole.signals, metrics, stats)


# --- the effect of a fault, against the nominal stop -------------------------------------------


def _mean(t: np.ndarray, x: np.ndarray, t0: float, t1: float) -> float:
    keep = (t >= t0) & (t <= t1)
    if keep.sum() < 2:
        return float(np.interp(t0, t, x))
    tk, xk = t[keep], x[keep]
    return float(np.sum(0.5 * (xk[1:] + xk[:-1]) * np.diff(tk)) / (tk[-1] - tk[0]))


def effect(
    s: st.StopSetup, fault: Fault, t_on: float, faulted: st.StopRun, nominal: st.StopRun
) -> dict[str, Any]:
    """What the fault does, SI: the force left, the distance, deceleration, the safe state and
    whether (and by what) it is detected."""
    m, n = faulted.metrics, nominal.metrics
    t_nom = n["stopping_time"] if n["stopped"] else float(nominal.t[-1])
    t_end = min(t_nom, float(faulted.t[-1]))
    fn = _mean(nominal.t, nominal.signals["friction_force"], t_on, t_nom)
    ff = _mean(faulted.t, faulted.signals["friction_force"], t_on, max(t_end, t_on))
    fraction = ff / fn if fn > 0 else math.nan
    distance = m["stopping_distance"]
    increase = (distance - n["stopping_distance"]) if (distance is not None and n["stopped"]) else None
    v_on = float(np.interp(t_on, faulted.t, faulted.speed))
    decelerates = bool(m["stopped"] or faulted.speed[-1] < v_on - 0.1)
    # the safe state: the friction force settled on its final value (held, or released)
    t, friction = faulted.t, faulted.signals["friction_force"]
    after = t >= t_on
    final = float(friction[-1])
    off = np.nonzero(after & (np.abs(friction - final) > SAFE_BAND * s.friction_target))[0]
    if len(off) == 0:
        safe: float | None = 0.0
    elif off[-1] >= len(t) - 2 and not m["stopped"]:
        safe = None
    else:
        safe = float(t[min(off[-1] + 1, len(t) - 1)] - t_on)
    # detected: a detector that fires on the faulted stop and not on the nominal one (no false alarm)
    fired = _detectors(s, faulted, t_on, hold_time(nominal))
    quiet = _detectors(s, nominal, t_on, hold_time(nominal))
    detected = [d for d in ("control error", "command saturated") if fired[d] and not quiet[d]]
    if not fault.kind.controller_alive:
        detected = []  # an unpowered controller detects nothing
    superior = fired["deceleration"] and not quiet["deceleration"]
    limit, _ = adhesion_limit(s.spec)
    return {
        "stopping_distance": distance,
        "distance_increase": increase,
        "stopped": m["stopped"],
        "stopping_time": m["stopping_time"],
        "force_fraction": fraction,
        # one faulty unit of n, the others nominal: (n - 1 + f) / n (an estimate, not a simulation)
        "vehicle_force_fraction": (s.spec.vehicle.discs - 1 + fraction) / s.spec.vehicle.discs,
        "decelerates": decelerates,
        "time_to_safe_state": safe,
        "detectable": bool(detected),
        "detected_by": detected,
        "superior_unit_detects": bool(superior),
        "peak_deceleration": m["peak_deceleration"],
        # the wheel-rail adhesion the peak deceleration demands, (d + s g) / g (physics.brake, the
        # train's tau for one vehicle), against the spec's limit or TSI LOC&PAS's: beyond it the
        # wheels slide and the stop is not the one simulated
        "adhesion_demand": m["peak_adhesion_demand"],
        "adhesion_limit": limit,
        "beyond_adhesion": bool(m["peak_adhesion_demand"] > limit),
        "start_time": t_on,
    }


def _detectors(s: st.StopSetup, run: st.StopRun, t_on: float, t_hold: float) -> dict[str, bool]:
    """Which detectors fire on a stop after ``t_on`` and the build-up (``t_hold``): the controller's
    control error (its force reading against the reference) and its saturated command, and the
    superior control unit's deceleration off the design's (it has the vehicle speed)."""
    t = run.t
    watch = (t >= t_on) & (t >= t_hold)
    error = np.abs(s.reference - run.signals["force_reading"]) > DETECT_ERROR * s.reference
    saturated = np.abs(run.signals["command"]) >= 0.999
    off_design = np.abs(run.signals["deceleration"] / s.deceleration - 1.0) > DETECT_DECELERATION
    moving = run.speed > st.STOP_SPEED * 1.01
    return {
        "control error": _longer(t, watch & error & moving, DETECT_TIME),
        "command saturated": _longer(t, watch & saturated & moving, DETECT_TIME),
        "deceleration": _longer(t, watch & off_design & moving, DETECT_TIME),
    }


def _longer(t: np.ndarray, flag: np.ndarray, duration: float) -> bool:
    """Whether ``flag`` holds without a break for longer than ``duration``."""
    if not flag.any():
        return False
    idx = np.nonzero(flag)[0]
    breaks = np.nonzero(np.diff(idx) > 1)[0]
    starts = np.concatenate([[idx[0]], idx[breaks + 1]])
    ends = np.concatenate([idx[breaks], [idx[-1]]])
    return bool(np.any(t[ends] - t[starts] > duration))


# --- the table --------------------------------------------------------------------------------


@dataclass
class Row:
    fault: Fault
    case: str
    mu: float
    effect: dict[str, Any]
    magnitude: float

    @property
    def name(self) -> str:
        """kind:component, with the magnitude where the kind has one (SI)."""
        return self.fault.kind.name + (f"={self.magnitude:.4g}" if self.fault.kind.unit else "")

    def to_dict(self) -> dict[str, Any]:
        d = self.fault.to_dict()
        d["magnitude"] = self.magnitude
        d["fault"] = self.name
        return {**d, "case": self.case, "mu": self.mu, **self.effect}


@dataclass
class FaultsResult:
    """The single-failure table: nominal stops and every fault's row, longest distance first."""

    nominals: dict[str, dict[str, Any]]
    rows: list[Row]
    setup: st.StopSetup
    checks: list[Check] = field(default_factory=list)
    notices: list[str] = field(default_factory=list)
    wall_time: float = 0.0

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    @property
    def removing(self) -> list[Row]:
        """The faults under which the brake no longer decelerates the vehicle."""
        return [r for r in self.rows if not r.effect["decelerates"]]

    @property
    def adhesion(self) -> tuple[float, str]:
        """The adhesion the rows are held against, and its source."""
        return adhesion_limit(self.setup.spec)

    @property
    def sliding(self) -> list[Row]:
        """The rows whose peak deceleration demands more adhesion than the rail gives."""
        return [r for r in self.rows if r.effect["beyond_adhesion"]]

    @property
    def worst_fraction(self) -> Row | None:
        rows = [r for r in self.rows if not math.isnan(r.effect["force_fraction"])]
        return min(rows, key=lambda r: r.effect["force_fraction"]) if rows else None

    def verdict(self, name: Callable[[Row], str] | None = None) -> list[str]:
        """The answers to the two approval questions, the vehicle's longest stop with one faulty
        unit and the rows beyond the adhesion; ``name`` names a row (default :attr:`Row.name`,
        SI; the report passes its ``--fault`` spelling)."""
        if name is None:
            name = _row_name
        lines = []
        failing = [label for label, n in self.nominals.items() if not n["stopped"]]
        if failing:
            lines.append(
                f"The nominal stop itself does not stop ({', '.join(failing)}): the faults below are "
                "against a failing design."
            )
        removing = self.removing
        names = sorted({f"{name(r)} ({r.case})" for r in removing})
        if removing:
            lines.append(
                f"A single failure can remove a brake unit's deceleration: {len(names)} fault cases do "
                f"(each in every unit alike, as a common cause would: then the vehicle's too): "
                f"{', '.join(names)}"
            )
        else:
            lines.append("No single failure removes a brake unit's deceleration, even in every unit alike.")
        slow = sorted(
            {
                f"{name(r)} ({r.case})"
                for r in self.rows
                if r.effect["decelerates"] and r.effect["stopping_distance"] is None
            }
        )
        if slow:
            lines.append(
                f"{len(slow)} more fault cases decelerate but do not stop within the run "
                f"({self.setup.t_end:.0f} s), each in every unit alike: {', '.join(slow)}"
            )
        if self.rows:
            top = self.rows[0]
            d = top.effect["stopping_distance"]
            where = "does not stop" if d is None else f"stops in {d:,.0f} m"
            lines.append(f"Longest single-fault stop: {name(top)} at {top.case}: {where}.")
            vehicle = sorted(self.rows, key=lambda r: _vehicle_order(r.effect))[0]
            dv = vehicle.effect["vehicle_stopping_distance"]
            n = self.setup.spec.vehicle.discs
            still = (
                "the vehicle decelerates under every single fault"
                if all(r.effect["vehicle_stopping_distance"] is not None for r in self.rows)
                else "some single faults leave the vehicle without a stop"
            )
            required = self.setup.spec.requirements.stopping_distance
            against = (
                ""
                if dv is None or required is None
                else f" ({'beyond' if dv > required else 'within'} requirements.stopping_distance "
                f"{required:,.0f} m)"
            )
            lines.append(
                f"With one of its {n} units faulty (the others nominal) {still}; its longest stop: "
                f"{name(vehicle)} at {vehicle.case}: "
                + ("does not stop." if dv is None else f"{dv:,.0f} m{against}.")
            )
        sliding = self.sliding
        limit, source = self.adhesion
        nominal = [
            f"{n['peak_adhesion_demand']:.3f} at {label}"
            for label, n in self.nominals.items()
            if n["peak_adhesion_demand"] > limit
        ]
        if sliding:
            most = sorted(sliding, key=lambda r: -r.effect["adhesion_demand"])
            named: dict[str, str] = {}  # each fault once, at its more demanding case
            for r in most:
                if len(named) < SLIDING_NAMED and name(r) not in named:
                    named[name(r)] = f"{name(r)} ({r.case}) {r.effect['adhesion_demand']:.2f}"
            lines.append(
                f"Beyond the adhesion ({limit:g}, {source}): {len(sliding)} of {len(self.rows)} fault "
                "cases demand more: the wheels slide and their stops are not those shown"
                + (f"; the nominal stop itself demands {', '.join(nominal)}" if nominal else "")
                + f"; the most: {', '.join(named.values())}"
            )
        else:
            lines.append(f"No single fault demands more adhesion than {limit:g} ({source}).")
        if self.setup.spec.requirements.faults is None:
            lines.append(
                "No [requirements.faults] in the spec: these answers are not judged (exit 0); with it "
                "sehb faults and the gate's faults group judge them (docs/faults.md)."
            )
        return lines

    def to_dict(self) -> dict[str, Any]:
        return {
            "verdict": self.verdict(),
            "nominal": self.nominals,
            "faults": [r.to_dict() for r in self.rows],
            "adhesion": dict(zip(("limit", "source"), self.adhesion, strict=True)),
            "checks": [dataclasses.asdict(c) for c in self.checks],
            "passed": self.passed,
            "notices": self.notices,
            "wall_time": self.wall_time,
        }


def _row_name(row: Row) -> str:
    return row.name


def _worse(e: dict[str, Any]) -> tuple[float, float]:
    """The sort key of an effect, the worse first: not stopping (the least force first), then the
    longest stop."""
    d = e["stopping_distance"]
    return (0.0 if d is None else 1.0, -(d if d is not None else -e["force_fraction"]))


def _order(row: Row) -> tuple[float, float]:
    return _worse(row.effect)


def _vehicle_order(e: dict[str, Any]) -> tuple[float, float]:
    """The vehicle's stop with one faulty unit, the longest first (not stopping first)."""
    d = e["vehicle_stopping_distance"]
    return (0.0 if d is None else 1.0, -(d if d is not None else 0.0))


def _case_setups(spec: Spec, rtol: float) -> list[tuple[str, float, st.StopSetup]]:
    fr = spec.friction
    out = []
    for label, mu in (("mu_min", fr.mu_min), ("mu_max", fr.mu_max)):
        options = st.StopOptions(mu=mu, friction="constant", rtol=rtol, compare=False)
        out.append((label, mu, st.setup(spec, options)))
    return out


def _runs(
    s: st.StopSetup, faults: list[Fault], rtol: float, nominal: st.StopRun
) -> list[tuple[float, st.StopRun] | None]:
    """Each fault's start and faulted stop, in order (None where the nominal stopped before the
    start): the faults of one start in one compiled batch from the nominal's state there; a
    fault with a duration, or a condition at the command, on its own (:func:`run`)."""
    out: list[tuple[float, st.StopRun] | None] = [None] * len(faults)
    groups: dict[tuple[float, bool], list[int]] = {}
    for i, f in enumerate(faults):
        if f.duration is not None or f.kind.initial:
            out[i] = (start_time(f, s, nominal), run(s, [f], rtol, nominal))
            continue
        groups.setdefault((start_time(f, s, nominal), f.kind.seize), []).append(i)
    base = StopModel(s.params, s.vehicle)
    for (t_on, seize), members in groups.items():
        prefix: list[Piece] = []
        y = st.initial_state(s)
        if t_on > s.delay:
            (head,) = _integrate([base], s.delay, t_on, y[None], s, rtol)
            if _stopped(head, t_on):
                continue
            prefix, y = [head], head.y[-1]
        moment = Moment(y.copy(), _signals_at(base, y))
        y = y.copy()
        if seize:
            y[core.V_S] = 0.0
        models = [StopModel(_params(s, [(faults[i], moment)]), s.vehicle) for i in members]
        y0 = np.repeat(y[None], len(models), axis=0)
        pieces = _integrate(models, t_on, s.t_end, y0, s, rtol)
        for i, piece in zip(members, pieces, strict=True):
            whole = _join([*prefix, piece])
            t, ys, sig = whole.t, whole.y, whole.signals
            if s.delay > 0:
                tc, coast = st._coast_samples(s, st.initial_state(s))
                head_sig = base.signals(0.0, coast)
                t, ys = np.concatenate([tc, t]), np.concatenate([coast, ys])
                sig = {k: np.concatenate([head_sig[k], sig[k]]) for k in sig}
            out[i] = (t_on, st.StopRun(t, ys, sig, st.stop_metrics(s, t, ys, sig)))
    return out


def _variants(f: Fault) -> list[Fault]:
    """The fault at each of :data:`CANDIDATE_STARTS` where its start is not given, else itself."""
    if not f.worst_start:
        return [f]
    return [dataclasses.replace(f, start=start) for start in CANDIDATE_STARTS]


def _held(s: st.StopSetup) -> st.StopSetup:
    """The stop's setup with the vehicle at a held speed (its mass HELD_MASS times, level track):
    the unit's friction force over the whole run, past the standstill of its own stop."""
    veh = dataclasses.replace(s.vehicle, mass_per_disc=s.vehicle.mass_per_disc * HELD_MASS, slope=0.0)
    return dataclasses.replace(s, vehicle=veh)


def adhesion_limit(spec: Spec) -> tuple[float, str]:
    """The wheel-rail adhesion the rows are held against and where it comes from: the spec's
    ``requirements.adhesion_limit``, else :data:`TSI_ADHESION`."""
    stated = spec.requirements.adhesion_limit
    if stated is not None:
        return float(stated), "requirements.adhesion_limit"
    return TSI_ADHESION, "TSI LOC&PAS 4.2.4.6.1"


def mixed_vehicle(
    s: st.StopSetup, faulty: tuple[np.ndarray, np.ndarray], nominal: tuple[np.ndarray, np.ndarray]
) -> dict[str, Any]:
    """The vehicle's stop with one faulty brake unit and n - 1 nominal ones, coupled through the one
    vehicle speed, from each unit's friction force history (times [s], forces [N]).

    k_r m dv/dt = m g s - (2 r_f / d_wheel) (F_f + (n - 1) F_nom)  ([PTMC07] Eq. 7 and 8 for the
    whole vehicle), integrated by the trapezoidal rule on the union of the samples, to v_stop (the
    last v_stop at the last deceleration in closed form, as :func:`stop.stop_metrics`). A unit's force
    history does not depend on the speed the vehicle takes while it slides at constant mu without
    fade (the brake sees the speed only through mu(v), the disc's heat and the standstill), so the
    coupled stop is this one integration (the histories run past each unit's own standstill, at a
    held speed, where needed). The adhesion each unit's axle demands, (F_i 2 r_f / d_wheel -
    m_rot a) / (m_st g) per disc's share (:func:`physics.brake.wheel_adhesion_demand`, the
    train's), at its peak."""
    veh = s.vehicle
    n = int(s.spec.vehicle.discs)
    t_f, f_f = faulty
    t_n, f_n = nominal
    end = min(float(t_f[-1]), float(t_n[-1]))
    t = np.union1d(t_f[t_f <= end], t_n[t_n <= end])
    force_f = np.interp(t, t_f, f_f)
    force_n = np.interp(t, t_n, f_n)
    m = float(veh.mass_per_disc)  # per disc: the vehicle's equation divided by n
    k_r, lever = float(veh.rotary_inertia_factor), float(veh.lever)
    acc = (m * GRAVITY * float(veh.slope) - lever * (force_f + (n - 1) * force_n) / n) / (k_r * m)
    dt = np.diff(t)
    v = s.speed + np.concatenate([[0.0], np.cumsum(0.5 * (acc[1:] + acc[:-1]) * dt)])
    x = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * dt)])
    below = np.nonzero(v <= st.STOP_SPEED * (1.0 + 1e-6))[0]  # as stop_metrics: a run ends on v_stop
    stopped = len(below) > 0
    last = below[0] if stopped else len(t) - 1
    distance = None
    if stopped:
        i = last
        w = (v[i - 1] - st.STOP_SPEED) / (v[i - 1] - v[i]) if i > 0 else 0.0
        distance = float(x[i - 1] + w * (x[i] - x[i - 1])) if i > 0 else 0.0
        d_end = float(-acc[i])
        distance += st.STOP_SPEED**2 / (2.0 * d_end) if d_end > 0 else 0.0
    decel = -acc[: last + 1]
    rot = (k_r - 1.0) * m
    demand_f = wheel_adhesion_demand(lever * force_f[: last + 1], rot, decel, m)
    demand_n = wheel_adhesion_demand(lever * force_n[: last + 1], rot, decel, m)
    return {
        "stopped": stopped,
        "stopping_distance": distance,
        "stopping_time": float(t[last]) if stopped else None,
        "faulty_unit_adhesion_demand": float(demand_f.max()),
        "nominal_unit_adhesion_demand": float(demand_n.max()),
        "history_end": end,
    }


def _force(run: st.StopRun) -> tuple[np.ndarray, np.ndarray]:
    return run.t, run.signals["friction_force"]


def _case_rows(
    label: str, mu: float, s: st.StopSetup, faults: list[Fault], rtol: float, standstill: bool = True
) -> tuple[dict[str, Any], list[Row]]:
    """The nominal stop at one friction case and every fault's row there: each fault at each of
    its candidate starts (the faults of one start in one compiled batch), the worse kept, and the
    vehicle's stop with that one unit faulty among nominal ones."""
    nominal = st.run(s, rtol)
    variants = [(i, v) for i, f in enumerate(faults) for v in _variants(f)]
    runs = _runs(s, [v for _, v in variants], rtol, nominal)
    tried: dict[int, list[tuple[Fault, float, st.StopRun, dict[str, Any]]]] = {}
    for (i, v), done in zip(variants, runs, strict=True):
        if done is not None:
            t_on, faulted = done
            tried.setdefault(i, []).append((v, t_on, faulted, effect(s, v, t_on, faulted, nominal)))
    chosen: list[tuple[Fault, float, st.StopRun, dict[str, Any], list[dict[str, Any]]]] = []
    for i in sorted(tried):
        options = tried[i]
        v, t_on, faulted, row_effect = min(options, key=lambda o: _worse(o[3]))
        starts = [
            {"start": o[0].start, "start_time": o[1]}
            | {k: o[3][k] for k in ("stopping_distance", "force_fraction", "decelerates")}
            for o in options
        ]
        chosen.append((v, t_on, faulted, row_effect, starts))
    # the vehicle with one faulty unit: the nominal units' forces at a held speed (past their own
    # standstill); a faulty unit that stops its own stop early (over-braking) run at a held speed too
    held_s = _held(s)
    held_nominal = _force(st.run(held_s, rtol))
    vehicles = [mixed_vehicle(s, _force(c[2]), held_nominal) for c in chosen]
    short = [k for k, c in enumerate(chosen) if c[2].metrics["stopped"] and not vehicles[k]["stopped"]]
    for k, done in zip(short, _runs(held_s, [chosen[k][0] for k in short], rtol, nominal), strict=True):
        if done is not None:
            vehicles[k] = mixed_vehicle(s, _force(done[1]), held_nominal)
    rows: list[Row] = []
    limit, _ = adhesion_limit(s.spec)
    for (v, _, _, row_effect, starts), vehicle in zip(chosen, vehicles, strict=True):
        n_dist = nominal.metrics["stopping_distance"]
        d = vehicle["stopping_distance"]
        row_effect |= {
            "worst_start": v.start if v.worst_start else None,
            "starts": starts,
            "vehicle_stopping_distance": d,
            "vehicle_distance_increase": (d - n_dist) if (d is not None and n_dist is not None) else None,
            "vehicle_adhesion_demand": max(
                vehicle["faulty_unit_adhesion_demand"], vehicle["nominal_unit_adhesion_demand"]
            ),
        }
        row_effect["vehicle_beyond_adhesion"] = row_effect["vehicle_adhesion_demand"] > limit
        rows.append(Row(v, label, mu, row_effect, v.value(s)))
    m = nominal.metrics
    summary = {
        k: m[k]
        for k in ("stopped", "stopping_distance", "stopping_time", "mean_deceleration", "friction_force_mean")
    } | {"mu": mu, "hold_time": hold_time(nominal), "peak_adhesion_demand": m["peak_adhesion_demand"]}
    if standstill:
        summary["standstill"] = _standstill(s, nominal, rtol)
    return summary, rows


def _standstill(s: st.StopSetup, nominal: st.StopRun, rtol: float) -> dict[str, Any]:
    """The hold at standstill after the nominal stop (or, where it does not stop, after the same
    stop with a leak-free valve), without and with the valve's leakage over the hold (the spec's,
    or the data sheet's where the spec states none)."""
    stated = float(s.params.valve_leakage)
    base, run_base = s, nominal
    if not nominal.metrics["stopped"] and stated > 0:
        base = dataclasses.replace(s, params=dataclasses.replace(s.params, valve_leakage=0.0))
        run_base = st.run(base, rtol)
    if not run_base.metrics["stopped"]:
        return {"stopped": False, "stop_valve_leakage": float(base.params.valve_leakage), "holds": []}
    holds = []
    for leakage in (0.0, stated if stated > 0 else DATA_SHEET_LEAKAGE):
        held = dataclasses.replace(base, params=dataclasses.replace(base.params, valve_leakage=leakage))
        holds.append(st.standstill(held, run_base.states[-1], rtol))
    return {"stopped": True, "stop_valve_leakage": float(base.params.valve_leakage), "holds": holds}


def catalogue() -> list[Fault]:
    """The faults of :data:`CATALOGUE`, each at its kind's default start."""
    return [make(name, None, magnitude) for name, magnitude in CATALOGUE]


def chosen(spec: Spec) -> list[Fault]:
    """The table's faults: the catalogue, the spec's ``[[faults]]`` replacing every entry of their
    kind:component, and added where new."""
    stated = from_spec(spec)
    names = {f.kind.name for f in stated}
    return [f for f in catalogue() if f.kind.name not in names] + stated


@dataclass(frozen=True)
class Chunk:
    """One task of the table: one friction case and a share of the faults (its own nominal stop;
    the first share of a case also holds the standstill after it)."""

    index: int
    label: str
    mu: float
    setup: st.StopSetup
    faults: tuple[Fault, ...]
    rtol: float
    first: bool


def run_chunk(chunk: Chunk) -> list[dict[str, Any]]:
    """The rows of one chunk (a module-level function: worker processes and Dask run it)."""
    faults = list(chunk.faults)
    summary, rows = _case_rows(chunk.label, chunk.mu, chunk.setup, faults, chunk.rtol, chunk.first)
    return [{"summary": summary, "rows": rows}]


def table(
    spec: Spec | Design,
    faults: list[Fault] | None = None,
    rtol: float = st.DEFAULT_RTOL,
    jobs: int = 1,
    scheduler: str | None = None,
) -> FaultsResult:
    """The nominal stop and every fault at mu_min and mu_max, ranked by stopping distance
    (not stopping first), with the gate's faults checks when the spec states [requirements.faults].

    ``faults`` defaults to the catalogue with the spec's ``[[faults]]`` replacing the entries of
    their kind:component (and added where new). The work is one chunk per friction case, or with
    more ``jobs`` (or a Dask ``scheduler``, as ``sehb sweep`` runs its chunks) as many shares of the
    faults per case, each with its own nominal stop.
    """
    from sehb_cli import sweep

    start = time.perf_counter()
    spec = Design.of(spec).spec
    if faults is None:
        faults = chosen(spec)
    cases = _case_setups(spec, rtol)
    shares = max(1, min(len(faults), (jobs + len(cases) - 1) // len(cases)))
    chunk_list = [
        Chunk(len(cases) * k + i, label, mu, s, tuple(faults[k::shares]), rtol, k == 0)
        for k in range(shares)
        for i, (label, mu, s) in enumerate(cases)
    ]
    done, _ = sweep.execute(chunk_list, jobs=jobs, scheduler=scheduler, worker=run_chunk)
    results: list[tuple[dict[str, Any], list[Row]]] = []
    for i in range(len(cases)):
        parts = [done[len(cases) * k + i][0] for k in range(shares)]
        results.append((parts[0]["summary"], [r for part in parts for r in part["rows"]]))
    nominals = {label: summary for (label, _, _), (summary, _) in zip(cases, results, strict=True)}
    rows = sorted([r for _, rs in results for r in rs], key=_order)
    result = FaultsResult(nominals, rows, cases[0][2])
    for label, summary in nominals.items():
        if not summary["stopped"]:
            result.notices.append(
                f"the nominal stop at {label} ({summary['mu']:.3g}) does not stop: every fault's "
                "distance is then 'never' and its force fraction is against a failing nominal"
            )
    if float(cases[0][2].params.fade_rate) > 0:
        result.notices.append(
            "the lining fades ([friction] fade_rate): the vehicle with one faulty unit takes each unit's "
            "force at the speed it was simulated at (its own stop, or a held speed past it), not at the "
            "vehicle's, so its disc temperatures and fade are that stop's (an approximation)"
        )
    result.checks = checks(spec, result)
    result.wall_time = time.perf_counter() - start
    return result


def checks(spec: Spec, result: FaultsResult) -> list[Check]:
    """The gate's faults group ([requirements.faults]; none without it)."""
    req = spec.requirements.faults
    if req is None:
        return []
    out = []
    worst = result.worst_fraction
    if worst is not None:
        out.append(
            Check.of(
                "fault_force_fraction",
                worst.effect["force_fraction"],
                ">=",
                req.min_force_fraction,
                "1",
                f"Braking force left under the worst single fault ({worst.name}, {worst.case})",
                "requirements.faults.min_force_fraction",
                hint=f"the fault {worst.name} ({worst.case}) leaves "
                f"{worst.effect['force_fraction']:.0%} of the force: make the design tolerate it (sehb "
                "faults lists every fault)",
            )
        )
    limit = req.max_stopping_distance
    if limit is None:
        limit = spec.requirements.stopping_distance / max(req.min_force_fraction, 1e-3)
    top = result.rows[0] if result.rows else None
    if top is not None:
        out.append(
            Check.of(
                "fault_stopping_distance",
                top.effect["stopping_distance"],
                "<=",
                limit,
                "m",
                f"Longest single-fault stopping distance ({top.name}, {top.case})",
                "requirements.faults.max_stopping_distance",
                hint=f"the fault {top.name} ({top.case}) "
                + (
                    "is the longest stop"
                    if top.effect["stopping_distance"] is not None
                    else "does not stop the vehicle"
                ),
            )
        )
    return out
