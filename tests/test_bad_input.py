"""Bad input end to end: every implausible value or option ends in exit 2 with one ``error:`` line
naming the field or option, the value and what is expected; no traceback, no warning, no JSON-less
failure, no work started before the inputs are known to be good."""

from __future__ import annotations

import json
import re
import signal
import time
import warnings
from pathlib import Path

import pytest
from conftest import PROTOTYPE, minimal_spec
from typer.testing import CliRunner

from sehb_cli.cli import app
from sehb_cli.errors import ExitCode
from sehb_cli.io import prototype_text

METRO = PROTOTYPE.parent / "metro-car.toml"


def invoke(*args: object):
    """Run the CLI in-process; stdout and stderr apart."""
    return CliRunner().invoke(app, [str(a) for a in args])


def one_error_line(result, *fragments: str) -> str:
    """The run's stderr is exactly one ``error:`` line holding every fragment; returns it."""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error: "), lines
    for fragment in fragments:
        assert fragment in lines[0], (fragment, lines[0])
    assert "Traceback" not in result.stderr and "Warning" not in result.stderr
    return lines[0]


def spec_with(write, old: str, new: str, name: str = "spec.toml") -> Path:
    text = prototype_text()
    assert old in text
    return write(text.replace(old, new), name)


# -- plausible spec values --------------------------------------------------------------------


@pytest.mark.parametrize("command", ["size", "stop", "check-stability"])
def test_a_one_gram_vehicle_is_refused(write, command):
    path = spec_with(write, 'mass = "13.6 t"', 'mass = "1 g"')
    result = invoke(command, path)
    assert result.exit_code == ExitCode.BAD_INPUT
    one_error_line(result, str(path), "vehicle.mass", "0.001 kg", "1000 to 1e+06 kg")


def test_a_value_out_of_range_is_shown_in_the_unit_it_was_written_in(write):
    """The value and the range in the user's unit first, SI beside (was: -5e-05 m^3/s only)."""
    path = spec_with(write, 'nominal_flow = "6.76 l/min"', 'nominal_flow = "-3 l/min"')
    line = one_error_line(invoke("size", path), "valve.nominal_flow")
    assert "'-3 l/min' (-5e-05 m^3/s) is outside the plausible range 0.006 to 600 l/min" in line
    assert "(1e-07 to 0.01 m^3/s)" in line


@pytest.mark.parametrize("command", ["size", "check-stability"])
def test_a_million_discs_are_refused(write, command):
    path = spec_with(write, "discs = 4 ", "discs = 1000000 ")
    result = invoke(command, path)
    assert result.exit_code == ExitCode.BAD_INPUT
    one_error_line(result, "vehicle.discs", "1e+06", "1 to 64")


@pytest.mark.parametrize("command", ["size", "simulate", "stop", "sweep", "check-stability", "check"])
def test_an_absurd_speed_names_the_file_in_few_digits(write, command):
    path = spec_with(write, 'max_speed = "120 km/h"', "max_speed = 1e308")
    args = ["--vary", "mu=values(0.3)"] if command == "sweep" else []
    result = invoke(command, path, *args)
    assert result.exit_code == ExitCode.BAD_INPUT
    text = result.stderr if command != "check" else result.stderr + result.stdout
    assert str(path) in text and "vehicle.max_speed" in text and "1e+308" in text
    assert not re.search(r"\d{20}", text), text
    assert "Warning" not in result.stderr


def test_field_bounds_are_enforced_on_both_sides(write):
    """Just inside each end of vehicle.mass is a valid spec, just outside is not."""
    from sehb_cli.errors import SpecError
    from sehb_cli.io import load_spec

    for mass, ok in (("1 t", True), ("0.999 t", False), ("1000 t", True), ("1001 t", False)):
        path = write(minimal_spec(mass=mass))
        if ok:
            assert load_spec(path).spec.vehicle.mass == pytest.approx(float(mass.split()[0]) * 1e3)
        else:
            with pytest.raises(SpecError, match="vehicle.mass"):
                load_spec(path)


@pytest.mark.parametrize(
    "path",
    sorted(PROTOTYPE.parent.glob("*.toml"))
    + [
        p
        for p in sorted(Path(PROTOTYPE.parents[1], "examples").glob("*.toml"))
        if not p.name.endswith("-events.toml")
    ],
)
def test_every_config_and_example_is_plausible(path):
    from sehb_cli import train_spec
    from sehb_cli.io import load_spec, read_toml

    if train_spec.is_train(read_toml(path)):  # a train file: its own models
        train_spec.load(path)
    else:
        load_spec(path)


# -- no exit 4, no warnings ---------------------------------------------------------------------


@pytest.mark.xdist_group("metro-stability")  # one worker checks the metro car once (conftest)
def test_heavy_spec_beside_a_good_one_still_reports_the_good_one(write):
    bad = spec_with(write, 'mass = "13.6 t"', "mass = 1e308", "heavy.toml")
    result = invoke("check", bad, METRO, "--json")
    assert result.exit_code == ExitCode.BAD_INPUT
    doc = json.loads(result.stdout)
    designs = {Path(d["source"]).name: d for d in doc["designs"]}
    assert "vehicle.mass" in designs["heavy.toml"]["error"]
    assert designs["metro-car.toml"]["requirements"]
    assert doc["error"]["code"] == 2 and doc["error"]["source"] == str(bad)
    assert "Warning" not in result.stderr


@pytest.mark.parametrize("command", ["simulate", "sweep", "check-stability"])
def test_heavy_spec_exits_2_without_warnings(write, command):
    path = spec_with(write, 'mass = "13.6 t"', "mass = 1e308")
    args = ["--vary", "mu=values(0.3)"] if command == "sweep" else []
    result = invoke(command, path, *args)
    assert result.exit_code == ExitCode.BAD_INPUT
    one_error_line(result, "vehicle.mass")


def test_numerical_failure_of_an_input_is_bad_input(monkeypatch):
    """Whatever slips past the ranges into an arithmetic failure is exit 2, in one line."""
    import numpy as np

    from sehb_cli import stability

    def singular(*_a, **_k):
        raise np.linalg.LinAlgError("Array must not contain infs or NaNs")

    monkeypatch.setattr(stability, "check", singular)
    result = invoke("check-stability", "--json")
    assert result.exit_code == ExitCode.BAD_INPUT
    one_error_line(result, "numerical failure", "LinAlgError")
    assert json.loads(result.stdout)["error"]["code"] == 2


def test_a_bug_is_exit_4_in_one_line_with_json(monkeypatch):
    from sehb_cli import sizing

    def bug(*_a, **_k):
        raise KeyError("nobody expects this")

    monkeypatch.setattr(sizing, "size", bug)
    result = invoke("size", "--json")
    assert result.exit_code == ExitCode.INTERNAL_ERROR
    one_error_line(result, "internal error", "KeyError")
    error = json.loads(result.stdout)["error"]
    assert error["code"] == 4 and "KeyError" in error["message"]


# -- options -------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("args", "fragments"),
    [
        (("stop", "--speed", "5000 km/h"), ("--speed", "5000 km/h", "400 km/h")),
        (("simulate", "--t-end", "1e6s"), ("--t-end", "1e+06 s", "10 s")),
        (("sweep", "--vary", "mu=values(0.3)", "--t-end", "1e6s"), ("--t-end", "10 s")),
        (("stop", "--delay", "1e6s"), ("--delay", "1e+06 s", "0 to 10 s")),
        (("sweep", "--run", "stop", "--vary", "mu=values(0.3)", "--delay", "1e6s"), ("--delay",)),
        (("simulate", "--max-step", "0s"), ("--max-step", "0 s", "1 us")),
        (("simulate", "--max-step", "-1ms"), ("--max-step", "-0.001 s")),
        (("simulate", "--method", "rk4"), ("--method rk4", "--max-step")),
        (("sweep", "--vary", "mu=values(0.3)", "--step", "0N"), ("--step", "0 N", "1 to 1e+06 N")),
        (("sweep", "--vary", "mu=values(0.3)", "--seed", "-1"), ("--seed", "'-1'", "or equal to 0")),
        (("check-stability", "--gain", "1e308"), ("--gain", "1e+308 1/N", "1e-09 to 1 1/N")),
        (("simulate", "--gain", "1e308"), ("--gain", "1e+308 1/N")),
        (("stop", "--jobs", "0"), ("--jobs", "'0'", "greater than or equal to 1")),
        (("sweep", "--vary", "mu=values(0.3)", "--jobs", "0"), ("--jobs", "'0'")),
        (("sweep", "--vary", "mu=values(0.3)", "--chunk-size", "0"), ("--chunk-size", "'0'")),
        (("check", "configs/", "--jobs", "0"), ("--jobs", "'0'")),
        (("simulate", "--bogus"), ("--bogus",)),
    ],
)
def test_bad_options_exit_2_in_one_line_at_once(args, fragments):
    start = time.perf_counter()
    result = invoke(*args)
    assert result.exit_code == ExitCode.BAD_INPUT, result.stderr
    one_error_line(result, *fragments)
    assert "Usage:" not in result.stderr
    assert time.perf_counter() - start < 10  # refused up front, not after a simulation


@pytest.mark.parametrize(
    ("command", "name", "kind"),
    [
        ("size", "metro-train.toml", "a train file ([train], [[vehicles]]) for sehb train"),
        (
            "check",
            "fig10-events.toml",
            "an events file ([step], [events], [limits], [fit]) for sehb fit --data",
        ),
        ("simulate", "fig10-events.toml", "an events file"),
    ],
)
def test_a_file_of_another_command_is_named_in_one_line(command, name, kind):
    """A train file or fit's events file given where a vehicle spec goes: one line that says what
    it is (was: three to five lines, one per table, "unknown section ... did you mean 'vehicle'")."""
    path = PROTOTYPE.parents[1] / "examples" / name
    result = invoke(command, path)
    assert result.exit_code == ExitCode.BAD_INPUT
    errors = [line for line in result.stderr.splitlines() if line.startswith("error: ")]
    assert len(errors) == 1 and f"{path}: {kind}" in errors[0] and "not a vehicle spec" in errors[0], errors


def test_a_train_file_as_a_vehicle_of_a_train_is_one_line(write):
    path = write(
        '[train]\nspeed = "100 km/h"\n[[vehicles]]\nsehb = "t.toml"\nlength = "20 m"\naxles = 4\n', "t.toml"
    )
    result = invoke("train", path)
    assert result.exit_code == ExitCode.BAD_INPUT
    one_error_line(result, "a train file", "not a vehicle spec")


def test_no_command_gives_the_help_and_says_why_it_exits_2():
    """`sehb` alone: the commands listed, then one error line (was: the help and exit 2 unsaid)."""
    result = invoke()
    assert result.exit_code == ExitCode.BAD_INPUT
    assert "check-stability" in result.stderr
    errors = [line for line in result.stderr.splitlines() if line.startswith("error:")]
    assert errors == [
        "error: no command given; expected one of the commands listed above, such as 'sehb size'"
    ]


def test_a_sweep_above_the_limit_needs_yes():
    result = invoke("sweep", "--vary", "mu=grid(0.3, 0.45, 1000000)", "--jobs", "2")
    assert result.exit_code == ExitCode.BAD_INPUT
    line = one_error_line(result, "1,000,000 samples of simulate", "--yes")
    assert re.search(r"about [\d.]+ h on 2 processes", line), line


def test_a_sweep_of_too_many_draws_names_samples_before_drawing_them():
    """The count is the option's (--samples, not --vary) and is refused before 1e9 samples are
    drawn (was: drawn first, gigabytes and seconds, then refused as --vary)."""
    start = time.perf_counter()
    result = invoke("sweep", "--vary", "mu=uniform(0.3, 0.45)", "--samples", "1000000000", "--jobs", "1")
    assert result.exit_code == ExitCode.BAD_INPUT
    line = one_error_line(result, "--samples: 1,000,000,000 samples of simulate", "--yes")
    assert line.startswith("error: --samples:")
    assert time.perf_counter() - start < 2


def test_the_sweep_estimate_scales_with_samples_and_workers():
    from sehb_cli.errors import ValidityError
    from sehb_cli.sweep import COST_PER_SAMPLE, MAX_UNASKED_TIME, check_cost, estimated_time

    assert estimated_time("stop", 100, 4) == pytest.approx(100 * COST_PER_SAMPLE["stop"] / 4)
    limit = int(MAX_UNASKED_TIME / COST_PER_SAMPLE["simulate"])  # samples one process runs unasked
    check_cost("simulate", limit, 1, confirmed=False)
    with pytest.raises(ValidityError, match="--yes"):
        check_cost("simulate", limit + 10, 1, confirmed=False)
    check_cost("simulate", limit + 10, 1, confirmed=True)
    check_cost("simulate", limit + 10, 2, confirmed=False)


# -- --json always answers ----------------------------------------------------------------------


@pytest.mark.parametrize(
    "args",
    [
        ("size", "--json", "--output", "/no/such/folder/x.toml"),
        ("simulate", "--json", "--t-end", "1e6s"),
        ("stop", "--json", "--delay", "-1s"),
        ("sweep", "--json", "--vary", "mu=values(0.3)", "--seed", "-1"),
        ("check-stability", "--json", "--gain", "0 1/N"),
        ("check", "--json", "no-such-file.toml"),
    ],
)
def test_json_failure_document(args):
    result = invoke(*args)
    assert result.exit_code == ExitCode.BAD_INPUT
    error = json.loads(result.stdout)["error"]
    assert set(error) == {"code", "message", "field", "source"}
    assert error["code"] == 2 and error["message"]
    if args[0] != "check":  # check reports an invalid spec in its report, beside the others
        one_error_line(result)


def test_json_failure_names_field_and_source(write):
    path = spec_with(write, 'mass = "13.6 t"', 'mass = "1 g"')
    error = json.loads(invoke("simulate", path, "--json").stdout)["error"]
    assert error == {
        "code": 2,
        "message": error["message"],
        "field": "vehicle.mass",
        "source": str(path),
    }
    error = json.loads(invoke("stop", "--json", "--delay", "1e6s").stdout)["error"]
    assert error["field"] == "--delay" and error["source"] is None


def test_json_on_integration_failure_is_exit_3():
    result = invoke(
        "simulate", "--json", "--step", "5000N", "--method", "rk4", "--max-step", "1 ms", "--t-end", "0.2 s"
    )
    assert result.exit_code == ExitCode.INTEGRATION_FAILED
    assert json.loads(result.stdout)["error"]["code"] == 3


# -- output paths ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "args",
    [
        ("simulate", "--csv", "{missing}/out.csv"),
        ("stop", "--plot", "{missing}/out.png"),
        ("sweep", "--vary", "mu=values(0.3)", "--csv", "{missing}/out.csv"),
        ("size", "-o", "{missing}/design.toml"),
        ("check", "configs/metro-car.toml", "--junit", "{missing}/report.xml"),
    ],
)
def test_output_in_a_missing_folder_is_refused_before_any_work(tmp_path, monkeypatch, args):
    from sehb_cli import gate, io, sizing

    def no_work(*_a, **_k):
        raise AssertionError("computed before the output path was checked")

    monkeypatch.setattr(sizing, "size", no_work)
    monkeypatch.setattr(gate, "evaluate", no_work)
    monkeypatch.setattr(io, "load_spec", no_work)
    missing = tmp_path / "no-such-folder"
    result = invoke(*[a.format(missing=missing) for a in args])
    assert result.exit_code == ExitCode.BAD_INPUT
    one_error_line(result, str(missing), "does not exist")


def test_one_file_for_two_outputs_is_refused_and_not_written(tmp_path):
    target = tmp_path / "x"
    result = invoke("simulate", "--csv", target, "--plot", target)
    assert result.exit_code == ExitCode.BAD_INPUT
    one_error_line(result, "--plot", "the same file as --csv")
    assert not target.exists()


def test_existing_output_is_refused_before_any_work(tmp_path):
    target = tmp_path / "out.csv"
    target.write_text("keep")
    start = time.perf_counter()
    result = invoke("stop", "--csv", target)
    assert result.exit_code == ExitCode.BAD_INPUT
    one_error_line(result, "exists", "--force")
    assert target.read_text() == "keep" and time.perf_counter() - start < 5


def test_numeric_warnings_never_reach_stderr(monkeypatch):
    """An overflow inside the engine (here provoked on purpose) is not shown as a RuntimeWarning."""
    import numpy as np

    from sehb_cli import sizing

    size = sizing.size

    def overflowing(spec, **kwargs):
        assert np.isinf(np.float64(1e308) * np.float64(10.0))  # warns "overflow encountered"
        return size(spec, **kwargs)

    monkeypatch.setattr(sizing, "size", overflowing)
    with warnings.catch_warnings(record=True) as caught:  # what would be shown, pytest or not
        warnings.simplefilter("always")
        result = invoke("size")
    assert result.exit_code == ExitCode.CHECK_FAILED  # the calibrated prototype's accumulator_retraction
    assert result.stderr == ""
    assert not [w for w in caught if issubclass(w.category, RuntimeWarning)]


@pytest.mark.parametrize(
    ("vary", "fragments"),
    [
        ("vehicle.mass=normal(900 t, 100 t)", ("samples leave the plausible range 1000 to 1e+06 kg",)),
        ("mu=normal(0.9, 0.1)", ("samples leave the plausible range > 0 and <= 1",)),
        ("vehicle.mass=uniform(1 kg, 2 kg)", ("'1 kg'", "outside the plausible range 1000 to 1e+06 kg")),
    ],
)
def test_a_spread_beyond_the_plausible_range_is_refused_before_any_sample(monkeypatch, vary, fragments):
    from sehb_cli import sweep

    def no_work(*_a, **_k):
        raise AssertionError("a sample ran before the spread was checked")

    monkeypatch.setattr(sweep, "execute", no_work)
    result = invoke("sweep", "--vary", vary, "--samples", "50")
    assert result.exit_code == ExitCode.BAD_INPUT
    one_error_line(result, "--vary", *fragments)


@pytest.mark.parametrize("command", ["simulate", "stop", "sweep"])
def test_plot_without_matplotlib_is_refused_before_any_work(tmp_path, monkeypatch, command):
    import sys

    from sehb_cli import io

    def no_work(*_a, **_k):
        raise AssertionError("computed before --plot was checked")

    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import fails as if not installed
    monkeypatch.setattr(io, "load_spec", no_work)
    args = ["--vary", "mu=values(0.3)"] if command == "sweep" else []
    result = invoke(command, *args, "--plot", tmp_path / "x.png")
    assert result.exit_code == ExitCode.BAD_INPUT
    one_error_line(result, "--plot needs matplotlib", "pip install 'sehb[plot]'")


@pytest.mark.parametrize(
    ("options", "ok"),
    [
        ({"t_end": 10.0}, True),
        ({"t_end": 10.001}, False),
        ({"max_step": 1e-6}, True),
        ({"max_step": 0.99e-6}, False),
        ({"method": "rk4", "max_step": 2e-6}, True),
        ({"method": "rk4"}, False),
        ({"speed": 400 / 3.6}, True),
        ({"speed": 401 / 3.6}, False),
        ({"gain": 1.0}, True),
        ({"gain": 1.01}, False),
        ({"step": 1e6}, True),
        ({"step": 1.01e6}, False),
    ],
)
def test_step_option_limits_on_both_sides(options, ok):
    from sehb_cli.errors import ValidityError
    from sehb_cli.simulate import StepOptions

    o = StepOptions(**{"step": 5000.0, **options})
    if ok:
        o.validate()
    else:
        with pytest.raises(ValidityError):
            o.validate()


@pytest.mark.parametrize(
    ("options", "ok"),
    [
        ({"delay": 10.0}, True),
        ({"delay": 10.01}, False),
        ({"speed": 400 / 3.6}, True),
        ({"speed": 401 / 3.6}, False),
        ({"gain": 1e-9}, True),
        ({"gain": 0.99e-9}, False),
    ],
)
def test_stop_option_limits_on_both_sides(options, ok):
    from sehb_cli.errors import ValidityError
    from sehb_cli.stop import StopOptions

    o = StopOptions(**options)
    if ok:
        o.validate()
    else:
        with pytest.raises(ValidityError):
            o.validate()


# -- the inputs a newcomer tried (issue: a newcomer's second run) --------------------------------


def nested(depth: int, kind: str) -> str:
    """A spec whose vehicle.mass is an array (or an inline table) nested ``depth`` deep."""
    if kind == "array":
        return "[vehicle]\nmass = " + "[" * depth + "]" * depth + "\n"
    return "[vehicle]\nmass = " + "{a = " * depth + "1" + "}" * depth + "\n"


@pytest.mark.parametrize(("depth", "kind"), [(5000, "array"), (2000, "inline table")])
@pytest.mark.parametrize("json_out", [False, True])
def test_deeply_nested_toml_is_bad_input_in_one_line(write, depth, kind, json_out):
    path = write(nested(depth, kind))
    result = invoke("size", path, *(["--json"] if json_out else []))
    assert result.exit_code == ExitCode.BAD_INPUT
    one_error_line(result, str(path), "nested too deeply")
    assert "RecursionError" not in result.stderr
    if json_out:
        error = json.loads(result.stdout)["error"]
        assert error["code"] == 2 and error["source"] == str(path)


@pytest.mark.parametrize("kind", ["array", "inline table"])
def test_a_value_nested_within_the_parser_s_reach_is_named_in_a_short_line(write, kind):
    """300 deep parses; the value is refused as no quantity, shown in a few characters."""
    inner = nested(300, kind).split("mass = ", 1)[1].strip()
    path = spec_with(write, 'mass = "13.6 t"', f"mass = {inner}")
    result = invoke("size", path)
    assert result.exit_code == ExitCode.BAD_INPUT
    line = one_error_line(result, "vehicle.mass", "is not a quantity", "expected a mass")
    assert len(line.split("vehicle.mass: ", 1)[1]) < 130, line  # the path of the spec aside


@pytest.mark.parametrize("mu_min", [0.05, 0.1])
def test_tune_below_self_energisation_fails_the_precondition(write, mu_min):
    """Exit 1 as size and check-stability (a design that fails a check), naming friction.mu_min
    against mu_required of Eq. 1 (0.137 for the prototype's annulus, from its sizing)."""
    path = spec_with(write, "mu_min = 0.3", f"mu_min = {mu_min}")
    result = invoke("tune", path, "--json")
    assert result.exit_code == ExitCode.CHECK_FAILED
    line = one_error_line(result, str(path), "friction.mu_min", f"{mu_min:g}", "0.137", "Eq. 1")
    assert "no gain settles" not in line
    error = json.loads(result.stdout)["error"]
    assert error == {
        "code": 1,
        "message": line.removeprefix("error: "),
        "field": "friction.mu_min",
        "source": str(path),
    }
    assert invoke("size", path).exit_code == ExitCode.CHECK_FAILED  # the sizing fails it the same way


def test_a_duty_with_nothing_to_compute_is_refused(write):
    result = invoke("duty", "--stops", "0", "--drag-distance", "0 km")
    assert result.exit_code == ExitCode.BAD_INPUT
    one_error_line(result, "--stops", "nothing to compute")
    path = write(minimal_spec() + '\n[duty]\nstops = 0\ndrag_distance = "0 m"\n')
    result = invoke("duty", path, "--json")
    assert result.exit_code == ExitCode.BAD_INPUT
    one_error_line(result, "duty.stops", "nothing to compute")
    assert json.loads(result.stdout)["error"]["field"] == "duty.stops"
    drag_only = invoke("duty", "--stops", "0")  # 0 stops is the drag braking alone
    assert drag_only.exit_code in (ExitCode.OK, ExitCode.CHECK_FAILED), drag_only.stderr
    assert "Drag braking" in drag_only.stdout and "Repeated stops" not in drag_only.stdout


def test_the_stops_option_and_field_share_one_range(write):
    """0 (the drag alone) to 200, in the option and in [duty]; just outside each end refused."""
    from sehb_cli.duty import DutyOptions
    from sehb_cli.errors import SpecError, ValidityError
    from sehb_cli.io import load_spec
    from sehb_cli.spec import field_bounds

    assert field_bounds(("duty", "stops")) == (0.0, True, 200.0, True)
    for stops, ok in ((-1, False), (0, True), (200, True), (201, False)):
        path = write(minimal_spec() + f"\n[duty]\nstops = {stops}\n")
        if ok:
            assert load_spec(path).spec.duty.stops == stops
            DutyOptions(stops=stops).validate()
        else:
            with pytest.raises(SpecError, match="duty.stops"):
                load_spec(path)
            with pytest.raises(ValidityError, match="--stops"):
                DutyOptions(stops=stops).validate()


@pytest.fixture
def read_only_folder(tmp_path):
    """A folder in which no new file can be made. Not by ``chmod`` as root (root writes there all
    the same): then sysfs, which refuses new files to root too; skipped where neither holds."""
    import os

    from sehb_cli.io import writable_folder

    if os.geteuid() != 0:
        folder = tmp_path / "read-only"
        folder.mkdir()
        folder.chmod(0o555)
        yield folder
        folder.chmod(0o755)
        return
    folder = Path("/sys")
    if not folder.is_dir() or writable_folder(folder) is None:
        pytest.skip("running as root without a folder root cannot write")
    yield folder


@pytest.mark.parametrize(
    ("command", "option"),
    [
        ("simulate", "--csv"),
        ("simulate", "--plot"),
        ("stop", "--csv"),
        ("sweep", "--csv"),
        ("tune", "-o"),
        ("design", "-o"),
        ("duty", "--csv"),
        ("size", "-o"),
        ("check", "--junit"),
        ("schema", "-o"),
    ],
)
def test_an_output_in_a_read_only_folder_is_refused_before_any_work(
    read_only_folder, monkeypatch, command, option
):
    from sehb_cli import io
    from sehb_cli.commands import frame

    def no_work(*_a, **_k):
        raise AssertionError("work started before the outputs were checked")

    monkeypatch.setattr(frame, "watch_compiles", no_work)
    monkeypatch.setattr(io, "load_spec", no_work)
    target = read_only_folder / "out.csv"
    spec = {"design": [str(METRO)], "check": [str(METRO)]}.get(command, [])
    result = invoke(command, *spec, option, target)
    assert result.exit_code == ExitCode.BAD_INPUT
    one_error_line(result, option, str(read_only_folder), "cannot be written")
    assert not target.exists()


def test_the_writability_probe_leaves_nothing_behind(tmp_path):
    from sehb_cli.io import writable_folder

    assert writable_folder(tmp_path) is None
    assert list(tmp_path.iterdir()) == []
    (tmp_path / "file").write_text("", encoding="utf-8")
    assert writable_folder(tmp_path / "file") is not None  # a path under a regular file: even root fails


def test_an_unwritable_numba_cache_is_named_once_with_its_cost_and_fix(tmp_path, monkeypatch):
    from sehb_cli import simulate
    from sehb_cli.model import cache

    blocker = tmp_path / "file"
    blocker.write_text("", encoding="utf-8")
    unwritable = [blocker / "numba", blocker / "pycache"]  # no folder can be made under a file
    assert cache.cache_notice([tmp_path / "cache"]) is None
    assert cache.unwritable_cache(unwritable) == unwritable
    monkeypatch.setattr(cache, "candidate_folders", lambda: unwritable)
    from sehb_cli.commands import frame

    monkeypatch.setattr(frame, "_COMPILE_WATCH", [])  # a new process: the watch is installed anew
    monkeypatch.setattr(simulate, "warm_up", lambda spec: None)
    result = invoke("check-stability", "--gain", "5")  # the notice, then a bad option
    notices = [line for line in result.stderr.splitlines() if "numba cannot write its cache" in line]
    assert len(notices) == 1, result.stderr
    assert "every run" in notices[0] and "NUMBA_CACHE_DIR" in notices[0] and str(blocker) in notices[0]
    assert result.exit_code == ExitCode.BAD_INPUT


def test_the_cache_folders_follow_numba(tmp_path, monkeypatch):
    from sehb_cli.model import cache

    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "given"))
    folders = cache.candidate_folders()
    assert folders[0] == tmp_path / "given" and folders[1].name == "__pycache__"
    assert cache.unwritable_cache() == []


def test_an_empty_spec_is_one_line_naming_the_missing_sections(write):
    path = write("", "empty.toml")
    result = invoke("size", path)
    assert result.exit_code == ExitCode.BAD_INPUT
    one_error_line(result, str(path), "empty", "[vehicle]", "[requirements]", "[wheel]", "[disc]")


def test_sections_missing_together_are_one_line(write):
    path = write(minimal_spec().split("[wheel]")[0])
    result = invoke("size", path)
    assert result.exit_code == ExitCode.BAD_INPUT
    line = one_error_line(result, str(path), "[wheel]", "[disc]")
    assert "[vehicle]" not in line


def test_check_reports_each_broken_spec_on_stderr_too(tmp_path):
    (tmp_path / "empty.toml").write_text("", encoding="utf-8")
    (tmp_path / "typo.toml").write_text(minimal_spec().replace("mass =", "mas ="), encoding="utf-8")
    result = invoke("check", tmp_path)
    assert result.exit_code == ExitCode.BAD_INPUT
    errors = [line for line in result.stderr.splitlines() if line.startswith("error: ")]
    assert len(errors) == 2, result.stderr
    assert str(tmp_path / "empty.toml") in errors[0] and "empty" in errors[0]
    assert str(tmp_path / "typo.toml") in errors[1] and "vehicle.mas" in errors[1]
    assert result.stdout.count(": invalid: ") == 2  # the report keeps them


def _interrupted(
    args: list[str], first: str, sig: int | None = None, group: bool = True
) -> tuple[int, float, str]:
    """``sehb ARGS`` as a terminal starts it, signalled SIGINT (as Ctrl-C signals the whole process
    group; ``sig`` another signal, to the command alone unless ``group``) once a line of stderr
    starts with ``first``: (exit code, seconds to exit, stderr). Fails when a process of the group
    (a worker) outlives the command by more than 5 s."""
    import os
    import signal
    import subprocess
    import sys

    proc = subprocess.Popen(
        [sys.executable, "-m", "sehb_cli", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        # as a terminal starts it: a suite started in the background of a shell without job control
        # inherits SIGINT ignored, and the command would rightly ignore it too
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    try:
        line = proc.stderr.readline()  # past a note of compiling, to the progress line asked for
        while line and not line.startswith(first):
            line = proc.stderr.readline()
        assert line.startswith(first), line
        if group:
            os.killpg(proc.pid, signal.SIGINT if sig is None else sig)
        else:
            os.kill(proc.pid, signal.SIGINT if sig is None else sig)
        start = time.perf_counter()
        _, err = proc.communicate(timeout=60)
        elapsed = time.perf_counter() - start
        while True:  # the group (start_new_session: its id is the command's pid) left empty
            try:
                os.killpg(proc.pid, 0)
            except ProcessLookupError:
                break
            assert time.perf_counter() - start < elapsed + 5.0, "a worker outlived the command"
            time.sleep(0.1)
    finally:
        if proc.poll() is None:
            proc.kill()
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    return proc.returncode, elapsed, err


@pytest.mark.heavy(2)
def test_sigint_stops_a_sweep_at_once_saying_how_far_it_got():
    """Ctrl-C in a terminal signals the whole process group: the sweep stops within a second
    (about 13 s before, waiting for the running chunks), names the samples done, exit 130. The
    bound below is 3 s: a loaded machine, not the promise. Stopped after the first chunk, while
    the workers are busy with the next ones."""
    args = ["sweep", "--vary", "mu=uniform(0.3, 0.45)", "--samples", "400", "--chunk-size", "20"]
    code, elapsed, err = _interrupted([*args, "--jobs", "2"], "[20/400]")
    assert code == ExitCode.INTERRUPTED == 130
    assert elapsed < 3.0, elapsed
    assert re.search(r"interrupted after \d+ of 400 samples", err), err
    # neither the workers (SIGINT reaches the whole group: they ignore it, the parent stops them)
    # nor the interpreter's exit (the pool's wake-up pipe, closed) print a traceback; on a loaded
    # machine both did, one run in three
    assert "Traceback" not in err and "Exception ignored" not in err, err


def test_an_interrupted_command_says_so_in_one_line(monkeypatch):
    """Ctrl-C in any command: one line and exit 130 (typer alone exits 130 without a word), and
    under --json the error document with code 130."""
    from sehb_cli import stability

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(stability, "check", interrupted)
    result = invoke("check-stability")
    assert result.exit_code == ExitCode.INTERRUPTED == 130
    one_error_line(result, "interrupted (Ctrl-C)")
    doc = json.loads(invoke("check-stability", "--json").stdout)
    assert doc["error"]["code"] == 130 and "interrupted" in doc["error"]["message"]


def test_an_interrupted_gate_says_how_many_designs_it_did(monkeypatch, tmp_path):
    from sehb_cli import gate
    from sehb_cli.errors import Interrupted

    paths = [str(tmp_path / f"{name}.toml") for name in ("a", "b", "c")]

    def evaluate(path):
        if path == paths[1]:
            raise KeyboardInterrupt
        return gate.DesignResult(path, [])

    monkeypatch.setattr(gate, "evaluate_file", evaluate)
    with pytest.raises(Interrupted, match=r"check interrupted after 1 of 3 designs .*no report written"):
        gate.evaluate_many(paths)


@pytest.mark.slow
def test_sigint_stops_a_parallel_gate_at_once():
    """``sehb check configs/ --jobs 2``: Ctrl-C while both workers check a design stops them at once
    (it waited for them before, about 5 s), names the designs done, exit 130, no traceback."""
    code, elapsed, err = _interrupted(["check", "configs/", "--jobs", "2"], "[1/4]")
    assert code == ExitCode.INTERRUPTED
    assert elapsed < 3.0, elapsed
    assert re.search(r"check interrupted after [123] of 4 designs", err), err
    assert "Traceback" not in err and "Exception ignored" not in err, err


@pytest.mark.slow
@pytest.mark.parametrize(
    "args, first, done",
    [
        (["check", "configs/", "--jobs", "2"], "[1/4]", r"check interrupted after [123] of 4 designs"),
        (
            ["train", "examples/regional-train.toml", "--samples", "5000", "--jobs", "2"],
            "[",
            r"interrupted \(SIGTERM\)",
        ),
    ],
    ids=["check", "train"],
)
def test_sigterm_stops_the_workers_as_ctrl_c_does(args, first, done):
    """``kill PID`` (SIGTERM to the command alone, not its group) on ``check --jobs 2`` and
    ``train --samples 5000 --jobs 2``: the workers end with the command (they ran on for minutes
    before), one line, exit 130, no traceback."""
    code, elapsed, err = _interrupted(args, first, sig=signal.SIGTERM, group=False)
    assert code == ExitCode.INTERRUPTED
    assert elapsed < 5.0, elapsed
    assert re.search(done, err), err
    assert "Traceback" not in err and "Exception ignored" not in err, err


def test_sigterm_is_an_interrupt_that_names_itself(monkeypatch):
    """The handler the command line installs raises the interrupt that stops a pool's workers
    (:func:`sehb_cli.sweep.execute` stops them on any interrupt), and the line names SIGTERM."""
    from sehb_cli import cli, stability
    from sehb_cli.errors import Terminated

    previous = signal.getsignal(signal.SIGTERM)
    try:
        with pytest.raises(KeyboardInterrupt):
            cli._terminate(signal.SIGTERM, None)
        assert signal.getsignal(signal.SIGTERM) == signal.SIG_IGN  # a second one while it stops
    finally:
        signal.signal(signal.SIGTERM, previous)

    def terminated(*args, **kwargs):
        raise Terminated

    monkeypatch.setattr(stability, "check", terminated)
    result = invoke("check-stability")
    assert result.exit_code == ExitCode.INTERRUPTED
    one_error_line(result, "interrupted (SIGTERM)")


@pytest.mark.parametrize(
    "module",
    ["typer", "typer._adapters", "sehb_cli.io"],
    ids=["the-command-line", "the-options", "the-command"],
)
def test_ctrl_c_while_the_command_line_loads_is_one_line(module):
    """Ctrl-C before the imports have finished (a KeyboardInterrupt traceback from the command
    line's imports and exit -2; exit 130 without a word from typer's lazy imports while it reads
    the options, or from a command's own): one line, exit 130. The interrupt is raised inside the
    import of ``module`` itself, by a finder in front of the real ones. (Before the interpreter's
    own start-up imports finish, about 0.05 s, no code of ours runs yet.)"""
    import subprocess
    import sys

    code = (
        "import sys\n"
        "class Finder:\n"
        "    def find_spec(self, name, path=None, target=None):\n"
        f"        if name == {module!r}:\n"
        "            raise KeyboardInterrupt\n"
        "sys.meta_path.insert(0, Finder())\n"
        "sys.argv = ['sehb', 'size']\n"
        "import runpy; runpy.run_module('sehb_cli', run_name='__main__')\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 130, (proc.returncode, proc.stderr)
    assert proc.stderr == "error: interrupted (Ctrl-C)\n", proc.stderr


@pytest.mark.parametrize("interrupt", [KeyboardInterrupt, "Terminated"], ids=["ctrl-c", "sigterm"])
def test_an_interrupt_lost_in_a_finaliser_still_ends_the_command_as_interrupted(monkeypatch, interrupt):
    """A Ctrl-C or SIGTERM that lands in a ``__del__`` (the garbage collector runs them at any
    line) cannot be raised on: Python printed "Exception ignored in ... Terminated" and the command
    ran on to exit 0 (a `kill` 4 s into `sehb stop --jobs 2`, in the replay). Now one line, exit 130."""
    import gc

    from sehb_cli import sizing
    from sehb_cli.errors import Terminated

    error = Terminated if interrupt == "Terminated" else interrupt
    real = sizing.size

    class Finaliser:
        def __del__(self):
            raise error

    def size(*args, **kwargs):
        Finaliser()
        gc.collect()
        return real(*args, **kwargs)

    monkeypatch.setattr(sizing, "size", size)
    result = invoke("size", METRO)
    assert result.exit_code == ExitCode.INTERRUPTED
    assert "Exception ignored" not in result.stderr
    one_error_line(result, "interrupted (SIGTERM)" if interrupt == "Terminated" else "interrupted (Ctrl-C)")


def _with_sitecustomize(tmp_path, code: str, *args: str, cwd=None):
    """``python -m sehb_cli ARGS`` with ``code`` as its sitecustomize (run at the interpreter's
    start, before the package loads)."""
    import os
    import subprocess
    import sys

    (tmp_path / "sitecustomize.py").write_text(code, encoding="utf-8")
    root = Path(__file__).resolve().parents[1]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tmp_path), str(root)]))
    command = [sys.executable, "-m", "sehb_cli", *args]
    return subprocess.run(command, capture_output=True, text=True, timeout=60, env=env, cwd=cwd)


@pytest.mark.parametrize(
    "module",
    ["typer", "typer._adapters", "sehb_cli.io"],
    ids=["the-command-line", "the-options", "the-command"],
)
def test_ctrl_c_while_a_class_is_built_is_an_interrupt_not_an_internal_error(tmp_path, module):
    """A Ctrl-C inside a descriptor's ``__set_name__`` while a module loads reaches us in Python
    3.11 as a RuntimeError caused by the KeyboardInterrupt: it was exit 4, "internal error ...
    Error calling __set_name__ on 'cached_property' instance" (the replay, a Ctrl-C 0.3 s into
    `sehb sweep`). Raised here inside the import of ``module``, from a sitecustomize."""
    code = (
        "import sys\n"
        "class Interrupting:\n"
        "    def __set_name__(self, owner, name):\n"
        "        raise KeyboardInterrupt\n"
        "class Finder:\n"
        "    def find_spec(self, name, path=None, target=None):\n"
        f"        if name == {module!r}:\n"
        "            type('Built', (), {'field': Interrupting()})\n"
        "sys.meta_path.insert(0, Finder())\n"
    )
    proc = _with_sitecustomize(tmp_path, code, "size", cwd=tmp_path)
    assert (proc.returncode, proc.stderr) == (130, "error: interrupted (Ctrl-C)\n")


def test_a_sigterm_after_the_answer_leaves_the_commands_exit_code(tmp_path):
    """A `kill` while the interpreter tears down, the report complete: the command's code stands
    (was: "Exception ignored in atexit callback ... Terminated" from the handler, or, later in the
    teardown, death by SIGTERM, 143 in a shell). The SIGTERM is sent from the last exit handler."""
    code = (
        "import atexit, os, signal, time\n"
        "atexit.register(lambda: (os.kill(os.getpid(), signal.SIGTERM), time.sleep(0.2)))\n"
    )
    proc = _with_sitecustomize(tmp_path, code, "size", str(METRO))
    assert (proc.returncode, proc.stderr) == (0, "")
    assert "all" in proc.stdout.splitlines()[-1]


@pytest.mark.parametrize("module", ["typer._adapters", "sehb_cli.io"], ids=["the-options", "the-command"])
def test_ctrl_c_inside_a_string_exec_still_exits_130_under_python_m(tmp_path, module):
    """A Ctrl-C that lands in a string ``exec`` while a module loads (a dataclass being built):
    CPython marks it unhandled although it is caught, and ``python -m`` then died by SIGINT (-2)
    after the one line (4 of 40 real Ctrl-Cs 0.1 to 0.35 s after the start). The interrupt is
    raised by a string exec inside the import of ``module``, from a sitecustomize, so that the
    command runs as ``python -m sehb_cli``."""
    code = (
        "import sys\n"
        "class Finder:\n"
        "    def find_spec(self, name, path=None, target=None):\n"
        f"        if name == {module!r}:\n"
        "            exec('raise KeyboardInterrupt', {})\n"
        "sys.meta_path.insert(0, Finder())\n"
    )
    proc = _with_sitecustomize(tmp_path, code, "size")
    assert (proc.returncode, proc.stderr) == (130, "error: interrupted (Ctrl-C)\n")


@pytest.mark.parametrize(
    "args, code",
    [
        (["size", "configs/metro-car.toml"], 0),
        (["size", "configs/metro-car.toml", "--json"], 0),
        (["size"], 1),  # the prototype fails a check: still 1
        (["schema"], 0),
    ],
)
def test_a_closed_pipe_is_not_a_failed_design(args, code):
    """``sehb ... | head``: the reader gone before the report is written (its end of the pipe closed
    at once here) leaves the exit code what the result says (it was 1: a failed design), with no
    traceback and no "Exception ignored" at exit."""
    import subprocess
    import sys

    proc = subprocess.Popen(
        [sys.executable, "-m", "sehb_cli", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == code, err
    assert "Traceback" not in err and "Exception ignored" not in err, err


@pytest.mark.parametrize("value", ["uniform(10 kg/s, 20 t)", "values(10 furlongs)"])
def test_a_bad_unit_in_vary_is_our_own_wording(value):
    result = invoke("sweep", "--vary", f"vehicle.mass={value}")
    assert result.exit_code == ExitCode.BAD_INPUT
    line = one_error_line(result, "--vary vehicle.mass", "expected a mass")
    assert "Value error" not in line


# -- what the user wrote, and leniencies decided -------------------------------------------------


@pytest.mark.parametrize(
    "duty, fragments",
    [
        # named as the field the file holds (it said --speed, an option not given)
        ('stop_speed = "0.1 km/h"', ["duty.stop_speed: '0.1 km/h' (0.02778 m/s)", "> 0.18 and <= 400 km/h"]),
        # a bare MemoryError before (34 GB asked for); a day at most
        ('dwell = "1e9 s"', ["duty.dwell: '1e9 s'", "0 to 8.64e+04 s"]),
        # "yes" and 1 were taken as true; TOML has true and false, and the schema says so
        ('drag_after_stops = "yes"', ["duty.drag_after_stops: 'yes': input should be a valid boolean"]),
        ("drag_after_stops = 1", ["duty.drag_after_stops: 1: input should be a valid boolean"]),
    ],
)
def test_a_duty_section_is_refused_in_its_own_words(write, duty, fragments):
    path = write(prototype_text() + f"\n[duty]\n{duty}\n")
    result = invoke("duty", path)
    assert result.exit_code == ExitCode.BAD_INPUT
    line = one_error_line(result, str(path), *fragments)
    assert "--speed" not in line


def test_a_dwell_option_beyond_a_day_is_refused():
    result = invoke("duty", "--dwell", "1e9 s")
    assert result.exit_code == ExitCode.BAD_INPUT
    one_error_line(result, "--dwell: 1e+09 s", "0 to 86400 s")


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["--drag-distance", "1e9 km"], "--drag-distance: a drag braking of 1e+09 km at 80 km/h lasts"),
        (["--drag-speed", "0.001 km/h"], "--drag-speed: a drag braking of 10 km at 0.001 km/h lasts"),
        (["--drag-distance", "2000 km", "--drag-speed", "80 km/h"], "--drag-distance: "),
    ],
)
def test_a_drag_longer_than_a_day_is_refused(args, fragment):
    """The drag is sampled: 1e9 km asked for 67 GB and ended in a MemoryError that named no option."""
    result = invoke("duty", *args)
    assert result.exit_code == ExitCode.BAD_INPUT
    one_error_line(result, fragment, "at most 24 h")


def test_a_drag_of_a_day_runs_the_plan():
    from sehb_cli.duty import DutyOptions, plan
    from sehb_cli.io import load_spec

    spec = load_spec().spec
    assert plan(spec, DutyOptions(drag_distance=86400 * 10.0, drag_speed=10.0)).drag_distance == 864e3


@pytest.mark.parametrize("word", ["ton", "tons"])
def test_a_ton_is_refused_as_ambiguous(write, word):
    """pint reads "40 ton" as a US short ton (36.3 t): a silently wrong mass for a rail vehicle.
    Refused with the reason and what to write; the explicit short_ton and long_ton still read."""
    from sehb_cli.units import parse_quantity

    path = spec_with(write, 'mass = "13.6 t"', f'mass = "13.6 {word}"')
    result = invoke("size", path)
    assert result.exit_code == ExitCode.BAD_INPUT
    one_error_line(result, "vehicle.mass", f"the ambiguous unit '{word}'", "write 't' for ")
    assert parse_quantity("1 short_ton", "kg") == pytest.approx(907.18474)
    assert parse_quantity("1 long_ton", "kg") == pytest.approx(1016.0469088)


def test_a_byte_order_mark_is_read(write, tmp_path):
    """A spec saved with a UTF-8 byte-order mark (as Excel and Notepad write it) reads as without
    one (it was refused with a message showing an invisible character)."""
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + prototype_text().encode("utf-8"))
    with_bom = invoke("size", path, "--json")
    without = invoke("size", "--json")
    assert with_bom.exit_code == without.exit_code, with_bom.stderr

    # the same checks; only a failing check's hint may differ, which names the values a spec file
    # does not state (the built-in prototype states none of them)
    def checks(out: str) -> list[dict]:
        return [{k: v for k, v in c.items() if k != "hint"} for c in json.loads(out)["checks"]]

    assert checks(with_bom.stdout) == checks(without.stdout)


def test_two_runs_with_the_same_output_do_not_both_write(tmp_path, monkeypatch):
    """Two runs started together with the same -o and no --force both passed the check before
    their work and both wrote. The file is now made exclusively when written: the second run is
    refused (here both runs' early checks are passed, as a race lets them)."""
    from sehb_cli import io
    from sehb_cli.errors import SpecError

    monkeypatch.setattr(io, "refuse_overwrite", lambda path, force: None)
    out = tmp_path / "tuned.toml"
    io.write_toml(out, {"controller": {"gain": 1e-3}})
    with pytest.raises(SpecError, match="made since this run started"):
        io.write_toml(out, {"controller": {"gain": 2e-3}})
    assert "0.001" in out.read_text(encoding="utf-8")
    io.write_toml(out, {"controller": {"gain": 2e-3}}, force=True)  # --force replaces it
    with pytest.raises(SpecError, match="made since this run started"):
        io.write_csv(out, {"t": [0.0]}, {"t": "s"})


def test_reports_give_the_units_of_gains_filters_and_frequencies():
    """tune's and design's [controller] line had "gain = 0.00235" (no 1/N) and estimate_filter
    without s; simulate's oscillation frequency had an empty unit cell. The line now reads as a
    spec may write it, units in the strings, and validates as a [controller]."""
    import tomllib

    from sehb_cli.spec import Controller
    from sehb_cli.views.common import controller_text, metric_text

    text = controller_text({"type": "scheduled", "gain": 5.87e-4, "mu_ref": 0.4, "estimate_filter": 0.02})
    assert 'gain = "0.000587 1/N"' in text and 'estimate_filter = "0.02 s"' in text
    read = Controller.model_validate(tomllib.loads(text.replace(", ", "\n")))
    assert read.gain == pytest.approx(5.87e-4) and read.estimate_filter == pytest.approx(0.02)
    assert metric_text(0.0, "Hz") == ("-", "Hz") and metric_text(12.0, "Hz") == ("12.0", "Hz")
