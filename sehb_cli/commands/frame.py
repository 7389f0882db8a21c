"""The frame every command shares: its opening (output files refused before any work, the compile
notice, the spec read and resolved once), its errors (one ``error:`` line, the exit code, the
``--json`` error document) and its closing (the report or the JSON document, the files written,
the exit code of the verdict). Options every command reads the same way live here too.

A command is then: parse its options, call one engine function inside a :class:`Frame`, and
finish with its view (:mod:`sehb_cli.views`)::

    with Frame(json_out, outputs={"--csv": csv}, force=force, compiles=True) as frame:
        design = frame.design(spec)
        result = engine.run(design, options)
    frame.finish(result, view.render)
"""

from __future__ import annotations

import contextlib
import contextvars
import json
import math
import re
import sys
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, NoReturn

import typer
from rich.console import Console

from sehb_cli.errors import ExitCode, Interrupted, SehbError, UnitError, interrupted_by

if TYPE_CHECKING:
    from sehb_cli.io import LoadedSpec
    from sehb_cli.resolved import Design

# --- errors ------------------------------------------------------------------------------------

JSON_ERRORS = contextvars.ContextVar("json_errors", default=False)
"""Whether the command line asks for --json (so that a failure answers in JSON too)."""

_FIELD = re.compile(
    r"^(?:(?P<source>.+?\.toml|built-in prototype \(ifas-prototype\.toml\)): )?"
    r"(?P<field>--[\w-]+|[a-z_]+\.[a-z_][\w.]*)(?=[ :])"
)
"""The spec and the field or option an error message starts with ("FILE: vehicle.mass: ...")."""


def error_document(error: SehbError) -> dict[str, Any]:
    """The ``--json`` answer of a failure: ``{"error": {"code", "message", "field", "source"}}``."""
    message = str(error)
    found = _FIELD.match(message)
    return {
        "error": {
            "code": int(error.exit_code),
            "message": message,
            "field": error.field or (found.group("field") if found else None),
            "source": error.source or (found.group("source") if found else None),
        }
    }


def emit(error: SehbError, json_out: bool) -> int:
    """Report ``error``: its lines on stderr, the error document on stdout with ``--json``."""
    for line in str(error).splitlines() or ["unknown error"]:
        typer.echo(f"error: {line}", err=True)
    if json_out:
        typer.echo(json.dumps(error_document(error), indent=2))
    return int(error.exit_code)


def fail(error: SehbError, source: str | None = None) -> typer.Exit:
    """Report a SehbError of a command (see :func:`emit`); an engine's message about a spec field
    ("requirements.stopping_distance: ...") is prefixed with the spec it came from; one that starts
    with its own file ("events.toml: step.force: ...", a data file) is not."""
    text = str(error)
    own_file = re.match(r"\S+\.(?:toml|csv|json):", text)
    if (
        source is not None
        and not text.startswith(source)
        and not own_file
        and re.match(r"[a-z_]+\.[a-z_]+[ :]", text)
    ):
        error = type(error)(f"{source}: {text}", field=error.field, source=source)
    return typer.Exit(emit(error, JSON_ERRORS.get()))


# --- the compile notice ------------------------------------------------------------------------

_COMPILE_WATCH: list[Any] = []
"""The compile watch of this process, once a command that integrates has installed it."""


def watch_compiles() -> None:
    """Say on stderr when a command compiles part of the compiled core (a cache miss of numba's:
    once per installation and part; later runs load it from the cache) and, at the end of the
    command, how long compiling took (:func:`compile_report`). Each command compiles only what it
    runs; an engine about to hand its work to worker processes compiles (or loads) the parts in
    this process first, where it is said, so that the workers load them."""
    if _COMPILE_WATCH:
        return
    from sehb_cli.jit import CompileWatch
    from sehb_cli.model.cache import cache_notice

    notice = cache_notice()
    if notice is not None:  # numba then compiles anew in every run, and says nothing of it
        sys.stderr.write(notice + "\n")
        sys.stderr.flush()

    def first() -> None:
        if notice is not None:
            sys.stderr.write("compiling the model's parts this command runs (about 10 s; no disk cache)\n")
        else:
            sys.stderr.write("compiling the model's parts this command runs, once per install (about 10 s)\n")
        sys.stderr.flush()

    _COMPILE_WATCH.append(CompileWatch(first).install())


def compile_report() -> None:
    """``compiled in ... s`` on stderr after a command that compiled (and only then)."""
    for watch in _COMPILE_WATCH:
        if watch.compiled:
            sys.stderr.write(f"compiled in {watch.seconds:.1f} s\n")
            watch.reset()


# --- output ------------------------------------------------------------------------------------


def stdout() -> Console:
    """The report's console: the terminal's width; 80 columns in a pipe or a CI log (not the
    width of a terminal the pipe ends in), unless COLUMNS says otherwise."""
    import os

    console = _Report(highlight=False)
    if not console.is_terminal and not os.environ.get("COLUMNS", "").strip().isdigit():
        console = _Report(highlight=False, width=80)
    return console


class _Report(Console):
    """The report's console: a closed pipe ends the report, not the command (rich's own answer
    is exit 1); see :func:`report_out`."""

    def on_broken_pipe(self) -> None:
        self.quiet = True
        raise BrokenPipeError


def stderr() -> tuple[Console, bool]:
    """The progress console and whether it is plain (a pipe or CI: one line per step, no bar)."""
    import os

    err = Console(stderr=True, highlight=False)
    return err, not err.is_terminal or bool(os.environ.get("CI"))


def finite(value: Any) -> Any:
    """JSON has no infinity: non-finite floats become null."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite(v) for v in value]
    return value


@contextlib.contextmanager
def report_out() -> Iterator[None]:
    """Where a report is written to stdout: a reader that has gone (``| head``) is not a failure.
    The rest of the report goes nowhere and the command's exit code stays what its result says
    (typer's own answer to a closed pipe is exit 1, a failed design's code)."""
    try:
        yield
        sys.stdout.flush()
    except BrokenPipeError:
        _stdout_to_null()


def _stdout_to_null() -> None:
    """Point stdout at the null device, so that the interpreter's last flush at exit does not meet
    the closed pipe again ("Exception ignored ... BrokenPipeError")."""
    import os

    try:
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, sys.stdout.fileno())
        os.close(null)
    except (OSError, ValueError):  # a stdout without a descriptor (a test's capture)
        pass


def print_json(document: dict[str, Any]) -> None:
    typer.echo(json.dumps(finite(document), indent=2, allow_nan=False))


def progress_printer(command: str, json_out: bool) -> Callable[[str], None]:
    """``command: stage`` lines on stderr as an engine starts each stage (none with --json)."""

    def say(text: str) -> None:
        if not json_out:
            sys.stderr.write(f"{command}: {text}\n")
            sys.stderr.flush()

    return say


# --- the frame ---------------------------------------------------------------------------------


class Frame:
    """One command's opening and closing (see the module). ``outputs`` maps each file option
    ("--csv") to its path: refused before any work if it cannot be written or exists without
    ``force``. ``compiles``: the command runs the compiled core (the compile notice). ``plot``: a
    --plot file was asked for (matplotlib must be there). A :class:`SehbError` inside the frame
    ends the command with its line and exit code, prefixed with the spec it came from."""

    def __init__(
        self,
        json_out: bool = False,
        *,
        outputs: dict[str, Path | None] | None = None,
        force: bool = False,
        compiles: bool = False,
        plot: Path | None = None,
    ) -> None:
        self.json_out = json_out
        self.outputs = outputs or {}
        self.force = force
        self.compiles = compiles
        self.plot = plot
        self.source: str | None = None
        self.loaded: LoadedSpec | None = None

    def __enter__(self) -> Frame:
        from sehb_cli import io

        for watch in _COMPILE_WATCH:  # what this command compiles, not what was compiled before it in
            watch.reset()  # this process (a second command run in one process: a test, a notebook)
        try:  # before any work, the compilation included
            io.check_outputs(self.outputs, self.force)
        except SehbError as error:
            raise fail(error) from None
        if self.compiles:
            watch_compiles()
        if self.plot is not None:
            from sehb_cli import plots

            try:
                plots.require()
            except SehbError as error:
                raise fail(error) from None
        return self

    def __exit__(self, kind: Any, error: Any, trace: Any) -> bool:
        if isinstance(error, KeyboardInterrupt):  # typer would exit 130 without a word
            error = Interrupted(interrupted_by(error))
        if isinstance(error, SehbError):
            raise fail(error, self.source) from None
        return False

    def load(self, spec: Path | None) -> LoadedSpec:
        """The spec file (or the built-in prototype), validated."""
        from sehb_cli import io

        self.loaded = io.load_spec(spec)
        self.source = self.loaded.source
        return self.loaded

    def design(self, spec: Path | None) -> Design:
        """The spec read and resolved once (:class:`~sehb_cli.resolved.Design`), for every engine
        the command calls."""
        from sehb_cli.resolved import Design

        loaded = self.load(spec)
        return Design.of(loaded.spec, loaded.provenance)

    def raw(self, spec: Path | None) -> dict[str, Any]:
        """The spec as the user wrote it (for a spec written back with a section changed)."""
        from sehb_cli import io

        return io.parse_toml(io.prototype_text(), io.BUILTIN) if spec is None else io.read_toml(spec)

    def progress(self, command: str) -> Callable[[str], None]:
        return progress_printer(command, self.json_out)

    def finish(
        self,
        result: Any,
        render: Callable[[Console, Any, str], None],
        written: Sequence[Path | None] = (),
        passed: bool | None = None,
        extra: dict[str, Any] | None = None,
    ) -> NoReturn:
        """The result as JSON (with its source, and ``extra``) or as the command's report, then the
        files written; exit 0 when ``passed`` (default ``result.passed``), else 1."""
        source = self.source or ""
        with report_out():
            if self.json_out:
                document = result.to_dict()
                document["source"] = source
                document.update(extra or {})
                print_json(document)
            else:
                console = stdout()
                render(console, result, source)
                for path in written:
                    if path is not None:
                        console.print(f"wrote {path}")
        ok = result.passed if passed is None else passed
        raise typer.Exit(int(ExitCode.OK if ok else ExitCode.CHECK_FAILED))


# --- options read the same way by every command ---------------------------------------------------


def quantity(text: str | None, si: str, option: str) -> float | None:
    """Read a unit string given to an option ("5000N", "0.6 s"); errors name the option."""
    from sehb_cli.units import parse_quantity

    if text is None:
        return None
    try:
        return parse_quantity(text, si)
    except UnitError as exc:
        raise UnitError(f"{option}: {exc}") from None


def required(text: str, si: str, option: str) -> float:
    """A unit string given to an option that has no default."""
    value = quantity(text, si, option)
    assert value is not None
    return value


def check_choices(friction: str | None, direction: str) -> None:
    if friction not in (None, "constant", "state-dependent"):
        raise UnitError(f"--friction: '{friction}'; expected 'constant' or 'state-dependent'")
    if direction not in ("forward", "reverse"):
        raise UnitError(f"--direction: '{direction}'; expected 'forward' or 'reverse'")


def check_gain(gain: float) -> None:
    from sehb_cli.errors import ValidityError
    from sehb_cli.limits import GAIN_MAX, GAIN_MIN

    if not GAIN_MIN <= gain <= GAIN_MAX:
        raise ValidityError(
            f"--gain: {gain:.4g} 1/N; expected a gain from {GAIN_MIN:g} to {GAIN_MAX:g} 1/N such as 0.9e-3",
            field="--gain",
        )


def mu_change(text: str | None) -> tuple[float, float] | None:
    """``--mu-change TIME:MU`` read as (time [s], mu)."""
    if text is None:
        return None
    when, sep, value = text.partition(":")
    if not sep:
        raise UnitError(f"--mu-change: '{text}'; expected TIME:MU such as '0.4s:0.45'")
    try:
        mu = float(value)
    except ValueError:
        raise UnitError(
            f"--mu-change: '{value}' is not a number; expected TIME:MU such as '0.4s:0.45'"
        ) from None
    return required(when, "s", "--mu-change"), mu


SpecArg = Annotated[
    Path | None,
    typer.Argument(help="Spec file (TOML). Omitted: the built-in paper prototype.", show_default=False),
]
JsonOpt = Annotated[
    bool, typer.Option("--json", help="Print one JSON document (SI units) instead of tables.")
]
GainOpt = Annotated[
    str | None,
    typer.Option(
        "--gain",
        help="P gain K_R, e.g. '0.9e-3 1/N' (default: the spec's controller.gain).",
        show_default=False,
    ),
]
FrictionOpt = Annotated[
    str | None,
    typer.Option(
        "--friction",
        help="'constant' (mu_min, or --mu) or 'state-dependent' (default: the spec's friction.model).",
        show_default=False,
    ),
]
MuOpt = Annotated[
    float | None,
    typer.Option(
        "--mu", help="Constant friction coefficient (implies --friction constant).", show_default=False
    ),
]
DirectionOpt = Annotated[
    str,
    typer.Option(
        "--direction", help="'forward' loads the supporting cylinder's forward_side, 'reverse' the other."
    ),
]
PlotOpt = Annotated[
    Path | None,
    typer.Option("--plot", help="Write a PNG figure (needs the [plot] extra).", show_default=False),
]
ForceOpt = Annotated[bool, typer.Option("--force", help="Overwrite --csv and --plot files.")]
ForceOutputOpt = Annotated[bool, typer.Option("--force", help="Overwrite the --output file if it exists.")]
ForcePlotOpt = Annotated[bool, typer.Option("--force", help="Overwrite the --plot file if it exists.")]


def output_option(text: str) -> Any:
    """``-o/--output FILE`` with the command's help."""
    return typer.Option("-o", "--output", help=text, show_default=False)


def csv_option(text: str) -> Any:
    """``--csv FILE`` with the command's help."""
    return typer.Option("--csv", help=text, show_default=False)
