"""The report of ``sehb faults``: the verdict on the two approval questions, then the table."""

from __future__ import annotations

from rich import box
from rich.console import Console
from rich.table import Table
from rich.text import Text

from sehb_cli.units import si_label
from sehb_cli.views.common import engineering, report_end

DETECTOR_CODES = {"control error": "E", "command saturated": "S"}
"""The table's short names of the controller's detectors (D: the superior unit's deceleration)."""


def _distance(value) -> str:
    return "never" if value is None else f"{value:,.1f}"


FAULT_WIDTH = 27
"""The fault column's width: a longer ``--fault`` spelling continues on a second line, from its
start or its magnitude on, so that the table fits 80 columns."""


def fault_label(row) -> str:
    """kind:component and its magnitude in engineering units, as ``--fault`` reads it back
    ("leakage:valve=0.0015 l/(min*bar)"); a factor or an opening as a number."""
    kind = row.fault.kind
    if not kind.unit:
        return kind.name
    if kind.unit == "1":
        return f"{kind.name}={row.magnitude:.4g}"
    number, unit = engineering(row.magnitude, si_label(kind.unit))
    return f"{kind.name}={number.replace(',', '')} {unit}"


def fault_spelling(row) -> str:
    """The ``--fault`` text that gives the row as a stop: kind:component, its start where it is not
    the kind's default (always the hold, to say it was the worse start) and its magnitude
    ("stuck:valve@command", "bias:pressure_sensor_a@hold=10.00 bar")."""
    name, eq, magnitude = fault_label(row).partition("=")
    f = row.fault
    if f.speed is not None:
        start = f"@{f.speed * 3.6:.4g} km/h"
    elif isinstance(f.start, float):
        start = f"@{f.start:.4g} s"
    elif f.start == "hold" or f.start != f.kind.start:
        start = f"@{f.start}"
    else:
        start = ""
    return f"{name}{start}{eq}{magnitude}"


def _wrapped(text: str, width: int = FAULT_WIDTH) -> str:
    """The spelling on one line, or broken before its start (@) or magnitude (=) onto a second."""
    if len(text) <= width:
        return text
    cut = min(i for i in (text.find("@"), text.find("="), len(text)) if i > 0)
    return text[:cut] + "\n " + text[cut:]


def render_faults(console: Console, result, source: str) -> None:
    """The verdict lines first, the nominal stops, the table longest stop first, checks."""
    console.print(Text.assemble(("SEHB single failures", "bold"), f"  {source}"))
    for line in result.verdict(fault_spelling):
        console.print(Text(line, style="bold"))
    s = result.setup
    nominal = ", ".join(
        f"{label} ({n['mu']:.3g}): "
        + ("does not stop" if n["stopping_distance"] is None else f"{n['stopping_distance']:,.1f} m")
        for label, n in result.nominals.items()
    )
    holds = ", ".join(f"{n['hold_time']:.2f} s" for n in result.nominals.values())
    limit, source_of_limit = result.adhesion
    console.print(
        f"from {s.speed * 3.6:.0f} km/h on a {s.vehicle.slope * 100:g} % down-gradient; "
        f"nominal stop {nominal}; each fault for one brake unit on its disc's share of the vehicle "
        f"(every unit alike), at the command and in the hold ({holds}), the worse kept; "
        f"veh.: the vehicle with that one unit of {s.spec.vehicle.discs} faulty; "
        f"adhesion against {limit:g} ({source_of_limit})"
    )
    # one space between columns (the box's; 80 in all): the fault's 27, then 45 for the numbers
    table = Table(show_edge=False, pad_edge=False, box=box.SIMPLE_HEAD, padding=0)
    for name, justify in (
        ("fault (--fault)", "left"),
        ("mu", "left"),
        ("force", "right"),
        ("stop [m]", "right"),
        ("veh.", "right"),
        ("dec.", "left"),
        ("safe", "right"),
        ("by", "left"),
        ("adh.", "right"),
    ):
        width = FAULT_WIDTH if name.startswith("fault") else None
        table.add_column(name, justify=justify, no_wrap=True, min_width=width)
    for row in result.rows:
        e = row.effect
        d, inc = e["stopping_distance"], e["distance_increase"]
        safe = e["time_to_safe_state"]
        codes = [DETECTOR_CODES[name] for name in e["detected_by"]]
        if e["superior_unit_detects"]:
            codes.append("D")
        slide = e["beyond_adhesion"]
        adhesion = f"{e['adhesion_demand']:.2f}" + ("!" if slide else "")
        vehicle = e["vehicle_stopping_distance"]
        table.add_row(
            _wrapped(fault_spelling(row)),
            row.case.replace("mu_", ""),
            f"{e['force_fraction'] * 100:.0f}%",
            _distance(d) + ("" if inc is None else f" {inc:+,.1f}"),
            _distance(vehicle) + ("!" if e["vehicle_beyond_adhesion"] else ""),
            "yes" if e["decelerates"] else Text("no", style="bold red"),
            "never" if safe is None else f"{safe:.1f}",
            ",".join(codes) or "-",
            Text(adhesion, style="bold red") if slide else adhesion,
        )
    console.print(table)
    console.print(
        Text(
            "fault: its --fault spelling (a second line continues it; @hold: the hold was the worse "
            "start); force: mean friction force from the fault's start to the nominal's standstill, "
            "of the nominal's; stop [m]: distance and its increase (never: no standstill within the "
            f"run, {result.setup.t_end:.0f} s from the command); veh. [m]: the vehicle's stop with this "
            "one unit faulty and the others nominal; safe [s]: time until the friction force settles "
            "within 5 % (held, or released: settled, yet no brake; dec. says which); by: what "
            "detects it, E the control error, S the command saturated (the controller's own signals), "
            "D the deceleration (the superior control "
            "unit); adh.: the peak adhesion demand (d + s g) / g, ! beyond the adhesion: the wheels "
            "slide and the stop is not the one shown",
            style="dim",
        )
    )
    _standstill(console, result)
    line = f"{len(result.rows)} faulted stops, {result.wall_time:.1f} s"
    report_end(console, result.checks, result.notices, line)


def _standstill(console: Console, result) -> None:
    """The hold at standstill after the nominal stop, without and with the valve's leakage."""
    title = "Standstill: the hold after the stop"
    table = Table(show_edge=False, pad_edge=False, box=box.SIMPLE_HEAD, title=title)
    hold = next((h["hold_time"] for n in result.nominals.values() for h in n["standstill"]["holds"]), 60.0)
    for name in ("mu", "leakage", "needed", "at v = 0", f"after {hold:.0f} s", "holds"):
        table.add_column(name, justify="left" if name in ("mu", "holds") else "right")
    for label, n in result.nominals.items():
        hold = n["standstill"]
        if not hold["stopped"]:
            table.add_row(label.replace("mu_", ""), "-", "-", "-", "-", "no stop to hold after")
            continue
        for h in hold["holds"]:
            verdict: str | Text = "yes"
            if not h["holds"]:
                verdict = Text(f"no: rolls from {h['rolls_from']:.0f} s", style="bold red")
            table.add_row(
                label.replace("mu_", ""),
                f"{h['valve_leakage'] * 6e9:.4g}",
                f"{h['friction_force_needed'] / 1e3:,.2f}",
                f"{h['capacity_at_stop'] / 1e3:,.2f}",
                f"{h['capacity_after_hold'] / 1e3:,.2f}",
                verdict,
            )
    console.print(table)
    console.print(
        Text(
            "leakage: the valve's per edge over the hold [l/(min*bar)]; needed: the friction force "
            "that holds the disc's share on the down-gradient [kN]; at v = 0, after: the capacity "
            "2 mu F_N [kN]; "
            "the stop held after is the nominal's, or a leak-free valve's where the nominal does not stop",
            style="dim",
        )
    )
