"""The report of ``sehb tune``: the fixed and the scheduled gain side by side."""

from __future__ import annotations

import math

from rich.console import Console
from rich.table import Table
from rich.text import Text

from sehb_cli.views.common import controller_text, notes


def _gain_or_none(gain: float) -> str:
    """A gain, or "none" where no gain was found (K_perf: nothing settles in time below K_max,
    said in words under the table by :func:`_none_in_time`)."""
    return f"{gain:.3g}" if math.isfinite(gain) else "none"


def _none_in_time(candidate, settling_time: float) -> str:
    """What "K_perf none" means for one controller: the gains searched, the requirement none of
    them meets, the cases that settled in time at no gain searched, and the gain chosen instead."""
    from sehb_cli.tune import NONE_IN_TIME_MARGIN, PERF_SEARCH

    low, high = candidate.perf_search
    cases = "; ".join(candidate.not_in_time[:3])
    where = f" (not in time: {cases})" if cases else " (each case does at some gain, no gain in all)"
    return (
        f"{candidate.label.split(' K')[0]}, K_perf none: no gain from {low:.3g} to {high:.3g} 1/N "
        f"(K_max / {PERF_SEARCH[0]:g} to K_max / {PERF_SEARCH[1]:g}) settles within {settling_time:g} s "
        f"and stays steady in every case checked{where}; K is then K_max / {NONE_IN_TIME_MARGIN:g} "
        "(K/K_perf and K_max/K_perf: -)"
    )


def render_tune(console: Console, result, source: str) -> None:
    """The report of ``sehb tune``: both controllers side by side, the recommendation."""
    console.print(Text.assemble(("SEHB controller tuning", "bold"), f"  {source}"))
    console.print(
        f"verified on the nonlinear model; settling time {result.settling_time:g} s; gain = geometric mean "
        "of the least gain that settles in time (K_perf) and the onset of hunting (K_max), or the largest "
        "gain found steady in time where that is lower"
    )
    table = Table(show_edge=False, pad_edge=False, title="Controllers", title_justify="left")
    table.add_column("", style="bold", no_wrap=True)
    for c in result.candidates:
        table.add_column(c.label.split(" K")[0], justify="right")
    rows = [
        (
            "gain K [1/N]",
            [
                f"{c.gain:.3g}" + (f" at mu {c.controller['mu_ref']:g}" if "mu_ref" in c.controller else "")
                for c in result.candidates
            ],
        ),
        (
            "stable range K_perf..K_max [1/N]",
            [f"{_gain_or_none(c.gain_perf)}..{c.gain_max:.3g}" for c in result.candidates],
        ),
        (
            "range K_max / K_perf",
            [f"{c.range_ratio:.2f}" if math.isfinite(c.gain_perf) else "-" for c in result.candidates],
        ),
        (
            "margins K/K_perf, K_max/K",
            [
                f"{c.margin_low:.2f}, {c.margin_high:.2f}"
                if math.isfinite(c.gain_perf)
                else f"-, {c.margin_high:.2f}"
                for c in result.candidates
            ],
        ),
    ]
    labels = [case["case"] for case in result.candidates[0].cases]
    for i, label in enumerate(labels):
        rows.append((f"{label}: settling", [_ms(c.cases[i]["settling_time"]) for c in result.candidates]))
        rows.append(
            (
                f"{label}: overshoot braking",
                [f"{c.cases[i]['overshoot_braking'] * 100:.1f} %" for c in result.candidates],
            )
        )
        rows.append(
            (
                f"{label}: peak pressure",
                [f"{c.cases[i]['peak_support_pressure'] / 1e5:.1f} bar" for c in result.candidates],
            )
        )
    rows.append(
        (
            "stopping distance spread",
            ["-" if c.stop_spread is None else f"{c.stop_spread * 100:.2f} %" for c in result.candidates],
        )
    )
    for name, values in rows:
        table.add_row(name, *values)
    console.print(table)
    for c in result.candidates:
        if not math.isfinite(c.gain_perf):
            console.print(_none_in_time(c, result.settling_time))
    notes(console, result.notices)
    chosen = result.chosen
    style = "bold green" if chosen.feasible else "bold red"
    fields = controller_text(chosen.controller)
    console.print(Text(f"recommended: {chosen.label}; [controller] {fields}", style=style))


def _ms(value) -> str:
    return "never" if value is None else f"{value * 1e3:.0f} ms"
