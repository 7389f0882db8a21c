"""Physical monotonicity of the sizing chain, over randomised designs (hypothesis)."""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from sehb_cli.physics import brake

positive = st.floats(min_value=1e-3, max_value=1e3, allow_nan=False)
ratio = st.floats(min_value=0.5, max_value=5.0)
area = st.floats(min_value=1e-5, max_value=1e-2)


@given(ratio, ratio, area, area)
def test_required_mu_rises_with_the_gear_ratio(i1, i2, a_sup, a_ba):
    lo, hi = sorted((i1, i2))
    assert brake.mu_required(lo, a_sup, a_ba) <= brake.mu_required(hi, a_sup, a_ba)


@given(
    st.floats(min_value=0.01, max_value=0.2),
    st.floats(min_value=0.01, max_value=0.2),
    st.floats(min_value=0.2, max_value=0.6),
)
def test_support_pressure_falls_as_the_bore_grows(b1, b2, rod_fraction):
    small, large = sorted((b1, b2))
    force = 6000.0
    rod = rod_fraction * small  # same rod in both
    assert force / brake.annulus_area(large, rod) <= force / brake.annulus_area(small, rod)
    assert force / brake.circle_area(large) <= force / brake.circle_area(small)


@given(
    st.floats(min_value=1e3, max_value=1e5),
    st.floats(min_value=1e3, max_value=1e5),
    st.floats(min_value=0.0, max_value=2.0),
    st.floats(min_value=-0.05, max_value=0.05),
)
def test_friction_force_rises_with_mass(m1, m2, d, slope):
    lo, hi = sorted((m1, m2))
    f = [brake.friction_force(brake.retardation_force(m, 4, 1.1, d, slope), 0.92, 0.245) for m in (lo, hi)]
    assert f[0] <= f[1] or math.isclose(f[0], f[1]) or (1.1 * d + slope * 9.81) < 0


@given(st.floats(min_value=1e6, max_value=1e10), st.floats(min_value=1e6, max_value=1e10))
def test_series_stiffness_is_below_each_part(c_pad, c_cd):
    c_tot = brake.total_stiffness(c_pad, c_cd)
    assert c_tot <= c_pad / 2 * (1 + 1e-12) and c_tot <= c_cd * (1 + 1e-12)


@settings(max_examples=50)
@given(
    st.floats(min_value=5.0, max_value=60.0),
    st.floats(min_value=100.0, max_value=2000.0),
    st.floats(min_value=0.0, max_value=2.0),
)
def test_deceleration_falls_as_the_stopping_distance_grows(v0, s, tr):
    if v0 * tr >= s:
        return
    assert brake.deceleration_from_stopping_distance(
        v0, s * 1.1, tr
    ) < brake.deceleration_from_stopping_distance(v0, s, tr)


@given(st.floats(min_value=0.05, max_value=0.6), st.floats(min_value=0.05, max_value=0.6), ratio, area, area)
def test_self_energisation_factor_is_one_at_the_required_mu(mu1, mu2, i_l, a_sup, a_ba):
    mu_req = brake.mu_required(i_l, a_sup, a_ba)
    assert math.isclose(brake.self_energisation_factor(mu_req, i_l, a_sup, a_ba), 1.0, rel_tol=1e-12)
    lo, hi = sorted((mu1, mu2))
    assert brake.self_energisation_factor(lo, i_l, a_sup, a_ba) <= brake.self_energisation_factor(
        hi, i_l, a_sup, a_ba
    )
