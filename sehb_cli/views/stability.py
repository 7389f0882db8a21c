"""The report of ``sehb check-stability``: the gain interval, the verified bounds, the map of the envelope."""

from __future__ import annotations

import math

from rich.console import Console
from rich.table import Table
from rich.text import Text

from sehb_cli.views.common import notes


def _point_text(p) -> str:
    return f"mu = {p.mu:.3f}, {p.force:,.0f} N, {p.side} travel"


def render_stability(console: Console, result, source: str) -> None:
    """The report of ``sehb check-stability``: the verified interval, the linear screen beside it,
    the bound per friction coefficient, the worst case with its limit cycle, a verdict."""
    console.print(Text.assemble(("SEHB closed-loop stability", "bold"), f"  {source}"))
    console.print(
        f"envelope: mu {result.mu_range[0]:.3f} to {result.mu_range[1]:.3f}"
        + (
            " (the friction range, widened to what the state-dependent model gives)"
            if result.mu_widened
            else ""
        )
        + ", supporting force "
        f"{result.force_range[0]:,.0f} to {result.force_range[1]:,.0f} N, travel: {', '.join(result.sides)}"
    )
    verified = bool(result.verified)
    if verified:
        console.print(_definition_words(result), style="dim")
    values = _values_words(result)
    if values:
        console.print(values, style="dim")
    console.print(interval_table(result))
    if verified:
        console.print(verified_table(result))
        if any(v.friction == "state-dependent" for v in result.verified):
            slope = sum(v.decided_by == "mu's slope" for v in result.verified)
            console.print(
                "* verified twice: with mu from the state-dependent model at the sliding speed that "
                "gives it (JSON: vehicle_speed; simulate --friction state-dependent --speed) and with mu "
                "held constant; the lower bound is shown ("
                + (f"set by mu's slope at {slope} of them" if slope else "at each, mu held constant gave it")
                + "; JSON: decided_by). Elsewhere mu is held constant",
                style="dim",
            )
        if result.stable_over_stop is not None:
            hold = result.hold
            console.print(
                hold_table(
                    result,
                    result.verified,
                    f"Bound over the stop ({hold.horizon:.1f} s from {hold.speed * 3.6:.0f} km/h)",
                )
            )
            if result.leak_free:
                console.print(hold_table(result, result.leak_free, "Bound over the stop, leak-free valve"))
        if result.robustness:
            console.print(robustness_table(result))
        worst = result.worst_verified
        if worst is not None and math.isfinite(worst.gain_hunt):
            kind = "a sustained oscillation" if worst.sustained else "bursts of oscillation"
            console.print(
                f"worst case: {_point_text(worst)}; above {worst.gain_hunt:.3g} 1/N the loop shows {kind}, "
                f"+-{worst.amplitude:,.0f} N at {worst.frequency:.0f} Hz"
            )
    else:
        console.print(stability_map(result))
    notes(console, result.notices)
    _robust_line(console, result)
    _verdict(console, result)


def down(x: float) -> str:
    """An upper bound to three digits, rounded down (never above what was verified)."""
    if not (x > 0 and math.isfinite(x)):
        return f"{x:.3g}"
    scale = 10.0 ** (math.floor(math.log10(x)) - 2)
    return f"{math.floor(x / scale * (1 + 1e-12)) * scale:.3g}"


def up(x: float) -> str:
    """A lower bound to three digits, rounded up (never below what was found)."""
    if not (x > 0 and math.isfinite(x)):
        return f"{x:.3g}"
    scale = 10.0 ** (math.floor(math.log10(x)) - 2)
    return f"{math.ceil(x / scale * (1 - 1e-12)) * scale:.3g}"


def _definition_words(result) -> str:
    """What the verified bounds test, and over what horizon."""
    from sehb_cli import stability, verdicts

    t_end = stability.VERIFY_T_END
    words = (
        f"steady: at the end of a {t_end:g} s step the measured force within +-{result.band * 100:g} % of "
        f"it and under {verdicts.OSCILLATION_THRESHOLD * 100:g} % peak-to-peak in the last "
        f"{t_end * 0.25:g} s; bounds bracketed to {(stability.VERIFY_RESOLUTION - 1) * 100:.0f} % "
        "(the largest gain found to pass)"
    )
    if result.hold is not None:
        words += (
            f"; over the stop also: the drift over {result.hold.horizon:.1f} s within the stroke reserve "
            f"and no hunting from {verdicts.HOLD_DELAY:g} s after 90 % force"
        )
    return words


def _values_words(result) -> str | None:
    """The values the verdict holds on beyond the printed and stated ones."""
    values = result.values
    if values is None or not (values["fitted"] or values["chosen"]):
        return None
    parts = []
    if values["fitted"]:
        parts.append(f"fitted {', '.join(values['fitted'])}")
    if values["chosen"]:
        parts.append(f"{len(values['chosen'])} chosen")
    return (
        f"on the spec's values: {'; '.join(parts)}; the rest printed or stated (sehb size gives each "
        "origin; the ranges below move the bound)"
    )


def _verdict(console: Console, result) -> None:
    """The verdict line: stable and holding over the stop, steady only, or why not."""
    ok_min, ok_max = result.margin_min >= 1, result.margin_max >= 1
    hold = result.stable_over_stop
    steady_words = f"steady in the last {result.hold.horizon_words}" if result.hold is not None else "steady"
    if result.stable and hold is not False:
        console.print(
            Text(
                f"stable over the whole envelope: K_R = {result.gain:.3g} 1/N lies inside "
                f"[{up(result.gain_min)}, {down(result.gain_max)}]"
                + (
                    f" ({steady_words}) and holds over the stop (drift within the stroke reserve over "
                    f"{result.hold.horizon:.1f} s) up to {down(result.gain_max_hold)}"
                    if hold
                    else ""
                ),
                style="bold green",
            )
        )
    elif result.stable:
        worst = result.worst_hold
        what = (
            f"no gain holds over the stop at {_point_text(worst)}"
            if result.gain_max_hold <= 0
            else f"the gain is above the bound over the stop, {down(result.gain_max_hold)} 1/N, set by the "
            f"{result.decided_by} test at {_point_text(worst)}"
        )
        console.print(
            Text(
                f"steady but does not hold over the stop (K_R = {result.gain:.3g} 1/N, {steady_words} up "
                f"to {down(result.gain_max)} 1/N): {what}; the piston drifts "
                f"{worst.drift_rate * 1e3:+.2f} mm/s, "
                f"{worst.drift_allowed * 1e3:.2f} mm/s allowed over {result.hold.horizon:.1f} s",
                style="bold red",
            )
        )
    else:
        reasons = []
        if not result.self_energising:
            reasons.append(
                f"the brake does not self-energise below mu = {result.mu_required:.3f} (Eq. 1), the friction "
                f"range starts at {result.mu_range[0]:.3f}"
            )
        if not ok_min:
            reasons.append(
                f"below K_min by {(1 - result.margin_min) * 100:.0f} % at {_point_text(result.worst_min)}"
            )
        if not ok_max:
            where = result.worst_verified or result.worst_max
            if result.gain_max <= 0:
                reasons.append(f"no P gain is stable at {_point_text(where)}")
            else:
                excess = (1 / result.margin_max - 1) * 100
                reasons.append(f"the gain is above K_max by {excess:.0f} % at {_point_text(where)}")
        if result.gain_min >= result.gain_max:
            reasons.append("the envelope leaves no stable P gain (K_min >= K_max)")
        console.print(
            Text(f"UNSTABLE somewhere (K_R = {result.gain:.3g} 1/N): " + "; ".join(reasons), style="bold red")
        )


def _robust_line(console: Console, result) -> None:
    if result.robust_verdict is None:
        return
    lo, hi = result.margin_range
    passes = result.robust_verdict.startswith("passes")
    hold = result.margin_range_hold
    over_stop = (
        f"; over the stop, bound / K_R {hold[0]:.2f} to {hold[1]:.2f}"
        if hold is not None and hold[1] > 0
        else ("; over the stop no gain holds at any end" if hold is not None else "")
    )
    console.print(
        Text(
            f"over the plausible ranges of the values the paper does not fix (steady test): K_R "
            f"{result.robust_verdict}; margin K_max / K_R {lo:.2f} to {hi:.2f}{over_stop}",
            style="bold green" if passes else "bold red",
        )
    )


def interval_table(result) -> Table:
    """The gain interval: the lower bound, the verified upper bound and the screen's, the onset of
    sustained oscillation, the bound over the stop (and leak-free), the configured gain."""
    verified = bool(result.verified)
    ok_min, ok_max = result.margin_min >= 1, result.margin_max >= 1
    table = Table(show_edge=False, pad_edge=False, title="Gain interval", title_justify="left")
    table.add_column("", style="bold")
    table.add_column("gain [1/N]", justify="right")
    table.add_column("margin", justify="right")
    if result.gain_min > 0:
        table.add_row(
            "lower bound K_min (Eq. 18)",
            f"{result.gain_min:.3e}",
            Text(f"{result.margin_min:.2f}", style="green" if ok_min else "bold red"),
        )
    else:
        table.add_row("lower bound K_min", "none", "")
    label = "upper bound K_max, verified" if verified else "upper bound K_max, linear"
    table.add_row(
        label,
        f"{result.gain_max:.3e}",
        Text(f"{result.margin_max:.2f}", style="green" if ok_max else "bold red"),
    )
    if verified:
        ratio = f" (x{result.gain_max_linear / result.gain_max:.2f})" if result.gain_max > 0 else ""
        table.add_row(f"  linear screen K_max{ratio}", f"{result.gain_max_linear:.3e}", "")
        onset = result.gain_onset
        if math.isfinite(onset):
            table.add_row("  sustained oscillation from", f"{onset:.3e}", "")
    hold = result.stable_over_stop
    if hold is not None:
        bound = result.gain_max_hold
        table.add_row(
            f"bound over the stop ({result.decided_by} test)",
            f"{bound:.3e}" if bound > 0 else "none",
            Text(f"{result.margin_max_hold:.2f}", style="green" if hold else "bold red"),
        )
        if result.leak_free:
            table.add_row("  leak-free (valve.leakage = 0)", f"{result.gain_max_hold_leak_free:.3e}", "")
    table.add_row("configured gain K_R", f"{result.gain:.3e}", "")
    return table


def verified_table(result) -> Table:
    """The verified upper bound per friction coefficient and loaded side, with the linear one."""
    table = Table(
        show_edge=False, pad_edge=False, title="Upper bound per mu (nonlinear model)", title_justify="left"
    )
    for name, justify in (
        ("mu", "right"),
        ("travel", "left"),
        ("force [N]", "right"),
        ("K_max [1/N]", "right"),
        ("linear", "right"),
        ("hunts at", "right"),
        ("margin", "right"),
    ):
        table.add_column(name, justify=justify, no_wrap=True)
    for v in sorted(result.verified, key=lambda v: (v.side, v.mu)):
        margin = v.gain_max / result.gain
        hunt = f"+-{v.amplitude:,.0f} N {v.frequency:.0f} Hz" if math.isfinite(v.gain_hunt) else "-"
        table.add_row(
            f"{v.mu:.3f}" + ("*" if v.friction == "state-dependent" else ""),
            v.side,
            f"{v.force:,.0f}",
            f"{v.gain_max:.3e}",
            f"x{v.ratio:.2f}",
            hunt,
            Text(f"{margin:.2f}", style="green" if margin >= 1 else "bold red"),
        )
    return table


_SHOWN = {"m**3": (1e6, "ml"), "m**3/s": (6e4, "l/min"), "N/m": (1e-6, "kN/mm"), "N*s/m": (1e-3, "kN s/m")}
"""SI unit of an uncertain value: (factor, the unit a reader knows) for the report (JSON keeps SI)."""


def _range_text(row) -> str:
    if row["unit"] == "x":
        return f"x{row['low']:g} to x{row['high']:g}"
    scale, name = _SHOWN.get(row["unit"], (1.0, "" if row["unit"] == "1" else row["unit"]))
    return f"{row['low'] * scale:.3g}-{row['high'] * scale:.3g} {name}".rstrip()


def robustness_table(result) -> Table:
    """The verified bound at each end of each uncertain value's range, at the worst point."""
    worst = result.worst_verified
    table = Table(
        show_edge=False,
        pad_edge=False,
        title=f"K_max [1/N] over the plausible ranges, one value at a time ({_point_text(worst)})",
        title_justify="left",
    )
    for name in ("value", "kind", "range", "at low", "at high"):
        table.add_column(
            name, justify="left" if name in ("value", "kind", "range") else "right", no_wrap=True
        )
    for row in result.robustness:
        lo, hi = row["gain_max_low"], row["gain_max_high"]
        table.add_row(
            row["field"],
            row["kind"],
            _range_text(row),
            Text(f"{lo:.3g}", style="green" if lo > result.gain else "bold red"),
            Text(f"{hi:.3g}", style="green" if hi > result.gain else "bold red"),
        )
    return table


def hold_table(result, points, title: str) -> Table:
    """The bound over the stop per friction coefficient and loaded side: the steady test's, the
    drift test's, the lower of the two, and the drift at the gain where it was measured."""
    title += (
        " (K_max in 1/N: the steady test's, the drift and hold-hunting tests', the lower; the drift "
        "and what is allowed in mm/s)"
    )
    table = Table(show_edge=False, pad_edge=False, title=title, title_justify="left")
    for name in ("mu", "travel", "steady", "drift/hunt", "over stop", "drift", "allowed"):
        table.add_column(name, justify="left" if name == "travel" else "right", no_wrap=True)
    for v in sorted(points, key=lambda v: (v.side, v.mu)):
        ok = v.gain_max_hold >= result.gain
        table.add_row(
            f"{v.mu:.3f}",
            v.side,
            f"{v.gain_max:.3e}",
            f"{v.gain_max_drift:.3e}" if v.gain_max_drift > 0 else "none",
            Text(
                f"{v.gain_max_hold:.3e}" if v.gain_max_hold > 0 else "none",
                style="green" if ok else "bold red",
            ),
            f"{v.drift_rate * 1e3:+.2f}" if math.isfinite(v.drift_rate) else "-",
            f"{v.drift_allowed * 1e3:.2f}",
        )
    return table


def stability_map(result) -> Text:
    """Margin of the configured gain over mu (columns) and force (rows), linear screen."""
    mus = sorted({p.mu for p in result.points})
    forces = sorted({p.force for p in result.points}, reverse=True)
    cell: dict[tuple[float, float], float] = {}
    for p in result.points:
        key = (p.mu, p.force)
        cell[key] = min(cell.get(key, math.inf), p.margin(result.gain))
    text = Text("margin of K_R, linear screen (min over sides): >= 1 stable, < 1 unstable\n", style="dim")
    text.append("  force [N] | " + " ".join(f"{m:6.3f}" for m in mus) + "   <- mu\n")
    for f in forces:
        text.append(f"{f:11,.0f} | ")
        for m in mus:
            v = cell.get((m, f))
            if v is None:
                text.append("     -", style="dim")
            else:
                text.append(f"{min(v, 99.9):6.2f}", style="green" if v >= 1 else "bold red")
            text.append(" ")
        text.append("\n")
    return text
