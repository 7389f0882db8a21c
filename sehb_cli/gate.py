"""Design gate: every requirement of one design, from sizing, stability and step responses.

``evaluate(spec)`` runs the sizing checks, the self-energisation margin, the stability of the
configured gain over the envelope, the step response at each commanded force, the whole stop from
max speed (its distance and its hold, :mod:`sehb_cli.verdicts`), when the spec states
``[requirements.faults]`` its single failures (:mod:`sehb_cli.faults`), and, when it states a
``[duty]``, its thermal duty (:mod:`sehb_cli.duty`, with the spec's own fade law), and returns
one :class:`Requirement` each. No I/O, no printing: the command layer loads the specs, runs designs
in parallel and writes the reports.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from sehb_cli import simulate, stability
from sehb_cli.errors import Interrupted, SehbError, SpecError
from sehb_cli.resolved import Design
from sehb_cli.sizing import Check
from sehb_cli.spec import Spec


@dataclass(frozen=True)
class Requirement(Check):
    """A :class:`~sehb_cli.sizing.Check` of one design, with the group it belongs to in the report.

    ``known_failure`` is the reason the spec gives (``requirements.known_failures``) when the design
    is known to fail this requirement. Like a strict expected failure in a test suite, such a
    requirement is accepted while it fails, and fails the gate once it passes, so that the list in
    the spec stays true.
    """

    group: str = ""
    known_failure: str = ""

    @property
    def accepted(self) -> bool:
        """Whether the gate accepts this requirement: passed, or failed as the spec says it does."""
        return self.passed != bool(self.known_failure)

    @property
    def stale(self) -> bool:
        """A known failure that now passes."""
        return self.passed and bool(self.known_failure)

    @classmethod
    def from_check(cls, group: str, check: Check, prefix: str = "") -> Requirement:
        fields = dataclasses.asdict(check)
        fields["name"] = prefix + check.name
        return cls(**fields, group=group)


@dataclass
class DesignResult:
    """The gate's verdict on one spec file; ``error`` is set when the spec could not be checked."""

    source: str
    requirements: list[Requirement] = field(default_factory=list)
    error: str | None = None
    error_code: int = 0
    wall_time: float = 0.0

    @property
    def invalid(self) -> bool:
        return self.error is not None

    @property
    def passed(self) -> bool:
        return not self.invalid and all(r.accepted for r in self.requirements)

    @property
    def failed(self) -> list[Requirement]:
        """The requirements that fail the gate (including known failures that now pass)."""
        return [r for r in self.requirements if not r.accepted]

    @property
    def known(self) -> list[Requirement]:
        """The known failures that still fail, as the spec says."""
        return [r for r in self.requirements if r.known_failure and not r.passed]

    def to_dict(self) -> dict[str, Any]:
        return {
            "source": self.source,
            "passed": self.passed,
            "invalid": self.invalid,
            "error": self.error,
            "known_failures": [r.name for r in self.known],
            "wall_time": self.wall_time,
            "requirements": [dataclasses.asdict(r) for r in self.requirements],
        }


def _mark_known(result: DesignResult, known: dict[str, str]) -> None:
    """Attach the spec's reasons to the requirements it names; an unknown name is a spec error."""
    names = {r.name for r in result.requirements}
    unknown = sorted(set(known) - names)
    if unknown:
        raise SpecError(
            f"requirements.known_failures: {', '.join(unknown)} is not a requirement of this design; "
            f"expected one of: {', '.join(sorted(names))}"
        )
    result.requirements = [
        dataclasses.replace(r, known_failure=known[r.name]) if r.name in known else r
        for r in result.requirements
    ]


GROUPS = ("sizing", "self-energisation", "stability", "step response", "stop", "faults", "thermal", "train")


def evaluate(spec: Spec | Design, source: str = "") -> DesignResult:
    """Every requirement of one design (an error of a later stage is recorded, not raised)."""
    start = time.perf_counter()
    result = DesignResult(source)
    try:
        design = Design.of(spec)
        spec, sized = design.spec, design.sizing
        req = spec.requirements
        result.requirements += [Requirement.from_check("sizing", c) for c in sized.checks]
        se_checks = [c for c in sized.checks if c.name.startswith("self_energisation")]
        se_margin = min(c.margin for c in se_checks)
        result.requirements.append(
            Requirement.from_check(
                "self-energisation",
                Check.of(
                    "self_energisation_margin",
                    se_margin,
                    ">=",
                    req.min_self_energisation_margin,
                    "1",
                    "Self-energisation margin mu_min / mu_required",
                    "Eq. 1",
                ),
            )
        )
        if spec.valve.kind == "2/2 switching":  # an on/off loop has no gain interval: its limit cycle
            from sehb_cli import limit_cycle

            result.requirements.append(Requirement.from_check("stability", limit_cycle.gate_check(design)))
        else:
            stab = stability.check(design)
            gain_margin = min(stab.margin_min, stab.margin_max)
            result.requirements.append(
                Requirement.from_check(
                    "stability",
                    Check.of(
                        "gain_margin",
                        gain_margin if math.isfinite(gain_margin) else 1e12,
                        ">=",
                        req.min_gain_margin,
                        "1",
                        "Gain margin over the envelope, min(K/K_min, K_max/K)",
                        "check-stability",
                        hint=f"controller.gain <= {stab.gain_max / req.min_gain_margin:.3g} 1/N "
                        f"(verified K_max {stab.gain_max:.3g} over min_gain_margin "
                        f"{req.min_gain_margin:g}), or sehb tune",
                    ),
                )
            )
            if not math.isnan(stab.gain_max_hold):  # the bound over the longest stop (its drift, its hold)
                hold = stab.gain_max_hold
                hold_margin = min(stab.margin_min, stab.margin_max_hold)
                hint = (
                    f"controller.gain <= {hold / req.min_gain_margin:.3g} 1/N (the bound over the stop "
                    f"{hold:.3g}, set by the {stab.decided_by} test, over min_gain_margin "
                    f"{req.min_gain_margin:g})"
                    if hold > 0
                    else "no gain holds over the stop: valve.leakage lower, a larger "
                    'support_cylinder.chamber_volume, or [valve] kind = "2/2 switching" '
                    "(sehb check-stability)"
                )
                result.requirements.append(
                    Requirement.from_check(
                        "stability",
                        Check.of(
                            "gain_margin_hold",
                            hold_margin if math.isfinite(hold_margin) else 1e12,
                            ">=",
                            req.min_gain_margin,
                            "1",
                            f"Gain margin over the stop ({stab.hold.horizon:.1f} s), min(K/K_min, K_hold/K)",
                            "check-stability",
                            hint=hint,
                        ),
                    )
                )
        steps = req.steps if req.steps else [sized.value("support_force")]
        for force in steps:
            # the spec's own friction, and the top of its friction band, where the loop gain and the
            # pressure peak when the accumulator goes on block are highest
            for suffix, options in (
                ("", simulate.StepOptions(step=force)),
                ("_mu_max", simulate.StepOptions(step=force, mu=spec.friction.mu_max, friction="constant")),
            ):
                response = simulate.step_response(design, options)
                prefix = f"step_{force:.0f}N{suffix}."
                result.requirements += [
                    Requirement.from_check("step response", c, prefix) for c in response.checks
                ]
        # the whole stop from max speed at the spec's friction: its distance and its hold
        from sehb_cli import stop

        stopped = stop.stop(design, stop.StopOptions(compare=False))
        result.requirements += [Requirement.from_check("stop", c, "stop.") for c in stopped.checks]
        if req.faults is not None:  # the single failures (sehb faults), only where the spec asks
            from sehb_cli import faults

            table = faults.table(design)
            result.requirements += [Requirement.from_check("faults", c, "faults.") for c in table.checks]
        if spec.duty is not None:
            from sehb_cli import duty

            thermal = duty.duty(design, duty.DutyOptions(fade="spec"))
            result.requirements += [Requirement.from_check("thermal", c) for c in thermal.checks]
        _mark_known(result, req.known_failures)
    except SehbError as error:
        result.error, result.error_code = str(error), int(error.exit_code)
    result.wall_time = time.perf_counter() - start
    return result


def is_train_file(path: Any) -> bool:
    """Whether ``path`` is a train file (a top-level ``[train]`` table) rather than a vehicle spec."""
    from sehb_cli.io import read_toml
    from sehb_cli.train_spec import is_train

    try:
        return is_train(read_toml(path))
    except SehbError:
        return False  # read again, and reported, as a vehicle spec


def evaluate_train(path: Any) -> DesignResult:
    """The requirements of a train file (:mod:`sehb_cli.train`), as one design of the gate."""
    from sehb_cli import train, train_spec

    start = time.perf_counter()
    result = DesignResult(str(path))
    try:
        spec = train_spec.load(path)
        run = train.run(spec, base=path.parent, source=str(path))
        result.requirements = [Requirement.from_check("train", c) for c in run.checks]
        if not result.requirements:
            raise SpecError(
                f"{path}: [requirements]: a train file in the gate states at least one requirement "
                "(stopping_distance, max_adhesion_demand, deceleration_min or deceleration_max)"
            )
    except SehbError as error:
        result.error, result.error_code = str(error), int(error.exit_code)
    result.wall_time = time.perf_counter() - start
    return result


def evaluate_file(path: str) -> DesignResult:
    """Gate one spec or train file; its failure is recorded, not raised (a module-level function, so
    that worker processes can run it)."""
    from pathlib import Path

    from sehb_cli import io
    from sehb_cli.errors import unexpected

    try:
        if is_train_file(Path(path)):  # a top-level [train] table: the train's requirements
            return evaluate_train(Path(path))
        loaded = io.load_spec(Path(path))
        return evaluate(loaded.spec, path)
    except SehbError as error:
        return DesignResult(path, error=str(error), error_code=int(error.exit_code))
    except Exception as exc:  # noqa: BLE001 - one design's failure does not hide the others
        failure = unexpected(exc)
        return DesignResult(path, error=f"{path}: {failure}", error_code=int(failure.exit_code))


def evaluate_many(
    paths: list[str],
    jobs: int = 1,
    on_start: Callable[[str], None] | None = None,
    on_done: Callable[[int, DesignResult], None] | None = None,
) -> list[DesignResult]:
    """Gate every file, in order: one after the other, or in ``jobs`` processes (the compiled core
    loaded here first, so that the workers load it and do not compile it silently). ``on_start``
    is told each path as it starts (one at a time only), ``on_done`` (count done, result) as each
    ends. An interrupt (SIGINT) stops the workers at once and raises
    :class:`~sehb_cli.errors.Interrupted`, saying how many designs were done."""
    import time

    start = time.perf_counter()
    results: list[DesignResult] = []
    try:
        _evaluate_into(results, paths, jobs, on_start, on_done)
    except KeyboardInterrupt:
        raise Interrupted(
            f"check interrupted after {len(results)} of {len(paths)} designs "
            f"({time.perf_counter() - start:.1f} s); no report written"
        ) from None
    return results


def _evaluate_into(
    results: list[DesignResult],
    paths: list[str],
    jobs: int,
    on_start: Callable[[str], None] | None,
    on_done: Callable[[int, DesignResult], None] | None,
) -> None:
    import os

    def done(result: DesignResult) -> None:
        results.append(result)
        if on_done is not None:
            on_done(len(results), result)

    if jobs > 1 and len(paths) > 1:
        from concurrent.futures import ProcessPoolExecutor

        from sehb_cli import io
        from sehb_cli.sweep import abandon, start_worker

        simulate.warm_up(io.load_spec().spec)  # the built-in prototype
        threads = max(1, (os.cpu_count() or 1) // jobs)
        pool = ProcessPoolExecutor(max_workers=jobs, initializer=start_worker, initargs=(threads,))
        try:
            for result in pool.map(evaluate_file, paths):
                done(result)
        except BaseException:  # an interrupt (SIGINT): stop now, not after the designs being checked
            abandon(pool)
            raise
        pool.shutdown()
        return
    for path in paths:
        if on_start is not None:
            on_start(path)
        done(evaluate_file(path))


def summary(results: list[DesignResult]) -> dict[str, Any]:
    """The JSON document of ``sehb check --json`` (a public contract), without its error part."""
    return {
        "designs": [r.to_dict() for r in results],
        "passed": all(r.passed for r in results),
        "summary": {
            "designs": len(results),
            "passed": sum(r.passed for r in results),
            "invalid": sum(r.invalid for r in results),
        },
    }
