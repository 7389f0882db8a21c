"""`sehb size` end to end, as a user runs it: exit codes, messages, JSON, files written."""

from __future__ import annotations

import json
import re
import shutil
import sys
from pathlib import Path

import pytest
from conftest import PROTOTYPE, minimal_spec, printed_text

from sehb_cli.errors import ExitCode


def test_default_report_shows_the_paper_numbers(sehb, write):
    """As printed, the paper's numbers and every check passing; the built-in prototype, with its
    stiffness chain fitted to Fig. 10, fails the accumulator's retraction (a finding) and says so."""
    # the spool valve's data-sheet leakage over the longest stop needs more than the 38 ml chamber;
    # with a leak-free valve, as the paper sizes it, every check passes
    run = sehb("size", write(printed_text(), "leaky.toml"))
    assert run.code == ExitCode.CHECK_FAILED, run.err
    assert "1 of 9 checks FAIL: support_chamber_volume" in run.out
    leak_free = re.sub(r'(?m)^leakage = "[^"]*"', "leakage = 0", printed_text())
    run = sehb("size", write(leak_free, "printed.toml"))
    assert run.code == ExitCode.OK, run.err
    for text in ("10,931", "6,073", "79.31", "87.50", "0.1371", "all 9 checks pass"):
        assert text in run.out
    assert run.err == ""
    run = sehb("size")
    assert run.code == ExitCode.CHECK_FAILED, run.err
    for text in ("10,931", "6,073", "79.31", "4.511", "built-in prototype", "accumulator_retraction"):
        assert text in run.out
    assert run.err == ""


def test_json_contract(sehb):
    """The JSON keys and values of the issue's Done-when (paper values, SI units)."""
    run = sehb("size", PROTOTYPE, "--json")
    assert run.code == ExitCode.CHECK_FAILED, run.err  # accumulator_retraction, a finding
    doc = json.loads(run.out)
    q = doc["quantities"]
    assert abs(q["friction_force"]["value"] - 10931) <= 1 and q["friction_force"]["unit"] == "N"
    assert abs(q["support_force"]["value"] - 6073) <= 1
    assert (
        abs(q["support_pressure_max"]["value"] - 79.3e5) <= 0.1e5
        and q["support_pressure_max"]["unit"] == "Pa"
    )
    assert abs(q["mu_required_annulus"]["value"] - 0.137) <= 0.001
    assert q["total_stiffness"]["value"] == pytest.approx(4.511e6, rel=1e-3)  # fitted (regression)
    assert q["total_stiffness"]["unit"] == "N/m"
    for name in (
        "deceleration",
        "retardation_force",
        "friction_force",
        "friction_force_worn",
        "gear_ratio",
        "support_force",
        "support_pressure_max",
        "mu_required_annulus",
        "mu_required_bore",
        "pad_stiffness",
        "total_stiffness",
        "actuator_spring_force_required",
        "adhesion_demand",
        "energy_per_disc",
        "sliding_speed_worn",
    ):
        assert set(q[name]) >= {"value", "unit", "source"}, name
    assert q["retardation_force"]["source"] == "Eq. 7"
    for check in doc["checks"]:
        assert set(check) >= {"name", "passed", "value", "limit", "margin"}
    assert doc["spec"]["vehicle"]["mass"] == 13600.0
    assert doc["spec"]["vehicle"]["max_speed"] == pytest.approx(120 / 3.6)


def _values(doc):
    return {name: q["value"] for name, q in doc["quantities"].items()}


def test_builtin_default_equals_the_configs_file(sehb):
    builtin = json.loads(sehb("size", "--json").out)
    given = json.loads(sehb("size", PROTOTYPE, "--json").out)
    assert _values(builtin) == _values(given)
    # the built-in prototype says where each value came from (its comments and [calibration]); given
    # as a file, what the file states is "spec", and the fitted values are still fitted
    assert builtin["quantities"]["hp_capacity_stated"]["source"] == "printed (Sec. 4.1)"
    assert given["quantities"]["hp_capacity_stated"]["source"] == "spec"
    for doc in (builtin, given):
        source = doc["quantities"]["calliper_and_disc_stiffness"]["source"]
        interval = "sensitivity to the events' tolerances 2.77 kN/mm to 7.83 kN/mm"
        assert source == f"fitted ({interval}; fig10-events.toml)"


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (('mass = "40 t"', 'mas = "40 t"'), "vehicle.mas"),
        (('mass = "40 t"', "mass = -40"), "vehicle.mass"),
        (('max_speed = "80 km/h"', 'max_speed = "120 kg"'), "vehicle.max_speed"),
    ],
)
def test_bad_input_exits_2_with_one_line_naming_the_field(sehb, write, edit, field):
    run = sehb("size", write(minimal_spec().replace(*edit)))
    assert run.code == ExitCode.BAD_INPUT
    lines = run.err.strip().splitlines()
    assert len(lines) == 1 and field in lines[0] and lines[0].startswith("error: ")
    assert "Traceback" not in run.err and run.out == ""


def test_toml_syntax_error_has_line_and_column(sehb, write):
    run = sehb("size", write("[vehicle]\nmass = 13.6 t\n"))
    assert run.code == 2 and "TOML syntax error at vehicle.mass" in run.err and "line 2" in run.err


def test_a_key_given_twice_is_named(sehb, write):
    """tomllib names only the line and column of a key given twice; the error names the field."""
    path = write(
        '[vehicle]\nmass = "40 t"\nmax_speed = "80 km/h"\n\n[wheel]\ndiameter_new = "840 mm"\n'
        'diameter_new = "850 mm"\n'
    )
    run = sehb("size", path, "--json")
    assert run.code == 2 and len(run.err.strip().splitlines()) == 1
    assert "TOML syntax error at wheel.diameter_new" in run.err and "the key is given twice" in run.err
    assert json.loads(run.out)["error"]["field"] == "wheel.diameter_new"


@pytest.mark.parametrize("target", ["missing.toml", "."])
def test_unreadable_path(sehb, tmp_path, target):
    run = sehb("size", tmp_path / target)
    assert run.code == 2 and run.err.startswith("error: ") and "Traceback" not in run.err


def test_bad_option_exits_2(sehb):
    assert sehb("size", "--no-such-option").code == 2


def test_failing_check_exits_1_and_says_by_how_much(sehb, write):
    """A pressure limit under the prototype's 79.3 bar fails the supporting-pressure check."""
    text = minimal_spec(
        mass="13.6 t",
        speed="120 km/h",
        discs=4,
        distance="500 m",
        d_new="920 mm",
        d_worn="840 mm",
        r_f="245 mm",
        extra_requirements='deceleration = "1.2 m/s^2"\nmax_pressure = "70 bar"\n',
    )
    text += "\n[valve]\nleakage = 0\n"  # leak-free: the spool valve's leakage fails the chamber (a finding)
    run = sehb("size", write(text))
    assert run.code == ExitCode.CHECK_FAILED
    assert "FAIL" in run.out and "support_pressure" in run.out and "% short" in run.out
    doc = json.loads(sehb("size", write(text, "again.toml"), "--json").out)
    failed = [c for c in doc["checks"] if not c["passed"]]
    # that alone: the spec takes the printed prototype's values, not the fitted ones of the calibrated
    # prototype, whose stiffness chain fails the accumulator's retraction
    assert [c["name"] for c in failed] == ["support_pressure"]
    assert doc["provenance"]["stiffness.calliper_and_disc"] == "printed (Eq. 13)"
    assert failed[0]["margin"] == pytest.approx(70 / 79.3065, rel=1e-4)


def test_output_round_trip(sehb, tmp_path, write):
    """-o writes a spec every command can read back; the design it gives is the same."""
    spec = write(
        minimal_spec(extra_requirements='max_pressure = "90 bar"\n') + "[support_cylinder]\n[actuator]\n"
    )
    out = tmp_path / "design.toml"
    first = sehb("size", spec, "-o", out)
    assert first.code in (ExitCode.OK, ExitCode.CHECK_FAILED) and not first.err, first.err
    assert out.exists() and "[design]" in out.read_text()
    again = json.loads(sehb("size", out, "--json").out)
    original = json.loads(sehb("size", spec, "--json").out)
    assert _values(again) == _values(original)
    assert again["spec"] == original["spec"]
    # read back, every value is stated; first, the inherited ones said where they came from
    assert again["quantities"]["hp_capacity_stated"]["source"] == "spec"
    assert original["quantities"]["hp_capacity_stated"]["source"] == "printed (Sec. 4.1)"
    assert again["choices"] == []  # the written spec states the chosen cylinders


def test_output_is_not_overwritten_without_force(sehb, tmp_path):
    out = tmp_path / "design.toml"
    out.write_text("# mine\n")
    run = sehb("size", "-o", out)
    assert run.code == 2 and "--force" in run.err
    assert out.read_text() == "# mine\n"
    assert sehb("size", "-o", out, "--force").code == ExitCode.CHECK_FAILED  # written all the same
    assert "[design]" in out.read_text()


def test_help_documents_exit_codes(sehb):
    run = sehb("--help")
    text = " ".join(run.out.split())
    assert run.code == 0 and "Exit codes: 0 every check passes; 1 a design check" in text
    assert "2 bad input" in text and "3 a simulation failed" in text


@pytest.mark.skipif(shutil.which("sehb") is None, reason="console script not installed")
def test_console_script_is_installed():
    import subprocess

    proc = subprocess.run(["sehb", "--version"], capture_output=True, text=True)
    assert proc.returncode == 0 and proc.stdout.startswith("sehb ")
    assert sys.executable  # the script and the test run share the interpreter's environment


@pytest.mark.parametrize(
    ("mutate", "fragment"),
    [
        (lambda t: t.replace("[disc]", "[disk]"), "[disk]: unknown section (did you mean 'disc'?)"),
        (lambda t: t.replace('diameter_worn = "770 mm"', 'diameter_worn = "990 mm"'), "wheel: diameter_worn"),
        (lambda t: t + '[calliper]\nsupport_lever = "0.4 m"\n', "calliper: give gear_ratio, or both"),
        (lambda t: t + "[support_cylinder]\n", "requirements.max_pressure is not given"),
    ],
)
def test_more_bad_specs_through_the_cli(sehb, write, mutate, fragment):
    run = sehb("size", write(mutate(minimal_spec())))
    assert run.code == ExitCode.BAD_INPUT and fragment in run.err and "Traceback" not in run.err


REQUIREMENTS_ONLY = sorted((Path(__file__).resolve().parent / "data").glob("*-requirements.toml"))


@pytest.mark.parametrize("path", REQUIREMENTS_ONLY, ids=lambda p: p.stem)
def test_a_requirement_only_spec_reports_no_value_from_the_spec_it_does_not_state(sehb, path):
    """Every value a requirement-only spec inherits says where it came from (printed or a choice,
    never "spec", never the prototype's fitted values)."""
    import tomllib

    stated = {f"{s}.{k}" for s, fields in tomllib.loads(path.read_text()).items() for k in fields}
    doc = json.loads(sehb("size", path, "--json").out)
    for path_, origin in doc["provenance"].items():
        assert (origin == "spec") == (path_ in stated), (path_, origin)
        assert not origin.startswith("fitted"), (path_, origin)
    for name in ("calliper_and_disc_stiffness", "support_chamber_volume_stated", "hp_capacity_stated"):
        source = doc["quantities"][name]["source"]
        assert source.startswith(("printed (", "choice (")), (name, source)
    assert doc["spec"]["stiffness"]["calliper_and_disc"] == 175e6  # printed, not the fitted 4.63 kN/mm
    assert doc["spec"]["valve"]["nominal_flow"] == pytest.approx(2e-3 / 60)


def test_a_failing_check_names_the_inherited_values_that_decide_it(sehb, write):
    """A spec that states a small chamber fails it; the hint names the stated field's need and the
    inherited values that decide it, each with its origin (and never one the spec states)."""
    text = minimal_spec() + '\n[support_cylinder]\nbore = "40 mm"\nrod = "25 mm"\nchamber_volume = "5 ml"\n'
    doc = json.loads(sehb("size", write(text), "--json").out)
    (chamber,) = [c for c in doc["checks"] if c["name"] == "support_chamber_volume"]
    assert not chamber["passed"]
    hint = chamber["hint"]
    assert "support_cylinder.chamber_volume >=" in hint
    assert "stiffness.calliper_and_disc (printed (Eq. 13))" in hint
    assert "accumulators.high_pressure_capacity (printed (Sec. 4.1))" in hint
    assert "support_cylinder.chamber_volume (" not in hint  # stated: not among the inherited
    run = sehb("size", write(text, "again.toml"))
    assert "decided by values the spec does not state" in " ".join(run.out.split())


def test_the_prototype_reports_the_chain_with_its_equations(sehb):
    """`sehb size --json` on the prototype: the derived chamber, HP gas volume and precharge, the
    retraction pressure check and the LP tank, each with an equation reference (values: the hand
    calculation in test_sizing_steps.py)."""
    doc = json.loads(sehb("size", "--json").out)
    q = doc["quantities"]
    for name in (
        "support_chamber_volume_required",
        "hp_gas_volume_required",
        "hp_precharge_required",
        "retraction_pressure",
        "lp_return_volume",
        "lp_gas_volume_required",
    ):
        assert q[name]["source"].startswith(("Sec.", "NOTES")), name
    (check,) = [c for c in doc["checks"] if c["name"] == "accumulator_retraction_pressure"]
    assert not check["passed"] and check["source"] == "Sec. 2, NOTES 8"
    assert doc["provenance"]["accumulators.high_pressure_initial"].startswith("fitted (")
    assert any("released state: HP line at 9.77 bar as the spec states it" in n for n in doc["notices"])


def test_the_printed_prototype_is_packaged_and_holds_no_fitted_value():
    """configs/ifas-prototype-printed.toml is the packaged defaults; every value of it is printed or a
    choice (read from its comments), none fitted, and where the calibrated prototype is fitted it
    holds the paper's printed value."""
    import tomllib

    from sehb_cli.io import commented_origins, printed_text

    root = Path(__file__).resolve().parents[1]
    text = (root / "configs" / "ifas-prototype-printed.toml").read_text(encoding="utf-8")
    assert printed_text() == text
    raw = tomllib.loads(text)
    assert "calibration" not in raw
    origins = commented_origins(text, raw)
    assert origins and all(o.startswith(("printed (", "choice (")) for o in origins.values()), origins
    assert origins["stiffness.calliper_and_disc"] == "printed (Eq. 13)"
    assert origins["valve.nominal_flow"] == "printed (Sec. 4.1)"
    assert raw["stiffness"]["calliper_and_disc"] == "175 kN/mm" and raw["valve"]["nominal_flow"] == "2 l/min"
    assert "high_pressure_initial" not in raw["accumulators"]  # the charge a retraction leaves
    fitted = commented_origins(
        (root / "configs" / "ifas-prototype.toml").read_text(),
        tomllib.loads((root / "configs" / "ifas-prototype.toml").read_text()),
    )
    assert sorted(p for p, o in fitted.items() if o.startswith("fitted")) == [
        "accumulators.high_pressure_initial",
        "accumulators.high_pressure_precharge",
        "stiffness.calliper_and_disc",
        "valve.nominal_flow",
    ]
