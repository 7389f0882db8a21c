"""Sweep engine: many runs of simulate, stop or check-stability over parameter distributions.

A variation names what varies and how: ``mu=uniform(0.3, 0.45)``, ``vehicle.mass=uniform(10 t,
13.6 t)``, ``fluid.air_content=normal(0.01, 0.003)``, ``controller.gain=grid(0.5e-3, 1e-3, 11)``.
A name is a spec field (``section.field``, in the field's units) or ``mu``, the friction
coefficient the brake meets, constant over the run. Random distributions are sampled with one
seeded generator (reproducible); grids and value lists combine as a full factorial.

The samples are cut into chunks of a fixed size; a chunk is one task, whatever runs it (this
process, local processes or a Dask cluster), and a chunk of simulate or stop runs is integrated as
one batch through the vectorised right-hand side. The chunking does not depend on the executor,
so every executor gives the same numbers. No I/O, no printing: the command layer runs the chunks
and renders the report.
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sehb_cli.errors import SehbError, SpecError, ValidityError

RUNS = ("simulate", "stop", "stability")
DISTRIBUTIONS = {
    # name: (number of parameters, description)
    "uniform": (2, "uniform(low, high)"),
    "normal": (2, "normal(mean, standard deviation)"),
    "lognormal": (2, "lognormal(median, factor): ln x normal with sigma = ln factor"),
    "triangular": (3, "triangular(low, mode, high)"),
    "grid": (3, "grid(first, last, count): evenly spaced"),
    "values": (-1, "values(a, b, ...)"),
}
RANDOM = ("uniform", "normal", "lognormal", "triangular")
MU = "mu"
"""The name of the friction coefficient the brake meets (constant over a run)."""


@dataclass(frozen=True)
class Variation:
    """One ``--vary NAME=DIST(...)``: the name, the distribution and its parameters in SI."""

    name: str
    kind: str
    args: tuple[float, ...]
    text: str

    @property
    def random(self) -> bool:
        return self.kind in RANDOM


_VARY = re.compile(r"^\s*([A-Za-z_][\w.]*)\s*=\s*([a-z]+)\s*\((.*)\)\s*$")


def field_reader(name: str, constrained: bool = True) -> Callable[[str], float]:
    """A reader of one value of ``name`` into SI: a spec field with its units and (``constrained``)
    its range, or mu. A spread (a standard deviation) is read with the units only."""
    import types
    import typing
    from typing import Annotated

    from pydantic import BeforeValidator, TypeAdapter, ValidationError

    from sehb_cli.spec import SECTIONS

    if name == MU and not constrained:
        return lambda text: _number(name, text)
    if name == MU:

        def read_mu(text: str) -> float:
            value = _number(name, text)
            if not 0 < value <= 1:
                raise SpecError(f"--vary mu: {text}; expected a friction coefficient in (0, 1]")
            return value

        return read_mu
    section, _, key = name.partition(".")
    model = SECTIONS.get(section)
    info = model.model_fields.get(key) if model is not None and key else None
    if info is None:
        raise SpecError(
            f"--vary {name}: not a spec field; expected mu or section.field such as vehicle.mass, "
            f"fluid.air_content, valve.nominal_flow, controller.gain"
        )
    annotation = info.annotation
    inner: list[Any] = []
    if typing.get_origin(annotation) in (typing.Union, types.UnionType):
        # an optional quantity, Annotated[float, unit parser] | None: its parser is inside the union
        args = [a for a in typing.get_args(annotation) if a is not type(None)]
        if len(args) == 1 and typing.get_origin(args[0]) is Annotated:
            annotation = float | None
            inner = list(args[0].__metadata__)
    if annotation not in (float, float | None):
        raise SpecError(f"--vary {name}: not a continuous quantity; expected a numeric field")
    metadata = [m for m in [*inner, *info.metadata] if constrained or isinstance(m, BeforeValidator)]
    adapter: TypeAdapter[Any] = TypeAdapter(Annotated[annotation, *metadata])  # type: ignore[valid-type, arg-type]

    def read(text: str) -> float:
        try:
            value = adapter.validate_python(text)
        except ValidationError as exc:
            first = exc.errors(include_url=False)[0]
            cause = first.get("ctx", {}).get("error")
            if first["type"] == "value_error" and isinstance(cause, SehbError):
                raise SpecError(f"--vary {name}: {cause}") from None  # our own wording, it quotes the value
            raise SpecError(f"--vary {name}: '{text}': {_range_message(name, exc)}") from None
        except SehbError as exc:
            raise SpecError(f"--vary {name}: {exc}") from None
        if value is None:
            raise SpecError(f"--vary {name}: '{text}'; expected a value")
        return float(value)

    return read


def parse_variation(text: str) -> Variation:
    """Read ``NAME=DIST(a, b, ...)``, each parameter in the units of the name (see :func:`field_reader`)."""
    match = _VARY.match(text)
    if not match:
        raise SpecError(
            f"--vary: '{text}'; expected NAME=DIST(...), for example mu=uniform(0.3, 0.45) or "
            f"vehicle.mass=grid(10 t, 13.6 t, 5)"
        )
    name, kind, inner = match.groups()
    reader = field_reader(name)

    def to_si(_: str, value: str) -> float:
        return reader(value)

    if kind not in DISTRIBUTIONS:
        raise SpecError(f"--vary {name}: '{kind}'; expected one of: {', '.join(DISTRIBUTIONS)}")
    parts = [p.strip() for p in inner.split(",")] if inner.strip() else []
    count, usage = DISTRIBUTIONS[kind]
    if (count >= 0 and len(parts) != count) or (count < 0 and not parts):
        raise SpecError(f"--vary {name}: '{kind}({inner})'; expected {usage}")
    args: tuple[float, ...]
    if kind == "grid":
        try:
            n = int(parts[2])
        except ValueError:
            n = 0
        if n < 1 or str(n) != parts[2]:
            raise SpecError(f"--vary {name}: grid count '{parts[2]}'; expected a whole number >= 1")
        args = (to_si(name, parts[0]), to_si(name, parts[1]), float(n))
    elif kind == "lognormal":
        factor = _number(name, parts[1])
        if not factor > 1:
            raise SpecError(f"--vary {name}: lognormal factor {parts[1]}; expected a number > 1")
        args = (to_si(name, parts[0]), factor)
    elif kind == "normal":
        args = (to_si(name, parts[0]), field_reader(name, constrained=False)(parts[1]))
    else:
        args = tuple(to_si(name, p) for p in parts)
    if kind == "normal" and not args[1] > 0:
        raise SpecError(f"--vary {name}: standard deviation {parts[1]}; expected a positive value")
    if kind == "uniform" and not args[1] > args[0]:
        raise SpecError(f"--vary {name}: uniform({inner}); expected low < high")
    if kind == "triangular" and not (args[0] <= args[1] <= args[2] and args[0] < args[2]):
        raise SpecError(f"--vary {name}: triangular({inner}); expected low <= mode <= high, low < high")
    return Variation(name, kind, args, text.strip())


def _number(name: str, text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise SpecError(f"--vary {name}: '{text}'; expected a plain number") from None


def draw(variations: Sequence[Variation], samples: int, seed: int) -> np.ndarray:
    """The sample matrix (n, k): random variations drawn ``samples`` times from one generator
    seeded with ``seed`` (in the order given); grids and value lists as their full factorial."""
    if not variations:
        raise SpecError("--vary: nothing varies; give at least one NAME=DIST(...)")
    names = [v.name for v in variations]
    duplicates = {n for n in names if names.count(n) > 1}
    if duplicates:
        raise SpecError(f"--vary: {', '.join(sorted(duplicates))} given more than once")
    random = [v for v in variations if v.random]
    fixed = [v for v in variations if not v.random]
    if random and fixed:
        raise SpecError(
            f"--vary {fixed[0].name}: {fixed[0].kind}(...) combines only with grids and value lists; "
            f"with random distributions use uniform(...) or values drawn at random"
        )
    if fixed:
        axes = [_levels(v) for v in fixed]
        mesh = np.meshgrid(*axes, indexing="ij")
        return np.column_stack([m.ravel() for m in mesh])
    if samples < 1:
        raise ValidityError(f"--samples: {samples}; expected a whole number >= 1")
    rng = np.random.default_rng(seed)
    columns = []
    for v in random:
        a = v.args
        if v.kind == "uniform":
            columns.append(rng.uniform(a[0], a[1], samples))
        elif v.kind == "normal":
            columns.append(rng.normal(a[0], a[1], samples))
        elif v.kind == "lognormal":
            columns.append(a[0] * np.exp(rng.normal(0.0, math.log(a[1]), samples)))
        else:
            columns.append(rng.triangular(a[0], a[1], a[2], samples))
    return np.column_stack(columns)


COST_PER_SAMPLE = {"simulate": 0.07, "stop": 0.7, "stability": 8.0}
"""Work of one sample on one core, [s]: measured on the prototype with the compiled core, 2 cores
shared with other work (200 step responses of 0.6 s in 6.7 s; 20 stops in 7 s; a stability envelope
verified on the nonlinear model in about 4 s on 2 threads), rounded up. An estimate, not a promise."""
MAX_UNASKED_TIME = 600.0
"""Longest estimated wall time of a sweep that runs without ``--yes``, [s] (10 minutes)."""


def estimated_time(run: str, samples: int, workers: int) -> float:
    """Estimated wall time of a sweep, [s]: samples times the cost of one, over the workers."""
    return samples * COST_PER_SAMPLE[run] / max(workers, 1)


def sample_count(variations: Sequence[Variation], samples: int) -> tuple[int, str]:
    """How many samples :func:`draw` makes of ``variations``, and the option that sets the
    number: ``--samples`` for random draws, ``--vary`` for grids and value lists (their full
    factorial). Counted before any is drawn, so that a sweep too long to run unasked is refused
    before its samples fill the memory."""
    if variations and not any(v.random for v in variations):
        return math.prod(int(v.args[2]) if v.kind == "grid" else len(v.args) for v in variations), "--vary"
    return samples, "--samples"


def check_cost(run: str, samples: int, workers: int, confirmed: bool, option: str = "--vary") -> None:
    """Refuse a sweep estimated above :data:`MAX_UNASKED_TIME` unless ``confirmed`` (--yes);
    ``option`` is the one that set the number of samples (:func:`sample_count`)."""
    estimate = estimated_time(run, samples, workers)
    if estimate > MAX_UNASKED_TIME and not confirmed:
        raise ValidityError(
            f"{option}: {samples:,} samples of {run} take about {duration(estimate)} on {workers} "
            f"process{'es' if workers > 1 else ''} (estimate: {COST_PER_SAMPLE[run]:g} s per sample and "
            f"core), above the {duration(MAX_UNASKED_TIME)} a sweep runs unasked; add --yes to run it, "
            "or fewer samples or grid points",
            field=option,
        )


def duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


def _levels(v: Variation) -> np.ndarray:
    if v.kind == "grid":
        return np.linspace(v.args[0], v.args[1], int(v.args[2]))
    return np.asarray(v.args, dtype=float)


# --- metrics of each run ----------------------------------------------------------------------


@dataclass(frozen=True)
class Metric:
    """A metric a sweep reports: where it comes from, its unit and which way is worse."""

    name: str
    unit: str
    worse: str  # "high" or "low"
    description: str


METRICS: dict[str, tuple[Metric, ...]] = {
    "simulate": (
        Metric("settling_time", "s", "high", "Settling time (never settled: infinite)"),
        Metric("rise_time_10_90", "s", "high", "Rise time 10-90 %"),
        Metric("overshoot", "1", "high", "Overshoot of the measured force, fraction of the step"),
        Metric("overshoot_braking", "1", "high", "Overshoot of the braking force F_brake / i_L"),
        Metric("final_deviation", "1", "high", "Largest deviation at the end of the run"),
        Metric("tail_peak_to_peak", "1", "high", "Peak-to-peak left in the tail (0: settled)"),
        Metric("steady_state_error", "1", "high", "Steady-state error, fraction of the step"),
        Metric("peak_support_pressure", "Pa", "high", "Peak supporting pressure"),
    ),
    "stop": (
        Metric("stopping_distance", "m", "high", "Stopping distance (no stop: infinite)"),
        Metric("equivalent_response_time", "s", "high", "Equivalent response time t_a + t_b / 2"),
        Metric("mean_deceleration", "m/s^2", "low", "Mean deceleration"),
        Metric("peak_adhesion_demand", "1", "high", "Peak adhesion demand"),
        Metric("energy_per_disc", "J", "high", "Energy per disc"),
        Metric("peak_power_per_disc", "W", "high", "Peak power per disc"),
        Metric("force_deviation_max", "1", "high", "Supporting-force deviation after the build-up"),
        Metric("braking_force_deviation_max", "1", "high", "Braking-force deviation after the build-up"),
    ),
    "stability": (
        Metric("gain_margin", "1", "low", "Gain margin min(K/K_min, K_max/K)"),
        Metric("gain_min", "1/N", "high", "Least stable gain K_min over the envelope"),
        Metric("gain_max", "1/N", "low", "Largest stable gain K_max over the envelope"),
    ),
}


def _missing(metric: Metric) -> float:
    """A metric never reached counts as the worst value there is."""
    return math.inf if metric.worse == "high" else -math.inf


# --- one chunk ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class Chunk:
    """One task: a run kind, the base spec (resolved), its options, and the samples of the chunk."""

    index: int
    run: str
    spec: Any
    options: Any
    names: tuple[str, ...]
    values: np.ndarray  # (m, k)
    stability_numerical: bool = True


def _range_message(name: str, exc: Any) -> str:
    """The first validation error of the field ``name``, with its plausible range when it has one."""
    from sehb_cli.spec import field_bounds, field_unit, range_text

    first = exc.errors()[0]
    bounds = field_bounds(tuple(name.split(".")))
    if first["type"] in ("greater_than", "greater_than_equal", "less_than", "less_than_equal") and bounds:
        return f"outside the plausible range {range_text(bounds, field_unit(name))}"
    return str(first["msg"]).removeprefix("Value error, ")


def check_values(variations: Sequence[Variation], values: np.ndarray) -> None:
    """Refuse, before any sample runs, a spread whose samples leave a field's plausible range (a
    normal distribution's tail, say); the cross-field rules are checked sample by sample."""
    from sehb_cli.spec import field_bounds, field_unit, range_text

    for j, v in enumerate(variations):
        column = values[:, j]
        bounds = (0.0, False, 1.0, True) if v.name == MU else field_bounds(tuple(v.name.split(".")))
        if bounds is None:
            continue
        low, low_in, high, high_in = bounds
        outside = np.zeros(len(column), dtype=bool)
        if low is not None:
            outside |= column < low if low_in else column <= low
        if high is not None:
            outside |= column > high if high_in else column >= high
        if outside.any():
            worst = column[outside][np.argmax(np.abs(column[outside] - np.median(column)))]
            unit = "1" if v.name == MU else field_unit(v.name)
            raise SpecError(
                f"--vary {v.text}: {int(outside.sum())} of {len(column)} samples leave the plausible "
                f"range {range_text(bounds, unit)} (the farthest: {worst:.4g}); narrow the spread or "
                "truncate it with grid(...) or values(...)",
                field="--vary",
            )


def _spec_with(spec: Any, names: Sequence[str], values: Iterable[float]) -> Any:
    """The spec with the named fields set (validated again; ``mu`` is not a spec field)."""
    from sehb_cli.resolved import checked_variant
    from sehb_cli.sizing import spec_to_dict
    from sehb_cli.spec import Spec

    changes = [(n, float(v)) for n, v in zip(names, values, strict=True) if n != MU]
    if not changes:
        return spec
    document = spec_to_dict(spec)
    document.pop("design", None)
    for name, value in changes:
        section, _, key = name.partition(".")
        document[section][key] = value
    from pydantic import ValidationError

    try:
        changed = Spec.model_validate(document)
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first["loc"])
        raise SpecError(f"sample {dict(changes)}: {where}: {_range_message(where, exc)}") from None
    return checked_variant(changed)  # the base is resolved: its cylinders stay those chosen


def run_chunk(chunk: Chunk) -> list[dict[str, Any]]:
    """The metrics of every sample of a chunk (one batch integration for simulate and stop)."""
    specs = [_spec_with(chunk.spec, chunk.names, row) for row in chunk.values]
    mus: list[float | None] = (
        [float(row[chunk.names.index(MU)]) for row in chunk.values]
        if MU in chunk.names
        else [None] * len(chunk.values)
    )
    if chunk.run == "simulate":
        return _simulate_chunk(chunk, specs, mus)
    if chunk.run == "stop":
        return _stop_chunk(chunk, specs, mus)
    return _stability_chunk(chunk, specs, mus)


def _groups(keys: list[Any]) -> dict[Any, list[int]]:
    groups: dict[Any, list[int]] = {}
    for i, key in enumerate(keys):
        groups.setdefault(key, []).append(i)
    return groups


def _simulate_chunk(chunk: Chunk, specs: list[Any], mus: list[float | None]) -> list[dict[str, Any]]:
    from sehb_cli import simulate
    from sehb_cli.model.parameters import batch_key, stack_members

    options = chunk.options
    member_options = [
        dataclasses.replace(options, mu=mu, friction="constant") if mu is not None else options for mu in mus
    ]
    for o in member_options:
        o.validate()
    params = [simulate.step_parameters(s, o) for s, o in zip(specs, member_options, strict=True)]
    out: list[dict[str, Any]] = [{} for _ in specs]
    for members in _groups([batch_key(p) for p in params]).values():
        batch = simulate.batch_metrics(
            [specs[i] for i in members], options, stack_members([params[i] for i in members])
        )
        for i, metrics in zip(members, batch, strict=True):
            out[i] = metrics
    return out


def _stop_chunk(chunk: Chunk, specs: list[Any], mus: list[float | None]) -> list[dict[str, Any]]:
    from sehb_cli import stop
    from sehb_cli.model.parameters import batch_key

    options = chunk.options
    setups = [
        stop.setup(s, dataclasses.replace(options, mu=mu, friction="constant") if mu is not None else options)
        for s, mu in zip(specs, mus, strict=True)
    ]
    out: list[dict[str, Any]] = [{} for _ in specs]
    for members in _groups([batch_key(s.params) for s in setups]).values():
        batch = stop.run_batch([setups[i] for i in members], options.rtol)
        for i, metrics in zip(members, batch, strict=True):
            out[i] = metrics
    return out


def _stability_chunk(chunk: Chunk, specs: list[Any], mus: list[float | None]) -> list[dict[str, Any]]:
    from sehb_cli import stability

    if any(mu is not None for mu in mus):
        raise ValidityError(
            "--vary mu: check-stability covers the friction range of the spec; vary friction.mu_min "
            "or friction.mu_max instead"
        )
    out = []
    gain = chunk.options
    for spec in specs:
        result = stability.check(spec, gain, numerical=chunk.stability_numerical)
        margin = min(result.margin_min, result.margin_max)
        out.append(
            {
                "gain_margin": margin if math.isfinite(margin) else None,
                "gain_min": result.gain_min,
                "gain_max": result.gain_max,
            }
        )
    return out


# --- the sweep and its statistics ---------------------------------------------------------------


def chunks(
    run: str,
    spec: Any,
    options: Any,
    variations: Sequence[Variation],
    values: np.ndarray,
    chunk_size: int,
    stability_numerical: bool = True,
) -> list[Chunk]:
    names = tuple(v.name for v in variations)
    return [
        Chunk(i // chunk_size, run, spec, options, names, values[i : i + chunk_size], stability_numerical)
        for i in range(0, len(values), chunk_size)
    ]


QUANTILES = (0.001, 0.01, 0.05, 0.5, 0.95, 0.99, 0.999)
"""Quantiles reported where the sample supports them: q and 1 - q need n >= 1 / min(q, 1 - q)."""


def supported_quantiles(n: int) -> tuple[float, ...]:
    return tuple(q for q in QUANTILES if n >= 1.0 / min(q, 1.0 - q) - 1e-9)


@dataclass
class MetricSummary:
    metric: Metric
    count: int
    missing: int  # samples where the metric was never reached (counted as worst)
    mean: float | None
    std: float | None
    minimum: float
    maximum: float
    quantiles: dict[str, float]
    worst: list[int]  # sample indices, worst first
    sensitivity: list[tuple[str, float]]  # (parameter, Spearman rho), strongest first

    def to_dict(self) -> dict[str, Any]:
        return {
            "metric": self.metric.name,
            "unit": self.metric.unit,
            "worse": self.metric.worse,
            "count": self.count,
            "missing": self.missing,
            "mean": self.mean,
            "std": self.std,
            "min": self.minimum,
            "max": self.maximum,
            "quantiles": self.quantiles,
            "worst_samples": self.worst,
            "sensitivity": [{"parameter": p, "spearman_rho": r} for p, r in self.sensitivity],
        }


def metric_column(rows: list[dict[str, Any]], metric: Metric) -> np.ndarray:
    """One metric over the samples; None (never reached) as the worst value (+-inf)."""
    values = []
    for row in rows:
        value = row.get(metric.name)
        if isinstance(value, bool) or value is None or (isinstance(value, float) and math.isnan(value)):
            values.append(_missing(metric))
        else:
            values.append(abs(float(value)) if metric.name == "steady_state_error" else float(value))
    return np.asarray(values, dtype=float)


def average_ranks(a: np.ndarray) -> np.ndarray:
    """Ranks 1 to n of ``a``, ties given the mean of the ranks they share (the "average" method of
    ``scipy.stats.rankdata``, tested against it; importing ``scipy.stats`` costs about 1 s)."""
    a = np.asarray(a, dtype=float)
    order = np.argsort(a, kind="mergesort")
    ordered = a[order]
    first = np.r_[True, ordered[1:] != ordered[:-1]]  # where each run of equal values starts
    starts = np.flatnonzero(first)
    ends = np.r_[starts[1:], len(a)]
    ranks = np.empty(len(a))
    ranks[order] = ((starts + ends + 1) / 2.0)[np.cumsum(first) - 1]
    return ranks


def spearman(x: np.ndarray, y: np.ndarray) -> float:
    """Spearman's rank correlation (average ranks for ties), NaN when either side is constant or
    holds a NaN."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if np.isnan(x).any() or np.isnan(y).any() or np.ptp(x) == 0 or np.all(y == y[0]):
        return math.nan
    return float(np.corrcoef(average_ranks(x), average_ranks(y))[0, 1])


def summarise(
    rows: list[dict[str, Any]], run: str, names: Sequence[str], values: np.ndarray, worst: int = 3
) -> list[MetricSummary]:
    """Quantiles, extremes, worst samples and a Spearman sensitivity ranking for every metric."""
    out = []
    n = len(rows)
    for metric in METRICS[run]:
        column = metric_column(rows, metric)
        finite = column[np.isfinite(column)]
        order = np.argsort(-column if metric.worse == "high" else column, kind="stable")
        quantiles = {
            f"{q:g}": float(np.quantile(column, q, method="inverted_cdf")) for q in supported_quantiles(n)
        }
        sensitivity = [(name, spearman(values[:, j], column)) for j, name in enumerate(names)]
        sensitivity.sort(key=lambda item: -abs(item[1]) if math.isfinite(item[1]) else 0.0)
        out.append(
            MetricSummary(
                metric,
                n,
                int(n - len(finite)),
                float(finite.mean()) if len(finite) else None,
                float(finite.std(ddof=1)) if len(finite) > 1 else None,
                float(column.min()),
                float(column.max()),
                quantiles,
                [int(i) for i in order[:worst]],
                sensitivity,
            )
        )
    return out


@dataclass
class SweepResult:
    run: str
    variations: list[Variation]
    seed: int
    values: np.ndarray  # (n, k)
    rows: list[dict[str, Any]]
    summaries: list[MetricSummary]
    executor: str
    chunk_size: int
    wall_time: float
    notices: list[str] = field(default_factory=list)

    @property
    def names(self) -> list[str]:
        return [v.name for v in self.variations]

    def units(self) -> dict[str, str]:
        """SI units of the columns of :meth:`samples_table`."""
        from sehb_cli.spec import field_unit

        units = {"sample": "1"}
        units.update({name: ("1" if name == MU else field_unit(name)) for name in self.names})
        units.update({m.name: m.unit for m in METRICS[self.run]})
        return units

    def samples_table(self) -> dict[str, np.ndarray]:
        """Every sample: the varied values, then every metric (CSV; never reached as empty)."""
        columns: dict[str, np.ndarray] = {"sample": np.arange(len(self.rows), dtype=float)}
        for j, name in enumerate(self.names):
            columns[name] = self.values[:, j]
        for metric in METRICS[self.run]:
            columns[metric.name] = np.array(
                [
                    float(r[metric.name])
                    if r.get(metric.name) is not None and not isinstance(r.get(metric.name), bool)
                    else math.nan
                    for r in self.rows
                ]
            )
        return columns

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of ``sehb sweep --json`` (a public contract)."""
        return {
            "run": self.run,
            "seed": self.seed,
            "samples": len(self.rows),
            "variations": [
                {"name": v.name, "distribution": v.kind, "args": list(v.args)} for v in self.variations
            ],
            "executor": self.executor,
            "chunk_size": self.chunk_size,
            "wall_time": self.wall_time,
            "summary": [s.to_dict() for s in self.summaries],
            "rows": [
                {"sample": i, "values": dict(zip(self.names, map(float, self.values[i]), strict=True)), **row}
                for i, row in enumerate(self.rows)
            ],
            "notices": self.notices,
        }


def collect(chunk_list: list[Chunk], results: dict[int, list[dict[str, Any]]]) -> list[dict[str, Any]]:
    """The rows of every chunk in sample order, whatever order they finished in."""
    rows: list[dict[str, Any]] = []
    for chunk in chunk_list:
        if chunk.index not in results:
            raise SehbError(f"chunk {chunk.index} has no result")
        rows.extend(results[chunk.index])
    return rows


def abandon(pool: Any) -> None:
    """Stop a process pool at once: its queued chunks cancelled, its workers terminated (a worker
    inside a compiled batch would only see an interrupt when the batch returns)."""
    import concurrent.futures.process as cfp

    processes = list((getattr(pool, "_processes", None) or {}).values())
    manager = getattr(pool, "_executor_manager_thread", None)  # before shutdown, which forgets it
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        if process.is_alive():
            process.terminate()
    for process in processes:
        process.join(timeout=1.0)
    # the pool's manager thread closes its wake-up pipe once its workers are gone; unregister the
    # pipe, so that the interpreter's exit does not write to it closed (an "Exception ignored"
    # traceback on stderr, concurrent.futures' own race). Alive or not, the manager ends by itself
    # (it waits on its workers' sentinels), and the interpreter joins it at exit.
    if manager is not None:
        manager.join(timeout=1.0)
        getattr(cfp, "_threads_wakeups", {}).pop(manager, None)


def start_worker(threads: int) -> None:
    """Initializer of a local worker process: the batch's threads limited (``jobs`` x threads
    within the cores), and SIGINT ignored. Ctrl-C signals the terminal's whole process group; the
    parent stops the workers itself (:func:`abandon`), where a worker of its own would print a
    KeyboardInterrupt traceback from wherever it was waiting. SIGTERM takes its default action
    again (a forked worker inherits the command line's handler, which is the parent's)."""
    import signal

    from sehb_cli.ode.compiled import limit_threads

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    limit_threads(threads)


def execute(
    chunk_list: list[Chunk],
    *,
    jobs: int = 1,
    scheduler: str | None = None,
    on_done: Callable[[Any], None] | None = None,
    worker: Callable[[Any], list[dict[str, Any]]] | None = None,
) -> tuple[dict[int, list[dict[str, Any]]], str]:
    """Run every chunk: here (``jobs`` 1), in ``jobs`` local processes, or on the Dask cluster at
    ``scheduler`` (the ``[distributed]`` extra). Returns the rows per chunk index and a label of
    the executor. ``on_done`` is called as each chunk finishes (for progress). ``worker`` runs one
    chunk (default :func:`run_chunk`; a module-level function of any chunk with an ``index``, as
    the train's Monte Carlo passes)."""
    work = run_chunk if worker is None else worker
    results: dict[int, list[dict[str, Any]]] = {}

    def done(chunk: Chunk, rows: list[dict[str, Any]]) -> None:
        results[chunk.index] = rows
        if on_done is not None:
            on_done(chunk)

    if scheduler is not None:
        try:
            from distributed import Client, as_completed
        except ImportError:
            raise SpecError(
                "--scheduler needs dask.distributed: install the distributed extra, "
                "pip install 'sehb[distributed]'"
            ) from None
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise SpecError(f"--scheduler: cannot connect to '{scheduler}': {exc}") from None
        futures = []
        try:
            futures = client.map(work, chunk_list, pure=False)
            by_future = dict(zip(futures, chunk_list, strict=True))
            for future in as_completed(futures):
                done(by_future[future], future.result())
            workers = len(client.scheduler_info().get("workers", {}))
        except BaseException:  # an interrupt (SIGINT): the cluster's work is withdrawn too
            client.cancel(futures)
            raise
        finally:
            client.close()
        return results, f"dask ({scheduler}, {workers} workers)"
    if jobs > 1 and len(chunk_list) > 1:
        from concurrent.futures import ProcessPoolExecutor
        from concurrent.futures import as_completed as completed

        workers = min(jobs, len(chunk_list))
        threads = max(1, (os.cpu_count() or 1) // workers)
        pool = ProcessPoolExecutor(max_workers=workers, initializer=start_worker, initargs=(threads,))
        try:
            pending = {pool.submit(work, c): c for c in chunk_list}
            for future in completed(pending):
                done(pending[future], future.result())
        except BaseException:  # an interrupt (SIGINT) or a failed chunk: stop now, not after the chunks
            abandon(pool)  # that are running (a chunk is one compiled batch: seconds to minutes)
            raise
        pool.shutdown()
        return results, f"{min(jobs, len(chunk_list))} local processes"
    for chunk in chunk_list:
        done(chunk, work(chunk))
    return results, "this process"


@dataclass(frozen=True)
class SweepRequest:
    """What to sweep (SI): the run kind, the variations as written, the samples, the runs' options."""

    run: str = "simulate"
    vary: tuple[str, ...] = ()
    samples: int = 1000
    seed: int = 0
    step: float | None = None  # simulate: the supporting-force step (None: the design force)
    t_end: float = 0.6  # simulate: simulated time after the step
    speed: float | None = None  # simulate and stop (None: max_speed)
    delay: float = 0.0  # stop: the command delay
    numerical: bool = True  # stability: verified on the nonlinear model
    chunk_size: int = 100
    jobs: int | None = None  # local processes (None: every core)
    scheduler: str | None = None  # a Dask scheduler's address
    confirmed: bool = False  # run a sweep estimated above the time limit


def _run_options(design: Any, request: SweepRequest) -> Any:
    """The options each sample's run takes (None: stability, at the spec's gain)."""
    if request.run == "simulate":
        from sehb_cli.simulate import StepOptions

        step = design.support_force if request.step is None else request.step
        options: Any = StepOptions(step=step, t_end=request.t_end, speed=request.speed)
    elif request.run == "stop":
        from sehb_cli.stop import StopOptions

        options = StopOptions(speed=request.speed, delay=request.delay, compare=False)
    else:
        return None  # the spec's gain (vary controller.gain to sweep it)
    options.validate()  # refused here, not in every worker
    return options


def run(spec: Any, request: SweepRequest, on_done: Callable[[int, int], None] | None = None) -> SweepResult:
    """The whole sweep: draw the samples, check them, cut them into chunks, run the chunks (here,
    in local processes or on a Dask cluster), collect and summarise. ``spec`` is a spec or a
    :class:`~sehb_cli.resolved.Design`. ``on_done`` is told (samples done, total) as each chunk
    finishes. An interrupt stops the workers and raises :class:`~sehb_cli.errors.Interrupted`.
    """
    import time

    from sehb_cli.errors import Interrupted, UnitError
    from sehb_cli.resolved import Design

    if request.run not in RUNS:
        raise UnitError(f"--run: '{request.run}'; expected one of: {', '.join(RUNS)}")
    design = Design.of(spec)
    variations = [parse_variation(text) for text in request.vary]
    workers = request.jobs or os.cpu_count() or 1
    if request.samples >= 1:  # fewer: refused by draw, with its own reason
        count, option = sample_count(variations, request.samples)
        check_cost(request.run, count, workers, request.confirmed, option)
    values = draw(variations, request.samples, request.seed)
    check_values(variations, values)
    options = _run_options(design, request)
    chunk_list = chunks(
        request.run, design.spec, options, variations, values, request.chunk_size, request.numerical
    )
    if workers > 1:  # compiled (or loaded) here once, where it is said, not in every worker
        from sehb_cli import simulate

        try:
            simulate.warm_up(design)
        except SehbError:
            pass  # a design a short step cannot run: the samples report it
    total, done, start = len(values), 0, time.perf_counter()
    if on_done is not None:
        on_done(0, total)

    def count(chunk: Chunk) -> None:
        nonlocal done
        done += len(chunk.values)
        if on_done is not None:
            on_done(done, total)

    try:
        results, executor = execute(chunk_list, jobs=workers, scheduler=request.scheduler, on_done=count)
    except KeyboardInterrupt:
        raise Interrupted(
            f"sweep interrupted after {done} of {total} samples ({time.perf_counter() - start:.1f} s); "
            "nothing written"
        ) from None
    rows = collect(chunk_list, results)
    names = [v.name for v in variations]
    return SweepResult(
        request.run,
        variations,
        request.seed,
        values,
        rows,
        summarise(rows, request.run, names, values),
        executor,
        request.chunk_size,
        time.perf_counter() - start,
    )
