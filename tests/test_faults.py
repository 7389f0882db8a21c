"""Single failures (`sehb faults`, `sehb stop --fault`): each effect against a hand estimate, the
table's row reproduced by a stop, the gate's faults group, and the errors of bad faults."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from conftest import ROOT

from sehb_cli import faults, stop
from sehb_cli.errors import ExitCode, ValidityError
from sehb_cli.io import load_spec
from sehb_cli.model import core
from sehb_cli.model.parameters import pack
from sehb_cli.physics.brake import GRAVITY
from sehb_cli.views.faults import FAULT_WIDTH, fault_spelling

METRO = ROOT / "configs" / "metro-car.toml"
SPEED = 40 / 3.6  # a short stop: the same physics in a fraction of the time
MU = 0.3


@pytest.fixture(scope="module")
def metro():
    spec = load_spec(METRO).spec
    s = stop.setup(spec, stop.StopOptions(speed=SPEED, mu=MU, friction="constant", compare=False))
    return spec, s, stop.run(s)


def _run(s, text, nominal=None):
    return faults.run(s, [faults.parse(text)], nominal=nominal)


def test_the_fault_vector_at_rest_is_the_nominal_model(metro):
    """No fault: the segmented stop is the nominal stop to the last digit; every fault entry of the
    packed vector holds its resting value (NaN override, unit factor, zero leak)."""
    _, s, nominal = metro
    plain = faults.run(s, [])
    assert plain.metrics["stopping_distance"] == nominal.metrics["stopping_distance"]
    vector = pack(s.params)
    names = [n for n in core.P_NAMES if n.startswith("fault_")]
    assert len(names) >= 20
    for name in names:
        value = vector[core.P_NAMES.index(name)]
        assert np.isnan(value) or value in (0.0, 1.0), name


def test_power_loss_at_the_command_leaves_the_vehicle_running_on_the_gradient(metro):
    """Hand estimate: the de-energised 4/3 valve centres (closed), the actuator's oil is trapped, the
    pads never touch: no braking force, and the vehicle accelerates at g s / k_r down the 4 % slope,
    v(t) = v0 + g s / k_r t, for the whole run."""
    _, s, _ = metro
    run = _run(s, "power_loss:controller")
    assert not run.metrics["stopped"]
    assert np.max(run.signals["friction_force"]) < 0.01 * s.friction_target
    acc = GRAVITY * s.vehicle.slope / s.vehicle.rotary_inertia_factor
    assert run.speed[-1] == pytest.approx(SPEED + acc * run.t[-1], rel=1e-3)


def test_power_loss_in_the_hold_holds_the_force(metro):
    """Hand estimate: the valve centred in the hold traps the actuator's oil; a leak-free valve
    keeps F_N, so at constant mu the friction force 2 mu F_N stays where it was (within 2 %)."""
    _, s, nominal = metro
    run = _run(s, "de_energised:valve@hold", nominal)
    t_on = faults.hold_time(nominal)
    at = float(np.interp(t_on, run.t, run.signals["friction_force"]))
    after = (run.t > t_on + 0.05) & (run.t < run.metrics["stopping_time"] - 0.1)
    assert np.all(np.abs(run.signals["friction_force"][after] / at - 1.0) < 0.02)
    assert run.metrics["stopped"]


def test_valve_stuck_open_to_release_in_the_hold_loses_the_force(metro):
    """Hand estimate: the spool stuck fully open towards release vents the piston face to the LP
    line: the force is gone within the valve's emptying time (well under 0.5 s), and the vehicle then
    accelerates at g s / k_r on the slope."""
    _, s, nominal = metro
    run = _run(s, "stuck_at:valve@hold=-1", nominal)
    t_on = faults.hold_time(nominal)
    late = run.t > t_on + 0.5
    assert np.max(run.signals["friction_force"][late]) < 0.01 * s.friction_target
    t, v = run.t[late], run.speed[late]
    slope = np.polyfit(t, v, 1)[0]
    assert slope == pytest.approx(GRAVITY * s.vehicle.slope / s.vehicle.rotary_inertia_factor, rel=1e-3)
    assert not run.metrics["stopped"]


def test_valve_stuck_open_to_apply_overbrakes(metro):
    """The spool stuck open towards apply feeds the HP line to the piston face with no control: the
    self-energisation runs away, so the force and the deceleration exceed the nominal's and the stop
    is shorter (an adhesion matter, which the model does not limit)."""
    _, s, nominal = metro
    run = _run(s, "stuck_at:valve=1")
    assert run.metrics["peak_deceleration"] > 2 * nominal.metrics["peak_deceleration"]
    assert run.metrics["stopping_distance"] < nominal.metrics["stopping_distance"]


def test_force_sensor_reading_zero_opens_the_valve_fully(metro):
    """Hand estimate: reading 0, the P controller commands K F_ref (5.5 on the metro car), saturated at
    +1: the valve fully open to apply, the same stop as a spool stuck at +1 but for the spool's own
    rise (a few ms): the distances within 2 %."""
    _, s, _ = metro
    assert s.params.gain * s.reference > 1
    lost = _run(s, "loss:force_sensor")
    stuck = _run(s, "stuck_at:valve=1")
    assert lost.metrics["stopping_distance"] == pytest.approx(stuck.metrics["stopping_distance"], rel=0.02)
    assert np.all(lost.signals["force_reading"] == 0.0)


def test_a_seized_supporting_piston_stops_self_energisation(metro):
    """Seized: the piston pumps no oil, so only the HP accumulator's charge can press the pads; the
    force falls short of the nominal's and the controller sees its error (command saturated)."""
    _, s, nominal = metro
    run = _run(s, "seized:supporting_piston")
    assert np.all(run.states[:, core.X_S] == 0.0)
    effect = faults.effect(s, faults.parse("seized:supporting_piston"), s.delay, run, nominal)
    assert effect["force_fraction"] < 0.7
    assert "command saturated" in effect["detected_by"]


def test_a_fault_with_a_duration_ends(metro):
    """A fault of 0.5 s from the command (the valve stuck shut) delays the force by about that long,
    then the brake recovers: it stops, later than nominal."""
    _, s, nominal = metro
    fault = faults.make("stuck_at:valve", "0 s", "0", "0.5 s")
    run = faults.run(s, [fault])
    assert run.metrics["stopped"]
    late = run.metrics["delay_time_t_a"] - nominal.metrics["delay_time_t_a"]
    assert 0.4 < late < 0.6


@pytest.mark.parametrize(
    "text, expected",
    [
        ("drift:force_sensor", "cannot be modelled"),
        ("noise:pressure_sensor_a", "cannot be modelled"),
        ("sample_delay:controller", "cannot be modelled"),
        ("stuck:nozzle", "unknown fault"),
        ("valve", "expected KIND:component"),
        ("bias:force_sensor=3 bar", "expected a force"),
        ("stuck_at:valve=2", "expected an opening from -1 to 1"),
        ("empty:hp_accumulator@hold", "its start is 'command'"),
        ("loss:force_sensor=5", "takes no magnitude"),
        ("wet:disc=0", "expected a factor in (0, 1]"),
        ("stuck:valve@soon", "expected 'command', 'hold'"),
    ],
)
def test_bad_faults_are_refused(text, expected):
    with pytest.raises(ValidityError, match="--fault") as error:
        faults.parse(text)
    assert expected in str(error.value)


def test_spec_faults_replace_the_catalogue_entry_and_errors_name_the_entry(tmp_path):
    text = METRO.read_text(encoding="utf-8")
    path = tmp_path / "spec.toml"
    path.write_text(text + '\n[[faults]]\nkind = "bias"\ncomponent = "force_sensor"\nmagnitude = "2 kN"\n')
    stated = faults.from_spec(load_spec(path).spec)
    assert stated[0].magnitude == 2000.0 and stated[0].kind.name == "bias:force_sensor"
    assert stated[0].worst_start  # no start: the table tries the command and the hold
    assert not faults.parse("bias:force_sensor@hold").worst_start  # a start given is kept
    assert not faults.parse("worn:pads").worst_start  # a condition at the command: the command only
    table_faults = faults.chosen(load_spec(path).spec)
    bias = [f for f in table_faults if f.kind.name == "bias:force_sensor"]
    assert [f.magnitude for f in bias] == [2000.0]
    assert len(table_faults) == len(faults.CATALOGUE)
    path.write_text(text + '\n[[faults]]\nkind = "drift"\ncomponent = "force_sensor"\n')
    from sehb_cli.errors import SpecError

    with pytest.raises(SpecError, match=r"faults\[0\]: 'drift:force_sensor' cannot be modelled"):
        faults.from_spec(load_spec(path).spec)


def test_the_catalogue_has_every_required_kind():
    names = {name for name, _ in faults.CATALOGUE}
    assert len(faults.CATALOGUE) >= 25
    for required in (
        "power_loss:controller",
        "stuck:valve",
        "stuck_at:valve",
        "de_energised:valve",
        "slow:valve",
        "loss:force_sensor",
        "bias:force_sensor",
        "gain:force_sensor",
        "freeze:force_sensor",
        "leakage:valve",
        "stuck_open:check_valve_a_hp",
        "stuck_shut:check_valve_a_hp",
        "gas_loss:hp_accumulator",
        "empty:hp_accumulator",
        "air:oil",
        "wet:disc",
        "seized:supporting_piston",
        "broken:centring_spring",
        "broken:actuator_spring",
        "worn:pads",
    ):
        assert required in names


@pytest.fixture(scope="module")
def small_table():
    """The table of three faults on the metro car (two of one start: one compiled batch)."""
    spec = load_spec(METRO).spec
    chosen = [faults.parse(t) for t in ("loss:force_sensor", "bias:force_sensor", "stuck:valve")]
    return spec, faults.table(spec, chosen)


def test_a_stop_with_the_fault_reproduces_its_row(small_table):
    """`sehb stop --mu mu_min --fault F`, F the row's spelling in the table (its start where the
    worse start was not the kind's default), gives the stopping distance of F's row at mu_min (the
    row from a batch of the faults of one start, the stop on its own)."""
    spec, table = small_table
    for name in ("bias:force_sensor", "stuck:valve"):
        row = next(r for r in table.rows if r.fault.kind.name == name and r.case == "mu_min")
        spelling = fault_spelling(row)
        options = stop.StopOptions(mu=spec.friction.mu_min, friction="constant", faults=(spelling,))
        alone = stop.stop(spec, options)
        expected = row.effect["stopping_distance"]
        if expected is None:
            assert alone.metrics["stopping_distance"] is None and spelling == "stuck:valve@command"
        else:
            assert alone.metrics["stopping_distance"] == pytest.approx(expected, rel=1e-6)


def test_the_table_is_ordered_longest_first(small_table):
    _, table = small_table
    assert len(table.rows) == 6
    distances = [r.effect["stopping_distance"] for r in table.rows]
    never = [d for d in distances if d is None]
    assert distances[: len(never)] == never  # does not stop: first
    stops = distances[len(never) :]
    assert stops == sorted(stops, reverse=True)
    # a positive bias reads more force than there is: the brake under-brakes, the longest stop
    first = table.rows[len(never)]
    assert first.fault.kind.name == "bias:force_sensor"
    assert first.effect["force_fraction"] == pytest.approx(1 / 1.1, rel=0.03)
    assert table.checks == []  # no [requirements.faults]: no faults group


def test_each_fault_at_the_worse_of_its_two_starts(small_table):
    """A fault without a start runs at the command and in the hold; the row keeps the worse (no
    deceleration first, then the longer stop) and names it. The spool stuck at its opening of the
    moment: at the command it is closed (no force, no stop), in the hold nearly closed (a stop):
    the command decides. The force reading lost: at the command the valve opens fully at once,
    in the hold after the build-up: the later start over-brakes for less time, the longer stop."""
    _, table = small_table
    for row in table.rows:
        e = row.effect
        assert [s["start"] for s in e["starts"]] == ["command", "hold"]
        assert e["worst_start"] == row.fault.start
        keys = [faults._worse(s) for s in e["starts"]]
        assert faults._worse(e) == min(keys)
        assert e["start_time"] == next(s["start_time"] for s in e["starts"] if s["start"] == row.fault.start)
    stuck = [r for r in table.rows if r.fault.kind.name == "stuck:valve"]
    assert {r.effect["worst_start"] for r in stuck} == {"command"}
    assert all(r.effect["stopping_distance"] is None for r in stuck)
    lost = [r for r in table.rows if r.fault.kind.name == "loss:force_sensor"]
    assert {r.effect["worst_start"] for r in lost} == {"hold"}
    for r in lost:
        at_command = next(s for s in r.effect["starts"] if s["start"] == "command")
        assert r.effect["stopping_distance"] > at_command["stopping_distance"]


def test_over_braking_rows_are_flagged_beyond_adhesion(small_table):
    """Hand estimate: the force reading lost, the valve opens fully: the metro car stops from
    80 km/h in some 30 m, a mean deceleration v0^2 / (2 (s - v0 t_on)) of several m/s^2, so the
    peak adhesion demand (d + s g) / g is at least (that + s g) / g, far above the 0.15 the spec
    declares (requirements.adhesion_limit): flagged, and named in the headline. A bias reading 10 %
    high under-brakes: its demand stays under the nominal's peak (0.136 at mu_min)."""
    spec, table = small_table
    limit = spec.requirements.adhesion_limit
    assert table.adhesion == (limit, "requirements.adhesion_limit")
    v0, slope = spec.vehicle.max_speed, spec.requirements.slope
    for row in table.rows:
        e = row.effect
        if row.fault.kind.name == "loss:force_sensor":
            mean = v0**2 / (2 * (e["stopping_distance"] - v0 * e["start_time"]))
            assert mean > 5.0
            assert e["adhesion_demand"] >= (mean + slope * GRAVITY) / GRAVITY
            assert e["beyond_adhesion"] and e["adhesion_limit"] == limit
        if row.fault.kind.name == "bias:force_sensor":
            assert e["adhesion_demand"] < table.nominals[row.case]["peak_adhesion_demand"]
            assert not e["beyond_adhesion"]
    headline = next(line for line in table.verdict() if line.startswith("Beyond the adhesion"))
    assert "loss:force_sensor (mu_max)" in headline and "bias" not in headline
    assert "the nominal stop itself" not in headline


def test_one_adhesion_definition_for_a_row_an_axle_and_a_train():
    """The train's tau = (F_B - m_rot a) / (m_st g) is, for one vehicle braking alone on the slope s
    (F_B = m (k_r a + s g) at the wheels, m_rot = (k_r - 1) m), the row's (a + s g) / g."""
    from sehb_cli.physics.brake import adhesion_demand, wheel_adhesion_demand

    m, k_r, s, a = 4e4, 1.08, 0.04, 1.2
    force = m * (k_r * a + s * GRAVITY)
    assert wheel_adhesion_demand(force, (k_r - 1) * m, a, m) == pytest.approx(
        adhesion_demand(a, s), rel=1e-12
    )


def test_the_adhesion_without_a_stated_limit_is_tsis():
    spec = load_spec().spec
    assert spec.requirements.adhesion_limit is None
    assert faults.adhesion_limit(spec) == (0.15, "TSI LOC&PAS 4.2.4.6.1")


def test_the_vehicle_with_one_unit_without_force(metro):
    """Hand estimate: one unit of n = 8 loses all its force at the command (the controller's power
    loss), the other seven brake as nominal: the vehicle's brake deceleration is (n - 1) / n of
    the nominal's, a_b = a_nom + g s / k_r, so a = (n - 1) / n a_b - g s / k_r, and with the nominal's
    dead time t_e (from s_nom = v0 t_e + v0^2 / (2 a_nom)) s = v0 t_e + v0^2 / (2 a), within 2 %.
    The check of the method: the same integration with the nominal unit in place of the faulty one
    gives the nominal stop (0.1 %), and the force at a held speed is the nominal's up to its
    standstill (the force does not depend on the speed at constant mu)."""
    _, s, nominal = metro
    n = s.spec.vehicle.discs
    held = stop.run(faults._held(s))
    before = nominal.t < nominal.metrics["stopping_time"] - 0.05
    f_held = np.interp(nominal.t[before], held.t, held.signals["friction_force"])
    assert np.max(np.abs(f_held - nominal.signals["friction_force"][before])) < 1e-3 * s.friction_target
    same = faults.mixed_vehicle(s, faults._force(nominal), faults._force(held))
    assert same["stopping_distance"] == pytest.approx(nominal.metrics["stopping_distance"], rel=1e-3)
    dead = _run(s, "power_loss:controller")
    vehicle = faults.mixed_vehicle(s, faults._force(dead), faults._force(held))
    v0, veh = s.speed, s.vehicle
    a_nom = nominal.metrics["mean_deceleration"]
    s_nom = nominal.metrics["stopping_distance"]
    t_e = (s_nom - v0**2 / (2 * a_nom)) / v0
    gradient = GRAVITY * veh.slope / veh.rotary_inertia_factor
    a = (n - 1) / n * (a_nom + gradient) - gradient
    assert vehicle["stopping_distance"] == pytest.approx(v0 * t_e + v0**2 / (2 * a), rel=0.02)
    assert vehicle["stopping_distance"] > s_nom


def test_gate_faults_group_fails_and_names_the_fault(tmp_path):
    """[requirements.faults]: the worst single fault's force fraction against the required one; the
    check names the fault (a power loss at the command leaves nothing)."""
    path = tmp_path / "spec.toml"
    path.write_text(METRO.read_text(encoding="utf-8") + "\n[requirements.faults]\nmin_force_fraction = 0.5\n")
    spec = load_spec(path).spec
    chosen = [faults.parse("power_loss:controller"), faults.parse("bias:force_sensor")]
    table = faults.table(spec, chosen)
    by_name = {c.name: c for c in table.checks}
    fraction = by_name["fault_force_fraction"]
    assert not fraction.passed and "power_loss:controller" in fraction.description
    distance = by_name["fault_stopping_distance"]
    assert not distance.passed and distance.limit == pytest.approx(spec.requirements.stopping_distance / 0.5)
    assert table.verdict()[0].startswith("A single failure can remove")


def test_cli_faults_json_and_stop_fault_errors(sehb):
    run = sehb("faults", str(METRO), "--fault", "bias:force_sensor", "--fault", "gain:force_sensor", "--json")
    assert run.code == ExitCode.OK, run.err
    document = json.loads(run.out)
    entries = document["faults"]
    assert len(entries) == 4
    for entry in entries:
        for key in ("stopping_distance", "force_fraction", "decelerates", "detectable", "kind"):
            assert key in entry
        for key in (
            "worst_start",
            "starts",
            "adhesion_demand",
            "beyond_adhesion",
            "vehicle_stopping_distance",
        ):
            assert key in entry
        assert entry["start"] == entry["worst_start"]
    assert entries[0]["stopping_distance"] == max(e["stopping_distance"] for e in entries)
    bad = sehb("stop", str(METRO), "--fault", "drift:force_sensor")
    assert bad.code == ExitCode.BAD_INPUT
    assert bad.err.startswith("error: --fault: 'drift:force_sensor' cannot be modelled")
    bad = sehb("faults", str(METRO), "--fault", "stuck:nozzle")
    assert bad.code == ExitCode.BAD_INPUT and "unknown fault" in bad.err


@pytest.mark.slow
def test_cli_check_fails_on_the_faults_group(tmp_path, sehb):
    path = tmp_path / "metro-faults.toml"
    path.write_text(METRO.read_text(encoding="utf-8") + "\n[requirements.faults]\nmin_force_fraction = 0.5\n")
    run = sehb("check", str(path))
    assert run.code == ExitCode.CHECK_FAILED
    assert "faults.fault_force_fraction" in run.out and "stuck_at:valve" in run.out


@pytest.mark.slow
def test_prototype_table_lists_25_faults_longest_first(sehb):
    run = sehb("faults", "--json")
    assert run.code == ExitCode.OK, run.err
    entries = json.loads(run.out)["faults"]
    assert len({e["fault"] for e in entries}) >= 25
    first = entries[0]["stopping_distance"]
    distances = [e["stopping_distance"] for e in entries]
    assert first is None or all(d is not None and d <= first for d in distances)


def test_standstill_holds_without_leakage_and_loses_with_it(metro):
    """The hold at standstill after the stop: the friction force that holds the disc's share on the
    slope is m g s / (2 r_f / d_wheel) (hand: Eq. 7 at rest); a leak-free valve keeps (the controller
    only adds to) the normal force over 60 s; the data sheet's leakage drains the actuator's bore, so
    the capacity 2 mu F_N falls over the hold."""
    _, s, nominal = metro
    veh = s.vehicle
    y_stop = nominal.states[-1]
    tight = stop.standstill(s, y_stop)
    assert tight["friction_force_needed"] == pytest.approx(
        veh.mass_per_disc * GRAVITY * veh.slope * veh.wheel_diameter / (2 * veh.friction_radius), rel=1e-12
    )
    assert tight["holds"] and tight["capacity_after_hold"] >= 0.99 * tight["capacity_at_stop"]
    assert tight["capacity_at_stop"] == pytest.approx(2 * MU * tight["normal_force_at_stop"], rel=1e-9)
    leaky = stop.standstill(
        dataclasses.replace(s, params=dataclasses.replace(s.params, valve_leakage=faults.DATA_SHEET_LEAKAGE)),
        y_stop,
    )
    assert leaky["capacity_after_hold"] < 0.5 * leaky["capacity_at_stop"]


def test_cli_stop_with_a_fault_reports_it_and_faults_exit_1_on_its_requirement(sehb, tmp_path):
    run = sehb("stop", str(METRO), "--speed", "40 km/h", "--fault", "stuck:valve@30 km/h")
    assert run.code == ExitCode.OK, run.err
    assert "faults: stuck:valve" in run.out and "integrator rodas4" in run.out
    path = tmp_path / "spec.toml"
    path.write_text(METRO.read_text(encoding="utf-8") + "\n[requirements.faults]\nmin_force_fraction = 0.5\n")
    run = sehb("faults", str(path), "--fault", "power_loss:controller")
    assert run.code == ExitCode.CHECK_FAILED
    assert "A single failure can remove" in run.out and "fault_force_fraction" in run.out


def test_cli_faults_on_a_dask_cluster_gives_the_local_table(sehb):
    """`sehb faults --scheduler ADDRESS` end to end on a Dask cluster started here (in this process:
    one worker thread, the compiled core already loaded) gives the table of `--jobs 2`, row for row."""
    distributed = pytest.importorskip("distributed")
    args = ["faults", str(METRO), "--fault", "bias:force_sensor", "--fault", "stuck:valve", "--json"]
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster:
        remote = sehb(*args, "--scheduler", cluster.scheduler_address)
    local = sehb(*args, "--jobs", "2")
    assert remote.code == local.code == ExitCode.OK, remote.err + local.err
    a, b = json.loads(remote.out), json.loads(local.out)
    assert len(a["faults"]) == 4
    assert a["faults"] == b["faults"] and a["nominal"] == b["nominal"] and a["verdict"] == b["verdict"]


def test_the_table_fits_80_columns_and_reads_back_as_faults(sehb):
    """The text table at 80 columns, no line longer: a fault's --fault spelling longer than its
    column goes on on a second line, and the two lines joined parse back to the row's fault."""
    long = ("leakage:supporting_seal", "stuck_open:check_valve_lp_a")
    run = sehb("faults", str(METRO), *[a for name in long for a in ("--fault", name)])
    assert run.code == ExitCode.OK, run.err
    lines = run.out.splitlines()
    assert max(len(line) for line in lines) <= 80
    body = lines[lines.index(next(x for x in lines if x.startswith("fault (--fault)"))) + 2 :]
    body = body[: body.index(next(x for x in body if x.startswith("fault: its --fault spelling")))]
    read = []
    for first, second in zip(body, body[1:], strict=False):
        if second.startswith(" ") and not first.startswith(" ") and ":" in first.split()[0]:
            read.append(faults.parse(first[:FAULT_WIDTH].strip() + second[:FAULT_WIDTH].strip()))
    assert {f.kind.name for f in read} == set(long) and len(read) == 4
    for f in read:
        assert f.magnitude == pytest.approx(f.kind.default(None) if f.kind.unit != "1" else 1.0, rel=1e-3)


def test_a_leakage_fault_beyond_what_a_valve_can_leak_is_refused(sehb):
    """'leakage:actuator_seal=0.0015', the first line of a wrapped spelling without its unit, is
    0.0015 m^3/(s*Pa) in SI, 1e7 times the data sheet's: exit 2 naming the SI reading and the
    spelling expected, not a stop that fails to integrate (exit 3)."""
    bad = sehb("stop", "--fault", "leakage:actuator_seal=0.0015", "--no-compare")
    assert bad.code == ExitCode.BAD_INPUT, bad.err
    assert "a number without a unit is SI" in bad.err and "l/(min*bar)" in bad.err
    with pytest.raises(ValidityError, match="expected at most 1e-10"):
        faults.parse("leakage:valve=2e-10")
    assert faults.parse("leakage:valve=0.0015 l/(min*bar)").magnitude == pytest.approx(2.5e-13)


def test_a_stop_with_a_fault_says_it_is_in_every_unit_and_gives_no_design_hint(sehb):
    run = sehb("stop", str(METRO), "--mu", "0.3", "--fault", "power_loss:controller", "--json")
    doc = json.loads(run.out)
    assert run.code == ExitCode.CHECK_FAILED
    assert any("each in every brake unit alike" in n for n in doc["notices"])
    failed = [c for c in doc["checks"] if not c["passed"]]
    assert failed and all(c["hint"].startswith("caused by the fault") for c in failed)
