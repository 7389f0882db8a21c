"""The bound over the stop: the drift test of check-stability (the supporting piston's drift over
the longest stop within its stroke reserve), the leak-free bound beside it, and the bound over
the uncertain values' ranges (robustness)."""

from __future__ import annotations

import json
import math

import pytest

from sehb_cli.io import load_spec
from sehb_cli.stability import (
    UNCERTAIN_VALUES,
    HoldTest,
    _drift_bracket,
    _next_drift_gain,
    _with_value,
    check,
    uncertain_values,
)

# the prototype's check is shared with test_stability's group (conftest: once per process)
pytestmark = pytest.mark.xdist_group("prototype-stability")


def _metrics(rate, reserve, stroke=0.03):
    return {"drift_rate": rate, "stroke_reserve": reserve, "stroke_a": stroke}


def test_the_drift_test_judges_the_drift_over_the_stop_against_the_reserve():
    """20 s stop, 10 % of a 30 mm stroke kept: 20 mm left allow (20 - 3) mm / 20 s = 0.85 mm/s."""
    hold = HoldTest(horizon=20.0, min_reserve=0.1)
    ok, rate, allowed = hold.judge(_metrics(0.84e-3, 0.020))
    assert ok and rate == 0.84e-3 and allowed == pytest.approx(0.85e-3)
    assert not hold.judge(_metrics(0.86e-3, 0.020))[0]
    assert hold.judge(_metrics(-2e-3, 0.020))[0]  # away from the loaded end stop
    assert hold.judge(_metrics(None, 0.020))[0]  # no drift measured: none to extrapolate
    assert not hold.judge(_metrics(0.0, 0.0029))[0]  # less than the reserve kept is left already
    assert not hold.judge(_metrics(None, None))[0]


def test_the_longest_stop_is_max_speed_at_the_design_deceleration():
    """Paper values (Sec. 4): 120 km/h at 1.2 m/s^2, 27.8 s; min_stroke_reserve's default 0.1."""
    hold = HoldTest.of(load_spec().spec)
    assert hold.horizon == pytest.approx(120 / 3.6 / 1.2)
    assert hold.min_reserve == 0.1 and hold.speed == pytest.approx(120 / 3.6)


def test_the_drift_bracket_lies_below_the_steady_bound():
    """Gains tried (gain, passes): the bracket is [largest pass below the least failure, least
    failure], over the gains up to the steady bound; where every gain fails, one more is tried
    at DRIFT_FLOOR times the lowest, once; where none fails up to the steady bound, none."""
    tried = [(1.0, True, {}), (2.0, False, {}), (1.5, True, {}), (4.0, True, {})]
    assert _drift_bracket(tried, 3.0) == (1.5, 2.0)
    assert _drift_bracket(tried, 1.8) == (1.5, math.inf)
    assert _next_drift_gain(tried, 1.8, [False], 0) is None  # the steady test decides
    assert _next_drift_gain(tried, 3.0, [False], 0) == pytest.approx(math.sqrt(3.0))
    assert _next_drift_gain([(1.0, True, {}), (1.05, False, {})], 3.0, [False], 0) is None  # resolved
    failing = [(2.0, False, {}), (1.0, False, {})]
    floor = [False]
    assert _next_drift_gain(failing, 3.0, floor, 0) == pytest.approx(0.25)
    assert floor == [True] and _next_drift_gain(failing + [(0.25, False, {})], 3.0, floor, 0) is None


def test_uncertain_values_are_labelled_and_their_ranges_follow_the_spec():
    """Every value has a kind and a reason; the chosen ones scale with the spec's own value (the
    prototype's 12 kg: 4 to 30 kg), the fitted ones are the [calibration]'s 95 % intervals."""
    spec = load_spec().spec
    values = {v.name: v for v in uncertain_values(spec)}
    assert all(v.kind in ("printed", "fitted", "choice") and v.reason for v in values.values())
    assert values["support_cylinder.mass"].ends(spec) == pytest.approx((4.0, 30.0))
    assert values["stiffness.damping"].ends(spec) == pytest.approx((0.0, 10e3))
    assert values["valve.damping"].ends(spec) == (0.7, 1.0)
    assert values["stiffness.calliper_and_disc"].kind == "fitted"
    assert values["stiffness.calliper_and_disc"].ends(spec) == pytest.approx((2.77e6, 7.83e6))
    assert values["valve.nominal_flow"].ends(spec) == pytest.approx((4.35e-3 / 60, 10e-3 / 60))
    seal = next(v for v in UNCERTAIN_VALUES if v.name == "seal friction")
    doubled = _with_value(spec, seal, 2.0)
    assert doubled.actuator.breakaway_force == 2 * spec.actuator.breakaway_force
    assert doubled.support_cylinder.coulomb_force == 2 * spec.support_cylinder.coulomb_force
    assert doubled.valve == spec.valve
    # a spec without [calibration] has no fitted rows
    bare = spec.model_copy(update={"calibration": None})
    assert not any(v.kind == "fitted" for v in uncertain_values(bare))


@pytest.fixture(scope="module")
def prototype_check():
    return check(load_spec().spec, robust=True)


def test_with_the_leakage_no_gain_holds_the_prototype_over_the_stop(prototype_check):
    """Finding (regression values): with the default leakage the supporting piston drifts some
    2.5 to 3.5 mm/s at every gain and point forward, more than the stroke allows over 27.8 s, so
    the bound over the stop does not exist, the drift test decides, and the verdict says so
    (valve.leakage, the drift, the hold time); the steady bound is today's, about 3e-3."""
    r = prototype_check
    assert r.stable and r.stable_over_stop is False and not r.passed
    assert r.gain_max_hold == 0.0 and r.decided_by == "drift"
    assert 2.5e-3 < r.gain_max < 3.4e-3
    forward = [v for v in r.verified if v.side == "forward"]
    assert all(2.5e-3 < v.drift_rate < 3.6e-3 and v.drift_rate > v.drift_allowed for v in forward)
    said = " ".join(r.notices)
    assert "does not exist at valve.leakage 0.0015 l/(min*bar)" in said and "hold time" in said


def test_the_leak_free_bound_is_set_by_the_gain_s_own_pumping(prototype_check):
    """Leak-free, the bound over the stop at the worst point is the drift test's (regression:
    2.57e-3), below the steady bound (2.88e-3) and below 2.85e-3, where `sehb stop` leak-free runs
    onto the end stop (drift +1.13 mm/s); the drift there is within what is allowed, positive."""
    lf = min(prototype_check.leak_free, key=lambda v: v.gain_max_hold)
    assert lf.hold_decided_by == "drift" and lf.side == "forward"
    assert 2.3e-3 < lf.gain_max_hold < 2.8e-3 < 2.85e-3
    assert lf.gain_max_hold < lf.gain_max
    assert 0 < lf.drift_rate <= lf.drift_allowed
    assert prototype_check.gain_max_hold_leak_free == lf.gain_max_hold
    assert {v.side for v in prototype_check.leak_free} == {"forward", "reverse"}


def test_the_robustness_table_of_the_prototype(prototype_check):
    """Each uncertain value at both ends, the largest moves first. The chosen valve damping 0.7,
    no contact damping and doubled seal friction move the bound as an independent model of the
    prototype does (0.80, 0.83, 0.88 times; held within 5 %); the 4 kg mass raises it to about
    4.1e-3 (the issue's 4.11e-3). With the leakage the 30 kg piston hunts below the paper's gain
    (regression): the verdict names it, and the margin is a range."""
    r = prototype_check
    rows = {row["field"]: row for row in r.robustness}
    assert {"support_cylinder.mass", "valve.damping", "stiffness.damping", "seal friction"} <= set(rows)
    nominal = r.gain_max
    assert rows["valve.damping"]["gain_max_low"] / nominal == pytest.approx(0.80, abs=0.04)
    assert rows["stiffness.damping"]["gain_max_low"] / nominal == pytest.approx(0.83, abs=0.04)
    assert rows["seal friction"]["gain_max_high"] / nominal == pytest.approx(0.88, abs=0.04)
    assert rows["support_cylinder.mass"]["gain_max_low"] == pytest.approx(4.11e-3, rel=0.05)
    moves = [
        max(abs(math.log(row[f"gain_max_{e}"] / nominal)) for e in ("low", "high")) for row in r.robustness
    ]
    assert moves == sorted(moves, reverse=True)
    assert r.robust_verdict.startswith("fails at the high end of support_cylinder.mass (30 kg")
    lo, hi = r.margin_range
    assert lo < 1 < 4 < hi
    assert r.seal_sensitivity == {
        0.5: rows["seal friction"]["gain_max_low"],
        2.0: rows["seal friction"]["gain_max_high"],
    }


def test_check_stability_names_both_tests_and_exits_1_on_the_leaking_prototype(sehb, prototype_check):
    """The command: exit 1 (steady, but no gain holds over the stop), both gains and the test that
    set the bound in JSON beside the old keys (gain_max: the steady test's, as before), and the
    report names the horizon of each test."""
    run = sehb("check-stability", "--json")
    doc = json.loads(run.out)
    assert run.code == 1 and doc["stable"] is True and doc["stable_over_stop"] is False
    assert doc["gain_max"] == doc["gain_max_steady"] == pytest.approx(prototype_check.gain_max)
    assert doc["gain_max_hold"] == 0.0 and doc["decided_by"] == "drift"
    assert doc["hold"]["horizon"] == pytest.approx(27.78, abs=0.01)
    assert doc["hold"]["leak_free"]["gain_max_hold"] == pytest.approx(prototype_check.gain_max_hold_leak_free)
    assert all(
        {"gain_max_drift", "gain_max_hold", "hold_decided_by", "gain_onset"} <= set(v)
        for v in doc["verified"]
    )
    assert [row["field"] for row in doc["robustness"]][0] == "support_cylinder.mass"
    text = sehb("check-stability").out
    flat = " ".join(text.split())
    assert "steady but does not hold over the stop" in flat
    assert "27.8 s" in flat and "last 0.5 s of each 2 s run" in flat
    assert "K_max [1/N] over the plausible ranges" in flat


@pytest.mark.slow
def test_the_leak_free_bound_over_the_stop_agrees_with_sehb_stop(sehb, write, prototype_check):
    """The drift over a 0.5 s tail, extrapolated over 27.8 s, against the stop itself: leak-free at
    the bound's point, a stop from 120 km/h at 0.95 times the bound passes every hold check (end
    stop force below 1 N, stroke left), and at 1.1 times it fails the stroke reserve or the end
    stop."""
    from sehb_cli.io import prototype_text

    text = prototype_text()
    text = text.replace(text[text.index("\nleakage = ") :].split("\n", 2)[1], 'leakage = "0 l/(min*bar)"', 1)
    path = write(text)
    lf = min(prototype_check.leak_free, key=lambda v: v.gain_max_hold)
    common = ("stop", path, "--mu", f"{lf.mu:.4f}", "--no-compare", "--json")
    ok = sehb(*common, "--gain", f"{0.95 * lf.gain_max_hold:.4e} 1/N")
    doc = json.loads(ok.out)
    assert ok.code == 0, [c for c in doc["checks"] if not c["passed"]]
    metrics = doc.get("metrics", doc)
    assert metrics["peak_support_stop_force"] < 1.0 and metrics["stroke_reserve"] > 0
    bad = sehb(*common, "--gain", f"{1.1 * lf.gain_max_hold:.4e} 1/N")
    failed = {c["name"] for c in json.loads(bad.out)["checks"] if not c["passed"]}
    assert bad.code == 1 and failed & {"stroke_reserve", "hold_end_stop"}


@pytest.mark.parametrize("leakage", [0.0, 2.5e-13, 2.5e-12])
@pytest.mark.parametrize("kappa", [1.3, 2.0, 3.6])
def test_the_leaky_lower_bound_is_where_the_closed_loop_pole_crosses_zero(leakage, kappa):
    """The lower bound with the edges' leakage (linear.gain_min) is the gain at which the reduced
    loop's real pole a - b K G (Eq. 17 with linear.open_loop_pole) is zero: the two forms of
    linear.py agree, and with no leakage they are the [NOTES] 3 forms."""
    from sehb_cli.physics import linear

    v_qy, v_qdp, c_h, mu, a_ba, i_l = 4e-5, 5e-13, 4e-13, 0.4, 5.03e-3, 1.8
    g = linear.self_energisation_gain(mu, a_ba, i_l)
    a_sup = g / kappa
    pole = linear.open_loop_pole(v_qdp, c_h, kappa, "full", leakage)
    k = linear.gain_min(v_qy, v_qdp, a_sup, mu, a_ba, i_l, "full", leakage)
    assert linear.closed_loop_poles(pole, v_qy / c_h, g, k)[0] == pytest.approx(
        0.0, abs=1e-9 * abs(pole) + 1e-12
    )
    if leakage == 0.0:
        assert pole == pytest.approx(v_qdp * (kappa - 1) / c_h)
    else:
        assert pole == pytest.approx((v_qdp * (kappa - 1) + leakage * (kappa - 2)) / c_h)


# --- the hold's hunting: the stop's own test over the verification step's hold ---------------------


def test_the_hold_test_fails_a_ring_in_the_hold_that_the_tail_no_longer_sees():
    """A run passes the tests over the stop only where it passes the drift test and the stop's own
    hunting test over its hold (verdicts.hunting from HOLD_DELAY after 90 %): the failing test is
    named, the drift first."""
    hold = HoldTest(horizon=20.0, min_reserve=0.1)
    ringing = {**_metrics(0.1e-3, 0.020), "hold_hunting_peak_to_peak": 0.0065}
    assert hold.failed_by(ringing) == "hold hunting" and not hold.judge(ringing)[0]
    calm = {**ringing, "hold_hunting_peak_to_peak": 0.0045}
    assert hold.failed_by(calm) is None and hold.judge(calm)[0]
    both = {**ringing, "drift_rate": 2e-3}
    assert hold.failed_by(both) == "drift"


def test_a_step_reports_the_stop_s_hunting_test_over_its_hold():
    """The printed chain, leak-free, at 4.5e-4 1/N and mu 0.647: steady in the tail of the 2 s step,
    but its ring decays slowly and the first 0.5 s window of the hold (from 0.5 s after 90 %) is
    over 0.5 % peak-to-peak, as the stop's hold_hunting finds it (0.65 % there)."""
    from conftest import PROTOTYPE, with_leakage

    from sehb_cli import simulate, verdicts

    spec = with_leakage(load_spec(PROTOTYPE.parent / "ifas-prototype-printed.toml").spec)
    options = simulate.StepOptions(step=6073.0, t_end=2.0, gain=4.5e-4, mu=0.647, friction="constant")
    m = simulate.step_response(spec, options).metrics
    assert m["steady"] and m["tail_peak_to_peak"] < verdicts.OSCILLATION_THRESHOLD
    assert m["hold_hunting_peak_to_peak"] > verdicts.OSCILLATION_THRESHOLD
    assert m["hold_hunting_worst_at"] < 1.5


@pytest.mark.slow
def test_the_bound_over_the_stop_agrees_with_the_stop_s_hunting_test(sehb, write):
    """End to end on the printed chain, leak-free: check-stability's bound over the stop is set by
    the hold's hunting, below the steady bound; a stop at 0.97 times it passes every check, one at
    the steady bound fails hold_hunting."""
    from conftest import PROTOTYPE

    text = (PROTOTYPE.parent / "ifas-prototype-printed.toml").read_text()
    start = text.index("\nleakage = ")
    text = text[:start] + '\nleakage = "0 l/(min*bar)"' + text[text.index("\n", start + 1) :]
    path = write(text)
    doc = json.loads(sehb("check-stability", path, "--json").out)
    bound, steady = doc["gain_max_hold"], doc["gain_max_steady"]
    assert doc["decided_by"] == "hold hunting" and bound < steady
    mu = doc["hold"]["mu"]
    common = ("stop", path, "--mu", f"{mu:.4f}", "--no-compare", "--json")
    ok = sehb(*common, "--gain", f"{0.97 * bound:.4e} 1/N")
    assert ok.code == 0, [c for c in json.loads(ok.out)["checks"] if not c["passed"]]
    bad = sehb(*common, "--gain", f"{steady:.4e} 1/N")
    failed = {c["name"] for c in json.loads(bad.out)["checks"] if not c["passed"]}
    assert bad.code == 1 and "hold_hunting" in failed


def test_bounds_are_printed_rounded_towards_what_was_verified():
    from sehb_cli.views.stability import down, up

    assert down(1.355e-3) == "0.00135" and up(1.355e-3) == "0.00136"
    assert down(2.986e-3) == "0.00298" and down(4.0e-4) == "0.0004" and up(3.7e-6) == "3.7e-06"
    assert down(0.0) == "0"
