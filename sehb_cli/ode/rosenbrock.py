"""Rosenbrock method RODAS4 for stiff problems, with a vectorised finite-difference Jacobian.

A Rosenbrock method solves one linear system per stage with the same matrix
``E = I / (h gamma) - J``, so a step costs one Jacobian, one factorisation and ``s`` right-hand
sides, and no Newton iteration. RODAS4 [HW96, Sec. IV.7, Table 7.5 "RODAS"] has 6 stages, order 4,
an embedded order-3 solution, is L-stable and stiffly accurate; its dense output is of order 3.
The coefficients are those of Hairer's ``rodas.f`` (method 1) in the transformed form
[HW96, Eq. IV.7.25]: stage ``i`` solves

    E k_i = f(t + c_i h, y + sum_j a_ij k_j) + sum_j (C_ij / h) k_j + h d_i f_t

and ``y_new = y + sum_j m_j k_j`` with m = (a_51, ..., a_54, 1, 1); the error estimate is k_6.
The tableau identities (c and d from a and C, the order conditions) are checked in the tests.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from sehb_cli.ode.base import DenseOutput, OdeSolver


class RosenbrockDenseOutput(DenseOutput):
    """y(theta) = (1 - theta) y_old + theta (y + (1 - theta) (H1 + theta H2)) [HW96, rodas.f]."""

    def __init__(self, t_old: float, t: float, y_old: np.ndarray, y: np.ndarray, H1: np.ndarray,
                 H2: np.ndarray):
        super().__init__(t_old, t)
        self.y_old, self.y, self.H1, self.H2 = y_old, y, H1, H2

    def _call(self, theta: float) -> np.ndarray:
        return (1 - theta) * self.y_old + theta * (self.y + (1 - theta) * (self.H1 + theta * self.H2))


class _Factorised:
    """The matrix E = I/(h gamma) - J factorised once, solved for several right-hand sides.

    A single system (shape (n, n)) uses LU with partial pivoting; a batch (shape (m, n, n)) uses
    the inverses of its members (``numpy.linalg.inv`` on the stack), since numpy has no batched
    LU whose factors can be reused.
    """

    def __init__(self, E: np.ndarray):
        self.batched = E.ndim == 3
        self.lu = np.linalg.inv(E) if self.batched else scipy.linalg.lu_factor(E, check_finite=False)

    def solve(self, b: np.ndarray) -> np.ndarray:
        if self.batched:
            return np.einsum("mij,mj->mi", self.lu, b)
        return scipy.linalg.lu_solve(self.lu, b, check_finite=False)


class RODAS4(OdeSolver):
    """RODAS4: 6-stage L-stable Rosenbrock method of order 4(3) [HW96, Sec. IV.7].

    Parameters beyond :class:`OdeSolver`:
    jac : callable ``jac(t, y) -> J`` (shape (n, n), or (m, n, n) for a batch), or None for a
        forward-difference Jacobian. With ``vectorized=True`` that costs one call of ``fun`` on a
        stack of n + 1 states (or m (n + 1) for a batch); otherwise n + 1 calls.
    vectorized : whether ``fun`` accepts a leading batch axis.
    autonomous : when False, df/dt is estimated by a forward difference in t (one more call).
    """

    order = 4
    error_estimator_order = 3
    gamma = 0.25
    c = np.array([0.0, 0.386, 0.21, 0.63, 1.0, 1.0])
    d = np.array([0.25, -0.1043, 0.1035, -0.0362, 0.0, 0.0])
    a = np.zeros((6, 6))
    a[1, 0] = 1.544
    a[2, :2] = [0.9466785280815826, 0.2557011698983284]
    a[3, :3] = [3.314825187068521, 2.896124015972201, 0.9986419139977817]
    a[4, :4] = [1.221224509226641, 6.019134481288629, 12.53708332932087, -0.6878860361058950]
    a[5, :5] = [*a[4, :4], 1.0]
    C = np.zeros((6, 6))
    C[1, 0] = -5.6688
    C[2, :2] = [-2.430093356833875, -0.2063599157091915]
    C[3, :3] = [-0.1073529058151375, -9.594562251023355, -20.47028614809616]
    C[4, :4] = [7.496443313967647, -10.24680431464352, -33.99990352819905, 11.70890893206160]
    C[5, :5] = [8.083246795921522, -7.981132988064893, -31.52159432874371, 16.31930543123136,
                -6.058818238834054]
    m = np.array([*a[4, :4], 1.0, 1.0])
    """Weights of the solution in the transformed form: y_new = y + sum m_j k_j."""
    H = np.array([
        [10.12623508344586, -7.487995877610167, -34.80091861555747, -7.992771707568823, 1.025137723295662, 0],
        [-0.6762803392801253, 6.087714651680015, 16.43084320892478, 24.76722511418386, -6.594389125716872,
         0],
    ])
    """Dense-output coefficients (rows H1, H2 of rodas.f's CONT) over k_1 .. k_6."""

    def __init__(self, fun, t0, y0, t_bound, *, jac=None, vectorized: bool = True, autonomous: bool = True,
                 **kwargs):
        self.jac = jac
        self.vectorized = vectorized
        self.autonomous = autonomous
        super().__init__(fun, t0, y0, t_bound, **kwargs)
        self._J: np.ndarray | None = None
        self._ft: np.ndarray | None = None
        self.err_old: float | None = None
        self.h_old: float | None = None

    # -- Jacobian ------------------------------------------------------------------------------

    def _jacobian(self, t: float, y: np.ndarray, f: np.ndarray) -> np.ndarray:
        self.njev += 1
        if self.jac is not None:
            return np.asarray(self.jac(t, y), dtype=float)
        n = y.shape[-1]
        scale = self.atol / self.rtol if np.all(self.atol > 0) else np.ones(n)
        delta = np.sqrt(np.finfo(float).eps) * np.maximum(np.abs(y), scale)
        # make the perturbation exactly representable so that (y + delta) - y == delta
        delta = (y + delta) - y
        eye = np.eye(n)
        if y.ndim == 1:
            ys = y[None, :] + eye * delta[None, :]
            fs = self._fun(t, ys) if self.vectorized else np.array([self._fun(t, row) for row in ys])
            return ((fs - f[None, :]) / delta[:, None]).T
        m = y.shape[0]
        ys = (y[:, None, :] + eye[None] * delta[:, None, :]).reshape(m * n, n)
        fs = self._fun(t, ys).reshape(m, n, n)
        return np.swapaxes((fs - f[:, None, :]) / delta[:, :, None], 1, 2)

    def _time_derivative(self, t: float, y: np.ndarray, f: np.ndarray) -> np.ndarray:
        dt = np.sqrt(np.finfo(float).eps) * max(abs(t), 1e-3)
        return (self._fun(t + dt, y) - f) / dt

    # -- step ----------------------------------------------------------------------------------

    def _step_impl(self) -> tuple[bool, str | None]:
        t, y, f = self.t, self.y, self.f
        if self._J is None:
            self._J = self._jacobian(t, y, f)
            self._ft = None if self.autonomous else self._time_derivative(t, y, f)
        J, ft = self._J, self._ft
        n = y.shape[-1]
        eye = np.eye(n)
        h_abs = self._clip_step(self.h_abs)
        rejected = False
        while True:
            if self._too_small(h_abs):
                return False, f"step size underflow at t = {t:.6g} (h = {h_abs:.3g} s)"
            h = h_abs
            E = eye / (h * self.gamma) - J
            lu = _Factorised(E)
            self.nlu += 1
            k = np.empty((6, *y.shape))
            ok = True
            for i in range(6):
                if i == 0:
                    fi = f
                else:
                    yi = y + np.tensordot(self.a[i, :i], k[:i], axes=(0, 0))
                    fi = self._fun(t + self.c[i] * h, yi)
                rhs = fi + np.tensordot(self.C[i, :i], k[:i], axes=(0, 0)) / h if i else fi.copy()
                if ft is not None and self.d[i] != 0:
                    rhs = rhs + h * self.d[i] * ft
                k[i] = lu.solve(rhs)
                if not np.all(np.isfinite(k[i])):
                    ok = False
                    break
            if ok:
                y_new = y + np.tensordot(self.m, k, axes=(0, 0))
                norm = self.error_norm(k[5], y, y_new)
            else:
                norm = np.inf
            if np.isfinite(norm) and norm <= 1.0:
                break
            self.nrejected += 1
            rejected = True
            h_abs *= self.MIN_FACTOR if not np.isfinite(norm) else max(
                self.MIN_FACTOR, self.SAFETY * norm ** (-1 / (self.error_estimator_order + 1)))
        # step accepted: predictive (Gustafsson) controller as in rodas.f [HW96, Eq. IV.8.21]
        q = 1 / (self.error_estimator_order + 1)
        factor = self.MAX_FACTOR if norm == 0 else self.SAFETY * norm**-q
        if self.err_old is not None and self.h_old is not None and norm > 0:
            factor = min(factor, self.SAFETY * norm**-q * (h / self.h_old) * (self.err_old / norm) ** q)
        factor = min(self.MAX_FACTOR, max(self.MIN_FACTOR, factor))
        if rejected:
            factor = min(factor, 1.0)
        self.err_old, self.h_old = max(norm, 1e-2), h
        self.t = t + h if t + h < self.t_bound else self.t_bound
        self.y = y_new
        self.f = self._fun(self.t, y_new)
        self._k = k
        self.h_abs = h * factor
        self._J = None  # a Rosenbrock method needs the Jacobian at each new point
        return True, None

    def _dense_output_impl(self) -> DenseOutput:
        H1 = np.tensordot(self.H[0], self._k, axes=(0, 0))
        H2 = np.tensordot(self.H[1], self._k, axes=(0, 0))
        return RosenbrockDenseOutput(self.t_old, self.t, self.y_old, self.y, H1, H2)
