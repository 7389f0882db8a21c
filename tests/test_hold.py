"""The hold over a whole stop: the valve's leakage, the supporting piston's drift and stroke
reserve, hunting through the stop, and the checks of `sehb stop` and the gate (sehb_cli.verdicts)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from conftest import ROOT, with_leakage

from sehb_cli import stop, verdicts
from sehb_cli.errors import ExitCode
from sehb_cli.io import load_spec
from sehb_cli.model.brake import INDEX
from sehb_cli.physics import hydraulics as hy

PROTOTYPE = (ROOT / "configs" / "ifas-prototype.toml").read_text(encoding="utf-8")
LEAKAGE = 'leakage = "0.0015 l/(min*bar)"'
G_DEFAULT = 0.0015e-3 / 60 / 1e5  # the prototype's leakage per edge, [m^3/(s Pa)]


def _prototype(leakage: str) -> str:
    assert LEAKAGE in PROTOTYPE
    return PROTOTYPE.replace(LEAKAGE, f"leakage = {leakage}")


# --- the laws -----------------------------------------------------------------------------------


def test_a_metering_edge_leaks_laminar_when_closed_and_not_at_all_without_leakage():
    tr = 2e4
    for dp in (-5e6, -1e5, 0.0, 3e3, 7.9e6):
        # no leakage: the orifice of [PTMC07] Eq. 3 alone (the former, leak-free valve)
        assert hy.metering_edge_flow(dp, 1e-8, 0.0, tr) == hy.orifice_flow(dp, 1e-8, tr)
        # closed edge (no opening): the clearance flow G dp alone, in either direction
        assert hy.metering_edge_flow(dp, 0.0, G_DEFAULT, tr) == pytest.approx(G_DEFAULT * dp, abs=1e-30)
    # the data sheet's zero-point leakage: P to T through two paths of two edges in series, 0.15
    # l/min at 100 bar (docs/assumptions.md); each path passes G/2 dp
    q0 = 2 * (G_DEFAULT / 2) * 100e5
    assert q0 * 60e3 == pytest.approx(0.15, rel=1e-9)


def test_spec_reads_the_leakage_in_its_units_and_refuses_a_negative_one(tmp_path, sehb):
    path = tmp_path / "leaky.toml"
    path.write_text(_prototype('"-0.001 l/(min*bar)"'), encoding="utf-8")
    run = sehb("size", path)
    assert run.code == ExitCode.BAD_INPUT
    assert "valve.leakage" in run.err and "-0.001 l/(min*bar)" in run.err
    assert len(run.err.strip().splitlines()) == 1
    assert load_spec().spec.valve.leakage == pytest.approx(G_DEFAULT, rel=1e-12)


# --- the verdicts -------------------------------------------------------------------------------


def test_drift_rate_is_the_trend_through_an_oscillation():
    t = np.linspace(0.0, 10.0, 2001)
    x = 0.02 + 1.2e-3 * t + 0.5e-3 * np.sin(2 * np.pi * 17.0 * t)
    assert verdicts.drift_rate(t, x) == pytest.approx(1.2e-3, rel=2e-3)
    assert verdicts.drift_rate(t[:5], x[:5]) is None  # 4 ms: too short to tell


def test_hold_time_is_the_reserve_over_the_drift_towards_the_stop():
    assert verdicts.hold_time(0.012, 1e-3) == pytest.approx(12.0)
    assert verdicts.hold_time(0.012, -1e-3) is None  # drifting away from the stop: no limit
    assert verdicts.hold_time(0.0, 1e-3) == 0.0


def test_hunting_is_found_in_the_windows_where_the_force_oscillates():
    t = np.linspace(0.0, 20.0, 2001)
    ref = 5000.0
    steady = ref + 50.0 * t  # a slow trend: the stop's changes, not hunting
    hunting = steady + np.where(t > 12.0, 0.02 * ref * np.sin(2 * np.pi * 11.0 * t), 0.0)
    quiet = verdicts.hunting(t, [steady], ref, 1.0, 20.0)
    assert quiet["hunting_peak_to_peak"] < 1e-9 and quiet["hunting_share"] == 0.0
    found = verdicts.hunting(t, [steady, hunting], ref, 1.0, 20.0)
    assert found["hunting_peak_to_peak"] == pytest.approx(0.04, rel=0.05)
    assert found["hunting_first"] == pytest.approx(11.9, abs=0.5)
    assert 0.3 < found["hunting_share"] < 0.5


def test_stroke_metrics_fit_the_drift_while_the_piston_is_free():
    t = np.linspace(0.0, 30.0, 3001)
    stroke = 0.047
    x = np.minimum(0.025 + 3e-3 * t, stroke)  # on its stop from 7.3 s
    m = verdicts.stroke_metrics(t, x, stroke, 0.029, 0.8, 30.0)
    assert m["drift_rate"] == pytest.approx(3e-3, rel=1e-3)
    assert m["stroke_reserve"] == pytest.approx(0.0, abs=1e-9)
    assert m["hold_time"] == pytest.approx((stroke - 0.025 - 3e-3 * 0.8) / 3e-3, rel=1e-3)


# --- the prototype: the finding -----------------------------------------------------------------


@pytest.fixture(scope="module")
def leaky_stop():
    spec = load_spec().spec
    s = stop.setup(spec, stop.StopOptions(compare=False))
    return s, stop.run(s)


@pytest.fixture(scope="module")
def leak_free_stop():
    spec = with_leakage(load_spec().spec)
    s = stop.setup(spec, stop.StopOptions(compare=False))
    return s, stop.run(s)


def test_the_spool_valve_drains_the_chamber_at_the_hand_estimate(leaky_stop, leak_free_stop):
    """The prototype's piston drifts as its valve leaks: in the hold the controller keeps the
    actuator still, so the oil that leaves the HP line is what the two bridges of the closed
    spool pass from HP to LP, two edges in series on each side, Q = 2 (G / 2) (p_HP - p_LP), and
    chamber A makes it up: v = Q / A_A, on top of the leak-free drift (hand estimate)."""
    s, run = leaky_stop
    _, free = leak_free_stop
    m = run.metrics
    hold = (run.t >= m["hold_from"]) & (run.t <= m["hold_from"] + m["drift_horizon"])
    p_hp = float(np.mean(run.states[hold, INDEX["p_hp"]]))
    p_lp = float(np.mean(run.states[hold, INDEX["p_lp"]]))
    estimate = G_DEFAULT * (p_hp - p_lp) / float(s.params.area_a) + free.metrics["drift_rate"]
    assert m["drift_rate"] == pytest.approx(estimate, rel=0.15)
    assert m["drift_rate"] > 10 * free.metrics["drift_rate"] > 0
    # the piston reaches its end stop well within the 26 s stop, and the brake is lost
    assert m["end_stop_from"] < 10.0 and m["hold_time"] < 10.0
    assert not m["stopped"]
    failed = {c.name for c in stop.stop_checks(s, m, True) if not c.passed}
    assert {"stroke_reserve", "hold_end_stop", "hold_force", "stopping_distance"} <= failed


def test_leak_free_the_paper_gain_holds_over_the_stop(leak_free_stop):
    s, run = leak_free_stop
    m = run.metrics
    assert m["stopped"] and m["stopping_distance"] < 500.0
    assert m["peak_support_stop_force"] < 1.0 and m["end_stop_from"] is None
    assert m["force_deviation_max"] < 0.01 and m["hunting_peak_to_peak"] < verdicts.OSCILLATION_THRESHOLD
    assert 0 < m["drift_rate"] < 1e-3 and m["stroke_reserve_fraction"] > 0.1
    assert all(c.passed for c in stop.stop_checks(s, m, True))


def test_ten_times_the_leakage_fails_the_stroke_reserve_and_reports_drift(sehb, tmp_path):
    path = tmp_path / "leakier.toml"
    path.write_text(_prototype('"0.015 l/(min*bar)"'), encoding="utf-8")
    run = sehb("stop", path, "--no-compare", "--json")
    assert run.code == ExitCode.CHECK_FAILED
    doc = json.loads(run.out)
    failed = {c["name"] for c in doc["checks"] if not c["passed"]}
    assert "stroke_reserve" in failed
    m = doc["metrics"]
    assert m["drift_rate"] > 0.02  # ten times the default's 2.9 mm/s
    assert 0 < m["hold_time"] < 2.0
    run = sehb("stop", path, "--no-compare")
    assert "stroke_reserve" in run.out and "hold time" in run.out


def test_a_gain_below_the_step_bound_pumps_the_piston_onto_its_stop(sehb, tmp_path):
    """2.85e-3 1/N at mu 0.647: below the 2 s step's verified bound, yet a small oscillation pumps
    the leak-free piston onto its stop within the stop from 120 km/h (about 1.1 mm/s)."""
    path = tmp_path / "leak-free.toml"
    path.write_text(_prototype("0"), encoding="utf-8")
    run = sehb("stop", path, "--gain", "2.85e-3 1/N", "--mu", "0.647", "--no-compare", "--json", timeout=300)
    assert run.code == ExitCode.CHECK_FAILED
    doc = json.loads(run.out)
    failed = {c["name"] for c in doc["checks"] if not c["passed"]}
    assert {"hold_end_stop", "hold_force"} <= failed
    assert doc["metrics"]["drift_rate"] == pytest.approx(1.1e-3, rel=0.2)
    assert math.isfinite(doc["metrics"]["hold_time"])


def _failing_hold(**changes):
    """The metrics of a hold that fails every hold check (a piston drained onto its stop)."""
    metrics = {
        "drift_rate": 2.9e-3,
        "hold_time": 5.8,
        "force_deviation_max": 0.9,
        "peak_support_stop_force": 4000.0,
        "end_stop_from": 6.6,
        "hunting_peak_to_peak": 0.6,
        "hunting_window": 0.5,
        "stroke_reserve": 0.0,
        "stroke_reserve_fraction": 0.0,
        "mu_min": 0.3,
    }
    return metrics | changes


def _hints(metrics, **kw):
    req = load_spec().spec.requirements
    checks = verdicts.hold_checks(req, metrics, 6073.0, "hold 0.8 to 26.6 s", **kw)
    return {c.name: c for c in checks}


def test_a_hint_names_only_what_can_change_the_result():
    """A leak-free valve: the hint does not ask for less leakage; a leaking one: it does. Below the
    self-energisation limit (Eq. 1) no gain holds the force, and the hint says so."""
    leak_free = _hints(_failing_hold(), leakage=0.0, mu_required=0.137)
    for name in ("stroke_reserve", "hold_end_stop"):
        assert "valve.leakage" not in leak_free[name].hint
        assert "controller.gain lower" in leak_free[name].hint
    leaking = _hints(_failing_hold(), leakage=G_DEFAULT, mu_required=0.137)
    assert "valve.leakage lower" in leaking["stroke_reserve"].hint
    assert "valve.leakage lower" in leaking["hold_end_stop"].hint
    assert "controller.gain lower" in leaking["hold_force"].hint  # mu 0.3 above the limit
    below = _hints(_failing_hold(mu_min=0.1), leakage=0.0, mu_required=0.137)["hold_force"].hint
    assert "self-energise" in below and "0.137" in below and "controller.gain lower" not in below


def test_a_zero_is_printed_without_a_sign():
    from sehb_cli.units import signed
    from sehb_cli.views.compare_valves import _text

    assert signed(-4e-3, 2) == "0.00" and signed(0.004, 2) == "0.00" and signed(-0.0, 1) == "0.0"
    assert signed(2.864, 2) == "+2.86" and signed(-0.4, 2) == "-0.40" and signed(-0.0, 1, sign=False) == "0.0"
    checks = _hints(_failing_hold(drift_rate=-3e-9, stroke_reserve=-0.0))
    assert "drift 0.00 mm/s" in checks["stroke_reserve"].description
    assert "(0.0 mm left;" in checks["stroke_reserve"].description
    assert "-0.0" not in checks["stroke_reserve"].description + checks["hold_end_stop"].hint
    assert _text(-2e-9, "mm") == "0.00 mm" and _text(-2e-9, "mm/s") == "0.000 mm/s"
    assert _text(2.864e-3, "mm/s") == "+2.864 mm/s"
