"""The compiled core: the generic compiled RODAS4 on problems with exact solutions, the brake against
the Python integrator on the same model, batches against single runs, memory, and the disk cache."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import printed_spec
from numba import carray

from sehb_cli.io import load_spec
from sehb_cli.jit import lazy_cfunc
from sehb_cli.model.brake import SCALES, BrakeModel
from sehb_cli.ode import compiled
from sehb_cli.simulate import StepOptions, step_parameters, step_response
from sehb_cli.sizing import resolve

SPEC = load_spec().spec
HUNTING = printed_spec()
"""The prototype as printed (conftest.PRINTED): at mu 0.6 its force hunts, a run of many steps."""
LAMBDA = 1e5


@lazy_cfunc(compiled.RHS_SIGNATURE)  # compiled on first use, cached on disk
def prothero_robinson(t, y_ptr, n, p_ptr, out_ptr):
    """y' = -lambda (y - cos t) - sin t, exact y = cos t from y(0) = 1 (stiff, non-autonomous)."""
    y = carray(y_ptr, n)
    out = carray(out_ptr, n)
    out[0] = -LAMBDA * (y[0] - math.cos(t)) - math.sin(t)


@lazy_cfunc(compiled.RHS_SIGNATURE)  # compiled on first use, cached on disk
def crossing(t, y_ptr, n, p_ptr, out_ptr):
    y = carray(y_ptr, n)
    out = carray(out_ptr, 2)
    out[0] = y[0] - 0.5  # cos t = 0.5 at t = pi / 3 (falling)
    out[1] = y[0] + 0.5  # terminal: cos t = -0.5 at t = 2 pi / 3


def _problem(events=True):
    return compiled.CompiledProblem(
        rhs=prothero_robinson.address,
        sparsity=np.ones((1, 1), bool),
        scale=np.ones(1),
        events=crossing.address if events else 0,
        n_events=2 if events else 0,
        directions=(-1, -1) if events else (),
        terminal=(False, True) if events else (),
        autonomous=False,
    )


def test_non_autonomous_stiff_problem_and_events():
    grid = np.linspace(0.0, 2.0, 41)
    r = compiled.solve(_problem(), (0.0, 3.0), np.array([1.0]), np.zeros(1), grid, rtol=1e-8, atol=1e-10)
    assert r.status == 1  # the terminal event ended it
    assert r.t_events[0] == pytest.approx(math.pi / 3, abs=1e-7)
    assert r.t_events[1] == pytest.approx(2 * math.pi / 3, abs=1e-7)
    assert r.t_end == pytest.approx(2 * math.pi / 3, abs=1e-7)
    reached = grid <= r.t_end
    # between steps the order-3 dense output of RODAS loses accuracy on this stiff problem
    # (measured 2e-5 at rtol 1e-8, 4e-11 at 1e-10); the step ends are the method's order 4
    assert np.allclose(r.y[reached, 0], np.cos(grid[reached]), atol=1e-4)
    assert np.all(np.isnan(r.y[~reached]))  # nothing written past the terminal event
    assert r.nsteps < 500  # a stiff method: an explicit one would need ~1e5 steps at lambda 1e5


@pytest.mark.heavy(2)
def test_assuming_autonomy_on_a_non_autonomous_problem_is_refused_by_accuracy():
    """Told it is autonomous, the method misses f_t and the answer is wrong by far more than rtol."""
    bad = compiled.CompiledProblem(
        rhs=prothero_robinson.address, sparsity=np.ones((1, 1), bool), scale=np.ones(1), autonomous=True
    )
    grid = np.array([0.0, 1.0])
    r = compiled.solve(bad, (0.0, 1.0), np.array([1.0]), np.zeros(1), grid, rtol=1e-8, atol=1e-10)
    good = compiled.solve(
        _problem(False), (0.0, 1.0), np.array([1.0]), np.zeros(1), grid, rtol=1e-8, atol=1e-10
    )
    assert abs(good.y[-1, 0] - math.cos(1.0)) < 1e-7
    assert abs(r.y[-1, 0] - math.cos(1.0)) > 1e-7 or r.nsteps > 10 * good.nsteps


def test_compiled_and_python_integrators_agree_on_the_brake():
    """One model, two integrators: the compiled RODAS4 and the Python one, within the tolerance
    the brake is integrated to (the force within 0.1 % of the step)."""
    options = dict(step=5000.0, t_end=0.3)
    fast = step_response(SPEC, StepOptions(**options))
    slow = step_response(SPEC, StepOptions(**options, compiled=False))
    error = np.max(np.abs(fast.signals["support_force"] - slow.signals["support_force"]))
    assert error < 5.0, error
    for name in ("contact", "breakaway", "accumulator_on_block"):
        assert fast.events[name] == pytest.approx(slow.events[name], abs=2e-4)


def test_batch_members_equal_their_single_runs_exactly():
    """Each member of a batch is its own integration: bit for bit the single run, whatever the threads."""
    spec, _ = resolve(SPEC)
    params = step_parameters(spec, StepOptions(step=5000.0, friction="constant")).stack(
        mu=np.array([0.3, 0.38, 0.45, 0.6])
    )
    model = BrakeModel(params)
    problem = model.problem()
    grid = np.linspace(0.0, 0.3, 301)
    batch = compiled.solve(problem, (0.0, 0.3), model.initial_state(), model.vector, grid)
    for i in range(4):
        single = compiled.solve(problem, (0.0, 0.3), model.initial_state()[i], model.vector[i], grid)
        assert np.array_equal(batch.y[i], single.y)
        assert np.array_equal(batch.t_events[i], single.t_events, equal_nan=True)


def test_a_batch_on_one_thread_equals_the_batch_on_all():
    """The members run on a pool of threads (the loop releases the GIL): one thread or several,
    the same numbers."""
    spec, _ = resolve(SPEC)
    params = step_parameters(spec, StepOptions(step=5000.0, friction="constant")).stack(
        mu=np.linspace(0.3, 0.6, 6)
    )
    model = BrakeModel(params)
    grid = np.linspace(0.0, 0.2, 21)
    runs = []
    for threads in (1, 4):
        compiled.limit_threads(threads)
        try:
            runs.append(
                compiled.solve(model.problem(), (0.0, 0.2), model.initial_state(), model.vector, grid)
            )
        finally:
            compiled.limit_threads(64)
    assert np.array_equal(runs[0].y, runs[1].y)
    assert np.array_equal(runs[0].nsteps, runs[1].nsteps)


def test_memory_follows_the_output_grid_not_the_steps():
    spec, _ = resolve(HUNTING)
    model = BrakeModel(step_parameters(spec, StepOptions(step=5000.0, mu=0.6)))  # hunts: many steps
    r = compiled.solve(model.problem(), (0.0, 3.0), model.initial_state(), model.vector, np.array([0.0, 3.0]))
    assert r.success and r.y.shape == (2, len(SCALES)) and r.nsteps > 5000


def _run(env, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "sehb_cli", "simulate", "--step", "5000N", "--friction", "constant", "--json"],
        capture_output=True,
        text=True,
        env={**os.environ, **env},
        timeout=600,
        cwd=cwd,
    )


def test_warm_up_runs_the_prototype_cleanly(capfd):
    """The warm-up that compiles every part up front: the prototype's short step, a batch and the
    linearisation, with nothing on stderr."""
    from sehb_cli.simulate import warm_up

    warm_up(SPEC)
    assert capfd.readouterr().err == ""


def test_a_cache_folder_that_cannot_be_written_still_works():
    run = _run({"NUMBA_CACHE_DIR": "/proc/sehb-no-cache-here"})
    assert run.returncode == 0, run.stderr
    assert "Traceback" not in run.stderr and "Warning" not in run.stderr


@pytest.mark.slow
def test_first_run_compiles_and_says_so_later_runs_load_the_cache(tmp_path):
    first = _run({"NUMBA_CACHE_DIR": str(tmp_path)})
    assert first.returncode == 0 and "runs, once per install" in first.stderr
    assert "compiled in" in first.stderr
    assert "Traceback" not in first.stderr and "Exception" not in first.stderr
    second = _run({"NUMBA_CACHE_DIR": str(tmp_path)})
    assert second.returncode == 0 and "compiling" not in second.stderr
    assert any(tmp_path.rglob("*.nbi"))


# --- one RODAS4: the compiled loop and the Python class take the same steps ---------------------


@lazy_cfunc(compiled.RHS_SIGNATURE)  # compiled on first use, cached on disk
def robertson(t, y_ptr, n, p_ptr, out_ptr):
    """Robertson's reactions [HW96, Sec. IV.10, Eq. 10.3] with k3 = p[0] (1e4 in the original)."""
    y = carray(y_ptr, n)
    p = carray(p_ptr, 1)
    out = carray(out_ptr, n)
    out[0] = -0.04 * y[0] + p[0] * y[1] * y[2]
    out[1] = 0.04 * y[0] - p[0] * y[1] * y[2] - 3e7 * y[1] ** 2
    out[2] = 3e7 * y[1] ** 2


def robertson_py(t, y, k3=1e4):
    return np.array(
        [
            -0.04 * y[0] + k3 * y[1] * y[2],
            0.04 * y[0] - k3 * y[1] * y[2] - 3e7 * y[1] ** 2,
            3e7 * y[1] ** 2,
        ]
    )


PR_STIFF = 1e6


@lazy_cfunc(compiled.RHS_SIGNATURE)  # compiled on first use, cached on disk
def prothero_robinson_sin(t, y_ptr, n, p_ptr, out_ptr):
    """y' = -lambda (y - sin t) + cos t, exact y = sin t from y(0) = 0 [HW96, Sec. IV.15, Eq. 15.1]."""
    y = carray(y_ptr, n)
    out = carray(out_ptr, n)
    out[0] = -PR_STIFF * (y[0] - math.sin(t)) + math.cos(t)


def prothero_robinson_sin_py(t, y):
    return -PR_STIFF * (y - np.sin(t)) + np.cos(t)


def _dense_problem(rhs, n):
    return compiled.CompiledProblem(rhs=rhs.address, sparsity=np.ones((n, n), bool), scale=np.ones(n))


STIFF_CASES = {
    "robertson to 1e11": (robertson, robertson_py, [1.0, 0.0, 0.0], 1e11, 1e-8, 1e-16),
    "robertson to 40": (robertson, robertson_py, [1.0, 0.0, 0.0], 40.0, 1e-6, 1e-10),
    "prothero-robinson rtol 1e-6": (prothero_robinson_sin, prothero_robinson_sin_py, [0.0], 10.0, 1e-6, 1e-9),
    "prothero-robinson rtol 1e-7": (prothero_robinson_sin, prothero_robinson_sin_py, [0.0], 10.0, 1e-7, 1e-9),
}


@pytest.mark.parametrize("case", STIFF_CASES)
def test_the_two_paths_take_the_same_steps_on_stiff_problems(case):
    """One step control, one starting step, one difference step: from the same first step the
    compiled loop and the Python class accept and reject the same steps, call f as often, and end
    on the same state to rounding (the LU and the sums differ in their last bits only)."""
    from sehb_cli.ode import RODAS4, solve

    rhs, py, y0, t1, rtol, atol = STIFF_CASES[case]
    y0 = np.array(y0)
    n = len(y0)
    problem = _dense_problem(rhs, n)
    p = np.array([1e4])
    h0 = compiled.starting_step(problem, (0.0, t1), y0, p, rtol=rtol, atol=atol)
    # the two starting steps of [HNW93] with the exponent 1/(3 + 1) agree
    assert RODAS4(py, 0.0, y0, t1, rtol=rtol, atol=atol).h_abs == pytest.approx(h0, rel=1e-12)
    fast = compiled.solve(problem, (0.0, t1), y0, p, np.array([t1]), rtol=rtol, atol=atol, first_step=h0)
    slow = solve(
        py,
        (0.0, t1),
        y0,
        rtol=rtol,
        atol=atol,
        first_step=h0,
        vectorized=False,
        jac_sparsity=np.ones((n, n), bool),
        dense=False,
    )
    assert fast.status == 0 and slow.success
    assert (fast.nsteps, fast.nrejected, fast.nfev) == (slow.nsteps, slow.nrejected, slow.nfev)
    assert fast.y[-1] == pytest.approx(slow.y[-1], rel=1e-8, abs=1e-300)


def test_the_two_paths_agree_on_the_brake_from_the_same_first_step():
    """The brake (15 states, its C callback against its Python right-hand side over the same
    compiled equations): from the same first step the step counts agree within 3 % and the end
    state within the tolerance. Not bit for bit as on the small problems: the brake's switching
    valves and contact amplify last-bit differences into a few different step decisions (measured
    1910 against 1885 accepted steps, the end state 2e-6 of its scale apart at rtol 1e-6, on the
    prototype as printed; the calibrated one takes a third of the steps, where a few different
    decisions weigh 9 %)."""
    from sehb_cli.model.brake import JAC_SPARSITY
    from sehb_cli.ode import solve

    spec, _ = resolve(HUNTING)
    model = BrakeModel(step_parameters(spec, StepOptions(step=5000.0)))
    y0, t1, rtol = model.initial_state(), 0.3, 1e-6
    atol = rtol * SCALES
    problem = model.problem(events=False)
    h0 = compiled.starting_step(problem, (0.0, t1), y0, model.vector, rtol=rtol, atol=atol)
    fast = compiled.solve(
        problem, (0.0, t1), y0, model.vector, np.array([t1]), rtol=rtol, atol=atol, first_step=h0
    )
    slow = solve(
        model.rhs,
        (0.0, t1),
        y0,
        rtol=rtol,
        atol=atol,
        first_step=h0,
        vectorized=False,
        jac_sparsity=JAC_SPARSITY,
        autonomous=problem.autonomous,
        dense=False,
    )
    assert fast.success and slow.success
    assert abs(fast.nsteps - slow.nsteps) <= 0.03 * slow.nsteps
    assert np.all(np.abs(fast.y[-1] - slow.y[-1]) <= 20 * atol)


def test_the_defaults_are_those_of_the_python_class():
    """Non-autonomous unless told otherwise: Prothero-Robinson at rtol 1e-7 with the defaults
    keeps its accuracy in a few dozen steps (assuming autonomy, the step collapses: millions of
    steps); the colouring is made once per problem."""
    problem = _dense_problem(prothero_robinson_sin, 1)
    assert problem.autonomous is False
    r = compiled.solve(problem, (0.0, 10.0), np.zeros(1), np.zeros(1), np.array([10.0]), rtol=1e-7, atol=1e-9)
    assert r.status == 0 and r.nsteps < 200
    assert abs(r.y_end[0] - math.sin(10.0)) < 1e-7
    assert problem.colouring() is problem.colouring()
    assert _dense_problem(prothero_robinson_sin, 1).colouring()[0] is problem.colouring()[0]


@pytest.mark.heavy(2)
def test_the_difference_step_is_floored_at_atol_not_at_the_scale():
    """Robertson to 1e11 with scale 1 (as a problem that knows nothing of its magnitudes): y2 at
    8e-14 is perturbed relative to itself, and the end state keeps its digits (a floor at the
    scale, 1, perturbed y2 by 1.5e-8, 1e5 times its size, and left no correct digit)."""
    problem = _dense_problem(robertson, 3)
    r = compiled.solve(
        problem,
        (0.0, 1e11),
        np.array([1.0, 0.0, 0.0]),
        np.array([1e4]),
        np.array([1e11]),
        rtol=1e-8,
        atol=1e-16,
    )
    ref = _radau(1e4, 1e11)
    assert r.status == 0
    assert np.all(np.abs(r.y[-1] - ref) <= 3e-8 * np.abs(ref)), np.abs(r.y[-1] - ref) / np.abs(ref)


def _radau(k3, t1):
    from scipy.integrate import solve_ivp

    def jac(t, y):
        return np.array(
            [
                [-0.04, k3 * y[2], k3 * y[1]],
                [0.04, -k3 * y[2] - 6e7 * y[1], -k3 * y[1]],
                [0.0, 6e7 * y[1], 0.0],
            ]
        )

    ref = solve_ivp(
        lambda t, y: robertson_py(t, y, k3),
        (0.0, t1),
        [1.0, 0.0, 0.0],
        method="Radau",
        rtol=1e-11,
        atol=1e-22,
        jac=jac,
    )
    return ref.y[:, -1]


# --- the compiled batch (what the Python batch solver used to cover) ----------------------------


@lazy_cfunc(compiled.RHS_SIGNATURE)  # compiled on first use, cached on disk
def oscillator(t, y_ptr, n, p_ptr, out_ptr):
    """x'' = -omega^2 x with omega = p[0]: exact x = cos(omega t) from (1, 0)."""
    y = carray(y_ptr, n)
    p = carray(p_ptr, 1)
    out = carray(out_ptr, n)
    out[0] = y[1]
    out[1] = -p[0] * p[0] * y[0]


def test_batch_members_step_independently():
    """Each member keeps its own step: every member meets its exact solution, and the slow member
    takes far fewer steps than the fast one (one common step would give all the fastest's)."""
    omegas = np.array([1.0, 5.0, 40.0])
    problem = compiled.CompiledProblem(
        rhs=oscillator.address, sparsity=np.ones((2, 2), bool), scale=np.ones(2), autonomous=True
    )
    ts = np.linspace(0.0, 2.0, 21)
    r = compiled.solve(
        problem, (0.0, 2.0), np.tile([1.0, 0.0], (3, 1)), omegas[:, None], ts, rtol=1e-9, atol=1e-11
    )
    assert r.success
    for i, w in enumerate(omegas):
        assert np.allclose(r.y[i, :, 0], np.cos(w * ts), atol=1e-6)
    assert r.nsteps[0] < r.nsteps[2] / 3


def test_batch_on_a_stiff_batch_against_radau():
    """Robertson with three rate constants k3 as one batch, member by member against scipy's Radau."""
    k3 = np.array([1e4, 3e4, 1e5])
    problem = _dense_problem(robertson, 3)
    r = compiled.solve(
        problem,
        (0.0, 10.0),
        np.tile([1.0, 0.0, 0.0], (3, 1)),
        k3[:, None],
        np.array([10.0]),
        rtol=1e-7,
        atol=np.array([1e-10, 1e-14, 1e-10]),
    )
    assert r.success
    for i, c in enumerate(k3):
        assert np.allclose(r.y[i, -1], _radau(c, 10.0), rtol=1e-5, atol=1e-12)


@pytest.mark.heavy(2)
def test_batch_robertson_to_1e11_from_its_own_first_step():
    """The batch's first step comes from the problem, not from the span: a short step, no overflow
    or warning, and the same accuracy as one run."""
    import warnings

    problem = _dense_problem(robertson, 3)
    y0 = np.array([1.0, 0.0, 0.0])
    h = compiled.starting_step(problem, (0.0, 1e11), y0, np.array([1e4]), rtol=1e-8, atol=1e-16)
    assert 0 < h < 1e-3, h
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = compiled.solve(
            problem,
            (0.0, 1e11),
            np.tile(y0, (2, 1)),
            np.full((2, 1), 1e4),
            np.array([1e11]),
            rtol=1e-8,
            atol=1e-16,
        )
    assert r.success
    ref = _radau(1e4, 1e11)
    rel = np.abs(r.y[:, -1] - ref) / np.abs(ref)
    assert rel[:, 1].max() < 3e-8, rel


@pytest.mark.slow
@pytest.mark.parametrize("argv", [["check-stability", "--json"], ["stop", "--json"]])
def test_every_command_that_compiles_says_so(tmp_path, argv):
    """From an empty cache, a command that needs more than a step (the batch, the linearisation,
    worker processes) says that it compiles and how long it took; the second run is silent."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    runs = [
        subprocess.run(
            [sys.executable, "-m", "sehb_cli", *argv], capture_output=True, text=True, env=env, timeout=900
        )
        for _ in range(2)
    ]
    assert "runs, once per install" in runs[0].stderr and "compiled in" in runs[0].stderr
    assert "compiling" not in runs[1].stderr and "compiled in" not in runs[1].stderr
    assert all(r.returncode in (0, 1) and "Traceback" not in r.stderr for r in runs)


def test_one_parameter_table():
    """The model's parameters are declared once in spirit and held together here: the index
    constants of model/core.py are P_NAMES in order (upper case, ``act_`` for ``actuator_``), every
    name is a BrakeParameters field but the friction model's coefficients (packed from
    FrictionModel.coefficients()), and every numeric BrakeParameters field is packed."""
    import ast
    import dataclasses
    from pathlib import Path

    from sehb_cli.model import core
    from sehb_cli.model.parameters import NOT_PACKED, BrakeParameters

    # the declaration: one line ``CONSTANT = _parameter("name")`` per entry, in order
    tree = ast.parse(Path(core.__file__).read_text(encoding="utf-8"))
    declared = [
        (node.targets[0].id, node.value.args[0].value)
        for node in tree.body
        if isinstance(node, ast.Assign)
        and isinstance(node.value, ast.Call)
        and ast.unparse(node.value.func) == "_parameter"
        and len(node.value.args) == 1
    ]
    constants = [c for c, _ in declared]
    assert [n for _, n in declared] == list(core.P_NAMES)
    assert len(constants) == core.N_PARAMS == len(set(core.P_NAMES))
    for i, (constant, name) in enumerate(zip(constants, core.P_NAMES, strict=True)):
        assert constant.lower() in (name, name.replace("actuator_", "act_", 1)), (i, constant, name)
        assert getattr(core, constant) == i
    duty = [  # a duty phase's, appended to the brake's
        (node.targets[0].id, node.value.args[0].value)
        for node in tree.body
        if isinstance(node, ast.Assign)
        and isinstance(node.value, ast.Call)
        and ast.unparse(node.value.func) == "_parameter"
        and len(node.value.args) == 3
    ]
    assert [n for _, n in duty] == list(core.DUTY_NAMES)
    assert [getattr(core, c) for c, _ in duty] == list(range(core.N_PARAMS, core.N_DUTY_PARAMS))
    # disc_cells sets how many states a stop has (a structure, not a packed value)
    assert set(NOT_PACKED) == {"friction_model", "batch", "disc_cells"}
    fields = {f.name for f in dataclasses.fields(BrakeParameters)} - set(NOT_PACKED)
    friction = {n for n in core.P_NAMES if n.startswith("fm_")}
    assert set(core.P_NAMES) - friction == fields


def test_the_core_makes_only_what_it_runs():
    """Importing the model makes none of its C callbacks; the step response's problem makes the
    brake's two, and asking for the stop's event function makes it alone (each callback is
    compiled, or loaded from numba's cache, where first used)."""
    code = (
        "from sehb_cli.model import core\n"
        "from sehb_cli.model.brake import BrakeModel\n"
        "made = lambda: sorted(c.__name__ for c in core.CALLBACKS if c.compiled)\n"
        "print(made())\n"
        "BrakeModel.problem()\n"
        "print(made())\n"
        "core.stop_events.address\n"
        "print(made())\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    assert run.stdout.splitlines() == [
        "[]",
        "['brake_rhs', 'step_events']",
        "['brake_rhs', 'step_events', 'stop_events']",
    ]


def test_one_state_table():
    """The brake's states are declared once in model/core.py, ``CONSTANT = _state("name")`` in
    order: STATES is their names and each constant its index; brake.INDEX agrees."""
    import ast
    from pathlib import Path

    from sehb_cli.model import brake, core

    tree = ast.parse(Path(core.__file__).read_text(encoding="utf-8"))
    declared = [
        (node.targets[0].id, node.value.args[0].value)
        for node in tree.body
        if isinstance(node, ast.Assign)
        and isinstance(node.value, ast.Call)
        and ast.unparse(node.value.func) == "_state"
    ]
    assert [n for _, n in declared] == list(core.STATES) and len(core.STATES) == core.N_STATES == 15
    for i, (constant, name) in enumerate(declared):
        assert getattr(core, constant) == i == brake.INDEX[name]


# --- the disk cache follows every compiled source of the package ---------------------------------


def test_the_cache_stamp_changes_with_any_compiled_source(tmp_path):
    """numba stamps a cached function with its own file alone; the package's stamp covers every
    file compiled into it, so that an edit of physics/*.py alone makes the cache stale."""
    import shutil

    from sehb_cli import jit

    package = Path(jit.__file__).resolve().parent
    copy = tmp_path / "sehb_cli"
    shutil.copytree(package, copy, ignore=shutil.ignore_patterns("__pycache__"))
    before = jit.compiled_source_digest(copy)
    assert before == jit.compiled_source_digest(package)
    (copy / "views" / "tables.py").write_text("# not compiled\n")  # a file outside the compiled set
    assert jit.compiled_source_digest(copy) == before
    hydraulics = copy / "physics" / "hydraulics.py"
    hydraulics.write_text(hydraulics.read_text() + "\n# an edit\n")
    assert jit.compiled_source_digest(copy) != before


def test_the_package_functions_are_cached_under_the_package_stamp():
    from numba.core import caching

    from sehb_cli import jit
    from sehb_cli.ode import control

    names = [k.__name__ for k in caching.CacheImpl._locator_classes]
    kinds = ["UserProvidedCacheLocator", "InTreeCacheLocator", "UserWideCacheLocator"]
    assert names[:3] == ["Package" + k for k in kinds]
    locator = caching.CompileResultCacheImpl(control.too_small.py_func)._locator
    assert type(locator).__name__.startswith("Package")
    assert locator.get_source_stamp()[1] == jit.compiled_source_digest()
    outside = caching.CompileResultCacheImpl(robertson_py)._locator  # this test file is not the package's
    assert not type(outside).__name__.startswith("Package")


@pytest.mark.slow
def test_an_edit_of_a_physics_file_alone_recompiles(tmp_path):
    """End to end, on a copy of the package: a second run loads the cache; after an edit of
    physics/hydraulics.py only, the next run compiles again instead of running the old code."""
    import shutil

    from sehb_cli import jit

    package = Path(jit.__file__).resolve().parent
    shutil.copytree(package, tmp_path / "pkg" / "sehb_cli", ignore=shutil.ignore_patterns("__pycache__"))
    env = {"NUMBA_CACHE_DIR": str(tmp_path / "cache"), "PYTHONPATH": str(tmp_path / "pkg")}
    assert "compiled in" in _run(env, tmp_path).stderr
    assert "compil" not in _run(env, tmp_path).stderr
    hydraulics = tmp_path / "pkg" / "sehb_cli" / "physics" / "hydraulics.py"
    hydraulics.write_text(hydraulics.read_text() + "\n# an edit\n")
    again = _run(env, tmp_path)
    assert again.returncode == 0 and "compiled in" in again.stderr
