"""Spec loading: defaults from the prototype, strictness, cross-field rules, ISO 3320 choices."""

from __future__ import annotations

import pytest
from conftest import PROTOTYPE, minimal_spec

from sehb_cli.errors import SpecError
from sehb_cli.io import load_spec, prototype_text
from sehb_cli.physics import iso3320
from sehb_cli.sizing import resolve, size


def test_packaged_prototype_equals_configs_file():
    """The built-in default is configs/ifas-prototype.toml, byte for byte."""
    assert prototype_text() == PROTOTYPE.read_text(encoding="utf-8")


def test_configs_file_and_builtin_give_the_same_spec():
    assert load_spec(PROTOTYPE).spec == load_spec().spec
    assert load_spec(PROTOTYPE).defaults == ()


def test_minimal_spec_takes_prototype_defaults_and_says_so(write):
    loaded = load_spec(write(minimal_spec()))
    assert "valve" in loaded.default_sections
    assert "vehicle.rotary_inertia_factor" in loaded.defaults
    assert "requirements.deceleration" not in loaded.defaults  # never inherited: exact value used
    assert loaded.spec.requirements.deceleration is None
    assert loaded.spec.vehicle.mass == 40e3
    # the prototype's known failure describes the prototype, not a design that inherits from it
    assert load_spec().spec.requirements.known_failures
    assert loaded.spec.requirements.known_failures == {}


def test_minimal_spec_sizes_its_own_vehicle(write):
    """A 40 t car on 8 discs at 80 km/h, 350 m: checked against the closed-form chain by hand."""
    result = size(load_spec(write(minimal_spec())).spec)
    v0, s, tr, k_r, slope, g = 80 / 3.6, 350.0, 0.8, 1.1, 0.04, 9.81
    d = v0**2 / (2 * (s - v0 * tr))
    f_d = 40e3 / 8 * (k_r * d + slope * g)
    assert result.value("deceleration") == pytest.approx(d, rel=1e-12)
    assert result.value("retardation_force") == pytest.approx(f_d, rel=1e-12)
    assert result.value("friction_force") == pytest.approx(f_d * 0.84 / (2 * 0.23), rel=1e-12)
    assert result.value("support_force") == pytest.approx(f_d * 0.84 / (2 * 0.23) / 1.8, rel=1e-12)
    assert result.value("stopping_distance") == pytest.approx(350.0, rel=1e-9)


@pytest.mark.parametrize(
    ("edit", "fragment"),
    [
        (('mass = "40 t"', 'mas = "40 t"'), "vehicle.mas: unknown field (did you mean 'mass'?)"),
        (('mass = "40 t"', "mass = -40"), "vehicle.mass: -40 kg is outside the plausible range 1000 to"),
        (('max_speed = "80 km/h"', 'max_speed = "120 kg"'), "vehicle.max_speed: '120 kg' is a mass"),
        (("discs = 8", "discs = 4.5"), "vehicle.discs"),
        (('diameter_worn = "770 mm"', 'diameter_worn = "900 mm"'), "wheel: diameter_worn"),
        (('friction_radius = "230 mm"', 'friction_radius = "400 mm"'), "does not fit inside the worn wheel"),
        (("[disc]", "[disk]"), "[disk]: unknown section (did you mean 'disc'?)"),
    ],
)
def test_bad_specs_name_the_field(write, edit, fragment):
    text = minimal_spec().replace(*edit)
    with pytest.raises(SpecError) as info:
        load_spec(write(text))
    assert fragment in str(info.value)


def test_missing_required_section(write):
    text = (
        minimal_spec()
        .replace("[wheel]", "")
        .replace('diameter_new = "840 mm"', "")
        .replace('diameter_worn = "770 mm"', "")
    )
    with pytest.raises(SpecError, match=r"\[wheel\]: required section missing"):
        load_spec(write(text))


def test_a_misspelt_required_section_is_one_line(write):
    """[vehicel] for [vehicle]: one line, the misspelling's, naming the section it meant and that it
    is required (it was two: "[vehicle]: required section missing" first, the hint second)."""
    with pytest.raises(SpecError) as info:
        load_spec(write(minimal_spec().replace("[vehicle]", "[vehicel]")))
    (line,) = str(info.value).splitlines()
    assert "[vehicel]: unknown section (did you mean 'vehicle'?); [vehicle] is required" in line
    assert "mass, max_speed, discs" in line


def test_free_run_longer_than_stopping_distance(write):
    text = minimal_spec(distance="10 m")
    with pytest.raises(SpecError, match="requirements.stopping_distance: the vehicle covers"):
        size(load_spec(write(text)).spec)


@pytest.mark.parametrize(
    ("section", "fragment"),
    [
        ('[calliper]\ngear_ratio = 1.8\nsupport_lever = "0.4 m"\nfriction_lever = "0.2 m"\n', "not both"),
        ('[calliper]\nsupport_lever = "0.4 m"\n', "give gear_ratio, or both"),
        ('[stiffness]\ncalliper = "175 kN/mm"\n', "give calliper_and_disc, or both"),
        ('[actuator]\nbore = "50 mm"\nrod = "63 mm"\n', "must be smaller than bore"),
        ("[friction]\nmu_min = 0.5\nmu_max = 0.3\n", "mu_min 0.5 is larger than mu_max 0.3"),
    ],
)
def test_cross_field_rules(write, section, fragment):
    with pytest.raises(SpecError, match=fragment):
        load_spec(write(minimal_spec() + section))


def test_levers_give_the_gear_ratio(write):
    spec = load_spec(
        write(minimal_spec() + '[calliper]\nsupport_lever = "441 mm"\nfriction_lever = "245 mm"\n')
    )
    assert spec.spec.calliper.ratio == pytest.approx(1.8)
    assert not any(path.startswith("calliper") for path in spec.defaults)


def test_iso3320_choice_reproduces_the_prototype_cylinders(write):
    """With both directions of travel, mu_min = 0.3 and 80 bar, the rules choose 40/25 and 80/50."""
    text = prototype_text()
    for line in ('bore = "40 mm"', 'rod = "25 mm"', 'bore = "80 mm"', 'rod = "50 mm"'):
        text = text.replace(line, "")
    text = text.replace("# adhesion_limit and max_pressure", 'max_pressure = "80 bar"\n#')
    spec, choices = resolve(load_spec(write(text)).spec)
    assert (spec.support_cylinder.bore, spec.support_cylinder.rod) == pytest.approx((0.040, 0.025))
    assert (spec.actuator.bore, spec.actuator.rod) == pytest.approx((0.080, 0.050))
    assert {c.field for c in choices} == {
        "support_cylinder.bore",
        "support_cylinder.rod",
        "actuator.bore",
        "actuator.rod",
    }


def test_forward_travel_needs_a_smaller_actuator(write):
    """Forward only, annulus loaded: A_BA >= i_L A_ann / (2 mu_min) = 22.97 cm^2 -> 63 mm."""
    text = minimal_spec() + '[actuator]\nstroke = "70 mm"\n'
    text = text.replace("discs = 8", 'discs = 8\ntravel = "forward"')
    result = size(load_spec(write(text)).spec)
    assert result.spec.actuator.bore == pytest.approx(0.063)
    assert [c.name for c in result.checks if c.name.startswith("self_")] == ["self_energisation_annulus"]
    assert any("not checked" in n for n in result.notices)


def test_support_bore_needs_a_pressure_limit(write):
    with pytest.raises(SpecError, match="requirements.max_pressure is not given"):
        size(load_spec(write(minimal_spec() + "[support_cylinder]\n")).spec)


def test_support_bore_chosen_under_the_limit(write):
    text = minimal_spec(extra_requirements='max_pressure = "60 bar"\n') + "[support_cylinder]\n"
    result = size(load_spec(write(text)).spec)
    bore = result.spec.support_cylinder.bore
    assert result.value("support_pressure_max") <= 60e5
    smaller = max(b for b in iso3320.BORES if b < bore)
    rod = iso3320.rod_for_bore(smaller)
    assert result.value("support_force") / (3.141592653589793 / 4 * (smaller**2 - rod**2)) > 60e5


def test_double_rod_cylinder_has_one_precondition(write):
    text = minimal_spec() + '[support_cylinder]\nbore = "40 mm"\nrod = "25 mm"\nrod_ends = "double"\n'
    result = size(load_spec(write(text)).spec)
    assert result.value("mu_required_annulus") == result.value("mu_required_bore")
    assert [c.name for c in result.checks if c.name.startswith("self_")] == ["self_energisation_annulus"]


def test_design_table_is_accepted_and_ignored(write):
    text = prototype_text() + "\n[design]\nanything = 1\n"
    assert load_spec(write(text)).spec.vehicle == load_spec().spec.vehicle
