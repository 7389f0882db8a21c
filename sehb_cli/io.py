"""Reading and writing specs: TOML files, the built-in prototype, readable validation errors."""

from __future__ import annotations

import difflib
import re
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from sehb_cli.errors import SpecError
from sehb_cli.spec import (
    NOT_INHERITED,
    REQUIRED_SECTIONS,
    SECTIONS,
    STATED_ONLY,
    Spec,
    field_bounds,
    field_description,
    field_unit,
    merge_with_defaults,
    range_text,
    section_fields,
)
from sehb_cli.units import parse_quantity, written_unit

BOUND_ERRORS = ("greater_than", "greater_than_equal", "less_than", "less_than_equal")

PROTOTYPE = "ifas-prototype.toml"
BUILTIN = "built-in prototype (ifas-prototype.toml)"
PRINTED = "ifas-prototype-printed.toml"
"""The paper's prototype as printed (no value fitted to another rig's data): what a spec leaves out."""


@dataclass(frozen=True)
class LoadedSpec:
    """A validated spec with where it came from and which values are the prototype's defaults."""

    spec: Spec
    source: str
    defaults: tuple[str, ...]
    """Paths ("valve.damping") of the values taken from the prototype."""
    default_sections: tuple[str, ...] = ()
    """Optional sections the spec omits, taken whole from the prototype."""
    provenance: dict[str, str] = field(default_factory=dict)
    """Where each field's value came from, by path: "spec", "printed (Sec. ...)", "choice (reason)"
    or "fitted (interval, data)" (:func:`provenance`)."""


def prototype_text() -> str:
    """The text of the packaged prototype spec (the paper's design, [PTMC07] Sec. 4, calibrated to
    Fig. 10): what every command runs when it is given no spec."""
    return resources.files("sehb_cli").joinpath("data", PROTOTYPE).read_text(encoding="utf-8")


def printed_text() -> str:
    """The text of the packaged printed prototype (the paper's values as printed and documented
    choices, nothing fitted): the defaults of every spec that leaves a value out."""
    return resources.files("sehb_cli").joinpath("data", PRINTED).read_text(encoding="utf-8")


_KEY_COMMENT = re.compile(r"^\s*([A-Za-z0-9_]+)\s*=.*?#\s*(.*)$")
_HEADER = re.compile(r"^\s*\[([A-Za-z0-9_.]+)\]\s*(#.*)?$")


def commented_origins(text: str, raw: dict[str, Any]) -> dict[str, str]:
    """Where each value of a commented spec file (the packaged prototypes) comes from, read from the
    comment on its line: "fitted ..." is fitted (with its interval and data from ``[calibration]``),
    "choice: ..." a documented choice, any other comment the source that prints it ("Sec. 4.1: ..."
    is "printed (Sec. 4.1)"). A key without a comment is a choice of the file."""
    out: dict[str, str] = {}
    section = ""
    for line in text.splitlines():
        header = _HEADER.match(line)
        if header:
            section = header.group(1)
            continue
        match = _KEY_COMMENT.match(line)
        if match and section in SECTIONS:
            out[f"{section}.{match.group(1)}"] = _classify(match.group(2).strip())
    for name, fields in raw.items():
        if name in SECTIONS and isinstance(fields, dict):
            for key in fields:
                out.setdefault(f"{name}.{key}", "choice (this file's value)")
    out.update(fitted_origins(raw))
    return _model_defaults(out)


def _model_defaults(out: dict[str, str]) -> dict[str, str]:
    """``out`` with every field of the spec models it does not name: a field the file leaves out
    takes the model's own default (documented with the field)."""
    out.setdefault(
        "accumulators.high_pressure_initial",
        "choice (left out: the charge the last retraction through the HP accumulator leaves)",
    )
    for name, model in SECTIONS.items():
        for key in model.model_fields:
            out.setdefault(f"{name}.{key}", "choice (the field's default, docs/spec-reference.md)")
    return out


def _classify(comment: str) -> str:
    """A key's comment as its origin: "fitted (...)", "choice (...)" or "printed (...)"."""
    if comment.startswith("fitted"):
        return "fitted (Fig. 10, [calibration])"
    if comment.startswith("choice"):
        reason = comment.removeprefix("choice").lstrip(":").strip()
        return f"choice ({reason or 'not given'})"
    where = re.split(r"[:;(]", comment, maxsplit=1)[0].strip().rstrip(",")
    return f"printed ({where or comment})"


def fitted_origins(raw: dict[str, Any]) -> dict[str, str]:
    """The fields a spec's ``[calibration.parameters]`` lists: "fitted (95 % a to b; data)", or with
    the interval's own name where ``[calibration] interval`` gives one ("sensitivity to the events'
    tolerances a to b; data": an events fit with no residual degree of freedom); "fitted (not
    determined: ...)" where its entry says the data do not determine it."""
    calibration = raw.get("calibration")
    if not isinstance(calibration, dict) or not isinstance(calibration.get("parameters"), dict):
        return {}
    files = [item.get("file") for item in calibration.get("data", []) if isinstance(item, dict)]
    data = ", ".join(Path(str(f)).name for f in files if f) or "[calibration]"
    kind = calibration.get("interval")
    kind = kind if isinstance(kind, str) and kind else "95 %"
    out = {}
    for path, entry in calibration["parameters"].items():
        interval = entry.get("ci95") if isinstance(entry, dict) else None
        span = (
            f"{kind} {interval[0]} to {interval[1]}; "
            if isinstance(interval, list) and len(interval) == 2
            else ""
        )
        determined = not (isinstance(entry, dict) and entry.get("identifiable") is False)
        out[str(path)] = f"fitted ({span}{data})" if determined else f"fitted (not determined: {span}{data})"
    return out


def provenance(raw: dict[str, Any], defaults: tuple[str, ...], base: dict[str, str]) -> dict[str, str]:
    """Where every field of a merged spec came from: "spec" where the user states it (or "fitted
    (...)" where its ``[calibration]`` says so), the base file's origin where it was inherited."""
    out = {}
    for name, fields in raw.items():
        if name in SECTIONS and isinstance(fields, dict):
            for key in fields:
                out[f"{name}.{key}"] = "spec"
    out.update(fitted_origins(raw))
    for path in defaults:
        out[path] = base.get(path, "choice (the printed prototype's value)")
    return _model_defaults(out)


def parse_toml(text: str, source: str) -> dict[str, Any]:
    """Parse TOML text; a syntax error becomes a SpecError with line and column."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        where = _syntax_error_key(text, str(exc))
        twice = (
            "; the key is given twice" if where and str(exc).startswith("Cannot overwrite a value") else ""
        )
        raise SpecError(
            f"{source}: TOML syntax error{where}: {exc}{twice}", field=where[4:] or None, source=source
        ) from None
    except RecursionError:  # tomllib parses nested arrays and inline tables recursively
        raise SpecError(
            f"{source}: TOML nested too deeply (arrays or inline tables inside each other beyond what "
            "the parser follows); a spec nests tables two levels deep at most",
            source=source,
        ) from None


def _syntax_error_key(text: str, message: str) -> str:
    """Where a TOML error points at a line that sets a key, that key as " at vehicle.mass" (tomllib
    names only the line and column, of a key given twice too); else ""."""
    at = re.search(r"\(at line (\d+), column \d+\)", message)
    lines = text.splitlines()
    if at is None or not 0 < int(at.group(1)) <= len(lines):
        return ""
    number = int(at.group(1))
    key = re.match(r"\s*([A-Za-z0-9_.-]+)\s*=", lines[number - 1])
    if key is None:
        return ""
    section = next(
        (
            m.group(1)
            for m in (re.match(r"\s*\[\[?([A-Za-z0-9_.-]+)\]", x) for x in reversed(lines[: number - 1]))
            if m
        ),
        None,
    )
    return f" at {section}.{key.group(1)}" if section else f" at {key.group(1)}"


def read_toml(path: Path) -> dict[str, Any]:
    """Read a TOML file; unreadable files and syntax errors become SpecErrors."""
    try:
        text = path.read_text(encoding="utf-8-sig")  # a byte-order mark (as Excel writes) is read
    except FileNotFoundError:
        raise SpecError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise SpecError(f"{path}: is a folder, expected a TOML spec file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SpecError(f"{path}: cannot be read: {exc}") from None
    return parse_toml(text, str(path))


def load_spec(path: Path | None = None) -> LoadedSpec:
    """Load and validate a spec file, or the built-in (calibrated) prototype when ``path`` is None.

    A spec file takes what it leaves out from the printed prototype (:func:`printed_text`): the
    paper's printed values and documented choices, never a value fitted to the prototype's data."""
    if path is None:
        text = prototype_text()
        prototype = parse_toml(text, BUILTIN)
        origins = commented_origins(text, prototype)
        return LoadedSpec(validate(prototype, BUILTIN), BUILTIN, (), (), origins)
    base_text = printed_text()
    base = parse_toml(base_text, PRINTED)
    raw = read_toml(path)
    merged, defaults = merge_with_defaults(raw, base)
    whole = tuple(
        name for name in SECTIONS if name not in raw and name not in REQUIRED_SECTIONS + STATED_ONLY
    )
    origins = provenance(raw, tuple(defaults), commented_origins(base_text, base))
    return LoadedSpec(validate(merged, str(path)), str(path), tuple(defaults), whole, origins)


def validate(raw: dict[str, Any], source: str) -> Spec:
    """Validate a raw spec dict; every problem becomes one line of a SpecError."""
    missing = [name for name in REQUIRED_SECTIONS if name not in raw]
    unknown = [name for name in raw if name not in SECTIONS and name not in ("design", "calibration")]
    other = _other_kind(raw)
    if other is not None:  # one line, not one a table
        raise SpecError(
            f"{source}: {other}, not a vehicle spec (start from {MINIMAL_EXAMPLE})", source=source
        )
    lines = []
    # a misspelt header of a required section ([vehicel]): one line, the misspelling's, that says so
    for name in unknown:
        close = difflib.get_close_matches(name, missing, n=1)
        if close:
            missing.remove(close[0])
            lines.append(
                f"[{name}]: unknown section (did you mean '{close[0]}'?); [{close[0]}] is required "
                f"(fields: {', '.join(_required_fields(close[0]))})"
            )
    if len(missing) == 1:
        name = missing[0]
        lines.append(f"[{name}]: required section missing (fields: {', '.join(_required_fields(name))})")
    elif missing:  # an empty spec, or a file that is not a spec: one line for all of them
        start = "the spec is empty" if not raw else "required sections missing"
        lines.append(
            f"{start}: give {_listing([f'[{name}]' for name in missing])} (start from {MINIMAL_EXAMPLE})"
        )
    if lines:  # report the other unknown sections too: a misspelt header is the usual cause
        lines += [_unknown((name,), name) for name in unknown if not any(f"[{name}]:" in x for x in lines)]
        raise SpecError("\n".join(f"{source}: {line}" for line in lines), source=source)
    try:
        return Spec.model_validate(raw)
    except ValidationError as exc:
        first = exc.errors(include_url=False)[0]["loc"]
        raise SpecError(
            "\n".join(f"{source}: {line}" for line in format_errors(exc, raw)),
            field=".".join(str(part) for part in first) or None,
            source=source,
        ) from None


def _other_kind(raw: dict[str, Any]) -> str | None:
    """What a TOML given as a vehicle spec is instead, by its tables: a train file of ``sehb
    train`` (a [train] table), an events file of ``sehb fit --data`` (its tables and none of a
    spec's required sections); None when neither."""
    if isinstance(raw.get("train"), dict):
        return "a train file ([train], [[vehicles]]) for sehb train"
    return events_file(raw)


def events_file(raw: dict[str, Any]) -> str | None:
    """What a TOML is when it is an events file of ``sehb fit --data`` (a [step], [events] or
    [limits] table and none of a spec's required sections), said as the refusal says it; None when
    it is not one. ``sehb check`` skips such a file in a folder or a glob by this test."""
    if {"events", "limits", "step"} & set(raw) and not set(REQUIRED_SECTIONS) & set(raw):
        tables = ", ".join(f"[{name}]" for name in raw if name in ("step", "events", "limits", "fit"))
        return f"an events file ({tables}) for sehb fit --data"
    return None


MINIMAL_EXAMPLE = "examples/metro-car-minimal.toml"
"""The spec a newcomer starts from (the four required sections and a tuned controller)."""


def _listing(items: list[str]) -> str:
    """``a, b and c``."""
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def _required_fields(section: str) -> list[str]:
    """Fields a user must give in a required section (the rest come from the prototype)."""
    return [
        name
        for name, info in SECTIONS[section].model_fields.items()
        if info.is_required() and name in NOT_INHERITED.get(section, ())
    ]


def format_errors(exc: ValidationError, raw: dict[str, Any] | None = None) -> list[str]:
    """One line per validation error: ``section.field: value: what is wrong and expected``;
    ``raw`` (the spec as read) gives a value out of range as the user wrote it."""
    lines = []
    errors = exc.errors(include_url=False)
    # a misspelt key shows as an unknown field and a missing one: say it once, at the misspelling
    suggested = {
        (*err["loc"][:-1], hint)
        for err in errors
        if err["type"] == "extra_forbidden" and len(err["loc"]) == 2
        for hint in difflib.get_close_matches(
            str(err["loc"][-1]), list(section_fields(str(err["loc"][0]))), n=1
        )
    }
    for err in errors:
        loc = tuple(err["loc"])
        if err["type"] == "missing" and loc in suggested:
            continue
        path = ".".join(str(part) for part in loc) or "spec"
        kind = err["type"]
        message = err["msg"].removeprefix("Value error, ")
        description = field_description(loc)
        if kind == "extra_forbidden":
            lines.append(_unknown(loc, path))
        elif kind == "missing":
            lines.append(f"{path}: missing ({description or 'a value is required'})")
        elif kind == "value_error":  # our own messages already quote the value
            lines.append(f"{path}: {message}")
        elif kind in BOUND_ERRORS and (bounds := field_bounds(loc)) is not None:
            unit = field_unit(".".join(str(part) for part in loc[:2]))
            shown, allowed = _out_of_range(_given(raw, loc, err.get("input")), unit, bounds)
            expected = f" ({description})" if description else ""
            lines.append(f"{path}: {shown} is outside the plausible range {allowed}{expected}")
        else:
            expected = f" ({description})" if description and kind != "value_error" else ""
            lines.append(f"{path}: {_show(err.get('input'))}: {message[0].lower()}{message[1:]}{expected}")
    return lines


def _unknown(loc: tuple[Any, ...], path: str) -> str:
    if len(loc) == 1:
        options = [name for name in SECTIONS] + ["design", "calibration"]
        hint = _did_you_mean(str(loc[0]), options)
        return f"[{loc[0]}]: unknown section{hint}; sections are {', '.join(options)}"
    options = list(section_fields(str(loc[0])))
    hint = _did_you_mean(str(loc[-1]), options)
    return f"{path}: unknown field{hint}; [{loc[0]}] takes {', '.join(options)}"


def _did_you_mean(word: str, options: list[str]) -> str:
    close = difflib.get_close_matches(word, options, n=1)
    return f" (did you mean '{close[0]}'?)" if close else ""


def _given(raw: dict[str, Any] | None, loc: tuple[Any, ...], validated: Any) -> Any:
    """The value at ``loc`` as the spec wrote it ("-35 t"), else the validated one (SI)."""
    value: Any = raw
    for part in loc:
        if not isinstance(value, dict) or part not in value:
            return validated
        value = value[part]
    return value


def _out_of_range(given: Any, unit: str, bounds: Any) -> tuple[str, str]:
    """A value out of range and the range: in SI ("-3.5e+04 kg", "1000 to 1e+06 kg"), and where the
    spec wrote the value in another unit, in that unit first ("'-35 t' (-3.5e+04 kg)", "1 to 1000
    t (1000 to 1e+06 kg)")."""
    shown, allowed = _show_quantity(given, unit), range_text(bounds, unit)
    written = written_unit(given, unit)
    if written is None or written[1] == 1.0:
        return shown, allowed
    text, factor = written
    low, low_in, high, high_in = bounds
    theirs = range_text(
        (None if low is None else low / factor, low_in, None if high is None else high / factor, high_in),
        "1",
    ).removesuffix(" [-]")
    return f"{_show(given)} ({parse_quantity(given, unit):.4g} {unit.replace('**', '^')})", (
        f"{theirs} {text} ({allowed})"
    )


def _show_quantity(value: Any, unit: str) -> str:
    """A value with few digits in SI ("0.001 kg"), after the text given when it was a string
    ("'1000 g' (1 kg)")."""
    try:
        number = parse_quantity(value, unit)
    except Exception:  # noqa: BLE001 - shown as given
        return _show(value)
    label = "" if unit == "1" else " " + unit.replace("**", "^")
    si = f"{number:.4g}{label}"
    return f"{_show(value)} ({si})" if isinstance(value, str) and value.strip() != f"{number:g}" else si


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def refuse_overwrite(path: Path, force: bool) -> None:
    """Raise a SpecError when ``path`` exists and ``force`` is not given (nothing is overwritten unasked)."""
    if path.exists() and not force:
        raise SpecError(f"{path}: exists; not overwritten (use --force to replace it)")


def claim_output(path: Path, force: bool) -> None:
    """Make ``path`` this run's before it is written: without ``force`` the file is created
    exclusively (O_EXCL), so that of two runs started together with the same output only one
    writes and the other is refused (both wrote: the check before the work cannot see a file
    another run makes meanwhile)."""
    import os

    if force:
        return
    try:
        os.close(os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
    except FileExistsError:
        raise SpecError(
            f"{path}: exists (made since this run started, by another run?); not overwritten (use --force "
            "to replace it)"
        ) from None
    except OSError as exc:
        raise SpecError(f"{path}: cannot be written: {exc}") from None


def writable_folder(folder: Path) -> str | None:
    """None when a new file can be made in ``folder``; else the reason it cannot. Tried by making
    and removing a probe file, not by ``os.access``: the permission bits say nothing of a
    read-only file system, and nothing at all for root."""
    import tempfile

    try:
        with tempfile.TemporaryFile(dir=folder, prefix=".sehb-probe-"):
            pass
    except OSError as exc:
        return exc.strerror or type(exc).__name__
    return None


def _writable_file(path: Path) -> str | None:
    """None when the existing file ``path`` can be opened for writing (without changing it)."""
    try:
        with open(path, "ab"):
            pass
    except OSError as exc:
        return exc.strerror or type(exc).__name__
    return None


def check_outputs(outputs: dict[str, Path | None], force: bool) -> None:
    """Refuse the output files of a command before it computes anything: a folder that does not
    exist or cannot be written, a folder given as the file, a file that exists without ``force``,
    and one file named for two outputs. ``outputs`` maps each option ("--csv") to its path or
    None."""
    seen: dict[Path, str] = {}
    for option, path in outputs.items():
        if path is None:
            continue
        folder = path.parent
        if not folder.is_dir():
            raise SpecError(
                f"{option} {path}: the folder {folder} does not exist; create it or give another path",
                field=option,
            )
        if path.is_dir():
            raise SpecError(f"{option} {path}: is a folder; expected a file name", field=option)
        key = path.resolve()
        if key in seen:
            raise SpecError(
                f"{option} {path}: the same file as {seen[key]}; give each output its own file",
                field=option,
            )
        seen[key] = option
        refuse_overwrite(path, force)
        if path.exists():  # replaced with --force: the file itself must take the new text
            reason = _writable_file(path)
            where = f"the file cannot be written ({reason})"
        else:
            reason = writable_folder(folder)
            where = f"the folder {folder} cannot be written (a new file there: {reason})"
        if reason is not None:
            raise SpecError(f"{option} {path}: {where}; give a path you can write", field=option)


def write_toml(path: Path, data: dict[str, Any], *, force: bool = False, header: str = "") -> None:
    """Write ``data`` as TOML; refuses to overwrite an existing file unless ``force``."""
    import tomli_w  # only here: no reading command needs it at start-up

    refuse_overwrite(path, force)
    text = tomli_w.dumps(_drop_none(data))
    claim_output(path, force)
    try:
        path.write_text(header + text, encoding="utf-8")
    except OSError as exc:
        raise SpecError(f"{path}: cannot be written: {exc}") from None


def _drop_none(value: Any) -> Any:
    """TOML has no null: omitted keys mean "not given" in a spec."""
    if isinstance(value, dict):
        return {k: _drop_none(v) for k, v in value.items() if v is not None}
    if isinstance(value, list):
        return [_drop_none(v) for v in value]
    return value


def write_csv(path: Path, columns: dict[str, Any], units: dict[str, str], *, force: bool = False) -> None:
    """Write equal-length columns as CSV with a header ``name [unit]``; refuses to overwrite."""
    import numpy as np

    refuse_overwrite(path, force)
    names = list(columns)
    data = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
    header = ",".join(f"{n} [{units.get(n, '1')}]" for n in names)
    claim_output(path, force)
    try:
        np.savetxt(path, data, delimiter=",", header=header, comments="", fmt="%.9g")
    except OSError as exc:
        raise SpecError(f"{path}: cannot be written: {exc}") from None


def expand_paths(paths: list[str]) -> list[tuple[str, bool]]:
    """The files of ``sehb check``: each as (path, named), ``named`` when the user named the file
    itself; a folder gives its ``*.toml`` (sorted), a glob its matches (sorted), neither named. A
    path that does not exist, a glob that matches nothing and a folder without a ``*.toml`` are
    refused (SpecError, one line naming them all) before any design is checked."""
    import glob

    out: list[tuple[str, bool]] = []
    missing: list[tuple[str, str]] = []
    for text in paths:
        path = Path(text)
        if path.is_dir():
            found = sorted(path.glob("*.toml"))
            if not found:
                missing.append((text, "a folder without a *.toml file"))
            out.extend((str(p), False) for p in found)
        elif any(ch in text for ch in "*?["):
            matches = sorted(glob.glob(text))
            if not matches:
                missing.append((text, "a glob that matches no file"))
            out.extend((match, False) for match in matches)
        elif not path.exists():
            missing.append((text, "no such file or folder"))
        else:
            out.append((text, True))
    if missing:
        said = "; ".join(f"{text}: {reason}" for text, reason in missing)
        raise SpecError(
            f"{said}; expected a spec file, a folder of *.toml specs or a glob such as 'configs/*.toml'",
            source=missing[0][0] if len(missing) == 1 else None,
        )
    return out


def junit_xml(results: list[Any]) -> str:
    """A JUnit XML report: one test suite, one test case per design and requirement; a spec that
    could not be checked is one test case with an error, a known failure is a skipped test case
    (with the spec's reason) and a known failure that passes is a failure."""
    import xml.etree.ElementTree as ET

    cases = []
    failures = errors = skipped = 0
    for design in results:
        if design.invalid:
            errors += 1
            case = ET.Element(
                "testcase", classname=design.source, name="spec", time=f"{design.wall_time:.3f}"
            )
            ET.SubElement(case, "error", message=design.error or "").text = design.error
            cases.append(case)
            continue
        for r in design.requirements:
            case = ET.Element("testcase", classname=design.source, name=f"{r.group}: {r.name}", time="0")
            unit = f" {r.unit}" if r.unit != "1" else ""
            comparison = (
                f"{r.description}: {r.value:.6g} {r.relation} {r.limit:.6g}{unit} (margin {r.margin:.3f})"
            )
            if r.stale:
                failures += 1
                message = f"{comparison} passes, but is listed in requirements.known_failures"
                ET.SubElement(case, "failure", message=message).text = message
            elif r.known_failure:
                skipped += 1
                message = f"known failure: {comparison}; reason: {r.known_failure}"
                ET.SubElement(case, "skipped", message=message)
            elif not r.passed:
                failures += 1
                ET.SubElement(case, "failure", message=comparison).text = comparison
            cases.append(case)
    suite = ET.Element(
        "testsuite",
        name="sehb check",
        tests=str(len(cases)),
        failures=str(failures),
        errors=str(errors),
        skipped=str(skipped),
        time=f"{sum(d.wall_time for d in results):.3f}",
    )
    suite.extend(cases)
    root = ET.Element("testsuites")
    root.append(suite)
    ET.indent(root)
    return '<?xml version="1.0" encoding="utf-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"
