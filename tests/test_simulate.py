"""The nonlinear step response: accuracy against scipy, the Fig. 10 sequence, the SEHB's behaviour."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from conftest import printed_spec
from scipy.integrate import solve_ivp

from sehb_cli.errors import IntegrationError, ValidityError
from sehb_cli.model.brake import INDEX, JAC_SPARSITY, SCALES, STATES, BrakeModel
from sehb_cli.simulate import StepOptions, step_parameters, step_response
from sehb_cli.sizing import resolve

SPEC = printed_spec()
"""The prototype as printed (conftest.PRINTED): the mechanisms below were pinned on it."""


@pytest.fixture(scope="module")
def prototype_step():
    return step_response(SPEC, StepOptions(step=5000.0))


@pytest.mark.heavy(4)
# scipy's finite-difference Jacobian (scipy/integrate/_ivp/common.py, num_jac) multiplies up the
# step factor of columns whose differences it finds too small until it overflows; the solve still
# succeeds, and what is tested is its result against ours
@pytest.mark.filterwarnings("ignore:overflow encountered in multiply:RuntimeWarning")
def test_agrees_with_scipy_radau(prototype_step):
    """Independent reference: scipy's Radau at rtol 1e-10 on the same right-hand side.

    The issue's requirement: max error of the supporting force below 0.1 % of the step."""
    T = 0.3
    ours = step_response(SPEC, StepOptions(step=5000.0, t_end=T))
    model = BrakeModel(ours.params)
    ref = solve_ivp(
        model.rhs,
        (0, T),
        model.initial_state(),
        method="Radau",
        rtol=1e-10,
        atol=1e-10 * SCALES,
        dense_output=True,
    )
    assert ref.success
    force_ref = model.signals(0.0, ref.sol(ours.t).T)["support_force"]
    error = np.max(np.abs(ours.signals["support_force"] - force_ref))
    assert error < 0.001 * 5000.0, f"max error {error:.2f} N"


def test_fig10_sequence_of_events(prototype_step):
    """[PTMC07] Fig. 10: contact, breakaway, accumulator on block, reference reached, in this order
    and of the paper's order of magnitude (paper, from the step: 60, 75, 145, ~300 ms)."""
    m = prototype_step.metrics
    assert m["time_to_contact"] < m["time_to_breakaway"] < m["time_to_accumulator_block"] <= m["time_to_band"]
    assert 0.03 < m["time_to_contact"] < 0.3
    assert 0.0 < m["time_to_breakaway"] - m["time_to_contact"] < 0.1
    assert m["time_to_band"] < 0.5 and m["settled"]


def test_zero_steady_state_error_of_the_zero_overlap_valve():
    """At mu = 0.3 the paper's gain settles (Fig. 10) and the closed valve holds the force."""
    r = step_response(SPEC, StepOptions(step=5000.0, friction="constant", t_end=0.8))
    assert r.metrics["settled"]
    assert abs(r.metrics["steady_state_error"]) < 0.005
    assert r.passed


def test_open_loop_runs_away_until_the_end_stop():
    """Valve held open, no controller: self-energisation drives the force up until the supporting
    piston reaches its end stop (the open-loop instability of [PTMC07] Sec. 3)."""
    r = step_response(SPEC, StepOptions(step=5000.0, valve_open=1.0, t_end=0.5))
    force = r.signals["support_force"]
    design = 6073.0
    assert force.max() > 3 * design
    x = r.states[:, INDEX["x_support"]]
    assert x.max() == pytest.approx(r.params.stroke_a, rel=0.02)  # stopped by the end stop
    # exponential growth while self-energising: the rise accelerates before the stop
    i1, i2 = np.searchsorted(force, [0.5 * design, 2 * design])
    assert r.t[i2] - r.t[i1] < 0.2


def test_friction_change_does_not_move_the_controlled_force():
    """The SEHB's point: after mu steps 0.3 -> 0.4, the supporting (friction) force returns to the
    reference and the normal force falls by the ratio of the friction coefficients."""
    before = step_response(SPEC, StepOptions(step=5000.0, friction="constant", mu=0.3, t_end=0.4))
    after = step_response(
        SPEC, StepOptions(step=5000.0, friction="constant", mu=0.3, mu_change=(0.4, 0.4), t_end=0.8)
    )
    for r in (before, after):
        assert abs(r.metrics["final_support_force"] / 5000.0 - 1) < 0.02
    assert after.metrics["final_mu"] == pytest.approx(0.4)
    ratio = after.metrics["final_normal_force"] / before.metrics["final_normal_force"]
    assert ratio == pytest.approx(0.3 / 0.4, rel=0.03)
    assert after.metrics["final_friction_force"] == pytest.approx(
        before.metrics["final_friction_force"], rel=0.03
    )


def test_reverse_direction_loads_the_bore_side():
    r = step_response(SPEC, StepOptions(step=3000.0, direction="reverse", t_end=0.6))
    assert r.params.area_a > r.params.area_b  # bore side carries the force
    assert r.metrics["settled"]


def test_sparsity_pattern_covers_the_jacobian():
    """The analytic structure JAC_SPARSITY must contain every non-zero of a dense FD Jacobian."""
    spec, _ = resolve(SPEC)
    model = BrakeModel(step_parameters(spec, StepOptions(step=5000.0)))
    rng = np.random.default_rng(1)
    y0 = model.initial_state()
    for _ in range(30):
        n = len(STATES)
        y = y0 + rng.normal(size=n) * SCALES * np.array(
            [5, 0.1, 2, 2, 2, 0.2, 0.5, 1, 0.5, 0.1, 2, 2, 0.5, 0.5, 1]
        )
        f = model.rhs(0.0, y)
        for j in range(n):
            dy = np.zeros(n)
            dy[j] = 1e-6 * max(abs(y[j]), SCALES[j])
            col = (model.rhs(0.0, y + dy) - f) != 0
            assert not np.any(col & ~JAC_SPARSITY[:, j]), (
                STATES[j],
                np.array(STATES)[col & ~JAC_SPARSITY[:, j]],
            )


def test_batch_of_parameter_sets_equals_single_runs():
    """The right-hand side takes a leading batch axis of parameter sets (for sweeps)."""
    spec, _ = resolve(SPEC)
    base = step_parameters(spec, StepOptions(step=5000.0))
    mus = np.array([0.3, 0.35, 0.45])
    batch = BrakeModel(dataclasses.replace(base, mu=None).stack(mu=mus))
    y = np.tile(BrakeModel(base).initial_state(), (3, 1))
    y[:, INDEX["x_actuator"]] = 0.6e-3
    rates = batch.rhs(0.0, y)
    for i, mu in enumerate(mus):
        single = BrakeModel(dataclasses.replace(base, mu=float(mu))).rhs(0.0, y[i])
        assert np.allclose(rates[i], single, rtol=1e-12, atol=0)


def test_explicit_method_with_too_large_a_step_fails_cleanly():
    with pytest.raises(IntegrationError, match="non-finite|underflow|failed"):
        step_response(SPEC, StepOptions(step=5000.0, method="rk4", max_step=1e-3, t_end=0.2))


@pytest.mark.parametrize(
    ("options", "fragment"),
    [
        (StepOptions(step=-5.0), "--step"),
        (StepOptions(step=5000.0, t_end=0.0), "--t-end"),
        (StepOptions(step=5000.0, method="euler"), "--method"),
        (StepOptions(step=5000.0, mu=1.5), "--mu"),
        (StepOptions(step=5000.0, mu_change=(2.0, 0.4)), "--mu-change"),
        (StepOptions(step=5000.0, valve_open=2.0), "--valve-open"),
    ],
)
def test_bad_options_are_refused(options, fragment):
    with pytest.raises(ValidityError, match=fragment):
        options.validate()


def test_a_step_says_how_long_its_drift_would_hold_over_a_stop(sehb):
    """The prototype's step: its piston drifts in the tail (the leak) and the report says how long
    the stroke left lasts against the longest stop, and which commands judge the hold."""
    import json as _json

    doc = _json.loads(sehb("simulate", "--step", "5000N", "--json").out)
    (line,) = [n for n in doc["notices"] if "drifts" in n]
    rate, left = doc["metrics"]["drift_rate"], doc["metrics"]["stroke_reserve"]
    assert rate > 1e-3 and f"{rate * 1e3:+.2f} mm/s" in line and f"{left / rate:.1f} s at that rate" in line
    assert "27.8 s from 120 km/h" in line and "sehb stop judges the hold" in line
