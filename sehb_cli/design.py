"""Design engine: from requirements to hardware and controller that pass the design gate.

``design(loaded)`` searches the hardware the spec leaves open (the fields it takes from the
prototype): the gear ratio over :data:`GEAR_RATIOS`, the valve from :data:`VALVE_CATALOGUE`, the
cylinders from ISO 3320 (as ``sehb size`` chooses them: the smallest supporting bore within
``max_pressure``, the smallest actuator bore meeting Eq. 1 at mu_min) and the actuator spring (the
moment-balance force of Eq. 11 with :data:`SPRING_RESERVE`); whatever the spec gives is fixed.

The valve's kind too, where the spec leaves ``[valve] kind`` out (:data:`VALVE_KINDS`): the 4/3
proportional valve's candidates come first, the four 2/2 seat valves' (:data:`SEAT_CATALOGUE`)
after them, so the seat valves are the design only when no 4/3 candidate passes; that is where
the spool's leakage empties the supporting chamber over the stop (the sizing's
``support_chamber_volume``, with the leakage over the longest stop, or the gate's stop checks
of the hold). A seat-valve candidate has no gain to tune: its switching law is chosen from
:data:`SWITCHING_LAWS` (where the spec leaves the law open) by :func:`choose_law`.

Objective, stated: the smallest valve (nominal flow, then bandwidth), then the smallest supporting
cylinder, then the lowest supporting pressure of the sizing, with every requirement of
``sehb check`` met, each margin at least its ``requirements.min_*``. Besides the bore sizing chooses
(the smallest within ``max_pressure`` statically), the next ISO bore is a candidate too: the
pressure peaks of a step exceed the static pressure. Candidates are ranked by the objective first
and judged in that order, each
by the same code as ``sehb check`` (:func:`sehb_cli.gate.evaluate`) after ``sehb tune`` has chosen
its controller; the first that passes is the design. Cheap stages come first: sizing, then the
build-up with the valve wide open, then the tuned controller, then the gate. No I/O, no printing.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from sehb_cli import gate, simulate, sizing
from sehb_cli import tune as tuning
from sehb_cli.errors import SehbError
from sehb_cli.physics import iso3320
from sehb_cli.resolved import Design
from sehb_cli.spec import Spec

GEAR_RATIOS = (1.4, 1.6, 1.8, 2.0, 2.2, 2.5, 2.8, 3.2)
"""Gear ratios i_L searched, [-] (the paper's 1.8 among them)."""
VALVE_CATALOGUE = (
    (2.0, 30.0),
    (2.0, 60.0),
    (4.0, 30.0),
    (4.0, 60.0),
    (8.0, 60.0),
    (8.0, 100.0),
    (16.0, 60.0),
    (16.0, 100.0),
)
"""Proportional valves searched: (nominal flow [l/min] per metering edge at the spec's rated drop,
natural frequency [Hz]); 2 l/min at 30 Hz is the paper's valve."""
VALVE_KINDS = ("4/3 proportional", "2/2 switching")
"""Valve kinds searched where the spec leaves ``[valve] kind`` out, in the order they are judged:
the paper's 4/3 valve first (one valve, a continuous law whose gain margin is verified, no wear
counted in switchings), then the four seat valves its Sec. 1 and 4.1 name as the next step."""
SEAT_CATALOGUE = (1.0, 2.0, 4.0, 8.0)
"""Seat valves searched: the nominal flow of one fully open seat valve [l/min] at the spec's
``seat_pressure_drop`` (the same flows as :data:`VALVE_CATALOGUE`'s edges up from 4 l/min; the
seat valves' timing and rating are the spec's)."""
SWITCHING_LAWS = (
    {"switching_law": "three-level", "deadband": 0.02, "hysteresis": 0.01},
    {"switching_law": "three-level", "deadband": 0.03, "hysteresis": 0.02},
    {"switching_law": "three-level", "deadband": 0.04, "hysteresis": 0.03},
    {"switching_law": "pwm", "pwm_frequency": 50.0, "pwm_deadband": 0.02},
)
"""Switching laws tried for a seat-valve candidate ([controller] fields): the three-level law at
deadbands of 2, 3 and 4 % of the reference, each closing the valves once the error is back within
1 % (below 2 % the prototype's force cycles, ``sehb check-stability``; above 4 % the hold's
force deviation nears the gate's 5 %), and the PWM law at its defaults (50 Hz, the duty from the
spec's gain, a 2 % dead zone)."""
DESIGN_CHOSEN = (
    "valve.kind",
    "valve.seat_nominal_flow",
    "controller.switching_law",
    "controller.deadband",
    "controller.hysteresis",
    "controller.pwm_frequency",
    "controller.pwm_deadband",
)
"""Fields the printed prototype does not state (each takes its model default) that the design
chooses where the spec does not state them either: the command layer adds those a spec leaves out
to the ``defaults`` it passes."""


def open_defaults(defaults: tuple[str, ...], raw: dict[str, Any]) -> tuple[str, ...]:
    """The defaulted paths of a loaded spec with the :data:`DESIGN_CHOSEN` fields its file
    (``raw``, as read) does not state: what :func:`design` may choose."""
    stated = {f"{s}.{k}" for s, fields in raw.items() if isinstance(fields, dict) for k in fields}
    return tuple(defaults) + tuple(p for p in DESIGN_CHOSEN if p not in stated and p not in defaults)


LAW_FIELDS = tuple(p for p in DESIGN_CHOSEN if p.startswith("controller."))
"""The switching law's fields: the design chooses the law only where the spec states none of them."""
BUILD_UP_SHARE = 0.75
"""A candidate whose build-up with the valve wide open takes more than this share of the settling
time is not tuned: the closed loop needs the rest to settle. A coarse filter, set to reject only
the hopeless: on the regional car the design found builds up in 69 % of 0.5 s, while on the tram
candidates that built up in 63 to 69 % fell in tune."""
SPRING_RESERVE = 1.25
"""Actuator spring force chosen as this times the force the moment balance requires, [-]."""
SPRING_STEP = 50.0
"""The chosen spring force is rounded up to a multiple of this, [N]."""
CHAIN_RESERVE = 1.25
"""Chamber, HP accumulator and LP tank are chosen for this times the oil the chain needs, [-]."""
LP_FULL_PRESSURE = 5e5
"""Pressure of the chosen LP tank when full, [Pa] (gauge): the paper's "around 5 bar" (Sec. 4.1)."""
PRECHARGE_STEP = 1e5
"""The chosen HP precharge is the retraction pressure rounded up to a multiple of this, [Pa]."""
CHAIN_FIELDS = {
    "support_cylinder.chamber_volume": "chamber",
    "accumulators.high_pressure_capacity": "hp",
    "accumulators.high_pressure_gas_volume": "hp",
    "accumulators.high_pressure_precharge": "hp",
    "accumulators.low_pressure_capacity": "lp",
    "accumulators.low_pressure_gas_volume": "lp",
}
"""The fields of the hydraulic chain the design chooses where the spec leaves them open; each part
(chamber, HP accumulator, LP tank) is chosen only when all its fields are open."""


@dataclass
class Candidate:
    """One design considered: its hardware, how far it got, and why it fell (SI)."""

    gear_ratio: float
    valve_flow: float
    """The 4/3 valve's nominal flow per metering edge, or one seat valve's, [m^3/s]."""
    valve_frequency: float
    """The 4/3 valve's natural frequency, or the seat valves' max switching frequency, [Hz]."""
    support: tuple[float, float] | None = None
    actuator: tuple[float, float] | None = None
    spring_force: float | None = None
    support_pressure: float | None = None
    stage: str = "sizing"
    passed: bool = False
    reason: str = ""
    controller: dict[str, Any] | None = None
    wall_time: float = 0.0
    chain: dict[str, float] = field(default_factory=dict)
    """The hydraulic chain chosen (field path: SI value), where the spec left it open."""
    spec: Any = field(default=None, repr=False)
    """The candidate's resolved spec (with its tuned controller once it passed)."""
    design: Any = field(default=None, repr=False)
    """The candidate resolved once (:class:`~sehb_cli.resolved.Design`), for every stage it meets."""
    valve_kind: str = "4/3 proportional"
    laws: list[dict[str, Any]] = field(default_factory=list)
    """Seat valves: each switching law tried on the stop (its fields, passed, the busiest valve's
    switchings in the stop, the reason it fell), in the order :func:`choose_law` ranks them."""

    @property
    def switching(self) -> bool:
        return self.valve_kind == "2/2 switching"

    def to_dict(self) -> dict[str, Any]:
        return {
            "gear_ratio": self.gear_ratio,
            "valve_kind": self.valve_kind,
            "valve_nominal_flow": self.valve_flow,
            "valve_natural_frequency": None if self.switching else self.valve_frequency,
            "seat_nominal_flow": self.valve_flow if self.switching else None,
            "max_switching_frequency": self.valve_frequency if self.switching else None,
            "switching_laws": list(self.laws),
            "support_cylinder": list(self.support) if self.support else None,
            "actuator": list(self.actuator) if self.actuator else None,
            "spring_force": self.spring_force,
            "support_pressure": self.support_pressure,
            "stage": self.stage,
            "passed": self.passed,
            "reason": self.reason,
            "controller": self.controller,
            "wall_time": self.wall_time,
            "chain": dict(self.chain),
        }


@dataclass
class DesignResult:
    """The design found (or None), every candidate considered, and what conflicts if none passes."""

    source: str
    objective: str
    candidates: list[Candidate]
    chosen: Candidate | None
    spec: Spec | None
    conflicts: list[str] = field(default_factory=list)
    fixed: list[str] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        return self.chosen is not None

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of ``sehb design --json`` (a public contract)."""
        return {
            "passed": self.passed,
            "objective": self.objective,
            "fixed": self.fixed,
            "chosen": self.chosen.to_dict() if self.chosen else None,
            "candidates": [c.to_dict() for c in self.candidates],
            "conflicts": self.conflicts,
        }


OBJECTIVE = (
    "smallest valve (nominal flow, then bandwidth), then smallest supporting cylinder, then lowest "
    "supporting pressure; the 4/3 valve before the four 2/2 seat valves; every requirement of sehb "
    "check met"
)


def _free(spec: Spec, defaults: tuple[str, ...], sections: tuple[str, ...], path: str) -> bool:
    """Whether the spec leaves ``path`` open: it came from the prototype, or it is omitted (a
    cylinder's bore, which sizing chooses)."""
    section, _, name = path.partition(".")
    if path in defaults or section in sections:
        return True
    return getattr(getattr(spec, section), name, 0) is None


def _with(spec: Spec, changes: dict[str, dict[str, Any]]) -> Spec:
    data = spec.model_dump()
    for section, values in changes.items():
        data[section] = {**data[section], **values}
    return Spec.model_validate(data)


def requirement_conflicts(spec: Spec) -> list[str]:
    """Requirements no hardware can meet together (checked on the sizing, whose checks of the
    vehicle and route do not depend on the brake), each with the smallest change that resolves it."""
    result = sizing.size(spec)
    out = []
    for name in ("adhesion", "stopping_distance"):
        for c in result.checks:
            if c.name == name and not c.passed:
                out.append(
                    f"{c.description} ({c.value:.3g} {c.relation} {c.limit:.3g}): {c.hint or 'relax it'}"
                )
    return out


def candidates(
    spec: Spec,
    defaults: tuple[str, ...],
    sections: tuple[str, ...],
    ratios: tuple[float, ...] = GEAR_RATIOS,
    valves: tuple[tuple[float, float], ...] = VALVE_CATALOGUE,
    seats: tuple[float, ...] = SEAT_CATALOGUE,
) -> tuple[list[Candidate], list[str]]:
    """Every candidate the free fields allow, sized and ranked by the objective (the 4/3 valve's
    before the seat valves' where the kind is open)."""
    fixed = []
    free_ratio = _free(spec, defaults, sections, "calliper.gear_ratio")
    free_flow = _free(spec, defaults, sections, "valve.nominal_flow")
    free_freq = _free(spec, defaults, sections, "valve.natural_frequency")
    free_kind = _free(spec, defaults, sections, "valve.kind")
    free_seat = _free(spec, defaults, sections, "valve.seat_nominal_flow")
    free_support = _free(spec, defaults, sections, "support_cylinder.bore")
    free_actuator = _free(spec, defaults, sections, "actuator.bore")
    free_spring = _free(spec, defaults, sections, "actuator.spring_force")
    free_chain = {
        part
        for part in set(CHAIN_FIELDS.values())
        if all(_free(spec, defaults, sections, f) for f, p in CHAIN_FIELDS.items() if p == part)
    }
    kinds = VALVE_KINDS if free_kind else (spec.valve.kind,)
    for path, free in (
        ("calliper.gear_ratio", free_ratio),
        ("valve.kind", free_kind),
        ("valve.nominal_flow", free_flow or "4/3 proportional" not in kinds),
        ("valve.natural_frequency", free_freq or "4/3 proportional" not in kinds),
        ("valve.seat_nominal_flow", free_seat or "2/2 switching" not in kinds),
        ("support_cylinder.bore", free_support),
        ("actuator.bore", free_actuator),
        ("actuator.spring_force", free_spring),
    ):
        if not free:
            fixed.append(path)
    ratio_set = ratios if free_ratio else (spec.calliper.ratio,)
    given_flow = spec.valve.nominal_flow * 60000.0  # l/min
    if free_flow and free_freq:
        valve_set = list(valves)
    elif free_flow:
        valve_set = [(f, spec.valve.natural_frequency) for f in sorted({f for f, _ in valves})]
    elif free_freq:
        valve_set = [(given_flow, n) for n in sorted({n for _, n in valves})]
    else:
        valve_set = [(given_flow, spec.valve.natural_frequency)]
    seat_set = list(seats) if free_seat else [spec.valve.seat_nominal_flow * 60000.0]
    f_max = spec.valve.max_switching_frequency
    hardware = [("4/3 proportional", flow, freq) for flow, freq in valve_set] * ("4/3 proportional" in kinds)
    hardware += [("2/2 switching", flow, f_max) for flow in seat_set] * ("2/2 switching" in kinds)
    out = []
    for kind, flow, freq in hardware:
        for ratio in ratio_set:
            for bump in (0, 1) if free_support else (0,):
                out.append(
                    _candidate(
                        spec,
                        ratio,
                        flow,
                        freq,
                        bump,
                        free_support,
                        free_actuator,
                        free_spring,
                        free_chain,
                        kind,
                    )
                )
    out.sort(
        key=lambda c: (
            VALVE_KINDS.index(c.valve_kind),
            c.valve_flow,
            c.valve_frequency,
            c.support[0] if c.support else math.inf,
            c.support_pressure or math.inf,
        )
    )
    return out, fixed


def _candidate(
    spec: Spec,
    ratio: float,
    flow: float,
    freq: float,
    bump: int,
    free_support: bool,
    free_actuator: bool,
    free_spring: bool,
    free_chain: set[str] = frozenset(),  # type: ignore[assignment]
    kind: str = "4/3 proportional",
) -> Candidate:
    """One candidate, sized: the valve of ``kind`` (the 4/3 valve's ``flow`` [l/min] per edge at
    ``freq`` [Hz], or four seat valves of ``flow`` each), the cylinders as sizing chooses them (the
    supporting bore ``bump`` ISO sizes larger), the spring from the moment balance with its reserve,
    and the parts of the hydraulic chain ``free_chain`` names from the chain they serve
    (:func:`choose_chain`)."""
    c = Candidate(ratio, flow / 60000.0, freq, valve_kind=kind)
    valve = (
        {"kind": kind, "seat_nominal_flow": flow / 60000.0}
        if kind == "2/2 switching"
        else {"kind": kind, "nominal_flow": flow / 60000.0, "natural_frequency": freq}
    )
    changes: dict[str, dict[str, Any]] = {
        "calliper": {"gear_ratio": ratio, "support_lever": None, "friction_lever": None},
        "valve": valve,
    }
    if free_support:
        changes["support_cylinder"] = {"bore": None, "rod": None}
    if free_actuator:
        changes["actuator"] = {"bore": None, "rod": None}
    try:
        trial = _with(spec, changes)
        resolved, choices = sizing.resolve(trial)
        if bump:
            larger = [b for b in iso3320.BORES if b > resolved.support_cylinder.bore]
            if len(larger) < bump:
                c.reason = "no larger ISO 3320 bore"
                return c
            bore = larger[bump - 1]
            again = {"support_cylinder": {"bore": bore, "rod": iso3320.rod_for_bore(bore)}}
            if free_actuator:
                again["actuator"] = {"bore": None, "rod": None}
            resolved, choices = sizing.resolve(_with(trial, again))
        if free_spring:
            needed = sizing.size(resolved, choices).value("actuator_spring_force_required")
            spring = math.ceil(SPRING_RESERVE * needed / SPRING_STEP) * SPRING_STEP
            resolved = _with(resolved, {"actuator": {"spring_force": spring}})
        if free_chain:
            c.chain = choose_chain(resolved, choices, free_chain)
            resolved = _with_paths(resolved, c.chain)
            initial = "accumulators.high_pressure_initial"
            if initial in {x.field for x in choices}:
                # the released state follows the accumulator chosen: derived again
                resolved, again = sizing.resolve(
                    _with(resolved, {"accumulators": {"high_pressure_initial": None}})
                )
                choices = tuple(x for x in choices if x.field != initial) + again
        design = Design(resolved, choices)
        sized = design.sizing
    except (SehbError, ValueError) as error:
        c.reason = str(error).splitlines()[0]
        return c
    sup, act = resolved.support_cylinder, resolved.actuator
    c.support, c.actuator = (sup.bore, sup.rod), (act.bore, act.rod)
    c.spring_force = act.spring_force
    c.support_pressure = sized.value("support_pressure_max")
    failed = [k for k in sized.checks if not k.passed]
    if failed:
        k = failed[0]
        c.reason = f"sizing: {k.name}" + (f" (to pass: {k.hint})" if k.hint else "")
    c.spec, c.design = resolved, design
    return c


def _with_paths(spec: Spec, values: dict[str, float]) -> Spec:
    changes: dict[str, dict[str, Any]] = {}
    for path, value in values.items():
        section, _, name = path.partition(".")
        changes.setdefault(section, {})[name] = value
    return _with(spec, changes)


def choose_chain(spec: Spec, choices: tuple[sizing.Choice, ...], parts: set[str]) -> dict[str, float]:
    """The hydraulic chain chosen for a resolved candidate from the chain it serves (the quantities
    of :func:`sehb_cli.sizing.hydraulic_chain`), each volume :data:`CHAIN_RESERVE` times the oil it
    must hold and rounded up to the R10 series of preferred numbers (ISO 3: no catalogue series of
    piston accumulators and cylinder chambers covers these few tens of millilitres), in this order:

    - ``lp``: the LP tank's gas volume V0 whose headroom from its initial pressure to full at
      :data:`LP_FULL_PRESSURE` holds the oil the actuator returns, V0 = V_LP / (p0 (1/p_i - 1/p_full)),
      and the capacity that fills it there, V_cap = V0 (1 - p0 / p_full) (isothermal);
    - ``hp``: the precharge at the retraction pressure the LP tank leaves (rounded up to
      :data:`PRECHARGE_STEP`), so that the cooled accumulator gives all it holds; the capacity for the
      retraction oil; the gas volume that the supporting pressure fills to that capacity
      (polytropic), V0 = V_cap / (1 - (p0 / p_c)^(1/n));
    - ``chamber``: the supporting chamber for the oil per braking with that HP capacity and the
      reserve for leakage over the stop, over the share the model keeps at its end stop.

    Returns the chosen values by field path, SI.
    """
    from sehb_cli.model.parameters import STROKE_RESERVE
    from sehb_cli.physics import brake

    out: dict[str, float] = {}
    atm, n = spec.fluid.atmospheric_pressure, spec.accumulators.polytropic_exponent
    v = sizing.size(spec, choices).quantities
    if "lp" in parts:
        acc = spec.accumulators
        p0, p_i, p_full = (
            acc.low_pressure_precharge + atm,
            acc.low_pressure_initial + atm,
            LP_FULL_PRESSURE + atm,
        )
        gas = brake.preferred_number(
            CHAIN_RESERVE * v["lp_return_volume"].value / brake.tank_headroom(p0, 1.0, p_i, p_full)
        )
        out["accumulators.low_pressure_gas_volume"] = gas
        out["accumulators.low_pressure_capacity"] = math.floor(gas * (1 - p0 / p_full) * 1e6) / 1e6
        spec = _with_paths(spec, out)
        v = sizing.size(spec, choices).quantities
    capacity = spec.accumulators.high_pressure_capacity
    if "hp" in parts:
        p_ret, p_c = v["retraction_pressure"].value, v["hp_charge_pressure"].value + atm
        precharge = math.ceil(p_ret / PRECHARGE_STEP) * PRECHARGE_STEP
        capacity = brake.preferred_number(CHAIN_RESERVE * v["hp_retraction_volume"].value)
        share = 1 - ((precharge + atm) / p_c) ** (1 / n)
        if share <= 0:
            raise SehbError(
                f"hydraulic chain: the supporting pressure {(p_c - atm) / 1e5:.1f} bar never charges an "
                f"HP accumulator above the retraction pressure {p_ret / 1e5:.1f} bar"
            )
        out["accumulators.high_pressure_precharge"] = precharge
        out["accumulators.high_pressure_capacity"] = capacity
        out["accumulators.high_pressure_gas_volume"] = brake.preferred_number(1.0001 * capacity / share)
    if "chamber" in parts:
        needed = (
            v["support_chamber_volume_required"].value - spec.accumulators.high_pressure_capacity + capacity
        )
        out["support_cylinder.chamber_volume"] = brake.preferred_number(
            CHAIN_RESERVE * needed / (1 - STROKE_RESERVE)
        )
    return out


def _build_up(design: Design, settle: float) -> str:
    """Empty if the valve wide open builds the design force within the settling time and the
    pressure peak stays within max_pressure, else why not (four seat valves: their law builds
    with the HP-to-bore valve open until the force is within its deadband, whatever the gain).

    Two steps with a gain that keeps the valve saturated to 2 % of the force (the build-up does not
    depend on the gain until then): at the spec's friction, and at mu_max, where the pressure peaks
    hardest when the high-pressure accumulator goes on block (that peak comes while the valve is
    still saturated, so it hardly depends on the gain either)."""
    spec, force = design.spec, design.support_force
    high = 1.0 / (0.02 * force)
    m = simulate.step_response(
        design, simulate.StepOptions(step=force, t_end=max(2 * settle, 0.6), gain=high)
    ).metrics
    reach = m["time_to_band"]
    flow = "valve.seat_nominal_flow" if spec.valve.kind == "2/2 switching" else "valve.nominal_flow"
    if reach is None or reach > BUILD_UP_SHARE * settle:
        shown = "never" if reach is None else f"{reach * 1e3:.0f} ms"
        return (
            f"build-up: with the valve wide open the force reaches the band at {shown}, later than "
            f"{BUILD_UP_SHARE:.0%} of the settling time {settle * 1e3:.0f} ms ({flow} too small)"
        )
    limit = spec.requirements.max_pressure
    if limit is not None:
        top = simulate.step_response(
            design,
            simulate.StepOptions(step=force, gain=high, mu=spec.friction.mu_max, friction="constant"),
        ).metrics
        if top["peak_support_pressure"] > limit:
            return (
                f"build-up: at mu_max the pressure peaks at {top['peak_support_pressure'] / 1e5:.0f} bar "
                f"when the accumulator goes on block, above max_pressure {limit / 1e5:.0f} bar"
            )
    return ""


def _law(controller: Any) -> dict[str, Any]:
    """The switching law's fields of a [controller] (its PWM frequency only for the PWM law)."""
    if controller.switching_law == "pwm":
        return {k: getattr(controller, k) for k in ("switching_law", "pwm_frequency", "pwm_deadband")}
    return {k: getattr(controller, k) for k in ("switching_law", "deadband", "hysteresis")}


def law_band(law: dict[str, Any]) -> float:
    """A switching law's band: the three-level law's deadband, the PWM law's dead zone [-]."""
    return law["pwm_deadband"] if law["switching_law"] == "pwm" else law["deadband"]


def law_label(law: dict[str, Any]) -> str:
    """A switching law in a few words: "three-level 3 %", "pwm 50 Hz 2 %"."""
    if law["switching_law"] == "pwm":
        return f"pwm {law['pwm_frequency']:g} Hz {law['pwm_deadband'] * 100:g} %"
    return f"three-level {law['deadband'] * 100:g} %"


def choose_law(design: Design, laws: tuple[dict[str, Any], ...]) -> list[dict[str, Any]]:
    """Each switching law of ``laws`` ([controller] fields) on a seat-valve design, judged on the
    stop from max speed at the spec's friction by the gate's own stop checks (the distance, the
    hold's force, end stop, hunting within the law's band and stroke reserve, and the valves' life
    where ``[requirements] valve_life_stops`` is given), ranked: the laws that pass first; among
    them, the one whose busiest valve switches least in the stop (the valves' life), a tie to the
    narrower band (:func:`law_band`: the closer tracking). Each entry: the law's fields, ``passed``,
    ``switchings_max`` (the busiest valve's switchings in the stop) and ``reason`` (the first check
    it fails)."""
    from sehb_cli import stop

    out = []
    for law in laws:
        trial = design.with_spec(_with(design.spec, {"controller": law}))
        stopped = stop.stop(trial, stop.StopOptions(compare=False))
        failed = [k for k in stopped.checks if not k.passed]
        reason = ""
        if failed:
            k = failed[0]
            reason = f"stop.{k.name} {k.value:.3g} {k.relation} {k.limit:.3g} {k.unit}"
        out.append(
            {
                **law,
                "passed": not failed,
                "switchings_max": stopped.metrics.get("switchings_max"),
                "reason": reason,
            }
        )
    out.sort(key=lambda r: (not r["passed"], r["switchings_max"] or 0, law_band(r)))
    return out


def _gate_reason(verdict: gate.DesignResult) -> str:
    """Why the gate rejects a candidate: its error, or the first requirement failed with its hint."""
    if verdict.error:
        return verdict.error
    r = (verdict.failed or verdict.requirements)[0]
    return f"gate: {r.name}" + (f" (to pass: {r.hint})" if r.hint else "")


def _judge_proportional(c: Candidate, trial: Design, source: str) -> None:
    """The 4/3 valve's candidate past its build-up: tune's scheduled gain, then the gate."""
    c.stage = "tune"
    tuned = tuning.tune(trial, compare=False, kinds=("scheduled",))
    c.controller = tuned.chosen.controller
    if not tuned.chosen.feasible:
        c.reason = "tune: no gain settles in time below the onset of hunting"
        return
    c.stage = "gate"
    verdict = gate.evaluate(tuned.tuned or tuned.tuned_spec, source)
    if verdict.passed:
        c.passed, c.stage, c.spec = True, "passed", tuned.tuned_spec
    else:
        c.reason = _gate_reason(verdict)


def _judge_switching(c: Candidate, trial: Design, source: str, laws: tuple[dict[str, Any], ...]) -> None:
    """The seat valves' candidate past its build-up: the laws ranked on the stop
    (:func:`choose_law`), then the gate on each that passes it, in that order, until one passes."""
    c.stage = "law"
    c.laws = choose_law(trial, laws)
    passing = [r for r in c.laws if r["passed"]]
    if not passing:
        c.reason = (
            "law: no switching law passes the stop ("
            + "; ".join(f"{law_label(r)}: {r['reason']}" for r in c.laws)
            + ")"
        )
        return
    c.stage = "gate"
    for r in passing:
        law = {k: v for k, v in r.items() if k not in ("passed", "switchings_max", "reason")}
        lawed = trial.with_spec(_with(trial.spec, {"controller": law}))
        verdict = gate.evaluate(lawed, source)
        r["gate"] = verdict.passed
        c.controller = law
        if verdict.passed:
            c.passed, c.stage, c.spec, c.reason = True, "passed", lawed.spec, ""
            return
        c.reason = _gate_reason(verdict)


def design(
    spec: Spec,
    defaults: tuple[str, ...],
    sections: tuple[str, ...],
    source: str = "",
    progress: Callable[[int, int, Candidate], None] | None = None,
    ratios: tuple[float, ...] = GEAR_RATIOS,
    valves: tuple[tuple[float, float], ...] = VALVE_CATALOGUE,
    seats: tuple[float, ...] = SEAT_CATALOGUE,
    laws: tuple[dict[str, Any], ...] = SWITCHING_LAWS,
) -> DesignResult:
    """Search the design space for the first candidate, by the objective, that passes the gate
    (a seat-valve candidate with the switching law :func:`choose_law` ranks first among ``laws``,
    or the spec's own law where it states one)."""
    conflicts = requirement_conflicts(spec)
    if conflicts:
        return DesignResult(source, OBJECTIVE, [], None, None, conflicts)
    found, fixed = candidates(spec, defaults, sections, ratios, valves, seats)
    if not all(_free(spec, defaults, sections, p) for p in LAW_FIELDS):
        laws = (_law(spec.controller),)
        if any(c.switching for c in found):
            fixed.append("controller.switching_law")
    settle = spec.requirements.settling_time or tuning.DEFAULT_SETTLING_TIME
    chosen = None
    for i, c in enumerate(found):
        if chosen is not None:
            c.stage, c.reason = "not needed", "a candidate before it in the objective's order passed"
            continue
        if c.reason:
            if progress:
                progress(i + 1, len(found), c)
            continue
        start = time.perf_counter()
        trial: Design = c.design
        try:
            c.stage = "build-up"
            c.reason = _build_up(trial, settle)
            if not c.reason:
                if c.switching:
                    _judge_switching(c, trial, source, laws)
                else:
                    _judge_proportional(c, trial, source)
                if c.passed:
                    chosen = c
        except SehbError as error:
            c.reason = f"{c.stage}: {str(error).splitlines()[0]}"
        c.wall_time = time.perf_counter() - start
        if progress:
            progress(i + 1, len(found), c)
    if chosen is None:
        conflicts = ["no candidate passes: " + (found[0].reason if found else "the spec leaves nothing open")]
    return DesignResult(source, OBJECTIVE, found, chosen, chosen.spec if chosen else None, conflicts, fixed)
