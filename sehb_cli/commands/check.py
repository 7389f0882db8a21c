"""``sehb check``: every design of a folder against its requirements (the CI gate)."""

from pathlib import Path
from typing import Annotated, Any

import typer

from sehb_cli.commands import frame as f
from sehb_cli.errors import ExitCode, SehbError


def check(
    paths: Annotated[
        list[str], typer.Argument(help="Spec files, folders (their *.toml) or globs.", show_default=False)
    ],
    json_out: f.JsonOpt = False,
    junit: Annotated[
        Path | None,
        typer.Option(
            "--junit",
            help="Write a JUnit XML report (one test case per design and requirement).",
            show_default=False,
        ),
    ] = None,
    jobs: Annotated[int, typer.Option("--jobs", "-j", min=1, help="Designs checked in parallel.")] = 1,
    force: Annotated[bool, typer.Option("--force", help="Overwrite the --junit file.")] = False,
) -> None:
    """Check every design against its requirements: sizing, self-energisation, stability, step responses.

    Exit 0 when every design passes, 1 when any fails, 2 when any spec is invalid (the others are
    still checked and reported) or a path does not exist. A folder or a glob skips the events
    files of sehb fit --data in it, each with a note; an events file named itself is invalid.
    """
    from sehb_cli import gate, io
    from sehb_cli.views import check as view

    with f.Frame(json_out, outputs={"--junit": junit}, force=force):
        files, skipped = _specs(paths)
        err, _ = f.stderr()
        for source, reason in skipped:
            err.print(f"note: {source}: skipped, {reason}, not a vehicle spec", markup=False, soft_wrap=True)
        if not files:
            raise SehbError(
                f"{' '.join(paths)}: no spec file to check, only events files of sehb fit (skipped); "
                "expected a vehicle spec or a train file"
            )
        f.watch_compiles()
        with _progress(len(files)) as (on_start, on_done):
            results = gate.evaluate_many(files, jobs, on_start=on_start, on_done=on_done)
        if junit is not None:
            try:
                junit.write_text(io.junit_xml(results), encoding="utf-8")
            except OSError as exc:
                raise SehbError(f"{junit}: cannot be written: {exc}") from None
    invalid = [r for r in results if r.invalid]
    for broken in invalid:  # each on stderr as every command reports bad input (the report keeps them too)
        for line in (broken.error or f"{broken.source}: invalid").splitlines():
            text = line if line.startswith(broken.source) else f"{broken.source}: {line}"
            typer.echo(f"error: {text}", err=True)
    with f.report_out():
        if json_out:
            document = gate.summary(results)
            document["skipped"] = [{"source": source, "reason": reason} for source, reason in skipped]
            if invalid:  # the failure document of every command, for the first spec that is invalid
                first = SehbError(invalid[0].error or "", source=invalid[0].source)
                first.exit_code = ExitCode(invalid[0].error_code or ExitCode.BAD_INPUT)
                document.update(f.error_document(first))
            f.print_json(document)
        else:
            view.render_gate(f.stdout(), results)
    if invalid:
        raise typer.Exit(int(ExitCode.BAD_INPUT))
    raise typer.Exit(int(ExitCode.OK if all(r.passed for r in results) else ExitCode.CHECK_FAILED))


def _specs(paths: list[str]) -> tuple[list[str], list[tuple[str, str]]]:
    """The files to gate, and those skipped with the reason: a file a folder or a glob gives that is
    an events file of ``sehb fit --data`` by its tables (:func:`sehb_cli.io.events_file`, the test
    by which the gate refuses one named itself); one that cannot be read is gated (and invalid)."""
    from sehb_cli import io

    files: list[str] = []
    skipped: list[tuple[str, str]] = []
    for path, named in io.expand_paths(paths):
        kind = None
        if not named:
            try:
                kind = io.events_file(io.read_toml(Path(path)))
            except SehbError:  # unreadable, or not TOML: the gate says why
                kind = None
        if kind is None:
            files.append(path)
        else:
            skipped.append((path, kind))
    return files, skipped


class _progress:
    """A line a design in a pipe or CI (its verdict and time), a bar on a terminal."""

    def __init__(self, total: int) -> None:
        self.total = total
        self.err, self.plain = f.stderr()
        self.bar: Any = None

    def __enter__(self) -> tuple[Any, Any]:
        if not self.plain:
            from rich.progress import Progress

            self.bar = Progress(console=self.err, transient=True)
            self.bar.start()
            self.task = self.bar.add_task("checking designs", total=self.total)
        return self.start, self.done

    def start(self, path: str) -> None:
        if self.bar is not None:
            self.bar.update(self.task, description=f"checking {path}")

    def done(self, count: int, result: Any) -> None:
        if self.bar is not None:
            self.bar.advance(self.task)
            return
        state = "invalid" if result.invalid else ("pass" if result.passed else "FAIL")
        if result.passed and result.known:
            state += f" ({len(result.known)} known failure{'s' if len(result.known) > 1 else ''})"
        self.err.print(f"[{count}/{self.total}] {result.source}: {state} ({result.wall_time:.1f} s)")

    def __exit__(self, *exc: Any) -> None:
        if self.bar is not None:
            self.bar.stop()
