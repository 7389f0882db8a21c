"""Verification of our integrators: tableau identities, observed order, stiff problems, events, batches.

Independent references: exact solutions, and scipy's solve_ivp (Radau, tight tolerances).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.integrate._ivp.rk import RK45

from sehb_cli.ode import DOPRI5, RK4, RODAS4, Event, solve


def oscillator(t, y):
    return np.stack([y[..., 1], -y[..., 0]], axis=-1)


def exact_oscillator(t):
    return np.array([np.cos(t), -np.sin(t)])


def nonlinear(t, y):
    """y' = -y^2 + t-dependent forcing with exact solution y = 1 / (1 + t) + sin(t)."""
    exact = 1 / (1 + t) + np.sin(t)
    return -(y**2) + exact**2 - 1 / (1 + t) ** 2 + np.cos(t)


# --- tableau identities -----------------------------------------------------------------------


def test_dopri5_tableau():
    A, B, C = DOPRI5.A, DOPRI5.B, DOPRI5.C
    assert np.allclose(A.sum(axis=1), C)  # row sums are the nodes
    assert B.sum() == pytest.approx(1.0)
    assert B @ C == pytest.approx(1 / 2) and B @ C**2 == pytest.approx(1 / 3)
    assert B @ C**3 == pytest.approx(1 / 4) and B @ C**4 == pytest.approx(1 / 5)
    assert B @ (A @ C[:5]) == pytest.approx(1 / 6)
    assert DOPRI5.E.sum() == pytest.approx(0.0, abs=1e-15)  # both weights sum to one
    # the dense output at theta = 1 reproduces the 5th-order weights
    assert np.allclose(DOPRI5.P.sum(axis=1)[:6], B) and DOPRI5.P.sum(axis=1)[6] == pytest.approx(0, abs=1e-12)


def test_dopri5_dense_output_matches_scipy():
    """Independent check of the continuous extension: scipy's RK45 carries the same one."""
    assert np.allclose(DOPRI5.P, RK45.P, rtol=1e-14, atol=1e-14)


def _rodas_gamma():
    g = RODAS4.gamma
    inv_gamma = np.eye(6) / g - RODAS4.C
    return np.linalg.inv(inv_gamma)


def test_rodas4_tableau_identities():
    """c and d follow from the transformed a and C [HW96, Eq. IV.7.25]; order conditions up to 4."""
    G = _rodas_gamma()
    alpha = RODAS4.a @ G
    assert np.allclose(alpha.sum(axis=1), RODAS4.c, atol=1e-12)
    assert np.allclose(G.sum(axis=1), RODAS4.d, atol=1e-12)
    b = RODAS4.m @ G
    g = RODAS4.gamma
    beta = alpha + G - np.diag(np.diag(G))
    c = RODAS4.c
    assert b.sum() == pytest.approx(1.0, abs=1e-12)
    assert b @ beta.sum(axis=1) == pytest.approx(0.5 - g, abs=1e-12)
    assert b @ c**2 == pytest.approx(1 / 3, abs=1e-12)
    assert b @ beta @ beta.sum(axis=1) == pytest.approx(1 / 6 - g + g**2, abs=1e-12)
    assert b @ c**3 == pytest.approx(1 / 4, abs=1e-12)


def test_rodas4_is_l_stable():
    """Stability function R(z) = 1 + z b^T (I - z B)^-1 1 with B = alpha + Gamma: |R(-inf)| = 0."""
    G = _rodas_gamma()
    beta_full = RODAS4.a @ G + G
    b = RODAS4.m @ G
    for z in (-1e8, -1e12):
        R = 1 + z * b @ np.linalg.solve(np.eye(6) - z * beta_full, np.ones(6))
        assert abs(R) < 1e-6
    for z in (-0.5, -2.0 + 3j, -50.0, 1e-3j):
        R = 1 + z * b @ np.linalg.solve(np.eye(6) - z * beta_full, np.ones(6))
        assert abs(R) <= 1 + 1e-12


# --- observed order ---------------------------------------------------------------------------


def _fixed_step_error(cls, h, **kw):
    # a huge rtol keeps the step-size control out; atol stays small, since it is the floor of the
    # finite-difference Jacobian's step (a coarse Jacobian would change the order observed)
    solver = cls(nonlinear, 0.0, np.array([1.0]), 1.0, first_step=h, max_step=h, rtol=1e3, atol=1e-12, **kw)
    while solver.status == "running":
        assert solver.step() is None
    return abs(solver.y[0] - (1 / 2 + np.sin(1.0)))


@pytest.mark.parametrize(
    ("cls", "order", "kw"),
    [
        (RK4, 4, {}),
        (DOPRI5, 5, {}),
        (RODAS4, 4, {"autonomous": False}),
    ],
)
def test_observed_order_of_convergence(cls, order, kw):
    """Error ratio over a halving of a fixed step (huge tolerances: no step-size control bites)."""
    hs = [0.1, 0.05, 0.025]
    errors = [_fixed_step_error(cls, h, **kw) for h in hs]
    observed = np.log2(errors[1] / errors[2])
    assert observed == pytest.approx(order, abs=0.35), errors


def test_rodas4_non_autonomous_needs_the_time_derivative():
    """Without the f_t term the method drops to order 1 on a time-dependent problem."""
    e = [_fixed_step_error(RODAS4, h, autonomous=True) for h in (0.05, 0.025)]
    assert np.log2(e[0] / e[1]) < 2


@pytest.mark.parametrize("method", ["rodas4", "dopri5", "rk4"])
def test_dense_output_accuracy(method):
    result = solve(
        oscillator,
        (0.0, 10.0),
        np.array([1.0, 0.0]),
        method=method,
        rtol=1e-9,
        atol=1e-11,
        **({"max_step": 0.01} if method == "rk4" else {}),
    )
    ts = np.linspace(0.0, 10.0, 333)
    err = np.abs(result.sol(ts) - exact_oscillator(ts).T).max()
    assert err < 1e-6
    assert np.abs(result.y[-1] - exact_oscillator(10.0)).max() < 1e-7


# --- stiff problems ---------------------------------------------------------------------------


def robertson(t, y):
    y1, y2, y3 = y[..., 0], y[..., 1], y[..., 2]
    return np.stack([-0.04 * y1 + 1e4 * y2 * y3, 0.04 * y1 - 1e4 * y2 * y3 - 3e7 * y2**2, 3e7 * y2**2], -1)


def test_robertson_against_radau():
    y0 = np.array([1.0, 0.0, 0.0])
    ours = solve(robertson, (0.0, 40.0), y0, rtol=1e-7, atol=np.array([1e-10, 1e-14, 1e-10]))
    ref = solve_ivp(robertson, (0.0, 40.0), y0, method="Radau", rtol=1e-11, atol=[1e-14, 1e-18, 1e-14])
    assert ours.success
    assert np.allclose(ours.y[-1], ref.y[:, -1], rtol=1e-5, atol=1e-12)
    assert ours.nsteps < 300  # an explicit method would need ~1e6 steps here


@pytest.mark.heavy(1.5)
def test_van_der_pol_stiff():
    mu = 1000.0

    def vdp(t, y):
        return np.stack([y[..., 1], mu * (1 - y[..., 0] ** 2) * y[..., 1] - y[..., 0]], -1)

    ours = solve(vdp, (0.0, 2000.0), np.array([2.0, 0.0]), rtol=1e-7, atol=1e-9)
    # the reference 100 times tighter than ours: at 1e-11 it moves the end value by 4e-13 only
    ref = solve_ivp(vdp, (0.0, 2000.0), [2.0, 0.0], method="Radau", rtol=1e-9, atol=1e-11)
    assert abs(ours.y[-1, 0] - ref.y[0, -1]) < 1e-4


# --- events and batches -----------------------------------------------------------------------


def test_event_location_is_exact():
    events = [
        Event("zero", lambda t, y: y[0], direction=-1),
        Event("stop", lambda t, y: t - 9.0, terminal=True),
    ]
    result = solve(oscillator, (0.0, 20.0), np.array([1.0, 0.0]), events=events, rtol=1e-10, atol=1e-12)
    assert result.t_events["zero"] == pytest.approx([np.pi / 2, 5 * np.pi / 2], abs=1e-8)
    assert result.status == "terminated" and result.t[-1] == pytest.approx(9.0)


def test_batch_equals_single_runs():
    """A batch of members is integrated with one common step; each member agrees with its own run."""
    omegas = np.array([1.0, 2.0, 3.0])

    def fun(t, y):
        w = omegas if y.ndim == 2 and y.shape[0] == 3 else omegas[:, None, None]
        return np.stack([y[..., 1], -((w if y.ndim == 2 else w) ** 2) * y[..., 0]], -1)

    def batch_fun(t, y):  # y: (3, 2) or the Jacobian stack (3 * 3, 2)
        w = np.repeat(omegas, y.shape[0] // 3)
        return np.stack([y[:, 1], -(w**2) * y[:, 0]], -1)

    y0 = np.tile([1.0, 0.0], (3, 1))
    batch = solve(
        batch_fun,
        (0.0, 3.0),
        y0,
        rtol=1e-9,
        atol=1e-11,
        jac=lambda t, y: np.array([[[0, 1], [-w * w, 0]] for w in omegas]),
    )
    for i, w in enumerate(omegas):
        assert batch.y[-1, i, 0] == pytest.approx(np.cos(3 * w), abs=1e-6)


def test_step_size_underflow_is_reported():
    def blow_up(t, y):
        return y**3

    result = solve(blow_up, (0.0, 2.0), np.array([1.0]), rtol=1e-6, atol=1e-9)
    assert result.status == "failed" and ("underflow" in result.message or "non-finite" in result.message)


# --- non-autonomous and badly scaled problems -------------------------------------------------


PR_LAMBDA = 1e6
"""Stiffness of the Prothero-Robinson problem [HW96, Sec. IV.15, Eq. 15.1]."""


def prothero_robinson(t, y):
    """y' = -lambda (y - g(t)) + g'(t) with g = sin: the exact solution from y(0) = g(0) is g(t)."""
    return -PR_LAMBDA * (y - np.sin(t)) + np.cos(t)


def test_prothero_robinson_with_the_default_settings():
    """Non-autonomous and stiff: with the time derivative the step follows the accuracy of sin(t);
    a method assuming autonomy collapses its step to ~1e-7 s (millions of steps). Budgeted, so that
    a collapse fails instead of running on."""
    solver = RODAS4(prothero_robinson, 0.0, np.array([0.0]), 10.0)
    error = 0.0
    for _ in range(2000):
        assert solver.step() is None
        error = max(error, abs(solver.y[0] - np.sin(solver.t)))
        if solver.status == "finished":
            break
    assert solver.status == "finished", f"t = {solver.t:.3g} after {solver.nsteps} steps"
    assert error < 1e-6  # the default tolerances: rtol 1e-6, atol 1e-9
    result = solve(prothero_robinson, (0.0, 10.0), np.array([0.0]))
    assert result.success and abs(result.y[-1, 0] - np.sin(10.0)) < 1e-6


@pytest.fixture(scope="module")
def robertson_1e11():
    """Robertson at t = 1e11 by scipy's Radau at rtol 1e-11 with the exact Jacobian (agrees with
    rtol 1e-13 to 3e-13 in every component)."""
    ref = solve_ivp(
        robertson,
        (0.0, 1e11),
        [1.0, 0.0, 0.0],
        method="Radau",
        rtol=1e-11,
        atol=1e-22,
        jac=robertson_jacobian,
    )
    return ref.y[:, -1]


def test_robertson_to_1e11_keeps_the_small_component_accurate(robertson_1e11):
    """y2 falls to 8e-14 by t = 1e11, far below a typical atol/rtol: the difference step relative to
    it keeps the Jacobian, and nine digits, where a step floored at atol/rtol keeps about seven."""
    y0 = np.array([1.0, 0.0, 0.0])
    ours = solve(robertson, (0.0, 1e11), y0, rtol=1e-8, atol=1e-16)
    assert ours.success
    rel = np.abs(ours.y[-1] - robertson_1e11) / np.abs(robertson_1e11)
    assert rel[1] < 3e-8, rel  # at least 7.5 significant digits on y2
    assert rel[0] < 3e-8 and rel[2] < 1e-12
    assert ours.nsteps < 2500


def robertson_jacobian(t, y):
    y1, y2, y3 = y
    return np.array(
        [[-0.04, 1e4 * y3, 1e4 * y2], [0.04, -1e4 * y3 - 6e7 * y2, -1e4 * y2], [0.0, 6e7 * y2, 0.0]]
    )


def test_difference_step_is_relative_down_to_atol():
    from sehb_cli.ode.rosenbrock import difference_step

    y = np.array([1.0, 8e-14, 1e-30, 0.0])
    delta = difference_step(y, np.array([1e-6, 1e-16, 1e-20, 1e-20]))
    root_eps = np.sqrt(np.finfo(float).eps)
    assert delta == pytest.approx(root_eps * np.array([1.0, 8e-14, 1e-20, 1e-20]))
    # the compiled loop's step is the same rule, component by component
    from sehb_cli.ode import control

    atol = np.array([1e-6, 1e-16, 1e-20, 0.0])
    compiled_steps = [control.difference_step(v, a) for v, a in zip(y, atol, strict=True)]
    assert compiled_steps == pytest.approx(difference_step(y, atol), rel=1e-15)
