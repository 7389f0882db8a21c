"""`sehb simulate` end to end: exit codes, JSON contract, CSV and PNG files, messages."""

from __future__ import annotations

import csv
import json
import re
import sys

import pytest
from typer.testing import CliRunner

from sehb_cli.cli import app
from sehb_cli.errors import ExitCode

SHORT = ("--t-end", "0.25 s")


def test_default_step_prints_metrics_and_plot(sehb):
    run = sehb("simulate", "--step", "5000N", "--friction", "constant")  # mu 0.3: the paper's gain settles
    assert run.code == ExitCode.OK, run.out + run.err
    for text in (
        "Pads touch the disc",
        "HP accumulator on block",
        "Settling time",
        "supporting force [kN]",
        "integrator rodas4",
    ):
        assert text in run.out
    assert re.search(r"all \d+ checks pass", run.out)


def test_json_contract(sehb):
    run = sehb("simulate", "--step", "5000N", "--json", *SHORT)
    doc = json.loads(run.out)
    assert set(doc) >= {"metrics", "events", "integrator"}
    assert set(doc["integrator"]) >= {"method", "steps", "rejected", "rhs_evaluations", "wall_time"}
    assert set(doc["events"]) == {"contact", "breakaway", "accumulator_on_block", "first_force"}
    m = doc["metrics"]
    for key in (
        "time_to_contact",
        "rise_time_10_90",
        "settling_time",
        "overshoot",
        "steady_state_error",
        "peak_support_pressure",
        "valve_saturated_time",
        "final_mu",
    ):
        assert key in m
    assert 1e6 < m["peak_support_pressure"] < 3e7  # Pa, not bar
    assert 0.01 < m["time_to_contact"] < 1.0  # s, not ms


def test_csv_has_every_state_and_signal(sehb, tmp_path):
    path = tmp_path / "run.csv"
    run = sehb("simulate", "--step", "4000 N", "--csv", path, *SHORT)
    assert run.code in (0, 1), run.err
    with path.open() as f:
        rows = list(csv.reader(f))
    header = rows[0]
    assert (
        header[0] == "t [s]" and "p_a [Pa]" in header and "support_force [N]" in header and "mu [1]" in header
    )
    assert len(rows) > 1000 and all(len(r) == len(header) for r in rows[1:])
    assert float(rows[-1][0]) == pytest.approx(0.25)
    assert sehb("simulate", "--step", "4000 N", "--csv", path, *SHORT).code == 2  # not overwritten


def test_png_plot(sehb, tmp_path):
    pytest.importorskip("matplotlib")
    path = tmp_path / "step.png"
    run = sehb("simulate", "--step", "5000N", "--plot", path, *SHORT)
    assert run.code in (0, 1), run.err
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_without_matplotlib_says_how_to_get_it(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import fails as if not installed
    result = CliRunner().invoke(
        app, ["simulate", "--step", "5000N", "--plot", str(tmp_path / "x.png"), *SHORT]
    )
    assert result.exit_code == 2
    assert "pip install 'sehb[plot]'" in result.output


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (("--step", "5000 kg"), "--step: '5000 kg' is a mass"),
        (("--step", "5000N", "--t-end", "-1 s"), "--t-end"),
        (("--step", "5000N", "--friction", "sticky"), "--friction"),
        (("--step", "5000N", "--mu-change", "0.4"), "--mu-change"),
        (("--step", "5000N", "--method", "euler"), "--method"),
    ],
)
def test_bad_options_exit_2(sehb, args, fragment):
    run = sehb("simulate", *args)
    assert run.code == ExitCode.BAD_INPUT
    assert fragment in run.err and "Traceback" not in run.err


def test_integration_failure_exits_3(sehb):
    run = sehb("simulate", "--step", "5000N", "--method", "rk4", "--max-step", "1 ms", "--t-end", "0.2 s")
    assert run.code == ExitCode.INTEGRATION_FAILED
    assert run.err.startswith("error: integration failed") and len(run.err.strip().splitlines()) == 1


def test_unmet_requirement_exits_1(sehb, write):
    from sehb_cli.io import prototype_text

    text = prototype_text().replace("# adhesion_limit and max_pressure", 'settling_time = "50 ms"\n#')
    run = sehb("simulate", write(text), "--step", "5000N", *SHORT)
    assert run.code == ExitCode.CHECK_FAILED and "FAIL" in run.out and "settling_time" in run.out


def test_open_loop_runaway_fails_its_pressure_and_end_stop_checks(sehb, write):
    """--valve-open 1: the self-energisation of the prototype as printed runs away to some
    1,700 bar; that is no exit 0."""
    from conftest import printed_text

    run = sehb("simulate", write(printed_text()), "--step", "5000N", "--valve-open", "1", "--json")
    assert run.code == ExitCode.CHECK_FAILED
    failed = {c["name"] for c in json.loads(run.out)["checks"] if not c["passed"]}
    assert {"peak_pressure", "end_stop"} <= failed


def test_supporting_piston_on_its_end_stop_is_named(sehb, write):
    """The paper's gain at mu 0.65 walks the supporting piston of the prototype as printed onto its
    end stop: the measured force reads little while the braking force is about twice the demand;
    the report names the stop."""
    from conftest import printed_text

    spec = write(printed_text())
    run = sehb(
        "simulate", spec, "--step", "5000N", "--gain", "0.9e-3 1/N", "--mu", "0.65", "--t-end", "4s", "--json"
    )
    assert run.code == ExitCode.CHECK_FAILED
    doc = json.loads(run.out)
    checks = {c["name"]: c for c in doc["checks"]}
    assert not checks["end_stop"]["passed"] and checks["end_stop"]["value"] > 1000.0
    assert "end stop" in checks["braking_force"]["description"]
    assert doc["metrics"]["final_braking_force"] > 1.5 * 5000.0
    assert "overshoot" in doc["metrics"] and "overshoot_braking" in doc["metrics"]


def test_an_explicit_method_says_it_takes_minutes(monkeypatch):
    """`--method dopri5` ran 3 minutes for 0.3 s without a word (the replay); now a line on stderr
    says so before the integration starts (the integration itself is stubbed here)."""
    from sehb_cli import simulate
    from sehb_cli.errors import IntegrationError

    def stub(*args, **kwargs):
        raise IntegrationError("stub: not integrated")

    monkeypatch.setattr(simulate, "step_response", stub)
    result = CliRunner().invoke(app, ["simulate", "--method", "dopri5"])
    assert result.exit_code == ExitCode.INTEGRATION_FAILED
    assert "simulate: dopri5 is explicit" in result.stderr and "takes minutes" in result.stderr
    rodas = CliRunner().invoke(app, ["simulate"])
    assert "explicit" not in rodas.stderr
