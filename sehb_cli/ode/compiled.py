"""Compiled RODAS4 (numba) for right-hand sides given as C callbacks, alone or over a batch.

The method's coefficients are those of :class:`sehb_cli.ode.rosenbrock.RODAS4` (read from that
class, not copied); the starting step, the step-size control, the difference steps and the event
search are the compiled functions of :mod:`sehb_cli.ode.control`, which the Python class calls
too. This is the same integrator as a compiled loop, for problems whose right-hand side is compiled
too. Nothing here knows about brakes. The loop, :func:`integrate`, is written as named steps
(start, attempts, events, dense output, advance) that numba inlines into it (``inline="always"``):
one compiled function.

A problem is given, as with scipy's ``LowLevelCallable``, by the address of a C function

    void f(double t, const double *y, int64 n, const double *p, double *dydt)

(numba: ``@cfunc(RHS_SIGNATURE, cache=True)``, then ``f.address``), a parameter vector ``p`` of
float64, and optionally event functions of the same signature writing ``n_events`` values
``g_i(t, y)`` into their last argument. Passing addresses keeps every compiled function cacheable
on disk (numba cannot cache a function that takes another jitted function as an argument).

* The Jacobian is a forward difference with structurally orthogonal columns perturbed together
  (a column colouring of the sparsity [Curtis, Powell, Reid, IMA J. Appl. Math. 13 (1974) 117]);
  step delta_j = sqrt(eps) max(|y_j|, atol_j), floored at the absolute tolerance as in the Python
  class (:func:`sehb_cli.ode.rosenbrock.difference_step`); the colouring is made once per problem.
* Linear systems: LU with partial pivoting, factorised once per step attempt, solved per stage.
* Output: states on a given time grid only, from the dense output of each accepted step
  [HW96, rodas.f CONT], so memory does not grow with the number of steps.
* Events: sign changes of g_i with a direction, located by the Illinois method on the dense
  output; the first time of each is kept; a terminal event ends the integration there.
* Non-autonomous by default (as the Python class): df/dt enters the stages (forward difference);
  a problem whose rates ignore t says ``autonomous=True`` and saves one call per step.
* A batch integrates members in parallel (threads over :func:`integrate`, which releases the
  GIL), each with its own step size, events and output: the result does not depend on the number
  of threads.

References: [HW96] E. Hairer, G. Wanner, Solving Ordinary Differential Equations II, 2nd ed.,
Springer 1996, Sec. IV.7 (RODAS) and IV.8 (step-size control); [HNW93] E. Hairer, S. P. Norsett,
G. Wanner, Solving Ordinary Differential Equations I, 2nd ed., Springer 1993, Sec. II.4 (starting
step size).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

from sehb_cli.jit import RHS_SIGNATURE, cached_cfunc, cached_njit
from sehb_cli.ode import control
from sehb_cli.ode.rosenbrock import RODAS4, column_groups

__all__ = [
    "RHS_SIGNATURE",
    "STATUS",
    "CompiledProblem",
    "CompiledResult",
    "cached_cfunc",
    "cached_njit",
    "jacobian",
    "limit_threads",
    "solve",
    "starting_step",
]

STATUS = {
    0: "reached the end of the interval",
    1: "a terminal event occurred",
    -1: "step size underflow",
    -2: "too many steps",
    -3: "the right-hand side is not finite",
}
"""Status codes of the compiled loop and their messages."""

# the method (read from the Python class: one tableau)
_GAMMA = RODAS4.gamma
_A = np.ascontiguousarray(RODAS4.a)
_C = np.ascontiguousarray(RODAS4.C)
_CC = np.ascontiguousarray(RODAS4.c)
_D = np.ascontiguousarray(RODAS4.d)
_M = np.ascontiguousarray(RODAS4.m)
_H = np.ascontiguousarray(RODAS4.H.astype(float))
_SAFETY = RODAS4.SAFETY
_MIN_FACTOR = RODAS4.MIN_FACTOR
_MAX_FACTOR = RODAS4.MAX_FACTOR
_Q = 1.0 / (RODAS4.error_estimator_order + 1)
"""Exponent of the step-size control and of the starting step: 1 / (error estimator order + 1)."""
RODAS4_ORDER = RODAS4.order


@intrinsic
def _call(typingctx, address, t, y, p, out):
    """Call the C function at ``address`` as f(t, y.data, len(y), p.data, out.data)."""
    sig = types.void(address, t, y, p, out)

    def codegen(context, builder, signature, args):
        addr, t_v, y_v, p_v, out_v = args
        dbl = ir.DoubleType()
        fnty = ir.FunctionType(
            ir.VoidType(), [dbl, dbl.as_pointer(), ir.IntType(64), dbl.as_pointer(), dbl.as_pointer()]
        )
        fn = builder.inttoptr(addr, fnty.as_pointer())
        ya = context.make_array(signature.args[2])(context, builder, y_v)
        pa = context.make_array(signature.args[3])(context, builder, p_v)
        oa = context.make_array(signature.args[4])(context, builder, out_v)
        n = builder.extract_value(ya.shape, 0)
        builder.call(fn, [t_v, ya.data, n, pa.data, oa.data])
        return context.get_dummy_value()

    return sig, codegen


@cached_njit
def lu_factor(a, piv):
    """LU with partial pivoting in place (Doolittle); False if a pivot is zero or not finite."""
    n = a.shape[0]
    for k in range(n):
        p = k
        big = abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > big:
                big = abs(a[i, k])
                p = i
        piv[k] = p
        if not (big > 0.0) or not math.isfinite(big):
            return False
        if p != k:
            for j in range(n):
                tmp = a[k, j]
                a[k, j] = a[p, j]
                a[p, j] = tmp
        inv = 1.0 / a[k, k]
        for i in range(k + 1, n):
            a[i, k] *= inv
            f = a[i, k]
            if f != 0.0:
                for j in range(k + 1, n):
                    a[i, j] -= f * a[k, j]
    return True


@cached_njit
def lu_solve(lu, piv, b):
    """Solve in place with the factors of :func:`lu_factor`."""
    n = lu.shape[0]
    for k in range(n):
        p = piv[k]
        if p != k:
            tmp = b[k]
            b[k] = b[p]
            b[p] = tmp
    for i in range(n):
        s = b[i]
        for j in range(i):
            s -= lu[i, j] * b[j]
        b[i] = s
    for i in range(n - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, n):
            s -= lu[i, j] * b[j]
        b[i] = s / lu[i, i]


@cached_njit
def _norm(x, y_a, y_b, atol, rtol):
    """RMS of x / (atol + rtol max(|y_a|, |y_b|)) ([HW96] IV.8, scipy's error norm)."""
    n = x.shape[0]
    s = 0.0
    for i in range(n):
        sc = atol[i] + rtol * max(abs(y_a[i]), abs(y_b[i]))
        s += (x[i] / sc) ** 2
    return math.sqrt(s / n)


@cached_njit
def _jacobian(f, t, y, p, fy, jac, floor, colour, n_colours, sparsity, work_y, work_f):
    """Forward-difference Jacobian, one call of f per column colour; the step of component j is
    :func:`sehb_cli.ode.control.difference_step` with the floor ``floor[j]`` (the absolute
    tolerance in an integration)."""
    n = y.shape[0]
    for c in range(n_colours):
        for j in range(n):
            work_y[j] = y[j]
            if colour[j] == c:
                work_y[j] = y[j] + control.difference_step(y[j], floor[j])
        _call(f, t, work_y, p, work_f)
        for j in range(n):
            if colour[j] == c:
                d = work_y[j] - y[j]  # exactly representable step
                for i in range(n):
                    if sparsity[i, j]:
                        jac[i, j] = (work_f[i] - fy[i]) / d
                    else:
                        jac[i, j] = 0.0


@cached_njit
def _dense(theta, y_old, y_new, h1, h2, out):
    """y(theta) = (1 - theta) y_old + theta (y_new + (1 - theta) (H1 + theta H2)) [HW96, rodas.f]."""
    for i in range(y_old.shape[0]):
        out[i] = (1 - theta) * y_old[i] + theta * (y_new[i] + (1 - theta) * (h1[i] + theta * h2[i]))


@cached_njit
def _events_at(g, t, y, p, values):
    if values.shape[0] > 0:
        _call(g, t, y, p, values)


@cached_njit
def _locate(g, i, p, t_a, t_b, g_a, g_b, y_old, y_new, h1, h2, work, values):
    """Root of event i on the dense output of the step [t_a, t_b] (g_a, g_b bracket it), by the
    Illinois search of :mod:`sehb_cli.ode.control`."""
    h = t_b - t_a
    if g_a == 0.0:
        return t_a
    a, b, fa, fb = t_a, t_b, g_a, g_b
    side = 0
    c = b
    tol = control.illinois_tolerance(a, b)
    for _ in range(control.ILLINOIS_MAX_ITER):
        c_next = control.illinois_next(a, b, fa, fb, tol)
        if math.isnan(c_next):
            break
        c = c_next
        _dense((c - t_a) / h, y_old, y_new, h1, h2, work)
        _call(g, c, work, p, values)
        fc = values[i]
        if fc == 0.0:
            return c
        a, b, fa, fb, side = control.illinois_update(a, b, fa, fb, side, c, fc)
    return c


@cached_njit
def _starting_step(f, t, t1, y, p, fy, atol, rtol, work_y, work_f, rhs):
    """The starting step [HNW93] II.4 (:func:`sehb_cli.ode.control.starting_step`): one extra
    call of f, at the end of an explicit Euler step of the trial length."""
    n = y.shape[0]
    d0 = _norm(y, y, y, atol, rtol)
    d1 = _norm(fy, y, y, atol, rtol)
    h0 = control.first_trial_step(d0, d1, t1 - t)
    for i in range(n):
        work_y[i] = y[i] + h0 * fy[i]
    _call(f, t + h0, work_y, p, work_f)
    for i in range(n):
        rhs[i] = (work_f[i] - fy[i]) / h0
    d2 = _norm(rhs, y, y, atol, rtol)
    return control.starting_step(h0, d1, d2, _Q)


@cached_njit
def _first_step_of(f, t0, t1, y0, p, atol, rtol):
    n = y0.shape[0]
    fy = np.empty(n)
    _call(f, t0, y0, p, fy)
    return _starting_step(f, t0, t1, y0, p, fy, atol, rtol, np.empty(n), np.empty(n), np.empty(n))


@cached_njit(inline="always")
def _start_output(grid, out, event_times, t0, y):
    """NaN into the output and the event times; the states at t0 onto the grid points at t0.
    Returns the index of the first grid point after t0."""
    n = y.shape[0]
    for i in range(out.shape[0]):
        for j in range(n):
            out[i, j] = np.nan
    for i in range(event_times.shape[0]):
        event_times[i] = np.nan
    next_out = 0
    while next_out < grid.shape[0] and grid[next_out] < t0:
        next_out += 1
    while next_out < grid.shape[0] and grid[next_out] == t0:
        for j in range(n):  # element by element: a slice assignment compiles numba's shape-error text
            out[next_out, j] = y[j]
        next_out += 1
    return next_out


@cached_njit(inline="always")
def _derivatives(f, t, y, p, fy, jac, ft, atol, colour, n_colours, sparsity, work_y, work_f, autonomous):
    """The Jacobian at (t, y) and, unless ``autonomous``, df/dt by a forward difference in t, both
    for the steps from t; returns the calls of f made."""
    _jacobian(f, t, y, p, fy, jac, atol, colour, n_colours, sparsity, work_y, work_f)
    calls = n_colours
    if not autonomous:
        dt = control.time_step(t)
        _call(f, t + dt, y, p, work_f)
        calls += 1
        for i in range(y.shape[0]):
            ft[i] = (work_f[i] - fy[i]) / dt
    return calls


@cached_njit(inline="always")
def _attempt(f, t, y, p, h, fy, ft, jac, e, piv, k, fi, yi, rhs, y_new, atol, rtol, autonomous):
    """One step attempt of length h from (t, y): the six stages into ``k`` ([HW96] IV.7, (7.4)
    with the W = I / (h gamma) - J of RODAS4) and the solution into ``y_new``.

    Returns (error norm, calls of f): the norm -1 where I / (h gamma) - J is singular, inf where a
    stage is not finite."""
    n = y.shape[0]
    for i in range(n):
        for j in range(n):
            e[i, j] = -jac[i, j]
        e[i, i] += 1.0 / (h * _GAMMA)
    if not lu_factor(e, piv):
        return -1.0, 0
    calls = 0
    for s in range(6):
        if s == 0:
            for i in range(n):
                fi[i] = fy[i]
        else:
            for i in range(n):
                acc = y[i]
                for j in range(s):
                    acc += _A[s, j] * k[j, i]
                yi[i] = acc
            _call(f, t + _CC[s] * h, yi, p, fi)
            calls += 1
        for i in range(n):
            acc = fi[i]
            for j in range(s):
                acc += _C[s, j] / h * k[j, i]
            if not autonomous:
                acc += h * _D[s] * ft[i]
            rhs[i] = acc
        lu_solve(e, piv, rhs)
        finite = True
        for i in range(n):
            if not math.isfinite(rhs[i]):
                finite = False
            k[s, i] = rhs[i]
        if not finite:
            return np.inf, calls
    for i in range(n):
        acc = y[i]
        for j in range(6):
            acc += _M[j] * k[j, i]
        y_new[i] = acc
    return _norm(k[5], y, y_new, atol, rtol), calls


@cached_njit(inline="always")
def _dense_coefficients(k, h1, h2):
    """H1, H2 of the dense output from the stages ([HW96], rodas.f)."""
    for i in range(h1.shape[0]):
        a1 = 0.0
        a2 = 0.0
        for j in range(6):
            a1 += _H[0, j] * k[j, i]
            a2 += _H[1, j] * k[j, i]
        h1[i] = a1
        h2[i] = a2


@cached_njit(inline="always")
def _step_events(g, p, t, t_new, y, y_new, h1, h2, directions, terminal, g_values, work, event_times):
    """The events over the accepted step [t, t_new]: the first time of each that changes sign in
    its direction, located on the dense output, into ``event_times``; returns the earliest
    terminal one (inf if none). ``g_values`` rows: the values at t (replaced by those at t_new),
    at t_new, and a work row."""
    g_old, g_new, g_work = g_values[0], g_values[1], g_values[2]
    t_stop = np.inf
    _events_at(g, t_new, y_new, p, g_new)
    for i in range(directions.shape[0]):
        if control.crossed(g_old[i], g_new[i], directions[i]) and math.isnan(event_times[i]):
            root = _locate(g, i, p, t, t_new, g_old[i], g_new[i], y, y_new, h1, h2, work, g_work)
            event_times[i] = root
            if terminal[i] and root < t_stop:
                t_stop = root
        g_old[i] = g_new[i]
    return t_stop


@cached_njit(inline="always")
def _fill(grid, next_out, t, h, t_fill, y, y_new, h1, h2, out):
    """The dense output of the step from t of length h onto the grid points up to ``t_fill``;
    returns the index of the next grid point."""
    while next_out < grid.shape[0] and grid[next_out] <= t_fill * (1.0 + 1e-15):
        _dense((grid[next_out] - t) / h, y, y_new, h1, h2, out[next_out])
        next_out += 1
    return next_out


@cached_njit(inline="always")
def _start(f, g, t, t1, y, p, fy, g_old, first_step, max_step, atol, rtol, work_y, work_f, rhs):
    """f and the events at the start, and the first step: ``first_step``, or [HNW93]'s where it
    is 0 or less. Returns (status, step, calls of f): status -3 where f is not finite there."""
    _call(f, t, y, p, fy)
    calls = 1
    _events_at(g, t, y, p, g_old)
    status = 0
    for i in range(y.shape[0]):
        if not math.isfinite(fy[i]):
            status = -3
    if first_step > 0.0:
        h = first_step
    else:
        h = _starting_step(f, t, t1, y, p, fy, atol, rtol, work_y, work_f, rhs)
        calls += 1
    return status, min(h, max_step, t1 - t), calls


@cached_njit(inline="always")
def _accepted(
    f, t, t1, y, p, h, max_step, fy, ft, jac, e, piv, k, fi, yi, rhs, y_new, atol, rtol, autonomous
):
    """Attempts from (t, y), the step shrunk after each rejection, until one is accepted.

    Returns (status, step, error norm, rejections, calls of f): status -1 where the step size
    underflows. A singular I / (h gamma) - J halves the step."""
    rejections = 0
    calls = 0
    while True:
        h = min(h, max_step, t1 - t)
        if control.too_small(h, t):
            return -1, h, np.inf, rejections, calls
        norm, c = _attempt(f, t, y, p, h, fy, ft, jac, e, piv, k, fi, yi, rhs, y_new, atol, rtol, autonomous)
        calls += c
        rejections += 1
        if norm == -1.0:
            h *= 0.5
        elif math.isfinite(norm) and norm <= 1.0:
            return 0, h, norm, rejections - 1, calls
        else:
            h *= control.rejected_factor(norm, _SAFETY, _MIN_FACTOR, _Q)


@cached_njit(inline="always")
def _advance(y, y_new, fy, fi):
    """The accepted step's end as the new state, its f as the new f; -3 where that is not finite."""
    status = 0
    for i in range(y.shape[0]):
        y[i] = y_new[i]
        fy[i] = fi[i]
        if not math.isfinite(fy[i]):
            status = -3
    return status


@cached_njit(nogil=True)
def integrate(
    f,
    g,
    directions,
    terminal,
    t0,
    t1,
    y0,
    p,
    grid,
    out,
    rtol,
    atol,
    max_step,
    first_step,
    colour,
    n_colours,
    sparsity,
    max_steps,
    autonomous,
    event_times,
    stats,
    y_end,
):
    """One integration of y' = f(t, y) over [t0, t1] by RODAS4; returns the status code.

    Writes the states at the times ``grid`` (sorted) into ``out`` (NaN where not reached), the
    first time of each event into ``event_times`` (NaN if none), the final state into ``y_end``
    and [steps, rejected, rhs calls, Jacobians, final t] into ``stats``. ``first_step`` 0 or less
    takes the starting step of [HNW93]; the step control is that of :mod:`sehb_cli.ode.control`.
    """
    n = y0.shape[0]
    n_ev = directions.shape[0]
    y = y0.copy()
    y_new = np.empty(n)
    fy = np.empty(n)
    fi = np.empty(n)
    ft = np.zeros(n)
    yi = np.empty(n)
    rhs = np.empty(n)
    k = np.empty((6, n))
    jac = np.zeros((n, n))
    e = np.empty((n, n))
    piv = np.empty(n, np.int64)
    h1 = np.empty(n)
    h2 = np.empty(n)
    work_y = np.empty(n)
    work_f = np.empty(n)
    g_values = np.empty((3, n_ev))  # the events at t, at the step's end, work
    next_out = _start_output(grid, out, event_times, t0, y)
    nsteps = 0
    nrej = 0
    njev = 0
    t = t0
    status, h, nfev = _start(
        f, g, t, t1, y, p, fy, g_values[0], first_step, max_step, atol, rtol, work_y, work_f, rhs
    )
    err_old = -1.0
    h_old = -1.0
    while status == 0 and t < t1:
        if nsteps + nrej >= max_steps:
            status = -2
            break
        nfev += _derivatives(
            f, t, y, p, fy, jac, ft, atol, colour, n_colours, sparsity, work_y, work_f, autonomous
        )
        njev += 1
        status, h, norm, rejections, calls = _accepted(
            f, t, t1, y, p, h, max_step, fy, ft, jac, e, piv, k, fi, yi, rhs, y_new, atol, rtol, autonomous
        )
        nrej += rejections
        nfev += calls
        if status != 0:
            break
        # accepted: dense output onto the grid, events, step-size control
        t_new = control.step_end(t, h, t1)
        _dense_coefficients(k, h1, h2)
        _call(f, t_new, y_new, p, fi)
        nfev += 1
        t_stop = np.inf
        if n_ev > 0:
            t_stop = _step_events(
                g, p, t, t_new, y, y_new, h1, h2, directions, terminal, g_values, work_y, event_times
            )
        next_out = _fill(grid, next_out, t, h, min(t_new, t_stop), y, y_new, h1, h2, out)
        nsteps += 1
        if t_stop < np.inf:
            _dense((t_stop - t) / h, y, y_new, h1, h2, work_y)
            for i in range(n):
                y[i] = work_y[i]
            t = t_stop
            status = 1
            break
        factor, err_old = control.accepted_factor(
            norm, h, h_old, err_old, rejections > 0, _SAFETY, _MIN_FACTOR, _MAX_FACTOR, _Q
        )
        h_old = h
        t = t_new
        status = _advance(y, y_new, fy, fi)
        h = h * factor
    for i in range(n):
        y_end[i] = y[i]
    stats[0] = nsteps
    stats[1] = nrej
    stats[2] = nfev
    stats[3] = njev
    stats[4] = t
    return status


def jacobian(
    problem: CompiledProblem, t: float, y: np.ndarray, p: np.ndarray, floor: np.ndarray | None = None
) -> np.ndarray:
    """The forward-difference Jacobian the integrator uses, at one state (for linearisations).

    ``floor`` is the floor of the difference steps (the integrator's is its absolute tolerance);
    by default the problem's typical magnitudes ``scale``, as there is no tolerance here."""
    y = _c(y)
    p = _c(p)
    n = len(y)
    colour, n_colours = problem.colouring()
    fy = np.empty(n)
    jac = np.zeros((n, n))
    floor_v = problem.scale_array if floor is None else _c(floor)
    _jacobian_at(problem.rhs, t, y, p, fy, jac, floor_v, colour, n_colours, problem.sparsity_array)
    return jac


@cached_njit
def _jacobian_at(f, t, y, p, fy, jac, floor, colour, n_colours, sparsity):
    _call(f, t, y, p, fy)
    _jacobian(
        f, t, y, p, fy, jac, floor, colour, n_colours, sparsity, np.empty(y.shape[0]), np.empty(y.shape[0])
    )


def limit_threads(threads: int) -> None:
    """Threads of the compiled batch in this process (an initializer for worker processes, so that
    jobs x threads does not exceed the cores)."""
    _THREADS[0] = max(1, min(int(threads), _cores()))


def _cores() -> int:
    """Cores this process may run on, at most ``NUMBA_NUM_THREADS`` where that is set."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not on Linux
        cores = os.cpu_count() or 1
    given = os.environ.get("NUMBA_NUM_THREADS", "")
    return max(1, min(cores, int(given))) if given.isdigit() else cores


_THREADS = [0]
"""Threads of a batch (0: one per core this process may run on)."""


def _run_members(member, m: int) -> None:
    """``member(i)`` for i < m, on a pool of threads: :func:`integrate` releases the GIL, so members
    run in parallel over the cores, each its own integration (the result does not depend on the
    number of threads). A compiled ``prange`` loop would do the same but cost 14 s more to compile
    on the first run."""
    threads = min(_THREADS[0] or _cores(), m)
    if threads <= 1:
        for i in range(m):
            member(i)
        return
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(threads) as pool:
        for future in [pool.submit(member, i) for i in range(m)]:
            future.result()


def _c(a, dtype=float) -> np.ndarray:
    """``a`` as a C-contiguous, writable array of ``dtype``: every array the compiled functions
    take has the same type whatever the caller passed (a read-only or broadcast view would be
    another numba type, and a second compilation of the whole loop, about 10 s)."""
    out = np.ascontiguousarray(a, dtype=dtype)
    return out if out.flags.writeable else out.copy()


@lru_cache(maxsize=64)
def _colouring(shape: tuple[int, int], structure: bytes) -> tuple[np.ndarray, int]:
    """Column colours of a sparsity pattern (given as its bytes, so that it can key a cache)."""
    sparsity = np.frombuffer(structure, dtype=np.bool_).reshape(shape)
    groups = column_groups(sparsity)
    colour = np.empty(shape[1], np.int64)
    for c, cols in enumerate(groups):
        colour[cols] = c
    return colour, len(groups)


@dataclass(frozen=True)
class CompiledProblem:
    """A compiled right-hand side and its events, with what the integrator needs to know of them.

    rhs, events : addresses of C callbacks of :data:`RHS_SIGNATURE` (events 0 if there are none).
    n_events : number of event values the events callback writes.
    directions : per event, +1 rising only, -1 falling only, 0 both.
    terminal : per event, whether it ends the integration.
    sparsity : boolean (n, n) structure of the Jacobian (rows rates, columns states).
    scale : typical magnitude of each state (default absolute tolerances rtol * scale).
    autonomous : whether f does not depend on t. False (the default, as for the Python RODAS4)
        adds f_t by a forward difference, one call per step; a problem whose rates ignore t may
        say True and save it.

    The arrays the integrator takes (contiguous sparsity and scale, the column colouring) are
    made once per problem; the colouring once per sparsity pattern in the process.
    """

    rhs: int
    sparsity: np.ndarray
    scale: np.ndarray
    events: int = 0
    n_events: int = 0
    directions: tuple[int, ...] = ()
    terminal: tuple[bool, ...] = ()
    autonomous: bool = False
    _arrays: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def _array(self, name: str, make):
        if name not in self._arrays:
            self._arrays[name] = make()
        return self._arrays[name]

    @property
    def sparsity_array(self) -> np.ndarray:
        return self._array("sparsity", lambda: _c(self.sparsity, np.bool_))

    @property
    def scale_array(self) -> np.ndarray:
        return self._array("scale", lambda: _c(self.scale))

    def colouring(self) -> tuple[np.ndarray, int]:
        """Column colours of the sparsity (structurally orthogonal columns share one) and their count."""
        s = self.sparsity_array
        return self._array("colouring", lambda: _colouring(s.shape, s.tobytes()))

    def event_arrays(self) -> tuple[np.ndarray, np.ndarray]:
        return self._array(
            "events",
            lambda: (
                np.asarray(self.directions, dtype=np.int64),
                np.asarray(self.terminal, dtype=np.bool_),
            ),
        )


@dataclass
class CompiledResult:
    """States on the output grid (``y``: (k, n), or (m, k, n) for a batch), events and statistics."""

    t: np.ndarray
    y: np.ndarray
    y_end: np.ndarray
    t_end: np.ndarray | float
    t_events: np.ndarray
    status: np.ndarray | int
    nsteps: np.ndarray | int
    nrejected: np.ndarray | int
    nfev: np.ndarray | int
    njev: np.ndarray | int

    @property
    def success(self) -> bool:
        return bool(np.all(np.asarray(self.status) >= 0))

    @property
    def message(self) -> str:
        codes = sorted({int(s) for s in np.atleast_1d(self.status)})
        return "; ".join(STATUS.get(c, f"status {c}") for c in codes)


def _tolerance(problem: CompiledProblem, n: int, rtol: float, atol) -> np.ndarray:
    scale = problem.scale_array
    value = rtol * scale if atol is None else np.asarray(atol, dtype=float)
    return _c(np.broadcast_to(value, (n,)))


def starting_step(
    problem: CompiledProblem,
    t_span: tuple[float, float],
    y0: np.ndarray,
    p: np.ndarray,
    *,
    rtol: float = 1e-6,
    atol: np.ndarray | float | None = None,
) -> float:
    """The first step :func:`solve` takes without ``first_step`` [HNW93, II.4] (one member) [s]."""
    y0 = _c(y0)
    atol_v = _tolerance(problem, y0.shape[-1], rtol, atol)
    p = _c(p)
    return float(_first_step_of(problem.rhs, float(t_span[0]), float(t_span[1]), y0, p, atol_v, float(rtol)))


def solve(
    problem: CompiledProblem,
    t_span: tuple[float, float],
    y0: np.ndarray,
    p: np.ndarray,
    t_eval: np.ndarray,
    *,
    rtol: float = 1e-6,
    atol: np.ndarray | float | None = None,
    max_step: float = math.inf,
    first_step: float | None = None,
    max_steps: int = 5_000_000,
) -> CompiledResult:
    """Integrate one problem (``y0`` (n,), ``p`` its parameters) or a batch (``y0`` (m, n), ``p``
    (m, n_p), and ``t_span[1]`` a scalar or one end per member) with compiled RODAS4; states are
    kept on ``t_eval`` only. ``atol`` defaults to ``rtol`` times the problem's scale; without
    ``first_step`` each member starts from its own step of [HNW93] (:func:`starting_step`)."""
    t0 = float(t_span[0])
    y0 = _c(y0)
    p = _c(p)
    grid = _c(t_eval)
    n = y0.shape[-1]
    atol_v = _tolerance(problem, n, rtol, atol)
    colour, n_colours = problem.colouring()
    directions, terminal = problem.event_arrays()
    h0 = 0.0 if first_step is None else float(first_step)
    args = (
        float(rtol),
        atol_v,
        float(max_step),
        h0,
        colour,
        n_colours,
        problem.sparsity_array,
        int(max_steps),
        bool(problem.autonomous),
    )
    if y0.ndim == 1:
        out = np.empty((len(grid), n))
        events = np.empty(problem.n_events)
        stats = np.empty(5)
        y_end = np.empty(n)
        status = integrate(
            problem.rhs,
            problem.events,
            directions,
            terminal,
            t0,
            float(t_span[1]),
            y0,
            p,
            grid,
            out,
            *args,
            events,
            stats,
            y_end,
        )
        return CompiledResult(
            grid,
            out,
            y_end,
            float(stats[4]),
            events,
            int(status),
            int(stats[0]),
            int(stats[1]),
            int(stats[2]),
            int(stats[3]),
        )
    m = y0.shape[0]
    t1 = _c(np.broadcast_to(np.asarray(t_span[1], dtype=float), (m,)))
    out = np.empty((m, len(grid), n))
    events = np.empty((m, problem.n_events))
    stats = np.empty((m, 5))
    y_end = np.empty((m, n))
    status = np.empty(m, np.int64)
    p_rows = _c(np.broadcast_to(p, (m, p.shape[-1])))

    def member(i: int) -> None:
        status[i] = integrate(
            problem.rhs,
            problem.events,
            directions,
            terminal,
            t0,
            t1[i],
            y0[i],
            p_rows[i],
            grid,
            out[i],
            *args,
            events[i],
            stats[i],
            y_end[i],
        )

    _run_members(member, m)
    return CompiledResult(
        grid,
        out,
        y_end,
        stats[:, 4].copy(),
        events,
        status,
        stats[:, 0].astype(int),
        stats[:, 1].astype(int),
        stats[:, 2].astype(int),
        stats[:, 3].astype(int),
    )
