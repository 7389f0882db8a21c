"""The disc's conduction through its thickness against closed forms; the materials; the metro car's
stop and duty with the new friction-surface temperature.

The closed-form tests drive the compiled law (:func:`sehb_cli.model.core._conduction`, the one the
stop and the duty integrate) with a prescribed heat input and no cooling, on the prototype's
120 kg steel disc: a slab L = 33 mm deep from each face, which under 10 s of constant flux behaves as
a semi-infinite solid (its first image term 2 ierfc(L / sqrt(alpha t)) adds 0.1 %; 4 % at 25 s),
and under a stop's falling flux, which puts its heat in early, to 0.3 % over 25 s.
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from conftest import ROOT, with_leakage

from sehb_cli import duty, stop
from sehb_cli.errors import ExitCode, SpecError
from sehb_cli.io import load_spec
from sehb_cli.model import core
from sehb_cli.ode import solve
from sehb_cli.physics import thermal

METRO = ROOT / "configs" / "metro-car.toml"
DUTY_EXAMPLE = ROOT / "examples" / "metro-car-duty.toml"
RHO, C, K = 7854.0, 434.0, 60.5  # [INC] Table A.1, plain carbon steel at 300 K (the prototype's)
MASS, RING = 120.0, 0.4618  # the prototype's disc and its rubbed area of both faces
T0 = 293.15
EFFUSIVITY = math.sqrt(RHO * C * K)
NO_COOLING = (0.0, 0.0, 0.0, 1.0, 0.8, 0.0, 0.0)  # areas, h, v_ref, n, eps: cooling_power's arguments


def _heat(heat_in, t_end, cells=core.DISC_CELLS, t_eval=None):
    """Integrate the compiled conduction law with the heat input heat_in(t) [W], no cooling;
    returns (times, friction-surface temperatures, mean temperatures)."""
    rates = np.empty(cells)

    def rhs(t, y):
        if y.ndim == 2:  # a stack of states, one a row (the finite-difference Jacobian's)
            return np.array([rhs(t, row) for row in y])
        core._conduction(
            np.ascontiguousarray(y), rates, heat_in(t), 0.0, 0.0, C, K, RHO, MASS, RING, *NO_COOLING, T0
        )
        return rates.copy()

    t_eval = np.linspace(0.0, t_end, 501) if t_eval is None else t_eval
    result = solve(rhs, (0.0, t_end), np.full(cells, T0), method="rodas4", rtol=1e-8, atol=1e-8)
    surface, mean = [], []
    for t, y in zip(t_eval, result.sol(t_eval), strict=True):
        _, s, m = core._conduction(
            np.ascontiguousarray(y), rates, heat_in(t), 0.0, 0.0, C, K, RHO, MASS, RING, *NO_COOLING, T0
        )
        surface.append(s)
        mean.append(m)
    return t_eval, np.array(surface), np.array(mean)


def test_constant_flux_on_a_semi_infinite_solid():
    """[INC] Eq. 5.59 at x = 0: T_s - T_i = 2 q'' sqrt(t / pi) / sqrt(rho c k), within 2 % (the
    grid's error is 0.3 %); the mean rises as q t / (m c) to rounding."""
    q = 1e5  # [W] over both faces: 217 kW/m^2
    times = np.array([1.0, 5.0, 10.0])
    t, surface, mean = _heat(lambda t: q, 25.0, t_eval=times)
    exact = 2.0 * q / RING * np.sqrt(t / math.pi) / EFFUSIVITY
    assert surface - T0 == pytest.approx(exact, rel=0.02)
    assert mean - T0 == pytest.approx(q * t / (MASS * C), rel=1e-6)


def test_linearly_falling_flux_peaks_at_limpert_coefficient():
    """A stop's flux falling linearly from q0 to 0 at t_s: the surface peaks at
    0.527 q0'' sqrt(t_s) / sqrt(rho c k) ([LIM] after [NEW59]), within 3 %, near t_s / 2."""
    q0, t_s = 1.5e5, 25.0
    t, surface, _ = _heat(lambda t: q0 * max(1.0 - t / t_s, 0.0), t_s)
    limpert = 0.527 * q0 / RING * math.sqrt(t_s) / EFFUSIVITY
    assert surface.max() - T0 == pytest.approx(limpert, rel=0.03)
    assert t[np.argmax(surface)] == pytest.approx(t_s / 2, abs=1.0)  # the closed form peaks at t_s / 2


def test_halving_the_grid_moves_the_peak_by_less_than_one_per_cent():
    q0, t_s = 1.5e5, 25.0
    peaks = {
        cells: _heat(lambda t: q0 * max(1.0 - t / t_s, 0.0), t_s, cells)[1].max() - T0
        for cells in (10, 20, 40)
    }
    assert peaks[10] == pytest.approx(peaks[20], rel=0.01)
    assert peaks[20] == pytest.approx(peaks[40], rel=0.01)
    assert abs(peaks[40] - peaks[20]) < abs(peaks[20] - peaks[10])  # converging


def test_grid_is_graded_towards_the_surface_and_fills_the_slab():
    depth = thermal.slab_depth(MASS, RHO, RING)
    assert depth == pytest.approx(33.08e-3, rel=1e-3)  # 120 kg / (7854 kg/m^3 x 0.4618 m^2)
    dx = [thermal.cell_thickness(depth, 20, i) for i in range(20)]
    assert sum(dx) == pytest.approx(depth, rel=1e-9)
    assert dx[-1] / dx[0] == pytest.approx(thermal.GRID_STRETCH)
    assert dx[0] == pytest.approx(0.414e-3, rel=1e-2)  # the surface cell


# --- materials ---------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("material", "temperature", "c", "k"),
    [
        ("carbon-steel", 300.0, 434.0, 60.5),  # [INC] Table A.1
        ("carbon-steel", 600.0, 559.0, 48.0),
        ("carbon-steel", 500.0, 523.0, 52.35),  # linear between 400 and 600 K
        ("forged-steel", 400.0, 492.0, 46.8),  # [INC] Table A.1, 1 Cr-V
        ("grey-cast-iron", 473.15, 499.0, 47.5),  # [EN1561] k at 200 degC
        ("grey-cast-iron", 293.15, 460.0, 48.5),  # held below the table's first point
        ("grey-cast-iron", 1200.0, 650.0, 43.0),  # and above its last
    ],
)
def test_material_tables(material, temperature, c, k):
    code = thermal.MATERIALS.index(material)
    assert thermal.specific_heat(code, temperature, math.nan) == pytest.approx(c)
    assert thermal.conductivity(code, temperature, math.nan) == pytest.approx(k)
    assert thermal.specific_heat(code, temperature, 500.0) == 500.0  # a constant overrides


def test_specific_heat_of_steel_rises_by_about_forty_per_cent_to_500_degc():
    code = thermal.MATERIALS.index("carbon-steel")
    rise = thermal.specific_heat(code, 773.15, math.nan) / thermal.specific_heat(code, 293.15, math.nan)
    assert 1.4 < rise < 1.6


def _metro(**thermal_fields):
    spec = load_spec(METRO).spec
    return spec.model_copy(update={"thermal": spec.thermal.model_copy(update=thermal_fields)})


@pytest.fixture(scope="module")
def metro_stop_80():
    spec = load_spec(METRO).spec
    s = stop.setup(spec, stop.StopOptions())
    return s, stop.run(s)


def test_metro_stop_from_80_kmh_against_the_semi_infinite_solid(metro_stop_80):
    """The metro car's stop from 80 km/h on the 4 % descent: the friction surface rises within 5 % of
    the exact semi-infinite solid driven by the stop's own heat flux (Duhamel's integral of
    [INC] Eq. 5.59), and of the 54.6 K an independent check of the former model found."""
    s, run = metro_stop_80
    t, q = run.t, run.signals["disc_heat_input"] / s.params.ring_area
    rise = run.metrics["peak_disc_surface_rise"]
    # T_s(t) - T_i = 1 / (e sqrt(pi)) int q(tau) / sqrt(t - tau) dtau, q held over each sample step
    exact = []
    for tn in np.linspace(0.3, 0.7, 41) * t[-1]:
        a, b = t[:-1][t[:-1] < tn], np.minimum(t[1:][t[:-1] < tn], tn)
        exact.append(np.sum(q[:-1][t[:-1] < tn] * 2 * (np.sqrt(tn - a) - np.sqrt(tn - b))))
    semi_infinite = max(exact) / (EFFUSIVITY * math.sqrt(math.pi))
    assert rise == pytest.approx(semi_infinite, rel=0.05)
    assert rise == pytest.approx(54.6, rel=0.05)  # the independent value
    assert rise > 1.4 * (run.metrics["final_disc_temperature"] - T0)  # far above the mean's rise


def test_energy_is_conserved_over_a_stop(metro_stop_80):
    """m c (T_mean,end - T_0) = gamma E - the heat the air took, to 1e-4."""
    s, run = metro_stop_80
    m, p = run.metrics, s.params
    stored = (
        p.disc_mass * p.disc_specific_heat * (m["final_disc_temperature"] - m["initial_disc_temperature"])
    )
    assert stored == pytest.approx(m["disc_heat"] - m["disc_cooling_heat"], rel=1e-4)
    assert m["disc_heat"] == pytest.approx(p.heat_partition * m["energy_per_disc"], rel=1e-9)


def test_the_stop_converges_on_the_grid(metro_stop_80):
    """The whole metro stop with 10 and 40 cells: the surface's peak moves by less than 1 %."""
    _, run = metro_stop_80
    rise = run.metrics["peak_disc_surface_rise"]
    for cells in (10, 40):
        s = stop.setup(_metro(cells=cells), stop.StopOptions())
        other = stop.run(s).metrics["peak_disc_surface_rise"]
        assert other == pytest.approx(rise, rel=0.01), cells


def test_two_node_model_is_kept_and_runs_cooler(metro_stop_80):
    """[thermal] model = "two-node": the former model (a 5 mm surface layer), 35 K on this stop."""
    _, run = metro_stop_80
    s = stop.setup(_metro(model="two-node"), stop.StopOptions())
    two = stop.run(s)
    assert two.states.shape[1] == core.DISC + 2
    assert 33.0 < two.metrics["peak_disc_surface_rise"] < 37.0  # regression: 35.3 K
    assert two.metrics["final_disc_temperature"] == pytest.approx(
        run.metrics["final_disc_temperature"], abs=0.3
    )


def test_cast_iron_and_steel_in_the_direction_of_their_properties():
    """Grey cast iron (lower effusivity sqrt(rho c k)) runs a hotter friction surface than forged
    steel, which runs hotter than plain carbon steel; each rise near gamma / e of its material."""
    rises = {}
    predicted = {}
    for material in ("grey-cast-iron", "forged-steel", "carbon-steel"):
        spec = _metro(material=material, density=None, specific_heat=None, conductivity=None)
        s = stop.setup(spec, stop.StopOptions())
        rises[material] = stop.run(s).metrics["peak_disc_surface_rise"]
        rho, c, k = spec.thermal.properties_at(320.0)
        predicted[material] = spec.thermal.partition / math.sqrt(rho * c * k)
    assert rises["grey-cast-iron"] > rises["forged-steel"] > rises["carbon-steel"]
    for a, b in (("grey-cast-iron", "forged-steel"), ("forged-steel", "carbon-steel")):
        assert rises[a] / rises[b] == pytest.approx(predicted[a] / predicted[b], rel=0.02)


def test_named_material_is_not_mixed_with_the_prototype_constants(write):
    from conftest import minimal_spec

    cast = load_spec(write(minimal_spec() + '\n[thermal]\nmaterial = "grey-cast-iron"\n')).spec.thermal
    assert cast.density is None and cast.specific_heat is None and cast.rho == 7200.0
    assert cast.properties_at(473.15) == (7200.0, 499.0, 47.5)
    override = load_spec(
        write(
            minimal_spec() + '\n[thermal]\nmaterial = "forged-steel"\nconductivity = "40 W/(m*K)"\n', "o.toml"
        )
    ).spec.thermal
    assert override.properties_at(400.0) == (7836.0, 492.0, 40.0)  # the stated field overrides the table
    generic = load_spec(write(minimal_spec() + '\n[thermal]\ndisc_mass = "130 kg"\n', "g.toml")).spec.thermal
    assert generic.material == "generic" and generic.properties_at(700.0) == (7854.0, 434.0, 60.5)


@pytest.mark.parametrize(
    ("section", "message"),
    [
        ('material = "bronze"', "thermal.material"),
        ('material = "generic"\ndensity = "7000 kg/m^3"', None),  # generic inherits the prototype's
        ("cells = 3", "thermal.cells"),
        ("cells = 201", "thermal.cells"),
        ('disc_mass = "5 kg"', "slab 1.38 mm deep"),
        ('disc_mass = "400 kg"', "slab 110 mm deep"),
        ('model = "three-node"', "thermal.model"),
    ],
)
def test_bad_conduction_fields_name_the_field(write, section, message):
    from conftest import minimal_spec

    path = write(minimal_spec() + f"\n[thermal]\n{section}\n")
    if message is None:
        assert load_spec(path).spec.thermal.rho == 7000.0
    else:
        with pytest.raises(SpecError, match=message):
            load_spec(path)


# --- the duty --------------------------------------------------------------------------------------


def test_duty_example_reports_the_new_peak_and_margin(sehb):
    """sehb duty on examples/metro-car-duty.toml: the friction surface peaks at 368 degC in the
    twelfth stop (regression; 357 degC with the two-node model), 32 K below the 400 degC limit."""
    run = sehb("duty", DUTY_EXAMPLE, "--json", timeout=300)
    assert run.code == ExitCode.OK, run.err
    doc = json.loads(run.out)
    peak = doc["peak_disc_temperature"]["sehb"] - 273.15
    assert 364.0 < peak < 372.0  # regression: 368 degC
    check = {c["name"]: c for c in doc["checks"]}["duty_disc_temperature"]
    assert check["passed"] and check["value"] == pytest.approx(peak + 273.15)
    rows = doc["stops"]["sehb"]
    assert rows[-1]["peak_surface_temperature"] == pytest.approx(peak + 273.15)
    assert rows[-1]["peak_surface_temperature"] - rows[-1]["temperature_at_command"] > 40.0


def test_duty_two_node_against_conduction():
    """The same duty with the two-node model: its peak is 11 K lower, its mean heat the same."""
    spec = load_spec(DUTY_EXAMPLE).spec
    options = duty.DutyOptions(stops=3, drag_distance=0.0)
    new = duty.duty(spec, options)
    old = duty.duty(
        spec.model_copy(update={"thermal": spec.thermal.model_copy(update={"model": "two-node"})}), options
    )
    assert new.peak() > old.peak() + 5.0
    last_new, last_old = new.stops["sehb"][-1], old.stops["sehb"][-1]
    assert last_new["temperature_after_dwell"] == pytest.approx(last_old["temperature_after_dwell"], abs=1.0)


def test_duty_sparsity_covers_the_disc():
    """duty_sparsity holds every non-zero of a finite-difference Jacobian of a duty phase."""
    spec = load_spec(DUTY_EXAMPLE).spec
    ds = duty.duty_setup(spec, duty.plan(spec, duty.DutyOptions()))
    vector = duty._brake_vector(ds, "sehb", core.VEHICLE_FREE, ds.friction_target, ds.conventional_normal)
    vector[core.FADE_ONSET] = 300.0
    y = np.concatenate([[15.0, 10.0, 1e5], np.linspace(600.0, 500.0, ds.cells)])
    sparsity = duty.duty_sparsity(ds.cells)
    dydt, sig = np.empty(len(y)), np.empty(core.N_DUTY_SIGNALS)
    core.duty_rates(0.0, y, vector, dydt, sig)
    f = dydt.copy()
    for j in range(len(y)):
        dy = y.copy()
        dy[j] += 1e-6 * max(abs(y[j]), 1.0)
        core.duty_rates(0.0, dy, vector, dydt, sig)
        assert not np.any((dydt != f) & ~sparsity[:, j]), j


@pytest.mark.heavy(3)
def test_coupled_duty_starts_each_stop_from_the_dwell_profile():
    """--coupled: the whole brake's stops begin from the disc's temperatures the dwell leaves (not a
    uniform disc), so the coupled stop and the force source see the same disc."""
    spec = load_spec(DUTY_EXAMPLE).spec
    options = duty.DutyOptions(stops=2, dwell=0.0, drag_distance=0.0, coupled=True)
    result = duty.duty(spec, options)
    trace = result.traces["sehb"]
    second = np.nonzero(trace["stop"] == 2)[0][0]
    cells = [trace[name][second] for name in core.disc_states(result.setup.cells)]
    assert cells[0] > cells[-1] + 5.0  # no dwell: the surface still far above the mid-plane
    assert trace["disc_surface_temperature"][second] == pytest.approx(cells[0], abs=1.0)


def test_stop_csv_keeps_the_disc_columns(sehb, tmp_path):
    csv = tmp_path / "stop.csv"
    # at mu_min: at mu_max the metro car's stop fails its pressure peak (a known failure)
    run = sehb("stop", METRO, "--speed", "40 km/h", "--mu", "0.3", "--no-compare", "--csv", csv)
    assert run.code == ExitCode.OK, run.err
    header = csv.read_text().splitlines()[0].split(",")
    for column in ("disc_surface_temperature [K]", "disc_bulk_temperature [K]", "disc_mean_temperature [K]"):
        assert column in header
    assert sum(1 for h in header if h.startswith("disc_temperature_")) == core.DISC_CELLS


def test_profile_of_the_wrong_length_is_refused(metro_stop_80):
    s, _ = metro_stop_80
    with pytest.raises(ValueError, match="disc_profile"):
        stop.initial_state(dataclasses.replace(s, disc_profile=np.full(3, 300.0)))


def test_duty_says_which_disc_it_heats(write):
    from conftest import minimal_spec

    spec = load_spec(
        write(minimal_spec() + '\n[thermal]\nmaterial = "forged-steel"\nconductivity = 40\n')
    ).spec
    note = duty.disc_notice(spec)
    assert "20 cells" in note and "forged-steel" in note and "conductivity as given" in note
    two = spec.model_copy(update={"thermal": spec.thermal.model_copy(update={"model": "two-node"})})
    assert "two lumped nodes" in duty.disc_notice(two)


def test_two_node_model_gives_the_former_results():
    """[thermal] model = "two-node" reproduces the former model's prototype stop from 120 km/h
    (regression, as documented before the conduction grid: surface 68.8, bulk 64.7, mean at
    standstill 64.9 degC), with the leak-free valve of that time (valve.leakage = 0)."""
    spec = load_spec().spec
    spec = with_leakage(spec)  # the leak-free valve of that time
    two = spec.model_copy(update={"thermal": spec.thermal.model_copy(update={"model": "two-node"})})
    m = stop.run(stop.setup(two, stop.StopOptions())).metrics
    assert m["peak_disc_temperature"] - 273.15 == pytest.approx(68.8, abs=0.05)
    assert m["peak_disc_bulk_temperature"] - 273.15 == pytest.approx(64.7, abs=0.05)
    assert m["final_disc_temperature"] - 273.15 == pytest.approx(64.9, abs=0.05)
