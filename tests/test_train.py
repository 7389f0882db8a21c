"""`sehb train`: a train braked by EN 14531-1 mean values and EN 14531-2 time steps, against
closed forms, a published worked example, the ETCS conversion model, and bad train files."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from conftest import ROOT

from sehb_cli import train, train_spec
from sehb_cli.errors import SpecError
from sehb_cli.physics.brake import GRAVITY

DATA = ROOT / "tests" / "data" / "train"
EXAMPLES = ROOT / "examples"

CONVENTIONAL = """
[[vehicles]]
name = "{name}"
count = {count}
mass = "{mass} kg"
rotating_mass = "{rot} kg"
length = "{length} m"
axles = 4
[vehicles.conventional]
units = 8
cylinder_pressure = "{pressure} Pa"
cylinder_area = "0.01 m^2"
rigging_ratio = 10
mu = {mu}
friction_radius = "0.25 m"
wheel_diameter = "1 m"
t_a = "{t_a} s"
t_ab = "{t_ab} s"
"""


def conventional(**kw: object) -> str:
    values = dict(
        name="car", count=1, mass=40000, rot=4000, length=20, pressure=3e5, mu=0.35, t_a=1.0, t_ab=0.0
    )
    values.update(kw)
    return CONVENTIONAL.format(**values)


def force_of(pressure: float = 3e5, mu: float = 0.35) -> float:
    """F_B by hand: 8 units x p A i_rig x mu x 2 r_S / D (no efficiencies, no springs)."""
    return 8 * pressure * 0.01 * 10 * mu * 2 * 0.25 / 1.0


def train_file(write, train_table: str, vehicles: str, extra: str = "") -> object:
    return write(f"[train]\n{train_table}\n{vehicles}\n{extra}", "train.toml")


def load(path) -> train.Train:
    return train.resolve(train_spec.load(path), path.parent)


# --- closed forms ------------------------------------------------------------------------------


def test_one_vehicle_constant_force_level_both_methods_give_the_closed_form(write):
    """A force stepping on at t_a = t_e, no resistance, level: the time-step distance and the
    EN 14531-1 distance are s = v0 t_e + v0^2 / (2 a_e) with a_e = F_B / m_dyn (by hand)."""
    path = train_file(write, 'speed = "120 km/h"\nadhesion = 0.5', conventional(t_a=1.5, t_ab=0.0))
    t = load(path)
    v0, a_e = 120 / 3.6, force_of() / 44000.0
    expected = v0 * 1.5 + v0**2 / (2 * a_e)
    simple = train.simplified(t)
    steps = train.integrate(t)
    assert simple.a_e == pytest.approx(a_e, rel=1e-12)
    assert simple.distance == pytest.approx(expected, rel=1e-3)
    assert steps.distance[0] == pytest.approx(expected, rel=1e-3)


def test_linear_build_up_gives_the_closed_form_of_a_ramp(write):
    """A force ramping linearly over t_ab after t_a: exactly s = v0 (t_a + t_ab / 2) + v0^2 / (2 a)
    - a t_ab^2 / 24 (integrating the ramp twice); EN 14531-1 leaves out the last term."""
    path = train_file(write, 'speed = "100 km/h"\nadhesion = 0.5', conventional(t_a=0.5, t_ab=4.0))
    t = load(path)
    v0, a = 100 / 3.6, force_of() / 44000.0
    exact = v0 * (0.5 + 2.0) + v0**2 / (2 * a) - a * 4.0**2 / 24
    assert train.integrate(t).distance[0] == pytest.approx(exact, rel=1e-4)
    assert train.simplified(t).distance == pytest.approx(exact + a * 4.0**2 / 24, rel=1e-9)


def test_constant_gradient_by_the_energy_balance(write):
    """On a constant 15 per mille descent, immediate constant force: the work of the brake less the
    gradient's is the kinetic energy with the rotating masses, 1/2 m_dyn v0^2 = (F_B + m g i) s."""
    path = train_file(
        write, 'speed = "90 km/h"\nadhesion = 0.5\ngradient = -15', conventional(t_a=0.0, t_ab=0.0, count=3)
    )
    t = load(path)
    v0 = 90 / 3.6
    expected = 0.5 * 3 * 44000.0 * v0**2 / (3 * force_of() + 3 * 40000.0 * GRAVITY * -0.015)
    assert train.integrate(t).distance[0] == pytest.approx(expected, rel=1e-3)
    assert train.simplified(t).distance == pytest.approx(expected, rel=1e-3)


def test_a_train_longer_than_a_change_of_gradient_by_hand_integration(write):
    """Five 40 m vehicles (200 m) whose front meets a 20 per mille descent at the command: the share
    of the train on the descent grows as min(x, L) / L. Integrated by hand over the front's travel
    x, the energy balance to standstill beyond x = L is
    1/2 m_dyn v0^2 = F s - m g i (s - L / 2), so s = (1/2 m_dyn v0^2 - m g i L / 2) / (F - m g i)."""
    path = train_file(
        write,
        'speed = "80 km/h"\nadhesion = 0.5\ngradient = [["-0.2 km", 0], ["0 km", -20]]\nprofile_end = "2 km"',
        conventional(t_a=0.0, t_ab=0.0, count=5, length=40),
    )
    t = load(path)
    v0, length, m, m_dyn, f, i = 80 / 3.6, 200.0, 5 * 40000.0, 5 * 44000.0, 5 * force_of(), 0.020
    expected = (0.5 * m_dyn * v0**2 - m * GRAVITY * i * length / 2) / (f - m * GRAVITY * i)
    assert expected > length  # the stop ends with the whole train on the descent
    assert train.integrate(t).distance[0] == pytest.approx(expected, rel=1e-3)
    # the same train on the descent from its rear on stops shorter by the gradient energy m g i L/2
    on_descent = (0.5 * m_dyn * v0**2) / (f - m * GRAVITY * i)
    assert train.integrate(t.with_gradient(-20)).distance[0] == pytest.approx(on_descent, rel=1e-3)


def test_adhesion_caps_the_force_and_lengthens_the_stop(write):
    """A brake demanding more adhesion than the rail gives is held at the adhesion (ideal wheel-slide
    protection), longer than EN 14531-1. The cap holds the force between wheel and rail,
    F - m_rot a = adhesion m g, where the brake decelerates the rotating mass too: with a = F / m_dyn
    a vehicle alone decelerates at adhesion x g, whatever its rotating mass (it was
    adhesion x g x m / m_dyn, the rotating mass left out of the cap but not of the demand)."""
    path = train_file(write, 'speed = "80 km/h"\nadhesion = 0.05', conventional(t_a=0.0, t_ab=0.0))
    t = load(path)
    v0 = 80 / 3.6
    a_cap = 0.05 * GRAVITY
    steps = train.integrate(t)
    assert steps.capped[0, 0] and steps.min_margin[0, 0] < 0
    assert steps.distance[0] == pytest.approx(v0**2 / (2 * a_cap), rel=1e-3)
    assert train.simplified(t).adhesion_demand[0] > 0.05


@pytest.mark.parametrize("t_a", [0.0, 1.5, 1.013], ids=["at-the-command", "on-the-grid", "off-the-grid"])
def test_a_force_that_steps_on_is_integrated_exactly(write, t_a):
    """A force stepping on at t_a (t_ab = 0), level, no resistance: s = v0 t_a + v0^2 / (2 a) and
    the friction energy is the kinetic energy with the rotating masses, 1/2 m_dyn v0^2, to 1e-6
    (closed form). The step that starts at t_a sees the force on (its first Runge-Kutta stage took
    the force before the step: the distance was 1.8 to 2.6e-4 long, the energy 2 to 4.9e-4 short);
    a t_a off the 20 ms grid is a grid point of its own."""
    path = train_file(write, 'speed = "120 km/h"\nadhesion = 0.5', conventional(t_a=t_a, t_ab=0.0))
    t = load(path)
    v0, a = 120 / 3.6, force_of() / 44000.0
    steps = train.integrate(t)
    assert steps.distance[0] == pytest.approx(v0 * t_a + v0**2 / (2 * a), rel=1e-6)
    assert steps.time[0] == pytest.approx(t_a + v0 / a, rel=1e-6)
    assert steps.friction_energy[0, 0] == pytest.approx(0.5 * 44000.0 * v0**2, rel=1e-6)


def test_a_long_train_over_a_change_of_gradient_to_1e6_by_both_methods(write):
    """The five-vehicle 200 m train of the test above, whose front meets a 20 per mille descent at
    the command, to 1e-6 against the closed form by both methods: the time-step integration, and
    EN 14531-1's mean gradient force over the front's path, now exact (it was a plain mean of 201
    samples, 2.8e-3 off on such a train); the gradient force is m g sin(atan i)."""
    path = train_file(
        write,
        'speed = "80 km/h"\nadhesion = 0.5\ngradient = [["-0.2 km", 0], ["0 km", -20]]\nprofile_end = "2 km"',
        conventional(t_a=0.0, t_ab=0.0, count=5, length=40),
    )
    t = load(path)
    v0, length, m, m_dyn, f = 80 / 3.6, 200.0, 5 * 40000.0, 5 * 44000.0, 5 * force_of()
    i = math.sin(math.atan(0.020))
    expected = (0.5 * m_dyn * v0**2 - m * GRAVITY * i * length / 2) / (f - m * GRAVITY * i)
    assert train.integrate(t).distance[0] == pytest.approx(expected, rel=1e-6)
    # EN 14531-1 with t_e = 0: s = v0^2 / (2 a_e) is the same energy balance over the same path
    simple = train.simplified(t)
    assert simple.distance == pytest.approx(expected, rel=1e-6)
    assert simple.gradient_force == pytest.approx(-m * GRAVITY * i * (1 - length / (2 * expected)), rel=1e-6)


@pytest.mark.parametrize("per_mille", [-80.0, 80.0, -25.0])
def test_the_gradient_force_is_m_g_sin_atan_i(write, per_mille):
    """On a constant gradient the force is m g sin(atan(i)), exactly: at the steepest 80 per mille
    the spec accepts, the small-angle m g i it was is 3.2e-3 off (the energy balance below)."""
    path = train_file(
        write, f'speed = "60 km/h"\nadhesion = 0.5\ngradient = {per_mille}', conventional(t_a=0.0, t_ab=0.0)
    )
    t = load(path)
    v0 = 60 / 3.6
    sine = math.sin(math.atan(per_mille / 1000))
    expected = 0.5 * 44000.0 * v0**2 / (force_of() + 40000.0 * GRAVITY * sine)
    assert train.integrate(t).distance[0] == pytest.approx(expected, rel=1e-6)
    assert train.simplified(t).gradient_force == pytest.approx(40000.0 * GRAVITY * sine, rel=1e-9)
    small_angle = 0.5 * 44000.0 * v0**2 / (force_of() + 40000.0 * GRAVITY * per_mille / 1000)
    if abs(per_mille) == 80:
        assert abs(small_angle / expected - 1) > 1e-4  # the test can tell the two apart


def test_adhesion_capped_never_with_a_positive_margin(write):
    """Vehicles of different rotating mass under an adhesion that falls with speed, the cap acting
    on some over part of the stop: a vehicle is flagged capped exactly when its smallest margin is
    negative (the cap left out the rotating mass that the demand counts: capped with a positive
    margin, as the regional train showed)."""
    vehicles = (
        conventional(name="heavy", rot=8000, pressure=2.4e5)
        + conventional(name="light", rot=1000, pressure=3.2e5)
        + conventional(name="mid", rot=4000, pressure=2.8e5)
    )
    path = train_file(
        write, 'speed = "120 km/h"\nadhesion = [["0 km/h", 0.2], ["120 km/h", 0.095]]', vehicles
    )
    steps = train.integrate(load(path))
    capped, margin = steps.capped[0], steps.min_margin[0]
    assert capped.any() and not capped.all()  # the case covers both
    assert np.array_equal(capped, margin < 0), (capped, margin)


# --- the published worked example ------------------------------------------------------------------


def test_railprofac_en14531_1_worked_example():
    """RailProfAC/RailwayBrakeCalculation, BrakeCalculationAverageValues.ipynb at commit c232ace
    (2023-01-02), printed summary table: m_dyn 126800 kg, F_Ra,m 13387.5 N, t_e 1.598264 s, a_e
    0.899829 m/s^2, tau_req 0.100059 (paper values, to the printed digits). The table's s/m
    1803.796711 is the notebook's last loop value, v0 = 200 km/h with t_e and a_e from 45 m/s."""
    t = load(DATA / "railprofac-xmu.toml")
    s = train.simplified(t)
    assert t.dynamic_mass == pytest.approx(126800.0, abs=1e-6)
    assert s.resistance == pytest.approx(13387.5, abs=0.05)
    assert s.t_e == pytest.approx(1.598264, abs=5e-7)
    assert s.a_e == pytest.approx(0.899829, abs=5e-7)
    assert float(np.max(s.adhesion_demand)) == pytest.approx(0.100059, abs=5e-7)
    v = 200 / 3.6
    assert v * s.t_e + v**2 / (2 * s.a_e) == pytest.approx(1803.796711, abs=5e-7)
    assert s.distance == pytest.approx(45 * s.t_e + 45**2 / (2 * s.a_e), rel=1e-12)


# --- the ETCS conversion model ------------------------------------------------------------------------


def test_conversion_model_deceleration_steps():
    """[S026] 3.13.3.4 at lambda = 100 % (hand-evaluated from the formulas): V_lim = 16.85 x
    100^0.428 = 120.95 km/h; below it AD_0 = 0.826 m/s^2, then the 120-150 km/h band's polynomial
    from V_lim, and the 150-180 and 180+ bands'."""
    speeds, decel = train.conversion_deceleration(100.0)
    v_lim = 16.85 * 100**0.428
    assert v_lim == pytest.approx(120.95, abs=0.01)
    assert speeds * 3.6 == pytest.approx([0.0, v_lim, 150.0, 180.0])
    assert decel[0] == pytest.approx(0.0075 * 100 + 0.076)
    assert decel[1] == pytest.approx(0.0479 + 5.81e-3 * 100 - 6.76e-6 * 1e4 + 5.58e-8 * 1e6)
    assert train.conversion_time(200.0) == pytest.approx(2.3 + 0.17 * 16)  # L = max(400 m, L_train)


def test_equivalent_lambda_inverts_the_conversion_model():
    for lam in (40.0, 100.0, 180.0):
        s = train.conversion_distance(lam, 140 / 3.6, 200.0)
        found, note = train.equivalent_lambda(s, 140 / 3.6, 200.0)
        assert found == pytest.approx(lam, abs=1e-4) and note == ""
    distances = [train.conversion_distance(lam, 120 / 3.6, 100.0) for lam in (50, 100, 150, 200)]
    assert all(b < a for a, b in zip(distances, distances[1:], strict=False))
    assert train.equivalent_lambda(1e5, 120 / 3.6, 100.0)[0] is None
    assert "200 km/h" in train.equivalent_lambda(1000.0, 250 / 3.6, 100.0)[1]


# --- scatter ---------------------------------------------------------------------------------------


@pytest.mark.heavy(4)
def test_regional_train_monte_carlo_sehb_spread_against_conventional():
    """The regional train (four SEHB cars behind a conventional locomotive, 25 per mille descent, ED
    blending): with every vehicle's mu scattering by 10 %, the SEHB train's stopping distance
    scatters less than the same train with conventional brakes in the cars. With every draw (mass,
    adhesion, response, the SEHB's force measurement) both scatter far more than with mu alone:
    the SEHB cancels mu, not the rest."""
    t = train.resolve(train_spec.load(EXAMPLES / "regional-train.toml"), EXAMPLES, monte_carlo=True)
    mc = train.monte_carlo(t, 30, seed=3, chunk_size=30)
    sehb, conv = mc.sehb.to_dict(), mc.conventional.to_dict()
    assert sehb["stopped"] == conv["stopped"] == 30
    assert sehb["spread"] < 0.2 * conv["spread"]
    assert sehb["std"] < 0.2 * conv["std"]
    assert mc.sehb_every is not None and mc.conventional_every is not None
    every = mc.sehb_every.to_dict()
    assert every["stopped"] == 30 and every["spread"] > 10 * sehb["spread"]
    # the controlled force hardly moves with mu: within 1 % over +-30 % of mu
    h = t.units[1].history
    assert np.all(np.abs(h.ratio_grid - 1) < 0.01)
    assert h.seal_force == 50.0 and h.support_mean > 1e3  # the seal's share of the measured force


@pytest.mark.heavy(2)
def test_monte_carlo_is_the_same_in_any_chunking(write):
    path = train_file(
        write,
        'speed = "100 km/h"\nadhesion = 0.5\nmu_common = 0.5\ntime_step = "0.05 s"',
        conventional(count=2, t_ab=2.0) + conventional(name="b", t_ab=1.0),
    )
    t = load(path)
    a = train.monte_carlo(t, 12, seed=7, chunk_size=12)  # one chunk against two uneven ones
    b = train.monte_carlo(t, 12, seed=7, chunk_size=7)
    assert np.array_equal(a.conventional.values, b.conventional.values)
    assert np.array_equal(a.conventional_every.values, b.conventional_every.values)
    assert a.sehb.to_dict()["spread"] > 0  # conventional cars scatter in both columns


# --- the command line ---------------------------------------------------------------------------------


def test_cli_json_has_the_contract_keys(sehb):
    run = sehb("train", DATA / "railprofac-xmu.toml", "--json")
    assert run.code == 0, run.err
    doc = json.loads(run.out)
    for key in ("stopping_distance", "stopping_distance_simplified", "t_e", "a_e", "lambda_equivalent"):
        assert key in doc
    assert doc["t_e"] == pytest.approx(1.598264, abs=5e-7)
    assert doc["vehicles"][0]["adhesion_demand"] == pytest.approx(0.100059, abs=5e-7)
    assert abs(doc["method_difference"]) < 0.01
    assert 30 < doc["lambda_equivalent"] < 250


@pytest.mark.heavy(2)
def test_cli_report_fits_80_columns(sehb):
    import os
    import subprocess
    import sys

    env = dict(os.environ, COLUMNS="80")
    proc = subprocess.run(
        [sys.executable, "-m", "sehb_cli", "train", str(DATA / "railprofac-xmu.toml")],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert proc.returncode == 0
    assert "stopping distance, time-step" in proc.stdout
    plot = [line for line in proc.stdout.splitlines() if "|" in line and "#" in line]
    assert plot and max(len(line) for line in plot) <= 80


BAD = {
    "empty train": ('[train]\nspeed = "100 km/h"\nvehicles = []\n', "vehicles: empty train"),
    "adhesion above 0.5": (
        '[train]\nspeed = "100 km/h"\nadhesion = 0.6\n' + conventional(),
        "train.adhesion",
    ),
    "missing vehicle file": (
        '[train]\nspeed = "100 km/h"\n[[vehicles]]\nsehb = "nowhere.toml"\nlength = "20 m"\naxles = 4\n',
        "vehicles[0].sehb: 'nowhere.toml': no such file",
    ),
    "rotating mass above the mass": (
        '[train]\nspeed = "100 km/h"\n' + conventional(rot=50000),
        "vehicles[0]: rotating_mass: 50,000 kg is more than the mass 40,000 kg",
    ),
    "profile short of the stop": (
        '[train]\nspeed = "100 km/h"\ngradient = [["-0.1 km", -10]]\nprofile_end = "0.2 km"\n'
        + conventional(),
        "beyond the end of the gradient profile",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_train_specs_exit_2_with_one_line(sehb, write, case):
    text, expected = BAD[case]
    run = sehb("train", write(text, "train.toml"))
    assert run.code == 2
    lines = run.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and expected in lines[0], run.err
    assert "Traceback" not in run.err


def test_spec_refuses_two_brakes_and_a_conventional_without_mass(write):
    text = conventional().replace('mass = "40000 kg"\n', "")
    with pytest.raises(SpecError, match="mass: missing"):
        train_spec.load(train_file(write, 'speed = "100 km/h"', text))
    with pytest.raises(SpecError, match="exactly one brake"):
        two = conventional().replace("axles = 4\n", 'axles = 4\nsehb = "x.toml"\n')
        train_spec.load(train_file(write, 'speed = "100 km/h"', two))


@pytest.mark.heavy(3)
def test_check_gates_a_train_file_beside_vehicle_files(sehb, write, tmp_path):
    base = (DATA / "railprofac-xmu.toml").read_text(encoding="utf-8")
    good = write(
        base + '\n[requirements]\nstopping_distance = "1300 m"\nmax_adhesion_demand = 0.15\n', "good.toml"
    )
    bad = write(base + '\n[requirements]\nstopping_distance = "1000 m"\n', "bad.toml")
    run = sehb("check", good, "--json")
    assert run.code == 0, run.err
    doc = json.loads(run.out)
    assert {r["name"] for r in doc["designs"][0]["requirements"]} == {"stopping_distance", "adhesion_demand"}
    run = sehb("check", good, bad, "--json")
    assert run.code == 1
    failed = json.loads(run.out)["designs"][1]
    assert not failed["passed"] and failed["requirements"][0]["value"] == pytest.approx(1194, abs=1)
    assert math.isclose(failed["requirements"][0]["limit"], 1000.0)


def test_metro_train_example_passes_leak_free_and_fails_with_the_spool_valve(sehb, tmp_path):
    """examples/metro-train.toml: four SEHB cars of examples/metro-car-minimal.toml (a leak-free
    valve): both methods within 1 %; every requirement passes, the axles' demand below the 0.15
    available and not capped, as its comment says (regression values). With the car's valve
    leaking as the default spool valve does, the cars' pistons reach their end stops within the
    stop, the train misses its distance, and the hold checks name the car."""
    run = sehb("train", EXAMPLES / "metro-train.toml", "--json")
    assert run.code == 0, run.err
    doc = json.loads(run.out)
    assert abs(doc["method_difference"]) < 0.01
    assert all(c["passed"] for c in doc["checks"])
    assert any(c["name"] == "metro-car-minimal.toml.stroke_reserve" for c in doc["checks"])
    assert all(not v["adhesion_capped"] and 0.10 < v["adhesion_demand_peak"] < 0.15 for v in doc["vehicles"])
    assert all(v["brake"] == "sehb" for v in doc["vehicles"]) and len(doc["vehicles"]) == 4
    car = (EXAMPLES / "metro-car-minimal.toml").read_text(encoding="utf-8")
    assert "leakage = 0\n" in car
    (tmp_path / "metro-car-minimal.toml").write_text(car.replace("leakage = 0\n", ""), encoding="utf-8")
    (tmp_path / "metro-train.toml").write_text(
        (EXAMPLES / "metro-train.toml").read_text(encoding="utf-8"), encoding="utf-8"
    )
    run = sehb("train", tmp_path / "metro-train.toml", "--json")
    assert run.code == 1, run.err
    failed = {c["name"] for c in json.loads(run.out)["checks"] if not c["passed"]}
    assert {"stopping_distance", "metro-car-minimal.toml.stroke_reserve"} <= failed


ED = 'ed_brake = [["0 km/h", "0 kN"], ["10 km/h", "60 kN"], ["200 km/h", "60 kN"]]\n'


@pytest.mark.heavy(2)
def test_ed_brake_blends_in_service_and_is_off_in_emergency(write):
    """The ED brake takes what it can of the demand in service braking, and the friction brake the
    rest: the same force (the same distance), less friction energy, and no pad scatter where the ED
    covers it; in emergency the ED brake is off."""
    vehicle = conventional(t_a=0.0, t_ab=0.0).replace("axles = 4\n", "axles = 4\n" + ED)
    service = load(train_file(write, 'speed = "100 km/h"\nadhesion = 0.5\nbraking = "service"', vehicle))
    emergency = load(train_file(write, 'speed = "100 km/h"\nadhesion = 0.5', vehicle))
    a, b = train.integrate(service), train.integrate(emergency)
    assert a.distance[0] == pytest.approx(b.distance[0], rel=1e-9)
    kinetic = 0.5 * 44000.0 * (100 / 3.6) ** 2
    assert b.friction_energy[0, 0] == pytest.approx(kinetic, rel=2e-3)  # all of it in the pads
    assert a.friction_energy[0, 0] < 0.01 * kinetic  # the ED brake covers the demand above 10 km/h
    spread = train.monte_carlo(service, 20, seed=2).conventional.to_dict()["spread"]
    assert spread < 1e-3 < train.monte_carlo(emergency, 20, seed=2).conventional.to_dict()["spread"]


def test_stopping_distance_requirement_on_a_stated_gradient(write):
    """requirements.gradient: the stopping distance is checked on that constant gradient, by the
    energy balance here, whatever the train's own line."""
    path = train_file(
        write,
        'speed = "90 km/h"\nadhesion = 0.5',
        conventional(t_a=0.0, t_ab=0.0),
        '[requirements]\nstopping_distance = "900 m"\ngradient = -20\n',
    )
    spec = train_spec.load(path)
    result = train.run(spec, path.parent)
    (check,) = result.checks
    v0 = 90 / 3.6
    expected = 0.5 * 44000.0 * v0**2 / (force_of() - 40000.0 * GRAVITY * 0.020)
    assert check.value == pytest.approx(expected, rel=1e-3)
    assert check.value > result.stopping_distance  # longer than on the level line


def test_plot_is_written_and_never_overwritten_unasked(sehb, tmp_path):
    pytest.importorskip("matplotlib")
    png = tmp_path / "train.png"
    run = sehb("train", DATA / "railprofac-xmu.toml", "--plot", png)
    assert run.code == 0, run.err
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    again = sehb("train", DATA / "railprofac-xmu.toml", "--plot", png)
    assert again.code == 2 and "--force" in again.err


def test_a_misspelt_key_names_the_field_it_meant(write):
    path = train_file(write, 'speed = "100 km/h"\nspeeed = 3', conventional().replace("t_ab", "t_abb"))
    with pytest.raises(SpecError) as raised:
        train_spec.load(path)
    text = str(raised.value)
    assert "train.speeed: unknown field (did you mean 'speed'?)" in text
    assert "vehicles[0].conventional.t_abb: unknown field (did you mean 't_ab'?)" in text
    assert "t_ab: missing" not in text  # said once, at the misspelling


# --- the Monte Carlo's options ------------------------------------------------------------------------


@pytest.mark.parametrize(
    "args, expected",
    [
        (["--seed", "-1"], "--seed: '-1'"),  # as sweep refuses it (it was an internal error, exit 4)
        (["--samples", "1"], "--samples: 1; expected a whole number >= 2"),
        # about 40 h: refused with its estimate before any work, as sweep refuses a long sweep
        (["--samples", "10000000"], "--samples: 10,000,000 samples of a train of 1 vehicles take about"),
        (["--samples", "10000000", "--jobs", "2"], "on 2 processes"),
    ],
)
def test_monte_carlo_options_refused_before_any_work(sehb, write, args, expected):
    path = train_file(write, 'speed = "100 km/h"\nadhesion = 0.5', conventional())
    run = sehb("train", path, *args)
    assert run.code == 2, run.err
    lines = run.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and expected in lines[0], run.err


def test_a_long_monte_carlo_runs_with_yes_and_its_estimate_scales():
    """--yes lifts the refusal; the estimate is samples x vehicles x the cost of one over the
    workers, and the limit is the sweep's (10 minutes)."""
    from sehb_cli import sweep

    train.check_cost(10_000_000, 5, 1, confirmed=True)
    assert train.estimated_time(1000, 5, 2) == pytest.approx(1000 * 5 * train.COST_PER_SAMPLE_VEHICLE / 2)
    limit = int(sweep.MAX_UNASKED_TIME / train.COST_PER_SAMPLE_VEHICLE)
    train.check_cost(limit, 1, 1, confirmed=False)  # at the limit: runs
    with pytest.raises(train.ValidityError, match="add --yes"):
        train.check_cost(limit + 1, 1, 1, confirmed=False)


# --- what the Monte Carlo draws --------------------------------------------------------------------


def _one_draw(write, kind: str, sigma: float, adhesion: float = 0.5, **kw: object) -> train.Train:
    """One conventional vehicle (constant force from the command unless told) with every scatter
    zero but ``kind``."""
    scatters = {"mu_scatter": 0.0, "mass_scatter": 0.0, "response_scatter": 0.0}
    table = f'speed = "100 km/h"\nadhesion = {adhesion}\nadhesion_scatter = 0.0'
    if kind == "adhesion_scatter":
        table = table.replace("adhesion_scatter = 0.0", f"adhesion_scatter = {sigma}")
    else:
        scatters[kind] = sigma
    vehicle = conventional(**{"t_a": 0.0, "t_ab": 0.0, **kw}).replace(
        "axles = 4\n", "axles = 4\n" + "".join(f"{k} = {v}\n" for k, v in scatters.items())
    )
    return load(train_file(write, table, vehicle))


def _z(t: train.Train, samples: int = 12, seed: int = 5) -> np.ndarray:
    return np.random.default_rng(seed).normal(size=(samples, len(train.draw_names(t))))


def test_the_mass_draw_against_the_closed_form(write):
    """Mass alone drawn: each sample stops at v0^2 (f m + m_rot) / (2 F), f its mass factor (the
    brake force held: no load-weighing), to 1e-6."""
    t = _one_draw(write, "mass_scatter", 0.05)
    z = _z(t)
    d = train.draws_of(t, z)
    f = np.clip(1 + 0.05 * z[:, 2 + 1], 0.7, 1.3)  # the mass block follows mu_common, mu_0, adhesion
    assert np.allclose(d.mass[:, 0], f) and np.all(d.mu == 1) and np.all(d.response == 1)
    steps = train.integrate(t, d.mu, draws=d)
    v0 = 100 / 3.6
    assert np.allclose(steps.distance, v0**2 * (40000.0 * f + 4000.0) / (2 * force_of()), rtol=1e-6)


def test_the_adhesion_draw_against_the_closed_form(write):
    """Adhesion alone drawn (one factor for the train), the vehicle capped: v0^2 / (2 f adhesion g)."""
    t = _one_draw(write, "adhesion_scatter", 0.1, adhesion=0.05)
    z = _z(t)
    d = train.draws_of(t, z)
    f = np.clip(1 + 0.1 * z[:, 2], 0.3, 2.0)
    assert np.allclose(d.adhesion, f)
    steps = train.integrate(t, d.mu, draws=d)
    assert steps.capped.all()
    assert np.allclose(steps.distance, (100 / 3.6) ** 2 / (2 * f * 0.05 * GRAVITY), rtol=1e-6)


@pytest.mark.parametrize("t_ab", [0.0, 2.0], ids=["steps-on", "ramps"])
def test_the_response_draw_against_the_closed_form(write, t_ab):
    """Response alone drawn, t_a and t_ab stretched by f: v0 f (t_a + t_ab / 2) + v0^2 / (2 a)
    - a (f t_ab)^2 / 24. A sample's kinks fall inside a grid step (the grid holds the nominal
    kinks only): a force that steps on there is on from the next Runge-Kutta stage, within half a
    step of its time, v0 h / 2 of distance at most (docs/train.md); a ramp to within 1e-4."""
    t = _one_draw(write, "response_scatter", 0.08, t_a=1.5, t_ab=t_ab)
    z = _z(t)
    d = train.draws_of(t, z)
    f = np.clip(1 + 0.08 * z[:, 2 + 2], 0.5, 1.5)
    assert np.allclose(d.response[:, 0], f)
    steps = train.integrate(t, d.mu, draws=d)
    v0, a = 100 / 3.6, force_of() / 44000.0
    exact = v0 * f * (1.5 + t_ab / 2) + v0**2 / (2 * a) - a * (f * t_ab) ** 2 / 24
    if t_ab == 0:
        assert np.all(np.abs(steps.distance - exact) <= v0 * t.time_step / 2 + 1e-9)
    else:
        assert np.allclose(steps.distance, exact, rtol=1e-4)


def test_the_sehb_force_measurement_draws():
    """An SEHB vehicle's friction force through its force measurement: the controller holds the
    measured force, so the actual one is 1 / (1 + sensor) of it, less the seal friction's
    difference over the mean supporting force; a conventional vehicle draws neither."""
    history = train.SehbHistory(np.array([0.0, 1.0]), np.array([0.0, 1e4]), 1e4, 0.1, 0.3, 0.25, 0.4,
                                support_mean=4000.0, seal_force=50.0)  # fmt: skip
    base = train.Unit("car", "sehb", 4e4, 4e3, 20.0, 4, 0.0, 0.0, 0.1, 0.3, 0.25, 0.0, np.array([0.0]),
                      np.array([0.4]), None, None, history=history)  # fmt: skip
    base = dataclasses.replace(base, sensor_scatter=0.01, seal_scatter=0.5)
    conv = dataclasses.replace(base, kind="conventional", history=None, sensor_scatter=0.0, seal_scatter=0.0)
    t = train.Train((base, conv), 30.0, "emergency", (0.0, 0.0, 0.0), np.array([-1e7, 1e7]), np.zeros(2),
                    -math.inf, math.inf, 0.0, np.array([0.0]), np.array([0.15]), 0.0, 0.02)  # fmt: skip
    z = _z(t, 40)
    d = train.draws_of(t, z)
    n = 2  # columns: mu_common, mu x n, adhesion, then mass, response, sensor, seal x n each
    sensor, seal = z[:, 2 + n + 2 * n], z[:, 2 + n + 3 * n]  # vehicle 0's
    expected = 1 / (1 + 0.01 * sensor) - np.maximum(0.5 * seal, -1.0) * 50.0 / 4000.0
    assert np.allclose(d.force[:, 0], expected)
    assert np.all(d.force[:, 1] == 1.0)


def test_with_mu_alone_scattering_every_draw_is_mu_alone(write):
    """A conventional train whose scatters other than mu are zero: the every-draw distances are the
    mu-alone ones, sample for sample (the draws add nothing of their own), and mu alone is drawn
    from the same columns as before any other draw was added (the same seed, the same mu)."""
    from sehb_cli import sweep

    text = conventional(count=2, t_ab=2.0).replace(
        "axles = 4\n", "axles = 4\nmass_scatter = 0\nresponse_scatter = 0\n"
    )
    path = train_file(write, 'speed = "100 km/h"\nadhesion = 0.5\nadhesion_scatter = 0', text)
    t = load(path)
    mc = train.monte_carlo(t, 10, seed=4, chunk_size=10)
    assert np.array_equal(mc.sehb_every.values, mc.sehb.values)
    assert np.array_equal(mc.conventional_every.values, mc.conventional.values)
    old = sweep.draw([sweep.Variation(n, "normal", (0.0, 1.0), n) for n in train.draw_names(t)[:3]], 10, 4)
    assert np.allclose(train.mu_factors(t, old), train.draws_of(t, sweep.draw(
        [sweep.Variation(n, "normal", (0.0, 1.0), n) for n in train.draw_names(t)], 10, 4)).mu)  # fmt: skip


@pytest.mark.heavy(2)
def test_cli_json_names_the_draws_and_both_spreads(sehb, write):
    """``--samples N --json``: the monte_carlo object keeps ``sehb`` and ``conventional`` (mu alone,
    as it always held) and adds ``mu_alone``, ``every_draw`` and ``draws`` (each with its field,
    default, distribution and source); the report shows both side by side."""
    table = 'speed = "100 km/h"\nadhesion = 0.5\ntime_step = "0.05 s"'  # a coarse step: a lighter test
    path = train_file(write, table, conventional(count=2, t_ab=2.0))
    run = sehb("train", path, "--samples", "20", "--json")
    assert run.code == 0, run.err
    mc = json.loads(run.out)["monte_carlo"]
    assert mc["sehb"] == mc["mu_alone"]["sehb"] and mc["conventional"] == mc["mu_alone"]["conventional"]
    for side in ("sehb", "conventional"):
        assert mc["every_draw"][side]["stopped"] == 20
    names = [d["name"] for d in mc["draws"]]
    assert names == ["mu", "adhesion", "mass", "response", "sensor", "seal"]
    for d in mc["draws"]:
        assert d["source"] and d["field"] and d["distribution"] and d["default"] > 0
    # every draw scatters a conventional train more than mu alone
    assert mc["every_draw"]["conventional"]["std"] > mc["mu_alone"]["conventional"]["std"]
    report = sehb("train", path, "--samples", "2")
    assert "mu alone" in report.out and "every" in report.out


def test_help_names_only_options_the_command_has(sehb):
    """``sehb train --help`` mentioned a --csv it does not have (the shared --force text)."""
    run = sehb("train", "--help")
    assert run.code == 0
    assert "--csv" not in run.out and "--plot file" in run.out and "--yes" in run.out


@pytest.mark.parametrize(
    "table, vehicle, fragments",
    [
        # in raw SI with no unit before: "-27.77777777777778: input should be greater than 1"
        ('speed = "-100 km/h"', {}, ["train.speed: '-100 km/h' (-27.78 m/s)", "> 3.6 and <= 400 km/h"]),
        ('speed = "100 km/h"\ndavis_a = "-3 kN"', {}, ["train.davis_a: '-3 kN' (-3000 N)", "0 to 100 kN"]),
        ('speed = "100 km/h"', {"mass": "400000 kg"}, ["vehicles[0].mass: '400000 kg'", "1000 to 3e+05 kg"]),
        # the three that named neither the file nor the field
        (
            'speed = "100 km/h"',
            {"pressure": "2e4", "springs": 'rigging_spring_force = "5000 N"'},
            ["vehicles[0].conventional (car): the pad force"],
        ),
        (
            'speed = "100 km/h"\ngradient = -80',
            {"pressure": "3e4"},
            ["train.gradient: the train does not stop"],
        ),
    ],
)
def test_train_errors_in_the_users_units_naming_file_and_field(sehb, write, table, vehicle, fragments):
    springs = vehicle.pop("springs", None) if "springs" in vehicle else None
    text = conventional(**{k: v for k, v in vehicle.items() if k != "mass"})
    if springs:
        text = text.replace("rigging_ratio = 10", f"rigging_ratio = 10\n{springs}")
    if "mass" in vehicle:
        text = conventional().replace('mass = "40000 kg"', f'mass = "{vehicle["mass"]}"')
    path = train_file(write, table, text)
    run = sehb("train", path)
    assert run.code == 2, run.err
    lines = run.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {path}: "), run.err
    for fragment in fragments:
        assert fragment in lines[0], (fragment, lines[0])


def test_a_train_file_with_a_byte_order_mark_is_read(sehb, tmp_path):
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + (DATA / "railprofac-xmu.toml").read_bytes())
    run = sehb("train", path, "--json")
    assert run.code == 0, run.err
    assert json.loads(run.out)["t_e"] == pytest.approx(1.598264, abs=5e-7)


def test_the_enforced_limits_are_written_down():
    """docs/train.md states the limits the train file is held to (they were enforced unwritten)."""
    text = " ".join((ROOT / "docs" / "train.md").read_text(encoding="utf-8").split())
    count = train_spec.TrainVehicle.model_fields["count"].metadata
    assert any(getattr(m, "le", None) == 40 for m in count)
    assert f"+-{train_spec.GRADIENT_MAX:g} per mille" in text
    assert "`count` 1 to 40" in text and "ED brake force 0 to 2 MN" in text


def test_an_sehb_vehicle_that_does_not_brake_is_named_by_the_train_files_field(monkeypatch):
    """The third train error that named neither the train file nor its field: an SEHB vehicle whose
    simulated stop builds up no force (here made so), named as the train file's vehicles[i].sehb."""
    from sehb_cli.errors import ValidityError

    def no_force(spec, speed, source, with_grid):
        raise ValidityError(f"{source}: the SEHB brake does not build up its force")

    monkeypatch.setattr(train, "sehb_history", no_force)
    path = EXAMPLES / "metro-train.toml"
    with pytest.raises(ValidityError) as caught:
        train.resolve(train_spec.load(path), EXAMPLES, source=str(path))
    assert str(caught.value).startswith(f"{path}: vehicles[0].sehb: metro-car-minimal.toml: the SEHB brake")
    assert caught.value.field == "vehicles[0].sehb"


def test_an_interrupted_monte_carlo_says_how_far_it_got(write, monkeypatch):
    """Ctrl-C (or SIGTERM) in the train's Monte Carlo: the samples done, as a sweep says them."""
    from sehb_cli.errors import Interrupted, Terminated

    t = load(train_file(write, 'speed = "100 km/h"\nadhesion = 0.5\ntime_step = "0.05 s"', conventional()))
    real = train.run_train_chunk
    calls = []

    def stop_second(chunk):
        calls.append(chunk.index)
        if len(calls) == 2:
            raise Terminated
        return real(chunk)

    monkeypatch.setattr(train, "run_train_chunk", stop_second)
    with pytest.raises(Interrupted, match=r"Monte Carlo interrupted \(SIGTERM\) after 3 of 9 samples"):
        train.monte_carlo(t, 9, chunk_size=3)
