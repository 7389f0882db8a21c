"""sehb fit on bench data as a test rig writes them: the simulate --csv file as written, flow and
volume columns, headers in any case, columns not selected, malformed files and absurd values, a
byte-order mark; and bench cases built from a modified prototype (noise, a logger started early,
a sensor delay) that must either recover the truth or exit 1 saying why."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from sehb_cli.io import load_spec

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """The CSV that ``sehb simulate --csv`` writes for the prototype, as it writes it (10 kHz)."""
    import subprocess
    import sys

    path = tmp_path_factory.mktemp("bench") / "step.csv"
    proc = subprocess.run(
        [sys.executable, "-m", "sehb_cli", "simulate", "--step", "5000N", "--csv", str(path)],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    return path


def _table(path: Path) -> tuple[list[str], np.ndarray]:
    lines = path.read_text().splitlines()
    return lines[0].split(","), np.genfromtxt(path, delimiter=",", skip_header=1)


def _write(path: Path, header: list[str], rows: np.ndarray, every: int = 1) -> Path:
    text = [",".join(header)] + [",".join(f"{v:.9g}" for v in row) for row in rows[::every]]
    path.write_text("\n".join(text) + "\n", encoding="utf-8")
    return path


# --- the file as written ----------------------------------------------------------------------------


def test_the_simulate_csv_as_written_is_fitted(sehb, written):
    """Every column, with the m^3 and m^3/s units simulate writes and its column of NaN (the mu
    estimate without a schedule): read, fitted, the prototype's value returned."""
    r = sehb("fit", "--data", written, "--step", "5000N", "--param", "stiffness.calliper_and_disc",
             "--starts", "1", "--step-at", "0s", "--json")  # fmt: skip
    assert r.code == 0, r.err
    doc = json.loads(r.out)
    assert "hp_accumulator_volume" in doc["signals"] and "q_valve_in" in doc["signals"]
    assert "mu_estimate" not in doc["signals"]
    value = doc["parameters"]["stiffness.calliper_and_disc"]["value"]
    assert value == pytest.approx(load_spec().spec.stiffness.calliper_and_disc, rel=1e-3)


def test_a_flow_column_is_fitted(sehb, written):
    r = sehb("fit", "--data", written, "--step", "5000N", "--signal", "q_valve_in", "--step-at", "0s",
             "--param", "stiffness.calliper_and_disc", "--starts", "1", "--json")  # fmt: skip
    assert r.code == 0, r.err
    doc = json.loads(r.out)
    assert doc["signals"] == ["q_valve_in"]
    value = doc["parameters"]["stiffness.calliper_and_disc"]["value"]
    assert value == pytest.approx(load_spec().spec.stiffness.calliper_and_disc, rel=1e-3)


def test_headers_in_any_case_and_unselected_columns_are_read(tmp_path, written):
    """``T [s]``, ``Support_Force [kN]``, a BOM as spreadsheets write it, and a column that is
    no signal at all (text in its cells) that --signal does not select."""
    from sehb_cli.fitdata import read_series

    header, rows = _table(written)
    col = header.index("support_force [N]")
    lines = ["\ufeffT [s],Support_Force [kN],operator note"]
    lines += [f"{row[0]:.6g},{row[col] / 1e3:.9g},ok" for row in rows[::50]]
    path = tmp_path / "bench.csv"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    (series,) = read_series(path, 0.0, ["support_force"])
    assert series.signal == "support_force"
    assert series.values == pytest.approx(rows[::50, col], rel=1e-6, abs=1e-3)  # kN read as kN


@pytest.mark.parametrize(
    ("text", "args", "fragments"),
    [
        ('t [s],support_force [N]\n0,0\n0.1,"10\n0.2,20\n', (), ["row 3", "malformed CSV", "data.csv"]),
        ("t [s];support_force [N]\n0;0\n0.1;10\n0.2;20\n", (), ["semicolons", "comma-separated"]),
        ("t [s],support_force [N]\n0,0\n0.1,1e300\n0.2,-1e300\n", (), ["row 3", "1e300", "finite"]),
        ("t [s],support_force [N]\n0,0\n0.1,inf\n0.2,20\n", (), ["row 3", "finite"]),
        (
            "t [s],support_force [N],support_force [kN]\n0,0,0\n0.1,10,0.01\n0.2,20,0.02\n",
            (),
            ["support_force [N]", "support_force [kN]", "two columns"],
        ),
        ("t [s],support_force [N]\n0,0\n0.1,10\n0.2,20\n", ("--seed", "-1"), ["--seed", "-1"]),
        ("t [s],support_force [N]\n0,0\n0.1,10\n0.2,20\n", ("--signal", "thrust"), ["--signal thrust"]),
        ("t [s],p_bore [bar]\n0,0\n0.1,10\n0.2,20\n", ("--signal", "support_force"), ["no column for"]),
    ],
)
def test_bad_bench_files_exit_2_in_one_line(sehb, tmp_path, text, args, fragments):
    path = tmp_path / "data.csv"
    path.write_text(text, encoding="utf-8")
    r = sehb("fit", "--data", path, "--step", "5000N", "--param", "valve.damping", *args)
    assert r.code == 2, (r.out, r.err)
    lines = [line for line in r.err.splitlines() if line.startswith("error:")]
    assert len(lines) == 1, r.err
    for fragment in fragments:
        assert fragment in lines[0], r.err
    assert "Traceback" not in r.err


def test_signal_without_a_csv_is_refused(sehb):
    r = sehb("fit", "--data", ROOT / "examples" / "fig10-events.toml", "--signal", "support_force")
    assert r.code == 2 and "--signal" in r.err and "no CSV" in r.err


# --- the pieces: the lag, the noise, the residual test, the model's own null directions -------------


def test_the_first_order_lag_is_exact_on_a_ramp_and_a_step():
    """tau y' + y = u: a ramp u = t gives y = t - tau (1 - exp(-t / tau)), the exact solution
    (the discretisation is exact for inputs linear between samples)."""
    from sehb_cli.fit import first_order_lag

    t = np.linspace(0.0, 0.05, 501)
    tau = 5e-3
    y = first_order_lag(t, t.copy(), tau)
    assert y == pytest.approx(t - tau * (1 - np.exp(-t / tau)), abs=1e-12)
    step = np.where(t > 0, 1.0, 0.0)
    step[0] = 0.0
    y = first_order_lag(t, np.concatenate(([0.0], np.ones(500))), tau)
    # the first interval ramps 0 -> 1 over h; from there on the lag's step response, shifted
    assert y[-1] == pytest.approx(1 - np.exp(-(t[-1] - 0.5e-4) / tau), rel=1e-3)
    assert first_order_lag(t, step, 0.0) is step


def test_the_noise_is_estimated_from_a_high_pass_and_from_before_the_step():
    from sehb_cli.fit import Series, noise_level

    rng = np.random.default_rng(3)
    t = np.arange(-0.05, 0.6, 1e-3)
    smooth = 5000.0 * (1 - np.exp(-np.clip(t, 0, None) / 0.05))
    values = smooth + 40.0 * rng.standard_normal(len(t))
    sigma, source = noise_level(Series("support_force", t, values), 0.0)
    assert sigma == pytest.approx(40.0, rel=0.2) and "before the step" in source
    sigma, source = noise_level(Series("support_force", t, values), None)
    assert sigma == pytest.approx(40.0, rel=0.15) and "high-pass" in source
    assert noise_level(Series("support_force", t, values, noise=55.0), 0.0) == (55.0, "given (--noise)")


def test_the_residual_test_passes_noise_and_names_a_misfit():
    from sehb_cli.fit import residual_test

    rng = np.random.default_rng(4)
    t = np.arange(0.0, 0.6, 1e-3)
    noise = rng.standard_normal(len(t))
    assert residual_test(t, noise, 1.0, 1e-3)["passed"]
    bump = noise + 3.0 * np.exp(-(((t - 0.1) / 0.01) ** 2))  # a misfit at 100 ms, white elsewhere
    out = residual_test(t, bump, 1.0, 1e-3)
    assert not out["passed"]
    assert out["worst_window"][0] <= 0.1 <= out["worst_window"][1] + 0.03
    assert not residual_test(t, 1.6 * noise, 1.0, 1e-3)["passed"]  # too large for the noise


def test_the_model_names_values_that_enter_only_as_a_combination():
    """Q_N and dp_N enter the valve only as Q_N / sqrt(dp_N) ([PTMC07] Eq. 3): the model's own
    null direction is (1, 2) / sqrt(5) in their logs (and the pad's modulus and thickness, as E / h,
    (1, 1) / sqrt(2)); the stiffness and the disc's emissivity
    have none (the emissivity is in the model's vector, which a stop reads: that a step does not
    see it is the data's to say, by a Jacobian column of zeros)."""
    from sehb_cli.fit import Evaluator, FitData, Parameter, Series, structural_null

    spec = load_spec().spec
    data = FitData(5000.0, 0.1, series=(Series("support_force", np.array([0.0, 0.1]), np.zeros(2)),))
    names = ["valve.nominal_flow", "valve.nominal_pressure_drop", "thermal.emissivity",
             "stiffness.calliper_and_disc"]  # fmt: skip
    values = [spec.valve.nominal_flow, spec.valve.nominal_pressure_drop, spec.thermal.emissivity,
              spec.stiffness.calliper_and_disc]  # fmt: skip
    params = [Parameter(n, v, v / 2, min(v * 2, 1.0) if n == "thermal.emissivity" else v * 2)
              for n, v in zip(names, values, strict=True)]  # fmt: skip
    null = structural_null(Evaluator(spec, params, data, 1e-5).mapping(np.log(values)))
    assert len(null) == 1
    assert np.abs(null[0]) == pytest.approx(np.array([1, 2, 0, 0]) / 5**0.5, abs=1e-4)
    # the pad's lining enters as its stiffness E A / h: modulus and thickness by their ratio
    lining = {"pads.lining_modulus": spec.pads.lining_modulus, "pads.thickness": spec.pads.thickness}
    pads = [Parameter(n, v, v / 2, v * 2) for n, v in lining.items()]
    null = structural_null(Evaluator(spec, pads, data, 1e-5).mapping(np.log([p.initial for p in pads])))
    assert len(null) == 1 and np.abs(null[0]) == pytest.approx(np.array([1, 1]) / 2**0.5, abs=1e-4)


# --- bench cases: a brake unlike the spec, logged as a rig logs it ----------------------------------

TRUE_PRECHARGE = 1.6
"""The bench's HP precharge over the prototype's (the case of the issue that asked for these)."""


@pytest.fixture(scope="module")
def bench():
    """The step of a brake whose HP precharge is 1.6 times the prototype's, 0.45 s of it."""
    from sehb_cli.simulate import StepOptions, step_response
    from sehb_cli.sweep import _spec_with

    spec = load_spec().spec
    value = spec.accumulators.high_pressure_precharge * TRUE_PRECHARGE
    true = _spec_with(spec, ["accumulators.high_pressure_precharge"], [value])
    return value, step_response(true, StepOptions(step=5000.0, t_end=0.5))


def _bench_csv(
    path: Path, response, *, early=0.0, delay=0.0, seed=0, rate=1000.0, t_end=0.45, filtered=0.0
) -> Path:
    """support_force and p_bore as a logger writes them: every 1 / rate, 1 % noise of their range,
    the clock started ``early`` before the step, the force sensor ``delay`` late, each signal
    through an anti-alias lag ``filtered`` before it is sampled."""
    from sehb_cli.fit import first_order_lag
    from sehb_cli.model.brake import INDEX

    rng = np.random.default_rng(seed)
    t = np.arange(-early, t_end + 1e-12, 1.0 / rate)
    force = first_order_lag(response.t, response.signals["support_force"], filtered)
    force = np.interp(t - delay, response.t, force)
    bore = np.interp(
        t, response.t, first_order_lag(response.t, response.states[:, INDEX["p_bore"]], filtered)
    )
    rows = []
    for v in (force, bore):
        rows.append(v + 0.01 * np.ptp(v) * rng.standard_normal(len(v)))
    rows = np.column_stack([t + early, *rows])
    return _write(path, ["t [s]", "support_force [N]", "p_bore [Pa]"], rows)


def _fit_bench(sehb, path, *extra):
    r = sehb("fit", "--data", path, "--step", "5000N", "--param", "accumulators.high_pressure_precharge",
             "--starts", "1", "--json", *extra)  # fmt: skip
    return r, (json.loads(r.out) if r.out.strip().startswith("{") else None)


@pytest.mark.heavy(3)
def test_a_logger_started_7_ms_early_gets_its_step_time_found(sehb, bench, tmp_path):
    """No --step-at: the step time is fitted on the data's clock (7 ms), the value comes back
    inside its interval, the residuals are noise, exit 0."""
    value, response = bench
    r, doc = _fit_bench(sehb, _bench_csv(tmp_path / "early.csv", response, early=0.007))
    assert r.code == 0, r.err
    fitted = doc["parameters"]["accumulators.high_pressure_precharge"]
    assert fitted["ci95"][0] <= value <= fitted["ci95"][1], (fitted, value)
    step = doc["measurement"]["step_at"]
    assert step["ci95"][0] <= 0.007 <= step["ci95"][1] and step["ci95"][1] - step["ci95"][0] < 2e-3
    assert doc["explained"] and doc["step_at"]["fitted"]


@pytest.mark.heavy(4)
def test_a_sensor_delay_is_named_as_a_misfit_then_fitted(sehb, bench, tmp_path):
    """A force sensor 10 ms late: without --sensor the residuals are not noise, exit 1, the
    report names the signal, where the misfit sits and the delay; with --sensor the delay is
    fitted (10 ms within its interval) and the value comes back."""
    value, response = bench
    path = _bench_csv(tmp_path / "delay.csv", response, delay=0.010)
    text = sehb("fit", "--data", path, "--step", "5000N", "--param", "accumulators.high_pressure_precharge",
                "--starts", "1")  # fmt: skip
    assert text.code == 1
    said = " ".join(text.out.split())
    assert "the model does not explain the data (support_force" in said
    assert "--sensor 'support_force: delay, lag'" in said and "ms after the step" in said
    r, doc = _fit_bench(sehb, path, "--sensor", "support_force: delay")
    assert r.code == 0, r.out[-2000:]
    delay = doc["measurement"]["sensor.support_force.delay"]
    assert delay["ci95"][0] <= 0.010 <= delay["ci95"][1]
    fitted = doc["parameters"]["accumulators.high_pressure_precharge"]
    assert fitted["ci95"][0] <= value <= fitted["ci95"][1]


@pytest.mark.heavy(4)
def test_an_anti_alias_lag_left_out_is_found_by_the_lag_test(sehb, bench, tmp_path):
    """Each signal through a 2 ms lag before it is sampled at 1 kHz (a logger's filter) and no
    lag declared: the residuals look like noise, but the value would come out 1.7 % low, outside
    its +-0.5 % interval (measured, seed 1). The sensor-lag test fits one lag common to the
    sensors, finds about 2 ms at a likelihood ratio far beyond its limit, and the fit exits 1
    saying so."""
    import re

    _, response = bench
    path = _bench_csv(tmp_path / "filtered.csv", response, seed=1, filtered=0.002)
    r = sehb("fit", "--data", path, "--step", "5000N", "--param", "accumulators.high_pressure_precharge",
             "--starts", "1")  # fmt: skip
    assert r.code == 1, r.out
    said = " ".join(r.out.split())
    assert "the model does not explain the data (a sensor lag left out)" in said, said[-1500:]
    found = re.search(r"with a lag of ([\d.]+) ms on support_force, p_bore the likelihood", said)
    assert found and 1.5 < float(found.group(1)) < 2.5, said[-1500:]
    ratio, limit = re.search(r"likelihood ratio is ([\d.]+) against ([\d.]+)", said).groups()
    assert float(ratio) > 3 * float(limit)


@pytest.mark.heavy(3)
def test_a_value_not_determined_exits_1_and_is_never_written(sehb, written, tmp_path):
    """The disc's emissivity does not act on a step: named, exit 1; with --allow-undetermined
    exit 0, and -o keeps the spec's value and lists it under [calibration] as not determined.
    A CSV fit has no targets: the verdict speaks of the residuals, not of targets met."""
    import tomllib

    args = ["fit", "--data", written, "--step", "5000N", "--signal", "support_force", "--step-at",
            "0s", "--param", "stiffness.calliper_and_disc", "--param", "thermal.emissivity",
            "--starts", "1"]  # fmt: skip
    r = sehb(*args)
    assert r.code == 1, r.out
    said = " ".join(r.out.split())
    assert "not determined: thermal.emissivity" in said and "every target met" not in said
    out = tmp_path / "fitted.toml"
    r = sehb(*args, "--allow-undetermined", "-o", out)
    assert r.code == 0, r.out
    said = " ".join(r.out.split())
    assert "the residuals are noise" in said and "every target met" not in said
    doc = tomllib.loads(out.read_text())
    spec = load_spec().spec
    assert float(doc["thermal"]["emissivity"]) == pytest.approx(spec.thermal.emissivity)
    assert doc["calibration"]["not_determined"] == ["thermal.emissivity"]
    assert doc["calibration"]["parameters"]["thermal.emissivity"]["identifiable"] is False


def test_an_events_fit_without_residual_freedom_calls_its_interval_a_sensitivity(sehb, write):
    """One event, one value: no residual degree of freedom; the interval is how far the value
    moves when the event moves by its tolerance, and says so in the JSON and the text."""
    path = write('[step]\nforce = "5000 N"\n[events]\ncontact = "60 ms +- 10 ms"\n', "events.toml")
    args = ["fit", "--data", path, "--param", "valve.nominal_flow", "--starts", "1"]
    r = sehb(*args, "--json")
    assert r.code == 0, r.err
    doc = json.loads(r.out)
    assert doc["interval"] == "sensitivity to the events' tolerances" and doc["residual_dof"] == 0
    assert doc["parameters"]["valve.nominal_flow"]["interval"] == doc["interval"]
    assert "sensitivity to the events' tolerances" in " ".join(sehb(*args).out.split())


# --- the bench study (slow): two values, many noise seeds, every case of the issue -----------------

STUDY = {"accumulators.high_pressure_precharge": 1.6, "pads.lining_modulus": 1.5}
"""The bench's truth over the prototype: HP precharge x 1.6, pad modulus x 1.5."""


@pytest.fixture(scope="module")
def study():
    from sehb_cli.simulate import StepOptions, step_response
    from sehb_cli.sweep import _spec_with

    spec = load_spec().spec
    known = {
        name: getattr(getattr(spec, name.split(".")[0]), name.split(".")[1]) * factor
        for name, factor in STUDY.items()
    }
    true = _spec_with(spec, list(known), list(known.values()))
    return spec, known, step_response(true, StepOptions(step=5000.0, t_end=0.7))


def _study_data(response, *, seed, rate=1000.0, early=0.0, clock=0.0, delay=0.0, lag=0.0, filtered=0.0):
    """support_force, p_bore, p_hp as a logger writes them (1 % noise of their range), on a clock
    that starts ``early`` before the step and reads ``clock`` at the logger's start, each through
    an anti-alias lag ``filtered`` before it is sampled (point samples where 0)."""
    from sehb_cli.fit import FitData, Series, first_order_lag
    from sehb_cli.model.brake import INDEX

    rng = np.random.default_rng(seed)
    t = np.arange(-early, 0.6 + 1e-12, 1.0 / rate)
    series = []
    for name in ("support_force", "p_bore", "p_hp"):
        y = response.signals[name] if name in response.signals else response.states[:, INDEX[name]]
        if name == "support_force":
            y = np.interp(response.t - delay, response.t, first_order_lag(response.t, y, lag))
        v = np.interp(t, response.t, first_order_lag(response.t, y, filtered))
        series.append(Series(name, t + early + clock, v + 0.01 * np.ptp(v) * rng.standard_normal(len(v))))
    return series, FitData


def _study_fit(study, *, sensors=(), declared=True, **case):
    """The fit of the study's case as the CLI runs it (three starts, the step time fitted); the
    support force's delay and lag fitted where ``sensors``; an anti-alias lag ``filtered`` declared
    unless ``declared`` is false."""
    from sehb_cli.fit import Sensor, fit
    from sehb_cli.fitdata import parse_parameter

    spec, known, response = study
    series, FitData = _study_data(response, **case)
    fitted = tuple(Sensor("support_force", delay=True, lag=True) for _ in sensors)
    # a coarse record's anti-alias lag is declared (0 for point samples), a fine one's where it has one
    coarse = case.get("rate", 1000.0) < 1000.0
    lag = case.get("filtered", 0.0)
    declared = tuple(Sensor(s.signal, known_lag=lag) for s in series if declared and (lag or coarse))
    data = FitData(5000.0, 0.6, series=tuple(series), auto_step=True, sensors=fitted + declared)
    result = fit(spec, [parse_parameter(name, spec) for name in known], data, starts=3)
    covered = all(p.ci95[0] <= known[p.name] <= p.ci95[1] for p in result.parameters if p.kind == "spec")
    return result, covered


@pytest.mark.slow
def test_intervals_cover_the_truth_over_20_noise_seeds(study):
    """The issue's measure: a clean 1 kHz case over 20 noise seeds, the intervals of both values
    cover the truth in 18 to 20 runs, and every fit passes the test of its residuals."""
    outcomes = [_study_fit(study, seed=seed) for seed in range(20)]
    assert sum(covered for _, covered in outcomes) >= 18, [
        {p.name: (p.value, p.ci95) for p in r.parameters} for r, _ in outcomes
    ]
    assert sum(r.explained for r, _ in outcomes) >= 19


@pytest.mark.slow
@pytest.mark.parametrize(
    "case",
    [
        {"early": 0.007},
        {"clock": 3.0},
        {"delay": 0.010},
        {"lag": 0.005},
        {"filtered": 0.002, "declared": False},
        {"rate": 200.0},
        {"rate": 200.0, "filtered": 0.002},
        {"rate": 200.0, "filtered": 0.002, "declared": False},
    ],
    ids=[
        "early-7ms",
        "clock-3s",
        "delay-10ms",
        "lag-5ms",
        "aa-2ms-undeclared",
        "200Hz",
        "200Hz-aa",
        "200Hz-aa-undeclared",
    ],  # fmt: skip
)
def test_no_bench_case_passes_with_the_truth_outside_its_interval(study, case):
    """Each bench case of the issue either recovers the values (the step time, the delay or the
    lag fitted) or fails, saying why. A 95 % interval on each of two values misses the truth in
    one run of ten to twenty by its level, so of these seeds at most one may pass with a truth
    outside (measured: seed 1 with the logger early or the clock from 3 s, at the interval's
    edge; the truth's likelihood ratio 4.5 against 3.84)."""
    misses = []
    for seed in (0, 2, 5) if "rate" in case else (0, 1, 2):
        result, covered = _study_fit(study, seed=seed, **case)
        if result.passed and not covered:
            misses.append({p.name: (p.value, p.ci95) for p in result.parameters})
        if "early" in case or "clock" in case:
            assert result.passed, (result.notices, result.residual_test)
        elif "delay" in case or "lag" in case:  # an unfitted delay or lag: the residuals are not noise
            assert not result.explained
        elif "declared" in case and "rate" not in case:  # an anti-alias lag left out: the lag test
            assert not result.lag_test["passed"] and not result.explained, result.lag_test
            assert 1e-3 < result.lag_test["lag"] < 3e-3, result.lag_test
        elif "declared" in case:  # coarse, the filter not declared: never passed
            assert not result.passed and result.data.coarse_lags == ("support_force", "p_bore", "p_hp")
    assert len(misses) <= 1, misses


@pytest.mark.slow
@pytest.mark.parametrize("case", [{"delay": 0.010}, {"lag": 0.005}], ids=["delay-10ms", "lag-5ms"])
def test_a_fitted_sensor_covers_at_its_level_over_10_seeds(study, case):
    """The force sensor 10 ms late or through a 5 ms lag, its delay and lag fitted: every fit
    passes, and the intervals of both values hold the truth at their level. Each misses one run
    in twenty, the pair up to one in ten; four misses or more of ten have a chance of 1.3 % at
    that rate, so at least seven of ten must cover (measured: 9 of 10 with the delay, the miss
    seed 0's pad at a likelihood ratio of 5.0 against 3.84 with the others fitted again)."""
    outcomes = [_study_fit(study, seed=seed, sensors=("support_force",), **case) for seed in range(10)]
    assert sum(covered for _, covered in outcomes) >= 7, [
        {p.name: (p.value, p.ci95) for p in r.parameters} for r, _ in outcomes
    ]
    assert all(r.passed for r, _ in outcomes), [(r.notices, r.residual_test) for r, _ in outcomes]


# --- coarse logging, several minima, intervals from the profile ---------------------------------


@pytest.mark.heavy(2)
def test_a_coarse_record_without_its_anti_alias_lag_declared_is_not_passed(sehb, bench, tmp_path):
    """Logged at 200 Hz and no anti-alias lag declared: a 2 ms filter left out moves the values by
    10 to 20 % with residuals like noise, so the fit fits each signal's lag to show it and exits 1
    asking for the logger's filter (or 'lag = 0 ms' for point samples)."""
    _, response = bench
    path = _bench_csv(tmp_path / "coarse.csv", response, seed=1, rate=200.0, t_end=0.3, filtered=0.002)
    text = sehb("fit", "--data", path, "--step", "5000N", "--param", "accumulators.high_pressure_precharge",
                "--starts", "1")  # fmt: skip
    assert text.code == 1, text.err
    said = " ".join(text.out.split())
    assert "sensor.support_force.lag" in said and "sensor.p_bore.lag" in said  # fitted, shown
    assert "no anti-alias lag declared for support_force, p_bore" in said, said[-1500:]
    assert "--sensor 'support_force: lag = 2 ms'" in said and "'lag = 0 ms' for point samples" in said


@pytest.mark.heavy(2)
def test_200_hz_point_samples_exit_1_naming_the_minima(sehb, bench, tmp_path):
    """Logged at 200 Hz without an anti-alias filter, the ringing at the block falls between the
    samples or on one: the cost has minima side by side along the valley, and the local fit from
    the spec's value (0.625 of the truth) ends short of the truth (seed 1: at 0.64 of it). The
    fit must not pass it: either the truth is inside the interval, or it exits 1 saying why
    (several minima, the value not determined; or residuals that are not noise)."""
    value, response = bench
    path = _bench_csv(tmp_path / "coarse.csv", response, seed=1, rate=200.0)
    points = ("--sensor", "support_force: lag = 0 ms", "--sensor", "p_bore: lag = 0 ms")
    r, doc = _fit_bench(sehb, path, *points)
    fitted = doc["parameters"]["accumulators.high_pressure_precharge"]
    if r.code == 0:
        assert fitted["ci95"][0] <= value <= fitted["ci95"][1], fitted
        return
    assert r.code == 1, r.err
    if fitted["identifiable"]:
        assert not doc["explained"], doc["residual_test"]
        text = sehb("fit", "--data", path, "--step", "5000N", "--param",
                    "accumulators.high_pressure_precharge", "--starts", "1", *points)  # fmt: skip
        assert "the model does not explain the data" in " ".join(text.out.split())
    else:
        assert "several minima of equal cost" in fitted["reason"]
        assert any("valleys apart, not determined" in n for n in doc["notices"]), doc["notices"]


def test_a_declared_sensor_lag_is_read_and_absurd_ones_refused(sehb, tmp_path):
    """``--sensor 'X: lag = 2 ms'`` declares a known lag (a logger's anti-alias filter), not fitted;
    a negative or absurd one is refused, exit 2, naming the option."""
    from sehb_cli.fitdata import parse_sensor

    sensor = parse_sensor("P_HP: lag = 2 ms, delay")
    assert (sensor.signal, sensor.known_lag, sensor.lag, sensor.delay) == ("p_hp", 0.002, False, True)
    assert sensor.known_delay is None
    path = tmp_path / "data.csv"
    path.write_text("t [s],p_hp [bar]\n0,0\n0.1,10\n0.2,20\n", encoding="utf-8")
    for text in ("p_hp: lag = -1 ms", "p_hp: lag = 5 s", "p_hp: lag, lag", "p_hp: lag = 2 kg"):
        r = sehb("fit", "--data", path, "--step", "5000N", "--param", "valve.damping", "--sensor", text)
        assert r.code == 2 and "--sensor" in r.err and "Traceback" not in r.err, (text, r.err)


def test_the_profile_reads_each_side_and_finds_another_valley():
    """The edge of a profile at the likelihood-ratio level: exact on a quadratic, each side its
    own; a dip beyond the edge (another valley) is found, a slope is not."""
    from sehb_cli.fit import ValueProfile, _edge

    moves = [0.1, 0.2, 0.3, 0.4]
    assert _edge(moves, [0.5 * (m / 0.1) ** 2 for m in moves], 2.0) == pytest.approx(0.2)
    assert _edge(moves, [0.5 * (m / 0.05) ** 2 for m in moves], 2.0) == pytest.approx(0.1)
    assert _edge(moves, [0.0] * 4, 2.0) == math.inf
    assert _edge(moves, [0.1, 0.2, 0.3, 0.5], 2.0) == pytest.approx(2**0.5 * 0.4 / 0.5**0.5)
    points = [np.full(2, m) for m in moves]
    profile = ValueProfile(0, {1.0: moves, -1.0: moves}, {1.0: [1.0, 9.0, 0.5, 4.0], -1.0: [1, 4, 9, 16]},
                           {1.0: points, -1.0: points}, {1.0: [p for p in points], -1.0: points},
                           {1.0: 0.15, -1.0: 0.14})  # fmt: skip
    dips = profile.dips(2.0)
    assert len(dips) == 1 and dips[0][0] == 0.5 and dips[0][1] is points[2]


def test_the_rms_limit_allows_for_a_noise_estimate_from_few_samples():
    """A standard deviation from n normal samples is uncertain by 1 / sqrt(2 (n - 1)): the limit
    of the RMS test allows it two of those low (20 samples: 2.2; many: 1.5), so that a right
    model with 100 ms of rest logged at 200 Hz is not refused at 1.51."""
    from sehb_cli.fit import RATIO_LIMIT, ratio_limit, residual_test

    assert ratio_limit(0) == RATIO_LIMIT
    assert ratio_limit(20) == pytest.approx(1.5 / (1 - 2 / 38**0.5), rel=1e-12)
    assert ratio_limit(20) == pytest.approx(2.22, abs=0.01) and ratio_limit(10**6) == pytest.approx(
        1.5, abs=0.01
    )
    rng = np.random.default_rng(5)
    t = np.arange(0.0, 0.6, 5e-3)
    e = rng.standard_normal(len(t))
    scaled = e * 1.51 / np.sqrt(np.mean(e**2))  # white, 1.51 times the noise
    assert not residual_test(t, scaled, 1.0, 1e-6)["passed"]
    assert residual_test(t, scaled, 1.0, 1e-6, ratio_limit(20))["passed"]


def test_a_spec_written_with_a_combination_kept_at_its_start_is_named():
    """-o keeps both members of a determined combination at their start values; where that
    combination is not the fitted one, the written spec does not reproduce the data, and the
    notice says by how much."""
    from types import SimpleNamespace

    from sehb_cli.fit import written_combinations

    members = [SimpleNamespace(name="valve.nominal_flow", initial=1.0e-4),
               SimpleNamespace(name="valve.nominal_pressure_drop", initial=4.0e6)]  # fmt: skip
    combo = {"parameters": ["valve.nominal_flow", "valve.nominal_pressure_drop"], "exponents": [1.0, -0.5]}
    fitted = SimpleNamespace(parameters=members, combinations=[{**combo, "value": 1.0e-4 / 2e3 * 1.25}])
    (said,) = written_combinations(fitted)
    assert "-20.0% from the fitted one" in said and "does not reproduce the data" in said
    same = SimpleNamespace(parameters=members, combinations=[{**combo, "value": 1.0e-4 / 2e3}])
    assert written_combinations(same) == []


def test_many_fitted_quantities_list_their_strongest_correlations():
    """More than four fitted quantities do not fit a matrix in 80 columns: the pairs of |r| 0.5
    or more are listed, strongest first."""
    from types import SimpleNamespace

    from sehb_cli.views.fit import _correlated_pairs

    names = ["a", "b", "c", "d", "e"]
    c = np.eye(5)
    c[1, 0] = c[0, 1] = -0.9
    c[4, 2] = c[2, 4] = 0.6
    c[3, 1] = c[1, 3] = 0.3
    result = SimpleNamespace(parameters=[SimpleNamespace(name=n) for n in names], correlation=c)
    lines = _correlated_pairs(result).plain.splitlines()
    assert lines[1:] == ["  -0.90  b with a", "  +0.60  e with c"]


def test_a_sensor_delay_traded_against_its_lag_is_named_with_what_to_do():
    """A direction the data do not see that is a sensor's delay against its lag (the delay at
    its bound 0, the lag 5 ms): the values it leaves not determined say so and to fit one of
    the two; a direction of other values keeps the general reason."""
    from sehb_cli.fit import ParameterResult, _traded_sensors

    names = ["pads.lining_modulus", "step_at", "sensor.support_force.delay", "sensor.support_force.lag"]
    blind = "the data do not see it (a direction of J without gain; the cost is flat along it)"
    results = [ParameterResult(name=n, value=1.0, ci95=(0.0, 2.0), initial=1.0, lower=0.0, upper=2.0,
                               unit="s", identifiable=False, reason=blind) for n in names]  # fmt: skip
    traded = _traded_sensors(results, np.array([[-0.012, 0.01, 0.657, -0.754]]), names)
    assert all("do not tell support_force's sensor delay from its lag" in r.reason for r in traded)
    assert all("--sensor 'support_force: lag'" in r.reason for r in traded)
    other = _traded_sensors(results, np.array([[0.7, 0.7, 0.1, 0.1]]), names)
    assert [r.reason for r in other] == [blind] * 4
