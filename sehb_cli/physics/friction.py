"""State-dependent friction coefficient of the pad-disc pair, [PTMC07] Sec. 4.2 (reconstructed).

The paper fits mu = a (1 + v / v0)^b (Eq. 14/15 with Y = mu, X = 1 + v / v0) and adapts a and b
to the pad surface pressure p (Eq. 16), valid for 2 to 5 bar. As printed, a = -0.428 p / p0 is
negative; the reading that reproduces the paper's mu_min = 0.3 is that the printed term is the
intercept of the log-log line (Eq. 15): log10 a = -0.428 p / p0 ([NOTES] 2). Below the valid
pressure range the paper extrapolates "with a 3rd-order polynomial with a continuous transition
into mu = 0.3": here the cubic Hermite with value ``mu_zero`` and zero slope at p = 0 and the
model's value and slope at the lower limit, fully fixed by those four conditions ([NOTES] 2),
floored at ``mu_zero`` (a labelled departure, see :meth:`FrictionModel.mu`).
Towards v = 0 the power law overshoots (0.6 to 0.8), so v is clamped at ``v_clamp``. Above the
valid range the paper says nothing; extrapolated, the power law falls to mu = 0.13 at 18 bar, so mu
is held at its value at ``pressure_max`` there (a labelled departure; :func:`in_validity` flags it).
The law is one function on floats (:func:`mu_state_dependent`, compiled where the model uses it);
:meth:`FrictionModel.mu` also takes numpy arrays.
"""

from __future__ import annotations

import math
from dataclasses import astuple, dataclass

LN10 = math.log(10.0)


def power_law(pressure, speed, c_a, c_b, e_b, p0, v0, v_clamp):
    """mu and d mu / d p of the power law, [-] and [1/Pa], [PTMC07] Eqs. 14 to 16."""
    pr = pressure / p0
    ln_x = math.log(1.0 + max(speed, v_clamp) / v0)
    b = c_b * pr**e_b  # [PTMC07] Eq. 16, b
    mu = math.exp(c_a * pr * LN10 + b * ln_x)  # Eq. 15 with log10 a = c_a p / p0 ([NOTES] 2)
    return mu, mu * (c_a * LN10 + e_b * b / pr * ln_x) / p0


def mu_state_dependent(pressure, speed, c_a, c_b, e_b, p0, v0, p_min, p_max, mu_zero, v_clamp):
    """Friction coefficient at pad surface pressure [Pa] and sliding speed [m/s], [-].

    The coefficients are those of :class:`FrictionModel`, in its field order."""
    p = max(pressure, 0.0)
    if p >= p_min:
        # differs from extrapolating Eq. 16 above p_max, which sends mu to 0.13 at 18 bar (below
        # the self-energisation limit of the prototype): held at its value at the edge of the fit
        return power_law(min(p, p_max), speed, c_a, c_b, e_b, p0, v0, v_clamp)[0]
    f1, m1 = power_law(p_min, speed, c_a, c_b, e_b, p0, v0, v_clamp)
    t = p / p_min
    # cubic Hermite on [0, p_min]: value mu_zero and slope 0 at p = 0, f1 and m1 at p_min ([NOTES] 2)
    cubic = (2 * t**3 - 3 * t**2 + 1) * mu_zero + (-2 * t**3 + 3 * t**2) * f1 + (t**3 - t**2) * p_min * m1
    # differs from [NOTES] 2: at high sliding speed the Hermite cubic dips below mu_zero
    # (0.281 at 1 bar, 17.75 m/s); floored so that the paper's "minimum friction value" holds
    return max(cubic, mu_zero)


@dataclass(frozen=True)
class FrictionModel:
    """Coefficients of the reconstructed [PTMC07] Eq. 16 model (defaults: the paper's fit).

    Attributes
    ----------
    intercept_coefficient : c_a in log10 a = c_a p / p0, [-] (paper: -0.428)
    exponent_coefficient : c_b in b = c_b (p / p0)^e_b, [-] (paper: -0.1106)
    exponent_power : e_b, [-] (paper: -0.703)
    reference_pressure : p0, [Pa] (paper: 10 bar)
    reference_speed : v0, [m/s] (paper: 1 m/s)
    pressure_min, pressure_max : validity range of the fit, [Pa] (paper: 2 to 5 bar)
    mu_zero : value of the extrapolating cubic at p = 0, [-] (paper: 0.3)
    speed_clamp : lowest sliding speed used in the power law, [m/s] ([NOTES] 2: 1 to 2 m/s)
    """

    intercept_coefficient: float = -0.428
    exponent_coefficient: float = -0.1106
    exponent_power: float = -0.703
    reference_pressure: float = 10.0e5
    reference_speed: float = 1.0
    pressure_min: float = 2.0e5
    pressure_max: float = 5.0e5
    mu_zero: float = 0.3
    speed_clamp: float = 1.0

    def coefficients(self) -> tuple[float, ...]:
        """The arguments of :func:`mu_state_dependent` after pressure and speed, in order."""
        return astuple(self)

    def power_law(self, pressure: float, speed: float) -> tuple[float, float]:
        """mu and d mu / d p of the power law, [-] and [1/Pa], [PTMC07] Eqs. 14 to 16."""
        c = self.coefficients()
        return power_law(pressure, speed, c[0], c[1], c[2], c[3], c[4], c[8])

    def mu(self, pressure, speed):
        """Friction coefficient at pad surface pressure [Pa] and sliding speed [m/s], [-].

        Floats give a float; arrays broadcast."""
        if isinstance(pressure, (int, float)) and isinstance(speed, (int, float)):
            return mu_state_dependent(float(pressure), float(speed), *self.coefficients())
        import numpy as np  # here, not at import: the sizing calls this with floats only

        if np.ndim(pressure) == 0 and np.ndim(speed) == 0:
            return mu_state_dependent(float(pressure), float(speed), *self.coefficients())
        return np.vectorize(mu_state_dependent, otypes=[float])(pressure, speed, *self.coefficients())

    def in_validity(self, pressure) -> bool:
        """True where the pressure lies inside the range the fit was made on."""
        if isinstance(pressure, (int, float)):
            return self.pressure_min <= pressure <= self.pressure_max
        import numpy as np

        return bool(
            np.all((np.asarray(pressure) >= self.pressure_min) & (np.asarray(pressure) <= self.pressure_max))
        )
