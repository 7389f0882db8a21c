"""The ``sehb`` command line: the command group, its error contract, and the commands registered.

Each command lives in its own module of :mod:`sehb_cli.commands` (options, one engine call, its
view); this module holds what they share at the outermost edge: every error ends in one
``error:`` line and a documented exit code, never a traceback."""

import sys

try:  # Ctrl-C while the command line's own imports load (a second or so): one line, exit 130
    import signal
    import warnings
    from typing import Annotated, Any

    import typer
    from typer.core import TyperGroup

    try:  # typer carries its own copy of click from 0.20 on
        from typer._click import exceptions as click_errors
    except ImportError:  # pragma: no cover - older typer on click
        from click import exceptions as click_errors  # type: ignore[no-redef]

    from sehb_cli import __version__
    from sehb_cli.commands import (
        check,
        compare_valves,
        design,
        duty,
        faults,
        fit,
        schema,
        simulate,
        size,
        stability,
        stop,
        sweep,
        train,
        tune,
    )
    from sehb_cli.commands.frame import JSON_ERRORS, compile_report, emit
    from sehb_cli.errors import (
        ExitCode,
        Interrupted,
        SehbError,
        Terminated,
        interrupt_in,
        interrupted_by,
        unexpected,
    )
except (KeyboardInterrupt, RuntimeError) as exc:  # pragma: no cover - driven by a subprocess test
    if not isinstance(exc, KeyboardInterrupt) and not isinstance(exc.__cause__, KeyboardInterrupt):
        raise  # a RuntimeError that is no interrupt (Python 3.11 wraps one raised in __set_name__)
    sys.stderr.write("error: interrupted (Ctrl-C)\n")
    exec("pass", {})  # see forget_caught_interrupt
    raise SystemExit(130) from None

# The engine modules (numpy, scipy, pydantic, pint behind them) are imported inside the commands,
# so that `sehb --help` and option errors answer at once.

EXIT_CODES = """Exit codes: 0 every check passes; 1 a design check or requirement fails (the report
says which and by how much); 2 bad input (unreadable file, TOML syntax error, invalid field, unit
mismatch, bad option); 3 a simulation failed (diverged, step size underflow, non-finite state); 4 an
internal error (a bug; please report it); 130 interrupted (Ctrl-C)."""


class Commands(TyperGroup):
    """The command group with the error contract at its edge, for a shell and a test runner alike.

    Every error ends in ``error: ...`` lines on stderr and a documented exit code: option and
    usage errors of click (``--jobs 0``) in one line with exit 2, not a usage block; an arithmetic
    or linear-algebra failure that an input drove the numerics into as bad input (exit 2); anything
    else as an internal error (exit 4) in one line. With ``--json`` stdout carries
    ``{"error": {"code", "message", "field", "source"}}`` as well. Numeric warnings (overflow in
    a model evaluated far outside its range) are not shown: what they warn of is reported as an
    error or a failing check.
    """

    def main(  # type: ignore[override]
        self,
        args: list[str] | None = None,
        prog_name: str | None = None,
        complete_var: str | None = None,
        standalone_mode: bool = True,
        **extra: Any,
    ) -> Any:
        argv = list(sys.argv[1:] if args is None else args)
        json_out = "--json" in argv
        token = JSON_ERRORS.set(json_out)
        code: int
        with warnings.catch_warnings(), LostInterrupts() as lost:
            warnings.simplefilter("ignore", RuntimeWarning)
            try:
                code = super().main(argv, prog_name, complete_var, standalone_mode=False, **extra) or 0
            except click_errors.NoArgsIsHelpError as exc:  # `sehb` alone: the help, then why exit 2
                exc.show()
                error = SehbError(
                    "no command given; expected one of the commands listed above, such as 'sehb size'"
                )
                error.exit_code = ExitCode.BAD_INPUT
                code = emit(error, json_out)
            except click_errors.ClickException as exc:
                code = _usage_error(exc, argv, json_out)
            except typer.Abort as exc:  # click's word for an interrupt it caught
                code = emit(Interrupted(interrupted_by(exc.__cause__ or exc.__context__ or exc)), json_out)
            except SehbError as exc:
                code = emit(exc, json_out)
            except Exception as exc:  # noqa: BLE001 - the last line of defence
                interrupt = interrupt_in(exc)  # a Ctrl-C Python 3.11 wrapped in a RuntimeError
                error = Interrupted(interrupted_by(interrupt)) if interrupt else unexpected(exc)
                code = emit(error, json_out)
            finally:
                JSON_ERRORS.reset(token)
                compile_report()
            if lost.interrupt is not None and code != ExitCode.INTERRUPTED:  # stderr only: the
                code = emit(Interrupted(interrupted_by(lost.interrupt)), False)  # report is whole
        if code == ExitCode.INTERRUPTED:
            forget_caught_interrupt()
        if standalone_mode:
            sys.exit(code)
        return code

    def make_context(self, *args: Any, **kwargs: Any) -> Any:
        """Parse the options; an interrupt here (typer's own lazy imports) is said in one line
        (typer alone exits 130 without a word)."""
        try:
            return super().make_context(*args, **kwargs)
        except KeyboardInterrupt as exc:
            raise Interrupted(interrupted_by(exc)) from None

    def invoke(self, ctx: Any) -> Any:
        """Run the command; an interrupt that reaches here (Ctrl-C while a command's own imports
        load, before its frame) is said in one line."""
        try:
            return super().invoke(ctx)
        except KeyboardInterrupt as exc:
            raise Interrupted(interrupted_by(exc)) from None


class LostInterrupts:
    """While a command runs: a Ctrl-C or SIGTERM whose KeyboardInterrupt is raised where Python
    cannot pass it on (a ``__del__`` or a weakref callback, run by the garbage collector at any
    line) is kept instead of printed ("Exception ignored in ..."), so that the command, which ran
    on, still ends as interrupted (one line, exit 130) rather than with its own exit code. Other
    unraisable exceptions go to the hook that was there before."""

    def __init__(self) -> None:
        self.interrupt: KeyboardInterrupt | None = None
        self._previous: Any = None

    def __enter__(self) -> "LostInterrupts":
        self._previous = sys.unraisablehook
        sys.unraisablehook = self._hook
        return self

    def _hook(self, unraisable: Any) -> None:
        if isinstance(unraisable.exc_value, KeyboardInterrupt):
            self.interrupt = self.interrupt or unraisable.exc_value
        else:
            self._previous(unraisable)

    def __exit__(self, *exc: Any) -> None:
        sys.unraisablehook = self._previous


def _usage_error(exc: Any, argv: list[str], json_out: bool) -> int:
    """One line for an option or usage error of click: the option, the value given, what is
    expected and the help to read."""
    message = " ".join(exc.format_message().split())
    field = None
    param = getattr(exc, "param", None)
    if param is not None and getattr(param, "opts", None):
        field = param.opts[0]
        given = _given(argv, param.opts)
        if isinstance(exc, click_errors.BadParameter) and given is not None:
            reason = " ".join(str(exc.message).split())
            message = f"{field}: {given!r}: {reason[:1].lower()}{reason[1:]}"
    context = getattr(exc, "ctx", None)
    if context is not None:
        message += f" (see '{context.command_path} --help')"
    error = SehbError(message, field=field)
    error.exit_code = ExitCode.BAD_INPUT
    return emit(error, json_out)


def _given(argv: list[str], opts: list[str]) -> str | None:
    """The value given to an option on the command line (the last one, as click reads it)."""
    value = None
    for i, arg in enumerate(argv):
        if arg in opts and i + 1 < len(argv):
            value = argv[i + 1]
        for opt in opts:
            if opt.startswith("--") and arg.startswith(opt + "="):
                value = arg[len(opt) + 1 :]
    return value


app = typer.Typer(
    cls=Commands,
    name="sehb",
    help="Design, sizing and analysis of the Self-Energising Electro-Hydraulic Brake (SEHB) for rail "
    "vehicles. Without a SPEC every command uses the built-in paper prototype "
    "(configs/ifas-prototype.toml).\n\n" + EXIT_CODES,
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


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


for command in (
    size.size,
    simulate.simulate,
    stop.stop,
    compare_valves.compare_valves,
    faults.faults,
    duty.duty,
    sweep.sweep,
    stability.check_stability,
    tune.tune,
    fit.fit,
    design.design,
    check.check,
    train.train,
    schema.schema,
):
    app.command(command.__name__.replace("_", "-"))(command)


def _terminate(signum: int, frame: Any) -> None:
    """SIGTERM (``kill PID``) stops a run as Ctrl-C does: raised as an interrupt in the main thread,
    where a pool of worker processes is stopped (:func:`sehb_cli.sweep.abandon`). A second SIGTERM
    while it stops is ignored (SIGKILL still ends it)."""
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    raise Terminated


def forget_caught_interrupt() -> None:
    """Let exit 130 stand after an interrupt that was caught. CPython marks a KeyboardInterrupt
    that ends a string ``exec`` (dataclasses and namedtuples build their methods so while a module
    loads) as unhandled even when a caller catches it, and under ``python -m`` it then ends the
    process by SIGINT (-2) whatever code it exits with (script files and ``-c`` do not check the
    mark). Each string ``exec`` clears the mark as it starts, so one that ends normally removes it;
    it runs only after an interrupt was caught, so it hides no real one."""
    exec("pass", {})


def main() -> None:
    """Console-script entry point: every error is reported by :class:`Commands` in one line with
    its exit code (never a traceback). Once the command has answered, a SIGTERM is ignored: the
    process is ending with the command's code (Python's teardown would restore the default
    action, and a `kill` in it ended the process by SIGTERM, 143 in a shell)."""
    try:
        signal.signal(signal.SIGTERM, _terminate)
        app(standalone_mode=True)
    except KeyboardInterrupt as exc:
        typer.echo(f"error: {interrupted_by(exc)}", err=True)
        forget_caught_interrupt()
        sys.exit(130)
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
