"""``sehb simulate``: the closed-loop step response of the nonlinear brake model."""

import math
from pathlib import Path
from typing import Annotated

import typer

from sehb_cli.commands import frame as f


def simulate(
    spec: f.SpecArg = None,
    step: Annotated[
        str | None,
        typer.Option(
            "--step",
            help="Supporting-force reference stepped at t = 0, "
            "e.g. 5000N. Default: the design supporting force of the sizing.",
            show_default=False,
        ),
    ] = None,
    t_end: Annotated[str, typer.Option("--t-end", help="Simulated time after the step.")] = "0.6 s",
    gain: f.GainOpt = None,
    friction: f.FrictionOpt = None,
    mu: f.MuOpt = None,
    mu_change: Annotated[
        str | None,
        typer.Option(
            "--mu-change",
            help="Change the friction coefficient during braking, TIME:MU, e.g. '0.4s:0.45'.",
            show_default=False,
        ),
    ] = None,
    speed: Annotated[
        str | None,
        typer.Option(
            "--speed", help="Vehicle speed, e.g. '80 km/h' (default: max_speed).", show_default=False
        ),
    ] = None,
    direction: f.DirectionOpt = "forward",
    method: Annotated[
        str, typer.Option("--method", help="Integrator: rodas4 (stiff, default), dopri5, rk4.")
    ] = "rodas4",
    rtol: Annotated[
        float,
        typer.Option(
            "--rtol",
            help="Relative tolerance of the integrator (absolute: rtol times each state's typical size).",
        ),
    ] = 1e-5,
    max_step: Annotated[
        str | None,
        typer.Option("--max-step", help="Largest step, e.g. '1 ms' (the step of rk4).", show_default=False),
    ] = None,
    valve_open: Annotated[
        float | None,
        typer.Option(
            "--valve-open",
            help="Open loop: hold the valve at this opening (-1..1), no controller.",
            show_default=False,
        ),
    ] = None,
    csv: Annotated[Path | None, f.csv_option("Write every state and signal over time.")] = None,
    plot: f.PlotOpt = None,
    json_out: f.JsonOpt = False,
    force: f.ForceOpt = False,
) -> None:
    """Simulate the closed-loop step response of the nonlinear brake model.

    Exit 0 when the response meets the spec's requirements, 1 when it does not, 2 on bad input,
    3 when the integration fails.
    """
    from sehb_cli import io
    from sehb_cli.views import simulate as view

    outputs = {"--csv": csv, "--plot": plot}
    with f.Frame(json_out, outputs=outputs, force=force, compiles=True, plot=plot) as frame:
        design = frame.design(spec)
        from sehb_cli.simulate import StepOptions, step_response  # the compiled core, once the spec is read

        f.check_choices(friction, direction)
        step_value = f.quantity(step, "N", "--step")
        options = StepOptions(
            step=design.support_force if step_value is None else step_value,
            t_end=f.quantity(t_end, "s", "--t-end") or 0.0,
            gain=f.quantity(gain, "1/N", "--gain"),
            friction=("constant" if mu is not None else friction),  # type: ignore[arg-type]
            mu=mu,
            mu_change=f.mu_change(mu_change),
            speed=f.quantity(speed, "m/s", "--speed"),
            direction=direction,  # type: ignore[arg-type]
            method=method,
            rtol=rtol,
            max_step=math.inf if max_step is None else f.required(max_step, "s", "--max-step"),
            valve_open=valve_open,
        )
        if method == "dopri5":  # 3 min for 0.3 s on 2 loaded cores, and not a word of it before
            frame.progress("simulate")(
                "dopri5 is explicit: the stiff brake holds it to steps of a few microseconds, so a step "
                "response takes minutes (rodas4, the default, takes seconds)"
            )
        response = step_response(design, options)
        response.notices.append(design.initial_state)
        if csv is not None:
            io.write_csv(csv, response.table(), response.units(), force=force)
        if plot is not None:
            from sehb_cli import plots

            plots.step_response_figure(
                response, plot, force=force, title=f"SEHB step response ({frame.source})"
            )
    frame.finish(response, view.render_step_response, (csv, plot))
