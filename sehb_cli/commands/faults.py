"""``sehb faults``: every single fault of the brake simulated in a stop, ranked by stopping distance."""

from typing import Annotated

import typer

from sehb_cli.commands import frame as f


def faults(
    spec: f.SpecArg = None,
    fault: Annotated[
        list[str] | None,
        typer.Option(
            "--fault",
            help="Only these faults, 'KIND:component@start=magnitude' (repeatable); default the catalogue "
            "with the spec's [[faults]].",
            show_default=False,
        ),
    ] = None,
    jobs: Annotated[
        int, typer.Option("--jobs", min=1, help="Processes: the friction cases, then shares of the faults.")
    ] = 2,
    scheduler: Annotated[
        str | None,
        typer.Option(
            "--scheduler",
            help="Address of a Dask scheduler (tcp://host:8786) to run the chunks on, as sweep does; needs "
            "the distributed extra.",
            show_default=False,
        ),
    ] = None,
    rtol: Annotated[float, typer.Option("--rtol", help="Relative tolerance of the integrator.")] = 1e-4,
    json_out: f.JsonOpt = False,
) -> None:
    """Single failures: the nominal stop, then every single fault at mu_min and mu_max.

    Each fault (valve, controller, sensors, hydraulics, mechanics; docs/faults.md) runs at the
    brake command and in the hold, the worse kept, for one brake unit. The table gives the force
    left, the stopping distance and its increase, the vehicle's stop with that one unit faulty,
    whether the brake still decelerates, the time to a safe state, what detects the fault and the
    adhesion it demands (flagged beyond the spec's adhesion_limit, or TSI's 0.15), longest stop
    first; the first lines answer whether a single failure can remove the deceleration and which
    gives the longest stop.
    Exit 0 when the spec's [requirements.faults] hold (or it has none), 1 when not, 2 on bad input,
    3 when an integration fails.
    """
    with f.Frame(json_out, compiles=True) as frame:
        design = frame.design(spec)
        from sehb_cli import faults as engine
        from sehb_cli.stop import StopOptions

        StopOptions(rtol=rtol).validate()
        chosen = [engine.parse(text) for text in fault] if fault else None
        result = engine.table(design, chosen, rtol=rtol, jobs=jobs, scheduler=scheduler)
        from sehb_cli.views import faults as view

    frame.finish(result, view.render_faults)
