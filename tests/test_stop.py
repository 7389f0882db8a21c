"""`sehb stop`: the brake coupled to the vehicle, against closed forms and the step response."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from conftest import ROOT

from sehb_cli import simulate, stop
from sehb_cli.errors import ExitCode, ValidityError
from sehb_cli.io import load_spec
from sehb_cli.physics.brake import GRAVITY
from sehb_cli.sizing import resolve

METRO = ROOT / "configs" / "metro-car.toml"
LEAK_FREE_PROTOTYPE = (
    (ROOT / "configs" / "ifas-prototype.toml")
    .read_text(encoding="utf-8")
    .replace('leakage = "0.0015 l/(min*bar)"', "leakage = 0")
)
"""The prototype with a leak-free control valve (its own spool valve's leakage drains the chamber)."""
SPEED = 40 / 3.6  # a shorter stop than from max speed: the same physics in a third of the time


@pytest.fixture(scope="module")
def metro():
    spec = load_spec(METRO).spec
    setup = stop.setup(spec, stop.StopOptions(speed=SPEED))
    return spec, setup, stop.run(setup)


def test_energy_per_disc_is_kinetic_plus_gradient(metro):
    """Energy balance of one disc: E = k_r m v0^2 / 2 + m g s x (to v_stop), from the integrated
    dE/dt = F_brake v_slide, which knows nothing of the vehicle equation it must balance."""
    _, s, run = metro
    m, v = s.vehicle, run.metrics
    x_stop = float(np.interp(v["stopping_time"], run.t, run.distance))
    expected = 0.5 * m.rotary_inertia_factor * m.mass_per_disc * (SPEED**2 - stop.STOP_SPEED**2)
    expected += m.mass_per_disc * GRAVITY * m.slope * x_stop
    assert v["energy_per_disc"] == pytest.approx(expected, rel=2e-3)


def test_supporting_piston_force_balance(metro):
    """Over the stop, the friction force / i_L is the measured force plus what the measurement leaves
    out (seal friction, centring springs, end stops); the piston's mean acceleration is nil."""
    _, s, run = metro
    m = run.metrics
    carried = m["support_force_mean"] + m["support_seal_force_mean"] + m["support_spring_force_mean"]
    carried += m["support_stop_force_mean"]
    assert m["friction_force_mean"] / s.spec.calliper.ratio == pytest.approx(carried, abs=2.0)
    # on the metro car the centring springs carry most of the difference (the piston sits off centre);
    # the seal holds a part too (stuck, or sliding slowly with its Coulomb force)
    assert m["support_spring_force_mean"] > 2 * abs(m["support_seal_force_mean"])


def test_force_build_up_matches_the_step_response(metro):
    """t_a of the stop (10 % of the friction force) equals the 10 % crossing of the same reference
    stepped in `simulate`: two engines, one brake."""
    spec, s, run = metro
    step = simulate.step_response(
        spec, simulate.StepOptions(step=s.reference, speed=SPEED, t_end=0.4, friction="constant")
    )
    friction = step.signals["friction_force"]
    t10 = float(np.interp(0.1 * s.friction_target, np.maximum.accumulate(friction), step.t))
    assert run.metrics["delay_time_t_a"] == pytest.approx(t10, abs=3e-3)
    assert 0 < run.metrics["equivalent_response_time"] < spec.requirements.response_time


def test_delay_shifts_the_build_up_and_adds_the_coast(metro):
    spec, s, run = metro
    delayed = stop.run(stop.setup(spec, stop.StopOptions(speed=SPEED, delay=0.3)))
    d, m = delayed.metrics, run.metrics
    assert d["delay_time_t_a"] - m["delay_time_t_a"] == pytest.approx(0.3, abs=2e-3)
    acc = GRAVITY * s.vehicle.slope / s.vehicle.rotary_inertia_factor  # gradient, brake released
    coast = SPEED * 0.3 + 0.5 * acc * 0.3**2
    v1 = SPEED + acc * 0.3
    # the coast adds its own distance and, from the higher speed it leaves, (v1^2 - v0^2) / (2 d)
    extra = coast + (v1**2 - SPEED**2) / (2 * m["mean_deceleration"])
    assert d["stopping_distance"] - m["stopping_distance"] == pytest.approx(extra, abs=0.1)


def test_conventional_calliper_holds_the_design_deceleration_at_mu_min(metro):
    """Closed form: with F_N set for mu_min, F_brake = (mu / mu_min) F_target after the build-up,
    so k_r d = (mu / mu_min) (k_r d_design + g s) - g s."""
    spec, s, run = metro
    k_r, slope = s.vehicle.rotary_inertia_factor, s.vehicle.slope
    build_up = stop.build_up(run, s.reference)
    for mu in (0.3, 0.45):
        conv = stop.conventional(s, build_up, mu)
        expected = (
            (mu / spec.friction.mu_min) * (k_r * s.deceleration + GRAVITY * slope) - GRAVITY * slope
        ) / k_r
        # the mean runs from 90 % of the build-up on: its last 10 % (tens of ms of a 12 s stop) weighs
        # well below 0.1 %
        assert conv["mean_deceleration"] == pytest.approx(expected, rel=1e-3)
        assert conv["mean_deceleration"] < expected


def test_sehb_distance_holds_over_mu_the_conventional_does_not(monkeypatch):
    spec = load_spec(METRO).spec
    runs = []
    original = stop.run
    monkeypatch.setattr(stop, "run", lambda s, *a: runs.append(s.params.mu) or original(s, *a))
    result = stop.stop(spec, stop.StopOptions(speed=SPEED), jobs=1)
    assert [c.mu for c in result.cases] == [0.3, 0.375, 0.45]
    # the verdict over the friction range reuses the comparison's stops: none simulated twice
    assert sorted(runs) == [0.3, 0.375, 0.45]
    assert [c.mu for c in result.friction_range] == [0.3, 0.45]
    (at_max,) = [c for c in result.friction_range if c.mu == 0.45]
    assert at_max.metrics["stopping_distance"] == result.cases[2].sehb["stopping_distance"]
    monkeypatch.undo()
    pooled = stop.stop(spec, stop.StopOptions(speed=SPEED), jobs=2)  # the cases in processes
    assert [c.to_dict() for c in pooled.friction_range] == [c.to_dict() for c in result.friction_range]
    assert result.spread("sehb") < 0.01
    assert result.spread("conventional") > 0.3
    conv = [c.conventional["stopping_distance"] for c in result.cases]
    assert conv == sorted(conv, reverse=True)  # more friction, shorter stop
    assert "stopping distance not checked" in " ".join(result.notices)  # not from max speed


def test_batch_of_stops_matches_single_stops(metro):
    spec, s, run = metro
    other = dataclasses.replace(s, params=dataclasses.replace(s.params, mu=0.45))
    batch = stop.run_batch([s, other], stop.DEFAULT_RTOL)
    single = stop.run(other)
    for got, want in ((batch[0], run.metrics), (batch[1], single.metrics)):
        assert got["stopping_distance"] == pytest.approx(want["stopping_distance"], abs=0.3)
        assert got["equivalent_response_time"] == pytest.approx(want["equivalent_response_time"], abs=3e-3)
        assert got["energy_per_disc"] == pytest.approx(want["energy_per_disc"], rel=2e-3)


@pytest.mark.parametrize(
    ("options", "message"),
    [
        (stop.StopOptions(speed=0.01), "--speed"),
        (stop.StopOptions(delay=-1.0), "--delay"),
        (stop.StopOptions(mu=1.5), "--mu"),
        (stop.StopOptions(rtol=2.0), "--rtol"),
    ],
)
def test_bad_options_are_refused(options, message):
    with pytest.raises(ValidityError, match=message):
        options.validate()


def test_cli_stop_files_and_errors(sehb, tmp_path):
    csv, png = tmp_path / "stop.csv", tmp_path / "stop.png"
    # at mu_min: the stop at mu_max fails its pressure peak (test_stop_verdict_is_the_worse_of_...)
    args = ("--speed", "40 km/h", "--mu", "0.3", "--no-compare", "--json", "--csv", csv, "--plot", png)
    run = sehb("stop", METRO, *args)
    assert run.code == ExitCode.OK, run.err
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    doc = json.loads(run.out)
    assert doc["passed"] and doc["comparison"]["cases"] == []
    assert {c["name"] for c in doc["checks"]} >= {"response_time", "adhesion"}
    header = csv.read_text().splitlines()[0]
    assert header.startswith("t [s],") and "speed [m/s]" in header and "energy [J]" in header
    again = sehb("stop", METRO, "--speed", "40 km/h", "--csv", csv)
    assert again.code == ExitCode.BAD_INPUT and "--force" in again.err


@pytest.mark.parametrize(
    ("args", "field"),
    [
        (("--delay", "-1 s"), "--delay"),
        (("--delay", "3 m"), "--delay"),
        (("--friction", "wet"), "--friction"),
        (("--speed", "0 km/h"), "--speed"),
        (("--direction", "up"), "--direction"),
    ],
)
def test_cli_stop_bad_options(args, field):
    from typer.testing import CliRunner

    from sehb_cli.cli import app

    result = CliRunner().invoke(app, ["stop", str(METRO), *args])
    assert result.exit_code == ExitCode.BAD_INPUT, result.output
    assert field in result.output and result.exception is None or isinstance(result.exception, SystemExit)


def test_prototype_stops_within_the_requirement_with_a_leak_free_valve(sehb, tmp_path):
    """[PTMC07] Sec. 4: 500 m from 120 km/h; the derived response time against the 0.8 s assumed:
    met with a leak-free control valve (the prototype's own, a spool valve, fails: test_hold.py)."""
    spec = tmp_path / "leak-free.toml"
    spec.write_text(LEAK_FREE_PROTOTYPE, encoding="utf-8")
    run = sehb("stop", spec, "--no-compare", "--json", "--rtol", "3e-4", timeout=300)  # 0.07 m from 1e-4
    assert run.code == ExitCode.OK, run.err
    doc = json.loads(run.out)
    m = doc["metrics"]
    assert m["stopped"] and m["stopping_distance"] < 500.0
    assert m["equivalent_response_time"] < 0.8
    # the energy per disc is the sizing's kinetic energy plus the gradient share (NOTES 1: 2.08 MJ)
    assert m["energy_per_disc"] > 2.08e6
    assert m["peak_support_stop_force"] < 1.0 and m["stroke_reserve"] > 0


@pytest.mark.slow
def test_prototype_comparison_over_mu(sehb, write):
    """The leak-free prototype (with its spool valve's leakage it does not stop at all): the SEHB's
    distance holds over mu, the conventional calliper's moves with it."""
    from sehb_cli.io import prototype_text

    text = prototype_text()
    text = text.replace(text[text.index("\nleakage = ") :].split("\n", 2)[1], 'leakage = "0 l/(min*bar)"', 1)
    run = sehb("stop", write(text), "--json", timeout=600)
    assert run.code == ExitCode.OK, run.err
    comparison = json.loads(run.out)["comparison"]
    assert comparison["conventional_distance_spread"] > 0.3
    assert comparison["sehb_distance_spread"] < 0.05


def test_reference_is_the_sizing_support_force():
    spec, _ = resolve(load_spec().spec)
    s = stop.setup(spec, stop.StopOptions())
    assert s.reference == pytest.approx(6073.0, abs=0.5)  # paper: F_Sup = 6073 N (NOTES 1)


def test_csv_of_a_stop_names_the_unit_of_every_column(sehb, tmp_path):
    """Every column of a stop's CSV has its SI unit, the disc's cells in K (model/columns.py)."""
    path = tmp_path / "stop.csv"
    run = sehb("stop", "configs/metro-car.toml", "--no-compare", "--csv", path, cwd=ROOT)
    assert run.code in (0, 1), run.err
    header = path.read_text().splitlines()[0].split(",")
    cells = [h for h in header if h.startswith("disc_temperature_")]
    assert cells and all(h.endswith("[K]") for h in cells)
    assert "speed [m/s]" in header and "t [s]" in header and "support_force [N]" in header


def test_stop_verdict_is_the_worse_of_the_friction_range_ends(sehb):
    """The metro car's stop passes at mu_min and fails at mu_max (the build-up's pressure peak when
    the HP accumulator goes on block): the verdict fails and names mu 0.45; its metrics stay
    mu_min's; pinned to one --mu, only that mu is checked."""
    run = sehb("stop", METRO, "--no-compare", "--json")
    assert run.code == ExitCode.CHECK_FAILED, run.err
    doc = json.loads(run.out)
    checks = {c["name"]: c for c in doc["checks"]}
    cases = {c["case"]: c for c in doc["friction_range"]["cases"]}
    assert list(cases) == ["mu 0.3", "mu 0.45"] and cases["mu 0.3"]["passed"]
    assert not cases["mu 0.45"]["passed"] and not doc["passed"]
    peak = checks["peak_pressure"]
    assert not peak["passed"] and peak["case"] == "mu 0.45" and "at mu 0.45" in peak["description"]
    assert peak["value"] == cases["mu 0.45"]["metrics"]["peak_support_pressure"] > 1e7  # 117.8 bar
    assert doc["metrics"] == cases["mu 0.3"]["metrics"]  # the existing keys: the mu_min stop's
    assert doc["metrics"]["peak_support_pressure"] < 1e7  # 97.8 bar
    assert checks["stopping_distance"]["case"] == "mu 0.3"  # less self-energisation, longer stop
    text = sehb("stop", METRO, "--no-compare")
    assert text.code == ExitCode.CHECK_FAILED
    flat = " ".join(text.out.split())
    assert "(checked at mu 0.3, mu 0.45)" in flat and "mu 0.45: 1 of 8 fail (peak_pressure)" in flat
    pinned = sehb("stop", METRO, "--mu", "0.3", "--no-compare", "--json")
    assert pinned.code == ExitCode.OK, pinned.err
    doc = json.loads(pinned.out)
    assert doc["friction_range"]["cases"] == [] and all(c["case"] == "" for c in doc["checks"])


def test_state_dependent_verdict_takes_the_model_and_both_ends():
    """With the state-dependent model the main stop is the model's, beside constant mu_min and mu_max."""
    spec = load_spec().spec
    assert stop.range_cases(spec, stop.StopOptions()) == [
        ("state-dependent", None),
        ("mu 0.3", 0.3),
        ("mu 0.45", 0.45),
    ]
    assert stop.range_cases(spec, stop.StopOptions(friction="state-dependent")) == []
    assert stop.range_cases(spec, stop.StopOptions(mu=0.4, friction="constant")) == []


def test_worst_checks_take_the_least_margin_and_name_its_case():
    from sehb_cli.sizing import Check

    low = stop.RangeCase("mu 0.3", 0.3, {}, [Check.of("a", 1.0, "<=", 2.0, "m", "A", "s")])
    high = stop.RangeCase("mu 0.45", 0.45, {}, [Check.of("a", 3.0, "<=", 2.0, "m", "A", "s")])
    (worst,) = stop.worst_checks([low, high])
    assert worst.case == "mu 0.45" and not worst.passed and worst.value == 3.0
    (worst,) = stop.worst_checks([high, low])  # the order does not decide
    assert worst.case == "mu 0.45"
    (tie,) = stop.worst_checks([low, dataclasses.replace(low, label="mu 0.45")])
    assert tie.case == "mu 0.3"  # a tie: the main stop's


def test_a_mean_deceleration_without_a_value_says_why():
    from sehb_cli.views.stop import _shown

    stopped = {"stopped": True, "mean_deceleration": None, "build_up_time_t_b": None}
    assert _shown(stopped)["mean_deceleration"] == "n/a: no 90 % force"  # a wet disc: it stops
    assert _shown({**stopped, "stopped": False})["mean_deceleration"] == "n/a: no stop"
    assert _shown({**stopped, "build_up_time_t_b": 0.2})["mean_deceleration"] == "n/a: stop before 90 %"
    assert _shown({**stopped, "mean_deceleration": 1.2})["mean_deceleration"] == 1.2


def test_the_header_names_the_control_law_a_switching_valve_uses():
    from sehb_cli.views.stop import control_words

    spec = load_spec().spec
    assert control_words(spec, 0.9e-3) == "gain 0.0009 1/N"
    switching = spec.model_copy(update={"valve": spec.valve.model_copy(update={"kind": "2/2 switching"})})
    words = control_words(switching, 0.9e-3)
    assert "three-level" in words and "deadband 3 %" in words and "gain" not in words
    pwm = switching.model_copy(
        update={"controller": spec.controller.model_copy(update={"switching_law": "pwm"})}
    )
    assert "PWM switching law at 50 Hz" in control_words(pwm, 0.9e-3) and "0.0009" in control_words(
        pwm, 0.9e-3
    )


def test_below_the_self_energisation_limit_the_hint_says_so(sehb):
    run = sehb("stop", "--mu", "0.1", "--no-compare")
    assert run.code == ExitCode.CHECK_FAILED, run.err
    flat = " ".join(run.out.split())
    hint = flat.split("to pass hold_force:")[1].split("to pass")[0]
    assert "below the 0.137 the brake needs to self-energise" in hint
    assert "controller.gain lower" not in hint


def test_a_stop_from_above_the_vehicle_s_max_speed_says_it_is_a_what_if(sehb):
    from conftest import PROTOTYPE

    run = sehb(
        "stop", str(PROTOTYPE.parent / "metro-car.toml"), "--speed", "100 km/h", "--no-compare", "--json"
    )
    notices = " ".join(json.loads(run.out)["notices"])
    assert "100 km/h is above vehicle.max_speed 80 km/h" in notices
