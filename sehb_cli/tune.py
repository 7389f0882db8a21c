"""Tune engine: the force controller for given hardware ([PTMC07] Sec. 5, beyond the paper).

``tune(spec)`` finds, on the nonlinear model and by the definitions of ``check-stability`` and
``simulate``, two controllers and compares them:

* a fixed P gain: the verified upper bound K_max over the envelope (the onset of hunting, see
  :func:`sehb_cli.stability.check`) and a performance lower bound K_perf, the least gain whose step
  at every decisive point and at the steps of ``sehb check`` is steady and within the settling time;
  the gain chosen is their geometric mean, which gives equal margins both ways
  (K / K_perf = K_max / K), or the largest gain found steady in time where that is lower, or
  K_max / 1.25 where no gain searched (K_max / 40 to K_max / 1.1) settles in time;
* a gain scheduled on the friction coefficient estimated from the measured pressures,
  K(mu_hat) = K_ref mu_ref / mu_hat (see :mod:`sehb_cli.model.core`): the loop gain grows with mu
  (G = 2 mu A_BA / i_L), so the schedule holds it and the verified range of K_ref is wider. mu_ref
  is the envelope's lowest mu, where the scheduled gain is the largest.

Both are compared at mu_min, mid-range, mu_max and with the state-dependent model (settling time,
overshoot of the braking force, peak pressure), and by the spread of the stopping distance over
those friction cases. No I/O, no printing.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sehb_cli import simulate, stability
from sehb_cli.errors import PreconditionError, ValidityError
from sehb_cli.model.parameters import stack_members
from sehb_cli.resolved import Design
from sehb_cli.spec import Spec

DEFAULT_SETTLING_TIME = 0.5
"""Settling time a tuned controller must meet where the spec states none, [s]."""
PERF_PASSES = 3
"""Bisection passes refining the performance bound inside its grid interval (within about 8 %)."""
COMPARE_T_END = 1.0
"""Length of the comparison step responses, [s]."""
PERF_SEARCH = (40.0, 1.1)
"""K_perf is searched from K_max / 40 to K_max / 1.1 (a geometric grid, then bisection), [-]."""
NONE_IN_TIME_MARGIN = 1.25
"""The gain chosen where no gain searched settles in time: K_max / 1.25, a 25 % margin below the
onset of hunting, [-]."""


@dataclass
class Candidate:
    """One tuned controller with its verified range and its behaviour (SI; gains in 1/N)."""

    label: str
    controller: dict[str, Any]
    gain: float
    gain_perf: float
    gain_max: float
    stability: Any
    cases: list[dict[str, Any]] = field(default_factory=list)
    stop_distances: dict[str, float | None] = field(default_factory=dict)
    not_in_time: list[str] = field(default_factory=list)
    """The cases that settled in time at no gain searched (where K_perf is none)."""

    @property
    def perf_search(self) -> tuple[float, float]:
        """The gains K_perf was searched over, [1/N]: K_max / 40 to K_max / 1.1."""
        return self.gain_max / PERF_SEARCH[0], self.gain_max / PERF_SEARCH[1]

    @property
    def margin_low(self) -> float:
        """K / K_perf: how far above the least gain that settles in time."""
        return self.gain / self.gain_perf if self.gain_perf > 0 else math.inf

    @property
    def margin_high(self) -> float:
        """K_max / K: how far below the onset of hunting."""
        return self.gain_max / self.gain if self.gain > 0 else math.inf

    @property
    def range_ratio(self) -> float:
        """K_max / K_perf: the width of the usable gain range."""
        return self.gain_max / self.gain_perf if self.gain_perf > 0 else math.inf

    @property
    def feasible(self) -> bool:
        return bool(self.gain_perf < self.gain_max)

    @property
    def stop_spread(self) -> float | None:
        values = [v for v in self.stop_distances.values() if v is not None]
        if len(values) < len(self.stop_distances) or not values:
            return None
        return (max(values) - min(values)) / min(values)

    def to_dict(self) -> dict[str, Any]:
        return {
            "label": self.label,
            "controller": self.controller,
            "gain": self.gain,
            "gain_perf": self.gain_perf,
            "gain_max": self.gain_max,
            "margin_low": self.margin_low,
            "margin_high": self.margin_high,
            "range_ratio": self.range_ratio,
            "feasible": self.feasible,
            "cases": self.cases,
            "stop_distances": self.stop_distances,
            "stop_spread": self.stop_spread,
        }


@dataclass
class TuneResult:
    """Both controllers, the one recommended, and the spec with it."""

    spec: Spec
    settling_time: float
    candidates: list[Candidate]
    chosen: Candidate
    tuned_spec: Spec
    notices: list[str]
    tuned: Design | None = None
    """The design with the tuned controller (its cylinders those of ``spec``)."""

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of ``sehb tune --json`` (a public contract)."""
        return {
            "settling_time": self.settling_time,
            "candidates": [c.to_dict() for c in self.candidates],
            "chosen": self.chosen.label,
            "controller": self.chosen.controller,
            "notices": self.notices,
        }


def with_controller(spec: Spec, controller: dict[str, Any]) -> Spec:
    """The spec with its [controller] replaced (validated as a spec section)."""
    data = spec.model_dump()
    data["controller"] = controller
    return Spec.model_validate(data)


def _decisive(spec: Spec | Design, result: Any) -> list[tuple[str, float, float]]:
    return [(v.side, v.mu, v.force) for v in result.verified]


def gate_steps(spec: Spec | Design) -> list[float]:
    """The step forces ``sehb check`` simulates: requirements.steps, else the design force."""
    design = Design.of(spec)
    steps = design.spec.requirements.steps
    return list(steps) if steps else [design.support_force]


LAST_SLOW: list[str] = []
"""The cases that settled in time at no gain of the last performance_range call (tune's notice)."""
PERF_GRID = 8
"""Gains tried at once between upper / 40 and upper / 1.1 (:data:`PERF_SEARCH`, geometric), before
refining K_perf."""


def performance_range(
    spec: Spec | Design, points: list[tuple[str, float, float]], upper: float, settle: float
) -> tuple[float, float]:
    """The gains (configured units) whose steps are steady and settle within ``settle``: at every
    decisive point (constant or model mu, as verified) and at the steps of ``sehb check`` (the spec's
    friction model and mu_max), each a run of ``simulate``'s default length, as the gate runs them.

    Returns (K_perf, K_good): the least such gain, refined by bisection, and the largest of a
    geometric grid below ``upper`` (near the onset of hunting a step decays too slowly to be steady
    within the run). (inf, 0) where none is."""
    options = simulate.StepOptions(step=1.0)
    design = Design.of(spec)
    spec = design.spec
    steps = gate_steps(design)

    def members(gain: float) -> list[Any]:
        out = [stability._verify_member(spec, side, mu, force, gain) for side, mu, force in points]
        opts = simulate.StepOptions(step=1.0, gain=gain)
        top = dataclasses.replace(opts, mu=spec.friction.mu_max, friction="constant")
        for f in steps:  # the gate's steps: the spec's friction and the top of its band
            out.append(simulate.step_parameters(spec, dataclasses.replace(opts, step=f)))
            out.append(simulate.step_parameters(spec, dataclasses.replace(top, step=f)))
        return out

    labels = [f"{side} travel, mu {mu:.3f}, {force:,.0f} N" for side, mu, force in points]
    for f in steps:
        labels += [f"the gate's step {f:,.0f} N", f"the gate's step {f:,.0f} N at mu_max"]

    def good(gains: list[float]) -> list[bool]:
        batch = [m for g in gains for m in members(g)]
        rows = simulate.batch_metrics([spec] * len(batch), options, stack_members(batch))
        k = len(rows) // len(gains)
        verdicts = []
        for i in range(len(gains)):
            fine = [
                bool(r["steady"] and r["settling_time"] is not None and r["settling_time"] <= settle)
                for r in rows[i * k : (i + 1) * k]
            ]
            slow = [label for label, ok in zip(labels, fine, strict=True) if not ok]
            tried[0] += 1
            # the cases that fail at every gain tried: what no gain fixes
            LAST_SLOW[:] = slow if tried[0] == 1 else [c for c in LAST_SLOW if c in slow]
            verdicts.append(all(fine))
        return verdicts

    LAST_SLOW.clear()
    tried = [0]
    grid = [float(g) for g in np.geomspace(upper / PERF_SEARCH[0], upper / PERF_SEARCH[1], PERF_GRID)]
    ok = good(grid)
    if not any(ok):
        return math.inf, 0.0
    first = ok.index(True)
    k_good = grid[len(ok) - 1 - ok[::-1].index(True)]
    if first == 0:
        return grid[0], k_good
    lo, hi = grid[first - 1], grid[first]
    for _ in range(PERF_PASSES):
        mid = math.sqrt(lo * hi)
        lo, hi = (lo, mid) if good([mid])[0] else (mid, hi)
    return hi, k_good


def _compare(design: Design, candidate: Candidate) -> None:
    """Step responses at mu_min, mid, mu_max and the state-dependent model; stops over the same."""
    from sehb_cli import stop as stop_engine

    tuned = design.with_spec(with_controller(design.spec, candidate.controller))
    force = tuned.support_force
    fr = tuned.spec.friction
    cases: list[tuple[str, float | None]] = [
        ("mu_min", fr.mu_min),
        ("mid", 0.5 * (fr.mu_min + fr.mu_max)),
        ("mu_max", fr.mu_max),
    ]
    if fr.model == "state-dependent":
        cases.append(("state-dependent", None))
    for label, mu in cases:
        options = simulate.StepOptions(
            step=force,
            t_end=COMPARE_T_END,
            mu=mu,
            friction="constant" if mu is not None else "state-dependent",
        )
        m = simulate.step_response(tuned, options).metrics
        candidate.cases.append(
            {
                "case": label,
                "mu": mu,
                "steady": m["steady"],
                "settling_time": m["settling_time"],
                "overshoot_braking": m["overshoot_braking"],
                "overshoot": m["overshoot"],
                "peak_support_pressure": m["peak_support_pressure"],
                "tail_peak_to_peak": m["tail_peak_to_peak"],
            }
        )
    setups = [
        stop_engine.setup(
            tuned,
            stop_engine.StopOptions(
                mu=mu, friction="constant" if mu is not None else "state-dependent", compare=False
            ),
        )
        for _, mu in cases
    ]
    for (label, _), metrics in zip(cases, stop_engine.run_batch(setups), strict=True):
        candidate.stop_distances[label] = metrics["stopping_distance"]


SIDE_LABELS = {"self_energisation_annulus": "the annulus", "self_energisation_bore": "the bore side"}


def check_self_energising(spec: Spec | Design) -> None:
    """Refuse to tune a brake that does not self-energise at ``friction.mu_min`` on a side it loads
    ([PTMC07] Eq. 1, the sizing's self_energisation checks): no gain holds the force there, so
    the search would only report that nothing settles."""
    design = Design.of(spec)
    spec = design.spec
    failing = [c for c in design.sizing.checks if c.name.startswith("self_energisation_") and not c.passed]
    if not failing:
        return
    worst = max(failing, key=lambda c: c.value)
    sides = ", ".join(f"{c.value:.3f} with {SIDE_LABELS[c.name]}" for c in failing)
    raise PreconditionError(
        f"friction.mu_min: {spec.friction.mu_min:g} is below the self-energisation precondition "
        f"mu_min >= mu_required ([PTMC07] Eq. 1: {sides} carrying the force); no gain can hold the force "
        f"there, so there is nothing to tune. Change the hardware first: {worst.hint}",
        field="friction.mu_min",
    )


def refuse_switching(spec: Spec) -> None:
    """ValidityError for four 2/2 seat valves: tune searches a gain, and their three-level law has
    none; it names what chooses the law's deadband and hysteresis instead."""
    if spec.valve.kind == "2/2 switching":
        raise ValidityError(
            "valve.kind: '2/2 switching': sehb tune searches the gain of the 4/3 valve's P controller, "
            "and the seat valves' switching law has none; sehb design chooses the law (deadband and "
            "hysteresis of [controller], ranked on the stop and verified by the gate: leave "
            "[controller] switching_law, deadband and hysteresis out of the spec), sehb check-stability "
            "finds the deadband that removes the limit cycle; or use kind '4/3 proportional'",
            field="valve.kind",
        )


def tune(
    spec: Spec | Design,
    compare: bool = True,
    kinds: tuple[str, ...] = ("P", "scheduled"),
    progress: Callable[[str], None] | None = None,
) -> TuneResult:
    """The fixed P gain and the gain schedule for the spec's hardware, compared (see the module);
    ``progress`` is told each stage as it starts."""

    def say(text: str) -> None:
        if progress is not None:
            progress(text)

    design = Design.of(spec)
    spec = design.spec
    refuse_switching(spec)
    check_self_energising(design)
    settle = spec.requirements.settling_time or DEFAULT_SETTLING_TIME
    notices = []
    if spec.requirements.settling_time is None:
        notices.append(f"no requirements.settling_time: tuned for {settle:g} s")
    candidates = []
    slow_cases: dict[str, list[str]] = {}
    lo_mu = stability.mu_range(spec, np.array([1.0]))[0]
    fixed = {"type": "P", "gain": spec.controller.gain}
    scheduled = {
        "type": "scheduled",
        "gain": spec.controller.gain,
        "mu_ref": round(float(lo_mu), 3),
        "estimate_min": spec.controller.estimate_min,
        "estimate_max": spec.controller.estimate_max,
        "estimate_filter": spec.controller.estimate_filter,
    }
    options = (("fixed P gain", fixed), ("scheduled gain K mu_ref / mu_hat", scheduled))
    for label, controller in [o for o in options if o[1]["type"] in kinds]:
        trial = design.with_spec(with_controller(spec, controller))
        short = label.split(" K")[0]
        say(f"{short}: the onset of hunting on the nonlinear model")
        result = stability.check(trial, seal=False)
        points = _decisive(trial, result)
        upper = result.gain_max
        if not (upper > 0 and math.isfinite(upper)):
            raise ValidityError(
                f"{label}: no gain settles anywhere in the envelope; check the hardware first"
            )
        hold = result.gain_max_hold  # the bound over the stop: the drift and the hold's hunting
        if hold > 0 and hold < upper:
            upper = hold
        elif hold == 0 and not any("holds the brake over the stop" in n for n in notices):
            notices.append(
                "no gain holds the brake over the stop (sehb check-stability: the piston drifts onto its "
                "end stop); tuned on the steady bound alone: the hardware needs changing "
                '(valve.leakage, support_cylinder.chamber_volume, or [valve] kind = "2/2 switching")'
            )
        say(f"{short}: the least gain that settles within {settle:g} s")
        perf, k_good = performance_range(trial, points, upper, settle)
        slow_cases[label] = list(LAST_SLOW)
        gain = min(math.sqrt(perf * upper), k_good) if math.isfinite(perf) else upper / NONE_IN_TIME_MARGIN
        tuned_controller = dict(controller, gain=float(f"{gain:.3g}"))
        candidate = Candidate(label, tuned_controller, tuned_controller["gain"], perf, upper, result)
        candidate.not_in_time = slow_cases[label] if not math.isfinite(perf) else []
        if compare:
            say(f"{short}: steps and stops over mu")
            _compare(design, candidate)
        candidates.append(candidate)
    feasible = [c for c in candidates if c.feasible] or candidates
    chosen = max(feasible, key=lambda c: c.range_ratio)
    if not chosen.feasible:
        slow = slow_cases.get(chosen.label, [])
        where = f" (not in time: {'; '.join(slow[:3])})" if slow else ""
        notices.append(
            f"no gain both settles within {settle:g} s and stays below the onset of hunting{where}: the "
            "hardware needs changing (a faster valve, another gear ratio or cylinder; see sehb design), "
            "or requirements.settling_time longer"
        )
    tuned = design.with_spec(with_controller(spec, chosen.controller))
    return TuneResult(spec, settle, candidates, chosen, tuned.spec, notices, tuned)


def tuned_output(result: TuneResult, raw: dict[str, Any], source: str = "") -> dict[str, Any]:
    """``sehb tune -o``: the user's spec (as read, ``raw``) with the tuned [controller], its known
    failures less those the tuned design now meets (the gate run on it, as ``source``)."""
    from sehb_cli import gate

    checked = gate.evaluate(result.tuned or result.tuned_spec, source)
    still = {r.name: r.known_failure for r in checked.requirements if not r.passed}
    return tuned_document(result, raw, still)


def tuned_document(result: TuneResult, raw: dict[str, Any], known: dict[str, str]) -> dict[str, Any]:
    """The user's spec (as read, ``raw``) with the tuned [controller], and its known failures less
    those now met (``known``: the ones that still fail)."""
    out = {section: dict(values) if isinstance(values, dict) else values for section, values in raw.items()}
    out["controller"] = dict(result.chosen.controller)
    req = dict(out.get("requirements", {}))
    if "known_failures" in req:
        kept = {name: reason for name, reason in req["known_failures"].items() if name in known}
        if kept:
            req["known_failures"] = kept
        else:
            req.pop("known_failures")
        out["requirements"] = req
    return out
