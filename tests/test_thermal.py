"""Disc thermal load: the laws, the coupled stop and the duty against closed forms; `sehb duty`."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from conftest import ROOT, with_leakage

from sehb_cli import duty, stop
from sehb_cli.errors import ExitCode, SpecError, ValidityError
from sehb_cli.io import load_spec
from sehb_cli.model import core
from sehb_cli.physics import thermal
from sehb_cli.physics.brake import GRAVITY

METRO = ROOT / "configs" / "metro-car.toml"
SPEED = 40 / 3.6
COOLING = dict(
    area_convection=1.0,
    h_still=5.0,
    h_reference=50.0,
    reference_speed=120 / 3.6,
    exponent=0.8,
    emissivity=0.6,
    area_radiation=0.68,
)


# --- the laws ------------------------------------------------------------------------------------


def test_heat_partition_charron():
    """gamma = 1 / (1 + sqrt(e_pad / e_disc)): one half for equal effusivities (regression: the
    prototype's steel disc and organic pad give 0.887)."""
    assert thermal.heat_partition(7854, 434, 60.5, 7854, 434, 60.5) == pytest.approx(0.5)
    assert thermal.heat_partition(7854, 434, 60.5, 2500, 900, 1.5) == pytest.approx(0.8866, abs=1e-4)
    # a pad four times the disc's effusivity squared takes two thirds
    assert thermal.heat_partition(1.0, 1.0, 1.0, 4.0, 1.0, 1.0) == pytest.approx(1 / 3)


def test_convection_grows_with_speed():
    h = [thermal.convection_coefficient(v, 5.0, 50.0, 120 / 3.6, 0.8) for v in (0.0, 10.0, 120 / 3.6, 50.0)]
    assert h[0] == 5.0 and h[2] == pytest.approx(55.0)
    assert h == sorted(h)
    assert h[1] == pytest.approx(5.0 + 50.0 * (10 / (120 / 3.6)) ** 0.8)


def test_cooling_power_newton_and_stefan_boltzmann():
    amb = 293.15
    assert thermal.cooling_power(amb, amb, 10.0, **COOLING) == 0.0
    no_radiation = dict(COOLING, emissivity=0.0)
    # [INC] Eq. 1.3a: h A dT at standstill, 5 W/(m^2 K) x 1 m^2 x 100 K
    assert thermal.cooling_power(amb + 100, amb, 0.0, **no_radiation) == pytest.approx(500.0)
    radiation = thermal.cooling_power(600.0, amb, 0.0, **dict(COOLING, h_still=0.0))
    assert radiation == pytest.approx(0.6 * 5.670374419e-8 * 0.68 * (600.0**4 - amb**4))  # [INC] Eq. 1.7


def test_steady_temperature_balances_the_heat():
    q = 26_000.0
    t = thermal.steady_temperature(q, 293.15, 22.2, *COOLING.values())
    assert thermal.cooling_power(t, 293.15, 22.2, **COOLING) == pytest.approx(q, rel=1e-9)
    assert 700 < t < 800  # regression: 750 K for the prototype's drag


def test_fade_factor():
    onset, rate, floor = 473.15, 1.5e-3, 0.6
    assert thermal.fade_factor(400.0, onset, rate, floor) == 1.0
    assert thermal.fade_factor(onset + 100, onset, rate, floor) == pytest.approx(0.85)
    assert thermal.fade_factor(onset + 1000, onset, rate, floor) == floor
    assert thermal.fade_factor(onset + 1000, onset, 0.0, floor) == 1.0  # off


def test_two_nodes_conserve_energy():
    """m_s c dT_s/dt + m_b c dT_b/dt = q_in - Q(T_s): the conduction between the nodes cancels."""
    args = dict(
        mass=120.0, specific_heat=434.0, conductivity=60.5, density=7854.0, depth=5e-3, ring_area=0.46
    )
    cooling = dict(COOLING)
    cooling["ambient"] = 293.15
    ds, db, q = thermal.disc_node_rates(450.0, 380.0, 150e3, 20.0, *args.values(), *cooling.values())
    m_s = thermal.surface_mass(7854.0, 0.46, 5e-3)
    assert (m_s * ds + (120.0 - m_s) * db) * 434.0 == pytest.approx(150e3 - q, rel=1e-12)
    assert db > 0 and q > 0


def test_surface_depth_matches_the_semi_infinite_solid():
    """[INC] Eq. 5.59 at x = 0: the 5 mm layer's steady rise q delta / k is the semi-infinite solid's
    surface rise after about 1.1 s."""
    t = thermal.penetration_time(5e-3, 60.5, 7854.0, 434.0)
    assert t == pytest.approx(1.106, abs=1e-3)
    q, k, alpha = 1e6, 60.5, 60.5 / (7854.0 * 434.0)
    assert 2 * q * math.sqrt(alpha * t / math.pi) / k == pytest.approx(q * 5e-3 / k)


# --- the coupled stop --------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def metro_stop():
    spec = load_spec(METRO).spec
    s = stop.setup(spec, stop.StopOptions(speed=SPEED))
    return s, stop.run(s)


def test_short_stop_heats_the_disc_as_the_adiabatic_closed_form(metro_stop):
    """A 7 s stop: the mean disc temperature rises by gamma E / (m c) less the little the air takes."""
    s, run = metro_stop
    m, p = run.metrics, s.params
    rise = m["final_disc_temperature"] - m["initial_disc_temperature"]
    adiabatic = thermal.adiabatic_rise(
        m["energy_per_disc"], p.disc_mass, p.disc_specific_heat, p.heat_partition
    )
    assert rise == pytest.approx(adiabatic, rel=1e-2)
    assert rise < adiabatic  # cooling takes some
    assert m["peak_disc_temperature"] > m["peak_disc_bulk_temperature"] > m["initial_disc_temperature"]


def test_energy_balance_of_the_coupled_stop(metro_stop):
    """m c (T_mean,end - T_0) = gamma E - the heat the air took: the state E, the integrated heat
    input and cooling signals, and the node temperatures agree."""
    s, run = metro_stop
    m, p = run.metrics, s.params
    assert m["disc_heat"] == pytest.approx(p.heat_partition * m["energy_per_disc"], rel=2e-3)
    stored = (
        p.disc_mass * p.disc_specific_heat * (m["final_disc_temperature"] - m["initial_disc_temperature"])
    )
    assert stored == pytest.approx(m["disc_heat"] - m["disc_cooling_heat"], rel=2e-3)


def test_fade_of_a_hot_disc_lowers_mu_in_the_stop():
    """With fade on and a disc above the onset, the model's mu is the cold model's times the fade
    factor of the surface temperature; the SEHB still holds its force."""
    spec = load_spec(METRO).spec
    s = stop.setup(spec, stop.StopOptions(speed=SPEED, friction="constant", mu=0.4))
    hot = dataclasses.replace(
        s.params, initial_temperature=673.15, fade_onset=473.15, fade_rate=1e-3, fade_floor=0.5
    )
    run = stop.run(dataclasses.replace(s, params=hot))
    t_s = run.states[:, core.T_SURFACE]
    expected = 0.4 * np.maximum(1 - 1e-3 * (t_s - 473.15), 0.5)
    assert np.allclose(run.signals["mu"], expected, rtol=1e-12)
    assert run.signals["mu"][-1] < 0.4 * 0.81
    cold = stop.run(s)
    assert run.metrics["stopping_distance"] == pytest.approx(cold.metrics["stopping_distance"], rel=0.01)


# --- the duty -------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def prototype_spec():
    return load_spec().spec


@pytest.fixture(scope="module")
def prototype_duty(prototype_spec):
    return duty.duty(prototype_spec, duty.DutyOptions())


def test_duty_first_stop_energy_and_adiabatic_rise(prototype_duty):
    """The first of ten stops from 120 km/h: the energy is the kinetic energy (rotating masses
    included) plus the gradient's work, and the disc's mean rises by about gamma E / (m c)."""
    ds = prototype_duty.setup
    first = prototype_duty.stops["sehb"][0]
    k_r, slope, t_e = ds.spec.vehicle.rotary_inertia_factor, ds.spec.requirements.slope, ds.response_time
    acc = GRAVITY * slope / k_r  # the coast to t_e, brake released
    v1 = ds.plan.stop_speed + acc * t_e
    coast = ds.plan.stop_speed * t_e + 0.5 * acc * t_e**2
    energy = 0.5 * k_r * ds.mass_per_disc * (v1**2 - core.STOP_SPEED**2)
    energy += ds.mass_per_disc * GRAVITY * slope * (first["stopping_distance"] - coast)
    assert first["energy_per_disc"] == pytest.approx(energy, rel=2e-3)
    closed = prototype_duty.closed_forms()
    rise = first["temperature_at_standstill"] - ds.initial_temperature
    # a 29 s stop: the air takes 2.5 % of the heat (at 55 W/(m^2 K) from 120 km/h, from a friction
    # surface up to 70 K above the mean; 1.6 % with the two-node model's cooler surface)
    assert rise == pytest.approx(closed["adiabatic_rise_first_stop"], rel=0.035)
    assert rise < closed["adiabatic_rise_first_stop"]
    assert 45 < rise < 47  # regression: 45.9 K (adiabatic 46.7 K)


def test_duty_sehb_holds_the_distance_the_conventional_loses_it(prototype_duty):
    sehb = [r["stopping_distance"] for r in prototype_duty.stops["sehb"]]
    conv = [r["stopping_distance"] for r in prototype_duty.stops["conventional"]]
    assert max(sehb) - min(sehb) < 0.01 * min(sehb)
    assert np.all(np.diff(conv) > -1e-3) and conv[-1] > 1.3 * conv[0]  # never shorter (to 1 mm)
    temps = [r["temperature_at_command"] for r in prototype_duty.stops["sehb"]]
    assert temps == sorted(temps)
    # each stop heats by less than the adiabatic rise: the dwell cools
    rise_all = (
        prototype_duty.stops["sehb"][-1]["temperature_at_standstill"]
        - prototype_duty.setup.initial_temperature
    )
    assert rise_all < prototype_duty.closed_forms()["adiabatic_rise_all_stops"]
    assert prototype_duty.passed


def test_drag_settles_at_the_steady_closed_form(prototype_spec):
    """A long drag at a held speed: the disc settles where gamma P equals the cooling."""
    result = duty.duty(prototype_spec, duty.DutyOptions(stops=0, drag_distance=200e3, fade="none"))
    drag = result.drag["sehb"]
    assert drag["final_surface_temperature"] == pytest.approx(drag["steady_temperature_sehb"], abs=0.5)
    assert drag["final_mean_temperature"] == pytest.approx(drag["steady_temperature_sehb"], abs=0.5)
    assert drag["force_held_final"] == pytest.approx(1.0)
    conv = result.drag["conventional"]
    assert conv["force_held_final"] == pytest.approx(1.0, abs=1e-3)  # no fade: it holds too


def test_self_energisation_lost_to_fade_fails_the_duty(prototype_spec):
    """A lining that fades to a fifth of its mu passes below mu_required: the SEHB's check fails."""
    spec = prototype_spec.model_copy(
        update={
            "friction": prototype_spec.friction.model_copy(
                update={"fade_rate": 5e-3, "fade_onset": 323.15, "fade_floor": 0.2}
            )
        }
    )
    result = duty.duty(spec, duty.DutyOptions(stops=4, drag_distance=0.0, fade="spec"))
    check = {c.name: c for c in result.checks}["duty_self_energisation"]
    assert not check.passed and not result.passed


def test_duty_matches_the_coupled_stop(metro_stop):
    """One duty stop (the force-source brake, its force stepped on at the stop's t_e) against the
    whole brake model of sehb stop: the same heat per joule; the distance and energy differ by the
    3 % the metro car's centring springs add to its deceleration (test_stop)."""
    s, run = metro_stop
    m = run.metrics
    spec = load_spec(METRO).spec
    options = duty.DutyOptions(
        stops=1, stop_speed=SPEED, drag_distance=0.0, fade="none", response_time=m["equivalent_response_time"]
    )
    one = duty.duty(spec, options).stops["sehb"][0]
    rise, rise_full = (one["temperature_at_standstill"] - 293.15, m["final_disc_temperature"] - 293.15)
    assert rise / one["energy_per_disc"] == pytest.approx(rise_full / m["energy_per_disc"], rel=2e-3)
    assert one["stopping_distance"] == pytest.approx(m["stopping_distance"], rel=0.05)
    assert one["stopping_distance"] > m["stopping_distance"]  # the full model brakes 3 % harder
    assert one["energy_per_disc"] == pytest.approx(m["energy_per_disc"], rel=0.02)


def test_bad_duty_options_are_refused():
    for options, name in (
        (duty.DutyOptions(stops=-1), "--stops"),
        (duty.DutyOptions(dwell=-1.0), "--dwell"),
        (duty.DutyOptions(drag_slope=0.5), "--drag-slope"),
        (duty.DutyOptions(fade="wet"), "--fade"),  # type: ignore[arg-type]
    ):
        with pytest.raises(ValidityError, match=name):
            options.validate()


# --- spec and command line -----------------------------------------------------------------------------


def test_thermal_spec_defaults_and_units(write):
    from conftest import minimal_spec

    text = minimal_spec(extra_requirements='max_disc_temperature = "400 degC"\n')
    text += '\n[thermal]\ndisc_mass = "150 kg"\n\n[duty]\nstops = 3\ndwell = "2 min"\n'
    loaded = load_spec(write(text))
    spec = loaded.spec
    assert spec.requirements.max_disc_temperature == pytest.approx(673.15)
    assert spec.thermal.disc_mass == 150.0 and spec.thermal.specific_heat == 434.0  # rest from the prototype
    assert spec.duty is not None and spec.duty.dwell == 120.0
    assert "duty" not in loaded.default_sections
    assert load_spec(write(minimal_spec(), "plain.toml")).spec.duty is None  # stated only


@pytest.mark.parametrize(
    ("section", "message"),
    [
        ('[thermal]\ndisc_mass = "-3 kg"\n', "thermal.disc_mass"),
        ('[thermal]\nambient_temperature = "3 m"\n', "thermal.ambient_temperature"),
        ('[thermal]\nring_inner_diameter = "700 mm"\n', "ring_inner_diameter"),
        # a bare 20 meant in degC is 20 K: refused (200 to 400 K), it ran a duty at -253 degC
        ("[thermal]\nambient_temperature = 20\n", "thermal.ambient_temperature: 20 K is outside"),
        ("[thermal]\ninitial_temperature = 20\n", "thermal.initial_temperature: 20 K is outside"),
        ('[thermal]\ninitial_temperature = "-74 degC"\n', "200 to 1500 K"),
        ("[duty]\nstop = 3\n", "duty.stop"),
        ('[friction]\nfade_rate = "-1 1/K"\n', "friction.fade_rate"),
    ],
)
def test_bad_thermal_fields_name_the_field(write, section, message):
    from conftest import minimal_spec

    assert load_spec(write(minimal_spec() + '\n[thermal]\nambient_temperature = "-73 degC"\n', "cold.toml"))

    with pytest.raises(SpecError, match=message):
        load_spec(write(minimal_spec() + "\n" + section))


def test_cli_duty_files_json_and_exit_codes(sehb, tmp_path, write):
    csv, png = tmp_path / "duty.csv", tmp_path / "duty.png"
    run = sehb("duty", "--stops", "2", "--drag-distance", "2 km", "--json", "--csv", csv, "--plot", png)
    assert run.code == ExitCode.OK, run.err
    doc = json.loads(run.out)
    assert len(doc["stops"]["sehb"]) == 2 and doc["drag"]["conventional"] is not None
    assert doc["peak_disc_temperature"]["sehb"] > 293.15
    assert {c["name"] for c in doc["checks"]} == {"duty_stopping_distance", "duty_self_energisation"}
    assert "stop 2/2" in run.err  # progress on stderr
    header = csv.read_text().splitlines()[0]
    assert header.startswith("t [s],brake [1]") and "disc_surface_temperature [K]" in header
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    again = sehb("duty", "--stops", "1", "--csv", csv)
    assert again.code == ExitCode.BAD_INPUT and "--force" in again.err
    # a limit the duty exceeds: exit 1, and the terminal report fits 80 columns
    from conftest import PROTOTYPE

    hot = write(
        PROTOTYPE.read_text().replace(
            'deceleration = "1.2 m/s^2"', 'deceleration = "1.2 m/s^2"\nmax_disc_temperature = "100 degC"'
        )
    )
    failed = sehb("duty", hot, "--stops", "3", "--drag-slope", "0")
    assert failed.code == ExitCode.CHECK_FAILED, failed.err
    assert "duty_disc_temperature" in failed.out and "FAIL" in failed.out
    plot_lines = failed.out.split("limit (-)")[1].splitlines()[1:14]
    assert plot_lines and max(len(line) for line in plot_lines) <= 80
    assert any(set(line.split("|")[1]) >= {"-"} for line in plot_lines if line.count("|") == 2)
    # with no limit stated, the legend names none (it said "limit (-)" with no line drawn)
    plain = sehb("duty", "--stops", "1", "--drag-slope", "0")
    assert "SEHB (#), conventional (+)" in plain.out and "limit (-)" not in plain.out


@pytest.mark.parametrize(
    ("args", "field"),
    [
        (("--fade", "wet"), "--fade"),
        (("--dwell", "3 m"), "--dwell"),
        (("--stops", "-2"), "--stops"),
        (("--drag-slope", "20 %"), "--drag-slope"),
    ],
)
def test_cli_duty_bad_options(args, field):
    from typer.testing import CliRunner

    from sehb_cli.cli import app

    result = CliRunner().invoke(app, ["duty", *args])
    assert result.exit_code == ExitCode.BAD_INPUT, result.output
    assert field in result.output


def test_cli_stop_reports_disc_temperatures(sehb):
    # at mu_min: at mu_max the metro car's stop fails its pressure peak (a known failure)
    run = sehb("stop", METRO, "--speed", "40 km/h", "--mu", "0.3", "--no-compare", "--json")
    assert run.code == ExitCode.OK, run.err
    m = json.loads(run.out)["metrics"]
    for key in (
        "peak_disc_temperature",
        "peak_disc_bulk_temperature",
        "final_disc_temperature",
        "energy_per_disc",
        "peak_power_per_disc",
    ):
        assert m[key] is not None
    assert m["peak_disc_temperature"] > m["final_disc_temperature"] > 293.15
    text = sehb("stop", METRO, "--speed", "40 km/h", "--no-compare")
    assert "Disc friction surface, peak" in text.out and "degC" in text.out


@pytest.mark.slow
def test_gate_runs_the_thermal_group_when_the_spec_states_a_duty(sehb, write):
    """sehb check: a [duty] adds the thermal group (a limit the duty exceeds fails it); without one,
    the group is empty."""
    text = METRO.read_text().replace(
        'max_pressure = "100 bar"', 'max_pressure = "100 bar"\nmax_disc_temperature = "60 degC"'
    )
    hot = write(text + '\n[duty]\nstops = 3\ndwell = "60 s"\ndrag_distance = "1 km"\n', "hot.toml")
    run = sehb("check", hot, METRO, "--json", timeout=300)
    assert run.code == ExitCode.CHECK_FAILED, run.err
    designs = {d["source"]: d for d in json.loads(run.out)["designs"]}
    thermal_reqs = {r["name"]: r for r in designs[str(hot)]["requirements"] if r["group"] == "thermal"}
    assert set(thermal_reqs) == {"duty_disc_temperature", "duty_stopping_distance", "duty_self_energisation"}
    assert not thermal_reqs["duty_disc_temperature"]["passed"]
    assert (
        thermal_reqs["duty_stopping_distance"]["passed"] and thermal_reqs["duty_self_energisation"]["passed"]
    )
    assert designs[str(METRO)]["passed"]
    assert not [r for r in designs[str(METRO)]["requirements"] if r["group"] == "thermal"]


@pytest.mark.parametrize(
    ("depth", "valid"),
    [("5 mm", True), ("29 mm", True), ("31 mm", False)],  # the surface node below 90 % of 120 kg: 29.8 mm
)
def test_surface_depth_limit_both_sides(write, depth, valid):
    from conftest import minimal_spec

    path = write(minimal_spec() + f'\n[thermal]\nsurface_depth = "{depth}"\n')
    if valid:
        assert load_spec(path).spec.thermal.surface_depth == pytest.approx(float(depth.split()[0]) * 1e-3)
    else:
        with pytest.raises(SpecError, match="thermal: surface_depth 31 mm gives a surface node"):
            load_spec(path)


def test_stop_checks_the_disc_temperature_limit(metro_stop):
    """requirements.max_disc_temperature: the peak of the friction surface against the limit, both sides."""
    s, run = metro_stop
    peak = run.metrics["peak_disc_temperature"]
    for limit, passed in ((peak + 1.0, True), (peak - 1.0, False)):
        req = s.spec.requirements.model_copy(update={"max_disc_temperature": limit})
        spec = s.spec.model_copy(update={"requirements": req})
        checks = {c.name: c for c in stop.stop_checks(dataclasses.replace(s, spec=spec), run.metrics, False)}
        assert checks["disc_temperature"].passed is passed
    assert "disc_temperature" not in {c.name for c in stop.stop_checks(s, run.metrics, False)}


def test_drag_after_the_stops_starts_hot(prototype_spec, prototype_duty):
    """[duty] drag_after_stops: the drag starts from the temperature the last dwell leaves."""
    spec = prototype_spec.model_copy(update={"duty": duty.Duty(stops=10, drag_after_stops=True)})
    hot = duty.duty(spec, duty.DutyOptions())
    last = hot.stops["sehb"][-1]["temperature_after_dwell"]
    assert hot.drag["sehb"]["start_temperature"] == pytest.approx(last, abs=1e-6)
    assert prototype_duty.drag["sehb"]["start_temperature"] == pytest.approx(293.15)
    # the hot disc fades below the cold one: the conventional calliper's force falls, the SEHB's holds
    assert (
        hot.drag["conventional"]["force_held_final"] < prototype_duty.drag["conventional"]["force_held_final"]
    )
    assert hot.drag["sehb"]["force_held_final"] == pytest.approx(1.0)


def test_coupled_duty_holds_the_distance_with_the_whole_brake(prototype_spec, prototype_duty):
    """--coupled: the SEHB's stops through the whole brake model of sehb stop, as the illustrative
    fade takes mu from 0.45 to 0.31: the distance holds (the force control), and the disc heats as
    the force-source duty says, from the energy of the real stop."""
    options = duty.DutyOptions(stops=10, drag_distance=0.0, coupled=True)
    leak_free = with_leakage(prototype_spec)  # its spool valve drains the chamber in a stop (test_hold.py)
    coupled = duty.duty(leak_free, options)
    rows = coupled.stops["sehb"]
    distances = [r["stopping_distance"] for r in rows]
    assert max(distances) / min(distances) < 1.005
    assert rows[-1]["mu_mean"] < 0.75 * rows[0]["mu_mean"]  # faded
    source = prototype_duty.stops["sehb"]
    for got, want in ((rows[0], source[0]), (rows[-1], source[-1])):
        rise = got["temperature_at_standstill"] - 293.15
        assert rise / got["energy_per_disc"] == pytest.approx(
            (want["temperature_at_standstill"] - 293.15) / want["energy_per_disc"], rel=0.015
        )
    named = {c.name: c for c in coupled.checks}
    assert named["duty_stopping_distance"].passed
    # the hold over every stop: off the end stops; the faded stops use more of the stroke (the lower
    # mu needs more normal force: more actuator travel, more oil from the supporting cylinder)
    assert named["hold_end_stop"].passed and named["stroke_reserve"].value > 0.03


def test_stop_sparsity_covers_the_thermal_states(metro_stop):
    """STOP_JAC_SPARSITY holds every non-zero of a finite-difference Jacobian of the stop, with a
    hot disc and fade on (the surface temperature then reaches every rate that sees the friction)."""
    from sehb_cli.model.vehicle import StopModel

    s, run = metro_stop
    hot = dataclasses.replace(s.params, fade_onset=400.0, fade_rate=1e-3, initial_temperature=600.0)
    model = StopModel(hot, s.vehicle)
    sparsity, scales = model.problem().sparsity, model.scales
    rng = np.random.default_rng(2)
    braking = run.states[len(run.t) // 2].copy()
    braking[core.DISC :] = np.linspace(650.0, 600.0, model.cells)  # a hot profile, falling inwards
    n = len(braking)
    for _ in range(10):
        y = braking + rng.normal(size=n) * scales * 0.01
        f = model.rhs(0.0, y)
        for j in range(n):
            dy = np.zeros(n)
            dy[j] = 1e-6 * max(abs(y[j]), scales[j])
            col = (model.rhs(0.0, y + dy) - f) != 0
            assert not np.any(col & ~sparsity[:, j]), (model.states[j], np.nonzero(col)[0])


@pytest.mark.parametrize(
    ("r_f", "valid"), [("171 mm", True), ("319 mm", True), ("169 mm", False), ("321 mm", False)]
)
def test_friction_radius_must_lie_on_the_thermal_ring(write, r_f, valid):
    """The prototype's ring is 340 to 640 mm: the pads' friction radius must lie on it."""
    from conftest import minimal_spec

    path = write(minimal_spec(r_f=r_f, d_new="920 mm", d_worn="840 mm"))
    if valid:
        assert load_spec(path).spec.disc.friction_radius == pytest.approx(float(r_f.split()[0]) * 1e-3)
    else:
        with pytest.raises(SpecError, match="lies outside the friction ring"):
            load_spec(path)
