"""The brake coupled to the vehicle it stops: the longitudinal dynamics of one disc's mass share.

State: the brake states of :mod:`sehb_cli.model.brake`, then the vehicle speed v, the distance x
covered, the energy E the disc has absorbed, and the disc's temperatures (the cells of its
conduction grid from the friction surface inwards, or the two-node model's surface and bulk).
Per disc ([PTMC07] Eq. 7 and 8, solved for the acceleration):

    k_r (m / n_disc) dv/dt = (m / n_disc) g s - F_brake 2 r_f / d_wheel,      dx/dt = v,
    dE/dt = F_brake v_slide

and the disc heated by gamma F_brake v_slide at its friction surface and cooled there by convection
and radiation (:func:`sehb_cli.physics.thermal.conduction_rates`; docs/thermal.md). With
``[friction]`` fade, mu is multiplied by the fade factor of the surface cell's temperature.

with the down-gradient s (positive descending), the friction force F_brake = 2 mu F_N of the brake
model and the wheel diameter d_wheel (the new wheel: the sizing's force case). The friction
coefficient follows the state-dependent model at the sliding speed v 2 r_f / d_wheel ([NOTES] 1).

Standstill: the whole right-hand side is multiplied by min(v / v_stop, 1). Above v_stop this is
exactly the equations above; below it the time runs ever slower, so a member of a batch that has
stopped stays stopped (the brake holds) at no cost, while the others brake on. The remaining
distance below v_stop is at most v_stop^2 / (2 d) (1 mm at 1.2 m/s^2) and is added in closed
form by the engine. Departs from a real stop only in the time after v_stop, which no metric uses.
The equations are compiled in :func:`sehb_cli.model.core.stop_rates`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from sehb_cli.model import core
from sehb_cli.model.brake import JAC_SPARSITY, N_STATES, SCALES
from sehb_cli.model.parameters import BrakeParameters, pack
from sehb_cli.ode.compiled import CompiledProblem

STOP_STATES = core.STOP_STATES
SPEED, DISTANCE, ENERGY, DISC = core.SPEED, core.DISTANCE, core.ENERGY, core.DISC
T_SURFACE = core.T_SURFACE
STOP_SPEED = core.STOP_SPEED


def stop_scales(cells: int = core.DISC_CELLS) -> np.ndarray:
    """Typical magnitudes of the states, for absolute tolerances (speed 1 m/s, distance 10 m,
    energy 0.1 MJ, temperatures 100 K)."""
    return np.concatenate([SCALES, [1.0, 10.0, 1e5], np.full(cells, 100.0)])


def disc_sparsity(cells: int) -> np.ndarray:
    """Structure of the disc's block of the Jacobian, (cells, cells): each cell's rate sees its own
    and its neighbours' temperatures (the conduction grid; the two-node model's two nodes)."""
    block = np.zeros((cells, cells), bool)
    for i in range(cells):
        block[i, max(i - 1, 0) : i + 2] = True
    return block


def stop_sparsity(cells: int = core.DISC_CELLS) -> np.ndarray:
    """Structure of the stop's Jacobian with a disc of ``cells`` temperatures."""
    names = core.stop_states(cells)
    n = len(names)
    sparsity = np.zeros((n, n), bool)
    sparsity[:N_STATES, :N_STATES] = JAC_SPARSITY
    sparsity[:, SPEED] = True  # the standstill factor multiplies every rate, and mu depends on v
    normal = [names.index("x_actuator"), names.index("v_actuator")]
    sparsity[SPEED, normal] = sparsity[ENERGY, normal] = True  # through F_N
    # the surface cell's temperature fades mu, so every rate that sees the friction force sees it
    friction_rows = [i for i in range(N_STATES) if JAC_SPARSITY[i, names.index("x_actuator")]]
    sparsity[friction_rows + [SPEED, ENERGY], T_SURFACE] = True
    sparsity[DISC:, DISC:] = disc_sparsity(cells)  # conduction between neighbours
    sparsity[T_SURFACE, normal] = True  # the heat in through F_N (and the cooling, its own column)
    return sparsity


STOP_SCALES = stop_scales()
"""Scales of the stop's states with the default conduction grid."""
STOP_JAC_SPARSITY = stop_sparsity()
"""Jacobian structure of the stop with the default conduction grid."""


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


def with_vehicle(params: BrakeParameters, vehicle: Vehicle) -> BrakeParameters:
    """The brake parameters carrying the vehicle's (the compiled model reads both from one vector)."""
    values = {f.name: getattr(vehicle, f.name) for f in dataclasses.fields(Vehicle)}
    batch = params.batch
    for v in values.values():
        if np.ndim(v) == 1:
            batch = len(v)
    return dataclasses.replace(params, **values, batch=batch)


class StopModel:
    """The right-hand side of a stop, for a single state or a batch (as BrakeModel)."""

    def __init__(self, params: BrakeParameters, vehicle: Vehicle):
        self.params = with_vehicle(params, vehicle)
        self.vehicle = vehicle
        self.vector = pack(self.params)
        self._rows = np.atleast_2d(self.vector)
        self.cells = int(params.disc_cells)
        self.states = core.stop_states(self.cells)
        self.scales = stop_scales(self.cells)

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        y2 = np.ascontiguousarray(np.atleast_2d(y), dtype=float)
        out = np.empty_like(y2)
        core.stop_many(y2, self._rows, out, np.empty((len(y2), core.N_STOP_SIGNALS)))
        return out[0] if y.ndim == 1 else out

    def signals(self, t: float, y: np.ndarray) -> dict[str, np.ndarray]:
        y2 = np.ascontiguousarray(np.atleast_2d(y), dtype=float)
        out = np.empty((len(y2), core.N_STOP_SIGNALS))
        core.stop_many(y2, self._rows, np.empty_like(y2), out)
        return {name: out[:, i] for i, name in enumerate(core.STOP_SIGNALS)}

    def problem(self) -> CompiledProblem:
        """The stop for the compiled integrator, ending where the vehicle reaches v_stop."""
        return CompiledProblem(
            rhs=core.stop_rhs.address,
            sparsity=stop_sparsity(self.cells),
            scale=self.scales,
            events=core.stop_events.address,
            n_events=1,
            directions=(-1,),
            terminal=(True,),
            autonomous=True,  # the rates do not depend on t
        )
