"""``sehb design``: the hardware the spec leaves open, searched until a design passes the gate."""

from pathlib import Path
from typing import Annotated, Any

import typer

from sehb_cli import __version__
from sehb_cli.commands import frame as f


def design(
    spec: Annotated[
        Path, typer.Argument(help="Spec file (TOML): the requirements, and any hardware to keep.")
    ],
    output: Annotated[Path | None, f.output_option("Write the design as a spec (readable back).")] = None,
    force: f.ForceOutputOpt = False,
    gear_ratios: Annotated[
        str | None,
        typer.Option(
            "--gear-ratios",
            help="Gear ratios to search, e.g. '1.6,1.8,2.0' (default: 1.4 to 3.2).",
            show_default=False,
        ),
    ] = None,
    json_out: f.JsonOpt = False,
    verbose: Annotated[
        bool, typer.Option("--verbose", help="Give every candidate's reason in full (else one line each).")
    ] = False,
) -> None:
    """Design the brake: search the hardware the spec leaves open (gear ratio, valve kind and size,
    cylinders, actuator spring, hydraulic chain) and tune its controller (for four 2/2 seat valves:
    choose the switching law), until a design passes every requirement of sehb check.

    Exit 0 with a design, 1 when none passes or the requirements conflict (the report names them and
    the smallest change that resolves them), 2 on bad input.
    """
    from sehb_cli import io
    from sehb_cli.sizing import spec_to_dict
    from sehb_cli.views import design as view
    from sehb_cli.views.common import shorten

    with f.Frame(json_out, outputs={"--output": output}, force=force, compiles=True) as frame:
        ratios = None if gear_ratios is None else _ratios(gear_ratios)
        loaded = frame.load(spec)
        from sehb_cli import design as engine  # the compiled core, once the spec is read

        defaults = engine.open_defaults(loaded.defaults, frame.raw(spec))

        def progress(done: int, total: int, c: Any) -> None:
            if not json_out:
                head = f"[{done}/{total}] i_L {c.gear_ratio:g}, valve {view.valve_text(c)}: "
                state = "pass" if c.passed else shorten(c.reason or c.stage, 80 - len(head))
                typer.echo(head + state, err=True)

        result = engine.design(
            loaded.spec,
            defaults,
            loaded.default_sections,
            loaded.source,
            progress,
            ratios=engine.GEAR_RATIOS if ratios is None else ratios,
        )
        if output is not None and result.spec is not None:
            io.write_toml(
                output,
                spec_to_dict(result.spec),
                force=force,
                header=f"# Written by sehb {__version__} design from {loaded.source} (SI units, gauge "
                f"pressures).\n# Objective: {result.objective}.\n\n",
            )

    def render(console: Any, res: Any, src: str) -> None:
        view.render_design(console, res, src, verbose=verbose)

    frame.finish(result, render, (output if result.passed else None,))


def _ratios(text: str) -> tuple[float, ...]:
    """``--gear-ratios '1.6,1.8,2.0'`` read and checked."""
    try:
        ratios = tuple(float(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise f.UnitError(f"--gear-ratios: '{text}'; expected numbers such as '1.6,1.8,2.0'") from None
    if not ratios or any(not 0.5 <= r <= 10 for r in ratios):
        raise f.UnitError(f"--gear-ratios: '{text}'; expected gear ratios between 0.5 and 10")
    return ratios
