"""The design specification: strict pydantic models of the TOML spec (a public contract).

Every value is a number in SI units or a string with units ("13.6 t", "120 km/h"); both are
read into SI floats here (gauge pressures in Pa). Section and field names are a public contract:
extend them, never rename them.

Only ``[vehicle]``, ``[requirements]``, ``[wheel]`` and ``[disc]`` are required. A missing
optional section, and a missing field of a given section, take the value of the paper's
prototype as printed (the packaged ``ifas-prototype-printed.toml``: printed values and documented
choices, never the values fitted to Fig. 10; see :func:`merge_with_defaults` and
:func:`sehb_cli.io.load_spec`), except:

* the bores and rods of ``[support_cylinder]`` and ``[actuator]``: omitted from a section that is
  given, they are chosen by the sizing engine from the ISO 3320 series;
* the alternative forms of ``[calliper]`` (gear_ratio or levers) and ``[stiffness]`` (one value or
  two): a section given states its own form;
* the vehicle, route and wheel data that describe a particular vehicle (never inherited).
"""

# No ``from __future__ import annotations`` here: pydantic then takes the field annotations as
# objects, instead of evaluating some 150 strings at import (start-up of every command).
import math
import typing
from typing import Annotated, Any, Literal, Self

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, model_validator

from sehb_cli.limits import DWELL_MAX, GAIN_MAX, GAIN_MIN, MAX_SPEED, STEP_MAX, STEP_MIN, STOP_SPEED_MIN
from sehb_cli.physics import brake
from sehb_cli.physics import thermal as _thermal
from sehb_cli.physics.thermal import heat_partition
from sehb_cli.units import parse_quantity


def _quantity(si: str) -> Any:
    def parse(value: Any) -> Any:
        return parse_quantity(value, si)

    parse.si_unit = si  # type: ignore[attr-defined]
    return BeforeValidator(parse)


Mass = Annotated[float, _quantity("kg")]
Length = Annotated[float, _quantity("m")]
Time = Annotated[float, _quantity("s")]
Speed = Annotated[float, _quantity("m/s")]
Acceleration = Annotated[float, _quantity("m/s**2")]
Force = Annotated[float, _quantity("N")]
Pressure = Annotated[float, _quantity("Pa")]
Stiffness = Annotated[float, _quantity("N/m")]
Area = Annotated[float, _quantity("m**2")]
Volume = Annotated[float, _quantity("m**3")]
FlowRate = Annotated[float, _quantity("m**3/s")]
LeakageConductance = Annotated[float, _quantity("m**3/(s*Pa)")]
Frequency = Annotated[float, _quantity("Hz")]
Density = Annotated[float, _quantity("kg/m**3")]
Viscosity = Annotated[float, _quantity("m**2/s")]
GainPerForce = Annotated[float, _quantity("1/N")]
Ratio = Annotated[float, _quantity("1")]
Damping = Annotated[float, _quantity("N*s/m")]
Temperature = Annotated[float, _quantity("K")]
PerKelvin = Annotated[float, _quantity("1/K")]
SpecificHeat = Annotated[float, _quantity("J/(kg*K)")]
Conductivity = Annotated[float, _quantity("W/(m*K)")]
HeatTransfer = Annotated[float, _quantity("W/(m**2*K)")]

# Plausibility: every field has a range a real rail vehicle and brake can take (from a light
# tram to a heavy freight unit, up to high-speed service); the ranges are listed in
# docs/spec-reference.md. They keep a spec away from values where the models and integrators
# lose their meaning (a 1 g vehicle, a million discs, a 1e308 m/s speed).


class Section(BaseModel):
    """A spec section: strict (unknown keys are errors), frozen, validated on assignment.

    ``defer_build``: a section's own validator is built only when a section is validated on its
    own. A spec is validated by :class:`Spec`, whose validator holds every section's schema;
    built at import as well, each section's would be built twice, for nothing, at every start.
    """

    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True, defer_build=True)


class Vehicle(Section):
    """``[vehicle]``: the vehicle the brakes stop."""

    mass: Mass = Field(ge=1e3, le=1e6, description="Vehicle mass (maximum load) m [kg]")
    max_speed: Speed = Field(
        ge=1, le=MAX_SPEED, description="Maximum speed v0, at which braking starts [m/s]"
    )
    discs: int = Field(
        ge=1, le=64, strict=True, description="Number of disc brakes sharing the mass n_disc [-]"
    )
    rotary_inertia_factor: Ratio = Field(
        ge=1, le=2, description="Rotary inertia of wheels and drives as a factor k_r on the mass [-]"
    )
    travel: Literal["both", "forward"] = Field(
        description="Directions of travel the brake must work in: 'both' or 'forward'"
    )


class FaultRequirements(Section):
    """``[requirements.faults]``: what the brake must still do under any single fault (``sehb faults``)."""

    min_force_fraction: Ratio = Field(
        default=0.5,
        ge=0,
        le=1,
        description="Least braking force any single fault may leave, as a fraction of the nominal "
        "stop's [-]. TSI LOC&PAS asks that no single failure remove the emergency brake's "
        "deceleration and sets no fraction for one brake unit; 0.5 is this tool's choice (docs/faults.md)",
    )
    max_stopping_distance: Length | None = Field(
        default=None,
        ge=1,
        le=1e5,
        description="Longest single-fault stopping distance from max speed [m]; default "
        "stopping_distance / min_force_fraction (a stop at that fraction of the force)",
    )


class Requirements(Section):
    """``[requirements]``: what the brake must achieve."""

    stopping_distance: Length = Field(
        ge=1, le=2e4, description="Maximum stopping distance from max_speed s [m]"
    )
    response_time: Time = Field(ge=0, le=10, description="Equivalent response time t_r of the brake [s]")
    slope: Ratio = Field(
        ge=-0.1, le=0.1, description="Down-gradient s as a fraction, positive descending (0.04 = 4 %) [-]"
    )
    deceleration: Acceleration | None = Field(
        default=None,
        ge=0.05,
        le=5,
        description="Design deceleration d [m/s^2]; used as is when given, else the exact value from "
        "the stopping distance",
    )
    adhesion_limit: Ratio | None = Field(
        default=None, ge=0.01, le=1, description="Wheel-rail adhesion available [-]"
    )
    max_pressure: Pressure | None = Field(
        default=None, ge=1e5, le=1e8, description="Highest admissible supporting pressure [Pa]"
    )
    settling_time: Time | None = Field(
        default=None,
        ge=1e-3,
        le=10,
        description="Longest time from a force step to enter and stay within the settling band [s]",
    )
    settling_band: Ratio = Field(
        default=0.02, gt=0, lt=1, description="Band around the reference, as a fraction of the step [-]"
    )
    braking_force_band: Ratio = Field(
        default=0.05,
        gt=0,
        lt=1,
        description="Band of the actual braking force F_brake / i_L around the step at the end, as a "
        "fraction of the step [-]: the measured supporting force leaves out the centring springs and "
        "the seal that stick with it, so the braking force may differ by their share",
    )
    hold_force_band: Ratio = Field(
        default=0.05,
        gt=0,
        lt=1,
        description="Band of the measured supporting force around its reference over a stop's hold, "
        "from the build-up (90 % of the force and 0.5 s) to standstill, as a fraction of the reference "
        "(sehb stop, sehb check) [-]",
    )
    min_stroke_reserve: Ratio = Field(
        default=0.1,
        ge=0,
        lt=1,
        description="Least share of the supporting piston's stroke towards its loaded end stop left "
        "at the end of a stop (sehb stop, sehb check) [-]: the drift of a hunting loop or a leaking "
        "valve uses it up",
    )
    max_overshoot: Ratio | None = Field(
        default=None, ge=0, le=10, description="Largest overshoot as a fraction of the step [-]"
    )
    max_steady_state_error: Ratio | None = Field(
        default=None, ge=0, le=1, description="Largest steady-state error as a fraction of the step [-]"
    )
    min_self_energisation_margin: Ratio = Field(
        default=1.0,
        gt=0,
        le=10,
        description="Least mu_min / mu_required on every loaded side (sehb check) [-]",
    )
    min_gain_margin: Ratio = Field(
        default=1.0,
        gt=0,
        le=10,
        description="Least margin of the gain to the stable interval over the envelope, "
        "min(K/K_min, K_max/K) (sehb check) [-]",
    )
    steps: list[Annotated[Force, Field(ge=STEP_MIN, le=STEP_MAX)]] | None = Field(
        default=None,
        min_length=1,  # [] is refused, as the schema refuses it: leave steps out for the default
        description="Supporting-force steps that sehb check simulates [N]; default (steps left out): "
        "the design supporting force",
    )
    max_disc_temperature: Temperature | None = Field(
        default=None,
        gt=0,
        le=3000,
        description="Highest admissible temperature of the disc's friction surface over a stop or the "
        "[duty] (sehb stop, sehb duty, sehb check) [K]",
    )
    valve_life_stops: float | None = Field(
        default=None,
        ge=1,
        le=1e9,
        description="Stops the valves must last ('2/2 switching': the switchings per valve of a stop "
        "from max_speed times this must stay within [valve] rated_switchings; sehb stop, sehb check) "
        "[-]; omitted: not checked",
    )
    faults: FaultRequirements | None = Field(
        default=None, description="The single-failure requirements of sehb check (its faults group)"
    )
    known_failures: dict[str, str] = Field(
        default_factory=dict,
        description="Requirements of sehb check this design is known to fail, each with its reason "
        '(name = "reason"); reported, not failing the gate, and failing it once they pass',
    )

    @model_validator(mode="after")
    def _reasons_given(self) -> Self:
        for name, reason in self.known_failures.items():
            if not reason.strip():
                raise ValueError(f"known_failures.{name}: give the reason the design fails it")
        return self


class Wheel(Section):
    """``[wheel]``: wheel diameters; new is the force case, worn the sliding-speed case."""

    diameter_new: Length = Field(ge=0.2, le=1.6, description="Diameter of a new wheel [m]")
    diameter_worn: Length = Field(ge=0.2, le=1.6, description="Diameter of a fully worn wheel [m]")

    @model_validator(mode="after")
    def _worn_not_larger(self) -> Self:
        if self.diameter_worn > self.diameter_new:
            raise ValueError(
                f"diameter_worn {self.diameter_worn:g} m is larger than diameter_new "
                f"{self.diameter_new:g} m; a worn wheel is smaller"
            )
        return self


class Disc(Section):
    """``[disc]``: the brake disc."""

    friction_radius: Length = Field(ge=0.05, le=0.8, description="Mean friction radius of the pads r_f [m]")


class Friction(Section):
    """``[friction]``: friction coefficient range and the state-dependent model, [PTMC07] Sec. 4.2."""

    mu_min: Ratio = Field(ge=0.02, le=1, description="Lowest friction coefficient in service [-]")
    mu_max: Ratio = Field(ge=0.02, le=1, description="Highest friction coefficient in service [-]")
    model: Literal["constant", "state-dependent"] = Field(
        description="Friction model for the dynamic commands: 'constant' (mu_min) or 'state-dependent'"
    )
    intercept_coefficient: float = Field(
        ge=-5,
        le=5,
        allow_inf_nan=False,
        description="c_a in log10 a = c_a p/p0, Eq. 16 (reconstructed), within -5 to 5 [-]",
    )
    exponent_coefficient: float = Field(
        ge=-5, le=5, allow_inf_nan=False, description="c_b in b = c_b (p/p0)^e_b, Eq. 16, within -5 to 5 [-]"
    )
    exponent_power: float = Field(
        ge=-5, le=5, allow_inf_nan=False, description="e_b in b = c_b (p/p0)^e_b, Eq. 16, within -5 to 5 [-]"
    )
    reference_pressure: Pressure = Field(ge=1e3, le=1e8, description="Reference pad pressure p0 [Pa]")
    reference_speed: Speed = Field(ge=0.01, le=100, description="Reference sliding speed v0 [m/s]")
    pressure_min: Pressure = Field(ge=1e3, le=1e8, description="Lower end of the fit's validity range [Pa]")
    pressure_max: Pressure = Field(ge=1e3, le=1e8, description="Upper end of the fit's validity range [Pa]")
    mu_zero: Ratio = Field(
        ge=0.02,
        le=1,
        description="Friction coefficient the cubic extrapolation reaches at zero pad pressure [-]",
    )
    speed_clamp: Speed = Field(ge=1e-3, le=10, description="Lowest sliding speed used in the power law [m/s]")
    fade_rate: PerKelvin = Field(
        default=0.0,
        ge=0,
        le=0.1,
        description="Fade: mu falls by this fraction per kelvin of friction-surface temperature above "
        "fade_onset, mu(T) = mu max(1 - rate (T - onset), fade_floor); 0 (default) turns fade off [1/K]",
    )
    fade_onset: Temperature = Field(
        default=573.15, gt=0, le=3000, description="Friction-surface temperature above which mu fades [K]"
    )
    fade_floor: Ratio = Field(
        default=0.5, gt=0, le=1, description="Least fraction of the cold mu that fade leaves [-]"
    )

    @model_validator(mode="after")
    def _ordered(self) -> Self:
        if self.mu_min > self.mu_max:
            raise ValueError(f"mu_min {self.mu_min:g} is larger than mu_max {self.mu_max:g}")
        if self.pressure_min >= self.pressure_max:
            raise ValueError("pressure_min must be below pressure_max")
        return self


class Calliper(Section):
    """``[calliper]``: the lever; either gear_ratio or support_lever and friction_lever."""

    gear_ratio: Ratio | None = Field(
        default=None, ge=0.1, le=20, description="i_L = F_brake / F_Sup, [PTMC07] Eq. 9 [-]"
    )
    support_lever: Length | None = Field(
        default=None, ge=1e-3, le=2, description="Lever arm r_sup of the supporting cylinder [m]"
    )
    friction_lever: Length | None = Field(
        default=None, ge=1e-3, le=2, description="Lever arm r_fric of the friction force [m]"
    )

    @model_validator(mode="after")
    def _one_form(self) -> Self:
        levers = (self.support_lever is not None, self.friction_lever is not None)
        if self.gear_ratio is not None and any(levers):
            raise ValueError("give either gear_ratio or support_lever and friction_lever, not both")
        if self.gear_ratio is None and not all(levers):
            raise ValueError("give gear_ratio, or both support_lever and friction_lever")
        return self

    @property
    def ratio(self) -> float:
        """The gear ratio i_L, [-] ([PTMC07] Eq. 9: r_sup / r_fric when given as levers)."""
        if self.gear_ratio is not None:
            return self.gear_ratio
        assert self.support_lever is not None and self.friction_lever is not None
        return brake.gear_ratio_from_levers(self.support_lever, self.friction_lever)


class _Cylinder(Section):
    bore: Length | None = Field(
        default=None,
        ge=5e-3,
        le=0.5,
        description="Piston (bore) diameter [m]; chosen from ISO 3320 when omitted",
    )
    rod: Length | None = Field(
        default=None,
        ge=2e-3,
        le=0.4,
        description="Piston-rod diameter [m]; chosen from ISO 3320 when omitted",
    )

    @model_validator(mode="after")
    def _rod_in_bore(self) -> Self:
        if self.bore is not None and self.rod is not None and self.rod >= self.bore:
            raise ValueError(f"rod {self.rod * 1e3:g} mm must be smaller than bore {self.bore * 1e3:g} mm")
        return self


class SupportCylinder(_Cylinder):
    """``[support_cylinder]``: the cylinder that supports the calliper against the bogie."""

    rod_ends: Literal["single", "double"] = Field(
        description="'single' (differential cylinder) or 'double' (rod through both chambers)"
    )
    forward_side: Literal["annulus", "bore"] = Field(
        description="Chamber the friction force pressurises in forward travel (single rod)"
    )
    breakaway_force: Force = Field(ge=0, le=1e5, description="Breakaway (static friction) force F_fSup [N]")
    spring_preload: Force = Field(
        ge=0, le=1e5, description="Preload of the retraction springs F_SpringSup [N]"
    )
    spring_rate: Stiffness = Field(
        ge=0, le=1e8, description="Cumulative rate of the retraction springs [N/m]"
    )
    chamber_volume: Volume = Field(
        ge=1e-7, le=1e-2, description="Oil volume of each chamber in middle position [m^3]"
    )
    mass: Mass = Field(
        ge=0.01, le=1e3, description="Moving mass of calliper and piston, referred to the cylinder axis [kg]"
    )
    coulomb_force: Force = Field(ge=0, le=1e5, description="Sliding (Coulomb) friction force [N]")
    viscous_friction: Damping = Field(ge=0, le=1e7, description="Viscous friction coefficient [N s/m]")


class Actuator(_Cylinder):
    """``[actuator]``: the brake actuator (differential cylinder pressing the pads)."""

    stroke: Length = Field(ge=1e-3, le=0.5, description="Piston stroke [m]")
    breakaway_force: Force = Field(ge=0, le=1e5, description="Breakaway (static friction) force F_fBA [N]")
    spring_force: Force = Field(ge=0, le=1e6, description="Spring force in middle position F_SpringBA [N]")
    spring_rate: Stiffness = Field(ge=0, le=1e8, description="Spring rate [N/m]")
    clearance: Length = Field(ge=0, le=0.05, description="Clearance between pads and disc when released [m]")
    counter_pressure: Pressure = Field(
        ge=0,
        le=1e7,
        description="Pressure difference dp_BA acting on the rod area against the spring, "
        "[PTMC07] Eq. 10 [Pa]",
    )
    mass: Mass = Field(ge=0.01, le=1e3, description="Moving mass of piston and pad carrier [kg]")
    coulomb_force: Force = Field(ge=0, le=1e5, description="Sliding (Coulomb) friction force [N]")
    viscous_friction: Damping = Field(ge=0, le=1e7, description="Viscous friction coefficient [N s/m]")
    piston_position: Length = Field(
        ge=1e-4,
        le=0.5,
        description="Working position of the piston from the bore-side end; sets the chamber volumes [m]",
    )
    dead_volume: Volume = Field(
        ge=0, le=1e-2, description="Dead volume of each chamber with its line to the valve [m^3]"
    )

    @model_validator(mode="after")
    def _stroke_covers_clearance(self) -> Self:
        if self.clearance >= self.stroke:
            raise ValueError(
                f"clearance {self.clearance * 1e3:g} mm must be smaller than stroke {self.stroke * 1e3:g} mm"
            )
        if self.piston_position + self.clearance >= self.stroke:
            raise ValueError(
                f"piston_position {self.piston_position * 1e3:g} mm plus the clearance must stay inside the "
                f"stroke {self.stroke * 1e3:g} mm"
            )
        return self


class Pads(Section):
    """``[pads]``: one brake pad (the calliper has two)."""

    area: Area = Field(ge=1e-4, le=0.1, description="Friction surface of one pad A_pad [m^2]")
    thickness: Length = Field(ge=1e-3, le=0.1, description="Lining thickness h_pad [m]")
    lining_modulus: Pressure = Field(
        ge=1e6, le=1e11, description="Compression modulus of the lining E_lin [Pa]"
    )


class StiffnessSection(Section):
    """``[stiffness]``: calliper and disc, as one value or as two in series."""

    calliper_and_disc: Stiffness | None = Field(
        default=None, ge=1e5, le=1e11, description="Calliper and disc together c_cd [N/m]"
    )
    calliper: Stiffness | None = Field(default=None, ge=1e5, le=1e11, description="Calliper c_cal [N/m]")
    disc: Stiffness | None = Field(default=None, ge=1e5, le=1e11, description="Disc c_disc [N/m]")
    damping: Damping = Field(ge=0, le=1e8, description="Damping of the pad contact [N s/m]")

    @model_validator(mode="after")
    def _one_form(self) -> Self:
        parts = (self.calliper is not None, self.disc is not None)
        if self.calliper_and_disc is not None and any(parts):
            raise ValueError("give either calliper_and_disc or calliper and disc, not both")
        if self.calliper_and_disc is None and not all(parts):
            raise ValueError("give calliper_and_disc, or both calliper and disc")
        return self

    @property
    def combined(self) -> float:
        """Stiffness of calliper and disc in series, [N/m]."""
        if self.calliper_and_disc is not None:
            return self.calliper_and_disc
        assert self.calliper is not None and self.disc is not None
        return brake.series_stiffness(self.calliper, self.disc)


class Valve(Section):
    """``[valve]``: the control valve: the 4/3 proportional valve of [PTMC07] Sec. 4.1 (zero
    overlap unless ``overlap``), or four 2/2 fast-switching seat valves (``kind``, the paper's
    Sec. 1 and 4.1: "four 2/2-way fast-switching valves will be used for brake control")."""

    kind: Literal["4/3 proportional", "2/2 switching"] = Field(
        default="4/3 proportional",
        description="The valve: '4/3 proportional' (one spool valve, the paper's simulation), or "
        "'2/2 switching' (four seat valves, HP to bore, bore to LP, HP to ring, ring to LP, each open "
        "or closed; the seat_* fields, the [controller] switching_law)",
    )

    nominal_flow: FlowRate = Field(
        ge=1e-7, le=1e-2, description="Rated flow at the rated pressure drop [m^3/s]"
    )
    nominal_pressure_drop: Pressure = Field(ge=1e4, le=1e8, description="Pressure drop of the rating [Pa]")
    rating: Literal["per_edge", "per_valve"] = Field(
        description="Whether the rated drop is over one metering edge or over the valve (two edges)"
    )
    natural_frequency: Frequency = Field(ge=1, le=1e3, description="Natural frequency of the spool [Hz]")
    damping: Ratio = Field(ge=0.05, le=10, description="Damping ratio of the spool [-]")
    transition_pressure: Pressure = Field(
        ge=1, le=1e7, description="Pressure difference below which the orifice law turns laminar [Pa]"
    )
    overlap: Ratio = Field(
        default=0.0,
        ge=-0.2,
        le=0.2,
        description="Overlap of the metering edges as a fraction of the full opening [-]: 0 zero "
        "overlap (the paper's valve), > 0 an overlapped valve (dead band +-overlap), < 0 an "
        "underlapped valve (every edge open by |overlap| at the centre: centre leakage)",
    )
    leakage: LeakageConductance = Field(
        ge=0,
        le=1e-10,
        description="Laminar leakage conductance of each metering edge through the spool's radial "
        "clearance, Q = G_L dp, at every opening [m^3/(s*Pa)]; a data sheet's zero-point leakage Q_0 "
        "at supply pressure p_P (A and B blocked) gives G_L = Q_0 / p_P; 0: a leak-free valve",
    )
    seat_nominal_flow: FlowRate = Field(
        default=6.76 / 60000,
        ge=1e-7,
        le=1e-2,
        description="'2/2 switching': flow of one fully open seat valve at seat_pressure_drop [m^3/s]",
    )
    seat_pressure_drop: Pressure = Field(
        default=35e5, ge=1e4, le=1e8, description="'2/2 switching': pressure drop of that rating [Pa]"
    )
    seat_delay: Time = Field(
        default=1e-3,
        ge=0,
        le=0.1,
        description="'2/2 switching': switching delay from the command to the start of the poppet's "
        "stroke [s]",
    )
    seat_opening_time: Time = Field(
        default=2e-3,
        ge=1e-5,
        le=0.1,
        description="'2/2 switching': stroke time from closed to fully open [s]",
    )
    seat_closing_time: Time = Field(
        default=2e-3,
        ge=1e-5,
        le=0.1,
        description="'2/2 switching': stroke time from fully open to closed [s]",
    )
    max_switching_frequency: Frequency = Field(
        default=100.0,
        ge=0.1,
        le=1e3,
        description="'2/2 switching': most open-close cycles of one valve per second; two commands to "
        "one valve are at least 1 / (2 f_max) apart [Hz]",
    )
    rated_switchings: float = Field(
        default=1e7,
        ge=1,
        le=1e12,
        description="'2/2 switching': switchings one seat valve is rated for (an opening and a "
        "closing count one each) [-]",
    )


class CheckValves(Section):
    """``[check_valves]``: the four check valves rectifying the supporting cylinder, [PTMC07] Sec. 2."""

    cracking_pressure: Pressure = Field(
        ge=0, le=1e7, description="Pressure difference at which a valve opens [Pa]"
    )
    opening_pressure: Pressure = Field(ge=1, le=1e7, description="Rise above cracking to fully open [Pa]")
    nominal_flow: FlowRate = Field(
        ge=1e-7, le=0.1, description="Flow of a fully open valve at the nominal drop [m^3/s]"
    )
    nominal_pressure_drop: Pressure = Field(ge=1e3, le=1e8, description="Pressure drop of the rating [Pa]")


class Accumulators(Section):
    """``[accumulators]``: high-pressure piston accumulator and low-pressure expansion tank."""

    high_pressure_capacity: Volume = Field(
        ge=1e-7, le=0.1, description="Storage capacity (piston stroke volume) [m^3]"
    )
    high_pressure_gas_volume: Volume = Field(ge=1e-7, le=0.1, description="Gas volume when empty [m^3]")
    high_pressure_precharge: Pressure = Field(ge=0, le=1e8, description="Gas precharge pressure (gauge) [Pa]")
    low_pressure_capacity: Volume = Field(
        ge=1e-7, le=0.1, description="Storage capacity of the expansion tank [m^3]"
    )
    low_pressure_gas_volume: Volume = Field(ge=1e-7, le=0.1, description="Gas volume when empty [m^3]")
    low_pressure_precharge: Pressure = Field(ge=0, le=1e8, description="Gas precharge pressure (gauge) [Pa]")
    polytropic_exponent: Ratio = Field(ge=1, le=1.67, description="Polytropic exponent of the gas [-]")
    high_pressure_initial: Pressure | None = Field(
        default=None,
        ge=0,
        le=1e8,
        description="High-pressure line at the start of a braking (gauge) [Pa]; omitted: the charge the "
        "last retraction through this accumulator leaves (sehb size reports it)",
    )
    low_pressure_initial: Pressure = Field(
        ge=0, le=1e8, description="Low-pressure line at the start of a braking (gauge) [Pa]"
    )
    high_pressure_line_volume: Volume = Field(
        ge=1e-7, le=0.1, description="Oil volume of the high-pressure lines [m^3]"
    )
    low_pressure_line_volume: Volume = Field(
        ge=1e-7, le=0.1, description="Oil volume of the low-pressure lines [m^3]"
    )

    @model_validator(mode="after")
    def _gas_exceeds_capacity(self) -> Self:
        for side in ("high_pressure", "low_pressure"):
            if getattr(self, f"{side}_gas_volume") <= getattr(self, f"{side}_capacity"):
                raise ValueError(
                    f"{side}_gas_volume must exceed {side}_capacity (the gas would be compressed to nothing)"
                )
        return self


class Fluid(Section):
    """``[fluid]``: the hydraulic fluid (HLP 46 in the paper)."""

    density: Density = Field(ge=500, le=2000, description="Density [kg/m^3]")
    kinematic_viscosity: Viscosity = Field(ge=1e-7, le=1e-2, description="Kinematic viscosity [m^2/s]")
    bulk_modulus: Pressure = Field(ge=1e7, le=1e10, description="Bulk modulus of the air-free oil [Pa]")
    air_content: Ratio = Field(
        ge=0, lt=0.2, description="Undissolved air by volume at atmospheric pressure [-]"
    )
    atmospheric_pressure: Pressure = Field(ge=5e4, le=2e5, description="Absolute ambient pressure [Pa]")


class Controller(Section):
    """``[controller]``: the force controller, [PTMC07] Sec. 5."""

    type: Literal["P", "scheduled"] = Field(
        description="Controller type: 'P' (proportional, as in the paper), or 'scheduled' (a P gain "
        "scheduled on the friction coefficient estimated from the measured pressures, K mu_ref / mu_hat)"
    )
    gain: GainPerForce = Field(
        ge=GAIN_MIN,
        le=GAIN_MAX,
        description="Valve opening (fraction of y_max) per N of supporting force error K_R [1/N]; "
        "for 'scheduled' the gain at mu_ref",
    )
    mu_ref: Ratio | None = Field(
        default=None, gt=0, le=1, description="'scheduled': friction coefficient at which the gain is K_R [-]"
    )
    estimate_min: Ratio = Field(
        default=0.2, gt=0, le=1, description="'scheduled': lower limit of the friction estimate [-]"
    )
    estimate_max: Ratio = Field(
        default=0.8, gt=0, le=1, description="'scheduled': upper limit of the friction estimate [-]"
    )
    estimate_filter: Time = Field(
        default=0.02,
        gt=0,
        le=1,
        description="'scheduled': time constant of the estimate's first-order filter [s]",
    )
    switching_law: Literal["three-level", "pwm"] = Field(
        default="three-level",
        description="[valve] kind '2/2 switching': 'three-level' (hold, build, release on the force "
        "error with deadband and hysteresis) or 'pwm' (pulses at pwm_frequency, duty |u| from the P "
        "controller's output u = K e)",
    )
    deadband: Ratio = Field(
        default=0.03,
        gt=0,
        lt=1,
        description="'three-level': half-width of the hold band of the force error, as a fraction of "
        "the reference [-]: the valves build (release) when the error leaves it",
    )
    hysteresis: Ratio = Field(
        default=0.02,
        ge=0,
        lt=1,
        description="'three-level': how far inside the deadband the error must return before the "
        "valves close again, as a fraction of the reference [-] (at most deadband)",
    )
    fast_error: Ratio = Field(
        default=0.5,
        gt=0,
        le=10,
        description="'three-level': force error below minus this beyond which release opens HP to the "
        "ring too (pulling the actuator back), not bore to LP alone, as a fraction of the reference "
        "[-] (above deadband); an overshoot of the build-up below it releases through the bore alone",
    )
    pwm_frequency: Frequency = Field(
        default=50.0,
        ge=0.1,
        le=1e3,
        description="'pwm': carrier frequency, one pulse per period, duty from the error at the "
        "period's start [Hz] (at most [valve] max_switching_frequency)",
    )
    pwm_deadband: Ratio = Field(
        default=0.02,
        ge=0.0,
        le=0.5,
        description="'pwm': no pulse in a period whose error at its start is within this fraction of "
        "the reference [-] (0: a pulse whenever the duty asks for one, which never rests: the "
        "shortest pulse the valves make moves the force by more than the steady band, docs/valves.md)",
    )

    @model_validator(mode="after")
    def _schedule(self) -> Self:
        if self.type == "scheduled":
            if self.mu_ref is None:
                raise ValueError("type 'scheduled' needs mu_ref, the friction coefficient of the gain")
            if not self.estimate_min < self.estimate_max:
                raise ValueError(
                    f"estimate_min {self.estimate_min:g} must be below estimate_max {self.estimate_max:g}"
                )
        if self.hysteresis > self.deadband:
            raise ValueError(
                f"hysteresis {self.hysteresis:g} must not exceed deadband {self.deadband:g} (the valves "
                "would close only on the far side of the reference)"
            )
        return self


SLAB_DEPTH_RANGE = (2e-3, 0.1)
"""Plausible depth of the disc's conduction slab m / (rho A_ring), [m] (the prototype's: 33 mm)."""


class Thermal(Section):
    """``[thermal]``: the disc (conduction through its thickness, or two lumped nodes), its
    material, its cooling, and the pad material that sets the heat partition (see
    :mod:`sehb_cli.physics.thermal`).

    ``material`` names a disc material with tabulated rho, c(T), k(T); ``generic`` (the default)
    is the spec's own density, specific_heat and conductivity, constant. With a named material, a
    density, specific_heat or conductivity the section states overrides the table's (as a
    constant); a section that names a material does not inherit these three from the prototype."""

    model: Literal["conduction", "two-node"] = Field(
        default="conduction",
        description="Disc model: 'conduction' (1-D finite volumes through the thickness) or "
        "'two-node' (a surface layer of surface_depth and the bulk, the former model)",
    )
    material: Literal["generic", "grey-cast-iron", "forged-steel", "carbon-steel"] = Field(
        default="generic",
        description="Disc material: 'grey-cast-iron' (EN 1561 EN-GJL-250), 'forged-steel' (1 Cr-V steel), "
        "'carbon-steel' (plain carbon steel), with c(T), k(T); 'generic': density, specific_heat and "
        "conductivity as given",
    )
    cells: int = Field(
        default=20,
        ge=4,
        le=200,
        strict=True,
        description="Cells of the conduction grid from the friction surface to the mid-plane, graded "
        "towards the surface [-]",
    )
    disc_mass: Mass = Field(gt=0, le=1e4, description="Mass of one disc m [kg]")
    specific_heat: SpecificHeat | None = Field(
        default=None,
        gt=0,
        le=1e5,
        description="Specific heat of the disc material c [J/(kg K)]; with a named material, "
        "overrides its c(T)",
    )
    conductivity: Conductivity | None = Field(
        default=None,
        gt=0,
        le=1e4,
        description="Thermal conductivity of the disc material k [W/(m K)]; with a named material, "
        "overrides its k(T)",
    )
    density: Density | None = Field(
        default=None,
        gt=0,
        le=1e5,
        description="Density of the disc material rho [kg/m^3]; with a named material, overrides its",
    )
    ring_outer_diameter: Length = Field(
        gt=0, le=5, description="Outer diameter of the rubbed friction ring [m]"
    )
    ring_inner_diameter: Length = Field(
        gt=0, le=5, description="Inner diameter of the rubbed friction ring [m]"
    )
    surface_depth: Length = Field(
        gt=0,
        le=0.1,
        description="Depth of the surface node delta on each face of the friction ring, model 'two-node' [m]",
    )
    convection_area: Area = Field(
        gt=0, le=100, description="Area the air cools, faces and vents A_conv [m^2]"
    )
    convection_still: HeatTransfer = Field(
        ge=0, le=1e4, description="Convective heat transfer coefficient at standstill h_still [W/(m^2 K)]"
    )
    convection_reference: HeatTransfer = Field(
        ge=0, le=1e4, description="Forced-convection part of h at the reference speed h_ref [W/(m^2 K)]"
    )
    convection_reference_speed: Speed = Field(gt=0, le=200, description="Vehicle speed of h_ref, v_ref [m/s]")
    convection_exponent: Ratio = Field(
        ge=0, le=2, description="Exponent n of h = h_still + h_ref (v / v_ref)^n [-]"
    )
    emissivity: Ratio = Field(ge=0, le=1, description="Emissivity of the disc surface eps [-]")
    radiation_area: Area = Field(ge=0, le=100, description="Radiating area A_rad [m^2]")
    ambient_temperature: Temperature = Field(  # 200 K: -73 degC, below EN 50125-1's coldest class
        ge=200, le=400, description="Temperature of the air and surroundings [K]"
    )  # (-40 degC), and so refuses a bare 20 meant in degC (20 K; a bare number is kelvin)
    initial_temperature: Temperature = Field(
        ge=200, le=1500, description="Disc temperature at the first brake command (sehb stop, sehb duty) [K]"
    )
    heat_partition: Ratio | None = Field(
        default=None,
        gt=0,
        le=1,
        description="Share of the friction heat that enters the disc gamma [-]; omitted: Charron's "
        "formula from the disc and pad effusivities",
    )
    pad_density: Density = Field(gt=0, le=1e5, description="Density of the pad lining [kg/m^3]")
    pad_specific_heat: SpecificHeat = Field(
        gt=0, le=1e5, description="Specific heat of the pad lining [J/(kg K)]"
    )
    pad_conductivity: Conductivity = Field(
        gt=0, le=1e4, description="Thermal conductivity of the pad lining [W/(m K)]"
    )

    @model_validator(mode="after")
    def _geometry(self) -> Self:
        if self.material == "generic":
            missing = [n for n in ("density", "specific_heat", "conductivity") if getattr(self, n) is None]
            if missing:
                raise ValueError(
                    f"material 'generic' needs {', '.join(missing)}; give them, or name a material such "
                    "as material = 'grey-cast-iron'"
                )
        if self.ring_inner_diameter >= self.ring_outer_diameter:
            raise ValueError(
                f"ring_inner_diameter {self.ring_inner_diameter * 1e3:g} mm must be smaller than "
                f"ring_outer_diameter {self.ring_outer_diameter * 1e3:g} mm"
            )
        depth = _thermal.slab_depth(self.disc_mass, self.rho, self.ring_area)
        low, high = SLAB_DEPTH_RANGE
        if not low <= depth <= high:
            raise ValueError(
                f"disc_mass {self.disc_mass:g} kg on the friction ring of {self.ring_area:.3g} m^2 "
                f"(both faces) "
                f"is a slab {depth * 1e3:.3g} mm deep from each face to the mid-plane; expected "
                f"{low * 1e3:g} to {high * 1e3:g} mm: give the disc's mass and ring"
            )
        surface = self.rho * self.ring_area * self.surface_depth
        if surface >= 0.9 * self.disc_mass:
            raise ValueError(
                f"surface_depth {self.surface_depth * 1e3:g} mm gives a surface node of {surface:.1f} kg, "
                f"not below 90 % of disc_mass {self.disc_mass:g} kg; expected a thin layer such as '5 mm'"
            )
        return self

    @property
    def ring_area(self) -> float:
        """Rubbed area of both faces of the friction ring, A_ring = 2 pi (D_o^2 - D_i^2) / 4, [m^2]."""
        return 0.5 * math.pi * (self.ring_outer_diameter**2 - self.ring_inner_diameter**2)

    @property
    def material_code(self) -> int:
        """The material's code, its index in :data:`sehb_cli.physics.thermal.MATERIALS`."""
        return _thermal.MATERIALS.index(self.material)

    @property
    def rho(self) -> float:
        """Density of the disc, [kg/m^3]: as given, else the material's."""
        if self.density is not None:
            return self.density
        return _thermal.MATERIAL_DENSITY[self.material_code]

    def properties_at(self, temperature: float) -> tuple[float, float, float]:
        """(rho [kg/m^3], c [J/(kg K)], k [W/(m K)]) of the disc at a temperature [K]."""
        nan = math.nan
        c = _thermal.specific_heat(
            self.material_code, temperature, self.specific_heat if self.specific_heat is not None else nan
        )
        k = _thermal.conductivity(
            self.material_code, temperature, self.conductivity if self.conductivity is not None else nan
        )
        return self.rho, c, k

    @property
    def partition(self) -> float:
        """gamma, [-]: as given, or Charron's formula (:func:`sehb_cli.physics.thermal.heat_partition`)
        with the disc's properties at the initial temperature."""
        if self.heat_partition is not None:
            return self.heat_partition
        rho, c, k = self.properties_at(self.initial_temperature)
        return heat_partition(rho, c, k, self.pad_density, self.pad_specific_heat, self.pad_conductivity)


class Duty(Section):
    """``[duty]``: the thermal duty the brake must survive (sehb duty; sehb check runs it when the
    spec states this section). Repeated stops, then a drag braking on a gradient."""

    stops: int = Field(
        default=10,
        ge=0,
        le=200,
        strict=True,
        description="Number of repeated stops (0: the drag braking alone) [-]",
    )
    stop_speed: Speed | None = Field(
        default=None,
        gt=STOP_SPEED_MIN,
        le=MAX_SPEED,
        description="Speed at each brake command [m/s]; default vehicle.max_speed",
    )
    dwell: Time = Field(
        default=120.0,
        ge=0,
        le=DWELL_MAX,
        description="Time at standstill between one stop and the next brake command (the vehicle is "
        "taken back to speed at once) [s]",
    )
    drag_slope: Ratio | None = Field(
        default=None,
        gt=0,
        le=0.1,
        description="Down-gradient of the drag braking [-]; default requirements.slope (0: no drag case)",
    )
    drag_speed: Speed = Field(
        default=80 / 3.6, gt=0, description="Speed the brake holds on the gradient [m/s]"
    )
    drag_distance: Length = Field(
        default=10e3, ge=0, description="Distance of the drag braking (0: none) [m]"
    )
    drag_after_stops: bool = Field(
        default=False,
        strict=True,  # true or false: "yes" and 1 are refused, as the schema refuses them
        description="Start the drag braking from the disc temperature the stops leave (true) or from the "
        "initial temperature (false) [-]",
    )


class FaultEntry(Section):
    """One ``[[faults]]`` entry: a single fault of ``sehb faults`` (and the form of ``--fault``)."""

    kind: str = Field(description="Fault kind, e.g. stuck_at, loss, bias, leakage (docs/faults.md)")
    component: str = Field(description="Component, e.g. valve, force_sensor, check_valve_a_hp")
    start: str | float | None = Field(
        default=None,
        description="Start: 'command', 'hold', or a time from the command [s]; default: sehb faults "
        "runs it at the command and in the hold and keeps the worse (sehb stop: the kind's start)",
    )
    speed: Speed | None = Field(default=None, ge=0, le=200, description="Start at this vehicle speed [m/s]")
    duration: str | float | None = Field(default=None, description="Duration [s]; default to the end")
    magnitude: str | float | None = Field(
        default=None, description="Magnitude with its unit (the kind's, docs/faults.md); default the kind's"
    )


class Spec(BaseModel):
    """A complete, resolved SEHB specification (after :func:`merge_with_defaults`)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    vehicle: Vehicle
    requirements: Requirements
    wheel: Wheel
    disc: Disc
    friction: Friction
    calliper: Calliper
    support_cylinder: SupportCylinder
    actuator: Actuator
    pads: Pads
    stiffness: StiffnessSection
    valve: Valve
    check_valves: CheckValves
    accumulators: Accumulators
    fluid: Fluid
    controller: Controller
    thermal: Thermal
    duty: Duty | None = Field(
        default=None, description="The thermal duty; stated only (never taken from the prototype)"
    )
    faults: list[FaultEntry] | None = Field(
        default=None,
        description="The single faults of sehb faults, each replacing the catalogue's entry "
        "of its kind:component; stated only",
    )
    design: dict[str, Any] | None = Field(
        default=None, description="Derived design written by 'sehb size -o'; ignored on input"
    )
    calibration: dict[str, Any] | None = Field(
        default=None,
        description="Provenance of fitted values written by 'sehb fit -o' (data, date, intervals); "
        "not used by the model, never taken from the prototype",
    )

    @model_validator(mode="after")
    def _geometry(self) -> Self:
        if 2.0 * self.disc.friction_radius >= self.wheel.diameter_worn:
            raise ValueError(
                f"disc.friction_radius {self.disc.friction_radius * 1e3:g} mm does not fit "
                f"inside the worn wheel (diameter {self.wheel.diameter_worn * 1e3:g} mm)"
            )
        ring = self.thermal
        if not ring.ring_inner_diameter < 2.0 * self.disc.friction_radius < ring.ring_outer_diameter:
            raise ValueError(
                f"disc.friction_radius {self.disc.friction_radius * 1e3:g} mm lies outside the friction ring "
                f"of [thermal] ({ring.ring_inner_diameter * 1e3:g} to {ring.ring_outer_diameter * 1e3:g} mm "
                "diameter); give the ring of this disc"
            )
        c, v = self.controller, self.valve
        pwm = v.kind == "2/2 switching" and c.switching_law == "pwm"
        if pwm and c.pwm_frequency > v.max_switching_frequency:
            raise ValueError(
                f"controller.pwm_frequency {c.pwm_frequency:g} Hz exceeds valve.max_switching_frequency "
                f"{v.max_switching_frequency:g} Hz (one pulse is one open-close cycle of a valve); lower it"
            )
        return self


SECTIONS: dict[str, type[Section]] = {
    name: info.annotation  # type: ignore[misc]
    for name, info in Spec.model_fields.items()
    if name not in ("design", "duty", "calibration", "faults")
}
SECTIONS["duty"] = Duty
STATED_ONLY = ("duty",)
"""Optional sections that are absent unless the spec states them (never taken from the prototype)."""
REQUIRED_SECTIONS = ("vehicle", "requirements", "wheel", "disc")
ALTERNATIVES = {
    "calliper": ("gear_ratio", "support_lever", "friction_lever"),
    "stiffness": ("calliper_and_disc", "calliper", "disc"),
}
"""Fields that are alternatives to each other: never inherited into a section that is given."""
CHOSEN_FIELDS = {"support_cylinder": ("bore", "rod"), "actuator": ("bore", "rod")}
"""Fields chosen by the sizing engine (ISO 3320) when omitted from a section that is given."""
NOT_INHERITED = {
    "vehicle": ("mass", "max_speed", "discs"),
    "requirements": ("stopping_distance", "deceleration", "adhesion_limit", "max_pressure", "known_failures"),
    "wheel": ("diameter_new", "diameter_worn"),
    "disc": ("friction_radius",),
}
"""Fields that describe one vehicle and route: never taken from the prototype."""
MATERIAL_FIELDS = ("density", "specific_heat", "conductivity")
"""[thermal] fields of the generic material: not inherited into a section that names a material."""


def merge_with_defaults(user: dict[str, Any], prototype: dict[str, Any]) -> tuple[dict[str, Any], list[str]]:
    """Fill a user's raw spec from the prototype's; returns the merged dict and the defaulted paths.

    Unknown sections and keys are kept, so that validation reports them by name.
    """
    merged: dict[str, Any] = {}
    defaults: list[str] = []
    for name, value in user.items():
        merged[name] = dict(value) if isinstance(value, dict) else value
    for name in SECTIONS:
        base = prototype.get(name, {})
        if name not in user:
            if name in REQUIRED_SECTIONS or name in STATED_ONLY:
                continue  # required: reported as missing by validation; stated only: absent
            merged[name] = dict(base)
            defaults.extend(f"{name}.{key}" for key in base)
            continue
        section = merged[name]
        if not isinstance(section, dict):
            continue
        skip = (
            set(NOT_INHERITED.get(name, ()))
            | set(CHOSEN_FIELDS.get(name, ()))
            | set(ALTERNATIVES.get(name, ()))
        )
        material = section.get("material") if name == "thermal" else None
        if isinstance(material, str) and material != "generic":
            skip |= set(MATERIAL_FIELDS)  # a named material's table, not the prototype's constants
        for key, value in base.items():
            if key not in section and key not in skip:
                section[key] = value
                defaults.append(f"{name}.{key}")
    return merged, defaults


def field_description(path: tuple[Any, ...]) -> str | None:
    """The description of the field at ``path`` ("vehicle", "mass"), if it is a known field."""
    if len(path) < 2 or path[0] not in SECTIONS:
        return None
    info = SECTIONS[str(path[0])].model_fields.get(str(path[1]))
    return info.description if info else None


def field_bounds(path: tuple[Any, ...]) -> tuple[float | None, bool, float | None, bool] | None:
    """The range of the field at ``path`` ("vehicle", "mass"): (low, low included, high, high
    included), None for an open end; None when the field has no numeric bounds."""
    if len(path) >= 3 and tuple(path[:2]) == ("requirements", "steps"):
        return STEP_MIN, True, STEP_MAX, True
    if len(path) < 2 or path[0] not in SECTIONS:
        return None
    info = SECTIONS[str(path[0])].model_fields.get(str(path[1]))
    return None if info is None else info_bounds(info)


def info_bounds(info: Any) -> tuple[float | None, bool, float | None, bool] | None:
    """The range of a pydantic field (its ``FieldInfo``), as :func:`field_bounds` gives it."""
    low: float | None = None
    high: float | None = None
    low_in = high_in = True
    for item in info.metadata:
        for name, included in (("ge", True), ("gt", False)):
            if getattr(item, name, None) is not None:
                low, low_in = float(getattr(item, name)), included
        for name, included in (("le", True), ("lt", False)):
            if getattr(item, name, None) is not None:
                high, high_in = float(getattr(item, name)), included
    if low is None and high is None:
        return None
    return low, low_in, high, high_in


def range_text(bounds: tuple[float | None, bool, float | None, bool], unit: str) -> str:
    """A range as read by a user: "1000 to 1e+06 kg", "> 0 and <= 1 [-]"."""
    low, low_in, high, high_in = bounds
    label = "[-]" if unit == "1" else unit.replace("**", "^")
    if low is not None and high is not None and low_in and high_in:
        return f"{low:.4g} to {high:.4g} {label}"
    parts = []
    if low is not None:
        parts.append(f"{'>=' if low_in else '>'} {low:.4g}")
    if high is not None:
        parts.append(f"{'<=' if high_in else '<'} {high:.4g}")
    return " and ".join(parts) + f" {label}"


def field_unit(path: str) -> str:
    """The SI unit of the field at ``section.field`` ("kg", "m**3/s"), or "1" for plain numbers."""
    section, _, key = path.partition(".")
    model = SECTIONS.get(section)
    info = model.model_fields.get(key) if model is not None else None
    if info is None:
        return "1"
    return annotation_unit(info.metadata, info.annotation) or "1"


def annotation_unit(metadata: Any, annotation: Any) -> str | None:
    """The SI unit of a quantity field: in the field's own metadata ("Mass"), or inside its
    annotation ("Pressure | None", "list[Force]"), where pydantic leaves it for an optional field."""

    for item in metadata:
        if isinstance(item, BeforeValidator) and hasattr(item.func, "si_unit"):
            return str(item.func.si_unit)
    if typing.get_origin(annotation) is Annotated:
        return annotation_unit(annotation.__metadata__, typing.get_args(annotation)[0])
    for arg in typing.get_args(annotation):
        found = annotation_unit((), arg)
        if found:
            return found
    return None


def section_fields(name: str) -> tuple[str, ...]:
    """The field names of a section (for "did you mean" hints)."""
    model = SECTIONS.get(name)
    return tuple(model.model_fields) if model else ()
