"""The report of ``sehb check-stability`` for four 2/2 seat valves: the limit cycle at every point
of the envelope, and the deadband that removes it."""

from __future__ import annotations

from rich.console import Console
from rich.table import Table
from rich.text import Text

from sehb_cli.views.common import notes


def render_limit_cycle(console: Console, result, source: str) -> None:
    """One row per operating point: side, mu, force, the tail's peak-to-peak and amplitude, its
    frequency, the switchings (in the tail and in all), steady or cycling; then the deadbands."""
    console.print(Text.assemble(("SEHB limit cycle of the switching valves", "bold"), f"  {source}"))
    law = result.law + (f", deadband {result.deadband * 100:g} %" if result.deadband is not None else "")
    console.print(
        f"{law}; a step at each point for {result.horizon:g} s, the tail its last quarter; steady: "
        "in the band, peak-to-peak below 0.5 %, off the end stops"
    )
    table = Table(
        title="Limit cycle over the envelope", title_justify="left", show_edge=False, pad_edge=False
    )
    for name, justify in (
        ("side", "left"),
        ("mu", "right"),
        ("force N", "right"),
        ("p-p %", "right"),
        ("ampl. N", "right"),
        ("freq. Hz", "right"),
        ("switchings", "right"),
        ("", "left"),
    ):
        table.add_column(name, justify=justify, no_wrap=True)  # type: ignore[arg-type]
    for p in result.points:
        table.add_row(
            p.side,
            f"{p.mu:.3f}",
            f"{p.force:,.0f}",
            f"{p.peak_to_peak * 100:.3f}",
            f"{p.amplitude * p.force:,.1f}",
            "-" if p.frequency is None else f"{p.frequency:.1f}",
            f"{p.tail_switchings}/{p.switchings}",
            Text("steady", style="green") if p.steady else Text("cycles", style="bold red"),
        )
    console.print(table)
    console.print("switchings: the valves' in the tail / in the whole run; ampl.: half the peak-to-peak")
    removing = result.removing_deadband
    if result.deadband_points:
        console.print(
            "deadband that removes the limit cycle at every point: "
            + (f"{removing * 100:g} %" if removing is not None else "none of those tried")
        )
    notes(console, result.notices)
    console.print(
        Text(
            f"horizon: {result.horizon:g} s steps with mu held constant at each point. Over a whole stop mu "
            "changes with the speed and the law steps the force within its band as it follows: that "
            "ripple is not a limit cycle; sehb stop's hold_hunting judges it (against the law's band)",
            style="dim",
        )
    )
    verdict = (
        f"no limit cycle at any point ({result.horizon:g} s steps, mu constant)"
        if result.passed
        else f"a limit cycle at some point ({result.horizon:g} s steps, mu constant)"
    )
    console.print(Text(verdict, style="bold green" if result.passed else "bold red"))
