"""``sehb sweep``: simulate, stop or check-stability over parameter distributions or grids."""

from pathlib import Path
from typing import Annotated, Any

import typer

from sehb_cli.commands import frame as f


def sweep(
    spec: f.SpecArg = None,
    vary: Annotated[
        list[str] | None,
        typer.Option(
            "--vary",
            help="NAME=DIST(...), repeatable. NAME: mu (the friction coefficient met) or a spec field "
            "section.field in its units; DIST: uniform(a, b), normal(mean, sd), lognormal(median, factor), "
            "triangular(a, mode, b), grid(first, last, count), values(a, b, ...).",
            show_default=False,
        ),
    ] = None,
    run: Annotated[
        str, typer.Option("--run", help="What each sample runs: simulate, stop or stability.")
    ] = "simulate",
    samples: Annotated[int, typer.Option("--samples", help="Samples of the random distributions.")] = 1000,
    seed: Annotated[
        int, typer.Option("--seed", min=0, help="Seed of the random generator (reproducible, >= 0).")
    ] = 0,
    step: Annotated[
        str | None,
        typer.Option(
            "--step",
            help="simulate: the supporting-force step (default: the design force).",
            show_default=False,
        ),
    ] = None,
    t_end: Annotated[str, typer.Option("--t-end", help="simulate: simulated time after the step.")] = "0.6 s",
    speed: Annotated[
        str | None,
        typer.Option(
            "--speed", help="simulate and stop: vehicle speed (default: max_speed).", show_default=False
        ),
    ] = None,
    delay: Annotated[str, typer.Option("--delay", help="stop: command delay.")] = "0 s",
    numerical: Annotated[
        bool,
        typer.Option(
            "--numerical/--analytic",
            help="stability: the bound verified on the nonlinear model (seconds a sample), or the linear "
            "screen only (optimistic, milliseconds).",
        ),
    ] = True,
    chunk_size: Annotated[
        int, typer.Option("--chunk-size", min=1, help="Samples per task (one batch integration).")
    ] = 100,
    jobs: Annotated[
        int | None,
        typer.Option("--jobs", min=1, help="Local processes (default: every core).", show_default=False),
    ] = None,
    scheduler: Annotated[
        str | None,
        typer.Option(
            "--scheduler",
            help="Address of a Dask scheduler (tcp://host:8786) to run the chunks on; needs the "
            "[distributed] extra.",
            show_default=False,
        ),
    ] = None,
    csv: Annotated[Path | None, f.csv_option("Write every sample.")] = None,
    plot: Annotated[
        Path | None,
        typer.Option(
            "--plot", help="Write a histogram and scatter PNG (needs the [plot] extra).", show_default=False
        ),
    ] = None,
    json_out: f.JsonOpt = False,
    force: f.ForceOpt = False,
    yes: Annotated[
        bool,
        typer.Option(
            "--yes",
            help="Run a sweep whose estimated time is above the limit (see the estimate it prints).",
        ),
    ] = False,
) -> None:
    """Run simulate, stop or check-stability over parameter distributions or grids.

    Reports quantiles (far tails where the sample allows), the worst samples and a Spearman
    sensitivity ranking of every metric. Exit 0 when every sample ran, 2 on bad input, 3 when an
    integration failed.
    """
    from sehb_cli import io
    from sehb_cli import sweep as engine
    from sehb_cli.views import sweep as view

    outputs = {"--csv": csv, "--plot": plot}
    with f.Frame(json_out, outputs=outputs, force=force, compiles=True, plot=plot) as frame:
        if run not in engine.RUNS:  # before the spec is read
            raise f.UnitError(f"--run: '{run}'; expected one of: {', '.join(engine.RUNS)}")
        design = frame.design(spec)
        request = engine.SweepRequest(
            run=run,
            vary=tuple(vary or ()),
            samples=samples,
            seed=seed,
            step=None if step is None else f.required(step, "N", "--step"),
            t_end=f.quantity(t_end, "s", "--t-end") or 0.0,
            speed=f.quantity(speed, "m/s", "--speed"),
            delay=f.quantity(delay, "s", "--delay") or 0.0,
            numerical=numerical,
            chunk_size=chunk_size,
            jobs=jobs,
            scheduler=scheduler,
            confirmed=yes,
        )
        with _progress(run) as on_done:
            result = engine.run(design, request, on_done=on_done)
        if csv is not None:
            io.write_csv(csv, result.samples_table(), result.units(), force=force)
        if plot is not None:
            from sehb_cli import plots

            plots.sweep_figure(result, plot, force=force, title=f"SEHB sweep ({frame.source})")
    frame.finish(result, view.render_sweep, (csv, plot), passed=True)


class _progress:
    """The samples done: a line a chunk in a pipe or CI, a bar on a terminal (started at the first
    chunk, after the compile notice, and gone once the sweep ends)."""

    def __init__(self, run: str) -> None:
        import time

        self.run = run
        self.err, self.plain = f.stderr()
        self.start = time.perf_counter()
        self.bar: Any = None

    def __enter__(self) -> Any:
        return self.done

    def done(self, count: int, total: int) -> None:
        import time

        if count == 0:  # the samples start: the clock of the sweep's own wall time
            self.start = time.perf_counter()
        if self.plain:
            if count == 0:
                return
            self.err.print(f"[{count}/{total}] samples ({time.perf_counter() - self.start:.1f} s)")
            return
        if self.bar is None:
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeRemainingColumn

            # the worker processes are forked while the bar is live: with stdout and stderr
            # redirected into it, a worker's output (a numeric warning) was printed with the
            # worker's copy of the bar, as it stood at the fork, which then stayed on screen
            self.bar = Progress(
                "[progress.description]{task.description}",
                BarColumn(),
                MofNCompleteColumn(),
                TimeRemainingColumn(),
                console=self.err,
                transient=True,
                redirect_stdout=False,
                redirect_stderr=False,
            )
            self.bar.start()
            self.task = self.bar.add_task(f"sweep ({self.run})", total=total)
        self.bar.update(self.task, completed=count)

    def __exit__(self, *exc: Any) -> None:
        if self.bar is not None:
            self.bar.stop()
