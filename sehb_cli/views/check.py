"""The report of ``sehb check``: every design's requirements and verdict."""

from __future__ import annotations

from pathlib import Path

from rich.console import Console
from rich.padding import Padding
from rich.text import Text

from sehb_cli.views.common import compact_table, engineering, margin_text


def _group_cell(design, group: str) -> Text:
    items = [r for r in design.requirements if r.group == group]
    if not items:
        return Text("-", style="dim")
    worst = min(items, key=lambda r: r.margin)
    failed = [r for r in items if not r.accepted]
    known = [r for r in items if r.known_failure and not r.passed]
    label = (
        margin_text(worst.margin)
        if len(items) == 1
        else f"{len(items) - len(failed) - len(known)}/{len(items)}"
    )
    if failed:
        return Text("FAIL " + label, style="bold red")
    if known:
        return Text("known " + label, style="yellow")
    return Text("pass " + label, style="green")


def render_gate(console: Console, results) -> None:
    """The report of ``sehb check``: one row per design, then the details of every failure."""
    from sehb_cli.gate import GROUPS

    # two-line headers; a design name never folds: the names relative to the folder they share
    # (in the title), and where the table does not fit even so, one block per design instead
    folders = {str(Path(d.source).parent) for d in results}
    folder = folders.pop() if len(folders) == 1 and len(results) > 1 else None
    names = [Path(d.source).name if folder is not None else d.source for d in results]
    title = "Design gate" + (f": {folder}/" if folder not in (None, ".") else "")
    table = compact_table(title)
    table.add_column("design", style="bold", no_wrap=True)
    for group in GROUPS:
        table.add_column(group.replace("-", "-\n").replace(" ", "\n"), no_wrap=True)
    table.add_column("result")
    table.add_column("time", justify="right", no_wrap=True)
    rows = []
    for design in results:
        if design.invalid:
            cells = [Text("-", style="dim") for _ in GROUPS]
            verdict_text = Text("INVALID", style="bold red")
        else:
            cells = [_group_cell(design, g) for g in GROUPS]
            if not design.passed:
                verdict_text = Text("FAIL", style="bold red")
            elif design.known:
                verdict_text = Text(f"pass ({len(design.known)} known)", style="yellow")
            else:
                verdict_text = Text("pass", style="green")
        rows.append((cells, verdict_text, f"{design.wall_time:.1f} s"))
    for name, (cells, verdict_text, took) in zip(names, rows, strict=True):
        table.add_row(name, *cells, verdict_text, took)
    headers = ["design", *(g.replace("-", "- ").split() for g in GROUPS), "result", "time"]
    columns = [
        [*names, "design"],
        *([str(r[0][i]) for r in rows] + [max(headers[i + 1], key=len)] for i in range(len(GROUPS))),
        [w for r in rows for w in str(r[1]).split()] + ["result"],  # the result may wrap at its words
        [r[2] for r in rows] + ["time"],
    ]
    needed = sum(max(len(text) for text in column) for column in columns) + 2 * (len(columns) - 1)
    if needed <= console.width:
        console.print(table)
    else:
        console.print(Text(title, style="italic"))
        for name, (cells, verdict_text, took) in zip(names, rows, strict=True):
            console.print(Text(f"{name}  ", style="bold") + verdict_text + Text(f"  {took}"))
            parts = [Text(f"{group} ") + cell for group, cell in zip(GROUPS, cells, strict=True)]
            console.print(Padding(Text(", ").join(parts), (0, 0, 0, 2)))
    console.print(
        Text(
            "cells: pass/FAIL with the margin of a single requirement, or passed/total; "
            "known: a failure the spec declares in requirements.known_failures",
            style="dim",
        )
    )
    for name, design in zip(names, results, strict=True):
        if design.invalid:
            console.print(Text(f"{name}: invalid: ", style="bold red") + Text(design.error or ""))
        for r in design.failed + design.known:
            value, unit = engineering(r.value, r.unit, r.name)
            limit, _ = engineering(r.limit, r.unit, r.name)
            comparison = f"{r.description}: {value} {r.relation} {limit}{' ' + unit if unit else ''}"
            if r.stale:
                line = Text(f"{name}: {r.group}: {r.name}: ", style="bold red") + Text(
                    f"{comparison} now passes (margin {r.margin:.2f}), but the spec lists it in "
                    "requirements.known_failures: remove it from there"
                )
            elif r.known_failure:
                line = Text(f"{name}: {r.group}: {r.name}: known failure: ", style="yellow") + Text(
                    f"{comparison} fails (margin {r.margin:.2f}); reason given: {r.known_failure}"
                )
            else:
                line = Text(f"{name}: {r.group}: {r.name}: ", style="bold red") + Text(
                    f"{comparison} fails (margin {r.margin:.2f})"
                )
                if r.hint:
                    line.append(f"; to pass: {r.hint}", style="yellow")
            console.print(line)
    n = len(results)
    passed = sum(d.passed for d in results)
    invalid = sum(d.invalid for d in results)
    known = sum(d.passed and bool(d.known) for d in results)
    style = "bold green" if passed == n else "bold red"
    note = f" ({known} with known failures)" if known else ""
    console.print(
        Text(
            f"{passed} of {n} designs pass{note}, {n - passed - invalid} fail, {invalid} invalid",
            style=style,
        )
    )
