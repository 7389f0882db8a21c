"""The report of ``sehb duty``: the disc temperatures stop after stop and in the drag."""

from __future__ import annotations

import numpy as np
from rich.console import Console
from rich.table import Table
from rich.text import Text

from sehb_cli.views.common import report_end


def _celsius(value) -> str:
    return "-" if value is None else f"{value - 273.15:,.0f}"


def _metres(value) -> str:
    return "no stop" if value is None else f"{value:,.1f}"


def duty_plot(result, width: int = 64, height: int = 12) -> Text:
    """Friction-surface temperature over the duty (degC): SEHB (#), conventional (+), the
    spec's limit (-). Fits 80 columns."""
    traces = result.traces
    t_max = max(float(traces[b]["t"][-1]) for b in traces) or 1.0
    limit = result.setup.spec.requirements.max_disc_temperature
    peaks = [float(np.max(traces[b]["disc_surface_temperature"])) for b in traces]
    hi = max(peaks + ([limit] if limit is not None else [])) - 273.15
    lo = min(float(np.min(traces[b]["disc_surface_temperature"])) for b in traces) - 273.15
    hi = hi + 0.05 * max(hi - lo, 1.0)
    grid = [[" "] * width for _ in range(height)]

    def row_of(celsius: float) -> int:
        return min(max(int(round((hi - celsius) / max(hi - lo, 1e-9) * (height - 1))), 0), height - 1)

    if limit is not None:
        for c in range(width):
            grid[row_of(limit - 273.15)][c] = "-"
    for brake, mark in (("conventional", "+"), ("sehb", "#")):
        tr = traces.get(brake)
        if tr is None:
            continue
        cols = np.minimum((tr["t"] / t_max * (width - 1)).astype(int), width - 1)
        temps = tr["disc_surface_temperature"] - 273.15
        for c in np.unique(cols):
            grid[row_of(float(np.max(temps[cols == c])))][c] = mark
    lines = []
    for r in range(height):
        value = hi - r * (hi - lo) / (height - 1)
        label = f"{value:6.0f} |" if r % 3 == 0 or r == height - 1 else "       |"
        lines.append(label + "".join(grid[r]) + "|")
    minutes = t_max / 60.0
    axis = f"       0{'':>{width - 8}}{minutes:.0f} min"
    shown = ", limit (-)" if limit is not None else ""  # requirements.max_disc_temperature, if stated
    text = Text(f"disc friction-surface temperature [degC]: SEHB (#), conventional (+){shown}\n", style="dim")
    text.append("\n".join(lines) + "\n" + axis)
    return text


def render_duty(console: Console, result, source: str) -> None:
    """The report of ``sehb duty``: the duty, the stops table, a plot, the drag, closed forms, checks."""
    p, ds = result.plan, result.setup
    closed = result.closed_forms()
    console.print(Text.assemble(("SEHB thermal duty", "bold"), f"  {source}"))
    fade = (
        "no fade"
        if p.fade_source == "none"
        else f"fade ({p.fade_source}) {p.fade[1] * 100:.2g} %/K above {p.fade[0] - 273.15:.0f} degC, "
        f"floor {p.fade[2]:.2f}"
    )
    console.print(
        f"{p.stops} stops from {p.stop_speed * 3.6:.0f} km/h, {p.dwell:g} s at standstill between them "
        f"(cooling integrated), force on at t_e = {ds.response_time:g} s; drag: "
        + (
            f"{p.drag_slope * 100:g} % at {p.drag_speed * 3.6:.0f} km/h over {p.drag_distance / 1e3:g} km"
            if p.drag
            else "none"
        )
        + f"; {fade}; heat into the disc gamma = {closed['heat_partition']:.3f}; mu_required "
        f"{ds.mu_required:.3f}"
    )
    table = Table(
        title="Repeated stops: disc temperatures in degC (at the command, peak of the friction surface), "
        "stopping distances in m, mean mu; SEHB, then the conventional calliper",
        title_justify="left",
        show_edge=False,
        pad_edge=False,
    )
    for name in ("stop", "T cmd", "SEHB peak", "distance", "mu", "conv. peak", "distance", "mu"):
        table.add_column(name, justify="right", no_wrap=True, min_width=len(name))
    for sehb, conv in zip(result.stops["sehb"], result.stops["conventional"], strict=True):
        table.add_row(
            str(sehb["stop"]),
            _celsius(sehb["temperature_at_command"]),
            _celsius(sehb["peak_surface_temperature"]),
            _metres(sehb["stopping_distance"]),
            f"{sehb['mu_mean']:.3f}",
            _celsius(conv["peak_surface_temperature"]),
            _metres(conv["stopping_distance"]),
            f"{conv['mu_mean']:.3f}",
        )
    if result.stops["sehb"]:  # none in a drag-only duty (stops = 0)
        console.print(table)
    console.print(duty_plot(result))
    if p.drag:
        drag = Table(title="Drag braking (speed held)", title_justify="left", show_edge=False, pad_edge=False)
        for name in ("brake", "force held", "mu at end", "peak surf.", "at end", "energy"):
            drag.add_column(name, justify="left" if name == "brake" else "right", no_wrap=True)
        for brake, label in (("sehb", "SEHB"), ("conventional", "conventional")):
            d = result.drag[brake]
            drag.add_row(
                label,
                f"{d['force_held_final'] * 100:.1f} %",
                f"{d['mu_final']:.3f}",
                f"{_celsius(d['peak_surface_temperature'])} degC",
                f"{_celsius(d['final_mean_temperature'])} degC",
                f"{d['energy_per_disc'] / 1e6:.1f} MJ",
            )
        console.print(drag)
        d = result.drag["sehb"]
        console.print(
            f"drag: {d['drag_force']:,.0f} N friction force, {d['power_mean'] / 1e3:.1f} kW per disc for "
            f"{d['duration'] / 60:.1f} min; steady temperature where the cooling carries the heat (closed "
            f"form): {_celsius(closed['drag_steady_temperature'])} degC"
        )
    if closed["adiabatic_rise_first_stop"] is not None:
        modelled = result.stops["sehb"][-1]["temperature_at_standstill"] - ds.initial_temperature
        console.print(
            f"closed form: one stop raises an adiabatic disc by gamma E / (m c) = "
            f"{closed['adiabatic_rise_first_stop']:.1f} K; {p.stops} stops by "
            f"{closed['adiabatic_rise_all_stops']:.0f} K (the model, with cooling: {modelled:.0f} K)"
        )
    peak = result.peak("sehb")
    console.print(
        f"peak friction-surface temperature: SEHB {_celsius(peak)} degC, conventional "
        f"{_celsius(result.peak('conventional'))} degC"
    )
    report_end(console, result.checks, result.notices)
