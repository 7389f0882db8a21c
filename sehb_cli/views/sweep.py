"""The report of ``sehb sweep``: quantiles, worst samples and the sensitivity ranking."""

from __future__ import annotations

import math

from rich.console import Console
from rich.table import Table
from rich.text import Text

from sehb_cli.views.common import compact_table, notes

"""Sweep metrics that are fractions of the step or of the force: shown in %."""


SWEEP_DISPLAY = {
    # SI unit: (factor, display unit)
    "s": (1e-3, "ms"),
    "Pa": (1e5, "bar"),
    "J": (1e6, "MJ"),
    "W": (1e3, "kW"),
    "kg": (1e3, "t"),
    "m**3/s": (1.0 / 60000.0, "l/min"),
    "1/N": (1e-3, "1/kN"),
}


PERCENT_METRICS = (
    "overshoot",
    "overshoot_braking",
    "final_deviation",
    "tail_peak_to_peak",
    "steady_state_error",
    "force_deviation_max",
    "braking_force_deviation_max",
)


def _sweep_scale(unit: str, name: str = "") -> tuple[float, str]:
    if name in PERCENT_METRICS:
        return 0.01, "%"
    return SWEEP_DISPLAY.get(unit, (1.0, "" if unit == "1" else unit))


def _sweep_number(value: float, unit: str, name: str = "") -> str:
    if not math.isfinite(value):
        return "never" if value > 0 else "-inf"
    return f"{value / _sweep_scale(unit, name)[0]:.4g}"


def _sweep_value(value: float, unit: str, name: str = "") -> str:
    shown = _sweep_scale(unit, name)[1]
    number = _sweep_number(value, unit, name)
    return number if not math.isfinite(value) else f"{number} {shown}".rstrip()


def _chunking(n: int, size: int) -> str:
    """How the samples were split: "one chunk", or "5 chunks of 100" (the last may be smaller)."""
    count = -(-n // size)
    return "one chunk" if count <= 1 else f"{count} chunks of {size}"


def render_sweep(console: Console, result, source: str) -> None:
    """The report of ``sehb sweep``: statistics of every metric, the drivers, the worst samples."""
    from sehb_cli.spec import field_unit

    n = len(result.rows)
    console.print(Text.assemble(("SEHB sweep", "bold"), f"  {source}"))
    console.print(
        f"{n} samples of {result.run}, seed {result.seed}: "
        + "; ".join(v.text for v in result.variations)
        + f". Ran on {result.executor} in {_chunking(n, result.chunk_size)}, {result.wall_time:.1f} s "
        f"({n / max(result.wall_time, 1e-9):.1f} samples/s)."
    )
    tails = (0.05, 0.01, 0.001)
    shown_tails = [
        q for q in tails if f"{q:g}" in (result.summaries[0].quantiles if result.summaries else {})
    ]
    labels = ["best", "median", *[f"worst\n{q * 100:g} %" for q in shown_tails], "worst", "mean"]
    show_missing = any(summary.missing for summary in result.summaries)
    if show_missing:
        labels.append("never")
    rows = []
    for summary in result.summaries:
        unit, name = summary.metric.unit, summary.metric.name
        high = summary.metric.worse == "high"
        best, worst_value = (summary.minimum, summary.maximum) if high else (summary.maximum, summary.minimum)
        tail_values = [summary.quantiles[f"{(1 - q if high else q):g}"] for q in shown_tails]
        cells = [
            _sweep_number(best, unit, name),
            _sweep_number(summary.quantiles.get("0.5", summary.minimum), unit, name),  # 1 sample: itself
            *(_sweep_number(v, unit, name) for v in tail_values),
            _sweep_number(worst_value, unit, name),
            _sweep_number(summary.mean, unit, name) if summary.mean is not None else "-",
        ]
        if show_missing:
            cells.append(str(summary.missing) if summary.missing else "")
        rows.append((name, _sweep_scale(unit, name)[1], cells))
    # numbers never cut: a header wraps ("worst / 0.1 %"), a long metric name folds
    table = compact_table("Metrics over the samples")
    table.add_column("metric", style="bold", overflow="fold", min_width=min(max(len(r[0]) for r in rows), 12))
    table.add_column("unit", no_wrap=True)
    for k, label in enumerate(labels):
        widest = max([len(cells[k]) for _, _, cells in rows] + [len(line) for line in label.splitlines()])
        table.add_column(label, justify="right", min_width=widest, max_width=widest)
    for name, unit_label, cells in rows:
        table.add_row(name, Text(unit_label), *cells)
    console.print(table)
    console.print(
        Text(
            "worst x %: the quantile beyond which the worst x % of the samples lie (shown where the "
            "sample supports it); never: samples where the metric was not reached, counted as worst",
            style="dim",
        )
    )
    drivers = Table(
        title="Sensitivity (Spearman rank correlation with each varied parameter, strongest first)",
        title_justify="left",
        show_edge=False,
        pad_edge=False,
    )
    drivers.add_column("metric", style="bold", no_wrap=True)
    drivers.add_column("ranking", no_wrap=False)
    for summary in result.summaries:
        ranking = ", ".join(
            f"{p} {rho:+.2f}" if math.isfinite(rho) else f"{p} -" for p, rho in summary.sensitivity
        )
        drivers.add_row(summary.metric.name, Text(ranking))
    console.print(drivers)
    worst = Table(title="Worst samples", title_justify="left", show_edge=False, pad_edge=False)
    worst.add_column("metric", style="bold", no_wrap=True)
    worst.add_column("worse", no_wrap=True)
    worst.add_column("sample", justify="right", no_wrap=True)
    worst.add_column("value", justify="right", no_wrap=True)
    worst.add_column("parameters", no_wrap=False)
    units = {name: ("1" if name == "mu" else field_unit(name)) for name in result.names}
    for summary in result.summaries:
        i = summary.worst[0]
        from sehb_cli.sweep import metric_column

        value = float(metric_column([result.rows[i]], summary.metric)[0])
        parameters = ", ".join(
            f"{name} = {_sweep_value(float(result.values[i, j]), units[name])}"
            for j, name in enumerate(result.names)
        )
        worst.add_row(
            summary.metric.name,
            summary.metric.worse,
            str(i),
            _sweep_value(value, summary.metric.unit, summary.metric.name),
            Text(parameters),
        )
    console.print(worst)
    notes(console, result.notices)
