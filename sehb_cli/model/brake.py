"""The nonlinear SEHB model of [PTMC07] Fig. 6: states, structure and the right-hand side.

The equations are compiled once, in :mod:`sehb_cli.model.core`; this module gives them to
Python callers (the Python integrators, the linearisation, the tests) and to the compiled
integrator (:meth:`BrakeModel.problem`).

State (15, see ``STATES``): supporting piston position and velocity, its chamber pressures A
(loaded) and B; high- and low-pressure line pressures (each with its piston accumulator, whose
oil volume is a function of the line pressure); spool position and velocity; actuator piston
position (0 released, the pads touch at the clearance) and velocity; actuator pressures on the
piston face (1) and the ring (2); the bristle deflections of the two cylinders' seals (LuGre
friction with a stick state); the friction estimate of the gain schedule. Pressures are gauge, in Pa.

The chain ([PTMC07] Sec. 2, Fig. 1): the actuator presses the pads (normal force through the
stiffness chain); the friction force 2 mu F_N acts on the calliper, whose lever 1/i_L pushes the
supporting piston; the loaded chamber feeds the high-pressure line through a check valve, the other
chamber refills from the low-pressure line; the 4/3 valve connects the high-pressure line to the
piston face and the ring to the low-pressure line (y > 0), or the reverse (y < 0). A P controller
sets the spool from the supporting force measured from the chamber pressures, p_A A_A - p_B A_B.
"""

from __future__ import annotations

import numpy as np

from sehb_cli.model import core
from sehb_cli.model.columns import SIGNAL_UNITS, STATE_UNITS  # noqa: F401 - the model's units, by name
from sehb_cli.model.parameters import BrakeParameters, pack
from sehb_cli.ode.compiled import CompiledProblem

STATES = core.STATES
INDEX = {name: i for i, name in enumerate(STATES)}
N_STATES = len(STATES)
_DEPENDS = {
    # each state's rate and the states it depends on, read off the equations in core._brake
    "x_support": ("v_support",),
    "v_support": ("x_support", "v_support", "p_a", "p_b", "x_actuator", "v_actuator", "z_support"),
    "p_a": ("x_support", "v_support", "p_a", "p_hp", "p_lp"),
    "p_b": ("x_support", "v_support", "p_b", "p_hp", "p_lp"),
    "p_hp": ("p_a", "p_b", "p_hp", "spool", "p_bore", "p_ring"),
    "p_lp": ("p_a", "p_b", "p_lp", "spool", "p_bore", "p_ring"),
    "spool": ("spool_rate",),
    "spool_rate": ("spool", "spool_rate", "p_a", "p_b", "mu_estimate"),
    "x_actuator": ("v_actuator",),
    "v_actuator": ("x_actuator", "v_actuator", "p_bore", "p_ring", "z_actuator"),
    "p_bore": ("p_hp", "p_lp", "spool", "x_actuator", "v_actuator", "p_bore"),
    "p_ring": ("p_hp", "p_lp", "spool", "x_actuator", "v_actuator", "p_ring"),
    "z_support": ("v_support", "z_support"),
    "z_actuator": ("v_actuator", "z_actuator"),
    "mu_estimate": ("p_a", "p_b", "p_bore", "p_ring", "mu_estimate"),
}
SCALES = np.array([1e-3, 0.1, 1e6, 1e6, 1e6, 1e6, 1.0, 100.0, 1e-3, 0.1, 1e6, 1e6, 1e-8, 1e-8, 0.1])
"""Typical magnitude of each state, for absolute tolerances (atol = rtol * SCALES by default) and
finite-difference steps. Velocities at 0.1 m/s; the bristle deflections at the presliding
displacement."""


JAC_SPARSITY = np.array([[state in _DEPENDS[row] for state in STATES] for row in STATES])
"""Structural sparsity of d(rate)/d(state): rows are rates, columns states (a test checks it
against finite differences over random states). The spool row holds the mu estimate of the gain
schedule, which depends on the measured pressures."""


def initial_state(p: BrakeParameters) -> np.ndarray:
    """The released brake at rest: valve closed, pads at the clearance, supporting piston centred.

    The actuator chambers are trapped by the closed zero-overlap valve: the ring holds the spring,
    p_ring A_ring = p_bore A_bore + F_spring, with the bore side at the low-pressure level. The
    supporting chambers hold zero hydraulic force, the side of the larger area at the low pressure.
    The seals are relaxed (z = 0); a gain schedule's estimate starts at its reference mu.
    """
    lp = p.lp_initial
    larger_a = np.asarray(p.area_a) >= np.asarray(p.area_b)
    p_a = np.where(larger_a, lp, lp * np.asarray(p.area_b) / np.asarray(p.area_a))
    p_b = np.where(larger_a, lp * np.asarray(p.area_a) / np.asarray(p.area_b), lp)
    p_ring = (lp * p.actuator_area_bore + p.actuator_spring_force) / p.actuator_area_ring
    columns = [
        0.0,
        0.0,
        p_a,
        p_b,
        p.hp_initial,
        lp,
        0.0,
        0.0,
        0.0,
        0.0,
        lp,
        p_ring,
        0.0,
        0.0,
        p.schedule_mu_ref,
    ]
    m = p.batch
    shape = () if m is None else (m,)
    return np.stack([np.broadcast_to(np.asarray(c, dtype=float), shape) for c in columns], axis=-1)


def signals(vector: np.ndarray, y: np.ndarray) -> dict[str, np.ndarray]:
    """Derived signals along states ``y`` (k, 15) at the parameter vector ``vector`` (one row, or
    one row per state)."""
    y2 = np.ascontiguousarray(np.atleast_2d(y), dtype=float)
    rows = np.atleast_2d(vector)
    if len(rows) not in (1, len(y2)):
        raise ValueError(f"state batch of {len(y2)} rows does not fit a parameter batch of {len(rows)}")
    out = np.empty((len(y2), core.N_SIGNALS))
    core.brake_many(y2, rows, np.empty_like(y2), out)
    return {name: out[:, i] for i, name in enumerate(core.SIGNALS)}


class BrakeModel:
    """The compiled right-hand side bound to its parameters (one set, or a batch of m).

    ``rhs(t, y)`` accepts y of shape (15,), or (k, 15): k states at the one parameter set, or, for a
    batch of m = k members, each row at its member's parameters.
    """

    def __init__(self, params: BrakeParameters):
        self.params = params
        self.vector = pack(params)
        self._rows = np.atleast_2d(self.vector)

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        y2 = np.ascontiguousarray(np.atleast_2d(y), dtype=float)
        out = np.empty_like(y2)
        core.brake_many(y2, self._rows_for(y2), out, np.empty((len(y2), core.N_SIGNALS)))
        return out[0] if y.ndim == 1 else out

    def _rows_for(self, y2: np.ndarray) -> np.ndarray:
        if len(self._rows) not in (1, len(y2)):
            raise ValueError(
                f"state batch of {len(y2)} rows does not fit a parameter batch of {len(self._rows)}"
            )
        return self._rows

    def signals(self, t: float, y: np.ndarray) -> dict[str, np.ndarray]:
        """Derived signals (forces, mu, valve, accumulator volumes) along states y of shape (k, 15)."""
        return signals(self._rows, y)

    def initial_state(self) -> np.ndarray:
        return initial_state(self.params)

    @staticmethod
    def problem(events: bool = True) -> CompiledProblem:
        """The model for the compiled integrator, with the step events of [PTMC07] Fig. 10."""
        n_events = len(core.STEP_EVENTS) if events else 0
        return CompiledProblem(
            rhs=core.brake_rhs.address,
            sparsity=JAC_SPARSITY,
            scale=SCALES,
            events=core.step_events.address if events else 0,
            n_events=n_events,
            directions=(1,) * n_events,
            terminal=(False,) * n_events,
            autonomous=True,  # the rates do not depend on t
        )
