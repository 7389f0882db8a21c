"""Errors and exit codes of sehb.

Every error the user can cause is a subclass of :class:`SehbError`; the command layer turns it
into one line on stderr and the exit code of its class. Library code raises, it never prints.
"""

from __future__ import annotations

from enum import IntEnum


class ExitCode(IntEnum):
    """Process exit codes of every ``sehb`` command (a public contract)."""

    OK = 0
    """Every check passed."""
    CHECK_FAILED = 1
    """The input was valid but the design fails at least one check or requirement."""
    BAD_INPUT = 2
    """Unreadable file, TOML syntax error, validation error, unit mismatch, bad option."""
    INTEGRATION_FAILED = 3
    """A simulation could not be completed (diverged, step size underflow, non-finite state)."""
    INTERNAL_ERROR = 4
    """A bug in sehb: the one-line message says what failed; please report it with the spec."""
    INTERRUPTED = 130
    """Stopped by the user (SIGINT, Ctrl-C, or SIGTERM, ``kill PID``) before the end; the message
    says how far it got."""


class SehbError(Exception):
    """Base of all sehb errors; ``exit_code`` says how the process ends.

    ``field`` names the spec field ("vehicle.mass") or option ("--t-end") at fault and ``source``
    the spec file, where known; both feed the ``{"error": ...}`` document of ``--json``.
    """

    exit_code: ExitCode = ExitCode.BAD_INPUT

    def __init__(self, message: str = "", *, field: str | None = None, source: str | None = None):
        super().__init__(message)
        self.field = field
        self.source = source


class SpecError(SehbError, ValueError):
    """A specification (file, TOML or field value) is not acceptable."""

    exit_code = ExitCode.BAD_INPUT


class UnitError(SpecError):
    """A quantity string cannot be read, or has the wrong dimension."""


class ValidityError(SehbError, ValueError):
    """An input lies outside the validity range of a model or equation."""

    exit_code = ExitCode.BAD_INPUT


class PreconditionError(SehbError, ValueError):
    """A valid design fails a precondition a command needs (a brake that does not self-energise
    cannot be tuned): a failing design check, exit 1, with the field to change."""

    exit_code = ExitCode.CHECK_FAILED


class Interrupted(SehbError):
    """The user stopped a long run (SIGINT); the message says how far it got."""

    exit_code = ExitCode.INTERRUPTED


class Terminated(KeyboardInterrupt):
    """SIGTERM (``kill PID``), raised in the main thread by the command line's handler, so that a
    run stops as Ctrl-C stops it: its worker processes ended, one line, exit 130."""


def interrupted_by(error: BaseException) -> str:
    """The one line of an interrupt: what stopped the run."""
    return "interrupted (SIGTERM)" if isinstance(error, Terminated) else "interrupted (Ctrl-C)"


def interrupt_in(error: BaseException | None) -> KeyboardInterrupt | None:
    """The interrupt an exception stands for, if any: a Ctrl-C that lands while a class is being
    built (in a descriptor's ``__set_name__``, as a module loads) reaches the caller in Python 3.11
    as ``RuntimeError("Error calling __set_name__ ...")`` caused by the KeyboardInterrupt."""
    seen: set[int] = set()
    while error is not None and id(error) not in seen:
        if isinstance(error, KeyboardInterrupt):
            return error
        seen.add(id(error))
        error = error.__cause__ or error.__context__
    return None


class IntegrationError(SehbError, RuntimeError):
    """A numerical integration failed."""

    exit_code = ExitCode.INTEGRATION_FAILED


def unexpected(exc: Exception) -> SehbError:
    """An exception no command turned into a SehbError: an input that drove the numerics into an
    arithmetic failure is bad input (exit 2); anything else is a bug (exit 4)."""
    import sys

    numpy = sys.modules.get("numpy")
    numeric = isinstance(exc, (ArithmeticError, MemoryError)) or (
        numpy is not None and isinstance(exc, numpy.linalg.LinAlgError)
    )
    if numeric:
        return SehbError(
            f"the input drives the computation into a numerical failure ({type(exc).__name__}: {exc}); "
            "check the values against the plausible ranges (docs/spec-reference.md)"
        )
    error = SehbError(f"internal error, please report it with the spec: {type(exc).__name__}: {exc}")
    error.exit_code = ExitCode.INTERNAL_ERROR
    return error
