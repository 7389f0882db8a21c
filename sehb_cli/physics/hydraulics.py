"""Lumped component laws of fluid power for the nonlinear brake model (numpy only, SI).

Every function broadcasts over arrays (a leading batch axis) with the default namespace ``xp``,
or works on floats with ``xp=sehb_cli.physics.xp.scalar`` (see that module). The regularisations are what make
the laws usable by an implicit integrator: each is smooth (C1 at least) where the textbook law has
a kink, and each says over which width it departs from the textbook law.

References
----------
[Mu05] H. Murrenhoff, Grundlagen der Fluidtechnik, Teil 1: Hydraulik, 4th ed., Shaker 2005
    (cited by [PTMC07] for the pressure-dependent bulk modulus with undissolved air).
[Me67] H. E. Merritt, Hydraulic Control Systems, Wiley 1967 (orifice equation, Sec. 3.2;
    effective bulk modulus with entrained air, Sec. 2.6).
[NOTES] 4: the standard lumped models the project's engineering notes list for this plant.
"""

from __future__ import annotations

from sehb_cli.physics.xp import array

MIN_ABSOLUTE_PRESSURE = 1e3
"""Floor of the absolute pressure in the air model, [Pa]: keeps E'(p) finite in cavitation."""


def effective_bulk_modulus(
    p, bulk_modulus, air_content, atmospheric_pressure, polytropic_exponent=1.4, xp=array
):
    """Bulk modulus of oil with undissolved air, [Pa], at gauge pressure ``p`` [Pa].

    E'(p) = E (1 + a r) / (1 + a r E / (n p_abs)),  r = (p_atm / p_abs)^(1/n),
    with ``a`` the air volume fraction at atmospheric pressure ([Me67] Eq. 2.6-5 for a polytropic
    air volume; [Mu05] for the form used in [PTMC07]). With a = 0.1 %, E = 1.6 GPa it gives 0.13 GPa
    at 1 bar abs and 1.57 GPa at 40 bar, the values of [NOTES] 3.
    """
    p_abs = xp.maximum(p + atmospheric_pressure, MIN_ABSOLUTE_PRESSURE)
    air = air_content * (atmospheric_pressure / p_abs) ** (1.0 / polytropic_exponent)
    return bulk_modulus * (1.0 + air) / (1.0 + air * bulk_modulus / (polytropic_exponent * p_abs))


def signed_root(dp, transition, xp=array):
    """sqrt(|dp|) sign(dp) regularised near zero: dp / (dp^2 + dp_t^2)^(1/4), [sqrt(Pa)].

    Turbulent orifice law for |dp| >> dp_t, laminar (linear) for |dp| << dp_t ([NOTES] 4).
    """
    return dp / (dp * dp + transition * transition) ** 0.25


def orifice_flow(dp, conductance, transition, xp=array):
    """Flow through a sharp-edged orifice, [m^3/s]: Q = B sqrt(dp) ([PTMC07] Eq. 3, [Me67] Eq. 3-2),
    regularised by :func:`signed_root`. ``conductance`` B in m^3/(s sqrt(Pa)), already times the
    opening."""
    return conductance * signed_root(dp, transition, xp)


def smoothstep(x, xp=array):
    """0 for x <= 0, 1 for x >= 1, 3 x^2 - 2 x^3 between (C1)."""
    s = xp.clip(x, 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


def check_valve_flow(dp, conductance, cracking_pressure, opening_pressure, transition, xp=array):
    """Flow through a check valve from the side of higher pressure, [m^3/s] ([NOTES] 4).

    Closed below the cracking pressure, fully open ``opening_pressure`` above it, with a smooth
    ramp of the conductance between; no reverse flow.
    """
    opening = smoothstep((dp - cracking_pressure) / opening_pressure, xp)
    return conductance * opening * signed_root(xp.maximum(dp, 0.0), transition, xp)


def gas_accumulator_volume(
    p,
    capacity,
    gas_volume,
    precharge,
    polytropic_exponent,
    atmospheric_pressure,
    width_fraction=0.005,
    xp=array,
):
    """Oil volume in a piston accumulator and its compliance, ([m^3], [m^3/Pa]), at gauge ``p``.

    Gas law p V^n = const from the precharge (gas volume ``gas_volume`` when empty):
    V_oil = V_gas (1 - (p0_abs / p_abs)^(1/n)), clipped to [0, capacity] by the end stops of the
    piston ([NOTES] 4). The clipping is smoothed over ``width_fraction`` of the capacity so that
    the compliance falls continuously to zero as the piston goes on block.
    """
    p_abs = xp.maximum(p + atmospheric_pressure, MIN_ABSOLUTE_PRESSURE)
    p0_abs = precharge + atmospheric_pressure
    ratio = (p0_abs / p_abs) ** (1.0 / polytropic_exponent)
    raw = gas_volume * (1.0 - ratio)
    d_raw = gas_volume * ratio / (polytropic_exponent * p_abs)
    w = width_fraction * capacity
    # smooth clip: w softplus(raw / w) - w softplus((raw - cap) / w)
    lo, hi = raw / w, (raw - capacity) / w
    volume = w * (xp.logaddexp0(lo) - xp.logaddexp0(hi))
    compliance = d_raw * (_sigmoid(lo, xp) - _sigmoid(hi, xp))
    return volume, compliance


def _sigmoid(x, xp=array):
    return 0.5 * (1.0 + xp.tanh(0.5 * x))


def cylinder_friction(
    v, breakaway_force, coulomb_force, viscous_coefficient, stribeck_velocity, smoothing_velocity, xp=array
):
    """Seal friction of a cylinder, [N], opposing the velocity ``v`` [m/s] ([NOTES] 4).

    F = (F_c + (F_s - F_c) exp(-(v / v_s)^2)) tanh(v / v_eps) + b v: breakaway F_s at rest,
    Coulomb F_c when sliding, viscous b v; the sign function smoothed over v_eps (so a force below
    breakaway lets the piston creep at about v_eps).
    """
    stribeck = coulomb_force + (breakaway_force - coulomb_force) * xp.exp(-((v / stribeck_velocity) ** 2))
    return stribeck * xp.tanh(v / smoothing_velocity) + viscous_coefficient * v


def preloaded_spring(x, preload, rate, smoothing_length, xp=array):
    """Centring spring pair with preload, [N], towards x = 0: F0 sign(x) + k x, the sign smoothed
    over ``smoothing_length`` ([PTMC07] Sec. 4.1: retraction springs pre-stressed with 130 N)."""
    return preload * xp.tanh(x / smoothing_length) + rate * x


def soft_contact(gap, width, xp=array):
    """Penetration max(gap, 0) smoothed over ``width``: 0.5 (g + sqrt(g^2 + w^2)), [m].

    Returns (penetration, d penetration / d gap); tends to 0 and g for |g| >> w (w / 2 at g = 0).
    """
    root = xp.sqrt(gap * gap + width * width)
    return 0.5 * (gap + root), 0.5 * (1.0 + gap / root)


def end_stops(x, v, lower, upper, stiffness, damping, width, xp=array):
    """Force of two end stops at ``lower`` and ``upper``, [N], pushing back into the range."""
    over, d_over = soft_contact(x - upper, width, xp)
    under, d_under = soft_contact(lower - x, width, xp)
    return stiffness * (over - under) + damping * v * (d_over + d_under)
