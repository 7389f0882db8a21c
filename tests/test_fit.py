"""sehb fit: identification on synthetic data with known values, the Fig. 10 calibration of the
prototype against the paper's timeline, the events' definitions, and bad input."""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from sehb_cli.fit import FitData, Series, fit
from sehb_cli.fitdata import parse_parameter, read_events
from sehb_cli.io import load_spec
from sehb_cli.simulate import StepOptions, step_response
from sehb_cli.sweep import _spec_with

ROOT = Path(__file__).resolve().parents[1]
FIG10 = ROOT / "examples" / "fig10-events.toml"


def _noisy(response, names: list[str], every: int, noise: float, seed: int) -> tuple[Series, ...]:
    """Signals of a simulated step, sampled and with Gaussian noise of ``noise`` times their range."""
    from sehb_cli.model.brake import INDEX

    rng = np.random.default_rng(seed)
    out = []
    for name in names:
        values = response.signals[name] if name in response.signals else response.states[:, INDEX[name]]
        t, v = response.t[::every], values[::every]
        out.append(Series(name, t, v + noise * np.ptp(v) * rng.standard_normal(len(v))))
    return tuple(out)


@pytest.fixture(scope="module")
def truth():
    """The step of a brake with known values (the prototype with two of them changed)."""
    spec = load_spec().spec
    known = {"stiffness.calliper_and_disc": 6.0e6, "valve.nominal_flow": 5.5 / 6e4}
    true_spec = _spec_with(spec, list(known), list(known.values()))
    return spec, known, step_response(true_spec, StepOptions(step=5000.0))


@pytest.mark.heavy(1.5)
def test_synthetic_data_recover_known_values_within_their_intervals(truth):
    """Regression of the method: 1 % noise on two measured signals, started 1.5 times off."""
    spec, known, response = truth
    data = FitData(5000.0, 0.6, series=_noisy(response, ["support_force", "p_bore"], 20, 0.01, 1))
    start = _spec_with(spec, list(known), [v * 1.5 for v in known.values()])
    params = [parse_parameter(name, start) for name in known]
    result = fit(start, params, data, starts=1)
    assert result.converged
    for p in (p for p in result.parameters if p.kind == "spec"):  # at 2 ms a sensor lag is fitted too
        lo, hi = p.ci95
        assert lo <= known[p.name] <= hi, (p.name, p.value, p.ci95, known[p.name])
        assert hi / lo < 1.5, "1 % noise on 300 samples determines the value within a few per cent"
        # the stiffness and the valve's flow both set the build-up: named as correlated, if so
        assert p.identifiable or "correlation" in p.reason
    # the residual is the noise: 1 % of the force's range
    assert result.residual_rms["support_force"] == pytest.approx(
        0.01 * np.ptp(data.series[0].values), rel=0.3
    )


def test_a_parameter_the_data_do_not_see_is_named(truth):
    """The disc's mass does not enter a step response: its interval is unbounded and it is named."""
    spec, known, response = truth
    data = FitData(5000.0, 0.6, series=_noisy(response, ["support_force"], 20, 0.01, 2))
    start = _spec_with(spec, ["stiffness.calliper_and_disc"], [known["stiffness.calliper_and_disc"] * 1.2])
    params = [
        parse_parameter("stiffness.calliper_and_disc", start),
        parse_parameter("thermal.disc_mass", start),
    ]
    result = fit(start, params, data, starts=1)
    by_name = {p.name: p for p in result.parameters}
    assert by_name["stiffness.calliper_and_disc"].identifiable
    dud = by_name["thermal.disc_mass"]
    assert not dud.identifiable
    assert dud.ci95[1] == math.inf or dud.ci95[1] >= dud.upper


def test_the_prototype_reproduces_the_fig10_timeline():
    """[PTMC07] Sec. 5 on Fig. 10 (paper; tolerances of examples/fig10-events.toml): contact ~60 ms,
    breakaway ~75 ms after the step and after contact, accumulator on block ~145 ms with a small
    step (measured force at most 10 % over), the reference reached at ~300 ms, the valve closing
    continuously."""
    r = step_response(load_spec().spec, StepOptions(step=5000.0))
    m = r.metrics
    assert m["time_to_contact"] == pytest.approx(0.060, abs=0.010)
    assert m["time_to_breakaway"] == pytest.approx(0.075, abs=0.010)
    assert m["time_to_breakaway"] > m["time_to_contact"]
    assert m["time_to_accumulator_block"] == pytest.approx(0.145, abs=0.015)
    assert m["time_to_band"] == pytest.approx(0.300, abs=0.030)
    assert m["overshoot"] <= 0.10
    assert m["valve_reopening"] <= 0.05


def test_the_prototype_carries_the_provenance_of_its_fitted_values():
    """Every value marked fitted in the prototype has its data (with the file's hash), its interval
    and the date, and the interval holds the value."""
    import hashlib

    raw = tomllib.loads((ROOT / "configs" / "ifas-prototype.toml").read_text())
    cal = raw["calibration"]
    assert cal["data"][0]["sha256"] == hashlib.sha256(FIG10.read_bytes()).hexdigest()
    assert cal["date"]
    spec = load_spec().spec
    from sehb_cli.spec import field_unit
    from sehb_cli.units import parse_quantity

    for name, entry in cal["parameters"].items():
        section, _, key = name.partition(".")
        value = getattr(getattr(spec, section), key)
        si = field_unit(name)
        lo, hi = (parse_quantity(x, si) for x in entry["ci95"])
        assert parse_quantity(entry["value"], si) == pytest.approx(value, rel=1e-3)
        assert lo < value < hi


def test_breakaway_never_comes_before_contact():
    """Over accumulator precharges and initial pressures (a hydraulic imbalance before contact once
    moved the piston and was called breakaway)."""
    from sehb_cli.fit import Evaluator, EventTarget, Parameter

    spec = load_spec().spec
    params = [
        Parameter("accumulators.high_pressure_precharge", 4e5, 1e5, 6e6),
        Parameter("accumulators.high_pressure_initial", 1e6, 1e5, 8e6),
        Parameter("accumulators.low_pressure_initial", 4e5, 1e5, 1e6),
    ]
    data = FitData(5000.0, 0.6, events=(EventTarget("contact", 0.06, 0.01),))
    evaluator = Evaluator(spec, params, data, 1e-5)
    grid = [
        (pre, ini, lp)
        for pre in (2e5, 4e5, 10e5, 20e5)
        for ini in (5e5, 10e5, 20e5, 40e5)
        for lp in (3e5, 8e5)
        if ini > pre
    ]
    outcomes = evaluator.run(np.log(np.array(grid)))
    checked = 0
    for values, o in zip(grid, outcomes, strict=True):
        contact, breakaway = o.metrics["time_to_contact"], o.metrics["time_to_breakaway"]
        if contact is None:
            assert breakaway is None, values
            continue
        assert breakaway is not None and breakaway >= contact, (values, contact, breakaway)
        checked += 1
    assert checked >= 10


def test_events_file_reads_the_paper_timeline():
    events = read_events(FIG10)
    got = {e.name: (e.value, e.tolerance) for e in events.events}
    assert got["contact"] == pytest.approx((0.060, 0.010))
    assert got["breakaway"] == pytest.approx((0.075, 0.010))
    assert got["accumulator_on_block"] == pytest.approx((0.145, 0.015))
    assert got["band"] == pytest.approx((0.300, 0.030))
    assert {lim.metric: lim.limit for lim in events.limits}["overshoot"] == pytest.approx(0.10)
    assert events.step == 5000.0


# --- the command ------------------------------------------------------------------------------


def _csv(path: Path, rows: list[str]) -> Path:
    path.write_text("\n".join(rows) + "\n", encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def measured(tmp_path_factory):
    """A CSV written by sehb simulate --csv: a user's bench file has the same shape."""
    import subprocess
    import sys

    folder = tmp_path_factory.mktemp("fit")
    path = folder / "step.csv"
    proc = subprocess.run(
        [sys.executable, "-m", "sehb_cli", "simulate", "--step", "5000N", "--csv", str(path)],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    return path


def test_cli_fits_a_csv_and_writes_a_spec_that_reads_back(sehb, measured, tmp_path):
    """A CSV of the prototype's own step: the fit returns the prototype's value, writes it with a
    [calibration] table of provenance, and the written spec is a valid spec."""
    out = tmp_path / "fitted.toml"
    r = sehb(
        "fit", "--data", measured, "--step", "5000N", "--signal", "support_force",
        "--param", "stiffness.calliper_and_disc = 2 : 20 kN/mm", "--starts", "1", "-o", out, "--json",
    )  # fmt: skip
    assert r.code == 0, r.err
    doc = json.loads(r.out)
    entry = doc["parameters"]["stiffness.calliper_and_disc"]
    assert set(entry) >= {"value", "ci95", "initial", "identifiable"}
    assert entry["value"] == pytest.approx(load_spec().spec.stiffness.calliper_and_disc, rel=1e-3)
    assert doc["converged"] is True and "starts" in doc and "support_force" in doc["residual_rms"]
    written = tomllib.loads(out.read_text())
    assert written["calibration"]["data"][0]["file"] == str(measured)
    assert written["calibration"]["parameters"]["stiffness.calliper_and_disc"]["identifiable"]
    assert sehb("size", out).code in (0, 1)  # a valid spec (its sizing as the prototype's)


def test_cli_refuses_to_overwrite(sehb, measured, tmp_path):
    out = tmp_path / "fitted.toml"
    out.write_text("# mine\n")
    r = sehb("fit", "--data", measured, "--step", "5000N", "--param", "valve.damping", "-o", out)
    assert r.code == 2 and "exists" in r.err
    assert out.read_text() == "# mine\n"


@pytest.mark.parametrize(
    ("rows", "param", "fragment"),
    [
        (["t [s]", "0", "0.1"], "valve.damping", "no signal column"),
        (["t [s],support_force [N]", "0,0", "0.1,10", "0.05,20"], "valve.damping", "does not increase"),
        (["t [s],support_force [N]", "0,0", "0.1,nan", "0.2,20"], "valve.damping", "no NaN"),
        (["t [s],thrust [N]", "0,0", "0.1,10"], "valve.damping", "unknown signal 'thrust'"),
        (["t [s],support_force [furlong]", "0,0", "0.1,10"], "valve.damping", "unit [furlong]"),
        (["t [s],support_force [N]", "0,0", "0.1,10"], "valve.colour", "not a spec field"),
        (["t [s],support_force [N]", "0,0", "0.1,10"], "valve.damping = 2 : 1", "reversed"),
        (["t [s],support_force [N]", "-0.2,0", "-0.1,0"], "valve.damping", "shows no step"),
    ],
)
def test_bad_data_exit_2_in_one_line(sehb, tmp_path, rows, param, fragment):
    path = _csv(tmp_path / "data.csv", rows)
    r = sehb("fit", "--data", path, "--step", "5000N", "--param", param)
    assert r.code == 2, (r.out, r.err)
    lines = [line for line in r.err.splitlines() if line.startswith("error:")]
    assert len(lines) == 1 and fragment in lines[0], r.err
    assert "Traceback" not in r.err


@pytest.mark.parametrize(
    ("rows", "fragment"),
    [
        (["t [s],support_force [N]", "-0.2,0", "-0.1,10"], "before the step"),
        (["t [s],support_force [N]", "3.0,0", "3.1,10", "3.2,20"], "after the step at 0 s"),
    ],
)
def test_data_not_on_the_given_step_time_exit_2(sehb, tmp_path, rows, fragment):
    """A record that ends before the given step, or starts long after it (a clock from 3 s):
    refused with the reason, never fitted."""
    path = _csv(tmp_path / "data.csv", rows)
    r = sehb("fit", "--data", path, "--step", "5000N", "--step-at", "0 s", "--param", "valve.damping")
    assert r.code == 2 and fragment in r.err, r.err


@pytest.mark.parametrize(
    ("step", "fragment"),
    [
        ('force = "5000 N"\nduration = "-1 s"', "step.duration: '-1 s'; expected a time above 0"),
        ('force = "5000 N"\nduration = "100 s"', "events.toml: step.duration: '100 s'"),
        ('force = "-5000 N"', "events.toml: step.force: '-5000 N'; expected a force from 1"),
        ('force = "5 bar"', "events.toml: step.force: '5 bar' is a pressure"),
    ],
)
def test_a_step_in_an_events_file_is_named_as_written(sehb, write, step, fragment):
    """[step] duration and force are named as the file writes them (was: "--t-end: 0 s", an option
    fit does not have, and "--step"), and not prefixed with the spec the fit starts from."""
    path = write(f'[step]\n{step}\n[events]\ncontact = "60 ms +- 10 ms"\n', "events.toml")
    r = sehb("fit", "--data", path, "--param", "valve.nominal_flow")
    assert r.code == 2
    lines = r.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {path}: ") and fragment in lines[0], r.err
    assert "--t-end" not in r.err and "--step" not in r.err and "prototype" not in r.err


def test_an_event_beyond_the_longest_step_is_refused(sehb, write):
    """An event at 1e9 s after the step ran three starts to a cost of 5e21 and exit 1."""
    path = write('[step]\nforce = "5000 N"\n[events]\ncontact = "1e9 s +- 10 ms"\n', "events.toml")
    r = sehb("fit", "--data", path, "--param", "valve.nominal_flow")
    assert r.code == 2
    lines = r.err.strip().splitlines()
    assert lines == [
        f"error: {path}: events.contact: '1e9 s +- 10 ms' (1e+09 s after the step); expected a time up "
        "to 10 s, the longest step a fit simulates, such as '60 ms +- 10 ms'"
    ]


@pytest.mark.parametrize(
    ("limit", "fragment"),
    [
        ('overshoot = "<= -10 %"', "limits.overshoot: '<= -10 %' can never hold: overshoot is from 0 % up"),
        ('overshoot_braking = "<= -0.01 +- 1 %"', "overshoot_braking is from 0 % up"),
        ('final_deviation = "<= -1 %"', "final_deviation is from 0 % up"),
        ('tail_peak_to_peak = "<= -1 %"', "tail_peak_to_peak is from 0 % up"),
        ('valve_reopening = ">= 250 %"', "valve_reopening is from 0 to 200 %"),
    ],
)
def test_a_limit_its_metric_can_never_meet_is_refused(sehb, write, limit, fragment):
    """A limit below the least value of its metric (the overshoots are max(0, ...), the deviations
    and peak-to-peaks magnitudes) or above the largest (the valve's reopening spans at most the
    opening's -1 to 1) was accepted and missed at every parameter: one line, exit 2, before the fit."""
    path = write(
        f'[step]\nforce = "5000 N"\n[events]\ncontact = "60 ms +- 10 ms"\n[limits]\n{limit}\n', "ev.toml"
    )
    r = sehb("fit", "--data", path, "--param", "valve.nominal_flow")
    assert r.code == 2
    lines = r.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {path}: limits.") and fragment in lines[0], r.err


@pytest.mark.parametrize(
    "limit", ['overshoot = "<= 0 %"', 'valve_reopening = "<= 200 %"', 'valve_reopening = ">= 200 %"']
)
def test_a_limit_at_the_edge_of_its_metric_is_read(write, limit):
    """Both sides of the refusal: a limit its metric can just meet (an overshoot of 0) is kept."""
    path = write(f'[step]\nforce = "5000 N"\n[limits]\n{limit}\n', "ev.toml")
    (read,) = read_events(path).limits
    assert read.metric == limit.split()[0]


def test_the_ranges_of_the_limits_name_limit_metrics_and_hold_on_a_step(truth):
    """The ranges the refusal assumes name metrics a limit may bound, and hold on a step."""
    from sehb_cli.fit import LIMIT_METRICS
    from sehb_cli.fitdata import METRIC_RANGES

    metrics = truth[2].metrics
    for metric, (low, high, _) in METRIC_RANGES.items():
        assert metric in LIMIT_METRICS and low <= metrics[metric] <= high, metric


def test_bad_events_file_exit_2(sehb, write):
    path = write('[events]\ncontact = "60 ms"\n', "events.toml")
    r = sehb("fit", "--data", path, "--step", "5000N", "--param", "valve.damping")
    assert r.code == 2 and "no tolerance" in r.err


def test_cli_writes_the_figure_and_a_command_line_param_replaces_the_files(sehb, measured, tmp_path, write):
    """--plot writes the measured against the fitted signals; a --param of a field the data file's
    [fit] also lists replaces that entry (its bounds) instead of naming the field twice."""
    events = write(
        '[events]\ncontact = "60 ms +- 10 ms"\n'
        '[fit]\nparameters = ["stiffness.calliper_and_disc = 1 : 9 kN/mm"]\n',
        "events.toml",
    )
    png = tmp_path / "fit.png"
    r = sehb(
        "fit", "--data", measured, "--data", events, "--step", "5000N", "--signal", "support_force",
        "--param", "stiffness.calliper_and_disc = 2 : 20 kN/mm", "--starts", "1", "--plot", png, "--json",
    )  # fmt: skip
    assert r.code == 0, r.err
    doc = json.loads(r.out)
    assert list(doc["parameters"]) == ["stiffness.calliper_and_disc"]
    assert doc["parameters"]["stiffness.calliper_and_disc"]["bounds"] == pytest.approx([2e6, 20e6])
    assert png.exists() and png.stat().st_size > 10_000
