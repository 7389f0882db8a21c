"""The unit parser: good strings become SI floats, bad ones a UnitError that says what is expected."""

from __future__ import annotations

import pytest

from sehb_cli.errors import UnitError
from sehb_cli.units import parse_quantity

GOOD = [
    ("13.6 t", "kg", 13600.0),
    ("120 km/h", "m/s", 120 / 3.6),
    ("920 mm", "m", 0.92),
    ("4 %", "1", 0.04),
    ("4%", "1", 0.04),
    ("2 l/min", "m**3/s", 2e-3 / 60),
    ("16 N/mm", "N/m", 16e3),
    ("79.3 bar", "Pa", 79.3e5),
    ("5000N", "N", 5000.0),
    ("350 cm^2", "m**2", 0.035),
    ("350 cm²", "m**2", 0.035),
    ("300 N/mm^2", "Pa", 300e6),
    ("38 ml", "m**3", 38e-6),
    ("30 Hz", "Hz", 30.0),
    ("0.9e-3 1/N", "1/N", 0.9e-3),
    ("46 cSt", "m**2/s", 46e-6),
    ("1.6 GPa", "Pa", 1.6e9),
    ("-2.5 mm", "m", -2.5e-3),
    ("1e5", "Pa", 1e5),
    (0.8, "s", 0.8),
    (4, "kg", 4.0),
]


@pytest.mark.parametrize(("text", "si", "expected"), GOOD)
def test_good(text, si, expected):
    assert parse_quantity(text, si) == pytest.approx(expected, rel=1e-12)


BAD = [
    ("120 kg", "m/s", "is a mass; expected a speed"),
    ("1,2 m", "m", "unknown unit"),  # never read as 12 m
    ("abc", "m", "not a number followed by a unit"),
    ("", "m", "not a number followed by a unit"),
    ("3 furlongs of mud", "m", "unknown unit"),
    ("2 bar", "1", "is a pressure; expected a dimensionless number"),
    ("3 m/s/", "m/s", "unknown unit"),
    (True, "m", "not a quantity"),
    ([1, 2], "m", "not a quantity"),
    (float("inf"), "m", "not finite"),
    ("1e400 m", "m", "not finite"),
]


@pytest.mark.parametrize(("value", "si", "fragment"), BAD)
def test_bad(value, si, fragment):
    with pytest.raises(UnitError, match=fragment):
        parse_quantity(value, si)


def test_message_names_an_example():
    with pytest.raises(UnitError, match=r"'120 km/h'"):
        parse_quantity("120 kg", "m/s")
