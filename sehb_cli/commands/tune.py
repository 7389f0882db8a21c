"""``sehb tune``: the force controller for the spec's hardware."""

from pathlib import Path
from typing import Annotated

from sehb_cli import __version__
from sehb_cli.commands import frame as f


def tune(
    spec: f.SpecArg = None,
    output: Annotated[
        Path | None, f.output_option("Write the spec with the tuned [controller] (readable back).")
    ] = None,
    force: f.ForceOutputOpt = False,
    json_out: f.JsonOpt = False,
) -> None:
    """Tune the force controller for the spec's hardware: a fixed P gain and a gain scheduled on the
    estimated friction coefficient, each verified on the nonlinear model, compared side by side.

    Exit 0 when a controller meets the settling time below the onset of hunting, 1 when none does,
    2 on bad input.
    """
    from sehb_cli import io
    from sehb_cli.views import tune as view

    with f.Frame(json_out, outputs={"--output": output}, force=force, compiles=True) as frame:
        design = frame.design(spec)
        from sehb_cli import tune as engine  # the compiled core, once the spec is read

        result = engine.tune(design, progress=frame.progress("tune"))
        if output is not None:
            io.write_toml(
                output,
                engine.tuned_output(result, frame.raw(spec), str(output)),
                force=force,
                header=f"# Written by sehb {__version__} tune from {frame.source}: [controller] "
                f"{result.chosen.label}.\n\n",
            )
    frame.finish(result, view.render_tune, (output,), passed=result.chosen.feasible)
