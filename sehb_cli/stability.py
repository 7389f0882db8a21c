"""Stability engine: the linearised closed loop over the operating envelope ([PTMC07] Sec. 3, 5).

The paper gives a lower bound of the P gain at one operating point (Eq. 18), neglects the valve
dynamics and leaves "a global stability criterion on the basis of value ranges of V_Qy and V_Qdp"
as future work. ``check(spec, gain)`` answers it in two stages:

1. A linear screen at the closed-loop equilibria of the envelope (each friction coefficient, force
   level and loaded side, the valve at its equilibrium opening). A zero-overlap valve rests closed
   (y0 = 0, so V_Qdp = 0 and the open-loop pole vanishes): no lower gain bound. An underlapped
   valve leaks at the centre (V_Qdp > 0): the pole is positive and Eq. 18 gives a lower bound.
   The valve's second-order dynamics give the upper bound (Routh-Hurwitz).
2. The verdict: at the decisive points (every mu and loaded side, at the force levels of
   :data:`VERIFY_FORCES`), the gain at which the nonlinear closed loop of ``simulate`` stops
   settling, by batched simulation and bracketing (:func:`verified_bounds`). A gain is stable at a
   point when the step response there is steady by the one definition of
   :func:`sehb_cli.simulate.response_metrics` (in the band, no oscillation left, off the end stops).

The build-up, with the valve saturated and the force growing, is no equilibrium: it is reported
as the self-energisation growth rate (the open-loop pole at full opening), not as a gain bound.
``numerical_poles`` linearises the nonlinear model at a steady-flow state. No I/O, no printing.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from sehb_cli import verdicts
from sehb_cli.errors import ValidityError
from sehb_cli.model.brake import INDEX, N_STATES, STATES, BrakeModel
from sehb_cli.model.core import STRIBECK_VELOCITY
from sehb_cli.model.parameters import BrakeParameters, from_spec, stack_members
from sehb_cli.ode import compiled
from sehb_cli.physics import brake, linear
from sehb_cli.physics import hydraulics as hy
from sehb_cli.resolved import Design
from sehb_cli.sizing import friction_model
from sehb_cli.spec import Spec

FORCE_FRACTIONS = (0.05, 0.1, 0.2, 0.35, 0.5, 0.65, 0.8, 1.0)
"""Supporting-force levels as fractions of the design supporting force (first contact to maximum)."""
OPENINGS = (0.0,)
"""Valve openings of the linear screen: the equilibrium only (the spool centred; each edge then
open by the valve's underlap, or closed)."""
VERIFY_FORCES = (0.5, 0.8, 1.0)
"""Force levels, as fractions of the design supporting force, among which the bound is verified at
the one whose linear K_max is lowest (on every design tested the verified bound ranked the force
levels as the linear screen does)."""
VERIFY_T_END = 2.0
"""Length of a verification run, [s]: the tail judged is its last quarter (0.5 s, 10 to 15 periods
of the valve-loop oscillation)."""
VERIFY_MU_POINTS = 4
"""Friction coefficients at which the bound is verified, evenly over the envelope's range (the
linear screen runs at MU_POINTS)."""
VERIFY_START = 0.45
"""First gain tried at a point, as a multiple of the linear screen's upper bound there (the screen
has been 1.3 to 3.2 times optimistic on the designs tested)."""
VERIFY_STEP = 1.35
"""Factor between gains while the onset is not yet bracketed."""
SEAL_FACTORS = (0.5, 2.0)
"""Factors on the seals' breakaway and Coulomb forces at which the worst case is verified again (the
ends of "seal friction" in :data:`UNCERTAIN_VALUES`): the seal friction of a real brake is
uncertain, and the hunting depends on it."""
VERIFY_RESOLUTION = 1.06
"""The bracket [steady, not steady] is bisected until its ratio is at most this (1.35, 1.16,
1.078, 1.038): the onset is known within about 4 %."""
VERIFY_PASSES = 10
"""Most gains tried at one point."""
DRIFT_FLOOR = 0.25
"""Where no gain tried passes the drift test, it is tried once more at this multiple of the lowest
gain tried at the point; if that fails too, no gain passes the drift test there (a leak drains the
chamber whatever the gain)."""
LEAKAGE_UNIT = 6e9
"""l/(min*bar) per m^3/(s Pa): the unit of valve.leakage in the notices."""
MU_POINTS = 7
OPERATING_TRAVEL = 0.2
"""Supporting-piston travel of the numerical linearisation states, as a fraction of its stroke."""


@dataclass(frozen=True)
class UncertainValue:
    """A value the bound rests on that the paper does not fix, with its plausible range (SI).

    ``kind`` says where the value comes from: "printed" (the paper gives it; the range is what a
    real part spreads over), "fitted" (to Fig. 10; the range is the fit's 95 % interval, read
    from the spec's [calibration]) or "choice" (not given; the range is what is plausible, and
    ``reason`` says why). With ``factor`` the ends scale each of ``fields`` (the spec's own
    values); else they replace the one field ``name``."""

    name: str
    kind: str
    low: float
    high: float
    unit: str
    reason: str
    fields: tuple[str, ...] = ()
    factor: bool = False
    relative: bool = False
    """``low`` and ``high`` are factors on the spec's own value of ``name``, reported as values."""

    @property
    def targets(self) -> tuple[str, ...]:
        return self.fields or (self.name,)

    def ends(self, spec: Spec) -> tuple[float, float]:
        """(low, high) for ``spec``: as values, or as factors where :attr:`factor`."""
        if not self.relative:
            return self.low, self.high
        section, key = self.name.split(".")
        value = getattr(getattr(spec, section), key)
        return self.low * value, self.high * value


UNCERTAIN_VALUES = (
    UncertainValue(
        "support_cylinder.mass",
        "choice",
        1.0 / 3.0,
        2.5,
        "kg",
        "not given; the prototype's 12 kg: a 40 kg calliper at the friction radius referred to the "
        "cylinder axis (m / i_L^2); a third (4 kg: the piston, rod and a light linkage alone) to 2.5 "
        "times (30 kg: more of the calliper moving with it); both ends still reproduce Fig. 10",
        relative=True,
    ),
    UncertainValue(
        "valve.damping",
        "choice",
        0.7,
        1.0,
        "1",
        "not given; small proportional and servo valves' data sheets give 0.7 to 1 for the spool",
    ),
    UncertainValue(
        "stiffness.damping",
        "choice",
        0.0,
        2.0,
        "N*s/m",
        "contact damping of pads and calliper, not given: none to twice the value chosen",
        relative=True,
    ),
    UncertainValue(
        "seal friction",
        "printed",
        0.5,
        2.0,
        "x",
        "breakaway forces printed (Sec. 4.1, Coulomb chosen equal); a seal's friction spreads with "
        "pressure, temperature and wear: half to twice, on both cylinders",
        (
            "support_cylinder.breakaway_force",
            "support_cylinder.coulomb_force",
            "actuator.breakaway_force",
            "actuator.coulomb_force",
        ),
        True,
    ),
    UncertainValue(
        "actuator.dead_volume",
        "choice",
        0.5,
        2.0,
        "m**3",
        "each chamber's dead volume with its line to the valve, not given: half to twice the value chosen",
        relative=True,
    ),
)
"""The chosen and printed values the verified bound rests on, one at a time over their ranges
(:func:`robustness`); the fitted values of the loop follow from the spec's [calibration]."""
FITTED_LOOP_VALUES = {"stiffness.calliper_and_disc": "N/m", "valve.nominal_flow": "m**3/s"}
"""Fitted values that enter the loop gain, and their SI units: their 95 % intervals are ranges
too where the spec's [calibration] gives them."""


@dataclass(frozen=True)
class OperatingPoint:
    """One linearisation point and its analysis (SI)."""

    side: str
    mu: float
    force: float
    opening: float
    support_pressure: float
    actuator_pressure: float
    pressure_difference: float
    kappa: float
    v_qy: float
    v_qdp: float
    capacitance: float
    pole_paper: float
    pole: float
    gain_min_paper: float
    gain_min: float
    gain_max: float
    closed_loop_max_real: float
    stable: bool  # the linear screen at the configured gain: inside [gain_min, gain_max] here
    gain_min_numerical: float = math.nan
    gain_max_numerical: float = math.nan

    @property
    def gain_min_binding(self) -> float:
        """The stricter lower bound: analytic, or the nonlinear model's where computed."""
        return (
            self.gain_min
            if math.isnan(self.gain_min_numerical)
            else max(self.gain_min, self.gain_min_numerical)
        )

    @property
    def gain_max_binding(self) -> float:
        """The stricter upper bound: analytic, or the nonlinear model's where computed."""
        return (
            self.gain_max
            if math.isnan(self.gain_max_numerical)
            else min(self.gain_max, self.gain_max_numerical)
        )

    def margin(self, gain: float) -> float:
        """Smaller of K / K_min and K_max / K over the binding bounds (>= 1 inside the interval)."""
        low = gain / self.gain_min_binding if self.gain_min_binding > 0 else math.inf
        high = self.gain_max_binding / gain if gain > 0 else math.inf
        return min(low, high)

    def stable_at(self, gain: float) -> bool:
        """The linear screen's verdict at this point (inside its binding bounds)."""
        return self.gain_min_binding < gain < self.gain_max_binding


@dataclass
class StabilityResult:
    """The stable gain interval over the envelope and where it is tightest."""

    gain: float
    gain_min: float
    gain_min_paper: float
    gain_max: float
    worst_min: OperatingPoint
    worst_max: OperatingPoint
    points: list[OperatingPoint]
    mu_range: tuple[float, float]
    force_range: tuple[float, float]
    sides: tuple[str, ...]
    open_loop_unstable_poles: int
    notices: list[str]
    gain_min_analytic: float = math.nan
    gain_max_analytic: float = math.nan
    gain_min_numerical: float = math.nan
    gain_max_numerical: float = math.nan
    verified: list[VerifiedPoint] = dataclasses.field(default_factory=list)
    gain_max_linear: float = math.nan
    build_up_rate: float = 0.0
    seal_sensitivity: dict[float, float] = dataclasses.field(default_factory=dict)
    mu_required: float = 0.0
    """The least mu at which the brake self-energises on every loaded side ([PTMC07] Eq. 1)."""
    hold: HoldTest | None = None
    """The drift test over the longest stop (None: not judged, the linear screen only)."""
    leak_free: list[VerifiedPoint] = dataclasses.field(default_factory=list)
    """The points verified again with valve.leakage = 0, where no gain passes the drift test with
    the spec's leakage: the gain's own pumping, without the leak."""
    leakage: float = 0.0
    """The spec's valve.leakage per metering edge, [m^3/(s Pa)]."""
    robustness: list[dict[str, Any]] = dataclasses.field(default_factory=list)
    """The bound at each end of each uncertain value's range, at the worst point, the values
    that move it most first (:func:`robustness`)."""
    provenance: dict[str, str] | None = None
    """Where each of the spec's values came from (:attr:`sehb_cli.resolved.Design.provenance`):
    the values the verdict holds on; None where not known."""
    band: float = math.nan
    """The settling band of the steady test, a fraction of the step (requirements.settling_band)."""
    mu_widened: bool = False
    """Whether :attr:`mu_range` is wider than the spec's [mu_min, mu_max] (:func:`mu_range`)."""

    @property
    def values(self) -> dict[str, list[str]] | None:
        """The spec's fields whose values were fitted and those chosen (not printed in the paper,
        not stated in the spec): what the verdict holds on beyond the printed and stated values."""
        if self.provenance is None:
            return None
        return {
            kind: sorted(k for k, v in self.provenance.items() if v.startswith(prefix))
            for kind, prefix in (("fitted", "fitted"), ("chosen", "choice"))
        }

    @property
    def robust_verdict(self) -> str | None:
        """ "passes over the plausible ranges", or the value and the end at which the gain fails
        the steady test there (None: not computed)."""
        if not self.robustness:
            return None
        fails = [
            (row[f"gain_max_{end}"], row["field"], row[end], end, row["unit"])
            for row in self.robustness
            for end in ("low", "high")
            if not row[f"gain_max_{end}"] > self.gain
        ]
        if not fails:
            return "passes over the plausible ranges"
        k, name, value, end, unit = min(fails)
        shown = {"1": "", "x": " x"}.get(unit, f" {unit}")
        return f"fails at the {end} end of {name} ({value:g}{shown}: K_max {k:.3g} 1/N)"

    @property
    def worst_hold(self) -> VerifiedPoint | None:
        """The point with the lowest bound over the stop."""
        judged = [v for v in self.verified if not math.isnan(v.gain_max_hold)]
        return min(judged, key=_hold_order) if judged else None

    @property
    def gain_max_hold(self) -> float:
        """The bound over the stop, [1/N]: the largest gain that passes the steady test and the
        drift test at every verified point (0: none passes; NaN: not judged)."""
        worst = self.worst_hold
        return worst.gain_max_hold if worst is not None else math.nan

    @property
    def decided_by(self) -> str | None:
        """The test that set :attr:`gain_max_hold`: "steady", "drift" or "hold hunting"."""
        worst = self.worst_hold
        return worst.hold_decided_by if worst is not None else None

    @property
    def gain_max_hold_leak_free(self) -> float:
        """The bound over the stop with valve.leakage = 0 (NaN where not verified)."""
        judged = [v.gain_max_hold for v in self.leak_free if not math.isnan(v.gain_max_hold)]
        return min(judged) if judged else math.nan

    @property
    def stable_over_stop(self) -> bool | None:
        """The gain inside [gain_min, gain_max_hold]: it passes both tests everywhere (None where the
        drift was not judged)."""
        if math.isnan(self.gain_max_hold):
            return None
        return self.self_energising and self.gain_min < self.gain <= self.gain_max_hold

    @property
    def margin_max_hold(self) -> float:
        """gain_max_hold / K (>= 1: the gain passes both tests everywhere)."""
        return self.gain_max_hold / self.gain

    @property
    def passed(self) -> bool:
        """The verdict of ``sehb check-stability``: stable, and over the stop where judged."""
        return self.stable and self.stable_over_stop is not False

    @property
    def self_energising(self) -> bool:
        """Whether the brake self-energises over the whole friction range (Eq. 1 at mu_min)."""
        return self.mu_range[0] >= self.mu_required

    @property
    def stable(self) -> bool:
        """The gain inside [gain_min, gain_max]: the verified interval where verified, else the
        linear screen's (one definition for the verdict, the margins and the gate); never where the
        brake cannot self-energise over part of the friction range."""
        return self.self_energising and self.gain_min < self.gain < self.gain_max

    @property
    def worst_verified(self) -> VerifiedPoint | None:
        return min(self.verified, key=lambda v: v.gain_max) if self.verified else None

    @property
    def margin_min(self) -> float:
        """K / K_min over the envelope (>= 1: the gain is above the lower bound everywhere)."""
        return self.gain / self.gain_min if self.gain_min > 0 else math.inf

    @property
    def margin_max(self) -> float:
        """K_max / K over the envelope (>= 1: below the upper bound everywhere)."""
        return self.gain_max / self.gain

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of ``sehb check-stability --json`` (a public contract)."""
        return {
            "stable": self.stable,
            "gain": self.gain,
            "gain_min": self.gain_min,
            "gain_min_paper": self.gain_min_paper,
            "gain_max": self.gain_max,
            "gain_min_analytic": self.gain_min_analytic,
            "gain_max_analytic": self.gain_max_analytic,
            "gain_min_numerical": self.gain_min_numerical,
            "gain_max_numerical": self.gain_max_numerical,
            "margin_min": self.margin_min,
            "margin_max": self.margin_max,
            "worst_case": {
                "gain_min": dataclasses.asdict(self.worst_min),
                "gain_max": dataclasses.asdict(self.worst_max),
            },
            "open_loop_unstable_poles": self.open_loop_unstable_poles,
            "envelope": {
                "mu": list(self.mu_range),
                "force": list(self.force_range),
                "openings": list(OPENINGS),
                "sides": list(self.sides),
            },
            "points": [dataclasses.asdict(p) for p in self.points],
            "gain_max_linear": self.gain_max_linear,
            "gain_max_verified": min((v.gain_max for v in self.verified), default=math.nan),
            "verified": [{**dataclasses.asdict(v), "ratio": v.ratio} for v in self.verified],
            "build_up_rate": self.build_up_rate,
            "mu_required": self.mu_required,
            "self_energising": self.self_energising,
            "seal_sensitivity": [{"factor": f, "gain_max": k} for f, k in self.seal_sensitivity.items()],
            "gain_max_steady": self.gain_max,
            "gain_max_hold": self.gain_max_hold,
            "decided_by": self.decided_by,
            "margin_max_hold": self.margin_max_hold,
            "stable_over_stop": self.stable_over_stop,
            "gain_onset": self.gain_onset,
            "hold": self._hold_dict(),
            "robustness": self.robustness,
            "robust_verdict": self.robust_verdict,
            "margin_range": self.margin_range,
            "margin_range_hold": self.margin_range_hold,
            "values": self.values,
            "steady_definition": {
                "settling_band": self.band,
                "peak_to_peak": verdicts.OSCILLATION_THRESHOLD,
                "tail": VERIFY_T_END * 0.25,
                "step": VERIFY_T_END,
                "hold_from_90_percent": verdicts.HOLD_DELAY,
            },
            "notices": self.notices,
        }

    @property
    def gain_onset(self) -> float:
        """The onset of sustained oscillation over the verified points (the least), [1/N]."""
        return min((v.gain_onset for v in self.verified if math.isfinite(v.gain_onset)), default=math.nan)

    @property
    def margin_range(self) -> list[float] | None:
        """[least, greatest] K_max / K over the uncertain values' ranges and the nominal value
        (the steady test's bound)."""
        if not self.robustness:
            return None
        bounds = [self.gain_max] + [r[f"gain_max_{e}"] for r in self.robustness for e in ("low", "high")]
        return [min(bounds) / self.gain, max(bounds) / self.gain]

    @property
    def margin_range_hold(self) -> list[float] | None:
        """[least, greatest] of the bound over the stop over K, over the uncertain values' ranges
        and the nominal value (None: not computed, or the drift not judged)."""
        if not self.robustness or math.isnan(self.gain_max_hold):
            return None
        bounds = [self.gain_max_hold] + [
            r[f"gain_max_hold_{e}"]
            for r in self.robustness
            for e in ("low", "high")
            if not math.isnan(r.get(f"gain_max_hold_{e}", math.nan))
        ]
        return [min(bounds) / self.gain, max(bounds) / self.gain]

    def _hold_dict(self) -> dict[str, Any] | None:
        """The drift test's horizon and what it found at the point that set the bound."""
        if self.hold is None:
            return None
        worst = self.worst_hold
        out: dict[str, Any] = {
            **dataclasses.asdict(self.hold),
            "leakage": self.leakage,
            "steady_horizon": VERIFY_T_END * 0.25,
            "drift_horizon": VERIFY_T_END * 0.25,
        }
        if worst is not None:
            rate = worst.drift_rate
            out |= {
                "side": worst.side,
                "mu": worst.mu,
                "force": worst.force,
                "drift_rate": rate,
                "drift_allowed": worst.drift_allowed,
                "drift_gain": worst.drift_gain,
                "stroke_reserve": worst.stroke_reserve,
                "hold_time": worst.stroke_reserve / rate if rate > 0 else None,
            }
        out["leak_free"] = (
            {
                "gain_max_hold": self.gain_max_hold_leak_free,
                "decided_by": min(self.leak_free, key=_hold_order).hold_decided_by,
                "gain_max_steady": min(v.gain_max for v in self.leak_free),
                "verified": [{**dataclasses.asdict(v), "ratio": v.ratio} for v in self.leak_free],
            }
            if self.leak_free
            else None
        )
        return out


def _sides(spec: Spec) -> tuple[str, ...]:
    cyl = spec.support_cylinder
    if cyl.rod_ends == "double":
        return ("forward",)
    return ("forward", "reverse") if spec.vehicle.travel == "both" else ("forward",)


def mu_range(spec: Spec, forces: np.ndarray) -> tuple[float, float]:
    """The friction coefficients met in service: [mu_min, mu_max], widened to what the
    state-dependent model gives over the envelope's pad pressures and sliding speeds."""
    fr = spec.friction
    lo, hi = fr.mu_min, fr.mu_max
    if fr.model == "state-dependent":
        model = friction_model(spec)
        v_top = brake.sliding_speed(
            spec.vehicle.max_speed, spec.wheel.diameter_worn, spec.disc.friction_radius
        )
        speeds = np.linspace(fr.speed_clamp, v_top, 12)
        normal = forces.max() * spec.calliper.ratio / (2 * np.array([lo, hi]))
        pressures = (
            np.linspace(forces.min() * spec.calliper.ratio / (2 * hi), normal.max(), 12) / spec.pads.area
        )
        values = model.mu(pressures[:, None], speeds[None, :])
        lo, hi = min(lo, float(values.min())), max(hi, float(values.max()))
    return lo, hi


def _ring_flows(p: BrakeParameters, p_sup: float, p_ba: float, p_ring: float, opening: float) -> float:
    """Residual of the actuator ring's flow balance at a steady flow, [m^3/s]: what the ring's
    metering-out edge (open by ``opening``, and leaking) passes to the low-pressure line, less what
    the ring gives up as the piston advances and what leaks into it from the high-pressure line
    (the closed edge). The valve's 4/3 edges as in :func:`sehb_cli.model.core._valve`."""
    g, b, p_lp = float(p.valve_leakage), p.valve_conductance, p.lp_initial
    q_in = b * opening * math.sqrt(max(p_sup - p_ba, 0.0)) + g * (p_sup - p_ba) - g * (p_ba - p_lp)
    dp_ring = p_ring - p_lp
    q_out = b * opening * math.copysign(math.sqrt(abs(dp_ring)), dp_ring) + g * dp_ring
    return q_out - p.actuator_area_ring / p.actuator_area_bore * q_in - g * (p_sup - p_ring)


def _actuator_pressure(p: BrakeParameters, p_sup: float, load: float, opening: float) -> float:
    """The actuator bore's pressure p_BA at a steady flow with the valve open by ``opening``, [Pa]:
    the piston's force balance p_BA A_bore - p_ring A_ring = ``load`` (the normal force less the
    spring's) with the ring pressure of its flow balance (:func:`_ring_flows`). Leak-free, the
    ring drains through the edge of the same opening, Q_ring / Q_bore = A_ring / A_bore, so
    p_ring - p_LP = r (p_Sup - p_BA), r = (A_ring / A_bore)^2, in closed form; with the valve's
    clearance leakage the ring pressure is found by bisection (the residual rises with it)."""
    a_bore, a_ring, p_lp = p.actuator_area_bore, p.actuator_area_ring, p.lp_initial
    if float(p.valve_leakage) == 0.0 or a_ring == 0.0:
        r = (a_ring / a_bore) ** 2
        return (load + a_ring * (p_lp + r * p_sup)) / (a_bore + r * a_ring)
    lo, hi = p_lp - 1e6, p_sup
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if _ring_flows(p, p_sup, (load + a_ring * mid) / a_bore, mid, opening) > 0:
            hi = mid
        else:
            lo = mid
    return (load + a_ring * 0.5 * (lo + hi)) / a_bore


def analyse_point(
    params: BrakeParameters, side: str, mu: float, force: float, opening: float, gain: float
) -> OperatingPoint | None:
    """Linearise the reduced loop at one operating point; None where the brake cannot self-energise
    (the supporting pressure does not exceed the actuator pressure there)."""
    p = params
    p_lp = p.lp_initial
    p_sup = (force + p_lp * p.area_b) / p.area_a  # F = p_A A_A - p_B A_B, p_B at the low pressure
    normal = force * p.gear_ratio / (2 * mu)
    x_a = p.clearance + normal / p.total_stiffness
    spring = p.actuator_spring_force - p.actuator_spring_rate * x_a
    # the ring drains through the meter-out edge of the same opening: with the piston moving,
    # Q_ring / Q_bore = A_ring / A_bore, so p_ring - p_LP = r (p_Sup - p_BA), r = (A_ring / A_bore)^2;
    # with the force balance p_BA A_bore - p_ring A_ring = F_N - F_spring this gives p_BA
    p_ba = _actuator_pressure(p, p_sup, normal - spring, opening)
    dp = p_sup - p_ba
    if dp <= 0 or p_ba <= 0:
        return None
    kappa = 2 * mu * p.actuator_area_bore / (p.gear_ratio * p.area_a)
    v_qy, v_qdp = linear.valve_coefficients(p.valve_conductance, opening, dp)
    _, v_qdp_paper = linear.valve_coefficients(p.valve_conductance, opening, p_sup)
    v_qy_paper, _ = linear.valve_coefficients(p.valve_conductance, opening, p_sup)
    volume = p.actuator_volume_bore + p.actuator_area_bore * x_a
    modulus = hy.effective_bulk_modulus(p_ba, p.bulk_modulus, p.air_content, p.atmospheric_pressure)
    c_h = linear.hydraulic_capacitance(volume, modulus, p.actuator_area_bore, p.total_stiffness)
    g = linear.self_energisation_gain(mu, p.actuator_area_bore, p.gear_ratio)
    leak = float(p.valve_leakage)
    pole = linear.open_loop_pole(v_qdp, c_h, kappa, "full", leak)
    pole_paper = linear.open_loop_pole(v_qdp_paper, c_h, kappa, "paper")
    k_min = linear.gain_min(v_qy, v_qdp, p.area_a, mu, p.actuator_area_bore, p.gear_ratio, "full", leak)
    k_min = k_min if k_min > 0 else 0.0
    k_min_paper = linear.gain_min(
        v_qy_paper, v_qdp_paper, p.area_a, mu, p.actuator_area_bore, p.gear_ratio, "paper"
    )
    b = v_qy / c_h
    k_max = linear.gain_max(pole, b, g, p.valve_omega, p.valve_damping)
    poles = linear.closed_loop_poles(pole, b, g, gain, p.valve_omega, p.valve_damping)
    max_real = float(np.max(poles.real))
    return OperatingPoint(
        side,
        mu,
        force,
        opening,
        p_sup,
        p_ba,
        dp,
        kappa,
        v_qy,
        v_qdp,
        c_h,
        pole_paper,
        pole,
        k_min_paper,
        k_min,
        k_max,
        max_real,
        bool(k_min < gain < k_max),
    )


@dataclass(frozen=True)
class HoldTest:
    """The second test of the bound: the supporting piston's drift over the longest stop (SI).

    The drift rate is measured over the tail of each verification run (the horizon of the steady
    test, :func:`sehb_cli.verdicts.stroke_metrics` through ``simulate``'s metrics) and extrapolated
    over ``horizon``, the longest stop of the spec: the drift there may use the stroke reserve left
    at the end of the run down to ``min_reserve`` of the piston's stroke
    (``requirements.min_stroke_reserve``)."""

    horizon: float
    """Longest stop, [s]: vehicle.max_speed over the design deceleration on its gradient."""
    min_reserve: float
    """Least share of the stroke left at the end of the stop, [-]."""
    speed: float = math.nan
    """The stop's initial speed, [m/s]."""
    deceleration: float = math.nan
    """The stop's deceleration, [m/s^2]."""

    @property
    def horizon_words(self) -> str:
        """The steady test's horizon in words: the tail of each verification run."""
        return f"{VERIFY_T_END * 0.25:g} s of {VERIFY_T_END:g} s steps"

    @classmethod
    def of(cls, spec: Spec) -> HoldTest:
        from sehb_cli.sizing import deceleration

        d, _ = deceleration(spec)
        v = spec.vehicle.max_speed
        return cls(v / d, spec.requirements.min_stroke_reserve, v, d)

    def judge(self, metrics: dict[str, Any]) -> tuple[bool, float | None, float]:
        """(passes, drift rate [m/s], drift allowed [m/s]) of one run: it passes where
        :meth:`failed_by` finds nothing."""
        rate, allowed, _ = self._drift(metrics)
        return self.failed_by(metrics) is None, rate, allowed

    def _drift(self, metrics: dict[str, Any]) -> tuple[float | None, float, float]:
        rate, reserve, stroke = metrics["drift_rate"], metrics["stroke_reserve"], metrics["stroke_a"]
        usable = (reserve if reserve is not None else 0.0) - self.min_reserve * stroke
        return rate, usable / self.horizon, usable

    def failed_by(self, metrics: dict[str, Any]) -> str | None:
        """The test over the stop that one run fails, or None: "drift", the drift towards the
        loaded end stop over :attr:`horizon` beyond the stroke reserve less :attr:`min_reserve` of
        the stroke (a drift away from it passes; no stroke left fails); "hold hunting", the stop's
        own hunting test (:func:`sehb_cli.verdicts.hunting`, the step's steady threshold in every
        0.5 s window) over the run's hold, from :data:`sehb_cli.verdicts.HOLD_DELAY` after the force
        first reaches 90 %: a stop's hold starts there too, so a ring that the steady test's tail
        no longer sees fails the stop as it fails here."""
        rate, allowed, usable = self._drift(metrics)
        if not (usable > 0 and (rate is None or rate <= allowed)):
            return "drift"
        hunt = metrics.get("hold_hunting_peak_to_peak")
        if hunt is not None and hunt > verdicts.OSCILLATION_THRESHOLD:
            return "hold hunting"
        return None


@dataclass(frozen=True)
class VerifiedPoint:
    """The gain bound at one decisive point, verified on the nonlinear model (SI).

    ``gain_max`` is the largest gain found steady, ``gain_hunt`` the smallest found not steady
    (inf where every gain tried settled); the onset of hunting lies between them. ``amplitude``
    and ``frequency`` are those of the oscillation at ``gain_hunt`` (half peak-to-peak of the
    force, [N], and [Hz]); ``sustained`` says whether it held over the whole tail (else bursts)."""

    side: str
    mu: float
    force: float
    gain_max: float
    gain_hunt: float
    gain_max_linear: float
    amplitude: float
    frequency: float
    sustained: bool
    runs: int
    friction: str = "constant"
    """How mu was taken there: "constant", or "state-dependent" at ``vehicle_speed``."""
    vehicle_speed: float = math.nan
    """Vehicle speed at which the state-dependent model gives the point's mu, [m/s]; to reproduce:
    ``sehb simulate --friction state-dependent --speed ...``."""
    gain_max_slope: float = math.nan
    """The bound with mu following the state-dependent model (its slope over the pad pressure in
    the loop), [1/N]; NaN where mu is held constant anyway."""
    gain_max_constant: float = math.nan
    """The bound with mu held constant at the point's value, [1/N]."""
    decided_by: str = "constant mu"
    """Which of the two gave the (lower) reported bound: "constant mu" or "mu's slope"."""
    gain_max_drift: float = math.nan
    """The largest gain tried whose drift over the longest stop stays within the stroke reserve
    (:class:`HoldTest`), [1/N]; 0 where no gain passes; NaN where not judged."""
    gain_drift_fails: float = math.inf
    """The least gain tried whose drift uses more than the reserve, [1/N] (inf: none did)."""
    gain_max_hold: float = math.nan
    """The bound over the stop: the largest gain that passes both tests, min(gain_max,
    gain_max_drift), [1/N]; NaN where the drift is not judged."""
    hold_decided_by: str = ""
    """The test that set ``gain_max_hold``: "steady", "drift" or "hold hunting"."""
    drift_rate: float = math.nan
    """The piston's drift at ``gain_max_hold`` (or, where no gain passes, at the lowest gain tried),
    [m/s], positive towards the loaded end stop; measured over the run's tail."""
    drift_allowed: float = math.nan
    """The drift the stroke reserve allows there over the stop, [m/s]."""
    drift_gain: float = math.nan
    """The gain at which ``drift_rate`` was measured, [1/N]."""
    stroke_reserve: float = math.nan
    """The stroke left towards the loaded end stop at the end of that run, [m]."""
    gain_onset: float = math.nan
    """The onset of sustained oscillation: the lowest gain tried whose tail oscillates in every window
    (``simulate``'s oscillation_sustained), [1/N]; NaN where none was tried."""

    @property
    def ratio(self) -> float:
        """Linear screen's upper bound over the verified one, [-] (> 1: the screen is optimistic)."""
        return self.gain_max_linear / self.gain_max if self.gain_max > 0 else math.inf


def _verify_runs(
    spec: Spec, cases: list[tuple[Any, ...]], changes: list[dict[str, float]]
) -> list[dict[str, Any]]:
    """Step responses (``simulate``'s model, metrics and definition of steady) for cases (side, mu,
    force, gain[, mu held constant]), integrated as one compiled batch; ``changes`` (one per case)
    replace model parameters."""
    from sehb_cli import simulate

    options = simulate.StepOptions(step=1.0, t_end=VERIFY_T_END)
    members = [
        dataclasses.replace(_verify_member(spec, side, mu, force, gain, *held), **change)
        for (side, mu, force, gain, *held), change in zip(cases, changes, strict=True)
    ]
    out = simulate.batch_metrics([spec] * len(cases), options, stack_members(members))
    return [{**m, "stroke_a": float(member.stroke_a)} for m, member in zip(out, members, strict=True)]


def _verify_member(
    spec: Spec, side: str, mu: float, force: float, gain: float, constant: bool = False
) -> BrakeParameters:
    """The model at a decisive point. With the state-dependent friction model, mu follows the model
    (its slope over the pad pressure takes part in the loop) at the sliding speed where it equals the
    point's mu at the point's force; where no sliding speed gives that mu, or with ``constant``, mu
    is held constant."""
    model = friction_model(spec)
    params = from_spec(spec, reference=force, direction=side, mu=mu, gain=gain, friction_model=model)
    if spec.friction.model != "state-dependent" or constant:
        return params
    pressure = force * params.gear_ratio / (2.0 * mu) / params.pad_area
    v_top = brake.sliding_speed(spec.vehicle.max_speed, spec.wheel.diameter_worn, spec.disc.friction_radius)
    lo, hi = spec.friction.speed_clamp, v_top
    f_lo, f_hi = model.mu(pressure, lo) - mu, model.mu(pressure, hi) - mu
    if f_lo * f_hi > 0:
        return params
    for _ in range(60):  # mu falls with the sliding speed ([PTMC07] Eq. 14, b < 0): bisection
        mid = 0.5 * (lo + hi)
        if (model.mu(pressure, mid) - mu) * f_lo > 0:
            lo = mid
        else:
            hi = mid
    return dataclasses.replace(params, mu=None, friction_model=model, sliding_speed=0.5 * (lo + hi))


def _steady(metrics: dict[str, Any], force: float) -> bool:
    from sehb_cli.simulate import END_STOP_THRESHOLD

    return bool(metrics["steady"]) and metrics["peak_support_stop_force"] <= END_STOP_THRESHOLD * force


def verified_bounds(
    spec: Spec,
    decisive: list[OperatingPoint],
    variants: list[dict[str, float]] | None = None,
    hold: HoldTest | None = None,
    start: list[float] | None = None,
    **changes: float,
) -> list[VerifiedPoint]:
    """The upper gain bound at each decisive point, bracketed on the nonlinear model.

    The first gain tried is :data:`VERIFY_START` times the linear bound (or ``start``, one per
    point); the search steps by :data:`VERIFY_STEP` until a steady and a not-steady gain bracket
    the onset, then bisects the bracket geometrically until it is narrower than
    :data:`VERIFY_RESOLUTION`. Every point takes one gain a pass, and each pass is one batch (all
    points in parallel); runs far above the onset, which cost the most, are avoided. ``changes``
    replace model parameters (for example the seal law's ``seal_presliding``, or the breakaway
    forces), and ``variants`` (one per point) replace some for that point alone, so that one point
    under several changes is one batch. Each member is its own integration: the bounds do not
    depend on what else is in the batch.

    With ``hold`` every run is judged by the drift test too (:meth:`HoldTest.judge`); once the
    steady bracket is done, a point whose drift fails at its steady bound has its drift bracket
    bisected the same way (below the steady bound, where no run hunts), so the steady bound is the
    one found without the drift test. Where no gain tried passes it, one more gain is tried at
    :data:`DRIFT_FLOOR` times the lowest; if that fails too, no gain passes there.

    Where mu follows the state-dependent model, its slope over the pad pressure takes part in the
    loop; that slope is the least certain part of the friction fit ([PTMC07] Sec. 4.2: "not as
    monotonous"), so such a point is verified twice, with the model's slope and with mu held
    constant at the same value, and the lower bound is reported (``decided_by`` says which)."""
    slots: list[tuple[int, bool]] = []
    for i, p in enumerate(decisive):
        slots.append((i, True))
        if _verify_member(spec, p.side, p.mu, p.force, 1.0).mu is None:
            slots.append((i, False))
    n = len(slots)
    lo = [0.0] * n
    hi = [math.inf] * n
    hunt: list[dict[str, Any] | None] = [None] * n
    runs = [0] * n
    tried: list[list[tuple[float, bool, dict[str, Any]]]] = [[] for _ in range(n)]
    onset = [math.inf] * n
    floor_tried = [False] * n
    first = [
        start[i] if start is not None and start[i] > 0 else VERIFY_START * max(decisive[i].gain_max, 1e-7)
        for i, _ in slots
    ]
    nxt: list[float | None] = list(first)
    steady_done = [False] * n
    for _ in range(3 * VERIFY_PASSES):
        todo = [k for k in range(n) if nxt[k] is not None]
        if not todo:
            break
        cases, case_changes = [], []
        for k in todo:
            p, held = decisive[slots[k][0]], slots[k][1]
            cases.append((p.side, p.mu, p.force, float(nxt[k]), held))
            case_changes.append({**changes, **(variants[slots[k][0]] if variants else {})})
        runs_now = _verify_runs(spec, cases, case_changes)
        for k, case, metrics in zip(todo, cases, runs_now, strict=True):
            runs[k] += 1
            gain, force = case[3], case[2]
            if hold is not None:
                tried[k].append((gain, hold.judge(metrics)[0], metrics))
            if metrics["oscillation_sustained"]:
                onset[k] = min(onset[k], gain)
            if not steady_done[k]:
                if _steady(metrics, force):
                    lo[k] = max(lo[k], gain)
                elif gain < hi[k]:
                    hi[k], hunt[k] = gain, metrics
                nxt[k] = _next_gain(lo[k], hi[k])
                if runs[k] >= VERIFY_PASSES:
                    nxt[k] = None
                steady_done[k] = nxt[k] is None
            if steady_done[k]:
                nxt[k] = _next_drift_gain(tried[k], lo[k], floor_tried, k) if hold is not None else None
                if runs[k] >= 3 * VERIFY_PASSES:
                    nxt[k] = None
    out = []
    for i, p in enumerate(decisive):
        mine = [k for k in range(n) if slots[k][0] == i]
        constant = next(k for k in mine if slots[k][1])
        slope = next((k for k in mine if not slots[k][1]), None)
        k = slope if slope is not None and lo[slope] < lo[constant] else constant
        m = hunt[k]
        member = _verify_member(spec, p.side, p.mu, p.force, 1.0)
        model_mu = member.mu is None
        speed = member.sliding_speed * spec.wheel.diameter_new / (2.0 * spec.disc.friction_radius)
        verified = VerifiedPoint(
            p.side,
            p.mu,
            p.force,
            lo[k],
            hi[k],
            p.gain_max,
            float(m["oscillation_amplitude"]) if m else 0.0,
            float(m["oscillation_frequency"]) if m else 0.0,
            bool(m["oscillation_sustained"]) if m else False,
            sum(runs[j] for j in mine),
            "state-dependent" if model_mu else "constant",
            float(speed) if model_mu else math.nan,
            gain_max_slope=lo[slope] if slope is not None else math.nan,
            gain_max_constant=lo[constant],
            decided_by="mu's slope" if k == slope else "constant mu",
            gain_onset=min(onset[j] for j in mine)
            if any(math.isfinite(onset[j]) for j in mine)
            else math.nan,
        )
        if hold is not None:
            verified = _with_hold(verified, [(lo[j], tried[j]) for j in mine], hold)
        out.append(verified)
    return out


def _next_gain(lo: float, hi: float) -> float | None:
    """The next gain of a bracket [lo passes, hi fails]: step down from a failure, up from a
    pass, then bisect geometrically to :data:`VERIFY_RESOLUTION`; None when done."""
    if lo == 0.0:
        return hi / VERIFY_STEP if hi > 1e-9 else None
    if math.isinf(hi):
        return lo * VERIFY_STEP if lo < 1.0 else None
    if hi / lo > VERIFY_RESOLUTION:
        return math.sqrt(lo * hi)
    return None


def _drift_bracket(tried: list[tuple[float, bool, dict[str, Any]]], cap: float) -> tuple[float, float]:
    """(largest gain passing the drift test below the least failing one, least failing) among the
    gains tried up to ``cap`` (the steady bound: above it the loop hunts)."""
    fails = [g for g, ok, _ in tried if not ok and g <= cap]
    hi = min(fails, default=math.inf)
    lo = max((g for g, ok, _ in tried if ok and g < hi and g <= cap), default=0.0)
    return lo, hi


def _next_drift_gain(
    tried: list[tuple[float, bool, dict[str, Any]]], cap: float, floor_tried: list[bool], k: int
) -> float | None:
    """The next gain of the drift bracket of slot ``k`` (see :func:`verified_bounds`)."""
    if cap <= 0.0:
        return None
    lo, hi = _drift_bracket(tried, cap)
    if math.isinf(hi):
        return None  # passes up to the steady bound: the steady test decides
    if lo == 0.0:
        if floor_tried[k]:
            return None
        floor_tried[k] = True
        return DRIFT_FLOOR * min(g for g, _, _ in tried)
    return math.sqrt(lo * hi) if hi / lo > VERIFY_RESOLUTION else None


def _with_hold(
    v: VerifiedPoint, slots: list[tuple[float, list[tuple[float, bool, dict[str, Any]]]]], hold: HoldTest
) -> VerifiedPoint:
    """The point with its drift test: over each of its slots (mu's slope, mu held constant) the
    drift bracket below that slot's steady bound; the lower bound over the stop is reported."""
    best: tuple[float, float, float, str, list[tuple[float, bool, dict[str, Any]]]] | None = None
    for steady, tried in slots:
        lo_d, hi_d = _drift_bracket(tried, steady)
        bound = min(steady, lo_d) if math.isfinite(hi_d) else steady
        by = "drift" if math.isfinite(hi_d) and lo_d < steady else "steady"
        if best is None or bound < best[0]:
            best = (bound, lo_d if math.isfinite(hi_d) else steady, hi_d, by, tried)
    assert best is not None
    bound, lo_d, hi_d, by, tried = best
    if by == "drift":  # the failure above the bound: the drift, or the hunting in the hold
        failing = [m for g, ok, m in tried if g == hi_d and not ok]
        by = (hold.failed_by(failing[0]) or "drift") if failing else by
    at = [t for t in tried if t[0] == bound] or sorted(tried, key=lambda t: t[0])[:1]
    gain, _, metrics = at[0]
    _, rate, allowed = hold.judge(metrics)
    return dataclasses.replace(
        v,
        gain_max_drift=lo_d,
        gain_drift_fails=hi_d,
        gain_max_hold=bound,
        hold_decided_by=by,
        drift_rate=rate if rate is not None else math.nan,
        drift_allowed=allowed,
        drift_gain=gain,
        stroke_reserve=float(metrics["stroke_reserve"]),
    )


def _schedule_factor(spec: Spec, mu: float) -> float:
    """Gain applied at mu per configured gain: 1 for a fixed gain, mu_ref / mu_hat for the schedule
    (mu_hat = mu clipped to the estimate's limits)."""
    c = spec.controller
    if c.type != "scheduled" or c.mu_ref is None:
        return 1.0
    return c.mu_ref / min(max(float(mu), c.estimate_min), c.estimate_max)


def _per_reference_gain(spec: Spec, point: OperatingPoint) -> OperatingPoint:
    """A point's gain bounds in units of the configured gain (K at mu_ref for a schedule)."""
    f = _schedule_factor(spec, point.mu)
    if f == 1.0:
        return point
    return dataclasses.replace(
        point,
        gain_min=point.gain_min / f,
        gain_max=point.gain_max / f,
        gain_min_paper=point.gain_min_paper / f,
    )


def build_up_rate(params: BrakeParameters, mu: float, force: float) -> float:
    """Self-energisation growth rate with the valve wide open, [1/s]: the open-loop pole of the
    reduced model at full opening ([NOTES] 3, "full" dp); 0 where the brake does not self-energise."""
    point = analyse_point(params, "forward", mu, force, 1.0, 1.0)
    return point.pole if point is not None else 0.0


def _linear_screen(
    spec: Spec, k: float, forces: np.ndarray, mus: np.ndarray, centre: float
) -> tuple[list[OperatingPoint], int, float]:
    """The reduced model's gain bounds at every equilibrium of the envelope (each side, mu and
    force): the points that self-energise, how many do not, and the highest build-up growth rate."""
    points, skipped, growth = [], 0, 0.0
    for side in _sides(spec):
        params = from_spec(spec, reference=0.0, direction=side, mu=float(mus[0]), gain=k)
        for mu in mus:
            for force in forces:
                point = analyse_point(
                    params, side, float(mu), float(force), centre, k * _schedule_factor(spec, mu)
                )
                growth = max(growth, build_up_rate(params, float(mu), float(force)))
                if point is None:
                    skipped += 1
                    continue
                points.append(_per_reference_gain(spec, point))
    return points, skipped, growth


def _decisive_points(
    spec: Spec, k: float, forces: np.ndarray, lo: float, hi: float, centre: float, design_force: float
) -> list[OperatingPoint]:
    """At each side and each of :data:`VERIFY_MU_POINTS` friction coefficients, the point nearest
    one of the :data:`VERIFY_FORCES` levels whose linear upper bound is lowest: where the bound is
    verified on the nonlinear model."""
    decisive = []
    levels = [float(f) * design_force for f in VERIFY_FORCES]
    for side in _sides(spec):
        params = from_spec(spec, reference=0.0, direction=side, mu=lo, gain=k)
        for mu in np.linspace(lo, hi, VERIFY_MU_POINTS):
            at = [
                _per_reference_gain(spec, q)
                for q in (analyse_point(params, side, float(mu), float(f), centre, k) for f in forces)
                if q
            ]
            candidates = [min(at, key=lambda p: abs(p.force - f)) for f in levels] if at else []
            if candidates:
                decisive.append(min(candidates, key=lambda p: p.gain_max_binding))
    return decisive


def _seal_sensitivity(spec: Spec, point: OperatingPoint, nominal: VerifiedPoint) -> dict[float, float]:
    """The verified upper bound at the worst point with the seal friction (breakaway and Coulomb
    force of both cylinders) scaled by each of :data:`SEAL_FACTORS`, the factors verified together
    (one batch a pass, from the nominal bound)."""
    seal = next(v for v in UNCERTAIN_VALUES if v.name == "seal friction")
    variants = [_parameter_changes(spec, _with_value(spec, seal, f), point) for f in SEAL_FACTORS]
    bounds = verified_bounds(
        spec, [point] * len(SEAL_FACTORS), variants, start=[nominal.gain_max] * len(SEAL_FACTORS)
    )
    return {factor: v.gain_max for factor, v in zip(SEAL_FACTORS, bounds, strict=True)}


def uncertain_values(spec: Spec) -> list[UncertainValue]:
    """The uncertain values of ``spec`` (:data:`UNCERTAIN_VALUES`), with the fitted values of the
    loop over their 95 % intervals where the spec's [calibration] gives them."""
    from sehb_cli.units import parse_quantity

    out = list(UNCERTAIN_VALUES)
    fitted = ((spec.calibration or {}).get("parameters") or {}) if isinstance(spec.calibration, dict) else {}
    for name, si in FITTED_LOOP_VALUES.items():
        entry = fitted.get(name)
        if not isinstance(entry, dict) or "ci95" not in entry:
            continue
        low, high = (parse_quantity(v, si) for v in entry["ci95"])
        out.append(
            UncertainValue(
                name, "fitted", low, high, si, "fitted to Fig. 10: its 95 % interval ([calibration])"
            )
        )
    return out


def _with_value(spec: Spec, value: UncertainValue, end: float) -> Spec:
    """``spec`` with the uncertain value at ``end`` (a factor on each field where
    ``value.factor``, else the field's value: :meth:`UncertainValue.ends`)."""
    updates: dict[str, dict[str, float]] = {}
    for target in value.targets:
        section, key = target.split(".")
        current = getattr(getattr(spec, section), key)
        updates.setdefault(section, {})[key] = current * end if value.factor else end
    return spec.model_copy(
        update={sec: getattr(spec, sec).model_copy(update=keys) for sec, keys in updates.items()}
    )


def _parameter_changes(spec: Spec, variant: Spec, point: OperatingPoint) -> dict[str, Any]:
    """The model parameters in which ``variant`` differs from ``spec`` at ``point``."""
    base = from_spec(spec, reference=point.force, direction=point.side, mu=point.mu, gain=1.0)
    other = from_spec(variant, reference=point.force, direction=point.side, mu=point.mu, gain=1.0)
    changes = {}
    for f in dataclasses.fields(base):
        a, b = getattr(base, f.name), getattr(other, f.name)
        if isinstance(a, (int, float)) and isinstance(b, (int, float)) and a != b:
            changes[f.name] = b
    return changes


def robustness(
    spec: Spec, point: OperatingPoint, nominal: VerifiedPoint, hold: HoldTest | None
) -> list[dict[str, Any]]:
    """The verified bound at ``point`` with each uncertain value (:func:`uncertain_values`) at
    each end of its range, one at a time, all ends one batch a pass (the search starts at the
    nominal bound): rows {field, kind, low, high, unit, reason, gain_max_low, gain_max_high,
    gain_max_hold_low, gain_max_hold_high}, the values that move the bound most first."""
    values = uncertain_values(spec)
    ends = [(v, e) for v in values for e in v.ends(spec)]
    variants = [_parameter_changes(spec, _with_value(spec, v, e), point) for v, e in ends]
    bounds = verified_bounds(
        spec, [point] * len(ends), variants, hold=hold, start=[nominal.gain_max] * len(ends)
    )
    rows = []
    for i, v in enumerate(values):
        lo, hi = bounds[2 * i], bounds[2 * i + 1]
        low, high = v.ends(spec)
        rows.append(
            {
                "field": v.name,
                "kind": v.kind,
                "low": low,
                "high": high,
                "unit": v.unit,
                "reason": v.reason,
                "gain_max_low": lo.gain_max,
                "gain_max_high": hi.gain_max,
                "gain_max_hold_low": lo.gain_max_hold,
                "gain_max_hold_high": hi.gain_max_hold,
                "runs": lo.runs + hi.runs,
            }
        )
    ref = nominal.gain_max

    def moves(row: dict[str, Any]) -> float:
        ends_ = [row["gain_max_low"], row["gain_max_high"]]
        return max(abs(math.log(k / ref)) if k > 0 and ref > 0 else math.inf for k in ends_)

    return sorted(rows, key=moves, reverse=True)


def _verification_notices(
    verified: list[VerifiedPoint], worst: VerifiedPoint, seal_sensitivity: dict[float, float]
) -> list[str]:
    notices = []
    if worst.gain_max > 0 and seal_sensitivity:
        notices.append(
            "seal friction (breakaway and Coulomb force of both cylinders) at the worst case: "
            + ", ".join(
                f"x{f:g} gives K_max {k:.3g} 1/N ({k / worst.gain_max:.2f})"
                for f, k in seal_sensitivity.items()
            )
        )
    ratios = [v.ratio for v in verified if math.isfinite(v.ratio)]
    if ratios:
        notices.append(
            f"the linear screen's K_max is {min(ratios):.2f} to {max(ratios):.2f} times the verified one "
            f"({len(verified)} points, {sum(v.runs for v in verified)} nonlinear runs of "
            f"{VERIFY_T_END:g} s)"
        )
    return notices


def _hold_notices(
    verified: list[VerifiedPoint], leak_free: list[VerifiedPoint], hold: HoldTest, leakage: float
) -> list[str]:
    """What the drift test found: its horizon, the point that set the bound over the stop and the
    test that did; where no gain passes, the leak's drift and hold time, and the leak-free bound."""
    judged = [v for v in verified if not math.isnan(v.gain_max_hold)]
    if not judged:
        return []
    worst = min(judged, key=_hold_order)
    horizon = (
        f"the drift measured over the last {VERIFY_T_END * 0.25:g} s of each {VERIFY_T_END:g} s run, "
        f"extrapolated over the longest stop, {hold.horizon:.1f} s ({hold.speed * 3.6:.0f} km/h at "
        f"{hold.deceleration:.2f} m/s^2), within the stroke reserve less "
        f"{hold.min_reserve * 100:g} % of the stroke (requirements.min_stroke_reserve); hold hunting "
        f"test: the stop's own, under {verdicts.OSCILLATION_THRESHOLD * 100:g} % peak-to-peak in every "
        f"{verdicts.HUNTING_WINDOW:g} s window from {verdicts.HOLD_DELAY:g} s after the force reaches 90 % "
        "to the end of the run"
    )
    out = [f"tests over the stop: {horizon}"]
    if worst.gain_max_hold > 0:
        out.append(
            f"over the stop the bound is {worst.gain_max_hold:.3g} 1/N, set by the {worst.hold_decided_by} "
            f"test at {_point_words(worst)} (drift {worst.drift_rate * 1e3:+.2f} mm/s there, "
            f"{worst.drift_allowed * 1e3:.2f} mm/s allowed)"
        )
        return out
    rate = worst.drift_rate
    held = f", which lasts {worst.stroke_reserve / rate:.1f} s at that drift (hold time)" if rate > 0 else ""
    out.append(
        f"no gain holds the brake over the stop at {_point_words(worst)}: the bound over the stop does "
        f"not exist at valve.leakage {leakage * LEAKAGE_UNIT:.3g} l/(min*bar) per edge; at "
        f"{worst.drift_gain:.3g} 1/N (the lowest gain tried) the piston drifts {rate * 1e3:+.2f} mm/s "
        f"({worst.drift_allowed * 1e3:.2f} mm/s allowed), {worst.stroke_reserve * 1e3:.1f} mm of stroke "
        f"left at the end of the {VERIFY_T_END:g} s step{held}"
    )
    if leak_free:
        lf = min(leak_free, key=_hold_order)
        out.append(
            f"leak-free (valve.leakage = 0) the bound over the stop is {lf.gain_max_hold:.3g} 1/N, set by "
            f"the {lf.hold_decided_by} test at {_point_words(lf)} (steady test alone: "
            f"{min(v.gain_max for v in leak_free):.3g} 1/N)"
        )
    return out


def _hold_order(v: VerifiedPoint) -> tuple[float, float]:
    """The order of points by their bound over the stop; among equal bounds (0 where no gain passes)
    the shortest hold first: the stroke left over the drift."""
    rate = v.drift_rate if math.isfinite(v.drift_rate) else 0.0
    return (v.gain_max_hold, v.stroke_reserve / rate if rate > 0 else math.inf)


def _point_words(v: VerifiedPoint) -> str:
    return f"mu {v.mu:.3f}, {v.force:,.0f} N, {v.side}"


def _model_notices(growth: float, centre: float, leakage: float = 0.0) -> list[str]:
    """What the screen assumes: the build-up's growth rate (no equilibrium) and the valve's centre."""
    return [
        f"build-up (valve saturated, force growing): self-energisation growth rate up to {growth:.1f} 1/s "
        f"(time constant {1e3 / growth:.0f} ms); not an equilibrium, so no gain bound"
        if growth > 0
        else "build-up: the brake does not self-energise with the valve wide open",
        "linear screen: reduced model of [PTMC07] Fig. 2 at the closed-loop equilibria, the valve as a "
        "second-order system; "
        + (
            f"underlap {centre:g}: every edge open at the centre, V_Qdp > 0, lower bound Eq. 18"
            if centre > 0
            else f"zero or positive overlap, but each edge leaks (valve.leakage {leakage * LEAKAGE_UNIT:.3g} "
            "l/(min*bar)): "
            "with the valve centred the pole G_L (kappa - 2) / C_H, lower bound Eq. 18 with the leakage"
            if leakage > 0
            else "zero or positive overlap: the valve rests closed, V_Qdp = 0, no lower bound"
        ),
    ]


def _verify(
    spec: Spec,
    decisive: list[OperatingPoint],
    hold: HoldTest,
    seal: bool,
    robust: bool,
    say: Callable[[str], None],
) -> tuple[list[VerifiedPoint], list[VerifiedPoint], list[dict[str, Any]], dict[float, float]]:
    """The verification stage of :func:`check`: the bounds at the decisive points with the drift
    test, the leak-free bounds where the leak fails every gain, the ranges of the uncertain values
    (``robust``) or the seal friction's alone (``seal``) at the worst point. Returns (verified,
    leak-free, robustness rows, seal sensitivity)."""
    verified = verified_bounds(spec, decisive, hold=hold)
    worst = min(verified, key=lambda v: v.gain_max)
    leak_free: list[VerifiedPoint] = []
    if spec.valve.leakage > 0 and min(v.gain_max_hold for v in verified) <= 0:
        say("leak-free: the worst points again (the leak fails every gain)")
        worst_each = [
            min((i for i, v in enumerate(verified) if v.side == side), key=lambda i: verified[i].gain_max)
            for side in dict.fromkeys(v.side for v in verified)
        ]
        leak_free = verified_bounds(
            spec,
            [decisive[i] for i in worst_each],
            hold=hold,
            start=[verified[i].gain_max for i in worst_each],
            valve_leakage=0.0,
        )
    key = (worst.side, worst.mu, worst.force)
    at = next(p for p in decisive if (p.side, p.mu, p.force) == key)
    rows: list[dict[str, Any]] = []
    seal_sensitivity: dict[float, float] = {}
    if robust:
        say("the worst case over the uncertain values' ranges")
        # the drift test over the ranges only where it passes somewhere at the nominal values
        rows = robustness(spec, at, worst, hold if worst.gain_max_hold > 0 else None)
        seal_row = next(r for r in rows if r["field"] == "seal friction")
        seal_sensitivity = {
            SEAL_FACTORS[0]: seal_row["gain_max_low"],
            SEAL_FACTORS[1]: seal_row["gain_max_high"],
        }
    elif seal:
        say("the worst case at half and double the seal friction")
        seal_sensitivity = _seal_sensitivity(spec, at, worst)
    return verified, leak_free, rows, seal_sensitivity


def check(
    spec: Spec | Design,
    gain: float | None = None,
    numerical: bool = True,
    seal: bool = True,
    progress: Callable[[str], None] | None = None,
    robust: bool = False,
) -> StabilityResult:
    """The stable gain interval [K_min, K_max] over the whole operating envelope.

    The linear screen runs at every equilibrium of the envelope; with ``numerical`` (the default)
    the upper bound is verified on the nonlinear model at the decisive points
    (:func:`verified_bounds`) and the verified interval is the one reported and judged; with ``seal``
    the worst case is verified again at half and double the seal friction, and with ``robust``
    (``sehb check-stability``) at each end of every uncertain value's range (:func:`robustness`,
    which includes the seal friction's). Every verified point is judged by the drift test over the
    longest stop as well (:class:`HoldTest`); where no gain passes it with the valve's leakage, the
    worst point of each travel direction is verified again leak-free. ``progress`` is told each
    stage as it starts."""

    def say(text: str) -> None:
        if progress is not None:
            progress(text)

    design = Design.of(spec)
    spec = design.spec
    k = spec.controller.gain if gain is None else gain
    if not (k > 0 and math.isfinite(k)):
        raise ValidityError(f"--gain: {k:g} 1/N; expected a positive gain such as '0.9e-3 1/N'")
    design_force = design.support_force
    forces = design_force * np.array(FORCE_FRACTIONS)
    lo, hi = mu_range(spec, forces)
    mus = np.linspace(lo, hi, MU_POINTS)
    sides = _sides(spec)
    centre = max(-spec.valve.overlap, 0.0)  # each edge's opening with the spool centred
    say(f"linear screen at {len(sides) * len(mus) * len(forces)} operating points")
    points, skipped, growth = _linear_screen(spec, k, forces, mus, centre)
    if not points:
        raise ValidityError(
            "no operating point of the envelope self-energises (the supporting pressure never exceeds "
            "the actuator pressure); check the sizing first"
        )
    notices = []
    if skipped:
        notices.append(
            f"{skipped} of {skipped + len(points)} operating points left out: the supporting pressure "
            "does not exceed the actuator pressure there (no self-energisation)"
        )
    worst_min = max(points, key=lambda p: p.gain_min_binding)
    worst_max = min(points, key=lambda p: p.gain_max_binding)
    verified: list[VerifiedPoint] = []
    rows: list[dict[str, Any]] = []
    leak_free: list[VerifiedPoint] = []
    hold: HoldTest | None = None
    seal_sensitivity: dict[float, float] = {}
    if numerical:
        decisive = _decisive_points(spec, k, forces, lo, hi, centre, design_force)
        say(f"the bound verified on the nonlinear model, {len(decisive)} decisive points")
        hold = HoldTest.of(spec)
        verified, leak_free, rows, seal_sensitivity = _verify(spec, decisive, hold, seal, robust, say)
        worst = min(verified, key=lambda v: v.gain_max)
        notices += _verification_notices(verified, worst, seal_sensitivity)
        notices += _hold_notices(verified, leak_free, hold, spec.valve.leakage)
    notices += _model_notices(growth, centre, spec.valve.leakage)
    gain_max_linear = worst_max.gain_max_binding
    result = StabilityResult(
        k,
        worst_min.gain_min_binding,
        max(p.gain_min_paper for p in points),
        min(v.gain_max for v in verified) if verified else gain_max_linear,
        worst_min,
        worst_max,
        points,
        (float(lo), float(hi)),
        (float(forces.min()), float(forces.max())),
        sides,
        1 if any(p.pole > 0 for p in points) else 0,
        notices,
        gain_min_analytic=max(p.gain_min for p in points),
        gain_max_analytic=min(p.gain_max for p in points),
        verified=verified,
        gain_max_linear=gain_max_linear,
        build_up_rate=growth,
        seal_sensitivity=seal_sensitivity,
        mu_required=max(
            brake.mu_required(p.gear_ratio, p.area_a, p.actuator_area_bore)
            for p in (from_spec(spec, reference=0.0, direction=side) for side in sides)
        ),
        hold=hold,
        leak_free=leak_free,
        leakage=spec.valve.leakage,
        robustness=rows,
        provenance=design.provenance,
        band=spec.requirements.settling_band,
        mu_widened=bool(lo < spec.friction.mu_min - 1e-9 or hi > spec.friction.mu_max + 1e-9),
    )
    if not result.self_energising:
        notices.insert(
            0,
            f"the brake does not self-energise below mu = {result.mu_required:.3f} (Eq. 1), and the friction "
            f"range starts at {lo:.3f}: not a working SEHB there (see the sizing's self_energisation check)",
        )
    return result


# --- numerical linearisation of the nonlinear model ----------------------------------------------


def _check_drop(params: BrakeParameters, flow: float) -> float:
    """Pressure drop at which a check valve passes ``flow`` (bisection on its smooth law)."""
    p = params
    lo, hi = p.check_cracking, p.check_cracking + p.check_opening + (flow / p.check_conductance) ** 2 + 1.0
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        q = hy.check_valve_flow(
            mid, p.check_conductance, p.check_cracking, p.check_opening, p.valve_transition
        )
        lo, hi = (mid, hi) if q < flow else (lo, mid)
    return 0.5 * (lo + hi)


def operating_state(params: BrakeParameters, point: OperatingPoint) -> np.ndarray:
    """A steady-flow state of the nonlinear model at the operating point: the valve at y0 passes
    Q = B y0 sqrt(dp) + G_L dp from the high-pressure line into the piston face, which loses
    G_L (p_BA - p_LP) through its closed edge; the loaded supporting chamber delivers what the
    high-pressure line passes (into the face, and the leak into the ring) through its check valve
    (the piston sliding at that flow over A_A), chamber B refills from the low-pressure line at the
    rate it grows, the ring drains through the meter-out edge at the pressure of its flow balance
    (:func:`_actuator_pressure`). Every pressure is then constant but for the slow low-pressure
    line, so the Jacobian describes the dynamics about this point and not a transient."""
    p = params
    g, dp = float(p.valve_leakage), point.pressure_difference
    normal = point.force * p.gear_ratio / (2 * point.mu)
    x_a = p.clearance + normal / p.total_stiffness
    spring = p.actuator_spring_force - p.actuator_spring_rate * x_a
    # the ring's pressure from the piston's force balance (that of analyse_point's flow balance)
    p_ring = (
        (point.actuator_pressure * p.actuator_area_bore - normal + spring) / p.actuator_area_ring
        if p.actuator_area_ring > 0
        else p.lp_initial
    )
    # the edges' clearance leakage: HP -> bore and HP -> ring in, bore -> LP out
    q_in = p.valve_conductance * point.opening * math.sqrt(dp) + g * dp
    q = q_in - g * (point.actuator_pressure - p.lp_initial)  # into the bore
    q_hp = q_in + g * (point.support_pressure - p_ring)  # drawn from the supporting chamber
    v_s = q_hp / p.area_a
    y = np.zeros(N_STATES)
    # out of the centre while braking: at x = 0 the smoothed preload would lock the piston (1.3e7 N/m)
    y[INDEX["x_support"]] = OPERATING_TRAVEL * p.stroke_a
    y[INDEX["v_support"]] = v_s
    y[INDEX["p_hp"]] = point.support_pressure
    y[INDEX["p_a"]] = point.support_pressure + _check_drop(p, q_hp)
    y[INDEX["p_lp"]] = p.lp_initial
    y[INDEX["p_b"]] = p.lp_initial - _check_drop(p, p.area_b * v_s)
    y[INDEX["spool"]] = point.opening
    y[INDEX["x_actuator"]] = x_a
    y[INDEX["v_actuator"]] = q / p.actuator_area_bore
    y[INDEX["p_bore"]] = point.actuator_pressure
    y[INDEX["p_ring"]] = p_ring
    # the seals sliding steadily: the LuGre bristles at z = z0 g(v) / F_s
    for z, v, f_s, f_c in (
        ("z_support", v_s, p.support_breakaway, p.support_coulomb),
        ("z_actuator", q / p.actuator_area_bore, p.actuator_breakaway, p.actuator_coulomb),
    ):
        if f_s > 0:
            g = hy.stribeck_force(v, f_s, f_c, STRIBECK_VELOCITY)
            y[INDEX[z]] = p.seal_presliding * g / f_s
    return y


REDUCED_MODEL_HOLDS = ("p_b", "p_lp", "p_ring")
"""States the reduced model of [PTMC07] Fig. 2 takes as constant: the unloaded supporting chamber,
the low-pressure line and the actuator ring (the meter-out side)."""


def numerical_poles(
    spec: Spec | Design, point: OperatingPoint, gain: float | None = None, hold: tuple[str, ...] = ()
) -> np.ndarray:
    """Eigenvalues of the finite-difference Jacobian of the nonlinear model at ``point``: open loop
    (valve held at y0) when ``gain`` is None, else closed with the P controller at that gain.
    ``hold`` names states kept at their operating values (their rows and columns removed), e.g.
    :data:`REDUCED_MODEL_HOLDS` to compare like with like with the reduced model."""
    spec = Design.of(spec).spec
    params = from_spec(
        spec,
        reference=point.force,
        direction=point.side,
        mu=point.mu,
        gain=gain,
        open_loop_opening=point.opening if gain is None else None,
    )
    if gain is not None:  # the reference that holds the valve at y0 at this force
        params = dataclasses.replace(params, reference=point.force + point.opening / gain)
    model = BrakeModel(params)
    y = operating_state(params, point)
    jac = compiled.jacobian(model.problem(events=False), 0.0, y, model.vector)
    keep = [i for i, name in enumerate(STATES) if name not in hold]
    return np.linalg.eigvals(jac[np.ix_(keep, keep)])


GAIN_GRID = 32
"""Gains per operating point in the first, log-spaced pass of :func:`numerical_bounds`."""
GAIN_REFINE = 16
"""Gains in each refining pass around an edge of the stable range."""


def _closed_loop_stable(spec: Spec, point: OperatingPoint, gains: np.ndarray) -> np.ndarray:
    """For each gain, whether the nonlinear model's closed-loop Jacobian at ``point`` is stable
    (every eigenvalue but the neutral ones, |lambda| < 1e-3 1/s, in the left half-plane)."""
    base = from_spec(spec, reference=point.force, direction=point.side, mu=point.mu)
    params = base.stack(gain=gains, reference=point.force + point.opening / gains)
    model = BrakeModel(params)
    y = operating_state(base, point)
    problem = model.problem(events=False)
    jac = np.stack([compiled.jacobian(problem, 0.0, y, row) for row in model.vector])
    eig = np.linalg.eigvals(jac)
    unstable = (eig.real > 0) & (np.abs(eig) > 1e-3)
    return np.asarray(~unstable.any(axis=1))


def numerical_bounds(spec: Spec, point: OperatingPoint) -> tuple[float, float]:
    """The stable P-gain range at ``point`` from the nonlinear model's closed-loop Jacobian, [1/N].

    A log grid of gains, all in one vectorised Jacobian call, locates the stable range; each edge
    is refined by a second and a third grid (about 0.5 % resolution). Returns (nan, 0) when no gain
    of the grid is stable."""
    top = 3.0 * max(point.gain_max, 1e-6)
    bottom = min(0.1 * point.gain_min, 1e-3 * top) if point.gain_min > 0 else 1e-4 * top
    gains = np.geomspace(bottom, top, GAIN_GRID)
    stable = _closed_loop_stable(spec, point, gains)
    if not stable.any():
        return math.nan, 0.0
    first = int(np.argmax(stable))
    last = first + int(np.argmin(stable[first:])) - 1 if not stable[first:].all() else len(gains) - 1

    def refine(lo: float, hi: float, rising: bool) -> float:
        for _ in range(2):
            grid = np.geomspace(lo, hi, GAIN_REFINE)
            ok = _closed_loop_stable(spec, point, grid)
            i = int(np.argmax(ok)) if rising else len(grid) - 1 - int(np.argmax(ok[::-1]))
            if rising:
                lo, hi = grid[max(i - 1, 0)], grid[i]
            else:
                lo, hi = grid[i], grid[min(i + 1, len(grid) - 1)]
        return float(np.sqrt(lo * hi))

    k_lo = refine(gains[first - 1], gains[first], True) if first > 0 else 0.0
    k_hi = refine(gains[last], gains[last + 1], False) if last < len(gains) - 1 else math.inf
    return k_lo, k_hi
