"""Sizing engine: from a spec to a complete, checked SEHB design ([PTMC07] Sec. 4).

``size(spec)`` resolves the cylinders the spec leaves open (ISO 3320), evaluates the sizing chain
of :mod:`sehb_cli.physics.brake` and returns every quantity (SI, with its equation) and every
design check. No I/O, no printing: the command layer renders the result.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import asdict, dataclass
from typing import Any

from sehb_cli.errors import SpecError, ValidityError
from sehb_cli.physics import brake, iso3320
from sehb_cli.physics.friction import FrictionModel
from sehb_cli.spec import Spec


@dataclass(frozen=True)
class Quantity:
    """A derived quantity: SI value and unit, the equation it comes from, a label and a group."""

    name: str
    value: float
    unit: str
    source: str
    label: str
    group: str


@dataclass(frozen=True)
class Check:
    """A design check: ``value`` must be ``relation`` (<= or >=) ``limit``; margin >= 1 passes.

    ``margin`` is limit / value for "<=" and value / limit for ">=": how many times over the
    requirement the design is (1.25 = 25 % in hand, 0.9 = 10 % short).
    """

    name: str
    passed: bool
    value: float
    limit: float
    margin: float
    unit: str
    relation: str
    description: str
    source: str
    hint: str = ""
    """What to change where the check fails: the field, the direction and how much."""

    @classmethod
    def of(
        cls,
        name: str,
        value: float | None,
        relation: str,
        limit: float,
        unit: str,
        description: str,
        source: str,
        hint: str = "",
    ) -> Check:
        """The check of ``value relation limit``; a missing value (never reached) fails with margin 0."""
        if value is None:
            return cls(name, False, math.nan, float(limit), 0.0, unit, relation, description, source, hint)
        if relation == "<=":
            margin = limit / value if value > 0 else math.inf
        else:
            margin = value / limit if limit > 0 else math.inf
        return cls(
            name,
            bool(margin >= 1.0),
            float(value),
            float(limit),
            float(margin),
            unit,
            relation,
            description,
            source,
            hint,
        )


@dataclass(frozen=True)
class Choice:
    """A value the engine chose because the spec left it open."""

    field: str
    value: float
    unit: str
    reason: str


@dataclass(frozen=True)
class SizingResult:
    """Everything ``sehb size`` reports."""

    spec: Spec
    quantities: dict[str, Quantity]
    checks: tuple[Check, ...]
    choices: tuple[Choice, ...] = ()
    notices: tuple[str, ...] = ()

    @property
    def passed(self) -> bool:
        """True when every check passes."""
        return all(check.passed for check in self.checks)

    @property
    def failed(self) -> tuple[Check, ...]:
        return tuple(check for check in self.checks if not check.passed)

    def value(self, name: str) -> float:
        """The SI value of a quantity by name."""
        return self.quantities[name].value

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of ``sehb size --json`` (a public contract)."""
        return {
            "quantities": {
                q.name: {
                    "value": q.value,
                    "unit": q.unit,
                    "source": q.source,
                    "label": q.label,
                    "group": q.group,
                }
                for q in self.quantities.values()
            },
            "checks": [asdict(c) for c in self.checks],
            "passed": self.passed,
            "choices": [asdict(c) for c in self.choices],
            "notices": list(self.notices),
            "spec": spec_to_dict(self.spec),
        }


def spec_to_dict(spec: Spec) -> dict[str, Any]:
    """The resolved spec in SI floats, as a plain dict (no ``design`` table, no None values)."""
    data = spec.model_dump(exclude={"design"})
    return {
        name: {k: v for k, v in section.items() if v is not None}
        for name, section in data.items()
        if section is not None  # a stated-only section the spec leaves out ([duty])
    }


# --- resolution of the cylinders -------------------------------------------------------------------


def _sides(spec: Spec) -> tuple[str, ...]:
    """Supporting-cylinder sides that carry the supporting force in service ([NOTES] 1)."""
    cyl = spec.support_cylinder
    if cyl.rod_ends == "double":
        return ("annulus",)
    return ("annulus", "bore") if spec.vehicle.travel == "both" else (cyl.forward_side,)


def _support_areas(bore: float, rod: float, rod_ends: str) -> dict[str, float]:
    annulus = brake.annulus_area(bore, rod)
    return {"annulus": annulus, "bore": annulus if rod_ends == "double" else brake.circle_area(bore)}


def resolve(spec: Spec) -> tuple[Spec, tuple[Choice, ...]]:
    """Fill the cylinder bores and rods the spec leaves open from the ISO 3320 series.

    Supporting cylinder: the smallest bore (with the ISO rod nearest 0.625 x bore, unless the rod is
    given) that keeps the supporting pressure at or under ``requirements.max_pressure`` on every
    side that carries the force. Actuator: the smallest bore that meets the self-energisation
    precondition ([PTMC07] Eq. 1) at ``friction.mu_min`` on every such side.
    """
    choices: list[Choice] = []
    sup = spec.support_cylinder
    act = spec.actuator
    force_support = support_force_demand(spec)
    sides = _sides(spec)

    def support_ok(bore: float, rod: float) -> bool:
        if rod >= bore:
            return False
        areas = _support_areas(bore, rod, sup.rod_ends)
        p_max = spec.requirements.max_pressure
        assert p_max is not None
        return all(force_support / areas[s] <= p_max for s in sides)

    sup_bore, sup_rod = sup.bore, sup.rod
    if sup_bore is None:
        if spec.requirements.max_pressure is None:
            raise SpecError(
                "support_cylinder.bore: omitted, and requirements.max_pressure is not given; "
                "give a bore, or the pressure limit to choose one by"
            )
        bore = iso3320.smallest_bore(lambda b: support_ok(b, sup_rod or iso3320.rod_for_bore(b)))
        if bore is None:
            raise SpecError(
                f"support_cylinder.bore: no ISO 3320 bore keeps the supporting pressure under "
                f"{spec.requirements.max_pressure / 1e5:g} bar"
            )
        sup_bore = bore
        choices.append(
            Choice(
                "support_cylinder.bore",
                bore,
                "m",
                f"smallest ISO 3320 bore with supporting pressure <= "
                f"{spec.requirements.max_pressure / 1e5:g} bar",
            )
        )
    sup_rod = _rod("support_cylinder", sup_bore, sup_rod, choices)

    areas = _support_areas(sup_bore, sup_rod, sup.rod_ends)
    act_bore, act_rod = act.bore, act.rod
    if act_bore is None:
        ratio = spec.calliper.ratio
        mu_min = spec.friction.mu_min
        bore = iso3320.smallest_bore(
            lambda b: (
                all(brake.mu_required(ratio, areas[s], brake.circle_area(b)) <= mu_min for s in sides)
                and (act_rod is None or act_rod < b)
            )
        )
        if bore is None:
            raise SpecError(
                "actuator.bore: no ISO 3320 bore meets the self-energisation precondition "
                f"at mu_min = {mu_min:g}"
            )
        act_bore = bore
        choices.append(
            Choice("actuator.bore", bore, "m", f"smallest ISO 3320 bore meeting Eq. 1 at mu_min = {mu_min:g}")
        )
    act_rod = _rod("actuator", act_bore, act_rod, choices)

    resolved = spec.model_copy(
        update={
            "support_cylinder": sup.model_copy(update={"bore": sup_bore, "rod": sup_rod}),
            "actuator": act.model_copy(update={"bore": act_bore, "rod": act_rod}),
        }
    )
    return resolved, tuple(choices)


def _rod(section: str, bore: float, rod: float | None, choices: list[Choice]) -> float:
    """The given rod, checked against the bore, or the ISO 3320 rod for it (recorded as a choice)."""
    if rod is None:
        rod = iso3320.rod_for_bore(bore)
        choices.append(
            Choice(f"{section}.rod", rod, "m", f"ISO 3320 rod nearest {iso3320.ROD_TO_BORE} x bore")
        )
    if rod >= bore:
        raise SpecError(f"{section}.rod: {rod * 1e3:g} mm must be smaller than the bore {bore * 1e3:g} mm")
    return rod


def deceleration(spec: Spec) -> tuple[float, float]:
    """(design deceleration, deceleration the stopping distance needs), [m/s^2]."""
    req, veh = spec.requirements, spec.vehicle
    try:
        needed = brake.deceleration_from_stopping_distance(
            veh.max_speed, req.stopping_distance, req.response_time
        )
    except ValueError as exc:
        raise SpecError(f"requirements.stopping_distance: {exc}") from None
    return (req.deceleration if req.deceleration is not None else needed), needed


def support_force_demand(spec: Spec) -> float:
    """Supporting force that gives the design deceleration with the new wheel, [N] ([PTMC07] Eq. 7 to 9).

    What the superior control unit commands: the retardation force per disc for the design
    deceleration on the down-gradient, as a friction force (Eq. 8) and through the gear ratio (Eq. 2).
    """
    d, _ = deceleration(spec)
    veh = spec.vehicle
    f_d = brake.retardation_force(veh.mass, veh.discs, veh.rotary_inertia_factor, d, spec.requirements.slope)
    return brake.support_force(
        brake.friction_force(f_d, spec.wheel.diameter_new, spec.disc.friction_radius), spec.calliper.ratio
    )


# --- the sizing chain ------------------------------------------------------------------------------


def size(spec: Spec, resolved: tuple[Choice, ...] | None = None) -> SizingResult:
    """Size the brake: every quantity of the chain and every design check ([PTMC07] Sec. 4).

    ``resolved``: the choices of a spec that :func:`resolve` has already resolved (a
    :class:`~sehb_cli.resolved.Design`), which is then not resolved again.
    """
    spec, choices = resolve(spec) if resolved is None else (spec, resolved)
    veh, req, fr = spec.vehicle, spec.requirements, spec.friction
    sup, act, acc = spec.support_cylinder, spec.actuator, spec.accumulators
    assert sup.bore is not None and sup.rod is not None and act.bore is not None and act.rod is not None
    out: dict[str, Quantity] = {}
    checks: list[Check] = []
    notices: list[str] = []

    def q(name: str, value: float, unit: str, source: str, label: str, group: str) -> float:
        out[name] = Quantity(name, float(value), unit, source, label, group)
        return float(value)

    def check(
        name: str, value: float, relation: str, limit: float, unit: str, description: str, source: str
    ) -> None:
        checks.append(Check.of(name, value, relation, limit, unit, description, source))

    # requirements: deceleration, adhesion, energy
    g = "requirements"
    d, d_needed = deceleration(spec)
    q("deceleration_required", d_needed, "m/s^2", "NOTES 1", "Deceleration for the stopping distance", g)
    q(
        "deceleration",
        d,
        "m/s^2",
        "spec" if req.deceleration is not None else "NOTES 1",
        "Design deceleration",
        g,
    )
    braking_distance = q(
        "braking_distance",
        veh.max_speed**2 / (2 * d),
        "m",
        "kinematics",
        "Braking distance at the design deceleration",
        g,
    )
    stop = q(
        "stopping_distance",
        veh.max_speed * req.response_time + braking_distance,
        "m",
        "kinematics",
        "Stopping distance at the design deceleration",
        g,
    )
    adhesion = q(
        "adhesion_demand",
        brake.adhesion_demand(d, req.slope),
        "1",
        "NOTES 1",
        "Adhesion demand on the gradient",
        g,
    )
    e_kin = q(
        "kinetic_energy_per_disc",
        brake.kinetic_energy_per_disc(veh.mass, veh.discs, veh.rotary_inertia_factor, veh.max_speed),
        "J",
        "NOTES 1",
        "Kinetic energy per disc",
        g,
    )
    q(
        "energy_per_disc",
        e_kin + brake.gradient_energy_per_disc(veh.mass, veh.discs, req.slope, braking_distance),
        "J",
        "NOTES 1",
        "Energy per disc (with the gradient share)",
        g,
    )

    # forces
    g = "forces"
    f_d = q(
        "retardation_force",
        brake.retardation_force(veh.mass, veh.discs, veh.rotary_inertia_factor, d, req.slope),
        "N",
        "Eq. 7",
        "Retardation force per disc",
        g,
    )
    f_brake = q(
        "friction_force",
        brake.friction_force(f_d, spec.wheel.diameter_new, spec.disc.friction_radius),
        "N",
        "Eq. 8",
        "Friction force, new wheel",
        g,
    )
    q(
        "friction_force_worn",
        brake.friction_force(f_d, spec.wheel.diameter_worn, spec.disc.friction_radius),
        "N",
        "Eq. 8",
        "Friction force, worn wheel",
        g,
    )
    ratio = q("gear_ratio", spec.calliper.ratio, "1", "Eq. 9", "Gear ratio i_L", g)
    f_sup = q("support_force", brake.support_force(f_brake, ratio), "N", "Eq. 2, 9", "Supporting force", g)
    f_n_max = q(
        "normal_force_max", brake.normal_force(f_brake, fr.mu_min), "N", "Sec. 3", "Normal force at mu_min", g
    )
    f_n_min = q(
        "normal_force_min", brake.normal_force(f_brake, fr.mu_max), "N", "Sec. 3", "Normal force at mu_max", g
    )
    q("peak_power_per_disc", f_d * veh.max_speed, "W", "NOTES 1", "Peak braking power per disc", g)

    # hydraulics
    g = "hydraulics"
    areas = _support_areas(sup.bore, sup.rod, sup.rod_ends)
    q("support_area_annulus", areas["annulus"], "m^2", "geometry", "Supporting cylinder, annulus", g)
    q("support_area_bore", areas["bore"], "m^2", "geometry", "Supporting cylinder, bore side", g)
    a_ba = q("actuator_area_bore", brake.circle_area(act.bore), "m^2", "geometry", "Actuator, piston face", g)
    a_ring = q(
        "actuator_area_annulus",
        brake.annulus_area(act.bore, act.rod),
        "m^2",
        "geometry",
        "Actuator, ring side",
        g,
    )
    p_side = {s: f_sup / a for s, a in areas.items()}
    q("support_pressure_annulus", p_side["annulus"], "Pa", "Sec. 4.1", "Supporting pressure, annulus", g)
    q("support_pressure_bore", p_side["bore"], "Pa", "Sec. 4.1", "Supporting pressure, bore side", g)
    sides = _sides(spec)
    p_max = q(
        "support_pressure_max",
        max(p_side[s] for s in sides),
        "Pa",
        "Sec. 4.1",
        "Highest supporting pressure",
        g,
    )
    q("actuator_pressure_mu_min", f_n_max / a_ba, "Pa", "Eq. 1", "Actuator pressure at mu_min", g)
    q("actuator_pressure_mu_max", f_n_min / a_ba, "Pa", "Eq. 1", "Actuator pressure at mu_max", g)
    mu_req = {s: brake.mu_required(ratio, areas[s], a_ba) for s in areas}
    q("mu_required_annulus", mu_req["annulus"], "1", "Eq. 1", "Self-energisation needs mu >=, annulus", g)
    q("mu_required_bore", mu_req["bore"], "1", "Eq. 1", "Self-energisation needs mu >=, bore side", g)
    governing = max(sides, key=lambda s: mu_req[s])
    q(
        "self_energisation_factor_min",
        brake.self_energisation_factor(fr.mu_min, ratio, areas[governing], a_ba),
        "1",
        "Eq. 5",
        "Self-energisation factor at mu_min",
        g,
    )
    q(
        "self_energisation_factor_max",
        brake.self_energisation_factor(fr.mu_max, ratio, areas[governing], a_ba),
        "1",
        "Eq. 5",
        "Self-energisation factor at mu_max",
        g,
    )

    # mechanics: stiffness chain, strokes, springs, volumes
    g = "mechanics"
    c_pad = q(
        "pad_stiffness",
        brake.pad_stiffness(spec.pads.lining_modulus, spec.pads.area, spec.pads.thickness),
        "N/m",
        "Eq. 12",
        "Pad stiffness",
        g,
    )
    c_cd = q(
        "calliper_and_disc_stiffness",
        spec.stiffness.combined,
        "N/m",
        "spec",
        "Calliper and disc stiffness",
        g,
    )
    c_tot = q("total_stiffness", brake.total_stiffness(c_pad, c_cd), "N/m", "Eq. 13", "Total stiffness", g)
    deflection = q("elastic_deflection", f_n_max / c_tot, "m", "Eq. 13", "Elastic deflection at mu_min", g)
    stroke = q(
        "actuator_stroke_per_braking",
        act.clearance + deflection,
        "m",
        "Eq. 13",
        "Actuator stroke per braking",
        g,
    )
    v_act = q("actuator_oil_volume", stroke * a_ba, "m^3", "NOTES 1", "Actuator oil volume per braking", g)
    v_sup = q(
        "support_oil_volume",
        v_act + acc.high_pressure_capacity,
        "m^3",
        "NOTES 1",
        "Oil per braking, supporting chamber",
        g,
    )
    a_small = min(areas[s] for s in sides)
    q("support_stroke", v_sup / a_small, "m", "NOTES 1", "Supporting-piston stroke per braking", g)
    f_dp = q(
        "actuator_pressure_force",
        brake.pressure_force(act.counter_pressure, act.rod),
        "N",
        "Eq. 10",
        "Counter-pressure force on the actuator",
        g,
    )
    f_spring_req = q(
        "actuator_spring_force_required",
        brake.actuator_spring_force_moment_balance(
            f_dp, act.breakaway_force, sup.breakaway_force, sup.spring_preload, ratio, fr.mu_min
        ),
        "N",
        "Eq. 11, NOTES 1",
        "Actuator spring force required",
        g,
    )
    q(
        "actuator_spring_force_printed",
        brake.actuator_spring_force_printed(
            f_dp, act.breakaway_force, sup.breakaway_force, sup.spring_preload, fr.mu_min
        ),
        "N",
        "Eq. 11",
        "Actuator spring force, as printed",
        g,
    )
    retraction = q(
        "accumulator_retraction_stroke",
        acc.high_pressure_capacity / a_ring,
        "m",
        "NOTES 1",
        "Retraction stroke from the HP accumulator",
        g,
    )
    q(
        "accumulator_retraction_stroke_rod_area",
        acc.high_pressure_capacity / brake.circle_area(act.rod),
        "m",
        "NOTES 1",
        "Same on the rod area (paper: > 3.5 mm)",
        g,
    )
    p_pad_max = q("pad_pressure_max", f_n_max / spec.pads.area, "Pa", "NOTES 1", "Pad pressure at mu_min", g)
    p_pad_min = q("pad_pressure_min", f_n_min / spec.pads.area, "Pa", "NOTES 1", "Pad pressure at mu_max", g)
    v_slide = q(
        "sliding_speed",
        brake.sliding_speed(veh.max_speed, spec.wheel.diameter_new, spec.disc.friction_radius),
        "m/s",
        "NOTES 1",
        "Sliding speed, new wheel",
        g,
    )
    v_slide_worn = q(
        "sliding_speed_worn",
        brake.sliding_speed(veh.max_speed, spec.wheel.diameter_worn, spec.disc.friction_radius),
        "m/s",
        "NOTES 1",
        "Sliding speed, worn wheel",
        g,
    )

    # the state-dependent friction model over the pad pressures and speeds of the design
    model = friction_model(spec)
    try:
        corners = [model.mu(p, v) for p in (p_pad_min, p_pad_max) for v in (v_slide, v_slide_worn)]
    except (OverflowError, ValueError, ZeroDivisionError):
        corners = [math.nan]
    if not all(math.isfinite(c) and c > 0 for c in corners):
        raise ValidityError(
            "[friction]: the state-dependent model gives no finite friction coefficient at the design's pad "
            "pressures and sliding speeds; check intercept_coefficient, exponent_coefficient, exponent_power"
        )
    mu_model = q(
        "friction_model_mu_min",
        min(corners),
        "1",
        "Eq. 16, NOTES 2",
        "Friction model at full speed, lowest",
        "forces",
    )
    if mu_model < fr.mu_min:
        notices.append(
            f"the friction model gives mu = {mu_model:.3f} at full speed, below friction.mu_min = "
            f"{fr.mu_min:g}: the checks at mu_min may be optimistic"
        )
    if not (model.in_validity(p_pad_min) and model.in_validity(p_pad_max)):
        notices.append(
            f"pad pressures {p_pad_min / 1e5:.2f} to {p_pad_max / 1e5:.2f} bar leave the friction model's "
            f"fitted range {fr.pressure_min / 1e5:g} to {fr.pressure_max / 1e5:g} bar (below it the cubic "
            f"extrapolation, above it mu held at its {fr.pressure_max / 1e5:g} bar value)"
        )

    # checks
    labels = {"annulus": "annulus", "bore": "bore side"}
    for s in sides:
        check(
            f"self_energisation_{s}",
            mu_req[s],
            "<=",
            fr.mu_min,
            "1",
            f"Self-energisation at mu_min, {labels[s]} carrying the force",
            "Eq. 1",
        )
    if sup.rod_ends == "single" and veh.travel == "forward":
        other = "bore" if sup.forward_side == "annulus" else "annulus"
        notices.append(
            f"travel = 'forward': the {labels[other]} of the supporting cylinder is not checked "
            f"(it would need mu >= {mu_req[other]:.3f})"
        )
    if req.max_pressure is not None:
        check(
            "support_pressure",
            p_max,
            "<=",
            req.max_pressure,
            "Pa",
            "Supporting pressure within max_pressure",
            "Sec. 4.1",
        )
    if req.adhesion_limit is not None:
        check(
            "adhesion",
            adhesion,
            "<=",
            req.adhesion_limit,
            "1",
            "Adhesion demand within adhesion_limit",
            "NOTES 1",
        )
    check(
        "stopping_distance",
        stop,
        "<=",
        req.stopping_distance,
        "m",
        "Stopping distance at the design deceleration",
        "Sec. 4",
    )
    check(
        "actuator_spring",
        act.spring_force,
        ">=",
        f_spring_req,
        "N",
        "Actuator spring starts self-energisation",
        "Eq. 11 (moment balance)",
    )
    check(
        "actuator_stroke",
        stroke,
        "<=",
        act.stroke,
        "m",
        "Stroke per braking within the actuator stroke",
        "Sec. 4.1",
    )
    check(
        "support_chamber_volume",
        v_sup,
        "<=",
        sup.chamber_volume,
        "m^3",
        "Oil per braking within a supporting chamber",
        "Sec. 4.1",
    )
    check(
        "accumulator_retraction",
        retraction,
        ">=",
        stroke,
        "m",
        "HP accumulator retracts the actuator past the clearance",
        "Sec. 4.1",
    )

    hints = {
        **{
            f"self_energisation_{side}": (
                "actuator.bore >= "
                f"{math.sqrt(4 * ratio * areas[side] / (2 * fr.mu_min) / math.pi) * 1e3:.1f} mm, "
                f"or calliper.gear_ratio <= {2 * fr.mu_min * a_ba / areas[side]:.2f}, or friction.mu_min >= "
                f"{mu_req[side]:.3f}"
            )
            for side in sides
        },
        "support_pressure": (
            "support_cylinder.bore larger: the loaded area must reach "
            f"{f_sup / req.max_pressure * 1e4:.2f} cm^2 (now {min(areas[x] for x in sides) * 1e4:.2f}), "
            f"or requirements.max_pressure >= {p_max / 1e5:.1f} bar"
            if req.max_pressure
            else ""
        ),
        "adhesion": _adhesion_hint(spec, adhesion),
        "actuator_spring": f"actuator.spring_force >= {f_spring_req:.0f} N",
        "actuator_stroke": f"actuator.stroke >= {stroke * 1e3:.2f} mm",
        "support_chamber_volume": f"support_cylinder.chamber_volume >= {v_sup * 1e6:.1f} cm^3",
        "accumulator_retraction": (
            "accumulators.high_pressure_capacity >= "
            f"{acc.high_pressure_capacity * stroke / retraction * 1e6:.1f} cm^3"
            if retraction > 0
            else ""
        ),
    }
    checks = [c if c.passed else dataclasses.replace(c, hint=hints.get(c.name, "")) for c in checks]
    return SizingResult(spec, out, tuple(checks), choices, tuple(notices))


def _adhesion_hint(spec: Spec, adhesion: float) -> str:
    """The stopping distance the adhesion limit allows, or the limit the distance needs ([NOTES] 1):
    adhesion = (d + s g) / g, so d <= g (limit - s), and s_stop = v0 t_r + v0^2 / (2 d)."""
    req, veh = spec.requirements, spec.vehicle
    if req.adhesion_limit is None:
        return ""
    d_allowed = brake.GRAVITY * (req.adhesion_limit - req.slope)
    if d_allowed <= 0:
        return f"requirements.adhesion_limit > {req.slope:g} (the gradient alone needs that much)"
    distance = veh.max_speed * req.response_time + veh.max_speed**2 / (2 * d_allowed)
    return (
        f"requirements.stopping_distance >= {distance:.0f} m, "
        f"or requirements.adhesion_limit >= {adhesion:.3f}"
    )


def friction_model(spec: Spec) -> FrictionModel:
    """The state-dependent friction model with the spec's coefficients."""
    fr = spec.friction
    return FrictionModel(
        intercept_coefficient=fr.intercept_coefficient,
        exponent_coefficient=fr.exponent_coefficient,
        exponent_power=fr.exponent_power,
        reference_pressure=fr.reference_pressure,
        reference_speed=fr.reference_speed,
        pressure_min=fr.pressure_min,
        pressure_max=fr.pressure_max,
        mu_zero=fr.mu_zero,
        speed_clamp=fr.speed_clamp,
    )
