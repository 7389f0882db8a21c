"""Quantities at the edges: read "13.6 t", "120 km/h", "5000N" into SI floats.

Inside sehb every value is an SI float (gauge pressures in Pa). This module is the only place
where unit strings are parsed. The number is read by Python's ``float`` (so "1,2 m" is refused
rather than read as 12 m). The unit part is read by a small parser of products and quotients of
the units a brake spec is written in (:data:`SYMBOLS`, with SI prefixes on those that take them,
powers as ``^2``, ``**2`` or ``²``); anything else, and every error message, goes to pint, loaded
only then (its import costs about 0.25 s, more than a short command's work). A test holds the
small parser to pint on every unit in the shipped specs, the examples and the spec reference.
"""

from __future__ import annotations

import math
import re
import sys
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

from sehb_cli.errors import UnitError


@dataclass(frozen=True)
class Kind:
    """A physical kind of quantity: its SI unit (pint syntax), a name and an example."""

    si: str
    name: str
    example: str


KINDS: dict[str, Kind] = {
    k.si: k
    for k in (
        Kind("kg", "mass", "13.6 t"),
        Kind("m", "length", "920 mm"),
        Kind("s", "time", "0.8 s"),
        Kind("m/s", "speed", "120 km/h"),
        Kind("m/s**2", "acceleration", "1.2 m/s^2"),
        Kind("N", "force", "5000 N"),
        Kind("Pa", "pressure", "79.3 bar"),
        Kind("N/m", "stiffness", "16 N/mm"),
        Kind("m**2", "area", "350 cm^2"),
        Kind("m**3", "volume", "38 ml"),
        Kind("m**3/s", "flow rate", "2 l/min"),
        Kind("m**3/(s*Pa)", "leakage conductance", "0.0015 l/(min*bar)"),
        Kind("Hz", "frequency", "30 Hz"),
        Kind("kg/m**3", "density", "870 kg/m^3"),
        Kind("m**2/s", "kinematic viscosity", "46 cSt"),
        Kind("1/N", "gain per force", "0.9e-3 1/N"),
        Kind("1/s", "rate", "50 1/s"),
        Kind("N*s/m", "damping coefficient", "500 N*s/m"),
        Kind("N*s**2/m**2", "quadratic resistance coefficient", "7 N/(m/s)^2"),
        Kind("K", "temperature", "350 degC"),
        Kind("1/K", "rate per kelvin", "1.5e-3 1/K"),
        Kind("J/(kg*K)", "specific heat", "434 J/(kg*K)"),
        Kind("W/(m*K)", "thermal conductivity", "60.5 W/(m*K)"),
        Kind("W/(m**2*K)", "heat transfer coefficient", "50 W/(m^2*K)"),
        Kind("1", "dimensionless number", "4 %"),
    )
}

_NUMBER = re.compile(r"^\s*([+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?)\s*(.*?)\s*$")


# --- the small parser: (factor to SI, exponents of kg, m, s, K) ---------------------------------

_Dim = tuple[int, int, int, int]
SYMBOLS: dict[str, tuple[float, _Dim]] = {
    "1": (1.0, (0, 0, 0, 0)),
    "%": (0.01, (0, 0, 0, 0)),
    "g": (1e-3, (1, 0, 0, 0)),
    "t": (1e3, (1, 0, 0, 0)),
    "m": (1.0, (0, 1, 0, 0)),
    "s": (1.0, (0, 0, 1, 0)),
    "min": (60.0, (0, 0, 1, 0)),
    "h": (3600.0, (0, 0, 1, 0)),
    "K": (1.0, (0, 0, 0, 1)),
    "N": (1.0, (1, 1, -2, 0)),
    "Pa": (1.0, (1, -1, -2, 0)),
    "bar": (1e5, (1, -1, -2, 0)),
    "l": (1e-3, (0, 3, 0, 0)),
    "L": (1e-3, (0, 3, 0, 0)),
    "Hz": (1.0, (0, 0, -1, 0)),
    "J": (1.0, (1, 2, -2, 0)),
    "W": (1.0, (1, 2, -3, 0)),
    "St": (1e-4, (0, 2, -1, 0)),
}
"""The units the small parser reads (pint's names for them), as a factor to SI and the exponents
of kg, m, s and K. Anything not here (or written otherwise) is read by pint."""
_PREFIXED = ("g", "m", "s", "N", "Pa", "bar", "l", "L", "Hz", "J", "W", "St")
_PREFIXES = {"G": 1e9, "M": 1e6, "k": 1e3, "c": 1e-2, "m": 1e-3, "u": 1e-6, "µ": 1e-6, "n": 1e-9}
_TOKEN = re.compile(r"\s*(\*\*|\^|[*/()]|[-+]?\d+|[A-Za-z%µ]+|\S)")


def _symbol(name: str) -> tuple[float, _Dim] | None:
    if name in SYMBOLS:
        return SYMBOLS[name]
    prefix, base = name[:1], name[1:]
    if prefix in _PREFIXES and base in _PREFIXED:
        factor, dim = SYMBOLS[base]
        return _PREFIXES[prefix] * factor, dim
    return None


def _power(value: tuple[float, _Dim], n: int) -> tuple[float, _Dim]:
    return value[0] ** n, tuple(d * n for d in value[1])  # type: ignore[return-value]


def _product(a: tuple[float, _Dim], b: tuple[float, _Dim], sign: int) -> tuple[float, _Dim]:
    factor = a[0] * b[0] if sign > 0 else a[0] / b[0]
    return factor, tuple(x + sign * y for x, y in zip(a[1], b[1], strict=True))  # type: ignore[return-value]


def _parse_small(text: str) -> tuple[float, _Dim] | None:
    """Factor and dimension of a unit expression of :data:`SYMBOLS` (``*``, ``/``, parentheses,
    integer powers; ``/`` and ``*`` from left to right as in pint), or None where the text is
    anything else (pint then reads it)."""
    text = text.replace("²", "^2").replace("³", "^3")
    tokens = _TOKEN.findall(text)
    if "".join(tokens) != re.sub(r"\s+", "", text) or not tokens:
        return None
    pos = 0

    def peek() -> str | None:
        return tokens[pos] if pos < len(tokens) else None

    def factor() -> tuple[float, _Dim] | None:
        nonlocal pos
        token = peek()
        if token is None:
            return None
        pos += 1
        if token == "(":
            inner = expression()
            if inner is None or peek() != ")":
                return None
            pos += 1
            value: tuple[float, _Dim] | None = inner
        elif token == "1":
            value = SYMBOLS["1"]
        else:
            value = _symbol(token)
        if value is None:
            return None
        if peek() in ("^", "**"):
            pos += 1
            exponent = peek()
            if exponent is None or not re.fullmatch(r"[-+]?\d+", exponent):
                return None
            pos += 1
            value = _power(value, int(exponent))
        return value

    def expression() -> tuple[float, _Dim] | None:
        nonlocal pos
        value = factor()
        while value is not None and peek() in ("*", "/"):
            sign = 1 if tokens[pos] == "*" else -1
            pos += 1
            right = factor()
            if right is None:
                return None
            value = _product(value, right, sign)
        return value

    result = expression()
    return result if pos == len(tokens) else None


def _small_factor(unit_text: str, si: str) -> float | None:
    """The factor from ``unit_text`` to ``si`` by the small parser, or None (pint's turn)."""
    unit = _parse_small(unit_text)
    target = _parse_small(si)
    if unit is None or target is None or unit[1] != target[1]:
        return None
    return unit[0] / target[0]


# --- pint, for everything else -----------------------------------------------------------------


def _import_pint() -> Any:
    """Import pint without its optional dask support: pint imports dask when it is installed
    (0.2 s more), and nothing here hands pint a dask array."""
    blocked = "dask" not in sys.modules
    if blocked:
        sys.modules["dask"] = None  # type: ignore[assignment]  # import dask raises ImportError
    try:
        import pint
    finally:
        if blocked and sys.modules.get("dask", 0) is None:
            del sys.modules["dask"]
    return pint


@lru_cache(maxsize=1)
def _registry() -> Any:
    pint = _import_pint()

    try:
        return pint.UnitRegistry(cache_folder=":auto:")
    except Exception:  # an unwritable cache folder must not stop the tool
        return pint.UnitRegistry()


AMBIGUOUS = {
    "ton": "pint reads a US short ton, 907.2 kg; write 't' for a tonne, or 'short_ton' or 'long_ton'",
    "tons": "pint reads US short tons, 907.2 kg; write 't' for tonnes, or 'short_ton' or 'long_ton'",
}
"""Unit words refused with the reason: read as pint reads them, they would be a silently wrong
number to most users of a rail tool (a 40 ton car taken for 36.3 t)."""


@lru_cache(maxsize=256)
def _unit_factor(unit_text: str, si: str) -> float:
    """Factor that converts one ``unit_text`` into the SI unit ``si``; raises UnitError."""
    small = _small_factor(unit_text, si)
    if small is not None:
        return small
    if unit_text.strip() in AMBIGUOUS:
        raise UnitError(f"has the ambiguous unit '{unit_text.strip()}' ({AMBIGUOUS[unit_text.strip()]})")
    pint = _import_pint()
    ureg = _registry()
    try:
        unit = ureg.parse_units(unit_text.replace("²", "**2").replace("³", "**3").replace("^", "**"))
    except Exception as exc:  # pint raises many types for unreadable unit text
        raise UnitError(f"has an unknown unit '{unit_text}'{_case_hint(unit_text, si)}") from exc
    target = ureg.parse_units("dimensionless" if si == "1" else si)
    try:
        return float(ureg.Quantity(1.0, unit).to(target).magnitude)
    except pint.DimensionalityError as exc:
        got = _kind_name(ureg.Quantity(1.0, unit).dimensionality, ureg)
        named = str(unit)
        read = f" ('{unit_text}' is {named})" if named != unit_text.strip() and got.startswith("of ") else ""
        raise UnitError(f"is {got}{read}{_case_hint(unit_text, si)}") from exc


def _case_hint(unit_text: str, si: str) -> str:
    """ " (did you mean 't'?)" where the unit written in other letter case is one of the expected
    kind ('T' is tesla, 't' a tonne; 'KM/H'), else ""."""
    text = unit_text.strip()
    for variant in dict.fromkeys((text.lower(), text.upper(), text.swapcase(), text[:1].upper() + text[1:])):
        if variant != text and _small_factor(variant, si) is not None:
            return f" (did you mean '{variant}'?)"
    return ""


def _temperature(number: float, unit_text: str) -> float:
    """A temperature in kelvin from a number in ``unit_text`` (degC, degF and K: offset units,
    converted as a quantity, not by a factor); raises UnitError."""
    plain = unit_text.strip()
    if plain in ("degC", "°C"):
        return number + 273.15  # pint's degC: K - 273.15
    if plain == "K":
        return number
    pint = _import_pint()
    ureg = _registry()
    text = unit_text.replace("°C", "degC").replace("°F", "degF")
    try:
        unit = ureg.parse_units(text)
    except Exception as exc:  # pint raises many types for unreadable unit text
        raise UnitError(f"has an unknown unit '{unit_text}'") from exc
    try:
        return float(ureg.Quantity(number, unit).to("K").magnitude)
    except pint.DimensionalityError as exc:
        got = _kind_name(ureg.Quantity(1.0, unit).dimensionality, ureg)
        raise UnitError(f"is {got}") from exc


def _kind_name(dimensionality: Any, ureg: Any) -> str:
    for kind in KINDS.values():
        target = ureg.parse_units("dimensionless" if kind.si == "1" else kind.si)
        if ureg.Quantity(1.0, target).dimensionality == dimensionality:
            return _article(kind.name)
    return f"of dimension {dimensionality}"


def written_unit(value: Any, si: str) -> tuple[str, float] | None:
    """The unit a quantity string is written in and its factor to ``si`` (("t", 1000.0) for
    "35 t"), or None: a number, a bare number string, a temperature (an offset, not a factor) or
    text that does not read."""
    if not isinstance(value, str) or si == "K":
        return None
    match = _NUMBER.match(value)
    if match is None or not match.group(2):
        return None
    try:
        return match.group(2), _unit_factor(match.group(2), si)
    except UnitError:
        return None


def parse_quantity(value: Any, si: str) -> float:
    """Read ``value`` (a number in SI units, or a string such as "120 km/h") as a float in ``si``.

    Parameters
    ----------
    value : a number (taken as already in the SI unit ``si``) or a string "<number> <unit>";
        a bare number string ("1e5") is taken in SI as well.
    si : the SI unit expected, one of the keys of :data:`KINDS` (pint syntax, "1" for none).

    Raises
    ------
    UnitError : the value is not a number or quantity string, the unit is unknown, or its
        dimension is not that of ``si``. The message says what was expected.
    """
    kind = KINDS[si]
    expected = (
        f"expected {_article(kind.name)} as a number in {_si_label(si)} or a string like '{kind.example}'"
    )
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise UnitError(f"{_quoted(value)} is not a quantity; {expected}")
    if isinstance(value, (int, float)):
        number, factor = float(value), 1.0
    else:
        match = _NUMBER.match(value)
        if match is None:
            raise UnitError(f"'{value}' is not a number followed by a unit; {expected}")
        number_text, unit_text = match.groups()
        number = float(number_text)
        try:
            if si == "K" and unit_text:
                number, factor = _temperature(number, unit_text), 1.0
            else:
                factor = _unit_factor(unit_text, si) if unit_text else 1.0
        except UnitError as exc:
            raise UnitError(f"'{value}' {exc}; {expected}") from None
    result = number * factor
    if not math.isfinite(result):
        raise UnitError(f"{value!r} is not finite; {expected}")
    return result


def _quoted(value: Any) -> str:
    """``repr(value)`` in at most 60 characters (a table or an array nested deep is not shown whole)."""
    import reprlib

    short = reprlib.Repr()
    short.maxlevel, short.maxlist, short.maxdict, short.maxstring = 3, 4, 4, 50
    text = short.repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _article(name: str) -> str:
    return ("an " if name[0] in "aeiou" else "a ") + name


def _si_label(si: str) -> str:
    return {
        "1": "[-]",
        "m/s**2": "m/s^2",
        "m**2": "m^2",
        "m**3": "m^3",
        "m**3/s": "m^3/s",
        "m**3/(s*Pa)": "m^3/(s Pa)",
        "kg/m**3": "kg/m^3",
        "m**2/s": "m^2/s",
        "N*s**2/m**2": "N s^2/m^2",
        "J/(kg*K)": "J/(kg K)",
        "W/(m*K)": "W/(m K)",
        "W/(m**2*K)": "W/(m^2 K)",
    }.get(si, si)


def si_label(si: str) -> str:
    """The SI unit as written in reports and JSON ("m^2", "1" for dimensionless)."""
    return "1" if si == "1" else _si_label(si)


def signed(value: float, digits: int, sign: bool = True) -> str:
    """A number for a report with ``digits`` decimals, its sign shown (``sign``) unless it rounds to
    zero: "+2.86", "-0.40", "0.00", never "-0.00" or "+0.00"."""
    rounded = round(float(value), digits) + 0.0  # + 0.0: -0.0 becomes 0.0
    if rounded == 0.0:
        return f"{0.0:.{digits}f}"
    return f"{rounded:+.{digits}f}" if sign else f"{rounded:.{digits}f}"
