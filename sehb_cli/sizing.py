"""Sizing engine: from a spec to a complete, checked SEHB design ([PTMC07] Sec. 4).

``size(spec)`` resolves the cylinders the spec leaves open (ISO 3320, :func:`resolve`), then runs
the sizing chain as named steps in the paper's order, each a pure function of SI floats that cites
the equations it evaluates (the laws themselves are those of :mod:`sehb_cli.physics.brake`):

1. :func:`demand`: deceleration, distances, adhesion and energy ([NOTES] 1)
2. :func:`forces`: retardation, friction, supporting and normal forces ([PTMC07] Eq. 2, 7 to 9)
3. :func:`piston_areas` and :func:`pressures` ([PTMC07] Sec. 4.1, Eq. 1)
4. :func:`self_energisation`: the precondition and the factor ([PTMC07] Eq. 1, 5)
5. :func:`stiffness_and_strokes` ([PTMC07] Eq. 12, 13), :func:`actuator_spring` (Eq. 10, 11),
   :func:`retraction` (Sec. 4.1)
6. :func:`pad_conditions` and :func:`friction_model_minimum` ([PTMC07] Eq. 16, [NOTES] 2)
7. :func:`design_checks` with :func:`check_hints`, and the notices

:data:`QUANTITIES` names what is reported, in its order, with units, sources and labels. No I/O, no
printing: the command layer renders the result.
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
    case: str = ""
    """The case that decided the check where it is the worst of several runs (a friction case such
    as "mu 0.45", :func:`sehb_cli.stop.worst_checks`); empty for a check of one run."""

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
    side that carries the force (:func:`_support_bore`). Actuator: the smallest bore that meets the
    self-energisation precondition ([PTMC07] Eq. 1) at ``friction.mu_min`` on every such side
    (:func:`_actuator_bore`). Returns the resolved spec and the choices made, in that order.
    """
    choices: list[Choice] = []
    sup, act = spec.support_cylinder, spec.actuator
    force_support = support_force_demand(spec)
    sides = _sides(spec)

    sup_bore = sup.bore
    if sup_bore is None:
        sup_bore, choice = _support_bore(spec, force_support, sides)
        choices.append(choice)
    sup_rod = _rod("support_cylinder", sup_bore, sup.rod, choices)

    act_bore = act.bore
    if act_bore is None:
        act_bore, choice = _actuator_bore(spec, _support_areas(sup_bore, sup_rod, sup.rod_ends), sides)
        choices.append(choice)
    act_rod = _rod("actuator", act_bore, act.rod, choices)

    resolved = spec.model_copy(
        update={
            "support_cylinder": sup.model_copy(update={"bore": sup_bore, "rod": sup_rod}),
            "actuator": act.model_copy(update={"bore": act_bore, "rod": act_rod}),
        }
    )
    acc = spec.accumulators
    if acc.high_pressure_initial is None:
        released = size(resolved, tuple(choices)).value("hp_released_pressure")
        resolved = resolved.model_copy(
            update={"accumulators": acc.model_copy(update={"high_pressure_initial": released})}
        )
        choices.append(
            Choice(
                "accumulators.high_pressure_initial",
                released,
                "Pa",
                "the HP charge the last retraction through this accumulator leaves (charged, cooled, "
                "isothermal delivery of the retraction oil)",
            )
        )
    return resolved, tuple(choices)


def _support_bore(spec: Spec, force_support: float, sides: tuple[str, ...]) -> tuple[float, Choice]:
    """The smallest ISO 3320 supporting-cylinder bore that keeps F_Sup / A_Sup <= max_pressure on
    every side that carries the force ([PTMC07] Sec. 4.1), with the spec's rod or the ISO rod for
    the bore; and the choice to record.

    Raises
    ------
    SpecError : no max_pressure to choose by, or no ISO 3320 bore meets it
    """
    sup, p_max = spec.support_cylinder, spec.requirements.max_pressure
    if p_max is None:
        raise SpecError(
            "support_cylinder.bore: omitted, and requirements.max_pressure is not given; "
            "give a bore, or the pressure limit to choose one by"
        )

    def support_ok(bore: float, rod: float) -> bool:
        if rod >= bore:
            return False
        areas = _support_areas(bore, rod, sup.rod_ends)
        return all(force_support / areas[s] <= p_max for s in sides)

    bore = iso3320.smallest_bore(lambda b: support_ok(b, sup.rod or iso3320.rod_for_bore(b)))
    if bore is None:
        raise SpecError(
            f"support_cylinder.bore: no ISO 3320 bore keeps the supporting pressure under {p_max / 1e5:g} bar"
        )
    reason = f"smallest ISO 3320 bore with supporting pressure <= {p_max / 1e5:g} bar"
    return bore, Choice("support_cylinder.bore", bore, "m", reason)


def _actuator_bore(
    spec: Spec, support_areas: dict[str, float], sides: tuple[str, ...]
) -> tuple[float, Choice]:
    """The smallest ISO 3320 actuator bore that meets the self-energisation precondition
    i_L A_Sup / (2 A_BA) <= mu_min ([PTMC07] Eq. 1) on every side that carries the force, and
    larger than the spec's rod where one is given; and the choice to record.

    Raises
    ------
    SpecError : no ISO 3320 bore meets it
    """
    ratio, mu_min, rod = spec.calliper.ratio, spec.friction.mu_min, spec.actuator.rod
    bore = iso3320.smallest_bore(
        lambda b: (
            all(brake.mu_required(ratio, support_areas[s], brake.circle_area(b)) <= mu_min for s in sides)
            and (rod is None or rod < b)
        )
    )
    if bore is None:
        raise SpecError(
            f"actuator.bore: no ISO 3320 bore meets the self-energisation precondition at mu_min = {mu_min:g}"
        )
    reason = f"smallest ISO 3320 bore meeting Eq. 1 at mu_min = {mu_min:g}"
    return bore, Choice("actuator.bore", bore, "m", reason)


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


# --- the sizing chain: one table of what is reported, then the steps in the paper's order ----------

QUANTITIES: tuple[tuple[str, tuple[tuple[str, str, str, str], ...]], ...] = (
    (
        "requirements",
        (
            ("deceleration_required", "m/s^2", "NOTES 1", "Deceleration for the stopping distance"),
            ("deceleration", "m/s^2", "NOTES 1", "Design deceleration"),  # "spec" where the spec gives it
            ("braking_distance", "m", "kinematics", "Braking distance at the design deceleration"),
            ("stopping_distance", "m", "kinematics", "Stopping distance at the design deceleration"),
            ("adhesion_demand", "1", "NOTES 1", "Adhesion demand on the gradient"),
            ("kinetic_energy_per_disc", "J", "NOTES 1", "Kinetic energy per disc"),
            ("energy_per_disc", "J", "NOTES 1", "Energy per disc (with the gradient share)"),
        ),
    ),
    (
        "forces",
        (
            ("retardation_force", "N", "Eq. 7", "Retardation force per disc"),
            ("friction_force", "N", "Eq. 8", "Friction force, new wheel"),
            ("friction_force_worn", "N", "Eq. 8", "Friction force, worn wheel"),
            ("gear_ratio", "1", "Eq. 9", "Gear ratio i_L"),
            ("support_force", "N", "Eq. 2, 9", "Supporting force"),
            ("normal_force_max", "N", "Sec. 3", "Normal force at mu_min"),
            ("normal_force_min", "N", "Sec. 3", "Normal force at mu_max"),
            ("peak_power_per_disc", "W", "NOTES 1", "Peak braking power per disc"),
        ),
    ),
    (
        "hydraulics",
        (
            ("support_area_annulus", "m^2", "geometry", "Supporting cylinder, annulus"),
            ("support_area_bore", "m^2", "geometry", "Supporting cylinder, bore side"),
            ("actuator_area_bore", "m^2", "geometry", "Actuator, piston face"),
            ("actuator_area_annulus", "m^2", "geometry", "Actuator, ring side"),
            ("support_pressure_annulus", "Pa", "Sec. 4.1", "Supporting pressure, annulus"),
            ("support_pressure_bore", "Pa", "Sec. 4.1", "Supporting pressure, bore side"),
            ("support_pressure_max", "Pa", "Sec. 4.1", "Highest supporting pressure"),
            ("actuator_pressure_mu_min", "Pa", "Eq. 1", "Actuator pressure at mu_min"),
            ("actuator_pressure_mu_max", "Pa", "Eq. 1", "Actuator pressure at mu_max"),
            ("mu_required_annulus", "1", "Eq. 1", "Self-energisation needs mu >=, annulus"),
            ("mu_required_bore", "1", "Eq. 1", "Self-energisation needs mu >=, bore side"),
            ("self_energisation_factor_min", "1", "Eq. 5", "Self-energisation factor at mu_min"),
            ("self_energisation_factor_max", "1", "Eq. 5", "Self-energisation factor at mu_max"),
        ),
    ),
    (
        "mechanics",
        (
            ("pad_stiffness", "N/m", "Eq. 12", "Pad stiffness"),
            (
                "calliper_and_disc_stiffness",
                "N/m",
                "input:stiffness.calliper_and_disc",
                "Calliper and disc stiffness",
            ),
            ("total_stiffness", "N/m", "Eq. 13", "Total stiffness"),
            ("elastic_deflection", "m", "Eq. 13", "Elastic deflection at mu_min"),
            ("actuator_stroke_per_braking", "m", "Eq. 13", "Actuator stroke per braking"),
            ("actuator_oil_volume", "m^3", "NOTES 1", "Actuator oil volume per braking"),
            ("support_oil_volume", "m^3", "NOTES 1", "Oil per braking, supporting chamber"),
            ("support_stroke", "m", "NOTES 1", "Supporting-piston stroke per braking"),
            ("actuator_pressure_force", "N", "Eq. 10", "Counter-pressure force on the actuator"),
            ("actuator_spring_force_required", "N", "Eq. 11, NOTES 1", "Actuator spring force required"),
            ("actuator_spring_force_printed", "N", "Eq. 11", "Actuator spring force, as printed"),
            ("accumulator_retraction_stroke", "m", "NOTES 1", "Retraction stroke from the HP accumulator"),
            (
                "accumulator_retraction_stroke_rod_area",
                "m",
                "NOTES 1",
                "Same on the rod area (paper: > 3.5 mm)",
            ),
            ("pad_pressure_max", "Pa", "NOTES 1", "Pad pressure at mu_min"),
            ("pad_pressure_min", "Pa", "NOTES 1", "Pad pressure at mu_max"),
            ("sliding_speed", "m/s", "NOTES 1", "Sliding speed, new wheel"),
            ("sliding_speed_worn", "m/s", "NOTES 1", "Sliding speed, worn wheel"),
        ),
    ),
    (
        "chain",
        (
            ("stop_duration", "s", "NOTES 1", "Longest stop: t_r + v0 / d"),
            ("support_leak_rate", "m^3/s", "NOTES 9 (reconstructed)", "Closed valve's drain of the chamber"),
            ("support_drift_rate", "m/s", "NOTES 9 (reconstructed)", "Supporting-piston drift, loaded side"),
            ("support_leak_reserve", "m^3", "NOTES 9 (reconstructed)", "Reserve for leakage over the stop"),
            ("support_travel_annulus", "m", "Sec. 4.1, NOTES 1", "Supporting-piston travel, annulus loaded"),
            ("support_travel_bore", "m", "Sec. 4.1, NOTES 1", "Supporting-piston travel, bore side loaded"),
            ("support_chamber_volume_required", "m^3", "Sec. 4.1, NOTES 9", "Supporting chamber needed"),
            (
                "support_chamber_volume_stated",
                "m^3",
                "input:support_cylinder.chamber_volume",
                "Supporting chamber stated (paper: 38 ml)",
            ),
            ("lp_return_volume", "m^3", "Sec. 4.1, NOTES 1", "Oil the actuator returns on release"),
            ("lp_headroom_volume", "m^3", "Sec. 4.1 (isothermal)", "LP tank takes, initial to full"),
            ("lp_pressure_released", "Pa", "Sec. 4.1 (isothermal)", "LP tank pressure after the release"),
            ("lp_pressure_full", "Pa", "Sec. 4.1 (isothermal)", "LP tank pressure when full"),
            ("lp_gas_volume_required", "m^3", "Sec. 4.1 (isothermal)", "LP gas volume needed"),
            (
                "lp_capacity_stated",
                "m^3",
                "input:accumulators.low_pressure_capacity",
                "LP tank stated (paper: 141 ml)",
            ),
            ("actuator_rod_volume", "m^3", "geometry", "Actuator rod volume over its stroke"),
            (
                "hp_retraction_volume",
                "m^3",
                "Sec. 4.1, NOTES 1",
                "HP oil to retract, on the ring (by volume)",
            ),
            ("retraction_pressure", "Pa", "Sec. 2, NOTES 8", "Ring pressure to retract (by pressure)"),
            ("hp_precharge_required", "Pa", "NOTES 8", "HP precharge to retract after cooling"),
            (
                "hp_precharge_stated",
                "Pa",
                "input:accumulators.high_pressure_precharge",
                "HP precharge stated",
            ),
            ("hp_charge_pressure", "Pa", "Sec. 2", "HP charging pressure (supporting side)"),
            ("hp_gas_volume_required", "m^3", "NOTES 8 (gas laws)", "HP gas volume needed"),
            (
                "hp_gas_volume_stated",
                "m^3",
                "input:accumulators.high_pressure_gas_volume",
                "HP gas volume stated",
            ),
            (
                "hp_capacity_stated",
                "m^3",
                "input:accumulators.high_pressure_capacity",
                "HP capacity stated (paper: 8 ml)",
            ),
            ("hp_charged_pressure", "Pa", "NOTES 4 (polytropic)", "HP pressure charged, hot"),
            ("hp_cooled_pressure", "Pa", "NOTES 8 (isothermal)", "HP pressure charged, cooled"),
            (
                "hp_usable_volume",
                "m^3",
                "NOTES 8 (isothermal)",
                "HP oil above the retraction pressure, cooled",
            ),
            ("hp_released_pressure", "Pa", "NOTES 8 (isothermal)", "HP pressure the last retraction leaves"),
        ),
    ),
    # evaluated last, at the pad pressures and sliding speeds above; reported with the forces
    (
        "forces",
        (("friction_model_mu_min", "1", "Eq. 16, NOTES 2", "Lowest mu of the friction model at full speed"),),
    ),
)
"""What ``sehb size`` reports, in its order (a public contract): per group, each quantity's name,
SI unit, source and label. The steps below compute the values; :func:`size` attaches these."""


def demand(spec: Spec) -> dict[str, float]:
    """What the requirements demand of each disc: deceleration, distances, adhesion and energy.

    The design deceleration is the spec's, or the one the stopping distance needs ([NOTES] 1,
    :func:`deceleration`). Then, for uniform deceleration d from the speed v0 after the response
    time t_r (kinematics; [PTMC07] Sec. 4 states the requirement so):

        s_brake = v0^2 / (2 d),    s_stop = v0 t_r + s_brake,
        adhesion = (d + s g) / g,  E = k_r m v0^2 / (2 n_disc) + m g s s_brake / n_disc  ([NOTES] 1)

    Parameters
    ----------
    spec : the resolved spec ([vehicle], [requirements])

    Returns
    -------
    deceleration_required, deceleration [m/s^2]; braking_distance, stopping_distance [m];
    adhesion_demand [-]; kinetic_energy_per_disc, energy_per_disc [J]
    """
    req, veh = spec.requirements, spec.vehicle
    d, d_needed = deceleration(spec)
    braking_distance = veh.max_speed**2 / (2 * d)
    e_kin = brake.kinetic_energy_per_disc(veh.mass, veh.discs, veh.rotary_inertia_factor, veh.max_speed)
    e_gradient = brake.gradient_energy_per_disc(veh.mass, veh.discs, req.slope, braking_distance)
    return {
        "deceleration_required": d_needed,
        "deceleration": d,
        "braking_distance": braking_distance,
        "stopping_distance": veh.max_speed * req.response_time + braking_distance,
        "adhesion_demand": brake.adhesion_demand(d, req.slope),
        "kinetic_energy_per_disc": e_kin,
        "energy_per_disc": e_kin + e_gradient,
    }


def forces(spec: Spec, design_deceleration: float) -> dict[str, float]:
    """The forces per disc, vehicle to pads ([PTMC07] Sec. 3, Eq. 2, 7 to 9; [NOTES] 1).

        F_d = m / n_disc (k_r d + s g)            [PTMC07] Eq. 7
        F_brake = F_d d_wheel / (2 r_f)           [PTMC07] Eq. 8 (new wheel; worn wheel beside it)
        F_Sup = F_brake / i_L                     [PTMC07] Eq. 2, 9
        F_N = F_brake / (2 mu)                    [PTMC07] Sec. 3: two friction faces
        P = F_d v0                                [NOTES] 1: peak braking power

    Parameters
    ----------
    spec : the resolved spec ([vehicle], [requirements], [wheel], [disc], [calliper], [friction])
    design_deceleration : d, [m/s^2]

    Returns
    -------
    retardation_force, friction_force, friction_force_worn, support_force [N]; gear_ratio [-];
    normal_force_max (at mu_min), normal_force_min (at mu_max) [N]; peak_power_per_disc F_d v0 [W]
    """
    veh, fr = spec.vehicle, spec.friction
    f_d = brake.retardation_force(  # [PTMC07] Eq. 7
        veh.mass, veh.discs, veh.rotary_inertia_factor, design_deceleration, spec.requirements.slope
    )
    f_brake = brake.friction_force(f_d, spec.wheel.diameter_new, spec.disc.friction_radius)  # Eq. 8
    ratio = float(spec.calliper.ratio)  # [PTMC07] Eq. 9
    return {
        "retardation_force": f_d,
        "friction_force": f_brake,
        "friction_force_worn": brake.friction_force(f_d, spec.wheel.diameter_worn, spec.disc.friction_radius),
        "gear_ratio": ratio,
        "support_force": brake.support_force(f_brake, ratio),  # [PTMC07] Eq. 2, 9
        "normal_force_max": brake.normal_force(f_brake, fr.mu_min),
        "normal_force_min": brake.normal_force(f_brake, fr.mu_max),
        "peak_power_per_disc": f_d * veh.max_speed,  # [NOTES] 1
    }


def piston_areas(
    support_areas: dict[str, float], actuator_bore: float, actuator_rod: float
) -> dict[str, float]:
    """The piston areas of the two cylinders (geometry: A = pi D^2 / 4, the ring pi (D^2 - d^2) / 4).

    Parameters
    ----------
    support_areas : supporting-cylinder areas by side, "annulus" and "bore", [m^2]
        (:func:`_support_areas`; both are the annulus on a double rod)
    actuator_bore : actuator piston diameter d_1BA, [m]
    actuator_rod : actuator rod diameter d_2BA, [m]

    Returns
    -------
    support_area_annulus, support_area_bore, actuator_area_bore (A_BA), actuator_area_annulus [m^2]
    """
    return {
        "support_area_annulus": support_areas["annulus"],
        "support_area_bore": support_areas["bore"],
        "actuator_area_bore": brake.circle_area(actuator_bore),
        "actuator_area_annulus": brake.annulus_area(actuator_bore, actuator_rod),
    }


def pressures(
    support_force: float,
    normal_force_max: float,
    normal_force_min: float,
    support_areas: dict[str, float],
    actuator_area: float,
    sides: tuple[str, ...],
) -> dict[str, float]:
    """The supporting and actuator pressures at full braking ([PTMC07] Sec. 4.1, Eq. 1).

        p_Sup = F_Sup / A_Sup on each side, the highest over the sides that carry the force
        ([PTMC07] Sec. 4.1: 79.3 bar on the 40/25 annulus); p_BA = F_N / A_BA (the actuator
        presses the pads, [PTMC07] Eq. 1)

    Parameters
    ----------
    support_force : F_Sup, [N]
    normal_force_max, normal_force_min : F_N at mu_min and at mu_max, [N]
    support_areas : supporting-cylinder areas by side, [m^2]
    actuator_area : actuator piston face A_BA, [m^2]
    sides : the sides that carry the force in service (:func:`_sides`)

    Returns
    -------
    support_pressure_annulus, support_pressure_bore, support_pressure_max,
    actuator_pressure_mu_min, actuator_pressure_mu_max [Pa]
    """
    p_side = {s: support_force / a for s, a in support_areas.items()}
    return {
        "support_pressure_annulus": p_side["annulus"],
        "support_pressure_bore": p_side["bore"],
        "support_pressure_max": max(p_side[s] for s in sides),
        "actuator_pressure_mu_min": normal_force_max / actuator_area,
        "actuator_pressure_mu_max": normal_force_min / actuator_area,
    }


def self_energisation(
    spec: Spec,
    gear_ratio: float,
    support_areas: dict[str, float],
    actuator_area: float,
    sides: tuple[str, ...],
) -> dict[str, float]:
    """The self-energisation precondition and factor ([PTMC07] Eq. 1, 5; [NOTES] 3).

        mu_required = i_L A_Sup / (2 A_BA)          [PTMC07] Eq. 1, on each side
        kappa = 2 mu A_BA / (i_L A_Sup)             [PTMC07] Eq. 5 ([NOTES] 3), at mu_min and mu_max,
                                                    on the side that needs the highest mu

    Parameters
    ----------
    spec : the resolved spec ([friction])
    gear_ratio : i_L, [-]
    support_areas : supporting-cylinder areas by side, [m^2]
    actuator_area : actuator piston face A_BA, [m^2]
    sides : the sides that carry the force in service (:func:`_sides`)

    Returns
    -------
    mu_required_annulus, mu_required_bore, self_energisation_factor_min, self_energisation_factor_max [-]
    """
    fr = spec.friction
    mu_req = {s: brake.mu_required(gear_ratio, support_areas[s], actuator_area) for s in support_areas}
    governing = support_areas[max(sides, key=lambda s: mu_req[s])]
    return {
        "mu_required_annulus": mu_req["annulus"],
        "mu_required_bore": mu_req["bore"],
        "self_energisation_factor_min": brake.self_energisation_factor(
            fr.mu_min, gear_ratio, governing, actuator_area
        ),
        "self_energisation_factor_max": brake.self_energisation_factor(
            fr.mu_max, gear_ratio, governing, actuator_area
        ),
    }


def stiffness_and_strokes(
    spec: Spec, normal_force_max: float, actuator_area: float, loaded_area: float
) -> dict[str, float]:
    """The stiffness chain, the strokes and the oil per braking ([PTMC07] Eq. 12, 13; [NOTES] 1).

        c_pad = E_lin A_pad / h_pad                          [PTMC07] Eq. 12
        c_tot = (2 / c_pad + 1 / c_cal+disc)^-1              [PTMC07] Eq. 13
        x = F_N(mu_min) / c_tot, stroke = clearance + x      [PTMC07] Eq. 13
        V_BA = stroke A_BA, V_Sup = V_BA + V_HP, s_Sup = V_Sup / A_Sup   ([NOTES] 1: the HP
        accumulator's capacity passes through the supporting chamber too)

    Parameters
    ----------
    spec : the resolved spec ([pads], [stiffness], [actuator], [accumulators])
    normal_force_max : F_N at mu_min, [N]
    actuator_area : actuator piston face A_BA, [m^2]
    loaded_area : the smallest supporting-cylinder area that carries the force, [m^2]

    Returns
    -------
    pad_stiffness, calliper_and_disc_stiffness, total_stiffness [N/m]; elastic_deflection,
    actuator_stroke_per_braking, support_stroke [m]; actuator_oil_volume, support_oil_volume [m^3]
    """
    pads = spec.pads
    c_pad = brake.pad_stiffness(pads.lining_modulus, pads.area, pads.thickness)  # [PTMC07] Eq. 12
    c_cd = float(spec.stiffness.combined)
    c_tot = brake.total_stiffness(c_pad, c_cd)  # [PTMC07] Eq. 13
    deflection = normal_force_max / c_tot
    stroke = spec.actuator.clearance + deflection
    v_act = stroke * actuator_area
    v_sup = v_act + spec.accumulators.high_pressure_capacity
    return {
        "pad_stiffness": c_pad,
        "calliper_and_disc_stiffness": c_cd,
        "total_stiffness": c_tot,
        "elastic_deflection": deflection,
        "actuator_stroke_per_braking": stroke,
        "actuator_oil_volume": v_act,
        "support_oil_volume": v_sup,
        "support_stroke": v_sup / loaded_area,
    }


def actuator_spring(spec: Spec, gear_ratio: float) -> dict[str, float]:
    """The actuator spring force that starts self-energisation ([PTMC07] Eq. 10, 11; [NOTES] 1).

        F_dp = dp_BA pi d_2BA^2 / 4                                       [PTMC07] Eq. 10
        F_SpringBA >= F_dp + F_fBA + i_L (F_fSup + F_SpringSup) / (2 mu)  moment balance, [NOTES] 1
        F_SpringBA = F_dp + F_fBA + (F_fSup + F_SpringSup) / (2 mu^2)     [PTMC07] Eq. 11 as printed

    both at mu_min. The moment balance is the reconstruction the check uses; the printed form is
    reported beside it.

    Parameters
    ----------
    spec : the resolved spec ([actuator], [support_cylinder], [friction])
    gear_ratio : i_L, [-]

    Returns
    -------
    actuator_pressure_force, actuator_spring_force_required, actuator_spring_force_printed [N]
    """
    act, sup, mu = spec.actuator, spec.support_cylinder, spec.friction.mu_min
    assert act.rod is not None, "size a resolved spec (sizing.resolve)"
    f_dp = brake.pressure_force(act.counter_pressure, act.rod)  # [PTMC07] Eq. 10
    return {
        "actuator_pressure_force": f_dp,
        "actuator_spring_force_required": brake.actuator_spring_force_moment_balance(
            f_dp, act.breakaway_force, sup.breakaway_force, sup.spring_preload, gear_ratio, mu
        ),
        "actuator_spring_force_printed": brake.actuator_spring_force_printed(
            f_dp, act.breakaway_force, sup.breakaway_force, sup.spring_preload, mu
        ),
    }


def retraction(spec: Spec, actuator_ring_area: float) -> dict[str, float]:
    """How far the high-pressure accumulator retracts the actuator ([PTMC07] Sec. 4.1, [NOTES] 1).

        s = V_HP / A_ring, and on the rod area s = V_HP / (pi d_2BA^2 / 4)

    The paper's "more than 3.5 mm" holds on the rod area only (4.07 mm for the prototype; 2.61 mm
    on the 80/50 ring, [NOTES] 1).

    Parameters
    ----------
    spec : the resolved spec ([accumulators], [actuator])
    actuator_ring_area : the actuator's ring side, [m^2]

    Returns
    -------
    accumulator_retraction_stroke, accumulator_retraction_stroke_rod_area [m]
    """
    capacity, rod = spec.accumulators.high_pressure_capacity, spec.actuator.rod
    assert rod is not None, "size a resolved spec (sizing.resolve)"
    return {
        "accumulator_retraction_stroke": capacity / actuator_ring_area,
        "accumulator_retraction_stroke_rod_area": capacity / brake.circle_area(rod),
    }


def _lp_tank(spec: Spec, returned: float) -> dict[str, float]:
    """The LP tank of :func:`hydraulic_chain`: from its initial pressure it takes the oil the piston
    face returns (isothermal), and the pressure it is left at (full where it cannot take it all)."""
    acc, atm = spec.accumulators, spec.fluid.atmospheric_pressure
    p0, gas = acc.low_pressure_precharge + atm, acc.low_pressure_gas_volume
    full = brake.cooled_pressure(p0, gas, gas - acc.low_pressure_capacity)
    initial = max(acc.low_pressure_initial + atm, p0)
    headroom = brake.tank_headroom(p0, gas, initial, full)
    released = (
        brake.cooled_pressure(p0, gas, min(gas, p0 * gas / initial) - returned)
        if returned < headroom
        else full
    )
    return {
        "lp_return_volume": returned,
        "lp_headroom_volume": headroom,
        "lp_pressure_released": released - atm,
        "lp_pressure_full": full - atm,
        # no headroom (the tank starts full): no gas volume takes the return (NaN: not applicable)
        "lp_gas_volume_required": (
            returned / per_gas if (per_gas := brake.tank_headroom(p0, 1.0, initial, full)) > 0 else math.nan
        ),
        "lp_capacity_stated": acc.low_pressure_capacity,
    }


def valve_leakage(spec: Spec) -> float | None:
    """The closed-position leakage per metering edge, [m^3/(s Pa)]: ``valve.leakage`` where the spec
    model has the field, else None (a valve modelled leak-free); 0 for four seat valves ([valve]
    kind '2/2 switching'), which pass nothing when closed."""
    if getattr(spec.valve, "kind", None) == "2/2 switching":
        return 0.0
    leakage = getattr(spec.valve, "leakage", None)
    return None if leakage is None else float(leakage)


def hydraulic_chain(spec: Spec, v: dict[str, float], loaded_area: float) -> dict[str, float]:
    """The hydraulic chain sized from the stiffness chain: the supporting chamber, the HP accumulator
    and the LP expansion tank ([PTMC07] Sec. 2, 4.1; [NOTES] 1, 8, 9). Pressures gauge, the gas laws
    on absolute pressures (:mod:`sehb_cli.physics.brake`: the model's polytropic law, [NOTES] 4,
    while charging; isothermal once cooled).

    Supporting chamber, with s the actuator's stroke per braking (:func:`stiffness_and_strokes`):

        t_stop = t_r + v0 / d                                  the longest stop, [NOTES] 1
        Q_leak = G ((p_BA - p_LP) + (p_Sup - p_LP))            closed valve, reconstructed ([NOTES] 9)
        V_chamber = s A_BA + V_HP + Q_leak t_stop,  travel = (s A_BA + V_HP) / A_Sup on each side

    HP accumulator, by volume and by pressure:

        V_ret = s A_ring                                       the ring side retracts it ([PTMC07] Sec. 2)
        p_ret = (F_SpringBA + F_fBA + p_LP A_BA) / A_ring       against spring, seal and LP ([NOTES] 8)
        charged quickly to p_c = p_Sup (polytropic), on block at V0 - V_cap, then cooled (isothermal):
        V_use = min(V0, p0 V0 / p_ret) - V_charged             must hold V_ret
        p0 >= p_ret delivers all it holds; then V0 = V_ret / (1 - (p0 / p_c)^(1/n))

    LP tank: V_LP = s A_BA (the piston face returns its oil on release), taken from its initial pressure
    p_i up to full at p_full = p0 V0 / (V0 - V_cap) (isothermal; the paper's "around 5 bar", Sec. 4.1):
    V_head = p0 V0 (1 / p_i - 1 / p_full) must hold V_LP, and the retraction works against the LP
    pressure it leaves, p0 V0 / (p0 V0 / p_i - V_LP). The actuator's rod volume over its stroke
    is beside it (geometry): the oil a closed circuit takes up when the actuator moves across its whole
    stroke.

    Parameters
    ----------
    spec : the resolved spec ([actuator], [accumulators], [support_cylinder], [valve], [fluid])
    v : the quantities of the chain so far by name, SI
    loaded_area : the smallest supporting-cylinder area that carries the force, [m^2]

    Returns
    -------
    the quantities of the group "chain" of :data:`QUANTITIES`
    """
    act, acc, req = spec.actuator, spec.accumulators, spec.requirements
    assert act.rod is not None, "size a resolved spec (sizing.resolve)"
    atm, n = spec.fluid.atmospheric_pressure, acc.polytropic_exponent
    stroke = v["actuator_stroke_per_braking"]
    a_bore, a_ring = v["actuator_area_bore"], v["actuator_area_annulus"]
    t_stop = req.response_time + spec.vehicle.max_speed / v["deceleration"]
    leak = brake.closed_valve_drain(
        valve_leakage(spec) or 0.0,
        v["actuator_pressure_mu_min"],
        v["support_pressure_max"],
        acc.low_pressure_initial,
    )
    per_braking = v["support_oil_volume"]
    lp = _lp_tank(spec, stroke * a_bore)
    p_ret = brake.retraction_pressure(
        act.spring_force, act.breakaway_force, lp["lp_pressure_released"], a_bore, a_ring
    )
    v_ret = stroke * a_ring
    # the stated HP accumulator: charged from the supporting side, cooled, delivering
    p0, gas, cap = acc.high_pressure_precharge + atm, acc.high_pressure_gas_volume, acc.high_pressure_capacity
    p_c = v["support_pressure_max"] + atm
    charged = brake.charged_gas_volume(p0, gas, cap, p_c, n)
    usable = brake.usable_volume(p0, gas, charged, p_ret + atm)
    released = brake.cooled_pressure(p0, gas, min(gas, charged + min(v_ret, usable)))
    try:
        gas_needed = brake.accumulator_gas_volume(v_ret, p_ret + atm, p_ret + atm, p_c, n)
    except ValueError:
        gas_needed = math.inf  # the supporting pressure never charges it above the retraction pressure
    return {
        "stop_duration": t_stop,
        "support_leak_rate": leak,
        "support_drift_rate": leak / loaded_area,
        "support_leak_reserve": leak * t_stop,
        "support_travel_annulus": per_braking / v["support_area_annulus"],
        "support_travel_bore": per_braking / v["support_area_bore"],
        "support_chamber_volume_required": per_braking + leak * t_stop,
        "support_chamber_volume_stated": spec.support_cylinder.chamber_volume,
        **lp,
        "actuator_rod_volume": brake.circle_area(act.rod) * act.stroke,
        "hp_retraction_volume": v_ret,
        "retraction_pressure": p_ret,
        "hp_precharge_required": p_ret,
        "hp_precharge_stated": acc.high_pressure_precharge,
        "hp_charge_pressure": p_c - atm,
        "hp_gas_volume_required": gas_needed,
        "hp_gas_volume_stated": gas,
        "hp_capacity_stated": cap,
        "hp_charged_pressure": p0 * (gas / charged) ** n - atm,
        "hp_cooled_pressure": brake.cooled_pressure(p0, gas, charged) - atm,
        "hp_usable_volume": usable,
        "hp_released_pressure": released - atm,
    }


def pad_conditions(spec: Spec, normal_force_max: float, normal_force_min: float) -> dict[str, float]:
    """The pad pressures and sliding speeds the friction model is evaluated at ([NOTES] 1).

        p_pad = F_N / A_pad,   v_slide = v0 2 r_f / d_wheel   (new wheel and worn wheel)

    Parameters
    ----------
    spec : the resolved spec ([pads], [vehicle], [wheel], [disc])
    normal_force_max, normal_force_min : F_N at mu_min and at mu_max, [N]

    Returns
    -------
    pad_pressure_max, pad_pressure_min [Pa]; sliding_speed, sliding_speed_worn [m/s]
    """
    v0, wheel, r_f = spec.vehicle.max_speed, spec.wheel, spec.disc.friction_radius
    return {
        "pad_pressure_max": normal_force_max / spec.pads.area,
        "pad_pressure_min": normal_force_min / spec.pads.area,
        "sliding_speed": brake.sliding_speed(v0, wheel.diameter_new, r_f),
        "sliding_speed_worn": brake.sliding_speed(v0, wheel.diameter_worn, r_f),
    }


def friction_model_minimum(
    spec: Spec, pad_pressures: tuple[float, float], sliding_speeds: tuple[float, float]
) -> float:
    """The lowest friction coefficient of the state-dependent model over the design's pad pressures
    and full-speed sliding speeds, [-] ([PTMC07] Eq. 14 to 16, reconstructed in [NOTES] 2).

    Evaluated at the four corners (p_pad at mu_max and at mu_min, v_slide new and worn wheel).

    Parameters
    ----------
    spec : the resolved spec ([friction])
    pad_pressures : (lowest, highest) pad pressure, [Pa]
    sliding_speeds : sliding speed with the new wheel and with the worn wheel, [m/s]

    Raises
    ------
    ValidityError : the model gives no finite, positive coefficient at a corner
    """
    model = friction_model(spec)
    try:
        corners = [model.mu(p, v) for p in pad_pressures for v in sliding_speeds]
    except (OverflowError, ValueError, ZeroDivisionError):
        corners = [math.nan]
    if not all(math.isfinite(c) and c > 0 for c in corners):
        raise ValidityError(
            "[friction]: the state-dependent model gives no finite friction coefficient at the design's pad "
            "pressures and sliding speeds; check intercept_coefficient, exponent_coefficient, exponent_power"
        )
    return min(corners)


def friction_notices(
    spec: Spec, mu_model: float, pad_pressure_min: float, pad_pressure_max: float
) -> list[str]:
    """Where the friction model and the spec's mu_min disagree, or the pads leave the model's range
    ([PTMC07] Sec. 4.2: the fit is valid for 2 to 5 bar; [NOTES] 2).

    Parameters
    ----------
    spec : the resolved spec ([friction])
    mu_model : the model's lowest coefficient at full speed (:func:`friction_model_minimum`), [-]
    pad_pressure_min, pad_pressure_max : the design's pad pressures, [Pa]

    Returns
    -------
    the notices, in the order ``sehb size`` prints them
    """
    fr = spec.friction
    model = friction_model(spec)
    notices = []
    if mu_model < fr.mu_min:
        notices.append(
            f"the friction model gives mu = {mu_model:.3f} at full speed, below friction.mu_min = "
            f"{fr.mu_min:g}: the checks at mu_min may be optimistic"
        )
    if not (model.in_validity(pad_pressure_min) and model.in_validity(pad_pressure_max)):
        notices.append(
            f"pad pressures {pad_pressure_min / 1e5:.2f} to {pad_pressure_max / 1e5:.2f} bar leave the "
            f"friction model's fitted range {fr.pressure_min / 1e5:g} to {fr.pressure_max / 1e5:g} bar "
            f"(below it the cubic extrapolation, above it mu held at its {fr.pressure_max / 1e5:g} bar value)"
        )
    return notices


_SIDE_LABELS = {"annulus": "annulus", "bore": "bore side"}


def travel_notices(spec: Spec, mu_required: dict[str, float]) -> list[str]:
    """The side a single-rod supporting cylinder never loads when the vehicle brakes forward only
    ([NOTES] 1: the precondition, [PTMC07] Eq. 1, depends on the direction of travel).

    Parameters
    ----------
    spec : the resolved spec ([support_cylinder], [vehicle])
    mu_required : the mu Eq. 1 needs by side, "annulus" and "bore", [-]
    """
    sup = spec.support_cylinder
    if not (sup.rod_ends == "single" and spec.vehicle.travel == "forward"):
        return []
    other = "bore" if sup.forward_side == "annulus" else "annulus"
    return [
        f"travel = 'forward': the {_SIDE_LABELS[other]} of the supporting cylinder is not checked "
        f"(it would need mu >= {mu_required[other]:.3f})"
    ]


def design_checks(spec: Spec, v: dict[str, float], sides: tuple[str, ...]) -> list[Check]:
    """The design checks, in the order ``sehb size`` reports them ([PTMC07] Sec. 4, 4.1, Eq. 1, 11):
    :func:`requirement_checks`, then :func:`component_checks`.

    Parameters
    ----------
    spec : the resolved spec
    v : the quantities of the chain by name, SI
    sides : the sides that carry the force in service (:func:`_sides`)
    """
    return [*requirement_checks(spec, v, sides), *component_checks(spec, v)]


def requirement_checks(spec: Spec, v: dict[str, float], sides: tuple[str, ...]) -> list[Check]:
    """The checks of what the brake must do ([PTMC07] Eq. 1, Sec. 4, 4.1; [NOTES] 1).

    Self-energisation, mu_required <= mu_min ([PTMC07] Eq. 1), on each side that carries the force;
    the supporting pressure ([PTMC07] Sec. 4.1) and the adhesion demand ([NOTES] 1) where the spec
    sets a limit; the stopping distance at the design deceleration ([PTMC07] Sec. 4).

    Parameters
    ----------
    spec : the resolved spec ([requirements], [friction])
    v : the quantities of the chain by name, SI
    sides : the sides that carry the force in service (:func:`_sides`)
    """
    req, fr = spec.requirements, spec.friction
    checks = [
        Check.of(
            f"self_energisation_{s}",
            v[f"mu_required_{s}"],
            "<=",
            fr.mu_min,
            "1",
            f"Self-energisation at mu_min, {_SIDE_LABELS[s]} carrying the force",
            "Eq. 1",
        )
        for s in sides
    ]
    if req.max_pressure is not None:
        checks.append(
            Check.of(
                "support_pressure",
                v["support_pressure_max"],
                "<=",
                req.max_pressure,
                "Pa",
                "Supporting pressure within max_pressure",
                "Sec. 4.1",
            )
        )
    if req.adhesion_limit is not None:
        checks.append(
            Check.of(
                "adhesion",
                v["adhesion_demand"],
                "<=",
                req.adhesion_limit,
                "1",
                "Adhesion demand within adhesion_limit",
                "NOTES 1",
            )
        )
    checks.append(
        Check.of(
            "stopping_distance",
            v["stopping_distance"],
            "<=",
            req.stopping_distance,
            "m",
            "Stopping distance at the design deceleration",
            "Sec. 4",
        )
    )
    return checks


def component_checks(spec: Spec, v: dict[str, float]) -> list[Check]:
    """The checks of the components against the chain ([PTMC07] Eq. 11, Sec. 4.1).

    The actuator spring against the moment balance of [PTMC07] Eq. 11 ([NOTES] 1); the stroke per
    braking against the actuator's stroke, the oil per braking against a supporting chamber, and the
    high-pressure accumulator's retraction against the stroke ([PTMC07] Sec. 4.1).

    Parameters
    ----------
    spec : the resolved spec ([actuator], [support_cylinder])
    v : the quantities of the chain by name, SI
    """
    stroke = v["actuator_stroke_per_braking"]
    return [
        Check.of(
            "actuator_spring",
            spec.actuator.spring_force,
            ">=",
            v["actuator_spring_force_required"],
            "N",
            "Actuator spring starts self-energisation",
            "Eq. 11 (moment balance)",
        ),
        Check.of(
            "actuator_stroke",
            stroke,
            "<=",
            spec.actuator.stroke,
            "m",
            "Stroke per braking within the actuator stroke",
            "Sec. 4.1",
        ),
        Check.of(
            "support_chamber_volume",
            v["support_chamber_volume_required"],
            "<=",
            spec.support_cylinder.chamber_volume,
            "m^3",
            "Oil per braking and leakage over the stop within a supporting chamber",
            "Sec. 4.1, NOTES 9",
        ),
        Check.of(
            "accumulator_retraction",
            v["accumulator_retraction_stroke"],
            ">=",
            stroke,
            "m",
            "HP accumulator retracts the actuator past the clearance",
            "Sec. 4.1",
        ),
        Check.of(
            "accumulator_retraction_pressure",
            v["hp_usable_volume"],
            ">=",
            v["hp_retraction_volume"],
            "m^3",
            "HP accumulator, cooled, holds the retraction oil above the retraction pressure",
            "Sec. 2, NOTES 8",
        ),
        Check.of(
            "lp_tank_capacity",
            v["lp_headroom_volume"],
            ">=",
            v["lp_return_volume"],
            "m^3",
            "LP tank takes the oil the actuator returns on release, from its initial pressure",
            "Sec. 4.1",
        ),
    ]


def check_hints(spec: Spec, v: dict[str, float], sides: tuple[str, ...]) -> dict[str, str]:
    """What to change where a check fails, by check name: the field, the direction and how much.

    Self-energisation: the actuator bore, the gear ratio or mu_min that meets [PTMC07] Eq. 1,
    A_BA >= i_L A_Sup / (2 mu_min); the supporting pressure: the area F_Sup / p_max
    ([PTMC07] Sec. 4.1); the adhesion: :func:`_adhesion_hint`; the spring, the stroke and the chamber:
    the value the chain needs; the retraction: the capacity that scales the stroke (V_HP / A_ring).

    Parameters
    ----------
    spec : the resolved spec
    v : the quantities of the chain by name, SI
    sides : the sides that carry the force in service (:func:`_sides`)
    """
    req, mu_min, capacity = spec.requirements, spec.friction.mu_min, spec.accumulators.high_pressure_capacity
    ratio, a_ba = v["gear_ratio"], v["actuator_area_bore"]
    area = {s: v[f"support_area_{s}"] for s in ("annulus", "bore")}
    stroke, retracted = v["actuator_stroke_per_braking"], v["accumulator_retraction_stroke"]
    return {
        **{
            f"self_energisation_{side}": (
                "actuator.bore >= "
                f"{math.sqrt(4 * ratio * area[side] / (2 * mu_min) / math.pi) * 1e3:.1f} mm, "
                f"or calliper.gear_ratio <= {2 * mu_min * a_ba / area[side]:.2f}, or friction.mu_min >= "
                f"{v[f'mu_required_{side}']:.3f}"
            )
            for side in sides
        },
        "support_pressure": (
            "support_cylinder.bore larger: the loaded area must reach "
            f"{v['support_force'] / req.max_pressure * 1e4:.2f} cm^2 "
            f"(now {min(area[x] for x in sides) * 1e4:.2f}), "
            f"or requirements.max_pressure >= {v['support_pressure_max'] / 1e5:.1f} bar"
            if req.max_pressure
            else ""
        ),
        "adhesion": _adhesion_hint(spec, v["adhesion_demand"]),
        "actuator_spring": f"actuator.spring_force >= {v['actuator_spring_force_required']:.0f} N",
        "actuator_stroke": f"actuator.stroke >= {stroke * 1e3:.2f} mm",
        "support_chamber_volume": (
            f"support_cylinder.chamber_volume >= {v['support_chamber_volume_required'] * 1e6:.1f} ml"
        ),
        "accumulator_retraction_pressure": (
            f"accumulators.high_pressure_precharge >= {v['hp_precharge_required'] / 1e5:.1f} bar with "
            f"high_pressure_gas_volume >= {v['hp_gas_volume_required'] * 1e6:.1f} ml and "
            f"high_pressure_capacity >= {v['hp_retraction_volume'] * 1e6:.1f} ml"
            if math.isfinite(v["hp_gas_volume_required"])
            else f"the supporting pressure {v['hp_charge_pressure'] / 1e5:.1f} bar never charges the HP "
            f"accumulator above the retraction pressure {v['retraction_pressure'] / 1e5:.1f} bar"
        ),
        "lp_tank_capacity": (
            f"accumulators.low_pressure_gas_volume >= {v['lp_gas_volume_required'] * 1e6:.1f} ml (full at "
            f"{v['lp_pressure_full'] / 1e5:.1f} bar), or a lower low_pressure_initial"
        ),
        "accumulator_retraction": (
            f"accumulators.high_pressure_capacity >= {capacity * stroke / retracted * 1e6:.1f} ml"
            if retracted > 0
            else ""
        ),
    }


def _stiffness_path(spec: Spec) -> str:
    """The field the calliper-and-disc stiffness is read from (one value, or the calliper's of two)."""
    return (
        "stiffness.calliper_and_disc"
        if spec.stiffness.calliper_and_disc is not None
        else "stiffness.calliper"
    )


def origin(spec: Spec, path: str, provenance: dict[str, str] | None) -> str:
    """Where the value of a spec field came from: "spec" where the spec states it, else "printed
    (Sec. ...)", "choice (reason)" or "fitted (interval, data)" (:func:`sehb_cli.io.provenance`);
    "spec" when no provenance is known (a spec made in code)."""
    if path == "stiffness.calliper_and_disc":
        path = _stiffness_path(spec)
    return (provenance or {}).get(path, "spec")


CHECK_FIELDS = {
    "self_energisation_annulus": ("friction.mu_min", "calliper.gear_ratio"),
    "self_energisation_bore": ("friction.mu_min", "calliper.gear_ratio"),
    "actuator_spring": ("actuator.spring_force", "actuator.counter_pressure"),
    "actuator_stroke": ("actuator.stroke", "stiffness.calliper_and_disc", "actuator.clearance"),
    "support_chamber_volume": (
        "support_cylinder.chamber_volume",
        "stiffness.calliper_and_disc",
        "actuator.clearance",
        "accumulators.high_pressure_capacity",
    ),
    "accumulator_retraction": (
        "accumulators.high_pressure_capacity",
        "stiffness.calliper_and_disc",
        "actuator.clearance",
    ),
    "accumulator_retraction_pressure": (
        "accumulators.high_pressure_precharge",
        "accumulators.high_pressure_gas_volume",
        "accumulators.high_pressure_capacity",
        "stiffness.calliper_and_disc",
        "actuator.spring_force",
        "accumulators.low_pressure_gas_volume",
    ),
    "lp_tank_capacity": ("accumulators.low_pressure_capacity", "stiffness.calliper_and_disc"),
}
"""The spec fields that decide each component check (for the report of those inherited)."""


def inherited_hint(spec: Spec, name: str, provenance: dict[str, str] | None) -> str:
    """Where inherited values decide a failing check: the fields to state, with their origin."""
    if provenance is None:
        return ""

    def short(text: str) -> str:  # "choice (a long reason)" as "choice"; "printed (Sec. 4.1)" whole
        return text if len(text) <= 32 else text.split(" (", 1)[0]

    inherited = [
        f"{path} ({short(origin(spec, path, provenance))})"
        for path in CHECK_FIELDS.get(name, ())
        if origin(spec, path, provenance) != "spec"
    ]
    return ("decided by values the spec does not state: " + ", ".join(inherited)) if inherited else ""


def _quantities(
    spec: Spec, values: dict[str, float], provenance: dict[str, str] | None = None
) -> dict[str, Quantity]:
    """The chain's values as :class:`Quantity` objects, in the order and with the units, sources
    and labels of :data:`QUANTITIES`; a value the spec gives says where it came from (:func:`origin`)."""
    out = {}
    for group, rows in QUANTITIES:
        for name, unit, source, label in rows:
            if name == "deceleration" and spec.requirements.deceleration is not None:
                source = origin(spec, "requirements.deceleration", provenance)
            if source.startswith("input:"):
                source = origin(spec, source.removeprefix("input:"), provenance)
            out[name] = Quantity(name, float(values[name]), unit, source, label, group)
    assert out.keys() == values.keys(), "a step's value is missing from QUANTITIES, or the reverse"
    return out


def size(
    spec: Spec, resolved: tuple[Choice, ...] | None = None, provenance: dict[str, str] | None = None
) -> SizingResult:
    """Size the brake: every quantity of the chain and every design check ([PTMC07] Sec. 4).

    Resolves the open cylinders (:func:`resolve`; not again when ``resolved`` gives the choices
    of a spec already resolved, a :class:`~sehb_cli.resolved.Design`), then runs the steps in the
    paper's order:
    :func:`demand`, :func:`forces` (Eq. 7 to 9), :func:`piston_areas`, :func:`pressures` (Sec. 4.1),
    :func:`self_energisation` (Eq. 1, 5), :func:`stiffness_and_strokes` (Eq. 12, 13),
    :func:`actuator_spring` (Eq. 10, 11), :func:`retraction`, :func:`pad_conditions` and
    :func:`friction_model_minimum` (Eq. 16), and checks the result (:func:`design_checks`, with
    :func:`check_hints` on those that fail).

    Raises
    ------
    SpecError : no ISO 3320 cylinder fits what the spec leaves open
    ValidityError : the friction model has no finite value at the design's pads
    """
    spec, choices = resolve(spec) if resolved is None else (spec, resolved)
    sup, act = spec.support_cylinder, spec.actuator
    assert sup.bore is not None and sup.rod is not None and act.bore is not None and act.rod is not None
    sides = _sides(spec)
    support_areas = _support_areas(sup.bore, sup.rod, sup.rod_ends)
    loaded_area = min(support_areas[s] for s in sides)

    v = demand(spec)
    v |= forces(spec, v["deceleration"])
    v |= piston_areas(support_areas, act.bore, act.rod)
    a_ba, f_n_max, f_n_min = v["actuator_area_bore"], v["normal_force_max"], v["normal_force_min"]
    v |= pressures(v["support_force"], f_n_max, f_n_min, support_areas, a_ba, sides)
    v |= self_energisation(spec, v["gear_ratio"], support_areas, a_ba, sides)
    v |= stiffness_and_strokes(spec, f_n_max, a_ba, loaded_area)
    v |= actuator_spring(spec, v["gear_ratio"])
    v |= retraction(spec, v["actuator_area_annulus"])
    v |= hydraulic_chain(spec, v, loaded_area)
    v |= pad_conditions(spec, f_n_max, f_n_min)
    pad_pressures = (v["pad_pressure_min"], v["pad_pressure_max"])
    v["friction_model_mu_min"] = friction_model_minimum(
        spec, pad_pressures, (v["sliding_speed"], v["sliding_speed_worn"])
    )

    notices = [
        *friction_notices(spec, v["friction_model_mu_min"], *pad_pressures),
        *travel_notices(spec, {s: v[f"mu_required_{s}"] for s in ("annulus", "bore")}),
    ]
    notices += chain_notices(spec, v, choices, provenance)
    hints = check_hints(spec, v, sides)
    checks = [
        c
        if c.passed
        else dataclasses.replace(
            c,
            hint="; ".join(h for h in (hints.get(c.name, ""), inherited_hint(spec, c.name, provenance)) if h),
        )
        for c in design_checks(spec, v, sides)
    ]
    return SizingResult(spec, _quantities(spec, v, provenance), tuple(checks), choices, tuple(notices))


def chain_notices(
    spec: Spec, v: dict[str, float], choices: tuple[Choice, ...], provenance: dict[str, str] | None
) -> list[str]:
    """What the report says about the hydraulic chain's inputs: a valve with no leakage field, and
    where the released state's HP charge comes from (stated, or left by the last retraction)."""
    out = []
    if valve_leakage(spec) is None:
        out.append(
            "valve.leakage: this spec has no closed-position leakage; the supporting chamber's reserve "
            "for leakage over the stop is taken as 0"
        )
    if not any(c.field == "accumulators.high_pressure_initial" for c in choices):
        out.append(initial_state_notice(spec, v, choices, provenance))
    return out


def initial_state_notice(
    spec: Spec, v: dict[str, float], choices: tuple[Choice, ...], provenance: dict[str, str] | None
) -> str:
    """Where the released state's HP charge, which simulate and stop start from, comes from: the
    charge the last retraction through this accumulator leaves (the spec omits it), or the spec's
    (stated, with its origin, beside the charge a retraction would leave and whether one can)."""
    initial = spec.accumulators.high_pressure_initial
    left = v["hp_released_pressure"]
    if initial is None or any(c.field == "accumulators.high_pressure_initial" for c in choices):
        return (
            f"released state: HP line at {left / 1e5:.2f} bar, the charge the last retraction through this "
            "accumulator leaves (accumulators.high_pressure_initial not stated)"
        )
    short = v["hp_usable_volume"] < v["hp_retraction_volume"]
    where = origin(spec, "accumulators.high_pressure_initial", provenance)
    return (
        f"released state: HP line at {initial / 1e5:.2f} bar as the spec states it "
        f"(accumulators.high_pressure_initial, {where}); "
        f"the last retraction through this accumulator leaves {left / 1e5:.2f} bar"
        + (
            f", and no retraction through it reaches the {v['retraction_pressure'] / 1e5:.2f} bar it needs"
            if short
            else ""
        )
    )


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
