"""Sizing equations of the SEHB calliper, vehicle to pads (SI floats in, SI floats out).

Each function cites its source: [PTMC07] Eq. N for the paper, [NOTES] n for a check or
reconstruction recorded in the project's engineering notes (see :mod:`sehb_cli.physics`).
"""

from __future__ import annotations

import math

GRAVITY = 9.81
"""Gravitational acceleration, [m/s^2]. The paper's value: it reproduces Eq. 7's 5822 N
(standard gravity 9.80665 would give 5821.7 N)."""


# --- vehicle -------------------------------------------------------------------------------


def deceleration_from_stopping_distance(
    max_speed: float, stopping_distance: float, response_time: float
) -> float:
    """Mean deceleration that stops the vehicle within the stopping distance, [m/s^2].

    d = v0^2 / (2 (s - v0 t_r)): the vehicle runs at v0 for the equivalent response time, then
    decelerates uniformly [NOTES] 1 (the paper's "a little less than 1.2 m/s^2", Sec. 4).

    Parameters
    ----------
    max_speed : speed at brake application v0, [m/s]
    stopping_distance : required stopping distance s, [m]
    response_time : equivalent response time t_r, [s]; requires v0 t_r < s
    """
    free_run = max_speed * response_time
    if free_run >= stopping_distance:
        raise ValueError(
            f"the vehicle covers {free_run:.4g} m during the response time, more than the "
            f"stopping distance {stopping_distance:.1f} m"
        )
    return max_speed**2 / (2.0 * (stopping_distance - free_run))


def retardation_force(
    mass: float, discs: int, rotary_inertia_factor: float, deceleration: float, slope: float
) -> float:
    """Retardation force per disc brake, [N].

    F_d = m / n_disc (k_r d + s g), [PTMC07] Eq. 7 (the paper's n_disc = 4).

    Parameters
    ----------
    mass : vehicle mass m, [kg]
    discs : number of disc brakes sharing the mass, [-]
    rotary_inertia_factor : k_r, rotary inertia of wheels and drives as a factor on mass, [-]
    deceleration : d, [m/s^2]
    slope : down-gradient s as a fraction (0.04 for 4 %), [-]; gravity adds to the demand
    """
    return mass / discs * (rotary_inertia_factor * deceleration + slope * GRAVITY)


def friction_force(retardation_force: float, wheel_diameter: float, friction_radius: float) -> float:
    """Friction force at the pads (both faces together) for a wheel diameter, [N].

    F_brake = F_d d_wheel / (2 r_f), [PTMC07] Eq. 8.
    """
    return retardation_force * wheel_diameter / (2.0 * friction_radius)


def adhesion_demand(deceleration: float, slope: float) -> float:
    """Wheel-rail adhesion the deceleration demands on the down-gradient, [-].

    (d + s g) / g, [NOTES] 1 (0.162 for the prototype; compare a limit such as 0.15).
    """
    return (deceleration + slope * GRAVITY) / GRAVITY


def wheel_adhesion_demand(brake_force, rotating_mass, deceleration, static_mass):
    """Wheel-rail adhesion an axle (or a vehicle) demands under its brake force, [-].

    tau = (F_B - m_rot a) / (m_st g): the brake force less what decelerates the rotating masses,
    over the static weight (EN 14531-1, as RailProfAC/RailwayBrakeCalculation works it). For one
    vehicle braking alone on the down-gradient s this is :func:`adhesion_demand`, (a + s g) / g.
    Floats or arrays.

    brake_force : F_B at the wheel-rail contact's radius, [N]
    rotating_mass : m_rot, the rotating masses' equivalent, [kg]
    deceleration : a, [m/s^2]
    static_mass : m_st, [kg]
    """
    return (brake_force - rotating_mass * deceleration) / (static_mass * GRAVITY)


def kinetic_energy_per_disc(mass: float, discs: int, rotary_inertia_factor: float, speed: float) -> float:
    """Kinetic energy, rotating masses included, that one disc absorbs, [J].

    E = k_r m v0^2 / (2 n_disc), [NOTES] 1 (2.08 MJ for the prototype).
    """
    return 0.5 * rotary_inertia_factor * mass / discs * speed**2


def gradient_energy_per_disc(mass: float, discs: int, slope: float, braking_distance: float) -> float:
    """Potential energy released on the down-gradient over the braking distance, per disc, [J].

    E = m g s x / n_disc with the braking distance x; the "gradient share" of [NOTES] 1.
    """
    return mass / discs * GRAVITY * slope * braking_distance


def sliding_speed(speed: float, wheel_diameter: float, friction_radius: float) -> float:
    """Sliding speed of the pads on the disc at the friction radius, [m/s].

    v_slide = v 2 r_f / d_wheel, [NOTES] 1 (17.75 m/s new, 19.4 m/s worn wheel).
    """
    return speed * 2.0 * friction_radius / wheel_diameter


# --- calliper --------------------------------------------------------------------------------


def gear_ratio_from_levers(support_lever: float, friction_lever: float) -> float:
    """Gear ratio of the calliper, [-]: i_L = F_brake / F_Sup = r_sup / r_fric, [PTMC07] Eq. 9."""
    return support_lever / friction_lever


def support_force(friction_force: float, gear_ratio: float) -> float:
    """Supporting force that the friction force produces through the lever, [N].

    F_Sup = F_brake / i_L, [PTMC07] Eqs. 2 and 9.
    """
    return friction_force / gear_ratio


def normal_force(friction_force: float, mu: float) -> float:
    """Normal (clamping) force on the pads for a friction force, [N].

    F_N = F_brake / (2 mu): two friction faces, [PTMC07] Sec. 3 ("the factor 2 mu").
    """
    return friction_force / (2.0 * mu)


def mu_required(gear_ratio: float, support_area: float, actuator_area: float) -> float:
    """Lowest friction coefficient at which the brake self-energises, [-].

    From the precondition A_Sup / A_BA <= 2 mu / i_L, [PTMC07] Eq. 1:
    mu_req = i_L A_Sup / (2 A_BA), [NOTES] 1 (0.137 with the 40/25 annulus and an 80 mm bore).

    Parameters
    ----------
    gear_ratio : i_L, [-]
    support_area : piston area of the supporting-cylinder side that carries the force, [m^2]
    actuator_area : piston (bore) area of the brake actuator A_BA, [m^2]
    """
    return gear_ratio * support_area / (2.0 * actuator_area)


def self_energisation_factor(
    mu: float, gear_ratio: float, support_area: float, actuator_area: float
) -> float:
    """kappa = 2 mu A_BA / (i_L A_Sup), [-]: 1 at the self-energisation limit, [PTMC07] Sec. 3.

    The factor of Eq. 5 "between 1 (lowest friction coefficient) and mu_max / mu_min".
    """
    return 2.0 * mu * actuator_area / (gear_ratio * support_area)


def actuator_spring_force_moment_balance(
    pressure_force: float,
    actuator_friction: float,
    support_friction: float,
    support_spring_force: float,
    gear_ratio: float,
    mu: float,
) -> float:
    """Actuator spring force that starts self-energisation, by a moment balance, [N].

    F_SpringBA >= F_dp + F_fBA + i_L (F_fSup + F_SpringSup) / (2 mu).
    Reconstructed [NOTES] 1: the spring's friction force 2 mu F_SpringBA on two faces, taken
    through the lever i_L, must overcome the supporting cylinder's friction and retraction spring;
    the actuator's own friction and counter-pressure force add directly. Differs from the
    printed [PTMC07] Eq. 11 (see :func:`actuator_spring_force_printed`).
    """
    return (
        pressure_force
        + actuator_friction
        + gear_ratio * (support_friction + support_spring_force) / (2.0 * mu)
    )


def actuator_spring_force_printed(
    pressure_force: float,
    actuator_friction: float,
    support_friction: float,
    support_spring_force: float,
    mu: float,
) -> float:
    """Actuator spring force as [PTMC07] Eq. 11 is printed, read with 2 mu^2, [N].

    F_SpringBA = F_dp + F_fBA + (F_fSup + F_SpringSup) / (2 mu^2). Read this way with mu = 0.3
    and dp = 2.10 bar it reproduces the paper's 1612 N [NOTES] 1; reported for comparison only.
    """
    return pressure_force + actuator_friction + (support_friction + support_spring_force) / (2.0 * mu**2)


def pressure_force(pressure_difference: float, rod_diameter: float) -> float:
    """Pressure force against the actuator spring, [N]: F_dp = dp_BA d_2BA^2 pi / 4, [PTMC07] Eq. 10."""
    return pressure_difference * circle_area(rod_diameter)


# --- stiffness -----------------------------------------------------------------------------------


def pad_stiffness(lining_modulus: float, pad_area: float, pad_thickness: float) -> float:
    """Stiffness of one brake pad, [N/m]: c_pad = E_lin A_pad / h_pad, [PTMC07] Eq. 12.

    The text prints E_lin in N/mm and A_pad in mm^2; N/mm^2 and cm^2 are meant [NOTES] 1.
    """
    return lining_modulus * pad_area / pad_thickness


def total_stiffness(pad_stiffness: float, calliper_and_disc_stiffness: float) -> float:
    """Stiffness of two pads, calliper and disc in series, [N/m].

    c_tot = (2 / c_pad + 1 / c_cal + 1 / c_disc)^-1, [PTMC07] Eq. 13, with the calliper and
    disc as one compliance 1 / c_cd = 1 / c_cal + 1 / c_disc (87.5 kN/mm needs c_cd = 175 kN/mm
    [NOTES] 1).
    """
    return 1.0 / (2.0 / pad_stiffness + 1.0 / calliper_and_disc_stiffness)


def series_stiffness(*stiffnesses: float) -> float:
    """Stiffness of springs in series, [N/m]: (sum 1 / c_i)^-1."""
    return 1.0 / sum(1.0 / c for c in stiffnesses)


# --- cylinders -----------------------------------------------------------------------------------


def circle_area(diameter: float) -> float:
    """Area of a circle, [m^2]: pi d^2 / 4."""
    return math.pi * diameter**2 / 4.0


def annulus_area(bore: float, rod: float) -> float:
    """Annulus (ring) area of a cylinder, [m^2]: pi (D^2 - d^2) / 4."""
    return math.pi * (bore**2 - rod**2) / 4.0


# --- the hydraulic chain: supporting chambers, accumulators ---------------------------------------
# Gas laws of a piston accumulator on absolute pressures, the model's law
# (:func:`sehb_cli.physics.hydraulics.gas_accumulator_volume`, [NOTES] 4): p V^n = p0 V0^n while the
# gas is charged quickly (polytropic, n = 1.4 adiabatic nitrogen); p V = p0 V0 once it has cooled back
# to the temperature of its precharge (isothermal, the ideal gas at constant temperature).


def closed_valve_drain(
    leakage: float, actuator_pressure: float, support_pressure: float, low_pressure: float
) -> float:
    """Oil drawn from the supporting chamber by a closed 4/3 valve's leaking edges, [m^3/s].

    Q = G ((p_BA - p_LP) + (p_Sup - p_LP)). Reconstruction (the paper gives no leakage): each metering
    edge passes a laminar clearance flow G dp; with the valve closed the loop holds p_BA, so the oil the
    bore side loses to tank (edge A->T) and the oil the supply passes to the ring (edge P->B, then
    to tank) both come from the supporting chamber through the check valves. An upper bound: it takes
    the ring at tank pressure. In the simulated hold (the spool slightly open, the ring between the
    supply and the tank) the two bridges of two edges in series pass about G (p_Sup - p_LP), 0.7 of
    this on the prototype, which the simulated drift meets within 15 % (tests/test_hold.py).

    Parameters
    ----------
    leakage : closed-position leakage per metering edge G, [m^3/(s Pa)]
    actuator_pressure : p_BA at full braking, [Pa] (gauge)
    support_pressure : p_Sup at full braking, [Pa] (gauge)
    low_pressure : p_LP, [Pa] (gauge)
    """
    return leakage * (max(actuator_pressure - low_pressure, 0.0) + max(support_pressure - low_pressure, 0.0))


def retraction_pressure(
    spring_force: float, seal_friction: float, low_pressure: float, area_bore: float, area_ring: float
) -> float:
    """Ring pressure that pushes the actuator back across its stroke, [Pa] (gauge).

    p_ret = (F_SpringBA + F_fBA + p_LP A_BA) / A_ring: the force balance of the actuator piston
    against its spring, its seal's breakaway force and the low-pressure side on the piston face
    ([PTMC07] Sec. 2: the HP accumulator retracts the actuator; the balance of Eq. 10 read for the
    released piston, [NOTES] 8). The rod side outside is atmospheric, so gauge pressures balance.
    """
    return (spring_force + seal_friction + low_pressure * area_bore) / area_ring


def charged_gas_volume(
    precharge: float, gas_volume: float, capacity: float, charge_pressure: float, exponent: float
) -> float:
    """Gas volume of a piston accumulator charged quickly up to ``charge_pressure``, [m^3].

    V = V0 (p0 / p_c)^(1/n), not below V0 - capacity (the piston on its stop, "on block"); V0 when
    p_c <= p0 (no oil enters). Pressures absolute, [Pa].
    """
    if charge_pressure <= precharge:
        return gas_volume
    return max(gas_volume - capacity, gas_volume * (precharge / charge_pressure) ** (1.0 / exponent))


def cooled_pressure(precharge: float, gas_volume: float, volume: float) -> float:
    """Pressure of the gas at ``volume`` once cooled to its precharge temperature, [Pa] (absolute).

    p = p0 V0 / V (isothermal, Boyle-Mariotte).
    """
    return precharge * gas_volume / volume


def usable_volume(
    precharge: float, gas_volume: float, charged_volume: float, minimum_pressure: float
) -> float:
    """Oil a charged, cooled accumulator gives before its pressure falls to ``minimum_pressure``, [m^3].

    V_use = min(V0, p0 V0 / p_min) - V_charged, at least 0 (isothermal; pressures absolute).
    """
    return max(0.0, min(gas_volume, precharge * gas_volume / minimum_pressure) - charged_volume)


def accumulator_gas_volume(
    delivery: float, precharge: float, minimum_pressure: float, charge_pressure: float, exponent: float
) -> float:
    """Gas volume V0 whose usable volume between ``minimum_pressure`` and ``charge_pressure`` is
    ``delivery``, [m^3]: charged polytropically, cooled, then delivering isothermally,

        V_use = V0 (p0 / p_min - (p0 / p_c)^(1/n))  =>  V0 = V_use / (p0 / p_min - (p0 / p_c)^(1/n))

    (the inverse of :func:`charged_gas_volume` with :func:`usable_volume`; pressures absolute,
    p0 <= p_min < p_c). Raises ValueError where no gas volume gives it.
    """
    share = precharge / minimum_pressure - (precharge / charge_pressure) ** (1.0 / exponent)
    if not share > 0:
        raise ValueError(
            f"a precharge of {precharge / 1e5:.3g} bar (abs) charged to {charge_pressure / 1e5:.3g} bar "
            f"gives no oil above {minimum_pressure / 1e5:.3g} bar"
        )
    return delivery / share


def tank_gas_volume(capacity: float, precharge: float, full_pressure: float) -> float:
    """Gas volume of an expansion tank that reaches ``full_pressure`` holding ``capacity``, [m^3].

    p0 V0 = p_full (V0 - V_cap)  =>  V0 = V_cap p_full / (p_full - p0) (isothermal; pressures absolute).
    """
    return capacity * full_pressure / (full_pressure - precharge)


def tank_headroom(
    precharge: float, gas_volume: float, initial_pressure: float, full_pressure: float
) -> float:
    """Oil an expansion tank takes from ``initial_pressure`` until it is full at ``full_pressure``, [m^3].

    V = p0 V0 (1 / p_i - 1 / p_full) (isothermal; pressures absolute, p0 <= p_i).
    """
    return max(0.0, precharge * gas_volume * (1.0 / initial_pressure - 1.0 / full_pressure))


def preferred_number(value: float, series: int = 10) -> float:
    """The smallest preferred number of the Renard series R``series`` at or above ``value``, [-].

    ISO 3 (Preferred numbers, series of preferred numbers): R10 is 1, 1.25, 1.6, 2, 2.5, 3.15, 4, 5,
    6.3, 8 times a power of ten (the rounded values of 10^(k/10)).
    """
    rounded = {10: (1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0)}[series]
    if value <= 0:
        raise ValueError("a preferred number is positive")
    decade = 10.0 ** math.floor(math.log10(value))
    for step in (1.0, 10.0):
        for r in rounded:
            if r * decade * step >= value * (1 - 1e-12):
                return r * decade * step
    raise AssertionError("unreachable")
