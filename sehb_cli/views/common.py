"""What every report shares: engineering units, check tables, verdicts, the terminal plot."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

from rich import box
from rich.console import Console
from rich.table import Table
from rich.text import Text

from sehb_cli.sizing import Check

# SI unit -> (factor from SI, engineering unit)
ENGINEERING: dict[str, tuple[float, str]] = {
    "N": (1e3, "kN"),
    "Pa": (1e5, "bar"),
    "m": (1e-3, "mm"),
    "m^2": (1e-4, "cm^2"),
    "m^3": (1e-6, "ml"),
    "m^3/s": (1e-3 / 60.0, "l/min"),
    "m^3/(s Pa)": (1e-3 / 60.0 / 1e5, "l/(min*bar)"),
    "N/m": (1e6, "kN/mm"),
    "J": (1e6, "MJ"),
    "W": (1e3, "kW"),
    "m/s": (1.0, "m/s"),
    "m/s^2": (1.0, "m/s^2"),
    "1": (1.0, ""),
}


# quantities read in another unit than their SI unit's usual one
OVERRIDES: dict[str, tuple[float, str]] = {
    "braking_distance": (1.0, "m"),
    "stopping_distance": (1.0, "m"),
    "pad_pressure_max": (1e6, "N/mm^2"),
    "pad_pressure_min": (1e6, "N/mm^2"),
    "retardation_force": (1.0, "N"),
    "friction_force": (1.0, "N"),
    "friction_force_worn": (1.0, "N"),
    "support_force": (1.0, "N"),
    "normal_force_max": (1.0, "N"),
    "normal_force_min": (1.0, "N"),
    "actuator_pressure_force": (1.0, "N"),
    "actuator_spring_force_required": (1.0, "N"),
    "actuator_spring_force_printed": (1.0, "N"),
    "actuator_spring": (1.0, "N"),
    "support_chamber_volume": (1e-6, "ml"),
    "end_stop": (1.0, "N"),  # a contact force of tens of N against a step of kN
    "hold_end_stop": (1.0, "N"),
}


GROUPS = (
    ("requirements", "Requirements"),
    ("forces", "Forces"),
    ("hydraulics", "Hydraulics"),
    ("mechanics", "Mechanics"),
    ("chain", "Hydraulic chain (sized from the stiffness chain)"),
)


PERCENT_OF_STEP = {
    "settles",
    "no_oscillation",
    "braking_force",
    "hold_force",
    "hold_hunting",
    "stroke_reserve",
}
"""Checks whose value and limit are fractions of the step or the stroke (unit "1" in JSON): shown in %."""


def engineering(value: float, unit: str, name: str = "") -> tuple[str, str]:
    """A value in SI as (number text, engineering unit) for a report. ``name`` is a quantity's or
    a check's, also as the gate prefixes it ("step_6872N.end_stop"). A value never reached (None,
    as JSON writes NaN) reads "n/a"."""
    base = name.rpartition(".")[2]
    missing = value is None or value != value
    if unit == "K":  # temperatures are read in degrees Celsius (an offset, not a factor)
        return ("n/a" if missing else f"{value - 273.15:,.0f}"), "degC"
    if unit == "1" and base in PERCENT_OF_STEP:
        return ("n/a" if missing else _number(value * 100.0)), "%"
    factor, label = OVERRIDES.get(name) or OVERRIDES.get(base) or ENGINEERING.get(unit, (1.0, unit))
    return ("n/a" if missing else _number(value / factor)), label


def _number(x: float) -> str:
    if not math.isfinite(x):
        return "inf" if x > 0 else ("-inf" if x < 0 else "nan")
    if x == 0:
        return "0"
    magnitude = math.floor(math.log10(abs(x)))
    decimals = max(0, 3 - magnitude) if magnitude < 4 else 0
    return f"{x:,.{min(decimals, 6)}f}"


def checks_table(checks: Iterable[Check]) -> Table:
    """The design checks with value, limit and margin; failures in red."""
    table = Table(title="Checks", title_justify="left", show_edge=False, pad_edge=False)
    for column, justify in (
        ("check", "left"),
        ("value", "right"),
        ("", "center"),
        ("limit", "right"),
        ("unit", "left"),
        ("margin", "right"),
        ("result", "left"),
    ):
        table.add_column(column, justify=justify, no_wrap=column != "check")  # type: ignore[arg-type]
    for c in checks:
        value, unit = engineering(c.value, c.unit, c.name)
        limit, _ = engineering(c.limit, c.unit, c.name)
        if abs(c.value) <= (1e-6 if c.relation == "<=" else 1e-9) * abs(c.limit):
            value = "0"  # nothing of it (a floor of 1e-12 keeps the margin finite)
        style = "green" if c.passed else "bold red"
        table.add_row(
            c.description,
            value,
            c.relation,
            limit,
            unit,
            margin_text(c.margin),
            Text("pass" if c.passed else "FAIL", style=style),
        )
    return table


MARGIN_SHOWN_MAX = 100.0


"""Margins above this are shown as "> 100": the value is next to nothing beside its limit (an end
stop never touched), and the ratio of the two says no more than that."""


def margin_text(margin: float) -> str:
    """A check's margin for a report: two decimals, "> 100" above :data:`MARGIN_SHOWN_MAX`."""
    return f"{margin:.2f}" if margin <= MARGIN_SHOWN_MAX else f"> {MARGIN_SHOWN_MAX:g}"


def verdict(checks: Sequence[Check]) -> Text:
    """One line: all passed, or which failed and by how much."""
    failed = [c for c in checks if not c.passed]
    if not failed:
        return Text(f"all {len(checks)} checks pass", style="bold green")
    parts = [f"{c.name} ({(1 - c.margin) * 100:.1f} % short)" for c in failed]
    text = Text(f"{len(failed)} of {len(checks)} checks FAIL: " + ", ".join(parts), style="bold red")
    for c in failed:
        if c.hint:
            text.append(f"\n  to pass {c.name}: {c.hint}", style="yellow")
    return text


def summarise_defaults(paths: Sequence[str], whole_sections: Sequence[str] = ()) -> str:
    """'[valve], [fluid], actuator.clearance': whole sections as [name], single fields by path."""
    parts = [f"[{name}]" for name in whole_sections]
    parts.extend(path for path in paths if path.partition(".")[0] not in whole_sections)
    return ", ".join(parts)


def metrics_table(title: str, rows, metrics: dict, text) -> Table:
    """One row per (name, label, SI unit) of ``rows``: the label, the value and unit ``text`` shows."""
    table = Table(title=title, title_justify="left", show_edge=False, pad_edge=False)
    table.add_column("metric", style="bold", no_wrap=True)
    table.add_column("value", justify="right", no_wrap=True)
    table.add_column("unit", no_wrap=True)
    for name, label, unit in rows:
        number, shown = text(metrics.get(name), unit)
        table.add_row(label, number, shown)
    return table


def notes(console: Console, notices: Iterable[str]) -> None:
    """Each notice on a line of its own, after a yellow "note:"."""
    for notice in notices:
        console.print(Text("note: ", style="yellow") + Text(notice))


def integrator_line(stats: dict, wall: str = ".2f", after: str = "") -> str:
    """The integrator's statistics in one line: method, steps (rejected), right-hand sides, time."""
    return (
        f"integrator {stats['method']}: {stats['steps']} steps ({stats['rejected']} rejected), "
        f"{stats['rhs_evaluations']} right-hand sides, {stats['wall_time']:{wall}} s{after}"
    )


def report_end(console: Console, checks: Sequence[Check], notices: Iterable[str], line: str = "") -> None:
    """What a report of checks ends with: their table, the notes, ``line`` (the integrator's) and
    the verdict."""
    if checks:
        console.print(checks_table(checks))
    notes(console, notices)
    if line:
        console.print(line)
    if checks:
        console.print(verdict(checks))


def metric_text(value, unit: str) -> tuple[str, str]:
    if value is None:
        return "never", ""
    if isinstance(value, bool):
        return ("yes" if value else "no"), ""
    if unit == "s":
        return f"{value * 1e3:,.1f}", "ms"
    if unit == "%":
        return f"{round(value * 100, 2) + 0.0:.2f}", "%"  # + 0.0: no "-0.00" for a tiny negative
    if unit == "N":
        return f"{value:,.0f}", "N"
    if unit == "Pa":
        return f"{value / 1e5:.1f}", "bar"
    if unit == "Hz":
        return (f"{value:.1f}", "Hz") if value > 0 else ("-", "Hz")
    return f"{value:.3f}", ""


PLOT_MARGINS = 14


def plot_width(console: Console, widest: int = 64, narrowest: int = 24) -> int:
    """Grid columns of a terminal plot that fit the console (64 in 80 columns, 78 in all)."""
    return max(narrowest, min(widest, console.width - PLOT_MARGINS - 2))


def terminal_plot(t, force, opening, step: float, width: int = 64, height: int = 14) -> Text:
    """Supporting force (#, left axis in kN) and valve opening (., right axis -1..1) over time."""
    import numpy as np  # here: the views of the sizing import this module and need no numpy

    t = np.asarray(t)
    f_max = max(float(np.max(force)), step) * 1.05
    f_min = min(float(np.min(force)), 0.0)
    grid = [[" "] * width for _ in range(height)]
    cols = np.minimum(((t - t[0]) / (t[-1] - t[0]) * (width - 1)).astype(int), width - 1)

    def row_of(value, lo, hi):
        return int(round((hi - value) / (hi - lo) * (height - 1))) if hi > lo else height - 1

    ref_row = row_of(step, f_min, f_max)
    for c in range(width):
        grid[ref_row][c] = "-"
    for c in range(width):
        sel = cols == c
        if not np.any(sel):
            continue
        for r in {row_of(v, -1.0, 1.0) for v in (float(np.min(opening[sel])), float(np.max(opening[sel])))}:
            grid[r][c] = "."
        lo, hi = (
            row_of(float(np.max(force[sel])), f_min, f_max),
            row_of(float(np.min(force[sel])), f_min, f_max),
        )
        for r in range(lo, hi + 1):
            grid[r][c] = "#"
    lines = []
    for r in range(height):
        f_label = (
            f"{(f_max - r * (f_max - f_min) / (height - 1)) / 1e3:6.1f} |"
            if r % 3 == 0 or r == height - 1
            else "       |"
        )
        y_label = f"| {1 - 2 * r / (height - 1):+.1f}" if r % 3 == 0 or r == height - 1 else "|"
        lines.append(f_label + "".join(grid[r]) + y_label)
    axis = f"       0{'':>{width - 12}}{t[-1] * 1e3:.0f} ms"
    text = Text("supporting force [kN] (#), reference (-), valve opening y/y_max (.)\n", style="dim")
    text.append("\n".join(lines) + "\n" + axis)
    return text


CONTROLLER_UNITS = {"gain": "1/N", "estimate_filter": "s", "pwm_frequency": "Hz"}
"""The unit of each [controller] field that has one (the rest are ratios)."""


def controller_text(controller: dict) -> str:
    """A [controller] as its TOML fields, with units where a field has one, as a spec may write
    them: 'type = "scheduled", gain = "0.000587 1/N", estimate_filter = "0.02 s", ...'."""

    def field(k: str, v: Any) -> str:
        if isinstance(v, str):
            return f'{k} = "{v}"'
        unit = CONTROLLER_UNITS.get(k)
        return f'{k} = "{v:g} {unit}"' if unit else f"{k} = {v:g}"

    return ", ".join(field(k, v) for k, v in controller.items() if v is not None)


def shorten(text: str, width: int) -> str:
    """``text`` in at most ``width`` characters, cut at a word with an ellipsis, never mid-word."""
    if len(text) <= width:
        return text
    cut = text[: max(width - 1, 1)].rsplit(" ", 1)[0].rstrip(" ,;:(")
    return cut + "…"


def compact_table(title: str) -> Table:
    """A wide table that fits 80 columns: no vertical rules, one space between the columns."""
    return Table(
        title=title,
        title_justify="left",
        show_edge=False,
        pad_edge=False,
        box=box.SIMPLE_HEAD,
        padding=(0, 0, 0, 1),
    )
