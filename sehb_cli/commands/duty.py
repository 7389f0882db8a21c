"""``sehb duty``: repeated stops and a drag braking, the disc temperature over them."""

from pathlib import Path
from typing import Annotated

import typer

from sehb_cli.commands import frame as f


def duty(
    spec: f.SpecArg = None,
    stops: Annotated[
        int | None,
        typer.Option(
            "--stops", help="Repeated stops (default: the spec's [duty], else 10).", show_default=False
        ),
    ] = None,
    speed: Annotated[
        str | None,
        typer.Option("--speed", help="Speed at each brake command (default: max_speed).", show_default=False),
    ] = None,
    dwell: Annotated[
        str | None,
        typer.Option(
            "--dwell", help="Time at standstill between the stops (default: 120 s).", show_default=False
        ),
    ] = None,
    drag_slope: Annotated[
        str | None,
        typer.Option(
            "--drag-slope",
            help="Down-gradient of the drag braking, e.g. '4 %' (default: requirements.slope; 0: none).",
            show_default=False,
        ),
    ] = None,
    drag_speed: Annotated[
        str | None,
        typer.Option("--drag-speed", help="Speed held in the drag (default: 80 km/h).", show_default=False),
    ] = None,
    drag_distance: Annotated[
        str | None,
        typer.Option("--drag-distance", help="Distance of the drag (default: 10 km).", show_default=False),
    ] = None,
    fade: Annotated[
        str,
        typer.Option(
            "--fade",
            help="Fade law: 'auto' (the spec's, else an illustrative one), 'spec', 'illustrative', 'none'.",
        ),
    ] = "auto",
    coupled: Annotated[
        bool,
        typer.Option(
            "--coupled/--force-source",
            help="Run the SEHB's stops through the whole brake model of 'sehb stop' (slower), or with "
            "the brake as a force source (default).",
        ),
    ] = False,
    csv: Annotated[Path | None, f.csv_option("Write both brakes' temperature trajectories.")] = None,
    plot: f.PlotOpt = None,
    json_out: f.JsonOpt = False,
    force: f.ForceOpt = False,
) -> None:
    """Thermal duty of the disc: repeated stops and a drag braking, SEHB against a conventional calliper.

    Reports the disc temperatures stop after stop and in the drag against
    requirements.max_disc_temperature, the stopping distances as mu fades, and the closed forms
    beside them. Exit 0 when the duty meets the requirements, 1 when not, 2 on bad input, 3 when
    an integration fails.
    """
    from sehb_cli import io
    from sehb_cli.views import duty as view

    outputs = {"--csv": csv, "--plot": plot}
    with f.Frame(json_out, outputs=outputs, force=force, compiles=True, plot=plot) as frame:
        design = frame.design(spec)
        from sehb_cli import duty as engine  # the compiled core, once the spec is read

        options = engine.DutyOptions(
            stops=stops,
            stop_speed=f.quantity(speed, "m/s", "--speed"),
            dwell=f.quantity(dwell, "s", "--dwell"),
            drag_slope=f.quantity(drag_slope, "1", "--drag-slope"),
            drag_speed=f.quantity(drag_speed, "m/s", "--drag-speed"),
            drag_distance=f.quantity(drag_distance, "m", "--drag-distance"),
            fade=fade,  # type: ignore[arg-type]
            coupled=coupled,
        )
        err, plain = f.stderr()
        if plain:
            result = engine.duty(design, options, progress=lambda text: err.print(text))
        else:
            with err.status("duty") as status:
                result = engine.duty(design, options, progress=lambda text: status.update(text))
        if csv is not None:
            io.write_csv(csv, result.table(), result.units(), force=force)
        if plot is not None:
            from sehb_cli import plots

            plots.duty_figure(result, plot, force=force, title=f"SEHB thermal duty ({frame.source})")
    frame.finish(result, view.render_duty, (csv, plot))
