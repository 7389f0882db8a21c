"""``sehb stop``: a whole stop from speed to standstill, the brake coupled to the vehicle."""

from pathlib import Path
from typing import Annotated

import typer

from sehb_cli.commands import frame as f


def stop(
    spec: f.SpecArg = None,
    speed: Annotated[
        str | None,
        typer.Option(
            "--speed",
            help="Speed at the brake command, e.g. '80 km/h' (default: max_speed).",
            show_default=False,
        ),
    ] = None,
    delay: Annotated[
        str,
        typer.Option(
            "--delay", help="Delay of the superior control unit from the command to the force reference."
        ),
    ] = "0 s",
    gain: f.GainOpt = None,
    friction: f.FrictionOpt = None,
    mu: f.MuOpt = None,
    direction: f.DirectionOpt = "forward",
    compare: Annotated[
        bool,
        typer.Option(
            "--compare/--no-compare",
            help="Also stop at mu_min, mid-range and mu_max, each with the SEHB and with a conventional "
            "calliper that holds the normal force.",
        ),
    ] = True,
    fault: Annotated[
        list[str] | None,
        typer.Option(
            "--fault",
            help="A fault, 'KIND:component@start=magnitude' (repeatable; start 'command', 'hold', a time "
            "or a speed), e.g. 'stuck_at:valve@0 s=0' (docs/faults.md). No comparison with a fault.",
            show_default=False,
        ),
    ] = None,
    jobs: Annotated[int, typer.Option("--jobs", min=1, help="Processes for the comparison stops.")] = 2,
    rtol: Annotated[float, typer.Option("--rtol", help="Relative tolerance of the integrator.")] = 1e-4,
    csv: Annotated[Path | None, f.csv_option("Write every state and signal over the stop.")] = None,
    plot: f.PlotOpt = None,
    json_out: f.JsonOpt = False,
    force: f.ForceOpt = False,
) -> None:
    """Simulate a whole stop from speed to standstill: the brake coupled to the vehicle.

    Reports the stopping distance against the requirement, the equivalent response time (t_a + t_b/2)
    against the one the sizing assumed, deceleration, friction coefficient, pad pressure, energy and
    power per disc, the disc temperatures, and the same stop with a conventional calliper over the
    friction range. The checks hold over the spec's friction range: at mu_min and mu_max (and the
    state-dependent model's stop), each at its worst case, unless --mu or --friction pins one.
    Exit 0 when the stop meets the requirements, 1 when not, 2 on bad input, 3 when the integration fails.
    """
    from sehb_cli import io
    from sehb_cli.views import stop as view

    outputs = {"--csv": csv, "--plot": plot}
    with f.Frame(json_out, outputs=outputs, force=force, compiles=True, plot=plot) as frame:
        design = frame.design(spec)
        from sehb_cli import stop as engine  # the compiled core, once the spec is read

        f.check_choices(friction, direction)
        options = engine.StopOptions(
            speed=f.quantity(speed, "m/s", "--speed"),
            delay=f.quantity(delay, "s", "--delay") or 0.0,
            gain=f.quantity(gain, "1/N", "--gain"),
            friction=("constant" if mu is not None else friction),  # type: ignore[arg-type]
            mu=mu,
            direction=direction,  # type: ignore[arg-type]
            rtol=rtol,
            compare=compare and not fault,
            faults=tuple(fault or ()),
        )
        result = engine.stop(design, options, jobs=jobs)
        result.notices.append(design.initial_state)
        if csv is not None:
            io.write_csv(csv, result.run.table(), result.run.units(), force=force)
        if plot is not None:
            from sehb_cli import plots

            plots.stop_figure(result, plot, force=force, title=f"SEHB stop ({frame.source})")
    frame.finish(result, view.render_stop, (csv, plot))
