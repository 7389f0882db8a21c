"""Linear stability over the envelope: the analytic criterion, its bounds, the numerical Jacobian,
and confirmation by simulation."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sehb_cli.io import load_spec
from sehb_cli.model.parameters import from_spec, valve_conductance
from sehb_cli.ode import solve
from sehb_cli.physics import linear
from sehb_cli.simulate import StepOptions, step_response
from sehb_cli.sizing import resolve
from sehb_cli.stability import REDUCED_MODEL_HOLDS, analyse_point, check, numerical_poles

SPEC = load_spec().spec


@pytest.fixture(scope="module")
def envelope():
    return check(SPEC)


def test_valve_conductance_per_edge():
    """NOTES 3: B = 2 l/min / sqrt(35 bar) = 1.78e-8 m^3/(s sqrt(Pa)) per metering edge."""
    assert valve_conductance(SPEC) == pytest.approx(1.78e-8, abs=0.005e-8)


def test_mechanical_compliance_of_the_prototype():
    """NOTES 3: A_BA^2 / c_tot is about 2.9e-13 m^3/Pa, several times the oil term."""
    mech = linear.hydraulic_capacitance(0.0, 1.0, np.pi / 4 * 0.08**2, 87.5e6)
    assert mech == pytest.approx(2.9e-13, abs=0.05e-13)
    oil = 186e-6 / 1.6e9
    assert mech > 2 * oil


def test_full_form_pole_vanishes_at_the_self_energisation_limit():
    """NOTES 3: s = (V_Qdp / C_H)(kappa - 1) is zero at kappa = 1; the paper's form is not."""
    assert linear.open_loop_pole(1e-12, 4e-13, 1.0, "full") == 0.0
    assert linear.open_loop_pole(1e-12, 4e-13, 1.0, "paper") == pytest.approx(2.5)


def test_eq18_forms():
    """Eq. 18 as printed: K V_Qy > V_Qdp / A_Sup; full form: V_Qdp (1/A_Sup - i_L/(2 mu A_BA))."""
    v_qy, v_qdp, a_sup, mu, a_ba, i_l = 3e-5, 2e-12, 7.66e-4, 0.3, 5.03e-3, 1.8
    assert linear.gain_min(v_qy, v_qdp, a_sup, mu, a_ba, i_l, "paper") == pytest.approx(
        v_qdp / (v_qy * a_sup)
    )
    full = linear.gain_min(v_qy, v_qdp, a_sup, mu, a_ba, i_l, "full")
    assert full == pytest.approx(v_qdp * (1 / a_sup - i_l / (2 * mu * a_ba)) / v_qy)
    assert 0 < full < linear.gain_min(v_qy, v_qdp, a_sup, mu, a_ba, i_l, "paper")


@settings(max_examples=60, deadline=None)
@given(
    st.floats(0.5, 40.0),
    st.floats(1e7, 3e8),
    st.floats(1e-3, 5e-3),
    st.floats(50.0, 400.0),
    st.floats(0.3, 1.2),
)
def test_routh_bound_matches_the_eigenvalues(pole, b, g, omega, zeta):
    """Just below K_max every closed-loop pole has a negative real part; just above, one does not."""
    k_max = linear.gain_max(pole, b, g, omega, zeta)
    k_min = pole / (b * g)
    if k_max <= k_min * 1.01:
        return
    assert np.max(linear.closed_loop_poles(pole, b, g, k_max * 0.99, omega, zeta).real) < 0
    assert np.max(linear.closed_loop_poles(pole, b, g, k_max * 1.01, omega, zeta).real) > 0
    assert np.max(linear.closed_loop_poles(pole, b, g, k_min * 0.99, omega, zeta).real) > 0


@pytest.fixture(scope="module")
def service():
    """The prototype with constant friction: the envelope's mu is the sizing's 0.30 to 0.45."""
    from sehb_cli.io import parse_toml, prototype_text, validate

    text = prototype_text().replace('model = "state-dependent"', 'model = "constant"')
    return validate(parse_toml(text, "service"), "service")


def test_prototype_gain_is_above_the_upper_bound(envelope):
    """Finding: with the 30 Hz valve the paper's 0.9e-3 /N exceeds K_max where the state-dependent
    mu is high (low sliding speed); for mu up to 0.41 it is stable at every force and opening."""
    assert not envelope.stable
    assert envelope.gain_max < 0.9e-3 < 2 * envelope.gain_max
    assert envelope.worst_max.mu > 0.45
    assert all(p.stable_at(0.9e-3) for p in envelope.points if p.mu <= 0.41)


@pytest.fixture(scope="module")
def service_check(service):
    return check(service)


def test_service_envelope_interval(service_check):
    """Over the sizing's friction range the interval exists and the paper's gain is just above it
    (regression values: [0.55e-3, 0.85e-3] /N, worst at mu = 0.45)."""
    r = service_check
    assert r.mu_range == (0.3, 0.45)
    assert 0.5e-3 < r.gain_min < r.gain_max < 0.9e-3
    assert r.worst_max.mu == pytest.approx(0.45)


def test_numerical_jacobian_agrees_with_the_analytic_pole(envelope):
    """The nonlinear model linearised at the same points has an unstable eigenvalue within 20 %
    of the analytic full-form pole (measured 7 to 16 %: the reduced model has no meter-out edge and a
    stiff supporting side). Regression tolerance, not a paper value."""
    chosen = [
        p
        for p in envelope.points
        if p.opening == 0.1 and p.side == "forward" and p.mu < 0.6 and p.force > 2000
    ][::5]
    assert len(chosen) >= 4
    for point in chosen:
        eig = numerical_poles(SPEC, point)
        real = eig[eig.real > 0].real  # where it meets the second slow mode the two form a complex pair
        assert len(real) > 0
        closest = real[np.argmin(np.abs(real - point.pole))]
        assert closest == pytest.approx(point.pole, rel=0.2)


def test_reduced_model_equals_the_nonlinear_jacobian_with_its_holds(envelope):
    """With the states the reduced model takes as constant held (chamber B, low-pressure line, ring),
    the nonlinear model's Jacobian has the analytic full-form pole (measured within 0.3 %)."""
    chosen = [
        p
        for p in envelope.points
        if p.opening in (0.1, 0.5) and p.side == "forward" and p.mu < 0.45 and p.force > 2000
    ][::4]
    assert len(chosen) >= 4
    for point in chosen:
        eig = numerical_poles(SPEC, point, hold=REDUCED_MODEL_HOLDS)
        real = eig[eig.real > 0].real
        assert np.min(np.abs(real / point.pole - 1)) < 0.02


def test_gain_inside_the_interval_settles(service, service_check):
    """Nonlinear: a gain inside the service interval settles at the worst friction coefficient."""
    r = service_check
    gain = 0.5 * (r.gain_min + r.gain_max)
    assert check(service, gain).stable
    response = step_response(service, StepOptions(step=5000.0, gain=gain, mu=0.45, friction="constant"))
    assert response.metrics["settled"] and response.metrics["final_deviation"] < 0.01


def test_gain_above_the_upper_bound_oscillates(envelope):
    """Nonlinear: the paper's gain at mu = 0.6 and full force, where K_max is exceeded, limit-cycles."""
    r = step_response(SPEC, StepOptions(step=6073.0, friction="constant", mu=0.6, t_end=0.8))
    assert not r.metrics["settled"] and r.metrics["final_deviation"] > 0.1


def _linear_response(point, params, gain, t_end=2.0):
    """Step response of the reduced third-order loop (actuator pressure, spool) at one point."""
    b = point.v_qy / point.capacitance
    g = linear.self_energisation_gain(point.mu, params.actuator_area_bore, params.gear_ratio)
    w, z = params.valve_omega, params.valve_damping

    def rhs(t, x):
        p, y, yd = x[..., 0], x[..., 1], x[..., 2]
        u = gain * (100.0 - g * p)  # a 100 N step of the reference
        return np.stack([point.pole * p + b * y, yd, w * w * (u - y) - 2 * z * w * yd], -1)

    return solve(rhs, (0, t_end), np.zeros(3), rtol=1e-8, atol=1e-10)


def test_linear_loop_below_the_lower_bound_drifts_away(envelope):
    """At the worst case of K_min the linearised loop drifts away below the bound and settles above."""
    point = envelope.worst_min
    spec, _ = resolve(SPEC)
    params = from_spec(spec, reference=0.0, direction=point.side, mu=point.mu)
    g = linear.self_energisation_gain(point.mu, params.actuator_area_bore, params.gear_ratio)
    below = _linear_response(point, params, 0.5 * point.gain_min)
    above = _linear_response(point, params, 0.5 * (point.gain_min + point.gain_max))
    assert abs(g * below.y[-1, 0]) > 1e3  # runs away from the 100 N reference
    assert g * above.y[-1, 0] == pytest.approx(
        100.0
        * (1 - point.pole / (point.v_qy / point.capacitance * g * 0.5 * (point.gain_min + point.gain_max)))
        ** -1,
        rel=0.05,
    )


def test_point_without_self_energisation_is_left_out():
    spec, _ = resolve(SPEC)
    params = from_spec(spec, reference=0.0, mu=0.3)
    assert analyse_point(params, "forward", 0.05, 3000.0, 0.5, 0.9e-3) is None  # mu far below 0.137


def test_cli_exit_codes_and_json(sehb, service_check, write):
    run = sehb("check-stability")
    assert run.code == 1 and "above K_max" in run.out and "margin of K_R" in run.out
    from sehb_cli.io import prototype_text

    path = write(prototype_text().replace('model = "state-dependent"', 'model = "constant"'))
    r = service_check
    inside = 0.5 * (r.gain_min + r.gain_max)
    assert sehb("check-stability", path, "--gain", f"{inside:.6e} 1/N").code == 0
    low = sehb("check-stability", path, "--gain", f"{0.5 * r.gain_min:.6e} 1/N")
    assert low.code == 1 and "below K_min" in low.out
    doc = json.loads(sehb("check-stability", "--json").out)
    assert set(doc) >= {
        "stable",
        "gain",
        "gain_min",
        "gain_max",
        "worst_case",
        "open_loop_unstable_poles",
        "points",
    }
    assert doc["stable"] is False and doc["gain"] == pytest.approx(0.9e-3)
    assert doc["open_loop_unstable_poles"] == 1
    assert sehb("check-stability", "--gain", "0.9e-3 N").code == 2
