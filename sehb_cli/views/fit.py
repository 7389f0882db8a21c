"""The report of ``sehb fit``: the fitted values with their intervals, the targets, the residuals,
the correlations, and the fitted response beside the data in the terminal."""

from __future__ import annotations

import math

import numpy as np
from rich.console import Console
from rich.table import Table
from rich.text import Text

from sehb_cli.views.common import ENGINEERING, notes, plot_width, terminal_plot

_UNITS = {
    "m**3/s": (1.0 / 6e4, "l/min"),
    "m^3/s": (1.0 / 6e4, "l/min"),
    "m**3": (1e-6, "ml"),
    "N/m": (1e6, "kN/mm"),
    "Pa": (1e5, "bar"),
    "s": (1e-3, "ms"),
}


def _scaled(value: float, unit: str) -> tuple[float, str]:
    factor, shown = _UNITS.get(unit, ENGINEERING.get(unit.replace("**", "^"), (1.0, unit)))
    return value / factor, ("" if shown == "1" else shown)


def _number(value: float) -> str:
    if not math.isfinite(value):
        return "inf"
    return f"{value:.4g}"


def parameters_table(result) -> Table:
    """The fitted values; a parameter the data do not determine is marked (*), its reason below."""
    table = Table(title="Fitted parameters", title_justify="left", show_edge=False, pad_edge=False)
    head = "95 % interval" if result.interval.startswith("95") else "sensitivity"
    for name, justify in (
        ("field", "left"),
        ("value", "right"),
        (head, "right"),
        ("start", "right"),
        ("unit", "left"),
    ):  # the field's name folds onto a second line before a number is cut
        table.add_column(name, justify=justify, no_wrap=name != "field", overflow="fold")
    for p in result.parameters:
        value, unit = _scaled(p.value, p.unit)
        lo, _ = _scaled(p.ci95[0], p.unit)
        hi, _ = _scaled(p.ci95[1], p.unit)
        start, _ = _scaled(p.initial, p.unit)
        name = Text(p.name) if p.identifiable else Text(p.name + " *", style="yellow")
        bound = " (b)" if p.ci_at_bound else ""
        table.add_row(name, _number(value), f"{_number(lo)} .. {_number(hi)}{bound}", _number(start), unit)
    return table


def residuals_table(result) -> Table:
    """Each signal's residuals against its noise: RMS over noise, whiteness, the worst window."""
    from sehb_cli.fitdata import signal_units

    table = Table(title="Residuals against the noise", title_justify="left", show_edge=False, pad_edge=False)
    for name, justify in (
        ("signal", "left"),
        ("noise", "right"),
        ("RMS/noise", "right"),
        ("lag-1 z", "right"),
        ("worst window, z", "right"),
        ("result", "left"),
    ):
        table.add_column(name, justify=justify, no_wrap=name != "signal", overflow="fold")
    sources = sorted({t["noise_source"] for t in result.residual_test.values()})
    table.caption = "noise from: " + "; ".join(sources)
    table.caption_justify = "left"
    for signal, t in result.residual_test.items():
        noise, unit = _scaled(t["noise"], signal_units().get(signal, "1"))
        lo, hi = t["worst_window"]
        verdict = Text("noise", style="green") if t["passed"] else Text("NOT NOISE", style="bold red")
        table.add_row(
            signal,
            f"{noise:.3g} {unit}".rstrip(),
            f"{t['rms_ratio']:.2f}",
            f"{t['lag1_z']:.1f}",
            f"{lo * 1e3:.0f}..{hi * 1e3:.0f} ms {t['worst_z']:+.1f}",
            verdict,
        )
    return table


def misfit(result) -> list[str]:
    """Why the model does not explain the data: each signal whose residuals are not noise, where
    the misfit sits, and what could explain it."""
    from sehb_cli.fitdata import signal_units

    lines = []
    fitted = {p.kind for p in result.parameters}
    sensors = {p.name for p in result.parameters if p.kind in ("delay", "lag")}
    for signal, t in result.residual_test.items():
        if t["passed"]:
            continue
        lo, hi = t["worst_window"]
        mean, unit = _scaled(t["worst_mean"], signal_units().get(signal, "1"))
        limit = t.get("rms_ratio_limit", 1.5)
        loud = t["rms_ratio"] > limit
        why = (
            f"RMS {t['rms_ratio']:.2f} times its noise" if loud else f"not white (lag-1 z {t['lag1_z']:.1f})"
        )
        hints = []
        if loud and t["noise_source"] != "given (--noise)":
            hints.append(
                f"a noise estimate too low (noise {t['noise_source']}; --noise '{signal} = ...' if known)"
            )
        if "step_at" not in fitted:
            hints.append("the step time (--step-at auto)")
        if f"sensor.{signal}.delay" not in sensors or f"sensor.{signal}.lag" not in sensors:
            hints.append(f"a sensor delay or lag (--sensor '{signal}: delay, lag')")
        hints.append("a parameter not fitted, or a part the model lacks")
        lines.append(
            f"{signal}: {why}; the worst misfit from {lo * 1e3:.0f} to {hi * 1e3:.0f} ms after the step, "
            f"mean {mean:+.4g} {unit} ({t['worst_z']:+.1f} standard errors); could explain it: "
            + "; ".join(hints)
        )
    return lines


CORRELATION_MATRIX_MOST = 4
"""Most fitted quantities whose correlations are printed as a matrix (more: the strongest pairs)."""


def _correlated_pairs(result) -> Text:
    """The pairs of fitted quantities whose correlation is 0.5 or more in size, strongest first."""
    names = [p.name for p in result.parameters]
    c = result.correlation
    pairs = sorted(
        ((float(c[i, j]), names[i], names[j]) for i in range(len(names)) for j in range(i)
         if np.isfinite(c[i, j]) and abs(c[i, j]) >= 0.5),
        key=lambda item: -abs(item[0]),
    )  # fmt: skip
    text = Text("Correlation of the fitted values, |r| 0.5 or more:")
    for r, a, b in pairs:
        text.append(f"\n  {r:+.2f}  {a} with {b}")
    if not pairs:
        text.append(" none")
    return text


def lag_test_line(test: dict) -> str:
    """The sensor-lag test in one sentence: the lags that fit best, the likelihood ratio against
    its limit, and what it means."""
    said = (
        f"sensor-lag test: with a lag of {round(test['lag'] * 1e3, 2):g} ms on {', '.join(test['signals'])} "
        "the likelihood ratio is "
        f"{test['likelihood_ratio']:.3g} against {test['limit']:.3g} (chi^2 of {test['dof']} degree"
        f"{'' if test['dof'] == 1 else 's'} of freedom, p {test['p_value']:.2g})"
    )
    if test["passed"]:
        return said + ": no lag is needed"
    return (
        said + ": the lags explain the data better, though the residuals may look like noise "
        "(a logger's anti-alias filter?); declare it from the logger's data sheet (--sensor "
        f"'{test['signals'][0]}: lag = 2 ms') or fit it (--sensor '{test['signals'][0]}: lag')"
    )


def combinations(result) -> list[Text]:
    out = []
    for c in result.combinations:
        out.append(
            Text(
                f"determined together: {c['name']} = {c['value']:.4g} (95 %: {c['ci95'][0]:.4g} .. "
                f"{c['ci95'][1]:.4g}) {c['unit'].replace('**', '^')}",
                style="cyan",
            )
        )
    return out


def _undetermined(result) -> list[Text]:
    return [
        Text.assemble(("* ", "yellow"), f"{p.name}: not determined, {p.reason}")
        for p in result.parameters
        if not p.identifiable
    ]


def targets_table(result) -> Table:
    table = Table(title="Targets", title_justify="left", show_edge=False, pad_edge=False)
    for name, justify in (
        ("target", "left"),
        ("measured", "right"),
        ("fitted", "right"),
        ("unit", "left"),
        ("result", "left"),
    ):
        table.add_column(name, justify=justify, no_wrap=True)
    for t in result.targets:
        if t["kind"] == "event":
            fitted = "never" if t["value"] is None else f"{t['value'] * 1e3:.1f}"
            table.add_row(
                t["name"],
                f"{t['target'] * 1e3:.1f} +- {t['tolerance'] * 1e3:.1f}",
                fitted,
                "ms",
                _met(t["met"]),
            )
        else:
            pct = not t["name"].startswith("peak_")
            scale, unit = (100.0, "%") if pct else (1e-5, "bar")
            fitted = "-" if t["value"] is None else f"{t['value'] * scale:.2f}"
            table.add_row(
                t["name"], f"{t['relation']} {t['target'] * scale:.2f}", fitted, unit, _met(t["met"])
            )
    return table


def _met(met: bool) -> Text:
    return Text("met", style="green") if met else Text("MISSED", style="bold red")


def profiled(result) -> list[str]:
    """The intervals read from each value's profile (the cost with the others re-optimised), each
    side apart: how far below and above the value each reaches, in per cent (a time in ms)."""
    lines = []
    for p in result.parameters:
        if p.ci_method != "profile" or not p.identifiable:
            continue
        bound = " (b)" if p.ci_at_bound else ""
        if p.kind != "spec":  # a time: in milliseconds
            below, above = 1e3 * (p.ci95[0] - p.value), 1e3 * (p.ci95[1] - p.value)
            lines.append(f"  {p.name}: {below:+.3g} ms / {above:+.3g} ms{bound}")
        elif p.value > 0:
            below, above = 100 * (p.ci95[0] / p.value - 1), 100 * (p.ci95[1] / p.value - 1)
            lines.append(f"  {p.name}: {below:+.3g} % / {above:+.3g} %{bound}")
    if lines:
        lines.insert(0, "intervals from the profile (the others re-optimised), below / above the value:")
    return lines


def render_fit(console: Console, result, source: str) -> None:
    console.print(Text.assemble(("SEHB parameter fit", "bold"), f"  {source}"))
    files = ", ".join(f for f, _ in result.data.files) or "(in memory)"
    at = (
        f" at {result.step_time * 1e3:.4g} ms on the data's clock (fitted)"
        if result.data.auto_step and result.data.series
        else (f" at {result.data.step_at * 1e3:.4g} ms on the data's clock" if result.data.step_at else "")
    )
    console.print(f"step {result.data.step:,.0f} N{at}, {result.data.t_end:.4g} s simulated; data: {files}")
    console.print(parameters_table(result))
    if any(p.ci_at_bound for p in result.parameters):
        console.print("(b): the interval reaches a bound of the fit and is cut there", style="dim")
    for line in profiled(result):
        console.print(line, style="dim")
    for line in _undetermined(result):
        console.print(line)
    for line in combinations(result):
        console.print(line)
    if result.interval != "95 % confidence":
        console.print(
            f"intervals: {result.interval} (read as one standard deviation; "
            f"{result.residual_dof} residual degrees of freedom), not 95 % confidence",
            style="dim",
        )
    if result.targets:
        console.print(targets_table(result))
    if result.residual_rms:
        parts = []
        for signal, rms in result.residual_rms.items():
            if signal == "events":
                parts.append(f"events {rms * 1e3:.2f} ms")
            else:
                from sehb_cli.fitdata import signal_units

                value, unit = _scaled(rms, signal_units().get(signal, "1"))
                parts.append(f"{signal} {value:.4g} {unit}".rstrip())
        console.print("residual RMS: " + "; ".join(parts))
    if result.residual_test:
        console.print(residuals_table(result))
    if result.lag_test is not None:
        console.print(lag_test_line(result.lag_test), style="dim" if result.lag_test["passed"] else "red")
    n = len(result.parameters)
    if n > CORRELATION_MATRIX_MOST:  # a matrix of more columns does not fit 80: the strongest pairs
        console.print(_correlated_pairs(result))
    elif n > 1:
        corr = Table(
            title="Correlation of the fitted values", title_justify="left", show_edge=False, pad_edge=False
        )
        corr.add_column("", no_wrap=True)
        for j in range(n):
            corr.add_column(f"[{j + 1}]", justify="right", no_wrap=True)
        for i, p in enumerate(result.parameters):
            cells = ["-" if not np.isfinite(c) else f"{c:+.2f}" for c in result.correlation[i]]
            corr.add_row(f"[{i + 1}] {p.name}", *cells)
        corr.columns[0].overflow = "ellipsis"
        console.print(corr)
    outcome = result.outcome
    if outcome.ok:
        console.print(_plot(result, plot_width(console)))
    notes(console, result.notices)
    best = min(result.starts, key=lambda s: s["cost"]) if result.starts else None
    restarts = sum(1 for s in result.starts if s.get("from") == "profile")
    begun = f"{len(result.starts) - restarts} starts"
    begun += f" (+{restarts} from the profile)" if restarts else ""
    console.print(
        f"{begun}, best cost {result.cost:.4g}, {result.evaluations} model runs, "
        f"{result.wall_time:.1f} s"
        + ("" if best is None else f" ({'converged' if result.converged else 'NOT converged'})")
    )
    if result.passed:
        said = ["fit converged"]
        if result.residual_test:
            said.append("the residuals are noise")
        if result.targets:
            said.append("every target met")
        said.append("no value at a bound")
        if result.undetermined:
            said.append(f"not determined (allowed): {', '.join(result.undetermined)}")
        console.print(Text(", ".join(said), style="bold green"))
    else:
        missed = [t["name"] for t in result.targets if not t["met"]]
        why = [] if result.converged else ["the fit did not converge"]
        if missed:
            why.append(f"missed: {', '.join(missed)}")
        if result.at_bound:
            why.append(f"at a bound: {', '.join(result.at_bound)}")
        if result.undetermined and not result.allow_undetermined:
            why.append(f"not determined: {', '.join(result.undetermined)} (--allow-undetermined to accept)")
        if result.data.coarse_lags:
            first = result.data.coarse_lags[0]
            why.append(
                f"no anti-alias lag declared for {', '.join(result.data.coarse_lags)} (declare it from the "
                f"logger's data sheet, e.g. --sensor '{first}: lag = 2 ms'; 'lag = 0 ms' for point samples; "
                f"'{first}: lag' to fit it)"
            )
        if not result.explained:
            bad = [k for k, v in result.residual_test.items() if not v["passed"]]
            if result.lag_test is not None and not result.lag_test["passed"]:
                bad.append("a sensor lag left out")
            why.append(f"the model does not explain the data ({', '.join(bad)})")
            for line in misfit(result):
                console.print(Text(line, style="red"))
        console.print(Text("; ".join(why), style="bold red"))


def _plot(result, width: int) -> Text:
    """The fitted supporting force and valve opening; a measured support_force is overlaid (o)."""
    outcome = result.outcome
    text = terminal_plot(
        outcome.t, outcome.signals["support_force"], outcome.signals["opening"], result.data.step, width=width
    )
    measured = [s for s in result.data.series if s.signal == "support_force"]
    if measured:
        text.append("\n(fitted force shown; measured support_force RMS above)", style="dim")
    events = [t for t in result.targets if t["kind"] == "event" and t["value"] is not None]
    if events:
        marks = ", ".join(f"{t['name']} {t['value'] * 1e3:.0f} ms" for t in events)
        text.append(f"\nfitted events: {marks}", style="dim")
    return text
