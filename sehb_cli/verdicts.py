"""Verdicts over a stated horizon: the one definition of each dynamic verdict of the brake.

A brake is judged over a whole stop, not only a step: the supporting piston can drift while the
force looks held (a small oscillation pumps it through the check valves, a leaking valve drains
its chamber), and it holds only while it has stroke left. Each function here measures one
verdict over the samples it is given, and so over the horizon the caller states: the tail of a
step (``simulate``), the hold of a stop from the build-up to standstill (``stop``, ``duty``,
the gate), or a verification run (``check-stability``). Every caller reports the horizon with
the verdict.

Sign convention: the supporting piston's position x_s is positive towards the end stop of
chamber A, the chamber the friction force pressurises in the simulated direction of travel
(:mod:`sehb_cli.model.core`); a positive drift moves it towards that stop. No I/O, no printing.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

HUNTING_WINDOW = 0.5
"""Length of the windows through a stop's hold in which hunting is judged, [s]: ten periods of
the slowest oscillation the loop shows (about 20 Hz), and short against the stop's changes of
speed and friction, which a linear trend per window removes."""
OSCILLATION_THRESHOLD = 0.005
"""Peak-to-peak of a force in a window, as a fraction of the reference, above which the window
oscillates, [-] (the step's definition of steady, :data:`sehb_cli.simulate.OSCILLATION_THRESHOLD`)."""
END_STOP_THRESHOLD = 0.01
"""End-stop force, as a fraction of the reference, above which the piston counts as on its end
stop, [-] (the step's definition, :data:`sehb_cli.simulate.END_STOP_THRESHOLD`)."""
HOLD_DELAY = 0.5
"""A hold starts this long after the force first reaches 90 % of its reference (past the
build-up's overshoot), [s]: a stop's hold and the hold of a verification step alike."""
DRIFT_MIN_SPAN = 0.05
"""Shortest horizon over which a drift rate is fitted, [s]; shorter: no rate."""


def drift_rate(t: np.ndarray, x: np.ndarray) -> float | None:
    """The net velocity of the piston over the samples, [m/s]: the slope of the least-squares line
    through x(t) (an oscillation about the trend does not bias it); None over a horizon shorter
    than :data:`DRIFT_MIN_SPAN` or with fewer than three samples."""
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if len(t) < 3 or t[-1] - t[0] < DRIFT_MIN_SPAN:
        return None
    tc = t - t.mean()
    return float(np.dot(tc, x - x.mean()) / np.dot(tc, tc))


def hold_time(reserve: float, rate: float | None) -> float | None:
    """How long the piston holds at ``rate`` before it reaches its end stop, [s]: the stroke left
    ``reserve`` [m] over the drift towards the stop; None where it does not drift towards it (no
    limit from the drift), 0 where no stroke is left."""
    if reserve <= 0.0:
        return 0.0
    if rate is None or rate <= 0.0:
        return None
    return float(reserve / rate)


def stroke_metrics(
    t: np.ndarray, x: np.ndarray, stroke_a: float, stroke_b: float, hold_from: float, hold_to: float
) -> dict[str, Any]:
    """The supporting piston over a hold from ``hold_from`` to ``hold_to`` (SI).

    ``stroke_a`` and ``stroke_b`` are its travel to the end stops of chamber A (x > 0) and B
    (x < 0) from the released position. Returns the drift rate over the hold (signed, towards A
    positive), the stroke used at the end of the hold and the reserve left there towards the
    stop the piston was loaded against (A), as a length and as a fraction of what it had at the
    released position, and the hold time: the reserve at the start of the hold over the drift.
    The drift is fitted over the hold while the piston is free (``drift_horizon``, [s]): up to
    where it reaches an end stop, if it does; over the half second before it does where that is
    (nearly) at the start of the hold."""
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    # the drift is that of the free piston: up to where it comes within 0.1 % of its stroke of
    # either end stop (on the stop it no longer moves, whatever drains its chamber)
    margin = 1e-3 * max(stroke_a, stroke_b)
    free = (x < stroke_a - margin) & (x > -stroke_b + margin)
    blocked = np.nonzero((t >= hold_from) & ~free)[0]
    drift_to = min(hold_to, float(t[blocked[0]])) if len(blocked) else hold_to
    drift_from = hold_from
    if drift_to - hold_from < DRIFT_MIN_SPAN:
        # on its stop (nearly) from the start of the hold: the drift that took it there
        on = np.nonzero(~free)[0]
        drift_to = float(t[on[0]]) if len(on) else drift_to
        drift_from = max(float(t[0]), drift_to - 10 * DRIFT_MIN_SPAN)
    hold = (t >= drift_from) & (t <= drift_to)
    rate = drift_rate(t[hold], x[hold]) if hold.any() else None
    x_start = float(np.interp(hold_from, t, x))
    x_end = float(np.interp(hold_to, t, x))
    reserve_end = stroke_a - x_end
    reserve_start = stroke_a - x_start
    return {
        "drift_rate": rate,
        "drift_horizon": float(drift_to - drift_from),
        "stroke_used": x_end,
        "stroke_used_max": float(np.max(x)),
        "stroke_reserve": reserve_end,
        "stroke_reserve_fraction": reserve_end / stroke_a if stroke_a > 0 else math.nan,
        "stroke_reserve_min": float(min(stroke_a - np.max(x), stroke_b + np.min(x))),
        "hold_time": hold_time(reserve_start, rate),
    }


def _windows(t0: float, t1: float, window: float) -> np.ndarray:
    n = max(int(math.floor((t1 - t0) / window)), 1)
    return np.linspace(t0, t1, n + 1)


def hunting(
    t: np.ndarray,
    forces: list[np.ndarray],
    reference: float,
    hold_from: float,
    hold_to: float,
    window: float = HUNTING_WINDOW,
) -> dict[str, Any]:
    """Hunting anywhere in a hold: the step's steady test applied in windows through it.

    The hold is cut into windows of about ``window``; in each, every force has its linear trend
    removed (the slow changes of a stop: speed, friction, the centring springs as the piston
    drifts) and its peak-to-peak taken as a fraction of ``reference``. A window hunts where the
    largest exceeds :data:`OSCILLATION_THRESHOLD`. Returns the largest peak-to-peak, the share of
    windows that hunt, the first and the worst window's start ([s]) and the window length."""
    t = np.asarray(t, dtype=float)
    worst, worst_at, first_at, hunting_windows, n = 0.0, None, None, 0, 0
    if hold_to > hold_from:
        edges = _windows(hold_from, hold_to, window)
        for a, b in zip(edges[:-1], edges[1:], strict=True):
            sel = (t >= a) & (t <= b)
            if np.count_nonzero(sel) < 4:
                continue
            n += 1
            tt = t[sel] - a
            pp = 0.0
            for f in forces:
                ff = np.asarray(f, dtype=float)[sel]
                trend = np.polyval(np.polyfit(tt, ff, 1), tt)
                pp = max(pp, float(np.ptp(ff - trend)) / reference)
            if pp > OSCILLATION_THRESHOLD:
                hunting_windows += 1
                first_at = a if first_at is None else first_at
            if pp > worst:
                worst, worst_at = pp, float(a)
    return {
        "hunting_peak_to_peak": worst,
        "hunting_share": hunting_windows / n if n else 0.0,
        "hunting_first": first_at,
        "hunting_worst_at": worst_at,
        "hunting_window": float(window),
    }


def end_stop_force(t: np.ndarray, stop_force: np.ndarray, hold_from: float, hold_to: float) -> dict[str, Any]:
    """The force on the supporting piston's end stops: its peak over the whole run and the first
    time it exceeds a negligible 1 N after ``hold_from`` ([N], [s]; None: never)."""
    t = np.asarray(t, dtype=float)
    f = np.abs(np.asarray(stop_force, dtype=float))
    hold = (t >= hold_from) & (t <= hold_to)
    on = np.nonzero(hold & (f > 1.0))[0]
    return {
        "peak_support_stop_force": float(f.max()) if len(f) else 0.0,
        "end_stop_from": float(t[on[0]]) if len(on) else None,
    }


def hold_checks(
    req: Any,
    metrics: dict[str, Any],
    reference: float,
    horizon: str,
    ripple: tuple[float, str, str] | None = None,
    leakage: float | None = None,
    mu_required: float | None = None,
) -> list[Any]:
    """The checks of a hold over ``horizon`` (words: "hold 0.8 to 26.6 s"): the
    measured force within ``requirements.hold_force_band``, the piston off its end stops, no
    hunting in any window, and ``requirements.min_stroke_reserve`` of its stroke left at the end.

    ``metrics`` are a stop's (:func:`sehb_cli.stop.stop_metrics`); ``req`` the spec's
    ``[requirements]``. Each check names its horizon in its description. ``ripple`` (limit [-],
    its source, its words) replaces :data:`OSCILLATION_THRESHOLD` for a switching law, whose
    force steps by design within its band (the three-level law's 2 x deadband): hunting is then
    a peak-to-peak beyond what the law is made to do.

    A hint names only what can change the result: ``leakage`` (the valve's, [m^3/(s Pa)]; None:
    not known) of 0 leaves valve.leakage out of it, and where the least mu of the stop
    (``metrics["mu_min"]``) is below ``mu_required`` (Eq. 1) the force hint says that the friction
    is too low for the brake to self-energise, which no gain mends."""
    from sehb_cli.sizing import Check

    hunt_limit, hunt_source, hunt_words = (
        ripple if ripple is not None else (OSCILLATION_THRESHOLD, "verdicts.OSCILLATION_THRESHOLD", "")
    )

    def made(*args: Any, hint: str = "") -> Check:
        check = Check.of(*args, hint=hint)
        return check if not check.passed else dataclasses.replace(check, hint="")

    from sehb_cli.units import signed

    rate = metrics["drift_rate"]
    drift = f"drift {signed(rate * 1e3, 2)} mm/s" if rate is not None else "no drift measured"
    leak_free = leakage is not None and leakage <= 0.0
    # what sets the loop: the gain, or a switching law's own settings (the three-level law has none)
    loop = "controller.gain lower" if ripple is None else "the switching law's [controller] settings"
    leak_words = "" if leak_free else ", valve.leakage lower"
    mu_least = metrics.get("mu_min")
    force_hint = (
        "controller.gain lower (sehb check-stability), or a larger "
        "support_cylinder.chamber_volume where the piston runs out of stroke"
    )
    if mu_required is not None and mu_least is not None and mu_least < mu_required:
        force_hint = (
            f"the friction (mu {mu_least:.3g} at least) is below the {mu_required:.3g} the brake needs "
            "to self-energise ([PTMC07] Eq. 1 mu >= i_L A_Sup / (2 A_BA)); no gain holds the force: "
            "friction.mu_min higher, or calliper ratio, supporting area or actuator bore changed"
        )
    held = metrics["hold_time"]
    hold_words = (
        "" if held is None else (f", hold time {held:.1f} s" if held < 3600.0 else ", hold time over an hour")
    )
    return [
        made(
            "hold_force",
            max(metrics["force_deviation_max"], 1e-12),
            "<=",
            req.hold_force_band,
            "1",
            f"Measured force within +-{req.hold_force_band * 100:g} % of its reference, {horizon}",
            "requirements.hold_force_band",
            hint=force_hint,
        ),
        made(
            "hold_end_stop",
            max(metrics["peak_support_stop_force"], 1e-12),
            "<=",
            END_STOP_THRESHOLD * reference,
            "N",
            f"Supporting piston off its end stops, {horizon}"
            + (
                f" (on a stop from {metrics['end_stop_from']:.1f} s)"
                if metrics.get("end_stop_from") is not None
                else ""
            ),
            "verdicts.END_STOP_THRESHOLD",
            hint=f"support_cylinder.chamber_volume larger{leak_words}, or {loop} ({drift}{hold_words})",
        ),
        made(
            "hold_hunting",
            max(metrics["hunting_peak_to_peak"], 1e-12),
            "<=",
            hunt_limit,
            "1",
            f"Force peak-to-peak in every {metrics['hunting_window']:g} s window{hunt_words}, {horizon}",
            hunt_source,
            hint="controller.gain lower, below the bound sehb check-stability verifies over the stop",
        ),
        made(
            "stroke_reserve",
            max(metrics["stroke_reserve_fraction"], 1e-12),
            ">=",
            req.min_stroke_reserve,
            "1",
            f"Supporting piston's stroke left at the end, {horizon} "
            f"({signed(max(metrics['stroke_reserve'], 0.0) * 1e3, 1, sign=False)} mm left; "
            f"{drift}{hold_words})",
            "requirements.min_stroke_reserve",
            hint=(
                f"support_cylinder.chamber_volume larger, or {loop} (the valve is leak-free: the "
                "drift comes from the loop, sehb check-stability)"
                if leak_free
                else "support_cylinder.chamber_volume larger, or valve.leakage lower (a leak-free "
                "valve: valve.leakage = 0)"
            ),
        ),
    ]
