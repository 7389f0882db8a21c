"""The measured data of ``sehb fit``, read from files into the arrays of :mod:`sehb_cli.fit`.

Two kinds of file, in any mix:

- a time series, CSV: a header row ``t [s],support_force [N],p_bore [bar],...`` (the columns that
  ``sehb simulate --csv`` writes, in any units of the right dimension), a time column first, then
  one column per measured state or signal; times strictly increasing, no empty or NaN cells;
- a TOML file of events, limits and fit settings::

      [step]
      force = "5000 N"            # the step applied (or --step)
      at = "0 s"                  # when it was applied, on the data's clock (default 0)
      duration = "0.6 s"          # simulated time after the step (default: the data's end, >= 0.6 s)
      [events]                    # times from the step, "value +- tolerance"
      contact = "60 ms +- 10 ms"
      [limits]                    # one-sided limits on response metrics
      overshoot = "<= 10 %"
      [fit]                       # what to fit, as --param takes it
      parameters = ["stiffness.calliper_and_disc = 5 : 500 kN/mm"]

Every problem is a :class:`~sehb_cli.errors.SpecError` naming the file, the column or key, the
value and what is expected.
"""

from __future__ import annotations

import csv
import dataclasses
import hashlib
import math
import re
from dataclasses import dataclass, field
from io import StringIO
from pathlib import Path
from typing import Any

import numpy as np

from sehb_cli.errors import SehbError, SpecError, UnitError
from sehb_cli.fit import (
    EVENT_METRICS,
    LIMIT_METRICS,
    TIME_METRICS,
    EventTarget,
    FitData,
    LimitTarget,
    Parameter,
    Sensor,
    Series,
)

DEFAULT_DURATION = 0.6
"""Simulated time after the step when the data do not say, [s] (the simulate default)."""
BOUND_FACTOR = 5.0
"""Default bounds of a fitted parameter: its value divided and multiplied by this, [-]."""
_HEADER = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*(?:\[(.*)\])?\s*$")


def signal_units() -> dict[str, str]:
    """The SI unit of every state and signal of a step response (the names ``simulate --csv``
    writes)."""
    from sehb_cli.model.columns import SIGNAL_UNITS, STATE_UNITS

    return {**STATE_UNITS, **SIGNAL_UNITS}


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _factor(unit: str, si: str, where: str) -> float:
    from sehb_cli.units import parse_quantity

    text = unit.strip()
    if si == "1" and text in ("", "1", "-"):
        return 1.0
    try:
        return parse_quantity(f"1 {text}", si)
    except UnitError as exc:
        raise UnitError(f"{where}: unit [{text}]: {exc}") from None


ABSURD = {
    "N": 1e8,
    "Pa": 1e10,
    "m": 10.0,
    "m/s": 1e3,
    "m**3": 1.0,
    "m**3/s": 1.0,
    "1": 1e6,
    "1/s": 1e9,
    "1/N": 1e3,
    "K": 1e4,
}
"""Largest magnitude of a measured value, SI, per unit: far above anything a brake's bench logs
(100 MN, 100 kbar, 10 m, 1 m^3), below where squares of residuals overflow. A value beyond it is
a logger's fault value or a wrong unit in the header, never a measurement."""


def _read_rows(path: Path) -> list[tuple[int, list[str]]]:
    """The non-empty rows of a CSV file with their row numbers (the first row is 1); a byte-order
    mark (as spreadsheets write it) is read as none; a malformed row (an unclosed quote) is a
    SpecError naming the file and the row."""
    name = str(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise SpecError(f"{name}: cannot read ({exc.strerror})", source=name) from None
    except UnicodeDecodeError:
        raise SpecError(f"{name}: not a text CSV file (expected UTF-8)", source=name) from None
    rows: list[tuple[int, list[str]]] = []
    reader = csv.reader(StringIO(text, newline=""), strict=True)
    number = 0
    while True:
        number += 1
        line = reader.line_num + 1
        try:
            row = next(reader)
        except StopIteration:
            break
        except csv.Error as exc:
            raise SpecError(
                f"{name}: row {number} (line {line}): malformed CSV ({exc}); expected plain numbers "
                "separated by commas (a quote that opens a field must close it)",
                source=name,
            ) from None
        if row and any(c.strip() for c in row):
            rows.append((number, row))
    return rows


def read_series(path: Path, step_at: float = 0.0, signals: list[str] | None = None) -> list[Series]:
    """The columns of a CSV time series in SI, at times from the step (``step_at`` NaN: on the
    file's clock), those before it too (the brake at rest, and the noise); ``signals`` restricts
    them.

    Header names match the model's columns whatever their case; a column that ``signals`` does
    not select is not read (its name and cells may be anything); without ``signals`` a column of
    NaN alone (``simulate --csv`` writes one where a signal does not apply) is left out. One
    signal in two columns is refused, naming both."""
    name = str(path)
    rows = _read_rows(path)
    if len(rows) < 3:
        raise SpecError(f"{name}: expected a header row and at least two rows of data", source=name)
    known = signal_units()
    lower = {k.lower(): k for k in known}
    header = rows[0][1]
    if len(header) == 1 and any(sep in header[0] for sep in ";\t"):
        sep = "semicolons" if ";" in header[0] else "tabs"
        raise SpecError(
            f"{name}: the header row '{header[0][:60]}' is one column split by {sep}; expected a "
            "comma-separated file (export the log with commas, and points as decimal marks)",
            source=name,
        )
    parsed = []
    for i, cell in enumerate(header):
        match = _HEADER.match(cell)
        if match is None:
            if i and signals is not None:
                parsed.append(("", ""))  # not selected, whatever it says
                continue
            raise SpecError(f"{name}: column {i + 1} header '{cell}'; expected 'name [unit]'", source=name)
        parsed.append((match.group(1), match.group(2) if match.group(2) is not None else ""))
    time_name, time_unit = parsed[0]
    if time_name.lower() not in ("t", "time"):
        raise SpecError(f"{name}: the first column is '{header[0]}'; expected the time, 't [s]'", source=name)
    time_factor = _factor(time_unit or "s", "s", f"{name}: column '{header[0]}'")
    wanted = None if signals is None else {lower.get(s.lower(), s) for s in signals}
    columns: list[tuple[int, str, float]] = []  # (index, signal, factor to SI)
    for i, ((label, unit), cell) in enumerate(zip(parsed[1:], header[1:], strict=True), start=1):
        signal = lower.get(label.lower())
        if wanted is not None and signal not in wanted:
            continue
        if signal is None:
            close = [k for k in known if k.startswith(label.lower()[:4])][:3]
            hint = f" (did you mean {', '.join(close)}?)" if close else ""
            raise SpecError(
                f"{name}: column '{cell}': unknown signal '{label}'{hint}; expected a state or signal that "
                "sehb simulate --csv writes (or pick columns with --signal)",
                source=name,
            )
        si = known[signal].replace("^", "**")
        columns.append((i, signal, _factor(unit or si, si, f"{name}: column '{cell}'")))
    seen: dict[str, str] = {}
    for i, signal, _ in columns:
        if signal in seen:
            raise SpecError(
                f"{name}: signal '{signal}' is in two columns, '{seen[signal]}' and '{header[i]}'; "
                "expected one column per signal (remove one)",
                source=name,
            )
        seen[signal] = header[i]
    if wanted is not None:
        missing = [s for s in signals or [] if lower.get(s.lower(), s) not in seen]
        if missing:
            unknown = [s for s in missing if s.lower() not in lower]
            what = "unknown signal" if unknown else "no column for it"
            raise SpecError(
                f"{name}: --signal {', '.join(missing)}: {what} in this file; its columns are "
                f"{', '.join(h for h in header[1:])}",
                field="--signal",
                source=name,
            )
    if not columns:
        raise SpecError(f"{name}: no signal column besides the time", source=name)
    data = np.full((len(rows) - 1, len(header)), np.nan)
    read = [0] + [i for i, _, _ in columns]
    for k, (r, row) in enumerate(rows[1:]):
        if len(row) != len(header):
            raise SpecError(f"{name}: row {r} has {len(row)} cells; expected {len(header)}", source=name)
        for c in read:
            cell = row[c]
            try:
                data[k, c] = float(cell)
            except ValueError:
                raise SpecError(
                    f"{name}: row {r}, column '{header[c]}': '{cell}' is not a number", source=name
                ) from None
    if wanted is None:  # a column of NaN alone is a signal that does not apply: not fitted
        columns = [col for col in columns if not np.all(np.isnan(data[:, col[0]]))]
        if not columns:
            raise SpecError(f"{name}: no signal column with numbers besides the time", source=name)
    for c, signal, factor in [(0, "t", time_factor), *columns]:
        values = data[:, c] * factor
        si = "s" if c == 0 else known[signal].replace("^", "**")
        limit = 1e6 if c == 0 else ABSURD.get(si, 1e12)
        bad = ~np.isfinite(values) | (np.abs(values) > limit)
        if np.any(bad):
            k = int(np.argmax(bad))
            raise SpecError(
                f"{name}: row {rows[k + 1][0]}, column '{header[c]}': {row_cell(rows, k, c)}; expected a "
                f"finite number (no NaN) of magnitude below {limit:.0e} {si.replace('**', '^')}",
                source=name,
            )
    t = data[:, 0] * time_factor
    if np.any(np.diff(t) <= 0):
        k = int(np.argmax(np.diff(t) <= 0)) + 1
        raise SpecError(
            f"{name}: row {rows[k + 1][0]}: the time does not increase; expected strictly increasing times",
            source=name,
        )
    if math.isfinite(step_at) and np.count_nonzero(t - step_at >= 0.0) < 2:
        raise SpecError(
            f"{name}: the data end at t = {t[-1]:.4g} s, before the step at {step_at:.4g} s; expected data "
            "after the step (see --step-at)",
            source=name,
        )
    shift = step_at if math.isfinite(step_at) else 0.0
    return [Series(signal, t - shift, data[:, c] * factor, source=name) for c, signal, factor in columns]


def row_cell(rows: list[tuple[int, list[str]]], k: int, c: int) -> str:
    """The cell of data row ``k`` (0: the first after the header), column ``c``, as written."""
    return rows[k + 1][1][c].strip()


@dataclass
class EventsFile:
    """What a TOML data file says (SI); None where it says nothing."""

    step: float | None = None
    at: float | None = None
    duration: float | None = None
    events: list[EventTarget] = field(default_factory=list)
    limits: list[LimitTarget] = field(default_factory=list)
    parameters: list[str] = field(default_factory=list)
    starts: int | None = None


def _quantity(text: Any, si: str, where: str) -> float:
    from sehb_cli.units import parse_quantity

    if isinstance(text, bool) or not isinstance(text, (str, int, float)):
        raise UnitError(f"{where}: {text!r}; expected a quantity such as '60 ms'")
    try:
        return parse_quantity(text, si)
    except UnitError as exc:
        raise UnitError(f"{where}: {exc}") from None


def _split_tolerance(text: str, where: str) -> tuple[str, str | None]:
    parts = re.split(r"\+-|\u00b1|\+/-", text)
    if len(parts) > 2:
        raise UnitError(f"{where}: '{text}'; expected 'value +- tolerance'")
    return parts[0].strip(), (parts[1].strip() if len(parts) == 2 else None)


def _metric_unit(metric: str) -> str:
    if metric in TIME_METRICS:
        return "s"
    return "Pa" if metric.startswith("peak_") else "1"


def read_events(path: Path) -> EventsFile:
    """Events, limits and fit settings of a TOML data file."""
    from sehb_cli import io

    name = str(path)
    raw = io.read_toml(path)
    allowed = {"step", "events", "limits", "fit"}
    for key in raw:
        if key not in allowed:
            raise SpecError(
                f"{name}: [{key}]: unknown table; expected {', '.join(sorted(allowed))}", source=name
            )
    out = EventsFile()
    step = raw.get("step", {})
    if not isinstance(step, dict):
        raise SpecError(f"{name}: step: expected a table [step]", source=name)
    for key in step:
        if key not in ("force", "at", "duration"):
            raise SpecError(f"{name}: step.{key}: unknown key; expected force, at, duration", source=name)
    from sehb_cli.limits import STEP_MAX, STEP_MIN, T_END_MAX

    if "force" in step:
        out.step = _quantity(step["force"], "N", f"{name}: step.force")
        if not STEP_MIN <= out.step <= STEP_MAX:  # named as written, not as the --step it stands for
            raise SpecError(
                f"{name}: step.force: {step['force']!r}; expected a force from {STEP_MIN:g} to "
                f"{STEP_MAX:g} N such as '5000 N'",
                source=name,
            )
    if "at" in step:
        out.at = _quantity(step["at"], "s", f"{name}: step.at")
    if "duration" in step:
        out.duration = _quantity(step["duration"], "s", f"{name}: step.duration")
        if not 0 < out.duration <= T_END_MAX:  # named as written, not as a --t-end fit does not have
            raise SpecError(
                f"{name}: step.duration: {step['duration']!r}; expected a time above 0 and up to "
                f"{T_END_MAX:g} s such as '0.6 s'",
                source=name,
            )
    for key, value in _table(raw, "events", name).items():
        where = f"{name}: events.{key}"
        if key not in EVENT_METRICS and key not in TIME_METRICS:
            raise SpecError(
                f"{where}: unknown event; expected one of {', '.join(EVENT_METRICS)}", source=name
            )
        if not isinstance(value, str):
            raise SpecError(
                f"{where}: {value!r}; expected 'value +- tolerance' such as '60 ms +- 10 ms'", source=name
            )
        centre, tol = _split_tolerance(value, where)
        if tol is None:
            raise SpecError(f"{where}: '{value}' has no tolerance; expected '{value} +- 10 ms'", source=name)
        t = _quantity(centre, "s", where)
        dt = _quantity(tol, "s", where)
        if not (t >= 0 and dt > 0):
            raise SpecError(f"{where}: '{value}'; expected a time >= 0 and a tolerance > 0", source=name)
        if t > T_END_MAX:  # beyond the longest step a fit simulates: a unit slip, never reachable
            raise SpecError(
                f"{where}: '{value}' ({t:.4g} s after the step); expected a time up to {T_END_MAX:g} s, "
                "the longest step a fit simulates, such as '60 ms +- 10 ms'",
                source=name,
            )
        out.events.append(EventTarget(key, t, dt, source=name))
    for key, value in _table(raw, "limits", name).items():
        where = f"{name}: limits.{key}"
        if key not in LIMIT_METRICS:
            raise SpecError(
                f"{where}: unknown metric; expected one of {', '.join(LIMIT_METRICS)}", source=name
            )
        match = re.match(r"^\s*(<=|>=)\s*(.+)$", value) if isinstance(value, str) else None
        if match is None:
            raise SpecError(
                f"{where}: {value!r}; expected '<= value' or '>= value' such as '<= 10 %'", source=name
            )
        centre, tol = _split_tolerance(match.group(2), where)
        unit = _metric_unit(key)
        limit = _quantity(centre, unit, where)
        if tol is not None:
            tolerance = _quantity(tol, unit, where)
        else:
            tolerance = 0.1 * abs(limit) if limit != 0 else (0.01 if unit == "1" else 1e5)
        if tolerance <= 0:
            raise SpecError(f"{where}: tolerance {tol}; expected > 0", source=name)
        _refuse_unreachable(key, limit, match.group(1), value, where, name)
        out.limits.append(LimitTarget(key, limit, tolerance, match.group(1) == "<=", source=name))
    settings = _table(raw, "fit", name)
    for key in settings:
        if key not in ("parameters", "starts"):
            raise SpecError(f"{name}: fit.{key}: unknown key; expected parameters, starts", source=name)
    params = settings.get("parameters", [])
    if not isinstance(params, list) or not all(isinstance(p, str) for p in params):
        raise SpecError(
            f"{name}: fit.parameters: expected a list of strings such as "
            "['valve.nominal_flow = 1 : 8 l/min']",
            source=name,
        )
    out.parameters = list(params)
    if "starts" in settings:
        starts = settings["starts"]
        if isinstance(starts, bool) or not isinstance(starts, int) or not 1 <= starts <= 20:
            raise SpecError(
                f"{name}: fit.starts: {starts!r}; expected a whole number from 1 to 20", source=name
            )
        out.starts = starts
    return out


METRIC_RANGES: dict[str, tuple[float, float, str]] = {
    "overshoot": (0.0, math.inf, "the peak's excess over the step, 0 when none"),
    "overshoot_braking": (0.0, math.inf, "the peak's excess over the step, 0 when none"),
    "valve_reopening": (0.0, 2.0, "a rise of the opening, which spans -1 to 1 of the full opening"),
    "tail_peak_to_peak": (0.0, math.inf, "a peak-to-peak over the step"),
    "final_deviation": (0.0, math.inf, "a largest distance from the step over the step"),
    "final_deviation_braking": (0.0, math.inf, "a largest distance from the step over the step"),
}
"""The values a limit's metric can take by its definition in :func:`sehb_cli.simulate.response_metrics`
(fractions, [-]; with why): the overshoots are ``max(0, (peak - step) / step)``, the deviations and
the tail's peak-to-peak magnitudes, the valve's reopening a rise of an opening clipped to -1 .. 1 (the
4/3 spool's, or the four seat valves' net (x_1 + x_4 - x_2 - x_3) / 2 of openings in 0 .. 1). The
peak pressures have no range by definition (they start at the spec's pressures) and are not here."""


def _refuse_unreachable(metric: str, limit: float, relation: str, given: str, where: str, name: str) -> None:
    """SpecError for a limit its metric can never meet (``<=`` below the metric's least value,
    ``>=`` above its largest, :data:`METRIC_RANGES`): the fit would miss it at any parameter."""
    if metric not in METRIC_RANGES:
        return
    low, high, why = METRIC_RANGES[metric]
    if (relation == "<=" and limit < low) or (relation == ">=" and limit > high):
        span = f"from {low * 100:g} % up" if math.isinf(high) else f"from {low * 100:g} to {high * 100:g} %"
        raise SpecError(
            f"{where}: {given!r} can never hold: {metric} is {span} by its definition ({why}); "
            "expected a limit within that range",
            source=name,
        )


def _table(raw: dict[str, Any], key: str, name: str) -> dict[str, Any]:
    value = raw.get(key, {})
    if not isinstance(value, dict):
        raise SpecError(f"{name}: {key}: expected a table [{key}]", source=name)
    return value


def parse_parameter(text: str, spec: Any, where: str = "--param") -> Parameter:
    """A parameter to fit from ``FIELD`` or ``FIELD = LOW : HIGH [unit]`` (the unit of HIGH
    applies to LOW when LOW has none); the start is the spec's value, default bounds a factor
    of :data:`BOUND_FACTOR` either side, within the field's plausible range."""
    from sehb_cli.spec import field_bounds, field_unit
    from sehb_cli.sweep import field_reader

    name, sep, bounds = text.partition("=")
    name = name.strip()
    section, _, key = name.partition(".")
    value = getattr(getattr(spec, section, None), key, None) if key else None
    try:
        read = field_reader(name)
    except SehbError as exc:
        message = str(exc).replace("--vary", where, 1)
        raise SpecError(message, field=where) from None
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        raise SpecError(f"{where} {name}: the spec gives it no value to start from", field=where)
    if value <= 0:
        raise SpecError(
            f"{where} {name}: {value:.4g}; a fitted value moves by factors, so it must be positive",
            field=where,
        )
    unit = field_unit(name)
    if sep:
        low_text, colon, high_text = bounds.partition(":")
        if not colon:
            raise SpecError(
                f"{where} '{text}'; expected FIELD = LOW : HIGH such as 'valve.nominal_flow = 1 : 8 l/min'",
                field=where,
            )
        low_text, high_text = low_text.strip(), high_text.strip()
        number = re.match(r"^[-+0-9.eE]+$", low_text)
        unit_of_high = re.sub(r"^[-+0-9.eE]+\s*", "", high_text)
        if number and unit_of_high:
            low_text = f"{low_text} {unit_of_high}"
        try:
            lower, upper = read(low_text), read(high_text)
        except SehbError as exc:
            raise SpecError(str(exc).replace("--vary", where, 1), field=where) from None
        if not lower < upper:
            raise SpecError(
                f"{where} {name}: bounds {low_text} : {high_text} are reversed or equal; expected LOW < HIGH",
                field=where,
            )
        if not lower <= value <= upper:
            value = min(max(value, lower), upper)
    else:
        lower, upper = value / BOUND_FACTOR, value * BOUND_FACTOR
        limits = field_bounds((section, key))
        if limits is not None:
            lo, _, hi, _ = limits
            if lo is not None:
                lower = max(lower, lo * (1 + 1e-9) if lo > 0 else value / BOUND_FACTOR)
            if hi is not None:
                upper = min(upper, hi)
    if lower <= 0:
        raise SpecError(f"{where} {name}: lower bound {lower:.4g}; expected > 0", field=where)
    return Parameter(name, float(value), float(lower), float(upper), unit)


@dataclass(frozen=True)
class Measured:
    """Every data file of one fit read together: the data, the parameters to fit (``--param``
    texts, a file's ``[fit]`` entries first) and the number of starts a file asks for."""

    data: FitData
    parameters: tuple[str, ...]
    starts: int | None


LATE_START = 0.05
"""Latest start of a record after a given step time, [s]: a record that starts later has lost the
step's first events (contact at some ten milliseconds), and a clock that starts later is
another clock (--step-at auto finds the step on it)."""


def parse_sensor(text: str) -> Sensor:
    """A signal's sensor, ``SIGNAL: delay, lag``: each named one fitted, or declared with its
    value, ``lag = 2 ms`` (a logger's anti-alias filter as its data sheet gives it)."""
    name, colon, what = text.partition(":")
    name = name.strip()
    items = [w.strip() for w in what.split(",") if w.strip()]
    expected = (
        "expected 'SIGNAL: delay, lag' (either or both, each fitted, or declared as 'lag = 2 ms') such as "
        "'support_force: delay, lag'"
    )
    found: dict[str, float | None] = {}
    for item in items:
        word, eq, value = item.partition("=")
        word = word.strip().lower()
        if word not in ("delay", "lag") or word in found:
            raise UnitError(f"--sensor '{text}'; {expected}", field="--sensor")
        found[word] = None
        if eq:
            known = _quantity(value.strip(), "s", f"--sensor {name} {word}")
            if not 0 <= known <= 1.0:
                raise UnitError(
                    f"--sensor {name} {word}: {value.strip()}; expected 0 to 1 s", field="--sensor"
                )
            found[word] = known
    if not colon or not found:
        raise UnitError(f"--sensor '{text}'; {expected}", field="--sensor")
    signals = {k.lower(): k for k in signal_units()}
    if name.lower() not in signals:
        raise UnitError(
            f"--sensor '{text}': unknown signal '{name}'; expected a signal of the data, e.g. "
            "support_force, p_bore, p_hp (the CSV's column names)",
            field="--sensor",
        )
    return Sensor(
        signals[name.lower()],
        delay="delay" in found and found["delay"] is None,
        lag="lag" in found and found["lag"] is None,
        known_delay=found.get("delay"),
        known_lag=found.get("lag"),
    )


def parse_noise(text: str) -> tuple[str, float]:
    """A signal's noise as the user knows it, ``SIGNAL = VALUE unit`` (one standard deviation)."""
    name, eq, value = text.partition("=")
    known = signal_units()
    lower = {k.lower(): k for k in known}
    signal = lower.get(name.strip().lower())
    if not eq or signal is None:
        raise UnitError(
            f"--noise '{text}'; expected 'SIGNAL = VALUE unit' for a measured signal, such as "
            "'support_force = 50 N'",
            field="--noise",
        )
    sigma = _quantity(value.strip(), known[signal].replace("^", "**"), f"--noise {signal}")
    if not sigma > 0:
        raise UnitError(f"--noise {signal}: {value.strip()}; expected a noise above 0", field="--noise")
    return signal, sigma


def read_all(
    paths: list[Path],
    params: list[str],
    step: float | None = None,
    step_at: float | str | None = None,
    signals: list[str] | None = None,
    sensors: list[str] | None = None,
    noise: list[str] | None = None,
) -> Measured:
    """Read the ``--data`` files of ``sehb fit``: the TOMLs of events, limits and settings first
    (their step, step time, duration and starts unless the command line gives them), then the CSV
    time series. A ``--param`` replaces a file's ``[fit]`` entry of the same field. ``step`` and
    ``step_at`` are SI (None: from a file); ``step_at`` "auto" (the default where neither gives
    it) leaves the series on the data's clock and the fit finds the step on it. ``sensors`` and
    ``noise`` are the texts of ``--sensor`` and ``--noise``."""
    if not paths:
        raise UnitError(
            "--data: no data given; expected a CSV time series or a TOML of events", field="--data"
        )
    series: list[Series] = []
    events: list[Any] = []
    limits: list[Any] = []
    names, files = list(params), []
    duration, starts = None, None
    given = {text.partition("=")[0].strip() for text in params}  # --param overrides the file's
    for path in paths:
        if not path.is_file():  # a CSV or an events file alike
            raise UnitError(f"--data {path}: no such file", field="--data")
    for path in (p for p in paths if p.suffix.lower() == ".toml"):
        read = read_events(path)
        events += read.events
        limits += read.limits
        names = [t for t in read.parameters if t.partition("=")[0].strip() not in given] + names
        step = step if step is not None else read.step
        step_at = step_at if step_at is not None else read.at
        duration = read.duration if read.duration is not None else duration
        starts = read.starts if read.starts is not None else starts
    csvs = [p for p in paths if p.suffix.lower() != ".toml"]
    for option, texts in (("--signal", signals), ("--sensor", sensors), ("--noise", noise)):
        if texts and not csvs:
            raise UnitError(
                f"{option} {', '.join(texts)}: no CSV time series among --data; {option} applies to the "
                "columns of a CSV (events and limits are fitted whole)",
                field=option,
            )
    auto = step_at is None or step_at == "auto"
    for path in paths:
        if path.suffix.lower() != ".toml":
            read_series_ = read_series(path, math.nan if auto else float(step_at), signals or None)
            if not auto and float(read_series_[0].t[0]) > LATE_START:
                raise SpecError(
                    f"{path}: the record starts at {read_series_[0].t[0] + float(step_at):.4g} s, "
                    f"{read_series_[0].t[0]:.4g} s after the step at {float(step_at):.4g} s; expected a "
                    "record from the step on (--step-at auto finds the step on the data's clock)",
                    source=str(path),
                )
            series += read_series_
        files.append((str(path), sha256(path)))
    if step is None:
        raise UnitError(
            "--step: the step applied is not given; expected --step 5000N or [step] force", field="--step"
        )
    given_noise = dict(parse_noise(text) for text in noise or [])
    for signal in given_noise:
        if signal not in {s.signal for s in series}:
            raise UnitError(f"--noise {signal}: no time series of that signal is fitted", field="--noise")
    series = [dataclasses.replace(s, noise=given_noise.get(s.signal)) for s in series]
    t_end = max(
        [duration or 0.0, DEFAULT_DURATION if duration is None else 0.0] + [float(s.t[-1]) for s in series]
    )
    data = FitData(
        step,
        t_end,
        tuple(events),
        tuple(limits),
        tuple(series),
        tuple(files),
        auto_step=auto and bool(series),
        sensors=tuple(parse_sensor(text) for text in sensors or []),
        step_at=0.0 if auto else float(step_at),
    )
    return Measured(data, tuple(names), starts)
