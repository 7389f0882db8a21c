"""The switching loop's limit cycle over the operating envelope ([valve] kind '2/2 switching').

A loop of on/off valves has no gain bound in the linear sense (:mod:`sehb_cli.stability` finds
the P gain's interval for the 4/3 valve); what it may have is a limit cycle: the force swinging
about its reference as the valves switch on and off. ``check(spec)`` runs the nonlinear step
response (:func:`sehb_cli.simulate.step_response`, the seat valves switched by their law at
events) at each point of the envelope the 4/3 valve's bound is verified at (every loaded side,
:data:`sehb_cli.stability.VERIFY_MU_POINTS` friction coefficients over the range met in service,
the force levels :data:`sehb_cli.stability.VERIFY_FORCES` of the design supporting force), for
:data:`sehb_cli.stability.VERIFY_T_END`, and reports in the run's tail (its last quarter) the
force's peak-to-peak (the cycle's amplitude is half of it) and its frequency, and the valves'
switchings there. A point has no limit cycle when the tail is steady by the one definition of
:func:`sehb_cli.simulate.response_metrics` (in the band, peak-to-peak below
:data:`sehb_cli.simulate.OSCILLATION_THRESHOLD`, off the end stops).

For the three-level law, ``deadbands`` verifies which deadband removes the cycle at every point:
from the spec's deadband down the ladder while every point stays steady, or up it until every
point is (the smallest steady one of those tried). No I/O, no printing.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from sehb_cli import simulate
from sehb_cli.errors import ValidityError
from sehb_cli.resolved import Design
from sehb_cli.spec import Spec
from sehb_cli.stability import VERIFY_FORCES, VERIFY_MU_POINTS, VERIFY_T_END, mu_range

DEADBANDS = (0.01, 0.02, 0.03, 0.05, 0.08)
"""Deadbands of the three-level law tried, as fractions of the reference [-]."""


@dataclass(frozen=True)
class CyclePoint:
    """The tail of one run: side, mu [-], force [N], the force's peak-to-peak as a fraction of the
    force [-] (the cycle's amplitude is half of it), its frequency [Hz] (None: none found), the
    switchings in the tail and whether the tail is steady."""

    side: str
    mu: float
    force: float
    peak_to_peak: float
    frequency: float | None
    tail_switchings: int
    switchings: int
    steady: bool

    @property
    def amplitude(self) -> float:
        """Half the peak-to-peak, as a fraction of the force [-]."""
        return 0.5 * self.peak_to_peak


@dataclass
class LimitCycleResult:
    """The limit cycle at every point of the envelope, and the deadband that removes it."""

    law: str
    deadband: float | None
    points: list[CyclePoint]
    horizon: float
    deadband_points: dict[float, bool]
    notices: list[str]

    @property
    def passed(self) -> bool:
        return all(p.steady for p in self.points)

    @property
    def worst(self) -> CyclePoint:
        return max(self.points, key=lambda p: p.peak_to_peak)

    @property
    def removing_deadband(self) -> float | None:
        """The smallest deadband tried at which every point is steady (None: none tried, or none)."""
        good = [d for d, ok in sorted(self.deadband_points.items()) if ok]
        return good[0] if good else None

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of ``sehb check-stability --json`` for a switching design."""
        return {
            "valve_kind": "2/2 switching",
            "switching_law": self.law,
            "deadband": self.deadband,
            "horizon": self.horizon,
            "stable": self.passed,
            "limit_cycle": [{**dataclasses.asdict(p), "amplitude": p.amplitude} for p in self.points],
            "deadbands_tried": {f"{d:g}": ok for d, ok in sorted(self.deadband_points.items())},
            "deadband_removing_limit_cycle": self.removing_deadband,
            "notices": self.notices,
        }


def _sides(spec: Spec) -> tuple[str, ...]:
    """The loaded sides of the envelope (as :mod:`sehb_cli.stability` takes them)."""
    if spec.support_cylinder.rod_ends == "double" or spec.vehicle.travel != "both":
        return ("forward",)
    return ("forward", "reverse")


def envelope(design: Design) -> list[tuple[str, float, float]]:
    """(side, mu, force [N]) of every point the cycle is judged at."""
    spec = design.spec
    forces = design.support_force * np.array(VERIFY_FORCES)
    lo, hi = mu_range(spec, forces)
    mus = np.linspace(lo, hi, VERIFY_MU_POINTS)
    return [(side, float(mu), float(force)) for side in _sides(spec) for mu in mus for force in forces]


def _point(spec: Spec, side: str, mu: float, force: float, horizon: float) -> CyclePoint:
    options = simulate.StepOptions(
        step=force,
        t_end=horizon,
        mu=mu,
        friction="constant",
        direction=side,  # type: ignore[arg-type]
    )
    response = simulate.step_response(spec, options)
    m = response.metrics
    t_tail = horizon * (1.0 - simulate.TAIL_FRACTION)
    opening = response.signals["opening"]
    tail = response.t >= t_tail
    # the valves' switchings in the tail: changes of their net opening between rest states
    steps = np.abs(np.diff(np.round(opening[tail], 3)))
    frequency = m.get("oscillation_frequency") or None  # 0: no oscillation found
    return CyclePoint(
        side,
        mu,
        force,
        float(m["tail_peak_to_peak"]),
        None if frequency is None else float(frequency),
        int(np.count_nonzero(steps > 0.25)),
        int(sum((response.switchings or {}).values())),
        bool(m["steady"]),
    )


def check(
    spec: Spec | Design,
    deadbands: Sequence[float] | None = None,
    horizon: float = VERIFY_T_END,
    progress: Callable[[str], None] | None = None,
) -> LimitCycleResult:
    """The limit cycle at every point of the envelope for a switching design, and (three-level
    law, ``deadbands`` not empty) which of ``deadbands`` removes it everywhere (default
    :data:`DEADBANDS`; an empty sequence tries none)."""
    design = Design.of(spec)
    spec = design.spec
    if spec.valve.kind != "2/2 switching":
        raise ValidityError(
            "valve.kind: the limit cycle is the switching valves' verdict; this spec's valve is "
            f"'{spec.valve.kind}' (its gain interval: sehb check-stability)",
            field="valve.kind",
        )
    law = spec.controller.switching_law
    points = envelope(design)
    if progress is not None:
        progress(f"limit cycle at {len(points)} operating points, {horizon:g} s each")
    results = [_point(spec, side, mu, force, horizon) for side, mu, force in points]
    tried: dict[float, bool] = {}
    notices = []
    if law == "three-level":
        own = spec.controller.deadband
        tried[own] = all(p.steady for p in results)
        ladder = sorted(set(DEADBANDS if deadbands is None else deadbands) - {own})
        # from the spec's deadband: down while the cycle stays away, or up until it goes
        order = [d for d in reversed(ladder) if d < own] if tried[own] else [d for d in ladder if d > own]
        for d in order:
            hysteresis = min(spec.controller.hysteresis, d)
            variant = spec.model_copy(
                update={
                    "controller": spec.controller.model_copy(update={"deadband": d, "hysteresis": hysteresis})
                }
            )
            if progress is not None:
                progress(f"deadband {d:g} at {len(points)} points")
            tried[d] = all(_point(variant, side, mu, force, horizon).steady for side, mu, force in points)
            if tried[d] != tried[own]:
                break
        if len(tried) > 1:
            notices.append(
                "deadbands tried with hysteresis min(hysteresis, deadband): "
                + ", ".join(f"{d:g} {'steady' if ok else 'cycles'}" for d, ok in sorted(tried.items()))
            )
    else:
        notices.append(
            "pwm law: the cycle is judged at its pwm_frequency, pwm_deadband and the controller's gain"
        )
    deadband = spec.controller.deadband if law == "three-level" else None
    return LimitCycleResult(law, deadband, results, horizon, tried, notices)


def gate_check(design: Design) -> Any:
    """The gate's stability verdict of a switching design: the largest peak-to-peak in the tail
    over the envelope against the steady definition (no deadband search)."""
    from sehb_cli.sizing import Check

    result = check(design, deadbands=())
    worst = result.worst
    law = result.law
    hint = (
        "widen [controller] deadband (sehb check-stability finds the one that removes it)"
        if law == "three-level"
        else "widen [controller] pwm_deadband, or lower gain or pwm_frequency, or faster valves "
        "([valve] seat_*)"
    )
    cycling = [p for p in result.points if not p.steady]
    return Check.of(
        "limit_cycle",
        len(cycling),
        "<=",
        0,
        "1",
        f"Points of the envelope without a steady tail ({law} law, {len(result.points)} points, "
        f"{result.horizon:g} s each; worst peak-to-peak {worst.peak_to_peak * 100:.2f} % at {worst.side}, "
        f"mu {worst.mu:.2f}, {worst.force:,.0f} N)",
        "check-stability (limit cycle)",
        hint=hint if cycling else "",
    )
