"""The report of ``sehb simulate``: the step response's events and metrics, the checks, a terminal plot."""

from __future__ import annotations

from rich.console import Console
from rich.text import Text

from sehb_cli.views.common import (
    integrator_line,
    metric_text,
    metrics_table,
    plot_width,
    report_end,
    terminal_plot,
)

METRIC_ROWS = (
    # name, label, SI unit for display
    ("time_to_contact", "Pads touch the disc", "s"),
    ("time_to_breakaway", "Supporting piston breaks away", "s"),
    ("time_to_first_force", "First force (2 % of step)", "s"),
    ("time_to_accumulator_block", "HP accumulator on block", "s"),
    ("rise_time_10_90", "Rise time 10-90 %", "s"),
    ("time_to_band", "Enters the settling band", "s"),
    ("settling_time", "Settling time (stays in band)", "s"),
    ("steady", "Steady (in band, no oscillation left)", "bool"),
    ("tail_peak_to_peak", "Peak-to-peak in the tail", "%"),
    ("oscillation_frequency", "Oscillation frequency", "Hz"),
    ("overshoot", "Overshoot, measured force", "%"),
    ("overshoot_braking", "Overshoot, braking force F_brake/i_L", "%"),
    ("steady_state_error", "Steady-state error", "%"),
    ("final_support_force", "Supporting force (measured) at end", "N"),
    ("final_braking_force", "Braking force F_brake/i_L at end", "N"),
    ("final_friction_force", "Friction force at end", "N"),
    ("final_normal_force", "Normal force at end", "N"),
    ("final_mu", "Friction coefficient at end", "1"),
    ("peak_support_pressure", "Peak supporting pressure", "Pa"),
    ("peak_hp_pressure", "Peak high-pressure line", "Pa"),
    ("peak_actuator_pressure", "Peak actuator pressure (piston face)", "Pa"),
    ("valve_saturated_time", "Time with the valve saturated", "s"),
)


def render_step_response(console: Console, response, source: str) -> None:
    """The report of ``sehb simulate``: what ran, the metrics, a terminal plot, checks, a verdict."""
    o, stats = response.options, response.integrator
    friction = (
        f"constant mu = {response.params.mu:g}" if response.params.mu is not None else "state-dependent mu"
    )
    console.print(Text.assemble(("SEHB step response", "bold"), f"  {source}"))
    console.print(
        f"step {o.step:,.0f} N at t = 0 from a released brake, gain "
        f"{response.params.gain:g} 1/N, {friction}, {o.direction} travel, sliding speed "
        f"{response.params.sliding_speed:.2f} m/s, {o.t_end:g} s"
    )
    console.print(metrics_table("Response", METRIC_ROWS, response.metrics, metric_text))
    console.print(
        terminal_plot(
            response.t,
            response.signals["support_force"],
            response.signals["opening"],
            o.step,
            width=plot_width(console),
        )
    )
    report_end(console, response.checks, response.notices, integrator_line(stats))


"""Columns of a terminal plot beside its grid: the left axis labels (8) and the right ones (6)."""
