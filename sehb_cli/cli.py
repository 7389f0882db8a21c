"""The ``sehb`` command line: read a spec, call the engine, render. Nothing else happens here."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console

from sehb_cli import __version__
from sehb_cli.errors import ExitCode, SehbError

EXIT_CODES = """Exit codes: 0 every check passes; 1 a design check or requirement fails (the report
says which and by how much); 2 bad input (unreadable file, TOML syntax error, invalid field, unit
mismatch, bad option); 3 a simulation failed (diverged, step size underflow, non-finite state)."""

app = typer.Typer(
    name="sehb",
    help="Design, sizing and analysis of the Self-Energising Electro-Hydraulic Brake (SEHB) for rail "
    "vehicles. Without a SPEC every command uses the built-in paper prototype "
    "(configs/ifas-prototype.toml).\n\n" + EXIT_CODES,
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)

SpecArg = Annotated[
    Path | None,
    typer.Argument(help="Spec file (TOML). Omitted: the built-in paper prototype.", show_default=False),
]
JsonOpt = Annotated[
    bool, typer.Option("--json", help="Print one JSON document (SI units) instead of tables.")
]


def _version(value: bool) -> None:
    if value:
        typer.echo(f"sehb {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool, typer.Option("--version", callback=_version, is_eager=True, help="Print the version and exit.")
    ] = False,
) -> None:
    """SEHB design tool."""


def _stdout() -> Console:
    console = Console(highlight=False)
    if not console.is_terminal:  # pipes and CI logs: no terminal width to respect
        console = Console(highlight=False, width=110)
    return console


def _fail(error: SehbError) -> typer.Exit:
    for line in str(error).splitlines() or ["unknown error"]:
        typer.echo(f"error: {line}", err=True)
    return typer.Exit(int(error.exit_code))


def _finite(value: Any) -> Any:
    """JSON has no infinity: non-finite floats become null."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    return value


def _print_json(document: dict[str, Any]) -> None:
    typer.echo(json.dumps(_finite(document), indent=2, allow_nan=False))


@app.command()
def size(
    spec: SpecArg = None,
    json_out: JsonOpt = False,
    output: Annotated[
        Path | None,
        typer.Option(
            "-o",
            "--output",
            help="Write the resolved spec and the derived design as TOML (readable back as a spec).",
            show_default=False,
        ),
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Overwrite the --output file if it exists.")] = False,
) -> None:
    """Size the brake: forces, pressures, cylinders, springs, stiffness and the design checks.

    Exit 0 when every check passes, 1 when one fails, 2 on bad input.
    """
    from sehb_cli import io, render, sizing

    try:
        loaded = io.load_spec(spec)
        result = sizing.size(loaded.spec)
        if output is not None:
            io.write_toml(
                output,
                design_document(result, loaded.source),
                force=force,
                header=f"# Written by sehb {__version__} size from {loaded.source}.\n"
                "# Inputs resolved in SI units (gauge pressures); [design] is derived "
                "output, ignored when read back.\n\n",
            )
    except SehbError as error:
        raise _fail(error) from None
    if json_out:
        document = result.to_dict()
        document["source"] = loaded.source
        document["defaults"] = list(loaded.defaults)
        _print_json(document)
    else:
        console = _stdout()
        render.render_sizing(console, result, loaded.source, loaded.defaults, loaded.default_sections)
        if output is not None:
            console.print(f"wrote {output}")
    raise typer.Exit(int(ExitCode.OK if result.passed else ExitCode.CHECK_FAILED))


def design_document(result: Any, source: str) -> dict[str, Any]:
    """The resolved spec plus a [design] table of the derived quantities and checks (SI)."""
    from sehb_cli.sizing import spec_to_dict

    document = spec_to_dict(result.spec)
    document["design"] = {
        "source": source,
        "passed": result.passed,
        "quantities": {
            q.name: {"value": q.value, "unit": q.unit, "source": q.source} for q in result.quantities.values()
        },
        "checks": {
            c.name: {
                "passed": c.passed,
                "value": c.value,
                "limit": c.limit,
                "margin": c.margin if math.isfinite(c.margin) else 1e300,
            }
            for c in result.checks
        },
    }
    return document


def main() -> None:
    """Console-script entry point."""
    try:
        app()
    except KeyboardInterrupt:
        typer.echo("interrupted", err=True)
        sys.exit(130)
