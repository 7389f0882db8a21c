"""The report of ``sehb design``: the candidates searched and the design chosen."""

from __future__ import annotations

from typing import Any

from rich.console import Console
from rich.text import Text

from sehb_cli.views.common import compact_table, controller_text, shorten


def render_design(console: Console, result, source: str, verbose: bool = False) -> None:
    """The report of ``sehb design``: the candidates considered and why each fell (one line each,
    the reason cut at a word; ``verbose``: in full), the design."""
    console.print(Text.assemble(("SEHB design search", "bold"), f"  {source}"))
    console.print(f"objective: {result.objective}")
    if result.fixed:
        console.print(f"kept as the spec gives them: {', '.join(result.fixed)}")
    if result.candidates:
        table = compact_table("Candidates")
        for name, justify in (
            ("i_L", "right"),
            ("valve", "right"),
            ("cylinders", "left"),
            ("spring", "right"),
            ("p_sup", "right"),
            ("result", "left"),
        ):
            table.add_column(name, justify=justify, no_wrap=not verbose or name != "result")
        skipped = [c for c in result.candidates if c.stage == "not needed"]
        shown_rows = []
        for c in result.candidates:
            if c.stage == "not needed":
                continue
            cyl = (
                f"{c.support[0] * 1e3:.0f}/{c.support[1] * 1e3:.0f}, "
                f"{c.actuator[0] * 1e3:.0f}/{c.actuator[1] * 1e3:.0f}"
                if c.support and c.actuator
                else "-"
            )
            shown_rows.append(
                (
                    f"{c.gear_ratio:g}",
                    valve_text(c),
                    cyl,
                    "-" if c.spring_force is None else f"{c.spring_force:,.0f} N",
                    "-" if c.support_pressure is None else f"{c.support_pressure / 1e5:.0f} bar",
                    c,
                )
            )
        # the width the other columns leave the reason (each column rule and its padding: 2)
        headers = ("i_L", "valve", "cylinders", "spring", "p_sup")
        room = console.width - sum(
            max(len(h), *(len(r[i]) for r in shown_rows)) for i, h in enumerate(headers)
        )
        room -= 2 * len(headers)
        room = max(room, 12)
        cut = False
        for *cells, c in shown_rows:
            if c.passed:
                shown = Text("pass", style="bold green")
            else:
                reason = c.reason or c.stage
                short = reason if verbose else shorten(reason, room)
                cut = cut or short != reason
                shown = Text(short, style="dim")
            table.add_row(*cells, shown)
        console.print(table)
        if skipped:
            console.print(f"{len(skipped)} later candidates not needed (an earlier one passed)", style="dim")
        if cut:
            console.print("reasons cut short: --verbose gives them in full (and --json)", style="dim")
    spools = [c for c in result.candidates if getattr(c, "valve_kind", "") == "4/3 proportional"]
    if result.chosen is not None and getattr(result.chosen, "valve_kind", "") == "2/2 switching" and spools:
        first = spools[0].reason or spools[0].stage
        fell = (
            f"the 4/3 proportional candidate fails ({first})"
            if len(spools) == 1
            else f"none of the {len(spools)} 4/3 proportional candidates passes (the first: {first})"
        )
        console.print(f"valve kind: {fell}; the four 2/2 seat valves are judged after them")
    for conflict in result.conflicts:
        console.print(Text("conflict: ", style="bold red") + Text(conflict))
    if result.chosen is not None:
        c = result.chosen
        console.print(
            Text(
                f"design: gear ratio {c.gear_ratio:g}, valve {valve_text(c, long=True)}, supporting cylinder "
                f"{c.support[0] * 1e3:.0f}/{c.support[1] * 1e3:.0f} mm, actuator "
                f"{c.actuator[0] * 1e3:.0f}/{c.actuator[1] * 1e3:.0f} mm, spring {c.spring_force:,.0f} N, "
                + chain_text(getattr(c, "chain", {}))
                + f"[controller] {controller_text(c.controller)}",
                style="bold green",
            )
        )
    else:
        console.print(Text("no design passes", style="bold red"))


def valve_text(c: Any, long: bool = False) -> str:
    """A candidate's valve: "4 l/min 30 Hz" (the 4/3 valve), "4x 8 l/min seat" (four 2/2 seat
    valves); ``long``: as the design's line says it."""
    flow = f"{c.valve_flow * 60000:g} l/min"
    if getattr(c, "valve_kind", "4/3 proportional") == "2/2 switching":
        return f"four 2/2 seat valves of {flow}" if long else f"4x {flow} seat"
    return f"{flow} at {c.valve_frequency:g} Hz" if long else f"{flow} {c.valve_frequency:g} Hz"


def chain_text(chain: dict[str, float]) -> str:
    """The hydraulic chain chosen, "chamber 40 ml, HP 12.5 ml (25 ml gas, 14 bar), LP 5 ml (10 ml gas), "."""
    parts = []
    if "support_cylinder.chamber_volume" in chain:
        parts.append(f"chamber {chain['support_cylinder.chamber_volume'] * 1e6:g} ml")
    if "accumulators.high_pressure_capacity" in chain:
        parts.append(
            f"HP accumulator {chain['accumulators.high_pressure_capacity'] * 1e6:g} ml "
            f"({chain['accumulators.high_pressure_gas_volume'] * 1e6:g} ml gas, "
            f"{chain['accumulators.high_pressure_precharge'] / 1e5:g} bar)"
        )
    if "accumulators.low_pressure_capacity" in chain:
        parts.append(
            f"LP tank {chain['accumulators.low_pressure_capacity'] * 1e6:g} ml "
            f"({chain['accumulators.low_pressure_gas_volume'] * 1e6:g} ml gas)"
        )
    return "".join(f"{p}, " for p in parts)
