"""sehb tune and sehb design: the controller for given hardware, the hardware for given requirements."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pytest
from conftest import printed_spec, printed_text

from sehb_cli.errors import ExitCode
from sehb_cli.io import load_spec, parse_toml, prototype_text

DATA = Path(__file__).resolve().parent / "data"


def test_scheduled_controller_needs_its_reference_mu(sehb, write):
    text = prototype_text().replace('type = "P"', 'type = "scheduled"')
    run = sehb("simulate", write(text), "--step", "5000N")
    assert run.code == ExitCode.BAD_INPUT
    assert "controller" in run.err and "mu_ref" in run.err and len(run.err.strip().splitlines()) == 1


def test_tuned_document_drops_known_failures_now_met():
    from sehb_cli import tune

    raw = parse_toml(prototype_text(), "prototype")
    raw["requirements"]["known_failures"] = {
        "gain_margin": "was unstable",
        "step_6073N.no_oscillation": "was hunting",
    }

    class Chosen:
        controller = {"type": "P", "gain": 3e-4}

    class Result:
        chosen = Chosen()

    kept = tune.tuned_document(Result(), raw, {"gain_margin": "still"})
    assert kept["controller"] == {"type": "P", "gain": 3e-4}
    assert set(kept["requirements"]["known_failures"]) == {"gain_margin"}
    none_left = tune.tuned_document(Result(), raw, {})
    assert "known_failures" not in none_left["requirements"]
    assert raw["requirements"]["known_failures"]  # the input is not changed


def test_design_names_conflicting_requirements(sehb, write):
    """A stopping distance that needs more adhesion than adhesion_limit allows: exit 1, naming the
    distance it would take and the limit it would need."""
    text = (
        (DATA / "metro-requirements.toml")
        .read_text()
        .replace('stopping_distance = "300 m"', 'stopping_distance = "200 m"\nadhesion_limit = 0.15')
    )
    run = sehb("design", write(text), "--json")
    assert run.code == ExitCode.CHECK_FAILED
    doc = json.loads(run.out)
    assert not doc["passed"] and doc["candidates"] == []
    (conflict,) = doc["conflicts"]
    assert "requirements.stopping_distance >=" in conflict and "requirements.adhesion_limit >=" in conflict


def test_design_candidates_follow_the_objective_and_keep_given_fields():
    """Candidates ranked by valve kind (the 4/3 valve's first, where the spec leaves the kind
    open), then valve size, then supporting bore, then supporting pressure."""
    from sehb_cli.design import VALVE_KINDS, candidates

    loaded = load_spec(DATA / "metro-requirements.toml")
    found, fixed = candidates(loaded.spec, loaded.defaults, loaded.default_sections)
    assert fixed == []
    inf = float("inf")
    keys = [
        (
            VALVE_KINDS.index(c.valve_kind),
            c.valve_flow,
            c.valve_frequency,
            c.support[0] if c.support else inf,
            c.support_pressure or inf,
        )
        for c in found
    ]
    assert {c.valve_kind for c in found} == set(VALVE_KINDS)
    assert keys == sorted(keys)
    assert {c.gear_ratio for c in found} >= {1.4, 1.8, 2.5}
    sized = [c for c in found if not c.reason]
    assert sized and all(c.support_pressure <= 100e5 for c in sized)


def test_design_keeps_what_the_spec_gives(write):
    from sehb_cli.design import candidates

    text = (DATA / "metro-requirements.toml").read_text() + "\n[calliper]\ngear_ratio = 2.0\n"
    loaded = load_spec(write(text))
    found, fixed = candidates(loaded.spec, loaded.defaults, loaded.default_sections)
    assert fixed == ["calliper.gear_ratio"]
    assert {c.gear_ratio for c in found} == {2.0}


def _paper_requirements() -> str:
    """The prototype with its cylinders' bores, rods and spring force left out, max_pressure 80 bar
    (the paper's 79.3 bar on the 40/25 annulus), and a leak-free valve."""
    lines = []
    skip = False
    for line in printed_text().splitlines():
        if line.startswith("["):
            skip = line.strip() in ("[support_cylinder]", "[actuator]")
        elif skip and line.startswith(("bore", "rod", "spring_force")):
            continue
        lines.append(line)
    text = "\n".join(lines).replace("[requirements]\n", '[requirements]\nmax_pressure = "80 bar"\n', 1) + "\n"
    # the paper sizes for a leak-free valve (its 38 ml chamber has no reserve for the spool's leakage)
    return re.sub(r'(?m)^leakage = "[^"]*"', "leakage = 0", text)


@pytest.mark.heavy(10)
def test_design_gives_back_the_paper_cylinders(sehb, write):
    """The paper's requirements with its gear ratio and valve fixed: the search's first candidate is
    the paper's 40/25 and 80/50 with a spring above the moment balance of Eq. 11. The gate then
    rejects it (a finding): at mu_max the step's pressure peak when the accumulator goes on block
    exceeds the static 80 bar the paper sized for."""
    from sehb_cli.design import candidates

    path = write(_paper_requirements())
    loaded = load_spec(path)
    found, fixed = candidates(loaded.spec, loaded.defaults, loaded.default_sections)
    assert {c.gear_ratio for c in found} == {1.8} and "calliper.gear_ratio" in fixed
    first = found[0]
    assert first.support == pytest.approx((0.040, 0.025)) and first.actuator == pytest.approx((0.080, 0.050))
    from sehb_cli.sizing import size

    required = size(first.spec).value("actuator_spring_force_required")
    assert first.spring_force >= required and not first.reason
    run = sehb("design", path, "--json")
    doc = json.loads(run.out)
    assert run.code in (ExitCode.OK, ExitCode.CHECK_FAILED)
    judged = doc["candidates"][0]
    assert judged["support_cylinder"] == pytest.approx([0.040, 0.025])
    assert "pressure peaks" in judged["reason"] and "max_pressure 80 bar" in judged["reason"]


@pytest.mark.slow
@pytest.mark.parametrize("name", ["tram", "light-rail", "metro", "regional"])
def test_design_from_requirements_passes_the_gate(sehb, tmp_path, name):
    out = tmp_path / f"{name}.toml"
    run = sehb("design", DATA / f"{name}-requirements.toml", "-o", out, timeout=600)
    assert run.code == ExitCode.OK, run.out + run.err
    check = sehb("check", out)
    assert check.code == ExitCode.OK, check.out


@pytest.mark.slow
def test_tune_writes_a_spec_the_gate_passes_with_only_the_hardware_findings(sehb, tmp_path):
    """On the calibrated prototype tune exits 1 (no gain settles every case in 0.5 s, and none holds
    the brake over the stop) and writes the spec with the gain it recommends: the gate passes it,
    with the known failures no controller can change: the sizing's accumulator_retraction (by
    volume and by pressure) and the spool valve's leakage (the chamber, the bound over the stop,
    the stop's hold). The tuned spec keeps exactly those, each still failing."""
    out = tmp_path / "tuned.toml"
    run = sehb("tune", "-o", out, timeout=600)
    assert run.code == ExitCode.CHECK_FAILED, run.err
    assert (
        sum("holds the brake over the stop" in n for n in json.loads(sehb("tune", "--json").out)["notices"])
        == 1
    )
    check = sehb("check", out, "--json")
    assert check.code == ExitCode.OK
    (design,) = json.loads(check.out)["designs"]
    leak = ["gain_margin_hold", "support_chamber_volume", "stop.hold_end_stop", "stop.hold_force"]
    leak += ["stop.hold_hunting", "stop.stopping_distance", "stop.stroke_reserve"]
    assert design["passed"] and sorted(design["known_failures"]) == sorted(
        ["accumulator_retraction", "accumulator_retraction_pressure", *leak]
    )
    assert sehb("tune", "-o", out).code == ExitCode.BAD_INPUT  # not overwritten without --force


@pytest.mark.xdist_group("prototype-stability")  # the printed prototype's check: test_stability's
def test_the_schedule_holds_the_bound_over_mu():
    """The loop gain grows with mu; a gain scheduled on the estimated mu holds it: the verified bound
    of the schedule (in units of its gain at mu_ref = mu_min) is nearly flat over the envelope and
    wider than the fixed gain's, whose bound falls about as 1 / mu (verified on the nonlinear model;
    on the prototype as printed, where the loop is stiff)."""
    from sehb_cli import stability, tune

    spec = printed_spec()
    fixed = stability.check(spec)  # as test_stability checks it: computed once (conftest)
    lo = fixed.mu_range[0]
    scheduled = stability.check(
        tune.with_controller(spec, {"type": "scheduled", "gain": 0.9e-3, "mu_ref": round(lo, 3)}), seal=False
    )
    forward = sorted((v for v in fixed.verified if v.side == "forward"), key=lambda v: v.mu)
    forward_s = sorted((v for v in scheduled.verified if v.side == "forward"), key=lambda v: v.mu)
    assert forward[0].gain_max / forward[-1].gain_max > 2.0  # fixed: falls with mu
    assert max(v.gain_max for v in forward_s) / min(v.gain_max for v in forward_s) < 1.3  # flat
    assert scheduled.gain_max > 1.8 * fixed.gain_max  # the wider stable range


@pytest.mark.slow
def test_tune_names_the_case_that_settles_at_no_gain():
    """On the calibrated prototype no gain below the onset settles every case within 0.5 s
    (regression): the notice names the one that settles at no gain tried, reverse travel at mu_min,
    where the full bore carries the force and the self-energisation builds slowly."""
    from sehb_cli import tune

    result = tune.tune(load_spec().spec)
    assert not result.chosen.feasible
    (note,) = [n for n in result.notices if "no gain both settles" in n]
    assert "not in time: reverse travel, mu 0.292" in note and "forward" not in note


def test_design_chooses_the_hydraulic_chain_it_sizes():
    """The chain each candidate carries follows its rules (R10 sizes, 1.25 times the oil needed, the
    precharge at the retraction pressure rounded up to 1 bar), and its sizing passes every chain
    check; the released state is the one its accumulator's last retraction leaves."""
    import math

    from sehb_cli.design import candidates
    from sehb_cli.physics.brake import preferred_number
    from sehb_cli.sizing import size

    loaded = load_spec(DATA / "metro-requirements.toml")
    found, _ = candidates(loaded.spec, loaded.defaults, loaded.default_sections, ratios=(2.2,))
    c = next(x for x in found if not x.reason)
    chain, spec = c.chain, c.spec
    assert set(chain) == {
        "support_cylinder.chamber_volume",
        "accumulators.high_pressure_capacity",
        "accumulators.high_pressure_gas_volume",
        "accumulators.high_pressure_precharge",
        "accumulators.low_pressure_capacity",
        "accumulators.low_pressure_gas_volume",
    }
    v = {name: q.value for name, q in size(spec).quantities.items()}
    atm = 1.013e5
    # by hand, from the chain of the chosen design
    assert chain["accumulators.high_pressure_precharge"] == math.ceil(v["retraction_pressure"] / 1e5) * 1e5
    cap = preferred_number(1.25 * v["hp_retraction_volume"])
    assert chain["accumulators.high_pressure_capacity"] == pytest.approx(cap)
    p0, pc = chain["accumulators.high_pressure_precharge"] + atm, v["hp_charge_pressure"] + atm
    assert chain["accumulators.high_pressure_gas_volume"] == pytest.approx(
        preferred_number(1.0001 * cap / (1 - (p0 / pc) ** (1 / 1.4)))
    )
    per_braking = v["actuator_oil_volume"] + cap
    assert v["support_leak_reserve"] > 0  # the spool valve's leakage over the stop
    assert chain["support_cylinder.chamber_volume"] == pytest.approx(
        preferred_number(1.25 * (per_braking + v["support_leak_reserve"]) / 0.95)
    )
    headroom = 3.013e5 * (1 / 5.013e5 - 1 / 6.013e5)  # 2 bar precharge, 4 bar initial, 5 bar full
    assert chain["accumulators.low_pressure_gas_volume"] == pytest.approx(
        preferred_number(1.25 * v["lp_return_volume"] / headroom)
    )
    checks = {k.name: k for k in size(spec).checks}
    for name in (
        "support_chamber_volume",
        "accumulator_retraction",
        "accumulator_retraction_pressure",
        "lp_tank_capacity",
    ):
        assert checks[name].passed, name
    assert spec.accumulators.high_pressure_initial == pytest.approx(v["hp_released_pressure"])


def test_design_keeps_the_accumulator_a_spec_states(write):
    from sehb_cli.design import candidates

    text = (
        DATA / "metro-requirements.toml"
    ).read_text() + '\n[accumulators]\nhigh_pressure_capacity = "8 ml"\n'
    loaded = load_spec(write(text))
    found, _ = candidates(loaded.spec, loaded.defaults, loaded.default_sections, ratios=(2.2,))
    c = next(x for x in found if x.spec is not None)
    assert (
        "accumulators.high_pressure_capacity" not in c.chain and "support_cylinder.chamber_volume" in c.chain
    )
    assert c.spec.accumulators.high_pressure_capacity == pytest.approx(8e-6)


def _candidate(label: str, gain_perf: float, not_in_time: list[str]):
    from sehb_cli import tune

    case = {"case": "mu_min", "settling_time": 0.4, "overshoot_braking": 0.07, "peak_support_pressure": 9e6}
    candidate = tune.Candidate(label, {"type": "P", "gain": 2.4e-3}, 2.4e-3, gain_perf, 3.0e-3, None, [case])
    candidate.not_in_time = not_in_time
    return candidate


def test_tune_says_in_words_what_k_perf_none_is():
    """The report printed "none..0.00299" for K_perf and "-" for the margins without saying why:
    a line under the table says, for each controller without one, the gains searched, the
    requirement none met, the cases that met it at no gain, and the gain chosen instead."""
    from types import SimpleNamespace

    from rich.console import Console

    from sehb_cli.views.tune import render_tune

    slow = "reverse travel, mu 0.292, 6,073 N"
    none = _candidate("fixed P gain", math.inf, [slow])
    found = _candidate("scheduled gain K mu_ref / mu_hat", 1.0e-3, [])
    result = SimpleNamespace(settling_time=0.5, candidates=[none, found], chosen=none, notices=[])
    console = Console(record=True, width=80)
    render_tune(console, result, "spec.toml")
    text = " ".join(console.export_text().split())
    assert (
        "fixed P gain, K_perf none: no gain from 7.5e-05 to 0.00273 1/N (K_max / 40 to K_max / 1.1) "
        f"settles within 0.5 s and stays steady in every case checked (not in time: {slow}); K is then "
        "K_max / 1.25 (K/K_perf and K_max/K_perf: -)"
    ) in text
    assert text.count("K_perf none") == 1  # not for the controller that has one


def test_tune_json_takes_numpy_values():
    """sehb tune --json on configs/light-rail-vehicle.toml ended in an internal error (exit 4:
    "Object of type bool is not JSON serializable"): K_perf came from numpy's grid."""
    import numpy as np

    from sehb_cli.commands.frame import finite

    candidate = _candidate("fixed P gain", np.float64(1.0e-3), [])
    json.dumps(finite(candidate.to_dict()))
    assert type(candidate.feasible) is bool


def test_tune_says_when_each_case_settles_at_some_gain_but_none_at_all():
    """As for the printed prototype's fixed gain: no case fails at every gain searched, yet no gain
    settles them all; the line says so instead of naming no case."""
    from types import SimpleNamespace

    from rich.console import Console

    from sehb_cli.views.tune import render_tune

    none = _candidate("fixed P gain", math.inf, [])
    result = SimpleNamespace(settling_time=0.5, candidates=[none], chosen=none, notices=[])
    console = Console(record=True, width=80)
    render_tune(console, result, "spec.toml")
    text = " ".join(console.export_text().split())
    assert "in every case checked (each case does at some gain, no gain in all); K is then" in text
