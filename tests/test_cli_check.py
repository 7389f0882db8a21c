"""`sehb check`: the design gate over files and folders, its reports and exit codes."""

from __future__ import annotations

import json
import shutil
import xml.etree.ElementTree as ET

import pytest
from conftest import ROOT

from sehb_cli.errors import ExitCode

METRO = ROOT / "configs" / "metro-car.toml"
FAILING = ROOT / "examples" / "light-rail-chosen-cylinders.toml"


@pytest.mark.xdist_group("metro-stability")  # one worker checks the metro car once (conftest)
def test_invalid_spec_among_valid_ones(sehb, tmp_path):
    """Exit 2 for the invalid spec; the valid designs are still checked and reported."""
    folder = tmp_path / "designs"
    folder.mkdir()
    shutil.copy(METRO, folder / "a-metro.toml")
    (folder / "b-broken.toml").write_text(METRO.read_text().replace('mass = "40 t"', 'mass = "40 kg/s"'))
    junit = tmp_path / "report.xml"
    run = sehb("check", folder, "--junit", junit, "--json")
    assert run.code == ExitCode.BAD_INPUT, run.err
    doc = json.loads(run.out)
    by_name = {d["source"].rsplit("/", 1)[-1]: d for d in doc["designs"]}
    assert by_name["a-metro.toml"]["passed"] and not by_name["a-metro.toml"]["invalid"]
    assert by_name["b-broken.toml"]["invalid"] and "vehicle.mass" in by_name["b-broken.toml"]["error"]
    names = {r["name"] for r in by_name["a-metro.toml"]["requirements"]}
    assert {"gain_margin", "self_energisation_margin", "stopping_distance"} <= names
    assert any(n.startswith("step_") and n.endswith(".settles") for n in names)
    # JUnit: valid XML, one test case per design and requirement, the broken spec as an error
    suite = ET.parse(junit).getroot().find("testsuite")
    cases = suite.findall("testcase")
    assert int(suite.get("tests")) == len(cases) == len(by_name["a-metro.toml"]["requirements"]) + 1
    assert int(suite.get("errors")) == 1 and int(suite.get("failures")) == 0
    assert any(c.find("error") is not None for c in cases)
    assert "[1/2]" in run.err and "[2/2]" in run.err  # plain progress lines when not a terminal


@pytest.mark.heavy(6)
def test_failing_design_names_the_requirement(sehb, tmp_path):
    run = sehb("check", FAILING)
    assert run.code == ExitCode.CHECK_FAILED, run.err
    assert "light-rail-chosen-cylinders.toml: stability: gain_margin" in " ".join(run.out.split())
    assert "fails (margin" in run.out and "0 of 1 designs pass, 1 fail" in run.out
    assert sehb("check", tmp_path / "nothing-here").code == ExitCode.BAD_INPUT


PROTOTYPE = ROOT / "configs" / "ifas-prototype.toml"


@pytest.mark.xdist_group("prototype-stability")  # one worker checks the prototype once (conftest)
def test_prototype_known_failure_is_reported_not_failing(sehb, tmp_path):
    """The calibrated prototype fails accumulator_retraction (a finding of its fitted stiffness
    chain) and the hold over its stop (its spool valve's leakage drains the supporting chamber);
    its spec says so, and the gate accepts it."""
    junit = tmp_path / "report.xml"
    run = sehb("check", PROTOTYPE, "--junit", junit, "--json")
    assert run.code == ExitCode.OK, run.err
    (design,) = json.loads(run.out)["designs"]
    hold = ["stop.hold_end_stop", "stop.hold_force", "stop.hold_hunting", "stop.stopping_distance"]
    hold += ["stop.stroke_reserve", "gain_margin_hold"]
    sizing = ["accumulator_retraction", "accumulator_retraction_pressure", "support_chamber_volume"]
    assert design["passed"] and sorted(design["known_failures"]) == sorted([*sizing, *hold])
    # the stability group judges the bound over the stop as check-stability does (no gain holds)
    (margin_hold,) = [r for r in design["requirements"] if r["name"] == "gain_margin_hold"]
    assert margin_hold["group"] == "stability" and margin_hold["value"] == 0.0 and not margin_hold["passed"]
    (retraction,) = [r for r in design["requirements"] if r["name"] == "accumulator_retraction"]
    assert not retraction["passed"] and retraction["value"] < retraction["limit"]
    assert "fitted to Fig. 10" in retraction["known_failure"]
    (margin,) = [r for r in design["requirements"] if r["name"] == "gain_margin"]
    assert margin["passed"] and margin["value"] > 2.5  # the paper's gain, stable once calibrated
    suite = ET.parse(junit).getroot().find("testsuite")
    assert int(suite.get("skipped")) == 9 and int(suite.get("failures")) == 0
    skipped = {c.get("name") for c in suite.findall("testcase") if c.find("skipped") is not None}
    stops = (f"stop: {name}" for name in hold if name != "gain_margin_hold")
    assert skipped == {*(f"sizing: {name}" for name in sizing), *stops, "stability: gain_margin_hold"}
    # the report of the same result, rendered as the command renders it
    from rich.console import Console

    from sehb_cli.gate import DesignResult, Requirement
    from sehb_cli.views.check import render_gate

    result = DesignResult(design["source"], [Requirement(**r) for r in design["requirements"]])
    console = Console(record=True, width=110)
    render_gate(console, [result])
    text = " ".join(console.export_text().split())
    assert "accumulator_retraction: known failure:" in text and "reason given: finding:" in text
    assert "1 of 1 designs pass (1 with known failures), 0 fail" in text


@pytest.mark.xdist_group("metro-stability")  # one worker checks the metro car once (conftest)
def test_known_failures_stay_true(sehb, tmp_path):
    """A known failure that passes fails the gate; a name that is not a requirement is a spec error."""
    import re

    base = re.sub(r"\[requirements\.known_failures\]\n(#.*\n)?(\".*\n)+", "", METRO.read_text())
    assert "[requirements.known_failures]" not in base
    stale = tmp_path / "stale.toml"
    stale.write_text(base + '\n[requirements.known_failures]\ngain_margin = "was unstable"\n')
    typo = tmp_path / "typo.toml"
    typo.write_text(base + '\n[requirements.known_failures]\ngain_margn = "was unstable"\n')
    empty = tmp_path / "empty.toml"
    empty.write_text(base + '\n[requirements.known_failures]\ngain_margin = " "\n')
    junit = tmp_path / "stale.xml"
    run = sehb("check", stale, typo, empty, "--jobs", "2", "--junit", junit)
    out = " ".join(run.out.split())
    assert run.code == ExitCode.BAD_INPUT, run.err
    assert "stale.toml: stability: gain_margin:" in out and "remove it from there" in out
    assert "known_failures: gain_margn is not a requirement of this design" in out
    assert "give the reason" in out
    assert "0 of 3 designs pass, 1 fail, 2 invalid" in out
    suite = ET.parse(junit).getroot().find("testsuite")
    # the stale known failure, and the metro car's pressure peak at mu_max in the step and in the
    # stop (the stop's verdict over the friction range: its case mu 0.45), which this copy no
    # longer declares
    assert int(suite.get("failures")) == 3 and int(suite.get("errors")) == 2
    assert "stale.toml: step response: step_6872N_mu_max.peak_pressure" in out
    assert "stale.toml: stop: stop.peak_pressure" in out and "at mu 0.45" in out


EVENTS = ROOT / "examples" / "fig10-events.toml"


@pytest.mark.parametrize(
    ("given", "said"),
    [
        ("nothing.toml", "nothing.toml: no such file or folder"),
        ("nowhere/", "nowhere/: no such file or folder"),
        ("empty", "empty: a folder without a *.toml file"),
        ("empty/*.toml", "empty/*.toml: a glob that matches no file"),
    ],
)
def test_a_path_that_gives_no_spec_is_one_error_line(sehb, tmp_path, given, said):
    """A missing file or folder printed the gate's table with an INVALID row and then the error;
    it is refused before any design is checked: one line naming the path and what is expected,
    exit 2, no report (an empty folder and a glob that matches nothing likewise)."""
    (tmp_path / "empty").mkdir()
    for args in ([given], [given, str(METRO)]):  # also beside a spec that exists: nothing is checked
        run = sehb("check", *args, cwd=tmp_path)
        assert run.code == ExitCode.BAD_INPUT
        expected = "expected a spec file, a folder of *.toml specs or a glob such as 'configs/*.toml'"
        assert run.out == "" and run.err.strip().splitlines() == [f"error: {said}; {expected}"]


def test_a_folder_skips_an_events_file_and_gates_the_rest(sehb, tmp_path):
    """examples/ exited 2 on examples/fig10-events.toml, an events file of sehb fit: a folder (or a
    glob) skips such a file with one note and gates the rest (here a train file: 0.6 s); named
    itself, it is still invalid (exit 2)."""
    folder = tmp_path / "designs"
    folder.mkdir()
    shutil.copy(EVENTS, folder / "fig10-events.toml")
    car = ROOT / "examples" / "metro-car-minimal.toml"
    train = (ROOT / "examples" / "metro-train.toml").read_text()
    assert 'sehb = "metro-car-minimal.toml"' in train
    (folder / "train.toml").write_text(
        train.replace('sehb = "metro-car-minimal.toml"', f"sehb = {str(car)!r}")
    )
    for given in (folder, folder / "*.toml"):
        run = sehb("check", given, "--json")
        assert run.code == ExitCode.OK, run.err
        notes = [line for line in run.err.splitlines() if line.startswith("note:")]
        kind = "an events file ([step], [events], [limits], [fit]) for sehb fit --data"
        assert notes == [f"note: {folder / 'fig10-events.toml'}: skipped, {kind}, not a vehicle spec"]
        assert "error" not in run.err
        doc = json.loads(run.out)
        assert [d["source"] for d in doc["designs"]] == [str(folder / "train.toml")]
        assert doc["skipped"] == [{"source": str(folder / "fig10-events.toml"), "reason": kind}]
    named = sehb("check", folder / "fig10-events.toml")
    assert named.code == ExitCode.BAD_INPUT and "skipped" not in named.err
    assert kind in named.err
    (folder / "train.toml").unlink()  # nothing left to gate but the events file
    alone = sehb("check", folder)
    assert alone.code == ExitCode.BAD_INPUT
    assert alone.err.strip().splitlines()[-1] == (
        f"error: {folder}: no spec file to check, only events files of sehb fit (skipped); expected a "
        "vehicle spec or a train file"
    )
