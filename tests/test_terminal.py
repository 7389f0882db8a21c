"""Reports in an ordinary 80-column terminal: plots that do not wrap, numbers never cut short."""

from __future__ import annotations

import re
import sys

import pytest
from conftest import PROTOTYPE
from rich.console import Console
from typer.testing import CliRunner

from sehb_cli import cli
from sehb_cli.commands import frame

METRO = PROTOTYPE.parent / "metro-car.toml"
PLOT_ROW = re.compile(r"^ *(-?[\d.]+)? \|.*\|( [-+\d.]+)?$")


@pytest.fixture
def narrow(monkeypatch):
    """The CLI with its report console at ``width`` columns, as in a terminal of that width."""

    def run(width: int, *args: str):
        monkeypatch.setattr(frame, "stdout", lambda: Console(highlight=False, width=width, file=sys.stdout))
        result = CliRunner().invoke(cli.app, list(args))
        assert result.exit_code in (0, 1), result.stderr
        lines = result.stdout.splitlines()
        assert max(len(line) for line in lines) <= width
        assert "…" not in result.stdout  # nothing cut short
        return lines

    return run


@pytest.mark.parametrize(
    ("args", "height"),
    [(("simulate", "--t-end", "0.3 s"), 14), (("stop", str(METRO), "--no-compare", "--rtol", "3e-4"), 12)],
)
def test_terminal_plots_fit_80_columns(narrow, args, height):
    lines = narrow(80, *args)
    rows = [line for line in lines if PLOT_ROW.match(line)]
    assert len(rows) == height, "\n".join(lines)  # a wrapped row would break into two unmatched lines
    assert len({len(row.split("|")[1]) for row in rows}) == 1


def test_plot_takes_the_width_there_is():
    from sehb_cli.views.common import plot_width

    assert plot_width(Console(width=80)) + 14 <= 80
    assert plot_width(Console(width=200)) == 64
    assert plot_width(Console(width=30)) == 24


def test_tables_fit_without_cutting_numbers(narrow):
    lines = narrow(80, "sweep", "--vary", "mu=values(0.3, 0.45)", "--t-end", "0.3 s", "--jobs", "1")
    header = next(i for i, line in enumerate(lines) if line.startswith("Metrics over the samples"))
    rows = [line for line in lines[header:] if line.startswith("settling_time")]
    assert rows and re.search(r"\d+(\.\d+)?\s+\d+(\.\d+)?", rows[0])


@pytest.mark.xdist_group("metro-stability")  # one worker checks the metro car once (conftest)
def test_gate_fits_80_columns(narrow):
    lines = narrow(80, "check", str(METRO))
    assert any("pass" in line for line in lines)


def test_the_stop_s_comparison_fits_80_columns(narrow):
    """The table of the SEHB against the conventional calliper: every header and cell in full at 80
    columns (its headers and the units in its cells were cut to "SEHB dista…", "0.910 m…")."""
    lines = narrow(80, "stop", str(METRO), "--speed", "40 km/h", "--rtol", "3e-4")
    header = next(i for i, line in enumerate(lines) if line.startswith("SEHB against a conventional"))
    assert lines[header + 1].split() == "friction ┃ SEHB stop ┃ decel. ┃ conv. stop ┃ decel.".split()
    assert any(line.startswith("stop: stopping distance [m]") for line in lines[header:])


@pytest.mark.parametrize("spec", [None, str(PROTOTYPE.parent.parent / "examples" / "metro-car-minimal.toml")])
def test_the_sizing_report_cites_every_origin_in_full(narrow, spec):
    """`sehb size` at 80 columns: no value, unit or origin cut short. A long origin (a fitted
    value's interval, a choice's reason) is a numbered note under its table, given whole."""
    lines = narrow(80, "size", *([spec] if spec else []))
    text = " ".join(" ".join(lines).split())
    if spec is None:
        stiffness = next(line for line in lines if line.startswith("Calliper and disc stiffness"))
        note = re.search(r"fitted \[(\d)\]", stiffness)
        assert note, stiffness
        assert (
            f"[{note[1]}] fitted (sensitivity to the events' tolerances 2.77 kN/mm to 7.83 kN/mm; "
            "fig10-events.toml)" in text
        )
    else:
        assert "so that the cooled accumulator gives all it holds)" in text
