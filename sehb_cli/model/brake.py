"""The nonlinear SEHB model of [PTMC07] Fig. 6 as a vectorised right-hand side.

State (12, see ``STATES``): supporting piston position and velocity, its chamber pressures A
(loaded) and B; high- and low-pressure line pressures (each with its piston accumulator, whose
oil volume is a function of the line pressure); spool position and velocity; actuator piston
position (0 released, the pads touch at the clearance) and velocity; actuator pressures on the
piston face (1) and the ring (2). Pressures are gauge, in Pa.

The chain ([PTMC07] Sec. 2, Fig. 1): the actuator presses the pads (normal force through the
stiffness chain); the friction force 2 mu F_N acts on the calliper, whose lever 1/i_L pushes the
supporting piston; the loaded chamber feeds the high-pressure line through a check valve, the other
chamber refills from the low-pressure line; the 4/3 valve connects the high-pressure line to the
piston face and the ring to the low-pressure line (y > 0), or the reverse (y < 0). A P controller
sets the spool from the supporting force measured from the chamber pressures, p_A A_A - p_B A_B.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from sehb_cli.model.parameters import (
    CONTACT_WIDTH,
    END_STOP_DAMPING,
    END_STOP_STIFFNESS,
    FRICTION_SMOOTHING_VELOCITY,
    PRELOAD_SMOOTHING_LENGTH,
    STRIBECK_VELOCITY,
    BrakeParameters,
)
from sehb_cli.physics import hydraulics as hy
from sehb_cli.physics.xp import array, scalar

STATES = (
    "x_support",
    "v_support",
    "p_a",
    "p_b",
    "p_hp",
    "p_lp",
    "spool",
    "spool_rate",
    "x_actuator",
    "v_actuator",
    "p_bore",
    "p_ring",
)
INDEX = {name: i for i, name in enumerate(STATES)}
N_STATES = len(STATES)
_PRESSURES = [INDEX[name] for name in ("p_a", "p_b", "p_hp", "p_lp", "p_bore", "p_ring")]
_DEPENDS = {
    # each state's rate and the states it depends on, read off the equations in ``evaluate``
    "x_support": ("v_support",),
    "v_support": ("x_support", "v_support", "p_a", "p_b", "x_actuator", "v_actuator"),
    "p_a": ("x_support", "v_support", "p_a", "p_hp", "p_lp"),
    "p_b": ("x_support", "v_support", "p_b", "p_hp", "p_lp"),
    "p_hp": ("p_a", "p_b", "p_hp", "spool", "p_bore", "p_ring"),
    "p_lp": ("p_a", "p_b", "p_lp", "spool", "p_bore", "p_ring"),
    "spool": ("spool_rate",),
    "spool_rate": ("spool", "spool_rate", "p_a", "p_b"),
    "x_actuator": ("v_actuator",),
    "v_actuator": ("x_actuator", "v_actuator", "p_bore", "p_ring"),
    "p_bore": ("p_hp", "p_lp", "spool", "x_actuator", "v_actuator", "p_bore"),
    "p_ring": ("p_hp", "p_lp", "spool", "x_actuator", "v_actuator", "p_ring"),
}
SCALES = np.array([1e-3, 0.1, 1e6, 1e6, 1e6, 1e6, 1.0, 100.0, 1e-3, 0.1, 1e6, 1e6])
"""Typical magnitude of each state, for absolute tolerances (atol = rtol * SCALES by default).
Velocities at 0.1 m/s: a smaller scale makes the integrator follow the creep of the smoothed seal
friction (1e-4 m/s), which moves the forces by nothing (measured: 40 % fewer steps, same force
accuracy)."""


JAC_SPARSITY = np.array([[state in _DEPENDS[row] for state in STATES] for row in STATES])
"""Structural sparsity of d(rate)/d(state): rows are rates, columns states (a test checks it
against finite differences over random states)."""


def initial_state(p: BrakeParameters) -> np.ndarray:
    """The released brake at rest: valve closed, pads at the clearance, supporting piston centred.

    The actuator chambers are trapped by the closed zero-overlap valve: the ring holds the spring,
    p_ring A_ring = p_bore A_bore + F_spring, with the bore side at the low-pressure level. The
    supporting chambers hold zero hydraulic force, the side of the larger area at the low pressure.
    """
    lp = p.lp_initial
    larger_a = np.asarray(p.area_a) >= np.asarray(p.area_b)
    p_a = np.where(larger_a, lp, lp * np.asarray(p.area_b) / np.asarray(p.area_a))
    p_b = np.where(larger_a, lp * np.asarray(p.area_a) / np.asarray(p.area_b), lp)
    p_ring = (lp * p.actuator_area_bore + p.actuator_spring_force) / p.actuator_area_ring
    columns = [0.0, 0.0, p_a, p_b, p.hp_initial, lp, 0.0, 0.0, 0.0, 0.0, lp, p_ring]
    m = p.batch
    shape = () if m is None else (m,)
    return np.stack([np.broadcast_to(np.asarray(c, dtype=float), shape) for c in columns], axis=-1)


def friction_coefficient(
    p: BrakeParameters, normal_force: Any, xp: Any = array, sliding_speed: Any = None
) -> Any:
    """mu: constant, or the state-dependent model at the pad pressure F_N / A_pad and the sliding
    speed ([PTMC07] Sec. 4.2); the sliding speed is the parameter's unless given."""
    if p.mu is not None:
        return p.mu + 0.0 * normal_force
    speed = p.sliding_speed if sliding_speed is None else sliding_speed
    return p.friction_model.mu(xp.maximum(normal_force, 0.0) / p.pad_area, speed, xp)


def evaluate(t: float, y: np.ndarray, p: BrakeParameters, signals: bool = False, sliding_speed: Any = None):
    """dy/dt for states ``y`` (shape (12,) or (m, 12)); with ``signals`` also the derived signals.

    A single state is evaluated on Python floats (namespace :data:`~sehb_cli.physics.xp.scalar`),
    a batch on numpy arrays: the same equations, one code path. ``sliding_speed`` (a float, or one
    value per row) replaces the parameter's constant one, for a vehicle that slows down.
    """
    single = y.ndim == 1
    xp = scalar if single else array
    xs, vs, pa, pb, ph, pl, yv, yd, xa, va, p1, p2 = (
        y.tolist() if single else (y[:, i] for i in range(N_STATES))
    )

    # laws that apply alike to several pressures: one call per value on floats, one call on a
    # stack for a batch (numpy's per-call overhead, not the arithmetic, is the cost there)
    def moduli(pressures):
        return hy.effective_bulk_modulus(
            pressures, p.bulk_modulus, p.air_content, p.atmospheric_pressure, xp=xp
        )

    if single:
        e_a, e_b, e_h, e_l, e_1, e_2 = (moduli(q) for q in (pa, pb, ph, pl, p1, p2))
    else:
        e_a, e_b, e_h, e_l, e_1, e_2 = moduli(y[:, _PRESSURES].T)

    # contact and friction: F_N through the stiffness chain, F_brake = 2 mu F_N ([PTMC07] Sec. 3)
    penetration, d_pen = hy.soft_contact(xa - p.clearance, CONTACT_WIDTH, xp)
    normal = xp.maximum(p.total_stiffness * penetration + p.contact_damping * va * d_pen, 0.0)
    mu = friction_coefficient(p, normal, xp, sliding_speed)
    friction = 2.0 * mu * normal
    drive = friction / p.gear_ratio  # [PTMC07] Eq. 2: F_Sup = F_brake / i_L

    # supporting cylinder: m a = F_brake / i_L - (p_A A_A - p_B A_B) - friction - springs - stops
    hydraulic_force = pa * p.area_a - pb * p.area_b
    seal_s = hy.cylinder_friction(
        vs,
        p.support_breakaway,
        p.support_coulomb,
        p.support_viscous,
        STRIBECK_VELOCITY,
        FRICTION_SMOOTHING_VELOCITY,
        xp,
    )
    spring_s = hy.preloaded_spring(
        xs, p.support_spring_preload, p.support_spring_rate, PRELOAD_SMOOTHING_LENGTH, xp
    )
    stop_s = hy.end_stops(
        xs, vs, -p.stroke_b, p.stroke_a, END_STOP_STIFFNESS, END_STOP_DAMPING, CONTACT_WIDTH, xp
    )
    acc_s = (drive - hydraulic_force - seal_s - spring_s - stop_s) / p.support_mass

    # four check valves rectify the chambers into the HP line and from the LP line ([PTMC07] Sec. 2)
    def check(dp):
        return hy.check_valve_flow(
            dp, p.check_conductance, p.check_cracking, p.check_opening, p.valve_transition, xp
        )

    drops = (pa - ph, pb - ph, pl - pa, pl - pb)
    q_ah, q_bh, q_la, q_lb = (check(dp) for dp in drops) if single else check(np.stack(drops))
    v_a = xp.maximum(p.volume_a - p.area_a * xs, 1e-3 * p.volume_a)
    v_b = xp.maximum(p.volume_b + p.area_b * xs, 1e-3 * p.volume_b)
    dpa = e_a / v_a * (p.area_a * vs - q_ah + q_la)  # dp/dt = E'(p) / V (sum Q - dV/dt), [NOTES] 4
    dpb = e_b / v_b * (-p.area_b * vs - q_bh + q_lb)

    # zero-overlap 4/3 valve, four metering edges Q = B y sqrt(dp) ([PTMC07] Eq. 3)
    opening = xp.clip(yv, -1.0, 1.0)
    pos = xp.maximum(opening, 0.0) * p.valve_conductance
    neg = xp.maximum(-opening, 0.0) * p.valve_conductance
    q_pa = hy.orifice_flow(ph - p1, pos, p.valve_transition, xp)  # HP -> piston face
    q_bt = hy.orifice_flow(p2 - pl, pos, p.valve_transition, xp)  # ring -> LP
    q_pb = hy.orifice_flow(ph - p2, neg, p.valve_transition, xp)  # HP -> ring
    q_at = hy.orifice_flow(p1 - pl, neg, p.valve_transition, xp)  # piston face -> LP

    # brake actuator: m a = p1 A1 - p2 A2 + F_spring - F_N - friction - stops
    v_1 = xp.maximum(p.actuator_volume_bore + p.actuator_area_bore * xa, 1e-3 * p.actuator_volume_bore)
    v_2 = xp.maximum(p.actuator_volume_ring - p.actuator_area_ring * xa, 1e-3 * p.actuator_volume_ring)
    dp1 = e_1 / v_1 * (q_pa - q_at - p.actuator_area_bore * va)
    dp2 = e_2 / v_2 * (q_pb - q_bt + p.actuator_area_ring * va)
    spring_a = p.actuator_spring_force - p.actuator_spring_rate * xa
    seal_a = hy.cylinder_friction(
        va,
        p.actuator_breakaway,
        p.actuator_coulomb,
        p.actuator_viscous,
        STRIBECK_VELOCITY,
        FRICTION_SMOOTHING_VELOCITY,
        xp,
    )
    stop_a = hy.end_stops(
        xa,
        va,
        -p.actuator_travel_back,
        p.actuator_travel_forward,
        END_STOP_STIFFNESS,
        END_STOP_DAMPING,
        CONTACT_WIDTH,
        xp,
    )
    acc_a = (p1 * p.actuator_area_bore - p2 * p.actuator_area_ring + spring_a - normal - seal_a - stop_a) / (
        p.actuator_mass
    )

    # lines with piston accumulators: C(p) dp/dt = sum Q, C = V_line / E'(p) + dV_acc/dp ([NOTES] 4)
    vol_h, c_h = hy.gas_accumulator_volume(
        ph, p.hp_capacity, p.hp_gas_volume, p.hp_precharge, p.gas_exponent, p.atmospheric_pressure, xp=xp
    )
    vol_l, c_l = hy.gas_accumulator_volume(
        pl, p.lp_capacity, p.lp_gas_volume, p.lp_precharge, p.gas_exponent, p.atmospheric_pressure, xp=xp
    )
    dph = (q_ah + q_bh - q_pa - q_pb) / (p.hp_line_volume / e_h + c_h)
    dpl = (q_at + q_bt - q_la - q_lb) / (p.lp_line_volume / e_l + c_l)

    # P controller on the measured supporting force ([PTMC07] Eq. 17 with G_R = K_R), spool as a
    # second-order system with the command saturated at the full opening
    if p.open_loop_opening is not None:
        command = p.open_loop_opening + 0.0 * hydraulic_force
    else:
        command = xp.clip(p.gain * (p.reference - hydraulic_force), -1.0, 1.0)
    spool_acc = p.valve_omega**2 * (command - yv) - 2.0 * p.valve_damping * p.valve_omega * yd

    rates = (vs, acc_s, dpa, dpb, dph, dpl, yd, spool_acc, va, acc_a, dp1, dp2)
    if single:
        dydt = np.array(rates)
    else:
        dydt = np.empty(y.shape)
        for i, rate in enumerate(rates):
            dydt[:, i] = rate
    if not signals:
        return dydt
    return dydt, {
        "support_force": hydraulic_force,
        "support_force_total": drive,
        "support_seal_force": seal_s,
        "support_spring_force": spring_s,
        "support_stop_force": stop_s,
        "normal_force": normal,
        "friction_force": friction,
        "mu": mu,
        "command": command,
        "opening": opening,
        "hp_accumulator_volume": vol_h,
        "lp_accumulator_volume": vol_l,
        "pad_pressure": normal / p.pad_area,
        "q_valve_in": q_pa - q_pb,
        "q_hp_in": q_ah + q_bh,
    }


class BrakeModel:
    """The right-hand side bound to its parameters, with the batch handling the integrator needs.

    ``rhs(t, y)`` accepts y of shape (12,), (m, 12) for a batch of m parameter sets, or (k m, 12)
    (each member repeated k times, as the finite-difference Jacobian stacks them). Without a
    parameter batch, any stack of states (k, 12) is evaluated with the one parameter set.
    """

    def __init__(self, params: BrakeParameters):
        self.params = params
        self._repeated: dict[int, BrakeParameters] = {}

    def _params_for(self, y: np.ndarray) -> BrakeParameters:
        m = self.params.batch
        if m is None or y.ndim == 1 or y.shape[0] == m:
            return self.params
        rows = y.shape[0]
        if y.ndim == 2 and rows % m == 0:
            reps = rows // m
            if reps not in self._repeated:
                self._repeated[reps] = self.params.repeated(reps)
            return self._repeated[reps]
        raise ValueError(f"state batch of {rows} rows does not fit a parameter batch of {m}")

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        params = self.params if (self.params.batch is None or y.ndim == 1) else self._params_for(y)
        try:
            return evaluate(t, y, params)
        except (OverflowError, ZeroDivisionError, ValueError):
            # floats raise where numpy returns inf or nan: a state this far off is non-finite, which
            # the integrators answer by rejecting the step (or failing cleanly)
            return np.full(y.shape, np.nan)

    def signals(self, t: float, y: np.ndarray) -> dict[str, np.ndarray]:
        """Derived signals (forces, mu, valve, accumulator volumes) along states y of shape (k, 12)."""
        y2 = np.atleast_2d(y)
        params = self.params if self.params.batch is None else self._params_for(y2)
        return evaluate(t, y2, params, signals=True)[1]

    def initial_state(self) -> np.ndarray:
        return initial_state(self.params)
