"""The report of ``sehb compare-valves``: both valve kinds of one design, side by side."""

from __future__ import annotations

from rich.console import Console
from rich.table import Table
from rich.text import Text

from sehb_cli.units import signed
from sehb_cli.views.common import checks_table, metric_text, notes

STEP_ROWS = (
    ("time_to_contact", "Pads touch the disc", "s"),
    ("time_to_breakaway", "Supporting piston breaks away", "s"),
    ("time_to_band", "Enters the settling band", "s"),
    ("settling_time", "Settling time (stays in band)", "s"),
    ("steady", "Steady at the end", "bool"),
    ("overshoot", "Overshoot, measured force", "%"),
    ("overshoot_braking", "Overshoot, braking force F_brake/i_L", "%"),
    ("tail_peak_to_peak", "Ripple: peak-to-peak in the tail", "%"),
    ("switchings_total", "Switchings, all valves", "count"),
)
STOP_ROWS = (
    ("stopped", "Stopped", "bool"),
    ("stopping_distance", "Stopping distance", "m"),
    ("distance_spread", "Distance spread over mu (max-min)/min", "%"),
    ("force_deviation_max", "Force deviation in the hold", "%"),
    ("drift", "Supporting piston's drift over the hold", "mm"),
    ("drift_rate", "Drift rate", "mm/s"),
    ("stroke_reserve", "Stroke left at the end", "mm"),
    ("hold_time", "Hold time (stroke left / drift rate)", "s"),
    ("end_stop_from", "On its end stop from", "s"),
    ("switchings_max", "Switchings of the busiest valve", "count"),
)


def _text(value, unit: str) -> str:
    if value is None:
        return "-" if unit in ("count", "s") else "never"
    if unit == "count":
        return f"{int(value):,}"
    if unit == "m":
        return f"{value:,.1f} m"
    if unit == "mm":
        return f"{signed(value * 1e3, 2)} mm"  # a zero unsigned: no "-0.00 mm"
    if unit == "mm/s":
        return f"{signed(value * 1e3, 3)} mm/s"
    if unit == "s" and value >= 1:
        return f"{value:,.2f} s"
    number, shown = metric_text(value, unit)
    return f"{number} {shown}".strip()


def _table(title: str, rows, part: str, result) -> Table:
    table = Table(title=title, title_justify="left", show_edge=False, pad_edge=False)
    table.add_column("metric", style="bold", no_wrap=True)
    for kind in result.kinds:
        table.add_column(kind.kind, justify="right", no_wrap=True)
    for name, label, unit in rows:
        table.add_row(label, *(_text(getattr(k, part).get(name), unit) for k in result.kinds))
    return table


def render_comparison(console: Console, result, source: str) -> None:
    """Both kinds: the step, the stop, the switchings per valve, each kind's checks and verdict."""
    console.print(Text.assemble(("SEHB valve kinds compared", "bold"), f"  {source}"))
    console.print(_table(f"Step response, {result.step:,.0f} N", STEP_ROWS, "step", result))
    console.print(
        _table(
            "Stop from max speed, at the spec's friction (its model, or mu_min)", STOP_ROWS, "stop", result
        )
    )
    for k in result.kinds:
        if k.stop.get("switchings"):
            per_valve = ", ".join(f"{name} {n:,}" for name, n in k.stop["switchings"].items())
            console.print(f"{k.kind}: switchings in the stop per valve: {per_valve}")
    for k in result.kinds:
        console.print(Text(f"{k.kind}: {'passes' if k.passed else 'fails'} the stop's checks", style="bold"))
        console.print(checks_table(k.checks))
    notes(console, result.notices)
