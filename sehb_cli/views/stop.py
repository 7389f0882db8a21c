"""The report of ``sehb stop``: the stop, its checks, the friction cases beside the conventional calliper."""

from __future__ import annotations

import numpy as np
from rich.console import Console
from rich.table import Table
from rich.text import Text

from sehb_cli.views.common import integrator_line, metric_text, metrics_table, plot_width, report_end

STOP_ROWS = (
    ("stopping_distance", "Stopping distance (from the command)", "m"),
    ("stopping_time", "Stopping time", "s"),
    ("delay_time_t_a", "Delay t_a (command to 10 % force)", "s"),
    ("build_up_time_t_b", "Build-up t_b (10 % to 90 % force)", "s"),
    ("equivalent_response_time", "Equivalent response time t_a + t_b/2", "s"),
    ("design_deceleration", "Design deceleration", "m/s^2"),
    ("mean_deceleration", "Mean deceleration (90 % force to stop)", "m/s^2"),
    ("peak_deceleration", "Peak deceleration", "m/s^2"),
    ("peak_adhesion_demand", "Peak adhesion demand (d + s g)/g", "1"),
    ("mu_min", "Friction coefficient, least", "1"),
    ("mu_mean", "Friction coefficient, mean", "1"),
    ("mu_max", "Friction coefficient, largest", "1"),
    ("pad_pressure_min", "Pad pressure, least", "Pa"),
    ("pad_pressure_max", "Pad pressure, largest", "Pa"),
    ("initial_sliding_speed", "Sliding speed at the start", "m/s"),
    ("energy_per_disc", "Energy per disc", "J"),
    ("peak_power_per_disc", "Peak power per disc", "W"),
    ("force_deviation_max", "Supporting-force deviation (90 % + 0.5 s on)", "%"),
    ("braking_force_deviation_max", "Braking-force deviation (90 % + 0.5 s on)", "%"),
    ("peak_support_pressure", "Peak supporting pressure", "Pa"),
    ("initial_disc_temperature", "Disc temperature at the command", "K"),
    ("peak_disc_temperature", "Disc friction surface, peak", "K"),
    ("peak_disc_bulk_temperature", "Disc bulk, peak", "K"),
    ("final_disc_temperature", "Disc mean temperature at standstill", "K"),
)


def _stop_metric(value, unit: str) -> tuple[str, str]:
    if isinstance(value, str):  # why a metric has no value (:func:`_shown`)
        return value, ""
    if value is None:
        return "never", ""
    if unit == "m":
        return f"{value:,.1f}", "m"
    if unit == "s":
        return (f"{value:.2f}", "s") if value >= 10 else (f"{value * 1e3:,.0f}", "ms")
    if unit == "m/s^2":
        return f"{value:.3f}", "m/s^2"
    if unit == "m/s":
        return f"{value:.2f}", "m/s"
    if unit == "J":
        return f"{value / 1e6:.3f}", "MJ"
    if unit == "W":
        return f"{value / 1e3:,.0f}", "kW"
    if unit == "K":
        return f"{value - 273.15:,.1f}", "degC"
    return metric_text(value, unit)


def stop_plot(t, speed, deceleration, design: float, width: int = 64, height: int = 12) -> Text:
    """Vehicle speed (#, left axis km/h) and deceleration (., right axis m/s^2) over the stop."""
    t = np.asarray(t)
    v_max = float(np.max(speed)) * 3.6 * 1.05
    d_max = max(float(np.max(deceleration)), design) * 1.1
    grid = [[" "] * width for _ in range(height)]
    cols = np.minimum(((t - t[0]) / max(t[-1] - t[0], 1e-12) * (width - 1)).astype(int), width - 1)

    def row_of(value: float, hi: float) -> int:
        return min(max(int(round((hi - value) / hi * (height - 1))), 0), height - 1)

    design_row = row_of(design, d_max)
    for c in range(width):
        grid[design_row][c] = "-"
    for c in range(width):
        sel = cols == c
        if not np.any(sel):
            continue
        for r in range(
            row_of(float(np.max(deceleration[sel])), d_max),
            row_of(float(np.min(deceleration[sel])), d_max) + 1,
        ):
            grid[r][c] = "."
        grid[row_of(float(np.mean(speed[sel])) * 3.6, v_max)][c] = "#"
    lines = []
    for r in range(height):
        left = f"{v_max * (1 - r / (height - 1)):6.0f} |" if r % 3 == 0 or r == height - 1 else "       |"
        right = f"| {d_max * (1 - r / (height - 1)):.2f}" if r % 3 == 0 or r == height - 1 else "|"
        lines.append(left + "".join(grid[r]) + right)
    axis = f"       0{'':>{width - 10}}{t[-1]:.1f} s"
    text = Text("speed [km/h] (#), deceleration [m/s^2] (.), design deceleration (-)\n", style="dim")
    text.append("\n".join(lines) + "\n" + axis)
    return text


def _shown(m: dict) -> dict:
    """The stop's metrics as the table shows them: a mean deceleration that has no value says why
    (the 90 % force it is measured from never reached, or no stop)."""
    shown = dict(m)
    if m.get("mean_deceleration") is None:
        if not m.get("stopped"):
            shown["mean_deceleration"] = "n/a: no stop"
        elif m.get("build_up_time_t_b") is None:
            shown["mean_deceleration"] = "n/a: no 90 % force"
        else:
            shown["mean_deceleration"] = "n/a: stop before 90 %"
    return shown


def control_words(spec, gain: float) -> str:
    """The control law of the header: the gain of the proportional valve's controller (and of a
    PWM law's duty), or a three-level law's band, which uses no gain."""
    if spec.valve.kind != "2/2 switching":
        return f"gain {gain:g} 1/N"
    c = spec.controller
    if c.switching_law == "pwm":
        return f"PWM switching law at {c.pwm_frequency:g} Hz, duty from gain {gain:g} 1/N"
    return (
        f"three-level switching law (deadband {c.deadband * 100:g} %, hysteresis "
        f"{c.hysteresis * 100:g} %, fast release beyond {c.fast_error * 100:g} %)"
    )


def friction_words(result) -> str:
    """The friction of the main stop, and the cases the checks are taken over where there are more."""
    s = result.setup
    friction = f"constant mu = {s.params.mu:g}" if s.params.mu is not None else "state-dependent mu"
    if result.friction_range:
        friction += f" (checked at {', '.join(c.label for c in result.friction_range)})"
    return friction


def range_line(result) -> Text | None:
    """One line per verdict: each friction case's checks, and that each check is the worst of them."""
    if not result.friction_range:
        return None
    parts = []
    for case in result.friction_range:
        failed = [c.name for c in case.checks if not c.passed]
        parts.append(
            f"{case.label}: {len(failed)} of {len(case.checks)} fail ({', '.join(failed)})"
            if failed
            else f"{case.label}: all {len(case.checks)} pass"
        )
    return Text(
        "checks over the friction range, each at its worst case (named after ';'): " + "; ".join(parts),
        style="dim",
    )


def render_stop(console: Console, result, source: str) -> None:
    """The report of ``sehb stop``: the stop, a plot, the comparison over mu, checks, verdict."""
    s, m, stats = result.setup, result.metrics, result.run.integrator
    console.print(Text.assemble(("SEHB stop", "bold"), f"  {source}"))
    console.print(
        f"from {s.speed * 3.6:.0f} km/h on a {s.vehicle.slope * 100:g} % down-gradient, command delay "
        f"{s.delay:g} s, reference {s.reference:,.0f} N supporting force (design deceleration "
        f"{s.deceleration:.3f} m/s^2, new wheel), {friction_words(result)}, "
        f"{control_words(s.spec, s.params.gain)}, {result.options.direction} travel"
    )
    console.print(metrics_table("Stop", STOP_ROWS, _shown(m), _stop_metric))
    if m.get("switchings"):  # four seat valves: their switchings in this stop
        per_valve = ", ".join(f"{name} {n:,}" for name, n in m["switchings"].items())
        console.print(f"switchings of the seat valves in the stop: {per_valve}")
    run = result.run
    console.print(
        stop_plot(run.t, run.speed, run.signals["deceleration"], s.deceleration, width=plot_width(console))
    )
    if result.cases:
        console.print(
            "SEHB against a conventional calliper (normal force held, set for mu_min)", style="italic"
        )
        comp = Table(show_edge=False, pad_edge=False)
        for name in ("friction", "SEHB stop", "decel.", "conv. stop", "decel."):
            comp.add_column(name, justify="left" if name == "friction" else "right", no_wrap=True)
        for case in result.cases:
            row = [case.label]
            for part in (case.sehb, case.conventional):
                d, a = part["stopping_distance"], part["mean_deceleration"]
                row += [f"{d:,.1f}" if d is not None else "no stop", f"{a:.3f}" if a is not None else "-"]
            comp.add_row(*row)
        sehb_spread, conv_spread = result.spread("sehb"), result.spread("conventional")
        comp.add_row(
            Text("spread", style="bold"),
            Text(f"{sehb_spread * 100:.1f} %" if sehb_spread is not None else "-", style="bold"),
            "",
            Text(f"{conv_spread * 100:.1f} %" if conv_spread is not None else "-", style="bold"),
            "",
        )
        console.print(comp)
        console.print(
            Text("stop: stopping distance [m]; decel.: mean [m/s^2]; spread: (max - min) / min"),
            style="dim",
        )
    line = range_line(result)
    if line is not None:
        console.print(line)
    report_end(console, result.checks, result.notices, integrator_line(stats, ".1f", " (main stop)"))
