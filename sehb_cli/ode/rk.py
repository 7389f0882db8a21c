"""Explicit Runge-Kutta methods: Dormand-Prince 5(4) with PI control, and classic RK4."""

from __future__ import annotations

import numpy as np

from sehb_cli.ode.base import DenseOutput, HermiteDenseOutput, OdeSolver


class RungeKuttaDenseOutput(DenseOutput):
    """y(t_old + theta h) = y_old + h K^T P [theta, theta^2, ...] (polynomial in theta)."""

    def __init__(self, t_old: float, t: float, y_old: np.ndarray, Q: np.ndarray):
        super().__init__(t_old, t)
        self.y_old = y_old
        self.Q = Q  # shape (..., n, order): K^T P

    def _call(self, theta: float) -> np.ndarray:
        powers = theta ** np.arange(1, self.Q.shape[-1] + 1)
        return self.y_old + self.h * (self.Q @ powers)


class DOPRI5(OdeSolver):
    """Dormand-Prince 5(4) [HNW93, Table II.5.2], FSAL, PI step control [HNW93, Sec. IV.2].

    Butcher tableau as class attributes (``A``, ``B``, ``C``, ``E`` = b - b_hat); the dense output
    ``P`` is Dormand and Prince's continuous extension of order 4 [HNW93, Sec. II.6].
    """

    order = 5
    error_estimator_order = 4
    n_stages = 6
    C = np.array([0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1])
    A = np.array(
        [
            [0, 0, 0, 0, 0],
            [1 / 5, 0, 0, 0, 0],
            [3 / 40, 9 / 40, 0, 0, 0],
            [44 / 45, -56 / 15, 32 / 9, 0, 0],
            [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0],
            [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656],
        ]
    )
    B = np.array([35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84])
    E = np.array([-71 / 57600, 0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40])
    P = np.array(
        [
            [1, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
            [0, 0, 0, 0],
            [0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
            [0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
            [0, 127303824393 / 49829197408, -318862633887 / 49829197408, 701980252875 / 199316789632],
            [0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
            [0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
        ]
    )
    BETA = 0.04
    """PI controller: h_new = h SAFETY err^-(1/5 - 0.75 BETA) err_old^BETA [HNW93, Eq. IV.2.43c]."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.K = np.empty((self.n_stages + 1, *self.y.shape))
        self.err_old = 1e-4

    def _step_impl(self) -> tuple[bool, str | None]:
        t, y, f = self.t, self.y, self.f
        h_abs = self._clip_step(self.h_abs)
        exponent = 1 / (self.error_estimator_order + 1) - 0.75 * self.BETA
        rejected = False
        while True:
            if self._too_small(h_abs):
                return False, f"step size underflow at t = {t:.6g} (h = {h_abs:.3g} s)"
            h = h_abs
            K = self.K
            K[0] = f
            for s in range(1, self.n_stages):
                dy = np.tensordot(self.A[s, :s], K[:s], axes=(0, 0)) * h
                K[s] = self._fun(t + self.C[s] * h, y + dy)
            y_new = y + h * np.tensordot(self.B, K[:-1], axes=(0, 0))
            f_new = self._fun(t + h, y_new)
            K[-1] = f_new
            err = h * np.tensordot(self.E, K, axes=(0, 0))
            norm = self.error_norm(err, y, y_new)
            if norm <= 1.0 and np.isfinite(norm):
                factor = (
                    self.MAX_FACTOR
                    if norm == 0
                    else min(self.MAX_FACTOR, self.SAFETY * norm**-exponent * self.err_old**self.BETA)
                )
                if rejected:
                    factor = min(1.0, factor)
                self.err_old = max(norm, 1e-4)
                break
            self.nrejected += 1
            rejected = True
            factor = (
                self.MIN_FACTOR
                if not np.isfinite(norm)
                else max(self.MIN_FACTOR, self.SAFETY * norm ** -(1 / (self.error_estimator_order + 1)))
            )
            h_abs *= factor
        self.t = t + h if t + h < self.t_bound else self.t_bound
        self.y, self.f = y_new, f_new
        self.h_abs = h * max(factor, self.MIN_FACTOR)
        self._h_last = h
        return True, None

    def _dense_output_impl(self) -> DenseOutput:
        assert self.t_old is not None and self.y_old is not None
        Q = np.tensordot(self.K, self.P, axes=(0, 0))  # (..., n, 4)
        return RungeKuttaDenseOutput(self.t_old, self.t, self.y_old, Q)


class RK4(OdeSolver):
    """Classic fourth-order Runge-Kutta at a fixed step (``first_step``, else ``max_step``, else
    1/1000 of the interval); dense output by cubic Hermite interpolation."""

    order = 4
    error_estimator_order = 4
    C = np.array([0, 1 / 2, 1 / 2, 1])
    A = np.array([[0, 0, 0], [1 / 2, 0, 0], [0, 1 / 2, 0], [0, 0, 1]])
    B = np.array([1 / 6, 1 / 3, 1 / 3, 1 / 6])

    def __init__(self, fun, t0, y0, t_bound, *, first_step=None, max_step=np.inf, **kwargs):
        step = (
            first_step
            if first_step is not None
            else (max_step if np.isfinite(max_step) else (t_bound - t0) / 1000)
        )
        super().__init__(fun, t0, y0, t_bound, first_step=step, max_step=step, **kwargs)
        self.step_size = step

    def _initial_step(self) -> float:
        return np.inf  # replaced by the fixed step

    def _step_impl(self) -> tuple[bool, str | None]:
        t, y, f = self.t, self.y, self.f
        h = self._clip_step(self.step_size)
        k = [f]
        for s in range(1, 4):
            increment = sum(a * kj for a, kj in zip(self.A[s, :s], k, strict=True))
            k.append(self._fun(t + self.C[s] * h, y + h * increment))
        y_new = y + h * sum(b * kj for b, kj in zip(self.B, k, strict=True))
        t_new = t + h if t + h < self.t_bound - 1e-12 * h else self.t_bound
        self._f_old = f
        self.t, self.y = t_new, y_new
        self.f = self._fun(t_new, y_new)
        return True, None

    def _dense_output_impl(self) -> DenseOutput:
        assert self.t_old is not None and self.y_old is not None
        return HermiteDenseOutput(self.t_old, self.t, self.y_old, self.y, self._f_old, self.f)
