"""Four 2/2 seat valves ([valve] kind "2/2 switching"): the seat's law, the switching laws, the
hybrid integration against an independent event-driven reference, the step and the stop, and the
valves' life in the gate (sehb_cli.switching, sehb_cli.valve_comparison)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from conftest import ROOT

from sehb_cli import switching
from sehb_cli.errors import ExitCode
from sehb_cli.io import load_spec
from sehb_cli.physics import hydraulics as hy

PROTOTYPE = (ROOT / "configs" / "ifas-prototype.toml").read_text(encoding="utf-8")


def _switching_prototype(
    extra_valve: str = "", extra_controller: str = "", extra_requirements: str = ""
) -> str:
    text = PROTOTYPE.replace("[valve]\n", f'[valve]\nkind = "2/2 switching"\n{extra_valve}', 1)
    text = text.replace("[controller]\n", f"[controller]\n{extra_controller}", 1)
    return text.replace("[requirements]\n", f"[requirements]\n{extra_requirements}", 1)


def _switching_spec(**controller):
    spec = load_spec().spec
    return spec.model_copy(
        update={
            "valve": spec.valve.model_copy(update={"kind": "2/2 switching"}),
            "controller": spec.controller.model_copy(update=controller),
        }
    )


# --- the seat valve's law ---------------------------------------------------------------------


def test_a_seat_valve_waits_its_delay_strokes_at_its_rate_and_rests_at_its_seat():
    t_open, t_close = 2e-3, 3e-3
    # opening from closed, the stroke starting at 1 ms: closed until then, half open 1 ms later
    assert hy.seat_valve_opening(0.5e-3, 1e-3, 0.0, 1.0, t_open, t_close) == 0.0
    assert hy.seat_valve_opening(2e-3, 1e-3, 0.0, 1.0, t_open, t_close) == pytest.approx(0.5, rel=1e-12)
    assert hy.seat_valve_opening(3e-3, 1e-3, 0.0, 1.0, t_open, t_close) == 1.0
    assert hy.seat_valve_opening(1.0, 1e-3, 0.0, 1.0, t_open, t_close) == 1.0
    # closing from 40 % open (a reversed stroke): at the closing rate, then on the seat
    assert hy.seat_valve_opening(1e-3 + 0.6e-3, 1e-3, 0.4, 0.0, t_open, t_close) == pytest.approx(0.2)
    # on the seat at the stroke's end, the time the integration's segment ends at: exactly 0
    assert hy.seat_valve_opening(1e-3 + 0.4 * t_close, 1e-3, 0.4, 0.0, t_open, t_close) == 0.0
    assert hy.seat_valve_opening(1e-3 + 0.6 * t_open, 1e-3, 0.4, 1.0, t_open, t_close) == 1.0


def test_a_closed_seat_passes_nothing_at_any_pressure_drop_and_an_open_one_the_orifice_flow():
    b = 6.76 / 60000 / math.sqrt(35e5)
    for dp in (-2e7, -1e5, 0.0, 3e3, 1e7):
        assert hy.seat_valve_flow(dp, 0.0, b, 2e4) == 0.0  # leak-free, exactly
        assert hy.seat_valve_flow(dp, 1.0, b, 2e4) == hy.orifice_flow(dp, b, 2e4)
    # the rating: 6.76 l/min at 35 bar through the open seat (laminar transition far below)
    assert hy.seat_valve_flow(35e5, 1.0, b, 1.0) * 60000 == pytest.approx(6.76, rel=1e-6)


# --- the switching laws -----------------------------------------------------------------------


def test_the_three_level_law_builds_holds_and_releases_with_its_deadband_and_hysteresis():
    law = switching.ThreeLevel(reference=1000.0, deadband=0.03, hysteresis=0.02, fast=0.5)
    assert law.decide(0.0, 1000.0, 0.0, 0) == switching.BUILD  # the step: far below the reference
    law.mode = switching.BUILD
    assert law.thresholds() == (switching.NO_EVENT, pytest.approx(10.0))
    assert law.decide(0.0, 11.0, 0.0, 0) == switching.BUILD  # not yet back within 1 %
    assert law.decide(0.0, 9.0, 0.0, 0) == switching.HOLD
    law.mode = switching.HOLD
    for error in (29.0, -29.0, 0.0):  # inside the deadband: hold
        assert law.decide(0.0, error, 0.0, 0) == switching.HOLD
    assert law.decide(0.0, -31.0, 0.0, 0) == switching.RELEASE
    assert law.decide(0.0, -600.0, 0.0, 0) == switching.FAST_RELEASE  # beyond fast_error
    # an event that stopped the segment at its threshold counts as crossed, whatever the rounding
    assert law.decide(0.0, 30.0 - 1e-9, 0.0, 1) == switching.BUILD
    # the seats of each mode: the bore's valves switched, the ring vented while braking
    assert switching.TARGETS[switching.HOLD] == (0.0, 0.0, 0.0, 1.0)
    assert switching.TARGETS[switching.BUILD] == (1.0, 0.0, 0.0, 1.0)
    assert switching.TARGETS[switching.RELEASE] == (0.0, 1.0, 0.0, 1.0)
    assert switching.TARGETS[switching.FAST_RELEASE] == (0.0, 1.0, 1.0, 0.0)


def test_the_pwm_law_samples_the_duty_once_a_period_and_holds_after_its_pulse():
    law = switching.Pwm(frequency=50.0, t0=0.0)
    assert law.decide(0.0, 0.0, 0.3, 0) == switching.BUILD
    assert law.next_time(0.0) == pytest.approx(0.006)  # 30 % of 20 ms
    assert law.decide(0.003, 0.0, -0.9, 0) == switching.BUILD  # the duty is held over the period
    assert law.decide(0.006, 0.0, -0.9, 0) == switching.HOLD
    assert law.next_time(0.006) == pytest.approx(0.02)
    assert law.decide(0.02, 0.0, -0.5, 0) == switching.RELEASE
    assert law.decide(0.04, 0.0, 1e-4, 0) == switching.HOLD  # below the least duty: no pulse
    quiet = switching.Pwm(frequency=50.0, t0=0.0, quiet=100.0)  # a dead zone of 100 N
    assert quiet.decide(0.0, 99.0, 0.3, 0) == switching.HOLD  # within it: no pulse, whatever the duty
    assert quiet.decide(0.02, -101.0, -0.3, 0) == switching.RELEASE


def test_the_pwm_law_with_its_dead_zone_settles_the_prototype_step(write, sehb):
    """Regression (this model): at 50 Hz with the 2 % dead zone (the defaults) the step to 5000 N
    is steady and passes its checks; without the dead zone every period sends a pulse of the
    valves' least 5 ms and the step never rests."""
    path = write(_switching_prototype(extra_controller='switching_law = "pwm"\n'))
    run = sehb("simulate", path, "--step", "5000N", "--json")
    assert run.code == ExitCode.OK, run.out
    doc = json.loads(run.out)
    assert doc["metrics"]["steady"] and doc["metrics"]["tail_peak_to_peak"] < 0.005
    no_zone = write(
        _switching_prototype(extra_controller='switching_law = "pwm"\npwm_deadband = 0\n'), "z.toml"
    )
    run = sehb("simulate", no_zone, "--step", "5000N", "--json")
    assert run.code == ExitCode.CHECK_FAILED
    assert not json.loads(run.out)["metrics"]["steady"]


# --- the spec ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("valve", "controller", "field", "words"),
    [
        ("", "hysteresis = 0.05\n", "controller", "hysteresis 0.05 must not exceed deadband"),
        ('seat_delay = "-1 ms"\n', "", "valve.seat_delay", "-1 ms"),
        ('kind = "3/2 switching"\n', "", "valve.kind", "3/2 switching"),
        (
            "",
            'switching_law = "pwm"\npwm_frequency = "400 Hz"\n',
            "",
            "exceeds valve.max_switching_frequency",
        ),
    ],
)
def test_the_spec_refuses_a_bad_switching_field_in_one_line(write, sehb, valve, controller, field, words):
    text = _switching_prototype(valve, controller)
    if valve.startswith("kind"):
        text = text.replace('kind = "2/2 switching"\n', "", 1)
    run = sehb("size", write(text))
    assert run.code == ExitCode.BAD_INPUT
    assert field in run.err and words in run.err, run.err
    assert len(run.err.strip().splitlines()) == 1 and "Traceback" not in run.err


def test_the_proportional_valve_stays_the_default_and_the_seats_are_closed_and_idle_in_its_vector():
    from sehb_cli.model import core
    from sehb_cli.simulate import StepOptions, step_parameters

    spec = load_spec().spec
    assert spec.valve.kind == "4/3 proportional"
    from sehb_cli.resolved import Design

    params = step_parameters(Design.of(spec).spec, StepOptions(step=5000.0))
    assert params.valve_kind == core.PROPORTIONAL
    switched = step_parameters(Design.of(_switching_spec()).spec, StepOptions(step=5000.0))
    assert switched.valve_kind == core.SWITCHING
    assert switched.seat_conductance == pytest.approx(6.76 / 60000 / math.sqrt(35e5), rel=1e-9)


# --- the step, end to end -----------------------------------------------------------------------


def test_simulate_a_switching_prototype_reaches_the_band_steady_and_reports_switchings(write, sehb):
    """regression: the prototype with the default three-level law; the switchings per valve are
    the law's (build, hold, one release of the overshoot, hold), pinned as counted."""
    run = sehb("simulate", write(_switching_prototype()), "--step", "5000N", "--json")
    assert run.code == ExitCode.OK, run.err
    doc = json.loads(run.out)
    m = doc["metrics"]
    assert m["steady"] is True and m["settling_time"] is not None
    assert abs(m["steady_state_error"]) <= 0.02
    assert doc["switchings"] == {"hp_to_bore": 2, "bore_to_lp": 2, "hp_to_ring": 0, "ring_to_lp": 1}
    assert doc["integrator"]["method"] == "rodas4 (switching segments)" and doc["integrator"]["segments"] > 5


def test_simulate_refuses_options_the_switching_valves_cannot_take(write, sehb):
    run = sehb("simulate", write(_switching_prototype()), "--step", "5000N", "--valve-open", "0.5")
    assert run.code == ExitCode.BAD_INPUT
    assert "--valve-open" in run.err and "2/2 switching" in run.err
    assert len(run.err.strip().splitlines()) == 1


def test_the_valves_life_fails_a_law_that_wears_them_out_and_names_the_parameter():
    spec = _switching_spec()
    metrics = switching.switching_metrics(
        {"hp_to_bore": 2, "bore_to_lp": 26, "hp_to_ring": 0, "ring_to_lp": 1}
    )
    worn = switching.life_check(spec, metrics, stops=1e6)  # 2.6e7 switchings > 1e7
    assert not worn.passed and worn.value == pytest.approx(2.6e7)
    assert "bore_to_lp" in worn.hint and "[controller] deadband" in worn.hint
    kept = switching.life_check(spec, metrics, stops=1e5)  # 2.6e6 <= 1e7
    assert kept.passed and kept.margin == pytest.approx(1e7 / 2.6e6)
    pwm = switching.life_check(_switching_spec(switching_law="pwm"), metrics, stops=1e6)
    assert "pwm_frequency" in pwm.hint


# --- against an independent event-driven simulation ---------------------------------------------


def _reference_commands(spec, step: float, t_end: float, rtol: float):
    """The same four valves and three-level law, written again from docs/model.md and integrated
    by scipy's LSODA with its own terminal events (the thresholds) and its own time events (the
    strokes' starts and ends, the valves' least time between commands)."""
    from scipy.integrate import solve_ivp

    from sehb_cli.model import core
    from sehb_cli.model.brake import SCALES, BrakeModel
    from sehb_cli.simulate import StepOptions, step_parameters

    model = BrakeModel(step_parameters(spec, StepOptions(step=step)))
    p = model.vector.copy()
    v, c = spec.valve, spec.controller
    dwell = 1.0 / (2.0 * v.max_switching_frequency)
    on, off, fast = c.deadband * step, (c.deadband - c.hysteresis) * step, c.fast_error * step
    seats = {0: (0, 0, 0, 1), 1: (1, 0, 0, 1), -1: (0, 1, 0, 1), -2: (0, 1, 1, 0)}
    bounds = {
        0: (on, -on),
        1: (math.inf, off),
        -1: (-off, -fast),
        -2: (-(fast - c.hysteresis * step), -math.inf),
    }

    def opening(i, t):
        start, x0, target = p[core.SEAT_START[i]], p[core.SEAT_FROM[i]], p[core.SEAT_TARGET[i]]
        run = max(t - start, 0.0)
        return (
            min(x0 + run / v.seat_opening_time, 1.0)
            if target > 0.5
            else max(x0 - run / v.seat_closing_time, 0.0)
        )

    def rates(t, y):
        out = np.empty((1, len(y)))
        core.brake_series(np.array([t]), np.ascontiguousarray(y[None]), p, out, np.empty((1, core.N_SIGNALS)))
        return out[0]

    def error(y):
        return step - (y[core.P_A] * p[core.AREA_A] - y[core.P_B] * p[core.AREA_B])

    def level(e):
        return 1 if e > on else -2 if e < -fast else -1 if e < -on else 0

    mode, commanded, pending, last = 0, [0, 0, 0, 0], [], -math.inf
    commands, samples = [], []
    t, y = 0.0, model.initial_state()
    while t < t_end - 1e-12:
        if t >= last + dwell - 1e-12:
            e = error(y)
            up, lo = bounds[mode]
            new = max(mode + 1, level(e)) if e > up - 1e-9 * step else mode
            new = min(mode - 1, level(e)) if new == mode and e < lo + 1e-9 * step else new
            if new != mode:
                mode = new
                commands.append((t, seats[mode]))
                for i, target in enumerate(seats[mode]):
                    if target != commanded[i]:
                        commanded[i], last = target, t
                        pending.append((t + v.seat_delay, i, target))
        for item in sorted(pending):
            if item[0] <= t + 1e-12:
                start, i, target = item
                x = opening(i, start)
                p[core.SEAT_START[i]], p[core.SEAT_FROM[i]], p[core.SEAT_TARGET[i]] = start, x, target
                pending.remove(item)
        times = [t_end] + [q[0] for q in pending]
        for i in range(4):
            start, x0 = p[core.SEAT_START[i]], p[core.SEAT_FROM[i]]
            full = (
                (1 - x0) * v.seat_opening_time if p[core.SEAT_TARGET[i]] > 0.5 else x0 * v.seat_closing_time
            )
            times.append(start + full)
        waiting = t < last + dwell - 1e-12
        if waiting:
            times.append(last + dwell)
        t1 = min(s for s in times if s > t + 1e-12)
        events = []
        up, lo = bounds[mode]
        if not waiting:
            for g in (
                (lambda tt, yy, up=up: error(yy) - up) if up < math.inf else None,
                (lambda tt, yy, lo=lo: lo - error(yy)) if lo > -math.inf else None,
            ):
                if g is not None:
                    g.terminal, g.direction = True, 1
                    events.append(g)
        r = solve_ivp(rates, (t, t1), y, method="LSODA", rtol=rtol, atol=rtol * SCALES, events=events or None)
        assert r.success, r.message
        samples += [(tt, step - error(r.y[:, k])) for k, tt in enumerate(r.t)]
        t, y = float(r.t[-1]), r.y[:, -1].copy()
    return commands, np.array(samples)


def test_the_hybrid_integration_switches_where_an_independent_event_driven_reference_does():
    """The 5000 N step through its build-up, first hold, the release of its overshoot and the
    hold after: the command times agree to 20 us and the measured force to 0.1 % of the step
    between them (the reference: scipy LSODA at rtol 1e-6; ours: the compiled RODAS4 at 1e-6)."""
    from sehb_cli.model.brake import BrakeModel
    from sehb_cli.resolved import Design
    from sehb_cli.simulate import StepOptions, step_parameters

    spec = Design.of(_switching_spec()).spec
    step, t_end = 5000.0, 0.32
    expected, samples = _reference_commands(spec, step, t_end, 1e-6)
    model = BrakeModel(step_parameters(spec, StepOptions(step=step)))
    ours = switching.integrate(
        model.problem(),
        (0.0, t_end),
        model.initial_state(),
        model.vector,
        np.linspace(0.0, t_end, 3201),
        switching.law_of(spec, step, 0.0),
        switching.timing_of(spec),
        rtol=1e-6,
    )
    assert len(ours.commands) == len(expected) >= 4
    for (t_ours, seats_ours), (t_ref, seats_ref) in zip(ours.commands, expected, strict=True):
        assert t_ours == pytest.approx(t_ref, abs=2e-5)
        assert tuple(int(s) for s in seats_ours) == seats_ref
    # the force: at times between the switchings to 0.1 % of the step, and everywhere (each
    # trajectory interpolated linearly, across the transients after a switching) to 0.5 %
    for t in (0.1, 0.2, 0.25, 0.28, 0.31, t_end):
        reference = np.interp(t, samples[:, 0], samples[:, 1])
        assert np.interp(t, ours.t, ours.signals[:, 0]) == pytest.approx(reference, abs=1e-3 * step)
    force = np.interp(samples[:, 0], ours.t, ours.signals[:, 0])
    assert np.max(np.abs(force - samples[:, 1])) <= 5e-3 * step


# --- the stop and the comparison ------------------------------------------------------------------


@pytest.mark.slow
def test_over_a_stop_the_seats_hold_without_drift_where_the_leaking_spool_valve_runs_out(sehb):
    """The issue's comparison on the prototype from 120 km/h (regression values of this model):
    the switching design's supporting piston drifts less than 1 mm over the hold and stops the
    vehicle; the 4/3 valve with its default leakage drifts +2.86 mm/s onto its end stop."""
    run = sehb("compare-valves", "--json")
    assert run.code == ExitCode.OK, run.err
    spool, seats = json.loads(run.out)["kinds"]
    assert spool["kind"] == "4/3 proportional" and seats["kind"] == "2/2 switching"
    assert spool["stop"]["drift_rate"] == pytest.approx(2.86e-3, rel=0.01)
    assert spool["stop"]["end_stop_from"] == pytest.approx(6.6, abs=0.1) and not spool["stop"]["stopped"]
    assert abs(seats["stop"]["drift"]) < 1e-3 and seats["stop"]["stopped"]
    assert seats["stop"]["switchings_max"] == max(seats["stop"]["switchings"].values()) > 0
    assert seats["step"]["steady"] and seats["step"]["switchings_total"] > 0
    assert seats["passed"] and not spool["passed"]


@pytest.mark.slow
def test_a_stop_fails_the_valves_life_where_the_law_switches_too_often_and_names_its_parameter(write, sehb):
    """``sehb stop`` on the switching prototype: 26 switchings of the busiest valve in the stop
    (regression) times 1e6 required stops exceed 1e7 rated switchings; 1e5 stops pass."""
    worn = sehb(
        "stop",
        write(_switching_prototype(extra_requirements="valve_life_stops = 1e6\n")),
        "--no-compare",
        "--json",
    )
    assert worn.code == ExitCode.CHECK_FAILED, worn.err
    doc = json.loads(worn.out)
    (life,) = [c for c in doc["checks"] if c["name"] == "valve_life"]
    assert not life["passed"] and "[controller] deadband" in life["hint"]
    assert doc["metrics"]["switchings_max"] == max(doc["metrics"]["switchings"].values())
    assert life["value"] == pytest.approx(doc["metrics"]["switchings_max"] * 1e6)
    kept = sehb(
        "stop",
        write(_switching_prototype(extra_requirements="valve_life_stops = 1e5\n")),
        "--no-compare",
        "--json",
    )
    (life,) = [c for c in json.loads(kept.out)["checks"] if c["name"] == "valve_life"]
    assert life["passed"]


@pytest.mark.slow
def test_check_stability_reports_the_switching_limit_cycle_at_every_point(write, sehb):
    """The switching prototype: no limit cycle at any of the 24 points with the default 3 %
    deadband, 2 % removes it too and 1 % cycles (regression values of this model)."""
    run = sehb("check-stability", write(_switching_prototype()), "--json")
    assert run.code == ExitCode.OK, run.err
    doc = json.loads(run.out)
    assert doc["valve_kind"] == "2/2 switching" and doc["stable"] is True
    assert len(doc["limit_cycle"]) == 24
    for point in doc["limit_cycle"]:
        assert {"amplitude", "frequency", "peak_to_peak", "mu", "force", "side"} <= set(point)
        assert point["steady"] and point["peak_to_peak"] < 0.005
    assert doc["deadbands_tried"] == {"0.01": False, "0.02": True, "0.03": True}
    assert doc["deadband_removing_limit_cycle"] == pytest.approx(0.02)


# --- design: the valve kind and the switching law ------------------------------------------------


def _leaky_chamber_spec() -> str:
    """The calibrated prototype with its spool valve's data-sheet leakage, a 60 ml supporting
    chamber (the oil per braking and that leakage over the stop need about 120 ml; the seat
    valves, leak-free, about 43 ml), the accumulators left to the design and no known failures:
    only the valve's kind, its seat valves' size and the law are open besides them."""
    import tomllib

    import tomli_w

    data = tomllib.loads(PROTOTYPE)
    del data["requirements"]["known_failures"], data["accumulators"]
    data["support_cylinder"]["chamber_volume"] = "60 ml"
    return tomli_w.dumps(data)


def test_design_judges_the_seat_valves_after_the_4_3_valve_whose_leakage_the_chamber_cannot_hold(write):
    from sehb_cli import design

    path = write(_leaky_chamber_spec())
    loaded = load_spec(path)
    defaults = design.open_defaults(loaded.defaults, tomllib_read(path))
    assert "valve.kind" in defaults and "valve.seat_nominal_flow" in defaults
    found, fixed = design.candidates(loaded.spec, defaults, loaded.default_sections)
    kinds = [c.valve_kind for c in found]
    assert kinds == sorted(kinds, key=design.VALVE_KINDS.index) and set(kinds) == set(design.VALVE_KINDS)
    (spool,) = [c for c in found if not c.switching]
    assert spool.reason.startswith("sizing: support_chamber_volume")  # the spool's leakage over the stop
    seats = [c for c in found if c.switching]
    assert [round(c.valve_flow * 60000, 6) for c in seats] == list(design.SEAT_CATALOGUE)
    assert all(not c.reason for c in seats)  # leak-free: the same 60 ml chamber holds their oil
    assert "valve.kind" not in fixed


def tomllib_read(path):
    import tomllib

    return tomllib.loads(path.read_text(encoding="utf-8"))


def test_design_keeps_a_valve_kind_and_a_law_the_spec_states(write):
    from sehb_cli import design

    text = _leaky_chamber_spec().replace("[valve]\n", '[valve]\nkind = "4/3 proportional"\n', 1)
    path = write(text)
    loaded = load_spec(path)
    defaults = design.open_defaults(loaded.defaults, tomllib_read(path))
    assert "valve.kind" not in defaults
    found, fixed = design.candidates(loaded.spec, defaults, loaded.default_sections)
    assert {c.valve_kind for c in found} == {"4/3 proportional"} and "valve.kind" in fixed
    text = _leaky_chamber_spec().replace("[controller]\n", "[controller]\ndeadband = 0.05\n", 1)
    path = write(text, "law.toml")
    defaults = design.open_defaults(load_spec(path).defaults, tomllib_read(path))
    assert "controller.deadband" not in defaults and "controller.switching_law" in defaults


def test_tune_refuses_the_seat_valves_and_names_what_chooses_their_law(write, sehb):
    run = sehb("tune", write(_switching_prototype()))
    assert run.code == ExitCode.BAD_INPUT
    (line,) = [x for x in run.err.splitlines() if x.startswith("error:")]
    assert "valve.kind" in line and "sehb design chooses the law" in line and "check-stability" in line
    assert "Traceback" not in run.err


@pytest.mark.slow
def test_design_chooses_the_seat_valves_where_the_4_3_valve_leaks_and_the_gate_passes_it(
    write, sehb, tmp_path
):
    """End to end: the spool valve fails the sizing's chamber (its leakage over the stop); the
    search goes on to the seat valves, ranks the three-level laws on the stop and writes the
    first that the gate passes; sehb check passes the written spec (exit 0)."""
    from sehb_cli.design import SWITCHING_LAWS, law_label

    out = tmp_path / "designed.toml"
    run = sehb("design", write(_leaky_chamber_spec()), "-o", out, "--json", timeout=600)
    assert run.code == ExitCode.OK, run.out + run.err
    doc = json.loads(run.out)
    chosen = doc["chosen"]
    assert chosen["valve_kind"] == "2/2 switching" and chosen["passed"]
    assert doc["candidates"][0]["valve_kind"] == "4/3 proportional"
    assert "support_chamber_volume" in doc["candidates"][0]["reason"]
    laws = chosen["switching_laws"]
    assert {law_label(law) for law in laws} == {law_label(law) for law in SWITCHING_LAWS}
    passing = [law for law in laws if law["passed"]]
    # ranked: the stop's passing laws by the busiest valve's switchings, the gate's choice among them
    assert [law["switchings_max"] for law in passing] == sorted(law["switchings_max"] for law in passing)
    assert law_label(chosen["controller"]) in {law_label(law) for law in passing if law.get("gate")}
    written = out.read_text(encoding="utf-8")
    assert 'kind = "2/2 switching"' in written
    check = sehb("check", out)
    assert check.code == ExitCode.OK, check.out
