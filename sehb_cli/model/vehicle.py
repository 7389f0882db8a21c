"""The brake coupled to the vehicle it stops: the longitudinal dynamics of one disc's mass share.

State (15): the 12 brake states of :mod:`sehb_cli.model.brake`, then the vehicle speed v, the
distance x covered and the energy E the disc has absorbed. Per disc ([PTMC07] Eq. 7 and 8, solved
for the acceleration):

    k_r (m / n_disc) dv/dt = (m / n_disc) g s - F_brake 2 r_f / d_wheel,      dx/dt = v,
    dE/dt = F_brake v_slide

with the down-gradient s (positive descending), the friction force F_brake = 2 mu F_N of the brake
model and the wheel diameter d_wheel (the new wheel: the sizing's force case). The friction
coefficient follows the state-dependent model at the sliding speed v 2 r_f / d_wheel ([NOTES] 1).

Standstill: the whole right-hand side is multiplied by min(v / v_stop, 1). Above v_stop this is
exactly the equations above; below it the time runs ever slower, so a member of a batch that has
stopped stays stopped (the brake holds) at no cost, while the others brake on. The remaining
distance below v_stop is at most v_stop^2 / (2 d) (1 mm at 1.2 m/s^2) and is added in closed
form by the engine. Departs from a real stop only in the time after v_stop, which no metric uses.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from sehb_cli.model.brake import JAC_SPARSITY, N_STATES, SCALES, STATES, BrakeModel, evaluate
from sehb_cli.model.parameters import BrakeParameters
from sehb_cli.physics.brake import GRAVITY

STOP_STATES = (*STATES, "speed", "distance", "energy")
SPEED, DISTANCE, ENERGY = N_STATES, N_STATES + 1, N_STATES + 2
STOP_SPEED = 0.05
"""Vehicle speed below which the vehicle counts as stopped, v_stop [m/s]."""
STOP_SCALES = np.concatenate([SCALES, [1.0, 10.0, 1e5]])
"""Typical magnitudes of the states, for absolute tolerances (speed 1 m/s, distance 10 m,
energy 0.1 MJ)."""


def _stop_sparsity() -> np.ndarray:
    n = len(STOP_STATES)
    sparsity = np.zeros((n, n), bool)
    sparsity[:N_STATES, :N_STATES] = JAC_SPARSITY
    sparsity[:, SPEED] = True  # the standstill factor multiplies every rate, and mu depends on v
    normal = [STATES.index("x_actuator"), STATES.index("v_actuator")]
    sparsity[SPEED, normal] = sparsity[ENERGY, normal] = True  # through F_N
    return sparsity


STOP_JAC_SPARSITY = _stop_sparsity()


@dataclass(frozen=True)
class Vehicle:
    """One disc's share of the vehicle, SI (floats, or arrays of one length for a batch)."""

    mass_per_disc: Any  # m / n_disc, [kg]
    rotary_inertia_factor: Any  # k_r, [-]
    slope: Any  # down-gradient s, [-]
    wheel_diameter: Any  # d_wheel, [m]
    friction_radius: Any  # r_f, [m]

    @property
    def lever(self) -> Any:
        """2 r_f / d_wheel: retardation force per friction force, and sliding per vehicle speed, [-]."""
        return 2.0 * self.friction_radius / self.wheel_diameter


class StopModel:
    """The 15-state right-hand side of a stop, for a single state or a batch (as BrakeModel)."""

    def __init__(self, params: BrakeParameters, vehicle: Vehicle):
        self.brake = BrakeModel(params)
        self.vehicle = vehicle
        self._vehicles: dict[int, Vehicle] = {}

    def _vehicle_for(self, rows: int) -> Vehicle:
        m = self.brake.params.batch
        if m is None or rows == m:
            return self.vehicle
        reps = rows // m
        if reps not in self._vehicles:
            self._vehicles[reps] = Vehicle(
                *(np.repeat(v, reps) if np.ndim(v) == 1 else v for v in vars(self.vehicle).values())
            )
        return self._vehicles[reps]

    def evaluate(self, t: float, y: np.ndarray, signals: bool = False):
        """Rates of the 15 states (and with ``signals`` the brake's signals plus the vehicle's)."""
        single = y.ndim == 1
        veh = self.vehicle if single else self._vehicle_for(y.shape[0])
        params = self.brake.params if single else self.brake._params_for(y)
        v = float(y[SPEED]) if single else y[:, SPEED]
        sliding = veh.lever * v
        brake_rates, sig = evaluate(t, y[..., :N_STATES], params, signals=True, sliding_speed=sliding)
        retardation = sig["friction_force"] * veh.lever  # [PTMC07] Eq. 8, for the retardation force
        acc = (veh.mass_per_disc * GRAVITY * veh.slope - retardation) / (
            veh.rotary_inertia_factor * veh.mass_per_disc
        )  # [PTMC07] Eq. 7, solved for dv/dt
        power = sig["friction_force"] * sliding  # dissipated at the friction radius
        if single:
            standstill = min(max(v / STOP_SPEED, 0.0), 1.0)
            rates = np.empty(N_STATES + 3)
            rates[:N_STATES] = brake_rates
            rates[N_STATES:] = acc, v, power
            rates *= standstill
        else:
            standstill = np.clip(v / STOP_SPEED, 0.0, 1.0)
            rates = np.column_stack([brake_rates, acc, v, power]) * standstill[:, None]
        if not signals:
            return rates
        sig = dict(sig)
        sig.update(
            sliding_speed=sliding,
            retardation_force=retardation,
            deceleration=-acc,
            friction_power=power,
        )
        return rates, sig

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        try:
            return self.evaluate(t, y)
        except (OverflowError, ZeroDivisionError, ValueError):
            return np.full(y.shape, np.nan)

    def signals(self, t: float, y: np.ndarray) -> dict[str, np.ndarray]:
        return self.evaluate(t, np.atleast_2d(y), signals=True)[1]
