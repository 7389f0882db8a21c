"""The unit parser: good strings become SI floats, bad ones a UnitError that says what is expected."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest
from conftest import ROOT

from sehb_cli.errors import UnitError
from sehb_cli.units import _NUMBER, KINDS, _parse_small, parse_quantity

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
    # a unit in the wrong letter case: what it reads as, and the unit meant
    ("35 T", "kg", "('T' is tesla) (did you mean 't'?); expected a mass"),
    ("80 KM/H", "m/s", "unknown unit 'KM/H' (did you mean 'km/h'?)"),
    ("3 L/MIN", "m**3/s", "(did you mean 'l/min'?)"),
]


@pytest.mark.parametrize(("value", "si", "fragment"), BAD)
def test_bad(value, si, fragment):
    with pytest.raises(UnitError, match=re.escape(fragment)):
        parse_quantity(value, si)


def test_message_names_an_example():
    with pytest.raises(UnitError, match=r"'120 km/h'"):
        parse_quantity("120 kg", "m/s")


# --- the small parser against pint ---------------------------------------------------------------

QUANTITY = re.compile(r"""["'`]([+-]?\.?\d[^"'`]*)["'`]""")


def _shipped_units() -> set[str]:
    """The unit of every quantity string in the shipped specs, the examples, the packaged
    prototype, the spec reference and the kinds' own examples."""
    files = [
        *(ROOT / "configs").glob("*.toml"),
        *(ROOT / "examples").glob("*.toml"),
        *(ROOT / "sehb_cli" / "data").glob("*.toml"),
        ROOT / "docs" / "spec-reference.md",
    ]
    found = set()
    for path in files:
        for text in QUANTITY.findall(path.read_text(encoding="utf-8")):
            match = _NUMBER.match(text)
            if match is not None:
                found.add(match.group(2))
    found |= {_NUMBER.match(kind.example).group(2) for kind in KINDS.values()}
    # not units: a fit's "60 ms +- 10 ms" (read by sehb fit, which splits the tolerance off) and
    # the date of a [calibration] table
    return {u for u in found if u and "+-" not in u and not re.match(r"^-\d", u)}


def test_the_shipped_units_are_many():
    """The collection below is not vacuous: it finds the units the specs are written in."""
    units = _shipped_units()
    assert {"mm", "bar", "km/h", "N/mm", "kg/m^3", "W/(m^2*K)", "J/(kg*K)", "degC", "%"} <= units


@pytest.fixture(scope="module")
def ureg():
    """One pint registry for the comparisons (building one takes about 0.2 s)."""
    import pint

    return pint.UnitRegistry()


@pytest.mark.parametrize("unit", sorted(_shipped_units()))
def test_the_small_parser_reads_every_shipped_unit_as_pint_does(unit, ureg):
    """Every unit the shipped files use is read without pint, to the same factor and dimension."""
    if unit in ("degC", "°C"):
        assert parse_quantity(f"20 {unit}", "K") == pytest.approx(ureg.Quantity(20, "degC").to("K").magnitude)
        return
    small = _parse_small(unit)
    assert small is not None, f"'{unit}' would need pint"
    text = unit.replace("²", "**2").replace("³", "**3").replace("^", "**")
    base = ureg.Quantity(1.0, ureg.parse_units(text)).to_base_units()
    exponents = dict(base.unit_items())
    dims = tuple(exponents.pop(name, 0) for name in ("kilogram", "meter", "second", "kelvin"))
    assert not exponents, exponents
    assert small[1] == dims
    assert small[0] == pytest.approx(base.magnitude, rel=1e-12)


@pytest.mark.parametrize("si", sorted(KINDS))
def test_the_small_parser_reads_every_si_unit(si):
    assert _parse_small(si) == (1.0, _parse_small(si)[1])


def test_units_outside_the_small_parser_still_go_to_pint():
    """What the small parser does not read, pint does (a foot, an inch per second, a space for a
    product), and an unknown unit is still pint's error."""
    assert parse_quantity("1 ft", "m") == pytest.approx(0.3048)
    assert parse_quantity("2 in/s", "m/s") == pytest.approx(0.0508)
    assert parse_quantity("500 N s/m", "N*s/m") == pytest.approx(500.0)
    assert parse_quantity("68 degF", "K") == pytest.approx(293.15)
    assert _parse_small("ft") is None and _parse_small("N s/m") is None


def test_pint_is_imported_without_dask():
    """pint imports dask when it is installed; ours does not (0.2 s of start-up, unused)."""
    code = (
        "import sys; from sehb_cli.units import parse_quantity; parse_quantity('1 ft', 'm'); "
        "print('pint' in sys.modules, 'dask' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["True", "False"], out.stderr


def test_size_and_help_import_neither_numba_nor_dask_nor_pint():
    """``sehb size`` on the prototype and ``sehb --help``, in a fresh interpreter: none of the heavy
    imports (numba for the compiled core, scipy, pint, dask, and numpy itself: the sizing is
    arithmetic on floats, and numpy's import is 0.1 s of a 0.33 s command) is loaded."""
    for argv in (["size", "--json"], ["--help"], ["size", "configs/metro-car.toml"]):
        code = (
            "import sys\n"
            f"sys.argv = ['sehb', *{argv!r}]\n"
            "from sehb_cli.cli import main\n"
            # 1: the calibrated prototype's sizing declares a failing check (a finding)
            "try:\n    main()\nexcept SystemExit as exc:\n    assert exc.code in (0, 1), exc.code\n"
            "heavy = {'numba', 'llvmlite', 'dask', 'pint', 'scipy', 'numpy'}\n"
            "print(sorted({m.split('.')[0] for m in sys.modules} & heavy), file=sys.stderr)\n"
        )
        run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
        assert run.returncode == 0, run.stderr
        assert run.stderr.strip().splitlines()[-1] == "[]", (argv, run.stderr)
