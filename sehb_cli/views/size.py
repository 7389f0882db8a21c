"""The report of ``sehb size``: every quantity of the sizing by group, the checks, the defaults used."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from rich.console import Console
from rich.table import Table
from rich.text import Text

from sehb_cli.sizing import SizingResult
from sehb_cli.views.common import GROUPS, checks_table, engineering, notes, summarise_defaults, verdict


def render_sizing(
    console: Console,
    result: SizingResult,
    source: str,
    defaults: Sequence[str],
    default_sections: Sequence[str] = (),
) -> None:
    """The report of ``sehb size``: inputs used, quantities by group, checks, and a verdict."""
    spec = result.spec
    cyl, act = spec.support_cylinder, spec.actuator
    assert cyl.bore is not None and cyl.rod is not None and act.bore is not None and act.rod is not None
    console.print(Text.assemble(("SEHB sizing", "bold"), f"  {source}"))
    console.print(
        f"supporting cylinder {cyl.bore * 1e3:g}/{cyl.rod * 1e3:g} mm ({cyl.rod_ends} rod), actuator "
        f"{act.bore * 1e3:g}/{act.rod * 1e3:g} mm, gear ratio {spec.calliper.ratio:g}, mu "
        f"{spec.friction.mu_min:g} to {spec.friction.mu_max:g}, travel: {spec.vehicle.travel}"
    )
    if defaults:
        console.print(
            Text(
                "defaults (the paper's printed prototype, configs/ifas-prototype-printed.toml): ",
                style="yellow",
            )
            + Text(summarise_defaults(defaults, default_sections))
        )
    for choice in result.choices:
        number, unit = engineering(choice.value, choice.unit)
        console.print(
            Text(f"chosen: {choice.field} = {number} {unit}", style="cyan") + Text(f" ({choice.reason})")
        )

    for group, title in GROUPS:
        table = Table(title=title, title_justify="left", show_edge=False, pad_edge=False, expand=False)
        table.add_column("quantity", style="bold", ratio=1)  # the one column that wraps
        table.add_column("value", justify="right", no_wrap=True, min_width=6)
        table.add_column("unit", no_wrap=True)
        table.add_column("from", style="dim", no_wrap=True)
        footnotes: list[str] = []
        for quantity in result.quantities.values():
            if quantity.group == group:
                number, unit = engineering(quantity.value, quantity.unit, quantity.name)
                table.add_row(quantity.label, number, unit, source_cell(quantity.source, footnotes))
        console.print(table)
        for k, source in enumerate(footnotes, start=1):
            console.print(Text(f"[{k}] {source}", style="dim"))

    console.print(checks_table(result.checks))
    notes(console, result.notices)
    console.print(verdict(result.checks))


SOURCE_WIDTH = 18
"""The widest origin the "from" column shows whole; a longer one is shown by its head and a note
under the table, so that a table fits 80 columns without cutting or wrapping what it cites."""


def source_cell(source: str, footnotes: list[str]) -> str:
    """The "from" cell of ``source``: itself when short, else its head (before the first
    parenthesis) and a note number, ``source`` then kept in ``footnotes`` (once)."""
    if len(source) <= SOURCE_WIDTH:
        return source
    if source not in footnotes:
        footnotes.append(source)
    head = source.split(" (", 1)[0]
    return f"{head} [{footnotes.index(source) + 1}]"


def design_document(result: SizingResult, source: str) -> dict[str, Any]:
    """``sehb size -o``: the resolved spec plus a [design] table of the derived quantities and
    checks (SI), readable back as a spec (the [design] table is ignored then)."""
    import math

    from sehb_cli.sizing import spec_to_dict

    document = spec_to_dict(result.spec)
    document["design"] = {
        "source": source,
        "passed": result.passed,
        "quantities": {
            q.name: {"value": q.value, "unit": q.unit, "source": q.source} for q in result.quantities.values()
        },
        "checks": {
            c.name: {
                "passed": c.passed,
                "value": c.value,
                "limit": c.limit,
                "margin": c.margin if math.isfinite(c.margin) else 1e300,
            }
            for c in result.checks
        },
    }
    return document
