"""``sehb fit``: spec values that were not measured, fitted to what was."""

from pathlib import Path
from typing import Annotated

import typer

from sehb_cli import __version__
from sehb_cli.commands import frame as f

StepAtOpt = Annotated[
    str | None,
    typer.Option(
        "--step-at",
        metavar="TIME",
        help="When the step was applied on the CSV's clock, or 'auto' (the default with a CSV, "
        "unless a data file's [step] at gives it): fitted, from the data's onset.",
        show_default=False,
    ),
]
SensorOpt = Annotated[
    list[str],
    typer.Option(
        "--sensor",
        metavar="SIGNAL: delay, lag",
        help="Fit a pure delay and/or a first-order lag of a signal's sensor, e.g. "
        "'support_force: delay, lag' (0 to 50 ms), or declare one known: 'p_hp: lag = 2 ms' "
        "(a logger's anti-alias filter; 'lag = 0 ms' for point samples: a record of 2 ms or "
        "coarser is not passed until each signal's is declared or fitted). Repeatable.",
        show_default=False,
    ),
]
NoiseOpt = Annotated[
    list[str],
    typer.Option(
        "--noise",
        metavar="SIGNAL = VALUE",
        help="A signal's noise, one standard deviation, e.g. 'support_force = 50 N' (default: "
        "estimated from the data before the step, or a high-pass of the record). Repeatable.",
        show_default=False,
    ),
]
AllowOpt = Annotated[
    bool,
    typer.Option(
        "--allow-undetermined",
        help="Exit 0 although a value is not determined by the data (-o still keeps its start value).",
    ),
]


def fit(
    spec: f.SpecArg = None,
    data: Annotated[
        list[Path],
        typer.Option(
            "--data",
            metavar="FILE",
            help="Measured data: a CSV time series (t [s] and any columns simulate --csv writes, units "
            "in the header) or a TOML of [step], [events], [limits], [fit]. Repeatable.",
            show_default=False,
        ),
    ] = [],  # noqa: B006 - typer reads the default
    param: Annotated[
        list[str],
        typer.Option(
            "--param",
            metavar="FIELD",
            help="A spec field to fit, 'section.field' or 'section.field = LOW : HIGH unit' (default "
            "bounds: the value / 5 to x 5). Repeatable; adds to a data file's [fit] parameters, "
            "and replaces its entry of the same field.",
            show_default=False,
        ),
    ] = [],  # noqa: B006
    step: Annotated[
        str | None,
        typer.Option(
            "--step",
            metavar="FORCE",
            help="The step applied, e.g. 5000N (or [step] force in a data file).",
            show_default=False,
        ),
    ] = None,
    step_at: StepAtOpt = None,
    sensor: SensorOpt = [],  # noqa: B006 - typer reads the default
    noise: NoiseOpt = [],  # noqa: B006
    allow_undetermined: AllowOpt = False,
    signal: Annotated[
        list[str],
        typer.Option(
            "--signal",
            metavar="NAME",
            help="Fit only these CSV columns (default: every signal column).",
            show_default=False,
        ),
    ] = [],  # noqa: B006
    starts: Annotated[
        int | None,
        typer.Option(
            "--starts",
            help="Starts of the local fit (the spec's values, then the best of a screen).",
            show_default=False,
        ),
    ] = None,
    seed: Annotated[
        int, typer.Option("--seed", min=0, help="Seed of the screen that picks the starts (>= 0).")
    ] = 0,
    output: Annotated[
        Path | None, f.output_option("Write the spec with the fitted values and a [calibration] table.")
    ] = None,
    plot: f.PlotOpt = None,
    json_out: f.JsonOpt = False,
    force: Annotated[bool, typer.Option("--force", help="Overwrite the --output and --plot files.")] = False,
) -> None:
    """Fit spec values that were not measured to what was: time series, event times, limits.

    Bounded nonlinear least squares on the logarithms of the parameters, several starts; each
    value with its 95 % interval and whether the data determine it; the residuals tested against
    each signal's noise, and a lag on each sensor tried (a logger's anti-alias filter left out).
    Exit 0 when the fit converged, met every event and limit, left no value at a bound or not
    determined (unless --allow-undetermined), its residuals are noise and no sensor lag explains
    the data better (a coarse record's lags declared); 1 when not ("the model does not explain the
    data" names the signal and the time); 2 on bad input; 3 when no run could be integrated.
    """
    import datetime

    from sehb_cli import fit as engine
    from sehb_cli import fitdata, io
    from sehb_cli.views import fit as view

    outputs = {"-o": output, "--plot": plot}
    with f.Frame(json_out, outputs=outputs, force=force, compiles=True, plot=plot) as frame:
        if starts is not None and not 1 <= starts <= 20:
            raise f.UnitError(f"--starts: {starts}; expected a whole number from 1 to 20", field="--starts")
        design = frame.design(spec)
        step_value = f.quantity(step, "N", "--step")
        auto = step_at is not None and step_at.strip().lower() == "auto"
        at = "auto" if auto else f.quantity(step_at, "s", "--step-at")
        measured = fitdata.read_all(
            list(data), list(param), step_value, at, list(signal), list(sensor), list(noise)
        )
        parameters = [fitdata.parse_parameter(text, design.spec) for text in measured.parameters]
        result = engine.fit(
            design,
            parameters,
            measured.data,
            starts=starts or measured.starts or 3,
            seed=seed,
            allow_undetermined=allow_undetermined,
            progress=frame.progress("fit"),
        )
        if output is not None:
            table = engine.calibration_table(
                result, datetime.date.today().isoformat(), f"sehb {__version__} fit"
            )
            kept = engine.written_combinations(result)
            result.notices.extend(kept)
            if kept:
                table["warnings"] = kept
            io.write_toml(
                output,
                engine.fitted_document(frame.raw(spec), result, table),
                force=force,
                header=f"# Written by sehb {__version__} fit from {frame.source}: fitted "
                f"{', '.join(p.name for p in result.parameters)} ([calibration]).\n\n",
            )
        if plot is not None:
            from sehb_cli import plots

            plots.fit_figure(result, plot, force=force, title=f"SEHB fit ({frame.source})")
    frame.finish(result, view.render_fit, (output, plot))
