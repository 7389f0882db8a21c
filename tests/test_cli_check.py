"""`sehb check`: the design gate over files and folders, its reports and exit codes."""

from __future__ import annotations

import json
import shutil
import xml.etree.ElementTree as ET

from conftest import ROOT

from sehb_cli.errors import ExitCode

METRO = ROOT / "configs" / "metro-car.toml"
FAILING = ROOT / "examples" / "light-rail-chosen-cylinders.toml"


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


def test_failing_design_names_the_requirement(sehb, tmp_path):
    run = sehb("check", FAILING, METRO, "--jobs", "2")
    assert run.code == ExitCode.CHECK_FAILED, run.err
    assert "light-rail-chosen-cylinders.toml: stability: gain_margin" in " ".join(run.out.split())
    assert "fails (margin" in run.out and "1 of 2 designs pass" in run.out
    assert sehb("check", tmp_path / "nothing-here").code == ExitCode.BAD_INPUT
